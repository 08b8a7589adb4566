"""Batched fluid-structure time march of the nonlinear aeroelastic delta wing.

Couples the out-of-plane modal equations of the von Karman plate (Attar & Dowell 2006,
eq. 8, in-plane modes condensed; contract in ``docs/dev/deltawing-interfaces.md``)

    qb'' + 2 zeta omega s qb' + (omega s)^2 qb + s^2 K(qb, qb, qb) = g y

with the discrete-time vortex-lattice recursion (eq. 16) that gives the projected
pressures ``y``. Per sample: ``s`` the frequency scale of (h, E), ``g = 0.5 rho_air U^2 /
(rho_plate h^2 c^2)`` and the aerodynamic input ``u = [alpha, h qb, (h/U) qb']``.

Time integration is the paper's: Hamming's fourth-order predictor-corrector with modifier
(:mod:`uq_deltawing.hamming` gives the formulas), started by three RK4 steps, with a
fluid-structure subiteration of the corrector (the aerodynamic load re-evaluated at the
corrected state) until the generalized forces change by less than ``subiteration_tol``
(relative) or ``max_subiterations`` passes (0: the classical PMECME, no pass after the
first corrector value). The aerodynamic state is advanced once per step, with the final
structural state of the step.

Batching: the step length in metres is fixed by the lattice, so ``dt = step_length / U``
differs per sample while the aerodynamic recursion per step does not. Samples are sorted
by step count; at step k the still-running samples are a prefix of the sorted batch. By
default (``loop="compiled"``) the whole time loop of a chunk is one compiled call
(:mod:`uq_deltawing.loop_kernel`): per tile of 64 samples and step, one product gives the
new wake entry and the wake part of the load, then the structural substeps of the SIMD
kernel, the end-of-step bookkeeping and the commit, the tile's state staying in cache.
``loop="python"`` is the former path: a Python loop over the steps with one fixed-shape
BLAS product per tile (:mod:`uq_deltawing.aero_step`) and one compiled kernel call per
step, :mod:`uq_deltawing.simd_kernel` (``kernel="simd"``) or its reference, the
per-sample loop of :mod:`uq_deltawing.scalar_kernel` (``kernel="scalar"``, always in the
Python loop). Each sample's arithmetic is independent of the others and goes through the
same code whatever the batch, so its result is bit-identical whatever batch, chunk or
thread it ran in; a sample whose response blows up is zeroed, frozen and reported in
``failures``.

This module is the march driver: it prepares a chunk, runs the step loop and collects
the outputs.
"""

from __future__ import annotations

import contextlib
import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uq_deltawing import loop_kernel, scalar_kernel, simd_kernel
from uq_deltawing.aero_step import DelayLineAero, NullAero, StepAero, step_form
from uq_deltawing.blas import one_thread
from uq_deltawing.kernel_common import TILE, Coupling, Samples, Window
from uqcore.errors import UQInputError

__all__ = [
    "DIVERGENCE_LIMIT",
    "KERNELS",
    "LOOPS",
    "OMEGA_DT_MAX",
    "MarchResult",
    "NullAero",
    "Structure",
    "compact_cubic",
    "cubic_force",
    "march",
]

Array = NDArray[np.float64]


@contextlib.contextmanager
def _blas_threads(n: int | None) -> Iterator[None]:
    """Limit BLAS threads for the march (the per-step products are small; extra threads
    only contend, badly so on a shared machine). ``None`` leaves BLAS alone."""
    if n is None:
        yield
        return
    if int(n) == 1:
        with one_thread():
            yield
        return
    try:
        from threadpoolctl import threadpool_limits  # ships with scikit-learn
    except ImportError:  # pragma: no cover
        yield
        return
    with threadpool_limits(limits=int(n), user_api="blas"):
        yield


#: Default largest omega_max * s * dt of a structural step (Hamming's method: stable up to
#: about 0.75 on the imaginary axis, numerical damping ~1e-3 per cycle at 0.5).
OMEGA_DT_MAX = 0.5

