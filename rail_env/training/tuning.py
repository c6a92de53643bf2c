"""SB3 runs as Ray Tune trials: seeds and hyper-parameter sweeps, checkpointed and resumable.

:func:`tune_sb3` trains one SB3 run (the run of :func:`rail_env.training.train`) per point of a
grid over TrainConfig fields, each run a Tune trial (``tune.Tuner`` over a function trainable,
:func:`sb3_trial`, wrapped in ``tune.with_resources``); Ray starts through
:func:`rail_env._ray.init` (embedded on this machine, or a cluster by address)::

    rows = tune_sb3({"learning_rate": [1e-4, 3e-4], "gamma": [0.98, 0.99]}, samples=3,
                    base=TrainConfig(total_timesteps=200_000), out=Path("runs/tune"), name="lr-gamma")

- **Grid.** ``param_space`` maps TrainConfig field names to lists of values; the trials are their
  product (``tune.grid_search``). ``samples=N`` repeats the grid with the seeds ``base.seed``,
  ``base.seed + 1``, ... (a seeded CPU run is deterministic, so a repeat needs its own seed to be a
  repeat at all); sweeping ``seed`` itself is the other way to get seeds.
- **Reports.** After every evaluation (SB3 EvalCallback: the same held-out episodes each time) the
  trial reports :data:`TUNE_METRICS` with a checkpoint (``model.zip``, ``model_vecnormalize.npz``,
  ``state.json``: the report); at the end it reports once more with ``finished`` true, with a
  checkpoint of the final model if it learnt on after the last evaluation (the metrics stay those
  of that evaluation, ``eval_timesteps`` says when). ``total_timesteps`` is the trial's whole
  budget.
- **Resuming.** A trial that Tune restores (an errored or interrupted one) continues from its
  latest checkpoint (TrainConfig.resume points at the checkpoint's ``model.zip``; the run learns
  the rest of its budget). That is the latest checkpoint in Tune's saved experiment state: a
  report logged just before the interruption, whose checkpoint the state had not yet taken in, is
  learnt and reported once more after the restore (``result.json`` then repeats those steps).
  ``resume=True`` restores an interrupted experiment
  (``tune.Tuner.restore``): finished trials are not re-run, unfinished and errored ones continue;
  the grid and the base config are the experiment's own (stored in each trial's config), so
  ``param_space``, ``base`` and ``samples`` are not used then.
- **Results.** ``out/<name>/results.csv`` (written atomically, returned as rows): per trial its
  parameters, ``status`` (``TERMINATED``, ``ERROR`` or ``INCOMPLETE``: interrupted, resumable),
  the last reported metrics, ``wall_time_s``, ``error``, ``checkpoint`` (the latest model zip) and
  ``trial_dir``.

Files in ``out/<name>``: Tune's experiment state; per trial a directory with Tune's
``params.json``, ``result.json`` and ``progress.csv`` (every report, across restores),
``checkpoint_NNNNNN/`` and ``sb3/``, the run directory of :mod:`rail_env.training` (``config.json``,
``final_model.*``, ``best_model.*``, ``eval/``, ``progress.csv``; after a restore ``eval/`` and
``progress.csv`` hold the part since the restore), which ``rail-env evaluate <trial>/sb3`` takes.
The SB3 files are written in the trial's working directory and copied into the trial directory
by the trial itself at every checkpoint and at its end (``SyncConfig(sync_artifacts=True)``), as
Tune's checkpoints are; on a multi-node cluster ``out`` must be a file system every node mounts.

Each trial runs torch with ``torch_threads`` threads (default 1) on ``cpus_per_trial`` Ray CPUs.
Needs the ``scale`` extra (Ray) beside ``train``; Ray is imported only when a function runs.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from rail_env.training.config import ALGOS, EVAL_SEED_OFFSET, TrainConfig
from rail_env.training.files import atomic_write_csv, atomic_write_text, save_run

#: what every report to Tune holds (rewards are undiscounted episode returns, not normalised)
TUNE_METRICS = ("eval_mean_reward",     # mean return of the held-out evaluation episodes
           "eval_std_reward",      # their standard deviation
           "eval_mean_ep_length",  # their mean length [control steps]
           "best_mean_reward",     # best eval_mean_reward so far (kept across restores)
           "train_mean_reward",    # mean return of the last 100 training episodes (NaN before one ends)
           "eval_timesteps",       # total env steps at that evaluation
           "timesteps")            # total env steps at the report
#: TrainConfig fields that are not trial parameters: a trial writes into its own directory and
#: continues from its own Tune checkpoint, a Ray worker has no terminal for a progress bar, and
#: environment keyword arguments are the same for all trials (``base.env_kwargs``)
_NOT_PARAMS = frozenset({"out", "resume", "progress_bar", "env_kwargs"})
TUNE_PARAMETERS = tuple(f.name for f in dataclasses.fields(TrainConfig) if f.name not in _NOT_PARAMS)
_MODEL = "model"  # the checkpoint's files: model.zip, model_vecnormalize.npz, state.json
_TABLE = "results.csv"


def tune_sb3(param_space: Mapping[str, Sequence], *, base: TrainConfig | None = None, out: Path,
             name: str = "tune", samples: int = 1, resume: bool = False, address: str | None = None,
             num_cpus: int | None = None, cpus_per_trial: int = 1, metric: str = "eval_mean_reward",
             mode: str = "max") -> list[dict]:
    """Run the grid ``param_space`` (TrainConfig field → values) of SB3 trainings as Tune trials
    in ``out/name``, or continue it (``resume``); write ``out/name/results.csv``, return its rows.

    ``base`` holds every other setting (default TrainConfig()); ``address`` a Ray cluster to join
    (default: Ray embedded here on ``num_cpus`` cores, default all); ``metric``/``mode`` (one of
    :data:`TUNE_METRICS`, "max"/"min") pick the best trial for Tune's records. Raises ValueError for a
    bad parameter or setting (before Ray starts), FileNotFoundError for ``resume`` without an
    experiment, ValueError for a fresh start onto an existing one. See the module docstring.
    """
    from rail_env import _validation as v

    v.choice("metric", metric, TUNE_METRICS)
    v.choice("mode", mode, ("max", "min"))
    cpus_per_trial = v.integer("cpus_per_trial", cpus_per_trial, 1, 1 << 16)
    if address is None and cpus_per_trial > (num_cpus or os.cpu_count() or 1):
        # Tune would wait forever for a trial that no node can hold
        raise ValueError(f"cpus_per_trial: must be at most the {num_cpus or os.cpu_count()} CPUs of the "
                         f"embedded Ray, got {cpus_per_trial}")
    if not isinstance(name, str) or not name or name in {".", ".."} or "/" in name or os.sep in name:
        raise ValueError(f"name: must be a plain directory name, got {name!r}")
    out = Path(out).resolve()  # Tune's storage_path must be absolute
    exp_dir = out / name
    base = TrainConfig() if base is None else base
    grid = None if resume else _grid(param_space, base, samples)  # fails before Ray is imported
    from rail_env import _ray

    ray = _ray.require()
    from ray import tune

    if resume and not tune.Tuner.can_restore(str(exp_dir)):
        raise FileNotFoundError(f"resume: no Tune experiment in {exp_dir}")
    if not resume and exp_dir.exists() and tune.Tuner.can_restore(str(exp_dir)):
        raise ValueError(f"name: an experiment exists in {exp_dir}; resume it (resume=True, --resume) "
                         f"or choose another name")
    started = not ray.is_initialized()
    _ray.init(address, num_cpus=num_cpus)
    # a checkpoint per evaluation forces an experiment snapshot each time (num_to_keep); at a
    # tiny budget that is every few seconds, which Tune would warn about at every report
    os.environ.setdefault("TUNE_WARN_EXCESSIVE_EXPERIMENT_CHECKPOINT_SYNC_THRESHOLD_S", "0")
    try:
        trainable = tune.with_resources(sb3_trial, {"cpu": cpus_per_trial})
        if resume:
            tuner = tune.Tuner.restore(str(exp_dir), trainable=trainable, resume_unfinished=True,
                                       resume_errored=True)
        else:
            tuner = tune.Tuner(
                trainable, param_space=_space(grid, base),
                tune_config=tune.TuneConfig(metric=metric, mode=mode, num_samples=1),
                run_config=tune.RunConfig(
                    storage_path=str(out), name=name, verbose=max(0, min(base.verbose, 2)),
                    # the latest checkpoint is what a restored trial continues from (and one
                    # before it); the best model is sb3/best_model.zip
                    checkpoint_config=tune.CheckpointConfig(num_to_keep=2),
                    sync_config=tune.SyncConfig(sync_artifacts=True)))
        rows = _rows(tuner.fit())
    finally:
        if started:
            ray.shutdown()
    _write_table(exp_dir / _TABLE, rows)
    return rows


def trial_space(param_space: Mapping[str, Sequence], base: TrainConfig | None = None,
                samples: int = 1) -> dict:
    """The Tune ``param_space`` of :func:`tune_sb3`: ``{"base": base as JSON values,
    NAME: tune.grid_search(values), ...}``, validated (raises ValueError naming the parameter).
    With :func:`sb3_trial` it makes a Tuner of your own (a search algorithm, a scheduler)."""
    base = TrainConfig() if base is None else base
    return _space(_grid(param_space, base, samples), base)


def _space(grid: dict, base: TrainConfig) -> dict:
    from ray import tune

    return {"base": dataclasses.replace(base, progress_bar=False).to_json(),
            **{k: tune.grid_search(values) for k, values in grid.items()}}


def _grid(param_space: Mapping[str, Sequence], base: TrainConfig | None = None, samples: int = 1) -> dict:
    """The validated grid ``{NAME: [values as the field's type], ...}`` (``seed`` added for
    ``samples`` > 1); checks every trial's settings. Raises ValueError naming the parameter (and
    the allowed names for an unknown one). Needs no Ray."""
    from rail_env import _validation as v

    base = TrainConfig() if base is None else base
    if base.resume is not None:
        raise ValueError("base.resume: a trial continues from its own Tune checkpoint; restore an experiment "
                         "with resume=True (--resume) instead")
    samples = v.integer("samples", samples, 1, EVAL_SEED_OFFSET)
    if not isinstance(param_space, Mapping):
        raise ValueError(f"param_space: expected a mapping NAME -> list of values, got {type(param_space).__name__}")
    out = {}
    for key, values in param_space.items():
        if key not in TUNE_PARAMETERS:
            raise ValueError(f"parameter {key!r}: not a trial parameter; allowed: {', '.join(TUNE_PARAMETERS)}")
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or len(values) == 0:
            raise ValueError(f"parameter {key!r}: expected a non-empty list of values, got {values!r}")
        out[key] = [_coerce(key, x, getattr(base, key)) for x in values]
        if len(set(map(repr, out[key]))) != len(out[key]):
            raise ValueError(f"parameter {key!r}: values repeat in {list(values)!r}")
    if samples > 1:
        if "seed" in out:
            raise ValueError("samples: repeats take the seeds base.seed, base.seed + 1, ...; with seed among the "
                             "parameters give samples=1")
        out["seed"] = [base.seed + k for k in range(samples)]
    for point in itertools.product(*out.values()):  # every trial's settings, before Ray starts
        _check(dataclasses.replace(base, **dict(zip(out, point))))
    return out


def _coerce(key: str, value, default):
    """``value`` as the type of the field's default (an int from a whole float such as 1e5)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"parameter {key!r}: expected true or false, got {value!r}")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value):
            raise ValueError(f"parameter {key!r}: expected a whole number, got {value!r}")
        return int(value)
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"parameter {key!r}: expected a finite number, got {value!r}")
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"parameter {key!r}: expected a string, got {value!r}")
    return value


