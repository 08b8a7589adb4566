"""Planar wake of vortex rings shed from the trailing edge and convected at U.

The force-free wake condition is not imposed (Attar & Dowell 2006, sec. II.B.2): in the
wing frame each shed ring moves downstream by the step length ``U dt`` per step, so the
ring of age ``d`` (d = 1 the newest) of strip ``j`` always occupies the same place: between
``d - 1`` and ``d`` step lengths behind the trailing segment of the strip's trailing-edge
ring. Its circulation is the trailing-edge ring circulation ``d`` steps earlier (the
unsteady Kutta condition of Katz & Plotkin, sec. 13.12).
"""

from __future__ import annotations

import math

import numpy as np

from uq_deltawing.lattice import Lattice
from uqcore.errors import UQInputError

__all__ = ["FAR_WAKES", "buffer_rings", "n_wake_rows", "wake_rings"]

FAR_WAKES = ("drop", "semi-infinite")
#: length, in reference chords, standing in for "infinity" for a semi-infinite last row
_FAR = 1.0e5


def n_wake_rows(wake_chords: float, reference_chord: float, step_length: float) -> int:
    """Number of wake rows kept: ``wake_chords`` reference chords of wake, at least one."""
    return max(1, int(math.floor(wake_chords * reference_chord / step_length + 1e-9)))


def wake_rings(
    lattice: Lattice,
    step_length: float,
    n_rows: int,
    far_wake: str = "drop",
    offset: float = 0.0,
) -> np.ndarray:
    """Wake-ring vertices (n_rows, n_spanwise, 4, 2), row ``d - 1`` holding the age-``d`` rings.

    Row ``d - 1`` spans ``d - 1 + offset`` to ``d + offset`` step lengths behind the
    trailing segment of the trailing-edge rings (``offset`` 0: the paper's wake, 0.5: each
    shed vortex at the middle of the path it travelled in its step).

    ``far_wake="drop"`` truncates the wake after ``n_rows`` rows (older rings are dropped,
    as in the paper's 3-chord wake); ``"semi-infinite"`` extends the trailing legs of the
    oldest row far downstream, so the dropped wake is replaced by a lumped horseshoe with the
    oldest kept circulation (steady loads then equal those of an infinite planar wake).
    """
    if far_wake not in FAR_WAKES:
        raise UQInputError(
            "far_wake", f"unknown far-wake model {far_wake!r}", f"use one of {FAR_WAKES}"
        )
    te = lattice.rings[lattice.trailing_edge]
    inboard, outboard = te[:, 3], te[:, 2]  # (ns, 2) trailing segment of the TE rings
    if offset:
        lead = ((np.arange(n_rows, dtype=float) + offset) * step_length)[:, None]
    else:  # the paper's wake, bit for bit
        lead = (np.arange(n_rows, dtype=float) * step_length)[:, None]
    trail = lead + step_length
    if offset and far_wake == "drop":  # the wake still ends n_rows step lengths behind
        trail[-1] -= offset * step_length
    if far_wake == "semi-infinite":
        trail[-1] = lead[-1] + _FAR * lattice.reference_chord
    shift_l = np.stack([lead, np.zeros_like(lead)], axis=-1)  # (rows, 1, 2)
    shift_t = np.stack([trail, np.zeros_like(trail)], axis=-1)
    a = inboard[None] + shift_l
    b = outboard[None] + shift_l
    c = outboard[None] + shift_t
    d = inboard[None] + shift_t
    return np.stack([a, b, c, d], axis=2)


def buffer_rings(lattice: Lattice, length: float) -> np.ndarray:
    """Rings (n_spanwise, 4, 2) extending each trailing-edge ring ``length`` downstream.

    Carrying the current trailing-edge circulation, a buffer ring cancels the trailing
    segment of its trailing-edge ring and puts it ``length`` farther downstream, with the
    side legs in between (the trailing-edge ring stretched, as in Katz & Plotkin sec. 13.12).
    """
    te = lattice.rings[lattice.trailing_edge]
    inboard, outboard = te[:, 3], te[:, 2]
    shift = np.array([float(length), 0.0])
    return np.stack([inboard, outboard, outboard + shift, inboard + shift], axis=1)
