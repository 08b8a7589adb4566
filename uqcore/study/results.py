"""Writing and reading a study's results: ``results.json``, ``timings.json`` and CSV.

``results.json`` holds the deterministic content of a run only: the same study gives the
same bytes whatever the executor, batch size or machine, and a resumed run the same bytes
as an uninterrupted one. Everything that depends on the clock or on how the work was
distributed (seconds, the compute-time cost ratio, the executor) is in ``timings.json``
beside it. The typed dictionaries below are the schema of both files, read by the
plotting, the report and the command line.

Both files are strict JSON: NaN and infinities are written as ``null``. Floats are
written with Python's shortest round-trip representation, so numbers read back are
bit-identical to the numbers computed. The CSV files do the same (empty cell: no value).
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqcore.errors import UQInputError

RESULTS_NAME = "results.json"
TIMINGS_NAME = "timings.json"


# -- the schema of results.json ------------------------------------------------------------
class FailureSummary(TypedDict, total=False):
    """Failed full-model runs of a stage: counted by kind, with each sample's reason."""

    n_failed: int
    failure_reasons: dict[str, int]  # kind ("diverged", "non-finite y") -> count
    failure_times: dict[str, list[float]]  # kind -> sorted times named in the reasons
    failed_samples: dict[str, str]  # row -> full reason


class OutputStatistics(TypedDict, total=False):
    """Statistics of one method's sample of one output (see :mod:`uqcore.study.stats`)."""

    n: int  # finite outcomes
    mean: float
    std: float
    min: float
    max: float
    quantiles: dict[str, float]
    n_failed: int  # failed outcomes (counted as exceeding every level)
    failure_probability: float
    failure_ci: list[float]
    exceedance: dict[str, float]
    exceedance_count: dict[str, int]
    exceedance_ci: dict[str, list[float]]
    exceedance_ci_method: str
    histogram: dict[str, list[float]]
    n_excluded: int  # the same as n_failed (kept for older readers)
    ks_distance: float  # to the full model, on the points where it gave a result
    ks_points: int
    surrogate_ci: SurrogateInterval  # a surrogate's own error (statistic_intervals)


class SurrogateInterval(TypedDict):
    """A surrogate's own error on its statistics: ``[lower, upper]`` of the mean, the std
    and each ``P(out > level)`` (key: the level), from ``Surrogate.statistic_intervals``
    at the study's confidence, its Monte Carlo error included."""

    method: str  # e.g. "boundary range + regional jackknife", "gp posterior", "jackknife"
    confidence: float
    mean: list[float]
    std: list[float]
    exceedance: dict[str, list[float]]


class TrainingSummary(FailureSummary, total=False):
    """A training design run on the full model."""

    n: int
    n_unique: int
    inputs: dict[str, ArrayLike]  # lists of floats in the file
    outputs: dict[str, ArrayLike]
    round: ArrayLike  # adaptive designs: the round each point was added in (0: initial)


class AdaptiveDesign(TypedDict):
    """An adaptive design's settings and how many rounds it took."""

    strategy: str  # "adaptive"
    output: str  # the output whose levels drove the suggestions
    levels: list[float]
    size: int
    batch: int
    n_initial: int
    n_rounds: int


class CostRatio(TypedDict):
    """Full Monte Carlo / method: the deterministic part (model runs)."""

    model_runs: float


class MethodEntry(FailureSummary, total=False):
    """One method of a case: a surrogate (``kind = "surrogate"``) or the full model's
    Monte Carlo (``kind = "model"``, label ``full``)."""

    kind: str
    surrogate: str
    params: dict[str, Any]
    n_model_evaluations: int
    n_training_points: int
    warnings: list[str]
    cross_validation: dict[str, dict[str, Any]]
    curves: dict[str, dict[str, dict[str, Any]]]  # output -> input -> {"x", "y"}
    fitted: dict[str, dict[str, Any]]
    regime_statistics: dict[str, Any]
    training: TrainingSummary  # a surrogate's own design
    adaptive_design: AdaptiveDesign
    training_file: str
    stats: dict[str, OutputStatistics]
    cost_ratio: CostRatio


class Deterministic(TypedDict):
    """The model at the mean of the random inputs."""

    inputs: dict[str, float]
    outputs: dict[str, float]
    failure: str | None


class CaseResult(TypedDict, total=False):
    """One case: a combination of the swept values, labelled e.g. ``velocity=23``."""

    index: int
    label: str  # naming.case_label of the swept values; "" when nothing is swept
    fixed: dict[str, float]
    swept: dict[str, float]
    outputs: list[str]
    notes: list[str]
    warnings: list[str]
    deterministic: Deterministic
    training: TrainingSummary
    methods: dict[str, MethodEntry]
    samples_file: str
    training_file: str


