"""The end of step over the lanes (kernel_common.end_of_tile_lanes) against end_of_tile."""

from __future__ import annotations

import numba
import numpy as np
from uq_deltawing.kernel_common import (
    END_ROWS,
    TILE,
    Coupling,
    Samples,
    Window,
    end_of_tile,
    end_of_tile_lanes,
    window_in,
    window_out,
)
from uq_deltawing.loop_kernel import LOOP_FASTMATH

_J = dict(fastmath=LOOP_FASTMATH, error_model="numpy", _nrt=False)


@numba.njit(**_J)
def _scalar(zs, lo, nl, smp, cpl, win, div):  # noqa: ANN001
    for k in range(zs.shape[0]):
        end_of_tile(k, lo, nl, zs[k], smp, cpl, win, div)


@numba.njit(**_J)
def _lanes(zs, lo, nl, smp, cpl, win, div, NS, E):  # noqa: ANN001
    window_in(lo, nl + (nl & 1), E, smp, win)
    nmin = smp.n_steps[lo]
    for c in range(nl):
        nmin = min(nmin, smp.n_steps[lo + c])
    for k in range(zs.shape[0]):
        for c in range(nl):  # as the loop: live samples take substeps
            b = lo + c
            NS[c] = 0 if (win.failed[b] or smp.n_steps[b] <= k) else smp.nsub[b]
        end_of_tile_lanes(k, lo, nl, nmin, zs[k], NS, E, smp, cpl, win, div)
    window_out(lo, nl, E, win)


def _setup(n: int, b: int, steps: int, record: bool, seed: int):  # noqa: ANN202
    rng = np.random.default_rng(seed)
    f = rng.standard_normal
    n_steps = np.sort(rng.integers(steps // 2, steps + 1, b))[::-1].copy()
    smp = Samples(
        n_steps=n_steps, nsub=np.ones(b, np.int64), dt=rng.uniform(1e-3, 2e-3, b),
        hs=np.full(b, 1e-3), h=f(b), hU=f(b), g=f(b), gh=f(b), ghU=f(b), kl=f((n, b)),
        cl=f((n, b)), s2=f(b), fscale=f(b),
    )  # fmt: skip
    cpl = Coupling(
        Bn=f((2, 2)), Cy=f((2, 2)), Cu=f((2, 2)), D=f((n, 1 + 2 * n)), alpha=0.01,
        tri=np.zeros((1, 3), np.int64), coef=f((1, n)), tip_shape=f(n), tol=1e-6,
        max_sub=10, limit=2.5, t_start=0.01, record=record, saturate=False, sat_tol=0.01,
        sat_floor=0.0, sat_cycles=3,
    )  # fmt: skip
    z = np.zeros
    win = Window(
        z(b), z(b), z(b), z(b), z(b), z(b, np.int64), f(b), z(b, bool), z(b), z((b, 2 * n)),
        np.full((steps + 1, b, n), np.nan), np.full((steps + 1, b), np.nan), z(b), z(b),
        z(b), z(b, np.int64), z((b, 4)), z((b, 4)), z((b, 4)), z((b, 4)), z(b, bool), z(b),
        z(b), z(b), z(b), z(b, np.int64),
    )  # fmt: skip
    # oscillating states, growing so that part of the samples pass the limit
    t = np.arange(steps)[:, None, None] * 0.3
    grow = np.exp(rng.uniform(0.0, 0.03, b) * np.arange(steps)[:, None])[:, None, :]
    zs = np.ascontiguousarray(
        np.concatenate([np.sin(t + f((1, n, b))), np.cos(t + f((1, n, b)))], axis=1) * grow
    )
    zs[steps // 3, :, 5] = np.nan  # a non-finite state fails too
    return zs, smp, cpl, win


def test_lanes_give_the_bits_of_end_of_tile() -> None:
    """Every window statistic, failure, final state and recorded step the same bits, for
    a tile with diverging, ending and padded samples, recording on and off."""
    n, steps = 3, 120
    for record in (False, True):
        for nl in (TILE, 37):
            ref = _setup(n, TILE, steps, record, seed=nl)
            got = _setup(n, TILE, steps, record, seed=nl)
            div = np.zeros(TILE, np.bool_)
            _scalar(ref[0][:, :, :nl].copy(), 0, nl, *ref[1:], div)
            NS = np.zeros(TILE, np.int64)
            E = np.zeros(len(END_ROWS) * TILE)
            _lanes(got[0][:, :, :nl].copy(), 0, nl, *got[1:], div.copy(), NS, E)
            w_ref, w_got = ref[3], got[3]
            assert 0 < np.count_nonzero(w_ref.failed) < nl  # some diverged, some did not
            assert np.count_nonzero(w_ref.n_max) > 0
            for name in ("sum2", "count", "peak", "first_max", "last_max", "n_max", "prev_v",
                         "failed", "fail_t", "z_end", "q_hist", "tip_hist"):  # fmt: skip
                a, b = getattr(w_ref, name), getattr(w_got, name)
                assert np.array_equal(a, b, equal_nan=True), name
