"""`Model` (frozen, everything precomputed) and `State` (what changes), batch-first.

``build_model`` turns parameters and a topology (`vehicle`) into flat arrays for the numba
kernels, collected in the NamedTuple `Arrays` that the right-hand side reads (`rhs`).
The state vector of one coach is y = [q, q̇, x_d, z] (generalised coordinates, their rates,
yaw-damper internal elongations, friction bristle deflections); a `State` holds y for N coaches
plus time, running speed, and the per-member flags.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from rail_env import _validation as v
from rail_env.constants import GRAVITY
from rail_env.contact.fastsim import grid_constants
from rail_env.contact.material import Material
from rail_env.mbs import vehicle as _vehicle
from rail_env.mbs.bodies import BOLSTER, GROUND, MODAL, RIGID6, RING, TRACK3, WHEELSET, Body
from rail_env.mbs.config import CONTACT_MODELS, DEFAULTS, MU, Defaults
from rail_env.mbs.forces import actuators, bump_stop, friction_yaw, spring_damper, yaw_damper
from rail_env.mbs.forces.creep import CREEP_LAWS
from rail_env.contact.table import F_ANGLE, F_GAP, F_RADIUS, F_VALID
from rail_env.mbs.forces.wheel_rail import N_OUT, synthetic_table
from rail_env.mbs.forces.wheel_rail_table import X_KV
from rail_env.mbs.monitors import FLANGE_CLIMB, NADAL, NON_FINITE, OUT_OF_BOUNDS
from rail_env.mbs.parameters import TrackParameters, VehicleParameters


#: divergence / derailment reason codes (State.reason)
REASONS = {0: "", NON_FINITE: "non-finite state", OUT_OF_BOUNDS: "state out of bounds",
           NADAL: "Nadal Y/Q limit exceeded", FLANGE_CLIMB: "flange climb beyond the flange height"}


class Arrays(NamedTuple):
    """Flat arrays of a Model for the numba kernels (see the force modules for the layouts)."""

    kind: np.ndarray
    dof: np.ndarray
    parent_dof: np.ndarray
    pivot: np.ndarray
    minv: np.ndarray  #: (n_q,) inverse diagonal mass; 0 on held coordinates
    gforce: np.ndarray  #: (n_q,) gravity and dead loads [N]
    xmass: np.ndarray  #: (n_q,) mass on free x coordinates, for −m dV/dt [kg]
    ws_dof: np.ndarray  #: (n_ws,) first coordinate of each wheelset
    ws_Iyy: np.ndarray  #: (n_ws,) spin inertia [kg m²]
    sd_ptr: np.ndarray  #: (n_q + 1,) CSR row pointer of the linear suspension K, C
    sd_col: np.ndarray  #: (nnz,) CSR column indices
    sd_K: np.ndarray  #: (nnz,) generalised stiffness [N/m, N m/rad, ...]
    sd_C: np.ndarray  #: (nnz,) generalised damping
    sd_f0: np.ndarray  #: (n_q,) generalised preload forces [N]
    bs_idx: np.ndarray
    bs_val: np.ndarray
    bs_curve: np.ndarray
    yd_idx: np.ndarray
    yd_val: np.ndarray
    yd_par: np.ndarray
    fr_idx: np.ndarray
    fr_val: np.ndarray
    fr_par: np.ndarray
    act_mode: int
    act_idx: np.ndarray
    act_val: np.ndarray
    yl_idx: np.ndarray  #: (n_lines, W) sparse rows of the strokes along the 4 yaw-damper lines
    yl_val: np.ndarray
    wr_ws: np.ndarray
    wr_track: np.ndarray
    wr_table: np.ndarray  #: (n_u, n_branch, N_FIELDS)
    wr_u0: float
    wr_du: float
    wr_r0: float
    wr_G: float
    wr_creep: int
    wr_fastsim: np.ndarray  #: FASTSIM's grid constants (rail_env.contact.fastsim.grid_constants), nx × ny steps
    n_q: int
    n_yd: int
    n_fr: int
    n_act: int
    bound: np.ndarray  #: (n_y,) |y_i| above this counts as divergence
    nadal_tan: float  #: tan α of the steepest flange angle of the table; Nadal's Y/Q limit at the
    #: member's μ is (tanα − μ)/(1 + μ tanα) (friction is a State, so the limit is not stored)
    nadal_time: float  #: time above the limit that counts as derailment [s]
    u_climb: float  #: lateral wheel offset u [m] beyond which the flange has climbed
    wr_merge: float  #: touching branches closer than this [m] are one patch (the deeper is kept)
    creep_rate: float  #: largest creep-damping rate × V (spin: 2 f11 r0²/I_yy) [m/s²·s = m/s · 1/s]
    # elastic wheelsets (MODAL bodies; `bodies.elastic_forces`); empty for rigid ones
    ws_mdof: np.ndarray  #: (n_ws,) first modal coordinate of each wheelset's MODAL body, −1 if rigid
    ew_phi: np.ndarray  #: (2, 6, n_m) modes at the contact coupling nodes, left/right: x, y, z, roll, pitch, yaw
    ew_node: np.ndarray  #: (2,) contact coupling node: radius r_c, distance b_c from the centre [m]
    ew_omega: np.ndarray  #: (n_m,) [rad/s]
    ew_zeta: float  #: modal damping ratio [-]
    ew_k: np.ndarray  #: (n_m,) harmonic k (float)
    ew_kj: np.ndarray  #: (n_m,) k s_j: (kJ q*)_j = ew_kj[j] q*_partner(j)
    ew_partner: np.ndarray  #: (n_m,) int64
    ew_fc: np.ndarray  #: (n_m,) centrifugal load per χ̇² [m sqrt(kg)]
    ew_g_ptr: np.ndarray  #: CSR of the gyroscopic matrix G
    ew_g_col: np.ndarray
    ew_g_val: np.ndarray
    ew_p_ptr: np.ndarray  #: CSR of the spin stiffness K_g − S
    ew_p_col: np.ndarray
    ew_p_val: np.ndarray
    #: (2, 3, 3) residual flexibility of the truncated modes at the contact coupling nodes, left/right,
    #: over (y, z, roll) [m/N, m/(N m), rad/(N m)] (`bodies.contact_compliance`); zeros without correction
    ew_res: np.ndarray
    #: (2, 3) residual displacement (y, z, roll) [m, m, rad] at each contact node from the other
    #: coupling loads at their static values (the other wheel's load, the bearings' preload)
    ew_res_static: np.ndarray
    # the elastic ring track (a RING body, `track.modal`); empty without one
    rt_dof: int  #: its first coordinate (the distance s; its modes follow), −1 without a ring track
    rt_x0: np.ndarray  #: (n_ws,) each wheelset's contact position on the ring at s = 0 [m]
    rt_mode_ptr: np.ndarray  #: (n_blocks + 1,) the kept modes of each Bloch block
    rt_rail_ptr: np.ndarray  #: (n_blocks + 1,) into rt_rail_mode
    rt_rail_mode: np.ndarray  #: the rail modes of each block (per rail)
    rt_phi_ptr: np.ndarray  #: (n_blocks + 1,) into rt_phi
    rt_phi: np.ndarray  #: flat (2 n_i, n_k) rail rows of each block's kept modes
    rt_head: np.ndarray  #: (4, n_r) rail modes' head motion (u_x, u_y, u_z, θ) amplitudes, section frame
    rt_mode_c: np.ndarray  #: (n_r,) wavenumber index c of each rail mode
    rt_mode_sin: np.ndarray  #: (n_r,) 1 where β = π/2
    rt_cos: np.ndarray  #: (2,) cos of each rail's inclination roll
    rt_sin: np.ndarray  #: (2,) sin of it
    rt_dk: float  #: 2π / l_R [1/m]
    rt_cmax: int  #: largest c
    rt_crown: np.ndarray  #: (2,) lateral position of each rail's crown [m]
    rt_res: np.ndarray  #: (n_bay, 2, 4, 4) residual flexibility at the crowns over one bay (`track.modal`)
    #: (n_bay, n_ws, 2, 4) residual displacement (x, y, z [m], θ [rad]) at each wheel's crown from
    #: the other wheels' static loads through the cut modes, over one bay (`ModalTrack.cross_residual`)
    rt_xres: np.ndarray
    rt_bay: float  #: sleeper spacing [m]
    rt_omega2: np.ndarray  #: (n_k,) squared frequencies of the kept modes [1/s²]
    rt_damp_ptr: np.ndarray  #: (n_blocks + 1,) into rt_damp
    rt_damp: np.ndarray  #: flat (n_k, n_k) modal damping of each block [1/s]


@dataclass(frozen=True, eq=False)
class Model:
    """Everything precomputed for the time integration of N identical coaches."""

    parameters: VehicleParameters
    track: TrackParameters
    topology: _vehicle.Topology
    arrays: Arrays
    contact: str  #: "fast" or "detailed"
    action_mode: str  #: see `forces.actuators.MODES`
    dt: float  #: integrator step [s]
    material: Material
    contact_geometry: object = None  #: the BranchTable (or None for the synthetic table)
    static_wheel_load: float = 0.0  #: [N]
    static_penetration: float = 0.0  #: vertical Hertz approach at the static load [m]
    #: contact="detailed": integrator steps between detailed solves (`multirate`; 0: every RK stage)
    detailed_every: int = 4
    detailed_grid: float = 0.75e-3  #: contact="detailed": grid element of the patches [m] (paper §3)
    #: contact="detailed": relative change that ends the normal and tangential iterations [-]
    detailed_tol: float = 1e-4
    config: Defaults = DEFAULTS  #: the resolved defaults the model was built with
    #: wheelsets="elastic": the `ElasticWheelset` (cut off at the model's mode limit) of all four
    elastic_wheelset: object = None
    #: track_model="elastic": the ring track in its kept modes (`rail_env.mbs.track.modal.ModalTrack`)
    elastic_track: object = None

    @property
    def n_q(self) -> int:
        return self.arrays.n_q

    @property
    def n_y(self) -> int:
        a = self.arrays
        return 2 * a.n_q + a.n_yd + a.n_fr

    @property
    def rolling_radius(self) -> float:
        """Rolling radius of the centred wheelset [m] (from the contact table)."""
        a = self.arrays
        i0 = int(round(-a.wr_u0 / a.wr_du))
        gaps = np.where(a.wr_table[i0, :, F_VALID] > 0.5, a.wr_table[i0, :, F_GAP], np.inf)
        return float(a.wr_table[i0, int(np.argmin(gaps)), F_RADIUS])

    @property
    def bearing_load(self) -> float:
        """Static vertical load on each journal bearing [N]: the primary springs' preload that,
        with half the wheelset's weight, balances the wheel load."""
        return _bearing_load(self.static_wheel_load, self.parameters)

    @property
    def n_wheelsets(self) -> int:
        return len(self.topology.wheelsets)

    @property
    def n_act(self) -> int:
        return self.arrays.n_act

    @property
    def bodies(self):
        return self.topology.bodies

    def dof_index(self, body: str, coordinate: str) -> int:
        """Index in q of ``coordinate`` (e.g. "y", "yaw") of the body named ``body``."""
        for b, d in zip(self.bodies, self.arrays.dof):
            if b.name == body:
                return int(d) + b.dof_names.index(coordinate)
        raise ValueError(f"body: no body named {body!r}; bodies are {[b.name for b in self.bodies]}")

    def body_index(self, name: str) -> int:
        for i, b in enumerate(self.bodies):
            if b.name == name:
                return i
        raise ValueError(f"body: no body named {name!r}")


