"""The aerodynamic recursion in the form the coupled march steps it: one product per step.

:func:`step_form` adapts the vortex lattice's delay-line recursion
(:class:`uq_deltawing.vlm.AeroRecursion`) or any dense ``(A, B, C, D)`` recursion to
:class:`StepAero`, whose wake history is kept in tiles of ``TILE`` samples so that the
per-step product has one fixed shape whatever the batch. :class:`NullAero` switches the
aerodynamics off.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from uq_deltawing.kernel_common import TILE

Array = NDArray[np.float64]

__all__ = ["DelayLineAero", "DenseAero", "NullAero", "StepAero", "step_form"]


class NullAero:
    """Aerodynamics switched off: zero force (energy checks, structure-only runs)."""

    def __init__(self, n_outputs: int, n_inputs: int) -> None:
        self.n_outputs = n_outputs
        self.n_inputs = n_inputs

    def initial_state(self, batch: int) -> Array:
        return np.zeros((batch, 0))

    def output(self, state: Array, u: Array) -> Array:
        return np.zeros((u.shape[0], self.n_outputs))

    def advance(self, state: Array, u: Array) -> Array:
        return state

    def dense(self) -> tuple[Array, Array, Array, Array]:
        r, m = self.n_outputs, self.n_inputs
        return np.zeros((0, 0)), np.zeros((0, m)), np.zeros((r, 0)), np.zeros((r, m))


class StepAero:
    """An aerodynamic recursion written so one step is one matrix product per tile.

    Samples are held in tiles of ``TILE`` columns (``(n_tiles, rows, TILE)`` arrays); per
    step and tile, with the stored history ``H_k`` (p, TILE), ``P = M^T H_k``
    (p_new + r, TILE) and then

        new_k        = P[:p_new] + Bn u_k               (what enters the history)
        y_free_{k+1} = P[p_new:] + Cy new_k + Cu u_k
        y_{k+1}      = y_free_{k+1} + D u_{k+1}

    Every product has the same shape whatever the batch, so a sample's arithmetic does not
    depend on the batch it runs in (BLAS picks its blocking, and so its rounding, by shape).
    Two realizations: a delay line of shed trailing-edge circulations (the vortex lattice,
    a ring buffer so nothing is copied) and a dense state ``x`` (any (A, B, C, D)).
    """

    MT: Array  # (p_new + r, p)
    Bn: Array
    Cy: Array
    Cu: Array
    D: Array
    p_new: int

    def history(self, n_tiles: int) -> Array:
        """(n_tiles, p, TILE) history of the first ``n_tiles`` tiles (a view)."""
        raise NotImplementedError

    def commit(self, new: Array, n_tiles: int) -> None:
        """Enter ``new`` (n_tiles, p_new, TILE) as the newest history entry."""
        raise NotImplementedError

    def zero_samples(self, idx: NDArray[np.intp]) -> None:
        """Clear the history of the samples ``idx`` (failed samples)."""
        raise NotImplementedError

    def product(self, n_tiles: int, out: Array) -> None:
        """``out[:n_tiles] = M^T H_k`` tile by tile (fixed (p_new + r, p) @ (p, TILE))."""
        if self.MT.shape[1]:
            np.matmul(self.MT, self.history(n_tiles), out=out[:n_tiles])


class DelayLineAero(StepAero):
    """Adapter of :class:`uq_deltawing.vlm.AeroRecursion` (delay-line form).

    Uses its matrices ``t_u, t_delay, c_u, c_delay, d_u``:
    ``g_k = T_u u_k - sum_d T_d g_{k-d}``, ``y_k = sum_d C_d g_{k-d} + D_u u_k + C_u u_{k-1}``.
    The wake part of ``y_{k+1}`` is ``C_1 g_k + sum_{d<L} C_{d+1} g_{k-d}``, so both come
    from the window of step k in one product. The ring buffer holds each entry twice
    (blocks ``pos`` and ``pos + L``), so the window is one contiguous block of rows.
    """

    def __init__(self, rec: Any, n_tiles: int) -> None:
        t_delay = np.asarray(rec.t_delay, dtype=float)  # (L, ns, ns)
        c_delay = np.asarray(rec.c_delay, dtype=float)  # (L, r, ns)
        L, ns, _ = t_delay.shape
        r = c_delay.shape[1]
        # window oldest first: block i holds delay L - i
        t_win = -t_delay[::-1].transpose(0, 2, 1).reshape(L * ns, ns)
        c_shift = np.zeros_like(c_delay)
        c_shift[: L - 1] = c_delay[1:]  # coefficient of g_{k-d} in y_{k+1}, d = 1..L
        c_win = c_shift[::-1].transpose(0, 2, 1).reshape(L * ns, r)
        self.MT = np.ascontiguousarray(np.hstack([t_win, c_win]).T)
        self.Bn = np.ascontiguousarray(rec.t_u, dtype=float)
        self.Cy = np.ascontiguousarray(c_delay[0])
        self.Cu = np.ascontiguousarray(rec.c_u, dtype=float)
        self.D = np.ascontiguousarray(rec.d_u, dtype=float)
        self.p_new = ns
        self.L, self.ns = L, ns
        self.buf = np.zeros((n_tiles, 2 * L * ns, TILE))
        self.pos = L - 1  # window = blocks pos + 1 .. pos + L

    def history(self, n_tiles: int) -> Array:
        lo = (self.pos + 1) * self.ns
        return self.buf[:n_tiles, lo : lo + self.L * self.ns]

    def commit(self, new: Array, n_tiles: int) -> None:
        self.pos = (self.pos + 1) % self.L
        a, b = self.pos * self.ns, (self.pos + self.L) * self.ns
        self.buf[:n_tiles, a : a + self.ns] = new[:n_tiles]
        self.buf[:n_tiles, b : b + self.ns] = new[:n_tiles]

    def zero_samples(self, idx: NDArray[np.intp]) -> None:
        self.buf[idx // TILE, :, idx % TILE] = 0.0


class DenseAero(StepAero):
    """Any recursion given by its dense (A, B, C, D); the state is x itself."""

    def __init__(self, A: Array, B: Array, C: Array, D: Array, n_tiles: int) -> None:
        A, B, C, D = (np.asarray(a, dtype=float) for a in (A, B, C, D))
        nx = A.shape[0]
        self.MT = np.ascontiguousarray(np.vstack([A, C @ A])) if nx else np.zeros((C.shape[0], 0))
        self.Bn = np.ascontiguousarray(B)
        self.Cy = np.zeros((C.shape[0], nx))
        self.Cu = np.ascontiguousarray(C @ B) if nx else np.zeros_like(D)
        self.D = np.ascontiguousarray(D)
        self.p_new = nx
        self.x = np.zeros((n_tiles, nx, TILE))

    def history(self, n_tiles: int) -> Array:
        return self.x[:n_tiles]

    def commit(self, new: Array, n_tiles: int) -> None:
        self.x[:n_tiles] = new[:n_tiles]

    def zero_samples(self, idx: NDArray[np.intp]) -> None:
        self.x[idx // TILE, :, idx % TILE] = 0.0


def step_form(aero: Any, n_tiles: int) -> StepAero:
    """The one-product-per-step form of an aerodynamic recursion (see :class:`StepAero`)."""
    if all(hasattr(aero, a) for a in ("t_delay", "c_delay", "t_u", "c_u", "d_u")):
        return DelayLineAero(aero, n_tiles)
    return DenseAero(*aero.dense(), n_tiles)
