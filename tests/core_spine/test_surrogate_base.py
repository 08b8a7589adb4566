import json

import numpy as np
import pytest

import uqcore
from uqcore.errors import UQInputError
from uqcore.plugins import get_registry, reset_registry
from uqcore.surrogate import Surrogate


class Line(Surrogate):
    def __init__(self, ridge: float = 0.0):
        self.ridge = ridge

    def n_coefficients(self, n_features):
        return n_features + 1

    def fit(self, X, y):
        X = np.asarray(X, float)
        self._check_training_size(X)
        A = np.column_stack([np.ones(len(X)), X])
        self.coef_ = np.linalg.solve(A.T @ A + self.ridge * np.eye(A.shape[1]), A.T @ y)
        self.n_features_in_ = X.shape[1]
        return self

    def predict(self, X):
        X = np.asarray(X, float)
        return self.coef_[0] + X @ self.coef_[1:]


class _LinePlugin:
    @uqcore.hookimpl
    def register_surrogates(self, register):
        register("test-line", Line)


@pytest.fixture
def line_registered():
    get_registry().add_plugin(_LinePlugin(), package="uqcore-tests")
    yield
    reset_registry()


def test_json_round_trip_gives_identical_predictions(tmp_path, line_registered):
    rng = np.random.default_rng(0)
    X = rng.normal(size=(20, 2))
    y = 1.0 + X @ [2.0, -3.0] + 0.01 * rng.normal(size=20)
    model = Line(ridge=1e-9).fit(X, y)
    path = tmp_path / "line.json"
    model.save(path)
    loaded = Surrogate.load(path)
    assert isinstance(loaded, Line)
    assert json.loads(path.read_text())["surrogate"] == "test-line"
    assert loaded.ridge == 1e-9
    np.testing.assert_array_equal(loaded.predict(X), model.predict(X))


def test_too_few_points_names_both_numbers():
    with pytest.raises(UQInputError, match=r"3 coefficients but only 2 training points"):
        Line().fit(np.zeros((2, 2)), np.zeros(2))


def test_loo_error_is_exact_for_an_exact_model():
    X = np.linspace(0, 1, 8)[:, None]
    cv = Line().fit(X, 2 * X[:, 0] + 1).cross_validation_error(X, 2 * X[:, 0] + 1)
    assert cv["scheme"] == "loo" and cv["n_folds"] == 8
    assert cv["rmse"] < 1e-12
    noisy = 2 * X[:, 0] + 1 + np.array([0, 0.1, 0, -0.1, 0, 0.1, 0, -0.1])
    assert Line().cross_validation_error(X, noisy, folds=4)["rmse"] > 0.01


def test_an_unregistered_surrogate_cannot_be_saved_by_name():
    with pytest.raises(UQInputError, match="not a registered surrogate"):
        Line().to_dict()
