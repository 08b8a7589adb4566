"""The study runner: plan -> full model (through the store) -> methods -> results files.

For each case (one combination of the swept values) :func:`run_plan`

1. evaluates the model at the mean of the random parameters (the deterministic answer),
2. runs the training designs on the full model,
3. fits every surrogate on the successful training points (one fit per output) and
   predicts the Monte Carlo sample, which is the same deviates for every method and case,
4. runs the first ``monte_carlo.reference`` Monte Carlo points on the full model,
5. computes the statistics of every method over shared histogram bins, the
   Kolmogorov-Smirnov distance of each surrogate's sample to the reference, and the cost
   ratio full Monte Carlo / method (full-model runs here, compute time in the timings).

Failed full-model runs are their own category: counted by kind, reported as P(failure),
and counted as exceeding every level; they never enter a fit, a moment or a quantile. A
study whose full-model runs all fail writes its results and raises
:class:`StudyFailedError`.

The rooms: :mod:`~uqcore.study.plan` (checked once), :mod:`~uqcore.study.evaluation` (the
store and the executor), :mod:`~uqcore.study.methods` (surrogates, the full Monte Carlo,
statistics), :mod:`~uqcore.study.results` (the files and their schema),
:mod:`~uqcore.study.progress`.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import uqcore
from uqcore.errors import UQInputError
from uqcore.executors import Executor, make_executor
from uqcore.store import STORE_NAME, EvaluationStore
from uqcore.study import stats
from uqcore.study.adaptive import AdaptiveRun, run_adaptive
from uqcore.study.config import StudyConfig
from uqcore.study.evaluation import Evaluation, Evaluator
from uqcore.study.methods import FULL, MethodRun, case_statistics, failure_summary, run_full
from uqcore.study.methods import run_surrogate as _run_surrogate_method
from uqcore.study.naming import path_under
from uqcore.study.plan import (
    SHARED_DESIGN,
    Case,
    StudyPlan,
    build_model,
    build_plan,
    check_out_dir,
    make_surrogate,
)
from uqcore.study.progress import Progress
from uqcore.study.results import (
    TIMINGS_NAME,
    AdaptiveDesign,
    CaseResult,
    CaseTimings,
    MethodTimings,
    Results,
    TrainingSummary,
    to_jsonable,
    write_csv,
    write_results,
)

__all__ = [
    "Evaluation",
    "Progress",
    "StudyFailedError",
    "StudyPlan",
    "build_model",
    "build_plan",
    "check_out_dir",
    "make_surrogate",
    "run_plan",
    "run_study",
]

FAILURE_RULE = "a failed realization counts as exceeding every level"


class StudyFailedError(UQInputError):
    """Every full-model run of the study failed: there is nothing to compute statistics
    of. Printed as one line by the CLI (exit code 2); results.json is written first."""


# -- the whole study -----------------------------------------------------------------------
def run_study(
    study: StudyConfig,
    out_dir: str | Path,
    resume: bool = False,
    quiet: bool = True,
    executor: Executor | None = None,
    figures: bool | None = None,
    source_text: str | None = None,
) -> dict[str, Any]:
    """Run ``study`` into ``out_dir``; returns results.json's content with timings.json's
    under ``"timings"``.

    ``executor`` overrides the study's ``[run]`` table; ``resume`` continues a run whose
    evaluation store is in ``out_dir``; ``source_text``, the study file as written, is
    copied to ``study.source.toml`` beside the resolved ``study.toml``.
    """
    plan = build_plan(study, out_dir, resume)
    return run_plan(plan, quiet=quiet, executor=executor, figures=figures, source_text=source_text)


def run_plan(
    plan: StudyPlan,
    quiet: bool = True,
    executor: Executor | None = None,
    figures: bool | None = None,
    source_text: str | None = None,
    store: EvaluationStore | None = None,
) -> dict[str, Any]:
    """Run a plan built by :func:`~uqcore.study.plan.build_plan` (see :func:`run_study`).

    ``store``: the run directory's store, opened (and so locked) by the caller before it
    started ``executor``, and closed by the caller; by default the plan's own store is
    opened here, before any executor starts.
    """
    t_start = time.perf_counter()
    study, out = plan.study, plan.out_dir
    if out is None:
        raise ValueError("this plan was built without an output directory; pass out_dir")
    own_store = store is None
    if store is None:
        out.mkdir(parents=True, exist_ok=True)
        store = EvaluationStore(out / STORE_NAME, study.study_hash())
    (out / "study.toml").write_text(study.to_toml())
    if source_text is not None:
        (out / "study.source.toml").write_text(source_text)
    own_executor = executor is None
    if executor is None:
        executor = make_executor(study.run.executor, study.run.workers, study.run.scheduler)
    cases: list[CaseResult] = []
    case_timings: list[CaseTimings] = []
    prefetch_seconds: dict[str, float] = {}
    failed: dict[str, int] = {}  # failure kind -> count, over every full-model run
    n_rows = 0
    try:
        with Progress(quiet) as progress:
            evaluator = Evaluator(plan, store, executor, progress)
            pre = evaluator.prefetch_training()
            if pre is not None:
                prefetch_seconds = {"model": pre.compute_seconds, "wall": pre.wall_seconds}
            for case in plan.cases:
                result, timing, samples, stages = _run_case(evaluator, case)
                files = _write_files(plan, case, result, samples)
                for label, name in files.pop("methods").items():
                    result["methods"][label]["training_file"] = name
                result.update(files)  # type: ignore[typeddict-item]
                for st in stages:
                    n_rows += st.n
                    for kind, k in failure_summary(st.failures)["failure_reasons"].items():
                        failed[kind] = failed.get(kind, 0) + k
                cases.append(result)
                case_timings.append(timing)
    finally:
        if own_store:
            store.close()
        if own_executor:
            executor.close()
    results: Results = {
        "uqcore_version": uqcore.__version__,
        "study": study.to_dict(),
        "study_hash": study.study_hash(),
        "model": {"name": study.model.name, "cache_key": plan.model.cache_key()},
        "random": [p.as_dict() for p in study.random],
        "units": {
            **{s.name: s.unit for s in plan.model.inputs},
            **{s.name: s.unit for s in plan.model.outputs},
        },
        "outputs": [o for o in plan.outputs if any(o in c["outputs"] for c in cases)],
        "exceedance_ci_method": f"{stats.CI_METHOD} {study.outputs.confidence:.0%}",
        "failure_rule": FAILURE_RULE,
        "cases": cases,
        "timings_file": TIMINGS_NAME,
    }
    timings = {
        "run": {**executor.describe(), "batch_size": study.run.batch_size},
        "prefetch": prefetch_seconds,
        "cases": case_timings,
        "wall": time.perf_counter() - t_start,
    }
    plain = to_jsonable(results)  # exactly what results.json holds
    plain_timings = to_jsonable(timings)
    write_results(out, plain, plain_timings)
    returned = {**plain, "timings": plain_timings}
    if study.run.figures if figures is None else figures:
        from uqcore.plotting import render_figures

        returned["figures"] = [str(p.name) for p in render_figures(returned, out)]
    if n_rows and sum(failed.values()) >= n_rows:
        why = ", ".join(f"{kind}: {k}" for kind, k in failed.items())
        raise StudyFailedError(
            "study",
            f"every full-model run failed ({why}); results in {out}",
            "check the inputs' ranges and the model options against `uq describe`",
        )
    return returned


# -- one case ------------------------------------------------------------------------------
def _training_summary(x: NDArray[np.float64], ev: Evaluation, plan: StudyPlan, outputs):
    summary: TrainingSummary = {
        "n": int(x.shape[0]),
        "n_unique": ev.n_unique,
        "inputs": {p.name: x[:, j] for j, p in enumerate(plan.study.random)},
        "outputs": {o: ev.outputs[o] for o in outputs},
        **failure_summary(ev.failures),
    }
    return summary


def _run_case(
    evaluator: Evaluator, case: Case
) -> tuple[CaseResult, CaseTimings, dict[str, dict[str, NDArray[np.float64]]], list[Evaluation]]:
    """One case: its results.json entry, its timings, its samples and its stages."""
    plan = evaluator.plan
    study = plan.study
    tag = case.title
    stages: list[Evaluation] = []
    det = None
    if study.outputs.deterministic:
        det = evaluator.design(plan.mean_point, case.fixed, f"{tag}: mean point")
        stages.append(det)
    trainings: dict[str, Evaluation] = {}
    points: dict[str, NDArray[np.float64]] = {}  # design key -> its points in this case
    adaptive: dict[str, AdaptiveRun] = {}
    for des in plan.designs:
        if des.adaptive is None:
            trainings[des.key] = evaluator.design(des.x, case.fixed, f"{tag}: {des.description}")
            points[des.key] = des.x
        else:
            sur = next(s for s in plan.surrogates if s.label == des.owner)
            adaptive[des.key] = run_adaptive(evaluator, des, sur, case.fixed, tag)
            trainings[des.key] = adaptive[des.key].evaluation
            points[des.key] = adaptive[des.key].x
        stages.append(trainings[des.key])
    nref = study.monte_carlo.reference
    ref = None
    if nref:
        ref = evaluator.design(plan.x_mc[:nref], case.fixed, f"{tag}: full-model Monte Carlo")
        stages.append(ref)
    # outputs the model computed at all (e.g. not flutter_speed unless asked for)
    returned = frozenset().union(*(st.returned for st in stages))
    outputs = [o for o in plan.outputs if o in returned]
    absent = [o for o in plan.outputs if o not in returned]
    result: CaseResult = {
        "index": case.index,
        "label": case.label,
        "fixed": dict(case.fixed),
        "swept": dict(case.swept),
        "warnings": [],
        "methods": {},
        "outputs": outputs,
    }
    warnings = result["warnings"]
    if absent:
        note = f"outputs not computed by the model: {', '.join(absent)}"
        if study.outputs.names is None:
            result["notes"] = [note]
        else:
            warnings.append(note)
    if det is not None:
        result["deterministic"] = {
            "inputs": {p.name: p.mean for p in study.random},
            "outputs": {o: float(det.outputs[o][0]) for o in outputs},
            "failure": det.failures.get(0),
        }
    summaries = {}
    for des in plan.designs:
        training = trainings[des.key]
        summaries[des.key] = _training_summary(points[des.key], training, plan, outputs)
        if des.key in adaptive:
            summaries[des.key]["round"] = adaptive[des.key].rounds
        if training.failures:
            warnings.append(
                f"{des.description}: {len(training.failures)} of "
                f"{points[des.key].shape[0]} points failed"
            )
    if SHARED_DESIGN in summaries:
        result["training"] = summaries[SHARED_DESIGN]
    runs: dict[str, MethodRun] = {}
    for sur in plan.surrogates:
        run = _run_surrogate_method(plan, sur, trainings[sur.design], outputs, points[sur.design])
        if sur.design != SHARED_DESIGN:
            run.entry["training"] = summaries[sur.design]
        if sur.design in adaptive:
            ad, spec = adaptive[sur.design], plan.design(sur.design).adaptive
            run.entry["adaptive_design"] = _adaptive_entry(ad, spec)
            run.timings["suggest"] = ad.seconds
            run.warnings.extend(f"{sur.label}: adaptive design: {w}" for w in ad.warnings)
        runs[sur.label] = run
        warnings.extend(run.warnings)
    if ref is not None:
        runs[FULL] = run_full(ref, outputs)
        warnings.extend(runs[FULL].warnings)
    samples = {label: run.samples for label, run in runs.items()}
    statistics = case_statistics(plan, samples, outputs)
    timing: CaseTimings = {
        "index": case.index,
        "label": case.label,
        "training": {key: ev.compute_seconds for key, ev in trainings.items()},
        "methods": {},
    }
    full_run = runs.get(FULL)
    for label, run in runs.items():
        entry = run.entry.copy()
        for out, interval in run.intervals.items():
            if out in statistics[label]:
                statistics[label][out]["surrogate_ci"] = interval
        entry["stats"] = statistics[label]  # type: ignore[typeddict-item]
        method_timing: MethodTimings = {"seconds": run.seconds, "timings": dict(run.timings)}
        if full_run is not None and label != FULL:
            full_runs = full_run.entry["n_model_evaluations"]
            entry["cost_ratio"] = {"model_runs": full_runs / max(entry["n_model_evaluations"], 1)}
            method_timing["cost_ratio"] = {
                "compute_time": full_run.seconds / run.seconds if run.seconds > 0 else np.nan
            }
        result["methods"][label] = entry
        timing["methods"][label] = method_timing
    return result, timing, samples, stages


def _adaptive_entry(ad: AdaptiveRun, spec: Any) -> AdaptiveDesign:
    """The adaptive design's settings and rounds, for results.json (its points and
    their rounds are in the method's ``training``)."""
    return {
        "strategy": "adaptive",
        "output": spec.output,
        "levels": list(spec.levels),
        "size": spec.size,
        "batch": spec.batch,
        "n_initial": int((ad.rounds == 0).sum()),
        "n_rounds": ad.n_rounds,
    }


