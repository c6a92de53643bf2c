"""VecNormalize statistics as plain arrays, saved and loaded without pickle (issue #21).

SB3's ``VecNormalize.save`` pickles the whole wrapper, and loading such a file runs whatever code
it holds. The statistics are a handful of numbers: the running mean, variance and count of the
observations and of the discounted return, the clip limits, γ and ε. They go into
``X_vecnormalize.npz`` beside the model ``X.zip`` (`files.norm_path_of`), atomically and with a
checksum (`rail_env._cache.save`), and come back into a new VecNormalize (`restore`) or
normalise observations directly (`normalize_obs`, what evaluation needs).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rail_env import _cache

FIELDS = ("obs_mean", "obs_var", "obs_count", "ret_mean", "ret_var", "ret_count", "clip_obs", "clip_reward",
          "gamma", "epsilon", "norm_obs", "norm_reward")


def statistics(venv) -> dict:
    """The statistics of a VecNormalize as arrays."""
    return {"obs_mean": venv.obs_rms.mean, "obs_var": venv.obs_rms.var, "obs_count": venv.obs_rms.count,
            "ret_mean": venv.ret_rms.mean, "ret_var": venv.ret_rms.var, "ret_count": venv.ret_rms.count,
            "clip_obs": venv.clip_obs, "clip_reward": venv.clip_reward, "gamma": venv.gamma,
            "epsilon": venv.epsilon, "norm_obs": venv.norm_obs, "norm_reward": venv.norm_reward}


def save(venv, path: Path) -> Path:
    """Write the statistics of ``venv`` to ``path`` (.npz), atomically."""
    return _cache.save(Path(path), statistics(venv))


def load(path: Path) -> dict:
    """The statistics in ``path`` (verified, no pickle); raises ValueError naming the file."""
    try:
        s = _cache._load(Path(path))
    except (OSError, ValueError, KeyError) as exc:
        raise ValueError(f"{path}: not a readable VecNormalize statistics file ({exc})") from None
    missing = sorted(set(FIELDS) - set(s))
    if missing:
        raise ValueError(f"{path}: VecNormalize statistics without {missing}")
    return s


def normalize_obs(stats: dict, obs: np.ndarray) -> np.ndarray:
    """Observations normalised as VecNormalize.normalize_obs does (float32, as it returns)."""
    if not bool(stats["norm_obs"]):
        return obs
    c = float(stats["clip_obs"])
    z = np.clip((obs - stats["obs_mean"]) / np.sqrt(stats["obs_var"] + float(stats["epsilon"])), -c, c)
    return z.astype(np.float32)


def restore(stats: dict, venv):
    """A VecNormalize around ``venv`` holding ``stats`` (to continue a training run)."""
    from stable_baselines3.common.vec_env import VecNormalize

    norm = VecNormalize(venv, norm_obs=bool(stats["norm_obs"]), norm_reward=bool(stats["norm_reward"]),
                        clip_obs=float(stats["clip_obs"]), clip_reward=float(stats["clip_reward"]),
                        gamma=float(stats["gamma"]), epsilon=float(stats["epsilon"]))
    norm.obs_rms.mean, norm.obs_rms.var = stats["obs_mean"].copy(), stats["obs_var"].copy()
    norm.obs_rms.count = float(stats["obs_count"])
    norm.ret_rms.mean, norm.ret_rms.var = stats["ret_mean"].copy(), stats["ret_var"].copy()
    norm.ret_rms.count = float(stats["ret_count"])
    return norm


def convert_pickle(path: Path, *, trust: bool = False) -> Path:
    """Convert an SB3 ``*_vecnormalize.pkl`` into the ``.npz`` beside it. Unpickling runs code
    from the file: pass ``trust=True`` only for a file you made. Returns the new path."""
    if not trust:
        raise ValueError(f"{path}: unpickling a file runs its code; pass trust=True for a file you made")
    import pickle

    with open(path, "rb") as fh:
        venv = pickle.load(fh)  # noqa: S301  (explicitly trusted by the caller)
    return save(venv, Path(str(path).removesuffix(".pkl") + ".npz"))
