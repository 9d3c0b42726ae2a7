"""Messages from one source, for the caller (root cause: messages named API parameters and options
a command lacks): every refusal of every subcommand names only that subcommand's own options,
spelled as on the command line, and an API refusal names no command-line option.

The probe is built from the parser: each option of each subcommand gets bad values (numbers out
of range or malformed, unknown choices, empty lists), and each command gets the refusals that
need a pair of options (conflicts) or a run (fields the run does not read, limits on the
resolved run). Every `--token` in the message must be one of the subcommand's options as the
parser lists them, and no API spelling (`timestep_s`, `duration_s`, ...) may appear.
"""

from __future__ import annotations

import argparse
import inspect
import math
import re

import pytest

from mtc_mujoco.cli.main import build_parser, main, option_string
from mtc_mujoco.core.parameters import field_names

# Arguments that make each subcommand's run quick and its outputs go to a fresh folder, so a bad
# value added to them is the only thing wrong.
BASE = {
    "simulate": ["--engine", "analytic"],
    "export-osim": ["--out", "{out}/model.osim"],
    "compare": [],
    "graph": [],
    "timestep-study": [],
    "reproduce": ["--out", "{out}"],
    "render": ["--out", "{out}/clip.gif"],
    "render-bench": [],
    "view": [],
    "figures": ["--out", "{out}"],
    "report": ["--out", "{out}"],
    "sweep": ["--engine", "analytic", "--grid", "body_mass_kg=30,40", "--out", "{out}"],
    "bench": [],
    "integrator-study": ["--out", "{out}"],
    "sensitivity": ["--engine", "analytic", "--range", "body_mass_kg=30:50", "--samples", "2",
                    "--out", "{out}"],
    "bead-study": [],
    "hill-step-study": [],
    "fit": ["--data", "{data}", "--column", "tendon_force_N", "--output", "tendon_force_N",
            "--range",
            "force_amplitude_N=500:1200", "--engine", "analytic", "--timestep=0.001",
            "--starts=0", "--out", "{out}"],
    "optimize": ["--no-replay", "--no-clip", "--out", "{out}"],
    "estimate": ["--data", "{data}", "--column", "toe_reaction_force_N", "--engine",
                 "analytic", "--scenario", "paper", "--starts=0", "--out", "{out}"],
    "kawakami": ["--preset", "in-vivo", "--no-band", "--out", "{out}"],
    "jump-metrics": ["--data", "{data}", "--column", "toe_reaction_force_N", "--out", "{out}"],
}
# A drive table: Eq. 1's force every 10 ms over its half period
DRIVE = "time_s,muscle_force_N\n" + "".join(
    f"{0.01 * i:.2f},{1300 + 1300 * math.sin(5.5 * 0.01 * i):.3f}\n" for i in range(58)
)
# The recording fit and estimate read: Eq. 1's tendon force, and a toe force, every 10 ms
DATA = "time_s,tendon_force_N,toe_reaction_force_N\n" + "".join(
    f"{0.01 * i:.2f},{1300 + 1300 * math.sin(5.5 * 0.01 * i):.3f},{400 + 10 * i}\n"
    for i in range(57)
)
# Bad values by the option's type (given as --option=VALUE, so a negative number is a value)
FLOAT_VALUES = ("nan", "-1", "0", "1e300", "5e-324")
INT_VALUES = ("-1", "0", "1.5", "1" + "0" * 400)
# Bad values of options whose values are text, by option
TEXT_VALUES = {
    "--timesteps": ("", "fast", "0.001,-1", "1e300", "5e-324", "1e-320,0.001"),
    "--integrators": (",", "leapfrog"),
    "--size": ("640by360", "0x0", "4000x3000", "1" + "0" * 400 + "x360"),
    "--clip-size": ("12", "99999x270"),
    "--backends": (",", "vulkan"),
    "--camera": ("top",),
    "--plot": ("no_such_output",),
    "--dask": ("local:0", "local:1" + "0" * 400, "udp://nowhere"),
    "--method": ("fast99",),
    "--outputs": (",", "no_such_key"),
    "--column": ("no_such_column",),
    "--output": ("no_such_output",),
    "--weights": ("no_such_column",),
    "--window": ("1:0", "x", "0:1e300"),
    "--format": ("tiff", ","),
    "--drive-column": ("no_such_column",),
    "--engines": (",", "vulkan"),
    "--preset": ("invivo",),
}
# An option whose bad value is a file or folder in the wrong place, made by the test
PATH_OPTIONS = ("--out", "--data", "--fit", "--drive")
# Options that can only be probed in combination (CASES below) or are plain flags
FLAGS_AND_COMBINED = {"--set", "--grid", "--range", "--counter-movement", "--force",
                      "--allow-long", "--latex", "--overlay", "--clip", "--close-at-end",
                      "--quick", "--seed", "--start", "--flip-sign", "--replay",
                      "--allow-counter-movement", "--band", "--graph",
                      "--profile", "--rest-start", "--strict",
                      "--param"}  # refused on every command: test_grammar.py
