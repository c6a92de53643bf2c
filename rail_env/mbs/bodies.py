"""Body types of the multibody model and their (linearised) point kinematics.

Every body is described relative to its nominal position in a reference frame that moves along
the track with the running speed V(t) (x along the track, y left, z up; docs/architecture.md §2). Rotations are
small (hunting: mrad), so a point at body offset a moves by u + θ × a (first order), and a force
F applied there contributes F to the translational and a × F to the rotational generalised
forces — the transpose of the same map, so the linear elements are energy-consistent.

Body kinds (generalised coordinates, in this order):

- ``RIGID6``  x, y, z, φ (roll), θ (pitch), ψ (yaw) — carbody, bogie frames.
- ``WHEELSET`` x, y, z, φ, χ, ψ — χ is the overturning (spin) angle; the axle-fixed frame 𝒜 of
  paper Fig. 3 has all motions but χ, so points on the axle (axleboxes) and the contact
  geometry move with (φ, 0, ψ). Rolling forward, χ̇ = +V/r0.
- ``BOLSTER`` ψ only, absolute yaw; it moves with its parent carbody otherwise (paper §2: the
  bolster performs only yaw motions relative to the carbody). A point at offset a from the pivot
  p (in the parent's frame) moves by u_c + θ_c × (p + a) + (ψ_b − ψ_c) e_z × a.
- ``TRACK3``  y, z, φ — the simple track body of paper Fig. 6 (reference point at the top of
  rail on the centre line).
- ``RING``  s, q_1 … q_n — the elastic ring track (`rail_env.mbs.track`, paper §2.2, eq. 28): the
  distance s travelled along the ring (ṡ = V, `rhs`; the contacts are at x_i = x_i0 + s) and
  the track's block modes below a cut-off (`track.modal`), unit modal mass. All wheelsets run on
  the one body. It moves each rail's profile frame by the rail head's motion at the moving
  contact (`rail_frame`) and takes the contact's reaction there (`apply_rail_reaction`); its own
  stiffness and damping are linear (the suspension's sparse K and C, `model`).
- ``MODAL``  q*_1 … q*_n — the deformation of an elastic wheelset (`elastic_wheelset`, paper
  eq. 18–27): the contact-fixed modal coordinates of the free–free modes, unit modal mass. Its
  ``parent`` is the WHEELSET body whose axle frame 𝒜 carries it (the mean-axis frame: the rigid
  motion stays the WHEELSET's), so an elastic wheelset is the pair. It moves the wheels' frames
  at the contacts (`wheel_frame`), takes the contact forces there (`apply_wheel_wrench`) and at
  the bearings (the primary springs' rows, `model`), and has its own elastic and spin forces
  (`elastic_forces`).

What a body kind gives the force elements: the motion of points on it (`point_motion`,
`body_rotation`; the linear elements precompute them as sparse rows, `jacobian_rows`) and the
way back (`apply_point_force`, `apply_body_moment`); the wheel–rail elements its wheel and rail
frames (`wheel_frame`, `rail_frame`) and the way back (`apply_wheel_wrench`,
`apply_rail_reaction`); the right-hand side its velocity-dependent inertia (`gyroscopic`). No
element reads a body's coordinates itself. Further kinds (the elastic wheelset and ring track of
issue #16) add a code here, a branch in these kernels and their own modal coordinates; the
elements and the step do not change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

# the ring track's kernels, re-exported: the elements see the bodies through this module only
from rail_env.mbs.track.coupling import (cross_residual_at, rail_compliance, ring_apply,  # noqa: F401
                                         ring_head, ring_heads, ring_load,
                                         ring_prepare, ring_scratch)

RIGID6, WHEELSET, BOLSTER, TRACK3, MODAL, RING = 0, 1, 2, 3, 4, 5
#: number of generalised coordinates of each kind (MODAL, RING: plus their number of modes)
N_DOF = {RIGID6: 6, WHEELSET: 6, BOLSTER: 1, TRACK3: 3, MODAL: 0, RING: 1}
#: names of the coordinates of each kind
DOF_NAMES = {
    RIGID6: ("x", "y", "z", "roll", "pitch", "yaw"),
    WHEELSET: ("x", "y", "z", "roll", "spin", "yaw"),
    BOLSTER: ("yaw",),
    TRACK3: ("y", "z", "roll"),
}
GROUND = -1

#: dtype of the coordinate indices in the kernels' sparse maps. Unsigned, because numba indexes
#: with a signed integer loaded from memory only after a negative-index (wraparound) fix-up at
#: every access; in the CSR suspension loop that fix-up and the register pressure it brings cost
#: 60 % of the loop (0.43 -> 0.17 us per right-hand side, measured).
INDEX = np.uint64


@dataclass(frozen=True)
class Body:
    """One body of the model (Python-side description, compiled into arrays by `model`)."""

    name: str  #: e.g. "carbody", "bogie0", "wheelset2", "track1"
    kind: int  #: RIGID6, WHEELSET, BOLSTER, TRACK3, MODAL or RING
    mass: float  #: [kg]
    inertia: tuple  #: (Ixx, Iyy, Izz) [kg m²] about the CoG (BOLSTER: Izz used)
    position: tuple  #: nominal CoG / reference point (x, y, z) [m] in the coach frame, z above rail
    parent: int = GROUND  #: BOLSTER: index of the carbody it rides on
    held: tuple = ()  #: coordinates held at zero by the drive (e.g. ("x",) for the carbody)
    n_modes: int = 0  #: MODAL, RING: number of modal coordinates

    @property
    def n_dof(self) -> int:
        return N_DOF[self.kind] + (self.n_modes if self.kind in (MODAL, RING) else 0)

    @property
    def dof_names(self) -> tuple:
        """Names of this body's coordinates (MODAL: "mode0", "mode1", …; RING: "s", "mode0", …)."""
        if self.kind in (MODAL, RING):
            return ("s",) * (self.kind == RING) + tuple(f"mode{j}" for j in range(self.n_modes))
        return DOF_NAMES[self.kind]

    def mass_diagonal(self) -> np.ndarray:
        """Diagonal of the mass matrix over this body's coordinates [kg, kg m²; MODAL, RING: 1, the
        modes are mass-normalised; the distance s is held, its rate is the running speed]."""
        if self.kind in (MODAL, RING):
            return np.ones(self.n_dof)
        m, (ix, iy, iz) = self.mass, self.inertia
        return np.array({RIGID6: [m, m, m, ix, iy, iz], WHEELSET: [m, m, m, ix, iy, iz],
                         BOLSTER: [iz], TRACK3: [m, m, ix]}[self.kind], dtype=float)


