"""Per-design diagnosis of the adaptive two-region designs of ``bench_adaptive_analytic.py``.

For each LHS seed of one (model, method) row: the errors per level; in 1-D the final
bracket (highest region-1 and lowest region-2 run) and its probability, the region run
counts and the suggested runs; in 2-D the errors with the true boundary and the fitted
regional models ("fit only"), with the fitted boundary and the true branch ("boundary
only"), the misclassified probability and the region-2 runs of the initial and final
designs. With ``--replay`` (n-D) each suggestion is replayed on the design's first runs
(``suggest`` is deterministic) and named by the rule that placed it: ``F`` a run placed
while a region was short (with ``fill_below = 1``: a fill), ``B`` the boundary's
bisection, ``L`` the rest (the exceedance acquisition's regional part, the level
crossings), with the run's true region and margin.

Run:  python examples/benchmarks/diagnose_adaptive_designs.py MODEL "METHOD LABEL"
      [--designs 20] [--seeds 3 13 ...] [--mc 40000] [--cache DIR] [--replay]
"""

from __future__ import annotations

import argparse
import warnings
from math import comb

import bench_adaptive_analytic as bench
import numpy as np
from scipy import stats
from uq_surrogates.regions import TwoRegionSurrogate

import uqcore
from uqcore.params import RandomParameter


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("model", choices=["subcritical-onset", "curved-boundary", "boundary-4d"])
    ap.add_argument("method", help="a label of bench_adaptive_analytic.CASES[model]")
    ap.add_argument("--designs", type=int, default=20)
    ap.add_argument("--mc", type=int, default=40_000)
    ap.add_argument("--cache", default=None, help="directory of saved adaptive designs")
    ap.add_argument("--seeds", type=int, nargs="*", default=None, help="only these seeds")
    ap.add_argument("--replay", action="store_true", help="the rule behind each suggestion")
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
    for seed in range(args.designs) if args.seeds is None else args.seeds:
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
        if args.replay and d > 1:
            print(
                "   suggested:", " ".join(replay(model, surrogate, params, X, y, n0, X_mc, levels))
            )
    print(f"median {np.median(errors):.4f} p90 {np.quantile(errors, 0.9):.4f}")


def replay(model, surrogate, params, X, y, n0, X_mc, levels) -> list[str]:
    """Each suggested run of a final design, named by the rule of ``suggest`` that placed
    it (replayed on the runs before it), its true region and margin."""
    calls = []
    bisect = TwoRegionSurrogate._bisect

    def counted(self, *a, **k):
        calls.append(1)
        return bisect(self, *a, **k)

    out = []
    m = model.margin(X)
    TwoRegionSurrogate._bisect = counted
    try:
        for j in range(n0, len(y)):
            s = uqcore.load_surrogate(surrogate, **params)
            calls.clear()
            s.suggest(X[:j], y[:j], X_mc, 1, levels=levels)
            n2 = int((y[:j] > s.threshold_).sum())
            # short: at most a quadratic's coefficients (region 1 counts its anchor; with
            # the exceedance acquisition one run fewer)
            extra = int(params.get("acquisition") == "exceedance")
            short = min(j - n2 + 1, n2) + extra <= comb(X.shape[1] + 2, 2)
            rule = "B" if calls else ("F" if short else "L")
            out.append(f"{rule}{2 if m[j] > 0 else 1}({m[j]:+.2f})")
    finally:
        TwoRegionSurrogate._bisect = bisect
    return out


if __name__ == "__main__":
    main()
