"""The structural step bound ``omega_dt_max`` as a model option (coarse lattice, fast)."""

from __future__ import annotations

import numpy as np
import pytest
from uq_deltawing import coupled
from uq_deltawing.model import MAX_OMEGA_DT, DeltaWingModel

from uqcore.cli import app
from uqcore.errors import UQInputError

#: 5 x 5 rings: dt is twice the paper's, so at 12 m/s omega_max s dt is about 1.2 (3
#: substeps at the default 0.5, 2 at 0.7) and at 20 m/s about 0.8 (2 at either).
COARSE = dict(n_chordwise=5, n_spanwise=5, sim_time=0.3, initial_disturbance=0.5)


@pytest.mark.parametrize("bad", [0.0, -0.1, 0.71, 1.0, float("inf"), float("nan"), "0.5x"])
def test_bad_bound_is_a_one_line_error(bad):
    with pytest.raises(UQInputError, match="options.omega_dt_max") as err:
        DeltaWingModel(omega_dt_max=bad)
    assert "\n" not in str(err.value)


def test_bad_bound_exits_2_on_the_command_line():
    from typer.testing import CliRunner

    res = CliRunner().invoke(app, ["eval", "delta-wing", "--option", "omega_dt_max=0.9"])
    assert res.exit_code == 2
    assert "omega_dt_max" in res.output and "0.7" in res.output


def test_default_keeps_the_stored_keys():
    """The default leaves the option out of the result options, so evaluations stored
    before it existed keep their cache keys; any other value is a different model."""
    assert coupled.OMEGA_DT_MAX == 0.5 and MAX_OMEGA_DT == 0.7
    default = DeltaWingModel()
    assert "omega_dt_max" not in default.result_options()
    assert DeltaWingModel(omega_dt_max=0.5).cache_key() == default.cache_key()
    assert DeltaWingModel(omega_dt_max=0.6).cache_key() != default.cache_key()
    assert DeltaWingModel(**DeltaWingModel(omega_dt_max=0.6).get_options()).omega_dt_max == 0.6


def test_larger_bound_takes_fewer_substeps():
    """0.7 against the default: fewer substeps at 12 m/s, the same count and so the same
    bits at 20 m/s; at 12 m/s the change of rms_tip is a time-step error, small against
    the default's own one (the bound 0.25 as the reference)."""
    got = {}
    for w in (0.25, 0.5, 0.7):
        model = DeltaWingModel(**COARSE, omega_dt_max=w)
        got[w] = model.march(model.prepare_inputs({"velocity": np.array([12.0, 20.0])}))
    assert got[0.5].substeps.tolist() == [3, 2]
    assert got[0.7].substeps.tolist() == [2, 2]
    assert got[0.25].substeps.tolist() == [6, 4]
    assert got[0.7].rms_tip[1] == got[0.5].rms_tip[1]
    assert got[0.7].rms_tip[0] != got[0.5].rms_tip[0]
    ref = got[0.25].rms_tip[0]
    assert abs(got[0.5].rms_tip[0] - ref) < 0.01 * ref
    assert abs(got[0.7].rms_tip[0] - ref) < 0.02 * ref


def _scalar(w, velocity, load="linear"):
    model = DeltaWingModel(**COARSE, omega_dt_max=w, kernel="scalar", substep_load=load)
    return model.march(model.prepare_inputs({"velocity": np.array(velocity)}))


def test_bad_substep_load_is_a_one_line_error():
    with pytest.raises(UQInputError, match="options.substep_load"):
        DeltaWingModel(substep_load="cubic")
    assert coupled.SUBSTEP_LOAD == "linear" == DeltaWingModel().substep_load
    assert "substep_load" not in DeltaWingModel().result_options()
    assert DeltaWingModel(substep_load="hold").cache_key() != DeltaWingModel().cache_key()


def test_linear_substep_load_one_substep_same_bits():
    """With one substep the interpolated load is the step's end load: the same bits."""
    lin = _scalar(0.5, [40.0])
    hold = _scalar(0.5, [40.0], "hold")
    assert lin.substeps.tolist() == [1]
    assert np.array_equal(lin.final_state, hold.final_state)
    assert np.array_equal(lin.rms_tip, hold.rms_tip)


