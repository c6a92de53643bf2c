"""Tangential contact problem (paper eq. 40–43): traction, adhesion and slip zones, slip velocity
and frictional power density. The solver follows below the result record."""

from __future__ import annotations

import math
import warnings
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from numba import njit

from rail_env import _validation as v
from rail_env.contact._box import dot2, target_windows
from rail_env.contact.influence import _influence
from rail_env.contact.material import Material


@dataclass(frozen=True)
class TangentialSolution:
    """Tangential tractions on the contact grid; forces and moments are those the RAIL exerts on
    the WHEEL (Kalker: Fx = −G c² C11 ξ for small creepage)."""

    traction: np.ndarray  #: (2, nx, ny) tangential traction (τ1, τ2) on the wheel [Pa]
    slip: np.ndarray  #: (nx, ny) bool, element slides (eq. 42); False outside the contact
    slip_velocity: np.ndarray  #: (2, nx, ny) slip velocity of the wheel relative to the rail [m/s]
    power_density: np.ndarray  #: (nx, ny) frictional power density −τ·s_rel ≥ 0 [W/m²]
    force: np.ndarray  #: (2,) tangential force (Fx, Fy) on the wheel [N]
    moment: float  #: spin moment Mz about the contact normal on the wheel [N m]
    power: float  #: total frictional power ∫ P_F/A dA [W]
    iterations: int  #: solver iterations (outer sweeps) used
    converged: bool  #: the iteration met its tolerance
    residual: float = 0.0  #: final relative change of the traction [-]
    contact: np.ndarray | None = None  #: (nx, ny) bool, elements in the contact area
    x: np.ndarray | None = None  #: (nx, ny) element x coordinate [m] (rolling direction)
    y: np.ndarray | None = None  #: (nx, ny) element y coordinate [m]
    #: (2, nx, ny) tangential displacement difference u [m] after a transient step; None after
    #: steady rolling (a transient step from it computes it from the traction)
    displacement: np.ndarray | None = None

    @property
    def adhesion(self) -> np.ndarray:
        """(nx, ny) bool: in contact and sticking (eq. 41)."""
        c = self.contact if self.contact is not None else np.ones(self.slip.shape, bool)
        return c & ~self.slip

    @property
    def Fx(self) -> float:
        """Longitudinal creep force on the wheel [N]."""
        return float(self.force[0])

    @property
    def Fy(self) -> float:
        """Lateral creep force on the wheel [N]."""
        return float(self.force[1])


# ---------------------------------------------------------------- the solver
#
# Discretisation (Kalker 1990, CONTACT): piecewise-constant traction τ on the normal problem's
# grid, u = A ∗ τ the tangential displacement difference (eq. 31–32, `influence`), and per time
# step of rolling distance Δq the slip distance of the wheel relative to the rail
#
#     S_I = W_I + u_I − u'_I ,      W_I = Δq · w_I,   w = (ξ − φ y, η + φ x)          (eq. 40, 43)
#
# u' is the previous deformation of the same material, i.e. u* carried over the rolling
# distance: u'_I = u*(x_I + Δq). Steady rolling (dt None) takes Δq = dx and u* = u itself, so
# u'_I = u_{I+1} (the upstream element) and S = W + D ∗ τ with D(o) = A(o) − A(o + e_x): the
# discrete form of s = w − ∂u/∂x. A transient step (dt given) takes Δq = V dt and u* from
# ``previous``. Coulomb's law per element (eq. 41–42): S_I = 0 and |τ_I| ≤ μ p_I (adhesion), or
# |τ_I| = μ p_I and τ_I = −μ p_I S_I/|S_I| (slip).
#
# Algorithm: non-linear block Gauss–Seidel of Kalker and Vollebregt (CONTACT's "SteadyGS" for
# steady rolling, "ConvexGS" for a transient step), written afresh here. Steady rolling iterates
# on the traction INCREMENTS along the rolling direction σ_I = τ_I − τ_{I+1} (I+1 the upstream
# neighbour), because u_I − u_{I+1} = (A ∗ σ)_I with the symmetric positive definite A:
#
#     S = W + A ∗ σ .
#
# Rows (fixed y) are swept from the trailing to the leading edge. Changing τ_I by δ with the
# increments of the downstream adhesion elements kept (their tractions move with τ_I) puts +δ on
# σ_I and −δ on σ_J, J the first downstream element in slip or outside the contact; so the local
# 2×2 problem at I has the coefficient A(0) − A(J − I) and is solved exactly: adhesion if the
# sticking traction lies inside the disc |τ| ≤ μp, else the slip traction from
# Σ_k b_k²/(c_k + σ)² = (μp)² (Newton, monotone). Element-wise Gauss–Seidel on τ itself fails
# for steady rolling (from the leading edge it diverges, from the trailing edge it converges at
# one element per sweep); on σ it converges in tens of sweeps. A transient step iterates on τ
# (S = W − u' + A ∗ τ, A SPD, Gauss–Seidel converges). S_I is evaluated on the fly from the
# current σ (or τ) over the contact's bounding box.


