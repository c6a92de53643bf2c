"""rerun recordings of the coach on the track, fed with plain arrays.

:class:`Recorder` knows nothing about environments: it is given arrays (SI, the layouts of
``rail_env`` — wheelset 0..3 from the front, side 0 = left, 1 = right) and logs them on a
``sim_time`` timeline. The environment wrapper ``rail_env.viz.recording.RerunRecorder`` feeds it
from a running env; ``rail-env demo`` uses that.

Entity paths (values in display units, given in the path's last word where it is not SI):

- ``scene/rail/{left,right}`` (static): UIC60 heads swept along the track (Mesh3D), inclined 1:40;
  ``scene/wheelset{i}``: Transform3D (lateral y, yaw ψ) of wheelset i, with static children
  ``wheel/{left,right}`` (S1002 surfaces of revolution, Mesh3D) and ``axle`` (LineStrips3D);
  ``scene/contact/points`` (Points3D, the 8 contact points) and ``scene/contact/force``
  (Arrows3D, the rail's force on each wheel, 1 m per 100 kN).
- ``timeseries/lateral_mm/wheelset{i}``, ``timeseries/yaw_mrad/wheelset{i}`` (Scalars);
  ``timeseries/force_kN/wheelset{i}/{left,right}`` (Scalars [Fx, Fy, Fz]);
  ``timeseries/y_over_q/wheelset{i}`` ([left, right]); ``timeseries/power_kW/wheelset{i}``
  ([left, right]); ``timeseries/power_kW/total``; ``timeseries/action`` (one scalar per
  actuator); ``timeseries/reward``.
- ``contact/wheelset{i}/{left,right}/{pressure_MPa, traction_MPa, slip, power_W_per_mm2}``
  (Tensor (nx, ny), x = rolling direction first): normal pressure, traction magnitude |τ|,
  adhesion (0) / slip (1) map and frictional power density of one contact patch;
  ``notes/contact_fields`` (TextDocument, static): what those fields are — the detailed
  element's own for contact="detailed", an illustration at the step's Hertz patch for "fast".

Writing a file goes to a temporary name in the same directory and is renamed on ``close()``, so an
interrupted run never leaves a half-written ``.rrd`` under the final name. Needs the ``viz`` extra.
"""

from __future__ import annotations

import atexit
import itertools
import os
import time
import weakref
from pathlib import Path

import numpy as np

from rail_env.units import from_si

SIDES = ("left", "right")
#: x of wheelsets 0..3 from the coach centre [m]: bogie centres ±9.5 m, semi-wheelbase 1.28 m
WHEELSET_X = (10.78, 8.22, -8.22, -10.78)
#: lateral position of the tape circles and of the rail axes [m] (display geometry)
TAPE_Y = 0.75
NOMINAL_RADIUS = 0.46  #: [m]
FORCE_SCALE = 1e-5  #: [m/N] arrow length per newton (1 m per 100 kN)
RAIL_INCLINATION = 1.0 / 40.0


def _rerun():
    try:
        import rerun as rr
    except ImportError as exc:  # pragma: no cover - depends on the installed extras
        raise ImportError("rerun recordings need rerun-sdk: pip install 'rail-env[viz]'") from exc
    return rr


def _thin(y, z, n):
    idx = np.unique(np.linspace(0, len(y) - 1, n).round().astype(int))
    return np.asarray(y)[idx], np.asarray(z)[idx]


def rail_mesh(side: int, length: float = 30.0, points: int = 60):
    """(vertices (2n, 3), triangles (2(n−1), 3)) of a UIC60 head swept along x over ``length`` [m],
    inclined 1:40 towards the track centre, in the track frame."""
    from rail_env.profiles import uic60

    y, z = _thin(uic60().y, uic60().z, points)
    c, s = np.cos(RAIL_INCLINATION), np.sin(RAIL_INCLINATION)
    y, z = c * y - s * z, s * y + c * z  # tilt the field side (y > 0) up: head leans inwards
    world_y = TAPE_Y + y if side == 0 else -(TAPE_Y + y)
    n = len(world_y)
    v = np.zeros((2 * n, 3))
    v[:n, 0], v[n:, 0] = -length / 2, length / 2
    v[:n, 1] = v[n:, 1] = world_y
    v[:n, 2] = v[n:, 2] = z
    i = np.arange(n - 1)
    tri = np.concatenate([np.stack([i, i + 1, i + n], 1), np.stack([i + 1, i + n + 1, i + n], 1)])
    return v, tri


