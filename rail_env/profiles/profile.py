"""A 2-D wheel or rail profile with a smooth arc-length parametrisation.

Local frames (both in metres, z up):

- **rail** (upright, not inclined): ``y`` from the rail's vertical symmetry axis, positive towards
  the field side (away from the track centre); ``z = 0`` at the crown, negative downward. The
  gauge corner lies at negative ``y``. The rail material lies *below* the curve.
- **wheel**: ``y = S`` of EN 13715 (from the tape circle, positive towards the field side, the
  flange at negative ``y``); ``z = -F(S) = -(r(S) - r0)``, the height of the wheel surface above
  the lowest point of the tape circle in the vertical plane of the axle. The wheel material lies
  *above* the curve, and the wheel curve lies above the rail curve in the same orientation, so
  the vertical gap is simply ``z_wheel - z_rail``.

Parametrisation: a C² cubic interpolating spline (``scipy.interpolate.make_interp_spline``,
k = 3, not-a-knot ends) of y(s) and z(s) over the cumulative chord length ``s`` of the points.
For the finely sampled profiles used here the chord length equals the arc length to
O(h² κ²) (below 1e-6 relative for h = 0.1 mm, R ≥ 10 mm); the tangent is normalised anyway, and
the curvature formula is that of a general parametrisation, so neither depends on it. Because
the profile is required to be single-valued in ``y`` (no fold-back), ``height(y)`` inverts
y(s) by a bracketed Newton iteration; this also handles vertical tangents (the S1002 flange back)
where a spline z(y) would not.

Signs: ``normal`` points *out of the material* (rail: up on the crown; wheel: down on the
tread). ``curvature`` is positive where the surface is convex seen from outside the material:
κ = −(dt/ds)·n. The rail crown and the wheel flange tip are convex (κ > 0). On S1002 the flange
root (sections C, D; R13 in D) is concave (κ < 0), and so is the tread from the flange root to
S ≈ +14 mm (κ ≈ −3.1 1/m at the tape circle, i.e. a hollow of radius ≈ 0.32 m seen from the
rail); from S ≈ +14 mm to the 1:15 line of section A the tread is slightly convex (κ ≤ +5 1/m).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from rail_env._validation import choice, finite_scalar
from rail_env.profiles import formats

_KINDS = ("rail", "wheel")


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel or rail profile as points in metres with a smooth parametrisation.

    Build with :meth:`from_points` or :meth:`from_file` (which validate); the direct constructor
    validates too. Equality and hashing are by identity (the fields are arrays).
    """

    y: np.ndarray  #: (n,) lateral coordinate [m], positive towards the field side, strictly increasing
    z: np.ndarray  #: (n,) vertical coordinate [m], z up
    name: str = ""  #: label for plots and messages
    kind: str = "rail"  #: "rail" (material below the curve) or "wheel" (material above)

    def __post_init__(self):
        choice("kind", self.kind, _KINDS)
        y = np.array(self.y, dtype=float)
        z = np.array(self.z, dtype=float)
        if y.ndim != 1 or z.shape != y.shape:
            raise ValueError(f"y, z: expected two 1-D arrays of equal length, got shapes {y.shape} and {z.shape}")
        if y.size < 4:
            raise ValueError(f"y: a profile needs at least 4 points, got {y.size}")
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            raise ValueError("y, z: must be finite (got NaN or inf)")
        dy = np.diff(y)
        if np.any(dy <= 0.0):
            i = int(np.argmax(dy <= 0.0))
            raise ValueError(
                f"y: must be strictly increasing (the profile must not fold back on itself); "
                f"y[{i}] = {y[i]:.6g} m, y[{i + 1}] = {y[i + 1]:.6g} m"
            )
        y.flags.writeable = False
        z.flags.writeable = False
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "z", z)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_points(cls, y, z, *, name: str = "", kind: str = "rail") -> "Profile":
        """Validate points given in arc order (either direction) and build a profile.

        ``y``, ``z`` (n,) [m]. Consecutive duplicate points are removed; if ``y`` runs downward
        the order is reversed. Raises ValueError if fewer than 4 distinct points remain, a value
        is not finite, or the profile folds back on itself (``y`` not monotone in arc order).
        """
        y = np.asarray(y, dtype=float).ravel()
        z = np.asarray(z, dtype=float).ravel()
        if y.shape != z.shape:
            raise ValueError(f"y, z: must have equal length, got {y.size} and {z.size}")
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            bad = int(np.argmax(~(np.isfinite(y) & np.isfinite(z))))
            raise ValueError(f"y, z: must be finite; point {bad} is ({y[bad]}, {z[bad]})")
        if y.size:
            keep = np.ones(y.size, dtype=bool)
            keep[1:] = (np.diff(y) != 0.0) | (np.diff(z) != 0.0)
            y, z = y[keep], z[keep]
        if y.size < 4:
            raise ValueError(f"y: a profile needs at least 4 distinct points, got {y.size}")
        if y[-1] < y[0]:
            y, z = y[::-1], z[::-1]
        dy = np.diff(y)
        if np.any(dy <= 0.0):
            i = int(np.argmax(dy <= 0.0))
            raise ValueError(
                f"y: the profile folds back on itself (y not strictly monotone in arc order) near "
                f"point {i}: y = {y[i]:.6g} m followed by {y[i + 1]:.6g} m"
            )
        return cls(y=y, z=z, name=name, kind=kind)

    @classmethod
    def from_file(cls, path, *, kind: str | None = None, flip_z: bool | None = None,
                  mirror: bool = False, name: str | None = None, units: str = "auto") -> "Profile":
        """Read a profile file (SIMPACK .prr/.prw, MiniProf .ban/.whl, two-column text in mm).

        See :mod:`rail_env.profiles.formats` for the formats and coordinate conventions:
        ``flip_z=None`` (default) detects an upside-down file from its shape, ``units="auto"``
        a file written in metres from its extent (``"mm"``, ``"m"`` to say).
        """
        y, z, kind = formats.read_points(path, kind=kind, flip_z=flip_z, mirror=mirror, units=units)
        try:
            return cls.from_points(y, z, name=name if name is not None else Path(path).stem, kind=kind)
        except ValueError as err:
            raise ValueError(f"{path}: {err}") from None

    # ------------------------------------------------------------------ parametrisation
    @cached_property
    def s(self) -> np.ndarray:
        """(n,) cumulative chord length of the points [m] (the spline parameter, ≈ arc length)."""
        out = np.zeros(self.y.size)
        np.cumsum(np.hypot(np.diff(self.y), np.diff(self.z)), out=out[1:])
        out.flags.writeable = False
        return out

    @property
    def length(self) -> float:
        """Arc length of the profile [m]."""
        return float(self.s[-1])

    @cached_property
    def _spline(self):
        """C² cubic spline s -> (y, z)."""
        from scipy.interpolate import make_interp_spline  # here, not at import: it costs ~0.5–1 s

        return make_interp_spline(self.s, np.column_stack([self.y, self.z]), k=3)

    @cached_property
    def _dspline(self):
        return self._spline.derivative(1)

    @cached_property
    def _ddspline(self):
        return self._spline.derivative(2)

    def _check_s(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if not np.all(np.isfinite(s)):
            raise ValueError("s: must be finite (got NaN or inf)")
        tol = 1e-12 + 1e-12 * self.length
        if s.size and (s.min() < -tol or s.max() > self.length + tol):
            raise ValueError(f"s: must lie in [0, {self.length:.6g}] m, got values in [{s.min():.6g}, {s.max():.6g}]")
        return np.clip(s, 0.0, self.length)

    def position(self, s) -> np.ndarray:
        """Point on the profile at arc length ``s`` [m]; returns (..., 2) (y, z) [m]."""
        return self._spline(self._check_s(s))

    def tangent(self, s) -> np.ndarray:
        """Unit tangent (..., 2) at ``s`` [m], in the direction of increasing s (and y)."""
        d = self._dspline(self._check_s(s))
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def normal(self, s) -> np.ndarray:
        """Unit normal (..., 2) at ``s`` [m] pointing out of the material.

        Rail: the tangent turned +90° (up on the crown); wheel: turned −90° (down on the tread).
        """
        t = self.tangent(s)
        rot = np.stack([-t[..., 1], t[..., 0]], axis=-1)
        return rot if self.kind == "rail" else -rot

    def curvature(self, s) -> np.ndarray:
        """Signed curvature at ``s`` [1/m]: > 0 where convex seen from outside the material."""
        s = self._check_s(s)
        d = self._dspline(s)
        dd = self._ddspline(s)
        k_std = (d[..., 0] * dd[..., 1] - d[..., 1] * dd[..., 0]) / np.hypot(d[..., 0], d[..., 1]) ** 3
        # k_std is the curvature to the left of the direction of travel (counter-clockwise turning);
        # the outward normal is on the left for the rail, on the right for the wheel.
        return -k_std if self.kind == "rail" else k_std

    # ------------------------------------------------------------------ as a function of y
    def _check_y(self, y) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        if not np.all(np.isfinite(y)):
            raise ValueError("y: must be finite (got NaN or inf)")
        lo, hi = self.y[0], self.y[-1]
        tol = 1e-12
        if y.size and (y.min() < lo - tol or y.max() > hi + tol):
            raise ValueError(
                f"y: must lie in [{lo:.6g}, {hi:.6g}] m (the extent of profile {self.name!r}), "
                f"got values in [{y.min():.6g}, {y.max():.6g}]"
            )
        return np.clip(y, lo, hi)

    def s_at(self, y) -> np.ndarray:
        """Arc length ``s`` [m] of the point with lateral coordinate ``y`` [m] (same shape)."""
        y = self._check_y(y)
        i = np.clip(np.searchsorted(self.y, y, side="right") - 1, 0, self.y.size - 2)
        s_lo, s_hi = self.s[i], self.s[i + 1]
        y_lo, y_hi = self.y[i], self.y[i + 1]
        s = s_lo + (y - y_lo) / (y_hi - y_lo) * (s_hi - s_lo)
        # bracketed Newton on y(s) = y: the chord guess is already O(h²) close
        for _ in range(4):
            f = self._spline(s)[..., 0] - y
            dfds = self._dspline(s)[..., 0]
            step = np.where(dfds > 1e-12, f / np.maximum(dfds, 1e-12), 0.0)
            s = np.clip(s - step, s_lo, s_hi)
        return s

    def height(self, y) -> np.ndarray:
        """Profile height z [m] at lateral coordinate ``y`` [m] (same shape as ``y``)."""
        return self._spline(self.s_at(y))[..., 1]

    def slope(self, y) -> np.ndarray:
        """dz/dy [-] at lateral coordinate ``y`` [m] (±inf at a vertical tangent)."""
        d = self._dspline(self.s_at(y))
        with np.errstate(divide="ignore"):
            return d[..., 1] / d[..., 0]

    def curvature_y(self, y) -> np.ndarray:
        """Signed curvature [1/m] at lateral coordinate ``y`` [m]; sign as in :meth:`curvature`."""
        return self.curvature(self.s_at(y))

    # ------------------------------------------------------------------ transforms
    def mirror(self) -> "Profile":
        """The profile reflected y → −y (reordered so y increases); kind and material side kept."""
        return dataclasses.replace(self, y=-self.y[::-1], z=self.z[::-1].copy())

    def cant(self, angle: float, pivot=(0.0, 0.0)) -> "Profile":
        """Rotate by ``angle`` [rad] counter-clockwise in the (y, z) plane about ``pivot`` [m].

        Used for the rail inclination (1:40 → angle = ±atan(1/40) depending on the side). Raises
        ValueError if the rotated profile is no longer single-valued in y.
        """
        a = finite_scalar("angle", angle)
        py, pz = (finite_scalar("pivot", v) for v in pivot)
        c, sn = np.cos(a), np.sin(a)
        dy, dz = self.y - py, self.z - pz
        return Profile.from_points(py + c * dy - sn * dz, pz + sn * dy + c * dz, name=self.name, kind=self.kind)

    def shifted(self, dy: float = 0.0, dz: float = 0.0) -> "Profile":
        """The profile translated by (``dy``, ``dz``) [m]."""
        dy = finite_scalar("dy", dy)
        dz = finite_scalar("dz", dz)
        return dataclasses.replace(self, y=self.y + dy, z=self.z + dz)

    def sampled(self, dy: float):
        """Uniform samples for numba kernels: ``(y0, dy, z)``.

        ``y0`` [m] is ``y.min()``, ``dy`` [m] the spacing as given, ``z`` (m,) [m] the heights at
        ``y0 + i*dy`` for all i with ``y0 + i*dy <= y.max()``.
        """
        from rail_env._validation import positive

        dy = positive("dy", dy)
        n = int(np.floor((self.y[-1] - self.y[0]) / dy * (1 + 1e-12))) + 1
        if n < 2:
            raise ValueError(f"dy: must be smaller than the profile width {self.y[-1] - self.y[0]:.6g} m, got {dy}")
        yy = np.minimum(self.y[0] + dy * np.arange(n), self.y[-1])
        return float(self.y[0]), dy, self.height(yy)

    # ------------------------------------------------------------------ misc
    def to_file(self, path, *, fmt: str | None = None) -> Path:
        """Write the profile in mm, atomically (format from the suffix, see
        :mod:`rail_env.profiles.formats`). Returns the path."""
        return formats.write_points(self.y, self.z, self.name, self.kind, path, fmt=fmt)

    def __repr__(self) -> str:
        return (f"Profile(name={self.name!r}, kind={self.kind!r}, n={self.y.size}, "
                f"y=[{self.y[0]:.4g}, {self.y[-1]:.4g}] m)")
