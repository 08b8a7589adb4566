"""Structural model of the cantilevered delta-wing plate: modes and condensed von Karman cubic.

``plate_model(...)`` returns a :class:`PlateModel` at a reference thickness and modulus (the
contract is ``docs/dev/deltawing-interfaces.md``). The expensive part (finite-element modes
and coefficients) is nondimensional and depends only on the clamp fractions, the Poisson
ratio, the mode counts and the mesh; it is computed once and cached in memory and on disk
(:mod:`uq_deltawing.cache`), so changing root chord, density, h or E never recomputes it.

Per sample (h, E) the modal equations follow from the reference ones by the single factor
``s = (h / h_ref) sqrt(E / E_ref)`` (eqs. 20-22 of Attar & Dowell 2006; derivation in
``docs/structure.md``)::

    qb''_o + 2 zeta omega_o s qb'_o + (omega_o s)^2 qb_o
        + s^2 sum_rst cubic[o,r,s,t] qb_r qb_s qb_t = f_o,
    f_o = integral(dp phi_o dA) / (rho h^2 c^2).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from skfem import MeshTri

from uq_deltawing import cache
from uq_deltawing.geometry import (
    DENSITY,
    POISSON,
    THICKNESS,
    YOUNGS_MODULUS,
    DeltaWingGeometry,
    delta_wing_mesh_arrays,
)
from uq_deltawing.plate_fe import (
    PlateFE,
    bending_fields,
    bending_modes,
    evaluate_bending,
    membrane_fields,
    membrane_matrices,
    membrane_modes,
    membrane_strain_operator,
    plate_fe,
)
from uq_deltawing.vonkarman import (
    VonKarmanCoefficients,
    coefficients,
    condensed_cubic,
    direct_condensed_cubic,
)
from uqcore.errors import UQInputError

#: Default mesh: root-chord divisions of the structured triangular mesh (n^2 Argyris
#: triangles). Chosen from the convergence study in docs/validation-structure.md.
DEFAULT_MESH = 16
#: Bump when the numerics change, so stale cache entries are not reused.
CACHE_VERSION = 2
#: Refinement passes around the interior clamp ends (see wing_mesh).
CLAMP_REFINEMENTS = 4


def wing_mesh(
    clamp_start: float, clamp_end: float, mesh: int, refinements: int = CLAMP_REFINEMENTS
) -> MeshTri:
    """Nondimensional half-wing mesh, refined around the interior ends of the clamp.

    Where the clamped root meets the free root the solution is singular (a clamped-free
    transition on a straight edge), which slows uniform-mesh convergence to first order;
    ``refinements`` conforming (red-green-blue) refinement passes around those points, each
    halving the local size, restore fast convergence (docs/validation-structure.md).
    """
    p, t = delta_wing_mesh_arrays(clamp_start, clamp_end, mesh)
    m = MeshTri(p, t)
    ends = np.array([x for x in (clamp_start, clamp_end) if 0.0 < x < 1.0])
    for k in range(refinements if ends.size else 0):
        centroid = m.p[:, m.t].mean(axis=1)
        dist = np.hypot(centroid[0][:, None] - ends[None, :], centroid[1][:, None])
        m = m.refined(np.nonzero((dist < 2.5 / (mesh * 2**k)).any(axis=1))[0])
    return m


@lru_cache(maxsize=8)
def wing_fe(
    clamp_start: float,
    clamp_end: float,
    poisson: float,
    mesh: int,
    refinements: int = CLAMP_REFINEMENTS,
) -> PlateFE:
    """Finite-element discretization of the nondimensional half wing (root chord 1).

    Memoized (a few entries): every :class:`PlateModel` of one process that evaluates
    mode shapes shares the basis instead of rebuilding it.
    """
    m = wing_mesh(clamp_start, clamp_end, mesh, refinements)
    tol = 1e-12
    mid = 0.5 * (m.p[:, m.facets[0]] + m.p[:, m.facets[1]])
    on_root = (np.abs(m.p[1, m.facets[0]]) < tol) & (np.abs(m.p[1, m.facets[1]]) < tol)
    inside = (mid[0] > clamp_start - tol) & (mid[0] < clamp_end + tol)
    clamped = np.nonzero(on_root & inside)[0]
    return plate_fe(m, clamped, poisson)


def _split_inplane(
    fe: PlateFE, vec: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Gradients of the x- and y-components of the in-plane modes, each (2, M, P).

    As in the paper (eqs. 3-4), u and v are expanded separately: alpha_m is the
    x-component of in-plane mode m and beta_n the y-component of mode n.
    """
    g = membrane_fields(fe, vec)  # (4, M, nel, nqp): u_x, u_y, v_x, v_y
    g = g.reshape(4, g.shape[1], -1)
    return g[0:2], g[2:4]


