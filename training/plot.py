"""Learning curve of a training run (``progress.csv`` and ``eval/evaluations.npz``).

    python training/plot.py runs/ppo [--out training/results/learning_curve.png]

The comparison figure of the controllers is written by ``training/evaluate.py --out DIR``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rail_env.training import comparison_figure, learning_curve_figure  # noqa: F401


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", type=Path, help="run directory")
    p.add_argument("--out", type=Path, default=None, help="PNG (default RUN/learning_curve.png)")
    args = p.parse_args(argv)
    print(learning_curve_figure(args.run, args.out or args.run / "learning_curve.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
