"""Recording wrappers for RailEnv environments — cross-cutting concerns stay out of the step.

- :class:`RerunRecorder` (single env): log every step to rerun — time series of forces, Y/Q,
  lateral displacements, actions and reward, the 3-D scene of the wheelsets on the rails with
  contact points and force arrows, and the contact-patch fields (pressure, traction, slip, power
  density) of selected contacts on the ``sim_time`` timeline. Recording is off unless the env is
  wrapped; the unwrapped env pays nothing.
- :class:`VectorRerunRecorder` (vector env): the same for one member of a ``HuntingVectorEnv``
  (autoresets included: the member's final step is logged from ``final_info``).

The recorder itself (``rail_env.viz.rerun.Recorder``) is imported lazily: it needs the ``viz``
extra (rerun-sdk). These wrappers live in viz, the layer to the right of the envs: they read an
env, the env knows nothing of them.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

#: which contact patches get their fields logged
FIELD_SETS = {
    "none": (),
    "front": ((0, 0), (0, 1)),  # both wheels of the leading wheelset
    "paper": ((0, 1),),  # the right wheel of the front wheelset (paper §3)
    "all": tuple((i, s) for i in range(4) for s in range(2)),
}
_SIDES = ("left", "right")


class _Logging:
    """What both recorders share: the recorder, the continuing sim_time, one logging call."""

    def _setup(self, path, spawn, url, fields, every, recorder, field_every=1):
        config = getattr(self.env.unwrapped, "config", None)
        if getattr(config, "info", "full") != "full":
            raise ValueError("env: a recorder logs the per-wheel forces, powers and displacements of the info "
                             "dict; make the env with info='full' (the default), not info='minimal'")
        if fields not in FIELD_SETS:
            raise ValueError(f"fields: must be one of {sorted(FIELD_SETS)}, got {fields!r}")
        for name, value in (("every", every), ("field_every", field_every)):
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name}: must be an integer >= 1, got {value!r}")
        self.field_every = field_every
        self.contacts = FIELD_SETS[fields]
        if recorder is None:
            from rail_env.viz.rerun import Recorder

            names = tuple(f"wheelset{i}/{_SIDES[s]}" for i, s in self.contacts)
            recorder = Recorder(path, spawn=spawn, url=url, fields=names)
        self.recorder = recorder
        plant = getattr(getattr(self.env.unwrapped, "batch", None), "plant", None)
        if self.contacts and hasattr(plant, "contact_fields_source") and hasattr(recorder, "log_note"):
            recorder.log_note("contact_fields", plant.contact_fields_source())
        self.every = every
        self._steps = 0
        self._logged = 0  #: logged instants (the fields go with every field_every-th)
        self._t0 = 0.0  #: sim_time offset of the current episode [s]
        self._t_last = 0.0

    def _new_episode(self):
        self._t0 = self._t_last

    def _log(self, info, action, reward, plant, member, live=True):
        """Log member ``member`` from ``info`` (its per-member values) and, when ``live`` (the
        plant still holds that state), the plant's yaw, contact positions and fields."""
        t = self._t0 + float(info["sim_time"])
        self._t_last = t
        ok = live and not info["diverged"]
        yaw = plant.wheelset_yaw()[member] if ok and hasattr(plant, "wheelset_yaw") else None
        pos = plant.contact_position()[member] if ok and hasattr(plant, "contact_position") else None
        self.recorder.log_state(t, wheelset_lateral=info["wheelset_lateral"],
                                wheelset_yaw=yaw, contact_position=pos,
                                contact_force=info["contact_force"],
                                frictional_power=info["frictional_power"],
                                y_over_q=info["y_over_q"], action=action, reward=reward,
                                step=self._steps)
        fields_now = self._logged % self.field_every == 0
        self._logged += 1
        if ok and fields_now and self.contacts and hasattr(plant, "contact_fields"):
            for (i, s), f in zip(self.contacts, plant.contact_fields(member, list(self.contacts))):
                if f is not None:
                    self.recorder.log_contact_field(t, i, s, pressure=f["pressure"], traction=f["traction"],
                                                    slip=f["slip"], power_density=f["power_density"],
                                                    step=self._steps)


class RerunRecorder(_Logging, gym.Wrapper):
    """Record a single RailEnv env to rerun (an ``.rrd`` file, a spawned viewer or a URL).

    Args:
        env: a RailEnv env (``gym.make("RailEnv/Hunting-v0")``, possibly wrapped).
        path: ``.rrd`` file to write (atomically, on ``close()``); or ``spawn=True``; or ``url``.
        fields: contact fields to log: "paper" (default: wheelset 0, right wheel), "front",
            "all" or "none". Fields need a plant that provides ``contact_fields``.
        every: log every ``every``-th step (1 = all).
        field_every: log the contact fields with every ``field_every``-th logged step (1 = all;
            the fields are most of a recording's size and logging time).
        recorder: an existing ``rail_env.viz.rerun.Recorder`` instead of path/spawn/url.

    The ``sim_time`` timeline runs on across episodes (each episode starts where the previous
    ended); the ``step`` timeline counts env steps since the wrapper was made.
    """

    def __init__(self, env, path=None, *, spawn: bool = False, url: str | None = None,
                 fields: str = "paper", every: int = 1, field_every: int = 1, recorder=None):
        gym.Wrapper.__init__(self, env)
        self._setup(path, spawn, url, fields, every, recorder, field_every)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._new_episode()
        self._log(info, None, None, self.env.unwrapped.batch.plant, 0)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        if self._steps % self.every == 0 or terminated or truncated:
            self._log(info, self.env.unwrapped.last_action, reward, self.env.unwrapped.batch.plant, 0)
        return obs, reward, terminated, truncated, info

    def close(self):
        self.recorder.close()
        super().close()


class VectorRerunRecorder(_Logging, gym.vector.VectorWrapper):
    """Record member ``index`` of a RailEnv vector env (``gym.make_vec(...)``) to rerun.

    Same arguments as :class:`RerunRecorder`, plus ``index``. When the member finishes an episode
    its final step is logged from ``info["final_info"]`` (the contact fields of that step are
    not available any more: the member has already been reset), then its new episode's start.
    """

    def __init__(self, env, path=None, *, index: int = 0, spawn: bool = False, url: str | None = None,
                 fields: str = "paper", every: int = 1, field_every: int = 1, recorder=None):
        gym.vector.VectorWrapper.__init__(self, env)
        if not 0 <= index < env.num_envs:
            raise ValueError(f"index: must lie in [0, {env.num_envs - 1}], got {index!r}")
        self.index = index
        self._setup(path, spawn, url, fields, every, recorder, field_every)

    def _member(self, info):
        i = self.index
        return {k: info[k][i] for k in ("sim_time", "diverged", "wheelset_lateral", "contact_force",
                                         "frictional_power", "y_over_q")}

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._new_episode()
        self._log(self._member(info), None, None, self.env.unwrapped.batch.plant, self.index)
        return obs, info

    def step(self, actions):
        obs, reward, terminated, truncated, info = self.env.step(actions)
        self._steps += 1
        i, plant = self.index, self.env.unwrapped.batch.plant
        action = self.env.unwrapped.last_action[i]
        if terminated[i] or truncated[i]:
            self._log(self._member(info["final_info"]), action, reward[i], plant, i, live=False)
            self._new_episode()
            self._log(self._member(info), None, None, plant, i)
        elif self._steps % self.every == 0:
            self._log(self._member(info), action, reward[i], plant, i)
        return obs, reward, terminated, truncated, info

    def close(self, **kwargs):
        self.recorder.close()
        self.env.close(**kwargs)
