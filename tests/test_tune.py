"""``rail-env tune`` (rail_env.training.tuning): SB3 runs as Ray Tune trials.

One real experiment of two tiny PPO trials on local Ray, a short one and a long one
(``--param total_timesteps=256,2048``): interrupted with Ctrl-C (SIGINT, which Tune answers by
saving the experiment state) once the short trial has finished and the long one has
checkpointed, then resumed — the finished trial is not run again (its files stay untouched), the
long one continues from its checkpoint instead of starting over and finishes its budget. The
table has one row per trial with finite metrics and a checkpoint (model zip + VecNormalize
statistics) that exists. The argument checks need no Ray.

Ray runs only in subprocesses inside a loopback-only network namespace (tests/ray_isolation.py).
"""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from tests.ray_isolation import needs_isolation, popen_python, run_python  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: an evaluation (report + checkpoint) every 256 steps, ~1.5 s of learning apart on this machine;
#: the long trial has 6 of them left when Ctrl-C comes, room for trials starting seconds apart
TINY = ["--num-envs", "4", "--n-steps", "16", "--batch-size", "32", "--n-epochs", "1", "--eval-freq", "256",
        "--n-eval-episodes", "2", "--checkpoint-freq", "100000", "--verbose", "0", "--env", "max_episode_steps=50"]
