"""Study files: TOML in, validated frozen dataclasses out, with command-line overrides.

A study names a model and its options, the random parameters, fixed and swept
parameters, a training design, the surrogates, the Monte Carlo sample shared by every
method, an optional full-model reference, and the outputs and exceedance levels wanted.
Every field is documented, with its default, in ``docs/studies.md``. Unknown or mistyped
keys raise :class:`~uqcore.errors.UQInputError` with the closest valid key.

The *study hash* (:meth:`StudyConfig.study_hash`) covers everything that can change a
number in ``results.json``; the ``[run]`` table (executor, workers, batch size) does not
enter it, because results do not depend on how the work is distributed.
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import itertools
import json
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from uqcore.errors import UnknownPluginError, UQInputError, plural
from uqcore.params import RandomParameter, parse_parameter
from uqcore.study.naming import check_component
from uqcore.study.stats import DEFAULT_QUANTILES

EXECUTORS = ("serial", "process", "dask")

#: Most points of one design or Monte Carlo sample (``monte_carlo.size``, ``design.size``,
#: ``uq sample -n``): 10**8 points of 10 inputs are 8 GB of doubles; more is a typo.
MAX_SAMPLES = 10**8
#: Seeds are what numpy's generators accept: 0 <= seed < 2**63.
MAX_SEED = 2**63 - 1
#: Most histogram bins, workers and samples per model call.
MAX_BINS = 10_000
MAX_WORKERS = 4096

_TOP_KEYS = (
    "study",
    "model",
    "random",
    "fixed",
    "design",
    "surrogate",
    "monte_carlo",
    "outputs",
    "run",
)


@dataclass(frozen=True)
class ModelConfig:
    """The model: a registered name and its constructor options."""

    name: str
    options: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class DesignConfig:
    """The training design run on the full model: a sampler, its size and seed.

    ``strategy = "adaptive"``: a sequential design. ``initial`` (a fixed design) is run
    first, then the surrogate suggests ``batch`` points at a time among the Monte Carlo
    inputs until ``size`` full-model runs are spent; ``output`` (default: the first
    analysed output) and its levels drive the suggestions. ``sampler``, ``seed`` and
    ``params`` are then those of ``initial``.
    """

    sampler: str
    size: int | None = None
    seed: int = 0
    params: dict[str, Any] = field(default_factory=dict)
    strategy: str = "fixed"
    initial: DesignConfig | None = None
    batch: int = 1
    output: str | None = None

    @property
    def adaptive(self) -> bool:
        """Whether the design is sequential (``strategy = "adaptive"``)."""
        return self.strategy == "adaptive"


@dataclass(frozen=True)
class SurrogateConfig:
    """One surrogate: registered name, the label it has in results, its parameters.

    ``cross_validation`` is ``"loo"`` (leave-one-out), an integer number of folds, or
    ``"none"``. ``design``, when given, replaces the study's training design for this
    surrogate (to compare designs on the same Monte Carlo deviates).
    """

    name: str
    label: str
    params: dict[str, Any] = field(default_factory=dict)
    cross_validation: str | int = "loo"
    design: DesignConfig | None = None


@dataclass(frozen=True)
class MonteCarloConfig:
    """The Monte Carlo sample shared by every method of a case (the same deviates).

    ``reference`` is the number of its first points also run on the full model
    (0: no full-model reference).
    """

    size: int = 1000
    sampler: str = "boxmuller"
    seed: int = 0
    params: dict[str, Any] = field(default_factory=dict)
    reference: int = 0


@dataclass(frozen=True)
class OutputsConfig:
    """Which outputs to analyse and how (None: every output of the model)."""

    names: tuple[str, ...] | None = None
    levels: dict[str, tuple[float, ...]] | tuple[float, ...] = ()
    quantiles: tuple[float, ...] = DEFAULT_QUANTILES
    bins: int = 40
    confidence: float = 0.95
    deterministic: bool = True

    def levels_for(self, output: str) -> tuple[float, ...]:
        """The exceedance levels of ``output``."""
        if isinstance(self.levels, dict):
            return self.levels.get(output, ())
        return self.levels


@dataclass(frozen=True)
class RunConfig:
    """How the work is distributed; never changes a result, so not part of the hash."""

    executor: str = "process"
    workers: int | None = None
    scheduler: str | None = None
    batch_size: int = 32
    figures: bool = True


@dataclass(frozen=True)
class StudyConfig:
    """A validated study."""

    name: str
    model: ModelConfig
    random: tuple[RandomParameter, ...]
    fixed: dict[str, float]
    sweep: dict[str, tuple[float, ...]]
    design: DesignConfig | None
    surrogates: tuple[SurrogateConfig, ...]
    monte_carlo: MonteCarloConfig
    outputs: OutputsConfig
    run: RunConfig = field(default_factory=RunConfig)
    description: str = ""

    # -- cases ---------------------------------------------------------------------------
    def cases(self) -> list[dict[str, float]]:
        """One dict of fixed input values per case: the product of the swept values."""
        names = list(self.sweep)
        combos = itertools.product(*(self.sweep[n] for n in names)) if names else [()]
        return [{**self.fixed, **dict(zip(names, combo))} for combo in combos]

    # -- serialization -------------------------------------------------------------------
    def to_dict(self, include_run: bool = False) -> dict[str, Any]:
        """The study as a plain dict in study-file form (parses back to an equal study)."""
        out: dict[str, Any] = {"study": {"name": self.name}}
        if self.description:
            out["study"]["description"] = self.description
        out["model"] = {"name": self.model.name, "options": dict(self.model.options)}
        out["random"] = {
            p.name: {k: v for k, v in p.as_dict().items() if k != "name"} for p in self.random
        }
        fixed: dict[str, Any] = dict(self.fixed)
        fixed.update({k: list(v) for k, v in self.sweep.items()})
        out["fixed"] = fixed
        if self.design is not None:
            out["design"] = _design_dict(self.design)
        out["surrogate"] = [_surrogate_dict(s) for s in self.surrogates]
        mc = self.monte_carlo
        out["monte_carlo"] = {
            "size": mc.size,
            "sampler": mc.sampler,
            "seed": mc.seed,
            "params": dict(mc.params),
            "reference": mc.reference,
        }
        o = self.outputs
        outputs: dict[str, Any] = {
            "levels": {k: list(v) for k, v in o.levels.items()}
            if isinstance(o.levels, dict)
            else list(o.levels),
            "quantiles": list(o.quantiles),
            "bins": o.bins,
            "confidence": o.confidence,
            "deterministic": o.deterministic,
        }
        if o.names is not None:
            outputs["names"] = list(o.names)
        out["outputs"] = outputs
        if include_run:
            r = self.run
            run = {"executor": r.executor, "batch_size": r.batch_size, "figures": r.figures}
            if r.workers is not None:
                run["workers"] = r.workers
            if r.scheduler is not None:
                run["scheduler"] = r.scheduler
            out["run"] = run
        return out

    def study_hash(self) -> str:
        """Hash of every field that can change a result (the ``[run]`` table excluded)."""
        text = json.dumps(self.to_dict(include_run=False), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def to_toml(self) -> str:
        """The study as TOML text (``[run]`` included) that :func:`parse_study` reads back."""
        return dumps_toml(self.to_dict(include_run=True))

    def with_run(self, **changes: Any) -> StudyConfig:
        """A copy with some ``[run]`` settings changed (None values are ignored)."""
        changes = {k: v for k, v in changes.items() if v is not None}
        return replace(self, run=_parse_run({**_run_dict(self.run), **changes}))


def _design_dict(d: DesignConfig) -> dict[str, Any]:
    if d.adaptive and d.initial is not None:
        adaptive: dict[str, Any] = {"strategy": d.strategy, "initial": _design_dict(d.initial)}
        adaptive.update({"size": d.size, "batch": d.batch})
        if d.output is not None:
            adaptive["output"] = d.output
        return adaptive
    out: dict[str, Any] = {"sampler": d.sampler, "seed": d.seed, "params": dict(d.params)}
    if d.size is not None:
        out["size"] = d.size
    return out


def _surrogate_dict(s: SurrogateConfig) -> dict[str, Any]:
    out: dict[str, Any] = {
        "name": s.name,
        "label": s.label,
        "params": dict(s.params),
        "cross_validation": s.cross_validation,
    }
    if s.design is not None:
        out["design"] = _design_dict(s.design)
    return out


# -- loading -------------------------------------------------------------------------------
def load_study(path: str | Path, overrides: Sequence[str] = ()) -> StudyConfig:
    """Read a TOML study file, apply ``KEY=VALUE`` overrides, and validate it."""
    raw = read_toml(path)
    for item in overrides:
        apply_override(raw, item)
    return parse_study(raw)


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file; a missing or malformed file is a :class:`UQInputError`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise UQInputError(
            "study",
            f"{path.name} is not UTF-8 text (byte {exc.start})",
            "save the study file as UTF-8",
        ) from None
    except FileNotFoundError:
        raise UQInputError("study", f"file {str(path)!r} not found", "check the path") from None
    except OSError as exc:
        raise UQInputError("study", f"cannot read {str(path)!r}: {exc.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UQInputError(
            "study", f"{path.name} is not valid TOML: {exc}", "fix the syntax at that line"
        ) from None


def parse_value(text: str) -> Any:
    """A command-line value: TOML syntax when it parses (``3``, ``2.5``, ``true``,
    ``[1, 2]``, ``"x"``), otherwise the plain string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_numbers(text: str, field: str) -> float | list[float]:
    """``1.5`` -> 1.5; ``1,2,3`` or ``[1, 2, 3]`` -> a list; finite numbers only.

    Empty entries (``27,,28``), unbalanced brackets (``[27``) and non-finite values are a
    :class:`UQInputError` on ``field``, never silently dropped.
    """
    body = text.strip()
    bracketed = body.startswith("[") or body.endswith("]")
    if bracketed:
        if not (body.startswith("[") and body.endswith("]")):
            raise UQInputError(field, f"unbalanced brackets in {text!r}", "write V or V1,V2,...")
        body = body[1:-1]
    parts = body.split(",")
    if body.strip() == "" or any(not p.strip() for p in parts):
        raise UQInputError(field, f"empty value in {text!r}", "write V or V1,V2,...")
    numbers = []
    for part in parts:
        try:
            value = float(part)
        except ValueError:
            raise UQInputError(
                field, f"not a number: {part.strip()!r}", "write V or V1,V2,..."
            ) from None
        if not math.isfinite(value):
            raise UQInputError(
                field, f"must be finite, got {part.strip()!r}", "give finite numbers"
            )
        numbers.append(value)
    return numbers if len(numbers) > 1 or bracketed or "," in body else numbers[0]


