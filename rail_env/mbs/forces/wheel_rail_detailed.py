"""The wheel–rail element, contact="detailed": the paper's contact model (§2.3) at the wheelset's
pose — interpenetration field and rigid slip of each patch (Fig. 7), the normal problem on the
grid (eq. 33/37) at the pose's approach and the tangential problem (eq. 40–42, steady rolling) —
for every wheel of every coach, in one compiled call of the batched element
(`rail_env.contact.element.DetailedElement`, warm-started from the previous call).

As a force element: `pose_velocity` reads the wheelsets' kinematics relative to their track
bodies, the element solves, and `generalised_forces` turns its forces and moments into
generalised forces on the wheelset and track-body coordinates (and the per-wheel outputs of the
fast element's layout). The coupling into the equations of motion, at a rate below the
integrator's, is `rail_env.mbs.multirate`.
"""

from __future__ import annotations

import math

import numpy as np

from numba import njit

from rail_env.contact._geometry_kernels import C_R0
from rail_env.mbs.bodies import (apply_rail_reaction, apply_wheel_wrench, cross_residual_at, rail_frame, ring_apply,
                                 ring_prepare, ring_scratch, wheel_frame)
from rail_env.mbs.forces.wheel_rail import (N_OUT, O_FX, O_FY, O_FZ, O_N, O_NCONTACT, O_P, O_PMAX, O_TX,
                                            O_TZ, O_YC, O_YQ, crown_loads)

#: the per-wheel outputs the detailed element gives (the others, u and the creepages of the
#: heaviest patch, stay the fast element's)
DETAILED_OUTPUTS = (O_FX, O_FY, O_FZ, O_P, O_N, O_YQ, O_PMAX, O_TX, O_TX + 1, O_TZ, O_YC, O_NCONTACT)


def element(model, n: int, grid: float | None = None, cache: dict | None = None):
    """A `DetailedElement` for n coaches of the model (grid: default ``model.detailed_grid``;
    tolerance ``model.detailed_tol``); with ``cache`` (a State's ``extra``) made once per (n,
    grid, tolerance) and kept there: it holds the warm starts and the last fields."""
    from rail_env.contact.element import DetailedElement

    grid = model.detailed_grid if grid is None else grid
    key = ("detailed_element", int(n), float(grid), float(model.detailed_tol))
    el = None if cache is None else cache.get(key)
    if el is None:
        el = DetailedElement(n, len(model.arrays.ws_dof), track=model.contact_geometry.track,
                             material=model.material, grid=grid, tol=model.detailed_tol)
        if cache is not None:
            cache[key] = el
    return el


def pose_velocity(model, Y, speed, loads=None):
    """(pose (n, n_ws, 2, 4), velocity (n, n_ws, 2, 6)) of every wheel relative to its track body
    for state vectors Y (n, n_y) at running speeds (n,) [m/s]: y, z, roll, yaw [m, rad] and the
    forward speed V + ẋ (so that ξ matches the fast element's), ẏ, ż, roll rate, yaw rate, χ̇ —
    from the wheel and rail frames of `bodies` (`wheel_frame`, `rail_frame`): the frame the
    wheel's profile is fixed in, the axle's for a rigid wheelset. An elastic wheelset's frames
    also carry its static correction (`static_correction_pose`) under ``loads``, the fast
    element's per-wheel outputs (n, n_ws, 2, N_OUT) at the same states (None: the static loads)."""
    a = model.arrays
    Y = np.ascontiguousarray(np.atleast_2d(Y), dtype=float)
    n = Y.shape[0]
    pose = np.zeros((n, len(a.ws_dof), 2, 4))
    vel = np.zeros((n, len(a.ws_dof), 2, 6))
    _pose_velocity(a, Y, np.broadcast_to(np.asarray(speed, dtype=float), (n,)).copy(), pose, vel)
    if model.elastic_wheelset is not None:
        pose[..., :3] += static_correction_pose(model, Y, loads)
    if model.elastic_track is not None:
        pose[..., :3] += rail_correction_pose(model, Y, loads)
    return pose, vel


