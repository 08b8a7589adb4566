"""The single index of the classifier's own margin: "index-clf" and "auto-index-clf" (-refit)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from sklearn.base import clone
from test_single_index import lhs, margin, region2_sample, saturating
from uq_surrogates.change_surface import ChangeSurface
from uq_surrogates.quadratic import monomial_powers
from uq_surrogates.regions import check_region2_model, region2_choice, region2_index_loo
from uq_surrogates.single_index import SingleIndex, margin_score
from uq_surrogates.two_region import TwoRegionQuadratic

from uqcore.errors import UQInputError
from uqcore.surrogate import Surrogate


def table(direction, level):
    """A margin table of a linear boundary in the inputs standardized by (1, 0.1)."""
    return {
        "log": False,
        "reference": np.ones(2),
        "center": np.ones(2),
        "scale": np.full(2, 0.1),
        "powers": monomial_powers(2, 1),
        "fcenter": np.zeros(2),
        "fscale": np.ones(2),
        "direction": np.asarray(direction, dtype=float),
        "side": 1.0,
        "level": float(level),
    }


TRUE = table([1.6, -0.9], -0.8)  # margin() of test_single_index


def rmse(model, X, y):
    return float(np.sqrt(np.mean((model.predict(X) - y) ** 2)))


def test_the_given_margin_recovers_the_branch_with_g_alone():
    X, y = region2_sample(16, seed=10)
    Xt, yt = region2_sample(300, seed=3)
    assert np.allclose(margin_score(TRUE, X), margin(X))
    given = SingleIndex(margin=TRUE).fit(X, y)
    assert given.n_coefficients(2) == 3 and np.array_equal(given.theta_, [1.0])
    # the bend (range 0.34-2.0) to 0.025 from 16 runs, G's 6 knots the only parameters
    assert rmse(given, Xt, yt) < 0.03
    # the margin's scale does not matter (it is standardized) ...
    scaled = SingleIndex(margin=table([3.2, -1.8], -1.6)).fit(X, y)
    assert np.allclose(scaled.predict(Xt), given.predict(Xt), rtol=0, atol=1e-12)
    # ... its direction does: rotated by 0.4 rad the fit is 10 times worse
    c, s = np.cos(0.4), np.sin(0.4)
    rotated = table([1.6 * c + 0.9 * s, 1.6 * s - 0.9 * c], -0.8)
    assert rmse(SingleIndex(margin=rotated).fit(X, y), Xt, yt) > 10 * rmse(given, Xt, yt)


def test_a_start_is_descended_from_so_the_fit_is_never_worse():
    gained = 0
    for seed in range(10, 20):
        for n in (10, 16):
            X, y = region2_sample(n, seed=seed)
            for degree in (1, 2):
                plain = SingleIndex(score_degree=degree).fit(X, y)
                started = SingleIndex(score_degree=degree, start=TRUE).fit(X, y)
                assert started.training_sse_ <= plain.training_sse_
                gained += started.training_sse_ < plain.training_sse_ * (1 - 1e-6)
    assert gained >= 3  # and the start does find better scores


def test_margin_tables_are_checked():
    with pytest.raises(UQInputError, match="surrogate.margin"):
        SingleIndex(margin={"direction": [1.0]}).fit(*region2_sample(10, seed=1))
    with pytest.raises(UQInputError, match="surrogate.start"):
        SingleIndex(start=lambda X: X[:, 0]).fit(*region2_sample(10, seed=1))


def _two_region_data(n=15, seed=11):
    X = lhs(n, 2, seed)
    return X, saturating(margin(X))


def _fit(model, X, y, **params):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ChangeSurface(
            boundary="classifier", boundary_estimate="midpoint", region2_model=model, **params
        ).fit(X, y)


def test_classifier_margin_is_the_surface_boundary():
    X, y = _two_region_data()
    s = _fit("index-clf", X, y)
    Xt = lhs(400, 2, 5)
    m = margin_score(s.classifier_margin(), Xt)
    assert np.array_equal(m > 0, s._boundary_side(Xt))
    assert np.allclose(m, s.side_ * (s._decision(s._coords(Xt)) - s.level_), atol=1e-12)


@pytest.mark.parametrize("model", ["index-clf", "auto-index-clf", "auto-index-clf-refit"])
def test_change_surface_with_the_classifier_score_stores_clones_and_repeats(model):
    X, y = _two_region_data()
    s = _fit(model, X, y)
    assert isinstance(s.models_[1], SingleIndex)
    if model == "index-clf":  # the classifier's margin is the score: G alone
        assert s.models_[1].margin is not None and s.models_[1].n_coefficients(2) == 3
    Xt = lhs(200, 2, 12)
    back = Surrogate.from_dict(json.loads(json.dumps(s.to_dict())))
    assert np.array_equal(back.predict(Xt), s.predict(Xt))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        again = clone(s).fit(X, y)
    assert np.array_equal(again.predict(Xt), s.predict(Xt))
    report = s.statistic_intervals(X, y, Xt, levels=[0.8])
    lo, hi = report["exceedance"][0]["interval"]
    assert lo <= report["exceedance"][0]["estimate"] <= hi


def test_auto_index_clf_offers_the_classifier_score_and_one_d_refuses_it():
    assert check_region2_model("auto-index-clf") == "auto-index-clf"
    X, y = region2_sample(12, seed=10)
    w = np.ones(len(y))
    # the true margin as the classifier's: its G alone has the smallest leave-one-out error
    assert region2_choice("auto-index-clf", 2, X, y, w, score=TRUE) == "index-clf"
    assert region2_choice("auto-index", 2, X, y, w, score=TRUE) != "index-clf"
    x = np.linspace(0.0, 2.0, 9)[:, None]
    with pytest.raises(UQInputError, match="region2_model"):
        TwoRegionQuadratic(region2_model="index-clf").fit(x, np.maximum(x[:, 0] - 1, 0))


def test_refit_folds_use_each_folds_own_margin():
    X, y = region2_sample(12, seed=10)
    w = np.ones(len(y))
    c, s = np.cos(0.4), np.sin(0.4)
    rotated = table([1.6 * c + 0.9 * s, 1.6 * s - 0.9 * c], -0.8)
    kept = region2_choice("auto-index-clf", 2, X, y, w, score=TRUE)
    assert kept == "index-clf"
    # folds given the same margin: the kept comparison's choice
    same = [TRUE] * len(y)
    assert region2_choice("auto-index-clf-refit", 2, X, y, w, score=TRUE, fold_scores=same) == kept
    # folds whose refitted margin is off by 0.4 rad: the candidate is judged by them, not taken
    off = [rotated] * len(y)
    assert region2_choice("auto-index-clf-refit", 2, X, y, w, score=TRUE, fold_scores=off) != kept
    # "auto-index-clf" ignores fold margins (its merged numbers stay reproducible)
    assert region2_choice("auto-index-clf", 2, X, y, w, score=TRUE, fold_scores=off) == kept


def test_fold_margins_are_the_surface_refitted_without_the_run():
    X, y = _two_region_data()
    s = _fit("auto-index-clf-refit", X, y)
    runs = np.flatnonzero(y > s.threshold_)[:3]
    folds = s.fold_margins(X, y, runs)
    Xt = lhs(300, 2, 4)
    full = margin_score(s.classifier_margin(), Xt)
    moved = 0
    for i, fold in zip(runs, folds):
        keep = np.arange(len(y)) != i
        alone = _fit("quadratic", X[keep], y[keep])
        assert fold is not None
        assert np.allclose(margin_score(fold, Xt), margin_score(alone.classifier_margin(), Xt))
        moved += not np.allclose(margin_score(fold, Xt), full, atol=1e-6)
    assert moved >= 1  # leaving a run out does move the margin


def test_refit_folds_start_the_single_index_from_each_folds_margin():
    X, y = region2_sample(12, seed=13)
    w = np.ones(len(y))
    plain = region2_index_loo(X, y, w, None, 1)
    started = region2_index_loo(X, y, w, None, 1, TRUE)
    assert not np.array_equal(started, plain)  # the start matters on these runs
    # fold starts of None: no start in any fold, whatever the start of the whole fit
    none = region2_index_loo(X, y, w, None, 1, TRUE, [None] * len(y))
    assert np.array_equal(none, plain)
    assert np.array_equal(region2_index_loo(X, y, w, None, 1, None, [TRUE] * len(y)), started)
