"""Held-out check of the adaptive two-region designs: random analytic bifurcation cases.

Nothing in the surrogates was tuned on these cases: they are drawn once from a fixed
seed (``--seed``, default 2026) and this script is meant to be run once, after the
tuning on ``bench_adaptive_analytic.py``, its numbers reported as they come. Each case
is an :class:`~uq_testmodels.onset.OnsetModel` ``y = F(m(x))`` with

- ``d`` = 1 or 2 inputs, independent ``N(1, sigma)``, ``sigma ~ U(0.05, 0.15)``;
- an onset ``F`` drawn from ``jump``, ``sqrt``, ``saturating``, a height ``h ~ U(0.5, 2)``;
- a margin ``m = w . (x - 1) + k (x_1 - 1)^2 - c``: the margin's spread
  ``|w| sigma ~ U(0.5, 2)``, ``w``'s direction uniform (2-D); the curvature
  ``k sigma^2 / (|w| sigma) ~ U(-0.5, 0.5)`` in 2-D (a curved boundary) and
  ``U(-0.15, 0.15)`` in 1-D (a curved branch, the parabola's vertex kept beyond 4 sigma so
  the boundary is one point); the onset location ``c`` such that
  ``P(region 2) = P(m > 0) ~ U(0.15, 0.85)``;
- two levels, with ``P(y > L) ~ U(0.5, 0.95) P(region 2)`` and
  ``U(0.05, 0.5) P(region 2)``.

``--dims 4`` adds 4-D cases, drawn the same way from their own generator (``--seed-4d``,
default 2028, fixed before any surrogate ran on them): ``w``'s direction uniform on the
sphere, the curvature a rank-one quadratic ``k (v . (x - 1))^2`` along its own uniform
direction ``v`` (:class:`~uq_testmodels.directional.DirectionalOnset`),
``k sigma^2 / (|w| sigma) ~ U(-0.5, 0.5)`` as in 2-D; budget 40, the two 4-D rows of
``bench_adaptive_analytic.py`` (extrapolate, ``branch_boundary``, "auto", boundary
acquisition from 30 initial runs, with and without ``fill_below = 1``, ``fill_pool =
"undisputed"``), and the same two with ``branch_level`` ("branch level"); the Monte Carlo
candidates of 4-D case ``i`` from seed 12745 + i.

The exact ``P(y > L)`` comes from the model's quadrature (``OnsetModel.exceedance``; in
4-D reduced to it, ``DirectionalOnset.reduced``). ``--per-design`` prints each design's
errors, region-2 run counts and, for a change surface, its error with the true boundary
("fit only") and with the true branch ("boundary only"); ``--cache DIR`` keeps each final
design and refits it on the next run instead of choosing it again (valid only while
``suggest`` is unchanged).

Budgets are the paper's (8 runs in 1-D, 15 in 2-D); the designs are those of
``bench_adaptive_analytic.py`` (an LHS of the budget, or an LHS of 4 / 12 runs, with the
exceedance acquisition 4 / 6, and then ``suggest`` one run at a time), ``--designs`` random LHS seeds per case. Reported: one
row per (d, surrogate, design) over all cases, designs and levels (median and 90th
percentile of ``|P_surrogate - P_exact|``, coverage and mean width of the 95% interval),
and with ``--per-case`` one row per case.

Run:  python examples/benchmarks/bench_adaptive_heldout.py [--cases 8] [--designs 8]
      [--mc 20000] [--seed 2026] [--per-case] [--methods LABEL-SUBSTRING ...]
      [--only LHS|adaptive] [--dims 1 2 4] [--seed-4d 2028] [--per-design] [--cache DIR]
      [--case-ids 4d-8 4d-9 ...] [--refit KEY=VALUE ...]

``--refit KEY=VALUE ...`` (with ``--cache``) takes the row's cached final designs as they
are and does the final fit and interval with the row's parameters updated (e.g.
``region2_model=auto-index``): one row's designs refitted with another model; the rows
printed say "refit with ...", and a design not in the cache is refused (exit 2).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import time
import warnings
from typing import Any

import numpy as np
from adaptive_rows import (
    INDEX_ROWS,
    LEVEL_SHARE_ROWS,
    VERSION_SPACE_ROWS,
    add_replay_arguments,
    check_refit,
    final_fit,
    parse_replay_arguments,
    refit_label,
)
from bench_adaptive_analytic import CASES as ANALYTIC
from scipy import stats
from scipy.optimize import brentq
from scipy.stats import qmc
from uq_surrogates.regions import adaptive_initial_size
from uq_testmodels.directional import DirectionalOnset
from uq_testmodels.onset import SMALL, OnsetModel

import uqcore
from uqcore.params import RandomParameter

METHODS = {
    # d: [(label, surrogate, params)]
    1: [
        ("two-region (anchored, region 2 auto)", "two-region-quadratic", {"region2_model": "auto"}),
        (
            "two-region (anchored, region 2 gp, exceedance)",
            "two-region-quadratic",
            {"region2_model": "gp", "acquisition": "exceedance"},
        ),
        (
            "two-region (anchored, region 2 gp, exceedance, bracket 0.01)",
            "two-region-quadratic",
            {"region2_model": "gp", "acquisition": "exceedance", "bracket_budget": 0.01},
        ),
        (
            "two-region (midpoint, region 2 auto, exceedance, bracket 0.01)",
            "two-region-quadratic",
            {
                "boundary_estimate": "midpoint",
                "region2_model": "auto",
                "acquisition": "exceedance",
                "bracket_budget": 0.01,
            },
        ),
        ("gp", "gp", {}),
    ],
    2: [
        ("two-region (anchored, region 2 auto)", "two-region-quadratic", {"region2_model": "auto"}),
        (
            "change-surface (anchored, region 2 auto)",
            "change-surface",
            {"region2_model": "auto"},
        ),
        (
            "change-surface classifier (midpoint, region 2 auto)",
            "change-surface",
            {"boundary": "classifier", "boundary_estimate": "midpoint", "region2_model": "auto"},
        ),
        (
            "change-surface classifier (midpoint, region 2 auto, exceedance)",
            "change-surface",
            {
                "boundary": "classifier",
                "boundary_estimate": "midpoint",
                "region2_model": "auto",
                "acquisition": "exceedance",
            },
        ),
        (
            "change-surface classifier (midpoint, region 2 gp, exceedance)",
            "change-surface",
            {
                "boundary": "classifier",
                "boundary_estimate": "midpoint",
                "region2_model": "gp",
                "acquisition": "exceedance",
            },
        ),
        *VERSION_SPACE_ROWS,
        *INDEX_ROWS,
        *LEVEL_SHARE_ROWS,
        ("gp", "gp", {}),
    ],
}
#: The 4-D row of ``bench_adaptive_analytic.py`` that meets the goals on boundary-4d and,
#: beside it, the same row with the fill rule at its default: taken from that script's
#: table, so that they are the same methods.
ROWS_4D = (
    "change-surface (extrapolate, branch, region 2 auto)",
    "change-surface (extrapolate, branch, region 2 auto, fill first, undisputed)",
    # the same two with the boundary as the region-2 fit's level set (branch_level)
    "change-surface (extrapolate, branch, region 2 auto, branch level)",
    "change-surface (extrapolate, branch, region 2 auto, fill first, undisputed, branch level)",
    # the level-set row with a third of the suggested runs on the level contours
    "change-surface (extrapolate, branch, region 2 auto, branch level, level share)",
    "change-surface (extrapolate, branch, region 2 auto, branch level, level share from bisection)",
    # the level-set row with the single index offered to "auto"
    "change-surface (extrapolate, branch, region 2 auto-index, branch level)",
)
METHODS[4] = [row for row in ANALYTIC["boundary-4d"][2] if row[0] in ROWS_4D]
assert len(METHODS[4]) == len(ROWS_4D), "bench_adaptive_analytic's 4-D rows were renamed"
BUDGET = {1: 8, 2: 15, 4: 40}
# the exceedance acquisition: adaptive_initial_size (4, 6); 4-D: two quadratics'
# coefficients, bench_adaptive_analytic's initial design of the boundary acquisition
INITIAL = {1: 4, 2: 12, 4: 30}
SEED_4D = 2028  # --seed-4d: the 4-D cases' own generator, drawn once before any fit
OVERRIDE: dict[int, int] = {}  # --initial D=N


def case_model(d: int, params: dict[str, Any]) -> OnsetModel:
    """An :class:`OnsetModel` with ``d`` inputs and the drawn parameters (4-D: its curvature
    along ``params["direction"]``, a :class:`~uq_testmodels.directional.DirectionalOnset`)."""
    base = DirectionalOnset if "direction" in params else OnsetModel
    cls = type(f"HeldOut{d}D", (base,), {"name": f"heldout-{d}d", "dim": d, "_defaults": {}})
    return cls(**params)


def draw_case(rng: np.random.Generator, d: int) -> dict[str, Any]:
    """One random case: the model's parameters, sigma and the two levels."""
    while True:
        sigma = rng.uniform(0.05, 0.15)
        onset = str(rng.choice(["jump", "sqrt", "saturating"]))
        height = rng.uniform(0.5, 2.0)
        spread = rng.uniform(0.5, 2.0)  # |w| sigma
        u = rng.standard_normal(d)
        u /= np.linalg.norm(u)
        if d <= 2 and abs(u[0]) < 0.2:  # the first weight must matter (and be nonzero)
            continue
        extra: dict[str, Any] = {}
        if d > 2:  # the curvature along its own uniform direction v, not along x1
            v = rng.standard_normal(d)
            extra["direction"] = [float(x) for x in v / np.linalg.norm(v)]
        w = spread * u / sigma
        bend = rng.uniform(-0.5, 0.5) if d >= 2 else rng.uniform(-0.15, 0.15)
        k = bend * spread / sigma**2
        if d == 1 and k != 0 and abs(w[0] / (2 * k)) < 4 * sigma:
            continue  # the 1-D parabola turns inside the inputs: two boundaries
        p2 = rng.uniform(0.15, 0.85)
        random = [
            RandomParameter(f"x{i + 1}", "normal", {"mean": 1.0, "std": sigma}) for i in range(d)
        ]

        def p_region2(c: float, w=w, k=k, random=random, p2=p2, extra=extra) -> float:
            jump = case_model(d, dict(onset="jump", weights=w, curvature=k, offset=c, **extra))
            return jump.exceedance(SMALL * 1.0, random) - p2  # y > eps h  <=>  m > 0

        span = 12 * (spread + abs(k) * sigma**2)
        c = brentq(p_region2, -span, span, xtol=1e-12)
        params = dict(onset=onset, weights=[float(v) for v in w], curvature=float(k))
        params.update(offset=float(c), height=float(height), **extra)
        model = case_model(d, params)
        lo = SMALL * height if onset == "jump" else 1e-12
        hi = height * (1 - 1e-12) if onset == "saturating" else height * (2 + span)
        levels = []
        for frac in (rng.uniform(0.5, 0.95), rng.uniform(0.05, 0.5)):

            def excess(L: float, model=model, random=random, target=frac * p2) -> float:
                return model.exceedance(L, random) - target

            levels.append(brentq(excess, lo, hi))
        return {"d": d, "sigma": sigma, "params": params, "levels": levels, "p2": p2}