@dataclass(eq=False)
class State:
    """State of N coaches (batch axis first). `step` advances it in place.

    y (N, n_y): [q, q̇, x_d, z]; t (N,) [s]; speed (N,) V [m/s]; speed_rate (N,) dV/dt [m/s²];
    nadal_timer (N, n_ws, 2) time the Y/Q limit has been exceeded [s]; derailed, diverged (N,)
    bool; reason (N,) int (REASONS); mu (N,) wheel–rail friction coefficient [-] of each member
    (a state, not a model constant, so that members with different friction step in one batch;
    the Nadal limit follows it).
    """

    y: np.ndarray
    t: np.ndarray
    speed: np.ndarray
    speed_rate: np.ndarray
    nadal_timer: np.ndarray
    derailed: np.ndarray
    diverged: np.ndarray
    reason: np.ndarray
    mu: np.ndarray = None  #: (N,) [-]; None: the model's friction coefficient (filled by `step`)
    extra: dict = field(default_factory=dict)  #: per-model extras (detailed contact warm starts)

    @property
    def n(self) -> int:
        return self.y.shape[0]

    def copy(self) -> "State":
        return State(self.y.copy(), self.t.copy(), self.speed.copy(), self.speed_rate.copy(),
                     self.nadal_timer.copy(), self.derailed.copy(), self.diverged.copy(),
                     self.reason.copy(), None if self.mu is None else self.mu.copy(), dict(self.extra))

    def reasons(self) -> list[str]:
        """Human-readable reason per member ("" when running normally)."""
        return [REASONS[int(r)] for r in self.reason]


#: the fields of `State` that hold one row per member (batch axis first)
MEMBER_FIELDS = ("y", "t", "speed", "speed_rate", "nadal_timer", "derailed", "diverged", "reason", "mu")