def rail_correction_pose(model, Y, loads=None) -> np.ndarray:
    """(n, n_ws, 2, 3) change (y, z, roll) [m, m, rad] of each wheel's pose relative to its rail by
    the elastic track's static correction: the rail frame (`bodies.rail_frame`) moved by the
    residual flexibility's crown displacement (`track.modal`) under the wheel's load on the rail
    — from ``loads`` (n, n_ws, 2, N_OUT), the fast element's outputs at the states Y (n, n_y), or
    the static wheel load (None) — and by the other wheels' static loads through the cut modes,
    so the detailed contact sees the same static correction as the fast element
    (`bodies.rail_compliance`)."""
    a, mt = model.arrays, model.elastic_track
    Y = np.atleast_2d(Y)
    n, n_ws = Y.shape[0], model.n_wheelsets
    if loads is None:
        loads = np.zeros((n, n_ws, 2, N_OUT))
        loads[..., O_FZ] = model.static_wheel_load
        loads[..., O_YC] = a.rt_crown
    L = crown_loads(a, loads)[0]
    xres = np.array([cross_residual_at(a, float(y[a.rt_dof])) for y in Y])
    out = np.zeros((n, n_ws, 2, 3))
    r0 = a.wr_r0
    for m in range(n):
        for i in range(n_ws):
            x = a.rt_x0[i] + Y[m, a.rt_dof]
            for s in range(2):
                # crown (u_x, u_y, u_z, θ): own load, and the other wheels' through the cut modes
                u = mt.residual_at(x, s) @ L[m, i, s] + xres[m, i, s]
                dy, dz, dphi = u[1], u[2] - a.rt_crown[s] * u[3], u[3]  # the rail frame's change
                out[m, i, s] = (-dy + r0 * dphi, -dz, -dphi)
    return out


def static_correction_pose(model, Y=None, loads=None) -> np.ndarray:
    """(n, n_ws, 2, 3) change (y, z, roll) [m, m, rad] of each wheel's profile frame by the static
    correction (`residual_deformation`), the roll about the contact coupling node as in
    `bodies.wheel_frame`. So the detailed contact's normal stiffness includes the same series
    compliance as the fast element's, and their held difference stays small (`multirate`)."""
    u = residual_deformation(model, Y, loads)
    rc, bc = model.arrays.ew_node
    out = np.empty_like(u)
    out[..., 0] = u[..., 0] - rc * u[..., 2]
    out[..., 1] = u[..., 1] - np.array([bc, -bc]) * u[..., 2]
    out[..., 2] = u[..., 2]
    return out


def residual_deformation(model, Y=None, loads=None) -> np.ndarray:
    """(n, n_ws, 2, 3) the static correction's deformation (y, z, roll) [m, m, rad] at each wheel's
    contact coupling node: the residual flexibility of an elastic wheelset's truncated modes
    under the wheel's own contact load as it is — from ``loads`` (n, n_ws, 2, N_OUT), the fast
    element's outputs at the states Y (n, n_y): lateral and vertical force and their moment about
    the node — and the other coupling loads at their static values (`ElasticWheelset.static_loads`),
    as the fast element's correction (`bodies.contact_compliance`, the same model arrays: the
    node's residual flexibility ``ew_res`` under its own load plus ``ew_res_static``, the other
    loads' share); with ``loads`` None all static ((1, 1, 2, 3)). Zeros without the correction."""
    a = model.arrays
    shape = (1, 1) if loads is None else loads.shape[:2]
    out = np.zeros(shape + (2, 3))
    if model.elastic_wheelset is None or not np.any(a.ew_res):
        return out
    bc = a.ew_node[1]
    for s in range(2):
        own = np.zeros(shape + (3,))  # (F_y, F_z, M_x about the node) of the wheel's contact
        if loads is None:
            own[..., 1] = model.static_wheel_load
        else:
            fy, fz = loads[..., s, O_FY], loads[..., s, O_FZ]
            y_ws = np.atleast_2d(Y)[:, a.ws_dof + 1]  # O_YC is from the centre line, as the wheelset's y
            dy = np.where(fz > 0.0, loads[..., s, O_YC] - y_ws - (1.0 - 2.0 * s) * bc, 0.0)  # from the node
            own[..., 0], own[..., 1], own[..., 2] = fy, fz, dy * fz
        out[..., s, :] = a.ew_res_static[s] + own @ a.ew_res[s].T
    return out


