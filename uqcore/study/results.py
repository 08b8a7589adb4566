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


# -- checking what a reader needs ----------------------------------------------------------
#: The largest results.json or timings.json read (a paper study's is a few MiB).
MAX_FILE_BYTES = 256 * 2**20
#: The deepest nesting read: the schema is a few levels deep; the study table a few more.
MAX_DEPTH = 64
#: The largest magnitude of a number a figure is drawn from (matplotlib cannot draw an
#: axis spanning -1e308..1e308).
MAX_MAGNITUDE = 1e100

_FIX = "give the results.json a `uq run` wrote, or rerun the study"

# A schema is a type name ("num", "num?", "int", "str", "str?", "name", "any", "pair"),
# ("list", schema), ("map", schema) (keys: any string), ("names", schema) (keys: file-name
# components), ("levels", schema) (keys: numbers) or a dict of fields (a leading "!" marks
# a required one; other keys are allowed and not read).
_FAILURES: dict[str, Any] = {
    "n_failed": "int",
    "failure_reasons": ("map", "int"),
    "failure_times": ("map", ("list", "num?")),
    "failed_samples": ("map", "str"),
}
_TRAINING: dict[str, Any] = {
    **_FAILURES,
    "n": "int",
    "n_unique": "int",
    "inputs": ("names", ("list", "num?")),
    "outputs": ("names", ("list", "num?")),
    "round": ("list", "int"),
}
_STATS: dict[str, Any] = {
    "n": "int",
    "!mean": "num?",
    "!std": "num?",
    "min": "num?",
    "max": "num?",
    "quantiles": ("map", "num?"),
    "n_failed": "int",
    "failure_probability": "num?",
    "failure_ci": "pair",
    "!exceedance": ("levels", "num?"),
    "exceedance_count": ("levels", "int"),
    "exceedance_ci": ("levels", "pair"),
    "exceedance_ci_method": "str",
    "histogram": {"!edges": ("list", "num"), "!density": ("list", "num?")},
    "n_excluded": "int",
    "ks_distance": "num?",
    "ks_points": "int",
    "surrogate_ci": {
        "method": "str",
        "confidence": "num?",
        "mean": "pair",
        "std": "pair",
        "exceedance": ("levels", "pair"),
    },
}
_METHOD: dict[str, Any] = {
    **_FAILURES,
    "kind": "str",
    "surrogate": "str",
    "!n_model_evaluations": "int",
    "n_training_points": "int",
    "warnings": ("list", "str"),
    "curves": ("names", ("names", {"!x": ("list", "num"), "!y": ("list", "num?")})),
    "training": _TRAINING,
    "training_file": "str?",
    "stats": ("names", _STATS),
    "cost_ratio": {"!model_runs": "num?"},
    "seconds": "num?",
}
_CASE: dict[str, Any] = {
    "!index": "int",
    "label": "str",
    "!swept": ("names", "num"),
    "outputs": ("list", "name"),
    "notes": ("list", "str"),
    "warnings": ("list", "str"),
    "deterministic": {"inputs": ("map", "num?"), "outputs": ("map", "num?"), "failure": "str?"},
    "training": _TRAINING,
    "!methods": ("names", _METHOD),
    "samples_file": "str?",
    "training_file": "str?",
}
_TIMINGS: dict[str, Any] = {
    "run": ("map", "any"),
    "prefetch": ("map", "num?"),
    "cases": (
        "list",
        {
            "index": "int",
            "label": "str",
            "training": ("map", "num?"),
            "methods": (
                "map",
                {"seconds": "num?", "timings": ("map", "num?"), "cost_ratio": ("map", "num?")},
            ),
        },
    ),
    "wall": "num?",
}
_RESULTS: dict[str, Any] = {
    "uqcore_version": "str",
    "study": {
        "model": {"name": "str", "options": ("map", "any")},
        "study": {"name": "str", "description": "str"},
        "fixed": ("map", "any"),
        "design": ("map", "any"),
        "surrogate": ("list", ("map", "any")),
        "monte_carlo": ("map", "any"),
    },
    "study_hash": "str",
    "model": {"name": "str", "cache_key": "str"},
    "random": ("list", {"!name": "str", "distribution": "str"}),
    "units": ("map", "str"),
    "!outputs": ("list", "name"),
    "exceedance_ci_method": "str",
    "failure_rule": "str",
    "!cases": ("list", _CASE),
    "timings_file": "str",
    "run": ("map", "any"),
    "timings": _TIMINGS,  # not in files uqcore writes; replaced by timings.json's content
}
_TYPE_NAMES = {
    "num": "a number",
    "num?": "a number or null",
    "int": "a whole number >= 0",
    "str": "a string",
    "str?": "a string or null",
    "name": "a name of letters, digits and . _ = + -",
    "pair": "a list [lower, upper] of numbers or nulls",
}


