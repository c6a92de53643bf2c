"""The wheel–rail element, contact="detailed": the paper's contact model (§2.3) at the wheelset's
pose — interpenetration field and rigid slip of each patch (rail_env.contact.gap, Fig. 7), the
normal problem on the grid (rail_env.contact.solve_normal, eq. 33/37) at the pose's approach,
and the tangential problem (rail_env.contact.solve_tangential, eq. 40–42, steady rolling) —
for every wheel of every coach. Slow (Python geometry plus two grid solvers per patch, tens of ms
per wheel), so it is evaluated once per `step` on the trajectory the fast element integrates:

    step(model_detailed, state, ...)  →  integrate with the fast element, then replace the
    outputs (contact forces, frictional power, peak pressure) by the detailed solution at the
    end state (``out.info["detailed"] = True``).

That is the comparison the issue asks for — both contact models at identical kinematics — and
gives the Fig. 16 pressures; coupling the detailed forces back into the equations of motion at
every Runge–Kutta stage is left for later (it would cost ~10⁴ × the fast right-hand side).
"""

from __future__ import annotations

import math

import numpy as np

from rail_env.mbs.forces.wheel_rail import O_FX, O_FZ, O_N, O_P, O_PMAX, O_TX, O_TZ, O_YQ

#: grid element size of the detailed solution [m] (paper §3: Δa = 0.75 mm)
GRID = 0.75e-3


def wheel_detailed(track, pose, velocity, side, mu, material, grid=GRID):
    """Detailed contact of one wheel: (force (3,) of the rail on the wheel in the track frame [N],
    creep (tangential) force (3,) [N], frictional power [W], peak pressure [Pa], list of
    (PatchGeometry, NormalSolution, TangentialSolution)). No contact gives zeros.

    Narrow patches (flange root, flange) are solved again on a finer grid (grid/2, then grid/4)
    until every loaded patch is resolved (`NormalSolution.resolved`: at least
    MIN_ELEMENTS_ACROSS elements in both directions, below which the grid solvers' pressure is
    not meaningful)."""
    import warnings

    for g in (grid, grid / 2):
        with warnings.catch_warnings():  # a coarse attempt that is refined anyway need not warn
            warnings.simplefilter("ignore", RuntimeWarning)
            result, resolved = _wheel_on_grid(track, pose, velocity, side, mu, material, g)
        if resolved:
            return result
    return _wheel_on_grid(track, pose, velocity, side, mu, material, grid / 4)[0]


def _wheel_on_grid(track, pose, velocity, side, mu, material, g):
    """`wheel_detailed` on one grid size g [m]; returns (result, resolved) — resolved: every loaded
    patch is (`NormalSolution.resolved`; a grid too coarse for the gap field counts as not
    resolved)."""
    from rail_env.contact.gap import contact_patches
    from rail_env.contact.normal import solve_normal
    from rail_env.contact.tangential import solve_tangential

    zero = (np.zeros(3), np.zeros(3), 0.0, 0.0, [])
    try:
        patches = contact_patches(track, pose, side, dx=g, velocity=velocity)
    except ValueError as exc:
        if "finer grid" not in str(exc):
            return zero, True
        return zero, False
    F = np.zeros(3)
    T = np.zeros(3)
    P = 0.0
    pmax = 0.0
    sols = []
    resolved = True
    for pg in patches:
        if pg.approach <= 0.0:
            continue
        ns = solve_normal(pg.gap, pg.dx, pg.dy, material, approach=pg.approach)
        if ns.force <= 0.0:
            continue
        resolved = resolved and ns.resolved
        # x, y: the spin slip and Mz are about the patch origin, not the (off-centre) grid centre
        ts = solve_tangential(ns, creepage=pg.creepage, mu=mu, velocity=pg.speed, material=material,
                              x=pg.x, y=pg.y)
        ax = pg.axes  # rows: patch x, y, z in the track frame
        t = ts.force[0] * ax[0] + ts.force[1] * ax[1]
        T += t
        F += t + ns.force * ax[2]
        P += ts.power
        pmax = max(pmax, float(ns.pressure.max()))
        sols.append((pg, ns, ts))
    return (F, T, P, pmax, sols), resolved


