"""MuJoCo Warp batches on the CPU held against C MuJoCo on the same variants.

Slow only with an empty kernel cache: the first batch compiles mujoco_warp's kernels (~50 s on a
2-core CPU); from the cache the module takes a few seconds.

Tolerances (MuJoCo Warp is float32, C MuJoCo float64):
* tendon force and elongation peaks: 1e-4 relative (the issue's bound). float32
  rounding (6e-8 per operation) grows over the 715 steps in the stiff junction mode, which runs
  at 90 % of its explicit stability limit; 1e-5 is typical, 1e-4 the worst for light bodies on
  stiff tendons.
* stored tendon energy, the integral of the positive tendon power F v: 1e-2 relative. The tendon
  speed sensor carries the light junction's ringing, which float32 changes by up to 2e-2 of the
  speed's peak; rectifying it moves the integral by up to ~2e-3 (the elastic energy at the peak,
  from the elongation, agrees to 1e-5).
* force-plate peaks (toe reaction and moment): 1e-2 relative. They are constraint forces of the
  soft loop closure (solref 1 ms) on the 0.5 kg slot pin, whose float32 rounding is noise of
  ~3e-3 of the peak along the run; the bound catches a wrong sensor, frame or sign (errors of
  order 1), not the rounding.
* time of the tendon-force peak: 2 ms. Near the flat top F(t) falls by F'' dt^2 / 2 = 0.025 N
  per step away from the peak (F'' = 2600 N x 5.5^2 / s^2), below the float32 noise of ~0.08 N
  (3e-5 of 2600 N), so the samples fix the peak only to sqrt(2 x 0.08 N / F'') = 1.4 ms.
"""

from __future__ import annotations

import subprocess
import sys

import mujoco
import pytest
from numpy.testing import assert_allclose

from mtc_mujoco.core.parameters import COUNTER_MOVEMENT_START, Parameters
from mtc_mujoco.engines.registry import make_plan, plan_variant
from mtc_mujoco.engines.simulate import simulate
from mtc_mujoco.engines.warp import batch as wb
from mtc_mujoco.engines.warp import support

pytestmark = pytest.mark.slow  # the first call compiles (~50 s cold cache, ~2 s warm)

BASE = Parameters()
PAPER_VARIANTS = [
    BASE,
    BASE.replace(body_mass_kg=30.0),
    BASE.replace(body_mass_kg=60.0, toe_to_heel_m=0.21),
    BASE.replace(
        tendon_quadratic_stiffness_N_per_m2=1.25 * BASE.tendon_quadratic_stiffness_N_per_m2,
        force_amplitude_N=1000.0,
    ),
    BASE.replace(tendon_law="linear"),
    BASE.replace(junction_mass_kg=0.1, force_frequency_rad_per_s=6.0),
]
TENDON_PEAKS = ("tendon_force_peak_N", "tendon_elongation_peak_mm")
NOISY = ("tendon_energy_stored_J", "toe_reaction_force_peak_N", "toe_moment_peak_Nm")
TEXT_KEYS = ("scenario", "engine", "pivot", "tendon_law", "integrator")


def _plans(scenario, variants):
    base = make_plan(scenario, "mujoco")
    return [plan_variant(base, params) for params in variants]


def _summaries(rows):
    assert all(row.ok for row in rows), [row.error for row in rows]
    return [row.summary for row in rows]


def _c_summary(scenario, params):
    summary = simulate(scenario, "mujoco", params=params).summary
    summary.pop("parameters")
    return summary


@pytest.fixture(scope="module")
def paper_rows():
    return _summaries(wb.run_warp_batch(_plans("paper", PAPER_VARIANTS), device="cpu"))


