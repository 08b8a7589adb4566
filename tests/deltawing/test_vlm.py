"""Tests of the unsteady vortex-lattice aerodynamics (lattice, Biot-Savart, wake, recursion)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import hankel2
from uq_deltawing.biot_savart import ring_downwash, segment_normal_velocity
from uq_deltawing.vlm import (
    TIME_SCHEMES,
    UnsteadyVLM,
    delta_wing_lattice,
    load_weights,
    rectangular_lattice,
    thin_plate_spline_matrix,
    trapezoid_lattice,
)

from uqcore.errors import UQInputError


def helmbold(ar: float) -> float:
    """Helmbold's low-aspect-ratio lift slope (per rad) of a thin wing."""
    return 2.0 * np.pi * ar / (2.0 + np.sqrt(ar**2 + 4.0))


def jones_wagner(s: np.ndarray) -> np.ndarray:
    """R. T. Jones' approximation of Wagner's function, s in semichords travelled."""
    return 1.0 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)


def theodorsen(k: float) -> complex:
    """Theodorsen's function C(k)."""
    h1, h0 = hankel2(1, k), hankel2(0, k)
    return complex(h1 / (h1 + 1j * h0))


# ---- lattice -----------------------------------------------------------------------------
def test_delta_lattice_geometry() -> None:
    c = 0.7
    lat = delta_wing_lattice(c, 10, 10)
    assert lat.n_panels == 100
    assert lat.area == pytest.approx(0.5 * c**2, rel=1e-12)
    assert lat.root_panel_chord == pytest.approx(c / 10)
    x, y = lat.collocation.T
    assert np.all((y > 0) & (y < c) & (x > y) & (x < c))  # inside the half delta
    assert np.all(lat.force_points[:, 0] < x)  # bound segment ahead of the 3/4-chord point
    np.testing.assert_array_equal(lat.trailing_edge, np.arange(10) * 10 + 9)
    # chordwise-fastest ordering: first panels lie on the root strip, x increasing
    assert np.all(np.diff(lat.collocation[:10, 0]) > 0)
    assert np.all(lat.upstream[::10] == -1)


def test_trapezoid_area_and_bad_input() -> None:
    lat = trapezoid_lattice(2.0, 1.0, 3.0, 0.5, 4, 6, "cosine")
    assert lat.area == pytest.approx(0.5 * (2.0 + 1.0) * 3.0, rel=1e-12)
    full = rectangular_lattice(1.0, 2.0, 4, 8, full_span=True)
    assert full.area == pytest.approx(4.0) and not full.is_half
    with pytest.raises(UQInputError, match="n_chordwise"):
        delta_wing_lattice(1.0, 0, 10)
    with pytest.raises(UQInputError, match="root_chord"):
        delta_wing_lattice(-1.0)
    with pytest.raises(UQInputError, match="spanwise_spacing"):
        rectangular_lattice(1.0, 1.0, 2, 2, "log")
    with pytest.raises(UQInputError, match="symmetric"):
        UnsteadyVLM(full, symmetric=True)
    with pytest.raises(UQInputError, match="wake_chords"):
        UnsteadyVLM(delta_wing_lattice(1.0, 4, 4), wake_chords=0)


# ---- Biot-Savart ------------------------------------------------------------------------
def test_segment_matches_infinite_line_and_square_ring() -> None:
    d = 0.3
    w = segment_normal_velocity(
        np.array([[d, 0.0]]), np.array([[0.0, -1e5]]), np.array([[0.0, 1e5]])
    )
    assert w[0, 0] == pytest.approx(-1.0 / (2.0 * np.pi * d), rel=1e-8)  # downwash behind +y
    a = 0.8
    ring = np.array([[[0.0, 0.0], [0.0, a], [a, a], [a, 0.0]]])
    dw = ring_downwash(np.array([[a / 2, a / 2]]), ring)
    assert dw[0, 0] == pytest.approx(2.0 * np.sqrt(2.0) / (np.pi * a), rel=1e-12)
    # a point on a segment's line and a zero-length segment contribute nothing
    assert segment_normal_velocity(np.array([[0.0, 5.0]]), ring[0, :1], ring[0, 1:2])[0, 0] == 0.0
    assert segment_normal_velocity(np.array([[1.0, 1.0]]), ring[0, :1], ring[0, :1])[0, 0] == 0.0


def test_symmetric_image_equals_full_span_lattice() -> None:
    half = UnsteadyVLM(rectangular_lattice(1.0, 1.5, 4, 6), wake_chords=2.0)
    full = UnsteadyVLM(rectangular_lattice(1.0, 1.5, 4, 12, full_span=True), 2.0, symmetric=False)
    assert half.steady_lift_slope() == pytest.approx(full.steady_lift_slope(), rel=1e-10)


