"""Observed order in the time step of the delta wing's linear flutter speed, per scheme.

Table of docs/validation-coupled.md, "Order in the time step". Run from the repository
root::

    python examples/validation/time_order.py flutter                      # all schemes
    python examples/validation/time_order.py flutter paper second-order   # some of them
    python examples/validation/time_order.py transfer                     # the recursion alone
    python examples/validation/time_order.py structure paper second-order # structure exact

The model's defaults (10 x 10 rings, root chord 0.34 m, 3 bending modes, 3-chord wake)
with ``dt_factor`` 1, 1/2, ... 1/16 and each ``time_scheme`` of
:data:`uq_deltawing.vlm.TIME_SCHEMES`. The flutter speed is that of
:func:`uq_deltawing.flutter.flutter_point` (the same one-step matrix and growth rate) on a
5-speed scan of [20, 40] m/s and Brent to 1e-5 m/s, at the mean plate; ``method =
"auto"`` (dense up to 800 states, shift-invert beyond). Per step the table gives the
difference to the next coarser step and the ratio of successive differences: about 1/2
at first order, 1/4 at second; the observed order is ``log2(1 / ratio)``.

``transfer`` takes the aerodynamic recursion alone: its modal transfer function
``C (zI - A)^-1 B + D`` at the flutter point (28.45 m/s, 20.73 Hz; ``z = exp(i omega dt)``)
for ``dt_factor`` 1 to 1/32, and per halving the largest change of an entry relative to the
largest entry.

``structure`` checks the coupling: on 5 x 5 rings with a 1-chord wake, the flutter speed
of :mod:`uq_deltawing.flutter` (the trapezoidal rule on the structure) beside the one with
the structure exact, where the modal impedance ``-w^2 + 2 i zeta w_s w + w_s^2 - g H(z)``
(``H`` the recursion's transfer function at ``z = exp(i w dt)``) is singular at a real
frequency ``w``.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from scipy import optimize
from uq_deltawing import flutter
from uq_deltawing.geometry import THICKNESS
from uq_deltawing.model import DeltaWingModel
from uq_deltawing.vlm import TIME_SCHEMES

DT_FACTORS = [1.0, 0.5, 0.25, 0.125, 0.0625]


def flutter_point(model: DeltaWingModel, lo: float = 20.0, hi: float = 40.0) -> tuple[float, float]:
    """Linear flutter speed (m/s) and frequency (Hz) at the mean plate: the first loss of
    stability on a 5-speed scan of [lo, hi], then Brent to 1e-5 m/s."""
    lc = model.linear

    def crit(u: float) -> complex:
        return flutter.critical_eigenvalue(lc, 1.0, THICKNESS, u, method="auto")

    grid = np.linspace(lo, hi, 5)
    prev = crit(grid[0]).real
    for a, b in zip(grid[:-1], grid[1:], strict=True):
        r = crit(b).real
        if r > 0 >= prev:
            uf = optimize.brentq(lambda u: crit(u).real, a, b, xtol=1e-5)
            return float(uf), crit(uf).imag / (2 * np.pi)
        prev = r
    return float("nan"), float("nan")


def table(scheme: str, dt_factors: list[float] = DT_FACTORS) -> list[float]:
    """Print the flutter speed per step for one scheme; returns the speeds."""
    print(f"## time_scheme = {scheme!r}")
    print("| dt_factor | states | U_f (m/s) | f_f (Hz) | difference | ratio | order | s |")
    print("|---|---|---|---|---|---|---|---|")
    speeds: list[float] = []
    for dtf in dt_factors:
        t0 = time.perf_counter()
        model = DeltaWingModel(dt_factor=dtf, time_scheme=scheme)
        uf, ff = flutter_point(model)
        speeds.append(uf)
        diff = ratio = order = ""
        if len(speeds) >= 2:
            diff = f"{speeds[-1] - speeds[-2]:+.4f}"
        if len(speeds) >= 3:
            rt = (speeds[-1] - speeds[-2]) / (speeds[-2] - speeds[-3])
            ratio, order = f"{rt:.3f}", f"{np.log2(1 / abs(rt)):.2f}"
        n = model.linear.n_states
        dt_s = time.perf_counter() - t0
        print(f"| {dtf:g} | {n} | {uf:.4f} | {ff:.3f} | {diff} | {ratio} | {order} | {dt_s:.0f} |")
        sys.stdout.flush()
    print()
    return speeds


def transfer(scheme: str, velocity: float = 28.45, frequency_hz: float = 20.73) -> None:
    """Print the convergence of the modal transfer function of the recursion alone."""
    dts = DT_FACTORS + [0.03125]
    hs = []
    for dtf in dts:
        lc = DeltaWingModel(dt_factor=dtf, time_scheme=scheme).linear
        z = np.exp(2j * np.pi * frequency_hz * lc.step_length / velocity)
        A = sp.csr_matrix(lc.A)
        M = sp.csc_matrix(z * sp.identity(A.shape[0]) - A)
        hs.append(lc.C @ spl.spsolve(M, lc.B.astype(complex)) + lc.D)
    h = np.array(hs)
    d = np.abs(np.diff(h, axis=0)).max(axis=(1, 2)) / np.abs(h[-1]).max()
    ratios = ", ".join(f"{r:.3f}" for r in d[1:] / d[:-1])
    print(f"| {scheme} | " + ", ".join(f"{v:.5f}" for v in d) + f" | {ratios} |", flush=True)


def _impedance_det(v: np.ndarray, lc: flutter.LinearCoupling, A: sp.csc_matrix) -> list[float]:
    """[Re, Im] of det of the modal impedance at frequency ``v[0]`` (rad/s), speed ``v[1]``,
    over the product of the squared natural frequencies."""
    w, u = v
    h, n = THICKNESS, lc.n_modes
    om = np.asarray(lc.omega)
    z = np.exp(1j * w * lc.step_length / u)
    eye = sp.identity(A.shape[0], format="csc")
    H = lc.C @ spl.spsolve(z * eye - A, lc.B.astype(complex)) + lc.D
    g = lc.load_factor * u**2 / h**2
    Z = -(w**2) * np.eye(n) + np.diag(2j * lc.damping_ratio * om * w + om**2)
    Z = Z - g * (H[:, 1 : 1 + n] * h + H[:, 1 + n :] * (h / u) * 1j * w)
    d = np.linalg.det(Z) / np.prod(om**2)
    return [d.real, d.imag]


def structure(scheme: str) -> None:
    """Print the flutter speed with the trapezoidal and with the exact structure."""
    print(f"## time_scheme = {scheme!r}: 5 x 5 rings, 1-chord wake")
    print("| dt_factor | U_f trapezoidal (m/s) | U_f structure exact (m/s) | difference |")
    print("|---|---|---|---|")
    for dtf in DT_FACTORS + [0.03125]:
        model = DeltaWingModel(
            dt_factor=dtf, time_scheme=scheme, n_chordwise=5, n_spanwise=5, wake_chords=1.0
        )
        lc = model.linear
        uf, ff = flutter_point(model, 15.0, 45.0)
        args = (lc, sp.csc_matrix(lc.A))
        _, u_exact = optimize.fsolve(_impedance_det, [2 * np.pi * ff, uf], args, xtol=1e-12)
        print(f"| {dtf:g} | {uf:.5f} | {u_exact:.5f} | {uf - u_exact:+.5f} |", flush=True)
    print()


def main(argv: list[str]) -> None:
    section = argv[0] if argv else "flutter"
    if section not in ("flutter", "transfer", "structure"):
        raise SystemExit(f"unknown section {section!r}; use flutter, transfer or structure")
    schemes = argv[1:] or list(TIME_SCHEMES)
    for s in schemes:
        if s not in TIME_SCHEMES:
            raise SystemExit(f"unknown scheme {s!r}; use some of {', '.join(TIME_SCHEMES)}")
    if section == "structure":
        for s in schemes:
            structure(s)
        return
    if section == "transfer":
        print("| time_scheme | change per halving, dt_factor 1 -> 1/32 | ratios |")
        print("|---|---|---|")
        for s in schemes:
            transfer(s)
        return
    for s in schemes:
        table(s)


if __name__ == "__main__":
    main(sys.argv[1:])
