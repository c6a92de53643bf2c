"""RLlib scaling on this machine: env steps/s of PPO sampling with 1 and 2 env runners (docs/scaling.md).

Everything runs in ONE child process, so that the ratios compare like with like on this shared
machine, whose speed moves 2–4× between days (and by tens of % within minutes):

- the reference: the same native vector env (``gym.make_vec``, NEXT_STEP autoreset) stepped in
  that process with random actions, with 1 numba thread (what an env runner gets: one Ray CPU)
  and with 2 (every core, one process); at 1 thread it is timed again in every round of every
  RLlib case, alternating with RLlib's calls (as bench_envs' paired rounds);
- Ray's start-up (``import ray`` + :func:`rail_env._ray.init`, local, 2 CPUs) and, per case, the
  algorithm's build (env-runner actors started, their envs and RLModules built);
- RLlib sampling: ``synchronous_parallel_sample`` over the env runner group — the call of PPO's
  ``training_step`` — with R = 1 and 2 remote env runners × N = 16 and 64 coaches, 128 steps per
  coach per call (``rollout_fragment_length``), so B = R·N·128 env steps. ``ratio`` = RLlib rate /
  (R × in-process rate at 1 thread), the median of the per-round ratios: the share of the env's
  own speed left after RLlib's work per step (RLModule inference, connectors, episode
  bookkeeping, serialising the episodes in the runner and shipping them to the driver). The note
  gives the 2-vs-1-runner scaling, the pickled size of the episodes per env step (what a cluster's
  network carries to the learner) and the time to unpickle them (what the driver does, serially,
  with every runner's episodes);
- the same at N = 64 with the env's info dict dropped (a diagnostic subclass, ``LeanHunting-v0``
  below): how much of that is the per-step info (13 arrays per coach and step);
- the learner: ``learner_group.update`` on one sampled batch, as PPO calls it (5 epochs of
  minibatches of 512, one torch thread), and with 1 epoch, which separates the per-sample cost
  that does not scale with the epochs (episodes to a train batch, GAE, the value pass); and one
  whole PPO iteration (``algo.train()``: sampling, learner update, weight broadcast).

Ray runs inside a loopback-only network namespace (tests/ray_isolation.py: Ray's servers listen on
every interface otherwise); where none can be made the row says so. Load: ``os.getloadavg()``.

Run: ``python benchmarks/run.py ray`` (3–6 min).
"""

from __future__ import annotations

import json
import os
import pickle
import statistics
import sys
import time
from pathlib import Path

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from harness import Row, measure  # noqa: E402

ROOT = Path(HERE).parent
ENV_ID = "rail_env:RailEnv/Hunting-v0"
#: the diagnostic env: Hunting-v0 with an empty info dict ("bench_ray:" makes the env runners import
#: this module, which registers it)
LEAN_ID = "bench_ray:LeanHunting-v0"
#: (coaches per env runner, remote env runners, env id)
CASES = ((16, 1, ENV_ID), (16, 2, ENV_ID), (64, 1, ENV_ID), (64, 2, ENV_ID), (64, 1, LEAN_ID))
FRAGMENT = 128  #: env steps per coach per sampling call (as SB3's n_steps in rail_env.training)
ROUNDS = 3  #: timed rounds (reference, sampling, learner update, PPO iteration) per case, after one untimed


def make_lean_env(num_envs: int = 1, **kwargs):
    """Vector entry point of ``LeanHunting-v0``: HuntingVectorEnv returning ``{}`` as its info."""
    from rail_env.envs.vector import HuntingVectorEnv

    class LeanHuntingVectorEnv(HuntingVectorEnv):
        def reset(self, **kw):
            return super().reset(**kw)[0], {}

        def step(self, actions):
            return (*super().step(actions)[:4], {})

    return LeanHuntingVectorEnv(num_envs, **kwargs)


def _register_lean() -> None:
    import gymnasium as gym

    if "LeanHunting-v0" not in gym.registry:
        gym.register("LeanHunting-v0", entry_point="rail_env.envs.hunting:HuntingEnv",
                     vector_entry_point=f"{__name__}:make_lean_env", max_episode_steps=500)


if __name__ != "__main__":  # imported by an env runner (through LEAN_ID) or by benchmarks/run.py
    _register_lean()


def _load() -> str:
    return f"load avg {os.getloadavg()[0]:.1f}"


