"""Tracking a recording (studies.optimal.track, ``optimize --track``): a trace the package makes
from a known counter-movement excitation, with noise, is tracked; the recovered excitation is
the known one and the force residual the noise's; a recording without a movement is refused.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from mtc_mujoco import Parameters
from mtc_mujoco.core.muscle_law import HillMuscle
from mtc_mujoco.studies.optimal import forward
from mtc_mujoco.studies.optimal.found import problem_params
from mtc_mujoco.studies.optimal.model import JumpModel
from mtc_mujoco.studies.optimal.options import OptimalOptions

needs_casadi = pytest.mark.skipif(importlib.util.find_spec("casadi") is None,
                                  reason="casadi is not installed (the extra 'optimal')")
NOISE_N = 4.0  # 1 % of the 400 N body: a force plate's noise, from the seeded generator
SAMPLE_S = 1e-3  # a 1 kHz force plate
PARAMS = problem_params(Parameters(), OptimalOptions())


def _smooth(t: np.ndarray, start: float, width: float) -> np.ndarray:
    x = np.clip((t - start) / width, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def known_excitation(t: np.ndarray, params: Parameters = PARAMS) -> np.ndarray:
    """Quiet standing (the holding activation) to 0.3 s, down to a_min over 40 ms (the
    unweighting), then up to 1 over 60 ms from 0.45 s (the push)."""
    a0, a_min = HillMuscle(params).holding_activation(), params.hill_minimum_activation
    t = np.asarray(t, dtype=float)
    return a0 + (a_min - a0) * _smooth(t, 0.30, 0.04) + (1.0 - a_min) * _smooth(t, 0.45, 0.06)


def _trace(tmp_path, noise: bool = True, params: Parameters = PARAMS):
    """The package's forward run of `known_excitation` (the collocation's equations, RK4 at
    0.25 ms) sampled at 1 kHz to 0.9 s, the flight's zero force after take-off, with noise."""
    run = forward.run_controls(JumpModel(params),
                               lambda t: known_excitation(np.array([t]), params),
                               1, 1.0, step_s=2.5e-4)
    t = np.arange(0.0, 0.9, SAMPLE_S)
    force = np.interp(t, run.time_s, np.nan_to_num(run.toe_reaction_N[0], nan=0.0))
    if noise:
        force = force + np.random.default_rng(3).normal(0.0, NOISE_N, t.size)
    path = tmp_path / "trace.csv"
    np.savetxt(path, np.column_stack([t, force]), delimiter=",", header="time_s,force_N",
               comments="")
    return path, float(run.takeoff_time_s[0])


@needs_casadi
@pytest.mark.slow  # the tracking's starts and two IPOPT solves (~30 s)
def test_a_known_excitation_is_recovered_from_its_trace(tmp_path):
    from mtc_mujoco.studies.optimal.files import optimize

    path, takeoff = _trace(tmp_path)
    result = optimize(tmp_path / "out", track=path, goal="track")
    s, ts = result.statement, result.jump.timeseries
    # the recording's take-off: the force below 2 % of the weight (8 N), which its last slope
    # of about 3 N/ms crosses some 2.5 ms before the run's take-off: within 5 ms before it
    assert 0.0 <= takeoff - s["takeoff_s"] <= 5e-3
    # the force residual within twice the noise (the criterion)
    assert s["force_residual_rms_N"] <= 2.0 * NOISE_N
    # the excitation within 0.05 RMS of the known one (the criterion), up to 30 ms
    # before take-off: the toe's reaction shows an excitation through the activation's lag,
    # tau_act (0.5 + 1.5 a) = 20 ms at full activation, so the last ~1.5 time constants are
    # not in the trace (the effort term lowers them: measured 0.15 RMS over the whole window)
    t = ts["time_s"] + s["window_start_s"]
    seen = t <= s["takeoff_s"] - 0.03
    error = ts["excitation"][seen] - known_excitation(t[seen])
    assert float(np.sqrt(np.mean(error**2))) <= 0.05
    written = (tmp_path / "out" / "optimal.json").read_text()
    assert '"problem": "track"' in written