def split_assignment(item: str, field: str) -> tuple[str, str]:
    """Split ``KEY=VALUE``; a missing ``=`` is a :class:`UQInputError` on ``field``."""
    key, sep, value = item.partition("=")
    if not sep or not key.strip():
        raise UQInputError(field, f"expected KEY=VALUE, got {item!r}", f"write {field} KEY=VALUE")
    return key.strip(), value.strip()


def apply_override(raw: dict[str, Any], item: str) -> None:
    """Set a dotted study field in a raw study dict: ``monte_carlo.size=500``,
    ``model.options.n_modes=4``, ``surrogate.0.params.degree=3``."""
    key, value = split_assignment(item, "--override")
    parts = key.split(".")
    if parts[0] not in _TOP_KEYS:
        _unknown(parts[0], _TOP_KEYS, "--override")
    node: Any = raw
    for i, part in enumerate(parts[:-1]):
        nxt = parts[i + 1]
        if isinstance(node, list):
            try:
                node = node[int(part)]
            except (ValueError, IndexError):
                raise UQInputError(
                    f"--override {key}", f"no entry {part!r} in that list", "use an index"
                ) from None
            continue
        if part not in node or not isinstance(node[part], (dict, list)):
            node[part] = [] if nxt.isdigit() else {}
        if part == "surrogate" and isinstance(node[part], dict):
            node[part] = [node[part]]
        node = node[part]
    last = parts[-1]
    if isinstance(node, list):
        try:
            node[int(last)] = parse_value(value)
        except (ValueError, IndexError):
            raise UQInputError(f"--override {key}", "no such list entry") from None
    else:
        node[last] = parse_value(value)


