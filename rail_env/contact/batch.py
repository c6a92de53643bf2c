"""Batched contact mechanics: many contacts in one kernel call (N environments × 8 wheels).

Two entry points, both batch-axis-first and parallel over contacts (numba ``prange``, the
threads numba is configured with — 2 on this machine):

- `fastsim_batch`: Hertz → Kalker coefficients → FASTSIM for M contacts given the relative
  curvatures (A, B), normal forces, creepages, μ and V — the fast path the vector environment
  calls every step (arrays of any shape, e.g. (N, 8)).
- `contact_batch`: the full half-space solvers (normal: Polonsky–Keer CG with direct products;
  tangential: steady-rolling block Gauss–Seidel) over a stack of same-size gap grids (K, nx, ny),
  e.g. the patches of all wheels of a vehicle at one time step; warm starts from a previous
  batch's pressures and tractions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from rail_env import _validation as v
from rail_env.contact.fastsim import fastsim_grid_kernel, grid_constants
from rail_env.contact.hertz import hertz_kernel
from rail_env.contact.influence import influence_coefficients
from rail_env.contact.kalker import kalker_kernel, kalker_table
from rail_env.contact.material import Material
from rail_env.contact.normal import SMALL_BOX, _bccg_boxed_direct, _fifth, _start
from rail_env.contact.tangential import _gs_tangential, _outputs


# ------------------------------------------------------------------------------ FASTSIM batch

@njit(cache=True)
def _fastsim_one(m, A, B, force, xi, eta, phi, mu, V, e_star, G, table, grid, out):
    """out[m] = (Fx, Fy, Mz, P, a, b, p0) for contact m; zero force gives zeros."""
    if force[m] <= 0.0:
        for k in range(7):
            out[m, k] = 0.0
        return
    a, b, p0, _ = hertz_kernel(A[m], B[m], force[m], e_star)
    C11, C22, C23, _c33 = kalker_kernel(a / b, table)
    Fx, Fy, Mz, P = fastsim_grid_kernel(a, b, xi[m], eta[m], phi[m], force[m], mu[m], G, C11, C22, C23,
                                        grid, V[m])
    out[m, 0] = Fx
    out[m, 1] = Fy
    out[m, 2] = Mz
    out[m, 3] = P
    out[m, 4] = a
    out[m, 5] = b
    out[m, 6] = p0


@njit(cache=True)
def _fastsim_serial(A, B, force, xi, eta, phi, mu, V, e_star, G, table, nx, ny, out):
    grid = grid_constants(nx, ny, False)
    for m in range(A.shape[0]):
        _fastsim_one(m, A, B, force, xi, eta, phi, mu, V, e_star, G, table, grid, out)


@njit(cache=True, parallel=True)
def _fastsim_parallel(A, B, force, xi, eta, phi, mu, V, e_star, G, table, nx, ny, out):
    grid = grid_constants(nx, ny, False)
    for m in prange(A.shape[0]):
        _fastsim_one(m, A, B, force, xi, eta, phi, mu, V, e_star, G, table, grid, out)


@dataclass(frozen=True)
class FastsimBatch:
    """Results of `fastsim_batch`, each of the input's batch shape."""

    Fx: np.ndarray  #: longitudinal creep force on the wheel [N]
    Fy: np.ndarray  #: lateral creep force on the wheel [N]
    Mz: np.ndarray  #: spin moment [N m]
    power: np.ndarray  #: frictional power [W]
    a: np.ndarray  #: Hertz semi-axis along x [m]
    b: np.ndarray  #: Hertz semi-axis along y [m]
    p0: np.ndarray  #: Hertz peak pressure [Pa]


