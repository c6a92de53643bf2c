"""``HuntingVectorEnv``: N coaches of RailEnv/Hunting-v0 stepped in one batch.

This is the implementation; ``HuntingEnv`` is the same code with N = 1. The batch core
(:class:`HuntingBatch`) holds the plant (``rail_env.mbs``, all N coaches in one numba batch) and
applies the task of ``rail_env.envs.task``; the vector env adds what only a vector env has: the
per-member step counter with truncation and the autoreset (SAME_STEP by default, as SB3 wants;
NEXT_STEP, gymnasium's default, for RLlib).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from rail_env._validation import finite_array
from rail_env.envs import _mbs_plant, _plant, task
from rail_env.envs.config import MU, SPEED_KMH, HuntingConfig
from rail_env.units import to_si

#: the info keys of ``info="minimal"`` (per member: scalars, or the (4,) hunting amplitudes)
MINIMAL_INFO = ("sim_time", "speed", "mu", "total_frictional_power", "hunting_amplitude", "derailed", "diverged",
                "converged")
#: keys of ``reset(options=...)``
RESET_OPTIONS = ("speed_kmh", "mu", "lateral", "yaw")
#: their ranges: speed [1, 600] km/h and μ [0.01, 1] as the env's keywords, |lateral| ≤ 20 mm,
#: |yaw| ≤ 20 mrad
_OPTION_RANGE = {"speed_kmh": SPEED_KMH, "mu": MU, "lateral": (None, 0.02), "yaw": (None, 0.02)}


class HuntingBatch:
    """The physics-and-task core of N members, without episode bookkeeping.

    ``reset(mask, rng)`` restarts selected members, ``step(action)`` advances all of them; the
    observation and the info are read from the current state. Randomness comes only from the
    generator passed to ``reset`` and is drawn member by member (speed, friction, lateral shifts)
    for the reset members in index order, so a batch of one and member 0 of a batch draw the same
    numbers from the same seed.
    """

    def __init__(self, num_envs: int, config: HuntingConfig):
        self.num_envs = int(num_envs)
        self.config = config
        self.plant = _mbs_plant.make_plant(_plant.PlantOptions(
            num_envs=self.num_envs, contact=config.contact, action_mode=config.action_mode,
            control_period=config.control_period, model_options=config.model_options))
        n = self.num_envs
        window = max(2, round(task.AMPLITUDE_WINDOW * config.control_hz))
        self._history = np.zeros((window, n, 4))  #: [m] last wheelset lateral displacements (time first)
        self._k = 0  #: ring-buffer position (the same for every member)
        self._speed = np.full(n, config.speed)  #: [m/s] per member
        self._mu = np.full(n, config.mu)  #: [-] per member
        self._effort = np.zeros((n, 4))  #: normalised command u of the last step
        self._derailed = np.zeros(n, bool)  #: derailment on the last step
        self._diverged = np.zeros(n, bool)  #: divergence on the last step
        n_obs = len(_plant.SENSORS) + (self.plant.full_state()[0].shape[1]
                                       if config.observation == "full" else 0)
        self.single_observation_space = spaces.Box(-task.OBS_CLIP, task.OBS_CLIP, (n_obs,), np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (4,), np.float32)

    # -- episode start -------------------------------------------------------------------------
    def reset(self, mask: np.ndarray, rng: np.random.Generator, options: dict | None = None) -> None:
        """Restart the members with ``mask`` (N,) bool from a randomised lateral disturbance."""
        idx = np.flatnonzero(mask)
        cfg = self.config
        opts = _check_options(options, self.num_envs)  # checked even when no member restarts
        if len(idx) == 0:
            return
        lateral = np.zeros((self.num_envs, 4))
        for i in idx:  # member by member, so member i's draws do not depend on the batch size
            if cfg.speed_range_kmh is not None:
                self._speed[i] = to_si(rng.uniform(*cfg.speed_range_kmh), "km/h")
            else:
                self._speed[i] = cfg.speed
            self._mu[i] = rng.uniform(*cfg.mu_range) if cfg.mu_range is not None else cfg.mu
            lateral[i] = rng.uniform(-cfg.disturbance, cfg.disturbance, size=4)
        yaw = np.zeros((self.num_envs, 4))
        for key, target in (("speed_kmh", self._speed), ("mu", self._mu), ("lateral", lateral),
                            ("yaw", yaw)):
            if key in opts:
                value = to_si(opts[key], "km/h") if key == "speed_kmh" else opts[key]
                target[idx] = np.broadcast_to(value, target.shape)[idx]
        self.plant.reset(mask, speed=self._speed, mu=self._mu, lateral=lateral, yaw=yaw,
                         lateral_velocity=np.zeros((self.num_envs, 4)))
        self._history[:, idx] = self.plant.wheelset_lateral()[None, idx, :]
        self._effort[idx] = 0.0
        self._derailed[idx] = False
        self._diverged[idx] = False

    # -- one control period ----------------------------------------------------------------------
    def step(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Apply the clipped action (N, 4) for one control period; return (reward, terminated)."""
        cfg = self.config
        cmd, self._effort = task.command(action, cfg.action_mode, force_limit=cfg.force_limit,
                                         damping_range=cfg.damping_range, torque_limit=cfg.torque_limit)
        self.plant.step(cmd)
        self._diverged = self.plant.diverged().copy()
        self._derailed = self.plant.derailed() & ~self._diverged
        self._k = (self._k + 1) % self._history.shape[0]
        self._history[self._k] = np.where(self._diverged[:, None], 0.0, self.plant.wheelset_lateral())
        failed = self._derailed | self._diverged
        r = task.reward(self._power(), self._effort, failed, cfg.weights)
        return r, task.terminated(self._derailed, self._diverged)

    # -- read-outs -------------------------------------------------------------------------------
    def _power(self) -> np.ndarray:
        return np.where(self._diverged[:, None, None], 0.0, self.plant.frictional_power())

    def observation(self) -> np.ndarray:
        """(N, n_obs) float32 normalised observation (``task.observe`` / ``task.observe_full``)."""
        sensors = self.plant.sensors()
        if self.config.observation == "full":
            return task.observe_full(sensors, *self.plant.full_state())
        return task.observe(sensors)

    def info(self) -> dict[str, np.ndarray]:
        """Per-member diagnostics, batch first (documented in ``HuntingEnv``); with
        ``info="minimal"`` only the per-member scalars (MINIMAL_INFO)."""
        ok = ~self._diverged
        power = self._power()
        info = {
            "sim_time": self.plant.time().copy(),
            "speed": self._speed.copy(),
            "mu": self._mu.copy(),
            "total_frictional_power": power.reshape(self.num_envs, -1).sum(axis=1),
            "hunting_amplitude": task.hunting_amplitude(self._history),
            "derailed": self._derailed.copy(),
            "diverged": self._diverged.copy(),
            "converged": self.plant.converged() & ok,
        }
        if self.config.info == "full":  # the per-wheel arrays
            force = np.where(ok[:, None, None, None], self.plant.contact_force(), 0.0)
            info.update(frictional_power=power, contact_force=force, y_over_q=task.y_over_q(force),
                        wheelset_lateral=np.where(ok[:, None], self.plant.wheelset_lateral(), 0.0),
                        action_effort=np.mean(self._effort**2, axis=1))
        return info