#: The wake part of the load over an aerodynamic step's structural substeps: ``"linear"``
#: (the default; interpolated from the step's start to its end, so the substep count
#: hardly moves ``rms_tip``) or ``"hold"`` (every substep with the load of the step's
#: end: a first-order timing error of the load, the default before; docs/performance.md).
#: One substep gives the same bits with either; every kernel and loop takes both. The
#: default of :func:`march`'s ``substep_load``.
SUBSTEP_LOAD = "linear"
SUBSTEP_LOADS = ("hold", "linear")

#: |qb| (deflection over thickness) beyond which a sample is declared diverged. The von
#: Karman plate is meaningless long before (w = 1000 h).
DIVERGENCE_LIMIT = 1.0e3


@dataclass(frozen=True)
class Structure:
    """Modal data of the plate at the reference (h, E): what the march needs.

    Attributes
    ----------
    omega
        (n,) natural circular frequencies, rad/s.
    cubic
        (n, n, n, n) condensed cubic stiffness ``K[o, r, s, t]``, 1/s^2.
    damping_ratio
        Modal damping ratio zeta (all modes).
    tip_shape
        (n,) mode shapes at the tip, so that ``w_tip / h = tip_shape @ qb``.
    """

    omega: Array
    cubic: Array
    damping_ratio: float
    tip_shape: Array

    @property
    def n_modes(self) -> int:
        return int(np.asarray(self.omega).shape[0])


@dataclass
class MarchResult:
    """Outputs of :func:`march`, per sample in the order given."""

    rms_tip: Array
    peak_tip: Array
    lco_frequency_hz: Array
    n_steps: NDArray[np.int64]
    dt: Array
    failures: dict[int, str] = field(default_factory=dict)
    max_subiterations_used: int = 0
    final_state: Array | None = None  # (batch, 2n): [qb, qb'] at each sample's last step
    substeps: NDArray[np.int64] | None = None  # structural steps per aerodynamic step
    q_history: Array | None = None  # (n_steps_max + 1, batch, n), NaN after a sample ends
    tip_history: Array | None = None  # (n_steps_max + 1, batch)
    settled: NDArray[np.bool_] | None = None  # saturate mode: the envelope settled
    settle_time: Array | None = None  # saturate mode: time it settled (else the cap)
    corrector_passes: NDArray[np.int64] | None = None  # summed over steps (compiled loop)


def cubic_force(cubic_flat: Array, q: Array) -> Array:
    """``sum_rst K[o,r,s,t] q_r q_s q_t`` for a batch ``q`` (b, n); ``cubic_flat`` (n^3, n)."""
    b, n = q.shape
    q2 = (q[:, :, None] * q[:, None, :]).reshape(b, n * n)
    q3 = (q2[:, :, None] * q[:, None, :]).reshape(b, n * n * n)
    return _rows_dot(q3, cubic_flat)


def compact_cubic(cubic: Array) -> tuple[NDArray[np.int64], Array]:
    """Monomials ``r <= s <= t`` and coefficients (n_mono, n) of the cubic force.

    ``force_o = sum_m coef[m, o] q_r q_s q_t``; exact for any K because the monomial is
    symmetric in (r, s, t): the coefficient is the sum of K over the permutations.
    """
    K = np.asarray(cubic, dtype=float)
    n = K.shape[0]
    triples = [t for t in itertools.combinations_with_replacement(range(n), 3)]
    coef = np.zeros((len(triples), n))
    for m, (r, s, t) in enumerate(triples):
        for p in set(itertools.permutations((r, s, t))):
            coef[m] += K[:, p[0], p[1], p[2]]
    return np.array(triples, dtype=np.int64), coef


