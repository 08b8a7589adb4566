"""The structural kernel of the compiled loop: version 1 against version 2, side by side.

Run from the repository root::

    python examples/benchmarks/bench_kernel.py                    # paper and high fidelity
    python examples/benchmarks/bench_kernel.py --fidelity paper --study

In one process, the compiled loop with its first structural kernel
(``loop_kernel.VERSION = 1``: loops over modes and monomials at run time, one pass over
the tile per term) and its second (``VERSION = 2``, the default: the substep generated
for the mode count, :mod:`uq_deltawing.struct_kernel`), each with the exact
vortex-lattice recursion and with ``aero = "rom"`` (``rom_states``), and the Python step
loop with the exact recursion as the baseline of the project's 3x goal. Process CPU time
per realization (2 s at 27 m/s, one thread), flops per sample-step (each kernel's own
derivative count; corrector passes as taken, not the masked lanes) and the fraction of
one core's peak (``bench_march.machine``). Then a profile per sample-step (``--profile``,
the default): the product, one derivative evaluation of each kernel and the passes of
version 2, timed alone on one tile of 64 samples with the model's matrices, times the
counts the loop reports (corrector lanes run and open, ``loop_kernel.STATS``); the rest
(input, end of step, commit, flags) is the loop's total minus these. ``--study``: the
paper's Monte Carlo, 5 speeds x 5000 x 2 s, one thread per path (halve for 2 cores).
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numba
import numpy as np
from bench_march import FIDELITY, SPEEDS, cpu_cost, machine, per_step, sizes
from uq_deltawing import coupled, loop_kernel
from uq_deltawing import struct_kernel as sk
from uq_deltawing.coupled import compact_cubic
from uq_deltawing.kernel_common import TILE
from uq_deltawing.loop_kernel import LOOP_FASTMATH
from uq_deltawing.model import DeltaWingModel

#: (loop, kernel version, aero) of each path
PATHS = (("python", 1, "exact"), ("compiled", 1, "exact"), ("compiled", 2, "exact"),
         ("compiled", 1, "rom"), ("compiled", 2, "rom"))  # fmt: skip


def label(path: tuple) -> str:
    loop, ver, aero = path
    return f"python/{aero}" if loop == "python" else f"v{ver}/{aero}"


def deriv_v1_flops(n: int) -> int:
    mono = math.comb(n + 2, 3)
    return n * (4 * n + 8) + mono * (3 + 2 * n)


def flops(sz: dict, passes: float, nsub: float, loop: str, ver: int) -> float:
    """Flops per sample-step (as ``bench_march.flops``, with each kernel's derivative)."""
    n, pn, r, m, p = (sz[k] for k in ("n", "pn", "r", "m", "p"))
    if loop == "compiled":
        aero = 2 * (pn + r) * (p + m) + r + 2 * n
    else:
        aero = 2 * (pn + r) * p + 2 * pn * m + 2 * r * (pn + m) + r + 2 * n
    deriv = sk.deriv_flops(n) if ver == 2 and n <= sk.MAX_MODES else deriv_v1_flops(n)
    return aero + nsub * ((passes + 2) * deriv + 54 * n + 10 * n * passes)


def run(model: DeltaWingModel, path: tuple, b: int, reps: int, seed: int):
    loop, ver, _ = path
    loop_kernel.VERSION = ver
    loop_kernel.STATS[:] = 0
    c, res = cpu_cost(model, loop, b, reps, seed=seed)
    return c, res, loop_kernel.STATS.copy() // max(reps, 1)


def table(fid: str, states: int, batches: list[int], mach: dict) -> dict:
    ms = {"exact": DeltaWingModel(**FIDELITY[fid]),
          "rom": DeltaWingModel(**FIDELITY[fid], aero="rom", rom_states=states)}  # fmt: skip
    for path in PATHS:  # build, compile, warm the caches
        run(ms[path[2]], path, 2, 1, 0)
    print(
        f"\n### {fid} fidelity (rom_states = {states})\n\n| batch | "
        + " | ".join(f"{label(p)} (ms)" for p in PATHS)
        + " | v1 / v2: exact, rom | python/exact over v2/exact, v2/rom | flop / sample-step"
        " | fraction of one core's peak |\n|" + "---|" * (len(PATHS) + 5)
    )
    keep = {}
    for b in batches:
        reps = 2 if b <= 64 else 1
        cost, fl = {}, {}
        for path in PATHS:
            c, res, st = run(ms[path[2]], path, b, reps, b)
            cost[path] = c
            steps, passes, nsub = per_step(res) if path[0] == "compiled" else (0, 0, 0)
            if path[0] == "compiled":
                fl[path] = flops(sizes(ms[path[2]]), passes, nsub, "compiled", path[1])
                keep[path] = (c / steps, st, passes, nsub, steps)
        py = PATHS[0]
        fl[py] = flops(sizes(ms["exact"]), *keep[PATHS[2]][2:4], "python", 1)
        frac = [fl[p] * steps / cost[p] / 1e9 / mach["per_core"] for p in PATHS]
        v2e, v2r = PATHS[2], PATHS[4]
        print(
            f"| {b} | " + " | ".join(f"{cost[p] / b * 1e3:.3f}" for p in PATHS)
            + f" | {cost[PATHS[1]] / cost[v2e]:.2f}, {cost[PATHS[3]] / cost[v2r]:.2f}"
            + f" | {cost[py] / cost[v2e]:.2f}, {cost[py] / cost[v2r]:.2f}"
            + " | " + " / ".join(f"{fl[p]:.0f}" for p in PATHS)
            + " | " + " / ".join(f"{x:.2f}" for x in frac) + " |",
            flush=True,
        )  # fmt: skip
    return {"models": ms, "keep": keep}


def _timer(fn, args, reps: int) -> float:
    fn(*args, 1)
    best = math.inf
    for _ in range(3):
        t = time.perf_counter()
        fn(*args, reps)
        best = min(best, time.perf_counter() - t)
    return best / reps


_J = dict(fastmath=LOOP_FASTMATH, error_model="numpy", _nrt=False)


@numba.njit(**_J)
def _rep_product(MT, H, w0, p, W, P, reps):
    for _ in range(reps):
        loop_kernel.product(MT, H, w0, p, W, P)


@numba.njit(**_J)
def _rep_product1(MT, H, w0, W, P, reps):
    for _ in range(reps):
        loop_kernel.product1(MT, H, w0, W, P)


@numba.njit(**_J)
def _rep_v1(z, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force, tmp, W, reps):
    for _ in range(reps):
        loop_kernel._deriv(z, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force, tmp, W)


@numba.njit(**_J)
def _rep_deriv(S, K, W, dims, reps):
    for _ in range(reps):
        sk.deriv(S, K, W, dims)


@numba.njit(**_J)
def _rep_predict(S, Fl, K, W, dims, reps):
    for _ in range(reps):
        sk.predict(S, Fl, K, W, dims)


@numba.njit(**_J)
def _rep_correct(S, Fl, K, W, dims, reps):
    for _ in range(reps):
        sk.correct(S, Fl, K, -1.0, W, dims)  # tol < 0: never converges, every lane runs


@numba.njit(**_J)
def _rep_finish(S, Fl, K, W, dims, reps):
    for _ in range(reps):
        sk.finish(S, Fl, K, W, dims)


def profile(fid: str, got: dict) -> None:
    """Per sample-step: the parts timed alone on one tile, times the loop's counts."""
    ms, keep = got["models"], got["keep"]
    n = ms["exact"].structure.n_modes
    tri, coef = compact_cubic(ms["exact"].structure.cubic)
    rng = np.random.default_rng(0)
    T, W = TILE, TILE
    reps = 4000 if n <= 4 else 100
    small = lambda *s: 1e-3 * rng.standard_normal(s)  # noqa: E731
    z, G0, KL, CL = small(2 * n, T), small(n, T), small(n, T), small(n, T)
    Dq, Dv = small(n, n), small(n, n)
    GH, GHU, S2 = small(T), small(T), small(T)
    f, force, tmp = np.empty((2 * n, T)), np.empty((n, T)), np.empty((n, T))
    d1 = _timer(_rep_v1, (z, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force, tmp, W), reps)
    d1_lin = _timer(_rep_v1, (z, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri[:0], coef[:0], f, force,
                              tmp, W), reps)  # fmt: skip
    gen = n <= sk.MAX_MODES  # v2 falls back to v1 above it
    d2 = pr = co = fi = math.nan
    if gen:
        lay = sk.layout(n)
        S = small(lay["rows"] * T)
        Fl = np.ones(len(sk.FLAG_ROWS) * T, dtype=np.bool_)
        K = sk.constants(Dq, Dv, coef)
        dims = (0.0,) * n
        d2 = _timer(_rep_deriv, (S, K, W, dims), reps)
        pr = _timer(_rep_predict, (S, Fl, K, W, dims), reps)
        co = _timer(_rep_correct, (S, Fl, K, W, dims), reps)
        fi = _timer(_rep_finish, (S, Fl, K, W, dims), reps)
    print(
        f"\nProfile, {fid} fidelity ({n} modes, {len(tri)} monomials), one tile of {W}, "
        f"per sample (ns): v1 derivative {d1 / W * 1e9:.1f} (linear part and load "
        f"{d1_lin / W * 1e9:.1f}, cubic {(d1 - d1_lin) / W * 1e9:.1f}); v2 derivative "
        f"{d2 / W * 1e9:.1f}, predictor pass {pr / W * 1e9:.1f}, corrector pass "
        f"{co / W * 1e9:.1f}, final pass {fi / W * 1e9:.1f}\n"
        "\n| path | total (ns / sample-step) | product | derivatives | corrector lanes "
        "masked | rest | substeps / step | passes / substep (open) | lanes run / open |"
        "\n|---|---|---|---|---|---|---|---|---|"
    )
    for aero in ("exact", "rom"):
        sa = coupled.step_form(ms[aero].aero, 0)
        pn = int(sa.p_new)
        n_blk = int(sa.L) if isinstance(sa, coupled.DelayLineAero) else 1
        m_u = sa.Bn.shape[1]
        p = n_blk * pn
        MT = small(pn + sa.D.shape[0], p + m_u)
        H = small(T, 2 * p + m_u)
        P = np.empty((MT.shape[0], T))
        prod1 = _timer(_rep_product, (MT, H, 0, p, W, P), max(1, reps // 10)) / W
        prod2 = prod1
        if n_blk == 1 and gen:  # v2: one padded run (loop_kernel.product1)
            Jp = -(-MT.shape[1] // loop_kernel.PAD) * loop_kernel.PAD
            MTp = np.ascontiguousarray(np.pad(MT, ((0, 0), (0, Jp - MT.shape[1]))))
            Hp = small(T, pn + Jp)
            prod2 = _timer(_rep_product1, (MTp, Hp, pn, W, P), max(1, reps // 10)) / W
        for ver in (1, 2):
            prod = prod1 if ver == 1 else prod2
            per, _, passes, nsub, steps = keep["compiled", ver, aero]
            st = keep["compiled", 2, aero][1]  # lane counts (v2 counts them; v1 the same)
            run_ = st[0] / max(st[2], 1)  # corrector lanes run per Hamming substep
            open_ = st[1] / max(st[2], 1)
            if not gen:  # not counted (v1 code): the passes taken, a lower bound
                run_ = open_ = passes
            if ver == 1 or not gen:
                der = nsub * (2 + run_) * d1 / W
                masked = nsub * (run_ - open_) * d1 / W
            else:
                der = nsub * (pr + run_ * co + fi) / W
                masked = nsub * (run_ - open_) * co / W
            rest = per - prod - der
            print(
                f"| v{ver}/{aero} | {per * 1e9:.0f} | {prod * 1e9:.0f} | {der * 1e9:.0f} | "
                f"{masked * 1e9:.0f} | {rest * 1e9:.0f} | {nsub:.2f} | {run_:.2f} ({open_:.2f}) "
                f"| {st[0]} / {st[1]} |",
                flush=True,
            )


def study(states: int, n_each: int) -> None:
    ms = {"exact": DeltaWingModel(), "rom": DeltaWingModel(aero="rom", rom_states=states)}
    n = 5 * n_each
    print(
        f"\nThe paper's study: {n} realizations (5 speeds x {n_each}, 2 s), one thread per "
        "path\n\n| path | CPU (s) | CPU / 2 cores (s) | python/exact over path | load |"
        "\n|---|---|---|---|---|"
    )
    base = None
    for path in PATHS:
        loop, ver, aero = path
        coupled.DEFAULT_LOOP = loop
        loop_kernel.VERSION = ver
        rng = np.random.default_rng(1)
        batch = ms[aero].prepare_inputs(
            {"thickness": rng.normal(0.0016, 8e-5, n), "velocity": np.repeat(SPEEDS, n_each)}
        )
        c = time.process_time()
        ms[aero].march(batch)
        cpu = time.process_time() - c
        base = base or cpu
        print(
            f"| {label(path)} | {cpu:.1f} | {cpu / 2:.1f} | {base / cpu:.2f} | "
            f"{os.getloadavg()[0]:.1f} |",
            flush=True,
        )
    loop_kernel.VERSION = 2


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fidelity", choices=["paper", "high", "both"], default="both")
    ap.add_argument("--states", type=int, default=24, help="rom_states (default 24)")
    ap.add_argument("--study", action="store_true", help="also the 25 000-realization study")
    ap.add_argument("--batches", type=int, nargs="*", help="batch sizes (default per fidelity)")
    args = ap.parse_args()
    mach = machine()
    print(f"{mach['name']}, {mach['isa']}, {mach['per_core']:.1f} GFLOP/s per core assumed")
    print(f"load average at start: {os.getloadavg()}")
    fids = ["paper", "high"] if args.fidelity == "both" else [args.fidelity]
    for fid in fids:
        default = [64, 500, 5000] if fid == "paper" else [64, 500]
        got = table(fid, args.states, args.batches or default, mach)
        profile(fid, got)
    if args.study:
        study(args.states, 5000)
    print(f"\nload average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
