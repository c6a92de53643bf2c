"""Linear spring–dampers: translational (primary, secondary suspension, track to ground) and
rotational (anti-roll bar, track roll).

Translational element between point P0 on body 0 and P1 on body 1, diagonal in the track axes:
d = u(P0) − u(P1) = B q [m] (B: 3 sparse rows precomputed from the body kinematics), force on
body 0  F = f0 − K d − C ḋ (opposite on body 1), generalised force Bᵀ F. f0 [N] is the preload
that carries the static weight at the nominal position (so the coach is in equilibrium at q = 0
and sinks only with the track). Potential ½ dᵀK d − f0·d.

Rotational element about one axis: Δ = θ0 − θ1 = b q [rad], moment M = −k Δ − c Δ̇ on body 0.

All of them are linear, so they are assembled once into the sparse generalised stiffness and
damping matrices K = Σ Bᵀ k B, C = Σ Bᵀ c B and the preload vector Bᵀ f0 (CSR, one sparsity
pattern): the kernel is Q += Bᵀf0 − K q − C q̇.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rail_env.mbs.bodies import INDEX, jacobian_rows, pack_rows, rotation_row  # noqa: F401


def translational_rows(elements, kin):
    """Packed rows (3 per element) of d = u(P0) − u(P1); kin = (kind, dof, parent_dof, pivot, n_q)."""
    kind, dof, parent_dof, pivot, n_q = kin
    rows = []
    for e in elements:
        (b0, b1), (a0, a1) = e["bodies"], e["offsets"]
        rows += jacobian_rows(kind, dof, parent_dof, pivot, n_q, b0, tuple(a0), b1, tuple(a1))
    return pack_rows(rows)


def build(elements, rot_elements, kin, point_modes=None):
    """Arrays for the kernel. elements: dicts with bodies (b0, b1), offsets (a0, a1) (3,) [m],
    k (3,) [N/m], c (3,) [N s/m], f0 (3,) [N]; rot_elements: dicts with bodies, axis
    (0 roll, 1 pitch, 2 yaw), k [N m/rad], c [N m s/rad]. point_modes(body, offset): the modal
    columns of a point's displacement on a flexible body, [(coordinate, (3,) values)] (an
    elastic wheelset's bearings; `model`), or None."""
    kind, dof, parent_dof, pivot, n_q = kin
    rows, k, c, f0 = [], [], [], []
    for e in elements:
        (b0, b1), (a0, a1) = e["bodies"], e["offsets"]
        r3 = jacobian_rows(kind, dof, parent_dof, pivot, n_q, b0, tuple(a0), b1, tuple(a1))
        if point_modes is not None:
            for body, offset, sign in ((b0, a0, 1.0), (b1, a1, -1.0)):
                for j, col in point_modes(body, offset):
                    for r in range(3):
                        if col[r] != 0.0:
                            r3[r].append((int(j), sign * float(col[r])))
        rows += r3
        k += list(e["k"])
        c += list(e["c"])
        f0 += list(e.get("f0", (0.0, 0.0, 0.0)))
    for e in rot_elements:
        rows.append(rotation_row(kind, dof, parent_dof, n_q, *e["bodies"], e["axis"]))
        k.append(e["k"])
        c.append(e["c"])
        f0.append(0.0)
    B = np.zeros((len(rows), n_q))
    for r, row in enumerate(rows):
        for j, x in row:
            B[r, j] += x
    k, c, f0 = np.array(k, float), np.array(c, float), np.array(f0, float)
    K = B.T @ (k[:, None] * B)
    Cm = B.T @ (c[:, None] * B)
    pattern = (K != 0.0) | (Cm != 0.0)
    ptr = np.concatenate([[0], np.cumsum(pattern.sum(axis=1))]).astype(INDEX)
    r_idx, c_idx = np.nonzero(pattern)
    return {"sd_ptr": ptr, "sd_col": c_idx.astype(INDEX), "sd_K": K[r_idx, c_idx].copy(),
            "sd_C": Cm[r_idx, c_idx].copy(), "sd_f0": B.T @ f0}


@njit(cache=True, inline="always")
def spring_damper_forces(A, q, v, Q):
    """Q += Bᵀf0 − K q − C q̇ (all linear spring–dampers)."""
    ptr, col, K, C = A.sd_ptr, A.sd_col, A.sd_K, A.sd_C
    for i in range(ptr.shape[0] - 1):
        s = A.sd_f0[i]
        for j in range(ptr[i], ptr[i + 1]):
            s -= K[j] * q[col[j]] + C[j] * v[col[j]]
        Q[i] += s


@njit(cache=True)
def spring_damper_energy(A, q):
    """Potential energy ½ qᵀK q − (Bᵀf0)ᵀ q of the linear springs [J]."""
    e = 0.0
    for i in range(A.sd_ptr.shape[0] - 1):
        s = 0.0
        for j in range(A.sd_ptr[i], A.sd_ptr[i + 1]):
            s += A.sd_K[j] * q[A.sd_col[j]]
        e += 0.5 * q[i] * s - A.sd_f0[i] * q[i]
    return e
