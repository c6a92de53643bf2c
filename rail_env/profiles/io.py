"""Reading and writing measured wheel and rail profiles: `read_profile`, `write_profile`.

The formats, the coordinate convention and the automatic z flip are described in
:mod:`rail_env.profiles.formats`; these are the same as `Profile.from_file` and `Profile.to_file`.
"""

from __future__ import annotations

from pathlib import Path

from rail_env.profiles.formats import SUFFIXES
from rail_env.profiles.profile import Profile


def read_profile(path, *, kind: str | None = None, flip_z: bool | None = None, mirror: bool = False,
                 name: str | None = None, units: str = "auto") -> Profile:
    """Read a wheel or rail profile file into a :class:`Profile` (metres, local frame).

    ``kind``: "rail" or "wheel"; default from the suffix (tables: "rail"). ``flip_z`` (None:
    detected from the shape), ``mirror``, ``units`` ("auto": mm, or metres if the extent says so):
    see :mod:`rail_env.profiles.formats`. Raises
    ValueError naming the file if it has no numeric data, too few points, non-finite values, or
    a profile that folds back on itself.
    """
    return Profile.from_file(path, kind=kind, flip_z=flip_z, mirror=mirror, name=name, units=units)


def write_profile(profile: Profile, path, *, fmt: str | None = None) -> Path:
    """Write ``profile`` to ``path`` in mm, in the local frame (z up); atomically.

    ``fmt``: "simpack", "miniprof" or "table"; default from the suffix. Returns the path.
    """
    return profile.to_file(path, fmt=fmt)


__all__ = ["read_profile", "write_profile", "SUFFIXES"]
