"""The plant of the environment backed by ``rail_env.mbs``: N coaches, one ``State``, one ``step``.

A thin adapter (no physics here): it builds the `Model` once, keeps one batched `State`, calls
``rail_env.mbs.dynamics.step`` once per control period with the integrator sub-stepping inside,
and turns the model's outputs into the read-outs of ``_plant.Plant``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rail_env.envs._plant import SENSORS, PlantOptions
from rail_env.mbs import dynamics
from rail_env.mbs.config import DEFAULTS
from rail_env.mbs.forces.wheel_rail import O_ETA, O_PHI, O_XI
from rail_env.mbs.model import MEMBER_FIELDS, build_model, reset_members, static_state
from rail_env.mbs.parameters import TrackParameters, VehicleParameters

#: build_model keywords that model_options may set besides the parameter fields
_BUILD_KEYS = ("dt", "creep", "fastsim_grid", "geometry")
#: integrator step of the task [s] unless model_options sets "dt": 1 ms, the largest step at which
#: RK4 resolves the wheel-on-track contact modes (rail_env.mbs.integrators) — half the cost of
#: rail_env.mbs's 0.5 ms default, with the limit cycle at 410 km/h within 0.5 % in amplitude,
#: 0.1 % in frequency and 0.8 % in mean frictional power of a 0.1 ms reference (flange impacts
#: excite a 645 Hz mode that 1 ms does not resolve for the few steps they last: see
#: rail_env.mbs.integrators)
ENV_DT = DEFAULTS.env_dt


def _task_coach(action_mode: str) -> VehicleParameters:
    """The coach of the task: rail_env.mbs's passive hunting coach (the reference coach without
    yaw dampers, which hunts at 410 km/h) — except in "semi_active", where the yaw dampers are
    the actuated elements and so are fitted."""
    if action_mode == "semi_active":
        return VehicleParameters()
    from rail_env.mbs import parameters

    passive = getattr(parameters, "passive_hunting_parameters", None)
    return passive() if passive is not None else VehicleParameters(yaw_dampers=False)


def _build(options: PlantOptions):
    vp = {f.name for f in dataclasses.fields(VehicleParameters)}
    tp = {f.name for f in dataclasses.fields(TrackParameters)}
    mo = dict(options.model_options)
    unknown = sorted(set(mo) - vp - tp - set(_BUILD_KEYS))
    if unknown:
        raise ValueError(f"model_options: unknown name(s) {unknown}; allowed are the fields of "
                         f"VehicleParameters, TrackParameters and {list(_BUILD_KEYS)}")
    vehicle = dataclasses.replace(_task_coach(options.action_mode), **{k: mo[k] for k in mo if k in vp})
    track = TrackParameters(**{k: mo[k] for k in mo if k in tp})
    kw = {k: mo[k] for k in _BUILD_KEYS if k in mo}
    kw.setdefault("dt", ENV_DT)
    return build_model(vehicle, track, contact=options.contact, action_mode=options.action_mode, **kw)


class MbsPlant:
    """N coaches of ``rail_env.mbs`` (see ``_plant.Plant`` for the contract)."""

    def __init__(self, options: PlantOptions):
        self.num_envs = n = options.num_envs
        self.model = _build(options)
        m = self.model
        self.n_sub = max(1, round(options.control_period / m.dt))
        if abs(self.n_sub * m.dt - options.control_period) > 1e-9 * options.control_period + 1e-12:
            raise ValueError(f"control_hz: the control period {options.control_period} s must be a "
                             f"multiple of the integrator step {m.dt} s")
        self.state = static_state(m, n, speed=100.0)
        self.out = dynamics.StepOutput.allocate(m, n)
        self._command = np.zeros((n, m.n_act))
        dof = m.dof_index
        nq = m.n_q
        self._i_ws_y = np.array([dof(f"wheelset{i}", "y") for i in range(4)])
        self._i_ws_yaw = np.array([dof(f"wheelset{i}", "yaw") for i in range(4)])
        self._i_bg = {c: np.array([dof(f"bogie{j}", c) for j in range(2)]) for c in ("y", "roll", "yaw")}
        self._i_cb = {c: dof("carbody", c) for c in ("y", "yaw")}
        self._bogie_of = np.array([0, 0, 1, 1])
        self._x_ws = np.array([m.bodies[m.body_index(f"wheelset{i}")].position[0] for i in range(4)])
        p = m.parameters
        self._dx = np.array([p.semi_wheelbase, -p.semi_wheelbase] * 2)  # wheelset x − bogie x [m]
        self._dz = p.axle_height - p.bogie_cog_height  # wheelset centre below the bogie CoG [m]
        self.nq = nq
        # full state: q without the spin angles and held coordinates, then all free rates
        spin = {dof(f"wheelset{i}", "spin") for i in range(4)}
        free = [i for i in range(nq) if m.arrays.minv[i] > 0.0]
        self._i_full = np.array([i for i in free if i not in spin] + [nq + i for i in free])
        # typical magnitudes: 10 mm / 10 mrad, 0.1 m/s / 0.1 rad/s, spin rate ≈ V/r0 ≈ 250 rad/s
        rate_scale = np.full(nq, 0.1)
        rate_scale[sorted(spin)] = 300.0
        self._full_scale = np.concatenate([np.full(nq, 1e-2), rate_scale])[self._i_full]

    # -- commands ---------------------------------------------------------------------------------
    def reset(self, mask, *, speed, mu, lateral, yaw, lateral_velocity):
        m = self.model
        for i in np.flatnonzero(mask):
            new = static_state(m, 1, speed=float(speed[i]), lateral=lateral[i][None, :],
                               yaw=yaw[i][None, :], mu=float(mu[i]))
            one = np.zeros(self.num_envs, bool)
            one[i] = True
            reset_members(self.state, one, new)  # μ is a per-member state: one batch for all
            self.state.y[i, self.nq + self._i_ws_y] = lateral_velocity[i]
            self.out.wheel[i] = 0.0
            self.out.branch[i] = 0.0
            self.out.frictional_power[i] = 0.0
            self.out.yaw_damper_stroke[i] = 0.0
            self.out.yaw_damper_force[i] = 0.0
            self.out.acceleration[i] = 0.0
        # read-outs of the starting state: a zero-length step evaluates the outputs
        if mask.any():
            self._step(np.zeros_like(self._command), n_sub=0, members=np.asarray(mask, bool))

    def step(self, command):
        self._command = np.asarray(command, float)
        self._step(self._command, self.n_sub, np.ones(self.num_envs, bool))

    @property
    def mu(self) -> np.ndarray:
        """(N,) friction coefficient of each member [-] (the model state's)."""
        return self.state.mu

    def _step(self, command, n_sub, members):
        """One dynamics.step of all members, or of the selected ones (n_sub = 0 after a reset)."""
        if members.all():
            dynamics.step(self.model, self.state, command, n_sub, self.out)
            return
        s, o = self.state, self.out
        idx = np.flatnonzero(members)
        sub = dataclasses.replace(s, **{f: getattr(s, f)[idx] for f in MEMBER_FIELDS})
        res = dynamics.step(self.model, sub, command[idx], n_sub)
        for f in MEMBER_FIELDS:
            getattr(s, f)[idx] = getattr(sub, f)
        for f in ("wheel", "branch", "frictional_power", "yaw_damper_stroke", "yaw_damper_force",
                  "yaw_damper_line_stroke", "acceleration"):
            getattr(o, f)[idx] = getattr(res, f)

    # -- read-outs ----------------------------------------------------------------------------------
    def _q(self):
        return self.state.y[:, :self.nq]

    def _v(self):
        return self.state.y[:, self.nq:2 * self.nq]

    def sensors(self):
        q, v, acc = self._q(), self._v(), self.out.acceleration
        bg = self._bogie_of
        s = np.zeros((self.num_envs, len(SENSORS)))
        y_bg = q[:, self._i_bg["y"][bg]] + q[:, self._i_bg["yaw"][bg]] * self._dx \
            - q[:, self._i_bg["roll"][bg]] * self._dz  # bogie-frame point above the axle centre
        s[:, 0:4] = q[:, self._i_ws_y] - y_bg
        s[:, 4:8] = q[:, self._i_ws_yaw] - q[:, self._i_bg["yaw"][bg]]
        s[:, 8:10] = acc[:, self._i_bg["y"]]
        s[:, 10:12] = v[:, self._i_bg["yaw"]]
        s[:, 12] = acc[:, self._i_cb["y"]]
        s[:, 13] = v[:, self._i_cb["yaw"]]
        # stroke along the four yaw-damper lines, measured whether dampers are fitted or not (the
        # passive hunting coach has none, but the actuators of "yaw_damper" mode sit on those lines)
        s[:, 14:18] = self.out.yaw_damper_line_stroke
        s[:, 18] = self.state.speed
        return s

    def full_state(self):
        return self.state.y[:, self._i_full], self._full_scale

    def time(self):
        return self.state.t

    def wheelset_lateral(self):
        return self._q()[:, self._i_ws_y]

    def wheelset_lateral_velocity(self):
        """(N, 4) lateral velocity of each wheelset [m/s] (for phase portraits)."""
        return self._v()[:, self._i_ws_y]

    def wheelset_yaw(self):
        return self._q()[:, self._i_ws_yaw]

    def contact_position(self):
        """(N, 4, 2, 3) position of each wheel's heaviest contact patch [m]: x of its wheelset in
        the coach frame, y on the rail head in the track frame (0 where the wheel does not
        touch), z = 0 at the top of rail."""
        pos = np.zeros((self.num_envs, 4, 2, 3))
        pos[..., 0] = self._x_ws[None, :, None]
        pos[..., 1] = self.out.contact_lateral
        return pos

    def contact_force(self):
        return self.out.contact_force

    def frictional_power(self):
        return self.out.frictional_power

    def derailed(self):
        return self.state.derailed

    def diverged(self):
        return self.state.diverged

    def converged(self):
        """(N,) bool: not diverged, and for contact="detailed" every normal and tangential solve of
        the last step met its tolerance (the fast contact model is explicit: FASTSIM / creep law)."""
        ok = ~self.state.diverged
        info = self.out.info or {}
        if "converged" in info and np.shape(info["converged"]) == ok.shape:
            ok = ok & info["converged"]
        return ok

    def contact_fields_source(self) -> str:
        """What `contact_fields` shows, in words (the recorders log it beside the fields)."""
        if self.model.contact == "detailed":
            return ("contact='detailed': the fields the step used: the detailed element's last solve (its own "
                    "grid; non-Hertzian normal and steady-rolling tangential problem, paper eq. 29-43).")
        return ("contact='fast': the step's Hertz ellipse (the pressure the step used), with FASTSIM's "
                "traction, slip map and power density on a 24 x 24 grid at the step's creepages. The step's "
                "own tangential forces come from its creep law (" + self.model.config.creep + "; hybrid: Polach "
                "on the tread, a coarse FASTSIM on the flange), so the traction shown is an illustration: "
                "integrate it and it need not equal the step's force. Use contact='detailed' for the fields the "
                "dynamics used.")

    def contact_fields(self, member, contacts):
        """Fields of the heaviest patch of each requested wheel: for contact="detailed" those the
        detailed element computed in the last step (its grid); for "fast" FASTSIM's on a 24 × 24
        grid at the step's Hertz patch and creepages."""
        from rail_env.contact import fastsim

        el = (self.out.info or {}).get("element")
        if el is not None and el.n == self.num_envs:
            out = []
            for i, side in contacts:
                patches = el.fields(member, i, side)
                out.append(max(patches, key=lambda f: f["normal_force"]) if patches else None)
            return out
        out = []
        for i, side in contacts:
            patches = self.out.branch[member, i, side]  # (n_branch, 4): N, a, b, p0
            k = int(np.argmax(patches[:, 0]))
            N, a, b, p0 = patches[k]
            if N <= 0.0 or a <= 0.0 or b <= 0.0:
                out.append(None)
                continue
            w = self.out.wheel[member, i, side]
            sol = fastsim(a, b, creepage=(w[O_XI], w[O_ETA], w[O_PHI]), force=N,
                          mu=float(self.mu[member]), velocity=float(self.state.speed[member]),
                          material=self.model.material, nx=24, ny=24)
            pressure = p0 * np.sqrt(np.clip(1.0 - (sol.x / a) ** 2 - (sol.y / b) ** 2, 0.0, None))
            out.append({"pressure": pressure, "traction": sol.traction, "slip": sol.slip,
                        "power_density": sol.power_density})
        return out


def make_plant(options: PlantOptions) -> MbsPlant:
    """The plant of ``options`` backed by ``rail_env.mbs`` (the environment builds its plant
    through this function; the environment tests replace it by a test double)."""
    return MbsPlant(options)
