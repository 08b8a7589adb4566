"""Linear flutter of the coupled delta wing from discrete-time eigenvalues.

The structure linearized about the undeformed plate, ``z = [qb, qb']``,

    z' = F z + G y,   F = [[0, I], [-(omega s)^2, -2 zeta omega s]],   G = [[0], [g I]],

is discretized with the trapezoidal rule on the aerodynamic step ``dt = L / U`` and
joined with the vortex-lattice recursion ``x_{k+1} = A x_k + B u_k``,
``y_k = C x_k + D u_k``, ``u_k = T z_k`` (``T`` maps z to ``[0, h qb, (h/U) qb']``),
exactly as the time march pairs them (force at step k from the wake state and input of
step k). The trapezoidal rule maps the imaginary axis onto the unit circle, so it adds no
numerical damping and the stability boundary is that of the aerodynamic discretization.
Eigenvalues ``mu`` of the transition matrix give ``lambda = log(mu) / dt``; the flutter
speed is the lowest U where ``max Re(lambda)`` crosses zero (scan, then Brent bisection).

Solvers (``method``): ``"dense"`` takes all eigenvalues (``numpy.linalg.eigvals``),
``"shift-invert"`` only those nearest the unit-circle points of the structural
frequencies (and of the previous speed's critical frequency): shift-invert Arnoldi
(``scipy.sparse.linalg.eigs``, a sparse LU of ``T - sigma I``) on the sparse one-step
matrix, whose only dense rows are the 2n structural and the n_spanwise shed-circulation
rows. ``"auto"`` is dense up to :data:`DENSE_MAX_STATES` states. Every eigenvalue within
the disk about a shift that holds the :data:`EIGS_PER_SHIFT` nearest is found, and the
disks are made to overlap along the unit circle (a shift is added in any gap), so
shift-invert misses the most unstable eigenvalue only if that lies outside the band they
cover about the arc of the structural frequencies: farther off the unit circle than the
smallest disk radius r (a growth or decay rate above about ``r / dt``; r is 0.02 to 0.07
at the converged options, i.e. hundreds of 1/s), or at a frequency beyond the highest
structural one plus ``r / (2 pi dt)``. Flutter, a structural branch crossing the circle,
lies inside; the tests compare both solvers on small lattices over 5-200 m/s.

Scaling: in reduced time the system depends on U only through ``omega s L / U`` and on h
through the mass ratio, so ``U_f(h, E) = sqrt(E / E_ref) U_f(h, E_ref)`` exactly; the
per-sample flutter speed uses it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import optimize, sparse
from scipy.sparse.linalg import ArpackNoConvergence, eigs

from uqcore.options import as_choice

Array = NDArray[np.float64]

#: The eigenvalue solvers of :func:`eigen` and everything built on it.
METHODS = ("auto", "dense", "shift-invert")
#: ``method = "auto"`` solves densely up to this many states (wake, bound and structural):
#: below about 400 (3 modes) to 700 (10 modes) dense is faster, and at 800 it takes about
#: 0.5 s per speed (``examples/validation/converged_config.py crossover``).
DENSE_MAX_STATES = 800
#: Eigenvalues shift-invert Arnoldi finds per shift (the nearest to it).
EIGS_PER_SHIFT = 10


@dataclass(frozen=True)
class LinearCoupling:
    """Everything the linear coupled system needs, at the reference (h, E) modal data.

    Attributes
    ----------
    omega
        (n,) reference circular frequencies, rad/s.
    damping_ratio
        Modal damping ratio.
    A, B, C, D
        Dense aerodynamic recursion (``AeroRecursion.dense()``); inputs
        ``[alpha, h qb, (h/U) qb']``, outputs the n projected pressures.
    step_length
        Aerodynamic step, m (``dt = step_length / U``).
    load_factor
        ``0.5 rho_air / (rho_plate c^2)``, so that ``g = load_factor U^2 / h^2``.
    """

    omega: Array
    damping_ratio: float
    A: Array
    B: Array
    C: Array
    D: Array
    step_length: float
    load_factor: float

    @property
    def n_modes(self) -> int:
        return int(np.asarray(self.omega).shape[0])

    @property
    def n_states(self) -> int:
        """States of the coupled one-step matrix: 2n structural plus the aerodynamic ones."""
        return 2 * self.n_modes + int(np.asarray(self.A).shape[0])

    @cached_property
    def sparse_A(self) -> sparse.csr_matrix:
        """``A`` as a sparse matrix (the delay line: a shift plus the shed rows)."""
        return sparse.csr_matrix(np.asarray(self.A, dtype=float))


def _structural_blocks(
    lc: LinearCoupling, scale: float, thickness: float, velocity: float
) -> tuple[float, Array, Array, Array]:
    """The step ``dt`` and the blocks of one sample's coupled step: the structural
    state matrix ``F``, the load input ``G`` and the aerodynamic input map ``T``."""
    n = lc.n_modes
    U, h, s = float(velocity), float(thickness), float(scale)
    dt = lc.step_length / U
    g = lc.load_factor * U**2 / h**2
    w = np.asarray(lc.omega, dtype=float) * s
    F = np.zeros((2 * n, 2 * n))
    F[:n, n:] = np.eye(n)
    F[n:, :n] = -np.diag(w**2)
    F[n:, n:] = -np.diag(2.0 * lc.damping_ratio * w)
    G = np.zeros((2 * n, n))
    G[n:] = g * np.eye(n)
    T = np.zeros((1 + 2 * n, 2 * n))
    T[1 : 1 + n, :n] = h * np.eye(n)
    T[1 + n :, n:] = (h / U) * np.eye(n)
    return dt, F, G, T


def transition_matrix(lc: LinearCoupling, scale: float, thickness: float, velocity: float) -> Array:
    """One-step transition matrix of ``[z; x]`` for one sample (h, s, U)."""
    n = lc.n_modes
    dt, F, G, T = _structural_blocks(lc, scale, thickness, velocity)
    A, B, C, D = (np.asarray(a, dtype=float) for a in (lc.A, lc.B, lc.C, lc.D))
    nx = A.shape[0]
    half = 0.5 * dt
    GD = G @ (D @ T)
    M = np.eye(2 * n) - half * F - half * GD
    Pz = np.eye(2 * n) + half * F + half * GD + half * G @ (C @ (B @ T))
    Px = half * G @ (C @ (np.eye(nx) + A))
    top = np.linalg.solve(M, np.hstack([Pz, Px]))
    bottom = np.hstack([B @ T, A])
    return np.vstack([top, bottom])


def sparse_transition_matrix(
    lc: LinearCoupling, scale: float, thickness: float, velocity: float
) -> sparse.csc_matrix:
    """:func:`transition_matrix` as a sparse matrix, built without the dense ``A``."""
    n = lc.n_modes
    dt, F, G, T = _structural_blocks(lc, scale, thickness, velocity)
    A = lc.sparse_A
    B, C, D = (np.asarray(a, dtype=float) for a in (lc.B, lc.C, lc.D))
    half = 0.5 * dt
    GD = G @ (D @ T)
    M = np.eye(2 * n) - half * F - half * GD
    Pz = np.eye(2 * n) + half * F + half * GD + half * G @ (C @ (B @ T))
    CA = np.asarray((A.T @ C.T).T)  # C A without the dense A
    Px = half * G @ (C + CA)
    top = np.linalg.solve(M, np.hstack([Pz, Px]))
    bottom = sparse.hstack([sparse.csr_matrix(B @ T), A])
    return sparse.vstack([sparse.csr_matrix(top), bottom]).tocsc()


def check_method(method: str, n_states: int) -> str:
    """The solver ``method`` resolves to (``"auto"``: dense up to :data:`DENSE_MAX_STATES`).

    Raises :class:`~uqcore.errors.UQInputError` naming ``method`` for an unknown one.
    """
    as_choice(method, "method", METHODS)
    if method == "auto":
        return "dense" if n_states <= DENSE_MAX_STATES else "shift-invert"
    return method


def shifts(
    lc: LinearCoupling, scale: float, velocity: float, hints_hz: tuple[float, ...] = ()
) -> Array:
    """Unit-circle shifts ``exp(i omega dt)`` at the structural frequencies and ``hints_hz``.

    The angles are folded into [0, pi] (eigenvalues come in conjugate pairs); shifts closer
    than 1e-3 rad to an earlier one are dropped.
    """
    dt = lc.step_length / float(velocity)
    w = np.asarray(lc.omega, dtype=float) * float(scale)
    w = w * np.sqrt(1.0 - lc.damping_ratio**2)
    omegas = np.concatenate([2 * np.pi * np.asarray(hints_hz, dtype=float), w])
    theta = np.abs(np.angle(np.exp(1j * omegas * dt)))
    kept: list[float] = []
    for t in theta:
        if all(abs(t - k) > 1e-3 for k in kept):
            kept.append(float(t))
    return np.exp(1j * np.array(kept))


def _shift_invert(t: sparse.csc_matrix, sigmas: Array, max_extra: int = 16) -> Array:
    """The :data:`EIGS_PER_SHIFT` eigenvalues nearest each unit-circle shift, merged.

    All eigenvalues inside the disk of each shift (radius: its farthest one found) are
    found. Where two neighbouring disks do not overlap on the unit circle a shift is added
    between them (at most ``max_extra``), so the disks cover one band about the arc from
    the lowest to the highest shift.
    """
    N = t.shape[0]
    k = min(EIGS_PER_SHIFT, N - 2)
    # a fixed start vector: ARPACK's own random one changes from call to call
    v0 = np.random.default_rng(0).standard_normal(N).astype(complex)
    tc = t.astype(complex)
    found: list[complex] = []
    disks: list[tuple[float, float]] = []  # (angle, radius)
    todo = [complex(x) for x in sigmas]
    extra = 0
    while todo:
        for sigma in todo:
            try:
                mu = eigs(tc, k=k, sigma=sigma, v0=v0, return_eigenvectors=False)
            except ArpackNoConvergence:  # a larger Krylov space, once
                ncv = min(N - 1, 4 * k + 1)
                mu = eigs(tc, k=k, sigma=sigma, v0=v0, ncv=ncv, return_eigenvectors=False)
            disks.append((float(np.angle(sigma)), float(np.abs(mu - sigma).max())))
            for m in mu:
                if all(abs(m - f) > 1e-10 * max(1.0, abs(m)) for f in found):
                    found.append(complex(m))
        disks.sort()
        todo = []
        for (a0, r0), (a1, r1) in zip(disks[:-1], disks[1:], strict=True):
            if 2.0 * np.sin(0.5 * (a1 - a0)) > r0 + r1 and extra < max_extra:
                todo.append(complex(np.exp(0.5j * (a0 + a1))))
                extra += 1
    return np.array(found, dtype=complex)


def eigen(
    lc: LinearCoupling,
    scale: float,
    thickness: float,
    velocity: float,
    method: str = "auto",
    hints_hz: tuple[float, ...] = (),
) -> tuple[Array, Array]:
    """Continuous-equivalent eigenvalues ``log(mu)/dt`` (sorted by real part, descending).

    Returns ``(lam, mu)``; eigenvalues ``mu = 0`` (pure delays of the wake) are dropped.
    ``method`` (see :data:`METHODS`): ``"dense"`` gives all of them, ``"shift-invert"``
    those nearest :func:`shifts` (structural frequencies and ``hints_hz``).
    """
    how = check_method(method, lc.n_states)
    if how == "dense":
        mu = np.linalg.eigvals(transition_matrix(lc, scale, thickness, velocity))
    else:
        t = sparse_transition_matrix(lc, scale, thickness, velocity)
        mu = _shift_invert(t, shifts(lc, scale, velocity, hints_hz))
    mu = mu[np.abs(mu) > 1e-12]
    dt = lc.step_length / float(velocity)
    lam = np.log(mu.astype(complex)) / dt
    idx = np.argsort(-lam.real)
    return lam[idx], mu[idx]


def critical_eigenvalue(
    lc: LinearCoupling,
    scale: float,
    thickness: float,
    velocity: float,
    method: str = "auto",
    hints_hz: tuple[float, ...] = (),
) -> complex:
    """The oscillatory eigenvalue ``lambda`` (``Im > 0``) of largest real part, 1/s.

    Without oscillatory eigenvalues, the one of largest real part.
    """
    lam, _ = eigen(lc, scale, thickness, velocity, method, hints_hz)
    osc = lam[lam.imag > 1e-6]
    return complex(osc[np.argmax(osc.real)] if osc.size else lam[0])


def growth_rate(
    lc: LinearCoupling, scale: float, thickness: float, velocity: float, method: str = "auto"
) -> float:
    """Largest real part of the oscillatory eigenvalues, 1/s (positive: unstable).

    Only eigenvalues with a positive imaginary part near a structural frequency band count
    (``Im lambda > 0``): flutter is an oscillatory instability. ``method``: see
    :func:`eigen`.
    """
    return critical_eigenvalue(lc, scale, thickness, velocity, method).real


@dataclass(frozen=True)
class FlutterPoint:
    """The linear flutter speed (m/s), frequency (Hz) and the critical mode's index."""

    speed: float
    frequency_hz: float


def flutter_point(
    lc: LinearCoupling,
    scale: float,
    thickness: float,
    u_min: float = 5.0,
    u_max: float = 200.0,
    n_scan: int = 40,
    xtol: float = 1e-4,
    method: str = "auto",
) -> FlutterPoint:
    """Lowest U in [u_min, u_max] where the coupled system loses stability.

    Scans ``n_scan`` geometrically spaced speeds for the first change of
    :func:`growth_rate` from negative to positive, then refines with Brent's method to
    ``xtol`` m/s. Returns NaN speed and frequency when no such change is found.
    ``method``: see :func:`eigen`; with shift-invert, each speed also shifts at the
    critical frequency of the speed before.
    """
    check_method(method, lc.n_states)
    last: list[complex] = []

    def crit(U: float) -> complex:
        hints = (last[-1].imag / (2 * np.pi),) if last and last[-1].imag > 0 else ()
        lam = critical_eigenvalue(lc, scale, thickness, U, method, hints)
        last.append(lam)
        return lam

    def rate(U: float) -> float:
        return crit(U).real

    grid = np.geomspace(u_min, u_max, n_scan)
    prev_u, prev_r = grid[0], rate(grid[0])
    for U in grid[1:]:
        r = rate(U)
        if r > 0 >= prev_r:  # first loss of stability (a spurious instability at the
            # very lowest speeds, where dt = L / U is huge, is skipped)
            uf = optimize.brentq(rate, prev_u, U, xtol=xtol)
            return FlutterPoint(float(uf), float(crit(uf).imag / (2 * np.pi)))
        prev_u, prev_r = U, r
    return FlutterPoint(float("nan"), float("nan"))


def flutter_speeds(
    lc: LinearCoupling,
    scale_of: Callable[[Array, Array], Array],
    thickness: Array,
    youngs_modulus: Array,
    youngs_modulus_ref: float,
    max_exact: int = 12,
    method: str = "auto",
    **kw: Any,
) -> tuple[Array, Array]:
    """Per-sample linear flutter speed and frequency for arrays of (h, E).

    Uses ``U_f(h, E) = sqrt(E/E_ref) U_f(h, E_ref)`` (frequency likewise). With at most
    ``max_exact`` distinct thicknesses each is solved exactly; otherwise ``U_f(h, E_ref)``
    and ``f_f(h, E_ref)`` are solved at ``max_exact`` Chebyshev nodes over the thickness
    range and interpolated by a polynomial (smooth while the critical mode does not
    switch; the error is checked in the tests). ``method``: see :func:`eigen`.
    """
    check_method(method, lc.n_states)
    h = np.asarray(thickness, dtype=float)
    E = np.asarray(youngs_modulus, dtype=float)
    root = np.sqrt(E / youngs_modulus_ref)
    uniq = np.unique(h)

    def solve(hs: Array) -> tuple[Array, Array]:
        s = scale_of(hs, np.full_like(hs, youngs_modulus_ref))
        pts = [
            flutter_point(lc, float(si), float(hi), method=method, **kw) for si, hi in zip(s, hs)
        ]
        return np.array([p.speed for p in pts]), np.array([p.frequency_hz for p in pts])

    if uniq.size <= max_exact:
        us, fs = solve(uniq)
        idx = np.searchsorted(uniq, h)
        return root * us[idx], root * fs[idx]
    lo, hi = float(uniq[0]), float(uniq[-1])
    k = np.arange(max_exact)
    nodes = 0.5 * (lo + hi) + 0.5 * (hi - lo) * np.cos(np.pi * (k + 0.5) / max_exact)
    us, fs = solve(nodes)
    x = (2 * h - lo - hi) / (hi - lo)
    xn = (2 * nodes - lo - hi) / (hi - lo)
    cu = np.polynomial.chebyshev.chebfit(xn, us, max_exact - 1)
    cf = np.polynomial.chebyshev.chebfit(xn, fs, max_exact - 1)
    return (
        root * np.polynomial.chebyshev.chebval(x, cu),
        root * np.polynomial.chebyshev.chebval(x, cf),
    )
