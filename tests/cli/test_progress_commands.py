"""Progress on the long commands: each shows its stages from its start, nothing under --quiet.

In process and off a terminal here (log lines); on a terminal, through a pseudo-terminal and
timed from the process's start, in test_progress_pty.py."""

from __future__ import annotations

import argparse

import pytest

from mtc_mujoco.cli import build_parser, main

# Every command that can run longer than about two seconds, with arguments that keep it short
# (`test_progress_pty` runs each on a terminal).
LONG = {
    "render": ["render", "--out", "{tmp}/clip.gif", "--size", "96x54", "--fps", "5",
               "--slowmo", "1"],
    "compare": ["compare"],
    "reproduce": ["reproduce", "--out", "{tmp}/reproduce"],
    "report": ["report", "--out", "{tmp}/report", "--no-clip"],
    "figures": ["figures", "--out", "{tmp}/figures"],
    "timestep-study": ["timestep-study", "--timesteps", "0.001"],
    "integrator-study": ["integrator-study", "--timesteps", "0.001", "--integrators", "euler",
                         "--repeats", "1", "--out", "{tmp}"],
    "bead-study": ["bead-study"],
    "hill-step-study": ["hill-step-study", "--timesteps", "0.0008"],
    "bench": ["bench", "--quick", "--repeats", "1"],
    "render-bench": ["render-bench", "--frames", "2", "--repeats", "1", "--backends", "osmesa"],
}


def test_every_long_command_is_marked_to_show_its_stages():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    unmarked = [name for name in LONG if not sub.choices[name].get_default("long_running")]
    assert unmarked == []
    assert not sub.choices["graph"].get_default("long_running")  # a quick one is not


def test_a_long_command_says_its_stages_and_nothing_under_quiet(capsys):
    argv = LONG["timestep-study"]
    status = main(argv)  # 1: the one step is too coarse to pass, as the table says
    err = capsys.readouterr().err.splitlines()
    # off a terminal: its estimate and its study's bar, a line each
    assert err[0].startswith("timestep-study: 2 runs, estimated")
    assert err[1:] == ["timestep study: 1 step ...", err[-1]]
    assert err[-1].startswith("timestep study: 1 step in ")
    assert main(["--quiet", *argv]) == status
    captured = capsys.readouterr()
    assert captured.err == "" and "0.001" in captured.out  # the results, nothing else


@pytest.mark.parametrize("command", ["compare"])
def test_compare_shows_each_engine_as_a_stage(capsys, command):
    assert main(LONG[command]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[:2] == ["compare: MuJoCo, paper scenario ...",
                       "compare: bond graph, paper scenario ..."]
