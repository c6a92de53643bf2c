"""`simulate`: run a scenario of the coach on the simple track and return its time histories.

    >>> res = rail_env.simulate("hunting", speed_kmh=410.0, duration=2.0)   # doctest: +SKIP
    >>> res.wheelset_lateral.shape, res.hunting_frequency                  # doctest: +SKIP
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from rail_env import _validation as v
from rail_env.mbs.config import MU
from rail_env.mbs.forces.wheel_rail import N_OUT, O_FX, O_FZ, O_N, O_PMAX, O_YQ, crown_loads
from rail_env.mbs.parameters import passive_hunting_parameters
from rail_env.units import to_si

SCENARIOS = ("centred", "hunting", "run_down")
MODELS = ("rigid", "elastic")


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories of one run (docs/architecture.md §3), sampled every ``output_interval``.

    Wheelsets 0..3 from the front, side 0 left, 1 right; forces are those of the rail on the
    wheel in the track frame (x along the track, y left, z up).
    """

    t: np.ndarray  #: (n_t,) time [s]
    wheelset_lateral: np.ndarray  #: (n_t, 4) lateral displacement relative to the track centre line [m]
    wheelset_lateral_velocity: np.ndarray  #: (n_t, 4) [m/s]
    wheelset_yaw: np.ndarray  #: (n_t, 4) [rad]
    contact_force: np.ndarray  #: (n_t, 4, 2, 3) [N]
    frictional_power: np.ndarray  #: (n_t, 4, 2) mean over each output interval [W]
    normal_force: np.ndarray  #: (n_t, 4, 2) sum of the patch normal forces [N]
    y_over_q: np.ndarray  #: (n_t, 4, 2) [-]
    max_pressure: np.ndarray  #: (n_t, 4, 2) peak (Hertz) pressure of the wheel's patches [Pa]
    bogie_lateral: np.ndarray  #: (n_t, 2) [m]
    carbody_lateral: np.ndarray  #: (n_t,) [m]
    yaw_damper_stroke: np.ndarray  #: (n_t, n_yd) [m]
    speed: np.ndarray  #: (n_t,) running speed [m/s]
    derailed: bool  #: a derailment criterion was met (see `reason`)
    diverged: bool  #: the integration diverged (results end at the last finite state)
    reason: str  #: why the run was flagged ("" if not)
    scenario: str
    contact: str
    dt: float  #: integrator step [s]
    wall_time: float  #: [s]
    info: dict = field(default_factory=dict)
    #: (n_t,) bool: every contact solve up to the sample converged (always True for "fast")
    converged: np.ndarray = None
    #: elastic wheelsets: (n_t, 4, 2, 3) deformation of each wheel at its contact coupling node
    #: (tape circle, bottom of the wheel) [m], x/y/z in the axle frame (the track frame to first
    #: order): the modes' plus the static correction's (y, z); None for rigid wheelsets
    wheel_deformation: np.ndarray = None
    #: elastic wheelsets: (n_t, 4) energy of each wheelset's modes, strain plus kinetic of the
    #: material velocities [J]; None for rigid wheelsets
    modal_energy: np.ndarray = None
    #: elastic track: (n_t, 4, 2, 3) displacement of the rail under each wheel's contact [m],
    #: x/y/z in the track frame: the kept modes' crown motion carried to the contact point by the
    #: head's roll, plus the static correction's under the recorded load; None on the simple track
    rail_deformation: np.ndarray = None
    #: elastic track: (n_t,) energy of the track's kept modes, strain plus kinetic [J]
    track_energy: np.ndarray = None

    @property
    def speed_kmh(self) -> np.ndarray:
        return self.speed * 3.6

    @property
    def hunting_amplitude(self) -> float:
        """Half the peak-to-peak lateral displacement of wheelset 0 over the last second [m]."""
        y = self.wheelset_lateral[self.t >= self.t[-1] - 1.0, 0]
        return 0.5 * float(y.max() - y.min()) if y.size else 0.0

    @property
    def hunting_frequency(self) -> float:
        """Dominant frequency of wheelset 0's lateral motion over the second half of the run [Hz]
        (from the zero crossings of the mean-free signal; nan if it does not oscillate)."""
        return dominant_frequency(self.t, self.wheelset_lateral[:, 0])

    @property
    def total_frictional_power(self) -> np.ndarray:
        """(n_t,) sum over the 8 wheels [W]."""
        return self.frictional_power.sum(axis=(1, 2))


