"""Wheel–rail contact geometry: track and wheelset placement, wheel envelope, contact search.

Paper §2.3 and Fig. 7. The wheel is a body of revolution; the rail is a prism along x (straight
track). Projected along x, the wheel's silhouette seen by the rail is its *envelope*: for each
lateral wheel coordinate S the point of the wheel circle at S where the wheel's surface normal is
perpendicular to x (for an unyawed wheelset the lowest point of the circle; with yaw it moves ahead
of or behind the axle plane by about ``r·tan(γ)·ψ``). Contact candidates are the local minima of
the vertical gap between this envelope and the rail profile, in the rail's cross-section plane.

Frames
------
- **Track frame** (docs/architecture.md §2): x along the track, y lateral positive to the LEFT, z up; z = 0
  is the plane of the tops of the rails.
- **Side-local frame** of side ``s`` (0 = left, 1 = right; sign σ = +1, −1): ``(x, ℓ, z)`` with
  ``ℓ = σ·y`` the lateral coordinate from the track centre line, positive towards that side's
  field side. It is the mirror image of the track frame for the right side, so one set of formulas
  serves both rails. Angles measured in it (``local`` contact angles, local roll ``σ·roll``, local
  yaw ``σ·yaw``) are positive when they tilt the normal towards the gauge side / lift the field side.
- **Profiles** (:mod:`rail_env.profiles`): rail upright with its own ``y`` (positive to the field
  side) and z = 0 at the crown; wheel ``y = S``, ``z = −(r(S) − r0)``.

Placement (:class:`Track`)
--------------------------
The rail profile is turned by the inclination ``atan(inclination)`` (head towards the track
centre, i.e. counter-clockwise in the side-local frame), then shifted so that its highest point
lies at z = 0 and its gauge face, 14 mm below that, lies at ``ℓ = gauge/2``. The wheels sit on an
axle of the nominal wheelset with the flange backs ``flange_back_distance`` apart, so the tape
circle of each wheel lies at ``ℓ = flange_back_distance/2 − S_back`` (0.750 m for S1002, whose
flange back is at S = −70 mm); the axle centre lies at height ``nominal_radius`` above the rail
tops when the pose's z is 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from rail_env import constants
from rail_env._validation import finite_scalar, in_range

#: side index -> sign σ of the side-local lateral axis (ℓ = σ·y)
SIDE_SIGN = (1.0, -1.0)
SIDE_NAMES = ("left", "right")

#: default sampling step of the profiles along their arc length [m]
DEFAULT_SAMPLE_SPACING = 2e-5
#: default tolerance [m] within which a second local gap minimum counts as touching (two-point contact)
DEFAULT_CONTACT_TOLERANCE = 1e-5
#: a deeper rigid interpenetration [m] means the pose is not physical (the wheel cuts into the rail)
MAX_INTERPENETRATION = 2e-3
#: a contact within this distance of the flange tip (or beyond it) means the flange is on the rail top [m]
_TIP_ZONE = 1e-3
#: minima of the gap separated by a hump lower than this [m] are one minimum (sampling noise)
_PROMINENCE = 1e-7


def _s1002():
    from rail_env.profiles import s1002

    return s1002()


def _uic60():
    from rail_env.profiles import uic60

    return uic60()


def side_index(side) -> int:
    """Return 0 (left) or 1 (right) for ``side`` given as 0/1 or "left"/"right"."""
    if side in (0, "left"):
        return 0
    if side in (1, "right"):
        return 1
    raise ValueError(f"side: must be 0, 1, 'left' or 'right', got {side!r}")


# ====================================================================================== pose
@dataclass(frozen=True)
class WheelsetPose:
    """Rigid-body pose of a wheelset relative to its nominal position on the track.

    Nominal: axle centre on the track centre line at height ``nominal_radius`` above the rail tops,
    axle along y. Rotations: roll about x (positive lifts the left wheel), then yaw about z
    (positive turns the front to the left): ``R = Rz(yaw) · Rx(roll)``.
    """

    y: float = 0.0  #: lateral displacement of the axle centre [m], positive to the left
    z: float = 0.0  #: vertical displacement of the axle centre [m], positive up
    roll: float = 0.0  #: roll angle about x [rad]
    yaw: float = 0.0  #: yaw angle about z [rad]

    def __post_init__(self):
        for name in ("y", "z", "roll", "yaw"):
            object.__setattr__(self, name, finite_scalar(f"pose.{name}", getattr(self, name)))
        in_range("pose.y", self.y, -0.1, 0.1)
        in_range("pose.z", self.z, -0.1, 0.1)
        in_range("pose.roll", self.roll, -0.1, 0.1)
        in_range("pose.yaw", self.yaw, -0.2, 0.2)

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) rotation matrix wheelset → track frame, ``Rz(yaw) · Rx(roll)``."""
        cr, sr = math.cos(self.roll), math.sin(self.roll)
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
        rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        return rz @ rx


