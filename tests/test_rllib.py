"""RLlib on the new API stack (rail_env.training.rllib, training/rllib_ppo.py): one tiny PPO
iteration on local Ray with one env runner holding the native HuntingVectorEnv, the checkpoint
restored into a fresh algorithm.

Ray runs only in a subprocess inside a loopback-only network namespace (tests/ray_isolation.py);
this process checks the arguments (no Ray needed) and reads the child's JSON report.
References: RLlib 2.60's result layout (``env_runners/episode_return_mean``,
``num_env_steps_sampled_lifetime``, ``learners/default_policy/total_loss``) and gymnasium 1.4's
NEXT_STEP autoreset, which RLlib's SingleAgentEnvRunner assumes.
"""

from __future__ import annotations

import json
import math
import os
import textwrap
from pathlib import Path

import pytest

from tests.ray_isolation import needs_isolation, run_python

ROOT = Path(__file__).resolve().parents[1]
MAX_STEPS = 25  #: episode time limit of the tiny run, so that episodes finish within one iteration

CHILD = textwrap.dedent("""
    import json, sys, time
    import numpy as np
    sys.path.insert(0, sys.argv[1] + "/training")
    import rllib_ppo
    from ray.rllib.algorithms.algorithm import Algorithm
    from rail_env.training import rllib as R

    out = sys.argv[2]
    args = rllib_ppo.parser().parse_args([
        "--env-runners", "1", "--envs-per-runner", "4", "--train-batch-size", "256",
        "--minibatch-size", "128", "--num-epochs", "1", "--seed", "3", "--out", out,
        "--env", "max_episode_steps=%d"])
    algo = R.build_algorithm(rllib_ppo.config_from_args(args), num_cpus=2)

    def chain(runner):  # the env runner's wrappers down to the env, outermost first
        env, names = runner.env, []
        while True:
            names.append(type(env).__name__)
            if not hasattr(env, "env"):
                break
            env = env.env
        raw = runner.env.unwrapped
        return {"chain": names, "unwrapped": type(raw).__name__, "module": type(raw).__module__,
                "num_envs": raw.num_envs, "autoreset": raw.autoreset_mode.value,
                "max_episode_steps": raw.max_episode_steps}

    def weights(a):
        state = a.get_module(R.MODULE_ID).get_state()
        return {k: np.asarray(v).tolist() for k, v in state.items()}

    envs = algo.env_runner_group.foreach_env_runner(chain, local_env_runner=False)
    result = R.run_iterations(algo, iterations=1, out=out, verbose=True)
    trained = weights(algo)
    algo.stop()
    restored = Algorithm.from_checkpoint(out + "/checkpoint")
    back = weights(restored)
    # RLlib pushes the restored weights to the env runners without waiting (sync_weights'
    # timeout 0), and on a loaded machine a runner restarted by its health check misses them:
    # push them once more, waiting, then poll until they are there, up to 30 s
    restored.env_runner_group.sync_weights(from_worker_or_learner_group=restored.learner_group,
                                           inference_only=True, timeout_seconds=60.0)
    deadline, runner_same = time.monotonic() + 30.0, False
    while not runner_same and time.monotonic() < deadline:
        runner_w = restored.env_runner_group.foreach_env_runner(
            lambda r: {k: np.asarray(v).tolist() for k, v in r.module.get_state().items()}, local_env_runner=False)[0]
        runner_same = all(runner_w[k] == back[k] for k in runner_w) and len(runner_w) > 0
        if not runner_same:
            time.sleep(0.5)
    report = {"envs": envs, "summary": R.result_summary(result), "iteration": restored.iteration,
              "same_weights": trained == back, "n_weights": len(trained), "runner_same": runner_same}
    restored.stop()
    print("REPORT " + json.dumps(report))
""" % MAX_STEPS)


