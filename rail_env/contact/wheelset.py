"""Quasi-static wheel–rail contact of one wheelset: the study a railway engineer runs first on a
profile pair (paper §3.1, Fig. 10, 12, 13).

For a lateral shift y and yaw ψ of a rigid wheelset on rigid rails (profiles and placement from
`rail_env.contact.geometry.Track`), `wheelset_contact` finds the vertical position and the roll
at which each wheel carries ``wheel_load`` with elastic (half-space) contact, then the tangential
tractions at free rolling, in one compiled call (`rail_env.contact._detailed_kernels`):

1. the rigid pose where both wheels just touch (roll by the secant on g_left − g_right);
2. each wheel is pressed in vertically by Δz_w: pose z = z₀ − (Δz_L + Δz_R)/2,
   roll = roll₀ + (Δz_R − Δz_L)/(2ℓ) (ℓ the tape-circle half-distance); every separate patch of
   the wheel (tread and flange each on its own grid, refined along an axis on which it spans
   fewer than 5 elements) is solved with the approach that pose gives it (normal problem,
   prescribed approach, warm-started from the previous iteration), and Δz_w is updated by a
   secant on log F_z against log Δz (Hertz's F ∝ Δz^1.5 to start) until the vertical force
   Σ N_k cos δ_k matches W;
3. the axle's rotation rate χ̇ is found by Newton's method so that the creep forces exert no net
   torque on the axle (free rolling), or balance ``driving_torque``: the creepages are linear in
   χ̇, the first step takes the slope of Kalker's linear theory (−G c² C11 per patch), the
   later ones the secant, each tangential solve warm-started from the previous one.

The vertical equilibrium uses the normal forces only (the tangential forces' vertical parts,
F_y sin δ, are a few per cent of the load at most at the tread and are reported, not iterated).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from rail_env import _validation as v
from rail_env.contact.material import Material
from rail_env.contact.normal import NormalSolution
from rail_env.contact.tangential import TangentialSolution
from rail_env.units import to_si

#: default rolling speed [m/s]: the paper's 200 km/h (§3.1)
DEFAULT_VELOCITY = to_si(200.0, "km/h")
SIDES = ("left", "right")


@dataclass(frozen=True, eq=False)
class PatchContact:
    """One contact patch of one wheel: geometry, normal and tangential solution."""

    geometry: object  #: `rail_env.contact.gap.PatchGeometry` (grid, gap, plane angle, origin)
    normal: NormalSolution  #: pressure on the patch grid
    tangential: TangentialSolution | None  #: tractions (None before the tangential step)

    @property
    def pmax(self) -> float:
        """Maximum pressure [Pa]."""
        return self.normal.pmax

    @property
    def normal_force(self) -> float:
        """Normal force N [N]."""
        return self.normal.force

    @property
    def contact_angle(self) -> float:
        """Unsigned angle between the patch normal and the vertical [rad]."""
        return abs(self.geometry.plane_angle)

    @property
    def position(self) -> float:
        """Lateral position of the patch origin on the rail profile [m] (upright rail frame)."""
        return self.geometry.rail_position

    @property
    def creepage(self) -> tuple:
        """(ξ, η, φ) at the patch origin [-, -, 1/m]."""
        return self.geometry.creepage

    @property
    def force(self) -> np.ndarray:
        """(3,) force of the rail on the wheel in the track frame [N] (x, y, z)."""
        axes = self.geometry.axes  # rows: patch x, y, z in the track frame
        t = self.tangential.force if self.tangential is not None else np.zeros(2)
        return t[0] * axes[0] + t[1] * axes[1] + self.normal.force * axes[2]

    @property
    def power(self) -> float:
        """Frictional power [W]."""
        return self.tangential.power if self.tangential is not None else 0.0


@dataclass(frozen=True, eq=False)
class WheelContact:
    """Contact of one wheel with its rail: one entry per separate patch."""

    side: int  #: 0 left, 1 right
    patches: list = field(default_factory=list)  #: `PatchContact` per patch, by lateral position
    pose: object = None  #: the `WheelsetPose` of the solution
    chi_dot: float = math.nan  #: axle rotation rate [rad/s] (free rolling or the given torque)
    converged: bool = True  #: vertical equilibrium, free rolling and all solvers converged
    in_contact: bool = True  #: False: the wheel does not touch its rail (see ``reason``)
    reason: str = ""  #: why there is no contact (empty if in_contact)
    equilibrium_iterations: int = 0  #: iterations of the vertical equilibrium
    rolling_iterations: int = 0  #: Newton/secant iterations of the free-rolling condition
    equilibrium_converged: bool = True  #: the vertical loads met ``tol``
    rolling_converged: bool = True  #: the axle torque met ``tol`` (and its tangential solves theirs)

    @property
    def normal_force(self) -> float:
        """Sum of the patches' normal forces [N]."""
        return float(sum(p.normal_force for p in self.patches))

    @property
    def force(self) -> np.ndarray:
        """(3,) total force of the rail on the wheel, track frame [N]."""
        return np.sum([p.force for p in self.patches], axis=0) if self.patches else np.zeros(3)

    @property
    def pmax(self) -> float:
        """Largest pressure over the patches [Pa]."""
        return max((p.pmax for p in self.patches), default=0.0)

    @property
    def power(self) -> float:
        """Total frictional power [W]."""
        return float(sum(p.power for p in self.patches))

    @property
    def contact_angle(self) -> float:
        """Contact angle of the patch with the largest normal force [rad]."""
        return max(self.patches, key=lambda p: p.normal_force).contact_angle if self.patches else 0.0

    @property
    def two_point(self) -> bool:
        """True for two separate patches (tread and flange)."""
        return len(self.patches) >= 2


