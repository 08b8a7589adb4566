"""Kill -9 at random moments, resume, and lose nothing, recompute nothing, change nothing.

Three chains of real ``uq run`` processes, one per executor (serial on ``hopf``, process
pool on ``jump``, Dask on ``ishigami``), each killed with SIGKILL several times at random
moments (a random delay, or a random number of stored rows) and resumed, some resumes with
another ``--batch-size``. After every kill: every row stored before it is still there, the
killed run stored only rows that were missing, and no worker of the killed run is left
alive. The final resume computes exactly ``total - stored`` rows, and its results.json
equals an uninterrupted serial run's with the timing fields removed
(:func:`_core_helpers.strip_timings`); the sample files are byte-identical.

``UQ_KILL_SEED`` replays the kill moments of a failed run (the seed is in every message).
"""

from __future__ import annotations

import json
import os
import random
import signal
import sqlite3
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest
from _core_helpers import strip_timings

HERE = Path(__file__).resolve().parent
CLI = HERE / "_kill_cli.py"

HOPF = """
[model]
name = "hopf"
options = { dt = 0.05, t_end = 10.0 }
[random]
thickness = { distribution = "normal", mean = 0.0016, std = 0.00008 }
[fixed]
velocity = [25.0, 27.0]
[design]
sampler = "lhs"
size = 8
seed = 1
[[surrogate]]
name = "quadratic"
[monte_carlo]
size = 200
sampler = "boxmuller"
seed = 2026
reference = true
[outputs]
names = ["rms_tip"]
levels = [0.1]
"""

JUMP = """
[model]
name = "jump"
[random]
x1 = { distribution = "normal", mean = 1.0, std = 0.1 }
x2 = { distribution = "normal", mean = 1.0, std = 0.1 }
[design]
sampler = "lhs"
size = 12
seed = 3
[[surrogate]]
name = "quadratic"
[monte_carlo]
size = 400
sampler = "random"
seed = 5
reference = true
[outputs]
levels = [0.5]
"""

ISHIGAMI = """
[model]
name = "ishigami"
[random]
x1 = { distribution = "uniform", lower = -3.141592653589793, upper = 3.141592653589793 }
x2 = { distribution = "uniform", lower = -3.141592653589793, upper = 3.141592653589793 }
x3 = { distribution = "uniform", lower = -3.141592653589793, upper = 3.141592653589793 }
[design]
sampler = "lhs"
size = 30
seed = 7
[[surrogate]]
name = "quadratic"
[monte_carlo]
size = 400
sampler = "random"
seed = 11
reference = true
[outputs]
levels = [10.0]
"""

# name, study, executor, batch size of each run (the last one completes): one kill per
# run before the last
CHAINS = [
    ("serial-hopf", HOPF, "serial", [5, 5, 7, 3, 5, 5]),
    ("process-jump", JUMP, "process", [4, 4, 6, 4]),
    ("dask-ishigami", ISHIGAMI, "dask", [4, 9, 4]),
]


def _keys(store: Path) -> set[str]:
    try:
        con = sqlite3.connect(f"file:{store}?mode=ro", uri=True, timeout=5)
        try:
            return {r[0] for r in con.execute("SELECT key FROM evaluations")}
        finally:
            con.close()
    except sqlite3.Error:
        return set()  # not created yet, or killed before its schema


