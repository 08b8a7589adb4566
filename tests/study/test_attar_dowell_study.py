"""The flagship studies: the example files are valid, and a reduced delta-wing study gives
bit-identical results on a 2-worker Dask LocalCluster and in a serial run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from uqcore.executors import DaskExecutor, SerialExecutor
from uqcore.study import build_plan
from uqcore.study.config import load_study
from uqcore.study.runner import run_study

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TIMING_KEYS = {"seconds", "timings", "run", "wall"}

# A small, fast version of the 1-D study: 2 speeds either side of onset, 0.6 s runs,
# 24 Monte Carlo realizations on the full model.
REDUCED = [
    "fixed.velocity=[25.0, 31.0]",
    "model.options.sim_time=0.6",
    "monte_carlo.size=24",
    "run.figures=false",
    "run.batch_size=7",
]


def _strip(value):
    if isinstance(value, dict):
        return {k: _strip(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [_strip(v) for v in value]
    return value


@pytest.mark.parametrize(
    "name", ["attar_dowell_1d.toml", "attar_dowell_2d.toml", "attar_dowell_highfidelity.toml"]
)
def test_example_studies_validate(name):
    study = load_study(EXAMPLES / name)
    plan = build_plan(study, None)
    assert plan.outputs == ("rms_tip",)
    assert [c["velocity"] for c in study.cases()] == [23.0, 25.0, 27.0, 29.0, 31.0]
    assert study.monte_carlo.size == 5000 and study.monte_carlo.reference


def test_paper_budgets():
    one = load_study(EXAMPLES / "attar_dowell_1d.toml")
    two = load_study(EXAMPLES / "attar_dowell_2d.toml")
    for study, n in ((one, 8), (two, 15)):
        designs = build_plan(study, None).designs
        assert len(designs[0].x) == n and designs[0].owner is None  # the "inspection" budget
        lhs = [d for d in designs if d.owner and "lhs" in d.owner]
        assert lhs and all(len(d.x) == n for d in lhs)


def test_dask_local_cluster_matches_serial_bit_for_bit(tmp_path):
    study = load_study(EXAMPLES / "attar_dowell_1d.toml", REDUCED)
    runs = {}
    for name, make in (("serial", SerialExecutor), ("dask", lambda: DaskExecutor(workers=2))):
        executor = make()
        try:
            run_study(study, tmp_path / name, executor=executor)
        finally:
            executor.close()
        runs[name] = json.loads((tmp_path / name / "results.json").read_text())
    assert _strip(runs["dask"]) == _strip(runs["serial"])
    for label in ("velocity=25", "velocity=31"):
        csv = [(tmp_path / n / f"samples_{label}.csv").read_text() for n in runs]
        assert csv[0] == csv[1]
    full = runs["serial"]["cases"][1]["methods"]["full"]
    assert full["n_model_evaluations"] == 24
    assert full["stats"]["rms_tip"]["mean"] > 0.01  # above onset at 31 m/s
