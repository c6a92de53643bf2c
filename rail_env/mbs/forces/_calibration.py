"""Calibration of the fast contact table against the detailed normal solver (contact="fast").

On the S1002/UIC60 1:40 pair most running contacts are non-Hertzian: the relative lateral
curvature at the gap minimum is small and changes quickly across the patch, so a Hertz ellipse
from the curvatures AT the minimum is far too narrow (measured on the hunting cycle: b = 3 mm
where the grid solver finds a 25 mm wide area, normal force 0.57 × the detailed one at the same
approach, longitudinal creep force 0.25 ×). Following the equivalent-ellipse idea (Piotrowski &
Kik 2008, VSD 46; Ayasse & Chollet 2005), each table point is pressed in by the
approach the fast element gives at a reference load, the detailed normal problem is solved there
(rail_env.contact.gap + solve_normal), and the fast point takes

- the normal stiffness factor c = N_detailed / N_fast at that pose (K_v ← c K_v), and from a
  second pose at a flange-impact load the excess exponent e of N_v = K_v δ_v^1.5 (δ_v/δ₁)^e
  (δ₁ the vertical overlap of the first pose),
- the semi-axes of the ellipse with the detailed contact's length and area (a = half length
  along x, b = area / (π a)), scaled as N^(1/3),
- the patch's rolling radius (origin of the detailed patch: ``radius offset``) and contact-plane
  angle for the creepages (ξ and φ).

Only the deepest branch of a row is calibrated there (others touch at other poses); along each
branch the corrections are interpolated in u and held beyond the calibrated range. The force
directions stay the table's geometric ones, so the normal contact stays conservative to the
accuracy of the table (the factor varies slowly with u, as K_v did).
"""

from __future__ import annotations

import math

import numpy as np

from rail_env.contact.element import DEFAULT_GRID

#: reference normal loads of the calibration [N]: the static wheel load of the coach, and a
#: flange-impact load (the detailed stiffness grows faster than Hertz' δ^1.5 on conformal patches)
REFERENCE_LOAD = 60e3
HIGH_LOAD = 250e3
#: the flange-root band [m] where the contact point slides quickly onto the flange: calibrated on
#: a finer u grid (``fine_step``)
ROOT_BAND = (0.006, 0.0072)
#: grid element of the calibration solves [m] (the detailed element's default, paper §3: 0.75 mm;
#: refined if needed)
GRID = DEFAULT_GRID


def _solve(track, pose, side, material):
    from rail_env.contact.gap import contact_patches
    from rail_env.contact.normal import solve_normal

    for g in (GRID, GRID / 2, GRID / 4):
        try:
            pats = contact_patches(track, pose, side, dx=g)
            break
        except ValueError as exc:
            if "finer grid" not in str(exc):
                return []
    else:
        return []
    out = []
    import warnings
    for pg in pats:
        if pg.approach <= 0.0:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ns = solve_normal(pg.gap, pg.dx, pg.dy, material, approach=pg.approach)
        if ns.force > 0.0 and ns.contact.any():
            out.append((pg, ns))
    return out


def _fast_load(data, kv, ca, i, k, dv, valid, merge):
    """Hertz normal force of the wheel over all touching branches when branch k overlaps by dv (as
    the element: each separate point its own patch, points closer than ``merge`` one patch)."""
    from rail_env.contact.table import F_GAP, F_LEVER

    nb = data.shape[1]
    return sum(kv[i, j] * max(dv + data[i, k, F_GAP] - data[i, j, F_GAP], 0.0) ** 1.5 / ca[i, j]
               for j in range(nb) if valid[j]
               and (j == k or abs(data[i, j, F_LEVER] - data[i, k, F_LEVER]) >= merge))


def calibrate(track, data, u0, du, material, kv, ca, merge=0.012, step=2e-4, fine_step=4e-5,
              u_range=(-0.012, 0.0105)):
    """Corrections (n_u, n_branch, 7): [c_N, a/N^(1/3) [m/N^(1/3)], b/N^(1/3), radius offset [m],
    local contact-plane angle [rad], excess exponent e [-], δ₁ [m]] for the fast table ``data`` (BranchTable fields), with NaN
    where not calibrated. kv, ca: (n_u, n_branch) K_v and cos γ of the table; merge: the element's
    merge distance [m] (branches closer than that on the wheel count as one patch)."""
    from rail_env.contact.geometry import WheelsetPose
    from rail_env.contact.table import F_GAP, F_ID, F_LEVER, F_RADIUS, F_VALID, F_Y_WHEEL

    n_u, nb = data.shape[:2]
    corr = np.full((n_u, nb, 7), np.nan)
    uc = np.concatenate([np.arange(u_range[0], u_range[1] + 0.5 * step, step),
                         np.arange(ROOT_BAND[0], ROOT_BAND[1], fine_step)])
    rows = np.unique(np.clip(np.round((uc - u0) / du).astype(int), 0, n_u - 1))
    for i in rows:
        valid = data[i, :, F_VALID] > 0.5
        if not valid.any():
            continue
        gaps = np.where(valid, data[i, :, F_GAP], np.inf)
        k = int(np.argmin(gaps))
        # vertical overlap giving the reference normal load: N = K_v δ_v^1.5 / cos γ
        dv = (REFERENCE_LOAD * ca[i, k] / kv[i, k]) ** (2.0 / 3.0)
        u = u0 + i * du
        pose = WheelsetPose(y=u, z=-(data[i, k, F_GAP] + dv), roll=0.0)
        sols = _solve(track, pose, 0, material)
        if not sols:
            continue
        n_fast = _fast_load(data, kv, ca, i, k, dv, valid, merge)
        pg, ns = min(sols, key=lambda s: abs(s[0].wheel_position - data[i, k, F_Y_WHEEL]))
        if abs(pg.wheel_position - data[i, k, F_Y_WHEEL]) > 5e-3:
            continue
        n_det = sum(ns_.force for _, ns_ in sols)
        xs = pg.x[np.any(ns.contact, axis=1)]
        a = 0.5 * (xs.max() - xs.min() + pg.dx)
        area = ns.contact.sum() * pg.dx * pg.dy
        b = area / (math.pi * a)
        n13 = ns.force ** (1.0 / 3.0)
        c1 = n_det / n_fast
        # the second pose: a flange-impact load
        dv2 = (HIGH_LOAD * ca[i, k] / kv[i, k]) ** (2.0 / 3.0)
        sols2 = _solve(track, WheelsetPose(y=u, z=-(data[i, k, F_GAP] + dv2), roll=0.0), 0, material)
        e = 0.0
        if sols2:
            c2 = sum(ns_.force for _, ns_ in sols2) / _fast_load(data, kv, ca, i, k, dv2, valid, merge)
            e = min(max(math.log(c2 / c1) / math.log(dv2 / dv), -0.5), 1.5)
        corr[i, k] = (c1, a / n13, b / n13, pg.rolling_radius - data[i, k, F_RADIUS], pg.plane_angle, e, dv)
    # along each branch (slot and identity): interpolate in u, hold beyond
    ug = u0 + du * np.arange(n_u)
    for k in range(nb):
        ids = data[:, k, F_ID]
        ok = data[:, k, F_VALID] > 0.5
        for bid in np.unique(ids[ok]):
            seg = ok & (ids == bid)
            have = seg & np.isfinite(corr[:, k, 0])
            if not have.any():
                continue
            for f in range(7):
                corr[seg, k, f] = np.interp(ug[seg], ug[have], corr[have, k, f])
    return corr
