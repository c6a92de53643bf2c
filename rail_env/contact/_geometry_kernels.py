"""Compiled contact geometry: wheel envelope, vertical gap, contact search, contact plane,
interpenetration field and rigid slip of every patch of one wheel (paper §2.3, Fig. 7).

The algorithm is the one documented in `rail_env.contact.geometry` (envelope, gap minima) and
`rail_env.contact.gap` (patches, contact plane, gap field, rigid slip); this module runs it as
numba kernels over the profile tables a `Track` samples once (`Track.tables`):

- wheel table ``W`` (7, m_w), rows `W_S` … `W_ANGLE`: the wheel sampled uniformly in arc length;
- rail table ``R`` (5, m_r), rows `R_L` … `R_CURV`: the inclined, placed rail, side-local;
- constants ``C`` (`C_R0` … `C_TIP`).

Speed: the envelope costs a few trigonometric calls per wheel sample with yaw, and the
S1002/UIC60 tables hold ≈ 7 000 samples each. So a wheel is searched on every `COARSE`-th
sample first; only the windows where the coarse gap comes within the interpenetration depth (plus
the grid's margin) of its minimum are evaluated on every sample, and the patches are built from
those fine windows. With ``stride = 1`` the coarse pass is the fine one (`contact_patches`).

Deformed pose (#16): ``offsets`` (2, 6) per side moves the wheel profile (ℓ, z, roll) about its
tape-circle point and the rail profile (ℓ, z, roll) about its crown, in the side-local frame
(ℓ towards the field side, z up, roll counter-clockwise in (ℓ, z), i.e. lifting the field side:
σ × a roll about the track's x). The envelope is carried into the displaced rail's frame, the
search runs there, and the results (points, plane angle, chord) are carried back.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# wheel table rows
W_S, W_Z, W_R, W_NS, W_NZ, W_CURV, W_ANGLE = range(7)
# rail table rows: side-local ℓ, z; upright profile y; slope angle (side-local); curvature
R_L, R_Z, R_Y, R_ANGLE, R_CURV = range(5)
# constants
C_R0, C_ELL, C_DS, C_WY0, C_WY1, C_RY0, C_RY1, C_RL0, C_RZ0, C_TIP = range(10)
N_CONST = 10

#: coarse search stride [samples] (20 µm samples → 0.16 mm)
COARSE = 8
#: most patches per wheel, most gap minima kept per patch
MAX_PATCHES = 4
MAX_POINTS = 4
#: refinement levels of a patch grid along each axis: grid, grid/2, grid/4, grid/8
MAX_LEVEL = 3
#: fewest cells across the interpenetration region of a patch, in each direction
MIN_CELLS = 5
#: minima of the gap separated by a hump lower than this [m] are one minimum (sampling noise)
PROMINENCE = 1e-7

# wheel status (WheelGeometry.status); > 0: no patches
OK = 0
NO_OVERLAP = 1  # the profiles never overlap laterally: the wheel is off its rail
NO_MINIMUM = 2  # the gap has no interior minimum
AT_EDGE = 3  # the smallest gap lies at the edge of the profiles: climbed over or left the rail
NO_INTERPENETRATION = 4  # neither the pose nor size_approach presses the wheel in
TOO_NARROW = 5  # a patch stays narrower than MIN_CELLS cells at the finest level allowed
GRID_TOO_LARGE = 6  # a patch needs more than the element capacity
STATUS_TEXT = (
    "contact",
    "profiles never overlap laterally: the wheel is off its rail",
    "the gap has no interior minimum (profiles never touch)",
    "the smallest gap lies at the edge of the profiles: the wheel has climbed over the rail or left it (derailment)",
    "no interpenetration: press the wheel in or pass size_approach",
    "a patch is narrower than the minimum number of cells; use a finer grid",
    "a patch grid needs more elements than allowed; use a coarser grid",
)

# patch meta row (PatchGeometry fields)
(M_APPROACH, M_SEPARATION, M_DX, M_DY, M_NX, M_NY, M_DELTA, M_OX, M_OY, M_OZ, M_RADIUS, M_RAIL_Y,
 M_WHEEL_S, M_PLX, M_PLY, M_PLZ, M_PRX, M_PRY, M_PRZ, M_NPTS, M_LX, M_LY, M_X0, M_Y0, M_EXT_X,
 M_EXT_Y, M_DEPTH) = range(27)
N_META = 27
#: most elements along one axis of a patch grid (the size of the kernels' influence tables)
N_AXIS = 256
# contact point row (geometry.ContactPoint fields)
(P_GAP, P_LATERAL, P_HEIGHT, P_X, P_RAIL_Y, P_WHEEL_S, P_ANGLE, P_RADIUS, P_WHEEL_ANGLE,
 P_WHEEL_CURV, P_RAIL_CURV) = range(11)
N_POINT = 11


# ------------------------------------------------------------------------------ envelope

@njit(cache=True)
def frame(pose, side, C):
    """Wheel-circle frame of one side for pose (y, z, roll, yaw): (σ, centre y, centre z,
    f (3), u1 (3), u2 (3), yawed) as a flat tuple; f the axial unit towards the field side, u1
    the unit in the circle plane pointing most downward, u2 = u1 × e_a (geometry.wheel_envelope)."""
    sig = 1.0 if side == 0 else -1.0
    cr = math.cos(pose[2])
    sr = math.sin(pose[2])
    cy = math.cos(pose[3])
    sy = math.sin(pose[3])
    ax, ay, az = -sy * cr, cy * cr, sr  # e_a = Rz(yaw) Rx(roll) e_y
    vx, vy, vz = -az * ax, -az * ay, 1.0 - az * az
    nv = math.sqrt(vx * vx + vy * vy + vz * vz)
    u1x, u1y, u1z = -vx / nv, -vy / nv, -vz / nv
    u2x = u1y * az - u1z * ay
    u2y = u1z * ax - u1x * az
    u2z = u1x * ay - u1y * ax
    return (sig, pose[0], C[C_R0] + pose[1], sig * ax, sig * ay, sig * az, u1x, u1y, u1z,
            u2x, u2y, u2z, pose[3] != 0.0)


@njit(cache=True, inline="always")
def _rotate(l, z, angle, pl, pz):
    """(ℓ, z) turned counter-clockwise by ``angle`` about (pl, pz)."""
    c = math.cos(angle)
    s = math.sin(angle)
    dl = l - pl
    dz = z - pz
    return pl + c * dl - s * dz, pz + s * dl + c * dz


@njit(cache=True, inline="always")
def to_rail_frame(l, z, off, ref_l, ref_z, C):
    """Side-local (ℓ, z) of a wheel point after the wheel offset off[0:3] (about its tape-circle
    point (ref_l, ref_z)), expressed in the frame of the rail displaced by off[3:6]."""
    if off[2] != 0.0:
        l, z = _rotate(l, z, off[2], ref_l, ref_z)
    l += off[0] - off[3]
    z += off[1] - off[4]
    if off[5] != 0.0:
        l, z = _rotate(l, z, -off[5], C[C_RL0], C[C_RZ0])
    return l, z


@njit(cache=True)
def rail_to_local(l, z, off, C):
    """Side-local (ℓ, z) of a point given in the displaced rail's frame (off[3:6] applied)."""
    if off[5] != 0.0:
        l, z = _rotate(l, z, off[5], C[C_RL0], C[C_RZ0])
    return l + off[3], z + off[4]


