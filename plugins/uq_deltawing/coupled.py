"""Batched fluid-structure time march of the nonlinear aeroelastic delta wing.

Couples the out-of-plane modal equations of the von Karman plate (Attar & Dowell 2006,
eq. 8, in-plane modes condensed; contract in ``docs/dev/deltawing-interfaces.md``)

    qb'' + 2 zeta omega s qb' + (omega s)^2 qb + s^2 K(qb, qb, qb) = g y

with the discrete-time vortex-lattice recursion (eq. 16) that gives the projected
pressures ``y``. Per sample: ``s`` the frequency scale of (h, E), ``g = 0.5 rho_air U^2 /
(rho_plate h^2 c^2)`` and the aerodynamic input ``u = [alpha, h qb, (h/U) qb']``.

Time integration is the paper's: Hamming's fourth-order predictor-corrector with modifier
(:mod:`uq_deltawing.hamming` gives the formulas), started by three RK4 steps, with a
fluid-structure subiteration of the corrector (the aerodynamic load re-evaluated at the
corrected state) until the generalized forces change by less than ``subiteration_tol``
(relative) or ``max_subiterations`` passes. The aerodynamic state is advanced once per
step, with the final structural state of the step.

Batching: the step length in metres is fixed by the lattice, so ``dt = step_length / U``
differs per sample while the aerodynamic recursion per step does not. Samples are sorted
by step count; at step k the still-running samples are a prefix of the sorted batch. Per
step, one matrix-matrix product over that prefix advances the aerodynamic state (the wake
history of every sample times the influence matrices), and one compiled kernel (numba)
does the structural work: by default :mod:`uq_deltawing.soa_kernel`, vectorized across
samples in tiles of 64 (``kernel="soa"``), or the per-sample scalar loop below
(``kernel="scalar"``, kept for comparison). Each sample's arithmetic is independent of the
others, so its result does not depend on the batch it ran in; a sample whose response
blows up is zeroed, frozen and reported in ``failures``.
"""

from __future__ import annotations

import contextlib
import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numba
import numpy as np
from numpy.typing import NDArray

from uq_deltawing import soa_kernel
from uq_deltawing.soa_kernel import TILE
from uqcore.errors import UQInputError

Array = NDArray[np.float64]


@contextlib.contextmanager
def _blas_threads(n: int | None) -> Iterator[None]:
    """Limit BLAS threads for the march (the per-step products are small; extra threads
    only contend, badly so on a shared machine). ``None`` leaves BLAS alone."""
    if n is None:
        yield
        return
    try:
        from threadpoolctl import threadpool_limits  # ships with scikit-learn
    except ImportError:  # pragma: no cover
        yield
        return
    with threadpool_limits(limits=int(n), user_api="blas"):
        yield


#: Default largest omega_max * s * dt of a structural step (Hamming's method: stable up to
#: about 0.75 on the imaginary axis, numerical damping ~1e-3 per cycle at 0.5).
OMEGA_DT_MAX = 0.5

#: |qb| (deflection over thickness) beyond which a sample is declared diverged. The von
#: Karman plate is meaningless long before (w = 1000 h).
DIVERGENCE_LIMIT = 1.0e3


class AeroRecursion(Protocol):
    """The reduced discrete-time aerodynamics (see ``docs/dev/deltawing-interfaces.md``)."""

    def initial_state(self, batch: int) -> Any: ...

    def output(self, state: Any, u: Array) -> Array: ...

    def advance(self, state: Any, u: Array) -> Any: ...

    def dense(self) -> tuple[Array, Array, Array, Array]: ...


@dataclass(frozen=True)
class Structure:
    """Modal data of the plate at the reference (h, E): what the march needs.

    Attributes
    ----------
    omega
        (n,) natural circular frequencies, rad/s.
    cubic
        (n, n, n, n) condensed cubic stiffness ``K[o, r, s, t]``, 1/s^2.
    damping_ratio
        Modal damping ratio zeta (all modes).
    tip_shape
        (n,) mode shapes at the tip, so that ``w_tip / h = tip_shape @ qb``.
    """

    omega: Array
    cubic: Array
    damping_ratio: float
    tip_shape: Array

    @property
    def n_modes(self) -> int:
        return int(np.asarray(self.omega).shape[0])


@dataclass
class MarchResult:
    """Outputs of :func:`march`, per sample in the order given."""

    rms_tip: Array
    peak_tip: Array
    lco_frequency_hz: Array
    n_steps: NDArray[np.int64]
    dt: Array
    failures: dict[int, str] = field(default_factory=dict)
    max_subiterations_used: int = 0
    final_state: Array | None = None  # (batch, 2n): [qb, qb'] at each sample's last step
    substeps: NDArray[np.int64] | None = None  # structural steps per aerodynamic step
    q_history: Array | None = None  # (n_steps_max + 1, batch, n), NaN after a sample ends
    tip_history: Array | None = None  # (n_steps_max + 1, batch)


