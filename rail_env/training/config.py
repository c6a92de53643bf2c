"""The configuration of a training run and its command line.

:class:`TrainConfig` holds every hyper-parameter and path of one run; each field is a
``--field-name`` flag of ``training/ppo.py``, ``training/sac.py`` and ``rail-env train``
(:func:`add_arguments`, :func:`config_from_args`, :func:`parse_config`), environment keyword
arguments come as repeated ``--env KEY=VALUE`` (:func:`parse_env_kwargs`). The constants shared by
training and evaluation (the env id, the held-out seed range, the algorithms) live here too.
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ENV_ID = "RailEnv/Hunting-v0"
#: seeds of evaluation episodes start here; training uses ``config.seed``, so evaluation episodes
#: are held out as long as seed < EVAL_SEED_OFFSET
EVAL_SEED_OFFSET = 1_000_000
ALGOS = ("ppo", "sac")


@dataclass
class TrainConfig:
    """Everything a training run needs; every field is a command-line override (``--field-name``)."""

    algo: str = "ppo"  #: "ppo" or "sac"
    total_timesteps: int = 200_000  #: environment steps summed over all envs (more on resume)
    num_envs: int = 16  #: coaches stepped together in one numba batch
    seed: int = 0  #: seed of the training envs and of the policy initialisation
    out: Path = Path("runs/hunting")  #: output directory
    eval_freq: int = 20_000  #: evaluate every this many total env steps
    n_eval_episodes: int = 4  #: evaluation episodes per evaluation (one batch of that many coaches)
    checkpoint_freq: int = 50_000  #: checkpoint every this many total env steps
    progress_bar: bool = True  #: tqdm/rich progress bar
    max_minutes: float = 0.0  #: stop learning after this wall time [min] (0: no limit)
    resume: Path | None = None  #: checkpoint (.zip; its ``_vecnormalize.npz`` beside it) to continue
    learning_rate: float = 3e-4  #: Adam step size (PPO and SAC)
    gamma: float = 0.99  #: discount per control step (0.99 at 100 Hz: a 1 s horizon)
    n_steps: int = 128  #: PPO rollout length per env
    batch_size: int = 512  #: minibatch size (PPO and SAC)
    n_epochs: int = 5  #: PPO epochs per update
    log_std_init: float = -1.0  #: initial log std of the Gaussian policy (std ≈ 0.37 of full force)
    use_sde: bool = False  #: generalised state-dependent exploration (noise = random linear feedback)
    sde_sample_freq: int = -1  #: resample the gSDE noise matrix every this many steps (-1: per rollout)
    net_arch: str = "64,64"  #: hidden layer sizes of policy and value networks
    buffer_size: int = 200_000  #: SAC replay buffer
    learning_starts: int = 2_000  #: SAC random-action steps before learning
    gradient_steps: int = 1  #: SAC gradient steps per vector step
    norm_reward: bool = True  #: VecNormalize reward scaling
    env_kwargs: dict[str, Any] = field(default_factory=dict)  #: passed to gym.make_vec
    torch_threads: int = 1  #: torch CPU threads (1: the env batch and other users keep the cores)
    verbose: int = 1  #: 1 prints SB3's training log to stdout, 0 writes it to progress.csv only

    def to_json(self) -> dict:
        """The fields as JSON-friendly values (paths as strings): ``config.json``, Tune's configs."""
        return {k: (str(v) if isinstance(v, Path) else v) for k, v in dataclasses.asdict(self).items()}

    def per_env(self, total_steps: int) -> int:
        """SB3 callbacks count calls of the vector env, i.e. steps per env."""
        return max(1, total_steps // self.num_envs)

    @property
    def hidden(self) -> list[int]:
        return [int(s) for s in str(self.net_arch).split(",") if s.strip()]


_NOT_FLAGS = {"algo", "env_kwargs"}


def parse_env_kwargs(items: list[str]) -> dict[str, Any]:
    """``["KEY=VALUE", ...]`` → dict; values parse as JSON where they can (numbers, true/false,
    lists, dicts such as ``model_options={"yaw_dampers":true}``), else stay strings."""
    out = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"--env: expected KEY=VALUE, got {item!r}")
        key, text = item.split("=", 1)
        try:
            out[key.strip()] = json.loads(text)
        except ValueError:
            out[key.strip()] = text
    return out


def field_help() -> dict[str, str]:
    """{field: its ``#:`` comment in TrainConfig} — the help text of each flag, written once."""
    source = inspect.getsource(TrainConfig)
    return {m.group(1): m.group(2).strip() for m in re.finditer(r"^\s+(\w+): [^=]+=.*?#: (.*)$", source, re.M)}


def add_arguments(p: argparse.ArgumentParser, base: TrainConfig | None = None) -> None:
    """One ``--flag`` per TrainConfig field (help: the field's comment) plus repeatable
    ``--env KEY=VALUE``."""
    base = base or TrainConfig()
    helps = field_help()
    for f in dataclasses.fields(TrainConfig):
        if f.name in _NOT_FLAGS:
            continue
        flag = "--" + f.name.replace("_", "-")
        value = getattr(base, f.name)
        text = f"{helps.get(f.name, f.name)} (default {value})".replace("%", "%%")
        if isinstance(value, bool):
            p.add_argument(flag, action=argparse.BooleanOptionalAction, default=value, help=helps.get(f.name))
        elif f.name in {"out", "resume"}:
            p.add_argument(flag, type=Path, default=value, metavar="PATH", help=text)
        else:
            p.add_argument(flag, type=type(value), default=value, metavar=type(value).__name__.upper(), help=text)
    p.add_argument("--env", action="append", default=[], metavar="KEY=VALUE",
                   help="environment keyword argument, e.g. --env speed_kmh=410 (repeatable)")


def config_from_args(args, algo: str, base: TrainConfig | None = None) -> TrainConfig:
    if algo not in ALGOS:
        raise ValueError(f"algo: must be one of {list(ALGOS)}, got {algo!r}")
    base = base or TrainConfig()
    env_kwargs = {**base.env_kwargs, **parse_env_kwargs(args.env)}
    values = {f.name: getattr(args, f.name) for f in dataclasses.fields(TrainConfig)
              if f.name not in _NOT_FLAGS}
    return TrainConfig(algo=algo, env_kwargs=env_kwargs, **values)


def parse_config(argv: list[str] | None, *, algo: str, defaults: dict | None = None) -> TrainConfig:
    """TrainConfig from command-line overrides (``--total-timesteps``, ``--num-envs``, ``--seed``,
    ``--out``, ``--resume``, ``--env KEY=VALUE`` repeated, ...)."""
    base = TrainConfig(algo=algo, **(defaults or {}))
    p = argparse.ArgumentParser(description=f"Train a {algo.upper()} hunting controller on {ENV_ID}")
    add_arguments(p, base)
    return config_from_args(p.parse_args(argv), algo, base)
