"""Hamming's fourth-order predictor-corrector, as array formulas on a batch.

Hamming (1959), "Stable predictor-corrector methods for ordinary differential
equations", J. ACM 6(1): 37-47. For ``z' = f(z)`` with step ``h`` and the history
``z_{n-3..n}``, ``f_{n-2..n}``:

- predictor (Milne): ``p = z_{n-3} + 4h/3 (2 f_n - f_{n-1} + 2 f_{n-2})``
- modifier: ``m = p - 112/121 (p_n - c_n)``
- corrector: ``c = (9 z_n - z_{n-2} + 3h (f(m) + 2 f_n - f_{n-1})) / 8``
- final value: ``z_{n+1} = c + 9/121 (p - c)``

The corrector can be iterated (``f`` re-evaluated at ``c``), which the coupled model does
as its fluid-structure subiteration. ``h`` may differ per sample (shape ``(batch, 1)``).
Everything here is a pure function of arrays; the time loop lives in
:mod:`uq_deltawing.coupled`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: The method's coefficients, defined here once (the compiled step kernels import them).
PREDICTOR = 4.0 / 3.0  # weight of h in the predictor
MODIFIER = 112.0 / 121.0
CORRECTOR = 3.0 / 8.0  # weight of h f_{n+1} in the corrector
FINAL = 9.0 / 121.0


def predictor(z3: Array, f0: Array, f1: Array, f2: Array, h: Array) -> Array:
    """Milne predictor ``z_{n-3} + 4h/3 (2 f_n - f_{n-1} + 2 f_{n-2})``."""
    return z3 + PREDICTOR * h * (2.0 * f0 - f1 + 2.0 * f2)


def modifier(p: Array, p_prev: Array, c_prev: Array) -> Array:
    """Hamming's modifier ``p - 112/121 (p_n - c_n)`` (local-error estimate of step n)."""
    return p - MODIFIER * (p_prev - c_prev)


def corrector(z0: Array, z2: Array, f_new: Array, f0: Array, f1: Array, h: Array) -> Array:
    """Hamming corrector ``(9 z_n - z_{n-2} + 3h (f_{n+1} + 2 f_n - f_{n-1})) / 8``."""
    return 0.125 * (9.0 * z0 - z2 + 3.0 * h * (f_new + 2.0 * f0 - f1))


def final(p: Array, c: Array) -> Array:
    """Final value ``c + 9/121 (p - c)``."""
    return c + FINAL * (p - c)


def rk4_step(f: Callable[[Array], Array], z: Array, h: Array) -> Array:
    """One classical Runge-Kutta step (the starter of the multistep method)."""
    k1 = f(z)
    k2 = f(z + 0.5 * h * k1)
    k3 = f(z + 0.5 * h * k2)
    k4 = f(z + h * k3)
    return z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def integrate(f: Callable[[Array], Array], z0: Array, h: Array, n_steps: int) -> Array:
    """Integrate an autonomous ODE with RK4-started Hamming (no subiteration).

    Returns the trajectory ``(n_steps + 1, *z0.shape)``. Used to verify the method's
    order on problems with known solutions; the aeroelastic march reimplements the same
    formulas with the aerodynamic recursion interleaved.
    """
    z = np.asarray(z0, dtype=float)
    out = np.empty((n_steps + 1, *z.shape))
    out[0] = z
    fs = [f(z)]
    for k in range(min(3, n_steps)):
        z = rk4_step(f, z, h)
        out[k + 1] = z
        fs.append(f(z))
    p_prev = c_prev = None
    for k in range(3, n_steps):
        p = predictor(out[k - 3], fs[-1], fs[-2], fs[-3], h)
        m = p if p_prev is None else modifier(p, p_prev, c_prev)
        c = corrector(out[k], out[k - 2], f(m), fs[-1], fs[-2], h)
        z = final(p, c)
        out[k + 1] = z
        fs = [*fs[-2:], f(z)]
        p_prev, c_prev = p, c
    return out