def wheelset_contact(lateral_shift, *, yaw=0.0, roll=None, wheel_load=50e3, mu=0.3,
                     velocity=DEFAULT_VELOCITY, grid_size=0.75e-3, wheel=None, rail=None, track=None,
                     material: Material | None = None, driving_torque=0.0, tangential=True,
                     tol=1e-4, max_iter=40) -> dict:
    """Quasi-static elastic contact of both wheels of a wheelset (module docstring), one compiled
    call (`rail_env.contact._detailed_kernels.wheelset_kernel`).

    lateral_shift: y of the wheelset [m] (> 0 to the left), |y| ≤ 20 mm; yaw [rad], |ψ| ≤ 50 mrad;
    roll: None (the roll and height at which both wheels carry ``wheel_load``) or a roll [rad]
    held fixed, |roll| ≤ 20 mrad (the height then makes both wheels together carry
    2·``wheel_load``); wheel_load: vertical load per wheel [N]; mu: friction coefficient;
    velocity: forward speed V [m/s]; grid_size: element size [m] (a patch spanning fewer than 5
    elements in a direction is gridded at grid/2, grid/4 or grid/8 along it); wheel, rail:
    `Profile` (default S1002, UIC60) or a ready `Track`; material: `Material` (default steel);
    driving_torque: torque on the axle [N m] (0: free rolling, found by Newton's method on the
    axle's rotation rate, warm-started solves); tangential: also solve the tangential problem;
    tol: relative tolerance of the load and torque balance; max_iter: equilibrium iterations.

    Returns {"left": WheelContact, "right": WheelContact}. A wheel without contact (off the rail,
    climbed over it) has no patches and ``in_contact=False`` with a ``reason``; non-convergence
    shows in ``converged`` and the iteration counts, never as an exception. Raises ValueError for
    bad arguments, a grid too fine for a patch (more than `CAPACITY` elements; names
    ``grid_size``) or a torque beyond adhesion.
    """
    from rail_env.contact import _detailed_kernels as D
    from rail_env.contact import _geometry_kernels as G
    from rail_env.contact.geometry import Track, WheelsetPose
    from rail_env.contact.kalker import kalker_table

    y = v.in_range("lateral_shift", lateral_shift, -0.02, 0.02)
    yaw = v.in_range("yaw", yaw, -0.05, 0.05)
    roll = math.nan if roll is None else v.in_range("roll", roll, -0.02, 0.02)
    W = v.in_range("wheel_load", wheel_load, 0.0, 1e6, low_open=True)
    mu = v.in_range("mu", mu, 0.0, 2.0, low_open=True)
    V = v.in_range("velocity", velocity, 0.0, 200.0, low_open=True)
    grid = v.in_range("grid_size", grid_size, 5e-5, 5e-3)
    M_d = v.finite_scalar("driving_torque", driving_torque)
    tol = v.in_range("tol", tol, 1e-10, 0.1)
    max_iter = int(v.in_range("max_iter", max_iter, 1, 1000))
    material = Material() if material is None else material
    if track is None:
        track = _track(wheel, rail)
    Wt, Rt, Ct = track.tables
    P, cap = G.MAX_PATCHES, D.CAPACITY
    meta = np.zeros((2, P, G.N_META))
    points = np.zeros((2, P, G.MAX_POINTS, G.N_POINT))
    # the field buffers are the track's (reused: the kernel writes every element it uses, and the
    # results get copies), so that a call does not fault in megabytes of fresh pages
    gaps, pres, tau, slip, sv, pd = _buffers(track)
    res = np.zeros((2, P, D.N_RES))
    wres = np.zeros((2, D.N_WRES))
    out = np.zeros(D.N_OUT)
    M, built = D.shared_masters(grid, material)
    D.wheelset_kernel(Wt, Rt, Ct, y, yaw, roll, W, mu, V, M_d, grid, 0.25, G.COARSE, tol, max_iter,
                      bool(tangential), 1e-5, 1e-5, material.nu, material.G, material.E_star, M, built,
                      kalker_table(material.nu), track.kernel_scratch, meta, points, gaps, pres, tau, slip, sv,
                      pd, res, wres, out)
    for s in (0, 1):
        if wres[s, D.WR_STATUS] == G.GRID_TOO_LARGE:
            raise ValueError(f"grid_size: a patch on the {SIDES[s]} wheel needs more than {cap} elements "
                             f"(or {G.N_AXIS} along an axis) at {grid * 1e3:.3f} mm; use a coarser grid")
        if wres[s, D.WR_STATUS] == G.TOO_NARROW:
            raise ValueError(f"grid_size: a patch on the {SIDES[s]} wheel spans fewer than {G.MIN_CELLS} "
                             f"elements even at grid/{2 ** G.MAX_LEVEL}; use a finer grid")
    if out[D.O_STATUS] == D.WS_NO_BALANCE:
        raise ValueError("driving_torque: no axle rotation rate balances it (beyond μ·N·r)")
    if out[D.O_STATUS] == D.WS_NO_RIGID_POSE:
        reason = (f"no roll balances the wheelset at y = {y * 1e3:.3f} mm: a wheel is off its rail")
        return {SIDES[s]: WheelContact(s, [], None, math.nan, True, in_contact=False, reason=reason)
                for s in (0, 1)}
    pose = WheelsetPose(y=out[D.O_Y], z=out[D.O_Z], roll=out[D.O_ROLL], yaw=out[D.O_YAW])
    chi = float(out[D.O_CHI])
    eq_ok, fr_ok = bool(out[D.O_EQ_OK]), bool(out[D.O_FR_OK]) or not tangential
    it_eq, it_fr = int(out[D.O_IT_EQ]), int(out[D.O_IT_FR])
    if not eq_ok:
        warnings.warn(f"wheelset_contact: vertical equilibrium not reached in {max_iter} iterations "
                      f"(relative residual {out[D.O_ERR]:.1e}: the load error, or for a load-controlled "
                      "patch the pose's approach error scaled to tol)", RuntimeWarning, stacklevel=2)
    result = {}
    for s in (0, 1):
        st, n_p = int(wres[s, D.WR_STATUS]), int(wres[s, D.WR_NP])
        patches = [_patch_contact(s, meta[s, k], points[s, k], gaps[s, k], pres[s, k], tau[s, k], slip[s, k],
                                  sv[s, k], pd[s, k], res[s, k], chi, V, tangential) for k in range(n_p)]
        ok = eq_ok and fr_ok and bool(wres[s, D.WR_CONV]) and all(p.normal.converged for p in patches) \
            and all(p.tangential is None or p.tangential.converged for p in patches)
        reason = "" if n_p else ("the wheel is lifted off its rail at this roll" if st == G.NO_INTERPENETRATION
                                 else G.STATUS_TEXT[st])
        result[SIDES[s]] = WheelContact(s, patches, pose, chi, ok, in_contact=n_p > 0, reason=reason,
                                        equilibrium_iterations=it_eq, rolling_iterations=it_fr,
                                        equilibrium_converged=eq_ok, rolling_converged=fr_ok)
    return result


