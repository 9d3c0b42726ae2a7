"""``mtc-mujoco kawakami``: the protocol on both presets beside the measured values, in process;
kawakami.json and kawakami.png; its options built from `KawakamiOptions`; bad input refused
in one line with nothing written."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mtc_mujoco.cli.main import build_parser, main
from mtc_mujoco.studies.kawakami.options import KawakamiOptions

FORCE_BAND = (3081 - 667, 3081 + 667)  # the measured mean +- SD, as the paper quotes it [N]
ELONGATION_BAND = (25.0, 35.0)  # "about 30 mm" read as +- 5 mm


def _check_written(out, stdout: str, samples: int) -> None:
    """What the command printed and wrote, against the numbers it wrote."""
    for text in ("paper", "in-vivo", "3081 ± 667 N", "about 30 mm", "over the run",
                 "in plantar flexion"):
        assert text in stdout, text
    data = json.loads((out / "kawakami.json").read_text())
    assert set(data["presets"]) == {"paper", "in-vivo"}
    measured = data["measured"]
    assert (measured["force"]["low"], measured["force"]["high"]) == FORCE_BAND
    assert (measured["elongation"]["low"], measured["elongation"]["high"]) == ELONGATION_BAND
    assert all("Kawakami et al. (2002)" in m["source"] for m in measured.values())
    for preset in data["presets"].values():
        for movement in ("nocm", "cm"):
            reading = preset["movements"][movement]
            phase = reading["plantar_flexion"]
            for key in ("mtu_average_power_W", "mtu_work_J", "fascicle_length_at_onset_mm",
                        "fascicle_change_in_phase_mm"):
                assert np.isfinite(phase[key]), key
            # each flag is its number against the band (the band's ends included)
            inside = reading["inside_measured_band"]
            force, elongation = reading["tendon_force_peak_N"], reading["tendon_elongation_peak_mm"]
            assert inside["over_the_run"]["force"] == (FORCE_BAND[0] <= force <= FORCE_BAND[1])
            assert inside["over_the_run"]["elongation"] == (
                ELONGATION_BAND[0] <= elongation <= ELONGATION_BAND[1])
            assert inside["in_plantar_flexion"]["force"] == (
                FORCE_BAND[0] <= phase["peak_achilles_force_N"] <= FORCE_BAND[1])
        assert "before_plantar_flexion" in preset["movements"]["cm"]
    assert data["band"]["samples"] == samples and data["band"]["peaks"] == "over_the_run"
    from PIL import Image

    with Image.open(out / "kawakami.png") as image:
        pixels = np.asarray(image.convert("L"), dtype=float)
    assert pixels.shape[1] > 800 and pixels.std() > 5.0  # drawn, not blank


def test_kawakami_prints_both_presets_and_writes_its_files(tmp_path, capsys):
    # reduced draws (2): the numbers of both presets and the files; the full default below
    out = tmp_path / "k"
    assert main(["kawakami", "--preset", "paper", "--preset", "in-vivo", "--samples", "2",
                 "--threads", "1", "--out", str(out)]) == 0
    _check_written(out, capsys.readouterr().out, samples=2)
    # the in-vivo muscle pulls 3.5 kN isometric; only lengthening fibres pull more, up to the
    # eccentric plateau fvmax = 1.4 times it: a bound on every tendon force of its runs
    data = json.loads((out / "kawakami.json").read_text())
    for reading in data["presets"]["in-vivo"]["movements"].values():
        assert reading["tendon_force_peak_N"] < 1.4 * 3500.0


@pytest.mark.slow
def test_kawakami_as_the_issue_states_it(tmp_path, monkeypatch, capsys):
    # the command exactly as documented, its default draws, into the current folder
    monkeypatch.chdir(tmp_path)
    assert main(["kawakami", "--preset", "paper", "--preset", "in-vivo"]) == 0
    _check_written(tmp_path, capsys.readouterr().out,
                   samples=KawakamiOptions.default("samples"))


def test_its_options_are_the_options_objects_fields():
    sub = next(a for a in build_parser()._actions if hasattr(a, "choices") and a.choices
               and "kawakami" in a.choices).choices["kawakami"]
    actions = {a.dest: a for a in sub._actions}
    for name in ("presets", "engine", "load_fraction", "cm_low_excitation", "cm_onset_s",
                 "band", "samples", "seed", "threads", "graph"):
        assert name in actions, name
        assert actions[name].default is None  # the default is the class's, not the parser's
    assert f"(default: {KawakamiOptions.default('samples')})" in actions["samples"].help
    assert "graph_sample_s" not in actions  # not an option of the command line


@pytest.mark.parametrize("argv, message", [
    (["--preset", "invivo"], "unknown --preset 'invivo'; the presets: paper, in-vivo"),
    (["--preset", "paper", "--preset", "paper"], "a preset is given twice"),
    (["--samples", "1"], "--samples must be a whole number >= 2, got 1"),
    (["--samples", "0"], "--samples must be a whole number >= 2, got 0"),
    (["--samples", "100000"], "--samples 100000 is more than 50000 draws"),
    (["--cm-onset", "0.6"], "--cm-onset must lie in [0, 0.5712) s"),
    (["--load-fraction", "5e-324"], "--load-fraction 5e-324 gives the paper preset's protocol"),
    (["--load-fraction", "1.5"], "--load-fraction must lie in (0, 1)"),
    (["--threads", "0"], "--threads"),
])
def test_bad_input_is_refused_in_one_line_before_any_run(tmp_path, capsys, argv, message):
    out = tmp_path / "k"
    assert main(["kawakami", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not out.exists()
