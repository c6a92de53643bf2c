"""Visualisation: matplotlib figures and rerun recordings. Needs the ``viz`` extra
(``pip install rail-env[viz]``); the modules import rerun and matplotlib only when used."""

from rail_env._lazy import lazy_exports

_NAMES = {
    "Recorder": "rerun",
    "RerunRecorder": "recording",
    "VectorRerunRecorder": "recording",
}

__getattr__, __dir__ = lazy_exports(__name__, _NAMES)
__all__ = sorted(_NAMES)
