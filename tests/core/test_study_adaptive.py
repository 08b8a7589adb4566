"""Adaptive (sequential) designs in the study runner, and the surrogate's own error.

The rounds of an adaptive design: suggested among the Monte Carlo inputs not yet run,
recorded with their round in results.json and the training CSV, byte-identical across
batch sizes, executors and resumes (kill -9 in the middle of the rounds included), and
refused in one line where they cannot work.
"""

from __future__ import annotations

import json
import os
import signal
import time

import numpy as np
import pytest
from _core_helpers import step_study, strip_timings
from _core_plugin import CorePoly, CoreStep
from test_study_resume import _stored, _uq, main_rc

from uqcore.cli import _summary
from uqcore.errors import UQInputError
from uqcore.study import build_plan, parse_study, run_study
from uqcore.study.adaptive import not_in
from uqcore.study.config import dumps_toml
from uqcore.study.results import read_csv

ADAPTIVE = {"strategy": "adaptive", "initial": {"sampler": "lhs", "size": 6, "seed": 3},
            "size": 9, "batch": 2}  # fmt: skip


def onset_study(**changes):
    """The supercritical onset (exact answer known) with fixed and adaptive designs."""
    raw = {
        "model": {"name": "supercritical-onset"},
        "random": {"x1": {"distribution": "normal", "mean": 1.0, "std": 0.1}},
        "design": {"sampler": "lhs", "size": 9, "seed": 3},
        "surrogate": [
            {"name": "two-region-quadratic", "label": "fixed", "cross_validation": "none"},
            {
                "name": "two-region-quadratic",
                "label": "adaptive",
                "design": ADAPTIVE,
                "cross_validation": "none",
            },
            {
                "name": "two-region-quadratic",
                "label": "exceedance",
                "params": {"region2_model": "gp", "acquisition": "exceedance"},
                "design": ADAPTIVE,
                "cross_validation": "none",
            },
            {
                "name": "gp",
                "label": "gp",
                "design": {**ADAPTIVE, "batch": 1},
                "params": {"n_restarts_optimizer": 0},
                "cross_validation": "none",
            },
        ],
        "monte_carlo": {"size": 600, "seed": 5, "reference": True},
        "outputs": {"levels": [0.5, 1.0]},
        "run": {"executor": "serial", "batch_size": 16, "figures": False},
    }
    raw.update(changes)
    return raw


@pytest.fixture(scope="module")
def onset_run(tmp_path_factory, core_plugin):
    """The onset study run once: its output directory and results."""
    out = tmp_path_factory.mktemp("onset") / "o"
    return out, run_study(parse_study(onset_study()), out)


def test_adaptive_rounds_are_monte_carlo_points_recorded_with_their_round(onset_run):
    out, res = onset_run
    plan = build_plan(parse_study(onset_study()), None)
    case = res["cases"][0]
    ad = case["methods"]["adaptive"]
    tr = ad["training"]
    assert tr["round"] == [0] * 6 + [1, 1, 2]  # batch 2, then the one run left
    assert ad["n_model_evaluations"] == 9 and ad["n_training_points"] == 9
    assert ad["adaptive_design"] == {"strategy": "adaptive", "output": "y", "levels": [0.5, 1.0],
                                     "size": 9, "batch": 2, "n_initial": 6, "n_rounds": 2}  # fmt: skip
    x = np.array(tr["inputs"]["x1"])
    assert np.array_equal(x[:6], plan.design("surrogate.adaptive.design").x[:, 0])
    suggested = x[6:]
    assert len(set(suggested)) == 3 and not set(suggested) & set(x[:6])
    assert set(suggested) <= set(plan.x_mc[:, 0])  # candidates: the Monte Carlo inputs
    # the runs were made where the model's outputs are: the stored outputs are the model's
    model = plan.model
    assert np.array_equal(tr["outputs"]["y"], model.evaluate({"x1": x})["y"])
    assert case["methods"]["gp"]["training"]["round"] == [0] * 6 + [1, 2, 3]
    csv = read_csv(out / ad["training_file"])
    assert np.array_equal(csv["round"], tr["round"]) and np.array_equal(csv["x1"], x)