@njit(cache=True)
def _pose_velocity(A, Y, speed, pose, vel):
    n_q = A.n_q
    rs = ring_scratch(A)
    for m in range(Y.shape[0]):
        q = Y[m, :n_q]
        v = Y[m, n_q:2 * n_q]
        ring_prepare(A, q, v, rs)
        for i in range(A.ws_dof.shape[0]):
            for s in range(2):  # a rigid wheelset's two wheels share the axle frame
                ws, wv = wheel_frame(A, q, v, i, s)
                tr, tv = rail_frame(A, q, v, i, s, rs)
                p = pose[m, i, s]
                p[0] = ws[0] - tr[0] + A.wr_r0 * tr[2]
                p[1] = ws[1] - tr[1]
                p[2] = ws[2] - tr[2]
                p[3] = ws[3]
                w = vel[m, i, s]
                # the element's lateral slip is ẏ + r_0 × (relative roll rate) (`creepage`), but
                # the rail's roll about its top does not move the rail's material laterally
                # there: + r_0 φ̇_t keeps its slip the fast element's ẏ + r_0 φ̇ − ẏ_t (and
                # makes w[1] the rate of p[0]); a ring track's head rolls fast
                w[0] = speed[m] + wv[0] - tv[0]
                w[1] = wv[1] - tv[1] + A.wr_r0 * tv[3]
                w[2] = wv[2] - tv[2]
                w[3] = wv[3] - tv[3]
                w[4] = wv[5]
                w[5] = wv[4]


def evaluate_detailed(model, y, speed, grid=None, mu=None):
    """Detailed forces and creep forces (n_ws, 2, 3) [N], frictional power (n_ws, 2) [W], peak
    pressure (n_ws, 2) [Pa] and the per-wheel patch fields ({(wheelset, side): [dict, …]},
    `DetailedElement.fields`) for one coach's state vector y (n_y,) at the running speed [m/s]
    and friction coefficient mu [-] (default: the model's)."""
    mu = model.parameters.friction_coefficient if mu is None else float(mu)
    el = element(model, 1, grid)
    Y = np.ascontiguousarray(np.asarray(y, dtype=float)[None, :])
    loads = None
    if model.elastic_wheelset is not None or model.elastic_track is not None:  # static corrections under the fast loads
        from rail_env.mbs.forces.wheel_rail import generalised_forces as fast_forces

        Q, loads = np.zeros((1, model.n_q)), np.zeros((1, model.n_wheelsets, 2, N_OUT))
        fast_forces(model.arrays, Y, np.array([float(speed)]), np.array([mu]), Q, loads)
    pose, vel = pose_velocity(model, Y, np.array([float(speed)]), loads)
    o = el.evaluate(pose, vel, mu)
    fields = {(i, s): el.fields(0, i, s) for i in range(pose.shape[1]) for s in range(2)}
    return o.force[0], o.creep_force[0], o.power[0], o.max_pressure[0], fields


