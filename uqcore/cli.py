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

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    help="Uncertainty quantification of expensive nonlinear simulations.",
)

# click's UsageError, reached through typer's public API: typer re-exports BadParameter from
# whichever click it runs on (the click package, or the copy recent typer vendors), so the
# CLI imports no distribution it does not declare.
UsageError: Any = next(cls for cls in typer.BadParameter.__mro__ if cls.__name__ == "UsageError")

EXIT_INPUT = 2
EXIT_INTERRUPTED = 130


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
    from uqcore.study.config import split_assignment

    out: dict[str, Any] = {}
    for item in items or []:
        key, value = split_assignment(item, flag)
        parts = [p for p in value.strip("[]").split(",") if p.strip()]
        try:
            numbers = [float(p) for p in parts]
        except ValueError:
            raise UQInputError(
                f"{flag} {key}", f"not a number: {value!r}", "give NAME=VALUE"
            ) from None
        if not numbers:
            raise UQInputError(f"{flag} {key}", "no value", "give NAME=VALUE")
        out[key] = numbers if len(numbers) > 1 or "," in value else numbers[0]
    return out


# -- uq plugins ----------------------------------------------------------------------------
@app.command()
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
                    f" P(fail)={_fmt(st['failure_probability'], '.4f')}"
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


@app.command()
@_guarded
def run(
    study: Annotated[Path | None, typer.Argument(help="Study file (TOML).")] = None,
    out: Annotated[Path | None, typer.Option(help="Output directory.")] = None,
    resume: Annotated[bool, typer.Option(help="Continue a run in --out.")] = False,
    executor: Annotated[str | None, typer.Option(help="serial, process (default) or dask.")] = None,
    workers: Annotated[int | None, typer.Option(help="Worker processes.")] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="Join a Dask scheduler at tcp://HOST:PORT.")
    ] = None,
    batch_size: Annotated[int | None, typer.Option(help="Samples per model call.")] = None,
    figures: Annotated[bool | None, typer.Option("--figures/--no-figures")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bars.")] = False,
    model: Annotated[str | None, typer.Option(help="Model name.")] = None,
    option: Annotated[list[str] | None, typer.Option(help="Model option KEY=VALUE.")] = None,
    random: Annotated[
        list[str] | None, typer.Option(help="Random parameter NAME=normal:MEAN:STD.")
    ] = None,
    fixed: Annotated[
        list[str] | None, typer.Option(help="Fixed NAME=V, or swept NAME=V1,V2,...")
    ] = None,
    design: Annotated[str | None, typer.Option(help="Training-design sampler.")] = None,
    design_size: Annotated[int | None, typer.Option(help="Training points.")] = None,
    design_seed: Annotated[int | None, typer.Option(help="Training-design seed.")] = None,
    surrogate: Annotated[list[str] | None, typer.Option(help="Surrogate name.")] = None,
    mc: Annotated[int | None, typer.Option(help="Monte Carlo size.")] = None,
    mc_seed: Annotated[int | None, typer.Option(help="Monte Carlo seed.")] = None,
    mc_sampler: Annotated[str | None, typer.Option(help="Monte Carlo sampler.")] = None,
    reference: Annotated[
        bool | None, typer.Option("--reference/--no-reference", help="Full-model MC.")
    ] = None,
    level: Annotated[list[float] | None, typer.Option(help="Exceedance level.")] = None,
    output: Annotated[list[str] | None, typer.Option(help="Output to analyse.")] = None,
    override: Annotated[
        list[str] | None,
        typer.Option("--override", "-O", help="Any study field, e.g. monte_carlo.size=500."),
    ] = None,
) -> None:
    """Run a study: training design, surrogates, Monte Carlo, statistics, figures."""
    from uqcore.executors import make_executor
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
    ex = make_executor(cfg.run.executor, cfg.run.workers, cfg.run.scheduler)
    try:
        source = study.read_text() if study is not None else None
        results = run_plan(plan, quiet=quiet, executor=ex, source_text=source)
    finally:
        ex.close()
    for case in results["cases"]:
        where = f"{case['label']}: " if case.get("label") else ""
        for w in case["warnings"]:
            typer.echo(f"warning: {where}{w}", err=True)
    for line in _summary(results):
        typer.echo(line)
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


