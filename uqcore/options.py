"""Checked option values for models, surrogates and samplers (built-in and third-party).

Options arrive from TOML, from ``--option KEY=VALUE`` or from Python; each helper returns
the value in its proper type or raises a one-line :class:`~uqcore.errors.UQInputError`
naming the option and the fix. Integers must be integers (``2.0`` is accepted as ``2``,
``2.7`` never), booleans must be booleans (``"no"`` is not false), floats must be finite
unless asked otherwise, and ranges are checked where given::

    self.n_modes = as_int(n_modes, "n_modes", low=1, high=64)
    self.dt = as_float(dt, "dt", low=1e-9, low_open=True)
    self.record_history = as_bool(record_history, "record_history")
    self.kernel = as_choice(kernel, "kernel", ("rbf", "matern32", "matern52"))
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from uqcore.errors import UQInputError

#: The default cap on time steps of one model run (one sample), for models that march in
#: time: enough for every documented study, small enough that a mistyped ``t_end`` or
#: ``dt`` fails at once instead of running for days.
DEFAULT_MAX_STEPS = 10_000_000


def _range_fix(low: float | None, high: float | None, low_open: bool = False) -> str:
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        parts.append(f"<= {high:g}")
    return "give a value " + " and ".join(parts) if parts else "give a finite number"


def _check_range(
    value: float, field: str, low: float | None, high: float | None, low_open: bool
) -> None:
    too_low = low is not None and (value <= low if low_open else value < low)
    if too_low or (high is not None and value > high):
        if low == 0 and high is None:
            problem = f"must be {'positive' if low_open else 'non-negative'}, got {value!r}"
        else:
            problem = f"{value!r} is out of range"
        raise UQInputError(field, problem, _range_fix(low, high, low_open))


def as_int(value: Any, field: str, *, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an int: an int, or a float with no fractional part; never a bool."""
    if isinstance(value, bool):
        raise UQInputError(field, f"must be an integer, got {value!r}", "give a whole number")
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        value = int(value)
    if not isinstance(value, int):
        try:
            import numpy as np

            if isinstance(value, np.integer):
                value = int(value)
        except ImportError:  # pragma: no cover - numpy is a dependency
            pass
    if not isinstance(value, int):
        raise UQInputError(field, f"must be an integer, got {value!r}", "give a whole number")
    _check_range(value, field, low, high, False)
    return value


def as_float(
    value: Any,
    field: str,
    *,
    finite: bool = True,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
) -> float:
    """``value`` as a float (ints accepted), finite unless ``finite=False``, in range.

    ``low_open`` makes the lower bound exclusive (``low_open=True, low=0``: positive).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            import numpy as np

            ok = isinstance(value, (np.integer, np.floating))
        except ImportError:  # pragma: no cover
            ok = False
        if not ok:
            raise UQInputError(field, f"must be a number, got {value!r}", _range_fix(low, high))
    try:
        value = float(value)
    except OverflowError:
        raise UQInputError(field, "is too large", _range_fix(low, high)) from None
    if math.isnan(value) or (finite and math.isinf(value)):
        raise UQInputError(field, f"must be finite, got {value!r}", _range_fix(low, high, low_open))
    _check_range(value, field, low, high, low_open)
    return value


def as_bool(value: Any, field: str) -> bool:
    """``value`` as a bool: only ``true``/``false`` (no strings, no numbers)."""
    if isinstance(value, bool):
        return value
    try:
        import numpy as np

        if isinstance(value, np.bool_):
            return bool(value)
    except ImportError:  # pragma: no cover
        pass
    raise UQInputError(field, f"must be true or false, got {value!r}", "write true or false")


def as_choice(value: Any, field: str, choices: Sequence[Any]) -> Any:
    """``value`` if it is one of ``choices``; else an error listing them (and a near one)."""
    for choice in choices:
        if type(choice) is type(value) and choice == value:
            return value
    import difflib

    shown = ", ".join(str(c) for c in choices)
    close = (
        difflib.get_close_matches(value, [c for c in choices if isinstance(c, str)], n=1)
        if isinstance(value, str)
        else []
    )
    fix = f"use one of {shown}" + (f"; did you mean {close[0]!r}?" if close else "")
    raise UQInputError(field, f"unknown value {value!r}", fix)


def as_optional(value: Any, check: Any, *args: Any, **kwargs: Any) -> Any:
    """``None`` stays ``None``; anything else goes through ``check(value, *args, **kwargs)``."""
    return None if value is None else check(value, *args, **kwargs)


def check_steps(n_steps: float, field: str, max_steps: int, what: str = "one run") -> int:
    """Refuse a run of more than ``max_steps`` time steps, naming ``field`` and the fix."""
    if not math.isfinite(n_steps) or n_steps > max_steps:
        shown = "infinitely many" if not math.isfinite(n_steps) else f"{n_steps:.3g}"
        raise UQInputError(
            field,
            f"{what} would take {shown} time steps, more than max_steps = {max_steps}",
            "shorten the simulated time, enlarge the time step, or raise the max_steps option",
        )
    return int(n_steps)


def saturation_options(tol: Any, cycles: Any, floor: Any, prefix: str) -> tuple[float, int, float]:
    """The checked options of a march to saturation (a model that runs each sample until
    its limit cycle has settled): ``(saturation_tol, saturation_cycles, saturation_floor)``,
    each named ``prefix + name`` in an error."""
    return (
        as_float(tol, prefix + "saturation_tol", low=0.0, high=1.0, low_open=True),
        as_int(cycles, prefix + "saturation_cycles", low=1, high=1000),
        as_float(floor, prefix + "saturation_floor", low=0.0, low_open=True),
    )


def check_saturation_cap(
    max_sim_time: float, cycles: int, frequency_hz: float, field: str, example: float
) -> None:
    """Refuse a cap ``max_sim_time`` shorter than ``cycles + 1`` periods at
    ``frequency_hz``: the saturation test could never compare the cycles it needs."""
    need = (cycles + 1) / float(frequency_hz)
    if max_sim_time < need:
        raise UQInputError(
            field,
            f"{max_sim_time:g} s is shorter than {cycles + 1} "
            f"oscillation periods ({need:.3g} s at {frequency_hz:.3g} Hz)",
            f"give max_sim_time >= {need:.3g} s (e.g. {example:g}) or fewer saturation_cycles",
        )
