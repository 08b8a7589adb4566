"""The coupled time march: the compiled time loop against the Python step loop, side by side.

Run from the repository root::

    python examples/benchmarks/bench_march.py                  # paper and high fidelity (~3 min)
    python examples/benchmarks/bench_march.py --fidelity paper # the paper's lattice only
    python examples/benchmarks/bench_march.py --no-study       # skip the 25 000-run study
    python examples/benchmarks/bench_march.py --option aero=rom --option rom_states=20

In one process, for the two time loops of the default SIMD step kernel: ``compiled``
(:mod:`uq_deltawing.loop_kernel`, one compiled call per chunk, the default) and ``python``
(:func:`uq_deltawing.coupled._time_loop`, one BLAS product per tile and one kernel call
per step, the path before; set through ``coupled.DEFAULT_LOOP``), at batch 1, 8, 64, 500
and 5000 (2 s at 27 m/s): process CPU time per realization (one thread, so CPU time, which
the other work on a shared machine disturbs much less than the wall time), their ratio,
the flop count per sample-step (counted below from the model's sizes and the corrector
passes the compiled loop reports), the achieved GFLOP/s and the fraction of one core's
peak. Then the paper's Monte Carlo study, 5 speeds x 5000 realizations x 2 s, on two
threads (wall and CPU time) against its flop bound on two cores, and the peak RSS of a
batch of 5000 (child processes). ``--option key=value`` passes model options (numbers
and true/false are converted), e.g. a reduced-order aerodynamic model when it exists.

Peak: cores x GHz x 4 double lanes (AVX2; 8 with AVX-512) x 2 FMA units x 2 flops, with
the clock from ``lscpu`` (its maximum MHz, else BogoMIPS / 2, the TSC clock) and two FMA
units per core (Zen 2 and recent Intel cores); the assumption is printed.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import resource
import subprocess
import sys
import time
from typing import Any

import numpy as np
from uq_deltawing import coupled
from uq_deltawing.aero_step import DelayLineAero, step_form
from uq_deltawing.model import DeltaWingModel

LOOPS = ("compiled", "python")
FIDELITY = {
    "paper": {},
    "high": dict(n_out_of_plane=10, n_in_plane=50, n_chordwise=20, n_spanwise=20),
}
SPEEDS = [23.0, 25.0, 27.0, 29.0, 31.0]


def machine() -> dict[str, Any]:
    """Cores, clock, vector width and the double-precision peak per core (GFLOP/s)."""
    text = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    field = dict(
        (k.strip(), v.strip())
        for k, v in (ln.split(":", 1) for ln in text.splitlines() if ":" in ln)
    )
    flags = field.get("Flags", "").split()
    if "CPU max MHz" in field:
        ghz, how = float(field["CPU max MHz"]) / 1e3, "lscpu max MHz"
    else:
        ghz, how = float(field.get("BogoMIPS", "4000")) / 2e3, "BogoMIPS / 2 (TSC clock)"
    lanes = 8 if "avx512f" in flags else 4 if "avx2" in flags else 2
    fma = 2 if "fma" in flags else 1  # FMA units per core (assumed 2 where FMA exists)
    per_core = ghz * lanes * fma * 2.0
    return dict(
        name=field.get("Model name", "?"), cores=os.cpu_count() or 1, ghz=ghz, how=how,
        lanes=lanes, fma=fma, per_core=per_core,
        isa=" ".join(f for f in ("avx2", "fma", "avx512f") if f in flags),
    )  # fmt: skip


def parse_options(items: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items:
        key, _, text = item.partition("=")
        value: Any = text
        if text.lower() in ("true", "false"):
            value = text.lower() == "true"
        else:
            for kind in (int, float):
                try:
                    value = kind(text)
                    break
                except ValueError:
                    pass
        out[key.strip()] = value
    return out


def sizes(model: DeltaWingModel) -> dict[str, int]:
    """The sizes the flop count needs: modes, monomials, the product's shape."""
    n = model.structure.n_modes
    sa = step_form(model.aero, 0)
    r, m = sa.D.shape
    p = sa.MT.shape[1]
    return dict(n=n, mono=math.comb(n + 2, 3), pn=sa.p_new, r=r, m=m, p=p,
                delay=int(isinstance(sa, DelayLineAero)))  # fmt: skip


