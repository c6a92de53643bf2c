"""The options of RailEnv/Hunting-v0, validated once, shared by the single and the vector env."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from rail_env.mbs.config import CONTACT_MODELS, DEFAULTS, MU
from rail_env._validation import choice, in_range, non_negative, positive, sequence
from rail_env.envs.task import ACTION_MODES, RewardWeights
from rail_env.units import to_si

OBSERVATIONS = ("sensors", "full")
#: ``info="minimal"``: the per-member scalars only (what training reads); "full" adds the per-wheel
#: arrays (forces, powers, Y/Q, displacements) that evaluation and the recorders need
INFO_LEVELS = ("full", "minimal")
#: [km/h] running speeds of the task: from walking pace to beyond the paper's 410 km/h
SPEED_KMH = (1.0, 600.0)
#: [-] friction coefficients (rail_env.mbs.config.MU): 0.01 (oil, leaves) to 1


class UnknownArgumentError(TypeError, ValueError):
    """An argument name the environment does not know (a TypeError like any unexpected keyword,
    and a ValueError like every other bad option of rail_env)."""


@dataclass(frozen=True)
class HuntingConfig:
    """Everything that defines one RailEnv/Hunting-v0 task (see ``HuntingEnv`` for meanings)."""

    speed_kmh: float = 410.0  #: [km/h] running speed (used when speed_range_kmh is None)
    speed_range_kmh: tuple[float, float] | None = None  #: [km/h] per-episode uniform speed range
    mu: float = DEFAULTS.mu  #: [-] wheel–rail friction coefficient (used when mu_range is None)
    mu_range: tuple[float, float] | None = None  #: [-] per-episode uniform friction range
    contact: str = "fast"  #: wheel–rail contact model of rail_env.mbs, "fast" or "detailed"
    action_mode: str = "yaw_damper"  #: "yaw_damper", "semi_active" or "suspension"
    observation: str = "sensors"  #: "sensors" (19 channels) or "full" (sensors + q, q̇)
    control_hz: float = 100.0  #: [Hz] env steps per simulated second
    disturbance: float = 4e-3  #: [m] initial lateral shifts drawn uniformly in ±disturbance
    force_limit: float = 20e3  #: [N] yaw-damper actuator force at |a| = 1
    damping_range: tuple[float, float] = (50e3, 5e6)  #: [N s/m] semi-active damping (c_min, c_max)
    torque_limit: float = 10e3  #: [N m] primary yaw torque per wheelset at |a| = 1
    power_reference: float = 50e3  #: [W] P_ref of the reward
    effort_weight: float = 0.1  #: [-] weight of the actuator-effort term
    failure_penalty: float = 100.0  #: [-] reward paid once on derailment or divergence
    model_options: tuple = ()  #: sorted (name, value) pairs for the rail_env.mbs model builder
    info: str = "full"  #: "full" or "minimal" (INFO_LEVELS): which diagnostics the info dict holds

    @classmethod
    def from_kwargs(cls, **kwargs) -> "HuntingConfig":
        """Validate keyword arguments (raising with the allowed names/values) and build."""
        allowed = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(kwargs) - allowed)
        if unknown:
            raise UnknownArgumentError(f"RailEnv/Hunting-v0: unknown argument(s) {unknown}; "
                            f"allowed are {sorted(allowed)}")
        mo = kwargs.pop("model_options", None)
        return cls(**kwargs, model_options=_model_options(mo))

    def __post_init__(self):
        # each value checked and stored as the float it stands for (frozen: object.__setattr__),
        # so a numpy scalar works like a float and nothing unconverted reaches the physics
        numbers = {"speed_kmh": in_range("speed_kmh", self.speed_kmh, *SPEED_KMH),
                   "mu": in_range("mu", self.mu, *MU),
                   "control_hz": in_range("control_hz", self.control_hz, 1.0, 10_000.0),
                   "disturbance": in_range("disturbance", self.disturbance, 0.0, 20e-3),
                   "force_limit": positive("force_limit", self.force_limit),
                   "torque_limit": positive("torque_limit", self.torque_limit),
                   # ≥ 1 W: -P/P_ref must stay finite for any power the coach can produce
                   "power_reference": in_range("power_reference", self.power_reference, 1.0, 1e9),
                   "effort_weight": non_negative("effort_weight", self.effort_weight),
                   "failure_penalty": non_negative("failure_penalty", self.failure_penalty),
                   "speed_range_kmh": _pair("speed_range_kmh", self.speed_range_kmh, *SPEED_KMH, optional=True),
                   "mu_range": _pair("mu_range", self.mu_range, *MU, optional=True),
                   "damping_range": _pair("damping_range", self.damping_range, 0.0, 1e9)}
        for name, value in numbers.items():
            object.__setattr__(self, name, value)
        choice("contact", self.contact, CONTACT_MODELS)
        choice("action_mode", self.action_mode, ACTION_MODES)
        choice("observation", self.observation, OBSERVATIONS)
        choice("info", self.info, INFO_LEVELS)

    @property
    def control_period(self) -> float:
        """[s] simulated time of one env step."""
        return 1.0 / self.control_hz

    @property
    def speed(self) -> float:
        """[m/s] the fixed running speed."""
        return to_si(self.speed_kmh, "km/h")

    @property
    def weights(self) -> RewardWeights:
        return RewardWeights(self.power_reference, self.effort_weight, self.failure_penalty)


def _pair(name, value, low, high, *, optional=False):
    """``(low, high)`` as two floats within [low, high], low ≤ high; None allowed if optional."""
    if value is None and optional:
        return None
    value = sequence(name, value, 2, f"numbers (low, high) in [{low}, {high}]")
    lo = in_range(f"{name}[0]", value[0], low, high)
    hi = in_range(f"{name}[1]", value[1], low, high)
    if hi < lo:
        raise ValueError(f"{name}: expected low <= high, got {value!r}")
    return (lo, hi)


def _model_options(mo) -> tuple:
    """``model_options`` (a dict, or (name, value) pairs, or None) as sorted (name, value) pairs."""
    if mo is None:
        return ()
    if isinstance(mo, dict):
        pairs = mo.items()
    elif isinstance(mo, (tuple, list)) and all(isinstance(p, (tuple, list)) and len(p) == 2 for p in mo):
        pairs = mo
    else:
        raise ValueError(f"model_options: expected a dict of model parameters (or (name, value) pairs), "
                         f"got {mo!r:.80}")
    names = [k for k, _ in pairs]
    if not all(isinstance(k, str) for k in names):
        raise ValueError(f"model_options: the names must be strings, got {names!r:.80}")
    repeated = sorted({k for k in names if names.count(k) > 1})
    if repeated:
        raise ValueError(f"model_options: {repeated} given more than once")
    return tuple(sorted(dict(pairs).items()))
