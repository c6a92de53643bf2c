"""``rail-env warmup``: do the first run's one-time work now — build the contact tables and
compile the numba kernels that the demo, the environments and ``simulate`` use — so that later
runs start warm. ``make install`` runs it; running it again costs seconds.

The kernels and tables are cached on disk (numba's cache beside the package, the tables in
``$RAIL_ENV_CACHE``); anything not covered here (e.g. the detailed contact, ``--detailed``) is
compiled on its first use instead.
"""

from __future__ import annotations

import tempfile
import time


def add_arguments(parser) -> None:
    parser.add_argument("--detailed", action="store_true",
                        help="also compile the detailed (non-Hertzian) contact integrated in the dynamics")


def run(args) -> int:
    import gymnasium as gym
    import numpy as np

    import rail_env  # noqa: F401  (registers the ids)
    from rail_env._progress import note

    t_all = time.perf_counter()
    stages = [("the demo (env, rerun recording, figure)", _demo),
              ("the batched vector env (N >= 4 runs in parallel)", lambda: _vector(gym, np)),
              ("simulate (compiled recording loop)", _simulate)]
    if args.detailed:
        stages.append(("the detailed contact in the dynamics", _detailed))
    for what, fn in stages:
        t0 = time.perf_counter()
        note(f"warm-up: {what} ...")
        fn()
        note(f"warm-up: {what}: {time.perf_counter() - t0:.1f} s")
    print(f"warm-up done in {time.perf_counter() - t_all:.1f} s; kernels and tables are cached")
    return 0


def _demo() -> None:
    import argparse
    import contextlib
    import io

    from rail_env.commands import demo

    with tempfile.TemporaryDirectory() as out, contextlib.redirect_stdout(io.StringIO()):
        demo.run(argparse.Namespace(out=out, duration=0.02, speed=410.0, seed=0, contact="fast"))


def _vector(gym, np) -> None:
    envs = gym.make_vec("RailEnv/Hunting-v0", num_envs=8)
    envs.reset(seed=0)
    envs.step(np.zeros((8, 4)))
    envs.close()


def _simulate() -> None:
    from rail_env import simulate

    simulate("hunting", duration=0.01)


def _detailed() -> None:
    from rail_env import simulate

    simulate("hunting", duration=0.004, contact="detailed")
