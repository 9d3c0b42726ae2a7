"""The command line run in process, as a finished process would report it (its exit status and
what it printed): the tests of a command's behaviour use this; a subprocess is kept for what a
process boundary decides (GL backends, signals, imports, a closed pipe, a log at first import)."""

from __future__ import annotations

import contextlib
import io
from types import SimpleNamespace


def cli(*args: str, cwd=None) -> SimpleNamespace:
    """``mtc-mujoco ARGS`` through `mtc_mujoco.cli.main` in ``cwd``: ``returncode``,
    ``stdout`` and ``stderr``."""
    from mtc_mujoco.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(cwd or "."), contextlib.redirect_stdout(out), \
            contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as stop:  # argparse's own exits (--help, a usage error)
            code = 0 if stop.code is None else stop.code if isinstance(stop.code, int) else 1
    return SimpleNamespace(returncode=code, stdout=out.getvalue(), stderr=err.getvalue())
