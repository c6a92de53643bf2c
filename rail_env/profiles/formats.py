"""The profile file formats: parsing a file into points and formatting points into a file
(no `Profile` here: `profiles.profile` builds on this module, `profiles.io` on both).

Formats (chosen by the file suffix):

========================  ==========  ====================================================
suffix                    kind        content
========================  ==========  ====================================================
``.prr`` / ``.prw``       rail/wheel  SIMPACK profile: any header, then the lines between
                                      ``point.begin`` and ``point.end`` hold "y z"; other
                                      keyword lines inside are skipped. ``units.len.f = f``
                                      (file units per metre) is honoured; default 1000 (mm).
``.ban`` / ``.whl``       rail/wheel  MiniProf text export: header lines, then rows whose
                                      first two numbers are y, z in mm.
``.txt`` ``.dat`` ``.csv``  ``kind=`` plain two-column y, z table in mm (kind "rail" unless
                                      given).
========================  ==========  ====================================================

Numeric rows may be separated by whitespace, commas, semicolons or tabs; rows that do not start
with two numbers (headers, comments starting with ``#``, ``%`` or ``!``) are skipped, extra
columns are ignored. The points may be in either order along the profile.

**Coordinate convention.** Files are read as rail_env's local profile frames (see
:mod:`rail_env.profiles.profile`): y positive towards the field side, z up, in mm. Several tools
store z pointing *down* (into the rail, or as the radius increase of the wheel), and measured
wheel files often store z with the opposite sign. ``flip_z=None`` (default) detects that from
the shape — a rail's crown must be its highest interior region, a wheel's flange tip its lowest —
and flips if needed; ``flip_z=True/False`` forces it. ``mirror=True`` reflects y (for files whose
y points towards the track centre, e.g. a left-rail measurement in a right-rail frame).
"""

from __future__ import annotations

import os
import re
import tempfile
import warnings
from pathlib import Path

import numpy as np

from rail_env._validation import choice
from rail_env.units import from_si

#: file suffix -> (format, kind)
SUFFIXES = {
    ".prr": ("simpack", "rail"), ".prw": ("simpack", "wheel"),
    ".ban": ("miniprof", "rail"), ".whl": ("miniprof", "wheel"),
    ".txt": ("table", None), ".dat": ("table", None), ".csv": ("table", None),
}

_SPLIT = re.compile(r"[,;\s]+")
_LEN_FACTOR = re.compile(r"units\.len\.f\s*=\s*([-+0-9.eE]+)")


def _numbers(line: str):
    """The leading numbers of a line (None if it does not start with two numbers)."""
    parts = [p for p in _SPLIT.split(line.strip()) if p]
    if len(parts) < 2:
        return None
    try:
        return float(parts[0]), float(parts[1])
    except ValueError:
        return None


def _rows(lines, path) -> np.ndarray:
    rows = []
    for line in lines:
        s = line.strip()
        if not s or s[0] in "#%!":
            continue
        xy = _numbers(s)
        if xy is not None:
            rows.append(xy)
    if not rows:
        raise ValueError(f"{path}: no numeric data (expected rows of 'y z' in mm)")
    return np.array(rows, dtype=float)


def _parse_simpack(text: str, path) -> tuple[np.ndarray, float]:
    lines = text.splitlines()
    low = [ln.strip().lower() for ln in lines]
    try:
        i0 = low.index("point.begin")
    except ValueError:
        raise ValueError(f"{path}: SIMPACK profile without a 'point.begin' line") from None
    try:
        i1 = low.index("point.end", i0 + 1)
    except ValueError:
        raise ValueError(f"{path}: SIMPACK profile: 'point.begin' on line {i0 + 1} has no matching 'point.end'") from None
    m = _LEN_FACTOR.search(text)
    factor = float(m.group(1)) if m else 1000.0
    if not np.isfinite(factor) or factor <= 0:
        raise ValueError(f"{path}: units.len.f must be a positive number, got {m.group(1)}")
    return _rows(lines[i0 + 1:i1], path), factor


