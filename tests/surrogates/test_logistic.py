"""The region classifier is solved to its optimum, so a boundary is a property of the data.

An L-BFGS stop at scikit-learn's default tolerance left large-C region classifiers far
from their optimum (their side of a point then changed with the machine and the library
version); these tests compare against an independent, tightly converged solve.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.special import log_expit
from uq_surrogates.logistic import logistic_classifier
from uq_surrogates.quadratic import monomial_powers, polynomial_features
from uq_surrogates.regions import committee_votes


def _region_problem(seed: int = 0):
    """Standardized degree-2 features of 15 design points, labels of a curved boundary."""
    rng = np.random.default_rng(seed)
    X = rng.standard_normal((15, 2))
    Xc = rng.standard_normal((200, 2))
    region2 = X[:, 0] + 0.4 * X[:, 1] ** 2 > 0.3
    powers = monomial_powers(2, 2)
    F = polynomial_features(X, powers)[:, 1:]
    Fc = polynomial_features(Xc, powers)[:, 1:]
    center, scale = F.mean(axis=0), F.std(axis=0)
    return (F - center) / scale, region2, (Fc - center) / scale


def _reference_decision(F, region2, Fc, C):
    """The optimum of C * sum log-loss + |w|^2 / 2 (intercept free) by BFGS to 1e-12."""
    s = np.where(region2, 1.0, -1.0)

    def objective(theta):
        w, b = theta[:-1], theta[-1]
        m = s * (F @ w + b)
        grad_m = -C * s * (1.0 - np.exp(log_expit(m)))
        value = -C * log_expit(m).sum() + 0.5 * w @ w
        return value, np.append(F.T @ grad_m + w, grad_m.sum())

    theta = minimize(
        objective, np.zeros(F.shape[1] + 1), jac=True, method="BFGS", options={"gtol": 1e-9}
    ).x
    return Fc @ theta[:-1] + theta[-1]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_classifier_reaches_the_optimum(seed):
    F, region2, Fc = _region_problem(seed)
    clf = logistic_classifier(1e4).fit(F, region2)
    reference = _reference_decision(F, region2, Fc, 1e4)
    scale = np.abs(reference).max()
    assert np.abs(clf.decision_function(Fc) - reference).max() <= 1e-5 * scale


def test_committee_votes_do_not_move_with_round_off():
    F, region2, Fc = _region_problem(0)
    votes = committee_votes(F, region2, Fc, 1e4)
    nudged = committee_votes(F * (1.0 + 1e-12), region2, Fc * (1.0 + 1e-12), 1e4)
    assert votes.shape[0] >= 20
    assert np.array_equal(votes, nudged)