def check_action(actions, shape: tuple[int, ...]) -> np.ndarray:
    """Actions as float64 of ``shape``, clipped to [-1, 1]; non-finite values raise ValueError."""
    a = finite_array("action", actions)
    if a.shape != shape:
        raise ValueError(f"action: expected shape {shape}, got {a.shape}")
    return np.clip(a, -1.0, 1.0)


def _reset_mask(value, num_envs: int) -> np.ndarray:
    mask = np.asarray(value)
    if mask.dtype != bool or mask.shape != (num_envs,):
        raise ValueError(f"options['reset_mask']: expected a bool array of shape ({num_envs},), got "
                         f"{mask.dtype} {mask.shape}")
    return mask


def _check_options(options, num_envs):
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise TypeError(f"options: expected a dict of reset options {list(RESET_OPTIONS)} or None, "
                        f"got {type(options).__name__}")
    if not options:
        return {}
    unknown = sorted(set(options) - set(RESET_OPTIONS))
    if unknown:
        raise ValueError(f"options: unknown key(s) {unknown}; allowed are {list(RESET_OPTIONS)}")
    out = {}
    for key, value in options.items():
        arr = finite_array(f"options[{key!r}]", value)
        want = [(4,), (num_envs, 4)] if key in ("lateral", "yaw") else [(), (num_envs,)]
        if arr.shape not in want:
            raise ValueError(f"options[{key!r}]: expected shape {' or '.join(map(str, want))}, "
                             f"got {arr.shape}")
        lo, hi = _OPTION_RANGE[key]
        if lo is None and not np.all(np.abs(arr) <= hi):
            raise ValueError(f"options[{key!r}]: must lie in [-{hi}, {hi}], got {arr}")
        if lo is not None and not np.all((arr >= lo) & (arr <= hi)):
            raise ValueError(f"options[{key!r}]: must lie in [{lo}, {hi}], got {arr}")
        out[key] = arr
    return out


