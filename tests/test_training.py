"""Training machinery (rail_env.training, rail-env train/evaluate): a tiny PPO run on the real
plant end to end — train, checkpoint, save, resume, reload, evaluate against the baselines.

References: stable-baselines3 2.x file layout (model zip + VecNormalize pickle, EvalCallback's
evaluations.npz, the logger's progress.csv); the flange-contact threshold against the S1002/UIC60
contact-point table of rail_env.contact; the baselines against the HuntingEnv docstring (the
passive coach hunts with flange contact at 410 km/h, the yaw-damped one settles below 1 mm).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from rail_env.cli import main  # noqa: E402
from rail_env import training as T  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def test_flange_threshold_is_the_contact_jump_of_the_table():
    """FLANGE_LATERAL is where the deepest contact point of the default S1002/UIC60 1:40 table
    jumps from the tread (< 0.2 rad) to the flange root (> 0.25 rad); the constant is rounded to
    0.1 mm, so the tolerance is 0.1 mm."""
    from rail_env.contact import table as tab
    from rail_env.mbs.model import build_model

    a = build_model().arrays
    u = a.wr_u0 + a.wr_du * np.arange(a.wr_table.shape[0])
    gap = np.where(a.wr_table[:, :, tab.F_VALID] > 0, a.wr_table[:, :, tab.F_GAP], np.inf)
    angle = a.wr_table[np.arange(len(u)), gap.argmin(axis=1), tab.F_ANGLE]
    jump = u[(u > 0) & (angle > 0.25)][0]
    assert jump == pytest.approx(T.FLANGE_LATERAL, abs=0.1e-3)


def test_config_overrides_and_env_kwargs():
    c = T.parse_config(["--total-timesteps", "123", "--num-envs", "3", "--seed", "7", "--out", "x",
                        "--env", "speed_kmh=380", "--env", 'model_options={"yaw_dampers": true}',
                        "--env", "contact=fast", "--no-progress-bar"], algo="sac")
    assert (c.algo, c.total_timesteps, c.num_envs, c.seed, str(c.out)) == ("sac", 123, 3, 7, "x")
    assert c.env_kwargs == {"speed_kmh": 380, "model_options": {"yaw_dampers": True}, "contact": "fast"}
    assert c.progress_bar is False and c.per_env(20_000) == 6666
    with pytest.raises(ValueError, match="KEY=VALUE"):
        T.parse_env_kwargs(["speed_kmh"])


def test_tiny_training_end_to_end(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["train", "--algo", "ppo", "--total-timesteps", "1024", "--num-envs", "4", "--n-steps",
            "64", "--batch-size", "128", "--n-epochs", "1", "--eval-freq", "512",
            "--n-eval-episodes", "2", "--checkpoint-freq", "512", "--no-progress-bar",
            "--verbose", "0", "--out", str(out), "--env", "max_episode_steps=100"]
    assert main(args) == 0
    for name in ("final_model.zip", "final_model_vecnormalize.npz", "best_model.zip",
                 "best_model_vecnormalize.npz", "progress.csv", "config.json",
                 "eval/evaluations.npz", "checkpoints/ppo_512_steps.zip",
                 "checkpoints/ppo_512_steps_vecnormalize.npz"):
        assert (out / name).exists(), name
    assert not list(out.glob(".*")), "temporary files left behind"
    ev = np.load(out / "eval" / "evaluations.npz")
    assert ev["timesteps"].tolist() == [512, 1024] and ev["results"].shape == (2, 2)
    # the same held-out seed at every evaluation: same initial kicks, so returns are comparable
    assert np.all(ev["ep_lengths"] == 100)

    # resume from the checkpoint: the step counter continues (SB3: reset_num_timesteps=False)
    res = tmp_path / "resumed"
    assert main(args[:-4] + ["--out", str(res), "--env", "max_episode_steps=100", "--resume",
                             str(out / "checkpoints" / "ppo_512_steps.zip"),
                             "--total-timesteps", "256"]) == 0
    assert json.loads((res / "config.json").read_text())["resume"].endswith("ppo_512_steps.zip")
    steps = [int(float(line.split(",")[header_index(res)]))
             for line in (res / "progress.csv").read_text().splitlines()[1:]]
    assert steps[-1] == 512 + 256

    # reload and evaluate: policy and baselines on the same held-out episodes
    capsys.readouterr()
    assert main(["evaluate", str(out), "--episodes", "2", "--steps", "60",
                 "--out", str(tmp_path / "eval")]) == 0
    table = capsys.readouterr().out
    for name in ("PPO policy", "zero action", "passive yaw dampers", "yaw PD"):
        assert name in table
    assert (tmp_path / "eval" / "evaluation.md").exists()
    assert (tmp_path / "eval" / "comparison.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "eval" / "learning_curve.png").read_bytes()[:4] == b"\x89PNG"


def header_index(run_dir) -> int:
    return (run_dir / "progress.csv").read_text().splitlines()[0].split(",").index("time/total_timesteps")


def test_baselines_on_held_out_seeds():
    """HuntingEnv docstring: at 410 km/h the passive coach (zero action) runs into flange contact
    within about a second, the coach with passive yaw dampers settles below 1 mm; the classical
    yaw PD keeps it off the flanges too. 2 episodes of 1.5 s."""
    rows = T.evaluate([T.ZeroAction(), T.passive_yaw_dampers(), T.YawPD()], n_episodes=2, steps=150)
    zero, damped, pd = rows
    assert zero["flange_share"] > 0.3 and zero["mean_power"] > 30e3
    for r in (damped, pd):
        assert r["flange_share"] == 0.0 and r["rms_lateral"] < 1.5e-3
        assert r["mean_power"] < 0.3 * zero["mean_power"] and r["derailments"] == 0


def test_guard_restarts_the_batch_after_a_step_error(monkeypatch):
    """A numerical error inside a step ends every member's episode as a truncation (SB3's
    TimeLimit.truncated convention) and restarts the batch, instead of ending the run."""
    venv = T.make_vec_env(2, 0, {"max_episode_steps": 50})
    first = venv.reset()
    guard = venv.venv
    calls = {"n": 0}
    inner = guard.venv.step_wait

    def flaky():
        calls["n"] += 1
        if calls["n"] == 2:
            raise ZeroDivisionError("division by zero")
        return inner()

    monkeypatch.setattr(guard.venv, "step_wait", flaky)
    venv.step(np.zeros((2, 4)))
    obs, rew, dones, infos = venv.step(np.zeros((2, 4)))
    assert dones.tolist() == [True, True] and rew.tolist() == [0.0, 0.0]
    assert all(i["TimeLimit.truncated"] for i in infos)
    assert infos[0]["episode"]["l"] == 2  # VecMonitor closed the episodes
    assert obs.shape == first.shape and guard.errors >= 1


def test_normalization_statistics_round_trip_without_pickle(tmp_path):
    """Issue #21: the VecNormalize statistics are arrays in an .npz (no pickle): saved from a
    VecNormalize, they normalise exactly as it does and restore into a new one; a legacy pickle
    beside a model is refused, not loaded."""
    import pickle

    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from rail_env.training import normalization as N
    from rail_env.training.controllers import SB3Policy

    import gymnasium as gym

    venv = VecNormalize(DummyVecEnv([lambda: gym.make("CartPole-v1")]), gamma=0.97)
    venv.obs_rms.mean = np.array([0.1, -0.2, 0.3, 0.0])
    venv.obs_rms.var = np.array([1.5, 0.2, 4.0, 0.01])
    venv.obs_rms.count = 123.0
    path = N.save(venv, tmp_path / "m_vecnormalize.npz")
    stats = N.load(path)
    obs = np.random.default_rng(1).normal(size=(7, 4)) * 5
    np.testing.assert_array_equal(N.normalize_obs(stats, obs), venv.normalize_obs(obs))
    again = N.restore(stats, DummyVecEnv([lambda: gym.make("CartPole-v1")]))
    np.testing.assert_array_equal(again.normalize_obs(obs), venv.normalize_obs(obs))
    assert again.gamma == 0.97 and again.obs_rms.count == 123.0
    with pytest.raises(ValueError, match="trust=True"):
        N.convert_pickle(tmp_path / "x.pkl")
    # a model whose statistics are only a pickle: refused with the way out
    from rail_env.training.files import norm_path_of

    model = ROOT / "training" / "results" / "ppo_hunting.zip"
    local = tmp_path / "ppo_hunting.zip"
    local.write_bytes(model.read_bytes())
    with open(str(norm_path_of(local)).replace(".npz", ".pkl"), "wb") as fh:
        pickle.dump({"not": "loaded"}, fh)
    with pytest.raises(ValueError, match="pickle are not loaded"):
        SB3Policy(local)


class _Marker:
    """Unpickling this writes a file: the stand-in for code hidden in a crafted model zip."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (Path.write_text, (Path(self.path), "code ran"))


