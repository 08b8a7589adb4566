"""The many-mode structural derivative as one small dense product
(:mod:`uq_deltawing.cubic_kernel`, version 2 above ``struct_kernel.MAX_MODES`` modes),
and the guard that keeps the compiled loops' disk cache in step with every module
compiled into them."""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from uq_deltawing import coupled, hamming, kernel_common, loop_kernel
from uq_deltawing import cubic_kernel as ck
from uq_deltawing import struct_kernel as sk
from uq_deltawing.kernel_common import TILE
from uq_deltawing.model import DeltaWingModel


@pytest.mark.parametrize("n", [5, 6])
def test_blocked_derivative_matches_numpy(n):
    """``f(z)`` and the modal forces against numpy on W < TILE samples (an odd W, and an
    odd row count for n = 6: the remainder rows of the product); lanes past W untouched."""
    rng = np.random.default_rng(n)
    T, W = TILE, 37
    z, G0, KL, CL = (rng.standard_normal(s) for s in ((2 * n, T), (n, T), (n, T), (n, T)))
    GH, GHU, S2 = rng.standard_normal(T), rng.standard_normal(T), rng.standard_normal(T)
    Dq, Dv = rng.standard_normal((n, n)), rng.standard_normal((n, n))
    tri = np.array(list(itertools.combinations_with_replacement(range(n), 3)))
    coef = rng.standard_normal((len(tri), n))
    C, pi, ti, lj = ck.plan(Dq, Dv, tri, coef)
    P, F = ck.scratch(n)
    f, force = np.full((2 * n, T), 7.0), np.full((n, T), 7.0)
    ck.deriv(z, G0, GH, GHU, KL, CL, S2, C, pi, ti, lj, P, F, f, force, W)
    q, v = z[:n, :W], z[n:, :W]
    g = G0[:, :W] + GH[:W] * (Dq @ q) + GHU[:W] * (Dv @ v)
    mono = np.array([q[r] * q[s] * q[t] for r, s, t in tri])
    acc = g - CL[:, :W] * v - KL[:, :W] * q - S2[:W] * (coef.T @ mono)
    np.testing.assert_allclose(force[:, :W], g, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(f[:, :W], np.vstack([v, acc]), rtol=1e-12, atol=1e-12)
    assert (f[:, W:] == 7.0).all() and (force[:, W:] == 7.0).all()
    assert ck.deriv_flops(10, padding=False) == 5155  # the count the benchmark reports


def test_plan_rejects_monomials_in_another_order():
    tri = np.array(list(itertools.combinations_with_replacement(range(5), 3)))[::-1]
    with pytest.raises(ValueError, match="compact_cubic"):
        ck.plan(np.eye(5), np.eye(5), tri, np.zeros((len(tri), 5)))


@pytest.fixture(scope="module")
def five_modes():
    """Above struct_kernel.MAX_MODES: version 2 takes the blocked derivative."""
    assert 5 > sk.MAX_MODES
    return DeltaWingModel(n_out_of_plane=5, sim_time=0.1, rms_fraction=0.5)


@pytest.mark.parametrize("aero", ["exact", "rom"])
def test_blocked_path_agrees_with_version_1(five_modes, aero, monkeypatch):
    """Version 2 above MAX_MODES against version 1 (run-time loops): the same scheme,
    so the same results to round-off, and the same corrector passes; with the reduced
    aerodynamics the product is one padded run (product1)."""
    if aero == "rom":
        five_modes = DeltaWingModel(n_out_of_plane=5, sim_time=0.1, rms_fraction=0.5,
                                    aero="rom", rom_states=16)  # fmt: skip
    rng = np.random.default_rng(11)
    inputs = five_modes.prepare_inputs(
        {"thickness": rng.normal(0.0016, 8e-5, 9), "velocity": rng.uniform(20.0, 32.0, 9)}
    )
    out = {}
    for ver in (1, 2):
        monkeypatch.setattr(loop_kernel, "VERSION", ver)
        out[ver] = five_modes.march(inputs)
    a, b = out[1], out[2]
    assert not np.array_equal(a.final_state, b.final_state)  # two derivatives really ran
    scale = np.abs(a.final_state).max()
    assert np.abs(a.final_state - b.final_state).max() <= 1e-10 * scale
    np.testing.assert_allclose(b.rms_tip, a.rms_tip, rtol=1e-10)
    assert np.abs(b.corrector_passes - a.corrector_passes).sum() <= 2


def test_blocked_path_does_not_depend_on_the_batch(five_modes, monkeypatch):
    """A sample alone, in a batch of 7, in one of 70 (two tiles) and in chunks of 9 on
    two threads (each chunk its own scratch arrays): the same bits."""
    rng = np.random.default_rng(12)
    n = 70
    inputs = five_modes.prepare_inputs(
        {"thickness": rng.normal(0.0016, 8e-5, n), "velocity": rng.uniform(15.0, 35.0, n)}
    )
    whole = five_modes.march(inputs)
    for size in (1, 7):
        for lo in range(0, n, 23 if size == 1 else size):  # every 23rd alone: time
            part = five_modes.march({k: v[lo : lo + size] for k, v in inputs.items()})
            hi = lo + len(part.rms_tip)
            assert np.array_equal(part.final_state, whole.final_state[lo:hi]), (size, lo)
            assert np.array_equal(part.rms_tip, whole.rms_tip[lo:hi], equal_nan=True)
    monkeypatch.setenv("UQCORE_DELTAWING_THREADS", "2")
    march = coupled.march
    monkeypatch.setattr(coupled, "march", lambda *a, **kw: march(*a, **{**kw, "chunk_size": 9}))
    threaded = five_modes.march(inputs)
    assert np.array_equal(threaded.final_state, whole.final_state)
    assert np.array_equal(threaded.rms_tip, whole.rms_tip, equal_nan=True)


def test_scratch_rows_start_on_a_cache_line():
    """The derivative's scratch arrays start on a 64-byte line (so do their rows, TILE
    doubles each), and are zero."""
    for n in (5, 10):
        for a in ck.scratch(n):
            assert a.ctypes.data % ck.ALIGN == 0 and not a.any()
    assert ck.scratch(10)[0].size == (55 + 2) * TILE and ck.scratch(10)[1].size == 20 * TILE
    for k in (1, 7, 640):
        a = ck.aligned_zeros(k)
        assert a.shape == (k,) and a.ctypes.data % ck.ALIGN == 0 and not a.any()


#: 5 x 5 rings, dt twice the paper's, no corrector pass: 3 substeps at 12 m/s, 2 at
#: 20, 1 at 40 (as tests/deltawing/test_pmecme.py); more steps the faster the flow.
_COARSE5 = dict(n_out_of_plane=5, n_chordwise=5, n_spanwise=5, sim_time=0.3,
                initial_disturbance=0.5, max_subiterations=0)  # fmt: skip


@pytest.mark.parametrize("velocity", [[20.0] * 6, [40.0, 20.0, 12.0, 40.0, 20.0, 12.0, 25.0]])
def test_blocked_loop_buffers_and_live_lanes(velocity):
    """The run-time loop above MAX_MODES rotates its history buffers when every live
    sample of a tile takes the substep (one speed: the same substeps) and shifts them
    masked when not (three speeds: 3, 2 and 1 substeps), and drops the lanes past the
    last live one (the slower samples end first): the scalar kernel's results to
    round-off, and each sample alone gives the bits it has in the batch."""
    rng = np.random.default_rng(len(velocity))
    n = len(velocity)
    model = DeltaWingModel(**_COARSE5)
    inputs = model.prepare_inputs(
        {"thickness": rng.normal(0.0016, 1e-5, n), "velocity": np.array(velocity)}
    )
    got = model.march(inputs)
    ref = DeltaWingModel(**_COARSE5, kernel="scalar").march(inputs)
    mixed = len(set(velocity)) > 1
    assert (len(set(got.substeps.tolist())) > 1) == mixed
    assert (len(set(got.n_steps.tolist())) > 1) == mixed
    np.testing.assert_allclose(got.rms_tip, ref.rms_tip, rtol=1e-10)
    scale = np.abs(ref.final_state).max()
    np.testing.assert_allclose(got.final_state, ref.final_state, atol=1e-12 * scale)
    for i in range(n):
        alone = model.march({k: v[i : i + 1] for k, v in inputs.items()})
        assert np.array_equal(alone.final_state[0], got.final_state[i]), i
        assert np.array_equal(alone.rms_tip[0], got.rms_tip[i]), i


def test_loop_cache_stamp_covers_every_compiled_module():
    """The loops' cache stamps carry the digest of every module compiled into them."""
    assert {m.__name__ for m in loop_kernel.CACHE_DEPS} >= {
        "uq_deltawing.loop_kernel", "uq_deltawing.struct_kernel",
        "uq_deltawing.cubic_kernel", "uq_deltawing.kernel_common", "uq_deltawing.hamming",
    }  # fmt: skip
    assert loop_kernel.CACHE_DIGEST == kernel_common.source_digest(loop_kernel.CACHE_DEPS)
    assert hamming in loop_kernel.CACHE_DEPS
    for disp in (loop_kernel._march, loop_kernel._march2, loop_kernel._march_chunk):
        stamp = disp._cache._cache_file._source_stamp
        assert stamp[1:] == (loop_kernel.CACHE_DIGEST, "guard")


_CALLER = """
import numba
import callee
from uq_deltawing.kernel_common import guard_cache

@numba.njit(cache=True)
def run():
    return callee.value()

if GUARD:
    guard_cache([run], [callee])
print(run())
"""


@pytest.mark.parametrize("guard", [True, False])
def test_cache_guard_recompiles_after_an_edit_to_a_callee(tmp_path, guard):
    """A cached function whose callee (another module) is edited: with the guard the
    second process sees the edit; without it numba loads the stale code (the reason
    for the guard: this case asserts the failure the guard prevents)."""
    (tmp_path / "caller.py").write_text(_CALLER.replace("GUARD", str(guard)))
    callee = tmp_path / "callee.py"
    body = "import numba\n\n@numba.njit(inline='always')\ndef value():\n    return {}\n"
    callee.write_text(textwrap.dedent(body.format("1.5")))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))  # fmt: skip

    def run() -> str:
        out = subprocess.run([sys.executable, "caller.py"], cwd=tmp_path, env=env,
                             capture_output=True, text=True, check=True)  # fmt: skip
        return out.stdout.strip()

    assert run() == "1.5"
    callee.write_text(textwrap.dedent(body.format("2.5")))  # same size, same second maybe
    assert run() == ("2.5" if guard else "1.5")