# ===================================================================================== track
@dataclass(frozen=True, eq=False)
class Track:
    """Wheel and rail profiles and the standard placement of a wheelset on the track.

    Defaults: S1002 wheels on UIC60 rails inclined 1:40, gauge 1435 mm (measured 14 mm below the
    top of the rails), flange-back distance 1360 mm, nominal radius 0.46 m (paper §3).
    Everything derived from these (placement, sampled profiles) is a property.
    """

    wheel: object = field(default_factory=_s1002)  #: wheel Profile (kind "wheel"), local frame [m]
    rail: object = field(default_factory=_uic60)  #: rail Profile (kind "rail"), upright [m]
    gauge: float = constants.GAUGE  #: track gauge [m]
    inclination: float = constants.RAIL_INCLINATION  #: rail inclination towards the track centre [-]
    flange_back_distance: float = constants.FLANGE_BACK_DISTANCE  #: back-to-back distance [m]
    nominal_radius: float = constants.NOMINAL_WHEEL_RADIUS  #: wheel radius at the tape circle [m]
    gauge_depth: float = constants.GAUGE_MEASURING_DEPTH  #: depth of the gauge measuring point [m]
    sample_spacing: float = DEFAULT_SAMPLE_SPACING  #: arc-length step of the sampled profiles [m]

    def __post_init__(self):
        if self.wheel is None:
            object.__setattr__(self, "wheel", _s1002())
        if self.rail is None:
            object.__setattr__(self, "rail", _uic60())
        for name, prof, kind in (("wheel", self.wheel, "wheel"), ("rail", self.rail, "rail")):
            if not hasattr(prof, "y") or not hasattr(prof, "position"):
                raise ValueError(f"{name}: expected a rail_env.profiles.Profile, got {type(prof).__name__}")
            if getattr(prof, "kind", kind) != kind:
                raise ValueError(f"{name}: expected a profile of kind {kind!r}, got {prof.kind!r}")
        object.__setattr__(self, "gauge", in_range("gauge", self.gauge, 0.5, 2.0))
        object.__setattr__(self, "inclination", in_range("inclination", self.inclination, -0.1, 0.1))
        object.__setattr__(self, "flange_back_distance",
                           in_range("flange_back_distance", self.flange_back_distance, 0.4, self.gauge,
                                    high_open=True))
        object.__setattr__(self, "nominal_radius", in_range("nominal_radius", self.nominal_radius, 0.1, 1.5))
        object.__setattr__(self, "gauge_depth", in_range("gauge_depth", self.gauge_depth, 0.0, 0.03))
        object.__setattr__(self, "sample_spacing", in_range("sample_spacing", self.sample_spacing, 1e-6, 5e-4))

    # ------------------------------------------------------------------ placement
    @property
    def cant_angle(self) -> float:
        """Rail cant angle ``atan(inclination)`` [rad]."""
        return math.atan(self.inclination)

    @property
    def tape_circle_lateral(self) -> float:
        """Lateral distance ℓ of each wheel's tape circle from the axle centre [m] (0.750 for S1002)."""
        return 0.5 * self.flange_back_distance - float(self.wheel.y[0])

    @property
    def tape_circle_distance(self) -> float:
        """Distance between the two tape circles [m] (1.500 for S1002 at 1360 mm back-to-back)."""
        return 2.0 * self.tape_circle_lateral

    @cached_property
    def _rail_placement(self):
        """(ℓ0, z0): side-local position of the rail profile's origin (crown) [m]."""
        c, s = math.cos(self.cant_angle), math.sin(self.cant_angle)
        yz = self.rail.position(self._rail_s)  # the same points as rail_samples, so their top is 0
        yr, zr = c * yz[:, 0] - s * yz[:, 1], s * yz[:, 0] + c * yz[:, 1]
        top = float(zr.max())
        level = top - self.gauge_depth
        below = zr <= level
        i_top = int(np.argmax(zr))
        # gauge face: the crossing of the level on the gauge side of the highest point
        idx = np.nonzero(below[:i_top])[0]
        if idx.size == 0:
            raise ValueError(f"rail: the profile does not reach {self.gauge_depth * 1e3:.1f} mm below its top "
                             "on the gauge side, so the gauge cannot be measured")
        i = int(idx[-1])
        t = (level - zr[i]) / (zr[i + 1] - zr[i])
        y_gauge = yr[i] + t * (yr[i + 1] - yr[i])
        return 0.5 * self.gauge - y_gauge, -top

    @property
    def rail_origin(self) -> tuple[float, float]:
        """Side-local (ℓ, z) of the rail profile's origin (the crown) [m]."""
        return self._rail_placement

    def rail_to_local(self, y_rail, z_rail):
        """Rail profile coordinates [m] → side-local (ℓ, z) [m] (inclined and placed)."""
        c, s = math.cos(self.cant_angle), math.sin(self.cant_angle)
        l0, z0 = self._rail_placement
        y_rail, z_rail = np.asarray(y_rail, float), np.asarray(z_rail, float)
        return l0 + c * y_rail - s * z_rail, z0 + s * y_rail + c * z_rail

    # ------------------------------------------------------------------ samples
    @cached_property
    def _rail_s(self) -> np.ndarray:
        n = max(int(math.ceil(self.rail.length / self.sample_spacing)), 8) + 1
        return np.linspace(0.0, self.rail.length, n)

    @cached_property
    def rail_samples(self) -> dict:
        """Rail sampled uniformly in arc length: side-local ``l``, ``z``, profile ``y``, ``angle``
        (slope angle in the side-local frame) [rad] and ``curvature`` [1/m], each (m,)."""
        p = self.rail
        s = self._rail_s
        yz = p.position(s)
        t = p.tangent(s)
        ell, z = self.rail_to_local(yz[:, 0], yz[:, 1])
        if np.any(np.diff(ell) <= 0.0):
            raise ValueError("rail: the inclined rail profile folds back on itself (not single-valued in y)")
        return {"l": ell, "z": z, "y": yz[:, 0], "angle": np.arctan2(t[:, 1], t[:, 0]) + self.cant_angle,
                "curvature": p.curvature(s)}

    @cached_property
    def wheel_samples(self) -> dict:
        """Wheel sampled uniformly in arc length: ``S``, ``z`` (= r0 − r), ``r`` radius, ``nS``,
        ``nz`` outward unit normal of the profile, ``curvature`` [1/m], each (m,)."""
        p = self.wheel
        n = max(int(math.ceil(p.length / self.sample_spacing)), 8) + 1
        s = np.linspace(0.0, p.length, n)
        yz = p.position(s)
        nrm = p.normal(s)
        r = self.nominal_radius - yz[:, 1]
        if np.any(r <= 0.0):
            raise ValueError("wheel: the profile reaches the axle (radius ≤ 0); check nominal_radius")
        return {"S": yz[:, 0], "z": yz[:, 1], "r": r, "nS": nrm[:, 0], "nz": nrm[:, 1],
                "curvature": p.curvature(s)}

    @cached_property
    def tables(self):
        """(W (7, m_w), R (5, m_r), C (N_CONST,)): the sampled profiles as the compiled geometry
        reads them (`rail_env.contact._geometry_kernels`): wheel rows S, z, r, n_S, n_z [m, -],
        curvature [1/m], slope angle [rad]; rail rows side-local ℓ, z, profile y [m], slope angle
        (side-local) [rad], curvature [1/m]; constants r0, tape-circle ℓ, sample spacing, wheel
        and rail profile y ranges, rail crown (ℓ, z), flange-tip S [m]."""
        from rail_env.contact import _geometry_kernels as K

        w, r = self.wheel_samples, self.rail_samples
        t = self.wheel.tangent(np.linspace(0.0, self.wheel.length, w["S"].size))
        with np.errstate(divide="ignore"):
            angle = np.where(t[:, 0] != 0.0, np.arctan(t[:, 1] / np.where(t[:, 0] != 0.0, t[:, 0], 1.0)),
                             np.copysign(0.5 * np.pi, t[:, 1]))
        W = np.ascontiguousarray(np.stack([w["S"], w["z"], w["r"], w["nS"], w["nz"], w["curvature"], angle]))
        R = np.ascontiguousarray(np.stack([r["l"], r["z"], r["y"], r["angle"], r["curvature"]]))
        C = np.zeros(K.N_CONST)
        C[K.C_R0] = self.nominal_radius
        C[K.C_ELL] = self.tape_circle_lateral
        C[K.C_DS] = self.sample_spacing
        C[K.C_WY0], C[K.C_WY1] = float(self.wheel.y[0]), float(self.wheel.y[-1])
        C[K.C_RY0], C[K.C_RY1] = float(self.rail.y[0]), float(self.rail.y[-1])
        C[K.C_RL0], C[K.C_RZ0] = self.rail_origin
        C[K.C_TIP] = self.flange_tip()
        for a in (W, R, C):
            a.setflags(write=False)
        return W, R, C

    @cached_property
    def kernel_scratch(self):
        """Work arrays of the compiled geometry on these tables (`_geometry_kernels.scratch`):
        made once per track, overwritten by every kernel call (not thread-safe; the batched
        element makes its own per thread)."""
        from rail_env.contact import _geometry_kernels as K

        return K.scratch(*self.tables[:2])

    def flange_tip(self) -> float:
        """S [m] of the flange tip (lowest point of the wheel profile on its flange side)."""
        w = self.wheel_samples
        return float(w["S"][int(np.argmin(w["z"]))])


