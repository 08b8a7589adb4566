"""The structural derivative of many modes as one small dense product over a tile.

For more modes than :mod:`uq_deltawing.struct_kernel` generates code for, the compiled loop
(:mod:`uq_deltawing.loop_kernel`, version 2) evaluates ``f(z)`` of the modal equations as
a product of a small dense matrix by a tile of samples (samples innermost):

1. the ``n (n + 1) / 2`` pair products ``q_r q_s`` (``r <= s``), one pass over the tile
   each, then the rows ``g h`` and ``g h / U``, in the scratch array ``P``;
2. ``L_o = sum_i Dq[o, i] (g h q_i) + Dv[o, i] (g h / U) v_i`` and the cubic
   ``c_o = sum_m coef[m, o] (q_r q_s) q_t`` over the monomials ``r <= s <= t`` (the order of
   :func:`uq_deltawing.coupled.compact_cubic`), both by :func:`fused_gemm`: each column
   ``j`` of the matrix is the product of a row of ``P`` and a row of the state, formed
   where it is used (one multiply) and shared by a block of five output rows; a pass over
   the samples does twenty fused multiply-adds per sample on thirteen loads and five
   stores, so the loop is bound by the multiply-adds, not by memory as one pass per term
   is (:func:`uq_deltawing.loop_kernel._deriv`);
3. the modal force ``g = G0 + L`` and ``a = g - cl v - kl q - s^2 c``.

The code has a fixed size whatever the mode count (the loops over rows and column blocks
run at run time), so it compiles in seconds for any ``n``; only the loop over samples is
vectorized. Every sum runs in one fixed order (the blocks in order, each block's four
terms left to right), lane by lane, without reassociation, so a sample's value does not
depend on the batch or on its place in the tile. Indices into the flat arrays are
unsigned, so the compiler needs no wrap-around test per load (with one it does not
vectorize the loop).

Flops of one derivative per sample (:func:`deriv_flops`): ``n (n + 1) / 2`` pair
products, ``2n + 1`` per column (a multiply to form it, a multiply-add per output row)
and ``6n`` for the force and the acceleration: 5 155 for 10 modes (220 monomials, 20
linear columns), against 5 080 of :func:`uq_deltawing.loop_kernel._deriv` (which does
the linear sums with separate multiplies and the cubic with ``s^2`` per monomial).
"""

from __future__ import annotations

import itertools

import numba
import numpy as np
from numpy.typing import NDArray

from uq_deltawing.kernel_common import FASTMATH, TILE

#: Columns per block of :func:`fused_gemm` (the column counts are padded to a multiple).
CB = 4

_FM = FASTMATH - {"reassoc"}  # as loop_kernel.LOOP_FASTMATH (no import cycle)
_U = np.uint64


def padded(k: int) -> int:
    """``k`` rounded up to a multiple of :data:`CB`."""
    return -(-k // CB) * CB


def plan(
    Dq: NDArray[np.float64], Dv: NDArray[np.float64], tri: NDArray[np.int64],
    coef: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64], int]:  # fmt: skip
    """The constants of :func:`deriv`: the matrix ``C`` (n, J) flattened row by row,
    ``[Dq Dv | coef^T]`` with zero padding columns, and for each column ``j`` the row
    ``pi[j]`` of ``P`` and the row ``ti[j]`` of the state it multiplies; ``lj`` the
    linear columns. ``tri`` must be the monomials of ``compact_cubic``."""
    n = Dq.shape[0]
    pairs = list(itertools.combinations_with_replacement(range(n), 2))
    want = list(itertools.combinations_with_replacement(range(n), 3))
    if [tuple(int(x) for x in t) for t in tri] != want:
        raise ValueError("cubic monomials not in the order r <= s <= t of compact_cubic")
    npr = len(pairs)
    lj, cj = padded(2 * n), padded(len(want))
    C = np.zeros((n, lj + cj))
    C[:, :n] = Dq
    C[:, n : 2 * n] = Dv
    C[:, lj : lj + len(want)] = np.asarray(coef).T
    pi = np.zeros(lj + cj, dtype=np.int64)  # padding columns: row 0 times row 0, times 0
    ti = np.zeros(lj + cj, dtype=np.int64)
    pi[:n], ti[:n] = npr, np.arange(n)  # g h  q_i
    pi[n : 2 * n], ti[n : 2 * n] = npr + 1, np.arange(n, 2 * n)  # g h / U  v_i
    index = {p: k for k, p in enumerate(pairs)}
    for m, (r, s, t) in enumerate(want):
        pi[lj + m], ti[lj + m] = index[r, s], t
    return C.ravel(), pi, ti, lj


