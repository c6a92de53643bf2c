"""Evaluate a saved policy against the baselines on held-out seeds.

    python training/evaluate.py runs/ppo                     # the run's best_model.zip
    python training/evaluate.py runs/ppo/final_model.zip --episodes 16 --out training/results
    python training/evaluate.py --rerun out/policy.rrd runs/ppo

Prints the table (rms wheelset lateral displacement, share of time in flange contact, mean and
maximum frictional power, maximum Y/Q, derailments, return) for the policy, zero action (the
passive coach), passive yaw dampers and the classical yaw PD. Same as ``rail-env evaluate``.
"""

from __future__ import annotations

import argparse
import sys

from rail_env.training import add_evaluate_arguments, run_evaluation


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_evaluate_arguments(p)
    run_evaluation(p.parse_args(argv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
