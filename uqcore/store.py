"""The evaluation store: every full-model evaluation of a study, kept in SQLite.

Each evaluation is keyed by the model name, the version of the distribution (package)
that registered the model, :meth:`uqcore.model.Model.cache_key` (class and options) and
the exact input values (a SHA-256 of their float64 bytes, inputs sorted by name), and
holds the outputs, the failure reason if the model reported one, the compute seconds the
sample cost, and a checksum over all of these, verified whenever a row is read back. A
batch is written in one committed transaction as soon as it completes, so a run killed at
any moment leaves only whole batches behind; the journal is SQLite's write-ahead log (WAL)
with ``synchronous=FULL``.

One writer per run directory: the store holds an exclusive ``flock`` on
``<directory>/uq.lock`` (which names the holder's process id) while it is open, so a
second ``uq run --resume`` of the same directory is refused; the operating system drops
the lock when its holder dies, ``kill -9`` included.

The store also records the hash of the study that made it. Opening it for another study,
a file that is not a uqcore store, or one whose rows fail their checksums raises
:class:`StoreError` (a :class:`~uqcore.errors.UQInputError`): stored numbers are never
reused silently. A directory or file that cannot be written is reported as exactly that,
and a file with no tables yet (a run killed while creating it) is a fresh store.
"""

from __future__ import annotations

import errno
import hashlib
import importlib.metadata
import json
import os
import sqlite3
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from uqcore.errors import UQInputError

STORE_NAME = "evaluations.sqlite"
LOCK_NAME = "uq.lock"
SCHEMA_VERSION = "2"
_VERSIONS_KEY = "model_versions:"  # meta key prefix: + model name -> JSON list of versions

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
    created REAL NOT NULL,
    checksum TEXT NOT NULL
);
"""


class StoreError(UQInputError):
    """The evaluation store cannot be used as it is: permissions, another writer, damage.

    ``field`` is the store's file or directory, so the one-line message names it.
    """


@dataclass(frozen=True)
class StoredEvaluation:
    """One stored evaluation: outputs by name (NaN when failed), failure reason, seconds."""

    outputs: dict[str, float]
    failure: str | None
    seconds: float


def model_version(model_name: str) -> str:
    """``package==version`` of the distribution that registered ``model_name``.

    Part of every store key, so a resume after an upgrade of the model's package never
    reuses evaluations of the old code. Empty for a model no plugin registers (tests), and
    ``package`` alone for one registered by a package that is not installed as a
    distribution.
    """
    from uqcore.errors import UnknownPluginError
    from uqcore.plugins import get_registry

    try:
        package = get_registry().get("model", model_name).package
    except UnknownPluginError:
        return ""
    try:
        return f"{package}=={importlib.metadata.version(package)}"
    except (importlib.metadata.PackageNotFoundError, ValueError):
        return package


def evaluation_keys(
    model_name: str,
    cache_key: str,
    inputs: Mapping[str, NDArray[np.float64]],
    version: str | None = None,
) -> list[str]:
    """The store key of each sample (row) of a batch of ``inputs``.

    A SHA-256 of the model name, its package's version (``version``, by default
    :func:`model_version`), its cache key, and each input's name and float64 bytes,
    inputs in sorted order; equal keys mean bit-identical inputs to the same model code.
    """
    names = sorted(inputs)
    if not names:
        return []
    if version is None:
        version = model_version(model_name)
    table = np.column_stack([np.asarray(inputs[n], dtype="<f8") for n in names])
    prefix = hashlib.sha256(json.dumps([model_name, version, cache_key, names]).encode()).digest()
    table = np.ascontiguousarray(table)
    return [hashlib.sha256(prefix + row.tobytes()).hexdigest() for row in table]


def row_checksum(key: str, outputs: str, failure: str | None, seconds: float) -> str:
    """SHA-256 over a row's key and its exact stored outputs text, failure and seconds."""
    text = json.dumps([key, outputs, failure, float(seconds).hex()])
    return hashlib.sha256(text.encode()).hexdigest()


