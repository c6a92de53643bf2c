"""Environment throughput: RailEnv/Hunting-v0 env steps per second (docs/architecture.md §4).

Cases: the single env; the native vector env (``gym.make_vec``) at N = 1, 16, 64, 256; and
Gymnasium's ``SyncVectorEnv`` over N single envs at the same N (the reference). Budgets: at N = 64
≥ 10 000 env steps/s on 2 cores and ≥ 8× the SyncVectorEnv; at N = 256 ≤ 2 GB resident memory
(measured as the peak RSS of a fresh process that builds the env and steps it).

Run: ``python benchmarks/run.py envs`` (or ``python benchmarks/bench_envs.py`` for the table only).
Each timed call is one env step of the whole batch with zero actions (the passive coach);
episodes autoreset as in training. ``rows[i].note`` gives env steps/s = N / (median time).

The row "physics only" times the vector env's batch integration alone (``rail_env.mbs.dynamics
.step`` of its plant: the coaches' 10 ms on 2 threads, no observation, reward or info). Its ratio
to the SyncVectorEnv is the ceiling of the vector/Sync ratio: what a vector env with no Python
work per step at all would reach. A SyncVectorEnv member pays the physics on one core plus the
Python of one env step, the vector env about half the physics per member, so the ceiling is
≈ 2 (1 + Python / physics): it rises only when the physics gets faster.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import textwrap

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Row, measure  # noqa: E402

ENV_ID = "RailEnv/Hunting-v0"
SIZES = (1, 16, 64, 256)
SYNC_SIZES = (1, 16)  # N = 64 is measured in alternating rounds (`_paired`); 256 adds only minutes
PAIRED_SIZE = 64  #: the budget's N
ROUNDS = 7  #: alternating rounds of the paired measurement
STEPS_S_BUDGET = 10_000
RATIO_BUDGET = 8.0
RSS_BUDGET = 2.0 * 2**30  # [B]


def _env_kwargs() -> dict:
    """The default task; the analytic coned-tread table of rail_env.mbs while the S1002/UIC60 fast
    table (rail_env.mbs.forces.wheel_rail_table) is not built yet — the row notes say which."""
    import importlib.util

    if importlib.util.find_spec("rail_env.mbs.forces.wheel_rail_table") is None:
        return {"model_options": {"geometry": "synthetic"}}
    return {}


def _stepper(env, n):
    import gymnasium as gym

    env.reset(seed=0)
    zeros = np.zeros((n, 4)) if isinstance(env, gym.vector.VectorEnv) else np.zeros(4)
    single = not isinstance(env, gym.vector.VectorEnv)

    def step():
        *_, term, trunc, _ = env.step(zeros)
        if single and (term or trunc):
            env.reset()

    return step


def _repeat(n):
    return dict(repeat=7, warmup=3, number=max(2, 400 // n))


def _rss_child(n: int, kw: dict) -> float:
    """Peak resident memory [B] of a fresh process that builds make_vec(N) and steps it."""
    code = textwrap.dedent(f"""
        import resource, numpy as np, gymnasium as gym, rail_env
        env = gym.make_vec({ENV_ID!r}, num_envs={n}, **{kw!r})
        env.reset(seed=0)
        for _ in range(50):
            env.step(np.zeros(({n}, 4)))
        print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1]) * 1024.0  # ru_maxrss is in KiB on Linux


def _sync_env(n: int, kw: dict):
    """The reference: Gymnasium's SyncVectorEnv over n single envs, autoreset as the vector env's."""
    import gymnasium as gym

    return gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}, **kw)


def _vector_env(n: int, kw: dict):
    """The native vector env (what ``gym.make_vec`` must return)."""
    import gymnasium as gym

    env = gym.make_vec(ENV_ID, num_envs=n, **kw)
    assert type(env.unwrapped).__name__ == "HuntingVectorEnv"
    return env


def _physics_step(env):
    """One batch integration of the vector env's plant alone (module docstring: the ceiling)."""
    from rail_env.mbs import dynamics

    plant = env.unwrapped.batch.plant
    command = np.zeros_like(plant._command)
    return lambda: dynamics.step(plant.model, plant.state, command, plant.n_sub, plant.out)


