"""The report of the outputs' tests, written once per session from real runs (`report`'s own
path: the main job's graph on every core, its figures, a tiny clip, report.md)."""

from __future__ import annotations

import dataclasses
import functools

import pytest

CLIP = {"size": "96x54", "fps": 5.0, "slowmo": 2.0}  # a tiny clip keeps the session short
# Kawakami's band at 4 draws without the bond graph (the report's: 256 draws and the graph,
# 35 s of a core): these tests hold the report's assembly, not the band's numbers
# (tests/studies/kawakami hold those)
KAWAKAMI = {"samples": 4, "graph": False}


def _sections() -> tuple:
    """The registered sections, the Hill section's Kawakami protocol at `KAWAKAMI`."""
    from mtc_mujoco.outputs.sections import sections
    from mtc_mujoco.studies.hill import report as hill_report
    from mtc_mujoco.studies.hill.options import HillOptions

    options = HillOptions()
    options = options.replace(kawakami=options.kawakami.replace(**KAWAKAMI))
    return tuple(dataclasses.replace(s, tasks=functools.partial(hill_report.tasks, options))
                 if s.name == "hill" else s for s in sections())


@pytest.fixture(scope="session")
def report_clip() -> dict:
    """The clip options of `written_report`."""
    return dict(CLIP)


@pytest.fixture(scope="session")
def written_report(tmp_path_factory):
    """(report.md's path, its text, whether a clip was made, the `MainJob` it came from)."""
    from mtc_mujoco.core.transactions import OutputSet
    from mtc_mujoco.outputs import rendering, report

    try:
        rendering.check_gl()  # probes a context in a subprocess
        make_clip = True
    except rendering.GLUnavailable:
        make_clip = False  # the numbers and figures are still tested; the clip test skips
    out = tmp_path_factory.mktemp("report")
    outputs = OutputSet(out, report.report_files(CLIP, make_clip), owner="report")
    clip = report.check_clip(out, CLIP, make_clip)
    with outputs as staging:
        job = report.write_report_into(staging, clip if make_clip else None, None,
                                       studies=False, desc="report", chosen=_sections())
    path = out / "report.md"
    return path, path.read_text(), make_clip, job


def pytest_collection_modifyitems(items):
    """The tests of `written_report` in one xdist group (one worker runs them all, so the
    report is written once per session, not once per worker: ``--dist loadgroup``)."""
    for item in items:
        if "written_report" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.xdist_group("report"))