def fastsim_batch(A, B, force, creepage, *, mu, velocity, material: Material | None = None,
                  nx: int = 10, ny: int = 10, parallel: bool = False) -> FastsimBatch:
    """Hertz + FASTSIM (elliptic bound) for a batch of contacts.

    A, B: relative curvatures [1/m] (batch shape S, both > 0 where force > 0); force: normal
    forces [N] (S); creepage: (S + (3,)) ξ, η, φ [-, -, 1/m]; mu, velocity: scalars or arrays
    broadcastable to S [-], [m/s]; nx, ny: FASTSIM grid; parallel: spread the contacts over
    numba's threads (worth it on idle cores; on an oversubscribed machine the serial loop is
    faster). Returns a `FastsimBatch` of shape S.
    """
    material = Material() if material is None else material
    force = v.finite_array("force", force)
    shape = force.shape
    if np.any(force < 0):
        raise ValueError("force: must be >= 0")
    A = np.broadcast_to(v.finite_array("A", A), shape).ravel()
    B = np.broadcast_to(v.finite_array("B", B), shape).ravel()
    f = force.ravel()
    if np.any((f > 0) & ((A <= 0) | (B <= 0))):
        raise ValueError("A, B: relative curvatures must be > 0 where force > 0")
    cr = v.finite_array("creepage", creepage)
    if cr.shape != shape + (3,):
        raise ValueError(f"creepage: expected shape {shape + (3,)}, got {cr.shape}")
    cr = cr.reshape(-1, 3)
    mu_a = np.broadcast_to(v.finite_array("mu", mu), shape).ravel()
    if np.any(mu_a <= 0):
        raise ValueError("mu: must be > 0")
    V = np.broadcast_to(v.finite_array("velocity", velocity), shape).ravel()
    out = np.empty((f.size, 7))
    kernel = _fastsim_parallel if parallel else _fastsim_serial
    kernel(np.ascontiguousarray(A), np.ascontiguousarray(B), f, np.ascontiguousarray(cr[:, 0]), np.ascontiguousarray(cr[:, 1]),
                          np.ascontiguousarray(cr[:, 2]), np.ascontiguousarray(mu_a),
                          np.ascontiguousarray(V), material.E_star, material.G,
                          kalker_table(material.nu), int(nx), int(ny), out)
    cols = [out[:, k].reshape(shape) for k in range(7)]
    return FastsimBatch(*cols)


# ------------------------------------------------------------------------- full-solver batch

@njit(cache=True)
def _contact_one(k, table_n, axx, ayy, axy, gap, dx, dy, force, lo, xi, eta, phi, mu, V,
                 x, y, p, tau, out, tol_n, tol_t, max_n, max_t):
    """Normal (prescribed force) then steady-rolling tangential problem for each k.
    p (K, nx, ny), tau (K, 2, nx, ny) hold the warm starts and receive the solutions;
    out[k] = (Fx, Fy, Mz, P, approach, it_n, it_t, eps_n, eps_t)."""
    K, nx, ny = gap.shape
    dA = dx * dy
    pk = p[k]
    if force[k] <= 0.0:
        pk[:, :] = 0.0
        tau[k, :, :, :] = 0.0
        for c in range(9):
            out[k, c] = 0.0
        return
    # flags as run-time booleans: a literal True would make numba compile the solvers again
    # for that literal type instead of reusing the single-contact wrappers' compilations
    on = dA > 0.0
    warm = dA < 0.0
    for i in range(nx):
        for j in range(ny):
            if pk[i, j] > 0.0:
                warm = True
    # the single-contact solver's start and box strategy (normal.py), direct products throughout
    _start(table_n, gap[k], pk, force[k], 0.0, on, dA, lo[k])
    d, itn, epsn, _, _ = _bccg_boxed_direct(table_n, gap[k], pk, force[k], 0.0, on, dA, tol_n,
                                            max_n, warm, nx * ny, SMALL_BOX, np.zeros((0, 0)))
    contact = pk > 0.0
    bound = mu[k] * pk
    W = np.empty((2, nx, ny))
    slipping = np.zeros((nx, ny), dtype=np.bool_)
    tk = tau[k]
    for i in range(nx):
        for j in range(ny):
            W[0, i, j] = dx * (xi[k] - phi[k] * y[j])
            W[1, i, j] = dx * (eta[k] + phi[k] * x[i])
            if not contact[i, j]:
                tk[0, i, j] = 0.0
                tk[1, i, j] = 0.0
            else:
                m_ = math.sqrt(tk[0, i, j] ** 2 + tk[1, i, j] ** 2)
                if m_ > bound[i, j]:
                    tk[0, i, j] *= bound[i, j] / m_
                    tk[1, i, j] *= bound[i, j] / m_
                    slipping[i, j] = True
    S = np.zeros((2, nx, ny))
    itt, epst = _gs_tangential(axx, ayy, axy, W, tk, slipping, bound, contact, on, tol_t,
                               max_t, 0.7, S)
    # forces, moment, frictional power (S from the sweeps' last local updates): the
    # single-contact solver's reduction, without its fields
    F = np.empty(2)
    Mz, P = _outputs(tk, S, slipping, bound, contact, x, y, dA, V[k] / dx, None, None, F)
    out[k, 0] = F[0]
    out[k, 1] = F[1]
    out[k, 2] = Mz
    out[k, 3] = P
    out[k, 4] = d
    out[k, 5] = itn
    out[k, 6] = itt
    out[k, 7] = epsn
    out[k, 8] = epst


