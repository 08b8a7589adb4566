"""Adaptive (sequential) designs against fixed LHS on the analytic bifurcation models.

For each model of ``uq_testmodels/onset.py`` (exact P(y > L) by quadrature; also
``saturating-onset``, the 1-D onset with ``onset = "saturating"``, a branch that levels
off, so that one level crosses it far from the boundary) and each of
``--designs`` random Latin hypercube designs (seeds 0, 1, ...):

- **fixed**: an LHS of the full budget, fitted once;
- **adaptive**: an LHS of 4 runs (1-D) or of the surrogate's minimum size (its
  coefficient count; the GP gets the same size as the two-region surrogates; with the
  exceedance acquisition ``adaptive_initial_size``: 4, 6 and 15 runs; ``--initial D=N``
  sets it in D-D), then a simple loop -- ``suggest`` one point among the Monte Carlo candidates, run the model
  there, repeat -- until the budget is spent (the study runner's loop comes later).

Budgets: the paper's 8 runs (1-D) and 15 runs (2-D); 40 in 4-D, the same ratio of runs to
two-quadratic coefficients as the paper's 2-D study (15 / 12 = 1.25, 4-D: 1.33 x 30). The
inputs are independent N(1, 0.1). Reported per (model, method, design): the median and
90th percentile over designs and levels of |P_surrogate - P_exact|, P_surrogate computed
on ``--mc`` Monte Carlo samples (the same samples are the candidates), and the coverage
and mean width of the surrogate's 95% interval (``statistic_intervals``) for P_exact.

Run:  python examples/benchmarks/bench_adaptive_analytic.py [--designs 20] [--mc 40000]
      [--models subcritical-onset ...] [--methods LABEL-SUBSTRING ...] [--cache DIR]
      [--only LHS|adaptive] [--gp-loo closed-form|refit] [--refit KEY=VALUE ...]

``--cache DIR`` keeps each final design (X, y) in ``DIR`` and reuses it on the next run:
valid only while ``suggest`` is unchanged (use it to remeasure ``statistic_intervals``).
``--refit KEY=VALUE ...`` (with ``--cache``) takes the row's cached final designs as they
are and does the final fit and interval with the row's parameters updated (e.g.
``region2_model=auto-index``): one row's designs refitted with another model; the rows
printed say "refit with ...", and a design not in the cache is refused (exit 2).
"""

from __future__ import annotations

import argparse
import hashlib
import time
import warnings

