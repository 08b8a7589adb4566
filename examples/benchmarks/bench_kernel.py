"""The structural kernel of the compiled loop: version 1 against version 2, side by side.

Run from the repository root::

    python examples/benchmarks/bench_kernel.py                    # paper and high fidelity
    python examples/benchmarks/bench_kernel.py --fidelity paper --study
    python examples/benchmarks/bench_kernel.py --fidelity paper --no-table --study --threads 2
    python examples/benchmarks/bench_kernel.py --fidelity high --no-table --tolerances 8
    python examples/benchmarks/bench_kernel.py --fidelity high --no-table --step-bound 6
    python examples/benchmarks/bench_kernel.py --fidelity high --no-table --step-bound 6 \
        --substep-load hold
    python examples/benchmarks/bench_kernel.py --fidelity high --no-table --cost 3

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
paper's Monte Carlo, 5 speeds x 5000 x 2 s, one thread per path (halve for 2 cores;
``--threads 2``: the version-2 paths on two threads, with their wall time).
``--tolerances N``: the corrector passes against ``rms_tip``'s change, N realizations per
speed over the studies' speeds, for tolerances from 1e-10 to 1e-4 and one or two fixed
passes, then three of them side by side at 27 m/s. Above ``struct_kernel.MAX_MODES``
modes version 2 is version 1's loop with the blocked derivative of
:mod:`uq_deltawing.cubic_kernel`, which the profile times in its place.
``--step-bound N``: ``rms_tip``'s change and the cost against ``omega_dt_max`` (0.25 to
0.7) with four corrector settings (1e-6, 1e-4, one fixed pass and none, PMECME), N
plates per speed and the two at +-3 sigma; ``--substep-load`` the model option
``substep_load`` of that table (default ``"linear"``, the model's, with one row more:
0.0625; ``hold`` the former default); then six variants side by side at 27 m/s.
``--cost R``: the former default (hold), the default (linear), one fixed corrector pass
and none (``max_subiterations = 0``, PMECME) at the bounds 0.5 and 0.6 side by side, R
rounds, at 27 m/s and over the five speeds.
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
from uq_deltawing import cubic_kernel as ck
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
    if ver == 1:
        deriv = deriv_v1_flops(n)
    else:  # generated passes, or above MAX_MODES the blocked product (cubic_kernel)
        deriv = sk.deriv_flops(n) if n <= sk.MAX_MODES else ck.deriv_flops(n, padding=False)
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
    """Best of three of the process CPU time of ``fn(*args, reps)``, per rep (CPU time,
    as the totals: on a shared machine the wall time counts the other jobs too)."""
    fn(*args, 1)
    best = math.inf
    for _ in range(3):
        t = time.process_time()
        fn(*args, reps)
        best = min(best, time.process_time() - t)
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
def _rep_product_lanes(MB, nJ, H, Hn, d0, W, reps):
    for _ in range(reps):
        loop_kernel.product_lanes(MB, nJ, H, Hn, d0, W)


@numba.njit(**_J)
def _rep_v1(z, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force, tmp, W, reps):
    for _ in range(reps):
        loop_kernel._deriv(z, G0, Dq, Dv, GH, GHU, KL, CL, S2, tri, coef, f, force, tmp, W)


@numba.njit(**_J)
def _rep_blocked(z, G0, GH, GHU, KL, CL, S2, C, pi, ti, lj, Pw, Fw, f, force, W, reps):
    for _ in range(reps):
        ck.deriv(z, G0, GH, GHU, KL, CL, S2, C, pi, ti, lj, Pw, Fw, f, force, W)


@numba.njit(**_J)
def _rep_deriv(S, K, W, dims, reps):
    for _ in range(reps):
        sk.deriv(S, K, W, dims)


@numba.njit(**_J)
def _rep_predict(S, Fl, K, W, dims, reps):
    for _ in range(reps):
        sk.predict(S, Fl, K, W, dims, 0)


@numba.njit(**_J)
def _rep_correct(S, Fl, K, W, dims, reps):
    for _ in range(reps):
        sk.correct(S, Fl, K, -1.0, W, dims)  # tol < 0: never converges, every lane runs


@numba.njit(**_J)
def _rep_finish(S, Fl, K, W, dims, every, reps):
    for _ in range(reps):
        sk.finish(S, Fl, K, W, dims, 0, every)


def profile(fid: str, got: dict, mach: dict) -> None:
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
    gen = n <= sk.MAX_MODES  # above it v2 is v1's loop with the blocked derivative
    d2 = pr = co = fi = fi_m = math.nan
    if not gen:
        C, pi, ti, lj = ck.plan(Dq, Dv, tri, coef)
        Pw, Fw = ck.scratch(n)
        d2 = _timer(_rep_blocked, (z, G0, GH, GHU, KL, CL, S2, C, pi, ti, lj, Pw, Fw, f, force,
                                   W), reps)  # fmt: skip
    if gen:
        lay = sk.layout(n)
        S = small(lay["rows"] * T)
        Fl = np.ones(len(sk.FLAG_ROWS) * T, dtype=np.bool_)
        K = sk.constants(Dq, Dv, coef)
        dims = (0.0,) * n
        d2 = _timer(_rep_deriv, (S, K, W, dims), reps)
        pr = _timer(_rep_predict, (S, Fl, K, W, dims), reps)
        co = _timer(_rep_correct, (S, Fl, K, W, dims), reps)
        fi = _timer(_rep_finish, (S, Fl, K, W, dims, True), reps)  # renamed (one substep)
        fi_m = _timer(_rep_finish, (S, Fl, K, W, dims, False), reps)  # the masked shift
    d2_fl = sk.deriv_flops(n) if gen else ck.deriv_flops(n, padding=False)
    print(
        f"\nProfile, {fid} fidelity ({n} modes, {len(tri)} monomials), one tile of {W}, "
        f"per sample (ns): v1 derivative {d1 / W * 1e9:.1f} (linear part and load "
        f"{d1_lin / W * 1e9:.1f}, cubic {(d1 - d1_lin) / W * 1e9:.1f}; "
        f"{deriv_v1_flops(n) / (d1 / W) / 1e9:.1f} GFLOP/s); v2 derivative {d2 / W * 1e9:.1f} "
        f"({'generated' if gen else 'blocked product of cubic_kernel'}, {d2_fl / (d2 / W) / 1e9:.1f} "
        f"GFLOP/s, {d2_fl / (d2 / W) / 1e9 / mach['per_core'] * 2:.2f} of the 256-bit peak), "
        f"predictor pass {pr / W * 1e9:.1f}, corrector pass "
        f"{co / W * 1e9:.1f}, final pass {fi / W * 1e9:.1f} (history renamed; "
        f"{fi_m / W * 1e9:.1f} with the masked shift)\n"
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
        if n_blk == 1 and gen:  # v2: the product across the samples (product_lanes)
            s0, _, rows, nJ = loop_kernel.lane_rows(pn, sa.D.shape[0], m_u)
            MB = loop_kernel.pack_lanes(MT, pn)
            HL, HLn = small(rows * T), np.zeros(rows * T)
            args = (MB, nJ, HL, HLn, s0, W)
            prod2 = _timer(_rep_product_lanes, args, max(1, reps // 10)) / W
        elif n_blk == 1:  # above MAX_MODES (version 1's loop): one padded run (product1)
            Jp = -(-MT.shape[1] // loop_kernel.PAD) * loop_kernel.PAD
            MTp = np.ascontiguousarray(np.pad(MT, ((0, 0), (0, Jp - MT.shape[1]))))
            Hp = small(T, pn + Jp)
            prod2 = _timer(_rep_product1, (MTp, Hp, pn, W, P), max(1, reps // 10)) / W
        for ver in (1, 2):
            prod = prod1 if ver == 1 else prod2
            per, _, passes, nsub, steps = keep["compiled", ver, aero]
            st = keep["compiled", 2, aero][1]  # lane counts (v1 the same)
            run_ = st[0] / max(st[2], 1)  # corrector lanes run per Hamming substep
            open_ = st[1] / max(st[2], 1)
            if ver == 1 or not gen:
                d = d1 if ver == 1 else d2
                der = nsub * (2 + run_) * d / W
                masked = nsub * (run_ - open_) * d / W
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


def study(states: int, n_each: int, threads: int) -> None:
    ms = {"exact": DeltaWingModel(), "rom": DeltaWingModel(aero="rom", rom_states=states)}
    n = 5 * n_each
    os.environ["UQCORE_DELTAWING_THREADS"] = str(threads)
    paths = PATHS if threads == 1 else PATHS[2::2]  # several threads: v2 only
    print(
        f"\nThe paper's study: {n} realizations (5 speeds x {n_each}, 2 s), {threads} "
        "thread(s) per path\n\n| path | CPU (s) | wall (s) | CPU / 2 cores (s) | "
        f"{label(paths[0])} over path (CPU) | load |\n|---|---|---|---|---|---|"
    )
    base = None
    for path in paths:
        loop, ver, aero = path
        coupled.DEFAULT_LOOP = loop
        loop_kernel.VERSION = ver
        rng = np.random.default_rng(1)
        batch = ms[aero].prepare_inputs(
            {"thickness": rng.normal(0.0016, 8e-5, n), "velocity": np.repeat(SPEEDS, n_each)}
        )
        ms[aero].march({k: v[:2] for k, v in batch.items()}, sim_time=0.01)  # compiled
        c, w = time.process_time(), time.perf_counter()
        ms[aero].march(batch)
        cpu, wall = time.process_time() - c, time.perf_counter() - w
        base = base or cpu
        print(
            f"| {label(path)} | {cpu:.1f} | {wall:.1f} | {cpu / 2:.1f} | {base / cpu:.2f} | "
            f"{os.getloadavg()[0]:.1f} |",
            flush=True,
        )
    loop_kernel.VERSION = 2
    coupled.DEFAULT_LOOP = "compiled"
    os.environ.pop("UQCORE_DELTAWING_THREADS")


#: (label, subiteration_tol, max_subiterations) of the pass study: the default, tighter
#: and looser tolerances, and a fixed number of passes (a tolerance no pass meets).
TOLERANCES = (("1e-10", 1e-10, 50), ("1e-8", 1e-8, 10), ("1e-6 (default)", 1e-6, 10),
              ("1e-5", 1e-5, 10), ("1e-4", 1e-4, 10), ("2 passes", 1e-30, 2),
              ("1 pass", 1e-30, 1))  # fmt: skip


def _timed_march(m: DeltaWingModel, inp: dict) -> tuple:
    """March ``inp`` on ``m`` after a short compiling march: the result, its CPU seconds
    and its structural steps (substeps counted)."""
    batch = m.prepare_inputs(inp)
    m.march({k: v[:2] for k, v in batch.items()}, sim_time=0.01)  # compiled
    c = time.process_time()
    r = m.march(batch)
    cpu = time.process_time() - c
    return r, cpu, float((r.n_steps * r.substeps).sum())


def tolerances(fid: str, states: int, n_each: int) -> None:
    """rms_tip's change and the cost against the corrector passes, over the studies'
    speeds (version 2, ``aero = "rom"``, 2 s), against the tightest tolerance."""
    rng = np.random.default_rng(5)
    inp = {"thickness": rng.normal(0.0016, 8e-5, 5 * n_each),
           "velocity": np.repeat(SPEEDS, n_each)}  # fmt: skip
    loop_kernel.VERSION = 2
    coupled.DEFAULT_LOOP = "compiled"
    got = {}
    for name, tol, cap in TOLERANCES:
        m = DeltaWingModel(**FIDELITY[fid], aero="rom", rom_states=states,
                           subiteration_tol=tol, max_subiterations=cap)  # fmt: skip
        r, cpu, struct_steps = _timed_march(m, inp)
        got[name] = (r, cpu, r.corrector_passes.sum() / struct_steps)
    ref = got[TOLERANCES[0][0]][0].rms_tip
    dft = got["1e-6 (default)"][0].rms_tip
    print(
        f"\nCorrector passes, {fid} fidelity, rom, {n_each} realizations per speed x 2 s "
        f"(load {os.getloadavg()[0]:.1f}): largest relative change of rms_tip against "
        f"tolerance {TOLERANCES[0][0]} (against the default)\n\n| tolerance | passes / "
        "substep | CPU (ms / realization) | "
        + " | ".join(f"{u:.0f} m/s" for u in SPEEDS)
        + " |\n|"
        + "---|" * (3 + len(SPEEDS))
    )
    for name, _, _ in TOLERANCES:
        r, cpu, ps = got[name]
        cells = []
        for u in SPEEDS:
            k = inp["velocity"] == u
            d1 = np.max(np.abs(r.rms_tip[k] - ref[k]) / np.abs(ref[k]))
            d2 = np.max(np.abs(r.rms_tip[k] - dft[k]) / np.abs(dft[k]))
            cells.append(f"{d1:.1e} ({d2:.1e})")
        print(f"| {name} | {ps:.2f} | {cpu / len(ref) * 1e3:.2f} | " + " | ".join(cells) + " |",
              flush=True)  # fmt: skip
    print("\nmean rms_tip per speed (tightest):",
          ", ".join(f"{np.mean(ref[inp['velocity'] == u]):.3g}" for u in SPEEDS))  # fmt: skip
    print("\nAt 27 m/s, batch 64 and 500 (the table above), three variants in turn, twice:")
    for b in (64, 500):
        best = {}
        for _ in range(2):
            for name, tol, cap in (TOLERANCES[2], TOLERANCES[4], TOLERANCES[6]):
                m = DeltaWingModel(**FIDELITY[fid], aero="rom", rom_states=states,
                                   subiteration_tol=tol, max_subiterations=cap)  # fmt: skip
                cpu_cost(m, "compiled", 2, 1)
                c, _ = cpu_cost(m, "compiled", b, 2 if b <= 64 else 1, seed=b)
                best[name] = min(best.get(name, math.inf), c / b * 1e3)
        print(f"- batch {b}: " + ", ".join(f"{k} {v:.2f} ms" for k, v in best.items())
              + f" per realization (load {os.getloadavg()[0]:.1f})", flush=True)  # fmt: skip


#: (label, omega_dt_max, subiteration_tol, max_subiterations) of the step-bound study:
#: the reference bound 0.25, the default 0.5 and larger ones up to the model's 0.7, each
#: with the default tolerance, 1e-4 and one fixed corrector pass.
BOUNDS = tuple((f"{w:g} / {name}", w, tol, cap) for w in (0.25, 0.5, 0.6, 0.7)
               for name, tol, cap in (TOLERANCES[2], TOLERANCES[4], TOLERANCES[6]))  # fmt: skip
#: The same bounds with no corrector pass (``max_subiterations = 0``: Hamming's classical
#: PMECME, two derivatives per structural step), rows of the step-bound table too.
PMECME_BOUNDS = tuple((f"{w:g} / 0 passes (PMECME)", w, 1e-30, 0) for w in (0.25, 0.5, 0.6, 0.7))


def step_bound(fid: str, states: int, n_each: int, load: str = "hold") -> None:
    """rms_tip's change and the cost against the structural step bound ``omega_dt_max``
    and the corrector passes, over the studies' speeds and thicknesses (version 2, rom,
    2 s): per speed ``n_each`` plates of the studies' N(1.6, 0.08) mm and the two at
    +-3 sigma, against the bound 0.25 at 1e-6 and against the default. ``load``:
    the model option ``substep_load`` of the table (then one row more: the bound
    0.0625); the timings compare the default (hold) with four linear variants."""
    kern = "simd"
    bounds = BOUNDS + PMECME_BOUNDS
    bounds += (("0.0625 / 1e-6 (default)", 0.0625, 1e-6, 10),) if load == "linear" else ()
    rng = np.random.default_rng(5)
    h = np.concatenate([rng.normal(0.0016, 8e-5, n_each), [0.00136, 0.00184]])
    inp = {"thickness": np.tile(h, len(SPEEDS)), "velocity": np.repeat(SPEEDS, h.size)}
    loop_kernel.VERSION = 2
    coupled.DEFAULT_LOOP = "compiled"
    m0 = DeltaWingModel(**FIDELITY[fid], aero="rom", rom_states=states)
    b0 = m0.prepare_inputs(inp)
    wdt = (np.max(m0.structure.omega) * m0.plate.scale(b0["thickness"], b0["youngs_modulus"])
           * m0.vlm.step_length / b0["velocity"])  # fmt: skip
    print(f"\nomega_max s dt per speed (min-max over the plates, {fid} fidelity):",
          ", ".join(f"{u:.0f} m/s {wdt[inp['velocity'] == u].min():.2f}-"
                    f"{wdt[inp['velocity'] == u].max():.2f}" for u in SPEEDS))  # fmt: skip
    got = {}
    for name, w, tol, cap in bounds:
        m = DeltaWingModel(**FIDELITY[fid], aero="rom", rom_states=states, omega_dt_max=w,
                           subiteration_tol=tol, max_subiterations=cap, kernel=kern,
                           substep_load=load)  # fmt: skip
        r, cpu, struct_steps = _timed_march(m, inp)
        cp = r.corrector_passes  # (the scalar kernel does not count them)
        got[name] = (r, cpu, math.nan if cp is None else cp.sum() / struct_steps,
                     struct_steps / float(r.n_steps.sum()))  # fmt: skip
    ref = got[BOUNDS[0][0]][0].rms_tip
    dft = got[BOUNDS[3][0]][0].rms_tip
    print(
        f"\nStructural step bound, {fid} fidelity, rom, load {load!r} ({kern}), {h.size} plates per speed x 2 s "
        f"(load {os.getloadavg()[0]:.1f}): largest relative change of rms_tip against "
        f"{BOUNDS[0][0]} (against the default 0.5 / 1e-6) [against 0.25, over the speed's "
        "mean rms_tip]\n\n| omega_dt_max / corrector "
        "| substeps / step | passes / substep | CPU (ms / realization) | "
        + " | ".join(f"{u:.0f} m/s" for u in SPEEDS)
        + " |\n|"
        + "---|" * (4 + len(SPEEDS))
    )
    for name, *_ in bounds:
        r, cpu, ps, ns = got[name]
        cells = []
        for u in SPEEDS:
            k = inp["velocity"] == u
            d1 = np.max(np.abs(r.rms_tip[k] - ref[k]) / np.abs(ref[k]))
            d2 = np.max(np.abs(r.rms_tip[k] - dft[k]) / np.abs(dft[k]))
            d3 = np.max(np.abs(r.rms_tip[k] - ref[k])) / np.mean(np.abs(ref[k]))
            cells.append(f"{d1:.1e} ({d2:.1e}) [{d3:.1e}]")
        bad = f" ({len(r.failures)} failed)" if r.failures else ""
        print(f"| {name}{bad} | {ns:.2f} | {ps:.2f} | {cpu / len(ref) * 1e3:.2f} | "
              + " | ".join(cells) + " |", flush=True)  # fmt: skip
    print("\nmean rms_tip per speed (reference):",
          ", ".join(f"{np.mean(ref[inp['velocity'] == u]):.3g}" for u in SPEEDS))  # fmt: skip
    pick = [("hold",) + BOUNDS[3]] + [("linear",) + BOUNDS[i] for i in (3, 2, 5, 8)]
    pick.append(("linear",) + PMECME_BOUNDS[1])
    print("\nAt 27 m/s, batch 64 (mixed plates), six variants in turn, twice, best of each:")
    best: dict[str, float] = {}
    for _ in range(2):
        for ld, name, w, tol, cap in pick:
            m = DeltaWingModel(**FIDELITY[fid], aero="rom", rom_states=states, omega_dt_max=w,
                               subiteration_tol=tol, max_subiterations=cap,
                               substep_load=ld)  # fmt: skip
            cpu_cost(m, "compiled", 2, 1)
            c, _ = cpu_cost(m, "compiled", 64, 2, seed=64)
            best[f"{ld} {name}"] = min(best.get(f"{ld} {name}", math.inf), c / 64 * 1e3)
    print("| variant | ms / realization | core-minutes for 25 000 x 2 s |\n|---|---|---|")
    for k, v in best.items():
        print(f"| {k} | {v:.2f} | {v * 25000 / 6e4:.2f} |", flush=True)
    print(f"(load {os.getloadavg()[0]:.1f})")


#: (load over the substeps, omega_dt_max, subiteration_tol, max_subiterations) of
#: ``--cost``: the former default (hold), the default (linear), one fixed corrector pass
#: and no pass (PMECME), each at the bounds 0.5 and 0.6.
COST_VARIANTS = {
    "hold 0.5 / 1e-6 (the default before)": ("hold", 0.5, 1e-6, 10),
    "linear 0.5 / 1e-6 (default)": ("linear", 0.5, 1e-6, 10),
    "linear 0.5 / 1 pass": ("linear", 0.5, 1e-30, 1),
    "linear 0.6 / 1 pass": ("linear", 0.6, 1e-30, 1),
    "linear 0.5 / 0 passes (PMECME)": ("linear", 0.5, 1e-30, 0),
    "linear 0.6 / 0 passes (PMECME)": ("linear", 0.6, 1e-30, 0),
}


def cost(fid: str, states: int, rounds: int) -> None:
    """The variants of :data:`COST_VARIANTS` side by side (rom, version 2, batch 64, 2 s):
    at 27 m/s and over the studies' five speeds, each variant in turn, ``rounds`` times,
    best of each (process CPU time), with the substeps and corrector passes taken."""
    import warnings

    from uq_deltawing.model import SubstepLoadWarning

    warnings.simplefilter("ignore", SubstepLoadWarning)  # the hold is chosen on purpose
    loop_kernel.VERSION = 2
    models = {
        k: DeltaWingModel(**FIDELITY[fid], aero="rom", rom_states=states, substep_load=ld,
                          omega_dt_max=w, subiteration_tol=tol, max_subiterations=cap)
        for k, (ld, w, tol, cap) in COST_VARIANTS.items()
    }  # fmt: skip
    for m in models.values():
        cpu_cost(m, "compiled", 2, 1)
    cases = {"27 m/s": [27.0], "23-31 m/s": SPEEDS}
    best: dict[tuple[str, str], float] = {}
    shape: dict[tuple[str, str], tuple[float, float]] = {}
    for _ in range(rounds):
        for case, speeds in cases.items():
            for k, m in models.items():
                c, res = cpu_cost(m, "compiled", 64, 1, speeds=speeds, seed=64)
                best[case, k] = min(best.get((case, k), math.inf), c / 64 * 1e3)
                steps, passes, nsub = per_step(res)
                shape[case, k] = (nsub, passes)
    print(f"\nCost, {fid} fidelity, rom {states}, batch 64 x 2 s, {rounds} rounds, best of "
          f"each (load {os.getloadavg()[0]:.1f})\n\n| variant | speeds | substeps / step | "
          "passes / substep | ms / realization | core-minutes, 25 000 x 2 s |\n"
          "|---|---|---|---|---|---|")  # fmt: skip
    for (case, k), v in best.items():
        ns, ps = shape[case, k]
        print(f"| {k} | {case} | {ns:.2f} | {ps:.2f} | {v:.2f} | {v * 25000 / 6e4:.2f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fidelity", choices=["paper", "high", "both"], default="both")
    ap.add_argument("--states", type=int, default=24, help="rom_states (default 24)")
    ap.add_argument("--study", action="store_true", help="also the 25 000-realization study")
    ap.add_argument("--batches", type=int, nargs="*", help="batch sizes (default per fidelity)")
    ap.add_argument("--threads", type=int, default=1, help="threads of the study (default 1)")
    ap.add_argument("--tolerances", type=int, metavar="N", default=0,
                    help="also the pass study: N realizations per speed (rom)")  # fmt: skip
    ap.add_argument(
        "--step-bound",
        type=int,
        metavar="N",
        default=0,
        help="also the omega_dt_max study: N plates per speed and +-3 sigma",
    )
    ap.add_argument(
        "--substep-load",
        choices=["hold", "linear"],
        default="linear",
        help="the model option substep_load of the step-bound study",
    )
    ap.add_argument("--cost", type=int, metavar="ROUNDS", default=0,
                    help="also the substep-load cost variants side by side, ROUNDS rounds")  # fmt: skip
    ap.add_argument("--no-table", action="store_true", help="skip the tables and profiles")
    args = ap.parse_args()
    mach = machine()
    print(f"{mach['name']}, {mach['isa']}, {mach['per_core']:.1f} GFLOP/s per core assumed")
    print(f"load average at start: {os.getloadavg()}")
    fids = ["paper", "high"] if args.fidelity == "both" else [args.fidelity]
    for fid in fids:
        default = [64, 500, 5000] if fid == "paper" else [64, 500]
        if not args.no_table:
            got = table(fid, args.states, args.batches or default, mach)
            profile(fid, got, mach)
        if args.tolerances:
            tolerances(fid, args.states, args.tolerances)
        if args.step_bound:
            step_bound(fid, args.states, args.step_bound, args.substep_load)
        if args.cost:
            cost(fid, args.states, args.cost)
    if args.study:
        study(args.states, 5000, args.threads)
    print(f"\nload average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
