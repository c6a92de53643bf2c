"""numba kernels of the elastic track: contact loads → generalised forces, accelerations, rail-head
motion at the contacts, the trapezoidal step. They take the arrays of
:attr:`~rail_env.mbs.track.model.ElasticTrack.kernel_args` (the block layout written by the
assembly) so the multibody step can call them from its own njit code.

Moving loads (interface of the wheel–rail element, paper Fig. 7): a contact force (F_x, F_y, F_z)
and moment M_x (track frame, about the rail crown point) at position x on rail r gives the
generalised forces Q_i = h_i(x)ᵀ F, where h_i(x) is mode i's rigid head motion (u_x, u_y, u_z,
θ_x) at x; the same h_i(x) gives the head displacement and velocity at the coupling node.

Coupling to the multibody step (issue #4). The track's stiffest motion is its highest rail mode
(≈ max_frequency + a few %, 3.05 kHz by default), so an explicit RK4 of the whole model is stable
only for dt < 2.8/ω_max ≈ 0.15 ms (0.29 ms with max_frequency = 1500 Hz). At the coach's RK4 step
of 0.25–0.5 ms advance the track with :func:`track_newmark_step` instead (trapezoidal rule,
unconditionally stable, the block iteration matrices inverted once per dt), taking the head
motion from :func:`rail_head_motion` and giving the contact loads of the step end.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _phases(x, dk, c_max, mode_c, mode_sin, cs, sn, sv, cv):
    """Per mode i at position x: sv_i = sin(κ_i x + β_i), cv_i = cos(κ_i x + β_i). cos, sin(c dk x)
    come from the angle-addition recurrence (error ~1e-13 at c ~ 300); β = π/2 swaps them."""
    c1, s1 = math.cos(dk * x), math.sin(dk * x)
    cs[0], sn[0] = 1.0, 0.0
    for c in range(1, c_max + 1):
        cs[c] = cs[c - 1] * c1 - sn[c - 1] * s1
        sn[c] = sn[c - 1] * c1 + cs[c - 1] * s1
    for i in range(mode_c.shape[0]):
        ci = mode_c[i]
        if mode_sin[i] == 0:
            sv[i], cv[i] = sn[ci], cs[ci]
        else:  # sin(φ + π/2) = cos φ, cos(φ + π/2) = −sin φ
            sv[i], cv[i] = cs[ci], -sn[ci]


@njit(cache=True)
def _block_forces(q, v, block_ptr, block_dofs, matrix_ptr, KC, f):
    """f = −(K q + C v) for all environments (n_env, n_dof), block by block: each block is a
    dense [K_b | C_b] (row-major); the environments' block coordinates form the columns of one
    matrix product (BLAS)."""
    n_env = q.shape[0]
    for b in range(block_ptr.shape[0] - 1):
        lo, hi = block_ptr[b], block_ptr[b + 1]
        nb = hi - lo
        X = np.empty((2 * nb, n_env))
        for i in range(nb):
            d = block_dofs[lo + i]
            for e in range(n_env):
                X[i, e] = q[e, d]
                X[nb + i, e] = v[e, d]
        base = 2 * matrix_ptr[b]
        R = KC[base:base + 2 * nb * nb].reshape((nb, 2 * nb)) @ X
        for i in range(nb):
            d = block_dofs[lo + i]
            for e in range(n_env):
                f[e, d] = -R[i, e]


@njit(cache=True)
def track_accelerations(q, v, x, rail, load, block_ptr, block_dofs, matrix_ptr, KC, inv_mass,
                        head, mode_c, mode_sin, cos_a, sin_a, dk, c_max, out):
    """q̈ = M⁻¹ (Q(x, load) − K q − C v), batch-first: q, v, out (n_env, n_dof); x (n_env, n_c) [m];
    rail (n_c,); load (n_env, n_c, 4) track frame (F_x, F_y, F_z, M_x) on the rail at the crown."""
    n_env, n_dof = q.shape
    n_r = head.shape[1]
    n_c = x.shape[1]
    f = np.empty((n_env, n_dof))
    _block_forces(q, v, block_ptr, block_dofs, matrix_ptr, KC, f)
    cs = np.empty(c_max + 1)
    sn = np.empty(c_max + 1)
    sv = np.empty(n_r)
    cv = np.empty(n_r)
    for e in range(n_env):
        for k in range(n_c):
            r = rail[k]
            _phases(x[e, k], dk, c_max, mode_c, mode_sin, cs, sn, sv, cv)
            fx = load[e, k, 0]
            # track → section frame (rotation by −θ_r about x)
            fy = cos_a[r] * load[e, k, 1] + sin_a[r] * load[e, k, 2]
            fz = -sin_a[r] * load[e, k, 1] + cos_a[r] * load[e, k, 2]
            mx = load[e, k, 3]
            off = r * n_r
            for i in range(n_r):  # Q_i = h_i(x)ᵀ F (virtual work of the contact load)
                f[e, off + i] += head[0, i] * sv[i] * fx + (head[1, i] * fy + head[2, i] * fz
                                                            + head[3, i] * mx) * cv[i]
        for i in range(n_dof):
            out[e, i] = f[e, i] * inv_mass[i]


@njit(cache=True)
def rail_head_motion(q, v, x, rail, block_ptr, block_dofs, matrix_ptr, KC, inv_mass, head,
                     mode_c, mode_sin, cos_a, sin_a, dk, c_max, disp, vel):
    """Crown-point displacement/velocity and head roll (n_env, n_c, 4) in the track frame."""
    n_env = q.shape[0]
    n_r = head.shape[1]
    n_c = x.shape[1]
    cs = np.empty(c_max + 1)
    sn = np.empty(c_max + 1)
    sv = np.empty(n_r)
    cv = np.empty(n_r)
    d = np.empty(4)
    w = np.empty(4)
    for e in range(n_env):
        for k in range(n_c):
            r = rail[k]
            _phases(x[e, k], dk, c_max, mode_c, mode_sin, cs, sn, sv, cv)
            off = r * n_r
            d[:] = 0.0
            w[:] = 0.0
            for i in range(n_r):
                a = sv[i] * head[0, i]
                qi, vi = q[e, off + i], v[e, off + i]
                d[0] += a * qi
                w[0] += a * vi
                for j in range(1, 4):
                    b = cv[i] * head[j, i]
                    d[j] += b * qi
                    w[j] += b * vi
            _to_track(d, cos_a[r], sin_a[r], disp[e, k])
            _to_track(w, cos_a[r], sin_a[r], vel[e, k])


@njit(cache=True)
def _to_track(a, c, s, out):
    """Section-frame (u_x, u_y, u_z, θ_x) → track frame (rotation by the rail's roll θ_r)."""
    out[0] = a[0]
    out[1] = c * a[1] - s * a[2]
    out[2] = s * a[1] + c * a[2]
    out[3] = a[3]


@njit(cache=True)
def _block_matvec(block_ptr, block_dofs, matrix_ptr, A, vec, out):
    """out = A vec for the block-diagonal A (flat square blocks, row-major)."""
    buf = np.empty(vec.shape[0])
    for b in range(block_ptr.shape[0] - 1):
        lo, hi = block_ptr[b], block_ptr[b + 1]
        nb = hi - lo
        for i in range(nb):
            buf[i] = vec[block_dofs[lo + i]]
        base = matrix_ptr[b]
        r = A[base:base + nb * nb].reshape((nb, nb)) @ buf[:nb]
        for i in range(nb):
            out[block_dofs[lo + i]] = r[i]


@njit(cache=True)
def track_newmark_step(q, v, a, x, rail, load, dt, A, block_ptr, block_dofs, matrix_ptr, KC,
                       inv_mass, head, mode_c, mode_sin, cos_a, sin_a, dk, c_max):
    """One trapezoidal (Newmark γ = 1/2, β = 1/4) step of the linear track, in place, batch-first:
    q, v, a (n_env, n_dof) at t → t + dt; x (n_env, n_c), load (n_env, n_c, 4) at t + dt;
    A the flat block inverses of (M + dt/2 C + dt²/4 K). Unconditionally stable and without
    numerical damping, so dt is set by the accuracy wanted, not by the 3 kHz rail modes."""
    n_env, n_dof = q.shape
    h2 = 0.25 * dt * dt
    qp = q + dt * v + h2 * a
    vp = v + 0.5 * dt * a
    f = np.empty_like(q)
    ones = np.ones(n_dof)
    # f = Q(t + dt) − K q_pred − C v_pred (the rhs kernel with unit mass)
    track_accelerations(qp, vp, x, rail, load, block_ptr, block_dofs, matrix_ptr, KC, ones,
                        head, mode_c, mode_sin, cos_a, sin_a, dk, c_max, f)
    for e in range(n_env):
        _block_matvec(block_ptr, block_dofs, matrix_ptr, A, f[e], a[e])
        for i in range(n_dof):
            q[e, i] = qp[e, i] + h2 * a[e, i]
            v[e, i] = vp[e, i] + 0.5 * dt * a[e, i]
