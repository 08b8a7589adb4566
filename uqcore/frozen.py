"""Frozen reference values: bit for bit where they were recorded, to round-off elsewhere.

A frozen reference (the outputs of a model or a study written to a file once) catches any
change of results, but the last bits of a floating-point result depend on the machine: the
CPU's vector extensions (which the compiled kernels and LAPACK/BLAS dispatch on), the BLAS
library and the versions of numpy, scipy and numba. So a reference records the
:func:`numerics_fingerprint` of the machine that wrote it; on that machine
:func:`assert_frozen` demands equality bit for bit, and on any other it demands agreement
to ``rtol`` (default 1e-6), so that a suite stays green on a new CPU and still fails on a
change of the numerics.
"""

from __future__ import annotations

import hashlib
import json
import math
import platform
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["RTOL_ELSEWHERE", "assert_frozen", "numerics_fingerprint", "same_as_frozen"]

#: Relative tolerance of a reference recorded on another machine.
RTOL_ELSEWHERE = 1e-6

#: The CPU flags that change which kernels run (and so the rounding).
_VECTOR_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512dq", "avx512vl", "neon", "asimd")


def _cpu() -> dict[str, Any]:
    info: dict[str, Any] = {"machine": platform.machine()}
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        text = ""
    for line in text.splitlines():
        key, _, value = line.partition(":")
        key = key.strip()
        if key in ("model name", "vendor_id") and key not in info:
            info[key] = value.strip()
        elif key in ("flags", "Features") and "flags" not in info:
            have = set(value.split())
            info["flags"] = [f for f in _VECTOR_FLAGS if f in have]
    return info


def _libraries() -> dict[str, Any]:
    import scipy
    import scipy.linalg  # noqa: F401 - loads LAPACK, so threadpoolctl sees it

    libs: dict[str, Any] = {"numpy": np.__version__, "scipy": scipy.__version__}
    try:
        import numba

        libs["numba"] = numba.__version__
    except ImportError:  # pragma: no cover
        pass
    from threadpoolctl import threadpool_info

    libs["blas"] = sorted(
        f"{d.get('internal_api')} {d.get('version')} {d.get('architecture')}"
        for d in threadpool_info()
        if d.get("user_api") == "blas"
    )
    return libs


def numerics_fingerprint() -> str:
    """A short hash of what decides the last bits of a result on this machine.

    The CPU (architecture, vendor, model, vector extensions), the numpy,
    scipy and numba versions, and the BLAS libraries loaded (kind, version, kernel).
    """
    facts = {"cpu": _cpu(), "libraries": _libraries()}
    text = json.dumps(facts, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def same_as_frozen(
    new: Any, ref: Any, recorded_on: str | None, rtol: float = RTOL_ELSEWHERE
) -> bool:
    """Whether a scalar equals its frozen value: exactly where ``recorded_on`` is this
    machine's fingerprint; to ``rtol`` elsewhere (non-numbers always exactly)."""
    if recorded_on == numerics_fingerprint():
        return bool(new == ref)
    numbers = (int, float)
    if isinstance(new, bool) or isinstance(ref, bool) or not isinstance(new, numbers):
        return bool(new == ref)
    if not isinstance(ref, numbers):
        return False
    if isinstance(new, int) and isinstance(ref, int):
        return new == ref
    return math.isclose(new, ref, rel_tol=rtol, abs_tol=0.0) or (
        math.isnan(new) and math.isnan(ref)
    )


def assert_frozen(
    actual: ArrayLike,
    expected: ArrayLike,
    recorded_on: str | None,
    *,
    rtol: float = RTOL_ELSEWHERE,
    err_msg: str = "",
) -> None:
    """Assert an array equals its frozen reference: bit for bit on the machine that
    recorded it (fingerprint ``recorded_on``), to ``rtol`` of the array's largest magnitude
    on any other."""
    a, e = np.asarray(actual), np.asarray(expected)
    if recorded_on == numerics_fingerprint():
        np.testing.assert_array_equal(a, e, err_msg=err_msg)
        return
    scale = float(np.nanmax(np.abs(e))) if e.size and np.isfinite(e).any() else 0.0
    np.testing.assert_allclose(
        a, e, rtol=rtol, atol=rtol * scale, equal_nan=True,
        err_msg=f"{err_msg} (reference recorded on another machine: compared to rtol {rtol:g})",
    )  # fmt: skip
