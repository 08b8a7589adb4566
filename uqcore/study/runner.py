"""The study runner: designs -> full model (through the store) -> surrogates -> statistics.

For each case (one combination of the swept values) :func:`run_study`

1. evaluates the model at the mean of the random parameters (the deterministic answer),
2. runs the training design on the full model,
3. fits every surrogate on the successful training points (one fit per output) and
   predicts the Monte Carlo sample, which is the same deviates for every method and case,
4. runs the first ``monte_carlo.reference`` Monte Carlo points on the full model,
5. computes the statistics of every method over shared histogram bins, and the
   Kolmogorov-Smirnov distance of each surrogate's sample to the reference.

Every full-model evaluation goes through the :class:`~uqcore.store.EvaluationStore`, in
fixed batches (the unique points of a stage, cut every ``batch_size``), so a resumed run
evaluates exactly the batches a killed run left unfinished, and recomputes nothing.
Failed evaluations are counted and reported with their reasons; they never enter a fit or
a statistic.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import uqcore
from uqcore.errors import UnknownPluginError, UQInputError
from uqcore.executors import Executor, ModelSpec, make_executor
from uqcore.model import Model
from uqcore.plugins import get_registry
from uqcore.store import STORE_NAME, EvaluationStore, StoredEvaluation, evaluation_keys
from uqcore.study import stats
from uqcore.study.config import StudyConfig, SurrogateConfig
from uqcore.study.results import to_jsonable, write_csv, write_results

CURVE_POINTS = 101


@dataclass
class Evaluation:
    """Full-model results of one stage: outputs per row (NaN where failed) and failures."""

    outputs: dict[str, NDArray[np.float64]]
    failures: dict[int, str]
    n_unique: int
    n_computed: int
    compute_seconds: float
    wall_seconds: float
    returned: set[str] = field(default_factory=set)

    @property
    def ok(self) -> NDArray[np.bool_]:
        n = len(next(iter(self.outputs.values()))) if self.outputs else 0
        mask = np.ones(n, dtype=bool)
        if self.failures:
            mask[list(self.failures)] = False
        return mask


class Progress:
    """Rich progress bars on stderr; silent when ``quiet`` or stderr is not a terminal."""

    def __init__(self, quiet: bool = True) -> None:
        self._bar = None
        if not quiet:
            from rich.console import Console

            console = Console(stderr=True)
            if console.is_terminal:
                from rich.progress import (
                    BarColumn,
                    MofNCompleteColumn,
                    TimeElapsedColumn,
                )
                from rich.progress import Progress as RichProgress

                self._bar = RichProgress(
                    "{task.description}",
                    BarColumn(),
                    MofNCompleteColumn(),
                    TimeElapsedColumn(),
                    console=console,
                    transient=False,
                )

    def __enter__(self) -> Progress:
        if self._bar is not None:
            self._bar.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.stop()

    def task(self, description: str, total: int) -> Callable[[int], None]:
        """Start a bar; returns a function that advances it."""
        if self._bar is None:
            return lambda n: None
        tid = self._bar.add_task(description, total=total)
        return lambda n: self._bar.advance(tid, n)


@dataclass
class _Context:
    study: StudyConfig
    model: Model
    spec: ModelSpec
    store: EvaluationStore
    executor: Executor
    progress: Progress
    outputs: list[str]
    batch_size: int
    designs: dict[str, NDArray[np.float64]]
    design_of: dict[str, str]
    x_mc: NDArray[np.float64]
    surrogate_classes: dict[str, type] = field(default_factory=dict)


# -- validation ----------------------------------------------------------------------------
def _plugin(kind: str, name: str, where: str) -> type:
    try:
        return get_registry().get(kind, name).cls  # type: ignore[arg-type]
    except UnknownPluginError as exc:
        raise UnknownPluginError(where, exc.problem, exc.fix) from None


def _close(name: str, known: Sequence[str]) -> str:
    import difflib

    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.5)
    return f"did you mean {close[0]!r}?" if close else f"known: {', '.join(known)}"


def build_model(study: StudyConfig) -> tuple[Model, ModelSpec]:
    """Instantiate the study's model and the spec workers rebuild it from."""
    cls = _plugin("model", study.model.name, "model.name")
    try:
        model = uqcore.load_model(study.model.name, **study.model.options)
    except UQInputError as exc:
        field_ = exc.field.replace(f"model.{study.model.name}.", "model.options.")
        raise UQInputError(field_, exc.problem, exc.fix) from None
    return model, ModelSpec(study.model.name, cls, dict(study.model.options))