def build_model(parameters: VehicleParameters | None = None, track: TrackParameters | None = None, *,
                config: Defaults | None = None, vehicle: str = "coach", contact: str | None = None,
                creep: str | None = None, action_mode: str = "none", geometry=None, dt: float | None = None,
                axle_load: float | None = None, fastsim_grid: tuple | None = None, material: Material | None = None,
                merge_distance: float | None = None, detailed_every: int | None = None,
                detailed_grid: float | None = None, detailed_tol: float | None = None,
                wheelsets: str = "rigid", elastic_wheelset=None,
                wheelset_max_frequency: float | None = None, static_correction: bool = True,
                track_model: str = "simple", elastic_track=None, track_max_frequency: float | None = None) -> Model:
    """Build the model.

    config: the numerics' defaults (`rail_env.mbs.config.Defaults`, default `DEFAULTS`); the
    keywords contact, creep, dt, merge_distance, detailed_grid and detailed_tol override its fields
    of the same name (None: the config's). The model keeps the resolved config (``Model.config``).

    parameters, track: `VehicleParameters`, `TrackParameters` (defaults: the reference set);
    vehicle: "coach" (paper Fig. 1) or "wheelset" (one free wheelset, ``axle_load`` [N]);
    contact: "fast" or "detailed"; creep: fast creep law "hybrid" (Polach on the tread, FASTSIM
    on the flange; `forces.creep`), "polach" or "fastsim"; fastsim_grid: FASTSIM's (nx, ny)
    (default (10, 10) for "fastsim", (4, 4) for the flange patches of "hybrid": measured on the
    hunting comparison against the detailed solver, Σ|T| and power ratios 0.97 / 1.02 with 4 × 4,
    0.98 / 1.07 with 5 × 5 at dt = 1 ms — as close as 10 × 10, at two thirds of 5 × 5's cost);
    action_mode: "none", "yaw_damper", "semi_active", "suspension" (issue #5);
    geometry: a ``rail_env.contact.BranchTable`` (default: S1002 on UIC60 1:40), or "synthetic"
    for the analytic coned-tread table of `wheel_rail.synthetic_table`, or a dict of that
    function's keywords (e.g. ``{"conicity": 0.2}``: a coned tread of conicity 0.2 with a flange;
    the wheel radius is the parameters');
    dt: integrator step [s] (see `integrators` for how it was chosen); merge_distance [m]:
    touching contact branches whose points lie closer on the wheel than this describe one patch
    (the two minima of the S1002/UIC60 gap curve near the centred position, 11 mm apart), so the
    fast model keeps the deeper one only (see `forces.wheel_rail`); detailed_every: contact="detailed"
    solves the detailed element every this many integrator steps and holds the difference to the
    fast element in between (`multirate`; default config.detailed_interval / dt: 4 at 0.5 ms, 2 at
    the env's 1 ms; 0 solves it at every RK stage, the reference); detailed_grid: its grid element [m] (paper §3: 0.75 mm); detailed_tol: its solvers'
    tolerance on the relative change (1e-4: forces within 5e-5 of a 1e-9 solution along the
    410 km/h limit cycle, far inside the multirate error, at three quarters of 1e-5's iterations).

    wheelsets: "rigid" or "elastic" (issue #16, on the simple track): each wheelset gets a MODAL
    body with the modes of ``elastic_wheelset`` (an `ElasticWheelset`, default
    `ElasticWheelset.default()`) up to ``wheelset_max_frequency`` [Hz] (default: the highest
    that explicit RK4 resolves at ``dt``, ω·dt ≤ 2, at most 500 Hz), coupled at the contacts and
    the bearings (`bodies`); the rigid-body masses stay `VehicleParameters`' (the reference of
    both models, `elastic_wheelset`). static_correction: keep the truncated modes' residual static
    flexibility at the contact nodes as a compliance in series with the normal contact (along the
    contact normal, from the (y, z, roll) block; `bodies.contact_compliance`), so that the static
    normal deflection at the contact is exact for any cut-off; quasi-static, so it adds no state
    and no creepage.

    track_model: "simple" (the track bodies of paper Fig. 6, ``track``) or "elastic" (issue #16):
    the elastic ring track of paper §2.2 (``elastic_track``, an `ElasticTrack`, default
    `elastic_track()`: UIC60 rails, 128 sleepers, rail modes below 3 kHz) as one RING body under
    all wheelsets, in its block modes below ``track_max_frequency`` [Hz] (default: ω·dt ≤ 2, as
    the wheelsets') with the rest's residual static flexibility in series with the normal contact
    when ``static_correction`` (`rail_env.mbs.track.modal`). ``track`` is then unused.
    """
    cfg = DEFAULTS if config is None else config
    if not isinstance(cfg, Defaults):
        raise ValueError(f"config: expected rail_env.mbs.config.Defaults, got {type(cfg).__name__}")
    given = {"contact": contact, "creep": creep, "dt": dt, "merge_distance": merge_distance,
             "detailed_grid": detailed_grid, "detailed_tol": detailed_tol}
    cfg = dataclasses.replace(cfg, **{k: val for k, val in given.items() if val is not None})  # validates
    contact, creep, dt, merge_distance = cfg.contact, cfg.creep, cfg.dt, cfg.merge_distance
    detailed_grid, detailed_tol = cfg.detailed_grid, cfg.detailed_tol
    p = VehicleParameters() if parameters is None else parameters
    t = TrackParameters() if track is None else track
    if not isinstance(p, VehicleParameters):
        raise ValueError(f"parameters: expected VehicleParameters, got {type(p).__name__}")
    if not isinstance(t, TrackParameters):
        raise ValueError(f"track: expected TrackParameters, got {type(t).__name__}")
    v.choice("vehicle", vehicle, ("coach", "wheelset"))
    v.choice("contact", contact, CONTACT_MODELS)
    v.choice("creep", creep, tuple(CREEP_LAWS))
    v.choice("action_mode", action_mode, tuple(actuators.MODES))
    if detailed_every is None:
        detailed_every = max(1, round(cfg.detailed_interval / dt))
    detailed_every = v.integer("detailed_every", detailed_every, 0, 10**6)
    if contact == "detailed" and (isinstance(geometry, dict) or (isinstance(geometry, str) and geometry == "synthetic")):
        raise ValueError("geometry: the synthetic coned-tread table has no profiles, which the detailed contact "
                         "solves on; use it with contact='fast', or give a BranchTable of real profiles")
    material = Material() if material is None else material
    v.choice("track_model", track_model, ("simple", "elastic"))
    if track_model == "elastic":  # the ring track replaces the simple track bodies
        t = dataclasses.replace(t, rigid=True)
    if vehicle == "coach":
        topo = _vehicle.coach(p, t)
        wheel_load = p.static_wheel_load
    else:
        load = 2 * p.static_wheel_load if axle_load is None else v.positive("axle_load", axle_load)
        topo = _vehicle.single_wheelset(p, t, load)
        wheel_load = load / 2
    v.choice("wheelsets", wheelsets, ("rigid", "elastic"))
    ews = None
    if wheelsets == "elastic":
        ews = _elastic_wheelset(elastic_wheelset, wheelset_max_frequency, dt)
        topo = _with_modes(topo, ews.n_modes)
    elif elastic_wheelset is not None or wheelset_max_frequency is not None:
        raise ValueError("elastic_wheelset, wheelset_max_frequency: only with wheelsets='elastic'")
    if not isinstance(static_correction, bool):
        raise ValueError(f"static_correction: expected True or False, got {static_correction!r}")
    mtrack = None
    if track_model == "elastic":
        mtrack = _modal_track(elastic_track, track_max_frequency, dt)
        topo = _with_ring(topo, mtrack.n_modes)
    elif elastic_track is not None or track_max_frequency is not None:
        raise ValueError("elastic_track, track_max_frequency: only with track_model='elastic'")
    if action_mode == "semi_active" and not topo.yaw_dampers:
        raise ValueError("action_mode: 'semi_active' needs yaw dampers (parameters.yaw_dampers=True)")

    table, u0, du, geo = _contact_table(geometry, p, material)
    # branches that never exist (the BranchTable allots a fixed number per wheel) cost a scan at
    # every right-hand side: drop them
    table = np.ascontiguousarray(table[:, np.any(table[..., F_VALID] > 0.5, axis=0)])
    kind = np.array([b.kind for b in topo.bodies], dtype=np.int64)
    ndof = np.array([b.n_dof for b in topo.bodies], dtype=np.int64)
    dof = np.concatenate([[0], np.cumsum(ndof)[:-1]]).astype(np.int64)
    n_q = int(ndof.sum())
    parent_dof = np.array([dof[b.parent] if b.parent != GROUND else -1 for b in topo.bodies], dtype=np.int64)
    pivot = np.zeros((len(topo.bodies), 3))
    mass = np.concatenate([b.mass_diagonal() for b in topo.bodies])
    minv = 1.0 / mass
    gforce = np.zeros(n_q)
    xmass = np.zeros(n_q)
    for i, b in enumerate(topo.bodies):
        if b.kind == BOLSTER:
            par = topo.bodies[b.parent]
            pivot[i] = np.subtract(b.position, par.position)
        for name in b.held:
            minv[dof[i] + b.dof_names.index(name)] = 0.0
        if b.kind in (RIGID6, WHEELSET):
            gforce[dof[i] + 2] = -b.mass * GRAVITY
            if "x" not in b.held:
                xmass[dof[i]] = b.mass
    for bi, fz in topo.dead_loads:
        gforce[dof[bi] + 2] += fz
    ws = np.array(topo.wheelsets, dtype=np.int64)
    arrs = dict(kind=kind, dof=dof, parent_dof=parent_dof, pivot=pivot, minv=minv, gforce=gforce, xmass=xmass,
                ws_dof=dof[ws], ws_Iyy=np.array([topo.bodies[i].inertia[1] for i in ws]))
    kin = (kind, dof, parent_dof, pivot, n_q)
    modal_dof = {b.parent: dof[i] for i, b in enumerate(topo.bodies) if b.kind == MODAL}
    ring = [i for i, b in enumerate(topo.bodies) if b.kind == RING]
    arrs.update(spring_damper.build(topo.springs, topo.rot_springs, kin,
                                    _bearing_modes(ews, modal_dof, p) if ews is not None else None))
    arrs.update(bump_stop.build(topo.bump_stops, p.bump_stop_curve, kin))
    arrs.update(yaw_damper.build(topo.yaw_dampers, kin))
    arrs.update(friction_yaw.build(topo.frictions, kin))
    arrs.update(actuators.build(action_mode, topo.yaw_damper_lines, topo.wheelset_bogie, kin))
    arrs["yl_idx"], arrs["yl_val"] = yaw_damper.longitudinal_rows(topo.yaw_damper_lines, kin)
    n_act = {"none": 0, "yaw_damper": len(topo.yaw_damper_lines), "semi_active": len(topo.yaw_dampers),
             "suspension": len(topo.wheelset_bogie)}[action_mode]
    n_yd, n_fr = len(topo.yaw_dampers), len(topo.frictions)
    bound = np.full(2 * n_q + n_yd + n_fr, 1.0)
    bound[n_q:2 * n_q] = 50.0  # rates [m/s, rad/s]
    for d in dof[ws]:
        bound[d + 4] = np.inf  # spin angle grows
        bound[n_q + d + 4] = 1e4
    for i, b in enumerate(topo.bodies):
        if b.kind in (MODAL, RING):  # q* [m sqrt(kg)]: 1 is metres of deformation
            bound[n_q + dof[i]:n_q + dof[i] + b.n_dof] = 1e5
        if b.kind == RING:
            bound[dof[i]] = np.inf  # the distance grows
    if fastsim_grid is None:
        fastsim_grid = (4, 4) if creep == "hybrid" else (10, 10)
    grid = v.sequence("fastsim_grid", fastsim_grid, 2, "integers (nx, ny) in [1, 100]")
    nx, ny = (v.integer(f"fastsim_grid[{k}]", n, 1, 100) for k, n in enumerate(grid))
    # Nadal's limit for the steepest flange angle of the table (EN 14363 uses 0.8 in service;
    # the physical limit is the one that matters for a flag called "derailed")
    amax = float(np.max(np.abs(table[..., F_ANGLE][table[..., F_VALID] > 0.5])))
    arrs.update(wr_ws=ws, wr_track=np.array(topo.tracks, dtype=np.int64), wr_table=table, wr_u0=u0, wr_du=du,
                wr_r0=p.wheel_radius, wr_G=material.G, wr_creep=CREEP_LAWS[creep],
                wr_fastsim=grid_constants(int(nx), int(ny), False), n_q=n_q, n_yd=n_yd, n_fr=n_fr, n_act=n_act, bound=bound,
                nadal_tan=math.tan(amax), nadal_time=0.05, u_climb=u0 + (table.shape[0] - 1) * du - du,
                wr_merge=merge_distance, creep_rate=_creep_rate(table, u0, du, wheel_load, material, p, ews, mtrack))
    arrs.update(_elastic_arrays(ews, [modal_dof.get(int(i), -1) for i in ws], static_correction, wheel_load,
                                _bearing_load(wheel_load, p)))
    arrs.update(_ring_arrays(mtrack, int(dof[ring[0]]) if ring else -1,
                             [topo.bodies[i].position[0] for i in ws], static_correction, wheel_load))
    arrays = Arrays(**arrs)
    # static Hertz approach on the branch that touches at u = 0
    i0 = int(round(-u0 / du))
    gaps = np.where(table[i0, :, F_VALID] > 0.5, table[i0, :, F_GAP], np.inf)
    k0 = int(np.argmin(gaps))
    pen = (wheel_load / table[i0, k0, X_KV]) ** (2.0 / 3.0)
    return Model(parameters=p, track=t, topology=topo, arrays=arrays, contact=contact, action_mode=action_mode,
                 dt=dt, material=material, contact_geometry=geo, static_wheel_load=wheel_load,
                 detailed_every=detailed_every, detailed_grid=detailed_grid, detailed_tol=detailed_tol,
                 config=cfg, elastic_wheelset=ews, elastic_track=mtrack,
                 static_penetration=pen)


