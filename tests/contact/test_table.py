"""ContactTable (rigid Δr function) and BranchTable (fast dynamics path)."""

import math
from functools import lru_cache

import numpy as np
import pytest

from rail_env.contact import table as T
from rail_env.contact.geometry import Track, WheelsetPose, contact_search
from rail_env.contact.table import branch_table, contact_table


@lru_cache(maxsize=None)
def branches():
    # coarse but covering tread, flange root and flange (test budget); production default du = 0.02 mm
    return branch_table(span=0.008, du=1e-4, roll_step=5e-4)


def test_delta_r_is_odd_and_roll_is_odd():
    # mirror symmetry of wheelset and track (docs/architecture.md §5 invariants)
    y = np.array([-0.004, -0.001, 0.0, 0.001, 0.004])
    tab = contact_table(y)
    assert np.allclose(tab.delta_r, -tab.delta_r[::-1], atol=1e-12)
    assert np.allclose(tab.roll, -tab.roll[::-1], atol=1e-12)
    assert np.allclose(tab.z, tab.z[::-1], atol=1e-12)
    assert np.allclose(tab.contact_angle_left, tab.contact_angle_right[::-1], atol=1e-12)
    assert tab.delta_r[2] == 0.0
    assert np.all(tab.delta_r[3:] > 0)  # docs/architecture.md §2: y > 0 → r_left > r_right
    assert np.all(tab.contact_angle_left >= 0)


def test_rigid_table_both_wheels_touch():
    t = Track()
    tab = contact_table([0.003], track=t)
    pose = WheelsetPose(y=0.003, z=float(tab.z[0]), roll=float(tab.roll[0]))
    for side in (0, 1):
        assert contact_search(t, pose, side).min_gap == pytest.approx(0.0, abs=1e-9)


def test_flange_contact_in_the_table():
    # paper Fig. 15: flange impacts at |y| ≈ 6.5 mm; here the contact angle passes 60° at 6.2–6.3 mm
    tab = contact_table(np.array([0.006, 0.0062, 0.0063, 0.0065]))
    deg = np.degrees(tab.contact_angle_left)
    assert deg[0] < 30 and deg[1] < 40 and deg[2] > 60 and deg[3] > 60
    assert tab.delta_r[3] > 0.010  # on the flange the radius difference is of the order of 1 cm


def test_beyond_derailment_raises():
    with pytest.raises(ValueError, match="y"):
        contact_table([0.035])
    with pytest.raises(ValueError, match="finite"):
        contact_table([np.nan])


def test_branch_table_structure():
    bt = branches()
    assert bt.data.shape == (161, 3, T.N_FIELDS) and T.N_FIELDS == len(T.FIELD_NAMES)
    assert np.all(np.isfinite(bt.data))
    valid = bt.data[:, :, T.F_VALID] > 0.5
    assert np.all(bt.data[~valid, T.F_GAP] == T.INVALID_GAP)
    assert np.all(valid.any(axis=1))
    # rigid roll mode: the lowest branch touches at gap = −z0(u), equal on both wheels by symmetry;
    # F_ROLL is odd in u
    first = np.argmax(valid, axis=1)
    roll = bt.data[np.arange(bt.data.shape[0]), first, T.F_ROLL]
    assert np.allclose(roll, -roll[::-1], atol=1e-12)


def test_branch_table_matches_contact_table():
    # the minimum over branches reproduces the rigid contact point of the left wheel (u = y) and of
    # the right wheel (u = −y)
    bt = branches()
    y = np.array([0.002, 0.005])
    tab = contact_table(y)
    out = np.empty((3, T.N_FIELDS))
    for k, yk in enumerate(y):
        for u, S_ref, r_ref in ((yk, tab.wheel_position_left[k], tab.rolling_radius_left[k]),
                                (-yk, tab.wheel_position_right[k], tab.rolling_radius_right[k])):
            assert T.interpolate_branches(bt.data, bt.u0, bt.du, u, out) == 0
            b = int(np.argmin(np.where(out[:, T.F_VALID] > 0.5, out[:, T.F_GAP], np.inf)))
            assert out[b, T.F_Y_WHEEL] == pytest.approx(S_ref, abs=2e-5)
            assert out[b, T.F_RADIUS] == pytest.approx(r_ref, abs=2e-6)
            assert out[b, T.F_GAP] == pytest.approx(-tab.z[k], abs=1e-6)


