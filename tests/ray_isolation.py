"""Run a Ray test's work in a subprocess inside a network namespace that has only loopback.

Ray's gRPC servers listen on every interface of the node (Ray 2.60 has no option to restrict
them), and the tests must not listen beyond localhost. In a fresh network namespace the only
interface is ``lo``, so whatever Ray binds is reachable from this machine only. ``unshare -rn``
(a user namespace for the rights, a network namespace) works unprivileged on most Linux systems
and as root; where it does not, the Ray tests are skipped with that reason.
"""

from __future__ import annotations

import functools
import importlib.util
import os
import shutil
import subprocess
import sys

import pytest

_WRAP = ["unshare", "-rn", "sh", "-c", 'ip link set lo up && exec "$@"', "isolated"]


@functools.lru_cache(maxsize=1)
def available() -> bool:
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return False
    probe = subprocess.run(_WRAP + ["true"], capture_output=True, timeout=30)
    return probe.returncode == 0


#: Ray is the optional ``scale`` extra: without it (``make test`` installs it) these tests skip
HAVE_RAY = importlib.util.find_spec("ray") is not None

needs_isolation = pytest.mark.skipif(
    not (HAVE_RAY and available()),
    reason="needs Ray (the scale extra) and a loopback-only network namespace (unshare -rn) so that Ray listens "
           "on localhost only")


def run_python(args: list[str], *, timeout: float = 600, env: dict | None = None, cwd=None,
               check: bool = True) -> subprocess.CompletedProcess:
    """``python ARGS`` in the loopback-only namespace; returns the completed process (text)."""
    full_env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", **(env or {})}
    proc = subprocess.run(_WRAP + [sys.executable, *args], capture_output=True, text=True, timeout=timeout,
                          env=full_env, cwd=cwd)
    if check and proc.returncode != 0:
        raise AssertionError(f"python {' '.join(args)} exited {proc.returncode}\n--- stdout\n{proc.stdout[-4000:]}"
                             f"\n--- stderr\n{proc.stderr[-4000:]}")
    return proc


def popen_python(args: list[str], *, env: dict | None = None, cwd=None) -> subprocess.Popen:
    """Start ``python ARGS`` in the namespace without waiting (to kill it mid-run)."""
    full_env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", **(env or {})}
    return subprocess.Popen(_WRAP + [sys.executable, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=full_env, cwd=cwd, start_new_session=True)
