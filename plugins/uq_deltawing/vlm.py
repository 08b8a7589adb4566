"""Unsteady vortex-lattice aerodynamics of a planar, deforming wing (Katz & Plotkin ch. 12-13).

Vortex rings on the wing (``lattice``) and a planar wake shed from the trailing edge each
step (``wake``), with the small-disturbance normal-wash condition of Attar & Dowell (2006),
eqs. 14-16, and loads from the linearized unsteady Bernoulli equation (eq. 17).

Reduced units. Circulation is scaled as ``gamma = Gamma / (U * step_length)`` and time as
steps of ``dt = step_length / U``; influence matrices are made dimensionless by
``step_length``. The whole recursion then depends on the geometry only, not on U.

At step ``k``, with effective angle ``alpha_eff`` at the collocation points
(``alpha - dw/dx - (1/U) dw/dt``, rad), the bound circulation solves

    A_b gamma_k = alpha_eff_k - sum_{d=1..N_w} A_w,d g_{k-d},     g = gamma[trailing edge],

and the pressure jump ``dCp = (p_lower - p_upper) / (rho U^2 / 2)`` of panel ``p`` is the
Kutta-Joukowski force of its bound segment plus the unsteady Bernoulli term,

    dCp_p = 2 (step_length * dy_p / S_p) (gamma_p - gamma_upstream(p)) + 2 (gamma_p,k - gamma_p,k-1).

That is the paper's scheme (``time_scheme = "paper"``), first order in the step; with
``"second-order"`` the last term is ``3 gamma_p,k - 4 gamma_p,k-1 + gamma_p,k-2`` and the
wake starts half a step behind the trailing-edge rings (see :class:`UnsteadyVLM`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from uq_deltawing.biot_savart import ring_downwash
from uq_deltawing.lattice import (
    Lattice,
    delta_wing_lattice,
    rectangular_lattice,
    trapezoid_lattice,
)
from uq_deltawing.wake import FAR_WAKES, buffer_rings, n_wake_rows, wake_rings
from uqcore.errors import UQInputError

__all__ = [
    "TIME_SCHEMES",
    "AeroRecursion",
    "AeroState",
    "Lattice",
    "PanelHistory",
    "UnsteadyVLM",
    "delta_wing_lattice",
    "load_weights",
    "rectangular_lattice",
    "thin_plate_spline_matrix",
    "trapezoid_lattice",
]


#: Time discretizations of the vortex lattice (see :class:`UnsteadyVLM`): ``"paper"``
#: (Attar & Dowell 2006, first order in the step), ``"second-order"``, and its two parts
#: alone, ``"bdf2-load"`` and ``"mid-step-wake"`` (for the order study,
#: ``examples/validation/time_order.py``).
TIME_SCHEMES = ("paper", "second-order", "bdf2-load", "mid-step-wake")
#: dGamma/dt of the unsteady Bernoulli term: coefficients of gamma_k, gamma_{k-1},
#: gamma_{k-2} (times 1/dt): the backward difference and the 3-point one (BDF2).
_BACKWARD = (1.0, -1.0, 0.0)
_BDF2 = (1.5, -2.0, 0.5)


def _positive(field_name: str, value: object) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise UQInputError(
            field_name, f"must be a number, got {value!r}", "give a positive number"
        ) from None
    if not np.isfinite(v) or v <= 0.0:
        raise UQInputError(
            field_name, f"must be finite and > 0, got {value!r}", "give a positive number"
        )
    return v


def _matrix(field_name: str, value: object, n_rows: int) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] != n_rows:
        raise UQInputError(
            field_name,
            f"must have shape (n_panels={n_rows}, k), got {a.shape}",
            "one row per panel",
        )
    if not np.all(np.isfinite(a)):
        raise UQInputError(field_name, "contains NaN or inf", "pass finite values")
    return a


@dataclass(frozen=True, eq=False)
class PanelHistory:
    """Result of the full panel time march (reduced units, see the module docstring).

    ``gamma_bound`` (n_steps, n_panels) bound ring circulations, ``dcp`` (n_steps, n_panels)
    pressure jumps, ``gamma_wake`` (n_rows, n_spanwise) wake circulations after the last
    step (row 0 the newest) and ``wake_rings`` their vertices (n_rows, n_spanwise, 4, 2).
    """

    gamma_bound: np.ndarray
    dcp: np.ndarray
    gamma_wake: np.ndarray
    wake_rings: np.ndarray


class UnsteadyVLM:
    """Unsteady vortex-ring method on a lattice with a planar, convected wake.

    Parameters
    ----------
    lattice
        Bound vortex-ring geometry.
    wake_chords
        Wake length kept, in reference (root) chords; older wake rings are dropped.
    dt_factor
        Step length ``U dt`` in root panel chords (1 puts one wake row per panel chord).
    symmetric
        Add the mirror image about y = 0 (the lattice is then a half wing, root at y = 0).
    far_wake
        ``"drop"`` (the paper's truncated wake) or ``"semi-infinite"`` (oldest row lumped
        into a horseshoe whose legs run far downstream).
    time_scheme
        ``"paper"`` (the default): ``dGamma/dt`` of the unsteady Bernoulli term by the
        backward difference ``gamma_k - gamma_{k-1}`` (centred at k - 1/2, not at k where
        the Kutta-Joukowski term and the boundary condition are), and the newest shed
        vortex at the trailing segment of the trailing-edge ring (the circulation shed
        over the step, which left the edge half a step ago on average). Both lag the load
        by half a step: first order in ``dt_factor``. ``"second-order"``: the 3-point
        backward difference ``(3 gamma_k - 4 gamma_{k-1} + gamma_{k-2}) / 2`` and the wake
        half a step farther downstream (the trailing-edge ring stretched by ``U dt / 2``,
        so every shed vortex sits at the middle of its step's path; Katz & Plotkin sec.
        13.12 place it at 0.2-0.3 U dt); ``"bdf2-load"`` and ``"mid-step-wake"`` are each
        part alone.
    """

    def __init__(
        self,
        lattice: Lattice,
        wake_chords: float = 3.0,
        dt_factor: float = 1.0,
        symmetric: bool = True,
        *,
        far_wake: str = "drop",
        time_scheme: str = "paper",
    ) -> None:
        if not isinstance(lattice, Lattice):
            raise UQInputError(
                "lattice",
                f"expected a Lattice, got {type(lattice).__name__}",
                "build one with delta_wing_lattice(...)",
            )
        self.wake_chords = _positive("wake_chords", wake_chords)
        self.dt_factor = _positive("dt_factor", dt_factor)
        if far_wake not in FAR_WAKES:
            raise UQInputError(
                "far_wake", f"unknown far-wake model {far_wake!r}", f"use one of {FAR_WAKES}"
            )
        if time_scheme not in TIME_SCHEMES:
            raise UQInputError(
                "time_scheme",
                f"unknown time scheme {time_scheme!r}",
                f"use one of {', '.join(TIME_SCHEMES)}",
            )
        self.time_scheme = time_scheme
        #: coefficients of gamma_k, gamma_{k-1}, gamma_{k-2} in dGamma/dt * dt
        self.ddt = _BDF2 if time_scheme in ("second-order", "bdf2-load") else _BACKWARD
        #: newest wake row's leading segment behind the trailing-edge rings, in steps
        self.wake_offset = 0.5 if time_scheme in ("second-order", "mid-step-wake") else 0.0
        if symmetric and not lattice.is_half:
            raise UQInputError(
                "symmetric",
                "the lattice crosses y = 0",
                "use symmetric=False for a full-span lattice",
            )
        self.lattice = lattice
        self.symmetric = bool(symmetric)
        self.far_wake = far_wake
        self.step_length = self.dt_factor * lattice.root_panel_chord
        self.n_wake = n_wake_rows(self.wake_chords, lattice.reference_chord, self.step_length)
        self._core = 1e-9 * lattice.reference_chord
        ds = self.step_length
        n, ns = lattice.n_panels, lattice.n_spanwise
        #: (n, n) dimensionless downwash of the bound rings at the collocation points
        self.bound_influence = ds * ring_downwash(
            lattice.collocation, lattice.rings, self.symmetric, self._core
        )
        if self.wake_offset:  # the stretched trailing-edge rings carry gamma_TE too
            buf = buffer_rings(lattice, self.wake_offset * ds)
            self.bound_influence[:, lattice.trailing_edge] += ds * ring_downwash(
                lattice.collocation, buf, self.symmetric, self._core
            )
        rings = wake_rings(lattice, ds, self.n_wake, far_wake, self.wake_offset)
        aw = ds * ring_downwash(
            lattice.collocation, rings.reshape(-1, 4, 2), self.symmetric, self._core
        )
        #: (n_wake, n, n_spanwise) dimensionless downwash of the wake ring of age d + 1
        self.wake_influence = np.ascontiguousarray(
            aw.reshape(n, self.n_wake, ns).transpose(1, 0, 2)
        )
        self._lu = scipy.linalg.lu_factor(self.bound_influence)
        # steady (Kutta-Joukowski) part of dCp: G @ gamma
        up = lattice.upstream
        g = np.diag(2.0 * ds * lattice.bound_span / lattice.panel_area)
        lead = up >= 0
        g[np.flatnonzero(lead), up[lead]] = -np.diag(g)[lead]
        self.kinematic_load = g

    # ---- basic operations -------------------------------------------------------------
    def time_step(self, velocity: float | np.ndarray) -> float | np.ndarray:
        """Physical time step ``dt = step_length / U`` in s for flight speed(s) U in m/s."""
        return self.step_length / np.asarray(velocity, dtype=float)

    def solve_bound(self, rhs: np.ndarray) -> np.ndarray:
        """Bound circulation for a normal-wash right-hand side (n_panels, ...) (LU, once)."""
        return scipy.linalg.lu_solve(self._lu, rhs)

    def steady_circulation(self, alpha_eff: np.ndarray) -> np.ndarray:
        """Steady bound circulation (reduced) for a constant effective angle (n_panels, ...).

        The steady wake holds the trailing-edge circulation in every kept row.
        """
        lat = self.lattice
        a = self.bound_influence.copy()
        a[:, lat.trailing_edge] += self.wake_influence.sum(axis=0)
        return np.linalg.solve(a, np.asarray(alpha_eff, dtype=float))

    def steady_dcp(self, alpha_eff: np.ndarray) -> np.ndarray:
        """Steady pressure jump (n_panels, ...) for a constant effective angle."""
        return self.kinematic_load @ self.steady_circulation(alpha_eff)

    def steady_lift_slope(self) -> float:
        """dCL/dalpha per rad of the whole wing (half wing + image when ``symmetric``).

        Computed with the configured wake (length and far-wake model); the image carries
        the same lift as the half wing, so the full-wing CL equals the half-wing CL.
        """
        lat = self.lattice
        dcp = self.steady_dcp(np.ones(lat.n_panels))
        return float(dcp @ lat.panel_area / lat.area)

    # ---- full panel form --------------------------------------------------------------
    def march(self, alpha_eff: np.ndarray) -> PanelHistory:
        """Time march in the explicit panel form (Katz & Plotkin sec. 13.12 style).

        Each step the wake rings are convected one step length downstream, a new row is
        shed from the trailing edge with the previous trailing-edge circulation, rows older
        than the wake length are dropped (or lumped), the wake downwash is recomputed from
        the ring positions by Biot-Savart, and the bound circulation is solved.
        ``alpha_eff`` is (n_steps, n_panels); the wing starts from rest with no wake.
        Reference implementation for validation; use :meth:`reduced` for production.
        """
        lat = self.lattice
        al = np.asarray(alpha_eff, dtype=float)
        if al.ndim != 2 or al.shape[1] != lat.n_panels:
            raise UQInputError(
                "alpha_eff",
                f"must be (n_steps, {lat.n_panels}), got {al.shape}",
                "one column per panel",
            )
        ds, ns = self.step_length, lat.n_spanwise
        te = lat.rings[lat.trailing_edge]
        te_in, te_out = te[:, 3], te[:, 2]
        lead_x = np.zeros(0)  # downstream offset of each wake row's leading segment
        gw = np.zeros((0, ns))
        g_prev = np.zeros(lat.n_panels)
        g_prev2 = np.zeros(lat.n_panels)
        c0, c1, c2 = self.ddt
        lead0 = self.wake_offset * ds
        gam = np.empty_like(al)
        dcp = np.empty_like(al)
        rings = np.zeros((0, ns, 4, 2))
        for k in range(al.shape[0]):
            if k > 0:  # convect, shed, truncate
                lead_x = np.concatenate([[lead0], lead_x + ds])[: self.n_wake]
                gw = np.concatenate([g_prev[lat.trailing_edge][None], gw])[: self.n_wake]
            trail_x = lead_x + ds
            if lead0 and self.far_wake == "drop" and lead_x.size == self.n_wake:
                trail_x[-1] -= lead0  # the wake still ends n_wake step lengths behind
            if self.far_wake == "semi-infinite" and lead_x.size == self.n_wake:
                trail_x[-1] = lead_x[-1] + 1.0e5 * lat.reference_chord
            sl = np.stack([lead_x, np.zeros_like(lead_x)], -1)[:, None]
            st = np.stack([trail_x, np.zeros_like(trail_x)], -1)[:, None]
            rings = np.stack([te_in + sl, te_out + sl, te_out + st, te_in + st], axis=2)
            rhs = al[k].copy()
            if gw.size:
                aw = ring_downwash(
                    lat.collocation, rings.reshape(-1, 4, 2), self.symmetric, self._core
                )
                rhs -= ds * aw @ gw.ravel()
            g = self.solve_bound(rhs)
            gam[k] = g
            if c2:
                dcp[k] = self.kinematic_load @ g + 2.0 * (c0 * g + c1 * g_prev + c2 * g_prev2)
            else:  # the paper's backward difference, bit for bit
                dcp[k] = self.kinematic_load @ g + 2.0 * (g - g_prev)
            g_prev2, g_prev = g_prev, g
        return PanelHistory(gamma_bound=gam, dcp=dcp, gamma_wake=gw, wake_rings=rings)

    # ---- reduced form -----------------------------------------------------------------
    def reduced(self, input_angles: np.ndarray, output_weights: np.ndarray) -> AeroRecursion:
        """Exact reduced recursion for inputs ``u`` (alpha_eff = input_angles @ u) and outputs
        ``y = output_weights.T @ dCp``; see :class:`AeroRecursion`."""
        n = self.lattice.n_panels
        p = _matrix("input_angles", input_angles, n)
        w = _matrix("output_weights", output_weights, n)
        return AeroRecursion(self, p, w)


@dataclass(eq=False)
class _DelayLine:
    """Shared ring buffer of trailing-edge circulations, stored twice so that the window
    of the last ``L`` values is always one contiguous slice."""

    buf: np.ndarray  # (batch, 2L, n_entries)
    version: int = 0


@dataclass(frozen=True, eq=False)
class AeroState:
    """State of a batch of aerodynamic recursions at one step.

    ``u_prev`` (batch, m) is the previous input; the delay line holds the last ``L = n_wake
    + 1`` shed trailing-edge circulations. :meth:`AeroRecursion.advance` updates the delay
    line in place, which consumes the state it is given (further use raises); call
    :meth:`copy` first to keep a branch point.
    """

    u_prev: np.ndarray
    _line: _DelayLine = field(repr=False)
    _pos: int
    _version: int
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def batch(self) -> int:
        """Number of samples."""
        return self.u_prev.shape[0]

    def copy(self) -> AeroState:
        """An independent copy (its own delay line)."""
        self._check()
        return AeroState(self.u_prev.copy(), _DelayLine(self._line.buf.copy()), self._pos, 0)

    def _check(self) -> None:
        if self._version != self._line.version:
            raise RuntimeError(
                "this AeroState was consumed by advance(); use the state it returned (or copy() before advancing)"
            )

    def window(self) -> np.ndarray:
        """(batch, L * n_entries) last L delay-line entries, oldest first (a view)."""
        self._check()
        lo = self._pos + 1
        length = self._line.buf.shape[1] // 2
        return self._line.buf[:, lo : lo + length].reshape(self.batch, -1)

    def vector(self) -> np.ndarray:
        """(batch, n_states) state in the ordering of :meth:`AeroRecursion.dense`."""
        win = self.window()
        ns = self._line.buf.shape[2]
        newest_first = win.reshape(self.batch, -1, ns)[:, ::-1].reshape(self.batch, -1)
        return np.concatenate([self.u_prev, newest_first], axis=1)


class AeroRecursion:
    """Exact discrete-time aerodynamic recursion for a batch: the wake as a delay line.

    With the input ``u_k`` (batch, m) and ``g_k`` the trailing-edge circulation shed at step
    k, the bound circulation is ``gamma_k = M_u u_k - sum_d M_d g_{k-d}`` (the LU-solved
    influence matrices), so the outputs ``y_k = W^T dCp_k`` and the next shed values are
    small matrix products of ``u_k``, ``u_{k-1}`` and the last ``n_wake + 1`` values of g.
    State vector (see :meth:`dense`): ``[u_{k-1}, g_{k-1}, g_{k-2}, ..., g_{k-L}]``.

    With the 3-point dGamma/dt (``time_scheme`` ``"second-order"`` or ``"bdf2-load"``)
    ``y_k`` also takes ``gamma_{k-2}``: ``L = n_wake + 2``, and each delay-line entry is
    ``[g_k, q_k]`` with ``q_k = W^T M_u u_k`` (r values), which enters ``y_{k+2}``, so that
    every stepper of the delay line runs it unchanged; ``n_entries`` is then
    ``n_spanwise + r`` (else ``n_spanwise``) and "g" below stands for the whole entry.

    Attributes (read-only, stable: callers may build their own steppers on them)
    ----------------------------------------------------------------------------
    d_u, c_u
        (r, m): ``y_k = D_u u_k + C_u u_{k-1} + sum_{d=1..L} C_d g_{k-d}``.
    c_delay
        (L, r, n_entries), ``c_delay[d - 1] = C_d``.
    t_u, t_delay
        (n_entries, m) and (L, n_entries, n_entries):
        ``g_k = T_u u_k - sum_{d=1..L} T_d g_{k-d}`` with ``t_delay[d - 1] = T_d``
        (``T_L = 0``).
    """

    def __init__(
        self, vlm: UnsteadyVLM, input_angles: np.ndarray, output_weights: np.ndarray
    ) -> None:
        lat = vlm.lattice
        te = lat.trailing_edge
        nw, ns = vlm.n_wake, lat.n_spanwise
        c0, c1, c2 = vlm.ddt
        self.n_inputs = input_angles.shape[1]
        self.n_outputs = output_weights.shape[1]
        self.n_spanwise = ns
        r = self.n_outputs
        m_u = vlm.solve_bound(input_angles)  # (n, m)
        m_w = vlm.solve_bound(np.concatenate(list(vlm.wake_influence), axis=1))  # (n, nw*ns)
        m_w = m_w.reshape(lat.n_panels, nw, ns)
        if not c2:  # the paper's backward difference, bit for bit
            self.n_entries = ns
            self.n_delays = nw + 1
            h = output_weights.T @ (vlm.kinematic_load + 2.0 * np.eye(lat.n_panels))  # (r, n)
            w2 = 2.0 * output_weights.T
            L = self.n_delays
            c_delay = np.zeros((L, r, ns))  # C_d for d = 1..L
            c_delay[:nw] -= np.einsum("rn,nds->drs", h, m_w)
            c_delay[1:] += np.einsum("rn,nds->drs", w2, m_w)
            t_delay = np.zeros((L, ns, ns))  # shed g_k = T_u u_k - sum_d T_d g_{k-d}
            t_delay[:nw] = m_w[te].transpose(1, 0, 2)
            self.d_u = h @ m_u  # (r, m)
            self.c_u = -w2 @ m_u  # (r, m)
            self.t_u = m_u[te]  # (ns, m)
        else:
            # 3-point dGamma/dt: y_k also takes gamma_{k-2}; its input part
            # 2 c2 W^T M_u u_{k-2} rides along in the delay line as r extra entries
            # q_k = W^T M_u u_k per block (coefficient 2 c2 at delay 2)
            ne = ns + r
            self.n_entries = ne
            self.n_delays = L = nw + 2
            h0 = output_weights.T @ (vlm.kinematic_load + 2.0 * c0 * np.eye(lat.n_panels))
            h1 = 2.0 * c1 * output_weights.T
            h2 = 2.0 * c2 * output_weights.T
            c_delay = np.zeros((L, r, ne))
            c_delay[:nw, :, :ns] -= np.einsum("rn,nds->drs", h0, m_w)
            c_delay[1 : nw + 1, :, :ns] -= np.einsum("rn,nds->drs", h1, m_w)
            c_delay[2:, :, :ns] -= np.einsum("rn,nds->drs", h2, m_w)
            c_delay[1, :, ns:] = 2.0 * c2 * np.eye(r)
            t_delay = np.zeros((L, ne, ne))
            t_delay[:nw, :ns, :ns] = m_w[te].transpose(1, 0, 2)
            self.d_u = h0 @ m_u
            self.c_u = h1 @ m_u
            self.t_u = np.concatenate([m_u[te], output_weights.T @ m_u])  # (ne, m)
        self.c_delay = c_delay
        self.t_delay = t_delay
        ne = self.n_entries
        # window is oldest first: window block i holds delay L - i
        c_win = c_delay[::-1].transpose(0, 2, 1).reshape(L * ne, -1)
        t_win = t_delay[::-1].transpose(0, 2, 1).reshape(L * ne, ne)
        # one pass over the delay line per step gives both the free output and free shed
        self._ct_win = np.ascontiguousarray(np.concatenate([c_win, -t_win], axis=1))
        self._du_t = np.ascontiguousarray(self.d_u.T)
        self._cu_t = np.ascontiguousarray(self.c_u.T)
        self._tu_t = np.ascontiguousarray(self.t_u.T)

    @property
    def n_states(self) -> int:
        """Dimension of the state vector of :meth:`dense`."""
        return self.n_inputs + self.n_delays * self.n_entries

    def _inputs(self, u: np.ndarray, batch: int | None = None) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        if u.ndim == 1:
            u = np.broadcast_to(u, (batch or 1, u.size))
        if (
            u.ndim != 2
            or u.shape[1] != self.n_inputs
            or (batch is not None and u.shape[0] != batch)
        ):
            raise UQInputError(
                "u",
                f"must be (batch, {self.n_inputs}), got {u.shape}",
                "one row of inputs per sample",
            )
        return u

    def initial_state(self, batch: int, u0: np.ndarray | None = None) -> AeroState:
        """State at rest with no wake, or (with ``u0``) the steady state for the constant input u0."""
        if isinstance(batch, bool) or not isinstance(batch, int | np.integer) or batch < 1:
            raise UQInputError("batch", f"must be a positive integer, got {batch!r}", "use e.g. 1")
        L, ns = self.n_delays, self.n_entries
        buf = np.zeros((batch, 2 * L, ns))
        u_prev = np.zeros((batch, self.n_inputs))
        if u0 is not None:
            u_prev = np.array(self._inputs(u0, batch))
            a = np.eye(ns) + self.t_delay.sum(axis=0)
            g = np.linalg.solve(a, self.t_u @ u_prev.T).T  # (batch, ns)
            buf[:] = g[:, None, :]
        return AeroState(u_prev, _DelayLine(buf), L - 1, 0)

    def _free(self, state: AeroState) -> np.ndarray:
        """(batch, r + n_spanwise) wake part of the output and of the next shed values,
        computed once per state (so repeated ``output`` calls cost only the input part)."""
        free = state._cache.get("free")
        if free is None:
            free = state.window() @ self._ct_win
            free[:, : self.n_outputs] += state.u_prev @ self._cu_t
            state._cache["free"] = free
        else:
            state._check()
        return free

    def output(self, state: AeroState, u: np.ndarray) -> np.ndarray:
        """Outputs ``y_k`` (batch, r) at the state's step for inputs ``u_k`` (batch, m)."""
        u = self._inputs(u, state.batch)
        return self._free(state)[:, : self.n_outputs] + u @ self._du_t

    def advance(self, state: AeroState, u: np.ndarray) -> AeroState:
        """Commit the step with inputs ``u_k`` and return the state of step k + 1.

        Consumes ``state`` (its delay line is updated in place)."""
        u = self._inputs(u, state.batch)
        g = u @ self._tu_t + self._free(state)[:, self.n_outputs :]
        line = state._line
        L = self.n_delays
        pos = (state._pos + 1) % L
        line.buf[:, pos] = g
        line.buf[:, pos + L] = g
        line.version += 1
        return AeroState(np.array(u), line, pos, line.version)

    def dense(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of ``x_{k+1} = A x_k + B u_k``, ``y_k = C x_k + D u_k``.

        ``x = [u_{k-1}, g_{k-1}, ..., g_{k-L}]``; eigenvalues of A (with the structure
        closed around it) are the discrete-time poles for flutter analysis.
        """
        m, ns, L = self.n_inputs, self.n_entries, self.n_delays
        nx = self.n_states
        a = np.zeros((nx, nx))
        b = np.zeros((nx, m))
        b[:m] = np.eye(m)
        b[m : m + ns] = self.t_u
        a[m : m + ns, m:] = -self.t_delay.transpose(1, 0, 2).reshape(ns, L * ns)
        a[m + ns :, m : m + (L - 1) * ns] = np.eye((L - 1) * ns)
        c = np.concatenate(
            [self.c_u, self.c_delay.transpose(1, 0, 2).reshape(self.n_outputs, L * ns)], axis=1
        )
        return a, b, c, self.d_u.copy()


def load_weights(lattice: Lattice, moment_axis_x: float | None = None) -> np.ndarray:
    """Output weights (n_panels, 2) giving [CL, Cm] of the lattice from dCp.

    CL is referred to the lattice area (equal to the full-wing CL for a symmetric half
    wing); Cm is the nose-up pitching moment about ``x = moment_axis_x`` (default the
    root quarter chord) over area times reference chord, loads acting at the force points.
    """
    x_ref = 0.25 * lattice.reference_chord if moment_axis_x is None else float(moment_axis_x)
    s = lattice.area
    cl = lattice.panel_area / s
    cm = -(lattice.force_points[:, 0] - x_ref) * lattice.panel_area / (s * lattice.reference_chord)
    return np.stack([cl, cm], axis=1)


def thin_plate_spline_matrix(
    nodes: np.ndarray, points: np.ndarray, smoothing: float = 0.0
) -> np.ndarray:
    """Interpolation matrix ET (n_points, n_nodes) of the thin-plate spline (paper eq. 16).

    ``w(points) = ET @ w(nodes)`` for any nodal values; built by interpolating the identity
    with scipy's RBFInterpolator (thin-plate kernel with its linear polynomial tail, so
    affine fields are reproduced exactly).
    """
    from scipy.interpolate import RBFInterpolator

    nodes = np.asarray(nodes, dtype=float)
    points = np.asarray(points, dtype=float)
    if nodes.ndim != 2 or nodes.shape[1] != 2 or nodes.shape[0] < 3:
        raise UQInputError(
            "nodes",
            f"must be (n >= 3, 2) points, got {nodes.shape}",
            "pass (x, y) node coordinates",
        )
    if points.ndim != 2 or points.shape[1] != 2:
        raise UQInputError(
            "points", f"must be (n, 2) points, got {points.shape}", "pass (x, y) coordinates"
        )
    rbf = RBFInterpolator(
        nodes, np.eye(nodes.shape[0]), kernel="thin_plate_spline", smoothing=smoothing
    )
    return rbf(points)
