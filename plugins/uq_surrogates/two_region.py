"""The paper's two-region quadratic response surface (Attar & Dowell 2006, sec. III).

Steps 2-7 of the paper's algorithm: a threshold output value (step 2) splits the
training points into region 1 (``y <= threshold``) and region 2 (step 5); the boundary
is a change point in 1-D or the change line ``x~ y~ = a^2`` in 2-D, with ``x~, y~`` the
inputs divided by their (training) means (eq. 23); its value is searched between the
training extremes with the threshold appended to region 1 at the boundary, minimizing the
least-squares error (step 6); a quadratic (eq. 2) is fitted in each region and new points
take the surface of the region the boundary puts them in (step 7).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uq_surrogates._validation import check_fit_data, check_region_params
from uq_surrogates.change_point import search_level
from uq_surrogates.quadratic import QuadraticResponseSurface
from uq_surrogates.regions import (
    CLASSIFIER_CHOICES,
    AnchoredObjective,
    ExtrapolationObjective,
    TwoRegionSurrogate,
    check_acquisition,
    check_boundary_estimate,
    check_bracket_budget,
    check_level_share,
    check_level_share_from,
    check_region2_loo,
    check_region2_model,
    fallback_degree,
    index_degree,
    region2_choice,
    region2_gp,
    region2_index,
)
from uqcore.errors import UQInputError
from uqcore.options import as_bool


class TwoRegionQuadratic(TwoRegionSurrogate):
    """Two quadratics joined at a change point (1-D) or a hyperbolic change line (2-D).

    Parameters
    ----------
    threshold
        Output value at which the response surface is discontinuous (step 2). ``None``:
        ``min(y) + threshold_fraction * (max(y) - min(y))``.
    threshold_fraction
        Fraction of the output range used when ``threshold`` is ``None``.
    anchor_weight
        Weight of the appended boundary point(s) in the region-1 fit (1: one training
        point, as in the paper; 0: no anchor, boundary in the middle of the gap).
    anchor_region2
        Also append the boundary point(s) to region 2 (the paper does not; sensible for a
        supercritical bifurcation whose response grows continuously from the threshold).
    n_grid
        Grid points per admissible gap before Brent's method refines the best one.
    boundary_estimate
        Where in the admissible gap the boundary goes: ``"anchored"`` (the paper's step 6,
        least squares with the threshold appended at the boundary), ``"midpoint"`` (the
        middle of the gap between the nearest region-1 and region-2 points) or
        ``"extrapolate"`` (where the region-2 fit, extrapolated, reaches the threshold: a
        supercritical branch growing continuously from zero).
    region2_model
        The region-2 (post-bifurcation) response surface: ``"quadratic"`` (the paper),
        ``"square"`` (a quadratic in ``y |y|``, its signed root predicted: a branch that
        grows like the root of the distance to the boundary), ``"gp"`` (the ``gp``
        surrogate, a Gaussian process with a linear trend, whose posterior spread feeds
        :meth:`suggest` and the intervals: a branch of any smooth shape between its runs)
        or ``"auto"`` (the one of the three with the smallest leave-one-out error on the
        region-2 runs; the quadratic when the region has too few runs to tell);
        ``"index"`` (the ``single-index`` surrogate ``y = G(s(x))``, ``G`` nondecreasing
        and ``s`` a linear or quadratic score: a branch that grows, levels off or bends
        with the distance past the boundary; the quadratic where region 2 has fewer than
        3 runs per input) or ``"auto-index"`` (``"auto"`` with the single index among
        its candidates).
    acquisition
        What :meth:`suggest` targets when given levels: ``"boundary"`` (the boundary's
        disputed probability first, then the level crossings) or ``"exceedance"`` (the
        input-weighted probability that ``1[y > L]`` is wrong, the boundary's doubt and
        the regional fits' spread together, in the spirit of AK-MCS).
    bracket_budget
        ``None`` (default: the rules above) or a probability: :meth:`suggest` bisects the
        boundary's bracket before any other rule while the probability in it whose region
        decides an exceedance at the given levels exceeds this (that mass bounds the
        boundary's error in ``P(y > L)``; e.g. 0.01 for a goal of 0.02).
    region2_loo
        How ``"auto"`` gets the Gaussian process's leave-one-out error: ``"closed-form"``
        (default; Rasmussen & Williams eq. 5.12 with the hyperparameters of the fit to all
        the region-2 runs, one Cholesky) or ``"refit"`` (the hyperparameters optimized
        again in every fold, about ten times the cost in 4-D).
    extrapolation_band
        In :meth:`statistic_intervals`, at a level that no region-2 run exceeds: the
        statistics with region 2's prediction moved by ``-+ z`` times its pointwise
        spread (the leave-one-out jackknife sd, or the gap to the fit of one degree lower
        where it nearly interpolates; a Gaussian process's posterior sd, widened by the
        rms of its standardized leave-one-out errors where that exceeds 1) join the range,
        in place of region 2's jackknife of the statistic, which cannot see a fit that
        puts no point above the level. Default ``False``; ``fit`` and ``suggest`` do not
        use it.

    level_share
        A fraction in [0, 1] (default 0: off) of the runs :meth:`suggest` places, given
        levels above the threshold, on the level contours alone, before any other rule
        (fill, bracket, bisection): run ``r`` of the design is one where ``floor((r + 1)
        share)`` exceeds ``floor(r share)`` (1/3: every third run). They go where the
        regional fits' ``1[y > L]`` is least sure, AK-MCS's ``Phi(-|f - L| / s)`` on each
        level (Echard et al. 2011), summed, times the input density, ``s`` the regional
        spread of the acquisitions with a Gaussian-process region 2's posterior sd scaled
        as in the extrapolation band; so that a boundary or a fill that wins every
        comparison (a regional spread that is too sure far from the runs loses it) does
        not take every run.
    level_share_from
        Which runs the level share takes: ``"any"`` (default: every share run, before
        any other rule) or ``"bisection"`` (a share run only where the rules would
        bisect the boundary or its bracket; fills and the other rules' runs stay theirs).
    Attributes
    ----------
    threshold_
        The threshold used.
    change_point_
        1-D: the change point in physical units.
    a_, reference_
        2-D: the change line ``(x1 / reference_[0]) (x2 / reference_[1]) = a_**2``.
    level_
        The boundary level in score units (1-D: the change point; 2-D: ``log(a**2)``).
    side_
        +1 if region 2 lies above the boundary (larger x, or larger x~ y~), else -1.
    n_misclassified_
        Training points on the wrong side of the fitted boundary (0 for separable data).
    models_
        The region-1 and region-2 :class:`QuadraticResponseSurface`.
    region2_choice_
        The region-2 model used: ``"quadratic"``, ``"square"`` or ``"gp"``.
    region2_squared_
        Whether the region-2 polynomial is fitted to ``y |y|`` (``region2_model``).
    """

    def __init__(
        self,
        threshold: float | None = None,
        threshold_fraction: float = 0.05,
        anchor_weight: float = 1.0,
        anchor_region2: bool = False,
        n_grid: int = 25,
        boundary_estimate: str = "anchored",
        region2_model: str = "quadratic",
        acquisition: str = "boundary",
        bracket_budget: float | None = None,
        region2_loo: str = "closed-form",
        extrapolation_band: bool = False,
        level_share: float = 0.0,
        level_share_from: str = "any",
    ) -> None:
        self.threshold = threshold
        self.threshold_fraction = threshold_fraction
        self.anchor_weight = anchor_weight
        self.anchor_region2 = anchor_region2
        self.n_grid = n_grid
        self.boundary_estimate = boundary_estimate
        self.region2_model = region2_model
        self.acquisition = acquisition
        self.bracket_budget = bracket_budget
        self.region2_loo = region2_loo
        self.extrapolation_band = extrapolation_band
        self.level_share = level_share
        self.level_share_from = level_share_from

    def check_params(self) -> None:
        """Finite threshold, fraction in (0, 1), non-negative anchor weight, a grid size."""
        check_region_params(self)
        if check_region2_model(self.region2_model) in CLASSIFIER_CHOICES:
            raise UQInputError(
                "surrogate.region2_model",
                f"{self.region2_model!r} needs a classifier's score (change-surface only)",
                'use "index" or "auto-index" here',
            )
        check_region2_loo(self.region2_loo)
        check_acquisition(self.acquisition)
        check_bracket_budget(self.bracket_budget)
        as_bool(self.extrapolation_band, "surrogate.extrapolation_band")
        check_level_share(self.level_share)
        check_level_share_from(self.level_share_from)

    def n_coefficients(self, n_features: int) -> int:
        """Two quadratics: 6 in 1-D, 12 in 2-D (the paper used 8 and 15 points)."""
        return (n_features + 1) * (n_features + 2)

    # -- scores and anchors --------------------------------------------------------------
    def _score(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        if X.shape[1] == 1:
            return X[:, 0]
        return np.log(X[:, 0] / self.reference_[0]) + np.log(X[:, 1] / self.reference_[1])

    def _anchors(
        self, X1: NDArray[np.float64], t: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        w = float(self.anchor_weight)
        if X1.shape[1] == 1:
            return np.array([[t]]), np.array([w])
        # project region-1 points onto log x~ + log y~ = t along the diagonal
        U = np.log(X1 / self.reference_)
        U = U - 0.5 * (U.sum(axis=1) - t)[:, None]
        return self.reference_ * np.exp(U), np.full(len(X1), w / len(X1))

    def _signed_score(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        if X.shape[1] == 2 and (X <= 0).any():
            raise UQInputError("X", "the change line x~ y~ = a^2 needs positive inputs")
        return self.side_ * (self._score(X) - self.level_)

    def _boundary_side(self, X: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._signed_score(X) > 0

    def _anchor_set(
        self, X: NDArray[np.float64], region2: NDArray[np.bool_]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self._anchors(X[~region2], self.level_)

    def boundary_info(self) -> dict[str, Any]:
        if self.single_region_:
            return {"kind": "none", "region": int(self.single_region_)}
        if self.n_features_in_ == 1:
            return {
                "kind": "change-point",
                "change_point": float(self.change_point_),
                "region2_side": "above" if self.side_ > 0 else "below",
            }
        return {
            "kind": "change-line",
            "equation": "(x1/reference[0]) * (x2/reference[1]) = a**2",
            "a": float(self.a_),
            "reference": [float(r) for r in self.reference_],
            "region2_side": "above" if self.side_ > 0 else "below",
        }

    # -- fit ---------------------------------------------------------------------------
    def fit(self, X: ArrayLike, y: ArrayLike) -> TwoRegionQuadratic:
        """Fit the threshold split, the boundary and the two regional quadratics."""
        self.check_params()
        X, y = check_fit_data(self, X, y)
        estimate = check_boundary_estimate(self.boundary_estimate)
        d = X.shape[1]
        if d > 2:
            raise UQInputError(
                "surrogate",
                f"two-region-quadratic has a change point (1 input) or change line "
                f"(2 inputs), got {d} inputs",
                "use the 'change-surface' surrogate for 3 or more inputs",
            )
        if d == 2 and (X <= 0).any():
            raise UQInputError(
                "X",
                "the change line x~ y~ = a^2 uses inputs normalized by their means and "
                "needs positive inputs",
                "use 'change-surface' with boundary='classifier' for inputs of any sign",
            )
        self.threshold_, region2 = self._split(y)
        self.reference_ = X.mean(axis=0)
        if self._one_region(X, y, region2):
            return self
        X1, y1 = X[~region2], y[~region2]
        X2, y2 = X[region2], y[region2]
        degs = self._region_degrees(len(y1), len(y2), d)
        fun = None
        objective = AnchoredObjective(X, y, region2, self.threshold_, degs, self.anchor_region2)
        middle = search_level(self._score(X), region2, None).level
        if estimate == "extrapolate":
            extrapolation = ExtrapolationObjective(
                X2, y2, self.threshold_, fallback_degree(len(y2), d)
            )

            def fun(t: float) -> float:
                return extrapolation(self._anchors(X2, t)[0])

        elif (
            estimate == "anchored"
            and self.anchor_weight > 0
            and objective.informative(self._anchors(X1, middle)[0])
        ):

            def fun(t: float) -> float:
                return objective(*self._anchors(X1, t))

        result = search_level(self._score(X), region2, fun, n_grid=int(self.n_grid))
        self.level_ = result.level
        self.side_ = result.side
        self.n_misclassified_ = result.n_misclassified
        if d == 1:
            self.change_point_ = result.level
        else:
            self.a_ = float(np.exp(0.5 * result.level))

        models = []
        for k, (Xk, yk) in enumerate(((X1, y1), (X2, y2))):
            weights = np.ones(len(yk))
            if self.anchor_weight > 0 and (k == 0 or self.anchor_region2):
                Xa, wa = self._anchors(X1, result.level)
                Xk = np.vstack([Xk, Xa])
                yk = np.concatenate([yk, np.full(len(Xa), self.threshold_)])
                weights = np.concatenate([weights, wa])
            squared = False
            if k == 1:
                below = (X1, y1, self.threshold_)
                choice = region2_choice(
                    self.region2_model, degs[k], Xk, yk, weights, self.region2_loo, below
                )
                if choice == "gp" and len(np.unique(Xk, axis=0)) < 2:
                    choice = "quadratic"  # a Gaussian process needs two distinct points
                is_index = choice.startswith("index")
                index = (
                    region2_index(Xk, yk, weights, below, index_degree(choice))
                    if is_index
                    else None
                )
                if is_index and index is None:
                    choice = "quadratic"  # too few region-2 points for the single index
                self.region2_choice_ = choice
                squared = self.region2_squared_ = choice == "square"
                if choice == "gp":
                    models.append(region2_gp(Xk, yk))
                    continue
                if index is not None:
                    models.append(index)
                    continue
            model = QuadraticResponseSurface(degree=degs[k], squared=squared)
            models.append(model.fit(Xk, yk, weights))
        self.models_ = models
        return self
