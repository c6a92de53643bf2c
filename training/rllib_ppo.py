"""Train a PPO hunting controller on RailEnv/Hunting-v0 with RLlib (new API stack, several env runners).

    python training/rllib_ppo.py --iterations 50 --env-runners 2 --envs-per-runner 32 --out runs/rllib_ppo
    python training/rllib_ppo.py --address auto --env-runners 495 --envs-per-runner 64 --out /shared/rllib_ppo

Each env runner is a Ray actor holding one native HuntingVectorEnv of ``--envs-per-runner``
coaches (the registered vector entry point, no SyncVectorEnv). Without ``--address`` Ray runs
embedded in this process on this machine; with it the run joins that cluster. The checkpoint is
``OUT/checkpoint`` (``Algorithm.from_checkpoint``). What a cluster can be expected to reach:
docs/scaling.md. The code is :mod:`rail_env.training.rllib`; needs the ``scale`` extra (Ray) and torch.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rail_env.training.config import parse_env_kwargs
from rail_env.training.rllib import ENV_ID, MINIBATCH, STEPS_PER_ENV, ppo_config, train

DEFAULTS = {"iterations": 20, "env_runners": 2, "envs_per_runner": 16, "out": Path("runs/rllib_ppo"),
            "seed": 0, "num_epochs": 5, "lr": 3e-4}


def parser() -> argparse.ArgumentParser:
    d = DEFAULTS
    p = argparse.ArgumentParser(description=f"Train PPO with RLlib on {ENV_ID} (native vector env per env runner)")
    p.add_argument("--iterations", type=int, default=d["iterations"],
                   help=f"training iterations (each samples --train-batch-size env steps; default {d['iterations']})")
    p.add_argument("--env-runners", type=int, default=d["env_runners"],
                   help=f"Ray env-runner actors sampling in parallel, one CPU each; 0 samples in this "
                        f"process (default {d['env_runners']})")
    p.add_argument("--envs-per-runner", type=int, default=d["envs_per_runner"],
                   help=f"coaches per env runner, stepped in one numba batch (default {d['envs_per_runner']})")
    p.add_argument("--out", type=Path, default=d["out"],
                   help=f"output directory; the checkpoint goes to OUT/checkpoint (default {d['out']})")
    p.add_argument("--address", default=None,
                   help="Ray cluster to join ('auto' or 'ray://HEAD:10001'); default: start Ray embedded "
                        "on this machine")
    p.add_argument("--seed", type=int, default=d["seed"],
                   help=f"seed of the envs and of the network initialisation (default {d['seed']})")
    p.add_argument("--train-batch-size", type=int, default=None,
                   help=f"env steps per iteration, summed over the env runners (default {STEPS_PER_ENV} per "
                        f"coach: env runners × envs per runner × {STEPS_PER_ENV})")
    p.add_argument("--minibatch-size", type=int, default=None,
                   help=f"samples per gradient step (default {MINIBATCH}, or the batch if smaller)")
    p.add_argument("--num-epochs", type=int, default=d["num_epochs"],
                   help=f"passes over each batch (default {d['num_epochs']})")
    p.add_argument("--lr", type=float, default=d["lr"], help=f"Adam learning rate (default {d['lr']:g})")
    p.add_argument("--env", action="append", default=[], metavar="KEY=VALUE",
                   help="environment keyword argument, e.g. --env speed_kmh=410 or --env max_episode_steps=300 "
                        "(repeatable; JSON values)")
    return p


def config_from_args(args):
    """The PPOConfig of parsed arguments (:func:`rail_env.training.rllib.ppo_config`)."""
    return ppo_config(env_config=parse_env_kwargs(args.env), num_env_runners=args.env_runners,
                      num_envs_per_env_runner=args.envs_per_runner, seed=args.seed,
                      train_batch_size=args.train_batch_size, minibatch_size=args.minibatch_size,
                      num_epochs=args.num_epochs, lr=args.lr)


def main(argv=None) -> int:
    p = parser()
    args = p.parse_args(argv)
    if args.iterations < 1:
        p.error(f"--iterations: must be >= 1, got {args.iterations}")
    try:
        config = config_from_args(args)
    except ValueError as exc:  # a bad flag: argparse's usage message, not a traceback
        p.error(str(exc))
    train(config, iterations=args.iterations, out=args.out, address=args.address)
    return 0


if __name__ == "__main__":
    sys.exit(main())