def make_surrogate(cfg: SurrogateConfig, cls: type, study: StudyConfig) -> Any:
    """A fresh surrogate; ``distributions`` is passed when its class declares
    ``needs_distributions = True``."""
    params = dict(cfg.params)
    if getattr(cls, "needs_distributions", False):
        params.setdefault("distributions", [p.as_dict() for p in study.random])
    try:
        return uqcore.load_surrogate(cfg.name, **params)
    except UQInputError as exc:
        raise UQInputError(
            f"surrogate.{cfg.label}.params" + exc.field.split(cfg.name, 1)[-1],
            exc.problem,
            exc.fix,
        ) from None


def validate_study(study: StudyConfig, model: Model) -> dict[str, Any]:
    """Check the study against the model and the registered plugins; draw the designs.

    Returns the analysed outputs, the training design, the Monte Carlo design and the
    surrogate classes. Raises :class:`UQInputError` naming the field at fault.
    """
    inputs = model.input_names()
    for p in study.random:
        if p.name not in inputs:
            raise UQInputError(
                f"random.{p.name}", f"not an input of model {model.name!r}", _close(p.name, inputs)
            )
    for name in [*study.fixed, *study.sweep]:
        if name not in inputs:
            raise UQInputError(
                f"fixed.{name}", f"not an input of model {model.name!r}", _close(name, inputs)
            )
    model_outputs = model.output_names()
    outputs = list(study.outputs.names or model_outputs)
    for name in outputs:
        if name not in model_outputs:
            raise UQInputError(
                "outputs.names",
                f"{name!r} is not an output of {model.name!r}",
                _close(name, model_outputs),
            )
    if isinstance(study.outputs.levels, dict):
        for name in study.outputs.levels:
            if name not in outputs:
                raise UQInputError(
                    f"outputs.levels.{name}", "not an analysed output", _close(name, outputs)
                )
    d = len(study.random)

    def draw(sampler_name, params, n, seed, where):
        _plugin("sampler", sampler_name, f"{where}.sampler")
        try:
            sampler = uqcore.load_sampler(sampler_name, **params)
        except UQInputError as exc:
            raise UQInputError(
                f"{where}.params" + exc.field.split(sampler_name, 1)[-1], exc.problem, exc.fix
            ) from None
        fixed_n = sampler.design_size(d)
        if n is None:
            n = fixed_n
        elif fixed_n is not None and n != fixed_n:
            raise UQInputError(
                f"{where}.size",
                f"{sampler_name!r} gives {fixed_n} points for {d} input(s), not {n}",
                f"leave {where}.size out, or set it to {fixed_n}",
            )
        if n is None:
            raise UQInputError(f"{where}.size", "missing", "give the number of points")
        x = np.asarray(sampler.sample(list(study.random), n, seed), dtype=float)
        if x.ndim != 2 or x.shape[1] != d or not np.all(np.isfinite(x)):
            raise RuntimeError(
                f"sampler {sampler_name!r} returned a design of shape {x.shape} for {d} parameters"
            )
        return x

    mc = study.monte_carlo
    x_mc = draw(mc.sampler, mc.params, mc.size, mc.seed, "monte_carlo")
    if x_mc.shape[0] != mc.size:
        raise UQInputError("monte_carlo.sampler", f"{mc.sampler!r} ignores the sample size")
    designs: dict[str, NDArray[np.float64]] = {}
    design_of: dict[str, str] = {}
    classes: dict[str, type] = {}
    if study.design is not None:
        des = study.design
        designs["design"] = draw(des.sampler, des.params, des.size, des.seed, "design")
    for cfg in study.surrogates:
        key = "design"
        if cfg.design is not None:
            key = f"surrogate.{cfg.label}.design"
            des = cfg.design
            designs[key] = draw(des.sampler, des.params, des.size, des.seed, key)
        design_of[cfg.label] = key
        cls = _plugin("surrogate", cfg.name, f"surrogate.{cfg.label}")
        classes[cfg.label] = cls
        needed = make_surrogate(cfg, cls, study).n_coefficients(d)
        n_points = designs[key].shape[0]
        if n_points < needed:
            raise UQInputError(
                f"surrogate.{cfg.label}",
                f"{cfg.name} has {needed} coefficients in {d} dimension(s) but the design "
                f"has {n_points} points",
                f"give {key} at least {needed} points ({key}.size >= {needed}, or the "
                "sampler's parameters for a fixed-size design)",
            )
    for case in study.cases():  # range checks of every design point, before any run
        for x in (x_mc, *designs.values()):
            model.prepare_inputs(_inputs(study, x, case))
    return {
        "outputs": outputs,
        "designs": designs,
        "design_of": design_of,
        "x_mc": x_mc,
        "classes": classes,
    }


