"""Starting Ray for rail_env's parameter studies and training (the optional ``scale`` extra).

One machine: ``init()`` starts Ray embedded in the calling process (``ray.init()`` local, nothing
to set up; no dashboard). A cluster: ``init(address="ray://head:10001")`` or ``"auto"`` connects to
it. Everything that uses Ray in rail_env goes through here, so the missing-extra message and the
local defaults are written once.
"""

from __future__ import annotations

import os

#: what to install when Ray is missing
EXTRA = "pip install 'rail-env[scale]'"


def require():
    """The ``ray`` module, or an ImportError that names the extra to install."""
    try:
        import ray
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError(f"Ray is needed for this (parameter studies, Tune, RLlib): {EXTRA}") from exc
    return ray


def init(address: str | None = None, *, num_cpus: int | None = None):
    """Start (``address`` None) or join (``address`` given) a Ray cluster; returns ``ray``.

    Does nothing if Ray is already initialised in this process (the caller's own ``ray.init``
    wins). A local start uses ``num_cpus`` cores (default all), binds its node to 127.0.0.1 and
    starts no dashboard. Workers inherit this process's environment, so ``RAIL_ENV_CACHE`` and the
    numba cache are shared with them.
    """
    ray = require()
    if ray.is_initialized():
        return ray
    if address is not None:
        if not isinstance(address, str) or not address:
            raise ValueError(f"address: must be a Ray address such as 'auto' or 'ray://host:10001', got {address!r}")
        ray.init(address=address, log_to_driver=False)
        return ray
    if num_cpus is not None and (not isinstance(num_cpus, int) or isinstance(num_cpus, bool) or num_cpus < 1):
        raise ValueError(f"num_cpus: must be an integer >= 1 or None, got {num_cpus!r}")
    # one BLAS thread per worker: Ray already runs one task per core
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    ray.init(num_cpus=num_cpus, include_dashboard=False, _node_ip_address="127.0.0.1", log_to_driver=False,
             configure_logging=False)
    return ray
