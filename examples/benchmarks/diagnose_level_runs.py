"""Where an adaptive design's runs fall against the level contours, and what its
acquisition sees there: bending-family and held-out cases, one row, from ``--cache``.

For each LHS seed of one case and one row (its final design read from the benchmark's
``--cache``; a design not there is chosen afresh): each suggested run, replayed on the
runs before it (``suggest`` is deterministic), with the rule that placed it
(``suggest_rule_``: ``F`` a fill of a short region, ``B`` the boundary's bisection or
bracket, ``L`` the exceedance acquisition's regional part or the level crossings, ``S``
the level share, ``M`` maximin), its true margin ``m``
and its distance to each level's contour ``m = m_L`` as the candidates' probability
between them (``q``: 0 on the contour); then, for the final fit and each level, the
candidates truly misclassified (``1[f > L] != 1[y > L]``, as a probability, split into
false below / false above), the acquisition's own estimate of that error
(``acquisition_error_`` of a ``suggest`` call on the final design, the exceedance
acquisition only) and the share of its score that lies on the truly misclassified
candidates ("aim"), the highest region-2 run against the level (an open level: none
above it).

Run:  python examples/benchmarks/diagnose_level_runs.py bend 4 "LABEL" --cache DIR
      python examples/benchmarks/diagnose_level_runs.py heldout 4d-6 "LABEL" --cache DIR
      [--designs 5] [--seeds 0 3] [--seed 11|2026] [--seed-4d 2028] [--cases 4] [--mc 20000]
"""

from __future__ import annotations

import argparse
import os
import warnings

import numpy as np
from uq_surrogates.regions import adaptive_initial_size

import uqcore


def load_case(kind: str, case_id: str, args):
    """``(model, case, X_mc, label -> (surrogate, params), n0 function, cache path fn)``."""
    if kind == "bend":
        import bench_adaptive_bend as bench
        from uq_testmodels.bend import case_model, draw_case

        rng = np.random.default_rng(11 if args.seed is None else args.seed)
        cases = [draw_case(rng, d) for d in (1, 2) for _ in range(args.cases)]
        j = int(case_id)
        case = cases[j]
        d = case["d"]
        model = case_model(d, case["params"])
        X_mc = 1.0 + case["sigma"] * np.random.default_rng(12345 + j).standard_normal((args.mc, d))
        rows = {label: (s, p) for label, s, p in bench.METHODS[d]}

        def n0(params):
            if params.get("acquisition") == "exceedance":
                return adaptive_initial_size(d, bench.BUDGET[d])
            return bench.INITIAL[d]

        def path(label, surrogate, params, seed):
            return bench.cache_path(args.cache, case, surrogate, params, seed, args.mc, n0(params))

        return model, case, X_mc, rows, n0, path, bench.BUDGET[d], bench.lhs
    import bench_adaptive_heldout as bench

    if case_id.startswith("4d-"):
        rng4 = np.random.default_rng(args.seed_4d)
        i = int(case_id[3:])
        cases4 = [bench.draw_case(rng4, 4) for _ in range(i + 1)]
        case = cases4[i] | {"id": case_id, "mc_seed": 12345 + 400 + i, "seed": args.seed_4d}
    else:
        seed = 2026 if args.seed is None else args.seed
        rng = np.random.default_rng(seed)
        cases = [bench.draw_case(rng, d) for d in (1, 2) for _ in range(args.cases)]
        j = int(case_id)
        case = cases[j] | {"id": case_id, "mc_seed": 12345 + j, "seed": seed}
    d = case["d"]
    model = bench.case_model(d, case["params"])
    X_mc = 1.0 + case["sigma"] * np.random.default_rng(case["mc_seed"]).standard_normal(
        (args.mc, d)
    )
    rows = {label: (s, p) for label, s, p in bench.METHODS[d]}

    def n0h(params):
        return bench.initial_runs(d, params, True)

    def pathh(label, surrogate, params, seed):
        return bench.cache_path(args.cache, label, "adaptive", case, seed, args.mc)

    return model, case, X_mc, rows, n0h, pathh, bench.BUDGET[d], bench.lhs


#: ``suggest_rule_`` -> the letter printed
RULES = {
    "fill": "F",
    "bracket": "B",
    "bisect": "B",
    "misclassification": "L",
    "level": "L",
    "level share": "S",
    "maximin": "M",
    "unfitted": "U",
}


