"""The plant: N coaches of ``rail_env.mbs`` behind the small interface the environment needs.

The environment never touches the equations of motion. It talks to a *plant* — N coaches in one
batch — through the :class:`Plant` protocol below; ``_mbs_plant.make_plant`` builds the one backed
by ``rail_env.mbs``. Keeping the interface this narrow is what lets the single env and the
vector env share every line of physics: both hold a plant, the single env with N = 1.

All arrays are batch-first, SI, float64 unless noted; ``N`` is the number of coaches.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

#: names of the raw sensor channels, in observation order (see ``task.SENSOR_SCALE``)
SENSORS = (
    *(f"wheelset{i}_lateral_rel_bogie" for i in range(4)),  # [m], wheelset minus its bogie frame
    *(f"wheelset{i}_yaw_rel_bogie" for i in range(4)),  # [rad]
    "bogie0_lateral_acceleration", "bogie1_lateral_acceleration",  # [m/s²]
    "bogie0_yaw_rate", "bogie1_yaw_rate",  # [rad/s]
    "carbody_lateral_acceleration",  # [m/s²], at the carbody centre of gravity
    "carbody_yaw_rate",  # [rad/s]
    *(f"yaw_damper{i}_stroke" for i in range(4)),  # [m], bogie 0 left/right, bogie 1 left/right
    "speed",  # [m/s]
)


@dataclass(frozen=True)
class PlantOptions:
    """What the plant is built from (validated by the environment before it gets here)."""

    num_envs: int  #: N, number of coaches in the batch
    contact: str  #: "fast" or "detailed"
    action_mode: str  #: "yaw_damper", "semi_active" or "suspension"
    control_period: float  #: [s] length of one env step; the integrator sub-steps inside
    model_options: tuple = ()  #: (name, value) pairs passed to the model builder of rail_env.mbs


class Plant(Protocol):
    """N coaches stepped together. Read-outs refer to the state after the last ``reset``/``step``."""

    num_envs: int

    def reset(self, mask: np.ndarray, *, speed: np.ndarray, mu: np.ndarray, lateral: np.ndarray,
              yaw: np.ndarray, lateral_velocity: np.ndarray) -> None:
        """Put the members with ``mask`` (N,) bool into their starting state: static equilibrium at
        ``speed`` (N,) [m/s] with friction coefficient ``mu`` (N,) [-], the wheelsets shifted by
        ``lateral`` (N, 4) [m], yawed by ``yaw`` (N, 4) [rad], with lateral velocity
        ``lateral_velocity`` (N, 4) [m/s]. Only the rows selected by ``mask`` are read; the other
        members are left untouched."""

    def step(self, command: np.ndarray) -> None:
        """Advance every member by one control period with the actuator ``command`` (N, 4) held
        constant: forces [N] ("yaw_damper"), damping coefficients [N s/m] ("semi_active") or
        primary yaw torques [N m] ("suspension"). A member that has diverged stays frozen."""

    def sensors(self) -> np.ndarray:
        """(N, len(SENSORS)) raw sensor values in SI, channels as in :data:`SENSORS`."""

    def full_state(self) -> tuple[np.ndarray, np.ndarray]:
        """((N, n) generalised positions and velocities, (n,) a typical magnitude of each) [SI]."""

    def time(self) -> np.ndarray:
        """(N,) simulated time since the member's last reset [s]."""

    def wheelset_lateral(self) -> np.ndarray:
        """(N, 4) lateral displacement of each wheelset relative to the track centre line [m]."""

    def contact_force(self) -> np.ndarray:
        """(N, 4, 2, 3) force of the rail on each wheel (wheelset, side, x/y/z, track frame) [N]."""

    def frictional_power(self) -> np.ndarray:
        """(N, 4, 2) frictional power dissipated in each wheel–rail contact [W] (≥ 0)."""

    def derailed(self) -> np.ndarray:
        """(N,) bool, derailment criterion of rail_env.mbs met (Nadal Y/Q or flange climb)."""

    def diverged(self) -> np.ndarray:
        """(N,) bool, the integration failed (NaN, blow-up); the member's read-outs are invalid."""

    def converged(self) -> np.ndarray:
        """(N,) bool, every contact solve of the last step converged."""

    # Optional read-outs, used by the rerun recorder when the plant has them:
    #   wheelset_yaw() -> (N, 4) [rad];  wheelset_lateral_velocity() -> (N, 4) [m/s];
    #   contact_position() -> (N, 4, 2, 3) [m], track frame,
    #   relative to the coach centre;  contact_fields(member, contacts) -> list of dicts (or None
    #   for a contact without patch) with "pressure" (nx, ny) [Pa], "traction" (2, nx, ny) [Pa],
    #   "slip" (nx, ny) bool, "power_density" (nx, ny) [W/m²], for contacts [(wheelset, side)];
    #   contact_fields_source() -> str, what those fields are (logged beside them).
