"""The recommended high-fidelity march against another commit, side by side in one run.

Run from the repository root::

    python examples/benchmarks/bench_hf_against.py --before main --rounds 3

10 out-of-plane / 50 in-plane modes, 400 rings, ``aero = "rom"`` (24 states), version 2,
``substep_load = "linear"``, ``omega_dt_max = 0.5``, ``max_subiterations = 0`` (PMECME), a
batch of 64 realizations x 2 s at 27 m/s and over the studies' five speeds 23-31 m/s (as
``bench_kernel.py --fidelity high --cost 3``). The commit ``--before`` is extracted with
``git archive`` into a temporary folder and runs in a child process; the working tree
runs in another; both build the model once, then take turns (each case, each side, in
every round), so a shared machine's load falls on both alike. Process CPU time of one
march, best of the rounds; the results of the two sides are compared bit for bit.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_end_of_step import export_tree

#: The child: builds the model, then times one march per line read ("27" or "all").
WORKER = r"""
import json, sys
sys.path.insert(0, "examples/benchmarks")
import numpy as np
from bench_march import FIDELITY, cpu_cost, per_step
from uq_deltawing.model import DeltaWingModel
m = DeltaWingModel(**FIDELITY["high"], aero="rom", rom_states=24, substep_load="linear",
                   omega_dt_max=0.5, subiteration_tol=1e-30, max_subiterations=0)
cpu_cost(m, "compiled", 2, 1)
print("ready", flush=True)
for line in sys.stdin:
    speeds = [27.0] if line.strip() == "27" else [23.0, 25.0, 27.0, 29.0, 31.0]
    c, res = cpu_cost(m, "compiled", 64, 1, speeds=speeds, seed=64)
    steps, _, nsub = per_step(res)
    digest = [float(np.sum(res.rms_tip)), float(np.sum(np.abs(res.final_state)))]
    state = res.final_state.tobytes().hex()
    print(json.dumps([c / 64 * 1e3, c / steps * 1e9, nsub, digest, state]), flush=True)
"""

CASES = {"27": "27 m/s", "all": "23-31 m/s"}


def _worker(root: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(root), str(root / "plugins")]))
    return subprocess.Popen([sys.executable, "-c", WORKER], cwd=root, env=env, text=True,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--before", default="main", help="git commit to compare against")
    ap.add_argument("--rounds", type=int, default=3, help="rounds, best of each (default 3)")
    args = ap.parse_args()
    here = Path.cwd()
    rev = subprocess.run(["git", "rev-parse", "--short", args.before], capture_output=True,
                         text=True, check=True).stdout.strip()  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        export_tree(rev, Path(tmp))
        sides = {f"before ({rev})": _worker(Path(tmp)), "after (working tree)": _worker(here)}
        for name, p in sides.items():
            assert p.stdout is not None and p.stdout.readline().strip() == "ready", name
        best: dict[tuple[str, str], list] = {}
        for _ in range(args.rounds):
            for case in CASES:
                for name, p in sides.items():
                    assert p.stdin is not None and p.stdout is not None
                    p.stdin.write(case + "\n")
                    p.stdin.flush()
                    got = json.loads(p.stdout.readline())
                    if got[0] < best.get((case, name), [math.inf])[0]:
                        best[case, name] = got
        for p in sides.values():
            assert p.stdin is not None
            p.stdin.close()
            p.wait()
    print(f"\nHigh fidelity, PMECME, rom 24, batch 64 x 2 s, {args.rounds} rounds, best of each "
          f"(load {os.getloadavg()[0]:.1f})\n\n| side | speeds | substeps / step | "
          "ns / sample-step | ms / realization | core-minutes, 25 000 x 2 s |\n"
          "|---|---|---|---|---|---|")  # fmt: skip
    for (case, name), (ms, ns, nsub, _, _) in sorted(best.items()):
        print(
            f"| {name} | {CASES[case]} | {nsub:.2f} | {ns:.0f} | {ms:.2f} | "
            f"{ms * 25000 / 6e4:.2f} |"
        )
    for case in CASES:
        a, b = (best[case, name] for name in sides)
        print(
            f"{CASES[case]}: after / before {b[0] / a[0]:.3f}; final states "
            f"{'bit-identical' if a[4] == b[4] else 'differ'} (sums {a[3]} / {b[3]})"
        )
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