def parse_study(raw: Mapping[str, Any]) -> StudyConfig:
    """Validate a raw study dict (as read from TOML) into a :class:`StudyConfig`."""
    raw = copy.deepcopy(dict(raw))
    _check_keys(raw, _TOP_KEYS, "")
    study = _table(raw, "study")
    _check_keys(study, ("name", "description"), "study")
    model = _table(raw, "model")
    _check_keys(model, ("name", "options"), "model")
    if "name" not in model:
        raise UQInputError("model.name", "missing", 'name the model, e.g. name = "ishigami"')
    model_cfg = ModelConfig(
        _str(model["name"], "model.name"), dict(_table(model, "options", "model"))
    )
    name = _str(study.get("name", model_cfg.name), "study.name")
    check_component(name, "study.name")  # it names the default output directory
    description = _str(study.get("description", ""), "study.description")

    random_tbl = _table(raw, "random")
    if not random_tbl:
        raise UQInputError(
            "random", "no random parameters", 'add e.g. [random.x] distribution = "normal" ...'
        )
    random = tuple(parse_parameter(k, v) for k, v in random_tbl.items())

    fixed: dict[str, float] = {}
    sweep: dict[str, tuple[float, ...]] = {}
    for key, value in _table(raw, "fixed").items():
        check_component(key, f"fixed.{key}")  # swept names become part of case labels
        if key in random_tbl:
            raise UQInputError(
                f"fixed.{key}", "is also a random parameter", "make it random or fixed, not both"
            )
        if isinstance(value, list):
            if not value:
                raise UQInputError(f"fixed.{key}", "empty list of swept values", "give values")
            values = tuple(_number(v, f"fixed.{key}") for v in value)
            if len(set(values)) != len(values):
                raise UQInputError(f"fixed.{key}", "repeated swept value", "list each once")
            sweep[key] = values
        else:
            fixed[key] = _number(value, f"fixed.{key}")

    surrogates = _parse_surrogates(raw.get("surrogate", []))
    design = None
    if "design" in raw:
        design = _parse_design(_table(raw, "design"))
    elif any(s.design is None for s in surrogates):
        raise UQInputError(
            "design", "missing", 'surrogates need a training design: [design] sampler = "lhs"'
        )
    mc = _parse_monte_carlo(_table(raw, "monte_carlo"))
    if not surrogates and mc.reference == 0:
        raise UQInputError(
            "surrogate",
            "nothing to run: no surrogate and no full-model reference",
            "add a [[surrogate]] or set monte_carlo.reference = true",
        )
    outputs = _parse_outputs(_table(raw, "outputs"))
    run = _parse_run(_table(raw, "run"))
    _check_surrogate_params(surrogates, design, len(random))
    return StudyConfig(
        name=name,
        description=description,
        model=model_cfg,
        random=random,
        fixed=fixed,
        sweep=sweep,
        design=design,
        surrogates=surrogates,
        monte_carlo=mc,
        outputs=outputs,
        run=run,
    )


