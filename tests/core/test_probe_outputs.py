"""A hostile probe of output sets: nothing deleted outside --out, nothing the package did not
write, no half-read set, one writer per folder."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mtc_mujoco.cli.main import main
from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.results import load
from mtc_mujoco.core.transactions import JOURNAL, MANIFEST, STAGING_PREFIX, OutputSet, write_set

SIMULATE = ["simulate", "--engine", "analytic", "--timestep", "0.001", "--format", "csv"]


def _one_line(capsys) -> str:
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def _victim(tmp_path: Path) -> Path:
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "thesis.tex").write_text("years of work")
    (tmp_path / "victim.txt").write_text("mine")
    return victim


def _untouched(tmp_path: Path) -> None:
    assert (tmp_path / "victim" / "thesis.tex").read_text() == "years of work"
    assert (tmp_path / "victim.txt").read_text() == "mine"


def _journals(tmp_path: Path) -> list:
    victim = str(tmp_path / "victim")
    dead = f"{STAGING_PREFIX}999999999-x"
    return [
        {"staging": "../victim", "install": [], "remove": {}},
        {"staging": victim, "install": [], "remove": {}},
        {"staging": "", "install": [], "remove": {}},
        {"staging": ".", "install": [], "remove": {}},
        {"staging": dead, "install": [], "remove": {"../victim.txt": "0" * 64}},
        {"staging": dead, "install": [], "remove": [victim + ".txt"]},
        {"staging": dead, "install": ["../victim/thesis.tex"], "remove": {}},
        {"staging": dead, "install": []},
        [],
        None,
        "staging",
    ]


JOURNAL_CASES = range(11)


@pytest.mark.parametrize("case", JOURNAL_CASES)
def test_a_journal_naming_anything_outside_its_set_is_refused_on_the_command_line(
        tmp_path, capsys, case):
    _victim(tmp_path)
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("the user's notes")
    (out / JOURNAL).write_text(json.dumps(_journals(tmp_path)[case]))
    assert main([*SIMULATE, "--out", str(out)]) == 2
    line = _one_line(capsys)
    assert f"{JOURNAL} is not a swap journal the package wrote" in line and "delete it" in line
    _untouched(tmp_path)
    assert (out / "notes.txt").read_text() == "the user's notes"
    assert sorted(p.name for p in out.iterdir()) == [JOURNAL, "notes.txt"]  # nothing written


@pytest.mark.parametrize("case", JOURNAL_CASES)
def test_a_journal_naming_anything_outside_its_set_is_refused_in_the_api(tmp_path, case):
    _victim(tmp_path)
    out = tmp_path / "o"
    out.mkdir()
    (out / JOURNAL).write_text(json.dumps(_journals(tmp_path)[case]))
    with pytest.raises(ArgumentError, match="is not a swap journal the package wrote"):
        write_set(out, {"a.txt": "a"}, force=True, owner="job")
    _untouched(tmp_path)
    assert sorted(p.name for p in out.iterdir()) == [JOURNAL]


@pytest.mark.parametrize("names", [["../victim.txt"], ["/etc/passwd"], ["a/../../victim.txt"],
                                   "not a list"])
def test_a_manifest_naming_a_file_outside_its_set_is_refused(tmp_path, capsys, names):
    _victim(tmp_path)
    out = tmp_path / "o"
    assert main([*SIMULATE, "--out", str(out)]) == 0
    capsys.readouterr()
    (out / MANIFEST).write_text(json.dumps({"owners": {"simulate": names}}))
    assert main([*SIMULATE, "--out", str(out), "--force"]) == 2
    assert f"{MANIFEST} is not a manifest of output files the package wrote" in _one_line(capsys)
    _untouched(tmp_path)


def test_a_manifest_entry_through_a_link_out_of_the_set_is_refused(tmp_path):
    victim = _victim(tmp_path)
    out = tmp_path / "o"
    out.mkdir()
    (out / "runs").symlink_to(victim)
    (out / MANIFEST).write_text(json.dumps({"owners": {"job": ["runs/thesis.tex"]}}))
    with pytest.raises(ArgumentError, match="through a link"):
        write_set(out, {"a.txt": "a"}, force=True, owner="job")
    _untouched(tmp_path)


def test_a_file_listed_in_the_manifest_but_changed_since_is_kept(tmp_path):
    # The next set of an owner removes what it no longer writes only while the file still holds
    # what it wrote: an edited file, or a name the user added to the manifest, is the user's.
    out = tmp_path / "o"
    write_set(out, {"a.txt": "a", "b.txt": "b"}, owner="job")
    (out / "b.txt").write_text("the user's edit")
    (out / "notes.txt").write_text("the user's notes")
    record = json.loads((out / MANIFEST).read_text())
    record["owners"]["job"].append("notes.txt")
    record["sha256"]["notes.txt"] = hashlib.sha256(b"something else").hexdigest()
    (out / MANIFEST).write_text(json.dumps(record))
    write_set(out, {"a.txt": "a2"}, force=True, owner="job")
    assert (out / "b.txt").read_text() == "the user's edit"
    assert (out / "notes.txt").read_text() == "the user's notes"
    # what the owner wrote and no one changed is removed with its set
    write_set(out, {"c.txt": "c"}, force=True, owner="job")
    assert not (out / "a.txt").exists()


def test_a_staging_named_folder_that_is_a_link_is_never_followed(tmp_path):
    victim = _victim(tmp_path)
    out = tmp_path / "o"
    out.mkdir()
    (out / f"{STAGING_PREFIX}999999999-x").symlink_to(victim)
    write_set(out, {"a.txt": "a"})
    _untouched(tmp_path)


def _run_texts(amplitude_N: float) -> dict[str, str]:
    import mtc_mujoco

    result = mtc_mujoco.simulate(engine="analytic", timestep_s=1e-3, force_amplitude_N=amplitude_N)
    return result.files(("csv",))


def _killed_mid_swap(out: Path, prefix: str = "") -> None:
    """`out` holding a run (Eq. 1's amplitude 1300 N) under `prefix`, whose next swap (1000 N)
    was killed after renaming summary.json only."""
    write_set(out, {prefix + k: v for k, v in _run_texts(1300.0).items()}, owner="job")
    dead = out / f"{STAGING_PREFIX}999999999-dead"
    install = []
    for name, text in _run_texts(1000.0).items():
        (dead / (prefix + name)).parent.mkdir(parents=True, exist_ok=True)
        (dead / (prefix + name)).write_text(text)
        install.append(prefix + name)
    (out / JOURNAL).write_text(json.dumps({"staging": dead.name, "install": install,
                                           "remove": {}}))
    os.replace(dead / prefix / "summary.json", out / prefix / "summary.json")  # the kill


@pytest.mark.parametrize("prefix", ["", "mujoco_free/"])
def test_a_reader_finishes_a_stopped_swap_before_it_reads(tmp_path, prefix):
    # prefix: a run folder inside a bigger set (reproduce's), whose journal is in the set's
    out = tmp_path / "o"
    _killed_mid_swap(out, prefix)
    result = load(out / prefix)
    assert result.summary["parameters"]["force_amplitude_N"] == 1000.0
    # the time series is the new run's too: its peak is the new summary's (the same numbers)
    assert max(result.timeseries["tendon_force_N"]) == result.summary["tendon_force_peak_N"]
    assert not (out / JOURNAL).exists()


def _holding_writer(out: Path) -> subprocess.Popen:
    """Another process holding an output set of `out` open (its work under way)."""
    code = (
        "import sys, time\n"
        "from mtc_mujoco.core.transactions import OutputSet\n"
        "with OutputSet(sys.argv[1], ['x.txt'], True, 'other'):\n"
        "    print('ready', flush=True)\n"
        "    time.sleep(60)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(out)], stdout=subprocess.PIPE,
                            text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc


def test_a_second_writer_of_a_folder_is_refused_in_one_line(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    proc = _holding_writer(out)
    try:
        assert main([*SIMULATE, "--out", str(out)]) == 1
        assert f"another mtc-mujoco command is writing into {out}" in _one_line(capsys)
        with pytest.raises(RunFailure, match="another mtc-mujoco command is writing"):
            OutputSet(out, ["summary.json"])
    finally:
        proc.kill()
        proc.wait()
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == []
    assert main([*SIMULATE, "--out", str(out)]) == 0  # the lock ends with its process


def test_a_folder_made_by_two_writers_at_once_keeps_one_set(tmp_path, capsys):
    # Neither found the folder when it declared its set; the second to make it is refused at
    # the swap rather than replacing the first's files unasked.
    out = tmp_path / "o"
    first, second = OutputSet(out, ["a.txt"]), OutputSet(out, ["a.txt"])
    with first as staging:
        (staging / "a.txt").write_text("first")
    with pytest.raises(ArgumentError, match="a.txt already exists"), second as staging:
        (staging / "a.txt").write_text("second")
    assert (out / "a.txt").read_text() == "first"


def _system_outs(tmp_path: Path) -> list[tuple[Path, str]]:
    link = tmp_path / "etc_link"
    link.symlink_to("/etc")
    package = Path(mtc_mujoco_dir())
    return [
        (Path("/"), "is a system folder"),
        (Path("/dev"), "is a system folder"),
        (Path("/proc/self"), "is a system folder"),
        (link, "is a system folder (it resolves to /etc)"),
        (link / "new", "is a system folder (it resolves to /etc/new)"),
        (package, "lies in the package's own folder"),
        (package / "renders", "lies in the package's own folder"),
    ]


def mtc_mujoco_dir() -> str:
    import mtc_mujoco

    return os.path.dirname(os.path.abspath(mtc_mujoco.__file__))


@pytest.mark.parametrize("case", range(7))
def test_system_folders_and_the_package_s_own_are_never_written_into(tmp_path, capsys, case):
    out, message = _system_outs(tmp_path)[case]
    before = sorted(os.listdir(out)) if out.is_dir() else None
    assert main([*SIMULATE, "--out", str(out)]) == 2
    assert message in _one_line(capsys)
    with pytest.raises(ArgumentError, match=message.split(" (")[0]):
        write_set(out, {"a.txt": "a"})
    assert (sorted(os.listdir(out)) if out.is_dir() else None) == before


def test_a_user_s_file_in_a_run_folder_of_a_bigger_set_survives_its_force(tmp_path):
    # reproduce's set: run folders inside the output folder; a rerun with --force (here one
    # run folder fewer, as without OpenSim) keeps what the user put into any of them
    out = tmp_path / "r"
    runs = {f"{run}/{name}": f"{run} {name}\n" for run in ("mujoco_free", "opensim_paper")
            for name in ("summary.json", "timeseries.csv")}
    write_set(out, {**runs, "report.md": "report\n"}, owner="reproduce")
    for run in ("mujoco_free", "opensim_paper"):
        (out / run / "my_analysis.txt").write_text("mine")
    kept = {k: v.replace("\n", " again\n") for k, v in runs.items() if "mujoco" in k}
    write_set(out, {**kept, "report.md": "report again\n"}, force=True, owner="reproduce")
    for run in ("mujoco_free", "opensim_paper"):
        assert (out / run / "my_analysis.txt").read_text() == "mine"
    assert not (out / "opensim_paper" / "summary.json").exists()  # the set's own, removed
    assert (out / "mujoco_free" / "summary.json").read_text() == "mujoco_free summary.json again\n"