def test_models_load_without_unpickling_and_a_crafted_zip_needs_trust(tmp_path):
    """Issue #21: an SB3 zip keeps entries as pickles. The committed policies load with those
    entries rebuilt from their JSON description (same actions as SB3's own, unpickling load); a
    zip with a pickled entry rail_env cannot rebuild is refused unless trusted, and nothing in it
    runs."""
    import base64
    import json
    import zipfile

    import cloudpickle

    from rail_env.training.models import UntrustedModelError, load_model

    for rel in ("ppo_hunting.zip", "sensors/ppo_hunting.zip"):
        path = ROOT / "training" / "results" / rel
        safe, trusted = load_model(path), load_model(path, trust=True)
        obs = np.random.default_rng(3).normal(size=(16,) + safe.observation_space.shape).astype(np.float32)
        np.testing.assert_array_equal(safe.predict(obs, deterministic=True)[0],
                                      trusted.predict(obs, deterministic=True)[0])
        assert safe.observation_space == trusted.observation_space and safe.lr_schedule(1.0) == 3e-4
    crafted, marker = tmp_path / "crafted.zip", tmp_path / "ran.txt"
    with zipfile.ZipFile(ROOT / "training" / "results" / "ppo_hunting.zip") as src, \
            zipfile.ZipFile(crafted, "w") as dst:
        for item in src.infolist():
            body = src.read(item)
            if item.filename == "data":
                data = json.loads(body)
                data["policy_kwargs"] = {":type:": "<class 'dict'>", ":serialized:": base64.b64encode(
                    cloudpickle.dumps(_Marker(marker))).decode()}
                body = json.dumps(data).encode()
            dst.writestr(item, body)
    with pytest.raises(UntrustedModelError, match="policy_kwargs.*--trust"):
        load_model(crafted)
    assert not marker.exists()
    assert main(["evaluate", str(crafted), "--episodes", "1", "--steps", "1", "--no-baselines"]) == 2
    assert not marker.exists()


def test_every_train_flag_has_help_text():
    """Issue #21: each TrainConfig flag carries the field's comment as its help."""
    import argparse
    import dataclasses

    from rail_env.training.config import TrainConfig, add_arguments, field_help

    helps = field_help()
    missing = [f.name for f in dataclasses.fields(TrainConfig) if f.name not in {"algo", "env_kwargs"}
               and not helps.get(f.name)]
    assert not missing, f"TrainConfig fields without a #: comment: {missing}"
    p = argparse.ArgumentParser()
    add_arguments(p)
    assert all(a.help for a in p._actions if a.dest != "help")
    assert "Adam step size" in p.format_help() and "(default 0.0003)" in p.format_help()
