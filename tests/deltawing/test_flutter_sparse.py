"""Shift-invert flutter solve against the dense one on the real wing's small lattices."""

from __future__ import annotations

import numpy as np
import pytest
from uq_deltawing import flutter
from uq_deltawing.model import DeltaWingModel

from uqcore.errors import UQInputError

H = 0.0016


@pytest.fixture(scope="module")
def lc():
    """The default (paper) lattice: 10 x 10 rings, 3 modes, 323 states."""
    return DeltaWingModel().linear


@pytest.fixture(scope="module")
def lc10():
    """The same lattice with 10 bending modes (10 shifts, modes up to hundreds of Hz)."""
    return DeltaWingModel(n_out_of_plane=10).linear


@pytest.mark.parametrize("which", ["lc", "lc10"])
def test_shift_invert_growth_rate_equals_dense_over_the_speed_range(which, request):
    """From far below to far above the onset (the dense solve's spurious low-speed
    instability included), the most unstable oscillatory eigenvalue is found."""
    lc = request.getfixturevalue(which)
    for U in np.geomspace(5.0, 200.0, 9):
        dense = flutter.critical_eigenvalue(lc, 1.0, H, U, method="dense")
        fast = flutter.critical_eigenvalue(lc, 1.0, H, U, method="shift-invert")
        assert fast == pytest.approx(dense, rel=1e-9, abs=1e-9), U


def test_shift_invert_flutter_point_equals_dense(lc):
    kw = {"u_min": 15.0, "u_max": 40.0, "n_scan": 6}
    dense = flutter.flutter_point(lc, 1.0, H, method="dense", **kw)
    fast = flutter.flutter_point(lc, 1.0, H, method="shift-invert", **kw)
    assert np.isfinite(dense.speed)
    assert fast.speed == pytest.approx(dense.speed, abs=1e-8)
    assert fast.frequency_hz == pytest.approx(dense.frequency_hz, abs=1e-8)


def test_shift_invert_flutter_speeds_equal_dense(lc):
    def scale_of(h, E):
        return (h / H) * np.sqrt(E / 3.3e9)

    h = np.array([0.0015, 0.0017])
    E = np.array([3.0e9, 3.6e9])
    kw = {"u_min": 15.0, "u_max": 40.0, "n_scan": 6}
    dense = flutter.flutter_speeds(lc, scale_of, h, E, 3.3e9, method="dense", **kw)
    fast = flutter.flutter_speeds(lc, scale_of, h, E, 3.3e9, method="shift-invert", **kw)
    np.testing.assert_allclose(fast, dense, rtol=1e-9)


def test_sparse_transition_matrix_is_the_dense_one(lc):
    dense = flutter.transition_matrix(lc, 1.1, H, 27.0)
    sp = flutter.sparse_transition_matrix(lc, 1.1, H, 27.0)
    np.testing.assert_allclose(sp.toarray(), dense, rtol=1e-12, atol=1e-13 * abs(dense).max())
    assert sp.nnz < 0.2 * dense.size  # sparse indeed: shift register plus a few dense rows


def test_auto_is_dense_for_small_systems(lc, monkeypatch):
    assert lc.n_states <= flutter.DENSE_MAX_STATES
    assert flutter.check_method("auto", lc.n_states) == "dense"
    assert flutter.check_method("auto", flutter.DENSE_MAX_STATES + 1) == "shift-invert"
    assert flutter.check_method("dense", 10**6) == "dense"
    # auto on a small system gives the dense result bit for bit
    a = flutter.critical_eigenvalue(lc, 1.0, H, 27.0, method="auto")
    assert a == flutter.critical_eigenvalue(lc, 1.0, H, 27.0, method="dense")
    # and the shift-invert one when the threshold is below the system's size
    monkeypatch.setattr(flutter, "DENSE_MAX_STATES", lc.n_states - 1)
    b = flutter.critical_eigenvalue(lc, 1.0, H, 27.0, method="auto")
    assert b == flutter.critical_eigenvalue(lc, 1.0, H, 27.0, method="shift-invert")


def test_shift_invert_is_deterministic(lc):
    """A fixed Arnoldi start vector: the same eigenvalue, bit for bit, call after call."""
    runs = {flutter.growth_rate(lc, 1.0, H, 26.0, method="shift-invert") for _ in range(3)}
    assert len(runs) == 1


@pytest.mark.parametrize("call", ["growth_rate", "flutter_point", "flutter_speeds"])
def test_bad_method_is_one_line_input_error(lc, call):
    args = {
        "growth_rate": (lc, 1.0, H, 27.0),
        "flutter_point": (lc, 1.0, H),
        "flutter_speeds": (lc, lambda h, E: h / H, np.array([H]), np.array([3.3e9]), 3.3e9),
    }[call]
    with pytest.raises(UQInputError, match="method") as err:
        getattr(flutter, call)(*args, method="sparse")
    msg = str(err.value)
    assert "\n" not in msg and "shift-invert" in msg


def test_shift_invert_fills_gaps_between_far_shifts(lc):
    """Two shifts far apart on the unit circle: a shift is added in the gap, so the
    eigenvalues nearest its middle are found too."""
    t = flutter.sparse_transition_matrix(lc, 1.0, H, 27.0)
    found = flutter._shift_invert(t, np.exp(1j * np.array([0.1, 2.5])))
    mu = np.linalg.eigvals(t.toarray())
    middle = mu[np.argsort(np.abs(mu - np.exp(1.3j)))[:5]]
    for m in middle:
        assert np.min(np.abs(found - m)) < 1e-9
    assert found.size > 2 * flutter.EIGS_PER_SHIFT