def _phi_grad(fe: PlateFE, vec: NDArray[np.float64]) -> NDArray[np.float64]:
    f = bending_fields(fe, vec)
    return f[1:3].reshape(2, f.shape[1], -1)


def compute_nondimensional(
    clamp_start: float,
    clamp_end: float,
    poisson: float,
    n_out_of_plane: int,
    n_in_plane: int,
    mesh: int,
    inplane: str = "modes",
) -> dict[str, NDArray[np.float64]]:
    """Modes, von Karman coefficients and condensed cubic of the nondimensional wing.

    Returns plain arrays (the cached payload): ``lam`` (bending eigenvalues
    ``omega^2 rho h c^4 / D``), ``dofs`` (Argyris DOFs of the modes, normalized to unit
    integral of phi^2 over the unit-chord wing), ``lam_inplane``, the arrays of
    :class:`~uq_deltawing.vonkarman.VonKarmanCoefficients` and ``cubic`` (units of
    ``D / (rho h c^4)``). ``inplane="modes"`` condenses on the ``n_in_plane`` in-plane
    modes (the paper's model); ``"full"`` solves the in-plane field in the whole membrane FE
    space (the converged limit; see docs/validation-structure.md).
    """
    fe = wing_fe(clamp_start, clamp_end, poisson, mesh)
    lam, dofs = bending_modes(fe, n_out_of_plane)
    lam_in, vin = membrane_modes(fe, n_in_plane)
    w = fe.weights.ravel()
    alpha, beta = _split_inplane(fe, vin)
    vk = coefficients(w, _phi_grad(fe, dofs), alpha, beta, poisson)
    out = {k: getattr(vk, k) for k in ("A1", "B1", "C1", "A2", "B2", "C2", "K1", "K2", "K3")}
    if inplane == "modes":
        cubic = condensed_cubic(vk)
    else:
        K, _ = membrane_matrices(fe)
        free = np.setdiff1d(np.arange(K.shape[0]), fe.membrane_fixed)
        cubic = direct_condensed_cubic(
            w, _phi_grad(fe, dofs), membrane_strain_operator(fe), K, free, poisson
        )
    out.update(lam=lam, dofs=dofs, lam_inplane=lam_in, cubic=cubic)
    return out


def direct_cubic_nondimensional(
    clamp_start: float, clamp_end: float, poisson: float, n_out_of_plane: int, mesh: int
) -> NDArray[np.float64]:
    """Condensed cubic with the in-plane field solved in the full membrane FE space.

    The converged limit of ``n_in_plane -> infinity``; used for validation only.
    """
    fe = wing_fe(clamp_start, clamp_end, poisson, mesh)
    _, dofs = bending_modes(fe, n_out_of_plane)
    K, _ = membrane_matrices(fe)
    free = np.setdiff1d(np.arange(K.shape[0]), fe.membrane_fixed)
    return direct_condensed_cubic(
        fe.weights.ravel(), _phi_grad(fe, dofs), membrane_strain_operator(fe), K, free, poisson
    )