@app.command("eval")
@_guarded
def eval_(
    model: Annotated[str, typer.Argument(help="Model name.")],
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Input NAME=VALUE (or V1,V2,... ).")
    ] = None,
    option: Annotated[list[str] | None, typer.Option(help="Model option KEY=VALUE.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Evaluate a model at given inputs (others at their nominal values)."""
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
    result = {
        "model": model,
        "inputs": {k: _plain(v) for k, v in prepared.items()},
        "outputs": {k: _plain(outputs[k]) for k in names if k in outputs},
        "seconds": seconds,
    }
    if as_json:
        typer.echo(json.dumps(result, indent=1))
        return
    units = {s.name: s.unit for s in m.outputs}
    for k, v in result["outputs"].items():
        typer.echo(f"{k} = {v} {units.get(k, '')}".rstrip())
    typer.echo(f"({seconds:.3g} s)")


@app.command()
@_guarded
def describe(
    model: Annotated[str, typer.Argument(help="Model name.")],
    option: Annotated[list[str] | None, typer.Option(help="Model option KEY=VALUE.")] = None,
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Input NAME=VALUE for diagnostics.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Show a model's options, inputs, outputs and diagnostics."""
    from uqcore.study.results import to_jsonable

    m = _load_model(model, option)
    inputs = _numbers(set_, "--set")
    m.prepare_inputs(inputs)  # validates names and ranges
    info = to_jsonable(m.describe(inputs or None))
    if as_json:
        typer.echo(json.dumps(info, indent=1))
        return
    typer.echo(f"model {info['model']}  options {json.dumps(info['options'])}")
    typer.echo("inputs:")
    for s in info["inputs"]:
        rng = f"[{s['lower']}, {s['upper']}]"
        typer.echo(f"  {s['name']:<16} {s['unit']:<8} nominal {s['nominal']:<12g} {rng}")
    typer.echo("outputs:")
    for s in info["outputs"]:
        typer.echo(f"  {s['name']:<16} {s['unit']:<8} {s['description']}")
    if info["diagnostics"]:
        typer.echo("diagnostics:")
        for k, v in info["diagnostics"].items():
            typer.echo(f"  {k}: {json.dumps(v)}")


# -- uq sample -----------------------------------------------------------------------------
@app.command()
@_guarded
def sample(
    sampler: Annotated[str, typer.Argument(help="Sampler name.")],
    random: Annotated[
        list[str] | None, typer.Option(help="Random parameter NAME=normal:MEAN:STD.")
    ] = None,
    n: Annotated[int | None, typer.Option("-n", help="Number of points.")] = None,
    seed: Annotated[int, typer.Option(help="Seed.")] = 0,
    param: Annotated[list[str] | None, typer.Option(help="Sampler parameter KEY=VALUE.")] = None,
    out: Annotated[Path | None, typer.Option(help="CSV file (default: stdout).")] = None,
) -> None:
    """Draw a design in physical units and write it as CSV."""
    import uqcore
    from uqcore.params import parse_parameter
    from uqcore.study.config import split_assignment

    if not random:
        raise UQInputError("--random", "missing", "give --random NAME=normal:MEAN:STD")
    params = [parse_parameter(*split_assignment(r, "--random")) for r in random]
    s = uqcore.load_sampler(sampler, **_assignments(param, "--param"))
    if n is None and s.design_size(len(params)) is None:
        raise UQInputError("-n", "missing", "give the number of points with -n N")
    x = np.asarray(s.sample(params, n, seed), dtype=float)
    lines = [",".join(p.name for p in params)]
    lines += [",".join(repr(float(v)) for v in row) for row in x]
    text = "\n".join(lines) + "\n"
    if out is None:
        typer.echo(text, nl=False)
    else:
        out.write_text(text)
        typer.echo(f"{x.shape[0]} points written to {out}", err=True)


# -- uq report -----------------------------------------------------------------------------
@app.command()
@_guarded
def report(
    directory: Annotated[Path, typer.Argument(metavar="DIR", help="Output of `uq run`.")],
) -> None:
    """Re-render the figures of a finished run from its results.json."""
    from uqcore.plotting import render_figures
    from uqcore.study.results import read_results

    results = read_results(directory)
    files = render_figures(results, directory)
    for line in _summary(results):
        typer.echo(line)
    typer.echo(f"{len(files)} figures written to {directory}")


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