@njit(cache=True, inline="always")
def _rot(kind, d, q):
    """Small rotation vector (3,) of the frame in which points are fixed."""
    if kind == RIGID6:
        return q[d + 3], q[d + 4], q[d + 5]
    if kind == WHEELSET:
        return q[d + 3], 0.0, q[d + 5]
    if kind == TRACK3:
        return q[d + 2], 0.0, 0.0
    return 0.0, 0.0, 0.0


@njit(cache=True, inline="always")
def _trans(kind, d, q):
    if kind == TRACK3:
        return 0.0, q[d], q[d + 1]
    if kind == RIGID6 or kind == WHEELSET:
        return q[d], q[d + 1], q[d + 2]
    return 0.0, 0.0, 0.0


@njit(cache=True, inline="always")
def point_motion(q, kind, dof, parent_dof, pivot, b, ax, ay, az):
    """Displacement (3 values) of the point at offset (ax, ay, az) [m] on body ``b`` for the
    coordinate vector ``q`` (pass the velocities to get the point velocity: the map is linear).
    ``kind``, ``dof``, ``parent_dof`` (n_b,) int, ``pivot`` (n_b, 3) [m]; b = GROUND gives 0."""
    if b < 0:
        return 0.0, 0.0, 0.0
    k = kind[b]
    d = dof[b]
    if k == BOLSTER:
        p = parent_dof[b]
        px = pivot[b, 0] + ax
        py = pivot[b, 1] + ay
        pz = pivot[b, 2] + az
        tx, ty, tz = q[p + 3], q[p + 4], q[p + 5]
        dpsi = q[d] - tz
        return (q[p] + ty * pz - tz * py - dpsi * ay,
                q[p + 1] + tz * px - tx * pz + dpsi * ax,
                q[p + 2] + tx * py - ty * px)
    ux, uy, uz = _trans(k, d, q)
    tx, ty, tz = _rot(k, d, q)
    return ux + ty * az - tz * ay, uy + tz * ax - tx * az, uz + tx * ay - ty * ax


