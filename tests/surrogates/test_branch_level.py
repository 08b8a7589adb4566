"""The region-2 fit's level set as the boundary of the change surface (``branch_level``)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import stats
from scipy.stats import qmc
from uq_surrogates.change_surface import ChangeSurface

import uqcore
from uqcore.errors import UQInputError

OPTIONS = {
    "boundary": "classifier",
    "boundary_estimate": "midpoint",
    "region2_model": "auto",
    "committee": "version-space",
}


def curved_design(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    model = uqcore.load_model("curved-boundary")
    X = 1.0 + 0.1 * stats.norm.ppf(qmc.LatinHypercube(d=2, seed=seed).random(n))
    return X, model.evaluate({"x1": X[:, 0], "x2": X[:, 1]})["y"]


def fit(X, y, **params) -> ChangeSurface:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ChangeSurface(**(OPTIONS | params)).fit(X, y)


def test_branch_level_misclassifies_far_less_than_the_bayes_point():
    # the curved boundary's jump: region 2 is h (1 + m / 2), a quadratic in the inputs
    # whose level set f2 = h is the boundary m = 0; from 15 LHS runs with at least 7 in
    # region 2 its level set in the middle of the runs' gap misclassifies less than half
    # the probability that the version space's Bayes point does (region 2 a quadratic:
    # "auto" would pick it, at the price of the Gaussian process's fit)
    model = uqcore.load_model("curved-boundary")
    X_mc = 1.0 + 0.1 * np.random.default_rng(5).standard_normal((20_000, 2))
    true2 = model.margin(X_mc) > 0
    wrong: dict[bool, list[float]] = {False: [], True: []}
    for seed in range(16):
        X, y = curved_design(15, seed)
        if (model.margin(X) > 0).sum() < 7:
            continue
        for branch, errors in wrong.items():
            s = fit(X, y, branch_level=branch, region2_model="quadratic")
            assert (s.boundary_info()["kind"] == "branch-level") is branch
            errors.append(float(np.mean((s.region_of(X_mc) == 2) != true2)))
    assert len(wrong[True]) >= 7
    assert np.mean(wrong[True]) < 0.5 * np.mean(wrong[False])


def test_branch_level_keeps_the_classifier_where_the_fit_does_not_separate_the_runs():
    # a branch that falls away from its onset (3 - h (1 + m / 2)): the region-2 fit is
    # higher at the region-1 runs than at the region-2 runs, so it is not the boundary
    quadratic = {"region2_model": "quadratic"}
    X, y = curved_design(15, 2)
    assert fit(X, y, branch_level=True, **quadratic).branch_level_ is not None
    s0 = fit(X, y, **quadratic)
    falling = np.where(y > s0.threshold_, 3.0 - y, y)
    s = fit(X, falling, branch_level=True, **quadratic)
    assert s.branch_level_ is None and s.boundary_info()["kind"] == "classifier"
    np.testing.assert_array_equal(s.predict(X), fit(X, falling, **quadratic).predict(X))
    # and while region 2 has no more runs than a quadratic's 6 coefficients
    X, y = curved_design(15, 3)
    assert (y > s0.threshold_).sum() == 6
    assert fit(X, y, branch_level=True, **quadratic).branch_level_ is None


def test_branch_level_doubt_is_its_gap_and_it_round_trips(tmp_path):
    X, y = curved_design(15, 10)
    C = 1.0 + 0.1 * np.random.default_rng(7).standard_normal((4000, 2))
    s = uqcore.load_surrogate("change-surface", **OPTIONS, branch_level=True)
    s.fit(X, y)
    assert s.branch_level_ is not None
    g = s.models_[1].predict(X)
    region2 = y > s.threshold_
    lo, hi = s._gap(X, y)
    np.testing.assert_allclose(
        [lo, hi], np.array([g[~region2].max(), g[region2].min()]) - s.branch_level_
    )
    np.testing.assert_allclose(lo, -hi)  # the middle of the gap
    s_c = s._signed_score(C)
    q = s._region2_probability(X, y, C, s_c, (lo, hi))
    inside = (s_c > lo) & (s_c < hi)
    assert inside.any() and ((q > 0) & (q < 1) == inside).all()
    np.testing.assert_allclose(q[inside], (s_c[inside] - lo) / (hi - lo))
    s.save(tmp_path / "bl.json")
    loaded = uqcore.Surrogate.load(tmp_path / "bl.json")
    np.testing.assert_array_equal(loaded.predict(C), s.predict(C))
    a = s.statistic_intervals(X, y, C, [0.5, 1.25])["exceedance"]
    b = loaded.statistic_intervals(X, y, C, [0.5, 1.25])["exceedance"]
    assert [e["interval"] for e in a] == [e["interval"] for e in b]


def test_branch_level_option_is_checked():
    X, y = curved_design(15, 0)
    with pytest.raises(UQInputError, match=r"^surrogate\.branch_level: "):
        ChangeSurface(**OPTIONS, branch_level="yes").fit(X, y)