def lhs(d: int, n: int, seed: int, sigma: float) -> np.ndarray:
    """A Latin hypercube of ``n`` points mapped to N(1, sigma) inputs."""
    return 1.0 + sigma * stats.norm.ppf(qmc.LatinHypercube(d=d, seed=seed).random(n))


def initial_runs(d: int, params: dict[str, Any], adaptive: bool) -> int:
    """The size of a design's initial LHS (the budget for a fixed design)."""
    if not adaptive:
        return BUDGET[d]
    if params.get("acquisition") == "exceedance" and d not in OVERRIDE:
        return adaptive_initial_size(d, BUDGET[d])  # it fits provisionally from d + 2 runs
    return INITIAL[d]


def cache_path(cache: str | None, label: str, kind: str, case, seed: int, n_mc: int) -> str:
    """The ``--cache`` file of one design of the row ``label`` (``kind``: "adaptive")."""
    tag = f"{label}|{kind}|{case['seed']}:{case['id']}|{seed}|{n_mc}"
    return f"{cache}/{hashlib.sha1(tag.encode()).hexdigest()[:16]}.npz"


def run_design(model, case, surrogate, params, seed, X_mc, adaptive, saved=None):
    """The estimates and 95% intervals of P(y > L) from one design, the design and the fit
    (``saved``: the design's (X, y) from ``--cache``, refitted, not chosen again)."""
    d, levels = case["d"], case["levels"]

    def full(X):
        return model.evaluate({f"x{i + 1}": X[:, i] for i in range(d)})["y"]

    s = uqcore.load_surrogate(surrogate, **params)
    if saved is not None:
        X, y = saved
    else:
        X = lhs(d, initial_runs(d, params, adaptive), seed, case["sigma"])
        y = full(X)
    while len(y) < BUDGET[d]:
        idx = s.suggest(X, y, X_mc, 1, levels=levels)
        X = np.vstack([X, X_mc[idx]])
        y = np.concatenate([y, full(X_mc[idx])])
    s = final_fit(s, surrogate, params, X, y)
    report = s.statistic_intervals(X, y, X_mc, levels)
    return [(e["estimate"], e["interval"]) for e in report["exceedance"]], X, y, s