@pytest.mark.filterwarnings("ignore:region 2 has only")
def test_each_round_is_the_surrogates_suggestion_among_the_points_not_yet_run(onset_run):
    """Round by round, the runner's points are what ``Surrogate.suggest`` gives for the
    runs so far, the Monte Carlo inputs not yet run as candidates and the study's levels."""
    res = onset_run[1]
    plan = build_plan(parse_study(onset_study()), None)
    sur = next(s for s in plan.surrogates if s.label == "adaptive")
    tr = res["cases"][0]["methods"]["adaptive"]["training"]
    x = np.array(tr["inputs"]["x1"])[:, None]
    y = np.array(tr["outputs"]["y"])
    rounds = np.array(tr["round"])
    for r in (1, 2):
        run, new = x[rounds < r], x[rounds == r]
        pool = np.flatnonzero(not_in(plan.x_mc, run))
        idx = sur.fresh().suggest(run, y[rounds < r], plan.x_mc[pool], len(new), [0.5, 1.0])
        assert np.array_equal(plan.x_mc[pool[idx]], new)


def test_results_are_byte_identical_across_batches_executors_and_resume(tmp_path):
    study = parse_study(onset_study())
    run_study(study, tmp_path / "a")
    first = (tmp_path / "a" / "results.json").read_bytes()
    run_study(study.with_run(batch_size=1), tmp_path / "b")
    assert (tmp_path / "b" / "results.json").read_bytes() == first
    run_study(study.with_run(executor="process", workers=2, batch_size=2), tmp_path / "c")
    assert (tmp_path / "c" / "results.json").read_bytes() == first
    from uqcore.executors import DaskExecutor

    dask = DaskExecutor(workers=2)
    try:
        run_study(study.with_run(batch_size=3), tmp_path / "d", executor=dask)
    finally:
        dask.close()
    assert (tmp_path / "d" / "results.json").read_bytes() == first
    run_study(study.with_run(batch_size=5), tmp_path / "a", resume=True)
    assert (tmp_path / "a" / "results.json").read_bytes() == first
    for name in (
        "training_adaptive.csv",
        "training_exceedance.csv",
        "training_gp.csv",
        "samples.csv",
    ):
        assert (tmp_path / "c" / name).read_bytes() == (tmp_path / "a" / name).read_bytes()


KILL_STUDY = step_study(
    design={
        "strategy": "adaptive",
        "initial": {"sampler": "core-normal", "size": 6, "seed": 1},
        "size": 16,
        "batch": 1,
    },  # fmt: skip
    surrogate=[{"name": "two-region-quadratic", "cross_validation": "none"}],
    monte_carlo={"sampler": "core-normal", "size": 120, "seed": 2, "reference": True},
    run={"executor": "serial", "batch_size": 10, "figures": False},
)


def test_kill_9_in_the_rounds_then_resume_recomputes_nothing_and_matches(tmp_path, monkeypatch):
    study_file = tmp_path / "study.toml"
    study_file.write_text(dumps_toml(KILL_STUDY))
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    proc = _uq(["run", str(study_file), "--out", str(killed), "-q"], {"CORE_SLEEP": "0.15"})
    prefetched = 2 * (1 + 6)  # both cases' mean point and initial design, in one pass
    store = killed / "evaluations.sqlite"
    deadline = time.time() + 60
    while _stored(store) < prefetched + 3 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    assert proc.poll() is None, "the run finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    n_stored = _stored(store)
    assert prefetched + 3 <= n_stored < prefetched + 10, "not killed in the first case's rounds"
    assert not (killed / "results.json").exists()
    assert main_rc(["run", str(study_file), "--out", str(clean), "-q"]) == 0
    n_total = _stored(clean / "evaluations.sqlite")

    log = tmp_path / "evaluated.log"
    monkeypatch.setenv("CORE_LOG", str(log))
    assert main_rc(["run", str(study_file), "--out", str(killed), "--resume", "-q"]) == 0
    evaluated = sum(int(n) for n in log.read_text().split())
    assert evaluated == n_total - n_stored  # nothing stored was computed again
    assert (killed / "results.json").read_bytes() == (clean / "results.json").read_bytes()
    a = json.loads((killed / "results.json").read_text())
    rounds = a["cases"][0]["methods"]["two-region-quadratic"]["training"]["round"]
    assert rounds == [0] * 6 + list(range(1, 11))
    assert strip_timings(a) == strip_timings(json.loads((clean / "results.json").read_text()))


