"""Space-filling choice among candidate points: the default of :meth:`Surrogate.suggest`.

Candidates are Monte Carlo samples of the inputs, so their mean and standard deviation
standardize the coordinates (an input in pascals and one in metres count alike), and a
candidate's local count is the input density.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqcore.errors import UQInputError


def standardizer(candidates: NDArray[np.float64]):
    """The map ``x -> (x - mean) / std`` of the candidates (std 1 for a constant column)."""
    center = candidates.mean(axis=0)
    scale = candidates.std(axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    return lambda X: (np.asarray(X, dtype=float) - center) / scale


def min_distances(points: NDArray[np.float64], to: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distance from each row of ``points`` to its nearest row of ``to`` (inf if none)."""
    out = np.full(len(points), np.inf)
    for row in to:  # few design points, many candidates: one pass per design point
        np.minimum(out, np.sqrt(((points - row) ** 2).sum(axis=1)), out=out)
    return out


def maximin_indices(
    X: ArrayLike,
    candidates: ArrayLike,
    n: int,
    pool: NDArray[np.bool_] | None = None,
    weight: NDArray[np.float64] | None = None,
    cap: float = np.inf,
) -> NDArray[np.int64]:
    """Greedy maximin: ``n`` candidates, each farthest from the design and earlier picks.

    Distances are in standardized coordinates; ``pool`` restricts the choice, ``weight``
    multiplies the distance (e.g. a density weight); ``cap`` caps the distance, so that
    with a weight the distance only keeps picks apart instead of pulling them into the
    tails. Ties go to the lowest index, so the choice is deterministic.
    """
    C = np.asarray(candidates, dtype=float)
    std = standardizer(C)
    Z = std(C)
    dmin = min_distances(Z, std(np.asarray(X, dtype=float).reshape(-1, C.shape[1])))
    allowed = np.ones(len(C), bool) if pool is None else np.asarray(pool, bool).copy()
    w = np.ones(len(C)) if weight is None else np.asarray(weight, dtype=float)
    chosen: list[int] = []
    for _ in range(int(n)):
        if not allowed.any():
            break
        crit = np.where(allowed, np.minimum(dmin, min(cap, 1e300)) * w, -np.inf)
        k = int(np.argmax(crit))
        chosen.append(k)
        allowed[k] = False
        np.minimum(dmin, np.sqrt(((Z - Z[k]) ** 2).sum(axis=1)), out=dmin)
    return np.asarray(chosen, dtype=np.int64)


def check_batch(n: int) -> int:
    """The batch size ``n`` of a suggestion, checked (an integer >= 1)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise UQInputError("design.batch", f"must be an integer >= 1, got {n!r}", "e.g. batch = 1")
    return int(n)
