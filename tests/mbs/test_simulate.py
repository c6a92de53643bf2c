"""rail_env.simulate returns the fields of docs/architecture.md §3 with their shapes and units."""

import numpy as np

import rail_env


def test_simulate_result_fields():
    r = rail_env.simulate("hunting", speed_kmh=410.0, duration=0.2, output_interval=0.01)
    n = r.t.size
    assert n == 21 and r.t[0] == 0.0 and abs(r.t[-1] - 0.2) < 1e-9
    assert r.wheelset_lateral.shape == (n, 4) and r.wheelset_yaw.shape == (n, 4)
    assert r.contact_force.shape == (n, 4, 2, 3) and r.frictional_power.shape == (n, 4, 2)
    assert isinstance(r.derailed, bool) and isinstance(r.diverged, bool)
    assert abs(r.wheelset_lateral[0, 0] - 5e-3) < 1e-12  # the kick [m]
    # the kicked initial state carries the static axle loads (vertical equilibrium, statics)
    q0 = rail_env.mbs.VehicleParameters().static_wheel_load
    np.testing.assert_allclose(r.contact_force[0, ..., 2].sum(axis=-1), 2 * q0, rtol=0.02)
    assert np.all(r.frictional_power >= 0)
