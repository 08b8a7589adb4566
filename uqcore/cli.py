"""The ``uq`` command line: a thin typer layer over the library.

Commands: ``plugins``, ``run``, ``eval``, ``describe``, ``sample``, ``report`` (see
``docs/cli.md``). Bad input of any kind (an unknown plugin, a mistyped study field, an
unreadable TOML file, an occupied output directory, a foreign evaluation store, a
non-finite model output) prints exactly one line, ``error: <field>: <problem> (<fix>)``,
on stderr and exits with code 2, without a traceback.
"""

from __future__ import annotations

import functools
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, NoReturn

import numpy as np
import typer

from uqcore.errors import UQInputError


class _Command(typer.core.TyperCommand):
    """A typer command whose help shows plain metavars: ``MODEL``, not ``{model} <str>``."""

    def collect_usage_pieces(self, ctx: Any) -> list[str]:
        return [p.replace("{", "").replace("}", "") for p in super().collect_usage_pieces(ctx)]

    def format_help(self, ctx: Any, formatter: Any) -> None:
        for param in self.params:
            if isinstance(param, typer.core.TyperArgument):
                param.display_type_rich = lambda ctx: None  # type: ignore[method-assign]
        super().format_help(ctx, formatter)


app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    help="Uncertainty quantification of expensive nonlinear simulations.",
)
command = functools.partial(app.command, cls=_Command)


RANDOM_HELP = (
    "Random parameter NAME=DIST, repeated for each parameter. DIST is normal:MEAN:STD, "
    "uniform:LOWER:UPPER, truncnormal:MEAN:STD:LOWER:UPPER, or lognormal:MEAN:STD (mean "
    "and standard deviation of the variable itself), in the input's own unit."
)

# click's UsageError, reached through typer's public API: typer re-exports BadParameter from
# whichever click it runs on (the click package, or the copy recent typer vendors), so the
# CLI imports no distribution it does not declare.
UsageError: Any = next(cls for cls in typer.BadParameter.__mro__ if cls.__name__ == "UsageError")

EXIT_INPUT = 2
EXIT_INTERRUPTED = 130


def _version(value: bool) -> None:
    if value:
        from uqcore import __version__

        typer.echo(f"uq (uqcore) {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="Print the version and exit."
        ),
    ] = False,
) -> None:
    """Uncertainty quantification of expensive nonlinear simulations."""


def _plural(n: int, word: str) -> str:
    """``1 point``, ``2 points``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _unit(unit: str) -> str:
    """A unit for the terminal: ``-`` for a dimensionless quantity (unit ``"1"``)."""
    return "-" if unit in ("1", "") else unit


def _num(value: Any) -> str:
    """A number, a list of numbers or anything else, readably."""
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    if isinstance(value, (int, float)):
        return format(value, ".6g")
    if isinstance(value, list) and all(isinstance(v, (int, float)) for v in value):
        return "[" + ", ".join(format(v, ".6g") for v in value) + "]"
    return value if isinstance(value, str) else json.dumps(value)


def _table(header: list[str], rows: list[list[str]], indent: str = "  ") -> list[str]:
    """Left-aligned columns, the last one free."""
    widths = [max(len(r[j]) for r in [header, *rows]) for j in range(len(header) - 1)]
    lines = []
    for r in [header, *rows]:
        cells = [c.ljust(w) for c, w in zip(r, widths)] + [r[-1]]
        lines.append((indent + "  ".join(cells)).rstrip())
    return lines


def _fail(message: str) -> NoReturn:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(EXIT_INPUT)


def _guarded(func: Callable[..., Any]) -> Callable[..., Any]:
    """Turn user errors into one stderr line and exit code 2; Ctrl-C into code 130."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except UQInputError as exc:
            _fail(str(exc).replace("\n", " "))
        except OSError as exc:  # an output path that cannot be written, a missing file
            where = getattr(exc, "filename", None) or "path"
            reason = exc.strerror or type(exc).__name__
            _fail(f"{where}: {reason} (check the path and its permissions)")
        except KeyboardInterrupt:
            typer.echo(
                "interrupted: every finished batch is in the evaluation store; "
                "rerun with --resume to continue",
                err=True,
            )
            raise typer.Exit(EXIT_INTERRUPTED) from None

    return wrapper