# -- sections ------------------------------------------------------------------------------
DESIGN_STRATEGIES = ("fixed", "adaptive")


def _parse_adaptive_design(tbl: dict[str, Any], where: str) -> DesignConfig:
    """``{strategy = "adaptive", initial = {...}, size = N, batch = B, output = "y"}``."""
    if "sampler" in tbl:
        raise UQInputError(
            f"{where}.sampler",
            "an adaptive design has no sampler of its own",
            f'name it in {where}.initial, e.g. initial = {{ sampler = "lhs", size = 5 }}',
        )
    _check_keys(tbl, ("strategy", "initial", "size", "batch", "output"), where)
    if "initial" not in tbl:
        raise UQInputError(
            f"{where}.initial", "missing", 'give the first runs, e.g. { sampler = "lhs", size = 5 }'
        )
    initial = _parse_design(_table(tbl, "initial", where), f"{where}.initial")
    if initial.adaptive:
        raise UQInputError(f"{where}.initial.strategy", "must be fixed", "drop strategy there")
    if "size" not in tbl:
        raise UQInputError(
            f"{where}.size", "missing", "give the total of full-model runs, initial design included"
        )
    size = _positive_int(tbl["size"], f"{where}.size")
    if initial.size is not None and size < initial.size:
        raise UQInputError(
            f"{where}.size",
            f"{size} is smaller than the initial design ({plural(initial.size, 'point')})",
            f"set {where}.size >= {initial.size} (the total of runs, initial design included)",
        )
    batch = _int(tbl.get("batch", 1), f"{where}.batch")
    if batch < 1:
        raise UQInputError(f"{where}.batch", f"must be >= 1, got {batch}", "e.g. batch = 1")
    output = tbl.get("output")
    return DesignConfig(
        sampler=initial.sampler,
        size=size,
        seed=initial.seed,
        params=dict(initial.params),
        strategy="adaptive",
        initial=initial,
        batch=batch,
        output=None if output is None else _str(output, f"{where}.output"),
    )


