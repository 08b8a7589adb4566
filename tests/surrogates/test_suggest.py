"""Surrogate.suggest: the space-filling default, two-region gap bisection, the GP's U."""

import warnings

import numpy as np
import pytest
from design_helpers import candidates, run_model
from scipy import stats
from scipy.stats import qmc

import uqcore
from uqcore.errors import UQInputError
from uqcore.params import RandomParameter

X_GAP = np.array([0.8, 0.88, 0.95, 1.0, 1.14, 1.2, 1.27, 1.35])[:, None]


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def test_default_is_greedy_maximin_in_standardized_coordinates():
    rng = np.random.default_rng(0)
    X = rng.normal([1.0, 100.0], [0.1, 10.0], (6, 2))
    y = X[:, 0] + X[:, 1] / 100
    C = rng.normal([1.0, 100.0], [0.1, 10.0], (500, 2))
    s = uqcore.load_surrogate("quadratic")
    idx = s.suggest(X, y, C, n=3)
    assert idx.dtype == np.int64 and len(set(idx.tolist())) == 3
    Z, ZX = (C - C.mean(0)) / C.std(0), (X - C.mean(0)) / C.std(0)
    dmin = np.sqrt(((Z[:, None, :] - ZX[None]) ** 2).sum(-1)).min(1)
    assert idx[0] == np.argmax(dmin)  # the first pick is the farthest candidate
    assert s.predict(X) == pytest.approx(y, abs=1e-9)  # suggest leaves it fitted on (X, y)


@pytest.mark.parametrize("n", [0, -1, 1.5, True])
def test_bad_batch(n):
    with pytest.raises(UQInputError, match=r"^design\.batch: "):
        uqcore.load_surrogate("quadratic").suggest(X_GAP, X_GAP[:, 0], candidates(1), n=n)