def _bearing_load(wheel_load: float, p: VehicleParameters) -> float:
    """The journal bearing's static load [N] (`Model.bearing_load`)."""
    return wheel_load - 0.5 * p.wheelset_mass * GRAVITY


def _creep_rate(table, u0, du, wheel_load, material, p, ews=None, mtrack=None) -> float:
    """V × the fastest creep-damping rate: the spin mode, λ = 2 f11 r0² / (I_yy V) with
    f11 = G a b C11 at the static load (the integrator sub-divides its step when λ dt > 1.5);
    with elastic wheelsets also the creep damping on the modes' apparent mass at the contact,
    λ = f11 Σ_j φ_j² / V along x and y, doubled for accuracy rather than stability (hunting at
    410 km/h, 500 Hz modes: λ dt = 1.46 at dt = 0.5 ms puts the limit-cycle amplitude 2.3 % off
    the dt-converged one, λ dt = 0.73 within 0.01 %). With the ring track the rail head's
    apparent mass lies in series (the creep damper acts on the relative velocity: λ = f11 (1/m_w +
    1/m_r)/V), and that relaxation is kept inside RK4's stability interval with a margin, λ h ≤
    2.5 (of 2.79): its accuracy does not reach the motion (centred at 200 km/h, 4, 7 and 13
    sub-steps give the vertical force ripple within 0.01 %, the lateral force within 0.01 %)."""
    from rail_env.mbs.forces.wheel_rail_table import X_A1, X_B1, X_C11

    i0 = int(round(-u0 / du))
    k0 = int(np.argmin(np.where(table[i0, :, F_VALID] > 0.5, table[i0, :, F_GAP], np.inf)))
    n13 = wheel_load ** (1.0 / 3.0)
    f11 = material.G * table[i0, k0, X_A1] * table[i0, k0, X_B1] * n13 * n13 * table[i0, k0, X_C11]
    rate = 2.0 * f11 * p.wheel_radius ** 2 / p.wheelset_inertia_y
    inv_w = np.zeros(2)  # 1/apparent mass along x and y at the contact: wheel, rail
    if ews is not None:
        phi = ews.coupling_matrix
        inv_w = np.max(np.sum(phi[:6] ** 2, axis=1).reshape(2, 3)[:, :2], axis=0)
        rate = max(rate, 2.0 * f11 * float(np.max(inv_w)))
    if mtrack is not None:  # the sub-step rule is λ h ≤ 1.5 for `creep_rate`: 1.5/2.5 for λ h ≤ 2.5
        rate = max(rate, 0.6 * f11 * float(np.max(inv_w + ring_inverse_mass(mtrack))))
    return rate