def _assignments(items: list[str] | None, flag: str) -> dict[str, Any]:
    from uqcore.study.config import parse_value, split_assignment

    out = {}
    for item in items or []:
        key, value = split_assignment(item, flag)
        out[key] = parse_value(value)
    return out


def _numbers(items: list[str] | None, flag: str) -> dict[str, Any]:
    """``NAME=1.5`` or ``NAME=1,2,3`` (a list) for --set and --fixed."""
    from uqcore.study.config import parse_numbers, split_assignment

    out: dict[str, Any] = {}
    for item in items or []:
        key, value = split_assignment(item, flag)
        out[key] = parse_numbers(value, f"{flag} {key}")
    return out


# -- uq plugins ----------------------------------------------------------------------------
@command(short_help="List the installed models, samplers and surrogates.")
@_guarded
def plugins(
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """List every registered model, sampler and surrogate with its package."""
    from uqcore.plugins import get_registry

    registry = get_registry()
    infos = registry.all()
    if as_json:
        typer.echo(json.dumps([i.as_dict() for i in infos], indent=1))
        return
    width = max((len(i.name) for i in infos), default=4)
    for info in infos:
        typer.echo(f"{info.kind:<9} {info.name:<{width}}  {info.package}")
    for name, reason in registry.failures.items():
        typer.echo(f"failed    {name:<{width}}  {reason}")


# -- uq run --------------------------------------------------------------------------------
def _fmt(value: Any, spec: str = ".6g") -> str:
    return "nan" if value is None else format(value, spec)


SUMMARY_LEGEND = (
    "P>L: P(output > L), a failed run counted as exceeding; P(fail): failed runs; "
    "KS: Kolmogorov-Smirnov distance to the full model; [a, b]: the surrogate's own error",
    "runs: full-model runs; s: compute seconds; cost: full Monte Carlo / method, in runs "
    "and in compute time",
)


def _summary(results: dict[str, Any]) -> list[str]:
    """The results table: one block per case and output, one line per method."""
    timings = results.get("timings") or {}
    case_timings = {c.get("index"): c for c in timings.get("cases", [])}
    name = (results.get("study") or {}).get("study", {}).get("name", "study")
    lines = []
    for case in results["cases"]:
        header = case.get("label") or ", ".join(f"{k}={v:g}" for k, v in case["swept"].items())
        header = header or f"{name} (nothing swept)"
        method_timings = case_timings.get(case.get("index"), {}).get("methods", {})
        for out in case.get("outputs", results["outputs"]):
            lines.append(f"{header}  [{out}]")
            for method, entry in case["methods"].items():
                st = entry.get("stats", {}).get(out)
                if not st:
                    lines.append(f"  {method:<22} not fitted")
                    continue
                ci = (st.get("surrogate_ci") or {}).get("exceedance", {})
                exc = " ".join(
                    f"P>{k}={_fmt(v, '.4f')}"
                    + (f" [{_fmt(ci[k][0], '.3f')}, {_fmt(ci[k][1], '.3f')}]" if k in ci else "")
                    for k, v in st["exceedance"].items()
                )
                fail = (
                    f" P(fail)={_fmt(st.get('failure_probability'), '.4f')}"
                    if st.get("n_failed")
                    else ""
                )
                ks = f" KS={_fmt(st['ks_distance'], '.4f')}" if "ks_distance" in st else ""
                mt = method_timings.get(method, {})
                seconds = mt.get("seconds", entry.get("seconds"))
                cost = ""
                if "cost_ratio" in entry:
                    t_ratio = (mt.get("cost_ratio") or {}).get("compute_time")
                    cost = f" cost=x{_fmt(entry['cost_ratio']['model_runs'], '.4g')} runs"
                    if t_ratio is not None:
                        cost += f", x{_fmt(t_ratio, '.3g')} time"
                lines.append(
                    f"  {method:<22} mean={_fmt(st['mean'])} std={_fmt(st['std'])} "
                    f"{exc}{fail}{ks} runs={entry['n_model_evaluations']} "
                    f"{_fmt(seconds, '.3g')}s{cost}"
                )
    return [*lines, *SUMMARY_LEGEND]


@command(short_help="Run a study (design, surrogates, Monte Carlo, figures).")
@_guarded
def run(
    study: Annotated[
        Path | None,
        typer.Argument(metavar="STUDY.toml", help="Study file; or compose one with the flags."),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option(metavar="DIR", help="Output directory (default: results/<study name>)."),
    ] = None,
    resume: Annotated[
        bool, typer.Option(help="Continue (or rerun) the run in --out from its store.")
    ] = False,
    executor: Annotated[
        str | None, typer.Option(metavar="NAME", help="serial, process (default) or dask.")
    ] = None,
    workers: Annotated[
        int | None, typer.Option(metavar="N", help="Worker processes (default: all cores).")
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(metavar="ADDRESS", help="Join a Dask scheduler at tcp://HOST:PORT."),
    ] = None,
    batch_size: Annotated[
        int | None, typer.Option(metavar="N", help="Samples per model call.")
    ] = None,
    figures: Annotated[
        bool | None,
        typer.Option(
            "--figures/--no-figures",
            help="Draw the PNG figures into --out (default: the study's run.figures, on).",
            show_default=False,
        ),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bars.")] = False,
    model: Annotated[
        str | None, typer.Option(metavar="NAME", help="Model name (`uq plugins` lists them).")
    ] = None,
    option: Annotated[
        list[str] | None,
        typer.Option(metavar="KEY=VALUE", help="Model option, repeated for each option."),
    ] = None,
    random: Annotated[list[str] | None, typer.Option(metavar="NAME=DIST", help=RANDOM_HELP)] = None,
    fixed: Annotated[
        list[str] | None,
        typer.Option(
            metavar="NAME=V[,V2,...]", help="Fixed input NAME=V, or swept over NAME=V1,V2,..."
        ),
    ] = None,
    design: Annotated[
        str | None, typer.Option(metavar="SAMPLER", help="Training-design sampler.")
    ] = None,
    design_size: Annotated[
        int | None, typer.Option(metavar="N", help="Number of training points.")
    ] = None,
    design_seed: Annotated[
        int | None, typer.Option(metavar="SEED", help="Training-design seed.")
    ] = None,
    surrogate: Annotated[
        list[str] | None,
        typer.Option(metavar="NAME", help="Surrogate, repeated for each one to compare."),
    ] = None,
    mc: Annotated[int | None, typer.Option(metavar="N", help="Monte Carlo sample size.")] = None,
    mc_seed: Annotated[int | None, typer.Option(metavar="SEED", help="Monte Carlo seed.")] = None,
    mc_sampler: Annotated[
        str | None, typer.Option(metavar="SAMPLER", help="Monte Carlo sampler.")
    ] = None,
    reference: Annotated[
        bool | None,
        typer.Option(
            "--reference/--no-reference",
            help="Also run the Monte Carlo sample on the full model (the reference).",
            show_default=False,
        ),
    ] = None,
    level: Annotated[
        list[float] | None,
        typer.Option(
            metavar="X",
            help="Exceedance level P(output > X), applied to every output; repeatable. "
            "One output only: -O 'outputs.levels={rms_tip = [0.5]}'.",
        ),
    ] = None,
    output: Annotated[
        list[str] | None,
        typer.Option(metavar="NAME", help="Output to analyse (default: all); repeatable."),
    ] = None,
    override: Annotated[
        list[str] | None,
        typer.Option(
            "--override",
            "-O",
            metavar="FIELD=VALUE",
            help="Any study field, e.g. -O monte_carlo.size=500.",
        ),
    ] = None,
) -> None:
    """Run a study: training design, surrogates, Monte Carlo, statistics, figures.

    The study comes from STUDY.toml, from the flags, or both (the flags win). Everything
    goes into --out: results.json, the samples as CSV, the figures and the evaluation
    store that --resume continues from.
    """
    from uqcore.executors import make_executor
    from uqcore.store import STORE_NAME, EvaluationStore, model_version
    from uqcore.study.compose import compose_study
    from uqcore.study.plan import build_plan
    from uqcore.study.runner import run_plan

    cfg = compose_study(
        study,
        model=model,
        options=_assignments(option, "--option"),
        random=random,
        fixed=_numbers(fixed, "--fixed"),
        design=design,
        design_size=design_size,
        design_seed=design_seed,
        surrogate=surrogate,
        mc=mc,
        mc_seed=mc_seed,
        mc_sampler=mc_sampler,
        reference=reference,
        level=level,
        output=output,
        override=override,
    )
    cfg = cfg.with_run(
        executor=executor,
        workers=workers,
        scheduler=scheduler,
        batch_size=batch_size,
        figures=figures,
    )
    out_dir = out if out is not None else Path("results") / cfg.name
    plan = build_plan(cfg, out_dir, resume)  # the one validation pass, before any cluster
    out_dir.mkdir(parents=True, exist_ok=True)
    # The store takes the run directory's lock: a second writer is refused here, before
    # any executor (for Dask, a whole cluster) starts; closing it releases the lock.
    with EvaluationStore(out_dir / STORE_NAME, plan.study.study_hash()) as store:
        stored_before = len(store) if resume else 0
        stale = store.stale_versions(plan.spec.name) if stored_before else []
        if stale:  # the version is part of every key: nothing stored can be reused
            now = model_version(plan.spec.name) or "a package without a version"
            typer.echo(
                f"note: {_plural(stored_before, 'stored model evaluation')} of "
                f"{', '.join(stale)}, this is {now}: none can be reused, every evaluation is "
                "computed anew",
                err=True,
            )
        ex = make_executor(cfg.run.executor, cfg.run.workers, cfg.run.scheduler)
        try:
            source = study.read_text() if study is not None else None
            results = run_plan(plan, quiet=quiet, executor=ex, source_text=source, store=store)
        finally:
            ex.close()
        computed = len(store) - stored_before
    for case in results["cases"]:
        where = f"{case['label']}: " if case.get("label") else ""
        for w in case["warnings"]:
            typer.echo(f"warning: {where}{w}", err=True)
    for line in _summary(results):
        typer.echo(line)
    if resume:
        reused = 0 if stale else stored_before
        typer.echo(
            f"resumed: {_plural(reused, 'model evaluation')} reused from the store, "
            f"{computed} computed now"
        )
    typer.echo(f"results in {out_dir}")


# -- uq eval / describe --------------------------------------------------------------------
def _load_model(name: str, option: list[str] | None):
    import uqcore

    try:
        return uqcore.load_model(name, **_assignments(option, "--option"))
    except UQInputError as exc:
        if exc.field == "model":
            raise UQInputError("MODEL", exc.problem, exc.fix) from None
        raise


def _plain(values: np.ndarray) -> Any:
    values = np.asarray(values, dtype=float)
    return float(values[0]) if values.shape == (1,) else values.tolist()


@command("eval", short_help="Evaluate a model at given inputs.")
@_guarded
def eval_(
    model: Annotated[
        str, typer.Argument(metavar="MODEL", help="Model name (`uq plugins` lists them).")
    ],
    set_: Annotated[
        list[str] | None,
        typer.Option(
            "--set",
            metavar="NAME=V[,V2,...]",
            help="Input value (or a batch V1,V2,...); the others take their nominal values.",
        ),
    ] = None,
    option: Annotated[
        list[str] | None,
        typer.Option(metavar="KEY=VALUE", help="Model option, repeated for each option."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Evaluate a model at given inputs (the others at their nominal values)."""
    m = _load_model(model, option)
    inputs = _numbers(set_, "--set")
    prepared = m.prepare_inputs(inputs)
    start = time.perf_counter()
    outputs = m.evaluate(prepared)
    seconds = time.perf_counter() - start
    if outputs.failures:
        row, reason = sorted(outputs.failures.items())[0]
        at = ", ".join(f"{k}={v[row]:g}" for k, v in prepared.items())
        raise UQInputError(
            "outputs",
            f"the model gave a non-finite result ({reason}) at {at}",
            "check the inputs against `uq describe`",
        )
    names = m.output_names()
    result: dict[str, Any] = {
        "model": model,
        "inputs": {k: _plain(v) for k, v in prepared.items()},
        "outputs": {k: _plain(outputs[k]) for k in names if k in outputs},
        "seconds": seconds,
    }
    if as_json:
        typer.echo(json.dumps(result, indent=1))
        return
    units = {s.name: s.unit for s in m.outputs}
    values: dict[str, Any] = result["outputs"]
    width = max((len(k) for k in values), default=0)
    for k, v in values.items():
        unit = units.get(k, "")
        shown = "(dimensionless)" if unit in ("", "1") else unit
        typer.echo(f"{k:<{width}} = {_num(v)} {shown}")
    typer.echo(f"({seconds:.3g} s)")


def _valid_range(lower: float | None, upper: float | None) -> str:
    if lower is None and upper is None:
        return "any"
    if upper is None:
        return f">= {lower:g}"
    if lower is None:
        return f"<= {upper:g}"
    return f"{lower:g} to {upper:g}"


def _diagnostic_lines(info: dict[str, Any], indent: str = "  ") -> list[str]:
    lines = []
    for key, value in info.items():
        if isinstance(value, dict):
            lines.append(f"{indent}{key}:")
            lines += _diagnostic_lines(value, indent + "  ")
        else:
            lines.append(f"{indent}{key}: {_num(value)}")
    return lines


def describe_lines(info: dict[str, Any]) -> list[str]:
    """``uq describe`` as tables: options, inputs (with units, nominal values, valid ranges
    and descriptions), outputs, diagnostics."""
    lines = [f"model {info['model']}", "", "options:"]
    lines += _table(
        ["option", "value"], [[k, _num(v)] for k, v in (info.get("options") or {}).items()]
    )
    lines += ["", "inputs:"]
    lines += _table(
        ["input", "unit", "nominal", "valid range", "description"],
        [
            [
                s["name"],
                _unit(s["unit"]),
                _num(s["nominal"]),
                _valid_range(s["lower"], s["upper"]),
                s.get("description", ""),
            ]
            for s in info["inputs"]
        ],
    )
    lines += ["", "outputs:"]
    lines += _table(
        ["output", "unit", "description"],
        [[s["name"], _unit(s["unit"]), s.get("description", "")] for s in info["outputs"]],
    )
    if info.get("diagnostics"):
        lines += ["", "diagnostics:"] + _diagnostic_lines(info["diagnostics"])
    lines += ["", "(unit -: dimensionless)"]
    return lines


@command(short_help="Show a model's options, inputs, outputs and diagnostics.")
@_guarded
def describe(
    model: Annotated[
        str, typer.Argument(metavar="MODEL", help="Model name (`uq plugins` lists them).")
    ],
    option: Annotated[
        list[str] | None,
        typer.Option(metavar="KEY=VALUE", help="Model option, repeated for each option."),
    ] = None,
    set_: Annotated[
        list[str] | None,
        typer.Option(
            "--set", metavar="NAME=V", help="Input value for the diagnostics (default: nominal)."
        ),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Show a model's options, inputs, outputs and diagnostics.

    The diagnostics (for the delta wing: natural frequencies, lift slope, linear flutter
    point) are computed at the nominal inputs or at the --set values; progress goes to
    stderr.
    """
    from uqcore.study.results import to_jsonable

    m = _load_model(model, option)
    inputs = _numbers(set_, "--set")
    m.prepare_inputs(inputs)  # validates names and ranges
    at = ", ".join(f"{k}={v}" for k, v in inputs.items()) or "the nominal inputs"
    typer.echo(
        f"building {model} and computing its diagnostics at {at} "
        "(a first call also fills the model's caches: up to a minute for the delta wing) ...",
        err=True,
    )
    start = time.perf_counter()
    info = to_jsonable(m.describe(inputs or None))
    typer.echo(f"done in {time.perf_counter() - start:.1f} s", err=True)
    if as_json:
        typer.echo(json.dumps(info, indent=1))
        return
    for line in describe_lines(info):
        typer.echo(line)


# -- uq sample -----------------------------------------------------------------------------
@command(short_help="Draw a design in physical units as CSV.")
@_guarded
def sample(
    sampler: Annotated[
        str, typer.Argument(metavar="SAMPLER", help="Sampler name (`uq plugins` lists them).")
    ],
    random: Annotated[list[str], typer.Option(metavar="NAME=DIST", help=RANDOM_HELP)],
    n: Annotated[
        int | None,
        typer.Option(
            "-n",
            metavar="N",
            help="Number of points; required unless the sampler fixes its own size (ccd, points).",
        ),
    ] = None,
    seed: Annotated[int, typer.Option(metavar="SEED", help="Seed.")] = 0,
    param: Annotated[
        list[str] | None,
        typer.Option(metavar="KEY=VALUE", help="Sampler parameter, repeated for each one."),
    ] = None,
    out: Annotated[
        Path | None, typer.Option(metavar="FILE", help="CSV file (default: stdout).")
    ] = None,
) -> None:
    """Draw a design in physical units and write it as CSV (one column per parameter)."""
    import uqcore
    from uqcore.params import parse_parameter
    from uqcore.study.config import MAX_SAMPLES, MAX_SEED, split_assignment

    if not random:
        raise UQInputError("--random", "missing", "give --random NAME=normal:MEAN:STD")
    params = [parse_parameter(*split_assignment(r, "--random")) for r in random]
    s = uqcore.load_sampler(sampler, **_assignments(param, "--param"))
    if n is None and s.design_size(len(params)) is None:
        raise UQInputError("-n", "missing", "give the number of points with -n N")
    if n is not None and not 1 <= n <= MAX_SAMPLES:
        raise UQInputError("-n", f"{n:.3g} points is out of range", f"give 1 to {MAX_SAMPLES:g}")
    if not 0 <= seed <= MAX_SEED:
        raise UQInputError("--seed", f"{seed} is not a seed", "give an integer from 0 to 2**63 - 1")
    x = np.asarray(s.sample(params, n, seed), dtype=float)
    lines = [",".join(p.name for p in params)]
    lines += [",".join(repr(float(v)) for v in row) for row in x]
    text = "\n".join(lines) + "\n"
    if out is None:
        typer.echo(text, nl=False)
    else:
        out.write_text(text)
        typer.echo(f"{_plural(x.shape[0], 'point')} written to {out}", err=True)


# -- uq report -----------------------------------------------------------------------------
def _results_file(path: Path) -> Path:
    """The ``results.json`` of a run directory (or the file itself), which must exist."""
    from uqcore.study.results import RESULTS_NAME

    target = path if path.is_file() or path.name == RESULTS_NAME else path / RESULTS_NAME
    if not target.is_file():
        run_dir = target.parent
        raise UQInputError(
            str(target),
            "no such file",
            f"run `uq run STUDY.toml --out {run_dir}` first, or give the --out directory "
            "of a finished run",
        )
    return target


@command(short_help="Redraw a finished run's figures; --html writes report.html.")
@_guarded
def report(
    directory: Annotated[
        Path,
        typer.Argument(metavar="DIR", help="The --out directory of `uq run`, or its results.json."),
    ],
    html: Annotated[
        bool,
        typer.Option(
            "--html/--no-html",
            help="Also write DIR/report.html: one self-contained page (study, results, "
            "figures, reproduction notes) that opens offline.",
        ),
    ] = False,
) -> None:
    """Redraw the figures of a finished run from its results.json, into the run directory."""
    from uqcore.plotting import model_units, render_figures
    from uqcore.study.results import read_results

    path = _results_file(directory)
    run_dir = path.parent
    results = read_results(path)
    files = render_figures(results, run_dir)
    for line in _summary(results):
        typer.echo(line)
    typer.echo(f"{_plural(len(files), 'figure')} written to {run_dir}")
    if html:
        from uqcore.report import write_report

        page = write_report(results, run_dir, files, model_units(results))
        typer.echo(f"report: {page}")


# -- entry point ---------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> None:
    """The ``uq`` console script; usage errors are one line with exit code 2, too."""
    try:
        rc = app(args=argv, prog_name="uq", standalone_mode=False)
    except UsageError as exc:
        message = exc.format_message()
        if "\n" in message.strip():  # `uq` without a command: the help text
            typer.echo(message, err=True)
        else:
            where = exc.ctx.command_path if exc.ctx is not None else "uq"
            typer.echo(f"error: {message} (see `{where} --help`)", err=True)
        sys.exit(EXIT_INPUT)
    except typer.Abort:
        typer.echo("interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
    sys.exit(rc if isinstance(rc, int) else 0)
