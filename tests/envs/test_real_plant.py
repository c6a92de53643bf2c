"""RailEnv/Hunting-v0 over the real dynamics of rail_env.mbs (short episodes).

References: exact equality for determinism and for single env = vector env (docs/architecture.md §5.3: the
physics is written once, the single env is the batch of one); the Gymnasium and SB3 checkers;
the rigid-body kinematics of the sensors (closed form, first order in the rotations).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from rail_env.envs.hunting import HuntingEnv
from rail_env.envs.vector import HuntingVectorEnv
from tests.envs.conftest import REAL, needs_step

pytestmark = needs_step
RANDOM = dict(speed_range_kmh=(390.0, 420.0), mu_range=(0.25, 0.35), **REAL)


def test_single_equals_vector_member0():
    """Member 0 of a batch of 3 (each member with its own speed and μ, so the plant steps them in
    separate model variants) follows the single env exactly, and so does a batch of one."""
    actions = np.random.default_rng(0).uniform(-1, 1, (25, 4))
    single = HuntingEnv(**RANDOM)
    vec1 = HuntingVectorEnv(1, **RANDOM)
    vec3 = HuntingVectorEnv(3, **RANDOM)
    o, _ = single.reset(seed=5)
    o1, _ = vec1.reset(seed=5)
    o3, i3 = vec3.reset(seed=5)
    assert len(set(i3["mu"])) == 3
    np.testing.assert_array_equal(o, o1[0])
    np.testing.assert_array_equal(o, o3[0])
    for a in actions:
        o, r, *_, info = single.step(a)
        o1, r1, *_, info1 = vec1.step(a[None])
        o3, r3, *_, info3 = vec3.step(np.stack([a, -a, 0 * a]))
        np.testing.assert_array_equal(o, o1[0])
        np.testing.assert_array_equal(o, o3[0])
        assert r == r1[0] == r3[0]
        np.testing.assert_array_equal(info["frictional_power"], info3["frictional_power"][0])


def test_checkers_pass():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    check_env(HuntingEnv(**REAL), skip_render_check=True)
    sb3_check_env(HuntingEnv(action_mode="suspension", observation="full", **REAL))


@pytest.mark.parametrize("mode", ["semi_active", "suspension"])
def test_action_modes_step(mode):
    env = HuntingEnv(action_mode=mode, **REAL)
    env.reset(seed=1)
    for _ in range(3):
        obs, r, term, trunc, info = env.step(np.ones(4))
    assert np.isfinite(obs).all() and np.isfinite(r) and not info["diverged"]


def test_y_over_q_matches_model():
    """info["y_over_q"] (from the contact forces, rail_env.envs.task) has the sign convention and
    values of rail_env.mbs's own per-wheel Y/Q (StepOutput.y_over_q), in flange contact too."""
    env = HuntingEnv(**REAL)
    env.reset(seed=2)
    for _ in range(60):
        *_, info = env.step(np.zeros(4))
        np.testing.assert_allclose(info["y_over_q"], env.batch.plant.out.y_over_q[0], rtol=1e-9, atol=1e-12)


def test_sensor_kinematics():
    """A pure lateral shift of the wheelsets at t = 0 reads as the same shift relative to the
    (centred, unyawed) bogie frames; the speed channel is V/100 m/s."""
    env = HuntingEnv(**REAL)
    lat = np.array([1e-3, -2e-3, 3e-3, 0.5e-3])
    obs, info = env.reset(seed=0, options={"lateral": lat, "speed_kmh": 360.0})
    np.testing.assert_allclose(obs[0:4], lat / 5e-3, rtol=1e-6)
    assert obs[18] == pytest.approx(1.0)
    np.testing.assert_array_equal(info["wheelset_lateral"], lat)


def test_make_vec_real_autoreset():
    env = gym.make_vec("RailEnv/Hunting-v0", num_envs=2, max_episode_steps=3, **REAL)
    env.reset(seed=0)
    for _ in range(3):
        obs, r, term, trunc, info = env.step(np.zeros((2, 4)))
    assert trunc.all() and info["final_info"]["sim_time"] == pytest.approx([0.03, 0.03])
    assert info["sim_time"] == pytest.approx([0.0, 0.0])


def test_env_follows_simulate():
    """No copied physics: the env's passive run from the kick of ``rail_env.simulate("hunting")``
    (5 mm on every wheelset, the same seeded yaw) is simulate's trajectory sampled at 100 Hz
    (same Model, static_state and step; the zero actuator force adds exactly nothing)."""
    import rail_env

    env = HuntingEnv(**REAL)
    options = {"dt": env.batch.plant.model.dt, **REAL.get("model_options", {})}  # the task's 1 ms
    sim = rail_env.simulate("hunting", speed_kmh=410.0, duration=0.3, output_interval=0.01, seed=3, **options)
    yaw = np.random.default_rng(3).uniform(-2e-4, 2e-4, size=(1, 4))[0]
    _, info = env.reset(seed=0, options={"lateral": np.full(4, 5e-3), "yaw": yaw, "speed_kmh": 410.0})
    y = [info["wheelset_lateral"]]
    for _ in range(len(sim.t) - 1):
        *_, info = env.step(np.zeros(4))
        y.append(info["wheelset_lateral"])
    np.testing.assert_allclose(np.array(y), sim.wheelset_lateral, rtol=0, atol=1e-12)