def cubic_force(cubic_flat: Array, q: Array) -> Array:
    """``sum_rst K[o,r,s,t] q_r q_s q_t`` for a batch ``q`` (b, n); ``cubic_flat`` (n^3, n)."""
    b, n = q.shape
    q2 = (q[:, :, None] * q[:, None, :]).reshape(b, n * n)
    q3 = (q2[:, :, None] * q[:, None, :]).reshape(b, n * n * n)
    return _rows_dot(q3, cubic_flat)


def compact_cubic(cubic: Array) -> tuple[NDArray[np.int64], Array]:
    """Monomials ``r <= s <= t`` and coefficients (n_mono, n) of the cubic force.

    ``force_o = sum_m coef[m, o] q_r q_s q_t``; exact for any K because the monomial is
    symmetric in (r, s, t): the coefficient is the sum of K over the permutations.
    """
    K = np.asarray(cubic, dtype=float)
    n = K.shape[0]
    triples = [t for t in itertools.combinations_with_replacement(range(n), 3)]
    coef = np.zeros((len(triples), n))
    for m, (r, s, t) in enumerate(triples):
        for p in set(itertools.permutations((r, s, t))):
            coef[m] += K[:, p[0], p[1], p[2]]
    return np.array(triples, dtype=np.int64), coef


class NullAero:
    """Aerodynamics switched off: zero force (energy checks, structure-only runs)."""

    def __init__(self, n_outputs: int, n_inputs: int) -> None:
        self.n_outputs = n_outputs
        self.n_inputs = n_inputs

    def initial_state(self, batch: int) -> Array:
        return np.zeros((batch, 0))

    def output(self, state: Array, u: Array) -> Array:
        return np.zeros((u.shape[0], self.n_outputs))

    def advance(self, state: Array, u: Array) -> Array:
        return state

    def dense(self) -> tuple[Array, Array, Array, Array]:
        r, m = self.n_outputs, self.n_inputs
        return np.zeros((0, 0)), np.zeros((0, m)), np.zeros((r, 0)), np.zeros((r, m))


# -- the aerodynamic recursion in "one product per step" form ------------------------------
class _StepAero:
    """An aerodynamic recursion written so one step is one matrix product per tile.

    Samples are held in tiles of ``TILE`` columns (``(n_tiles, rows, TILE)`` arrays); per
    step and tile, with the stored history ``H_k`` (p, TILE), ``P = M^T H_k``
    (p_new + r, TILE) and then

        new_k        = P[:p_new] + Bn u_k               (what enters the history)
        y_free_{k+1} = P[p_new:] + Cy new_k + Cu u_k
        y_{k+1}      = y_free_{k+1} + D u_{k+1}

    Every product has the same shape whatever the batch, so a sample's arithmetic does not
    depend on the batch it runs in (BLAS picks its blocking, and so its rounding, by shape).
    Two realizations: a delay line of shed trailing-edge circulations (the vortex lattice,
    a ring buffer so nothing is copied) and a dense state ``x`` (any (A, B, C, D)).
    """

    MT: Array  # (p_new + r, p)
    Bn: Array
    Cy: Array
    Cu: Array
    D: Array
    p_new: int

    def history(self, n_tiles: int) -> Array:
        """(n_tiles, p, TILE) history of the first ``n_tiles`` tiles (a view)."""
        raise NotImplementedError

    def commit(self, new: Array, n_tiles: int) -> None:
        """Enter ``new`` (n_tiles, p_new, TILE) as the newest history entry."""
        raise NotImplementedError

    def zero_samples(self, idx: NDArray[np.intp]) -> None:
        """Clear the history of the samples ``idx`` (failed samples)."""
        raise NotImplementedError

    def product(self, n_tiles: int, out: Array) -> None:
        """``out[:n_tiles] = M^T H_k`` tile by tile (fixed (p_new + r, p) @ (p, TILE))."""
        if self.MT.shape[1]:
            np.matmul(self.MT, self.history(n_tiles), out=out[:n_tiles])


