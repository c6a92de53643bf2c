"""Actuators for the environment (issue #5), one set per action mode:

- ``"yaw_damper"``: force commands [N] to 4 actuators along the yaw-damper lines between
  carbody (P0) and bogie frame (P1): force −F on the carbody along x, +F on the bogie (the
  same sign as a yaw damper's tension), in parallel with the passive yaw dampers if fitted.
- ``"semi_active"``: damping coefficients [N s/m] of the 4 yaw dampers (handled by the
  yaw-damper element, which then follows a linear law; see `yaw_damper`).
- ``"suspension"``: primary yaw (wheelset steering) torques [N m], 4 actuators between each
  wheelset (+T about z) and its bogie frame (−T).
- ``"none"``: no actuator.

The step takes the commands in these physical units; the environment scales and clips.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rail_env.mbs.bodies import pack_rows, row_add, rotation_row
from rail_env.mbs.forces.spring_damper import translational_rows

#: integer codes of the action modes in the kernels (Arrays.act_mode)
NONE, YAW_DAMPER, SEMI_ACTIVE, SUSPENSION = 0, 1, 2, 3
#: action mode -> its code
MODES = {"none": NONE, "yaw_damper": YAW_DAMPER, "semi_active": SEMI_ACTIVE, "suspension": SUSPENSION}


def build(mode, yaw_lines, wheelset_bogie, kin):
    """mode: key of MODES; yaw_lines: dicts with bodies (carbody, bogie) and offsets;
    wheelset_bogie: (wheelset, bogie) body index pairs. Returns act_* arrays: one sparse row per
    actuator (stroke x(P0) − x(P1), or yaw ψ_wheelset − ψ_bogie)."""
    kind, dof, parent_dof, _, n_q = kin
    code = MODES[mode]
    if code == YAW_DAMPER:
        idx, val = translational_rows(yaw_lines, kin)
        idx, val = idx[0::3], val[0::3]
    elif code == SUSPENSION:
        idx, val = pack_rows([rotation_row(kind, dof, parent_dof, n_q, w, b, 2) for w, b in wheelset_bogie])
    else:
        idx, val = pack_rows([])
    return {"act_mode": code, "act_idx": np.ascontiguousarray(idx), "act_val": np.ascontiguousarray(val)}


@njit(cache=True, inline="always")
def actuator_forces(A, u, Q):
    """Add the actuator forces for the commands u (n_act,) into Q."""
    if A.act_mode == YAW_DAMPER:
        for i in range(A.act_idx.shape[0]):
            row_add(A.act_idx, A.act_val, i, -u[i], Q)
    elif A.act_mode == SUSPENSION:
        for i in range(A.act_idx.shape[0]):
            row_add(A.act_idx, A.act_val, i, u[i], Q)
