"""Per-design diagnosis of the adaptive two-region designs of ``bench_adaptive_analytic.py``.

For each LHS seed of one (model, method) row: the errors per level; in 1-D the final
bracket (highest region-1 and lowest region-2 run) and its probability, the region run
counts and the suggested runs; in 2-D the errors with the true boundary and the fitted
regional models ("fit only"), with the fitted boundary and the true branch ("boundary
only"), the misclassified probability and the region-2 runs of the initial and final
designs.

Run:  python examples/benchmarks/diagnose_adaptive_designs.py MODEL "METHOD LABEL"
      [--designs 20] [--mc 40000] [--cache DIR]
"""

from __future__ import annotations

import argparse
import warnings

import bench_adaptive_analytic as bench
import numpy as np
from scipy import stats

import uqcore
from uqcore.params import RandomParameter


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("model", choices=["subcritical-onset", "curved-boundary", "boundary-4d"])
    ap.add_argument("method", help="a label of bench_adaptive_analytic.CASES[model]")
    ap.add_argument("--designs", type=int, default=20)
    ap.add_argument("--mc", type=int, default=40_000)
    ap.add_argument("--cache", default=None, help="directory of saved adaptive designs")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    budget, levels, methods = bench.CASES[args.model]
    surrogate, params = next((s, p) for label, s, p in methods if label == args.method)
    model = uqcore.load_model(args.model)
    d = model.dim
    random = [RandomParameter(n, "normal", {"mean": 1.0, "std": 0.1}) for n in model.input_names()]
    exact = [model.exceedance(L, random) for L in levels]
    X_mc = 1.0 + 0.1 * np.random.default_rng(12345).standard_normal((args.mc, d))
    true2 = model.margin(X_mc) > 0
    n0 = bench.initial_size(d, budget, params)  # the initial LHS of run_design
    errors = []
    for seed in range(args.designs):
        X, res = bench.run_design(
            model, surrogate, params, budget, levels, seed, X_mc, True, args.cache
        )
        y = model.evaluate({f"x{i + 1}": X[:, i] for i in range(d)})["y"]
        s = uqcore.load_surrogate(surrogate, **params).fit(X, y)
        err = [abs(p - pe) for pe, (p, _) in zip(exact, res)]
        errors += err
        line = f"seed {seed:2d} err {' '.join(f'{e:.4f}' for e in err)}"
        if d == 1:
            x, r2 = X[:, 0], y > s.threshold_
            lo, hi = x[~r2].max(), x[r2].min()
            mass = stats.norm.cdf(hi, 1.0, 0.1) - stats.norm.cdf(lo, 1.0, 0.1)
            line += (
                f" | bracket [{lo:.4f}, {hi:.4f}] mass {mass:.4f} | runs {int((~r2).sum())}"
                f"/{int(r2.sum())} | suggested {np.round(x[n0:], 4)}"
            )
        else:
            fit2 = s.region_of(X_mc) == 2
            f1, f2 = s.models_[0].predict(X_mc), s.models_[1].predict(X_mc)
            y_mc = model.evaluate({f"x{i + 1}": X_mc[:, i] for i in range(d)})["y"]
            branch = model.response(np.maximum(model.margin(X_mc), 0.0))
            fit_only = [np.mean(np.where(true2, f2, f1) > L) for L in levels]
            bnd_only = [np.mean(np.where(fit2, branch, np.minimum(y_mc, 0.01)) > L) for L in levels]
            line += (
                " | fit only "
                + " ".join(f"{abs(p - pe):.4f}" for p, pe in zip(fit_only, exact))
                + " | boundary only "
                + " ".join(f"{abs(p - pe):.4f}" for p, pe in zip(bnd_only, exact))
                + f" | misclassified {np.mean(fit2 != true2):.4f}"
                f" | region-2 runs {int((model.margin(X[:n0]) > 0).sum())}/{n0} initial,"
                f" {int((model.margin(X) > 0).sum())}/{len(X)} final"
            )
        print(line, flush=True)
    print(f"median {np.median(errors):.4f} p90 {np.quantile(errors, 0.9):.4f}")


if __name__ == "__main__":
    main()
