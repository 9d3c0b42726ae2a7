"""A verdict on the model: does the fitted model reproduce the trace to its noise?

* The noise sigma: the quiet stance's standard deviation where the trace has one, else the
  residual's high-frequency part, 1.4826 MAD(second differences) / sqrt(6) (white noise e
  gives e_{i+1} - 2 e_i + e_{i-1} a variance of 6 sigma^2; the median is not moved by the few
  samples where the model's take-off differs from the data's).
* The residual RMS against it, and the variance test: (RSS / (n - p)) / sigma^2 against the F
  distribution with (n - p, m - 1) degrees of freedom (m the samples sigma came from).
* The residuals' serial correlation: the Ljung-Box test over `LAGS` lags (Q = n (n + 2)
  sum rho_k^2 / (n - k) against chi^2 with `LAGS` degrees of freedom), and the Durbin-Watson
  statistic (about 2 for independent residuals, towards 0 when neighbours agree).

Adequate when neither test rejects at `LEVEL`: a correct model with white noise fails one of
the two in about 2 x 0.001 of its fits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LAGS = 10
LEVEL = 1e-3
MAD_TO_SD = 1.4826  # the normal distribution's SD / MAD


@dataclass(frozen=True, kw_only=True)
class Verdict:
    """The figures of the verdict and the verdict (`adequate`)."""

    noise: float
    noise_source: str
    noise_samples: int
    residual_rms: float
    ratio: float
    variance_p: float
    ljung_box_q: float
    ljung_box_lags: int
    ljung_box_p: float
    durbin_watson: float
    adequate: bool
    unit: str

    def line(self) -> str:
        """The one-line warning of an inadequate fit (or the verdict of an adequate one)."""
        figures = (f"residual RMS {self.residual_rms:.3g} {self.unit} is {self.ratio:.3g} times "
                   f"the noise {self.noise:.3g} {self.unit} ({self.noise_source}); serial "
                   f"correlation: Ljung-Box p = {self.ljung_box_p:.2g}, Durbin-Watson "
                   f"{self.durbin_watson:.2f}")
        if self.adequate:
            return f"the model reproduces the trace to its noise: {figures}"
        return f"the model does not reproduce the trace: {figures}"

    def as_dict(self) -> dict:
        """As fit.json records it."""
        ratio = self.ratio if math.isfinite(self.ratio) else None  # a noise of 0
        return {"adequate": self.adequate, "noise": self.noise,
                "noise_source": self.noise_source, "noise_samples": self.noise_samples,
                "residual_rms": self.residual_rms, "residual_rms_over_noise": ratio,
                "variance_test_p": self.variance_p, "ljung_box_q": self.ljung_box_q,
                "ljung_box_lags": self.ljung_box_lags, "ljung_box_p": self.ljung_box_p,
                "durbin_watson": self.durbin_watson, "level": LEVEL}


def high_frequency_noise(residual: np.ndarray) -> float:
    """The residual's high-frequency SD (module doc)."""
    d2 = np.diff(residual, n=2)
    return float(MAD_TO_SD * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


def ljung_box(residual: np.ndarray, lags: int) -> tuple[float, float]:
    """(Q, p) of the Ljung-Box test over `lags` lags."""
    from scipy.stats import chi2

    e = residual - residual.mean()
    n = e.size
    denominator = float(e @ e)
    if denominator == 0.0:
        return 0.0, 1.0
    rho = np.array([float(e[k:] @ e[:-k]) / denominator for k in range(1, lags + 1)])
    q = float(n * (n + 2) * np.sum(rho**2 / (n - np.arange(1, lags + 1))))
    return q, float(chi2.sf(q, lags))


def verdict(residual: np.ndarray, parameters: int, unit: str,
            noise: tuple[float, str, int] | None) -> Verdict:
    """The verdict of a fit with `residual` (data - model, the samples fitted) over
    `parameters` fitted values; `noise` (sigma, where from, samples) where the trace gives it."""
    from scipy.stats import f as fisher

    n = residual.size
    if noise is None:
        noise = (high_frequency_noise(residual), "the residual's high-frequency part", n - 2)
    sigma, source, samples = noise
    rms = float(np.sqrt(np.mean(residual**2)))
    dof = max(n - parameters, 1)
    ratio = rms / sigma if sigma > 0 else math.inf
    variance = float(residual @ residual) / dof / sigma**2 if sigma > 0 else math.inf
    variance_p = float(fisher.sf(variance, dof, max(samples - 1, 1)))
    lags = min(LAGS, max(1, n // 5))
    q, q_p = ljung_box(residual, lags)
    dw = float(np.sum(np.diff(residual) ** 2) / max(float(residual @ residual), 1e-300))
    adequate = variance_p >= LEVEL and q_p >= LEVEL
    return Verdict(noise=sigma, noise_source=source, noise_samples=samples, residual_rms=rms,
                   ratio=ratio, variance_p=variance_p, ljung_box_q=q, ljung_box_lags=lags,
                   ljung_box_p=q_p, durbin_watson=dw, adequate=adequate, unit=unit)
