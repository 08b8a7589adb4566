"""Analytic bifurcation models with exact exceedance probabilities and means.

Each model is a response ``y = F(m(x))`` of a scalar *margin* ``m`` past a bifurcation,

.. math::  m(x) = \\sum_i w_i (x_i - 1) + k (x_1 - 1)^2 - c ,

with the boundary ``m = 0``, curved when ``k != 0``. Two onsets ``F`` (nondecreasing):

``"jump"`` (subcritical-like, discontinuous)
    ``F = eps h e^{m}`` below the boundary (a small, nonzero rms), ``h (1 + m / 2)`` above.
``"sqrt"`` (supercritical, continuous with a kink)
    ``F = 0`` below, ``h sqrt(m)`` above: the limit-cycle amplitude of a Hopf normal form.
``"saturating"`` (supercritical, then saturating: an S-shaped branch)
    ``F = 0`` below, ``h tanh(sqrt(m))`` above: a square-root onset whose branch levels off
    towards ``h``, so no quadratic fits it over the whole post-bifurcation region (the
    delta wing's limit-cycle branches look like this).
``"bend"`` (supercritical, saturating, then re-steepening: a branch that bends twice)
    ``F = 0`` below, ``h [tanh(sqrt(2 m / m_b)) + b (tanh((m - m_b) / s) + tanh(m_b / s)) / 2]``
    above: the square-root onset levels off by ``m ~ m_b`` and then climbs again by
    ``b h`` over a width ``s`` around ``m_b`` (``bend_at``, ``bend_width``,
    ``bend_height``); an S-shaped branch between a few runs, which neither a quadratic in
    the inputs nor one in ``y^2`` follows.

Because ``F`` is monotone, ``y > L`` exactly when ``m > m_L`` (:meth:`OnsetModel.margin_at`),
and for independent normal inputs ``m = q(x_1) + R`` with ``q`` a quadratic and
``R ~ N(mu_R, s_R)`` the normal sum of the other terms. :meth:`OnsetModel.exceedance` and
:meth:`OnsetModel.mean` integrate that structure by Gauss-Legendre quadrature in
probability space, split where the integrand jumps or kinks, so they are exact to
quadrature error (~1e-10), far below any Monte Carlo tolerance.

The registered models (inputs ``x1 .. xd``, nominal 1; the defaults suit ``N(1, 0.1)``):

========================  ===  ======  =========================================
name                      d    onset   boundary
========================  ===  ======  =========================================
``subcritical-onset``     1    jump    ``x1 = 1.05`` (``m = 10 (x1 - 1) - 0.5``)
``supercritical-onset``   1    sqrt    ``x1 = 1.05``
``curved-boundary``       2    jump    parabola ``m = 5 z + 10 z2 + 100 z^2 - 1``
``boundary-4d``           4    sqrt    slightly curved hypersurface in 4 inputs
``bending-onset``         1    bend    ``x1 = 1.05``, the bend at ``x1 = 1.15``
========================  ===  ======  =========================================
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats
from scipy.optimize import brentq
from scipy.special import roots_legendre

from uqcore.errors import UQInputError
from uqcore.model import InputSpec, Model, OutputSpec
from uqcore.params import RandomParameter

ONSETS = ("jump", "sqrt", "saturating", "bend")
SMALL = 0.01  # eps: the pre-bifurcation response of the jump is below eps * height
N_QUAD = 96  # Gauss-Legendre nodes per smooth piece


def _gauss_normal(lo_u: NDArray, hi_u: NDArray, n: int = N_QUAD) -> tuple[NDArray, NDArray]:
    """Nodes (standard-normal deviates) and weights of ``int_{lo_u}^{hi_u} . du``, vectorized.

    ``lo_u, hi_u`` (shape (m,)) are probability-space bounds; returns (m, n) arrays such
    that ``sum(w * f(z))`` is ``E[f(Z); Phi(Z) in (lo_u, hi_u)]`` for ``Z ~ N(0, 1)``.
    """
    t, w = roots_legendre(n)
    lo_u, hi_u = np.asarray(lo_u, float)[:, None], np.asarray(hi_u, float)[:, None]
    u = lo_u + 0.5 * (t + 1.0) * (hi_u - lo_u)
    u = np.clip(u, np.nextafter(0.0, 1.0), np.nextafter(1.0, 0.0))  # rounding: no inf node
    return stats.norm.ppf(u), 0.5 * w * (hi_u - lo_u)


class OnsetModel(Model):
    """``y = F(m(x))``: a response past a bifurcation margin ``m`` (module docstring).

    Parameters
    ----------
    onset
        ``"jump"`` (subcritical-like), ``"sqrt"`` (supercritical) or ``"saturating"``.
    weights
        ``w_i``, one per input.
    curvature
        ``k``: the boundary term ``k (x1 - 1)^2``.
    offset
        ``c``: the boundary ``m = 0`` passes through ``x = 1`` only for ``c = 0``.
    height
        ``h``, the size of the post-bifurcation response.
    bend_at, bend_width, bend_height
        ``m_b > 0``, ``s > 0`` and ``b >= 0`` of the ``"bend"`` onset (ignored otherwise).
    """

    name: ClassVar[str] = "onset"
    dim: ClassVar[int] = 1
    outputs = (OutputSpec("y", "1", "response past the bifurcation margin m(x)"),)
    _defaults: ClassVar[dict] = {}

    def __init__(
        self,
        onset: str | None = None,
        weights: Sequence[float] | None = None,
        curvature: float | None = None,
        offset: float | None = None,
        height: float = 1.0,
        bend_at: float | None = None,
        bend_width: float | None = None,
        bend_height: float | None = None,
    ) -> None:
        d = self._defaults
        onset = d["onset"] if onset is None else onset
        if onset not in ONSETS:
            raise UQInputError(
                f"model.{self.name}.onset",
                f"unknown onset {onset!r}",
                "use jump, sqrt, saturating or bend",
            )
        weights = d["weights"] if weights is None else weights
        try:
            w = [float(v) for v in weights]
        except (TypeError, ValueError):
            raise UQInputError(
                f"model.{self.name}.weights", "must be a list of numbers", f"give {self.dim}"
            ) from None
        if len(w) != self.dim or not all(np.isfinite(w)) or w[0] == 0:
            raise UQInputError(
                f"model.{self.name}.weights",
                f"needs {self.dim} finite numbers, the first nonzero; got {weights!r}",
                f"give {self.dim} numbers",
            )
        scalars = {
            "curvature": d["curvature"] if curvature is None else curvature,
            "offset": d["offset"] if offset is None else offset,
            "height": height,
            "bend_at": d.get("bend_at", 1.0) if bend_at is None else bend_at,
            "bend_width": d.get("bend_width", 0.25) if bend_width is None else bend_width,
            "bend_height": d.get("bend_height", 0.6) if bend_height is None else bend_height,
        }
        for key, value in scalars.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise UQInputError(f"model.{self.name}.{key}", f"must be a number, got {value!r}")
            if not np.isfinite(value):
                raise UQInputError(f"model.{self.name}.{key}", f"must be finite, got {value!r}")
        for key in ("height", "bend_at", "bend_width"):
            if scalars[key] <= 0:
                raise UQInputError(f"model.{self.name}.{key}", "must be positive")
        if scalars["bend_height"] < 0:
            raise UQInputError(f"model.{self.name}.bend_height", "must be >= 0")
        self.onset = onset
        self.weights = w
        self.curvature = float(scalars["curvature"])
        self.offset = float(scalars["offset"])
        self.height = float(scalars["height"])
        self.bend_at = float(scalars["bend_at"])
        self.bend_width = float(scalars["bend_width"])
        self.bend_height = float(scalars["bend_height"])
        self.inputs = tuple(
            InputSpec(f"x{i + 1}", "1", 1.0, None, None, f"input {i + 1}") for i in range(self.dim)
        )

    # -- the response ----------------------------------------------------------------------
    def margin(self, X: ArrayLike) -> NDArray[np.float64]:
        """``m(x)`` at the rows of ``X`` (n, d); the boundary is ``m = 0``."""
        Z = np.asarray(X, dtype=float) - 1.0
        return Z @ np.asarray(self.weights) + self.curvature * Z[:, 0] ** 2 - self.offset

    def response(self, m: ArrayLike) -> NDArray[np.float64]:
        """``F(m)``, vectorized."""
        m = np.asarray(m, dtype=float)
        h = self.height
        if self.onset == "jump":
            return np.where(m < 0, SMALL * h * np.exp(np.minimum(m, 0.0)), h * (1 + 0.5 * m))
        if self.onset == "saturating":
            return h * np.tanh(np.sqrt(np.maximum(m, 0.0)))
        if self.onset == "bend":
            mb, sb, b = self.bend_at, self.bend_width, self.bend_height
            mp = np.maximum(m, 0.0)
            step = 0.5 * b * (np.tanh((mp - mb) / sb) + np.tanh(mb / sb))
            return h * (np.tanh(np.sqrt(2.0 * mp / mb)) + step)
        return h * np.sqrt(np.maximum(m, 0.0))

    def margin_at(self, level: float) -> float:
        """``m_L``: ``F(m) > level`` exactly when ``m > m_L`` (``-inf``: always)."""
        h = self.height
        if self.onset == "jump":
            if level <= 0:
                return -np.inf
            if level < SMALL * h:
                return float(np.log(level / (SMALL * h)))
            return max(0.0, 2.0 * (level / h - 1.0))
        if level < 0:
            return -np.inf
        if self.onset == "saturating":
            return np.inf if level >= h else float(np.arctanh(level / h) ** 2)
        if self.onset == "bend":
            top = h * (
                1.0 + 0.5 * self.bend_height * (1.0 + np.tanh(self.bend_at / self.bend_width))
            )
            if level >= top:
                return np.inf
            if level == 0:
                return 0.0
            hi = self.bend_at
            while self.response(hi) <= level:
                hi *= 2.0
            return float(brentq(lambda m: float(self.response(m)) - level, 0.0, hi, xtol=1e-14))
        return float((level / h) ** 2)

    def _evaluate(self, batch: dict[str, NDArray[np.float64]]) -> dict[str, NDArray]:
        X = np.column_stack([batch[f"x{i + 1}"] for i in range(self.dim)])
        return {"y": self.response(self.margin(X))}

    # -- exact statistics ----------------------------------------------------------------
    def _normal_moments(self, random: Sequence[RandomParameter]) -> tuple[list, list]:
        """The means and standard deviations of the inputs, in input order; an error
        naming ``random`` unless every input is normal (the exact statistics need it)."""
        params = {p.name: p for p in random}
        names = self.input_names()
        if set(params) != set(names) or any(p.distribution != "normal" for p in random):
            raise UQInputError(
                "random",
                f"the exact statistics need every input ({', '.join(names)}) normal",
                "make each input a normal random parameter",
            )
        return [params[n].params["mean"] for n in names], [params[n].params["std"] for n in names]

    def _structure(self, random: Sequence[RandomParameter]) -> tuple[float, float, float, float]:
        """``(mu_1, s_1, mu_R, s_R)``: x1 ~ N(mu_1, s_1) and the normal rest R of ``m``."""
        mu, sd = self._normal_moments(random)
        w = np.asarray(self.weights)
        mu_r = float(np.dot(w[1:], np.asarray(mu[1:]) - 1.0)) - self.offset
        s_r = float(np.sqrt(np.sum((w[1:] * np.asarray(sd[1:])) ** 2)))
        return float(mu[0]), float(sd[0]), mu_r, s_r

    def _q(self, x1: NDArray[np.float64]) -> NDArray[np.float64]:
        z = x1 - 1.0
        return self.weights[0] * z + self.curvature * z**2

    def _q_roots(self, value: float) -> list[float]:
        """Real ``x1`` with ``q(x1) = value`` (where the 1-D integrand jumps or kinks)."""
        k, w = self.curvature, self.weights[0]
        if k == 0:
            return [1.0 + value / w]
        disc = w * w + 4 * k * value
        if disc < 0:
            return []
        r = np.sqrt(disc)
        return sorted([1.0 + (-w - r) / (2 * k), 1.0 + (-w + r) / (2 * k)])

    def _expect_x1(self, f, mu1: float, s1: float, breaks: list[float]) -> float:
        """``E[f(x1)]`` for ``x1 ~ N(mu1, s1)``, ``f`` smooth between ``breaks``."""
        u = np.concatenate([[0.0], np.sort(stats.norm.cdf((np.asarray(breaks) - mu1) / s1)), [1]])
        keep = u[1:] > u[:-1]  # a break beyond the tails (cdf 0 or 1): no piece, no inf node
        z, w = _gauss_normal(u[:-1][keep], u[1:][keep])
        return float(np.sum(w * f(mu1 + s1 * z)))

    def exceedance(self, level: float, random: Sequence[RandomParameter]) -> float:
        """Exact ``P(y > level)`` for independent normal inputs ``random``."""
        mu1, s1, mu_r, s_r = self._structure(random)
        m_l = self.margin_at(level)
        if not np.isfinite(m_l):
            return 1.0 if m_l < 0 else 0.0
        if s_r == 0:
            return self._expect_x1(
                lambda x: (self._q(x) + mu_r > m_l).astype(float),
                mu1,
                s1,
                self._q_roots(m_l - mu_r),
            )
        return self._expect_x1(
            lambda x: stats.norm.sf((m_l - self._q(x) - mu_r) / s_r), mu1, s1, []
        )

    def mean(self, random: Sequence[RandomParameter]) -> float:
        """Exact ``E[y]`` for independent normal inputs ``random``."""
        mu1, s1, mu_r, s_r = self._structure(random)
        if s_r == 0:
            breaks = self._q_roots(-mu_r)
            if self.onset == "bend":  # the steep part of the bend: its own pieces
                for t in (-2.0, 0.0, 2.0):
                    breaks += self._q_roots(self.bend_at + t * self.bend_width - mu_r)
            return self._expect_x1(lambda x: self.response(self._q(x) + mu_r), mu1, s1, breaks)

        def inner(x: NDArray[np.float64]) -> NDArray[np.float64]:
            # E_R[F(a + R)], split where a + R = 0; x has shape (pieces, nodes)
            a = (self._q(x) + mu_r).ravel()
            cut = stats.norm.cdf(-a / s_r)
            out = np.zeros_like(a)
            for lo, hi in ((np.zeros_like(cut), cut), (cut, np.ones_like(cut))):
                z, w = _gauss_normal(lo, hi)
                out += np.sum(w * self.response(a[:, None] + s_r * z), axis=1)
            return out.reshape(x.shape)

        return self._expect_x1(inner, mu1, s1, [])

    def diagnostics(self, inputs=None) -> dict:
        """Margin and response at ``inputs`` (nominal values by default)."""
        point = self.prepare_inputs({k: [v] for k, v in (inputs or {}).items()})
        X = np.column_stack([point[n] for n in self.input_names()])
        m = float(self.margin(X)[0])
        return {"onset": self.onset, "margin": m, "y": float(self.response(m))}


class SubcriticalOnset(OnsetModel):
    """1-D jump at ``x1 = 1.05``: from ``y < 0.01 h`` to ``y = h`` (a subcritical onset)."""

    name: ClassVar[str] = "subcritical-onset"
    dim: ClassVar[int] = 1
    _defaults: ClassVar[dict] = {
        "onset": "jump",
        "weights": [10.0],
        "curvature": 0.0,
        "offset": 0.5,
    }


class SupercriticalOnset(OnsetModel):
    """1-D square-root onset at ``x1 = 1.05``: ``y = h sqrt(m)``, a kink (supercritical)."""

    name: ClassVar[str] = "supercritical-onset"
    dim: ClassVar[int] = 1
    _defaults: ClassVar[dict] = {
        "onset": "sqrt",
        "weights": [10.0],
        "curvature": 0.0,
        "offset": 0.5,
    }


class CurvedBoundary(OnsetModel):
    """2-D jump across the parabola ``5 z1 + 10 z2 + 100 z1^2 = 1`` (``z = x - 1``)."""

    name: ClassVar[str] = "curved-boundary"
    dim: ClassVar[int] = 2
    _defaults: ClassVar[dict] = {
        "onset": "jump",
        "weights": [5.0, 10.0],
        "curvature": 100.0,
        "offset": 1.0,
    }


class Boundary4D(OnsetModel):
    """4-D square-root onset across a slightly curved hypersurface."""

    name: ClassVar[str] = "boundary-4d"
    dim: ClassVar[int] = 4
    _defaults: ClassVar[dict] = {
        "onset": "sqrt",
        "weights": [6.0, 8.0, -4.0, 3.0],
        "curvature": 30.0,
        "offset": 0.8,
    }


class BendingOnset(OnsetModel):
    """1-D onset at ``x1 = 1.05`` whose branch levels off and climbs again near ``x1 = 1.15``."""

    name: ClassVar[str] = "bending-onset"
    dim: ClassVar[int] = 1
    _defaults: ClassVar[dict] = {
        "onset": "bend",
        "weights": [10.0],
        "curvature": 0.0,
        "offset": 0.5,
        "bend_at": 1.0,
        "bend_width": 0.25,
        "bend_height": 0.6,
    }
