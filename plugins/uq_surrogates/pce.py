"""Polynomial chaos expansion on standardized inputs, with analytic moments and Sobol indices.

Each input is first mapped to a standardized germ -- ``(x - mean) / std`` for a normal or
truncated normal, ``[-1, 1]`` for a uniform, ``(log x - mu) / sigma`` for a lognormal --
so the expansion never sees raw physical scales such as N(3.3e9, 3.3e8) Pa, for which a
monomial-based expansion in physical units loses all significant digits. The
orthonormal polynomials of each germ come from their three-term recurrence (chaospy's
``stieltjes``: analytic for normal and uniform, discretized Stieltjes otherwise) and are
evaluated by that recurrence, so prediction is plain numpy and the fitted expansion is
stored as arrays.

Coefficients are fitted by least squares on any design (regression, point collocation),
optionally sparse (LARS or OMP from scikit-learn followed by a least-squares refit on the
selected terms), or by pseudo-spectral projection on a Gauss quadrature grid
(:meth:`PolynomialChaos.quadrature_points`). Because the basis is orthonormal, the mean
is the constant coefficient, the variance the sum of the other squared coefficients, and
first-order and total Sobol indices are sums of squared coefficients over multi-index
sets (Sudret 2008, Reliab. Eng. Syst. Saf. 93:964).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray
from sklearn.base import clone

from uq_surrogates._validation import check_fit_data, check_predict_data
from uq_surrogates.quadratic import monomial_powers, ols_cross_validation
from uqcore.errors import UQInputError
from uqcore.options import as_float, as_int, as_optional
from uqcore.params import parse_parameter
from uqcore.surrogate import Surrogate

METHODS = ("regression", "projection")
#: Highest polynomial degree (the basis grows as comb(d + degree, degree)).
MAX_DEGREE = 30
SPARSE = (None, "lars", "omp")
_BLOCK = 16_384  # rows per block when evaluating the basis


# -- pure functions --------------------------------------------------------------------
def total_degree_indices(n_features: int, degree: int, q: float = 1.0) -> NDArray[np.int64]:
    """Multi-indices of total degree <= ``degree`` with q-norm <= ``degree`` (graded order).

    ``q < 1`` is the hyperbolic truncation of Blatman & Sudret (2011), which drops
    high-order interaction terms.
    """
    idx = monomial_powers(n_features, degree)
    if q < 1.0:
        qnorm = (idx.astype(float) ** q).sum(axis=1) ** (1.0 / q)
        idx = idx[qnorm <= degree + 1e-12]
    return idx


def orthonormal_polynomials(
    z: NDArray[np.float64], alpha: NDArray[np.float64], beta: NDArray[np.float64], degree: int
) -> NDArray[np.float64]:
    """Orthonormal polynomials ``phi_0..phi_degree`` at ``z`` by the three-term recurrence.

    ``sqrt(beta_{k+1}) phi_{k+1} = (z - alpha_k) phi_k - sqrt(beta_k) phi_{k-1}``, with the
    monic recurrence coefficients of a probability measure (``beta_0 = 1``). Returns an
    array of shape ``(degree + 1, len(z))``.
    """
    out = np.empty((degree + 1, z.size))
    out[0] = 1.0
    if degree >= 1:
        out[1] = (z - alpha[0]) / np.sqrt(beta[1])
    for k in range(1, degree):
        out[k + 1] = ((z - alpha[k]) * out[k] - np.sqrt(beta[k]) * out[k - 1]) / np.sqrt(
            beta[k + 1]
        )
    return out


def basis_matrix(
    Z: NDArray[np.float64],
    indices: NDArray[np.int64],
    alpha: NDArray[np.float64],
    beta: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Values of the multivariate orthonormal basis, shape ``(n_samples, n_terms)``."""
    degree = int(indices.max()) if indices.size else 0
    out = np.ones((Z.shape[0], indices.shape[0]))
    for i in range(Z.shape[1]):
        if indices[:, i].any():
            phi = orthonormal_polynomials(Z[:, i], alpha[i], beta[i], degree)
            out *= phi.T[:, indices[:, i]]
    return out