@njit(cache=True, inline="always")
def _envelope_point(W, C, fr, th0, rab, j, E, n):
    sig, cy0, cz0, fx, fy, fz, u1x, u1y, u1z, u2x, u2y, u2z, yawed = fr
    S = W[W_S, j]
    r = W[W_R, j]
    wd = C[C_ELL] + S
    if not yawed:
        px = 0.0
        py = cy0 + wd * fy + r * u1y
        pz = cz0 + wd * fz + r * u1z
    else:
        # silhouette condition n·e_x = 0 (geometry.wheel_envelope): A cos θ + B sin θ = C, i.e.
        # θ = atan2(B, A) − acos(C/R) = asin(C/R) − atan2(A, B) (B > 0 for |yaw| < π/2); θ is
        # small (≈ tan γ · ψ), so asin, cos and sin are series where that is exact to round-off
        nz = min(W[W_NZ, j], -1e-6)
        cc = min(max(W[W_NS, j] * fx / nz, -0.9), 0.9)
        c = min(max(cc / rab, -1.0), 1.0)
        if abs(c) < 0.02:
            c2 = c * c
            th = c * (1.0 + c2 * (1.0 / 6.0 + c2 * (3.0 / 40.0 + c2 * (5.0 / 112.0 + c2 * 35.0 / 1152.0)))) - th0
        else:
            th = math.asin(c) - th0
        if abs(th) < 0.02:
            t2 = th * th
            cth = 1.0 - t2 * (0.5 - t2 * (1.0 / 24.0 - t2 * (1.0 / 720.0 - t2 / 40320.0)))
            sth = th * (1.0 - t2 * (1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 * (1.0 / 5040.0 - t2 / 362880.0))))
        else:
            cth = math.cos(th)
            sth = math.sin(th)
        rc = r * cth
        rs = r * sth
        px = wd * fx + rc * u1x + rs * u2x
        py = cy0 + wd * fy + rc * u1y + rs * u2y
        pz = cz0 + wd * fz + rc * u1z + rs * u2z
    E[0, n] = sig * py
    E[1, n] = pz
    E[2, n] = px
    E[3, n] = r
    E[4, n] = S
    E[5, n] = j


