"""Gymnasium environments: ``RailEnv/Hunting-v0`` as a single env (:class:`HuntingEnv`) and as a
native batched vector env (:class:`HuntingVectorEnv`), the stable-baselines3 adapter
(:class:`SB3VecEnv`); the rerun recorders are in :mod:`rail_env.viz.recording`. Names are imported
lazily."""

from rail_env._lazy import lazy_exports

_NAMES = {
    "HuntingEnv": "hunting",
    "HuntingVectorEnv": "vector",
    "HuntingBatch": "vector",
    "HuntingConfig": "config",
    "UnknownArgumentError": "config",
    "SB3VecEnv": "sb3",
    "register_envs": "registration",
}

__getattr__, __dir__ = lazy_exports(__name__, _NAMES)
__all__ = sorted(_NAMES)
