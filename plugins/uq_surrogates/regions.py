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
from collections.abc import Sequence
from math import comb, floor
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uq_surrogates._validation import check_predict_data
from uq_surrogates.quadratic import monomial_powers, polynomial_features, weighted_lstsq
from uqcore.errors import UQInputError, plural
from uqcore.options import as_choice
from uqcore.surrogate import Surrogate
from uqcore.surrogate_error import jackknife_variance

GAP_TOLERANCE = 0.002  # boundary band probability below which suggest stops bisecting
LEVEL_SPACING = 0.25  # standardized distance that keeps level-crossing picks apart
FILL_BELOW = 0.1  # band probability below which a short region is filled first
FILL_POOLS = ("predicted", "undisputed")  # where a short region is filled
COMMITTEE = 24  # bootstrap refits of the boundary's classifier (suggest, intervals)


def committee_votes(
    F: NDArray[np.float64],
    region2: NDArray[np.bool_],
    Fc: NDArray[np.float64],
    C: float,
    size: int = COMMITTEE,
) -> NDArray[np.bool_]:
    """Region-2 votes on the rows of ``Fc`` of logistic classifiers on bootstrap resamples.

    Each of ``size`` resamples (seeded, so the votes are deterministic) of the training
    features ``F`` and classes ``region2`` refits the logistic classifier of :mod:`uq_surrogates.logistic`; a resample
    with one class only is skipped. Returns a (members, len(Fc)) boolean array.
    """
    from uq_surrogates.logistic import logistic_classifier

    rng = np.random.default_rng(0)
    votes = []
    for _ in range(size):
        idx = rng.integers(0, len(region2), len(region2))
        if region2[idx].all() or not region2[idx].any():
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            clf = logistic_classifier(C).fit(F[idx], region2[idx])
        votes.append(clf.decision_function(Fc) > 0)
    return np.array(votes, dtype=bool).reshape(len(votes), len(Fc))


def _complete(
    chosen: NDArray[np.int64], X: NDArray[np.float64], C: NDArray[np.float64], n: int
) -> NDArray[np.int64]:
    """``chosen`` topped up to ``n`` candidates by maximin (when a pool ran short)."""
    from uqcore.design_criteria import maximin_indices

    chosen = np.asarray(chosen, dtype=np.int64)[:n]
    if len(chosen) >= n:
        return chosen
    pool = np.ones(len(C), bool)
    pool[chosen] = False
    more = maximin_indices(np.vstack([X, C[chosen]]), C, n - len(chosen), pool=pool)
    return np.concatenate([chosen, more])


