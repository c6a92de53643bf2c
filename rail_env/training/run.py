"""One training run: :func:`train`, fresh or resumed from a checkpoint.

Sets up the training and evaluation vector envs (VecNormalize: observation and reward scaling for
training; the evaluation env only normalises observations, with statistics synced from training),
the model (new, or loaded with its VecNormalize statistics, the step counter continuing), the SB3
logger and the callbacks, learns, and saves the final model. Writes into ``config.out`` the files
listed in :mod:`rail_env.training`.
"""

from __future__ import annotations

import json
from pathlib import Path

from rail_env.training.callbacks import _callbacks
from rail_env.training.config import EVAL_SEED_OFFSET, TrainConfig
from rail_env.training import normalization
from rail_env.training.files import atomic_write_text, norm_path_of, save_run
from rail_env.training.models import load_model, make_model
from rail_env.training.vec_env import make_vec_env


def setup(config: TrainConfig):
    """The run's model (new, or loaded from ``config.resume`` with its VecNormalize statistics),
    its SB3 logger and the evaluation env; writes ``config.json``. Returns (model, eval_env,
    fresh), ``fresh`` False for a resumed run (its step counter continues)."""
    import torch
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(config.torch_threads)
    config.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(config.out / "config.json", json.dumps(config.to_json(), indent=2))
    train_env = make_vec_env(config.num_envs, config.seed, config.env_kwargs)
    eval_env = VecNormalize(make_vec_env(config.n_eval_episodes, EVAL_SEED_OFFSET + config.seed,
                                         config.env_kwargs), training=False, norm_reward=False)
    if config.resume is not None:
        resume = Path(config.resume)
        if not resume.exists():
            raise FileNotFoundError(f"resume: no checkpoint {resume}")
        norm = norm_path_of(resume)
        train_env = (normalization.restore(normalization.load(norm), train_env) if norm.exists()
                     else VecNormalize(train_env, gamma=config.gamma, norm_reward=config.norm_reward))
        model = load_model(resume, env=train_env)  # our own checkpoint: rebuilt without unpickling
        fresh = False
    else:
        train_env = VecNormalize(train_env, gamma=config.gamma, norm_reward=config.norm_reward)
        model = make_model(train_env, config)
        fresh = True
    model.set_logger(configure(str(config.out), ["stdout", "csv"] if config.verbose else ["csv"]))
    return model, eval_env, fresh


def train(config: TrainConfig):
    """Run one training (fresh, or continued from ``config.resume``); returns the model.

    Writes into ``config.out`` the files listed in :mod:`rail_env.training`.
    """
    model, eval_env, fresh = setup(config)
    model.learn(total_timesteps=config.total_timesteps, callback=_callbacks(config, eval_env),
                progress_bar=config.progress_bar, reset_num_timesteps=fresh)
    save_run(model, config.out, "final_model")
    model.get_env().close()
    eval_env.close()
    return model
