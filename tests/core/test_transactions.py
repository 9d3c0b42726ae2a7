"""Output sets as transactions: checked before work, staged inside the target, swapped whole."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from mtc_mujoco.cli.main import main
from mtc_mujoco.core.transactions import (
    JOURNAL,
    MANIFEST,
    STAGING_PREFIX,
    OutputSet,
    read_manifest,
)


def _visible(folder):
    return sorted(
        str(p.relative_to(folder)) for p in folder.rglob("*") if not p.name.startswith(".")
    )


def test_a_set_replaces_only_what_its_owner_wrote(tmp_path):
    out = tmp_path / "run"
    args = ["simulate", "--engine", "analytic", "--timestep", "0.001", "--out", str(out)]
    assert main([*args, "--format", "csv"]) == 0
    (out / "notes.txt").write_text("mine")
    assert main([*args, "--format", "sto", "--force"]) == 0
    # the earlier run's timeseries.csv is gone with its set; the user's file stays
    assert _visible(out) == ["coordinates.mot", "external_loads.xml", "grf.mot", "notes.txt",
                             "summary.json", "timeseries.sto"]
    assert read_manifest(out) == {
        "simulate": ["coordinates.mot", "external_loads.xml", "grf.mot", "summary.json",
                     "timeseries.sto"]
    }
    assert (out / "notes.txt").read_text() == "mine"


def test_a_failed_set_leaves_the_earlier_one_and_no_staging(tmp_path):
    out = tmp_path / "renders"
    out.mkdir()
    (out / "report.md").write_text("old report")
    (out / "fig.png").write_text("old figure")
    with pytest.raises(RuntimeError), OutputSet(out, ["report.md", "fig.png"], True, "r") as st:
        (st / "fig.png").write_text("new figure")
        raise RuntimeError("the clip failed")
    assert (out / "fig.png").read_text() == "old figure"  # no new figure beside the old report
    assert sorted(p.name for p in out.iterdir()) == ["fig.png", "report.md"]


def test_a_new_folder_is_removed_when_its_set_fails(tmp_path):
    out = tmp_path / "a" / "b"
    with pytest.raises(RuntimeError), OutputSet(out, ["x.txt"]) as staging:
        (staging / "x.txt").write_text("x")
        raise RuntimeError
    assert list(tmp_path.iterdir()) == []


NOBODY = 65534  # the unprivileged uid and gid of Debian's and most images' user "nobody"


def _in_child_without_write_rights(work) -> int:
    """Run `work()` in a forked child that cannot write where its user lacks the right: as
    nobody when the tests run as root (root writes into read-only folders), else as the tests'
    own user. Returns the child's exit status: 0 if `work` returned, 3 if it raised."""
    pid = os.fork()
    if pid == 0:  # the child: everything it runs is already imported, so no file is read
        try:
            if os.geteuid() == 0:
                os.setgid(NOBODY)
                os.setuid(NOBODY)
            work()
        except BaseException:
            import traceback

            traceback.print_exc()
            os._exit(3)
        os._exit(0)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status)


def test_staging_sits_inside_the_target_so_a_read_only_parent_works(tmp_path):
    # A folder the user can write (a Docker volume) inside one it cannot: `simulate --out`
    # stages inside the volume, so it works; a staging folder beside it would be refused.
    args = ["--quiet", "simulate", "--engine", "analytic", "--timestep", "0.001", "--out"]
    assert main([*args, str(tmp_path / "warm")]) == 0  # every lazy import done before the fork
    top = tempfile.mkdtemp()  # pytest's tmp_path is closed to other users
    try:
        os.chmod(top, 0o755)
        parent = Path(top) / "ro"
        out = parent / "volume"
        out.mkdir(parents=True)
        if os.geteuid() == 0:
            os.chown(out, NOBODY, NOBODY)
        parent.chmod(0o555)

        def parent_refused_then_simulate():
            with pytest.raises(PermissionError):  # the parent really is read-only here
                (parent / "probe").mkdir()
            assert main([*args, str(out)]) == 0

        assert _in_child_without_write_rights(parent_refused_then_simulate) == 0
        assert sorted(p.name for p in parent.iterdir()) == ["volume"]
        written = ["coordinates.mot", "external_loads.xml", "grf.mot", "summary.json",
                   "timeseries.csv", "timeseries.sto"]
        assert _visible(out) == written
        assert not [p for p in out.iterdir() if p.name.startswith(STAGING_PREFIX)]
    finally:
        Path(top, "ro").chmod(0o755)
        shutil.rmtree(top)


