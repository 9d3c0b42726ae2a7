"""OpenSim's text formats for results: a time series as .sto, the coordinates as .mot.

Both are OpenSim "Storage" files: a header of `key=value` lines closed by `endheader`, then one
tab-separated row of column labels starting with `time`, then one row per sample. They are written
as text here (no OpenSim needed to write them, so every engine can), in the layout OpenSim's own
`STOFileAdapter` writes and reads (`opensim.TimeSeriesTable(path)`, the GUI's File > Load Motion
and its plotter):

  timeseries.sto: every time-series column in SI units, labelled with its SI name
                  (`tendon_force_N`, ...); `inDegrees=no`.
  coordinates.mot: the OpenSim model's coordinates (`engines.opensim.model`, the same names), the
                  toe angle in degrees, the translations in metres; `inDegrees=yes`, so the GUI
                  plays it on the exported model (`mtc-mujoco export-osim`).
"""

from __future__ import annotations

import math

import numpy as np

# The OpenSim model's coordinates (engines.opensim.model names its joints' coordinates so), in
# .mot order: (coordinate, time-series column, factor from the column's SI unit to the .mot's).
MOT_COORDINATES = (
    ("toe_angle", "foot_angle_rad", 180.0 / math.pi),
    ("tibia_z", "body_height_m", 1.0),
    ("ankle_slot_x", "ankle_slot_x_m", 1.0),
    ("junction_x", "junction_x_m", 1.0),
    ("junction_z", "junction_z_m", 1.0),
)


def _storage_text(name: str, labels: list[str], columns: list[np.ndarray], degrees: bool) -> str:
    rows = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    if not np.all(np.isfinite(rows)):
        raise FloatingPointError(f"non-finite values in {name}; the run diverged")
    header = [
        name,
        "version=1",
        f"nRows={rows.shape[0]}",
        f"nColumns={rows.shape[1]}",
        f"inDegrees={'yes' if degrees else 'no'}",
        "endheader",
        "\t".join(labels),
    ]
    # repr: the shortest text that reads back to the same double
    body = ["\t".join(repr(float(v)) for v in row) for row in rows]
    return "\n".join(header + body) + "\n"


def sto_text(ts: dict[str, np.ndarray], columns: list[str], name: str = "timeseries") -> str:
    """The time series as a .sto: `time`, then `columns` (all but time_s, in the CSV's order)."""
    columns = [c for c in columns if c != "time_s"]
    return _storage_text(
        name, ["time", *columns], [ts["time_s"], *(ts[c] for c in columns)], degrees=False
    )


def coordinate_columns(ts: dict[str, np.ndarray], toe_to_ankle_m: float) -> dict:
    """The model's coordinates from a time series, by .mot name, in the .mot's units.

    Engines that do not report the ankle pin's travel along its slot get it from the closed loop,
    l1 (1 - cos theta) (exact for a rigid closure); the junction's coordinates are written only
    when the engine reports them (MuJoCo and the bond graph do not: its start is then the model's).
    """
    out = {}
    for coordinate, column, factor in MOT_COORDINATES:
        if column in ts:
            out[coordinate] = np.asarray(ts[column], dtype=float) * factor
        elif coordinate == "ankle_slot_x":
            out[coordinate] = toe_to_ankle_m * (1.0 - np.cos(ts["foot_angle_rad"]))
    return out


def mot_text(ts: dict[str, np.ndarray], toe_to_ankle_m: float, name: str = "coordinates") -> str:
    """The coordinates as a .mot (toe angle in degrees): what the GUI plays on the .osim."""
    coordinates = coordinate_columns(ts, toe_to_ankle_m)
    return _storage_text(
        name, ["time", *coordinates], [ts["time_s"], *coordinates.values()], degrees=True
    )