@njit(cache=True)
def _local(bx, by, cx, cy, g):
    """Element problem S = b + diag(c) τ, |τ| ≤ g. Returns (τx, τy, slipping)."""
    tx = -bx / cx
    ty = -by / cy
    if tx * tx + ty * ty <= g * g:
        return tx, ty, False
    if g <= 0.0:
        return 0.0, 0.0, True
    # slip: τ = −(C + σ I)⁻¹ b with |τ| = g, σ ≥ 0 (σ = |S|/g)
    sig = max(math.sqrt(bx * bx + by * by) / g - 0.5 * (cx + cy), 0.0)
    for _ in range(30):
        ax = cx + sig
        ay = cy + sig
        f = (bx / ax) ** 2 + (by / ay) ** 2 - g * g
        df = -2.0 * (bx * bx / ax**3 + by * by / ay**3)
        if df == 0.0:
            break
        ds = -f / df
        sig += ds
        if sig < 0.0:
            sig = 0.0
        if abs(ds) <= 1e-14 * (sig + cx):
            break
    tx = -bx / (cx + sig)
    ty = -by / (cy + sig)
    s = g / math.sqrt(tx * tx + ty * ty)  # land exactly on the bound
    return tx * s, ty * s, True


@njit(cache=True)
def _downstream(tau, sx, sy, slipping, bound, contact, i, j, r0, j0, bw):
    """After τ_I changed: adhesion downstream keeps its increment (moves with τ_I, clipped to
    the bound), slip keeps its traction, the exterior takes the drop to zero. σ = (sx, sy) is
    stored box-local (row r0, column j0 at 0, row stride bw); below row r0 it is zero."""
    for k in range(i - 1, r0 - 1, -1):
        ux = tau[0, k + 1, j]
        uy = tau[1, k + 1, j]
        f = (k - r0) * bw + (j - j0)
        if contact[k, j]:
            if slipping[k, j]:
                sx[f] = tau[0, k, j] - ux
                sy[f] = tau[1, k, j] - uy
                break  # τ_k stays: nothing changes further downstream
            px = ux + sx[f]
            py = uy + sy[f]
            m2 = px * px + py * py
            g = bound[k, j]
            if m2 > g * g:
                c = g / math.sqrt(m2)
                px *= c
                py *= c
            tau[0, k, j] = px
            tau[1, k, j] = py
            sx[f] = px - ux
            sy[f] = py - uy
        else:
            nsx = -ux
            nsy = -uy
            if nsx == sx[f] and nsy == sy[f]:
                break  # nothing changes further downstream
            sx[f] = nsx
            sy[f] = nsy


@njit(cache=True)
def contact_box(contact, steady):
    """(r0, i0, i1, j0, j1): bounding box [i0, i1) × [j0, j1) of the contact (i1 = 0: none);
    σ lives on rows [r0, i1) (steady rolling: also the exterior row behind the patch)."""
    nx, ny = contact.shape
    i0 = nx
    i1 = 0
    j0 = ny
    j1 = 0
    for i in range(nx):
        for j in range(ny):
            if contact[i, j]:
                i0 = min(i0, i)
                i1 = max(i1, i + 1)
                j0 = min(j0, j)
                j1 = max(j1, j + 1)
    r0 = max(i0 - 1, 0) if steady else i0
    return r0, i0, i1, j0, j1