def test_staging_is_inside_the_target(tmp_path):
    # A mount point (a Docker volume) cannot be renamed into from its parent; inside it can.
    with OutputSet(tmp_path / "out", ["a.txt"]) as staging:
        assert staging.parent == tmp_path / "out" and staging.name.startswith(STAGING_PREFIX)
        (staging / "a.txt").write_text("new")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["a.txt"]


def _killed_mid_swap(out, moved):
    """What a swap of a.txt and b.txt killed (SIGKILL) after `moved` of its renames leaves."""
    out.mkdir(exist_ok=True)
    (out / "a.txt").write_text("old a")
    (out / "b.txt").write_text("old b")
    (out / "stale.txt").write_text("old set's file")
    stale = hashlib.sha256(b"old set's file").hexdigest()
    (out / MANIFEST).write_text(json.dumps({"owners": {"job": ["a.txt", "b.txt", "stale.txt"]},
                                            "sha256": {"stale.txt": stale}}))
    staging = out / f"{STAGING_PREFIX}999999999-dead"
    staging.mkdir()
    (staging / "a.txt").write_text("new a")
    (staging / "b.txt").write_text("new b")
    (staging / MANIFEST).write_text(json.dumps({"owners": {"job": ["a.txt", "b.txt"]}}))
    install = ["a.txt", "b.txt", MANIFEST]
    journal = {"staging": staging.name, "install": install, "remove": {"stale.txt": stale}}
    (out / JOURNAL).write_text(json.dumps(journal))
    for name in install[:moved]:
        os.replace(staging / name, out / name)


@pytest.mark.parametrize("moved", [0, 1, 2, 3])
def test_a_swap_killed_part_way_is_rolled_forward_by_the_next_set(tmp_path, moved):
    out = tmp_path / "out"
    _killed_mid_swap(out, moved)
    OutputSet(out, ["other.txt"])  # the next command declaring its set there
    assert (out / "a.txt").read_text() == "new a" and (out / "b.txt").read_text() == "new b"
    assert not (out / "stale.txt").exists()
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "a.txt", "b.txt"]


def test_a_staging_folder_without_a_journal_is_rolled_back(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("old a")
    dead = out / f"{STAGING_PREFIX}999999999-dead"  # killed while writing, before the swap
    dead.mkdir()
    (dead / "a.txt").write_text("half")
    with OutputSet(out, ["b.txt"]) as staging:
        (staging / "b.txt").write_text("b")
    assert (out / "a.txt").read_text() == "old a"
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "b.txt"]


def test_an_undeclared_file_is_refused(tmp_path):
    with pytest.raises(RuntimeError, match="not declared"), OutputSet(tmp_path, ["a"]) as st:
        (st / "b").write_text("b")
    assert list(tmp_path.iterdir()) == []


def test_sigterm_leaves_the_earlier_set_and_no_staging(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("old")
    code = (
        "import sys, time; from pathlib import Path; "
        "from mtc_mujoco.core.transactions import OutputSet\n"
        "with OutputSet(sys.argv[1], ['a.txt'], True, 'job') as staging:\n"
        "    (staging / 'a.txt').write_text('new')\n"
        "    print('ready', flush=True)\n"
        "    time.sleep(60)\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code, str(out)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "ready"
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 128 + signal.SIGTERM
    assert (out / "a.txt").read_text() == "old"
    assert sorted(p.name for p in out.iterdir()) == ["a.txt"]


def test_sigterm_during_reproduce_leaves_nothing_behind(tmp_path):
    out = tmp_path / "job"
    proc = subprocess.Popen(
        [sys.executable, "-m", "mtc_mujoco", "reproduce", "--out", str(out)],
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(4)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) != 0
    assert not out.exists() or [p.name for p in out.iterdir()] == []


def test_sensitivity_checks_its_files_first_and_has_force(tmp_path, capsys):
    args = ["sensitivity", "--range", "body_mass_kg=30:60", "--samples", "2", "--method",
            "morris", "--engine", "analytic"]
    out = tmp_path / "s"
    (out / "sensitivity.csv").mkdir(parents=True)
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "sensitivity.csv is a folder where a result file goes" in err
    assert not (out / "sweep.csv").exists()  # refused before its runs
    (out / "sensitivity.csv").rmdir()
    (out / "sensitivity.png").write_text("someone's plot")
    assert main([*args, "--out", str(out)]) == 2
    assert "sensitivity.png already exists; pass --force" in capsys.readouterr().err
    assert (out / "sensitivity.png").read_text() == "someone's plot"


def test_export_osim_into_a_new_folder(tmp_path):
    pytest.importorskip("opensim")
    path = tmp_path / "new" / "leg.osim"
    assert main(["export-osim", "--out", str(path)]) == 0
    assert path.stat().st_size > 0 and sorted(p.name for p in path.parent.iterdir()) == [
        "leg.osim"
    ]