def flops(sz: dict[str, int], passes: float, nsub: float, loop: str) -> float:
    """Flops per sample and aerodynamic step.

    Aerodynamics: the product ``2 (p_new + r) (p + m)`` (compiled: the input columns are
    part of it) or ``2 (p_new + r) p`` plus the small products ``Bn u``, ``Cy new``,
    ``Cu u`` (python). Structure, per structural step (``nsub`` per aerodynamic step):
    ``passes + 2`` derivative evaluations (modifier, corrector passes, final value) of
    ``n (4n + 8) + n_mono (3 + 2n)`` flops each, and ``54 n + 10 n passes`` for the
    predictor, modifier, corrector updates, convergence tests and final value.
    """
    n, mono, pn, r, m, p = (sz[k] for k in ("n", "mono", "pn", "r", "m", "p"))
    if loop == "compiled":
        aero = 2 * (pn + r) * (p + m) + r + 2 * n
    else:
        aero = 2 * (pn + r) * p + 2 * pn * m + 2 * r * (pn + m) + r + 2 * n
    deriv = n * (4 * n + 8) + mono * (3 + 2 * n)
    struct = (passes + 2) * deriv + 54 * n + 10 * n * passes
    return aero + nsub * struct


def cpu_cost(model: DeltaWingModel, loop: str, n: int, reps: int, speeds=None, seed=0):
    """Best-of-reps process CPU time (s) of one evaluate() of n realizations, and the
    march result of the last call (for its steps and corrector passes)."""
    coupled.DEFAULT_LOOP = loop
    rng = np.random.default_rng(seed)
    speeds = speeds or [27.0]
    U = np.repeat(speeds, -(-n // len(speeds)))[:n]
    batch = model.prepare_inputs({"thickness": rng.normal(0.0016, 0.00008, n), "velocity": U})
    best = math.inf
    for _ in range(reps):
        t = time.process_time()
        res = model.march(batch)
        best = min(best, time.process_time() - t)
    return best, res


def per_step(res: coupled.MarchResult) -> tuple[float, float, float]:
    """Sample-steps, mean corrector passes per structural step, mean substeps."""
    steps = float(res.n_steps.sum())
    struct_steps = float((res.n_steps * res.substeps).sum())
    passes = res.corrector_passes.sum() / struct_steps if res.corrector_passes is not None else 0
    return steps, passes, struct_steps / steps


def table(name: str, model: DeltaWingModel, batches: list[int], mach: dict[str, Any]) -> None:
    sz = sizes(model)
    print(
        f"\n### {name}: {sz['n']} modes, product ({sz['pn']} + {sz['r']}) x {sz['p']}"
        f" (+{sz['m']} inputs)\n"
        "\n| batch | compiled (ms / realization) | python (ms / realization) | python / compiled "
        "| flop / sample-step (compiled / python) | corrector passes / step | GFLOP/s compiled "
        "/ python | fraction of one core's peak, compiled / python |\n|---|---|---|---|---|---|---|---|"
    )
    for b in batches:
        reps = 5 if b <= 8 else 2 if b <= 64 else 1
        cost = {}
        for loop in LOOPS:
            cost[loop], res = cpu_cost(model, loop, b, reps, seed=b)
            if loop == "compiled":
                steps, passes, nsub = per_step(res)
        f = {loop: flops(sz, passes, nsub, loop) for loop in LOOPS}
        gf = {loop: f[loop] * steps / cost[loop] / 1e9 for loop in LOOPS}
        print(
            f"| {b} | {cost['compiled'] / b * 1e3:.3f} | {cost['python'] / b * 1e3:.3f} | "
            f"{cost['python'] / cost['compiled']:.2f} | {f['compiled']:.0f} / {f['python']:.0f} | "
            f"{passes:.2f} | {gf['compiled']:.1f} / {gf['python']:.1f} | "
            f"{gf['compiled'] / mach['per_core']:.2f} / {gf['python'] / mach['per_core']:.2f} |",
            flush=True,
        )


def study(name: str, model: DeltaWingModel, n_each: int, mach: dict[str, Any]) -> None:
    """The paper's study: 5 speeds x n_each on two threads, both loops."""
    sz = sizes(model)
    n = 5 * n_each
    os.environ["UQCORE_DELTAWING_THREADS"] = "2"
    print(
        f"\n{name}: {n} realizations (5 speeds x {n_each}, 2 s each), "
        "2 threads (UQCORE_DELTAWING_THREADS=2)\n"
        "\n| loop | wall (s) | CPU (s) | CPU / 2 (s) | flop bound on 2 cores (s) | load |"
        "\n|---|---|---|---|---|---|"
    )
    walls = {}
    for loop in LOOPS:
        coupled.DEFAULT_LOOP = loop
        rng = np.random.default_rng(1)
        U = np.repeat(SPEEDS, n_each)
        batch = model.prepare_inputs({"thickness": rng.normal(0.0016, 8e-5, n), "velocity": U})
        t, c = time.perf_counter(), time.process_time()
        res = model.march(batch)
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        walls[loop] = wall
        if loop == "compiled":  # the flop count needs the compiled loop's pass count
            steps, passes, nsub = per_step(res)
            bound = flops(sz, passes, nsub, "compiled") * steps / (2 * mach["per_core"] * 1e9)
        print(
            f"| {loop} | {wall:.2f} | {cpu:.2f} | {cpu / 2:.2f} | {bound:.2f} | "
            f"{os.getloadavg()[0]:.2f} |",
            flush=True,
        )
    print(f"\npython / compiled (wall): {walls['python'] / walls['compiled']:.2f}")
    os.environ["UQCORE_DELTAWING_THREADS"] = "1"


def rss_child(loop: str, fidelity: str, n: int, options: dict[str, Any]) -> None:
    """(Child process) peak RSS after building the model, and after a batch of n."""
    model = DeltaWingModel(**FIDELITY[fidelity], **options)
    model.warm_up()
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    cpu_cost(model, loop, n, 1)
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"RSS {before:.0f} {after:.0f}")


def rss(fidelity: str, n: int, option_args: list[str]) -> None:
    print(f"\nPeak RSS, batch of {n} ({fidelity}), child processes:\n")
    for loop in LOOPS:
        cmd = [sys.executable, __file__, "--rss-child", loop, fidelity, str(n)]
        cmd += [a for o in option_args for a in ("--option", o)]
        out = subprocess.run(cmd, capture_output=True, text=True)
        got = re.search(r"RSS (\S+) (\S+)", out.stdout)
        if got is None:
            print(f"- {loop}: failed: {out.stderr.strip().splitlines()[-1:]}")
            continue
        print(f"- {loop}: {got[2]} MiB peak ({got[1]} MiB after building the model)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fidelity", choices=["paper", "high", "both"], default="both")
    ap.add_argument("--option", action="append", default=[], help="model option key=value")
    ap.add_argument("--no-study", action="store_true", help="skip the 25 000-realization study")
    ap.add_argument("--rss-child", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args()
    options = parse_options(args.option)
    if args.rss_child:
        loop, fid, n = args.rss_child
        rss_child(loop, fid, int(n), options)
        return
    mach = machine()
    print(
        f"{mach['name']}, {mach['cores']} cores, {mach['isa']}; assumed {mach['ghz']:.3f} GHz "
        f"({mach['how']}) x {mach['lanes']} lanes x {mach['fma']} FMA units x 2 = "
        f"{mach['per_core']:.1f} GFLOP/s per core (double)"
    )
    print(f"options: {options or 'defaults'}; load average at start: {os.getloadavg()}")
    fids = ["paper", "high"] if args.fidelity == "both" else [args.fidelity]
    for fid in fids:
        model = DeltaWingModel(**FIDELITY[fid], **options)
        for loop in LOOPS:  # build, compile, warm the caches
            cpu_cost(model, loop, 2, 1)
        batches = [1, 8, 64, 500, 5000] if fid == "paper" else [1, 8, 64, 500]
        table(f"{fid} fidelity", model, batches, mach)
        if fid == "paper" and not args.no_study:
            study("The paper's study", model, 5000, mach)
            rss(fid, 5000, args.option)
    print(f"\nload average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
