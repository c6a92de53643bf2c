"""A short soak of the vector env (issue #21; the long one is ``benchmarks/soak.py``, 10^6
member-steps): random actions beyond the action space with bang-bang bursts, randomised μ and
speed, subset resets, both contact models — no non-finite observation or reward, no exception,
episodes do end, and memory stays flat."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from tests.envs.conftest import needs_dynamics

pytestmark = needs_dynamics


def _soak_module():
    path = Path(__file__).parents[2] / "benchmarks" / "soak.py"
    spec = importlib.util.spec_from_file_location("soak", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["soak"] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("action_mode", ["yaw_damper", "semi_active", "suspension"])
def test_short_soak_fast_contact(action_mode):
    soak = _soak_module()
    rep = soak.soak(6_000, num_envs=16, action_mode=action_mode, seed=3, reset_every=10, max_episode_steps=60)
    assert rep.ok, (rep.nonfinite_obs, rep.nonfinite_reward, rep.exceptions)
    assert rep.member_steps == 6_000 and rep.truncated >= 16 and rep.subset_resets > 10
    assert rep.rss_end_mb - rep.rss_start_mb < 50.0  # flat: no growth per step


def test_short_soak_detailed_contact():
    soak = _soak_module()
    rep = soak.soak(80, num_envs=2, contact="detailed", seed=4, reset_every=5, max_episode_steps=15)
    assert rep.ok, (rep.nonfinite_obs, rep.nonfinite_reward, rep.exceptions)
    assert rep.member_steps == 80 and rep.truncated >= 2