#: explicit RK4 resolves a mode up to ω·dt = 2 (stability limit 2.83 on the imaginary axis)
ELASTIC_OMEGA_DT = 2.0
#: default mode limit of the elastic wheelsets [Hz]
ELASTIC_MAX_FREQUENCY = 500.0


def _elastic_wheelset(ews, fmax, dt):
    """The elastic wheelset cut off at ``fmax`` [Hz] (default: ω·dt ≤ 2, at most 500 Hz), checked
    against RK4 at ``dt``."""
    from rail_env.mbs.elastic_wheelset import ElasticWheelset

    if ews is None:
        ews = ElasticWheelset.default()
    if not isinstance(ews, ElasticWheelset):
        raise ValueError(f"elastic_wheelset: expected an ElasticWheelset, got {type(ews).__name__}")
    limit = ELASTIC_OMEGA_DT / (2 * np.pi * dt)
    if fmax is None:
        fmax = min(ELASTIC_MAX_FREQUENCY, limit, ews.basis.max_frequency)
    fmax = v.in_range("wheelset_max_frequency", fmax, 1.0, ews.basis.max_frequency)
    cut = ews.cut_off(fmax) if fmax < ews.basis.max_frequency else ews
    if cut.n_modes == 0:
        raise ValueError(f"wheelset_max_frequency: no elastic mode of the wheelset lies below {fmax} Hz "
                         f"(the lowest is {ews.basis.frequencies[0]:.0f} Hz)")
    top = float(cut.basis.frequencies[-1])
    if top > limit * (1 + 1e-12):
        raise ValueError(f"wheelset_max_frequency: the modes up to {fmax:.0f} Hz reach {top:.0f} Hz, which needs an "
                         f"RK4 step dt ≤ {ELASTIC_OMEGA_DT / (2 * np.pi * top):.2e} s (ω·dt ≤ {ELASTIC_OMEGA_DT}); "
                         f"at dt = {dt} s keep wheelset_max_frequency below {limit:.0f} Hz")
    return cut


#: default ring-track mode limit beyond the RK4 rule [Hz]: none (the rule gives 637 Hz at 0.5 ms)
TRACK_MAX_FREQUENCY = 3000.0


def _modal_track(track, fmax, dt):
    """The ring track reduced to its block modes below ``fmax`` [Hz] (default ω·dt ≤ 2, checked
    against RK4 at ``dt``; `track.modal`)."""
    from rail_env.mbs.track.modal import modal_track

    limit = ELASTIC_OMEGA_DT / (2 * np.pi * dt)
    if fmax is None:
        fmax = min(TRACK_MAX_FREQUENCY, limit)
    fmax = v.in_range("track_max_frequency", fmax, 1.0, TRACK_MAX_FREQUENCY)
    if fmax > limit * (1 + 1e-12):
        raise ValueError(f"track_max_frequency: modes up to {fmax:.0f} Hz need an RK4 step dt ≤ "
                         f"{ELASTIC_OMEGA_DT / (2 * np.pi * fmax):.2e} s (ω·dt ≤ {ELASTIC_OMEGA_DT}); at dt = {dt} s "
                         f"keep track_max_frequency below {limit:.0f} Hz")
    return modal_track(track, fmax)


def ring_inverse_mass(mtrack) -> np.ndarray:
    """(2,) largest 1/apparent mass [1/kg] of the kept track modes at a rail crown along x and y
    over the sleeper bay: Σ_k ψ_k² (ψ_k the mode's crown motion, unit modal mass)."""
    out = np.zeros(2)
    dx = mtrack.track.parameters.sleeper_spacing
    for x in np.linspace(0.0, dx, 5)[:-1]:
        for c in (0, 1):
            e = np.zeros(4)
            e[c] = 1.0
            out[c] = max(out[c], float(np.sum(mtrack.modal_load([x], [0], [e]) ** 2)))
    return out


def _with_ring(topo, n_modes: int):
    """The topology on the ring track: no simple track bodies (their springs go with them), one
    RING body (the distance and ``n_modes`` modes) under all wheelsets, appended last."""
    from rail_env.mbs.vehicle import Topology

    drop = {b for b in topo.tracks if b != GROUND}
    if drop:
        raise ValueError("track_model: build the elastic track on a topology without simple track bodies")
    ring = Body("ring_track", RING, 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), held=("s",), n_modes=n_modes)
    return dataclasses.replace(topo, bodies=topo.bodies + (ring,), tracks=(len(topo.bodies),) * len(topo.wheelsets))