# ---- steady lift -------------------------------------------------------------------------
@pytest.mark.parametrize("ar", [1.0, 2.0, 4.0, 8.0])
def test_rectangular_lift_slope_vs_helmbold(ar: float) -> None:
    lat = rectangular_lattice(1.0, ar / 2, 6, 12, "cosine")
    slope = UnsteadyVLM(lat, wake_chords=1.0, far_wake="semi-infinite").steady_lift_slope()
    # the rectangular planform sits a few percent below the elliptic-loading formula
    assert slope == pytest.approx(helmbold(ar), rel=0.06)
    assert slope < 2.0 * np.pi * ar / (ar + 2.0)  # below lifting-line elliptic value


def test_positive_angle_gives_positive_lift_and_moment_sign() -> None:
    lat = delta_wing_lattice(1.0)
    vlm = UnsteadyVLM(lat)
    dcp = vlm.steady_dcp(np.full(lat.n_panels, np.deg2rad(2.0)))
    assert np.all(dcp > 0)
    cl, cm_apex = load_weights(lat, moment_axis_x=0.0).T @ dcp
    assert cl > 0 and cm_apex < 0  # lift behind the apex pitches nose down


def test_default_delta_lift_slope() -> None:
    vlm = UnsteadyVLM(delta_wing_lattice(1.0))
    slope = vlm.steady_lift_slope()
    # the 100-ring lattice with its 3-chord wake; converged lattice + infinite wake: 3.35
    assert slope == pytest.approx(3.336, abs=0.01)
    fine = UnsteadyVLM(delta_wing_lattice(1.0, 20, 20), 1.0, far_wake="semi-infinite")
    assert fine.steady_lift_slope() == pytest.approx(slope, rel=0.02)
    # the full AR-4 delta (half + image) lies below the DATCOM/Kuchemann swept-wing formula
    # (half-chord sweep atan(1/2)): 3.64/rad
    assert 0.88 < slope / 3.643 < 0.95


# ---- unsteady: exact reduced form ----------------------------------------------------------
@pytest.mark.parametrize("time_scheme", TIME_SCHEMES)
@pytest.mark.parametrize("far_wake", ["drop", "semi-infinite"])
def test_reduced_recursion_equals_panel_march(far_wake: str, time_scheme: str) -> None:
    lat = delta_wing_lattice(1.0, 6, 5)
    vlm = UnsteadyVLM(lat, wake_chords=2.0, far_wake=far_wake, time_scheme=time_scheme)
    rng = np.random.default_rng(3)
    m, r, n_steps = 4, 3, vlm.n_wake + 8  # long enough to drop wake rows
    p = rng.normal(size=(lat.n_panels, m))
    w = rng.normal(size=(lat.n_panels, r))
    u = rng.normal(size=(n_steps, 2, m))
    rec = vlm.reduced(p, w)
    state = rec.initial_state(2)
    y = np.empty((n_steps, 2, r))
    for k in range(n_steps):
        y0 = rec.output(state, u[k])
        assert np.array_equal(y0, rec.output(state, u[k]))  # output leaves the state alone
        y[k] = y0
        state = rec.advance(state, u[k])
    for b in range(2):
        ref = vlm.march(u[:, b] @ p.T).dcp @ w
        np.testing.assert_allclose(y[:, b], ref, rtol=0, atol=1e-11 * np.abs(ref).max())
    a_, b_, c_, d_ = rec.dense()
    x = np.zeros((rec.n_states, 2))
    for k in range(n_steps):
        np.testing.assert_allclose((c_ @ x).T + u[k] @ d_.T, y[k], atol=1e-11 * np.abs(y).max())
        x = a_ @ x + b_ @ u[k].T
    np.testing.assert_allclose(state.vector().T, x, atol=1e-12 * np.abs(x).max())
    assert np.abs(np.linalg.eigvals(a_)).max() < 1.0  # the wake recursion is stable


@pytest.mark.parametrize("time_scheme", ["paper", "second-order"])
def test_state_semantics_and_steady_start(time_scheme: str) -> None:
    lat = delta_wing_lattice(1.0, 4, 4)
    vlm = UnsteadyVLM(lat, wake_chords=1.0, time_scheme=time_scheme)
    w = load_weights(lat)
    rec = vlm.reduced(np.ones((lat.n_panels, 1)), w)
    s0 = rec.initial_state(3, u0=np.array([0.1]))
    y = rec.output(s0, np.full((3, 1), 0.1))
    np.testing.assert_allclose(y[:, 0], 0.1 * vlm.steady_lift_slope(), rtol=1e-12)
    keep = s0.copy()
    s1 = rec.advance(s0, np.full((3, 1), 0.1))
    np.testing.assert_allclose(rec.output(s1, np.full((3, 1), 0.1)), y, rtol=1e-12)
    with pytest.raises(RuntimeError, match="consumed"):
        rec.output(s0, np.full((3, 1), 0.1))
    np.testing.assert_allclose(rec.output(keep, np.full((3, 1), 0.1)), y, rtol=1e-12)
    with pytest.raises(UQInputError, match="input_angles"):
        vlm.reduced(np.ones((3, 1)), w)
    with pytest.raises(UQInputError, match="u"):
        rec.output(keep, np.ones((2, 1)))