@njit(cache=True)
def envelope(W, C, fr, off, j0, j1, step, E, e):
    """Envelope points of the wheel samples j0, j0 + step, … < j1 and j1 − 1, stored from
    column e of E (6, ·): rows ℓ, z (side-local, in the displaced rail's frame), x (from the axle
    centre), r, S, sample index. Only the part single-valued in ℓ is kept (near a vertical flange
    back a rolled wheel can fold over): returns (first column, count) of the kept points."""
    sig, cy0, cz0, fx, fy, fz, u1x, u1y, u1z, u2x, u2y, u2z, yawed = fr
    shifted = off[0] != 0.0 or off[1] != 0.0 or off[2] != 0.0 or off[3] != 0.0 \
        or off[4] != 0.0 or off[5] != 0.0
    r0 = C[C_R0]
    ref_l = sig * (cy0 + C[C_ELL] * fy + r0 * u1y)  # the tape-circle point (S = 0, r = r0)
    ref_z = cz0 + C[C_ELL] * fz + r0 * u1z
    rab = math.hypot(u1x, u2x)
    th0 = math.atan2(u1x, u2x)  # atan2(A, B): see _envelope_point
    n = e
    j = j0
    while j < j1:
        _envelope_point(W, C, fr, th0, rab, j, E, n)
        n += 1
        j += step
    if j - step != j1 - 1 and j1 > j0:
        _envelope_point(W, C, fr, th0, rab, j1 - 1, E, n)
        n += 1
    if shifted:  # a loop of its own: the branch inside the main loop would cost 5×
        for k in range(e, n):
            E[0, k], E[1, k] = to_rail_frame(E[0, k], E[1, k], off, ref_l, ref_z, C)
    first = e
    for k in range(e, n - 1):
        if E[0, k + 1] <= E[0, k]:
            first = k + 1
    return first, n - first


@njit(cache=True)
def gap_on_rail(R, E, e0, ne, i0, i1, step, G):
    """Vertical gap (envelope − rail) at the rail samples i0, i0 + step, … < i1 that the envelope
    points E[:, e0:e0+ne] cover (linear in ℓ); G (5, m_r) rows: gap, wheel S, x, r,
    covered (1/0)."""
    k = e0
    last = e0 + ne - 1
    lo = E[0, e0]
    hi = E[0, last]
    for i in range(i0, i1, step):
        l = R[R_L, i]
        if l < lo or l > hi:
            G[4, i] = 0.0
            continue
        while k < last - 1 and E[0, k + 1] < l:
            k += 1
        while k > e0 and E[0, k] > l:
            k -= 1
        d = E[0, k + 1] - E[0, k]
        t = (l - E[0, k]) / d if d > 0.0 else 0.0
        G[0, i] = E[1, k] + t * (E[1, k + 1] - E[1, k]) - R[R_Z, i]
        G[1, i] = E[4, k] + t * (E[4, k + 1] - E[4, k])
        G[2, i] = E[2, k] + t * (E[2, k + 1] - E[2, k])
        G[3, i] = E[3, k] + t * (E[3, k + 1] - E[3, k])
        G[4, i] = 1.0


@njit(cache=True, inline="always")
def _search(a, x):
    """Index k with a[k] ≤ x < a[k + 1] on an ascending array (clamped to [0, n − 2])."""
    lo = 0
    hi = a.size - 1
    if x <= a[0]:
        return 0
    if x >= a[hi]:
        return hi - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if a[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True, inline="always")
def _lin(xs, ys, x):
    """np.interp(x, xs, ys) on an ascending xs (the end values beyond the ends)."""
    n = xs.size
    if x <= xs[0]:
        return ys[0]
    if x >= xs[n - 1]:
        return ys[n - 1]
    k = _search(xs, x)
    d = xs[k + 1] - xs[k]
    t = (x - xs[k]) / d if d > 0.0 else 0.0
    return ys[k] + t * (ys[k + 1] - ys[k])


# ------------------------------------------------------------------------------ minima, points

@njit(cache=True)
def minima(G, i0, i1, ov0, ov1, out):
    """Interior local minima of the gap G[0] on the rail samples [i0, i1) (merged across humps
    lower than PROMINENCE, the lower kept: geometry.local_minima), written to ``out``; ov0, ov1:
    the overlap's first and last + 1 index (its ends are never minima). Returns the count."""
    n = 0
    g = G[0]
    for i in range(max(i0, ov0) + 1, min(i1, ov1) - 1):
        if not (g[i] <= g[i - 1] and g[i] < g[i + 1]):
            continue
        if n > 0:
            j = out[n - 1]
            hump = g[j]
            for q in range(j, i + 1):
                hump = max(hump, g[q])
            if hump - max(g[i], g[j]) < PROMINENCE:
                if g[i] < g[j]:
                    out[n - 1] = i
                continue
        if n < out.size:
            out[n] = i
            n += 1
    return n


@njit(cache=True, inline="always")
def _wheel_at(W, row, S):
    """Wheel table row ``row`` interpolated at S."""
    return _lin(W[W_S], W[row], S)