# Values valid for an option and so not bad: a seed of 0 is the default
VALID = {"--seed": {"0", "1" + "0" * 400}, "--batch": {"1" + "0" * 400},
         "--starts": {"0"}, "--max-evaluations": {"1" + "0" * 400}, "--bootstrap": {"0"},
         "--time-zero": {"-1", "0", "5e-324"}, "--window": {"0:1e300"},
         "--platform": {"-1", "0", "1" + "0" * 400},  # the CSV here has no platforms
         # an excitation floored at the minimum activation; an onset from the start on
         "--cm-low-excitation": {"0", "5e-324"}, "--cm-onset": {"0", "5e-324"}}

# Refusals that need more than one bad value: (subcommand, extra arguments)
CASES = [
    ("simulate", ["--set", "plate_inertia_kg_m2=1"]),  # no such field
    ("simulate", ["--set", "force_plate_inertia_kg_m2=1"]),  # not read by the closed form
    ("simulate", ["--set", "body_mass_kg"]),
    ("simulate", ["--set", "body_mass_kg=1e300"]),
    ("simulate", ["--set", "force_frequency_rad_per_s=1e-3"]),  # default window too long
    ("simulate", ["--set", "tendon_law=cubic"]),
    ("simulate", ["--tendon", "linear", "--set", "tendon_law=quadratic"]),
    ("simulate", ["--muscle", "hill", "--set", "muscle_model=eq1"]),
    ("simulate", ["--set", "body_mass_kg=50", "--set", "body_mass_kg=60"]),
    ("simulate", ["--counter-movement"]),  # the paper scenario
    ("simulate", ["--scenario", "free", "--engine", "bondgraph", "--counter-movement",
                  "--set", "initial_foot_angle_rad=-0.1"]),
    ("simulate", ["--force"]),
    ("simulate", ["--format", "csv"]),
    ("simulate", ["--engine", "mujoco", "--pivot", "ankle"]),
    ("simulate", ["--engine", "mujoco", "--timestep=0.004"]),
    ("simulate", ["--duration=0.1", "--timestep=1"]),
    ("simulate", ["--timestep=1e-9"]),
    ("simulate", ["--engine", "bondgraph", "--scenario", "free",
                  "--set", "initial_body_velocity_m_per_s=1e200"]),
    ("export-osim", ["--set", "force_frequency_rad_per_s=1e-3"]),
    ("export-osim", ["--set", "body_mass_kg=-1"]),
    ("export-osim", ["--scenario", "free", "--set", "initial_body_velocity_m_per_s=100"]),
    ("compare", ["--set", "force_frequency_rad_per_s=1e-3"]),
    ("compare", ["--timestep=1e-9"]),
    ("compare", ["--timestep=0.005"]),
    ("compare", ["--set", "paper_junction_mass_kg=1e-9"]),
    ("graph", ["--scenario", "free", "--pivot", "ankle"]),
    ("render", ["--set", "force_frequency_rad_per_s=1e-3"]),
    ("render", ["--duration=0.001", "--fps=240", "--slowmo=1"]),
    ("render", ["--set", "junction_mass_kg=0.1"]),
    ("view", ["--set", "force_frequency_rad_per_s=1e-3"]),
    ("view", ["--set", "force_plate_inertia_kg_m2=1", "--scenario", "free"]),
    ("report", ["--no-clip", "--clip-format", "mp4"]),
    ("sweep", ["--set", "body_mass_kg=50"]),  # swept and set
    ("sweep", ["--set", "force_frequency_rad_per_s=1e-3"]),
    ("sweep", ["--grid", "force_frequency_rad_per_s=1e-3,5.5"]),
    ("sweep", ["--grid", "body_mass_kg=1:2"]),
    ("sweep", ["--grid", "body_mass_kg=1:2:0"]),
    ("sweep", ["--grid", "body_mass_kg=30:40:1000000"]),
    ("sweep", ["--grid", "nosuch=1,2"]),
    ("sweep", ["--timestep=1e-9"]),
    ("sweep", ["--engine", "bondgraph", "--scenario", "free", "--duration=10",
               "--grid", "body_weight_N=300:600:200"]),
    ("sensitivity", ["--range", "body_mass_kg=50:30"]),
    ("sensitivity", ["--range", "body_mass_kg=30:50"]),  # twice
    ("sensitivity", ["--range", "tendon_law=1:2"]),
    ("sensitivity", ["--samples=3"]),
    ("sensitivity", ["--samples=1048576"]),
    ("sensitivity", ["--seed=-1"]),
    ("sensitivity", ["--set", "force_frequency_rad_per_s=1e-3"]),
    ("sensitivity", ["--range", "force_frequency_rad_per_s=1e-3:1e-2"]),
    ("sensitivity", ["--timestep=1e-9"]),
    ("sensitivity", ["--engine", "bondgraph", "--scenario", "free", "--timestep=1e-5",
                     "--samples=256"]),  # over an hour
    ("fit", ["--start", "force_amplitude_N=5000"]),
    ("fit", ["--start", "force_amplitude_N"]),
    ("fit", ["--set", "force_amplitude_N=900"]),  # fitted and set
    ("estimate", ["--fit", "{out}", "--range", "force_amplitude_N=500:1200"]),
    ("simulate", ["--drive", "{drive}", "--set", "force_offset_N=1400"]),  # not read
    ("simulate", ["--drive", "{drive}", "--drive-column", "no_such_column"]),
    ("simulate", ["--drive", "{drive}", "--duration=10"]),  # beyond the table
    ("sweep", ["--drive", "{drive}", "--grid", "force_offset_N=1400,1500"]),
    ("compare", ["--drive", "{drive}", "--drive-kind", "activation_1"]),
    ("simulate", ["--hill-activation", "excitation"]),  # the Eq. 1 muscle
    ("simulate", ["--muscle", "hill", "--hill-activation", "maximal",
                  "--set", "hill_activation=derived"]),
    ("hill-step-study", ["--timesteps", "1e-9"]),
    ("timestep-study", ["--timesteps", "1e-9"]),
    ("integrator-study", ["--timesteps", "1e-9"]),
]


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _options(parser: argparse.ArgumentParser) -> set[str]:
    """The parser's own --options, and those of the program that every command has (--debug)."""
    own = {s for a in parser._actions for s in a.option_strings if s.startswith("--")}
    return own | {s for a in build_parser()._actions for s in a.option_strings
                  if s.startswith("--") and s != "--help"}