def wheel_mesh(side: int, points: int = 50, segments: int = 40):
    """(vertices, triangles) of an S1002 wheel tread as a surface of revolution about the axle, in
    the wheelset frame (origin on the axle centre line, z up)."""
    from rail_env.profiles import s1002

    S, z = _thin(s1002().y, s1002().z, points)
    r = NOMINAL_RADIUS - z  # profile z = −(r(S) − r0)
    y = TAPE_Y + S if side == 0 else -(TAPE_Y + S)
    th = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    v = np.stack([np.outer(np.sin(th), r), np.broadcast_to(y, (segments, len(S))),
                  -np.outer(np.cos(th), r)], axis=-1).reshape(-1, 3)
    m = len(S)
    a = (np.arange(segments)[:, None] * m + np.arange(m - 1)[None, :]).ravel()
    b = ((np.arange(segments)[:, None] + 1) % segments * m + np.arange(m - 1)[None, :]).ravel()
    tri = np.concatenate([np.stack([a, a + 1, b], 1), np.stack([a + 1, b + 1, b], 1)])
    return v, tri


def default_blueprint(fields: tuple[str, ...] = ("wheelset0/right",)):
    """The layout: 3-D scene left; time series in tabs right; contact fields of ``fields``
    (e.g. "wheelset0/right", the contact the paper studies) below the scene."""
    import rerun.blueprint as rrb

    series = rrb.Tabs(
        rrb.TimeSeriesView(origin="timeseries/lateral_mm", name="lateral displacement [mm]"),
        rrb.TimeSeriesView(origin="timeseries/power_kW", name="frictional power [kW]"),
        rrb.TimeSeriesView(origin="timeseries/force_kN", name="contact forces [kN]"),
        rrb.TimeSeriesView(origin="timeseries/y_over_q", name="Y/Q"),
        rrb.TimeSeriesView(origin="timeseries/yaw_mrad", name="yaw [mrad]"),
        rrb.TimeSeriesView(origin="timeseries", contents=["timeseries/action/**", "timeseries/reward"],
                           name="action and reward"),
    )
    tensors = [rrb.TensorView(origin=f"contact/{c}/{q}", name=f"{c} {q}")
               for c in fields for q in ("pressure_MPa", "traction_MPa", "slip", "power_W_per_mm2")]
    left = rrb.Vertical(rrb.Spatial3DView(origin="scene", name="coach on the track"),
                        rrb.Grid(*tensors) if tensors else rrb.TextDocumentView(origin="notes"),
                        row_shares=[3, 2])
    return rrb.Blueprint(rrb.Horizontal(left, series, column_shares=[3, 2]), collapse_panels=True)


#: seconds of wall time between flushes of a file recording to disk
FLUSH_EVERY = 2.0
_OPEN: "weakref.WeakSet[Recorder]" = weakref.WeakSet()
_SERIAL = itertools.count()


@atexit.register
def _close_all() -> None:
    """A script that ends without ``close()`` still gets its recordings (interpreter exit)."""
    for r in list(_OPEN):
        r.close()


