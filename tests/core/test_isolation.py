"""casadi and opensim kept apart (core.isolation): the loader path a process inherited.

A process started with the opensim package's folder on LD_LIBRARY_PATH (as a notebook or a test
run that imported opensim hands it on) would load OpenSim's CasADi library for the casadi
package's extension; the loader reads that path once, at the process's start, so the process
boundary is the point of the last test here.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys

import pytest

from mtc_mujoco.core import isolation

needs_both = pytest.mark.skipif(
    importlib.util.find_spec("opensim") is None or importlib.util.find_spec("casadi") is None,
    reason="needs opensim and casadi (the extras 'opensim' and 'optimal')")


def _opensim_folder() -> str:
    spec = importlib.util.find_spec("opensim")
    assert spec is not None and spec.origin is not None
    return os.path.dirname(spec.origin)


@needs_both
def test_an_inherited_opensim_folder_sends_casadi_to_a_fresh_process(monkeypatch):
    folder = _opensim_folder()
    for name in ("casadi", "opensim"):  # as in a process that has imported neither
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.setenv("LD_LIBRARY_PATH", "/usr/lib")
    assert not isolation.needs_fresh_process("casadi")
    monkeypatch.setenv("LD_LIBRARY_PATH", os.pathsep.join(["/usr/lib", folder + os.sep]))
    assert isolation.needs_fresh_process("casadi")
    assert not isolation.needs_fresh_process("opensim")  # its own folder first is its own


@needs_both
def test_workers_start_without_the_inherited_opensim_folder(monkeypatch):
    folder = _opensim_folder()
    monkeypatch.delitem(sys.modules, "opensim", raising=False)
    monkeypatch.setenv("LD_LIBRARY_PATH", os.pathsep.join([folder, "/usr/lib"]))
    monkeypatch.setenv("PATH", os.pathsep.join(["/usr/bin", folder]))
    monkeypatch.setenv("SIMBODY_HOME", folder)
    with isolation.without_opensim_paths():
        assert os.environ["LD_LIBRARY_PATH"] == "/usr/lib"
        assert os.environ["PATH"] == "/usr/bin"
        assert "SIMBODY_HOME" not in os.environ
    assert os.environ["LD_LIBRARY_PATH"] == os.pathsep.join([folder, "/usr/lib"])
    assert os.environ["SIMBODY_HOME"] == folder


@needs_both
def test_optimize_runs_from_a_process_that_inherited_opensim_s_library_path(tmp_path):
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = os.pathsep.join(
        [_opensim_folder(), *filter(None, [os.environ.get("LD_LIBRARY_PATH")])])
    out = tmp_path / "o"
    # the smallest problem the command takes: a few seconds
    argv = ["optimize", "--problem", "squat", "--mesh", "20", "--search-runs", "16",
            "--starts", "1", "--no-replay", "--no-clip", "--out", str(out)]
    done = subprocess.run([sys.executable, "-m", "mtc_mujoco", *argv], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    jump = json.loads((out / "optimal.json").read_text())["jump"]
    assert jump["solver_stats"]["status"] == "Solve_Succeeded"


@needs_both
def test_the_opensim_engine_and_its_export_run_after_casadi_was_loaded(tmp_path):
    # a notebook that optimised (casadi loaded), then compares or exports: OpenSim cannot
    # load beside casadi's CasADi library, so the engine and the export run in a fresh
    # process; a process of its own, since this one may have loaded either library already
    code = (
        "import sys, casadi; from mtc_mujoco import simulate; from mtc_mujoco.cli import main\n"
        "r = simulate('paper', 'opensim', duration_s=0.05)\n"
        "print('peak', round(r.summary['tendon_force_peak_N'], 3))\n"
        f"sys.exit(main(['export-osim', '--out', {str(tmp_path / 'leg.osim')!r}]))\n"
    )
    with isolation.without_opensim_paths():  # casadi loads first there, as in a notebook
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              timeout=300)
    assert done.returncode == 0, done.stderr
    peak = next(line for line in done.stdout.splitlines() if line.startswith("peak "))
    from mtc_mujoco.core.parameters import Parameters

    assert float(peak.split()[1]) > Parameters().force_offset_N  # F(0) = C, rising
    assert (tmp_path / "leg.osim").stat().st_size > 0
