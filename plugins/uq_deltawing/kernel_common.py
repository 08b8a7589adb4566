"""What the two step kernels of the coupled march share.

The fast-math flags and tile width they compile with, the argument bundles (named tuples
of arrays, which numba passes to compiled code as one argument each) and the end of an
aerodynamic step for one sample: divergence guard, final state, tip statistics over the
output window and the recorded history. The kernels themselves are
:mod:`uq_deltawing.simd_kernel` (the default) and :mod:`uq_deltawing.scalar_kernel` (its
reference); the march driver that calls them is :mod:`uq_deltawing.coupled`.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from pathlib import Path
from types import ModuleType
from typing import Any, NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: LLVM fast-math flags without "no NaN / no inf", so the divergence guard still sees NaN.
FASTMATH = {"contract", "reassoc", "arcp", "nsz"}

#: Samples per tile: the wake product is one fixed-shape product per tile, and the SIMD
#: kernel's loops over samples run over whole tiles, so that the code a sample's
#: arithmetic goes through does not depend on the batch. A tile's work arrays stay in L1.
TILE = 64


def source_digest(modules: Iterable[ModuleType]) -> str:
    """SHA-256 (hex, 16 digits) of the source files of ``modules``, in the order given."""
    h = hashlib.sha256()
    for mod in modules:
        h.update(Path(str(mod.__file__)).read_bytes())
    return h.hexdigest()[:16]


def guard_cache(dispatchers: Iterable[Any], modules: Iterable[ModuleType]) -> str:
    """Make the on-disk numba cache of ``dispatchers`` depend on the sources of ``modules``.

    Numba keys a cached function on its own file only (its time stamp and size), but a
    call to another compiled function (or an ``overload``, or a generated body) is compiled
    into the caller: an edit to the callee's module alone would leave the caller's cached
    code stale. The digest of the modules' sources is folded into the stamp numba keeps in
    each dispatcher's cache index, so a cache written from other sources is not loaded
    (numba then compiles and overwrites it). Returns the digest; dispatchers compiled
    without a cache are left as they are.
    """
    digest = source_digest(modules)
    for disp in dispatchers:
        index = getattr(getattr(disp, "_cache", None), "_cache_file", None)
        if index is not None and hasattr(index, "_source_stamp"):
            stamp = index._source_stamp
            base = stamp[0] if isinstance(stamp, tuple) and stamp[-1:] == ("guard",) else stamp
            index._source_stamp = (base, digest, "guard")
    return digest


class Coupling(NamedTuple):
    """What every sample of a chunk shares: the aerodynamic step matrices (see
    :class:`uq_deltawing.aero_step.StepAero`), the cubic stiffness monomials, the tip
    shape and the march controls."""

    Bn: Array  # (p_new, m) input to the new history entry
    Cy: Array  # (r, p_new) new history entry to the load
    Cu: Array  # (r, m) input of step k to the load of step k + 1
    D: Array  # (r, m) feed-through of the input of step k + 1
    alpha: float  # angle of attack, rad
    tri: NDArray[np.int64]  # (n_mono, 3) cubic monomials r <= s <= t
    coef: Array  # (n_mono, n) their coefficients
    tip_shape: Array  # (n,) w_tip / h = tip_shape @ qb
    tol: float  # subiteration tolerance (relative)
    max_sub: int  # subiteration cap
    limit: float  # divergence limit on |qb|
    t_start: float  # start of the output window, s
    record: bool  # keep the histories
    saturate: bool  # stop each sample when its limit-cycle envelope has settled
    sat_tol: float  # relative change of the cycle amplitudes that counts as settled
    sat_floor: float  # cycle peak |tip| below which a decaying sample counts as settled
    sat_cycles: int  # cycles compared (the last sat_cycles + 1 maxima)


class Samples(NamedTuple):
    """Per-sample factors, in the chunk's order (most steps first); ``(n, b)`` for the
    modal ones."""

    n_steps: NDArray[np.int64]  # aerodynamic steps
    nsub: NDArray[np.int64]  # structural substeps per aerodynamic step
    dt: Array  # aerodynamic step, s
    hs: Array  # structural step dt / nsub, s
    h: Array  # thickness
    hU: Array  # h / U
    g: Array  # force factor
    gh: Array  # g h
    ghU: Array  # g h / U
    kl: Array  # (n, b) (omega s)^2
    cl: Array  # (n, b) 2 zeta omega s
    s2: Array  # s^2
    fscale: Array  # force floor of the subiteration test


class Window(NamedTuple):
    """Per-sample results accumulated step by step."""

    sum2: Array  # sum of tip^2 over the window
    count: Array  # steps in the window
    peak: Array  # max |tip| over the window
    first_max: Array  # time of the first tip maximum in the window
    last_max: Array  # time of the last one
    n_max: NDArray[np.int64]  # number of maxima
    prev_v: Array  # tip velocity at the previous step
    failed: NDArray[np.bool_]
    fail_t: Array  # time of divergence
    z_end: Array  # (b, 2n) state at the sample's last step
    q_hist: Array  # (steps + 1, b, n) when recording
    tip_hist: Array  # (steps + 1, b) when recording
    # saturation tracking (kept small and unused unless Coupling.saturate)
    prev_tip: Array  # tip at the previous step
    cyc_int: Array  # integral of tip^2 dt since the last maximum
    cyc_peak: Array  # max |tip| since the last maximum
    n_cyc: NDArray[np.int64]  # tip maxima seen since t = 0
    ring_amp: Array  # (b, sat_cycles + 1) tip at the last maxima (interpolated)
    ring_t: Array  # (b, sat_cycles + 1) their times
    ring_int: Array  # (b, sat_cycles + 1) integral of tip^2 over the cycle ending there
    ring_peak: Array  # (b, sat_cycles + 1) max |tip| over that cycle
    settled: NDArray[np.bool_]
    settle_t: Array  # time the sample settled
    sat_rms: Array  # rms, peak and frequency over the settled cycles
    sat_peak: Array
    sat_freq: Array
    passes: NDArray[np.int64]  # corrector passes summed over the steps (compiled loop only)


@numba.njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def end_of_step(k, nb, z, smp, cpl, win, diverged):
    """Close aerodynamic step k -> k+1 of samples 0..nb-1 at their new states ``z``
    (2n, b), one column per sample (failed samples are skipped).

    A sample whose ``|qb|_inf`` is above the limit or not finite is marked failed and
    flagged in ``diverged`` (nb,), for the caller to clear its state. For the others the
    final state, the window statistics of the tip and the history are updated. Called
    once per step with all samples: a call per sample would cost more than the work.
    """
    end_of_tile(k, 0, nb, z, smp, cpl, win, diverged)


@numba.njit(inline="always", error_model="numpy")
def substep_lanes(k, sub, NS, W, act, ham, first):  # noqa: ANN001
    """Flag the lanes ``b < W`` of substep ``sub`` of aerodynamic step ``k`` (``NS[b]``
    substeps per step): ``act`` (the sample takes this substep), ``ham`` (a Hamming step:
    its fourth structural step or later), ``first`` (its first Hamming step). Returns the
    counts of RK4-starter and Hamming lanes."""
    n_rk = 0
    n_ham = 0
    for b in range(W):
        js = k * NS[b] + sub
        a = sub < NS[b]
        act[b] = a
        ham[b] = a and js >= 3
        first[b] = js == 3
        if a and js < 3:
            n_rk += 1
        if ham[b]:
            n_ham += 1
    return n_rk, n_ham


@numba.njit(inline="always", error_model="numpy")
def substep_load(sub, NS, W, GP, GE, G0):  # noqa: ANN001
    """The wake load of substep ``sub`` (``substep_load = "linear"``) into the lanes
    ``l < W`` of ``G0``: interpolated to the substep's end from the load at step k
    (``GP``) to that at step k + 1 (``GE``), ``NS[l]`` substeps per step; the last
    substep takes ``GE`` exactly, so one substep gives the held load's bits."""
    for o in range(GP.shape[0]):
        for l in range(W):
            if sub + 1 < NS[l]:
                w = (sub + 1) / NS[l]
                G0[o, l] = GP[o, l] + w * (GE[o, l] - GP[o, l])
            else:
                G0[o, l] = GE[o, l]


