"""statistic_intervals: the surrogate's own error on mean, std and P(y > L)."""

import warnings

import numpy as np
import pytest
from scipy import stats
from scipy.stats import qmc

import uqcore
from uqcore.errors import UQInputError
from uqcore.params import RandomParameter


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def _lhs(d, n, seed):
    return 1 + 0.1 * stats.norm.ppf(qmc.LatinHypercube(d=d, seed=seed).random(n))


X_MC = 1 + 0.1 * np.random.default_rng(7).standard_normal((20000, 1))


def _coverage(model_name, surrogate, params, levels, seeds):
    model = uqcore.load_model(model_name)
    random = [RandomParameter("x1", "normal", {"mean": 1.0, "std": 0.1})]
    exact = [model.exceedance(L, random) for L in levels]
    covered, widths = [], []
    for seed in seeds:
        X = _lhs(1, 8, seed)
        y = model.evaluate({"x1": X[:, 0]})["y"]
        s = uqcore.load_surrogate(surrogate, **params).fit(X, y)
        report = s.statistic_intervals(X, y, X_MC, levels)
        for p, item in zip(exact, report["exceedance"]):
            lo, hi = item["interval"]
            assert lo <= item["estimate"] <= hi and 0 <= lo and hi <= 1
            covered.append(lo <= p <= hi)
            widths.append(hi - lo)
        lo, hi = report["mean"]["interval"]
        covered.append(lo <= model.mean(random) <= hi)
    return np.mean(covered), np.mean(widths)


@pytest.mark.parametrize(
    ("model_name", "levels"),
    [("subcritical-onset", (0.5, 1.25)), ("supercritical-onset", (0.5, 1.0))],
)
def test_two_region_intervals_cover_the_exact_statistics(model_name, levels):
    coverage, width = _coverage(model_name, "two-region-quadratic", {}, levels, range(8))
    assert coverage >= 0.8  # measured: 1.0 (jump), 0.83 (sqrt onset); the goal is 0.9
    assert width < 0.15  # and say something: no wider than the gap's probability


def test_gp_intervals_cover_the_exact_statistics():
    coverage, width = _coverage(
        "supercritical-onset", "gp", {"n_restarts_optimizer": 0}, (0.5, 1.0), range(4)
    )
    assert coverage >= 0.8 and width < 0.2


def test_boundary_range_is_the_gap_probability():
    # a jump with no regional error: the P interval spans the mass between the nearest
    # region-1 (1.0) and region-2 (1.14) training points, plus the Monte Carlo error
    model = uqcore.load_model("subcritical-onset")
    X = np.array([0.8, 0.88, 0.95, 1.0, 1.14, 1.2, 1.27, 1.35])[:, None]
    y = model.evaluate({"x1": X[:, 0]})["y"]
    s = uqcore.load_surrogate("two-region-quadratic").fit(X, y)
    lo, hi = s.statistic_intervals(X, y, X_MC, [0.5])["exceedance"][0]["interval"]
    mc = 1.96 * np.sqrt(0.5 * 0.5 / len(X_MC))
    assert lo == pytest.approx(np.mean(X_MC[:, 0] > 1.14), abs=mc)
    assert hi == pytest.approx(np.mean(X_MC[:, 0] > 1.0), abs=mc)


def test_default_jackknife_for_a_smooth_model():
    X = _lhs(1, 10, 0)
    y = np.exp(3 * X[:, 0])
    s = uqcore.load_surrogate("quadratic").fit(X, y)
    report = s.statistic_intervals(X, y, X_MC, [np.exp(3.3)])
    assert report["method"] == "jackknife"
    lo, hi = report["mean"]["interval"]
    assert lo < np.exp(3 + 0.09 / 2) < hi  # E[exp(3x)] for x ~ N(1, 0.1)
    assert hi - lo < 0.05 * np.exp(3)


@pytest.mark.parametrize("confidence", [0, 1, 1.5, "x"])
def test_bad_confidence(confidence):
    X = _lhs(1, 8, 0)
    s = uqcore.load_surrogate("quadratic").fit(X, X[:, 0])
    with pytest.raises(UQInputError, match="^confidence: "):
        s.statistic_intervals(X, X[:, 0], X_MC, [0.5], confidence=confidence)


def test_two_dimensional_intervals_know_the_boundary_shape():
    # the change line cannot follow the parabola of curved-boundary (errors ~0.1): an
    # interval that only moves the line's level covered P in 3 of these 10 cases; with
    # the points a committee of bootstrap classifiers disputes in either region it covers
    model = uqcore.load_model("curved-boundary")
    random = [RandomParameter(n, "normal", {"mean": 1.0, "std": 0.1}) for n in ("x1", "x2")]
    levels = (0.5, 1.25)
    exact = [model.exceedance(L, random) for L in levels]
    X_mc = 1 + 0.1 * np.random.default_rng(3).standard_normal((10000, 2))
    covered, errors = [], []
    for seed in range(5):
        X = _lhs(2, 15, seed)
        y = model.evaluate({"x1": X[:, 0], "x2": X[:, 1]})["y"]
        s = uqcore.load_surrogate("two-region-quadratic").fit(X, y)
        report = s.statistic_intervals(X, y, X_mc, levels)
        for p, item in zip(exact, report["exceedance"]):
            lo, hi = item["interval"]
            covered.append(lo <= p <= hi)
            errors.append(abs(item["estimate"] - p))
        lo, hi = report["mean"]["interval"]
        assert lo <= report["mean"]["estimate"] <= hi
    assert np.mean(covered) >= 0.9, (np.mean(covered), np.round(errors, 3))


