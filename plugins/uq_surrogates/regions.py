"""Shared machinery of the two-region surrogates: threshold, anchored fits, regime statistics.

Region 1 is the pre-bifurcation region (output at or below the threshold of step 2 of
Attar & Dowell 2006), region 2 the post-bifurcation region (output above it). Training
points are split by the threshold (step 5); new points are assigned by the fitted
boundary (step 7).

Anchors generalize step 6: the paper appends the change point, with the threshold as its
output, to the training data of region 1. For a change line or surface the anchors are
points on the candidate boundary (projections of the region-1 training points onto it);
their weights sum to ``anchor_weight`` (1 = one training point, exactly the paper's
1-D procedure).
"""

from __future__ import annotations

import warnings
from math import comb
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uq_surrogates._validation import check_predict_data
from uq_surrogates.quadratic import monomial_powers, polynomial_features, weighted_lstsq
from uqcore.errors import UQInputError
from uqcore.surrogate import Surrogate


class OneRegionWarning(UserWarning):
    """All training points fell in one region: the surrogate is a one-region fit."""


def default_threshold(y: NDArray[np.float64], fraction: float) -> float:
    """The step-2 threshold when none is given: ``min(y) + fraction * (max(y) - min(y))``.

    The paper takes "a small nonzero value" of the rms response; a small fraction of the
    output range above its minimum is the scale-free version of that rule.
    """
    return float(y.min() + fraction * (y.max() - y.min()))


def fallback_degree(n_points: int, n_features: int, degree: int = 2) -> int:
    """Highest polynomial degree <= ``degree`` whose coefficients ``n_points`` can fix."""
    while degree > 0 and comb(n_features + degree, degree) > n_points:
        degree -= 1
    return degree


class AnchoredObjective:
    """Least-squares error of the regional polynomial fits for given anchor points.

    Calling it with anchors ``(Xa, wa)`` returns ``sqrt(max(SSE - SSE0, 0))`` where SSE
    is the weighted error of the regional fits with the anchors appended (region 1, and
    region 2 when ``anchor_region2``) and SSE0 the error without them, a lower bound.
    The root makes an exact change point a V-shaped minimum that Brent's method locates
    to round-off. :meth:`informative` tells whether some anchored region has more
    independent equations than the rank of its fit; if not, the anchored fit is exact
    for every boundary and the criterion cannot place it.
    """

    def __init__(
        self,
        X: NDArray[np.float64],
        y: NDArray[np.float64],
        region2: NDArray[np.bool_],
        threshold: float,
        degrees: tuple[int, int],
        anchor_region2: bool,
    ) -> None:
        self.center = X.mean(axis=0)
        scale = X.std(axis=0)
        self.scale = np.where(scale > 0, scale, 1.0)
        self.threshold = threshold
        self.regions = []
        for k, mask in enumerate((~region2, region2)):
            if k == 1 and not anchor_region2:
                continue
            powers = monomial_powers(X.shape[1], degrees[k])
            A = polynomial_features((X[mask] - self.center) / self.scale, powers)
            _, sse0 = weighted_lstsq(A, y[mask])
            self.regions.append((powers, A, y[mask], sse0))

    def informative(self, Xa: NDArray[np.float64]) -> bool:
        """Whether, with anchors ``Xa``, some anchored fit is overdetermined."""
        Za = (np.unique(Xa, axis=0) - self.center) / self.scale  # repeats add no equation
        for powers, A, _, _ in self.regions:
            M = np.vstack([A, polynomial_features(Za, powers)])
            if np.linalg.matrix_rank(M) < M.shape[0]:
                return True
        return False

    def __call__(self, Xa: NDArray[np.float64], wa: NDArray[np.float64]) -> float:
        Za = (Xa - self.center) / self.scale
        excess = 0.0
        for powers, A, y, sse0 in self.regions:
            Aa = polynomial_features(Za, powers)
            w = np.concatenate([np.ones(len(y)), wa])
            _, sse = weighted_lstsq(
                np.vstack([A, Aa]), np.concatenate([y, np.full(len(Xa), self.threshold)]), w
            )
            excess += sse - sse0
        return float(np.sqrt(max(excess, 0.0)))


BOUNDARY_ESTIMATES = ("anchored", "midpoint", "extrapolate")


def check_boundary_estimate(value: object) -> str:
    """Validate the ``boundary_estimate`` parameter (one of :data:`BOUNDARY_ESTIMATES`)."""
    if value not in BOUNDARY_ESTIMATES:
        raise UQInputError(
            "surrogate.boundary_estimate",
            f"unknown boundary estimate {value!r}",
            f"use one of {', '.join(BOUNDARY_ESTIMATES)}",
        )
    return str(value)


