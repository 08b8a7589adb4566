"""A random family of bending-branch bifurcation cases (``onset = "bend"``), 1-D and 2-D.

Each case is an :class:`~uq_testmodels.onset.OnsetModel` ``y = F(m(x))`` whose
post-bifurcation branch rises like a square root, levels off and climbs again (the
``"bend"`` onset): between a handful of region-2 runs it is S-shaped, the regional misfit
*away from the boundary* that a quadratic (in ``y`` or in ``y^2``) cannot follow. Drawn:

- ``d`` = 1 or 2 inputs, independent ``N(1, sigma)``, ``sigma ~ U(0.05, 0.15)``;
- a height ``h ~ U(0.5, 2)``; the margin ``m = w . (x - 1) + k (x_1 - 1)^2 - c`` with
  ``|w| sigma ~ U(0.5, 2)``, ``w``'s direction uniform (2-D), the curvature
  ``k sigma^2 / (|w| sigma) ~ U(-0.5, 0.5)`` (2-D) or ``U(-0.15, 0.15)`` (1-D, the
  parabola's vertex beyond 4 sigma), ``c`` such that ``P(region 2) ~ U(0.15, 0.85)``;
- the bend at the margin ``m_b`` with ``P(m > m_b) ~ U(0.3, 0.7) P(region 2)`` (inside
  region 2), its width ``s ~ U(0.15, 0.4) m_b`` and its rise ``b ~ U(0.3, 1)``;
- two levels: one crossing the bend, at the margin ``m_b + U(-0.5, 0.5) s``, and one
  with ``P(y > L) ~ U(0.5, 0.95) P(region 2)``.

Exact ``P(y > L)`` by :meth:`OnsetModel.exceedance` (the bend is monotone, so ``y > L``
exactly where ``m > m_L``). The development benchmark
(``examples/benchmarks/bench_adaptive_bend.py``) draws from seed 11; the held-out check of
``bench_adaptive_heldout.py`` (seed 2026) does not use this family.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import brentq

from uq_testmodels.onset import SMALL, OnsetModel
from uqcore.params import RandomParameter


def case_model(d: int, params: dict[str, Any]) -> OnsetModel:
    """An :class:`OnsetModel` with ``d`` inputs and the drawn parameters ``params``."""
    cls = type(f"Bend{d}D", (OnsetModel,), {"name": f"bend-{d}d", "dim": d, "_defaults": {}})
    return cls(**params)


def normal_inputs(d: int, sigma: float) -> list[RandomParameter]:
    """The case's inputs ``x1 .. xd ~ N(1, sigma)``."""
    return [RandomParameter(f"x{i + 1}", "normal", {"mean": 1.0, "std": sigma}) for i in range(d)]


def draw_case(rng: np.random.Generator, d: int) -> dict[str, Any]:
    """One random bending-branch case: ``{"d", "sigma", "params", "levels", "p2"}``."""
    while True:
        case = _attempt(rng, d)
        if case is not None:
            return case


def _attempt(rng: np.random.Generator, d: int) -> dict[str, Any] | None:
    """One draw of a case (``None``: rejected, draw again)."""
    sigma = rng.uniform(0.05, 0.15)
    height = rng.uniform(0.5, 2.0)
    spread = rng.uniform(0.5, 2.0)  # |w| sigma
    u = rng.standard_normal(d)
    u /= np.linalg.norm(u)
    if abs(u[0]) < 0.2:  # the first weight must matter (and be nonzero)
        return None
    w = spread * u / sigma
    bend = rng.uniform(-0.5, 0.5) if d == 2 else rng.uniform(-0.15, 0.15)
    k = bend * spread / sigma**2
    if d == 1 and k != 0 and abs(w[0] / (2 * k)) < 4 * sigma:
        return None  # the 1-D parabola turns inside the inputs: two boundaries
    p2 = rng.uniform(0.15, 0.85)
    random = normal_inputs(d, sigma)
    base = dict(weights=[float(v) for v in w], curvature=float(k))

    def jump_p(c: float, threshold: float) -> float:
        # P(m > threshold) with the offset c: a jump's P(y > eps h) is P(m > 0)
        jump = case_model(d, dict(onset="jump", offset=c + threshold, **base))
        return jump.exceedance(SMALL * 1.0, random)

    span = 12 * (spread + abs(k) * sigma**2)
    c = brentq(lambda c: jump_p(c, 0.0) - p2, -span, span, xtol=1e-12)
    target = rng.uniform(0.3, 0.7) * p2
    m_b = brentq(lambda t: jump_p(c, t) - target, 0.0, 2 * span, xtol=1e-12)
    width = rng.uniform(0.15, 0.4) * m_b
    rise = rng.uniform(0.3, 1.0)
    params = dict(onset="bend", offset=float(c), height=float(height), **base)
    params.update(bend_at=float(m_b), bend_width=float(width), bend_height=float(rise))
    model = case_model(d, params)
    crossing = float(model.response(m_b + rng.uniform(-0.5, 0.5) * width))
    frac = rng.uniform(0.5, 0.95)
    top = model.response(1e6) * (1 - 1e-12)
    near = brentq(lambda L: model.exceedance(L, random) - frac * p2, 1e-12, top)
    return {"d": d, "sigma": sigma, "params": params, "levels": [crossing, near], "p2": p2}
