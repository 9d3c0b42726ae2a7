"""No raw error reaches a user (root cause: raw library errors passed through, such as Python's
"(34, 'Numerical result out of range')" for a 1e200 m/s start).

Numbers far outside the model's scale are refused at their source, in one line naming the field;
an engine whose arithmetic or integrator gives up is a diverged run naming the fields set; and
the command line's last resort wraps anything no one wrote for the user (a library's exception,
Python's arithmetic) in one line saying what stopped and what to do. Real runs and real library
exceptions throughout.
"""

from __future__ import annotations

import math
import warnings

import mujoco
import numpy as np
import pytest

from mtc_mujoco.cli.failures import error_report, route_warnings
from mtc_mujoco.cli.main import main
from mtc_mujoco.core.errors import ArgumentError, MtcError, SimulationDiverged
from mtc_mujoco.core.parameters import CHOICE_FIELDS, Parameters, field_names
from mtc_mujoco.engines.simulate import simulate

RAW = ("Numerical result out of range", "Traceback", "OverflowError", "too large to convert")


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert not any(raw in err for raw in RAW), err
    return err


@pytest.mark.parametrize(
    "args, named",
    [
        # the reported case: v0^2 of a 1e200 m/s start overflowed a float power
        (["--scenario", "free", "--set", "initial_body_velocity_m_per_s=1e200"],
         "initial_body_velocity_m_per_s"),
        (["--scenario", "free", "--set", "toe_to_heel_m=1e300"], "toe_to_heel_m"),
        (["--set", "toe_to_ankle_m=1e-300"], "toe_to_ankle_m"),
        (["--muscle", "hill", "--set", "hill_passive_strain=5e-324"], "hill_passive_strain"),
        (["--set", "body_mass_kg=1e10", "--set", "gravity_m_per_s2=1e10"], "body_weight_N"),
        (["--set", "force_amplitude_N=1" + "0" * 400], "force_amplitude_N"),
        (["--timestep", "1e-320"], "--timestep"),
    ],
)
def test_a_number_beyond_the_models_scale_is_refused_at_its_source(capsys, args, named):
    assert main(["simulate", "--engine", "bondgraph", *args]) == 2
    assert named in _one_line(capsys)


def test_every_field_far_beyond_its_default_is_taken_or_refused_in_one_line():
    # Parameters alone: whatever the value, an ArgumentError or a valid object, never another
    # exception (the Hill curves divided by zero for a subnormal strain).
    values = (1e300, -1e308, 1e-320, 5e-324, -5e-324, 10**400, 1e19)
    for name in field_names():
        if name in CHOICE_FIELDS:
            continue
        for value in values:
            for muscle in ("eq1", "hill"):
                try:
                    Parameters(**{name: value, "muscle_model": muscle})
                except ArgumentError as error:
                    assert "\n" not in str(error) and name.split("_")[0] in str(error)


def test_the_scale_bounds_are_a_factor_1e9_of_the_defaults():
    defaults = Parameters()
    for name, factor in (("toe_to_heel_m", 1e9), ("junction_mass_kg", 1e-9)):
        edge = getattr(defaults, name) * factor
        Parameters(**{name: edge})  # the bound itself is taken
        with pytest.raises(ArgumentError, match=f"{name} = .* lies more than a factor 1e9"):
            Parameters(**{name: edge * (1.01 if factor > 1 else 0.99)})


def test_an_engine_that_gives_up_is_a_diverged_run_naming_the_fields_set():
    # A 5e-11 kg junction bead (inside the bounds) makes the free graph so stiff that its state
    # grows past the doubles' range: Python's OverflowError becomes a diverged run.
    with pytest.raises(SimulationDiverged) as caught:
        simulate("free", "bondgraph", junction_mass_kg=5.005e-11)
    message = str(caught.value)
    assert "grew past the doubles' range" in message and "junction_mass_kg" in message
    assert isinstance(caught.value.__cause__, OverflowError)


def _raised(function) -> Exception:
    try:
        function()
    except Exception as error:  # the real exception, with its real traceback
        return error
    raise AssertionError("nothing was raised")


@pytest.mark.parametrize(
    "function, kind",
    [
        (lambda: 1e300**2, "OverflowError"),  # Python's own (34, 'Numerical result out of range')
        (lambda: np.empty(-1), "ValueError"),  # raised inside numpy's C code
        (lambda: mujoco.MjModel.from_xml_string("<mujoco><nope/></mujoco>"), "ValueError"),
        (lambda: math.exp(1e6), "OverflowError"),
    ],
)
def test_an_exception_no_one_wrote_for_the_user_is_wrapped_in_one_line(function, kind):
    error = _raised(function)
    code, line = error_report(error, {}, "simulate")
    assert code == 1 and "\n" not in line
    assert line.startswith(f"simulate stopped on an unexpected {kind}")
    assert "--debug" in line and "bring the ones you set nearer" in line


def test_the_packages_own_errors_keep_their_messages():
    error = _raised(lambda: simulate(duration_s=60))
    code, line = error_report(error, {"duration_s": "--duration"}, "simulate")
    assert (code, line) == (2, "--duration 60 s exceeds the limit of 10 s")
    assert isinstance(error, MtcError)


def test_library_warnings_are_debug_lines_not_stderr(capsys):
    from mtc_mujoco.cli.main import _setup_logging

    def overflow() -> None:
        with warnings.catch_warnings():  # as main runs a command
            warnings.simplefilter("always")
            route_warnings()
            np.float64(1e300) * np.float64(1e300)  # numpy: "overflow encountered in ..."

    try:
        _setup_logging(quiet=False)  # the command line's logging
        overflow()
        assert capsys.readouterr().err == ""
        _setup_logging(quiet=False, debug=True)  # --debug
        overflow()
        err = capsys.readouterr().err
        assert err.startswith("RuntimeWarning (") and "overflow encountered" in err
    finally:
        _setup_logging(quiet=False)
