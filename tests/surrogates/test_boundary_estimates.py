"""boundary_estimate: the paper's anchored step 6, the gap midpoint, region-2 extrapolation."""

import warnings

import numpy as np
import pytest

import uqcore
from uqcore.errors import UQInputError

# the nearest region-1 / region-2 training points are 1.0 and 1.14; the onset is at 1.05
X_GAP = np.array([0.8, 0.88, 0.95, 1.0, 1.14, 1.2, 1.27, 1.35])[:, None]


def _fit(model_name, surrogate, **params):
    model = uqcore.load_model(model_name)
    y = model.evaluate({"x1": X_GAP[:, 0]})["y"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fitted = uqcore.load_surrogate(surrogate, **params).fit(X_GAP, y)
    return model, fitted


def _change_point(s):
    if hasattr(s, "change_point_"):
        return s.change_point_
    return s.level_value_ * s.reference_[0]  # the 1-D power law x / reference = level


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
def test_extrapolation_finds_a_supercritical_onset(surrogate):
    model, s = _fit("supercritical-onset", surrogate, boundary_estimate="extrapolate")
    # where sqrt(10 (x - 1.05)) reaches the threshold, from the region-2 branch alone
    exact = 1.0 + (model.margin_at(s.threshold_) + 0.5) / 10.0
    assert _change_point(s) == pytest.approx(exact, abs=1e-6)
    _, anchored = _fit("supercritical-onset", surrogate)
    assert abs(_change_point(anchored) - exact) > 0.08  # the paper's region-2-end bias


def test_midpoint_is_the_middle_of_the_gap():
    _, s = _fit("subcritical-onset", "two-region-quadratic", boundary_estimate="midpoint")
    assert s.change_point_ == pytest.approx(1.07, abs=1e-12)
    _, anchored = _fit("subcritical-onset", "two-region-quadratic")
    assert anchored.change_point_ == pytest.approx(1.14, abs=1e-6)
    assert anchored.get_params()["boundary_estimate"] == "anchored"  # the paper's default


def test_extrapolating_a_jump_ends_at_the_region1_side():
    _, s = _fit("subcritical-onset", "two-region-quadratic", boundary_estimate="extrapolate")
    assert s.change_point_ == pytest.approx(1.0, abs=1e-6)


def test_two_dimensional_midpoint_beats_anchored_on_the_curved_boundary():
    model = uqcore.load_model("curved-boundary")
    rng = np.random.default_rng(3)
    X = 1 + 0.1 * rng.standard_normal((15, 2))
    y = model.evaluate({"x1": X[:, 0], "x2": X[:, 1]})["y"]
    X_mc = 1 + 0.1 * rng.standard_normal((20000, 2))
    true = model.margin(X_mc) > 0
    correct = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for estimate in ("anchored", "midpoint"):
            s = uqcore.load_surrogate(
                "change-surface", boundary="classifier", boundary_estimate=estimate
            ).fit(X, y)
            correct[estimate] = np.mean((s.region_of(X_mc) == 2) == true)
    assert correct["midpoint"] > correct["anchored"] > 0.8


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
def test_unknown_boundary_estimate(surrogate):
    with pytest.raises(UQInputError, match=r"^surrogate\.boundary_estimate: .*use one of"):
        _fit("subcritical-onset", surrogate, boundary_estimate="middle")
    with pytest.raises(UQInputError, match=r"did you mean 'midpoint'\?"):  # a typo
        _fit("subcritical-onset", surrogate, boundary_estimate="midpont")


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
def test_json_round_trip_keeps_the_estimate(surrogate, tmp_path):
    _, s = _fit("supercritical-onset", surrogate, boundary_estimate="extrapolate")
    s.save(tmp_path / "s.json")
    loaded = uqcore.Surrogate.load(tmp_path / "s.json")
    assert loaded.get_params()["boundary_estimate"] == "extrapolate"
    grid = np.linspace(0.8, 1.3, 11)[:, None]
    np.testing.assert_array_equal(loaded.predict(grid), s.predict(grid))


def test_branch_boundary_locates_a_curved_4d_supercritical_onset(tmp_path):
    """boundary-4d (y = sqrt(m), m quadratic): the region-2 branch squared is exact, so
    its level set is the boundary; the fixed-direction hyperplane misclassifies several
    times more probability. A jump's extrapolated branch does not separate the runs and
    the option leaves its boundary alone."""
    from scipy.stats import norm, qmc

    model = uqcore.load_model("boundary-4d")
    X = 1.0 + 0.1 * norm.ppf(qmc.LatinHypercube(d=4, seed=3).random(60))
    y = model.evaluate({f"x{i + 1}": X[:, i] for i in range(4)})["y"]
    assert (y > 0.05).sum() >= 16  # region 2 determines a 4-D quadratic in y|y|
    X_mc = 1.0 + 0.1 * np.random.default_rng(0).standard_normal((20000, 4))
    true2 = model.margin(X_mc) > 0
    params = {"boundary_estimate": "extrapolate", "region2_model": "square"}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = uqcore.load_surrogate("change-surface", **params).fit(X, y)
        branch = uqcore.load_surrogate("change-surface", branch_boundary=True, **params)
        branch.fit(X, y)
    wrong_plain = np.mean((plain.region_of(X_mc) == 2) != true2)
    wrong_branch = np.mean((branch.region_of(X_mc) == 2) != true2)
    assert branch.boundary_info()["kind"] == "branch"
    assert wrong_branch < 0.01 < 0.05 < wrong_plain
    exact = model.exceedance(0.5, [_normal(n) for n in model.input_names()])
    assert abs(np.mean(branch.predict(X_mc) > 0.5) - exact) < 0.01
    branch.save(tmp_path / "cs.json")
    again = uqcore.Surrogate.load(tmp_path / "cs.json")
    np.testing.assert_array_equal(again.predict(X_mc[:500]), branch.predict(X_mc[:500]))
    # a jump: the branch, extrapolated, stays above the threshold past the boundary
    jump = uqcore.load_model("boundary-4d", onset="jump")
    yj = jump.evaluate({f"x{i + 1}": X[:, i] for i in range(4)})["y"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sj = uqcore.load_surrogate("change-surface", branch_boundary=True, **params).fit(X, yj)
    assert sj.boundary_info()["kind"] == "power-law"
    with pytest.raises(UQInputError, match=r"^surrogate\.branch_boundary: "):
        uqcore.load_surrogate("change-surface", branch_boundary="yes").fit(X, y)


def _normal(name):
    from uqcore.params import RandomParameter

    return RandomParameter(name, "normal", {"mean": 1.0, "std": 0.1})


def test_undisputed_fill_pool_sends_the_fill_runs_into_region_2_in_4d():
    """boundary-4d from 30 LHS runs (7-9 in region 2, short of a 4-D quadratic's 15):
    ``fill_below = 1`` fills region 2 first, but where the power-law boundary is wrong
    the predicted pool loses most fill runs to region 1 (2 of 8 in region 2 here);
    ``fill_pool = "undisputed"`` (no committee member disputes the region) loses at
    most one of the eight."""
    from scipy.stats import norm, qmc

    model = uqcore.load_model("boundary-4d")

    def run(x):
        return model.evaluate({f"x{k + 1}": x[:, k] for k in range(4)})["y"]

    C = 1.0 + 0.1 * np.random.default_rng(7).standard_normal((2000, 4))
    landed = {}
    for pool in ("predicted", "undisputed"):
        landed[pool] = 0
        for seed in (0, 3):
            X = 1.0 + 0.1 * norm.ppf(qmc.LatinHypercube(d=4, seed=seed).random(30))
            y = run(X)
            s = uqcore.load_surrogate(
                "change-surface", boundary_estimate="extrapolate", fill_below=1.0, fill_pool=pool
            )
            for _ in range(4):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    x_new = C[s.suggest(X, y, C, 1)]
                landed[pool] += int((model.margin(x_new) > 0).sum())
                X, y = np.vstack([X, x_new]), np.concatenate([y, run(x_new)])
    assert landed["undisputed"] >= 7 and landed["predicted"] <= 4
    with pytest.raises(UQInputError, match=r"^surrogate\.fill_pool: "):
        uqcore.load_surrogate("change-surface", fill_pool="sure").check_params()