def test_arguments_are_checked_before_ray_is_imported():
    from rail_env.training import rllib as R

    with pytest.raises(ValueError, match="autoreset_mode.*NextStep"):
        R.env_config_with_next_step({"autoreset_mode": "SameStep"})
    assert R.env_config_with_next_step({"speed_kmh": 380}) == {"speed_kmh": 380, "autoreset_mode": "NextStep",
                                                                "info": "minimal"}
    assert R.env_config_with_next_step({"info": "full"})["info"] == "full"  # the user's choice stands
    with pytest.raises(ValueError, match="num_envs_per_env_runner"):
        R.env_config_with_next_step({"num_envs": 4})
    with pytest.raises(ValueError, match=r"minibatch_size: must lie in \[1, train_batch_size = 256\]"):
        R.ppo_config(train_batch_size=256, minibatch_size=512)
    with pytest.raises(ValueError, match="num_env_runners"):
        R.ppo_config(num_env_runners=-1)
    with pytest.raises(ValueError, match=r"unknown argument\(s\) \['colour'\]"):
        R.check_env(R.ENV_ID, {"colour": "red"})  # in the driver, not as RLlib's IndexError
    with pytest.raises(ValueError, match="speed_kmh"):
        R.check_env(R.ENV_ID, {"speed_kmh": 900})
    with pytest.raises(ValueError, match="max_episode_steps"):
        R.check_env(R.ENV_ID, {"max_episode_steps": 0})
    with pytest.raises(ValueError, match="env_id"):
        R.check_env("rail_env:RailEnv/Nothing-v0", {})
    R.check_env(R.ENV_ID, {"speed_kmh": 380, "max_episode_steps": 30, "autoreset_mode": "NextStep"})
    with pytest.raises(ValueError, match="iterations"):
        R.train(None, iterations=0, out=Path("unused"))



class _FakeAlgo:
    """Stands in for an RLlib Algorithm: ``save_to_path`` writes a file, or fails halfway."""

    def __init__(self, text, fail=False):
        self.text, self.fail = text, fail

    def save_to_path(self, path):
        Path(path, "state.txt").write_text(self.text)
        if self.fail:
            raise OSError("disk full")
        return path


def test_checkpoint_is_replaced_whole_or_not_at_all(tmp_path):
    from rail_env.training import rllib as R

    out = tmp_path / "run"
    assert R.save_checkpoint(_FakeAlgo("one"), out) == out / "checkpoint"
    R.save_checkpoint(_FakeAlgo("two"), out)
    assert (out / "checkpoint" / "state.txt").read_text() == "two"
    with pytest.raises(OSError, match="disk full"):
        R.save_checkpoint(_FakeAlgo("three", fail=True), out)
    assert (out / "checkpoint" / "state.txt").read_text() == "two"  # the old one, untouched
    assert sorted(p.name for p in out.iterdir()) == ["checkpoint"]  # no temporary or previous left
    (out / "checkpoint").rename(out / "checkpoint.previous")  # as if killed between the renames
    R.save_checkpoint(_FakeAlgo("four"), out)
    assert (out / "checkpoint" / "state.txt").read_text() == "four"
    assert sorted(p.name for p in out.iterdir()) == ["checkpoint"]


@needs_isolation
@pytest.mark.slow
def test_one_ppo_iteration_on_local_ray_with_the_native_vector_env(tmp_path):
    pytest.importorskip("ray")
    out = tmp_path / "run"
    env = {"PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    proc = run_python(["-c", CHILD, str(ROOT), str(out)], env=env, timeout=300)
    report = json.loads(next(line for line in proc.stdout.splitlines() if line.startswith("REPORT "))[7:])

    # the env runner holds rail_env's own vector env: RLlib's DictInfoToList on top, nothing between
    (e,) = report["envs"]
    assert e["unwrapped"] == "HuntingVectorEnv" and e["module"] == "rail_env.envs.vector"
    assert e["chain"] == ["DictInfoToList", "HuntingVectorEnv"], e["chain"]
    assert "SyncVectorEnv" not in e["chain"]
    assert (e["num_envs"], e["autoreset"], e["max_episode_steps"]) == (4, "NextStep", MAX_STEPS)

    s = report["summary"]
    assert s["iteration"] == 1 and s["env_steps"] >= 256 and s["iteration_env_steps"] >= 256
    assert s["num_episodes"] >= 4  # 4 coaches × 64 steps with a 25-step limit
    # NEXT_STEP: every RLlib episode is one coach's episode, ended by the limit or a derailment
    assert 1 <= s["episode_len_mean"] <= MAX_STEPS
    for key in ("episode_return_mean", "total_loss", "policy_loss", "vf_loss", "steps_per_s", "sample_s",
                "learn_s"):
        assert math.isfinite(s[key]), (key, s[key])
    assert s["episode_return_mean"] < 0  # the reward is a cost (frictional power, effort)
    assert "iteration 1:" in proc.stdout and "env steps/s" in proc.stdout

    # the checkpoint restores into a fresh algorithm: trained weights, iteration count, env runners synced
    assert (out / "checkpoint").is_dir() and not (out / "checkpoint.previous").exists()
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no stray temporary directory
    assert report["iteration"] == 1 and report["n_weights"] > 0
    assert report["same_weights"] and report["runner_same"]
