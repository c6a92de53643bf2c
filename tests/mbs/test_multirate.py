"""contact="detailed" integrated (`rail_env.mbs.multirate`): the detailed element moves the coach,
and the multirate scheme against the reference that solves it at every RK stage."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rail_env.mbs import dynamics
from rail_env.mbs.model import build_model, reset_members, static_state
from rail_env.mbs.multirate import HELD


@pytest.fixture(scope="module")
def detailed_hunting(hunting_coach):
    return dataclasses.replace(hunting_coach, contact="detailed")


@pytest.fixture(scope="module")
def limit_cycle(hunting_coach):
    """A state on the 410 km/h flange-contact limit cycle of the fast model (1 s from a kick)."""
    s = static_state(hunting_coach, 1, speed=410 / 3.6, lateral=np.full((1, 4), 4e-3))
    dynamics.step(hunting_coach, s, None, 2000)
    return s


def _run(model, s0, n_sub, every):
    m = dataclasses.replace(model, detailed_every=every)
    s = s0.copy()
    s.extra = {}
    out = dynamics.step(m, s, None, n_sub)
    return s, out


def test_the_detailed_element_carries_the_coach(coach):
    """Centred running at 200 km/h from the fast model's static equilibrium. There the detailed
    element carries 0.40 % less than the static wheel load (55 776 N against 55 998 N) and the
    fast one the load. Integrated, the detailed contact lets the wheelsets sink (0.14 µm) until its
    vertical forces balance the load again: after 0.15–0.3 s their mean equals the load within
    1e-4 (measured 3e-7), while the fast element at that state now carries 0.46 % more. (Were the
    detailed solution only evaluated after each step on the fast trajectory, it would stay 0.4 %
    short.)"""
    from rail_env.mbs.forces.wheel_rail_detailed import pose_velocity

    m = dataclasses.replace(coach, contact="detailed")
    s = static_state(m, 1, speed=200 / 3.6)
    z0 = pose_velocity(m, s.y, s.speed)[0][0, :, 0, 1]
    load = m.static_wheel_load
    out = dynamics.step(m, s, None, 0)
    assert out.contact_force[0, :, :, 2].mean() < (1 - 2e-3) * load
    fz = []
    for _ in range(30):
        dynamics.step(m, s, None, 20, out)
        fz.append(out.contact_force[0, :, :, 2].mean())
    assert np.mean(fz[15:]) == pytest.approx(load, rel=1e-4)
    assert np.all(pose_velocity(m, s.y, s.speed)[0][0, :, 0, 1] < z0 - 0.05e-6)  # sunk into the rail
    fast = dynamics.step(dataclasses.replace(m, contact="fast"), s.copy(), None, 0)
    assert fast.contact_force[0, :, :, 2].mean() > (1 + 2e-3) * load
    assert out.info["detailed"] and out.info["converged"].all()


def test_multirate_against_stagewise(detailed_hunting, limit_cycle):
    """10 ms (one env step) from a flange-contact state of the 410 km/h limit cycle, multirate
    against the detailed element at every RK stage (``detailed_every = 0``). Measured on this
    state: wheelset lateral displacements within 45 µm (a solve every step; 22 µm before the
    detailed element's lateral slip lost the track body's roll rate r_0 φ̇_t, which it had taken
    for a slip of the rail top) and 70 µm (every 4th step, 2 ms; unchanged by that) of the
    reference, in a motion of ±7 mm that moves ~1.1 mm in these 10 ms; 118 µm at every 4th step
    since the fast table's consumer rule follows a large relative roll onto the flange branch
    (the fast limit cycle, hence this state's phase, moved; bound 160 µm: the worst phase
    below). The
    instantaneous vertical wheel forces at the end are not compared: a flange impact rings in
    them, and their sum differs by 4 % (every step) and 19 % (every 4th) at that instant. The error grows with the interval between solves
    (benchmarks/bench_dynamics.py tabulates 1, 2, 4 and 8 steps over two env steps from eight
    phases of the cycle: at every 4th step 70 µm on average, 152 µm at the worst phase)."""
    ref, ref_out = _run(detailed_hunting, limit_cycle, 20, 0)
    assert ref_out.info["solves"] == 4 * 20 + 1
    lat = [detailed_hunting.dof_index(f"wheelset{k}", "y") for k in range(4)]
    errors = {}
    for every, bound in ((1, 60e-6), (4, 160e-6)):
        got, out = _run(detailed_hunting, limit_cycle, 20, every)
        assert out.info["solves"] == 20 // every + 1
        errors[every] = np.abs(got.y[0, lat] - ref.y[0, lat]).max()
        assert errors[every] < bound
        assert out.info["converged"].all()
    assert errors[1] < errors[4]


def test_solves_continue_across_steps_and_restart_after_a_reset(detailed_hunting, limit_cycle):
    m = dataclasses.replace(detailed_hunting, detailed_every=4)
    s = limit_cycle.copy()
    s.extra = {}
    out = dynamics.step(m, s, None, 20)
    assert out.info["solves"] == 6  # at the start, after 4, 8, 12, 16 steps and at the end
    dynamics.step(m, s, None, 20, out)
    assert out.info["solves"] == 5  # the end solve of the last call starts this one
    dynamics.step(m, s, None, 6, out)
    assert out.info["solves"] == 1 and s.extra[HELD].age == 2  # after 4 steps; 2 steps into a block
    dynamics.step(m, s, None, 2, out)
    assert out.info["solves"] == 1  # the block ends with the call: solved at the end
    reset_members(s, np.array([True]), static_state(m, 1, speed=410 / 3.6))
    dynamics.step(m, s, None, 4, out)
    assert out.info["solves"] == 2  # a reset state starts with a solve


def test_detailed_options_are_validated(hunting_coach):
    for bad in (-1, 2.5, 10**7):
        with pytest.raises(ValueError, match="detailed_every"):
            build_model(hunting_coach.parameters, contact="detailed", detailed_every=bad)
    with pytest.raises(ValueError, match="detailed_grid"):
        build_model(hunting_coach.parameters, contact="detailed", detailed_grid=1e-2)


def test_simulate_detailed_and_mu():
    """`simulate` takes mu as the env does and runs contact="detailed" integrated, reporting the
    solvers' convergence per output sample."""
    from rail_env import simulate

    fast = simulate("hunting", speed_kmh=300.0, duration=0.02, mu=0.2)
    assert fast.info["mu"] == 0.2 and fast.converged.all()
    base = simulate("hunting", speed_kmh=300.0, duration=0.02)
    assert not np.allclose(fast.frictional_power[-1], base.frictional_power[-1])  # μ reaches the contact
    det = simulate("hunting", speed_kmh=300.0, duration=0.02, contact="detailed", detailed_every=4)
    assert det.converged.shape == det.t.shape and det.converged.all()
    assert not np.allclose(det.contact_force[-1], base.contact_force[-1], rtol=1e-3)
    with pytest.raises(ValueError, match="mu"):
        simulate("hunting", duration=0.01, mu=1.5)


