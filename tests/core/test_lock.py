"""One writer per run directory, and advice that never destroys data.

A second ``uq run --resume`` of a running directory is refused naming the holder's pid;
read-only stores and directories are reported as not writable, never as damaged; a store
killed before its schema was committed is a fresh start for a fresh run and a resume.
"""

from __future__ import annotations

import os
import shutil
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _core_helpers import run_uq, step_cli_args

HERE = Path(__file__).resolve().parent
CLI = HERE / "_core_cli.py"

STEP = step_cli_args(velocities="1.0", extra=("--batch-size", "10"))


def uq(capsys, *args) -> tuple[int, str]:
    rc, _, err = run_uq(capsys, *args)
    return rc, err


def one_line_error(capsys, *args) -> str:
    rc, err = uq(capsys, *args)
    assert rc == 2, err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    return err


def _stored(path: Path) -> int:
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=5)
        try:
            return con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def test_a_second_writer_is_refused_with_the_holders_pid(capsys, tmp_path):
    out = tmp_path / "o"
    env = dict(os.environ, CORE_SLEEP="0.05")
    cmd = [sys.executable, str(CLI), "run", *STEP, "--out", str(out)]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 60
        while _stored(out / "evaluations.sqlite") < 20 and time.time() < deadline:
            assert proc.poll() is None, proc.stderr.read()
            time.sleep(0.02)
        err = one_line_error(capsys, "run", *STEP, "--out", out, "--resume")
        assert f"in use by another uq run (process {proc.pid})" in err
        assert proc.poll() is None  # the first run goes on undisturbed
    finally:
        proc.kill()
        proc.wait()
    assert uq(capsys, "run", *STEP, "--out", out, "--resume")[0] == 0  # lock died with it


def _unprivileged() -> list[str]:
    """A command prefix under which file permissions apply (root ignores them)."""
    if os.geteuid() != 0:
        return []
    if shutil.which("setpriv") is None:
        pytest.skip("running as root without setpriv: permissions cannot be tested")
    return ["setpriv", "--bounding-set=-dac_override,-dac_read_search", "--"]


def _uq_unprivileged(*args) -> subprocess.CompletedProcess:
    cmd = [*_unprivileged(), sys.executable, str(CLI), *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def _assert_not_writable(proc: subprocess.CompletedProcess, where: Path, what: str) -> None:
    assert proc.returncode == 2, proc.stderr
    err = proc.stderr
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert f"{where}: {what} is not writable (check its permissions)" in err, err
    assert "damaged" not in err and "delete" not in err


def test_read_only_stores_and_directories_are_not_called_damaged(capsys, tmp_path):
    good = tmp_path / "good"
    assert uq(capsys, "run", *STEP, "--out", good)[0] == 0
    store = good / "evaluations.sqlite"
    n = _stored(store)
    try:
        store.chmod(0o444)  # a read-only store in a writable directory
        proc = _uq_unprivileged("run", *STEP, "--out", good, "--resume")
        _assert_not_writable(proc, store, "file")
        good.chmod(0o555)  # a read-only --out on resume
        proc = _uq_unprivileged("run", *STEP, "--out", good, "--resume")
        _assert_not_writable(proc, good, "directory")
        empty = tmp_path / "empty"
        empty.mkdir(mode=0o555)  # a fresh run into an empty read-only directory
        proc = _uq_unprivileged("run", *STEP, "--out", empty)
        _assert_not_writable(proc, empty, "directory")
        assert "--resume" not in proc.stderr
    finally:
        good.chmod(0o755)
        store.chmod(0o644)
    assert _stored(store) == n  # the store is intact, as the messages said


def _killed_at_schema(out: Path) -> None:
    """What a run killed between WAL set-up and schema commit leaves behind."""
    out.mkdir()
    (out / "uq.lock").write_text("4242\n")
    con = sqlite3.connect(out / "evaluations.sqlite", isolation_level=None)
    con.execute("PRAGMA journal_mode=WAL")
    con.close()


def test_a_store_killed_before_its_schema_starts_afresh(capsys, tmp_path):
    fresh, resumed = tmp_path / "fresh", tmp_path / "resumed"
    _killed_at_schema(fresh)
    _killed_at_schema(resumed)
    rc, err = uq(capsys, "run", *STEP, "--out", fresh)
    assert rc == 0, err
    rc, err = uq(capsys, "run", *STEP, "--out", resumed, "--resume")
    assert rc == 0, err
    assert _stored(fresh / "evaluations.sqlite") == _stored(resumed / "evaluations.sqlite") > 200


def test_a_changed_row_stops_the_resume_in_one_line(capsys, tmp_path):
    out = tmp_path / "o"
    assert uq(capsys, "run", *STEP, "--out", out)[0] == 0
    con = sqlite3.connect(out / "evaluations.sqlite")
    with con:  # one digit of one stored output changed behind uqcore's back
        (key, outputs), *_ = con.execute("SELECT key, outputs FROM evaluations LIMIT 1")
        changed = outputs.replace("1", "2", 1) if "1" in outputs else outputs.replace("0", "3", 1)
        con.execute("UPDATE evaluations SET outputs = ? WHERE key = ?", (changed, key))
    con.close()
    (out / "results.json").unlink()
    err = one_line_error(capsys, "run", *STEP, "--out", out, "--resume")
    assert f"{out / 'evaluations.sqlite'}: 1 stored evaluation(s) fail their checksum" in err
    assert not (out / "results.json").exists()


def test_deleting_the_store_mid_run_stops_the_run_in_one_line(tmp_path):
    out = tmp_path / "o"
    env = dict(os.environ, CORE_SLEEP="0.05")
    cmd = [sys.executable, str(CLI), "run", *STEP, "--out", str(out)]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 60
    while _stored(out / "evaluations.sqlite") < 20 and time.time() < deadline:
        time.sleep(0.02)
    for suffix in ("", "-wal", "-shm"):
        (out / f"evaluations.sqlite{suffix}").unlink(missing_ok=True)
    _, err = proc.communicate(timeout=60)
    err = err.decode()
    assert proc.returncode == 2, err
    assert err.count("\n") == 1 and "was deleted or replaced during the run" in err, err