def test_one_dimensional_two_region_bisects_the_gap_mass():
    model = uqcore.load_model("subcritical-onset")
    C = candidates(1)
    s = uqcore.load_surrogate("two-region-quadratic")
    inside = np.sort(C[(C[:, 0] > 1.0) & (C[:, 0] < 1.14), 0])  # nearest region-1 / -2 points
    (k,) = s.suggest(X_GAP, run_model(model, X_GAP), C, n=1)
    assert C[k, 0] == inside[len(inside) // 2]  # the median of the gap's probability
    idx = s.suggest(X_GAP, run_model(model, X_GAP), C, n=3)
    np.testing.assert_array_equal(C[idx, 0], inside[(np.arange(1, 4) * len(inside)) // 4])


def test_too_few_runs_to_fit_still_bisect_in_one_dimension():
    model = uqcore.load_model("subcritical-onset")
    X = np.array([0.9, 1.0, 1.2, 1.3])[:, None]  # 4 runs, 6 coefficients
    C = candidates(1)
    (k,) = uqcore.load_surrogate("two-region-quadratic").suggest(X, run_model(model, X), C)
    inside = np.sort(C[(C[:, 0] > 1.0) & (C[:, 0] < 1.2), 0])
    assert C[k, 0] == inside[len(inside) // 2]


def test_short_region_is_filled_before_a_narrow_gap():
    model = uqcore.load_model("subcritical-onset")
    X = np.array([0.75, 0.85, 0.9, 0.95, 1.0, 1.04, 1.06, 1.3])[:, None]  # 2 in region 2
    C = candidates(1)
    s = uqcore.load_surrogate("two-region-quadratic")
    idx = s.suggest(X, run_model(model, X), C, n=2)
    assert np.all(s.region_of(C[idx]) == 2)


def _lhs(d, n, seed):
    return 1 + 0.1 * stats.norm.ppf(qmc.LatinHypercube(d=d, seed=seed).random(n))


@pytest.mark.parametrize(
    ("surrogate", "params", "factor"),
    [("two-region-quadratic", {}, 0.6), ("gp", {"n_restarts_optimizer": 0}, 0.75)],
)
def test_sequential_design_beats_a_fixed_one_at_the_papers_budget(surrogate, params, factor):
    model = uqcore.load_model("subcritical-onset")
    random = [RandomParameter("x1", "normal", {"mean": 1.0, "std": 0.1})]
    levels = (0.5, 1.25)
    exact = np.array([model.exceedance(L, random) for L in levels])
    C = candidates(1, 20000)
    err = {"fixed": [], "adaptive": []}
    for seed in range(5):
        s = uqcore.load_surrogate(surrogate, **params)
        X = _lhs(1, 8, seed)
        s.fit(X, run_model(model, X))
        err["fixed"].append(np.abs([np.mean(s.predict(C) > L) for L in levels] - exact))
        X = _lhs(1, 6, seed)
        y = run_model(model, X)
        while len(y) < 8:
            idx = s.suggest(X, y, C, levels=levels)
            X, y = np.vstack([X, C[idx]]), np.concatenate([y, run_model(model, C[idx])])
        s.fit(X, y)
        err["adaptive"].append(np.abs([np.mean(s.predict(C) > L) for L in levels] - exact))
    fixed, adaptive = np.mean(err["fixed"]), np.mean(err["adaptive"])
    assert adaptive < factor * fixed, (adaptive, fixed)


def test_gp_picks_the_least_u_candidate():
    model = uqcore.load_model("supercritical-onset")
    X = _lhs(1, 6, 3)
    y = run_model(model, X)
    C = candidates(1, 2000)
    gp = uqcore.load_surrogate("gp")
    idx = gp.suggest(X, y, C, n=3, levels=[0.5, 1.0])
    mu, sd = gp.predict(C, return_std=True)
    u = np.minimum(np.abs(mu - 0.5), np.abs(mu - 1.0)) / sd
    assert idx[0] == np.argmin(u)
    assert len(set(idx.tolist())) == 3
    (k,) = gp.suggest(X, y, C)  # no levels: the largest posterior std
    assert k == np.argmax(gp.predict(C, return_std=True)[1])


def test_two_dimensional_suggestions_are_the_most_disputedcandidates():
    model = uqcore.load_model("curved-boundary")
    X = _lhs(2, 15, 0)
    C = candidates(2)
    s = uqcore.load_surrogate("change-surface", boundary="classifier")
    y = run_model(model, X)
    idx = s.suggest(X, y, C, n=4)
    lo, hi = s._gap(X, y)
    score = s._signed_score(C)
    doubt = s._boundary_doubt(X, y, C, (score > lo) & (score < hi))
    assert 0 < doubt.mean() < 0.5  # a committee of bootstrap classifiers disagrees somewhere
    assert np.all(doubt[idx] >= 0.5 * doubt.max())
    assert len(set(idx.tolist())) == 4
    truth = model.margin(C) > 0
    assert np.mean(truth[doubt > 0] != (s.region_of(C[doubt > 0]) == 2)) > np.mean(
        truth[doubt == 0] != (s.region_of(C[doubt == 0]) == 2)
    )  # the disputed candidates are where the fitted boundary errs


def test_change_line_suggestions_lie_in_the_middle_of_its_gap():
    model = uqcore.load_model("curved-boundary")
    X = _lhs(2, 20, 0)  # 13 and 7 runs: both regions can fit a quadratic
    y = run_model(model, X)
    C = candidates(2)
    s = uqcore.load_surrogate("two-region-quadratic")
    idx = s.suggest(X, y, C, n=3)
    assert min((y <= s.threshold_).sum(), (y > s.threshold_).sum()) > 6
    lo, hi = s._gap(X, y)
    score = s._signed_score(C)
    inside = score[(score > lo) & (score < hi)]
    q1, q3 = np.quantile(inside, [0.25, 0.75])
    assert np.all((score[idx] >= q1) & (score[idx] <= q3))
    assert len(set(idx.tolist())) == 3


def test_boundary_doubt_that_moves_no_exceedance_is_not_bisected():
    # a branch that grows from zero: in the gap (1.0, 1.14) both regional fits lie below
    # the level 0.8, so where the boundary falls there cannot change P(y > 0.8)
    model = uqcore.load_model("supercritical-onset", onset="saturating")
    C = candidates(1)
    s = uqcore.load_surrogate("two-region-quadratic")
    y = run_model(model, X_GAP)
    (k,) = s.suggest(X_GAP, y, C, n=1, levels=[0.8])
    lo, hi = s._gap(X_GAP, y)
    assert not lo < s._signed_score(C[k : k + 1])[0] < hi
    assert abs(s.predict(C[k : k + 1])[0] - 0.8) < 0.1  # at the level crossing instead
    (k,) = s.suggest(X_GAP, y, C, n=1, levels=[0.3])  # 0.3 is crossed in the gap: bisect
    assert lo < s._signed_score(C[k : k + 1])[0] < hi


def test_adaptive_initial_size_rule():
    """One quadratic's coefficients (at least 4), at most half the budget."""
    from uq_surrogates.regions import adaptive_initial_size

    assert [adaptive_initial_size(d, b) for d, b in ((1, 8), (2, 15), (4, 40))] == [4, 6, 15]
    assert adaptive_initial_size(2, 8) == 4  # half the budget caps it
    assert adaptive_initial_size(3, 100) == 10
    with pytest.raises(UQInputError, match=r"^design\.size: "):
        adaptive_initial_size(0, 8)
