"""Kill -9 in the middle of a run, resume, and get the uninterrupted results bit for bit."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

from _core_helpers import strip_timings

from uqcore.study.config import parse_study

HERE = Path(__file__).resolve().parent
CLI = HERE / "_core_cli.py"

STUDY = """
[model]
name = "core-step"

[random]
x = { distribution = "normal", mean = 1.0, std = 0.2 }

[fixed]
velocity = [1.0, 1.2]

[design]
sampler = "core-normal"
size = 8
seed = 1

[[surrogate]]
name = "core-poly"

[monte_carlo]
sampler = "core-normal"
size = 400
seed = 2
reference = true

[outputs]
levels = [0.3]

[run]
executor = "serial"
batch_size = 10
figures = false
"""


def _uq(args, env_extra, **kw):
    env = dict(os.environ, **env_extra)
    return subprocess.Popen(
        [sys.executable, str(CLI), *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


def _stored(path: Path) -> int:
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=5)
        try:
            return con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
        finally:
            con.close()
    except sqlite3.Error:
        return 0


def test_kill_9_then_resume_recomputes_nothing_and_matches(tmp_path, monkeypatch):
    study_file = tmp_path / "study.toml"
    study_file.write_text(STUDY)
    n_total = 2 * (1 + 8 + 400)  # per case: mean point, training design, reference
    killed, clean = tmp_path / "killed", tmp_path / "clean"

    # the run to kill, in a real process: 0.03 s per batch of 10
    proc = _uq(["run", str(study_file), "--out", str(killed), "-q"], {"CORE_SLEEP": "0.03"})
    # meanwhile an uninterrupted run, fast, in this process
    assert main_rc(["run", str(study_file), "--out", str(clean), "-q"]) == 0
    store = killed / "evaluations.sqlite"
    deadline = time.time() + 60
    while _stored(store) < 250 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    assert proc.poll() is None, "the run finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert not (killed / "results.json").exists()
    n_stored = _stored(store)
    assert 250 <= n_stored < n_total

    log = tmp_path / "evaluated.log"
    monkeypatch.setenv("CORE_LOG", str(log))
    assert main_rc(["run", str(study_file), "--out", str(killed), "--resume", "-q"]) == 0
    evaluated = sum(int(n) for n in log.read_text().split())
    assert evaluated == n_total - n_stored  # nothing stored was computed again
    assert _stored(store) == n_total

    a = json.loads((killed / "results.json").read_text())
    b = json.loads((clean / "results.json").read_text())
    assert a["study_hash"] == parse_study_hash(study_file)
    assert strip_timings(a) == strip_timings(b)
    for name in ("samples_velocity=1.csv", "samples_velocity=1.2.csv", "training_velocity=1.2.csv"):
        assert (killed / name).read_text() == (clean / name).read_text()


def main_rc(args) -> int:
    from uqcore.cli import main

    try:
        main(args)
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


def parse_study_hash(path: Path) -> str:
    import tomllib

    return parse_study(tomllib.loads(path.read_text())).study_hash()


def test_ctrl_c_leaves_a_consistent_store(tmp_path, monkeypatch, capsys):
    import uqcore.executors as ex

    study_file = tmp_path / "study.toml"
    study_file.write_text(STUDY)
    real = ex.evaluate_batch
    calls = []

    def interrupted(spec, inputs):
        calls.append(len(next(iter(inputs.values()))))
        if len(calls) == 7:
            raise KeyboardInterrupt
        return real(spec, inputs)

    monkeypatch.setattr(ex, "evaluate_batch", interrupted)
    out = tmp_path / "o"
    assert main_rc(["run", str(study_file), "--out", str(out), "-q"]) == 130
    assert "--resume" in capsys.readouterr().err
    assert _stored(out / "evaluations.sqlite") == sum(calls[:6])  # whole batches only
    monkeypatch.setattr(ex, "evaluate_batch", real)
    assert main_rc(["run", str(study_file), "--out", str(out), "--resume", "-q"]) == 0
    assert main_rc(["run", str(study_file), "--out", str(tmp_path / "c"), "-q"]) == 0
    a = json.loads((out / "results.json").read_text())
    b = json.loads((tmp_path / "c" / "results.json").read_text())
    assert strip_timings(a) == strip_timings(b)
