"""Quadratic response surface (eq. 2 of Attar & Dowell 2006), fitted by least squares.

The full second-order polynomial with cross terms,
``y = A + sum_i B_i x_i + sum_{i<=j} C_ij x_i x_j``, is fitted in centred and scaled
coordinates ``z = (x - mean) / std`` of the training inputs. That is the same function
space as eq. (2) in physical units, but the least-squares matrix stays well conditioned
when thickness (~1e-3 m) and modulus (~1e9 Pa) enter the same fit.
"""

from __future__ import annotations

from itertools import combinations_with_replacement
from math import comb

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray
from sklearn.utils.validation import _check_sample_weight

from uq_surrogates._validation import check_fit_data, check_predict_data
from uqcore.errors import UQInputError
from uqcore.options import as_bool, as_int
from uqcore.surrogate import Surrogate


def monomial_powers(n_features: int, degree: int) -> NDArray[np.int64]:
    """Exponents of all monomials of total degree <= ``degree``, graded order.

    Row 0 is the constant, then the linear terms, then ``x_i x_j`` for ``i <= j`` (the
    order of eq. 2), and so on.
    """
    rows = [np.zeros(n_features, dtype=np.int64)]
    for k in range(1, degree + 1):
        for combo in combinations_with_replacement(range(n_features), k):
            row = np.zeros(n_features, dtype=np.int64)
            np.add.at(row, list(combo), 1)
            rows.append(row)
    return np.array(rows, dtype=np.int64).reshape(-1, n_features)


def polynomial_features(Z: NDArray[np.float64], powers: NDArray[np.int64]) -> NDArray[np.float64]:
    """Design matrix ``prod_i z_i ** powers[k, i]``, shape (n_samples, n_terms)."""
    Z = np.asarray(Z, dtype=float)
    out = np.ones((Z.shape[0], powers.shape[0]))
    for i in range(Z.shape[1]):
        p = powers[:, i]
        if p.any():
            # column i raised to every power that occurs: (n, max_power + 1)
            table = Z[:, i : i + 1] ** np.arange(p.max() + 1)
            out *= table[:, p]
    return out


def weighted_lstsq(
    A: NDArray[np.float64], y: NDArray[np.float64], w: NDArray[np.float64] | None = None
) -> tuple[NDArray[np.float64], float]:
    """Weighted least squares ``min sum w (A c - y)^2``; returns (c, weighted SSE)."""
    if w is not None:
        s = np.sqrt(w)
        A = A * s[:, None]
        y = y * s
    c, *_ = scipy.linalg.lstsq(A, y, lapack_driver="gelsy")
    r = A @ c - y
    return c, float(r @ r)


def loo_residuals(A: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Leave-one-out residuals of an ordinary least-squares fit, without refitting.

    ``e_i / (1 - h_ii)`` with ``h_ii`` the leverages (diagonal of the hat matrix, from a
    thin QR of ``A``); exact for full-rank ``A``. Points of leverage 1 give ``inf``.
    """
    Q, R = np.linalg.qr(A)
    keep = np.abs(np.diag(R)) > 1e-12 * np.abs(np.diag(R)).max()
    Q = Q[:, keep]
    r = y - Q @ (Q.T @ y)
    h = np.einsum("ij,ij->i", Q, Q)
    with np.errstate(divide="ignore"):
        return r / (1.0 - np.minimum(h, 1.0))


def ols_cross_validation(A: NDArray[np.float64], y: NDArray[np.float64]) -> dict[str, float]:
    """Leave-one-out rmse of an OLS surrogate from its design matrix (closed form)."""
    e = loo_residuals(A, y)
    return {"scheme": "loo", "rmse": float(np.sqrt(np.mean(e**2))), "n_folds": len(y)}


class QuadraticResponseSurface(Surrogate):
    """One-region polynomial response surface; ``degree=2`` is eq. (2) of the paper.

    Parameters
    ----------
    degree
        Total polynomial degree (2: full quadratic with cross terms; 1 and 0 are used as
        fallbacks by the two-region surrogates when a region has too few points).
    squared
        ``False`` (the paper): the polynomial is the output. ``True``: the polynomial
        is fitted to ``y |y|`` and the prediction is its signed square root, so a branch
        that grows like the root of the distance to a bifurcation (a supercritical
        limit-cycle amplitude, ``r^2 ~ mu``) is a polynomial, and a linear one stays exact.

    Attributes
    ----------
    center_, scale_
        Training mean and standard deviation of each input (scale 1 for a constant input).
    powers_
        Monomial exponents, one row per coefficient.
    coef_
        Coefficients in the scaled coordinates ``(x - center_) / scale_``.
    """

    def __init__(self, degree: int = 2, squared: bool = False) -> None:
        self.degree = degree
        self.squared = squared

    def check_params(self) -> None:
        """``degree``: an integer from 0 to 10; ``squared``: a boolean."""
        as_int(self.degree, "surrogate.degree", low=0, high=10)
        as_bool(self.squared, "surrogate.squared")

    def n_coefficients(self, n_features: int) -> int:
        """``comb(n + degree, degree)``: 3 in 1-D, 6 in 2-D for the quadratic."""
        return comb(n_features + self.degree, self.degree)

    def fit(
        self, X: ArrayLike, y: ArrayLike, sample_weight: ArrayLike | None = None
    ) -> QuadraticResponseSurface:
        """Least-squares fit; ``sample_weight`` weights the squared residuals."""
        self.check_params()
        X, y = check_fit_data(self, X, y)
        w = (
            None
            if sample_weight is None
            else _check_sample_weight(sample_weight, X, ensure_non_negative=True)
        )
        if w is not None and not (w > 0).any():
            raise UQInputError(
                "sample_weight", "all sample weights are zero", "give some weight > 0"
            )
        self.center_ = X.mean(axis=0)
        scale = X.std(axis=0)
        self.scale_ = np.where(scale > 0, scale, 1.0)
        self.powers_ = monomial_powers(X.shape[1], int(self.degree))
        A = polynomial_features((X - self.center_) / self.scale_, self.powers_)
        target = y * np.abs(y) if self.squared else y
        self.coef_, sse = weighted_lstsq(A, target, w)
        self.training_sse_ = sse
        return self

    def cross_validation_error(
        self, X: ArrayLike, y: ArrayLike, folds: int | None = None
    ) -> dict[str, float]:
        """Leave-one-out (closed form, from the leverages) or k-fold rmse."""
        if folds is not None or self.squared or len(y) - 1 < self.n_coefficients(np.shape(X)[1]):
            return super().cross_validation_error(X, y, folds)
        model = QuadraticResponseSurface(degree=self.degree).fit(X, y)
        X = np.asarray(X, dtype=float)
        A = polynomial_features((X - model.center_) / model.scale_, model.powers_)
        return ols_cross_validation(A, np.asarray(y, dtype=float))

    def predict(self, X: ArrayLike) -> NDArray[np.float64]:
        """Evaluate the polynomial at ``X`` (n, d), vectorized over the rows."""
        X = check_predict_data(self, X)
        g = polynomial_features((X - self.center_) / self.scale_, self.powers_) @ self.coef_
        if self.squared:
            return np.sign(g) * np.sqrt(np.abs(g))
        return g