def _write_files(
    plan: StudyPlan,
    case: Case,
    result: CaseResult,
    samples: Mapping[str, Mapping[str, NDArray[np.float64]]],
) -> dict[str, Any]:
    """Write the case's Monte Carlo samples and training designs as CSV; returns the file
    names: ``samples_file``, ``training_file`` (shared design) and ``methods`` (label ->
    the file of a surrogate's own design)."""
    out = Path(plan.out_dir or ".")
    cols: dict[str, Any] = {p.name: plan.x_mc[:, j] for j, p in enumerate(plan.study.random)}
    for method, s in samples.items():
        for o in result["outputs"]:
            if o in s:
                cols[f"{method}:{o}"] = s[o]
    names: dict[str, Any] = {"methods": {}}
    names["samples_file"] = write_csv(path_under(out, case.file_name("samples")), cols).name
    if "training" in result:
        tr = result["training"]
        tcols = {**tr["inputs"], **tr["outputs"]}
        path = path_under(out, case.file_name("training"))
        names["training_file"] = write_csv(path, tcols).name
    for label, entry in result["methods"].items():
        if "training" in entry:
            tr = entry["training"]
            tcols = {**tr["inputs"], **tr["outputs"]}
            if "round" in tr:
                tcols["round"] = tr["round"]
            path = path_under(out, case.file_name("training", label))
            names["methods"][label] = write_csv(path, tcols).name
    return names
