"""Gaussian-process surrogate: scikit-learn's GaussianProcessRegressor on scaled inputs.

Inputs are centred and scaled by their training mean and standard deviation, the output
is normalized (``normalize_y``), and the kernel is a constant times an anisotropic RBF or
Matern kernel with a small fixed nugget (deterministic simulators). Persistence stores
the training data and the optimized kernel hyperparameters; loading refits the
regressor with the optimizer off, which reproduces the predictions exactly.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uq_surrogates._validation import check_fit_data, check_predict_data
from uqcore.options import as_choice, as_float, as_int, as_optional
from uqcore.surrogate import Surrogate

KERNELS = ("rbf", "matern32", "matern52", "matern52+linear")


def make_kernel(name: str, n_features: int):
    """Constant times anisotropic ``name`` kernel, with bounds suited to scaled inputs."""
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, DotProduct, Matern

    length = np.ones(n_features)
    bounds = (1e-2, 1e3)
    if name == "matern52+linear":  # plus a linear trend (Bayesian linear regression)
        trend = ConstantKernel(1.0, (1e-3, 1e3)) * DotProduct(1.0, (1e-2, 1e2))
        return make_kernel("matern52", n_features) + trend
    if name == "rbf":
        base = RBF(length_scale=length, length_scale_bounds=bounds)
    else:
        nu = 1.5 if name == "matern32" else 2.5
        base = Matern(length_scale=length, length_scale_bounds=bounds, nu=nu)
    return ConstantKernel(1.0, (1e-3, 1e3)) * base


class GaussianProcess(Surrogate):
    """Gaussian-process regression (scikit-learn) for comparison with the response surfaces.

    Parameters
    ----------
    kernel
        ``"rbf"``, ``"matern32"`` or ``"matern52"``.
    nugget
        Value added to the kernel diagonal (``alpha`` of scikit-learn), relative to the
        normalized output variance.
    n_restarts_optimizer
        Extra random restarts of the hyperparameter optimizer.
    random_state
        Seed of the restarts.
    """

    def __init__(
        self,
        kernel: str = "matern52",
        nugget: float = 1e-10,
        n_restarts_optimizer: int = 2,
        random_state: int | None = 0,
    ) -> None:
        self.kernel = kernel
        self.nugget = nugget
        self.n_restarts_optimizer = n_restarts_optimizer
        self.random_state = random_state

    def check_params(self) -> None:
        """Kernel name, a non-negative nugget, restarts 0-100, an integer or no seed."""
        as_choice(self.kernel, "surrogate.kernel", KERNELS)
        as_float(self.nugget, "surrogate.nugget", low=0.0)
        as_int(self.n_restarts_optimizer, "surrogate.n_restarts_optimizer", low=0, high=100)
        as_optional(self.random_state, as_int, "surrogate.random_state", low=0)

    def n_coefficients(self, n_features: int) -> int:
        """Two points: a GP needs at least a pair to estimate a length scale."""
        return 2

    def _regressor(self, d: int, theta: NDArray[np.float64] | None = None):
        from sklearn.gaussian_process import GaussianProcessRegressor

        kernel = make_kernel(self.kernel, d)
        if theta is not None:
            kernel = kernel.clone_with_theta(theta)
        return GaussianProcessRegressor(
            kernel=kernel,
            alpha=float(self.nugget),
            normalize_y=True,
            optimizer="fmin_l_bfgs_b" if theta is None else None,
            n_restarts_optimizer=int(self.n_restarts_optimizer) if theta is None else 0,
            random_state=self.random_state,
        )

    def fit(self, X: ArrayLike, y: ArrayLike) -> GaussianProcess:
        """Optimize the kernel hyperparameters by maximum marginal likelihood."""
        self.check_params()
        X, y = check_fit_data(self, X, y)
        self.center_ = X.mean(axis=0)
        scale = X.std(axis=0)
        self.scale_ = np.where(scale > 0, scale, 1.0)
        self.Z_train_ = (X - self.center_) / self.scale_
        self.y_train_ = y.copy()
        import warnings

        from sklearn.exceptions import ConvergenceWarning

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            gpr = self._regressor(X.shape[1]).fit(self.Z_train_, y)
        self.theta_ = np.asarray(gpr.kernel_.theta, dtype=float)
        self.kernel_ = str(gpr.kernel_)
        self._gpr = gpr
        return self

    def _fitted_regressor(self):
        gpr = getattr(self, "_gpr", None)
        if gpr is None:
            gpr = self._regressor(self.Z_train_.shape[1], self.theta_).fit(
                self.Z_train_, self.y_train_
            )
            self._gpr = gpr
        return gpr

    def leave_one_out(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Closed-form leave-one-out mean and sd at the training points (hyperparameters fixed).

        Rasmussen & Williams (2006), eqs. 5.10-5.12: with ``K`` the kernel matrix of the
        fit (nugget on its diagonal) and ``v`` the outputs less their mean, the
        prediction of ``v_i`` from the other points is ``v_i - [K^-1 v]_i / [K^-1]_ii``
        and its variance ``1 / [K^-1]_ii``, from one Cholesky factor. The constant the
        fit subtracts (``normalize_y``: the outputs' mean and std) is each fold's own, as
        a refit on the other points would take it, so ``y_i`` does not leak into its own
        prediction; a linear trend in the kernel (``"matern52+linear"``) is part of
        ``K`` and so is refitted in every fold exactly. Equal to refitting on each fold
        with these hyperparameters and inputs scaled as in this fit. The sd is of the
        latent function (the nugget taken off), as :meth:`predict` returns it.

        Returns
        -------
        mean, sd
            Arrays of the training points' length.
        """
        from scipy.linalg import cho_factor, cho_solve

        gpr = self._fitted_regressor()
        Z, y = self.Z_train_, np.asarray(self.y_train_, dtype=float)
        n = len(y)
        if n < 3:
            raise ValueError("leave-one-out needs at least 3 training points")
        K = gpr.kernel_(Z)
        K[np.diag_indices_from(K)] += float(self.nugget)
        factor = cho_factor(K, lower=True)
        Kinv = cho_solve(factor, np.eye(n))
        d = np.diag(Kinv)
        total, total2 = y.sum(), (y * y).sum()
        m = (total - y) / (n - 1)  # each fold's output mean and (ddof 0) std
        var_fold = np.maximum((total2 - y * y) / (n - 1) - m * m, 0.0)
        s = np.sqrt(var_fold)
        s = np.where(s > 0, s, 1.0)  # as scikit-learn's normalize_y takes a constant
        # fold i's normalized outputs are (y - m_i) / s_i; the formula does not use v_i
        a = Kinv @ y  # [K^-1 y]
        b = Kinv.sum(axis=1)  # [K^-1 1]
        mean = y - (a - m * b) / d
        sd = s * np.sqrt(np.maximum(1.0 / d - float(self.nugget), 0.0))
        return mean, sd

    def predict(self, X: ArrayLike, return_std: bool = False):
        """Posterior mean at ``X``; with ``return_std`` also the posterior standard deviation."""
        X = check_predict_data(self, X)
        return self._fitted_regressor().predict(
            (X - self.center_) / self.scale_, return_std=return_std
        )

    # -- adaptive design and the surrogate's own error ------------------------------------
    def suggest(
        self,
        X: ArrayLike,
        y: ArrayLike,
        candidates: ArrayLike,
        n: int = 1,
        levels: ArrayLike | None = None,
    ) -> NDArray[np.int64]:
        """AK-MCS: the candidates of least ``U = min_L |mu - L| / sigma`` (Echard et al. 2011).

        ``U`` is the number of posterior standard deviations between the GP mean and the
        nearest level; the candidate of least ``U`` is the one most likely classified on
        the wrong side of a level. Without ``levels``: the largest posterior standard
        deviation. A batch ``n > 1`` adds each pick with its posterior mean as if observed
        ("kriging believer", hyperparameters fixed) before the next one.
        """
        from uqcore.design_criteria import check_batch

        n = check_batch(n)
        self.fit(X, y)
        Z = (check_predict_data(self, candidates) - self.center_) / self.scale_
        levels = [] if levels is None else [float(L) for L in levels]
        gpr = self._fitted_regressor()
        Zb, yb = self.Z_train_, self.y_train_
        chosen: list[int] = []
        for j in range(n):
            mu, sd = gpr.predict(Z, return_std=True)
            if levels:
                gap = np.min([np.abs(mu - L) for L in levels], axis=0)
                crit = -gap / np.maximum(sd, 1e-300)
            else:
                crit = sd.copy()
            crit[chosen] = -np.inf
            k = int(np.argmax(crit))
            chosen.append(k)
            if j < n - 1:
                Zb, yb = np.vstack([Zb, Z[k]]), np.append(yb, mu[k])
                gpr = self._regressor(Z.shape[1], self.theta_).fit(Zb, yb)
        return np.asarray(chosen, dtype=np.int64)

    def statistic_intervals(
        self,
        X: ArrayLike,
        y: ArrayLike,
        X_mc: ArrayLike,
        levels: ArrayLike = (),
        confidence: float = 0.95,
        n_paths: int = 300,
        n_subset: int = 200,
    ) -> dict:
        """Intervals from the GP posterior.

        ``P(y > L)``: between the fractions of ``X_mc`` with ``mu - z sigma > L`` and
        ``mu + z sigma > L`` (the bounds of Dubourg et al. and AK-MCS). Mean and std: the
        quantiles of those statistics over ``n_paths`` posterior sample paths on a fixed
        random subset of ``n_subset`` points of ``X_mc``, shifted to the estimate. Both
        are widened by the Monte Carlo error of ``X_mc``. See
        :meth:`Surrogate.statistic_intervals`.
        """
        from uqcore import surrogate_error as se

        X, y, X_mc, levels, z = se.interval_inputs(X, y, X_mc, levels, confidence)
        mu, sd = self.predict(X_mc, return_std=True)
        estimate = se.statistics_vector(mu, levels)
        mc = se.monte_carlo_sd(mu, levels)
        lower, upper = estimate - z * mc, estimate + z * mc
        for j, L in enumerate(levels):
            lower[2 + j] = np.mean(mu - z * sd > L) - z * mc[2 + j]
            upper[2 + j] = np.mean(mu + z * sd > L) + z * mc[2 + j]
        rng = np.random.default_rng(0)
        sub = X_mc[rng.choice(len(X_mc), min(len(X_mc), int(n_subset)), replace=False)]
        mean, cov = self._fitted_regressor().predict(
            (sub - self.center_) / self.scale_, return_cov=True
        )
        w, V = np.linalg.eigh(0.5 * (cov + cov.T))  # posterior paths on the subset
        root = V * np.sqrt(np.maximum(w, 0.0))
        paths = mean[:, None] + root @ rng.standard_normal((len(sub), int(n_paths)))
        alpha = 0.5 * (1 - confidence)
        for k, values in enumerate((paths.mean(axis=0), paths.std(axis=0, ddof=1))):
            q_lo, q_mid, q_hi = np.quantile(values, [alpha, 0.5, 1 - alpha])
            lower[k] -= q_mid - q_lo
            upper[k] += q_hi - q_mid
        return se.report(estimate, lower, upper, levels, confidence, "gp posterior")
