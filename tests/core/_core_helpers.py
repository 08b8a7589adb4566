"""Shared helpers of the study tests."""

from __future__ import annotations

from typing import Any

TIMING_KEYS = {"seconds", "timings", "run", "wall"}


def run_uq(capsys: Any, *args: Any) -> tuple[int, str, str]:
    """Run the ``uq`` command in-process: its exit code, stdout and stderr."""
    from uqcore.cli import main

    try:
        main([str(a) for a in args])
        rc = 0
    except SystemExit as exc:
        rc = int(exc.code or 0)
    out, err = capsys.readouterr()
    return rc, out, err


def strip_timings(value: Any) -> Any:
    """``results.json`` without wall-clock numbers or executor settings."""
    if isinstance(value, dict):
        return {k: strip_timings(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [strip_timings(v) for v in value]
    return value


def step_study(**changes: Any) -> dict[str, Any]:
    """A raw study on the test model with a bifurcation (``core-step``)."""
    raw: dict[str, Any] = {
        "model": {"name": "core-step"},
        "random": {"x": {"distribution": "normal", "mean": 1.0, "std": 0.2}},
        "fixed": {"velocity": [1.0, 1.2]},
        "design": {"sampler": "core-normal", "size": 8, "seed": 1},
        "surrogate": [{"name": "core-poly"}],
        "monte_carlo": {"sampler": "core-normal", "size": 300, "seed": 2, "reference": True},
        "outputs": {"levels": [0.3]},
        "run": {"executor": "serial", "batch_size": 16, "figures": False},
    }
    raw.update(changes)
    return raw


def step_cli_args(
    mc: int = 200,
    velocities: str = "1.0,1.2",
    surrogate: bool = True,
    executor: str | None = "serial",
    extra: tuple[str, ...] = (),
) -> list[str]:
    """``uq run`` flags of a small study on ``core-step`` (the CLI form of
    :func:`step_study`): 8 design points, ``mc`` Monte Carlo runs, level 0.3."""
    args = [
        "--model", "core-step",
        "--random", "x=normal:1.0:0.2",
        "--fixed", f"velocity={velocities}",
        "--design", "core-normal", "--design-size", "8",
        *(["--surrogate", "core-poly"] if surrogate else []),
        "--mc", str(mc), "--mc-sampler", "core-normal", "--reference",
        "--level", "0.3", *extra,
        *(["--executor", executor] if executor else []),
        "-q", "--no-figures",
    ]  # fmt: skip
    return args
