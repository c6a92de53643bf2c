"""HuntingVectorEnv over the plant test double: make_vec returns it, SAME_STEP autoreset as
gymnasium 1.4 defines it (SyncVectorEnv's final_obs/final_info layout), truncation, a diverging
member reset while the others go on."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from rail_env.envs.vector import HuntingVectorEnv


def test_make_vec_is_native(double_plant):
    env = gym.make_vec("RailEnv/Hunting-v0", num_envs=3)
    assert isinstance(env.unwrapped, HuntingVectorEnv)
    assert env.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert env.unwrapped.max_episode_steps == 500  # from the registered spec
    assert len(double_plant) == 1 and double_plant[0].num_envs == 3  # one batch, not 3 envs
    obs, info = env.reset(seed=0)
    assert obs.shape == (3, 19) and env.observation_space.contains(obs)
    assert info["frictional_power"].shape == (3, 4, 2) and info["_frictional_power"].all()


def test_make_vec_kwargs(double_plant):
    env = gym.make_vec("RailEnv/Hunting-v0", num_envs=2, action_mode="semi_active", max_episode_steps=7)
    assert env.unwrapped.config.action_mode == "semi_active" and env.unwrapped.max_episode_steps == 7
    with pytest.raises(ValueError, match="allowed are"):
        gym.make_vec("RailEnv/Hunting-v0", num_envs=2, colour="red")


def test_truncation_and_same_step_autoreset(double_plant):
    env = HuntingVectorEnv(4, max_episode_steps=5)
    obs, _ = env.reset(seed=1)
    plant = double_plant[0]
    for k in range(5):
        pre_reset = plant.y.copy()
        obs, r, term, trunc, info = env.step(np.zeros((4, 4)))
    assert trunc.all() and not term.any()
    assert info["_final_obs"].all() and info["final_obs"].shape == (4,)
    # final_obs is the observation of the last state, obs already the new episode's first one
    assert info["final_info"]["sim_time"] == pytest.approx(np.full(4, 0.05))
    assert info["sim_time"] == pytest.approx(np.zeros(4))
    assert not np.array_equal(np.stack(info["final_obs"]), obs)
    # after the autoreset the counters restart: 4 more steps do not truncate
    for k in range(4):
        *_, trunc, info = env.step(np.zeros((4, 4)))
        assert not trunc.any() and "final_obs" not in info


def test_next_step_autoreset_is_same_step_one_step_later(double_plant):
    """NEXT_STEP (gymnasium's default, RLlib's assumption): the ending step returns the final
    observation; the next step ignores the action and returns the new episode's first one with
    reward 0 and no flags. The episodes themselves are the SAME_STEP episodes."""
    same = HuntingVectorEnv(3, max_episode_steps=3)
    nxt = gym.make_vec("RailEnv/Hunting-v0", num_envs=3, max_episode_steps=3, autoreset_mode="NextStep")
    assert nxt.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    o_same, _ = same.reset(seed=4)
    o_next, _ = nxt.reset(seed=4)
    np.testing.assert_array_equal(o_same, o_next)
    zero = np.zeros((3, 4))
    same_steps = [same.step(zero) for _ in range(6)]
    next_steps = [nxt.step(zero if k != 3 else np.ones((3, 4))) for k in range(7)]  # step 4's action is ignored
    np.testing.assert_array_equal(next_steps[2][0], np.stack(same_steps[2][4]["final_obs"]))
    assert next_steps[2][3].all() and "final_obs" not in next_steps[2][4]
    obs, r, term, trunc, info = next_steps[3]  # the reset step
    np.testing.assert_array_equal(obs, same_steps[2][0])
    assert not (term | trunc).any() and (r == 0).all() and (info["sim_time"] == 0).all()
    for k in (4, 5):  # then the new episode runs as SAME_STEP's, one step later
        np.testing.assert_array_equal(next_steps[k][0], same_steps[k - 1][0])
        np.testing.assert_array_equal(next_steps[k][1], same_steps[k - 1][1])
    assert next_steps[6][3].all() and same_steps[5][3].all()
    with pytest.raises(ValueError, match="autoreset_mode"):
        HuntingVectorEnv(2, autoreset_mode="Disabled")


def test_reset_mask_restarts_only_the_chosen_members(double_plant):
    """gymnasium 1.x partial reset: options={"reset_mask": mask} restarts those members only."""
    env = HuntingVectorEnv(3, max_episode_steps=4)
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros((3, 4)))
    obs, info = env.reset(options={"reset_mask": np.array([False, True, False]), "speed_kmh": 300.0})
    np.testing.assert_allclose(info["sim_time"], [0.03, 0.0, 0.03])
    assert obs.shape == (3, 19)
    *_, trunc, info = env.step(np.zeros((3, 4)))
    np.testing.assert_array_equal(trunc, [True, False, True])  # member 1's counter restarted
    with pytest.raises(ValueError, match="reset_mask"):
        env.reset(options={"reset_mask": [1, 0, 1]})


def test_diverged_member_is_reset_others_go_on(double_plant):
    env = HuntingVectorEnv(3, max_episode_steps=None)
    env.reset(seed=2)
    plant = double_plant[0]
    for _ in range(3):
        env.step(np.zeros((3, 4)))
    before = plant.y.copy()
    t_before = plant.t.copy()
    plant.fail[1] = True
    obs, r, term, trunc, info = env.step(np.zeros((3, 4)))
    np.testing.assert_array_equal(term, [False, True, False])
    np.testing.assert_array_equal(info["diverged"], [False, True, False])
    assert info["final_info"]["diverged"][1] and info["_final_obs"].tolist() == [False, True, False]
    assert r[1] == -100.0 and np.isfinite(r).all() and np.isfinite(obs).all()
    assert np.isfinite(np.stack([o for o in info["final_obs"] if o is not None])).all()
    # member 1 restarted (time 0, finite state), members 0 and 2 advanced by one control period
    np.testing.assert_allclose(plant.t, [t_before[0] + 0.01, 0.0, t_before[2] + 0.01])
    assert np.isfinite(plant.y).all() and not np.array_equal(plant.y[0], before[0])
    obs, r, term, *_ = env.step(np.zeros((3, 4)))
    assert not term.any()


def test_vector_seeding_and_action_checks(double_plant):
    a = HuntingVectorEnv(5)
    b = HuntingVectorEnv(5)
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    np.testing.assert_array_equal(oa, ob)
    assert len({tuple(o) for o in oa}) == 5  # members draw different disturbances
    with pytest.raises(ValueError, match=r"expected shape \(5, 4\)"):
        a.step(np.zeros(4))
    with pytest.raises(ValueError, match="finite"):
        a.step(np.full((5, 4), np.nan))
    with pytest.raises(ValueError, match="num_envs"):
        HuntingVectorEnv(0)
    with pytest.raises(ValueError, match="num_envs"):
        HuntingVectorEnv(True)  # a bool is not a count (issue #21)


def test_minimal_info_keeps_the_per_member_scalars(double_plant):
    """info="minimal" (what training reads): the per-member scalars, equal to the full info's;
    a recorder, which logs the per-wheel arrays, refuses such an env."""
    from rail_env.envs.vector import MINIMAL_INFO
    from rail_env.viz.recording import VectorRerunRecorder

    full = HuntingVectorEnv(2, max_episode_steps=3)
    lean = HuntingVectorEnv(2, max_episode_steps=3, info="minimal")
    full.reset(seed=5)
    lean.reset(seed=5)
    for _ in range(4):
        *_, info_f = full.step(np.full((2, 4), 0.3))
        *_, info_l = lean.step(np.full((2, 4), 0.3))
    assert {k for k in info_l if not k.startswith("_") and k not in ("final_obs", "final_info")} == set(MINIMAL_INFO)
    for k in MINIMAL_INFO:
        np.testing.assert_array_equal(info_l[k], info_f[k])
    with pytest.raises(ValueError, match="info='full'"):
        VectorRerunRecorder(lean, "x.rrd")
    with pytest.raises(ValueError, match="info"):
        HuntingVectorEnv(2, info="none")