def _buffers(track):
    """(gaps, pres, tau, slip, sv, pd) field buffers of `wheelset_kernel`, made once per track."""
    from rail_env.contact import _detailed_kernels as D
    from rail_env.contact import _geometry_kernels as G

    b = track.__dict__.get("_wheelset_buffers")
    if b is None:
        shape = (2, G.MAX_PATCHES, D.CAPACITY)
        two = (2, G.MAX_PATCHES, 2 * D.CAPACITY)
        b = (np.zeros(shape), np.zeros(shape), np.zeros(two), np.zeros(shape, bool), np.zeros(two),
             np.zeros(shape))
        object.__setattr__(track, "_wheelset_buffers", b)
    return b


#: Tracks of recent (wheel, rail) profile pairs: their sampled tables cost ~10 ms to build
_TRACKS: dict = {}


def _track(wheel, rail):
    """The standard `Track` of a profile pair (None: S1002, UIC60), made once per pair."""
    from rail_env.contact.geometry import Track

    key = (id(wheel), id(rail))
    hit = _TRACKS.get(key)
    if hit is None or hit[0] is not wheel or hit[1] is not rail:
        hit = _TRACKS[key] = (wheel, rail, Track(wheel=wheel, rail=rail))
        while len(_TRACKS) > 8:
            del _TRACKS[next(iter(_TRACKS))]
    return hit[2]