class _Reference:
    """The in-process reference: make_vec(N) (NEXT_STEP) stepped with random actions in this process."""

    def __init__(self, n: int):
        import gymnasium as gym
        import numpy as np

        self.n = n
        self.env = gym.make_vec(ENV_ID, num_envs=n, autoreset_mode="NextStep")
        assert type(self.env.unwrapped).__name__ == "HuntingVectorEnv"
        self.env.reset(seed=0)
        rng = np.random.default_rng(0)
        self._step = lambda: self.env.step(rng.uniform(-1.0, 1.0, (n, 4)))

    def time(self, threads: int, repeat: int = 5):
        """(median, min, max) time of one batch step [s] with ``threads`` numba threads."""
        import numba

        default = numba.get_num_threads()
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        try:
            return measure(self._step, repeat=repeat, warmup=2, number=max(4, 800 // self.n))
        finally:
            numba.set_num_threads(default)


def _peak_rss(runner) -> float:
    """Peak resident memory [B] of an env runner's process (run inside it)."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024.0  # KiB on Linux


def _case(n: int, runners: int, env_id: str, ref: _Reference) -> dict:
    """PPO with ``runners`` env runners × ``n`` coaches of ``env_id``: the build, then ROUNDS rounds
    of (reference at 1 thread, one sampling call, learner updates of 5 and 1 epochs on that batch,
    one PPO iteration) — alternating, so that a slow spell of the machine hits all of them alike."""
    from ray.rllib.execution.rollout_ops import synchronous_parallel_sample
    from ray.rllib.utils.metrics import NUM_ENV_STEPS_SAMPLED_LIFETIME, NUM_MODULE_STEPS_TRAINED_LIFETIME

    from rail_env.training import rllib as R

    batch = runners * n * FRAGMENT
    config = R.ppo_config(env_id=env_id, num_env_runners=runners, num_envs_per_env_runner=n,
                          train_batch_size=batch)
    t0 = time.perf_counter()
    algo = R.build_algorithm(config)
    build = time.perf_counter() - t0
    envs = algo.env_runner_group.foreach_env_runner(lambda r: type(r.env.unwrapped).__name__,
                                                    local_env_runner=False)
    assert len(envs) == runners and all(e.endswith("HuntingVectorEnv") for e in envs), envs

    def sample():
        return synchronous_parallel_sample(worker_set=algo.env_runner_group, max_env_steps=batch,
                                           sample_timeout_s=config.sample_timeout_s,
                                           _uses_new_env_runners=True, _return_metrics=True)[0]

    def update(episodes, epochs):
        algo.learner_group.update(episodes=episodes, num_epochs=epochs, minibatch_size=config.minibatch_size,
                                  shuffle_batch_per_epoch=True,
                                  timesteps={NUM_ENV_STEPS_SAMPLED_LIFETIME: 0, NUM_MODULE_STEPS_TRAINED_LIFETIME: 0})

    def timed(fn, *args):
        t0 = time.perf_counter()
        out = fn(*args)
        return out, time.perf_counter() - t0

    episodes = sample()  # untimed: the envs' first reset, the first inference and update
    update(episodes, 1)
    algo.train()
    c = {k: [] for k in ("ref_s", "sample_s", "steps", "learn5_s", "learn1_s", "iter_s")}
    for _ in range(ROUNDS):
        c["ref_s"].append(ref.time(1, repeat=3)[0])
        episodes, dt = timed(sample)
        c["sample_s"].append(dt)
        c["steps"].append(sum(e.env_steps() for e in episodes))
        c["learn5_s"].append(timed(update, episodes, 5)[1])
        c["learn1_s"].append(timed(update, episodes, 1)[1])
        c["iter_s"].append(timed(algo.train)[1])
    rss = algo.env_runner_group.foreach_env_runner(_peak_rss, local_env_runner=False)
    blob = pickle.dumps(episodes, protocol=pickle.HIGHEST_PROTOCOL)
    steps = max(1, c["steps"][-1])
    _, dt = timed(pickle.loads, blob)
    c.update(build_s=build, batch=batch, bytes_per_step=len(blob) / steps, loads_s_per_step=dt / steps,
             rss=max(rss))
    algo.stop()
    return c


def _rows(n: int, runners: int, env_id: str, c: dict, one_runner: dict) -> list[Row]:
    lean = env_id == LEAN_ID
    tag = f"{runners} env runner{'s' if runners > 1 else ''} × N={n}" + (", info dropped" if lean else "")
    rates = [k / t for k, t in zip(c["steps"], c["sample_s"])]
    ratios = sorted(k / t / (runners * n / r) for k, t, r in zip(c["steps"], c["sample_s"], c["ref_s"]))
    rate, ratio = statistics.median(rates), statistics.median(ratios)
    scaling = ""
    if runners == 1 and not lean:
        one_runner[n] = rate
    elif n in one_runner:
        scaling = f"; {rate / one_runner[n]:.2f}× the rate of 1 runner" + (" with the info" if lean else "")
    ref_rate = statistics.median(n / r for r in c["ref_s"])
    rows = [Row(f"RLlib build: PPO, {tag}", c["build_s"], c["build_s"], c["build_s"],
                note=f"env-runner actors started, their envs and RLModules built; peak RSS of a runner "
                     f"{c['rss'] / 2**30:.2f} GB"),
            Row(f"RLlib sampling: {tag}, B = {c['batch']:,} env steps per call", statistics.median(c["sample_s"]),
                min(c["sample_s"]), max(c["sample_s"]), budget=f"{runners} × in-process at 1 thread", ratio=ratio,
                note=f"{rate:,.0f} env steps/s ({rate / runners:,.0f} per runner){scaling}; in-process "
                     f"{ref_rate:,.0f}/s in the same rounds; ratio per round {ratios[0]:.2f}–{ratios[-1]:.2f} "
                     f"(median of {ROUNDS}); episodes {c['bytes_per_step']:.0f} B per env step, unpickled "
                     f"in {c['loads_s_per_step'] * 1e6:.1f} µs per env step; {_load()}")]
    if lean:
        return rows
    per = {k: statistics.median(c[k]) / c["batch"] for k in ("learn5_s", "learn1_s")}
    it = statistics.median(c["iter_s"])
    rows += [Row(f"learner update: {tag}, B = {c['batch']:,}, 5 epochs, minibatch 512, 1 torch thread",
                 statistics.median(c["learn5_s"]), min(c["learn5_s"]), max(c["learn5_s"]),
                 note=f"{per['learn5_s'] * 1e6:.0f} µs per sample; with 1 epoch {per['learn1_s'] * 1e6:.0f} µs "
                      f"per sample, so {(per['learn5_s'] - per['learn1_s']) / 4 * 1e6:.0f} µs per sample and "
                      f"epoch + {(1.25 * per['learn1_s'] - 0.25 * per['learn5_s']) * 1e6:.0f} µs per sample once"),
             Row(f"PPO iteration: {tag}, B = {c['batch']:,} (algo.train())", it, min(c["iter_s"]), max(c["iter_s"]),
                 note=f"{c['batch'] / it:,.0f} env steps/s of training (sampling, learning, weight sync in "
                      f"turn); {_load()}")]
    return rows


def child() -> list[dict]:
    """The measurements (run inside the namespace): rows as dicts, printed as JSON by ``__main__``."""
    import rail_env  # noqa: F401  (registers the ids)

    rows: list[Row] = []
    load0 = _load()
    t0 = time.perf_counter()
    import ray  # noqa: F401

    t_import = time.perf_counter() - t0
    from rail_env import _ray

    t0 = time.perf_counter()
    _ray.init(num_cpus=2)
    t_init = time.perf_counter() - t0
    start = t_import + t_init
    rows.append(Row("Ray start-up: import ray + rail_env._ray.init (local, 2 CPUs)", start, start, start,
                    note=f"import {t_import:.2f} s, init {t_init:.2f} s; {load0}"))
    one_runner, ref = {}, None
    for n, runners, env_id in CASES:
        if ref is None or ref.n != n:
            if ref is not None:
                ref.env.close()
            ref = _Reference(n)
            t1, t2 = ref.time(1), ref.time(2)
            rows.append(Row(f"in-process HuntingVectorEnv N={n}, random actions, 1 numba thread (reference)",
                            *t1, note=f"{n / t1[0]:,.0f} env steps/s; {_load()}"))
            rows.append(Row(f"in-process HuntingVectorEnv N={n}, random actions, 2 numba threads", *t2,
                            ratio=t1[0] / t2[0], note=f"{n / t2[0]:,.0f} env steps/s; ratio = vs 1 thread"))
        rows += _rows(n, runners, env_id, _case(n, runners, env_id, ref), one_runner)
        print(f"  done: {n} × {runners} {env_id}; {_load()}", file=sys.stderr, flush=True)
    ref.env.close()
    return [r.__dict__ for r in rows]


def run() -> list[Row]:
    import importlib.util

    if importlib.util.find_spec("ray") is None:
        return [Row("RLlib scaling", 0.0, 0.0, 0.0, note="not measured: Ray is not installed (the scale extra)")]
    sys.path.insert(0, str(ROOT))
    from tests.ray_isolation import available, run_python

    if not available():
        return [Row("RLlib scaling", 0.0, 0.0, 0.0,
                    note="not measured: no loopback-only network namespace (unshare -rn) for Ray")]
    # ROOT for rail_env and tests, HERE so that the env runners can import this module (LEAN_ID)
    path = os.pathsep.join(filter(None, [str(ROOT), HERE, os.environ.get("PYTHONPATH")]))
    proc = run_python([os.path.abspath(__file__), "--child"], env={"PYTHONPATH": path}, timeout=1800)
    line = next(s for s in reversed(proc.stdout.splitlines()) if s.startswith("ROWS "))
    rows = [Row(**d) for d in json.loads(line[5:])]
    for r in rows:
        print(f"  {r.case}: {r.median_s:.4g} s; {r.note}", flush=True)
    return rows


if __name__ == "__main__":
    if sys.argv[1:] == ["--child"]:
        print("ROWS " + json.dumps(child()), flush=True)
    else:
        run()
