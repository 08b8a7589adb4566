"""The whole time loop of the coupled march in one compiled call per chunk.

The default path of :func:`uq_deltawing.coupled.march` (``loop = "compiled"``). It does,
per tile of up to :data:`TILE` samples and for every aerodynamic step of the tile, what
the Python step loop of :func:`uq_deltawing.coupled._time_loop` does per step for the
whole chunk: the aerodynamic product, the input and the new history entry, the structural
substeps of :mod:`uq_deltawing.simd_kernel` (the same formulas, the same masks), the
end-of-step bookkeeping (:func:`uq_deltawing.kernel_common.end_of_tile`, including the
saturation test), the commit of the new history entry and the clearing of a sample that
diverged. A tile's whole state, its wake history included, stays in tile-local arrays
(in cache) for all its steps: nothing is gathered or scattered per step.

The work scales with the live samples of a tile, not with the tile: every loop over
samples runs over the ``W`` live samples (rounded up to an even number where the
product takes samples in pairs, :func:`product`; the one-block product across the lanes of
version 2, :func:`product_lanes`, takes any count), so a single realization costs one or
two lanes, not 64. A sample's
arithmetic is still independent of the others: the product sums each sample's dot
products in one fixed order (the same compiled loop for every pair of samples, no
cross-sample reassociation), and every other operation is lane-wise with selects; the
rounding of a lane does not depend on whether it falls in the vectorized body of a loop
or its scalar remainder (:data:`LOOP_FASTMATH`; tested: a sample alone and in batches of
7, 64 and 150 gives the same bits, and so do chunks of 9 and 37 on two threads).

The aerodynamic history of a tile is sample-major, ``H (TILE, 2 n_blk p_new + m)``: each
sample's ring buffer of ``n_blk`` blocks of ``p_new`` entries, held twice (blocks ``pos``
and ``pos + n_blk``) so that the window of the product is one contiguous run, then the
step's input ``u``. The delay line of the vortex lattice has ``n_blk = L`` blocks of the
``ns`` shed circulations; a dense recursion ``(A, B, C, D)`` has one block, its state
``x``. Version 2 keeps a one-block history across the samples instead (state-major,
:func:`lane_rows`: each entry a row of the tile's lanes, two buffers): its product
(:func:`product_lanes`) is then a small matrix product over the lanes without horizontal
sums. The loop itself (:func:`_march`) is compiled without reference counting; its
wrapper :func:`march_chunk` allocates the work arrays.

Two versions of the structural part (:data:`VERSION`): 1, the loops over modes and
monomials at run time, one pass over the tile per term (:func:`march_chunk`,
:func:`_march`); 2, the default, the substep as a few passes whose bodies are generated
for the mode count (:mod:`uq_deltawing.struct_kernel`), the tile state in one flat array,
and a one-block history's product across the samples (:func:`product_lanes`)
(:func:`march_chunk2`, :func:`_march2`); above
:data:`uq_deltawing.struct_kernel.MAX_MODES` modes version 2 runs the loop of version 1
with the derivative of :mod:`uq_deltawing.cubic_kernel` (one small dense product per
evaluation, whose code does not grow with the mode count). Numba keys the on-disk cache of a function on its own
file only, while the loops compile those modules into themselves: :data:`CACHE_DEPS`
folds all their sources into the cache's stamp, so an edit to any one recompiles.
"""

from __future__ import annotations

import sys

import numba
import numpy as np

from uq_deltawing import cubic_kernel as ck
from uq_deltawing import hamming, kernel_common
from uq_deltawing import struct_kernel as sk
from uq_deltawing.hamming import CORRECTOR, FINAL, MODIFIER, PREDICTOR
from uq_deltawing.kernel_common import (
    END_ROWS,
    FASTMATH,
    TILE,
    end_of_tile,
    end_of_tile_lanes,
    substep_lanes,
    substep_load,
    window_in,
    window_out,
)

#: Fast-math flags of the loop: :data:`FASTMATH` without reassociation. With both
#: reassociation and contraction LLVM rounds some lanes of a vectorized loop differently
#: from the same lanes in its scalar remainder (found by the batch-invariance tests: a
#: sample's bits then depended on its position in the tile); either flag alone does not.
LOOP_FASTMATH = FASTMATH - {"reassoc"}

#: The structural kernel of the loop: 2 (:func:`march_chunk2`, the substep generated for
#: the mode count by :mod:`uq_deltawing.struct_kernel`; the default) or 1
#: (:func:`march_chunk`, the loops over modes at run time; kept for the side-by-side
#: benchmark). Both give the same results to round-off.
VERSION = 2

#: Lane counts summed over the calls of :func:`march_chunk2` (a profile, not a result):
#: lanes run in corrector passes, of those still open, Hamming lanes, RK4 lanes.
STATS = np.zeros(4, dtype=np.int64)


@numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy")
def product(MT, H, w0, p, W, P):
    """``P[o, l] = sum_{j<p} MT[o, j] H[l, w0 + j] + sum_{j<m} MT[o, p + j] H[l, 2p + j]``
    (the wake window, then the input ``u`` stored after the ring buffer) for the samples
    ``l < W`` (W even).

    Four rows by two samples at a time (eight sums in registers), the rows past the last
    multiple of four one at a time (two sums). Each sum runs over j in one fixed order
    (the compiler vectorizes over j and may reassociate, but the code and the trip count
    are the same for every pair of samples), so a sample's value does not depend on the
    others or on W.
    """
    R = MT.shape[0]
    m = MT.shape[1] - p
    R4 = R - R % 4
    for l in range(0, W, 2):  # a pair's rows of H stay in L1 while MT streams by
        H0 = H[l, w0 : w0 + p]  # views indexed from 0: no wraparound test per load
        H1 = H[l + 1, w0 : w0 + p]
        V0 = H[l, 2 * p :]
        V1 = H[l + 1, 2 * p :]
        for o in range(0, R4, 4):
            M0 = MT[o]
            M1 = MT[o + 1]
            M2 = MT[o + 2]
            M3 = MT[o + 3]
            a0 = 0.0
            a1 = 0.0
            a2 = 0.0
            a3 = 0.0
            b0 = 0.0
            b1 = 0.0
            b2 = 0.0
            b3 = 0.0
            for j in range(p):
                h0 = H0[j]
                h1 = H1[j]
                m0 = M0[j]
                m1 = M1[j]
                m2 = M2[j]
                m3 = M3[j]
                a0 += m0 * h0
                a1 += m1 * h0
                a2 += m2 * h0
                a3 += m3 * h0
                b0 += m0 * h1
                b1 += m1 * h1
                b2 += m2 * h1
                b3 += m3 * h1
            for j in range(m):
                h0 = V0[j]
                h1 = V1[j]
                m0 = M0[p + j]
                m1 = M1[p + j]
                m2 = M2[p + j]
                m3 = M3[p + j]
                a0 += m0 * h0
                a1 += m1 * h0
                a2 += m2 * h0
                a3 += m3 * h0
                b0 += m0 * h1
                b1 += m1 * h1
                b2 += m2 * h1
                b3 += m3 * h1
            P[o, l] = a0
            P[o + 1, l] = a1
            P[o + 2, l] = a2
            P[o + 3, l] = a3
            P[o, l + 1] = b0
            P[o + 1, l + 1] = b1
            P[o + 2, l + 1] = b2
            P[o + 3, l + 1] = b3
        for o in range(R4, R):
            M0 = MT[o]
            a0 = 0.0
            b0 = 0.0
            for j in range(p):
                m0 = M0[j]
                a0 += m0 * H0[j]
                b0 += m0 * H1[j]
            for j in range(m):
                m0 = M0[p + j]
                a0 += m0 * V0[j]
                b0 += m0 * V1[j]
            P[o, l] = a0
            P[o, l + 1] = b0


@numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy")
def product1(MT, H, w0, W, P):
    """:func:`product` for a history of one block (a dense recursion: the window is the
    state, and the input follows it): ``P[o, l] = sum_j MT[o, j] H[l, w0 + j]`` over one
    contiguous run of ``MT.shape[1]`` entries, a whole number of vectors (``MT`` padded
    with zero columns, ``H`` with zeros), so the sums have no scalar remainder; the same
    fixed order for every pair of samples, as in :func:`product`. :func:`product1_into`
    writing no entry."""
    product1_into(MT, H, H, w0, 0, W, P)


@numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy")
def product1_into(MT, H, Hn, pn, n_new, W, P):
    """:func:`product1` (window at ``pn``) that also writes the new history entry, rows
    ``o < n_new`` of the result, into the window of the other history buffer ``Hn``
    (``Hn[l, pn + o]``): the loop then swaps the buffers instead of copying the entry
    into its history (the commit; ``n_new = pn``, the entry's length)."""
    R = MT.shape[0]
    J = MT.shape[1]
    R4 = R - R % 4
    for l in range(0, W, 2):
        H0 = H[l, pn : pn + J]
        H1 = H[l + 1, pn : pn + J]
        N0 = Hn[l, pn : pn + J]
        N1 = Hn[l + 1, pn : pn + J]
        for o in range(0, R4, 4):
            M0 = MT[o]
            M1 = MT[o + 1]
            M2 = MT[o + 2]
            M3 = MT[o + 3]
            a0 = 0.0
            a1 = 0.0
            a2 = 0.0
            a3 = 0.0
            b0 = 0.0
            b1 = 0.0
            b2 = 0.0
            b3 = 0.0
            for j in range(J):
                h0 = H0[j]
                h1 = H1[j]
                m0 = M0[j]
                m1 = M1[j]
                m2 = M2[j]
                m3 = M3[j]
                a0 += m0 * h0
                a1 += m1 * h0
                a2 += m2 * h0
                a3 += m3 * h0
                b0 += m0 * h1
                b1 += m1 * h1
                b2 += m2 * h1
                b3 += m3 * h1
            P[o, l] = a0
            P[o + 1, l] = a1
            P[o + 2, l] = a2
            P[o + 3, l] = a3
            P[o, l + 1] = b0
            P[o + 1, l + 1] = b1
            P[o + 2, l + 1] = b2
            P[o + 3, l + 1] = b3
            if o + 3 < n_new:
                N0[o] = a0
                N0[o + 1] = a1
                N0[o + 2] = a2
                N0[o + 3] = a3
                N1[o] = b0
                N1[o + 1] = b1
                N1[o + 2] = b2
                N1[o + 3] = b3
            else:
                for i in range(4):
                    if o + i < n_new:
                        N0[o + i] = P[o + i, l]
                        N1[o + i] = P[o + i, l + 1]
        for o in range(R4, R):
            M0 = MT[o]
            a0 = 0.0
            b0 = 0.0
            for j in range(J):
                m0 = M0[j]
                a0 += m0 * H0[j]
                b0 += m0 * H1[j]
            P[o, l] = a0
            P[o, l + 1] = b0
            if o < n_new:
                N0[o] = a0
                N1[o] = b0


#: Rows and columns of :func:`product_lanes`' blocks (the padding of :func:`pack_lanes`).
LANE_BLOCK = 4


