"""The Ishigami function, a standard global-sensitivity benchmark with closed-form moments.

.. math::  y = \\sin x_1 + a \\sin^2 x_2 + b\\, x_3^4 \\sin x_1,
           \\qquad x_i \\sim U(-\\pi, \\pi) \\text{ independent}

Closed forms (Ishigami & Homma 1990; Sobol' & Levitan 1999; Saltelli et al., *Global
Sensitivity Analysis: The Primer*, Wiley 2008, sec. 4.3):

- mean :math:`E[y] = a / 2`
- variance :math:`V = 1/2 + a^2/8 + b\\pi^4/5 + b^2\\pi^8/18`
- partial variances :math:`V_1 = \\tfrac12 (1 + b\\pi^4/5)^2`, :math:`V_2 = a^2/8`,
  :math:`V_3 = 0`, :math:`V_{13} = b^2\\pi^8 (1/18 - 1/50) = 8 b^2\\pi^8/225`, all other
  interactions zero
- first-order indices :math:`S_i = V_i / V`; total indices :math:`S_{T1} = (V_1 + V_{13})/V`,
  :math:`S_{T2} = S_2`, :math:`S_{T3} = V_{13} / V`.

For the usual a = 7, b = 0.1: E[y] = 3.5, V = 13.8446, S = (0.3139, 0.4424, 0),
S_T = (0.5576, 0.4424, 0.2437).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from uqcore.model import InputSpec, Model, OutputSpec
from uqcore.options import as_float


class Ishigami(Model):
    """Ishigami function of x1, x2, x3 on [-pi, pi]^3 (nominal 0), output ``y``.

    Parameters
    ----------
    a, b
        The coefficients of the :math:`\\sin^2 x_2` and :math:`x_3^4 \\sin x_1` terms.
    """

    name: ClassVar[str] = "ishigami"
    inputs = tuple(
        InputSpec(f"x{i}", "1", 0.0, -np.pi, np.pi, f"input {i}, uniform on [-pi, pi]")
        for i in (1, 2, 3)
    )
    outputs = (OutputSpec("y", "1", "sin x1 + a sin^2 x2 + b x3^4 sin x1"),)

    def __init__(self, a: float = 7.0, b: float = 0.1) -> None:
        self.a = as_float(a, "model.ishigami.a")
        self.b = as_float(b, "model.ishigami.b")

    def _evaluate(self, batch: dict[str, NDArray[np.float64]]) -> Mapping[str, NDArray]:
        s1 = np.sin(batch["x1"])
        y = s1 + self.a * np.sin(batch["x2"]) ** 2 + self.b * batch["x3"] ** 4 * s1
        return {"y": y}

    # -- closed forms for uniform inputs on [-pi, pi] ------------------------------------
    def partial_variances(self) -> dict[str, float]:
        """Non-zero terms of the ANOVA decomposition: ``V1``, ``V2``, ``V3`` (0), ``V13``."""
        a, b, pi4 = self.a, self.b, np.pi**4
        return {
            "V1": 0.5 * (1.0 + b * pi4 / 5.0) ** 2,
            "V2": a**2 / 8.0,
            "V3": 0.0,
            "V13": 8.0 * b**2 * pi4**2 / 225.0,
        }

    def analytic_mean(self) -> float:
        """E[y] = a / 2."""
        return self.a / 2.0

    def analytic_variance(self) -> float:
        """Var[y] = 1/2 + a^2/8 + b pi^4/5 + b^2 pi^8/18 (the sum of the partial variances)."""
        a, b, pi4 = self.a, self.b, np.pi**4
        return 0.5 + a**2 / 8.0 + b * pi4 / 5.0 + b**2 * pi4**2 / 18.0

    def sobol_indices(self) -> dict[str, dict[str, float]]:
        """First-order (``"first"``) and total (``"total"``) Sobol' indices by input name."""
        v = self.partial_variances()
        total = self.analytic_variance()
        return {
            "first": {"x1": v["V1"] / total, "x2": v["V2"] / total, "x3": v["V3"] / total},
            "total": {
                "x1": (v["V1"] + v["V13"]) / total,
                "x2": v["V2"] / total,
                "x3": (v["V3"] + v["V13"]) / total,
            },
        }

    def diagnostics(self, inputs: Mapping[str, float] | None = None) -> dict:
        """Closed-form mean, variance and Sobol' indices for U(-pi, pi) inputs."""
        return {
            "mean": self.analytic_mean(),
            "variance": self.analytic_variance(),
            "sobol": self.sobol_indices(),
        }
