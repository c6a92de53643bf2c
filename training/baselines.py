"""Baseline controllers for RailEnv/Hunting-v0 and their evaluation table.

    python training/baselines.py [--episodes 8] [--env KEY=VALUE ...]

- ``zero action``: a = 0, the passive coach without yaw dampers (it hunts at 410 km/h);
- ``passive yaw dampers``: the reference coach with its passive yaw dampers fitted, a = 0;
- ``yaw PD (virtual yaw spring)``: a classical PD law on the bogie–carbody relative yaw from the
  yaw-rate sensors (:class:`rail_env.training.YawPD`).

The classes live in :mod:`rail_env.training` so that ``rail-env evaluate`` uses them too.
"""

from __future__ import annotations

import argparse
import sys

from rail_env.training import (  # noqa: F401  (re-exported)
    YawPD, ZeroAction, evaluate, format_table, parse_env_kwargs, passive_yaw_dampers)


def baselines(force_limit: float = 20e3, control_hz: float = 100.0):
    """[zero action, passive yaw dampers, yaw PD] for an env with that force limit and rate."""
    return [ZeroAction(), passive_yaw_dampers(), YawPD(force_limit=force_limit, control_hz=control_hz)]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=8)
    p.add_argument("--env", action="append", default=[], metavar="KEY=VALUE")
    args = p.parse_args(argv)
    env_kwargs = parse_env_kwargs(args.env)
    rows = evaluate(baselines(env_kwargs.get("force_limit", 20e3), env_kwargs.get("control_hz", 100.0)),
                    env_kwargs=env_kwargs, n_episodes=args.episodes)
    print(format_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
