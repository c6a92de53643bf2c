"""The SB3 algorithms: a fresh PPO or SAC model from a TrainConfig, and the algorithm class of a
saved model (for loading it to resume or to evaluate)."""

from __future__ import annotations

import json
from pathlib import Path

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
