"""contact="detailed" (the paper's gap field + grid solvers) against the fast element at the same
kinematics, centred running: normal forces within 1 % (measured −0.46 % at 200 km/h: the fast
table's normal law is calibrated on the detailed solver, `forces._calibration`, although the
detailed solver sees one non-Hertzian patch with two pressure maxima, paper Fig. 10, where the
fast element keeps the deeper of the two merged Hertz points; before that calibration the
difference was +15.6 %), mirror-symmetric, and the spin creep forces of both have the same sign."""

import numpy as np

from rail_env.mbs.dynamics import StepOutput, step
from rail_env.mbs.forces.wheel_rail import O_TX, O_TY
from rail_env.mbs.forces.wheel_rail_detailed import evaluate_detailed
from rail_env.mbs.model import static_state


def test_detailed_matches_fast_on_centred_running(coach):
    s = static_state(coach, 1, speed=200 / 3.6)
    out = StepOutput.allocate(coach, 1)
    step(coach, s, n_sub=0, out=out)
    F, T, P, pmax, sols = evaluate_detailed(coach, s.y[0], s.speed[0])
    fast = out.contact_force[0]
    np.testing.assert_allclose(F[..., 2], fast[..., 2], rtol=0.01)
    np.testing.assert_allclose(F[:, 0, 2], F[:, 1, 2], rtol=1e-6)  # left/right symmetric
    np.testing.assert_allclose(F[:, 0, 1], -F[:, 1, 1], rtol=1e-6, atol=1.0)
    assert np.all(P > 0) and np.all(pmax > 0.5e9)  # frictional power from spin; GPa pressures
    # the spin-induced lateral creep force has the same sign in both models on every wheel
    assert np.all(np.sign(T[..., 1]) == np.sign(out.wheel[0, ..., O_TY]))
    assert np.all(np.abs(out.wheel[0, ..., O_TX]) < 0.05 * fast[..., 2])  # free rolling: no traction
