"""Soak test of the vector env: many member-steps of random use, counting what must never happen.

Usage: ``python benchmarks/soak.py [--member-steps 1000000] [--detailed-member-steps 4000]
[--out benchmarks/soak.md]``.

The fast contact model runs ``--member-steps`` member-steps (N = 64), split over the three action
modes; the detailed contact model, about 50× dearer per step, ``--detailed-member-steps`` (N = 4).
Every run draws actions uniformly in ±1.5 (beyond the action space, to exercise the clipping) with
bursts of bang-bang commands, randomises μ and speed per episode, and every ``reset_every`` steps
restarts a random tenth of the members with random μ and speed (``reset_mask``). It counts
non-finite observations and rewards, exceptions, episode ends (terminated, truncated, derailed,
diverged), and the resident memory after warm-up and at the end. ``tests/envs/test_soak.py`` runs
a short version in the test suite.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


def rss_mb() -> float:
    """Resident memory of this process now [MB] (Linux /proc; else the peak from getrusage)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@dataclass
class SoakReport:
    contact: str
    action_mode: str
    num_envs: int
    member_steps: int = 0
    nonfinite_obs: int = 0  #: member-steps with any non-finite observation entry
    nonfinite_reward: int = 0
    exceptions: list = field(default_factory=list)  #: "Type: message" of each step that raised
    terminated: int = 0
    truncated: int = 0
    derailed: int = 0
    diverged: int = 0
    subset_resets: int = 0
    rss_start_mb: float = 0.0  #: after the warm-up tenth of the run
    rss_end_mb: float = 0.0
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.nonfinite_obs == 0 and self.nonfinite_reward == 0 and not self.exceptions


def soak(member_steps: int, *, num_envs: int = 64, contact: str = "fast", action_mode: str = "yaw_damper",
         seed: int = 0, reset_every: int = 50, max_episode_steps: int = 300) -> SoakReport:
    """Run ``member_steps`` member-steps (rounded up to whole vector steps) of random use."""
    import gymnasium as gym

    import rail_env  # noqa: F401  (registers the ids)

    rng = np.random.default_rng(seed)
    env = gym.make_vec("RailEnv/Hunting-v0", num_envs=num_envs, contact=contact, action_mode=action_mode,
                       mu_range=(0.15, 0.5), speed_range_kmh=(150.0, 410.0), max_episode_steps=max_episode_steps)
    rep = SoakReport(contact, action_mode, num_envs)
    steps = -(-member_steps // num_envs)
    t0 = time.perf_counter()
    env.reset(seed=seed)
    for k in range(steps):
        a = rng.uniform(-1.5, 1.5, (num_envs, 4))
        if rng.random() < 0.05:  # a burst of bang-bang commands on some members
            bang = rng.random(num_envs) < 0.3
            a[bang] = np.sign(a[bang])
        try:
            obs, reward, term, trunc, info = env.step(a)
        except Exception as exc:  # counted, then the soak goes on from a fresh reset
            rep.exceptions.append(f"{type(exc).__name__}: {exc}")
            traceback.print_exc(file=sys.stderr)
            env.reset()
            continue
        rep.member_steps += num_envs
        rep.nonfinite_obs += int((~np.isfinite(obs)).any(axis=1).sum())
        rep.nonfinite_reward += int((~np.isfinite(reward)).sum())
        rep.terminated += int(term.sum())
        rep.truncated += int(trunc.sum())
        rep.derailed += int(info["derailed"].sum())
        rep.diverged += int(info["diverged"].sum())
        if reset_every and k % reset_every == reset_every - 1:
            mask = rng.random(num_envs) < 0.1
            if mask.any():
                env.reset(options={"reset_mask": mask, "mu": rng.uniform(0.1, 0.6, num_envs),
                                   "speed_kmh": rng.uniform(100.0, 410.0, num_envs)})
                rep.subset_resets += 1
        if k == steps // 10:
            rep.rss_start_mb = rss_mb()
    rep.rss_end_mb = rss_mb()
    rep.seconds = time.perf_counter() - t0
    env.close()
    return rep


def report_table(reports: list[SoakReport]) -> str:
    head = ("| contact | action mode | N | member-steps | non-finite obs / reward | exceptions | terminated | "
            "truncated | derailed | diverged | subset resets | RSS after warm-up → end [MB] | wall [s] |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in reports:
        lines.append(f"| {r.contact} | {r.action_mode} | {r.num_envs} | {r.member_steps:,} | "
                     f"{r.nonfinite_obs} / {r.nonfinite_reward} | {len(r.exceptions)} | {r.terminated} | "
                     f"{r.truncated} | {r.derailed} | {r.diverged} | {r.subset_resets} | "
                     f"{r.rss_start_mb:.0f} → {r.rss_end_mb:.0f} | {r.seconds:.0f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--member-steps", type=int, default=1_000_000, help="fast-contact member-steps (default 10^6)")
    p.add_argument("--detailed-member-steps", type=int, default=4_000,
                   help="detailed-contact member-steps (default 4000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the actions, resets and draws")
    p.add_argument("--out", type=Path, default=Path(__file__).with_name("soak.md"), help="report file (Markdown)")
    args = p.parse_args(argv)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    reports = []
    modes = ("yaw_damper", "semi_active", "suspension")
    for i, mode in enumerate(modes):
        reports.append(soak(args.member_steps // len(modes), contact="fast", action_mode=mode, seed=args.seed + i))
        print(report_table(reports[-1:]), flush=True)
    if args.detailed_member_steps > 0:
        reports.append(soak(args.detailed_member_steps, num_envs=4, contact="detailed", seed=args.seed + 7,
                            reset_every=10, max_episode_steps=100))
    text = (f"# Soak of the vector env\n\n`python benchmarks/soak.py --member-steps {args.member_steps} "
            f"--detailed-member-steps {args.detailed_member_steps} --seed {args.seed}`, load {load:.1f} at the start, "
            f"{time.strftime('%Y-%m-%d')}.\n\n{report_table(reports)}\n\n"
            f"Exceptions: {sum(len(r.exceptions) for r in reports)}"
            + "".join(f"\n- {r.contact}/{r.action_mode}: {e}" for r in reports for e in r.exceptions[:5]) + "\n")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=args.out.parent, prefix=f".{args.out.name}.")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, args.out)
    print(text)
    return 0 if all(r.ok for r in reports) else 1


if __name__ == "__main__":
    sys.exit(main())
