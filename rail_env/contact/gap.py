"""Interpenetration field and rigid slip of each contact patch of one wheel (paper §2.3, Fig. 7).

For a wheelset pose, the vertical gap between the wheel envelope and the rail profile
(:mod:`rail_env.contact.geometry`) is negative where the rigid bodies would interpenetrate.
Each connected interval of interpenetration along the rail is one contact patch (the tread and
the flange give two separate patches in two-point contact; the two near-touching tread points of
the centred S1002/UIC60 pair give one non-elliptic patch with two pressure maxima, paper Fig. 10).

Contact plane (Fig. 7): spanned by the rail's longitudinal axis x and the chord through the two
points P_L, P_R where the wheel envelope crosses the rail profile at the current
interpenetration. Its normal, pointing from the rail into the wheel, is the track's vertical
turned about +x by the plane angle δ (signed in the track frame: left flange δ > 0, right flange
δ < 0). Patch frame: x = track x (rolling direction), y = in the plane (towards the track's left
when δ = 0), z = the normal; (x, y, z) right-handed.

Gap field: the undeformed separation along the normal between wheel and rail on a regular grid
of cell centres in the plane, shifted to zero approach (its minimum is 0 at the deepest point),
so that ``interpenetration = approach − gap`` as :func:`rail_env.contact.solve_normal` expects.
Across the patch (y) it is exact on the sampled profiles; along x the wheel rises as
``cos(δ − φ_l)·(x − x_c(y))² / (2 r(y))`` (the circle of radius r seen along the normal;
``x_c`` the yaw lead of the envelope, φ_l the local roll), exact to O(x⁴/r³) < 1e-11 m for
patches under 10 mm.

Rigid slip (paper eq. 40, Kalker's convention): the velocity of the wheel's material point
relative to the rail, of the undeformed bodies, in the patch plane: ``v1 = V (ξ − φ y)``,
``v2 = V (η + φ x)``, from the wheelset's rigid-body motion (forward speed, lateral and vertical
velocity, roll and yaw rates, rotation χ̇ about the axle) at the patch origin, with spin
``φ = ω·n / V``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rail_env._validation import finite_array, finite_scalar, in_range, non_negative, positive
from rail_env.contact.geometry import ContactPoint, Track, WheelsetPose, side_index

#: default grid element size [m] (paper §3)
DEFAULT_GRID = 0.75e-3
#: minimum number of cells across the interpenetration region in each direction
MIN_CELLS = 5


@dataclass(frozen=True)
class WheelsetVelocity:
    """Rigid-body velocities of a wheelset in the track frame (rails at rest)."""

    V: float  #: forward speed [m/s] (> 0), also the reference rolling speed of the creepages
    y_dot: float = 0.0  #: lateral velocity of the axle centre [m/s], positive to the left
    z_dot: float = 0.0  #: vertical velocity [m/s]
    roll_rate: float = 0.0  #: [rad/s] about x
    yaw_rate: float = 0.0  #: [rad/s] about z
    chi_dot: float | None = None  #: rotation rate about the axle [rad/s] (rolling forward > 0); None: V / r0

    def __post_init__(self):
        object.__setattr__(self, "V", positive("velocity.V", self.V))
        for name in ("y_dot", "z_dot", "roll_rate", "yaw_rate"):
            object.__setattr__(self, name, finite_scalar(f"velocity.{name}", getattr(self, name)))
        if self.chi_dot is not None:
            object.__setattr__(self, "chi_dot", finite_scalar("velocity.chi_dot", self.chi_dot))


@dataclass(frozen=True, eq=False)
class PatchGeometry:
    """Geometry (and, with a velocity, the rigid slip) of one contact patch of one wheel.

    Grid arrays are (nx, ny), x first, on cell centres ``x`` (nx,), ``y`` (ny,) [m] of the patch
    frame, relative to the patch origin.
    """

    side: int  #: 0 left, 1 right
    gap: np.ndarray  #: (nx, ny) undeformed separation along the normal at zero approach [m], min ≈ 0
    approach: float  #: the pose's maximum interpenetration along the normal [m] (0 if none)
    separation: float  #: smallest separation if the bodies do not touch [m] (0 if they do)
    dx: float  #: grid step along x [m]
    dy: float  #: grid step along y [m]
    x: np.ndarray  #: (nx,) cell centres along the rolling direction [m]
    y: np.ndarray  #: (ny,) cell centres across, in the contact plane [m]
    plane_angle: float  #: δ, the normal turned from the vertical about +x (track frame) [rad]
    origin: np.ndarray  #: (3,) patch origin in the track frame [m] (x from the axle centre)
    rolling_radius: float  #: wheel radius at the origin [m]
    rail_position: float  #: lateral position of the origin on the rail profile (upright rail y) [m]
    wheel_position: float  #: wheel coordinate S of the origin [m]
    points: tuple  #: the ContactPoint candidates (gap minima) inside this patch
    chord: np.ndarray  #: (2, 3) P_L, P_R in the track frame [m]
    creepage: tuple | None = None  #: (ξ, η, φ) at the origin [-, -, 1/m], with a velocity
    slip_velocity: np.ndarray | None = None  #: (2, nx, ny) rigid slip v_{1,0}, v_{2,0} [m/s] (eq. 40)
    speed: float | None = None  #: the rolling speed V used for the creepages [m/s]

    @property
    def contact_angle(self) -> float:
        """Unsigned angle between the patch normal and the vertical [rad]."""
        return abs(self.plane_angle)

    @property
    def position(self) -> float:
        """Lateral position of the patch origin on the rail [m] (alias of ``rail_position``)."""
        return self.rail_position

    @property
    def normal(self) -> np.ndarray:
        """(3,) unit normal, rail → wheel, track frame."""
        return np.array([0.0, -math.sin(self.plane_angle), math.cos(self.plane_angle)])

    @property
    def axes(self) -> np.ndarray:
        """(3, 3) rows: patch x, y, z axes in the track frame."""
        d = self.plane_angle
        return np.array([[1.0, 0.0, 0.0], [0.0, math.cos(d), math.sin(d)], self.normal])

    @property
    def interpenetration(self) -> np.ndarray:
        """(nx, ny) rigid interpenetration ``approach − gap`` [m] (negative: open)."""
        return self.approach - self.gap


def point_from_row(side: int, row) -> ContactPoint:
    """ContactPoint of one row of the compiled search (`_geometry_kernels`, P_* columns)."""
    from rail_env.contact import _geometry_kernels as K

    return ContactPoint(side=side, gap=float(row[K.P_GAP]), lateral=float(row[K.P_LATERAL]),
                        height=float(row[K.P_HEIGHT]), x=float(row[K.P_X]), rail_y=float(row[K.P_RAIL_Y]),
                        wheel_y=float(row[K.P_WHEEL_S]), local_angle=float(row[K.P_ANGLE]),
                        rolling_radius=float(row[K.P_RADIUS]), wheel_angle=float(row[K.P_WHEEL_ANGLE]),
                        wheel_curvature=float(row[K.P_WHEEL_CURV]), rail_curvature=float(row[K.P_RAIL_CURV]))


def contact_patches(track: Track, pose: WheelsetPose, side, *, dx: float = DEFAULT_GRID, dy: float | None = None,
                    size_approach: float | None = None, margin: float = 0.25,
                    velocity: WheelsetVelocity | None = None, offsets=None,
                    anchored: bool = False) -> list[PatchGeometry]:
    """One :class:`PatchGeometry` per separate contact patch of one wheel at ``pose``.

    ``dx``, ``dy`` [m] grid steps (``dy`` defaults to ``dx``). The grid covers the region where
    the rigid bodies interpenetrate (which contains the elastic contact area, since the elastic
    deformation only removes interpenetration) plus ``margin`` (fraction of its size, at least two
    cells) on every side. ``size_approach`` [m], if given and larger than the pose's own
    approach, sizes the grid (and, if the pose does not interpenetrate, places the chord) as if the
    wheel were pressed in that far — use it when the normal problem is solved with a prescribed
    force whose approach is not known yet. With ``velocity`` (:class:`WheelsetVelocity`) the
    creepages and the rigid slip field are filled in. ``offsets`` (2, 6) [m, rad]: per side, the
    wheel profile's and the rail profile's (ℓ, z, roll) offsets in the side-local frame
    (`rail_env.contact._geometry_kernels`; None: the rigid pose). ``anchored``: cell centres on
    a lattice anchored at the patch origin, as `wheelset_contact` and the detailed element grid
    their patches (the grid then moves continuously with the pose), instead of centred on the
    patch.

    Runs the compiled search (`rail_env.contact._geometry_kernels.wheel_patches`). Raises
    ValueError if the wheel has no contact (off the rail), if neither the pose nor
    ``size_approach`` gives a positive interpenetration, or if a patch would have fewer than
    ``MIN_CELLS`` cells across (grid too coarse for the patch; `wheelset_contact` refines instead).
    """
    from rail_env.contact import _geometry_kernels as K

    i_side = side_index(side)
    dx = in_range("dx", dx, 1e-6, 1e-2)
    dy = dx if dy is None else in_range("dy", dy, 1e-6, 1e-2)
    margin = in_range("margin", margin, 0.0, 5.0)
    size_approach = 0.0 if size_approach is None else non_negative("size_approach", size_approach)
    off = np.zeros(6) if offsets is None else np.ascontiguousarray(
        finite_array("offsets", offsets, shape=(2, 6))[i_side])
    W, R, C = track.tables
    meta = np.zeros((K.MAX_PATCHES, K.N_META))
    pts = np.zeros((K.MAX_PATCHES, K.MAX_POINTS, K.N_POINT))
    cap = K.N_AXIS * K.N_AXIS
    gaps = np.empty((K.MAX_PATCHES, cap))
    p = np.array([pose.y, pose.z, pose.roll, pose.yaw])
    st, n = K.wheel_patches(W, R, C, p, i_side, off, dx, dy, size_approach, margin, K.COARSE, 0, cap,
                            bool(anchored), track.kernel_scratch, meta, pts, gaps)
    name = ("left", "right")[i_side]
    if st == K.TOO_NARROW:
        raise ValueError(f"dx: a patch on the {name} wheel spans fewer than {MIN_CELLS} cells of "
                         f"{dx * 1e3:.3f} × {dy * 1e3:.3f} mm; use a finer grid")
    if st == K.GRID_TOO_LARGE:
        raise ValueError(f"dx: a patch on the {name} wheel needs more than {K.N_AXIS} cells along an axis "
                         f"at {dx * 1e3:.3f} mm; use a coarser grid")
    if st == K.NO_INTERPENETRATION:
        raise ValueError(f"no interpenetration on the {name} wheel; press the wheel in or pass size_approach")
    if st != K.OK:
        raise ValueError(f"no contact on the {name} wheel (pose y = {pose.y * 1e3:.2f} mm): {K.STATUS_TEXT[st]}")
    out = []
    for k in range(n):
        m = meta[k]
        nx, ny = int(m[K.M_NX]), int(m[K.M_NY])
        hx, hy = float(m[K.M_DX]), float(m[K.M_DY])
        xs = m[K.M_X0] + hx * np.arange(nx)
        ys = m[K.M_Y0] + hy * np.arange(ny)
        origin = m[K.M_OX:K.M_OZ + 1].copy()
        delta = float(m[K.M_DELTA])
        creep = slip = None
        if velocity is not None:
            creep, slip = _rigid_slip(track, pose, velocity, origin, delta, xs, ys)
        out.append(PatchGeometry(
            side=i_side, gap=gaps[k, :nx * ny].reshape(nx, ny).copy(), approach=float(m[K.M_APPROACH]),
            separation=float(m[K.M_SEPARATION]), dx=hx, dy=hy, x=xs, y=ys, plane_angle=delta, origin=origin,
            rolling_radius=float(m[K.M_RADIUS]), rail_position=float(m[K.M_RAIL_Y]),
            wheel_position=float(m[K.M_WHEEL_S]),
            points=tuple(point_from_row(i_side, pts[k, q]) for q in range(int(m[K.M_NPTS]))),
            chord=np.array([m[K.M_PLX:K.M_PLZ + 1], m[K.M_PRX:K.M_PRZ + 1]]), creepage=creep,
            slip_velocity=slip, speed=None if velocity is None else velocity.V))
    return out


def _rigid_slip(track: Track, pose: WheelsetPose, vel: WheelsetVelocity, origin, delta, xs, ys):
    """Creepages at the origin and the rigid slip field (2, nx, ny) [m/s] (paper eq. 40)."""
    from rail_env.contact._geometry_kernels import creepage

    chi_dot = vel.V / track.nominal_radius if vel.chi_dot is None else vel.chi_dot
    creep = creepage(np.array([pose.y, pose.z, pose.roll, pose.yaw]),
                     np.array([vel.V, vel.y_dot, vel.z_dot, vel.roll_rate, vel.yaw_rate, chi_dot]),
                     track.nominal_radius, origin, delta)
    xi, eta, phi = (float(c) for c in creep)
    slip = np.empty((2, xs.size, ys.size))
    slip[0] = vel.V * (xi - phi * ys[None, :])
    slip[1] = vel.V * (eta + phi * xs[:, None])
    return (xi, eta, phi), slip
