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

import functools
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


def spectral_radius(mu: complex, passes: int | None) -> float:
    """Spectral radius of one step on ``z' = lambda z`` at ``mu = lambda h``.

    One step (predictor, modifier, corrector, ``passes`` corrector passes, final modifier,
    the derivative history at the final values) is a linear map of
    ``(z_n, z_{n-1}, z_{n-2}, z_{n-3}, p_n, c_n)``; ``passes = None`` is the converged
    corrector. The method is stable at ``mu`` where the radius is at most 1.
    """
    amp = np.zeros((6, 6), complex)
    for j in range(6):
        z0, z1, z2, z3, pp, cp = np.eye(6)[j]
        p = z3 + PREDICTOR * mu * (2 * z0 - z1 + 2 * z2)
        known = 0.125 * (9 * z0 - z2 + 3 * mu * (2 * z0 - z1))
        if passes is None:
            c = known / (1 - CORRECTOR * mu)
        else:
            c = known + CORRECTOR * mu * (p - MODIFIER * (pp - cp))
            for _ in range(passes):
                c = known + CORRECTOR * mu * c
        amp[:, j] = [c + FINAL * (p - c), z0, z1, z2, p, c]
    return float(np.abs(np.linalg.eigvals(amp)).max())


def damped_ray(damping_ratio: float) -> complex:
    """``lambda / omega`` of a mode ``q'' + 2 zeta omega q' + omega^2 q = 0``."""
    return complex(-damping_ratio, np.sqrt(1.0 - damping_ratio**2))


def first_unstable(ray: complex, passes: int | None, top: float = 2.0) -> float:
    """The first ``omega h`` along ``mu = omega h ray`` at which the step grows.

    Scans in steps of 1e-3 for the first spectral radius above ``1 + 1e-12``, then
    bisects that step to 1e-9; ``inf`` if stable up to ``top``.
    """

    def grows(wh: float) -> bool:
        return spectral_radius(wh * ray, passes) > 1 + 1e-12

    prev = 0.0
    for wh in np.arange(1e-3, top, 1e-3):
        if grows(float(wh)):
            lo, hi = prev, float(wh)
            while hi - lo > 1e-9:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if grows(mid) else (mid, hi)
            return hi
        prev = float(wh)
    return float("inf")


@functools.lru_cache(maxsize=64)
def stability_limit(damping_ratio: float, passes: int | None) -> float:
    """The largest stable ``omega h`` of a mode with ``damping_ratio`` (:func:`first_unstable`
    on its :func:`damped_ray`). With no corrector pass (Hamming's PMECME) it is 0.2743
    undamped and 0.6836 at the damping ratio 0.01; with one pass 0.7826 and 0.8634."""
    return first_unstable(damped_ray(damping_ratio), passes)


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
