"""The vertical force (and centre of pressure) of one C3D force platform, through ezc3d.

The rules (what is read, the centre-of-pressure formula) are stated in
`mtc_mujoco.core.measurement_readers`; this module reads the FORCE_PLATFORM and ANALOG groups.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any

import numpy as np

from mtc_mujoco.core.errors import ArgumentError, MissingDependency
from mtc_mujoco.core.input_files import check_input
from mtc_mujoco.core.measurement import UNITS, Measurement, check_finite, to_si

# FORCE_PLATFORM:TYPE -> the channels (0-based, of the plate's CHANNEL list) that sum to Fz
FZ_CHANNELS = {1: (2,), 2: (2,), 3: (4, 5, 6, 7)}
CHANNEL_COUNT = {1: 6, 2: 6, 3: 8}
# Below this vertical force the centre of pressure is left undefined (NaN): -M/Fz has no
# meaning without load. A choice: 5 % of Table 1's 400 N body weight.
COP_MIN_FORCE_N = 20.0


def _unit(text: str) -> str:
    """A C3D unit as `UNITS` spells it: "N.mm", "N*mm", "N mm" -> "Nmm"."""
    return "".join(ch for ch in str(text).strip() if ch not in ".*· ")


def _parameter(group: dict, name: str, path: Path, needed: bool = True) -> Any:
    entry = group.get(name)
    if entry is None or len(np.atleast_1d(entry["value"])) == 0:
        if needed:
            raise ArgumentError(f"{path}: FORCE_PLATFORM:{name} is missing; it cannot be read")
        return None
    return entry["value"]


def _open(path: Path) -> Any:
    try:
        import ezc3d
    except ImportError:
        raise MissingDependency(
            "reading a C3D needs ezc3d, which is not installed; pip install 'mtc_mujoco[c3d]'"
        ) from None
    check_input(path, "<data>")
    try:
        c3d = ezc3d.c3d(str(path))
    except Exception as error:  # noqa: BLE001 - ezc3d raises bare RuntimeErrors and IOErrors
        raise ArgumentError(f"{path} is not a readable C3D ({error})") from None
    _check_whole(path, c3d)
    return c3d


def header_frames(path: Path) -> int | None:
    """The frame count the C3D's own header states (its words 4 and 5: first and last frame,
    in the byte order its parameter section's processor type names), or None where the header
    cannot state it (65535 frames or more, counted in the parameters instead)."""
    with open(path, "rb") as handle:
        head = handle.read(512)
        if len(head) < 10:
            return None
        handle.seek(max(0, (head[0] - 1) * 512))
        parameters = handle.read(4)
    order = ">" if len(parameters) == 4 and parameters[3] == 86 else "<"  # 86: MIPS, big-endian
    first, last = struct.unpack(f"{order}HH", head[6:10])
    if last >= 65535 or last < first:
        return None
    return last - first + 1


def _check_whole(path: Path, c3d: Any) -> None:
    """Refuse a C3D holding fewer frames than its header states (a file cut short): ezc3d
    reads what is there and says nothing."""
    stated = header_frames(path)
    header = c3d["header"]["points"]
    read = int(header["last_frame"]) - int(header["first_frame"]) + 1
    if stated is not None and read < stated:
        raise ArgumentError(
            f"{path} holds {read} of the {stated} frames its header states: the file is cut "
            "short; copy or export it again"
        )


def _plate(path: Path, c3d: Any, platform: int) -> tuple[int, list[int], dict]:
    """(type, 0-based analog channels, the FORCE_PLATFORM group) of plate `platform`."""
    group = c3d["parameters"].get("FORCE_PLATFORM")
    used = 0 if group is None else int(np.atleast_1d(_parameter(group, "USED", path, False)
                                                     if "USED" in group else [0])[0])
    if used < 1:
        raise ArgumentError(
            f"{path} has no force-platform data (no FORCE_PLATFORM group, or USED = 0); export "
            "the trial with its force platforms"
        )
    if isinstance(platform, bool) or not isinstance(platform, int) or not 1 <= platform <= used:
        raise ArgumentError(f"<platform> must be a number from 1 to {used}, got {platform!r}")
    for name in ("TYPE", "CHANNEL", "ORIGIN"):
        entry = _parameter(group, name, path, needed=name != "ORIGIN")  # ORIGIN: type 2 only
        if entry is None:
            continue
        listed = np.asarray(entry)
        plates = listed.size if name == "TYPE" else (listed.shape[-1] if listed.ndim > 1 else 1)
        if plates < used:
            raise ArgumentError(
                f"{path}: FORCE_PLATFORM:USED is {used} but its {name} lists {plates} "
                "platform(s); the file's force-platform parameters are damaged: export it again"
            )
    kind = int(np.atleast_1d(_parameter(group, "TYPE", path))[platform - 1])
    if kind not in FZ_CHANNELS:
        raise ArgumentError(
            f"{path}: force platform {platform} is of type {kind}; types 1, 2 and 3 are read "
            "(export it as type 2: forces and moments)"
        )
    channels = np.asarray(_parameter(group, "CHANNEL", path)).reshape(CHANNEL_COUNT[kind], -1,
                                                                      order="F")
    return kind, [int(ch) - 1 for ch in channels[:, platform - 1]], group


def _channel(path: Path, c3d: Any, index: int) -> tuple[np.ndarray, str, str]:
    """One analog channel's samples, its label and unit as `UNITS` spells it."""
    analogs = c3d["data"]["analogs"]
    labels = c3d["parameters"]["ANALOG"]["LABELS"]["value"]
    units = c3d["parameters"]["ANALOG"].get("UNITS", {"value": []})["value"]
    if not 0 <= index < analogs.shape[1]:
        raise ArgumentError(f"{path}: FORCE_PLATFORM:CHANNEL names analog {index + 1}, absent")
    label = labels[index] if index < len(labels) else f"analog {index + 1}"
    if index >= len(units):
        raise ArgumentError(f"{path}: analog {label!r} has no ANALOG:UNITS entry (unit unknown)")
    return np.asarray(analogs[0, index, :], dtype=float), label, _unit(units[index])


