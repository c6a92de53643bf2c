"""The batched detailed wheel–rail element: every wheel of a batch of coaches in one compiled call
(paper §2.3: geometry, normal and tangential problem of each patch, eq. 29–43).

For each wheel, at the pose and velocity of its wheelset relative to the track:

1. the contact patches (`_geometry_kernels.wheel_patches`: gap minima, contact plane, gap field,
   each patch on its own grid, refined along a narrow axis);
2. the normal problem of every patch at the approach the pose gives (rigid bodies, prescribed
   approach), warm-started from the previous call's pressure resampled onto the new grid;
3. the steady-rolling tangential problem with the creepages of the rigid-body motion at the patch
   origin (`_geometry_kernels.creepage`), warm-started likewise;
4. forces and moments: per wheel the force of the rail on the wheel (track frame), its creep
   (tangential) part, the moment about the wheel's contact reference point — the origin of its
   heaviest patch, the point the patch forces are moved to ("additional torques", paper §2.3) —
   the frictional power, the peak pressure and the solvers' convergence.

Three compiled passes in one call: the geometry of all wheels (parallel over thread blocks), the
influence tables of any new grid size (serial: filled once per grid and refinement level, then
shared), the solves (parallel). The fields the call used — pressure, traction, adhesion/slip map,
frictional power density — stay in the element (`DetailedElement.fields`) for recording.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from rail_env import _validation as v
from rail_env.contact import _detailed_kernels as D
from rail_env.contact import _geometry_kernels as G
from rail_env.contact.material import Material

#: default grid element [m] (paper §3: Δa = 0.75 mm)
DEFAULT_GRID = 0.75e-3
#: most patches per wheel (tread, flange root, flange, and one to spare)
MAX_PATCHES = G.MAX_PATCHES
#: most elements of one patch grid in the element (the flange patches at grid/4 reach ~2 500)
CAPACITY = 6000
#: side of the element's master influence tables [elements]
N_AXIS = 128
#: a previous patch warm-starts a new one if their origins lie this close laterally [m]
MATCH_DISTANCE = 3e-3

# per-wheel outputs
(E_FX, E_FY, E_FZ, E_TX, E_TY, E_TZ, E_MX, E_MY, E_MZ, E_RX, E_RY, E_RZ, E_P, E_PMAX, E_NP,
 E_CONV, E_STATUS, E_N, E_IT_N, E_IT_T, E_WARM) = range(21)
N_EOUT = 21


@njit(cache=True, inline="always")
def _snap(t):
    """An interpolation weight clipped to [0, 1], and 0 or 1 within 1e-6 of them: a grid that
    moved by a whole number of cells keeps the support of its pressure exactly (a 1e-14 share of
    a neighbour would put pressure outside the contact set and cost the solver iterations)."""
    if t < 1e-6:
        return 0.0
    if t > 1.0 - 1e-6:
        return 1.0
    return t


@njit(cache=True)
def _resample(pm, src, ncomp, m, out, nearest):
    """Field src (ncomp·nx'·ny', the grid of patch meta row pm) at the cell centres of the grid
    of m, into out (ncomp·nx·ny): bilinear (nearest for a mask), zero outside. Cells are placed
    by their track-frame position: x from the axle, lateral y = origin y + y_patch cos δ."""
    nx0 = int(pm[G.M_NX])
    ny0 = int(pm[G.M_NY])
    nx = int(m[G.M_NX])
    ny = int(m[G.M_NY])
    c0 = math.cos(pm[G.M_DELTA])
    c1 = math.cos(m[G.M_DELTA])
    for i in range(nx):
        X = m[G.M_OX] + m[G.M_X0] + i * m[G.M_DX]
        fi = (X - pm[G.M_OX] - pm[G.M_X0]) / pm[G.M_DX]
        for j in range(ny):
            Y = m[G.M_OY] + (m[G.M_Y0] + j * m[G.M_DY]) * c1
            fj = ((Y - pm[G.M_OY]) / c0 - pm[G.M_Y0]) / pm[G.M_DY]
            for c in range(ncomp):
                val = 0.0
                if -0.5 < fi < nx0 - 0.5 and -0.5 < fj < ny0 - 0.5:
                    if nearest:
                        ii = min(max(int(fi + 0.5), 0), nx0 - 1)
                        jj = min(max(int(fj + 0.5), 0), ny0 - 1)
                        val = src[c * nx0 * ny0 + ii * ny0 + jj]
                    else:
                        i0 = min(max(int(math.floor(fi)), 0), nx0 - 2) if nx0 > 1 else 0
                        j0 = min(max(int(math.floor(fj)), 0), ny0 - 2) if ny0 > 1 else 0
                        ti = _snap(fi - i0) if nx0 > 1 else 0.0
                        tj = _snap(fj - j0) if ny0 > 1 else 0.0
                        i1 = min(i0 + 1, nx0 - 1)
                        j1 = min(j0 + 1, ny0 - 1)
                        b = c * nx0 * ny0
                        val = ((1 - ti) * (1 - tj) * src[b + i0 * ny0 + j0]
                               + ti * (1 - tj) * src[b + i1 * ny0 + j0]
                               + (1 - ti) * tj * src[b + i0 * ny0 + j1]
                               + ti * tj * src[b + i1 * ny0 + j1])
                out[c * nx * ny + i * ny + j] = val


@njit(cache=True, parallel=True)
def _geometry_pass(Wt, Rt, Ct, pose, side, off, dx, margin, blocks, n_block, meta, points, n_p,
                   status, gaps):
    n_w = pose.shape[0]
    Gb, Ecb, Efb, minsb, Zb, Pb, regb = blocks
    for b in prange(n_block):
        S = (Gb[b], Ecb[b], Efb[b], minsb[b], Zb[b], Pb[b], regb[b])
        for w in range(b * n_w // n_block, (b + 1) * n_w // n_block):
            for k in range(meta.shape[1]):
                meta[w, k, G.M_LX] = 0.0  # levels from the patch's own extent alone
                meta[w, k, G.M_LY] = 0.0
            st, n = G.wheel_patches(Wt, Rt, Ct, pose[w], side[w], off[w], dx, dx, 0.0, margin,
                                    G.COARSE, G.MAX_LEVEL, gaps.shape[2], True, S, meta[w],
                                    points[w], gaps[w])
            if n > meta.shape[1]:
                n = meta.shape[1]
            status[w] = st
            n_p[w] = n


@njit(cache=True)
def _tables_pass(M, built, meta, n_p, status, dx, nu, Gm):
    n_ax = (M.shape[3] + 1) // 2
    for w in range(meta.shape[0]):
        for k in range(n_p[w]):
            m = meta[w, k]
            if m[G.M_NX] > n_ax or m[G.M_NY] > n_ax:
                n_p[w] = k  # beyond the master tables: not solved, flagged
                status[w] = G.GRID_TOO_LARGE
                break
            lx = int(m[G.M_LX])
            ly = int(m[G.M_LY])
            if not built[lx, ly]:
                D.tables(M, built, lx, ly, dx, dx, nu, Gm, 1, 1)


@njit(cache=True)
def _solve_wheel(w, Ct, pose, vel, mu, dx, tol_n, tol_t, max_n, max_t, nu, Gm, M, built, meta,
                 n_p, status, gaps, pres, tau, slip, pd, prev_meta, prev_np, prev_pres, prev_tau,
                 prev_slip, warm_on, res, out):
    o = out[w]
    o[:] = 0.0
    o[E_STATUS] = status[w]
    o[E_NP] = n_p[w]
    # a wheel off its rail has no contact and nothing to converge; a grid the element cannot
    # hold is a failure
    conv = status[w] != G.GRID_TOO_LARGE and status[w] != G.TOO_NARROW
    best = -1.0
    V = vel[w, 0]
    F3 = np.zeros(3)
    for k in range(n_p[w]):
        m = meta[w, k]
        r = res[w, k]
        r[:] = 0.0
        nx = int(m[G.M_NX])
        ny = int(m[G.M_NY])
        n = nx * ny
        T = D.patch_tables(M, built, int(m[G.M_LX]), int(m[G.M_LY]), dx, dx, nu, Gm, nx, ny,
                           m[G.M_DX], m[G.M_DY])
        g = gaps[w, k, :n].reshape((nx, ny))
        p = pres[w, k, :n].reshape((nx, ny))
        tk = tau[w, k, :2 * n].reshape((2, nx, ny))
        sk = slip[w, k, :n].reshape((nx, ny))
        # warm start: the previous patch of this wheel nearest laterally, on this grid size
        j_best = -1
        d_best = MATCH_DISTANCE
        if warm_on:
            for j in range(prev_np[w]):
                pm = prev_meta[w, j]
                if pm[G.M_DX] == m[G.M_DX] and pm[G.M_DY] == m[G.M_DY] \
                        and abs(pm[G.M_OY] - m[G.M_OY]) < d_best:
                    d_best = abs(pm[G.M_OY] - m[G.M_OY])
                    j_best = j
        warm = j_best >= 0
        if warm:
            pm = prev_meta[w, j_best]
            n0 = int(pm[G.M_NX]) * int(pm[G.M_NY])
            _resample(pm, prev_pres[w, j_best, :n0], 1, m, pres[w, k], True)
            _resample(pm, prev_tau[w, j_best, :2 * n0], 2, m, tau[w, k], True)
            sf = np.empty(n0)
            for q in range(n0):
                sf[q] = 1.0 if prev_slip[w, j_best, q] else 0.0
            so = np.empty(n)
            _resample(pm, sf, 1, m, so, True)
            for q in range(n):
                slip[w, k, q] = so[q] > 0.5
            o[E_WARM] += 1
            warm = False
            for q in range(n):
                if pres[w, k, q] > 0.0:
                    warm = True
                    break
        if m[G.M_APPROACH] <= 0.0:
            p[:, :] = 0.0
            N = 0.0
            it_n = 0
            eps_n = 0.0
        else:
            N, _, it_n, eps_n, _ = D.solve_normal_patch(T, g, p, m[G.M_APPROACH], 0.0, warm, tol_n,
                                                        max_n)
        r[D.R_N] = N
        r[D.R_IT_N] = it_n
        r[D.R_EPS_N] = eps_n
        origin = m[G.M_OX:G.M_OZ + 1]
        delta = m[G.M_DELTA]
        xi, eta, phi = G.creepage(pose[w], vel[w], Ct[G.C_R0], origin, delta)
        r[D.R_XI] = xi
        r[D.R_ETA] = eta
        r[D.R_PHI] = phi
        bound, contact, kxx, kyy, kxy = D.tangential_setup(T, p, mu[w], tk, sk, warm)
        x = m[G.M_X0] + m[G.M_DX] * np.arange(nx)
        y = m[G.M_Y0] + m[G.M_DY] * np.arange(ny)
        pdk = pd[w, k, :n].reshape((nx, ny))
        Fb = np.zeros(2)
        if N > 0.0:
            # (the slip velocity is not kept, but _outputs writes the power density only
            # together with it)
            Mz, P, it_t, eps_t = D.solve_tangential_patch(T, x, y, bound, contact, kxx, kyy, kxy,
                                                          tk, sk, xi, eta, phi, V, tol_t, max_t,
                                                          np.empty((2, nx, ny)), pdk, Fb)
        else:
            pdk[:, :] = 0.0
            Mz, P, it_t, eps_t = 0.0, 0.0, 0, 0.0
        r[D.R_FX] = Fb[0]
        r[D.R_FY] = Fb[1]
        r[D.R_MZ] = Mz
        r[D.R_P] = P
        r[D.R_IT_T] = it_t
        r[D.R_EPS_T] = eps_t
        ok = eps_n < tol_n and eps_t < tol_t
        r[D.R_CONV] = 1.0 if ok else 0.0
        pmax = 0.0
        for q in range(n):
            pmax = max(pmax, pres[w, k, q])
        r[D.R_PMAX] = pmax
        o[E_PMAX] = max(o[E_PMAX], pmax)
        o[E_P] += P
        o[E_N] += N
        o[E_IT_N] += it_n
        o[E_IT_T] += it_t
        # force of the rail on the wheel, track frame: patch x = e_x, y = (0, cos δ, sin δ),
        # normal n = (0, −sin δ, cos δ)
        cd = math.cos(delta)
        sd = math.sin(delta)
        F3[0] = Fb[0]
        F3[1] = Fb[1] * cd - N * sd
        F3[2] = Fb[1] * sd + N * cd
        o[E_FX] += F3[0]
        o[E_FY] += F3[1]
        o[E_FZ] += F3[2]
        o[E_TX] += Fb[0]
        o[E_TY] += Fb[1] * cd
        o[E_TZ] += Fb[1] * sd
        if N > best:
            best = N
            o[E_RX] = origin[0]
            o[E_RY] = origin[1]
            o[E_RZ] = origin[2]
    # moments about the reference point: Σ (o_k − ref) × F_k + M_z,k n_k
    for k in range(n_p[w]):
        m = meta[w, k]
        r = res[w, k]
        delta = m[G.M_DELTA]
        cd = math.cos(delta)
        sd = math.sin(delta)
        fx = r[D.R_FX]
        fy = r[D.R_FY] * cd - r[D.R_N] * sd
        fz = r[D.R_FY] * sd + r[D.R_N] * cd
        ax = m[G.M_OX] - o[E_RX]
        ay = m[G.M_OY] - o[E_RY]
        az = m[G.M_OZ] - o[E_RZ]
        o[E_MX] += ay * fz - az * fy
        o[E_MY] += az * fx - ax * fz
        o[E_MZ] += ax * fy - ay * fx
        o[E_MY] += -r[D.R_MZ] * sd
        o[E_MZ] += r[D.R_MZ] * cd
    # the wheel has converged when every patch's residual, weighted by its share of the wheel's
    # normal force, is within tolerance: a patch that only just touches (a few elements, N a
    # thousandth of the wheel's) can stall the CG at a relative change of 1e-3 without moving
    # the wheel's force by more than tol
    for k in range(n_p[w]):
        r = res[w, k]
        share = r[D.R_N] / o[E_N] if o[E_N] > 0.0 else 1.0
        conv = conv and r[D.R_EPS_N] * share < tol_n and r[D.R_EPS_T] * share < tol_t
    o[E_CONV] = 1.0 if conv else 0.0


@njit(cache=True, parallel=True)
def _solve_pass(Ct, pose, vel, mu, dx, tol_n, tol_t, max_n, max_t, nu, Gm, M, built, n_block,
                meta, n_p, status, gaps, pres, tau, slip, pd, prev_meta, prev_np, prev_pres,
                prev_tau, prev_slip, warm_on, res, out):
    n_w = pose.shape[0]
    for b in prange(n_block):
        for w in range(b * n_w // n_block, (b + 1) * n_w // n_block):
            _solve_wheel(w, Ct, pose, vel, mu, dx, tol_n, tol_t, max_n, max_t, nu, Gm, M, built,
                         meta, n_p, status, gaps, pres, tau, slip, pd, prev_meta, prev_np,
                         prev_pres, prev_tau, prev_slip, warm_on, res, out)


@njit(cache=True)
def element_kernel(Wt, Rt, Ct, pose, vel, mu, off, side, dx, margin, tol_n, tol_t, max_n, max_t,
                   nu, Gm, M, built, blocks, n_block, meta, points, n_p, status, gaps, pres, tau,
                   slip, pd, prev_meta, prev_np, prev_pres, prev_tau, prev_slip, warm_on, res, out):
    """All wheels w < n_w: pose (n_w, 4) (y, z, roll, yaw of the wheelset relative to its track
    [m, rad]), vel (n_w, 6) (forward speed V + ẋ, ẏ, ż, roll rate, yaw rate, χ̇ [m/s, rad/s]), mu
    (n_w,), off (n_w, 6) profile offsets, side (n_w,) 0/1; the module docstring for the rest."""
    _geometry_pass(Wt, Rt, Ct, pose, side, off, dx, margin, blocks, n_block, meta, points, n_p,
                   status, gaps)
    _tables_pass(M, built, meta, n_p, status, dx, nu, Gm)
    _solve_pass(Ct, pose, vel, mu, dx, tol_n, tol_t, max_n, max_t, nu, Gm, M, built, n_block, meta,
                n_p, status, gaps, pres, tau, slip, pd, prev_meta, prev_np, prev_pres, prev_tau,
                prev_slip, warm_on, res, out)


def _per_wheel(a, name, n, nw, width):
    """(n, nw, 2, width): ``a`` given per wheelset (n, nw, width), both wheels alike, or per wheel."""
    if a.shape == (n, nw, width):
        return np.repeat(a[:, :, None, :], 2, axis=2)
    if a.shape != (n, nw, 2, width):
        raise ValueError(f"{name}: expected shape {(n, nw, width)} or {(n, nw, 2, width)}, got {a.shape}")
    return a


@dataclass(frozen=True)
class ElementOutput:
    """Results of one `DetailedElement.evaluate`, shape (n, n_ws, 2, …): member, wheelset, side."""

    force: np.ndarray  #: (…, 3) force of the rail on the wheel, track frame [N]
    creep_force: np.ndarray  #: (…, 3) its tangential (creep) part [N]
    moment: np.ndarray  #: (…, 3) moment about ``reference`` [N m]
    reference: np.ndarray  #: (…, 3) contact reference point: origin of the heaviest patch [m]
    power: np.ndarray  #: (…) frictional power [W]
    max_pressure: np.ndarray  #: (…) peak pressure [Pa]
    normal_force: np.ndarray  #: (…) sum of the patches' normal forces [N]
    patches: np.ndarray  #: (…) int, number of patches
    converged: np.ndarray  #: (…) bool: every patch's solves met the tolerance, weighted by its share of the wheel's normal force
    in_contact: np.ndarray  #: (…) bool: the wheel touches its rail
    iterations: np.ndarray  #: (…, 2) int: CG iterations, Gauss–Seidel sweeps (sums over patches)


class DetailedElement:
    """The detailed wheel–rail element of ``n`` coaches with ``n_wheelsets`` wheelsets each
    (module docstring). Holds the warm starts and the fields of the last call.

    track: `rail_env.contact.geometry.Track` (default S1002 on UIC60 1:40); material: `Material`;
    grid: element size [m]; tol: relative change that ends the normal and tangential iterations.
    """

    def __init__(self, n: int, n_wheelsets: int = 4, *, track=None, material: Material | None = None,
                 grid: float = DEFAULT_GRID, margin: float = 0.25, tol: float = 1e-5):
        from rail_env.contact.geometry import Track

        self.n = int(v.in_range("n", n, 1, 100_000))
        self.n_wheelsets = int(v.in_range("n_wheelsets", n_wheelsets, 1, 64))
        self.track = Track() if track is None else track
        self.material = Material() if material is None else material
        self.grid = v.in_range("grid", grid, 1e-4, 5e-3)
        self.margin = v.in_range("margin", margin, 0.05, 2.0)
        self.tol = v.in_range("tol", tol, 1e-12, 1e-2)
        n_w = self.n * self.n_wheelsets * 2
        P, cap = MAX_PATCHES, CAPACITY
        self._side = np.tile(np.array([0, 1], np.int64), self.n * self.n_wheelsets)
        self._meta = [np.zeros((n_w, P, G.N_META)) for _ in range(2)]
        self._np = [np.zeros(n_w, np.int64) for _ in range(2)]
        self._pres = [np.zeros((n_w, P, cap)) for _ in range(2)]
        self._tau = [np.zeros((n_w, P, 2 * cap)) for _ in range(2)]
        self._slip = [np.zeros((n_w, P, cap), bool) for _ in range(2)]
        self._cur = 0
        self._points = np.zeros((n_w, P, G.MAX_POINTS, G.N_POINT))
        self._status = np.zeros(n_w, np.int64)
        self._gaps = np.zeros((n_w, P, cap))
        self._pd = np.zeros((n_w, P, cap))
        self._res = np.zeros((n_w, P, D.N_RES))
        self._out = np.zeros((n_w, N_EOUT))
        self._warm = False
        self._masters, self._built = D.shared_masters(self.grid, self.material, N_AXIS)
        self._n_block = max(1, min(numba.get_num_threads(), n_w))
        W, R, _ = self.track.tables
        one = G.scratch(W, R)
        self._blocks = tuple(np.zeros((self._n_block,) + a.shape, a.dtype) for a in one)

    def reset(self):
        """Forget the warm starts (a new run)."""
        self._warm = False

    def evaluate(self, pose, velocity, mu, *, offsets=None) -> ElementOutput:
        """Detailed contact of every wheel.

        pose: (n, n_ws, 4) wheelset y, z, roll, yaw relative to its track [m, rad];
        velocity: (n, n_ws, 6) forward speed (V + ẋ) [m/s], ẏ, ż [m/s], roll and yaw rates,
        axle rotation rate χ̇ [rad/s]; either may be given per wheel, (n, n_ws, 2, 4) and
        (n, n_ws, 2, 6) (side 0 left): the frame each wheel's profile is fixed in, which differs
        between the wheels of a flexible wheelset; mu: scalar or (n,) friction coefficient; offsets:
        (n, n_ws, 2, 6) wheel and rail profile offsets (ℓ, z, roll) per side, side-local
        (`rail_env.contact._geometry_kernels`), None for the rigid pose.
        Returns an `ElementOutput` (arrays owned by the caller; the fields stay in the element).
        """
        n, nw = self.n, self.n_wheelsets
        pose = _per_wheel(v.finite_array("pose", pose), "pose", n, nw, 4)
        vel = _per_wheel(v.finite_array("velocity", velocity), "velocity", n, nw, 6)
        if np.any(vel[..., 0] <= 0.0):
            raise ValueError("velocity: the forward speed (column 0) must be > 0")
        mu = np.broadcast_to(v.finite_array("mu", mu), (n,))
        if np.any(mu <= 0.0):
            raise ValueError("mu: must be > 0")
        off = np.zeros((n, nw, 2, 6)) if offsets is None else v.finite_array("offsets", offsets,
                                                                               shape=(n, nw, 2, 6))
        n_w = n * nw * 2
        pose_w = np.ascontiguousarray(pose.reshape(n_w, 4))
        vel_w = np.ascontiguousarray(vel.reshape(n_w, 6))
        mu_w = np.ascontiguousarray(np.repeat(mu, nw * 2), dtype=float)
        off_w = np.ascontiguousarray(off.reshape(n_w, 6))
        c, p = self._cur, 1 - self._cur
        W, R, C = self.track.tables
        m = self.material
        element_kernel(W, R, C, pose_w, vel_w, mu_w, off_w, self._side, self.grid, self.margin, self.tol,
                       self.tol, 500, 500, m.nu, m.G, self._masters, self._built, self._blocks,
                       self._n_block, self._meta[c], self._points, self._np[c], self._status, self._gaps,
                       self._pres[c], self._tau[c], self._slip[c], self._pd, self._meta[p], self._np[p],
                       self._pres[p], self._tau[p], self._slip[p], self._warm, self._res, self._out)
        self._warm = True
        self._last = c
        self._cur = p
        o = self._out.reshape(n, nw, 2, N_EOUT)
        return ElementOutput(
            force=o[..., E_FX:E_FZ + 1].copy(), creep_force=o[..., E_TX:E_TZ + 1].copy(),
            moment=o[..., E_MX:E_MZ + 1].copy(), reference=o[..., E_RX:E_RZ + 1].copy(),
            power=o[..., E_P].copy(), max_pressure=o[..., E_PMAX].copy(), normal_force=o[..., E_N].copy(),
            patches=o[..., E_NP].astype(int), converged=o[..., E_CONV] > 0.5,
            in_contact=o[..., E_NP] > 0, iterations=o[..., E_IT_N:E_IT_T + 1].astype(int))

    def fields(self, member: int, wheelset: int, side: int) -> list[dict]:
        """The patches of one wheel at the last call, as the solvers used them: dicts with
        ``pressure``, ``power_density`` (nx, ny) [Pa, W/m²], ``traction`` (2, nx, ny) [Pa],
        ``slip`` (nx, ny) bool, ``x`` (nx,) [m] along the track from the axle, ``lateral``
        (ny,) [m] track-frame y of the grid columns (left positive), ``plane_angle`` [rad],
        ``normal_force`` [N]."""
        c = self._last
        w = (member * self.n_wheelsets + wheelset) * 2 + side
        out = []
        for k in range(int(self._np[c][w])):
            m = self._meta[c][w, k]
            nx, ny = int(m[G.M_NX]), int(m[G.M_NY])
            n = nx * ny
            y = m[G.M_Y0] + m[G.M_DY] * np.arange(ny)
            out.append({
                "pressure": self._pres[c][w, k, :n].reshape(nx, ny).copy(),
                "traction": self._tau[c][w, k, :2 * n].reshape(2, nx, ny).copy(),
                "slip": self._slip[c][w, k, :n].reshape(nx, ny).copy(),
                "power_density": self._pd[w, k, :n].reshape(nx, ny).copy(),
                "x": m[G.M_OX] + m[G.M_X0] + m[G.M_DX] * np.arange(nx),
                "lateral": m[G.M_OY] + y * math.cos(m[G.M_DELTA]),
                "plane_angle": float(m[G.M_DELTA]), "normal_force": float(self._res[w, k, D.R_N])})
        return out