def test_one_frozen_config_holds_the_defaults():
    """`Defaults` is where build_model, simulate and the env take their defaults from; explicit
    keywords override it; bad fields raise naming the field."""
    import dataclasses as dc

    from rail_env.envs.config import HuntingConfig
    from rail_env.mbs.config import DEFAULTS, Defaults

    m = build_model(geometry="synthetic")
    assert (m.dt, m.contact, m.detailed_every, m.detailed_tol) == (DEFAULTS.dt, "fast", 4, DEFAULTS.detailed_tol)
    cfg = dc.replace(DEFAULTS, dt=1e-3, contact="detailed", detailed_interval=4e-3)
    m = build_model(config=cfg)  # the detailed contact needs real profiles: S1002/UIC60
    assert (m.dt, m.contact, m.detailed_every) == (1e-3, "detailed", 4) and m.config == cfg
    assert build_model(config=cfg, dt=5e-4).detailed_every == 8  # keyword wins
    with pytest.raises(ValueError, match="geometry: the synthetic"):
        build_model(geometry="synthetic", config=cfg)
    assert HuntingConfig().mu == DEFAULTS.mu == m.parameters.friction_coefficient
    with pytest.raises(ValueError, match="detailed_tol"):
        Defaults(detailed_tol=0.5)
    with pytest.raises(ValueError, match="dt: .*stability limit"):
        build_model(geometry="synthetic", dt=2e-3)  # accepted before, and diverged (issue #21)
    with pytest.raises(ValueError, match="config"):
        build_model(geometry="synthetic", config={"dt": 1e-3})