@njit(cache=True)
def _gs_tangential(axx, ayy, axy, W, tau, slipping, bound, contact, steady, tol, max_iter, omega,
                   S_out):
    """Block Gauss–Seidel (see the comment above). tau (2, nx, ny) is the start and is
    overwritten, as is the (nx, ny) bool array ``slipping`` (start: the previous slip area); W
    the fixed part of S; bound = μp; S_out (2, nx, ny) receives each contact element's slip S
    after its last local update. Returns (sweeps, relative change). Builds the windows of
    `_gs_windows`."""
    nx = tau.shape[1]
    ny = tau.shape[2]
    r0, i0, i1, j0, j1 = contact_box(contact, steady)
    if i1 == 0:
        return 0, 0.0
    kxx = target_windows(axx, nx, ny, i1 - r0, j1 - j0)
    kyy = target_windows(ayy, nx, ny, i1 - r0, j1 - j0)
    kxy = target_windows(axy, nx, ny, i1 - r0, j1 - j0)
    return _gs_windows(axx, ayy, kxx, kyy, kxy, W, tau, slipping, bound, contact, steady, tol,
                       max_iter, omega, S_out)


@njit(cache=True)
def _gs_windows(axx, ayy, kxx, kyy, kxy, W, tau, slipping, bound, contact, steady, tol, max_iter,
                omega, S_out):
    """`_gs_tangential` with the `target_windows` kxx, kyy, kxy of the box of `contact_box`
    given (cached per grid and box shape by the caller).

    σ (τ) lives on the contact's bounding box (in steady rolling with the exterior row behind
    it), stored compactly, so each S_I is one contiguous dot product (`rail_env.contact._box`)."""
    nx = tau.shape[1]
    ny = tau.shape[2]
    r0, i0, i1, j0, j1 = contact_box(contact, steady)
    if i1 == 0:
        return 0, 0.0
    bh = i1 - r0
    bw = j1 - j0
    n = bh * bw
    assert kxx.shape[0] == bw and kxx.shape[1] == (2 * bh - 1) * bw
    sx = np.zeros(n)
    sy = np.zeros(n)
    for i in range(r0, i1):
        for j in range(j0, j1):
            f = (i - r0) * bw + (j - j0)
            if steady:
                sx[f] = tau[0, i, j] - (tau[0, i + 1, j] if i + 1 < nx else 0.0)
                sy[f] = tau[1, i, j] - (tau[1, i + 1, j] if i + 1 < nx else 0.0)
            else:
                sx[f] = tau[0, i, j]
                sy[f] = tau[1, i, j]
    a0x = axx[nx - 1, ny - 1]
    a0y = ayy[nx - 1, ny - 1]
    old = np.empty((2, nx, ny))
    eps = np.inf
    it = 0
    for it in range(1, max_iter + 1):
        old[:, i0:i1, j0:j1] = tau[:, i0:i1, j0:j1]
        for j in range(j0, j1):
            jx = i0 - 1  # the first element downstream of i in slip or outside the contact
            for i in range(i0, i1):  # trailing → leading
                if i > i0 and not (contact[i - 1, j] and not slipping[i - 1, j]):
                    jx = i - 1
                if not contact[i, j]:
                    continue
                cx = a0x
                cy = a0y
                if steady:
                    if jx >= 0:
                        cx -= axx[jx - i + nx - 1, ny - 1]
                        cy -= ayy[jx - i + nx - 1, ny - 1]
                jb = j - j0
                ux, uy = dot2(kxx[jb], kyy[jb], kxy[jb], sx, sy, (bh - 1 - (i - r0)) * bw, n)
                sx_ = W[0, i, j] + ux
                sy_ = W[1, i, j] + uy
                ox = tau[0, i, j]
                oy = tau[1, i, j]
                tx, ty, sl = _local(sx_ - cx * ox, sy_ - cy * oy, cx, cy, bound[i, j])
                if not sl:
                    tx = ox + omega * (tx - ox)
                    ty = oy + omega * (ty - oy)
                slipping[i, j] = sl
                S_out[0, i, j] = sx_ + cx * (tx - ox)
                S_out[1, i, j] = sy_ + cy * (ty - oy)
                f = (i - r0) * bw + jb
                sx[f] += tx - ox
                sy[f] += ty - oy
                tau[0, i, j] = tx
                tau[1, i, j] = ty
                if steady:
                    _downstream(tau, sx, sy, slipping, bound, contact, i, j, r0, j0, bw)
        change = 0.0
        total = 0.0
        for i in range(i0, i1):
            for j in range(j0, j1):
                change += abs(tau[0, i, j] - old[0, i, j]) + abs(tau[1, i, j] - old[1, i, j])
                total += abs(tau[0, i, j]) + abs(tau[1, i, j])
        eps = change / total if total > 0.0 else 0.0
        if eps < tol:
            break
    return it, eps