# ---- unsteady: physics --------------------------------------------------------------------
@pytest.mark.parametrize("ar", [4.0, 8.0])
def test_impulsive_start_approaches_steady(ar: float) -> None:
    lat = rectangular_lattice(1.0, ar / 2, 4, 8)
    vlm = UnsteadyVLM(lat, wake_chords=15.0)
    alpha = np.deg2rad(5.0)
    cl = vlm.march(np.full((vlm.n_wake, lat.n_panels), alpha)).dcp @ load_weights(lat)[:, 0]
    steady = alpha * vlm.steady_lift_slope()
    assert cl[0] > steady  # added-mass impulse of the sudden start
    # after the first shed row (where the discrete dGamma/dt still dips), the lift grows
    # monotonically towards the steady value, as in Katz & Plotkin fig. 13.29
    assert np.all(np.diff(cl[2:]) > 0)
    assert cl[1] / steady < 0.95 < 0.99 < cl[-1] / steady <= 1.0 + 1e-12


def _root_strip_recursion(
    semi_span: float, nc: int, ns: int, wake_chords: float
) -> tuple[UnsteadyVLM, object]:
    lat = rectangular_lattice(1.0, semi_span, nc, ns, "cosine")
    vlm = UnsteadyVLM(lat, wake_chords=wake_chords)
    root = np.zeros((lat.n_panels, 1))
    root[:nc, 0] = lat.panel_area[:nc] / lat.panel_area[:nc].sum()  # section cl at the root
    return vlm, vlm.reduced(np.ones((lat.n_panels, 1)), root)


def test_high_aspect_ratio_indicial_lift_follows_wagner() -> None:
    vlm, rec = _root_strip_recursion(50.0, 8, 12, 10.0)
    n = vlm.n_wake
    state = rec.initial_state(1)
    cl = np.empty(n)
    for k in range(n):
        cl[k] = rec.output(state, [[1.0]])[0, 0]
        state = rec.advance(state, [[1.0]])
    s = 2.0 * np.arange(n) * vlm.step_length
    sel = (s >= 4.0) & (s <= 20.0)
    assert np.abs(cl[sel] / (2 * np.pi) - jones_wagner(s[sel])).max() < 0.01


def test_high_aspect_ratio_plunge_follows_theodorsen() -> None:
    vlm, rec = _root_strip_recursion(50.0, 8, 12, 20.0)
    ks = np.array([0.1, 0.2])
    wdt = 2.0 * ks * vlm.step_length
    n = int(np.ceil(5 * 2 * np.pi / wdt.min()))
    state = rec.initial_state(ks.size)
    y = np.empty((n, ks.size))
    for k in range(n):  # alpha_eff = -hdot / U = cos(omega t)
        u = np.cos(wdt * k)[:, None]
        y[k] = rec.output(state, u)[:, 0]
        state = rec.advance(state, u)
    tk = np.arange(n)
    for b, kk in enumerate(ks):
        last = slice(n - int(round(4 * np.pi / wdt[b])), n)
        basis = np.stack([np.cos(wdt[b] * tk[last]), np.sin(wdt[b] * tk[last])], axis=1)
        co = np.linalg.lstsq(basis, y[last, b], rcond=None)[0]
        amp = co[0] - 1j * co[1]
        ref = 2 * np.pi * theodorsen(kk) + 1j * np.pi * kk  # circulatory + added mass
        assert abs(amp) / abs(ref) == pytest.approx(1.0, abs=0.025)
        assert abs(np.angle(amp / ref)) < np.deg2rad(2.0)


def test_upward_plate_velocity_damps() -> None:
    """alpha_eff = -(1/U) dw/dt: a plate moving up feels less lift (positive damping)."""
    lat = delta_wing_lattice(1.0, 6, 6)
    vlm = UnsteadyVLM(lat)
    rec = vlm.reduced(-np.ones((lat.n_panels, 1)), load_weights(lat)[:, :1])
    state = rec.initial_state(1)
    for _ in range(3 * vlm.n_wake):
        state = rec.advance(state, [[0.01]])  # steady upward velocity w_t / U = 0.01
    assert rec.output(state, [[0.01]])[0, 0] < 0


# ---- thin-plate-spline interpolation (eq. 16) -------------------------------------------
def test_thin_plate_spline_matrix_reproduces_affine_fields() -> None:
    rng = np.random.default_rng(0)
    nodes = rng.uniform(0, 1, size=(30, 2))
    lat = delta_wing_lattice(1.0, 5, 5)
    et = thin_plate_spline_matrix(nodes, lat.collocation)
    assert et.shape == (lat.n_panels, 30)
    f = 0.3 - 1.2 * nodes[:, 0] + 0.7 * nodes[:, 1]
    g = 0.3 - 1.2 * lat.collocation[:, 0] + 0.7 * lat.collocation[:, 1]
    np.testing.assert_allclose(et @ f, g, atol=1e-10)
    np.testing.assert_allclose(thin_plate_spline_matrix(nodes, nodes), np.eye(30), atol=1e-8)
