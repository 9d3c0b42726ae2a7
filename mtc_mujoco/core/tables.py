"""Quantity tables rendered from the summary schema: a row's label and each value's format are
its `SummaryKey`'s (`core.schema`), so the report, reproduction.md and the README's headline
table name and print a quantity as the command line does.

    quantity_table([QuantityRow(("tendon_force_peak_N",), "2600", "3081 ± 667")],
                   [("MuJoCo", summary)])
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.schema import SCHEMA, SummaryKey


@dataclass(frozen=True)
class QuantityRow:
    """One row: its summary keys (one, or a pair printed "a / b"), and the paper's and the
    experiment's values in words."""

    keys: tuple[str, ...]
    paper: str = "-"
    experiment: str = "-"


def _key(name: str) -> SummaryKey:
    key = SCHEMA.get(name)
    if key is None or not key.label:
        raise ArgumentError(f"summary key {name!r} has no label in the schema; give it one in "
                            "core/schema.py to put it in a table")
    return key


def row_label(keys: Sequence[str]) -> str:
    """The row's label: the key's; for a pair, the words both labels share at the start and at
    the end around what differs ("max tendon speed [m/s]" and "min tendon speed [m/s]": "max /
    min tendon speed [m/s]")."""
    labels = [_key(name).label.split(" ") for name in keys]
    if len(labels) == 1:
        return " ".join(labels[0])
    first, second = labels
    head = 0
    while head < min(len(first), len(second)) - 1 and first[head] == second[head]:
        head += 1
    tail = 0
    while (tail < min(len(first), len(second)) - head - 1
           and first[-1 - tail] == second[-1 - tail]):
        tail += 1
    middle = [" ".join(words[head:len(words) - tail]) for words in labels]
    return " ".join([*first[:head], " / ".join(middle), *first[len(first) - tail:]])


def cell(summary: Mapping[str, Any], keys: Sequence[str], missing: str = "-") -> str:
    """The row's values in ``summary``, each in its key's format, joined by " / "; ``missing``
    where one is absent."""
    values = [summary.get(name) for name in keys]
    if any(value is None for value in values):
        return missing
    return " / ".join(_key(name).fmt.format(value)
                      for name, value in zip(keys, values, strict=True))


def quantity_table(rows: Sequence[QuantityRow], columns: Sequence[tuple[str, Mapping[str, Any]]],
                   *, experiment: str = "experiment", missing: str = "-",
                   right_align: bool = False) -> str:
    """A markdown table: quantity, paper, ``experiment`` (its heading), then one column per
    (heading, summary); ``right_align`` aligns the value columns right."""
    value_align = "---:|" if right_align else "---|"
    lines = [
        f"| quantity | paper | {experiment} | " + " | ".join(h for h, _ in columns) + " |",
        "|---|---|---|" + value_align * len(columns),
    ]
    for row in rows:
        cells = [cell(summary, row.keys, missing) for _, summary in columns]
        lines.append(f"| {row_label(row.keys)} | {row.paper} | {row.experiment} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)