# ================================================================================== envelope
def wheel_envelope(track: Track, pose: WheelsetPose, side) -> dict:
    """The wheel envelope of one wheel in the side-local frame.

    For each sampled wheel coordinate S, the point of the wheel circle at S whose surface normal is
    perpendicular to x (the silhouette seen along the rail). Returns a dict of (m,) arrays:
    ``S`` [m], ``l`` lateral ℓ [m], ``z`` height [m] (track frame, rail tops at 0), ``x``
    longitudinal position relative to the axle centre [m], ``r`` wheel radius at S [m],
    ``theta`` the angle of the point on the circle from its lowest point [rad]. Only the part that
    is single-valued in ℓ is kept (near a vertical flange back a rolled wheel can fold over).
    """
    i = side_index(side)
    sig = SIDE_SIGN[i]
    w = track.wheel_samples
    R = pose.rotation
    e_a = R[:, 1]  # axle direction (track frame, towards the left)
    f = sig * e_a  # axial unit towards this wheel's field side
    centre0 = np.array([0.0, pose.y, track.nominal_radius + pose.z])
    # u1: unit in the circle plane pointing most downward; u2 = u1 × e_a (≈ +x)
    v = np.array([0.0, 0.0, 1.0]) - e_a[2] * e_a
    u1 = -v / np.linalg.norm(v)
    u2 = np.cross(u1, e_a)
    wdist = track.tape_circle_lateral + w["S"]  # distance of the circle from the axle centre along f
    r = w["r"]
    if pose.yaw == 0.0:
        # the lowest point of each circle already has its normal in the y-z plane (θ = 0)
        theta = np.zeros_like(r)
        Px = np.zeros_like(r)
        Py = centre0[1] + wdist * f[1] + r * u1[1]
        Pz = centre0[2] + wdist * f[2] + r * u1[2]
    else:
        # silhouette condition n·e_x = 0, with n = nS f − nz ρ (ρ outward radial):
        #   ρ_x = nS f_x / nz,  ρ(θ) = cosθ u1 + sinθ u2  ->  A cosθ + B sinθ = C
        nz = np.minimum(w["nz"], -1e-6)
        C = np.clip(w["nS"] * f[0] / nz, -0.9, 0.9)
        A, B = u1[0], u2[0]
        Rab = math.hypot(A, B)
        theta = math.atan2(B, A) - np.arccos(np.clip(C / Rab, -1.0, 1.0))
        theta = (theta + np.pi) % (2.0 * np.pi) - np.pi
        rc, rs = r * np.cos(theta), r * np.sin(theta)
        Px = centre0[0] + wdist * f[0] + rc * u1[0] + rs * u2[0]
        Py = centre0[1] + wdist * f[1] + rc * u1[1] + rs * u2[1]
        Pz = centre0[2] + wdist * f[2] + rc * u1[2] + rs * u2[2]
    ell = sig * Py
    keep = slice(None)
    d = np.diff(ell)
    if not d.min() > 0.0:
        keep = slice(int(np.nonzero(d <= 0.0)[0][-1]) + 1, None)
    return {"S": w["S"][keep], "l": ell[keep], "z": Pz[keep], "x": Px[keep], "r": r[keep],
            "theta": theta[keep]}


