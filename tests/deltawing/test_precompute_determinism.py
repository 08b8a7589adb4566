"""The delta wing's precomputations come out bit for bit the same in every process.

Two sources of run-to-run round-off were found and removed: ARPACK's random start vector
in the sparse eigensolve of the plate (``plate_fe._generalized_modes``), and the BLAS
thread count, which reorders the sums of large products and factorizations
(``uq_deltawing.blas``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from threadpoolctl import threadpool_info, threadpool_limits
from uq_deltawing import blas
from uq_deltawing.geometry import CLAMP_END, CLAMP_START, POISSON
from uq_deltawing.plate_fe import membrane_modes
from uq_deltawing.structure import DEFAULT_MESH, wing_fe

ROOT = Path(__file__).resolve().parents[2]


def _blas_threads() -> set[int]:
    return {d["num_threads"] for d in threadpool_info() if d.get("user_api") == "blas"}


def test_sparse_plate_modes_repeat_bit_for_bit():
    fe = wing_fe(CLAMP_START, CLAMP_END, POISSON, DEFAULT_MESH)
    assert fe.membrane.N > 1200  # the sparse (ARPACK) path
    lam1, vec1 = membrane_modes(fe, 10)
    lam2, vec2 = membrane_modes(fe, 10)
    assert np.array_equal(lam1, lam2) and np.array_equal(vec1, vec2)


def test_one_thread_limits_blas_and_restores_it():
    with threadpool_limits(limits=2, user_api="blas"):
        with blas.one_thread():
            assert _blas_threads() == {1}
            with blas.one_thread():  # reentrant
                assert _blas_threads() == {1}
            assert _blas_threads() == {1}
        assert _blas_threads() == {2}


def test_one_thread_holds_until_the_last_thread_leaves():
    inside, leave_first, seen = threading.Event(), threading.Event(), []

    def first():
        with blas.one_thread():
            inside.set()
            leave_first.wait(10)

    with threadpool_limits(limits=2, user_api="blas"):
        t = threading.Thread(target=first)
        t.start()
        inside.wait(10)
        with blas.one_thread():
            leave_first.set()
            t.join(10)
            seen.append(_blas_threads())  # the first thread has left; the limit holds
        seen.append(_blas_threads())
    assert seen == [{1}, {2}]


_PROBE = """
import hashlib, json, numpy as np
from uq_deltawing.model import DeltaWingModel
m = DeltaWingModel(n_out_of_plane=10, n_in_plane=50, n_chordwise=20, n_spanwise=20)
A, B, C, D = m.exact_aero.dense()
arrays = dict(omega=m.plate.omega, cubic=m.plate.cubic, A=A, B=B, C=C, D=D)
print(json.dumps({k: hashlib.sha256(np.ascontiguousarray(v, float).tobytes()).hexdigest()
                  for k, v in arrays.items()}))
"""


@pytest.mark.slow
def test_high_fidelity_build_does_not_depend_on_blas_threads(tmp_path):
    """10 modes, 50 in-plane modes and 400 rings (where two OpenBLAS threads moved the
    cubic and the recursion by round-off before the build ran on one)."""
    digests = []
    for n in (1, 2):
        env = dict(os.environ, OPENBLAS_NUM_THREADS=str(n), OMP_NUM_THREADS=str(n))
        env["UQCORE_CACHE_DIR"] = str(tmp_path / f"cache{n}")
        env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(ROOT / "plugins")])
        run = subprocess.run(
            [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True
        )
        digests.append(json.loads(run.stdout.strip().splitlines()[-1]))
    assert digests[0] == digests[1]
