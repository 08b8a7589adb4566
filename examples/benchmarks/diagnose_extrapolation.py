"""Where a two-region interval collapses: the region-2 fit beyond its highest run.

For each level of one fitted two-region surrogate: whether some region-2 run lies above
it (the runs *bracket* it) or the fit extrapolates to it; the true exceedance of the
candidates, the interval with and without ``extrapolation_band``; where the candidates
truly above the level lie (in the fitted region 2?, the fit there, the true value, the
region-2 fit's pointwise spread, the standardized distance to the nearest region-2 run);
and what each candidate term would put above the level, the fitted boundary kept:

- ``band``: region 2's prediction plus 1.96 times its pointwise spread (the jackknife
  sd of its leave-one-out refits, at least its gap to the fit of one degree lower where
  it nearly interpolates, a Gaussian process's posterior sd), and with a GP's sd scaled
  by ``k``, the rms of its standardized leave-one-out errors where over 1
  (``extrapolation_band``);
- ``forms``: region 2 refitted as each of the "auto" choice's model forms (quadratic,
  square, Gaussian process);
- ``lipschitz``: the highest value a function through the region-2 runs with their
  largest secant slope ``G`` can reach, ``min_i (y_i + G |x - x_i|)`` (McShane 1934),
  in coordinates standardized by the candidates.

Two sources: a finished ``uq run`` of a study with a full Monte Carlo reference
(``--run DIR --velocity 27``; its training and samples CSV files), or a held-out 4-D
case of ``bench_adaptive_heldout.py`` (``--heldout 4d-6 --seeds 0 1``, its rows at the
default fill and the undisputed pool; 40 runs per design, about a minute each).

With every speed of a study (``--velocity 23 25 27 29 31``) the last lines are each
surrogate's coverage of ``P_full`` and mean width over the speeds and levels, without and
with the band (the interval's coverage and width in ``adaptive_study_table.py``).

Run:  python examples/benchmarks/diagnose_extrapolation.py --run DIR [--velocity 27 25]
      python examples/benchmarks/diagnose_extrapolation.py --heldout 4d-6 [--seeds 0 1]
"""

from __future__ import annotations

import argparse
import tomllib
import warnings
from pathlib import Path

import numpy as np
from uq_surrogates import regions
from uq_surrogates.quadratic import QuadraticResponseSurface

import uqcore


def lipschitz_envelope(X: np.ndarray, y: np.ndarray, X_at: np.ndarray) -> np.ndarray:
    """``min_i (y_i + G |x - x_i|)`` at ``X_at``, ``G`` the largest secant slope of the runs."""
    D = np.sqrt(((X[:, None, :] - X[None, :, :]) ** 2).sum(axis=-1))
    i, j = np.triu_indices(len(y), 1)
    keep = D[i, j] > 0
    if not keep.any():
        return np.full(len(X_at), y.max())
    slope = float(np.max(np.abs(y[i] - y[j])[keep] / D[i, j][keep]))
    out = np.full(len(X_at), np.inf)
    for xi, yi in zip(X, y):
        out = np.minimum(out, yi + slope * np.sqrt(((X_at - xi) ** 2).sum(axis=1)))
    return out


def diagnose(s, X, y, X_mc, levels, y_true, label: str) -> list[tuple[bool, float, bool, float]]:
    """Print the per-level diagnosis of the fitted two-region surrogate ``s``; per level,
    whether the interval covers the candidates' true ``P`` and its width, without and
    with the band."""
    in2 = s._signed_score(X_mc) > 0
    f = [s.models_[0].predict(X_mc), s.models_[1].predict(X_mc)]
    r2 = y > s.threshold_
    y2 = y[r2]
    _, spread = s._regional_spread(X, y, X_mc)
    k = s._posterior_calibration(1)
    mu, sd = X_mc.mean(axis=0), X_mc.std(axis=0)
    U2, Uc = (X[r2] - mu) / sd, (X_mc - mu) / sd
    nearest = np.min([np.sqrt(((Uc - u) ** 2).sum(axis=1)) for u in U2], axis=0)
    lipschitz = lipschitz_envelope(U2, y2, Uc)
    Xk, yk, wk, _ = s._regional_training(X, y)[1]
    forms = {}
    if len(np.unique(Xk, axis=0)) >= 3:  # as region2_choice: the GP from 3 distinct points
        forms["gp"] = regions.region2_gp(Xk, yk).predict(X_mc)
    for name in ("quadratic", "square"):
        degree = regions.fallback_degree(len(yk), X.shape[1])
        model = QuadraticResponseSurface(degree=degree, squared=name == "square")
        forms[name] = model.fit(Xk, yk, sample_weight=wk).predict(X_mc)
    reports = {}
    for band in (False, True):
        s.set_params(extrapolation_band=band)
        reports[band] = s.statistic_intervals(X, y, X_mc, levels)["exceedance"]
    print(
        f"== {label}: {int(r2.sum())} region-2 runs (highest {y2.max():.4f}), region 2 "
        f"{type(s.models_[1]).__name__}, boundary {s.boundary_info().get('kind')}"
    )
    out = []
    for j, L in enumerate(levels):
        above = y_true > L
        e0, e1 = reports[False][j], reports[True][j]
        (lo0, hi0), (lo1, hi1) = e0["interval"], e1["interval"]
        P = float(above.mean())
        out.append((lo0 <= P <= hi0, hi0 - lo0, lo1 <= P <= hi1, hi1 - lo1))
        print(
            f"  level {L:.4f}: {'bracketed' if (y2 > L).any() else 'extrapolated'}; "
            f"P of the candidates {above.mean():.4f}, estimate {e0['estimate']:.4f}, "
            f"interval [{e0['interval'][0]:.4f}, {e0['interval'][1]:.4f}], with the band "
            f"[{e1['interval'][0]:.4f}, {e1['interval'][1]:.4f}]"
        )
        if above.any():
            print(
                f"    truly above: {in2[above].mean():.3f} in the fitted region 2, fit there "
                f"{f[1][above].mean():.4f} (max {f[1][above].max():.4f}), true "
                f"{y_true[above].mean():.4f}, spread {spread[1][above].mean():.4f}, nearest "
                f"region-2 run {nearest[above].mean():.2f} sd"
            )

        def p(g2: np.ndarray, L: float = L) -> float:
            return float(np.mean(np.where(in2, g2, f[0]) > L))

        print(
            f"    above the level: band {p(f[1] + 1.96 * spread[1]):.4f} (the GP's sd scaled "
            f"by k = {k:.2f}: {p(f[1] + 1.96 * k * spread[1]):.4f}); forms "
            + ", ".join(f"{k} {p(v):.4f}" for k, v in forms.items())
            + f"; lipschitz {p(np.maximum(f[1], lipschitz)):.4f}"
        )
    return out