def _parse_design(tbl: dict[str, Any], where: str = "design") -> DesignConfig:
    strategy = _str(tbl.get("strategy", "fixed"), f"{where}.strategy")
    if strategy not in DESIGN_STRATEGIES:
        _unknown(strategy, DESIGN_STRATEGIES, f"{where}.strategy", what="strategy")
    if strategy == "adaptive":
        return _parse_adaptive_design(tbl, where)
    tbl = {k: v for k, v in tbl.items() if k != "strategy"}
    _check_keys(tbl, ("sampler", "size", "seed", "params"), where)
    if "sampler" not in tbl:
        raise UQInputError(f"{where}.sampler", "missing", 'name a sampler, e.g. sampler = "lhs"')
    size = tbl.get("size")
    return DesignConfig(
        sampler=_str(tbl["sampler"], f"{where}.sampler"),
        size=None if size is None else _positive_int(size, f"{where}.size", MAX_SAMPLES),
        seed=_seed(tbl.get("seed", 0), f"{where}.seed"),
        params=dict(_table(tbl, "params", where)),
    )


def _parse_surrogates(value: Any) -> tuple[SurrogateConfig, ...]:
    if isinstance(value, dict):
        value = [value]
    if not isinstance(value, list):
        raise UQInputError("surrogate", "must be a list of tables", "write [[surrogate]] tables")
    out: list[SurrogateConfig] = []
    for i, tbl in enumerate(value):
        where = f"surrogate[{i}]"
        if isinstance(tbl, str):
            tbl = {"name": tbl}
        if not isinstance(tbl, dict):
            raise UQInputError(where, "must be a table", 'write [[surrogate]] name = "..."')
        _check_keys(tbl, ("name", "label", "params", "cross_validation", "design"), where)
        if "name" not in tbl:
            raise UQInputError(f"{where}.name", "missing", "name a registered surrogate")
        name = _str(tbl["name"], f"{where}.name")
        label = _str(tbl.get("label", name), f"{where}.label")
        check_component(label, f"{where}.label")  # it becomes part of file names
        if label == "full":
            raise UQInputError(f"{where}.label", "'full' is reserved", "choose another label")
        cv = tbl.get("cross_validation", "loo")
        if cv is False:
            cv = "none"
        if isinstance(cv, bool) or not (
            cv in ("loo", "none") or (isinstance(cv, int) and 2 <= cv <= MAX_SAMPLES)
        ):
            raise UQInputError(
                f"{where}.cross_validation", f"got {cv!r}", 'use "loo", "none" or a fold count >= 2'
            )
        design = None
        if "design" in tbl:
            design = _parse_design(_table(tbl, "design", where), f"surrogate.{label}.design")
        out.append(SurrogateConfig(name, label, dict(_table(tbl, "params", where)), cv, design))
    labels = [s.label for s in out]
    for lab in labels:
        if labels.count(lab) > 1:
            raise UQInputError(
                "surrogate.label", f"{lab!r} used twice", "give each surrogate a distinct label"
            )
    return tuple(out)


def _parse_monte_carlo(tbl: dict[str, Any]) -> MonteCarloConfig:
    _check_keys(tbl, ("size", "sampler", "seed", "params", "reference"), "monte_carlo")
    size = _positive_int(tbl.get("size", MonteCarloConfig.size), "monte_carlo.size", MAX_SAMPLES)
    ref = tbl.get("reference", False)
    if ref is True:
        reference = size
    elif ref is False:
        reference = 0
    else:
        reference = _int(ref, "monte_carlo.reference")
        if not 0 <= reference <= size:
            raise UQInputError(
                "monte_carlo.reference",
                f"{reference} is not between 0 and monte_carlo.size = {size}",
                "use true, false, or a count of the Monte Carlo points",
            )
    return MonteCarloConfig(
        size=size,
        sampler=_str(tbl.get("sampler", "boxmuller"), "monte_carlo.sampler"),
        seed=_seed(tbl.get("seed", 0), "monte_carlo.seed"),
        params=dict(_table(tbl, "params", "monte_carlo")),
        reference=reference,
    )


