"""The version space of a separable two-class problem: every boundary that fits the labels.

For features ``z_i`` (a constant appended, so the intercept is a coordinate) and classes
``s_i = +-1``, the linear boundaries ``u . z = 0`` that put every training point on its
own side form the polyhedral cone ``{u : s_i u . z_i >= 0}``. With a uniform prior on
the directions of ``u`` and noise-free labels (a region label is exact: the response is
on one side of the threshold or the other), the posterior is uniform on that cone's
intersection with the unit sphere. Sampling it by hit-and-run in the unit ball (Smith
1984; the direction of a uniform point of ``ball & cone`` is uniform on ``sphere &
cone``) gives a committee for query-by-committee (Seung, Opper & Sompolinsky 1992) and
its centroid, the Bayes point (Herbrich, Graepel & Campbell 2001), which approximates the
posterior's majority vote by one linear boundary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog

__all__ = ["VersionSpace", "separating_direction", "hit_and_run", "sample_version_space"]

#: Smallest normalized LP margin for which the classes count as separable.
MARGIN_TOL = 1e-7


@dataclass
class VersionSpace:
    """Samples of the version space, or the reason there is none.

    Attributes
    ----------
    samples
        (members, features + 1) unit vectors ``u``: region 2 where ``u . [z, 1] > 0``;
        empty when the classes are not separable.
    margin
        The LP's normalized margin ``min_i s_i u . z_i / |z_i|`` at its optimum (> 0:
        separable).
    reason
        Why the samples are empty (``""`` when they are not).
    """

    samples: NDArray[np.float64]
    margin: float
    reason: str

    @property
    def separable(self) -> bool:
        """Whether the classes are separable (the version space is not empty)."""
        return len(self.samples) > 0

    def centroid(self) -> NDArray[np.float64]:
        """The Bayes point: the normalized mean of the sampled unit vectors."""
        m = self.samples.mean(axis=0)
        return m / np.linalg.norm(m)

    def votes(self, Z: NDArray[np.float64], chunk: int = 4096) -> NDArray[np.float64]:
        """Fraction of the samples that put each row of ``Z`` (features, 1) in region 2."""
        out = np.empty(len(Z))
        for i in range(0, len(Z), chunk):
            out[i : i + chunk] = (Z[i : i + chunk] @ self.samples.T > 0).mean(axis=1)
        return out


def augment(F: NDArray[np.float64]) -> NDArray[np.float64]:
    """Features with a constant column appended (the intercept as a coordinate)."""
    return np.hstack([F, np.ones((len(F), 1))])


def separating_direction(
    Z: NDArray[np.float64], s: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float]:
    """A strictly feasible point of the cone, by the LP ``max delta`` subject to
    ``s_i u . z_i / |z_i| >= delta`` and ``|u_j| <= 1``; returns ``u`` and ``delta``."""
    A = s[:, None] * Z / np.linalg.norm(Z, axis=1, keepdims=True)
    D = Z.shape[1]
    cost = np.zeros(D + 1)
    cost[-1] = -1.0
    res = linprog(
        cost,
        A_ub=np.hstack([-A, np.ones((len(Z), 1))]),
        b_ub=np.zeros(len(Z)),
        bounds=[(-1.0, 1.0)] * D + [(None, 1.0)],
        method="highs",
    )
    if res.status != 0:
        return np.zeros(D), 0.0
    return res.x[:D], float(res.x[-1])


def hit_and_run(
    A: NDArray[np.float64],
    start: NDArray[np.float64],
    n_samples: int = 2000,
    chains: int = 50,
    burn: int = 200,
    thin: int = 5,
    seed: int = 0,
) -> NDArray[np.float64]:
    """Unit directions of uniform samples of ``{u : A u >= 0, |u| <= 1}`` by hit-and-run.

    ``chains`` chains start at ``start`` (strictly inside), each takes ``burn`` steps,
    then keeps every ``thin``-th point until ``n_samples`` are kept in all. Each step
    draws a direction uniformly on the sphere and a point uniformly on the chord of the
    set along it. Seeded, so the samples are a property of the data.
    """
    rng = np.random.default_rng(seed)
    D = A.shape[1]
    u = np.tile(start, (chains, 1))
    per_chain = -(-n_samples // chains)
    kept = []
    for step in range(burn + per_chain * thin):
        d = rng.standard_normal((chains, D))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        a, b = u @ A.T, d @ A.T  # a > 0 inside; a + t b >= 0 on the chord
        ud, uu = (u * d).sum(axis=1), (u * u).sum(axis=1)
        root = np.sqrt(np.maximum(ud**2 - uu + 1.0, 0.0))
        lo, hi = -ud - root, -ud + root
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -a / b
        lo = np.maximum(lo, np.where(b > 0, t, -np.inf).max(axis=1))
        hi = np.minimum(hi, np.where(b < 0, t, np.inf).min(axis=1))
        r = rng.random(chains)
        u = u + (lo + r * np.maximum(hi - lo, 0.0))[:, None] * d
        if step >= burn and (step - burn) % thin == thin - 1:
            kept.append(u.copy())
    S = np.concatenate(kept)[:n_samples]
    return S / np.linalg.norm(S, axis=1, keepdims=True)


def sample_version_space(
    F: NDArray[np.float64], region2: NDArray[np.bool_], n_samples: int = 2000, seed: int = 0
) -> VersionSpace:
    """The version space of linear boundaries on features ``F`` (an intercept added) that
    put every ``region2`` row on the positive side and every other row on the negative
    side; empty, with the reason, when the classes are not separable in ``F``."""
    Z = augment(F)
    s = np.where(region2, 1.0, -1.0)
    empty = np.empty((0, Z.shape[1]))
    if region2.all() or not region2.any():
        return VersionSpace(empty, 0.0, "one class only")
    u, margin = separating_direction(Z, s)
    if margin <= MARGIN_TOL:
        return VersionSpace(
            empty,
            margin,
            f"the classes are not separable in these features (LP margin {margin:.2e})",
        )
    A = s[:, None] * Z
    start = 0.5 * u / np.linalg.norm(u)
    return VersionSpace(hit_and_run(A, start, n_samples, seed=seed), margin, "")
