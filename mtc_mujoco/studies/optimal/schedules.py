"""Piecewise-constant excitations: the global search's parametrised controls.

A schedule holds u = levels[0] from t = 0, then levels[i] from switch_times_s[i - 1] on (up
to `MAX_SWITCHES` switches, levels in [a_min, 1]). `Schedules` is a batch of them, read at a
time by the forward batch (`studies.optimal.forward`) and turned into held excitation tables
(`core.drive.TableDrive`, ``held``) for the engines. `search_schedules` makes the
search's batch: the constant excitations, the single counter-movement family (a_min until an
onset, then 1) and random schedules of three switches (numpy's seeded generator).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from mtc_mujoco.core.drive import TableDrive

# The most switches of a schedule (four levels)
MAX_SWITCHES = 3
# The grid of the switch times [s]: the single counter-movement family's onsets lie on it,
# and so does every switch (a grid of the forward engines' steps, 0.1 and 0.25 ms)
SWITCH_GRID_S = 5e-3
# How many constant excitations the batch holds (from a_min to 1)
CONSTANT_LEVELS = 21


@dataclass(frozen=True, kw_only=True)
class Schedules:
    """A batch of B schedules: switch times (B, MAX_SWITCHES) [s], non-decreasing (a repeated
    time is a switch not taken), and levels (B, MAX_SWITCHES + 1), dimensionless; ``family``
    (B,) names where each came from ("constant", "counter-movement", "search")."""

    switch_times_s: np.ndarray
    levels: np.ndarray
    family: np.ndarray

    def __len__(self) -> int:
        return int(self.levels.shape[0])

    def at(self, t: float) -> np.ndarray:
        """Every schedule's u at time ``t`` [s] (B,) (a switch at t counts as taken: u from it
        on, to the rounding of a grid time)."""
        index = np.sum(self.switch_times_s <= t + 1e-9, axis=1)
        return self.levels[np.arange(len(self)), index]

    def take(self, which: np.ndarray) -> Schedules:
        """The schedules at indices ``which``."""
        return Schedules(switch_times_s=self.switch_times_s[which], levels=self.levels[which],
                         family=self.family[which])

    def effort_u2_s(self, until_s: np.ndarray) -> np.ndarray:
        """The integral of u^2 dt from 0 to each schedule's ``until_s`` [s] (B,)."""
        edges = np.concatenate([np.zeros((len(self), 1)), self.switch_times_s,
                                np.full((len(self), 1), np.inf)], axis=1)
        ends = np.minimum(edges[:, 1:], until_s[:, None])
        spans = np.maximum(ends - np.minimum(edges[:, :-1], until_s[:, None]), 0.0)
        return np.sum(self.levels**2 * spans, axis=1)

    def table(self, index: int, end_s: float) -> TableDrive:
        """Schedule ``index`` as a held excitation table to ``end_s`` [s] (`core.drive`)."""
        from mtc_mujoco.core.drive import TableDrive

        times, values = [0.0], [float(self.levels[index, 0])]
        for t, u in zip(self.switch_times_s[index], self.levels[index, 1:], strict=True):
            if t >= end_s:
                break
            if t <= times[-1]:  # a switch not taken, or taken at the same time
                values[-1] = float(u)
                continue
            times.append(float(t))
            values.append(float(u))
        while len(times) < 4:  # a table's fewest samples; the last level held on
            times.append(0.5 * (times[-1] + end_s))
            values.append(values[-1])
        times.append(float(end_s))
        values.append(values[-1])
        return TableDrive(np.array(times), np.array(values), kind="excitation_1",
                          source=f"schedule {index}", held=True)

    def describe(self, index: int) -> str:
        """Schedule ``index`` in words: "u 0.01 until 0.2 s, then 1"."""
        words = [f"u {self.levels[index, 0]:.3g}"]
        for t, u in zip(self.switch_times_s[index], self.levels[index, 1:], strict=True):
            if np.isfinite(t) and u != self.levels[index, 0]:
                words.append(f"{u:.3g} from {t:g} s")
        return ", ".join(words)


def _unused(count: int) -> np.ndarray:
    return np.full((count, MAX_SWITCHES), np.inf)


def constant_schedules(a_min: float) -> Schedules:
    """u = c from t = 0, for `CONSTANT_LEVELS` levels c from a_min to 1."""
    levels = np.linspace(a_min, 1.0, CONSTANT_LEVELS)
    return Schedules(switch_times_s=_unused(len(levels)),
                     levels=np.repeat(levels[:, None], MAX_SWITCHES + 1, axis=1),
                     family=np.full(len(levels), "constant"))


def counter_movement_schedules(a_min: float, latest_s: float) -> Schedules:
    """The single counter-movement family: u = a_min until an onset, then 1, for every onset
    on the `SWITCH_GRID_S` grid from one step to ``latest_s`` [s]."""
    onsets = np.arange(1, int(np.floor(latest_s / SWITCH_GRID_S + 1e-9)) + 1) * SWITCH_GRID_S
    times = _unused(len(onsets))
    times[:, 0] = onsets
    levels = np.ones((len(onsets), MAX_SWITCHES + 1))
    levels[:, 0] = a_min
    return Schedules(switch_times_s=times, levels=levels,
                     family=np.full(len(onsets), "counter-movement"))


def random_schedules(a_min: float, latest_s: float, count: int, seed: int = 0) -> Schedules:
    """``count`` random schedules of `MAX_SWITCHES` switches (numpy's generator, ``seed``):
    switch times sorted in [0, ``latest_s``] on the `SWITCH_GRID_S` grid, levels uniform in
    [a_min, 1] (the last one 1 with probability one half: a push ends at full effort)."""
    points = np.random.default_rng(seed).random((count, 2 * MAX_SWITCHES + 2))
    times = np.sort(points[:, :MAX_SWITCHES], axis=1) * latest_s
    times = np.round(times / SWITCH_GRID_S) * SWITCH_GRID_S
    levels = a_min + (1.0 - a_min) * points[:, MAX_SWITCHES:2 * MAX_SWITCHES + 1]
    levels[:, -1] = np.where(points[:, -1] < 0.5, 1.0, levels[:, -1])
    return Schedules(switch_times_s=times, levels=levels, family=np.full(count, "search"))


def join(*batches: Schedules) -> Schedules:
    """One batch of several, in order."""
    return Schedules(switch_times_s=np.concatenate([b.switch_times_s for b in batches]),
                     levels=np.concatenate([b.levels for b in batches]),
                     family=np.concatenate([b.family for b in batches]))


def search_schedules(a_min: float, latest_s: float, runs: int, seed: int = 0) -> Schedules:
    """The search's batch of ``runs`` schedules: the constants, the counter-movement family
    (onsets to ``latest_s`` [s]) and random ones for the rest."""
    fixed = join(constant_schedules(a_min), counter_movement_schedules(a_min, latest_s))
    rest = max(runs - len(fixed), 0)
    return join(fixed, random_schedules(a_min, latest_s, rest, seed)) if rest else fixed
