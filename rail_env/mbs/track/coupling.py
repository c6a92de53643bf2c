"""The elastic ring track as a body of the multibody state (kind RING, `rail_env.mbs.bodies`): the
njit kernels that give the rail heads' motion at the moving contacts and take the contact loads
back, over the kept block modes of `rail_env.mbs.track.modal` (arrays ``rt_*`` of the model's
`Arrays`).

Data flow per right-hand side (`forces.wheel_rail`): `ring_prepare` maps the modal coordinates to
the rail modes' (r = Φ q, r' = Φ q̇, block by block); `ring_head` evaluates a rail's crown motion at
a wheelset's contact position x_i = x_i0 + s from them and the rail modes' phases at x_i (eq. 28,
cached per wheelset: both wheels and every patch of a wheelset share them); `ring_load` collects
each wheel's load on its rail at the crown; `ring_apply` turns the collected loads into rail-mode
loads g = Σ h(x_i)ᵀ F and modal forces Φᵀ g. `ring_forces` is the track's own stiffness and
damping. Each stage is O(n_rail_modes) per wheelset or O(size of Φ) per call, the wheelsets
sharing one pass over Φ.

The heavy loops are separate kernels compiled with ``fastmath={"reassoc", "contract"}`` (so the
reductions vectorise; no finite-math assumption, so a diverging state still shows as NaN to the
monitors), called with plain arrays.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rail_env.mbs.track.kernels import _phases

_FAST = {"reassoc", "contract"}

#: rows of the ring scratch (`ring_scratch`): rail-mode coordinates of rails 0, 1, their rates,
#: rail-mode loads, the angle-addition buffers cos/sin(c Δκ x), the wheels' crown loads (flat
#: (n_ws, 2, 4)), the phase positions (one per wheelset), then sin/cos(κ_i x + β_i) per wheelset
RS_R, RS_V, RS_G, RS_CS, RS_SN, RS_L, RS_X, RS_PH = 0, 2, 4, 6, 7, 8, 9, 10


@njit(cache=True)
def ring_scratch(A):
    """Scratch of the ring track's coupling for one coach ((10 + 2 n_ws, n); RS_* rows; (1, 1)
    without a ring track)."""
    if A.rt_dof < 0:
        return np.zeros((1, 1))
    n_ws = A.wr_ws.shape[0]
    n = max(A.rt_head.shape[1], A.rt_cmax + 1, 8 * n_ws)
    rs = np.zeros((RS_PH + 2 * n_ws, n))
    rs[RS_X, :] = np.nan
    return rs


# The kernels index views with their loop counters: an index loaded from memory (k0 + j) makes
# numba fix up negative indices at every access, which keeps the loops from vectorising
# (measured: 98 -> 25 µs per call of `_coordinates`, 66 -> 23 of `_modal_forces`).
@njit(cache=True, inline="always")
def _block(mode_ptr, rail_ptr, rail_mode, phi_ptr, phi, m0, b):
    """Block b: (first coordinate of its kept modes, their number n_k, its rail modes per rail
    n_i, their indices (n_i,), the rail rows of its modes (2 n_i, n_k) — views)."""
    k0 = m0 + mode_ptr[b]
    nk = mode_ptr[b + 1] - mode_ptr[b]
    i0 = rail_ptr[b]
    ni = rail_ptr[b + 1] - i0
    return k0, nk, ni, rail_mode[i0:i0 + ni], phi[phi_ptr[b]:phi_ptr[b] + 2 * ni * nk].reshape((2 * ni, nk))


# Four rail modes at a time: their eight dot products share the loads of q and q̇, and the
# loop's set-up and reductions are paid once per four (a dot over a block's ≈ 22 modes is short).
@njit(cache=True, fastmath=_FAST)
def _coordinates(mode_ptr, rail_ptr, rail_mode, phi_ptr, phi, q, v, m0, rs):
    for b in range(mode_ptr.shape[0] - 1):
        k0, nk, ni, modes, P = _block(mode_ptr, rail_ptr, rail_mode, phi_ptr, phi, m0, b)
        qb = q[k0:k0 + nk]
        vb = v[k0:k0 + nk]
        for rail in range(2):
            rr = rs[RS_R + rail]
            rv = rs[RS_V + rail]
            ii = 0
            while ii + 4 <= ni:
                p0 = P[rail * ni + ii]
                p1 = P[rail * ni + ii + 1]
                p2 = P[rail * ni + ii + 2]
                p3 = P[rail * ni + ii + 3]
                q0 = q1 = q2 = q3 = 0.0
                v0 = v1 = v2 = v3 = 0.0
                for j in range(nk):
                    a = qb[j]
                    c = vb[j]
                    q0 += p0[j] * a
                    q1 += p1[j] * a
                    q2 += p2[j] * a
                    q3 += p3[j] * a
                    v0 += p0[j] * c
                    v1 += p1[j] * c
                    v2 += p2[j] * c
                    v3 += p3[j] * c
                rr[modes[ii]] = q0
                rr[modes[ii + 1]] = q1
                rr[modes[ii + 2]] = q2
                rr[modes[ii + 3]] = q3
                rv[modes[ii]] = v0
                rv[modes[ii + 1]] = v1
                rv[modes[ii + 2]] = v2
                rv[modes[ii + 3]] = v3
                ii += 4
            for i in range(ii, ni):
                p = P[rail * ni + i]
                sq = 0.0
                sv = 0.0
                for j in range(nk):
                    sq += p[j] * qb[j]
                    sv += p[j] * vb[j]
                rr[modes[i]] = sq
                rv[modes[i]] = sv


@njit(cache=True, inline="always")
def ring_prepare(A, q, v, rs):
    """Stage "rail coordinates" (nothing without a ring track): the rail modes' coordinates and
    rates of both rails from the RING body's modal coordinates q, q̇ (n_q,) into rs, and the
    wheels' loads cleared."""
    if A.rt_dof < 0:
        return
    _coordinates(A.rt_mode_ptr, A.rt_rail_ptr, A.rt_rail_mode, A.rt_phi_ptr, A.rt_phi, q, v, A.rt_dof + 1, rs)
    for j in range(8 * A.wr_ws.shape[0]):
        rs[RS_L, j] = 0.0


