"""Compiled detailed contact of one wheel and of a wheelset: the patches of
`rail_env.contact._geometry_kernels`, the normal problem of each at the approach its pose gives
(`rail_env.contact.normal`'s BCCG with direct products), the steady-rolling tangential problem
(`rail_env.contact.tangential`'s block Gauss–Seidel), and — for `wheelset_contact` — the
vertical equilibrium and the free-rolling condition, all in one compiled call.

Influence tables: every patch grid is (nx, ny) ≤ (N_AXIS, N_AXIS) elements of hx × hy with
hx = dx/2^lx, hy = dy/2^ly (refinement levels 0…MAX_LEVEL, `_geometry_kernels`). The tables of
a grid are a centred block of the (2N_AXIS − 1)² table of its element size, so one "master"
table per level pair serves every patch; ``masters`` (L, L, 4, 2N − 1, 2N − 1) is filled the
first time a level pair is needed (``built``), then reused by every later call on that grid.
The array is allocated with ``np.zeros``: untouched level pairs occupy no memory.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rail_env.contact import _geometry_kernels as G
from rail_env.contact.hertz import hertz_kernel
from rail_env.contact.influence import table_kernel
from rail_env.contact.kalker import kalker_kernel
from rail_env.contact.normal import SMALL_BOX, _bccg_boxed_direct, _extent, _start
from rail_env.contact.tangential import _gs_windows, _outputs, _prepare, _rigid_slip, contact_box
from rail_env.contact._box import target_windows

#: most elements of one patch grid (direct products cost ∝ elements²: ≈ 0.1 s per solve here)
CAPACITY = 12_000
N_LEVELS = G.MAX_LEVEL + 1

# per-patch results (res[.., k, :])
(R_N, R_APPROACH, R_PMAX, R_IT_N, R_EPS_N, R_FX, R_FY, R_MZ, R_P, R_IT_T, R_EPS_T, R_XI, R_ETA,
 R_PHI, R_DXI, R_DETA, R_DPHI, R_CONV, R_RESOLVED, R_AREA, R_YC) = range(21)
N_RES = 21
# per-wheel results (wres[side, :])
WR_STATUS, WR_NP, WR_FZ, WR_CONV = range(4)
N_WRES = 4
# wheelset results (out[:])
(O_Y, O_Z, O_ROLL, O_YAW, O_CHI, O_IT_EQ, O_IT_FR, O_EQ_OK, O_FR_OK, O_ERR, O_STATUS, O_ROLL0,
 O_Z0) = range(13)
N_OUT = 13
#: consistency of the pose with a load-controlled patch: |δ_pose − δ| below POSE_TOL·δ [-] or
#: POSE_ABS [m] (the piecewise-linear gap of profiles sampled every 20 µm is exact to a few nm)
POSE_TOL = 1e-3
#: solver tolerance of the first iterates of the equilibrium and the free-rolling iteration,
#: whose pose and axle rate are predictions (inexact Newton)
LOOSE_TOL = 1e-3
POSE_ABS = 1e-8
# wheelset status
WS_OK, WS_NO_RIGID_POSE, WS_NO_BALANCE = range(3)


def masters(n_axis: int = G.N_AXIS):
    """Empty master tables and their ``built`` flags for one (grid, material)."""
    m = 2 * n_axis - 1
    return np.zeros((N_LEVELS, N_LEVELS, 4, m, m)), np.zeros((N_LEVELS, N_LEVELS), np.bool_)


#: the master tables per (grid, material, size), shared by every caller in the process
_MASTERS: dict = {}


def shared_masters(grid: float, material, n_axis: int = G.N_AXIS):
    """The process's master tables and ``built`` flags for a grid [m], a `Material` and a table
    size (the most recent few are kept; filled lazily by the kernels)."""
    key = (float(grid), material.E, material.nu, int(n_axis))
    hit = _MASTERS.get(key)
    if hit is None:
        hit = _MASTERS[key] = masters(n_axis)
        while len(_MASTERS) > 4:
            del _MASTERS[next(iter(_MASTERS))]
    return hit


@njit(cache=True)
def _master_cut(M, built, lx, ly, dx, dy, nu, Gm, nx, ny):
    """The (4, 2nx − 1, 2ny − 1) view of the master tables at levels (lx, ly) for an (nx, ny)
    grid, the master filled first if it is not built."""
    n = (M.shape[3] + 1) // 2
    if not built[lx, ly]:
        table_kernel(n, n, dx / 2.0 ** lx, dy / 2.0 ** ly, nu, Gm, M[lx, ly])
        built[lx, ly] = True
    return M[lx, ly, :, n - nx:n + nx - 1, n - ny:n + ny - 1]


@njit(cache=True)
def tables(M, built, lx, ly, dx, dy, nu, Gm, nx, ny):
    """(4, 2nx − 1, 2ny − 1) influence tables (A_n, A_xx, A_yy, A_xy) of an (nx, ny) grid at
    levels (lx, ly) of the base element dx × dy, cut from the master (filled if not built)."""
    out = np.empty((4, 2 * nx - 1, 2 * ny - 1))
    out[:, :, :] = _master_cut(M, built, lx, ly, dx, dy, nu, Gm, nx, ny)
    return out


@njit(cache=True)
def _fifth(gap):
    """The gap value below which lie a fifth of the elements (normal._fifth)."""
    flat = gap.ravel()
    k = flat.size // 5
    return np.partition(flat, k)[k]


@njit(cache=True)
def solve_normal_patch(T, gap, p, approach, force, warm, tol, max_iter):
    """Normal problem of one patch (`normal._bccg`, direct products) at a prescribed approach
    [m], or at a prescribed force [N] if force > 0: p (nx, ny) holds the warm start (warm =
    True) and receives the pressure [Pa]. Returns (force [N], approach [m], iterations, eps,
    resolved)."""
    nx, ny = gap.shape
    dA = T[4, 0, 0] * T[4, 0, 1]
    load = force > 0.0
    if not warm:
        p[:, :] = 0.0
    _start(T[0], gap, p, force, approach, load, dA, 0.0 if warm else _fifth(gap))
    d, it, eps, _, _ = _bccg_boxed_direct(T[0], gap, p, force, approach, load, dA, tol, max_iter,
                                          warm, nx * ny, SMALL_BOX, np.zeros((0, 0)))
    s = 0.0
    for i in range(nx):
        for j in range(ny):
            s += p[i, j]
    rows, cols, _ = _extent(p)
    resolved = not (0 < min(rows, cols) < 5)
    if s == 0.0:
        eps = 0.0  # the pressure vanished (a patch that only just touches): nothing to converge
    return s * dA, d, it, eps, resolved


@njit(cache=True)
def patch_tables(M, built, lx, ly, dx, dy, nu, Gm, nx, ny, hx, hy):
    """`tables` plus a fifth slot holding (hx, hy) in [4, 0, 0:2] (so a patch carries its grid)."""
    out = np.empty((5, 2 * nx - 1, 2 * ny - 1))
    out[:4] = _master_cut(M, built, lx, ly, dx, dy, nu, Gm, nx, ny)  # (one copy, not tables' two)
    out[4, 0, 0] = hx
    out[4, 0, 1] = hy
    return out


@njit(cache=True)
def tangential_setup(T, p, mu, tau, slip, warm):
    """Bound μp, the contact set, the warm start projected onto the bound (zero outside the
    contact, the previous slip area kept), and the Gauss–Seidel windows of the contact's box.
    Returns (bound, contact, kxx, kyy, kxy)."""
    nx, ny = p.shape
    bound = np.empty((nx, ny))
    contact = p > 0.0
    if not warm:
        tau[:, :, :] = 0.0
        slip[:, :] = False
    _prepare(tau, p, contact, mu, slip.copy(), slip, bound)  # tangential.solve_tangential's
    r0, i0, i1, j0, j1 = contact_box(contact, True)
    if i1 == 0:
        e = np.zeros((0, 0))
        return bound, contact, e, e, e
    kxx = target_windows(T[1], nx, ny, i1 - r0, j1 - j0)
    kyy = target_windows(T[2], nx, ny, i1 - r0, j1 - j0)
    kxy = target_windows(T[3], nx, ny, i1 - r0, j1 - j0)
    return bound, contact, kxx, kyy, kxy


@njit(cache=True)
def solve_tangential_patch(T, x, y, bound, contact, kxx, kyy, kxy, tau, slip, xi, eta, phi, V,
                           tol, max_iter, sv, pd, F):
    """Steady rolling (`tangential.solve_tangential` with dt None) on a prepared patch: tau
    (2, nx, ny) the start and the traction [Pa], slip (nx, ny) the start and the slip area;
    sv (2, nx, ny), pd (nx, ny) receive slip velocity [m/s] and power density [W/m²] (or None);
    F (2,) the force [N]. Returns (Mz [N m], P [W], sweeps, eps)."""
    nx, ny = bound.shape
    hx = T[4, 0, 0]
    hy = T[4, 0, 1]
    if kxx.shape[0] == 0:
        F[0] = 0.0
        F[1] = 0.0
        return 0.0, 0.0, 0, 0.0
    Wf = np.empty((2, nx, ny))
    _rigid_slip(Wf, xi, eta, phi, x, y, hx)  # steady rolling: one element of rolling distance
    S = np.zeros((2, nx, ny))
    it, eps = _gs_windows(T[1], T[2], kxx, kyy, kxy, Wf, tau, slip, bound, contact, True, tol,
                          max_iter, 0.7, S)
    Mz, P = _outputs(tau, S, slip, bound, contact, x, y, hx * hy, V / hx, sv, pd, F)
    return Mz, P, it, eps


# ----------------------------------------------------------------------------- one wheel

@njit(cache=True)
def _grid_axes(meta):
    nx = int(meta[G.M_NX])
    ny = int(meta[G.M_NY])
    x = meta[G.M_X0] + meta[G.M_DX] * np.arange(nx)
    y = meta[G.M_Y0] + meta[G.M_DY] * np.arange(ny)
    return nx, ny, x, y


@njit(cache=True)
def wheel_normal(Wt, Rt, Ct, pose, side, off, dx, dy, size_approach, margin, stride, tol, max_iter,
                 nu, Gm, M, built, S, meta, points, gaps, pres, res, prev_shape, load):
    """Patches of one wheel at ``pose`` and the normal problem of each at its approach — or,
    where the wheel has a single patch and load > 0, at the normal force that carries the
    vertical load [N] (res[k, R_APPROACH] then holds the approach that takes, to compare with the
    pose's meta[k, M_APPROACH]); pres (MAX_PATCHES, CAPACITY) holds the warm starts (used where
    patch k has the grid of prev_shape[k] = (nx, ny, lx, ly)) and receives the pressures.
    Returns (status, patches, vertical force Σ N cos δ [N], all converged)."""
    st, n_p = G.wheel_patches(Wt, Rt, Ct, pose, side, off, dx, dy, size_approach, margin, stride,
                              G.MAX_LEVEL, gaps.shape[1], True, S, meta, points, gaps)
    fz = 0.0
    ok = True
    for k in range(n_p):
        m = meta[k]
        nx = int(m[G.M_NX])
        ny = int(m[G.M_NY])
        lx = int(m[G.M_LX])
        ly = int(m[G.M_LY])
        warm = prev_shape[k, 0] == nx and prev_shape[k, 1] == ny and prev_shape[k, 2] == lx \
            and prev_shape[k, 3] == ly
        prev_shape[k, 0] = nx
        prev_shape[k, 1] = ny
        prev_shape[k, 2] = lx
        prev_shape[k, 3] = ly
        T = patch_tables(M, built, lx, ly, dx, dy, nu, Gm, nx, ny, m[G.M_DX], m[G.M_DY])
        g = gaps[k, :nx * ny].reshape((nx, ny))
        p = pres[k, :nx * ny].reshape((nx, ny))
        r = res[k]
        force = load / math.cos(m[G.M_DELTA]) if (load > 0.0 and n_p == 1) else 0.0
        r[R_APPROACH] = m[G.M_APPROACH]
        if m[G.M_APPROACH] <= 0.0 and force <= 0.0:
            p[:, :] = 0.0
            r[R_N] = 0.0
            r[R_IT_N] = 0
            r[R_EPS_N] = 0.0
            r[R_RESOLVED] = 1.0
        else:
            N, d, it, eps, resolved = solve_normal_patch(T, g, p, m[G.M_APPROACH], force, warm, tol,
                                                         max_iter)
            r[R_N] = N
            r[R_APPROACH] = d
            r[R_IT_N] = it
            r[R_EPS_N] = eps
            r[R_RESOLVED] = 1.0 if resolved else 0.0
            ok = ok and eps < tol
        pm = 0.0
        na = 0
        sp = 0.0
        spy = 0.0
        for i in range(nx):
            for j in range(ny):
                pm = max(pm, p[i, j])
                if p[i, j] > 0.0:
                    na += 1
                    sp += p[i, j]
                    spy += p[i, j] * (m[G.M_Y0] + j * m[G.M_DY])
        r[R_PMAX] = pm
        r[R_AREA] = na * m[G.M_DX] * m[G.M_DY]
        r[R_YC] = spy / sp if sp > 0.0 else 0.0  # the pressure centroid across the patch
        fz += r[R_N] * math.cos(m[G.M_DELTA])
    for k in range(n_p, prev_shape.shape[0]):
        prev_shape[k, 0] = -1
    return st, n_p, fz, ok


# ----------------------------------------------------------------------------- wheelset

@njit(cache=True)
def _rigid_roll(Wt, Rt, Ct, y, yaw, stride, S):
    """Roll [rad] at which both wheels of a rigid wheelset at lateral shift y, yaw just touch
    (geometry.rigid_contact_pose): f(roll) = g_left − g_right = 0 by the secant with a bracket
    (Illinois). Returns (roll, z = −g_left, found)."""
    off = np.zeros(6)
    pose = np.array([y, 0.0, 0.0, yaw])

    def f(roll):
        pose[2] = roll
        gl = G.min_gap(Wt, Rt, Ct, pose, 0, off, stride, S)
        gr = G.min_gap(Wt, Rt, Ct, pose, 1, off, stride, S)
        return gl - gr, gl

    a = 0.0
    fa, gla = f(a)
    if not math.isfinite(fa):
        return 0.0, 0.0, False
    if fa == 0.0:
        return 0.0, -gla, True
    # df/droll ≈ the distance between the contact points ≈ 1.5 m: expand from the Newton step
    b = -fa / 1.5
    if abs(b) < 1e-7:
        b = math.copysign(1e-6, b if b != 0.0 else 1.0)
    fb, glb = f(b)
    n = 0
    while fa * fb > 0.0:
        n += 1
        if n > 30 or abs(b) > 0.05 or not math.isfinite(fb):
            return 0.0, 0.0, False
        a, fa = b, fb
        b = 2.0 * b
        fb, glb = f(b)
    if fb == 0.0:
        return b, -glb, True
    side = 0
    for _ in range(60):
        c = b - fb * (b - a) / (fb - fa)
        fc, glc = f(c)
        if not math.isfinite(fc):
            return 0.0, 0.0, False
        if fc * fb < 0.0:
            a, fa = b, fb
            side = 0
        else:
            fa = fa * 0.5 if side == 1 else fa  # Illinois: keep the stale end from stalling
            side = 1
        b, fb, glb = c, fc, glc
        if abs(fb) < 1e-13 or abs(b - a) < 1e-13:
            break
    return b, -glb, True


@njit(cache=True)
def wheelset_kernel(Wt, Rt, Ct, y, yaw, roll_fixed, load, mu, V, M_d, dx, margin, stride,
                    tol, max_iter, solve_t, tol_n, tol_t, nu, Gm, E_star, M, built, ktab, S,
                    meta, points, gaps, pres, tau, slip, sv, pd, res, wres, out):
    """`wheelset_contact` (rail_env.contact.wheelset) in one call.

    y, yaw [m, rad]; roll_fixed: NaN (roll and height from the equilibrium of both wheels at
    ``load`` [N] each) or a roll [rad] held fixed (height from the total 2·load); mu, V [m/s];
    M_d: torque on the axle [N m]; dx: grid [m]; margin, stride: `wheel_patches`; tol: relative
    load and torque tolerance; max_iter: equilibrium iterations; solve_t: also the tangential
    problem at free rolling. Buffers (side first): meta, points, gaps, pres (2, MAX_PATCHES, …),
    tau, sv (2, MAX_PATCHES, 2·CAPACITY), slip (bool), pd (2, MAX_PATCHES, CAPACITY); results
    res (2, MAX_PATCHES, N_RES), wres (2, N_WRES), out (N_OUT,)."""
    ell = Ct[G.C_ELL]
    off = np.zeros(6)
    out[:] = 0.0
    wres[:, :] = 0.0
    fixed = not math.isnan(roll_fixed)
    if fixed:
        pose = np.array([y, 0.0, roll_fixed, yaw])
        gl = G.min_gap(Wt, Rt, Ct, pose, 0, off, stride, S)
        gr = G.min_gap(Wt, Rt, Ct, pose, 1, off, stride, S)
        roll0 = roll_fixed
        z0 = -min(gl, gr)
        found = math.isfinite(z0)
    else:
        roll0, z0, found = _rigid_roll(Wt, Rt, Ct, y, yaw, stride, S)
    out[O_ROLL0] = roll0
    out[O_Z0] = z0
    if not found:
        out[O_STATUS] = WS_NO_RIGID_POSE
        return
    # first press-in from Hertz at each wheel's rigid contact point
    pose = np.array([y, z0, roll0, yaw])
    dz = np.empty(2)
    for s in range(2):
        st, n_p = G.wheel_patches(Wt, Rt, Ct, pose, s, off, dx, dx, 1e-6, margin, stride,
                                  G.MAX_LEVEL, gaps.shape[2], True, S, meta[s], points[s], gaps[s])
        dz[s] = 50e-6
        if n_p > 0:
            q = 0
            for c in range(int(meta[s, 0, G.M_NPTS])):
                if points[s, 0, c, G.P_GAP] < points[s, 0, q, G.P_GAP]:
                    q = c
            pt = points[s, 0, q]
            A = 0.5 * math.cos(pt[G.P_WHEEL_ANGLE]) / pt[G.P_RADIUS]
            B = 0.5 * (pt[G.P_WHEEL_CURV] + pt[G.P_RAIL_CURV])
            cd = math.cos(meta[s, 0, G.M_DELTA])
            if A > 0.0 and B > 0.0:
                dz[s] = hertz_kernel(A, B, load / cd, E_star)[3] / cd
    if fixed:
        dz[0] = dz[1] = 0.5 * (dz[0] + dz[1])
    meta[:, :, G.M_LX] = 0.0  # the first guess's tiny patches set no least levels
    meta[:, :, G.M_LY] = 0.0
    prev_shape = np.full((2, G.MAX_PATCHES, 4), -1.0)
    fz = np.zeros(2)
    n_p = np.zeros(2, np.int64)
    st = np.zeros(2, np.int64)
    # per side: a root of r(Δz), increasing in Δz, kept in a bracket [lo, hi] once both signs
    # were seen; a single patch (free roll) is load-controlled and r = δ_pose − δ (Newton on
    # the approach, first slope cos δ, then the measured one); otherwise r = log(F / target)
    # (a Hertz-like law F ∝ Δz^e, e from the last two iterates)
    lo = np.zeros(2)
    hi = np.full(2, np.inf)
    lo_at = np.zeros(2)  # the other wheel's Δz when each end was recorded
    hi_at = np.zeros(2)
    dz_prev = np.zeros(2)
    r_prev = np.zeros(2)
    mode_prev = np.full(2, -1)
    oy_prev = np.zeros(2)
    dz_good = dz.copy()
    ok_n = True
    it = 0
    conv = False
    err = np.inf
    retries = 0
    for it in range(1, max_iter + 1):
        if fixed:
            pose[1] = z0 - dz[0]
            pose[2] = roll0
        else:
            pose[1] = z0 - 0.5 * (dz[0] + dz[1])
            pose[2] = roll0 + (dz[1] - dz[0]) / (2.0 * ell)
        ok_n = True
        hard = False
        for s in range(2):
            st[s], n_p[s], fz[s], ok = wheel_normal(Wt, Rt, Ct, pose, s, off, dx, dx, 0.0, margin,
                                                    stride, max(tol_n, LOOSE_TOL) if it == 1 else tol_n,
                                                    500, nu, Gm, M, built, S,
                                                    meta[s], points[s], gaps[s], pres[s], res[s],
                                                    prev_shape[s], 0.0 if fixed else load)
            ok_n = ok_n and ok
            hard = hard or st[s] == G.GRID_TOO_LARGE or st[s] == G.TOO_NARROW
        if hard:
            # an overshoot can press a conformal patch (the jump to the flange root) so far in
            # that its grid outgrows the element: step back towards the last good press
            if it == 1 or retries >= 8:
                break  # a grid the element cannot hold even so: the caller names grid_size
            retries += 1
            for s in range(2):
                dz[s] = 0.5 * (dz[s] + dz_good[s])
            continue
        dz_good[:] = dz
        dz_eval = dz.copy()  # the presses this evaluation used (the brackets' reference)
        conv = True
        err = 0.0
        for s in range(1 if fixed else 2):
            mode = 0 if (not fixed and n_p[s] == 1) else 1
            if mode == 0:
                d_s = res[s, 0, R_APPROACH]
                d_p = meta[s, 0, G.M_APPROACH]
                r = d_p - d_s
                # converged: the pose gives the approach that carries the load, to POSE_TOL of
                # it or POSE_ABS (the sampled profiles' interpolation error)
                e_s = abs(r) / max(POSE_TOL * d_s, POSE_ABS)
                err = max(err, tol * e_s)
                done = e_s <= 1.0
            else:
                F = fz[0] + fz[1] if fixed else fz[s]
                target = 2.0 * load if fixed else load
                r = math.log(F / target) if F > 0.0 else -np.inf
                err = max(err, abs(F / target - 1.0))
                done = abs(F / target - 1.0) < tol
            conv = conv and done
            oy = meta[s, 0, G.M_OY] if n_p[s] > 0 else 0.0
            if mode != mode_prev[s] or (mode == 0 and abs(oy - oy_prev[s]) > 1e-3):
                # another kind of residual, or the load-controlled patch moved to another place
                # on the profile (the jump to the flange root): a new bracket
                lo[s] = 0.0
                hi[s] = np.inf
                mode_prev[s] = -1
            if fixed:  # one unknown: the bracket always holds
                lo_at[s] = dz[1 - s]
                hi_at[s] = dz[1 - s]
            if done:
                continue
            # the two wheels are coupled through the roll: a bracket end recorded while the
            # other wheel was pressed differently no longer holds
            other = dz_eval[1 - s]
            if abs(lo_at[s] - other) > 1e-3 * other:
                lo[s] = 0.0
            if abs(hi_at[s] - other) > 1e-3 * other:
                hi[s] = np.inf
            if r < 0.0:
                if dz[s] >= lo[s]:
                    lo[s] = dz[s]
                    lo_at[s] = other
            elif dz[s] <= hi[s]:
                hi[s] = dz[s]
                hi_at[s] = other
            if mode == 0:
                slope = math.cos(meta[s, 0, G.M_DELTA])
                if mode_prev[s] == 0 and dz[s] != dz_prev[s]:
                    measured = (r - r_prev[s]) / (dz[s] - dz_prev[s])
                    if 0.05 * slope < measured < 2.0 * slope:
                        slope = measured
                new = dz[s] - r / slope
            elif not math.isfinite(r):
                new = 2.0 * dz[s] + 1e-6
            else:
                e = 1.5
                if mode_prev[s] == 1 and dz_prev[s] > 0.0 and dz_prev[s] != dz[s] and r != r_prev[s]:
                    e = min(max((r - r_prev[s]) / math.log(dz[s] / dz_prev[s]), 1.0), 3.0)
                new = dz[s] * math.exp(-r / e)
            new = min(max(new, 0.5 * dz[s]), 2.0 * dz[s] + 1e-6)  # no wild steps
            if not (lo[s] < new < hi[s]) and math.isfinite(hi[s]):
                new = 0.5 * (lo[s] + hi[s])
            dz_prev[s] = dz[s]
            r_prev[s] = r
            mode_prev[s] = mode
            oy_prev[s] = oy
            dz[s] = new
        if conv and it > 1:  # the first iteration's solves were loose
            break
        conv = False
        if fixed:
            dz[1] = dz[0]
    out[O_Y] = pose[0]
    out[O_Z] = pose[1]
    out[O_ROLL] = pose[2]
    out[O_YAW] = pose[3]
    out[O_IT_EQ] = it
    out[O_EQ_OK] = 1.0 if conv else 0.0
    out[O_ERR] = err
    for s in range(2):
        wres[s, WR_STATUS] = st[s]
        wres[s, WR_NP] = n_p[s]
        wres[s, WR_FZ] = fz[s]
        wres[s, WR_CONV] = 1.0 if ok_n else 0.0
    chi0 = V / Ct[G.C_R0]
    out[O_CHI] = chi0
    if not solve_t:
        return
    # creepages linear in χ̇: c(χ̇) = c(0) + χ̇ ∂c/∂χ̇ at every patch origin
    vel = np.array([V, 0.0, 0.0, 0.0, 0.0, 0.0])
    origin = np.empty(3)
    n_tot = 0.0
    for s in range(2):
        for k in range(n_p[s]):
            m = meta[s, k]
            r = res[s, k]
            origin[0] = m[G.M_OX]
            origin[1] = m[G.M_OY]
            origin[2] = m[G.M_OZ]
            vel[5] = 0.0
            c0 = G.creepage(pose, vel, Ct[G.C_R0], origin, m[G.M_DELTA])
            vel[5] = 1.0
            c1 = G.creepage(pose, vel, Ct[G.C_R0], origin, m[G.M_DELTA])
            r[R_XI] = c0[0]
            r[R_ETA] = c0[1]
            r[R_PHI] = c0[2]
            r[R_DXI] = c1[0] - c0[0]
            r[R_DETA] = c1[1] - c0[1]
            r[R_DPHI] = c1[2] - c0[2]
            n_tot += r[R_N]
    scale = mu * n_tot * Ct[G.C_R0]
    # the Gauss–Seidel set-up of every patch, once (pressure fixed)
    setups = []
    for s in range(2):
        for k in range(n_p[s]):
            m = meta[s, k]
            nx = int(m[G.M_NX])
            ny = int(m[G.M_NY])
            T = patch_tables(M, built, int(m[G.M_LX]), int(m[G.M_LY]), dx, dx, nu, Gm, nx, ny,
                             m[G.M_DX], m[G.M_DY])
            p = pres[s, k, :nx * ny].reshape((nx, ny))
            tk = tau[s, k, :2 * nx * ny].reshape((2, nx, ny))
            sk = slip[s, k, :nx * ny].reshape((nx, ny))
            bound, contact, kxx, kyy, kxy = tangential_setup(T, p, mu, tk, sk, False)
            setups.append((T, bound, contact, kxx, kyy, kxy))
    if abs(M_d) >= scale:
        out[O_STATUS] = WS_NO_BALANCE
        return
    Fbuf = np.empty(2)

    def torque(chi, tol_k):
        """Σ Fx r − M_d at axle rate chi (tangential solves to tol_k, warm from the last ones)."""
        g = -M_d
        q = 0
        ok = True
        for s in range(2):
            for k in range(n_p[s]):
                m = meta[s, k]
                r = res[s, k]
                T, bound, contact, kxx, kyy, kxy = setups[q]
                q += 1
                nx, ny, x, yy = _grid_axes(m)
                tk = tau[s, k, :2 * nx * ny].reshape((2, nx, ny))
                sk = slip[s, k, :nx * ny].reshape((nx, ny))
                xi = r[R_XI] + chi * r[R_DXI]
                eta = r[R_ETA] + chi * r[R_DETA]
                phi = r[R_PHI] + chi * r[R_DPHI]
                svk = sv[s, k, :2 * nx * ny].reshape((2, nx, ny))
                pdk = pd[s, k, :nx * ny].reshape((nx, ny))
                Mz, P, itt, eps = solve_tangential_patch(T, x, yy, bound, contact, kxx, kyy, kxy,
                                                         tk, sk, xi, eta, phi, V, tol_k, 500, svk,
                                                         pdk, Fbuf)
                r[R_FX] = Fbuf[0]
                r[R_FY] = Fbuf[1]
                r[R_MZ] = Mz
                r[R_P] = P
                r[R_IT_T] = itt
                r[R_EPS_T] = eps
                r[R_CONV] = 1.0 if (eps < tol_t and r[R_EPS_N] < tol_n) else 0.0
                ok = ok and eps < tol_t
                g += Fbuf[0] * m[G.M_RADIUS]
        return g, ok

    # Newton from the linear theory (Kalker: ∂Fx/∂ξ = −G c² C11): its root is the first rate,
    # its slope the first step's; then the secant
    slope = 0.0
    g_lin = -M_d
    for s in range(2):
        for k in range(n_p[s]):
            m = meta[s, k]
            r = res[s, k]
            if r[R_N] <= 0.0:
                continue
            ab = max(min(m[G.M_EXT_X] / max(m[G.M_EXT_Y], 1e-9), 10.0), 0.1)
            C11 = kalker_kernel(ab, ktab)[0]
            # ξ at the pressure centroid: the spin slip −φ y of an off-centre patch adds to it
            K = -Gm * (r[R_AREA] / math.pi) * C11 * m[G.M_RADIUS]
            slope += K * (r[R_DXI] - r[R_DPHI] * r[R_YC])
            g_lin += K * (r[R_XI] - r[R_PHI] * r[R_YC] + chi0 * (r[R_DXI] - r[R_DPHI] * r[R_YC]))
    chi_a = chi0 - g_lin / slope if slope > 0.0 else chi0
    # inexact Newton: the first rate is a prediction, so its solve need not be tight (the
    # Gauss–Seidel sweeps from zero are most of the cost); every later one is solved to tol_t
    g_a, ok_t = torque(chi_a, max(tol_t, LOOSE_TOL))
    n_fr = 1
    lo = -np.inf
    hi = np.inf
    g_lo = 0.0
    g_hi = 0.0
    chi_b = chi_a
    g_b = g_a
    conv_t = False  # the first solve was loose: at least one at tol_t
    while not conv_t and n_fr < 40:
        # the torque grows with χ̇: keep the bracket of the root
        if g_b > 0.0:
            hi, g_hi = chi_b, g_b
        else:
            lo, g_lo = chi_b, g_b
        if n_fr == 1 or chi_b == chi_a or g_b == g_a:
            step = -g_b / slope if slope > 0.0 else 1e-3 * chi0
        else:
            step = -g_b * (chi_b - chi_a) / (g_b - g_a)
        new = chi_b + step
        if not (lo < new < hi):
            if math.isfinite(lo) and math.isfinite(hi):
                new = 0.5 * (lo + hi)
            elif math.isfinite(lo):
                new = lo + 2.0 * abs(step)
            else:
                new = hi - 2.0 * abs(step)
        chi_a, g_a = chi_b, g_b
        chi_b = new
        g_b, ok_t = torque(chi_b, tol_t)
        n_fr += 1
        conv_t = abs(g_b) <= max(tol * scale, 1e-3)
    out[O_CHI] = chi_b
    out[O_IT_FR] = n_fr
    out[O_FR_OK] = 1.0 if (conv_t and ok_t) else 0.0
    _ = (g_lo, g_hi)
