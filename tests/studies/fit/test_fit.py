"""Fitting Parameters fields to a measured trace (the closed form's tendon force): the 95 %
intervals cover the truth (one trace, and 50 noise seeds against the binomial acceptance
region), the three file formats give one fit, the free jump's toe force gives back Eq. 1,
unidentifiable parameters get no interval, lmfit's profile intervals agree with the Wald and
the package's own profile ones, and every bad input is refused in one line with nothing
written."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from recordings import write_c3d, write_csv, write_mot
from scipy.stats import binom

from mtc_mujoco.cli import main
from mtc_mujoco.core.errors import RunFailure
from mtc_mujoco.core.measurement import from_arrays
from mtc_mujoco.engines.closed_form import solve
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.studies.fit.outputs import fit

# The synthetic truth: Eq. 1 with A below C (the box then holds A <= C with room either side).
TRUE = {"force_amplitude_N": 1000.0, "force_offset_N": 1300.0, "force_frequency_rad_per_s": 5.5}
RANGES = {"force_amplitude_N": (500.0, 1200.0), "force_offset_N": (1200.0, 2000.0),
          "force_frequency_rad_per_s": (3.0, 8.0)}
NOISE_N = 5.0  # standard deviation of the added noise [N]
RATE_HZ = 1000.0


@pytest.fixture(scope="module")
def paper_trace():
    """The closed form's tendon force at TRUE, sampled at 1 kHz over pi/omega."""
    run = simulate("paper", "analytic", timestep_s=1.0 / RATE_HZ, **TRUE)
    return run.timeseries["time_s"], run.timeseries["tendon_force_N"]


def _noisy(trace, seed, sigma=NOISE_N):
    t, y = trace
    return t, y + np.random.default_rng(seed).normal(0.0, sigma, t.size)


def _fit_paper(t, y, **kwargs):
    # The model on the data's own 1 ms grid; the global pass left out (the half period is
    # unimodal in omega over this box from the start the range gives), so 50 fits take ~2 s.
    kwargs = {"engine": "analytic", "timestep_s": 1.0 / RATE_HZ, "starts": 0, **kwargs}
    return fit(from_arrays(t, y, "tendon_force_N"), "tendon_force_N", RANGES, **kwargs)


def _covered(result) -> dict[str, bool]:
    return {name: p.ci95[0] <= TRUE[name] <= p.ci95[1] for name, p in result.parameters.items()}


def test_every_true_value_lies_in_its_interval(paper_trace, tmp_path):
    result = _fit_paper(*_noisy(paper_trace, seed=0), starts=16, out=tmp_path / "fit")
    assert all(_covered(result).values()), result.parameters
    assert all(p.identifiable and p.at_bound is None for p in result.parameters.values())
    # s estimates the noise: n - p = 569 degrees of freedom give it a 3 % standard error.
    assert result.sigma == pytest.approx(NOISE_N, rel=0.1)
    record = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert record["parameters"]["force_amplitude_N"]["ci95"] == list(
        result.parameters["force_amplitude_N"].ci95)
    assert record["model_runs"] == result.model_runs > 17  # the global pass alone is 17
    assert record["correlation"]["names"] == list(RANGES)
    assert (tmp_path / "fit" / "fit.png").stat().st_size > 10_000
    lines = (tmp_path / "fit" / "fit_timeseries.csv").read_text().splitlines()
    assert lines[0] == ("time_s,measured_tendon_force_N,model_tendon_force_N,residual_N,weight")
    assert len(lines) == 1 + paper_trace[0].size


def test_coverage_over_50_seeds_lies_in_the_binomial_acceptance_region(paper_trace):
    # 50 independent 95 % intervals cover the truth X ~ Binomial(50, 0.95) times, for each of
    # the three parameters. The acceptance region holds the three counts together at 95 %
    # (Bonferroni: at most 2.5 % / 3 below each, nothing cut above since P(X = 50) = 0.95^50
    # = 0.077): P(X <= 42) = 0.0032 <= 0.0083 < P(X <= 43) = 0.0118, so X in [43, 50].
    tail = 0.025 / len(TRUE)
    low, high = int(binom.ppf(tail, 50, 0.95)), 50
    assert low == 43 and binom.cdf(low - 1, 50, 0.95) <= tail < binom.cdf(low, 50, 0.95)
    counts = dict.fromkeys(TRUE, 0)
    for seed in range(50):
        for name, inside in _covered(_fit_paper(*_noisy(paper_trace, seed))).items():
            counts[name] += inside
    assert all(low <= count <= high for count in counts.values()), counts