class _DelayLineAero(_StepAero):
    """Adapter of :class:`uq_deltawing.vlm.AeroRecursion` (delay-line form).

    Uses its matrices ``t_u, t_delay, c_u, c_delay, d_u``:
    ``g_k = T_u u_k - sum_d T_d g_{k-d}``, ``y_k = sum_d C_d g_{k-d} + D_u u_k + C_u u_{k-1}``.
    The wake part of ``y_{k+1}`` is ``C_1 g_k + sum_{d<L} C_{d+1} g_{k-d}``, so both come
    from the window of step k in one product. The ring buffer holds each entry twice
    (blocks ``pos`` and ``pos + L``), so the window is one contiguous block of rows.
    """

    def __init__(self, rec: Any, n_tiles: int) -> None:
        t_delay = np.asarray(rec.t_delay, dtype=float)  # (L, ns, ns)
        c_delay = np.asarray(rec.c_delay, dtype=float)  # (L, r, ns)
        L, ns, _ = t_delay.shape
        r = c_delay.shape[1]
        # window oldest first: block i holds delay L - i
        t_win = -t_delay[::-1].transpose(0, 2, 1).reshape(L * ns, ns)
        c_shift = np.zeros_like(c_delay)
        c_shift[: L - 1] = c_delay[1:]  # coefficient of g_{k-d} in y_{k+1}, d = 1..L
        c_win = c_shift[::-1].transpose(0, 2, 1).reshape(L * ns, r)
        self.MT = np.ascontiguousarray(np.hstack([t_win, c_win]).T)
        self.Bn = np.ascontiguousarray(rec.t_u, dtype=float)
        self.Cy = np.ascontiguousarray(c_delay[0])
        self.Cu = np.ascontiguousarray(rec.c_u, dtype=float)
        self.D = np.ascontiguousarray(rec.d_u, dtype=float)
        self.p_new = ns
        self.L, self.ns = L, ns
        self.buf = np.zeros((n_tiles, 2 * L * ns, TILE))
        self.pos = L - 1  # window = blocks pos + 1 .. pos + L

    def history(self, n_tiles: int) -> Array:
        lo = (self.pos + 1) * self.ns
        return self.buf[:n_tiles, lo : lo + self.L * self.ns]

    def commit(self, new: Array, n_tiles: int) -> None:
        self.pos = (self.pos + 1) % self.L
        a, b = self.pos * self.ns, (self.pos + self.L) * self.ns
        self.buf[:n_tiles, a : a + self.ns] = new[:n_tiles]
        self.buf[:n_tiles, b : b + self.ns] = new[:n_tiles]

    def zero_samples(self, idx: NDArray[np.intp]) -> None:
        self.buf[idx // TILE, :, idx % TILE] = 0.0


class _DenseAero(_StepAero):
    """Any recursion given by its dense (A, B, C, D); the state is x itself."""

    def __init__(self, A: Array, B: Array, C: Array, D: Array, n_tiles: int) -> None:
        A, B, C, D = (np.asarray(a, dtype=float) for a in (A, B, C, D))
        nx = A.shape[0]
        self.MT = np.ascontiguousarray(np.vstack([A, C @ A])) if nx else np.zeros((C.shape[0], 0))
        self.Bn = np.ascontiguousarray(B)
        self.Cy = np.zeros((C.shape[0], nx))
        self.Cu = np.ascontiguousarray(C @ B) if nx else np.zeros_like(D)
        self.D = np.ascontiguousarray(D)
        self.p_new = nx
        self.x = np.zeros((n_tiles, nx, TILE))

    def history(self, n_tiles: int) -> Array:
        return self.x[:n_tiles]

    def commit(self, new: Array, n_tiles: int) -> None:
        self.x[:n_tiles] = new[:n_tiles]

    def zero_samples(self, idx: NDArray[np.intp]) -> None:
        self.x[idx // TILE, :, idx % TILE] = 0.0


def step_form(aero: Any, n_tiles: int) -> _StepAero:
    """The one-product-per-step form of an aerodynamic recursion (see :class:`_StepAero`)."""
    if all(hasattr(aero, a) for a in ("t_delay", "c_delay", "t_u", "c_u", "d_u")):
        return _DelayLineAero(aero, n_tiles)
    return _DenseAero(*aero.dense(), n_tiles)


# -- the compiled per-step kernel ----------------------------------------------------------
#: LLVM fast-math flags without "no NaN / no inf", so the divergence guard still sees NaN.
_FAST = {"contract", "reassoc", "arcp", "nsz"}


@numba.njit(cache=True, fastmath=_FAST, inline="always", error_model="numpy")
def _deriv(z, yfree, Dm, alpha, h, hU, g, kl, cl, s2, tri, coef, u, out_f, out_force):
    """Derivative ``[qd, acc]`` and force ``g y`` of one sample at ``z = [q, qd]``."""
    n = kl.shape[0]
    m = u.shape[0]
    u[0] = alpha
    for i in range(n):
        u[1 + i] = h * z[i]
        u[1 + n + i] = hU * z[n + i]
    for o in range(n):
        acc = yfree[o]
        for j in range(m):
            acc += Dm[o, j] * u[j]
        out_force[o] = g * acc
    for o in range(n):
        out_f[o] = z[n + o]
        out_f[n + o] = out_force[o] - cl[o] * z[n + o] - kl[o] * z[o]
    for mm in range(tri.shape[0]):
        mono = s2 * z[tri[mm, 0]] * z[tri[mm, 1]] * z[tri[mm, 2]]
        for o in range(n):
            out_f[n + o] -= coef[mm, o] * mono


@numba.njit(cache=True, fastmath=_FAST, nogil=True, error_model="numpy")
def _step_kernel(
    k, nb, P, Bn, Cy, Cu, Dm, new_out, zh, fh, p_prev, c_prev, nsub,
    dt, h, hU, g, kl, cl, s2, fscale, alpha, tri, coef, tol, max_sub,
    tip_shape, t_start, limit, n_steps,
    sum2, count, peak, first_max, last_max, n_max, prev_v, failed, fail_t, z_end,
    rec, q_hist, tip_hist,
):  # fmt: skip
    """Advance samples 0..nb-1 from aerodynamic step k to k+1.

    Sample b takes ``nsub[b]`` structural substeps of ``dt[b] / nsub[b]`` (RK4 for its
    first three, Hamming after), all with the aerodynamic load of step k+1. Returns the
    largest number of subiterations used.
    """
    n = kl.shape[1]
    n2 = 2 * n
    r = Dm.shape[0]
    m = Dm.shape[1]
    pn = Bn.shape[0]
    u = np.empty(m)
    yfree = np.empty(r)
    newv = np.empty(pn)
    f = np.empty(n2)
    force = np.empty(n)
    force_old = np.empty(n)
    zc = np.empty(n2)
    zs = np.empty(n2)
    pz = np.empty(n2)
    k1 = np.empty(n2)
    k2 = np.empty(n2)
    k3 = np.empty(n2)
    base = np.empty(n2)
    used = 0
    for b in range(nb):
        t_b, l_b = b // TILE, b % TILE
        S = nsub[b]
        j0 = k * S  # structural step index at aerodynamic step k
        ij = j0 % 4
        # aerodynamics: input of step k, shed/new history entry, wake part of y_{k+1}
        u[0] = alpha
        for i in range(n):
            u[1 + i] = h[b] * zh[ij, b, i]
            u[1 + n + i] = hU[b] * zh[ij, b, n + i]
        for j in range(pn):
            acc = P[t_b, j, l_b]
            for jj in range(m):
                acc += Bn[j, jj] * u[jj]
            newv[j] = acc
            new_out[t_b, j, l_b] = acc
        for o in range(r):
            acc = P[t_b, pn + o, l_b]
            for j in range(Cy.shape[1]):
                acc += Cy[o, j] * newv[j]
            for jj in range(m):
                acc += Cu[o, jj] * u[jj]
            yfree[o] = acc
        if failed[b]:
            continue
        hb = dt[b] / S
        hb_h, hb_hU, hb_g = h[b], hU[b], g[b]
        klb, clb, s2b = kl[b], cl[b], s2[b]
        for js in range(j0, j0 + S):
            i0 = js % 4
            i1 = (js - 1) % 4
            i2 = (js - 2) % 4
            i3 = (js - 3) % 4
            inew = (js + 1) % 4
            if js < 3:
                # RK4 starter
                for i in range(n2):
                    zs[i] = zh[i0, b, i] + 0.5 * hb * fh[i0, b, i]
                _deriv(
                    zs, yfree, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, k1, force
                )
                for i in range(n2):
                    zs[i] = zh[i0, b, i] + 0.5 * hb * k1[i]
                _deriv(
                    zs, yfree, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, k2, force
                )
                for i in range(n2):
                    zs[i] = zh[i0, b, i] + hb * k2[i]
                _deriv(
                    zs, yfree, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, k3, force
                )
                for i in range(n2):
                    zc[i] = zh[i0, b, i] + (hb / 6.0) * (
                        fh[i0, b, i] + 2.0 * k1[i] + 2.0 * k2[i] + k3[i]
                    )
                    p_prev[b, i] = zc[i]
                    c_prev[b, i] = zc[i]
            else:
                for i in range(n2):
                    pz[i] = zh[i3, b, i] + (4.0 / 3.0) * hb * (
                        2.0 * fh[i0, b, i] - fh[i1, b, i] + 2.0 * fh[i2, b, i]
                    )
                    if js == 3:
                        zs[i] = pz[i]
                    else:
                        zs[i] = pz[i] - (112.0 / 121.0) * (p_prev[b, i] - c_prev[b, i])
                    base[i] = 0.125 * (
                        9.0 * zh[i0, b, i]
                        - zh[i2, b, i]
                        + 3.0 * hb * (2.0 * fh[i0, b, i] - fh[i1, b, i])
                    )
                _deriv(
                    zs,
                    yfree,
                    Dm,
                    alpha,
                    hb_h,
                    hb_hU,
                    hb_g,
                    klb,
                    clb,
                    s2b,
                    tri,
                    coef,
                    u,
                    f,
                    force_old,
                )
                for i in range(n2):
                    zc[i] = base[i] + 0.375 * hb * f[i]
                it = 0
                while it < max_sub:
                    it += 1
                    _deriv(
                        zc,
                        yfree,
                        Dm,
                        alpha,
                        hb_h,
                        hb_hU,
                        hb_g,
                        klb,
                        clb,
                        s2b,
                        tri,
                        coef,
                        u,
                        f,
                        force,
                    )
                    change = 0.0
                    size = fscale[b]
                    for o in range(n):
                        change = max(change, abs(force[o] - force_old[o]))
                        size = max(size, abs(force[o]))
                        force_old[o] = force[o]
                    for i in range(n2):
                        zc[i] = base[i] + 0.375 * hb * f[i]
                    if not change > tol * size:
                        break
                if it > used:
                    used = it
                for i in range(n2):
                    p_prev[b, i] = pz[i]
                    c_prev[b, i] = zc[i]
                    zc[i] = zc[i] + (9.0 / 121.0) * (pz[i] - zc[i])
            for i in range(n2):
                zh[inew, b, i] = zc[i]
            _deriv(zc, yfree, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, f, force)
            for i in range(n2):
                fh[inew, b, i] = f[i]
        # guard (at the aerodynamic step)
        amp = 0.0
        for i in range(n):
            a = abs(zc[i])
            if not a <= amp:
                amp = a
        t = (k + 1) * dt[b]
        if not amp <= limit:
            failed[b] = True
            fail_t[b] = t
            for i in range(n2):
                zc[i] = 0.0
                p_prev[b, i] = 0.0
                c_prev[b, i] = 0.0
                for j in range(4):
                    zh[j, b, i] = 0.0
                    fh[j, b, i] = 0.0
            continue
        if n_steps[b] == k + 1:
            for i in range(n2):
                z_end[b, i] = zc[i]
        # window statistics
        tip = 0.0
        vtip = 0.0
        for i in range(n):
            tip += tip_shape[i] * zc[i]
            vtip += tip_shape[i] * zc[n + i]
        if t >= t_start:
            sum2[b] += tip * tip
            count[b] += 1.0
            if abs(tip) > peak[b]:
                peak[b] = abs(tip)
            pv = prev_v[b]
            if pv > 0.0 and vtip <= 0.0:
                tc = t - dt[b] + dt[b] * pv / (pv - vtip)
                if n_max[b] == 0:
                    first_max[b] = tc
                last_max[b] = tc
                n_max[b] += 1
        prev_v[b] = vtip
        if rec:
            for i in range(n):
                q_hist[k + 1, b, i] = zc[i]
            tip_hist[k + 1, b] = tip
    return used


def _time_loop(
    sa, steps, n_max_steps, zh, fh, p_prev, c_prev, nsub, dt, h, hU, g, kl, cl, s2,
    fscale, alpha, tri, coef, tol, max_sub_it, tip_shape, t_start, limit, sum2, count,
    peak, first_max, last_max, n_max, prev_v, failed, fail_t, z_end, record, q_hist,
    tip_hist,
):  # fmt: skip
    """The step loop of :func:`march` with the scalar kernel: per step, the tiled wake
    product and one kernel call."""
    n_tiles = zh.shape[1] // TILE
    P = np.zeros((n_tiles, sa.MT.shape[0], TILE))
    new = np.zeros((n_tiles, sa.p_new, TILE))
    max_sub = 0
    n_failed = 0
    for k in range(n_max_steps):
        nb = int(np.count_nonzero(steps > k))
        nt = -(-nb // TILE)
        sa.product(nt, P)
        used = _step_kernel(
            k, nb, P, sa.Bn, sa.Cy, sa.Cu, sa.D, new, zh, fh,
            p_prev, c_prev, nsub, dt, h, hU, g, kl, cl, s2, fscale, alpha, tri, coef,
            tol, max_sub_it, tip_shape, t_start, limit, steps, sum2, count, peak,
            first_max, last_max, n_max, prev_v, failed, fail_t, z_end, record, q_hist,
            tip_hist,
        )  # fmt: skip
        max_sub = max(max_sub, used)
        sa.commit(new, nt)
        nf = int(np.count_nonzero(failed[:nb]))
        if nf != n_failed:  # rare: clear the aerodynamic history of newly failed samples
            sa.zero_samples(np.flatnonzero(failed))
            n_failed = nf
    return max_sub


def _time_loop_soa(
    sa, steps, n_max_steps, zh, fh, p_prev, c_prev, nsub, dt, h, hU, g, kl, cl, s2,
    fscale, alpha, tri, coef, tol, max_sub_it, tip_shape, t_start, limit, sum2, count,
    peak, first_max, last_max, n_max, prev_v, failed, fail_t, z_end, record, q_hist,
    tip_hist,
):  # fmt: skip
    """The step loop with the structure-of-arrays kernel (:mod:`uq_deltawing.soa_kernel`).

    State arrays are ``(component, sample)``; the wake product is taken per tile,
    ``P^T = M^T H^T``, so that its rows are contiguous over samples.
    """
    b = steps.shape[0]
    n_tiles = b // TILE
    Dm = np.ascontiguousarray(sa.D)
    gh = np.ascontiguousarray(g * h)  # hoisted per-sample factors of the feed-through
    ghU = np.ascontiguousarray(g * hU)
    klT = np.ascontiguousarray(kl.T)
    clT = np.ascontiguousarray(cl.T)
    hs = np.ascontiguousarray(dt / nsub)
    smax = int(nsub.max()) if b else 0
    PT = np.zeros((n_tiles, sa.MT.shape[0], TILE))
    new = np.zeros((n_tiles, sa.p_new, TILE))
    max_sub = 0
    n_failed = 0
    for k in range(n_max_steps):
        nb = int(np.count_nonzero(steps > k))
        nt = -(-nb // TILE)
        sa.product(nt, PT)
        used = soa_kernel.step(
            k, nb, PT, sa.Bn, sa.Cy, sa.Cu, Dm, alpha, new, zh, fh, p_prev, c_prev,
            nsub, smax, hs, dt, h, hU, gh, ghU, klT, clT, s2, fscale, tri, coef, tol,
            max_sub_it, tip_shape, t_start, limit, steps, sum2, count, peak, first_max,
            last_max, n_max, prev_v, failed, fail_t, z_end, record, q_hist, tip_hist, g,
        )  # fmt: skip
        max_sub = max(max_sub, used)
        sa.commit(new, nt)
        nf = int(np.count_nonzero(failed[:nb]))
        if nf != n_failed:  # rare: clear the aerodynamic history of newly failed samples
            sa.zero_samples(np.flatnonzero(failed))
            n_failed = nf
    return max_sub


#: Step kernels: ``"soa"`` (structure of arrays, vectorized over samples; the default) and
#: ``"scalar"`` (one scalar loop per sample; kept for comparison, same results to round-off).
KERNELS = ("soa", "scalar")


def march(
    structure: Structure,
    aero: Any,
    *,
    scale: Sequence[float] | Array,
    thickness: Sequence[float] | Array,
    velocity: Sequence[float] | Array,
    force_factor: Sequence[float] | Array,
    step_length: float,
    sim_time: float,
    rms_fraction: float = 0.25,
    angle_of_attack: float = 0.0,
    q0: Array | None = None,
    qd0: Array | None = None,
    subiteration_tol: float = 1.0e-6,
    max_subiterations: int = 10,
    divergence_limit: float = DIVERGENCE_LIMIT,
    record: bool = False,
    blas_threads: int | None = 1,
    chunk_size: int = 512,
    omega_dt_max: float = OMEGA_DT_MAX,
    threads: int = 1,
    kernel: str = "soa",
) -> MarchResult:
    """March a batch of coupled samples for ``sim_time`` seconds.

    Parameters
    ----------
    structure
        Reference modal data (:class:`Structure`).
    aero
        The aerodynamic recursion with ``m = 1 + 2n`` inputs ``[alpha, h qb, (h/U) qb']``
        and ``n`` outputs ``y`` (m^2): the vortex lattice's delay-line recursion, or any
        object with ``dense() -> (A, B, C, D)``.
    scale, thickness, velocity, force_factor
        (b,) per sample: frequency scale s, h (m), U (m/s), and
        ``g = 0.5 rho_air U^2 / (rho_plate h^2 c^2)`` (so that ``g y`` is in 1/s^2).
    step_length
        Aerodynamic step in metres; ``dt = step_length / U`` per sample.
    sim_time, rms_fraction
        Simulated time (s); outputs use the samples with ``t >= (1 - rms_fraction) sim_time``.
    angle_of_attack
        Steady angle of attack, rad.
    q0, qd0
        (b, n) initial ``qb`` and ``qb'`` (default zero).
    subiteration_tol, max_subiterations
        Fluid-structure subiteration: stop when the generalized forces change by less than
        ``tol * max(|f|_inf, 1e-9 (omega_1 s)^2)`` between corrector passes.
    divergence_limit
        A sample with ``|qb|_inf`` above this, or non-finite, is failed and frozen.
    record
        Also return the modal and tip histories.
    blas_threads
        BLAS threads during the march (default 1: parallelize over processes instead);
        ``None`` keeps the process setting.
    omega_dt_max
        Largest ``omega_max s dt`` of one structural step: a sample whose aerodynamic
        step exceeds it takes ``ceil(omega_max s dt / omega_dt_max)`` structural substeps
        per aerodynamic step, all with the load of the step's end (``inf``: never, the
        paper's scheme). Hamming's method is unstable beyond about 0.75.
    chunk_size
        Samples marched together (a batch is split into chunks of similar step counts
        whose wake histories stay in cache); results do not depend on it.
    threads
        Chunks marched concurrently in this many threads (the kernel and BLAS release
        the GIL); results do not depend on it.
    kernel
        ``"soa"`` (default, vectorized over samples) or ``"scalar"`` (the per-sample loop
        kept for comparison); they agree to round-off.

    Returns
    -------
    MarchResult
        ``rms_tip`` (root mean square) and ``peak_tip`` of ``w_tip / h`` over the window;
        ``lco_frequency_hz`` from the spacing of the tip maxima in the window (0 when fewer
        than two), whether the motion decays or is a limit cycle.
    """
    kw = dict(
        step_length=step_length, sim_time=sim_time, rms_fraction=rms_fraction,
        angle_of_attack=angle_of_attack, subiteration_tol=subiteration_tol,
        max_subiterations=max_subiterations, divergence_limit=divergence_limit,
        record=record, omega_dt_max=omega_dt_max, kernel=kernel,
    )  # fmt: skip
    if kernel not in KERNELS:
        raise UQInputError("kernel", f"unknown kernel {kernel!r}", f"use one of {KERNELS}")
    s_all = np.atleast_1d(np.asarray(scale, dtype=float))
    b_all = s_all.shape[0]
    with _blas_threads(blas_threads):
        if b_all <= chunk_size:
            return _march_chunk(
                structure, aero, s_all, thickness, velocity, force_factor, q0, qd0, **kw
            )
        cols = [
            np.broadcast_to(np.asarray(a, dtype=float), (b_all,))
            for a in (thickness, velocity, force_factor)
        ]
        n_modes = np.asarray(structure.omega).shape[0]
        q0a = np.zeros((b_all, n_modes)) if q0 is None else np.asarray(q0, dtype=float)
        qd0a = np.zeros((b_all, n_modes)) if qd0 is None else np.asarray(qd0, dtype=float)
        order = np.argsort(cols[1], kind="stable")  # similar U -> similar step counts
        chunks = [order[lo : lo + chunk_size] for lo in range(0, b_all, chunk_size)]

        def run(idx: NDArray[np.intp]) -> MarchResult:
            args = (s_all[idx], *(c[idx] for c in cols), q0a[idx], qd0a[idx])
            return _march_chunk(structure, aero, *args, **kw)

        if threads > 1:
            from concurrent.futures import ThreadPoolExecutor

            with ThreadPoolExecutor(max_workers=int(threads)) as pool:
                results = list(pool.map(run, chunks))
        else:
            results = [run(idx) for idx in chunks]
    return _merge(list(zip(chunks, results)), b_all)


def _merge(parts: list[tuple[NDArray[np.intp], MarchResult]], b: int) -> MarchResult:
    """Assemble chunk results in the original sample order."""
    first = parts[0][1]
    out = MarchResult(
        rms_tip=np.empty(b), peak_tip=np.empty(b), lco_frequency_hz=np.empty(b),
        n_steps=np.empty(b, dtype=np.int64), dt=np.empty(b),
        final_state=np.empty((b, first.final_state.shape[1])),
        substeps=np.empty(b, dtype=np.int64),
    )  # fmt: skip
    n_hist = max(r.q_history.shape[0] for _, r in parts) if first.q_history is not None else 0
    if first.q_history is not None:
        out.q_history = np.full((n_hist, b, first.q_history.shape[2]), np.nan)
        out.tip_history = np.full((n_hist, b), np.nan)
    for idx, r in parts:
        for name in (
            "rms_tip",
            "peak_tip",
            "lco_frequency_hz",
            "n_steps",
            "dt",
            "final_state",
            "substeps",
        ):
            getattr(out, name)[idx] = getattr(r, name)
        out.failures.update({int(idx[i]): why for i, why in r.failures.items()})
        out.max_subiterations_used = max(out.max_subiterations_used, r.max_subiterations_used)
        if r.q_history is not None:
            out.q_history[: r.q_history.shape[0], idx] = r.q_history
            out.tip_history[: r.tip_history.shape[0], idx] = r.tip_history
    return out


def _rows_dot(a: Array, B: Array) -> Array:
    """``a @ B`` for (b, k) @ (k, m) (or (k,)), summed in a fixed order per row.

    BLAS picks its blocking, and so its rounding, by the batch size; this does not, so a
    sample's value never depends on the batch it is in.
    """
    B2 = B[:, None] if B.ndim == 1 else B
    out = a[:, :1] * B2[0]
    for i in range(1, a.shape[1]):
        out = out + a[:, i : i + 1] * B2[i]
    return out[:, 0] if B.ndim == 1 else out


def _march_chunk(
    structure: Structure,
    aero: Any,
    scale: Array,
    thickness: Any,
    velocity: Any,
    force_factor: Any,
    q0: Array | None,
    qd0: Array | None,
    *,
    step_length: float,
    sim_time: float,
    rms_fraction: float,
    angle_of_attack: float,
    subiteration_tol: float,
    max_subiterations: int,
    divergence_limit: float,
    record: bool,
    omega_dt_max: float,
    kernel: str = "soa",
) -> MarchResult:
    """:func:`march` for one chunk of samples.

    The chunk is padded to whole tiles with samples of zero steps (never run), so every
    per-step product and kernel loop has the same shape whatever the batch.
    """
    omega = np.asarray(structure.omega, dtype=float)
    n = omega.shape[0]
    zeta = float(structure.damping_ratio)
    tri, coef = compact_cubic(structure.cubic)
    tip_shape = np.ascontiguousarray(structure.tip_shape, dtype=float)

    s_real = np.atleast_1d(np.asarray(scale, dtype=float))
    b_real = s_real.shape[0]
    b = -(-b_real // TILE) * TILE
    pad = (0, b - b_real)

    def padded(a: Any) -> Array:
        return np.pad(np.broadcast_to(np.asarray(a, dtype=float), (b_real,)), pad, mode="edge")

    s_in = padded(s_real)
    h_in, U_in, g_in = padded(thickness), padded(velocity), padded(force_factor)
    dt_in = step_length / U_in
    steps_in = np.ceil(sim_time / dt_in - 1e-9).astype(np.int64)
    steps_in[b_real:] = 0  # padding: never runs
    t_start = (1.0 - rms_fraction) * sim_time * (1.0 - 1e-12)

    order = np.argsort(-steps_in, kind="stable")
    steps = np.ascontiguousarray(steps_in[order])
    dt = np.ascontiguousarray(dt_in[order])
    h = np.ascontiguousarray(h_in[order])
    hU = np.ascontiguousarray((h_in / U_in)[order])
    g = np.ascontiguousarray(g_in[order])
    s = s_in[order]
    kl = np.ascontiguousarray((omega[None, :] * s[:, None]) ** 2)
    cl = np.ascontiguousarray(2.0 * zeta * omega[None, :] * s[:, None])
    s2 = np.ascontiguousarray(s**2)
    fscale = 1e-9 * (omega[0] * s) ** 2
    wdt = float(omega.max()) * s * dt
    nsub = np.maximum(1, np.ceil(wdt / omega_dt_max - 1e-12)).astype(np.int64)

    z = np.zeros((b, 2 * n))
    if q0 is not None:
        z[:b_real, :n] = np.asarray(q0, dtype=float)
    if qd0 is not None:
        z[:b_real, n:] = np.asarray(qd0, dtype=float)
    z = z[order]

    sa = step_form(aero, b // TILE)
    alpha = float(angle_of_attack)
    n_max_steps = int(steps[0]) if b else 0

    zh = np.zeros((4, b, 2 * n))  # ring buffers over structural steps
    fh = np.zeros((4, b, 2 * n))
    zh[0] = z
    p_prev = np.zeros((b, 2 * n))
    c_prev = np.zeros((b, 2 * n))
    z_end = z.copy()
    sum2 = np.zeros(b)
    count = np.zeros(b)
    peak = np.zeros(b)
    first_max = np.zeros(b)
    last_max = np.zeros(b)
    n_max = np.zeros(b, dtype=np.int64)
    prev_v = _rows_dot(z[:, n:], tip_shape)
    failed = np.zeros(b, dtype=bool)
    fail_t = np.zeros(b)
    if record:
        q_hist = np.full((n_max_steps + 1, b, n), np.nan)
        tip_hist = np.full((n_max_steps + 1, b), np.nan)
        q_hist[0] = z[:, :n]
        tip_hist[0] = _rows_dot(z[:, :n], tip_shape)
    else:
        q_hist = np.zeros((1, 1, n))
        tip_hist = np.zeros((1, 1))
    if 0.0 >= t_start:  # the initial state is in the window only when rms_fraction == 1
        tip0 = _rows_dot(z[:, :n], tip_shape)
        sum2 += tip0**2
        count += 1.0
        peak[:] = np.abs(tip0)

    # f at step 0: the aerodynamic load of the initial state with an empty wake
    u0 = np.zeros((b, 1 + 2 * n))
    u0[:, 0] = alpha
    u0[:, 1 : 1 + n] = h[:, None] * z[:, :n]
    u0[:, 1 + n :] = hU[:, None] * z[:, n:]
    y0 = _rows_dot(u0, sa.D.T)
    acc0 = (
        g[:, None] * y0
        - cl * z[:, n:]
        - kl * z[:, :n]
        - s2[:, None] * cubic_force(np.asarray(structure.cubic, float).reshape(n, n**3).T, z[:, :n])
    )
    fh[0] = np.hstack([z[:, n:], acc0])

    if kernel == "soa":
        zhT = tuple(np.ascontiguousarray(a.T) for a in zh)  # newest first
        fhT = tuple(np.ascontiguousarray(a.T) for a in fh)
        max_sub = _time_loop_soa(
            sa, steps, n_max_steps, zhT, fhT, np.zeros((2 * n, b)), np.zeros((2 * n, b)),
            nsub, dt, h, hU, g, kl, cl, s2, fscale, alpha, tri, coef,
            float(subiteration_tol), int(max_subiterations), tip_shape, t_start,
            float(divergence_limit), sum2, count, peak, first_max, last_max, n_max, prev_v,
            failed, fail_t, z_end, record, q_hist, tip_hist,
        )  # fmt: skip
    else:
        max_sub = _time_loop(
            sa, steps, n_max_steps, zh, fh, p_prev, c_prev, nsub, dt, h, hU, g, kl,
            cl, s2, fscale, alpha, tri, coef, float(subiteration_tol),
            int(max_subiterations), tip_shape, t_start, float(divergence_limit), sum2,
            count, peak, first_max, last_max, n_max, prev_v, failed, fail_t, z_end, record,
            q_hist, tip_hist,
        )  # fmt: skip

    with np.errstate(invalid="ignore", divide="ignore"):
        rms = np.sqrt(sum2 / np.maximum(count, 1.0))
        span = last_max - first_max
        freq = np.where(n_max >= 2, (n_max - 1) / np.where(span > 0, span, 1.0), 0.0)
    inv = np.empty_like(order)
    inv[order] = np.arange(b)
    inv = inv[:b_real]  # the real samples, in the order given
    failures = {
        int(
            order[i]
        ): f"diverged: |w/h| > {divergence_limit:g} or non-finite at t = {fail_t[i]:.4g} s"
        for i in np.flatnonzero(failed)
    }
    result = MarchResult(
        rms_tip=rms[inv],
        peak_tip=peak[inv],
        lco_frequency_hz=freq[inv],
        n_steps=steps_in[:b_real].copy(),
        dt=dt_in[:b_real].copy(),
        failures=failures,
        max_subiterations_used=max_sub,
        final_state=z_end[inv],
        substeps=nsub[inv],
    )
    for i in failures:
        result.rms_tip[i] = result.peak_tip[i] = result.lco_frequency_hz[i] = np.nan
    if record:
        result.q_history = q_hist[:, inv]
        result.tip_history = tip_hist[:, inv]
    return result