class ExtrapolationObjective:
    """Where the region-2 branch, extrapolated, falls to the threshold on a candidate boundary.

    The square of the post-bifurcation response is fitted by a polynomial ``g`` on the
    region-2 points (no anchors): past a supercritical Hopf onset the squared amplitude
    grows linearly in the bifurcation parameter (``r^2 = mu``), so ``g`` extrapolates
    where ``y`` itself has a square-root kink. Calling it with boundary points ``Xa``
    returns the rms of ``g(Xa) - threshold^2``; minimized over the admissible gap it puts
    the boundary where the branch reaches the threshold (for a jump, whose branch stays
    far above it, that is the gap's region-1 end).
    """

    def __init__(
        self, X2: NDArray[np.float64], y2: NDArray[np.float64], threshold: float, degree: int
    ) -> None:
        from uq_surrogates.quadratic import QuadraticResponseSurface

        self.model = QuadraticResponseSurface(degree=degree).fit(X2, y2 * np.abs(y2))
        self.target = threshold * abs(threshold)

    def __call__(self, Xa: NDArray[np.float64]) -> float:
        r = self.model.predict(Xa) - self.target
        return float(np.sqrt(np.mean(r * r)))


class TwoRegionSurrogate(Surrogate):
    """Base of the two-region surrogates: prediction by region and regime statistics.

    Subclasses set ``models_`` (region-1 and region-2 surrogates), ``threshold_``,
    ``single_region_`` (0 for a genuine two-region fit, else the one region all training
    points fell in) and implement :meth:`_boundary_side` and :meth:`boundary_info` (``True`` where region 2).
    """

    def _boundary_side(self, X: NDArray[np.float64]) -> NDArray[np.bool_]:
        raise NotImplementedError

    def boundary_info(self) -> dict[str, Any]:
        """The fitted boundary as a JSON-able dict."""
        raise NotImplementedError

    # -- helpers for fit ---------------------------------------------------------------
    def _split(self, y: NDArray[np.float64]) -> tuple[float, NDArray[np.bool_]]:
        if self.threshold is None:
            frac = self.threshold_fraction
            if not (isinstance(frac, (int, float)) and 0 < frac < 1):
                raise UQInputError(
                    "surrogate.threshold_fraction", f"must be in (0, 1), got {frac!r}"
                )
            thr = default_threshold(y, frac)
        else:
            thr = float(self.threshold)
        return thr, y > thr

    def _one_region(
        self, X: NDArray[np.float64], y: NDArray[np.float64], region2: NDArray[np.bool_]
    ) -> bool:
        """Fall back to a one-region fit (with a warning) if a region is empty."""
        from uq_surrogates.quadratic import QuadraticResponseSurface

        if region2.all() or not region2.any():
            which = 2 if region2.all() else 1
            warnings.warn(
                f"all {len(y)} training points are in region {which} (threshold "
                f"{self.threshold_:.6g}); fitting one region",
                OneRegionWarning,
                stacklevel=3,
            )
            deg = fallback_degree(len(y), X.shape[1])
            model = QuadraticResponseSurface(degree=deg).fit(X, y)
            self.models_ = [model, model]
            self.single_region_ = which
            return True
        self.single_region_ = 0
        return False

    def _region_degrees(self, n1: int, n2: int, d: int) -> tuple[int, int]:
        anchored = self.anchor_weight > 0
        degs = (
            fallback_degree(n1 + int(anchored), d),
            fallback_degree(n2 + int(anchored and self.anchor_region2), d),
        )
        for k, (deg, n) in enumerate(zip(degs, (n1, n2)), start=1):
            if deg < 2:
                warnings.warn(
                    f"region {k} has only {n} training points: its response surface is of "
                    f"degree {deg} instead of 2",
                    UserWarning,
                    stacklevel=3,
                )
        return degs

    # -- prediction --------------------------------------------------------------------
    def region_of(self, X: ArrayLike) -> NDArray[np.int64]:
        """Region (1 or 2) of each point by the fitted boundary."""
        X = check_predict_data(self, X)
        if self.single_region_:
            return np.full(X.shape[0], self.single_region_, dtype=np.int64)
        return np.where(self._boundary_side(X), 2, 1).astype(np.int64)

    def predict(self, X: ArrayLike) -> NDArray[np.float64]:
        """Predict with the regional surface of the region each point falls in."""
        X = check_predict_data(self, X)
        if self.single_region_:
            return self.models_[0].predict(X)
        in2 = self._boundary_side(X)
        out = np.empty(X.shape[0])
        if (~in2).any():
            out[~in2] = self.models_[0].predict(X[~in2])
        if in2.any():
            out[in2] = self.models_[1].predict(X[in2])
        return out

    def regime_statistics(self, X: ArrayLike) -> dict[str, Any]:
        """Probability of each region and the output mean/std in it, over samples ``X``.

        ``X`` are Monte Carlo samples of the inputs; region 2 is the post-bifurcation
        region, so ``probability_region2`` estimates the probability of bifurcation.
        """
        X = check_predict_data(self, X)
        region = self.region_of(X)
        y = self.predict(X)
        stats: dict[str, Any] = {}
        for k in (1, 2):
            yk = y[region == k]
            stats[f"region{k}"] = {
                "probability": float(np.mean(region == k)),
                "n": int(yk.size),
                "mean": float(yk.mean()) if yk.size else None,
                "std": float(yk.std(ddof=1)) if yk.size > 1 else None,
            }
        return {
            "threshold": self.threshold_,
            "boundary": self.boundary_info(),
            "probability_region2": stats["region2"]["probability"],
            "regions": stats,
        }

    # -- persistence: models_ holds Surrogates, encoded by the base class ---------------
    def _set_state(self, state: dict[str, Any]) -> None:
        super()._set_state(state)
        self.models_ = list(self.models_)