@njit(cache=True, inline="always")
def ring_position(A, q, i):
    """Position of wheelset i's contacts along the ring [m]: x_i0 + s."""
    return A.rt_x0[i] + q[A.rt_dof]


@njit(cache=True, inline="always")
def _phases_of(A, rs, q, i):
    """Row of wheelset i's phases sin(κ x + β) in rs (cos in the next), computed when x moved."""
    x = ring_position(A, q, i)
    row = RS_PH + 2 * i
    if rs[RS_X, i] != x:
        _phases(x, A.rt_dk, A.rt_cmax, A.rt_mode_c, A.rt_mode_sin, rs[RS_CS], rs[RS_SN], rs[row], rs[row + 1])
        rs[RS_X, i] = x
    return row


@njit(cache=True, fastmath=_FAST)
def _head_sums(h, sv, cv, r, rv):
    d0 = d1 = d2 = d3 = 0.0
    w0 = w1 = w2 = w3 = 0.0
    for i in range(h.shape[1]):
        a = sv[i] * h[0, i]
        c = cv[i]
        ri = r[i]
        vi = rv[i]
        b1 = c * h[1, i]
        b2 = c * h[2, i]
        b3 = c * h[3, i]
        d0 += a * ri
        d1 += b1 * ri
        d2 += b2 * ri
        d3 += b3 * ri
        w0 += a * vi
        w1 += b1 * vi
        w2 += b2 * vi
        w3 += b3 * vi
    return d0, d1, d2, d3, w0, w1, w2, w3


@njit(cache=True, inline="always")
def ring_head(A, rs, q, i, s):
    """Crown motion of rail s at wheelset i's contact, track frame: displacement (u_x, u_y, u_z [m],
    θ_x [rad]) and its rate (the rail material's velocity ∂u/∂t), the head a rigid section
    (`ElasticTrack.rail_head`); rs after `ring_prepare`."""
    row = _phases_of(A, rs, q, i)
    d0, d1, d2, d3, w0, w1, w2, w3 = _head_sums(A.rt_head, rs[row], rs[row + 1], rs[RS_R + s], rs[RS_V + s])
    ca, sa = A.rt_cos[s], A.rt_sin[s]  # section frame -> track frame (the rail's inclination)
    return (d0, ca * d1 - sa * d2, sa * d1 + ca * d2, d3), (w0, ca * w1 - sa * w2, sa * w1 + ca * w2, w3)


@njit(cache=True, inline="always")
def ring_load(A, rs, i, s, fx, fy, fz, mx):
    """Collect a load (fx, fy, fz) [N] and moment mx [N m] about the crown, track frame, on rail s
    at wheelset i's contact (`ring_apply` maps the collected loads)."""
    j = 8 * i + 4 * s
    rs[RS_L, j] += fx
    rs[RS_L, j + 1] += fy
    rs[RS_L, j + 2] += fz
    rs[RS_L, j + 3] += mx


