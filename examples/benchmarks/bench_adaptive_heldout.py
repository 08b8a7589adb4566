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

The exact ``P(y > L)`` comes from the model's quadrature (``OnsetModel.exceedance``).
Budgets are the paper's (8 runs in 1-D, 15 in 2-D); the designs are those of
``bench_adaptive_analytic.py`` (an LHS of the budget, or an LHS of 4 / 12 runs, with the
exceedance acquisition 4 / 6, and then ``suggest`` one run at a time), ``--designs`` random LHS seeds per case. Reported: one
row per (d, surrogate, design) over all cases, designs and levels (median and 90th
percentile of ``|P_surrogate - P_exact|``, coverage and mean width of the 95% interval),
and with ``--per-case`` one row per case.

Run:  python examples/benchmarks/bench_adaptive_heldout.py [--cases 8] [--designs 8]
      [--mc 20000] [--seed 2026] [--per-case] [--methods LABEL-SUBSTRING ...]
      [--only LHS|adaptive]
"""

from __future__ import annotations

import argparse
import time
import warnings
from typing import Any

import numpy as np
from adaptive_rows import VERSION_SPACE_ROWS
from scipy import stats
from scipy.optimize import brentq
from scipy.stats import qmc
from uq_surrogates.regions import adaptive_initial_size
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
        ("gp", "gp", {}),
    ],
}
BUDGET = {1: 8, 2: 15}
INITIAL = {1: 4, 2: 12}  # the exceedance acquisition: adaptive_initial_size (4, 6)
OVERRIDE: dict[int, int] = {}  # --initial D=N


def case_model(d: int, params: dict[str, Any]) -> OnsetModel:
    """An :class:`OnsetModel` with ``d`` inputs and the drawn parameters."""
    cls = type(f"HeldOut{d}D", (OnsetModel,), {"name": f"heldout-{d}d", "dim": d, "_defaults": {}})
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
        if abs(u[0]) < 0.2:  # the first weight must matter (and be nonzero)
            continue
        w = spread * u / sigma
        bend = rng.uniform(-0.5, 0.5) if d == 2 else rng.uniform(-0.15, 0.15)
        k = bend * spread / sigma**2
        if d == 1 and k != 0 and abs(w[0] / (2 * k)) < 4 * sigma:
            continue  # the 1-D parabola turns inside the inputs: two boundaries
        p2 = rng.uniform(0.15, 0.85)
        random = [
            RandomParameter(f"x{i + 1}", "normal", {"mean": 1.0, "std": sigma}) for i in range(d)
        ]

        def p_region2(c: float, w=w, k=k, random=random, p2=p2) -> float:
            jump = case_model(d, dict(onset="jump", weights=w, curvature=k, offset=c))
            return jump.exceedance(SMALL * 1.0, random) - p2  # y > eps h  <=>  m > 0

        span = 12 * (spread + abs(k) * sigma**2)
        c = brentq(p_region2, -span, span, xtol=1e-12)
        params = dict(onset=onset, weights=[float(v) for v in w], curvature=float(k))
        params.update(offset=float(c), height=float(height))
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


def run_design(model, case, surrogate, params, seed, X_mc, adaptive):
    """The estimates and 95% intervals of P(y > L) from one design."""
    d, levels = case["d"], case["levels"]

    def full(X):
        return model.evaluate({f"x{i + 1}": X[:, i] for i in range(d)})["y"]

    s = uqcore.load_surrogate(surrogate, **params)
    n0 = INITIAL[d]
    if params.get("acquisition") == "exceedance" and d not in OVERRIDE:
        n0 = adaptive_initial_size(d, BUDGET[d])  # it fits provisionally from d + 2 runs
    X = lhs(d, n0 if adaptive else BUDGET[d], seed, case["sigma"])
    y = full(X)
    while len(y) < BUDGET[d]:
        idx = s.suggest(X, y, X_mc, 1, levels=levels)
        X = np.vstack([X, X_mc[idx]])
        y = np.concatenate([y, full(X_mc[idx])])
    s.fit(X, y)
    report = s.statistic_intervals(X, y, X_mc, levels)
    return [(e["estimate"], e["interval"]) for e in report["exceedance"]]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=8, help="cases per dimension")
    ap.add_argument("--designs", type=int, default=8)
    ap.add_argument("--mc", type=int, default=20_000)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--per-case", action="store_true")
    ap.add_argument("--methods", nargs="*", default=None, help="label substrings to run")
    ap.add_argument("--only", choices=("LHS", "adaptive"), help="one kind of design")
    ap.add_argument("--dims", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--initial", nargs="*", default=[], help="D=N: initial LHS size in D-D")
    args = ap.parse_args()
    OVERRIDE.update({int(k): int(v) for k, v in (a.split("=") for a in args.initial)})
    INITIAL.update(OVERRIDE)
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(args.seed)
    cases = [draw_case(rng, d) for d in (1, 2) for _ in range(args.cases)]
    print("| case | d | onset | sigma | P(region 2) | levels | exact P |")
    print("|---|---|---|---:|---:|---|---|")
    exact_all = []
    for j, case in enumerate(cases):
        d, sigma = case["d"], case["sigma"]
        random = [
            RandomParameter(f"x{i + 1}", "normal", {"mean": 1.0, "std": sigma}) for i in range(d)
        ]
        model = case_model(d, case["params"])
        exact = [model.exceedance(L, random) for L in case["levels"]]
        exact_all.append(exact)
        print(
            f"| {j} | {d} | {case['params']['onset']} | {sigma:.3f} | {case['p2']:.3f} | "
            f"{', '.join(f'{L:.3f}' for L in case['levels'])} | "
            f"{', '.join(f'{p:.3f}' for p in exact)} |",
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
            for adaptive in (False, True):
                if args.only and args.only != ("adaptive" if adaptive else "LHS"):
                    continue
                errors, covered, widths = [], [], []
                t0 = time.perf_counter()
                for j, case in enumerate(cases):
                    if case["d"] != d:
                        continue
                    model = case_model(d, case["params"])
                    X_mc = 1.0 + case["sigma"] * np.random.default_rng(12345 + j).standard_normal(
                        (args.mc, d)
                    )
                    e_case, c_case, w_case = [], [], []
                    for seed in range(args.designs):
                        results = run_design(model, case, surrogate, params, seed, X_mc, adaptive)
                        for p_exact, (p, (lo, hi)) in zip(exact_all[j], results):
                            e_case.append(abs(p - p_exact))
                            c_case.append(lo <= p_exact <= hi)
                            w_case.append(hi - lo)
                    if args.per_case:
                        print(
                            f"| {d} ({BUDGET[d]}) | {label} | "
                            f"{'adaptive' if adaptive else 'LHS'} | {np.median(e_case):.4f} | "
                            f"{np.quantile(e_case, 0.9):.4f} | {np.mean(c_case):.2f} | "
                            f"{np.mean(w_case):.3f} | {j} |",
                            flush=True,
                        )
                    errors += e_case
                    covered += c_case
                    widths += w_case
                n = sum(c["d"] == d for c in cases) * args.designs
                print(
                    f"| {d} ({BUDGET[d]}) | {label} | {'adaptive' if adaptive else 'LHS'} | "
                    f"{np.median(errors):.4f} | {np.quantile(errors, 0.9):.4f} | "
                    f"{np.mean(covered):.2f} | {np.mean(widths):.3f} | "
                    f"{(time.perf_counter() - t0) / n:.1f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
