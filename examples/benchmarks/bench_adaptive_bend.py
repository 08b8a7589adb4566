"""Adaptive two-region designs on the bending-branch family (``uq_testmodels/bend.py``).

Random cases (``--cases`` per dimension, 1-D and 2-D, from ``--seed``, default 11: the
development seed, not the held-out 2026) whose region-2 branch levels off and climbs
again between the runs, one level crossing the bend, one nearer the boundary. Exact
``P(y > L)`` by the model's quadrature. Designs as in ``bench_adaptive_analytic.py``: an
LHS of the paper's budget (8 runs in 1-D, 15 in 2-D), or an LHS of 4 / 12 runs (with the
exceedance acquisition 4 / 6, ``adaptive_initial_size``; ``--initial D=N``) and then
``suggest`` one run at a time; ``--designs`` LHS seeds per case, two levels each. One row
per (d, surrogate, design): median and 90th percentile of ``|P_surrogate - P_exact|``,
coverage and mean width of the 95% interval of ``statistic_intervals``.

Run:  python examples/benchmarks/bench_adaptive_bend.py [--cases 4] [--designs 20]
      [--mc 20000] [--seed 11] [--methods LABEL-SUBSTRING ...] [--only LHS|adaptive]
      [--per-case] [--per-design] [--cache DIR] [--refit KEY=VALUE ...]

``--cache DIR`` keeps each final adaptive design (X, y) in ``DIR`` and reuses it on the
next run: valid only while ``suggest`` is unchanged (use it to take designs apart).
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
from scipy import stats
from scipy.stats import qmc
from uq_surrogates.regions import adaptive_initial_size
from uq_testmodels.bend import case_model, draw_case, normal_inputs

import uqcore

AUTO = {"region2_model": "auto"}
CLASSIFIER = {"boundary": "classifier", "boundary_estimate": "midpoint", "region2_model": "auto"}
EXCEEDANCE = {"acquisition": "exceedance"}
GP2 = {"region2_model": "gp"}
BRACKET = {"bracket_budget": 0.01}
MIDPOINT = {"boundary_estimate": "midpoint"}
METHODS = {
    # d: [(label, surrogate, params)]
    1: [
        ("two-region (anchored, region 2 auto)", "two-region-quadratic", AUTO),
        (
            "two-region (anchored, region 2 auto, exceedance)",
            "two-region-quadratic",
            AUTO | EXCEEDANCE,
        ),
        ("two-region (anchored, region 2 gp)", "two-region-quadratic", GP2),
        (
            "two-region (anchored, region 2 gp, exceedance)",
            "two-region-quadratic",
            GP2 | EXCEEDANCE,
        ),
        (
            "two-region (midpoint, region 2 auto, exceedance)",
            "two-region-quadratic",
            AUTO | EXCEEDANCE | MIDPOINT,
        ),
        (
            "two-region (anchored, region 2 auto, exceedance, bracket 0.01)",
            "two-region-quadratic",
            AUTO | EXCEEDANCE | BRACKET,
        ),
        (
            "two-region (midpoint, region 2 auto, exceedance, bracket 0.01)",
            "two-region-quadratic",
            AUTO | EXCEEDANCE | BRACKET | MIDPOINT,
        ),
        (
            "two-region (anchored, region 2 gp, exceedance, bracket 0.01)",
            "two-region-quadratic",
            GP2 | EXCEEDANCE | BRACKET,
        ),
        ("gp", "gp", {}),
    ],
    2: [
        ("change-surface (anchored, region 2 auto)", "change-surface", AUTO),
        (
            "change-surface (anchored, region 2 auto, exceedance)",
            "change-surface",
            AUTO | EXCEEDANCE,
        ),
        ("change-surface classifier (midpoint, region 2 auto)", "change-surface", CLASSIFIER),
        (
            "change-surface classifier (midpoint, region 2 auto, exceedance)",
            "change-surface",
            CLASSIFIER | EXCEEDANCE,
        ),
        (
            "change-surface classifier (midpoint, region 2 gp)",
            "change-surface",
            CLASSIFIER | GP2,
        ),
        (
            "change-surface classifier (midpoint, region 2 gp, exceedance)",
            "change-surface",
            CLASSIFIER | GP2 | EXCEEDANCE,
        ),
        *VERSION_SPACE_ROWS,
        *INDEX_ROWS,
        *LEVEL_SHARE_ROWS,
        ("gp", "gp", {}),
    ],
}
BUDGET = {1: 8, 2: 15}
INITIAL = {1: 4, 2: 12}  # the exceedance acquisition: adaptive_initial_size (4, 6)
OVERRIDE: dict[int, int] = {}  # --initial D=N
PER_DESIGN = False  # --per-design
CACHE: str | None = None  # --cache DIR


def lhs(d: int, n: int, seed: int, sigma: float) -> np.ndarray:
    """A Latin hypercube of ``n`` points mapped to N(1, sigma) inputs."""
    return 1.0 + sigma * stats.norm.ppf(qmc.LatinHypercube(d=d, seed=seed).random(n))


def cache_path(cache: str, case, surrogate, params, seed, n_mc, n0) -> str:
    """The ``--cache`` file of one adaptive design (``n_mc`` candidates, ``n0`` initial)."""
    d = case["d"]
    key = repr((sorted(case["params"].items()), case["sigma"], case["levels"], surrogate))
    key += repr((sorted(params.items()), seed, n_mc, n0, BUDGET[d]))
    return os.path.join(cache, hashlib.sha1(key.encode()).hexdigest()[:16] + ".npz")


def run_design(model, case, surrogate, params, seed, X_mc, adaptive, exact=None):
    """The estimates and 95% intervals of P(y > L) from one design (with ``--per-design``
    and the ``exact`` P, also the signed errors of the fitted regional models with the
    true boundary, "fit only", and of the fitted boundary with the true branch,
    "boundary only", the misclassified probability and the region-2 model)."""
    d, levels = case["d"], case["levels"]

    def full(X):
        return model.evaluate({f"x{i + 1}": X[:, i] for i in range(d)})["y"]

    s = uqcore.load_surrogate(surrogate, **params)
    n0 = INITIAL[d]
    if params.get("acquisition") == "exceedance" and d not in OVERRIDE:
        n0 = adaptive_initial_size(d, BUDGET[d])  # it fits provisionally from d + 2 runs
    path = None
    if CACHE is not None and adaptive:
        path = cache_path(CACHE, case, surrogate, params, seed, len(X_mc), n0)
    cached = path is not None and os.path.exists(path)
    check_refit(
        cached or not adaptive,
        f"the adaptive design of {surrogate} {params}, seed {seed}, sigma {case['sigma']:.3f}",
    )
    if cached:
        saved = np.load(path)
        X, y = saved["X"], saved["y"]
    else:
        X = lhs(d, n0 if adaptive else BUDGET[d], seed, case["sigma"])
        y = full(X)
        while len(y) < BUDGET[d]:
            idx = s.suggest(X, y, X_mc, 1, levels=levels)
            X = np.vstack([X, X_mc[idx]])
            y = np.concatenate([y, full(X_mc[idx])])
        if path is not None:
            np.savez(path, X=X, y=y)
    s = final_fit(s, surrogate, params, X, y)
    report = s.statistic_intervals(X, y, X_mc, levels)
    if PER_DESIGN:
        n2 = int((y > s.threshold_).sum()) if hasattr(s, "threshold_") else -1
        print(f"    seed {seed}: region 2: {n2} of {len(y)}", end="", flush=True)
        if exact is not None and hasattr(s, "models_"):
            true2 = model.margin(X_mc) > 0
            fit2 = s.region_of(X_mc) == 2
            f1, f2 = s.models_[0].predict(X_mc), s.models_[1].predict(X_mc)
            branch = model.response(np.maximum(model.margin(X_mc), 0.0))
            fit_only = [np.mean(np.where(true2, f2, f1) > L) - p for L, p in zip(levels, exact)]
            bnd_only = [np.mean(np.where(fit2, branch, 0.0) > L) - p for L, p in zip(levels, exact)]
            print(
                " (fit only "
                + ", ".join(f"{e:+.4f}" for e in fit_only)
                + "; boundary only "
                + ", ".join(f"{e:+.4f}" for e in bnd_only)
                + f"; misclassified {np.mean(fit2 != true2):.4f}; boundary "
                + f"{s.boundary_info()['kind']}, region 2 {type(s.models_[1]).__name__})",
                end="",
            )
    return [(e["estimate"], e["interval"]) for e in report["exceedance"]]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", type=int, default=4, help="cases per dimension")
    ap.add_argument("--designs", type=int, default=20)
    ap.add_argument("--mc", type=int, default=20_000)
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--dims", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--methods", nargs="*", default=None, help="label substrings to run")
    ap.add_argument("--exclude", nargs="*", default=None, help="label substrings to skip")
    ap.add_argument("--only", choices=("LHS", "adaptive"), help="one kind of design")
    ap.add_argument("--per-case", action="store_true")
    ap.add_argument(
        "--per-design", action="store_true", help="each design's region-2 runs and intervals"
    )
    ap.add_argument("--initial", nargs="*", default=[], help="D=N: initial LHS size in D-D")
    ap.add_argument("--cache", default=None, help="directory of saved adaptive designs")
    add_replay_arguments(ap)
    args = ap.parse_args()
    parse_replay_arguments(args)
    global PER_DESIGN, CACHE
    PER_DESIGN = args.per_design
    if args.cache:
        os.makedirs(args.cache, exist_ok=True)
        CACHE = args.cache
    OVERRIDE.update({int(k): int(v) for k, v in (a.split("=") for a in args.initial)})
    INITIAL.update(OVERRIDE)
    warnings.simplefilter("ignore")
    rng = np.random.default_rng(args.seed)
    cases = [draw_case(rng, d) for d in (1, 2) for _ in range(args.cases)]
    print("| case | d | sigma | P(region 2) | bend m_b, s, b | levels | exact P |")
    print("|---|---|---:|---:|---|---|---|")
    exact_all = []
    for j, case in enumerate(cases):
        d, p = case["d"], case["params"]
        model = case_model(d, p)
        exact = [model.exceedance(L, normal_inputs(d, case["sigma"])) for L in case["levels"]]
        exact_all.append(exact)
        print(
            f"| {j} | {d} | {case['sigma']:.3f} | {case['p2']:.3f} | "
            f"{p['bend_at']:.2f}, {p['bend_width']:.2f}, {p['bend_height']:.2f} | "
            f"{', '.join(f'{L:.3f}' for L in case['levels'])} | "
            f"{', '.join(f'{q:.3f}' for q in exact)} |",
            flush=True,
        )
    print()
    print(
        "| d (budget) | surrogate | design | median err | p90 err | coverage | mean width | s/design |"
    )
    print("|---|---|---|---:|---:|---:|---:|---:|")
    for d in args.dims:
        for label, surrogate, params in METHODS[d]:
            if args.methods and not any(m in label for m in args.methods):
                continue
            if args.exclude and any(m in label for m in args.exclude):
                continue
            shown = refit_label(label)  # the output says it is a refit
            for adaptive in (False, True):
                kind = "adaptive" if adaptive else "LHS"
                if args.only and args.only != kind:
                    continue
                if not adaptive and "exceedance" in label:
                    continue  # the acquisition does not touch a fixed design
                errors, covered, widths = [], [], []
                t0 = time.perf_counter()
                for j, case in enumerate(cases):
                    if case["d"] != d:
                        continue
                    model = case_model(d, case["params"])
                    rng_mc = np.random.default_rng(12345 + j)
                    X_mc = 1.0 + case["sigma"] * rng_mc.standard_normal((args.mc, d))
                    e_case, c_case, w_case = [], [], []
                    for seed in range(args.designs):
                        results = run_design(
                            model, case, surrogate, params, seed, X_mc, adaptive, exact_all[j]
                        )
                        for p_exact, (p, (lo, hi)) in zip(exact_all[j], results):
                            e_case.append(abs(p - p_exact))
                            c_case.append(lo <= p_exact <= hi)
                            w_case.append(hi - lo)
                            if PER_DESIGN:
                                print(
                                    f"; P {p_exact:.3f}: err {abs(p - p_exact):.4f}, "
                                    f"[{lo:.3f}, {hi:.3f}] {'in' if lo <= p_exact <= hi else 'OUT'}",
                                    end="",
                                )
                        if PER_DESIGN:
                            print(flush=True)
                    if args.per_case:
                        print(
                            f"|   case {j} | {shown} | {kind} | {np.median(e_case):.4f} | "
                            f"{np.quantile(e_case, 0.9):.4f} | {np.mean(c_case):.2f} | "
                            f"{np.mean(w_case):.3f} | |",
                            flush=True,
                        )
                    errors += e_case
                    covered += c_case
                    widths += w_case
                n = sum(c["d"] == d for c in cases) * args.designs
                print(
                    f"| {d} ({BUDGET[d]}) | {shown} | {kind} | {np.median(errors):.4f} | "
                    f"{np.quantile(errors, 0.9):.4f} | {np.mean(covered):.2f} | "
                    f"{np.mean(widths):.3f} | {(time.perf_counter() - t0) / n:.1f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
