"""The coupled march reproduces frozen reference values, with either kernel and loop.

``data/march_reference.npz`` holds the outputs and histories of four samples (10 to
190 m/s: structural substeps, decay, limit cycle, large response) of the full model
(default lattice, 0.2 s, ``record_history``, the load held over the substeps: see
``record_march_reference.SUBSTEP_LOAD``) for each path, and the
:func:`~uqcore.frozen.numerics_fingerprint` of the machine that recorded them. On that
machine a refactoring that changes any bit of any step fails here; on another machine
(other CPU kernels, BLAS or library versions) the values must agree to round-off
(:func:`~uqcore.frozen.assert_frozen`). ``python tests/deltawing/record_march_reference.py``
rewrites the file (only on purpose: a change of the numbers is a change of results).
"""

from __future__ import annotations

import numpy as np
import pytest
from record_march_reference import NAMES, PATHS, REFERENCE, march_outputs

from uqcore.frozen import assert_frozen


@pytest.mark.parametrize("key", list(PATHS))
def test_march_matches_the_frozen_reference(key):
    """``compiled/``: the default path (SIMD kernel in the compiled time loop);
    ``simd/`` and ``scalar/``: the Python step loop with either kernel."""
    ref = np.load(REFERENCE)
    recorded_on = str(ref["numerics_fingerprint"]) if "numerics_fingerprint" in ref else None
    out = march_outputs(key)
    assert not out.failures
    for name in NAMES:
        assert_frozen(out[name], ref[f"{key}/{name}"], recorded_on, err_msg=name)


@pytest.mark.parametrize("key", ["compiled", "scalar"])
def test_the_linear_load_changes_only_the_sample_with_substeps(key):
    """The default load (linear) against the frozen hold: the same bits for the three
    samples that take one substep, the 10 m/s one (2 substeps) 0.44 % lower."""
    hold = march_outputs(key)
    lin = march_outputs(key, "linear")
    for name in NAMES:
        for i in (1, 2, 3):
            assert np.array_equal(lin[name][i], hold[name][i], equal_nan=True), name
    change = lin["rms_tip"][0] / hold["rms_tip"][0] - 1.0
    assert -0.006 < change < -0.003, change


def test_the_reference_paths_differ_only_in_round_off():
    ref = np.load(REFERENCE)
    for key in PATHS:
        np.testing.assert_allclose(ref[f"{key}/rms_tip"], ref["compiled/rms_tip"], rtol=1e-10)


def test_kernel_is_a_validated_model_option():
    from uq_deltawing.model import DeltaWingModel

    from uqcore.errors import UQInputError

    assert DeltaWingModel().get_options()["kernel"] == "simd"
    with pytest.raises(UQInputError, match=r"options\.kernel.*simd, scalar") as err:
        DeltaWingModel(kernel="gpu")
    assert "\n" not in str(err.value)