def _inputs(study: StudyConfig, x: NDArray[np.float64], fixed: Mapping[str, float]):
    n = x.shape[0]
    cols = {p.name: x[:, j] for j, p in enumerate(study.random)}
    cols.update({k: np.full(n, float(v)) for k, v in fixed.items()})
    return cols


def check_out_dir(out: Path, resume: bool) -> None:
    """Refuse to overwrite a non-empty output directory unless resuming it."""
    if out.exists() and not out.is_dir():
        raise UQInputError("--out", f"{out} is a file", "choose a directory")
    non_empty = out.exists() and any(out.iterdir())
    if non_empty and not resume:
        raise UQInputError(
            "--out",
            f"{out} exists and is not empty",
            "pass --resume to continue that run, or choose another --out",
        )
    if non_empty and resume and not (out / STORE_NAME).exists():
        raise UQInputError(
            "--resume", f"{out} holds no {STORE_NAME} to resume", "choose the --out of a uq run"
        )


# -- full-model evaluation through the store -----------------------------------------------
def evaluate_full(
    ctx: _Context, x: NDArray[np.float64], fixed: Mapping[str, float], label: str
) -> Evaluation:
    """Evaluate the design ``x`` at ``fixed`` on the full model, reusing stored results."""
    return evaluate_inputs(ctx, _inputs(ctx.study, x, fixed), label)


def prefetch_training(ctx: _Context) -> Evaluation | None:
    """Evaluate the mean points and training designs of every case in one pass.

    A batched model costs far less per sample in one call of all cases' few training runs
    than in one small call per case; the results land in the store, so each case then
    finds its runs there, with the compute time per run of that shared batch.
    """
    study = ctx.study
    designs = list(ctx.designs.values())
    if study.outputs.deterministic:
        designs.insert(0, np.array([[p.mean for p in study.random]]))
    parts = [_inputs(study, x, fixed) for fixed in study.cases() for x in designs]
    if not parts:
        return None
    inputs = {name: np.concatenate([part[name] for part in parts]) for name in parts[0]}
    return evaluate_inputs(ctx, inputs, "training designs of all cases")