def pack_lanes(MT: np.ndarray, pn: int) -> np.ndarray:
    """A one-block history's product ``MT`` (rows ``[new state (pn); load (r)]``, columns
    ``[state (pn); input (m)]``) for :func:`product_lanes`: reordered to rows ``[state
    (pn4); load (r4)]`` and columns ``[input (m4); state (pn4)]``, each part padded with
    zeros to a multiple of :data:`LANE_BLOCK` (four), then cut into blocks of four rows by
    four columns, block ``(ob, jb)`` in row ``ob nJ + jb`` (``nJ`` column blocks), its
    entries row by row. The history's rows (:func:`lane_rows`) follow the columns: the
    input first, so that the product's rows land on the next step's state rows."""
    B = LANE_BLOCK
    r, m = MT.shape[0] - pn, MT.shape[1] - pn
    pn4, r4, m4 = (-(-x // B) * B for x in (pn, r, m))
    full = np.zeros((pn4 + r4, m4 + pn4))
    for rows, dst in ((slice(0, pn), 0), (slice(pn, pn + r), pn4)):
        full[dst : dst + rows.stop - rows.start, :m] = MT[rows, pn:]
        full[dst : dst + rows.stop - rows.start, m4 : m4 + pn] = MT[rows, :pn]
    nR, nJ = full.shape[0] // B, full.shape[1] // B
    return np.ascontiguousarray(full.reshape(nR, B, nJ, B).transpose(0, 2, 1, 3).reshape(-1, B * B))


def lane_rows(pn: int, r: int, m: int) -> tuple[int, int, int, int]:
    """The layout of a one-block history buffer of :func:`product_lanes` (rows of
    ``TILE`` lanes): the first state row ``m4``, the first load row ``m4 + pn4``, the
    rows in all (input, state, load, each a multiple of :data:`LANE_BLOCK`) and ``nJ``,
    the column blocks of :func:`pack_lanes` (the input and state rows over four)."""
    B = LANE_BLOCK
    pn4, r4, m4 = (-(-x // B) * B for x in (pn, r, m))
    return m4, m4 + pn4, m4 + pn4 + r4, (m4 + pn4) // B


@numba.njit(cache=True, fastmath=LOOP_FASTMATH, nogil=True, error_model="numpy", _nrt=False)
def product_lanes(MB, nJ, H, Hn, d0, W):
    """The one-block product across the samples: ``Hn[(d0 + o) T + l] = sum_j MT[o, j]
    H[j T + l]`` for the lanes ``l < W``, ``H`` and ``Hn`` flat (rows of ``T = TILE``
    lanes), ``MT`` in the blocks ``MB`` of :func:`pack_lanes` (``nJ`` column blocks).

    Per block of four rows by four columns its sixteen entries are held in registers
    (read once, before the loop over lanes), the loop over lanes is the inner loop and is
    vectorized (four lanes a vector, no horizontal reduction), and each lane's sum runs
    over j in order, ``((a + m_0 x_0) + m_1 x_1) + ...`` (no reassociation:
    :data:`LOOP_FASTMATH`), so a lane's bits are those of the same arithmetic in the
    loop's scalar remainder, whatever the other lanes and ``W``. Each loop takes its
    rows as one view of four rows and indexes it at constant offsets plus the lane: no
    index then needs a wraparound test (which kept the compiler from vectorizing it) and
    the loop's set-up is short (the product runs 56 of these loops per step at the
    paper's 24 states).
    """
    T = TILE
    for ob in range(MB.shape[0] // nJ):
        d = (d0 + 4 * ob) * T
        D = Hn[d : d + 4 * T]
        for jb in range(nJ):
            M = MB[ob * nJ + jb]
            m00, m01, m02, m03 = M[0], M[1], M[2], M[3]
            m10, m11, m12, m13 = M[4], M[5], M[6], M[7]
            m20, m21, m22, m23 = M[8], M[9], M[10], M[11]
            m30, m31, m32, m33 = M[12], M[13], M[14], M[15]
            h = 4 * jb * T
            X = H[h : h + 4 * T]
            if jb == 0:
                for l in range(W):
                    x0, x1, x2, x3 = X[l], X[T + l], X[2 * T + l], X[3 * T + l]
                    D[l] = m00 * x0 + m01 * x1 + m02 * x2 + m03 * x3
                    D[T + l] = m10 * x0 + m11 * x1 + m12 * x2 + m13 * x3
                    D[2 * T + l] = m20 * x0 + m21 * x1 + m22 * x2 + m23 * x3
                    D[3 * T + l] = m30 * x0 + m31 * x1 + m32 * x2 + m33 * x3
            else:
                for l in range(W):
                    x0, x1, x2, x3 = X[l], X[T + l], X[2 * T + l], X[3 * T + l]
                    D[l] = D[l] + m00 * x0 + m01 * x1 + m02 * x2 + m03 * x3
                    D[T + l] = D[T + l] + m10 * x0 + m11 * x1 + m12 * x2 + m13 * x3
                    D[2 * T + l] = D[2 * T + l] + m20 * x0 + m21 * x1 + m22 * x2 + m23 * x3
                    D[3 * T + l] = D[3 * T + l] + m30 * x0 + m31 * x1 + m32 * x2 + m33 * x3


#: Columns of the one-block product are padded to a multiple of this (AVX-512 doubles
#: times an unroll of 2: the loop over a pair's history then has no scalar remainder).
PAD = 16


@numba.njit(cache=True, fastmath=LOOP_FASTMATH, nogil=True, error_model="numpy", _nrt=False)
def _deriv(z, f0, Dq, Dv, gh, ghU, kl, cl, s2, tri, coef, f, force, tmp, W):
    """:func:`uq_deltawing.simd_kernel._deriv` for samples 0..W-1, compiled without
    reference counting (a call would otherwise count its fourteen array arguments up and
    down, more than a small tile's arithmetic); not inlined: six copies in the loop took
    8 s more to compile for 0.3 ms less per single realization."""
    n = kl.shape[0]
    for o in range(n):
        for b in range(W):
            force[o, b] = 0.0
            tmp[o, b] = 0.0
        for i in range(n):
            dq = Dq[o, i]
            dv = Dv[o, i]
            for b in range(W):
                force[o, b] += dq * z[i, b]
                tmp[o, b] += dv * z[n + i, b]
        for b in range(W):
            g_y = f0[o, b] + gh[b] * force[o, b] + ghU[b] * tmp[o, b]
            force[o, b] = g_y
            f[n + o, b] = g_y - cl[o, b] * z[n + o, b] - kl[o, b] * z[o, b]
        for b in range(W):
            f[o, b] = z[n + o, b]
    mono = tmp[0]  # free again: each cubic monomial once, then its n contributions
    for mm in range(tri.shape[0]):
        t0, t1, t2 = tri[mm, 0], tri[mm, 1], tri[mm, 2]
        for b in range(W):
            mono[b] = s2[b] * z[t0, b] * z[t1, b] * z[t2, b]
        for o in range(n):
            c = coef[mm, o]
            for b in range(W):
                f[n + o, b] -= c * mono[b]


@numba.njit(fastmath=LOOP_FASTMATH, inline="always", error_model="numpy")
def _dv(z, f0, Dq, Dv, gh, ghU, kl, cl, s2, tri, coef, f, force, tmp, W, bk):
    """The derivative of :func:`_march`: :func:`uq_deltawing.cubic_kernel.deriv` where
    ``bk`` (:func:`blocked_work`) holds its plan (more modes than
    :data:`uq_deltawing.struct_kernel.MAX_MODES`, version 2), :func:`_deriv` where it is
    empty (version 1)."""
    C, pi, ti, lj, Pw, Fw = bk[0], bk[1], bk[2], bk[3], bk[4], bk[5]
    if lj > 0:
        ck.deriv(z, f0, gh, ghU, kl, cl, s2, C, pi, ti, lj, Pw, Fw, f, force, W)
    else:
        _deriv(z, f0, Dq, Dv, gh, ghU, kl, cl, s2, tri, coef, f, force, tmp, W)


@numba.njit(fastmath=LOOP_FASTMATH, inline="always", error_model="numpy")
def _shift(dst, src, act, W):
    """``dst = src`` for the active samples 0..W-1."""
    for i in range(dst.shape[0]):
        for b in range(W):
            dst[i, b] = src[i, b] if act[b] else dst[i, b]


def march_chunk(MT, pn, n_blk, z_init, f_init, smp, cpl, win, blocked=False, stats=None,  # noqa: ANN001, E501
                linear=False):  # fmt: skip
    """March every sample of a chunk to its last step; returns the most subiterations used.

    ``MT`` (pn + r, n_blk pn + m): the step's whole aerodynamic product (see
    :func:`uq_deltawing.coupled._compiled_loop`): rows ``[new entry; wake part of the
    load]``, columns ``[history window, input u]``; ``pn`` the entries of one history
    block; ``z_init``, ``f_init`` (2n, b): initial state and its derivative,
    samples in the chunk's order (most steps first), ``b`` a whole number of tiles;
    ``smp``, ``cpl``, ``win``: see :mod:`uq_deltawing.kernel_common` (``win`` receives
    the results). ``blocked``: the derivative of :mod:`uq_deltawing.cubic_kernel`
    (version 2 above :data:`~uq_deltawing.struct_kernel.MAX_MODES` modes) instead of
    :func:`_deriv` (version 1), and a one-block history's product as one padded run
    (:func:`product1`). ``stats`` (4,) int64, if given,
    accumulates the lane counts of :data:`STATS`. ``linear``: the wake part of the load
    interpolated linearly over an aerodynamic step's structural substeps
    (``substep_load = "linear"`` of :func:`uq_deltawing.coupled.march`; one substep gives
    the same bits).
    """
    if stats is None:
        stats = np.zeros(4, dtype=np.int64)
    r = cpl.D.shape[0]
    g0 = (np.zeros((r if linear else 0, TILE)), np.zeros((r if linear else 0, TILE)))
    bk = (*_NO_BLOCK, stats, *g0)
    if blocked:
        bk = (*blocked_work(cpl, smp.kl.shape[0]), stats, *g0)
        if n_blk == 1:  # one contiguous run, padded: see product1
            J = MT.shape[1]
            MT = np.ascontiguousarray(np.pad(MT, ((0, 0), (0, -(-J // PAD) * PAD - J))))
    return _march_chunk(MT, pn, n_blk, z_init, f_init, smp, cpl, win, bk)


#: The empty plan: :func:`_march` runs :func:`_deriv`.
_NO_BLOCK = (np.zeros(0), np.zeros(0, np.int64), np.zeros(0, np.int64), 0, np.zeros(0),
             np.zeros(0))  # fmt: skip


def blocked_work(cpl, n: int) -> tuple:  # noqa: ANN001
    """The plan and scratch arrays of :func:`uq_deltawing.cubic_kernel.deriv` for a chunk
    (``(C, pi, ti, lj, P, F)``, one tile wide)."""
    Dm = cpl.D
    C, pi, ti, lj = ck.plan(Dm[:, 1 : 1 + n], Dm[:, 1 + n :], cpl.tri, cpl.coef)
    return (C, pi, ti, lj, *ck.scratch(n))


@numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy")
def _march_chunk(MT, pn, n_blk, z_init, f_init, smp, cpl, win, bk):
    """:func:`march_chunk`'s compiled part: the work arrays, then :func:`_march`."""
    work2, work1, workb, worki = _work(MT, pn, n_blk, smp, cpl)
    return _march(MT, pn, n_blk, z_init, f_init, smp, cpl, win, work2, work1, workb, worki, bk)


@numba.njit(cache=True, fastmath=FASTMATH, nogil=True, error_model="numpy")
def _work(MT, pn, n_blk, smp, cpl):
    """The work arrays of the loop (allocated once per chunk, one tile wide)."""
    T = TILE
    Dm = cpl.D
    n = smp.kl.shape[0]
    n2 = 2 * n
    Dq = np.ascontiguousarray(Dm[:, 1 : 1 + n])
    Dv = np.ascontiguousarray(Dm[:, 1 + n :])
    p = n_blk * pn
    m_u = MT.shape[1] - p  # = m
    # separate allocations, so the compiler can tell them apart (vectorization)
    H = np.zeros((T, 2 * p + m_u))  # per sample: the ring buffer (twice), then u
    P = np.zeros((MT.shape[0], T))
    f = np.empty((n2, T))
    force = np.empty((n, T))
    force_old = np.empty((n, T))
    tmp = np.empty((n, T))
    zs = np.empty((n2, T))
    zc = np.zeros((n2, T))
    pz = np.zeros((n2, T))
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
    diverged = np.empty(T, dtype=np.bool_)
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
    KL = np.empty((n, T))
    CL = np.empty((n, T))
    HS = np.empty(T)
    HH = np.empty(T)
    HU = np.empty(T)
    GG = np.empty(T)
    GH = np.empty(T)
    GHU = np.empty(T)
    S2 = np.empty(T)
    FS = np.empty(T)
    NS = np.empty(T, dtype=np.int64)
    NP = np.empty(T, dtype=np.int64)  # corrector passes
    work2 = (
        H,
        P,
        f,
        force,
        force_old,
        tmp,
        zs,
        zc,
        pz,
        base,
        k1,
        k2,
        k3,
        zn,
        Z0,
        Z1,
        Z2,
        Z3,
        F0,
        F1,
        F2,
        F3,
        PP,
        CP,
        G0,
        KL,
        CL,
        Dq,
        Dv,
    )
    work1 = (ch, sz, HS, HH, HU, GG, GH, GHU, S2, FS)
    workb = (act, ham, first, done, diverged)
    worki = (NS, NP)
    return work2, work1, workb, worki


@numba.njit(cache=True, fastmath=LOOP_FASTMATH, nogil=True, error_model="numpy", _nrt=False)
def _march(MT, pn, n_blk, z_init, f_init, smp, cpl, win, work2, work1, workb, worki, bk):
    """The loop of :func:`march_chunk` on its work arrays, compiled without reference
    counting (it allocates nothing): an array argument of an inlined function, or a field
    of ``smp``, ``cpl`` or ``win`` taken inside a loop, would otherwise cost an atomic
    increment and decrement per use, per step, which is more than a small tile's work.

    Each step runs over the lanes up to the last live one (a sample's steps and its
    failure only end, so a lane past it is done for good; the tile's samples come most
    steps first). The structural history (``Z0`` .. ``Z3``, ``F0`` .. ``F2``; ``F3`` is
    not read) moves by renaming the arrays when every live lane takes the substep and
    by masked copies when not: the same values either way."""
    Dm = cpl.D
    alpha, tri, coef = cpl.alpha, cpl.tri, cpl.coef
    tol, max_sub = cpl.tol, cpl.max_sub
    nsub, hs, h, hU, g = smp.nsub, smp.hs, smp.h, smp.hU, smp.g
    gh, ghU, kl, cl, s2, fscale = smp.gh, smp.ghU, smp.kl, smp.cl, smp.s2, smp.fscale
    failed = win.failed
    n = kl.shape[0]
    n2 = 2 * n
    r = Dm.shape[0]
    b_all = z_init.shape[1]
    p = n_blk * pn
    (
        H,
        P,
        f,
        force,
        force_old,
        tmp,
        zs,
        zc,
        pz,
        base,
        k1,
        k2,
        k3,
        zn,
        Z0,
        Z1,
        Z2,
        Z3,
        F0,
        F1,
        F2,
        F3,
        PP,
        CP,
        G0,
        KL,
        CL,
        Dq,
        Dv,
    ) = work2
    T = H.shape[0]
    ch, sz, HS, HH, HU, GG, GH, GHU, S2, FS = work1
    act, ham, first, done, diverged = workb
    NS, NP = worki
    stats = bk[6]
    G0P, G0E = bk[7], bk[8]  # the load at step k and at k + 1 (linear), else empty
    lin = G0P.shape[0] > 0
    used = 0
    for lo in range(0, b_all, T):
        nl = 0  # live samples of the tile: a prefix (most steps first)
        for l in range(T):
            if smp.n_steps[lo + l] > 0:
                nl = l + 1
        if nl == 0:
            continue
        W = nl + (nl & 1)  # even: the product takes samples in pairs
        for l in range(W):
            b = lo + l
            NP[l] = 0
            HS[l] = hs[b]
            HH[l] = h[b]
            HU[l] = hU[b]
            GG[l] = g[b]
            GH[l] = gh[b]
            GHU[l] = ghU[b]
            S2[l] = s2[b]
            FS[l] = fscale[b]
            for i in range(H.shape[1]):
                H[l, i] = 0.0
        for i in range(n):
            for l in range(W):
                KL[i, l] = kl[i, lo + l]
                CL[i, l] = cl[i, lo + l]
        for i in range(n2):
            for l in range(W):
                Z0[i, l] = z_init[i, lo + l]
                F0[i, l] = f_init[i, lo + l]
                Z1[i, l] = 0.0
                Z2[i, l] = 0.0
                Z3[i, l] = 0.0
                F1[i, l] = 0.0
                F2[i, l] = 0.0
                F3[i, l] = 0.0
                PP[i, l] = 0.0
                CP[i, l] = 0.0
                zn[i, l] = 0.0
        if lin:  # the load at step 0: an empty wake, the steady angle of attack
            for o in range(r):
                for l in range(W):
                    G0P[o, l] = GG[l] * (Dm[o, 0] * alpha)
        pos = n_blk - 1  # the window is blocks pos + 1 .. pos + n_blk
        for k in range(smp.n_steps[lo]):
            smax = 0
            last = 0
            for l in range(W):
                b = lo + l
                # samples past nl (padding) take part masked out, never active
                NS[l] = 0 if (l >= nl or failed[b] or smp.n_steps[b] <= k) else nsub[b]
                smax = max(smax, NS[l])
                last = l + 1 if NS[l] > 0 else last
            if smax == 0:  # every sample of the tile has failed or settled
                break
            # the lanes past the last live one are done for good (a sample's steps and
            # failure only end): drop them, as a smaller tile (each lane's arithmetic is
            # its own, so the same bits)
            W = last + (last & 1)
            # -- aerodynamics: the input u_k of step k, then one product gives the new
            # history entry and the wake part of y_{k+1} (times g: G0)
            for l in range(W):
                H[l, 2 * p] = alpha
                for i in range(n):
                    H[l, 2 * p + 1 + i] = HH[l] * Z0[i, l]
                    H[l, 2 * p + 1 + n + i] = HU[l] * Z0[n + i, l]
            if n_blk == 1 and bk[3] > 0:  # blocked: MT padded (march_chunk), one run
                product1(MT, H, pn, W, P)
            else:
                product(MT, H, (pos + 1) * pn, p, W, P)
            for o in range(r):
                for l in range(W):
                    G0[o, l] = GG[l] * P[pn + o, l]
                    if lin:
                        G0E[o, l] = G0[o, l]
            # -- structure: nsub substeps with the load of step k + 1 (as simd_kernel.step)
            for sub in range(smax):
                if lin:  # interpolated to the substep's end; the last one exactly k + 1
                    substep_load(sub, NS, W, G0P, G0E, G0)
                n_rk, n_ham = substep_lanes(k, sub, NS, W, act, ham, first)
                if n_rk + n_ham == 0:
                    continue
                if n_rk > 0:  # RK4 starter (each sample's first three structural steps)
                    stats[3] += n_rk
                    for i in range(n2):
                        for b in range(W):
                            zs[i, b] = Z0[i, b] + 0.5 * HS[b] * F0[i, b]
                    _dv(zs, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, k1, force, tmp, W, bk)
                    for i in range(n2):
                        for b in range(W):
                            zs[i, b] = Z0[i, b] + 0.5 * HS[b] * k1[i, b]
                    _dv(zs, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, k2, force, tmp, W, bk)
                    for i in range(n2):
                        for b in range(W):
                            zs[i, b] = Z0[i, b] + HS[b] * k2[i, b]
                    _dv(zs, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, k3, force, tmp, W, bk)
                    for i in range(n2):
                        for b in range(W):
                            v = Z0[i, b] + (HS[b] / 6.0) * (
                                F0[i, b] + 2.0 * k1[i, b] + 2.0 * k2[i, b] + k3[i, b]
                            )
                            rk = act[b] and not ham[b]
                            zn[i, b] = v if rk else zn[i, b]
                            PP[i, b] = v if rk else PP[i, b]
                            CP[i, b] = v if rk else CP[i, b]
                if n_ham > 0:  # Hamming: predictor, modifier, iterated corrector, final
                    for i in range(n2):
                        for b in range(W):
                            pv = Z3[i, b] + PREDICTOR * HS[b] * (
                                2.0 * F0[i, b] - F1[i, b] + 2.0 * F2[i, b]
                            )
                            pz[i, b] = pv
                            mod = pv - MODIFIER * (PP[i, b] - CP[i, b])
                            zs[i, b] = pv if first[b] else mod
                            base[i, b] = 0.125 * (
                                9.0 * Z0[i, b]
                                - Z2[i, b]
                                + 3.0 * HS[b] * (2.0 * F0[i, b] - F1[i, b])
                            )
                    _dv(zs, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force_old, tmp, W, bk)
                    for i in range(n2):
                        for b in range(W):
                            zc[i, b] = base[i, b] + CORRECTOR * HS[b] * f[i, b]
                    n_open = 0
                    for b in range(W):
                        done[b] = not ham[b]
                        if ham[b]:
                            n_open += 1
                    stats[2] += n_open
                    it = 0
                    while it < max_sub and n_open > 0:
                        it += 1
                        stats[0] += W
                        stats[1] += n_open
                        for b in range(W):
                            NP[b] += 0 if done[b] else 1
                        _dv(zc, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force, tmp, W, bk)
                        for b in range(W):
                            ch[b] = 0.0
                            sz[b] = FS[b]
                        for o in range(n):
                            for b in range(W):
                                ch[b] = max(ch[b], abs(force[o, b] - force_old[o, b]))
                                sz[b] = max(sz[b], abs(force[o, b]))
                                force_old[o, b] = force_old[o, b] if done[b] else force[o, b]
                        for i in range(n2):
                            for b in range(W):
                                v = base[i, b] + CORRECTOR * HS[b] * f[i, b]
                                zc[i, b] = zc[i, b] if done[b] else v
                        n_open = 0
                        for b in range(W):
                            done[b] = done[b] or not ch[b] > tol * sz[b]
                            if not done[b]:
                                n_open += 1
                    if it > used:
                        used = it
                    for i in range(n2):
                        for b in range(W):
                            v = zc[i, b] + FINAL * (pz[i, b] - zc[i, b])
                            hb = ham[b]
                            zn[i, b] = v if hb else zn[i, b]
                            PP[i, b] = pz[i, b] if hb else PP[i, b]
                            CP[i, b] = zc[i, b] if hb else CP[i, b]
                # shift the history of the active samples; the new state and derivative
                _dv(zn, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force, tmp, W, bk)
                every = True  # every live sample takes this substep
                for b in range(min(nl, W)):
                    every = every and act[b]
                if every:  # rotate the buffers instead of copying them (F3 is not read)
                    Z3, Z2, Z1, Z0, zn = Z2, Z1, Z0, zn, Z3
                    F2, F1, F0, f = F1, F0, f, F2
                else:
                    _shift(Z3, Z2, act, W)
                    _shift(Z2, Z1, act, W)
                    _shift(Z1, Z0, act, W)
                    _shift(Z0, zn, act, W)
                    _shift(F2, F1, act, W)
                    _shift(F1, F0, act, W)
                    _shift(F0, f, act, W)
            if lin:
                for o in range(r):
                    for l in range(W):
                        G0P[o, l] = G0E[o, l]
                        G0[o, l] = G0E[o, l]
            # -- guard, window statistics, saturation (at the aerodynamic step)
            end_of_tile(k, lo, nl, Z0, smp, cpl, win, diverged)
            # -- commit the new history entry (twice: the window stays contiguous)
            pos = (pos + 1) % n_blk
            a0 = pos * pn
            a1 = (pos + n_blk) * pn
            for l in range(W):
                for j in range(pn):
                    H[l, a0 + j] = P[j, l]
                    H[l, a1 + j] = P[j, l]
            for l in range(nl):
                if diverged[l]:  # clear the state and history of a sample that diverged
                    for i in range(n2):
                        Z0[i, l] = 0.0
                        Z1[i, l] = 0.0
                        Z2[i, l] = 0.0
                        Z3[i, l] = 0.0
                        F0[i, l] = 0.0
                        F1[i, l] = 0.0
                        F2[i, l] = 0.0
                        F3[i, l] = 0.0
                        PP[i, l] = 0.0
                        CP[i, l] = 0.0
                    for i in range(H.shape[1]):
                        H[l, i] = 0.0
        for l in range(nl):
            win.passes[lo + l] += NP[l]
    return used


#: Fewest lanes at which :func:`_march2` renames the structural history; below it, the
#: masked shift (at a few lanes the copies cost little, and a sample alone, one or two
#: lanes, then takes the other path than in a full tile: the same bits, tested).
RENAME_LANES = 16


@numba.njit(fastmath=LOOP_FASTMATH, inline="always", error_model="numpy")
def _unrotate(Zs, Fs, rot, n2, W):
    """Move the slots of rotation ``rot`` (:data:`uq_deltawing.struct_kernel.HISTORY`)
    back to rotation 0: ``Z_j`` from slot ``(j + rot) % 4`` to slot ``j``, lanes < W."""
    for i in range(n2):
        for b in range(W):
            z0, z1, z2, z3 = (
                Zs[rot][i, b],
                Zs[(1 + rot) % 4][i, b],
                Zs[(2 + rot) % 4][i, b],
                Zs[(3 + rot) % 4][i, b],
            )
            f0, f1, f2 = Fs[rot][i, b], Fs[(1 + rot) % 4][i, b], Fs[(2 + rot) % 4][i, b]
            Zs[0][i, b], Zs[1][i, b], Zs[2][i, b], Zs[3][i, b] = z0, z1, z2, z3
            Fs[0][i, b], Fs[1][i, b], Fs[2][i, b] = f0, f1, f2


def march_chunk2(MT, pn, n_blk, z_init, f_init, smp, cpl, win, stats, linear=False):  # noqa: ANN001
    """:func:`march_chunk` with the structural substep generated for the mode count
    (:mod:`uq_deltawing.struct_kernel`; up to :data:`~uq_deltawing.struct_kernel.MAX_MODES`
    modes, :func:`march_chunk` above that): allocates the tile state (one flat array, see
    :func:`uq_deltawing.struct_kernel.layout`) and runs :func:`_march2`; ``stats`` (4,)
    int64 accumulates the lane counts of the profile (:data:`STATS`); ``linear`` as in
    :func:`march_chunk` (the passes read the load from the tile state's ``G0`` rows, which
    the loop sets per substep)."""
    n = smp.kl.shape[0]
    if n > sk.MAX_MODES:  # the generated code would take minutes to compile
        return march_chunk(MT, pn, n_blk, z_init, f_init, smp, cpl, win, True, stats, linear)
    T = TILE
    lay = sk.layout(n)
    S = np.zeros((lay["rows"] + len(END_ROWS)) * T)  # then the rows of end_of_tile_lanes
    S2 = S.reshape(lay["rows"] + len(END_ROWS), T)
    Fl = np.zeros(len(sk.FLAG_ROWS) * T, dtype=np.bool_)
    rows2 = tuple(
        S2[lay[k] : lay[k] + (2 * n if k in sk.STATE_ROWS else n)]
        for k in ("Z0", "Z1", "Z2", "Z3", "F0", "F1", "F2", "F3", "PP", "CP", "zs", "k1", "k2",
                  "k3", "fk", "zn", "G0", "KL", "CL")
    )  # fmt: skip
    rows1 = tuple(S2[lay[k]] for k in sk.SAMPLE_ROWS)
    flags = tuple(Fl[i * T : (i + 1) * T] for i in range(len(sk.FLAG_ROWS)))
    Dm = cpl.D
    K = sk.constants(Dm[:, 1 : 1 + n], Dm[:, 1 + n :], cpl.coef)
    p = n_blk * pn
    lanes = lane_rows(pn, MT.shape[0] - pn, MT.shape[1] - pn)
    if n_blk == 1:  # the product across the samples: see product_lanes
        rows = lanes[2]  # MT: the blocks
        MT = pack_lanes(MT, pn)
        H = np.zeros((0, 0))
        HL = np.zeros(2 * rows * T)  # two buffers, one after the other
    else:
        H = np.zeros((T, 2 * p + MT.shape[1] - p))
        HL = np.zeros(0)
    P = np.zeros((MT.shape[0], T))
    NS = np.zeros(T, dtype=np.int64)
    diverged = np.zeros(T, dtype=np.bool_)
    dims = (0.0,) * n  # its length, the mode count, selects the generated code
    r = cpl.D.shape[0]
    G0P, G0E = np.zeros((r if linear else 0, T)), np.zeros((r if linear else 0, T))
    return _march2(
        MT, pn, n_blk, z_init, f_init, smp, cpl, win, H, HL, P, S, Fl, K, rows2, rows1, flags,
        NS, diverged, dims, stats, G0P, G0E, lanes,
    )  # fmt: skip


@numba.njit(cache=True, fastmath=LOOP_FASTMATH, nogil=True, error_model="numpy", _nrt=False)
def _march2(MT, pn, n_blk, z_init, f_init, smp, cpl, win, H, HL, P, S, Fl, K, rows2, rows1,
            flags, NS, diverged, dims, stats, G0P, G0E, lanes):  # fmt: skip
    """:func:`_march` with the substep of :mod:`uq_deltawing.struct_kernel`: ``S``, ``Fl``
    the tile state and flags, ``rows2``, ``rows1``, ``flags`` views of their blocks, ``K``
    the derivative's constants; the same steps, masks and formulas in the same order.
    ``G0P``, ``G0E`` (r, TILE): the load at step k and k + 1 (``linear``), else (0, TILE).
    ``S`` ends with the rows of :func:`~uq_deltawing.kernel_common.end_of_tile_lanes`
    (the end of step without saturation). A one-block history (``n_blk = 1``) is ``HL``,
    two flat buffers of :func:`lane_rows` rows of ``TILE`` lanes (the input, the state,
    the load), ``MT`` packed by :func:`pack_lanes`: :func:`product_lanes` reads one and
    writes the next state and the load into the other, and the loop swaps them; ``H``
    (``TILE``, ``2 n_blk pn + m``) is then empty, else it holds the sample-major ring
    buffer of :func:`product`; ``lanes`` is :func:`lane_rows` of the one-block history.

    As in :func:`_march`, each step runs over the lanes up to the last live one, and the
    structural history is renamed when every sample takes the substep or never steps
    again (the lanes that do not step then are failed or past their last step, whose
    results are written): the rotation ``rot`` of
    :data:`uq_deltawing.struct_kernel.HISTORY`'s slots, ``Z0`` the view ``Zs[rot]``;
    else shifted by masked copies. The same values either way."""
    alpha = cpl.alpha
    tol, max_sub = cpl.tol, cpl.max_sub
    nsub, hs, h, hU, g = smp.nsub, smp.hs, smp.h, smp.hU, smp.g
    gh, ghU, kl, cl, s2, fscale = smp.gh, smp.ghU, smp.kl, smp.cl, smp.s2, smp.fscale
    failed = win.failed
    n = kl.shape[0]
    n2 = 2 * n
    Dm = cpl.D
    r = Dm.shape[0]
    b_all = z_init.shape[1]
    p = n_blk * pn
    Z0, Z1, Z2, Z3, F0, F1, F2, F3, PP, CP, zs, k1, k2, k3, fk, zn, G0, KL, CL = rows2
    Zs, Fs = (Z0, Z1, Z2, Z3), (F0, F1, F2, F3)  # the slots: Z_j is Zs[(j + rot) % 4]
    HS, GH, GHU, S2, FS, NP = rows1
    first, ham, act, done = flags
    T = P.shape[1]
    lin = G0P.shape[0] > 0
    # a one-block history: rows of the lanes (lane_rows), the two buffers A and B of HL
    m4, y0, _, nJ = lanes  # the first state row, the first load row, MT's column blocks
    nrow = HL.shape[0] // (2 * T)
    HA = HL[: nrow * T]
    HB = HL[nrow * T :]
    E = S[S.shape[0] - len(END_ROWS) * T :]  # the window rows (end_of_tile_lanes)
    by_lanes = not cpl.saturate  # the cycle tracking of saturation runs end_of_tile
    # lanes rounded up to even for product (pairs); product_lanes takes any count, so a
    # rom sample alone runs one lane, not two
    pair = 1 if n_blk > 1 else 0
    used = 0
    for lo in range(0, b_all, T):
        nl = 0  # live samples of the tile: a prefix (most steps first)
        for l in range(T):
            if smp.n_steps[lo + l] > 0:
                nl = l + 1
        if nl == 0:
            continue
        W = nl + (nl & pair)
        for i in range(S.shape[0]):
            S[i] = 0.0
        if lin:  # the load at step 0: an empty wake, the steady angle of attack
            for o in range(r):
                for l in range(W):
                    G0P[o, l] = g[lo + l] * (Dm[o, 0] * alpha)
        for l in range(W):
            b = lo + l
            HS[l] = hs[b]
            GH[l] = gh[b]
            GHU[l] = ghU[b]
            S2[l] = s2[b]
            FS[l] = fscale[b]
            for i in range(H.shape[1]):
                H[l, i] = 0.0
        for i in range(HL.shape[0]):  # both buffers; the input's first entry is alpha
            HL[i] = 0.0
        for l in range(T if n_blk == 1 else 0):
            HA[l] = alpha
            HB[l] = alpha
        for i in range(n):
            for l in range(W):
                KL[i, l] = kl[i, lo + l]
                CL[i, l] = cl[i, lo + l]
        for i in range(n2):
            for l in range(W):
                Zs[0][i, l] = z_init[i, lo + l]  # rotation 0 at a tile's start
                Fs[0][i, l] = f_init[i, lo + l]
        nmin = smp.n_steps[lo]
        for l in range(nl):
            nmin = min(nmin, smp.n_steps[lo + l])
        if by_lanes:
            window_in(lo, W, E, smp, win)
        pos = n_blk - 1  # the window is blocks pos + 1 .. pos + n_blk
        rot = 0
        for k in range(smp.n_steps[lo]):
            smax = 0
            last = 0
            n_live = 0
            for l in range(W):
                b = lo + l
                # samples past nl (padding) take part masked out, never active
                NS[l] = 0 if (l >= nl or failed[b] or smp.n_steps[b] <= k) else nsub[b]
                smax = max(smax, NS[l])
                last = l + 1 if NS[l] > 0 else last
                n_live += 1 if NS[l] > 0 else 0
            if smax == 0:  # every sample of the tile has failed or settled
                break
            # the lanes past the last live one are done for good: dropped (as _march)
            W = last + (last & pair)
            nw = min(nl, W)
            Z0 = Zs[rot]
            # -- aerodynamics: the input u_k of step k, then one product gives the new
            # history entry and the wake part of y_{k+1} (times g: G0)
            if n_blk == 1:  # the input as rows of lanes, then the product across them
                for i in range(n):
                    Hq = HA[(1 + i) * T : (2 + i) * T]
                    Hv = HA[(1 + n + i) * T : (2 + n + i) * T]
                    for l in range(W):
                        Hq[l] = h[lo + l] * Z0[i, l]
                        Hv[l] = hU[lo + l] * Z0[n + i, l]
                product_lanes(MT, nJ, HA, HB, m4, W)
                for o in range(r):
                    Y = HB[(y0 + o) * T : (y0 + o + 1) * T]
                    for l in range(W):
                        G0[o, l] = g[lo + l] * Y[l]
                        if lin:
                            G0E[o, l] = G0[o, l]
            else:
                for l in range(W):
                    b = lo + l
                    H[l, 2 * p] = alpha
                    for i in range(n):
                        H[l, 2 * p + 1 + i] = h[b] * Z0[i, l]
                        H[l, 2 * p + 1 + n + i] = hU[b] * Z0[n + i, l]
                product(MT, H, (pos + 1) * pn, p, W, P)
                for o in range(r):
                    for l in range(W):
                        G0[o, l] = g[lo + l] * P[pn + o, l]
                        if lin:
                            G0E[o, l] = G0[o, l]
            # -- structure: nsub substeps with the load of step k + 1
            for sub in range(smax):
                if lin:  # interpolated to the substep's end; the last one exactly k + 1
                    substep_load(sub, NS, W, G0P, G0E, G0)
                n_rk, n_ham = substep_lanes(k, sub, NS, W, act, ham, first)
                if n_rk + n_ham == 0:
                    continue
                Z0, F0 = Zs[rot], Fs[rot]
                if n_rk > 0:  # RK4 starter (each sample's first three structural steps)
                    stats[3] += n_rk
                    for i in range(n2):
                        for b in range(W):
                            zs[i, b] = Z0[i, b] + 0.5 * HS[b] * F0[i, b]
                    sk.deriv(S, K, W, dims)
                    for i in range(n2):
                        for b in range(W):
                            k1[i, b] = fk[i, b]
                            zs[i, b] = Z0[i, b] + 0.5 * HS[b] * fk[i, b]
                    sk.deriv(S, K, W, dims)
                    for i in range(n2):
                        for b in range(W):
                            k2[i, b] = fk[i, b]
                            zs[i, b] = Z0[i, b] + HS[b] * fk[i, b]
                    sk.deriv(S, K, W, dims)
                    for i in range(n2):
                        for b in range(W):
                            v = Z0[i, b] + (HS[b] / 6.0) * (
                                F0[i, b] + 2.0 * k1[i, b] + 2.0 * k2[i, b] + fk[i, b]
                            )
                            rk = act[b] and not ham[b]
                            zn[i, b] = v if rk else zn[i, b]
                            PP[i, b] = v if rk else PP[i, b]
                            CP[i, b] = v if rk else CP[i, b]
                if n_ham > 0:  # Hamming: predictor, modifier, iterated corrector
                    sk.predict(S, Fl, K, W, dims, rot)
                    n_open = 0
                    for b in range(W):
                        done[b] = not ham[b]
                        if ham[b]:
                            n_open += 1
                    stats[2] += n_open
                    it = 0
                    while it < max_sub and n_open > 0:
                        it += 1
                        stats[0] += W
                        stats[1] += n_open
                        n_open = sk.correct(S, Fl, K, tol, W, dims)
                    if it > used:
                        used = it
                # the final value, the new derivative, the history renamed or shifted
                every = n_rk + n_ham == n_live and W >= RENAME_LANES
                if not every and rot != 0:  # the masked shift runs at rotation 0
                    _unrotate(Zs, Fs, rot, n2, W)
                    rot = 0
                sk.finish(S, Fl, K, W, dims, rot, every)
                if every:
                    rot = (rot + 3) % 4
            if lin:
                for o in range(r):
                    for l in range(W):
                        G0P[o, l] = G0E[o, l]
            # -- guard, window statistics, saturation (at the aerodynamic step)
            n_div = 1
            Z0 = Zs[rot]
            if by_lanes:
                n_div = end_of_tile_lanes(k, lo, nw, nmin, Z0, NS, E, smp, cpl, win, diverged)
            else:
                end_of_tile(k, lo, nw, Z0, smp, cpl, win, diverged)
            # -- commit the new history entry (twice: the window stays contiguous; one
            # block: the product wrote it into the other buffer, which becomes HA)
            pos = (pos + 1) % n_blk
            a0 = pos * pn
            a1 = (pos + n_blk) * pn
            if n_blk == 1:
                HA, HB = HB, HA
            else:
                for l in range(W):
                    for j in range(pn):
                        H[l, a0 + j] = P[j, l]
                        H[l, a1 + j] = P[j, l]
            for l in range(nw if n_div > 0 else 0):
                if diverged[l]:  # clear the state and history of a sample that diverged
                    for i in range(n2):
                        for j in range(4):  # every slot, whatever the rotation
                            Zs[j][i, l] = 0.0
                            Fs[j][i, l] = 0.0
                        PP[i, l] = 0.0
                        CP[i, l] = 0.0
                    for i in range(H.shape[1]):
                        H[l, i] = 0.0
                    for i in range(m4, y0 if n_blk == 1 else 0):  # its state (the input
                        HA[i * T + l] = 0.0  # is written from Z0 at the next step)
        if by_lanes:
            window_out(lo, nl, E, win)
        for l in range(nl):
            win.passes[lo + l] += int(NP[l])
    return used


#: The modules whose code is compiled into this module's cached functions (the loops
#: inline :mod:`uq_deltawing.struct_kernel`'s generated passes, call
#: :mod:`uq_deltawing.cubic_kernel`, inline :func:`~uq_deltawing.kernel_common.end_of_tile`
#: and take :mod:`uq_deltawing.hamming`'s constants): their sources are folded into the
#: cache's stamp (:func:`~uq_deltawing.kernel_common.guard_cache`), so an edit to any of
#: them alone recompiles the loops instead of loading stale code.
CACHE_DEPS = (sys.modules[__name__], sk, ck, kernel_common, hamming)

#: The digest of :data:`CACHE_DEPS` in the cache stamps.
CACHE_DIGEST = kernel_common.guard_cache(
    [product, product1, product1_into, product_lanes, _deriv, _work, _march_chunk, _march, _march2],
    CACHE_DEPS,
)