def test_a_batch_of_suggestions_is_one_model_call(tmp_path, monkeypatch):
    log = tmp_path / "calls.log"
    monkeypatch.setenv("CORE_LOG", str(log))
    design = {**ADAPTIVE, "size": 13, "batch": 3}
    raw = step_study(design=design, monte_carlo={"sampler": "core-normal", "size": 50, "seed": 2})
    raw["fixed"] = {"velocity": 1.2}
    run_study(parse_study(raw), tmp_path / "o")
    calls = [int(n) for n in log.read_text().split()]
    assert calls == [1 + 6, 3, 3, 1]  # mean point and initial design, then the rounds


def test_an_adaptive_design_section_gives_each_surrogate_its_own_sequence(tmp_path):
    raw = onset_study(design=ADAPTIVE)
    raw["surrogate"] = [{"name": "two-region-quadratic"}, {"name": "quadratic"}]
    res = run_study(parse_study(raw), tmp_path / "o")
    case = res["cases"][0]
    assert "training" not in case  # no shared design: each surrogate has its own
    for label in ("two-region-quadratic", "quadratic"):
        entry = case["methods"][label]
        assert entry["training"]["round"] == [0] * 6 + [1, 1, 2]
        assert entry["training_file"] == f"training_{label}.csv"
    x = {
        m: case["methods"][m]["training"]["inputs"]["x1"]
        for m in ("two-region-quadratic", "quadratic")
    }
    assert x["two-region-quadratic"][:6] == x["quadratic"][:6]  # one initial design, run once
    assert case["methods"]["full"]["n_model_evaluations"] == 600


def test_every_surrogate_statistic_has_its_own_interval_beside_the_wilson_one(onset_run):
    res = onset_run[1]
    case = res["cases"][0]
    for label in ("fixed", "adaptive", "gp"):
        st = case["methods"][label]["stats"]["y"]
        ci = st["surrogate_ci"]
        assert ci["confidence"] == 0.95 and ci["method"]
        assert set(ci["exceedance"]) == set(st["exceedance_ci"]) == {"0.5", "1.0"}
        for key, (lo, hi) in ci["exceedance"].items():
            assert 0.0 <= lo <= st["exceedance"][key] <= hi <= 1.0
        assert ci["mean"][0] <= st["mean"] <= ci["mean"][1]
        assert ci["std"][0] <= ci["std"][1]
    assert "surrogate_ci" not in case["methods"]["full"]["stats"]["y"]
    lines = _summary(res)
    row = next(line for line in lines if line.strip().startswith("adaptive"))
    lo, hi = case["methods"]["adaptive"]["stats"]["y"]["surrogate_ci"]["exceedance"]["0.5"]
    assert f"P>0.5={case['methods']['adaptive']['stats']['y']['exceedance']['0.5']:.4f} " \
           f"[{lo:.3f}, {hi:.3f}]" in row  # fmt: skip


def test_points_already_run_are_no_longer_candidates(tmp_path, monkeypatch):
    def first(self, X, y, candidates, n=1, levels=None):
        return np.arange(n)  # always the first candidates offered

    monkeypatch.setattr(CorePoly, "suggest", first)
    study = parse_study(step_study(design=ADAPTIVE))
    res = run_study(study, tmp_path / "o")
    x = res["cases"][1]["methods"]["core-poly"]["training"]["inputs"]["x"]
    assert x[6:] == build_plan(study, None).x_mc[:3, 0].tolist()  # 0, 1, then 2


def test_a_failing_suggest_is_a_warning_and_the_round_fills_space(tmp_path, monkeypatch):
    def broken(self, X, y, candidates, n=1, levels=None):
        raise ArithmeticError("no luck")

    monkeypatch.setattr(CorePoly, "suggest", broken)
    res = run_study(parse_study(step_study(design=ADAPTIVE)), tmp_path / "o")
    entry = res["cases"][0]["methods"]["core-poly"]
    assert entry["training"]["round"] == [0] * 6 + [1, 1, 2]
    assert any(
        "suggest failed (ArithmeticError: no luck)" in w for w in res["cases"][0]["warnings"]
    )