def _identity(path: Path) -> tuple[int, int] | None:
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    return (st.st_dev, st.st_ino)


class RunLock:
    """An exclusive ``flock`` on ``<directory>/uq.lock``, which holds the owner's pid.

    The operating system releases it when the holder exits or is killed, so a stale lock
    file never blocks a later run. Readers (``uq report``) take no lock. Where there is
    no ``flock`` (Windows) the pid is written and nothing is enforced.
    """

    def __init__(self, directory: str | Path) -> None:
        self.path = Path(directory) / LOCK_NAME
        self._fd: int | None = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        if sys.platform != "win32":
            import fcntl

            try:
                fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                holder = os.read(self._fd, 64).decode(errors="replace").strip() or "?"
                os.close(self._fd)
                self._fd = None
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise
                raise StoreError(
                    str(Path(directory)),
                    f"in use by another uq run (process {holder})",
                    "wait for it to finish or stop it; two writers would compute the same "
                    "evaluations twice",
                ) from None
        os.ftruncate(self._fd, 0)
        os.write(self._fd, f"{os.getpid()}\n".encode())

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing the descriptor drops the flock
            self._fd = None


def _writable(path: Path) -> None:
    """Refuse, naming it, a store directory or file this process cannot write."""
    directory = path.parent
    if not directory.is_dir():
        raise StoreError(str(directory), "directory does not exist", "check the --out path")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise StoreError(str(directory), "directory is not writable", "check its permissions")
    if path.exists() and not os.access(path, os.R_OK | os.W_OK):
        raise StoreError(str(path), "file is not writable", "check its permissions")


def unstarted(directory: str | Path) -> bool:
    """True if ``directory`` holds nothing but a lock file and a store with no tables yet.

    That is what a run killed while creating its store leaves; a fresh run (or a resume)
    may start there afresh, nothing was computed.
    """
    directory = Path(directory)
    names = {p.name for p in directory.iterdir()}
    allowed = {LOCK_NAME, STORE_NAME, *(STORE_NAME + s for s in ("-wal", "-shm", "-journal"))}
    if not names or not names <= allowed:
        return False
    if STORE_NAME not in names:
        return True
    try:
        conn = sqlite3.connect(directory / STORE_NAME, timeout=5.0)
        try:
            return not conn.execute("SELECT name FROM sqlite_master").fetchall()
        finally:
            conn.close()
    except sqlite3.Error:
        return False


