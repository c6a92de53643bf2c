"""Time per stage of the fast coach's step (issue #15): each force element of `rhs.rhs_inline`
(with elastic wheelsets, issue #16, their own forces; their kinematics are in the wheel–rail
element's frames and their bearing columns in the springs' rows; with the elastic ring track its
own forces and, inside the wheel–rail element, its two passes over the mode shapes),
the kinematics the wheel–rail element reads (`bodies.wheel_frame`, `rail_frame`), the monitors,
the whole right-hand side, an RK4 step with the monitors, each in its own compiled loop of
``reps`` evaluations at one state of the 410 km/h limit cycle (the loops write into Q, so the
work is not optimised away; the kernels are the package's own, inlined here as in the step).
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from rail_env.mbs.forces.actuators import SEMI_ACTIVE, actuator_forces
from rail_env.mbs.forces.bump_stop import bump_stop_forces
from rail_env.mbs.forces.friction_yaw import friction_yaw_forces, project
from rail_env.mbs.forces.spring_damper import spring_damper_forces
from rail_env.mbs.forces.wheel_rail import contact_forces, side_pose
from rail_env.mbs.forces.yaw_damper import yaw_damper_forces
from rail_env.mbs.integrators import Members, Outputs, _advance_one, _scratch
from rail_env.mbs.monitors import derailment, divergence, nadal_limit
from rail_env.mbs.bodies import elastic_forces, gyroscopic, rail_frame, ring_apply, ring_prepare, wheel_frame
from rail_env.mbs.track.coupling import ring_forces, ring_load
from rail_env.mbs.rhs import _work, held_corrections, rhs_inline

STAGES = ("springs and dampers", "bump stops", "dry-friction yaw joint", "yaw dampers", "actuators",
          "wheel–rail fast", "held corrections", "gyroscopic", "elastic wheelsets' own forces (elastic_forces)",
          "kinematics: wheel and rail frames of the 8 wheels (inside wheel–rail fast)",
          "elastic ring track's own forces (ring_forces)",
          "ring track: rail-mode coordinates from its modes (ring_prepare, inside wheel–rail fast)",
          "ring track: the wheels' loads to its modal forces (ring_apply, inside wheel–rail fast)",
          "monitors: divergence and derailment (once per step)", "right-hand side (all of them)",
          "RK4 step with monitors")


# without reference counting, as the package's own loops (`integrators`): with it, every call
# that passed the model tuple cost an atomic increment and decrement per array (a loop overhead
# of ≈ 0.2 µs per stage, and the non-inlined `rhs` measured at twice the right-hand side)
@njit(cache=True, _nrt=False)
def _loop(which, reps, A, y, V, u, mu, hq, hw, ydot, w, timer, flags):
    n = A.n_q
    q = y[:n]
    v = y[n:2 * n]
    xd = y[2 * n:2 * n + A.n_yd]
    z = y[2 * n + A.n_yd:]
    Q, wheel, branch, stroke, force, scr, rs = w
    acc = 0.0
    q0 = q[0]
    v0 = v[0]
    for _ in range(reps):
        # the state depends on the last result (by nothing numerically): without it, the
        # compiler hoists a stage whose inputs do not change out of the loop
        q[0] = q0 + acc * 1e-300
        v[0] = v0 + acc * 1e-300
        if which == 0:
            spring_damper_forces(A, q, v, Q)
        elif which == 1:
            bump_stop_forces(A, q, v, Q)
        elif which == 2:
            friction_yaw_forces(A, q, v, z, ydot[2 * n + A.n_yd:], Q)
        elif which == 3:
            yaw_damper_forces(A, q, v, xd, ydot[2 * n:2 * n + A.n_yd], u, A.act_mode == SEMI_ACTIVE, stroke,
                              force, Q)
        elif which == 4:
            actuator_forces(A, u, Q)
        elif which == 5:
            contact_forces(A, q, v, V, mu, Q, wheel, branch, scr, rs)
        elif which == 6:
            held_corrections(hq, hw, Q, wheel)
        elif which == 7:
            gyroscopic(A, v, Q)
        elif which == 8:
            elastic_forces(A, q, v, Q)
        elif which == 9:
            ring_prepare(A, q, v, rs)
            for i in range(A.wr_ws.shape[0]):
                for s in range(2):
                    ws, wv = wheel_frame(A, q, v, i, s)
                    tr, tv = rail_frame(A, q, v, i, s, rs)
                    ul, phl, psl, zrel = side_pose(1.0 - 2.0 * s, A.wr_r0, ws, tr)
                    Q[0] += ul + phl + psl + zrel + wv[0] + wv[4] + wv[5] + tv[0]
        elif which == 10:
            ring_forces(A, q, v, Q)
        elif which == 11:
            ring_prepare(A, q, v, rs)
            Q[0] += rs[0, 0]
        elif which == 12:
            if A.rt_dof >= 0:
                for i in range(A.wr_ws.shape[0]):  # the loads of a step: every wheel on its rail
                    for s in range(2):
                        ring_load(A, rs, i, s, 1e3, 1e3, 5e4, 10.0)
            ring_apply(A, rs, q, Q)
        elif which == 13:
            Q[0] += divergence(A, y)
            derailment(A, wheel, nadal_limit(A, mu), 5e-4, timer, flags)
        else:
            rhs_inline(A, y, V, 0.0, u, mu, hq, hw, ydot, w)  # inlined, as in the step
        acc += Q[0] + ydot[0]
    return acc


def measure(model, state, reps: int = 20_000, repeat: int = 5) -> dict:
    """{stage: median time per evaluation [s]} at ``state`` (one coach) of ``model`` (fast)."""
    a = model.arrays
    y = state.y[0].copy()
    u = np.zeros(a.n_act)
    hq = np.zeros(a.n_q)
    hw = np.zeros((model.n_wheelsets, 2, 16))
    V = float(state.speed[0])
    mu = float(state.mu[0]) if state.mu is not None else model.parameters.friction_coefficient
    out = {}
    scratch = (np.zeros(y.shape[0]), _work(a), np.zeros((model.n_wheelsets, 2)), np.zeros(3, np.int64))
    for k, name in enumerate(STAGES[:-1]):
        _loop(k, 10, a, y, V, u, mu, hq, hw, *scratch)
        ts = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            _loop(k, reps, a, y, V, u, mu, hq, hw, *scratch)
            ts.append((time.perf_counter() - t0) / reps)
        out[name] = float(np.median(ts))
    # an RK4 step with the monitors: n steps of _advance_one from a copy of the state
    n = 2000
    n_ws = model.n_wheelsets
    sc = _scratch(a, y.shape[0], (n_ws, 2, 16), (n_ws, 2))
    O = Outputs(np.zeros((1, n_ws, 2, 16)), np.zeros((1, n_ws, 2, a.wr_table.shape[1], 4)), np.zeros((1, a.n_yd)),
                np.zeros((1, a.n_yd)), np.zeros((1, a.n_q)), np.zeros((1, n_ws, 2)))
    ts = []
    for _ in range(repeat + 1):
        B = Members(y[None, :].copy(), np.zeros(1), np.array([V]), np.zeros(1), u[None, :], np.array([mu]),
                    hq[None, :], hw[None], np.zeros((1, n_ws, 2)), np.zeros((1, 3), np.int64))
        t0 = time.perf_counter()
        _advance_one(a, B, O, 0, n, model.dt, sc)
        ts.append((time.perf_counter() - t0) / n)
    ts = ts[1:]  # the first compiles
    out[STAGES[-1]] = float(np.median(ts))
    return out
