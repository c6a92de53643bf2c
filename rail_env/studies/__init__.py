"""Parameter studies on Ray: stability maps for railway engineers, any function over a grid.

- :func:`sweep` (:mod:`~rail_env.studies.runner`) runs ``fn(**point)`` for every point of a grid
  (the Cartesian product of value lists) as Ray tasks of one core each, writes each finished
  point atomically, resumes a killed study, and records a failing point's error instead of
  stopping.
- :func:`critical_speed_map` (:mod:`~rail_env.studies.stability`) is a sweep of
  ``rail_env.critical_speed`` over vehicle and wheel–rail parameters (conicity, yaw-damper
  coefficient, μ, any ``VehicleParameters`` field), with its figure.

Ray is the optional ``scale`` extra (``pip install 'rail-env[scale]'``). Without ``address`` Ray
starts embedded in the calling process; with ``address`` the same call runs on a cluster.
``rail-env sweep`` is the command line.
"""

from rail_env._lazy import lazy_exports

_NAMES = {
    "grid_points": "runner",
    "sweep": "runner",
    "read_points": "runner",
    "write_table": "runner",
    "StudyPointError": "runner",
    "MAP_PARAMETERS": "stability",
    "critical_speed_point": "stability",
    "critical_speed_map": "stability",
    "map_figure": "stability",
}

__getattr__, __dir__ = lazy_exports(__name__, _NAMES)
__all__ = sorted(_NAMES)