@dataclass(frozen=True)
class GapCurve:
    """Vertical gap between wheel envelope and rail profile along the rail (one side).

    All arrays (m,) on the rail samples that the envelope covers, in the side-local frame.
    """

    l: np.ndarray  #: lateral position ℓ [m]
    gap: np.ndarray  #: vertical gap wheel − rail [m] (negative: interpenetration)
    rail_z: np.ndarray  #: rail surface height [m]
    rail_y: np.ndarray  #: rail profile coordinate y [m]
    rail_angle: np.ndarray  #: slope angle of the rail surface in the side-local frame [rad]
    wheel_S: np.ndarray  #: wheel coordinate S of the envelope point above [m]
    x: np.ndarray  #: longitudinal position of the envelope point relative to the axle centre [m]
    radius: np.ndarray  #: wheel radius at S [m]
    edge_l: tuple  #: (ℓ_min, ℓ_max) of the envelope [m]


def gap_curve(track: Track, pose: WheelsetPose, side) -> GapCurve:
    """Vertical gap wheel envelope − rail as a function of ℓ on one side (see :class:`GapCurve`)."""
    env = wheel_envelope(track, pose, side)
    rs = track.rail_samples
    lo, hi = env["l"][0], env["l"][-1]
    m = (rs["l"] >= lo) & (rs["l"] <= hi)
    if np.count_nonzero(m) < 3:
        raise ValueError(f"profiles never overlap laterally on the {SIDE_NAMES[side_index(side)]} side "
                         f"(pose y = {pose.y * 1e3:.2f} mm): the wheel is off its rail")
    ell = rs["l"][m]
    z_env = np.interp(ell, env["l"], env["z"])
    return GapCurve(
        l=ell,
        gap=z_env - rs["z"][m],
        rail_z=rs["z"][m],
        rail_y=rs["y"][m],
        rail_angle=rs["angle"][m],
        wheel_S=np.interp(ell, env["l"], env["S"]),
        x=np.interp(ell, env["l"], env["x"]),
        radius=np.interp(ell, env["l"], env["r"]),
        edge_l=(float(lo), float(hi)),
    )