def dominant_frequency(t, y) -> float:
    """Frequency [Hz] from the upward zero crossings of y − mean(y) over the second half."""
    sel = t >= t[0] + 0.5 * (t[-1] - t[0])
    tt, yy = t[sel], y[sel] - np.mean(y[sel])
    if yy.size < 4 or np.ptp(yy) < 1e-6:
        return math.nan
    up = np.nonzero((yy[:-1] < 0) & (yy[1:] >= 0))[0]
    if up.size < 2:
        return math.nan
    tc = tt[up] - yy[up] * (tt[up + 1] - tt[up]) / (yy[up + 1] - yy[up])
    return float((up.size - 1) / (tc[-1] - tc[0]))


def simulate(scenario: str = "hunting", *, speed_kmh: float = 410.0, duration: float = 5.0, model: str = "rigid",
             contact: str | None = None, mu: float | None = None, seed: int = 0, **options) -> SimulationResult:
    """Run ``scenario`` and return a `SimulationResult`.

    scenario: "centred" (undisturbed running), "hunting" (initial lateral kick ``kick`` [m] of all
    wheelsets, default 5 mm, plus a seeded random yaw of ±0.2 mrad), "run_down" (hunting start,
    then the speed falls at ``rate_kmh_s`` [km/h per s], default −5). Unless ``parameters`` are
    given, "hunting" and "run_down" use `passive_hunting_parameters()` (the reference coach
    without yaw dampers, which hunts at 410 km/h) and "centred" the reference coach.
    model: "rigid" (the simple track of paper Fig. 6, rigid wheelsets: the paper's "rigid" model)
    or "elastic" (elastic wheelsets on the elastic ring track of paper §2.2: the paper's "elastic"
    model); the options ``wheelsets`` ("rigid"/"elastic") and ``track_model``
    ("simple"/"elastic") build any mix. Elastic wheelsets add ``wheel_deformation`` and
    ``modal_energy`` to the result, the elastic track ``rail_deformation`` and ``track_energy``.
    contact: "fast" or "detailed" (default: the config's, "fast"; "detailed" is integrated, a
    detailed solve every ``detailed_every`` steps, default every 2 ms: `rail_env.mbs.multirate`);
    mu: wheel–rail friction coefficient [-] (default: the parameters' friction_coefficient, 0.3),
    as the env's. options: ``parameters`` (VehicleParameters), ``track``
    (TrackParameters), ``dt`` [s], ``creep`` ("polach"/"fastsim"), ``config``
    (`rail_env.mbs.config.Defaults`: the numerics' defaults), ``output_interval`` [s] (default the
    config's, 1 ms), ``kick`` [m], ``rate_kmh_s``, ``geometry`` (as `build_model`: a BranchTable,
    "synthetic", or the synthetic table's keywords such as ``{"conicity": 0.2}``), ``model_obj`` (a
    prebuilt Model, overrides the others), and `build_model`'s ``wheelsets``,
    ``wheelset_max_frequency`` [Hz], ``elastic_wheelset``, ``track_model``,
    ``track_max_frequency`` [Hz] and ``elastic_track``.
    """
    from rail_env.mbs.dynamics import StepOutput, step
    from rail_env.mbs.model import build_model, static_state

    v.choice("scenario", scenario, SCENARIOS)
    v.choice("model", model, MODELS)
    speed = to_si(v.positive("speed_kmh", speed_kmh), "km/h")
    duration = v.in_range("duration", duration, 0.0, 1e5, low_open=True)
    build = ("parameters", "track", "dt", "creep", "geometry", "fastsim_grid", "detailed_every", "detailed_grid",
             "config", "wheelsets", "wheelset_max_frequency", "elastic_wheelset", "track_model",
             "track_max_frequency", "elastic_track")
    known = {*build, "output_interval", "kick", "rate_kmh_s", "model_obj"}
    unknown = set(options) - known
    if unknown:
        raise ValueError(f"options: unknown {sorted(unknown)}; allowed are {sorted(known)}")
    m = options.get("model_obj")
    if m is None:
        kw = {k: options[k] for k in build if k in options}
        if model == "elastic":
            kw.setdefault("wheelsets", "elastic")
            kw.setdefault("track_model", "elastic")
        if scenario != "centred" and "parameters" not in kw:
            kw["parameters"] = passive_hunting_parameters()
        m = build_model(contact=contact, **kw)
    kick = v.in_range("kick", options.get("kick", 5e-3), -0.02, 0.02)
    rate = to_si(v.finite_scalar("rate_kmh_s", options.get("rate_kmh_s", -5.0)), "km/h") if scenario == "run_down" else 0.0
    out_dt = v.in_range("output_interval", options.get("output_interval", m.config.output_interval), m.dt, 1.0)
    n_sub = max(1, int(round(out_dt / m.dt)))
    rng = np.random.default_rng(seed)
    if scenario == "centred":
        state = static_state(m, 1, speed=speed)
    else:
        yaw = rng.uniform(-2e-4, 2e-4, size=(1, m.n_wheelsets))
        state = static_state(m, 1, speed=speed, lateral=kick, yaw=yaw, speed_rate=rate)
    if mu is not None:
        state.mu = np.array([v.in_range("mu", mu, *MU)])
    n_t = int(math.ceil(duration / (n_sub * m.dt))) + 1
    a = m.arrays
    ws_y = [m.dof_index(f"wheelset{k}", "y") for k in range(m.n_wheelsets)]
    ws_psi = [m.dof_index(f"wheelset{k}", "yaw") for k in range(m.n_wheelsets)]
    bg_y = [m.dof_index(f"bogie{k}", "y") for k in range(2)]
    cb_y = m.dof_index("carbody", "y")
    t0 = time.perf_counter()
    if m.contact == "fast":
        rec = _record_compiled(m, state, n_t, n_sub)
    else:
        rec = _record_stepwise(m, state, n_t, n_sub)
    wall = time.perf_counter() - t0
    Y, W = rec["y"], rec["wheel"]
    vel = [a.n_q + j for j in ws_y]
    return SimulationResult(
        t=rec["t"], wheelset_lateral=Y[:, ws_y], wheelset_lateral_velocity=Y[:, vel], wheelset_yaw=Y[:, ws_psi],
        contact_force=W[..., O_FX:O_FZ + 1].copy(), frictional_power=rec["power"], normal_force=W[..., O_N].copy(),
        y_over_q=W[..., O_YQ].copy(), max_pressure=W[..., O_PMAX].copy(), bogie_lateral=Y[:, bg_y],
        carbody_lateral=Y[:, cb_y].copy(), yaw_damper_stroke=rec["stroke"], speed=rec["V"],
        derailed=bool(state.derailed[0]), diverged=bool(state.diverged[0]), reason=state.reasons()[0],
        scenario=scenario, contact=m.contact, dt=m.dt, wall_time=wall,
        info={"model": m, "kick": kick, "seed": seed, "n_sub": n_sub, "mu": float(state.mu[0])},
        converged=rec["ok"], **_wheelset_deformation(m, Y, W), **_track_deformation(m, Y, W),
    )


