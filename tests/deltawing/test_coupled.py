"""Time march of the coupled model on self-contained systems with known answers.

The toy aerodynamics here is a small linear discrete-time recursion with the same
``initial_state`` / ``output`` / ``advance`` / ``dense`` methods as the vortex lattice's
``AeroRecursion`` (the march uses its dense form); it is a test fixture, not a model.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import special
from uq_deltawing import coupled, hamming
from uq_deltawing.coupled import NullAero, Structure, march

from uqcore.errors import UQInputError


class LinearRecursion:
    """``x_{k+1} = A x + B u``, ``y = C x + D u`` on batches (state (b, p))."""

    def __init__(self, A, B, C, D):
        self.A, self.B, self.C, self.D = (np.asarray(a, float) for a in (A, B, C, D))

    def initial_state(self, batch):
        return np.zeros((batch, self.A.shape[0]))

    def output(self, state, u):
        return state @ self.C.T + u @ self.D.T

    def advance(self, state, u):
        return state @ self.A.T + u @ self.B.T

    def dense(self):
        return self.A, self.B, self.C, self.D


def toy_system(cubic_scale: float = 1.0):
    """Two modes with a skew aerodynamic stiffness coupling (coalescence flutter),
    velocity damping and a lag state; a fully symmetric cubic stiffness."""
    omega = np.array([2 * np.pi * 3.0, 2 * np.pi * 9.0])
    K = np.zeros((2, 2, 2, 2))
    K[0, 0, 0, 0] = 400.0
    K[1, 1, 1, 1] = 3000.0
    for idx in [(0, 0, 1, 1), (0, 1, 0, 1), (0, 1, 1, 0), (1, 0, 0, 1), (1, 0, 1, 0), (1, 1, 0, 0)]:
        K[idx] = 600.0
    K *= cubic_scale
    # inputs [alpha, h q0, h q1, (h/U) q0', (h/U) q1']
    D = np.array([[0.02, 0.0, 0.6, -0.3, 0.0], [0.0, -0.6, 0.0, 0.0, -0.3]])
    A = np.diag([0.8, 0.5])
    B = np.array([[0.0, 0.1, 0.0, 0.0, 0.0], [0.0, 0.0, 0.1, 0.0, 0.0]])
    C = np.array([[0.0, 0.3], [-0.3, 0.0]])
    struct = Structure(omega=omega, cubic=K, damping_ratio=0.01, tip_shape=np.array([1.5, -0.7]))
    return struct, LinearRecursion(A, B, C, D)


def toy_factor(U, h):
    return 2.0e-3 * np.asarray(U) ** 2 / np.asarray(h) ** 2


def run_toy(U, h=0.0016, s=1.0, sim_time=1.0, **kw):
    struct, aero = toy_system(kw.pop("cubic_scale", 1.0))
    U = np.atleast_1d(np.asarray(U, float))
    b = U.shape[0]
    h = np.broadcast_to(np.asarray(h, float), (b,))
    s = np.broadcast_to(np.asarray(s, float), (b,))
    q0 = np.zeros((b, 2))
    q0[:, 0] = kw.pop("q00", 0.05)
    return march(
        struct,
        aero,
        scale=s,
        thickness=h,
        velocity=U,
        force_factor=toy_factor(U, h),
        step_length=0.01,
        sim_time=sim_time,
        q0=q0,
        **kw,
    )


# -- the integrator ----------------------------------------------------------------------
def test_hamming_fourth_order_on_harmonic_oscillator():
    w = 2 * np.pi

    def f(z):
        return np.stack([z[1], -(w**2) * z[0]])

    errs = []
    for n in (200, 400, 800):
        h = 2.0 / n
        traj = hamming.integrate(f, np.array([1.0, 0.0]), h, n)
        errs.append(abs(traj[-1, 0] - np.cos(w * 2.0)))
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(rates > 3.7), rates


def test_duffing_period_matches_elliptic_integral():
    """Undamped Duffing q'' + w^2 q + k q^3 = 0 from rest at amplitude a: exact period
    4 K(m) / sqrt(w^2 + k a^2) with m = k a^2 / (2 (w^2 + k a^2))."""
    w, kc, a = 2 * np.pi * 5.0, 4.0e4, 2.0
    struct = Structure(np.array([w]), np.full((1, 1, 1, 1), kc), 0.0, np.array([1.0]))
    res = march(
        struct,
        NullAero(1, 3),
        scale=[1.0],
        thickness=[1e-3],
        velocity=[10.0],
        force_factor=[0.0],
        step_length=10.0 * 2e-4,
        sim_time=2.0,
        rms_fraction=1.0,
        q0=np.array([[a]]),
    )
    m = kc * a**2 / (2 * (w**2 + kc * a**2))
    period = 4 * special.ellipk(m) / np.sqrt(w**2 + kc * a**2)
    assert res.lco_frequency_hz[0] == pytest.approx(1 / period, rel=2e-4)
    assert res.peak_tip[0] == pytest.approx(a, rel=1e-6)
    assert period < 2 * np.pi / w  # hardening: faster than linear


def test_energy_drift_exact_state_fourth_order():
    struct, _ = toy_system()
    struct = Structure(struct.omega, struct.cubic, 0.0, struct.tip_shape)
    s = 1.3
    drifts = []
    for step in (4e-3, 2e-3, 1e-3):
        z = _final_state(struct, s, step)
        q, qd = z[:2], z[2:]
        energy = 0.5 * qd @ qd + 0.5 * ((struct.omega * s * q) ** 2).sum()
        energy += 0.25 * s**2 * np.einsum("orst,o,r,s,t->", struct.cubic, q, q, q, q)
        q0 = np.array([1.0, 0.5])
        e0 = 0.5 * ((struct.omega * s * q0) ** 2).sum()
        e0 += 0.25 * s**2 * np.einsum("orst,o,r,s,t->", struct.cubic, q0, q0, q0, q0)
        drifts.append(abs(energy - e0) / e0)
    rates = np.log2(np.array(drifts[:-1]) / np.array(drifts[1:]))
    print(drifts, rates)
    assert drifts[-1] < 1e-4
    assert np.all(rates > 3.5), (drifts, rates)


def test_pmecme_state_converges_at_fourth_order():
    """0 corrector passes (Hamming's classical PMECME): the final state's change per
    halving of the step shrinks about 2^4 times (measured 4.46, 4.42; at 4e-3, outside
    its asymptotic range, the change is 2.3 times the iterated corrector's)."""
    struct, _ = toy_system()
    struct = Structure(struct.omega, struct.cubic, 0.0, struct.tip_shape)
    z = [_final_state(struct, 1.3, step, max_subiterations=0)
         for step in (2e-3, 1e-3, 5e-4, 2.5e-4)]  # fmt: skip
    it = [_final_state(struct, 1.3, step) for step in (1e-3, 5e-4)]
    diffs = np.array([np.abs(a - b).max() for a, b in zip(z[:-1], z[1:], strict=True)])
    rates = np.log2(diffs[:-1] / diffs[1:])
    assert np.all(rates > 3.7), (diffs, rates)
    assert 0 < np.abs(z[1] - it[0]).max() < 10 * diffs[1]  # a different scheme, same order


def _final_state(struct, s, step, **kw):
    """Final (q, q') of the aero-off march, recovered from the recorded history."""
    res = march(
        struct,
        NullAero(2, 5),
        scale=[s],
        thickness=[1e-3],
        velocity=[1.0],
        force_factor=[0.0],
        step_length=step,
        sim_time=1.0,
        q0=np.array([[1.0, 0.5]]),
        record=True,
        **kw,
    )
    return res.final_state[0]


# -- batching ----------------------------------------------------------------------------
def test_batch_equals_single_runs():
    rng = np.random.default_rng(1)
    nb = 100
    U = rng.uniform(20.0, 34.0, nb)
    h = rng.normal(0.0016, 0.00008, nb)
    s = rng.normal(1.0, 0.05, nb)
    batch = run_toy(U, h, s, sim_time=0.6)
    assert not batch.failures
    for i in range(0, nb, 7):  # 15 of the 100 keep the default run fast
        one = run_toy(U[i : i + 1], h[i : i + 1], s[i : i + 1], sim_time=0.6)
        np.testing.assert_allclose(one.rms_tip, batch.rms_tip[i], rtol=1e-10)
        np.testing.assert_allclose(one.peak_tip, batch.peak_tip[i], rtol=1e-10)
        np.testing.assert_allclose(one.lco_frequency_hz, batch.lco_frequency_hz[i], rtol=1e-10)


@pytest.mark.slow
def test_batch_equals_all_single_runs():
    rng = np.random.default_rng(2)
    nb = 100
    U = rng.uniform(20.0, 34.0, nb)
    h = rng.normal(0.0016, 0.00008, nb)
    batch = run_toy(U, h, sim_time=1.0)
    singles = [run_toy(U[i : i + 1], h[i : i + 1], sim_time=1.0).rms_tip[0] for i in range(nb)]
    np.testing.assert_allclose(singles, batch.rms_tip, rtol=1e-10)


def test_divergence_guard_fails_only_the_blown_up_samples():
    U = np.array([10.0, 60.0, 15.0, 80.0])
    res = run_toy(U, cubic_scale=0.0, sim_time=1.0)
    assert set(res.failures) == {1, 3}
    assert all("diverged" in r for r in res.failures.values())
    assert np.isnan(res.rms_tip[[1, 3]]).all()
    ok = run_toy(U[[0, 2]], cubic_scale=0.0, sim_time=1.0)
    np.testing.assert_allclose(res.rms_tip[[0, 2]], ok.rms_tip, rtol=1e-12)


def test_cubic_stiffness_bounds_the_flutter_into_a_limit_cycle():
    res = run_toy([60.0], sim_time=3.0)
    assert not res.failures
    assert 0.1 < res.rms_tip[0] < 100.0
    assert res.lco_frequency_hz[0] > 0


def test_subiteration_converges_and_tolerance_matters():
    tight = run_toy([30.0], subiteration_tol=1e-12, max_subiterations=50)
    loose = run_toy([30.0], subiteration_tol=1e-2, max_subiterations=50)
    assert tight.max_subiterations_used > loose.max_subiterations_used
    assert tight.max_subiterations_used < 50
    np.testing.assert_allclose(loose.rms_tip, tight.rms_tip, rtol=1e-3)


def test_cubic_force_matches_einsum():
    rng = np.random.default_rng(0)
    K = rng.normal(size=(3, 3, 3, 3))
    q = rng.normal(size=(5, 3))
    ref = np.einsum("orst,br,bs,bt->bo", K, q, q, q)
    flat = K.reshape(3, 27).T
    np.testing.assert_allclose(coupled.cubic_force(flat, q), ref, rtol=1e-12)


def test_chunking_does_not_change_results():
    rng = np.random.default_rng(4)
    U = rng.uniform(20.0, 40.0, 23)
    whole = run_toy(U, sim_time=0.3, record=True)
    chunked = run_toy(U, sim_time=0.3, record=True, chunk_size=5)
    np.testing.assert_array_equal(whole.rms_tip, chunked.rms_tip)
    np.testing.assert_array_equal(whole.final_state, chunked.final_state)
    np.testing.assert_array_equal(whole.tip_history, chunked.tip_history)


def test_structural_substeps_keep_large_aero_steps_stable():
    """omega dt = 1.1 is beyond Hamming's stability limit (about 0.75): without substeps
    the march blows up, with the default substeps it follows the exact solution."""
    w = 10.0
    struct = Structure(np.array([w]), np.zeros((1, 1, 1, 1)), 0.0, np.array([1.0]))
    kw = dict(
        scale=[1.0], thickness=[1e-3], velocity=[1.0], force_factor=[0.0],
        step_length=0.11, sim_time=10.0, q0=np.array([[1.0]]), record=True,
    )  # fmt: skip
    bare = march(struct, NullAero(1, 3), omega_dt_max=np.inf, **kw)
    assert 0 in bare.failures
    sub = march(struct, NullAero(1, 3), **kw)
    assert not sub.failures and sub.substeps[0] == 3
    t = np.arange(sub.tip_history.shape[0]) * 0.11
    np.testing.assert_allclose(sub.tip_history[:, 0], np.cos(w * t), atol=3e-2)
    # the toy aeroelastic system: substeps agree with a much finer structural step
    coarse = run_toy([0.5], sim_time=2.0)
    fine = run_toy([0.5], sim_time=2.0, omega_dt_max=0.05)
    assert coarse.substeps[0] == 3 and fine.substeps[0] > 20
    np.testing.assert_allclose(coarse.rms_tip, fine.rms_tip, rtol=2e-3)


def test_threads_do_not_change_results():
    rng = np.random.default_rng(5)
    U = rng.uniform(20.0, 40.0, 23)
    one = run_toy(U, sim_time=0.3, chunk_size=4)
    two = run_toy(U, sim_time=0.3, chunk_size=4, threads=2)
    np.testing.assert_array_equal(one.rms_tip, two.rms_tip)
    np.testing.assert_array_equal(one.final_state, two.final_state)


# -- the SIMD kernel and its scalar reference --------------------------------------------------
@pytest.mark.parametrize("loop", coupled.LOOPS)
def test_simd_kernel_matches_scalar_kernel(loop):
    """Mixed substep counts (U from 0.3 to 40: 1 to 3 substeps), RK4 starters at different
    structural steps within one tile, more samples than a tile, and diverging samples:
    the vectorized kernel reproduces the per-sample scalar loop to round-off, in the
    compiled time loop and in the Python one (the toy's aerodynamics: a dense (A, B, C, D)
    recursion)."""
    rng = np.random.default_rng(7)
    U = np.concatenate([rng.uniform(0.3, 40.0, 90), [60.0, 80.0]])
    h = rng.normal(0.0016, 0.00008, U.size)
    kw = dict(sim_time=1.0, record=True, cubic_scale=0.0)
    soa = run_toy(U, h, kernel="simd", loop=loop, **kw)
    ref = run_toy(U, h, kernel="scalar", **kw)
    assert len(set(soa.substeps)) >= 3
    assert soa.failures.keys() == ref.failures.keys() and soa.failures
    assert soa.max_subiterations_used == ref.max_subiterations_used
    np.testing.assert_array_equal(soa.substeps, ref.substeps)
    np.testing.assert_allclose(soa.rms_tip, ref.rms_tip, rtol=1e-10)
    np.testing.assert_allclose(soa.lco_frequency_hz, ref.lco_frequency_hz, rtol=1e-10)
    np.testing.assert_allclose(soa.tip_history, ref.tip_history, rtol=1e-9, atol=1e-12)


def test_repeated_runs_are_bit_identical():
    """The study store's resume relies on a batch giving the same bits every time, for
    any chunking and thread count."""
    rng = np.random.default_rng(8)
    U = rng.uniform(5.0, 40.0, 150)
    h = rng.normal(0.0016, 0.00008, U.size)
    first = run_toy(U, h, sim_time=0.4)
    for kw in (dict(), dict(chunk_size=40, threads=2)):
        again = run_toy(U, h, sim_time=0.4, **kw)
        np.testing.assert_array_equal(again.rms_tip, first.rms_tip)
        np.testing.assert_array_equal(again.peak_tip, first.peak_tip)
        np.testing.assert_array_equal(again.final_state, first.final_state)


def test_compiled_loop_dense_aero_sample_alone_equals_batch():
    """The compiled loop with a dense (A, B, C, D) recursion: each sample alone (one lane
    and a dummy partner in the product's pairs) gives the bits it gets in a batch of 101
    (vector bodies, scalar remainders, two tiles), diverging samples included, and in
    chunks of 9 on two threads."""
    rng = np.random.default_rng(11)
    U = np.concatenate([rng.uniform(0.3, 40.0, 99), [60.0, 80.0]])
    h = rng.normal(0.0016, 0.00008, U.size)
    kw = dict(sim_time=1.0, record=True, loop="compiled", cubic_scale=0.0)
    batch = run_toy(U, h, **kw)
    assert batch.failures and batch.corrector_passes.min() > 0
    for i in (0, 1, 63, 64, 77, 99, 100):
        one = run_toy(U[i : i + 1], h[i : i + 1], **kw)
        steps = one.tip_history.shape[0]
        np.testing.assert_array_equal(one.tip_history[:, 0], batch.tip_history[:steps, i])
        np.testing.assert_array_equal(one.q_history[:, 0], batch.q_history[:steps, i])
        assert (i in batch.failures) == bool(one.failures)
    again = run_toy(U, h, chunk_size=9, threads=2, **kw)
    np.testing.assert_array_equal(again.tip_history, batch.tip_history)
    np.testing.assert_array_equal(again.corrector_passes, batch.corrector_passes)


def test_unknown_loop_is_an_input_error():
    with pytest.raises(UQInputError, match="loop"):
        run_toy([30.0], loop="gpu")


def test_unknown_kernel_is_an_input_error():
    with pytest.raises(UQInputError, match="kernel"):
        run_toy([30.0], kernel="gpu")