def _check(c: TrainConfig) -> None:
    """The settings a trial needs to report at all; raises ValueError naming the field."""
    from rail_env import _validation as v

    v.choice("algo", c.algo, ALGOS)
    v.integer("total_timesteps", c.total_timesteps, 1, 1 << 62)
    v.integer("num_envs", c.num_envs, 1, 1 << 20)
    v.integer("n_eval_episodes", c.n_eval_episodes, 1, 1 << 20)
    if not (isinstance(c.eval_freq, int) and 1 <= c.eval_freq <= c.total_timesteps):
        # at least one evaluation per trial, or Tune never hears of it
        raise ValueError(f"eval_freq: must be a whole number in [1, total_timesteps = {c.total_timesteps}] so that "
                         f"every trial reports an evaluation, got {c.eval_freq!r}")
    # training seeds below EVAL_SEED_OFFSET keep the evaluation episodes held out
    v.integer("seed", c.seed, 0, EVAL_SEED_OFFSET - 1)
    v.integer("torch_threads", c.torch_threads, 1, 1 << 10)
    if not c.hidden:
        raise ValueError(f"net_arch: expected comma-separated layer sizes such as '64,64', got {c.net_arch!r}")


def _trial_config(config: Mapping) -> TrainConfig:
    """The TrainConfig of a trial from its Tune config (:func:`trial_space`): base with the trial's
    parameters set; ``out`` and ``resume`` are set by :func:`sb3_trial`."""
    base = dict(config["base"])
    base["out"], base["resume"] = Path(base["out"]), None
    return dataclasses.replace(TrainConfig(**base), **{k: x for k, x in config.items() if k != "base"})


