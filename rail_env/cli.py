"""The ``rail-env`` command.

Each sub-command lives in its own module under ``rail_env.commands`` and exposes
``add_arguments(parser)`` and ``run(args) -> int``. Modules are imported only when their command
runs, so ``rail-env --help`` stays fast and an optional extra that is not installed only breaks
the command that needs it.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: sub-command name -> (module under rail_env.commands, one-line help)
COMMANDS = {
    "profiles": ("profiles", "draw S1002 and UIC60, and the wheel on the rail at a lateral shift"),
    "conicity": ("conicity", "print the rolling-radius-difference table and the equivalent conicity"),
    "contact": ("contact", "solve and draw the wheel-rail contact of a wheelset at a lateral shift"),
    "wheelset": ("wheelset", "elastic wheelset: mode table and mode-shape plots"),
    "track": ("track", "elastic track: rail dispersion and track receptance"),
    "simulate": ("simulate", "run a vehicle-track scenario (centred, hunting) and plot it"),
    "demo": ("demo", "short passive hunting run: writes a rerun recording and a PNG figure"),
    "train": ("train", "train a hunting controller with stable-baselines3"),
    "evaluate": ("evaluate", "evaluate a trained controller against the baselines"),
    "warmup": ("warmup", "compile the kernels and build the tables a first run needs (make install runs it)"),
    "sweep": ("sweep", "parameter study on Ray: critical-speed map over vehicle parameters"),
    "tune": ("tune", "SB3 seeds and hyper-parameter sweeps as Ray Tune trials"),
}


def _available():
    """Yield (name, module, help) for the commands whose module is installed."""
    for name, (mod, text) in COMMANDS.items():
        if importlib.util.find_spec(f"rail_env.commands.{mod}") is not None:
            yield name, mod, text


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rail-env",
        description="rail_env: railway vehicle–track dynamics with non-Hertzian wheel–rail contact.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, mod, text in _available():
        p = sub.add_parser(name, help=text, description=text)
        module = importlib.import_module(f"rail_env.commands.{mod}")
        module.add_arguments(p)
        p.set_defaults(_module=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args._module.run(args) or 0)
    except (ValueError, FileNotFoundError, FileExistsError) as exc:
        print(f"rail-env {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
