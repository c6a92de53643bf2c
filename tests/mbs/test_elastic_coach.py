"""Elastic wheelsets coupled into the coach (issue #16, on the simple track): the MODAL body of
`rail_env.mbs.bodies` against the validated `ElasticWheelset` module, energy, statics, and the
rigid limit of a stiffened wheelset.

References: the kernel forms of `ElasticWheelset` (themselves checked against a brute-force
material-coordinate simulation in test_elastic_wheelset.py); virtual work (a body's generalised
forces are the transpose of its coupling-point velocities); the Jacobi integral of the modes at
constant spin (gyroscopic=False, no damping or friction); beam theory for the sign of the rims'
roll (paper Fig. 11: outward); and the rigid model itself as the E → ∞ limit.
"""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rail_env.mbs.bodies import _rim, apply_wheel_wrench, elastic_forces, wheel_frame
from rail_env.mbs.dynamics import step
from rail_env.mbs.elastic_wheelset import ElasticWheelset
from rail_env.mbs.model import build_model, static_state
from rail_env.mbs.parameters import VehicleParameters, passive_hunting_parameters
from rail_env.mbs.simulation import dominant_frequency


@pytest.fixture(scope="module")
def wheelset():
    return ElasticWheelset.default()


@pytest.fixture(scope="module")
def elastic(wheelset):
    """The reference coach with elastic wheelsets (modes to 500 Hz), dt = 0.5 ms."""
    return build_model(VehicleParameters(), dt=5e-4, wheelsets="elastic", elastic_wheelset=wheelset)


def _random_state(model, rng, spin=80.0):
    a = model.arrays
    y = static_state(model, 1, speed=spin * model.rolling_radius).y[0]
    m0, nm = a.ws_mdof[0], model.elastic_wheelset.n_modes
    y[m0:m0 + nm] = rng.normal(0.0, 1e-3, nm)
    y[a.n_q + m0:a.n_q + m0 + nm] = rng.normal(0.0, 0.3, nm)
    return y[:a.n_q].copy(), y[a.n_q:2 * a.n_q].copy()


def test_modal_forces_are_the_elastic_wheelset_kernel(elastic):
    """The MODAL body's own forces (elasticity, damping, spin terms) equal
    `ElasticWheelset.acceleration` without coupling forces, spin acceleration included."""
    a, ews = elastic.arrays, elastic.elastic_wheelset
    q, v = _random_state(elastic, np.random.default_rng(1))
    d, m0, nm = a.ws_dof[0], a.ws_mdof[0], ews.n_modes
    Q = np.zeros(a.n_q)
    Q[d + 4] = 300.0  # a spin torque [N m]: χ̈ = Q / I_yy
    elastic_forces(a, q, v, Q)
    chidd = 300.0 * a.minv[d + 4]
    ref = ews.acceleration(q[m0:m0 + nm][None], v[m0:m0 + nm][None], v[d + 4], chidd,
                           np.zeros((1, ews.n_coupling, 3)))[0]
    np.testing.assert_allclose(Q[m0:m0 + nm], ref, rtol=1e-10, atol=1e-9 * np.abs(ref).max())