@numba.njit(fastmath=FASTMATH, inline="always", error_model="numpy")
def end_of_tile(k, lo, nl, z, smp, cpl, win, diverged):
    """:func:`end_of_step` for the samples ``lo .. lo + nl - 1``, whose states are the
    columns ``0 .. nl - 1`` of ``z``; ``diverged`` is indexed like those columns. Inlined
    (a call would reference-count every array of ``smp``, ``cpl`` and ``win``)."""
    n = z.shape[0] // 2
    # every array once, outside the loop (each access of a field is reference-counted)
    dt, n_steps, tip_shape = smp.dt, smp.n_steps, cpl.tip_shape
    limit, t_start, saturate, record = cpl.limit, cpl.t_start, cpl.saturate, cpl.record
    failed, fail_t, z_end, sum2, count = win.failed, win.fail_t, win.z_end, win.sum2, win.count
    peak, prev_v, n_max, first_max, last_max = (
        win.peak,
        win.prev_v,
        win.n_max,
        win.first_max,
        win.last_max,
    )
    q_hist, tip_hist = win.q_hist, win.tip_hist
    for c in range(nl):
        b = lo + c
        diverged[c] = False
        if failed[b] or n_steps[b] <= k:  # failed, or settled and stopped
            continue
        amp = 0.0
        for i in range(n):
            a = abs(z[i, c])
            if not a <= amp:
                amp = a
        t = (k + 1) * dt[b]
        if not amp <= limit:
            failed[b] = True
            fail_t[b] = t
            diverged[c] = True
            continue
        if n_steps[b] == k + 1:
            for i in range(2 * n):
                z_end[b, i] = z[i, c]
        tip = 0.0
        vtip = 0.0
        for i in range(n):
            tip += tip_shape[i] * z[i, c]
            vtip += tip_shape[i] * z[n + i, c]
        if t >= t_start:
            sum2[b] += tip * tip
            count[b] += 1.0
            if abs(tip) > peak[b]:
                peak[b] = abs(tip)
            pv = prev_v[b]
            if pv > 0.0 and vtip <= 0.0:
                tc = t - dt[b] + dt[b] * pv / (pv - vtip)
                if n_max[b] == 0:
                    first_max[b] = tc
                last_max[b] = tc
                n_max[b] += 1
        if saturate:
            _track_cycles(k, b, c, t, dt[b], tip, vtip, z, smp, cpl, win)
        prev_v[b] = vtip
        if record:
            for i in range(n):
                q_hist[k + 1, b, i] = z[i, c]
            tip_hist[k + 1, b] = tip


