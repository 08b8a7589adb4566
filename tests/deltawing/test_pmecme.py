"""``max_subiterations = 0``: Hamming's classical PMECME (no corrector pass after the first
corrector value; two derivative evaluations per structural step) in every kernel and loop.
"""

from __future__ import annotations

import numpy as np
import pytest
from uq_deltawing import coupled, loop_kernel
from uq_deltawing.model import DeltaWingModel

from uqcore.errors import UQInputError

#: 5 x 5 rings, dt twice the paper's: 3 substeps at 12 m/s, 2 at 20, 1 at 40 (bound 0.5).
COARSE = dict(n_chordwise=5, n_spanwise=5, sim_time=0.3, initial_disturbance=0.5)
V = [12.0, 20.0, 40.0]
#: path -> (time loop, compiled loop version): every SIMD path the scalar kernel checks
PATHS = {"compiled-v2": ("compiled", 2), "compiled-v1": ("compiled", 1), "python": ("python", 2)}


def _march(velocity, **opts):
    model = DeltaWingModel(**{**COARSE, **opts})
    return model.march(model.prepare_inputs({"velocity": np.array(velocity)}))


@pytest.fixture(scope="module")
def scalar0():
    return _march(V, kernel="scalar", max_subiterations=0)


def test_zero_passes_is_accepted_and_negative_is_a_one_line_error():
    assert DeltaWingModel(max_subiterations=0).max_subiterations == 0
    assert DeltaWingModel().max_subiterations == 10  # the default is unchanged
    assert DeltaWingModel(max_subiterations=0).cache_key() != DeltaWingModel().cache_key()
    with pytest.raises(UQInputError, match="options.max_subiterations") as err:
        DeltaWingModel(max_subiterations=-1)
    assert "\n" not in str(err.value) and ">= 0" in str(err.value)


@pytest.mark.parametrize("path", list(PATHS))
def test_zero_passes_every_path_agrees_with_scalar(path, scalar0, monkeypatch):
    """The generated passes, the run-time loops and the Python step loop at 0 passes are
    the scalar kernel's to round-off with 3, 2 and 1 substeps; they take no corrector
    pass, and differ from one fixed pass by a time-step error (not round-off)."""
    loop, version = PATHS[path]
    monkeypatch.setattr(coupled, "DEFAULT_LOOP", loop)
    monkeypatch.setattr(loop_kernel, "VERSION", version)
    got = _march(V, max_subiterations=0)
    assert got.substeps.tolist() == [3, 2, 1]
    np.testing.assert_allclose(got.rms_tip, scalar0.rms_tip, rtol=1e-10)
    scale = np.abs(scalar0.final_state).max()
    np.testing.assert_allclose(got.final_state, scalar0.final_state, atol=1e-12 * scale)
    assert got.max_subiterations_used == 0
    assert got.corrector_passes is None or got.corrector_passes.sum() == 0
    if path == "compiled-v2":  # the default path: one fixed pass is another scheme
        one = _march(V, subiteration_tol=1e-30, max_subiterations=1)
        assert np.all(one.corrector_passes > 0)
        d = np.abs(got.rms_tip - one.rms_tip) / np.abs(one.rms_tip)
        assert np.all(d > 1e-9) and np.all(d < 0.05), d  # measured 7e-5, 6e-4, 1.2e-2


def test_zero_passes_many_modes_agrees_with_scalar():
    """Above struct_kernel.MAX_MODES (the blocked derivative) too, with 2 substeps."""
    opts = dict(n_out_of_plane=5, sim_time=0.1, max_subiterations=0)
    a = _march([12.0, 40.0], **opts)
    b = _march([12.0, 40.0], kernel="scalar", **opts)
    assert a.substeps.max() > 1
    np.testing.assert_allclose(a.rms_tip, b.rms_tip, rtol=1e-10)
    assert a.corrector_passes.sum() == 0 and a.max_subiterations_used == 0


def test_zero_passes_result_does_not_depend_on_the_batch():
    """The production lattice, samples that take substeps, batches of 7 against one."""
    rng = np.random.default_rng(20261220)
    n = 40
    inputs = {
        "thickness": rng.normal(0.0016, 0.00008, n),
        "velocity": rng.uniform(8.0, 40.0, n),
    }
    model = DeltaWingModel(sim_time=0.06, rms_fraction=1.0, record_history=True,
                           max_subiterations=0)  # fmt: skip
    assert model.march(model.prepare_inputs(inputs)).substeps.max() > 1
    whole = model.evaluate(inputs)
    parts = [model.evaluate({k: v[lo : lo + 7] for k, v in inputs.items()})
             for lo in range(0, n, 7)]  # fmt: skip
    for name in ("rms_tip", "peak_tip", "lco_frequency_hz"):
        got = np.concatenate([p[name] for p in parts])
        assert np.array_equal(got, whole[name], equal_nan=True), name


def test_zero_passes_beyond_the_stability_limit_is_a_one_line_error():
    """PMECME's interval shrinks with the damping (0.684 at 0.01, 0.274 undamped): the
    model refuses an ``omega_dt_max`` that grows its highest mode, and names both fixes."""
    from uq_deltawing import hamming

    assert hamming.stability_limit(0.01, 0) == pytest.approx(0.6836, abs=1e-4)
    assert hamming.stability_limit(0.0, 0) == pytest.approx(0.2743, abs=1e-4)
    assert hamming.stability_limit(0.01, 1) == pytest.approx(0.8634, abs=1e-4)
    for zeta in (0.0, 0.01):  # just inside stays below 1, just outside grows
        lim = hamming.stability_limit(zeta, 0)
        ray = hamming.damped_ray(zeta)
        assert hamming.spectral_radius((lim - 1e-6) * ray, 0) <= 1 + 1e-12
        assert hamming.spectral_radius((lim + 1e-6) * ray, 0) > 1 + 1e-12
    DeltaWingModel(max_subiterations=0, omega_dt_max=0.6)  # damping 0.01: stable
    DeltaWingModel(max_subiterations=1, omega_dt_max=0.7, damping_ratio=0.0)  # one pass
    for opts in ({"omega_dt_max": 0.7}, {"damping_ratio": 0.0}):
        with pytest.raises(UQInputError, match="^options.omega_dt_max: ") as err:
            DeltaWingModel(max_subiterations=0, **opts)
        msg = str(err.value)
        assert "\n" not in msg and "max_subiterations >= 1" in msg and "omega_dt_max <=" in msg
    with pytest.raises(UQInputError, match=r"omega_dt_max <= 0\.274 "):
        DeltaWingModel(max_subiterations=0, damping_ratio=0.0)
    DeltaWingModel(max_subiterations=0, damping_ratio=0.0, omega_dt_max=0.274)
