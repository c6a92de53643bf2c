"""DetailedElement (the batched detailed wheel–rail element, paper §2.3, eq. 29–43): mirror
symmetry of the centred wheelset, agreement with the single-patch public API (`contact_patches`
+ `solve_normal` + `solve_tangential`) at the same pose, warm starts over a time step, a wheel
without contact, the recorded fields, two invariants of the patch grids (the contact stays inside
its grid; the normal force grows with the press), batch independence and input checks.

Poses are wheelset (y, z, roll, yaw) relative to the track from `rigid_contact_pose` (both wheels
just touching) pressed in by 40–60 µm (30–75 kN per wheel); velocity rows (V, ẏ, ż, roll rate,
yaw rate, χ̇) at 200 km/h with χ̇ = V / 0.46 m.
"""

import math

import numpy as np
import pytest

from rail_env.contact import (Material, WheelsetVelocity, contact_patches, solve_normal,
                              solve_tangential)
from rail_env.contact.element import MATCH_DISTANCE, DetailedElement
from rail_env.contact.geometry import Track, WheelsetPose, rigid_contact_pose

V = 200 / 3.6  # [m/s]
CHI = V / 0.46  # axle rotation rate [rad/s], rolling at the nominal radius
MU = 0.3
GRID = 0.75e-3
#: the element's (and the public solvers') stopping tolerance: relative change per iteration
TOL = 1e-5


@pytest.fixture(scope="module")
def track():
    return Track()


@pytest.fixture(scope="module")
def element():
    """One wheelset; the first call compiles (or loads numba's cache) once for the module."""
    el = DetailedElement(1, 1)
    el.evaluate(np.zeros((1, 1, 4)) + [0.0, -1e-4, 0.0, 0.0], velocity(), MU)
    el.reset()
    return el


def pressed(track, y, yaw=0.0, depth=60e-6):
    """Pose (4,) [y, z, roll, yaw]: both wheels touching at (y, yaw), then pressed in by depth."""
    p = rigid_contact_pose(track, y, yaw=yaw)
    return np.array([p.y, p.z - depth, p.roll, p.yaw])


def velocity(rows=1, cols=1, v=None):
    """(rows, cols, 6) velocity, all rows v (default steady rolling at V)."""
    v = np.array([V, 0.0, 0.0, 0.0, 0.0, CHI]) if v is None else np.asarray(v, float)
    return np.broadcast_to(v, (rows, cols, 6)).copy()


def one(el, pose, vel=None, mu=MU):
    """Evaluate a (1, 1) element at one pose (4,)."""
    return el.evaluate(np.asarray(pose).reshape(1, 1, 4), velocity() if vel is None else vel, mu)


