"""The evaluation store: every full-model evaluation of a study, kept in SQLite.

Each evaluation is keyed by the model name, :meth:`uqcore.model.Model.cache_key` (class
and options) and the exact input values (a SHA-256 of their float64 bytes, inputs sorted
by name), and holds the outputs, the failure reason if the model reported one, and the
compute seconds the sample cost. A batch is written in one committed transaction as soon
as it completes, so a run killed at any moment leaves only whole batches behind; the
journal is SQLite's write-ahead log (WAL) with ``synchronous=FULL``.

The store also records the hash of the study that made it. Opening it for another study,
or opening a file that is not a uqcore store, raises :class:`~uqcore.errors.UQInputError`:
stored numbers are never reused silently.
"""

from __future__ import annotations

import hashlib
import json
import math
import sqlite3
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uqcore.errors import UQInputError

STORE_NAME = "evaluations.sqlite"
SCHEMA_VERSION = "1"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS evaluations (
    key TEXT PRIMARY KEY,
    model TEXT NOT NULL,
    cache_key TEXT NOT NULL,
    inputs TEXT NOT NULL,
    outputs TEXT NOT NULL,
    failure TEXT,
    seconds REAL NOT NULL,
    created REAL NOT NULL
);
"""


@dataclass(frozen=True)
class StoredEvaluation:
    """One stored evaluation: outputs by name (NaN when failed), failure reason, seconds."""

    outputs: dict[str, float]
    failure: str | None
    seconds: float


def evaluation_keys(
    model_name: str, cache_key: str, inputs: Mapping[str, NDArray[np.float64]]
) -> list[str]:
    """The store key of each sample (row) of a batch of ``inputs``.

    A SHA-256 of the model name, its cache key, and each input's name and float64 bytes,
    inputs in sorted order; equal keys mean bit-identical inputs to the same model.
    """
    names = sorted(inputs)
    if not names:
        return []
    table = np.column_stack([np.asarray(inputs[n], dtype="<f8") for n in names])
    prefix = hashlib.sha256(json.dumps([model_name, cache_key, names]).encode()).digest()
    table = np.ascontiguousarray(table)
    return [hashlib.sha256(prefix + row.tobytes()).hexdigest() for row in table]


class EvaluationStore:
    """An SQLite store of model evaluations in a study's output directory.

    Parameters
    ----------
    path
        The database file (``<out>/evaluations.sqlite``).
    study_hash
        Hash of the study (:meth:`uqcore.study.config.StudyConfig.study_hash`); a store
        created for another study is refused.
    """

    def __init__(self, path: str | Path, study_hash: str) -> None:
        self.path = Path(path)
        self.study_hash = study_hash
        existed = self.path.exists() and self.path.stat().st_size > 0
        try:
            self._conn = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
            self._conn.execute("PRAGMA journal_mode=WAL")
            self._conn.execute("PRAGMA synchronous=FULL")
            if existed:
                self._check_existing()
            else:
                with self._transaction():
                    for statement in _SCHEMA.split(";"):
                        if statement.strip():
                            self._conn.execute(statement)
                    self._conn.executemany(
                        "INSERT INTO meta VALUES (?, ?)",
                        [
                            ("schema_version", SCHEMA_VERSION),
                            ("study_hash", study_hash),
                            ("created", repr(time.time())),
                        ],
                    )
        except sqlite3.DatabaseError as exc:
            self._damaged(exc)

    # -- opening -------------------------------------------------------------------------
    def _damaged(self, exc: Exception) -> None:
        raise UQInputError(
            "--resume",
            f"{self.path} is damaged or not a uqcore evaluation store ({exc})",
            "delete it to start afresh, or choose another --out",
        ) from None

    def _check_existing(self) -> None:
        check = self._conn.execute("PRAGMA quick_check").fetchone()[0]
        if check != "ok":
            self._damaged(RuntimeError(check))
        tables = {r[0] for r in self._conn.execute("SELECT name FROM sqlite_master")}
        if not {"meta", "evaluations"} <= tables:
            self._damaged(RuntimeError("missing tables"))
        meta = dict(self._conn.execute("SELECT key, value FROM meta").fetchall())
        if meta.get("schema_version") != SCHEMA_VERSION:
            self._damaged(RuntimeError(f"schema version {meta.get('schema_version')!r}"))
        if meta.get("study_hash") != self.study_hash:
            raise UQInputError(
                "--resume",
                f"the store {self.path} belongs to another study (hash "
                f"{meta.get('study_hash')}, this study {self.study_hash})",
                "resume with the original study and overrides, or choose another --out",
            )

    def _transaction(self):
        return _Transaction(self._conn)

    def close(self) -> None:
        self._conn.close()

    def __enter__(self) -> EvaluationStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- reading and writing -------------------------------------------------------------
    def __len__(self) -> int:
        return int(self._conn.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])

    def get(self, keys: Iterable[str]) -> dict[str, StoredEvaluation]:
        """The stored evaluations among ``keys`` (absent keys are left out)."""
        keys = list(dict.fromkeys(keys))
        found: dict[str, StoredEvaluation] = {}
        try:
            for start in range(0, len(keys), 500):
                chunk = keys[start : start + 500]
                marks = ",".join("?" * len(chunk))
                rows = self._conn.execute(
                    f"SELECT key, outputs, failure, seconds FROM evaluations WHERE key IN ({marks})",
                    chunk,
                )
                for key, outputs, failure, seconds in rows:
                    found[key] = decode_row(self.path, key, outputs, failure, seconds)
        except sqlite3.DatabaseError as exc:
            self._damaged(exc)
        return found

    def put(
        self,
        model_name: str,
        cache_key: str,
        keys: Sequence[str],
        inputs: Mapping[str, NDArray[np.float64]],
        outputs: Mapping[str, NDArray[np.float64]],
        failures: Mapping[int, str],
        seconds: float,
    ) -> None:
        """Write one evaluated batch in a single committed transaction.

        ``seconds`` is the batch's compute time, shared equally among its samples.
        """
        n = len(keys)
        per = float(seconds) / max(n, 1)
        now = time.time()
        rows = []
        for i, key in enumerate(keys):
            ins = {name: float(v[i]) for name, v in inputs.items()}
            outs = {name: float(v[i]) for name, v in outputs.items()}
            rows.append(
                (
                    key,
                    model_name,
                    cache_key,
                    json.dumps(ins),
                    json.dumps(outs),
                    failures.get(i),
                    per,
                    now,
                )
            )
        try:
            with self._transaction():
                self._conn.executemany(
                    "INSERT OR IGNORE INTO evaluations VALUES (?, ?, ?, ?, ?, ?, ?, ?)", rows
                )
        except sqlite3.DatabaseError as exc:
            self._damaged(exc)


def decode_row(path: Path, key: str, outputs: Any, failure: Any, seconds: Any) -> StoredEvaluation:
    """A stored row as a :class:`StoredEvaluation`; a damaged row is a one-line error.

    Outputs must be a JSON table of numbers, the failure None or text, the seconds a finite
    non-negative number (SQLite keeps whatever was written, text in a REAL column too).
    """

    def damaged(what: str) -> UQInputError:
        return UQInputError(
            "--resume",
            f"the stored evaluation {str(key)[:16]} in {path} is damaged ({what})",
            "the store is left as it is; run into another --out to start afresh",
        )

    try:
        values = json.loads(outputs) if isinstance(outputs, str) else None
    except (json.JSONDecodeError, RecursionError):
        values = None
    if not isinstance(values, dict) or not all(
        isinstance(k, str) and isinstance(v, (int, float)) and not isinstance(v, bool)
        for k, v in values.items()
    ):
        raise damaged("its outputs are not a table of numbers")
    if failure is not None and not isinstance(failure, str):
        raise damaged("its failure reason is not text")
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float)):
        raise damaged(f"its seconds are {seconds!r}, not a number")
    if not math.isfinite(seconds) or seconds < 0:
        raise damaged(f"its seconds are {seconds!r}")
    return StoredEvaluation({k: float(v) for k, v in values.items()}, failure, float(seconds))


class _Transaction:
    """BEGIN IMMEDIATE ... COMMIT, rolled back on any exception (Ctrl-C included)."""

    def __init__(self, conn: sqlite3.Connection) -> None:
        self.conn = conn

    def __enter__(self) -> None:
        self.conn.execute("BEGIN IMMEDIATE")

    def __exit__(self, exc_type: object, *rest: object) -> None:
        if exc_type is None:
            self.conn.execute("COMMIT")
        else:
            self.conn.execute("ROLLBACK")