def test_rim_motion_is_the_coupling_kinematics(elastic):
    """The contact node's deformation and particle velocity equal `ElasticWheelset.kinematics`
    (eq. 24–26), its roll the rim-roll coupling coordinate."""
    a, ews = elastic.arrays, elastic.elastic_wheelset
    q, v = _random_state(elastic, np.random.default_rng(2))
    m0, nm = a.ws_mdof[0], ews.n_modes
    chid = v[a.ws_dof[0] + 4]
    w, wdot = ews.kinematics(q[m0:m0 + nm], v[m0:m0 + nm], chid)
    roll = ews.coupling_matrix[[ews.coupling_coordinates.index(f"wheel_rail_{s}.roll") for s in ("left", "right")]]
    for s in range(2):
        (wx, wy, wz, rx, _), (vx, vy, vz, vrx, _) = _rim(a, q, v, 0, s)
        np.testing.assert_allclose([wx, wy, wz], w[0, s], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose([vx, vy, vz], wdot[0, s], rtol=1e-12, atol=1e-15)
        assert rx == pytest.approx(roll[s] @ q[m0:m0 + nm], rel=1e-12)


def test_wheel_wrench_is_the_transpose_of_the_wheel_frame_motion(elastic):
    """Virtual work: for any modal velocity, the power of a wrench on the wheel frame (force at
    the centre's velocity plus moment about the centre times the angular velocity) equals the
    power of the generalised forces `apply_wheel_wrench` puts on the modes."""
    a = elastic.arrays
    rng = np.random.default_rng(3)
    nm, m0 = elastic.elastic_wheelset.n_modes, a.ws_mdof[0]
    for s in range(2):
        q, v = np.zeros(a.n_q), np.zeros(a.n_q)
        v[m0:m0 + nm] = rng.normal(size=nm)
        (_, (xd, yd, zd, rd, _, wd)) = wheel_frame(a, q, v, 0, s)
        F, M = rng.normal(size=3) * 1e4, rng.normal(size=3) * 1e3
        Q = np.zeros(a.n_q)
        apply_wheel_wrench(a, Q, 0, s, 0.0, 0.0, 0.0, *F, *M)
        power_frame = F @ [xd, yd, zd] + M[0] * rd + M[2] * wd
        assert Q[m0:m0 + nm] @ v[m0:m0 + nm] == pytest.approx(power_frame, rel=1e-10)


def test_energy_is_conserved_without_damping_and_friction(wheelset):
    """Undamped, frictionless coach with undamped elastic wheelsets, spin inertia terms off
    (gyroscopic=False), analytic coned-tread contact (an exact potential): the energy of the
    rigid bodies plus the modes' Jacobi integral (and the static correction's ½ c N²) stays
    within 1e-3 of the kick's over 1 s (measured 5.4e-5; 5.5e-4 without the static correction,
    the same at dt/2, so not integration error)."""
    from tests.mbs.test_energy import kick_energy_drift, undamped  # the rigid coach's energy test, same kick

    ews = dataclasses.replace(wheelset, gyroscopic=False, damping_ratio=0.0)
    kick, drift = kick_energy_drift(undamped("synthetic", wheelsets="elastic", elastic_wheelset=ews), 20, 200)
    assert kick > 10.0
    assert drift < 1e-3 * kick


def test_static_state_is_in_equilibrium_with_the_rims_inclined_outwards(elastic):
    """static_state settles the modes under the wheel loads and the bearings' preload: running
    centred at 200 km/h they move by < 2 % of their deflection in 0.4 s. The rims incline
    outwards (Fig. 11) by the axle's bending under the outboard journals. Beam theory: between
    the wheels the moment is M = F_b (y_journal − y_tape), so the slope at the wheel is
    M L/(E I) over the axle body's flexible length L (centre to wheel hub, less the brake-disc
    hub; hubs taken as rigid) with I = π r⁴/4 of the axle body; within 10 % (the hubs, the
    conical steps and the web's own bending)."""
    from rail_env.fem.wheelset_geometry import WheelsetDimensions

    a, ews = elastic.arrays, elastic.elastic_wheelset
    s = static_state(elastic, 1, speed=200 / 3.6)
    m0, nm = a.ws_mdof[0], ews.n_modes
    q0 = s.y[0, m0:m0 + nm].copy()
    step(elastic, s, n_sub=800)
    assert np.max(np.abs(s.y[0, m0:m0 + nm] - q0)) < 0.02 * np.max(np.abs(q0))
    incl = ews.tread_rotation(q0)[0]
    d = WheelsetDimensions()
    fb = elastic.static_wheel_load - 0.5 * elastic.parameters.wheelset_mass * 9.81
    moment = fb * (d.journal_centre - 750.0) * 1e-3  # tape circle at ±750 mm
    length = (d.hub_centre - 0.5 * d.hub_length - d.disc_hub_length) * 1e-3
    slope = moment * length / (210e9 * np.pi * (d.axle_body_radius * 1e-3) ** 4 / 4)
    assert np.all(incl > 0)
    np.testing.assert_allclose(incl, slope, rtol=0.1)


def test_static_correction_makes_the_static_deflection_independent_of_the_cut_off(wheelset):
    """Issue #16: the residual flexibility of the truncated modes (series compliance at the
    contact plus the other loads' static share) makes the quasi-static deflection exact for any
    cut-off. The vertical wheel deformation at the contact that simulate reports moves by 0.17 µm
    (of 16 µm) over 250 / 500 / 1000 Hz bases. The static height of the wheelset's mean axis: without
    the correction it moves by 7.5 µm, with it by 0.8 µm, and by < 0.1 µm from 500 to 1000 Hz
    (measured 0.02 µm; what remains at 250 Hz is the bearings' and the lateral loads' share)."""
    import rail_env

    heights = {}
    for corrected in (False, True):
        for f, dt in ((250.0, 5e-4), (500.0, 5e-4), (1000.0, 2.5e-4)):
            m = build_model(dt=dt, wheelsets="elastic", elastic_wheelset=wheelset, wheelset_max_frequency=f,
                            static_correction=corrected)
            heights[corrected, f] = static_state(m, 1, speed=200 / 3.6).y[0, m.dof_index("wheelset0", "z")]
            if corrected:  # the reported deformation at the contact, modes plus correction
                res = rail_env.simulate("centred", speed_kmh=200.0, duration=0.02, model_obj=m)
                heights["w", f] = res.wheel_deformation[-1, 0, 0, 2]
    spread = {c: np.ptp([heights[c, f] for f in (250.0, 500.0, 1000.0)]) for c in (False, True, "w")}
    assert spread[False] > 3e-6 and spread[True] < 0.15 * spread[False], spread
    assert abs(heights[True, 500.0] - heights[True, 1000.0]) < 1e-7
    assert spread["w"] < 0.5e-6, spread  # measured 0.17 µm of 16 µm


def _hunting(model, T=4.0):
    s = static_state(model, 1, speed=410 / 3.6, lateral=5e-3)
    iy = model.dof_index("wheelset0", "y")
    n = max(1, int(round(0.005 / model.dt)))
    t, y = [], []
    for _ in range(int(T / 0.005)):
        step(model, s, n_sub=n)
        t.append(s.t[0])
        y.append(s.y[0, iy])
    assert not s.diverged[0], s.reasons()
    t, y = np.array(t), np.array(y)
    late = t > T / 2
    return 0.5 * np.ptp(y[late]), dominant_frequency(t[late], y[late])


def test_stiffened_elastic_wheelsets_reproduce_the_rigid_limit_cycle(wheelset):
    """E × 1000 (frequencies × √1000, same shapes: K ∝ E): the 410 km/h limit cycle of the passive
    coach equals the rigid model's, amplitude within 2 %, frequency within 1 % (issue #16; measured
    0.14 % and < 0.01 %). dt = 25 µs resolves the stiffened 11.8 kHz mode under RK4."""
    ews = wheelset.cut_off(500.0)
    b = ews.basis
    stiff = dataclasses.replace(ews, basis=dataclasses.replace(b, frequencies=b.frequencies * np.sqrt(1e3),
                                                               E=b.E * 1e3, max_frequency=b.max_frequency * 40))
    p = passive_hunting_parameters()
    a_r, f_r = _hunting(build_model(p, dt=2.5e-5))
    a_e, f_e = _hunting(build_model(p, dt=2.5e-5, wheelsets="elastic", elastic_wheelset=stiff,
                                    wheelset_max_frequency=stiff.basis.max_frequency))
    assert abs(a_e / a_r - 1) < 0.02 and abs(f_e / f_r - 1) < 0.01, (a_e, a_r, f_e, f_r)


def test_elastic_wheelsets_widen_the_limit_cycle_at_410(wheelset):
    """Paper Fig. 15: with elastic wheelsets the limit cycle is wider than the rigid one (measured
    9.8 mm against 7.4 mm, 5.68 against 5.90 Hz). The elastic result is converged in dt: 0.5 ms
    and 0.125 ms agree within 0.5 % in amplitude and frequency (measured 0.04 % and 0.01 %)."""
    p = passive_hunting_parameters()
    a_r, f_r = _hunting(build_model(p, dt=5e-4))
    a_5, f_5 = _hunting(build_model(p, dt=5e-4, wheelsets="elastic", elastic_wheelset=wheelset))
    a_25, f_25 = _hunting(build_model(p, dt=1.25e-4, wheelsets="elastic", elastic_wheelset=wheelset,
                                      wheelset_max_frequency=500.0))
    assert a_5 > 1.15 * a_r
    assert abs(a_5 / a_25 - 1) < 5e-3 and abs(f_5 / f_25 - 1) < 5e-3, (a_5, a_25, f_5, f_25)


@pytest.mark.parametrize("kwargs, match", [
    (dict(dt=5e-4, static_correction="yes"), "static_correction"),
    (dict(dt=1e-3, wheelset_max_frequency=1000.0), "wheelset_max_frequency"),
    (dict(dt=5e-4, wheelset_max_frequency=20.0), "wheelset_max_frequency"),
    (dict(dt=5e-4, wheelset_max_frequency=9000.0), "wheelset_max_frequency"),
    (dict(dt=5e-4, elastic_wheelset="steel"), "elastic_wheelset"),
])
def test_bad_elastic_options_name_the_parameter(wheelset, kwargs, match):
    kw = {"elastic_wheelset": wheelset, **kwargs}
    with pytest.raises(ValueError, match=match):
        build_model(wheelsets="elastic", **kw)


def test_elastic_options_need_elastic_wheelsets(wheelset):
    with pytest.raises(ValueError, match="wheelset_max_frequency"):
        build_model(wheelset_max_frequency=300.0)
    with pytest.raises(ValueError, match="wheelsets"):
        build_model(wheelsets="flexible")


def test_simulate_runs_elastic_wheelsets_and_reports_their_deformation(wheelset):
    """simulate(..., wheelsets="elastic"): the rigid model's fields plus the wheels' deformation
    at the contacts (modes plus static correction) and the modal energies; centred at 200 km/h
    the contact node sits 16 µm below the mean axis (the modes alone: 36 µm; the axle's bending
    under the outboard journals pulls it down, the wheel's own load pushes it up) and the wheel
    loads stay the static ones."""
    import rail_env

    res = rail_env.simulate("centred", speed_kmh=200.0, duration=0.3, wheelsets="elastic",
                            elastic_wheelset=wheelset)
    assert res.wheel_deformation.shape == (res.t.size, 4, 2, 3) and res.modal_energy.shape == (res.t.size, 4)
    wz = res.wheel_deformation[-1, :, :, 2]
    assert np.all((wz < -12e-6) & (wz > -20e-6))  # measured −15.1 … −16.1 µm
    np.testing.assert_allclose(res.normal_force[-1], res.info["model"].static_wheel_load, rtol=2e-3)
    assert np.all(res.modal_energy > 0)
    rigid = rail_env.simulate("centred", speed_kmh=200.0, duration=0.1)
    assert rigid.wheel_deformation is None and rigid.modal_energy is None


def test_rim_section_motion_is_the_modes_at_the_actual_contact_position(wheelset):
    """`wheel_frame` moves the profile as the rim section at the tape-circle node moves: u_c plus
    the rim roll and yaw about the node. Against the modes evaluated at the contact's actual
    position on the running surface (`ElasticWheelset.tread_coupling`, 0.71–0.78 m from the
    centre: flange root to field side), the lateral and vertical shapes of the 500 Hz basis agree
    within 0.5 % (measured 0.1 % / 0.3 %), and the static deflection within 0.05 µm."""
    ews = wheelset.cut_off(500.0)
    names = ews.coupling_coordinates
    node = ews.coupling_matrix[[names.index(f"wheel_rail_left.{c}") for c in ("y", "z", "roll")]]
    rc, bc = -ews.coupling_positions[0][2], abs(ews.coupling_positions[0][1])
    _, dist, rad = ews.running_surfaces[0]
    m = build_model(dt=5e-4, wheelsets="elastic", elastic_wheelset=ews)
    s = static_state(m, 1, speed=200 / 3.6)
    q = s.y[0, m.arrays.ws_mdof[0]:m.arrays.ws_mdof[0] + ews.n_modes]
    for d in np.linspace(0.71, 0.78, 8):
        true = ews.tread_coupling(0, d)[1:3]
        dy, dz = d - bc, -(np.interp(d, dist, rad) - rc)
        rim = np.array([node[0] - node[2] * dz, node[1] + node[2] * dy])
        err = np.abs(true - rim).max(axis=1) / np.abs(true).max(axis=1)
        assert np.all(err < 5e-3), (d, err)
        assert np.all(np.abs((true - rim) @ q) < 5e-8)


def _centroid(patch) -> float:
    p = patch["pressure"] if isinstance(patch, dict) else patch.pressure
    y = patch["lateral"] if isinstance(patch, dict) else patch.lateral
    return float((p.sum(axis=0) * y).sum() / p.sum())


def test_detailed_contact_sees_the_rims_roll_and_moves_the_pressure_to_the_field_side(elastic, coach):
    """Paper Fig. 10: in centred running the wheels' deformation under load — the rims' outward
    roll (0.6 mrad) and the contact node's inward shift (0.3 mm), each moving it part of the way —
    moves the pressure of the detailed contact towards the field side (measured: centroid
    750.2 → 752.7 mm from the centre, 751.0 with the roll alone, 751.8 with the shift alone; peak
    pressure 777 → 663 MPa). The detailed element gets each wheel's own profile
    frame (`wheel_rail_detailed.pose_velocity`, per wheel)."""
    from rail_env.mbs.forces.wheel_rail_detailed import evaluate_detailed

    out = {}
    for name, m in (("rigid", coach), ("elastic", elastic)):
        s = static_state(m, 1, speed=200 / 3.6)
        _, _, _, pmax, fields = evaluate_detailed(m, s.y[0], 200 / 3.6)
        out[name] = ([_centroid(max(fields[(0, k)], key=lambda p: (p["pressure"] if isinstance(p, dict)
                                                                   else p.pressure).sum()))
                      for k in (0, 1)], pmax[0])
    (cr, pr), (ce, pe) = out["rigid"], out["elastic"]
    assert ce[0] - cr[0] > 1e-3 and cr[1] - ce[1] > 1e-3  # left: +y is the field side; right: −y
    assert np.all(pe < 0.95 * pr)


def test_detailed_contact_on_elastic_wheelsets_is_integrated_stably(wheelset):
    """The multirate scheme on elastic wheelsets: the detailed contact gets the same static
    correction as the fast element, under the fast element's current loads
    (`wheel_rail_detailed.static_correction_pose`), so that the held difference has no stiffness
    of its own. (With the static share only, the wheel loads swung to 0 and 156 kN within 30 ms.)
    Centred at 200 km/h the loads settle at the static wheel load (measured within 0.8 % after
    30 ms), and a solve every 2 ms is within 0.5 % of a solve at every RK stage at 20 ms (measured
    0.08 %)."""
    import rail_env

    kw = dict(speed_kmh=200.0, wheelsets="elastic", contact="detailed", elastic_wheelset=wheelset)
    res = rail_env.simulate("centred", duration=0.1, output_interval=5e-3, **kw)
    q0 = res.info["model"].static_wheel_load
    assert res.converged.all() and not res.diverged
    np.testing.assert_allclose(res.normal_force[res.t > 0.03], q0, rtol=0.015)
    ref = rail_env.simulate("centred", duration=0.02, output_interval=5e-3, detailed_every=0, **kw)
    i = int(np.argmin(np.abs(res.t - ref.t[-1])))  # the same instant, 20 ms
    np.testing.assert_allclose(res.normal_force[i], ref.normal_force[-1], rtol=5e-3)


@settings(max_examples=12, deadline=None, derandomize=True)
@given(speed=st.floats(10.0, 410.0), kick=st.floats(-9e-3, 9e-3), yaw=st.floats(-3e-3, 3e-3),
       mu=st.floats(0.05, 0.6))
def test_any_start_runs_finite_or_is_flagged(elastic, speed, kick, yaw, mu):
    """Property: from any kick, yaw, speed and μ in these ranges the elastic-wheelset coach
    integrates 0.1 s to finite states, or flags the member (derailed / diverged), never NaN."""
    s = static_state(elastic, 1, speed=speed / 3.6, lateral=kick, yaw=yaw, mu=mu)
    out = step(elastic, s, n_sub=200)
    assert s.derailed[0] or s.diverged[0] or (np.all(np.isfinite(s.y)) and np.all(np.isfinite(out.wheel)))