@njit(cache=True, fastmath=_FAST)
def _rail_loads(h, sv, cv, f0, g0, f1, g1):
    """Both rails' rail-mode loads of one wheelset in one pass (they share the phases and h):
    f0, f1 the section-frame loads (F_x, F_y, F_z, M_x) on rails 0, 1 into g0, g1."""
    ax, ay, az, am = f0
    bx, by, bz, bm = f1
    for i in range(h.shape[1]):
        s = h[0, i] * sv[i]
        c = cv[i]
        h1 = h[1, i]
        h2 = h[2, i]
        h3 = h[3, i]
        g0[i] += s * ax + (h1 * ay + h2 * az + h3 * am) * c
        g1[i] += s * bx + (h1 * by + h2 * bz + h3 * bm) * c


# Four rail modes per pass over the block's forces: a pass per mode made every update of Qb wait
# for the previous one's store.
@njit(cache=True, fastmath=_FAST)
def _modal_forces(mode_ptr, rail_ptr, rail_mode, phi_ptr, phi, m0, rs, Q):
    for b in range(mode_ptr.shape[0] - 1):
        k0, nk, ni, modes, P = _block(mode_ptr, rail_ptr, rail_mode, phi_ptr, phi, m0, b)
        Qb = Q[k0:k0 + nk]
        for rail in range(2):
            gr = rs[RS_G + rail]
            ii = 0
            while ii + 4 <= ni:
                g0 = gr[modes[ii]]
                g1 = gr[modes[ii + 1]]
                g2 = gr[modes[ii + 2]]
                g3 = gr[modes[ii + 3]]
                p0 = P[rail * ni + ii]
                p1 = P[rail * ni + ii + 1]
                p2 = P[rail * ni + ii + 2]
                p3 = P[rail * ni + ii + 3]
                for j in range(nk):
                    Qb[j] += p0[j] * g0 + p1[j] * g1 + p2[j] * g2 + p3[j] * g3
                ii += 4
            for i in range(ii, ni):
                g = gr[modes[i]]
                p = P[rail * ni + i]
                for j in range(nk):
                    Qb[j] += p[j] * g


@njit(cache=True, inline="always")
def _section_load(A, rs, j, s):
    """The load collected at rs[RS_L, j:j + 4] (track frame) on rail s in its section frame."""
    fx, fy, fz, mx = rs[RS_L, j], rs[RS_L, j + 1], rs[RS_L, j + 2], rs[RS_L, j + 3]
    ca, sa = A.rt_cos[s], A.rt_sin[s]  # track -> section frame
    return fx, ca * fy + sa * fz, -sa * fy + ca * fz, mx


@njit(cache=True, inline="always")
def ring_apply(A, rs, q, Q):
    """The collected wheel loads as generalised forces on the RING body's modes into Q: rail-mode
    loads g_i = h_i(x)ᵀ F per wheelset (section frame; the transpose of `ring_head`), then Φᵀ g
    (the transpose of `ring_prepare`)."""
    if A.rt_dof < 0:
        return
    n_r = A.rt_head.shape[1]
    for i in range(n_r):
        rs[RS_G, i] = 0.0
        rs[RS_G + 1, i] = 0.0
    for i in range(A.wr_ws.shape[0]):
        f0 = _section_load(A, rs, 8 * i, 0)
        f1 = _section_load(A, rs, 8 * i + 4, 1)
        if f0[0] == 0.0 and f0[1] == 0.0 and f0[2] == 0.0 and f0[3] == 0.0 and f1[0] == 0.0 and f1[1] == 0.0 \
                and f1[2] == 0.0 and f1[3] == 0.0:
            continue
        row = _phases_of(A, rs, q, i)
        _rail_loads(A.rt_head, rs[row], rs[row + 1], f0, rs[RS_G], f1, rs[RS_G + 1])
    _modal_forces(A.rt_mode_ptr, A.rt_rail_ptr, A.rt_rail_mode, A.rt_phi_ptr, A.rt_phi, A.rt_dof + 1, rs, Q)


@njit(cache=True, fastmath=_FAST)
def _own_forces(omega2, damp_ptr, damp, mode_ptr, q, v, m0, Q):
    for b in range(mode_ptr.shape[0] - 1):
        k0 = mode_ptr[b]
        nk = mode_ptr[b + 1] - k0
        D = damp[damp_ptr[b]:damp_ptr[b] + nk * nk].reshape((nk, nk))
        w2 = omega2[k0:k0 + nk]
        qb = q[m0 + k0:m0 + k0 + nk]
        vb = v[m0 + k0:m0 + k0 + nk]
        Qb = Q[m0 + k0:m0 + k0 + nk]
        for a in range(nk):
            d = D[a]
            f = w2[a] * qb[a]
            for c in range(nk):
                f += d[c] * vb[c]
            Qb[a] -= f


