"""The paper's two-region RSM: change point (8 points), change line (15 points)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from uq_surrogates.regions import OneRegionWarning, default_threshold
from uq_surrogates.two_region import TwoRegionQuadratic

import uqcore
from uqcore.errors import UQInputError

H_MEAN, E_MEAN = 1.6e-3, 3.3e9


def test_recovers_change_point_from_8_points(design_1d, piecewise_1d):
    c, thr = 1.53e-3, 0.02
    model = TwoRegionQuadratic(threshold=thr).fit(design_1d, piecewise_1d(design_1d, c, thr))
    assert model.change_point_ == pytest.approx(c, rel=1e-12)
    assert model.side_ == -1  # region 2 (post-bifurcation) at thinner plates
    assert model.n_misclassified_ == 0


def test_reproduces_piecewise_quadratic_to_round_off(design_1d, piecewise_1d):
    c, thr = 1.53e-3, 0.02
    model = TwoRegionQuadratic(threshold=thr).fit(design_1d, piecewise_1d(design_1d, c, thr))
    x = np.linspace(design_1d.min(), design_1d.max(), 100_001)[:, None]
    np.testing.assert_allclose(model.predict(x), piecewise_1d(x, c, thr), rtol=0, atol=1e-12)


def test_one_region_fit_has_large_error_at_the_jump(design_1d, piecewise_1d):
    c, thr = 1.53e-3, 0.02
    y = piecewise_1d(design_1d, c, thr)
    one = uqcore.load_surrogate("quadratic").fit(design_1d, y)
    two = uqcore.load_surrogate("two-region-quadratic", threshold=thr).fit(design_1d, y)
    assert one.cross_validation_error(design_1d, y)["rmse"] > 0.1
    assert (
        two.cross_validation_error(design_1d, y)["rmse"]
        < one.cross_validation_error(design_1d, y)["rmse"]
    )


def test_recovers_hyperbolic_change_line_from_15_points(design_2d, piecewise_2d, mc_2d):
    a2, thr = 0.96, 0.01
    model = TwoRegionQuadratic(threshold=thr).fit(design_2d, piecewise_2d(design_2d, a2, thr))
    assert model.a_**2 == pytest.approx(a2, rel=1e-12)
    np.testing.assert_allclose(model.reference_, [H_MEAN, E_MEAN], rtol=1e-12)
    p = mc_2d[:, 0] / H_MEAN * mc_2d[:, 1] / E_MEAN
    away = np.abs(p - a2) > 1e-9
    np.testing.assert_allclose(
        model.predict(mc_2d[away]), piecewise_2d(mc_2d[away], a2, thr), rtol=0, atol=1e-12
    )
    stats = model.regime_statistics(mc_2d)
    assert stats["probability_region2"] == pytest.approx(np.mean(p < a2), abs=1e-12)
    y2 = piecewise_2d(mc_2d[p < a2], a2, thr)
    assert stats["regions"]["region2"]["mean"] == pytest.approx(y2.mean(), rel=1e-9)
    assert stats["regions"]["region2"]["std"] == pytest.approx(y2.std(ddof=1), rel=1e-9)
    assert stats["boundary"]["kind"] == "change-line"
    json.dumps(stats)


def test_save_load_round_trip_is_identical(tmp_path, design_2d, piecewise_2d, mc_2d):
    y = piecewise_2d(design_2d, 0.96, 0.01)
    model = TwoRegionQuadratic(threshold=0.01).fit(design_2d, y)
    model.save(tmp_path / "m.json")
    loaded = uqcore.Surrogate.load(tmp_path / "m.json")
    assert isinstance(loaded, TwoRegionQuadratic)
    np.testing.assert_array_equal(loaded.predict(mc_2d), model.predict(mc_2d))
    assert loaded.regime_statistics(mc_2d) == model.regime_statistics(mc_2d)


def test_default_threshold_is_small_fraction_of_range(design_1d, piecewise_1d):
    y = piecewise_1d(design_1d, 1.53e-3, 0.02)
    model = TwoRegionQuadratic().fit(design_1d, y)
    assert model.threshold_ == default_threshold(y, 0.05)
    assert model.threshold_ == pytest.approx(y.min() + 0.05 * (y.max() - y.min()))
    assert model.n_misclassified_ == 0


def test_all_points_in_one_region_warns_and_fits_one_region(design_1d):
    y = (design_1d[:, 0] / H_MEAN) ** 2
    with pytest.warns(OneRegionWarning, match="region 2"):
        model = TwoRegionQuadratic(threshold=-1.0).fit(design_1d, y)
    assert model.single_region_ == 2
    np.testing.assert_allclose(model.predict(design_1d), y, rtol=1e-12)
    assert model.regime_statistics(design_1d)["probability_region2"] == 1.0


def test_region_2_anchor_option(design_1d):
    """A supercritical branch that grows from the threshold: anchoring region 2 too."""
    c, thr = 1.53e-3, 0.0
    s = design_1d[:, 0] / H_MEAN - c / H_MEAN
    y = np.where(s > 0, thr - 0.5 * s, thr - 4.0 * s - 2.0 * s**2)
    model = TwoRegionQuadratic(threshold=thr, anchor_region2=True).fit(design_1d, y)
    assert model.change_point_ == pytest.approx(c, rel=1e-10)


def test_too_few_points_names_both_numbers():
    X = np.linspace(1, 2, 5)[:, None]
    with pytest.raises(UQInputError, match="6 coefficients but only 5 training points"):
        TwoRegionQuadratic().fit(X, X[:, 0])


def test_three_inputs_point_to_change_surface():
    X = np.random.default_rng(0).uniform(1, 2, (30, 3))
    with pytest.raises(UQInputError, match="change-surface"):
        TwoRegionQuadratic().fit(X, X.sum(axis=1))


def test_change_line_needs_positive_inputs():
    X = np.random.default_rng(0).normal(0, 1, (20, 2))
    with pytest.raises(UQInputError, match="positive"):
        TwoRegionQuadratic().fit(X, X.sum(axis=1))


def test_uninformative_anchor_gives_maximum_margin(design_1d):
    """Two region-1 points plus the anchor fix a quadratic exactly for any change point:
    the criterion is flat, so the boundary goes to the middle of the gap."""
    x = design_1d[:, 0]
    y = np.where(x > x[5], 0.0, 1.0 + (x[5] - x) / x[5])  # region 1: the two thickest
    model = TwoRegionQuadratic(threshold=0.01).fit(design_1d, y)
    assert model.change_point_ == pytest.approx(0.5 * (x[5] + x[6]), rel=1e-12)
    # the change surface in 1-D does the same in log coordinates (repeated anchors)
    cs = uqcore.load_surrogate("change-surface", threshold=0.01).fit(design_1d, y)
    assert cs.boundary_info()["level"] * cs.reference_[0] == pytest.approx(
        np.sqrt(x[5] * x[6]), rel=1e-12
    )


def _onset_design(onset, n=10):
    model = uqcore.load_model("supercritical-onset", onset=onset)
    X = np.linspace(0.8, 1.3, n)[:, None]
    return model, X, model.evaluate({"x1": X[:, 0]})["y"]


def test_region2_square_model_is_exact_on_a_square_root_branch():
    model, X, y = _onset_design("sqrt")
    X_new = np.linspace(1.1, 1.3, 7)[:, None]  # region 2, away from the gap
    truth = model.evaluate({"x1": X_new[:, 0]})["y"]
    plain = uqcore.load_surrogate("two-region-quadratic").fit(X, y)
    square = uqcore.load_surrogate("two-region-quadratic", region2_model="square").fit(X, y)
    assert not plain.region2_squared_ and square.region2_squared_
    assert np.abs(square.predict(X_new) - truth).max() < 1e-9
    assert np.abs(plain.predict(X_new) - truth).max() > 1e-2


def test_region2_auto_picks_by_leave_one_out_error():
    _, X, y = _onset_design("sqrt")
    assert (
        uqcore.load_surrogate("two-region-quadratic", region2_model="auto")
        .fit(X, y)
        .region2_squared_
    )
    # a branch that is a quadratic in x: y|y| is not, and auto keeps the quadratic
    y_quad = np.where(X[:, 0] > 1.05, 1.0 + 8 * (X[:, 0] - 1.05) - 20 * (X[:, 0] - 1.05) ** 2, 0)
    s = uqcore.load_surrogate("two-region-quadratic", region2_model="auto").fit(X, y_quad)
    assert not s.region2_squared_
    # too few region-2 runs to leave one out: the paper's quadratic
    X3, y3 = X[:8], y[:8]
    assert (y3 > 0).sum() == 3
    s = uqcore.load_surrogate("two-region-quadratic", region2_model="auto").fit(X3, y3)
    assert not s.region2_squared_


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
def test_region2_auto_chooses_among_quadratic_square_and_gp(surrogate):
    """Each of the three wins where it is the right shape: a quadratic branch, a square-root
    onset (a line in y|y|) and a branch that levels off and climbs again (neither)."""
    from uq_surrogates.gp import GaussianProcess

    X = np.linspace(0.8, 1.3, 14)[:, None]
    x = X[:, 0]
    branches = {
        "quadratic": np.where(x > 1.0, 1.0 + 8 * (x - 1.0) - 20 * (x - 1.0) ** 2, 0.0),
        "square": np.where(x > 1.0, np.sqrt(np.maximum(x - 1.0, 0.0)) * 4.0, 0.0),
        "gp": np.where(x > 1.0, 1.0 + np.tanh((x - 1.15) / 0.03) + 4.0 * (x - 1.0), 0.0),
    }
    for expected, y in branches.items():
        s = uqcore.load_surrogate(surrogate, region2_model="auto").fit(X, y)
        region2 = s.models_[1]
        got = (
            "gp"
            if isinstance(region2, GaussianProcess)
            else ("square" if region2.squared else "quadratic")
        )
        assert got == expected
        if surrogate == "two-region-quadratic":
            assert s.region2_choice_ == expected
    # the bending branch: the Gaussian process chosen predicts it far better than either
    # polynomial between the runs
    x_new = np.linspace(1.05, 1.28, 24)[:, None]
    truth = 1.0 + np.tanh((x_new[:, 0] - 1.15) / 0.03) + 4.0 * (x_new[:, 0] - 1.0)
    y = branches["gp"]
    err = {
        m: np.abs(
            uqcore.load_surrogate(surrogate, region2_model=m).fit(X, y).predict(x_new) - truth
        ).max()
        for m in ("auto", "quadratic", "square")
    }
    assert err["auto"] < 0.5 * min(err["quadratic"], err["square"])


def test_region2_model_round_trips_and_is_validated():
    _, X, y = _onset_design("saturating")
    s = uqcore.load_surrogate("two-region-quadratic", region2_model="auto").fit(X, y)
    again = type(s).from_dict(s.to_dict())
    np.testing.assert_array_equal(again.predict(X), s.predict(X))
    with pytest.raises(UQInputError, match=r"^surrogate\.region2_model: "):
        uqcore.load_surrogate("two-region-quadratic", region2_model="cubic").fit(X, y)


def test_region2_gp_leave_one_out_closed_form_and_refit():
    """'auto''s GP leave-one-out: closed form (full-fit hyperparameters) near the refit's
    on a smooth branch, a repeated point predicted by its twin, the method validated."""
    from uq_surrogates.regions import region2_choice, region2_gp_loo

    x = np.linspace(1.0, 1.3, 9)
    y = 1.0 + np.tanh((x - 1.15) / 0.05) + 4.0 * (x - 1.0)
    X = np.vstack([x[:, None], [[x[4]]]])  # the middle point twice (an anchor, say)
    y = np.append(y, y[4])
    closed = region2_gp_loo(X, y, "closed-form")
    refit = region2_gp_loo(X, y, "refit")
    assert closed[4] == pytest.approx(y[4], abs=1e-6)  # its twin stays in the fold
    assert closed[-1] == pytest.approx(y[4], abs=1e-6)
    inner = np.arange(1, 8)
    assert np.abs(closed - y)[inner].max() > 1e-3  # a genuine leave-one-out
    scale = np.ptp(y)
    assert np.abs(closed - refit)[inner].max() < 0.1 * scale
    assert region2_choice("auto", 2, X, y, np.ones(len(y)), "closed-form") == "gp"
    with pytest.raises(UQInputError, match=r"^gp_loo: "):
        region2_gp_loo(X, y, "exact")


@pytest.mark.parametrize("surrogate", ["two-region-quadratic", "change-surface"])
def test_region2_loo_is_validated(surrogate):
    _, X, y = _onset_design("saturating")
    with pytest.raises(UQInputError, match=r"^surrogate\.region2_loo: "):
        uqcore.load_surrogate(surrogate, region2_model="auto", region2_loo="exact").fit(X, y)
