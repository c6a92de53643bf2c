"""`Defaults`: every default of the model's numerics, held once (frozen).

`build_model`, `simulate` and the environment read their defaults from a `Defaults` (``config=``,
default `DEFAULTS`); an explicit keyword overrides the config's field of the same name. The
vehicle and track data themselves are `VehicleParameters` and `TrackParameters`.

    from rail_env.mbs.config import DEFAULTS
    cfg = dataclasses.replace(DEFAULTS, dt=1e-3, detailed_interval=1e-3)
    model = build_model(config=cfg)                       # or simulate(..., config=cfg)
"""

from __future__ import annotations

from dataclasses import dataclass

from rail_env import _validation as v
from rail_env.constants import FRICTION_COEFFICIENT
from rail_env.contact.element import DEFAULT_GRID


#: the wheel–rail contact models
CONTACT_MODELS = ("fast", "detailed")
#: the integrator steps allowed [s]: RK4's stability limit on the contact modes (`integrators`)
MIN_DT, MAX_DT = 1e-6, 1e-3
#: [-] the wheel–rail friction coefficients accepted everywhere (env, simulate, parameters): below
#: 0.01 the creep laws have no adhesion to describe
MU = (0.01, 1.0)


@dataclass(frozen=True)
class Defaults:
    """The numerics' defaults; SI."""

    #: integrator step of rail_env.mbs [s]: every linearised mode of the flange-contact limit
    #: cycle resolved (`integrators`)
    dt: float = 5e-4
    #: the environment's integrator step [s]: half the cost, limit-cycle measures within 0.5 %
    env_dt: float = 1e-3
    #: wheel–rail friction coefficient [-] (paper; also `VehicleParameters.friction_coefficient`)
    mu: float = FRICTION_COEFFICIENT
    contact: str = "fast"  #: wheel–rail contact model, "fast" or "detailed"
    creep: str = "hybrid"  #: fast creep law (`forces.creep`)
    #: touching branches closer than this on the wheel are one patch in the fast element [m]
    merge_distance: float = 0.012
    #: contact="detailed": interval between detailed solves [s] (500 Hz; `multirate`)
    detailed_interval: float = 2e-3
    detailed_grid: float = DEFAULT_GRID  #: contact="detailed": grid element [m] (paper §3)
    #: contact="detailed": relative change that ends the solvers' iterations [-]
    detailed_tol: float = 1e-4
    output_interval: float = 1e-3  #: `simulate`'s output sample interval [s]

    def __post_init__(self):
        numbers = {}
        for name in ("dt", "env_dt"):
            step = numbers[name] = v.finite_scalar(name, getattr(self, name))
            if not MIN_DT <= step <= MAX_DT:
                raise ValueError(f"{name}: must lie in [{MIN_DT}, {MAX_DT}] s, got {step}: above {MAX_DT} s the "
                                 "explicit RK4 step is outside the stability limit of the wheel–rail contact "
                                 "modes (rail_env.mbs.integrators: 2 ms diverges)")
        numbers.update(mu=v.in_range("mu", self.mu, *MU),
                       merge_distance=v.non_negative("merge_distance", self.merge_distance),
                       detailed_interval=v.in_range("detailed_interval", self.detailed_interval, 0.0, 0.1),
                       detailed_grid=v.in_range("detailed_grid", self.detailed_grid, 1e-4, 5e-3),
                       detailed_tol=v.in_range("detailed_tol", self.detailed_tol, 1e-12, 1e-2),
                       output_interval=v.in_range("output_interval", self.output_interval, 1e-6, 1.0))
        for name, value in numbers.items():  # stored as floats: a numeric string never gets through
            object.__setattr__(self, name, value)
        v.choice("contact", self.contact, CONTACT_MODELS)


DEFAULTS = Defaults()

__all__ = ["Defaults", "DEFAULTS", "CONTACT_MODELS", "MIN_DT", "MAX_DT", "MU"]
