"""The registered ``delta-wing`` model on a coarse lattice and short runs (fast)."""

from __future__ import annotations

import numpy as np
import pytest
from uq_deltawing import flutter
from uq_deltawing.model import DeltaWingModel

import uqcore
from uqcore.errors import UQInputError

COARSE = dict(n_chordwise=5, n_spanwise=5, sim_time=1.0, initial_disturbance=0.5)


@pytest.fixture(scope="module")
def coarse():
    return DeltaWingModel(**COARSE)


@pytest.fixture(scope="module")
def coarse_flutter(coarse):
    return flutter.flutter_point(coarse.linear, 1.0, 0.0016, n_scan=20)


def test_registered_and_options_roundtrip():
    model = uqcore.load_model("delta-wing", n_chordwise=5, n_spanwise=5)
    assert isinstance(model, DeltaWingModel)
    opts = model.get_options()
    assert opts["n_chordwise"] == 5 and opts["n_out_of_plane"] == 3 and opts["sim_time"] == 2.0
    assert DeltaWingModel(**opts).cache_key() == model.cache_key()


def test_bad_options_raise_one_line_errors():
    with pytest.raises(UQInputError, match="rms_fraction"):
        DeltaWingModel(rms_fraction=1.5)
    with pytest.raises(UQInputError, match="clamp"):
        DeltaWingModel(clamp_start=0.9, clamp_end=0.2)
    with pytest.raises(UQInputError, match="velocity"):
        DeltaWingModel(**COARSE).evaluate({"velocity": [-3.0]})


def test_aerodynamic_damping_is_positive_at_low_speed(coarse):
    """Sign of the coupling: at low speed the air damps the first mode beyond its
    structural damping (an upward plate velocity lowers the effective angle)."""
    lam, _ = flutter.eigen(coarse.linear, 1.0, 0.0016, 5.0)
    w1 = coarse.structure.omega[0]
    osc = lam[(lam.imag > 0.5 * w1) & (lam.imag < 1.5 * w1)]
    assert osc.size >= 1
    assert osc.real.max() < -coarse.damping_ratio * w1 * 1.05


def test_below_flutter_decays_above_grows_to_a_limit_cycle(coarse, coarse_flutter):
    uf = coarse_flutter.speed
    assert np.isfinite(uf)
    out = coarse.evaluate({"velocity": [0.8 * uf, 1.5 * uf]})
    assert not out.failures
    below, above = out["rms_tip"]
    assert below < 0.05 * coarse.initial_disturbance
    assert above > 0.3 * coarse.initial_disturbance
    assert out["lco_frequency_hz"][1] > 0