@njit(cache=True)
def point_at(W, R, C, G, i, out):
    """ContactPoint row of the gap minimum at rail sample i: the vertex of the parabola through
    i − 1, i, i + 1, the fields interpolated there (geometry._point_at), in the displaced rail's
    frame."""
    x0 = R[R_L, i - 1]
    x1 = R[R_L, i]
    x2 = R[R_L, i + 1]
    y0 = G[0, i - 1]
    y1 = G[0, i]
    y2 = G[0, i + 1]
    d01 = (y1 - y0) / (x1 - x0)
    d12 = (y2 - y1) / (x2 - x1)
    a = (d12 - d01) / (x2 - x0)
    if a <= 0.0:
        ls, gs = x1, y1
    else:
        ls = min(max(0.5 * (x0 + x1) - d01 / (2.0 * a), x0), x2)
        gs = y0 + d01 * (ls - x0) + a * (ls - x0) * (ls - x1)
    k = i - 1 if ls < x1 else i
    if k == i and ls >= x2:
        k = i
    t = (ls - R[R_L, k]) / (R[R_L, k + 1] - R[R_L, k])
    S = G[1, k] + t * (G[1, k + 1] - G[1, k])
    S = min(max(S, C[C_WY0]), C[C_WY1])
    out[P_GAP] = min(gs, y1)
    out[P_LATERAL] = ls
    out[P_HEIGHT] = R[R_Z, k] + t * (R[R_Z, k + 1] - R[R_Z, k])
    out[P_X] = G[2, k] + t * (G[2, k + 1] - G[2, k])
    out[P_RAIL_Y] = min(max(R[R_Y, k] + t * (R[R_Y, k + 1] - R[R_Y, k]), C[C_RY0]), C[C_RY1])
    out[P_WHEEL_S] = S
    out[P_ANGLE] = R[R_ANGLE, k] + t * (R[R_ANGLE, k + 1] - R[R_ANGLE, k])
    out[P_RADIUS] = C[C_R0] - _wheel_at(W, W_Z, S)
    out[P_WHEEL_ANGLE] = _wheel_at(W, W_ANGLE, S)
    out[P_WHEEL_CURV] = _wheel_at(W, W_CURV, S)
    out[P_RAIL_CURV] = R[R_CURV, k] + t * (R[R_CURV, k + 1] - R[R_CURV, k])


# ------------------------------------------------------------------------------ scratch

#: most separate windows of the fine search per wheel
MAX_REGIONS = 16


@njit(cache=True)
def scratch(W, R):
    """Work arrays of `wheel_patches` and `min_gap` for these tables: G (5, m_r) gap on the rail
    samples; Ec (6, m_w) coarse envelope; Ef (6, 2 m_w) fine envelopes; minima (64,);
    Z (4, m_r) rail side of the contact plane; P (4, 2 m_w) wheel side; regions (6, MAX_REGIONS)
    (rail window, envelope columns, fine core)."""
    mw = W.shape[1]
    mr = R.shape[1]
    return (np.zeros((5, mr)), np.empty((6, mw + 2)), np.empty((6, 2 * mw + 4)),
            np.empty(64, np.int64), np.empty((4, mr)), np.empty((4, 2 * mw + 4)),
            np.empty((6, MAX_REGIONS), np.int64))


# ------------------------------------------------------------------------------ the search

@njit(cache=True)
def _coarse(W, R, C, pose, side, off, stride, G, Ec):
    """Gap on every ``stride``-th rail sample over the whole overlap. Returns (envelope first
    column, count, overlap start, stop, smallest coarse gap, its index (−1: no overlap))."""
    fr = frame(pose, side, C)
    ec0, nec = envelope(W, C, fr, off, 0, W.shape[1], stride, Ec, 0)
    G[4, :] = 0.0
    if nec < 2:
        return ec0, nec, 0, 0, np.inf, -1
    gap_on_rail(R, Ec, ec0, nec, 0, R.shape[1], stride, G)
    ov0 = -1
    ov1 = 0
    gmin = np.inf
    imin = -1
    for i in range(0, R.shape[1], stride):
        if G[4, i] > 0.0:
            if ov0 < 0:
                ov0 = i
            ov1 = i + 1
            if G[0, i] < gmin:
                gmin = G[0, i]
                imin = i
    if ov0 < 0:
        ov0 = 0
    return ec0, nec, ov0, ov1, gmin, imin


@njit(cache=True)
def _fine(W, R, C, pose, side, off, Ec, ec0, nec, stride, i0, i1, c0, c1, G, Ef, e):
    """Gap on every rail sample of [i0, i1): from the envelope on every wheel sample over the core
    [c0, c1) (± 1 mm), and from the coarse envelope points outside it (where the gap lies well
    above the interpenetration level and only sizes the grid's margin). The envelope points are
    stored from column e of Ef. Returns (first column, count) of them (the coarse ones for
    stride 1)."""
    if stride == 1:
        return ec0, nec
    l_lo = R[R_L, c0] - 1e-3
    l_hi = R[R_L, c1 - 1] + 1e-3
    k0 = ec0
    while k0 < ec0 + nec - 1 and Ec[0, k0 + 1] < l_lo:
        k0 += 1
    k1 = ec0 + nec - 1
    while k1 > ec0 and Ec[0, k1 - 1] > l_hi:
        k1 -= 1
    n = e
    for k in range(ec0, k0):  # coarse points before the core
        for r in range(6):
            Ef[r, n] = Ec[r, k]
        n += 1
    f0, nf = envelope(W, C, frame(pose, side, C), off, int(Ec[5, k0]), int(Ec[5, k1]) + 1, 1, Ef, n)
    if f0 > n:  # the fine part folds over: keep only what follows the fold
        e = f0
    n = f0 + nf
    for k in range(k1 + 1, ec0 + nec):  # coarse points after the core
        for r in range(6):
            Ef[r, n] = Ec[r, k]
        n += 1
    if n - e >= 2:
        gap_on_rail(R, Ef, e, n - e, i0, i1, 1, G)
    return e, n - e


