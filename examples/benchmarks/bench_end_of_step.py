"""The compiled loop's bookkeeping against an earlier commit, side by side in one run.

Run from the repository root::

    python examples/benchmarks/bench_end_of_step.py --against e6f28ab
    python examples/benchmarks/bench_end_of_step.py --against e6f28ab --after HEAD --study

The plugin sources of the commit ``--against`` are exported (``git archive``) to a
temporary folder (and those of ``--after``, else the working tree is "after"); child
processes then time the paper-fidelity march with the two trees in turn, ``--rounds`` times each (best of
the rounds): ``v2/rom`` (``aero = "rom"``, 24 states, the default structural kernel) at
batches 1, 64, 500 and 5000, ``v2/exact`` (the exact lattice recursion, the default) and
the Python step loop with the SIMD kernel (``python/exact``) at batch 5000; process CPU
time of one thread per realization, 2 s at 27 m/s. ``--study``: also the paper's study
(5 speeds x 5000 x 2 s, ``v2/rom``, one thread). Each child prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BATCHES = (1, 64, 500, 5000)


def child(study: bool) -> None:
    """Time the paths with the uq_deltawing on sys.path; print one JSON line."""
    sys.path.insert(0, str(Path(__file__).parent))
    import numpy as np
    from bench_march import SPEEDS, cpu_cost, per_step
    from uq_deltawing import coupled, loop_kernel
    from uq_deltawing.model import DeltaWingModel

    rom = DeltaWingModel(aero="rom", rom_states=24)
    exact = DeltaWingModel()
    out: dict[str, float] = {}
    for label, model, loop, batches in (
        ("v2/rom", rom, "compiled", BATCHES),
        ("v2/exact", exact, "compiled", (5000,)),
        ("python/exact", exact, "python", (5000,)),
    ):
        loop_kernel.VERSION = 2
        cpu_cost(model, loop, 2, 1)  # compile, warm
        for b in batches:
            reps = 5 if b == 1 else 2 if b <= 64 else 1
            c, res = cpu_cost(model, loop, b, reps, seed=b)
            out[f"{label} {b}"] = c / b * 1e3
            if loop == "compiled":
                out[f"{label} {b} ns"] = c / per_step(res)[0] * 1e9
    if study:
        coupled.DEFAULT_LOOP = "compiled"
        n_each = 5000
        rng = np.random.default_rng(1)
        batch = rom.prepare_inputs(
            {"thickness": rng.normal(0.0016, 8e-5, 5 * n_each),
             "velocity": np.repeat(SPEEDS, n_each)}
        )  # fmt: skip
        c = time.process_time()
        rom.march(batch)
        out["study"] = time.process_time() - c
    out["load"] = os.getloadavg()[0]
    print(json.dumps(out), flush=True)


def export_tree(rev: str, dest: Path, *paths: str) -> Path:
    """The tree of commit ``rev`` (only ``paths``, if given) under the folder ``dest``."""
    dest.mkdir(exist_ok=True)
    data = subprocess.run(["git", "-C", str(ROOT), "archive", rev, *paths],
                          capture_output=True, check=True).stdout  # fmt: skip
    tar = dest / "tree.tar"
    tar.write_bytes(data)
    with tarfile.open(tar) as t:
        t.extractall(dest, filter="data")
    tar.unlink()
    return dest


def export(rev: str, dest: Path) -> Path:
    """The ``plugins`` folder of commit ``rev`` under the new folder ``dest``."""
    dest.mkdir()
    return export_tree(rev, dest, "plugins") / "plugins"


def child_result(script: str, plugins: Path, extra: list[str]) -> dict:
    """Run ``script --child *extra`` on one thread with ``plugins`` imported, and return
    the JSON of its last line (the child's measurements)."""
    env = dict(os.environ, PYTHONPATH=f"{ROOT}{os.pathsep}{plugins}",
               UQCORE_DELTAWING_THREADS="1")  # fmt: skip
    args = [sys.executable, script, "--child", *extra]
    got = subprocess.run(args, env=env, capture_output=True, text=True, check=True)
    return json.loads(got.stdout.strip().splitlines()[-1])


def run_child(plugins: Path, study: bool) -> dict[str, float]:
    return child_result(__file__, plugins, ["--study"] if study else [])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--against", default="HEAD", help="the commit of 'before'")
    ap.add_argument("--after", default="", help="the commit of 'after' (the working tree)")
    ap.add_argument("--rounds", type=int, default=2, help="before/after rounds (best of)")
    ap.add_argument("--study", action="store_true", help="also the 25 000-realization study")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.study)
        return
    print(f"load average at start: {os.getloadavg()}")
    with tempfile.TemporaryDirectory() as tmp:
        after = export(args.after, Path(tmp) / "after") if args.after else ROOT / "plugins"
        trees = {"before": export(args.against, Path(tmp) / "before"), "after": after}
        best: dict[str, dict[str, float]] = {"before": {}, "after": {}}
        loads = []
        for _ in range(args.rounds):
            for name, plugins in trees.items():
                got = run_child(plugins, args.study)
                loads.append(got.pop("load"))
                for k, v in got.items():
                    best[name][k] = min(best[name].get(k, float("inf")), v)
    keys = list(best["after"])
    print(f"\nbefore = {args.against}, after = {args.after or 'the working tree'}; best of "
          f"{args.rounds} rounds; load average {min(loads):.1f}-{max(loads):.1f}\n")  # fmt: skip
    print(
        "| path, batch | before (ms / realization) | after | before / after "
        "| after (ns / sample-step) |\n|---|---|---|---|---|"
    )
    for k in keys:
        if k.endswith(" ns") or k == "study":
            continue
        b, a = best["before"][k], best["after"][k]
        ns = best["after"].get(k + " ns")
        print(f"| {k} | {b:.3f} | {a:.3f} | {b / a:.2f} | "
              + (f"{ns:.0f}" if ns is not None else "-") + " |")  # fmt: skip
    if "study" in best["after"]:
        b, a = best["before"]["study"], best["after"]["study"]
        print(f"| study 5 x 5000 x 2 s, v2/rom (s CPU) | {b:.2f} | {a:.2f} | {b / a:.2f} | - |")


if __name__ == "__main__":
    main()
