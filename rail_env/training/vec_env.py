"""The vector environment SB3 trains on.

rail_env's batched ``HuntingVectorEnv`` (``gym.make_vec``) behind :class:`rail_env.envs.SB3VecEnv`,
with a guard that turns a numerical error of a plant step into a batch restart (a long run
survives it), wrapped in VecMonitor (episode statistics, before normalisation). VecNormalize is
added by :func:`rail_env.training.train`, which owns the normalisation statistics.
"""

from __future__ import annotations

from rail_env.training.config import ENV_ID


def make_vec_env(num_envs: int, seed: int, env_kwargs: dict):
    """rail_env's batched vector env as an SB3 VecEnv with episode statistics (VecMonitor)."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import VecMonitor

    from rail_env.envs.registration import register_envs
    from rail_env.envs import SB3VecEnv

    register_envs()
    venv = SB3VecEnv(gym.make_vec(ENV_ID, num_envs=num_envs, **env_kwargs))
    venv.seed(seed)
    return VecMonitor(_guarded(venv))


def _guarded(venv):
    """``venv`` with a guard: an exception raised inside a step (a numerical error of the plant,
    e.g. the ZeroDivisionError of a partial reset seen with rail_env 0.1) ends every member's
    episode as a truncation and restarts the whole batch, instead of killing a long run. Each
    event is reported on stderr and counted in ``guard.errors``."""
    import sys

    import numpy as np
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class Guard(VecEnvWrapper):
        errors = 0

        def reset(self):
            self._last = self.venv.reset()
            return self._last

        def step_wait(self):
            try:
                obs, rew, dones, infos = self.venv.step_wait()
            except (ArithmeticError, ValueError, FloatingPointError) as exc:
                Guard.errors += 1
                print(f"rail_env.training: env step raised {exc!r}; batch restarted "
                      f"({Guard.errors} so far)", file=sys.stderr)
                last = self._last
                obs = self.venv.reset()
                n = self.num_envs
                rew = np.zeros(n, np.float32)
                dones = np.ones(n, bool)
                infos = [{"terminal_observation": last[i], "TimeLimit.truncated": True} for i in range(n)]
            self._last = obs
            return obs, rew, dones, infos

    return Guard(venv)