class Recorder:
    """A rerun recording of the coach: static scene at construction, then ``log_*`` per step.

    Exactly one target: ``path`` (an ``.rrd`` file), ``spawn=True`` (start a viewer) or ``url`` (a
    running viewer, ``rerun+http://host:port/proxy``). A file recording is written to
    ``<name>.<pid>-<k>.partial.rrd`` beside ``path``, flushed every FLUSH_EVERY seconds of wall
    time, and renamed to ``path`` on ``close()`` — called at interpreter exit if the script does
    not, and by ``with Recorder(...) as rec:``. A killed run leaves that partial file, readable up
    to its last flush; two recorders never share one.
    """

    def __init__(self, path: str | os.PathLike | None = None, *, spawn: bool = False,
                 url: str | None = None, application_id: str = "rail_env",
                 recording_id: str | None = None, fields: tuple[str, ...] = ("wheelset0/right",)):
        targets = sum([path is not None, bool(spawn), url is not None])
        if targets != 1:
            raise ValueError("Recorder: give exactly one of path, spawn=True or url")
        rr = self._rr = _rerun()
        self.rec = rr.RecordingStream(application_id, recording_id=recording_id)
        blueprint = default_blueprint(fields)
        self.path = Path(path) if path is not None else None
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._tmp = self.path.with_name(f"{self.path.stem}.{os.getpid()}-{next(_SERIAL)}.partial.rrd")
            self.rec.save(self._tmp, default_blueprint=blueprint)
        elif spawn:
            self.rec.spawn(default_blueprint=blueprint)
        else:
            self.rec.connect_grpc(url, default_blueprint=blueprint)
        self._closed = False
        self._flushed = time.monotonic()
        _OPEN.add(self)
        self.log_scene()

    # -- static ----------------------------------------------------------------------------------
    def log_scene(self) -> None:
        rr, rec = self._rr, self.rec
        rec.log("scene", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for side, name in enumerate(SIDES):
            v, tri = rail_mesh(side)
            rec.log(f"scene/rail/{name}", rr.Mesh3D(vertex_positions=v, triangle_indices=tri,
                                                    albedo_factor=[150, 150, 160]), static=True)
        wheels = [wheel_mesh(side) for side in (0, 1)]
        for i, x in enumerate(WHEELSET_X):
            base = f"scene/wheelset{i}"
            rec.log(base, rr.Transform3D(translation=[x, 0.0, NOMINAL_RADIUS]), static=True)
            for (v, tri), name in zip(wheels, SIDES):
                rec.log(f"{base}/wheel/{name}", rr.Mesh3D(vertex_positions=v, triangle_indices=tri,
                                                          albedo_factor=[200, 120, 60]), static=True)
            rec.log(f"{base}/axle", rr.LineStrips3D([[[0, -TAPE_Y, 0], [0, TAPE_Y, 0]]], radii=0.08),
                    static=True)

    def log_note(self, name: str, text: str) -> None:
        """A static markdown note ``notes/<name>`` (e.g. where the contact fields come from)."""
        self.rec.log(f"notes/{name}", self._rr.TextDocument(text, media_type=self._rr.MediaType.MARKDOWN),
                     static=True)

    # -- per step --------------------------------------------------------------------------------
    def set_time(self, t: float, step: int | None = None) -> None:
        """Set the ``sim_time`` [s] (and the ``step`` sequence) of what is logged next; a file
        recording is flushed here every FLUSH_EVERY seconds."""
        if self.path is not None and time.monotonic() - self._flushed > FLUSH_EVERY:
            self.rec.flush()
            self._flushed = time.monotonic()
        self.rec.set_time("sim_time", duration=float(t))
        if step is not None:
            self.rec.set_time("step", sequence=int(step))

    def log_state(self, t: float, *, wheelset_lateral, contact_force, frictional_power, y_over_q,
                  wheelset_yaw=None, contact_position=None, action=None, reward=None,
                  step: int | None = None) -> None:
        """Log one instant. Shapes: ``wheelset_lateral`` (4,) [m], ``wheelset_yaw`` (4,) [rad],
        ``contact_force`` (4, 2, 3) [N] (rail on wheel, track frame), ``frictional_power`` (4, 2)
        [W], ``y_over_q`` (4, 2), ``contact_position`` (4, 2, 3) [m] in the track frame relative to
        the coach centre (default: under the tape circles), ``action`` (m,), ``reward`` scalar."""
        rr, rec = self._rr, self.rec
        self.set_time(t, step)
        y = np.asarray(wheelset_lateral, float)
        yaw = np.zeros(4) if wheelset_yaw is None else np.asarray(wheelset_yaw, float)
        force = np.asarray(contact_force, float)
        power = np.asarray(frictional_power, float)
        yq = np.asarray(y_over_q, float)
        for i in range(4):
            rec.log(f"scene/wheelset{i}", rr.Transform3D(
                translation=[WHEELSET_X[i], y[i], NOMINAL_RADIUS],
                rotation_axis_angle=rr.RotationAxisAngle(axis=[0, 0, 1], radians=yaw[i])))
            rec.log(f"timeseries/lateral_mm/wheelset{i}", rr.Scalars(from_si(y[i], "mm")))
            rec.log(f"timeseries/yaw_mrad/wheelset{i}", rr.Scalars(from_si(yaw[i], "mrad")))
            rec.log(f"timeseries/y_over_q/wheelset{i}", rr.Scalars(yq[i]))
            rec.log(f"timeseries/power_kW/wheelset{i}", rr.Scalars(from_si(power[i], "kW")))
            for s, name in enumerate(SIDES):
                rec.log(f"timeseries/force_kN/wheelset{i}/{name}", rr.Scalars(from_si(force[i, s], "kN")))
        rec.log("timeseries/power_kW/total", rr.Scalars(from_si(power.sum(), "kW")))
        if contact_position is None:
            pos = np.zeros((4, 2, 3))
            pos[..., 0] = np.asarray(WHEELSET_X)[:, None]
            pos[..., 1] = y[:, None] + np.array([TAPE_Y, -TAPE_Y])
        else:
            pos = np.asarray(contact_position, float)
        rec.log("scene/contact/points", rr.Points3D(pos.reshape(-1, 3), radii=0.02, colors=[230, 40, 40]))
        rec.log("scene/contact/force", rr.Arrows3D(vectors=force.reshape(-1, 3) * FORCE_SCALE,
                                                   origins=pos.reshape(-1, 3), colors=[40, 90, 230]))
        if action is not None:
            for k, a in enumerate(np.ravel(action)):
                rec.log(f"timeseries/action/{k}", rr.Scalars(float(a)))
        if reward is not None:
            rec.log("timeseries/reward", rr.Scalars(float(reward)))

    def log_contact_field(self, t: float, wheelset: int, side: int, *, pressure, traction, slip,
                          power_density, step: int | None = None) -> None:
        """Log the fields of one contact patch: ``pressure`` (nx, ny) [Pa], ``traction``
        (2, nx, ny) [Pa], ``slip`` (nx, ny) bool, ``power_density`` (nx, ny) [W/m²]."""
        rr, rec = self._rr, self.rec
        self.set_time(t, step)
        base = f"contact/wheelset{wheelset}/{SIDES[side]}"
        names = ("x", "y")
        tau = np.hypot(*np.asarray(traction, float))
        rec.log(f"{base}/pressure_MPa", rr.Tensor(from_si(np.asarray(pressure, float), "MPa"), dim_names=names))
        rec.log(f"{base}/traction_MPa", rr.Tensor(from_si(tau, "MPa"), dim_names=names))
        rec.log(f"{base}/slip", rr.Tensor(np.asarray(slip, np.uint8), dim_names=names))
        rec.log(f"{base}/power_W_per_mm2",
                rr.Tensor(from_si(np.asarray(power_density, float), "W/mm2"), dim_names=names))

    # -- end -------------------------------------------------------------------------------------
    def close(self) -> None:
        """Flush, and move the finished file to its final name."""
        if self._closed:
            return
        self._closed = True
        _OPEN.discard(self)
        self.rec.flush()
        self.rec.disconnect()
        if self.path is not None:
            os.replace(self._tmp, self.path)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
