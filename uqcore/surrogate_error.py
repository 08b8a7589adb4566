"""The surrogate's own error on a statistic: jackknife, envelopes and the interval report.

A surrogate's statistics (mean, std, ``P(y > L)`` over Monte Carlo inputs ``X_mc``) are
uncertain for two reasons: the surrogate is fitted to few runs (its error, estimated
here by leave-one-out refits, boundary moves or a GP posterior) and ``X_mc`` is finite
(the Monte Carlo standard error, added in quadrature so that the interval is one for the
statistic of the exact surrogate-free model).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

from uqcore.errors import UQInputError


def statistics_vector(y: NDArray[np.float64], levels: Sequence[float]) -> NDArray[np.float64]:
    """``[mean, std, P(y > L_1), ...]`` of the output samples ``y``."""
    y = np.asarray(y, dtype=float)
    return np.array([y.mean(), y.std(ddof=1), *[np.mean(y > L) for L in levels]])


def monte_carlo_sd(y: NDArray[np.float64], levels: Sequence[float]) -> NDArray[np.float64]:
    """Standard error of :func:`statistics_vector` from the finite sample ``y``."""
    y = np.asarray(y, dtype=float)
    n = len(y)
    sd = y.std(ddof=1)
    kurt = float(np.mean((y - y.mean()) ** 4) / sd**4) if sd > 0 else 3.0
    p = np.array([np.mean(y > L) for L in levels])
    p = np.maximum(p * (1 - p), 1.0 / n)  # never zero: P = 0 over n samples is not exact
    return np.sqrt(np.array([sd**2, sd**2 * max(kurt - 1.0, 0.0) / 4.0, *p]) / n)


def jackknife_variance(replicates: NDArray[np.float64]) -> NDArray[np.float64]:
    """Jackknife variance ``(n-1)/n sum (S_i - mean S)^2`` over leave-one-out replicates."""
    R = np.asarray(replicates, dtype=float)
    if len(R) < 2:
        return np.zeros(R.shape[1] if R.ndim == 2 else 0)
    return (len(R) - 1) / len(R) * np.sum((R - R.mean(axis=0)) ** 2, axis=0)


def z_value(confidence: float) -> float:
    """Two-sided normal quantile of ``confidence`` (1.96 for 0.95)."""
    return float(stats.norm.ppf(0.5 + 0.5 * confidence))


def report(
    estimate: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    levels: Sequence[float],
    confidence: float,
    method: str,
) -> dict[str, Any]:
    """The JSON-able interval report of :meth:`Surrogate.statistic_intervals`."""
    lower = np.maximum(np.minimum(lower, estimate), [-np.inf, 0.0] + [0.0] * len(levels))
    upper = np.minimum(np.maximum(upper, estimate), [np.inf, np.inf] + [1.0] * len(levels))

    def item(k: int) -> dict[str, Any]:
        return {"estimate": float(estimate[k]), "interval": [float(lower[k]), float(upper[k])]}

    return {
        "confidence": float(confidence),
        "method": method,
        "mean": item(0),
        "std": item(1),
        "exceedance": [{"level": float(L), **item(2 + j)} for j, L in enumerate(levels)],
    }


def interval_inputs(
    X: ArrayLike, y: ArrayLike, X_mc: ArrayLike, levels: ArrayLike, confidence: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], list[float], float]:
    """Checked arrays for :meth:`Surrogate.statistic_intervals` and the z of ``confidence``."""
    if not (isinstance(confidence, (int, float)) and 0 < confidence < 1):
        raise UQInputError("confidence", f"must be in (0, 1), got {confidence!r}", "e.g. 0.95")
    samples = np.asarray(X_mc, dtype=float)
    if samples.ndim != 2 or len(samples) < 2:
        raise UQInputError("X_mc", "needs a 2-D array of at least 2 Monte Carlo samples")
    level_list = [float(L) for L in np.atleast_1d(np.asarray(levels, dtype=float))]
    return (
        np.asarray(X, dtype=float),
        np.asarray(y, dtype=float),
        samples,
        level_list,
        z_value(confidence),
    )
