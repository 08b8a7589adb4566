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