#: `target_windows` of (xx, yy, xy) per (grid, box shape), most recent last: a time integration
#: meets the same few box shapes again and again. At most _WINDOWS_MAX entries (each
#: 3·bw²(2bh−1) numbers, well under 1 MB on the S1002/UIC60 patches).
_WINDOWS: OrderedDict = OrderedDict()
_WINDOWS_MAX = 32


def _windows(ic, bh, bw):
    key = (id(ic), bh, bw)
    hit = _WINDOWS.get(key)
    if hit is not None and hit[0] is ic:
        _WINDOWS.move_to_end(key)
        return hit[1]
    # (left writable: a read-only array would make numba compile a second _gs_windows)
    w = tuple(target_windows(t, ic.nx, ic.ny, bh, bw) for t in (ic.xx, ic.yy, ic.xy))
    _WINDOWS[key] = (ic, w)
    if len(_WINDOWS) > _WINDOWS_MAX:
        _WINDOWS.popitem(last=False)
    return w


def _coordinates(normal, x, y):
    """(x (nx,), y (ny,)) element-centre coordinates [m], validated, contiguous."""
    nx, ny = normal.pressure.shape
    if x is None:
        x = (np.arange(nx) - 0.5 * (nx - 1)) * normal.dx
    if y is None:
        y = (np.arange(ny) - 0.5 * (ny - 1)) * normal.dy
    return _axis("x", x, nx), _axis("y", y, ny)


def _axis(name, a, n):
    """A validated contiguous (n,) float array (fast path for one already)."""
    if isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (n,) \
            and a.flags.c_contiguous and np.isfinite(a).all():
        return a
    return np.ascontiguousarray(v.finite_array(name, a, shape=(n,)))


@njit(cache=True)
def _close(a, b):
    """np.allclose(a, b) for 1-D float arrays of one shape, without its overhead."""
    for k in range(b.size):
        if not abs(a[k] - b[k]) <= 1e-8 + 1e-5 * abs(b[k]):
            return False
    return True


def _on_grid(prev, x, y):
    """``prev`` resampled (bilinear, zero outside) onto the element centres x (nx,), y (ny,) if
    its grid differs — the patch grid of a moving contact changes from one time step to the
    next. (The solutions carry x, y as (nx, ny) fields of separable coordinates.)"""
    shape = (x.size, y.size)
    if prev.traction.shape[1:] == shape and prev.x is not None and prev.y is not None \
            and _close(prev.x[:, 0], x) and _close(prev.y[0], y):
        return prev
    X, Y = np.broadcast_to(x[:, None], shape), np.broadcast_to(y[None, :], shape)
    if prev.x is None or prev.y is None:
        raise ValueError("previous: a solution on a different grid must carry its x, y coordinates")
    from scipy.interpolate import RegularGridInterpolator

    px, py = prev.x[:, 0], prev.y[0, :]
    pts = np.stack([X.ravel(), Y.ravel()], axis=-1)

    def resample(field):
        out = np.empty((2,) + X.shape)
        for c in range(2):
            f = RegularGridInterpolator((px, py), field[c], bounds_error=False, fill_value=0.0)
            out[c] = f(pts).reshape(X.shape)
        return out

    disp = None if prev.displacement is None else resample(prev.displacement)
    return TangentialSolution(resample(prev.traction), np.zeros(X.shape, bool), np.zeros((2,) + X.shape),
                              np.zeros(X.shape), prev.force, prev.moment, prev.power, prev.iterations,
                              prev.converged, prev.residual, None, X, Y, disp)


def _shifted(u, q, dx):
    """u*(x + q) on the grid, linear along x, the edge value beyond the grid. u (2, nx, ny)."""
    nx = u.shape[1]
    s = q / dx
    pos = np.arange(nx) + s
    lo = np.clip(np.floor(pos).astype(int), 0, nx - 1)
    hi = np.clip(lo + 1, 0, nx - 1)
    f = np.clip(pos - np.floor(pos), 0.0, 1.0)[None, :, None]
    f = np.where((pos >= nx - 1)[None, :, None], 0.0, f)
    return (1.0 - f) * u[:, lo, :] + f * u[:, hi, :]


_NO_SHIFT = (0.0, 0.0)