import numpy as np
from adaptive_rows import (
    INDEX_ROWS,
    LEVEL_SHARE,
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
from uq_surrogates import regions
from uq_surrogates.regions import adaptive_initial_size

import uqcore
from uqcore.params import RandomParameter

#: The midpoint row with the bracket (and, below, with the level share on top).
_BRACKET = {
    "boundary_estimate": "midpoint",
    "region2_model": "auto",
    "acquisition": "exceedance",
    "bracket_budget": 0.01,
}

#: The adaptive rows every 1-D onset runs after its first three.
ONSET_ROWS = [
    (
        "two-region (anchored, region 2 auto, exceedance)",
        "two-region-quadratic",
        {"region2_model": "auto", "acquisition": "exceedance"},
    ),
    ("two-region (anchored, region 2 gp)", "two-region-quadratic", {"region2_model": "gp"}),
    (
        "two-region (anchored, region 2 gp, exceedance)",
        "two-region-quadratic",
        {"region2_model": "gp", "acquisition": "exceedance"},
    ),
    (
        "two-region (midpoint, region 2 auto, exceedance)",
        "two-region-quadratic",
        {
            "boundary_estimate": "midpoint",
            "region2_model": "auto",
            "acquisition": "exceedance",
        },
    ),
    (
        "two-region (anchored, region 2 auto, exceedance, bracket 0.01)",
        "two-region-quadratic",
        {"region2_model": "auto", "acquisition": "exceedance", "bracket_budget": 0.01},
    ),
    (
        "two-region (midpoint, region 2 auto, exceedance, bracket 0.01)",
        "two-region-quadratic",
        _BRACKET,
    ),
    (
        "two-region (midpoint, region 2 auto, exceedance, bracket 0.01, level share)",
        "two-region-quadratic",
        _BRACKET | {"level_share": LEVEL_SHARE},
    ),
    (
        "two-region (anchored, region 2 gp, exceedance, level share)",
        "two-region-quadratic",
        {"region2_model": "gp", "acquisition": "exceedance", "level_share": LEVEL_SHARE},
    ),
    (
        "two-region (midpoint, region 2 auto, exceedance, bracket 0.01, level share from "
        "bisection)",
        "two-region-quadratic",
        _BRACKET | {"level_share": LEVEL_SHARE, "level_share_from": "bisection"},
    ),
    ("gp", "gp", {}),
]


#: The 4-D rows' branch boundary (``branch_boundary`` with the extrapolate estimate), and
#: the fill of a short region first, where no committee member disputes it.
_BRANCH_4D = {"boundary_estimate": "extrapolate", "branch_boundary": True, "region2_model": "auto"}
_FILL_FIRST = {"fill_below": 1.0}
_UNDISPUTED = {"fill_pool": "undisputed"}

CASES = {
    # model: (budget, levels, [(label, surrogate, params), ...])
    "subcritical-onset": (
        8,
        (0.5, 1.25),
        [
            ("two-region (anchored)", "two-region-quadratic", {}),
            (
                "two-region (anchored, region 2 auto)",
                "two-region-quadratic",
                {"region2_model": "auto"},
            ),
            ("two-region (midpoint)", "two-region-quadratic", {"boundary_estimate": "midpoint"}),
            *ONSET_ROWS,
        ],
    ),
    "supercritical-onset": (
        8,
        (0.5, 1.0),
        [
            ("two-region (anchored)", "two-region-quadratic", {}),
            (
                "two-region (anchored, region 2 auto)",
                "two-region-quadratic",
                {"region2_model": "auto"},
            ),
            (
                "two-region (extrapolate)",
                "two-region-quadratic",
                {"boundary_estimate": "extrapolate"},
            ),
            *ONSET_ROWS,
        ],
    ),
    "saturating-onset": (
        8,
        (0.5, 0.8),
        [
            ("two-region (anchored)", "two-region-quadratic", {}),
            (
                "two-region (anchored, region 2 auto)",
                "two-region-quadratic",
                {"region2_model": "auto"},
            ),
            (
                "two-region (extrapolate)",
                "two-region-quadratic",
                {"boundary_estimate": "extrapolate"},
            ),
            *ONSET_ROWS,
        ],
    ),
    "curved-boundary": (
        15,
        (0.5, 1.25),
        [
            ("two-region (anchored)", "two-region-quadratic", {}),
            (
                "two-region (anchored, region 2 auto)",
                "two-region-quadratic",
                {"region2_model": "auto"},
            ),
            ("two-region (midpoint)", "two-region-quadratic", {"boundary_estimate": "midpoint"}),
            (
                "change-surface classifier (midpoint)",
                "change-surface",
                {"boundary": "classifier", "boundary_estimate": "midpoint"},
            ),
            (
                "change-surface classifier (midpoint, region 2 auto)",
                "change-surface",
                {
                    "boundary": "classifier",
                    "boundary_estimate": "midpoint",
                    "region2_model": "auto",
                },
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
                "change-surface classifier (midpoint, region 2 auto, exceedance, bracket 0.01)",
                "change-surface",
                {
                    "boundary": "classifier",
                    "boundary_estimate": "midpoint",
                    "region2_model": "auto",
                    "acquisition": "exceedance",
                    "bracket_budget": 0.01,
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
    ),
    "boundary-4d": (
        40,
        (0.5, 1.0),
        [
            ("change-surface (anchored)", "change-surface", {}),
            ("change-surface (midpoint)", "change-surface", {"boundary_estimate": "midpoint"}),
            (
                "change-surface (midpoint, region 2 auto)",
                "change-surface",
                {"boundary_estimate": "midpoint", "region2_model": "auto"},
            ),
            (
                "change-surface (midpoint, region 2 auto, exceedance)",
                "change-surface",
                {
                    "boundary_estimate": "midpoint",
                    "region2_model": "auto",
                    "acquisition": "exceedance",
                },
            ),
            (
                "change-surface (midpoint, region 2 gp, exceedance)",
                "change-surface",
                {
                    "boundary_estimate": "midpoint",
                    "region2_model": "gp",
                    "acquisition": "exceedance",
                },
            ),
            (
                "change-surface (extrapolate, region 2 auto)",
                "change-surface",
                {"boundary_estimate": "extrapolate", "region2_model": "auto"},
            ),
            (
                "change-surface (extrapolate, region 2 auto, exceedance)",
                "change-surface",
                {
                    "boundary_estimate": "extrapolate",
                    "region2_model": "auto",
                    "acquisition": "exceedance",
                },
            ),
            (
                "change-surface (extrapolate, branch, region 2 auto)",
                "change-surface",
                dict(_BRANCH_4D),
            ),
            (
                "change-surface (extrapolate, branch, region 2 auto, fill first)",
                "change-surface",
                _BRANCH_4D | _FILL_FIRST,
            ),
            (
                "change-surface (extrapolate, branch, region 2 auto, fill first, undisputed)",
                "change-surface",
                _BRANCH_4D | _FILL_FIRST | _UNDISPUTED,
            ),
            (
                "change-surface (extrapolate, branch, region 2 auto, branch level)",
                "change-surface",
                _BRANCH_4D | {"branch_level": True},
            ),
            (
                "change-surface (extrapolate, branch, region 2 auto, branch level, level share)",
                "change-surface",
                _BRANCH_4D | {"branch_level": True, "level_share": LEVEL_SHARE},
            ),
            (
                "change-surface (extrapolate, branch, region 2 auto, branch level, level share "
                "from bisection)",
                "change-surface",
                _BRANCH_4D
                | {
                    "branch_level": True,
                    "level_share": LEVEL_SHARE,
                    "level_share_from": "bisection",
                },
            ),
            (
                "change-surface (extrapolate, branch, region 2 auto-index, branch level)",
                "change-surface",
                _BRANCH_4D | {"branch_level": True, "region2_model": "auto-index"},
            ),
            (
                "change-surface (extrapolate, branch, region 2 auto, fill first, undisputed, "
                "branch level)",
                "change-surface",
                _BRANCH_4D | _FILL_FIRST | _UNDISPUTED | {"branch_level": True},
            ),
            (
                "change-surface (extrapolate, branch, region 2 auto, exceedance)",
                "change-surface",
                {
                    "boundary_estimate": "extrapolate",
                    "branch_boundary": True,
                    "region2_model": "auto",
                    "acquisition": "exceedance",
                },
            ),
            ("gp", "gp", {}),
        ],
    ),
}
# cases that are a registered model with options: name -> (model, options)
VARIANTS = {"saturating-onset": ("supercritical-onset", {"onset": "saturating"})}
MEAN, STD = 1.0, 0.1
INITIAL: dict[int, int] = {}  # --initial D=N: the adaptive designs' initial LHS size in D-D
PER_DESIGN = False  # --per-design: each design's region-2 run count and errors


def lhs(d: int, n: int, seed: int) -> np.ndarray:
    """A Latin hypercube of ``n`` points mapped to N(MEAN, STD) inputs."""
    return MEAN + STD * stats.norm.ppf(qmc.LatinHypercube(d=d, seed=seed).random(n))


def initial_size(d: int, budget: int, params: dict) -> int:
    """The initial LHS of an adaptive design: 4 (1-D) or two quadratics' coefficients (the
    boundary acquisition cannot fit from fewer); with the exceedance acquisition, which
    fits provisionally from d + 2 runs, ``adaptive_initial_size`` (1-D: 4, 2-D: 6, 4-D: 15)."""
    if params.get("acquisition") == "exceedance":
        return adaptive_initial_size(d, budget)
    return 4 if d == 1 else (d + 1) * (d + 2)


def run_design(model, surrogate, params, budget, levels, seed, X_mc, adaptive, cache=None):
    """Fit on one design (fixed or sequential); the errors and intervals of P(y > L)."""
    d = model.dim

    def full(X):
        return model.evaluate({f"x{i + 1}": X[:, i] for i in range(d)})["y"]

    s = uqcore.load_surrogate(surrogate, **params)
    key = repr(
        (
            model.name,
            getattr(model, "onset", ""),
            surrogate,
            sorted(params.items()),
            budget,
            tuple(levels),
            seed,
            len(X_mc),
            adaptive,
        )
    )
    path = None
    if cache is not None and adaptive:
        path = f"{cache}/{hashlib.sha1(key.encode()).hexdigest()[:16]}.npz"
        try:
            saved = np.load(path)
            X, y = saved["X"], saved["y"]
            adaptive = None  # the design is known
        except OSError:
            pass
    check_refit(adaptive is not True, f"the adaptive design of {model.name}, seed {seed}")
    if adaptive is None:
        pass
    elif adaptive:
        n0 = INITIAL.get(d, initial_size(d, budget, params))
        X = lhs(d, n0, seed)
        y = full(X)
        while len(y) < budget:
            idx = s.suggest(X, y, X_mc, 1, levels=levels)
            X = np.vstack([X, X_mc[idx]])
            y = np.concatenate([y, full(X_mc[idx])])
        if path is not None:
            np.savez(path, X=X, y=y)
    else:
        X = lhs(d, budget, seed)
        y = full(X)
    s = final_fit(s, surrogate, params, X, y)
    intervals = s.statistic_intervals(X, y, X_mc, levels)
    if PER_DESIGN:
        n2 = int((y > s.threshold_).sum()) if hasattr(s, "threshold_") else -1
        print(f"  seed {seed}: {len(y)} runs, region 2: {n2}", end="", flush=True)
    return X, [(e["estimate"], e["interval"]) for e in intervals["exceedance"]]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--designs", type=int, default=20)
    ap.add_argument("--mc", type=int, default=40_000)
    ap.add_argument("--models", nargs="*", default=list(CASES))
    ap.add_argument("--methods", nargs="*", default=None, help="label substrings to run")
    ap.add_argument("--cache", default=None, help="directory of saved adaptive designs")
    ap.add_argument("--only", choices=("LHS", "adaptive"), help="one kind of design")
    ap.add_argument("--initial", nargs="*", default=[], help="D=N: initial LHS size in D-D")
    ap.add_argument(
        "--gp-loo",
        choices=regions.GP_LOO,
        default="closed-form",
        help='region2_loo of the rows with region2_model = "auto"',
    )
    ap.add_argument(
        "--per-design", action="store_true", help="each design's region-2 runs and errors"
    )
    add_replay_arguments(ap)
    args = ap.parse_args()
    parse_replay_arguments(args)
    global PER_DESIGN
    PER_DESIGN = args.per_design
    INITIAL.update({int(k): int(v) for k, v in (a.split("=") for a in args.initial)})
    if args.cache:
        import os

        os.makedirs(args.cache, exist_ok=True)
    warnings.simplefilter("ignore")
    print(
        "| model (budget) | surrogate | design | median err | p90 err | coverage | "
        "mean width | s/design |"
    )
    print("|---|---|---|---:|---:|---:|---:|---:|")
    for name in args.models:
        budget, levels, methods = CASES[name]
        model_name, options = VARIANTS.get(name, (name, {}))
        model = uqcore.load_model(model_name, **options)
        random = [
            RandomParameter(n, "normal", {"mean": MEAN, "std": STD}) for n in model.input_names()
        ]
        exact = [model.exceedance(L, random) for L in levels]
        X_mc = MEAN + STD * np.random.default_rng(12345).standard_normal((args.mc, model.dim))
        for label, surrogate, params in methods:
            if args.methods and not any(m in label for m in args.methods):
                continue
            if params.get("region2_model") == "auto" and args.gp_loo != "closed-form":
                params = {**params, "region2_loo": args.gp_loo}
            for adaptive in (False, True):
                if args.only and args.only != ("adaptive" if adaptive else "LHS"):
                    continue
                if not adaptive and "exceedance" in label:
                    continue  # the acquisition does not touch a fixed design
                errors, covered, widths = [], [], []
                t0 = time.perf_counter()
                for seed in range(args.designs):
                    _, results = run_design(
                        model, surrogate, params, budget, levels, seed, X_mc, adaptive, args.cache
                    )
                    for p_exact, (p, (lo, hi)) in zip(exact, results):
                        errors.append(abs(p - p_exact))
                        covered.append(lo <= p_exact <= hi)
                        widths.append(hi - lo)
                    if PER_DESIGN:
                        n_l = len(levels)
                        print(
                            ", errors "
                            + ", ".join(f"{e:.4f}" for e in errors[-n_l:])
                            + ", covered "
                            + ", ".join(str(bool(c)) for c in covered[-n_l:])
                            + ", widths "
                            + ", ".join(f"{w:.3f}" for w in widths[-n_l:]),
                            flush=True,
                        )
                dt = (time.perf_counter() - t0) / args.designs
                print(
                    f"| {name} ({budget}) | {refit_label(label)} | {'adaptive' if adaptive else 'LHS'} | "
                    f"{np.median(errors):.4f} | {np.quantile(errors, 0.9):.4f} | "
                    f"{np.mean(covered):.2f} | {np.mean(widths):.3f} | {dt:.1f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
