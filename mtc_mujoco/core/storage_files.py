"""OpenSim's text formats for results: a time series as .sto, the coordinates as .mot.

Both are OpenSim "Storage" files: a header of `key=value` lines closed by `endheader`, a
tab-separated row of labels starting with `time`, then one row per sample, written as text here
(no OpenSim needed) in the layout OpenSim's own `STOFileAdapter` reads. The files:
timeseries.sto (every time-series column, SI names, `inDegrees=no`); coordinates.mot (the OpenSim
model's coordinates, the toe angle in degrees, `inDegrees=yes`, so the GUI plays it on the
exported model); grf.mot (the force plate as OpenSim's ground reaction files hold one, in the
model's ground frame, Y up: force, point at the toe and torque); external_loads.xml (an
ExternalLoads with one ExternalForce `toe_reaction` on the `foot`, reading grf.mot). Each column:
the docs' file-formats page.
"""

from __future__ import annotations

import math

import numpy as np

# The OpenSim model's coordinates (engines.opensim.model names its joints' coordinates so), in
# .mot order: (coordinate, time-series column, factor from the column's SI unit to the .mot's).
# The model is Y up: its junction_ty is the package's height z.
MOT_COORDINATES = (
    ("toe_plantarflexion", "foot_angle_rad", 180.0 / math.pi),
    ("tibia_ty", "body_height_m", 1.0),
    ("ankle_slot_tx", "ankle_slot_x_m", 1.0),
    ("junction_tx", "junction_x_m", 1.0),
    ("junction_ty", "junction_z_m", 1.0),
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


def coordinate_columns(ts: dict[str, np.ndarray], geometry: dict[str, float]) -> dict:
    """Every coordinate of the model from a time series, by .mot name, in the .mot's units.

    ``geometry`` holds the run's toe_to_ankle_m, toe_to_heel_m, shank_length_m and
    tendon_slack_length_m (its parameters). Engines that do not report the ankle pin's travel
    along its slot get it from the closed loop, l1 (1 - cos theta) (exact for a rigid closure);
    those that do not report the junction's position (the closed form, the bond graph, MuJoCo)
    get it on the heel-knee line, slack plus elongation from the heel (`junction_on_line`).
    """
    out = {}
    junction = None
    for coordinate, column, factor in MOT_COORDINATES:
        if column in ts:
            out[coordinate] = np.asarray(ts[column], dtype=float) * factor
        elif coordinate == "ankle_slot_tx":
            out[coordinate] = geometry["toe_to_ankle_m"] * (1.0 - np.cos(ts["foot_angle_rad"]))
        else:
            junction = junction if junction is not None else junction_on_line(ts, geometry)
            out[coordinate] = junction[0 if coordinate == "junction_tx" else 1]
    return out


def junction_on_line(ts: dict[str, np.ndarray], geometry: dict[str, float]) -> np.ndarray:
    """The junction (x, height) [m] where the tendon ends on the heel-knee line: the heel
    (-l2 cos theta, l2 sin theta) plus slack + elongation along the line to the knee
    (-l2, shank + h). Exact for a massless junction; the models' light bead sits off the line by
    its inertia alone."""
    theta = np.asarray(ts["foot_angle_rad"], dtype=float)
    l2 = geometry["toe_to_heel_m"]
    heel = np.array([-l2 * np.cos(theta), l2 * np.sin(theta)])
    knee = np.array([-l2 + 0.0 * theta, geometry["shank_length_m"] + ts["body_height_m"]])
    line = knee - heel
    along = geometry["tendon_slack_length_m"] + np.asarray(ts["tendon_elongation_m"], dtype=float)
    return heel + along * line / np.hypot(*line)


def mot_text(ts: dict[str, np.ndarray], geometry: dict[str, float],
             name: str = "coordinates") -> str:
    """The coordinates as a .mot (toe angle in degrees): what the GUI plays on the .osim;
    ``geometry`` as for `coordinate_columns`."""
    coordinates = coordinate_columns(ts, geometry)
    return _storage_text(
        name, ["time", *coordinates], [ts["time_s"], *coordinates.values()], degrees=True
    )


GRF_FILE = "grf.mot"
EXTERNAL_LOADS_FILE = "external_loads.xml"
# The OpenSim model's plate body (engines.opensim.model names it so), which the force acts on.
FORCE_PLATE_BODY = "foot"
# OpenSim's column prefixes for a force plate: each names three columns ending in x, y, z.
FORCE_PREFIX, POINT_PREFIX, TORQUE_PREFIX = "ground_force_v", "ground_force_p", "ground_torque_"
# OpenSim's XML document version; 4.0's format, which every 4.x release reads.
OPENSIM_DOCUMENT_VERSION = 40000


def grf_columns(ts: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The force plate of a run in OpenSim's ground frame (Y up), by grf.mot column: the toe
    reaction along Y at the toe (the origin), the toe moment about +Z (see the module)."""
    zero = np.zeros_like(np.asarray(ts["time_s"], dtype=float))
    vertical = np.asarray(ts["toe_reaction_force_N"], dtype=float)
    moment = np.asarray(ts["toe_moment_Nm"], dtype=float)
    columns = {}
    for prefix, (x, y, z) in (
        (FORCE_PREFIX, (zero, vertical, zero)),
        (POINT_PREFIX, (zero, zero, zero)),
        (TORQUE_PREFIX, (zero, zero, moment)),
    ):
        columns.update({f"{prefix}x": x, f"{prefix}y": y, f"{prefix}z": z})
    return columns


def grf_text(ts: dict[str, np.ndarray], name: str = "grf") -> str:
    """The run's force plate as grf.mot (`grf_columns`), `inDegrees=no`."""
    columns = grf_columns(ts)
    return _storage_text(
        name, ["time", *columns], [ts["time_s"], *columns.values()], degrees=False
    )


def external_loads_text(datafile: str = GRF_FILE, source: str = "grf") -> str:
    """OpenSim's ExternalLoads for grf.mot: the ExternalForce `toe_reaction` on the foot, its
    force and point in ground (`source`: the Storage name grf.mot's header gives)."""
    return f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="{OPENSIM_DOCUMENT_VERSION}">
	<ExternalLoads name="external_loads">
		<objects>
			<ExternalForce name="toe_reaction">
				<applied_to_body>{FORCE_PLATE_BODY}</applied_to_body>
				<force_expressed_in_body>ground</force_expressed_in_body>
				<point_expressed_in_body>ground</point_expressed_in_body>
				<force_identifier>{FORCE_PREFIX}</force_identifier>
				<point_identifier>{POINT_PREFIX}</point_identifier>
				<torque_identifier>{TORQUE_PREFIX}</torque_identifier>
				<data_source_name>{source}</data_source_name>
			</ExternalForce>
		</objects>
		<groups />
		<datafile>{datafile}</datafile>
	</ExternalLoads>
</OpenSimDocument>
"""