@njit(cache=True)
def min_gap(W, R, C, pose, side, off, stride, S):
    """Smallest vertical gap [m] of one wheel over the overlap (inf: no overlap); with a coarse
    stride refined on every sample around the coarse minima within 1 µm of the smallest."""
    G, Ec, Ef = S[0], S[1], S[2]
    ec0, nec, ov0, ov1, gmin, imin = _coarse(W, R, C, pose, side, off, stride, G, Ec)
    if imin < 0:
        return np.inf
    if stride == 1:
        return gmin
    best = np.inf
    for i in range(ov0, ov1, stride):
        if G[4, i] > 0.0 and G[0, i] < gmin + 1e-6:
            a = max(i - stride, ov0)
            b = min(i + stride + 1, ov1)
            _fine(W, R, C, pose, side, off, Ec, ec0, nec, stride, a, b, a, b, G, Ef, 0)
            for q in range(a, b):
                if G[4, q] > 0.0 and G[0, q] < best:
                    best = G[0, q]
    return best


@njit(cache=True)
def wheel_patches(W, R, C, pose, side, off, dx, dy, size_approach, margin, stride, max_level,
                  capacity, anchored, S, meta, points, gaps):
    """All contact patches of one wheel at ``pose`` (y, z, roll, yaw) [m, rad] (gap.contact_patches).

    side 0/1; off (6,): profile offsets (module docstring); dx, dy: grid element [m] (along an
    axis on which a patch spans fewer than MIN_CELLS cells it is gridded at dx/2, dx/4 … down to
    dx/2^max_level, likewise dy; narrower still, it stays at the finest level — a patch that only
    just touches — and only max_level = 0 reports TOO_NARROW);
    size_approach: sizing depth [m] for a pose that does not interpenetrate (or to size larger
    grids); margin: grid margin (fraction of the patch size, at least two cells); stride: coarse
    stride (1: every sample); capacity: most elements of a patch grid; anchored: the cell centres
    on a lattice anchored at the patch origin (continuous in the pose: the equilibrium and the
    time integration), else centred on the patch's extent; S: `scratch`.
    Outputs: meta (MAX_PATCHES, N_META), points (MAX_PATCHES, MAX_POINTS, N_POINT), gaps
    (MAX_PATCHES, capacity): the gap field of patch k, (nx, ny) in C order, in gaps[k, :nx·ny].
    On input meta[k, M_LX] and meta[k, M_LY] are the least refinement levels of patch k (zero
    them for none). Returns (status, number of patches); patches are ordered along the rail
    towards the field side."""
    G, Ec, Ef, mins, Z, P, reg = S
    ec0, nec, ov0, ov1, gmin_c, imin = _coarse(W, R, C, pose, side, off, stride, G, Ec)
    if imin < 0 or ov1 - ov0 < 3:
        return NO_OVERLAP, 0
    # windows where the fine gap is needed: the coarse gap below the coarse level (+ its
    # interpolation error), grown generously by the grid margin of a patch of that size
    depth_c = max(-gmin_c, size_approach)
    level_c = gmin_c + depth_c + 2e-6
    grow = int(4.0 * max(dx, dy) / C[C_DS]) + 2 * stride + 8
    n_reg = 0
    i = ov0
    while i < ov1:
        if G[4, i] > 0.0 and G[0, i] < level_c:
            a = i
            while i < ov1 and G[4, i] > 0.0 and G[0, i] < level_c:
                i += stride
            pad = int((0.5 + margin) * (i - a)) + grow
            core = int(0.25 * (i - a)) + 2 * stride + 8
            c0 = max(a - core, ov0)
            c1 = min(i + core, ov1)
            a = max(a - pad, ov0)
            b = min(i + pad, ov1)
            if n_reg > 0 and a <= reg[1, n_reg - 1]:
                reg[1, n_reg - 1] = b
                reg[5, n_reg - 1] = c1
            elif n_reg < MAX_REGIONS:
                reg[0, n_reg] = a
                reg[1, n_reg] = b
                reg[4, n_reg] = c0
                reg[5, n_reg] = c1
                n_reg += 1
        else:
            i += stride
    if n_reg == 0:
        return NO_MINIMUM, 0
    # fine gap and minima over the regions
    n_min = 0
    gfine = np.inf
    e = 0
    for q in range(n_reg):
        a = reg[0, q]
        b = reg[1, q]
        e0, ne = _fine(W, R, C, pose, side, off, Ec, ec0, nec, stride, a, b, reg[4, q], reg[5, q], G,
                       Ef, e)
        reg[2, q] = e0
        reg[3, q] = ne
        e = e0 + ne
        for k in range(a, b):
            if G[4, k] > 0.0 and G[0, k] < gfine:
                gfine = G[0, k]
        n_min += minima(G, a, b, ov0, ov1, mins[n_min:])
    if n_min == 0:
        return NO_MINIMUM, 0
    g = G[0]
    g_min = np.inf
    for q in range(n_min):
        g_min = min(g_min, g[mins[q]])
    if gfine < g_min - 1e-9:
        return AT_EDGE, 0
    depth = max(max(-g_min, 0.0), size_approach)
    if depth <= 0.0:
        return NO_INTERPENETRATION, 0
    level = g_min + depth
    n_p = 0
    status = OK
    E = Ec if stride == 1 else Ef
    for q in range(n_reg):
        a0 = reg[0, q]
        b0 = reg[1, q]
        k = a0
        while k < b0 and n_p < MAX_PATCHES:
            if not (G[4, k] > 0.0 and g[k] < level):
                k += 1
                continue
            a = k
            while k < b0 and G[4, k] > 0.0 and g[k] < level:
                k += 1
            b = k
            n_in = 0
            deep = -1
            for m in range(n_min):
                im = mins[m]
                if a <= im < b and n_in < MAX_POINTS:
                    point_at(W, R, C, G, im, points[n_p, n_in])
                    if deep < 0 or points[n_p, n_in, P_GAP] < points[n_p, deep, P_GAP]:
                        deep = n_in
                    n_in += 1
            if n_in == 0:
                continue
            # the rail samples this patch owns: up to the crest of the gap towards the run before
            # and the run after it (a neighbouring patch has its own plane and grid; seen in
            # this patch's plane its interpenetration must not be counted again)
            own0 = a0
            if a > a0:
                c = a - 1
                top = g[c]
                for q2 in range(a - 1, a0 - 1, -1):
                    if G[4, q2] > 0.0 and g[q2] < level:
                        break
                    if g[q2] > top:
                        top = g[q2]
                        c = q2
                own0 = c if q2 > a0 or (G[4, a0] > 0.0 and g[a0] < level) else a0
            own1 = b0
            c = b
            top = g[b] if b < b0 else 0.0
            for q2 in range(b, b0):
                if G[4, q2] > 0.0 and g[q2] < level:
                    own1 = c + 1
                    break
                if g[q2] > top:
                    top = g[q2]
                    c = q2
            st = _patch(R, C, pose, side, off, G, E, reg[2, q], reg[3, q], a, b, own0, own1, ov0,
                        ov1, level, depth, dx, dy, margin, max_level, capacity, anchored, points[n_p, deep],
                        n_in, Z, P, meta[n_p], gaps[n_p])
            if st != OK:
                status = st
                continue
            for m in range(n_in):  # the points back in the side-local frame
                pt = points[n_p, m]
                pt[P_LATERAL], pt[P_HEIGHT] = rail_to_local(pt[P_LATERAL], pt[P_HEIGHT], off, C)
                pt[P_ANGLE] += off[5]
            n_p += 1
    if n_p == 0:
        return (NO_MINIMUM if status == OK else status), 0
    return OK, n_p


