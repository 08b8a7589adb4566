"""Executors: where batches of full-model evaluations run.

Three executors share one interface, :meth:`Executor.run`, which takes a model
specification and a list of input batches and yields ``(batch index, result)`` as each
batch completes, in whatever order they finish:

- :class:`SerialExecutor` evaluates in this process;
- :class:`ProcessExecutor` uses a :class:`concurrent.futures.ProcessPoolExecutor`
  (``forkserver`` start method, ``spawn`` where that is missing), the default;
- :class:`DaskExecutor` submits to a Dask distributed cluster: a fresh ``LocalCluster``
  or an existing scheduler at ``tcp://HOST:PORT``.

A worker builds the model once per process from its class and options
(:class:`ModelSpec`) and keeps it for later batches. A sample's outputs never depend on
the executor, the batch size or the order of completion.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from uqcore.errors import UQInputError
from uqcore.model import Model

if TYPE_CHECKING:
    from concurrent.futures import ProcessPoolExecutor

_MODELS: dict[tuple[str, str], Model] = {}


@dataclass(frozen=True)
class ModelSpec:
    """How a worker builds the model: registered name, class (pickled by reference), options."""

    name: str
    cls: type
    options: dict[str, Any] = field(default_factory=dict)

    def build(self) -> Model:
        """The model, built once per process and reused."""
        import json

        key = (self.name, json.dumps(self.options, sort_keys=True, default=repr))
        model = _MODELS.get(key)
        if model is None:
            model = self.cls(**self.options)
            model.warm_up()  # compile and precompute outside the timed evaluations
            _MODELS[key] = model
        return model


@dataclass
class BatchResult:
    """Outputs of one batch (declared outputs only), failures by row, compute seconds."""

    outputs: dict[str, NDArray[np.float64]]
    failures: dict[int, str]
    seconds: float
    error: tuple[str, str, str | None] | None = None


def evaluate_batch(spec: ModelSpec, inputs: Mapping[str, NDArray[np.float64]]) -> BatchResult:
    """Evaluate one batch on the model of ``spec`` (the function every worker runs).

    A :class:`UQInputError` is returned as plain fields (it does not pickle) and raised
    again by the caller.
    """
    model = spec.build()
    start = time.perf_counter()
    try:
        out = model.evaluate(inputs)
    except UQInputError as exc:
        return BatchResult({}, {}, 0.0, (exc.field, exc.problem, exc.fix))
    seconds = time.perf_counter() - start
    outputs = {
        name: np.asarray(out[name], dtype=float) for name in model.output_names() if name in out
    }
    return BatchResult(outputs, {int(k): str(v) for k, v in out.failures.items()}, seconds)


def _checked(result: BatchResult) -> BatchResult:
    if result.error is not None:
        raise UQInputError(*result.error)
    return result


class Executor:
    """Base class: runs batches and yields results as they complete."""

    name = "executor"

    def run(
        self, spec: ModelSpec, batches: Sequence[Mapping[str, NDArray[np.float64]]]
    ) -> Iterator[tuple[int, BatchResult]]:
        raise NotImplementedError

    def close(self) -> None:
        """Release workers and clusters."""

    def describe(self) -> dict[str, Any]:
        return {"executor": self.name}

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SerialExecutor(Executor):
    """Evaluates every batch in the calling process, in order."""

    name = "serial"

    def run(self, spec, batches):
        for i, batch in enumerate(batches):
            yield i, _checked(evaluate_batch(spec, batch))


def _alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie, killed but not yet reaped, does not)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            return fh.read().rsplit(b")", 1)[1].split()[0] != b"Z"
    except (OSError, IndexError):
        return True  # no /proc: os.kill said it exists


def watch_parent(main_pid: int, interval: float = 0.25) -> None:
    """Exit this worker process as soon as ``main_pid`` (the run's main process) is gone.

    Installed in every pool worker, so a ``kill -9`` of the main process leaves no workers
    computing for nobody: a daemon thread polls every ``interval`` seconds and calls
    ``os._exit`` (no cleanup that could block: the results have no reader any more).
    """
    import threading

    def poll() -> None:
        while _alive(main_pid):
            time.sleep(interval)
        os._exit(1)

    threading.Thread(target=poll, name="uqcore-watch-parent", daemon=True).start()


def _mp_context():
    """``forkserver`` where available (workers fork from one server that has imported
    uqcore once: fast starts, and no fork of a process with threads), else ``spawn``."""
    import multiprocessing

    try:
        ctx = multiprocessing.get_context("forkserver")
    except ValueError:  # Windows
        return multiprocessing.get_context("spawn")
    ctx.set_forkserver_preload(["uqcore.executors"])
    return ctx


def _mp_name() -> str:
    return _mp_context().get_start_method()


class ProcessExecutor(Executor):
    """A local pool of ``workers`` processes (default: the number of CPUs)."""

    name = "process"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or os.cpu_count() or 1
        self._pool: ProcessPoolExecutor | None = None

    def _get_pool(self):
        if self._pool is None:
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=_mp_context(),
                initializer=watch_parent,
                initargs=(os.getpid(),),
            )
        return self._pool

    def run(self, spec, batches):
        from concurrent.futures import as_completed

        if not batches:
            return
        pool = self._get_pool()
        futures = {pool.submit(evaluate_batch, spec, dict(b)): i for i, b in enumerate(batches)}
        try:
            for fut in as_completed(futures):
                yield futures[fut], _checked(fut.result())
        finally:  # Ctrl-C, an error, or an abandoned generator: drop what has not started
            for fut in futures:
                fut.cancel()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def describe(self) -> dict[str, Any]:
        return {"executor": self.name, "workers": self.workers}


class DaskExecutor(Executor):
    """Dask distributed: joins ``scheduler`` (``tcp://HOST:PORT``) or starts a LocalCluster
    of ``workers`` single-threaded worker processes."""

    name = "dask"

    def __init__(
        self, workers: int | None = None, scheduler: str | None = None, timeout: float = 10.0
    ) -> None:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise UQInputError(
                "--executor", "dask is not installed", 'pip install "uqcore[dask]"'
            ) from None
        self.scheduler = scheduler
        self.workers = workers or os.cpu_count() or 1
        self._cluster = None
        if scheduler is None:
            import dask

            _mp_context()  # worker processes fork from the preloaded forkserver
            with dask.config.set({"distributed.worker.multiprocessing-method": _mp_name()}):
                self._cluster = self._local_cluster(LocalCluster)
            self._client = Client(self._cluster)
            self._client.run(watch_parent, os.getpid())  # no orphans after a kill -9
        else:
            try:
                self._client = Client(scheduler, timeout=timeout)
            except (OSError, TimeoutError, ValueError) as exc:  # ValueError: malformed address
                raise UQInputError(
                    "--scheduler",
                    f"cannot reach the Dask scheduler {scheduler!r} ({exc})",
                    "start it (`dask scheduler`) or check the address",
                ) from None

    def _local_cluster(self, LocalCluster):
        return LocalCluster(
            n_workers=self.workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=40,
        )

    def run(self, spec, batches):
        from dask.distributed import as_completed

        if not batches:
            return
        futures = [self._client.submit(evaluate_batch, spec, dict(b), pure=False) for b in batches]
        index = {f.key: i for i, f in enumerate(futures)}
        try:
            for fut in as_completed(futures):
                yield index[fut.key], _checked(fut.result())
        finally:
            self._client.cancel([f for f in futures if not f.done()])

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def describe(self) -> dict[str, Any]:
        out: dict[str, Any] = {"executor": self.name}
        if self.scheduler:
            out["scheduler"] = self.scheduler
        else:
            out["workers"] = self.workers
        return out


def make_executor(
    name: str = "process", workers: int | None = None, scheduler: str | None = None
) -> Executor:
    """Build the executor called ``name`` (``serial``, ``process`` or ``dask``)."""
    if scheduler is not None:
        name = "dask"
    if name == "serial":
        return SerialExecutor()
    if name == "process":
        return ProcessExecutor(workers)
    if name == "dask":
        return DaskExecutor(workers, scheduler)
    raise UQInputError("--executor", f"unknown executor {name!r}", "use serial, process or dask")
