"""Gaussian-process surrogate (scikit-learn) with JSON persistence."""

from __future__ import annotations

import numpy as np
import pytest
from uq_surrogates.gp import GaussianProcess

import uqcore
from uqcore.errors import UQInputError


def branin_like(X):
    return np.sin(3 * X[:, 0]) + 0.5 * X[:, 1] ** 2


def test_interpolates_and_predicts_a_smooth_function(tmp_path):
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (40, 2))
    model = uqcore.load_surrogate("gp", n_restarts_optimizer=0).fit(X, branin_like(X))
    np.testing.assert_allclose(model.predict(X), branin_like(X), atol=1e-5)
    Xt = rng.uniform(-0.9, 0.9, (2000, 2))
    mean, std = model.predict(Xt, return_std=True)
    assert np.sqrt(np.mean((mean - branin_like(Xt)) ** 2)) < 0.02
    assert (std >= 0).all()
    model.save(tmp_path / "gp.json")
    loaded = uqcore.Surrogate.load(tmp_path / "gp.json")
    np.testing.assert_allclose(loaded.predict(Xt), mean, rtol=1e-12, atol=1e-14)


def test_physical_scale_inputs():
    rng = np.random.default_rng(1)
    X = np.column_stack([rng.normal(1.6e-3, 8e-5, 30), rng.normal(3.3e9, 3.3e8, 30)])
    y = X[:, 1] * X[:, 0] ** 3 / (3.3e9 * 1.6e-3**3)
    model = GaussianProcess(kernel="rbf", n_restarts_optimizer=0).fit(X, y)
    Xt = np.column_stack([rng.normal(1.6e-3, 8e-5, 500), rng.normal(3.3e9, 3.3e8, 500)])
    yt = Xt[:, 1] * Xt[:, 0] ** 3 / (3.3e9 * 1.6e-3**3)
    assert np.abs(model.predict(Xt) - yt).max() < 1e-2


def test_unknown_kernel():
    with pytest.raises(UQInputError, match="rbf, matern32, matern52"):
        GaussianProcess(kernel="cubic").fit(np.ones((4, 1)) * np.arange(4)[:, None], np.ones(4))


@pytest.mark.parametrize("kernel", ["matern52", "matern52+linear"])
def test_closed_form_leave_one_out_equals_refits_with_fixed_hyperparameters(kernel):
    """R&W eqs. 5.10-5.12 from one Cholesky == n explicit refits (same theta, scaling)."""
    from sklearn.gaussian_process import GaussianProcessRegressor

    rng = np.random.default_rng(3)
    X = rng.normal(1.0, 0.1, (14, 3))
    y = np.sqrt(np.maximum(4.0 * (X[:, 0] - 0.95) + X[:, 1] ** 2, 0.0)) + 0.3 * X[:, 2]
    gp = GaussianProcess(kernel=kernel, nugget=1e-8, n_restarts_optimizer=0).fit(X, y)
    mean, sd = gp.leave_one_out()
    kernel_ = gp._fitted_regressor().kernel_
    ref_mean, ref_sd = np.empty(len(y)), np.empty(len(y))
    for i in range(len(y)):
        keep = np.arange(len(y)) != i
        fold = GaussianProcessRegressor(
            kernel=kernel_, alpha=1e-8, normalize_y=True, optimizer=None
        ).fit(gp.Z_train_[keep], y[keep])
        m, s = fold.predict(gp.Z_train_[i : i + 1], return_std=True)
        ref_mean[i], ref_sd[i] = m[0], s[0]
    scale = np.ptp(y)
    np.testing.assert_allclose(mean, ref_mean, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(sd, ref_sd, rtol=0, atol=1e-10 * scale)
    # not a copy of the fit: each point left out is predicted with an error, and its
    # own output does not enter (no leak through the fit's normalizing mean)
    assert np.abs(mean - y).max() > 1e-3 * scale
    assert (sd > 0).all()
