"""A sweep's identity: its settings (what must match for a folder's sweep to be resumed,
`sweep_config`) and each variant's unique key in the store (`store_key`, `store_keys`), two
variants of one key refused (`check_unique`)."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.plan import RunPlan
from mtc_mujoco.studies.sweep.grid import normal_value, variant_key


def sweep_config(base: RunPlan, names: Sequence[str]) -> dict[str, Any]:
    """sweep.json's settings: what must match for a folder's sweep to be resumed (the engine,
    scenario, given step and window, swept fields; the backend, the base run's changes and a
    drive table, by its content, when they are not the defaults)."""
    config: dict[str, Any] = {
        "engine": base.engine,
        "scenario": base.scenario,
        "timestep_s": base.timestep_s if base.timestep_given else None,
        "duration_s": base.duration_s if base.duration_given else None,
        "parameters": list(names),
    }
    if base.backend != "cpu":  # its rows are not C MuJoCo's: a CSV holds one backend's
        config["backend"] = base.backend
    changed = base.params.changed_fields()
    if changed:  # the base run's own values, however they were given (params or keywords)
        config["base"] = changed
    drive = base.drive.settings()
    if drive is not None:  # a table's kind, samples, span and sha256: another is refused
        config["drive"] = drive
    return config


def store_key(config: Mapping[str, Any], values: Mapping[str, Any],
              names: Sequence[str]) -> str:
    """The unique key of a variant's row in the store: the sweep's engine, scenario and run
    settings, and the variant's key (`grid.variant_key`, its normalised values)."""
    settings = {k: v for k, v in config.items() if k not in ("engine", "scenario")}
    return json.dumps(
        [config.get("engine"), config.get("scenario"), settings,
         [list(pair) for pair in zip(names, variant_key(values, names), strict=True)]],
        sort_keys=True,
    )


def store_keys(config: Mapping[str, Any], grid: Sequence[Mapping[str, Any]],
               names: Sequence[str]) -> list[str]:
    """`store_key` of every variant of ``grid``, the same text: the settings' part encoded
    once, each variant's values by JSON's own string encoder."""
    settings = {k: v for k, v in config.items() if k not in ("engine", "scenario")}
    head = json.dumps([config.get("engine"), config.get("scenario"), settings], sort_keys=True)
    head = head[:-1] + ", ["  # the list goes on with the values' list
    text = json.encoder.encode_basestring_ascii  # (json.dumps' own, ensure_ascii)
    return [
        head + ", ".join(f"[{text(n)}, {text(normal_value(n, values[n]))}]" for n in names)
        + "]]"
        for values in grid
    ]


def check_unique(config: Mapping[str, Any], grid: Sequence[Mapping[str, Any]],
                 names: Sequence[str]) -> list[str]:
    """Every variant's key; two variants with one key (``30`` and ``30.0``) are refused."""
    keys: list[str] = []
    seen: dict[str, int] = {}
    for i, key in enumerate(store_keys(config, grid, names)):
        values = grid[i]
        if key in seen:
            raise ArgumentError(
                f"variants {seen[key] + 1} and {i + 1} are the same run "
                f"({', '.join(f'{n}={normal_value(n, values[n])}' for n in names)}); "
                "give each value once"
            )
        seen[key] = i
        keys.append(key)
    return keys