@njit(cache=True, inline="always")
def apply_point_force(Q, kind, dof, parent_dof, pivot, b, ax, ay, az, fx, fy, fz):
    """Add the generalised force of the force (fx, fy, fz) [N] acting at offset (ax, ay, az) on
    body ``b`` into ``Q`` (n_q,) — the transpose of `point_motion`."""
    if b < 0:
        return
    k = kind[b]
    d = dof[b]
    if k == BOLSTER:
        p = parent_dof[b]
        px = pivot[b, 0] + ax
        py = pivot[b, 1] + ay
        pz = pivot[b, 2] + az
        mz_a = ax * fy - ay * fx  # moment of F about the pivot, z
        Q[p] += fx
        Q[p + 1] += fy
        Q[p + 2] += fz
        Q[p + 3] += py * fz - pz * fy
        Q[p + 4] += pz * fx - px * fz
        Q[p + 5] += px * fy - py * fx - mz_a
        Q[d] += mz_a
        return
    mx = ay * fz - az * fy
    my = az * fx - ax * fz
    mz = ax * fy - ay * fx
    if k == TRACK3:
        Q[d] += fy
        Q[d + 1] += fz
        Q[d + 2] += mx
        return
    Q[d] += fx
    Q[d + 1] += fy
    Q[d + 2] += fz
    Q[d + 3] += mx
    if k == RIGID6:
        Q[d + 4] += my
    Q[d + 5] += mz


@njit(cache=True, inline="always")
def body_rotation(q, kind, dof, parent_dof, b, axis):
    """Absolute small rotation of body ``b`` about ``axis`` (0 roll, 1 pitch, 2 yaw) [rad]."""
    if b < 0:
        return 0.0
    k = kind[b]
    d = dof[b]
    if k == BOLSTER:
        if axis == 2:
            return q[d]
        return q[parent_dof[b] + 3 + axis]
    r = _rot(k, d, q)
    return r[axis]


@njit(cache=True, inline="always")
def apply_body_moment(Q, kind, dof, parent_dof, b, axis, m):
    """Add a moment ``m`` [N m] about ``axis`` on body ``b`` (transpose of `body_rotation`)."""
    if b < 0:
        return
    k = kind[b]
    d = dof[b]
    if k == BOLSTER:
        if axis == 2:
            Q[d] += m
        else:
            Q[parent_dof[b] + 3 + axis] += m
        return
    if k == TRACK3:
        if axis == 0:
            Q[d + 2] += m
        return
    if k == WHEELSET and axis == 1:
        return  # the axle frame does not pitch; spin torques go through the contact
    Q[d + 3 + axis] += m


