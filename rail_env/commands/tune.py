"""``rail-env tune``: SB3 seeds and hyper-parameter sweeps as Ray Tune trials.

Example (2 learning rates × 3 seeds = 6 PPO trials, Ray embedded on this machine; ``--address
auto`` or ``ray://head:10001`` runs them on a cluster)::

    rail-env tune --param learning_rate=1e-4,3e-4 --samples 3 --total-timesteps 200000 --name lr

Every TrainConfig field is a flag as for ``rail-env train`` and sets all trials; ``--param``
overrides one per trial. Writes ``DIR/NAME/results.csv`` (one row per trial) and each trial's
run in ``DIR/NAME/<trial>/sb3``; ``--resume`` continues an interrupted experiment without re-running
finished trials (the code is :mod:`rail_env.training.tuning`). Needs the ``train`` and ``scale``
extras (stable-baselines3, Ray).
"""

from __future__ import annotations

import json
import math
from pathlib import Path


def parse_param(text: str) -> tuple[str, list]:
    """``NAME=V1,V2,...`` (each value JSON where it parses: numbers, true/false; else a string) or
    ``NAME=[JSON list]`` (for values with commas, e.g. ``net_arch=["64,64","128,128"]``)."""
    if "=" not in text:
        raise ValueError(f"--param: expected NAME=V1,V2,... or NAME=[JSON list], got {text!r}")
    name, spec = (s.strip() for s in text.split("=", 1))
    if spec.startswith("["):
        try:
            values = json.loads(spec)
        except ValueError as exc:
            raise ValueError(f"--param {name}: not a JSON list: {spec!r} ({exc})") from None
    else:
        values = [_value(s.strip()) for s in spec.split(",")]
    if not name or not values or any(x == "" for x in values):
        raise ValueError(f"--param: expected NAME=V1,V2,... with no empty value, got {text!r}")
    return name, values


def _value(text: str):
    try:
        return json.loads(text)
    except ValueError:
        return text


def add_arguments(parser) -> None:
    from rail_env.training import ALGOS, add_arguments as train_arguments
    from rail_env.training.tuning import TUNE_METRICS, TUNE_PARAMETERS

    # the experiment's --out and --resume replace the run's flags of the same name: a trial writes
    # into its own directory and continues from its own Tune checkpoint ("resolve" drops the
    # run's versions); the group of the experiment's flags is shown first
    exp = parser.add_argument_group("experiment", conflict_handler="resolve")
    run = parser.add_argument_group(
        "every trial (the flags of rail-env train; a --param overrides one per trial)", conflict_handler="resolve")
    run.add_argument("--algo", choices=ALGOS, default="ppo", help="algorithm (default ppo)")
    train_arguments(run)
    parser.set_defaults(resume=None)  # TrainConfig.resume, set per trial from its checkpoint
    exp.add_argument("--param", action="append", default=[], metavar="NAME=V1,V2,...",
                     help="a grid axis, repeatable: a TrainConfig field and its values (JSON numbers, true/false, "
                          "else strings; NAME=[JSON list] for values with commas). Names: "
                          + ", ".join(TUNE_PARAMETERS))
    exp.add_argument("--samples", type=int, default=1,
                     help="repeats of the grid, with seeds --seed, --seed + 1, ... (default 1)")
    exp.add_argument("--out", type=Path, default=Path("runs/tune"),
                     help="directory of experiments (default runs/tune); this one goes to OUT/NAME")
    exp.add_argument("--name", default="tune", help="experiment name, its directory under --out (default tune)")
    exp.add_argument("--resume", dest="resume_experiment", action="store_true",
                     help="continue the interrupted experiment OUT/NAME: finished trials are kept, the others "
                          "continue from their latest checkpoint (its own grid and settings; --param and the "
                          "trial flags are not used)")
    exp.add_argument("--address", default=None,
                     help="Ray cluster address ('auto', 'ray://head:10001'); default: Ray embedded here")
    exp.add_argument("--num-cpus", type=int, default=None,
                     help="cores of the embedded Ray (default all)")
    exp.add_argument("--cpus-per-trial", type=int, default=1,
                     help="Ray CPUs per trial (default 1; torch threads: --torch-threads)")
    exp.add_argument("--metric", choices=TUNE_METRICS, default="eval_mean_reward", metavar="METRIC",
                     help="reported metric that picks the best trial (default eval_mean_reward): "
                          + ", ".join(TUNE_METRICS))
    exp.add_argument("--mode", choices=("max", "min"), default="max", help="best is max or min (default max)")


def run(args) -> int:
    from rail_env.training import config_from_args
    from rail_env.training.tuning import TUNE_METRICS, best_trial, tune_sb3

    grid = dict(parse_param(p) for p in args.param)
    if len(grid) != len(args.param):
        raise ValueError("--param: each name once")
    base = config_from_args(args, args.algo)
    rows = tune_sb3(grid, base=base, out=args.out, name=args.name, samples=args.samples,
                    resume=args.resume_experiment, address=args.address, num_cpus=args.num_cpus,
                    cpus_per_trial=args.cpus_per_trial, metric=args.metric, mode=args.mode)
    fixed = {"trial", "status", "wall_time_s", "error", "checkpoint", "trial_dir", *TUNE_METRICS}
    names = [k for k in (rows[0] if rows else {}) if k not in fixed]  # the parameters
    print("  ".join(f"{c:>12s}" for c in ["trial", *names, "status", args.metric, "timesteps"]))
    for r in rows:
        cells = [r["trial"], *(json.dumps(r[n]) for n in names), r["status"], _number(r[args.metric]),
                 str(r["timesteps"])]
        print("  ".join(f"{c:>12s}" for c in cells) + (f"  {r['error']}" if r["error"] else ""))
    table = Path(args.out).resolve() / args.name / "results.csv"
    best = best_trial(rows, args.metric, args.mode)
    print(f"wrote {table}; {len(rows)} trials")
    if best is not None:
        params = ", ".join(f"{n}={json.dumps(best[n])}" for n in names)
        print(f"best trial ({args.metric}, {args.mode}): {best['trial']} {params} {args.metric}="
              f"{_number(best[args.metric])}; checkpoint {best['checkpoint']}; run {best['trial_dir']}/sb3")
    unfinished = [r for r in rows if r["status"] != "TERMINATED"]
    if unfinished:
        print(f"{len(unfinished)} trials not finished; continue with: rail-env tune --out {args.out} "
              f"--name {args.name} --resume")
        return 1
    return 0


def _number(x) -> str:
    return f"{x:.4g}" if isinstance(x, (int, float)) and math.isfinite(x) else "nan"