@pytest.mark.parametrize("i", range(len(PAPER_VARIANTS)))
def test_paper_batch_agrees_with_c_mujoco(paper_rows, i):
    row, c = paper_rows[i], _c_summary("paper", PAPER_VARIANTS[i])
    assert isinstance(row, dict), row
    assert set(row) == set(c)  # the same columns as the C path's row
    for key in TEXT_KEYS:
        assert row[key] == c[key], key
    assert_allclose(row["timestep_s"], c["timestep_s"], rtol=0)
    assert_allclose(row["duration_s"], c["duration_s"], rtol=1e-12)
    for key in TENDON_PEAKS:
        assert_allclose(row[key], c[key], rtol=1e-4, err_msg=key)
    for key in NOISY:
        assert_allclose(row[key], c[key], rtol=1e-2, err_msg=key)
    assert_allclose(row["tendon_force_peak_time_s"], c["tendon_force_peak_time_s"], atol=2e-3)


def test_free_batch_stops_each_world_at_its_takeoff():
    variants = [
        BASE,
        BASE.replace(**COUNTER_MOVEMENT_START),
        BASE.replace(body_mass_kg=50.0, force_amplitude_N=1200.0),
    ]
    rows = _summaries(wb.run_warp_batch(_plans("free", variants), device="cpu"))
    for row, params in zip(rows, variants, strict=True):
        c = _c_summary("free", params)
        assert isinstance(row, dict), row
        assert set(row) == set(c)
        assert row["takeoff_reason"] == c["takeoff_reason"] != "none"
        # The same sample, or the next one if float32 moves the margin's zero across a sample.
        assert_allclose(row["takeoff_time_s"], c["takeoff_time_s"], atol=1.01 * c["timestep_s"])
        # The interpolated zero of the margin: within float32 of the C one, well inside a step.
        assert_allclose(row["takeoff_event_time_s"], c["takeoff_event_time_s"], atol=1e-4)
        for key in (*TENDON_PEAKS, "takeoff_velocity_m_per_s", "jump_height_m"):
            assert_allclose(row[key], c[key], rtol=1e-4, err_msg=key)


def test_time_series_come_from_the_c_measurements():
    ((ts, extras),) = wb.simulate_warp_batch(_plans("paper", [BASE]), device="cpu")
    c = simulate("paper", "mujoco")
    assert set(ts) == set(c.timeseries)
    # The time column is the grid t_k (float32's accumulated clock is only checked against it).
    # C MuJoCo's own clock sums dt in float64 (1e-14 s off the grid by the end).
    assert_allclose(ts["time_s"], c.timeseries["time_s"], rtol=0, atol=1e-12)
    # Tendon force along the run, relative to its peak: the same float32 bound as the peaks.
    peak = c.summary["tendon_force_peak_N"]
    assert_allclose(ts["tendon_force_N"], c.timeseries["tendon_force_N"], atol=1e-4 * peak)
    assert extras["integrator"] == c.summary["integrator"]


def test_repeated_variants_share_worlds_and_give_the_same_rows(paper_rows):
    variants = [PAPER_VARIANTS[1], PAPER_VARIANTS[0], PAPER_VARIANTS[1]]
    rows = _summaries(wb.run_warp_batch(_plans("paper", variants)))
    # The same worlds in another batch: float32 kernels are deterministic per world on the CPU.
    assert rows[0] == rows[2]
    assert_allclose(rows[1]["tendon_force_peak_N"], paper_rows[0]["tendon_force_peak_N"], rtol=0)