def evaluate_inputs(
    ctx: _Context, inputs: Mapping[str, NDArray[np.float64]], label: str
) -> Evaluation:
    """Evaluate model ``inputs`` (name -> array) on the full model, reusing stored results."""
    start = time.perf_counter()
    prepared = ctx.model.prepare_inputs(inputs)
    keys = evaluation_keys(ctx.spec.name, ctx.model.cache_key(), prepared)
    first: dict[str, int] = {}
    for row, key in enumerate(keys):
        first.setdefault(key, row)
    unique = list(first)
    known: dict[str, StoredEvaluation] = ctx.store.get(unique)
    tasks: list[tuple[list[str], list[int]]] = []
    for s in range(0, len(unique), ctx.batch_size):
        missing = [k for k in unique[s : s + ctx.batch_size] if k not in known]
        if missing:
            tasks.append((missing, [first[k] for k in missing]))
    batches = [{n: a[rows] for n, a in prepared.items()} for _, rows in tasks]
    n_computed = sum(len(k) for k, _ in tasks)
    advance = ctx.progress.task(label, len(unique)) if n_computed else (lambda n: None)
    advance(len(unique) - n_computed)
    for i, res in ctx.executor.run(ctx.spec, batches):
        bkeys, _ = tasks[i]
        for name, value in res.outputs.items():
            if value.shape != (len(bkeys),):
                raise RuntimeError(
                    f"model {ctx.spec.name!r} returned {name} of shape {value.shape} for "
                    f"{len(bkeys)} samples; the study runner needs one number per sample"
                )
        ctx.store.put(
            ctx.spec.name,
            ctx.model.cache_key(),
            bkeys,
            batches[i],
            res.outputs,
            res.failures,
            res.seconds,
        )
        per = res.seconds / max(len(bkeys), 1)
        for j, key in enumerate(bkeys):
            outs = {name: float(v[j]) for name, v in res.outputs.items()}
            known[key] = StoredEvaluation(outs, res.failures.get(j), per)
        advance(len(bkeys))
    outputs = {
        name: np.array([known[k].outputs.get(name, np.nan) for k in keys], dtype=float)
        for name in ctx.model.output_names()
    }
    failures = {row: known[k].failure for row, k in enumerate(keys) if known[k].failure}
    returned: set[str] = set()
    for k in unique:
        returned.update(known[k].outputs)
    return Evaluation(
        outputs=outputs,
        failures=failures,
        n_unique=len(unique),
        n_computed=n_computed,
        compute_seconds=float(sum(known[k].seconds for k in unique)),
        wall_seconds=time.perf_counter() - start,
        returned=returned,
    )


# -- one case ------------------------------------------------------------------------------
def _failure_summary(failures: Mapping[int, str]) -> dict[str, Any]:
    reasons: dict[str, int] = {}
    for reason in failures.values():
        reasons[reason] = reasons.get(reason, 0) + 1
    return {
        "n_failed": len(failures),
        "failure_reasons": reasons,
        "failed_samples": {str(k): v for k, v in sorted(failures.items())},
    }


def _curves(sur: Any, study: StudyConfig, x_mc: NDArray[np.float64]) -> dict[str, Any]:
    """The surrogate along each random input through the mean of the others."""
    means = np.array([p.mean for p in study.random])
    out = {}
    for j, p in enumerate(study.random):
        grid = np.linspace(x_mc[:, j].min(), x_mc[:, j].max(), CURVE_POINTS)
        pts = np.tile(means, (CURVE_POINTS, 1))
        pts[:, j] = grid
        out[p.name] = {"x": grid, "y": np.asarray(sur.predict(pts), dtype=float)}
    return out


