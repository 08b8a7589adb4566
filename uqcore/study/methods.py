"""The methods of a case: each surrogate fitted and sampled, the full model's Monte Carlo,
and the statistics that compare them on shared bins.

Pure with respect to their inputs: each function returns a new :class:`MethodRun` (the
deterministic entry of results.json, the samples, the timings and the warnings) and
mutates nothing it is given.
"""

from __future__ import annotations

import re
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uqcore.errors import plural
from uqcore.study import stats
from uqcore.study.evaluation import Evaluation
from uqcore.study.plan import StudyPlan, SurrogatePlan
from uqcore.study.results import FailureSummary, MethodEntry

#: The label of the full model's Monte Carlo among the methods.
FULL = "full"
CURVE_POINTS = 101

_TIME = re.compile(r"\bt\s*=\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*s\b")


@dataclass
class MethodRun:
    """What one method gives for a case: its results.json entry (deterministic), its
    Monte Carlo samples per output, its timings (seconds per part) and its warnings."""

    entry: MethodEntry
    samples: dict[str, NDArray[np.float64]]
    timings: dict[str, float]
    warnings: list[str] = field(default_factory=list)
    intervals: dict[str, dict[str, Any]] = field(default_factory=dict)  # output -> CI

    @property
    def seconds(self) -> float:
        """The method's compute time: training runs, fits and predictions (or the full
        model's runs)."""
        t = self.timings
        if "model" in t:
            return t["model"]
        return t["training_model"] + t["fit"] + t["predict"] + t.get("suggest", 0.0)


def failure_kind(reason: str) -> str:
    """The category of a failure reason: ``"diverged: ... at t = 0.73 s"`` -> ``"diverged"``."""
    head = reason.split(":", 1)[0] if ":" in reason else _TIME.sub("", reason)
    return head.strip().removesuffix(" at").strip() or reason


def failure_summary(failures: Mapping[int, str]) -> FailureSummary:
    """Failures counted by kind (``failure_reasons``), the times in the reasons by kind
    (``failure_times``, sorted; only where reasons give one) and each sample's reason."""
    reasons: dict[str, int] = {}
    times: dict[str, list[float]] = {}
    for reason in failures.values():
        kind = failure_kind(reason)
        reasons[kind] = reasons.get(kind, 0) + 1
        found = _TIME.search(reason)
        if found:
            times.setdefault(kind, []).append(float(found.group(1)))
    summary: FailureSummary = {"n_failed": len(failures), "failure_reasons": reasons}
    if times:
        summary["failure_times"] = {k: sorted(v) for k, v in times.items()}
    summary["failed_samples"] = {str(k): v for k, v in sorted(failures.items())}
    return summary


def curves(sur: Any, plan: StudyPlan) -> dict[str, dict[str, NDArray[np.float64]]]:
    """The surrogate along each random input through the mean of the others."""
    means = plan.mean_point[0]
    out = {}
    for j, p in enumerate(plan.study.random):
        grid = np.linspace(plan.x_mc[:, j].min(), plan.x_mc[:, j].max(), CURVE_POINTS)
        pts = np.tile(means, (CURVE_POINTS, 1))
        pts[:, j] = grid
        out[p.name] = {"x": grid, "y": np.asarray(sur.predict(pts), dtype=float)}
    return out


