"""The calibrated fast table (rail_env.mbs.forces._calibration) against the detailed normal
solver (rail_env.contact.gap + solve_normal): the fast element's normal force on the non-Hertzian
tread point (u = 0.61 mm, where Hertz gives 0.55 ×) and on the flange (u = 7.2, 8.0 mm, Hertz
0.43–0.55 ×) within 10 %, at the static and at a flange-impact load. Between the flange nodes the
factor is interpolated linearly while the detailed stiffness is not linear in u: at 7.93 mm the
fast force is +16 % (measured, both loads), bounded here at 20 % — a finer calibration grid on the
flange is the fix."""

import warnings

import numpy as np
import pytest

from rail_env.contact.gap import contact_patches
from rail_env.contact.geometry import WheelsetPose
from rail_env.contact.material import Material
from rail_env.contact.normal import solve_normal
from rail_env.contact.table import F_ANGLE, F_GAP, F_VALID
from rail_env.mbs.forces.wheel_rail import vertical_load
from rail_env.mbs.forces.wheel_rail_table import fast_table


def _detailed_normal(track, pose, material):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for g in (0.75e-3, 0.375e-3, 0.1875e-3):
            try:
                pats = contact_patches(track, pose, 0, dx=g)
                break
            except ValueError as exc:
                if "finer grid" not in str(exc):
                    raise
        return sum(solve_normal(p.gap, p.dx, p.dy, material, approach=p.approach).force for p in pats
                   if p.approach > 0), [p for p in pats if p.approach > 0]


@pytest.mark.parametrize("u, overlap, rel", [(6.1e-4, 50e-6, 0.10), (6.1e-4, 120e-6, 0.10), (7.2e-3, 150e-6, 0.10),
                                             (8.0e-3, 150e-6, 0.10), (7.93e-3, 150e-6, 0.20),
                                             (7.93e-3, 600e-6, 0.20)])
def test_calibrated_normal_force_matches_the_detailed_solver(u, overlap, rel):
    mat = Material()
    tab, u0, du, geo = fast_table(None, mat, 0.46)
    from rail_env.mbs.forces.wheel_rail import min_gap

    g0 = min_gap(tab, u0, du, u, 0.0, 0.0, 0.0)
    z = -(g0 + overlap)
    nv = vertical_load(tab, u0, du, u, 0.0, 0.0, z, 0.012)  # N_v = N cos γ of the one patch [N]
    rows = geo.at(u)
    k = int(np.argmin(np.where(rows[:, F_VALID] > 0.5, rows[:, F_GAP], np.inf)))
    n_fast = nv / np.cos(rows[k, F_ANGLE])
    n_det, pats = _detailed_normal(geo.track, WheelsetPose(y=u, z=z), mat)
    assert len(pats) == 1
    assert n_fast == pytest.approx(n_det, rel=rel)



@pytest.mark.parametrize("u", [3.8e-3, 4.5e-3, 5.5e-3, 6.5e-3, 8.0e-3])
@pytest.mark.parametrize("roll", [-6e-3, -3e-3, 3e-3, 6e-3, 8e-3])
def test_fast_gap_under_a_large_relative_roll(u, roll):
    # A flange rolls the ring track's rail head outwards by 5-8 mrad (measured at 410 km/h), so
    # the wheel's relative roll carries its low point by r·Δφ ≈ 3 mm, from the tread onto the
    # flange (whose branch does not exist yet at u: before the fix the flange was missed there,
    # no contact at all) and to a radius 20 mm larger. The consumer rule
    # (`wheel_rail._branch_gap_at`, two fixed-point passes for u') against the direct envelope
    # search of the rolled wheelset lifted by the fast gap (contact.geometry.contact_search: its
    # gap is then the fast gap's error): within 10 µm (measured ≤ 7.7 µm, ≤ 1.2 µm at ±3 mrad),
    # except where u' lands in the flange root's jump (u = 3.8 mm at ±6 mrad: the rolled gap
    # curve's minimum is a point the table at roll 0 does not carry; 42 and 69 µm measured,
    # bound 0.1 mm; likewise 20-85 µm at -8 mrad for u = 3-5 mm, not tested).
    from rail_env.contact.geometry import Track, contact_search
    from rail_env.contact.table import INVALID_GAP
    from rail_env.mbs.forces.wheel_rail import min_gap

    tab, u0, du, _ = fast_table(None, Material(), 0.46)
    fast = min_gap(tab, u0, du, u, roll, 0.0, 0.0)
    assert fast < INVALID_GAP
    err = contact_search(Track(), WheelsetPose(y=u, z=-fast, roll=roll), 0).min_gap
    tol = 0.1e-3 if u == 3.8e-3 and abs(roll) == 6e-3 else 10e-6
    assert abs(err) < tol