def _run_surrogate(
    ctx: _Context,
    cfg: SurrogateConfig,
    x: NDArray[np.float64],
    training: Evaluation,
    case: dict[str, Any],
    outputs: Sequence[str],
) -> tuple[dict[str, Any], dict[str, NDArray[np.float64]]]:
    study = ctx.study
    entry: dict[str, Any] = {
        "kind": "surrogate",
        "surrogate": cfg.name,
        "params": cfg.params,
        "n_model_evaluations": training.n_unique,
        "n_training_points": int(x.shape[0]),
        "warnings": [],
        "cross_validation": {},
        "curves": {},
    }
    timings = {"training_model": training.compute_seconds, "fit": 0.0, "predict": 0.0}
    timings["cross_validation"] = 0.0
    samples: dict[str, NDArray[np.float64]] = {}
    regimes: dict[str, Any] = {}
    for out in outputs:
        y = training.outputs[out]
        ok = np.isfinite(y) & training.ok
        if not ok.all():
            entry["warnings"].append(
                f"{out}: {int((~ok).sum())} failed training point(s) left out of the fit"
            )
        sur = make_surrogate(cfg, ctx.surrogate_classes[cfg.label], study)
        needed = sur.n_coefficients(x.shape[1])
        if ok.sum() < needed:
            entry["warnings"].append(
                f"{out}: only {int(ok.sum())} successful training points for {needed} "
                "coefficients; not fitted"
            )
            continue
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                sur.fit(x[ok], y[ok])
        except Exception as exc:  # recorded, the other methods go on
            entry["warnings"].append(f"{out}: fit failed: {type(exc).__name__}: {exc}")
            continue
        t1 = time.perf_counter()
        for msg in dict.fromkeys(str(w.message) for w in caught):
            entry["warnings"].append(f"{out}: fit: {msg}")
        pred = np.asarray(sur.predict(ctx.x_mc), dtype=float).ravel()
        t2 = time.perf_counter()
        timings["fit"] += t1 - t0
        timings["predict"] += t2 - t1
        bad = ~np.isfinite(pred)
        if bad.any():
            entry["warnings"].append(f"{out}: {int(bad.sum())} non-finite predictions left out")
        samples[out] = pred
        if cfg.cross_validation != "none" and hasattr(sur, "cross_validation_error"):
            folds = None if cfg.cross_validation == "loo" else int(cfg.cross_validation)
            t3 = time.perf_counter()
            try:
                with warnings.catch_warnings():  # refits on fewer points warn as the fit did
                    warnings.simplefilter("ignore")
                    entry["cross_validation"][out] = sur.cross_validation_error(x[ok], y[ok], folds)
            except Exception as exc:
                entry["warnings"].append(f"{out}: cross-validation failed: {exc}")
            timings["cross_validation"] += time.perf_counter() - t3
        if hasattr(sur, "regime_statistics"):
            try:
                reg = sur.regime_statistics(ctx.x_mc)
            except Exception as exc:
                entry["warnings"].append(f"{out}: regime statistics failed: {exc}")
                reg = None
            if reg is not None:
                regimes[out] = reg
        entry["curves"][out] = _curves(sur, study, ctx.x_mc)
        if hasattr(sur, "to_dict"):
            try:
                entry.setdefault("fitted", {})[out] = sur.to_dict()
            except Exception as exc:  # a surrogate that cannot be stored is still used
                entry["warnings"].append(f"{out}: fitted surrogate not saved: {exc}")
    if regimes:
        entry["regime_statistics"] = regimes
    entry["timings"] = timings
    entry["seconds"] = timings["training_model"] + timings["fit"] + timings["predict"]
    for w in entry["warnings"]:
        case["warnings"].append(f"{cfg.label}: {w}")
    return entry, samples


