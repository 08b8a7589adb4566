"""An n-dimensional change surface: the two-region RSM beyond the paper's 1-D and 2-D cases.

The flutter boundary of a plate is a level set of a stiffness parameter, roughly a power
law ``E h^2 = const`` (the paper's eq. 21 puts ``E h^2`` in the modal frequencies). Two
boundary families are offered:

``boundary="power-law"``
    ``prod_i (x_i / m_i) ** p_i = level``, a hyperplane ``w . log(x / m) = t`` in log
    coordinates. Its direction and level are fitted *jointly with the regional
    polynomials*: for a direction the level is searched exactly as the paper's step 6
    (fewest misclassified training points, then least squares with the threshold
    appended to region 1 on the boundary), and the direction is then optimized by
    Nelder-Mead on that error, starting from a logistic-regression separation.
    The paper's change line ``x~ y~ = a^2`` is the case ``p = (1, 1)``.
``boundary="classifier"``
    The decision boundary of a logistic regression or linear SVM on polynomial features
    of the (log-)coordinates; its level is then searched by the same step-6 criterion,
    with anchors found by bisection between nearest region-1/region-2 pairs.

Each regional model is any registered surrogate (``region_models``), fitted once on its
region's threshold class (region 1 with the boundary anchors).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from math import comb
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize
from sklearn.exceptions import ConvergenceWarning
from sklearn.utils.validation import has_fit_parameter

from uq_surrogates._validation import check_fit_data, check_region_params
from uq_surrogates.change_point import search_level
from uq_surrogates.logistic import logistic_classifier
from uq_surrogates.quadratic import QuadraticResponseSurface, monomial_powers, polynomial_features
from uq_surrogates.regions import (
    AUTO_CHOICES,
    CLASSIFIER_AUTO,
    CLASSIFIER_CHOICES,
    AnchoredObjective,
    ExtrapolationObjective,
    TwoRegionSurrogate,
    check_acquisition,
    check_boundary_estimate,
    check_bracket_budget,
    check_fill_pool,
    check_level_share,
    check_level_share_from,
    check_region2_loo,
    check_region2_model,
    committee_votes,
    fallback_degree,
    index_degree,
    region2_choice,
    region2_fixed_index,
    region2_gp,
    region2_index,
)
from uq_surrogates.version_space import VersionSpace, augment, sample_version_space
from uqcore.errors import UQInputError
from uqcore.options import as_bool, as_choice, as_float, as_int
from uqcore.surrogate import Surrogate

BOUNDARIES = ("power-law", "classifier")
CLASSIFIERS = ("logistic", "svm")
COMMITTEES = ("bootstrap", "version-space")
#: Version-space samples whose statistics give the interval's boundary range.
INTERVAL_MEMBERS = 200


def bisect_level(
    decision: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    A: NDArray[np.float64],
    B: NDArray[np.float64],
    level: float,
    n_iter: int = 60,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Points where ``decision = level`` on the segments A[k]-B[k], by vectorized bisection.

    Returns the points and a mask of the segments whose ends straddle the level.
    """
    ga, gb = decision(A) - level, decision(B) - level
    ok = np.sign(ga) != np.sign(gb)
    lo, hi = np.zeros(len(A)), np.ones(len(A))
    for _ in range(n_iter):
        mid = 0.5 * (lo + hi)
        gm = decision(A + mid[:, None] * (B - A)) - level
        same = np.sign(gm) == np.sign(ga)
        lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
    t = 0.5 * (lo + hi)
    return A + t[:, None] * (B - A), ok