def test_linear_substep_load_hardly_depends_on_the_substeps():
    """The load held at the step's end over the substeps moves rms_tip with their count
    (a first-order error of the load's timing); interpolated, the count hardly does."""
    lin = {w: _scalar(w, [12.0, 20.0]).rms_tip for w in (0.125, 0.5)}
    hold = {w: _scalar(w, [12.0, 20.0], "hold").rms_tip for w in (0.125, 0.5)}
    d_lin = np.abs(lin[0.5] - lin[0.125]) / lin[0.125]
    d_hold = np.abs(hold[0.5] - hold[0.125]) / hold[0.125]
    assert np.all(d_lin < 0.25 * d_hold), (d_lin, d_hold)  # measured 0.02 and 0.22


#: path -> (time loop, compiled loop version): every SIMD path the scalar kernel checks
PATHS = {"compiled-v2": ("compiled", 2), "compiled-v1": ("compiled", 1), "python": ("python", 2)}


@pytest.mark.parametrize("path", list(PATHS))
def test_linear_substep_load_every_path_agrees_with_scalar(path, monkeypatch):
    """The interpolated load in every SIMD path (the generated passes, the run-time loops,
    the Python step loop) is the scalar kernel's to round-off with 3 and 2 substeps, and
    with one substep (40 m/s) the same bits as the held load; the held load differs."""
    from uq_deltawing import loop_kernel

    loop, version = PATHS[path]
    monkeypatch.setattr(coupled, "DEFAULT_LOOP", loop)
    monkeypatch.setattr(loop_kernel, "VERSION", version)
    v = [12.0, 20.0, 40.0]
    sc = _scalar(0.5, v)
    got = {}
    for load in ("linear", "hold"):
        model = DeltaWingModel(**COARSE, omega_dt_max=0.5, substep_load=load)
        got[load] = model.march(model.prepare_inputs({"velocity": np.array(v)}))
    assert got["linear"].substeps.tolist() == [3, 2, 1]
    np.testing.assert_allclose(got["linear"].rms_tip, sc.rms_tip, rtol=1e-10)  # 1.3e-15
    scale = np.abs(sc.final_state).max()
    np.testing.assert_allclose(got["linear"].final_state, sc.final_state, atol=1e-12 * scale)
    assert np.array_equal(got["linear"].final_state[2], got["hold"].final_state[2])
    assert np.all(np.abs(got["linear"].rms_tip - got["hold"].rms_tip)[:2] > 1e-3 * sc.rms_tip[:2])


def test_linear_substep_load_many_modes_agrees_with_scalar():
    """Above struct_kernel.MAX_MODES (the blocked derivative) too, with 2 substeps."""
    opts = dict(COARSE, n_out_of_plane=5, sim_time=0.1, substep_load="linear")
    v = {"velocity": np.array([12.0, 40.0])}
    sc = DeltaWingModel(**opts, kernel="scalar")
    simd = DeltaWingModel(**opts)
    a, b = simd.march(simd.prepare_inputs(v)), sc.march(sc.prepare_inputs(v))
    assert a.substeps.max() > 1
    np.testing.assert_allclose(a.rms_tip, b.rms_tip, rtol=1e-10)


def test_held_load_over_substeps_warns_and_the_linear_load_does_not():
    """The warning fires only when a user picks the hold and a sample takes substeps."""
    import warnings

    from uq_deltawing.model import SubstepLoadWarning

    with pytest.warns(SubstepLoadWarning, match="options.substep_load = 'linear'"):
        DeltaWingModel(**COARSE, substep_load="hold").evaluate({"velocity": [12.0]})
    with warnings.catch_warnings():
        warnings.simplefilter("error", SubstepLoadWarning)
        DeltaWingModel(**COARSE).evaluate({"velocity": [12.0]})  # the default: linear
        DeltaWingModel(**COARSE, substep_load="hold").evaluate({"velocity": [40.0]})  # one
