"""One command-line grammar: --set fixes a field, --grid gives a sweep's values, --range a fit's
or a sensitivity analysis's bounds, every flag is --name/--no-name, and --param is refused in
one line naming the option the command has for what was meant."""

from __future__ import annotations

import argparse

import pytest

from mtc_mujoco.cli.main import build_parser, main

# the command -> the option a --param meant there
MEANT = {
    "simulate": "--set", "export-osim": "--set", "compare": "--set", "render": "--set",
    "view": "--set", "optimize": "--set", "sweep": "--grid", "sensitivity": "--range",
    "fit": "--range", "estimate": "--range",
}


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("command, meant", sorted(MEANT.items()))
def test_param_is_refused_in_one_line_naming_the_option_meant(capsys, command, meant):
    with pytest.raises(SystemExit) as exit_:
        main([command, "--param", "body_mass_kg=60"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert f"use {meant} " in err and "--param is not an option" in err, err


def test_simulate_takes_set(capsys):
    assert main(["simulate", "--engine", "analytic", "--set", "body_mass_kg=60"]) == 0
    out = capsys.readouterr().out
    assert "analytic engine, paper scenario" in out


def test_every_command_with_fixed_fields_spells_them_set():
    for name, sub in _subparsers().items():
        flags = {s for a in sub._actions for s in a.option_strings}
        if name in MEANT:
            assert "--set" in flags, name
        if "--set" in flags:
            assert name in MEANT, f"{name} takes --set; the refusal of --param needs its entry"


def test_every_command_with_fixed_fields_takes_a_preset():
    # --preset NAME: the named parameter set the --set fields apply after
    for name, sub in _subparsers().items():
        flags = {s for a in sub._actions for s in a.option_strings}
        if "--set" in flags:
            assert "--preset" in flags, name


def test_every_flag_is_name_and_no_name():
    # a boolean option without its negation (store_true/store_false) breaks the one pattern
    for name, sub in _subparsers().items():
        for action in sub._actions:
            if action.nargs == 0 and action.option_strings and action.dest != "help":
                assert isinstance(action, argparse.BooleanOptionalAction), (
                    name, action.option_strings)
