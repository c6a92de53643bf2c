"""Energy balance with damping and friction off (docs/architecture.md §5.3): the mechanical energy of the
undamped, frictionless coach stays constant under RK4.

On the analytic coned-tread table the normal contact is an exact potential, so the energy is
conserved to the integrator's accuracy. On S1002/UIC60 the tabulated branches begin and end
while in contact (the table's branch switching), which the fast element bridges by keeping only
the deeper of two neighbouring patches; the energy then jumps by a few joules at such events —
bounded here at 10 % of the kick energy.
"""

import dataclasses

import numpy as np
import pytest

from rail_env.mbs.dynamics import step
from rail_env.mbs.model import build_model, static_state
from rail_env.mbs.parameters import TrackParameters, VehicleParameters
from rail_env.mbs.rhs import energy


def _undamped(geometry):
    p = VehicleParameters()
    zero = {f.name: 0.0 for f in dataclasses.fields(p) if f.name.startswith("c_")}
    p = dataclasses.replace(p, **zero, yaw_dampers=False, friction_torque=0.0, friction_coefficient=1e-9)
    t = TrackParameters(c_y=0.0, c_z=0.0, c_roll=0.0)
    return build_model(p, t, dt=2.5e-4, geometry=geometry)


@pytest.mark.parametrize("geometry, tol", [("synthetic", 1e-4), (None, 0.1)])
def test_energy_is_conserved_without_damping_and_friction(geometry, tol):
    m = _undamped(geometry)
    s = static_state(m, 1, speed=30.0, lateral=3e-3)  # kicked: all modes excited
    e0 = energy(m.arrays, s.y[0])
    kick = e0 - energy(m.arrays, static_state(m, 1, speed=30.0).y[0])
    es = []
    for _ in range(10):
        step(m, s, n_sub=100)
        es.append(energy(m.arrays, s.y[0]))
    assert kick > 10.0  # [J] stored by the kick in springs and contacts
    assert np.max(np.abs(np.array(es) - e0)) < tol * kick
