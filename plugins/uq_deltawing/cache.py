"""Disk and memory cache of deterministic precomputations, keyed by their inputs.

A key is a JSON-able dict; its SHA-256 names an ``.npz`` file under
``$UQCORE_CACHE_DIR/deltawing`` (default ``~/.cache/uqcore/deltawing``). Files are written
to a temporary name in the same folder and moved into place with ``os.replace``, which is
atomic, so concurrent processes never read a partial file (at worst two compute the same
entry and the last rename wins with identical content).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from uqcore.cachedir import cache_root

_MEMO: dict[str, dict[str, NDArray]] = {}


def cache_dir() -> Path:
    """The cache folder: ``deltawing/`` in :func:`uqcore.cachedir.cache_root`."""
    return cache_root() / "deltawing"


def key_hash(key: dict) -> str:
    """Stable hash of a JSON-able key (sorted keys, repr of floats)."""
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:32]


def _load(path: Path) -> dict[str, NDArray] | None:
    try:
        with np.load(path, allow_pickle=False) as f:
            return {k: f[k] for k in f.files}
    except (OSError, ValueError, EOFError):
        return None  # missing or unreadable (e.g. truncated by a crash): recompute


def _save(path: Path, data: dict[str, NDArray]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def cached(key: dict, compute: Callable[[], dict[str, NDArray]]) -> dict[str, NDArray]:
    """Return ``compute()`` for ``key``, from memory, disk, or by computing and storing it.

    Keys include the cache folder in the memo, so changing ``UQCORE_CACHE_DIR`` (tests do)
    never serves an entry from another folder. A read-only cache folder only disables the
    disk layer.
    """
    path = cache_dir() / f"{key_hash(key)}.npz"
    memo_key = str(path)
    if memo_key in _MEMO:
        return _MEMO[memo_key]
    data = _load(path)
    if data is None:
        data = {k: np.asarray(v) for k, v in compute().items()}
        try:
            _save(path, data)
        except OSError:
            pass
    _MEMO[memo_key] = data
    return data


def clear_memory() -> None:
    """Forget the in-memory entries (the disk files stay)."""
    _MEMO.clear()