def _tagged(tag: str) -> list[int]:
    """Live processes whose environment holds ``tag``: the run and all it started."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/environ", "rb") as fh:
                    if tag.encode() in fh.read():
                        found.append(int(entry))
            except OSError:
                pass
    return found


def _logged(log: Path) -> int:
    return sum(int(n) for n in log.read_text().split()) if log.exists() else 0


def main_rc(args) -> int:
    from uqcore.cli import main

    try:
        main([str(a) for a in args])
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


def _chain(tmp_path: Path, name: str, study: str, executor: str, sizes: list[int], seed: int):
    """Kill the runs of one chain, resume it to the end, compare with a clean run."""
    rng = random.Random(f"{seed}-{name}")
    where = f"[{name}, UQ_KILL_SEED={seed}]"
    study_file = tmp_path / f"{name}.toml"
    study_file.write_text(study)
    common = ["--no-figures", "-q"]
    clean, out = tmp_path / f"{name}-clean", tmp_path / name
    assert main_rc(["run", study_file, "--out", clean, "--executor", "serial", *common]) == 0
    total = len(_keys(clean / "evaluations.sqlite"))
    store = out / "evaluations.sqlite"
    kills, workers_seen = 0, 0
    for k, batch in enumerate(sizes):
        last = k == len(sizes) - 1
        tag = f"UQ_KILL_TAG_{uuid.uuid4().hex}"
        log = tmp_path / f"{name}-{k}.log"
        before = _keys(store)
        cmd = [sys.executable, str(CLI), "run", str(study_file), "--out", str(out)]
        cmd += ["--executor", executor, "--batch-size", str(batch), *common]
        cmd += ["--workers", "2"] if executor != "serial" else []
        cmd += ["--resume"] if k else []
        env = dict(os.environ, UQ_TEST_PUT_LOG=str(log), UQ_KILL_TAG=tag)
        proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if last:
            _, err = proc.communicate(timeout=300)
            assert proc.returncode == 0, f"{where} final resume: {err}"
            assert _logged(log) == total - len(before), f"{where} recomputed on resume"
            break
        # a random moment: after a random delay, or once a random share of the rest is in
        # (always the latter for the first kill: workers are up once rows are stored), or,
        # when too little is left to kill a run mid-way, during its start-up
        delay = rng.uniform(0.2, 3.0) if k and rng.random() < 0.5 else 1e9
        target = len(before) + max(1, int(rng.uniform(0.05, 0.5) * (total - len(before))))
        if total - len(before) <= 4 * batch:
            delay = rng.uniform(0.05, 0.3)
        start = time.monotonic()
        while proc.poll() is None and time.monotonic() - start < min(delay, 120):
            if len(_keys(store)) >= target:
                break
            time.sleep(0.01)
        assert proc.poll() is None, f"{where} run {k} ended before its kill: {proc.stderr.read()}"
        workers_seen = max(workers_seen, len(_tagged(tag)) - 1)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        kills += 1
        after = _keys(store)
        assert before <= after, f"{where} kill {k}: stored rows lost"
        new, logged = len(after) - len(before), _logged(log)
        assert new <= logged <= new + batch, f"{where} kill {k}: {logged} computed, {new} new"
        deadline = time.monotonic() + 10
        while _tagged(tag) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _tagged(tag), f"{where} kill {k}: processes left alive: {_tagged(tag)}"
    assert len(_keys(store)) == total
    if executor != "serial":
        assert workers_seen >= 1, f"{where} never killed a run with live workers"
    a = json.loads((out / "results.json").read_text())
    b = json.loads((clean / "results.json").read_text())
    assert strip_timings(a) == strip_timings(b), where
    for csv in sorted(clean.glob("*.csv")):
        assert (out / csv.name).read_bytes() == csv.read_bytes(), f"{where} {csv.name}"
    return kills


def _seed() -> int:
    return int(os.environ.get("UQ_KILL_SEED") or random.SystemRandom().randrange(10**6))


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs Linux /proc")
def test_kill_9_at_random_moments_loses_and_recomputes_nothing(tmp_path):
    pytest.importorskip("dask.distributed")
    seed = _seed()
    kills = sum(_chain(tmp_path, *chain, seed=seed) for chain in CHAINS)
    assert kills >= 10


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="needs Linux /proc")
def test_kill_9_many_times(tmp_path):
    """The long variant: 30 kills per executor."""
    pytest.importorskip("dask.distributed")
    seed = _seed()
    kills = 0
    for name, study, executor, sizes in CHAINS:
        many = [sizes[(i * 7) % len(sizes)] for i in range(30)] + [sizes[-1]]
        kills += _chain(tmp_path, name, study, executor, many, seed=seed)
    assert kills >= 90
