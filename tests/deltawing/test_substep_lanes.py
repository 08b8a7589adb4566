"""The lane flags of a substep: kernel_common.substep_lanes_done against substep_lanes."""

from __future__ import annotations

import numba
import numpy as np
from uq_deltawing.kernel_common import TILE, substep_lanes, substep_lanes_done


@numba.njit
def _both(k, sub, NS, W, F1, F2):  # noqa: ANN001
    a = substep_lanes(k, sub, NS, W, F1[0], F1[1], F1[2])
    b = substep_lanes_done(k, sub, NS, W, F2[0], F2[1], F2[2], F2[3])
    return a[0], a[1], b[0], b[1]


def test_flags_and_counts_match() -> None:
    """Every step and substep of lanes with 0-4 substeps (0: failed or past the last
    step), every width: the same act, ham and first, the same RK4 and Hamming counts,
    done exactly on the lanes that are not Hamming lanes, and lanes past W untouched."""
    rng = np.random.default_rng(3)
    n_ham_total = n_rk_total = 0
    for W in (1, 2, 7, TILE):
        NS = rng.integers(0, 5, TILE)
        for k in range(5):
            for sub in range(5):
                F1 = rng.integers(0, 2, (4, TILE)).astype(np.bool_)
                F2 = F1.copy()
                r1, h1, r2, h2 = _both(k, sub, NS, W, F1, F2)
                assert (r1, h1) == (r2, h2)
                np.testing.assert_array_equal(F2[:3], F1[:3])
                np.testing.assert_array_equal(F2[3, :W], ~F1[1, :W])
                np.testing.assert_array_equal(F2[3, W:], F1[3, W:])
                assert h2 == int(F2[1, :W].sum())
                assert r2 == int((F2[0, :W] & ~F2[1, :W]).sum())
                n_ham_total += h2
                n_rk_total += r2
    assert n_ham_total > 0 and n_rk_total > 0  # both kinds of lane were seen