def _paired(n: int, kw: dict, tag: str) -> list[Row]:
    """SyncVectorEnv, vector env and physics only at N = n, measured in alternating rounds.

    The host's speed drifts by 10–60 % over tens of seconds; timing the reference and the vector
    env one after the other in ROUNDS short rounds, and taking the median of the per-round
    ratios, compares them under the same conditions."""
    sync, vec = _sync_env(n, kw), _vector_env(n, kw)
    steps = {"sync": _stepper(sync, n), "vector": _stepper(vec, n), "physics": _physics_step(vec)}
    times = {k: [] for k in steps}
    for _ in range(ROUNDS):
        for k, f in steps.items():
            times[k].append(measure(f, repeat=5, warmup=1, number=max(2, 400 // n)))
    sync.close()
    vec.close()

    def row(case, k, **extra):
        med = statistics.median(t[0] for t in times[k])
        return Row(case, med, min(t[1] for t in times[k]), max(t[2] for t in times[k]), **extra)

    ratios = sorted(s[0] / v[0] for s, v in zip(times["sync"], times["vector"]))
    ceilings = sorted(s[0] / p[0] for s, p in zip(times["sync"], times["physics"]))
    ratio, ceiling = statistics.median(ratios), statistics.median(ceilings)
    rate = n / statistics.median(t[0] for t in times["vector"])
    verdict = "meets" if rate >= STEPS_S_BUDGET and ratio >= RATIO_BUDGET else "MISSES"
    ref = row(f"SyncVectorEnv N={n} (reference){tag}", "sync")
    ref.note = f"{n / ref.median_s:,.0f} env steps/s"
    return [ref,
            row(f"HuntingVectorEnv N={n}{tag}", "vector",
                budget=f">= {STEPS_S_BUDGET:,} steps/s, >= {RATIO_BUDGET:g}x sync", ratio=ratio,
                note=f"{rate:,.0f} env steps/s — {verdict} the budget; ratio per round "
                     f"{ratios[0]:.2f}–{ratios[-1]:.2f} (median of {ROUNDS})"),
            row(f"HuntingVectorEnv N={n}, physics only (dynamics.step){tag}", "physics",
                budget="ceiling of the vector/Sync ratio", ratio=ceiling,
                note=f"ceiling per round {ceilings[0]:.2f}–{ceilings[-1]:.2f}: the ratio of a vector env "
                     f"with no Python work per step")]


def _show(row: Row) -> Row:
    ratio = f"; ratio {row.ratio:.2f}" if row.ratio is not None else ""
    print(f"  {row.case}: {row.median_s * 1e3:.2f} ms per step{ratio}; {row.note}", flush=True)
    return row


def run() -> list[Row]:
    import gymnasium as gym

    import rail_env  # noqa: F401  (registers the ids)

    kw = _env_kwargs()
    tag = " [synthetic contact table]" if kw else ""
    rows: list[Row] = []
    single = gym.make(ENV_ID, **kw)
    med, lo, hi = measure(_stepper(single, 1), **_repeat(1))
    rows.append(_show(Row("single env (gym.make)" + tag, med, lo, hi,
                    note=f"{1 / med:,.0f} env steps/s = {0.01 / med:.2f}x real time")))
    single.close()

    sync_rate = {}
    for n in SYNC_SIZES:
        env = _sync_env(n, kw)
        med, lo, hi = measure(_stepper(env, n), **_repeat(n))
        sync_rate[n] = n / med
        rows.append(_show(Row(f"SyncVectorEnv N={n} (reference){tag}", med, lo, hi,
                              note=f"{n / med:,.0f} env steps/s")))
        env.close()

    for n in SIZES:
        if n == PAIRED_SIZE:
            rows += [_show(r) for r in _paired(n, kw, tag)]
            continue
        env = _vector_env(n, kw)
        med, lo, hi = measure(_stepper(env, n), **_repeat(n))
        rate = n / med
        ratio = rate / sync_rate[n] if n in sync_rate else None
        budget = ""
        note = f"{rate:,.0f} env steps/s"
        if n == 256:
            budget = "<= 2 GB RSS"
            try:
                rss = _rss_child(n, kw)
                note += f"; peak RSS {rss / 2**30:.2f} GB" + (" (meets)" if rss <= RSS_BUDGET else " (MISSES)")
            except subprocess.CalledProcessError as exc:
                note += f"; RSS not measured (child failed: {exc.stderr.strip().splitlines()[-1]})"
        rows.append(_show(Row(f"HuntingVectorEnv N={n}{tag}", med, lo, hi, budget=budget, ratio=ratio,
                              note=note)))
        env.close()
    return rows


if __name__ == "__main__":
    run()