def test_csv_mot_and_c3d_give_the_same_fit(tmp_path):
    # A force-plate trace: the toe force of the paper's ankle-pivot reading (R = T (l2-l1)/l1,
    # Fig. 8), 1 kHz, 2 N of noise, written in each format.
    run = simulate("paper", "analytic", pivot="ankle", timestep_s=1.0 / RATE_HZ, **TRUE)
    t, r = _noisy((run.timeseries["time_s"], run.timeseries["toe_reaction_force_N"]), 1, 2.0)
    files = [write_csv(tmp_path / "r.csv", t, {"toe_force_N": r}),
             write_mot(tmp_path / "r.mot", t, {"ground_force_vy": r}),
             write_c3d(tmp_path / "r.c3d", RATE_HZ, r)]
    fits = [fit(f, "toe_reaction_force_N", RANGES, engine="analytic", pivot="ankle",
                timestep_s=1.0 / RATE_HZ, starts=0) for f in files]
    csv_fit, mot_fit, c3d_fit = (f.parameters for f in fits)
    for name in RANGES:
        # CSV and .mot hold the same repr'd doubles: the same arrays, the same fit, bit for bit.
        assert mot_fit[name].value == csv_fit[name].value
        assert mot_fit[name].stderr == csv_fit[name].stderr
        # C3D stores float32: each sample moves by at most 2^-24 of it, ||dy|| <= 6e-8 ||y||
        # = 2.4e-3 N here, so each value by at most stderr ||dy|| / s = stderr x 1.2e-3 (the
        # least-squares solution's sensitivity); 1e-2 stderr leaves room for the optimiser's
        # stopping point (xtol 1e-8 of the ranges).
        assert abs(c3d_fit[name].value - csv_fit[name].value) <= 1e-2 * csv_fit[name].stderr
        assert c3d_fit[name].stderr == pytest.approx(csv_fit[name].stderr, rel=1e-4)


def test_free_jump_toe_force_gives_back_amplitude_and_frequency_within_1_percent():
    # The data: the bond graph's free jump (its own integrator, 0.1 ms samples: every tenth is
    # a 1 kHz sample; 0 N once the foot has left the plate) with 2 N of noise. The fit: MuJoCo,
    # the fastest engine of the free scenario (a few ms a run), against the same trace.
    true = {"force_amplitude_N": 1200.0, "force_frequency_rad_per_s": 5.5}
    run = simulate("free", "bondgraph", duration_s=0.3, **true)
    t = np.arange(301) / RATE_HZ
    index = np.round(t / 1e-4).astype(int)
    contact = index < run.timeseries["time_s"].size
    toe = np.zeros(t.size)
    toe[contact] = run.timeseries["toe_reaction_force_N"][index[contact]]
    toe += np.random.default_rng(0).normal(0.0, 2.0, t.size)
    ranges = {"force_amplitude_N": (800.0, 1300.0), "force_frequency_rad_per_s": (4.0, 8.0)}
    data = from_arrays(t, toe, "toe_force_N")
    result = fit(data, "toe_reaction_force_N", ranges, engine="mujoco", profile=False)
    assert result.plan.scenario == "free"  # the scenario follows the output
    # The window ends at the data's last sample in contact, found as jump-analysis tools do.
    assert result.window_s[1] == t[contact][-1] and result.flight_samples == 0
    through = fit(data, "toe_reaction_force_N", ranges, engine="mujoco", profile=False,
                  window_s=(0.0, 0.3))
    assert through.flight_samples > 50  # the window runs on past take-off: zero-reaction rule
    for r in (result, through):
        for name, value in true.items():
            assert r.parameters[name].value == pytest.approx(value, rel=0.01)