def replay(surrogate, params, X, y, n0, X_mc, levels) -> list[str]:
    """The rule of ``suggest`` behind each suggested run (``suggest_rule_``, replayed on
    the runs before it)."""
    out = []
    for j in range(n0, len(y)):
        s = uqcore.load_surrogate(surrogate, **params)
        s.suggest(X[:j], y[:j], X_mc, 1, levels=levels)
        out.append(RULES.get(s.suggest_rule_, "?"))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("kind", choices=("bend", "heldout"))
    ap.add_argument("case", help="bend: the case's index; heldout: its id (e.g. 13, 4d-6)")
    ap.add_argument("label", help="the row's label in the benchmark's METHODS")
    ap.add_argument("--cache", required=True)
    ap.add_argument("--designs", type=int, default=5)
    ap.add_argument("--seeds", type=int, nargs="*", default=None)
    ap.add_argument("--seed", type=int, default=None, help="the cases' generator")
    ap.add_argument("--seed-4d", type=int, default=2028)
    ap.add_argument("--cases", type=int, default=4, help="cases per dimension drawn")
    ap.add_argument("--mc", type=int, default=20_000)
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    model, case, X_mc, rows, n0_of, path_of, budget, lhs = load_case(args.kind, args.case, args)
    surrogate, params = rows[args.label]
    d, levels = case["d"], case["levels"]
    n0 = n0_of(params)
    m_mc = model.margin(X_mc)
    y_mc = model.evaluate({f"x{i + 1}": X_mc[:, i] for i in range(d)})["y"]
    m_L = [model.margin_at(L) for L in levels]
    order = np.sort(m_mc)

    def cdf(m):
        return np.searchsorted(order, m) / len(order)

    print(
        f"case {case.get('id', args.case)}: levels {', '.join(f'{L:.3f}' for L in levels)} at "
        f"margins {', '.join(f'{v:.3f}' for v in m_L)}; P(region 2) {np.mean(m_mc > 0):.3f}"
        + (
            f"; bend at {model.bend_at:.3f} +- {model.bend_width:.3f}"
            if model.onset == "bend"
            else ""
        )
    )
    for seed in range(args.designs) if args.seeds is None else args.seeds:
        path = path_of(args.label, surrogate, params, seed)
        if os.path.exists(path):
            with np.load(path) as f:
                X, y = f["X"], f["y"]
        else:
            print(f"seed {seed}: not in the cache ({path}), chosen afresh")
            X = lhs(d, n0, seed, case["sigma"])
            y = model.evaluate({f"x{i + 1}": X[:, i] for i in range(d)})["y"]
            s = uqcore.load_surrogate(surrogate, **params)
            while len(y) < budget:
                idx = s.suggest(X, y, X_mc, 1, levels=levels)
                X = np.vstack([X, X_mc[idx]])
                y = np.concatenate(
                    [y, model.evaluate({f"x{i + 1}": X_mc[idx, i] for i in range(d)})["y"]]
                )
        m = model.margin(X)
        rules = replay(surrogate, params, X, y, n0, X_mc, levels)
        runs = []
        for rule, mj in zip(rules, m[n0:]):
            q = [abs(cdf(mj) - cdf(v)) for v in m_L]
            runs.append(f"{rule}{2 if mj > 0 else 1}(m {mj:+.2f}, q {min(q):.2f})")
        print(f"seed {seed}: initial margins {np.round(np.sort(m[:n0]), 2).tolist()}")
        print("   suggested: " + " ".join(runs))
        s = uqcore.load_surrogate(surrogate, **params)
        s.suggest(X, y, X_mc, 1, levels=levels)  # fits to the final design
        est = getattr(s, "acquisition_error_", None)
        score = None
        if est is not None:
            wrong = s._misclassification(
                X, y, X_mc, s._signed_score(X_mc), s._gap(X, y), [float(L) for L in levels]
            )[0]
        fitted = s.predict(X_mc)
        y2 = y[y > s.threshold_]
        for j, L in enumerate(levels):
            false_below = np.mean((fitted <= L) & (y_mc > L))
            false_above = np.mean((fitted > L) & (y_mc <= L))
            bad = (fitted > L) != (y_mc > L)
            line = (
                f"   level {L:.3f}: misclassified {false_below:.4f} below + {false_above:.4f}"
                f" above (error {abs(false_below - false_above):.4f}); highest region-2 run "
                f"{y2.max() if len(y2) else float('nan'):.3f}"
                + (" (open)" if not (y2 > L).any() else "")
            )
            if bad.any():
                line += (
                    f"; misclassified margins {np.quantile(m_mc[bad], 0.1):+.2f}.."
                    f"{np.quantile(m_mc[bad], 0.9):+.2f}"
                )
            if est is not None:
                score = wrong[j]
                aim = float(score[bad].sum() / max(score.sum(), 1e-300))
                line += f"; acquisition's estimate {est[j]:.4f}, aim {aim:.2f}"
                line += f", estimate on the misclassified {np.mean(np.where(bad, score, 0)):.4f}"
            print(line)


if __name__ == "__main__":
    main()
