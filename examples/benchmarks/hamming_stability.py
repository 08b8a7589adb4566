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

from uq_deltawing.hamming import damped_ray, first_unstable, spectral_radius

PASSES: tuple[int | None, ...] = (0, 1, 2, 10, None)  # None: the converged corrector


def main() -> None:
    print("| zeta | corrector passes | first unstable omega h | radius at 0.25 | 0.5 | 0.6 | 0.7 |")
    print("|---|---|---|---|---|---|---|")
    for zeta in (0.0, 0.005, 0.01, 0.02):
        ray = damped_ray(zeta)
        for k in PASSES:
            rho = [spectral_radius(w * ray, k) for w in (0.25, 0.5, 0.6, 0.7)]
            name = "converged" if k is None else f"{k}" + (" (PMECME)" if k == 0 else "")
            print(f"| {zeta:g} | {name} | {first_unstable(ray, k):.4f} | "
                  + " | ".join(f"{r:.6f}" for r in rho) + " |")  # fmt: skip
    print("\nnegative real axis (first unstable -lambda h):",
          ", ".join(f"{k}: {first_unstable(-1.0, k, 3.0):.4f}" for k in PASSES))  # fmt: skip


if __name__ == "__main__":
    main()
