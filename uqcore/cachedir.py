"""The one cache directory: everything uqcore and its plugins keep between runs.

``$UQCORE_CACHE_DIR``, by default ``~/.cache/uqcore``, holds

- ``numba/``: numba's compiled kernels (``NUMBA_CACHE_DIR``, set by the delta-wing plugin
  before it imports numba), instead of ``__pycache__`` folders in the source tree;
- ``matplotlib/``: matplotlib's configuration and font cache (``MPLCONFIGDIR``);
- ``deltawing/``: the delta wing's plate modes and other precomputations.

A variable the user has set is never overridden. Nothing here is ever needed: deleting the
directory costs recomputation only.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ENV = "UQCORE_CACHE_DIR"


def cache_root() -> Path:
    """``$UQCORE_CACHE_DIR``, or ``~/.cache/uqcore`` when it is unset or empty."""
    root = os.environ.get(ENV) or os.path.join(os.path.expanduser("~"), ".cache", "uqcore")
    return Path(root)


def default_env(variable: str, subdir: str) -> None:
    """Set ``variable`` to ``<cache root>/<subdir>`` unless the user has set it."""
    if not os.environ.get(variable):
        os.environ[variable] = str(cache_root() / subdir)


def configure_environment() -> None:
    """Point matplotlib's config and cache into the cache directory (``MPLCONFIGDIR``).

    Called when :mod:`uqcore` is imported, before anything imports matplotlib; too late
    (and so skipped) once matplotlib is imported, and never over a value the user set.
    """
    if "matplotlib" not in sys.modules:
        default_env("MPLCONFIGDIR", "matplotlib")