def test_a_parameter_the_output_does_not_see_gets_no_interval(paper_trace):
    # With the plate held the toe force is the body weight whatever Eq. 1 does (closed form:
    # R = W): none of the three constants is identifiable from it.
    t = paper_trace[0]
    weight = simulate("paper", "analytic", timestep_s=1e-3, **TRUE).timeseries[
        "toe_reaction_force_N"]
    result = fit(from_arrays(t, weight + 1.0, "toe_force_N"), "toe_reaction_force_N", RANGES,
                 engine="analytic", timestep_s=1e-3, starts=0)
    for p in result.parameters.values():
        assert not p.identifiable and p.ci95 is None and p.stderr is None
        assert "does not depend on it" in p.reason


def test_only_the_lever_ratio_is_identifiable_from_the_ankle_reading():
    # R = T (l2 - l1) / l1 depends on l2 / l1 alone: the two levers are one direction the data
    # cannot see, so one of them is set aside; the other gets no Wald interval (it would hold
    # the first fixed, as if known) but a profile one, refitting the first over its range.
    run = simulate("paper", "analytic", pivot="ankle", timestep_s=1e-3)
    t, r = _noisy((run.timeseries["time_s"], run.timeseries["toe_reaction_force_N"]), 2, 2.0)
    result = fit(from_arrays(t, r, "toe_force_N"), "toe_reaction_force_N",
                 {"toe_to_ankle_m": (0.12, 0.17), "toe_to_heel_m": (0.18, 0.25)},
                 engine="analytic", pivot="ankle", timestep_s=1e-3, starts=0)
    assert result.condition_number > 1e8  # exactly singular up to the finite differences
    flagged = [p for p in result.parameters.values() if not p.identifiable]
    assert len(flagged) == 1 and "cannot tell it from" in flagged[0].reason
    (other,) = [p for p in result.parameters.values() if p.identifiable]
    assert other.ci95 is None and "would hold" in other.reason
    # Held at a ratio to the other lever, this one can be anywhere its partner's range allows:
    # its profile runs to (or near) its own bounds, far wider than a held-fixed Wald interval.
    low, high = other.profile_ci95
    assert high - low > 0.5 * (other.bounds[1] - other.bounds[0])
    ratio = result.values["toe_to_heel_m"] / result.values["toe_to_ankle_m"]
    assert ratio == pytest.approx(0.2 / 0.15, rel=1e-3)  # the ratio is identified (2 N noise)


def test_lmfit_profile_intervals_agree_with_the_jacobian_ones(paper_trace):
    # A second check by another method: lmfit's profile-likelihood intervals (an F test on the
    # chi-square, no linearisation) of the same least-squares problem, written here on the
    # closed form directly. The model is linear in A and C and weakly nonlinear in omega over
    # a few standard errors, so the two intervals agree to a small part of their half-width.
    import lmfit

    from mtc_mujoco.core.parameters import Parameters

    t, y = _noisy(paper_trace, seed=3)
    ours = _fit_paper(t, y)
    params = lmfit.Parameters()
    for name, (low, high) in RANGES.items():
        params.add(name, value=ours.values[name], min=low, max=high)

    def residual(p):
        values = {name: p[name].value for name in RANGES}
        return solve(Parameters(**values), t)["tendon_force_N"] - y

    minimizer = lmfit.Minimizer(residual, params)
    found = minimizer.minimize(method="leastsq")
    intervals = lmfit.conf_interval(minimizer, found, sigmas=[0.95])
    for name, p in ours.parameters.items():
        (_, low), _, (_, high) = intervals[name]
        half = 0.5 * (p.ci95[1] - p.ci95[0])
        assert low == pytest.approx(p.ci95[0], abs=0.02 * half)
        assert high == pytest.approx(p.ci95[1], abs=0.02 * half)
        # The package's own profile is the same F test: its ends are found to 1 % of the
        # quantile in z (`PROFILE_TOLERANCE`), about 1 % of the half-width, and lmfit's to its
        # own tolerance (1e-5 of the F probability): 2 % of the half-width holds both.
        assert p.profile_ci95[0] == pytest.approx(low, abs=0.02 * half)
        assert p.profile_ci95[1] == pytest.approx(high, abs=0.02 * half)
        assert not p.disagreement