def _looks_upside_down(y: np.ndarray, z: np.ndarray, kind: str) -> bool:
    """True if the shape suggests z points down: a rail's top (or a wheel's flange tip) should
    be an interior extreme of z, the profile's ends should not."""
    n = y.size
    inner = slice(n // 10, n - n // 10 or None)
    if kind == "rail":
        # upright rail: the interior reaches higher than both ends
        return z[inner].max() <= max(z[0], z[-1]) and z[inner].min() < min(z[0], z[-1])
    # wheel: the flange tip is the lowest interior point, below both ends
    return z[inner].min() >= min(z[0], z[-1]) and z[inner].max() > max(z[0], z[-1])


#: a wheel or rail profile spans tens of millimetres laterally: one narrower than this [m] was
#: written in metres (read as mm it would be 1000× too small)
MIN_EXTENT = 5e-3
#: ... and a profile wider than this [m] is not one: a narrow file read as metres beyond it stays mm
MAX_EXTENT = 0.5
UNITS = ("auto", "mm", "m")


def read_points(path, *, kind: str | None, flip_z: bool | None, mirror: bool, units: str = "auto"):
    """(y (n,), z (n,) [m], kind) of a profile file in the local frame (module docstring).

    units: "mm" or "m" for the numbers of a table or MiniProf file (SIMPACK files state theirs);
    "auto" reads mm unless the profile would then span less than MIN_EXTENT while read as metres
    it would span a plausible MIN_EXTENT…MAX_EXTENT: then the file is taken to be in metres, with a
    warning; "mm" raises in that case."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{path}: unknown profile suffix {suffix!r}; known: {sorted(SUFFIXES)}")
    fmt, suffix_kind = SUFFIXES[suffix]
    kind = choice("kind", kind if kind is not None else (suffix_kind or "rail"), ("rail", "wheel"))
    raw = path.read_bytes()
    if b"\0" in raw[:4096]:
        raise ValueError(f"{path}: looks like a binary file; export the profile as text (y z in mm)")
    text = raw.decode("utf-8", errors="replace")
    choice("units", units, UNITS)
    if fmt == "simpack":
        pts, factor = _parse_simpack(text, path)
    else:
        pts, factor = _rows(text.splitlines(), path), (1.0 if units == "m" else 1000.0)
    extent = (np.nanmax(pts[:, 0]) - np.nanmin(pts[:, 0])) / factor if np.isfinite(pts[:, 0]).any() else 0.0
    if fmt != "simpack" and units != "m" and 0.0 < extent < MIN_EXTENT \
            and MIN_EXTENT <= extent * 1000.0 <= MAX_EXTENT:
        msg = (f"{path}: read in mm the profile spans only {extent * 1e3:.4g} mm laterally; the file looks "
               f"written in metres")
        if units == "mm":
            raise ValueError(msg + " (pass units='m' or 'auto')")
        warnings.warn(msg + ": read as metres (units='mm' would raise, units='m' says so)", stacklevel=3)
        factor = 1.0
    y, z = pts[:, 0] / factor, pts[:, 1] / factor  # file units per metre (mm: 1000)
    bad = ~(np.isfinite(y) & np.isfinite(z))
    if bad.any():
        raise ValueError(f"{path}: non-finite value in point {int(np.argmax(bad)) + 1} ({pts[bad][0, 0]}, {pts[bad][0, 1]})")
    if y.size < 4:
        raise ValueError(f"{path}: too few points ({y.size}); a profile needs at least 4")
    if mirror:
        y = -y
    if flip_z is None:
        order = np.argsort(y, kind="stable")
        flip_z = _looks_upside_down(y[order], z[order], kind)
    if flip_z:
        z = -z
    return y, z, kind


def write_points(y, z, name: str, kind: str, path, *, fmt: str | None = None) -> Path:
    """Write the points y, z [m] of a profile to ``path`` in mm, local frame (z up), atomically.

    ``fmt``: "simpack", "miniprof" or "table"; default from the suffix. Returns the path.
    """
    path = Path(path)
    if fmt is None:
        suffix = path.suffix.lower()
        if suffix not in SUFFIXES:
            raise ValueError(f"{path}: unknown profile suffix {suffix!r}; known: {sorted(SUFFIXES)}")
        fmt = SUFFIXES[suffix][0]
    choice("fmt", fmt, ("simpack", "miniprof", "table"))
    y, z = from_si(np.asarray(y), "mm"), from_si(np.asarray(z), "mm")
    rows = "\n".join(f"{a:.7f} {b:.7f}" for a, b in zip(y, z))
    if fmt == "simpack":
        text = (f"header.begin\n  version = 1\n  type = {1 if kind == 'wheel' else 0}\nheader.end\n"
                f"spline.begin\n  comment = '{name} (rail_env, y field side, z up)'\n"
                f"  units.len.f = 1000.\n  point.begin\n{rows}\n  point.end\nspline.end\n")
    elif fmt == "miniprof":
        text = f"# {name} ({kind}), rail_env export\n# y [mm]\tz [mm]\n" + rows.replace(" ", "\t") + "\n"
    else:
        sep = "," if path.suffix.lower() == ".csv" else " "
        text = f"# {name} ({kind}): y [mm]{sep}z [mm]\n" + rows.replace(" ", sep) + "\n"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


__all__ = ["read_points", "write_points", "SUFFIXES", "UNITS", "MIN_EXTENT"]
