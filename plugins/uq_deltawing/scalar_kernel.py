"""Scalar step kernel of the coupled time march: one plain loop per sample.

The reference of :mod:`uq_deltawing.simd_kernel` (same algorithm, same results to
round-off; tested), selected with the model option ``kernel = "scalar"``. Per sample and
aerodynamic step: the aerodynamic input of step k, the new wake-history entry and the
wake part of the load of step k+1 (from the tiled product of
:class:`uq_deltawing.aero_step.StepAero`), then ``nsub`` structural substeps (RK4 for the
sample's first three structural steps, Hamming's predictor, modifier, iterated corrector
and final value after; :mod:`uq_deltawing.hamming` gives the formulas), all with the
load of step k+1. The structural history is a ring buffer ``(4, b, 2n)`` indexed by the
structural step.
"""

from __future__ import annotations

import sys

import numba
import numpy as np

from uq_deltawing import hamming, kernel_common
from uq_deltawing.hamming import CORRECTOR, FINAL, MODIFIER, PREDICTOR
from uq_deltawing.kernel_common import FASTMATH, TILE, end_of_step


@numba.njit(cache=True, fastmath=FASTMATH, inline="always", error_model="numpy")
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


@numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy")
def step(k, nb, P, new_out, zh, fh, p_prev, c_prev, smp, cpl, win, yprev):
    """Advance samples 0..nb-1 from aerodynamic step k to k+1.

    ``P`` (n_tiles, p_new + r, TILE): the wake product of step k; ``new_out`` (same
    layout, p_new rows) receives the new history entries; ``zh``, ``fh`` (4, b, 2n) and
    ``p_prev``, ``c_prev`` (b, 2n): the structural state; ``smp``, ``cpl``, ``win``: see
    :mod:`uq_deltawing.kernel_common`. Sample b takes ``nsub[b]`` structural substeps of
    ``dt[b] / nsub[b]``. Returns the largest number of subiterations used.

    ``yprev`` (b, r): the wake part of each sample's load at step k (zero at step 0),
    or shape (0, r) for the default scheme, every substep with the load of step k + 1.
    When given, substep j of S takes the load interpolated linearly to its end,
    ``yprev + (j / S)(y_{k+1} - yprev)`` (the last one exactly ``y_{k+1}``, so one
    substep gives the same bits; the RK4 starter's stages take the substep's end value),
    and ``yprev`` is then updated to ``y_{k+1}``.
    """
    Bn, Cy, Cu, Dm = cpl.Bn, cpl.Cy, cpl.Cu, cpl.D
    alpha, tri, coef = cpl.alpha, cpl.tri, cpl.coef
    tol, max_sub = cpl.tol, cpl.max_sub
    h, hU, g = smp.h, smp.hU, smp.g
    n = smp.kl.shape[0]
    n2 = 2 * n
    r = Dm.shape[0]
    m = Dm.shape[1]
    pn = Bn.shape[0]
    u = np.empty(m)
    yfree = np.empty(r)
    yint = np.empty(r)
    interp = yprev.shape[0] > 0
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
    z_new = np.empty((n2, nb))  # each sample's state at step k+1, for end_of_step
    used = 0
    for b in range(nb):
        t_b, l_b = b // TILE, b % TILE
        S = smp.nsub[b]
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
        if win.failed[b] or smp.n_steps[b] <= k:  # failed, or settled
            continue
        hb = smp.dt[b] / S
        hb_h, hb_hU, hb_g = h[b], hU[b], g[b]
        klb, clb, s2b = smp.kl[:, b], smp.cl[:, b], smp.s2[b]
        yl = yfree
        for js in range(j0, j0 + S):
            if interp and js < j0 + S - 1:
                w = (js - j0 + 1) / S
                for o in range(r):
                    yint[o] = yprev[b, o] + w * (yfree[o] - yprev[b, o])
                yl = yint
            else:
                yl = yfree
            i0 = js % 4
            i1 = (js - 1) % 4
            i2 = (js - 2) % 4
            i3 = (js - 3) % 4
            inew = (js + 1) % 4
            if js < 3:
                # RK4 starter
                for i in range(n2):
                    zs[i] = zh[i0, b, i] + 0.5 * hb * fh[i0, b, i]
                _deriv(zs, yl, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, k1, force)
                for i in range(n2):
                    zs[i] = zh[i0, b, i] + 0.5 * hb * k1[i]
                _deriv(zs, yl, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, k2, force)
                for i in range(n2):
                    zs[i] = zh[i0, b, i] + hb * k2[i]
                _deriv(zs, yl, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, k3, force)
                for i in range(n2):
                    zc[i] = zh[i0, b, i] + (hb / 6.0) * (
                        fh[i0, b, i] + 2.0 * k1[i] + 2.0 * k2[i] + k3[i]
                    )
                    p_prev[b, i] = zc[i]
                    c_prev[b, i] = zc[i]
            else:
                for i in range(n2):
                    pz[i] = zh[i3, b, i] + PREDICTOR * hb * (
                        2.0 * fh[i0, b, i] - fh[i1, b, i] + 2.0 * fh[i2, b, i]
                    )
                    if js == 3:
                        zs[i] = pz[i]
                    else:
                        zs[i] = pz[i] - MODIFIER * (p_prev[b, i] - c_prev[b, i])
                    base[i] = 0.125 * (
                        9.0 * zh[i0, b, i]
                        - zh[i2, b, i]
                        + 3.0 * hb * (2.0 * fh[i0, b, i] - fh[i1, b, i])
                    )
                _deriv(
                    zs, yl, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, f,
                    force_old,
                )  # fmt: skip
                for i in range(n2):
                    zc[i] = base[i] + CORRECTOR * hb * f[i]
                it = 0
                while it < max_sub:
                    it += 1
                    _deriv(
                        zc, yl, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, f,
                        force,
                    )  # fmt: skip
                    change = 0.0
                    size = smp.fscale[b]
                    for o in range(n):
                        change = max(change, abs(force[o] - force_old[o]))
                        size = max(size, abs(force[o]))
                        force_old[o] = force[o]
                    for i in range(n2):
                        zc[i] = base[i] + CORRECTOR * hb * f[i]
                    if not change > tol * size:
                        break
                if it > used:
                    used = it
                for i in range(n2):
                    p_prev[b, i] = pz[i]
                    c_prev[b, i] = zc[i]
                    zc[i] = zc[i] + FINAL * (pz[i] - zc[i])
            for i in range(n2):
                zh[inew, b, i] = zc[i]
            _deriv(zc, yl, Dm, alpha, hb_h, hb_hU, hb_g, klb, clb, s2b, tri, coef, u, f, force)
            for i in range(n2):
                fh[inew, b, i] = f[i]
        if interp:
            for o in range(r):
                yprev[b, o] = yfree[o]
        for i in range(n2):
            z_new[i, b] = zc[i]
    diverged = np.empty(nb, dtype=np.bool_)
    end_of_step(k, nb, z_new, smp, cpl, win, diverged)
    for b in range(nb):
        if diverged[b]:  # clear the state of a sample that just diverged
            for i in range(n2):
                p_prev[b, i] = 0.0
                c_prev[b, i] = 0.0
                for j in range(4):
                    zh[j, b, i] = 0.0
                    fh[j, b, i] = 0.0
    return used


#: The modules compiled into :func:`step`'s cached code (it calls
#: :func:`~uq_deltawing.kernel_common.end_of_step` and takes :mod:`uq_deltawing.hamming`'s
#: constants): folded into its cache stamp, as for the compiled loops, so an edit to
#: either alone recompiles it (:func:`~uq_deltawing.kernel_common.guard_cache`).
CACHE_DEPS = (sys.modules[__name__], kernel_common, hamming)
CACHE_DIGEST = kernel_common.guard_cache([step], CACHE_DEPS)
