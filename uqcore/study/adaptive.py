"""Adaptive (sequential) training designs: the initial runs, then rounds of suggested runs.

An adaptive design of a surrogate (see :class:`~uqcore.study.plan.AdaptiveSpec`) runs
its initial design on the full model, then, round after round, fits the surrogate to the
successful runs of the design's output, asks it (:meth:`Surrogate.suggest`) for the next
``batch`` points among the study's Monte Carlo inputs not yet run (they are the input
distribution, so a count of candidates is probability), and runs them, until ``size``
full-model runs are spent. With fewer successful runs than the surrogate has
coefficients ``suggest`` may still choose (the two-region surfaces bisect the gap between
the threshold classes in 1-D); where it raises, the round takes the space-filling points
of :func:`~uqcore.design_criteria.maximin_indices` instead (with a warning unless it
simply had too few runs to fit).

Every round goes through the evaluation store, and each suggestion depends only on the
stored outputs, the Monte Carlo inputs and the surrogate's parameters, so a run resumed
after a kill suggests the same points, finds them stored and recomputes nothing.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from uqcore.design_criteria import maximin_indices
from uqcore.study.evaluation import Evaluation, Evaluator
from uqcore.study.plan import AdaptiveSpec, Design, SurrogatePlan


@dataclass(frozen=True)
class AdaptiveRun:
    """An adaptive design run for one case: every point in the order run, the round each
    was added in (0: the initial design), their full-model results, the seconds the
    surrogate took to suggest them, and warnings."""

    x: NDArray[np.float64]
    rounds: NDArray[np.int64]
    evaluation: Evaluation
    seconds: float
    warnings: list[str] = field(default_factory=list)

    @property
    def n_rounds(self) -> int:
        """Rounds of suggested points (the initial design not counted)."""
        return int(self.rounds.max(initial=0))


def run_adaptive(
    evaluator: Evaluator,
    design: Design,
    surrogate: SurrogatePlan,
    fixed: Mapping[str, float],
    tag: str,
) -> AdaptiveRun:
    """Run the adaptive ``design`` of ``surrogate`` at the ``fixed`` inputs of a case."""
    spec = design.adaptive
    if spec is None:
        raise ValueError(f"design {design.key!r} is not adaptive")
    x_mc = evaluator.plan.x_mc
    label = f"{tag}: {design.description}"
    x = design.x
    rounds = np.zeros(len(x), dtype=np.int64)
    ev = evaluator.design(x, fixed, label)
    notes: list[str] = []
    seconds = 0.0
    r = 0
    while ev.n_unique < spec.size:
        r += 1
        pool = np.flatnonzero(not_in(x_mc, x))
        if pool.size == 0:
            notes.append(f"round {r}: no Monte Carlo candidate left; design stopped at {len(x)}")
            break
        n = min(spec.batch, spec.size - ev.n_unique)
        t0 = time.perf_counter()
        picks = suggest_indices(surrogate, spec, x, ev, x_mc[pool], n, notes, r)
        seconds += time.perf_counter() - t0
        x = np.vstack([x, x_mc[pool[picks]]])
        rounds = np.append(rounds, np.full(len(picks), r, dtype=np.int64))
        before = ev.n_unique
        evaluator.design(x[-len(picks) :], fixed, f"{label}, round {r}")
        ev = evaluator.design(x, fixed, label)  # every point, now all from the store
        if ev.n_unique == before:  # repeated candidates: nothing new to run
            notes.append(f"round {r}: no new point; design stopped at {len(x)}")
            break
    x.flags.writeable = False
    return AdaptiveRun(x, rounds, ev, seconds, notes)


def suggest_indices(
    surrogate: SurrogatePlan,
    spec: AdaptiveSpec,
    x: NDArray[np.float64],
    ev: Evaluation,
    candidates: NDArray[np.float64],
    n: int,
    notes: list[str],
    r: int,
) -> NDArray[np.int64]:
    """``n`` distinct indices into ``candidates``: the surrogate's suggestion on the
    successful runs of ``spec.output``, completed by maximin if it gives fewer."""
    y = ev.outputs.get(spec.output, np.full(len(x), np.nan))
    ok = ev.ok & np.isfinite(y)
    sur = surrogate.fresh()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the fit's warnings are recorded by the final fit
            raw = sur.suggest(x[ok], y[ok], candidates, n, list(spec.levels))
    except Exception as exc:  # the design goes on space-filling
        if ok.sum() >= sur.n_coefficients(x.shape[1]):  # not just too few runs to fit: say so
            notes.append(f"round {r}: suggest failed ({type(exc).__name__}: {exc}); maximin")
        return maximin_indices(x, candidates, n)
    idx = np.asarray(raw).ravel()
    if idx.size and (
        not np.issubdtype(idx.dtype, np.integer) or idx.min() < 0 or idx.max() >= len(candidates)
    ):
        raise RuntimeError(
            f"{type(sur).__name__}.suggest returned {idx!r}, not indices into its "
            f"{len(candidates)} candidates"
        )
    picks = np.array(list(dict.fromkeys(idx.tolist()))[:n], dtype=np.int64)
    if len(picks) < n:
        pool = np.ones(len(candidates), dtype=bool)
        pool[picks] = False
        more = maximin_indices(np.vstack([x, candidates[picks]]), candidates, n - len(picks), pool)
        picks = np.concatenate([picks, more]).astype(np.int64)
    return picks


def not_in(candidates: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Rows of ``candidates`` equal to no row of ``x`` (exact comparison)."""
    seen = {row.tobytes() for row in np.ascontiguousarray(x, dtype=float)}
    rows = np.ascontiguousarray(candidates, dtype=float)
    return np.array([row.tobytes() not in seen for row in rows], dtype=bool)
