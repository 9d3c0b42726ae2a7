"""A sweep's grid: ``NAME=START:STOP:N`` and ``NAME=v1,v2`` specs, their Cartesian product,
each variant's Parameters, and the key of a variant (used by `mtc_mujoco.studies.sweep.run`,
which re-exports these names)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from typing import Any

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.parameters import CHOICE_FIELDS, Parameters, check_field_name
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.core.reads import unread_by, why_unread
from mtc_mujoco.core.validation import count_text
from mtc_mujoco.engines.registry import REGISTRY

MAX_VARIANTS = 100_000

GridSpec = tuple[str, Sequence[Any]]  # a swept field and its values
Variant = dict[str, Any]  # one variant's swept values, by field


def normal_value(name: str, value: Any) -> str:
    """A swept value as a variant's key holds it: a choice's name, a number's float ``repr``
    (so ``30`` and ``30.0`` are one value)."""
    if name in CHOICE_FIELDS:
        return str(value)
    return repr(float(value))


def variant_key(values: Mapping[str, Any], names: Sequence[str]) -> tuple[str, ...]:
    """The key of a variant: its swept values (``names``, in order) normalised. Rows read
    back and grid points match by it, and the sweep's store keys its rows by it with the
    sweep's settings (`keys.store_key`)."""
    return tuple(normal_value(n, values[n]) for n in names)


def parse_param_spec(text: str) -> tuple[str, list[Any]]:
    """``NAME=START:STOP:N`` (N values, ends included) or ``NAME=v1,v2,...`` or ``NAME=v``."""
    name, sep, raw = text.partition("=")
    name, raw = name.strip(), raw.strip()
    if not sep or not name or not raw:
        raise ArgumentError(
            f"<specs> {text!r} is malformed; write NAME=START:STOP:N or NAME=v1,v2,... "
            "e.g. body_mass_kg=30:60:4"
        )
    check_field_name(name)
    values: list[Any]
    if name in CHOICE_FIELDS:
        if ":" in raw:
            raise ArgumentError(
                f"<specs> {text!r}: {name} takes names, e.g. {','.join(CHOICE_FIELDS[name])}"
            )
        values = [v.strip() for v in raw.split(",")]
    elif ":" in raw:
        values = _parse_range(text, name, raw)
    else:
        values = [_number(text, v) for v in raw.split(",")]
    if len(set(values)) != len(values):
        raise ArgumentError(f"<specs> {text!r} repeats a value; give each value once")
    return name, values


