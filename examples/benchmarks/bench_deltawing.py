"""Cost of the full delta-wing model (coupled time march), per realization.

Run from the repository root::

    python examples/benchmarks/bench_deltawing.py          # batch sizes and growth (~2 min)
    python examples/benchmarks/bench_deltawing.py --full   # plus the paper's 25 000 runs
    python examples/benchmarks/bench_deltawing.py --full --threads=2   # ... on 2 threads
    python examples/benchmarks/bench_deltawing.py --cpu    # process CPU time, not wall

Prints, side by side in one run, for the SIMD step kernel (the default, model option
``kernel="simd"``, in the default compiled time loop since 2026-12-18; the loops
themselves are compared by ``bench_march.py``) and its per-sample scalar reference
(``kernel="scalar"``, in the Python step loop): the
per-realization cost at batch 1, 100 and 5000 (2 s at 27 m/s, defaults: 3/10 modes, 100
rings, 3-chord wake), the paper's study of 5 speeds x 5000 thicknesses (``--full``), and
the cost growth relative to the default with 10/50 modes and with a 20 x 20 (400-ring)
lattice. Single process, one BLAS thread (the model's default); the machine is shared, so
the load average is printed with the numbers (``--cpu`` times with the process's CPU time,
which a loaded machine disturbs much less than the wall time; the thread table stays wall).
"""

from __future__ import annotations

import os
import resource
import sys
import time

import numpy as np
from uq_deltawing.model import DeltaWingModel

KERNELS = ("simd", "scalar")


def models(**options) -> dict[str, DeltaWingModel]:
    """The model with each step kernel, built and compiled."""
    out = {k: DeltaWingModel(kernel=k, **options) for k in KERNELS}
    for m in out.values():
        cost(m, 2)
    return out


def both(pair: dict[str, DeltaWingModel], n: int, reps: int = 1) -> tuple[float, float]:
    """Best-of-``reps`` wall (s) with the simd and the scalar kernel, interleaved."""
    walls: dict[str, list[float]] = {k: [] for k in KERNELS}
    for r in range(reps):
        for name in KERNELS:
            walls[name].append(cost(pair[name], n, seed=r))
    return min(walls["simd"]), min(walls["scalar"])


def cost(model: DeltaWingModel, n: int, speeds: list[float] | None = None, seed: int = 0) -> float:
    """Wall time (s), or CPU time with ``--cpu``, of one evaluate() call on n realizations."""
    rng = np.random.default_rng(seed)
    speeds = speeds or [27.0]
    U = np.repeat(speeds, int(np.ceil(n / len(speeds))))[:n]
    inputs = {"thickness": rng.normal(0.0016, 0.00008, n), "velocity": U}
    clock = time.process_time if "--cpu" in sys.argv and threads() == 1 else time.perf_counter
    t = clock()
    model.evaluate(inputs)
    return clock() - t


def threads() -> int:
    return int(os.environ.get("UQCORE_DELTAWING_THREADS", "1"))


def main() -> None:
    full = "--full" in sys.argv
    full_threads = next((int(a.split("=")[1]) for a in sys.argv if a.startswith("--threads=")), 1)
    print(f"load average at start: {os.getloadavg()}")
    pair = models()  # build the model, compile the kernels
    base = pair["simd"]
    print(
        "\n| batch | simd (ms / realization) | scalar (ms / realization) | scalar / simd |"
        "\n|---|---|---|---|"
    )
    for n in (1, 100, 5000):
        simd, sca = both(pair, n, reps=5 if n == 1 else 1)
        print(
            f"| {n} | {simd / n * 1e3:.3f} | {sca / n * 1e3:.3f} | {sca / simd:.2f} |", flush=True
        )
    print(
        "\n| threads (UQCORE_DELTAWING_THREADS) | batch 5000 wall (s) | per realization (ms) "
        "| speed-up |\n|---|---|---|---|"
    )
    walls = {}
    for th in (1, 2):
        os.environ["UQCORE_DELTAWING_THREADS"] = str(th)
        walls[th] = cost(base, 5000, seed=th)
        print(
            f"| {th} | {walls[th]:.3f} | {walls[th] / 5:.3f} | {walls[1] / walls[th]:.2f} |",
            flush=True,
        )
    os.environ["UQCORE_DELTAWING_THREADS"] = "1"
    if full:
        for name in KERNELS:
            os.environ["UQCORE_DELTAWING_THREADS"] = str(full_threads)
            t = time.perf_counter()
            wall = cost(pair[name], 25000, speeds=[23.0, 25.0, 27.0, 29.0, 31.0])
            os.environ["UQCORE_DELTAWING_THREADS"] = "1"
            rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            print(
                f"\n{name}: 25 000 realizations (5 speeds x 5000, 2 s each, "
                f"{full_threads} thread(s)): {wall:.1f} s wall, {wall / 25000 * 1e3:.3f} ms "
                f"each, peak RSS {rss:.0f} MiB (total with setup {time.perf_counter() - t:.1f} s)"
                f", load {os.getloadavg()[0]:.2f}",
                flush=True,
            )
    n = 200
    ref, ref_sc = both(pair, n)
    print(
        "\n| configuration | simd (ms) | ratio to default | scalar (ms) | ratio | scalar / simd |"
        "\n|---|---|---|---|---|---|"
    )
    print(
        f"| default 3/10 modes, 10x10 rings | {ref / n * 1e3:.3f} | 1.00 | "
        f"{ref_sc / n * 1e3:.3f} | 1.00 | {ref_sc / ref:.2f} |"
    )
    for name, kw in {
        "10/50 modes": dict(n_out_of_plane=10, n_in_plane=50),
        "400 rings (20x20)": dict(n_chordwise=20, n_spanwise=20),
        "10/50 modes and 400 rings": dict(
            n_out_of_plane=10, n_in_plane=50, n_chordwise=20, n_spanwise=20
        ),
    }.items():
        simd, sca = both(models(**kw), n)
        print(
            f"| {name} | {simd / n * 1e3:.3f} | {simd / ref:.2f} | {sca / n * 1e3:.3f} | "
            f"{sca / ref_sc:.2f} | {sca / simd:.2f} |",
            flush=True,
        )
    print(f"\nload average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
