"""Every cache under one directory, ``$UQCORE_CACHE_DIR``, none in the source tree."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

PROBE = """
import json, uqcore, uq_deltawing.cache, numba, matplotlib
print(json.dumps({
    "numba": numba.config.CACHE_DIR,
    "mpl_config": matplotlib.get_configdir(),
    "mpl_cache": matplotlib.get_cachedir(),
    "deltawing": str(uq_deltawing.cache.cache_dir()),
}))
"""


def _probe(env_changes: dict[str, str | None]) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "MPLCONFIGDIR")}
    for key, value in env_changes.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = value
    out = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_numba_matplotlib_and_plate_modes_share_the_cache_dir(tmp_path):
    root = tmp_path / "cache"
    got = _probe({"UQCORE_CACHE_DIR": str(root)})
    assert got == {
        "numba": str(root / "numba"),
        "mpl_config": str(root / "matplotlib"),
        "mpl_cache": str(root / "matplotlib"),
        "deltawing": str(root / "deltawing"),
    }
    assert not any(str(v).startswith(str(ROOT)) for v in got.values())


def test_the_default_is_home_cache_uqcore(tmp_path):
    got = _probe({"UQCORE_CACHE_DIR": None, "HOME": str(tmp_path)})
    assert got["numba"] == str(tmp_path / ".cache" / "uqcore" / "numba")
    assert got["mpl_config"] == str(tmp_path / ".cache" / "uqcore" / "matplotlib")


def test_variables_the_user_set_are_kept(tmp_path):
    mine = {"NUMBA_CACHE_DIR": str(tmp_path / "n"), "MPLCONFIGDIR": str(tmp_path / "m")}
    got = _probe({"UQCORE_CACHE_DIR": str(tmp_path / "cache"), **mine})
    assert got["numba"] == mine["NUMBA_CACHE_DIR"]
    assert got["mpl_config"] == mine["MPLCONFIGDIR"]
    assert got["deltawing"] == str(tmp_path / "cache" / "deltawing")
