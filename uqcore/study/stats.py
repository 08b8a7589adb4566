"""Sample statistics of Monte Carlo outputs: moments, quantiles, histograms, exceedance.

Pure functions on 1-D float arrays. Non-finite entries (failed model evaluations) must be
removed by the caller, which also counts them; every function here rejects NaN.

The confidence interval of an exceedance probability ``P(Y > level)`` estimated from
``k`` of ``n`` samples is the Wilson score interval (Wilson 1927, JASA 22:209), which keeps
close to nominal coverage for probabilities near 0 or 1 where the Wald interval collapses;
the exact Clopper-Pearson interval (Clopper & Pearson 1934, Biometrika 26:404) is offered
too. The Kolmogorov-Smirnov distance is the two-sample statistic
``sup_y |F_a(y) - F_b(y)|`` of the empirical CDFs.

Failed realizations (a diverged time march, a non-finite prediction) are their own
category: :func:`summarize` takes their number, reports ``P(failure)`` with its Wilson
interval, and counts a failure as exceeding every level, so ``P(Y > level)`` is
``(exceeding + failed) / (finite + failed)``: a run that diverged did exceed any
amplitude. Moments, quantiles and histograms are those of the finite outcomes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

DEFAULT_QUANTILES = (0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99)
CI_METHOD = "wilson"


def level_key(level: float) -> str:
    """The JSON key of an exceedance level: the shortest exact decimal (``0.5 -> "0.5"``)."""
    return repr(float(level))


def _finite(sample: ArrayLike) -> NDArray[np.float64]:
    x = np.asarray(sample, dtype=float).ravel()
    if not np.all(np.isfinite(x)):
        raise ValueError("sample contains NaN or infinity; drop failed evaluations first")
    return x


def wilson_interval(
    k: ArrayLike, n: ArrayLike, confidence: float = 0.95
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Wilson score interval for a binomial proportion ``k / n`` (vectorized).

    ``(p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)`` with ``z`` the two-sided
    normal quantile of ``confidence``.
    """
    k = np.asarray(k, dtype=float)
    n = np.asarray(n, dtype=float)
    z = stats.norm.ppf(0.5 + confidence / 2.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = k / n
        denom = 1.0 + z**2 / n
        centre = (p + z**2 / (2.0 * n)) / denom
        half = z * np.sqrt(p * (1.0 - p) / n + z**2 / (4.0 * n**2)) / denom
    lo = np.clip(centre - half, 0.0, 1.0)
    hi = np.clip(centre + half, 0.0, 1.0)
    lo = np.where(k == 0, 0.0, lo)
    hi = np.where(k == n, 1.0, hi)
    return lo, hi


def clopper_pearson_interval(
    k: ArrayLike, n: ArrayLike, confidence: float = 0.95
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact (Clopper-Pearson) interval for ``k / n`` from beta quantiles (vectorized)."""
    k = np.asarray(k, dtype=float)
    n = np.asarray(n, dtype=float)
    alpha = 1.0 - confidence
    with np.errstate(invalid="ignore"):
        lo = np.where(k > 0, stats.beta.ppf(alpha / 2, k, n - k + 1), 0.0)
        hi = np.where(k < n, stats.beta.ppf(1 - alpha / 2, k + 1, n - k), 1.0)
    return np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)


def exceedance(
    sample: ArrayLike, levels: Sequence[float], confidence: float = 0.95, n_failed: int = 0
) -> dict[str, Any]:
    """``P(Y > level)`` for each level, with counts and the Wilson interval; each of
    ``n_failed`` failed realizations counts as exceeding every level."""
    x = _finite(sample)
    lv = np.asarray(levels, dtype=float)
    counts = (x[:, None] > lv[None, :]).sum(axis=0) if lv.size else np.zeros(0)
    counts = counts + int(n_failed)
    n = x.size + int(n_failed)
    lo, hi = wilson_interval(counts, n, confidence)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = counts / n if n else np.full(lv.size, np.nan)
    keys = [level_key(v) for v in lv]
    return {
        "exceedance": {key: float(v) for key, v in zip(keys, p)},
        "exceedance_count": {key: int(c) for key, c in zip(keys, counts)},
        "exceedance_ci": {key: [float(a), float(b)] for key, a, b in zip(keys, lo, hi)},
    }


def ks_distance(a: ArrayLike, b: ArrayLike) -> float:
    """Two-sample Kolmogorov-Smirnov distance ``sup |F_a - F_b|`` of the empirical CDFs."""
    x, y = np.sort(_finite(a)), np.sort(_finite(b))
    if x.size == 0 or y.size == 0:
        return float("nan")
    grid = np.concatenate([x, y])
    fa = np.searchsorted(x, grid, side="right") / x.size
    fb = np.searchsorted(y, grid, side="right") / y.size
    return float(np.max(np.abs(fa - fb)))


def common_edges(samples: Sequence[ArrayLike], bins: int) -> NDArray[np.float64]:
    """Shared histogram bin edges spanning every sample, so densities can be overlaid."""
    finite = [_finite(s) for s in samples]
    finite = [s for s in finite if s.size]
    if not finite:
        return np.linspace(0.0, 1.0, bins + 1)
    lo = min(float(s.min()) for s in finite)
    hi = max(float(s.max()) for s in finite)
    if hi <= lo:  # a constant output: a unit-wide window around it
        lo, hi = lo - 0.5, hi + 0.5
    return np.linspace(lo, hi, bins + 1)


def histogram(sample: ArrayLike, edges: ArrayLike) -> dict[str, list[float]]:
    """Counts and probability density over ``edges`` (density integrates to the fraction
    of the sample inside the edges)."""
    x = _finite(sample)
    e = np.asarray(edges, dtype=float)
    counts, _ = np.histogram(x, bins=e)
    with np.errstate(invalid="ignore", divide="ignore"):
        density = counts / (max(x.size, 1) * np.diff(e))
    return {
        "edges": [float(v) for v in e],
        "counts": [int(c) for c in counts],
        "density": [float(d) for d in density],
    }


def failure_probability(n_failed: int, n_total: int, confidence: float = 0.95) -> dict[str, Any]:
    """``P(failure) = n_failed / n_total`` with its Wilson interval."""
    lo, hi = wilson_interval(n_failed, n_total, confidence)
    p = n_failed / n_total if n_total else float("nan")
    return {
        "n_failed": int(n_failed),
        "failure_probability": float(p),
        "failure_ci": [float(lo), float(hi)],
    }


def summarize(
    sample: ArrayLike,
    levels: Sequence[float] = (),
    quantiles: Sequence[float] = DEFAULT_QUANTILES,
    edges: ArrayLike | None = None,
    confidence: float = 0.95,
    n_failed: int = 0,
) -> dict[str, Any]:
    """Mean, sample std (ddof=1), extremes, quantiles (linear interpolation, Hyndman & Fan
    type 7), histogram of one finite sample; ``P(failure)`` and exceedance probabilities
    with ``n_failed`` further realizations that failed (counted as exceeding every level).
    """
    x = _finite(sample)
    n = x.size
    out: dict[str, Any] = {"n": int(n)}
    if n == 0:
        nan = float("nan")
        out.update(mean=nan, std=nan, min=nan, max=nan)
        out["quantiles"] = {level_key(q): nan for q in quantiles}
    else:
        out["mean"] = float(np.mean(x))
        out["std"] = float(np.std(x, ddof=1)) if n > 1 else 0.0
        out["min"] = float(x.min())
        out["max"] = float(x.max())
        qv = np.quantile(x, np.asarray(quantiles, dtype=float)) if len(quantiles) else []
        out["quantiles"] = {level_key(q): float(v) for q, v in zip(quantiles, qv)}
    out.update(failure_probability(n_failed, n + n_failed, confidence))
    out.update(exceedance(x, levels, confidence, n_failed))
    out["exceedance_ci_method"] = f"{CI_METHOD} {confidence:.0%}"
    if edges is not None:
        out["histogram"] = histogram(x, edges)
    return out