def solve_tangential(normal, *, creepage, mu, velocity, material: Material | None = None,
                     dt=None, previous: TangentialSolution | None = None, initial=None,
                     x=None, y=None, rigid_shift=_NO_SHIFT, tol: float = 1e-5,
                     max_iter: int = 500, omega: float = 0.7) -> TangentialSolution:
    """Tangential contact problem with Coulomb friction on the grid of ``normal``.

    normal: `NormalSolution` (pressure, contact, dx, dy); creepage: (ξ, η, φ) [-, -, 1/m] —
    the rigid slip of the wheel relative to the rail divided by the rolling speed, spin φ;
    mu > 0: friction coefficient; velocity: rolling speed V ≥ 0 [m/s] (wheel rolls towards +x);
    material: `Material` (must be the one of ``normal``).
    dt: None for steady rolling; else one transient step of length dt [s] (eq. 43) from the
    state ``previous`` (None: from the unloaded state). previous / initial: warm start
    (``previous`` also supplies the deformation u* of the transient step; a previous solution on
    another grid is resampled onto this one by its coordinates); x, y: (nx,), (ny,)
    element-centre coordinates [m] (default: centred on the grid) — the spin slip and the
    moment Mz refer to their origin; rigid_shift: (2,) extra rigid shift [m] of the wheel
    relative to the rail over a transient step (the Cattaneo shift problem); tol: relative
    traction change per sweep that ends the iteration (1e-5 leaves ~1e-6 in the creep forces
    on the S1002/UIC60 patches); max_iter: sweeps; omega: relaxation of the adhesion updates
    (0 < ω < 2; the default 0.7 needs ~20 % fewer sweeps than 1 on the S1002/UIC60 patches,
    over-relaxation slows the iteration down — CONTACT uses 0.9). A transient step is first order in the rolling distance V·dt; keep V·dt ≲ dx
    (Kalker's CONTACT uses V·dt = dx for steady rolling).

    Returns a `TangentialSolution`. Non-convergence sets ``converged=False`` and warns.
    """
    material = Material() if material is None else material
    xi, eta, phi = (v.finite_scalar(n, c) for n, c in zip(("xi", "eta", "phi"), _triple(creepage)))
    mu = v.positive("mu", mu)
    omega = v.in_range("omega", omega, 0.0, 2.0, low_open=True, high_open=True)
    V = v.non_negative("velocity", velocity)
    p = normal.pressure
    nx, ny = p.shape
    dx, dy = normal.dx, normal.dy
    x1, y1 = _coordinates(normal, x, y)
    steady = dt is None
    if not steady:
        dt = v.positive("dt", dt)
        shift = v.finite_array("rigid_shift", rigid_shift, shape=(2,))
    elif rigid_shift is not _NO_SHIFT and np.any(np.asarray(rigid_shift) != 0.0):
        raise ValueError("rigid_shift: only for a transient step (give dt)")
    if previous is not None:
        previous = _on_grid(previous, x1, y1)
    contact = normal.contact
    if initial is not None:
        tau = v.finite_array("initial", initial, shape=(2, nx, ny)).copy()
    elif previous is not None:
        tau = previous.traction.copy()
    else:
        tau = np.zeros((2, nx, ny))
    slipping = np.zeros((nx, ny), dtype=bool)
    prev_slip = previous.slip if previous is not None and initial is None else slipping
    bound = np.empty((nx, ny))
    # bound = μp; the warm start projected onto it, zero outside the contact
    n_contact = _prepare(tau, p, contact, mu, prev_slip, slipping, bound)

    ic = _influence(nx, ny, dx, dy, material)
    q = dx if steady else V * dt  # steady rolling: one element of rolling distance per step
    W = np.empty((2, nx, ny))
    _rigid_slip(W, xi, eta, phi, x1, y1, q)  # q · rigid slip / V (Kalker)
    if not steady:
        if previous is None:
            u_star = np.zeros((2, nx, ny))
        elif previous.displacement is not None:
            u_star = previous.displacement
        else:  # a steady-rolling solution carries no displacement field: compute it
            u_star = ic.tangential_displacement(previous.traction)
        W += shift[:, None, None] - _shifted(u_star, q, dx)
    X = np.empty((nx, ny))
    Y = np.empty((nx, ny))
    X[:] = x1[:, None]
    Y[:] = y1[None, :]
    if n_contact == 0:
        z = np.zeros((2, nx, ny))
        return TangentialSolution(z, np.zeros((nx, ny), bool), z.copy(), np.zeros((nx, ny)),
                                  np.zeros(2), 0.0, 0.0, 0, True, 0.0, contact, X, Y, z.copy())
    r0, i0, i1, j0, j1 = contact_box(contact, steady)
    if steady and (i0 == 0 or i1 == nx):
        raise ValueError("normal: the contact reaches the leading or trailing row of the grid; "
                         "steady rolling needs one exterior row on both sides (enlarge the grid)")
    S = np.zeros((2, nx, ny))
    kxx, kyy, kxy = _windows(ic, i1 - r0, j1 - j0)
    it, eps = _gs_windows(ic.xx, ic.yy, kxx, kyy, kxy, W, tau, slipping, bound, contact, steady,
                          tol, max_iter, omega, S)
    converged = bool(eps < tol)
    if not converged:
        warnings.warn(f"solve_tangential: not converged after {it} sweeps (relative change "
                      f"{eps:.2e} > tol {tol:.1e})", RuntimeWarning, stacklevel=2)
    # the displacement field is what the next transient step needs; steady rolling skips it
    u = None if steady else ic.tangential_displacement(tau)
    rate = V / q if steady else 1.0 / dt  # S is the slip over one step of rolling distance q
    sv = np.empty((2, nx, ny))
    pd = np.empty((nx, ny))
    F = np.empty(2)
    Mz, P = _outputs(tau, S, slipping, bound, contact, x1, y1, dx * dy, rate, sv, pd, F)
    return TangentialSolution(
        traction=tau, slip=slipping, slip_velocity=sv, power_density=pd, force=F, moment=Mz,
        power=P, iterations=int(it), converged=converged, residual=float(eps),
        contact=contact.copy(), x=X, y=Y,
        displacement=u,
    )