def summary(label: str, rows: list[tuple[bool, float, bool, float]]) -> None:
    """Coverage and mean width over ``rows`` of :func:`diagnose`, without and with the band."""
    a = np.array(rows, dtype=float)
    n = len(a)
    print(
        f"** {label}: covers {int(a[:, 0].sum())}/{n} at width {a[:, 1].mean():.3f}; with the "
        f"band {int(a[:, 2].sum())}/{n} at {a[:, 3].mean():.3f}"
    )


def from_run(run: Path, velocities: list[float]) -> None:
    """Each two-region surrogate of a ``uq run`` directory, at each speed."""
    study = tomllib.loads((run / "study.toml").read_text())
    levels = study["outputs"]["levels"]
    output = study["outputs"]["names"][0]
    for sur in study["surrogate"]:
        if sur["name"] not in ("change-surface", "two-region-quadratic"):
            continue
        rows = []
        for v in velocities:
            path = run / f"training_velocity={v:g}_{sur['label']}.csv"
            if not path.exists():
                path = run / f"training_velocity={v:g}.csv"
            T = np.genfromtxt(path, delimiter=",", names=True)
            S = np.genfromtxt(run / f"samples_velocity={v:g}.csv", delimiter=",", names=True)
            names = [n for n in T.dtype.names if n not in (output, "round")]
            X, y = np.column_stack([T[n] for n in names]), T[output]
            X_mc = np.column_stack([S[n] for n in names])
            s = uqcore.load_surrogate(sur["name"], **sur["params"]).fit(X, y)
            label = f"{sur['label']}, {v:g} m/s"
            rows += diagnose(s, X, y, X_mc, levels, S[f"full{output}"], label)
        summary(sur["label"], rows)


def from_heldout(case_id: str, seeds: list[int]) -> None:
    """The held-out 4-D case ``case_id`` (``4d-i``), both 4-D rows, each design seed."""
    import bench_adaptive_heldout as heldout

    i = int(case_id.split("-")[1])
    rng = np.random.default_rng(heldout.SEED_4D)
    case = [heldout.draw_case(rng, 4) for _ in range(i + 1)][i]
    case.update(id=case_id, mc_seed=12345 + 400 + i, seed=heldout.SEED_4D)
    model = heldout.case_model(4, case["params"])
    X_mc = 1.0 + case["sigma"] * np.random.default_rng(case["mc_seed"]).standard_normal((20_000, 4))
    y_true = model.response(model.margin(X_mc))
    for label, surrogate, params in heldout.METHODS[4]:
        if not (label.endswith("region 2 auto)") or label.endswith("undisputed)")):
            continue
        rows = []
        for seed in seeds:
            _, X, y, s = heldout.run_design(model, case, surrogate, params, seed, X_mc, True)
            rows += diagnose(s, X, y, X_mc, case["levels"], y_true, f"{label}, seed {seed}")
        summary(label, rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--run", type=Path, help="a finished uq run directory")
    ap.add_argument("--velocity", type=float, nargs="*", default=[27.0])
    ap.add_argument("--heldout", help="a held-out 4-D case, e.g. 4d-6")
    ap.add_argument("--seeds", type=int, nargs="*", default=[0, 1])
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    if args.run:
        from_run(args.run, args.velocity)
    if args.heldout:
        from_heldout(args.heldout, args.seeds)


if __name__ == "__main__":
    main()