def sb3_trial(config: dict) -> None:
    """The Tune function trainable: one SB3 run with the trial's TrainConfig (:func:`_trial_config`),
    continued from ``tune.get_checkpoint()`` when Tune restores the trial.

    Its SB3 files go to ``sb3/`` in the trial's working directory (Tune makes that the working
    directory of the worker, and syncs it to the trial directory in storage).
    """
    from ray import tune

    if os.environ.get("RAY_CHDIR_TO_TRIAL_DIR", "1") == "0":
        # without it the trials would share the driver's directory
        raise RuntimeError("sb3_trial: needs Tune's per-trial working directory (RAY_CHDIR_TO_TRIAL_DIR=0 is set)")
    run = dataclasses.replace(_trial_config(config), out=Path.cwd() / "sb3", progress_bar=False)
    checkpoint = tune.get_checkpoint()
    if checkpoint is None:
        _learn(run, _setup(run), {})
        return
    # as_directory is the checkpoint itself on local storage, a temporary download otherwise:
    # load everything inside it
    with checkpoint.as_directory() as d:
        state = json.loads((Path(d) / "state.json").read_text())
        left = run.total_timesteps - int(state["timesteps"])
        if left <= 0:  # budget reached before the interruption; only the final word was missing
            tune.report({**state, "finished": True})
            return
        # TrainConfig.resume counts total_timesteps on top of the checkpoint's steps
        run = dataclasses.replace(run, resume=Path(d) / f"{_MODEL}.zip", total_timesteps=left)
        setup = _setup(run)
    _learn(run, setup, state)


