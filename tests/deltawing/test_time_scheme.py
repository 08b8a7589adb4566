"""The second-order time scheme of the vortex lattice (``time_scheme = "second-order"``).

Its aerodynamic transfer function converges at order ~2 in the step where the paper's
converges at order 1; the time march and the flutter analysis agree on its growth rates;
its march is batch-invariant; bad values are refused.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from uq_deltawing import flutter
from uq_deltawing.model import DeltaWingModel
from uq_deltawing.vlm import (
    Lattice,
    UnsteadyVLM,
    delta_wing_lattice,
    load_weights,
    rectangular_lattice,
)

from uqcore.errors import UQInputError

DT_FACTORS = (0.25, 0.125, 0.0625, 0.03125)


def _transfer(lat: Lattice, scheme: str, dt_factor: float, k_red: float) -> np.ndarray:
    """[CL, Cm] per unit [heave-rate angle, linear camber] at reduced frequency k_red
    (omega c / 2U) of the exact recursion: C (zI - A)^-1 B + D at z = exp(i omega dt)."""
    x = lat.collocation[:, 0]
    vlm = UnsteadyVLM(lat, wake_chords=2.0, dt_factor=dt_factor, time_scheme=scheme)
    A, B, C, D = vlm.reduced(np.stack([np.ones_like(x), x], 1), load_weights(lat)).dense()
    z = np.exp(2j * k_red * vlm.step_length / lat.reference_chord)
    M = sp.csc_matrix(z * sp.identity(A.shape[0]) - sp.csr_matrix(A))
    return C @ spl.spsolve(M, B.astype(complex)) + D


def _ratios(lat: Lattice, scheme: str) -> np.ndarray:
    """Ratios of successive changes (largest entry) of the transfer function per halving
    of the step, at the flutter's reduced frequency (k = 0.8)."""
    h = np.array([_transfer(lat, scheme, d, 0.8) for d in DT_FACTORS])
    d = np.abs(np.diff(h, axis=0)).max(axis=(1, 2))
    return d[1:] / d[:-1]


@pytest.mark.parametrize(
    ("lattice", "bound"),
    [(rectangular_lattice(1.0, 1.0, 6, 6), 0.28), (delta_wing_lattice(1.0, 6, 6), 0.35)],
    ids=["rectangle", "delta"],
)
def test_transfer_function_converges_at_second_order(lattice, bound) -> None:
    """Ratio ~1/4 (second order) against ~1/2 for the paper's scheme. On the delta the
    pointed tip's collocation points lie close to the shed wake (the tip strip's within
    1/16 of the root panel chord at 6 x 6), which delays the asymptotic ratio (0.33-0.28);
    on the rectangle it is 0.27-0.25."""
    assert np.all(_ratios(lattice, "second-order") < bound)
    assert np.all(_ratios(lattice, "paper") > 0.45)


def test_second_order_flutter_speed_is_near_converged_at_the_paper_step() -> None:
    """At the paper's step (10 x 10 rings, one panel chord per step) the second-order
    flutter speed is within 0.2% of its value at half the step; the paper's moves 5.4%."""
    # brackets and tolerances sized to each claim (the paper's move is 1.4 m/s)
    scan = {"paper": (24.0, 28.0, 0.02), "second-order": (28.0, 29.0, 1e-3)}
    speeds = {}
    for scheme, (lo, hi, tol) in scan.items():
        lcs = [DeltaWingModel(dt_factor=d, time_scheme=scheme).linear for d in (1.0, 0.5)]
        speeds[scheme] = [
            flutter.flutter_point(lc, 1.0, 0.0016, u_min=lo, u_max=hi, n_scan=2, xtol=tol).speed
            for lc in lcs
        ]
    u1, u2 = speeds["second-order"]
    p1, p2 = speeds["paper"]
    assert abs(u1 / u2 - 1.0) < 2e-3
    assert abs(p1 / p2 - 1.0) > 0.05


@pytest.fixture(scope="module")
def model():
    return DeltaWingModel(
        initial_disturbance=1e-6, sim_time=2.0, record_history=True, time_scheme="second-order"
    )


def _rate(t, x):
    i = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])) + 1
    i = i[(t[i] > 0.8) & (x[i] < 1e-3)]
    return np.polyfit(t[i], np.log(x[i]), 1)[0]


@pytest.mark.parametrize("velocity", [25.0, 32.0])
def test_march_growth_rate_equals_critical_eigenvalue(model, velocity) -> None:
    """Below and above the second-order scheme's flutter speed (28.6 m/s) the march decays
    or grows at Re(lambda) of the flutter analysis (linear regime), within 3 %."""
    rate = flutter.growth_rate(model.linear, 1.0, 0.0016, velocity)
    out = model.evaluate({"velocity": [velocity]})
    meas = _rate(out["time_history"][0], out["tip_history"][0])
    assert np.sign(rate) == np.sign(velocity - 28.6)
    assert meas == pytest.approx(rate, rel=0.03)


def test_march_is_batch_invariant() -> None:
    m = DeltaWingModel(
        sim_time=0.06, rms_fraction=1.0, record_history=True, time_scheme="second-order"
    )
    rng = np.random.default_rng(7)
    n = 70
    inputs = {
        "thickness": rng.normal(0.0016, 0.00008, n),
        "youngs_modulus": rng.normal(3.3e9, 3.3e8, n),
        "velocity": rng.uniform(8.0, 40.0, n),
    }
    whole = m.evaluate(inputs)
    for lo, hi in ((0, 1), (1, 8), (8, 70)):
        part = m.evaluate({k: v[lo:hi] for k, v in inputs.items()})
        for name in ("rms_tip", "peak_tip"):
            assert np.array_equal(part[name], whole[name][lo:hi]), name
        w = part["q_history"].shape[1]
        assert np.array_equal(part["q_history"], whole["q_history"][lo:hi, :w], equal_nan=True)


def test_the_default_is_the_paper_scheme() -> None:
    m = DeltaWingModel()
    assert m.time_scheme == "paper" and m.vlm.time_scheme == "paper"
    assert "time_scheme" not in m.result_options()  # stored evaluations keep their keys
    assert DeltaWingModel(time_scheme="second-order").result_options()["time_scheme"] == (
        "second-order"
    )


def test_unknown_scheme_is_refused() -> None:
    with pytest.raises(UQInputError, match="options.time_scheme"):
        DeltaWingModel(time_scheme="rk4")
    with pytest.raises(UQInputError, match="time_scheme"):
        UnsteadyVLM(delta_wing_lattice(1.0, 4, 4), time_scheme="second")


def test_exact_order_counts_the_states() -> None:
    for scheme in ("paper", "second-order"):
        m = DeltaWingModel(time_scheme=scheme, n_chordwise=6, n_spanwise=4)
        assert m.exact_order == m.exact_aero.n_states