def _patch_contact(side, m, pts, gap_buf, p_buf, t_buf, s_buf, sv_buf, pd_buf, r, chi, V, tangential):
    """PatchContact from the kernel's rows and buffers of one patch (the fields copied out)."""
    from rail_env.contact import _detailed_kernels as D
    from rail_env.contact import _geometry_kernels as G
    from rail_env.contact.gap import PatchGeometry, point_from_row

    nx, ny = int(m[G.M_NX]), int(m[G.M_NY])
    n = nx * ny
    dx, dy = float(m[G.M_DX]), float(m[G.M_DY])
    x = m[G.M_X0] + dx * np.arange(nx)
    y = m[G.M_Y0] + dy * np.arange(ny)
    creep = tuple(float(r[c] + chi * r[d]) for c, d in ((D.R_XI, D.R_DXI), (D.R_ETA, D.R_DETA), (D.R_PHI, D.R_DPHI)))
    rigid = np.empty((2, nx, ny))
    rigid[0] = V * (creep[0] - creep[2] * y[None, :])
    rigid[1] = V * (creep[1] + creep[2] * x[:, None])
    geo = PatchGeometry(
        side=side, gap=gap_buf[:n].reshape(nx, ny).copy(), approach=float(m[G.M_APPROACH]),
        separation=float(m[G.M_SEPARATION]), dx=dx, dy=dy, x=x, y=y, plane_angle=float(m[G.M_DELTA]),
        origin=m[G.M_OX:G.M_OZ + 1].copy(), rolling_radius=float(m[G.M_RADIUS]),
        rail_position=float(m[G.M_RAIL_Y]), wheel_position=float(m[G.M_WHEEL_S]),
        points=tuple(point_from_row(side, pts[q]) for q in range(int(m[G.M_NPTS]))),
        chord=np.array([m[G.M_PLX:G.M_PLZ + 1], m[G.M_PRX:G.M_PRZ + 1]]), creepage=creep,
        slip_velocity=rigid, speed=V)
    p = p_buf[:n].reshape(nx, ny).copy()
    tol = 1e-5
    normal = NormalSolution(p, float(r[D.R_N]), float(m[G.M_APPROACH]), p > 0.0, int(r[D.R_IT_N]),
                            bool(r[D.R_EPS_N] < tol), float(r[D.R_EPS_N]), dx, dy)
    tang = None
    if tangential:
        X = np.broadcast_to(x[:, None], (nx, ny))
        Y = np.broadcast_to(y[None, :], (nx, ny))
        tang = TangentialSolution(
            traction=t_buf[:2 * n].reshape(2, nx, ny).copy(), slip=s_buf[:n].reshape(nx, ny).copy(),
            slip_velocity=sv_buf[:2 * n].reshape(2, nx, ny).copy(),
            power_density=pd_buf[:n].reshape(nx, ny).copy(),
            force=np.array([r[D.R_FX], r[D.R_FY]]), moment=float(r[D.R_MZ]), power=float(r[D.R_P]),
            iterations=int(r[D.R_IT_T]), converged=bool(r[D.R_EPS_T] < tol), residual=float(r[D.R_EPS_T]),
            contact=p > 0.0, x=X, y=Y)
    return PatchContact(geo, normal, tang)
