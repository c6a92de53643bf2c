"""The elastic ring track coupled into the coach (issue #16): the RING body of `rail_env.mbs.bodies`
and `rail_env.mbs.track.coupling` over the kept block modes of `rail_env.mbs.track.modal`.

References: the assembled track's static compliance (`ElasticTrack.static_state`, block solves of
K q = Q, the validated module of test_track.py) for the static deflection under the wheel loads;
the paper's eq. 44 (sleeper-passing frequency v/Δx_S: 92.6 Hz at 200 km/h) and Fig. 9 (F3 ripple
about the static load, "quite small"); virtual work (the modal loads are the transpose of the
crown motion); the energy balance of a moving load (the work of the drive that holds the speed,
∂E/∂s · V); convergence in dt and in the mode cut-off.
"""

import dataclasses

import numpy as np
import pytest

from rail_env import simulate
from rail_env.mbs.bodies import ring_scratch
from rail_env.mbs.dynamics import step
from rail_env.mbs.forces.wheel_rail import N_OUT, O_FX, O_FZ, O_YC, generalised_forces
from rail_env.mbs.model import build_model, static_state
from rail_env.mbs.parameters import passive_hunting_parameters
from rail_env.mbs.rhs import energy
from rail_env.mbs.simulation import _track_deformation, dominant_frequency
from rail_env.mbs.track import ElasticTrackParameters, elastic_track
from rail_env.mbs.track.coupling import ring_apply, ring_heads, ring_load, ring_prepare
from rail_env.mbs.track.modal import modal_track


@pytest.fixture(scope="module")
def track():
    return elastic_track()


@pytest.fixture(scope="module")
def ring(track):
    """The reference coach (rigid wheelsets) on the elastic ring track, dt = 0.5 ms (track modes
    below 637 Hz)."""
    return build_model(track_model="elastic", elastic_track=track)


def _centred(model, speed_kmh=200.0, duration=0.5):
    return simulate("centred", speed_kmh=speed_kmh, duration=duration, model_obj=model, output_interval=5e-4)


def _ripple(res, t0=0.2):
    """(mean, standard deviation) [N] of the front left wheel's F3 after t0 [s]."""
    f3 = res.contact_force[res.t > t0, 0, 0, 2]
    return float(f3.mean()), float(f3.std())


def test_modal_reduction_keeps_the_static_compliance(track):
    """Kept modes plus the residual flexibility give the assembled track's static compliance at
    the crown for any cut-off — between the bay's tabulation points too (x = Δx_S/48)."""
    x = 5 * 0.6 + 0.0125
    for fmax in (300.0, 637.0):
        mt = modal_track(track, fmax)
        for c in range(4):
            e = np.eye(4)[c]
            full = track.static_state([x], [0], [e]) @ track.load_vector(x, 0, e)
            modal = np.sum(mt.modal_load([x], [0], [e]) ** 2 / mt.omega ** 2)
            assert modal + mt.residual_at(x, 0)[c, c] == pytest.approx(full, rel=1e-3)
        assert np.all(np.linalg.eigvalsh(mt.residual[:, 0]) > 0.0)  # the cut modes only add compliance


def test_reductions_are_reused_per_track_object(track):
    """`modal_track` and `ModalTrack.cross_residual` keep their last results per track object, so
    repeated `simulate` calls (the default track is built once per process) skip the ≈ 2 s of
    reduction: the same object back for the same inputs, a new one for another cut-off or track,
    and a copy of the cross residual that a caller may change."""
    a = modal_track(track, 300.0)
    assert modal_track(track, 300.0) is a
    assert modal_track(track, 400.0) is not a
    other = elastic_track()
    assert modal_track(other, 300.0) is not a
    np.testing.assert_array_equal(modal_track(other, 300.0).omega, a.omega)
    assert modal_track() is modal_track()
    load = [[0.0, 0.0, -60e3, 0.0]] * 2
    c = a.cross_residual([0.0, 2.5], [0, 0], load)
    c[:] = 0.0
    assert np.abs(a.cross_residual([0.0, 2.5], [0, 0], load)).max() > 0.0
    with pytest.raises(ValueError, match="track_max_frequency"):
        modal_track(track, np.array([300.0, 400.0]))


