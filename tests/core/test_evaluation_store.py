"""Evaluation store: exact round trip, keys, foreign and damaged stores, checksums, lock."""

from __future__ import annotations

import importlib.metadata
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from uqcore.errors import UQInputError
from uqcore.store import EvaluationStore, StoreError, evaluation_keys, model_version, unstarted


def _batch():
    x = np.array([0.1, 1.0 / 3.0, np.nextafter(1.0 / 3.0, 1.0)])
    return {"x": x, "velocity": np.full(3, 27.0)}


def test_keys_are_exact_and_order_independent():
    inputs = _batch()
    keys = evaluation_keys("m", "k", inputs)
    assert len(set(keys)) == 3  # one ulp apart is a different key
    assert keys == evaluation_keys("m", "k", dict(reversed(list(inputs.items()))))
    assert keys != evaluation_keys("m", "other-options", inputs)
    assert keys != evaluation_keys("other-model", "k", inputs)


def test_round_trip_is_bit_exact(tmp_path):
    inputs = _batch()
    keys = evaluation_keys("m", "k", inputs)
    y = np.array([np.pi, np.nan, 1e-300])
    with EvaluationStore(tmp_path / "e.sqlite", "hash1") as store:
        store.put("m", "k", keys, inputs, {"y": y}, {1: "diverged"}, seconds=0.3)
        store.put("m", "k", keys[:1], inputs, {"y": y[:1] + 1}, {}, seconds=9.0)  # ignored
    with EvaluationStore(tmp_path / "e.sqlite", "hash1") as store:
        assert len(store) == 3
        got = store.get(keys + ["absent"])
    assert set(got) == set(keys)
    assert got[keys[0]].outputs["y"] == np.pi
    assert got[keys[2]].outputs["y"] == 1e-300
    assert np.isnan(got[keys[1]].outputs["y"]) and got[keys[1]].failure == "diverged"
    assert got[keys[0]].failure is None
    assert got[keys[0]].seconds == pytest.approx(0.1)


def test_foreign_store_is_refused(tmp_path):
    EvaluationStore(tmp_path / "e.sqlite", "hash1").close()
    with pytest.raises(UQInputError, match="belongs to another study"):
        EvaluationStore(tmp_path / "e.sqlite", "hash2")


def test_damaged_store_is_refused(tmp_path):
    path = tmp_path / "e.sqlite"
    path.write_bytes(b"this is not a database" * 100)
    with pytest.raises(UQInputError, match="damaged or not a uqcore evaluation store"):
        EvaluationStore(path, "hash1")
    import sqlite3

    other = tmp_path / "other.sqlite"
    sqlite3.connect(other).execute("CREATE TABLE t (a)").connection.close()
    with pytest.raises(UQInputError, match="not a uqcore evaluation store"):
        EvaluationStore(other, "hash1")


def _stored_batch(path, study_hash="hash1"):
    inputs = _batch()
    keys = evaluation_keys("m", "k", inputs)
    with EvaluationStore(path, study_hash) as store:
        store.put("m", "k", keys, inputs, {"y": np.array([1.5, 2.5, 3.5])}, {}, seconds=0.3)
    return keys


def test_a_changed_row_fails_its_checksum_and_is_never_used(tmp_path):
    import sqlite3

    path = tmp_path / "e.sqlite"
    keys = _stored_batch(path)
    con = sqlite3.connect(path)
    with con:  # one flipped digit: passes PRAGMA quick_check
        con.execute("UPDATE evaluations SET outputs = ? WHERE key = ?", ('{"y": 1.6}', keys[0]))
        con.execute("UPDATE evaluations SET seconds = 'x' WHERE key = ?", (keys[1],))
    con.close()
    with EvaluationStore(path, "hash1") as store:
        assert store.get(keys[2:])[keys[2]].outputs == {"y": 3.5}  # intact rows still read
        with pytest.raises(StoreError) as err:
            store.get(keys)
    message = str(err.value)
    assert message.startswith(str(path)) and "2 stored evaluation(s) fail their checksum" in message
    assert "\n" not in message


def test_a_second_writer_is_refused_naming_the_holder(tmp_path):
    path = tmp_path / "e.sqlite"
    with EvaluationStore(path, "hash1"):
        with pytest.raises(
            StoreError, match=rf"in use by another uq run \(process {os.getpid()}\)"
        ):
            EvaluationStore(path, "hash1")
    EvaluationStore(path, "hash1").close()  # released on close


def test_the_lock_of_a_killed_holder_is_released(tmp_path):
    path = tmp_path / "e.sqlite"
    code = (
        "import sys, time; from uqcore.store import EvaluationStore; "
        f"s = EvaluationStore({str(path)!r}, 'hash1'); print('ready', flush=True); time.sleep(60)"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        with pytest.raises(StoreError, match=rf"\(process {proc.pid}\)"):
            EvaluationStore(path, "hash1")
    finally:
        proc.kill()
        proc.wait()
    EvaluationStore(path, "hash1").close()  # the OS dropped the dead holder's flock


def test_a_store_killed_before_its_schema_is_fresh(tmp_path):
    import sqlite3

    path = tmp_path / "evaluations.sqlite"
    con = sqlite3.connect(path, isolation_level=None)
    con.execute("PRAGMA journal_mode=WAL")  # killed here: a header, no tables
    con.close()
    (tmp_path / "uq.lock").write_text("12345\n")  # left by the killed run, not held
    assert unstarted(tmp_path)
    _stored_batch(path)
    assert not unstarted(tmp_path)
    with EvaluationStore(path, "hash1") as store:
        assert len(store) == 3


def test_a_deleted_store_is_noticed_before_the_next_commit(tmp_path):
    path = tmp_path / "e.sqlite"
    inputs = _batch()
    keys = evaluation_keys("m", "k", inputs)
    with EvaluationStore(path, "hash1") as store:
        store.put("m", "k", keys[:1], inputs, {"y": np.ones(3)}, {}, seconds=0.1)
        for suffix in ("", "-wal", "-shm"):
            Path(f"{path}{suffix}").unlink(missing_ok=True)
        with pytest.raises(StoreError, match="deleted or replaced during the run"):
            store.put("m", "k", keys[1:], inputs, {"y": np.ones(3)}, {}, seconds=0.1)


def test_the_plugin_version_is_part_of_the_key(monkeypatch):
    inputs = _batch()
    assert evaluation_keys("m", "k", inputs, "pkg==1.0") != evaluation_keys(
        "m", "k", inputs, "pkg==1.1"
    )
    import uqcore.store as store_module

    monkeypatch.setattr(importlib.metadata, "version", lambda name: "99.0")
    assert model_version("ishigami") == "uqcore==99.0"
    upgraded = evaluation_keys("ishigami", "k", inputs)
    monkeypatch.undo()
    assert (
        store_module.model_version("ishigami") == f"uqcore=={importlib.metadata.version('uqcore')}"
    )
    assert evaluation_keys("ishigami", "k", inputs) != upgraded