#: Byte alignment of the scratch arrays of :func:`scratch` (a cache line): their rows are
#: ``TILE`` doubles, so every row starts on a line and a vector load of four samples never
#: spans two lines. NumPy's allocations are aligned to 16 bytes only: with a row start 16
#: or 48 bytes into a line half the 256-bit loads of :func:`fused_gemm` were split loads
#: (11-15 % of a derivative, 10 modes, one tile; the same bits).
ALIGN = 64


def aligned_zeros(k: int) -> NDArray[np.float64]:
    """``np.zeros(k)`` starting on an :data:`ALIGN`-byte boundary (a view of a slightly
    larger array)."""
    pad = ALIGN // 8
    buf = np.zeros(k + pad)
    off = (-(buf.ctypes.data // 8)) % pad
    return buf[off : off + k]


def scratch(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The flat work arrays of :func:`deriv` for one tile: ``P`` (the pair products, then
    ``g h`` and ``g h / U``) and ``F`` (the ``2n`` rows of the linear and cubic sums), each
    aligned to :data:`ALIGN` bytes."""
    return aligned_zeros((n * (n + 1) // 2 + 2) * TILE), aligned_zeros(2 * n * TILE)


def deriv_flops(n: int, padding: bool = True) -> int:
    """Flops of one :func:`deriv` per sample (with or without the padding columns)."""
    mono = n * (n + 1) * (n + 2) // 6
    cols = padded(2 * n) + padded(mono) if padding else 2 * n + mono
    return n * (n + 1) // 2 + cols * (2 * n + 1) + 6 * n


@numba.njit(cache=True, fastmath=_FM, nogil=True, error_model="numpy", _nrt=False)
def fused_gemm(C, R, J, j0, j1, P, Z, pi, ti, F, f0, W):  # noqa: ANN001
    """``F[(f0 + o) T + b] = sum_{j0 <= j < j1} C[o J + j] P[pi[j] T + b] Z[ti[j] T + b]``
    for the rows ``o < R`` and the samples ``b < W`` (``T`` = :data:`TILE`, ``j1 - j0`` a
    multiple of :data:`CB`): five rows by four columns per pass over the samples (the
    rows past the last multiple of five one at a time), the column blocks in order, each
    block's terms left to right: one fixed order for every lane."""
    T = TILE
    Wu = _U(W)
    R5 = R - R % 5
    for o in range(0, R5, 5):
        g0 = _U((f0 + o + 0) * T)
        g1 = _U((f0 + o + 1) * T)
        g2 = _U((f0 + o + 2) * T)
        g3 = _U((f0 + o + 3) * T)
        g4 = _U((f0 + o + 4) * T)
        for b in range(Wu):
            F[g0 + b] = 0.0
            F[g1 + b] = 0.0
            F[g2 + b] = 0.0
            F[g3 + b] = 0.0
            F[g4 + b] = 0.0
        for j in range(j0, j1, CB):
            c = (o + 0) * J + j
            a00, a01, a02, a03 = C[c], C[c + 1], C[c + 2], C[c + 3]
            c = (o + 1) * J + j
            a10, a11, a12, a13 = C[c], C[c + 1], C[c + 2], C[c + 3]
            c = (o + 2) * J + j
            a20, a21, a22, a23 = C[c], C[c + 1], C[c + 2], C[c + 3]
            c = (o + 3) * J + j
            a30, a31, a32, a33 = C[c], C[c + 1], C[c + 2], C[c + 3]
            c = (o + 4) * J + j
            a40, a41, a42, a43 = C[c], C[c + 1], C[c + 2], C[c + 3]
            p0, p1, p2, p3 = _U(pi[j] * T), _U(pi[j + 1] * T), _U(pi[j + 2] * T), _U(pi[j + 3] * T)
            t0, t1, t2, t3 = _U(ti[j] * T), _U(ti[j + 1] * T), _U(ti[j + 2] * T), _U(ti[j + 3] * T)
            for b in range(Wu):
                x0, x1, x2, x3 = (
                    P[p0 + b] * Z[t0 + b],
                    P[p1 + b] * Z[t1 + b],
                    P[p2 + b] * Z[t2 + b],
                    P[p3 + b] * Z[t3 + b],
                )
                F[g0 + b] = F[g0 + b] + a00 * x0 + a01 * x1 + a02 * x2 + a03 * x3
                F[g1 + b] = F[g1 + b] + a10 * x0 + a11 * x1 + a12 * x2 + a13 * x3
                F[g2 + b] = F[g2 + b] + a20 * x0 + a21 * x1 + a22 * x2 + a23 * x3
                F[g3 + b] = F[g3 + b] + a30 * x0 + a31 * x1 + a32 * x2 + a33 * x3
                F[g4 + b] = F[g4 + b] + a40 * x0 + a41 * x1 + a42 * x2 + a43 * x3
    for o in range(R5, R):
        g0 = _U((f0 + o + 0) * T)
        for b in range(Wu):
            F[g0 + b] = 0.0
        for j in range(j0, j1, CB):
            c = (o + 0) * J + j
            a00, a01, a02, a03 = C[c], C[c + 1], C[c + 2], C[c + 3]
            p0, p1, p2, p3 = _U(pi[j] * T), _U(pi[j + 1] * T), _U(pi[j + 2] * T), _U(pi[j + 3] * T)
            t0, t1, t2, t3 = _U(ti[j] * T), _U(ti[j + 1] * T), _U(ti[j + 2] * T), _U(ti[j + 3] * T)
            for b in range(Wu):
                x0, x1, x2, x3 = (
                    P[p0 + b] * Z[t0 + b],
                    P[p1 + b] * Z[t1 + b],
                    P[p2 + b] * Z[t2 + b],
                    P[p3 + b] * Z[t3 + b],
                )
                F[g0 + b] = F[g0 + b] + a00 * x0 + a01 * x1 + a02 * x2 + a03 * x3


@numba.njit(cache=True, fastmath=_FM, nogil=True, error_model="numpy", _nrt=False)
def deriv(z, G0, GH, GHU, KL, CL, S2, C, pi, ti, lj, P, F, f, force, W):  # noqa: ANN001
    """``f = f(z)`` (2n, TILE) and the modal forces ``force`` (n, TILE) for the samples
    0..W-1: ``z`` the state (q then v; C-contiguous), ``G0`` the wake part of the load,
    ``GH``, ``GHU`` ``g h`` and ``g h / U``, ``KL``, ``CL``, ``S2`` the per-sample
    structural factors, ``C``, ``pi``, ``ti``, ``lj`` from :func:`plan`, ``P``, ``F`` from
    :func:`scratch`."""
    T = TILE
    n = KL.shape[0]
    J = pi.shape[0]
    Wu = _U(W)
    Z = z.reshape(z.shape[0] * z.shape[1])
    k = 0
    for r in range(n):
        rr = _U(r * T)
        for s in range(r, n):
            rs = _U(s * T)
            rp = _U(k * T)
            for b in range(Wu):
                P[rp + b] = Z[rr + b] * Z[rs + b]
            k += 1
    r1 = _U(k * T)
    r2 = _U((k + 1) * T)
    for b in range(Wu):
        P[r1 + b] = GH[b]
        P[r2 + b] = GHU[b]
    fused_gemm(C, n, J, 0, lj, P, Z, pi, ti, F, 0, W)
    fused_gemm(C, n, J, lj, J, P, Z, pi, ti, F, n, W)
    for o in range(n):
        rl = _U(o * T)
        rc = _U((n + o) * T)
        for b in range(Wu):
            g = G0[o, b] + F[rl + b]
            force[o, b] = g
            f[n + o, b] = g - CL[o, b] * z[n + o, b] - KL[o, b] * z[o, b] - S2[b] * F[rc + b]
            f[o, b] = z[n + o, b]
