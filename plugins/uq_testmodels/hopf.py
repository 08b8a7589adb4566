"""The Hopf normal form, integrated in time: a cheap model with a real flutter-like onset.

In Cartesian form, with :math:`\\rho = x^2 + y^2` and angular frequency :math:`\\omega`,

.. math::  \\dot x = g(\\rho)\\, x - \\omega y, \\qquad \\dot y = \\omega x + g(\\rho)\\, y,

so that in polar coordinates :math:`\\dot r = r\\, g(r^2)`, :math:`\\dot\\theta = \\omega`, with
:math:`g = \\mu - \\rho` (supercritical: :math:`\\dot r = \\mu r - r^3`) or
:math:`g = \\mu + \\rho - \\rho^2` (subcritical: :math:`\\dot r = \\mu r + r^3 - r^5`); see
Strogatz, *Nonlinear Dynamics and Chaos*, 2nd ed. (2015), sec. 8.2.

The bifurcation parameter mimics a panel's flutter onset: the critical speed grows as the
square root of the bending stiffness per unit mass (the frequency scaling of Attar & Dowell
eqs. 20-22 with the dynamic pressure a thin plate can resist, ``U_c^2 ~ E h^3``),

.. math::  \\mu = k\\,(U / U_c - 1), \\qquad
           U_c = U_{c,\\mathrm{ref}} \\sqrt{(E/E_\\mathrm{ref}) (h/h_\\mathrm{ref})^3}.

The output ``rms_tip`` is the root mean square of ``x(t)`` over the last 25% of the time
span, as the paper defines its wing output (Sec. IV). On the limit cycle
``x = r* cos(omega t + phi)`` and the mean of cos^2 over whole periods is 1/2, so the
analytic limit is ``rms = r* / sqrt(2)``: ``sqrt(mu / 2)`` above onset (supercritical) and 0
below it. The subcritical branch is ``r*^2 = (1 + sqrt(1 + 4 mu)) / 2``, reached from a
small start only for ``mu >= 0`` but kept down to the fold ``mu = -1/4`` from a start above
the unstable cycle ``r_u^2 = (1 - sqrt(1 + 4 mu)) / 2``: hysteresis.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import roots_legendre

from uqcore.errors import UQInputError
from uqcore.model import InputSpec, Model, OutputSpec
from uqcore.options import (
    DEFAULT_MAX_STEPS,
    as_choice,
    as_float,
    as_int,
    check_saturation_cap,
    check_steps,
    saturation_options,
)
from uqcore.params import RandomParameter

VARIANTS = ("supercritical", "subcritical")
KEEP_FRACTION = 0.25  # rms over the last quarter of the time history, like the wing


def integrate_hopf(
    mu: NDArray[np.float64],
    omega: float,
    r0: float,
    t_end: float,
    n_steps: int,
    variant: str = "supercritical",
    keep_fraction: float = KEEP_FRACTION,
) -> NDArray[np.float64]:
    """RMS of ``x`` over the last ``keep_fraction`` of a classical RK4 march from (r0, 0).

    Vectorized over the batch ``mu`` (shape (n,)); the loop runs over time steps only. The
    rms is taken over the states after each of the last ``round(keep_fraction n_steps)``
    steps. Diverged samples come back as NaN or inf.
    """
    mu = np.asarray(mu, dtype=float)
    dt = t_end / n_steps
    n_keep = max(1, round(keep_fraction * n_steps))
    subcritical = variant == "subcritical"

    def rhs(x: NDArray, y: NDArray) -> tuple[NDArray, NDArray]:
        rho = x * x + y * y
        g = mu + rho - rho * rho if subcritical else mu - rho
        return g * x - omega * y, omega * x + g * y

    x = np.full_like(mu, float(r0))
    y = np.zeros_like(mu)
    sum_sq = np.zeros_like(mu)
    with np.errstate(over="ignore", invalid="ignore"):
        for step in range(n_steps):
            k1x, k1y = rhs(x, y)
            k2x, k2y = rhs(x + 0.5 * dt * k1x, y + 0.5 * dt * k1y)
            k3x, k3y = rhs(x + 0.5 * dt * k2x, y + 0.5 * dt * k2y)
            k4x, k4y = rhs(x + dt * k3x, y + dt * k3y)
            x = x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
            y = y + dt / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)
            if step >= n_steps - n_keep:
                sum_sq += x * x
    return np.sqrt(sum_sq / n_keep)


def integrate_hopf_to_saturation(
    mu: NDArray[np.float64],
    omega: float,
    r0: float,
    t_cap: float,
    dt: float,
    variant: str = "supercritical",
    tol: float = 1.0e-4,
    cycles: int = 5,
    floor: float = 1.0e-4,
) -> tuple[NDArray[np.float64], NDArray[np.bool_], NDArray[np.float64]]:
    """RK4 march of each sample until its oscillation has settled; ``(rms, settled, t)``.

    The same RK4 step as :func:`integrate_hopf`. At each maximum of ``x`` (``x'`` turns
    from positive to non-positive within a step, at the linearly interpolated fraction
    ``th``) the maximum is the cubic Hermite interpolant of the step's end values and
    slopes. A sample settles at the first maximum where its last ``cycles + 1`` maxima
    differ by at most ``tol`` of the largest, or where the whole last cycle stayed below
    ``floor`` (decayed); its rms is then over the last ``cycles`` cycles (maximum to
    maximum, trapezoids) and it is no longer updated. A sample that does not settle by
    ``t_cap`` gets the fixed-time rms of :func:`integrate_hopf` over the cap. Every
    operation is elementwise over the batch, so a sample's result does not depend on it.
    """
    mu = np.asarray(mu, dtype=float)
    n_steps = max(4, round(t_cap / dt))
    n_keep = max(1, round(KEEP_FRACTION * n_steps))
    subcritical = variant == "subcritical"

    def rhs(x: NDArray, y: NDArray) -> tuple[NDArray, NDArray]:
        rho = x * x + y * y
        g = mu + rho - rho * rho if subcritical else mu - rho
        return g * x - omega * y, omega * x + g * y

    b = mu.shape[0]
    x = np.full_like(mu, float(r0))
    y = np.zeros_like(mu)
    vx, _ = rhs(x, y)
    sum_sq = np.zeros(b)  # fixed-time window, for the samples that reach the cap
    cyc_int = np.zeros(b)
    cyc_peak = np.zeros(b)
    n_max = np.zeros(b, dtype=np.int64)
    ring_amp = np.zeros((b, cycles + 1))
    ring_t = np.zeros((b, cycles + 1))
    ring_int = np.zeros((b, cycles + 1))
    ring_peak = np.zeros((b, cycles + 1))
    settled = np.zeros(b, dtype=bool)
    settle_t = np.full(b, n_steps * dt)
    rms = np.zeros(b)
    rows = np.arange(b)
    with np.errstate(over="ignore", invalid="ignore"):
        for step in range(n_steps):
            run = ~settled
            k1x, k1y = rhs(x, y)
            k2x, k2y = rhs(x + 0.5 * dt * k1x, y + 0.5 * dt * k1y)
            k3x, k3y = rhs(x + 0.5 * dt * k2x, y + 0.5 * dt * k2y)
            k4x, k4y = rhs(x + dt * k3x, y + dt * k3y)
            xn = np.where(run, x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x), x)
            yn = np.where(run, y + dt / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y), y)
            vn, _ = rhs(xn, yn)
            if step >= n_steps - n_keep:
                sum_sq += xn * xn
            t = (step + 1) * dt
            top = run & (vx > 0.0) & (vn <= 0.0)
            th = np.where(top, vx / np.where(top, vx - vn, 1.0), 0.0)
            th2, th3 = th * th, th * th * th
            amp = (
                (2 * th3 - 3 * th2 + 1) * x
                + (th3 - 2 * th2 + th) * dt * vx
                + (3 * th2 - 2 * th3) * xn
                + (th3 - th2) * dt * vn
            )
            slot = n_max % (cycles + 1)
            i = rows[top]
            ring_amp[i, slot[i]] = amp[i]
            ring_t[i, slot[i]] = (t - dt + th * dt)[i]
            ring_int[i, slot[i]] = (cyc_int + 0.5 * (x * x + amp * amp) * th * dt)[i]
            ring_peak[i, slot[i]] = np.maximum(cyc_peak, np.maximum(np.abs(x), np.abs(amp)))[i]
            full = np.where(top, 0.0, cyc_int + 0.5 * (x * x + xn * xn) * dt)
            cyc_int = np.where(top, 0.5 * (amp * amp + xn * xn) * (1.0 - th) * dt, full)
            cyc_peak = np.where(
                top, np.maximum(np.abs(amp), np.abs(xn)), np.maximum(cyc_peak, np.abs(xn))
            )
            n_max = n_max + top
            x, y, vx = xn, yn, vn
            check = i[n_max[i] > cycles]  # whole cycles to compare
            if check.size:
                amps = ring_amp[check]
                hi, lo = amps.max(axis=1), amps.min(axis=1)
                level = np.maximum(np.abs(hi), np.abs(lo))
                decayed = ring_peak[check, slot[check]] < floor
                done = (hi - lo <= tol * level) | decayed
                if done.any():
                    j = check[done]
                    last = slot[j]
                    first = (last + 1) % (cycles + 1)  # the oldest of the cycles + 1 maxima
                    span = ring_t[j, last] - ring_t[j, first]
                    total = np.zeros(j.size)  # in a fixed order, whatever the batch
                    for c in range(cycles + 1):
                        total += np.where(first == c, 0.0, ring_int[j, c])
                    rms[j] = np.sqrt(total / span)
                    settled[j] = True
                    settle_t[j] = t
            if settled.all():
                break
    rms = np.where(settled, rms, np.sqrt(sum_sq / n_keep))
    return rms, settled, settle_t


def limit_cycle_radius(
    mu: ArrayLike, variant: str = "supercritical", r0: float = 0.05
) -> NDArray[np.float64]:
    """Radius ``r*`` of the attractor reached from ``r(0) = r0`` (0: the fixed point)."""
    mu = np.asarray(mu, dtype=float)
    if variant == "supercritical":
        return np.sqrt(np.maximum(mu, 0.0))
    disc = np.sqrt(np.maximum(1.0 + 4.0 * mu, 0.0))
    stable_sq = 0.5 * (1.0 + disc)
    unstable_sq = np.where(mu < 0, 0.5 * (1.0 - disc), 0.0)
    on_branch = (mu >= -0.25) & ((mu >= 0) | (r0**2 > unstable_sq))
    return np.where(on_branch, np.sqrt(stable_sq), 0.0)


def finite_time_rms(
    mu: ArrayLike, r0: float, t_end: float, keep_fraction: float = KEEP_FRACTION
) -> NDArray[np.float64]:
    """Closed-form rms of ``x`` over the last ``keep_fraction`` of ``[0, t_end]`` (supercritical).

    ``dr/dt = mu r - r^3`` from ``r0`` integrates to ``r^2(t) = mu / (1 + c exp(-2 mu t))``,
    ``c = mu / r0^2 - 1`` (``r0^2 / (1 + 2 r0^2 t)`` at ``mu = 0``), whose mean over the
    window ``[t1, t2]`` is ``mu + ln((1 + c e^{-2 mu t2}) / (1 + c e^{-2 mu t1})) / (2 T)``;
    with ``mean(cos^2) = 1/2`` the rms is ``sqrt(mean(r^2) / 2)``. This is what a finite march
    converges to as ``dt -> 0`` (up to the O(r'/(omega r)) error of averaging ``cos^2`` under
    a slowly varying amplitude), including the slow growth near onset that the long-time
    limit ``sqrt(mu / 2)`` ignores.
    """
    mu = np.asarray(mu, dtype=float)
    t2 = float(t_end)
    span = keep_fraction * t2
    t1 = t2 - span
    r2 = r0 * r0
    small = np.abs(mu) < 1e-9
    m = np.where(small, 1.0, mu)  # placeholder where mu ~ 0, replaced below
    c = m / r2 - 1.0
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # mu > 0: c > -1 and the logarithms are of positive numbers
        grow = m + (np.log1p(c * np.exp(-2 * m * t2)) - np.log1p(c * np.exp(-2 * m * t1))) / (
            2 * span
        )
        # mu < 0: c < -1; factor out c e^{2|mu| t} to avoid overflow
        a = -1.0 / c  # in (0, 1)
        x1, x2 = -2 * m * t1, -2 * m * t2
        decay = (np.log1p(-a * np.exp(-x2)) - np.log1p(-a * np.exp(-x1))) / (2 * span)
        mean_sq = np.where(m > 0, grow, decay)
    onset = np.log((1 + 2 * r2 * t2) / (1 + 2 * r2 * t1)) / (2 * span)
    mean_sq = np.where(small, onset, mean_sq)
    return np.sqrt(np.maximum(mean_sq, 0.0) / 2.0)


class HopfOscillator(Model):
    """Hopf normal form with a flutter-like bifurcation parameter (see the module docstring).

    Parameters
    ----------
    variant
        ``"supercritical"`` (default) or ``"subcritical"``.
    onset_velocity
        ``U_c,ref``, the onset speed (m/s) at the reference thickness and modulus. The default
        26 m/s sits where Attar & Dowell place the deterministic flutter speed of their wing,
        between 25 m/s (no response, Fig. 8) and 27 m/s (LCO, Fig. 9).
    thickness_ref, youngs_modulus_ref
        Reference values (m, Pa): the paper's means.
    growth
        ``k`` (1/s), the growth rate per unit relative overspeed.
    frequency
        Oscillation frequency ``omega / (2 pi)`` (Hz).
    r0
        Initial amplitude ``x(0)`` (``y(0) = 0``); selects the branch in the hysteresis loop.
    t_end
        Time span (s), or ``"saturate"``: march each sample until its oscillation has
        settled (``integrate_hopf_to_saturation``), at most ``max_sim_time`` s.
    dt
        RK4 step (s); ``t_end / dt`` is rounded to whole steps.
    max_sim_time
        Cap on the time span of ``t_end = "saturate"`` (s); a sample that has not settled
        by then has the rms of a fixed run that long.
    saturation_tol
        Settled when the last ``saturation_cycles + 1`` maxima of ``x`` differ by at most
        this fraction of the largest (the rms is then about ``tol / (2 mu cycles T)`` low).
    saturation_cycles
        Cycles compared, and the rms is over.
    saturation_floor
        Settled (decayed) when a whole cycle stays below this ``|x|``.
    max_steps
        Most RK4 steps one run may take (``t_end / dt``); more is refused when the model
        is built, so a mistyped ``t_end`` or ``dt`` cannot run for ever.
    """

    non_result_options: ClassVar[tuple[str, ...]] = ("max_steps",)

    name: ClassVar[str] = "hopf"
    inputs = (
        InputSpec("velocity", "m/s", 27.0, 0.0, None, "free-stream speed U"),
        InputSpec("thickness", "m", 0.0016, 0.0, None, "plate thickness h"),
        InputSpec("youngs_modulus", "Pa", 3.3e9, 0.0, None, "elastic modulus E"),
    )
    outputs = (
        OutputSpec("rms_tip", "1", "rms of x over the last 25% of the time history"),
        OutputSpec("settled", "1", "1 where the oscillation settled (t_end='saturate')"),
        OutputSpec("settle_time", "s", "time it settled, else the cap (t_end='saturate')"),
    )

    def __init__(
        self,
        variant: str = "supercritical",
        onset_velocity: float = 26.0,
        thickness_ref: float = 0.0016,
        youngs_modulus_ref: float = 3.3e9,
        growth: float = 10.0,
        frequency: float = 5.0,
        r0: float = 0.05,
        t_end: float = 20.0,
        dt: float = 0.005,
        max_steps: int = DEFAULT_MAX_STEPS,
        max_sim_time: float = 200.0,
        saturation_tol: float = 1e-4,
        saturation_cycles: int = 5,
        saturation_floor: float = 1e-4,
    ) -> None:
        f = "model.hopf."
        saturate = isinstance(t_end, str)
        if saturate:
            as_choice(t_end, f + "t_end", ("saturate",))
        self.max_sim_time = as_float(max_sim_time, f + "max_sim_time", low=0.0, low_open=True)
        self.saturation_tol, self.saturation_cycles, self.saturation_floor = saturation_options(
            saturation_tol, saturation_cycles, saturation_floor, f
        )
        if variant not in VARIANTS:
            raise UQInputError(
                "model.hopf.variant", f"unknown variant {variant!r}", "use " + " or ".join(VARIANTS)
            )
        positives = {
            "onset_velocity": onset_velocity,
            "thickness_ref": thickness_ref,
            "youngs_modulus_ref": youngs_modulus_ref,
            "growth": growth,
            "frequency": frequency,
            "r0": r0,
            "t_end": self.max_sim_time if saturate else t_end,
            "dt": dt,
        }
        for field, value in positives.items():
            as_float(value, f + field, low=0.0, low_open=True)
        self.max_steps = as_int(max_steps, f + "max_steps", low=1)
        span, name = (self.max_sim_time, "max_sim_time") if saturate else (t_end, "t_end")
        if dt > span / 4:
            raise UQInputError("model.hopf.dt", f"{dt} is too large for {name} = {span}")
        check_steps(span / dt, f + name, self.max_steps, f"one run ({name} / dt)")
        if saturate:
            check_saturation_cap(
                self.max_sim_time, self.saturation_cycles, frequency, f + "max_sim_time", 200
            )
        self.variant = variant
        self.onset_velocity = float(onset_velocity)
        self.thickness_ref = float(thickness_ref)
        self.youngs_modulus_ref = float(youngs_modulus_ref)
        self.growth = float(growth)
        self.frequency = float(frequency)
        self.r0 = float(r0)
        self.t_end: float | str = "saturate" if saturate else float(t_end)
        self.dt = float(dt)

    # -- the bifurcation parameter -------------------------------------------------------
    def _critical(self, batch: Mapping[str, NDArray[np.float64]]) -> NDArray[np.float64]:
        e = batch["youngs_modulus"] / self.youngs_modulus_ref
        h = batch["thickness"] / self.thickness_ref
        return self.onset_velocity * np.sqrt(e * h**3)

    def critical_velocity(self, inputs: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """Onset speed ``U_c(h, E)`` (m/s) at the samples."""
        return self._critical(self.prepare_inputs(inputs))

    def mu(self, inputs: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """Bifurcation parameter ``mu = k (U / U_c - 1)`` (1/s) at the samples."""
        batch = self.prepare_inputs(inputs)
        with np.errstate(divide="ignore"):
            return self.growth * (batch["velocity"] / self._critical(batch) - 1.0)

    def analytic_rms(self, inputs: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """The long-time limit of ``rms_tip``: ``r* / sqrt(2)`` on the attractor reached."""
        return limit_cycle_radius(self.mu(inputs), self.variant, self.r0) / np.sqrt(2.0)

    def finite_time_rms(self, inputs: Mapping[str, ArrayLike]) -> NDArray[np.float64]:
        """Closed-form ``rms_tip`` after the model's finite time span (supercritical only).

        See :func:`finite_time_rms`; unlike :meth:`analytic_rms` it includes the slow growth
        near onset, so it matches the time march there too.
        """
        if self.variant != "supercritical":
            raise UQInputError(
                "model.hopf.variant", "no finite-time closed form for the subcritical variant"
            )
        return finite_time_rms(self.mu(inputs), self.r0, self._fixed_t_end())

    def _fixed_t_end(self) -> float:
        if self.saturate:
            raise UQInputError(
                "model.hopf.t_end",
                "no finite-time closed form when marching to saturation",
                "use the long-time limit (analytic_rms, horizon='limit')",
            )
        return float(self.t_end)

    def _rms_of_mu(self, mu: float, horizon: str) -> float:
        if horizon == "finite":
            return float(finite_time_rms(mu, self.r0, self._fixed_t_end()))
        return float(limit_cycle_radius(mu, self.variant, self.r0)) / np.sqrt(2.0)

    def onset_mu(self, level: float, horizon: str = "limit") -> float:
        """Smallest ``mu`` whose rms exceeds ``level`` (the rms is nondecreasing in mu).

        ``horizon = "limit"``: the long-time limit; ``"finite"``: after ``t_end``
        (supercritical only), see :meth:`finite_time_rms`.
        """
        if horizon not in ("limit", "finite"):
            raise UQInputError("horizon", f"unknown horizon {horizon!r}", "use 'limit' or 'finite'")
        if horizon == "finite" and self.variant != "supercritical":
            raise UQInputError(
                "model.hopf.variant", "no finite-time closed form for the subcritical variant"
            )
        if level < 0:
            return -np.inf
        lo, hi = -1.0, max(1.0, 4.0 * level**2)
        while self._rms_of_mu(lo, horizon) > level:
            lo *= 2.0
        while self._rms_of_mu(hi, horizon) <= level:
            hi *= 2.0
        for _ in range(200):  # bisection to machine precision
            mid = 0.5 * (lo + hi)
            if self._rms_of_mu(mid, horizon) > level:
                hi = mid
            else:
                lo = mid
            if hi - lo <= 1e-15 * max(1.0, abs(hi)):
                break
        return float(hi)

    def analytic_exceedance(
        self,
        level: float,
        random: Sequence[RandomParameter],
        fixed: Mapping[str, float] | None = None,
        n_quad: int = 256,
        horizon: str = "limit",
    ) -> float:
        """``P(rms > level)`` for random thickness and/or modulus.

        ``rms > level`` exactly when ``mu > onset_mu(level)``, i.e. when
        ``E h^3 < E_ref h_ref^3 (U / ((1 + mu_L / k) U_c,ref))^2``. With one random input
        this is its CDF at the threshold; with both (independent) it is the integral over
        the modulus' distribution, by Gauss-Legendre quadrature in probability space.
        ``fixed`` gives the non-random inputs (nominal values by default). ``horizon =
        "limit"`` uses the long-time rms (valid where the integration time suffices: with the
        defaults for ``mu_L = 2 level^2 >= 0.5``); ``"finite"`` the closed-form rms after
        ``t_end`` (supercritical), which is what a full-model Monte Carlo of this model sees.
        """
        params = {p.name: p for p in random}
        for name in params:
            if name not in ("thickness", "youngs_modulus"):
                raise UQInputError(
                    f"random.{name}",
                    "no closed form for this random input",
                    "make only thickness and youngs_modulus random",
                )
        values = {s.name: s.nominal for s in self.inputs}
        for name in fixed or {}:
            if name not in values:
                raise UQInputError(
                    f"fixed.{name}", "not an input of model 'hopf'", f"inputs: {', '.join(values)}"
                )
        values |= dict(fixed or {})
        mu_l = self.onset_mu(level, horizon)
        ratio = values["velocity"] / ((1.0 + mu_l / self.growth) * self.onset_velocity)
        stiffness = ratio**2  # threshold of (E / E_ref) (h / h_ref)^3
        h_param, e_param = params.get("thickness"), params.get("youngs_modulus")
        if h_param is None and e_param is None:
            e = values["youngs_modulus"] / self.youngs_modulus_ref
            h = values["thickness"] / self.thickness_ref
            return float(e * h**3 < stiffness)
        if e_param is None:
            e = values["youngs_modulus"] / self.youngs_modulus_ref
            return float(h_param.dist.cdf(self.thickness_ref * np.cbrt(stiffness / e)))
        if h_param is None:
            h = values["thickness"] / self.thickness_ref
            return float(e_param.dist.cdf(self.youngs_modulus_ref * stiffness / h**3))
        nodes, weights = roots_legendre(n_quad)
        u = 0.5 * (nodes + 1.0)
        e = e_param.from_unit(u) / self.youngs_modulus_ref
        with np.errstate(divide="ignore", invalid="ignore"):
            h_c = self.thickness_ref * np.cbrt(stiffness / e)
        inner = np.where(e > 0, h_param.dist.cdf(h_c), 1.0)
        return float(0.5 * np.sum(weights * inner))

    # -- evaluation ----------------------------------------------------------------------
    @property
    def saturate(self) -> bool:
        """Whether samples march to saturation (``t_end = "saturate"``)."""
        return self.t_end == "saturate"

    @property
    def n_steps(self) -> int:
        """RK4 steps of a fixed run (of the cap when marching to saturation)."""
        span = self.max_sim_time if self.saturate else float(self.t_end)
        return max(4, round(span / self.dt))

    def _evaluate(self, batch: dict[str, NDArray[np.float64]]) -> Mapping[str, NDArray]:
        with np.errstate(divide="ignore", invalid="ignore"):
            mu = self.growth * (batch["velocity"] / self._critical(batch) - 1.0)
        omega = 2.0 * np.pi * self.frequency
        if self.saturate:
            rms, settled, settle_time = integrate_hopf_to_saturation(
                mu, omega, self.r0, self.max_sim_time, self.dt, self.variant,
                self.saturation_tol, self.saturation_cycles, self.saturation_floor,
            )  # fmt: skip
            return {"rms_tip": rms, "settled": settled.astype(float), "settle_time": settle_time}
        rms = integrate_hopf(mu, omega, self.r0, float(self.t_end), self.n_steps, self.variant)
        return {"rms_tip": rms}

    def diagnostics(self, inputs: Mapping[str, float] | None = None) -> dict:
        """Onset speed, ``mu`` and the analytic rms at ``inputs`` (nominal by default)."""
        point = {k: [v] for k, v in (inputs or {}).items()}
        return {
            "critical_velocity": float(self.critical_velocity(point)[0]),
            "mu": float(self.mu(point)[0]),
            "analytic_rms": float(self.analytic_rms(point)[0]),
            "n_steps": self.n_steps,
        }