def _ring_arrays(mtrack, rdof: int, x_ws, static_correction: bool = True, wheel_load: float = 0.0) -> dict:
    """The RING arrays of `Arrays` (empty without a ring track); the wheelsets' contacts at
    x_i0 = l_R/2 + x_i (x_i their position in the coach frame), the cut modes' coupling between
    them under the static ``wheel_load`` [N] on every wheel (vertical)."""
    e_i, e_f = np.zeros(1, np.int64), np.zeros(0)
    if mtrack is None:
        return {"rt_dof": -1, "rt_x0": np.zeros(len(x_ws)), "rt_mode_ptr": e_i, "rt_rail_ptr": e_i,
                "rt_rail_mode": np.zeros(0, np.int64), "rt_phi_ptr": e_i, "rt_phi": e_f, "rt_head": np.zeros((4, 0)),
                "rt_mode_c": np.zeros(0, np.int64), "rt_mode_sin": np.zeros(0, np.int64), "rt_cos": np.ones(2),
                "rt_sin": np.zeros(2), "rt_dk": 0.0, "rt_cmax": 0, "rt_crown": np.zeros(2),
                "rt_res": np.zeros((1, 2, 4, 4)), "rt_xres": np.zeros((1, len(x_ws), 2, 4)), "rt_bay": 1.0,
                "rt_omega2": e_f, "rt_damp_ptr": e_i, "rt_damp": e_f}
    from rail_env.mbs.track.modal import N_BAY

    tr = mtrack.track
    args = tr.kernel_args
    x0 = 0.5 * tr.ring_length + np.asarray(x_ws, float)
    n_ws = len(x0)
    xres = np.zeros((N_BAY, n_ws, 2, 4))
    if static_correction:
        load = np.tile([0.0, 0.0, -wheel_load, 0.0], (2 * n_ws, 1))
        xres = mtrack.cross_residual(np.repeat(x0, 2), np.tile([0, 1], n_ws), load).reshape(N_BAY, n_ws, 2, 4)
    return {"rt_dof": rdof, "rt_x0": x0, "rt_xres": xres,
            "rt_mode_ptr": mtrack.mode_ptr, "rt_rail_ptr": mtrack.rail_ptr, "rt_rail_mode": mtrack.rail_mode,
            "rt_phi_ptr": mtrack.phi_ptr, "rt_phi": mtrack.phi, "rt_head": args[5], "rt_mode_c": args[6],
            "rt_mode_sin": args[7], "rt_cos": args[8], "rt_sin": args[9], "rt_dk": float(args[10]),
            "rt_cmax": int(args[11]), "rt_crown": mtrack.crown_y,
            "rt_res": mtrack.residual if static_correction else np.zeros_like(mtrack.residual),
            "rt_bay": float(tr.parameters.sleeper_spacing), "rt_omega2": mtrack.omega ** 2,
            "rt_damp_ptr": mtrack.damping_ptr, "rt_damp": mtrack.damping}


def _with_modes(topo, n_modes: int):
    """The topology with a MODAL body (``n_modes`` coordinates) for each wheelset, appended after
    all other bodies so that the rigid coordinates keep their indices."""
    extra = tuple(Body(f"{topo.bodies[w].name}_modes", MODAL, 0.0, (0.0, 0.0, 0.0), topo.bodies[w].position,
                       parent=w, n_modes=n_modes) for w in topo.wheelsets)
    return dataclasses.replace(topo, bodies=topo.bodies + extra)


def _bearing_modes(ews, modal_dof: dict, p: VehicleParameters):
    """point_modes(body, offset) for `spring_damper.build`: the modal columns of the displacement
    of a point on an elastic wheelset — its journal centres (the bearings; the primary springs
    attach there) — as [(coordinate, (3,) values)]; none for other bodies."""
    names = ews.coupling_coordinates
    rows = {+1: [names.index(f"bearing_left.{a}") for a in "xyz"],
            -1: [names.index(f"bearing_right.{a}") for a in "xyz"]}
    journal = float(abs(ews.coupling_points[2, 1]))
    phi = ews.coupling_matrix

    def point_modes(body, offset):
        if body not in modal_dof:
            return []
        ax, ay, az = offset
        if abs(abs(ay) - journal) > 0.01 or abs(ax) > 1e-9 or abs(az) > 1e-9:
            raise ValueError(f"wheelsets: an element attaches to an elastic wheelset at {tuple(offset)} m; its "
                             f"modes couple at the journal centres (0, ±{journal}, 0) m only")
        r = rows[1 if ay > 0 else -1]
        m0 = int(modal_dof[body])
        return [(m0 + j, phi[r, j]) for j in range(phi.shape[1])]

    return point_modes


def _elastic_arrays(ews, mdof, static_correction: bool = True, wheel_load: float = 0.0,
                    bearing_load: float = 0.0) -> dict:
    """The MODAL arrays of `Arrays` (empty for rigid wheelsets)."""
    import scipy.sparse as sp

    out = {"ws_mdof": np.array(mdof, dtype=np.int64)}
    if ews is None:
        e_i, e_f = np.zeros(0, np.int64), np.zeros(0)
        return {**out, "ew_phi": np.zeros((2, 6, 0)), "ew_node": np.zeros(2), "ew_omega": e_f, "ew_zeta": 0.0,
                "ew_k": e_f, "ew_kj": e_f, "ew_partner": e_i, "ew_fc": e_f, "ew_g_ptr": np.zeros(1, np.int64),
                "ew_g_col": e_i, "ew_g_val": e_f, "ew_p_ptr": np.zeros(1, np.int64), "ew_p_col": e_i,
                "ew_p_val": e_f, "ew_res": np.zeros((2, 3, 3)),
                "ew_res_static": np.zeros((2, 3))}
    names = ews.coupling_coordinates
    phi = ews.coupling_matrix
    rows = [[names.index(f"wheel_rail_{side}.{c}") for c in ("x", "y", "z", "roll", "pitch", "yaw")]
            for side in ("left", "right")]
    n = ews.n_modes
    G = ews.gyroscopic_matrix if ews.gyroscopic else np.zeros((n, n))
    P = ews.spin_stiffness if ews.gyroscopic else np.zeros((n, n))
    fc = ews.centrifugal_load if ews.gyroscopic else np.zeros(n)
    Gs, Ps = sp.csr_matrix(G), sp.csr_matrix(P)
    node = ews.coupling_positions[0]
    res, res_static = np.zeros((2, 3, 3)), np.zeros((2, 3))
    if static_correction:
        R = ews.residual_flexibility
        for s, side in enumerate(("left", "right")):
            sel = [names.index(f"wheel_rail_{side}.{c}") for c in ("y", "z", "roll")]
            res[s] = R[np.ix_(sel, sel)]
            F = ews.static_loads(wheel_load, bearing_load)
            F[names.index(f"wheel_rail_{side}.z")] = 0.0  # its own load is the series compliance's
            res_static[s] = R[sel] @ F
    return {**out, "ew_phi": np.ascontiguousarray(phi[rows]), "ew_node": np.array([-node[2], abs(node[1])]),
            "ew_omega": np.ascontiguousarray(ews.omega), "ew_zeta": float(ews.damping_ratio),
            "ew_k": np.ascontiguousarray(ews.k), "ew_kj": np.ascontiguousarray(ews.k * ews.j_sign),
            "ew_partner": np.ascontiguousarray(ews.partner, dtype=np.int64),
            "ew_fc": np.ascontiguousarray(fc, dtype=float),
            "ew_g_ptr": Gs.indptr.astype(np.int64), "ew_g_col": Gs.indices.astype(np.int64),
            "ew_g_val": Gs.data.astype(float), "ew_p_ptr": Ps.indptr.astype(np.int64),
            "ew_p_col": Ps.indices.astype(np.int64), "ew_p_val": Ps.data.astype(float), "ew_res": res,
            "ew_res_static": res_static}


