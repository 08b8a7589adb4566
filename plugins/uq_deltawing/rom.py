"""Reduced-order aerodynamics: balanced reduction of the discrete-time vortex-lattice recursion.

The exact recursion (:meth:`uq_deltawing.vlm.AeroRecursion.dense`) is a stable
discrete-time system ``x_{k+1} = A x_k + B u_k``, ``y_k = C x_k + D u_k`` whose state
holds the last ``n_wake + 1`` shed trailing-edge rows (hundreds to a thousand states).
In step units it depends on the geometry and the mode set only, so one reduced model per
lattice and mode set serves every sample and speed.

Balanced reduction (Moore 1981; square-root method of Laub et al. 1987 / Tombs & Postlethwaite
1987): the controllability and observability Gramians ``P = A P A^T + B B^T``,
``Q = A^T Q A + C^T C`` (scipy's discrete Lyapunov solver), factors ``P = S S^T``,
``Q = R R^T`` and the SVD ``R^T S = U Sigma V^T`` give the balancing transformation
``T = S V Sigma^{-1/2}``, ``T^{-1} = Sigma^{-1/2} U^T R^T``, in whose coordinates both
Gramians equal ``Sigma = diag(sigma_1 >= sigma_2 >= ...)``, the Hankel singular values.
Keeping the first ``k`` balanced states:

- ``"truncate"``: balanced truncation (Moore 1981), drop the other states;
- ``"residualize"``: balanced singular-perturbation approximation (Fernando & Nicholson
  1982; Liu & Anderson 1989), set the discarded states to their steady values, which
  keeps the steady (DC) gain ``G(1)`` exact.

Both keep the reduced model stable and obey the error bound (Enns 1984; Glover 1984;
Al-Saggaf & Franklin 1987 for discrete time)
``||G - G_k||_inf <= 2 (sigma_{k+1} + ... + sigma_n)``.

The Gramians are formed explicitly, so Hankel singular values below about ``1e-8
sigma_1`` are not resolved; the balanced realization keeps the states above
``RANK_TOL sigma_1`` (the numerical minimal order), and a reduced model asked for more
states has that many.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = [
    "METHODS",
    "RANK_TOL",
    "BalancedRealization",
    "ReducedAero",
    "balance",
    "cached_balance",
    "frequency_response",
    "gramians",
    "hinf_bound",
    "reduce",
    "spectral_radius",
    "system_digest",
]

#: Reductions of a balanced realization.
METHODS = ("residualize", "truncate")
#: Version of the cached balanced realizations (bump when :func:`balance` changes).
CACHE_VERSION = 2
#: Hankel singular values below this fraction of the largest are numerical noise (the
#: Gramians are formed explicitly, so their square roots resolve about sqrt(eps)).
RANK_TOL = 1e-9


def spectral_radius(A: Array) -> float:
    """Largest ``|eigenvalue|`` of a square matrix (0 for an empty one)."""
    A = np.asarray(A, dtype=float)
    return float(np.abs(np.linalg.eigvals(A)).max()) if A.size else 0.0


def gramians(A: Array, B: Array, C: Array) -> tuple[Array, Array]:
    """Controllability and observability Gramians ``(P, Q)`` of a stable discrete system.

    Raises ``ValueError`` when ``A`` has an eigenvalue on or outside the unit circle (the
    Gramians, and balanced reduction, exist only for a stable system).
    """
    A, B, C = (np.asarray(a, dtype=float) for a in (A, B, C))
    rho = spectral_radius(A)
    if not rho < 1.0:
        raise ValueError(f"the system is not stable (spectral radius {rho:.6g} >= 1)")
    P = scipy.linalg.solve_discrete_lyapunov(A, B @ B.T)
    Q = scipy.linalg.solve_discrete_lyapunov(A.T, C.T @ C)
    return 0.5 * (P + P.T), 0.5 * (Q + Q.T)


def _sqrt_factor(G: Array) -> Array:
    """``S`` with ``S S^T = G`` for a symmetric positive semidefinite G (eigenvalues < 0
    from round-off are dropped)."""
    lam, vec = np.linalg.eigh(G)
    keep = lam > 0.0
    return vec[:, keep] * np.sqrt(lam[keep])


@dataclass(frozen=True, eq=False)
class BalancedRealization:
    """A stable system in balanced coordinates, states ordered by Hankel singular value.

    ``A, B, C, D`` have ``len(hsv)`` states (the numerical minimal order); ``hsv`` are the
    Hankel singular values, descending; ``full_order`` the state count of the original.
    """

    A: Array
    B: Array
    C: Array
    D: Array
    hsv: Array
    full_order: int

    @property
    def order(self) -> int:
        """States of the balanced realization (Hankel singular values kept)."""
        return int(self.hsv.shape[0])


def balance(A: Array, B: Array, C: Array, D: Array) -> BalancedRealization:
    """Balanced realization of a stable ``(A, B, C, D)`` by the square-root method."""
    A, B, C, D = (np.asarray(a, dtype=float) for a in (A, B, C, D))
    P, Q = gramians(A, B, C)
    S = _sqrt_factor(P)
    R = _sqrt_factor(Q)
    U, sig, Vt = np.linalg.svd(R.T @ S, full_matrices=False)
    r = int(np.count_nonzero(sig > RANK_TOL * sig[0])) if sig.size else 0
    U, sig, V = U[:, :r], sig[:r], Vt[:r].T
    root = 1.0 / np.sqrt(sig)
    T = (S @ V) * root  # (n, r)
    Ti = (U * root).T @ R.T  # (r, n), Ti @ T = I
    return BalancedRealization(Ti @ A @ T, Ti @ B, C @ T, D.copy(), sig, A.shape[0])


def cached_balance(A: Array, B: Array, C: Array, D: Array) -> BalancedRealization:
    """:func:`balance`, through the disk cache of :mod:`uq_deltawing.cache`.

    The key holds the digest of the exact ``(A, B, C, D)`` (so everything the reduction
    depends on: lattice, wake, step, mode set), :data:`RANK_TOL` and :data:`CACHE_VERSION`.
    """
    from uq_deltawing import cache

    key = {
        "kind": "deltawing-rom-balanced",
        "version": CACHE_VERSION,
        "rank_tol": RANK_TOL,
        "shape": [int(np.shape(A)[0]), int(np.shape(B)[1]), int(np.shape(C)[0])],
        "system": system_digest(A, B, C, D),
    }

    def compute() -> dict[str, Array]:
        bal = balance(A, B, C, D)
        return {
            "A": bal.A,
            "B": bal.B,
            "C": bal.C,
            "D": bal.D,
            "hsv": bal.hsv,
            "full_order": np.array(bal.full_order),
        }

    data = cache.cached(key, compute)
    return BalancedRealization(
        data["A"], data["B"], data["C"], data["D"], data["hsv"], int(data["full_order"])
    )


def reduce(bal: BalancedRealization, k: int, method: str = "residualize") -> ReducedAero:
    """The ``k``-state reduction of a balanced realization (``method`` in :data:`METHODS`).

    ``k`` above the balanced order gives the whole balanced realization.
    """
    if method not in METHODS:
        raise ValueError(f"unknown reduction {method!r}; use one of {METHODS}")
    if isinstance(k, bool) or int(k) != k or k < 1:
        raise ValueError(f"the number of states must be a positive integer, got {k!r}")
    k = min(int(k), bal.order)
    A, B, C, D = bal.A, bal.B, bal.C, bal.D
    A11, B1, C1 = A[:k, :k], B[:k], C[:, :k]
    if method == "truncate" or k == bal.order:
        Ar, Br, Cr, Dr = A11.copy(), B1.copy(), C1.copy(), D.copy()
    else:
        # discarded states at their steady values: x2 = (I - A22)^-1 (A21 x1 + B2 u)
        A12, A21, A22 = A[:k, k:], A[k:, :k], A[k:, k:]
        B2, C2 = B[k:], C[:, k:]
        lu = scipy.linalg.lu_factor(np.eye(A22.shape[0]) - A22)
        X = scipy.linalg.lu_solve(lu, np.hstack([A21, B2]))
        Xa, Xb = X[:, :k], X[:, k:]
        Ar, Br = A11 + A12 @ Xa, B1 + A12 @ Xb
        Cr, Dr = C1 + C2 @ Xa, D + C2 @ Xb
    return ReducedAero(
        np.ascontiguousarray(Ar),
        np.ascontiguousarray(Br),
        np.ascontiguousarray(Cr),
        np.ascontiguousarray(Dr),
        hsv=bal.hsv.copy(),
        method=method,
        full_order=bal.full_order,
    )


def hinf_bound(hsv: Array, k: int) -> float:
    """``2 * sum(hsv[k:])``: the bound on ``||G - G_k||_inf`` of a k-state reduction."""
    return float(2.0 * np.sum(np.asarray(hsv, dtype=float)[int(k) :]))


def frequency_response(A: Array, B: Array, C: Array, D: Array, theta: Array) -> NDArray:
    """``G(e^{i theta}) = C (zI - A)^-1 B + D`` (n_theta, r, m) at angles theta (rad/step).

    The Hessenberg form of A (once) keeps each frequency a cheap solve.
    """
    A, B, C, D = (np.asarray(a, dtype=float) for a in (A, B, C, D))
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    out = np.empty((theta.shape[0], *D.shape), dtype=complex)
    if A.shape[0] == 0:
        out[:] = D
        return out
    H, Z = scipy.linalg.hessenberg(A, calc_q=True)
    Bh, Ch = Z.T @ B, C @ Z
    eye = np.eye(A.shape[0])
    for i, t in enumerate(theta):
        out[i] = Ch @ np.linalg.solve(np.exp(1j * t) * eye - H, Bh) + D
    return out


def system_digest(A: Array, B: Array, C: Array, D: Array) -> str:
    """SHA-256 of the matrices' shapes and bytes (a cache key of everything a reduction
    depends on)."""
    h = hashlib.sha256()
    for a in (A, B, C, D):
        a = np.ascontiguousarray(a, dtype=np.float64)
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()[:32]


class ReducedAero:
    """A reduced aerodynamic recursion: dense ``(A, B, C, D)`` with ``k`` states.

    The coupled march and the flutter analysis take it wherever they take the exact
    recursion (both use :meth:`dense`); the state starts at zero (at rest, no wake), the
    zero state of the exact recursion.

    Attributes
    ----------
    hsv
        Hankel singular values of the exact recursion (descending).
    method
        ``"residualize"`` or ``"truncate"``.
    full_order
        States of the exact recursion.
    """

    def __init__(
        self,
        A: Array,
        B: Array,
        C: Array,
        D: Array,
        *,
        hsv: Array,
        method: str,
        full_order: int,
    ) -> None:
        self.A, self.B, self.C, self.D = A, B, C, D
        self.hsv = hsv
        self.method = method
        self.full_order = int(full_order)

    @property
    def n_states(self) -> int:
        """States of the reduced model."""
        return int(self.A.shape[0])

    @property
    def n_inputs(self) -> int:
        """Inputs ``[alpha, h qb, (h/U) qb']`` (1 + 2n)."""
        return int(self.B.shape[1])

    @property
    def n_outputs(self) -> int:
        """Modal generalized-force outputs (n)."""
        return int(self.C.shape[0])

    @property
    def error_bound(self) -> float:
        """``2 * sum`` of the discarded Hankel singular values."""
        return hinf_bound(self.hsv, self.n_states)

    def dense(self) -> tuple[Array, Array, Array, Array]:
        """Copies of ``(A, B, C, D)``: ``x_{k+1} = A x_k + B u_k``, ``y_k = C x_k + D u_k``."""
        return self.A.copy(), self.B.copy(), self.C.copy(), self.D.copy()