class _Misfit(Exception):
    """Where (a dotted path) a value does not have the shape its reader needs, and why."""

    def __init__(self, where: str, problem: str) -> None:
        super().__init__(f"{where}: {problem}")
        self.where, self.problem = where, problem


def _number(value: Any, nullable: bool) -> bool:
    if value is None:
        return nullable
    return (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and math.isfinite(value)
        and abs(value) <= MAX_MAGNITUDE
    )


def _scalar_ok(value: Any, kind: str) -> bool:
    if kind in ("num", "num?"):
        return _number(value, kind == "num?")
    if kind == "int":
        return (
            isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= MAX_MAGNITUDE
        )
    if kind in ("str", "str?"):
        return isinstance(value, str) or (kind == "str?" and value is None)
    if kind == "name":
        from uqcore.study.naming import is_component

        return is_component(value)
    if kind == "pair":
        return isinstance(value, list) and len(value) == 2 and all(_number(v, True) for v in value)
    return True  # "any": its depth is checked by _depth


def _conform(value: Any, schema: Any, where: str) -> None:
    """Raise :class:`_Misfit` where ``value`` does not have the shape ``schema`` describes."""
    if isinstance(schema, str):
        if not _scalar_ok(value, schema):
            raise _Misfit(where, f"{_shown(value)} is not {_TYPE_NAMES[schema]}")
        return
    if isinstance(schema, dict):
        if not isinstance(value, dict):
            raise _Misfit(where, f"{_shown(value)} is not a table (JSON object)")
        for key, sub in schema.items():
            name = key.lstrip("!")
            if name in value:
                _conform(value[name], sub, f"{where}.{name}")
            elif key.startswith("!"):
                raise _Misfit(f"{where}.{name}", "missing")
        return
    kind, sub = schema
    if kind == "list":
        if not isinstance(value, list):
            raise _Misfit(where, f"{_shown(value)} is not a list")
        for i, item in enumerate(value):
            _conform(item, sub, f"{where}[{i}]")
        return
    if not isinstance(value, dict):
        raise _Misfit(where, f"{_shown(value)} is not a table (JSON object)")
    for key, item in value.items():
        if kind == "names":
            _conform(key, "name", f"{where} key {key[:60]!r}")
        elif kind == "levels":
            try:
                level = float(key)
            except ValueError:
                level = math.nan
            if not _number(level, False):
                raise _Misfit(f"{where} key {key[:60]!r}", "is not a level (a number)")
        _conform(item, sub, f"{where}.{key}")


def _shown(value: Any) -> str:
    text = repr(value) if not isinstance(value, (dict, list)) else type(value).__name__
    return text if len(text) <= 40 else text[:37] + "..."


def _depth(data: Any) -> int:
    """How deeply ``data`` is nested (iteratively: no recursion limit to hit)."""
    deepest, stack = 0, [(data, 1)]
    while stack:
        value, level = stack.pop()
        if isinstance(value, (dict, list)):
            deepest = max(deepest, level)
            if deepest > MAX_DEPTH:
                return deepest
            items = value.values() if isinstance(value, dict) else value
            stack.extend((v, level + 1) for v in items)
    return deepest


def _consistent(data: dict[str, Any]) -> None:
    """The relations between fields that the figures rely on: equal lengths, one swept set."""
    cases = data["cases"]
    if not cases:
        raise _Misfit("cases", "empty (a run has at least one case)")
    swept = list(cases[0]["swept"])
    for i, case in enumerate(cases):
        if list(case["swept"]) != swept:
            raise _Misfit(f"cases[{i}].swept", f"sweeps {list(case['swept'])}, cases[0] {swept}")
        designs = [(f"cases[{i}].training", case.get("training") or {})]
        for name, entry in case["methods"].items():
            where = f"cases[{i}].methods.{name}"
            designs.append((f"{where}.training", entry.get("training") or {}))
            for out, st in (entry.get("stats") or {}).items():
                h = st.get("histogram")
                if h is not None and len(h["density"]) != max(len(h["edges"]) - 1, 0):
                    raise _Misfit(
                        f"{where}.stats.{out}.histogram",
                        f"{len(h['edges'])} edges but {len(h['density'])} densities",
                    )
            for out, by_input in (entry.get("curves") or {}).items():
                for name_in, curve in by_input.items():
                    if len(curve["x"]) != len(curve["y"]):
                        raise _Misfit(f"{where}.curves.{out}.{name_in}", "x and y differ in length")
        for where, tr in designs:
            lengths = {len(v) for part in ("inputs", "outputs") for v in tr.get(part, {}).values()}
            if len(lengths) > 1:
                raise _Misfit(where, f"its inputs and outputs differ in length {sorted(lengths)}")


