"""Fixtures for the environment tests.

``double_plant`` replaces the rail_env.mbs plant by the test double of ``plant_double`` for the
tests that check the environment machinery; tests marked ``real_plant`` use the real dynamics and
are skipped while rail_env.mbs (issue #4) has no step.
"""

from __future__ import annotations

import importlib.util

import pytest

from rail_env.envs import _mbs_plant
from tests.envs.plant_double import DoublePlant

HAVE_STEP = importlib.util.find_spec("rail_env.mbs.dynamics") is not None
HAVE_TABLE = importlib.util.find_spec("rail_env.mbs.forces.wheel_rail_table") is not None
HAVE_DYNAMICS = HAVE_STEP and HAVE_TABLE
#: model_options for tests of the real plant: the S1002/UIC60 table when it exists, else the
#: analytic coned-tread table of rail_env.mbs (same dynamics, simpler geometry)
REAL = {} if HAVE_TABLE else {"model_options": {"geometry": "synthetic"}}


@pytest.fixture
def double_plant(monkeypatch):
    made = []

    def make(options):
        made.append(DoublePlant(options))
        return made[-1]

    monkeypatch.setattr(_mbs_plant, "make_plant", make)
    return made


needs_dynamics = pytest.mark.skipif(not HAVE_DYNAMICS, reason="rail_env.mbs dynamics (issue #4) not built yet")
needs_step = pytest.mark.skipif(not HAVE_STEP, reason="rail_env.mbs.dynamics (issue #4) not built yet")