def _wheelset_deformation(m, Y, W) -> dict:
    """wheel_deformation (n_t, n_ws, 2, 3) [m] and modal_energy (n_t, n_ws) [J] of the elastic
    wheelsets from the recorded states Y (n_t, n_y) and wheel outputs W (n_t, n_ws, 2, N_OUT):
    the modes' deformation at the contact node plus the static correction's under the recorded
    loads (`wheel_rail_detailed.residual_deformation`, lateral and vertical); empty for rigid
    wheelsets."""
    from rail_env.mbs.forces.wheel_rail_detailed import residual_deformation

    ews = m.elastic_wheelset
    if ews is None:
        return {}
    a, n = m.arrays, m.n_q
    nm = ews.n_modes
    w = np.zeros((Y.shape[0], m.n_wheelsets, 2, 3))
    e = np.zeros((Y.shape[0], m.n_wheelsets))
    for i, (d, m0) in enumerate(zip(a.ws_dof, a.ws_mdof)):
        q, qd = Y[:, m0:m0 + nm], Y[:, n + m0:n + m0 + nm]
        w[:, i] = np.einsum("sxn,tn->tsx", a.ew_phi[:, :3], q)
        rate = qd - Y[:, n + d + 4, None] * a.ew_kj * q[:, a.ew_partner]  # material modal velocity
        e[:, i] = 0.5 * np.sum(rate ** 2 + (a.ew_omega * q) ** 2, axis=1)
    w[..., 1:] += residual_deformation(m, Y, W)[..., :2]
    return {"wheel_deformation": w, "modal_energy": e}


