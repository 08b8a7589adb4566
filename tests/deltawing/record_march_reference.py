"""Record ``data/march_reference.npz``, the frozen march of ``test_march_reference.py``.

``python tests/deltawing/record_march_reference.py`` (only on purpose: a change of the
numbers is a change of results).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

REFERENCE = Path(__file__).resolve().parent / "data" / "march_reference.npz"
INPUTS = {
    "thickness": np.array([0.0016, 0.00155, 0.00168, 0.0002]),
    "youngs_modulus": np.array([3.3e9, 3.5e9, 3.1e9, 3.3e9]),
    "velocity": np.array([10.0, 27.0, 45.0, 190.0]),
}
NAMES = ("rms_tip", "peak_tip", "lco_frequency_hz", "tip_history", "q_history")
#: reference key -> (step kernel, time loop)
PATHS = {
    "compiled": ("simd", "compiled"),
    "simd": ("simd", "python"),
    "scalar": ("scalar", "python"),
}


#: The load over the substeps the reference was recorded with: the 10 m/s sample takes
#: 2 structural substeps, so it is frozen with the hold (the default before numerics
#: revision 2; with the linear load, now the default, its ``rms_tip`` is 0.44 % lower),
#: and the three others take one, where both give the same bits (test_omega_dt.py).
SUBSTEP_LOAD = "hold"


def march_outputs(key: str, substep_load: str = SUBSTEP_LOAD) -> Any:
    """The model outputs of the reference inputs along one path (kernel and loop)."""
    from uq_deltawing import coupled
    from uq_deltawing.model import DeltaWingModel, SubstepLoadWarning

    kernel, loop = PATHS[key]
    saved = coupled.DEFAULT_LOOP
    coupled.DEFAULT_LOOP = loop
    try:
        model = DeltaWingModel(
            sim_time=0.2, record_history=True, kernel=kernel, substep_load=substep_load
        )
        with warnings.catch_warnings():  # the hold is chosen on purpose here
            warnings.simplefilter("ignore", SubstepLoadWarning)
            return model.evaluate(INPUTS)
    finally:
        coupled.DEFAULT_LOOP = saved


def main() -> None:
    from uqcore.frozen import numerics_fingerprint

    data: dict[str, Any] = {"numerics_fingerprint": np.array(numerics_fingerprint())}
    for key in PATHS:
        out = march_outputs(key)
        for name in NAMES:
            data[f"{key}/{name}"] = np.asarray(out[name])
    np.savez_compressed(REFERENCE, **data)
    print(f"wrote {REFERENCE}")


if __name__ == "__main__":
    main()