def _setup(config: TrainConfig):
    """The model and the evaluation env of a trial, set up as `rail_env.training.train` does."""
    from rail_env.training.run import setup

    model, eval_env, _ = setup(config)
    return model, eval_env


def _learn(config: TrainConfig, setup, state: dict) -> None:
    """Learn with the callbacks of :func:`rail_env.training.train` plus the Tune reports, then save
    the final model and report it if it learnt on after the last evaluation."""
    from stable_baselines3.common.callbacks import CallbackList, EvalCallback

    from rail_env.training.callbacks import _callbacks

    model, eval_env = setup
    callbacks = _callbacks(config, eval_env)
    evaluation = next(c for c in callbacks.callbacks if isinstance(c, EvalCallback))
    if "best_mean_reward" in state:  # a new best is one better than before the restore
        evaluation.best_mean_reward = float(state["best_mean_reward"])
    reporter = _tune_reporter(evaluation, state)
    # after EvalCallback in the list, so it sees an evaluation in the step it happens
    model.learn(total_timesteps=config.total_timesteps, callback=CallbackList([callbacks, reporter]),
                progress_bar=False, reset_num_timesteps=config.resume is None)
    save_run(model, config.out, "final_model")
    # the last word: finished (Tune's own "done" does not survive a restore reliably); with a
    # checkpoint of the final model if it learnt on after the last evaluation
    reporter.report(model, finished=True,
                    checkpoint=model.num_timesteps > reporter.metrics.get("timesteps", -1))
    model.get_env().close()
    eval_env.close()


