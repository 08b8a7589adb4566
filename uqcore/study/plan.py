"""The plan of a study: everything decided before the first model run, checked once.

:func:`build_plan` turns a :class:`~uqcore.study.config.StudyConfig` into a frozen
:class:`StudyPlan`: the model built from its options, every input and output name checked
against it, the training designs and the Monte Carlo sample drawn, every surrogate
constructed, each case labelled from its swept values, the file names of the run checked
and the output directory checked. This is the study's one validation pass; the runner
only reads the plan. A bad study fails here, in one line naming the field, before anything
is written or computed.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sklearn.base import clone

import uqcore
from uqcore.errors import UnknownPluginError, UQInputError
from uqcore.executors import ModelSpec
from uqcore.model import Model
from uqcore.plugins import get_registry
from uqcore.store import STORE_NAME
from uqcore.study import naming
from uqcore.study.config import StudyConfig, SurrogateConfig
from uqcore.surrogate import Surrogate

#: The key of the study's shared training design (``[design]``).
SHARED_DESIGN = "design"


@dataclass(frozen=True)
class AdaptiveSpec:
    """How an adaptive design grows: to ``size`` runs, ``batch`` at a time, suggested
    for ``output`` and its exceedance ``levels``; ``field`` is the study field it comes
    from (``design`` or ``surrogate.<label>.design``)."""

    size: int
    batch: int
    output: str
    levels: tuple[float, ...]
    field: str


@dataclass(frozen=True, eq=False)
class Design:
    """A training design drawn for the plan: the study's ``[design]`` or a surrogate's own.

    ``key`` is the study field it comes from (``design`` or ``surrogate.<label>.design``),
    ``owner`` the label of the surrogate that owns it (None for the shared design).
    An adaptive design (``adaptive`` set) is its surrogate's own, ``x`` its initial
    design: the rest is suggested case by case while the study runs. An adaptive
    ``[design]`` gives every surrogate without a design of its own such a design.
    """

    key: str
    owner: str | None
    x: NDArray[np.float64]
    adaptive: AdaptiveSpec | None = None

    @property
    def description(self) -> str:
        """How the design is named in progress bars and warnings."""
        return "training design" if self.owner is None else f"training design of {self.owner}"


@dataclass(frozen=True, eq=False)
class SurrogatePlan:
    """One surrogate of the study: its configuration, an unfitted instance, its design."""

    config: SurrogateConfig
    template: Surrogate
    design: str

    @property
    def label(self) -> str:
        return self.config.label

    def fresh(self) -> Surrogate:
        """An unfitted copy (one per output fitted)."""
        return clone(self.template)


@dataclass(frozen=True)
class Case:
    """One combination of the swept values: its position, label and fixed inputs."""

    index: int
    label: str
    fixed: Mapping[str, float]
    swept: Mapping[str, float]

    @property
    def title(self) -> str:
        """The label, or ``"study"`` when nothing is swept (the study's only case)."""
        return self.label or "study"

    def file_name(self, *parts: str, suffix: str = ".csv") -> str:
        """A checked file name of this case, e.g. ``samples_velocity=23.csv``."""
        return naming.file_stem(parts[0], self.label, *parts[1:]) + suffix


@dataclass(frozen=True, eq=False)
class StudyPlan:
    """A study ready to run: built once by :func:`build_plan`, read by the runner."""

    study: StudyConfig
    model: Model
    spec: ModelSpec
    outputs: tuple[str, ...]
    designs: tuple[Design, ...]
    x_mc: NDArray[np.float64]
    surrogates: tuple[SurrogatePlan, ...]
    cases: tuple[Case, ...]
    out_dir: Path | None
    resume: bool

    def design(self, key: str) -> Design:
        """The design of ``key`` (``design`` or ``surrogate.<label>.design``)."""
        return next(d for d in self.designs if d.key == key)

    def inputs(
        self, x: NDArray[np.float64], fixed: Mapping[str, float]
    ) -> dict[str, NDArray[np.float64]]:
        """Model inputs (name -> column) of the design ``x`` at the fixed values."""
        return model_inputs(self.study, x, fixed)

    @property
    def mean_point(self) -> NDArray[np.float64]:
        """The random inputs at their means, as a one-row design."""
        return np.array([[p.mean for p in self.study.random]])


def model_inputs(
    study: StudyConfig, x: NDArray[np.float64], fixed: Mapping[str, float]
) -> dict[str, NDArray[np.float64]]:
    """Model inputs (name -> column) of the design ``x`` at the ``fixed`` values."""
    n = x.shape[0]
    cols = {p.name: x[:, j] for j, p in enumerate(study.random)}
    cols.update({k: np.full(n, float(v)) for k, v in fixed.items()})
    return cols


# -- building the plan ---------------------------------------------------------------------
def build_plan(study: StudyConfig, out_dir: str | Path | None, resume: bool = False) -> StudyPlan:
    """Check ``study`` against its model and the registered plugins, draw its designs,
    construct its surrogates and check ``out_dir``: the one validation pass of a run.
    (``out_dir=None``: a plan to inspect, not to run.)

    Raises :class:`~uqcore.errors.UQInputError` naming the field at fault.
    """
    model, spec = build_model(study)
    outputs = _check_names(study, model)
    d = len(study.random)
    mc = study.monte_carlo
    x_mc = _draw(study, mc.sampler, mc.params, mc.size, mc.seed, "monte_carlo")
    if x_mc.shape[0] != mc.size:
        raise UQInputError("monte_carlo.sampler", f"{mc.sampler!r} ignores the sample size")
    designs: list[Design] = []
    shared_adaptive = study.design is not None and study.design.adaptive
    if study.design is not None and not shared_adaptive:
        des = study.design
        x = _draw(study, des.sampler, des.params, des.size, des.seed, SHARED_DESIGN)
        designs.append(Design(SHARED_DESIGN, None, x))
    if shared_adaptive and all(cfg.design is not None for cfg in study.surrogates):
        raise UQInputError(
            "design.strategy",
            "an adaptive design needs a surrogate to suggest its runs, and no surrogate uses "
            "[design]",
            'add a [[surrogate]] without a design of its own, or use strategy = "fixed"',
        )
    surrogates: list[SurrogatePlan] = []
    for cfg in study.surrogates:
        key = SHARED_DESIGN
        des_cfg, source = cfg.design, f"surrogate.{cfg.label}.design"
        if des_cfg is None and shared_adaptive:
            des_cfg, source = study.design, SHARED_DESIGN
        cls = _plugin("surrogate", cfg.name, f"surrogate.{cfg.label}")
        template = make_surrogate(cfg, cls, study)
        if des_cfg is not None:
            key = f"surrogate.{cfg.label}.design"
            first = des_cfg.initial if des_cfg.adaptive and des_cfg.initial else des_cfg
            where = f"{source}.initial" if des_cfg.adaptive else source
            x = _draw(study, first.sampler, first.params, first.size, first.seed, where)
            adaptive = None
            if des_cfg.adaptive:
                adaptive = _adaptive_spec(study, model, outputs, des_cfg, source, template, x)
            designs.append(Design(key, cfg.label, x, adaptive))
        needed = template.n_coefficients(d)
        design = next(x for x in designs if x.key == key)
        n_points = design.adaptive.size if design.adaptive else design.x.shape[0]
        if n_points < needed:
            field_ = design.adaptive.field if design.adaptive else key
            raise UQInputError(
                f"surrogate.{cfg.label}",
                f"{cfg.name} has {needed} coefficients in {d} dimension(s) but the design "
                f"has {n_points} points",
                f"give {field_} at least {needed} points ({field_}.size >= {needed}, or the "
                "sampler's parameters for a fixed-size design)",
            )
        surrogates.append(SurrogatePlan(cfg, template, key))
    cases = _cases(study)
    for case in cases:  # range checks of every design point, before any run
        for x in (x_mc, *(des.x for des in designs)):
            model.prepare_inputs(model_inputs(study, x, case.fixed))
        case.file_name("samples")
        for sur in surrogates:
            case.file_name("training", sur.label)
    out = None if out_dir is None else Path(out_dir)
    if out is not None:
        check_out_dir(out, resume)
    for arr in (x_mc, *(des.x for des in designs)):
        arr.flags.writeable = False
    return StudyPlan(
        study=study,
        model=model,
        spec=spec,
        outputs=tuple(outputs),
        designs=tuple(designs),
        x_mc=x_mc,
        surrogates=tuple(surrogates),
        cases=cases,
        out_dir=out,
        resume=resume,
    )


def _adaptive_spec(
    study: StudyConfig,
    model: Model,
    outputs: Sequence[str],
    cfg: Any,
    field: str,
    template: Any,
    x: NDArray[np.float64],
) -> AdaptiveSpec:
    """Check an adaptive design against its model, surrogate, outputs and candidates."""
    if not getattr(type(model), "callable_repeatedly", True):
        raise UQInputError(
            f"{field}.strategy",
            f"model {model.name!r} cannot be called repeatedly (callable_repeatedly = False), "
            "and each round of an adaptive design is a new call",
            'use a fixed design (strategy = "fixed")',
        )
    if not (
        callable(getattr(template, "suggest", None)) and callable(getattr(template, "fit", None))
    ):
        raise UQInputError(
            f"{field}.strategy",
            f"{type(template).__name__} has no suggest(X, y, candidates, n, levels)",
            "derive it from uqcore.surrogate.Surrogate (its default suggest is space-filling), "
            'or use strategy = "fixed"',
        )
    output = cfg.output or outputs[0]
    if output not in outputs:
        raise UQInputError(f"{field}.output", f"{output!r} is not an analysed output",
                           _close(output, outputs))  # fmt: skip
    n0, size = x.shape[0], int(cfg.size)
    if size < n0:
        raise UQInputError(
            f"{field}.size",
            f"{size} is smaller than the initial design ({n0} points)",
            f"set {field}.size >= {n0} (the total of runs, initial design included)",
        )
    if size - n0 > study.monte_carlo.size:
        raise UQInputError(
            f"{field}.size",
            f"{size - n0} runs to suggest among {study.monte_carlo.size} Monte Carlo candidates",
            "raise monte_carlo.size or lower the design's size",
        )
    levels = tuple(study.outputs.levels_for(output))
    return AdaptiveSpec(size, int(cfg.batch), output, levels, field)


def _plugin(kind: str, name: str, where: str) -> type:
    try:
        return get_registry().get(kind, name).cls  # type: ignore[arg-type]
    except UnknownPluginError as exc:
        raise UnknownPluginError(where, exc.problem, exc.fix) from None


def _close(name: str, known: Sequence[str]) -> str:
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


def _check_names(study: StudyConfig, model: Model) -> list[str]:
    """Random, fixed and output names against the model; the analysed outputs."""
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
    return outputs


def _draw(
    study: StudyConfig,
    sampler_name: str,
    params: Mapping[str, Any],
    n: int | None,
    seed: int,
    where: str,
) -> NDArray[np.float64]:
    """Draw a design of the study's random inputs with a registered sampler."""
    d = len(study.random)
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
    x = np.array(sampler.sample(list(study.random), n, seed), dtype=float)
    if x.ndim != 2 or x.shape[1] != d or not np.all(np.isfinite(x)):
        raise RuntimeError(
            f"sampler {sampler_name!r} returned a design of shape {x.shape} for {d} parameters"
        )
    return x


def _cases(study: StudyConfig) -> tuple[Case, ...]:
    """The cases with their labels; two cases with one label would share files."""
    cases = []
    seen: dict[str, int] = {}
    for index, fixed in enumerate(study.cases()):
        swept = {k: fixed[k] for k in study.sweep}
        label = naming.case_label(swept)
        if label in seen:
            raise UQInputError(
                "fixed." + ",".join(study.sweep),
                f"cases {seen[label] + 1} and {index + 1} are both {label!r}",
                "give distinct swept values",
            )
        seen[label] = index
        cases.append(Case(index, label, dict(fixed), swept))
    return tuple(cases)


def check_out_dir(out: Path, resume: bool) -> None:
    """Refuse to overwrite a non-empty output directory unless resuming it."""
    if out.exists() and not out.is_dir():
        raise UQInputError("--out", f"{out} is a file", "choose a directory")
    from uqcore.store import unstarted  # only a lock file and an empty store: fresh

    non_empty = out.exists() and any(out.iterdir()) and not unstarted(out)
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