@njit(cache=True, inline="always")
def _crossing(R, G, level, i, j):
    """(ℓ, z) where the gap crosses ``level`` between rail samples i and j (linear)."""
    gi = G[0, i]
    gj = G[0, j]
    t = (level - gi) / (gj - gi) if gj != gi else 0.0
    t = min(max(t, 0.0), 1.0)
    return R[R_L, i] + t * (R[R_L, j] - R[R_L, i]), R[R_Z, i] + t * (R[R_Z, j] - R[R_Z, i])


#: gap assigned to grid cells beyond the sampled profiles [m]: no material there, no contact
FAR = 1.0


@njit(cache=True)
def _patch(R, C, pose, side, off, G, E, e0, ne, a, b, w0, w1, ov0, ov1, level, depth, dx, dy,
           margin, max_level, capacity, anchored, deep, n_pts, Z, P, meta, gap):
    """One patch from the run [a, b) of interpenetrating rail samples (gap._patch): contact plane
    from the chord, normal separation on the rail samples of the fine window [w0, w1) around the
    run (the envelope points E[:, e0:e0+ne] over it), the grid sized from the extent of the
    normal interpenetration, the gap field. Returns a status."""
    sig = 1.0 if side == 0 else -1.0
    # Fig. 7: P_L, P_R where the envelope crosses the rail at the current interpenetration
    lo = a - 1 if a > ov0 else a
    hi = b if b < ov1 else b - 1
    if lo < a:
        PLl, PLz = _crossing(R, G, level, lo, a)
    else:
        PLl, PLz = R[R_L, a], R[R_Z, a]
    if hi > b - 1:
        PRl, PRz = _crossing(R, G, level, hi, b - 1)
    else:
        PRl, PRz = R[R_L, b - 1], R[R_Z, b - 1]
    width = math.hypot(PRl - PLl, PRz - PLz)
    alpha = math.atan2(PRz - PLz, PRl - PLl) if width > 1e-9 else deep[P_ANGLE]
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    l0 = deep[P_LATERAL]
    z0 = deep[P_HEIGHT]
    while w0 < w1 and G[4, w0] <= 0.0:
        w0 += 1
    while w1 > w0 and G[4, w1 - 1] <= 0.0:
        w1 -= 1
    # rail side (Z rows: s, h, then g_n, x_c, r on the same samples), monotone part around the origin
    n = w1 - w0
    k0 = 0
    best = np.inf
    for q in range(n):
        rl = R[R_L, w0 + q] - l0
        rz = R[R_Z, w0 + q] - z0
        Z[0, q] = rl * ca + rz * sa
        Z[1, q] = -rl * sa + rz * ca
        if abs(Z[0, q]) < best:
            best = abs(Z[0, q])
            k0 = q
    q0 = k0
    while q0 > 0 and Z[0, q0 - 1] < Z[0, q0]:
        q0 -= 1
    q1 = k0 + 1
    while q1 < n and Z[0, q1] > Z[0, q1 - 1]:
        q1 += 1
    s_r = Z[0, q0:q1]
    # wheel side: the envelope points within the window (± 1 mm), in the plane, kept monotone
    l_lo = R[R_L, w0] - l0 - 1e-3
    l_hi = R[R_L, w1 - 1] - l0 + 1e-3
    m = 0
    for k in range(e0, e0 + ne):
        el = E[0, k] - l0
        if el < l_lo or el > l_hi:
            continue
        ez = E[1, k] - z0
        sv = el * ca + ez * sa
        if m > 0 and sv <= P[0, m - 1]:
            continue
        P[0, m] = sv
        P[1, m] = -el * sa + ez * ca
        P[2, m] = E[2, k]
        P[3, m] = E[3, k]
        m += 1
    if m < 3 or q1 - q0 < 3:
        return NO_MINIMUM
    s_w = P[0, :m]
    # normal separation g_n, the envelope's x_c and radius on the rail's samples
    k = 0  # both s ascending: one walk (np.interp's clamping at the ends)
    for q in range(q0, q1):
        s = Z[0, q]
        while k < m - 2 and P[0, k + 1] < s:
            k += 1
        t = (s - P[0, k]) / (P[0, k + 1] - P[0, k])
        t = min(max(t, 0.0), 1.0)
        Z[1, q] = P[1, k] + t * (P[1, k + 1] - P[1, k]) - Z[1, q]
        Z[2, q] = P[2, k] + t * (P[2, k + 1] - P[2, k])
        Z[3, q] = P[3, k] + t * (P[3, k + 1] - P[3, k])
    gn = Z[1, q0:q1]
    xc = Z[2, q0:q1]
    rr = Z[3, q0:q1]
    nq = q1 - q0
    gn_min = gn.min()
    approach = max(-gn_min, 0.0)
    depth_n = max(approach, depth * ca)
    cut = gn_min + depth_n
    # the run of g_n < cut that holds the origin, else the first one
    k0 -= q0
    if gn[k0] < cut:
        r0 = k0
        while r0 > 0 and gn[r0 - 1] < cut:
            r0 -= 1
    else:
        r0 = 0
        while r0 < nq and not gn[r0] < cut:
            r0 += 1
    r1 = r0
    while r1 < nq and gn[r1] < cut:
        r1 += 1
    gn_min = gn[r0:r1].min()
    approach = max(-gn_min, 0.0)
    # this patch's basin: up to the crests of g_n on either side of its run. Beyond a crest lies
    # a neighbouring patch (the flange root beside the tread), which has its own grid and plane;
    # its cells here are kept out (FAR), or its contact would be counted twice
    c_lo = r0
    while c_lo > 0 and gn[c_lo - 1] >= gn[c_lo]:
        c_lo -= 1
    c_hi = r1 - 1
    while c_hi < nq - 1 and gn[c_hi + 1] >= gn[c_hi]:
        c_hi += 1
    s_crest_lo = s_r[c_lo] if c_lo > 0 else -np.inf
    s_crest_hi = s_r[c_hi] if c_hi < nq - 1 else np.inf
    chi_l = sig * pose[2]
    x_lo = np.inf
    x_hi = -np.inf
    for q in range(r0, r1):
        kx = math.cos(alpha - chi_l) / rr[q]
        hx = math.sqrt(max(2.0 * (gn_min + depth_n - gn[q]) / kx, 0.0))
        x_lo = min(x_lo, xc[q] - hx)
        x_hi = max(x_hi, xc[q] + hx)
    s_lo = s_r[r0]
    s_hi = s_r[r1 - 1]
    ext_x = x_hi - x_lo
    ext_y = s_hi - s_lo
    # levels never below those the caller left in meta (hysteresis: an iteration that flips a
    # patch between two levels would see its solution jump)
    lx = int(meta[M_LX])
    hx = dx / 2.0 ** lx
    while ext_x / hx < MIN_CELLS:
        if lx >= max_level:
            if max_level == 0:
                return TOO_NARROW
            break  # a patch that only just touches: the finest level, flagged by its solution
        lx += 1
        hx *= 0.5
    ly = int(meta[M_LY])
    hy = dy / 2.0 ** ly
    while ext_y / hy < MIN_CELLS:
        if ly >= max_level:
            if max_level == 0:
                return TOO_NARROW
            break
        ly += 1
        hy *= 0.5
    x_org = _lin(s_r, xc, 0.0)
    while True:
        ex = max(margin * ext_x, 2.0 * hx)
        ey = max(margin * ext_y, 2.0 * hy)
        nx = int(math.ceil((x_hi + ex - x_org) / hx)) - int(math.floor((x_lo - ex - x_org) / hx)) + 1
        ny = int(math.ceil((s_hi + ey) / hy)) - int(math.floor((s_lo - ey) / hy)) + 1
        if (nx * ny <= capacity and nx <= N_AXIS and ny <= N_AXIS) or (lx == 0 and ly == 0):
            break
        # over the capacity only because of refinement (a least level the patch has outgrown,
        # or an elongated refined patch): coarsen the axis with more cells
        if (nx >= ny and lx > 0) or ly == 0:
            lx -= 1
            hx *= 2.0
        else:
            ly -= 1
            hy *= 2.0
    if anchored:
        # cell centres on a lattice anchored at the origin (x = k hx, s = m hy): a patch that
        # grows gains cells at its edge instead of shifting all of them, so its solution is
        # continuous in the pose (the vertical equilibrium and the warm starts of a time
        # integration need that)
        x0 = math.floor((x_lo - ex - x_org) / hx) * hx
        s0 = math.floor((s_lo - ey) / hy) * hy
        nx = int(math.ceil((x_hi + ex - x_org) / hx)) - int(round(x0 / hx)) + 1
        ny = int(math.ceil((s_hi + ey) / hy)) - int(round(s0 / hy)) + 1
    else:
        # centred on the patch's extent
        nx = int(math.ceil((ext_x + 2 * ex) / hx))
        ny = int(math.ceil((ext_y + 2 * ey) / hy))
        x0 = 0.5 * (x_lo + x_hi) - x_org - 0.5 * (nx - 1) * hx
        s0 = 0.5 * (s_lo + s_hi) - 0.5 * (ny - 1) * hy
    if nx * ny > capacity or nx > N_AXIS or ny > N_AXIS:
        return GRID_TOO_LARGE
    cos_k = math.cos(alpha - chi_l)
    for j in range(ny):
        ss = s0 + j * hy
        jj = j if sig > 0 else ny - 1 - j
        if ss < s_r[0] or ss > s_r[nq - 1] or ss < s_crest_lo or ss > s_crest_hi:
            for i in range(nx):
                gap[i * ny + jj] = FAR
            continue
        g_s = _lin(s_r, gn, ss) - gn_min
        xc_s = _lin(s_r, xc, ss) - x_org
        kx_s = cos_k / _lin(s_r, rr, ss)
        for i in range(nx):
            xi = x0 + i * hx
            gap[i * ny + jj] = g_s + 0.5 * kx_s * (xi - xc_s) ** 2
    # origin and chord in the side-local frame of the undisplaced rail
    ol, oz = rail_to_local(l0, z0, off, C)
    pll, plz = rail_to_local(PLl, PLz, off, C)
    prl, prz = rail_to_local(PRl, PRz, off, C)
    rl_w = R[R_L, w0:w1]
    x_w = G[2, w0:w1]
    meta[M_APPROACH] = approach
    meta[M_SEPARATION] = max(gn_min, 0.0)
    meta[M_DX] = hx
    meta[M_DY] = hy
    meta[M_NX] = nx
    meta[M_NY] = ny
    meta[M_DELTA] = sig * (alpha + off[5])
    meta[M_OX] = x_org
    meta[M_OY] = sig * ol
    meta[M_OZ] = oz
    meta[M_RADIUS] = _lin(s_r, rr, 0.0)
    meta[M_RAIL_Y] = deep[P_RAIL_Y]
    meta[M_WHEEL_S] = deep[P_WHEEL_S]
    meta[M_PLX] = _lin(rl_w, x_w, PLl)
    meta[M_PLY] = sig * pll
    meta[M_PLZ] = plz
    meta[M_PRX] = _lin(rl_w, x_w, PRl)
    meta[M_PRY] = sig * prl
    meta[M_PRZ] = prz
    meta[M_NPTS] = n_pts
    meta[M_LX] = lx
    meta[M_LY] = ly
    meta[M_X0] = x0
    meta[M_Y0] = s0 if sig > 0 else -(s0 + (ny - 1) * hy)
    meta[M_EXT_X] = ext_x
    meta[M_EXT_Y] = ext_y
    meta[M_DEPTH] = depth_n
    return OK


