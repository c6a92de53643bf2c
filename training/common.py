"""Shared entry point of ``training/ppo.py`` and ``training/sac.py``.

The machinery (TrainConfig, the SB3 vector env with VecNormalize and VecMonitor, callbacks, atomic
saving, resume) lives in :mod:`rail_env.training`, so that ``rail-env train`` uses the same
code; these scripts are thin command-line front ends.
"""

from __future__ import annotations

from rail_env.training import (  # noqa: F401  (re-exported for the scripts)
    ENV_ID, EVAL_SEED_OFFSET, TrainConfig, make_model, make_vec_env, parse_config, save_run, train)


def main(algo: str, argv=None, defaults: dict | None = None) -> int:
    config = parse_config(argv, algo=algo, defaults=defaults)
    train(config)
    print(f"saved {config.out / 'final_model.zip'} (+ _vecnormalize.npz), best_model.zip, "
          f"progress.csv, eval/evaluations.npz")
    return 0