class Results(TypedDict, total=False):
    """The whole of ``results.json``."""

    uqcore_version: str
    study: dict[str, Any]
    study_hash: str
    model: dict[str, Any]
    random: list[dict[str, Any]]
    units: dict[str, str]  # input and output name -> unit (from the model's specs)
    outputs: list[str]
    exceedance_ci_method: str
    failure_rule: str
    cases: list[CaseResult]
    timings_file: str


# -- the schema of timings.json ------------------------------------------------------------
class MethodTimings(TypedDict, total=False):
    """A method's compute time and its parts, and the compute-time cost ratio."""

    seconds: float  # training runs + fits + predictions (the full model: its runs)
    timings: dict[str, float]
    cost_ratio: dict[str, float]  # {"compute_time": full seconds / method seconds}


class CaseTimings(TypedDict, total=False):
    """The timings of one case."""

    index: int
    label: str
    training: dict[str, float]  # design key -> compute seconds of its runs
    methods: dict[str, MethodTimings]


class Timings(TypedDict, total=False):
    """The whole of ``timings.json``: everything that depends on the clock or on how the
    work was distributed."""

    run: dict[str, Any]  # executor, workers, scheduler, batch size
    prefetch: dict[str, float]
    cases: list[CaseTimings]
    wall: float


def to_jsonable(value: Any) -> Any:
    """Plain JSON types: numpy scalars and arrays to Python, NaN and infinity to None."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


def write_json(path: str | Path, data: Any) -> None:
    """Write JSON atomically (a temporary file renamed over the target)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(to_jsonable(data), indent=1, allow_nan=False) + "\n")
    os.replace(tmp, path)


def write_results(
    out_dir: str | Path, results: Mapping[str, Any], timings: Mapping[str, Any] | None = None
) -> Path:
    """Write ``results.json`` (and ``timings.json`` when given) into ``out_dir``; returns
    the path of ``results.json``. Timings are written last."""
    path = Path(out_dir) / RESULTS_NAME
    write_json(path, results)
    if timings is not None:
        write_json(Path(out_dir) / TIMINGS_NAME, timings)
    return path


def read_timings(path: str | Path) -> dict[str, Any] | None:
    """Read ``timings.json`` beside ``results.json`` (a run directory or either file);
    None when there is none (a run written before timings had their own file)."""
    path = Path(path)
    if not path.is_dir():
        path = path.parent
    try:
        data = json.loads((path / TIMINGS_NAME).read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) else None


def method_timings(results: Mapping[str, Any], case_index: int, method: str) -> MethodTimings:
    """The timings of ``method`` in case ``case_index`` of results read by
    :func:`read_results` (empty when the run has no ``timings.json``)."""
    for case in (results.get("timings") or {}).get("cases", []):
        if case.get("index") == case_index:
            return case.get("methods", {}).get(method, {})
    return {}


def read_results(path: str | Path) -> dict[str, Any]:
    """Read ``results.json`` (a directory holding it, or the file itself); the content of
    ``timings.json`` beside it, if any, is added under ``"timings"``."""
    path = Path(path)
    if path.is_dir():
        path = path / RESULTS_NAME
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise UQInputError(
            "DIR", f"no {RESULTS_NAME} in {path.parent}", "give the --out directory of `uq run`"
        ) from None
    except json.JSONDecodeError as exc:
        raise UQInputError("DIR", f"{path} is not valid JSON ({exc})", "rerun the study") from None
    if not isinstance(data, dict) or "cases" not in data:
        raise UQInputError("DIR", f"{path} has no 'cases'", "give the output of `uq run`")
    timings = read_timings(path)
    if timings is not None:
        data["timings"] = timings
    return data


def write_csv(path: str | Path, columns: Mapping[str, ArrayLike]) -> Path:
    """Write equal-length columns; NaN and missing values as empty cells, floats exactly."""
    path = Path(path)
    names = list(columns)
    arrays = [np.asarray(columns[n], dtype=float) for n in names]
    n = max((a.shape[0] for a in arrays), default=0)
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(names)
        for i in range(n):
            writer.writerow(
                [
                    "" if i >= a.shape[0] or not math.isfinite(a[i]) else repr(float(a[i]))
                    for a in arrays
                ]
            )
    return path


def read_csv(path: str | Path) -> dict[str, NDArray[np.float64]]:
    """Read a CSV written by :func:`write_csv` (empty cells become NaN)."""
    with Path(path).open(newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return {}
    names, body = rows[0], rows[1:]
    out = {}
    for j, name in enumerate(names):
        out[name] = np.array([float(r[j]) if r[j] != "" else np.nan for r in body], dtype=float)
    return out