@numba.njit(fastmath=FASTMATH, inline="always", error_model="numpy")
def _track_cycles(k, b, c, t, dt, tip, vtip, z, smp, cpl, win):
    """Saturation test of sample b (column c of ``z``) at the end of step k (time ``t``).

    A cycle runs from one tip maximum to the next. At a maximum (the tip velocity turns
    from positive to non-positive within the step, at the linearly interpolated fraction
    ``th``) the tip there is the cubic Hermite interpolant of the step's end values and
    velocities, and ``integral tip^2 dt`` is split between the two cycles (trapezoids).
    The sample has settled when the last ``sat_cycles + 1`` maxima differ by at most
    ``sat_tol`` of the largest, or when the whole last cycle stayed below ``sat_floor``:
    then its rms, peak and frequency over the last ``sat_cycles`` cycles are kept and its
    step count is cut to ``k + 1``, so that it takes no further step.
    """
    y0 = win.prev_tip[b]
    pv = win.prev_v[b]
    win.prev_tip[b] = tip
    if pv > 0.0 and vtip <= 0.0:
        th = pv / (pv - vtip)
        th2 = th * th
        th3 = th2 * th
        amp = (
            (2.0 * th3 - 3.0 * th2 + 1.0) * y0
            + (th3 - 2.0 * th2 + th) * dt * pv
            + (3.0 * th2 - 2.0 * th3) * tip
            + (th3 - th2) * dt * vtip
        )
        tc = t - dt + th * dt
        R = win.ring_amp.shape[1]
        j = win.n_cyc[b]
        slot = j % R
        win.ring_amp[b, slot] = amp
        win.ring_t[b, slot] = tc
        win.ring_int[b, slot] = win.cyc_int[b] + 0.5 * (y0 * y0 + amp * amp) * th * dt
        win.ring_peak[b, slot] = max(win.cyc_peak[b], abs(y0), abs(amp))
        win.cyc_int[b] = 0.5 * (amp * amp + tip * tip) * (1.0 - th) * dt
        win.cyc_peak[b] = max(abs(amp), abs(tip))
        win.n_cyc[b] = j + 1
        nc = cpl.sat_cycles
        if j >= nc:  # maxima j - nc .. j: nc whole cycles
            lo = amp
            hi = amp
            total = 0.0
            peak = 0.0
            for c in range(nc + 1):
                a = win.ring_amp[b, (j - c) % R]
                lo = min(lo, a)
                hi = max(hi, a)
                if c < nc:
                    total += win.ring_int[b, (j - c) % R]
                    peak = max(peak, win.ring_peak[b, (j - c) % R])
            span = tc - win.ring_t[b, (j - nc) % R]
            level = max(abs(lo), abs(hi))
            steady = hi - lo <= cpl.sat_tol * level
            decayed = win.ring_peak[b, slot] < cpl.sat_floor
            if (steady or decayed) and span > 0.0:
                win.settled[b] = True
                win.settle_t[b] = t
                win.sat_rms[b] = np.sqrt(total / span)
                win.sat_peak[b] = peak
                win.sat_freq[b] = nc / span
                smp.n_steps[b] = k + 1
                for i in range(z.shape[0]):
                    win.z_end[b, i] = z[i, c]
        return
    else:
        win.cyc_int[b] += 0.5 * (y0 * y0 + tip * tip) * dt
        if abs(tip) > win.cyc_peak[b]:
            win.cyc_peak[b] = abs(tip)