def _contact_table(geometry, p: VehicleParameters, material: Material):
    if isinstance(geometry, str) and geometry == "synthetic":
        geometry = {}
    if isinstance(geometry, dict):
        allowed = set(inspect.signature(synthetic_table).parameters) - {"r0"}
        unknown = set(geometry) - allowed
        if unknown:
            raise ValueError(f"geometry: unknown keys {sorted(unknown)} of the synthetic table; allowed are "
                             f"{sorted(allowed)}")
        if "conicity" in geometry:
            v.in_range("geometry['conicity']", geometry["conicity"], 0.0, 0.6, low_open=True)
        tab, u0, du = synthetic_table(r0=p.wheel_radius, **geometry)
        return tab, u0, du, None
    from rail_env.mbs.forces.wheel_rail_table import fast_table

    return fast_table(geometry, material, p.wheel_radius)


def static_state(model: Model, n: int = 1, *, speed: float, lateral: float = 0.0, yaw: float = 0.0,
                 speed_rate: float = 0.0, mu=None) -> State:
    """N coaches in static equilibrium on the track at ``speed`` [m/s], the wheelsets shifted by
    ``lateral`` [m] and yawed by ``yaw`` [rad] (scalars or (N, n_ws) arrays) — the kick; ``mu``:
    friction coefficient [-], a scalar or (N,) (default: the model's)."""
    n = int(v.in_range("n", n, 1, 1e7))
    speed = v.positive("speed", speed)
    mu = np.broadcast_to(v.finite_array("mu", model.parameters.friction_coefficient if mu is None else mu),
                         (n,)).copy()
    if not np.all((mu > 0.0) & (mu <= MU[1])):  # the model takes any μ > 0; users' calls ask MU
        raise ValueError(f"mu: must lie in (0, {MU[1]}], got {mu}")
    a = model.arrays
    Q0 = model.static_wheel_load
    zt = 0.0 if model.track.rigid else -2 * Q0 / model.track.k_z
    lat = np.broadcast_to(np.asarray(lateral, float), (n, model.n_wheelsets))
    yw = np.broadcast_to(np.asarray(yaw, float), (n, model.n_wheelsets))
    y = np.zeros((n, model.n_y))
    z0, _ = rigid_pose(model, 0.0, 0.0, 2 * Q0)
    for i, b in enumerate(model.bodies):
        d = a.dof[i]
        if b.kind in (RIGID6, WHEELSET):  # the coach sinks with the track and the Hertz approach
            y[:, d + 2] = zt + z0
        elif b.kind == TRACK3:
            y[:, d + 1] = zt
    cache = {}
    for m_ in range(n):
        for j, d in enumerate(a.ws_dof):
            key = (float(lat[m_, j]), float(yw[m_, j]))
            if key not in cache:
                cache[key] = rigid_pose(model, *key, 2 * Q0)
            zj, roll = cache[key]
            y[m_, d + 1] = lat[m_, j]
            y[m_, d + 2] = zt + zj
            y[m_, d + 3] = roll
            y[m_, d + 5] = yw[m_, j]
            y[m_, a.n_q + d + 4] = speed / model.rolling_radius
    if model.elastic_wheelset is not None:  # the wheelsets' modes in their static deflection
        eta = static_modes(model, speed / model.rolling_radius)
        for m0 in a.ws_mdof:
            y[:, m0:m0 + eta.size] = eta
    if model.elastic_wheelset is not None or model.elastic_track is not None:
        settled = {}
        for m_ in range(n):
            key = (y[m_].tobytes(), float(mu[m_]))
            if key not in settled:
                settled[key] = (preload_track(model, y[m_], speed, float(mu[m_])) if model.elastic_track is not None
                                else settle_wheelsets(model, y[m_], speed, float(mu[m_])))
            y[m_] = settled[key]
    return State(y=y, t=np.zeros(n), speed=np.full(n, speed), speed_rate=np.full(n, float(speed_rate)),
                 nadal_timer=np.zeros((n, model.n_wheelsets, 2)), derailed=np.zeros(n, bool),
                 diverged=np.zeros(n, bool), reason=np.zeros(n, np.int64), mu=mu)


def static_modes(model: Model, chi_dot: float) -> np.ndarray:
    """(n_m,) static modal coordinates q* [m sqrt(kg)] of an elastic wheelset of ``model`` under
    the static wheel loads at the contacts and the primary springs' preload at the bearings
    (balanced with the wheelset's weight; inertia relief, so gravity on the free–free modes is
    nil), spinning at ``chi_dot`` [rad/s]: K(χ̇) q* = f + χ̇² f_c."""
    ews = model.elastic_wheelset
    q0 = model.static_wheel_load
    F = ews.static_loads(q0, model.bearing_load)
    _, _, K = ews.system_matrices(chi_dot)
    fc = ews.centrifugal_load if ews.gyroscopic else 0.0
    return np.linalg.solve(K, ews.coupling_matrix.T @ F + chi_dot ** 2 * fc)


def settle_wheelsets(model: Model, y, speed: float, mu: float, tol: float = 1e-10, max_iter: int = 20):
    """The state ``y`` (n_y,) with each elastic wheelset's height, roll and modes in equilibrium
    at ``speed`` [m/s] and friction ``mu``, all else held: Newton with backtracking on those
    coordinates' generalised forces from the model's own right-hand side (so the contact moments
    about the coupling node, the static correction, the bearings' preload, the spin terms and
    the creep forces of the deformed wheels all enter; `static_modes` is the first guess). First
    frictionless (robust: the saturating creep law spoils the Jacobian at low speed), then with
    ``mu`` from there. Steps below ``tol`` [m, rad, m sqrt(kg)] end a phase. Where height and
    roll do not settle (a kick into flange contact: the gap is not smooth in them), only the
    modes are settled on the rigid pose; if even they do not, the first guess is returned with
    a RuntimeWarning (the run starts with a transient)."""
    import warnings

    a = model.arrays
    nm = 0 if model.elastic_wheelset is None else model.elastic_wheelset.n_modes
    modes = [i for m0 in a.ws_mdof if m0 >= 0 for i in range(m0, m0 + nm)]
    # rigid wheelsets too on a ring track (its residual flexibility is in series with the contact)
    full = [i for d, m0 in zip(a.ws_dof, a.ws_mdof) if m0 >= 0 or a.rt_dof >= 0 for i in (d + 2, d + 3)] + modes
    for idx in (full, modes):
        if not idx:
            continue
        y1, ok = _newton_settle(model, y, speed, 1e-9, np.array(idx, dtype=np.int64), tol, max_iter)
        if ok:
            y2, ok = _newton_settle(model, y1, speed, mu, np.array(idx, dtype=np.int64), tol, max_iter)
            return y2 if ok else y1
    warnings.warn(f"settle_wheelsets: the elastic wheelsets' static equilibrium did not converge in {max_iter} "
                  "Newton steps; the run starts from the modes' static deflection with a transient",
                  RuntimeWarning, stacklevel=2)
    return np.array(y, dtype=float)