def test_batch_of_100_equals_100_single_runs():
    model = DeltaWingModel(n_chordwise=4, n_spanwise=4, sim_time=0.3)
    uf = flutter.flutter_point(model.linear, 1.0, 0.0016, u_min=5.0, u_max=100.0, n_scan=12).speed
    rng = np.random.default_rng(7)
    n = 100
    inputs = {
        "thickness": rng.normal(0.0016, 0.00008, n),
        "youngs_modulus": rng.normal(3.3e9, 3.3e8, n),
        "velocity": rng.uniform(0.7 * uf, 1.6 * uf, n),
    }
    batch = model.evaluate(inputs)
    assert not batch.failures
    singles = np.array(
        [
            [
                model.evaluate({k: v[i : i + 1] for k, v in inputs.items()})[o][0]
                for o in ("rms_tip", "peak_tip")
            ]
            for i in range(n)
        ]
    )
    np.testing.assert_allclose(singles[:, 0], batch["rms_tip"], rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(singles[:, 1], batch["peak_tip"], rtol=1e-9, atol=1e-14)


def test_divergence_is_a_failure_and_spares_the_rest():
    model = DeltaWingModel(n_chordwise=4, n_spanwise=4, sim_time=0.3, initial_disturbance=0.5)
    U = np.array([15.0, 190.0, 18.0])
    out = model.evaluate({"velocity": U, "thickness": [0.0016, 0.0004, 0.0016]})
    assert 1 in out.failures and "diverged" in out.failures[1]
    assert set(out.failures) == {1}
    assert np.isnan(out["rms_tip"][1])
    ok = model.evaluate({"velocity": U[[0, 2]]})
    np.testing.assert_allclose(out["rms_tip"][[0, 2]], ok["rms_tip"], rtol=1e-12)


def test_time_histories_on_request():
    model = DeltaWingModel(n_chordwise=4, n_spanwise=4, sim_time=0.1, record_history=True)
    out = model.evaluate({"velocity": [20.0, 30.0]})
    t, tip = out["time_history"], out["tip_history"]
    assert t.shape == tip.shape and t.shape[0] == 2
    assert tip[0, 0] == pytest.approx(model.initial_disturbance)
    # the faster sample needs more steps: the slower one is padded with NaN at the end
    assert np.isnan(tip[0, -1]) and np.isfinite(tip[1, -1])
    assert out["q_history"].shape[:2] == t.shape


def test_diagnostics_keys(coarse, coarse_flutter):
    d = coarse.diagnostics({"thickness": 0.0016})
    for key in (
        "natural_frequencies_hz",
        "steady_lift_slope_per_rad",
        "linear_flutter_speed",
        "flutter_frequency_hz",
        "geometry",
        "material",
    ):
        assert key in d
    assert d["linear_flutter_speed"] == pytest.approx(coarse_flutter.speed, rel=1e-3)
    assert 2.0 < d["steady_lift_slope_per_rad"] < 4.0


def test_flutter_speed_output_per_sample(coarse, coarse_flutter):
    model = DeltaWingModel(**COARSE, compute_flutter=True)
    out = model.evaluate({"velocity": [20.0, 20.0], "youngs_modulus": [3.3e9, 4.0e9]})
    assert not out.failures
    uf = out["flutter_speed"]
    assert uf[0] == pytest.approx(coarse_flutter.speed, rel=1e-3)
    assert uf[1] == pytest.approx(coarse_flutter.speed * np.sqrt(4.0 / 3.3), rel=1e-3)


@pytest.mark.parametrize("form", ["delay", "dense"])
def test_one_product_step_form_reproduces_the_vlm_recursion(form):
    """The march's step form of the aerodynamics (delay-line adapter, or the dense
    (A, B, C, D) fallback) gives the same loads as the VLM's own output/advance."""
    from uq_deltawing import aero_step

    rec = DeltaWingModel(n_chordwise=4, n_spanwise=4).aero
    rng = np.random.default_rng(11)
    b, steps = 3, 40
    u = rng.normal(size=(steps, b, rec.n_inputs))
    state = rec.initial_state(b)
    ref = []
    for k in range(steps):
        ref.append(rec.output(state, u[k]))
        state = rec.advance(state, u[k])
    sa = aero_step.step_form(rec, 1) if form == "delay" else aero_step.DenseAero(*rec.dense(), 1)
    P = np.zeros((1, sa.MT.shape[0], aero_step.TILE))  # one tile; samples are its columns
    got = [u[0] @ sa.D.T]
    for k in range(steps - 1):
        sa.product(1, P)
        Pb = P[0, :, :b].T
        new = Pb[:, : sa.p_new] + u[k] @ sa.Bn.T
        yfree = Pb[:, sa.p_new :] + new @ sa.Cy.T + u[k] @ sa.Cu.T
        tile = np.zeros((1, sa.p_new, aero_step.TILE))
        tile[0, :, :b] = new.T
        sa.commit(tile, 1)
        got.append(yfree + u[k + 1] @ sa.D.T)
    np.testing.assert_allclose(np.array(got), np.array(ref), rtol=1e-10, atol=1e-12)


def test_model_pickles_after_use_and_gives_the_same_result():
    import pickle

    model = DeltaWingModel(n_chordwise=4, n_spanwise=4, sim_time=0.1)
    first = model.evaluate({"velocity": [20.0]})["rms_tip"]
    clone = pickle.loads(pickle.dumps(model))
    assert clone.get_options() == model.get_options()
    np.testing.assert_array_equal(clone.evaluate({"velocity": [20.0]})["rms_tip"], first)