def _bad_values(action: argparse.Action) -> tuple[str, ...]:
    option = option_string(action)
    if action.choices is not None:
        values: tuple[str, ...] = ("nope",)
    elif action.type is float:
        values = FLOAT_VALUES
    elif action.type is int:
        values = INT_VALUES
    else:
        values = TEXT_VALUES.get(option, ())
    return tuple(v for v in values if v not in VALID.get(option, ()))


def _probe() -> list[tuple[str, list[str]]]:
    cases = []
    for command, parser in _subparsers().items():
        for action in parser._actions:
            if not action.option_strings or action.dest == "help":
                continue
            option = option_string(action)
            for value in _bad_values(action):
                cases.append((command, [f"{option}={value}"]))
            if option in PATH_OPTIONS:
                cases.append((command, [option, "{file}"]))
    return cases + CASES


def test_the_probe_covers_every_subcommand_and_option():
    # A new subcommand or option needs its bad inputs here (a probe that skips one proves
    # nothing about it).
    subparsers = _subparsers()
    assert set(subparsers) == set(BASE)
    probed = {(c, a.split("=")[0]) for c, args in _probe() for a in args if a.startswith("--")}
    for command, parser in subparsers.items():
        for action in parser._actions:
            if not action.option_strings or action.dest == "help":
                continue
            option = option_string(action)
            assert option in FLAGS_AND_COMBINED or (command, option) in probed, (command, option)


