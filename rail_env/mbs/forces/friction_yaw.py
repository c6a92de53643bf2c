"""Dry-friction yaw joint between carbody and bolster (side bearers / centre pivot).

A LuGre bristle model without Stribeck effect (Canudas de Wit et al. 1995), which is dry
friction regularised in the physically meaningful way: in stick the joint is a stiff spring
σ0 (the bristle deflection z), in slip the torque saturates at the sliding torque M0:

    ż = w − |w| σ0 z / M0,     T = σ0 z + σ1 ż,      w = ψ̇_bolster − ψ̇_carbody,

torque −T on the bolster and +T on the carbody. |σ0 z| ≤ M0 is invariant, so the stick–slip
transition needs no event handling, and the explicit integrator is stable as long as it
resolves the stick mode sqrt(σ0/I) (29 Hz with the defaults) and σ0|w|/M0 (≤ 50 1/s in
hunting). σ1 = 2ζ sqrt(σ0 I) damps the stick mode.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rail_env.mbs.bodies import pack_rows, row_add, row_dot, rotation_row


def build(elements, kin):
    """elements: dicts with bodies (carbody, bolster), M0 [N m], sigma0 [N m/rad],
    sigma1 [N m s/rad]. Returns fr_* arrays (row: ψ_bolster − ψ_carbody)."""
    kind, dof, parent_dof, _, n_q = kin
    n = len(elements)
    idx, val = pack_rows([rotation_row(kind, dof, parent_dof, n_q, e["bodies"][1], e["bodies"][0], 2)
                          for e in elements])
    return {
        "fr_idx": idx, "fr_val": val,
        "fr_par": np.array([(e["M0"], e["sigma0"], e["sigma1"]) for e in elements], dtype=float).reshape(n, 3),
    }


@njit(cache=True, inline="always")
def friction_yaw_forces(A, q, v, z, zdot, Q):
    """Torques into Q; ż of the bristle states z (n_fr,) [rad] into zdot."""
    for i in range(A.fr_par.shape[0]):
        w = row_dot(A.fr_idx, A.fr_val, i, v)
        M0, s0, s1 = A.fr_par[i, 0], A.fr_par[i, 1], A.fr_par[i, 2]
        if M0 <= 0.0:
            zdot[i] = 0.0
            continue
        zd = w - abs(w) * s0 * z[i] / M0
        zdot[i] = zd
        T = s0 * z[i] + s1 * zd
        row_add(A.fr_idx, A.fr_val, i, -T, Q)


@njit(cache=True, inline="always")
def project(A, z):
    """Keep |σ0 z| ≤ M0 after an integrator step (removes the O(dt⁵) overshoot). Inlined into the
    step loop (`integrators._substeps`, which runs without reference counting)."""
    for i in range(z.shape[0]):
        M0, s0 = A.fr_par[i, 0], A.fr_par[i, 1]
        lim = M0 / s0 if s0 > 0.0 else 0.0
        if z[i] > lim:
            z[i] = lim
        elif z[i] < -lim:
            z[i] = -lim


def stick_damping(sigma0: float, inertia: float, ratio: float) -> float:
    """σ1 [N m s/rad] giving the damping ``ratio`` to the stick mode of a body of yaw inertia
    ``inertia`` [kg m²]."""
    return 2.0 * ratio * math.sqrt(sigma0 * inertia)
