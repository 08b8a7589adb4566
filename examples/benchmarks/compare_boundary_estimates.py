"""The curved boundary's classifier from a fixed LHS: max margin, C by cross-validation,
the version space's Bayes point.

On ``--designs`` LHS designs of ``--runs`` runs of ``curved-boundary`` (inputs N(1, 0.1)),
the change surface's classifier boundary (midpoint estimate) is fitted with the default
nearly hard margin (``C = 1e4``), with ``C`` chosen by leave-one-out log-loss of the
logistic classifier on the same features (grid 1 ... 1e4), and with ``committee =
"version-space"``; reported per estimate: the mean and median probability it puts on the
wrong side, and the median / p90 of |P - P_exact| at level 0.5 (decided by the boundary).

Run:  python examples/benchmarks/compare_boundary_estimates.py [--designs 20] [--runs 15]
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
from scipy import stats
from scipy.stats import qmc
from sklearn.metrics import log_loss
from uq_surrogates.change_surface import ChangeSurface
from uq_surrogates.logistic import logistic_classifier
from uq_surrogates.quadratic import monomial_powers, polynomial_features

import uqcore
from uqcore.params import RandomParameter

GRID = (1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1e3, 1e4)
OPTIONS = {"boundary": "classifier", "boundary_estimate": "midpoint"}


def loo_C(X: np.ndarray, region2: np.ndarray) -> float:
    """The C of GRID with the least leave-one-out log-loss (the classifier's features)."""
    U = np.log(X / X.mean(axis=0))
    V = (U - U.mean(axis=0)) / U.std(axis=0)
    F = polynomial_features(V, monomial_powers(2, 2))[:, 1:]
    F = (F - F.mean(axis=0)) / F.std(axis=0)
    best, best_loss = GRID[-1], np.inf
    for C in GRID:
        p = np.empty(len(F))
        for i in range(len(F)):
            keep = np.arange(len(F)) != i
            if region2[keep].all() or not region2[keep].any():
                p[i] = float(region2[keep].mean())
                continue
            clf = logistic_classifier(C).fit(F[keep], region2[keep])
            p[i] = clf.predict_proba(F[i : i + 1])[0, 1]
        loss = log_loss(region2, np.clip(p, 1e-12, 1 - 1e-12), labels=[False, True])
        if loss < best_loss - 1e-12:
            best, best_loss = C, loss
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--designs", type=int, default=20)
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--mc", type=int, default=40_000)
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    model = uqcore.load_model("curved-boundary")
    random = [RandomParameter(n, "normal", {"mean": 1.0, "std": 0.1}) for n in ("x1", "x2")]
    exact = model.exceedance(0.5, random)
    X_mc = 1.0 + 0.1 * np.random.default_rng(12345).standard_normal((args.mc, 2))
    y_mc = model.evaluate({"x1": X_mc[:, 0], "x2": X_mc[:, 1]})["y"]
    rows: dict[str, list[tuple[float, float]]] = {
        "C = 1e4": [],
        "C by LOO": [],
        "version space": [],
        "version-space vote": [],
    }
    chosen = []
    for seed in range(args.designs):
        X = 1.0 + 0.1 * stats.norm.ppf(qmc.LatinHypercube(d=2, seed=seed).random(args.runs))
        y = model.evaluate({"x1": X[:, 0], "x2": X[:, 1]})["y"]
        base = ChangeSurface(**OPTIONS).fit(X, y)
        if base.single_region_:
            continue
        C = loo_C(X, y > base.threshold_)
        chosen.append(C)
        fits = {
            "C = 1e4": base,
            "C by LOO": ChangeSurface(**OPTIONS, C=C).fit(X, y),
            "version space": ChangeSurface(**OPTIONS, committee="version-space").fit(X, y),
        }
        for name, s in fits.items():
            wrong = np.mean((s.region_of(X_mc) == 2) != (y_mc > s.threshold_))
            rows[name].append((wrong, abs(np.mean(s.predict(X_mc) > 0.5) - exact)))
        # the version space's vote: the posterior mean of P, each point in region 2 with
        # the fraction q of the sampled boundaries that put it there
        s = fits["version space"]
        q = s._region2_probability(X, y, X_mc, s._signed_score(X_mc), s._gap(X, y))
        f1, f2 = (m.predict(X_mc) > 0.5 for m in s.models_)
        wrong = np.mean(np.abs(q - (y_mc > s.threshold_)))
        rows["version-space vote"].append((wrong, abs(np.mean((1 - q) * f1 + q * f2) - exact)))
    print(f"{len(chosen)} designs of {args.runs} LHS runs; LOO C chosen: {sorted(chosen)}")
    print("| boundary | misclassified (mean) | (median) | level-0.5 err median | p90 |")
    print("|---|---:|---:|---:|---:|")
    for name, r in rows.items():
        w, e = np.array(r).T
        print(
            f"| {name} | {w.mean():.4f} | {np.median(w):.4f} | {np.median(e):.4f} | "
            f"{np.quantile(e, 0.9):.4f} |"
        )


if __name__ == "__main__":
    main()