# ------------------------------------------------------------------------------ rigid slip

@njit(cache=True)
def creepage(pose, vel, r0, origin, delta):
    """(ξ, η, φ) [-, -, 1/m] at a patch origin (3,) [m, track frame] with plane angle δ, for the
    wheelset pose (y, z, roll, yaw) and velocity (V, ẏ, ż, roll rate, yaw rate, χ̇) (gap.py)."""
    V = vel[0]
    cr = math.cos(pose[2])
    sr = math.sin(pose[2])
    cy = math.cos(pose[3])
    sy = math.sin(pose[3])
    ax, ay, az = -sy * cr, cy * cr, sr
    wx = vel[3] * cy + vel[5] * ax
    wy = vel[3] * sy + vel[5] * ay
    wz = vel[4] + vel[5] * az
    dx_ = origin[0]
    dy_ = origin[1] - pose[0]
    dz_ = origin[2] - (r0 + pose[1])
    v0x = V + wy * dz_ - wz * dy_
    v0y = vel[1] + wz * dx_ - wx * dz_
    v0z = vel[2] + wx * dy_ - wy * dx_
    cd = math.cos(delta)
    sd = math.sin(delta)
    xi = v0x / V
    eta = (v0y * cd + v0z * sd) / V
    phi = (-wy * sd + wz * cd) / V
    return xi, eta, phi