def _parse_outputs(tbl: dict[str, Any]) -> OutputsConfig:
    _check_keys(
        tbl, ("names", "levels", "quantiles", "bins", "confidence", "deterministic"), "outputs"
    )
    names = tbl.get("names")
    if names is not None:
        if isinstance(names, str):
            names = [names]
        if not isinstance(names, list) or not names:
            raise UQInputError("outputs.names", "must be a non-empty list of output names")
        names = tuple(check_component(_str(n, "outputs.names"), "outputs.names") for n in names)
    levels_raw = tbl.get("levels", [])
    levels: dict[str, tuple[float, ...]] | tuple[float, ...]
    if isinstance(levels_raw, dict):
        levels = {
            check_component(k, f"outputs.levels.{k}"): tuple(
                _number(v, f"outputs.levels.{k}") for v in _as_list(lv)
            )
            for k, lv in levels_raw.items()
        }
    else:
        levels = tuple(_number(v, "outputs.levels") for v in _as_list(levels_raw))
    quantiles = tuple(
        _number(q, "outputs.quantiles") for q in _as_list(tbl.get("quantiles", DEFAULT_QUANTILES))
    )
    for q in quantiles:
        if not 0.0 <= q <= 1.0:
            raise UQInputError("outputs.quantiles", f"{q} is not in [0, 1]", "give probabilities")
    confidence = _number(tbl.get("confidence", 0.95), "outputs.confidence")
    if not 0.0 < confidence < 1.0:
        raise UQInputError("outputs.confidence", f"{confidence} is not in (0, 1)", "e.g. 0.95")
    return OutputsConfig(
        names=names,
        levels=levels,
        quantiles=quantiles,
        bins=_positive_int(tbl.get("bins", 40), "outputs.bins", MAX_BINS),
        confidence=confidence,
        deterministic=_bool(tbl.get("deterministic", True), "outputs.deterministic"),
    )


def _run_dict(run: RunConfig) -> dict[str, Any]:
    return {
        "executor": run.executor,
        "workers": run.workers,
        "scheduler": run.scheduler,
        "batch_size": run.batch_size,
        "figures": run.figures,
    }


def _parse_run(tbl: dict[str, Any]) -> RunConfig:
    _check_keys(tbl, ("executor", "workers", "scheduler", "batch_size", "figures"), "run")
    executor = _str(tbl.get("executor", "process"), "run.executor")
    if executor not in EXECUTORS:
        _unknown(executor, EXECUTORS, "run.executor", what="executor")
    workers = tbl.get("workers")
    scheduler = tbl.get("scheduler")
    if scheduler is not None:
        scheduler = _str(scheduler, "run.scheduler")
        executor = "dask"
    return RunConfig(
        executor=executor,
        workers=None if workers is None else _positive_int(workers, "run.workers", MAX_WORKERS),
        scheduler=scheduler,
        batch_size=_positive_int(tbl.get("batch_size", 32), "run.batch_size", MAX_SAMPLES),
        figures=_bool(tbl.get("figures", True), "run.figures"),
    )


# -- small validators ----------------------------------------------------------------------
def _unknown(key: str, allowed: Sequence[str], where: str, what: str = "key") -> None:
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.5)
    fix = f"did you mean {close[0]!r}?" if close else f"valid: {', '.join(allowed)}"
    raise UQInputError(where, f"unknown {what} {key!r}", fix)


