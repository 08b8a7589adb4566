"""Single-index response surface ``y = G(s(x))``: a monotone function of a low-degree score.

Past a Hopf bifurcation the limit-cycle amplitude is a monotone function of the distance
past the flutter boundary (the normal form's square root near onset, levelled off or
bent by the nonlinearity further out), and the distance is a smooth function of the
inputs. So a post-bifurcation branch is modelled as ``y = G(s(x))`` with

- ``s = theta . f(z)`` a score: ``f`` the monomials of degree 1 (or 1 and 2) of the
  standardized inputs ``z = (x - mean) / std``, ``|theta| = 1``;
- ``G`` nondecreasing, C1, piecewise quadratic: ``G' = sum_j c_j B_j(s)`` with ``c_j >= 0``
  and ``B_j`` the hat functions on knots at quantiles of the training scores (the two
  outer ones constant beyond the end knots, so ``G`` continues linearly with its end
  slopes outside the runs), fitted by nonnegative least squares
  (:func:`scipy.optimize.nnls`) for a given score.

The score's direction is fitted by Levenberg-Marquardt on the profile sum of squares
(``G`` refitted at every trial score) from the better of two starts: the least-squares
fit of ``y`` on ``f`` (for normal inputs the direction of a single-index model, up to its
scale: Brillinger 1983) and that of ``y |y|`` (whose branch is linear in the distance past
a supercritical onset). Nothing is random: the fit is deterministic.
"""

from __future__ import annotations

import functools
import threading
from collections import OrderedDict
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import nnls
from sklearn.utils.validation import _check_sample_weight

from uq_surrogates._validation import check_fit_data, check_predict_data
from uq_surrogates.quadratic import monomial_powers, polynomial_features
from uqcore.errors import UQInputError
from uqcore.options import as_float, as_int, as_optional
from uqcore.surrogate import Surrogate

MAX_KNOTS = 6  # knots of G' (its slopes): enough for a branch that bends twice
MAX_ITER = 30  # Levenberg-Marquardt iterations on the score
SCAN_LOG2 = 6  # 2**6 directions of the score's scan before the descent (from the best two)


def _hat_coefficients(knots: NDArray[np.float64]) -> NDArray[np.float64]:
    """``C`` with hat ``j`` = ``[1, 0, ..] (j = 0) + sum_i C[i, j] relu(s - knots[i])``.

    Hat ``j`` rises from ``knots[j - 1]`` to 1 at ``knots[j]`` and falls to 0 at
    ``knots[j + 1]``: ``C[j - 1, j] = 1 / h_{j-1}``, ``C[j + 1, j] = 1 / h_j`` and
    ``C[j, j] = -1 / h_{j-1} - 1 / h_j`` (the terms that exist), ``h`` the knot spacings.
    """
    m = len(knots)
    inv = 1.0 / np.diff(knots)
    C = np.zeros((m, m))
    j = np.arange(m - 1)
    C[j, j + 1] = inv
    C[j + 1, j] = inv
    diag = np.zeros(m)
    diag[1:] -= inv
    diag[:-1] -= inv
    C[np.arange(m), np.arange(m)] = diag
    return C


def slope_basis(s: NDArray[np.float64], knots: NDArray[np.float64]) -> NDArray[np.float64]:
    """Antiderivatives from ``knots[0]`` of the hat functions on ``knots``, (n, len(knots)).

    Hat ``j`` is 1 at ``knots[j]`` and 0 at the other knots, linear between them; the first
    is 1 below ``knots[0]`` and the last 1 above ``knots[-1]``. With nonnegative
    coefficients the combination of the columns is nondecreasing, C1, piecewise
    quadratic, and linear outside the knots.
    """
    s = np.asarray(s, dtype=float)
    k = np.asarray(knots, dtype=float)
    return _basis(s, k, np.maximum(s[:, None] - k[None, :], 0.0), _hat_coefficients(k))


def slope_values(s: NDArray[np.float64], knots: NDArray[np.float64]) -> NDArray[np.float64]:
    """The hat functions of :func:`slope_basis` themselves at ``s``, (n, len(knots))."""
    s = np.asarray(s, dtype=float)
    k = np.asarray(knots, dtype=float)
    return _values(np.maximum(s[:, None] - k[None, :], 0.0), _hat_coefficients(k))


