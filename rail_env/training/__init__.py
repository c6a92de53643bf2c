"""Training machinery for RailEnv/Hunting-v0 with stable-baselines3 (PPO, SAC).

Used by ``training/ppo.py``, ``training/sac.py`` and ``rail-env train``; the evaluation by
``training/evaluate.py``, ``training/baselines.py`` and ``rail-env evaluate``. The vector
environment is rail_env's batched ``HuntingVectorEnv`` (``gym.make_vec``) behind
:class:`rail_env.envs.SB3VecEnv`, wrapped in VecMonitor (episode statistics, before normalisation)
and VecNormalize (observation and reward scaling). Evaluation during training runs on a separate
vector env with the training observation statistics (synced by EvalCallback) and the SAME held-out
seed at every evaluation, so the learning curve compares like with like. Models and VecNormalize
statistics are written atomically (temp file + rename): an interrupted run never leaves a broken
checkpoint.

Output directory ``out``: ``config.json``, ``progress.csv`` (SB3 logger), ``eval/evaluations.npz``
(EvalCallback), ``best_model.zip`` + ``best_model_vecnormalize.npz``, ``final_model.*``,
``checkpoints/<algo>_<steps>_steps.*``.

One concept per module, every public name re-exported here (imported lazily):

- :mod:`~rail_env.training.config` — TrainConfig and its command line, the shared constants;
- :mod:`~rail_env.training.vec_env` — the SB3 vector env (with the step-error guard);
- :mod:`~rail_env.training.models` — PPO/SAC construction, the algorithm of a saved model;
- :mod:`~rail_env.training.callbacks` — evaluation, best model, checkpoints, wall-time limit;
- :mod:`~rail_env.training.run` — :func:`train`, one run, fresh or resumed;
- :mod:`~rail_env.training.files` — atomic writes and the files of a run directory;
- :mod:`~rail_env.training.controllers` — baselines and a saved policy as controllers;
- :mod:`~rail_env.training.evaluation` — held-out evaluation, its table, a rerun recording;
- :mod:`~rail_env.training.figures` — learning curve and controller comparison;
- :mod:`~rail_env.training.report` — the evaluation run behind ``rail-env evaluate``;
- :mod:`~rail_env.training.tuning` — SB3 runs as Ray Tune trials: seeds and sweeps, checkpointed,
  resumable (the ``scale`` extra);
- :mod:`~rail_env.training.rllib` — RLlib PPO on the native vector env (the ``scale`` extra).

Needs the ``train`` extra (stable-baselines3, torch); the modules import it only when used.
"""

from rail_env._lazy import lazy_exports

_NAMES = {
    "ENV_ID": "config",
    "EVAL_SEED_OFFSET": "config",
    "ALGOS": "config",
    "TrainConfig": "config",
    "parse_env_kwargs": "config",
    "add_arguments": "config",
    "config_from_args": "config",
    "parse_config": "config",
    "make_vec_env": "vec_env",
    "make_model": "models",
    "train": "run",
    "load_model": "models",
    "tune_sb3": "tuning",
    "sb3_trial": "tuning",
    "trial_space": "tuning",
    "best_trial": "tuning",
    "TUNE_METRICS": "tuning",
    "TUNE_PARAMETERS": "tuning",
    "ppo_config": "rllib",
    "train_rllib": "rllib",
    "build_algorithm": "rllib",
    "run_iterations": "rllib",
    "result_summary": "rllib",
    "env_config_with_next_step": "rllib",
    "check_env": "rllib",
    "atomic_save": "files",
    "atomic_write_text": "files",
    "norm_path_of": "files",
    "save_run": "files",
    "read_config": "files",
    "YAW_DAMPER_ARM": "controllers",
    "PASSIVE_COACH": "controllers",
    "Controller": "controllers",
    "ZeroAction": "controllers",
    "passive_yaw_dampers": "controllers",
    "YawPD": "controllers",
    "SB3Policy": "controllers",
    "FLANGE_LATERAL": "evaluation",
    "evaluate": "evaluation",
    "format_table": "evaluation",
    "record": "evaluation",
    "learning_curve_figure": "figures",
    "comparison_figure": "figures",
    "add_evaluate_arguments": "report",
    "run_evaluation": "report",
}

__getattr__, __dir__ = lazy_exports(__name__, _NAMES)
__all__ = sorted(_NAMES)
