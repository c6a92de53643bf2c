"""``HuntingEnv``: RailEnv/Hunting-v0 as a single Gymnasium environment (the batch core, N = 1)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from rail_env.envs.config import HuntingConfig
from rail_env.envs.vector import HuntingBatch, check_action


class HuntingEnv(gym.Env):
    """Suppress the hunting of a high-speed coach and cut the frictional power of its wheels.

    ## Description
    The passenger coach of the paper (carbody, two bolsters, two bogie frames, four rigid wheelsets;
    S1002 wheels on UIC60 rails inclined 1:40, μ = 0.3) runs on straight simple track (one
    rigid track body per wheelset on springs and dampers, paper Fig. 6) at 410 km/h — above its
    critical speed, so that the passive coach, once disturbed, settles into the hunting limit
    cycle of paper §3.2 (combined lateral and yaw motion of the wheelsets with flange contact near
    ±6.5 mm, Fig. 15). The agent commands actuators in the suspension to damp the hunting and to
    lower the power dissipated by friction in the eight wheel–rail contacts (the driver of wear).
    The dynamics are those of ``rail_env.mbs`` (issue #4), with the fast contact model by default
    (precomputed S1002/UIC60 contact geometry and a fast creep law) or the detailed non-Hertzian
    one; the explicit RK4 integrator sub-steps inside each control period (``model.dt``: 1 ms,
    ten sub-steps per 10 ms action; ``model_options={"dt": 5e-4}`` gives rail_env.mbs's default).

    **How the passive configuration hunts.** The task coach is rail_env.mbs's passive hunting
    coach (``rail_env.mbs.parameters.passive_hunting_parameters()``): the reference coach
    (Manchester benchmark vehicle 1 suspension, dry-friction carbody–bolster yaw joints) without
    its yaw dampers. With the reference yaw dampers (4.9 MN s/m) the coach is stable up to about
    500–530 km/h; without them its nonlinear critical speed is about 175–200 km/h (run-down and
    speed sweep, issue #4), so
    at the default 410 km/h (paper §3.2) the random initial kick grows within about a second into
    the hunting limit cycle with flange contact on both sides at about ±7 mm (paper Fig. 15:
    flange bends near ±6.5 mm) and stays there — with a zero action, since the actuators act in
    parallel with the passive suspension and add nothing at a = 0 (``rail-env demo`` shows it; a
    test checks the limit cycle). In ``"semi_active"`` the yaw dampers are fitted and are the
    actuated elements (the agent sets their coefficient). ``model_options={"yaw_dampers": True}``
    fits the passive yaw dampers in the other modes (the "passive yaw dampers" baseline: the kick
    settles below 1 mm, far from the flanges); any field of ``VehicleParameters`` or
    ``TrackParameters`` can be set that way. A good controller keeps the wheelsets off the
    flanges (``info["hunting_amplitude"]`` of a few mm at most) at lower frictional power.

    ## Action space
    ``Box(-1, 1, (4,), float32)``; actions outside are clipped, non-finite actions raise ValueError.
    Components by ``action_mode``:

    - ``"yaw_damper"`` (default): force of the four yaw-damper actuators between carbody and bogie
      frames (bogie 0 left, bogie 0 right, bogie 1 left, bogie 1 right; longitudinal, ±1.25 m from
      the centre line), F = a · ``force_limit`` (default 20 kN); a positive force pushes the
      bogie-frame end forward (+x) and the carbody end backward (the sign of a yaw damper's
      tension), in parallel with the passive yaw damper.
    - ``"semi_active"``: damping coefficient of the same four (Maxwell) dampers,
      c = c_min + (a + 1)/2 · (c_max − c_min), ``damping_range`` default (50 kN s/m, 5 MN s/m).
    - ``"suspension"``: active primary yaw (steering) torque on each wheelset 0..3,
      T = a · ``torque_limit`` (default 10 kN m) between wheelset and bogie frame, positive
      turning the wheelset to the left (counter-clockwise seen from above) and the bogie frame
      to the right.

    ## Observation space
    ``observation="sensors"`` (default): ``Box(-10, 10, (19,), float32)``, what sensors on a real
    vehicle give, each divided by the scale given and clipped to ±10:

    | index | quantity | unit | scale |
    |---|---|---|---|
    | 0–3 | lateral displacement of wheelset 0..3 relative to its bogie frame | m | 5 mm |
    | 4–7 | yaw angle of wheelset 0..3 relative to its bogie frame | rad | 5 mrad |
    | 8–9 | lateral acceleration of bogie frame 0, 1 | m/s² | 5 m/s² |
    | 10–11 | yaw rate of bogie frame 0, 1 | rad/s | 0.1 rad/s |
    | 12 | lateral acceleration of the carbody at its centre of gravity | m/s² | 1 m/s² |
    | 13 | yaw rate of the carbody | rad/s | 0.01 rad/s |
    | 14–17 | yaw-damper strokes (same order as the actions) | m | 5 mm |
    | 18 | running speed | m/s | 100 m/s |

    ``observation="full"``: the 19 sensor channels followed by the full state of the model — the
    free coordinates q except the wheelset spin angles, then all free rates q̇ (10 mm or 10 mrad,
    0.1 m/s or 0.1 rad/s, spin rates 300 rad/s as scales), clipped to ±10: ``Box(-10, 10, (125,))``
    for the task coach.

    ## Rewards
    Each step: r = −P/P_ref − w · mean(u²), with P the total frictional power of the 8 wheel–rail
    contacts [W] at the end of the step, P_ref = ``power_reference`` (default 50 kW: with
    rail_env 0.1 the passive hunting coach at 410 km/h dissipates about 77 kW on average, the
    centred coach about 2.5 kW from spin creepage), u the normalised actuator commands (a, or
    (a + 1)/2 for ``"semi_active"``) and w = ``effort_weight`` (default 0.1). On derailment or
    divergence the step's reward is −``failure_penalty`` (default 100) instead.

    ## Starting state
    Centred steady running at the episode's speed and friction, then every wheelset shifted
    laterally by an independent uniform draw in ±``disturbance`` (default 4 mm), at rest laterally.
    With ``speed_range_kmh`` / ``mu_range`` the speed and the friction coefficient are drawn
    uniformly per episode. ``reset(options=...)`` accepts ``speed_kmh``, ``mu``, ``lateral``
    ((4,) [m]) and ``yaw`` ((4,) [rad], default 0) to fix them.

    ## Episode end
    Termination on derailment (the criterion of ``rail_env.mbs``: Nadal Y/Q limit exceeded long
    enough, or flange climb) or numerical divergence of the integration (``info["diverged"]``).
    Truncation at the time limit: 500 steps (5 s at 100 Hz) with ``gym.make``
    (``max_episode_steps`` to change it).

    ## Info
    ``sim_time`` [s]; ``speed`` [m/s]; ``mu``; ``frictional_power`` (4, 2) [W] per wheel (wheelset,
    side 0 = left, 1 = right); ``total_frictional_power`` [W]; ``contact_force`` (4, 2, 3) [N]
    (rail on wheel, track frame x/y/z); ``y_over_q`` (4, 2) Nadal ratio Y/Q (Y the wheel's lateral
    force on the rail, positive towards the rail's field side); ``wheelset_lateral``
    (4,) [m] relative to the track centre line; ``hunting_amplitude`` (4,) [m], half the
    peak-to-peak wheelset lateral displacement over the last 0.5 s; ``action_effort`` mean(u²);
    solver flags ``derailed``, ``diverged``, ``converged`` (every contact solve converged).
    The read-outs of a diverged step are zeroed, never NaN. ``info="minimal"`` keeps only the
    per-member ``sim_time``, ``speed``, ``mu``, ``total_frictional_power``,
    ``hunting_amplitude``, ``derailed``, ``diverged``, ``converged`` (what training reads: the
    per-wheel arrays are most of the info's cost, and an RLlib env runner ships it every step).

    ## Arguments
    ``gym.make("RailEnv/Hunting-v0", **kwargs)`` with:
    ``speed_kmh=410.0`` [1, 600]; ``speed_range_kmh=None`` (lo, hi) km/h; ``mu=0.3`` [0.01, 1];
    ``mu_range=None``; ``contact="fast"`` | ``"detailed"``; ``action_mode="yaw_damper"`` |
    ``"semi_active"`` | ``"suspension"``; ``observation="sensors"`` | ``"full"``;
    ``control_hz=100.0`` [1, 10000]; ``disturbance=4e-3`` [m] [0, 0.02]; ``force_limit=20e3``
    [N]; ``damping_range=(50e3, 5e6)`` [N s/m]; ``torque_limit=10e3`` [N m];
    ``power_reference=50e3`` [W] [1, 1e9]; ``effort_weight=0.1``; ``failure_penalty=100.0``;
    ``model_options=None``: a dict of overrides for the rail_env.mbs model — any field of
    ``VehicleParameters`` or ``TrackParameters``, and ``dt``, ``creep``, ``fastsim_grid``,
    ``geometry`` of ``build_model`` (unknown names raise, listing the allowed ones);
    ``info="full"`` | ``"minimal"`` (see Info).
    Unknown names raise ``UnknownArgumentError`` (a TypeError and a ValueError) listing the
    allowed ones; values out of range raise ValueError naming the range.
    The vector version, ``gym.make_vec("RailEnv/Hunting-v0", num_envs=N)``, is
    :class:`rail_env.envs.HuntingVectorEnv`; the rerun recording is the wrapper
    :class:`rail_env.viz.recording.RerunRecorder`.

    ## Version history
    - v0: initial version (rail_env 0.1).
    """

    metadata = {"render_modes": []}

    def __init__(self, render_mode: str | None = None, **kwargs):
        if render_mode is not None:
            raise ValueError(f"render_mode: must be None (record with rail_env.viz.recording."
                             f"RerunRecorder instead), got {render_mode!r}")
        self.config = HuntingConfig.from_kwargs(**kwargs)
        self._batch = HuntingBatch(1, config=self.config)
        self.observation_space = self._batch.single_observation_space
        self.action_space = self._batch.single_action_space
        self._all = np.ones(1, bool)
        self.last_action = np.zeros(4)  #: clipped action of the last step

    @property
    def batch(self) -> HuntingBatch:
        """The physics-and-task core (N = 1) — for recorders and diagnostics."""
        return self._batch

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._batch.reset(self._all, self.np_random, options)
        self.last_action = np.zeros(4)
        return self._batch.observation()[0], _first(self._batch.info())

    def step(self, action):
        a = check_action(action, (4,))
        self.last_action = a
        reward, terminated = self._batch.step(a[None, :])
        return (self._batch.observation()[0], float(reward[0]), bool(terminated[0]), False,
                _first(self._batch.info()))


def _first(info: dict) -> dict:
    """Member 0 of a batched info dict (scalars as Python scalars)."""
    return {k: (v[0].item() if v.ndim == 1 else v[0]) for k, v in info.items()}
