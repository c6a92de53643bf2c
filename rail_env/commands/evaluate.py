"""``rail-env evaluate``: a saved controller against the baselines on held-out seeds.

Prints the table of ``rail_env.training.format_table``; ``--out DIR`` also writes
``evaluation.md``, ``comparison.png`` and (for a run directory) ``learning_curve.png``,
``--rerun FILE.rrd`` a rerun recording of the first episode.
"""

from __future__ import annotations


def add_arguments(parser) -> None:
    from rail_env.training import add_evaluate_arguments

    add_evaluate_arguments(parser)


def run(args) -> int:
    from rail_env.training import run_evaluation

    run_evaluation(args)
    return 0