def _number(text: str, raw: str) -> float:
    try:
        value = float(raw.strip())
    except ValueError:
        raise ArgumentError(f"<specs> {text!r}: {raw.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise ArgumentError(f"<specs> {text!r}: {raw.strip()!r} is not a finite number")
    return value


def _parse_range(text: str, name: str, raw: str) -> list[float]:
    parts = raw.split(":")
    if len(parts) != 3:
        raise ArgumentError(
            f"<specs> {text!r}: a range is START:STOP:N with N values, e.g. {name}=30:60:4"
        )
    start, stop = _number(text, parts[0]), _number(text, parts[1])
    try:
        count = int(parts[2])
    except ValueError:
        raise ArgumentError(
            f"<specs> {text!r}: N = {parts[2]!r} must be a whole number >= 1"
        ) from None
    if count < 1:
        raise ArgumentError(f"<specs> {text!r}: N = {count} must be at least 1")
    if count > MAX_VARIANTS:  # refused before any value is made
        raise ArgumentError(
            f"<specs> {text!r}: N = {count_text(count)} is more than a sweep's {MAX_VARIANTS} "
            "variants; "
            "use fewer"
        )
    if count > 1 and start == stop:
        raise ArgumentError(f"<specs> {text!r}: START equals STOP; give one value or N = 1")
    return grid_points(start, stop, count)


GRID_DIGITS = 12  # significant digits of a range's points: decimal ends give decimal points


def grid_points(start: float, stop: float, count: int) -> list[float]:
    """`count` evenly spaced points from `start` to `stop`, ends included: start + i step, each
    rounded to `GRID_DIGITS` significant digits, so that decimal ends give the decimals they
    name (0.2, not the 0.19999999999999998 of binary arithmetic) and a sweep runs and writes
    those. Where the rounding would merge neighbouring points (a range narrower than 1e-12 of
    its ends), the points are left unrounded."""
    if count == 1:
        return [float(start)]
    step = (stop - start) / (count - 1)
    exact = [start + i * step for i in range(count - 1)] + [stop]
    rounded = [float(f"{v:.{GRID_DIGITS}g}") for v in exact]
    return rounded if len(set(rounded)) == count else [float(v) for v in exact]


def checked_specs(specs: object) -> list[GridSpec]:
    """``specs`` as (field name, values) pairs: a list of pairs, or a mapping of each name to
    its values (in its order). A string, a pair that is not one, or a field without values is
    refused naming the fix (`parse_param_spec` reads ``NAME=v1,v2``)."""
    if isinstance(specs, dict):
        specs = list(specs.items())
    if isinstance(specs, str | bytes) or not isinstance(specs, list | tuple):
        raise ArgumentError(
            f"<specs> must be (name, values) pairs or a dict of name: values, got "
            f"{type(specs).__name__}; parse_param_spec reads a text such as 'NAME=v1,v2'"
        )
    out: list[GridSpec] = []
    for spec in specs:
        if (not isinstance(spec, list | tuple) or len(spec) != 2 or not isinstance(spec[0], str)
                or isinstance(spec[1], str | bytes) or not hasattr(spec[1], "__iter__")):
            raise ArgumentError(
                f"<specs>: {spec!r} is not a (name, values) pair, e.g. "
                "('body_mass_kg', [30, 40])"
            )
        values = list(spec[1])
        if not values:
            raise ArgumentError(f"<specs>: {spec[0]} has no values; give it at least one")
        out.append((spec[0], values))
    return out


def expand_grid(specs: Sequence[GridSpec] | Mapping[str, Sequence[Any]]) -> list[Variant]:
    """The Cartesian product, the last parameter varying fastest."""
    pairs = checked_specs(specs)
    names = [name for name, _ in pairs]
    if len(set(names)) != len(names):
        repeated = next(n for n in names if names.count(n) > 1)
        raise ArgumentError(f"{repeated} is given twice in <specs>; give each parameter once")
    for name, values in pairs:
        _check_distinct(name, values)
    total = math.prod(len(values) for _, values in pairs)
    if total > MAX_VARIANTS:
        raise ArgumentError(
            f"the grid has {count_text(total)} variants, more than {MAX_VARIANTS}; use fewer"
        )
    return [
        dict(zip(names, combo, strict=True)) for combo in itertools.product(*(v for _, v in pairs))
    ]


def _check_distinct(name: str, values: Sequence[Any]) -> None:
    """Refuse a value given twice, however it is written (``30`` and ``30.0`` are one run)."""
    seen: dict[str, Any] = {}
    for value in values:
        try:
            normal = normal_value(name, value)
        except (TypeError, ValueError):
            continue  # not a number: `variant_parameters` refuses it, naming its variant
        if normal in seen:
            raise ArgumentError(
                f"{name} in <specs> gives {normal} twice (as {seen[normal]!r} and {value!r}); "
                "a repeat is refused, not collapsed: give each value once"
            )
        seen[normal] = value


def describe_variant(values: Mapping[str, Any]) -> str:
    """A variant's values as "name=value, ..." for messages."""
    return ", ".join(f"{k}={v}" for k, v in values.items())


def variant_parameters(grid: Sequence[Mapping[str, Any]],
                       base: Parameters | None = None) -> list[Parameters]:
    """Every variant's Parameters; a refused value names its variant."""
    base = base or Parameters()
    out = []
    for i, values in enumerate(grid):
        try:
            out.append(base.replace(**values))
        except ValueError as error:
            raise ArgumentError(
                f"variant {i + 1} of {len(grid)} ({describe_variant(values)}): {error}"
            ) from None
    return out


def check_swept_read(base: RunPlan, params_list: Sequence[Parameters],
                     names: Sequence[str]) -> None:
    """Refuse, before any work, a swept field that some variant's run does not read: its rows
    would repeat one another whatever the value (a field set and ignored)."""
    capabilities = REGISTRY[base.engine].capabilities
    for params in params_list:
        unread = unread_by(capabilities.reads, base.scenario, [params], names, base.drive)
        if unread:
            why = why_unread(unread[0], base.scenario, capabilities.label, params, base.drive)
            raise ArgumentError(
                f"{unread[0]} is swept but {_variants_text(params, names)} do not read it "
                f"({why}); drop it, or sweep it where every variant reads it"
            )


def _variants_text(params: Parameters, names: Sequence[str]) -> str:
    """The variants like ``params``, as a refusal names them ("the variants with muscle_model
    eq1"; "the runs" when no choice is swept)."""
    choices = [f"{name} {getattr(params, name)}" for name in names if name in CHOICE_FIELDS]
    return f"the variants with {', '.join(choices)}" if choices else "the runs"
