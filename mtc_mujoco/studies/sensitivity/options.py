"""The sensitivity analysis's options: its method, design size, outputs and seed, with the
sweep's workers (`sweep.options.WorkerOptions`), in one place with their defaults. The
command line builds its options from these fields (`cli.grammar`), so this module imports
nothing heavy."""

from __future__ import annotations

from dataclasses import dataclass

from mtc_mujoco.core.options import option
from mtc_mujoco.studies.sweep.options import WorkerOptions

METHODS = ("sobol", "morris")
# The outputs analysed when none are named, per scenario.
DEFAULT_OUTPUTS = {
    "paper": ("tendon_force_peak_N", "tendon_elongation_peak_mm", "tendon_energy_stored_J"),
    "free": ("jump_height_m", "tendon_force_peak_N", "takeoff_velocity_m_per_s"),
}


def _outputs_doc() -> str:
    shown = "; ".join(f"{scenario} {', '.join(keys)}" for scenario, keys in DEFAULT_OUTPUTS.items())
    return f"summary keys to analyse, comma-separated (default: {shown})"


@dataclass(frozen=True, kw_only=True)
class SensitivityOptions(WorkerOptions):
    """A sensitivity analysis's options: the method, the design's size, the outputs analysed,
    the seed, and where its points run (`WorkerOptions`)."""

    what = "sensitivity analysis's options"

    method: str = option("sobol", "sobol (first-order and total indices) or morris "
                         "(elementary effects)")
    samples: int = option(64, "N: Sobol' base samples, a power of two (N (2D + 2) runs), or "
                          "Morris trajectories (N (D + 1) runs)")
    outputs: tuple[str, ...] | None = option(None, _outputs_doc(), metavar="KEY,...")
    seed: int = option(0, "SALib's sampling and bootstrap seed")