def _basis(s, k, r, C) -> NDArray[np.float64]:
    """:func:`slope_basis` from ``r = relu(s - k)`` and ``C`` (:func:`_hat_coefficients`)."""
    out = (0.5 * r * r) @ C
    out[:, 0] += s - k[0]
    return out


def _values(r, C) -> NDArray[np.float64]:
    """:func:`slope_values` from ``r = relu(s - k)`` and ``C``."""
    out = r @ C
    out[:, 0] += 1.0
    return out


@functools.lru_cache(maxsize=64)
def _quantile_grid(n: int, n_knots: int) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The positions of ``n_knots`` equally spaced quantiles of ``n`` sorted values, and
    the values' positions (read-only: shared by every call)."""
    grid, positions = np.linspace(0.0, n - 1.0, n_knots), np.arange(n)
    grid.flags.writeable = positions.flags.writeable = False
    return grid, positions


def _knots(s: NDArray[np.float64], n_knots: int) -> NDArray[np.float64]:
    """``n_knots`` knots at equally spaced quantiles of the scores ``s`` (strictly increasing)."""
    order = np.sort(s)
    grid, positions = _quantile_grid(len(s), n_knots)
    q = np.interp(grid, positions, order)
    span = float(order[-1] - order[0])
    if span <= 0:
        span = 1.0
    # quantiles of tied scores coincide: spread them to a small positive spacing
    return q[0] + np.maximum.accumulate(q - q[0] + np.arange(n_knots) * 1e-9 * span)


def fit_monotone(
    s: NDArray[np.float64], y: NDArray[np.float64], w: NDArray[np.float64], n_knots: int
) -> tuple[NDArray[np.float64], float, NDArray[np.float64], float]:
    """Nondecreasing ``G`` of :func:`slope_basis` fitted to ``(s, y)``, weights ``w``.

    Returns (knots, intercept, slopes >= 0, weighted SSE). The intercept is free: it is the
    difference of two nonnegative coefficients of +1 and -1 columns.
    """
    knots = _knots(s, n_knots)
    r = np.sqrt(w)
    coef, sse = _nnls_fit(slope_basis(s, knots), y * r, r)
    return knots, float(coef[0] - coef[1]), coef[2:], sse


