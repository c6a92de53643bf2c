"""Controllers compared in an evaluation: the baselines and a saved SB3 policy.

A :class:`Controller` maps a batch of observations to actions and names the env keyword arguments
it needs. Baselines: zero action (the passive coach, the reference), the passive yaw dampers, and
the classical :class:`YawPD` on the yaw-rate sensors; :class:`SB3Policy` is a trained model with
its VecNormalize statistics.
"""

from __future__ import annotations

from pathlib import Path

from rail_env.training.files import norm_path_of
from rail_env.training.models import load_model

#: lateral distance of the yaw-damper lines from the centre line [m] (HuntingEnv docstring)
YAW_DAMPER_ARM = 1.25


#: name of the zero-action baseline (the passive coach without yaw dampers: the issue's reference)
PASSIVE_COACH = "zero action (passive coach)"


class Controller:
    """A controller for evaluation: ``act(obs (N, n_obs)) -> actions (N, 4)``, plus the env keyword
    arguments it needs (``env_overrides``, e.g. fitted passive yaw dampers)."""

    name = "controller"
    env_overrides: dict = {}

    def reset(self) -> None:
        """Forget any internal state (called before each evaluation batch)."""

    def act(self, obs):  # pragma: no cover - interface
        raise NotImplementedError


class ZeroAction(Controller):
    """a = 0: the actuators add nothing, the passive coach (without yaw dampers) hunts."""

    def __init__(self, name: str = PASSIVE_COACH, env_overrides: dict | None = None):
        self.name, self.env_overrides = name, dict(env_overrides or {})

    def act(self, obs):
        import numpy as np

        return np.zeros((len(obs), 4))


def passive_yaw_dampers() -> ZeroAction:
    """The reference coach with its passive yaw dampers fitted (4.9 MN s/m), zero action."""
    return ZeroAction("passive yaw dampers", {"model_options": {"yaw_dampers": True}})


class YawPD(Controller):
    """Classical controller for ``action_mode="yaw_damper"``: a PD law on the bogie–carbody
    relative yaw angle θ of each bogie, from the yaw-rate sensors only (channels 10, 11: bogie
    yaw rates; 13: carbody yaw rate), F = −(k·ℓθ + c·ℓθ̇) along each yaw-damper line, saturated
    at the force limit. θ is the leaky (high-pass, time constant ``tau``) integral of the
    relative yaw rate θ̇ = ψ̇_bogie − ψ̇_carbody, so a sensor offset cannot wind it up.

    A bogie yawing to the left (θ > 0) moves its left line end backward by ℓθ, so with the sign
    of the actions (positive pushes the bogie end forward) a_left = +(kℓθ + cℓθ̇)/F_max and
    a_right = −(kℓθ + cℓθ̇)/F_max. Defaults: k = 8 MN/m per line (the series stiffness of the
    passive yaw damper, whose stiffness at the hunting frequency is what stabilises the bogie),
    c = 0. Measured on the task coach at 410 km/h (8 held-out kicks, 5 s): the default settles to
    0.2 mm rms at 0.8 kW; c = 0.48 MN s/m alone leaves a smaller limit cycle (≈ 4 mm rms, 20 kW);
    adding it to k raises the mean power to 11 kW, so the default is a pure virtual spring.
    """

    def __init__(self, k: float = 8e6, c: float = 0.0, force_limit: float = 20e3,
                 tau: float = 1.0, control_hz: float = 100.0):
        self.name = "yaw PD (virtual yaw spring)"
        self.env_overrides = {}
        self.k, self.c, self.force_limit = float(k), float(c), float(force_limit)
        self.dt, self.tau = 1.0 / float(control_hz), float(tau)
        self.theta = None

    def reset(self):
        self.theta = None

    def act(self, obs):
        import numpy as np

        from rail_env.envs.task import SENSOR_SCALE

        rate = obs[:, [10, 11]] * SENSOR_SCALE[[10, 11]] - obs[:, [13]] * SENSOR_SCALE[13]
        if self.theta is None or self.theta.shape != rate.shape:
            self.theta = np.zeros_like(rate)
        self.theta = self.theta * (1.0 - self.dt / self.tau) + rate * self.dt
        g = YAW_DAMPER_ARM * (self.k * self.theta + self.c * rate) / self.force_limit
        return np.clip(np.stack([g[:, 0], -g[:, 0], g[:, 1], -g[:, 1]], axis=1), -1.0, 1.0)


class SB3Policy(Controller):
    """A saved SB3 model (``.zip``) and its VecNormalize statistics, acting deterministically.

    Loaded without unpickling (`rail_env.training.models.load_model`); ``trust=True`` allows a
    zip with pickled objects rail_env cannot rebuild, running whatever code they hold.
    """

    def __init__(self, model_path: Path, name: str = "policy", env_overrides: dict | None = None, *,
                 trust: bool = False):
        from rail_env.training import normalization

        model_path = Path(model_path)
        self.model = load_model(model_path, trust=trust)
        norm = norm_path_of(model_path)
        self.norm = normalization.load(norm) if norm.exists() else None  # arrays, never a pickle
        legacy = Path(str(norm).removesuffix(".npz") + ".pkl")
        if self.norm is None and legacy.exists():
            raise ValueError(f"{legacy}: VecNormalize statistics as a pickle are not loaded (a pickle can run code); "
                             f"convert a file you trust with rail_env.training.normalization.convert_pickle")
        self.name, self.env_overrides = name, dict(env_overrides or {})

    def act(self, obs):
        from rail_env.training.normalization import normalize_obs

        if self.norm is not None:
            obs = normalize_obs(self.norm, obs)
        return self.model.predict(obs, deterministic=True)[0]
