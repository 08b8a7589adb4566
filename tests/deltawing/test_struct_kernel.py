"""The structural substep generated for the mode count (``loop_kernel.VERSION = 2``)."""

from __future__ import annotations

import itertools

import numba
import numpy as np
import pytest
from uq_deltawing import coupled, loop_kernel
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


def test_loop_renames_or_shifts_the_history_to_the_same_bits(monkeypatch):
    """The loop of version 2 renames the structural history when every sample of a tile
    of at least ``RENAME_LANES`` lanes takes the substep or never steps again, and
    shifts it masked when not (mixed substep counts: the slots unrotated first) or at
    fewer lanes: the scalar kernel's results to round-off, and each sample alone (two
    lanes: always shifted) gives the bits it has in the batch of 40 (renamed where it
    can), with samples that end early (fewer steps, lanes dropped) and that diverge."""
    limit = 0.12  # |q|_inf: a few of the samples (the fastest) diverge
    march = coupled.march
    monkeypatch.setattr(coupled, "march", lambda *a, **k: march(*a, **k, divergence_limit=limit))
    rng = np.random.default_rng(40)
    n = 40
    model = DeltaWingModel(sim_time=0.1, omega_dt_max=0.1, rms_fraction=0.5)
    inputs = model.prepare_inputs(
        {"thickness": rng.normal(0.0016, 8e-5, n), "velocity": rng.uniform(15.0, 40.0, n)}
    )
    got = model.march(inputs)
    assert n >= loop_kernel.RENAME_LANES
    assert len(set(got.substeps.tolist())) > 2 and len(set(got.n_steps.tolist())) > 2
    failed = np.isnan(got.rms_tip)
    assert 0 < failed.sum() < n // 2
    ref = DeltaWingModel(sim_time=0.1, omega_dt_max=0.1, rms_fraction=0.5, kernel="scalar")
    ref = ref.march(inputs)
    assert np.array_equal(np.isnan(ref.rms_tip), failed)
    np.testing.assert_allclose(got.rms_tip[~failed], ref.rms_tip[~failed], rtol=1e-10)
    scale = np.abs(ref.final_state[~failed]).max()
    np.testing.assert_allclose(got.final_state[~failed], ref.final_state[~failed],
                               atol=1e-10 * scale)  # fmt: skip
    for i in range(n):
        alone = model.march({k: v[i : i + 1] for k, v in inputs.items()})
        assert np.array_equal(alone.final_state[0], got.final_state[i], equal_nan=True), i
        assert np.array_equal(alone.rms_tip[0], got.rms_tip[i], equal_nan=True), i
