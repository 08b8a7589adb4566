"""The structural substep generated for the mode count (``loop_kernel.VERSION = 2``)."""

from __future__ import annotations

import itertools

import numba
import numpy as np
import pytest
from uq_deltawing import loop_kernel
from uq_deltawing import struct_kernel as sk
from uq_deltawing.kernel_common import TILE
from uq_deltawing.model import DeltaWingModel


@numba.njit(fastmath=loop_kernel.LOOP_FASTMATH, error_model="numpy", _nrt=False)
def _deriv(S, K, W, dims):
    sk.deriv(S, K, W, dims)


@pytest.mark.parametrize("n", [2, 3])
def test_generated_derivative_matches_numpy(n):
    """``fk = f(zs)``, ``force`` against the formulas evaluated by numpy, on W < TILE
    samples (a remainder lane included); the lanes past W are left alone."""
    rng = np.random.default_rng(n)
    lay = sk.layout(n)
    S = rng.standard_normal(lay["rows"] * TILE)
    rows = S.reshape(lay["rows"], TILE)
    before = S.copy()
    Dq, Dv = rng.standard_normal((n, n)), rng.standard_normal((n, n))
    K4 = rng.standard_normal((n, n, n, n))
    tri = list(itertools.combinations_with_replacement(range(n), 3))
    coef = np.array([[K4[o][t] for o in range(n)] for t in tri])  # any (n_mono, n)
    W = 37
    _deriv(S, sk.constants(Dq, Dv, coef), W, (0.0,) * n)

    def block(name, m):
        return rows[lay[name] : lay[name] + m, :W]

    z = block("zs", 2 * n)
    q, v = z[:n], z[n:]
    gh, ghu, s2 = (rows[lay[k], :W] for k in ("GH", "GHU", "S2"))
    g = block("G0", n) + gh * (Dq @ q) + ghu * (Dv @ v)
    mono = np.array([q[r] * q[s] * q[t] for r, s, t in tri])
    acc = g - block("CL", n) * v - block("KL", n) * q - s2 * (coef.T @ mono)
    np.testing.assert_allclose(block("force", n), g, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(block("fk", 2 * n), np.vstack([v, acc]), rtol=1e-12, atol=1e-12)
    untouched = np.ones_like(rows, dtype=bool)
    untouched[lay["force"] : lay["force"] + n, :W] = False
    untouched[lay["fk"] : lay["fk"] + 2 * n, :W] = False
    assert np.array_equal(rows[untouched], before.reshape(rows.shape)[untouched])


def test_kernel_versions_agree_to_round_off(monkeypatch):
    """Version 2 (generated substep) against version 1 (run-time loops) on the paper's
    model: the same scheme, so the same results up to the reordered sums; and the same
    corrector passes."""
    model = DeltaWingModel(sim_time=0.15, rms_fraction=0.5)
    rng = np.random.default_rng(7)
    inputs = model.prepare_inputs(
        {"thickness": rng.normal(0.0016, 8e-5, 12), "velocity": rng.uniform(20.0, 32.0, 12)}
    )
    out = {}
    for ver in (1, 2):
        monkeypatch.setattr(loop_kernel, "VERSION", ver)
        out[ver] = model.march(inputs)
    a, b = out[1], out[2]
    assert not np.array_equal(a.final_state, b.final_state)  # two kernels really ran
    scale = np.abs(a.final_state).max()
    assert np.abs(a.final_state - b.final_state).max() <= 1e-10 * scale
    np.testing.assert_allclose(b.rms_tip, a.rms_tip, rtol=1e-10)
    assert np.abs(b.corrector_passes - a.corrector_passes).sum() <= 2