def poses(model, y):
    """[(WheelsetPose, velocity keywords)] of every wheelset relative to its track body, for one
    coach's state vector y (n_y,), and the WheelsetVelocity class. The keywords include x_dot,
    the wheelset's longitudinal velocity in the moving frame [m/s]: the forward speed of the
    wheelset is V + x_dot (`evaluate_detailed`); without it ξ would differ from the fast
    element's by x_dot/V (≈ 7e-4 in hunting)."""
    from rail_env.contact.gap import WheelsetVelocity
    from rail_env.contact.geometry import WheelsetPose

    a = model.arrays
    n = a.n_q
    out = []
    for i, d in enumerate(a.ws_dof):
        bt = a.wr_track[i]
        t = np.zeros(3)
        td = np.zeros(3)
        if bt >= 0:
            t = y[a.dof[bt]:a.dof[bt] + 3]
            td = y[n + a.dof[bt]:n + a.dof[bt] + 3]
        q, v = y[d:d + 6], y[n + d:n + d + 6]
        pose = WheelsetPose(y=q[1] - t[0] + a.wr_r0 * t[2], z=q[2] - t[1], roll=q[3] - t[2], yaw=q[5])
        out.append((pose, dict(x_dot=v[0], y_dot=v[1] - td[0], z_dot=v[2] - td[1], roll_rate=v[3] - td[2],
                               yaw_rate=v[5], chi_dot=v[4])))
    return out, WheelsetVelocity


def evaluate_detailed(model, y, speed, grid=GRID, mu=None):
    """Detailed forces and creep forces (n_ws, 2, 3) [N], frictional power (n_ws, 2) [W], peak
    pressure (n_ws, 2) [Pa] and the per-wheel solutions for one coach's state vector y at the
    running speed [m/s] and friction coefficient mu [-] (default: the model's)."""
    track = model.contact_geometry.track
    mu = model.parameters.friction_coefficient if mu is None else float(mu)
    pv, WV = poses(model, y)
    n_ws = len(pv)
    F = np.zeros((n_ws, 2, 3))
    T = np.zeros((n_ws, 2, 3))
    P = np.zeros((n_ws, 2))
    pm = np.zeros((n_ws, 2))
    sols = {}
    for i, (pose, vel) in enumerate(pv):
        vel = dict(vel)
        velocity = WV(V=float(speed + vel.pop("x_dot")), **{k: float(x) for k, x in vel.items()})
        for s in range(2):
            F[i, s], T[i, s], P[i, s], pm[i, s], sols[(i, s)] = wheel_detailed(track, pose, velocity, s, mu, model.material,
                                                                      grid)
    return F, T, P, pm, sols


def step_detailed(model, state, control, n_sub, out):
    """`dynamics.step` for contact="detailed" (module docstring)."""
    import dataclasses

    from rail_env.mbs.dynamics import step

    fast = dataclasses.replace(model, contact="fast")
    out = step(fast, state, control, n_sub, out)
    for m in range(state.n):
        if state.diverged[m]:
            continue
        F, T, P, pm, _ = evaluate_detailed(model, state.y[m], state.speed[m], mu=state.mu[m])
        w = out.wheel[m]
        w[..., O_FX:O_FZ + 1] = F
        w[..., O_TX:O_TZ + 1] = T
        w[..., O_P] = P
        w[..., O_PMAX] = pm
        w[..., O_N] = np.linalg.norm(F, axis=-1)
        sig = np.array([1.0, -1.0])
        with np.errstate(divide="ignore", invalid="ignore"):
            w[..., O_YQ] = np.where(F[..., 2] > 1.0, -sig * F[..., 1] / F[..., 2], 0.0)
        out.frictional_power[m] = P
    out.info = {"detailed": True}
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