def preload_track(model: Model, y, speed: float, mu: float, n_iter: int = 3):
    """The state ``y`` (n_y,) on a ring track in static equilibrium: the track's modes in their
    static deflection under the contact loads (`ModalTrack.static_modes`, the forces of the rail
    on the wheels reversed, moved to the crowns), the coach lowered with the rails (each
    wheelset by its crowns' sink, the other bodies by the mean), the wheelsets settled on them
    (`settle_wheelsets`); ``n_iter`` rounds of that fixed point (the test of the static
    receptance checks the result against the assembled track's K q = Q)."""
    from rail_env.mbs.bodies import ring_heads
    from rail_env.mbs.forces.wheel_rail import crown_loads, generalised_forces

    a, mt = model.arrays, model.elastic_track
    r0, nk, n_ws = a.rt_dof, mt.n_modes, model.n_wheelsets
    y = np.array(y, dtype=float)
    x = np.repeat(a.rt_x0 + y[r0], 2)
    rails = np.tile([0, 1], n_ws)
    d = np.zeros((1, n_ws, 2, 4))

    def crown_z(yy):
        ring_heads(a, yy[None], d, np.zeros_like(d))
        return d[0, :, :, 2].copy()

    for _ in range(n_iter):
        Q, W = np.zeros((1, a.n_q)), np.zeros((1, n_ws, 2, N_OUT))
        generalised_forces(a, y[None], np.array([speed]), np.array([mu]), Q, W)
        loads = crown_loads(a, W[0])[0].reshape(-1, 4)
        z_before = crown_z(y)
        y[r0 + 1:r0 + 1 + nk] = mt.static_modes(x, rails, loads)
        dz = crown_z(y) - z_before
        for i, b in enumerate(model.bodies):
            if b.kind == RIGID6:
                y[a.dof[i] + 2] += dz.mean()
        for j, dw in enumerate(a.ws_dof):
            y[dw + 2] += dz[j].mean()
            y[dw + 3] += (dz[j, 0] - dz[j, 1]) / (2.0 * a.rt_crown[0])
        y = settle_wheelsets(model, y, speed, mu)
    return y


def _newton_settle(model: Model, y, speed: float, mu: float, idx, tol: float, max_iter: int):
    """(state, converged) of `settle_wheelsets`' Newton over the coordinates ``idx`` at ``mu``."""
    from rail_env.mbs.rhs import _work, rhs

    a = model.arrays
    y = np.array(y, dtype=float)
    w = _work(a)
    ydot = np.zeros_like(y)
    u = np.zeros(a.n_act)
    hq, hw = np.zeros(a.n_q), np.zeros(w[1].shape)

    def forces(yy):
        rhs(a, yy, speed, 0.0, u, mu, hq, hw, ydot, w)
        return w[0][idx].copy()

    h = 1e-8
    f0 = forces(y)
    for _ in range(max_iter):
        J = np.empty((idx.size, idx.size))
        for c, i in enumerate(idx):
            yp = y.copy()
            yp[i] += h
            J[:, c] = (forces(yp) - f0) / h
        dx = np.linalg.lstsq(J, -f0, rcond=None)[0]
        t = 1.0
        while t >= 1e-3:  # backtracking: the residual must fall (a contact may open on a full step)
            yt = y.copy()
            yt[idx] += t * dx
            ft = forces(yt)
            if np.all(np.isfinite(ft)) and np.linalg.norm(ft) < np.linalg.norm(f0):
                break
            t *= 0.5
        else:
            return y, False
        y, f0 = yt, ft
        if np.max(np.abs(t * dx)) < tol:
            return y, True
    return y, False


def rigid_pose(model: Model, lateral: float, yaw: float = 0.0, load: float = 0.0) -> tuple[float, float]:
    """(z [m], roll [rad]) of a rigid wheelset at ``lateral`` shift and ``yaw`` on rigid rails:
    the roll for which both wheels touch at once, and z for which they just touch (``load`` = 0)
    or carry ``load`` [N] together (the Hertz approach included)."""
    from scipy.optimize import brentq

    from rail_env.mbs.forces.wheel_rail import min_gap, vertical_load

    a = model.arrays
    tab, u0, du = a.wr_table, a.wr_u0, a.wr_du

    def gaps(roll):
        return min_gap(tab, u0, du, lateral, roll, yaw, 0.0), min_gap(tab, u0, du, -lateral, -roll, -yaw, 0.0)

    def f(roll):
        gl, gr = gaps(roll)
        return gl - gr

    f0 = f(0.0)
    if abs(f0) < 1e-12:
        roll = 0.0
    else:  # the rigid roll is below 15 mrad up to flange climb (S1002/UIC60)
        lo, hi = (0.0, 0.02) if f0 < 0 else (-0.02, 0.0)
        roll = brentq(f, lo, hi, xtol=1e-12) if f(lo) * f(hi) < 0 else 0.0
    z = -min(gaps(roll))
    if load > 0.0:
        def g(dz):
            return (vertical_load(tab, u0, du, lateral, roll, yaw, z + dz, a.wr_merge)
                    + vertical_load(tab, u0, du, -lateral, -roll, -yaw, z + dz, a.wr_merge) - load)

        z += brentq(g, -2e-3, 0.0, xtol=1e-12)
    return z, roll


def reset_members(state: State, mask, new: State) -> State:
    """Replace the members selected by ``mask`` (N,) bool with those of ``new`` (a State with
    either N or mask.sum() members), in place; returns ``state``."""
    mask = np.asarray(mask, bool)
    if mask.shape != (state.n,):
        raise ValueError(f"mask: expected shape ({state.n},), got {mask.shape}")
    sel = slice(None) if new.n == state.n else np.arange(new.n)
    if new.n not in (state.n, int(mask.sum())):
        raise ValueError(f"new: expected {state.n} or {int(mask.sum())} members, got {new.n}")
    for f in MEMBER_FIELDS:
        src = getattr(new, f)
        if f == "mu" and (src is None or state.mu is None):
            continue  # filled with the model's μ by `step`
        getattr(state, f)[mask] = src[mask] if new.n == state.n else src[sel]
    return state


def with_options(model: Model, **changes) -> Model:
    """A variant of ``model`` (dataclasses.replace) — e.g. another step size."""
    return dataclasses.replace(model, **changes)


__all__ = ["Model", "State", "Arrays", "build_model", "static_state", "static_modes", "settle_wheelsets",
           "preload_track", "reset_members", "N_OUT"]