def _time_loop(
    kernel: str, sa: StepAero, n_max_steps: int, state: tuple, smp: Samples, cpl: Coupling,
    win: Window, substep_load: str = SUBSTEP_LOAD,
) -> int:  # fmt: skip
    """The step loop of :func:`march`: per step, the tiled wake product and one kernel
    call. ``state`` is the kernel's ``(zh, fh, p_prev, c_prev)``; returns the largest
    number of subiterations used."""
    step = simd_kernel.step if kernel == "simd" else scalar_kernel.step
    r = cpl.D.shape[0]
    lin = substep_load == "linear"
    if kernel == "simd":  # (r, b): g (y_wake + D_alpha alpha), at step 0 g D_alpha alpha
        yprev = (cpl.D[:, 0] * cpl.alpha)[:, None] * smp.g[None, :] if lin else np.zeros((0, 0))
        yprev = np.ascontiguousarray(yprev)
    else:  # (b, r): y_wake, zero at step 0
        yprev = np.zeros((smp.dt.shape[0] if lin else 0, r))
    n_tiles = smp.dt.shape[0] // TILE
    P = np.zeros((n_tiles, sa.MT.shape[0], TILE))
    new = np.zeros((n_tiles, sa.p_new, TILE))
    max_sub = 0
    n_failed = 0
    for k in range(n_max_steps):
        # running samples: a prefix of the chunk (most steps first), with holes where
        # samples settled (saturate mode); those are masked out in the kernels
        running = np.flatnonzero(smp.n_steps > k)
        if running.size == 0:
            break
        nb = int(running[-1]) + 1
        nt = -(-nb // TILE)
        sa.product(nt, P)
        max_sub = max(max_sub, step(k, nb, P, new, *state, smp, cpl, win, yprev))
        sa.commit(new, nt)
        nf = int(np.count_nonzero(win.failed[:nb]))
        if nf != n_failed:  # rare: clear the aerodynamic history of newly failed samples
            sa.zero_samples(np.flatnonzero(win.failed))
            n_failed = nf
    return max_sub


#: Step kernels: ``"simd"`` (:mod:`uq_deltawing.simd_kernel`, vectorized over samples; the
#: default) and ``"scalar"`` (:mod:`uq_deltawing.scalar_kernel`, one loop per sample; its
#: reference, the same results to round-off).
KERNELS = ("simd", "scalar")

#: Time loops of the SIMD kernel: ``"compiled"`` (:mod:`uq_deltawing.loop_kernel`, one
#: compiled call per chunk; the default) and ``"python"`` (:func:`_time_loop`, a Python
#: loop over the steps with one BLAS product per tile and one kernel call per step; the
#: path before, kept for the side-by-side benchmark). The scalar kernel always runs in
#: the Python loop.
LOOPS = ("compiled", "python")

#: The loop :func:`march` uses when its ``loop`` argument is ``None``.
DEFAULT_LOOP = "compiled"


def _compiled_loop(
    sa: StepAero,
    state: tuple,
    smp: Samples,
    cpl: Coupling,
    win: Window,
    substep_load: str = SUBSTEP_LOAD,
) -> int:
    """Run :func:`uq_deltawing.loop_kernel.march_chunk` on a chunk prepared for the SIMD
    kernel; returns the most subiterations used."""
    n_blk = int(sa.L) if isinstance(sa, DelayLineAero) else 1  # dense: one block, the state
    # the whole step in one product: with the window H_k and the input u_k,
    #   new_k = MT_new H_k + Bn u_k,
    #   y_free_{k+1} + D_alpha alpha = (MT_y + Cy MT_new) H_k + (Cy Bn + Cu) u_k + D_alpha alpha
    # (u_k[0] = alpha, so the D_alpha term joins the alpha column)
    pn = int(sa.p_new)
    M_new, M_y = sa.MT[:pn], sa.MT[pn:]
    u_y = sa.Cy @ sa.Bn + sa.Cu
    u_y[:, 0] += sa.D[:, 0]
    MT = np.ascontiguousarray(np.block([[M_new, sa.Bn], [M_y + sa.Cy @ M_new, u_y]]))
    zh, fh = state[0], state[1]
    stats = np.zeros(4, dtype=np.int64)
    lin = substep_load == "linear"
    args = (MT, pn, n_blk, zh[0], fh[0], smp, cpl, win)
    if loop_kernel.VERSION == 1:
        used = loop_kernel.march_chunk(*args, False, stats, lin)
    else:
        used = loop_kernel.march_chunk2(*args, stats, lin)
    loop_kernel.STATS += stats
    return int(used)


def march(
    structure: Structure,
    aero: Any,
    *,
    scale: Sequence[float] | Array,
    thickness: Sequence[float] | Array,
    velocity: Sequence[float] | Array,
    force_factor: Sequence[float] | Array,
    step_length: float,
    sim_time: float,
    rms_fraction: float = 0.25,
    angle_of_attack: float = 0.0,
    q0: Array | None = None,
    qd0: Array | None = None,
    subiteration_tol: float = 1.0e-6,
    max_subiterations: int = 10,
    divergence_limit: float = DIVERGENCE_LIMIT,
    record: bool = False,
    blas_threads: int | None = 1,
    chunk_size: int = 512,
    omega_dt_max: float = OMEGA_DT_MAX,
    threads: int = 1,
    kernel: str = "simd",
    saturate: bool = False,
    saturation_tol: float = 1.0e-4,
    saturation_cycles: int = 5,
    saturation_floor: float = 1.0e-4,
    loop: str | None = None,
    substep_load: str | None = None,
) -> MarchResult:
    """March a batch of coupled samples for ``sim_time`` seconds.

    Parameters
    ----------
    structure
        Reference modal data (:class:`Structure`).
    aero
        The aerodynamic recursion with ``m = 1 + 2n`` inputs ``[alpha, h qb, (h/U) qb']``
        and ``n`` outputs ``y`` (m^2): the vortex lattice's delay-line recursion, or any
        object with ``dense() -> (A, B, C, D)``.
    scale, thickness, velocity, force_factor
        (b,) per sample: frequency scale s, h (m), U (m/s), and
        ``g = 0.5 rho_air U^2 / (rho_plate h^2 c^2)`` (so that ``g y`` is in 1/s^2).
    step_length
        Aerodynamic step in metres; ``dt = step_length / U`` per sample.
    sim_time, rms_fraction
        Simulated time (s); outputs use the samples with ``t >= (1 - rms_fraction) sim_time``.
    angle_of_attack
        Steady angle of attack, rad.
    q0, qd0
        (b, n) initial ``qb`` and ``qb'`` (default zero).
    subiteration_tol, max_subiterations
        Fluid-structure subiteration: stop when the generalized forces change by less than
        ``tol * max(|f|_inf, 1e-9 (omega_1 s)^2)`` between corrector passes, or after
        ``max_subiterations`` passes; 0 is Hamming's classical PMECME (the first corrector
        value goes to the final modifier: two derivatives per structural step).
    divergence_limit
        A sample with ``|qb|_inf`` above this, or non-finite, is failed and frozen.
    record
        Also return the modal and tip histories.
    blas_threads
        BLAS threads during the march (default 1: parallelize over processes instead);
        ``None`` keeps the process setting.
    omega_dt_max
        Largest ``omega_max s dt`` of one structural step: a sample whose aerodynamic
        step exceeds it takes ``ceil(omega_max s dt / omega_dt_max)`` structural substeps
        per aerodynamic step, all with the load of the step's end (``inf``: never, the
        paper's scheme). Hamming's method is unstable beyond about 0.75.
    chunk_size
        Samples marched together (a batch is split into chunks of similar step counts
        whose wake histories stay in cache); results do not depend on it.
    threads
        Chunks marched concurrently in this many threads (the kernel and BLAS release
        the GIL); results do not depend on it.
    kernel
        ``"simd"`` (default, vectorized over samples) or ``"scalar"`` (the per-sample loop,
        its reference); they agree to round-off.
    saturate, saturation_tol, saturation_cycles, saturation_floor
        Run to saturation: ``sim_time`` becomes a cap, and each sample stops at the first
        tip maximum where its last ``saturation_cycles + 1`` maxima (cubic Hermite
        interpolated) differ by at most ``saturation_tol`` of the largest, or where the
        whole last cycle stayed below ``saturation_floor`` (``|w_tip / h|``, decayed).
        Its outputs are then over those last ``saturation_cycles`` cycles (from maximum
        to maximum, trapezoids); a sample that never settles keeps the fixed-time
        outputs of the cap. A settled sample takes no further step.
    substep_load
        The wake part of the load over a step's structural substeps: ``"hold"`` (its
        value at the step's end) or ``"linear"`` (interpolated from the step's start; the
        same bits with one substep); ``None`` (default) takes :data:`SUBSTEP_LOAD`.
    loop
        Time loop of the SIMD kernel: ``"compiled"`` (one compiled call per chunk) or
        ``"python"`` (one product and kernel call per step, the former path); ``None``
        (default) takes :data:`DEFAULT_LOOP`. They agree to round-off.

    Returns
    -------
    MarchResult
        ``rms_tip`` (root mean square) and ``peak_tip`` of ``w_tip / h`` over the window;
        ``lco_frequency_hz`` from the spacing of the tip maxima in the window (0 when fewer
        than two), whether the motion decays or is a limit cycle. With ``saturate`` also
        ``settled`` and ``settle_time``.
    """
    kw = dict(
        step_length=step_length, sim_time=sim_time, rms_fraction=rms_fraction,
        angle_of_attack=angle_of_attack, subiteration_tol=subiteration_tol,
        max_subiterations=max_subiterations, divergence_limit=divergence_limit,
        record=record, omega_dt_max=omega_dt_max, kernel=kernel, saturate=bool(saturate),
        saturation_tol=float(saturation_tol), saturation_cycles=int(saturation_cycles),
        saturation_floor=float(saturation_floor), loop=DEFAULT_LOOP if loop is None else loop,
    )  # fmt: skip
    if kw["loop"] not in LOOPS:
        raise UQInputError("loop", f"unknown time loop {loop!r}", f"use one of {', '.join(LOOPS)}")
    kw["substep_load"] = SUBSTEP_LOAD if substep_load is None else substep_load
    if kw["substep_load"] not in SUBSTEP_LOADS:
        raise UQInputError(
            "options.substep_load", f"unknown load over the substeps {substep_load!r}",
            f"use one of {', '.join(SUBSTEP_LOADS)}",
        )  # fmt: skip
    if kernel not in KERNELS:
        raise UQInputError(
            "options.kernel", f"unknown kernel {kernel!r}", f"use one of {', '.join(KERNELS)}"
        )
    s_all = np.atleast_1d(np.asarray(scale, dtype=float))
    b_all = s_all.shape[0]
    if kernel == "simd" and kw["loop"] == "compiled":
        blas_threads = None  # no BLAS call in the march (and limiting it costs ~3 ms)
    with _blas_threads(blas_threads):
        if b_all <= chunk_size:
            return _march_chunk(
                structure, aero, s_all, thickness, velocity, force_factor, q0, qd0, **kw
            )
        cols = [
            np.broadcast_to(np.asarray(a, dtype=float), (b_all,))
            for a in (thickness, velocity, force_factor)
        ]
        n_modes = np.asarray(structure.omega).shape[0]
        q0a = np.zeros((b_all, n_modes)) if q0 is None else np.asarray(q0, dtype=float)
        qd0a = np.zeros((b_all, n_modes)) if qd0 is None else np.asarray(qd0, dtype=float)
        order = np.argsort(cols[1], kind="stable")  # similar U -> similar step counts
        chunks = [order[lo : lo + chunk_size] for lo in range(0, b_all, chunk_size)]

        def run(idx: NDArray[np.intp]) -> MarchResult:
            args = (s_all[idx], *(c[idx] for c in cols), q0a[idx], qd0a[idx])
            return _march_chunk(structure, aero, *args, **kw)

        if threads > 1:
            from concurrent.futures import ThreadPoolExecutor

            with ThreadPoolExecutor(max_workers=int(threads)) as pool:
                results = list(pool.map(run, chunks))
        else:
            results = [run(idx) for idx in chunks]
    return _merge(list(zip(chunks, results)), b_all)


def _merge(parts: list[tuple[NDArray[np.intp], MarchResult]], b: int) -> MarchResult:
    """Assemble chunk results in the original sample order."""
    first = parts[0][1]
    out = MarchResult(
        rms_tip=np.empty(b), peak_tip=np.empty(b), lco_frequency_hz=np.empty(b),
        n_steps=np.empty(b, dtype=np.int64), dt=np.empty(b),
        final_state=np.empty((b, first.final_state.shape[1])),
        substeps=np.empty(b, dtype=np.int64),
    )  # fmt: skip
    names = ["rms_tip", "peak_tip", "lco_frequency_hz", "n_steps", "dt", "final_state", "substeps"]
    if first.corrector_passes is not None:
        out.corrector_passes = np.empty(b, dtype=np.int64)
        names.append("corrector_passes")
    if first.settled is not None:
        out.settled = np.empty(b, dtype=bool)
        out.settle_time = np.empty(b)
        names += ["settled", "settle_time"]
    n_hist = max(r.q_history.shape[0] for _, r in parts) if first.q_history is not None else 0
    if first.q_history is not None:
        out.q_history = np.full((n_hist, b, first.q_history.shape[2]), np.nan)
        out.tip_history = np.full((n_hist, b), np.nan)
    for idx, r in parts:
        for name in names:
            getattr(out, name)[idx] = getattr(r, name)
        out.failures.update({int(idx[i]): why for i, why in r.failures.items()})
        out.max_subiterations_used = max(out.max_subiterations_used, r.max_subiterations_used)
        if r.q_history is not None:
            out.q_history[: r.q_history.shape[0], idx] = r.q_history
            out.tip_history[: r.tip_history.shape[0], idx] = r.tip_history
    return out


def _rows_dot(a: Array, B: Array) -> Array:
    """``a @ B`` for (b, k) @ (k, m) (or (k,)), summed in a fixed order per row.

    BLAS picks its blocking, and so its rounding, by the batch size; this does not, so a
    sample's value never depends on the batch it is in.
    """
    B2 = B[:, None] if B.ndim == 1 else B
    out = a[:, :1] * B2[0]
    for i in range(1, a.shape[1]):
        out = out + a[:, i : i + 1] * B2[i]
    return out[:, 0] if B.ndim == 1 else out


def _march_chunk(
    structure: Structure,
    aero: Any,
    scale: Array,
    thickness: Any,
    velocity: Any,
    force_factor: Any,
    q0: Array | None,
    qd0: Array | None,
    *,
    step_length: float,
    sim_time: float,
    rms_fraction: float,
    angle_of_attack: float,
    subiteration_tol: float,
    max_subiterations: int,
    divergence_limit: float,
    record: bool,
    omega_dt_max: float,
    kernel: str = "simd",
    saturate: bool = False,
    saturation_tol: float = 1.0e-4,
    saturation_cycles: int = 5,
    saturation_floor: float = 1.0e-4,
    loop: str = "compiled",
    substep_load: str = SUBSTEP_LOAD,
) -> MarchResult:
    """:func:`march` for one chunk of samples.

    The chunk is padded to whole tiles with samples of zero steps (never run), so every
    per-step product and kernel loop has the same shape whatever the batch.
    """
    omega = np.asarray(structure.omega, dtype=float)
    n = omega.shape[0]
    zeta = float(structure.damping_ratio)
    tri, coef = compact_cubic(structure.cubic)
    tip_shape = np.ascontiguousarray(structure.tip_shape, dtype=float)

    s_real = np.atleast_1d(np.asarray(scale, dtype=float))
    b_real = s_real.shape[0]
    b = -(-b_real // TILE) * TILE
    pad = (0, b - b_real)

    def padded(a: Any) -> Array:
        return np.pad(np.broadcast_to(np.asarray(a, dtype=float), (b_real,)), pad, mode="edge")

    s_in = padded(s_real)
    h_in, U_in, g_in = padded(thickness), padded(velocity), padded(force_factor)
    dt_in = step_length / U_in
    steps_in = np.ceil(sim_time / dt_in - 1e-9).astype(np.int64)
    steps_in[b_real:] = 0  # padding: never runs
    t_start = (1.0 - rms_fraction) * sim_time * (1.0 - 1e-12)

    order = np.argsort(-steps_in, kind="stable")
    steps = np.ascontiguousarray(steps_in[order])
    dt = np.ascontiguousarray(dt_in[order])
    h = np.ascontiguousarray(h_in[order])
    hU = np.ascontiguousarray((h_in / U_in)[order])
    g = np.ascontiguousarray(g_in[order])
    s = s_in[order]
    kl = np.ascontiguousarray((omega[None, :] * s[:, None]) ** 2)
    cl = np.ascontiguousarray(2.0 * zeta * omega[None, :] * s[:, None])
    s2 = np.ascontiguousarray(s**2)
    fscale = 1e-9 * (omega[0] * s) ** 2
    wdt = float(omega.max()) * s * dt
    nsub = np.maximum(1, np.ceil(wdt / omega_dt_max - 1e-12)).astype(np.int64)

    z = np.zeros((b, 2 * n))
    if q0 is not None:
        z[:b_real, :n] = np.asarray(q0, dtype=float)
    if qd0 is not None:
        z[:b_real, n:] = np.asarray(qd0, dtype=float)
    z = z[order]

    compiled = kernel == "simd" and loop == "compiled"
    sa = step_form(aero, 0 if compiled else b // TILE)  # the compiled loop has its own
    alpha = float(angle_of_attack)
    n_max_steps = int(steps[0]) if b else 0

    zh = np.zeros((4, b, 2 * n))  # ring buffers over structural steps
    fh = np.zeros((4, b, 2 * n))
    zh[0] = z
    p_prev = np.zeros((b, 2 * n))
    c_prev = np.zeros((b, 2 * n))
    z_end = z.copy()
    sum2 = np.zeros(b)
    count = np.zeros(b)
    peak = np.zeros(b)
    first_max = np.zeros(b)
    last_max = np.zeros(b)
    n_max = np.zeros(b, dtype=np.int64)
    prev_v = _rows_dot(z[:, n:], tip_shape)
    failed = np.zeros(b, dtype=bool)
    fail_t = np.zeros(b)
    if record:
        q_hist = np.full((n_max_steps + 1, b, n), np.nan)
        tip_hist = np.full((n_max_steps + 1, b), np.nan)
        q_hist[0] = z[:, :n]
        tip_hist[0] = _rows_dot(z[:, :n], tip_shape)
    else:
        q_hist = np.zeros((1, 1, n))
        tip_hist = np.zeros((1, 1))
    if 0.0 >= t_start:  # the initial state is in the window only when rms_fraction == 1
        tip0 = _rows_dot(z[:, :n], tip_shape)
        sum2 += tip0**2
        count += 1.0
        peak[:] = np.abs(tip0)

    # f at step 0: the aerodynamic load of the initial state with an empty wake
    u0 = np.zeros((b, 1 + 2 * n))
    u0[:, 0] = alpha
    u0[:, 1 : 1 + n] = h[:, None] * z[:, :n]
    u0[:, 1 + n :] = hU[:, None] * z[:, n:]
    y0 = _rows_dot(u0, sa.D.T)
    acc0 = (
        g[:, None] * y0
        - cl * z[:, n:]
        - kl * z[:, :n]
        - s2[:, None] * cubic_force(np.asarray(structure.cubic, float).reshape(n, n**3).T, z[:, :n])
    )
    fh[0] = np.hstack([z[:, n:], acc0])

    smp = Samples(
        n_steps=steps, nsub=nsub, dt=dt, hs=np.ascontiguousarray(dt / nsub), h=h, hU=hU, g=g,
        gh=np.ascontiguousarray(g * h), ghU=np.ascontiguousarray(g * hU),
        kl=np.ascontiguousarray(kl.T), cl=np.ascontiguousarray(cl.T), s2=s2,
        fscale=np.ascontiguousarray(fscale),
    )  # fmt: skip
    cpl = Coupling(
        Bn=sa.Bn, Cy=sa.Cy, Cu=sa.Cu, D=np.ascontiguousarray(sa.D), alpha=alpha, tri=tri,
        coef=coef, tip_shape=tip_shape, tol=float(subiteration_tol),
        max_sub=int(max_subiterations), limit=float(divergence_limit),
        t_start=float(t_start), record=bool(record), saturate=bool(saturate),
        sat_tol=float(saturation_tol), sat_floor=float(saturation_floor),
        sat_cycles=int(saturation_cycles),
    )  # fmt: skip
    nr = int(saturation_cycles) + 1 if saturate else 1
    win = Window(
        sum2, count, peak, first_max, last_max, n_max, prev_v, failed, fail_t, z_end, q_hist,
        tip_hist, prev_tip=_rows_dot(z[:, :n], tip_shape), cyc_int=np.zeros(b),
        cyc_peak=np.zeros(b), n_cyc=np.zeros(b, dtype=np.int64), ring_amp=np.zeros((b, nr)),
        ring_t=np.zeros((b, nr)), ring_int=np.zeros((b, nr)), ring_peak=np.zeros((b, nr)),
        settled=np.zeros(b, dtype=bool), settle_t=np.zeros(b), sat_rms=np.zeros(b),
        sat_peak=np.zeros(b), sat_freq=np.zeros(b), passes=np.zeros(b, dtype=np.int64),
    )  # fmt: skip
    if kernel == "simd":  # (component, sample) layout, history newest first
        state: tuple = (
            tuple(np.ascontiguousarray(a.T) for a in zh),
            tuple(np.ascontiguousarray(a.T) for a in fh),
            np.zeros((2 * n, b)),
            np.zeros((2 * n, b)),
        )
    else:  # (sample, component) layout, ring buffer over structural steps
        state = (zh, fh, p_prev, c_prev)
    if compiled:
        max_sub = _compiled_loop(sa, state, smp, cpl, win, substep_load)
    else:
        max_sub = _time_loop(kernel, sa, n_max_steps, state, smp, cpl, win, substep_load)

    with np.errstate(invalid="ignore", divide="ignore"):
        rms = np.sqrt(sum2 / np.maximum(count, 1.0))
        span = last_max - first_max
        freq = np.where(n_max >= 2, (n_max - 1) / np.where(span > 0, span, 1.0), 0.0)
    settled = win.settled
    if saturate:  # settled samples: the statistics of their settled cycles
        rms = np.where(settled, win.sat_rms, rms)
        peak = np.where(settled, win.sat_peak, peak)
        freq = np.where(settled, win.sat_freq, freq)
    inv = np.empty_like(order)
    inv[order] = np.arange(b)
    inv = inv[:b_real]  # the real samples, in the order given
    failures = {
        int(
            order[i]
        ): f"diverged: |w/h| > {divergence_limit:g} or non-finite at t = {fail_t[i]:.4g} s"
        for i in np.flatnonzero(failed)
    }
    result = MarchResult(
        rms_tip=rms[inv],
        peak_tip=peak[inv],
        lco_frequency_hz=freq[inv],
        n_steps=steps[inv],  # as planned, or cut where a sample settled
        dt=dt_in[:b_real].copy(),
        failures=failures,
        max_subiterations_used=max_sub,
        final_state=z_end[inv],
        substeps=nsub[inv],
    )
    if compiled:
        result.corrector_passes = win.passes[inv]
    if saturate:
        result.settled = settled[inv]
        result.settle_time = np.where(settled, win.settle_t, steps * dt)[inv]
    for i in failures:
        result.rms_tip[i] = result.peak_tip[i] = result.lco_frequency_hz[i] = np.nan
    if record:
        result.q_history = q_hist[:, inv]
        result.tip_history = tip_hist[:, inv]
    return result
