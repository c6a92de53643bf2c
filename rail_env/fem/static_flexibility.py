"""Static flexibility of a free axisymmetric body at its coupling points, with inertia relief: the
reference a truncated modal basis is corrected against (residual flexibility, Craig 1968;
MacNeal's residual-flexibility method).

A modal basis cut off at some frequency misses the quasi-static deflection of the modes above
it. For a load F at the coupling points the exact static response of the free body is

    w = G F,      G = Σ_{all elastic modes j} φ_j φ_jᵀ / ω_j²                        (spectral sum)

(φ_j the mode's values at the coupling points, mass-normalised), and a basis truncated to the
modes j ∈ kept is made exact in the static limit by the residual flexibility

    R = G − Σ_{j ∈ kept} φ_j φ_jᵀ / ω_j² ,       w = Φ_kept q + R F .

G is computed directly, not as the sum: per circumferential harmonic k and family (paper eq.
7–10) one sparse solve K_k u = f' of the harmonic's stiffness, with the load projected
orthogonal to the rigid-body modes of that harmonic (inertia relief: k = 0 axial shift and spin,
k = 1 lateral shift and tilt; a free body under unbalanced loads accelerates, and the elastic
modes are the deformation relative to that motion — the mean-axis frame the modal body uses).

Harmonics: G sums the harmonics the basis itself was built over (0 … k_max). A point load
excites every harmonic, and the harmonics above k_max (every one of their modes lies above the
basis's frequency limit) describe the rim's local deformation near the contact, which diverges
with the mesh refinement under a point load; that local share is the contact mechanics' half-space
(paper §2.3) and is left to it, so the two are not counted twice.

Coupling functionals: each coupling coordinate is a linear functional of the displacement field,
given at a node of the (r, y) mesh and an azimuth θ by its weights on the cylindrical components
(T, V, R) and on their θ-derivatives (∂T/∂θ, ∂V/∂θ, ∂R/∂θ); a Cartesian displacement in the
axle frame A, a rim rotation from two tread nodes or from a θ-derivative are all of this form.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from rail_env.fem.axisymmetric import (R, T, V, _reduction, harmonic_matrices, lumped_axis_mass)
from rail_env.fem.mesh import Mesh

#: a rigid-body mode candidate must give ‖K φ‖ below this share of ‖K‖‖φ‖ (a check of the mesh)
_RIGID_CHECK = 1e-8


def circumferential_factors(k: int, family: int, theta: float):
    """((3,), (3,)): the factors of (T, V, R) of harmonic ``k`` and ``family`` at azimuth
    ``theta`` and their θ-derivatives (eq. 9–10: family 1 (sin, cos, cos) kθ, family 2
    (−cos, sin, sin) kθ)."""
    c, s = np.cos(k * theta), np.sin(k * theta)
    if family == 1:
        return np.array([s, c, c]), k * np.array([c, -s, -s])
    return np.array([-c, s, s]), k * np.array([s, c, c])


def cartesian_functional(node: int, theta: float, axis: int) -> list:
    """The functional of the displacement component along ``axis`` (0 x, 1 y, 2 z) of the axle
    frame A at ``node`` and azimuth ``theta``: w = (T cos θ + R sin θ, V, −T sin θ + R cos θ)
    (`rail_env.fem.modal.ModalBasis.cartesian`). A functional is a list of terms (node, θ,
    weights (6,) on (T, V, R, ∂T/∂θ, ∂V/∂θ, ∂R/∂θ))."""
    c, s = np.cos(theta), np.sin(theta)
    w = np.zeros(6)
    if axis == 0:
        w[T], w[R] = c, s
    elif axis == 1:
        w[V] = 1.0
    else:
        w[T], w[R] = -s, c
    return [(int(node), float(theta), w)]


def circumferential_slope_functional(node: int, theta: float, radius: float, axis: int) -> list:
    """The slope d w_axis / d s of the A-frame component ``axis`` (1 y or 2 z) along the
    circumference at ``node``, azimuth ``theta`` and radius ``radius`` (s = radius·θ increasing
    with θ): the rim's rotation about the radial direction (axis 1: yaw at the bottom of the
    wheel) or about the axle direction (axis 2: pitch of the tread), per metre of arc."""
    c, s = np.cos(theta), np.sin(theta)
    w = np.zeros(6)
    if axis == 1:
        w[3 + V] = 1.0
    elif axis == 2:
        # ∂/∂θ (−T sin θ + R cos θ) = −∂T/∂θ sin θ − T cos θ + ∂R/∂θ cos θ − R sin θ
        w[3 + T], w[T], w[3 + R], w[R] = -s, -c, c, -s
    else:
        raise ValueError(f"axis: must be 1 (y) or 2 (z), got {axis}")
    return [(int(node), float(theta), w / radius)]


def functional_values(basis, functionals) -> np.ndarray:
    """(n_f, n_modes) values of the functionals for every mode of ``basis`` [1/sqrt(kg)] (or per
    metre for slopes): what the modes give at the coupling coordinates."""
    out = np.zeros((len(functionals), basis.n_modes))
    for j in range(basis.n_modes):
        k, fam = int(basis.harmonics[j]), int(basis.family[j])
        for i, terms in enumerate(functionals):
            for node, theta, w in terms:
                f, df = circumferential_factors(k, fam, theta)
                a = basis.shapes[j, node]
                out[i, j] += w[:3] @ (f * a) + w[3:] @ (df * a)
    return out


def _loads(functionals, n_nodes: int, k: int, family: int) -> np.ndarray:
    """(3 n_nodes, n_f) generalised loads on the node amplitudes of (k, family) of a unit value
    of each functional's conjugate force (the functional's gradient)."""
    g = np.zeros((3 * n_nodes, len(functionals)))
    for i, terms in enumerate(functionals):
        for node, theta, w in terms:
            f, df = circumferential_factors(k, family, theta)
            g[3 * node:3 * node + 3, i] += w[:3] * f + w[3:] * df
    return g


def _rigid_modes(nodes: np.ndarray, k: int, part: str) -> np.ndarray:
    """(3 n_nodes, n_r) the rigid-body motions of harmonic k in the node amplitudes (T, V, R):
    k = 0 "rv" axial shift V = 1; "t" spin T = r; k = 1 lateral shift R = 1, T = −1 and tilt
    R = y, T = −y, V = −r; none for k ≥ 2."""
    r, y = nodes[:, 0], nodes[:, 1]
    n = len(nodes)
    cols = []
    if k == 0 and part == "rv":
        u = np.zeros((n, 3))
        u[:, V] = 1.0
        cols.append(u)
    elif k == 0 and part == "t":
        u = np.zeros((n, 3))
        u[:, T] = r
        cols.append(u)
    elif k == 1:
        u = np.zeros((n, 3))
        u[:, R], u[:, T] = 1.0, -1.0
        cols.append(u)
        u = np.zeros((n, 3))
        u[:, R], u[:, T], u[:, V] = y, -y, -r
        cols.append(u)
    return np.column_stack([c.ravel() for c in cols]) if cols else np.zeros((3 * n, 0))


def static_flexibility(basis, functionals, *, harmonics=None) -> np.ndarray:
    """(n_f, n_f) static flexibility G of the free body at the coupling ``functionals`` with
    inertia relief [m/N, or rad/(N m) for rotations], summed over ``harmonics`` (default: those
    of ``basis``, 0 … k_max). The body (mesh, material, axis masses) is the one ``basis`` was
    built from; G is symmetric positive semidefinite and equals the spectral sum over all the
    elastic modes of those harmonics (module docstring)."""
    mesh = Mesh(np.asarray(basis.nodes, float), np.asarray(basis.elements, np.int64))
    mats = harmonic_matrices(mesh, basis.E, basis.nu, basis.rho)
    K00, K01, K11, M = mats
    lumped = list(zip(np.asarray(basis.axis_mass_nodes, np.int64), np.asarray(basis.axis_masses)[:, 1]))
    ks = sorted({int(k) for k in basis.harmonics}) if harmonics is None else sorted({int(k) for k in harmonics})
    n_f = len(functionals)
    G = np.zeros((n_f, n_f))
    for k in ks:
        ck = 2 * np.pi if k == 0 else np.pi
        # k = 0: family 1 is the axial/radial part (T sin 0 = 0), family 2 the torsion part
        groups = (("rv", (1,)), ("t", (2,))) if k == 0 else (("all", (1, 2)),)
        for part, families in groups:
            P = _reduction(mesh, k, part)
            Kk = (P.T @ (ck * (K00 + k * K01 + k * k * K11)) @ P).tocsc()
            Mk = (P.T @ (ck * M + lumped_axis_mass(mesh.n_nodes, k, lumped)) @ P).tocsc()
            # rigid modes in the reduced amplitudes (the axis slaving T = −R of k = 1 is P's)
            scale = np.asarray((P.T @ P).diagonal()).ravel()
            phi = (P.T @ _rigid_modes(mesh.nodes, k, part)) / scale[:, None]
            if phi.shape[1]:
                knorm = sp.linalg.norm(Kk, 1)
                res = np.abs(Kk @ phi).max(axis=0) / (knorm * np.abs(phi).max(axis=0))
                if np.any(res > _RIGID_CHECK):
                    raise RuntimeError(f"static_flexibility: harmonic {k} ({part}): a rigid-body motion "
                                       f"is not stress-free (relative residual {res.max():.1e})")
                # M-orthonormal rigid modes; the bordered system [[K, MΦ], [ΦᵀM, 0]] is regular and
                # sparse, and for a load orthogonal to Φ returns the M-orthogonal (elastic)
                # solution of K u = f' (its multiplier is zero since ΦᵀK = 0)
                L = np.linalg.cholesky(phi.T @ (Mk @ phi))
                phi = np.linalg.solve(L, phi.T).T
                mphi = Mk @ phi
                nr = phi.shape[1]
                reg = sp.bmat([[Kk, sp.csc_matrix(mphi)], [sp.csc_matrix(mphi.T), None]], format="csc")
            else:
                mphi = np.zeros((Kk.shape[0], 0))
                nr = 0
                reg = Kk
            lu = splu(reg)
            n_red = Kk.shape[0]
            for fam in families:
                g = P.T @ _loads(functionals, mesh.n_nodes, k, fam)
                gp = g - mphi @ (phi.T @ g) if nr else g
                u = lu.solve(np.vstack([gp, np.zeros((nr, gp.shape[1]))]))[:n_red]
                G += gp.T @ u
    return 0.5 * (G + G.T)


def residual_flexibility(G: np.ndarray, values: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """(n_f, n_f) residual flexibility R = G − Φ diag(1/ω²) Φᵀ of the kept modes (values
    (n_f, n_kept) at the functionals, omega (n_kept,) [rad/s]) against the static flexibility G."""
    Rm = G - (values / omega**2) @ values.T
    return 0.5 * (Rm + Rm.T)


__all__ = ["cartesian_functional", "circumferential_factors", "circumferential_slope_functional",
           "functional_values", "residual_flexibility", "static_flexibility"]