def _run_case(ctx: _Context, index: int, fixed: dict[str, float]) -> dict[str, Any]:
    study = ctx.study
    case: dict[str, Any] = {
        "index": index,
        "fixed": fixed,
        "swept": {k: fixed[k] for k in study.sweep},
        "warnings": [],
        "methods": {},
    }
    tag = f"case {index + 1}" + (
        " (" + ", ".join(f"{k}={v:g}" for k, v in case["swept"].items()) + ")"
        if case["swept"]
        else ""
    )
    stages: list[Evaluation] = []
    det = None
    if study.outputs.deterministic:
        means = np.array([[p.mean for p in study.random]])
        det = evaluate_full(ctx, means, fixed, f"{tag}: mean point")
        stages.append(det)
    samples: dict[str, dict[str, NDArray[np.float64]]] = {}
    trainings: dict[str, Evaluation] = {}
    for key, x in ctx.designs.items():
        what = "training design" if key == "design" else f"training design of {key[10:-7]}"
        trainings[key] = evaluate_full(ctx, x, fixed, f"{tag}: {what}")
        stages.append(trainings[key])
    nref = study.monte_carlo.reference
    ref = None
    if nref:
        ref = evaluate_full(ctx, ctx.x_mc[:nref], fixed, f"{tag}: full-model Monte Carlo")
        stages.append(ref)
    # outputs the model computed at all (e.g. not flutter_speed unless asked for)
    returned = set().union(*(st.returned for st in stages))
    outputs = [o for o in ctx.outputs if o in returned]
    absent = [o for o in ctx.outputs if o not in returned]
    case["outputs"] = outputs
    if absent:
        note = f"outputs not computed by the model: {', '.join(absent)}"
        if study.outputs.names is None:
            case["notes"] = [note]
        else:
            case["warnings"].append(note)
    if det is not None:
        case["deterministic"] = {
            "inputs": {p.name: p.mean for p in study.random},
            "outputs": {o: float(det.outputs[o][0]) for o in outputs},
            "failure": det.failures.get(0),
        }
    summaries: dict[str, dict[str, Any]] = {}
    for key, x in ctx.designs.items():
        training = trainings[key]
        summaries[key] = {
            "n": int(x.shape[0]),
            "n_unique": training.n_unique,
            "inputs": {p.name: x[:, j] for j, p in enumerate(study.random)},
            "outputs": {o: training.outputs[o] for o in outputs},
            **_failure_summary(training.failures),
            "seconds": training.compute_seconds,
        }
        if training.failures:
            what = "training design" if key == "design" else f"training design of {key[10:-7]}"
            case["warnings"].append(
                f"{what}: {len(training.failures)} of {x.shape[0]} points failed"
            )
    if "design" in summaries:
        case["training"] = summaries["design"]
    for cfg in study.surrogates:
        key = ctx.design_of[cfg.label]
        entry, sample = _run_surrogate(ctx, cfg, ctx.designs[key], trainings[key], case, outputs)
        if key != "design":
            entry["training"] = summaries[key]
        case["methods"][cfg.label] = entry
        samples[cfg.label] = sample
    if ref is not None:
        case["methods"]["full"] = {
            "kind": "model",
            "n_model_evaluations": ref.n_unique,
            "seconds": ref.compute_seconds,
            "timings": {"model": ref.compute_seconds, "wall": ref.wall_seconds},
            **_failure_summary(ref.failures),
        }
        if ref.failures:
            case["warnings"].append(
                f"full: {len(ref.failures)} of {nref} Monte Carlo evaluations failed"
            )
        samples["full"] = {o: ref.outputs[o] for o in outputs}
    _statistics(ctx, case, samples, outputs)
    case["_samples"] = samples
    return case


