"""Finite elements of a thin flat plate: Kirchhoff bending (Argyris) and membrane (P2).

Everything here is nondimensional: lengths in units of a reference length L (the root
chord), bending rigidity D = 1 and mass per area rho*h = 1, so a bending eigenvalue is the
frequency parameter squared, ``lambda = omega^2 rho h L^4 / D``. The membrane stiffness is
that of the strain energy density ``Q(e) = e_x^2 + e_y^2 + 2 nu e_x e_y + (1 - nu)/2 g^2``
(engineering shear ``g``), i.e. the membrane energy divided by ``E h / (2 (1 - nu^2))``.

Bending uses the C1 Argyris triangle (quintic, exact slopes and curvatures everywhere, which
the von Karman gradients and the aerodynamic ``dw/dx`` need); the membrane uses vector
quadratic Lagrange triangles on the same mesh and quadrature, so the fields of both meet at
the same quadrature points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from skfem import (
    Basis,
    BilinearForm,
    ElementTriArgyris,
    ElementTriP2,
    ElementVector,
    MeshTri,
    asm,
)
from skfem.helpers import dd, ddot, dot, sym_grad, trace

#: Quadrature order shared by the bending and membrane bases (exact for the Argyris mass
#: matrix, degree 10; the quartic von Karman integrands are integrated to < 1e-6 relative).
INTORDER = 10

#: Argyris nodal DOFs fixed on a clamped edge along x (w, w_x, w_xx, w_y, w_xy), along y.
_CLAMP_X = ["u", "u_x", "u_xx", "u_y", "u_xy", "u_n"]
_CLAMP_Y = ["u", "u_y", "u_yy", "u_x", "u_xy", "u_n"]


@dataclass(frozen=True)
class PlateFE:
    """The two discretizations of one plate, with the clamped degrees of freedom.

    Attributes
    ----------
    bending, membrane
        scikit-fem bases (Argyris scalar, P2 vector) on the same mesh and quadrature.
    bending_fixed, membrane_fixed
        Indices of the constrained DOFs (clamped edges).
    nu
        Poisson ratio.
    """

    bending: Basis
    membrane: Basis
    bending_fixed: NDArray[np.int64]
    membrane_fixed: NDArray[np.int64]
    nu: float

    @property
    def weights(self) -> NDArray[np.float64]:
        """Quadrature weights times Jacobians, (nelem, nqp): ``sum(w * f) = integral f``."""
        return self.bending.dx


def _edge_dofs(basis: Basis, facets: NDArray[np.int64]) -> NDArray[np.int64]:
    """Argyris DOFs that vanish on the clamped facets (axis-parallel edges only)."""
    mesh = basis.mesh
    p = mesh.p[:, mesh.facets[:, facets]]  # (2, 2, nf)
    d = np.abs(p[:, 1] - p[:, 0])
    along_x = d[1] <= 1e-12 * (d[0] + d[1])
    along_y = d[0] <= 1e-12 * (d[0] + d[1])
    if not np.all(along_x | along_y):
        raise ValueError("clamped edges must be parallel to the x or y axis")
    out = [np.zeros(0, dtype=np.int64)]
    if np.any(along_x):
        out.append(basis.get_dofs(facets=facets[along_x]).all(_CLAMP_X))
    if np.any(along_y):
        out.append(basis.get_dofs(facets=facets[along_y]).all(_CLAMP_Y))
    return np.unique(np.concatenate(out)).astype(np.int64)


def plate_fe(mesh: MeshTri, clamped_facets: NDArray[np.int64], nu: float) -> PlateFE:
    """Build the bending and membrane bases of a plate clamped on ``clamped_facets``.

    Clamped means w = dw/dn = 0 (bending) and u = v = 0 (membrane) on those edges.
    """
    facets = np.asarray(clamped_facets, dtype=np.int64)
    bend = Basis(mesh, ElementTriArgyris(), intorder=INTORDER)
    memb = Basis(mesh, ElementVector(ElementTriP2()), intorder=INTORDER)
    fixed_b = _edge_dofs(bend, facets)
    fixed_m = memb.get_dofs(facets=facets).all() if facets.size else np.zeros(0, np.int64)
    return PlateFE(bend, memb, fixed_b, np.asarray(fixed_m, dtype=np.int64), float(nu))


def bending_matrices(fe: PlateFE) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Kirchhoff bending stiffness (D = 1) and mass (rho h = 1) matrices."""
    nu = fe.nu

    @BilinearForm
    def stiff(u, v, _):
        return (1.0 - nu) * ddot(dd(u), dd(v)) + nu * trace(dd(u)) * trace(dd(v))

    @BilinearForm
    def mass(u, v, _):
        return u * v

    return asm(stiff, fe.bending).tocsr(), asm(mass, fe.bending).tocsr()