def _check_keys(tbl: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    for key in tbl:
        if key not in allowed:
            _unknown(key, allowed, f"{where}.{key}" if where else key)


def _table(tbl: Mapping[str, Any], key: str, where: str = "") -> dict[str, Any]:
    value = tbl.get(key, {})
    if not isinstance(value, dict):
        name = f"{where}.{key}" if where else key
        raise UQInputError(name, f"must be a table, got {value!r}", f"write [{name}] ...")
    return value


def _as_list(value: Any) -> list[Any]:
    return list(value) if isinstance(value, (list, tuple)) else [value]


def _str(value: Any, where: str) -> str:
    if not isinstance(value, str):
        raise UQInputError(where, f"must be a string, got {value!r}")
    return value


def _bool(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise UQInputError(where, f"must be true or false, got {value!r}")
    return value


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UQInputError(where, f"must be a number, got {value!r}")
    try:
        value = float(value)
    except OverflowError:
        raise UQInputError(where, "is too large", "give a finite number") from None
    if not math.isfinite(value):
        raise UQInputError(where, f"must be finite, got {value!r}", "give a finite number")
    return value


def _int(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise UQInputError(where, f"must be an integer, got {value!r}")
    return value


def _positive_int(value: Any, where: str, high: int | None = None) -> int:
    value = _int(value, where)
    if value < 1:
        raise UQInputError(where, f"must be positive, got {value}", "give an integer >= 1")
    if high is not None and value > high:
        raise UQInputError(
            where, f"{value:.3g} is more than the bound {high:g}", f"give at most {high:g}"
        )
    return value


def _seed(value: Any, where: str) -> int:
    value = _int(value, where)
    if not 0 <= value <= MAX_SEED:
        raise UQInputError(where, f"{value} is not a seed", "give an integer from 0 to 2**63 - 1")
    return value


def _check_surrogate_params(
    surrogates: Sequence[SurrogateConfig], design: DesignConfig | None, d: int
) -> None:
    """Construct each surrogate and check its parameters, before any computing: an
    unknown surrogate, an unknown or mistyped parameter, or more cross-validation folds
    than training points is a one-line error here, not an end-of-run warning."""
    from uqcore.plugins import create

    for cfg in surrogates:
        where = f"surrogate.{cfg.label}"
        try:
            create("surrogate", cfg.name, dict(cfg.params)).check_params()
        except UnknownPluginError as exc:
            raise UnknownPluginError(where, exc.problem, exc.fix) from None
        except UQInputError as exc:
            param = exc.field.rsplit(".", 1)[-1] if "." in exc.field else exc.field
            raise UQInputError(f"{where}.params.{param}", exc.problem, exc.fix) from None
        folds = cfg.cross_validation
        n_points = _design_points(cfg.design or design, d)
        if isinstance(folds, int) and n_points is not None and folds > n_points:
            raise UQInputError(
                f"{where}.cross_validation",
                f"{folds} folds for a design of {plural(n_points, 'point')}",
                f'use at most {plural(n_points, "fold")}, or "loo"',
            )


def _design_points(design: DesignConfig | None, d: int) -> int | None:
    """The number of training points of ``design`` (None when it cannot be told yet)."""
    if design is None:
        return None
    if design.size is not None:
        return design.size
    from uqcore.plugins import create

    try:
        return create("sampler", design.sampler, dict(design.params)).design_size(d)
    except (UQInputError, TypeError, ValueError):  # the runner reports these
        return None


# -- a small TOML writer for study dicts ---------------------------------------------------
def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if value != value:
            return "nan"
        if value in (float("inf"), float("-inf")):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {type(value).__name__} as TOML")


def _key(key: str) -> str:
    bare = key.replace("_", "").replace("-", "").isalnum() and key.isascii()
    return key if bare else json.dumps(key)


def dumps_toml(data: Mapping[str, Any]) -> str:
    """Write a study dict as TOML: top-level tables, arrays of tables, inline sub-tables."""
    lines: list[str] = []
    for name, value in data.items():
        if isinstance(value, dict):
            lines.append(f"[{_key(name)}]")
            lines.extend(f"{_key(k)} = {_toml_value(v)}" for k, v in value.items())
            lines.append("")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for item in value:
                lines.append(f"[[{_key(name)}]]")
                lines.extend(f"{_key(k)} = {_toml_value(v)}" for k, v in item.items())
                lines.append("")
        elif isinstance(value, list) and not value:
            continue  # an empty array of tables (no surrogates) is simply absent
        else:
            lines.insert(0, f"{_key(name)} = {_toml_value(value)}")
    return "\n".join(lines)
