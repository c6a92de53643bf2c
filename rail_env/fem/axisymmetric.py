"""Free vibration of a rotationally symmetric elastic body by circumferential harmonics
(paper eq. 5–11): the half cross-section in the (r, y) plane is meshed with quadratic triangles,
the displacement is expanded as

    R = R_k(r, y) cos kφ,   T = T_k(r, y) sin kφ,   V = V_k(r, y) cos kφ          (eq. 7, 9)

and for each k the 2-D stiffness and mass matrices K_k, M_k give the generalised eigenproblem
K_k u = ω² M_k u, solved by ``scipy.sparse.linalg.eigsh`` in shift-invert mode. Each eigenvector
of k ≠ 0 is a double mode (eq. 9–10); k = 0 splits into torsion (T only) and axial/radial (R, V).

Strains in cylindrical coordinates (r, φ, y), Voigt order (ε_rr, ε_φφ, ε_yy, γ_ry, γ_rφ, γ_φy):

    ε_rr = ∂R/∂r,  ε_φφ = (R + ∂T/∂φ)/r,  ε_yy = ∂V/∂y,  γ_ry = ∂R/∂y + ∂V/∂r,
    γ_rφ = ∂T/∂r − T/r + (1/r) ∂R/∂φ,  γ_φy = ∂T/∂y + (1/r) ∂V/∂φ.

With the harmonic ansatz the strain of node amplitudes is B = B₀ + k B₁, so K_k = c_k (K₀₀ +
k K₀₁ + k² K₁₁) with c_0 = 2π, c_k = π: three sparse matrices are assembled once for all k.

Regularity on the axis r = 0 (the displacement must be single-valued there): k = 0: R = T = 0;
k = 1: V = 0 and T = −R (the axis point translates laterally); k ≥ 2: R = T = V = 0. These make
every 1/r term bounded; they are imposed through a reduction u = P u_red.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh

from rail_env._validation import finite_array, in_range, positive
from rail_env.fem.elements import gauss_triangle, shape_tables
from rail_env.fem.mesh import Mesh, mesh_polygon
from rail_env import _cache
from rail_env.fem.modal import ModalBasis

#: dof index of the components within a node (paper order of eq. 7)
T, V, R = 0, 1, 2
#: modes below this fraction of the frequency limit squared count as rigid-body modes
_RIGID_TOL = 1e-6
#: the expected rigid-body modes per harmonic (k = 0: axial shift, spin; k = 1: shift, tilt)
_RIGID_COUNT = {0: 2, 1: 2}
_MAX_AUTO_K = 24


def elasticity_matrix(E: float, nu: float) -> np.ndarray:
    """(6, 6) isotropic elasticity in the Voigt order (rr, φφ, yy, ry, rφ, φy) [Pa]."""
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[[0, 1, 2], [0, 1, 2]] += 2 * mu
    D[[3, 4, 5], [3, 4, 5]] = mu
    return D


def _element_geometry(mesh: Mesh, order: int = 5):
    """Gauss-point data of all elements: N (g, 6), dN/d(r, y) (e, g, 6, 2), r (e, g), weight (e, g)
    = w_g |J| r (the r of the volume element r dr dφ dy)."""
    pts, w = gauss_triangle(order)
    N, dN = shape_tables(pts)
    X = mesh.nodes[mesh.elements]  # (e, 6, 2)
    J = np.einsum("gai,eaj->egij", dN, X)  # J_ij = ∂x_j/∂ξ_i
    det = J[..., 0, 0] * J[..., 1, 1] - J[..., 0, 1] * J[..., 1, 0]
    inv = np.empty_like(J)
    inv[..., 0, 0], inv[..., 1, 1] = J[..., 1, 1] / det, J[..., 0, 0] / det
    inv[..., 0, 1], inv[..., 1, 0] = -J[..., 0, 1] / det, -J[..., 1, 0] / det
    dNx = np.einsum("egji,gai->egaj", inv, dN)  # ∂N/∂x = J⁻¹ ∂N/∂ξ
    r = np.einsum("ga,ea->eg", N, X[..., 0])
    weight = w[None, :] * det * r
    return N, dNx, r, weight


def _strain_operators(N, dNx, r):
    """B₀, B₁ (e, g, 6, 18) with the strain of harmonic k = (B₀ + k B₁) · node amplitudes."""
    e, g = r.shape
    B0 = np.zeros((e, g, 6, 18))
    B1 = np.zeros((e, g, 6, 18))
    Nr = N[None, :, :] / r[..., None]  # N / r  (e, g, 6)
    dr, dy = dNx[..., 0], dNx[..., 1]
    iT, iV, iR = np.arange(6) * 3 + T, np.arange(6) * 3 + V, np.arange(6) * 3 + R
    B0[:, :, 0, iR] = dr  # ε_rr
    B0[:, :, 1, iR] = Nr  # ε_φφ = (R + k T)/r
    B1[:, :, 1, iT] = Nr
    B0[:, :, 2, iV] = dy  # ε_yy
    B0[:, :, 3, iR] = dy  # γ_ry
    B0[:, :, 3, iV] = dr
    B0[:, :, 4, iT] = dr - Nr  # γ_rφ = ∂T/∂r − T/r − k R/r
    B1[:, :, 4, iR] = -Nr
    B0[:, :, 5, iT] = dy  # γ_φy = ∂T/∂y − k V/r
    B1[:, :, 5, iV] = -Nr
    return B0, B1


def _assemble(mesh: Mesh, blocks: np.ndarray) -> sp.csr_matrix:
    """Sum element blocks (e, 18, 18) into a sparse (3 n_nodes)² matrix."""
    dofs = (mesh.elements[:, :, None] * 3 + np.arange(3)).reshape(-1, 18)
    rows = np.repeat(dofs, 18, axis=1).ravel()
    cols = np.tile(dofs, (1, 18)).ravel()
    n = 3 * mesh.n_nodes
    return sp.coo_matrix((blocks.ravel(), (rows, cols)), shape=(n, n)).tocsr()


def harmonic_matrices(mesh: Mesh, E: float, nu: float, rho: float):
    """Sparse (K₀₀, K₀₁, K₁₁, M) without the circumferential factor c_k; K_k = c_k (K₀₀ + k K₀₁ +
    k² K₁₁), M_k = c_k M. Units: N/m (per unit c_k) and kg."""
    N, dNx, r, wt = _element_geometry(mesh)
    B0, B1 = _strain_operators(N, dNx, r)
    D = elasticity_matrix(E, nu)
    DB0 = np.einsum("ij,egjk->egik", D, B0)
    DB1 = np.einsum("ij,egjk->egik", D, B1)
    k00 = np.einsum("eg,egia,egib->eab", wt, B0, DB0)
    k01 = np.einsum("eg,egia,egib->eab", wt, B0, DB1)
    k01 = k01 + k01.transpose(0, 2, 1)
    k11 = np.einsum("eg,egia,egib->eab", wt, B1, DB1)
    m6 = rho * np.einsum("eg,ga,gb->eab", wt, N, N)
    m = np.zeros((len(m6), 18, 18))
    for c in range(3):
        m[:, c::3, c::3] = m6
    return tuple(_assemble(mesh, b) for b in (k00, k01, k11, m))


def scalar_mass_matrix(mesh: Mesh, rho: float) -> sp.csr_matrix:
    """(n_nodes, n_nodes) sparse ∫ ρ N_a N_b r dr dy [kg/rad] (one displacement component)."""
    N, _, _, wt = _element_geometry(mesh)
    m6 = rho * np.einsum("eg,ga,gb->eab", wt, N, N)
    e = mesh.elements
    rows = np.repeat(e, 6, axis=1).ravel()
    cols = np.tile(e, (1, 6)).ravel()
    return sp.coo_matrix((m6.ravel(), (rows, cols)), shape=(mesh.n_nodes,) * 2).tocsr()


def circumferential_integrals(basis: ModalBasis) -> np.ndarray:
    """(3, 3, n, n) ∫₀^{2π} f^c_a(φ) f^d_b(φ) dφ of the circumferential factors of the components
    c, d ∈ (T, V, R) of modes a, b (uniform rule, exact for these trigonometric products)."""
    kmax = int(basis.harmonics.max()) if basis.n_modes else 0
    phi = np.linspace(0.0, 2 * np.pi, 4 * kmax + 8, endpoint=False)
    fac = np.array([basis.circumferential(j, phi) for j in range(basis.n_modes)]).reshape(basis.n_modes, len(phi), 3)
    return np.einsum("apc,bpd->cdab", fac, fac) * (2 * np.pi / len(phi))


def modal_mass_matrix(basis: ModalBasis) -> np.ndarray:
    """(n, n) ∫ ρ w_a·w_b dV [-] over the 3-D body plus the axis masses (identity for a correct,
    mass-normalised basis)."""
    mesh = Mesh(nodes=basis.nodes, elements=basis.elements)
    M2 = scalar_mass_matrix(mesh, basis.rho)
    C = circumferential_integrals(basis)
    out = np.zeros((basis.n_modes, basis.n_modes))
    for c in range(3):
        u = basis.shapes[:, :, c]
        out += C[c, c] * (u @ (M2 @ u.T))
    for node, m in zip(basis.axis_mass_nodes, basis.axis_masses[:, 1]):
        w = basis.cartesian(int(node), 0.0)  # (3, n)
        out += m * (w.T @ w)
    return out


# --- spinning body: centrifugal prestress, geometric stiffness, spin softening, Coriolis ----------
def _gradient_operators(N, dNx, r):
    """H₀, H₁ (e, g, 9, 18): the displacement gradient of harmonic k in the local cylindrical basis,
    rows 3i + j = ∂u_i/∂x_j with i, j ∈ (r, φ, y), equal to (H₀ + k H₁) · node amplitudes:

        H_rr = ∂R/∂r,  H_rφ = −(T + kR)/r,  H_ry = ∂R/∂y,
        H_φr = ∂T/∂r,  H_φφ = (R + kT)/r,   H_φy = ∂T/∂y,
        H_yr = ∂V/∂r,  H_yφ = −kV/r,        H_yy = ∂V/∂y
    (each times cos kφ or sin kφ; rows i r and i y share the factor, so ∫dφ gives c_k for all)."""
    e, g = r.shape
    H0 = np.zeros((e, g, 9, 18))
    H1 = np.zeros((e, g, 9, 18))
    Nr = N[None, :, :] / r[..., None]
    dr, dy = dNx[..., 0], dNx[..., 1]
    iT, iV, iR = np.arange(6) * 3 + T, np.arange(6) * 3 + V, np.arange(6) * 3 + R
    H0[:, :, 0, iR], H0[:, :, 1, iT], H1[:, :, 1, iR], H0[:, :, 2, iR] = dr, -Nr, -Nr, dy
    H0[:, :, 3, iT], H0[:, :, 4, iR], H1[:, :, 4, iT], H0[:, :, 5, iT] = dr, Nr, Nr, dy
    H0[:, :, 6, iV], H1[:, :, 7, iV], H0[:, :, 8, iV] = dr, -Nr, dy
    return H0, H1


def centrifugal_prestress(mesh: Mesh, E: float, nu: float, rho: float):
    """Static k = 0 solution under the centrifugal body force ρ Ω² r e_r per unit Ω²: node
    amplitudes (n_nodes, 3) [m s²] and the stress at the Gauss points (e, g, 6) [Pa s²] in the
    Voigt order of :func:`elasticity_matrix`. The axial rigid shift is fixed at one node."""
    K00 = harmonic_matrices(mesh, E, nu, rho)[0]
    N, dNx, r, wt = _element_geometry(mesh)
    ck = 2 * np.pi
    fR = ck * rho * np.einsum("eg,eg,ga->ea", wt, r, N)  # ∫ ρ r N_a dV on the R dof
    f = np.zeros(3 * mesh.n_nodes)
    np.add.at(f, 3 * mesh.elements.ravel() + R, fR.ravel())
    P = _reduction(mesh, 0, "rv")
    # remove the axial rigid shift: drop the V column of one node
    anchor = 3 * int(np.argmin(np.abs(mesh.nodes[:, 1] - np.median(mesh.nodes[:, 1])))) + V
    cols = np.flatnonzero(np.asarray(P[anchor].todense()).ravel() == 0)
    P = P[:, cols]
    from scipy.sparse.linalg import spsolve

    u = P @ spsolve((P.T @ (ck * K00) @ P).tocsc(), P.T @ f)
    B0, _ = _strain_operators(N, dNx, r)
    ue = u.reshape(-1, 3)[mesh.elements].reshape(len(mesh.elements), 18)
    sigma = np.einsum("ij,egjk,ek->egi", elasticity_matrix(E, nu), B0, ue)
    return u.reshape(-1, 3), sigma


def geometric_stiffness(mesh: Mesh, sigma: np.ndarray, k: int) -> sp.csr_matrix:
    """(3 n_nodes)² geometric stiffness c_k ∫ σ : (∇u)ᵀ ∇u of harmonic ``k`` for the
    axisymmetric prestress ``sigma`` (e, g, 6) (Voigt order of :func:`elasticity_matrix`) [N/m
    per unit of the prestress scale]."""
    N, dNx, r, wt = _element_geometry(mesh)
    H0, H1 = _gradient_operators(N, dNx, r)
    sig3 = np.zeros(sigma.shape[:2] + (3, 3))  # (r, φ, y) tensor from Voigt (rr, φφ, yy, ry, rφ, φy)
    sig3[..., 0, 0], sig3[..., 1, 1], sig3[..., 2, 2] = sigma[..., 0], sigma[..., 1], sigma[..., 2]
    sig3[..., 0, 2] = sig3[..., 2, 0] = sigma[..., 3]
    sig3[..., 0, 1] = sig3[..., 1, 0] = sigma[..., 4]
    sig3[..., 1, 2] = sig3[..., 2, 1] = sigma[..., 5]
    ck = 2 * np.pi if k == 0 else np.pi
    Hk = (H0 + k * H1).reshape(*H0.shape[:2], 3, 3, 18)  # [e, g, i, j, dof]
    blocks = ck * np.einsum("eg,egija,egjl,egilb->eab", wt, Hk, sig3, Hk, optimize=True)
    return _assemble(mesh, blocks)


def spin_matrices(basis: ModalBasis):
    """Modal matrices of a body spinning about its axis at χ̇ (all per unit χ̇ or χ̇²):

    - ``G`` (n, n): Coriolis, G_ab = 2 ∫ ρ w_a·(e_y × w_b) dV (skew);
    - ``S`` (n, n): spin softening, ∫ ρ w_a⊥·w_b⊥ dV (components normal to the axis);
    - ``Kg`` (n, n): geometric stiffness of the centrifugal prestress σ₀ (per unit Ω²),
      ∫ σ₀ : (∇w_a)ᵀ ∇w_b dV — for the rigid rotation about the axis it equals the softening
      exactly (virtual work of the centrifugal load), so spin does not change a rigid rotation;
    - ``fc`` (n,): centrifugal load ∫ ρ w_a·c⊥ dV (k = 0 only; the static stretch of the wheels).

    The axis masses (non-rotating) enter G and S as particles; they carry no prestress.
    """
    mesh = Mesh(nodes=basis.nodes, elements=basis.elements)
    n = basis.n_modes
    M2 = scalar_mass_matrix(mesh, basis.rho)
    C = circumferential_integrals(basis)
    Ta, Va, Ra = (basis.shapes[:, :, c] for c in (T, V, R))
    TR = C[T, R] * (Ta @ (M2 @ Ra.T))
    G = 2.0 * (TR - TR.T)
    S = C[T, T] * (Ta @ (M2 @ Ta.T)) + C[R, R] * (Ra @ (M2 @ Ra.T))
    e_y = np.array([0.0, 1.0, 0.0])
    for node, m in zip(basis.axis_mass_nodes, basis.axis_masses[:, 1]):
        w = basis.cartesian(int(node), 0.0).T  # (n, 3)
        G += 2.0 * m * (w @ np.cross(e_y, w).T)
        wp = w.copy()
        wp[:, 1] = 0.0
        S += m * (wp @ wp.T)
    # geometric stiffness per harmonic, projected on the modes of equal k and family
    _, sigma = centrifugal_prestress(mesh, basis.E, basis.nu, basis.rho)
    Kg = np.zeros((n, n))
    flat = basis.shapes.reshape(n, -1)
    for k in np.unique(basis.harmonics):
        Kk = geometric_stiffness(mesh, sigma, int(k))
        for fam in (1, 2):
            sel = np.flatnonzero((basis.harmonics == k) & (basis.family == fam))
            if len(sel):
                U = flat[sel]
                Kg[np.ix_(sel, sel)] = U @ (Kk @ U.T)
    # the torsion (family 2) and axial/radial (family 1) modes of k = 0 do not couple: the
    # prestress is axisymmetric and has no rφ, φy shear
    fc = np.zeros(n)
    k0 = np.flatnonzero((basis.harmonics == 0) & (basis.family == 1))
    if len(k0):
        fc[k0] = 2 * np.pi * (Ra[k0] @ (M2 @ basis.nodes[:, 0]))  # ∫ ρ R_a r dV
    tiny = 1e-12
    for A in (G, S, Kg):
        A[np.abs(A) < tiny * max(np.abs(A).max(), 1e-300)] = 0.0
    return {"G": G, "S": S, "Kg": Kg, "fc": fc}


def _reduction(mesh: Mesh, k: int, part: str = "all") -> sp.csr_matrix:
    """P (3 n_nodes, n_red) mapping free amplitudes to all node amplitudes, with the regularity
    conditions on the axis for harmonic k. ``part`` for k = 0: "rv" (R, V only) or "t" (T only)."""
    n = mesh.n_nodes
    scale = np.ptp(mesh.nodes, axis=0).max()
    axis = np.abs(mesh.nodes[:, 0]) <= 1e-9 * scale
    keep = np.ones((n, 3), dtype=bool)
    if k == 0:
        keep[axis, R] = keep[axis, T] = False
        if part == "rv":
            keep[:, T] = False
        elif part == "t":
            keep[:, R] = keep[:, V] = False
    elif k == 1:
        keep[axis, V] = False
        keep[axis, T] = False  # slaved: T = −R
    else:
        keep[axis, :] = False
    free = np.flatnonzero(keep.ravel())
    col = np.full(3 * n, -1)
    col[free] = np.arange(len(free))
    rows, cols, vals = list(free), list(col[free]), [1.0] * len(free)
    if k == 1:
        ax = np.flatnonzero(axis)
        rows += list(3 * ax + T)
        cols += list(col[3 * ax + R])
        vals += [-1.0] * len(ax)
    return sp.csr_matrix((vals, (rows, cols)), shape=(3 * n, len(free)))


def _solve(K, M, max_omega2: float, n_start: int = 16):
    """All eigenpairs of K u = λ M u with λ ≤ max_omega2 (ascending), by shift-invert eigsh."""
    n = K.shape[0]
    sigma = -1e-4 * max_omega2  # below the rigid modes: K − σM is positive definite
    nev = min(n_start, n - 2)
    while True:
        lam, vec = eigsh(K, k=nev, M=M, sigma=sigma, which="LM")
        order = np.argsort(lam)
        lam, vec = lam[order], vec[:, order]
        if lam[-1] > max_omega2 or nev >= n - 2:
            keep = lam <= max_omega2
            return lam[keep], vec[:, keep]
        nev = min(2 * nev, n - 2)


def lumped_axis_mass(n_nodes: int, k: int, lumped) -> sp.csr_matrix:
    """Mass matrix (3 n_nodes)² [kg] of point masses on the axis, ``lumped`` = [(node, mass)]: they
    move axially for k = 0 (V) and laterally for k = 1 (R, with T = −R on the axis)."""
    dof = {0: V, 1: R}.get(k)
    rows = [3 * n + dof for n, _ in lumped] if dof is not None else []
    vals = [m for _, m in lumped] if dof is not None else []
    return sp.csr_matrix((vals, (rows, rows)), shape=(3 * n_nodes, 3 * n_nodes))


def solve_harmonic(mesh: Mesh, mats, k: int, max_frequency: float, part: str = "all", lumped=(),
                   n_start: int = 16):
    """Eigenvalues ω² [rad²/s²] and full node amplitudes (n_nodes, 3, n) of harmonic ``k`` up to
    ``max_frequency`` [Hz], mass-normalised over the 3-D body (including the factor c_k and the
    ``lumped`` axis masses [(node, mass [kg])])."""
    K00, K01, K11, M = mats
    ck = 2 * np.pi if k == 0 else np.pi
    P = _reduction(mesh, k, part)
    Kk = (P.T @ (ck * (K00 + k * K01 + k * k * K11)) @ P).tocsc()
    Mk = (P.T @ (ck * M + lumped_axis_mass(mesh.n_nodes, k, lumped)) @ P).tocsc()
    lam, vec = _solve(Kk, Mk, (2 * np.pi * max_frequency) ** 2, n_start)
    full = P @ vec
    norm = np.sqrt(np.einsum("ij,ij->j", vec, Mk @ vec))
    full = full / norm
    return lam, full.reshape(mesh.n_nodes, 3, -1)


def rigid_body_properties(mesh: Mesh, rho: float, axis_masses=None):
    """(mass [kg], spin inertia [kg m²], tilt inertia about the centre [kg m²], centre y [m]) of
    the body of revolution plus point masses ``axis_masses`` (n, 2) rows (y [m], mass [kg]) on the
    axis (they add to the mass and the tilt inertia, not to the spin inertia)."""
    N, _, r, wt = _element_geometry(mesh)
    X = mesh.nodes[mesh.elements]
    y = np.einsum("ga,ea->eg", N, X[..., 1])
    dm = 2 * np.pi * rho * wt  # wt already holds r
    am = np.zeros((0, 2)) if axis_masses is None else np.asarray(axis_masses, dtype=float).reshape(-1, 2)
    mass = dm.sum() + am[:, 1].sum()
    yc = ((dm * y).sum() + (am[:, 0] * am[:, 1]).sum()) / mass
    spin = (dm * r * r).sum()
    tilt = (dm * (y - yc) ** 2).sum() + 0.5 * spin + (am[:, 1] * (am[:, 0] - yc) ** 2).sum()
    return float(mass), float(spin), float(tilt), float(yc)


def _harmonic_list(harmonics):
    if harmonics is None:
        return None
    if np.isscalar(harmonics):
        kmax = int(in_range("harmonics", harmonics, 0, 1000))
        return list(range(kmax + 1))
    ks = sorted({int(k) for k in harmonics})
    if not ks or ks[0] < 0:
        raise ValueError(f"harmonics: expected non-negative integers, got {harmonics!r}")
    return ks


def axisymmetric_modes(outline, *, E: float, nu: float, rho: float, max_frequency: float,
                       harmonics=None, element_size: float, axis_masses=None,
                       cache: bool = True) -> ModalBasis:
    """Elastic modes of the rotationally symmetric body swept by ``outline`` about the y axis.

    Parameters
    ----------
    outline : (n, 2) array [m]
        Closed polygon of (r, y) points in the half-plane r ≥ 0 (last point not repeated).
        Edges on r = 0 lie on the axis (a solid body there).
    E, nu, rho : float
        Young's modulus [Pa], Poisson's ratio [-], density [kg/m³].
    max_frequency : float [Hz]
        Keep every elastic mode up to this frequency (paper: 5 kHz).
    harmonics : int, iterable of int or None
        Circumferential harmonics k to solve: an int K means 0…K; None (default) solves
        k = 0, 1, 2, … until a harmonic k ≥ 2 has no elastic mode below ``max_frequency``.
    element_size : float [m]
        Target T6 element size.
    axis_masses : (n, 2) array or None
        Non-rotating point masses on the axis, rows (y [m], mass [kg]), attached to the nearest
        axis node (e.g. axleboxes at the journal centres).
    cache : bool
        Read/write the basis in the on-disk cache (see :mod:`rail_env.fem.modal`).

    Returns
    -------
    ModalBasis with rigid-body modes (6 of them for a free body) separated.
    """
    pts = finite_array("outline", outline, ndim=2)
    if pts.shape[1] != 2 or pts.shape[0] < 3:
        raise ValueError(f"outline: expected shape (n >= 3, 2), got {pts.shape}")
    if pts[:, 0].min() < 0:
        raise ValueError(f"outline: r must be >= 0, got min r = {pts[:, 0].min()}")
    E = positive("E", E)
    nu = in_range("nu", nu, 0.0, 0.5, high_open=True)
    rho = positive("rho", rho)
    fmax = positive("max_frequency", max_frequency)
    h = positive("element_size", element_size)
    ks = _harmonic_list(harmonics)
    am = np.zeros((0, 2)) if axis_masses is None else finite_array("axis_masses", axis_masses, ndim=2)
    if am.shape[1] != 2 or np.any(am[:, 1] < 0):
        raise ValueError(f"axis_masses: expected rows (y [m], mass [kg] >= 0), got {am!r}")
    if not cache:
        return _build(pts, E, nu, rho, fmax, ks, h, am)
    parts = {"outline": pts, "E": E, "nu": nu, "rho": rho, "max_frequency": fmax, "harmonics": None if ks is None else list(ks),
             "element_size": h, "axis_masses": am}
    arrays = _cache.load_or_build("axisymmetric", parts, lambda: _build(pts, E, nu, rho, fmax, ks, h, am).arrays(),
                                  sources=("fem",))
    return ModalBasis.from_arrays(arrays)


def _axis_nodes(mesh: Mesh, am: np.ndarray) -> np.ndarray:
    """Indices of the axis nodes nearest to the axial positions am[:, 0]."""
    on_axis = np.flatnonzero(np.abs(mesh.nodes[:, 0]) <= 1e-9 * np.ptp(mesh.nodes, axis=0).max())
    if len(am) and not len(on_axis):
        raise ValueError("axis_masses: the outline has no edge on the axis r = 0")
    return np.array([on_axis[np.argmin(np.abs(mesh.nodes[on_axis, 1] - y))] for y in am[:, 0]],
                    dtype=np.int64)


def _build(pts, E, nu, rho, fmax, ks, h, am) -> ModalBasis:
    t0 = time.perf_counter()
    mesh = mesh_polygon(pts, h)
    mats = harmonic_matrices(mesh, E, nu, rho)
    am_nodes = _axis_nodes(mesh, am)
    lumped = list(zip(am_nodes, am[:, 1]))
    omega2_tol = _RIGID_TOL * (2 * np.pi * fmax) ** 2
    lam_all, shp_all, k_all, fam_all = [], [], [], []
    rigid_lam, rigid_k = [], []
    k_iter = ks if ks is not None else range(_MAX_AUTO_K + 1)
    n_guess = {"rv": 16, "t": 8, "all": 24}  # eigsh restarts are costly: guess from the last k
    for k in k_iter:
        parts = (("rv", 1), ("t", 2)) if k == 0 else (("all", 1),)
        n_elastic = 0
        for part, fam in parts:
            lam, shp = solve_harmonic(mesh, mats, k, fmax, part, lumped, n_guess[part])
            if part == "all":
                n_guess["all"] = max(len(lam) + 4, 6)
            rigid = lam < omega2_tol
            rigid_lam += list(lam[rigid])
            rigid_k += [k] * int(rigid.sum())
            for j in np.flatnonzero(~rigid):
                n_elastic += 1
                families = (fam,) if k == 0 else (1, 2)
                for f in families:  # a double mode listed twice (eq. 9–10)
                    lam_all.append(lam[j])
                    shp_all.append(shp[:, :, j])
                    k_all.append(k)
                    fam_all.append(f)
        if ks is None and k >= 2 and n_elastic == 0:
            break
    lam_all = np.array(lam_all)
    # sort by frequency, keeping double-mode members adjacent (family 1 first)
    order = np.lexsort((np.array(fam_all), np.array(k_all), lam_all))
    freqs = np.sqrt(np.maximum(lam_all[order], 0.0)) / (2 * np.pi)
    mass, spin, tilt, yc = rigid_body_properties(mesh, rho, am)
    return ModalBasis(
        nodes=mesh.nodes, elements=mesh.elements, frequencies=freqs,
        harmonics=np.array(k_all, dtype=np.int64)[order], family=np.array(fam_all, dtype=np.int64)[order],
        shapes=np.array(shp_all)[order] if len(order) else np.zeros((0, mesh.n_nodes, 3)),
        mass=mass, spin_inertia=spin, tilt_inertia=tilt, centre=yc,
        rigid_frequencies=np.sqrt(np.maximum(rigid_lam, 0.0)) / (2 * np.pi),
        rigid_harmonics=np.array(rigid_k, dtype=np.int64),
        axis_masses=am, axis_mass_nodes=am_nodes,
        E=E, nu=nu, rho=rho, max_frequency=fmax, element_size=h,
        build_time=time.perf_counter() - t0,
    )
