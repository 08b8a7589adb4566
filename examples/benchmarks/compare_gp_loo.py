"""How often the region-2 choice "auto" changes with the GP's closed-form leave-one-out.

Runs the adaptive designs of ``bench_adaptive_analytic.py`` (rows whose label contains
``--methods``) with ``region2_model = "auto"`` along its default path (closed-form
leave-one-out of the Gaussian process, hyperparameters of the full fit); at every call
of ``region2_choice`` (each fit, in ``suggest`` too) the choice is also made with the
hyperparameters refitted in every fold, and both are timed. Prints per row the calls,
the calls whose choice differs (and how), and the seconds per design each way spends
in the choice.

Run:  python examples/benchmarks/compare_gp_loo.py --models supercritical-onset
      --methods "region 2 auto" [--designs 20] [--mc 40000]
"""

from __future__ import annotations

import argparse
import time
import warnings
from collections import Counter

import bench_adaptive_analytic as bench
import numpy as np
from uq_surrogates import change_surface, regions, two_region

import uqcore


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--models", nargs="*", default=["supercritical-onset"])
    ap.add_argument("--methods", nargs="*", default=["region 2 auto"])
    ap.add_argument("--designs", type=int, default=20)
    ap.add_argument("--mc", type=int, default=40_000)
    ap.add_argument("--initial", nargs="*", default=[], help="D=N: initial LHS size in D-D")
    args = ap.parse_args()
    bench.INITIAL.update({int(k): int(v) for k, v in (a.split("=") for a in args.initial)})
    warnings.simplefilter("ignore")
    original = regions.region2_choice
    log: list[tuple[str, str, float, float]] = []

    def recorder(choice, degree, X, y, weights, gp_loo=None):
        t0 = time.perf_counter()
        closed = original(choice, degree, X, y, weights, "closed-form")
        t1 = time.perf_counter()
        refit = original(choice, degree, X, y, weights, "refit")
        log.append((closed, refit, t1 - t0, time.perf_counter() - t1))
        return closed

    two_region.region2_choice = change_surface.region2_choice = recorder
    print("| model | surrogate | calls | differ | how (closed<-refit) | s/design closed | refit |")
    print("|---|---|---:|---:|---|---:|---:|")
    for name in args.models:
        budget, levels, methods = bench.CASES[name]
        model_name, options = bench.VARIANTS.get(name, (name, {}))
        model = uqcore.load_model(model_name, **options)
        X_mc = 1.0 + 0.1 * np.random.default_rng(12345).standard_normal((args.mc, model.dim))
        for label, surrogate, params in methods:
            if params.get("region2_model") != "auto":
                continue
            if not any(m in label for m in args.methods):
                continue
            log.clear()
            for seed in range(args.designs):
                bench.run_design(model, surrogate, params, budget, levels, seed, X_mc, True)
            differ = [(c, r) for c, r, _, _ in log if c != r]
            how = ", ".join(f"{c}<-{r} {k}" for (c, r), k in Counter(differ).items()) or "-"
            tc = sum(t for _, _, t, _ in log) / args.designs
            tr = sum(t for _, _, _, t in log) / args.designs
            print(
                f"| {name} | {label} | {len(log)} | {len(differ)} | {how} | {tc:.2f} | {tr:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
