"""The study runner end to end on the test plugin: statistics, failures, executors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from _core_helpers import step_study, strip_timings
from _core_plugin import CorePoly, CoreStep

from uqcore.errors import UQInputError
from uqcore.executors import DaskExecutor, ProcessExecutor, SerialExecutor
from uqcore.study import stats
from uqcore.study.config import parse_study
from uqcore.study.runner import run_study

PI = math.pi


def test_full_monte_carlo_matches_ishigami_closed_form(tmp_path):
    # Ishigami & Homma (1990): for U(-pi, pi) inputs, E[y] = a/2 and
    # Var[y] = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2 (13.8446 for a = 7, b = 0.1).
    u = {"distribution": "uniform", "lower": -PI, "upper": PI}
    study = parse_study(
        {
            "model": {"name": "core-ishigami"},
            "random": {"x1": u, "x2": u, "x3": u},
            "monte_carlo": {"sampler": "core-normal", "size": 20000, "seed": 5, "reference": True},
            "outputs": {"levels": [10.0], "deterministic": False},
            "run": {"executor": "serial", "batch_size": 5000, "figures": False},
        }
    )
    res = run_study(study, tmp_path / "out")
    st = res["cases"][0]["methods"]["full"]["stats"]["y"]
    var = 7.0**2 / 8 + 0.1 * PI**4 / 5 + 0.1**2 * PI**8 / 18 + 0.5
    assert var == pytest.approx(13.8446, abs=1e-4)
    n = st["n"]
    assert n == 20000
    assert abs(st["mean"] - 3.5) < 4 * math.sqrt(var / n)
    assert st["std"] == pytest.approx(math.sqrt(var), rel=0.02)
    p = st["exceedance"]["10.0"]
    lo, hi = st["exceedance_ci"]["10.0"]
    assert lo < p < hi and hi - lo < 0.01


def test_surrogate_sampled_with_the_monte_carlo_deviates(tmp_path):
    raw = step_study(outputs={"names": ["y"], "levels": [0.3, 0.5]})
    study = parse_study(raw)
    res = run_study(study, tmp_path / "out")
    assert (tmp_path / "out" / "results.json").exists()
    assert json.loads((tmp_path / "out" / "results.json").read_text())["cases"]
    # recompute case 2 by hand: same design, same deviates, same fit
    from _core_plugin import CoreNormal

    params = list(study.random)
    xt = CoreNormal().sample(params, 8, 1)
    xm = CoreNormal().sample(params, 300, 2)
    model = CoreStep()
    yt = model.evaluate({"x": xt[:, 0], "velocity": 1.2})["y"]
    ym = model.evaluate({"x": xm[:, 0], "velocity": 1.2})["y"]
    sur = CorePoly(distributions=[p.as_dict() for p in params]).fit(xt, yt)
    pred = sur.predict(xm)
    case = res["cases"][1]
    assert case["fixed"] == {"velocity": 1.2} and case["swept"] == {"velocity": 1.2}
    got = case["methods"]["core-poly"]
    assert got["n_model_evaluations"] == 8
    assert got["stats"]["y"]["mean"] == float(np.mean(pred))
    assert got["stats"]["y"]["std"] == float(np.std(pred, ddof=1))
    assert got["stats"]["y"]["exceedance"]["0.5"] == float(np.mean(pred > 0.5))
    assert got["stats"]["y"]["ks_distance"] == stats.ks_distance(pred, ym)
    assert got["cross_validation"]["y"]["scheme"] == "loo"
    full = case["methods"]["full"]
    assert full["n_model_evaluations"] == 300
    assert full["stats"]["y"]["mean"] == float(np.mean(ym))
    assert case["deterministic"]["outputs"]["y"] == float(np.sqrt(1.2 * 1.0 - 1.0))
    # every method shares the bins
    assert got["stats"]["y"]["histogram"]["edges"] == full["stats"]["y"]["histogram"]["edges"]
    for key in ("mean", "std", "quantiles", "histogram", "exceedance", "exceedance_ci"):
        assert key in full["stats"]["y"]


def test_failures_are_recorded_and_excluded(tmp_path):
    raw = step_study(model={"name": "core-step", "options": {"fail_above": 1.15}})
    res = run_study(parse_study(raw), tmp_path / "out")
    case = res["cases"][0]
    full = case["methods"]["full"]
    n_failed = full["n_failed"]
    assert n_failed > 0
    assert set(full["failure_reasons"]) == {"non-finite y"}
    assert full["stats"]["y"]["n"] == 300 - n_failed
    assert full["stats"]["y2"]["n"] == 300 - n_failed  # a failed sample has no outputs
    assert len(full["failed_samples"]) == n_failed
    training = case["training"]
    assert training["n_failed"] >= 1
    sur = case["methods"]["core-poly"]
    assert any("failed training point" in w for w in sur["warnings"])
    assert any("failed" in w for w in case["warnings"])


def test_too_few_training_points_is_an_input_error(tmp_path):
    raw = step_study(surrogate=[{"name": "core-poly", "params": {"degree": 9}}])
    with pytest.raises(UQInputError) as err:
        run_study(parse_study(raw), tmp_path / "out")
    assert err.value.field == "surrogate.core-poly"
    assert "design.size >= 10" in str(err.value)
    assert not (tmp_path / "out").exists()  # validated before anything is written


def test_unknown_names_are_caught_before_running(tmp_path):
    for raw, field in (
        (step_study(random={"xx": "normal:1:0.1"}), "random.xx"),
        (step_study(fixed={"velocty": 1.0}), "fixed.velocty"),
        (step_study(surrogate=[{"name": "core-pol"}]), "surrogate.core-pol"),
        (step_study(design={"sampler": "core-norml", "size": 8}), "design.sampler"),
        (step_study(outputs={"names": ["yy"]}), "outputs.names"),
    ):
        with pytest.raises(UQInputError) as err:
            run_study(parse_study(raw), tmp_path / "out")
        assert err.value.field == field
        assert "did you mean" in str(err.value)


def test_existing_output_directory_needs_resume(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "something").write_text("x")
    with pytest.raises(UQInputError, match="pass --resume"):
        run_study(parse_study(step_study()), out)


def test_resume_of_a_finished_run_recomputes_nothing(tmp_path, monkeypatch):
    study = parse_study(step_study())
    first = run_study(study, tmp_path / "out")
    log = tmp_path / "log"
    monkeypatch.setenv("CORE_LOG", str(log))
    again = run_study(study.with_run(batch_size=5), tmp_path / "out", resume=True)
    assert not log.exists()
    assert strip_timings(again) == strip_timings(first)
    other = parse_study(step_study(monte_carlo={"sampler": "core-normal", "size": 301}))
    with pytest.raises(UQInputError, match="belongs to another study"):
        run_study(other, tmp_path / "out", resume=True)


def test_executors_and_batch_sizes_give_bit_identical_results(tmp_path):
    study = parse_study(step_study(outputs={"levels": [0.3], "bins": 25}))
    runs = {}
    dask_local: list[DaskExecutor] = []

    def local_cluster():  # starts a LocalCluster of 2 worker processes
        dask_local.append(DaskExecutor(workers=2))
        return dask_local[0]

    def joined():  # joins its scheduler, as --scheduler tcp://HOST:PORT does
        return DaskExecutor(scheduler=dask_local[0]._cluster.scheduler_address)

    for name, make, batch in (
        ("serial", SerialExecutor, 16),
        ("process", lambda: ProcessExecutor(workers=2), 7),
        ("dask", local_cluster, 13),
        ("dask-joined", joined, 9),
    ):
        executor = make()
        res = run_study(study.with_run(batch_size=batch), tmp_path / name, executor=executor)
        if name != "dask":
            executor.close()
        runs[name] = json.loads((tmp_path / name / "results.json").read_text())
        timings = json.loads((tmp_path / name / "timings.json").read_text())
        assert res["timings"] == timings
        assert timings["run"]["executor"] == name.split("-")[0]
        assert timings["run"]["batch_size"] == batch
    address = dask_local[0]._cluster.scheduler_address
    dask_local[0].close()
    joined_timings = json.loads((tmp_path / "dask-joined" / "timings.json").read_text())
    assert joined_timings["run"]["scheduler"] == address
    assert strip_timings(runs["dask-joined"]) == strip_timings(runs["serial"])
    assert strip_timings(runs["process"]) == strip_timings(runs["serial"])
    assert strip_timings(runs["dask"]) == strip_timings(runs["serial"])
    csv = {n: (tmp_path / n / "samples_velocity=1.2.csv").read_text() for n in runs}
    assert csv["process"] == csv["serial"] == csv["dask"]


def test_unreachable_dask_scheduler_is_an_input_error():
    with pytest.raises(UQInputError, match="cannot reach the Dask scheduler"):
        DaskExecutor(scheduler="tcp://127.0.0.1:9", timeout=0.5)


def test_hopf_example_full_monte_carlo_matches_closed_form_exceedance(tmp_path):
    # The Hopf model's closed-form P(rms > level) for a random thickness (uq_testmodels),
    # against the runner's full-model Monte Carlo of examples/hopf_study.toml.
    from pathlib import Path

    import uqcore
    from uqcore.study.config import load_study

    example = Path(__file__).resolve().parents[2] / "examples" / "hopf_study.toml"
    study = load_study(example, ["monte_carlo.size=1500"]).with_run(
        executor="serial", figures=False
    )
    res = run_study(study, tmp_path / "out")
    model = uqcore.load_model("hopf", **study.model.options)
    checked = 0
    for case in res["cases"]:
        st = case["methods"]["full"]["stats"]["rms_tip"]
        assert st["n"] == 1500
        for level in (0.1, 0.3):
            exact = model.analytic_exceedance(level, study.random, case["fixed"], horizon="finite")
            p = st["exceedance"][repr(level)]
            tol = 4.0 * math.sqrt(max(exact * (1 - exact), 1e-4) / 1500) + 0.003
            assert abs(p - exact) < tol, (case["fixed"], level, p, exact)
            checked += 1
    assert checked == 10


def test_an_output_the_model_does_not_compute_is_not_a_failure(tmp_path):
    raw = step_study(model={"name": "core-step", "options": {"with_y2": False}})
    res = run_study(parse_study(raw), tmp_path / "out")
    assert res["outputs"] == ["y"]
    case = res["cases"][0]
    assert case["outputs"] == ["y"] and "y2" in case["notes"][0]
    assert case["methods"]["full"]["n_failed"] == 0 and not case["warnings"]
    assert set(case["methods"]["full"]["stats"]) == {"y"}
    named = step_study(
        model={"name": "core-step", "options": {"with_y2": False}},
        outputs={"names": ["y", "y2"]},
    )
    res = run_study(parse_study(named), tmp_path / "named")
    assert any("y2" in w for w in res["cases"][0]["warnings"])


def test_fitted_surrogates_in_results_reproduce_the_samples(tmp_path):
    from uqcore.study.results import read_csv, read_results
    from uqcore.surrogate import Surrogate

    run_study(parse_study(step_study()), tmp_path / "out")
    res = read_results(tmp_path / "out")
    case = res["cases"][1]
    sur = Surrogate.from_dict(case["methods"]["core-poly"]["fitted"]["y"])
    samples = read_csv(tmp_path / "out" / case["samples_file"])
    pred = sur.predict(samples["x"][:, None])
    assert np.array_equal(pred, samples["core-poly:y"])


def test_two_random_inputs_draw_the_plane_figure(tmp_path):
    raw = {
        "model": {"name": "core-ishigami"},
        "random": {"x1": "uniform:-3:3", "x2": "uniform:-2:2"},
        "fixed": {"x3": 1.0},
        "design": {"sampler": "core-normal", "size": 12, "seed": 4},
        "surrogate": [{"name": "core-poly"}],
        "monte_carlo": {"sampler": "core-normal", "size": 300, "reference": True},
        "run": {"executor": "serial"},
    }
    run_study(parse_study(raw), tmp_path / "out")
    names = {p.name for p in (tmp_path / "out").glob("*.png")}
    assert names == {"plane_y.png", "pdf_y.png", "response_y.png"}


def test_fixed_size_designs_take_their_own_size(tmp_path):
    pts = [0.7, 0.9, 1.0, 1.1, 1.2, 1.3]
    raw = step_study(design={"sampler": "points", "params": {"points": pts}})
    res = run_study(parse_study(raw), tmp_path / "out")
    assert res["cases"][0]["training"]["inputs"]["x"] == pts
    raw["design"]["size"] = 8
    with pytest.raises(UQInputError, match="gives 6 points for 1 input"):
        run_study(parse_study(raw), tmp_path / "bad")
