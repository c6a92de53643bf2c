"""`step`: advance N coaches by one control interval — what the environment calls.

    model = build_model(params, track, action_mode="yaw_damper", dt=5e-4)   # frozen, once
    state = static_state(model, N, speed=V, lateral=kicks, yaw=yaws)         # (N, n_y) + flags
    out = StepOutput.allocate(model, N)
    step(model, state, control, n_sub=20, out=out)   # control (N, n_act) [N | N s/m | N m]; 10 ms
    out.contact_force (N,4,2,3) [N]; out.frictional_power (N,4,2) [W] (mean over the interval);
    out.y_over_q (N,4,2); out.acceleration (N,n_q); out.yaw_damper_line_stroke (N,4) [m];
    state.y[:, model.dof_index("bogie0", "yaw")] etc.; state.derailed, state.diverged (N,) and
    state.reasons(); reset_members(state, mask, static_state(model, k, ...)) restarts members;
    step(..., n_sub=0) evaluates the outputs of the current state without advancing it.

Stages: validate the inputs → integrate ``n_sub`` RK4 steps of ``model.dt`` in one numba call
(`integrators.integrate`: kinematics and force elements in the recipe `rhs.rhs`, RK4, the
monitors) — for contact="detailed" in blocks between the detailed element's solves
(`multirate`) → the yaw-damper line strokes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rail_env.mbs import multirate
from rail_env.mbs.forces.wheel_rail import N_OUT, O_FX, O_FZ, O_N, O_PMAX, O_U, O_YC, O_YQ
from rail_env.mbs.integrators import integrate
from rail_env.mbs.model import Model, State


@dataclass(eq=False)
class StepOutput:
    """Outputs of one `step` for N coaches (batch axis first), at the end of the interval
    unless said otherwise.

    wheel (N, n_ws, 2, N_OUT): raw per-wheel element outputs (see `forces.wheel_rail` O_*);
    branch (N, n_ws, 2, n_branch, 4): per contact patch N [N], a, b [m], p0 [Pa];
    frictional_power (N, n_ws, 2) [W], mean over the interval; yaw_damper_stroke,
    yaw_damper_force (N, n_yd) [m], [N]; acceleration (N, n_q) [m/s², rad/s²].
    """

    wheel: np.ndarray
    branch: np.ndarray
    frictional_power: np.ndarray
    yaw_damper_stroke: np.ndarray
    yaw_damper_force: np.ndarray
    acceleration: np.ndarray
    flags: np.ndarray  #: (N, 3) int64 work array [derailed, diverged, reason]
    #: (N, 4) stroke along each yaw-damper line (carbody–bogie, ±1.25 m) [m], fitted or not
    yaw_damper_line_stroke: np.ndarray = None
    info: dict = None

    @classmethod
    def allocate(cls, model: Model, n: int) -> "StepOutput":
        a = model.arrays
        n_ws = model.n_wheelsets
        return cls(np.zeros((n, n_ws, 2, N_OUT)), np.zeros((n, n_ws, 2, a.wr_table.shape[1], 4)),
                   np.zeros((n, n_ws, 2)), np.zeros((n, a.n_yd)), np.zeros((n, a.n_yd)),
                   np.zeros((n, a.n_q)), np.zeros((n, 3), np.int64), np.zeros((n, a.yl_idx.shape[0])), {})

    @property
    def contact_force(self) -> np.ndarray:
        """(N, n_ws, 2, 3) force of the rail on each wheel, track frame x/y/z [N]."""
        return self.wheel[..., O_FX:O_FZ + 1]

    @property
    def y_over_q(self) -> np.ndarray:
        """(N, n_ws, 2) Y/Q per wheel, Y positive pushing the rail to its field side [-]."""
        return self.wheel[..., O_YQ]

    @property
    def normal_force(self) -> np.ndarray:
        """(N, n_ws, 2) sum of the normal forces of the patches of each wheel [N]."""
        return self.wheel[..., O_N]

    @property
    def max_pressure(self) -> np.ndarray:
        """(N, n_ws, 2) peak (Hertz) pressure of each wheel [Pa]."""
        return self.wheel[..., O_PMAX]

    @property
    def contact_lateral(self) -> np.ndarray:
        """(N, n_ws, 2) lateral position of each wheel's heaviest contact patch in the track frame,
        from the track centre line (y left) [m]; 0 where the wheel does not touch."""
        return self.wheel[..., O_YC]

    @property
    def wheel_offset(self) -> np.ndarray:
        """(N, n_ws, 2) lateral offset u of each wheel relative to its rail [m]."""
        return self.wheel[..., O_U]


def step(model: Model, state: State, control=None, n_sub: int | None = None,
         out: StepOutput | None = None) -> StepOutput:
    """Advance ``state`` (N coaches) in place by ``n_sub`` integrator steps of ``model.dt``
    (default: 10 ms of simulated time; 0 only evaluates the outputs) under the actuator commands
    ``control`` (N, n_act) in physical units (N, N s/m or N m; see `forces.actuators`), held over
    the interval. Diverged members are skipped (reset them with `model.reset_members`). Returns
    the outputs (written into ``out`` if given)."""
    control, n_sub = _inputs(model, state, control, n_sub)
    out = StepOutput.allocate(model, state.n) if out is None else out
    if state.mu is None:
        state.mu = np.full(state.n, model.parameters.friction_coefficient)
    if model.contact == "detailed":
        # kinematics → detailed and fast elements → held correction → integrator with the
        # monitors, every model.detailed_every steps
        multirate.advance(model, state, control, n_sub, out)
    else:
        # kinematics, force elements, RK4 and the monitors in one compiled loop (`rhs.rhs` is
        # the recipe of the force elements); no correction held
        integrate(model, state, control, n_sub, out, *_no_correction(model, state.n))
        out.info = {}
    _line_strokes(model, state, out)
    return out


def _inputs(model: Model, state: State, control, n_sub):
    """The validated control (N, n_act) and number of steps."""
    n = state.n
    a = model.arrays
    if n_sub is None:
        n_sub = max(1, int(round(0.01 / model.dt)))
    if int(n_sub) < 0:
        raise ValueError(f"n_sub: must be >= 0 (0 evaluates the outputs without stepping), got {n_sub}")
    if control is None:
        control = np.zeros((n, a.n_act))
    control = np.asarray(control, dtype=float)
    if control.shape != (n, a.n_act):
        raise ValueError(f"control: expected shape ({n}, {a.n_act}) for action mode "
                         f"{model.action_mode!r}, got {control.shape}")
    if not np.all(np.isfinite(control)):
        raise ValueError("control: must be finite")
    return control, int(n_sub)


_ZEROS: dict = {}


def _no_correction(model: Model, n: int):
    """Zero held corrections (hq (n, n_q), hw (n, n_ws, 2, N_OUT)) for the fast model, shared."""
    key = (n, model.arrays.n_q, model.n_wheelsets)
    z = _ZEROS.get(key)
    if z is None:
        z = _ZEROS[key] = (np.zeros((n, model.arrays.n_q)), np.zeros((n, model.n_wheelsets, 2, N_OUT)))
        while len(_ZEROS) > 8:
            del _ZEROS[next(iter(_ZEROS))]
    return z


def _line_strokes(model: Model, state: State, out: StepOutput) -> None:
    """Strokes along the four yaw-damper lines (an output, whether dampers are fitted or not)."""
    a = model.arrays
    if out.yaw_damper_line_stroke is not None and a.yl_idx.shape[0]:
        out.yaw_damper_line_stroke[:] = np.einsum("rk,nrk->nr", a.yl_val, state.y[:, a.yl_idx])
