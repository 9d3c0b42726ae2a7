# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Fitting Eq. 1 to a force-plate trial
#
# This notebook (`examples/fit_synthetic.ipynb`) is paired with a plain script in jupytext's
# percent format (`examples/fit_synthetic.py`); the test suite runs the script.
#
# The package ships nobody's data, so this notebook makes its own trial with
# `synthetic_trial`: a 65 kg body (650 N) standing still for 0.5 s, then pushing with known
# Eq. 1 constants from rest, then in flight, sampled at 1 kHz as a force plate would, with 3 N
# of noise, and written in kN as force-plate software writes it. It then fits the model to it
# with no time zero and nothing set (the weight, the onset and the take-off come from the
# trace), gives the three kinds of interval and the verdict on the model, and reads the same
# trace the paper's two ways: the ankle pivot (Fig. 8) and the toe-pivot model (Fig. 15(a)).

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import mtc_mujoco
from mtc_mujoco.studies.fit.synthetic import synthetic_trial, write_trial_csv

work = Path(tempfile.mkdtemp(prefix="mtc_mujoco_fit_"))
TRUE = {"force_amplitude_N": 1500.0, "force_frequency_rad_per_s": 6.5}

# %% [markdown]
# ## A synthetic trial
#
# MuJoCo's free jump at the true constants, the body at rest under its weight before it (the
# muscle's start force C = W l1 / (l2 - l1)), 0 N after the take-off event, plus noise.

# %%
trial = synthetic_trial("mujoco", body_weight_N=650.0, quiet_s=0.5, noise_N=3.0, seed=0, **TRUE)
recording = write_trial_csv(work / "jump.csv", trial, headers=("time_s", "Fz_kN"))
print(f"recording: {recording} ({trial.samples} samples); {trial.history[0]}")

# %% [markdown]
# ## Reading it back, and a zero-lag filter
#
# `read_measurement` reads CSV (units in the column names), OpenSim .mot/.sto and C3D; the
# values come in SI units with a history of what was done to them. The filter (4th-order
# Butterworth, forwards and backwards) is for looking: the fit uses the raw samples, since
# its intervals assume independent noise and a filter correlates neighbouring samples.

# %%
measured = mtc_mujoco.read_measurement(recording)
smooth = measured.lowpass(50.0)
print(measured.name, measured.samples, "samples at", measured.rate_hz, "Hz")
print(smooth.history[-1])
plt.figure(figsize=(6, 3))
plt.plot(measured.time_s * 1e3, measured.value, ".", ms=2, color="0.6", label="recorded")
plt.plot(smooth.time_s * 1e3, smooth.value, color="tab:blue", label="low-pass 50 Hz")
plt.xlabel("time [ms]")
plt.ylabel("vertical force [N]")
plt.legend(fontsize=8)
plt.savefig(work / "recording.png", dpi=80)

# %% [markdown]
# ## Fitting Eq. 1
#
# The amplitude, the frequency and the time the push began, by least squares of the model's
# toe reaction against the recording at its own times. The quiet stance gives the weight
# (and the model's rest start) and the noise; the onset and the take-off the window and the
# ranges. A global pass of 16 Latin-hypercube points comes first: a sine's frequency makes
# the problem multimodal.

# %%
result = mtc_mujoco.fit(recording, engine="mujoco", out=work / "fit")
print(f"body weight from the quiet stance: {result.events.body_weight_N:.1f} N; push from "
      f"{result.time_zero_s:.4f} s; take-off after {result.events.last_contact_s:.3f} s")
for name, p in result.parameters.items():
    if name in TRUE:
        print(f"{name}: {p.value:.5g} (true {TRUE[name]:g}), Wald 95 % interval "
              f"[{p.ci95[0]:.5g}, {p.ci95[1]:.5g}]")
        print(f"    profile likelihood {p.profile_ci95[0]:.5g} to {p.profile_ci95[1]:.5g}")
print(result.verdict.line())
print(f"{result.model_runs} model runs")

# %%
fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6, 4.5))
top.plot(result.times_s * 1e3, result.data, ".", ms=2, color="0.6", label="recorded")
top.plot(result.times_s * 1e3, result.model, color="tab:red", label="fitted model")
top.set_ylabel("toe force [N]")
top.legend(fontsize=8)
bottom.plot(result.times_s * 1e3, result.data - result.model, ".", ms=2, color="0.3")
bottom.set_ylabel("residual [N]")
bottom.set_xlabel("time [ms]")
fig.savefig(work / "fit_example.png", dpi=80)

# %% [markdown]
# ## The paper's two readings of the same trace
#
# The ankle pivot reads T = R l1/(l2 - l1) off the toe force (and the paper's inverted
# lever, R (l2 - l1)/l1) over the data's own contact; the toe-pivot model gives the tendon
# force of the fitted model, its peak with an interval propagated from the fit.

# %%
readings = mtc_mujoco.estimate(recording, fit_dir=work / "fit", out=work / "estimate")
peaks, peak_ci = readings.peaks, readings.intervals["tendon_force_peak_N"]
print(f"ankle pivot: {peaks['tendon_force_from_toe_force_N']:.0f} N, lever inverted: "
      f"{peaks['tendon_force_from_toe_force_inverted_lever_N']:.0f} N, toe pivot: "
      f"{peaks['tendon_force_at_toe_force_peak_N']:.0f} N at the toe force's peak; the "
      f"toe-pivot peak {peaks['tendon_force_peak_N']:.0f} N ({peak_ci[0]:.0f} to "
      f"{peak_ci[1]:.0f} N)")
sorted(p.name for p in (work / "estimate").iterdir() if not p.name.startswith("."))