class EvaluationStore:
    """An SQLite store of model evaluations in a study's output directory.

    Parameters
    ----------
    path
        The database file (``<out>/evaluations.sqlite``).
    study_hash
        Hash of the study (:meth:`uqcore.study.config.StudyConfig.study_hash`); a store
        created for another study is refused.
    lock
        Hold the run directory's lock (:class:`RunLock`) while open; the default.
    """

    def __init__(self, path: str | Path, study_hash: str, lock: bool = True) -> None:
        self.path = Path(path)
        self.study_hash = study_hash
        self._conn: sqlite3.Connection | None = None
        self._lock: RunLock | None = None
        self._versions: set[tuple[str, str]] = set()  # (model, version) recorded in meta
        _writable(self.path)
        if lock:
            try:
                self._lock = RunLock(self.path.parent)
            except PermissionError:
                raise StoreError(
                    str(self.path.parent), "directory is not writable", "check its permissions"
                ) from None
        try:
            self._open()
        except BaseException:
            self.close()
            raise

    # -- opening -------------------------------------------------------------------------
    def _open(self) -> None:
        try:
            self._conn = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
            self._conn.execute("PRAGMA journal_mode=WAL")
            self._conn.execute("PRAGMA synchronous=FULL")
            if self._tables():
                self._check_existing()
            else:  # a new file, or one killed before its schema was committed
                self._create()
        except sqlite3.OperationalError as exc:  # permissions, disk full, locked: not damage
            self._unusable(exc)
        except sqlite3.DatabaseError as exc:
            self._damaged(exc)
        self._identity = _identity(self.path)

    def _tables(self) -> set[str]:
        assert self._conn is not None
        return {r[0] for r in self._conn.execute("SELECT name FROM sqlite_master")}

    def _create(self) -> None:
        assert self._conn is not None
        with self._transaction():
            for statement in _SCHEMA.split(";"):
                if statement.strip():
                    self._conn.execute(statement)
            self._conn.executemany(
                "INSERT INTO meta VALUES (?, ?)",
                [
                    ("schema_version", SCHEMA_VERSION),
                    ("study_hash", self.study_hash),
                    ("created", repr(time.time())),
                ],
            )

    def _unusable(self, exc: Exception) -> None:
        text = str(exc)
        if "readonly" in text or "unable to open" in text:
            raise StoreError(
                str(self.path), f"cannot be written ({text})", "check its permissions"
            ) from None
        raise StoreError(
            str(self.path), f"cannot be used ({text})", "check the disk and the file's permissions"
        ) from None

    def _damaged(self, exc: Exception) -> None:
        raise StoreError(
            str(self.path),
            f"is damaged or not a uqcore evaluation store ({exc})",
            "move it aside to keep it and choose another --out",
        ) from None

    def _check_existing(self) -> None:
        assert self._conn is not None
        check = self._conn.execute("PRAGMA quick_check").fetchone()[0]
        if check != "ok":
            self._damaged(RuntimeError(check))
        if not {"meta", "evaluations"} <= self._tables():
            self._damaged(RuntimeError("missing tables"))
        meta = dict(self._conn.execute("SELECT key, value FROM meta").fetchall())
        version = meta.get("schema_version")
        if version != SCHEMA_VERSION:
            raise StoreError(
                str(self.path),
                f"was written by another uqcore version (store schema {version}, this "
                f"version reads {SCHEMA_VERSION})",
                "run with that uqcore version, or choose another --out",
            )
        if meta.get("study_hash") != self.study_hash:
            raise StoreError(
                "--resume",
                f"the store {self.path} belongs to another study (hash "
                f"{meta.get('study_hash')}, this study {self.study_hash})",
                "resume with the original study and overrides, or choose another --out",
            )

    def _transaction(self):
        assert self._conn is not None
        return _Transaction(self._conn)

    def close(self) -> None:
        if self._conn is not None:
            self._conn.close()
            self._conn = None
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def __enter__(self) -> EvaluationStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- reading and writing -------------------------------------------------------------
    def __len__(self) -> int:
        assert self._conn is not None
        return int(self._conn.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])

    def get(self, keys: Iterable[str]) -> dict[str, StoredEvaluation]:
        """The stored evaluations among ``keys`` (absent keys are left out).

        Every row read is checked against its checksum; rows that fail it (changed outside
        uqcore) are a :class:`StoreError` naming the store and how many rows fail.
        """
        assert self._conn is not None
        keys = list(dict.fromkeys(keys))
        found: dict[str, StoredEvaluation] = {}
        bad = 0
        try:
            for start in range(0, len(keys), 500):
                chunk = keys[start : start + 500]
                marks = ",".join("?" * len(chunk))
                rows = self._conn.execute(
                    "SELECT key, outputs, failure, seconds, checksum FROM evaluations "
                    f"WHERE key IN ({marks})",
                    chunk,
                )
                for key, outputs, failure, seconds, checksum in rows:
                    row = _verified(key, outputs, failure, seconds, checksum)
                    if row is None:
                        bad += 1
                    else:
                        found[key] = row
        except sqlite3.OperationalError as exc:
            self._unusable(exc)
        except sqlite3.DatabaseError as exc:
            self._damaged(exc)
        if bad:
            raise StoreError(
                str(self.path),
                f"{bad} stored evaluation(s) fail their checksum (changed outside uqcore); "
                "none was used",
                "move the store aside to keep it and rerun into a new --out",
            )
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
        version: str | None = None,
    ) -> None:
        """Write one evaluated batch in a single committed transaction.

        ``seconds`` is the batch's compute time, shared equally among its samples. A store
        file deleted or replaced since it was opened is a :class:`StoreError`, not a write
        into an unlinked file. ``version``, the model package's version that the keys were
        made with (default :func:`model_version`), is recorded in the meta table
        (:meth:`versions`).
        """
        assert self._conn is not None
        if version is None:
            version = model_version(model_name)
        n = len(keys)
        per = float(seconds) / max(n, 1)
        now = time.time()
        rows = []
        for i, key in enumerate(keys):
            ins = {name: float(v[i]) for name, v in inputs.items()}
            outs = json.dumps({name: float(v[i]) for name, v in outputs.items()})
            failure = failures.get(i)
            rows.append(
                (
                    key,
                    model_name,
                    cache_key,
                    json.dumps(ins),
                    outs,
                    failure,
                    per,
                    now,
                    row_checksum(key, outs, failure, per),
                )
            )
        try:
            with self._transaction():
                if _identity(self.path) != self._identity:
                    raise StoreError(
                        str(self.path),
                        "was deleted or replaced during the run; the run stopped before "
                        "writing into a file nobody can read",
                        "put the store back and rerun with --resume, or rerun into a new --out",
                    )
                self._conn.executemany(
                    "INSERT OR IGNORE INTO evaluations VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)", rows
                )
                if (model_name, version) not in self._versions:
                    recorded = self.versions(model_name)
                    if version not in recorded:
                        self._conn.execute(
                            "INSERT OR REPLACE INTO meta VALUES (?, ?)",
                            (_VERSIONS_KEY + model_name, json.dumps([*recorded, version])),
                        )
        except sqlite3.OperationalError as exc:
            self._unusable(exc)
        except sqlite3.DatabaseError as exc:
            self._damaged(exc)
        self._versions.add((model_name, version))  # committed

    def versions(self, model_name: str) -> list[str]:
        """The versions of ``model_name``'s package (:func:`model_version`) whose
        evaluations this store holds, oldest first; empty for a store that predates
        recording them."""
        assert self._conn is not None
        row = self._conn.execute(
            "SELECT value FROM meta WHERE key = ?", (_VERSIONS_KEY + model_name,)
        ).fetchone()
        try:
            recorded = json.loads(row[0]) if row else []
        except (TypeError, ValueError):
            return []
        return [v for v in recorded if isinstance(v, str)] if isinstance(recorded, list) else []

    def stale_versions(self, model_name: str, version: str | None = None) -> list[str]:
        """The recorded versions of ``model_name``'s package when none of them is
        ``version`` (default: the installed one): then no stored evaluation of that model
        can be reused (the version is part of every key) and a resume computes them all
        anew. Empty when some can be reused, or when the store cannot tell."""
        if version is None:
            version = model_version(model_name)
        recorded = self.versions(model_name)
        return [] if version in recorded else recorded


def _verified(
    key: str, outputs: object, failure: object, seconds: object, checksum: object
) -> StoredEvaluation | None:
    """The row as a :class:`StoredEvaluation`, or None if it fails its checksum or types."""
    if not (
        isinstance(outputs, str)
        and isinstance(seconds, float)
        and (failure is None or isinstance(failure, str))
        and checksum == row_checksum(key, outputs, failure, seconds)
    ):
        return None
    try:
        values = json.loads(outputs)
    except ValueError:
        return None
    if not isinstance(values, dict) or not all(
        isinstance(v, float | int) and not isinstance(v, bool) for v in values.values()
    ):
        return None
    return StoredEvaluation({k: float(v) for k, v in values.items()}, failure, seconds)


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