def test_a_recording_without_a_movement_is_refused_in_one_line(tmp_path, capsys):
    from mtc_mujoco.cli import main

    t = np.arange(0.0, 1.0, SAMPLE_S)
    still = 400.0 + np.random.default_rng(1).normal(0.0, NOISE_N, t.size)
    path = tmp_path / "still.csv"
    np.savetxt(path, np.column_stack([t, still]), delimiter=",", header="time_s,force_N",
               comments="")
    out = tmp_path / "out"
    code = main(["--quiet", "optimize", "--track", str(path), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and "holds no movement" in err
    assert not out.exists()


def test_the_recording_is_read_as_force_plate_tools_read_it(tmp_path):
    """The reduced sibling of the tracking: the weight, onset and take-off of the trace."""
    from mtc_mujoco.studies.optimal.track import LEAD_S, read_recording

    path, takeoff = _trace(tmp_path)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    recording = read_recording(data[:, 0], data[:, 1])
    # the weight: the mean of 0.25 s of stance, 250 samples of noise 4 N: within 4 standard
    # errors (1 N) of 400 N; the stance's spread the noise's (20 %, its chi estimate's spread)
    assert recording.weight_N == pytest.approx(PARAMS.body_weight_N, abs=1.0)
    assert recording.stance_sd_N == pytest.approx(NOISE_N, rel=0.2)
    # the onset: the unweighting from 0.3 s leaves 5 noise SDs (20 N) within 40 ms
    assert 0.30 <= recording.onset_s <= 0.34
    assert recording.start_s == pytest.approx(recording.onset_s - LEAD_S, abs=1e-9)
    assert 0.0 <= takeoff - recording.takeoff_s <= 5e-3


def test_the_moco_guess_stands_where_the_package_starts():
    """The reduced sibling of Moco's tracking: the guess's coordinates (the plate's angle,
    the loop closure, the junction on the heel-knee line at the tendon's slack length plus its
    elongation) are the package's own free start at a plate angle, to rounding."""
    from mtc_mujoco.core.geometry import free_start
    from mtc_mujoco.studies.optimal.moco_track import guess_coordinates

    for angle in (-0.1, 0.2):
        params = PARAMS.replace(initial_foot_angle_rad=angle)
        start = free_start(params)
        held = np.full(3, 1.0)
        guess = {"time_s": np.array([0.0, 1e-3, 2e-3]), "foot_angle_rad": angle * held,
                 "tendon_elongation_m": start.tendon_elongation_m * held}
        got = {key: value[0] for key, value in guess_coordinates(params, guess).items()}
        # the same geometry by two routes: equal to rounding (1e-12 m)
        want = {"tibia_ty/value": start.body_height_m, "ankle_slot_tx/value": start.slot_x_m,
                "junction_tx/value": start.junction_xz_m[0],
                "junction_ty/value": start.junction_xz_m[1]}
        for key, value in want.items():
            assert got[key] == pytest.approx(value, abs=1e-12), key
        assert got["junction_ty/speed"] == pytest.approx(0.0, abs=1e-12)  # held: at rest


MOCO_MESH = 25  # Hermite-Simpson intervals over the 0.4 s window (16 ms, midpoints at 8 ms)
# Moco against the package: the excitation's RMS within 2 % (the criterion) up to 30 ms
# before take-off, the part the trace shows (`test_a_known_excitation_is_recovered_from_its_trace`:
# the activation's lag hides the rest, which only the effort term sets, and there the problems
# differ: Moco's tanh activation switch, its 0.05 kg junction bead, its mesh). Measured: -0.42 %
# there, -5.1 % over the whole window; the excitations 0.034 apart (RMS) there
MOCO_RMS_RELATIVE = 0.02
UNSEEN_S = 0.03


@needs_casadi
@pytest.mark.skipif(importlib.util.find_spec("opensim") is None,
                    reason="opensim is not installed (the extra 'opensim')")
@pytest.mark.slow  # the package's tracking (~15 s) and Moco's (~90 s, 54 iterations)
def test_moco_tracks_the_trace_as_the_package_does(tmp_path):
    from mtc_mujoco.studies.optimal.moco_track import track_moco
    from mtc_mujoco.studies.optimal.track import read_recording, track

    options = OptimalOptions(hill_curves="degroote2016", goal="track", track=tmp_path / "t")
    params = problem_params(Parameters(), options)  # the OpenSim model's curves
    path, _ = _trace(tmp_path, params=params)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    recording = read_recording(data[:, 0], data[:, 1])
    jump, weighed, residual = track(params, recording, options)
    assert residual <= 2.0 * NOISE_N
    ts = {key: np.asarray(value) for key, value in jump.timeseries.items()}
    moco = track_moco(weighed, recording.time_s, recording.force_N, recording.weight_N, ts,
                      MOCO_MESH)
    seen = moco.time_s <= recording.time_s[-1] - UNSEEN_S
    own = np.interp(moco.time_s[seen], ts["time_s"], ts["excitation"])
    rms_own = float(np.sqrt(np.mean(own**2)))
    rms_moco = float(np.sqrt(np.mean(moco.excitation[seen] ** 2)))
    assert abs(rms_moco / rms_own - 1.0) <= MOCO_RMS_RELATIVE
    # Moco's toe reaction follows the trace within twice the noise too (measured 4.5 N)
    force = np.interp(recording.time_s, moco.time_s, moco.toe_reaction_N)
    assert float(np.sqrt(np.mean((force - recording.force_N) ** 2))) <= 2.0 * NOISE_N