#: Rows (``TILE`` each) of the tile-local window state of :func:`end_of_tile_lanes`, one
#: flat array ``E``: the window statistics of the tile's samples (loaded from ``Window``
#: at the tile's start by :func:`window_in`, written back at its end by
#: :func:`window_out`), their step ``dt`` and this step's tip, tip velocity and
#: ``|qb|_inf``. Module constants, so that every access is a compile-time offset plus
#: the lane and the compiler vectorizes the pass over the lanes (separate arrays would
#: need a run-time overlap test per pair of them).
END_ROWS = ("sum2", "count", "peak", "first_max", "last_max", "n_max", "prev_v", "dt", "tip",
            "vtip", "amp")  # fmt: skip
(E_SUM2, E_COUNT, E_PEAK, E_FIRST, E_LAST, E_NMAX, E_PREV_V, E_DT, E_TIP, E_VTIP,
 E_AMP) = (i * TILE for i in range(len(END_ROWS)))  # fmt: skip


@numba.njit(inline="always", error_model="numpy")
def window_in(lo, W, E, smp, win):  # noqa: ANN001
    """Copy the window statistics and ``dt`` of the samples ``lo .. lo + W - 1`` into
    ``E`` (the columns 0 .. W - 1 of its rows, see :data:`END_ROWS`)."""
    sum2, count, peak, first_max, last_max = (win.sum2, win.count, win.peak, win.first_max,
                                              win.last_max)  # fmt: skip
    n_max, prev_v, dt = win.n_max, win.prev_v, smp.dt
    for c in range(W):
        b = lo + c
        E[E_SUM2 + c] = sum2[b]
        E[E_COUNT + c] = count[b]
        E[E_PEAK + c] = peak[b]
        E[E_FIRST + c] = first_max[b]
        E[E_LAST + c] = last_max[b]
        E[E_NMAX + c] = float(n_max[b])
        E[E_PREV_V + c] = prev_v[b]
        E[E_DT + c] = dt[b]


@numba.njit(inline="always", error_model="numpy")
def window_out(lo, nl, E, win):  # noqa: ANN001
    """Write the window statistics of ``E``'s columns 0 .. nl - 1 back to the samples
    ``lo .. lo + nl - 1`` of ``win`` (:func:`window_in`'s inverse)."""
    sum2, count, peak, first_max, last_max = (win.sum2, win.count, win.peak, win.first_max,
                                              win.last_max)  # fmt: skip
    n_max, prev_v = win.n_max, win.prev_v
    for c in range(nl):
        b = lo + c
        sum2[b] = E[E_SUM2 + c]
        count[b] = E[E_COUNT + c]
        peak[b] = E[E_PEAK + c]
        first_max[b] = E[E_FIRST + c]
        last_max[b] = E[E_LAST + c]
        n_max[b] = int(E[E_NMAX + c])
        prev_v[b] = E[E_PREV_V + c]


