"""Tracking a recording: the excitation whose toe reaction follows a force-plate trace.

The recording (`core.measurement_readers.read_measurement`: time and vertical force) is read
the way force-plate tools read a jump (jumpmetrics; Owen et al. 2014, McMahon et al. 2018): the
body's weight is the mean of the first `WEIGHING_S` of quiet stance, the movement's onset the
first sample at which the force leaves the weight by more than `ONSET_SD` standard deviations of
that stance (or `ONSET_MIN_N`, whichever is larger), and take-off the first sample after it at
which the force falls below `TAKEOFF_FRACTION` of the weight. The model starts `LEAD_S` before
the onset from quiet standing with that weight (body_mass_kg = W / g), over the fixed window to
take-off.

Goal: the mean squared residual of the toe's reaction against the samples (the model's nodes
joined linearly at the sample times, both in body weights) plus `options.TRACK_EFFORT_WEIGHT`
times the integral of u^2 dt. Starts: the forward runs (`studies.optimal.forward`) of u held at
the holding activation until a time, a_min until an onset, then 1, on the 5 ms grid; the one
closest to the trace in least squares and a few more start IPOPT.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, RunFailure
from mtc_mujoco.core.parameters import Parameters
from mtc_mujoco.studies.optimal import forward
from mtc_mujoco.studies.optimal.model import NUMPY, JumpModel
from mtc_mujoco.studies.optimal.options import TRACK_EFFORT_WEIGHT, OptimalOptions
from mtc_mujoco.studies.optimal.results import Guess, OptimalJump, OptimalResult
from mtc_mujoco.studies.optimal.schedules import MAX_SWITCHES, SWITCH_GRID_S, Schedules

WEIGHING_S = 0.25  # jumpmetrics' weighing_time: the quiet stance the weight is the mean of
ONSET_SD = 5.0  # jumpmetrics' unweighting threshold, in standard deviations of the stance
ONSET_MIN_N = 10.0  # ... at least this far from the weight [N] (a noiseless trace)
TAKEOFF_FRACTION = 0.02  # take-off: the force below this share of the weight
LEAD_S = 0.05  # quiet stance kept before the onset [s]
TRACK_MESH = 100  # the tracking's mesh intervals (a 4 ms mesh over a 0.4 s window)
CONTROL_KNOT_S = 0.01  # the excitation's knots (`TrackingGoal`)
TRACK_STARTS = 2


@dataclass(frozen=True, kw_only=True)
class Recording:
    """A force-plate trace read for tracking: the weight [N], the onset and take-off [s] in
    the file's time, and the window's samples (time from the window's start [s], force [N])."""

    weight_N: float
    stance_sd_N: float
    onset_s: float
    takeoff_s: float
    start_s: float
    time_s: np.ndarray
    force_N: np.ndarray


def read_recording(time_s: np.ndarray, force_N: np.ndarray, source: str = "arrays"
                   ) -> Recording:
    """The weight, onset, take-off and window of a trace (module docstring); ArgumentError in
    one line for a trace without quiet stance, movement or take-off."""
    t, f = np.asarray(time_s, dtype=float), np.asarray(force_N, dtype=float)
    stance = t - t[0] <= WEIGHING_S
    if stance.sum() < 10 or t[-1] - t[0] <= WEIGHING_S:
        raise ArgumentError(f"<track> {source}: the recording needs {WEIGHING_S:g} s of quiet "
                            "stance before the movement; give the trace from quiet standing")
    weight, sd = float(np.mean(f[stance])), float(np.std(f[stance]))
    away = np.abs(f - weight) > max(ONSET_SD * sd, ONSET_MIN_N)
    away &= ~stance
    if not np.any(away):
        raise ArgumentError(f"<track> {source}: the recording holds no movement (the force "
                            f"never leaves the weight {weight:.1f} N by more than "
                            f"{max(ONSET_SD * sd, ONSET_MIN_N):.1f} N); give a jump's trace")
    onset_k = int(np.argmax(away))
    low = np.flatnonzero(f[onset_k:] < TAKEOFF_FRACTION * weight)
    if not low.size:
        raise ArgumentError(f"<track> {source}: the recording holds no take-off (the force "
                            f"never falls below {TAKEOFF_FRACTION:.0%} of the weight after the "
                            "onset); give the trace to take-off")
    takeoff_k = onset_k + int(low[0])
    start = max(float(t[onset_k]) - LEAD_S, float(t[0]))
    inside = (t >= start) & (t <= t[takeoff_k])
    return Recording(weight_N=weight, stance_sd_N=sd, onset_s=float(t[onset_k]),
                     takeoff_s=float(t[takeoff_k]), start_s=start,
                     time_s=t[inside] - start, force_N=f[inside])


def interpolation_matrix(nodes_s: np.ndarray, samples_s: np.ndarray) -> np.ndarray:
    """(samples, nodes): the linear interpolation of node values at the sample times."""
    out = np.zeros((len(samples_s), len(nodes_s)))
    k = np.clip(np.searchsorted(nodes_s, samples_s, side="right") - 1, 0, len(nodes_s) - 2)
    w = (samples_s - nodes_s[k]) / (nodes_s[k + 1] - nodes_s[k])
    rows = np.arange(len(samples_s))
    out[rows, k], out[rows, k + 1] = 1.0 - w, w
    return out


def node_means(nodes_s: np.ndarray, samples_s: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The mean of the samples within half an interval of each node (the trace on the mesh:
    its noise averaged over the interval, each node's residual then its own)."""
    edges = np.concatenate([[-np.inf], 0.5 * (nodes_s[1:] + nodes_s[:-1]), [np.inf]])
    which = np.searchsorted(edges, samples_s, side="right") - 1
    sums = np.bincount(which, weights=values, minlength=len(nodes_s))
    counts = np.bincount(which, minlength=len(nodes_s))
    return np.where(counts > 0, sums / np.maximum(counts, 1),
                    np.interp(nodes_s, samples_s, values))


class TrackingGoal:
    """The tracking goal as a function of the transcription's reactions / W, node times and
    effort (`transcription.Transcription`): the window is fixed, so the trace's mean about each
    node is a constant (`node_means`), and the residual is the mean of the nodes' squares.
    The excitation is joined linearly between knots `CONTROL_KNOT_S` apart
    (``control_matrix``, nodes x knots): finer than the activation's time constant, coarser
    than the mesh, whose node-to-node excitation the trace cannot tell."""

    def __init__(self, recording: Recording, mesh: int) -> None:
        duration = float(recording.time_s[-1])
        self.nodes_s = np.linspace(0.0, duration, mesh + 1)
        knots = np.linspace(0.0, duration, max(2, int(round(duration / CONTROL_KNOT_S)) + 1))
        self.control_matrix = interpolation_matrix(knots, self.nodes_s)
        self.matrix = interpolation_matrix(self.nodes_s, recording.time_s)
        self.target = recording.force_N / recording.weight_N
        self.on_nodes = node_means(self.nodes_s, recording.time_s, self.target)

    def __call__(self, reaction: Any, times: Any, effort: Any) -> Any:
        """The goal's CasADi expression."""
        import casadi as ca

        residual = ca.vec(reaction) - ca.DM(self.on_nodes)
        return ca.sumsqr(residual) / len(self.on_nodes) + TRACK_EFFORT_WEIGHT * effort

    def residual_rms_N(self, reaction_N: np.ndarray, weight_N: float) -> float:
        """The RMS of the model's reaction (nodes joined linearly) against the samples [N]."""
        return float(np.sqrt(np.mean((self.matrix @ reaction_N - self.target * weight_N)
                                     ** 2)))


def tracking_starts(params: Parameters, recording: Recording, mesh: int) -> list[Guess]:
    """The starts (module docstring): the counter-movement runs nearest the trace."""
    from mtc_mujoco.core.muscle_law import HillMuscle

    model, duration = JumpModel(params), float(recording.time_s[-1])
    a0, a_min = HillMuscle(params).holding_activation(), params.hill_minimum_activation
    grid = np.arange(0.0, duration, SWITCH_GRID_S)
    pairs = [(q, o) for q in grid for o in grid if o > q + SWITCH_GRID_S]
    times = np.full((len(pairs), MAX_SWITCHES), np.inf)
    times[:, :2] = pairs
    levels = np.ones((len(pairs), MAX_SWITCHES + 1))
    levels[:, 0], levels[:, 1] = a0, a_min
    schedules = Schedules(switch_times_s=times, levels=levels,
                          family=np.full(len(pairs), "tracking"))
    every = forward.run_batch(model, schedules, duration)
    goal = TrackingGoal(recording, len(every.time_s) - 1)
    reaction = np.nan_to_num(every.toe_reaction_N, nan=0.0)  # unloaded past take-off
    cost = np.array([goal.residual_rms_N(row, recording.weight_N) for row in reaction])
    best = np.argsort(cost)[:TRACK_STARTS]
    schedules = schedules.take(best)
    runs = forward.run_batch(model, schedules, duration, states=True)
    tau = np.linspace(0.0, duration, mesh + 1)
    out = []
    for j, index in enumerate(best):
        nodes = {key: _hold(runs.time_s, column, j, tau) for key, column in (
            ("theta", runs.foot_angle_rad), ("omega", runs.foot_rate_rad_per_s),
            ("fibre", runs.fibre_length_m), ("a", runs.activation))}
        tendon = model.tendon_force_N(NUMPY, model.tendon_elongation_m(
            NUMPY, nodes["theta"], nodes["fibre"]))
        nodes["v_f"] = forward.fibre_velocity_m_per_s(model, nodes["a"], nodes["fibre"], tendon)
        nodes["u"] = np.array([schedules.at(t)[j] for t in tau])
        out.append(Guess(label=f"tracking run: {schedules.describe(j)}",
                         phase_durations_s=(duration,), phase_meshes=(mesh,), nodes=nodes,
                         search_value=-float(cost[index]), takeoff_reason=None))
    return out


def _hold(t: np.ndarray, columns: np.ndarray | None, j: int, tau: np.ndarray) -> np.ndarray:
    """Run ``j``'s column at the node times, held at its last value past its take-off."""
    assert columns is not None  # a batch run with its states
    column = columns[j]
    inside = np.isfinite(column)
    return np.interp(tau, t[inside], column[inside])


def track_recording(params: Parameters, options: OptimalOptions) -> OptimalResult:
    """The excitation that tracks the recording ``options.track`` (module docstring): the
    `OptimalResult` with the tracking's numbers under ``problem``; RunFailure when IPOPT
    converges from no start."""
    from mtc_mujoco.core.measurement_readers import read_measurement

    assert options.track is not None
    data = read_measurement(options.track)
    recording = read_recording(data.time_s, data.value, str(options.track))
    jump, fitted, residual = track(params, recording, options)
    return OptimalResult(
        statement={"problem": "track", "rule": "the toe's reaction follows the recording",
                 "recording": str(options.track), "recorded_weight_N": recording.weight_N,
                 "onset_s": recording.onset_s, "takeoff_s": recording.takeoff_s,
                 "window_start_s": recording.start_s,
                 "force_residual_rms_N": residual, "stance_noise_sd_N": recording.stance_sd_N,
                 "effort_weight": TRACK_EFFORT_WEIGHT},
        jump=jump, certificate=None,
        options={"goal": "track", "mesh_intervals": options.mesh_intervals},
        parameters=fitted.as_dict())


def track(params: Parameters, recording: Recording, options: OptimalOptions
          ) -> tuple[OptimalJump, Parameters, float]:
    """The tracking solve: (the jump, the parameters at the recorded weight, the force
    residual's RMS [N])."""
    from mtc_mujoco.studies.optimal.problem import standing_params
    from mtc_mujoco.studies.optimal.solve import solve

    weighed = standing_params(params.replace(
        body_mass_kg=recording.weight_N / params.gravity_m_per_s2))
    mesh = min(options.mesh_intervals, TRACK_MESH)
    options = options.replace(goal="track", mesh_intervals=mesh, max_contact_s=max(
        options.max_contact_s, float(recording.time_s[-1]) + 0.01))
    goal = TrackingGoal(recording, mesh)
    starts = tuple(tracking_starts(weighed, recording, mesh))
    if not starts:
        raise RunFailure("no forward run to start the tracking from")
    jump = solve(weighed, options, starts, track=goal).jump
    residual = goal.residual_rms_N(np.asarray(jump.timeseries["toe_reaction_force_N"]),
                                   recording.weight_N)
    return jump, weighed, residual
