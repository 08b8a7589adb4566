"""The coupled march reproduces frozen reference values bit for bit, with either kernel.

``data/march_reference.npz`` holds the outputs and histories of four samples (10 to
190 m/s: structural substeps, decay, limit cycle, large response) of the full model
(default lattice, 0.2 s, ``record_history``), recorded with the batch-invariant march
before the kernels were split into their own modules. A refactoring that changes any bit
of any step fails here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from uq_deltawing import coupled
from uq_deltawing.model import DeltaWingModel

REFERENCE = Path(__file__).parent / "data" / "march_reference.npz"
INPUTS = {
    "thickness": np.array([0.0016, 0.00155, 0.00168, 0.0002]),
    "youngs_modulus": np.array([3.3e9, 3.5e9, 3.1e9, 3.3e9]),
    "velocity": np.array([10.0, 27.0, 45.0, 190.0]),
}
NAMES = ("rms_tip", "peak_tip", "lco_frequency_hz", "tip_history", "q_history")


@pytest.mark.parametrize(
    ("kernel", "loop", "key"),
    [("simd", "compiled", "compiled"), ("simd", "python", "simd"), ("scalar", "python", "scalar")],
)
def test_march_matches_the_frozen_reference(kernel, loop, key, monkeypatch):
    """``compiled/``: the default path (SIMD kernel in the compiled time loop), recorded
    when it was introduced; ``simd/`` and ``scalar/``: the Python step loop."""
    monkeypatch.setattr(coupled, "DEFAULT_LOOP", loop)
    ref = np.load(REFERENCE)
    out = DeltaWingModel(sim_time=0.2, record_history=True, kernel=kernel).evaluate(INPUTS)
    assert not out.failures
    for name in NAMES:
        np.testing.assert_array_equal(out[name], ref[f"{key}/{name}"], err_msg=name)


def test_kernel_is_a_validated_model_option():
    from uqcore.errors import UQInputError

    assert DeltaWingModel().get_options()["kernel"] == "simd"
    with pytest.raises(UQInputError, match=r"options\.kernel.*simd, scalar") as err:
        DeltaWingModel(kernel="gpu")
    assert "\n" not in str(err.value)