def membrane_matrices(fe: PlateFE) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Membrane stiffness K with ``u^T K u = integral Q(e(u)) dA``, and the mass matrix.

    ``Q(e) = (1 - nu) e:e + nu tr(e)^2`` for the symmetric strain tensor e, which equals
    ``e_x^2 + e_y^2 + 2 nu e_x e_y + (1 - nu)/2 g^2`` with ``g = 2 e_xy``.
    """
    nu = fe.nu

    @BilinearForm
    def stiff(u, v, _):
        eu, ev = sym_grad(u), sym_grad(v)
        return (1.0 - nu) * ddot(eu, ev) + nu * trace(eu) * trace(ev)

    @BilinearForm
    def mass(u, v, _):
        return dot(u, v)

    return asm(stiff, fe.membrane).tocsr(), asm(mass, fe.membrane).tocsr()


def _generalized_modes(
    K: sp.csr_matrix, M: sp.csr_matrix, fixed: NDArray[np.int64], n: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lowest ``n`` eigenpairs of ``K x = lam M x`` with ``x[fixed] = 0``, ``x^T M x = 1``."""
    N = K.shape[0]
    free = np.setdiff1d(np.arange(N), fixed)
    Kf, Mf = K[free][:, free], M[free][:, free]
    if len(free) <= 1200 or n >= len(free) // 3:
        lam, vec = scipy.linalg.eigh(Kf.toarray(), Mf.toarray(), subset_by_index=[0, n - 1])
    else:
        # A fixed start vector: ARPACK's default is random, which moved the modes (and
        # every result) by ~1e-14 from one fresh cache to the next.
        v0 = np.random.default_rng(0).uniform(-1.0, 1.0, len(free))
        lam, vec = spla.eigsh(Kf.tocsc(), k=n, M=Mf.tocsc(), sigma=0.0, which="LM", v0=v0)
        order = np.argsort(lam)
        lam, vec = lam[order], vec[:, order]
    vec = vec / np.sqrt(np.einsum("ij,ij->j", vec, Mf @ vec))
    full = np.zeros((N, n))
    full[free] = vec
    return lam, full


def bending_modes(fe: PlateFE, n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lowest ``n`` bending eigenvalues ``omega^2 rho h L^4 / D`` and mass-normalized DOFs."""
    K, M = bending_matrices(fe)
    lam, vec = _generalized_modes(K, M, fe.bending_fixed, n)
    return lam, _fix_sign(fe.bending, vec)


def membrane_modes(fe: PlateFE, n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lowest ``n`` in-plane modes (eigenvalues in units of ``E/((1-nu^2) rho L^2)``)."""
    K, M = membrane_matrices(fe)
    return _generalized_modes(K, M, fe.membrane_fixed, n)


def _fix_sign(basis: Basis, vec: NDArray[np.float64]) -> NDArray[np.float64]:
    """Make each mode's largest |w| at a mesh node positive (a reproducible sign)."""
    w = vec[basis.nodal_dofs[0]]  # nodal values
    k = np.argmax(np.abs(w), axis=0)
    return vec * np.sign(w[k, np.arange(vec.shape[1])] + 0.0)[None, :]


def bending_fields(fe: PlateFE, vec: NDArray[np.float64]) -> NDArray[np.float64]:
    """Values and gradients of bending fields at the quadrature points, (3, n, nelem, nqp)."""
    out = []
    for j in range(vec.shape[1]):
        f = fe.bending.interpolate(vec[:, j])
        out.append(np.stack([np.asarray(f), f.grad[0], f.grad[1]]))
    return np.stack(out, axis=1)


def membrane_fields(fe: PlateFE, vec: NDArray[np.float64]) -> NDArray[np.float64]:
    """Displacement gradients of membrane fields at the quadrature points.

    Returns (4, n, nelem, nqp): ``u_x, u_y, v_x, v_y``.
    """
    out = []
    for j in range(vec.shape[1]):
        g = fe.membrane.interpolate(vec[:, j]).grad  # (2 comp, 2 deriv, nelem, nqp)
        out.append(np.stack([g[0, 0], g[0, 1], g[1, 0], g[1, 1]]))
    return np.stack(out, axis=1)


def membrane_strain_operator(fe: PlateFE) -> sp.csr_matrix:
    """Sparse map from membrane DOFs to ``(e_x, e_y, g_xy)`` at all quadrature points.

    Rows are ordered ``[component, element, point]`` (3 * nelem * nqp rows).
    """
    b = fe.membrane
    nel, nqp = b.dx.shape
    rows, cols, vals = [], [], []
    P = nel * nqp
    pts = np.arange(P).reshape(nel, nqp)
    for i in range(b.Nbfun):
        g = b.basis[i][0].grad  # (2, 2, nel, nqp)
        comps = (g[0, 0], g[1, 1], g[0, 1] + g[1, 0])
        dofs = np.broadcast_to(b.element_dofs[i][:, None], (nel, nqp))
        for c, val in enumerate(comps):
            rows.append((c * P + pts).ravel())
            cols.append(dofs.ravel())
            vals.append(val.ravel())
    return sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(3 * P, b.N)
    ).tocsr()


def evaluate_bending(
    fe: PlateFE, vec: NDArray[np.float64], x: NDArray[np.float64], y: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Values and x-, y-derivatives of bending fields at arbitrary points (mesh units).

    Points outside the mesh raise ``ValueError``. Returns three (npts, n) arrays.
    """
    b = fe.bending
    pts = np.vstack([np.ravel(x), np.ravel(y)]).astype(float)
    cells = b.mesh.element_finder(mapping=b.mapping)(*pts)
    X = b.mapping.invF(pts[:, :, None], tind=cells)
    val = np.zeros((pts.shape[1], vec.shape[1]))
    gx = np.zeros_like(val)
    gy = np.zeros_like(val)
    for k in range(b.Nbfun):
        f = b.elem.gbasis(b.mapping, X, k, tind=cells)[0]
        coef = vec[b.element_dofs[k, cells]]  # (npts, n)
        val += np.asarray(f)[:, 0, None] * coef
        gx += f.grad[0][:, 0, None] * coef
        gy += f.grad[1][:, 0, None] * coef
    return val, gx, gy