@numba.njit(inline="always", error_model="numpy")
def end_of_tile_lanes(k, lo, nl, nmin, z, NS, E, smp, cpl, win, diverged):  # noqa: ANN001
    """:func:`end_of_tile` with the window statistics in ``E`` (:data:`END_ROWS`) and the
    live samples those with ``NS[c] > 0`` (their substeps at step k: not failed, not
    past their last step), as passes over the lanes without branches: the tip, its
    velocity and ``|qb|_inf`` (one pass per mode), then the divergence test and the
    window statistics as selects. The rare parts stay scalar: a sample that diverged
    (``failed``, ``fail_t``, ``diverged``), the final state at a sample's last step, the
    recorded histories (``nmin``: the fewest steps of the tile's samples, so the final
    state is looked for only from that step on). Not for ``cpl.saturate`` (whose cycle tracking cuts
    ``n_steps``): the loop runs :func:`end_of_tile` then. Returns the number of samples
    that diverged; ``diverged`` is written only when it is not 0. The same operations in
    the same order per sample as :func:`end_of_tile`, so the same bits."""
    n = z.shape[0] // 2
    tip_shape = cpl.tip_shape
    limit, t_start = cpl.limit, cpl.t_start
    ts = tip_shape[0]
    for c in range(nl):
        q = z[0, c]
        a = abs(q)
        E[E_AMP + c] = a if not a <= 0.0 else 0.0
        E[E_TIP + c] = ts * q
        E[E_VTIP + c] = ts * z[n, c]
    for i in range(1, n):
        ts = tip_shape[i]
        for c in range(nl):
            q = z[i, c]
            a = abs(q)
            amp = E[E_AMP + c]
            E[E_AMP + c] = a if not a <= amp else amp
            E[E_TIP + c] += ts * q
            E[E_VTIP + c] += ts * z[n + i, c]
    n_div = 0
    for c in range(nl):
        live = NS[c] > 0
        amp = E[E_AMP + c]
        div = live and not amp <= limit
        ok = live and amp <= limit
        dt = E[E_DT + c]
        t = (k + 1) * dt
        tip = E[E_TIP + c]
        vtip = E[E_VTIP + c]
        inw = ok and t >= t_start
        s2 = E[E_SUM2 + c]
        E[E_SUM2 + c] = s2 + tip * tip if inw else s2
        cnt = E[E_COUNT + c]
        E[E_COUNT + c] = cnt + 1.0 if inw else cnt
        at = abs(tip)
        pk = E[E_PEAK + c]
        E[E_PEAK + c] = at if inw and at > pk else pk
        pv = E[E_PREV_V + c]
        cross = inw and pv > 0.0 and vtip <= 0.0
        tc = t - dt + dt * pv / (pv - vtip)
        nm = E[E_NMAX + c]
        fm = E[E_FIRST + c]
        E[E_FIRST + c] = tc if cross and nm == 0.0 else fm
        lm = E[E_LAST + c]
        E[E_LAST + c] = tc if cross else lm
        E[E_NMAX + c] = nm + 1.0 if cross else nm
        E[E_PREV_V + c] = vtip if ok else pv
        n_div += 1 if div else 0
    n_steps = smp.n_steps
    if n_div > 0:
        failed, fail_t = win.failed, win.fail_t
        for c in range(nl):
            b = lo + c
            div = NS[c] > 0 and not E[E_AMP + c] <= limit
            diverged[c] = div
            if div:
                failed[b] = True
                fail_t[b] = (k + 1) * E[E_DT + c]
    if k + 1 >= nmin:  # some sample's last step may be this one
        z_end = win.z_end
        for c in range(nl):
            b = lo + c
            if NS[c] > 0 and E[E_AMP + c] <= limit and n_steps[b] == k + 1:
                for i in range(2 * n):
                    z_end[b, i] = z[i, c]
    if cpl.record:
        q_hist, tip_hist = win.q_hist, win.tip_hist
        for c in range(nl):
            b = lo + c
            if NS[c] > 0 and E[E_AMP + c] <= limit:
                for i in range(n):
                    q_hist[k + 1, b, i] = z[i, c]
                tip_hist[k + 1, b] = E[E_TIP + c]
    return n_div
