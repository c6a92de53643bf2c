"""``rail-env train``: train a PPO or SAC hunting controller on RailEnv/Hunting-v0.

The same as ``training/ppo.py`` / ``training/sac.py`` (the code is :mod:`rail_env.training`):
every TrainConfig field is a flag, env keyword arguments go with ``--env KEY=VALUE``. Needs the
``train`` extra (stable-baselines3).
"""

from __future__ import annotations

from pathlib import Path


def add_arguments(parser) -> None:
    from rail_env.training import ALGOS, add_arguments as train_arguments

    parser.add_argument("--algo", choices=ALGOS, default="ppo", help="algorithm (default ppo)")
    train_arguments(parser)
    parser.set_defaults(out=None)


def run(args) -> int:
    from rail_env.training import config_from_args, train

    if args.out is None:
        args.out = Path("runs") / args.algo
    config = config_from_args(args, args.algo)
    train(config)
    print(f"saved {config.out / 'final_model.zip'}; evaluate with: rail-env evaluate {config.out}")
    return 0
