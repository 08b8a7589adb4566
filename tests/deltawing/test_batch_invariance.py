"""A sample's full-model result is bit-identical whatever batch, chunk, thread count or
executor it ran in (the study store's resume may change the batch size).

The full model at its default lattice (the production product shapes), short runs so the
test stays fast; ``record_history`` so that every step of every sample is compared.
"""

from __future__ import annotations

import numpy as np
import pytest
from uq_deltawing import coupled
from uq_deltawing.model import DeltaWingModel

N = 150
OUTPUTS = ("rms_tip", "peak_tip", "lco_frequency_hz", "tip_history", "q_history")


@pytest.fixture(scope="module")
def model():
    return DeltaWingModel(sim_time=0.06, rms_fraction=1.0, record_history=True)


@pytest.fixture(scope="module")
def inputs():
    rng = np.random.default_rng(20261215)
    return {
        "thickness": rng.normal(0.0016, 0.00008, N),
        "youngs_modulus": rng.normal(3.3e9, 3.3e8, N),
        # 8 to 40 m/s: step counts differ (the running prefix shrinks), and the slowest
        # samples take structural substeps
        "velocity": rng.uniform(8.0, 40.0, N),
    }


def _in_batches(model, inputs, size):
    parts = [
        model.evaluate({k: v[lo : lo + size] for k, v in inputs.items()})
        for lo in range(0, N, size)
    ]
    out = {}
    for name in OUTPUTS:
        arrays = [p[name] for p in parts]
        width = max(a.shape[1] for a in arrays) if arrays[0].ndim > 1 else 0
        if width:  # histories: pad to the longest batch with NaN, as one batch would
            arrays = [
                np.pad(a, [(0, 0), (0, width - a.shape[1])] + [(0, 0)] * (a.ndim - 2),
                       constant_values=np.nan)
                for a in arrays
            ]  # fmt: skip
        out[name] = np.concatenate(arrays)
    return out


@pytest.fixture(scope="module")
def whole(model, inputs):
    return _in_batches(model, inputs, N)


def _assert_same(got, ref, names=OUTPUTS):
    for name in names:
        a, b = got[name].reshape(N, -1), ref[name].reshape(N, -1)
        same = (a == b) | (np.isnan(a) & np.isnan(b))
        n_differ = np.count_nonzero(~same.all(axis=1))
        assert n_differ == 0, f"{name}: {n_differ} of {N} samples differ"


@pytest.mark.parametrize("size", [1, 7, 64])
def test_result_does_not_depend_on_the_batch(model, inputs, whole, size):
    _assert_same(_in_batches(model, inputs, size), whole)


def test_the_default_load_is_linear_and_substeps_are_taken(model, inputs):
    """The tests above run the default load over the substeps (linear) with substeps."""
    assert model.substep_load == "linear"
    assert model.march(model.prepare_inputs(inputs)).substeps.max() > 1


def test_held_load_result_does_not_depend_on_the_batch(inputs):
    hold = DeltaWingModel(sim_time=0.06, rms_fraction=1.0, record_history=True, substep_load="hold")
    with pytest.warns(UserWarning):  # the SubstepLoadWarning, once per batch
        ref = _in_batches(hold, inputs, N)
        _assert_same(_in_batches(hold, inputs, 7), ref)


def test_scalar_kernel_result_does_not_depend_on_the_batch(inputs):
    scalar = DeltaWingModel(sim_time=0.06, rms_fraction=1.0, record_history=True, kernel="scalar")
    ref = _in_batches(scalar, inputs, N)
    _assert_same(_in_batches(scalar, inputs, 7), ref)


def test_python_loop_result_does_not_depend_on_the_batch(inputs, whole, monkeypatch):
    """The Python step loop (the path before the compiled loop, kept for the benchmark)
    is batch-invariant too, and agrees with the compiled loop to round-off."""
    monkeypatch.setattr(coupled, "DEFAULT_LOOP", "python")
    model = DeltaWingModel(sim_time=0.06, rms_fraction=1.0, record_history=True)
    ref = _in_batches(model, inputs, N)
    _assert_same(_in_batches(model, inputs, 7), ref)
    np.testing.assert_allclose(ref["q_history"], whole["q_history"], rtol=1e-9, atol=1e-12)
    assert not np.array_equal(ref["q_history"], whole["q_history"], equal_nan=True)


def test_result_does_not_depend_on_chunks_or_threads(model, inputs, whole, monkeypatch):
    monkeypatch.setenv("UQCORE_DELTAWING_THREADS", "2")
    march = coupled.march

    def small_chunks(*args, **kw):
        return march(*args, **{**kw, "chunk_size": 37})

    monkeypatch.setattr(coupled, "march", small_chunks)
    _assert_same(_in_batches(model, inputs, N), whole)


def test_result_does_not_depend_on_the_executor(model, inputs, whole):
    from uqcore.executors import ModelSpec, ProcessExecutor

    spec = ModelSpec("delta-wing", DeltaWingModel, model.get_options())
    size = 25
    batches = [{k: v[lo : lo + size] for k, v in inputs.items()} for lo in range(0, N, size)]
    with ProcessExecutor(workers=2) as ex:
        results = dict(ex.run(spec, batches))
    names = ("rms_tip", "peak_tip", "lco_frequency_hz")  # what workers send back
    got = {n: np.concatenate([results[i].outputs[n] for i in range(len(batches))]) for n in names}
    _assert_same(got, whole, names)
