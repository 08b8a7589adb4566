"""One BLAS thread while the delta wing computes, so its results do not depend on the
machine's core count.

A multi-threaded BLAS splits a product or a factorization into blocks per thread and sums
them in another order: the plate's eigenvectors and the vortex lattice's influence
solve came out about 1e-14 apart with one and with two OpenBLAS threads, and every result
built on them with them. The model's precomputations (plate modes, lattice recursion,
reduced-order balancing, linear coupling) and its per-sample linear algebra therefore run
under :func:`one_thread`: they are small or cached on disk, so the lost parallelism costs
little (about 0.3 s of 1.5 s on the paper-fidelity plate), and the run-level parallelism
(threads, processes, Dask) is the study's executor's.

OpenBLAS's pthreads pool is process-wide, and threadpoolctl lets only one Python thread
(the first to set a limit) change it, silently ignoring the others. So the limit here is
shared: the first user to enter sets it, the last to leave restores the library's setting,
both as the controlling thread of the moment, whichever threads they are (a thread
executor, a Dask worker's task thread).
"""

from __future__ import annotations

import contextlib
import functools
import threading
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

__all__ = ["one_thread", "single_threaded"]

F = TypeVar("F", bound=Callable[..., Any])

_lock = threading.Lock()
_depth = 0
_limiter: Any = None


def _release_control() -> None:
    """Let the next thread that sets a limit take effect (threadpoolctl's OpenBLAS rule)."""
    try:
        from threadpoolctl import OpenBLASController
    except ImportError:  # pragma: no cover - threadpoolctl < 3.5 has no controlling thread
        return
    OpenBLASController.clear_controlling_thread(force=True)


@contextlib.contextmanager
def one_thread() -> Iterator[None]:
    """Run the block with BLAS (and LAPACK) limited to one thread; reentrant, thread-safe."""
    global _depth, _limiter
    with _lock:
        if _depth == 0:
            from threadpoolctl import threadpool_limits  # ships with scikit-learn

            _release_control()
            _limiter = threadpool_limits(limits=1, user_api="blas")
            _release_control()
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                _release_control()
                _limiter.restore_original_limits()
                _release_control()
                _limiter = None


def single_threaded(func: F) -> F:
    """Decorate ``func`` to run under :func:`one_thread`."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with one_thread():
            return func(*args, **kwargs)

    return wrapper  # type: ignore[return-value]
