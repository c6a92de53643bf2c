"""First-run experience (issue #21): the one-time work of an install, the first and a warm
``rail-env demo``, and a fresh process's ``gym.make`` + first ``step`` with warm caches.

Each figure runs in a subprocess with its own empty numba cache (``NUMBA_CACHE_DIR``) and table
cache (``RAIL_ENV_CACHE``), so it is what a fresh machine sees after ``pip install``:

1. ``rail-env warmup`` from empty caches: what ``make install`` adds after pip (compiling the
   demo's, the envs' and ``simulate``'s kernels, building the S1002/UIC60 tables);
2. ``rail-env demo`` right after it: the first ``make demo`` after the install (≤ 90 s);
3. ``rail-env demo`` again: warm (≤ 15 s);
4. a fresh process's ``gym.make`` + ``reset`` + first ``step`` (≤ 3 s, median of 3).

The machine's speed drifts 2–4× between days, so each row also gives its time over the same
process's reference: one pure-numpy workload (``_reference``) timed in a subprocess just
before (the ratio column); the load average is in the note.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))

from harness import Row  # noqa: E402

REFERENCE = ("import numpy as np, time; a = np.random.default_rng(0).normal(size=(300, 300)); t = time.perf_counter()\n"
             "for _ in range(40): a = np.tanh(a @ a.T / 300)\nprint(time.perf_counter() - t)")
FIRST_STEP = ("import time; t = time.perf_counter(); import gymnasium as gym, numpy as np, rail_env\n"
              "env = gym.make('RailEnv/Hunting-v0'); env.reset(seed=0); env.step(np.zeros(4))\n"
              "print(time.perf_counter() - t)")


def _run(args, env) -> float:
    t0 = time.perf_counter()
    subprocess.run(args, env=env, check=True, capture_output=True, text=True, timeout=3600)
    return time.perf_counter() - t0


def _reference(env) -> float:
    out = subprocess.run([sys.executable, "-c", REFERENCE], env=env, check=True, capture_output=True, text=True)
    return float(out.stdout.strip())


def run() -> list[Row]:
    cli = str(Path(sys.executable).with_name("rail-env"))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": f"{tmp}/numba", "RAIL_ENV_CACHE": f"{tmp}/tables",
               "OPENBLAS_NUM_THREADS": "1", "RAIL_ENV_QUIET": "1"}
        load = os.getloadavg()[0]
        cases = [("install's warm-up (rail-env warmup, empty caches)", [cli, "warmup"], "once per install"),
                 ("first rail-env demo after the install", [cli, "demo", "--out", f"{tmp}/out"], "≤ 90 s"),
                 ("rail-env demo, warm", [cli, "demo", "--out", f"{tmp}/out"], "≤ 15 s")]
        for case, args, budget in cases:
            ref = _reference(env)
            t = _run(args, env)
            rows.append(Row(case, t, t, t, budget, t / ref, f"reference {ref:.2f} s, load {load:.1f}"))
        ref = _reference(env)
        samples = []
        for _ in range(3):
            out = subprocess.run([sys.executable, "-c", FIRST_STEP], env=env, check=True, capture_output=True,
                                 text=True)
            samples.append(float(out.stdout.strip().splitlines()[-1]))
        med = statistics.median(samples)
        rows.append(Row("fresh process: import + gym.make + reset + first step (warm caches)", med, min(samples),
                        max(samples), "≤ 3 s", med / ref, f"reference {ref:.2f} s, load {os.getloadavg()[0]:.1f}"))
    return rows