def _passive_run(seed, steps, **model_options):
    env = gym.make("RailEnv/Hunting-v0", max_episode_steps=steps, model_options=model_options)
    env.reset(seed=seed)
    amplitude, done = 0.0, False
    while not done:
        *_, term, trunc, info = env.step(np.zeros(4))
        amplitude = max(amplitude, info["hunting_amplitude"].max())
        done = term or trunc
    return amplitude, info, term


@pytest.mark.skipif(bool(REAL), reason="needs the S1002/UIC60 contact table")
def test_passive_configuration():
    """The docstring's passive configuration: at 410 km/h the kick of the task coach (no yaw
    dampers) grows into flange contact within 1 s — paper §3.2, Fig. 15: flange bends near
    ±6.5 mm: the half peak-to-peak over 0.5 s reaches 5 mm (its upper bound is the next test's)
    — while the coach with its yaw dampers fitted (critical speed about 510 km/h, issue #4)
    keeps the same kick far from the flanges: below 2 mm after 2 s (flange contact ≈ 6.5 mm)."""
    amplitude, _, _ = _passive_run(1, 100)
    assert amplitude >= 5e-3
    _, info, term = _passive_run(1, 200, yaw_dampers=True)
    assert not term and info["hunting_amplitude"].max() < 2e-3


@pytest.mark.skipif(bool(REAL), reason="needs the S1002/UIC60 contact table")
def test_passive_limit_cycle_is_kept():
    """Paper Fig. 15 (rigid model): the limit cycle stays within ±7.5 mm, no derailment, 3 s."""
    _, info, term = _passive_run(1, 300)
    assert not term and info["hunting_amplitude"].max() <= 7.5e-3


def test_diverged_member_real_plant():
    """A member whose state is corrupted (NaN) is flagged diverged by rail_env.mbs, terminated with
    info["diverged"] and reset in the same step; the other members' trajectories are those of an
    undisturbed batch (exactly: the members are independent)."""
    ref = HuntingVectorEnv(3, **REAL)
    env = HuntingVectorEnv(3, **REAL)
    ref.reset(seed=4)
    env.reset(seed=4)
    z = np.zeros((3, 4))
    for _ in range(3):
        ref.step(z)
        env.step(z)
    env.batch.plant.state.y[1, 0] = np.nan
    o_ref, *_ = ref.step(z)
    obs, r, term, trunc, info = env.step(z)
    assert term.tolist() == [False, True, False] and info["diverged"].tolist() == [False, True, False]
    assert info["final_info"]["diverged"][1] and r[1] == -100.0
    assert np.isfinite(obs).all() and info["sim_time"][1] == 0.0
    np.testing.assert_array_equal(obs[[0, 2]], o_ref[[0, 2]])
    obs, r, term, *_ = env.step(z)
    assert not term.any() and np.isfinite(obs).all()


def test_detailed_contact_env_is_integrated():
    """contact="detailed": the env's coach moves under the detailed element (its trajectory leaves
    the fast one's), every solve converges (``info["converged"]``), and the contact fields the
    recorder reads are those of the element's last solve — at the end state of the step, where
    the default 2 ms rate puts a solve."""
    kw = dict(speed_kmh=410.0, **REAL)
    fast = HuntingEnv(**kw)
    det = HuntingEnv(contact="detailed", **kw)
    fast.reset(seed=3)
    det.reset(seed=3)
    a = np.zeros(4)
    for _ in range(3):
        of, *_ = fast.step(a)
        od, _, term, trunc, info = det.step(a)
        assert info["converged"] and not (term or trunc)
    assert np.isfinite(od).all() and not np.allclose(od, of)
    plant = det._batch.plant
    assert plant.model.detailed_every == 2 and plant.n_sub % plant.model.detailed_every == 0
    el = plant.out.info["element"]
    (f,) = plant.contact_fields(0, [(0, 1)])
    patches = el.fields(0, 0, 1)
    heaviest = max(patches, key=lambda p: p["normal_force"])
    np.testing.assert_array_equal(f["pressure"], heaviest["pressure"])
    assert f["pressure"].max() > 0.5e9  # a wheel–rail contact: GPa
    # the step's outputs are that solve's: its patches' normal forces sum to the wheel's
    np.testing.assert_allclose(sum(p["normal_force"] for p in patches), plant.out.normal_force[0, 0, 1], rtol=1e-12)
    # what the recorders log beside the fields says so; the fast plant's calls its own an illustration
    assert "the fields the step used" in plant.contact_fields_source()
    assert "illustration" in fast._batch.plant.contact_fields_source()
