"""The right-hand side ẏ = f(y) of one coach — the recipe of the model (MuJoCo mj_forward,
Brax pipeline.step): one call per stage in data-flow order, each stage a force element.

y = [q, q̇, x_d, z] (see `model`). The mass matrix is diagonal over the body coordinates
(bodies referred to their CoG and principal axes; the bolster uses its absolute yaw), so the
accelerations are M⁻¹ Q with the gyroscopic terms of the spinning wheelsets added to Q.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rail_env.mbs.bodies import elastic_energy, elastic_forces, gyroscopic, ring_scratch
from rail_env.mbs.track.coupling import ring_energy, ring_forces
from rail_env.mbs.forces.actuators import SEMI_ACTIVE, actuator_forces
from rail_env.mbs.forces.bump_stop import bump_stop_energy, bump_stop_forces
from rail_env.mbs.forces.friction_yaw import friction_yaw_forces
from rail_env.mbs.forces.spring_damper import spring_damper_energy, spring_damper_forces
from rail_env.mbs.forces.wheel_rail import N_OUT, contact_forces, wheel_rail_energy
from rail_env.mbs.forces.yaw_damper import yaw_damper_energy, yaw_damper_forces


@njit(cache=True)
def _work(A):
    """Per-coach scratch tuple: Q (n_q,), wheel (n_ws, 2, N_OUT), branch (n_ws, 2, n_branch, 4),
    yaw-damper stroke and force (n_yd,), contact scratch (n_branch, 4), the ring track's
    scratch (`bodies.ring_scratch`)."""
    n_ws = A.wr_ws.shape[0]
    return (np.zeros(A.n_q), np.zeros((n_ws, 2, N_OUT)), np.zeros((n_ws, 2, A.wr_table.shape[1], 4)),
            np.zeros(A.n_yd), np.zeros(A.n_yd), np.zeros((A.wr_table.shape[1], 4)), ring_scratch(A))


@njit(cache=True, inline="always")
def held_corrections(hq, hw, Q, wheel):
    """Add corrections held over an integration interval: generalised forces hq (n_q,) into Q and
    per-wheel outputs hw (n_ws, 2, N_OUT) into the wheel–rail element's. The multirate coupling
    of the detailed contact (`rail_env.mbs.multirate`) sets them to (detailed − fast) at its
    last solve, so that between solves the fast law supplies the increments; zero for the fast
    model (x + 0.0 is x: its trajectories keep their bits)."""
    for i in range(Q.shape[0]):
        Q[i] += hq[i]
    for i in range(wheel.shape[0]):
        for j in range(wheel.shape[1]):
            for k in range(wheel.shape[2]):
                wheel[i, j, k] += hw[i, j, k]


# without reference counting (it allocates nothing): a call that passes the model tuple A would
# otherwise increment and decrement an atomic counter per array, contended between the threads
# of a batch (`integrators`)
@njit(cache=True, _nrt=False, error_model="numpy")
def rhs(A, y, V, Vdot, u, mu, hq, hw, ydot, w):
    """ẏ into ``ydot`` for the state ``y`` (n_y,), speed V [m/s] and its rate Vdot [m/s²],
    actuator commands u (n_act,), wheel–rail friction coefficient mu [-], held corrections hq
    (n_q,) and hw (n_ws, 2, N_OUT) (`held_corrections`); w: scratch tuple (`_work`) that also
    returns the element outputs (wheel–rail forces, yaw-damper strokes and forces)."""
    rhs_inline(A, y, V, Vdot, u, mu, hq, hw, ydot, w)


@njit(cache=True, inline="always")
def rhs_inline(A, y, V, Vdot, u, mu, hq, hw, ydot, w):
    """`rhs`, inlined into the integrator's single call site (`integrators.rk4_step`): a call
    would pass the ~50 model arrays A, each as a struct of arguments, at every evaluation."""
    n = A.n_q
    q = y[:n]
    v = y[n:2 * n]
    xd = y[2 * n:2 * n + A.n_yd]
    z = y[2 * n + A.n_yd:]
    Q, wheel, branch, stroke, force, scr, rs = w
    for i in range(n):
        Q[i] = A.gforce[i] - A.xmass[i] * Vdot           # gravity, dead loads, moving frame
    spring_damper_forces(A, q, v, Q)                      # primary, secondary, anti-roll, track
    bump_stop_forces(A, q, v, Q)                          # lateral bump stops
    friction_yaw_forces(A, q, v, z, ydot[2 * n + A.n_yd:], Q)           # carbody–bolster friction
    yaw_damper_forces(A, q, v, xd, ydot[2 * n:2 * n + A.n_yd], u, A.act_mode == SEMI_ACTIVE,
                      stroke, force, Q)                   # Maxwell yaw dampers
    actuator_forces(A, u, Q)                              # issue #5 actuators
    contact_forces(A, q, v, V, mu, Q, wheel, branch, scr, rs)  # wheel–rail contact (and a ring track's load)
    held_corrections(hq, hw, Q, wheel)                    # detailed contact, multirate
    gyroscopic(A, v, Q)                                   # spinning wheelsets
    elastic_forces(A, q, v, Q)                            # elastic wheelsets' modes
    ring_forces(A, q, v, Q)                               # elastic ring track's modes
    for i in range(n):                                    # M q̈ = Q, M diagonal
        ydot[i] = v[i]
        ydot[n + i] = A.minv[i] * Q[i]
    if A.rt_dof >= 0:                                     # a ring track's distance: ṡ = V
        ydot[A.rt_dof] = V


@njit(cache=True)
def energy(A, y):
    """Mechanical energy of one coach [J]: kinetic (all coordinates, spin included) + springs
    + bump stops + yaw-damper series springs + friction bristles + Hertz + gravity (exact for
    the conservative part; the table interpolation makes the Hertz force potential to O(du))."""
    n = A.n_q
    q = y[:n]
    v = y[n:2 * n]
    e = 0.0
    for i in range(n):
        if A.minv[i] > 0.0:
            e += 0.5 * v[i] * v[i] / A.minv[i]
        e -= A.gforce[i] * q[i]
    e += spring_damper_energy(A, q) + bump_stop_energy(A, q) + wheel_rail_energy(A, q)
    e += yaw_damper_energy(A, q, y[2 * n:2 * n + A.n_yd]) + elastic_energy(A, q, v) + ring_energy(A, q)
    z = y[2 * n + A.n_yd:]
    for i in range(z.shape[0]):
        e += 0.5 * A.fr_par[i, 1] * z[i] * z[i]
    return e
