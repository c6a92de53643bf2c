"""Issue #4's acceptance of contact="fast": on the hunting scenario (passive coach, 410 km/h,
flange contact) the fast element matches the detailed one (gap field + the grid normal and
tangential solvers) within 10 % in creep forces and 15 % in total frictional power, at identical
kinematics: 24 states every 7.5 ms over about one hunting period of the fast limit cycle, 8 wheels
each. Measured (default table and creep law, FASTSIM 4 × 4 on the flange, the detailed patches
refined until 5 elements across): Σ|T| ratio 0.96, total power ratio 1.06 (with 5 × 5: 0.96 and
1.04); before the calibrated table and the hybrid law 0.83 and 0.58. (The RMS of the creep-force
vector difference is still 18 %, 47 % before.)

The detailed wheels get the wheelset's longitudinal velocity ẋ through the forward speed V + ẋ
(``poses``/``evaluate_detailed``; without it ξ differs by ẋ/V ≈ 7e-4 on every wheel)."""

import numpy as np

from rail_env.mbs.dynamics import step
from rail_env.mbs.forces.wheel_rail import O_P, O_TX, O_TZ
from rail_env.mbs.forces.wheel_rail_detailed import evaluate_detailed
from rail_env.mbs.model import static_state

SPEED = 410 / 3.6


def _detailed(model, y, speed):
    """Creep forces (n_ws, 2, 3) [N] and frictional power (n_ws, 2) [W] of the detailed model."""
    _, T, P, _, _ = evaluate_detailed(model, y, speed)
    return T, P


def test_fast_matches_detailed_on_the_hunting_cycle(hunting_coach):
    m = hunting_coach
    s = static_state(m, 1, speed=SPEED, lateral=5e-3)
    step(m, s, n_sub=int(round(2.5 / m.dt)))  # into the limit cycle
    fast_T, fast_P, det_T, det_P = [], [], [], []
    for _ in range(24):
        out = step(m, s, n_sub=int(round(7.5e-3 / m.dt)))
        assert not s.diverged[0]
        fast_T.append(out.wheel[0, ..., O_TX:O_TZ + 1].copy())
        fast_P.append(out.wheel[0, ..., O_P].sum())
        T, P = _detailed(m, s.y[0], s.speed[0])
        det_T.append(T)
        det_P.append(P.sum())
    fast_T, det_T = np.array(fast_T), np.array(det_T)
    # flange contact is part of the sample (creep forces above 20 kN on the flange wheels)
    assert np.abs(det_T).max() > 20e3
    ratio_T = np.linalg.norm(fast_T, axis=-1).sum() / np.linalg.norm(det_T, axis=-1).sum()
    ratio_P = np.sum(fast_P) / np.sum(det_P)
    assert abs(ratio_T - 1.0) < 0.10, ratio_T
    assert abs(ratio_P - 1.0) < 0.15, ratio_P
