"""Precomputed contact geometry over the lateral shift of a wheelset.

- :func:`contact_table` → :class:`ContactTable` (docs/architecture.md §3): rigid wheelset on rigid rails,
  for each lateral shift the roll and vertical position for which both wheels touch, and the
  rolling radii, contact angles and contact positions that follow (the classical Δr function).
- :func:`branch_table` → :class:`BranchTable`: the fast dynamics path's per-wheel table of
  contact-point branches, with the numba kernel :func:`interpolate_branches`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import math

import numba

from rail_env._validation import finite_array, in_range, positive
from rail_env.contact.geometry import (SIDE_NAMES, Track, WheelsetPose, _point_at, _refine, contact_search,
                                       gap_curve, local_minima, rigid_contact_pose)

__all__ = ["ContactTable", "contact_table", "BranchTable", "branch_table"]


@dataclass(frozen=True, eq=False)
class ContactTable:
    """Rigid contact geometry of a wheelset over lateral shifts ``y`` (all arrays (n,)).

    Contact angles are the unsigned angles between the contact normal and the vertical (track
    frame); ``*_signed`` are signed in the track frame (left flange > 0, right flange < 0). Where
    a wheel touches at two points (``two_point_*``) the quantities are those of the point with the
    smaller gap (the primary point); with rigid profiles the second point touches within the
    search tolerance only.
    """

    track: Track  #: profiles and placement used
    y: np.ndarray  #: (n,) lateral shift of the wheelset [m], positive to the left
    z: np.ndarray  #: (n,) vertical position of the axle centre relative to nominal [m]
    roll: np.ndarray  #: (n,) roll angle [rad], positive lifts the left wheel
    rolling_radius_left: np.ndarray  #: (n,) [m]
    rolling_radius_right: np.ndarray  #: (n,) [m]
    contact_angle_left: np.ndarray  #: (n,) unsigned angle of the normal to the vertical [rad]
    contact_angle_right: np.ndarray  #: (n,) [rad]
    contact_angle_left_signed: np.ndarray  #: (n,) signed in the track frame [rad]
    contact_angle_right_signed: np.ndarray  #: (n,) signed in the track frame [rad]
    wheel_position_left: np.ndarray  #: (n,) contact point on the wheel profile, S [m]
    wheel_position_right: np.ndarray  #: (n,) S [m]
    rail_position_left: np.ndarray  #: (n,) contact point on the rail profile, y of the upright rail [m]
    rail_position_right: np.ndarray  #: (n,) [m]
    contact_y_left: np.ndarray  #: (n,) lateral position of the contact point, track frame [m]
    contact_y_right: np.ndarray  #: (n,) [m]
    two_point_left: np.ndarray  #: (n,) bool, a second point touches within the tolerance
    two_point_right: np.ndarray  #: (n,) bool

    @property
    def delta_r(self) -> np.ndarray:
        """(n,) rolling radius difference r_left − r_right [m] (> 0 for y > 0 on a coned tread)."""
        return self.rolling_radius_left - self.rolling_radius_right

    def __len__(self) -> int:
        return self.y.size


def contact_table(y, *, wheel=None, rail=None, gauge=1.435, inclination=1 / 40,
                  flange_back_distance=1.360, nominal_radius=0.46, track: Track | None = None,
                  tolerance: float = 1e-5) -> ContactTable:
    """Contact geometry of a rigid wheelset on rigid rails for lateral shifts ``y`` [m] (array).

    For each shift the roll and vertical position are found so that both wheels touch
    (:func:`rail_env.contact.geometry.rigid_contact_pose`), then each wheel's contact point is
    searched (:func:`rail_env.contact.geometry.contact_search`, two-point contact within
    ``tolerance`` [m]). ``wheel``/``rail`` default to S1002/UIC60; ``track`` (a
    :class:`~rail_env.contact.geometry.Track`) overrides all placement arguments. Raises
    ValueError naming the shift for which a wheel has no valid contact (beyond derailment).
    """
    yy = finite_array("y", y)
    scalar = yy.ndim == 0
    yy = np.atleast_1d(yy).astype(float)
    if yy.ndim != 1:
        raise ValueError(f"y: expected a scalar or a 1-D array, got shape {yy.shape}")
    if track is None:
        track = Track(wheel=wheel, rail=rail, gauge=gauge, inclination=inclination,
                      flange_back_distance=flange_back_distance, nominal_radius=nominal_radius)
    n = yy.size
    out = {k: np.zeros(n) for k in ("z", "roll", "rl", "rr", "al", "ar", "sl", "sr", "pl", "pr", "yl", "yr")}
    two = {0: np.zeros(n, bool), 1: np.zeros(n, bool)}
    for k, yk in enumerate(yy):
        pose = rigid_contact_pose(track, float(yk))
        out["z"][k], out["roll"][k] = pose.z, pose.roll
        for side, (r, a, s, p, ly) in enumerate((("rl", "al", "sl", "pl", "yl"), ("rr", "ar", "sr", "pr", "yr"))):
            res = contact_search(track, pose, side, tolerance=tolerance)
            if not res.in_contact:
                raise ValueError(f"y: no valid contact on the {SIDE_NAMES[side]} wheel at y = {yk * 1e3:.3f} mm "
                                 f"({res.reason})")
            c = res.primary
            out[r][k], out[a][k], out[s][k] = c.rolling_radius, c.contact_angle, c.wheel_y
            out[p][k], out[ly][k] = c.rail_y, c.position[1]
            two[side][k] = res.two_point
    return ContactTable(
        track=track, y=yy, z=out["z"], roll=out["roll"],
        rolling_radius_left=out["rl"], rolling_radius_right=out["rr"],
        contact_angle_left=np.abs(out["al"]), contact_angle_right=np.abs(out["ar"]),
        contact_angle_left_signed=out["al"], contact_angle_right_signed=out["ar"],
        wheel_position_left=out["sl"], wheel_position_right=out["sr"],
        rail_position_left=out["pl"], rail_position_right=out["pr"],
        contact_y_left=out["yl"], contact_y_right=out["yr"],
        two_point_left=two[0], two_point_right=two[1],
    )


# ======================================================================== branch table
# Field indices of BranchTable.data[..., field] (module-level so numba kernels can use them).
F_GAP = 0  #: vertical gap at the minimum with the wheel at the reference pose [m] (> 0: open)
F_Y_RAIL = 1  #: lateral position of the point on the rail profile (upright rail's own y) [m]
F_Y_WHEEL = 2  #: wheel coordinate S of the point [m]
F_ANGLE = 3  #: contact angle, signed in the side-local frame (> 0 towards the flange) [rad]
F_RADIUS = 4  #: rolling radius at the point [m]
F_CURV_WHEEL = 5  #: lateral curvature of the wheel profile, convex > 0 [1/m]
F_CURV_RAIL = 6  #: lateral curvature of the rail profile, convex > 0 [1/m]
F_CURV_X = 7  #: longitudinal (circumferential) normal curvature of the wheel, cos γ_w / r [1/m]
F_LEVER = 8  #: lateral distance of the point from the axle centre, towards the field side [m]
F_HEIGHT = 9  #: height of the point on the rail (track frame, rail tops at 0) [m]
F_LEAD = 10  #: ∂x/∂ψ_local: longitudinal position of the point per unit local yaw [m/rad]
F_ROLL = 11  #: local roll of the wheelset at which the row was computed [rad]
F_ID = 12  #: branch identity (a float-coded integer); neighbours with different ids do not interpolate
F_VALID = 13  #: 1.0 where the branch exists, else 0.0
F_YAW2 = 14  #: yaw coefficient of the gap: gap(ψ_l) ≈ F_GAP + F_YAW2·ψ_l² [m/rad²]
N_FIELDS = 15
#: names of the fields, in index order
FIELD_NAMES = ("gap", "y_rail", "y_wheel", "angle", "radius", "curv_wheel", "curv_rail", "curv_x", "lever",
               "height", "lead", "roll", "id", "valid", "yaw2")
#: local yaw [rad] at which F_YAW2 is fitted (the gap is even in yaw; typical hunting amplitude)
YAW_REF = 5e-3
#: F_GAP of an invalid entry [m]: far open, so a consumer that forgets F_VALID still sees no contact
INVALID_GAP = 1.0


@dataclass(frozen=True, eq=False)
class BranchTable:
    """Precomputed contact-point branches of ONE wheel on its rail (the fast dynamics path).

    By mirror symmetry one table serves both wheels, in the side-local frame (ℓ towards the
    field side). The abscissa is the wheel's lateral offset ``u`` from its nominal position,
    positive towards the field side: ``u = +y`` for the left wheel and ``u = −y`` for the right
    wheel (y the wheelset's lateral shift, track frame); similarly local roll ``φ_l = σ·roll`` and
    local yaw ``ψ_l = σ·yaw`` with σ = +1 left, −1 right.

    ``data`` (n_u, max_branches, N_FIELDS) float64 on the uniform grid ``u = u0 + i·du`` holds for
    each u up to ``max_branches`` candidate contact points: the local minima of the vertical gap
    between wheel envelope and rail (tread, flange root, flange). Each slot follows one branch
    continuously in u (identity ``F_ID``), so a jump of the contact point is a switch from one
    branch to another, never an interpolated smear. No NaN: invalid entries have ``F_VALID = 0``
    and ``F_GAP = INVALID_GAP``.

    **What a row assumes.** Row i is computed for the wheelset at lateral shift u_i, yaw 0, local
    roll ``F_ROLL`` (the rigid two-wheel contact roll φ0(u) when built with ``roll="rigid"``, or a
    constant), and the axle centre at the reference height ``nominal_radius`` above the rail tops
    (pose z = 0). A consumer with the actual axle displacement z (up), local roll φ_l and yaw ψ_l
    gets, to first order in Δφ = φ_l − F_ROLL, for every valid branch k (the point k moves up by
    Δz_k = z + Δφ·lever_k and towards the field side by Δφ·r_k when the wheelset rolls about its
    axle centre):

        gap_k   ≈ F_GAP_k(u') + z + Δφ · F_LEVER_k          (vertical gap; approach = −gap_k if < 0)
        u'      = u + Δφ · F_RADIUS_k                        (rolling about the axle centre also
                                                              shifts the low wheel point laterally)

    with F_* read from the row interpolated at u' and Δφ = φ_l − F_ROLL of that same row (with
    ``roll="rigid"`` F_ROLL varies with u, so take it where the other fields are taken); one
    fixed-point pass (u' from the row at u) is enough: the error is second order in Δφ.
        x_k     ≈ ψ_l · F_LEAD_k                             (longitudinal position from the axle)
        gap_k  += F_YAW2_k · ψ_l²                            (yaw, even; fitted at ψ_l = YAW_REF)

    The yaw changes the gap to second order: on the tread about 0.1 µm at 2 mrad, but on the flange
    (γ ≈ 70°) −3 µm at 2 mrad and −20 µm at 5 mrad (the yawed flange cuts deeper), comparable to the
    Hertz approach, hence F_YAW2; the contact point's shift along the profiles with yaw (≈ 0.02 mm
    on the flange at 5 mrad) is not tabulated. The contact angle in the track frame is ``σ·F_ANGLE``; Hertz
    curvatures are A = ½ F_CURV_X, B = ½ (F_CURV_WHEEL + F_CURV_RAIL).
    """

    track: Track  #: profiles and placement used
    data: np.ndarray  #: (n_u, max_branches, N_FIELDS) float64, fields F_*
    u0: float  #: first grid point [m]
    du: float  #: grid step [m]
    roll_mode: str  #: "rigid" or "constant"

    @property
    def u(self) -> np.ndarray:
        """(n_u,) grid of lateral wheel offsets [m]."""
        return self.u0 + self.du * np.arange(self.data.shape[0])

    @property
    def max_branches(self) -> int:
        return self.data.shape[1]

    def field(self, name: str) -> np.ndarray:
        """(n_u, max_branches) one field by name (see FIELD_NAMES)."""
        if name not in FIELD_NAMES:
            raise ValueError(f"name: must be one of {FIELD_NAMES}, got {name!r}")
        return self.data[:, :, FIELD_NAMES.index(name)]

    def at(self, u: float) -> np.ndarray:
        """(max_branches, N_FIELDS) the interpolated branches at ``u`` [m] (Python convenience).
        Raises ValueError outside the table."""
        out = np.empty(self.data.shape[1:])
        if interpolate_branches(self.data, self.u0, self.du, float(u), out) != 0:
            raise ValueError(f"u: must lie in [{self.u0:.6g}, {self.u[-1]:.6g}] m, got {u!r}")
        return out


@numba.njit(cache=True)
def interpolate_branches(data, u0, du, u, out):
    """Interpolate the branch table at ``u`` [m] into ``out`` (max_branches, N_FIELDS).

    Linear within a branch; a branch that is invalid at either neighbouring grid point, or whose
    identity changes between them, is returned invalid (F_VALID 0, F_GAP INVALID_GAP). Returns 0,
    or 1 if ``u`` lies outside the table (then every branch is invalid).
    """
    n_u = data.shape[0]
    nb = data.shape[1]
    nf = data.shape[2]
    t = (u - u0) / du
    if not (t >= 0.0 and t <= n_u - 1.0):
        for b in range(nb):
            for f in range(nf):
                out[b, f] = 0.0
            out[b, F_GAP] = INVALID_GAP
        return 1
    i = int(t)
    if i > n_u - 2:
        i = n_u - 2
    w = t - i
    for b in range(nb):
        ok = (data[i, b, F_VALID] > 0.5 and data[i + 1, b, F_VALID] > 0.5
              and data[i, b, F_ID] == data[i + 1, b, F_ID])
        if ok:
            for f in range(nf):
                out[b, f] = (1.0 - w) * data[i, b, f] + w * data[i + 1, b, f]
        else:
            for f in range(nf):
                out[b, f] = 0.0
            out[b, F_GAP] = INVALID_GAP
    return 0


@numba.njit(cache=True)
def interpolate_branches_batch(data, u0, du, u, out):
    """Batch form: ``u`` (n,) [m], ``out`` (n, max_branches, N_FIELDS); returns the number of
    entries outside the table."""
    bad = 0
    for k in range(u.shape[0]):
        bad += interpolate_branches(data, u0, du, u[k], out[k])
    return bad


def _row(track: Track, u: float, roll: float, cutoff: float):
    """Candidates of the left wheel at lateral shift u and local roll: list of field vectors."""
    pose = WheelsetPose(y=u, roll=roll)
    try:
        curve = gap_curve(track, pose, 0)
        yawed = gap_curve(track, WheelsetPose(y=u, roll=roll, yaw=YAW_REF), 0)
    except ValueError:
        return []
    y_mins = local_minima(yawed.gap)
    mins = local_minima(curve.gap)
    if not mins:
        return []
    g0 = min(curve.gap[i] for i in mins)
    rows = []
    tip = track.flange_tip()
    for i in mins:
        if curve.gap[i] > g0 + cutoff:
            continue
        c = _point_at(track, curve, 0, i)
        if c.wheel_y < tip + 1e-3:  # flange tip or back: not a running contact
            continue
        v = np.zeros(N_FIELDS)
        v[F_GAP], v[F_Y_RAIL], v[F_Y_WHEEL] = c.gap, c.rail_y, c.wheel_y
        v[F_ANGLE], v[F_RADIUS] = c.local_angle, c.rolling_radius
        v[F_CURV_WHEEL], v[F_CURV_RAIL] = c.wheel_curvature, c.rail_curvature
        v[F_CURV_X] = math.cos(c.wheel_angle) / c.rolling_radius
        v[F_LEVER], v[F_HEIGHT] = c.lateral - u, c.height
        # x = −ψ_l (w − r dz_w/dS), w = lever (module docstring of geometry: silhouette condition)
        v[F_LEAD] = -(track.tape_circle_lateral + c.wheel_y - c.rolling_radius * math.tan(c.wheel_angle))
        v[F_ROLL], v[F_VALID] = roll, 1.0
        if y_mins:  # the yawed minimum of this branch: the nearest in S
            j = min(y_mins, key=lambda k: abs(yawed.wheel_S[k] - c.wheel_y))
            if abs(yawed.wheel_S[j] - c.wheel_y) < 1e-3:
                v[F_YAW2] = (_refine(yawed.l, yawed.gap, j)[1] - c.gap) / YAW_REF**2
        rows.append(v)
    return rows


def _rigid_roll(track: Track, u: np.ndarray, step: float) -> np.ndarray:
    """Rigid two-wheel contact roll φ0(u) [rad] on ``u`` (odd in u), from contact_table on a grid
    of ``step``; held constant beyond the last shift with a valid rigid contact."""
    umax = float(np.max(np.abs(u)))
    y = np.arange(0.0, umax + step, step)
    roll = np.zeros(y.size)
    last = 0.0
    valid_to = y.size
    for k, yk in enumerate(y):
        try:
            last = rigid_contact_pose(track, float(yk)).roll
        except ValueError:
            valid_to = k
            break
        roll[k] = last
    roll[valid_to:] = roll[valid_to - 1] if valid_to > 0 else 0.0
    return np.sign(u) * np.interp(np.abs(u), y, roll)


def branch_table(*, track: Track | None = None, span: float = 0.020, du: float = 2e-5, max_branches: int = 3,
                 roll="rigid", roll_step: float = 2.5e-4, match_tolerance: float = 2e-3,
                 cutoff: float = 0.03) -> BranchTable:
    """Build the :class:`BranchTable` of one wheel on its rail over u ∈ [−span, span] [m].

    ``roll`` = "rigid" tabulates along the rigid two-wheel contact roll φ0(u) (from
    :func:`rail_env.contact.geometry.rigid_contact_pose` every ``roll_step`` [m], interpolated),
    so a consumer's Δφ stays small; a number tabulates at that constant local roll [rad].
    Branch identity follows the wheel coordinate S of each minimum (nearest within
    ``match_tolerance`` [m] of the previous grid point); minima more than ``cutoff`` [m] above the
    lowest one are ignored; at most ``max_branches`` (the lowest gaps) are kept per u.
    """
    track = Track() if track is None else track
    span = in_range("span", span, 1e-4, 0.05)
    du = in_range("du", du, 1e-6, 1e-3)
    if not (isinstance(max_branches, int) and 1 <= max_branches <= 8):
        raise ValueError(f"max_branches: must be an integer in [1, 8], got {max_branches!r}")
    match_tolerance = positive("match_tolerance", match_tolerance)
    cutoff = positive("cutoff", cutoff)
    n = int(round(2.0 * span / du)) + 1
    u = -span + du * np.arange(n)
    if roll == "rigid":
        rolls = _rigid_roll(track, u, positive("roll_step", roll_step))
        mode = "rigid"
    else:
        rolls = np.full(n, in_range("roll", roll, -0.05, 0.05))
        mode = "constant"
    data = np.zeros((n, max_branches, N_FIELDS))
    data[:, :, F_GAP] = INVALID_GAP
    next_id = 0
    for i in range(n):
        rows = sorted(_row(track, float(u[i]), float(rolls[i]), cutoff), key=lambda v: v[F_GAP])[:max_branches]
        prev = data[i - 1] if i > 0 else None
        taken = [False] * max_branches
        placed = [False] * len(rows)
        if prev is not None:
            # continue existing branches: nearest S first
            pairs = sorted(
                (abs(v[F_Y_WHEEL] - prev[b, F_Y_WHEEL]), j, b)
                for j, v in enumerate(rows) for b in range(max_branches)
                if prev[b, F_VALID] > 0.5 and abs(v[F_Y_WHEEL] - prev[b, F_Y_WHEEL]) <= match_tolerance
            )
            for _, j, b in pairs:
                if taken[b] or placed[j]:
                    continue
                data[i, b] = rows[j]
                data[i, b, F_ID] = prev[b, F_ID]
                taken[b] = placed[j] = True
            # a fast slide: the lowest minimum ran further than match_tolerance in one step, its old
            # branch has no continuation and the new lowest is unmatched. The minimum moved
            # continuously (no second point touches), so continue the branch (interpolate) rather
            # than leave a gap in the contact.
            valid_prev = [b for b in range(max_branches) if prev[b, F_VALID] > 0.5]
            if rows and valid_prev and not placed[0]:
                b = min(valid_prev, key=lambda k: prev[k, F_GAP])
                if not taken[b]:
                    data[i, b] = rows[0]
                    data[i, b, F_ID] = prev[b, F_ID]
                    taken[b] = placed[0] = True
        for j, v in enumerate(rows):
            if placed[j]:
                continue
            # a new branch: prefer a slot that was free before, else one whose branch ended
            free = [b for b in range(max_branches) if not taken[b]]
            free.sort(key=lambda b: 0 if prev is None or prev[b, F_VALID] < 0.5 else 1)
            b = free[0]
            data[i, b] = v
            data[i, b, F_ID] = float(next_id)
            next_id += 1
            taken[b] = placed[j] = True
    return BranchTable(track=track, data=data, u0=float(u[0]), du=du, roll_mode=mode)
