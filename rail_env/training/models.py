"""The SB3 algorithms: a fresh PPO or SAC model from a TrainConfig, and a saved model loaded
without unpickling anything from the file (`load_model`; to resume or to evaluate)."""

from __future__ import annotations

import importlib
import json
import re
from pathlib import Path

import numpy as np

from rail_env.training.config import TrainConfig


def make_model(env, config: TrainConfig):
    """A fresh PPO or SAC model for ``env`` from the config's hyper-parameters."""
    from stable_baselines3 import PPO, SAC

    policy_kwargs = {"net_arch": config.hidden, "log_std_init": config.log_std_init}
    if config.algo == "ppo":
        # n_steps × num_envs samples per update; 1.28 s of coach motion per env at 100 Hz keeps
        # several hunting periods (≈ 0.2–0.3 s) inside one rollout.
        return PPO("MlpPolicy", env, n_steps=config.n_steps, batch_size=config.batch_size,
                   n_epochs=config.n_epochs, learning_rate=config.learning_rate, gamma=config.gamma,
                   gae_lambda=0.95, clip_range=0.2, ent_coef=0.0, use_sde=config.use_sde,
                   sde_sample_freq=config.sde_sample_freq, seed=config.seed, device="cpu",
                   policy_kwargs=policy_kwargs, verbose=config.verbose)
    # SAC: one gradient step per vector step keeps the update/sample ratio at 1/num_envs, which
    # is what makes batched envs pay off on 2 cores
    return SAC("MlpPolicy", env, learning_rate=config.learning_rate, gamma=config.gamma,
               buffer_size=config.buffer_size, batch_size=config.batch_size,
               learning_starts=config.learning_starts, train_freq=1,
               gradient_steps=config.gradient_steps, use_sde=config.use_sde,
               sde_sample_freq=config.sde_sample_freq, seed=config.seed, device="cpu",
               policy_kwargs=policy_kwargs, verbose=config.verbose)


def _algo_class(algo: str):
    """The SB3 class of ``algo`` ("ppo" or "sac")."""
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}[algo]


def _zip_class(model_path: Path) -> str:
    """The algorithm class name stored in an SB3 zip (its ``data`` JSON)."""
    import zipfile

    with zipfile.ZipFile(model_path) as zf:
        data = json.loads(zf.read("data"))
    module = str(data.get("policy_class", {}).get("__module__", ""))
    return "SAC" if module.startswith("stable_baselines3.sac") else "PPO"


class UntrustedModelError(ValueError):
    """An SB3 zip holds pickled objects that rail_env cannot rebuild without unpickling them."""


_UNSAFE = object()


def _parse_array(text) -> np.ndarray | None:
    """A printed numpy array (``"[-10. -10. ...]"``, as SB3 describes a space's bounds), or None
    if it was summarised or is not one."""
    if not isinstance(text, str) or "..." in text:
        return None
    try:
        return np.array([float(t) for t in text.replace("[", " ").replace("]", " ").split()])
    except ValueError:
        return None


def _box(item):
    from gymnasium import spaces

    if item.get(":type:") != "<class 'gymnasium.spaces.box.Box'>":
        return _UNSAFE
    shape, dtype = tuple(item.get("_shape") or ()), str(item.get("dtype"))
    low, high = _parse_array(item.get("low")), _parse_array(item.get("high"))
    if low is None or high is None or low.size != int(np.prod(shape)) or high.size != low.size or \
            dtype not in ("float32", "float64"):
        return _UNSAFE
    return spaces.Box(low.reshape(shape).astype(dtype), high.reshape(shape).astype(dtype), shape=shape, dtype=dtype)


def _constant_schedule(item):
    from stable_baselines3.common.utils import ConstantSchedule, FloatSchedule

    match = re.fullmatch(r"ConstantSchedule\(val=([-+0-9.eE]+)\)", str(item.get("value_schedule", "")))
    if item.get(":type:") != "<class 'stable_baselines3.common.utils.FloatSchedule'>" or match is None:
        return _UNSAFE
    return FloatSchedule(ConstantSchedule(float(match.group(1))))


def _sb3_class(module: str, name: str):
    def build(item):
        if item.get("__module__") != module or item.get(":type:") != "<class 'abc.ABCMeta'>":
            return _UNSAFE
        return getattr(importlib.import_module(module), name)
    return build


#: pickled entries of the SB3 zips rail_env writes, rebuilt from their JSON description instead of
#: unpickled: the policy and buffer classes, the spaces, constant schedules; the run-time buffers
#: of the last rollout are not needed to act or to continue learning (SB3 refills them).
_REBUILD = {
    ("ppo", "policy_class"): _sb3_class("stable_baselines3.common.policies", "ActorCriticPolicy"),
    ("sac", "policy_class"): _sb3_class("stable_baselines3.sac.policies", "SACPolicy"),
    ("ppo", "rollout_buffer_class"): _sb3_class("stable_baselines3.common.buffers", "RolloutBuffer"),
    ("sac", "replay_buffer_class"): _sb3_class("stable_baselines3.common.buffers", "ReplayBuffer"),
    **{(a, k): _box for a in ("ppo", "sac") for k in ("observation_space", "action_space")},
    **{(a, k): _constant_schedule for a in ("ppo", "sac") for k in ("lr_schedule", "clip_range")},
    **{(a, k): (lambda item: None) for a in ("ppo", "sac")
       for k in ("_last_obs", "_last_original_obs", "_last_episode_starts", "ep_info_buffer", "ep_success_buffer")},
}


def safe_objects(model_path: Path, algo: str) -> tuple[dict, list[str]]:
    """The replacements for the pickled entries of an SB3 zip (SB3's ``custom_objects``), and the
    keys of those that cannot be rebuilt without unpickling."""
    import zipfile

    with zipfile.ZipFile(model_path) as zf:
        data = json.loads(zf.read("data"))
    objects, unsafe = {}, []
    for key, item in data.items():
        if not (isinstance(item, dict) and ":serialized:" in item):
            continue
        build = _REBUILD.get((algo, key))
        value = build(item) if build is not None else _UNSAFE
        if value is _UNSAFE:
            unsafe.append(key)
        else:
            objects[key] = value
    return objects, unsafe


def load_model(model_path: Path, *, env=None, trust: bool = False):
    """Load a saved SB3 model (PPO or SAC) without running code from the file.

    An SB3 zip keeps some entries as pickles, and unpickling a crafted file runs arbitrary code.
    rail_env rebuilds the entries its own models contain from their JSON description (policy and
    buffer classes, spaces, constant schedules; `safe_objects`) and loads the weights with
    ``torch.load(weights_only=True)``, so nothing is unpickled. A zip with other pickled entries
    (a custom policy, a schedule function, e.g. a model from elsewhere) raises
    `UntrustedModelError` unless ``trust=True`` (``--trust``), which loads it as SB3 does,
    unpickling everything: only for files you trust.
    """
    model_path = Path(model_path)
    if not model_path.exists():
        raise FileNotFoundError(f"model: no file {model_path}")
    algo = "sac" if _zip_class(model_path) == "SAC" else "ppo"
    if trust:
        return _algo_class(algo).load(str(model_path), env=env, device="cpu")
    objects, unsafe = safe_objects(model_path, algo)
    if unsafe:
        raise UntrustedModelError(
            f"model: {model_path} holds pickled objects rail_env cannot rebuild safely ({', '.join(unsafe)}); "
            f"loading them would run code stored in the file. If you trust the file, pass --trust "
            f"(trust=True)")
    return _algo_class(algo).load(str(model_path), env=env, device="cpu", custom_objects=objects)