# -- bad input: one line naming the field and the fix ----------------------------------------
@pytest.mark.parametrize(
    ("design", "field", "words"),
    [
        ({**ADAPTIVE, "size": 5}, "surrogate.adaptive.design.size", "smaller than the initial"),
        ({**ADAPTIVE, "batch": 0}, "surrogate.adaptive.design.batch", ">= 1"),
        ({**ADAPTIVE, "batch": 1.5}, "surrogate.adaptive.design.batch", "integer"),
        ({k: v for k, v in ADAPTIVE.items() if k != "size"}, "surrogate.adaptive.design.size",
         "missing"),
        ({k: v for k, v in ADAPTIVE.items() if k != "initial"},
         "surrogate.adaptive.design.initial", "missing"),
        ({**ADAPTIVE, "sampler": "lhs"}, "surrogate.adaptive.design.sampler", "initial"),
        ({**ADAPTIVE, "strategy": "adaptve"}, "surrogate.adaptive.design.strategy", "adaptive"),
        ({**ADAPTIVE, "bacth": 2}, "surrogate.adaptive.design.bacth", "batch"),
    ],
)  # fmt: skip
def test_bad_adaptive_designs_are_refused_in_the_study_file(design, field, words):
    raw = onset_study()
    raw["surrogate"] = [{"name": "two-region-quadratic", "label": "adaptive", "design": design}]
    with pytest.raises(UQInputError) as info:
        parse_study(raw)
    assert info.value.field.replace("surrogate[0]", "surrogate.adaptive") == field
    assert words in str(info.value)


def test_bad_adaptive_designs_are_refused_by_the_plan(monkeypatch):
    def refused(raw):
        with pytest.raises(UQInputError) as info:
            build_plan(parse_study(raw), None)
        return info.value

    raw = onset_study()
    raw["surrogate"][1]["design"] = {**ADAPTIVE, "output": "z"}
    assert refused(raw).field == "surrogate.adaptive.design.output"
    raw["surrogate"][1]["design"] = {**ADAPTIVE, "size": 700}
    err = refused(raw)
    assert err.field == "surrogate.adaptive.design.size" and "monte_carlo.size" in err.fix
    points = {"sampler": "points", "params": {"points": [0.9, 1.0, 1.1, 1.2, 0.8, 0.95, 1.05]}}
    raw["surrogate"][1]["design"] = {**ADAPTIVE, "initial": points, "size": 6}
    assert "smaller than the initial design (7 points)" in refused(raw).problem
    # a design too small for the surrogate's coefficients names the adaptive design
    raw = onset_study(design={**ADAPTIVE, "initial": {"sampler": "lhs", "size": 3}, "size": 5})
    raw["surrogate"] = [{"name": "two-region-quadratic"}]
    err = refused(raw)
    assert err.field == "surrogate.two-region-quadratic" and "design.size >= 6" in err.fix
    # the full model alone has nothing to suggest with
    raw = step_study(design=ADAPTIVE, surrogate=[])
    err = refused(raw)
    assert err.field == "design.strategy" and "surrogate" in err.problem
    # a model that takes all its runs in one call
    monkeypatch.setattr(CoreStep, "callable_repeatedly", False, raising=False)
    err = refused(step_study(design=ADAPTIVE))
    assert err.field == "design.strategy" and "cannot be called repeatedly" in err.problem
    monkeypatch.undo()
    # a surrogate without suggest (not derived from uqcore.surrogate.Surrogate)
    monkeypatch.setattr(CorePoly, "suggest", None)
    err = refused(step_study(design=ADAPTIVE))
    assert err.field == "design.strategy" and "suggest" in err.problem


def test_the_cli_prints_one_line_and_exits_2(tmp_path, capsys):
    raw = step_study(design={**ADAPTIVE, "batch": 0})
    path = tmp_path / "s.toml"
    path.write_text(dumps_toml(raw))
    assert main_rc(["run", str(path), "--out", str(tmp_path / "o"), "-q"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "design.batch" in err and "Traceback" not in err


def test_the_adaptive_design_round_trips_through_study_toml():
    study = parse_study(onset_study())
    import tomllib

    again = parse_study(tomllib.loads(study.to_toml()))
    assert again == study and again.study_hash() == study.study_hash()
    fixed = parse_study(step_study())
    assert "strategy" not in json.dumps(fixed.to_dict())  # fixed designs: the hash unchanged
