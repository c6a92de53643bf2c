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


def undamped(geometry, **options):
    """The coach with every damper, the yaw dampers and the friction off (dt = 0.25 ms);
    ``options`` go to `build_model`."""
    p = VehicleParameters()
    zero = {f.name: 0.0 for f in dataclasses.fields(p) if f.name.startswith("c_")}
    p = dataclasses.replace(p, **zero, yaw_dampers=False, friction_torque=0.0, friction_coefficient=1e-9)
    t = TrackParameters(c_y=0.0, c_z=0.0, c_roll=0.0)
    return build_model(p, t, dt=2.5e-4, geometry=geometry, **options)


def kick_energy_drift(m, n_steps: int, n_sub: int):
    """(kick energy, largest deviation of the energy from its start) [J] of ``m`` kicked by 3 mm
    at 30 m/s, over ``n_steps`` steps of ``n_sub`` RK4 steps."""
    s = static_state(m, 1, speed=30.0, lateral=3e-3)  # kicked: all modes excited
    e0 = energy(m.arrays, s.y[0])
    kick = e0 - energy(m.arrays, static_state(m, 1, speed=30.0).y[0])
    es = []
    for _ in range(n_steps):
        step(m, s, n_sub=n_sub)
        es.append(energy(m.arrays, s.y[0]))
    return kick, float(np.max(np.abs(np.array(es) - e0)))


@pytest.mark.parametrize("geometry, tol", [("synthetic", 1e-4), (None, 0.1)])
def test_energy_is_conserved_without_damping_and_friction(geometry, tol):
    kick, drift = kick_energy_drift(undamped(geometry), 10, 100)
    assert kick > 10.0  # [J] stored by the kick in springs and contacts
    assert drift < tol * kick
