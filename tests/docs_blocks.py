"""The code blocks of the documentation, read and run as a reader would run them.

A page's ``python`` blocks run in order in one namespace, and its ``bash`` blocks' ``mtc-mujoco``
lines run in process (`mtc_mujoco.cli.main.main`), all in one temporary folder per page. A
python line that ends in ``# -> VALUE`` shows a value: the expression before the comment is
evaluated and must equal VALUE as shown (a number to the significant digits written, so
``2.5e-05`` is not ``0.0008``); a bash line that ends in ``# -> exit N`` expects that status.

An HTML comment on the line before a block marks it:

- ``<!-- docs-test: skip WHY -->``: not run (it needs what the test machine cannot have, WHY);
- ``<!-- docs-test: slow; quick: OLD => NEW; ... -->``: a long study, run as written with the
  ``slow`` tests and at the reduced settings the substitutions give in the quick ones (each OLD
  must occur in the block; the exit statuses are checked, the shown values only as written);
  ``<!-- docs-test: slow; only: WHY -->``: one with no cheaper form, run with the slow tests only;
- ``<!-- docs-test: install -->``: installation; each command must be one the README's Quick
  start runs (CI runs those for real on a fresh machine).

A fenced block inside ``<!-- docs-test: setup`` ... ``-->`` is run first but not shown: it makes
the files a page's blocks name (a recording, a drive table).
"""

from __future__ import annotations

import ast
import math
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARK = re.compile(r"^<!-- docs-test: (skip|slow|install)\b;? ?(.*?) ?-->\s*$")
QUICK = re.compile(r"^quick: (.+)$")
ONLY = re.compile(r"^only: \S.+$")
FENCE = re.compile(r"^(\s*)```(\w*)\s*$")
SHOWN = re.compile(r"^(?P<code>.*?)\s+# -> (?P<value>.+?)\s*$")