def _load_json(path: Path) -> Any:
    """The JSON value of ``path``: strict JSON only, UTF-8, of bounded size and depth."""

    def no_constant(token: str) -> None:
        raise ValueError(f"{token} is not JSON (write null)")

    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise UQInputError(str(path), f"larger than {MAX_FILE_BYTES // 2**20} MiB", _FIX) from None
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UQInputError(str(path), f"not UTF-8 text (byte {exc.start})", _FIX) from None
    try:
        data = json.loads(text, parse_constant=no_constant)
    except RecursionError:
        raise UQInputError(str(path), "nested too deeply", _FIX) from None
    except ValueError as exc:  # JSONDecodeError, NaN tokens, integers of > 4300 digits
        problem = str(exc).splitlines()[0][:200]
        raise UQInputError(str(path), f"not valid JSON ({problem})", _FIX) from None
    if _depth(data) > MAX_DEPTH:
        raise UQInputError(str(path), f"nested deeper than {MAX_DEPTH} levels", _FIX)
    return data


def check_results(data: Any, path: str | Path = RESULTS_NAME) -> dict[str, Any]:
    """Return ``data`` if it has the shape the summary, the figures and the report read;
    else raise a one-line :class:`UQInputError` naming ``path`` and the field at fault."""
    try:
        if not isinstance(data, dict):
            raise _Misfit("results", f"{_shown(data)} is not a table (JSON object)")
        _conform(data, _RESULTS, "results")
        _consistent(data)
    except _Misfit as bad:
        where = bad.where.removeprefix("results").lstrip(".") or "the file"
        raise UQInputError(f"{path}: {where}", bad.problem, _FIX) from None
    return data


def check_timings(data: Any, path: str | Path = TIMINGS_NAME) -> dict[str, Any]:
    """Return ``data`` if it has the shape of ``timings.json``; else a one-line error."""
    try:
        if not isinstance(data, dict):
            raise _Misfit("timings", f"{_shown(data)} is not a table (JSON object)")
        _conform(data, _TIMINGS, "timings")
    except _Misfit as bad:
        where = bad.where.removeprefix("timings").lstrip(".") or "the file"
        raise UQInputError(
            f"{path}: {where}", bad.problem, "delete it (timings only) or rerun the study"
        ) from None
    return data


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
    None when there is none (a run written before timings had their own file). A file of
    the wrong shape is a one-line :class:`UQInputError` naming it and the field."""
    path = Path(path)
    if not path.is_dir():
        path = path.parent
    path = path / TIMINGS_NAME
    if not path.is_file():
        return None
    return check_timings(_load_json(path), path)


def method_timings(results: Mapping[str, Any], case_index: int, method: str) -> MethodTimings:
    """The timings of ``method`` in case ``case_index`` of results read by
    :func:`read_results` (empty when the run has no ``timings.json``)."""
    for case in (results.get("timings") or {}).get("cases", []):
        if case.get("index") == case_index:
            return case.get("methods", {}).get(method, {})
    return {}


def read_results(path: str | Path) -> dict[str, Any]:
    """Read ``results.json`` (a directory holding it, or the file itself); the content of
    ``timings.json`` beside it, if any, is added under ``"timings"``.

    Both files are checked for the shape that the summary, the figures and the report
    read (:func:`check_results`): a crafted or damaged file is one
    :class:`UQInputError` naming the file and the field, never a traceback half-way
    through drawing.
    """
    path = Path(path)
    if path.is_dir():
        path = path / RESULTS_NAME
    try:
        data = _load_json(path)
    except FileNotFoundError:
        raise UQInputError(
            "DIR", f"no {RESULTS_NAME} in {path.parent}", "give the --out directory of `uq run`"
        ) from None
    check_results(data, path)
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
    """Read a CSV written by :func:`write_csv` (empty cells become NaN); anything else (not
    UTF-8, ragged rows, a cell that is not a finite number) is a one-line
    :class:`UQInputError` naming the file and the row."""
    path = Path(path)
    fix = "give the CSV file a `uq run` wrote, or rerun the study"
    if path.stat().st_size > MAX_FILE_BYTES:
        raise UQInputError(str(path), f"larger than {MAX_FILE_BYTES // 2**20} MiB", fix)
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise UQInputError(str(path), f"not a CSV file of numbers ({exc})", fix) from None
    if not rows:
        return {}
    names, body = rows[0], rows[1:]
    table = np.full((len(body), len(names)), np.nan)
    for i, row in enumerate(body, start=2):
        if len(row) != len(names):
            raise UQInputError(
                f"{path}: row {i}", f"{len(row)} cells under {len(names)} column names", fix
            )
        for j, cell in enumerate(row):
            if cell == "":
                continue
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise UQInputError(f"{path}: row {i}", f"{cell[:40]!r} is not a number", fix)
            table[i - 2, j] = value
    return {name: table[:, j].copy() for j, name in enumerate(names)}