def read_c3d(path: Path, platform: int = 1) -> Measurement:
    """The vertical force (Fz, SI) of C3D force platform `platform` (1-based), with its centre
    of pressure (types 1 and 2), at ANALOG:RATE from t = 0."""
    c3d = _open(path)
    kind, channels, group = _plate(path, c3d, platform)
    rate = float(np.atleast_1d(c3d["parameters"]["ANALOG"]["RATE"]["value"])[0])
    parts = [_channel(path, c3d, channels[k]) for k in FZ_CHANNELS[kind]]
    units = {unit for _, _, unit in parts}
    if len(units) != 1:
        raise ArgumentError(f"{path}: platform {platform}'s vertical channels have units {units}")
    (unit,) = units
    fz = np.sum([values for values, _, _ in parts], axis=0)
    label = "+".join(name for _, name, _ in parts)
    check_finite(str(path), label, fz)
    fz, si, line = to_si(label, unit, fz)
    if si != "N":
        raise ArgumentError(f"{path}: {label} is in {unit}, not a force unit")
    history = [f"read Fz of force platform {platform} (type {kind}, analog {label}, {unit}) "
               f"from {path.name} at {rate:g} Hz (ANALOG:RATE), t = 0 at its first sample"]
    history += [line] if line else []
    cop = None
    if kind in (1, 2):
        cop = _centre_of_pressure(path, c3d, kind, channels, group, platform, fz)
        history.append("centre of pressure from " + (
            "the plate's COP channels" if kind == 1 else
            "the moments: COPx = (-My + c Fx)/Fz - a, COPy = (Mx + c Fy)/Fz - b, (a, b, c) = "
            "FORCE_PLATFORM:ORIGIN") + f"; undefined where |Fz| < {COP_MIN_FORCE_N:g} N")
    time = np.arange(fz.size) / rate
    return Measurement(time, fz, "vertical_force", "N", str(path), f"platform {platform} Fz",
                       tuple(history), cop, ("x", "y"))


def _si_channel(path: Path, c3d: Any, index: int, dimension: str) -> np.ndarray:
    values, label, unit = _channel(path, c3d, index)
    if UNITS.get(unit, ("",))[0] != dimension:
        raise ArgumentError(f"{path}: analog {label!r} is in {unit!r}, not a {dimension} unit")
    return to_si(label, unit, values)[0]


def _centre_of_pressure(path: Path, c3d: Any, kind: int, channels: list[int], group: dict,
                        platform: int, fz: np.ndarray) -> np.ndarray:
    """(n, 2) [m] in the plate's axes about its working surface's centre; NaN without load."""
    loaded = np.abs(fz) >= COP_MIN_FORCE_N
    safe = np.where(loaded, fz, 1.0)
    if kind == 1:
        x, y = (_si_channel(path, c3d, channels[k], "length") for k in (3, 4))
    else:
        fx, fy = (_si_channel(path, c3d, channels[k], "force") for k in (0, 1))
        mx, my = (_si_channel(path, c3d, channels[k], "moment") for k in (3, 4))
        a, b, c = _origin_m(path, c3d, group, platform)
        x = (-my + c * fx) / safe - a
        y = (mx + c * fy) / safe - b
    cop = np.column_stack([x, y])
    cop[~loaded] = np.nan
    return cop


def _origin_m(path: Path, c3d: Any, group: dict, platform: int) -> np.ndarray:
    """FORCE_PLATFORM:ORIGIN of the plate in m (POINT:UNITS; m when absent, as ezc3d
    assumes), negated when its c is positive (the transducer lies below the surface)."""
    origins = np.asarray(_parameter(group, "ORIGIN", path), dtype=float).reshape(3, -1, order="F")
    origin = origins[:, platform - 1]
    units = c3d["parameters"].get("POINT", {}).get("UNITS", {"value": ["m"]})["value"] or ["m"]
    unit = _unit(units[0])
    if UNITS.get(unit, ("",))[0] != "length":
        raise ArgumentError(f"{path}: POINT:UNITS {units[0]!r} is not a length unit")
    origin = origin * UNITS[unit][1]
    return -origin if origin[2] > 0 else origin