@njit(cache=True)
def _prepare(tau, p, contact, mu, prev_slip, slipping, bound):
    """bound = μp; τ zero outside the contact and projected onto |τ| ≤ bound; slipping = the
    previous slip area inside the contact. Returns the number of contact elements."""
    nx, ny = p.shape
    n = 0
    for i in range(nx):
        for j in range(ny):
            g = mu * p[i, j]
            bound[i, j] = g
            if not contact[i, j]:
                tau[0, i, j] = 0.0
                tau[1, i, j] = 0.0
                slipping[i, j] = False
                continue
            n += 1
            slipping[i, j] = prev_slip[i, j]
            m = math.sqrt(tau[0, i, j] ** 2 + tau[1, i, j] ** 2)
            if m > g:
                c = g / m if m > 0.0 else 0.0
                tau[0, i, j] *= c
                tau[1, i, j] *= c
    return n


@njit(cache=True)
def _rigid_slip(W, xi, eta, phi, x, y, q):
    """W = q (ξ − φ y, η + φ x) on the grid (the rigid slip per rolling distance q)."""
    for i in range(x.size):
        for j in range(y.size):
            W[0, i, j] = q * (xi - phi * y[j])
            W[1, i, j] = q * (eta + phi * x[i])


@njit(cache=True)
def _outputs(tau, S, slipping, bound, contact, x, y, dA, rate, sv, pd, F):
    """slip area (in place: slipping ∧ contact ∧ bound > 0), slip velocity sv = S·rate there,
    power density −τ·sv ≥ 0 there, force F = Σ τ dA; returns (Mz, P). sv, pd may be None (the
    batch solver, which keeps no fields: numba prunes those stores at compile time)."""
    nx, ny = bound.shape
    fx = 0.0
    fy = 0.0
    mz = 0.0
    pw = 0.0
    for i in range(nx):
        for j in range(ny):
            t0 = tau[0, i, j]
            t1 = tau[1, i, j]
            fx += t0
            fy += t1
            mz += x[i] * t1 - y[j] * t0
            sl = slipping[i, j] and contact[i, j] and bound[i, j] > 0.0
            slipping[i, j] = sl
            if sl:
                s0 = S[0, i, j] * rate
                s1 = S[1, i, j] * rate
                d = max(-(t0 * s0 + t1 * s1), 0.0)
            else:
                s0 = 0.0
                s1 = 0.0
                d = 0.0
            if sv is not None:
                sv[0, i, j] = s0
                sv[1, i, j] = s1
                pd[i, j] = d
            pw += d
    F[0] = fx * dA
    F[1] = fy * dA
    return mz * dA, pw * dA


def _triple(creepage):
    c = tuple(creepage)
    if len(c) != 3:
        raise ValueError(f"creepage: expected (xi, eta, phi), got {creepage!r}")
    return c
