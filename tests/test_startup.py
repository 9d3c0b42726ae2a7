"""The command line's start: importing its entry point and building its parser (all that
``--help`` and ``--version`` need, for the program and for every subcommand) imports nothing
but the standard library and the package's own light modules, so that it answers in a fraction
of a second. A fresh interpreter is the point here: its ``sys.modules`` is the import graph.
"""

from __future__ import annotations

import json
import subprocess
import sys

from mtc_mujoco.core import choices

# Runs in a fresh interpreter: import the entry point, build the parser, ask every --help and
# --version of it (their text swallowed), then report what was imported before and after.
PROBE = r"""
import contextlib, io, json, sys
before = sorted(sys.modules)
import mtc_mujoco.cli
from mtc_mujoco.cli import main
parser = mtc_mujoco.cli.build_parser()
sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
asks = [["--version"], ["--help"]] + [[name, "--help"] for name in sub.choices]
codes = []
for argv in asks + [["--version"]]:
    text = io.StringIO()
    with contextlib.redirect_stdout(text), contextlib.redirect_stderr(text):
        try:
            (main if argv is asks[0] else parser.parse_args)(argv)
        except SystemExit as stop:
            codes.append(stop.code)
print("\n" + json.dumps({"before": before, "after": sorted(sys.modules), "codes": codes,
                         "commands": sorted(sub.choices)}))
"""


def _probe() -> dict:
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                          timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_parser_imports_only_the_standard_library():
    found = _probe()
    # every --help and --version exits 0 (a subcommand that failed to build would not)
    assert found["codes"] == [0] * (len(found["commands"]) + 3)
    assert {"simulate", "sweep", "bench", "render", "optimize"} <= set(found["commands"])
    started = set(found["before"])  # what the interpreter itself loaded (site, .pth hooks)
    outside = sorted(
        name for name in set(found["after"]) - started
        if name.split(".")[0] not in sys.stdlib_module_names
        and name.split(".")[0] != "mtc_mujoco"
    )
    # numpy, mujoco, matplotlib, pandas, scipy, tqdm, ... load when a command needs them
    assert outside == [], f"the command line's start imports {outside}"
    # and of the package only the light modules the options are named in
    heavy = [name for name in found["after"] if name.startswith(("mtc_mujoco.engines",
                                                                  "mtc_mujoco.bondgraph"))]
    assert heavy == [], f"the command line's start imports {heavy}"


def test_version_is_the_installed_distributions():
    from importlib.metadata import version

    done = subprocess.run([sys.executable, "-m", "mtc_mujoco", "--version"], capture_output=True,
                          text=True, timeout=120, check=False)
    assert (done.returncode, done.stdout) == (0, f"mtc-mujoco {version('mtc_mujoco')}\n")


def test_choices_are_the_ones_their_modules_define():
    """The light names the parser offers are the objects the models check against."""
    from mtc_mujoco.core import activation, drive_kinds, muscle_law, parameters, run_options
    from mtc_mujoco.engines.mujoco import ENGINE

    assert tuple(drive_kinds.KINDS) == choices.DRIVE_KINDS
    assert parameters.CHOICE_FIELDS == {
        "tendon_law": choices.TENDON_LAWS, "muscle_model": choices.MUSCLE_MODELS,
        "hill_activation": choices.HILL_ACTIVATIONS, "hill_curves": choices.HILL_CURVES,
    }
    assert activation.HILL_ACTIVATIONS is run_options.HILL_ACTIVATIONS is choices.HILL_ACTIVATIONS
    assert muscle_law.HILL_CURVES is choices.HILL_CURVES
    assert ENGINE.capabilities.scenarios == choices.SCENARIOS
    assert ENGINE.capabilities.backends == choices.BACKENDS