@njit(cache=True)
def _difference_jacobian(kind, dof, parent_dof, pivot, n_q, b0, a0, b1, a1, axis):
    """Dense (3, n_q) matrix of q ↦ u(P0) − u(P1) (axis < 0) or (1, n_q) of q ↦ θ_axis(b0) −
    θ_axis(b1), column by column from the unit vectors (the maps are linear)."""
    J = np.zeros((3 if axis < 0 else 1, n_q))
    e = np.zeros(n_q)
    for j in range(n_q):
        e[j] = 1.0
        if axis < 0:
            p0 = point_motion(e, kind, dof, parent_dof, pivot, b0, a0[0], a0[1], a0[2])
            p1 = point_motion(e, kind, dof, parent_dof, pivot, b1, a1[0], a1[1], a1[2])
            for r in range(3):
                J[r, j] = p0[r] - p1[r]
        else:
            J[0, j] = body_rotation(e, kind, dof, parent_dof, b0, axis) - body_rotation(e, kind, dof, parent_dof,
                                                                                        b1, axis)
        e[j] = 0.0
    return J


def _sparse(row) -> list:
    return [(int(j), float(row[j])) for j in np.flatnonzero(row)]


def jacobian_rows(kind, dof, parent_dof, pivot, n_q, b0, a0, b1, a1):
    """Sparse rows of the linear map q ↦ u(P0) − u(P1) (3 rows) for points at offsets a0 on body
    b0 and a1 on body b1 — precomputed once so that the element kernels are plain sparse dot
    products. Returns (idx, val) lists of 3 lists each."""
    J = _difference_jacobian(kind, dof, parent_dof, pivot, n_q, b0, np.asarray(a0, float), b1,
                             np.asarray(a1, float), -1)
    return [_sparse(J[r]) for r in range(3)]


def rotation_row(kind, dof, parent_dof, n_q, b0, b1, axis):
    """Sparse row of q ↦ θ_axis(b0) − θ_axis(b1)."""
    z = np.zeros(3)
    return _sparse(_difference_jacobian(kind, dof, parent_dof, np.zeros((len(kind), 3)), n_q, b0, z, b1, z,
                                        axis)[0])


def pack_rows(rows, width=None):
    """Pack a list of sparse rows [(j, c), ...] into fixed-width (n, W) index and value arrays.
    The indices are unsigned (`INDEX`)."""
    w = max([len(r) for r in rows] + [1]) if width is None else width
    idx = np.zeros((len(rows), w), dtype=INDEX)
    val = np.zeros((len(rows), w))
    for i, r in enumerate(rows):
        for k, (j, c) in enumerate(r):
            idx[i, k] = j
            val[i, k] = c
    return idx, val


@njit(cache=True, inline="always")
def row_dot(idx, val, r, x):
    """Sparse row r of a packed map applied to x."""
    s = 0.0
    for k in range(idx.shape[1]):
        s += val[r, k] * x[idx[r, k]]
    return s


@njit(cache=True, inline="always")
def row_add(idx, val, r, f, Q):
    """Q += f × (sparse row r)ᵀ — the generalised force of an element force f along row r."""
    for k in range(idx.shape[1]):
        Q[idx[r, k]] += val[r, k] * f


@njit(cache=True, inline="always")
def gyroscopic(A, v, Q):
    """The body kinds' velocity-dependent inertial forces into Q (n_q,): WHEELSET, the gyroscopic
    moments of the spinning wheelset (Euler, axle frame 𝒜 with ω = (φ̇, χ̇, ψ̇)):
    Ixx φ̈ = M_x + I_yy χ̇ ψ̇,  Izz ψ̈ = M_z − I_yy χ̇ φ̇ (workless)."""
    for i in range(A.ws_dof.shape[0]):
        d = A.ws_dof[i]
        h = A.ws_Iyy[i] * v[d + 4]
        Q[d + 3] += h * v[d + 5]
        Q[d + 5] -= h * v[d + 3]