class HuntingVectorEnv(VectorEnv):
    """N independent RailEnv/Hunting-v0 coaches stepped together in one numba batch.

    Same task, spaces (batched), reward and info as :class:`rail_env.envs.HuntingEnv`, whose
    docstring is the specification; ``gym.make_vec("RailEnv/Hunting-v0", num_envs=N)`` returns
    this class. Differences that only a vector env has:

    - **Time limit** inside: a member is truncated after ``max_episode_steps`` steps (default 500,
      5 s at 100 Hz; None for no limit), as ``gymnasium.wrappers.TimeLimit`` does for one env.
    - **Autoreset, SAME_STEP** (``metadata["autoreset_mode"]``): when a member terminates or is
      truncated, the step returns its reward and flags, ``info["final_obs"]`` (object array,
      ``None`` for members that go on, mask ``info["_final_obs"]``) and ``info["final_info"]``
      (the step's info dict, with ``_key`` masks), and the returned observation and the other
      info keys are already those of the member's new episode. ``info["derailed"]`` and
      ``info["diverged"]`` always describe the step just taken, also for a reset member.
    - ``autoreset_mode="next_step"`` (or ``AutoresetMode.NEXT_STEP``; RLlib's env runners assume
      it): the step that ends an episode returns that episode's final observation and info
      unchanged, and the member's next ``step`` ignores its action and returns the new episode's
      first observation with reward 0 and both flags False. No ``final_obs``/``final_info`` keys.
    - **Seeding**: ``reset(seed=s)`` seeds one generator for the whole batch; random draws are made
      for the members being reset in index order, so member 0 of a batch reset with seed s
      follows the same episode as ``HuntingEnv`` reset with seed s.
    - ``reset(options=...)``: ``speed_kmh`` and ``mu`` scalars or (N,), ``lateral`` [m] and ``yaw``
      [rad] (4,) or (N, 4) override the random draws (for held-out evaluation conditions);
      ``reset_mask`` (N,) bool restarts only those members (gymnasium 1.x's partial reset), the
      others go on, and the returned observation and info are the whole batch's.

    Args: ``num_envs`` (N ≥ 1), ``max_episode_steps``, ``autoreset_mode`` ("same_step" or
    "next_step"; gymnasium's "SameStep", "NextStep" or the enum too), and every keyword argument of
    ``HuntingEnv``.
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, *, max_episode_steps: int | None = 500,
                 render_mode: str | None = None, autoreset_mode: str | AutoresetMode = AutoresetMode.SAME_STEP,
                 **kwargs):
        if not isinstance(num_envs, (int, np.integer)) or isinstance(num_envs, (bool, np.bool_)) or num_envs < 1:
            raise ValueError(f"num_envs: must be an integer >= 1, got {num_envs!r}")
        if max_episode_steps is not None and (not isinstance(max_episode_steps, (int, np.integer))
                                              or isinstance(max_episode_steps, (bool, np.bool_))
                                              or max_episode_steps < 1):
            raise ValueError(f"max_episode_steps: must be an integer >= 1 or None, got {max_episode_steps!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode: must be None (record with rail_env.viz.recording."
                             f"RerunRecorder instead), got {render_mode!r}")
        modes = {m: m for m in (AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP)}
        modes.update({m.value: m for m in list(modes)})  # "SameStep", "NextStep"
        modes.update({"same_step": AutoresetMode.SAME_STEP, "next_step": AutoresetMode.NEXT_STEP})
        if not isinstance(autoreset_mode, (str, AutoresetMode)) or autoreset_mode not in modes:
            raise ValueError(f"autoreset_mode: must be 'same_step' or 'next_step', got {autoreset_mode!r}")
        self.autoreset_mode = modes[autoreset_mode]
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        self.config = HuntingConfig.from_kwargs(**kwargs)
        self.num_envs = int(num_envs)
        self.max_episode_steps = max_episode_steps
        self._batch = HuntingBatch(self.num_envs, self.config)
        self.single_observation_space = self._batch.single_observation_space
        self.single_action_space = self._batch.single_action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._elapsed = np.zeros(self.num_envs, np.int64)
        self._pending = np.zeros(self.num_envs, bool)  #: NEXT_STEP: members that reset on the next step
        self._mask_all = np.ones(self.num_envs, bool)
        self._mask_all.flags.writeable = False  # shared by every `_key` mask of the info
        self.last_action = np.zeros((self.num_envs, 4))  #: clipped action of the last step

    @property
    def batch(self) -> HuntingBatch:
        """The physics-and-task core (plant, read-outs) — for recorders and diagnostics."""
        return self._batch

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        mask = self._mask_all
        if isinstance(options, dict) and "reset_mask" in options:
            options = dict(options)
            mask = _reset_mask(options.pop("reset_mask"), self.num_envs)
        self._batch.reset(mask, self.np_random, options)
        self._elapsed[mask] = 0
        self._pending[mask] = False
        self.last_action[mask] = 0.0
        return self._batch.observation(), self._with_masks(self._batch.info())

    def step(self, actions):
        a = check_action(actions, (self.num_envs, 4))
        self.last_action = a
        if self.autoreset_mode is AutoresetMode.NEXT_STEP:
            return self._step_next(a)
        reward, terminated = self._batch.step(a)
        self._elapsed += 1
        truncated = self._truncated()
        obs, info = self._batch.observation(), self._batch.info()
        done = terminated | truncated
        if done.any():
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(done):
                final_obs[i] = obs[i]
            final_info = {k: v for k, v in info.items()}
            final_info.update({f"_{k}": done.copy() for k in info})
            self._batch.reset(done, self.np_random)
            self._elapsed[done] = 0
            flags = {"derailed": info["derailed"], "diverged": info["diverged"]}
            obs, info = self._batch.observation(), self._batch.info()
            info.update(flags)
            info = self._with_masks(info)
            info.update(final_obs=final_obs, _final_obs=done.copy(),
                        final_info=final_info, _final_info=done.copy())
        else:
            info = self._with_masks(info)
        return obs, reward, terminated, truncated, info

    def _step_next(self, a):
        """NEXT_STEP autoreset: the members that ended last step start their new episode now.

        The whole batch is stepped (one kernel call); the pending members' step from their final
        state is then overwritten by the reset, so their action has no effect, as gymnasium says.
        """
        pending = self._pending.copy()
        reward, terminated = self._batch.step(a)
        self._elapsed += 1
        if pending.any():
            self._batch.reset(pending, self.np_random)
            self._elapsed[pending] = 0
            reward = np.where(pending, 0.0, reward)
            terminated = terminated & ~pending
        truncated = self._truncated()
        self._pending = terminated | truncated
        info = self._batch.info()
        if pending.any():  # the step's flags describe the new episode's start for a reset member
            info["derailed"] = info["derailed"] & ~pending
            info["diverged"] = info["diverged"] & ~pending
        return self._batch.observation(), reward, terminated, truncated, self._with_masks(info)

    def _truncated(self) -> np.ndarray:
        """(N,) bool: the members at their time limit."""
        if self.max_episode_steps is None:
            return np.zeros(self.num_envs, bool)
        return self._elapsed >= self.max_episode_steps

    def _with_masks(self, info: dict) -> dict:
        """Add gymnasium's ``_key`` masks (every member carries every key)."""
        info.update({f"_{k}": self._mask_all for k in list(info)})
        return info

    def close_extras(self, **kwargs):
        self._batch = None
