"""The study rooms: one validation pass into a frozen plan, the composition of the command
line, case labels in file names, failures as their own category, the cost ratio, and a
results.json that is byte for byte the same across runs, batch sizes and resumes."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from _core_helpers import step_study
from _core_plugin import CoreNormal, CorePoly, CoreStep

from uqcore.cli import _summary, main
from uqcore.errors import UQInputError
from uqcore.study import StudyFailedError, build_plan, parse_study, run_study, stats
from uqcore.study.compose import compose_study
from uqcore.study.methods import failure_summary


def test_results_json_is_byte_identical_across_runs_batches_and_resume(tmp_path):
    study = parse_study(step_study())
    run_study(study, tmp_path / "a")
    first = (tmp_path / "a" / "results.json").read_bytes()
    run_study(study.with_run(batch_size=5), tmp_path / "b")
    assert (tmp_path / "b" / "results.json").read_bytes() == first
    run_study(study.with_run(batch_size=7), tmp_path / "a", resume=True)
    assert (tmp_path / "a" / "results.json").read_bytes() == first
    for name in ("samples_velocity=1.csv", "samples_velocity=1.2.csv", "training_velocity=1.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    results = json.loads(first)
    assert "seconds" not in first.decode() and "wall" not in first.decode()
    assert results["timings_file"] == "timings.json"
    timings = json.loads((tmp_path / "b" / "timings.json").read_text())
    assert timings["run"]["batch_size"] == 5 and timings["wall"] > 0
    assert set(timings["cases"][0]["methods"]) == {"core-poly", "full"}


def test_failures_are_their_own_category_and_exceed_every_level(tmp_path):
    raw = step_study(model={"name": "core-step", "options": {"fail_above": 1.15}})
    res = run_study(parse_study(raw), tmp_path / "out")
    study = parse_study(raw)
    params = list(study.random)
    xt = CoreNormal().sample(params, 8, 1)[:, 0]
    xm = CoreNormal().sample(params, 300, 2)[:, 0]
    model = CoreStep(fail_above=1.15)
    case = res["cases"][1]
    ym = model.evaluate({"x": xm, "velocity": 1.2})["y"]
    failed = xm > 1.15
    k = int(failed.sum())
    assert 0 < k < 300
    full = case["methods"]["full"]["stats"]["y"]
    assert full["n"] == 300 - k and full["n_failed"] == k
    assert full["failure_probability"] == k / 300
    lo, hi = stats.wilson_interval(k, 300)
    assert full["failure_ci"] == [float(lo), float(hi)]
    # a failed run counts as exceeding: P(y > 0.3) over all 300, not over the survivors
    exceeding = int((ym[~failed] > 0.3).sum())
    assert full["exceedance"]["0.3"] == (exceeding + k) / 300
    assert full["exceedance_count"]["0.3"] == exceeding + k
    # the surrogate is scored on the points where the full model gave a result
    yt = model.evaluate({"x": xt, "velocity": 1.2})["y"]
    ok = np.isfinite(yt)
    sur = CorePoly(distributions=[p.as_dict() for p in params]).fit(xt[ok, None], yt[ok])
    pred = sur.predict(xm[:, None])
    poly = case["methods"]["core-poly"]["stats"]["y"]
    assert poly["ks_distance"] == stats.ks_distance(pred[~failed], ym[~failed])
    assert poly["ks_points"] == 300 - k
    assert poly["n_failed"] == 0 and poly["exceedance"]["0.3"] == float(np.mean(pred > 0.3))


def test_failure_reasons_are_grouped_by_kind_with_their_times():
    summary = failure_summary(
        {
            4: "diverged: |w/h| > 10 or non-finite at t = 0.73 s",
            1: "diverged: |w/h| > 10 or non-finite at t = 1.2 s",
            9: "diverged: |w/h| > 10 or non-finite at t = 0.73 s",
            2: "non-finite y",
        }
    )
    assert summary["n_failed"] == 4
    assert summary["failure_reasons"] == {"diverged": 3, "non-finite y": 1}
    assert summary["failure_times"] == {"diverged": [0.73, 0.73, 1.2]}
    assert summary["failed_samples"]["4"].startswith("diverged: |w/h|")


def test_a_study_whose_runs_all_fail_raises_after_writing_its_results(tmp_path):
    raw = step_study(model={"name": "core-step", "options": {"fail_above": 0.0}})
    with pytest.raises(StudyFailedError, match="every full-model run failed") as err:
        run_study(parse_study(raw), tmp_path / "out")
    assert err.value.field == "study" and "non-finite y" in str(err.value)
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    assert res["cases"][0]["methods"]["full"]["stats"]["y"]["failure_probability"] == 1.0


def test_cost_ratio_of_every_method(tmp_path):
    res = run_study(parse_study(step_study()), tmp_path / "out")
    timings = json.loads((tmp_path / "out" / "timings.json").read_text())
    for case, case_t in zip(res["cases"], timings["cases"]):
        assert case["methods"]["core-poly"]["cost_ratio"] == {"model_runs": 300 / 8}
        assert "cost_ratio" not in case["methods"]["full"]
        m = case_t["methods"]
        part = m["core-poly"]["timings"]
        seconds = part["training_model"] + part["fit"] + part["predict"]
        assert m["core-poly"]["seconds"] == seconds
        assert m["core-poly"]["cost_ratio"]["compute_time"] == m["full"]["seconds"] / seconds
    lines = _summary(res)
    assert any("core-poly" in line and "cost=x37.5 runs, x" in line for line in lines)


def test_cases_are_labelled_by_their_swept_values_in_files_and_results(tmp_path):
    raw = step_study(
        surrogate=[
            {"name": "core-poly"},
            {"name": "core-poly", "label": "own", "design": {"sampler": "core-normal", "size": 6}},
        ]
    )
    res = run_study(parse_study(raw), tmp_path / "out")
    assert [c["label"] for c in res["cases"]] == ["velocity=1", "velocity=1.2"]
    case = res["cases"][1]
    assert case["samples_file"] == "samples_velocity=1.2.csv"
    assert case["training_file"] == "training_velocity=1.2.csv"
    assert case["methods"]["own"]["training_file"] == "training_velocity=1.2_own.csv"
    for name in (case["samples_file"], case["training_file"], "training_velocity=1_own.csv"):
        assert (tmp_path / "out" / name).exists()
    assert not list((tmp_path / "out").glob("*case*"))
    assert _summary(res)[0] == "velocity=1  [y]"


def test_a_study_with_nothing_swept_has_one_unlabelled_case(tmp_path):
    raw = step_study(fixed={"velocity": 1.2}, study={"name": "flat"})
    res = run_study(parse_study(raw), tmp_path / "out")
    assert [c["label"] for c in res["cases"]] == [""]
    assert res["cases"][0]["samples_file"] == "samples.csv"
    assert _summary(res)[0] == "flat (nothing swept)  [y]"


def test_the_plan_is_built_once_and_frozen(tmp_path, monkeypatch, capsys):
    plan = build_plan(parse_study(step_study()), tmp_path / "p")
    with pytest.raises(dataclasses.FrozenInstanceError):
        plan.outputs = ()  # type: ignore[misc]
    with pytest.raises(ValueError):
        plan.x_mc[0, 0] = 1.0
    assert [c.label for c in plan.cases] == ["velocity=1", "velocity=1.2"]
    assert not (tmp_path / "p").exists()  # a plan writes nothing
    import uqcore.study.plan as plan_module

    calls = []
    real = plan_module._check_names
    monkeypatch.setattr(plan_module, "_check_names", lambda *a: calls.append(1) or real(*a))
    study_file = tmp_path / "s.toml"
    study_file.write_text(parse_study(step_study()).to_toml())
    with pytest.raises(SystemExit) as exit_:
        main(["run", str(study_file), "--out", str(tmp_path / "o"), "-q", "--no-figures"])
    assert exit_.value.code == 0, capsys.readouterr().err
    assert calls == [1]  # one validation pass, not one in the CLI and one in the runner


def test_cases_whose_labels_coincide_are_refused_before_running(tmp_path):
    raw = step_study(fixed={"velocity": [1.0, 1.0000001]})  # both "velocity=1"
    with pytest.raises(UQInputError, match="'velocity=1'") as err:
        run_study(parse_study(raw), tmp_path / "out")
    assert err.value.field == "fixed.velocity"
    assert not (tmp_path / "out").exists()


def test_compose_study_builds_the_study_of_the_flags():
    composed = compose_study(
        None,
        model="core-step",
        random=["x=normal:1.0:0.2"],
        fixed={"velocity": [1.0, 1.2]},
        design="core-normal",
        design_size=8,
        design_seed=1,
        surrogate=["core-poly"],
        mc=300,
        mc_seed=2,
        mc_sampler="core-normal",
        reference=True,
        level=[0.3],
        override=["run.executor=serial", "run.batch_size=16", "run.figures=false"],
    )
    expected = parse_study(step_study())
    assert composed.study_hash() == expected.study_hash()
    assert composed.run == expected.run
