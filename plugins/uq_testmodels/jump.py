"""A function with a known jump across a known power-law surface (a two-region test model).

It mimics the response surface of Attar & Dowell (2006): a large response on one side of a
change surface and a small, nearly zero one on the other, with the change line of their
eq. (23), :math:`\\tilde x \\tilde y = a^2`, in mean-normalized coordinates
:math:`\\tilde x_i = x_i / m_i`. In ``d >= 2`` dimensions the boundary is the power law

.. math::  s(\\tilde x) = \\prod_i \\tilde x_i^{p_i} = a^2 .

With :math:`z_i = \\tilde x_i - 1` and height ``h`` the response is, exactly quadratic on
each side (so a two-region quadratic response surface with the true boundary is exact):

.. math::
    y = h \\Big(1 - 2\\sum_i p_i z_i + \\sum_i z_i^2 + \\sum_{i<j} z_i z_j\\Big)
        \\quad (s < a^2,\\ \\text{"below"}), \\qquad
    y = \\varepsilon h \\Big(\\sum_i z_i + \\sum_i z_i^2\\Big) \\quad (s \\ge a^2),

with :math:`\\varepsilon = 0.01`: the large branch below the surface (thin, soft plates
flutter), a small nonzero one above it (the finite-time rms of a decaying response).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import roots_legendre

from uqcore.errors import UQInputError
from uqcore.model import InputSpec, Model, OutputSpec
from uqcore.options import as_float, as_int
from uqcore.params import RandomParameter

SMALL_BRANCH = 0.01


#: Most inputs the model may have (its options build one input per dimension).
MAX_DIM = 64


def _positive_list(values: Sequence[float] | None, d: int, default: float, field: str) -> list:
    if values is None:
        return [default] * d
    try:
        out = [as_float(v, field) for v in values]
    except (TypeError, UQInputError):
        raise UQInputError(
            field, "must be a list of numbers", f"give {d} positive numbers"
        ) from None
    if len(out) != d:
        raise UQInputError(field, f"has {len(out)} values for dim = {d}", f"give {d} values")
    if not all(np.isfinite(v) and v > 0 for v in out):
        raise UQInputError(
            field, "values must be positive and finite", f"give {d} positive numbers"
        )
    return out


class Jump(Model):
    """Two quadratics separated by the surface prod_i (x_i / m_i)^p_i = a^2 (module docstring).

    Parameters
    ----------
    dim
        Number of inputs ``x1 .. x{dim}`` (>= 2).
    a
        Boundary level: the surface is ``s = a**2`` (``a = 1`` passes through the means).
    exponents
        Powers ``p_i`` (default all 1: the paper's hyperbola in two dimensions).
    means
        Nominal values ``m_i`` used for the normalization (default all 1).
    height
        Size ``h`` of the large branch at the means.
    """

    name: ClassVar[str] = "jump"
    outputs = (OutputSpec("y", "1", "large quadratic below the boundary, small one above"),)

    def __init__(
        self,
        dim: int = 2,
        a: float = 1.0,
        exponents: Sequence[float] | None = None,
        means: Sequence[float] | None = None,
        height: float = 1.0,
    ) -> None:
        dim = as_int(dim, "model.jump.dim", low=2, high=MAX_DIM)
        a = as_float(a, "model.jump.a", low=0.0, low_open=True)
        height = as_float(height, "model.jump.height")
        self.dim = dim
        self.a = float(a)
        self.exponents = _positive_list(exponents, dim, 1.0, "model.jump.exponents")
        self.means = _positive_list(means, dim, 1.0, "model.jump.means")
        self.height = float(height)
        self.inputs = tuple(
            InputSpec(f"x{i + 1}", "1", m, 0.0, None, f"input {i + 1}; normalized by {m:g}")
            for i, m in enumerate(self.means)
        )

    # -- the pieces ----------------------------------------------------------------------
    def _normalized(self, inputs: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        batch = self.prepare_inputs(inputs)
        return np.column_stack([batch[f"x{i + 1}"] / m for i, m in enumerate(self.means)])

    def level(self, inputs: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """``s = prod_i (x_i / m_i)^p_i`` at the samples; the boundary is ``s = a**2``."""
        xt = self._normalized(inputs)
        return np.prod(xt ** np.asarray(self.exponents), axis=1)

    def below(self, inputs: Mapping[str, ArrayLike]) -> NDArray[np.bool_]:
        """True where a sample lies below the boundary (``s < a**2``: the large branch)."""
        return self.level(inputs) < self.a**2

    def boundary(self, inputs: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """The last input ``x{dim}`` on the boundary, given the others (physical units).

        ``x_d = m_d (a^2 / prod_{i<d} (x_i / m_i)^{p_i})^{1 / p_d}``; in two dimensions with
        unit means and exponents, the hyperbola ``x2 = a^2 / x1``.
        """
        last = f"x{self.dim}"
        if last in inputs:
            raise UQInputError(f"inputs.{last}", "is what boundary() returns", "leave it out")
        xt = self._normalized(inputs)[:, :-1]
        p = np.asarray(self.exponents)
        rest = np.prod(xt ** p[:-1], axis=1)
        with np.errstate(divide="ignore"):
            return self.means[-1] * (self.a**2 / rest) ** (1.0 / p[-1])

    def branches(
        self, inputs: Mapping[str, ArrayLike]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Both quadratics at the samples: ``(large, small)``, whichever side they are on."""
        return self._branches(self._normalized(inputs) - 1.0)

    def _branches(self, z: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        p = np.asarray(self.exponents)
        total = z.sum(axis=1)
        squares = np.sum(z**2, axis=1)
        cross = 0.5 * (total**2 - squares)  # sum_{i<j} z_i z_j
        large = self.height * (1.0 - 2.0 * z @ p + squares + cross)
        small = SMALL_BRANCH * self.height * (total + squares)
        return large, small

    def probability_below(self, random: Sequence[RandomParameter], n_quad: int = 512) -> float:
        """``P(s < a^2)`` for independent random ``x1`` and ``x2`` (two dimensions).

        ``P = integral F_2(b(x_1)) dF_1(x_1)`` with ``b`` the boundary, by Gauss-Legendre
        quadrature in probability space: the true probability of the large branch, against
        which a two-region surrogate's region probability can be checked.
        """
        params = {p.name: p for p in random}
        if self.dim != 2 or set(params) != {"x1", "x2"}:
            raise UQInputError(
                "random", "probability_below needs dim = 2 and random x1 and x2", "use dim = 2"
            )
        nodes, weights = roots_legendre(n_quad)
        x1 = params["x1"].from_unit(0.5 * (nodes + 1.0))
        p1, p2 = self.exponents
        with np.errstate(divide="ignore", invalid="ignore"):
            b = self.means[1] * (self.a**2 / (x1 / self.means[0]) ** p1) ** (1.0 / p2)
        inner = np.where(x1 > 0, params["x2"].dist.cdf(b), 1.0)
        return float(0.5 * np.sum(weights * inner))

    def _evaluate(self, batch: dict[str, NDArray[np.float64]]) -> Mapping[str, NDArray]:
        xt = np.column_stack([batch[f"x{i + 1}"] / m for i, m in enumerate(self.means)])
        level = np.prod(xt ** np.asarray(self.exponents), axis=1)
        large, small = self._branches(xt - 1.0)
        return {"y": np.where(level < self.a**2, large, small)}

    def diagnostics(self, inputs: Mapping[str, float] | None = None) -> dict:
        """Boundary level, side and both branches at ``inputs`` (the means by default)."""
        point = {k: [v] for k, v in (inputs or {}).items()}
        large, small = self.branches(point)
        return {
            "boundary": f"prod (x_i/m_i)^p_i = {self.a**2:g}",
            "level": float(self.level(point)[0]),
            "below": bool(self.below(point)[0]),
            "large_branch": float(large[0]),
            "small_branch": float(small[0]),
        }