@njit(cache=True, inline="always")
def elastic_forces(A, q, v, Q):
    """The MODAL bodies' own forces into Q: elasticity, modal damping and the spin terms of the
    modes in contact-fixed coordinates (`elastic_wheelset` docstring; unit modal mass, so Q is
    q̈* once the coupling forces are in):

        χ̇² f_c − 2ζω v − (ω² − k²χ̇²) q* + 2kχ̇ J q̇* + kχ̈ J q* − χ̇ G v − ½χ̈ G q* − χ̇² (K_g − S) q*

    with v = q̇* − kχ̇ J q*. χ̇ is the parent wheelset's spin rate and χ̈ its spin acceleration
    from the torques already in Q (run this stage last)."""
    for i in range(A.ws_mdof.shape[0]):
        m = A.ws_mdof[i]
        if m < 0:
            continue
        d = A.dof[A.wr_ws[i]]
        cd = v[d + 4]
        cdd = A.minv[d + 4] * Q[d + 4]
        n = A.ew_kj.shape[0]
        for j in range(n):
            p = A.ew_partner[j]
            jq = A.ew_kj[j] * q[m + p]
            jqd = A.ew_kj[j] * v[m + p]
            vj = v[m + j] - cd * jq
            g = 0.0
            for r in range(A.ew_g_ptr[j], A.ew_g_ptr[j + 1]):
                c = A.ew_g_col[r]
                g += A.ew_g_val[r] * (cd * (v[m + c] - cd * A.ew_kj[c] * q[m + A.ew_partner[c]]) + 0.5 * cdd * q[m + c])
            for r in range(A.ew_p_ptr[j], A.ew_p_ptr[j + 1]):
                g += cd * cd * A.ew_p_val[r] * q[m + A.ew_p_col[r]]
            kc = A.ew_k[j] * cd
            w = A.ew_omega[j]
            Q[m + j] += (cd * cd * A.ew_fc[j] - 2.0 * A.ew_zeta * w * vj - (w * w - kc * kc) * q[m + j]
                         + 2.0 * cd * jqd + cdd * jq - g)


@njit(cache=True)
def elastic_energy(A, q, v):
    """The MODAL bodies' elastic energy at their parents' spin rates [J]: Σ ½ (ω² − k²χ̇²) q*²,
    with `rhs.energy`'s ½ q̇*² the Jacobi integral of the modes at constant χ̇ without the spin
    inertia terms (``gyroscopic=False``), conserved with damping and friction off."""
    e = 0.0
    for i in range(A.ws_mdof.shape[0]):
        m = A.ws_mdof[i]
        if m < 0:
            continue
        cd = v[A.dof[A.wr_ws[i]] + 4]
        for j in range(A.ew_kj.shape[0]):
            kc = A.ew_k[j] * cd
            e += 0.5 * (A.ew_omega[j] ** 2 - kc * kc) * q[m + j] ** 2
    return e


# --- the wheel–rail coupling -----------------------------------------------------------------
# The wheel–rail elements (fast and detailed) see the bodies only through these four kernels:
# the wheel's frame (the frame its profile is fixed in) and the rail's, each with its velocity,
# and the way back for the contact forces. A rigid wheelset gives its axle frame 𝒜 for both
# wheels and takes the force as a rigid body; the elastic wheelset and ring track (issue #16) add
# the deformation at the contact here — a body kind, not a change of the elements.


@njit(cache=True, inline="always")
def _rim(A, q, v, i, s):
    """The deformation of wheel s of elastic wheelset i at its contact coupling node (the tape
    circle at the bottom of the wheel): displacement (x, y, z) [m] and rim roll and yaw [rad] in
    the axle frame 𝒜, and their rates as the material particle there sees them (paper eq. 23–26:
    modal velocity q̇* − kχ̇ J q*, plus ω_𝒜ℬ × w with ω_𝒜ℬ = (0, χ̇, 0))."""
    m = A.ws_mdof[i]
    chid = v[A.dof[A.wr_ws[i]] + 4]
    phi = A.ew_phi[s]
    wx = wy = wz = rx = rz = 0.0
    vx = vy = vz = vrx = vrz = 0.0
    for j in range(A.ew_kj.shape[0]):
        qj = q[m + j]
        vj = v[m + j] - chid * A.ew_kj[j] * q[m + A.ew_partner[j]]
        wx += phi[0, j] * qj
        wy += phi[1, j] * qj
        wz += phi[2, j] * qj
        rx += phi[3, j] * qj
        rz += phi[5, j] * qj
        vx += phi[0, j] * vj
        vy += phi[1, j] * vj
        vz += phi[2, j] * vj
        vrx += phi[3, j] * vj
        vrz += phi[5, j] * vj
    return (wx, wy, wz, rx, rz), (vx + chid * wz, vy, vz - chid * wx, vrx + chid * rz, vrz - chid * rx)


