"""The single-index surface y = G(s(x)) and the region-2 choices "index" and "auto-index"."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from sklearn.base import clone
from uq_surrogates.change_surface import ChangeSurface
from uq_surrogates.quadratic import QuadraticResponseSurface
from uq_surrogates.regions import (
    check_region2_model,
    region2_choice,
    region2_index,
    region2_index_usable,
)
from uq_surrogates.single_index import SingleIndex, fit_monotone, slope_basis
from uq_surrogates.two_region import TwoRegionQuadratic

from uqcore.errors import UQInputError
from uqcore.surrogate import Surrogate


def saturating(m):
    """A branch that rises like a root, levels off and climbs again (a bend)."""
    m = np.maximum(m, 0.0)
    return np.tanh(np.sqrt(2 * m)) + 0.5 * (np.tanh((m - 1.2) / 0.3) + 1)


def margin(X):
    """A linear margin in standardized-looking inputs (boundary m = 0)."""
    return 1.6 * (X[:, 0] - 1) / 0.1 - 0.9 * (X[:, 1] - 1) / 0.1 + 0.8


def lhs(n, d, seed):
    from scipy import stats
    from scipy.stats import qmc

    return 1.0 + 0.1 * stats.norm.ppf(qmc.LatinHypercube(d=d, seed=seed).random(n))


def region2_sample(n, seed, d=2):
    """``n`` region-2 points (margin > 0) of the branch above."""
    X = lhs(6 * n, d, seed)
    X = X[margin(X) > 0.05][:n]
    return X, saturating(margin(X))


def test_slope_basis_is_the_antiderivative_of_the_hats():
    knots = np.array([0.0, 0.5, 2.0, 3.0])
    s = np.linspace(-1.0, 4.0, 2001)
    B = slope_basis(s, knots)
    # numerical derivative = hat values, linear continuation outside the knots
    dB = np.gradient(B, s, axis=0)
    hats = np.column_stack([np.interp(s, knots, np.eye(4)[j]) for j in range(4)])
    assert np.allclose(dB[2:-2], hats[2:-2], atol=5e-3)
    assert np.allclose(B[s == 0.0], 0.0)


def test_monotone_fit_is_nondecreasing_and_exact_on_a_monotone_ramp():
    s = np.linspace(0, 1, 9)
    y = np.where(s < 0.5, 0.0, s - 0.5)  # a kink: the hats of knots at the runs follow it
    knots, c0, slopes, sse = fit_monotone(s, y, np.ones(9), 9)
    assert (slopes >= 0).all()
    g = c0 + slope_basis(np.linspace(-1, 2, 301), knots) @ slopes
    assert (np.diff(g) >= -1e-12).all()
    assert sse < 1e-3


def test_recovers_a_bending_single_index_branch_from_ten_points():
    X, y = region2_sample(10, seed=3)
    model = SingleIndex().fit(X, y)  # a linear score (the margin's form)
    Xt, yt = region2_sample(400, seed=99)
    err = np.sqrt(np.mean((model.predict(Xt) - yt) ** 2))
    quad = QuadraticResponseSurface().fit(X, y)
    err_q = np.sqrt(np.mean((quad.predict(Xt) - yt) ** 2))
    assert err < 0.1 * np.ptp(yt)
    assert err < 0.7 * err_q  # the quadratic in x misses the bend
    # the region-2 model with the score's degree by leave-one-out: here, from 10 runs, it
    # takes the quadratic score and loses most of the gain (docs/adaptive.md, "A
    # single-index region 2"), but stays a branch-shaped fit
    chosen = region2_index(X, y, np.ones(len(y)))
    assert isinstance(chosen, SingleIndex)
    assert np.sqrt(np.mean((chosen.predict(Xt) - yt) ** 2)) < 0.15 * np.ptp(yt)
    assert region2_index(X, y, np.ones(len(y)), score_degree=1).score_degree == 1
    # G is nondecreasing along the fitted score
    s = model.index(Xt)
    order = np.argsort(s)
    assert (np.diff(model.predict(Xt)[order]) >= -1e-12).all()
    # the score's direction is the margin's (linear score in standardized inputs)
    w = np.array([1.6 / 0.1, -0.9 / 0.1]) * model.scale_ / model.fscale_
    assert abs(model.theta_ @ w) / np.linalg.norm(w) > 0.97


def test_quadratic_score_follows_a_curved_margin():
    rng = np.random.default_rng(4)
    X = rng.standard_normal((16, 2))
    m = X[:, 0] + 0.6 * X[:, 1] ** 2 + 1.0
    y = np.tanh(np.maximum(m, 0))
    lin = SingleIndex(score_degree=1).fit(X, y)
    quad = SingleIndex(score_degree=2).fit(X, y)
    Xt = rng.standard_normal((500, 2))
    yt = np.tanh(np.maximum(Xt[:, 0] + 0.6 * Xt[:, 1] ** 2 + 1.0, 0))
    e_lin = np.sqrt(np.mean((lin.predict(Xt) - yt) ** 2))
    e_quad = np.sqrt(np.mean((quad.predict(Xt) - yt) ** 2))
    assert e_quad < 0.5 * e_lin


def test_deterministic_clone_and_json_roundtrip():
    X, y = region2_sample(10, seed=5)
    a = SingleIndex().fit(X, y)
    b = clone(a).fit(X, y)
    Xt, _ = region2_sample(50, seed=6)
    assert np.array_equal(a.predict(Xt), b.predict(Xt))
    back = Surrogate.from_dict(json.loads(json.dumps(a.to_dict())))
    assert isinstance(back, SingleIndex)
    assert np.array_equal(back.predict(Xt), a.predict(Xt))


def test_too_few_points_and_bad_parameters_are_one_line_errors():
    X, y = region2_sample(3, seed=7)
    with pytest.raises(UQInputError, match="design"):
        SingleIndex(score_degree=2).fit(X, y)  # 5 + 2 coefficients
    with pytest.raises(UQInputError, match="surrogate.score_degree"):
        SingleIndex(score_degree=3).fit(X, y)
    with pytest.raises(UQInputError, match="surrogate.n_knots"):
        SingleIndex(n_knots=1).check_params()
    X, y = region2_sample(8, seed=7)
    with pytest.raises(UQInputError, match="surrogate.censor_below"):
        SingleIndex(censor_below=float(y.max())).fit(X, y)
    # region 2 too short for the index: the caller's polynomial (None), and the fit falls back
    assert not region2_index_usable(5, 2) and region2_index_usable(6, 2)
    assert region2_index(X[:5], y[:5], np.ones(5)) is None


def test_censored_runs_place_the_score_without_bending_G():
    X = lhs(40, 2, 8)
    y = saturating(margin(X))
    r2 = y > 0.05
    free = SingleIndex().fit(X[r2], y[r2])
    cens = SingleIndex(censor_below=0.05).fit(X, np.minimum(y, 0.05) * ~r2 + y * r2)
    assert not hasattr(cens, "censored_")
    Xt, yt = region2_sample(300, seed=9)
    e_free = np.sqrt(np.mean((free.predict(Xt) - yt) ** 2))
    e_cens = np.sqrt(np.mean((cens.predict(Xt) - yt) ** 2))
    assert e_cens < 0.1 * np.ptp(yt) and e_free < 0.1 * np.ptp(yt)
    # G is fitted to the uncensored runs only: its knots span their scores
    s2 = cens.index(X[r2])
    assert np.isclose(cens.knots_[0], s2.min()) and np.isclose(cens.knots_[-1], s2.max())


def test_choices_validated_and_auto_unchanged():
    assert check_region2_model("index") == "index"
    assert check_region2_model("auto-index") == "auto-index"
    with pytest.raises(UQInputError, match="region2_model"):
        check_region2_model("indx")
    X, y = region2_sample(12, seed=10)
    w = np.ones(len(y))
    # "auto" never offers the single index; "auto-index" picks it on a bending branch
    assert region2_choice("auto", 2, X, y, w) in ("quadratic", "square", "gp")
    assert region2_choice("auto-index", 2, X, y, w).startswith("index-")


def _two_region_data(n=15, seed=11):
    X = lhs(n, 2, seed)
    return X, saturating(margin(X))


@pytest.mark.parametrize("model", ["index", "auto-index"])
def test_change_surface_with_the_single_index_roundtrips(model):
    X, y = _two_region_data()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = ChangeSurface(boundary="classifier", boundary_estimate="midpoint", region2_model=model)
        s.fit(X, y)
    assert isinstance(s.models_[1], SingleIndex)
    back = Surrogate.from_dict(json.loads(json.dumps(s.to_dict())))
    Xt = lhs(200, 2, 12)
    assert np.array_equal(back.predict(Xt), s.predict(Xt))
    report = s.statistic_intervals(X, y, Xt, levels=[0.8])
    lo, hi = report["exceedance"][0]["interval"]
    assert lo <= report["exceedance"][0]["estimate"] <= hi


def test_two_region_index_falls_back_with_a_short_region_2():
    X, y = _two_region_data(30)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = TwoRegionQuadratic(region2_model="index").fit(X, y)
        assert full.region2_choice_ == "index" and isinstance(full.models_[1], SingleIndex)
        r2 = y > full.threshold_
        keep = np.flatnonzero(~r2).tolist() + np.flatnonzero(r2)[:4].tolist()
        short = TwoRegionQuadratic(region2_model="index").fit(X[keep], y[keep])
    assert short.region2_choice_ == "quadratic"
    assert isinstance(short.models_[1], QuadraticResponseSurface)


def test_hat_coefficients_are_the_hats_and_their_slopes():
    from uq_surrogates.single_index import _hat_coefficients, slope_values

    knots = np.array([-1.0, 0.2, 0.5, 2.0, 3.5])
    C = _hat_coefficients(knots)
    h = np.diff(knots)
    # hat j: +1/h_{j-1} at knots[j-1], -(1/h_{j-1} + 1/h_j) at knots[j], +1/h_j at knots[j+1]
    assert C[0, 0] == -1 / h[0] and C[1, 0] == 1 / h[0]
    assert C[1, 2] == 1 / h[1] and C[2, 2] == -1 / h[1] - 1 / h[2] and C[3, 2] == 1 / h[2]
    assert C[3, 4] == 1 / h[3] and C[4, 4] == -1 / h[3]
    assert np.count_nonzero(C) == 3 * len(knots) - 2
    s = np.linspace(-2.0, 4.0, 601)
    hats = np.column_stack([np.interp(s, knots, np.eye(len(knots))[j]) for j in range(5)])
    assert np.allclose(slope_values(s, knots), hats, atol=1e-12)


def test_score_fits_remembered_by_their_inputs_are_the_fits_themselves():
    from uq_surrogates import single_index as si

    X, y = region2_sample(12, seed=5)
    si._FITS.clear()
    first = SingleIndex(score_degree=2).fit(X, y)
    assert len(si._FITS) == 2  # the quadratic score and its linear start
    again = SingleIndex(score_degree=2).fit(X, y)  # from the memo
    si._FITS.clear()
    fresh = SingleIndex(score_degree=2).fit(X, y)
    Xt = lhs(50, 2, 7)
    assert np.array_equal(first.theta_, fresh.theta_)
    assert np.array_equal(again.predict(Xt), fresh.predict(Xt))
    again.theta_[:] = 0.0  # a caller's copy: the memo keeps its own
    assert np.array_equal(SingleIndex(score_degree=2).fit(X, y).theta_, fresh.theta_)
    # the linear score's own fit is the quadratic's linear start: fitted once
    lin = SingleIndex(score_degree=1).fit(X, y)
    assert len(si._FITS) == 2 and np.all(np.isfinite(lin.theta_))
    # other inputs, another fit
    SingleIndex(score_degree=1).fit(X, y + 0.01)
    assert len(si._FITS) == 3


def test_leave_one_out_refits_kept_with_their_fit():
    X, y = _two_region_data()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = ChangeSurface(
            boundary="classifier", boundary_estimate="midpoint", region2_model="index"
        )
        s.fit(X, y)
        first = list(s._leave_one_out_models(X, y))
        assert [m for _, m in s._leave_one_out_models(X, y)] == [m for _, m in first]
        made = list(s._leave_one_out_refits(X, y))
        other = list(s._leave_one_out_models(X[1:], y[1:]))  # other runs: refitted
        s.fit(X, y)
        refit = list(s._leave_one_out_models(X, y))  # a new fit: new refits
    Xt = lhs(40, 2, 3)
    assert len(first) == len(made) and {k for k, _ in first} == {0, 1}
    assert all(np.array_equal(a.predict(Xt), b.predict(Xt)) for (_, a), (_, b) in zip(first, made))
    assert len(other) == len(first) - 1
    assert all(a is not b for (_, a), (_, b) in zip(first, refit))


def test_the_batched_scan_chooses_the_starts_one_by_one_would():
    from uq_surrogates import single_index as si

    for seed, censor in ((5, False), (6, True)):
        X, y = region2_sample(14, seed=seed)
        censored = np.zeros(len(y), dtype=bool)
        if censor:  # two runs at a cap below the branch
            censored[:2], cap = True, 0.3
            y = np.where(censored, np.minimum(y, cap), y)
        else:
            cap = np.inf
        Z = (X - X.mean(axis=0)) / X.std(axis=0)
        F = np.column_stack([Z, Z**2, Z[:, :1] * Z[:, 1:]])
        F = (F - F.mean(axis=0)) / F.std(axis=0)
        profile = si._Profile(F, y, np.ones(len(y)), censored, cap, 5)
        starts = si._scan(F.shape[1])
        one_by_one = np.array([profile(t)[0] for t in starts])
        assert np.allclose(profile.sse_many(starts), one_by_one, rtol=1e-12, atol=1e-15)
        best, evaluated = si._best_starts(profile, np.array(starts), float(np.sum(y * y)))
        assert best == list(np.argsort(one_by_one, kind="stable")[:2])
        assert all(evaluated[i][0] == one_by_one[i] for i in best)
