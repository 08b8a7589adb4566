"""An onset model whose boundary curves along a direction of the inputs, with exact statistics.

:class:`~uq_testmodels.onset.OnsetModel` curves its boundary along ``x1`` only
(``k (x1 - 1)^2``). :class:`DirectionalOnset` curves it along a unit direction ``v``:

.. math::  m(x) = w \\cdot (x - 1) + k \\, (v \\cdot (x - 1))^2 - c ,

a rank-one quadratic margin in any number of inputs, the onsets ``F`` of ``onset.py``.
For independent normal inputs its exact statistics reduce to the two-input
``OnsetModel``: with ``a = x - 1``, ``t = v . a`` is normal, and ``w . a`` given ``t`` is
``beta t`` plus an independent normal ``R`` (``beta = cov(w . a, t) / var(t)``), so
``m = beta t + k t^2 + R - c``: the margin of an ``OnsetModel`` of the inputs ``(1 + t,
1 + n)``, ``n ~ N(0, 1)``, with weights ``(beta, sd(R))``, curvature ``k`` and offset
``c - E[R]``, whose quadrature (``OnsetModel.exceedance``, ``OnsetModel.mean``) is exact
to ~1e-10. The held-out 4-D cases of ``examples/benchmarks/bench_adaptive_heldout.py``
(``--dims 4``) are such models.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uq_testmodels.onset import OnsetModel
from uqcore.errors import UQInputError
from uqcore.params import RandomParameter


class DirectionalOnset(OnsetModel):
    """``y = F(m(x))`` with ``m = w . (x - 1) + k (v . (x - 1))^2 - c`` (module docstring).

    Parameters
    ----------
    direction
        ``v``, one number per input, not all zero (normalized to a unit vector).
    **options
        The options of :class:`~uq_testmodels.onset.OnsetModel` (``onset``, ``weights``,
        ``curvature`` = ``k``, ``offset`` = ``c``, ``height``, ...).
    """

    name: ClassVar[str] = "directional-onset"
    dim: ClassVar[int] = 4
    _defaults: ClassVar[dict] = {}

    def __init__(self, direction: Sequence[float] | None = None, **options: Any) -> None:
        super().__init__(**options)
        try:
            v = np.asarray([float(x) for x in direction], dtype=float)  # type: ignore[union-attr]
        except (TypeError, ValueError):
            raise UQInputError(
                f"model.{self.name}.direction", "must be a list of numbers", f"give {self.dim}"
            ) from None
        norm = float(np.linalg.norm(v)) if np.all(np.isfinite(v)) else 0.0
        if v.shape != (self.dim,) or norm == 0.0:
            raise UQInputError(
                f"model.{self.name}.direction",
                f"needs {self.dim} finite numbers, not all zero; got {direction!r}",
                f"give {self.dim} numbers",
            )
        self.direction = [float(x) for x in v / norm]

    def margin(self, X: ArrayLike) -> NDArray[np.float64]:
        """``m(x)`` at the rows of ``X`` (n, d); the boundary is ``m = 0``."""
        Z = np.asarray(X, dtype=float) - 1.0
        t = Z @ np.asarray(self.direction)
        return Z @ np.asarray(self.weights) + self.curvature * t**2 - self.offset

    def reduced(
        self, random: Sequence[RandomParameter]
    ) -> tuple[OnsetModel, list[RandomParameter]]:
        """The two-input ``OnsetModel`` and its inputs with the same law of ``m`` and ``y``."""
        means, sds = self._normal_moments(random)
        mu = np.array(means, dtype=float) - 1.0
        var = np.array(sds, dtype=float) ** 2
        w, v = np.asarray(self.weights), np.asarray(self.direction)
        mu_t, var_t = float(v @ mu), float(np.sum(v * v * var))
        if var_t == 0.0:
            raise UQInputError(
                "random", "the curvature direction has no spread", "give the inputs a std > 0"
            )
        beta = float(np.sum(w * v * var)) / var_t
        var_r = max(float(np.sum(w * w * var)) - beta * beta * var_t, 0.0)
        mu_r = float(w @ mu) - beta * mu_t
        cls = type("Reduced2D", (OnsetModel,), {"name": self.name, "dim": 2, "_defaults": {}})
        model = cls(
            onset=self.onset,
            weights=[beta if beta != 0.0 else 1e-300, float(np.sqrt(var_r))],
            curvature=self.curvature,
            offset=self.offset - mu_r,
            height=self.height,
            bend_at=self.bend_at,
            bend_width=self.bend_width,
            bend_height=self.bend_height,
        )
        inputs = [
            RandomParameter("x1", "normal", {"mean": 1.0 + mu_t, "std": float(np.sqrt(var_t))}),
            RandomParameter("x2", "normal", {"mean": 1.0, "std": 1.0}),
        ]
        return model, inputs

    def exceedance(self, level: float, random: Sequence[RandomParameter]) -> float:
        """Exact ``P(y > level)`` for independent normal inputs ``random``."""
        model, inputs = self.reduced(random)
        return model.exceedance(level, inputs)

    def mean(self, random: Sequence[RandomParameter]) -> float:
        """Exact ``E[y]`` for independent normal inputs ``random``."""
        model, inputs = self.reduced(random)
        return model.mean(inputs)
