"""One-line notes on stderr for long first-time work, so a first run does not look hung.

The work that happens once per machine — compiling the numba kernels, building the elastic bases
and the contact tables, all cached on disk afterwards — takes seconds to minutes on a fresh
machine. :func:`note` and :func:`first_time` say what is happening and that it happens once.
``RAIL_ENV_QUIET=1`` silences them.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time


def quiet() -> bool:
    return os.environ.get("RAIL_ENV_QUIET", "") not in ("", "0")


def note(message: str) -> None:
    """``rail_env: message`` on stderr (unless RAIL_ENV_QUIET)."""
    if not quiet():
        print(f"rail_env: {message}", file=sys.stderr, flush=True)


@contextlib.contextmanager
def first_time(what: str, where=None):
    """Announce first-time work on ``what`` (cached in ``where``) and report its duration."""
    t0 = time.perf_counter()
    note(f"building {what} (first run only{f'; cached in {where}' if where else ''}) ...")
    yield
    note(f"{what}: done in {time.perf_counter() - t0:.1f} s")