def gauss_quadrature(
    alpha: NDArray[np.float64], beta: NDArray[np.float64], n_points: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Gauss nodes and weights of a probability measure from its recurrence (Golub-Welsch).

    Exact for polynomials of degree ``2 n_points - 1``; the weights sum to one.
    """
    J = np.diag(alpha[:n_points]) + np.diag(np.sqrt(beta[1:n_points]), 1)
    nodes, vectors = np.linalg.eigh(J + np.triu(J, 1).T)
    return nodes, vectors[0] ** 2


def tensor_grid(
    rules: list[tuple[NDArray[np.float64], NDArray[np.float64]]],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Tensor product of 1-D rules: nodes (n, d) and weights (n,)."""
    nodes = np.stack(np.meshgrid(*[r[0] for r in rules], indexing="ij"), axis=-1)
    weights = np.ones(nodes.shape[:-1])
    for i, r in enumerate(rules):
        shape = [1] * len(rules)
        shape[i] = -1
        weights = weights * r[1].reshape(shape)
    return nodes.reshape(-1, len(rules)), weights.ravel()


def sobol_from_coefficients(
    indices: NDArray[np.int64], coef: NDArray[np.float64]
) -> dict[str, NDArray[np.float64]]:
    """Mean, variance, first-order and total Sobol indices of an orthonormal expansion."""
    active = indices > 0
    c2 = coef**2
    const = ~active.any(axis=1)
    variance = float(c2[~const].sum())
    only = active & (active.sum(axis=1) == 1)[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        first = (c2[:, None] * only).sum(axis=0) / variance
        total = (c2[:, None] * active).sum(axis=0) / variance
    return {
        "mean": np.array(float(coef[const].sum())),
        "variance": np.array(variance),
        "first": first,
        "total": total,
    }


# -- the surrogate ---------------------------------------------------------------------
class PolynomialChaos(Surrogate):
    """Polynomial chaos expansion (chaospy recurrences, numpy evaluation).

    Parameters
    ----------
    degree
        Total degree of the expansion.
    method
        ``"regression"`` (least squares on any design) or ``"projection"`` (Gauss
        quadrature; train on :meth:`quadrature_points`).
    distributions
        One dict per input, as :meth:`uqcore.params.RandomParameter.as_dict` gives them
        (``{"distribution": "normal", "mean": .., "std": ..}``). ``None``: independent
        normals with the training mean and standard deviation (regression only).
    sparse
        ``None``, ``"lars"`` or ``"omp"``: select terms by cross-validated LARS or
        orthogonal matching pursuit (scikit-learn), then refit them by least squares.
    q_norm
        Hyperbolic truncation parameter in (0, 1]; 1 keeps all terms of total degree.
    quadrature_order
        Gauss points per input minus one for projection; default ``degree``.

    Attributes
    ----------
    indices_, coef_
        Multi-indices (one row per term) and coefficients of the orthonormal basis.
    mean_, variance_, std_
        Mean, variance and standard deviation of the output under the input distributions.
    """

    needs_distributions = True
    """The study runner passes the study's random parameters as ``distributions``."""

    def __init__(
        self,
        degree: int = 3,
        method: str = "regression",
        distributions: list[dict[str, Any]] | None = None,
        sparse: str | None = None,
        q_norm: float = 1.0,
        quadrature_order: int | None = None,
    ) -> None:
        self.degree = degree
        self.method = method
        self.distributions = distributions
        self.sparse = sparse
        self.q_norm = q_norm
        self.quadrature_order = quadrature_order

    def n_coefficients(self, n_features: int) -> int:
        """Terms of the expansion (regression); a sparse fit needs fewer, projection more."""
        n_terms = len(total_degree_indices(n_features, int(self.degree), float(self.q_norm)))
        if self.method == "projection":
            return (self._order() + 1) ** n_features
        if self.sparse is not None:
            return min(n_terms, max(n_features + 2, 6))
        return n_terms

    def _order(self) -> int:
        return int(self.degree if self.quadrature_order is None else self.quadrature_order)

    # -- germs -------------------------------------------------------------------------
    def _germs(self, X: NDArray[np.float64] | None, d: int) -> list[tuple[int, float, float, Any]]:
        """Per input: (log flag, shift, scale, chaospy germ); ``z = (g(x) - shift) / scale``."""
        import chaospy

        if self.distributions is None:
            if X is None:
                raise UQInputError(
                    "surrogate.distributions",
                    "projection needs the input distributions",
                    "give distributions=[{'distribution': 'normal', 'mean': .., 'std': ..}, ..]",
                )
            std = X.std(axis=0, ddof=1) if X.shape[0] > 1 else np.ones(d)
            return [
                (0, float(m), float(s) if s > 0 else 1.0, chaospy.Normal(0, 1))
                for m, s in zip(X.mean(axis=0), std)
            ]
        if len(self.distributions) != d:
            raise UQInputError(
                "surrogate.distributions",
                f"{len(self.distributions)} distributions for {d} inputs",
                "give one distribution per column of X",
            )
        germs = []
        for k, spec in enumerate(self.distributions):
            spec = dict(spec)
            name = str(spec.pop("name", f"x{k}"))
            par = parse_parameter(name, spec)
            p = par.params
            if par.distribution == "normal":
                germs.append((0, p["mean"], p["std"], chaospy.Normal(0, 1)))
            elif par.distribution == "truncnormal":
                lo = (p["lower"] - p["mean"]) / p["std"]
                hi = (p["upper"] - p["mean"]) / p["std"]
                germs.append((0, p["mean"], p["std"], chaospy.TruncNormal(lo, hi, 0.0, 1.0)))
            elif par.distribution == "uniform":
                mid, half = 0.5 * (p["lower"] + p["upper"]), 0.5 * (p["upper"] - p["lower"])
                germs.append((0, mid, half, chaospy.Uniform(-1.0, 1.0)))
            else:  # lognormal given by the mean and std of the variable
                sigma2 = np.log1p((p["std"] / p["mean"]) ** 2)
                mu = np.log(p["mean"]) - 0.5 * sigma2
                germs.append((1, float(mu), float(np.sqrt(sigma2)), chaospy.Normal(0, 1)))
        return germs

    def _standardize(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        G = np.where(self.log_input_, np.log(np.where(self.log_input_, X, 1.0)), X)
        return (G - self.shift_) / self.scale_

    @staticmethod
    def _germ_state(germs: list[tuple[int, float, float, Any]], degree: int) -> dict[str, Any]:
        """Transforms and recurrence coefficients (to ``degree``) of the germs."""
        import chaospy

        alpha, beta = [], []
        for g in germs:
            try:  # analytic recurrence (normal, uniform)
                coeffs = g[3].ttr(np.arange(degree + 1))
            except chaospy.UnsupportedFeature:  # discretized Stieltjes (truncated normal)
                coeffs = chaospy.stieltjes(degree, g[3])[0]
            alpha.append(np.asarray(coeffs[0], dtype=float).ravel()[: degree + 1])
            beta.append(np.asarray(coeffs[1], dtype=float).ravel()[: degree + 1])
        beta_ = np.array(beta).reshape(len(germs), degree + 1)
        beta_[:, 0] = 1.0  # probability measure
        return {
            "log_input_": np.array([g[0] == 1 for g in germs]),
            "shift_": np.array([g[1] for g in germs], dtype=float),
            "scale_": np.array([g[2] for g in germs], dtype=float),
            "alpha_": np.array(alpha).reshape(len(germs), degree + 1),
            "beta_": beta_,
        }

    def quadrature_points(self, n_features: int | None = None) -> NDArray[np.float64]:
        """Gauss quadrature nodes in physical units, shape (n_nodes, d), for projection.

        Evaluate the model there and pass the nodes, in this order, to :meth:`fit`.
        """
        nodes, _, _ = self._quadrature(n_features)
        return nodes

    def _quadrature(self, n_features: int | None) -> tuple[NDArray, NDArray, dict[str, Any]]:
        d = len(self.distributions) if self.distributions is not None else n_features
        germs = self._germs(None, d or 0)
        order = self._order()
        state = self._germ_state(germs, max(int(self.degree), order, 1))
        rules = [gauss_quadrature(a, b, order + 1) for a, b in zip(state["alpha_"], state["beta_"])]
        Z, w = tensor_grid(rules)
        G = state["shift_"] + state["scale_"] * Z
        log = state["log_input_"]
        return np.where(log, np.exp(np.where(log, G, 0.0)), G), w, state

    # -- fit / predict -----------------------------------------------------------------
    def check_params(self) -> None:
        """Degree 0-30, a known method and sparse solver, q_norm in (0, 1], distributions."""
        as_int(self.degree, "surrogate.degree", low=0, high=MAX_DEGREE)
        as_float(self.q_norm, "surrogate.q_norm", low=0.0, high=1.0, low_open=True)
        as_optional(self.quadrature_order, as_int, "surrogate.quadrature_order", low=0, high=50)
        if self.distributions is not None and not (
            isinstance(self.distributions, (list, tuple))
            and all(isinstance(d, dict) for d in self.distributions)
        ):
            raise UQInputError(
                "surrogate.distributions",
                f"must be a list of tables, got {self.distributions!r}",
                "give one {distribution = ..., mean = ..., std = ...} per input, or leave it out",
            )
        self._check_params()

    def _check_params(self) -> None:
        if self.method not in METHODS:
            raise UQInputError(
                "surrogate.method",
                f"unknown method {self.method!r}",
                f"use one of {', '.join(METHODS)}",
            )
        if self.sparse not in SPARSE:
            raise UQInputError("surrogate.sparse", f"unknown {self.sparse!r}", "use lars or omp")
        if not isinstance(self.degree, (int, np.integer)) or self.degree < 0:
            raise UQInputError("surrogate.degree", f"must be an integer >= 0, got {self.degree!r}")
        if not 0 < self.q_norm <= 1:
            raise UQInputError("surrogate.q_norm", f"must be in (0, 1], got {self.q_norm!r}")

    def fit(self, X: ArrayLike, y: ArrayLike) -> PolynomialChaos:
        """Fit the coefficients by regression or projection; moments follow analytically."""
        self.check_params()
        X, y = check_fit_data(self, X, y)
        d = X.shape[1]
        self.indices_ = total_degree_indices(d, int(self.degree), float(self.q_norm))
        if self.method == "projection":
            nodes, weights, state = self._quadrature(d)
            self._set_state(state)
            if nodes.shape != X.shape or not np.allclose(X, nodes, rtol=1e-9, atol=0.0):
                raise UQInputError(
                    "X",
                    "projection must be trained on the quadrature nodes",
                    "evaluate the model at PolynomialChaos.quadrature_points() and fit on those",
                )
            Phi = basis_matrix(self._standardize(X), self.indices_, self.alpha_, self.beta_)
            self.coef_ = Phi.T @ (weights * y)
        else:
            self._set_state(self._germ_state(self._germs(X, d), max(int(self.degree), 1)))
            Phi = basis_matrix(self._standardize(X), self.indices_, self.alpha_, self.beta_)
            self.coef_ = self._regression(Phi, y)
        moments = sobol_from_coefficients(self.indices_, self.coef_)
        self.mean_ = float(moments["mean"])
        self.variance_ = float(moments["variance"])
        self.std_ = float(np.sqrt(self.variance_))
        return self

    def _regression(self, Phi: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray:
        coef = np.zeros(Phi.shape[1])
        support = np.arange(Phi.shape[1])
        if self.sparse is not None and Phi.shape[1] > 1:
            from sklearn.exceptions import ConvergenceWarning
            from sklearn.linear_model import LarsCV, OrthogonalMatchingPursuitCV

            cv = min(5, Phi.shape[0])
            est = LarsCV(cv=cv) if self.sparse == "lars" else OrthogonalMatchingPursuitCV(cv=cv)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                est.fit(Phi[:, 1:], y)
            support = np.concatenate([[0], 1 + np.flatnonzero(est.coef_ != 0)])
        c, *_ = scipy.linalg.lstsq(Phi[:, support], y, lapack_driver="gelsy")
        coef[support] = c
        return coef

    def cross_validation_error(
        self, X: ArrayLike, y: ArrayLike, folds: int | None = None
    ) -> dict[str, float]:
        """Leave-one-out rmse, in closed form for a (non-sparse) regression; else by refits.

        The closed form keeps the basis (and inferred distributions) of the full fit, as
        is usual for PCE (Blatman & Sudret 2010, Probab. Eng. Mech. 25:183).
        """
        if (
            folds is not None
            or self.method != "regression"
            or self.sparse is not None
            or len(y) - 1 < self.n_coefficients(np.shape(X)[1])
        ):
            return super().cross_validation_error(X, y, folds)
        model = clone(self).fit(X, y)
        X = check_predict_data(model, X)
        A = basis_matrix(model._standardize(X), model.indices_, model.alpha_, model.beta_)
        return ols_cross_validation(A, np.asarray(y, dtype=float))

    def predict(self, X: ArrayLike) -> NDArray[np.float64]:
        """Evaluate the expansion at ``X`` (n, d), in blocks of rows."""
        X = check_predict_data(self, X)
        Z = self._standardize(X)
        out = np.empty(X.shape[0])
        for start in range(0, X.shape[0], _BLOCK):
            block = Z[start : start + _BLOCK]
            out[start : start + _BLOCK] = (
                basis_matrix(block, self.indices_, self.alpha_, self.beta_) @ self.coef_
            )
        return out

    def sobol_indices(self) -> dict[str, NDArray[np.float64]]:
        """First-order and total Sobol indices from the coefficients (no sampling)."""
        s = sobol_from_coefficients(self.indices_, self.coef_)
        return {"first": s["first"], "total": s["total"]}