def test_unsupported_model_feature_is_refused_in_one_line():
    # mujoco_warp has the CG and Newton solvers only; PGS is refused by its put_model.
    xml = """<mujoco><option solver="PGS"/><worldbody><body><joint type="slide"/>
    <geom size="0.1" mass="1"/></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    with pytest.raises(support.WarpUnsupported, match="use backend cpu") as error:  # CLI: --backend
        support.put_model_checked(model)
    assert "\n" not in str(error.value)


def test_the_package_models_pass_the_feature_check():
    for scenario in ("paper", "free"):
        # raises WarpUnsupported if put_model refuses a feature
        wb.check_warp_model(make_plan(scenario, "mujoco"))


def test_unknown_device_is_refused_in_one_line():
    with pytest.raises(ValueError, match="warp device 'cuda:7' is not available here; choose"):
        wb.run_warp_batch(_plans("paper", [BASE]), device="cuda:7")


def test_without_the_extra_the_message_names_it():
    code = (
        "import sys; sys.modules['warp'] = None\n"  # as if warp-lang were not installed
        "from mtc_mujoco.engines.warp.support import load_warp\n"
        "try:\n    load_warp()\nexcept RuntimeError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == (
        "backend warp needs MuJoCo Warp, which is not installed; pip install 'mtc_mujoco[warp]'"
    )


def test_backend_bench_runs_the_same_sweep_on_each_backend():
    from mtc_mujoco.core.run_options import time_grid
    from mtc_mujoco.engines.mujoco.steps import default_timestep_s
    from mtc_mujoco.studies.bench import backends as bb

    variants = bb.bench_variants(4)
    results = bb.measure_backends(variants, ["mujoco-c", "warp:cpu"], threads=2)
    c_rows, warp_rows = results[0].rows, results[1].rows
    for params, c_row, warp_row in zip(variants, c_rows, warp_rows, strict=True):
        # The C rows are the single run's summary, bit for bit (same rollout, same measurement).
        assert c_row.summary == _c_summary("paper", params)
        assert_allclose(warp_row.summary["tendon_force_peak_N"],
                        c_row.summary["tendon_force_peak_N"], rtol=1e-4)
    for r in results:
        # every variant steps its whole window, one step per sample of the paper grid
        steps = len(time_grid(variants[0].half_period_s, default_timestep_s("paper")))
        assert r.variants == 4 and r.steps == 4 * steps
        assert r.wall_s >= r.step_s > 0
    table = bb.format_backend_table(results)
    assert "mujoco-c (2 threads)" in table and "warp cpu" in table
    with pytest.raises(ValueError, match="unknown backend 'gpu'"):
        bb.measure_backends(variants, ["gpu"])


def test_sweep_backend_warp_agrees_with_c_mujoco(tmp_path):
    # `sweep --backend warp`: the same grid as C MuJoCo's sweep, peaks within 1e-4 (float32 on
    # the CPU device; the batch's own agreement is held above), and its CSV says its backend.
    from mtc_mujoco.studies.sweep import run as sweep

    specs = [("body_mass_kg", [35.0, 45.0]), ("force_amplitude_N", [900.0, 1200.0])]
    options = dict(threads=1, plots=None)
    sweep.run_sweep("paper", "mujoco", specs, tmp_path / "c", **options)
    sweep.run_sweep("paper", "mujoco", specs, tmp_path / "warp", backend="warp", **options)
    c_rows = sweep.read_sweep_csv(tmp_path / "c" / sweep.CSV_NAME)
    warp_rows = sweep.read_sweep_csv(tmp_path / "warp" / sweep.CSV_NAME)
    assert len(c_rows) == len(warp_rows) == 4
    for c_row, warp_row in zip(c_rows, warp_rows, strict=True):
        for key in ("tendon_force_peak_N", "tendon_elongation_peak_mm"):
            assert_allclose(warp_row[key], c_row[key], rtol=1e-4, err_msg=key)
    assert '"backend": "warp"' in (tmp_path / "warp" / sweep.CONFIG_NAME).read_text()


def test_sweep_backend_warp_is_refused_for_other_engines(tmp_path):
    from mtc_mujoco.studies.sweep import run as sweep

    with pytest.raises(ValueError, match="bond-graph engine has no backend 'warp'"):
        sweep.run_sweep("paper", "bondgraph", [("body_mass_kg", [40.0])], tmp_path / "x",
                        backend="warp", plots=None)
    assert not (tmp_path / "x").exists()
