"""The evaluation run behind ``rail-env evaluate`` and ``training/evaluate.py``.

Its command line (:func:`add_evaluate_arguments`) and :func:`run_evaluation`: a saved model or a
run directory (its ``best_model.zip`` and ``config.json``) against the baselines on held-out
episodes; prints the table and, with ``--out``, writes ``evaluation.md`` (atomically), the
comparison figure and, for a run, the learning curve; ``--rerun`` records episode 0.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from rail_env.training.config import ENV_ID, EVAL_SEED_OFFSET, parse_env_kwargs
from rail_env.training.controllers import SB3Policy, YawPD, ZeroAction, passive_yaw_dampers
from rail_env.training.evaluation import FLANGE_LATERAL, evaluate, format_table, record
from rail_env.training.figures import comparison_figure, learning_curve_figure
from rail_env.training.files import atomic_write_text, read_config
from rail_env.training.models import _zip_class


def add_evaluate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", nargs="?", type=Path, default=None,
                   help="a saved model (.zip, VecNormalize statistics beside it) or a run directory "
                        "(its best_model.zip); omit to evaluate the baselines only")
    p.add_argument("--episodes", type=int, default=8, help="held-out episodes (default 8)")
    p.add_argument("--seed", type=int, default=EVAL_SEED_OFFSET + 12345,
                   help=f"seed of the held-out episodes (default {EVAL_SEED_OFFSET + 12345})")
    p.add_argument("--steps", type=int, default=500, help="control steps per episode (default 500 = 5 s)")
    p.add_argument("--env", action="append", default=[], metavar="KEY=VALUE",
                   help="environment keyword argument (default: the run's config.json)")
    p.add_argument("--trust", action="store_true",
                   help="load a model zip that holds pickled objects rail_env cannot rebuild (e.g. a custom "
                        "policy from elsewhere); unpickling runs code stored in the file, so only for files "
                        "you trust")
    p.add_argument("--no-baselines", action="store_true", help="evaluate the policy only")
    p.add_argument("--out", type=Path, default=None,
                   help="write evaluation.md, comparison.png (and learning_curve.png for a run) here")
    p.add_argument("--rerun", type=Path, default=None, help="write a rerun recording (.rrd) of episode 0")


def run_evaluation(args) -> list[dict]:
    """Evaluate the policy of ``args.model`` and the baselines; print (and write) the table."""
    controllers, env_kwargs, run_dir = [], {}, None
    if args.model is not None:
        model = Path(args.model)
        if model.is_dir():
            run_dir, model = model, model / "best_model.zip"
        if not model.exists():
            raise FileNotFoundError(f"model: no file {model}")
        for d in (model.parent, model.parent.parent):
            if (d / "config.json").exists():
                run_dir = run_dir or d
                env_kwargs = read_config(d).get("env_kwargs", {})
                break
        algo = _zip_class(model)
        controllers.append(SB3Policy(model, name=f"{algo} policy", trust=args.trust))
    env_kwargs = {**env_kwargs, **parse_env_kwargs(args.env)}
    if args.episodes < 1 or args.steps < 1:
        raise ValueError("--episodes and --steps: must be >= 1")
    if not args.no_baselines:
        controllers += [ZeroAction(), passive_yaw_dampers(),
                        YawPD(force_limit=env_kwargs.get("force_limit", 20e3),
                              control_hz=env_kwargs.get("control_hz", 100.0))]
    rows = evaluate(controllers, env_kwargs=env_kwargs, n_episodes=args.episodes, seed=args.seed,
                    steps=args.steps, trace=args.out is not None)
    table = format_table(rows)
    print(table)
    if args.out is not None:
        text = (f"Held-out evaluation on {ENV_ID} ({args.episodes} episodes of {args.steps} steps, "
                f"seed {args.seed}, env {json.dumps(env_kwargs)}); flange contact = some wheelset "
                f"beyond {FLANGE_LATERAL * 1e3:.1f} mm\n\n{table}\n")
        atomic_write_text(Path(args.out) / "evaluation.md", text)
        comparison_figure(rows, Path(args.out) / "comparison.png")
        if run_dir is not None:
            refs = ({r["name"]: r["return"] for r in rows if r["name"] != rows[0]["name"]}
                    if args.model is not None else {})
            learning_curve_figure(run_dir, Path(args.out) / "learning_curve.png", refs)
        print(f"wrote {Path(args.out) / 'evaluation.md'} and figures")
    if args.rerun is not None:
        record(controllers[0], args.rerun, env_kwargs=env_kwargs, seed=args.seed, steps=args.steps)
        print(f"wrote {args.rerun}")
    return rows