def test_coach_static_deflection_over_the_bay_is_the_assembled_tracks(track):
    """The coach's eight static wheel loads moved together along one sleeper bay (between the
    tabulation samples): the rails' deflection under each wheel — kept modes, plus the wheel's
    own residual flexibility, plus the other wheels' loads through the cut modes
    (`ModalTrack.cross_residual`, the model's table) — is the assembled track's static response
    (K q = Q) within 1e-3, and its variation over the bay, which excites the sleeper-passing
    ripple, within 1 %, at 300 Hz and at the default cut-off. (Without the cross term, measured:
    the variation errs by −2.5 / +5.0 / −0.7 / −7.4 % at 300 / 637 / 800 / 1000 Hz, the mean by
    up to 1.5 %.)"""
    from rail_env.mbs.track.coupling import cross_residual_at

    ez = np.array([0.0, 0.0, 1.0, 0.0])
    for fmax in (300.0, None):
        m = build_model(track_model="elastic", elastic_track=track, track_max_frequency=fmax)
        mt, a = m.elastic_track, m.arrays
        W = m.static_wheel_load
        rails = np.tile([0, 1], 4)
        full, model = [], []
        for s in np.arange(10) * 0.06 + 0.6 / 48:
            xs = np.repeat(a.rt_x0 + s, 2)
            ld = np.tile(-W * ez, (8, 1))
            u = track.static_state(xs, rails, ld)
            q = mt.static_modes(xs, rails, ld)
            xr = cross_residual_at(a, s)
            for c, (x, r) in enumerate(zip(xs, rails)):
                full.append(track.load_vector(x, int(r), ez) @ u)
                model.append(mt.modal_load([x], [r], [ez]) @ q - W * mt.residual_at(x, int(r))[2, 2]
                             + xr[c // 2, r, 2])
        full, model = np.array(full).reshape(10, 8), np.array(model).reshape(10, 8)
        np.testing.assert_allclose(model, full, rtol=1e-3)
        np.testing.assert_allclose(np.ptp(model, axis=0), np.ptp(full, axis=0), rtol=0.01)


def test_ring_loads_are_the_transpose_of_the_head_motion(ring):
    """Virtual work: the modal forces of a crown load F are h(x)ᵀ F, so Qᵀ q̇ = F · (crown
    velocity) for any modal velocities."""
    a = ring.arrays
    rng = np.random.default_rng(3)
    q = np.zeros(a.n_q)
    q[a.rt_dof] = 1.234  # the distance travelled
    v = np.zeros(a.n_q)
    v[a.rt_dof + 1:] = rng.normal(0.0, 1.0, ring.elastic_track.n_modes)
    rs = ring_scratch(a)
    ring_prepare(a, q, v, rs)
    F = np.array([1.0e3, -2.0e3, 5.0e4, 30.0])
    Y = np.concatenate([q, v, np.zeros(ring.n_y - 2 * a.n_q)])[None]
    d, w = np.zeros((1, 4, 2, 4)), np.zeros((1, 4, 2, 4))
    ring_heads(a, Y, d, w)
    ring_prepare(a, q, v, rs)
    ring_load(a, rs, 2, 1, *F)
    Q = np.zeros(a.n_q)
    ring_apply(a, rs, q, Q)
    assert Q @ v == pytest.approx(F @ w[0, 2, 1], rel=1e-10)


def _single_wheelset(track, fmax=None):
    return build_model(vehicle="wheelset", track_model="elastic", elastic_track=track, track_max_frequency=fmax)


def test_static_wheel_load_deflects_the_rail_by_the_static_receptance(track):
    """A wheelset at rest on the ring (its weight plus a dead load, 2 × 56 kN): the rails' vertical
    deflection under the wheels — kept modes plus the static correction at the contacts — is the
    assembled track's static response to the same loads (K q = Q), for two cut-offs."""
    for fmax in (300.0, None):
        m = _single_wheelset(track, fmax)
        a = m.arrays
        s = static_state(m, 1, speed=1.0)
        W = np.zeros((1, 1, 2, N_OUT))
        generalised_forces(a, s.y, s.speed, s.mu, np.zeros((1, a.n_q)), W)
        assert W[0, 0, :, O_FZ].sum() == pytest.approx(2 * m.static_wheel_load, rel=1e-6)
        rail = _track_deformation(m, s.y, W)["rail_deformation"]
        x = a.rt_x0[0] + s.y[0, a.rt_dof]
        lever = W[0, 0, :, O_YC] - a.rt_crown
        loads = np.concatenate([-W[0, 0, :, O_FX:O_FZ + 1], (-lever * W[0, 0, :, O_FZ])[:, None]], axis=1)
        q_full = track.static_state([x, x], [0, 1], loads)
        head, _ = track.rail_head(q_full[None], np.zeros((1, track.n_dof)), [[x, x]], [0, 1])
        full_z = head[0, :, 2] + head[0, :, 3] * lever  # at the contact point on the head
        np.testing.assert_allclose(rail[0, 0, :, 2], full_z, rtol=5e-3)
        assert -full_z[0] == pytest.approx(7.0e-9 * 56e3, rel=0.1)  # ≈ the point compliance × load


def test_vertical_force_ripple_at_the_sleeper_passing_frequency(ring):
    """Paper eq. 44 and Fig. 9: centred running at 200 km/h, the vertical force of the front wheel
    oscillates at v/Δx_S = 92.6 Hz about the static wheel load, by a few per cent."""
    res = _centred(ring)
    mean, std = _ripple(res)
    sel = res.t > 0.2
    f = dominant_frequency(res.t[sel], res.contact_force[sel, 0, 0, 2])
    assert f == pytest.approx(200 / 3.6 / 0.6, rel=0.01)
    assert mean == pytest.approx(ring.static_wheel_load, rel=0.01)
    assert 0.002 * mean < std < 0.05 * mean
    assert not res.diverged


def test_ripple_converges_in_dt(track, ring):
    """The ripple at dt = 0.5 ms (the default) against 0.25 ms, the same modes (below 637 Hz):
    within 2 %."""
    fine = build_model(track_model="elastic", elastic_track=track, dt=2.5e-4,
                       track_max_frequency=ring.elastic_track.max_frequency)
    m0, s0 = _ripple(_centred(ring, duration=0.4))
    m1, s1 = _ripple(_centred(fine, duration=0.4))
    assert s0 == pytest.approx(s1, rel=0.02)
    assert m0 == pytest.approx(m1, rel=1e-3)


def test_ripple_converges_in_the_mode_cut_off(track, ring):
    """Issue #16: the vertical force ripple at 200 km/h changes by less than 5 % between the
    default cut-off (637 Hz at dt = 0.5 ms) and the next one up (800 Hz, dt = 0.375 ms), and lies
    within 2 % of the 2 kHz one (dt = 0.15 ms). The ripple is the sleeper-passing fundamental
    (92.6 Hz; the harmonics are < 3 % of it), excited by the static deflection's variation over
    the bay, which the other wheels' loads through the cut modes (`ModalTrack.cross_residual`)
    make exact at any cut-off. Measured (std of F3, N): 511 / 510 / 518 / 517 / 515 / 516 / 514
    at 300 / 637 / 800 / 1000 / 1273 / 1500 / 2000 Hz (without the cross term: 494 / 547 / 510 /
    468 / 496 / 510 / 511, 7 % between 637 and 800 Hz)."""
    out = {}
    for fmax, dt in ((800.0, 3.75e-4), (2000.0, 1.5e-4)):
        m = build_model(track_model="elastic", elastic_track=track, dt=dt, track_max_frequency=fmax)
        out[fmax] = _ripple(_centred(m, duration=0.4))
    default = _ripple(_centred(ring, duration=0.4))
    assert default[1] == pytest.approx(out[800.0][1], rel=0.05)
    assert default[1] == pytest.approx(out[2000.0][1], rel=0.02)
    assert default[0] == pytest.approx(out[2000.0][0], rel=1e-3)


@pytest.mark.parametrize("wheelsets", ["rigid", "elastic"])
def test_energy_balance_without_damping_and_friction(wheelsets):
    """Damping and friction off (track, suspension, wheelset modes), the analytic coned-tread
    contact (an exact potential): the energy changes only by the work of the drive that holds the
    speed on the sleepered track, ∫ ∂E/∂s V dt (the moving load is not autonomous), to 1e-3 of
    the kick over 1 s — with rigid wheelsets and for the full elastic model (elastic wheelsets,
    spin inertia terms off as in test_elastic_coach; measured 4.3e-4 of the 140 J kick)."""
    from rail_env.mbs.elastic_wheelset import ElasticWheelset
    from tests.mbs.test_energy import undamped

    p = dataclasses.replace(ElasticTrackParameters(), rail_damping=0.0, pad_damping=0.0, ballast_damping=0.0)
    ews = {}
    if wheelsets == "elastic":
        ews = dict(wheelsets="elastic",
                   elastic_wheelset=dataclasses.replace(ElasticWheelset.default(), gyroscopic=False, damping_ratio=0.0))
    m = undamped("synthetic", track_model="elastic", elastic_track=elastic_track(p), track_max_frequency=400.0, **ews)
    a = m.arrays
    V = 5.0
    s = static_state(m, 1, speed=V, lateral=3e-3)
    e0 = energy(a, s.y[0])
    kick = e0 - energy(a, static_state(m, 1, speed=V).y[0])

    def drive_power(y, h=1e-4):  # ∂E/∂s · V by central differences in the distance
        yp, ym = y.copy(), y.copy()
        yp[a.rt_dof] += h
        ym[a.rt_dof] -= h
        return (energy(a, yp) - energy(a, ym)) / (2 * h) * V

    work, p_prev, drift = 0.0, drive_power(s.y[0]), 0.0
    n_sub = 4
    for _ in range(1000):
        step(m, s, n_sub=n_sub)
        p_now = drive_power(s.y[0])
        work += 0.5 * (p_prev + p_now) * n_sub * m.dt
        p_prev = p_now
        drift = max(drift, abs(energy(a, s.y[0]) - e0 - work))
    assert kick > 10.0
    assert drift < 1e-3 * kick


def test_simulate_elastic_model_outputs():
    """simulate(model="elastic"): elastic wheelsets on the ring track, the deformations at the
    contacts and the modal energies in the result; the mixes build from the options."""
    res = simulate("centred", speed_kmh=200.0, duration=0.05, model="elastic")
    n = res.t.size
    assert res.rail_deformation.shape == (n, 4, 2, 3) and res.track_energy.shape == (n,)
    assert res.wheel_deformation.shape == (n, 4, 2, 3)
    assert np.all(res.rail_deformation[..., 2] < -2e-4)  # the rails sink ≈ 0.4 mm under the wheels
    assert np.all(res.track_energy > 0)
    m = res.info["model"]
    assert m.elastic_track is not None and m.elastic_wheelset is not None
    rigid_on_ring = simulate("centred", speed_kmh=200.0, duration=0.01, track_model="elastic")
    assert rigid_on_ring.wheel_deformation is None and rigid_on_ring.rail_deformation is not None



def test_flange_contact_on_the_ring_keeps_the_wheels_on_their_rails(track):
    """Hunting at 410 km/h on the ring track (rigid wheelsets, 2.5 s): the flange pushes the rail
    head out (measured up to 5.1 mm laterally, the head rolled 5-8 mrad) and the wheelset runs
    beyond the rigid track's 7.4 mm (paper Fig. 15/16: "a lateral shifting of the rail"), but
    the wheels stay on their rails and the impacts stay of the rigid model's order (simple track:
    0.33 MN; measured here 0.30-0.34 MN). A wheel may unload for a moment as the wheelset
    rebounds from the flange (measured: one 1 ms sample of 20 000; the simple track: 2.3 % of
    the samples), never for long. Before the consumer rule carried the relative roll onto the
    flange branch (`wheel_rail._branch_gap_at`), a wheel was off its rail in 17 % of the samples,
    for ~5 ms at a time, and met it again with 1-2.5 MN. The passive coach (no yaw dampers), as
    `simulate`'s default."""
    m = build_model(passive_hunting_parameters(), track_model="elastic", elastic_track=track)
    res = simulate("hunting", speed_kmh=410.0, duration=2.5, model_obj=m)
    fz = res.contact_force[res.t > 0.2, :, :, 2]
    assert not res.diverged
    off = fz <= 1.0
    assert off.mean() < 0.002
    run, longest = np.zeros(off.shape[1:], int), 0  # consecutive samples off the rail, per wheel
    for row in off:
        run = np.where(row, run + 1, 0)
        longest = max(longest, int(run.max()))
    assert longest <= 2  # [1 ms samples]
    assert fz.max() < 0.5e6
    assert np.abs(res.rail_deformation[..., 1]).max() > 1e-3
    assert np.abs(res.wheelset_lateral).max() > 8e-3


@pytest.mark.parametrize("kw, name", [
    (dict(track_model="ring"), "track_model"),
    (dict(track_model="elastic", track_max_frequency=2000.0), "track_max_frequency"),
    (dict(track_model="elastic", track_max_frequency=-1.0), "track_max_frequency"),
    (dict(track_model="elastic", elastic_track="UIC60"), "elastic_track"),
    (dict(track_max_frequency=300.0), "track_max_frequency"),
])
def test_bad_inputs_name_the_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        build_model(**kw)
