"""The wheel–rail force element, contact="fast" (paper §2.3 as a force element: relative
kinematics of wheel and rail in, forces and torques out).

Geometry: the per-wheel `BranchTable` of rail_env.contact.table (side-local frame, ℓ towards the
field side, σ = +1 left, −1 right), extended with Hertz and Kalker constants
(`wheel_rail_table`). The wheelset pose relative to the track body under it (rails at its top):
u = σ(y − y_t + r0 φ_t), local roll φ_l = σ(φ − φ_t), local yaw ψ_l = σψ, height z − z_t. For
every branch k, following the table's consumer rule with the rotation about the axle centre by
Δφ = φ_l − F_ROLL taken exactly for the point (lever L, radius r), so that the table can be built
at a constant roll (0: every branch then exists along the whole u range, also when the dynamic
roll lags the rigid-contact roll by several mrad at a flange impact):

    u' = u + r sin Δφ − L (1 − cos Δφ)
    gap = F_GAP(u') + (z − z_t) + L sin Δφ + r (1 − cos Δφ) + F_YAW2(u') ψ_l²
    δ_v = −gap  (vertical overlap),  N_v = K_v δ_v^(3/2) (δ_v/δ₁)^e  (Hertz: e = 0; the calibrated
    table: `wheel_rail_table`),  N = N_v / cos γ
    a, b, p0 = (a₁, b₁, p₁) N^(1/3);   normal force on the wheel N (−sin γ, cos γ) in (ℓ, z)

(γ = F_ANGLE, > 0 tilting the normal towards the flange). The normal force's lateral part
−N_v tan γ is the lateral gradient of the potential (2/5) K_v δ_v^(5/2) by the envelope theorem
(g'(u) = −tan γ), the yaw moment 2 N_v F_YAW2 ψ that of the F_YAW2 term, so the normal contact
is conservative to the accuracy of the table. (Differentiating the interpolated table instead is
exactly conservative but amplifies the table's branch switching into spurious force spikes at
flange impacts — measured: 10–30 MN peaks — so the geometric direction is used.) Touching
branches closer on the wheel than ``merge_distance`` describe one patch: only the deeper one is
kept.

Creepages of the wheel relative to the rail at the point (lever L = F_LEVER, radius r), in the
wheel's yawed frame, then into the contact plane:

    ξ = (V + ẋ − σ L ψ̇ − (r + Δr) χ̇ − ẋ_t)/V
    η = [σ(ẏ + r φ̇ − V ψ − ẏ_t) cos γ + (ż + σ L φ̇ − ż_t − σ ℓ φ̇_t) sin γ]/V,   ℓ = L + u
    φ = (−χ̇ sin γ_c + σ ψ̇ cos γ_c)/V

(Δr, γ_c: rolling radius offset and plane angle of the patch centre, X_DR, X_SIN_C/X_COS_C;
from the detailed normal solution on the calibrated table, else 0 and γ)
and the creep law (`creep`) gives (Fx, Fy, Mz, P). Forces act on the wheelset at (0, σL, −r) from
its centre (spin torque −r Fx about the axle), reversed on the track body at the rail head.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rail_env.contact.table import (F_ANGLE, F_GAP, F_ID, F_LEVER, F_RADIUS, F_ROLL, F_VALID, F_YAW2,
                                    INVALID_GAP, N_FIELDS)
from rail_env.mbs.bodies import (apply_rail_reaction, apply_wheel_wrench, contact_compliance, rail_compliance,
                                 rail_frame, ring_apply, ring_prepare, ring_scratch, wheel_frame)
from rail_env.mbs.forces.creep import creep_forces
from rail_env.mbs.forces.wheel_rail_table import (N_FAST_FIELDS, X_A1, X_B1, X_C11, X_C22, X_C23, X_C33, X_COS,
                                                  X_COS_C, X_D1, X_DR, X_EXP, X_KSPIN, X_KV, X_N13, X_P1, X_SIN,
                                                  X_SIN_C)

# per-wheel outputs (n_ws, 2, N_OUT)
(O_FX, O_FY, O_FZ, O_P, O_N, O_YQ, O_PMAX, O_U, O_NCONTACT, O_XI, O_ETA, O_PHI, O_TX, O_TY, O_TZ,
 O_YC) = range(16)
N_OUT = 16
_SIXTH = 1.0 / 6.0
#: relative roll [rad] from which the consumer rule searches the other branches for u' and takes
#: a second fixed-point pass (`_branch_gap_at`)
ROLL_SEARCH = 1e-3
_TWELFTH = 1.0 / 12.0


@njit(cache=True, inline="always")
def _locate(n_u, u0, du, u):
    """Row i0 and weight w of u on the grid (clamped to the table)."""
    # times the reciprocal: 1/du is loop-invariant and hoisted, a division is 4 times the latency
    # on this lookup's dependency chain (the branch scan is latency-bound)
    x = (u - u0) * (1.0 / du)
    i0 = int(math.floor(x))
    if i0 < 0:
        i0 = 0
    elif i0 > n_u - 2:
        i0 = n_u - 2
    w = x - i0
    if w < 0.0:
        w = 0.0
    elif w > 1.0:
        w = 1.0
    return i0, w


@njit(cache=True, inline="always")
def _ok(tab, i0, k):
    return tab[i0, k, F_VALID] > 0.5 and tab[i0 + 1, k, F_VALID] > 0.5 and tab[i0, k, F_ID] == tab[i0 + 1, k, F_ID]


@njit(cache=True, inline="always")
def _f(tab, i0, w, k, f):
    return (1.0 - w) * tab[i0, k, f] + w * tab[i0 + 1, k, f]
@njit(cache=True, inline="always")
def _branch_gap(tab, n_u, u0, du, u, phl, psl, zrel, k):
    """(ok, i1, w1, gap) of branch k at the pose (u, φ_l, ψ_l, z − z_t); table at roll F_ROLL."""
    i0, w0 = _locate(n_u, u0, du, u)
    return _branch_gap_at(tab, n_u, u0, du, i0, w0, u, phl, psl, zrel, k)


@njit(cache=True, inline="always")
def _rolled_u(tab, i, w, k, u, phl):
    """One fixed-point pass for u' from branch k's point on row (i, w): (Δφ, u' = u + r sin Δφ −
    L (1 − cos Δφ)). sin Δφ, 1 − cos Δφ to 4th order (|Δφ| < 0.05: relative error < 1e-9);
    products with the constants' reciprocals, not divisions (the compiler may not rewrite those
    itself)."""
    dph = phl - _f(tab, i, w, k, F_ROLL)
    d2 = dph * dph
    return dph, (u + dph * (1.0 - d2 * _SIXTH) * _f(tab, i, w, k, F_RADIUS)
                 - 0.5 * d2 * (1.0 - d2 * _TWELFTH) * _f(tab, i, w, k, F_LEVER))


@njit(cache=True, inline="always")
def _branch_gap_at(tab, n_u, u0, du, i0, w0, u, phl, psl, zrel, k):
    """`_branch_gap` with u's row i0 and weight w0 given (the same for every branch of a wheel:
    `_scan` locates u once, 8 % of the scan)."""
    # u' by fixed-point passes from branch k's row at u. A relative roll moves the point by r Δφ:
    # 2.8 mm at the 6 mrad a flange rolls the ring track's rail by, so a branch can exist at u'
    # and not at u (the flange ahead of its start: the flanging wheel found no contact for 5 ms,
    # fell through the rail and met it with 1 MN), and its radius differs from the tread's by
    # ~20 mm. So beyond |Δφ| ≥ ROLL_SEARCH the first pass may start from another branch's row
    # and a second pass from k's own row at u' follows (gap error < 10 µm to 8 mrad, where one
    # pass from the tread's row erred by 0.2-0.3 mm; tests/mbs/test_wheel_rail_calibration.py).
    # Below it the single pass of the table's rule (error second order in Δφ, < 0.5 µm at
    # 2 mrad): the rigid coach's element keeps its cost (the search and the second pass
    # everywhere cost it 22 %, measured).
    kr = k
    if not _ok(tab, i0, k):
        # (the row's roll where k is invalid only gates the search: the default table's is 0)
        if abs(phl - tab[i0, k, F_ROLL]) < ROLL_SEARCH:
            return False, 0, 0.0, INVALID_GAP
        kr = -1
        for j in range(tab.shape[1]):
            if _ok(tab, i0, j):
                kr = j
                break
        if kr < 0:
            return False, 0, 0.0, INVALID_GAP
    dph, up = _rolled_u(tab, i0, w0, kr, u, phl)
    i1, w1 = _locate(n_u, u0, du, up)
    if not _ok(tab, i1, k):
        return False, 0, 0.0, INVALID_GAP
    if abs(dph) >= ROLL_SEARCH:
        up = _rolled_u(tab, i1, w1, k, u, phl)[1]
        i1, w1 = _locate(n_u, u0, du, up)
        if not _ok(tab, i1, k):
            return False, 0, 0.0, INVALID_GAP
    # sin Δφ, 1 − cos Δφ to 4th order as in `_rolled_u`
    dph = phl - _f(tab, i1, w1, k, F_ROLL)
    d2 = dph * dph
    gap = (_f(tab, i1, w1, k, F_GAP) + zrel + dph * (1.0 - d2 * _SIXTH) * _f(tab, i1, w1, k, F_LEVER)
           + 0.5 * d2 * (1.0 - d2 * _TWELFTH) * _f(tab, i1, w1, k, F_RADIUS)
           + _f(tab, i1, w1, k, F_YAW2) * psl * psl)
    return True, i1, w1, gap


@njit(cache=True, inline="always")
def _law(tab, i1, w1, k, dv):
    """((δ_v/δ₁)^e, (δ_v/δ₁)^(e/3), e): the factor of the calibrated normal law on Hertz'
    K_v δ_v^1.5, its cube root (for N^(1/3)), and e — one logarithm and one exponential for both."""
    e = _f(tab, i1, w1, k, X_EXP)
    if e == 0.0:
        return 1.0, 1.0, 0.0
    t3 = math.exp(e * math.log(dv / _f(tab, i1, w1, k, X_D1)) * (1.0 / 3.0))
    return t3 * t3 * t3, t3, e


@njit(cache=True, inline="always")
def _scan(tab, u0, du, u, phl, psl, zrel, b):
    """Gap, lever, row and weight of every branch into b (n_branch, 4) (INVALID_GAP where none)."""
    i0, w0 = _locate(tab.shape[0], u0, du, u)
    for k in range(tab.shape[1]):
        ok, i1, w1, gk = _branch_gap_at(tab, tab.shape[0], u0, du, i0, w0, u, phl, psl, zrel, k)
        b[k, 0] = gk if ok else INVALID_GAP
        b[k, 1] = _f(tab, i1, w1, k, F_LEVER) if ok else 0.0
        b[k, 2] = i1
        b[k, 3] = w1


@njit(cache=True, inline="always")
def _merged(b, k, dist):
    """Branch k lies within ``dist`` [m] of a deeper touching branch: both describe one patch
    (two minima of one gap curve close to merging), so only the deeper one is kept. This keeps
    the potential continuous when a branch ends while in contact (b[:, 0] gaps, b[:, 1] levers)."""
    for j in range(b.shape[0]):
        if j != k and b[j, 0] < 0.0 and abs(b[j, 1] - b[k, 1]) < dist:
            if b[j, 0] < b[k, 0] or (b[j, 0] == b[k, 0] and j < k):
                return True
    return False


@njit(cache=True)
def min_gap(tab, u0, du, u, phl, psl, zrel):
    """Smallest gap [m] over the branches of one wheel at the pose (INVALID_GAP if none)."""
    g = INVALID_GAP
    for k in range(tab.shape[1]):
        ok, i1, w1, gk = _branch_gap(tab, tab.shape[0], u0, du, u, phl, psl, zrel, k)
        if ok and gk < g:
            g = gk
    return g


@njit(cache=True)
def vertical_load(tab, u0, du, u, phl, psl, zrel, merge):
    """Σ_k K_v δ_k^(3/2) over the patches of one wheel at the pose [N]."""
    b = np.zeros((tab.shape[1], 4))
    _scan(tab, u0, du, u, phl, psl, zrel, b)
    f = 0.0
    for k in range(tab.shape[1]):
        if b[k, 0] < 0.0 and not _merged(b, k, merge):
            ok, i1, w1, gk = _branch_gap(tab, tab.shape[0], u0, du, u, phl, psl, zrel, k)
            f += _f(tab, i1, w1, k, X_KV) * (-gk) ** 1.5 * _law(tab, i1, w1, k, -gk)[0]
    return f


@njit(cache=True, inline="always")
def side_pose(sig, r0, ws, tr):
    """Stage "pose", one side (σ = ±1): the side-local (u, φ_l, ψ_l, z − z_t) of the table from
    the wheel's frame ws = (y, z, φ, ψ) and the rail's tr = (y_t, z_t, φ_t) (`bodies.wheel_frame`,
    `bodies.rail_frame`)."""
    yw, zw, phiw, psiw = ws
    yt, zt, phit = tr
    return sig * (yw - yt + r0 * phit), sig * (phiw - phit), sig * psiw, zw - zt


@njit(cache=True, inline="always")
def series_overlap(tab, i1, w1, k, dv0, cv):
    """The Hertz overlap δ_v of branch k when a compliance cv [m/N] (per unit vertical force N_v)
    lies in series with it (a flexible body's static correction): δ_v + cv N_v(δ_v) = δ_v0 by
    Newton from δ_v0 — g(δ) = δ + cv N_v(δ) − δ_v0 is increasing and convex, so the iterates
    fall monotonically onto the root (to 1e-13 δ_v0, a handful of steps)."""
    kv = _f(tab, i1, w1, k, X_KV)
    dv = dv0
    for _ in range(30):
        tl, _, el = _law(tab, i1, w1, k, dv)
        nv = kv * dv * math.sqrt(dv) * tl
        step = (dv + cv * nv - dv0) / (1.0 + cv * (1.5 + el) * nv / dv)
        dv -= step
        if step < 1e-13 * dv0:
            break
    return dv


@njit(cache=True, inline="always")
def _flexible_overlap(A, q, tab, i1, w1, k, i, s, sig, L, ell, r, ca, sa, dv):
    """The Hertz overlap of a patch at (σL, −r) with normal (−σ sin γ, cos γ) on a flexible wheel
    or rail: the static correction's displacement d_n along the normal lowers the vertical
    overlap by d_n/cos γ, and its compliance c_n per unit N = N_v/cos γ — the wheel's
    (`bodies.contact_compliance`) plus the rail's at (σℓ, 0) (`bodies.rail_compliance`) — lies in
    series as c_n/cos²γ per unit N_v. Returns (δ_v, c_v): the overlap (dv itself for rigid bodies;
    ≤ 0: no contact) and the series compliance per unit N_v [m/N] (0 for rigid bodies)."""
    cn, dn = contact_compliance(A, i, s, sig * L, -r, -sig * sa, ca)
    cr, dr = rail_compliance(A, q, i, s, sig * ell, 0.0, -sig * sa, ca)
    cn += cr
    if cn <= 0.0:
        return dv, 0.0
    cv = cn / (ca * ca)
    # the rail surface displaced along the normal (towards the wheel: deeper) by the other
    # wheels' loads through the rail's cut modes
    dv0 = dv - (dn - dr) / ca
    if dv0 <= 0.0:
        return 0.0, cv
    return series_overlap(tab, i1, w1, k, dv0, cv), cv


@njit(cache=True, inline="always")
def normal_contact(tab, i1, w1, k, dv):
    """Stage "normal": (N_v, N, a, b, p0) of branch k at the vertical overlap dv [m] (module
    docstring: the calibrated Hertz law on the table's constants)."""
    ca = _f(tab, i1, w1, k, X_COS)
    sdv = math.sqrt(dv)
    tl, tl3, el = _law(tab, i1, w1, k, dv)
    Nv = _f(tab, i1, w1, k, X_KV) * dv * sdv * tl
    N = Nv / ca
    n13 = _f(tab, i1, w1, k, X_N13) * sdv * tl3
    return (Nv, N, _f(tab, i1, w1, k, X_A1) * n13, _f(tab, i1, w1, k, X_B1) * n13,
            _f(tab, i1, w1, k, X_P1) * n13)


@njit(cache=True, inline="always")
def creepages(tab, i1, w1, k, sig, V, wv, L, ell, r, ca, sa, psiw, tv):
    """Stage "creepage": (ξ, η, φ) of the wheel relative to the rail at the point of branch k
    (lever L, ℓ = L + u on the rail; module docstring), at the patch centre's rolling radius and
    plane angle; wv = (ẋ, ẏ, ż, φ̇, χ̇, ψ̇) of the wheel's frame, tv = (ẋ_t, ẏ_t, ż_t, φ̇_t) of the rail's."""
    chid, psid = wv[4], wv[5]
    xtd, ytd, ztd, phitd = tv
    vx = V + wv[0] - sig * L * psid - (r + _f(tab, i1, w1, k, X_DR)) * chid - xtd
    vy = wv[1] + r * wv[3] - V * psiw - ytd
    vz = wv[2] + sig * L * wv[3] - ztd - sig * ell * phitd
    xi = vx / V
    eta = (sig * vy * ca + vz * sa) / V
    phi = (-chid * _f(tab, i1, w1, k, X_SIN_C) + sig * psid * _f(tab, i1, w1, k, X_COS_C)) / V
    return xi, eta, phi


@njit(cache=True, inline="always")
def creep_law(A, tab, i1, w1, k, a, b, xi, eta, phi, N, mu, V, sa):
    """Stage "creep law": (Fx, Fy, Mz, P) in the contact frame (`creep.creep_forces`)."""
    return creep_forces(A.wr_creep, a, b, xi, eta, phi, N, mu, A.wr_G, _f(tab, i1, w1, k, X_C11),
                        _f(tab, i1, w1, k, X_C22), _f(tab, i1, w1, k, X_C23), _f(tab, i1, w1, k, X_C33), V,
                        A.wr_fastsim, _f(tab, i1, w1, k, X_KSPIN), sa)


@njit(cache=True, inline="always")
def assemble(A, Q, i, s, sig, L, ell, r, ca, sa, psiw, N, Fx, Fy, Mz, yaw_moment, q, rs):
    """Stage "assembly": the patch's forces from the contact frame to side-local (ℓ, z) to the
    track frame (tangential part yawed by ψ), applied to wheel s of wheelset i at (0, σL, −r) from
    its centre and, reversed, to the rail at (σℓ, 0) from the track body's reference
    (`bodies.apply_wheel_wrench`, `bodies.apply_rail_reaction`). Returns the track-frame force
    (fx, fy, fz) on the wheel. The normal force N (−sin γ, cos γ) has the lateral part
    −N_v tan γ = N_v g'(u)."""
    fl = -N * sa + Fy * ca
    fz = N * ca + Fy * sa
    fy = sig * fl + psiw * Fx
    fx = Fx - psiw * sig * Fy * ca
    lev = sig * L
    apply_wheel_wrench(A, Q, i, s, 0.0, lev, -r, fx, fy, fz, lev * fz + r * fy, -r * fx - Mz * sa,
                       -lev * fx + sig * Mz * ca + yaw_moment)
    apply_rail_reaction(A, Q, i, s, sig * ell, 0.0, fx, fy, fz, q, rs)
    return fx, fy, fz


@njit(cache=True, inline="always")
def wheel_rail_forces(A, q, v, V, mu, Q, out, branch_out, scr, rs):
    """Add the wheel–rail forces of all wheelsets into Q (n_q,).

    V: running speed [m/s]; mu: friction coefficient [-]. Writes per wheel (n_ws, 2, N_OUT) into ``out``: force of the rail on
    the wheel in the track frame [N], frictional power [W], normal force [N], Y/Q [-], peak
    pressure [Pa], u [m], number of touching patches, creepages of the heaviest patch, the creep
    (tangential) force on the wheel in the track frame [N], the lateral position of the heaviest
    patch in the track frame (from the centre line, y left) [m]; per branch
    (n_ws, 2, n_branch, 4): N [N], a, b [m], p0 [Pa] into ``branch_out``; scr (n_branch, 4)
    scratch; rs the ring track's scratch (`bodies.ring_scratch`; `bodies.ring_prepare` has run,
    and `bodies.ring_apply` maps the rails' loads after: `contact_forces`). Stages per wheel:
    pose, geometry (the branches' gaps), then per touching patch normal, creepage, creep law,
    assembly.
    """
    tab = A.wr_table
    nb = tab.shape[1]
    for i in range(A.wr_ws.shape[0]):
        for s in range(2):
            sig = 1.0 if s == 0 else -1.0
            ws, wv = wheel_frame(A, q, v, i, s)
            tr, tv = rail_frame(A, q, v, i, s, rs)
            psiw = ws[3]
            u, phl, psl, zrel = side_pose(sig, A.wr_r0, ws, tr)
            fx_t = 0.0
            fy_t = 0.0
            fz_t = 0.0
            p_t = 0.0
            n_t = 0.0
            pmax = 0.0
            ncont = 0.0
            nbest = 0.0
            xib, etab, phib = 0.0, 0.0, 0.0
            ycb = 0.0
            tx_t, ty_t, tz_t = 0.0, 0.0, 0.0
            _scan(tab, A.wr_u0, A.wr_du, u, phl, psl, zrel, scr)  # geometry: gaps and levers of all branches
            for k in range(nb):
                for c in range(4):
                    branch_out[i, s, k, c] = 0.0
                if scr[k, 0] >= 0.0 or _merged(scr, k, A.wr_merge):
                    continue
                i1 = int(scr[k, 2])
                w1 = scr[k, 3]
                dv = -scr[k, 0]
                r = _f(tab, i1, w1, k, F_RADIUS)
                L = scr[k, 1]
                ca = _f(tab, i1, w1, k, X_COS)
                sa = _f(tab, i1, w1, k, X_SIN)
                ell = L + u
                if A.ws_mdof[i] >= 0 or A.rt_dof >= 0:  # a flexible wheel's or rail's static correction
                    dv = _flexible_overlap(A, q, tab, i1, w1, k, i, s, sig, L, ell, r, ca, sa, dv)[0]
                    if dv <= 0.0:
                        continue
                Nv, N, a, b, p0 = normal_contact(tab, i1, w1, k, dv)
                xi, eta, phi = creepages(tab, i1, w1, k, sig, V, wv, L, ell, r, ca, sa, psiw, tv)
                Fx, Fy, Mz, P = creep_law(A, tab, i1, w1, k, a, b, xi, eta, phi, N, mu, V, sa)
                fx, fy, fz = assemble(A, Q, i, s, sig, L, ell, r, ca, sa, psiw, N, Fx, Fy, Mz,
                                      2.0 * Nv * _f(tab, i1, w1, k, F_YAW2) * psiw, q, rs)
                fx_t += fx
                tx_t += fx
                ty_t += sig * Fy * ca + psiw * Fx
                tz_t += Fy * sa
                fy_t += fy
                fz_t += fz
                p_t += P
                n_t += N
                ncont += 1.0
                if p0 > pmax:
                    pmax = p0
                if N > nbest:
                    nbest = N
                    xib, etab, phib = xi, eta, phi
                    ycb = tr[0] + sig * ell  # the patch on the rail head, track frame
                branch_out[i, s, k, 0] = N
                branch_out[i, s, k, 1] = a
                branch_out[i, s, k, 2] = b
                branch_out[i, s, k, 3] = p0
            o = out[i, s]
            o[O_FX] = fx_t
            o[O_FY] = fy_t
            o[O_FZ] = fz_t
            o[O_P] = p_t
            o[O_N] = n_t
            o[O_YQ] = (-sig * fy_t) / fz_t if fz_t > 1.0 else 0.0
            o[O_PMAX] = pmax
            o[O_U] = u
            o[O_NCONTACT] = ncont
            o[O_XI] = xib
            o[O_ETA] = etab
            o[O_PHI] = phib
            o[O_TX] = tx_t
            o[O_TY] = ty_t
            o[O_TZ] = tz_t
            o[O_YC] = ycb


@njit(cache=True, inline="always")
def contact_forces(A, q, v, V, mu, Q, out, branch_out, scr, rs):
    """`wheel_rail_forces` with a ring track's stages around it: its rail coordinates before
    (`bodies.ring_prepare`) and the rails' loads to its modes after (`bodies.ring_apply`); each
    is a no-op without a ring track. (Kept out of the wheel loop: inside it, the ring's calls
    cost the rigid coach's element 5 % by their mere presence: 1.61 against 1.53 µs, measured.)"""
    ring_prepare(A, q, v, rs)
    wheel_rail_forces(A, q, v, V, mu, Q, out, branch_out, scr, rs)
    ring_apply(A, rs, q, Q)


@njit(cache=True)
def generalised_forces(A, Y, speed, mu, Q, W):
    """The fast element alone for a batch: its generalised forces Q (N, n_q) and per-wheel
    outputs W (N, n_ws, 2, N_OUT) at the states Y (N, n_y), speeds (N,) [m/s] and friction
    coefficients mu (N,) [-] (what the multirate coupling subtracts from the detailed element's)."""
    n_q = A.n_q
    nb = A.wr_table.shape[1]
    branch = np.zeros((A.wr_ws.shape[0], 2, nb, 4))
    scr = np.zeros((nb, 4))
    rs = ring_scratch(A)
    for m in range(Y.shape[0]):
        Q[m, :] = 0.0
        contact_forces(A, Y[m, :n_q], Y[m, n_q:2 * n_q], speed[m], mu[m], Q[m], W[m], branch, scr, rs)


def crown_loads(A, W):
    """The wheels' loads on a ring track's rails from the element's per-wheel outputs W (...,
    n_ws, 2, N_OUT): (loads (..., n_ws, 2, 4) — F_x, F_y, F_z [N] and M_x [N m] about the crown,
    track frame: the reaction of the force on the wheel, at the heaviest patch's lateral position
    O_YC at crown height, as `bodies.apply_rail_reaction` applies it — and that position from the
    crown (..., n_ws, 2) [m], 0 off contact)."""
    lever = np.where(W[..., O_FZ] > 0.0, W[..., O_YC] - A.rt_crown, 0.0)
    F = -W[..., O_FX:O_FZ + 1]
    return np.concatenate([F, (lever * F[..., 2])[..., None]], axis=-1), lever


@njit(cache=True)
def wheel_rail_energy(A, q):
    """Normal-contact potential K_v δ_v^(5/2) (δ_v/δ₁)^e / (5/2 + e) (Hertz: e = 0) summed over
    the touching patches [J], plus ½ c_v N_v² of a compliance in series (`series_overlap`)."""
    tab = A.wr_table
    n_u = tab.shape[0]
    nb = tab.shape[1]
    b = np.zeros((nb, 4))
    rs = ring_scratch(A)
    ring_prepare(A, q, q, rs)
    e = 0.0
    for i in range(A.wr_ws.shape[0]):
        for s in range(2):
            ws = wheel_frame(A, q, q, i, s)[0]  # (poses only)
            tr = rail_frame(A, q, q, i, s, rs)[0]
            u, phl, psl, zrel = side_pose(1.0 if s == 0 else -1.0, A.wr_r0, ws, tr)
            _scan(tab, A.wr_u0, A.wr_du, u, phl, psl, zrel, b)
            for k in range(nb):
                if b[k, 0] < 0.0 and not _merged(b, k, A.wr_merge):
                    ok, i1, w1, gap = _branch_gap(tab, n_u, A.wr_u0, A.wr_du, u, phl, psl, zrel, k)
                    dv = -gap
                    cv = 0.0
                    if A.ws_mdof[i] >= 0 or A.rt_dof >= 0:  # the static correction's series compliance stores ½ c_v N_v²
                        lev = _f(tab, i1, w1, k, F_LEVER)
                        dv, cv = _flexible_overlap(A, q, tab, i1, w1, k, i, s, 1.0 - 2.0 * s, lev, lev + u,
                                                   _f(tab, i1, w1, k, F_RADIUS), _f(tab, i1, w1, k, X_COS),
                                                   _f(tab, i1, w1, k, X_SIN), dv)
                        if dv <= 0.0:
                            continue
                    tl, _, el = _law(tab, i1, w1, k, dv)
                    kv = _f(tab, i1, w1, k, X_KV)
                    e += kv * dv ** 2.5 * tl / (2.5 + el)
                    if cv > 0.0:
                        nv = kv * dv ** 1.5 * tl
                        e += 0.5 * cv * nv * nv
    return e


def synthetic_table(conicity=0.05, flange_clearance=0.007, flange_angle=math.radians(70.0),
                    r0=0.46, b0=0.75, u_range=0.02, du=2.5e-4, approach_60kN=80e-6,
                    semi_axis_60kN=6e-3, kalker=(4.0, 4.0, 1.5, 1.0)):
    """A simple analytic table in the fast layout (a coned tread and a straight flange), for tests
    and development: tread gap −γu, angle γ, radius r0 + γu, lever b0; flange touching at
    u = ``flange_clearance`` with angle ``flange_angle``, gap (clearance − u) tan γ_f, valid while
    < 10 mm. Roll and yaw terms zero; fixed Hertz and Kalker constants of the right order for
    S1002/UIC60 (approach 80 µm, semi-axes 6 × 7.2 mm at 60 kN). Returns (table, u0, du)."""
    from rail_env.contact.table import F_Y_WHEEL

    delta1 = approach_60kN / 60e3 ** (2.0 / 3.0)
    a1 = semi_axis_60kN / 60e3 ** (1.0 / 3.0)
    u = np.arange(-u_range, u_range + 0.5 * du, du)
    tab = np.zeros((u.size, 2, N_FAST_FIELDS))
    g_f = (flange_clearance - u) * math.tan(flange_angle)
    for k, (gap, ang, lever, r, valid) in enumerate((
        (-conicity * u, np.full_like(u, conicity), np.full_like(u, b0), r0 + conicity * u, np.ones_like(u)),
        (g_f, np.full_like(u, flange_angle), np.full_like(u, b0 - 0.035), r0 + 0.02 + 0 * u, (g_f < 0.01) * 1.0),
    )):
        ca = np.cos(ang)
        tab[:, k, F_GAP] = np.where(valid > 0.5, gap, INVALID_GAP)
        tab[:, k, F_ANGLE] = ang
        tab[:, k, F_LEVER] = lever
        tab[:, k, F_RADIUS] = r
        tab[:, k, F_Y_WHEEL] = -0.035 * k
        tab[:, k, F_ID] = k
        tab[:, k, X_KV] = ca ** 2.5 / delta1 ** 1.5
        tab[:, k, X_A1] = a1
        tab[:, k, X_B1] = 1.2 * a1
        tab[:, k, X_P1] = 1.5 / (math.pi * 1.2 * a1 * a1)
        tab[:, k, X_C11], tab[:, k, X_C22], tab[:, k, X_C23], tab[:, k, X_C33] = kalker
        tab[:, k, X_COS], tab[:, k, X_SIN] = ca, np.sin(ang)
        tab[:, k, X_COS_C], tab[:, k, X_SIN_C] = ca, np.sin(ang)
        tab[:, k, X_D1] = 1.0
        tab[:, k, X_N13] = (tab[:, k, X_KV] / ca) ** (1.0 / 3.0)
        tab[:, k, X_KSPIN] = 1.0 + 6.3 * (1.0 - math.exp(-1.0 / 1.2))
        tab[:, k, F_VALID] = valid
    return tab, float(u[0]), float(du)