def local_minima(g: np.ndarray, prominence: float = _PROMINENCE) -> list[int]:
    """Indices of the interior local minima of ``g`` (m,), merging minima that are separated by a
    hump lower than ``prominence`` (keeps the lower one). Ends are never minima."""
    g = np.asarray(g)
    if g.size < 3:
        return []
    inner = np.nonzero((g[1:-1] <= g[:-2]) & (g[1:-1] < g[2:]))[0] + 1
    mins = [int(i) for i in inner]
    merged: list[int] = []
    for i in mins:
        if merged:
            j = merged[-1]
            hump = float(g[j:i + 1].max())
            if hump - max(g[i], g[j]) < prominence:
                if g[i] < g[j]:
                    merged[-1] = i
                continue
        merged.append(i)
    return merged


# ============================================================================ contact points
@dataclass(frozen=True)
class ContactPoint:
    """One contact candidate (a local minimum of the vertical gap) on one wheel.

    Lengths in m, angles in rad. "Local" quantities are in the side-local frame (ℓ towards the
    field side); ``contact_angle`` is signed in the TRACK frame: the rotation about +x that turns
    the vertical into the contact normal (rail → wheel), so the left flange has δ > 0, the right
    flange δ < 0.
    """

    side: int  #: 0 left, 1 right
    gap: float  #: vertical gap at the minimum [m] (negative: interpenetration)
    lateral: float  #: ℓ of the point from the track centre line [m] (track y = σ·ℓ)
    height: float  #: z of the point on the rail surface (track frame) [m]
    x: float  #: longitudinal position of the point relative to the axle centre [m]
    rail_y: float  #: lateral coordinate on the rail profile (upright rail frame) [m]
    wheel_y: float  #: wheel coordinate S [m]
    local_angle: float  #: slope angle of the common tangent in the side-local frame [rad]
    rolling_radius: float  #: wheel radius at the point [m]
    wheel_angle: float  #: slope angle of the wheel profile at S in the wheelset frame [rad]
    wheel_curvature: float  #: lateral curvature of the wheel profile, convex > 0 [1/m]
    rail_curvature: float  #: lateral curvature of the rail profile, convex > 0 [1/m]

    @property
    def contact_angle(self) -> float:
        """Signed contact angle in the track frame [rad] (left flange > 0, right flange < 0)."""
        return SIDE_SIGN[self.side] * self.local_angle

    @property
    def position(self) -> np.ndarray:
        """(3,) point in the track frame relative to the track centre line [m] (x from the axle)."""
        return np.array([self.x, SIDE_SIGN[self.side] * self.lateral, self.height])

    @property
    def normal(self) -> np.ndarray:
        """(3,) unit contact normal in the track frame, pointing from the rail into the wheel."""
        d = self.contact_angle
        return np.array([0.0, -math.sin(d), math.cos(d)])

    @property
    def hertz_curvatures(self) -> tuple[float, float]:
        """Hertz relative curvatures (A, B) [1/m] (reference/contact.md): A along x from the wheel
        circle (normal curvature cos γ_w / r, Meusnier), the rail is straight along x; B across from
        the two profile curvatures. B ≤ 0 means conformal contact (Hertz does not apply)."""
        A = 0.5 * math.cos(self.wheel_angle) / self.rolling_radius
        B = 0.5 * (self.wheel_curvature + self.rail_curvature)
        return A, B