@njit(cache=True)
def _contact_serial(table_n, axx, ayy, axy, gap, dx, dy, force, lo, xi, eta, phi, mu, V, x, y, p, tau,
                    out, tol_n, tol_t, max_n, max_t):
    for k in range(gap.shape[0]):
        _contact_one(k, table_n, axx, ayy, axy, gap, dx, dy, force, lo, xi, eta, phi, mu, V, x, y, p,
                     tau, out, tol_n, tol_t, max_n, max_t)


@njit(cache=True, parallel=True)
def _contact_parallel(table_n, axx, ayy, axy, gap, dx, dy, force, lo, xi, eta, phi, mu, V, x, y, p,
                      tau, out, tol_n, tol_t, max_n, max_t):
    for k in prange(gap.shape[0]):
        _contact_one(k, table_n, axx, ayy, axy, gap, dx, dy, force, lo, xi, eta, phi, mu, V, x, y, p,
                     tau, out, tol_n, tol_t, max_n, max_t)


@dataclass(frozen=True)
class ContactBatch:
    """Results of `contact_batch` for K contacts."""

    pressure: np.ndarray  #: (K, nx, ny) [Pa]
    traction: np.ndarray  #: (K, 2, nx, ny) [Pa]
    force: np.ndarray  #: (K, 2) tangential force (Fx, Fy) on the wheel [N]
    moment: np.ndarray  #: (K,) spin moment [N m]
    power: np.ndarray  #: (K,) frictional power [W]
    approach: np.ndarray  #: (K,) approach [m]
    iterations: np.ndarray  #: (K, 2) CG iterations, Gauss–Seidel sweeps
    converged: np.ndarray  #: (K,) bool, both solvers met their tolerances


def contact_batch(gap, dx, dy, force, creepage, *, mu, velocity, material: Material | None = None,
                  x=None, y=None, previous: ContactBatch | None = None, tol_normal=1e-5,
                  tol_tangential=1e-5, max_iter=(500, 500), parallel: bool = False) -> ContactBatch:
    """Full normal + steady-rolling tangential solution for K same-size patches at once.

    gap: (K, nx, ny) undeformed separations [m]; dx, dy [m]; force: (K,) normal forces [N];
    creepage: (K, 3) (ξ, η, φ); mu, velocity: scalar or (K,); x, y: (nx,), (ny,) element
    coordinates [m] (default centred); previous: warm start; parallel: over numba's threads.
    Returns a `ContactBatch`.
    """
    material = Material() if material is None else material
    gap = v.finite_array("gap", gap, ndim=3)
    K, nx, ny = gap.shape
    dx, dy = v.positive("dx", dx), v.positive("dy", dy)
    force = v.finite_array("force", force, shape=(K,))
    if np.any(force < 0):
        raise ValueError("force: must be >= 0")
    cr = v.finite_array("creepage", creepage, shape=(K, 3))
    mu_a = np.ascontiguousarray(np.broadcast_to(v.finite_array("mu", mu), (K,)))
    if np.any(mu_a <= 0):
        raise ValueError("mu: must be > 0")
    V = np.ascontiguousarray(np.broadcast_to(v.finite_array("velocity", velocity), (K,)))
    xs = (np.arange(nx) - 0.5 * (nx - 1)) * dx if x is None else v.finite_array("x", x, shape=(nx,))
    ys = (np.arange(ny) - 0.5 * (ny - 1)) * dy if y is None else v.finite_array("y", y, shape=(ny,))
    ic = influence_coefficients(nx, ny, dx, dy, material)
    p = np.zeros((K, nx, ny)) if previous is None else previous.pressure.copy()
    tau = np.zeros((K, 2, nx, ny)) if previous is None else previous.traction.copy()
    out = np.zeros((K, 9))
    kernel = _contact_parallel if parallel else _contact_serial
    kernel(ic.normal, ic.xx, ic.yy, ic.xy, gap, dx, dy, force, _fifth(gap),
                          np.ascontiguousarray(cr[:, 0]), np.ascontiguousarray(cr[:, 1]),
                          np.ascontiguousarray(cr[:, 2]), mu_a, V, xs, ys, p, tau, out,
                          float(tol_normal), float(tol_tangential), int(max_iter[0]), int(max_iter[1]))
    conv = (out[:, 7] < tol_normal) & (out[:, 8] < tol_tangential)
    return ContactBatch(p, tau, out[:, :2].copy(), out[:, 2].copy(), out[:, 3].copy(),
                        out[:, 4].copy(), out[:, 5:7].astype(int), conv)
