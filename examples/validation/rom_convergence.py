"""Reduced-order aerodynamics against the exact vortex-lattice recursion (docs/rom.md).

For the paper's fidelity (3 / 10 modes, 10 x 10 rings) and the high fidelity of
``examples/attar_dowell_highfidelity.toml`` (10 / 50 modes, 20 x 20 rings), and for each
number of states k of the balanced reduction (residualization and truncation):

- the frequency-response error ``max_theta ||G - G_k||_2`` and its bound
  ``2 sum_{i>k} sigma_i`` (Hankel singular values);
- the linear flutter speed and frequency error at the mean plate (and at +-3 sigma of the
  thickness at paper fidelity);
- the largest relative error of ``rms_tip`` over speeds 25-31 m/s and thicknesses within
  +-3 sigma (1.6 mm +- 0.08 mm), the studies' range;

then the cost per realization, exact and reduced, in one process, at batch 500 and 1.

Run (about 10-15 minutes on 2 busy cores, most of it the high-fidelity Gramians, cached
after the first run, and the exact high-fidelity flutter analysis):

    PYTHONPATH=$PWD:$PWD/plugins python examples/validation/rom_convergence.py
    ... rom_convergence.py --fidelity paper        # one fidelity
    ... rom_convergence.py --json rom.json         # also the numbers as JSON
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np
from uq_deltawing import rom
from uq_deltawing.flutter import flutter_point
from uq_deltawing.geometry import THICKNESS, YOUNGS_MODULUS
from uq_deltawing.model import DeltaWingModel

FIDELITIES: dict[str, dict[str, Any]] = {
    "paper": {},
    "high": {"n_out_of_plane": 10, "n_in_plane": 50, "n_chordwise": 20, "n_spanwise": 20},
}
STD = 0.00008  # thickness standard deviation of the studies (m)
SAMPLES = {  # (speeds m/s, thickness in standard deviations)
    "paper": ([25.0, 27.0, 29.0, 31.0], [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]),
    "high": ([25.0, 27.0, 29.0, 31.0], [-3.0, -1.5, 0.0, 1.5, 3.0]),
}
FLUTTER_Z = {"paper": [-3.0, 0.0, 3.0], "high": [0.0]}
STATES = [4, 8, 12, 16, 24, 32, 48, 64, 96]
THETA = np.concatenate([[0.0], np.geomspace(1e-3, np.pi, 200)])  # rad per step


def delay_line_response(rec: Any, theta: np.ndarray) -> np.ndarray:
    """Exact ``G(e^{i theta})`` (n_theta, r, m) from the delay-line form of the recursion:
    ``G = D_u + C_u z^-1 + sum_d C_d z^-d (I + sum_d T_d z^-d)^-1 T_u`` (small solves)."""
    L = rec.t_delay.shape[0]
    out = np.empty((theta.size, rec.n_outputs, rec.n_inputs), dtype=complex)
    for i, t in enumerate(theta):
        zd = np.exp(-1j * t * np.arange(1, L + 1))  # z^-d, d = 1..L
        den = np.eye(rec.t_delay.shape[1]) + np.tensordot(zd, rec.t_delay, axes=1)
        gg = np.linalg.solve(den, rec.t_u)
        out[i] = rec.d_u + rec.c_u * zd[0] + np.tensordot(zd, rec.c_delay, axes=1) @ gg
    return out


def samples(fidelity: str) -> dict[str, np.ndarray]:
    speeds, zs = SAMPLES[fidelity]
    U, Z = np.meshgrid(speeds, zs, indexing="ij")
    return {"velocity": U.ravel(), "thickness": THICKNESS + STD * Z.ravel()}


def flutter(model: DeltaWingModel, fidelity: str, **kw: float) -> tuple[np.ndarray, np.ndarray]:
    h = THICKNESS + STD * np.array(FLUTTER_Z[fidelity])
    if not kw:
        return model.flutter_speeds(h, np.full_like(h, YOUNGS_MODULUS))
    s = model.plate.scale(h, np.full_like(h, YOUNGS_MODULUS))
    pts = [flutter_point(model.linear, float(si), float(hi), **kw) for si, hi in zip(s, h)]
    return np.array([p.speed for p in pts]), np.array([p.frequency_hz for p in pts])


def with_reduction(model: DeltaWingModel, red: rom.ReducedAero) -> DeltaWingModel:
    """The model with its aerodynamics replaced by ``red`` (any method, any k)."""
    m = DeltaWingModel(**{**model.get_options(), "aero": "rom", "rom_states": 1})
    m.__dict__["aero"] = red
    return m


def convergence(fidelity: str, states: list[int], uncached: bool = False) -> dict[str, Any]:
    opts = FIDELITIES[fidelity]
    exact = DeltaWingModel(**opts)
    exact.plate  # noqa: B018 - the modes first, outside the timings
    t0 = time.perf_counter()
    rec = exact.exact_aero
    system = rec.dense()
    t_rec = time.perf_counter() - t0
    t0 = time.perf_counter()
    bal = rom.balance(*system) if uncached else rom.cached_balance(*system)
    t_bal = time.perf_counter() - t0
    G = delay_line_response(rec, THETA)
    batch = samples(fidelity)
    t0 = time.perf_counter()
    rms_exact = exact.evaluate(batch)["rms_tip"]
    t_march = time.perf_counter() - t0
    t0 = time.perf_counter()
    if fidelity == "high":
        # one exact eigenvalue problem has 1261 unknowns here: scan only +-3 % around the
        # flutter speed of the whole balanced realization, then Brent as usual
        u_bal, _ = flutter(with_reduction(exact, rom.reduce(bal, bal.order)), fidelity)
        assert u_bal.size == 1
        bracket = {"u_min": 0.97 * float(u_bal[0]), "u_max": 1.03 * float(u_bal[0]), "n_scan": 3}
        uf, ff = flutter(exact, fidelity, **bracket)
    else:
        uf, ff = flutter(exact, fidelity)
    t_flutter = time.perf_counter() - t0
    print(
        f"\n## {fidelity} fidelity {opts or '(defaults)'}: exact order {rec.n_states}, "
        f"spectral radius {rom.spectral_radius(system[0]):.4f}, balanced order {bal.order}; "
        f"exact recursion {t_rec:.1f} s, balancing {t_bal:.1f} s "
        f"({'computed' if uncached else 'from the cache when there'}), "
        f"{batch['velocity'].size} samples, exact march {t_march:.1f} s, "
        f"exact flutter {t_flutter:.1f} s",
        flush=True,
    )
    print("exact flutter speed (m/s):", np.round(uf, 4), " frequency (Hz):", np.round(ff, 4))
    print("exact rms_tip range:", f"{rms_exact.min():.4g} .. {rms_exact.max():.4g}")
    print("Hankel singular values / sigma_1 (first 16):", np.round(bal.hsv[:16] / bal.hsv[0], 6))
    gmax = float(np.abs(G).max())
    print(
        "\n| method | k | max ‖G − G_k‖ / max‖G‖ | bound / max‖G‖ | flutter speed error | "
        "flutter freq. error | max rel. rms_tip error | max abs. rms_tip error |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    rows = []
    for method in rom.METHODS:
        for k in states:
            red = rom.reduce(bal, k, method)
            Gk = rom.frequency_response(*red.dense(), THETA)
            err = float(np.linalg.norm(G - Gk, ord=2, axis=(1, 2)).max())
            m = with_reduction(exact, red)
            rms = m.evaluate(batch)["rms_tip"]
            ur, fr = flutter(m, fidelity)
            row = {
                "method": method,
                "k": red.n_states,
                "hinf": err / gmax,
                "bound": red.error_bound / gmax,
                "flutter_speed": float(np.max(np.abs(ur / uf - 1))),
                "flutter_frequency": float(np.max(np.abs(fr / ff - 1))),
                "rms_rel": float(np.max(np.abs(rms / rms_exact - 1))),
                "rms_abs": float(np.max(np.abs(rms - rms_exact))),
            }
            rows.append(row)
            print(
                f"| {method} | {row['k']} | {row['hinf']:.2e} | {row['bound']:.2e} | "
                f"{100 * row['flutter_speed']:.4f} % | {100 * row['flutter_frequency']:.4f} % | "
                f"{100 * row['rms_rel']:.4f} % | {row['rms_abs']:.2e} |",
                flush=True,
            )
    ok = [
        r["k"]
        for r in rows
        if r["method"] == "residualize" and r["flutter_speed"] < 1e-3 and r["rms_rel"] < 5e-3
    ]
    print(
        f"\ncriterion (< 0.1 % flutter speed, < 0.5 % rms_tip), residualization: "
        f"{'met from k = ' + str(min(ok)) if ok else 'not met'} at {fidelity} fidelity"
    )
    return {
        "fidelity": fidelity,
        "exact_order": rec.n_states,
        "balanced_order": bal.order,
        "hsv": bal.hsv.tolist(),
        "flutter_speed": uf.tolist(),
        "flutter_frequency_hz": ff.tolist(),
        "rows": rows,
    }


def cost(fidelity: str, k: int, batches: list[int], repeats: int = 2) -> list[dict[str, Any]]:
    """Seconds per realization, exact and reduced alternately in this process (min of
    ``repeats``), over a 2 s simulation at 28 m/s, thickness spread +-2 sigma."""
    exact = DeltaWingModel(**FIDELITIES[fidelity])
    red = DeltaWingModel(**FIDELITIES[fidelity], aero="rom", rom_states=k)
    exact.warm_up()
    red.warm_up()
    out = []
    for b in batches:
        x = {"velocity": np.full(b, 28.0), "thickness": THICKNESS + STD * np.linspace(-2, 2, b)}
        best = {"exact": np.inf, "rom": np.inf}
        for _ in range(repeats):
            for name, m in (("exact", exact), ("rom", red)):
                t0 = time.perf_counter()
                m.evaluate(x)
                best[name] = min(best[name], (time.perf_counter() - t0) / b)
        out.append({"fidelity": fidelity, "batch": b, "k": k, **best})
        print(
            f"| {fidelity} | {b} | {1e3 * best['exact']:.2f} | {1e3 * best['rom']:.2f} | "
            f"{best['exact'] / best['rom']:.2f} |",
            flush=True,
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fidelity", choices=["paper", "high", "both"], default="both")
    ap.add_argument("--states", default=",".join(map(str, STATES)), help="comma-separated k")
    ap.add_argument("--cost-states", type=int, default=None, help="k of the cost table")
    ap.add_argument("--batches", default="500,1", help="batch sizes of the cost table")
    ap.add_argument("--json", default=None, help="also write the numbers to this file")
    ap.add_argument(
        "--uncached", action="store_true", help="balance anew (time it) instead of the cache"
    )
    args = ap.parse_args()
    fids = ["paper", "high"] if args.fidelity == "both" else [args.fidelity]
    states = [int(s) for s in args.states.split(",")]
    results: dict[str, Any] = {"convergence": [], "cost": []}
    for f in fids:
        results["convergence"].append(convergence(f, states, args.uncached))
    from uq_deltawing.model import DEFAULT_ROM_STATES

    k = args.cost_states or DEFAULT_ROM_STATES
    print(f"\n## cost per realization (ms), 2 s at 28 m/s, exact vs rom k = {k}")
    print("\n| fidelity | batch | exact | rom | ratio |\n|---|---:|---:|---:|---:|")
    for f in fids:
        results["cost"] += cost(f, k, [int(b) for b in args.batches.split(",")])
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=1)


if __name__ == "__main__":
    main()
