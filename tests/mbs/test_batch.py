"""Batch-first: one member = the single run (same code, docs/architecture.md §6); per-member divergence and
derailment flags; reset of selected members."""

import numpy as np

from rail_env.mbs.dynamics import StepOutput, step
from rail_env.mbs.model import reset_members, static_state


def test_batch_members_equal_single_runs_and_flags_are_per_member(hunting_coach):
    m = hunting_coach
    kicks = np.array([[3e-3] * 4, [5e-3] * 4, [4e-3] * 4, [2e-3] * 4, [1e-3] * 4])
    batch = static_state(m, 5, speed=410 / 3.6, lateral=kicks)
    batch.y[2, 5] = np.nan  # member 2: a non-finite state
    single = static_state(m, 1, speed=410 / 3.6, lateral=kicks[1:2])
    out = StepOutput.allocate(m, 5)
    for _ in range(10):
        step(m, batch, n_sub=20, out=out)  # parallel kernel (N >= 4)
        step(m, single, n_sub=20)  # serial kernel
    # same code; the parallel and serial compilations may contract floating point differently
    np.testing.assert_allclose(batch.y[1], single.y[0], rtol=1e-8, atol=1e-12)
    assert batch.diverged.tolist() == [False, False, True, False, False]
    assert batch.reasons()[2] == "non-finite state"
    assert np.all(np.isfinite(out.contact_force[[0, 1, 3, 4]]))
    # reset member 2 to a fresh state; the others go on untouched
    keep = batch.y[[0, 1, 3, 4]].copy()
    reset_members(batch, np.array([False, False, True, False, False]), static_state(m, 1, speed=410 / 3.6))
    assert not batch.diverged[2] and np.all(np.isfinite(batch.y[2]))
    np.testing.assert_array_equal(batch.y[[0, 1, 3, 4]], keep)
    step(m, batch, n_sub=20, out=out)
    assert not batch.diverged.any()


def test_flange_climb_is_reported_as_derailment(hunting_coach):
    m = hunting_coach
    s = static_state(m, 2, speed=100 / 3.6)
    iy = m.dof_index("wheelset0", "y")
    s.y[1, iy] = m.arrays.u_climb + 1e-4  # wheelset 0 of member 1 beyond the flange-climb limit
    step(m, s, n_sub=2)
    assert s.derailed.tolist() == [False, True]
    assert s.reasons()[1] == "flange climb beyond the flange height"


def test_yaw_damper_line_strokes_match_the_fitted_dampers(coach):
    """The line strokes (always available, for sensors) equal the Maxwell elements' strokes."""
    s = static_state(coach, 1, speed=300 / 3.6, lateral=4e-3)
    out = step(coach, s, n_sub=200)
    assert out.yaw_damper_line_stroke.shape == (1, 4)
    np.testing.assert_allclose(out.yaw_damper_line_stroke, out.yaw_damper_stroke, rtol=1e-12, atol=1e-15)
    assert np.abs(out.yaw_damper_stroke).max() > 1e-6  # the kick moves the bogies


def test_friction_is_per_member(hunting_coach):
    """μ is a state of each member, not a model constant: members of one batch with μ = 0.2 and
    0.4 follow the runs of models built with friction_coefficient 0.2 and 0.4 (the Nadal limit
    follows μ too), so a friction-randomised vector env still steps in one numba call."""
    import dataclasses

    from rail_env.mbs.model import build_model

    m = hunting_coach
    batch = static_state(m, 2, speed=410 / 3.6, lateral=5e-3, mu=np.array([0.2, 0.4]))
    for _ in range(10):
        step(m, batch, n_sub=20)
    for k, mu in enumerate((0.2, 0.4)):
        mk = build_model(dataclasses.replace(m.parameters, friction_coefficient=mu), dt=m.dt)
        single = static_state(mk, 1, speed=410 / 3.6, lateral=5e-3)
        for _ in range(10):
            step(mk, single, n_sub=20)
        np.testing.assert_allclose(batch.y[k], single.y[0], rtol=1e-8, atol=1e-12)
    # the two frictions give different motions (the test would pass trivially otherwise)
    assert np.abs(batch.y[0] - batch.y[1]).max() > 1e-4
