"""The registry of the report's sections: the outputs layer's own (the paper's figures) and
every study's, found as ``SECTION`` or ``SECTIONS`` in ``mtc_mujoco.studies.<study>.report``,
in their `ReportSection.order`."""

from __future__ import annotations

import functools
import importlib
import importlib.util
import pkgutil

from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.report_section import ReportSection


@functools.cache
def sections() -> tuple[ReportSection, ...]:
    """Every registered section, in report order (RunFailure on two sections of one name or
    two figures of one name: each is one file)."""
    import mtc_mujoco.studies
    from mtc_mujoco.outputs import figures

    found: list[ReportSection] = [figures.SECTION]
    for study in sorted(m.name for m in pkgutil.iter_modules(mtc_mujoco.studies.__path__)):
        name = f"mtc_mujoco.studies.{study}.report"
        if importlib.util.find_spec(name) is None:
            continue
        module = importlib.import_module(name)
        found += getattr(module, "SECTIONS", ())
        if hasattr(module, "SECTION"):
            found.append(module.SECTION)
    ordered = tuple(sorted(found, key=lambda s: (s.order, s.name)))
    _check(ordered)
    return ordered


def _check(found: tuple[ReportSection, ...]) -> None:
    names = [s.name for s in found]
    figures = [f.name for s in found for f in s.figures]
    for kind, items in (("section", names), ("figure", figures)):
        repeated = sorted({n for n in items if items.count(n) > 1})
        if repeated:
            raise RunFailure(f"two report {kind}s are named {repeated[0]!r}; rename one")


def figure_names() -> tuple[str, ...]:
    """Every section's figures, in report order."""
    return tuple(f.name for s in sections() for f in s.figures)
