"""Reduced-order aerodynamics on the converged wing (docs/converged.md, last section).

For the options of ``examples/attar_dowell_converged_1d.toml``: the balanced realization
of the exact vortex-lattice recursion (exact order, build time, Hankel singular values),
then for each number of states k of the balanced residualization (``aero = "rom"``,
``rom_states = k``), at the mean plate:

- the linear flutter speed and frequency against the exact recursion's, both from the
  shift-invert growth rate of ``converged_config.py`` (the dense solve of the exact
  2400-state matrix takes minutes per speed);
- the saturated ``rms_tip`` at 27 and 31 m/s against the exact march's;
- the cost per realization, exact and reduced in this process, on one batch of 8
  saturated runs (mean plate, 27-31 m/s), and on 8 thicknesses within +-2 sigma at
  27 m/s (exact and the first two k alternately, best of 2).

Run from the repository root (the first run balances the 2431-state recursion, about
10 minutes on 2 busy cores; it is cached on disk after that)::

    PYTHONPATH=$PWD:$PWD/plugins nice -n 10 python examples/validation/converged_rom.py
    ... converged_rom.py --states 24,32 --dt-factor 0.125    # another step level
    ... converged_rom.py --no-exact-march   # rms_tip of the exact march from docs/converged.md
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from uq_deltawing import rom
from uq_deltawing.geometry import THICKNESS
from uq_deltawing.model import DeltaWingModel

sys.path.insert(0, str(Path(__file__).resolve().parent))
import converged_config as cc  # noqa: E402

#: Saturated rms_tip of the exact march at the mean plate (docs/converged.md, calibration).
EXACT_RMS = {27.0: 2.2911, 31.0: 6.3266}
#: Speeds of the cost batch (m/s), mean plate; 27 and 31 are those of the rms table.
COST_SPEEDS = np.linspace(27.0, 31.0, 8)
#: Standard deviation of the thickness in the studies (m).
STD = 0.00008
STATES = [24, 32, 48, 64]


def build(opts: dict[str, Any], uncached: bool) -> rom.BalancedRealization:
    """Balanced realization of the exact recursion, with its order, time and decay."""
    exact = DeltaWingModel(**opts)
    exact.plate  # noqa: B018 - the modes first, outside the timing
    t0 = time.perf_counter()
    system = exact.exact_aero.dense()
    t_rec = time.perf_counter() - t0
    t0 = time.perf_counter()
    bal = rom.balance(*system) if uncached else rom.cached_balance(*system)
    t_bal = time.perf_counter() - t0
    hsv = bal.hsv / bal.hsv[0]
    print(
        f"## balanced realization: exact order {system[0].shape[0]}, inputs "
        f"{system[1].shape[1]}, outputs {system[2].shape[0]}; exact recursion {t_rec:.1f} s, "
        f"balancing {t_bal:.1f} s ({'computed' if uncached else 'cache, if there'}); "
        f"minimal order (sigma > {rom.RANK_TOL:g} sigma_1) {bal.order}",
        flush=True,
    )
    print("\n| k | sigma_k / sigma_1 | bound 2 sum_{i>k} sigma_i / sigma_1 |\n|---:|---:|---:|")
    for k in (1, 4, 8, 12, 16, 24, 32, 48, 64, 96, 128):
        if k <= bal.order:
            print(f"| {k} | {hsv[k - 1]:.2e} | {rom.hinf_bound(bal.hsv, k) / bal.hsv[0]:.2e} |")
    return bal


def timed_evaluate(model: DeltaWingModel, x: dict[str, np.ndarray]) -> tuple[Any, float]:
    t0 = time.perf_counter()
    out = model.evaluate(x)
    return out, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", default=",".join(map(str, STATES)), help="comma-separated k")
    ap.add_argument("--dt-factor", type=float, default=None, help="instead of the file's")
    ap.add_argument("--uncached", action="store_true", help="balance anew (time it)")
    ap.add_argument(
        "--no-exact-march", action="store_true", help="skip the exact batch (use EXACT_RMS)"
    )
    ap.add_argument("--no-flutter", action="store_true", help="skip the flutter table")
    args = ap.parse_args()
    opts = cc.converged_options()
    if args.dt_factor is not None:
        opts["dt_factor"] = args.dt_factor
    states = [int(s) for s in args.states.split(",")]
    print("options:", opts, flush=True)
    build(opts, args.uncached)

    exact = DeltaWingModel(**opts)
    roms = {k: DeltaWingModel(**opts, aero="rom", rom_states=k) for k in states}
    flut: dict[int | str, tuple[float, float, float]] = {}
    if not args.no_flutter:
        t0 = time.perf_counter()
        flut["exact"] = (*cc.flutter_point(exact, 20.0, 40.0), time.perf_counter() - t0)
        print(f"\nexact flutter: {flut['exact']}", flush=True)
        for k, m in roms.items():
            t0 = time.perf_counter()
            flut[k] = (*cc.flutter_point(m, 20.0, 40.0), time.perf_counter() - t0)
            print(f"rom k={k} flutter: {flut[k]}", flush=True)

    x = {"velocity": COST_SPEEDS}
    i27, i31 = 0, len(COST_SPEEDS) - 1
    for m in (exact, *roms.values()):
        m.warm_up()
    rms: dict[int | str, np.ndarray] = {}
    wall: dict[int | str, float] = {}
    settle: dict[int | str, np.ndarray] = {}
    if not args.no_exact_march:
        out, wall["exact"] = timed_evaluate(exact, x)
        rms["exact"], settle["exact"] = np.asarray(out["rms_tip"]), np.asarray(out["settle_time"])
        print(f"\nexact march: {wall['exact']:.1f} s, rms_tip {rms['exact']}", flush=True)
    for k, m in roms.items():
        out, wall[k] = timed_evaluate(m, x)
        rms[k], settle[k] = np.asarray(out["rms_tip"]), np.asarray(out["settle_time"])
        print(f"rom k={k} march: {wall[k]:.1f} s, rms_tip {rms[k]}", flush=True)
    if "exact" in rms:
        ref27, ref31 = float(rms["exact"][i27]), float(rms["exact"][i31])
    else:
        ref27, ref31 = EXACT_RMS[27.0], EXACT_RMS[31.0]

    print(
        "\n| aerodynamics | states | U_f (m/s) | vs exact | f_f (Hz) | vs exact | "
        "rms_tip 27 | vs exact | rms_tip 31 | vs exact | s / realization | exact / this |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    n = len(COST_SPEEDS)
    for key in ["exact", *states]:
        order = exact.exact_aero.n_states if key == "exact" else roms[key].aero.n_states
        uf, ff = flut.get(key, (np.nan, np.nan, 0.0))[:2]
        uf0, ff0 = flut.get("exact", (np.nan, np.nan, 0.0))[:2]
        r = rms.get(key)
        r27, r31 = (float(r[i27]), float(r[i31])) if r is not None else (ref27, ref31)
        w = wall.get(key, np.nan)
        print(
            f"| {'exact' if key == 'exact' else 'rom'} | {order} | {uf:.3f} | "
            f"{100 * (uf / uf0 - 1):+.4f}% | {ff:.3f} | {100 * (ff / ff0 - 1):+.4f}% | "
            f"{r27:.4f} | {100 * (r27 / ref27 - 1):+.3f}% | {r31:.4f} | "
            f"{100 * (r31 / ref31 - 1):+.3f}% | {w / n:.2f} | {wall.get('exact', np.nan) / w:.1f} |"
        )
    print(f"\nbatch: mean plate, U = {np.round(COST_SPEEDS, 3).tolist()} m/s, saturated")
    for key, s in settle.items():
        print(f"settle_time {key}: {np.round(s, 2).tolist()}")
    if not args.no_exact_march:
        spread_cost(exact, {k: roms[k] for k in states[:2]})


def spread_cost(exact: DeltaWingModel, roms: dict[int, DeltaWingModel], repeats: int = 2) -> None:
    """Seconds per realization on 8 thicknesses within +-2 sigma at 27 m/s (some near
    their own onset, marched longest, as in the study), exact and reduced alternately,
    min of ``repeats``."""
    h = THICKNESS + STD * np.linspace(-2.0, 2.0, 8)
    x = {"velocity": np.full(h.size, 27.0), "thickness": h}
    best: dict[int | str, float] = {}
    settle = None
    for _ in range(repeats):
        for key, m in (("exact", exact), *roms.items()):
            out, w = timed_evaluate(m, x)
            best[key] = min(best.get(key, np.inf), w / h.size)
            settle = out["settle_time"] if key == "exact" else settle
    print(f"\n## cost, 8 thicknesses -2..2 sigma at 27 m/s (settle_time {np.round(settle, 1)})")
    print("\n| aerodynamics | s / run | exact / this |\n|---|---:|---:|")
    for key, v in best.items():
        print(f"| {key if key == 'exact' else f'rom {key}'} | {v:.2f} | {best['exact'] / v:.2f} |")


if __name__ == "__main__":
    main()