@njit(cache=True, inline="always")
def ring_forces(A, q, v, Q):
    """Stage "elastic track": the RING body's own forces −(Ω² q + D q̇) into Q (modal stiffness
    diagonal, the damping D dense per Bloch block); nothing without a ring track."""
    if A.rt_dof < 0:
        return
    _own_forces(A.rt_omega2, A.rt_damp_ptr, A.rt_damp, A.rt_mode_ptr, q, v, A.rt_dof + 1, Q)


@njit(cache=True)
def ring_energy(A, q):
    """The RING body's strain energy ½ Σ ω_k² q_k² [J] (its kinetic energy is `rhs.energy`'s)."""
    if A.rt_dof < 0:
        return 0.0
    e = 0.0
    m0 = A.rt_dof + 1
    for k in range(A.rt_omega2.shape[0]):
        e += 0.5 * A.rt_omega2[k] * q[m0 + k] ** 2
    return e


@njit(cache=True)
def ring_heads(A, Y, disp, vel):
    """The crown motion at every contact of the coaches Y (n, n_y): displacement and rate
    (n, n_ws, 2, 4) (u_x, u_y, u_z [m], θ_x [rad], track frame; `ring_head`); zeros without a
    ring track."""
    n_q = A.n_q
    disp[:] = 0.0
    vel[:] = 0.0
    if A.rt_dof < 0:
        return
    rs = ring_scratch(A)
    for m in range(Y.shape[0]):
        q = Y[m, :n_q]
        ring_prepare(A, q, Y[m, n_q:2 * n_q], rs)
        for i in range(A.wr_ws.shape[0]):
            for s in range(2):
                d, w = ring_head(A, rs, q, i, s)
                for c in range(4):
                    disp[m, i, s, c] = d[c]
                    vel[m, i, s, c] = w[c]


@njit(cache=True, inline="always")
def _bay(n, t):
    """Samples (j, j + 1 periodic) and weight of the bay fraction t [-] on n samples."""
    t = (t - math.floor(t)) * n
    j = int(t)
    w = t - j
    if j >= n:
        j = 0
    return j, (j + 1 if j + 1 < n else 0), w


@njit(cache=True, inline="always")
def rail_compliance(A, q, i, s, ly, lz, ny, nz):
    """What the kept modes do not carry at wheelset i's contact on rail s (the static correction),
    along the unit normal (ny, nz) at the rail surface point (ly, lz) from the centre line (track
    frame; a load there moved to the crown with its moment): (c [m/N], d [m]) — the residual
    compliance to the contact's own load, and the displacement that the other wheels' static
    loads cause through the cut modes (`ModalTrack.cross_residual`, interpolated over the bay in
    the distance s travelled: all contacts move together); (0, 0) without a ring track."""
    if A.rt_dof < 0:
        return 0.0, 0.0
    g1 = ny
    g2 = nz
    g3 = (ly - A.rt_crown[s]) * nz - lz * ny
    j, j1, w = _bay(A.rt_res.shape[0], ring_position(A, q, i) / A.rt_bay)
    R = A.rt_res
    c = 0.0
    for a in range(3):
        ga = g1 if a == 0 else (g2 if a == 1 else g3)
        for b in range(3):
            gb = g1 if b == 0 else (g2 if b == 1 else g3)
            c += ga * gb * ((1.0 - w) * R[j, s, a + 1, b + 1] + w * R[j1, s, a + 1, b + 1])
    j, j1, w = _bay(A.rt_xres.shape[0], q[A.rt_dof] / A.rt_bay)
    D = A.rt_xres
    d = 0.0
    for a in range(3):
        ga = g1 if a == 0 else (g2 if a == 1 else g3)
        d += ga * ((1.0 - w) * D[j, i, s, a + 1] + w * D[j1, i, s, a + 1])
    return c, d


@njit(cache=True)
def cross_residual_at(A, s):
    """(n_ws, 2, 4) the crowns' displacement (x, y, z [m], θ [rad]) from the other wheels' static
    loads through the cut modes at the distance travelled s [m] (`rail_compliance`'s table)."""
    n = A.rt_xres.shape[0]
    out = np.zeros((A.rt_xres.shape[1], 2, 4))
    if A.rt_dof < 0:
        return out
    j, j1, w = _bay(n, s / A.rt_bay)
    for i in range(out.shape[0]):
        for r in range(2):
            for c in range(4):
                out[i, r, c] = (1.0 - w) * A.rt_xres[j, i, r, c] + w * A.rt_xres[j1, i, r, c]
    return out