@dataclass(frozen=True)
class WheelContacts:
    """Result of the contact search on one wheel."""

    side: int  #: 0 left, 1 right
    candidates: tuple  #: all interior local minima of the gap (ContactPoint), by lateral position
    points: tuple  #: the candidates that touch: gap ≤ min gap + tolerance (1 or 2 for tread + flange)
    min_gap: float  #: smallest vertical gap [m] (negative: interpenetration); inf without contact
    in_contact: bool  #: False if no valid candidate exists (wheel off the rail, derailed)
    reason: str = ""  #: why there is no contact (empty if in_contact)

    @property
    def two_point(self) -> bool:
        """True if two or more separate points touch (e.g. tread and flange)."""
        return len(self.points) >= 2

    @property
    def primary(self) -> ContactPoint:
        """The candidate with the smallest gap."""
        if not self.in_contact:
            raise ValueError(f"no contact on the {SIDE_NAMES[self.side]} wheel: {self.reason}")
        return min(self.points, key=lambda p: p.gap)


def _refine(ell, g, i):
    """Vertex (ℓ*, g*) of the parabola through the samples i−1, i, i+1 (non-uniform spacing)."""
    x0, x1, x2 = ell[i - 1], ell[i], ell[i + 1]
    y0, y1, y2 = g[i - 1], g[i], g[i + 1]
    d01, d12 = (y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1)
    a = (d12 - d01) / (x2 - x0)  # p(x) = y0 + d01 (x − x0) + a (x − x0)(x − x1)
    if a <= 0.0:
        return float(x1), float(y1)
    xs = min(max(0.5 * (x0 + x1) - d01 / (2.0 * a), x0), x2)
    return float(xs), float(y0 + d01 * (xs - x0) + a * (xs - x0) * (xs - x1))