def diagnose(model, case, s, X, n0, X_mc, exact) -> str:
    """One design's region-2 run counts and, for a change surface, its error with the true
    boundary and the fitted regional models ("fit only"), with the fitted boundary and the
    true branch ("boundary only"), and the misclassified probability."""
    levels = case["levels"]
    true2 = model.margin(X) > 0
    line = f"region-2 runs {int(true2[:n0].sum())}/{n0} initial, {int(true2.sum())}/{len(X)} final"
    if not hasattr(s, "region_of"):
        return line
    t2 = model.margin(X_mc) > 0
    fit2 = s.region_of(X_mc) == 2
    f1, f2 = s.models_[0].predict(X_mc), s.models_[1].predict(X_mc)
    y_mc = model.response(model.margin(X_mc))
    branch = model.response(np.maximum(model.margin(X_mc), 0.0))
    fit_only = [np.mean(np.where(t2, f2, f1) > L) for L in levels]
    bnd_only = [np.mean(np.where(fit2, branch, np.minimum(y_mc, 0.01)) > L) for L in levels]
    kind = s.boundary_info().get("kind", "?") if hasattr(s, "boundary_info") else "?"
    return (
        line
        + " | fit only "
        + " ".join(f"{abs(p - pe):.4f}" for p, pe in zip(fit_only, exact))
        + " | boundary only "
        + " ".join(f"{abs(p - pe):.4f}" for p, pe in zip(bnd_only, exact))
        + f" | misclassified {np.mean(fit2 != t2):.4f} | boundary {kind}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=8, help="cases per dimension")
    ap.add_argument("--designs", type=int, default=8)
    ap.add_argument("--mc", type=int, default=20_000)
    ap.add_argument("--seed", type=int, default=2026, help="the 1-D and 2-D cases' generator")
    ap.add_argument("--seed-4d", type=int, default=SEED_4D, help="the 4-D cases' generator")
    ap.add_argument("--per-case", action="store_true")
    ap.add_argument(
        "--per-design", action="store_true", help="each design's errors and region-2 runs"
    )
    ap.add_argument("--methods", nargs="*", default=None, help="label substrings to run")
    ap.add_argument("--only", choices=("LHS", "adaptive"), help="one kind of design")
    ap.add_argument("--dims", type=int, nargs="*", default=[1, 2], choices=(1, 2, 4))
    ap.add_argument("--initial", nargs="*", default=[], help="D=N: initial LHS size in D-D")
    ap.add_argument("--case-ids", nargs="*", default=None, help="only these cases (e.g. 4d-8)")
    ap.add_argument(
        "--cache",
        default=None,
        help="directory of final designs (X, y): each kept there, reused (refitted) if there",
    )
    add_replay_arguments(ap)
    args = ap.parse_args()
    parse_replay_arguments(args)
    OVERRIDE.update({int(k): int(v) for k, v in (a.split("=") for a in args.initial)})
    INITIAL.update(OVERRIDE)
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(args.seed)
    cases = [draw_case(rng, d) for d in (1, 2) for _ in range(args.cases)]
    for j, case in enumerate(cases):
        case.update(id=str(j), mc_seed=12345 + j, seed=args.seed)
    if 4 in args.dims:  # their own generator: the same 4-D cases whatever --cases and --seed
        rng4 = np.random.default_rng(args.seed_4d)
        for i in range(args.cases):
            cases.append(
                draw_case(rng4, 4)
                | {"id": f"4d-{i}", "mc_seed": 12345 + 400 + i, "seed": args.seed_4d}
            )
    cases = [c for c in cases if c["d"] in args.dims]
    if args.case_ids:
        cases = [c for c in cases if c["id"] in args.case_ids]
    if args.cache:
        os.makedirs(args.cache, exist_ok=True)
    print("| case | d | onset | sigma | P(region 2) | levels | exact P |")
    print("|---|---|---|---:|---:|---|---|")
    for case in cases:
        d, sigma = case["d"], case["sigma"]
        random = [
            RandomParameter(f"x{i + 1}", "normal", {"mean": 1.0, "std": sigma}) for i in range(d)
        ]
        model = case_model(d, case["params"])
        case["exact"] = [model.exceedance(L, random) for L in case["levels"]]
        print(
            f"| {case['id']} | {d} | {case['params']['onset']} | {sigma:.3f} | "
            f"{case['p2']:.3f} | {', '.join(f'{L:.3f}' for L in case['levels'])} | "
            f"{', '.join(f'{p:.3f}' for p in case['exact'])} |",
            flush=True,
        )
    print()
    header = "| d (budget) | surrogate | design | median err | p90 err | coverage | mean width |"
    print(header + (" s/design |" if not args.per_case else " case |"))
    print("|---|---|---|---:|---:|---:|---:|---:|")
    for d in args.dims:
        for label, surrogate, params in METHODS[d]:
            if args.methods and not any(m in label for m in args.methods):
                continue
            shown = refit_label(label)  # the output says it is a refit
            for adaptive in (False, True):
                if args.only and args.only != ("adaptive" if adaptive else "LHS"):
                    continue
                kind = "adaptive" if adaptive else "LHS"
                t0 = time.perf_counter()
                dim_cases = [c for c in cases if c["d"] == d]
                per: dict[str, tuple[list, list, list]] = {c["id"]: ([], [], []) for c in dim_cases}
                # every case's first design, then every case's second, ...: a run cut short
                # still has every case
                for seed in range(args.designs):
                    for case in dim_cases:
                        model = case_model(d, case["params"])
                        X_mc = 1.0 + case["sigma"] * np.random.default_rng(
                            case["mc_seed"]
                        ).standard_normal((args.mc, d))
                        t1 = time.perf_counter()
                        path = cache_path(args.cache, label, kind, case, seed, args.mc)
                        saved = None
                        if args.cache and os.path.exists(path):
                            with np.load(path) as f:
                                saved = (f["X"], f["y"])
                        check_refit(
                            saved is not None or not adaptive,
                            f"the {kind} design of {label!r}, case {case['id']}, seed {seed}",
                        )
                        results, X, y, s = run_design(
                            model, case, surrogate, params, seed, X_mc, adaptive, saved
                        )
                        if args.cache and saved is None:
                            np.savez(path, X=X, y=y)
                        e_case, c_case, w_case = per[case["id"]]
                        for p_exact, (p, (lo, hi)) in zip(case["exact"], results):
                            e_case.append(abs(p - p_exact))
                            c_case.append(lo <= p_exact <= hi)
                            w_case.append(hi - lo)
                        if args.per_design:
                            n0 = initial_runs(d, params, adaptive)
                            print(
                                f"  {shown} {kind} case {case['id']} seed {seed}: errors "
                                + " ".join(f"{e:.4f}" for e in e_case[-len(results) :])
                                + " covered "
                                + " ".join(str(bool(c)) for c in c_case[-len(results) :])
                                + " widths "
                                + " ".join(f"{w:.3f}" for w in w_case[-len(results) :])
                                + " | "
                                + diagnose(model, case, s, X, n0, X_mc, case["exact"])
                                + f" | {time.perf_counter() - t1:.0f} s",
                                flush=True,
                            )
                errors, covered, widths = [], [], []
                for case in dim_cases:
                    e_case, c_case, w_case = per[case["id"]]
                    if args.per_case:
                        print(
                            f"| {d} ({BUDGET[d]}) | {shown} | {kind} | {np.median(e_case):.4f} | "
                            f"{np.quantile(e_case, 0.9):.4f} | {np.mean(c_case):.2f} | "
                            f"{np.mean(w_case):.3f} | {case['id']} |",
                            flush=True,
                        )
                    errors += e_case
                    covered += c_case
                    widths += w_case
                n = len(dim_cases) * args.designs
                print(
                    f"| {d} ({BUDGET[d]}) | {shown} | {kind} | "
                    f"{np.median(errors):.4f} | {np.quantile(errors, 0.9):.4f} | "
                    f"{np.mean(covered):.2f} | {np.mean(widths):.3f} | "
                    f"{(time.perf_counter() - t0) / n:.1f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
