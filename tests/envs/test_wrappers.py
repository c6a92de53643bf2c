"""RerunRecorder over the plant test double: what the env gives is what the .rrd holds
(the double's analytic field, rail_env.units conversion), and sim_time runs on across episodes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from rail_env.envs.hunting import HuntingEnv
from rail_env.viz.recording import RerunRecorder
from tests.envs.conftest import REAL, needs_step
from tests.viz.rrd import read_rrd, tensor


def test_recorded_episode(double_plant, tmp_path):
    path = tmp_path / "run.rrd"
    env = RerunRecorder(gym.wrappers.TimeLimit(HuntingEnv(), 5), path, fields="front")
    env.reset(seed=0)
    for _ in range(8):  # 5 steps, reset, 3 steps
        obs, r, term, trunc, info = env.step(np.full(4, 0.5))
        if term or trunc:
            env.reset()
    expected = double_plant[0].contact_fields(0, [(0, 0)])[0]["pressure"]
    env.close()
    data = read_rrd(path)
    assert "/contact/wheelset0/left/pressure_MPa" in data and "/contact/wheelset0/right/slip" in data
    assert "/contact/wheelset1/left/pressure_MPa" not in data  # fields="front"
    last = data["/contact/wheelset0/left/pressure_MPa"][-1]
    np.testing.assert_allclose(tensor(last[2]), expected / 1e6, rtol=1e-12)
    times = [t for t, *_ in data["/timeseries/reward"]]
    assert times == pytest.approx(0.01 * np.r_[1:6, 6:9])  # second episode continues at 0.05 s
    actions = [v[0] for *_, v in data["/timeseries/action/0"]]
    assert actions == pytest.approx([0.5] * 8)


def test_bad_fields(double_plant, tmp_path):
    with pytest.raises(ValueError, match="fields"):
        RerunRecorder(HuntingEnv(), tmp_path / "x.rrd", fields="some")
    with pytest.raises(ValueError, match="field_every"):
        RerunRecorder(HuntingEnv(), tmp_path / "x.rrd", field_every=0)


def test_fields_thinned_by_field_every(double_plant, tmp_path):
    """field_every=3: the time series at every step, the fields with every third logged instant
    (the reset and steps 3, 6)."""
    path = tmp_path / "thin.rrd"
    env = RerunRecorder(HuntingEnv(), path, fields="front", field_every=3)
    env.reset(seed=0)
    for _ in range(7):
        env.step(np.zeros(4))
    env.close()
    data = read_rrd(path)
    assert len(data["/timeseries/reward"]) == 7
    assert [t for t, *_ in data["/contact/wheelset0/left/pressure_MPa"]] == pytest.approx([0.0, 0.03, 0.06])


@needs_step
def test_recorded_fields_real_plant(tmp_path):
    """The logged pressure of the paper's contact (wheelset 0, right wheel) is the Hertz ellipse of
    the model's patch: its peak is p0 at the node nearest the centre (1/24 of the semi-axes off
    it, FASTSIM's grid) and its integral over FASTSIM's grid is the normal force
    N = 2/3 π a b p0 (Hertz), within the 24 × 24 grid's quadrature error (2 %)."""
    path = tmp_path / "real.rrd"
    env = RerunRecorder(HuntingEnv(**REAL), path, fields="paper")
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros(4))
    patches = env.unwrapped.batch.plant.out.branch[0, 0, 1]  # (n_branch, 4): N, a, b, p0
    N, a, b, p0 = patches[np.argmax(patches[:, 0])]
    env.close()
    p = tensor(read_rrd(path)["/contact/wheelset0/right/pressure_MPa"][-1][2]) * 1e6  # [Pa]
    e = 1 / 24  # node nearest the centre: x/a = (1 − 23/24)·sqrt(1 − e²), y/b = −e
    assert p.max() == pytest.approx(p0 * np.sqrt(1 - (1 - e**2) * e**2 - e**2), rel=1e-9)
    nx, ny = p.shape
    yj = -b + (np.arange(ny) + 0.5) * 2 * b / ny
    dA = (2 * a * np.sqrt(1 - (yj / b) ** 2) / nx) * (2 * b / ny)  # element area of strip j
    assert (p * dA[None, :]).sum() == pytest.approx(N, rel=0.02)
    # and the recording says what these fields are: the step's Hertz pressure, FASTSIM's traction
    # as an illustration (the step's own tangential forces come from its creep law)
    note = " ".join(str(v) for _, _, v in read_rrd(path)["/notes/contact_fields"])
    assert "contact='fast'" in note and "illustration" in note and "hybrid" in note


@needs_step
def test_recorded_contact_points_lie_on_the_rail_heads(tmp_path):
    """The 3-D view's contact points are the model's patches: x of each wheelset, y on the head of
    its rail — within the UIC60 head (72 mm wide, centred about 0.75 m from the track centre line
    at 1435 mm gauge, EN 13674-1) and following the wheelset's lateral shift."""
    path = tmp_path / "points.rrd"
    env = RerunRecorder(HuntingEnv(**REAL), path)
    env.reset(seed=0)
    for _ in range(40):
        env.step(np.zeros(4))
    plant = env.unwrapped.batch.plant
    expected = plant.contact_position()[0]
    env.close()
    name, value = [(n, v) for _, n, v in read_rrd(path)["/scene/contact/points"] if "positions" in n.lower()][-1]
    pts = np.asarray(value, float).reshape(4, 2, 3)
    np.testing.assert_allclose(pts, expected, atol=1e-6)
    np.testing.assert_allclose(pts[..., 0], plant._x_ws[:, None] * np.ones((4, 2)))
    left, right = pts[:, 0, 1], pts[:, 1, 1]
    assert np.all((left > 0.75 - 0.05) & (left < 0.75 + 0.05)), left
    assert np.all((right < -0.75 + 0.05) & (right > -0.75 - 0.05)), right
    assert np.ptp(left) > 1e-3  # the points move with the hunting wheelsets (not fixed tape circles)


def test_vector_recorder_follows_member(double_plant, tmp_path):
    """Member 1 of a vector env: its lateral displacement series is the member's own, and an
    autoreset logs the final step (from final_info) then the new start, on a continuing timeline."""
    from rail_env.envs.vector import HuntingVectorEnv
    from rail_env.viz.recording import VectorRerunRecorder

    path = tmp_path / "vec.rrd"
    env = VectorRerunRecorder(HuntingVectorEnv(3, max_episode_steps=4), path, index=1)
    env.reset(seed=0)
    expected = []
    for _ in range(6):
        _, _, term, trunc, info = env.step(np.zeros((3, 4)))
        expected.append((info["final_info"] if trunc[1] else info)["wheelset_lateral"][1, 0])
    env.close()
    data = read_rrd(path)
    series = data["/timeseries/lateral_mm/wheelset0"]
    times = [t for t, *_ in series]
    # reset, 4 steps (the 4th from final_info), new start at 0.04 s, 2 steps
    assert times == pytest.approx([0.0, 0.01, 0.02, 0.03, 0.04, 0.04, 0.05, 0.06])
    logged = [v[0] for *_, v in series]
    np.testing.assert_allclose(np.delete(logged, [0, 5]), np.array(expected) * 1e3, rtol=1e-12)
    with pytest.raises(ValueError, match="index"):
        VectorRerunRecorder(HuntingVectorEnv(2), tmp_path / "x.rrd", index=2)
