"""rail_env: railway vehicle–track dynamics with non-Hertzian wheel–rail contact, as Gymnasium
environments.

The model is that of "The Impact of Structural Deformations of Wheelset and Rail on Wheel-Rail
Contact": a passenger coach (carbody, two bolsters, two bogies, four wheelsets) on straight track,
S1002 wheels on UIC60 rails inclined 1:40, with a non-Hertzian contact solver, elastic wheelsets
and elastic rails. Layers, left to right: constants → profiles → contact → fem → mbs → envs → viz.

Sub-packages are imported lazily so that ``import rail_env`` stays cheap.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: public name -> module that defines it
_LAZY = {
    "simulate": "rail_env.mbs.simulation",
    "critical_speed": "rail_env.mbs.scenarios",
    "SimulationResult": "rail_env.mbs.simulation",
}

__all__ = ["profiles", "contact", "fem", "mbs", "envs", "viz", "units", *sorted(_LAZY)]


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in {"profiles", "contact", "fem", "mbs", "envs", "viz", "units", "constants"}:
        return importlib.import_module(f"rail_env.{name}")
    raise AttributeError(f"module 'rail_env' has no attribute {name!r}")


def _register() -> None:
    """Register the Gymnasium ids (cheap: the environment modules load on first make)."""
    try:
        from rail_env.envs.registration import register_envs
    except ImportError:  # the envs layer is not built yet in this checkout
        return
    register_envs()


def _heal_kernel_cache() -> None:
    """Cached kernels compiled from older sources are removed before any is loaded
    (`rail_env._numba_cache`)."""
    from rail_env._numba_cache import heal, is_empty

    heal()
    if is_empty():
        from rail_env._progress import note

        note("no compiled kernels cached yet: numba compiles each on first use (first run only; a few "
             "minutes in all on 2 cores), later processes load them from the cache")


_heal_kernel_cache()
_register()
