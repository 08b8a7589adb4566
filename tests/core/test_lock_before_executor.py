"""The run directory's lock is taken before any executor starts, and always released.

A second writer with ``--executor dask`` must be refused (one line naming the holder's
pid) without creating a Dask ``LocalCluster`` or ``Client``: the CLI opens the store,
which takes the lock, before it builds the executor.
"""

from __future__ import annotations

import os

import pytest
from _core_helpers import run_uq, step_cli_args

import uqcore.executors
from uqcore.errors import UQInputError
from uqcore.store import RunLock

STEP = step_cli_args(mc=50, velocities="1.0", executor=None)


def uq(capsys, *args) -> tuple[int, str]:
    rc, _, err = run_uq(capsys, *args)
    return rc, err


@pytest.fixture
def no_cluster(monkeypatch):
    """Record every executor, Dask cluster and client the command tries to create."""
    started: list[str] = []

    def recorder(name):
        def make(*args, **kwargs):
            started.append(name)
            raise AssertionError(f"{name} started")

        return make

    monkeypatch.setattr(uqcore.executors, "DaskExecutor", recorder("DaskExecutor"))
    try:
        import dask.distributed
    except ImportError:
        pass
    else:
        monkeypatch.setattr(dask.distributed, "LocalCluster", recorder("LocalCluster"))
        monkeypatch.setattr(dask.distributed, "Client", recorder("Client"))
    return started


@pytest.mark.parametrize("resume", [False, True], ids=["fresh", "resume"])
def test_a_second_dask_writer_is_refused_before_any_cluster_starts(
    capsys, tmp_path, no_cluster, resume
):
    out = tmp_path / "o"
    if resume:  # a finished run, resumed while another writer holds it
        assert uq(capsys, "run", *STEP, "--executor", "serial", "--out", out)[0] == 0
    else:  # an empty directory whose first writer has just taken the lock
        out.mkdir()
    holder = RunLock(out)
    try:
        args = ["run", *STEP, "--executor", "dask", "--out", out]
        rc, err = uq(capsys, *args, *(["--resume"] if resume else []))
    finally:
        holder.release()
    assert rc == 2, err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert f"in use by another uq run (process {os.getpid()})" in err, err
    assert no_cluster == []


def test_the_lock_is_released_when_the_executor_cannot_start(capsys, tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise UQInputError("--scheduler", "cannot reach the Dask scheduler", "start it")

    monkeypatch.setattr(uqcore.executors, "make_executor", refuse)
    out = tmp_path / "o"
    out.mkdir()
    rc, err = uq(capsys, "run", *STEP, "--executor", "dask", "--out", out)
    assert rc == 2 and "--scheduler: cannot reach" in err, err
    RunLock(out).release()  # free again: no "in use by another uq run"


def test_the_lock_is_released_after_a_run(capsys, tmp_path):
    out = tmp_path / "o"
    assert uq(capsys, "run", *STEP, "--executor", "serial", "--out", out)[0] == 0
    RunLock(out).release()
    rc, err = uq(capsys, "run", *STEP, "--executor", "serial", "--out", out, "--resume")
    assert rc == 0, err
    RunLock(out).release()