ENV = {"OPENBLAS_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}


def _table(exp: Path) -> list[dict]:
    with open(exp / "results.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def _reports(trial_dir: Path) -> list[dict]:
    return [json.loads(line) for line in (trial_dir / "result.json").read_text().splitlines()]


def _snapshot(trial_dir: Path) -> dict:
    """Size and modification time of every file of a trial (running it again would touch them)."""
    return {str(p.relative_to(trial_dir)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in trial_dir.glob("**/*") if p.is_file()}


def _wait(proc, condition, what: str, timeout: float = 300.0) -> None:
    t0 = time.monotonic()
    while not condition():
        if proc.poll() is not None:
            raise AssertionError(f"tune ended before {what} ({proc.returncode}): {proc.stderr.read()[-3000:]}")
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"not {what} after {timeout} s")
        time.sleep(0.1)


@needs_isolation
@pytest.mark.slow
def test_interrupted_experiment_keeps_finished_trials_and_resumes_from_checkpoints(tmp_path):
    # build (or load) the env's caches here once, so the two trials do not build them side by
    # side on a cold cache and start their clocks together
    from rail_env.training import make_vec_env

    make_vec_env(1, 0, {"max_episode_steps": 50}).close()
    out = tmp_path / "tune"
    exp = out / "budgets"
    cli = ["-m", "rail_env.cli", "tune", "--out", str(out), "--name", "budgets"]
    proc = popen_python(cli + ["--param", "total_timesteps=256,2048", *TINY], env=ENV)
    try:
        # the short trial's run is complete on disk (final model synced at its end) ...
        _wait(proc, lambda: list(exp.glob("*total_timesteps=256*/sb3/final_model_vecnormalize.npz")),
              "the short trial finished")
        # ... and the long one has a 2nd checkpoint on disk: it went on after its 1st report, which
        # gives the driver time to take that report (and its checkpoint) into the experiment
        # state. Which checkpoint the saved state holds at Ctrl-C is Tune's timing: the 1st or a
        # later one (both seen), and the restored trial continues from that one.
        _wait(proc, lambda: list(exp.glob("*total_timesteps=2048*/checkpoint_000001/state.json")),
              "the long trial checkpointed")
        proc.send_signal(signal.SIGINT)  # Ctrl-C: Tune stops the trials and saves its state
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=60)
    assert proc.returncode == 1, stdout + stderr[-3000:]  # 1: not every trial finished
    assert "--resume" in stdout
    short, long = _table(exp)
    assert (short["total_timesteps"], short["status"]) == ("256", "TERMINATED")
    assert (long["total_timesteps"], long["status"]) == ("2048", "INCOMPLETE") and long["checkpoint"]
    kept = _snapshot(Path(short["trial_dir"]))

    done = run_python(cli + ["--resume"], env=ENV, timeout=300)
    resumed = json.loads((Path(long["trial_dir"]) / "sb3" / "config.json").read_text())
    assert "/checkpoint_0000" in resumed["resume"] and resumed["total_timesteps"] <= 2048 - 256
    assert "best trial (eval_mean_reward, max)" in done.stdout
    assert _snapshot(Path(short["trial_dir"])) == kept, "the finished trial was run again"
    rows = _table(exp)
    assert [r["total_timesteps"] for r in rows] == ["256", "2048"]
    for r in rows:
        budget = int(r["total_timesteps"])
        assert r["status"] == "TERMINATED" and r["error"] == "", r
        for key in ("eval_mean_reward", "eval_std_reward", "best_mean_reward", "wall_time_s"):
            assert math.isfinite(float(r[key])), (key, r)
        assert int(r["timesteps"]) == budget and int(r["eval_timesteps"]) == budget
        ckpt = Path(r["checkpoint"])
        assert ckpt.is_file() and ckpt.with_name("model_vecnormalize.npz").is_file()
        trial = Path(r["trial_dir"])
        for name in ("final_model.zip", "final_model_vecnormalize.npz", "best_model.zip", "config.json",
                     "eval/evaluations.npz"):
            assert (trial / "sb3" / name).is_file(), (trial, name)
        steps = [x["timesteps"] for x in _reports(trial)]
        if budget == 256:
            assert steps == [256, 256]
        else:
            # the restored trial went on from the checkpoint it was given (its steps continue from
            # there) instead of starting over: the reports before the interruption, then those
            # after that checkpoint. A report logged just before Ctrl-C whose checkpoint Tune's
            # saved state had not taken in yet comes once more (Tune restores from the state).
            start = budget - resumed["total_timesteps"]  # the steps of the checkpoint it was given
            assert start >= 256 and start % 256 == 0, resumed
            after = [*range(start + 256, budget + 1, 256), budget]
            assert any(steps == [*range(256, last + 1, 256), *after]
                       for last in range(start, budget, 256)), (start, steps)
        reports = _reports(trial)
        assert reports[-1]["finished"] and not any(x["finished"] for x in reports[:-1])
        config = json.loads((trial / "sb3" / "config.json").read_text())
        assert config["num_envs"] == 4 and config["seed"] == 0
    assert not list(exp.glob("*/**/.*")), "temporary files left behind"


def test_arguments_are_checked_before_ray(tmp_path):
    """Bad names and settings fail with the parameter named, before Ray is imported; and the
    package and the command import without Ray."""
    code = f"""
import sys
from pathlib import Path
import rail_env.training, rail_env.commands.tune
from rail_env.training.tuning import tune_sb3
try:
    tune_sb3({{"learning_rat": [1e-3]}}, out=Path({str(tmp_path)!r}))
except ValueError as exc:
    print(exc)
assert "ray" not in sys.modules, "ray imported"
"""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env={**os.environ, **ENV})
    assert proc.returncode == 0, proc.stderr
    assert "parameter 'learning_rat': not a trial parameter; allowed: algo," in proc.stdout
    assert "learning_rate" in proc.stdout

    from rail_env.commands.tune import parse_param
    from rail_env.training import TrainConfig
    from rail_env.training.tuning import tune_sb3

    assert parse_param("learning_rate=1e-4,3e-4") == ("learning_rate", [1e-4, 3e-4])
    assert parse_param('net_arch=["64,64","128"]') == ("net_arch", ["64,64", "128"])
    assert parse_param("use_sde=true,false") == ("use_sde", [True, False])
    with pytest.raises(ValueError, match="NAME=V1,V2"):
        parse_param("seed")
    cases = [({"out": ["x"]}, {}, "parameter 'out': not a trial parameter"),
             ({"n_steps": [16.5]}, {}, "parameter 'n_steps': expected a whole number"),
             ({"gamma": []}, {}, "parameter 'gamma': expected a non-empty list"),
             ({"seed": [0, 1]}, {"samples": 2}, "samples: .*seed"),
             ({"eval_freq": [512]}, {"base": TrainConfig(total_timesteps=256)},
              r"eval_freq: .*\[1, total_timesteps = 256\]"),
             ({"algo": ["a2c"]}, {}, "algo: must be one of"),
             ({}, {"metric": "reward"}, "metric: must be one of"),
             ({}, {"cpus_per_trial": 0}, "cpus_per_trial: must lie in")]
    for space, kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            tune_sb3(space, out=tmp_path, **kwargs)
    assert not (tmp_path / "tune").exists()