@njit(cache=True, inline="always")
def wheel_frame(A, q, v, i, s):
    """The frame of the profile of wheel s (0 left, 1 right) of wheelset i: its pose (y, z, φ, ψ)
    [m, rad] from the nominal position and its velocity (ẋ, ẏ, ż, φ̇, χ̇, ψ̇) [m/s, rad/s]
    (A: the model arrays; q, v (n_q,)). WHEELSET: the axle frame 𝒜, the same for both wheels.
    With a MODAL body (elastic wheelset): the rim at the contact moves by its deformation w and
    rotates by its roll and yaw about the coupling node c = (0, σb_c, −r_c) — the rim section a
    rigid body at the node, so the frame is 𝒜 moved by w and rotated about c (a rotation δφ about
    c is one about the centre less (r_c δφ, σ b_c δφ) in (y, z); a yaw δψ about c less −σ b_c δψ̇
    in ẋ)."""
    d = A.dof[A.wr_ws[i]]
    if A.ws_mdof[i] < 0:
        return (q[d + 1], q[d + 2], q[d + 3], q[d + 5]), (v[d], v[d + 1], v[d + 2], v[d + 3], v[d + 4], v[d + 5])
    sig = 1.0 - 2.0 * s
    rc = A.ew_node[0]
    bc = sig * A.ew_node[1]
    (wx, wy, wz, rx, rz), (vx, vy, vz, vrx, vrz) = _rim(A, q, v, i, s)
    return ((q[d + 1] + wy - rc * rx, q[d + 2] + wz - bc * rx, q[d + 3] + rx, q[d + 5] + rz),
            (v[d] + vx + bc * vrz, v[d + 1] + vy - rc * vrx, v[d + 2] + vz - bc * vrx, v[d + 3] + vrx, v[d + 4],
             v[d + 5] + vrz))


@njit(cache=True, inline="always")
def rail_frame(A, q, v, i, s, rs):
    """The frame of the rail profile under wheel s of wheelset i: the pose (y, z, φ) [m, rad] of
    the track body's reference (top of rail, centre line) and its velocity (ẋ, ẏ, ż, φ̇); zeros
    on rigid ground (no track body). TRACK3: the same frame for both rails (no ẋ). RING: the
    frame that moves rail s's crown (at y_c) by the rail head's motion at the contact, rotating
    it by the head's roll about the crown — (u_y, u_z − y_c θ, θ) and the material rates, ẋ
    the rail's longitudinal velocity (rs: `ring_prepare` has run)."""
    if A.rt_dof >= 0:  # (a ring track carries all wheelsets: a scalar test, not the body's kind)
        d, w = ring_head(A, rs, q, i, s)
        yc = A.rt_crown[s]
        return (d[1], d[2] - yc * d[3], d[3]), (w[0], w[1], w[2] - yc * w[3], w[3])
    b = A.wr_track[i]
    if b < 0:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)
    d = A.dof[b]
    return (q[d], q[d + 1], q[d + 2]), (0.0, v[d], v[d + 1], v[d + 2])


