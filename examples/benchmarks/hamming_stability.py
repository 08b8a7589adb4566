"""Linear stability of Hamming's method against the corrector passes (``max_subiterations``).

Run from the repository root::

    python examples/benchmarks/hamming_stability.py

For the test equation ``z' = lambda z`` one structural step of the march (predictor,
modifier, corrector, ``k`` corrector passes, final modifier; the derivative history at the
final values) is a linear map of ``(z_n, z_{n-1}, z_{n-2}, z_{n-3}, p_n, c_n)``; the
method is stable at ``mu = lambda h`` where that map's spectral radius is at most 1. Prints,
for ``k`` = 0 (PMECME), 1, 2, 10 and the converged corrector, the first ``omega h`` on the
imaginary axis (an undamped oscillator, ``mu = i omega h``) and on a damped oscillator's
ray (``mu = omega h (-zeta + i sqrt(1 - zeta^2))``) where it exceeds ``1 + 1e-12``, and
the spectral radius at the bounds ``omega_dt_max`` = 0.25, 0.5, 0.6, 0.7.
"""

from __future__ import annotations

import numpy as np
from uq_deltawing.hamming import CORRECTOR, FINAL, MODIFIER, PREDICTOR

PASSES: tuple[int | None, ...] = (0, 1, 2, 10, None)  # None: the converged corrector


def spectral_radius(mu: complex, passes: int | None) -> float:
    """Spectral radius of one step of the march on ``z' = lambda z`` at ``mu = lambda h``."""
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


def first_unstable(ray: complex, passes: int | None, top: float = 2.0) -> float:
    """First ``omega h`` (steps of 1e-3) along ``mu = omega h ray`` with radius > 1."""
    for wh in np.arange(1e-3, top, 1e-3):
        if spectral_radius(wh * ray, passes) > 1 + 1e-12:
            return float(wh)
    return float("inf")


def main() -> None:
    print("| zeta | corrector passes | first unstable omega h | radius at 0.25 | 0.5 | 0.6 | 0.7 |")
    print("|---|---|---|---|---|---|---|")
    for zeta in (0.0, 0.005, 0.01, 0.02):
        ray = complex(-zeta, np.sqrt(1 - zeta**2))
        for k in PASSES:
            rho = [spectral_radius(w * ray, k) for w in (0.25, 0.5, 0.6, 0.7)]
            name = "converged" if k is None else f"{k}" + (" (PMECME)" if k == 0 else "")
            print(f"| {zeta:g} | {name} | {first_unstable(ray, k):.3f} | "
                  + " | ".join(f"{r:.6f}" for r in rho) + " |")  # fmt: skip
    print("\nnegative real axis (first unstable -lambda h):",
          ", ".join(f"{k}: {first_unstable(-1.0, k, 3.0):.3f}" for k in PASSES))  # fmt: skip


if __name__ == "__main__":
    main()
