"""What a long command shows while it runs: its stages and bars, on a terminal or in a log.

    from mtc_mujoco.core import progress

    with progress.stage("MuJoCo, paper scenario"):     # a stage of known length: a line
        run()
    with progress.bar(len(points), "sweep", unit="variant") as bar:
        for point in bar.iterate(points):                # a step done as the next starts
            bar.set_stage(f"variant {point}")            # what runs now (optional)

On a terminal or in a notebook a stage is a status line with its elapsed time and a bar a tqdm
bar; elsewhere each is a line of the ``mtc_mujoco`` logger. `set_quiet(True)` (``--quiet``; every
worker of `core.tasks`) shows nothing. `tqdm` makes tqdm.auto's text fallback in a kernel without
ipywidgets without its `TqdmWarning`.
"""

from __future__ import annotations

import contextlib
import importlib.util
import logging
import os
import shutil
import sys
import threading
import time
from collections.abc import Iterable, Iterator
from typing import Any

log = logging.getLogger("mtc_mujoco.progress")
REFRESH_S = 1.0  # a terminal's status line and bars redraw their elapsed time this often
BAR_ROOM = 60  # a bar's columns on a terminal besides the text of what runs (at least ...)
BAR_TEXT_MIN = 20  # ... which keeps this many
NO_RATE = "{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}{postfix}]"  # steps of unequal length
_state: dict[str, Any] = {"quiet": False, "stages": []}


def set_quiet(quiet: bool) -> None:
    """Show nothing (True: the command line's --quiet, a worker process) or show progress."""
    _state["quiet"] = bool(quiet)


def is_quiet() -> bool:
    """Whether progress is silenced (`set_quiet`)."""
    return bool(_state["quiet"])


def mode() -> str | None:
    """How progress shows now: "bar" (a terminal or a notebook), "lines" (log lines), or None
    (quiet)."""
    if _state["quiet"]:
        return None
    if "ipykernel" in sys.modules:
        return "bar"
    isatty = getattr(sys.stderr, "isatty", None)
    return "bar" if isatty is not None and isatty() else "lines"


def bar_class() -> Any:
    """The tqdm class to draw with: the notebook widget in a Jupyter kernel that has ipywidgets,
    else the text bar (a terminal shows it; a log file gets nothing with ``disable=None``).
    Bars are drawn by this process alone (workers show none), so tqdm's lock is a thread lock:
    its default multiprocessing lock is a semaphore the spawned workers' resource tracker
    reports as leaked at exit."""
    from tqdm.std import tqdm as base

    if "_lock" not in vars(base):
        base.set_lock(threading.RLock())
    in_kernel = "ipykernel" in sys.modules
    if in_kernel and importlib.util.find_spec("ipywidgets") is None:
        from tqdm.std import tqdm as text_bar

        return text_bar
    from tqdm.auto import tqdm as auto_bar

    return auto_bar


def tqdm(*args: Any, **kwargs: Any) -> Any:
    """A progress bar, `tqdm.auto.tqdm(*args, **kwargs)` without its widget warning, hidden
    when progress is silenced (`set_quiet`)."""
    if _state["quiet"]:
        kwargs["disable"] = True
    return bar_class()(*args, **kwargs)


def redirect_logging(logger: logging.Logger) -> Any:
    """A context in which ``logger``'s lines print above the bars (tqdm's
    `logging_redirect_tqdm`)."""
    from tqdm.contrib.logging import logging_redirect_tqdm

    return logging_redirect_tqdm(loggers=[logger], tqdm_class=bar_class())


class _Refresher:
    """Redraws a tqdm instance every `REFRESH_S` from a daemon thread, so that its elapsed
    time moves while nothing else does."""

    def __init__(self, display: Any) -> None:
        self._display = display
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="progress-refresh", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(REFRESH_S):
            with contextlib.suppress(Exception):  # a closed display or stream: nothing to draw
                self._display.refresh()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()


class _Status:
    """A terminal's status line: the open stages' names and the outermost one's elapsed time."""

    def __init__(self, text: str) -> None:
        self.start = time.monotonic()
        self._text = text
        self._line: Any = None
        self._refresher: _Refresher | None = None
        self.show()

    def show(self) -> None:
        self._line = tqdm(total=None, desc=self._text, bar_format="{desc} [{elapsed}]",
                          leave=False, file=sys.stderr)
        self._line.start_t -= time.monotonic() - self.start  # hidden and shown: one clock
        self._line.refresh()
        self._refresher = _Refresher(self._line)

    def hide(self) -> None:
        if self._refresher is not None:
            self._refresher.stop()
            self._line.close()
            self._refresher = None

    def set_text(self, text: str) -> None:
        self._text = text
        if self._refresher is not None:
            self._line.set_description_str(text)