def _tune_reporter(evaluation, state: dict):
    """An SB3 callback that reports to Tune after each new evaluation of ``evaluation`` (an
    EvalCallback with a log path), with a checkpoint of the model."""
    import numpy as np
    from stable_baselines3.common.callbacks import BaseCallback

    class TuneReport(BaseCallback):
        def __init__(self):
            super().__init__()
            self.seen = 0
            self.metrics = dict(state)  # the last report; a restored trial starts from its checkpoint's

        def _on_step(self) -> bool:
            if len(evaluation.evaluations_timesteps) > self.seen:
                self.seen = len(evaluation.evaluations_timesteps)
                returns = np.asarray(evaluation.evaluations_results[-1], float)
                self.metrics.update(
                    eval_mean_reward=float(returns.mean()), eval_std_reward=float(returns.std()),
                    eval_mean_ep_length=float(np.mean(evaluation.evaluations_length[-1])),
                    best_mean_reward=float(evaluation.best_mean_reward),
                    eval_timesteps=int(evaluation.evaluations_timesteps[-1]))
                self.report(self.model)
            return True

        def report(self, model, *, finished: bool = False, checkpoint: bool = True) -> None:
            from ray import tune

            episodes = [float(e["r"]) for e in model.ep_info_buffer or ()]
            metrics = {**{k: math.nan for k in TUNE_METRICS}, **self.metrics,
                       "train_mean_reward": float(np.mean(episodes)) if episodes else math.nan,
                       "timesteps": int(model.num_timesteps), "finished": finished}
            if not checkpoint:
                tune.report(metrics)
            else:
                with tempfile.TemporaryDirectory(prefix="rail_env_tune_") as d:
                    save_run(model, Path(d), _MODEL)
                    atomic_write_text(Path(d) / "state.json", json.dumps(metrics))
                    # Tune copies the directory into the trial's checkpoint_NNNNNN before returning
                    tune.report(metrics, checkpoint=tune.Checkpoint.from_directory(d))
            self.metrics = metrics

    return TuneReport()


def _rows(results) -> list[dict]:
    """One row per trial of a ResultGrid, in trial order."""
    rows = []
    for result in sorted(results, key=lambda r: Path(r.path).name):
        config = result.config or {}
        metrics = result.metrics or {}
        if result.error is not None:
            status = "ERROR"
        else:
            status = "TERMINATED" if metrics.get("finished") else "INCOMPLETE"
        lines = str(result.error).strip().splitlines() if result.error is not None else []
        ckpt = result.checkpoint
        rows.append({"trial": metrics.get("trial_id", Path(result.path).name),
                     **{k: x for k, x in config.items() if k != "base"},
                     "status": status,
                     **{k: metrics.get(k, math.nan) for k in TUNE_METRICS},
                     "wall_time_s": float(metrics.get("time_total_s", math.nan)),
                     "error": lines[-1] if lines else "",
                     "checkpoint": str(Path(ckpt.path) / f"{_MODEL}.zip") if ckpt is not None else "",
                     "trial_dir": str(result.path)})
    return rows


def _write_table(path: Path, rows: list[dict]) -> Path:
    """The rows as CSV, atomically."""
    return atomic_write_csv(path, rows, columns=["trial", "status"])


def best_trial(rows: list[dict], metric: str = "eval_mean_reward", mode: str = "max") -> dict | None:
    """The row with the best finite ``metric`` (``mode`` "max" or "min"), or None."""
    finite = [r for r in rows if isinstance(r.get(metric), (int, float)) and math.isfinite(r[metric])]
    if not finite:
        return None
    return (max if mode == "max" else min)(finite, key=lambda r: r[metric])