@njit(cache=True, inline="always")
def apply_wheel_wrench(A, Q, i, s, px, py, pz, fx, fy, fz, mx, my, mz):
    """Add into Q (n_q,) the force (fx, fy, fz) [N] of the rail on wheel s of wheelset i with its
    resultant moment (mx, my, mz) [N m] about the wheelset centre (track axes); (px, py, pz) [m]
    is where the force acts, from the centre (a flexible wheel's modes take it there; a rigid
    wheelset needs only the resultant). WHEELSET: the moment about y drives the spin χ. With a
    MODAL body: its modes take the force at the coupling node c and the moment about c (roll and
    yaw, the transpose of `wheel_frame`'s rim motion; the paper's "additional torques" of moving
    the contact force to the node)."""
    d = A.dof[A.wr_ws[i]]
    Q[d] += fx
    Q[d + 1] += fy
    Q[d + 2] += fz
    Q[d + 3] += mx
    Q[d + 4] += my
    Q[d + 5] += mz
    m = A.ws_mdof[i]
    if m >= 0:
        rc = A.ew_node[0]
        bc = (1.0 - 2.0 * s) * A.ew_node[1]
        mcx = mx - (bc * fz + rc * fy)  # M − c × F, c = (0, σ b_c, −r_c)
        mcz = mz + bc * fx
        phi = A.ew_phi[s]
        for j in range(A.ew_kj.shape[0]):
            Q[m + j] += phi[0, j] * fx + phi[1, j] * fy + phi[2, j] * fz + phi[3, j] * mcx + phi[5, j] * mcz


@njit(cache=True, inline="always")
def contact_compliance(A, i, s, py, pz, ny, nz):
    """What the modes of wheel s of wheelset i do not carry at its contact (the static correction):
    (c_n [m/N], d_n [m]) — the compliance along the unit normal (ny, nz) at the contact point
    (py, pz) from the centre [m] (track axes), and the displacement along it that the other
    coupling loads at their static values put there (the other wheel's load and the bearings'
    preload, which bend the axle). From the residual flexibility of an elastic wheelset at the
    contact coupling node in (y, z, roll), the force moved to the node with its moment (the rim a
    rigid section there, as in `wheel_frame`). (0, 0) for a rigid wheelset, whose contact is rigid."""
    if A.ws_mdof[i] < 0:
        return 0.0, 0.0
    R = A.ew_res[s]
    d = A.ew_res_static[s]
    # generalised load at the node per unit normal force: (F_y, F_z, M_x about the node)
    g0 = ny
    g1 = nz
    g2 = (py - (1.0 - 2.0 * s) * A.ew_node[1]) * nz - (pz + A.ew_node[0]) * ny
    cn = (g0 * (R[0, 0] * g0 + R[0, 1] * g1 + R[0, 2] * g2) + g1 * (R[1, 0] * g0 + R[1, 1] * g1 + R[1, 2] * g2)
          + g2 * (R[2, 0] * g0 + R[2, 1] * g1 + R[2, 2] * g2))
    return cn, g0 * d[0] + g1 * d[1] + g2 * d[2]


@njit(cache=True, inline="always")
def apply_rail_reaction(A, Q, i, s, ly, lz, fx, fy, fz, q, rs):
    """Subtract from Q (n_q,) the force (fx, fy, fz) [N] of the rail on wheel s of wheelset i —
    its reaction on the rail — acting at (ly, lz) [m] from the track body's reference (its roll
    axis at the rail tops; TRACK3 takes y, z and roll, not x). RING: the load on rail s at the
    contact position (coordinates q), moved to the crown with its moment, into the rail-mode
    loads of rs (`ring_apply` maps them). Rigid ground takes nothing."""
    if A.rt_dof >= 0:
        ring_load(A, rs, i, s, -fx, -fy, -fz, -((ly - A.rt_crown[s]) * fz - lz * fy))
        return
    b = A.wr_track[i]
    if b < 0:
        return
    d = A.dof[b]
    Q[d] -= fy
    Q[d + 1] -= fz
    Q[d + 2] -= ly * fz - lz * fy