class ChangeSurface(TwoRegionSurrogate):
    """Two-region surrogate with an n-dimensional power-law or classifier boundary.

    Parameters
    ----------
    boundary
        ``"power-law"`` (fitted exponents, needs positive inputs) or ``"classifier"``.
    threshold, threshold_fraction
        Output threshold of step 2; default ``min(y) + 0.05 * (max(y) - min(y))``.
    region_models
        Registered surrogate name for each region (one name: both regions).
    region_params
        Constructor parameters of the regional models (one dict: both regions).
    anchor_weight, anchor_region2
        Weight of the boundary anchors appended to region 1 (and to region 2 if
        ``anchor_region2``), as in :class:`~uq_surrogates.two_region.TwoRegionQuadratic`.
    classifier
        ``"logistic"`` or ``"svm"`` (linear SVM on the polynomial features).
    classifier_degree
        Degree of the polynomial features of the classifier boundary.
    C
        Inverse regularization of the classifier (large: nearly hard margin).
    n_grid
        Grid points per admissible gap in the level search.
    boundary_estimate
        ``"anchored"`` (step 6 of the paper, jointly with the direction), ``"midpoint"``
        (middle of the admissible gap) or ``"extrapolate"`` (where the region-2 fit
        reaches the threshold); the latter two keep the logistic-regression direction.
    region2_model
        ``"quadratic"`` (default), ``"square"``, ``"auto"``, ``"gp"`` (region 2 a
        Gaussian process with a linear trend, whatever ``region_models`` says): as in
        :class:`~uq_surrogates.two_region.TwoRegionQuadratic`, for a ``"quadratic"``
        region-2 model (``"square"``: its polynomial fitted to ``y |y|``; ``"auto"``: the
        quadratic, the square or the Gaussian process by leave-one-out), ``"index"`` (the
        ``single-index`` surrogate, a nondecreasing function of a linear or quadratic
        score, with 3 or more region-2 runs per input) or ``"auto-index"`` (``"auto"``
        with the single index among its candidates); ``"index-clf"`` (the classifier's
        margin as the single index's score), ``"auto-index-clf"`` (``"auto-index"`` with
        it as one more candidate, its folds keeping the margin) or
        ``"auto-index-clf-refit"`` (the same, its folds refitting the classifier without
        the left-out run).
    acquisition
        ``"boundary"`` (default) or ``"exceedance"``: what :meth:`suggest` targets, as in
        :class:`~uq_surrogates.two_region.TwoRegionQuadratic`.
    bracket_budget
        ``None`` (default) or a probability: bisect the disputed probability that decides
        an exceedance before any other rule while it exceeds this, as in
        :class:`~uq_surrogates.two_region.TwoRegionQuadratic`.
    region2_loo
        How ``"auto"`` gets the Gaussian process's leave-one-out error: ``"closed-form"``
        (default; Rasmussen & Williams eq. 5.12 with the hyperparameters of the fit to all
        the region-2 runs, one Cholesky) or ``"refit"`` (the hyperparameters optimized
        again in every fold, about ten times the cost in 4-D).
    branch_boundary
        With ``boundary_estimate = "extrapolate"`` in n-D: where the region-2 branch
        squared, fitted by a polynomial ``g`` to ``y |y|`` on the region-2 runs, separates
        the runs (``g > threshold^2`` on every region-2 run, ``<=`` on every region-1
        run), the boundary is its level set ``g = threshold^2`` (past a supercritical
        onset ``y^2`` grows linearly with the distance to the boundary, so the region-2
        values locate the boundary's shape, not only its level); elsewhere the boundary
        of ``boundary``, as without it. Default ``False``.
    committee
        The boundaries that vote on a point's region in n-D (``suggest``, the exceedance
        acquisition's region-2 probability and the interval): ``"bootstrap"`` (default,
        24 bootstrap refits of the logistic classifier) or ``"version-space"`` (classifier
        boundary only: 2000 hit-and-run samples of the boundaries on the classifier's
        features that put every run on its own side, uniform on their directions; the
        boundary is then their centroid, the Bayes point, at its own level with the
        midpoint estimate; the interval takes the quantiles of the statistics over the
        samples). Where the classes are not separable in those features it falls back
        to the bootstrap committee and the fitted classifier (``committee_reason_``).
    fill_below
        ``suggest`` fills a region with at most a quadratic's coefficients of runs first
        while the disputed probability is under this (default 0.1; 1: always first).
    fill_pool
        Where that fill looks (n-D): ``"predicted"`` (default), the candidates the fitted
        boundary puts in the short region; ``"undisputed"``, those of them no committee
        member disputes (doubt 0; the predicted ones where none is), so that a fill run is
        not lost to the other region where the boundary is wrong.
    branch_level
        In n-D, once region 2 has more runs than a quadratic's coefficients: where the
        region-2 fit ``f2`` is higher on every region-2 run than on every region-1 run
        (a branch that grows away from its onset, ``y = F(m(x))`` with ``F`` increasing,
        whose level sets are the boundary's parallels), the boundary is the level set
        ``f2 = c``, ``c`` the middle of that gap; its doubt is then the gap (as a change
        line's level: ``suggest`` bisects it, the exceedance acquisition's region-2
        probability rises linearly across it) and the interval's committee is the
        region-2 fit's leave-one-out refits, each at the middle of its own gap.
        Elsewhere the boundary of ``boundary``, as without it. Default ``False``.
    extrapolation_band
        In the interval (:meth:`statistic_intervals`), at a level that no region-2 run exceeds: the
        statistics with region 2's prediction moved by ``-+ z`` times its pointwise
        spread (the leave-one-out jackknife sd, or the gap to the fit of one degree lower
        where it nearly interpolates; a Gaussian process's posterior sd, widened by the
        rms of its standardized leave-one-out errors where that exceeds 1) join the range,
        in place of region 2's jackknife of the statistic, which cannot see a fit that
        puts no point above the level. Default ``False``; ``fit`` and ``suggest`` do not
        use it.

    level_share, level_share_from
        A share of :meth:`suggest`'s runs on the level contours (AK-MCS's learning
        function on region 2's fit), and which runs it takes, as in
        :class:`~uq_surrogates.two_region.TwoRegionQuadratic` (default 0: off).
    Attributes
    ----------
    exponents_, level_value_, reference_
        Power law: ``prod (x_i / reference_i) ** exponents_i = level_value_``, exponents
        scaled to ``sum |p_i| = d`` (so the paper's hyperbola has ``p = (1, 1)``).
    side_
        +1 if region 2 is where the boundary score exceeds its level, else -1.
    n_misclassified_
        Training points on the wrong side of the fitted boundary.
    models_
        The two regional surrogates.
    committee_used_, committee_reason_
        The committee a fit used (``"bootstrap"`` or ``"version-space"``) and, for a
        version-space fit that fell back, why.
    """

    def __init__(
        self,
        boundary: str = "power-law",
        threshold: float | None = None,
        threshold_fraction: float = 0.05,
        region_models: str | tuple[str, str] | list[str] = "quadratic",
        region_params: dict[str, Any] | list[dict[str, Any]] | None = None,
        anchor_weight: float = 1.0,
        anchor_region2: bool = False,
        classifier: str = "logistic",
        classifier_degree: int = 2,
        C: float = 1e4,
        n_grid: int = 15,
        boundary_estimate: str = "anchored",
        region2_model: str = "quadratic",
        acquisition: str = "boundary",
        bracket_budget: float | None = None,
        branch_boundary: bool = False,
        region2_loo: str = "closed-form",
        committee: str = "bootstrap",
        fill_below: float = 0.1,
        fill_pool: str = "predicted",
        branch_level: bool = False,
        extrapolation_band: bool = False,
        level_share: float = 0.0,
        level_share_from: str = "any",
    ) -> None:
        self.boundary = boundary
        self.threshold = threshold
        self.threshold_fraction = threshold_fraction
        self.region_models = region_models
        self.region_params = region_params
        self.anchor_weight = anchor_weight
        self.anchor_region2 = anchor_region2
        self.classifier = classifier
        self.classifier_degree = classifier_degree
        self.C = C
        self.n_grid = n_grid
        self.boundary_estimate = boundary_estimate
        self.region2_model = region2_model
        self.acquisition = acquisition
        self.bracket_budget = bracket_budget
        self.branch_boundary = branch_boundary
        self.region2_loo = region2_loo
        self.committee = committee
        self.fill_below = fill_below
        self.fill_pool = fill_pool
        self.branch_level = branch_level
        self.extrapolation_band = extrapolation_band
        self.level_share = level_share
        self.level_share_from = level_share_from

    def n_coefficients(self, n_features: int) -> int:
        """Two quadratics' worth of coefficients (the default regional models)."""
        return (n_features + 1) * (n_features + 2)

    # -- coordinates -------------------------------------------------------------------
    def _coords(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Standardized (log-)coordinates V of the boundary."""
        if self.log_coordinates_:
            if (X <= 0).any():
                raise UQInputError(
                    "X", "this change surface uses log coordinates and needs positive inputs"
                )
            U = np.log(X / self.reference_)
        else:
            U = X
        return (U - self.vcenter_) / self.vscale_

    def _physical(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        U = self.vcenter_ + self.vscale_ * V
        return self.reference_ * np.exp(U) if self.log_coordinates_ else U

    def _decision(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.boundary == "power-law":
            return V @ self.direction_
        F = polynomial_features(V, self.powers_)[:, 1:]
        return ((F - self.fcenter_) / self.fscale_) @ self.direction_

    def classifier_margin(self) -> dict[str, Any]:
        """The classifier's signed margin as a table of arrays for
        :func:`~uq_surrogates.single_index.margin_score` (positive in region 2; a copy:
        it stores and clones without the surface)."""
        power_law = self.boundary == "power-law"
        return {
            "log": bool(self.log_coordinates_),
            "reference": np.array(self.reference_, dtype=float),
            "center": np.array(self.vcenter_, dtype=float),
            "scale": np.array(self.vscale_, dtype=float),
            "powers": None if power_law else np.array(self.powers_),
            "fcenter": None if power_law else np.array(self.fcenter_, dtype=float),
            "fscale": None if power_law else np.array(self.fscale_, dtype=float),
            "direction": np.array(self.direction_, dtype=float),
            "side": float(self.side_),
            "level": float(self.level_),
        }

    def fold_margins(
        self, X: NDArray[np.float64], y: NDArray[np.float64], runs: NDArray[np.intp]
    ) -> list[dict[str, Any] | None]:
        """The classifier's margin (:meth:`classifier_margin`) refitted without each of
        ``runs`` in turn: this surface's own boundary fit, same options, on the other runs
        (region 2 by the plain polynomial, which the margin does not depend on; ``None``
        where the runs left give no two-region fit)."""
        from sklearn.base import clone

        out: list[dict[str, Any] | None] = []
        for i in runs:
            keep = np.arange(len(y)) != i
            fold = clone(self).set_params(region2_model="quadratic", branch_level=False)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    fold.fit(X[keep], y[keep])
            except UQInputError:
                out.append(None)
                continue
            two = getattr(fold, "direction_", None) is not None and hasattr(fold, "level_")
            out.append(fold.classifier_margin() if two else None)
        return out

    def _signed_score(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        branch = getattr(self, "branch_", None)
        if branch is not None:  # the region-2 branch's level set (branch_boundary)
            level = getattr(self, "branch_level_", None)
            if level is not None:  # branch_level: the region-2 fit itself at level c
                return branch.predict(X) - level
            return branch.predict(X) - self.threshold_ * abs(self.threshold_)
        return self.side_ * (self._decision(self._coords(X)) - self.level_)

    def _branch_anchors(
        self, V1: NDArray[np.float64], V2: NDArray[np.float64], weight: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Anchors on the branch boundary: bisection between each region-1 run and its
        nearest region-2 run (as the classifier boundary's)."""
        nearest = np.argmin(((V1[:, None, :] - V2[None, :, :]) ** 2).sum(axis=2), axis=1)
        Va, ok = bisect_level(lambda V: self._signed_score(self._physical(V)), V1, V2[nearest], 0.0)
        Va = Va[ok] if ok.any() else Va
        return self._physical(Va), np.full(len(Va), weight / len(Va))

    def _boundary_side(self, X: NDArray[np.float64]) -> NDArray[np.bool_]:
        return self._signed_score(X) > 0

    def _boundary_doubt(self, X, y, C, in_gap) -> NDArray[np.float64]:
        """A committee's disagreement on each candidate's region, in [0, 1].

        In n-D the boundary's direction and shape are as uncertain as its level: 24
        bootstrap resamples of the training classes each fit the logistic classifier of
        this boundary (on ``V``, or on the classifier's polynomial features) and vote,
        with the fitted boundary, on the region of each candidate; the doubt is
        ``2 min(q, 1 - q)`` for the fraction ``q`` voting region 2 (1: an even split).
        """
        if self._on_branch_level:
            return in_gap.astype(float)  # the level c is the only freedom left
        if self._version_space is not None:
            # the version space holds every level the gap allows: its vote alone
            q = self._version_space.votes(augment(self._committee_features(C)))
            return 2 * np.minimum(q, 1 - q)
        F, Fc = self._committee_features(X), self._committee_features(C)
        votes = committee_votes(F, y > self.threshold_, Fc, float(self.C))
        q = (self._boundary_side(C) + votes.sum(axis=0)) / (1 + len(votes))
        return np.maximum(2 * np.minimum(q, 1 - q), in_gap.astype(float))

    def _region2_probability(self, X, y, C, s_c, gap) -> NDArray[np.float64]:
        """The committee's fraction of region-2 votes (with the fitted boundary) in n-D;
        where it is unanimous but the candidate lies inside the gap, the gap's linear
        probability (the base class's, the only freedom in 1-D)."""
        q_gap = super()._region2_probability(X, y, C, s_c, gap)
        if X.shape[1] == 1 or self._on_branch_level:
            return q_gap
        if self._version_space is not None:
            return self._version_space.votes(augment(self._committee_features(C)))
        F, Fc = self._committee_features(X), self._committee_features(C)
        votes = committee_votes(F, y > self.threshold_, Fc, float(self.C))
        q = (self._boundary_side(C) + votes.sum(axis=0)) / (1 + len(votes))
        unanimous = (q == 0) | (q == 1)
        return np.where(unanimous, q_gap, q)

    def _interval_committee(self, X, y, X_mc) -> NDArray[np.bool_]:
        """The committee of :meth:`_boundary_doubt` for a classifier boundary (of degree
        2 or more); for the power law (a hyperplane in log coordinates, which cannot see
        its own curvature error) the base class's degree-2 committee. On the branch's
        level set (``branch_level``) the level sets of the region-2 fit's leave-one-out
        refits (a Gaussian process: ``mu -+ 2 sigma``), each at the middle of its gap."""
        if self._on_branch_level:
            return self._branch_level_votes(X, y, X_mc)
        if self._version_space is not None:
            S = self._version_space.samples
            members = S[np.linspace(0, len(S) - 1, INTERVAL_MEMBERS).astype(int)]
            return members @ augment(self._committee_features(X_mc)).T > 0
        if self.boundary == "power-law" or int(self.classifier_degree) < 2:
            return super()._interval_committee(X, y, X_mc)
        F, Fc = self._committee_features(X), self._committee_features(X_mc)
        return committee_votes(F, y > self.threshold_, Fc, float(self.C))

    @property
    def _on_branch_level(self) -> bool:
        """Whether the fitted boundary is the region-2 fit's level set (``branch_level``)."""
        return getattr(self, "branch_level_", None) is not None

    @staticmethod
    def _separating_level(g: NDArray[np.float64], region2: NDArray[np.bool_]) -> float | None:
        """The middle of the gap between ``g`` on the region-1 and the region-2 runs, or
        None where some region-1 run is as high as a region-2 run."""
        lo, hi = float(g[~region2].max()), float(g[region2].min())
        return 0.5 * (lo + hi) if hi > lo else None

    def _branch_level_votes(
        self, X: NDArray[np.float64], y: NDArray[np.float64], X_mc: NDArray[np.float64]
    ) -> NDArray[np.bool_]:
        """Region-2 votes on ``X_mc`` of the level sets of the region-2 fit's leave-one-out
        refits (or of a Gaussian process's ``mu -+ 2 sigma``), each at its own middle."""
        region2 = y > self.threshold_
        fits: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        if self._has_posterior(1):
            mu, sd = self.models_[1].predict(X), self._posterior_sd(1, X)
            mu_c, sd_c = self.models_[1].predict(X_mc), self._posterior_sd(1, X_mc)
            fits = [(mu + k * sd, mu_c + k * sd_c) for k in (-2.0, 2.0)]
        else:
            fits = [
                (model.predict(X), model.predict(X_mc))
                for k, model in self._leave_one_out_models(X, y)
                if k == 1
            ]
        votes = []
        for g, g_mc in fits:
            c = self._separating_level(np.asarray(g, float), region2)
            if c is not None:
                votes.append(np.asarray(g_mc, float) > c)
        return np.array(votes, dtype=bool).reshape(len(votes), len(X_mc))

    @property
    def _version_space(self) -> VersionSpace | None:
        """The fitted version space, or None (bootstrap committee, or its fallback)."""
        if getattr(self, "committee_used_", "bootstrap") != "version-space":
            return None
        return VersionSpace(np.asarray(self.version_space_samples_), 0.0, "")

    def _committee_rows(self, votes, s, f, levels, confidence) -> NDArray[np.float64]:
        """With the version space, the quantiles of the statistics over its members (the
        boundary's credible range at ``confidence``); else the base class's envelope."""
        if self._version_space is None or not len(votes) or self._on_branch_level:
            return super()._committee_rows(votes, s, f, levels, confidence)
        from uqcore import surrogate_error as se

        members = np.array([se.statistics_vector(np.where(v, f[1], f[0]), levels) for v in votes])
        alpha = 0.5 * (1.0 - float(confidence))
        return np.quantile(members, [alpha, 1.0 - alpha], axis=0)

    def _committee_features(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """The boundary's own features: ``V`` (power law) or its polynomial features."""
        V = self._coords(X)
        if self.boundary == "power-law":
            return V
        return (polynomial_features(V, self.powers_)[:, 1:] - self.fcenter_) / self.fscale_

    def _anchor_set(
        self, X: NDArray[np.float64], region2: NDArray[np.bool_]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        V = self._coords(X)
        V1, V2 = V[~region2], V[region2]
        t = self.level_
        if getattr(self, "branch_", None) is not None:
            return self._branch_anchors(V1, V2, float(self.anchor_weight))
        if self.boundary == "power-law":
            Va = V1 - (V1 @ self.direction_ - t)[:, None] * self.direction_
        else:
            nearest = np.argmin(((V1[:, None, :] - V2[None, :, :]) ** 2).sum(axis=2), axis=1)
            Va, ok = bisect_level(self._decision, V1, V2[nearest], t)
            Va = Va[ok] if ok.any() else Va
        return self._physical(Va), np.full(len(Va), float(self.anchor_weight) / len(Va))

    # -- fit ---------------------------------------------------------------------------
    def check_params(self) -> None:
        """The shared two-region checks, known boundary and classifier, regional models."""
        check_region_params(self)
        check_region2_model(self.region2_model)
        check_region2_loo(self.region2_loo)
        check_acquisition(self.acquisition)
        check_bracket_budget(self.bracket_budget)
        as_choice(self.boundary, "surrogate.boundary", BOUNDARIES)
        as_choice(self.classifier, "surrogate.classifier", CLASSIFIERS)
        as_int(self.classifier_degree, "surrogate.classifier_degree", low=1, high=10)
        as_float(self.C, "surrogate.C", low=0.0, low_open=True)
        as_bool(self.branch_boundary, "surrogate.branch_boundary")
        as_bool(self.branch_level, "surrogate.branch_level")
        as_bool(self.extrapolation_band, "surrogate.extrapolation_band")
        check_level_share(self.level_share)
        check_level_share_from(self.level_share_from)
        as_choice(self.committee, "surrogate.committee", COMMITTEES)
        as_float(self.fill_below, "surrogate.fill_below", low=0.0, high=1.0)
        check_fill_pool(self.fill_pool)
        if self.committee == "version-space" and self.boundary != "classifier":
            raise UQInputError(
                "surrogate.committee",
                '"version-space" samples the boundaries of a classifier boundary',
                'use boundary = "classifier", or committee = "bootstrap"',
            )
        names = self.region_models
        names = [names] if isinstance(names, str) else names
        if not isinstance(names, (list, tuple)) or not all(isinstance(n, str) for n in names):
            raise UQInputError(
                "surrogate.region_models",
                f"must be a surrogate name or a list of two, got {self.region_models!r}",
                'e.g. region_models = "quadratic"',
            )
        params = self.region_params
        if params is not None and not (
            isinstance(params, dict)
            or (isinstance(params, (list, tuple)) and all(isinstance(p, dict) for p in params))
        ):
            raise UQInputError(
                "surrogate.region_params",
                f"must be a table or a list of two tables, got {params!r}",
                "e.g. region_params = {degree = 2}",
            )
        self._region_specs()

    def _check_params(self, X: NDArray[np.float64]) -> None:
        self.check_params()
        if self.boundary not in BOUNDARIES:
            raise UQInputError(
                "surrogate.boundary",
                f"unknown boundary {self.boundary!r}",
                f"use one of {', '.join(BOUNDARIES)}",
            )
        if self.classifier not in CLASSIFIERS:
            raise UQInputError(
                "surrogate.classifier",
                f"unknown classifier {self.classifier!r}",
                f"use one of {', '.join(CLASSIFIERS)}",
            )
        if self.boundary == "power-law" and (X <= 0).any():
            raise UQInputError(
                "X",
                "the power-law boundary prod (x_i/m_i)^p_i = level needs positive inputs",
                "use boundary='classifier', which works for inputs of any sign",
            )

    def _region_specs(self) -> list[tuple[str, dict[str, Any]]]:
        names = self.region_models
        names = [names, names] if isinstance(names, str) else list(names)
        params = self.region_params
        params = [params or {}, params or {}] if not isinstance(params, (list, tuple)) else params
        if len(names) != 2 or len(params) != 2:
            raise UQInputError(
                "surrogate.region_models", "give one surrogate name, or one per region"
            )
        return [(n, dict(p)) for n, p in zip(names, params)]

    def fit(self, X: ArrayLike, y: ArrayLike) -> ChangeSurface:
        """Fit the threshold split, the boundary (jointly) and the regional surrogates."""
        X, y = check_fit_data(self, X, y)
        self._check_params(X)
        estimate = check_boundary_estimate(self.boundary_estimate)
        self.branch_ = None  # set below where branch_boundary or branch_level applies
        self.branch_level_: float | None = None
        specs = self._region_specs()
        d = X.shape[1]
        self.threshold_, region2 = self._split(y)
        self.committee_used_, self.committee_reason_ = "bootstrap", ""
        self.reference_ = X.mean(axis=0)
        self.log_coordinates_ = bool((X > 0).all())
        U = np.log(X / self.reference_) if self.log_coordinates_ else X
        self.vcenter_ = U.mean(axis=0)
        scale = U.std(axis=0)
        self.vscale_ = np.where(scale > 0, scale, 1.0)
        if self._one_region(X, y, region2):
            return self
        V = self._coords(X)
        V1, V2 = V[~region2], V[region2]
        degs = self._region_degrees(int((~region2).sum()), int(region2.sum()), d)
        objective = AnchoredObjective(X, y, region2, self.threshold_, degs, self.anchor_region2)
        w_anchor = float(self.anchor_weight)

        if self.boundary == "power-law":

            def project(Vk: NDArray[np.float64], t: float) -> NDArray[np.float64]:
                return self._physical(Vk - (Vk @ self.direction_ - t)[:, None] * self.direction_)

            def anchors(t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
                return project(V1, t), np.full(len(V1), w_anchor / len(V1))

            def boundary2(t: float) -> NDArray[np.float64]:
                return project(V2, t)

            self.direction_ = self._logistic_direction(V, region2)
            penalty = 1e3 * (np.ptp(y) * np.sqrt(len(y)) + 1e-300)
            search = estimate == "anchored" and self._informative(objective, anchors, V, region2)

            # directions w0 + B theta, B an orthonormal basis of the complement of w0
            w0 = self.direction_.copy()
            B = np.linalg.svd(np.eye(d) - np.outer(w0, w0))[0][:, : d - 1]

            def total(theta: NDArray[np.float64], tol: float | None = None) -> float:
                w = w0 + B @ theta
                self.direction_ = w / np.linalg.norm(w)
                fun = lambda t: objective(*anchors(t))  # noqa: E731
                res = search_level(self._decision(V), region2, fun, int(self.n_grid), tol=tol)
                return res.n_misclassified * penalty + res.value

            if search and d > 1:
                # coarse search with a fast inner level search, then a polished restart
                theta = np.zeros(d - 1)
                for tol, step, fev in ((None, 0.05, 200), (1e-14, 1e-4, 40)):
                    f0 = total(theta, tol)
                    res = minimize(
                        total,
                        theta,
                        args=(tol,),
                        method="Nelder-Mead",
                        options={
                            "xatol": 1e-13,
                            "fatol": 1e-16,
                            "maxfev": fev * (d - 1),
                            "initial_simplex": np.vstack([theta, theta + step * np.eye(d - 1)]),
                        },
                    )
                    theta = res.x if res.fun <= f0 else theta
                best = w0 + B @ theta
                self.direction_ = best / np.linalg.norm(best)
        else:
            self._fit_classifier(V, region2)
            self._fit_version_space(V, region2)
            nearest = np.argmin(((V1[:, None, :] - V2[None, :, :]) ** 2).sum(axis=2), axis=1)

            def anchors(t: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
                Va, ok = bisect_level(self._decision, V1, V2[nearest], t)
                Va = Va[ok] if ok.any() else Va
                return self._physical(Va), np.full(len(Va), w_anchor / len(Va))

            near1 = np.argmin(((V2[:, None, :] - V1[None, :, :]) ** 2).sum(axis=2), axis=1)

            def boundary2(t: float) -> NDArray[np.float64]:
                Vb, ok = bisect_level(self._decision, V2, V1[near1], t)
                return self._physical(Vb[ok] if ok.any() else Vb)

            search = estimate == "anchored" and self._informative(objective, anchors, V, region2)

        fun = (lambda t: objective(*anchors(t))) if search else None
        if estimate == "extrapolate":
            n2 = int(region2.sum())
            extrapolation = ExtrapolationObjective(
                X[region2], y[region2], self.threshold_, fallback_degree(n2, d)
            )
            fun = lambda t: extrapolation(boundary2(t))  # noqa: E731
        result = search_level(self._decision(V), region2, fun, n_grid=2 * int(self.n_grid))
        self.level_ = float(result.level)
        self.side_ = int(result.side)
        self.n_misclassified_ = int(result.n_misclassified)
        if self._version_space is not None and estimate == "midpoint":
            # the Bayes point at its own level: the middle of the version space, which
            # (a convex cone's centroid) puts every run on its own side
            own = self._decision(V) + self.classifier_intercept_
            wrong = int(np.sum((own > 0) != region2))
            if wrong <= self.n_misclassified_:
                self.level_, self.side_ = -self.classifier_intercept_, 1
                self.n_misclassified_ = wrong
        if self.boundary == "power-law":
            self._power_law_report()
        if estimate == "extrapolate" and bool(self.branch_boundary) and d > 1:
            g = extrapolation.model.predict(X) - extrapolation.target
            if (g[region2] > 0).all() and (g[~region2] <= 0).all():
                self.branch_ = extrapolation.model  # it separates the runs: the boundary

        if self.branch_ is not None and w_anchor > 0:
            Xa, wa = self._branch_anchors(V1, V2, w_anchor)
        elif w_anchor > 0:
            Xa, wa = anchors(self.level_)
        else:
            Xa, wa = np.empty((0, d)), np.empty(0)
        score = self.classifier_margin() if self.region2_model in CLASSIFIER_CHOICES else None
        fold_scores = None
        if self.region2_model == "auto-index-clf-refit":
            fold_scores = self.fold_margins(X, y, np.flatnonzero(region2))
        models = []
        for k, (name, params) in enumerate(specs):
            mask = region2 if k else ~region2
            Xk, yk, wk = X[mask], y[mask], np.ones(int(mask.sum()))
            if len(Xa) and (k == 0 or self.anchor_region2):
                Xk = np.vstack([Xk, Xa])
                yk = np.concatenate([yk, np.full(len(Xa), self.threshold_)])
                wk = np.concatenate([wk, wa])
            choice = self.region2_model
            if k == 1 and choice in AUTO_CHOICES and name == "quadratic":
                degree = fallback_degree(len(yk), d, int(params.get("degree", 2)))
                below = (X[~region2], y[~region2], self.threshold_)
                choice = region2_choice(
                    choice, degree, Xk, yk, wk, self.region2_loo, below, score, fold_scores
                )
            if k == 1 and choice == "gp" and len(np.unique(Xk, axis=0)) >= 2:
                models.append(region2_gp(Xk, yk))
                continue
            if k == 1 and choice == "index-clf" and score is not None:
                below = (X[~region2], y[~region2], self.threshold_)
                index = region2_fixed_index(Xk, yk, wk, below, score)
                if index is not None:  # else (too few runs) the regional polynomial
                    models.append(index)
                    continue
            elif k == 1 and choice.startswith("index"):
                below = (X[~region2], y[~region2], self.threshold_)
                start = score if self.region2_model in CLASSIFIER_AUTO else None
                index = region2_index(Xk, yk, wk, below, index_degree(choice), start)
                if index is not None:  # else (too few runs) the regional polynomial
                    models.append(index)
                    continue
            if k == 1 and name == "quadratic" and choice == "square":
                params = {**params, "squared": True}
            models.append(self._fit_region_model(name, params, Xk, yk, wk, k + 1))
        self.models_ = models
        n2 = int(region2.sum())
        if bool(self.branch_level) and d > 1 and self.branch_ is None and n2 > comb(d + 2, 2):
            c = self._separating_level(models[1].predict(X), region2)
            if c is not None:
                # the region-2 fit separates the runs: its level set is the boundary, and
                # region 1 is refitted with anchors on it
                self.branch_, self.branch_level_ = models[1], c
                self.level_, self.side_, self.n_misclassified_ = 0.0, 1, 0
                name, params = specs[0]
                Xk, yk, wk = X[~region2], y[~region2], np.ones(int((~region2).sum()))
                if w_anchor > 0:
                    Xa, wa = self._branch_anchors(V1, V2, w_anchor)
                    Xk = np.vstack([Xk, Xa])
                    yk = np.concatenate([yk, np.full(len(Xa), self.threshold_)])
                    wk = np.concatenate([wk, wa])
                models[0] = self._fit_region_model(name, params, Xk, yk, wk, 1)
        return self

    def _informative(self, objective, anchors, V, region2) -> bool:
        """Anchored search only if it can tell boundaries apart (else maximum margin)."""
        if self.anchor_weight <= 0:
            return False
        middle = search_level(self._decision(V), region2, None).level
        return objective.informative(anchors(middle)[0])

    def _logistic_direction(
        self, V: NDArray[np.float64], region2: NDArray[np.bool_]
    ) -> NDArray[np.float64]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            clf = logistic_classifier(self.C).fit(V, region2)
        w = clf.coef_[0]
        norm = np.linalg.norm(w)
        return w / norm if norm > 0 else np.eye(V.shape[1])[0]

    def _fit_classifier(self, V: NDArray[np.float64], region2: NDArray[np.bool_]) -> None:
        from sklearn.svm import LinearSVC

        self.powers_ = monomial_powers(V.shape[1], int(self.classifier_degree))
        F = polynomial_features(V, self.powers_)[:, 1:]
        self.fcenter_ = F.mean(axis=0)
        scale = F.std(axis=0)
        self.fscale_ = np.where(scale > 0, scale, 1.0)
        Fs = (F - self.fcenter_) / self.fscale_
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            if self.classifier == "logistic":
                clf = logistic_classifier(self.C)
            else:  # seeded: liblinear otherwise draws its shuffling seed from numpy's global RNG
                clf = LinearSVC(C=float(self.C), max_iter=100_000, random_state=0)
            clf.fit(Fs, region2)
        # decision = Fs @ coef + intercept; the boundary is decision(V) = level
        self.direction_ = clf.coef_[0].astype(float)
        self.classifier_intercept_ = float(clf.intercept_[0])

    def _fit_version_space(self, V: NDArray[np.float64], region2: NDArray[np.bool_]) -> None:
        """With ``committee = "version-space"``: sample the boundaries on the classifier's
        features that fit every label; if there are any, the boundary becomes their
        centroid (the Bayes point); else the bootstrap committee, with the reason."""
        self.committee_used_, self.committee_reason_ = "bootstrap", ""
        if self.committee != "version-space":
            return
        F = (polynomial_features(V, self.powers_)[:, 1:] - self.fcenter_) / self.fscale_
        vs = sample_version_space(F, region2)
        if not vs.separable:
            self.committee_reason_ = vs.reason
            return
        self.committee_used_ = "version-space"
        self.version_space_samples_ = vs.samples
        u = vs.centroid()
        self.direction_ = u[:-1].copy()
        self.classifier_intercept_ = float(u[-1])

    def _power_law_report(self) -> None:
        """Exponents and level of ``prod (x_i / reference_i) ** p_i = level_value_``.

        Scaled to ``sum |p_i| = d`` with ``sum p_i >= 0``; ``region2_side_`` says on which
        side of that product region 2 lies.
        """
        p = self.direction_ / self.vscale_
        t = self.level_ + p @ self.vcenter_
        sign = 1.0 if p.sum() >= 0 else -1.0
        k = sign * len(p) / np.abs(p).sum()
        self.exponents_ = k * p
        self.level_value_ = float(np.exp(k * t))
        self.region2_side_ = "above" if self.side_ * sign > 0 else "below"

    def _fit_region_model(
        self,
        name: str,
        params: dict[str, Any],
        X: NDArray[np.float64],
        y: NDArray[np.float64],
        w: NDArray[np.float64],
        region: int,
    ) -> Surrogate:
        import uqcore

        model = uqcore.load_surrogate(name, **params)
        needed = model.n_coefficients(X.shape[1])
        if len(y) < needed:
            deg = fallback_degree(len(y), X.shape[1])
            warnings.warn(
                f"region {region} has {len(y)} points (anchors included) but {name!r} needs "
                f"{needed}: using a degree-{deg} polynomial there",
                UserWarning,
                stacklevel=3,
            )
            squared = bool(params.get("squared", False)) and name == "quadratic"
            model = QuadraticResponseSurface(degree=deg, squared=squared)
        if has_fit_parameter(model, "sample_weight"):
            return model.fit(X, y, sample_weight=w)
        Xu, idx = np.unique(X, axis=0, return_index=True)
        return model.fit(Xu, y[idx])

    def boundary_info(self) -> dict[str, Any]:
        if self.single_region_:
            return {"kind": "none", "region": int(self.single_region_)}
        side = "above" if self.side_ > 0 else "below"
        level = getattr(self, "branch_level_", None)
        if level is not None:
            return {
                "kind": "branch-level",
                "equation": "f2(x) = level, f2 the region-2 fit",
                "level": float(level),
                "threshold": float(self.threshold_),
                "region2_side": "above",
            }
        if getattr(self, "branch_", None) is not None:
            return {
                "kind": "branch",
                "equation": "g(x) = threshold * |threshold|, g the region-2 fit of y |y|",
                "threshold": float(self.threshold_),
                "degree": int(self.branch_.degree),
                "region2_side": "above",
            }
        if self.boundary == "power-law":
            return {
                "kind": "power-law",
                "equation": "prod_i (x_i/reference_i)**exponents_i = level",
                "exponents": [float(p) for p in self.exponents_],
                "level": self.level_value_,
                "reference": [float(r) for r in self.reference_],
                "region2_side": self.region2_side_,
            }
        return {
            "kind": "classifier",
            "classifier": self.classifier,
            "degree": int(self.classifier_degree),
            "log_coordinates": self.log_coordinates_,
            "n_misclassified": self.n_misclassified_,
            "region2_side": side,
            "committee": getattr(self, "committee_used_", "bootstrap"),
        }