def _track_deformation(m, Y, W) -> dict:
    """rail_deformation (n_t, n_ws, 2, 3) [m] and track_energy (n_t,) [J] of the elastic track from
    the recorded states Y (n_t, n_y) and wheel outputs W (n_t, n_ws, 2, N_OUT): the crown's motion
    (`track.coupling.ring_heads`) at the contact point (the head rigid: roll θ moves it by θ
    (y_c − y_crown) vertically) plus the residual flexibility's displacement under the wheel's
    load on the rail, moved to the crown, and the other wheels' static loads' through the cut
    modes; empty on the simple track."""
    from rail_env.mbs.track.coupling import cross_residual_at, ring_heads

    mt = m.elastic_track
    if mt is None:
        return {}
    a, n = m.arrays, m.n_q
    d = np.zeros((Y.shape[0], m.n_wheelsets, 2, 4))
    ring_heads(a, np.ascontiguousarray(Y), d, np.zeros_like(d))
    load, lever = crown_loads(a, W)
    x = a.rt_x0[None, :] + Y[:, a.rt_dof, None]  # (n_t, n_ws)
    for s in range(2):
        R = np.array([[mt.residual_at(xi, s) for xi in row] for row in x])  # (n_t, n_ws, 4, 4)
        d[:, :, s] += np.einsum("tiab,tib->tia", R, load[:, :, s])
    d += np.array([cross_residual_at(a, float(s)) for s in Y[:, a.rt_dof]])  # the other wheels' through the cut modes
    out = d[..., :3].copy()
    out[..., 2] += d[..., 3] * lever
    q = Y[:, a.rt_dof + 1:a.rt_dof + 1 + mt.n_modes]
    qd = Y[:, n + a.rt_dof + 1:n + a.rt_dof + 1 + mt.n_modes]
    return {"rail_deformation": out, "track_energy": 0.5 * np.sum(qd ** 2 + mt.omega ** 2 * q ** 2, axis=1)}


def _record_compiled(m, state, n_t: int, n_sub: int) -> dict:
    """The fast model: every output sample recorded inside one compiled loop
    (`integrators.advance_recorded`), no Python per sample."""
    from rail_env.mbs.integrators import advance_recorded, members

    a = m.arrays
    if state.mu is None:
        state.mu = np.full(1, m.parameters.friction_coefficient)
    n_ws = m.n_wheelsets
    rec = {"t": np.zeros(n_t), "V": np.zeros(n_t), "y": np.zeros((n_t, m.n_y)), "wheel": np.zeros((n_t, n_ws, 2, N_OUT)),
           "power": np.zeros((n_t, n_ws, 2)), "stroke": np.zeros((n_t, a.n_yd))}
    flags = np.array([[int(state.derailed[0]), int(state.diverged[0]), int(state.reason[0])]], np.int64)
    B = members(state, np.zeros((1, a.n_act)), np.zeros((1, a.n_q)), np.zeros((1, n_ws, 2, N_OUT)), flags)
    n = advance_recorded(a, B, n_t, n_sub, m.dt, rec["t"], rec["V"], rec["y"], rec["wheel"], rec["power"],
                         rec["stroke"])
    state.derailed[0], state.diverged[0], state.reason[0] = flags[0, 0] != 0, flags[0, 1] != 0, flags[0, 2]
    rec = {k: val[:n] for k, val in rec.items()}
    rec["ok"] = np.ones(n, bool)
    return rec


def _record_stepwise(m, state, n_t: int, n_sub: int) -> dict:
    """contact="detailed": one `dynamics.step` per output sample (the detailed solves are the
    cost; the Python per sample is not)."""
    from rail_env.mbs.dynamics import StepOutput, step

    out = StepOutput.allocate(m, 1)
    keys = ("t", "V", "y", "wheel", "power", "stroke", "ok")
    rec = {k: [] for k in keys}
    ok = True
    for i in range(n_t):
        step(m, state, n_sub=0 if i == 0 else n_sub, out=out)  # n_sub = 0: outputs of the initial state
        ok = ok and bool(np.all((out.info or {}).get("converged", True)))
        for k, val in zip(keys, (state.t[0], state.speed[0], state.y[0].copy(), out.wheel[0].copy(),
                                 out.frictional_power[0].copy(), out.yaw_damper_stroke[0].copy(), ok)):
            rec[k].append(val)
        if state.diverged[0]:
            break
    rec = {k: np.array(val) for k, val in rec.items()}
    rec["stroke"] = rec["stroke"].reshape(len(rec["t"]), -1)
    return rec

