"""Today's march against the compiled loop, exact and reduced-order aerodynamics, side by side.

Run from the repository root::

    python examples/benchmarks/bench_rom_march.py             # both fidelities (~5 min)
    python examples/benchmarks/bench_rom_march.py --fidelity paper --states 24

In one process, three paths of the default SIMD step kernel: ``python/exact`` (the Python
step loop with the exact vortex-lattice recursion: the path before the compiled loop),
``compiled/exact`` (the compiled time loop, the default) and ``compiled/rom`` (the
compiled loop with ``aero = "rom"``, ``rom_states`` states). Process CPU time per
realization (2 s at 27 m/s, one thread; CPU time, which other work on a shared machine
disturbs less than wall time), the ratios to ``python/exact``, and each path's flop count
per sample-step and fraction of one core's peak (as in ``bench_march.py``). With
``--study``, the paper's Monte Carlo at paper fidelity, 5 speeds x 5000 realizations, on
one thread per path (CPU time; halve it for 2 cores).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from bench_march import FIDELITY, SPEEDS, cpu_cost, flops, machine, per_step, sizes
from uq_deltawing import coupled
from uq_deltawing.model import DeltaWingModel

PATHS = (("python", "exact"), ("compiled", "exact"), ("compiled", "rom"))


def models(fid: str, states: int) -> dict[str, DeltaWingModel]:
    exact = DeltaWingModel(**FIDELITY[fid])
    rom = DeltaWingModel(**FIDELITY[fid], aero="rom", rom_states=states)
    return {"exact": exact, "rom": rom}


def table(fid: str, states: int, batches: list[int], mach: dict) -> None:
    ms = models(fid, states)
    for loop, aero in PATHS:  # build, compile, warm the caches
        cpu_cost(ms[aero], loop, 2, 1)
    print(
        f"\n### {fid} fidelity (rom_states = {states})\n\n| batch | "
        + " | ".join(f"{lp}/{a} (ms)" for lp, a in PATHS)
        + " | python/exact over compiled/exact, compiled/rom | flop / sample-step "
        "(each path) | fraction of one core's peak (each path) |\n|" + "---|" * (len(PATHS) + 4)
    )
    for b in batches:
        reps = 5 if b <= 8 else 2 if b <= 64 else 1
        cost, fl = {}, {}
        for loop, aero in PATHS:
            c, res = cpu_cost(ms[aero], loop, b, reps, seed=b)
            cost[loop, aero] = c
            if loop == "compiled":
                steps, passes, nsub = per_step(res)
                fl[loop, aero] = flops(sizes(ms[aero]), passes, nsub, loop)
                fl["python", aero] = flops(sizes(ms[aero]), passes, nsub, "python")
        base = cost["python", "exact"]
        frac = [fl[p] * steps / cost[p] / 1e9 / mach["per_core"] for p in PATHS]
        print(
            f"| {b} | "
            + " | ".join(f"{cost[p] / b * 1e3:.3f}" for p in PATHS)
            + f" | {base / cost['compiled', 'exact']:.2f}, {base / cost['compiled', 'rom']:.2f}"
            + " | " + " / ".join(f"{fl[p]:.0f}" for p in PATHS)
            + " | " + " / ".join(f"{x:.2f}" for x in frac) + " |",
            flush=True,
        )  # fmt: skip


def study(states: int, n_each: int) -> None:
    ms = models("paper", states)
    n = 5 * n_each
    print(
        f"\nThe paper's study: {n} realizations (5 speeds x {n_each}, 2 s), one thread per "
        "path\n\n| path | CPU (s) | CPU / 2 cores (s) | python/exact over path |\n|---|---|---|---|"
    )
    base = None
    for loop, aero in PATHS:
        coupled.DEFAULT_LOOP = loop
        rng = np.random.default_rng(1)
        batch = ms[aero].prepare_inputs(
            {"thickness": rng.normal(0.0016, 8e-5, n), "velocity": np.repeat(SPEEDS, n_each)}
        )
        c = time.process_time()
        ms[aero].march(batch)
        cpu = time.process_time() - c
        base = base or cpu
        print(f"| {loop}/{aero} | {cpu:.1f} | {cpu / 2:.1f} | {base / cpu:.2f} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fidelity", choices=["paper", "high", "both"], default="both")
    ap.add_argument("--states", type=int, default=24, help="rom_states (default 24)")
    ap.add_argument("--study", action="store_true", help="also the 25 000-realization study")
    args = ap.parse_args()
    mach = machine()
    print(f"{mach['name']}, {mach['isa']}, {mach['per_core']:.1f} GFLOP/s per core assumed")
    print(f"load average at start: {os.getloadavg()}")
    fids = ["paper", "high"] if args.fidelity == "both" else [args.fidelity]
    for fid in fids:
        table(fid, args.states, [1, 64, 500, 5000] if fid == "paper" else [1, 64, 500], mach)
    if args.study:
        study(args.states, 5000)
    print(f"\nload average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