def _stage_text(name: str | None = None) -> str:
    """The open stages' names and ``name``, joined by ": "."""
    names = [s["name"] for s in _state["stages"]]
    return ": ".join([*names, name] if name else names)


@contextlib.contextmanager
def stage(name: str, line: bool = True) -> Iterator[None]:
    """A stage of a command: on a terminal a status line "name [elapsed]", elsewhere one log
    line "name ..." (none without ``line``: a command's own stage, whose stages log theirs);
    nothing when quiet. Inside another stage it reads "outer: name"."""
    shown = mode()
    text = _stage_text(name)
    stages: list[dict[str, Any]] = _state["stages"]
    outer = next((s["status"] for s in reversed(stages) if s["status"] is not None), None)
    entry: dict[str, Any] = {"name": name, "status": None}
    if shown == "lines" and line:
        log.info("%s ...", text)
    elif shown == "bar" and outer is not None:
        outer.set_text(text)
    elif shown == "bar":
        entry["status"] = _Status(text)
    stages.append(entry)
    try:
        yield
    finally:
        stages.remove(entry)
        if entry["status"] is not None:
            entry["status"].hide()
        elif outer is not None:
            outer.set_text(_stage_text())


class Bar:
    """A progress bar over ``total`` steps (`bar`): `update(n)` counts steps done,
    `set_stage(text)` says what runs now; a context manager that closes it."""

    def __init__(self, total: int | None, desc: str, unit: str = "step",
                 rate: bool = True) -> None:
        self.total, self.desc, self.unit = total, desc, unit
        self.count = 0
        self._mode = mode()
        self._start = time.monotonic()
        self._tqdm: Any = None
        self._refresher: _Refresher | None = None
        self._hidden = next((s["status"] for s in reversed(_state["stages"])
                             if s["status"] is not None), None)
        if self._mode == "bar":
            if self._hidden is not None:
                self._hidden.hide()  # one line on the terminal: the bar
            self._tqdm = tqdm(total=total, desc=self.desc, unit=unit, file=sys.stderr,
                              dynamic_ncols=True, bar_format=None if rate else NO_RATE)
            self._refresher = _Refresher(self._tqdm)
        elif self._mode == "lines":
            log.info("%s: %s ...", self.desc, _count(total, unit))

    def update(self, n: int = 1) -> None:
        """Count ``n`` more steps done."""
        self.count += n
        if self._tqdm is not None:
            self._tqdm.update(n)

    def iterate(self, items: Iterable[Any]) -> Iterator[Any]:
        """Each of ``items``, a step counted as done when the next is asked for; the bar is
        closed when they end (or the loop is left)."""
        try:
            for item in items:
                yield item
                self.update(1)
        finally:
            self.close()

    def set_stage(self, text: str, line: str | None = None, index: int | None = None) -> None:
        """Show ``text`` (what runs now) after the bar; off a terminal log ``line`` (default
        ``text``) as "[desc i/total] line", i the step ``index`` (default the next step)."""
        if self._tqdm is not None:
            # what runs, cut to leave the bar its room on the terminal's line
            room = max(BAR_TEXT_MIN, _columns() - BAR_ROOM)
            shown = text if len(text) <= room else text[:room - 1] + "…"
            self._tqdm.set_postfix_str(shown, refresh=True)
        elif self._mode == "lines":
            total = "" if self.total is None else f"/{self.total}"
            step = self.count + 1 if index is None else index
            log.info("[%s %d%s] %s", self.desc, step, total, line or text)

    def close(self) -> None:
        """End the bar (off a terminal: one line with the steps done and the time taken)."""
        if self._refresher is not None:
            self._refresher.stop()
            self._refresher = None
            self._tqdm.close()
            if self._hidden is not None:
                self._hidden.show()
        elif self._mode == "lines":
            log.info("%s: %s in %.1f s", self.desc, _count(self.count, self.unit),
                     time.monotonic() - self._start)
        self._mode = None

    def __enter__(self) -> Bar:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _columns() -> int:
    """The width of the terminal stderr writes to (80 where it has none)."""
    try:
        return os.get_terminal_size(sys.stderr.fileno()).columns or 80
    except (OSError, ValueError, AttributeError):
        return shutil.get_terminal_size().columns


def _count(n: int | None, unit: str) -> str:
    """"3 runs", "1 run", or "runs" for an unknown count."""
    if n is None:
        return unit + "s"
    return f"{n} {unit}" + ("" if n == 1 else "s")


def bar(total: int | None, desc: str, unit: str = "step", rate: bool = True) -> Bar:
    """A progress bar over ``total`` steps named ``desc`` (module docstring); ``rate``: its
    steps per second and the time left (leave it out where steps are of unequal length)."""
    return Bar(total, desc, unit, rate)
