"""The paper's figures rebuilt from real runs: PNG, SVG and PDF files that exist and decode."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from mtc_mujoco.cli import build_parser
from mtc_mujoco.outputs import main_job
from mtc_mujoco.outputs.sections import sections
from mtc_mujoco.studies.optimal import report as optimal_report


@pytest.fixture(scope="module")
def job(written_report):
    """The report's `MainJob` (the main job without its own studies)."""
    return written_report[3]


@pytest.fixture(scope="module")
def written(job, tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    return out, main_job.make_figures(out, job)


def _plotted(paths):
    """The figures with curves: all but the optimal jump's, which without its study (the main
    job's, `reproduce`) is a one-line notice (`test_the_optimal_notice`)."""
    return [p for p in paths if p.stem != "optimal_jump"]


def test_the_optimal_notice_says_where_the_study_is(job, written):
    from PIL import Image

    assert job.data["optimal"] == {"skipped": optimal_report.NOT_COLLECTED}
    assert "reproduce" in optimal_report.NOT_COLLECTED
    _, paths = written
    with Image.open(next(p for p in paths if p.name == "optimal_jump.png")) as image:
        pixels = np.asarray(image.convert("L"), dtype=float)
    assert pixels.min() < 100  # the notice's text is drawn (white canvas: 255)


def test_the_main_job_has_every_run_the_figures_draw(job):
    runs = job.runs
    # OpenSim's runs join when it is installed (the test extras install it).
    assert all(runs.run(name) is not None for name in
               ("opensim", "opensim_free", "opensim_free_cm"))
    assert runs.rows and all(r.passed for r in runs.rows)
    assert runs.bondgraph_ankle.summary["pivot"] == "ankle"
    assert runs.mujoco_free.summary["scenario"] == "free"
    assert set(job.data) == {s.name for s in sections() if s.tasks is not None}


def test_the_figures_files_are_every_sections_figures():
    names = main_job.figure_files(("png",))
    # the paper's three, the free scenario's, the Hill study's two, the optimal jump's and
    # Kawakami's protocol's: each section's own, none twice
    assert len(names) == len(set(names)) == 8
    assert {"fig8_ankle_pivot.png", "hill_curves.png", "optimal_jump.png",
            "kawakami.png"} <= set(names)


def test_every_figure_is_written_as_png_and_svg(written):
    out, paths = written
    expected = set(main_job.figure_files())
    assert {p.name for p in paths} == expected
    assert {p.name for p in out.iterdir()} == expected  # no temporary files left
    for path in _plotted(paths):
        # A figure with axes, curves and labels is tens of kB; an empty canvas is ~2-5 kB.
        assert path.stat().st_size > 20_000, path


def test_png_decodes_and_is_not_blank(written):
    from PIL import Image

    _, paths = written
    for path in (p for p in _plotted(paths) if p.suffix == ".png"):
        with Image.open(path) as image:
            image.load()
            pixels = np.asarray(image.convert("L"), dtype=float)
        assert pixels.shape[0] > 300 and pixels.shape[1] > 500  # 110 dpi, >= 8 x 5 inches
        # White background with dark lines: std well above 0 (blank). 5 levels is a loose floor.
        assert pixels.std() > 5.0


def test_svg_parses(written):
    _, paths = written
    for path in (p for p in paths if p.suffix == ".svg"):
        assert ET.parse(path).getroot().tag.endswith("svg")


def test_figures_command_refuses_a_file_as_folder(tmp_path):
    parser = build_parser()
    target = tmp_path / "not_a_folder"
    target.write_text("x")
    args = parser.parse_args(["figures", "--out", str(target)])
    with pytest.raises(ValueError, match="is a file; name a folder"):
        args.handler(args)


@pytest.mark.slow  # every figure drawn again as a 300 dpi PDF; the PNG and SVG ones are quick
def test_print_figures_pdf_at_300_dpi(job, tmp_path):
    from PIL import Image

    paths = main_job.make_figures(tmp_path, job, dpi=300, formats=("png", "pdf"))
    assert {p.suffix for p in paths} == {".png", ".pdf"}
    for path in paths:
        if path.suffix == ".pdf":
            head = path.read_bytes()[:8]
            assert head.startswith(b"%PDF-") and path.stat().st_size > 10_000, path
        else:
            with Image.open(path) as image:
                # 300 dots per inch on the figure's inches (8 in wide at least); PIL reports the
                # pHYs chunk's rounding of 300 (299.9994), hence the 0.01.
                assert abs(image.info["dpi"][0] - 300) < 0.01
                assert image.width >= 8 * 300
    # Vector and raster files are the same run's: rewriting them gives the same bytes.
    again = main_job.make_figures(tmp_path / "again", job, dpi=300, formats=("png", "pdf"))
    for one, two in zip(sorted(paths), sorted(again), strict=True):
        assert one.read_bytes() == two.read_bytes(), one.name


def test_figures_in_words_and_one_time_unit(written):
    # Legends and axes in words: no summary token (plantarflexion_limit) and no upper-cased
    # jump names (NOCM); time in ms in every figure with a time axis (Kawakami's peaks have
    # none: they are peaks over the run, per movement).
    _, paths = written
    for path in (p for p in _plotted(paths) if p.suffix == ".svg"):
        text = path.read_text()
        assert "plantarflexion_limit" not in text and "NOCM" not in text, path.name
        assert "time [s]" not in text, path.name
        assert ("time [ms]" in text) != (path.stem == "kawakami"), path.name


@pytest.mark.parametrize("option, message", [
    (["--format", "png,jpg"], "--format png,jpg is not a list of distinct formats"),
    (["--format", "pdf,pdf"], "--format pdf,pdf is not a list of distinct formats"),
    (["--dpi", "5"], "--dpi must be a number from 10 to 2400"),
])
def test_figures_command_refuses_bad_options_before_any_run(tmp_path, option, message, capsys):
    from mtc_mujoco.cli import main

    assert main(["figures", "--out", str(tmp_path / "f"), *option]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "f").exists()