def _point_at(track: Track, curve: GapCurve, side: int, i: int) -> ContactPoint:
    ell_s, g_s = _refine(curve.l, curve.gap, i)
    # the parabola's vertex value; evaluate the interpolants at ℓ*
    sl = slice(max(i - 1, 0), i + 2)
    xs = curve.l[sl]

    def at(a):
        return float(np.interp(ell_s, xs, a[sl]))

    g_val = min(float(g_s), float(curve.gap[i]))
    S = at(curve.wheel_S)
    w = track.wheel
    S_c = float(np.clip(S, w.y[0], w.y[-1]))
    y_r = float(np.clip(at(curve.rail_y), track.rail.y[0], track.rail.y[-1]))
    wheel_slope = float(w.slope(S_c))
    return ContactPoint(
        side=side,
        gap=g_val,
        lateral=float(ell_s),
        height=at(curve.rail_z),
        x=at(curve.x),
        rail_y=y_r,
        wheel_y=S_c,
        local_angle=at(curve.rail_angle),
        rolling_radius=track.nominal_radius - float(w.height(S_c)),
        wheel_angle=math.atan(wheel_slope) if math.isfinite(wheel_slope) else math.copysign(math.pi / 2, wheel_slope),
        wheel_curvature=float(w.curvature_y(S_c)),
        rail_curvature=float(track.rail.curvature_y(y_r)),
    )


def contact_search(track: Track, pose: WheelsetPose, side, *,
                   tolerance: float = DEFAULT_CONTACT_TOLERANCE) -> WheelContacts:
    """Contact candidates and touching points of one wheel for a wheelset pose.

    All interior local minima of the vertical gap (wheel envelope − rail) are candidates; those
    within ``tolerance`` [m] of the smallest gap touch (two-point contact: tread and flange at
    once). If the smallest gap lies at the edge of the profiles' overlap (the flange has climbed
    over the rail, the wheel is off the rail) or there is no interior minimum, the result is
    flagged ``in_contact=False`` with a ``reason``, never NaN.
    """
    i_side = side_index(side)
    tolerance = in_range("tolerance", tolerance, 0.0, 1e-2)
    try:
        curve = gap_curve(track, pose, i_side)
    except ValueError as exc:
        return WheelContacts(i_side, (), (), math.inf, False, str(exc))
    mins = local_minima(curve.gap)
    cands = tuple(_point_at(track, curve, i_side, i) for i in mins)
    g_all = float(curve.gap.min())
    if not cands:
        return WheelContacts(i_side, (), (), math.inf, False, "the gap has no interior minimum (profiles never touch)")
    g_min = min(c.gap for c in cands)
    if g_all < g_min - 1e-9:
        # the smallest gap sits at the edge of the overlap: the flange is over the rail top / off the rail
        return WheelContacts(i_side, cands, (), math.inf, False,
                             f"the smallest gap lies at the edge of the profiles (pose y = {pose.y * 1e3:.2f} mm): "
                             "the wheel has climbed over the rail or left it (derailment)")
    tip = track.flange_tip()
    best = min(cands, key=lambda c: c.gap)
    if best.wheel_y < tip + _TIP_ZONE:
        return WheelContacts(i_side, cands, (), math.inf, False,
                             f"contact at or beyond the flange tip (S = {best.wheel_y * 1e3:.1f} mm, flange tip at "
                             f"{tip * 1e3:.1f} mm): the flange has climbed onto the rail (derailment)")
    if g_min < -MAX_INTERPENETRATION:
        return WheelContacts(i_side, cands, (), math.inf, False,
                             f"interpenetration {-g_min * 1e3:.2f} mm deeper than {MAX_INTERPENETRATION * 1e3:.0f} mm "
                             f"(pose y = {pose.y * 1e3:.2f} mm, z = {pose.z * 1e3:.2f} mm): not a physical pose")
    pts = tuple(c for c in cands if c.gap <= g_min + tolerance)
    return WheelContacts(i_side, cands, pts, g_min, True)


