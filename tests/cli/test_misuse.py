"""Cross-cutting (one table over every command): misuse, as an unkind user would try it: exit
code, one-line message, no partial output.

Exit codes: 2 for usage errors, 1 for failures at run time. Each case runs the real CLI in-process
(`mtc_mujoco.cli.main`) with --out pointing into a fresh folder, then checks that nothing was
written there.
"""

from __future__ import annotations

import pytest

from mtc_mujoco.cli import main

# (arguments, expected exit code, a piece of the message). "{out}" becomes a fresh folder.
MISUSES = [
    # simulate: choices
    (["simulate", "--engine", "spring"], 2, "invalid choice: 'spring'"),
    (["simulate", "--scenario", "moon"], 2, "invalid choice: 'moon'"),
    (["simulate", "--pivot", "knee"], 2, "invalid choice: 'knee'"),
    (["simulate", "--tendon", "cubic"], 2, "invalid choice: 'cubic'"),
    # simulate: --set
    (["simulate", "--set", "body_mass_kg"], 2, "malformed; write NAME=VALUE"),
    (["simulate", "--set", "=40"], 2, "malformed"),
    (["simulate", "--set", "mass=3"], 2, "unknown parameter 'mass'"),
    (["simulate", "--set", "body_mass_kg=heavy"], 2, "needs a number"),
    (["simulate", "--set", "body_mass_kg=nan"], 2, "body_mass_kg must be finite"),
    (["simulate", "--set", "body_mass_kg=inf"], 2, "body_mass_kg must be finite"),
    (["simulate", "--set", "body_mass_kg=0"], 2, "body_mass_kg must be > 0"),
    (["simulate", "--set", "muscle_compliance_m_per_N=-0.1"], 2, "must be > 0"),
    (["simulate", "--set", "tendon_quadratic_stiffness_N_per_m2=0"], 2, "must be > 0"),
    (["simulate", "--set", "force_frequency_rad_per_s=0"], 2, "must be > 0"),
    (["simulate", "--set", "toe_to_heel_m=0.1"], 2, "heel lies beyond the ankle"),
    (["simulate", "--set", "force_amplitude_N=5000", "--duration", "1"], 2, "a muscle cannot push"),
    (["simulate", "--set", "force_amplitude_N=-1"], 2, "force_amplitude_N must be >= 0"),
    (["simulate", "--set", "tendon_law=cubic"], 2, "tendon_law must be one of"),
    # simulate: duration and step
    (["simulate", "--duration", "0"], 2, "--duration must be a positive number"),
    (["simulate", "--duration", "-1"], 2, "--duration must be a positive number"),
    (["simulate", "--duration", "nan"], 2, "--duration must be a positive number"),
    (["simulate", "--duration", "60"], 2, "exceeds the limit of 10 s"),
    (["simulate", "--timestep", "0"], 2, "--timestep must be a positive number"),
    (["simulate", "--duration", "0.1", "--timestep", "1"], 2, "longer than the duration"),
    (["simulate", "--engine", "analytic", "--duration", "1e-9"], 2, "longer than the duration"),
    (
        ["simulate", "--engine", "mujoco", "--set", "paper_junction_mass_kg=1e-9"],
        2,
        "steps, more than",
    ),
    (
        ["simulate", "--engine", "mujoco", "--set", "junction_mass_kg=0.1"],
        2,
        "junction_mass_kg is not read by the paper scenario",
    ),
    (["simulate", "--engine", "analytic", "--timestep", "1e-8"], 2, "steps, more than"),
    (["simulate", "--duration", "10", "--timestep", "1e-6"], 2, "steps, more than"),
    (["simulate", "--engine", "mujoco", "--timestep", "0.004"], 2, "above the stability bound"),
    # simulate: engine and reading combinations
    (["simulate", "--engine", "mujoco", "--pivot", "ankle"], 2, "toe-pivot mechanism"),
    (["simulate", "--engine", "analytic", "--scenario", "free"], 2, "free scenario runs on"),
    # compare
    (["compare", "--scenario", "free", "--set", "initial_foot_angle_rad=-1"], 2, "[-pi/4"),
    (["compare", "--set", "body_mass_kg=-1"], 2, "body_mass_kg must be > 0"),
    (["compare", "--timestep", "0.005"], 2, "above the stability bound"),
    # render (checked before any run; --out is a clip file)
    (["render", "--camera", "top", "--out", "{out}/c.mp4"], 2, "unknown camera 'top'; choose one"),
    (["render", "--size", "640by360", "--out", "{out}/c.mp4"], 2, "--size"),
    (["render", "--size", "4000x3000", "--out", "{out}/c.mp4"], 2, "1920x1080"),
    (["render", "--fps", "0", "--out", "{out}/c.mp4"], 2, "--fps"),
    (["render", "--slowmo", "-2", "--out", "{out}/c.mp4"], 2, "--slowmo"),
    (["render", "--out", "{out}/c.avi"], 2, "extension"),
    (["render", "--scenario", "moon", "--out", "{out}/c.mp4"], 2, "invalid choice: 'moon'"),
    # report
    (["report", "--out", "/proc/mtc_mujoco_report"], 2, "is a system folder"),
    (["report", "--clip-size", "12", "--out", "{out}"], 2, "--clip-size '12' is not WIDTHxHEIGHT"),
    # sweep
    (["sweep", "--grid", "body_mass_kg=1:2", "--out", "{out}"], 2, "body_mass_kg=1:2"),
    (["sweep", "--grid", "body_mass_kg=1:2:0", "--out", "{out}"], 2, "at least 1"),
    (["sweep", "--grid", "mass=1,2", "--out", "{out}"], 2, "unknown parameter 'mass'"),
    (["sweep", "--grid", "body_mass_kg=-1,40", "--out", "{out}"], 2, "body_mass_kg must be > 0"),
    (
        ["sweep", "--engine", "spring", "--grid", "body_mass_kg=40", "--out", "{out}"],
        2,
        "'spring'",
    ),
    # results checked on what runs and is written: finite, the model's invariants, or refused
    (
        ["simulate", "--engine", "bondgraph", "--scenario", "free"]
        + ["--set", "toe_to_heel_m=0.1500001"],
        1,
        "no stance phase",
    ),
    (["simulate", "--engine", "mujoco", "--set", "body_mass_kg=1e-6"], 2, "foot's own weight"),
    (
        ["simulate", "--engine", "mujoco", "--scenario", "free"]
        + ["--set", "toe_to_ankle_m=0.001"],
        1,
        "energy bookkeeping does not close",
    ),
    (
        ["simulate", "--engine", "mujoco", "--scenario", "free"]
        + [
            "--set",
            "initial_foot_angle_rad=-0.78",
            "--set",
            "initial_body_velocity_m_per_s=-1",
        ],
        1,
        "foot angle reached",
    ),
    (
        ["simulate", "--engine", "mujoco", "--scenario", "free"]
        + ["--set", "toe_to_heel_m=0.1500001"],
        1,
        "levers further from degenerate",
    ),
    # limits on the resolved run, defaults included
    (["simulate", "--set", "force_frequency_rad_per_s=1e-3"], 2, "default window pi/omega"),
    (["simulate", "--set", "force_frequency_rad_per_s=1e-3"], 2, "give --duration of at most"),
    # the Hill muscle's graph runs on the numeric engine (~0.5 ms a sample): 2e6 samples, ~17 min
    (
        ["simulate", "--muscle", "hill", "--duration", "10", "--timestep", "5e-6"],
        2,
        "would take about",
    ),
    # options: conflicts refused, only the command's own options named
    (["simulate", "--set", "body_mass_kg=50", "--set", "body_mass_kg=60"], 2, "given twice"),
    (["simulate", "--tendon", "linear", "--set", "tendon_law=quadratic"], 2, "disagree"),
    (
        ["simulate", "--scenario", "free", "--counter-movement"]
        + ["--set", "initial_foot_angle_rad=-0.1"],
        2,
        "drop it or --set initial_foot_angle_rad",
    ),
    (["compare", "--duration", "1"], 2, "unrecognized arguments: --duration"),
    (["report", "--no-clip", "--clip-format", "mp4", "--out", "{out}"], 2, "or --no-clip"),
    (["timestep-study", "--timesteps", ""], 2, "--timesteps is empty"),
    (["integrator-study", "--integrators", ",", "--out", "{out}"], 2, "--integrators is empty"),
    (["render-bench", "--backends", ","], 2, "--backends is empty"),
    (
        # 200 free bond-graph variants of a 10 s window: 1e5 samples at ~0.3 ms, ~30 s each,
        # over an hour in all
        ["sweep", "--engine", "bondgraph", "--scenario", "free", "--duration", "10"]
        + ["--grid", "body_mass_kg=30:60:200", "--out", "{out}"],
        2,
        "pass --allow-long",
    ),
    # other commands
    (["bench", "--repeats", "0"], 2, "--repeats 0 must be at least 1"),
    (["timestep-study", "--timesteps", "fast"], 2, "must be comma-separated seconds"),
    (["graph", "--pivot", "hip"], 2, "invalid choice: 'hip'"),
    (["launch"], 2, "invalid choice: 'launch'"),
]