def run_surrogate(
    plan: StudyPlan,
    surrogate: SurrogatePlan,
    training: Evaluation,
    outputs: Sequence[str],
    x: NDArray[np.float64] | None = None,
) -> MethodRun:
    """Fit ``surrogate`` on the successful training points ``x`` (default: its design's;
    an adaptive design's of the case) one fit per output, predict the Monte Carlo sample
    and bound its statistics (``statistic_intervals``); a failing fit is a warning, the
    others go on."""
    cfg = surrogate.config
    x = plan.design(surrogate.design).x if x is None else x
    entry: MethodEntry = {
        "kind": "surrogate",
        "surrogate": cfg.name,
        "params": dict(cfg.params),
        "n_model_evaluations": training.n_unique,
        "n_training_points": int(x.shape[0]),
        "warnings": [],
        "cross_validation": {},
        "curves": {},
    }
    notes = entry["warnings"]
    timings = {"training_model": training.compute_seconds, "fit": 0.0, "predict": 0.0}
    timings["cross_validation"] = 0.0
    samples: dict[str, NDArray[np.float64]] = {}
    intervals: dict[str, dict[str, Any]] = {}
    regimes: dict[str, Any] = {}
    fitted: dict[str, Any] = {}
    for out in outputs:
        y = training.outputs[out]
        ok = np.isfinite(y) & training.ok
        if not ok.all():
            notes.append(f"{out}: {int((~ok).sum())} failed training point(s) left out of the fit")
        sur = surrogate.fresh()
        needed = sur.n_coefficients(x.shape[1])
        if ok.sum() < needed:
            notes.append(
                f"{out}: only {plural(int(ok.sum()), 'successful training point')} for "
                f"{plural(needed, 'coefficient')}; not fitted"
            )
            continue
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                sur.fit(x[ok], y[ok])
        except Exception as exc:  # recorded, the other methods go on
            notes.append(f"{out}: fit failed: {type(exc).__name__}: {exc}")
            continue
        t1 = time.perf_counter()
        for msg in dict.fromkeys(str(w.message) for w in caught):
            notes.append(f"{out}: fit: {msg}")
        pred = np.asarray(sur.predict(plan.x_mc), dtype=float).ravel()
        t2 = time.perf_counter()
        timings["fit"] += t1 - t0
        timings["predict"] += t2 - t1
        bad = ~np.isfinite(pred)
        if bad.any():
            notes.append(f"{out}: {int(bad.sum())} non-finite predictions counted as failures")
        samples[out] = pred
        if cfg.cross_validation != "none":
            folds = None if cfg.cross_validation == "loo" else int(cfg.cross_validation)
            t3 = time.perf_counter()
            try:
                with warnings.catch_warnings():  # refits on fewer points warn as the fit did
                    warnings.simplefilter("ignore")
                    entry["cross_validation"][out] = sur.cross_validation_error(x[ok], y[ok], folds)
            except Exception as exc:
                notes.append(f"{out}: cross-validation failed: {exc}")
            timings["cross_validation"] += time.perf_counter() - t3
        try:
            reg = sur.regime_statistics(plan.x_mc)
        except Exception as exc:
            notes.append(f"{out}: regime statistics failed: {exc}")
            reg = None
        if reg is not None:
            regimes[out] = reg
        entry["curves"][out] = curves(sur, plan)
        try:
            fitted[out] = sur.to_dict()
        except Exception as exc:  # a surrogate that cannot be stored is still used
            notes.append(f"{out}: fitted surrogate not saved: {exc}")
        t4 = time.perf_counter()
        try:
            if not callable(getattr(sur, "statistic_intervals", None)):
                continue  # not a uqcore Surrogate: no error estimate
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                intervals[out] = surrogate_ci(sur, x[ok], y[ok], plan, out)
        except Exception as exc:
            notes.append(f"{out}: statistic intervals failed: {type(exc).__name__}: {exc}")
        timings["intervals"] = timings.get("intervals", 0.0) + time.perf_counter() - t4
    if fitted:
        entry["fitted"] = fitted
    if regimes:
        entry["regime_statistics"] = regimes
    notes = [f"{cfg.label}: {w}" for w in notes]
    return MethodRun(entry, samples, timings, notes, intervals)


def surrogate_ci(
    sur: Any, x: NDArray[np.float64], y: NDArray[np.float64], plan: StudyPlan, output: str
) -> dict[str, Any]:
    """The surrogate's own error on its mean, std and ``P(output > level)`` over the
    Monte Carlo sample (:meth:`Surrogate.statistic_intervals`), in the form of the
    statistics: ``{"method", "confidence", "mean": [lo, hi], "std": [lo, hi],
    "exceedance": {level: [lo, hi]}}``."""
    o = plan.study.outputs
    levels = o.levels_for(output)
    rep = sur.statistic_intervals(x, y, plan.x_mc, levels, o.confidence)
    exceedance = {
        stats.level_key(item["level"]): [float(v) for v in item["interval"]]
        for item in rep["exceedance"]
    }
    return {
        "method": str(rep["method"]),
        "confidence": float(rep["confidence"]),
        "mean": [float(v) for v in rep["mean"]["interval"]],
        "std": [float(v) for v in rep["std"]["interval"]],
        "exceedance": exceedance,
    }


def run_full(reference: Evaluation, outputs: Sequence[str]) -> MethodRun:
    """The full model's Monte Carlo (the reference) as a method."""
    entry: MethodEntry = {
        "kind": "model",
        "n_model_evaluations": reference.n_unique,
        **failure_summary(reference.failures),
    }
    notes = []
    if reference.failures:
        notes.append(
            f"{FULL}: {len(reference.failures)} of {reference.n} Monte Carlo evaluations failed"
        )
    return MethodRun(
        entry,
        {o: reference.outputs[o] for o in outputs},
        {"model": reference.compute_seconds, "wall": reference.wall_seconds},
        notes,
    )


def case_statistics(
    plan: StudyPlan,
    samples: Mapping[str, Mapping[str, NDArray[np.float64]]],
    outputs: Sequence[str],
) -> dict[str, dict[str, dict[str, Any]]]:
    """Statistics of every method and output over shared histogram bins (method ->
    output -> statistics).

    A non-finite value (a failed run, a non-finite prediction) is a failure: it counts in
    ``P(failure)`` and as exceeding every level. Each surrogate's Kolmogorov-Smirnov
    distance to the full model is computed on the points where the full model gave a
    result, the same points on both sides.
    """
    o = plan.study.outputs
    result: dict[str, dict[str, dict[str, Any]]] = {m: {} for m in samples}
    for out in outputs:
        finite = {m: s[out][np.isfinite(s[out])] for m, s in samples.items() if out in s}
        edges = stats.common_edges(list(finite.values()), o.bins)
        full = samples.get(FULL, {}).get(out)
        for method, x in finite.items():
            n_failed = int(samples[method][out].size - x.size)
            st = stats.summarize(x, o.levels_for(out), o.quantiles, edges, o.confidence, n_failed)
            st["n_excluded"] = n_failed
            if method != FULL and full is not None:
                pred = samples[method][out]
                scored = np.isfinite(pred)
                scored[: full.size] &= np.isfinite(full)
                st["ks_distance"] = stats.ks_distance(pred[scored], finite[FULL])
                st["ks_points"] = int(scored.sum())
            result[method][out] = st
    return result