def rel(a, b, scale=None):
    """max |a − b| / scale (default max |b|)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    s = np.abs(b).max() if scale is None else scale
    return float(np.abs(a - b).max() / s)


# --------------------------------------------------------------------------- 1. mirror symmetry

def test_centred_wheelset_is_mirror_symmetric(track, element):
    # reference: the track is symmetric about its x–z plane (S1002 on UIC60 1:40 on both sides),
    # so the centred wheelset's right wheel is the mirror image of its left one (docs/architecture.md §5,
    # invariants): forces (Fx, −Fy, Fz), moments — pseudo-vectors — (−Mx, My, −Mz), reference
    # point (x, −y, z). The normal problem of the mirrored gap field gives the same pressure to
    # round-off (rel 1e-9); the tangential Gauss–Seidel sweeps the patch in one lateral order, so
    # the two wheels' tractions carry different iteration errors, bounded by the stopping
    # tolerance 1e-5 (tangential.solve_tangential: ~1e-6 in the creep forces) → rel 1e-5.
    element.reset()
    o = one(element, pressed(track, 0.0))
    L, R = (0, 0, 0), (0, 0, 1)
    assert o.in_contact[L] and o.in_contact[R]
    assert o.converged[L] and o.converged[R]
    assert o.patches[L] == o.patches[R] == 1
    assert 50e3 < o.force[L][2] < 80e3  # a loaded wheel (60 µm: ≈ 73 kN)
    FL, FR = o.force[L], o.force[R]
    scale = np.linalg.norm(FL)
    assert FL[2] == pytest.approx(FR[2], rel=1e-9)  # measured 7e-11
    assert o.normal_force[L] == pytest.approx(o.normal_force[R], rel=1e-9)
    assert o.max_pressure[L] == pytest.approx(o.max_pressure[R], rel=1e-9)  # measured 2e-15
    assert abs(FL[1] + FR[1]) < TOL * scale  # opposite lateral force (measured 2e-9·|F|)
    assert abs(FL[0] - FR[0]) < TOL * scale
    assert FL[1] == pytest.approx(-FR[1], rel=TOL)  # measured 3.5e-7
    assert FL[0] == pytest.approx(FR[0], rel=TOL)  # measured 7e-7
    TL, TR = o.creep_force[L], o.creep_force[R]
    assert rel(TL * [1, -1, 1], TR, np.linalg.norm(TL)) < TOL
    assert o.power[L] == pytest.approx(o.power[R], rel=TOL)  # measured 4e-7
    assert o.power[L] > 0.0
    ML, MR = o.moment[L], o.moment[R]
    assert rel(ML * [-1, 1, -1], MR, np.linalg.norm(ML)) < TOL
    assert np.allclose(o.reference[L] * [1, -1, 1], o.reference[R], rtol=0, atol=1e-12)


# --------------------------------------------------------- 2. agreement with the public API

def public_wheel(track, pose, side, vel, material):
    """The wheel's force, creep force, power, peak pressure and moment assembled from the
    single-patch public API per patch, as the element's docstring specifies (track frame; patch
    x = e_x, y = (0, cos δ, sin δ), normal n = (0, −sin δ, cos δ)), plus the per-patch items."""
    wp = WheelsetPose(y=pose[0], z=pose[1], roll=pose[2], yaw=pose[3])
    wv = WheelsetVelocity(vel[0], y_dot=vel[1], z_dot=vel[2], roll_rate=vel[3],
                          yaw_rate=vel[4], chi_dot=vel[5])
    geos = contact_patches(track, wp, side, dx=GRID, velocity=wv, anchored=True)
    F, T, P, pmax, items = np.zeros(3), np.zeros(3), 0.0, 0.0, []
    for g in geos:
        nrm = solve_normal(g.gap, g.dx, g.dy, material, approach=g.approach)
        tan = solve_tangential(nrm, creepage=g.creepage, mu=MU, velocity=vel[0],
                               material=material, x=g.x, y=g.y)
        c, s = math.cos(g.plane_angle), math.sin(g.plane_angle)
        Fk = np.array([tan.force[0], tan.force[1] * c - nrm.force * s,
                       tan.force[1] * s + nrm.force * c])
        F += Fk
        T += [tan.force[0], tan.force[1] * c, tan.force[1] * s]
        P += tan.power
        pmax = max(pmax, nrm.pmax)
        items.append((g, nrm, tan, Fk))
    return F, T, P, pmax, items


# (y, yaw, depth): a one-patch pose per wheel, and a two-point pose whose left wheel has a
# flange-root and a tread patch (19.2 kN + 3.4 kN), both wide enough that the element grids them
# at the full 0.75 mm (no refinement, which contact_patches does not do): the test checks this.
# (The flange-root patch's contact is 3 cells across — its interpenetration region 6 — so the
# public solve_normal warns about the resolution; the same grid in both paths.)
TWO_POINT = (5.05e-3, 2e-3, 50e-6)
AGREEMENT_POSES = [(3e-3, 2e-3, 60e-6), TWO_POINT]


@pytest.mark.filterwarnings("ignore:solve_normal. the contact patch spans only:RuntimeWarning")
@pytest.mark.parametrize("y, yaw, depth", AGREEMENT_POSES)
def test_agrees_with_single_patch_api(track, element, y, yaw, depth):
    # reference: rail_env.contact.contact_patches + solve_normal + solve_tangential (the public
    # single-patch path) per patch at the same pose, assembled as the element's docstring says.
    # Both run the same BCCG and steady-rolling Gauss–Seidel from a cold start with stopping
    # tolerance 1e-5; two solutions that each met it may differ by about that much, so 1e-5
    # (relative; components relative to the wheel's |F|) bounds any difference in influence
    # tables or summation order (measured: ≤ 1e-15, the same iterations).
    material = Material()
    pose = pressed(track, y, yaw, depth)
    vel = np.array([V, 0.02, 1e-3, 2e-3, 0.01, CHI])  # every velocity column used
    element.reset()
    o = one(element, pose, velocity(v=vel))
    n_two = 0
    for side in (0, 1):
        w = (0, 0, side)
        F, T, P, pmax, items = public_wheel(track, pose, side, vel, material)
        assert o.converged[w] and o.in_contact[w]
        fields = element.fields(0, 0, side)
        assert o.patches[w] == len(items) == len(fields)
        n_two += len(items) > 1
        for (g, nrm, tan, _), f in zip(items, fields):
            # the same grids: no refinement in the element at this pose
            assert f["pressure"].shape == g.gap.shape
            assert np.allclose(f["x"], g.origin[0] + g.x, rtol=0, atol=1e-12)
            assert np.allclose(f["lateral"], g.origin[1] + g.y * math.cos(g.plane_angle),
                               rtol=0, atol=1e-12)
            assert f["plane_angle"] == pytest.approx(g.plane_angle, abs=1e-12)
            assert f["normal_force"] == pytest.approx(nrm.force, rel=TOL)
            assert rel(f["pressure"], nrm.pressure) < TOL
            assert rel(f["traction"], tan.traction) < TOL
        s = np.linalg.norm(F)
        assert rel(o.force[w], F, s) < TOL
        assert rel(o.creep_force[w], T, s) < TOL
        assert o.power[w] == pytest.approx(P, rel=TOL)
        assert o.max_pressure[w] == pytest.approx(pmax, rel=TOL)
        assert o.normal_force[w] == pytest.approx(sum(it[1].force for it in items), rel=TOL)
        # reference point: origin of the heaviest patch; moment about it
        # Σ (o_k − ref) × F_k + M_z,k n_k (the "additional torques", paper §2.3)
        ref = max(items, key=lambda it: it[1].force)[0].origin
        assert np.allclose(o.reference[w], ref, rtol=0, atol=1e-12)
        M = sum(np.cross(g.origin - ref, Fk) + tan.moment * g.normal for g, _, tan, Fk in items)
        # scale: the moment a 1e-5 force error makes on a 10 mm lever, and M itself
        assert rel(o.moment[w], M, max(np.abs(M).max(), TOL * s * 1e-2)) < TOL
    if (y, yaw, depth) == TWO_POINT:
        assert n_two == 1  # the pose exercises the lever arms between patches


# ------------------------------------------------------------------------- 3. warm start

def test_warm_start_over_a_time_step(track, element):
    # reference: the same element evaluated cold (after reset) at the moved pose; a warm start
    # only changes where the iterations start, so the results agree to the solvers' tolerance
    # (1e-5 relative change → ~1e-6 in the forces; accepted 1e-4) and the warm call needs
    # fewer iterations (measured CG 23 vs 34, Gauss–Seidel 22 vs 30 over both wheels).
    a = pressed(track, 3e-3, 2e-3)
    b = a + [20e-6, -0.2e-6, 0.0, 10e-6]  # ≈ one 1 ms step of a hunting wheelset
    element.reset()
    one(element, a)
    warm = one(element, b)
    element.reset()
    cold = one(element, b)
    fresh = one(DetailedElement(1, 1), b)
    assert warm.converged.all() and cold.converged.all()
    for side in (0, 1):
        w = (0, 0, side)
        s = np.linalg.norm(cold.force[w])
        assert rel(warm.force[w], cold.force[w], s) < 1e-4  # measured 3.5e-7
        assert rel(warm.creep_force[w], cold.creep_force[w], s) < 1e-4
        assert warm.power[w] == pytest.approx(cold.power[w], rel=1e-4)
        assert warm.max_pressure[w] == pytest.approx(cold.max_pressure[w], rel=1e-4)  # 1.4e-5
    assert warm.iterations[..., 0].sum() < cold.iterations[..., 0].sum()
    assert warm.iterations[..., 1].sum() < cold.iterations[..., 1].sum()
    # reset forgets the warm start: the same as a new element (same code path, rel 1e-12)
    assert rel(cold.force, fresh.force) < 1e-12
    assert np.array_equal(cold.iterations, fresh.iterations)
    # a jump beyond MATCH_DISTANCE (every patch origin moves > 3 mm laterally) finds no warm
    # start and gives the cold result
    c = pressed(track, 0.0)
    before = np.array([f["lateral"].mean() for s in (0, 1) for f in element.fields(0, 0, s)])
    jumped = one(element, c)
    after = np.array([f["lateral"].mean() for s in (0, 1) for f in element.fields(0, 0, s)])
    assert np.all(np.abs(after - before) > MATCH_DISTANCE)
    element.reset()
    cold_c = one(element, c)
    assert rel(jumped.force, cold_c.force) < 1e-12
    assert np.array_equal(jumped.iterations, cold_c.iterations)


# ------------------------------------------------------------------------ 4. no contact

@pytest.mark.parametrize("case", ["lifted", "lifted_yawed", "off_rail"])
def test_wheel_without_contact(track, element, case):
    # reference: a wheel that does not touch its rail carries nothing (exact zeros) and has
    # nothing to converge. lifted: 1 mm above the touching pose; off_rail: y = 0.3 m, the
    # profiles no longer overlap laterally (contact_patches raises there; the element flags it).
    touching = pressed(track, 0.0, depth=0.0)
    pose = {"lifted": touching + [0.0, 1e-3, 0.0, 0.0],
            "lifted_yawed": pressed(track, 3e-3, 2e-3, depth=-1e-3),
            "off_rail": touching + [0.3, 0.0, 0.0, 0.0]}[case]
    element.reset()
    one(element, pressed(track, 0.0))  # from a loaded state: the old patches must not leak in
    o = one(element, pose)
    assert not o.in_contact.any()
    assert o.converged.all()
    assert np.all(o.patches == 0)
    for a in (o.force, o.creep_force, o.moment, o.power, o.max_pressure, o.normal_force,
              o.iterations):
        assert np.all(a == 0)
    assert element.fields(0, 0, 0) == [] and element.fields(0, 0, 1) == []
    # and back into contact: the cold result (nothing to warm-start from)
    back = one(element, pressed(track, 0.0))
    element.reset()
    cold = one(element, pressed(track, 0.0))
    assert rel(back.force, cold.force) < 1e-12


def test_grid_the_element_cannot_hold_is_flagged(track, element):
    # reference: the element's docstring ("a grid the element cannot hold is a failure"): at
    # y = 0.1 m and the centred touching height the left flange stands in the left rail head
    # (an interpenetration far beyond the element's 128-cell tables) and the right wheel is
    # off its rail: no exception, nothing solved, the left wheel not converged.
    element.reset()
    o = one(element, pressed(track, 0.0, depth=0.0) + [0.1, 0.0, 0.0, 0.0])
    assert not o.in_contact.any() and np.all(o.force == 0.0)
    assert not o.converged[0, 0, 0]
    assert o.converged[0, 0, 1]


def test_lifted_member_does_not_disturb_a_loaded_one(track):
    # reference: a single-member element at the loaded pose (same code, rel 1e-12)
    el = DetailedElement(2, 1)
    poses = np.array([[pressed(track, 0.0, depth=-1e-3)], [pressed(track, 3e-3, 2e-3)]])
    o = el.evaluate(poses, velocity(2), MU)
    single = one(DetailedElement(1, 1), poses[1, 0])
    assert not o.in_contact[0].any() and o.in_contact[1].all() and o.converged.all()
    assert rel(o.force[1], single.force[0]) < 1e-12


# ----------------------------------------------------------------------------- 5. fields

@pytest.mark.parametrize("y, yaw, depth", [(0.0, 0.0, 60e-6), TWO_POINT, (6.5e-3, 0.0, 60e-6)])
def test_fields_are_consistent(track, element, y, yaw, depth):
    # reference: the definitions of the fields (DetailedElement.fields, tangential.py):
    # N = Σ p dA (the solver's own sum: rel 1e-10), p ≥ 0, traction zero outside the contact and
    # |τ| ≤ μp (Coulomb, eq. 41–42) with |τ| = μp where sliding, slip only where p > 0, power
    # density ≥ 0 and zero outside the slip area, Σ τ dA and Σ P_F/A dA = the wheel's creep force
    # and frictional power (rel 1e-10). The 6.5 mm pose has a patch refined across (dy = 0.1875
    # mm): dx, dy come from the grids, not from the element's nominal size.
    element.reset()
    o = one(element, pressed(track, y, yaw, depth))
    assert o.converged.all()
    for side in (0, 1):
        w = (0, 0, side)
        fields = element.fields(0, 0, side)
        assert len(fields) == o.patches[w] > 0
        T, P = np.zeros(3), 0.0
        for f in fields:
            p, tau, slip, pd = f["pressure"], f["traction"], f["slip"], f["power_density"]
            nx, ny = p.shape
            assert f["x"].shape == (nx,) and f["lateral"].shape == (ny,)
            assert tau.shape == (2, nx, ny) and slip.shape == pd.shape == (nx, ny)
            d = f["plane_angle"]
            hx = np.diff(f["x"])
            hy = np.diff(f["lateral"]) / math.cos(d)
            assert np.ptp(hx) < 1e-12 and np.ptp(hy) < 1e-12 and hx[0] > 0 and hy[0] > 0
            dA = hx[0] * hy[0]
            assert np.all(p >= 0.0)
            assert p.sum() * dA == pytest.approx(f["normal_force"], rel=1e-10)
            assert np.all(tau[:, p <= 0.0] == 0.0)
            t = np.hypot(tau[0], tau[1])
            assert np.all(t <= MU * p * (1 + 1e-12) + 1e-9)
            assert np.allclose(t[slip], MU * p[slip], rtol=1e-9, atol=0)
            assert not np.any(slip & (p <= 0.0))
            assert np.all(pd >= 0.0)
            assert np.all(pd[~slip] == 0.0)
            F = tau.sum(axis=(1, 2)) * dA
            T += [F[0], F[1] * math.cos(d), F[1] * math.sin(d)]
            P += pd.sum() * dA
        N = sum(f["normal_force"] for f in fields)
        assert N == pytest.approx(o.normal_force[w], rel=1e-12)
        assert rel(T, o.creep_force[w]) < 1e-10
        assert o.power[w] > 0.0
        # the recorded power density integrates to the wheel's frictional power
        assert P == pytest.approx(o.power[w], rel=1e-10), (
            f"side {side}: Σ power_density·dA = {P} W, element power = {o.power[w]} W")


@pytest.mark.parametrize("y, yaw, depth", [(0.0, 0.0, 60e-6), (3e-3, 2e-3, 60e-6), TWO_POINT,
                                           (6.5e-3, 0.0, 60e-6), (4.9e-3, 0.0, 40e-6),
                                           (5e-3, 2e-3, 50e-6)])
def test_patch_grids_contain_their_contact(track, element, y, yaw, depth):
    # reference: a patch grid covers the patch's interpenetration region plus a margin of at
    # least two cells on every side (gap.contact_patches, _geometry_kernels.wheel_patches), and
    # the elastic contact lies inside the interpenetration region (p > 0 needs gap < approach,
    # the half-space displacement being ≥ 0), so the border rows and columns carry no pressure
    # (solve_normal warns otherwise: "the pressure outside it is missing"). The last two poses
    # are two-point contacts (tread + flange root) of the left wheel.
    element.reset()
    o = one(element, pressed(track, y, yaw, depth))
    assert o.converged.all()
    for side in (0, 1):
        for k, f in enumerate(element.fields(0, 0, side)):
            p = f["pressure"]
            border = np.concatenate([p[0], p[-1], p[:, 0], p[:, -1]])
            on_border = float(border.sum() * np.diff(f["x"])[0]
                              * np.diff(f["lateral"])[0] / math.cos(f["plane_angle"]))
            peak = float(border.max())
            assert peak == 0.0, (
                f"side {side} patch {k} {p.shape}: {on_border:.0f} N of {f['normal_force']:.0f} N "
                f"on the border cells, peak there {peak / 1e6:.0f} MPa")


def test_normal_force_grows_with_the_press(track):
    # reference: for rigid bodies on elastic half-spaces the normal force grows monotonically
    # and continuously with the approach (Hertz: N ∝ δ^1.5, i.e. +2.5 % per µm at 60 µm).
    # 21 members, the wheelset at y = 5.15 mm (tread and flange root about to merge on the left
    # wheel) pressed in by 60 … 80 µm in 1 µm steps: each step raises N by 0–5 %, except the one
    # step where the two patches merge into one. There the paper's method changes model: two
    # patches are two planes solved apart (their elastic interaction left out), one patch is one
    # plane through the chord P_L P_R (Fig. 7). That step may change N by at most 10 %
    # (measured −7 %: the interaction the separate solves leave out), a documented limitation.
    depths = np.arange(60e-6, 80.5e-6, 1e-6)
    poses = np.array([[pressed(track, 5.15e-3, 0.0, d)] for d in depths])
    el = DetailedElement(len(depths), 1)
    o = el.evaluate(poses, velocity(len(depths)), MU)
    assert o.converged.all()
    for side in (0, 1):
        N = o.normal_force[:, 0, side]
        ratio = N[1:] / N[:-1]
        merge = o.patches[1:, 0, side] != o.patches[:-1, 0, side]
        bad = np.flatnonzero(np.where(merge, np.abs(ratio - 1.0) > 0.10, (ratio < 1.0) | (ratio > 1.05)))
        assert bad.size == 0, "side %d: " % side + "; ".join(
            f"{depths[i] * 1e6:.0f} → {depths[i + 1] * 1e6:.0f} µm: N {N[i] / 1e3:.1f} → "
            f"{N[i + 1] / 1e3:.1f} kN ({o.patches[i, 0, side]} → {o.patches[i + 1, 0, side]} "
            f"patches)" for i in bad)
    assert np.count_nonzero(o.patches[1:, 0, 0] != o.patches[:-1, 0, 0]) == 1  # the merge is in range


# ----------------------------------------------------------- 6. batch independence, inputs

def test_batch_members_are_independent(track):
    # reference: each (member, wheelset) evaluated alone in a (1, 1) element — the same
    # per-wheel code on other threads, so 1e-12 relative (measured: bit-identical). Different
    # poses (one refined across, one two-point), speeds and a per-member μ.
    poses = np.array([[pressed(track, 0.0), pressed(track, 3e-3, 2e-3)],
                      [pressed(track, -2e-3, -1e-3), pressed(track, *TWO_POINT)],
                      [pressed(track, 6.5e-3), pressed(track, -4e-3, 0.5e-3, 40e-6)]])
    vel = velocity(3, 2)
    vel[1, :, 0] = 30.0
    vel[1, :, 5] = 30.0 / 0.46
    vel[2, 1, 4] = 0.02
    mu = np.array([0.3, 0.2, 0.4])
    batch = DetailedElement(3, 2)
    singles = [[DetailedElement(1, 1) for _ in range(2)] for _ in range(3)]
    for _step in range(2):  # cold, then warm from the same previous call
        ob = batch.evaluate(poses, vel, mu)
        for i in range(3):
            for j in range(2):
                el = singles[i][j]
                os_ = el.evaluate(poses[i, j].reshape(1, 1, 4), vel[i, j].reshape(1, 1, 6), mu[i])
                for name in ("force", "creep_force", "moment", "reference", "power",
                             "max_pressure", "normal_force"):
                    a, b = getattr(ob, name)[i, j], getattr(os_, name)[0, 0]
                    assert rel(a, b, max(np.abs(b).max(), 1e-300)) < 1e-12, (name, i, j)
                for name in ("patches", "converged", "in_contact", "iterations"):
                    assert np.array_equal(getattr(ob, name)[i, j], getattr(os_, name)[0, 0])
                for side in (0, 1):
                    fb, fs = batch.fields(i, j, side), el.fields(0, 0, side)
                    assert len(fb) == len(fs) > 0
                    for a, b in zip(fb, fs):
                        assert rel(a["pressure"], b["pressure"]) < 1e-12
                        assert rel(a["traction"], b["traction"]) < 1e-12
    assert ob.converged.all()
    assert (ob.patches[1, 1] == [2, 1]).all()  # the two-point wheel is in the batch


def test_bad_input(track, element):
    pose = pressed(track, 0.0).reshape(1, 1, 4)
    vel = velocity()
    with pytest.raises(ValueError, match="pose"):
        element.evaluate(pose.reshape(1, 4), vel, MU)
    with pytest.raises(ValueError, match="pose"):
        element.evaluate(np.zeros((1, 2, 4)), vel, MU)
    with pytest.raises(ValueError, match="pose"):
        element.evaluate(pose * np.nan, vel, MU)
    with pytest.raises(ValueError, match="velocity"):
        element.evaluate(pose, np.zeros((1, 1, 5)), MU)
    for v0 in (0.0, -V):
        bad = vel.copy()
        bad[..., 0] = v0
        with pytest.raises(ValueError, match="velocity"):
            element.evaluate(pose, bad, MU)
    for mu in (0.0, -0.1):
        with pytest.raises(ValueError, match="mu"):
            element.evaluate(pose, vel, mu)
    with pytest.raises(ValueError, match="mu"):
        DetailedElement(2, 1).evaluate(np.repeat(pose, 2, axis=0), velocity(2), [0.3, 0.0])
    with pytest.raises(ValueError, match="n_wheelsets"):
        DetailedElement(1, 0)
    with pytest.raises(ValueError, match="grid"):
        DetailedElement(1, 1, grid=1e-2)