@dataclass(frozen=True, eq=False)
class PlateModel:
    """Out-of-plane modal model of the plate at ``(thickness_ref, youngs_modulus_ref)``.

    Attributes
    ----------
    omega
        (n,) natural circular frequencies (rad/s), ascending.
    cubic
        (n, n, n, n) condensed von Karman stiffness ``K[o,r,s,t]`` (1/s^2), symmetric.
    coefficients
        The uncondensed nondimensional arrays of eqs. 6-8.
    """

    geometry: DeltaWingGeometry
    density: float
    poisson: float
    thickness_ref: float
    youngs_modulus_ref: float
    n_out_of_plane: int
    n_in_plane: int
    mesh: int
    inplane: str
    lam: NDArray[np.float64] = field(repr=False)
    dofs: NDArray[np.float64] = field(repr=False)
    cubic_nondimensional: NDArray[np.float64] = field(repr=False)
    coefficients: VonKarmanCoefficients = field(repr=False)

    # -- scales ----------------------------------------------------------------------------
    @property
    def bending_rigidity(self) -> float:
        """D = E h^3 / (12 (1 - nu^2)) at the reference (N m)."""
        return self.youngs_modulus_ref * self.thickness_ref**3 / (12.0 * (1.0 - self.poisson**2))

    @property
    def frequency_scale(self) -> float:
        """Omega = sqrt(D / (rho h c^4)) (rad/s): omega_p = Omega sqrt(lam_p)."""
        c = self.geometry.root_chord
        return float(np.sqrt(self.bending_rigidity / (self.density * self.thickness_ref * c**4)))

    @property
    def omega(self) -> NDArray[np.float64]:
        """Natural circular frequencies (rad/s) at the reference h and E."""
        return self.frequency_scale * np.sqrt(self.lam)

    @property
    def frequencies_hz(self) -> NDArray[np.float64]:
        """Natural frequencies (Hz) at the reference h and E."""
        return self.omega / (2.0 * np.pi)

    @property
    def cubic(self) -> NDArray[np.float64]:
        """Condensed cubic stiffness K[o,r,s,t] (1/s^2) in ``qb = w/h`` coordinates."""
        return self.frequency_scale**2 * self.cubic_nondimensional

    def scale(self, thickness: ArrayLike, youngs_modulus: ArrayLike) -> NDArray[np.float64]:
        """Per-sample factor ``s = (h / h_ref) sqrt(E / E_ref)`` (eqs. 20-22), vectorized."""
        h = np.asarray(thickness, dtype=float)
        E = np.asarray(youngs_modulus, dtype=float)
        for name, v in (("thickness", h), ("youngs_modulus", E)):
            if np.any(~np.isfinite(v) | (v <= 0)):
                raise UQInputError(name, "must be positive and finite", "check the sampled inputs")
        return (h / self.thickness_ref) * np.sqrt(E / self.youngs_modulus_ref)

    # -- mode shapes -----------------------------------------------------------------------
    @cached_property
    def _fe(self) -> PlateFE:
        g = self.geometry
        return wing_fe(g.clamp_start, g.clamp_end, self.poisson, self.mesh)

    def _evaluate(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        c = self.geometry.root_chord
        xb = np.ravel(np.asarray(x, dtype=float)) / c
        yb = np.ravel(np.asarray(y, dtype=float)) / c
        if xb.shape != yb.shape:
            raise UQInputError("points", "x and y have different lengths", "pass matching arrays")
        tol = 1e-9
        if np.any((yb < -tol) | (yb > xb + tol) | (xb > 1 + tol)):
            raise UQInputError(
                "points",
                "some points lie outside the half-wing planform 0 <= y <= x <= c",
                "evaluate modes on the wing only",
            )
        # nudge boundary points a hair inside so the element search always succeeds
        eps = 1e-12
        xb = np.clip(xb, eps, 1.0 - eps)
        yb = np.clip(yb, eps, xb - eps)
        return evaluate_bending(self._fe, self.dofs, xb, yb)

    def shapes(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Mode shapes phi_p at points (m), (npts, n); ``int phi_p phi_q dA = c^2 delta_pq``."""
        return self._evaluate(x, y)[0]

    def slopes(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(dphi/dx, dphi/dy)`` at points (m), each (npts, n), in 1/m."""
        _, gx, gy = self._evaluate(x, y)
        c = self.geometry.root_chord
        return gx / c, gy / c


def _check(name: str, ok: bool, problem: str, fix: str) -> None:
    if not ok:
        raise UQInputError(name, problem, fix)


def plate_model(
    geometry: DeltaWingGeometry | None = None,
    density: float = DENSITY,
    poisson: float = POISSON,
    n_out_of_plane: int = 3,
    n_in_plane: int = 10,
    thickness_ref: float = THICKNESS,
    youngs_modulus_ref: float = YOUNGS_MODULUS,
    mesh: int = DEFAULT_MESH,
    inplane: str = "modes",
) -> PlateModel:
    """Structural modal model of the cantilevered half delta wing (cached).

    Parameters
    ----------
    geometry
        Planform and clamp; default :class:`DeltaWingGeometry()`.
    density, poisson
        Plate material density (kg/m^3) and Poisson ratio.
    n_out_of_plane, n_in_plane
        Numbers of bending modes kept and of in-plane modes used for the condensation.
    thickness_ref, youngs_modulus_ref
        Reference h (m) and E (Pa) at which ``omega`` and ``cubic`` are given.
    mesh
        Root-chord divisions of the finite-element mesh.
    inplane
        ``"modes"`` (default, as Attar & Dowell 2006): condense the in-plane coordinates of
        ``n_in_plane`` in-plane modes; ``"full"``: condense in the complete membrane FE
        space, the ``n_in_plane -> infinity`` limit. For this cantilever the two differ by
        orders of magnitude (docs/validation-structure.md).
    """
    geometry = geometry or DeltaWingGeometry()
    _check(
        "inplane",
        inplane in ("modes", "full"),
        f"unknown value {inplane!r}",
        'use "modes" or "full"',
    )
    _check(
        "density",
        np.isfinite(density) and density > 0,
        f"must be positive, got {density}",
        "PMMA is about 1190 kg/m^3",
    )
    _check(
        "poisson",
        -1.0 < poisson < 0.5,
        f"must lie in (-1, 0.5), got {poisson}",
        "PMMA is about 0.35",
    )
    _check(
        "thickness",
        thickness_ref > 0,
        f"must be positive, got {thickness_ref}",
        "use metres, e.g. 0.0016",
    )
    _check(
        "youngs_modulus",
        youngs_modulus_ref > 0,
        f"must be positive, got {youngs_modulus_ref}",
        "use Pa, e.g. 3.3e9",
    )
    _check(
        "n_out_of_plane",
        int(n_out_of_plane) == n_out_of_plane and 1 <= n_out_of_plane <= 40,
        f"got {n_out_of_plane}",
        "use an integer from 1 to 40",
    )
    _check(
        "n_in_plane",
        int(n_in_plane) == n_in_plane and 1 <= n_in_plane <= 200,
        f"got {n_in_plane}",
        "use an integer from 1 to 200",
    )
    _check(
        "mesh",
        int(mesh) == mesh and 2 <= mesh <= 64,
        f"got {mesh}",
        "use an integer number of root divisions from 2 to 64",
    )
    key = {
        "kind": "deltawing-plate",
        "version": CACHE_VERSION,
        "clamp_start": float(geometry.clamp_start),
        "clamp_end": float(geometry.clamp_end),
        "poisson": float(poisson),
        "n_out_of_plane": int(n_out_of_plane),
        "n_in_plane": int(n_in_plane),
        "mesh": int(mesh),
        "refinements": CLAMP_REFINEMENTS,
        "inplane": inplane,
    }
    data = cache.cached(
        key,
        lambda: compute_nondimensional(
            geometry.clamp_start,
            geometry.clamp_end,
            poisson,
            int(n_out_of_plane),
            int(n_in_plane),
            int(mesh),
            inplane,
        ),
    )
    vk = VonKarmanCoefficients(
        *(data[k] for k in ("A1", "B1", "C1", "A2", "B2", "C2", "K1", "K2", "K3"))
    )
    return PlateModel(
        geometry=geometry,
        density=float(density),
        poisson=float(poisson),
        thickness_ref=float(thickness_ref),
        youngs_modulus_ref=float(youngs_modulus_ref),
        n_out_of_plane=int(n_out_of_plane),
        n_in_plane=int(n_in_plane),
        mesh=int(mesh),
        inplane=inplane,
        lam=data["lam"],
        dofs=data["dofs"],
        cubic_nondimensional=data["cubic"],
        coefficients=vk,
    )
