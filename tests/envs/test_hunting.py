"""The single env RailEnv/Hunting-v0 over the plant test double: API conformance, determinism,
single = vector (N = 1), bad input. References: the Gymnasium and stable-baselines3 env checkers
(their own definition of a correct env), and exact equality for determinism (docs/architecture.md §5.3)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from rail_env.envs.hunting import HuntingEnv
from rail_env.envs.vector import HuntingVectorEnv


def rollout(env, seed, n, actions):
    obs, info = env.reset(seed=seed)
    out = [obs]
    for k in range(n):
        obs, r, term, trunc, info = env.step(actions[k])
        out.append(np.r_[obs, r, term, trunc, info["total_frictional_power"]])
    return np.concatenate([np.ravel(o) for o in out])


def test_gymnasium_check_env(double_plant):
    from gymnasium.utils.env_checker import check_env

    check_env(HuntingEnv(), skip_render_check=True)


def test_sb3_check_env(double_plant):
    from stable_baselines3.common.env_checker import check_env

    check_env(HuntingEnv(action_mode="suspension"), warn=True)


@pytest.mark.parametrize("mode", ["yaw_damper", "semi_active", "suspension"])
def test_same_seed_same_rollout(double_plant, mode):
    actions = np.random.default_rng(1).uniform(-1.2, 1.2, (30, 4))
    a = rollout(HuntingEnv(action_mode=mode), 7, 30, actions)
    b = rollout(HuntingEnv(action_mode=mode), 7, 30, actions)
    c = rollout(HuntingEnv(action_mode=mode), 8, 30, actions)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)  # the seed matters: the initial disturbance is drawn from it


def test_single_equals_vector_n1(double_plant):
    """docs/architecture.md §6: physics written once; the single env and the vector env (N = 1) agree exactly,
    episode after episode (the vector env autoresets, the single env is reset by hand)."""
    actions = np.random.default_rng(2).uniform(-1, 1, (45, 4))
    single = gym.wrappers.TimeLimit(HuntingEnv(speed_range_kmh=(380, 420), mu_range=(0.2, 0.4)),
                                    max_episode_steps=20)
    vec = HuntingVectorEnv(1, max_episode_steps=20, speed_range_kmh=(380, 420), mu_range=(0.2, 0.4))
    o1, i1 = single.reset(seed=3)
    o2, i2 = vec.reset(seed=3)
    np.testing.assert_array_equal(o1, o2[0])
    for k in range(45):
        o1, r1, t1, tr1, i1 = single.step(actions[k])
        o2, r2, t2, tr2, i2 = vec.step(actions[k][None])
        assert (r1, t1, tr1) == (r2[0], t2[0], tr2[0])
        if t1 or tr1:
            np.testing.assert_array_equal(o1, i2["final_obs"][0])
            np.testing.assert_array_equal(i1["frictional_power"], i2["final_info"]["frictional_power"][0])
            o1, i1 = single.reset()
        np.testing.assert_array_equal(o1, o2[0])
        assert i1["speed"] == i2["speed"][0] and i1["mu"] == i2["mu"][0]


def test_spaces_and_info(double_plant):
    env = HuntingEnv(observation="full")
    obs, info = env.reset(seed=0)
    assert env.observation_space.shape == (19 + 8,) and obs.dtype == np.float32
    assert env.action_space.shape == (4,)
    assert info["frictional_power"].shape == (4, 2)
    assert info["contact_force"].shape == (4, 2, 3)
    assert info["y_over_q"].shape == (4, 2)
    # Y/Q of the double (closed form): Fz = 50 kN, Fy = −5e6·y·(1, 0.5) on the wheel, so the
    # wheel pushes the left rail outwards (Y = −Fy) by 5e6·y and the right one by −2.5e6·y
    _, _, _, _, info = env.step(np.zeros(4))
    y = info["wheelset_lateral"]
    np.testing.assert_allclose(info["y_over_q"][:, 0], 5e6 * y / 50e3, rtol=1e-12)
    np.testing.assert_allclose(info["y_over_q"][:, 1], -2.5e6 * y / 50e3, rtol=1e-12)


def test_action_clipping_and_reward(double_plant):
    """Actions outside the Box are clipped: 5 and 1 give the same step; the effort term is
    w·mean(u²) = 0.1 for |u| = 1 (reward formula of the docstring)."""
    e1, e2 = HuntingEnv(), HuntingEnv()
    e1.reset(seed=4)
    e2.reset(seed=4)
    _, r1, *_, i1 = e1.step(np.full(4, 5.0))
    _, r2, *_, i2 = e2.step(np.ones(4))
    assert r1 == r2
    assert i1["action_effort"] == 1.0
    expected = -i1["total_frictional_power"] / 50e3 - 0.1 * 1.0
    assert r1 == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_action_raises(double_plant, bad):
    env = HuntingEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([0.0, bad, 0.0, 0.0]))


@pytest.mark.parametrize("bad,match", [(None, "action: expected an array of numbers, got None"),
                                       ("abcd", "action: expected an array of numbers, got str")])
def test_missing_or_non_numeric_action_says_so(double_plant, bad, match):
    """Not "NaN or inf" for an action that is not numbers at all (issue #21)."""
    env = HuntingEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(bad)


def test_reset_options_must_be_a_dict(double_plant):
    """A string is not a set of unknown keys (issue #21)."""
    env = HuntingEnv()
    with pytest.raises(TypeError, match="options: expected a dict"):
        env.reset(seed=0, options="speed_kmh")


@pytest.mark.parametrize("kwargs, match", [
    ({"speed_kmh": -5}, r"speed_kmh: must lie in \[1.0, 600.0\]"),
    ({"contact": "exact"}, r"contact: must be one of \['detailed', 'fast'\]"),
    ({"action_mode": "throttle"}, "action_mode: must be one of"),
    ({"observation": "pixels"}, "observation: must be one of"),
    ({"mu_range": (0.4, 0.2)}, "low <= high"),
    ({"speeed_kmh": 400}, "unknown argument.*allowed are"),
    ({"render_mode": "human"}, "render_mode"),
])
def test_bad_options_raise(double_plant, kwargs, match):
    with pytest.raises(ValueError, match=match):
        HuntingEnv(**kwargs)


def test_reset_options(double_plant):
    env = HuntingEnv()
    _, info = env.reset(seed=0, options={"speed_kmh": 200.0, "mu": 0.25, "lateral": [1e-3, 0, 0, -1e-3]})
    assert info["speed"] == pytest.approx(200 / 3.6) and info["mu"] == 0.25
    np.testing.assert_array_equal(info["wheelset_lateral"], [1e-3, 0, 0, -1e-3])
    with pytest.raises(ValueError, match="allowed are"):
        env.reset(options={"sped": 1})
    with pytest.raises(ValueError, match=r"options\[.speed_kmh.\]: must lie in \[1.0, 600.0\]"):
        env.reset(options={"speed_kmh": -3.0})
    with pytest.raises(ValueError, match=r"options\['lateral'\]: must lie in \[-0.02, 0.02\]"):
        env.reset(options={"lateral": [0.0, 0.1, 0.0, 0.0]})


def test_docstring_spec_matches_code():
    """The env docstring is its spec (docs/architecture.md §6): its observation table's scales are the ones
    the code divides by (rail_env.envs.task.SENSOR_SCALE), and its defaults are the config's."""
    import re

    from rail_env.envs.config import HuntingConfig
    from rail_env.envs.task import SENSOR_SCALE
    from rail_env.units import to_si

    doc = HuntingEnv.__doc__
    scales = np.zeros(len(SENSOR_SCALE))
    si = {"m/s²": 1.0, "rad/s": 1.0}  # SI already (not in rail_env.units' table)
    rows = re.findall(r"\| (\d+)(?:–(\d+))? \|[^|]+\|[^|]+\| ([\d.]+) ([\w/²]+) \|", doc)
    assert len(rows) == 8
    for lo, hi, value, unit in rows:
        scale = float(value) * si[unit] if unit in si else to_si(float(value), unit)
        scales[int(lo):int(hi or lo) + 1] = scale
    np.testing.assert_allclose(scales, SENSOR_SCALE, rtol=1e-12)
    cfg = HuntingConfig()
    for name in ("speed_kmh", "mu", "control_hz", "disturbance", "force_limit", "torque_limit",
                 "power_reference", "effort_weight", "failure_penalty"):
        documented = re.search(rf"``{name}=([-+.\de]+)``", doc)
        assert documented and float(documented.group(1)) == getattr(cfg, name), name