def _statistics(
    ctx: _Context,
    case: dict[str, Any],
    samples: Mapping[str, Mapping[str, NDArray[np.float64]]],
    outputs: Sequence[str],
) -> None:
    o = ctx.study.outputs
    for entry in case["methods"].values():
        entry["stats"] = {}
    for out in outputs:
        finite = {m: s[out][np.isfinite(s[out])] for m, s in samples.items() if out in s}
        edges = stats.common_edges(list(finite.values()), o.bins)
        for method, x in finite.items():
            st = stats.summarize(x, o.levels_for(out), o.quantiles, edges, o.confidence)
            st["n_excluded"] = int(samples[method][out].size - x.size)
            if method != "full" and "full" in finite:
                st["ks_distance"] = stats.ks_distance(x, finite["full"])
            case["methods"][method]["stats"][out] = st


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
    """Run ``study`` into ``out_dir``; returns the results (also in ``results.json``).

    ``executor`` overrides the study's ``[run]`` table; ``resume`` continues a run whose
    evaluation store is in ``out_dir``; ``source_text``, the study file as written, is
    copied to ``study.source.toml`` beside the resolved ``study.toml``.
    """
    t_start = time.perf_counter()
    out = Path(out_dir)
    model, spec = build_model(study)
    checked = validate_study(study, model)
    check_out_dir(out, resume)
    out.mkdir(parents=True, exist_ok=True)
    store = EvaluationStore(out / STORE_NAME, study.study_hash())
    (out / "study.toml").write_text(study.to_toml())
    if source_text is not None:
        (out / "study.source.toml").write_text(source_text)
    own_executor = executor is None
    if executor is None:
        executor = make_executor(study.run.executor, study.run.workers, study.run.scheduler)
    results: dict[str, Any] = {
        "uqcore_version": uqcore.__version__,
        "study": study.to_dict(),
        "study_hash": study.study_hash(),
        "model": {"name": study.model.name, "cache_key": model.cache_key()},
        "random": [p.as_dict() for p in study.random],
        "units": {s.name: s.unit for s in (*model.inputs, *model.outputs)},
        "outputs": checked["outputs"],
        "exceedance_ci_method": f"{stats.CI_METHOD} {study.outputs.confidence:.0%}",
        "cases": [],
    }
    try:
        with Progress(quiet) as progress:
            ctx = _Context(
                study=study,
                model=model,
                spec=spec,
                store=store,
                executor=executor,
                progress=progress,
                outputs=checked["outputs"],
                batch_size=study.run.batch_size,
                designs=checked["designs"],
                design_of=checked["design_of"],
                x_mc=checked["x_mc"],
                surrogate_classes=checked["classes"],
            )
            prefetch_training(ctx)
            for i, fixed in enumerate(study.cases()):
                case = _run_case(ctx, i, fixed)
                samples = case.pop("_samples")
                _write_samples(out, study, case, samples, checked["x_mc"], case["outputs"])
                results["cases"].append(case)
    finally:
        store.close()
        if own_executor:
            executor.close()
    results["outputs"] = [
        o for o in checked["outputs"] if any(o in c["outputs"] for c in results["cases"])
    ]
    results["run"] = {**executor.describe(), "batch_size": study.run.batch_size}
    results["timings"] = {"wall": time.perf_counter() - t_start}
    results = to_jsonable(results)  # exactly what results.json holds
    write_results(out, results)
    if study.run.figures if figures is None else figures:
        from uqcore.plotting import render_figures

        results["figures"] = [str(p.name) for p in render_figures(results, out)]
    return results


def _write_samples(
    out: Path,
    study: StudyConfig,
    case: dict[str, Any],
    samples: Mapping[str, Mapping[str, NDArray[np.float64]]],
    x_mc: NDArray[np.float64],
    outputs: Sequence[str],
) -> None:
    i = case["index"]
    cols: dict[str, Any] = {p.name: x_mc[:, j] for j, p in enumerate(study.random)}
    for method, s in samples.items():
        for o in outputs:
            if o in s:
                cols[f"{method}:{o}"] = s[o]
    case["samples_file"] = write_csv(out / f"samples_case{i}.csv", cols).name
    if "training" in case:
        tr = case["training"]
        tcols = {**tr["inputs"], **tr["outputs"]}
        case["training_file"] = write_csv(out / f"training_case{i}.csv", tcols).name
    for label, entry in case["methods"].items():
        if "training" in entry:
            tr = entry["training"]
            tcols = {**tr["inputs"], **tr["outputs"]}
            name = f"training_case{i}_{label}.csv"
            entry["training_file"] = write_csv(out / name, tcols).name
