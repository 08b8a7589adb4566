"""Marching the delta wing to saturation (``sim_time = "saturate"``).

Near the flutter onset a 2 s run has not saturated, so its ``rms_tip`` depends on the
initial disturbance; the settled rms must not (issue 15: < 1% between two disturbances a
factor 10 apart). Also: batch invariance of the saturate mode (a sample leaves the march
when it settles, whatever batch it is in), the fixed-time fallback at the cap, and the
option checks.
"""

from __future__ import annotations

import numpy as np
import pytest
from uq_deltawing.model import DeltaWingModel

from uqcore.errors import UQInputError

ABOVE_ONSET = {"velocity": np.array([27.0, 28.0])}  # linear flutter speed 25.7 m/s


def _rms(disturbance: float, **options) -> dict:
    model = DeltaWingModel(initial_disturbance=disturbance, **options)
    out = model.evaluate(ABOVE_ONSET)
    assert not out.failures
    return out


def test_settled_rms_does_not_depend_on_the_initial_disturbance():
    fixed = [_rms(d)["rms_tip"] for d in (0.1, 0.01)]
    # the paper's 2 s run is still growing: a factor 10 smaller start, a much smaller rms
    assert np.all(fixed[0] > 2.0 * fixed[1])
    sat = [_rms(d, sim_time="saturate") for d in (0.1, 0.01)]
    for out in sat:
        np.testing.assert_array_equal(out["settled"], [1.0, 1.0])
        assert np.all(out["settle_time"] > 2.0)  # past the paper's window
        assert np.all(out["settle_time"] < 60.0)
    np.testing.assert_allclose(sat[0]["rms_tip"], sat[1]["rms_tip"], rtol=1e-2)
    assert np.max(np.abs(sat[0]["rms_tip"] / sat[1]["rms_tip"] - 1)) < 1e-3  # measured below 1e-4
    # the smaller start takes longer to grow to the same limit cycle
    assert np.all(sat[1]["settle_time"] > sat[0]["settle_time"])
    assert np.all(sat[0]["rms_tip"] > 1.4 * fixed[0])  # 4.9 and 1.45 times the 2 s rms
    np.testing.assert_allclose(sat[0]["lco_frequency_hz"], sat[1]["lco_frequency_hz"], rtol=1e-3)


def test_below_onset_decays_to_the_floor_and_the_cap_keeps_the_fixed_run():
    model = DeltaWingModel(sim_time="saturate", max_sim_time=2.0)
    out = model.evaluate({"velocity": np.array([20.0, 27.0])})
    np.testing.assert_array_equal(out["settled"], [1.0, 0.0])  # 27 m/s: still growing at 2 s
    assert out["settle_time"][0] < 2.0 and out["settle_time"][1] == pytest.approx(2.0, rel=1e-3)
    assert out["rms_tip"][0] < 1e-3
    fixed = DeltaWingModel().evaluate({"velocity": np.array([27.0])})  # the paper's 2 s
    for name in ("rms_tip", "peak_tip", "lco_frequency_hz"):
        assert out[name][1] == fixed[name][0], name


@pytest.fixture(scope="module")
def batch():
    rng = np.random.default_rng(1515)
    n = 64
    return {
        "thickness": rng.normal(0.0016, 0.00008, n),
        "youngs_modulus": rng.normal(3.3e9, 3.3e8, n),
        "velocity": rng.uniform(8.0, 40.0, n),  # decay, limit cycles, substeps
    }


@pytest.mark.parametrize("kernel", ["simd", "scalar"])
def test_saturation_is_batch_invariant(batch, kernel):
    # loose settings, so that samples settle at many different steps within a short cap
    model = DeltaWingModel(
        sim_time="saturate", max_sim_time=0.6, saturation_tol=0.05, saturation_cycles=2,
        saturation_floor=0.01, kernel=kernel,
    )  # fmt: skip
    names = ("rms_tip", "peak_tip", "lco_frequency_hz", "settled", "settle_time")
    whole = model.evaluate(batch)
    assert not whole.failures
    assert 10 < whole["settled"].sum() < 60
    assert np.unique(whole["settle_time"]).size > 10
    sizes = ((7, range(0, 64, 7)), (1, range(0, 64, 8))) if kernel == "simd" else ((7, [0, 21]),)
    for size, starts in sizes:
        parts = [model.evaluate({k: a[lo : lo + size] for k, a in batch.items()}) for lo in starts]
        rows = np.concatenate([np.arange(lo, min(lo + size, 64)) for lo in starts])
        for name in names:
            got = np.concatenate([p[name] for p in parts])
            np.testing.assert_array_equal(got, whole[name][rows], err_msg=f"{name}, {size}")


def test_a_settled_sample_takes_no_further_step():
    model = DeltaWingModel(sim_time="saturate", max_sim_time=5.0)
    res = model.march(model.prepare_inputs({"velocity": np.array([15.0, 31.0])}))
    assert np.all(res.settled)
    np.testing.assert_allclose(res.n_steps * res.dt, res.settle_time, rtol=1e-12)
    assert np.all(res.n_steps < np.ceil(5.0 / res.dt))


def test_the_fixed_run_has_no_saturation_outputs():
    out = DeltaWingModel(sim_time=0.05).evaluate({"velocity": [27.0]})
    assert "settled" not in out and "settle_time" not in out


@pytest.mark.parametrize(
    ("options", "field"),
    [
        ({"saturation_tol": 0.0}, "saturation_tol"),
        ({"saturation_tol": -1e-3}, "saturation_tol"),
        ({"max_sim_time": 0.0}, "max_sim_time"),
        ({"max_sim_time": -1.0}, "max_sim_time"),
        ({"max_sim_time": 0.1}, "max_sim_time"),  # below one period of the first mode
        ({"max_sim_time": 0.5}, "max_sim_time"),  # fewer than saturation_cycles + 1 periods
        ({"saturation_cycles": 0}, "saturation_cycles"),
        ({"saturation_floor": -1.0}, "saturation_floor"),
        ({"max_sim_time": 1e6}, "max_sim_time"),  # past max_steps
    ],
)
def test_bad_saturation_options_are_one_line_errors(options, field):
    with pytest.raises(UQInputError) as err:
        DeltaWingModel(sim_time="saturate", **options)
    assert err.value.field == f"options.{field}"
    assert "\n" not in str(err.value)


def test_sim_time_is_seconds_or_saturate():
    with pytest.raises(UQInputError, match="saturate") as err:
        DeltaWingModel(sim_time="saturation")
    assert err.value.field == "options.sim_time"
