"""The elastic track of paper §2.2, Fig. 4: two inclined UIC60 rails as 3-D continua (ring modes
of eq. 28) on 128 rigid sleepers with six motions each, visco-elastic pads and ballast, closed
into a ring of l_R = 128 × 0.6 m = 76.8 m.

One concept per module:

- :mod:`~rail_env.mbs.track.parameters` — :class:`ElasticTrackParameters`;
- :mod:`~rail_env.mbs.track.model` — :class:`ElasticTrack`: coordinates (:func:`sleeper_basis`),
  the Bloch-block layout and the multibody interface;
- :mod:`~rail_env.mbs.track.assembly` — :func:`elastic_track`: ring modes, pads and ballast
  assembled into the blocks;
- :mod:`~rail_env.mbs.track.kernels` — the njit kernels of the coupled step
  (:func:`track_accelerations`, :func:`rail_head_motion`, :func:`track_newmark_step`);
- :mod:`~rail_env.mbs.track.receptance` — point receptance, static compliance,
  :func:`resonances`;
- :mod:`~rail_env.mbs.track.moving_load` — standalone moving-load runs
  (:class:`MovingLoadResult`).

A coupled step, batch-first (n_env environments, n_c contacts)::

    track = elastic_track()                        # UIC60, 128 sleepers, rail modes < 3 kHz
    args, A = track.kernel_args, track.newmark_matrix(dt)
    q, v = track.initial_state(n_env)
    q[:] = track.static_state(x0, rail, static_load)   # preloaded by the coach's weight
    a = np.zeros_like(q)
    # per step, inside the njit step:
    rail_head_motion(q, v, x, rail, *args, disp, vel)   # crown motion at the contacts
    # ... contact element: load = −(force of the rail on the wheel), moved to the crown (M_x)
    track_newmark_step(q, v, a, x_next, rail, load, dt, A, *args)
"""

from rail_env.mbs.track.assembly import elastic_track
from rail_env.mbs.track.kernels import rail_head_motion, track_accelerations, track_newmark_step
from rail_env.mbs.track.model import ElasticTrack, sleeper_basis
from rail_env.mbs.track.moving_load import MovingLoadResult
from rail_env.mbs.track.parameters import ElasticTrackParameters
from rail_env.mbs.track.receptance import resonances

__all__ = [
    "ElasticTrack",
    "ElasticTrackParameters",
    "MovingLoadResult",
    "elastic_track",
    "rail_head_motion",
    "resonances",
    "sleeper_basis",
    "track_accelerations",
    "track_newmark_step",
]