def _api_only_names() -> set[str]:
    """Argument names of the Python API that the command line spells otherwise (duration_s is
    --duration): those of the API's entry points, less the Parameters fields."""
    from mtc_mujoco.core.spec import RunSpec
    from mtc_mujoco.engines.registry import make_plan
    from mtc_mujoco.engines.simulate import simulate
    from mtc_mujoco.outputs.clip_options import ClipOptions, ViewOptions
    from mtc_mujoco.outputs.rendering import render_clip
    from mtc_mujoco.outputs.viewer import view
    from mtc_mujoco.studies.compare.engines import compare
    from mtc_mujoco.studies.compare.options import CompareOptions
    from mtc_mujoco.studies.sensitivity.analysis import run_sensitivity
    from mtc_mujoco.studies.sensitivity.options import SensitivityOptions
    from mtc_mujoco.studies.sweep.options import SweepOptions
    from mtc_mujoco.studies.sweep.run import run_sweep

    names = set()
    for function in (make_plan, simulate, render_clip, view, compare, run_sensitivity, run_sweep):
        names |= {n for n in inspect.signature(function).parameters if "_" in n}
    # the entries' keyword fields: the run specification's and the options objects'
    for options in (RunSpec, SweepOptions, SensitivityOptions, CompareOptions, ClipOptions,
                    ViewOptions):
        names |= {n for n in options.field_names() if "_" in n}
    return names - set(field_names())


OPTION = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")
# A list of valid values ("choose from timestep_s, duration_s, ...": the summary's keys) names
# no argument
LISTED = re.compile(r"(choose from|choose one of|valid names:)[^;]*")


@pytest.mark.slow
def test_every_refusal_names_only_options_the_command_has(tmp_path, capsys):
    subparsers = _subparsers()
    api_only = _api_only_names()
    assert {"duration_s", "timestep_s", "counter_movement"} <= api_only
    a_file = tmp_path / "a_file"
    a_file.write_text("not a folder")
    data = tmp_path / "trace.csv"
    data.write_text(DATA)
    drive = tmp_path / "drive.csv"
    drive.write_text(DRIVE)
    faults = []
    for i, (command, extra) in enumerate(_probe()):
        out = tmp_path / f"out{i}"
        argv = [command, *BASE[command], *extra]
        argv = [a.replace("{out}", str(out)).replace("{file}", str(a_file / "x"))
                .replace("{data}", str(data)).replace("{drive}", str(drive)) for a in argv]
        try:
            code = main(argv)
        except SystemExit as exit_:  # argparse's own refusals
            code = exit_.code
        err = capsys.readouterr().err
        named = set(OPTION.findall(err))
        wrong = sorted(named - _options(subparsers[command]))
        spelled = sorted(n for n in api_only if re.search(rf"\b{n}\b", LISTED.sub("", err)))
        if code == 0 or wrong or spelled or re.search(r"<[A-Za-z_]+>", err):
            faults.append(f"{' '.join(argv)} -> exit {code}, names {wrong}, API {spelled}: {err}")
    assert not faults, "\n".join(faults)