def test_a_fit_that_does_not_converge_writes_nothing(paper_trace, tmp_path):
    with pytest.raises(RunFailure, match="did not converge: after .* model runs"):
        _fit_paper(*_noisy(paper_trace, 0), max_evaluations=1, out=tmp_path / "none")
    assert not (tmp_path / "none").exists()


def _bad_inputs(tmp_path, trace):
    t, y = _noisy(trace, 0)
    good = write_csv(tmp_path / "good.csv", t, {"tendon_force_N": y})
    (tmp_path / "no_time.csv").write_text("tendon_force_N\n1.0\n2.0\n")
    (tmp_path / "backwards.csv").write_text("time_s,tendon_force_N\n0.0,1\n0.002,2\n0.001,3\n")
    (tmp_path / "nan.csv").write_text("time_s,tendon_force_N\n0.0,1.0\n0.001,nan\n")
    (tmp_path / "unit.csv").write_text("time_s,tendon_force_stone\n0.0,1.0\n0.001,2.0\n")
    bare = write_c3d(tmp_path / "bare.c3d", RATE_HZ, y, platforms=False)
    param = ["--range", "force_amplitude_N=500:1200"]
    return [
        (["--data", str(tmp_path / "no_time.csv"), *param], 2, "no time column"),
        (["--data", str(tmp_path / "backwards.csv"), *param], 2, "time is not increasing"),
        (["--data", str(tmp_path / "nan.csv"), *param], 2, "must be a finite number"),
        (["--data", str(tmp_path / "unit.csv"), *param], 2, "is not a unit the package knows"),
        (["--data", str(bare), *param], 2, "no force-platform data"),
        (["--data", str(good), "--column", "toe_force_N", *param], 2, "no column 'toe_force_N'"),
        (["--data", str(good), *param, "--start", "force_amplitude_N=1300"], 2,
         "lies outside its range"),
        (["--data", str(good), *param, "--output", "muscle_tension_N"], 2,
         "has no --output 'muscle_tension_N'"),
        (["--data", str(good), *param, "--max-evaluations", "1"], 1, "did not converge"),
    ]


def test_bad_input_is_one_line_with_its_exit_status_and_no_folder(paper_trace, tmp_path, capsys):
    for argv, status, message in _bad_inputs(tmp_path, paper_trace):
        out = tmp_path / "out"
        args = ["fit", "--engine", "analytic", "--timestep", "0.001", "--starts", "0",
                "--out", str(out), *argv]
        if "--output" not in argv:
            args += ["--output", "tendon_force_N"]
        assert main(args) == status, argv
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and message in err, (argv, err)
        assert not out.exists(), argv


def test_weights_drop_samples_and_a_fitted_field_cannot_be_set_too(paper_trace, tmp_path):
    t, y = _noisy(paper_trace, 4)
    spoiled = y.copy()
    spoiled[100:200] += 500.0  # a stretch the weights leave out
    weights = np.ones(t.size)
    weights[100:200] = 0.0
    path = write_csv(tmp_path / "w.csv", t, {"tendon_force_N": spoiled, "weight": weights})
    weighted = fit(path, "tendon_force_N", RANGES, engine="analytic", timestep_s=1e-3,
                   starts=0, weights="weight")
    clean = _fit_paper(t[weights > 0], y[weights > 0])
    for name in RANGES:
        # The same samples count in both (a zero weight removes one); the model is sampled at
        # the same times, so the two least-squares problems are one: equal to the optimiser's
        # stopping tolerance, 1e-6 of a standard error.
        assert weighted.values[name] == pytest.approx(clean.values[name],
                                                      abs=1e-6 * clean.parameters[name].stderr)
    assert weighted.degrees_of_freedom == int(np.sum(weights > 0)) - 3
    assert_array_equal(weighted.weights, weights)
    with pytest.raises(ValueError, match="force_amplitude_N is fitted"):
        fit(path, "tendon_force_N", RANGES, engine="analytic", force_amplitude_N=900.0)
    assert_allclose(weighted.model[weights > 0], clean.model, rtol=1e-9)