@pytest.mark.parametrize("args, code, message", MISUSES, ids=lambda v: str(v)[:60])
def test_misuse_is_refused(tmp_path, capsys, args, code, message):
    out = tmp_path / "out"
    if args[0] == "simulate":
        args = [*args, "--out", str(out)]
    args = [a.replace("{out}", str(out)) for a in args]
    try:
        returned = main(args)
    except SystemExit as exit_:  # argparse's own usage errors
        returned = exit_.code
    captured = capsys.readouterr()
    assert returned == code
    assert message in captured.err
    assert "Traceback" not in captured.err
    assert not out.exists()


def test_output_folder_problems_are_refused(tmp_path, capsys):
    a_file = tmp_path / "file"
    a_file.write_text("not a folder")
    cases = [
        (["simulate", "--out", str(a_file)], "is a file; name a folder"),
        (["simulate", "--out", str(a_file / "below")], "lies under the file"),
        (["simulate", "--out", "/proc/mtc_mujoco"], "is a system folder"),
        (["reproduce", "--out", "/proc/mtc_mujoco"], "is a system folder"),
    ]
    for args, message in cases:
        assert main(args) == 2
        assert message in capsys.readouterr().err
    assert a_file.read_text() == "not a folder"


def test_existing_results_are_kept_without_force(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--engine", "analytic", "--out", str(out)]) == 0
    before = (out / "summary.json").read_text()
    assert main(["simulate", "--engine", "analytic", "--tendon", "linear", "--out", str(out)]) == 2
    assert "already exists; pass --force" in capsys.readouterr().err
    assert (out / "summary.json").read_text() == before
    assert (
        main(
            ["simulate", "--engine", "analytic", "--tendon", "linear", "--out", str(out), "--force"]
        )
        == 0
    )
    assert '"tendon_law": "linear"' in (out / "summary.json").read_text()


def test_a_diverging_run_is_caught():
    # Bypass the up-front bound: a 2 ms step is twice the explicit limit 2/omega (1 ms) and
    # MuJoCo's state blows up; the run must stop with the fix, not hand out numbers.
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.core.plan import RunPlan
    from mtc_mujoco.engines.mujoco.batch import run_on_models
    from mtc_mujoco.engines.mujoco.model import build_model

    # (the 0.05 kg bead of the free scenario, set explicitly: the paper default is 0.5 kg)
    params = Parameters(paper_junction_mass_kg=0.05)
    model = build_model("paper", params, timestep_s=2e-3)
    plan = RunPlan("paper", "mujoco", params, 0.6, 2e-3, timestep_given=True)  # bound bypassed
    row = run_on_models([plan], [model])[0]
    assert row.summary is None
    assert row.error.startswith("MuJoCo diverged near t = ")
    assert "use a smaller timestep_s" in row.error


def test_a_failed_comparison_exits_1(capsys):
    # A 50 kg muscle-tendon junction is no longer the graph's massless node: its axial mode
    # (~50 rad/s) is no longer fast against Eq. 1's 5.5 rad/s. A run-time failure, exit 1.
    assert main(["compare", "--set", "paper_junction_mass_kg=50"]) == 1
    captured = capsys.readouterr()
    assert "outside tolerance" in captured.err and "FAIL" in captured.out


def test_a_missing_ffmpeg_is_named_before_any_run(tmp_path):
    # Hide both encoders for real: an empty PATH and imageio_ffmpeg blocked from importing.
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['imageio_ffmpeg'] = None; "
        "from mtc_mujoco.cli import main; "
        f"sys.exit(main(['render', '--out', {str(tmp_path / 'c.mp4')!r}]))"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env={"PATH": ""}, timeout=120
    )
    assert proc.returncode == 1
    assert "pip install imageio-ffmpeg" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not any(tmp_path.iterdir())


def test_an_existing_clip_is_kept_without_force(tmp_path, capsys):
    clip = tmp_path / "c.gif"
    clip.write_bytes(b"earlier clip")
    assert main(["render", "--out", str(clip)]) == 2
    assert "already exists; pass --force" in capsys.readouterr().err
    assert clip.read_bytes() == b"earlier clip"


def test_an_unwritable_cache_is_named_and_the_work_still_done(tmp_path):
    # matplotlib's cache folder cannot be created (/proc refuses it even to root): matplotlib
    # falls back to a temporary one and says which variable fixes it; the plot is still written.
    import os
    import subprocess
    import sys

    env = {**os.environ, "MPLCONFIGDIR": "/proc/mtc_mujoco_mpl"}
    out = tmp_path / "sweep"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mtc_mujoco",
            "sweep",
            "--grid",
            "body_mass_kg=40,50",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "MPLCONFIGDIR" in proc.stderr
    assert (out / "sweep_tendon_force_peak_N.png").stat().st_size > 1000
