"""The paper-fidelity march (v2/rom) against another commit, in several processes per side.

Run from the repository root::

    python examples/benchmarks/bench_rom_against.py --against 76d50af --procs 4

``aero = "rom"``, 24 states, the compiled loop (version 2), one thread, 2 s at 27 m/s, at
batches 1, 64, 500 and 5000. The plugins of ``--against`` (and of ``--after``, else the
working tree) are exported with ``git archive``; then ``--procs`` rounds, each starting
one fresh child process per side, the side that goes first alternating from round to
round. A process's placement in memory moved a side by 6-8 % before (docs/performance.md,
"The rest, three small cuts"), so one process per side cannot judge a cut of a few
per cent: each side is summarized over its processes by the best and the median of the
processes' own best (process CPU time, the best of a few marches in each). Every child
also marches 150 samples (N(1.6, 0.08) mm, 23-45 m/s, 2 s) and reports a digest of their
``rms_tip`` and final states, compared between the sides bit for bit.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import sys
import tempfile
from pathlib import Path

from bench_end_of_step import ROOT, child_result, export

BATCHES = (1, 64, 500, 5000)
#: 2598 flops per sample-step at 41.6 GFLOP/s (docs/performance.md, "The paper-fidelity
#: loop against its flop bound").
FLOP_BOUND_NS = 62.5


def child(batches: tuple[int, ...] = BATCHES) -> None:
    """Time v2/rom with the uq_deltawing on sys.path at ``batches``; print one JSON line."""
    sys.path.insert(0, str(Path(__file__).parent))
    import numpy as np
    from bench_march import cpu_cost, per_step
    from uq_deltawing import loop_kernel
    from uq_deltawing.model import DeltaWingModel

    loop_kernel.VERSION = 2
    rom = DeltaWingModel(aero="rom", rom_states=24)
    rng = np.random.default_rng(150)
    check = rom.prepare_inputs(
        {"thickness": rng.normal(0.0016, 8e-5, 150), "velocity": rng.uniform(23.0, 45.0, 150)}
    )
    cpu_cost(rom, "compiled", 2, 1)  # compile or load, warm
    res = rom.march(check)
    digest = hashlib.sha256(res.rms_tip.tobytes() + res.final_state.tobytes()).hexdigest()
    out: dict = {"digest": digest[:16]}
    for b in batches:
        reps = 6 if b == 1 else 4 if b <= 64 else 3 if b <= 500 else 2
        c, res = cpu_cost(rom, "compiled", b, reps, seed=b)
        out[f"{b} ns"] = c / per_step(res)[0] * 1e9
        if b == 1:
            out["1 ms"] = c * 1e3
    out["load"] = os.getloadavg()[0]
    print(json.dumps(out), flush=True)


def tree(rev: str, dest: Path) -> Path:
    """The plugins of commit ``rev`` exported under ``dest``, or ``rev`` itself if it is a
    plugins folder (kept, with its compiled cache, from one run to the next)."""
    return Path(rev).resolve() if Path(rev).is_dir() else export(rev, dest)


def run_child(plugins: Path, batches: str = "") -> dict:
    return child_result(__file__, plugins, ["--batches", batches] if batches else [])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--against", default="HEAD", help="the commit (or plugins folder) of 'before'")
    ap.add_argument("--after", default="", help="the same of 'after' (the working tree)")
    ap.add_argument("--procs", type=int, default=4, help="child processes per side")
    ap.add_argument("--batches", default="", help="comma-separated batches (default 1,64,500,5000)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    batches = tuple(int(b) for b in args.batches.split(",")) if args.batches else BATCHES
    if args.child:
        child(batches)
        return
    print(f"load average at start: {os.getloadavg()}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"before": tree(args.against, Path(tmp) / "before"),
                 "after": tree(args.after, Path(tmp) / "after") if args.after else ROOT / "plugins"}  # fmt: skip
        for plugins in trees.values():  # compile each tree once (numba's cache), untimed
            run_child(plugins, args.batches)
        runs: dict[str, list[dict]] = {"before": [], "after": []}
        names = list(trees)
        for i in range(args.procs):
            for name in names if i % 2 == 0 else names[::-1]:
                runs[name].append(run_child(trees[name], args.batches))
                print(name, json.dumps(runs[name][-1]), flush=True)
    loads = [r["load"] for side in runs.values() for r in side]
    print(f"\nv2/rom 24, before = {args.against}, after = {args.after or 'the working tree'}; "
          f"{args.procs} processes per side, alternating; load average "
          f"{min(loads):.1f}-{max(loads):.1f}; flop bound {FLOP_BOUND_NS} ns\n")  # fmt: skip
    print("| batch | before: best, median (ns / sample-step) | after: best, median "
          "| before / after (best) | after / flop bound (best) |\n|---|---|---|---|---|")  # fmt: skip
    for b in batches:
        key = f"{b} ns"
        bb, aa = ([r[key] for r in runs[s]] for s in ("before", "after"))
        print(f"| {b} | {min(bb):.1f}, {statistics.median(bb):.1f} | {min(aa):.1f}, "
              f"{statistics.median(aa):.1f} | {min(bb) / min(aa):.3f} | "
              f"{min(aa) / FLOP_BOUND_NS:.2f} |")  # fmt: skip
    if 1 in batches:
        bb, aa = ([r["1 ms"] for r in runs[s]] for s in ("before", "after"))
        print(
            f"\nbatch 1, ms / realization: before {min(bb):.3f}, after {min(aa):.3f}; "
            f"medians {statistics.median(bb):.3f}, {statistics.median(aa):.3f}"
        )
    dig = {s: {r["digest"] for r in runs[s]} for s in runs}
    same = len(dig["before"]) == 1 and dig["before"] == dig["after"]
    print(f"150 samples at 23-45 m/s, rms_tip and final states: "
          f"{'bit-identical' if same else 'DIFFER'} ({dig})")  # fmt: skip
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
