"""The one-block (reduced-order) product across the samples
(:func:`uq_deltawing.loop_kernel.product_lanes`) against the product along the history it
replaced (:func:`uq_deltawing.loop_kernel.product1`) and numpy, and its independence of
the batch."""

from __future__ import annotations

import numpy as np
import pytest
from uq_deltawing import loop_kernel as lk
from uq_deltawing.kernel_common import TILE
from uq_deltawing.model import DeltaWingModel

T = TILE


def _problem(pn: int, r: int, m: int, seed: int):  # noqa: ANN202
    """``MT`` (rows [state; load], columns [state; input]), a state and an input of a
    tile, and the packed ``MT`` with the history buffer of product_lanes."""
    rng = np.random.default_rng(seed)
    MT = rng.standard_normal((pn + r, pn + m))
    x, u = rng.standard_normal((pn, T)), rng.standard_normal((m, T))
    s0, y0, rows, nJ = lk.lane_rows(pn, r, m)
    H = np.zeros((rows, T))
    H[:m], H[s0 : s0 + pn] = u, x
    return MT, x, u, (lk.pack_lanes(MT, pn), nJ), H, (s0, y0, rows)


def _lanes(MTs, H, s0, W):  # noqa: ANN001, ANN202
    Hn = np.full_like(H, np.nan)
    lk.product_lanes(*MTs, H.ravel(), Hn.reshape(-1), s0, W)
    return Hn


@pytest.mark.parametrize("pn, r, m", [(24, 3, 7), (10, 3, 7), (13, 2, 5), (4, 1, 3)])
def test_the_product_across_samples_matches_the_product_along_the_history(pn, r, m):
    """Against product1 (the padded sums along the history) and numpy to 1e-13 of the
    largest result, for state counts that are and are not multiples of four (padding
    rows and columns); the padding rows of the state come out zero, the lanes past W and
    the input rows are not written."""
    MT, x, u, MTs, H, (s0, y0, rows) = _problem(pn, r, m, pn)
    W = 38
    Hn = _lanes(MTs, H, s0, W)
    got = np.concatenate([Hn[s0 : s0 + pn, :W], Hn[y0 : y0 + r, :W]])
    ref = MT @ np.concatenate([x, u])[:, :W]
    Jp = -(-MT.shape[1] // lk.PAD) * lk.PAD  # product1's padded run: [state, input]
    MTp = np.ascontiguousarray(np.pad(MT, ((0, 0), (0, Jp - MT.shape[1]))))
    Hs = np.zeros((T, Jp))
    Hs[:, : pn + m] = np.concatenate([x, u]).T
    old = np.empty((MT.shape[0], T))
    lk.product1(MTp, Hs, 0, W, old)
    scale = np.abs(ref).max()
    assert np.abs(got - ref).max() < 1e-13 * scale
    assert np.abs(got - old[:, :W]).max() < 1e-13 * scale
    assert not np.array_equal(got, old[:, :W])  # the sums' order did change
    assert np.all(Hn[s0 + pn : y0, :W] == 0.0) and np.all(Hn[y0 + r :, :W] == 0.0)
    assert np.isnan(Hn[s0:, W:]).all() and np.isnan(Hn[:s0]).all()


def test_a_lane_gives_the_same_bits_whatever_w_and_its_place():
    """A sample's result does not depend on the lanes run (W from 2 to 64: the vectorized
    loop or its scalar remainder) or on the other lanes' values."""
    MT, x, u, MTs, H, (s0, y0, rows) = _problem(24, 3, 7, 1)
    ref = _lanes(MTs, H, s0, T)
    for W in (2, 6, 14, 38, 64):
        assert _lanes(MTs, H, s0, W)[s0:, :W].tobytes() == ref[s0:, :W].tobytes()
    moved = H.copy()
    moved[:, 5] = H[:, 40]  # lane 40's history in lane 5, other lanes perturbed
    moved[:, 6:] *= 1.5
    got = _lanes(MTs, moved, s0, 8)
    assert got[s0:, 5].tobytes() == ref[s0:, 40].tobytes()


def test_a_rom_sample_alone_and_in_a_batch_gives_the_same_bits_with_padding():
    """The loop with the product across samples at a state count that is not a multiple
    of four (13: padded state rows), histories recorded, alone and in a tile and a half."""
    model = DeltaWingModel(
        aero="rom", rom_states=13, n_chordwise=4, n_spanwise=4, sim_time=0.08, rms_fraction=1.0,
        record_history=True,
    )  # fmt: skip
    rng = np.random.default_rng(5)
    n = 90
    batch = {"thickness": rng.normal(0.0016, 8e-5, n), "velocity": rng.uniform(20.0, 40.0, n)}
    whole = model.evaluate(batch)
    for i in (0, 41, n - 1):
        alone = model.evaluate({k: v[i : i + 1] for k, v in batch.items()})
        assert alone["rms_tip"][0].tobytes() == whole["rms_tip"][i].tobytes()
        a, w = alone["q_history"][0], whole["q_history"][i]
        assert a.tobytes() == w[: a.shape[0]].tobytes()
