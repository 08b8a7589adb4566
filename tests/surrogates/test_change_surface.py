"""n-D change surface: reproduces the paper's hyperbola, works in 3-D, any regional model."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.stats import qmc
from uq_surrogates.change_surface import ChangeSurface, bisect_level
from uq_surrogates.regions import OneRegionWarning

import uqcore
from uqcore.errors import UQInputError

H_MEAN, E_MEAN = 1.6e-3, 3.3e9
M3 = np.array([1.6e-3, 3.3e9, 1190.0])  # thickness, modulus, density
P3 = np.array([1.0, 2.0, 0.5])  # exponents of the 3-D power-law boundary
L3, THR = 0.97, 0.01


def power_law_3d(X):
    P = np.prod((X / M3) ** P3, axis=1)
    return np.where(P > L3, THR - 2.0 * (P - L3), 0.5 + 3.0 * (L3 - P) + (X[:, 0] / M3[0] - 1))


@pytest.fixture(scope="module")
def design_3d():
    return M3 * (1 + 0.08 * (4 * qmc.LatinHypercube(d=3, seed=40).random(40) - 2))


@pytest.fixture(scope="module")
def mc_3d():
    return M3 * (1 + 0.08 * np.random.default_rng(0).standard_normal((20_000, 3)))


def test_power_law_reproduces_the_papers_hyperbola(design_2d, piecewise_2d, mc_2d):
    a2 = 0.96
    model = ChangeSurface(threshold=THR).fit(design_2d, piecewise_2d(design_2d, a2, THR))
    info = model.boundary_info()
    np.testing.assert_allclose(info["exponents"], [1.0, 1.0], atol=1e-8)
    assert info["level"] == pytest.approx(a2, rel=1e-8)
    assert info["region2_side"] == "below"
    p = mc_2d[:, 0] / H_MEAN * mc_2d[:, 1] / E_MEAN
    away = np.abs(p - a2) > 1e-6
    np.testing.assert_allclose(
        model.predict(mc_2d[away]), piecewise_2d(mc_2d[away], a2, THR), atol=1e-8
    )


def test_power_law_in_3d_recovers_exponents(design_3d, mc_3d):
    model = ChangeSurface(threshold=THR).fit(design_3d, power_law_3d(design_3d))
    info = model.boundary_info()
    np.testing.assert_allclose(info["exponents"], P3 * 3 / P3.sum(), atol=0.03)
    truth = np.prod((mc_3d / M3) ** P3, axis=1) < L3
    assert np.mean(model.region_of(mc_3d) == np.where(truth, 2, 1)) > 0.99
    stats = model.regime_statistics(mc_3d)
    assert stats["probability_region2"] == pytest.approx(truth.mean(), abs=0.01)
    assert json.loads(json.dumps(stats))["boundary"]["kind"] == "power-law"


def test_one_region_fallback(design_3d):
    with pytest.warns(OneRegionWarning, match="region 1"):
        model = ChangeSurface(threshold=1e3).fit(design_3d, power_law_3d(design_3d))
    assert model.boundary_info() == {"kind": "none", "region": 1}
    assert model.regime_statistics(design_3d)["probability_region2"] == 0.0


@pytest.mark.parametrize("classifier", ["logistic", "svm"])
def test_classifier_boundary_in_3d(design_3d, mc_3d, classifier):
    model = ChangeSurface(
        boundary="classifier", classifier=classifier, classifier_degree=1, threshold=THR
    ).fit(design_3d, power_law_3d(design_3d))
    assert model.n_misclassified_ == 0
    truth = np.prod((mc_3d / M3) ** P3, axis=1) < L3
    # a classifier alone places the boundary less well than the joint power-law fit
    assert np.mean(model.region_of(mc_3d) == np.where(truth, 2, 1)) > 0.9


def test_classifier_works_for_inputs_of_any_sign():
    X = np.random.default_rng(1).uniform(-1, 1, (60, 2))
    inside = X[:, 0] ** 2 + X[:, 1] ** 2 < 0.5  # a circle: region 2 inside
    y = np.where(inside, 1.0 + X[:, 0], 0.0)
    model = ChangeSurface(boundary="classifier", threshold=0.5, anchor_weight=0.0).fit(X, y)
    assert not model.log_coordinates_
    Xt = np.random.default_rng(2).uniform(-1, 1, (5000, 2))
    truth = Xt[:, 0] ** 2 + Xt[:, 1] ** 2 < 0.5
    assert np.mean((model.region_of(Xt) == 2) == truth) > 0.93


def test_any_registered_regional_model(design_2d, piecewise_2d, mc_2d, tmp_path):
    y = piecewise_2d(design_2d, 0.96, THR)
    model = ChangeSurface(
        threshold=THR,
        region_models=["quadratic", "gp"],
        region_params=[{}, {"n_restarts_optimizer": 0}],
    ).fit(design_2d, y)
    assert type(model.models_[1]).__name__ == "GaussianProcess"
    model.save(tmp_path / "cs.json")
    loaded = uqcore.Surrogate.load(tmp_path / "cs.json")
    np.testing.assert_allclose(loaded.predict(mc_2d), model.predict(mc_2d), rtol=1e-12, atol=0)


def test_save_load_round_trip_classifier(design_3d, mc_3d, tmp_path):
    model = uqcore.load_surrogate("change-surface", boundary="classifier", threshold=THR)
    model.fit(design_3d, power_law_3d(design_3d))
    model.save(tmp_path / "c.json")
    loaded = uqcore.Surrogate.load(tmp_path / "c.json")
    np.testing.assert_array_equal(loaded.predict(mc_3d), model.predict(mc_3d))


def test_power_law_needs_positive_inputs():
    X = np.random.default_rng(0).normal(0, 1, (20, 2))
    with pytest.raises(UQInputError, match="classifier"):
        ChangeSurface().fit(X, X[:, 0])


def test_bad_boundary_name():
    with pytest.raises(UQInputError, match="power-law, classifier"):
        ChangeSurface(boundary="spline").fit(np.ones((20, 1)) + np.arange(20)[:, None], np.ones(20))


def test_bisect_level_finds_points_on_the_level():
    A, B = np.zeros((3, 2)), np.ones((3, 2)) * np.array([[1.0], [2.0], [3.0]])
    P, ok = bisect_level(lambda V: V.sum(axis=1), A, B, 1.0)
    assert ok.all()
    np.testing.assert_allclose(P.sum(axis=1), 1.0, atol=1e-12)


def test_region2_model_auto_fits_a_square_root_branch():
    model = uqcore.load_model("supercritical-onset")
    X = np.linspace(0.8, 1.3, 10)[:, None]
    y = model.evaluate({"x1": X[:, 0]})["y"]
    X_new = np.linspace(1.1, 1.3, 7)[:, None]
    truth = model.evaluate({"x1": X_new[:, 0]})["y"]
    s = uqcore.load_surrogate("change-surface", region2_model="auto").fit(X, y)
    assert s.models_[1].squared and np.abs(s.predict(X_new) - truth).max() < 1e-9
    assert not uqcore.load_surrogate("change-surface").fit(X, y).models_[1].squared
    with pytest.raises(UQInputError, match=r"^surrogate\.region2_model: "):
        uqcore.load_surrogate("change-surface", region2_model="x").fit(X, y)