def test_branch_jumps_are_switches_not_smears():
    # between two grid points across the tread → flange-root jump (y ≈ 4.85 mm) the interpolated
    # branches keep their own S (no point at an S in between the two contact regions)
    bt = branches()
    out = np.empty((3, T.N_FIELDS))
    T.interpolate_branches(bt.data, bt.u0, bt.du, 0.00485, out)
    s = out[out[:, T.F_VALID] > 0.5, T.F_Y_WHEEL]
    assert np.any(np.abs(s + 0.0179) < 1e-3) and np.any(np.abs(s + 0.0283) < 1e-3)
    assert not np.any((s > -0.027) & (s < -0.019))


def test_interpolation_outside_table_flags():
    bt = branches()
    out = np.empty((3, T.N_FIELDS))
    assert T.interpolate_branches(bt.data, bt.u0, bt.du, 0.5, out) == 1
    assert np.all(out[:, T.F_VALID] == 0) and np.all(out[:, T.F_GAP] == T.INVALID_GAP)
    assert T.interpolate_branches(bt.data, bt.u0, bt.du, math.nan, out) == 1
    with pytest.raises(ValueError, match="u"):
        bt.at(0.5)


def test_consumer_roll_formula():
    # BranchTable docstring: gap_k ≈ F_GAP_k(u + Δφ r_k) + z + Δφ·lever_k; check against the
    # direct search for a roll 0.2 mrad off the tabulated one at u = 3 mm (first order in Δφ)
    bt = branches()
    u, dphi = 0.003, 2e-4
    row = bt.at(u)
    b = int(np.argmin(row[:, T.F_GAP]))
    out = bt.at(u + dphi * row[b, T.F_RADIUS])
    pred = out[b, T.F_GAP] + (row[b, T.F_ROLL] + dphi - out[b, T.F_ROLL]) * out[b, T.F_LEVER]
    direct = contact_search(Track(), WheelsetPose(y=u, roll=row[b, T.F_ROLL] + dphi), 0).min_gap
    assert pred == pytest.approx(direct, abs=1e-6)  # 0.5 % of the 0.23 mm change; second order in Δφ


def test_yaw_coefficient_on_the_flange():
    # the yawed flange cuts deeper: the direct envelope search at ψ = 3 mrad vs F_GAP + F_YAW2 ψ²
    bt = branches()
    u, psi = 0.0065, 3e-3
    row = bt.at(u)
    b = int(np.argmin(row[:, T.F_GAP]))
    assert row[b, T.F_ANGLE] > math.radians(60)
    z = -row[b, T.F_GAP]  # the touching height at zero yaw
    c = contact_search(Track(), WheelsetPose(y=u, z=z, roll=row[b, T.F_ROLL], yaw=psi), 0).primary
    assert row[b, T.F_YAW2] < 0
    assert row[b, T.F_YAW2] * psi**2 == pytest.approx(c.gap, abs=0.1 * abs(row[b, T.F_YAW2]) * psi**2)
    assert c.x == pytest.approx(psi * row[b, T.F_LEAD], rel=0.02)


def test_contact_never_lost_between_grid_points():
    # the flange-root → flange-flank transition (u ≈ 6.1–6.3 mm) is a fast continuous slide of one
    # minimum, not a two-point jump: the branch continues, so some branch is valid at every u
    bt = branches()
    out = np.empty((3, T.N_FIELDS))
    for u in np.linspace(bt.u0 + 1e-9, bt.u[-1] - 1e-9, 1601):
        T.interpolate_branches(bt.data, bt.u0, bt.du, u, out)
        assert (out[:, T.F_VALID] > 0.5).any(), u
