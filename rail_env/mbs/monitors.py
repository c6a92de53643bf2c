"""Monitors of a member's run, checked after every integrator step (`integrators._substeps`):
divergence and derailment, with the reason codes of `rail_env.mbs.model.REASONS`.

- **Divergence**: a non-finite state, or a coordinate beyond its bound (Arrays.bound). The
  integrator then restores the member's state from the start of the step and freezes it.
- **Derailment** (the classical criteria, not the paper's): Nadal's Y/Q limit
  (tan α − μ)/(1 + μ tan α) at the member's friction, exceeded for ``nadal_time`` by one wheel;
  or the wheel's lateral offset u beyond the flange-climb limit ``u_climb``. Both are read from
  the wheel–rail element's outputs at the start of the step.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rail_env.mbs.forces.wheel_rail import O_U, O_YQ

#: reason codes (State.reason; `rail_env.mbs.model.REASONS` names them)
NON_FINITE, OUT_OF_BOUNDS, NADAL, FLANGE_CLIMB = 1, 2, 3, 4


@njit(cache=True, inline="always")
def nadal_limit(A, mu):
    """Nadal's Y/Q limit [-] of the table's steepest flange at the friction coefficient mu."""
    return (A.nadal_tan - mu) / (1.0 + mu * A.nadal_tan)


@njit(cache=True, inline="always")
def divergence(A, y):
    """0, NON_FINITE or OUT_OF_BOUNDS for the state y (n_y,)."""
    for i in range(y.shape[0]):
        if not np.isfinite(y[i]):
            return NON_FINITE
        if abs(y[i]) > A.bound[i]:
            return OUT_OF_BOUNDS
    return 0


@njit(cache=True, inline="always")
def derailment(A, wheel, nadal, dt, timer, flags):
    """Advance the Nadal timers (n_ws, 2) [s] by a step dt [s] from the wheel outputs (n_ws, 2,
    N_OUT) and, once per member, set flags[0] = 1 and flags[2] to NADAL or FLANGE_CLIMB."""
    for i in range(wheel.shape[0]):
        for j in range(2):
            if wheel[i, j, O_YQ] > nadal:
                timer[i, j] += dt
            else:
                timer[i, j] = 0.0
            if flags[0] == 0:
                if timer[i, j] >= A.nadal_time:
                    flags[0] = 1
                    flags[2] = NADAL
                elif wheel[i, j, O_U] > A.u_climb:
                    flags[0] = 1
                    flags[2] = FLANGE_CLIMB