@njit(cache=True)
def _assemble(A, Y, r0, pose, force, moment, ref, creep, power, pmax, normal, patches, Q, W):
    rs = ring_scratch(A)
    for m in range(Y.shape[0]):
        Q[m, :] = 0.0
        q = Y[m, :A.n_q]
        ring_prepare(A, q, q, rs)
        for i in range(A.ws_dof.shape[0]):
            for s in range(2):
                sig = 1.0 if s == 0 else -1.0
                tr = rail_frame(A, q, q, i, s, rs)[0]
                yt = tr[0]
                F = force[m, i, s]
                R = ref[m, i, s]  # relative to the track body's reference
                M = moment[m, i, s]  # about R
                # R from the wheelset centre (0, y, r0 + z) relative to the track body: the
                # WHEELSET body's (an elastic wheel's profile frame is moved by its modes)
                d = A.dof[A.wr_ws[i]]
                lx = R[0]
                ly = R[1] - (q[d + 1] - tr[0] + A.wr_r0 * tr[2])
                lz = R[2] - (r0 + (q[d + 2] - tr[1]))
                apply_wheel_wrench(A, Q[m], i, s, lx, ly, lz, F[0], F[1], F[2], M[0] + ly * F[2] - lz * F[1],
                                   M[1] + lz * F[0] - lx * F[2], M[2] + lx * F[1] - ly * F[0])
                apply_rail_reaction(A, Q[m], i, s, R[1], R[2], F[0], F[1], F[2], q, rs)
                w = W[m, i, s]
                w[O_FX] = F[0]
                w[O_FY] = F[1]
                w[O_FZ] = F[2]
                w[O_P] = power[m, i, s]
                w[O_N] = normal[m, i, s]
                w[O_YQ] = -sig * F[1] / F[2] if F[2] > 1.0 else 0.0
                w[O_PMAX] = pmax[m, i, s]
                w[O_TX] = creep[m, i, s, 0]
                w[O_TX + 1] = creep[m, i, s, 1]
                w[O_TZ] = creep[m, i, s, 2]
                w[O_YC] = yt + R[1] if patches[m, i, s] > 0 else 0.0
                w[O_NCONTACT] = patches[m, i, s]
        ring_apply(A, rs, q, Q[m])


def generalised_forces(model, Y, pose, o):
    """The detailed element's result ``o`` (`ElementOutput`, solved at ``pose`` (N, n_ws, 2, 4) of
    the states Y (N, n_y)) as generalised forces Q (N, n_q) — the force of the rail on each wheel
    at its contact reference point plus the moment about it, moved to the wheelset's centre, and
    their reaction on the track body — and per-wheel outputs W (N, n_ws, 2, N_OUT) in the fast
    element's layout (the fields of `DETAILED_OUTPUTS`; the others zero)."""
    a = model.arrays
    n = Y.shape[0]
    Q = np.zeros((n, a.n_q))
    W = np.zeros((n, len(a.ws_dof), 2, N_OUT))
    r0 = float(model.contact_geometry.track.tables[2][C_R0])  # the element's wheelset centre height
    _assemble(a, np.ascontiguousarray(Y), r0, pose, o.force, o.moment, o.reference, o.creep_force,
              o.power, o.max_pressure, o.normal_force, o.patches.astype(float), Q, W)
    return Q, W


def compare(model, states, speeds, wheel_outputs):
    """Fast-vs-detailed at identical kinematics: for state vectors ``states`` (n, n_y), speeds
    (n,) [m/s] and the fast element's per-wheel outputs (n, n_ws, 2, N_OUT), returns a dict with
    the creep (tangential) forces of both, (n, n_ws, 2, 3) [N], and the total frictional power
    of both per sample (n,) [W]."""
    det_F, det_P, fast_F, fast_P = [], [], [], []
    for y, V, w in zip(states, speeds, wheel_outputs):
        _, T, P, _, _ = evaluate_detailed(model, y, V)
        det_F.append(T)
        det_P.append(P.sum())
        fast_F.append(w[..., O_TX:O_TZ + 1])
        fast_P.append(w[..., O_P].sum())
    det_F, fast_F = np.array(det_F), np.array(fast_F)
    return {"detailed_force": det_F, "fast_force": fast_F, "detailed_power": np.array(det_P),
            "fast_power": np.array(fast_P)}


def creep_force_error(res) -> float:
    """Relative RMS difference of the creep-force vectors over all wheels and samples, normalised
    by the RMS of the detailed ones [-]."""
    d = res["detailed_force"]
    f = res["fast_force"]
    return float(math.sqrt(np.mean((f - d) ** 2) / np.mean(d ** 2)))


def power_error(res) -> float:
    """Relative difference of the mean total frictional power [-]."""
    return float(res["fast_power"].mean() / res["detailed_power"].mean() - 1.0)
