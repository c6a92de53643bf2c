"""The wheel–rail element, contact="detailed": the paper's contact model (§2.3) at the wheelset's
pose — interpenetration field and rigid slip of each patch (Fig. 7), the normal problem on the
grid (eq. 33/37) at the pose's approach and the tangential problem (eq. 40–42, steady rolling) —
for every wheel of every coach, in one compiled call of the batched element
(`rail_env.contact.element.DetailedElement`, warm-started from the previous call).

It is still evaluated once per `step` on the trajectory the fast element integrates:

    step(model_detailed, state, ...)  →  integrate with the fast element, then replace the
    outputs (contact forces, frictional power, peak pressure) by the detailed solution at the
    end state (``out.info["detailed"] = True``, ``out.info["converged"]`` (N,) the solvers').

That is the comparison of both contact models at identical kinematics and gives the Fig. 16
pressures; the coupling of the detailed forces into the equations of motion is the next step.
"""

from __future__ import annotations

import math

import numpy as np

from rail_env.mbs.forces.wheel_rail import O_FX, O_FZ, O_N, O_P, O_PMAX, O_TX, O_TZ, O_YQ

#: grid element size of the detailed solution [m] (paper §3: Δa = 0.75 mm)
GRID = 0.75e-3


def element(model, n: int, grid: float = GRID, cache: dict | None = None):
    """A `DetailedElement` for n coaches of the model; with ``cache`` (a State's ``extra``) made
    once per (n, grid) and kept there: it holds the warm starts and the last fields."""
    from rail_env.contact.element import DetailedElement

    key = ("detailed_element", int(n), float(grid))
    el = None if cache is None else cache.get(key)
    if el is None:
        el = DetailedElement(n, len(model.arrays.ws_dof), track=model.contact_geometry.track,
                             material=model.material, grid=grid)
        if cache is not None:
            cache[key] = el
    return el


def pose_velocity(model, Y, speed):
    """(pose (n, n_ws, 4), velocity (n, n_ws, 6)) of every wheelset relative to its track body
    for state vectors Y (n, n_y) at running speeds (n,) [m/s]: y, z, roll, yaw [m, rad] and the
    forward speed V + ẋ (so that ξ matches the fast element's), ẏ, ż, roll rate, yaw rate, χ̇."""
    a = model.arrays
    nq = a.n_q
    Y = np.atleast_2d(Y)
    n = Y.shape[0]
    n_ws = len(a.ws_dof)
    pose = np.zeros((n, n_ws, 4))
    vel = np.zeros((n, n_ws, 6))
    for i, d in enumerate(a.ws_dof):
        q, v = Y[:, d:d + 6], Y[:, nq + d:nq + d + 6]
        bt = a.wr_track[i]
        t = Y[:, a.dof[bt]:a.dof[bt] + 3] if bt >= 0 else np.zeros((n, 3))
        td = Y[:, nq + a.dof[bt]:nq + a.dof[bt] + 3] if bt >= 0 else np.zeros((n, 3))
        pose[:, i] = np.stack([q[:, 1] - t[:, 0] + a.wr_r0 * t[:, 2], q[:, 2] - t[:, 1], q[:, 3] - t[:, 2],
                               q[:, 5]], axis=-1)
        vel[:, i] = np.stack([np.asarray(speed) + v[:, 0], v[:, 1] - td[:, 0], v[:, 2] - td[:, 1],
                              v[:, 3] - td[:, 2], v[:, 5], v[:, 4]], axis=-1)
    return pose, vel


def evaluate_detailed(model, y, speed, grid=GRID, mu=None):
    """Detailed forces and creep forces (n_ws, 2, 3) [N], frictional power (n_ws, 2) [W], peak
    pressure (n_ws, 2) [Pa] and the per-wheel patch fields ({(wheelset, side): [dict, …]},
    `DetailedElement.fields`) for one coach's state vector y (n_y,) at the running speed [m/s]
    and friction coefficient mu [-] (default: the model's)."""
    mu = model.parameters.friction_coefficient if mu is None else float(mu)
    el = element(model, 1, grid)
    pose, vel = pose_velocity(model, np.asarray(y)[None, :], np.array([float(speed)]))
    o = el.evaluate(pose, vel, mu)
    fields = {(i, s): el.fields(0, i, s) for i in range(pose.shape[1]) for s in range(2)}
    return o.force[0], o.creep_force[0], o.power[0], o.max_pressure[0], fields


def step_detailed(model, state, control, n_sub, out):
    """`dynamics.step` for contact="detailed" (module docstring)."""
    import dataclasses

    from rail_env.mbs.dynamics import step

    fast = dataclasses.replace(model, contact="fast")
    out = step(fast, state, control, n_sub, out)
    live = ~np.asarray(state.diverged, bool)
    el = element(model, state.n, cache=state.extra)
    pose, vel = pose_velocity(model, state.y, state.speed)
    pose[~live] = 0.0  # a frozen member is evaluated at the nominal pose, and its outputs kept
    vel[~live, :, 0] = np.maximum(vel[~live, :, 0], 1.0)
    mu = state.mu if state.mu is not None else model.parameters.friction_coefficient
    o = el.evaluate(pose, vel, mu)
    w = out.wheel
    w[live, ..., O_FX:O_FZ + 1] = o.force[live]
    w[live, ..., O_TX:O_TZ + 1] = o.creep_force[live]
    w[live, ..., O_P] = o.power[live]
    w[live, ..., O_PMAX] = o.max_pressure[live]
    w[live, ..., O_N] = np.linalg.norm(o.force[live], axis=-1)
    sig = np.array([1.0, -1.0])
    F = o.force[live]
    with np.errstate(divide="ignore", invalid="ignore"):
        w[live, ..., O_YQ] = np.where(F[..., 2] > 1.0, -sig * F[..., 1] / F[..., 2], 0.0)
    out.frictional_power[live] = o.power[live]
    out.info = {"detailed": True, "converged": o.converged.all(axis=(1, 2)) | ~live, "element": el}
    return out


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
