"""SIMD step kernel of the coupled time march: structure of arrays, samples contiguous.

The default kernel (model option ``kernel = "simd"``). The same arithmetic per sample as
its reference :mod:`uq_deltawing.scalar_kernel` (Hamming predictor, modifier, iterated corrector, final value; RK4 starter; structural
substeps; divergence guard; window statistics), laid out as ``(component, sample)`` so
that every operation is a loop over contiguous samples that the compiler vectorizes
(SIMD) instead of a scalar loop per sample.

Per-sample control flow becomes masks: a sample takes part in a corrector pass only while
it has not converged, in a substep only while it has substeps left, and in the RK4 starter
only for its own first three structural steps. A masked-out sample's values are left
untouched (selects, not blends), so each sample's result depends only on its own data,
never on the batch it runs in (bit-identical whatever the batch; tested). Invariant
per-sample factors (``g h``, ``g h/U``) are hoisted out of the step loop. The structural
history is kept newest first (``zh[0]`` = current state) and shifted per step, so the
history index is the same for every sample.

The structural step runs in tiles of :data:`TILE` samples copied into tile-local arrays
of row length ``TILE``: rows a constant distance apart are what lets the compiler prove
that the loops over samples can be vectorized (rows of one array with a run-time stride,
or views of one workspace, are "unsafe dependent memory" to LLVM and stay scalar), and a
tile stays in L1 cache.
"""

from __future__ import annotations

import sys

import numba
import numpy as np

from uq_deltawing import hamming, kernel_common
from uq_deltawing.hamming import CORRECTOR, FINAL, MODIFIER, PREDICTOR
from uq_deltawing.kernel_common import FASTMATH, TILE, end_of_step, substep_lanes, substep_load


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _deriv(z, f0, Dq, Dv, gh, ghU, kl, cl, s2, tri, coef, f, force, tmp, lo, hi):
    """``f = [qd, acc]`` and ``force = g y`` at ``z`` (2n, b) for samples lo..hi-1.

    ``f0`` (n, b) is ``g (y_wake + D_alpha alpha)``; the feed-through of the state is
    ``g h D_q q + g (h/U) D_v q'`` with ``gh = g h``, ``ghU = g h / U`` per sample.
    """
    n = kl.shape[0]
    for o in range(n):
        for b in range(lo, hi):
            force[o, b] = 0.0
            tmp[o, b] = 0.0
        for i in range(n):
            dq = Dq[o, i]
            dv = Dv[o, i]
            for b in range(lo, hi):
                force[o, b] += dq * z[i, b]
                tmp[o, b] += dv * z[n + i, b]
        for b in range(lo, hi):
            g_y = f0[o, b] + gh[b] * force[o, b] + ghU[b] * tmp[o, b]
            force[o, b] = g_y
            f[n + o, b] = g_y - cl[o, b] * z[n + o, b] - kl[o, b] * z[o, b]
        for b in range(lo, hi):
            f[o, b] = z[n + o, b]
    mono = tmp[0]  # free again: each cubic monomial once, then its n contributions
    for mm in range(tri.shape[0]):
        t0, t1, t2 = tri[mm, 0], tri[mm, 1], tri[mm, 2]
        for b in range(lo, hi):
            mono[b] = s2[b] * z[t0, b] * z[t1, b] * z[t2, b]
        for o in range(n):
            c = coef[mm, o]
            for b in range(lo, hi):
                f[n + o, b] -= c * mono[b]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _shift(dst, src, act, lo, hi):
    """``dst = src`` for the active samples lo..hi-1."""
    for i in range(dst.shape[0]):
        for b in range(lo, hi):
            dst[i, b] = src[i, b] if act[b] else dst[i, b]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _gather(dst, src, lo, L):
    """``dst[:, :L] = src[:, lo:lo + L]``."""
    for i in range(dst.shape[0]):
        for l in range(L):
            dst[i, l] = src[i, lo + l]


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _scatter(dst, src, lo, L):
    """``dst[:, lo:lo + L] = src[:, :L]``."""
    for i in range(src.shape[0]):
        for l in range(L):
            dst[i, lo + l] = src[i, l]


@numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy")
def step(k, nb, PT, new_out, zh, fh, p_prev, c_prev, smp, cpl, win, yprev):
    """Advance samples 0..nb-1 from aerodynamic step k to k+1 (layout ``(component, b)``).

    ``PT`` (n_tiles, p_new + r, TILE): the wake product of step k per tile; ``new_out``
    (n_tiles, p_new, TILE) receives the new history entries; ``zh``, ``fh``: 4-tuples of
    (2n, b) arrays, newest first, and ``p_prev``, ``c_prev`` (2n, b), ``b`` a whole number
    of tiles; ``smp``, ``cpl``, ``win``: see :mod:`uq_deltawing.kernel_common`. Every loop
    over samples runs over whole tiles (samples past ``nb`` are computed and discarded, or
    masked), so the compiled code a sample goes through does not depend on the batch.
    Returns the largest number of corrector subiterations used.

    ``yprev`` (r, b): each sample's load ``g (y_wake + D_alpha alpha)`` at step k
    (``g D_alpha alpha`` at step 0), for ``substep_load = "linear"``: substep j of S takes
    it interpolated linearly to the substep's end, ``yprev + (j / S)(y_{k+1} - yprev)``
    (the last one exactly ``y_{k+1}``: one substep gives the same bits; the RK4 starter's
    stages take the substep's end value), and it is then updated to ``y_{k+1}``. Shape
    (0, 0) (``"hold"``): every substep with the load of step k + 1.
    """
    Bn, Cy, Cu, Dm = cpl.Bn, cpl.Cy, cpl.Cu, cpl.D
    alpha, tri, coef = cpl.alpha, cpl.tri, cpl.coef
    tol, max_sub = cpl.tol, cpl.max_sub
    nsub, hs, h, hU, g = smp.nsub, smp.hs, smp.h, smp.hU, smp.g
    gh, ghU, kl, cl, s2, fscale = smp.gh, smp.ghU, smp.kl, smp.cl, smp.s2, smp.fscale
    failed = win.failed
    smax = 0
    for b in range(nb):
        smax = max(smax, nsub[b])
    n = kl.shape[0]
    n2 = 2 * n
    r = Dm.shape[0]
    m = Dm.shape[1]
    pn = Bn.shape[0]
    Dq = Dm[:, 1 : 1 + n]
    Dv = Dm[:, 1 + n :]
    T = TILE
    n_tiles = (nb + T - 1) // T
    nbp = n_tiles * T
    # separate allocations, so the compiler can tell them apart (vectorization)
    u = np.empty((n2, nbp))  # rows hold u[1:]; u[0] = alpha
    f0 = np.empty((n, nbp))
    f = np.empty((n2, T))
    force = np.empty((n, T))
    force_old = np.empty((n, T))
    tmp = np.empty((n, T))
    zs = np.empty((n2, T))
    zc = np.empty((n2, T))
    pz = np.empty((n2, T))
    base = np.empty((n2, T))
    k1 = np.empty((n2, T))
    k2 = np.empty((n2, T))
    k3 = np.empty((n2, T))
    zn = np.empty((n2, T))
    ch = np.empty(T)
    sz = np.empty(T)
    act = np.empty(T, dtype=np.bool_)
    ham = np.empty(T, dtype=np.bool_)
    first = np.empty(T, dtype=np.bool_)
    done = np.empty(T, dtype=np.bool_)
    # -- aerodynamics: input of step k, new history entry, wake part of y_{k+1}
    for i in range(n):
        for b in range(nbp):
            u[i, b] = h[b] * zh[0][i, b]
            u[n + i, b] = hU[b] * zh[0][n + i, b]
    for t in range(n_tiles):
        lo = t * T
        for j in range(pn):
            c0 = Bn[j, 0] * alpha
            for l in range(T):
                new_out[t, j, l] = PT[t, j, l] + c0
            for jj in range(m - 1):
                c = Bn[j, 1 + jj]
                for l in range(T):
                    new_out[t, j, l] += c * u[jj, lo + l]
        for o in range(r):
            c0 = Cu[o, 0] * alpha + Dm[o, 0] * alpha
            for l in range(T):
                f0[o, lo + l] = PT[t, pn + o, l] + c0
            for j in range(Cy.shape[1]):
                c = Cy[o, j]
                for l in range(T):
                    f0[o, lo + l] += c * new_out[t, j, l]
            for jj in range(m - 1):
                c = Cu[o, 1 + jj]
                for l in range(T):
                    f0[o, lo + l] += c * u[jj, lo + l]
            for l in range(T):
                f0[o, lo + l] *= g[lo + l]
    used = 0
    # tile-local copies: rows of constant length T, which the compiler can tell apart
    Z0 = np.empty((n2, T))
    Z1 = np.empty((n2, T))
    Z2 = np.empty((n2, T))
    Z3 = np.empty((n2, T))
    F0 = np.empty((n2, T))
    F1 = np.empty((n2, T))
    F2 = np.empty((n2, T))
    F3 = np.empty((n2, T))
    PP = np.empty((n2, T))
    CP = np.empty((n2, T))
    G0 = np.empty((n, T))
    GP = np.empty((n, T))  # the load at step k and at k + 1 (linear)
    GE = np.empty((n, T))
    lin = yprev.shape[0] > 0
    KL = np.empty((n, T))
    CL = np.empty((n, T))
    HS = np.empty(T)
    GH = np.empty(T)
    GHU = np.empty(T)
    S2 = np.empty(T)
    FS = np.empty(T)
    NS = np.empty(T, dtype=np.int64)
    for lo in range(0, nb, T):
        L = min(nb, lo + T) - lo
        for l in range(T):
            b = lo + l
            # samples past nb (finished, or padding) take part masked out, never active
            NS[l] = 0 if (l >= L or failed[b] or smp.n_steps[b] <= k) else nsub[b]
            HS[l] = hs[b]
            GH[l] = gh[b]
            GHU[l] = ghU[b]
            S2[l] = s2[b]
            FS[l] = fscale[b]
        _gather(G0, f0, lo, T)
        if lin:
            _gather(GP, yprev, lo, T)
            _gather(GE, f0, lo, T)
        _gather(KL, kl, lo, T)
        _gather(CL, cl, lo, T)
        _gather(Z0, zh[0], lo, T)
        _gather(Z1, zh[1], lo, T)
        _gather(Z2, zh[2], lo, T)
        _gather(Z3, zh[3], lo, T)
        _gather(F0, fh[0], lo, T)
        _gather(F1, fh[1], lo, T)
        _gather(F2, fh[2], lo, T)
        _gather(F3, fh[3], lo, T)
        _gather(PP, p_prev, lo, T)
        _gather(CP, c_prev, lo, T)
        for sub in range(smax):
            if lin:  # interpolated to the substep's end; the last one exactly k + 1
                substep_load(sub, NS, T, GP, GE, G0)
            n_rk, n_ham = substep_lanes(k, sub, NS, T, act, ham, first)
            if n_rk + n_ham == 0:
                continue
            if n_rk > 0:  # RK4 starter (each sample's first three structural steps)
                for i in range(n2):
                    for b in range(T):
                        zs[i, b] = Z0[i, b] + 0.5 * HS[b] * F0[i, b]
                _deriv(zs, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, k1, force, tmp, 0, T)
                for i in range(n2):
                    for b in range(T):
                        zs[i, b] = Z0[i, b] + 0.5 * HS[b] * k1[i, b]
                _deriv(zs, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, k2, force, tmp, 0, T)
                for i in range(n2):
                    for b in range(T):
                        zs[i, b] = Z0[i, b] + HS[b] * k2[i, b]
                _deriv(zs, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, k3, force, tmp, 0, T)
                for i in range(n2):
                    for b in range(T):
                        v = Z0[i, b] + (HS[b] / 6.0) * (
                            F0[i, b] + 2.0 * k1[i, b] + 2.0 * k2[i, b] + k3[i, b]
                        )
                        rk = act[b] and not ham[b]
                        zn[i, b] = v if rk else zn[i, b]
                        PP[i, b] = v if rk else PP[i, b]
                        CP[i, b] = v if rk else CP[i, b]
            if n_ham > 0:  # Hamming: predictor, modifier, iterated corrector, final value
                for i in range(n2):
                    for b in range(T):
                        p = Z3[i, b] + PREDICTOR * HS[b] * (
                            2.0 * F0[i, b] - F1[i, b] + 2.0 * F2[i, b]
                        )
                        pz[i, b] = p
                        mod = p - MODIFIER * (PP[i, b] - CP[i, b])
                        zs[i, b] = p if first[b] else mod
                        base[i, b] = 0.125 * (
                            9.0 * Z0[i, b] - Z2[i, b] + 3.0 * HS[b] * (2.0 * F0[i, b] - F1[i, b])
                        )
                _deriv(zs, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force_old, tmp, 0, T)
                for i in range(n2):
                    for b in range(T):
                        zc[i, b] = base[i, b] + CORRECTOR * HS[b] * f[i, b]
                n_open = 0
                for b in range(T):
                    done[b] = not ham[b]
                    if ham[b]:
                        n_open += 1
                it = 0
                while it < max_sub and n_open > 0:
                    it += 1
                    _deriv(zc, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force, tmp, 0, T)
                    for b in range(T):
                        ch[b] = 0.0
                        sz[b] = FS[b]
                    for o in range(n):
                        for b in range(T):
                            ch[b] = max(ch[b], abs(force[o, b] - force_old[o, b]))
                            sz[b] = max(sz[b], abs(force[o, b]))
                            force_old[o, b] = force_old[o, b] if done[b] else force[o, b]
                    for i in range(n2):
                        for b in range(T):
                            v = base[i, b] + CORRECTOR * HS[b] * f[i, b]
                            zc[i, b] = zc[i, b] if done[b] else v
                    n_open = 0
                    for b in range(T):
                        done[b] = done[b] or not ch[b] > tol * sz[b]
                        if not done[b]:
                            n_open += 1
                if it > used:
                    used = it
                for i in range(n2):
                    for b in range(T):
                        v = zc[i, b] + FINAL * (pz[i, b] - zc[i, b])
                        hb = ham[b]
                        zn[i, b] = v if hb else zn[i, b]
                        PP[i, b] = pz[i, b] if hb else PP[i, b]
                        CP[i, b] = zc[i, b] if hb else CP[i, b]
            # shift the history of the active samples; store the new state and derivative
            _deriv(zn, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force, tmp, 0, T)
            _shift(Z3, Z2, act, 0, T)
            _shift(Z2, Z1, act, 0, T)
            _shift(Z1, Z0, act, 0, T)
            _shift(Z0, zn, act, 0, T)
            _shift(F3, F2, act, 0, T)
            _shift(F2, F1, act, 0, T)
            _shift(F1, F0, act, 0, T)
            _shift(F0, f, act, 0, T)
        _scatter(zh[0], Z0, lo, L)
        _scatter(zh[1], Z1, lo, L)
        _scatter(zh[2], Z2, lo, L)
        _scatter(zh[3], Z3, lo, L)
        _scatter(fh[0], F0, lo, L)
        _scatter(fh[1], F1, lo, L)
        _scatter(fh[2], F2, lo, L)
        _scatter(fh[3], F3, lo, L)
        _scatter(p_prev, PP, lo, L)
        _scatter(c_prev, CP, lo, L)
        if lin:
            _scatter(yprev, GE, lo, L)
    # -- guard and window statistics (at the aerodynamic step)
    diverged = np.empty(nb, dtype=np.bool_)
    end_of_step(k, nb, zh[0], smp, cpl, win, diverged)
    for b in range(nb):
        if diverged[b]:  # clear the state of a sample that just diverged
            for i in range(n2):
                p_prev[i, b] = 0.0
                c_prev[i, b] = 0.0
                for j in range(4):
                    zh[j][i, b] = 0.0
                    fh[j][i, b] = 0.0
    return used


#: The modules compiled into :func:`step`'s cached code (it calls
#: :func:`~uq_deltawing.kernel_common.end_of_step` and takes :mod:`uq_deltawing.hamming`'s
#: constants): folded into its cache stamp, as for the compiled loops, so an edit to
#: either alone recompiles it (:func:`~uq_deltawing.kernel_common.guard_cache`).
CACHE_DEPS = (sys.modules[__name__], kernel_common, hamming)
CACHE_DIGEST = kernel_common.guard_cache([step], CACHE_DEPS)