def _nnls_fit(
    B: NDArray[np.float64], yr: NDArray[np.float64], r: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """Nonnegative least squares of ``yr`` on ``[1, -1, B]``, rows weighted by ``r``
    (``yr`` already weighted); (coefficients, weighted SSE)."""
    A = np.empty((len(r), B.shape[1] + 2))
    A[:, 0] = r
    A[:, 1] = -r
    np.multiply(B, r[:, None], out=A[:, 2:])
    coef, norm = nnls(A, yr, maxiter=50 * A.shape[1])
    return coef, float(norm**2)


class SingleIndex(Surrogate):
    """Single-index surface ``y = G(theta . f(z))`` with ``G`` monotone (module docstring).

    Parameters
    ----------
    score_degree
        Degree of the score's monomials of the standardized inputs: 1 (a linear score,
        ``d`` coefficients) or 2 (with the squares and cross products, for a boundary
        that curves; ``d (d + 3) / 2`` coefficients).
    n_knots
        Knots of ``G'`` (the number of slopes of ``G``), at least 2; ``None`` (default):
        ``min(6, max(2, n // 2))`` for ``n`` uncensored training points (the slopes'
        signs, not their number, keep ``G`` from following noise: most end at zero).
    censor_below
        ``None`` (default) or a level: a training output at or below it is censored, it
        says only that ``G(s) <= censor_below`` there. ``G`` is fitted to the others, and a
        censored run whose fitted ``G`` exceeds the level adds its excess to the score's
        least squares. A two-region fit passes its region-1 runs so, with the
        threshold: they place the score's low end (the boundary) without bending ``G``.
    start
        ``None`` (default) or a margin to start from (:func:`margin_score`'s table, e.g.
        a change surface's classifier: the boundary is a level set of the margin of a
        branch ``y = F(m(x))``): the least-squares direction of its values on the
        score's features at the training points is one more start of the descent.
    margin
        ``None`` (default) or a margin (the same table) that *is* the score: only ``G``
        is fitted (an intercept and its slopes), ``score_degree`` unused.

    Attributes
    ----------
    center_, scale_
        Mean and standard deviation of each input (scale 1 for a constant input).
    powers_
        Monomial exponents of the score's features (no constant).
    fcenter_, fscale_
        Mean and standard deviation of each feature on the training points.
    theta_
        The score's coefficients on the standardized features, ``|theta_| = 1``.
    knots_, intercept_, slopes_
        ``G``: knots of its slopes (in score units), ``G(knots_[0]) = intercept_``,
        nonnegative slopes at the knots.
    training_sse_
        Weighted sum of squared residuals of the fit.
    """

    def __init__(
        self,
        score_degree: int = 1,
        n_knots: int | None = None,
        censor_below: float | None = None,
        start: dict[str, Any] | None = None,
        margin: dict[str, Any] | None = None,
    ) -> None:
        self.score_degree = score_degree
        self.n_knots = n_knots
        self.censor_below = censor_below
        self.start = start
        self.margin = margin

    def check_params(self) -> None:
        """``score_degree``: 1 or 2; ``n_knots``: ``None`` or an integer from 2 to 20;
        ``censor_below``: ``None`` or a number; ``start``, ``margin``: ``None`` or a
        margin table (:func:`margin_score`)."""
        as_int(self.score_degree, "surrogate.score_degree", low=1, high=2)
        as_optional(self.n_knots, as_int, "surrogate.n_knots", low=2, high=20)
        as_optional(self.censor_below, as_float, "surrogate.censor_below")
        for name in ("start", "margin"):
            check_margin(getattr(self, name), f"surrogate.{name}")

    def _n_features(self, n_features: int) -> int:
        return len(monomial_powers(n_features, int(self.score_degree))) - 1

    def n_coefficients(self, n_features: int) -> int:
        """Fewest points: the score's free coefficients (``p - 1``, none for a given
        ``margin``), an intercept, 2 slopes."""
        return 3 if self.margin is not None else self._n_features(n_features) + 2

    def _features(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.margin is not None:
            return margin_score(self.margin, X)[:, None]
        Z = (X - self.center_) / self.scale_
        return polynomial_features(Z, self.powers_)

    def fit(
        self, X: ArrayLike, y: ArrayLike, sample_weight: ArrayLike | None = None
    ) -> SingleIndex:
        """Fit the score and ``G``; ``sample_weight`` weights the squared residuals."""
        self.check_params()
        X, y = check_fit_data(self, X, y)
        n, d = X.shape
        w = (
            np.ones(n)
            if sample_weight is None
            else _check_sample_weight(sample_weight, X, ensure_non_negative=True)
        )
        if not (w > 0).any():
            raise UQInputError(
                "sample_weight", "all sample weights are zero", "give some weight > 0"
            )
        self.center_ = X.mean(axis=0)
        scale = X.std(axis=0)
        self.scale_ = np.where(scale > 0, scale, 1.0)
        fixed = self.margin is not None
        degree = 1 if fixed else int(self.score_degree)
        self.powers_ = monomial_powers(1 if fixed else d, degree)[1:]  # no constant
        F = self._features(X)
        self.fcenter_ = F.mean(axis=0)
        fscale = F.std(axis=0)
        self.fscale_ = np.where(fscale > 0, fscale, 1.0)
        F = (F - self.fcenter_) / self.fscale_
        cap = np.inf if self.censor_below is None else float(self.censor_below)
        censored = y <= cap if self.censor_below is not None else np.zeros(n, dtype=bool)
        n_fit = int((~censored).sum())
        if n_fit < 2:
            raise UQInputError(
                "surrogate.censor_below",
                f"leaves {n_fit} of {n} training outputs above {cap:.6g} to fit G",
                "lower it, or give more runs above it",
            )
        if self.n_knots is None:
            n_knots = min(MAX_KNOTS, max(2, n_fit // 2))
        else:
            n_knots = int(self.n_knots)
        linear = np.flatnonzero(self.powers_.sum(axis=1) == 1)
        if fixed:  # the margin is the score (increasing into the region): G alone
            self.theta_ = np.ones(1)
            self.training_sse_ = _Profile(F, y, w, censored, cap, n_knots)(self.theta_)[0]
        else:
            extra = None
            if self.start is not None:  # the margin's direction on these features
                extra = _start(F, margin_score(self.start, X), w)[None, :]
            self.theta_, self.training_sse_ = _fit_score(
                F, y, w, censored, cap, n_knots, linear, extra
            )
        s = (F @ self.theta_)[~censored]
        self.knots_, self.intercept_, self.slopes_, _ = fit_monotone(
            s, y[~censored], w[~censored], n_knots
        )
        return self

    def _score(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        return ((self._features(X) - self.fcenter_) / self.fscale_) @ self.theta_

    def predict(self, X: ArrayLike) -> NDArray[np.float64]:
        """``G(s(x))`` at ``X`` (n, d)."""
        X = check_predict_data(self, X)
        return self.intercept_ + slope_basis(self._score(X), self.knots_) @ self.slopes_

    def index(self, X: ArrayLike) -> NDArray[np.float64]:
        """The fitted score ``s(x)`` (``G``'s argument) at ``X``."""
        return self._score(check_predict_data(self, X))


MARGIN_KEYS = (
    "log",
    "reference",
    "center",
    "scale",
    "powers",
    "fcenter",
    "fscale",
    "direction",
    "side",
    "level",
)


def check_margin(value: object, field: str) -> None:
    """Refuse (:class:`UQInputError`) what is neither ``None`` nor a margin table."""
    if value is None:
        return
    if not isinstance(value, dict) or set(value) != set(MARGIN_KEYS):
        raise UQInputError(
            field, "is not a margin table", f"give None or a table of {', '.join(MARGIN_KEYS)}"
        )


def margin_score(margin: dict[str, Any], X: ArrayLike) -> NDArray[np.float64]:
    """A classifier's signed margin at ``X`` (n, d): ``side (g(V) - level)``.

    ``V = (U - center) / scale`` with ``U = log(X / reference)`` (``log`` true) or ``X``;
    ``g`` the decision function ``direction . (f(V) - fcenter) / fscale`` on the monomials
    ``f`` of exponents ``powers`` (no constant), or ``direction . V`` where ``powers`` is
    ``None`` (a power-law boundary). The table of a change surface's classifier is its
    ``classifier_margin()``.
    """
    X = np.asarray(X, dtype=float)
    U = np.log(np.maximum(X, 1e-300) / np.asarray(margin["reference"])) if margin["log"] else X
    V = (U - np.asarray(margin["center"])) / np.asarray(margin["scale"])
    if margin["powers"] is None:
        g = V @ np.asarray(margin["direction"])
    else:
        F = polynomial_features(V, np.asarray(margin["powers"]))[:, 1:]
        F = (F - np.asarray(margin["fcenter"])) / np.asarray(margin["fscale"])
        g = F @ np.asarray(margin["direction"])
    return float(margin["side"]) * (g - float(margin["level"]))


class _Profile:
    """The profile SSE of a score (``G`` refitted to it), with what does not depend on the
    score computed once: the uncensored rows, their weighted outputs, the weights' roots,
    the knots' quantile grid and the hat matrix's pattern. The same arithmetic, operation
    for operation, as :func:`fit_monotone` and :func:`slope_basis` (so the same fits to
    the bit), with fewer array calls: it is called some hundred times per fit."""

    def __init__(self, F, y, w, censored, cap, n_knots) -> None:
        self.F, self.y, self.w, self.cap, self.m = F, y, w, cap, n_knots
        self.censored = censored
        self.u = ~censored
        self.any_censored = bool(censored.any())
        self.r_u = np.sqrt(w[self.u])
        self.yr_u = y[self.u] * self.r_u
        n_fit = int(self.u.sum())
        self.grid, self.positions = _quantile_grid(n_fit, n_knots)
        self.ties = np.arange(n_knots) * 1e-9
        self.A = np.empty((n_fit, n_knots + 2))  # [r, -r, B * r], rewritten at every call
        self.A[:, 0] = self.r_u
        self.A[:, 1] = -self.r_u
        self.diagonal = np.arange(n_knots) * (n_knots + 1)  # flat indices of C's diagonal
        self.above = self.diagonal[:-1] + 1  # C[j, j + 1] (sse_many's batched hats)
        self.below = self.diagonal[:-1] + n_knots  # C[j + 1, j]
        self.maxiter = 50 * (n_knots + 2)

    def __call__(
        self, theta: NDArray[np.float64]
    ) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
        """Profile SSE of a score ``theta``, its residuals and ``G'`` at the runs.

        ``G`` is refitted to the uncensored runs; a censored run adds ``(G(s) - cap)^2``
        where ``G(s) > cap`` (its residual is 0 elsewhere).
        """
        y, censored = self.y, self.censored
        s = self.F @ theta
        s_fit = s[self.u] if self.any_censored else s
        order = np.sort(s_fit)
        lo, hi = float(order[0]), float(order[-1])
        if hi - lo <= 1e-12 * max(1.0, abs(lo), abs(hi)):
            return np.inf, np.zeros(len(y)), np.zeros(len(y))
        # _knots
        q = np.interp(self.grid, self.positions, order)
        span = hi - lo
        knots = q[0] + np.maximum.accumulate(q - q[0] + self.ties * span)
        C = _hat_coefficients(knots)
        relu = np.maximum(s[:, None] - knots[None, :], 0.0)
        B = _basis(s, knots, relu, C)
        if self.any_censored:
            B_fit = _basis(s_fit, knots, np.maximum(s_fit[:, None] - knots[None, :], 0.0), C)
        else:  # the same rows: the same basis
            B_fit = B
        A = self.A
        np.multiply(B_fit, self.r_u[:, None], out=A[:, 2:])
        coef = _nnls_solve(A, self.yr_u, self.maxiter)
        slopes = coef[2:]
        g = float(coef[0] - coef[1]) + B @ slopes
        r = y - g
        r[censored] = np.minimum(self.cap - g[censored], 0.0)
        return float(np.sum(self.w * r * r)), r, _values(relu, C) @ slopes

    def sse_many(self, thetas: NDArray[np.float64]) -> NDArray[np.float64]:
        """The profile SSE of each row of ``thetas``, as :meth:`__call__` (rounding
        aside: the array operations are batched over the rows), without the residuals."""
        F, y, m = self.F, self.y, self.m
        S = np.stack([F @ t for t in thetas], axis=1)  # (n, K)
        S_fit = S[self.u] if self.any_censored else S
        order = np.sort(S_fit, axis=0)
        lo, hi = order[0], order[-1]
        flat = hi - lo <= 1e-12 * np.maximum(1.0, np.maximum(np.abs(lo), np.abs(hi)))
        Q = np.stack([np.interp(self.grid, self.positions, o) for o in order.T])  # (K, m)
        knots = Q[:, :1] + np.maximum.accumulate(
            Q - Q[:, :1] + self.ties[None, :] * (hi - lo)[:, None], axis=1
        )
        inv = 1.0 / (knots[:, 1:] - knots[:, :-1])
        K = len(thetas)
        C = np.zeros((K, m * m))
        C[:, self.above] = inv
        C[:, self.below] = inv
        diag = np.zeros((K, m))
        diag[:, 1:] -= inv
        diag[:, :-1] -= inv
        C[:, self.diagonal] = diag
        C = C.reshape(K, m, m)
        relu = np.maximum(S.T[:, :, None] - knots[:, None, :], 0.0)  # (K, n, m)
        B = np.matmul(0.5 * relu * relu, C)
        B[:, :, 0] += S.T - knots[:, :1]
        B_fit = B[:, self.u] if self.any_censored else B
        A = self.A
        G = np.empty((K, len(y)))
        for k in range(K):
            if flat[k]:
                continue
            np.multiply(B_fit[k], self.r_u[:, None], out=A[:, 2:])
            coef = _nnls_solve(A, self.yr_u, self.maxiter)
            G[k] = float(coef[0] - coef[1]) + B[k] @ coef[2:]
        R = y[None, :] - G
        R[:, self.censored] = np.minimum(self.cap - G[:, self.censored], 0.0)
        out = np.sum(self.w[None, :] * R * R, axis=1)
        out[flat] = np.inf
        return out


def _raw_nnls():
    """scipy's own NNLS solver without the public wrapper's checks (the inputs here are
    finite and C-ordered), or ``None`` where this scipy has no such private solver or it
    does not give :func:`scipy.optimize.nnls`'s answer on a small problem (a private name
    may change between releases: then the public one is used, the same numbers)."""
    try:
        from scipy.optimize._slsqplib import nnls as raw
    except ImportError:  # pragma: no cover - another scipy layout
        return None
    A = np.array([[1.0, 0.0, 2.0], [1.0, 1.0, 0.0], [0.0, 1.0, 1.0], [2.0, 0.0, 1.0]])
    b = np.array([2.0, -1.0, 1.0, 3.0])
    try:
        x, _, info = raw(A, b, 150)
    except Exception:  # pragma: no cover - another signature
        return None
    same = info != 3 and np.array_equal(np.asarray(x), nnls(A, b, maxiter=150)[0])
    return raw if same else None


_nnls_raw = _raw_nnls()


def _nnls_solve(A: NDArray[np.float64], b: NDArray[np.float64], maxiter: int):
    """:func:`scipy.optimize.nnls` of ``A``, ``b`` (C-ordered, finite); the coefficients."""
    if _nnls_raw is None:  # pragma: no cover
        return nnls(A, b, maxiter=maxiter)[0]
    x, _, info = _nnls_raw(A, b, maxiter)
    if info == 3:
        raise RuntimeError("Maximum number of iterations reached.")
    return x


def _profile(
    F: NDArray[np.float64],
    y: NDArray[np.float64],
    w: NDArray[np.float64],
    censored: NDArray[np.bool_],
    cap: float,
    theta: NDArray[np.float64],
    n_knots: int,
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Profile SSE of a score ``theta``, its residuals and ``G'`` at the runs
    (:class:`_Profile`)."""
    return _Profile(F, y, w, censored, cap, n_knots)(theta)


def _start(F: NDArray[np.float64], target: NDArray[np.float64], w) -> NDArray[np.float64]:
    """Weighted least-squares direction of ``target`` on the centred features (unit norm)."""
    r = np.sqrt(w)
    A = np.column_stack([np.ones(len(F)), F]) * r[:, None]
    c, *_ = scipy.linalg.lstsq(A, target * r, lapack_driver="gelsy")
    theta = c[1:]
    norm = np.linalg.norm(theta)
    return theta / norm if norm > 0 else np.eye(F.shape[1])[0]


@functools.lru_cache(maxsize=8)
def _scan(p: int) -> NDArray[np.float64]:
    """The scan's unit directions in ``p`` dimensions (unscrambled Sobol points mapped to
    normals, signs both ways; read-only)."""
    from scipy.stats import norm, qmc

    sobol = qmc.Sobol(p, scramble=False).random_base2(SCAN_LOG2)
    scan = norm.ppf(np.clip(sobol, 1e-6, 1 - 1e-6))
    norms = np.linalg.norm(scan, axis=1)
    out = scan[norms > 1e-9] / norms[norms > 1e-9, None]
    out.flags.writeable = False
    return out


#: Score fits already made, by their inputs' bytes: a quadratic score's linear start is
#: the linear score's own fit to the same runs (a leave-one-out fold fits both), and the
#: jackknife of ``suggest`` and the interval refit the same folds.
_FITS: OrderedDict[bytes, tuple[NDArray[np.float64], float]] = OrderedDict()
_FITS_SIZE = 512
_FITS_LOCK = threading.Lock()


def _fit_key(F, y, w, censored, cap, n_knots, linear, extra=None) -> bytes:
    parts = [np.asarray(F.shape, dtype=np.int64), F, y, w, censored]
    if extra is not None:
        parts += [np.asarray(extra.shape, dtype=np.int64), extra]
    used = None if linear is None or len(linear) >= F.shape[1] else len(linear)  # as used
    head = repr((float(cap), int(n_knots), used))
    return head.encode() + b"".join(np.ascontiguousarray(a).tobytes() for a in parts)


def _fit_score(
    F: NDArray[np.float64],
    y: NDArray[np.float64],
    w: NDArray[np.float64],
    censored: NDArray[np.bool_],
    cap: float,
    n_knots: int,
    linear: NDArray[np.int64] | None = None,
    extra: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], float]:
    """Levenberg-Marquardt on the unit score ``theta`` (module docstring); (theta, SSE).

    ``linear``: the columns of ``F`` that are the linear features (the first ones), for a
    quadratic score: the linear score's fit is then one more start. ``extra``: more
    starts (rows), after the least-squares ones. A fit to the same inputs as one of the
    last :data:`_FITS_SIZE` is not made again (deterministic).
    """
    key = _fit_key(F, y, w, censored, cap, n_knots, linear, extra)
    with _FITS_LOCK:
        hit = _FITS.get(key)
        if hit is not None:
            _FITS.move_to_end(key)
    if hit is not None:
        return hit[0].copy(), hit[1]
    theta, sse = _fit_score_uncached(F, y, w, censored, cap, n_knots, linear, extra)
    with _FITS_LOCK:
        _FITS[key] = (theta.copy(), sse)
        while len(_FITS) > _FITS_SIZE:
            _FITS.popitem(last=False)
    return theta, sse


def _fit_score_uncached(F, y, w, censored, cap, n_knots, linear, extra=None):
    """:func:`_fit_score` itself."""
    u = ~censored
    starts = [_start(F[u], y[u], w[u]), _start(F[u], y[u] * np.abs(y[u]), w[u])]
    if censored.any():  # the whole response, the censored runs at their values
        starts += [_start(F, y, w), _start(F, y * np.abs(y), w)]

    profile = _Profile(F, y, w, censored, cap, n_knots)

    if linear is not None and len(linear) < F.shape[1]:
        # the linear score's own fit, its quadratic terms zero: the curvature a correction
        lin, _ = _fit_score(F[:, : len(linear)], y, w, censored, cap, n_knots)
        starts.append(np.concatenate([lin, np.zeros(F.shape[1] - len(linear))]))
    if F.shape[1] > 1:
        # a deterministic scan of the sphere (unscrambled Sobol points, signs both ways)
        starts += list(_scan(F.shape[1]))
    best, evaluated = _best_starts(profile, np.array(starts), float(np.sum(w * y * y)))
    for theta in [] if extra is None else list(extra):
        # a given start is descended from too, whatever its SSE: the fit is then at least
        # as good as without it (the same fit where it does no better)
        starts.append(theta)
        evaluated[len(starts) - 1] = profile(theta)
        best.append(len(starts) - 1)
    fits = [_descend(F, w, profile, starts[i], u, evaluated[i]) for i in best]
    return min(fits, key=lambda f: f[1])


#: Relative rounding the batched scan's SSE may differ by from the one start's own; the
#: starts within it of the second best are evaluated one by one (far more than enough:
#: the batched and the single evaluation differ in the last bits, if at all).
SCAN_ROUNDING = 1e-9


def _best_starts(
    profile: _Profile, starts: NDArray[np.float64], scale: float
) -> tuple[list[int], dict[int, tuple]]:
    """The two starts of least profile SSE (the first on ties), and their profiles.

    All are evaluated at once (:meth:`_Profile.sse_many`); those whose batched SSE is
    within :data:`SCAN_ROUNDING` of the second best are evaluated again one by one, and
    the two are chosen on those values: the choice of evaluating every start one by one.
    """
    batched = profile.sse_many(starts)
    cut = np.sort(batched)[min(1, len(batched) - 1)]
    if not np.isfinite(cut):  # the flat scores only: one by one, as they come
        near = np.arange(len(starts))
    else:
        near = np.flatnonzero(batched <= cut + SCAN_ROUNDING * (abs(cut) + scale))
    evaluated = {int(i): profile(starts[i]) for i in near}
    values = [evaluated[int(i)][0] for i in near]
    return [int(near[j]) for j in np.argsort(values, kind="stable")[:2]], evaluated


def _descend(F, w, profile, theta, u, at_start) -> tuple[NDArray[np.float64], float]:
    """Levenberg-Marquardt from ``theta`` on the profile SSE, ``at_start`` its profile
    there; (theta, SSE)."""
    sse, r, slope = at_start
    mu = 1e-3
    sw = np.sqrt(w)
    for _ in range(MAX_ITER):
        active = (r != 0) | u  # a censored run below its cap does not pull
        J = (slope[:, None] * F) * (sw * active)[:, None]
        JtJ = J.T @ J
        g = J.T @ (r * sw)
        diag = np.diag(JtJ).copy()
        diag = np.where(diag > 0, diag, 1.0)
        improved = False
        while mu < 1e8:
            try:
                step = np.linalg.solve(JtJ + mu * np.diag(diag), g)
            except np.linalg.LinAlgError:
                mu *= 10.0
                continue
            trial = theta + step
            trial /= np.linalg.norm(trial)
            sse_t, r_t, slope_t = profile(trial)
            if sse_t < sse * (1 - 1e-10):
                improved = sse - sse_t > 1e-9 * max(sse, 1e-300)
                theta, sse, r, slope = trial, sse_t, r_t, slope_t
                mu = max(mu / 10.0, 1e-9)
                break
            mu *= 10.0
        if not improved:
            break
    return theta, float(sse)