@dataclass(frozen=True)
class Block:
    """One fenced block of a page: its language, code, mark and line number."""

    page: str
    line: int
    language: str
    code: str
    mark: str | None = None  # "skip", "slow", "install", "setup", "quick" (reduced), or None
    why: str = ""

    def quick(self) -> Block | None:
        """A slow block at its reduced settings (``quick: OLD => NEW; ...`` in its mark), or
        None for one run with the slow tests only (``only: WHY``)."""
        if self.mark == "slow" and ONLY.match(self.why):
            return None
        found = QUICK.match(self.why)
        assert self.mark == "slow" and found, (
            f"{self.page}:{self.line}: a slow block gives its reduced settings "
            "(<!-- docs-test: slow; quick: OLD => NEW -->) or why it has none (only: WHY)")
        code = self.code
        for pair in found.group(1).split("; "):  # each OLD replaced wherever it occurs
            old, arrow, new = pair.partition(" => ")
            assert arrow, f"{self.page}:{self.line}: {pair!r} is not OLD => NEW"
            assert old and old in self.code, (
                f"{self.page}:{self.line}: {old!r} is not in the block")
            code = code.replace(old, new)
        return Block(self.page, self.line, self.language, code, "quick")


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of ``page`` with their marks, in order."""
    lines = page.read_text().split("\n")
    out: list[Block] = []
    mark, why, setup = None, "", False
    i = 0
    while i < len(lines):
        line = lines[i]
        found = MARK.match(line)
        if found:
            mark, why = found.group(1), found.group(2)
        elif line.strip() == "<!-- docs-test: setup":
            setup = True
        elif setup and line.strip() == "-->":
            setup = False
        fence = FENCE.match(line)
        if fence:
            start, language, body = i + 1, fence.group(2), []
            i += 1
            while i < len(lines) and not FENCE.match(lines[i]):
                body.append(lines[i][len(fence.group(1)):])
                i += 1
            kind = "setup" if setup else mark
            out.append(Block(str(page.relative_to(ROOT)), start, language, "\n".join(body),
                             kind, why))
            mark, why = None, ""
        elif line.strip() and not found and not line.startswith("<!--"):
            mark, why = None, ""
        i += 1
    return out


def runnable(page: Path) -> list[Block]:
    """The blocks a test runs: python and bash ones."""
    return [b for b in blocks(page) if b.language in ("python", "bash")]


def check_shown(value: object, shown: str, where: str) -> None:
    """``value`` as the docs show it (``shown``: a Python literal, then any words): numbers to
    the significant digits written, everything else equal."""
    literal = _literal_prefix(shown)
    assert literal is not None, f"{where}: {shown!r} does not start with a Python literal"
    _same(value, ast.literal_eval(literal), literal, where)


def _literal_prefix(text: str) -> str | None:
    """The longest start of ``text``, cut at a space, that is a Python literal."""
    cuts = [i for i, c in enumerate(text) if c == " "] + [len(text)]
    for cut in reversed(cuts):
        try:
            ast.literal_eval(text[:cut])
        except (ValueError, SyntaxError):
            continue
        return text[:cut]
    return None


def _same(value: object, expected: object, shown: str, where: str) -> None:
    if isinstance(expected, tuple | list):
        assert isinstance(value, tuple | list) and len(value) == len(expected), (
            f"{where}: shows {shown}, the code gives {value!r}")
        for v, e in zip(value, expected, strict=True):
            _same(v, e, shown, where)
        return
    if isinstance(expected, float | int) and not isinstance(expected, bool):
        text = _number_text(shown, expected)
        digits = len(re.sub(r"[^0-9]", "", text.split("e")[0].lstrip("-0.")) or "0")
        rounded = float(f"{float(value):.{max(1, digits)}g}")  # type: ignore[arg-type]
        assert math.isclose(rounded, float(expected), rel_tol=1e-12, abs_tol=0.0), (
            f"{where}: shows {text}, the code gives {value!r}")
        return
    assert value == expected, f"{where}: shows {shown}, the code gives {value!r}"


def _number_text(shown: str, expected: float) -> str:
    """The literal of ``expected`` as written in ``shown`` (for its significant digits)."""
    for token in re.findall(r"-?[0-9][0-9.]*(?:e[-+]?[0-9]+)?", shown):
        if float(token) == expected:
            return token
    return repr(expected)


def run_python(block: Block, namespace: dict) -> None:
    """Run a python block in ``namespace``; check every ``# -> VALUE`` line (a block at reduced
    settings, `Block.quick`, evaluates it without the check)."""
    where = f"{block.page}:{block.line}"
    code = block.code.split("\n")
    chunk: list[str] = []
    for n, line in enumerate(code):
        shown = SHOWN.match(line)
        if shown and not line.lstrip().startswith("#"):
            exec(_compiled("\n".join(chunk), where, "exec"), namespace)  # noqa: S102
            chunk = []
            value = eval(_compiled(shown.group("code").strip(), where, "eval"), namespace)  # noqa: S307
            if block.mark != "quick":
                check_shown(value, shown.group("value"), f"{block.page}:{block.line + n}")
        else:
            chunk.append(line)
    exec(_compiled("\n".join(chunk), where, "exec"), namespace)  # noqa: S102


def _compiled(source: str, where: str, mode: str):
    """``source`` compiled as a reader's interpreter compiles it: without this module's
    ``from __future__`` imports (a dataclass of a block keeps its annotations as types)."""
    return compile(source, where, mode, dont_inherit=True)


def commands(block: Block) -> list[tuple[str, int]]:
    """A bash block's commands (continuations joined, comments dropped) with their line."""
    out, pending, first = [], "", 0
    for n, line in enumerate(block.code.split("\n")):
        if not pending:
            first = n
        pending += line.rstrip("\\").rstrip() + " " if line.endswith("\\") else line
        if not line.endswith("\\"):
            if pending.strip():
                out.append((pending.strip(), block.line + first))
            pending = ""
    return out


def run_bash(block: Block) -> None:
    """Run each ``mtc-mujoco`` line of a bash block in process; other commands are refused
    (installation blocks are marked ``install``)."""
    from mtc_mujoco.cli.main import main

    for command, line in commands(block):
        text, _, status = command.partition("# -> exit ")
        words = shlex.split(text, comments=True)
        where = f"{block.page}:{line}"
        assert words and words[0] == "mtc-mujoco", (
            f"{where}: {command!r} is not a mtc-mujoco command; mark its block install or skip")
        expected = int(status) if status else 0
        try:
            code = main(words[1:])
        except SystemExit as exit_:  # argparse's own exits: --version, --help, a usage error
            code = 0 if exit_.code is None else exit_.code if isinstance(exit_.code, int) else 1
        assert code == expected, f"{where}: {command!r} exited {code}, expected {expected}"


def quick_start() -> list[str]:
    """The commands of the README's Quick start (both lines, split at ``&&``)."""
    text = (ROOT / "README.md").read_text()
    start = re.search(r"^#+\s*quick\s*start.*$", text, re.I | re.M)
    assert start, "README.md has no Quick start"
    block = re.search(r"```[^\n]*\n(.*?)```", text[start.end():], re.S)
    assert block, "README.md's Quick start has no fenced block"
    return [c.strip() for line in block.group(1).splitlines() for c in line.split("&&")
            if c.strip()]


def check_install(block: Block) -> None:
    """Each command of an installation block is one the README's Quick start runs."""
    known = quick_start()
    for command, line in commands(block):
        text = shlex.split(command, comments=True)
        assert any(shlex.split(k) == text for k in known), (
            f"{block.page}:{line}: {command!r} is not run by the README's Quick start (CI runs "
            "those); show those commands, or mark the block skip with the reason")