def adaptive_initial_size(d: int, budget: int) -> int:
    """Initial Latin hypercube size of an adaptive two-region design of ``budget`` runs.

    One quadratic's coefficients, ``comb(d + 2, 2)`` (at least 4), and at most half the
    budget: enough space-filling runs to see the response's trend over the whole input
    space and to find both regions, the rest left to ``suggest`` (with the exceedance
    acquisition, which fits provisionally from ``d + 2`` runs). 1-D: 4 of 8, 2-D: 6 of
    15, 4-D: 15 of 40. Measured on the curved boundary and the bending family
    (docs/adaptive.md): in 2-D, of 4, 6, 7, 8 and 12 initial runs, 6 had the lowest
    p90 error and 12 was worse in median and coverage; in 4-D no gain was measured.
    """
    if d < 1 or budget < 1:
        raise UQInputError("design.size", f"needs d >= 1 and a budget >= 1, got {d}, {budget}")
    return max(1, min(max(4, comb(d + 2, 2)), budget // 2))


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
    return str(as_choice(value, "surrogate.boundary_estimate", BOUNDARY_ESTIMATES))


REGION2_MODELS = (
    "quadratic",
    "square",
    "auto",
    "gp",
    "index",
    "auto-index",
    "index-clf",
    "auto-index-clf",
    "auto-index-clf-refit",
)
#: the choices that compare models by leave-one-out: "auto-index" offers the single index
#: too, "auto-index-clf" also the single index of the classifier's own score
#: ("auto-index-clf-refit": its folds with the classifier refitted without the left-out run)
AUTO_CHOICES = ("auto", "auto-index", "auto-index-clf", "auto-index-clf-refit")
#: the choices that need a classifier's score (change surfaces only)
CLASSIFIER_CHOICES = ("index-clf", "auto-index-clf", "auto-index-clf-refit")
#: the choices that offer the classifier's score as a start and as the "index-clf" candidate
CLASSIFIER_AUTO = ("auto-index-clf", "auto-index-clf-refit")
ACQUISITIONS = ("boundary", "exceedance")


def check_acquisition(value: object) -> str:
    """Validate the ``acquisition`` parameter (one of :data:`ACQUISITIONS`)."""
    return str(as_choice(value, "surrogate.acquisition", ACQUISITIONS))


def check_fill_pool(value: object) -> str:
    """Validate the ``fill_pool`` parameter: one of ``FILL_POOLS``."""
    return str(as_choice(value, "surrogate.fill_pool", FILL_POOLS))


def check_bracket_budget(value: object) -> float | None:
    """Validate the ``bracket_budget`` parameter: ``None`` or a probability in (0, 1)."""
    if value is None:
        return None
    try:
        budget = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        budget = float("nan")
    if not 0.0 < budget < 1.0:
        raise UQInputError(
            "surrogate.bracket_budget",
            f"must be a probability in (0, 1) or omitted, got {value!r}",
            "give e.g. 0.01, or leave it out",
        )
    return budget


def check_level_share(value: object) -> float:
    """Validate the ``level_share`` parameter: a fraction in [0, 1] (0: off)."""
    try:
        share = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        share = float("nan")
    if isinstance(value, bool) or not 0.0 <= share <= 1.0:
        raise UQInputError(
            "surrogate.level_share",
            f"must be a fraction in [0, 1], got {value!r}",
            "give e.g. 0.34 (one suggested run in three), or 0 to leave it off",
        )
    return share


LEVEL_SHARE_FROM = ("any", "bisection")


def check_level_share_from(value: object) -> str:
    """Validate the ``level_share_from`` parameter (one of :data:`LEVEL_SHARE_FROM`)."""
    return str(as_choice(value, "surrogate.level_share_from", LEVEL_SHARE_FROM))


def level_share_count(n_runs: int, n: int, share: float) -> int:
    """How many of the ``n`` runs suggested after ``n_runs`` runs are level runs.

    Run ``r`` (0-based, in the order of the design) is one where ``floor((r + 1) share)``
    exceeds ``floor(r share)``: with ``share = 1/3`` every third run. Stateless (the
    design's run count alone), so a replay or a resumed study makes the same choice.
    """
    if share <= 0.0:
        return 0
    return sum(
        floor((r + 1) * share + 1e-9) > floor(r * share + 1e-9) for r in range(n_runs, n_runs + n)
    )


def check_region2_loo(value: object) -> str:
    """Validate the ``region2_loo`` parameter (one of :data:`GP_LOO`)."""
    return str(as_choice(value, "surrogate.region2_loo", GP_LOO))


def check_region2_model(value: object) -> str:
    """Validate the ``region2_model`` parameter (one of :data:`REGION2_MODELS`)."""
    return str(as_choice(value, "surrogate.region2_model", REGION2_MODELS))


GP2_KERNEL = "matern52+linear"  # region 2's Gaussian process: a trend, so it extrapolates
GP_LOO = ("closed-form", "refit")  # how "auto" gets the Gaussian process's leave-one-out
#: The last region2_gp fit, ``[(key, model)]`` (key: its data's bytes): "auto" chose it,
#: then the fit asks for it again. One entry, replaced whole and read once, so a thread
#: never pairs one fit's key with another's model.
_LAST_GP: list = [None]


def region2_gp(X: NDArray[np.float64], y: NDArray[np.float64]) -> Surrogate:
    """Region 2's Gaussian process (kernel :data:`GP2_KERNEL`) fitted to its distinct points.

    The last fit is remembered (keyed by the data's bytes, returned as a copy), so that
    the region-2 model "auto" chose is not fitted twice.
    """
    import copy

    from uq_surrogates.gp import GaussianProcess

    Xu, idx = np.unique(X, axis=0, return_index=True)
    yu = np.asarray(y, dtype=float)[idx]
    key = (Xu.shape, Xu.tobytes(), yu.tobytes())
    last = _LAST_GP[0]
    if last is not None and last[0] == key:
        return copy.deepcopy(last[1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = GaussianProcess(kernel=GP2_KERNEL).fit(Xu, yu)
    _LAST_GP[0] = (key, copy.deepcopy(model))
    return model


def region2_gp_loo(
    X: NDArray[np.float64], y: NDArray[np.float64], method: str = "closed-form"
) -> NDArray[np.float64]:
    """Leave-one-out predictions at ``X`` of :func:`region2_gp`, one per row.

    ``"closed-form"``: the fit to all distinct points and its closed-form leave-one-out
    (:meth:`GaussianProcess.leave_one_out`, Rasmussen & Williams 2006 eq. 5.12: the
    hyperparameters of the full fit, one Cholesky); ``"refit"``: the hyperparameters
    refitted in every fold. A row whose point is repeated is predicted by the fit with
    its twin (the fold keeps it).
    """
    if as_choice(method, "gp_loo", GP_LOO) == "refit":
        out = np.empty(len(y))
        for i in range(len(y)):
            keep = np.arange(len(y)) != i
            out[i] = region2_gp(X[keep], y[keep]).predict(X[i : i + 1])[0]
        return out
    model = region2_gp(X, y)
    Xu, inverse, counts = np.unique(X, axis=0, return_inverse=True, return_counts=True)
    inverse = np.ravel(inverse)
    loo, _ = model.leave_one_out()  # rows of Xu (the model's training order)
    out = np.asarray(model.predict(X), dtype=float)
    single = counts[inverse] == 1
    out[single] = loo[inverse[single]]
    return out


#: Region-2 points per input below which "index" falls back to the polynomial and
#: "auto-index" does not offer it: the score's d - 1 free coefficients, an intercept and
#: at least two slopes of G, with as many points again to spare.
INDEX_MIN_POINTS = 3


def region2_index_usable(n: int, d: int) -> bool:
    """Whether ``n`` region-2 points in ``d`` inputs fit :func:`region2_index`."""
    return n >= max(INDEX_MIN_POINTS * d, d + 4)


def index_degrees(n: int, d: int) -> list[int]:
    """The score degrees :func:`region2_index` can fit from ``n`` region-2 points in ``d``
    inputs: 1 where usable, and 2 where there are two points more than its coefficients
    (2-D: 9, 4-D: 18)."""
    from uq_surrogates.single_index import SingleIndex

    if not region2_index_usable(n, d):
        return []
    return [1, 2] if n >= SingleIndex(score_degree=2).n_coefficients(d) + 2 else [1]


def index_degree(choice: str) -> int | None:
    """The score degree a region-2 choice names: ``"index-1"`` 1, ``"index-2"`` 2,
    ``"index"`` ``None`` (chosen by :func:`region2_index`)."""
    tail = choice.rsplit("-", 1)[-1]
    return int(tail) if choice.startswith("index-") and tail.isdigit() else None


def region2_index(
    X: NDArray[np.float64],
    y: NDArray[np.float64],
    weights: NDArray[np.float64],
    below: tuple[NDArray[np.float64], NDArray[np.float64], float] | None = None,
    score_degree: int | None = None,
    start: dict[str, Any] | None = None,
) -> Surrogate | None:
    """Region 2's single-index surface ``y = G(s(x))`` (:class:`SingleIndex`), or ``None``.

    ``G`` is nondecreasing (past the boundary the branch grows with the distance to it);
    the score is linear or quadratic in the standardized inputs: ``score_degree``, or
    where both can be fitted (:func:`index_degrees`) the one of smaller leave-one-out
    error (the linear on ties). ``below = (X1, y1, threshold)``: the region-1 runs,
    censored at the threshold (they say only that the branch is below it there, which
    places the score's low end). ``None`` where the region has too few points
    (:func:`region2_index_usable`): the caller fits its polynomial instead. ``start``: a
    score to start the fit from (:class:`SingleIndex`'s ``start``).
    """
    from uq_surrogates.single_index import SingleIndex

    n, d = X.shape
    degrees = index_degrees(n, d)
    if not degrees:
        return None
    if score_degree is None:
        score_degree = degrees[0]
        if len(degrees) > 1:
            errors = []
            for k in degrees:
                r = region2_index_loo(X, y, weights, below, k, start) - y
                errors.append(float(np.sum(weights * r * r)) if np.isfinite(r).all() else np.inf)
            score_degree = degrees[int(np.argmin(errors))]
    return _fit_censored(
        SingleIndex(score_degree=int(score_degree), start=start), X, y, weights, below
    )


def _fit_censored(model: Surrogate, X, y, weights, below) -> Surrogate:
    """``model`` fitted to region 2's runs and, with ``below = (X1, y1, threshold)``, the
    region-1 runs censored at the threshold (``censor_below``: they say only that the
    branch is below it there)."""
    if below is not None and len(below[1]):
        X1, y1, threshold = below
        model.set_params(censor_below=float(threshold))
        cap = np.minimum(np.asarray(y1, dtype=float), threshold)  # at most the threshold
        X, y = np.vstack([X, X1]), np.concatenate([y, cap])
        weights = np.concatenate([weights, np.ones(len(y1))])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return model.fit(X, y, sample_weight=weights)


def region2_index_loo(
    X: NDArray[np.float64],
    y: NDArray[np.float64],
    weights: NDArray[np.float64],
    below: tuple[NDArray[np.float64], NDArray[np.float64], float] | None,
    score_degree: int,
    start: dict[str, Any] | None = None,
    fold_starts: Sequence[dict[str, Any] | None] | None = None,
) -> NDArray[np.float64]:
    """Leave-one-out predictions at ``X`` of :func:`region2_index` with the score of
    ``score_degree``, refitted in every fold (the region-1 runs ``below`` kept in every
    fold; ``nan`` where a fold has too few points for it). With ``fold_starts``, fold
    ``i < len(fold_starts)`` starts from ``fold_starts[i]`` (the classifier refitted
    without run ``i``; ``None``: no start), the points past them from ``start``."""
    if score_degree not in index_degrees(len(y) - 1, X.shape[1]):
        return np.full(len(y), np.nan)

    def fit(keep, fold):
        return region2_index(X[keep], y[keep], weights[keep], below, score_degree, fold)

    return _fold_predictions(X, fit, start, fold_starts, skip_none=False)


def region2_fixed_index(
    X: NDArray[np.float64],
    y: NDArray[np.float64],
    weights: NDArray[np.float64],
    below: tuple[NDArray[np.float64], NDArray[np.float64], float] | None,
    score: dict[str, Any],
) -> Surrogate | None:
    """Region 2 as ``G(score(x))`` (:class:`SingleIndex` with the margin ``score`` given,
    ``G`` monotone), the region-1 runs ``below`` censored as in :func:`region2_index`; ``None``
    below the fewest runs of :func:`region2_index_usable` in one input (5)."""
    from uq_surrogates.single_index import SingleIndex

    if not region2_index_usable(len(y), 1):
        return None
    return _fit_censored(SingleIndex(margin=score), X, y, weights, below)


def region2_fixed_index_loo(
    X: NDArray[np.float64],
    y: NDArray[np.float64],
    weights: NDArray[np.float64],
    below: tuple[NDArray[np.float64], NDArray[np.float64], float] | None,
    score: dict[str, Any],
    fold_scores: Sequence[dict[str, Any] | None] | None = None,
) -> NDArray[np.float64]:
    """Leave-one-out predictions at ``X`` of :func:`region2_fixed_index` (``G`` refitted
    in every fold).

    Without ``fold_scores`` the score, fitted by the classifier to every run, is kept in
    every fold. With them, fold ``i < len(fold_scores)`` uses ``fold_scores[i]`` (the
    classifier refitted without run ``i``; ``None``: no two-region fit without it, the
    prediction ``nan``), and the points past them (anchors, not runs) keep ``score``.
    """

    def fit(keep, fold):
        return region2_fixed_index(X[keep], y[keep], weights[keep], below, fold)

    return _fold_predictions(X, fit, score, fold_scores, skip_none=True)


def _fold_predictions(X, fit, common, per_fold, skip_none: bool) -> NDArray[np.float64]:
    """Leave-one-out predictions at ``X``: fold ``i`` is ``fit(keep, score)`` on the other
    points, ``score`` the fold's own ``per_fold[i]`` where given (``i < len(per_fold)``),
    else ``common``; ``nan`` where the fit is ``None`` (too few points) or, with
    ``skip_none``, the fold's score is ``None``."""
    out = np.full(len(X), np.nan)
    for i in range(len(X)):
        fold = common
        if per_fold is not None and i < len(per_fold):
            fold = per_fold[i]
        if skip_none and fold is None:
            continue
        model = fit(np.arange(len(X)) != i, fold)
        if model is not None:
            out[i] = model.predict(X[i : i + 1])[0]
    return out


def region2_choice(
    choice: str,
    degree: int,
    X: NDArray[np.float64],
    y: NDArray[np.float64],
    weights: NDArray[np.float64],
    gp_loo: str = "closed-form",
    below: tuple[NDArray[np.float64], NDArray[np.float64], float] | None = None,
    score: dict[str, Any] | None = None,
    fold_scores: Sequence[dict[str, Any] | None] | None = None,
) -> str:
    """The region-2 model for ``region2_model = choice``: "quadratic", "square", "gp",
    "index", or "index-1" / "index-2" (the single index with a linear / quadratic score).

    ``"auto"`` compares the leave-one-out error (in output units, weighted sum of squares)
    on the region's points of the polynomial of ``degree`` in ``y``, the one in ``y |y|``
    and the Gaussian process of :func:`region2_gp`, and keeps the smallest; the plain
    polynomial on ties and when a fold would leave fewer points than its coefficients (no
    choice can be made on the same folds), and the Gaussian process only where every fold
    keeps at least three distinct points. The polynomials are refitted in every fold (a
    linear solve); the Gaussian process's leave-one-out is by ``gp_loo``
    (:func:`region2_gp_loo`): by default in closed form with the hyperparameters of the
    fit to all the points, ``"refit"`` optimizes them again in every fold (the
    surrogates' ``region2_loo``). ``"auto-index"`` adds the single-index surface of
    :func:`region2_index` (with the region-1 runs ``below``) to the three, with a linear
    and with a quadratic score ("index-1", "index-2"), each where every fold can fit it
    (:func:`index_degrees`; refitted in every fold). ``"auto-index-clf"``: as
    ``"auto-index"`` with the classifier's ``score`` as one more start of the single
    index's fits, and ``G`` of that score alone ("index-clf",
    :func:`region2_fixed_index`) one more candidate, its folds keeping ``score``.
    ``"auto-index-clf-refit"``: the same, every fold's use of the classifier's score
    (the "index-clf" candidate's score, the other single indices' start) with the score
    refitted without the left-out run (``fold_scores``, see :func:`region2_fixed_index_loo`
    and :func:`region2_index_loo`; without them, as ``"auto-index-clf"``).
    """
    from uq_surrogates.quadratic import QuadraticResponseSurface

    if choice not in AUTO_CHOICES:
        return choice
    n_coef = comb(X.shape[1] + degree, degree)
    if len(y) - 1 < n_coef:  # every fold must still determine the polynomial
        return "quadratic"
    names = ["quadratic", "square"]
    if len(np.unique(X, axis=0)) - 1 >= 3:
        names.append("gp")
    start = score if choice in CLASSIFIER_AUTO else None
    if choice != "auto":
        names += [f"index-{k}" for k in index_degrees(len(y) - 1, X.shape[1])]
    if choice in CLASSIFIER_AUTO and score is not None:
        names.append("index-clf")
    errors = {}
    for name in names:
        if name == "gp":
            residuals = region2_gp_loo(X, y, gp_loo) - y
        elif name == "index-clf":
            assert score is not None
            folds = fold_scores if choice == "auto-index-clf-refit" else None
            residuals = region2_fixed_index_loo(X, y, weights, below, score, folds) - y
            if not np.isfinite(residuals).all():
                continue
        elif name.startswith("index-"):
            folds = fold_scores if choice == "auto-index-clf-refit" else None
            k = int(name[-1])
            residuals = region2_index_loo(X, y, weights, below, k, start, folds) - y
            if not np.isfinite(residuals).all():
                continue
        else:
            residuals = np.empty(len(y))
            for i in range(len(y)):
                keep = np.arange(len(y)) != i
                model = QuadraticResponseSurface(degree=degree, squared=name == "square")
                model.fit(X[keep], y[keep], sample_weight=weights[keep])
                residuals[i] = model.predict(X[i : i + 1])[0] - y[i]
        errors[name] = float(np.sum(weights * residuals**2))
    return min(errors, key=lambda name: errors[name])  # first on ties: the quadratic


def region2_squared(
    choice: str,
    degree: int,
    X: NDArray[np.float64],
    y: NDArray[np.float64],
    weights: NDArray[np.float64],
) -> bool:
    """Whether the region-2 polynomial is fitted to ``y |y|``, for ``region2_model = choice``.

    ``"square"``, or ``"auto"`` when :func:`region2_choice` picks the squared polynomial.
    """
    return region2_choice(choice, degree, X, y, weights) == "square"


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

    #: ``suggest``'s fill rule: its disputed-probability threshold and its pool (class
    #: defaults; ``change-surface`` makes them parameters)
    fill_below: float = FILL_BELOW
    fill_pool: str = "predicted"

    def _boundary_side(self, X: NDArray[np.float64]) -> NDArray[np.bool_]:
        raise NotImplementedError

    def boundary_info(self) -> dict[str, Any]:
        """The fitted boundary as a JSON-able dict."""
        raise NotImplementedError

    def _signed_score(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Boundary score relative to the fitted level, positive in region 2."""
        raise NotImplementedError

    def _anchor_set(
        self, X: NDArray[np.float64], region2: NDArray[np.bool_]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The boundary anchors (points, weights) the fit appended, at the fitted level."""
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
                    f"region {k} has only {plural(n, 'training point')}: its response surface is of "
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

    # -- adaptive design and the surrogate's own error ------------------------------------
    def _gap(self, X: NDArray[np.float64], y: NDArray[np.float64]) -> tuple[float, float]:
        """Plausible range of the boundary in signed-score units: from the nearest
        (correctly classified) region-1 training point to the nearest region-2 one."""
        s = self._signed_score(X)
        r2 = y > self.threshold_
        below = s[~r2 & (s <= 0)]
        above = s[r2 & (s > 0)]
        lo = float(below.max()) if below.size else float(min(s.min(), 0.0))
        hi = float(above.min()) if above.size else float(max(s.max(), 0.0))
        return lo, hi

    def _regional_training(
        self, X: NDArray[np.float64], y: NDArray[np.float64]
    ) -> list[tuple[NDArray, NDArray, NDArray, int]]:
        """Per region the (X, y, weights, number of training points) its model was fit to."""
        region2 = y > self.threshold_
        Xa, wa = self._anchor_set(X, region2) if self.anchor_weight > 0 else (X[:0], y[:0])
        out = []
        for k, mask in enumerate((~region2, region2)):
            Xk, yk, wk = X[mask], y[mask], np.ones(int(mask.sum()))
            if len(Xa) and (k == 0 or self.anchor_region2):
                Xk = np.vstack([Xk, Xa])
                yk = np.concatenate([yk, np.full(len(Xa), self.threshold_)])
                wk = np.concatenate([wk, wa])
            out.append((Xk, yk, wk, int(mask.sum())))
        return out

    def _has_posterior(self, k: int) -> bool:
        """Whether region ``k``'s model is a Gaussian process (its own posterior spread)."""
        from uq_surrogates.gp import GaussianProcess

        return isinstance(self.models_[k], GaussianProcess)

    def _posterior_sd(self, k: int, C: NDArray[np.float64]) -> NDArray[np.float64]:
        """The posterior sd of region ``k``'s Gaussian process at ``C``."""
        return np.asarray(self.models_[k].predict(C, return_std=True)[1], dtype=float)

    def _leave_one_out_models(self, X: NDArray[np.float64], y: NDArray[np.float64]):
        """``(region, model)`` for each training point left out of its regional fit.

        The boundary stays where it is; folds that leave fewer points than the regional
        model's coefficients are skipped. The refits of the last ``(X, y)`` are kept with
        the fit they refit (``suggest``'s spreads and the interval ask for them more than
        once; a new fit makes new ones).
        """
        key = (
            np.shape(X),
            np.asarray(X, dtype=float).tobytes(),
            np.asarray(y, dtype=float).tobytes(),
            repr((self.threshold_, self.anchor_weight, getattr(self, "anchor_region2", None))),
        )
        kept = getattr(self, "_loo_refits", None)
        if kept is not None and kept[0] is self.models_ and kept[1] == key:
            yield from kept[2]
            return
        refits = list(self._leave_one_out_refits(X, y))
        self._loo_refits = (self.models_, key, refits)
        yield from refits

    def _leave_one_out_refits(self, X: NDArray[np.float64], y: NDArray[np.float64]):
        """The refits of :meth:`_leave_one_out_models`, made."""
        from sklearn.base import clone
        from sklearn.utils.validation import has_fit_parameter

        for k, (Xk, yk, wk, n_train) in enumerate(self._regional_training(X, y)):
            model = self.models_[k]
            if len(yk) - 1 < model.n_coefficients(X.shape[1]) or self._has_posterior(k):
                continue
            for i in range(n_train):
                keep = np.arange(len(yk)) != i
                refit = clone(model)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    if has_fit_parameter(refit, "sample_weight"):
                        refit.fit(Xk[keep], yk[keep], sample_weight=wk[keep])
                    else:
                        Xu, idx = np.unique(Xk[keep], axis=0, return_index=True)
                        refit.fit(Xu, yk[keep][idx])
                yield k, refit

    def suggest(
        self,
        X: ArrayLike,
        y: ArrayLike,
        candidates: ArrayLike,
        n: int = 1,
        levels: ArrayLike | None = None,
    ) -> NDArray[np.int64]:
        """Candidates where the boundary, then the regional fits, are least certain.

        Fits to ``(X, y)``; the boundary's doubt is the probability of the candidates
        whose region is disputed (:meth:`_boundary_doubt`; 1-D and the change line: those
        between the nearest region-1 and region-2 training points), with ``levels`` only
        where the region decides an exceedance (:meth:`_region_decides`). Then, in this
        order:
        (1) if a region has at most a quadratic's coefficients of runs and the doubt is
        under ``FILL_BELOW``: density-weighted maximin in that region; (2) if the doubt
        exceeds ``GAP_TOLERANCE`` and half of it is at least the doubt at the levels:
        bisect it (1-D: the candidates at the quantiles ``j / (n + 1)`` of the gap's
        probability; n-D: density-weighted maximin among the most disputed candidates, a
        classifier margin); (3) with ``levels`` above the threshold: the candidates most
        likely on the wrong side of a level, ``Phi(-|f - L| / s)`` (``s``: jackknife
        spread of the regional fits, or their gap to a fit one degree lower), times the
        distance to the design capped at ``LEVEL_SPACING``; (4) otherwise space-filling. With fewer runs than
        coefficients it does not fit: in 1-D it bisects the gap between the threshold
        classes, otherwise it fills space.
        """
        from uqcore.design_criteria import check_batch, maximin_indices

        n = check_batch(n)
        X, y = np.asarray(X, dtype=float), np.asarray(y, dtype=float)
        exceedance = check_acquisition(getattr(self, "acquisition", "boundary")) == "exceedance"
        d = X.shape[1]
        if len(y) < self.n_coefficients(d):
            region2 = self._split(y)[1]
            if not (
                exceedance and levels is not None and len(y) >= d + 2 and 0 < region2.sum() < len(y)
            ):
                self.suggest_rule_ = "unfitted"
                return self._suggest_unfitted(X, y, np.asarray(candidates, dtype=float), n)
            # the exceedance acquisition fits as soon as both classes can be fitted (lower
            # degrees, fallback_degree): a provisional fit, for this suggestion only
            self._provisional_minimum = d + 2
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    self.fit(X, y)
            finally:
                del self._provisional_minimum
        else:
            self.fit(X, y)
        C = check_predict_data(self, candidates)
        if self.single_region_:
            self.suggest_rule_ = "maximin"
            return maximin_indices(X, C, n)
        share = check_level_share(getattr(self, "level_share", 0.0))
        source = check_level_share_from(getattr(self, "level_share_from", "any"))
        above = [float(L) for L in ([] if levels is None else levels) if L > self.threshold_]
        k = level_share_count(len(y), n, share) if above else 0
        picks = np.empty(0, np.int64)
        if k and source == "any":
            picks = self._level_share_picks(X, y, C, above, k)
            if len(picks) == n:
                self.suggest_rule_ = "level share"
                return picks
        rest = self._suggest_fitted(X, y, C, n, levels, exceedance)
        if k and source == "bisection" and self.suggest_rule_ in ("bisect", "bracket"):
            # the share's runs taken from the boundary's bisection only
            picks = self._level_share_picks(X, y, C, above, k)
            if len(picks) == n:
                self.suggest_rule_ = "level share"
                return picks
        if not len(picks):
            return rest
        # a batch with some level-share runs: those first, then the rules' own picks
        self.suggest_rule_ = "level share + " + self.suggest_rule_
        merged = np.array(list(dict.fromkeys([*picks.tolist(), *rest.tolist()]))[:n], np.int64)
        return _complete(merged, X, C, n)

    def _suggest_fitted(self, X, y, C, n, levels, exceedance) -> NDArray[np.int64]:
        """The rules of :meth:`suggest` after the fit (``C``: the checked candidates);
        sets ``suggest_rule_`` to the rule that placed the runs."""
        from uqcore.design_criteria import maximin_indices, standardizer

        d = X.shape[1]
        s_c = self._signed_score(C)
        lo, hi = self._gap(X, y)
        in_gap = (s_c > lo) & (s_c < hi)
        # boundary doubt per candidate (1-D and the fixed-shape change line: the gap)
        disputed = in_gap.astype(float) if d == 1 else self._boundary_doubt(X, y, C, in_gap)
        p_gap = float(disputed.mean())
        density = np.exp(-0.25 * np.sum(standardizer(C)(C) ** 2, axis=1))
        counts = [
            int((y <= self.threshold_).sum()) + int(self.anchor_weight > 0),
            int((y > self.threshold_).sum()),
        ]
        # a region is short with at most a quadratic's coefficients of runs; with the
        # exceedance acquisition only below them (the quadratic just determined)
        short = [k for k in (0, 1) if counts[k] + int(exceedance) <= comb(d + 2, 2)]
        budget = check_bracket_budget(getattr(self, "bracket_budget", None))
        above = [float(L) for L in ([] if levels is None else levels) if L > self.threshold_]
        if budget is not None and above:
            # the bracket first: while the disputed mass whose region decides an
            # exceedance exceeds the budget, it bounds the error in P(y > L) and no
            # regional fill can lower it
            decided = disputed * self._region_decides(C, above)
            if decided.mean() > budget:
                self.suggest_rule_ = "bracket"
                return self._bisect(X, C, n, s_c, in_gap & (decided > 0), decided, density)
        if short and p_gap < float(self.fill_below):
            pool = s_c > 0 if short[-1] == 1 else s_c <= 0
            if check_fill_pool(self.fill_pool) == "undisputed":
                # only where no committee member disputes the region (if any such)
                sure = pool & (disputed == 0)
                pool = sure if sure.any() else pool
            self.suggest_rule_ = "fill"
            return _complete(maximin_indices(X, C, n, pool=pool, weight=density), X, C, n)
        levels = [float(L) for L in ([] if levels is None else levels)]
        levels = [L for L in levels if L > self.threshold_]
        # probability in doubt: the boundary band (half of it), and near the levels
        doubt = np.zeros(len(C))
        if levels:
            if not exceedance:
                doubt = self._level_doubt(X, y, C, s_c > 0, levels)
            # only the disputed mass whose region decides an exceedance can move P(y > L)
            disputed = disputed * self._region_decides(C, levels)
            p_gap = float(disputed.mean())
            in_gap = in_gap & (disputed > 0)
        bisect = p_gap > GAP_TOLERANCE and 0.5 * p_gap >= doubt.mean()
        if levels and exceedance:
            wrong, wrong_boundary, wrong_fit = self._misclassification(
                X, y, C, s_c, (lo, hi), levels
            )
            self.acquisition_error_ = [float(v) for v in wrong.mean(axis=1)]
            # the estimated error in P, split: the boundary's doubt alone (regional fits
            # taken as exact) against the regional fits' alone (boundary as fitted); the
            # larger part gets the run: bisection for the boundary, else the most likely
            # misclassified candidates
            boundary_part = float(wrong_boundary.sum(axis=0).mean())
            fit_part = float(wrong_fit.sum(axis=0).mean())
            bisect = p_gap > GAP_TOLERANCE and boundary_part >= fit_part
            score = density * wrong.sum(axis=0)
            if not bisect and score.max() > 0:
                self.suggest_rule_ = "misclassification"
                return maximin_indices(X, C, n, weight=score + 1e-300, cap=LEVEL_SPACING)
        if bisect:
            self.suggest_rule_ = "bisect"
            return self._bisect(X, C, n, s_c, in_gap, disputed, density)
        if doubt.max() > 0:
            self.suggest_rule_ = "level"
            return maximin_indices(X, C, n, weight=doubt + 1e-300, cap=LEVEL_SPACING)
        self.suggest_rule_ = "maximin"
        return maximin_indices(X, C, n)

    def _level_share_picks(
        self,
        X: NDArray[np.float64],
        y: NDArray[np.float64],
        C: NDArray[np.float64],
        levels: list[float],
        k: int,
    ) -> NDArray[np.int64]:
        """``k`` runs of the level share (``level_share``): where the fitted surrogate's
        ``1[y > L]`` is least sure by its region-2 fit, the boundary as fitted.

        AK-MCS's ``Phi(-|f_2 - L| / s_2)`` (Echard et al. 2011) at every level, summed,
        on the candidates the fitted boundary gives region 2 (region 1 lies at or below
        the threshold, below every level), times the input density, by maximin with the
        distance capped at ``LEVEL_SPACING``; ``s_2`` the spread of
        :meth:`_regional_spread`,
        :meth:`_posterior_calibration` (the spread of the extrapolation band) and at
        least its model-form spread (:meth:`_form_spread`: where the forms "auto"
        compares disagree on ``1[y > L]``, the indicator is in doubt). Empty where that
        doubt is 0 everywhere (every candidate's indicator sure).
        """
        from scipy import stats

        from uqcore.design_criteria import maximin_indices, standardizer

        in2 = self._signed_score(C) > 0
        f, sd = self._regional_spread(X, y, C)
        s2 = np.maximum(sd[1] * self._posterior_calibration(1), self._form_spread(X, y, C, f[1]))
        doubt = np.zeros(len(C))
        for L in levels:
            # region 1 lies at or below the threshold, so below every level: only region
            # 2's fit can be wrong about 1[y > L] on its own side of the boundary
            with np.errstate(divide="ignore", invalid="ignore"):
                u = np.where(s2 > 0, np.abs(f[1] - L) / s2, np.inf)
            doubt += np.where(in2, stats.norm.cdf(-u), 0.0)
        if not doubt.max() > 0:
            return np.empty(0, np.int64)
        density = np.exp(-0.25 * np.sum(standardizer(C)(C) ** 2, axis=1))
        score = density * doubt
        return maximin_indices(X, C, k, weight=score + 1e-300, cap=LEVEL_SPACING)

    def _form_spread(
        self,
        X: NDArray[np.float64],
        y: NDArray[np.float64],
        C: NDArray[np.float64],
        f2: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Region 2's model-form spread at ``C``: the largest gap between its fit ``f2``
        and the forms "auto" compares, refitted to its training points (the polynomial
        in ``y`` and in ``y |y|`` of the degree its runs fix, and the Gaussian process of
        :func:`region2_gp` where they hold at least four distinct points)."""
        from uq_surrogates.quadratic import QuadraticResponseSurface

        Xk, yk, wk, n2 = self._regional_training(X, y)[1]
        gap = np.zeros(len(C))
        degree = fallback_degree(len(yk), X.shape[1])
        forms = []
        if degree > 0:
            for squared in (False, True):
                model = QuadraticResponseSurface(degree=degree, squared=squared)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    forms.append(model.fit(Xk, yk, sample_weight=wk))
        if len(np.unique(Xk, axis=0)) >= 4:
            forms.append(region2_gp(Xk, yk))
        for model in forms:
            gap = np.maximum(gap, np.abs(np.asarray(model.predict(C), dtype=float) - f2))
        return gap

    def _bisect(self, X, C, n, s_c, in_gap, disputed, density) -> NDArray[np.int64]:
        """Split the disputed probability: 1-D the candidates at the quantiles
        ``j / (n + 1)`` of the gap's probability; n-D density-weighted maximin among the
        most disputed candidates (the gap's middle half where the doubt is the gap)."""
        from uqcore.design_criteria import maximin_indices

        if X.shape[1] == 1:
            band = np.flatnonzero(in_gap)
            order = band[np.argsort(s_c[band], kind="stable")]
            picks = order[((np.arange(n) + 1) * len(order)) // (n + 1)]
            unique = np.array(list(dict.fromkeys(picks.tolist())), dtype=np.int64)
            return _complete(unique, X, C, n)
        pool = disputed >= 0.5 * disputed.max()
        if np.array_equal(disputed, in_gap.astype(float)):
            q1, q3 = np.quantile(s_c[in_gap], [0.25, 0.75])  # the gap: its middle half
            pool = in_gap & (s_c >= q1) & (s_c <= q3)
        weight = density * np.maximum(disputed, 1e-300)
        return _complete(maximin_indices(X, C, n, pool=pool, weight=weight), X, C, n)

    def _region2_probability(
        self, X, y, C, s_c: NDArray[np.float64], gap: tuple[float, float]
    ) -> NDArray[np.float64]:
        """The probability that each candidate lies in region 2, given the runs.

        Here the boundary's level is uniform over its gap (its direction fixed): 0 or 1
        outside the gap, rising linearly in the boundary score across it. See
        ChangeSurface's override (a committee of boundaries in n-D).
        """
        lo, hi = gap
        q = (s_c > 0).astype(float)
        if hi > lo:
            inside = (s_c > lo) & (s_c < hi)
            q[inside] = (s_c[inside] - lo) / (hi - lo)
        return q

    def _regional_spread(
        self, X: NDArray[np.float64], y: NDArray[np.float64], C: NDArray[np.float64]
    ) -> tuple[list[NDArray[np.float64]], list[NDArray[np.float64]]]:
        """Both regional fits and their predictive spread at every candidate.

        The spread of region ``k`` is the jackknife sd of its leave-one-out refits
        (boundary fixed), or, where the fit (nearly) interpolates its points, at least its
        gap to the fit of one degree lower (the model-form error the jackknife misses):
        the spreads of :meth:`_level_doubt`, on both sides of the boundary.
        """
        f = [self.models_[0].predict(C), self.models_[1].predict(C)]
        replicates: dict[int, list] = {0: [], 1: []}
        for k, model in self._leave_one_out_models(X, y):
            replicates[k].append(model.predict(C))
        regional = self._regional_training(X, y)
        spread = [
            self._region_spread(k, X, y, C, f[k], replicates[k], len(regional[k][1]))
            for k in (0, 1)
        ]
        return f, spread

    def _region_spread(
        self,
        k: int,
        X: NDArray[np.float64],
        y: NDArray[np.float64],
        C: NDArray[np.float64],
        f_k: NDArray[np.float64],
        refits: list[NDArray[np.float64]],
        n_points: int,
    ) -> NDArray[np.float64]:
        """Region ``k``'s spread at ``C`` (:meth:`_regional_spread`), from its fit's
        predictions ``f_k`` there, its leave-one-out refits' predictions ``refits`` and
        its ``n_points`` training points."""
        if self._has_posterior(k):
            return self._posterior_sd(k, C)
        sd = np.zeros(len(C))
        if len(refits) > 1:
            sd = np.sqrt(jackknife_variance(np.array(refits)))
        if n_points <= self.models_[k].n_coefficients(X.shape[1]) + 1:
            lower = self._lower_degree_prediction(X, y, k, C)
            if lower is not None:
                sd = np.maximum(sd, np.abs(f_k - lower))
        return sd

    def _misclassification(
        self,
        X: NDArray[np.float64],
        y: NDArray[np.float64],
        C: NDArray[np.float64],
        s_c: NDArray[np.float64],
        gap: tuple[float, float],
        levels: list[float],
    ) -> NDArray[np.float64]:
        """Probability that the surrogate's ``1[y > L]`` is wrong, per level and candidate.

        With ``q`` the probability of region 2 (:meth:`_region2_probability`) and each
        regional fit a normal ``N(f_k, s_k)`` (:meth:`_regional_spread`),
        ``P(y > L) = (1 - q) Phi((f_1 - L) / s_1) + q Phi((f_2 - L) / s_2)``; the
        indicator is wrong with probability ``P`` where the surrogate says ``y <= L`` and
        ``1 - P`` where it says ``y > L`` (AK-MCS's ``Phi(-U)`` of Echard et al. 2011,
        with the boundary's doubt as a mixture). Candidates are Monte Carlo samples of
        the inputs, so the mean over them of a row estimates the error in ``P(y > L)``
        (a bound: errors of both signs count). Returns (3, levels, candidates): that
        probability, and its two parts, the boundary's doubt alone (the regional fits
        taken as exact) and the regional fits' alone (the boundary as fitted).
        """
        from scipy import stats

        q = self._region2_probability(X, y, C, s_c, gap)
        f, sd = self._regional_spread(X, y, C)
        in2 = (s_c > 0).astype(float)
        fitted = np.where(s_c > 0, f[1], f[0])
        out = np.empty((3, len(levels), len(C)))
        for j, L in enumerate(levels):
            above, exact = [], []
            for k in (0, 1):
                with np.errstate(divide="ignore", invalid="ignore"):
                    z = np.where(sd[k] > 0, (f[k] - L) / sd[k], np.sign(f[k] - L) * np.inf)
                above.append(stats.norm.cdf(z))
                exact.append((f[k] > L).astype(float))
            says = fitted > L
            for i, (r, a) in enumerate(((q, above), (q, exact), (in2, above))):
                p = (1 - r) * a[0] + r * a[1]
                out[i, j] = np.where(says, 1 - p, p)
        return out

    def _region_decides(self, C: NDArray[np.float64], levels: list[float]) -> NDArray[np.bool_]:
        """Where the region decides an exceedance: the two regional fits fall on
        opposite sides of some level, so moving the boundary across the candidate moves
        ``P(y > L)``; elsewhere the boundary's doubt cannot change that statistic."""
        f1, f2 = self.models_[0].predict(C), self.models_[1].predict(C)
        return np.any([(f1 > L) != (f2 > L) for L in levels], axis=0)

    def _boundary_doubt(self, X, y, C, in_gap) -> NDArray[np.float64]:
        """How disputed each candidate's region is, in [0, 1]; here the boundary's gap
        (its level is the only freedom of a change line). See ChangeSurface's override."""
        return in_gap.astype(float)

    def _interval_committee(
        self, X: NDArray[np.float64], y: NDArray[np.float64], X_mc: NDArray[np.float64]
    ) -> NDArray[np.bool_]:
        """Region-2 votes on ``X_mc`` of boundaries the data also allow (members, n).

        None in 1-D, where the gap is all the freedom a change point has. In n-D
        :func:`committee_votes` of logistic classifiers on the degree-2 polynomial
        features of the standardized (log-)inputs: a boundary family that can bend, so
        that the committee's spread shows where a boundary of fixed shape (the change
        line) is wrong.
        """
        if X.shape[1] == 1:
            return np.zeros((0, len(X_mc)), dtype=bool)
        log = bool((X > 0).all() and (X_mc > 0).all())
        U, Uc = (np.log(X), np.log(X_mc)) if log else (X, X_mc)
        center, scale = U.mean(axis=0), U.std(axis=0)
        scale = np.where(scale > 0, scale, 1.0)
        powers = monomial_powers(X.shape[1], 2)
        F = polynomial_features((U - center) / scale, powers)[:, 1:]
        Fc = polynomial_features((Uc - center) / scale, powers)[:, 1:]
        fcenter, fscale = F.mean(axis=0), F.std(axis=0)
        fscale = np.where(fscale > 0, fscale, 1.0)
        C = float(getattr(self, "C", 1e4))
        return committee_votes(
            (F - fcenter) / fscale, y > self.threshold_, (Fc - fcenter) / fscale, C
        )

    def _committee_rows(self, votes, s, f, levels, confidence) -> NDArray[np.float64]:
        """Statistics the committee's ``votes`` (members, points) allow, rows to join the
        interval's range: where the committee and the fitted boundary (score ``s``) do
        not all agree on a point's region, the point may take either regional fit ``f``,
        so the statistics with the lower and with the higher of the two there (the mean
        and ``P(y > L)`` are monotone in the prediction; for the std, which is not, the
        members' own values)."""
        from uqcore import surrogate_error as se

        disputed = (votes != (s > 0)).any(axis=0) if len(votes) else np.zeros(len(s), bool)
        if not disputed.any():
            return np.empty((0, len(se.statistics_vector(f[0], levels))))
        fitted = np.where(s > 0, f[1], f[0])
        low = np.where(disputed, np.minimum(f[0], f[1]), fitted)
        high = np.where(disputed, np.maximum(f[0], f[1]), fitted)
        ends = np.array([se.statistics_vector(low, levels), se.statistics_vector(high, levels)])
        members = [se.statistics_vector(np.where(v, f[1], f[0]), levels) for v in votes]
        ends[:, 1] = [min(m[1] for m in members), max(m[1] for m in members)]
        return ends

    def _suggest_unfitted(self, X, y, C, n) -> NDArray[np.int64]:
        """Too few runs to fit: in 1-D bisect the gap between the threshold classes, else
        (or with one class only) fill space."""
        from uq_surrogates.change_point import fewest_misclassified_gaps
        from uqcore.design_criteria import maximin_indices

        if X.shape[1] == 1 and len(y) >= 2:
            _, region2 = self._split(y)
            if region2.any() and (~region2).any():
                _, gaps = fewest_misclassified_gaps(X[:, 0], region2)
                _, lo, hi = max(gaps, key=lambda g: g[2] - g[1])
                band = np.flatnonzero((C[:, 0] > lo) & (C[:, 0] < hi))
                if len(band):
                    order = band[np.argsort(C[band, 0], kind="stable")]
                    picks = order[((np.arange(n) + 1) * len(order)) // (n + 1)]
                    unique = np.array(list(dict.fromkeys(picks.tolist())), dtype=np.int64)
                    return _complete(unique, X, C, n)
        return maximin_indices(X, C, n)

    def _level_doubt(self, X, y, C, in2, levels) -> NDArray[np.float64]:
        """``Phi(-min_L |f - L| / s)`` at the candidates: the chance that the surrogate
        puts a candidate on the wrong side of a level, ``s`` the jackknife spread of the
        regional fits, or where a regional fit (nearly) interpolates its points the gap
        to its fit of one degree lower."""
        from scipy import stats

        f = self.predict(C)
        replicates: dict[int, list] = {0: [], 1: []}
        for k, model in self._leave_one_out_models(X, y):
            mask = in2 if k else ~in2
            replicates[k].append(model.predict(C[mask]) if mask.any() else np.empty(0))
        spread = np.zeros(len(C))
        regional = self._regional_training(X, y)
        for k, reps in replicates.items():
            mask = in2 if k else ~in2
            if not mask.any():
                continue
            if self._has_posterior(k):
                spread[mask] = self._posterior_sd(k, C[mask])
                continue
            if len(reps) > 1:
                spread[mask] = np.sqrt(jackknife_variance(np.array(reps)))
            if len(regional[k][1]) <= self.models_[k].n_coefficients(X.shape[1]) + 1:
                lower = self._lower_degree_prediction(X, y, k, C[mask])
                if lower is not None:  # (nearly) interpolating: the model-form spread
                    spread[mask] = np.maximum(spread[mask], np.abs(f[mask] - lower))
        u = np.min([np.abs(f - L) for L in levels], axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(spread > 0, stats.norm.cdf(-u / spread), 0.0)

    def _lower_degree_prediction(self, X, y, k, X_mc) -> NDArray[np.float64] | None:
        """Region ``k``'s polynomial refitted one degree lower, at ``X_mc`` (None if degree 0)."""
        from uq_surrogates.quadratic import QuadraticResponseSurface

        if not isinstance(self.models_[k], QuadraticResponseSurface):
            return None
        degree = getattr(self.models_[k], "degree", 2)
        if not isinstance(degree, (int, np.integer)) or degree < 1:
            return None
        Xk, yk, wk, _ = self._regional_training(X, y)[k]
        squared = bool(getattr(self.models_[k], "squared", False))
        lower = QuadraticResponseSurface(degree=int(degree) - 1, squared=squared)
        lower = lower.fit(Xk, yk, sample_weight=wk)
        return lower.predict(X_mc)

    def _posterior_calibration(self, k: int) -> float:
        """How much region ``k``'s posterior sd understates its own leave-one-out errors.

        For a Gaussian process, ``max(1, rms((y_i - mu_-i) / sd_-i))`` over its
        closed-form leave-one-out folds (the cross-validation estimate of the variance
        scale, Bachoc 2013): a posterior from a handful of runs whose hyperparameters
        make it too sure is widened by what its own folds miss; never narrowed. 1 for a
        model without a posterior (its spread is its refits' already) or with fewer than
        three runs.
        """
        if not self._has_posterior(k):
            return 1.0
        model = self.models_[k]
        try:
            mean, sd = model.leave_one_out()
        except ValueError:
            return 1.0
        ok = sd > 0
        if not ok.any():
            return 1.0
        resid = (np.asarray(model.y_train_, dtype=float) - mean)[ok] / sd[ok]
        return max(1.0, float(np.sqrt(np.mean(resid**2))))

    def _extrapolation_rows(
        self,
        X: NDArray[np.float64],
        y: NDArray[np.float64],
        X_mc: NDArray[np.float64],
        s: NDArray[np.float64],
        f: list[NDArray[np.float64]],
        levels: list[float],
        z: float,
        refits: list[NDArray[np.float64]],
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """The region-2 fit's prediction band at the levels it extrapolates to.

        At a level that no region-2 run exceeds, ``P(y > L)`` rests on the fit beyond its
        highest run, where a refit of the statistic cannot see its error (no refit that
        puts no point above ``L`` moves the count). There the statistics with region 2's
        prediction ``f_2 -+ z s_2`` on the points the fitted boundary gives it join the
        range, ``s_2`` its pointwise spread (:meth:`_regional_spread`: the jackknife sd of
        its leave-one-out refits, at least the gap to the fit of one degree lower where it
        nearly interpolates, a Gaussian process's posterior sd, scaled by
        :meth:`_posterior_calibration`); ``refits``: region 2's leave-one-out refits'
        predictions at ``X_mc``, which the interval has made already. Returns those rows
        (the estimate's values at the other statistics) and which levels are open.
        """
        from uqcore import surrogate_error as se

        y2 = y[y > self.threshold_]
        open_levels = np.array([not (y2 > L).any() for L in levels], dtype=bool)
        if not open_levels.any():
            return np.empty((0, 2 + len(levels))), open_levels
        n2 = len(self._regional_training(X, y)[1][1])
        s2 = self._region_spread(1, X, y, X_mc, f[1], refits, n2)
        s2 = s2 * self._posterior_calibration(1)
        fitted = np.where(s > 0, f[1], f[0])
        keep = np.concatenate([[True, True], ~open_levels])
        rows = []
        for sign in (-1.0, 1.0):
            g = np.where(s > 0, f[1] + sign * z * s2, f[0])
            rows.append(
                np.where(
                    keep, se.statistics_vector(fitted, levels), se.statistics_vector(g, levels)
                )
            )
        return np.array(rows), open_levels

    def statistic_intervals(
        self,
        X: ArrayLike,
        y: ArrayLike,
        X_mc: ArrayLike,
        levels: ArrayLike = (),
        confidence: float = 0.95,
    ) -> dict[str, Any]:
        """Intervals from the boundary's plausible range and the regional fits' jackknife.

        The boundary level moves over the gap between the nearest region-1 and region-2
        training points (its direction fixed). In n-D the boundary's direction and shape
        are uncertain too: where a committee of bootstrap classifiers
        (:meth:`_interval_committee`) and the fitted boundary do not all agree on a Monte
        Carlo point's region, the point may take either regional fit, and the statistics
        with the lower and with the higher of the two there join the range (for the std,
        which is not monotone in the prediction, the members' own values). The range is
        widened by ``z`` times the root of the jackknife variance of the regional fits
        (leave-one-out, boundary fixed, summed over the regions) plus the Monte Carlo
        variance of ``X_mc``. With ``extrapolation_band``, at a level no region-2 run
        exceeds, region 2's pointwise band replaces its jackknife of the statistic
        (:meth:`_extrapolation_rows`). See :meth:`Surrogate.statistic_intervals`.
        """
        from uqcore import surrogate_error as se

        if self.single_region_:
            return super().statistic_intervals(X, y, X_mc, levels, confidence)
        X, y, X_mc, levels, z = se.interval_inputs(X, y, X_mc, levels, confidence)
        X_mc = check_predict_data(self, X_mc)
        s = self._signed_score(X_mc)
        f = [self.models_[0].predict(X_mc), self.models_[1].predict(X_mc)]
        estimate = se.statistics_vector(np.where(s > 0, f[1], f[0]), levels)
        lo, hi = self._gap(X, y)
        moved = np.array(
            [
                se.statistics_vector(np.where(s > t, f[1], f[0]), levels)
                for t in np.linspace(lo, hi, 21)
            ]
        )
        extrapolate = bool(getattr(self, "extrapolation_band", False))
        replicates: dict[int, list] = {0: [], 1: []}
        region2_refits = []  # their predictions, for the extrapolation band
        for k, model in self._leave_one_out_models(X, y):
            g = list(f)
            g[k] = model.predict(X_mc)
            if extrapolate and k == 1:
                region2_refits.append(g[k])
            replicates[k].append(se.statistics_vector(np.where(s > 0, g[1], g[0]), levels))
        # the boundary's direction and shape: where a committee of bootstrap classifiers
        # is not unanimous (with the fitted boundary) the region may go either way
        votes = self._interval_committee(X, y, X_mc)
        moved = np.vstack([moved, self._committee_rows(votes, s, f, levels, confidence)])
        var = se.monte_carlo_sd(np.where(s > 0, f[1], f[0]), levels) ** 2
        regional = self._regional_training(X, y)
        for k, reps in replicates.items():
            if len(reps) > 1:
                var = var + se.jackknife_variance(np.array(reps))
            if len(regional[k][1]) <= self.models_[k].n_coefficients(X.shape[1]) + 1:
                # (nearly) interpolating: the jackknife cannot see the model-form error, so
                # the fit of one degree lower joins the envelope
                g = list(f)
                g[k] = self._lower_degree_prediction(X, y, k, X_mc)
                if g[k] is not None:
                    other = se.statistics_vector(np.where(s > 0, g[1], g[0]), levels)
                    moved = np.vstack([moved, other])
        for k in (0, 1):
            if self._has_posterior(k):
                # a Gaussian-process region: its posterior band, mu -+ z sigma, on the
                # points the fitted boundary gives it (the bounds of AK-MCS there)
                band = z * self._posterior_sd(k, X_mc)
                for sign in (-1.0, 1.0):
                    g = list(f)
                    g[k] = f[k] + sign * band
                    other = se.statistics_vector(np.where(s > 0, g[1], g[0]), levels)
                    moved = np.vstack([moved, other])
        if extrapolate:
            rows, open_levels = self._extrapolation_rows(
                X, y, X_mc, s, f, levels, z, region2_refits
            )
            moved = np.vstack([moved, rows])
            if len(replicates[1]) > 1 and open_levels.any():
                # there the band is region 2's jackknife, point by point: not counted twice
                drop = np.concatenate([[False, False], open_levels])
                var = var - np.where(drop, se.jackknife_variance(np.array(replicates[1])), 0.0)
        sd = np.sqrt(np.maximum(var, 0.0))
        lower = np.minimum(moved.min(axis=0), estimate) - z * sd
        upper = np.maximum(moved.max(axis=0), estimate) + z * sd
        return se.report(
            estimate, lower, upper, levels, confidence, "boundary range + regional jackknife"
        )

    # -- persistence: models_ holds Surrogates, encoded by the base class ---------------
    def _set_state(self, state: dict[str, Any]) -> None:
        super()._set_state(state)
        self.models_ = list(self.models_)