def _api_refusals(tmp_path):
    """(call, arguments) pairs of the Python API, each refused."""
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.engines.simulate import simulate
    from mtc_mujoco.outputs import render_bench, rendering, viewer
    from mtc_mujoco.studies.bench import suite as benchmark
    from mtc_mujoco.studies.sensitivity import analysis as sensitivity
    from mtc_mujoco.studies.steps import integrator as integrator_study
    from mtc_mujoco.studies.steps import timestep as timestep_study
    from mtc_mujoco.studies.sweep import distributed
    from mtc_mujoco.studies.sweep import run as sweep

    out = str(tmp_path / "api")
    sweep_args = dict(scenario="paper", engine="analytic", out=out)
    design = dict(scenario="paper", engine="analytic", method="sobol", outputs=None, out=out)
    return [
        (simulate, dict(duration_s=60)),
        (simulate, dict(engine="mujoco", timestep_s=1e-9)),
        (simulate, dict(force_frequency_rad_per_s=1e-3)),
        (simulate, dict(scenario="free", initial_body_velocity_m_per_s=1e200)),
        (Parameters, dict(toe_to_heel_m=1e300)),
        (sweep.parse_param_spec, dict(text="body_mass_kg=1:2")),
        (sweep.parse_param_spec, dict(text="body_mass_kg=1:2:" + "1" * 30)),
        (sweep.expand_grid, dict(specs=[("body_mass_kg", [30.0]), ("body_mass_kg", [40.0])])),
        (sweep.expand_grid, dict(specs=[("body_mass_kg", [30, 30.0])])),
        (sweep.run_sweep, dict(specs=[], **sweep_args)),
        (sweep.run_sweep, dict(specs=[("body_mass_kg", [30.0])], threads=10**6, **sweep_args)),
        (sweep.run_sweep, dict(specs=[("body_mass_kg", [30.0])], plots=["nope"], **sweep_args)),
        (sensitivity.parse_range, dict(text="body_mass_kg=50:30")),
        (sensitivity.run_sensitivity, dict(ranges=[("body_mass_kg", 30.0, 50.0)], samples=3,
                                           **design)),
        (sensitivity.run_sensitivity, dict(ranges=[], samples=2, **design)),
        (timestep_study.parse_timesteps, dict(text="")),
        (timestep_study.run_study, dict(timesteps=[1e300])),
        (integrator_study.run_integrator_study, dict(timesteps=[1e-9])),
        (integrator_study.run_integrator_study, dict(integrators=["leapfrog"])),
        (integrator_study.run_integrator_study, dict(repeats=0)),
        (viewer.check_slowdown, dict(slowdown=0)),
        (render_bench.benchmark_fps, dict(backend="egl", frames=1)),
        (benchmark.run_bench, dict(repeats=0)),
        (distributed.parse_dask_address, dict(text="local:0")),
        (rendering.check_options, dict(fps=0)),
        (rendering.render_clip, dict(engine="bondgraph")),
    ]


def test_api_refusals_name_no_command_line_option(tmp_path):
    for call, kwargs in _api_refusals(tmp_path):
        with pytest.raises(ValueError) as caught:
            call(**kwargs)
        message = str(caught.value)
        assert not OPTION.search(message), (call.__name__, kwargs, message)
        assert not re.search(r"<[A-Za-z_]+>", message), (call.__name__, message)
