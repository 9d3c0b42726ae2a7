"""A drive held to the run's muscle before any run (`check_drive`): Eq. 1 that a Hill muscle
would need an activation outside [0, 1] for, a table of another muscle model's kind or of an
activation mode that does not take it, a start force that leaves the tendon slack."""

from __future__ import annotations

from typing import TYPE_CHECKING

from mtc_mujoco.core.drive import Drive, TableDrive
from mtc_mujoco.core.drive_kinds import KINDS, table_role
from mtc_mujoco.core.errors import ArgumentError

if TYPE_CHECKING:
    from mtc_mujoco.core.parameters import Parameters


def _check_derived_activation(params: Parameters) -> None:
    """Refuse Eq. 1 on a Hill muscle that would need an activation outside [0, 1]: above 1 at
    its peak, below 0 at its trough (the passive force there exceeding Eq. 1's force)."""
    from mtc_mujoco.core.muscle_law import HillMuscle

    if params.hill_activation in ("excitation", "maximal"):
        return  # the excitation sets the activation; Eq. 1 gives the start force only
    muscle = HillMuscle(params)
    peak = params.force_offset_N + params.force_amplitude_N
    a_peak = float(muscle.derived_activation(params.force_peak_time_s))
    a_low = float(muscle.derived_activation(3.0 * params.force_peak_time_s))
    if a_peak > 1.0:
        raise ArgumentError(
            f"Eq. 1's peak {peak:g} N needs activation {a_peak:.3g} > 1 of this Hill muscle; "
            "raise hill_max_isometric_force_N or start nearer l_opt"
        )
    if a_low < 0.0 and not muscle.degroote:  # De Groote's: over the run's window (invariants)
        raise ArgumentError(
            "the passive force at the start fibre length exceeds Eq. 1's smallest force; "
            "lower hill_start_fibre_length_per_optimal"
        )


def check_drive(drive: Drive, params: Parameters) -> None:
    """Refuse a drive that does not fit the run's muscle: Eq. 1 that needs a Hill activation
    outside [0, 1], a table of another muscle model's kind (or an activation mode that does not
    take it), a start force that leaves the tendon slack, a muscle rest length that is not
    positive."""
    if not isinstance(drive, Drive):
        raise ArgumentError(
            f"<drive> must be a drive (EquationOneDrive, TableDrive), got {type(drive).__name__}"
        )
    if not drive.is_table:
        if params.muscle_model == "hill":
            _check_derived_activation(params)
        return
    assert isinstance(drive, TableDrive)
    drive.check_start()
    kind = KINDS[drive.kind]
    if params.muscle_model != kind.muscle_model:
        wanted = " or ".join(k.name for k in KINDS.values()
                             if k.muscle_model == params.muscle_model)
        raise ArgumentError(
            f"the drive table {drive.label} holds {drive.kind} ({kind.meaning}), which drives "
            f"<muscle_model> {kind.muscle_model}; muscle_model {params.muscle_model!r} takes "
            f"{wanted}"
        )
    if kind.hill_activations and params.hill_activation not in kind.hill_activations:
        raise ArgumentError(
            f"the drive table {drive.label} is {table_role(drive.kind, params.hill_activation)}"
            f"; use <hill_activation> {' or '.join(kind.hill_activations)}"
        )
    start = drive.start_force_N(params)
    if not start > 0.0:
        raise ArgumentError(
            f"the drive table {drive.label} gives the tendon no tension at t = 0 ({start:g} N); "
            "the run starts from the tendon stretched by F(0), so F(0) must be > 0 (as Eq. 1's "
            "force_offset_N > 0)"
        )
    if not drive.muscle_rest_length_m(params) > 0.0:
        raise ArgumentError(
            f"the drive table {drive.label} starts at {start:.4g} N, which stretches the "
            "tendon past the shank (shank_length_m must exceed tendon_slack_length_m plus that "
            f"stretch, got {params.shank_length_m:g} m); start the table at a smaller force"
        )