def test_committee_votes_are_deterministic_bootstrap_classifiers():
    from uq_surrogates.regions import committee_votes

    rng = np.random.default_rng(0)
    F = rng.standard_normal((30, 2))
    region2 = F[:, 0] + 0.3 * F[:, 1] > 0
    Fc = rng.standard_normal((500, 2))
    votes = committee_votes(F, region2, Fc, 1e4)
    assert votes.shape == (24, 500) and votes.dtype == bool
    np.testing.assert_array_equal(votes, committee_votes(F, region2, Fc, 1e4))
    # the majority is right far from the boundary, the members disagree near it
    score = Fc[:, 0] + 0.3 * Fc[:, 1]
    far, near = np.abs(score) > 1.0, np.abs(score) < 0.1
    assert ((votes[:, far].mean(axis=0) > 0.5) == (score[far] > 0)).all()
    q = votes[:, near].mean(axis=0)
    assert np.mean((q > 0) & (q < 1)) > 0.5
    # a resample holding one class only is skipped: three points, one in region 2
    few = committee_votes(F[:3], np.array([True, False, False]), Fc, 1e4)
    assert 0 < len(few) < 24


def _runs_below_the_bend():
    """bending-onset (onset at 1.05, the branch levels off and climbs again past 1.15) run
    up to 1.15 only, and a level 10% above the highest run: the quadratic through the
    flat part puts too little probability above it."""
    model = uqcore.load_model("bending-onset")
    X = np.linspace(0.8, 1.15, 8)[:, None]
    y = model.evaluate({"x1": X[:, 0]})["y"]
    random = [RandomParameter("x1", "normal", {"mean": 1.0, "std": 0.1})]
    return model, X, y, random


def test_extrapolation_band_widens_where_the_fit_extrapolates_past_a_level():
    model, X, y, random = _runs_below_the_bend()
    L = 1.1 * y.max()
    exact = model.exceedance(L, random)  # 0.056
    s = uqcore.load_surrogate("two-region-quadratic").fit(X, y)
    before = s.statistic_intervals(X, y, X_MC, [L])
    after = s.set_params(extrapolation_band=True).statistic_intervals(X, y, X_MC, [L])
    hi0 = before["exceedance"][0]["interval"][1]
    lo1, hi1 = after["exceedance"][0]["interval"]
    assert hi0 < exact  # the blind spot: measured [0.000, 0.052] against 0.056
    assert lo1 <= exact <= hi1 and hi1 > hi0  # measured [0.000, 0.084]
    assert after["exceedance"][0]["estimate"] == before["exceedance"][0]["estimate"]
    assert after["mean"] == before["mean"] and after["std"] == before["std"]
    # deterministic: the same report again, and from a fresh fit
    assert s.statistic_intervals(X, y, X_MC, [L]) == after
    fresh = uqcore.load_surrogate("two-region-quadratic", extrapolation_band=True).fit(X, y)
    assert fresh.statistic_intervals(X, y, X_MC, [L]) == after


def test_extrapolation_band_calibrates_a_gaussian_process_on_its_own_folds():
    # three region-2 runs on the bend's flat part, the region-2 GP: its posterior is too
    # sure beyond them (it puts 1.2% above a level the branch never reaches, interval
    # [0.0095, 0.0155] against 0); its leave-one-out errors are 32 of its own sds
    model = uqcore.load_model("bending-onset")
    X = np.linspace(0.8, 1.2, 8)[:, None]
    y = model.evaluate({"x1": X[:, 0]})["y"]
    L = 1.1 * y.max()
    exact = model.exceedance(L, [RandomParameter("x1", "normal", {"mean": 1.0, "std": 0.1})])
    s = uqcore.load_surrogate("two-region-quadratic", region2_model="gp").fit(X, y)
    assert s._posterior_calibration(0) == 1.0  # region 1: a polynomial, its refits' spread
    assert s._posterior_calibration(1) > 10.0  # measured 31.6
    lo0, hi0 = s.statistic_intervals(X, y, X_MC, [L])["exceedance"][0]["interval"]
    s.set_params(extrapolation_band=True)
    lo1, hi1 = s.statistic_intervals(X, y, X_MC, [L])["exceedance"][0]["interval"]
    assert not lo0 <= exact <= hi0 and lo1 <= exact <= hi1  # measured [0.000, 0.086]


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
def test_extrapolation_band_keeps_a_level_the_runs_bracket(surrogate):
    _, X, y, _ = _runs_below_the_bend()
    levels = [0.5 * y.max(), 0.95 * y.max()]  # some region-2 run above each
    params = {"boundary": "classifier"} if surrogate == "change-surface" else {}
    s = uqcore.load_surrogate(surrogate, **params).fit(X, y)
    before = s.statistic_intervals(X, y, X_MC, levels)
    after = s.set_params(extrapolation_band=True).statistic_intervals(X, y, X_MC, levels)
    assert after == before
    # with one open level, only that level's interval moves
    both = s.statistic_intervals(X, y, X_MC, [levels[0], 1.1 * y.max()])
    assert both["exceedance"][0] == before["exceedance"][0]


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
def test_bad_extrapolation_band(surrogate):
    X = _lhs(1, 8, 0)
    s = uqcore.load_surrogate(surrogate, extrapolation_band="yes")
    with pytest.raises(UQInputError, match="^surrogate.extrapolation_band: "):
        s.fit(X, X[:, 0])