def min_gap(track: Track, pose: WheelsetPose, side) -> float:
    """Smallest vertical gap [m] of one wheel (negative: interpenetration); raises ValueError if the
    wheel has no valid contact (see :func:`contact_search`)."""
    res = contact_search(track, pose, side)
    if not res.in_contact:
        raise ValueError(res.reason)
    return res.min_gap


def _global_min_gap(track: Track, pose: WheelsetPose, side: int) -> float:
    """Smallest vertical gap [m] of one wheel over the whole overlap (cheap; no candidates)."""
    env = wheel_envelope(track, pose, side)
    rs = track.rail_samples
    lo, hi = np.searchsorted(rs["l"], [env["l"][0], env["l"][-1]])
    if hi - lo < 3:
        raise ValueError(f"profiles never overlap laterally on the {SIDE_NAMES[side]} side "
                         f"(pose y = {pose.y * 1e3:.2f} mm): the wheel is off its rail")
    ell = rs["l"][lo:hi]
    return float(np.min(np.interp(ell, env["l"], env["z"]) - rs["z"][lo:hi]))


def rigid_contact_pose(track: Track, y: float, *, yaw: float = 0.0, tol: float = 1e-10) -> WheelsetPose:
    """Pose of a rigid wheelset on rigid rails at lateral shift ``y`` [m]: the roll and vertical
    position for which both wheels just touch (smallest gap 0 on each side).

    The vertical gap of each wheel changes exactly by −Δz under a vertical shift, so only the roll
    is iterated: f(roll) = g_left(roll) − g_right(roll) = 0 (Brent's method), then z = −g_left.
    Raises ValueError if no roll up to ±0.05 rad balances the wheels (wheel off the rail).
    """
    from scipy.optimize import brentq

    y = in_range("y", y, -0.1, 0.1)

    def gaps(roll):
        p = WheelsetPose(y=y, roll=roll, yaw=yaw)
        return _global_min_gap(track, p, 0), _global_min_gap(track, p, 1)

    def f(roll):
        gl, gr = gaps(roll)
        return gl - gr

    f0 = f(0.0)
    if f0 == 0.0:
        roll = 0.0
    else:
        # df/droll ≈ (distance between the contact points) ≈ 1.5 m; expand a bracket from the Newton step
        step = -f0 / 1.5
        a, fa = 0.0, f0
        b = step * 1.5 if abs(step) > 1e-7 else math.copysign(1e-6, step if step else 1.0)
        fb = f(b)
        n = 0
        while fa * fb > 0.0:
            n += 1
            if n > 30 or abs(b) > 0.05:
                raise ValueError(f"y: no roll balances the wheelset at y = {y * 1e3:.3f} mm (wheel off the rail)")
            a, fa = b, fb
            b = 2.0 * b
            fb = f(b)
        roll = brentq(f, min(a, b), max(a, b), xtol=tol, rtol=1e-12) if fb != 0.0 else b
    gl, _ = gaps(roll)
    return WheelsetPose(y=y, z=-gl, roll=roll, yaw=yaw)
