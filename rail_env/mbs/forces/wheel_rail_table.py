"""The fast contact table: the geometry engineer's `BranchTable` (rail_env.contact.table) with the
Hertz and Kalker constants of every branch point appended, so that the right-hand side only
interpolates (no elliptic integrals, no Kalker table look-ups inside the integration).

Appended fields (after the BranchTable's N_FIELDS), for each (u, branch):

- ``X_KV``  vertical Hertz coefficient [N/m^1.5]: N_v = K_v δ_v^(3/2) for a vertical overlap δ_v;
  the normal approach is δ_v cos γ and N = N_v / cos γ, so K_v = cos^(5/2) γ / δ₁^(3/2) with δ₁
  the Hertz approach at 1 N (rail_env.contact.hertz_kernel, A = ½ F_CURV_X,
  B = ½ (F_CURV_WHEEL + F_CURV_RAIL)).
- ``X_A1``, ``X_B1`` semi-axes at 1 N [m/N^(1/3)], ``X_P1`` peak pressure at 1 N [Pa/N^(1/3)].
- ``X_C11 … X_C33`` Kalker's coefficients at the patch's a/b (rail_env.contact.kalker).
- ``X_COS``, ``X_SIN`` cos γ, sin γ; ``X_N13`` (K_v / cos γ)^(1/3), so N^(1/3) = X_N13 δ_v^(1/2);
  ``X_KSPIN`` Polach's spin shape factor 1 + 6.3 (1 − e^(−a/b)) (a/b is constant along a row).
- ``X_DR`` rolling-radius offset of the patch centre from the point [m], ``X_SIN_C``, ``X_COS_C``
  sine and cosine of the patch's contact-plane angle (side-local) — used for the creepages ξ, φ.
- ``X_EXP`` e, ``X_D1`` δ₁ [m]: the normal law is N_v = K_v δ_v^1.5 (δ_v/δ₁)^e (Hertz: e = 0,
  δ₁ = 1 m), potential K_v δ_v^2.5 (δ_v/δ₁)^e / (2.5 + e).

With ``calibrated=True`` (the default for the S1002/UIC60 table) the Hertz values are replaced by
the equivalent ellipse of the detailed normal solution (`_calibration`): the normal stiffness
factor, the semi-axes, the Kalker coefficients at the equivalent a/b, the patch's rolling radius
and plane angle. Hertz alone (``calibrated=False``) gives 0.55–0.6 × the detailed normal force
near the flange root and on the flange.

Near-conformal points (B ≤ 0.05 A, e.g. the flange root) are clamped to B = 0.05 A — the
Hertz ellipse is then long and narrow, as it should be; the detailed model handles them properly.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from rail_env.contact.hertz import hertz_kernel
from rail_env.contact.kalker import kalker_kernel, kalker_table
from rail_env.contact.material import Material
from rail_env.contact.table import (F_ANGLE, F_CURV_RAIL, F_CURV_WHEEL, F_CURV_X, F_VALID, N_FIELDS,
                                    BranchTable, branch_table)

(X_KV, X_A1, X_B1, X_P1, X_C11, X_C22, X_C23, X_C33, X_COS, X_SIN, X_N13, X_KSPIN, X_DR, X_SIN_C,
 X_COS_C, X_EXP, X_D1) = range(N_FIELDS, N_FIELDS + 17)
N_FAST_FIELDS = N_FIELDS + 17
#: smallest ratio of the two Hertz curvatures kept (see module docstring)
MIN_CURVATURE_RATIO = 0.05


#: the package code the default table and its calibration are computed by (their cache key)
TABLE_SOURCES = ("contact", "profiles", "constants.py", "mbs/forces/wheel_rail_table.py",
                 "mbs/forces/_calibration.py")


def _track_parts(track) -> dict:
    """What a Track's tables depend on, for the cache key."""
    return {"wheel_y": track.wheel.y, "wheel_z": track.wheel.z, "rail_y": track.rail.y, "rail_z": track.rail.z,
            "gauge": track.gauge, "inclination": track.inclination, "fbd": track.flange_back_distance,
            "r0": track.nominal_radius, "gauge_depth": track.gauge_depth, "spacing": track.sample_spacing}


@functools.lru_cache(maxsize=4)
def _default_branch_table() -> BranchTable:
    # constant (zero) roll: every branch exists along the whole u range (see forces.wheel_rail);
    # S1002/UIC60 takes seconds to tabulate, so it is kept in the on-disk cache (rail_env._cache)
    from rail_env import _cache
    from rail_env.contact.geometry import Track

    track = Track()

    def build():
        t = branch_table(track=track, roll=0.0)
        return {"data": t.data, "u0": t.u0, "du": t.du}

    a = _cache.load_or_build("branch_table", {**_track_parts(track), "roll": 0.0}, build, sources=TABLE_SOURCES)
    return BranchTable(track=track, data=a["data"], u0=float(a["u0"]), du=float(a["du"]), roll_mode="constant")


def fast_table(geometry: BranchTable | None, material: Material, wheel_radius: float, calibrated: bool = True,
               merge: float = 0.012):
    """(table (n_u, n_branch, N_FAST_FIELDS), u0, du, geometry) for a BranchTable (default:
    S1002 on UIC60 1:40, built once per process); ``calibrated``: equivalent ellipses from the
    detailed normal solver (module docstring; ~1 s), merge: the element's merge distance [m]."""
    geo = _default_branch_table() if geometry is None else geometry
    if not isinstance(geo, BranchTable):
        raise ValueError(f"geometry: expected a rail_env.contact.BranchTable or 'synthetic', got {type(geo).__name__}")
    if calibrated:
        return _calibrated(geo, material, float(merge)).copy(), geo.u0, geo.du, geo
    return _extend(geo, material.E_star, material.nu), geo.u0, geo.du, geo


@functools.lru_cache(maxsize=4)
def _calibrated(geo: BranchTable, material: Material, merge: float) -> np.ndarray:
    """The calibrated fast table (on-disk cache: the calibration solves take a second or more)."""
    from rail_env import _cache

    parts = {**_track_parts(geo.track), "data": geo.data, "u0": geo.u0, "du": geo.du, "E": material.E,
             "nu": material.nu, "merge": merge}
    return _cache.load_or_build("fast_table", parts, lambda: {"table": _calibrate(geo, material, merge)},
                                sources=TABLE_SOURCES)["table"]


def _calibrate(geo: BranchTable, material: Material, merge: float) -> np.ndarray:
    from rail_env.mbs.forces._calibration import calibrate

    out = _extend(geo, material.E_star, material.nu)
    corr = calibrate(geo.track, geo.data, geo.u0, geo.du, material, out[..., X_KV], out[..., X_COS], merge=merge)
    kt = kalker_table(material.nu)
    for i, k in zip(*np.nonzero(np.isfinite(corr[..., 0]) & (geo.data[..., F_VALID] > 0.5))):
        c, a1, b1, dr, ang, e, d1 = corr[i, k]
        out[i, k, X_KV] *= c
        out[i, k, X_N13] = (out[i, k, X_KV] / out[i, k, X_COS]) ** (1.0 / 3.0)
        out[i, k, X_A1], out[i, k, X_B1], out[i, k, X_P1] = a1, b1, 1.5 / (math.pi * a1 * b1)
        out[i, k, X_C11], out[i, k, X_C22], out[i, k, X_C23], out[i, k, X_C33] = kalker_kernel(a1 / b1, kt)
        out[i, k, X_KSPIN] = 1.0 + 6.3 * (1.0 - math.exp(-a1 / b1))
        out[i, k, X_DR], out[i, k, X_SIN_C], out[i, k, X_COS_C] = dr, math.sin(ang), math.cos(ang)
        out[i, k, X_EXP], out[i, k, X_D1] = e, d1
    return out


def _extend(geo: BranchTable, e_star: float, nu: float) -> np.ndarray:
    d = geo.data
    out = np.zeros(d.shape[:2] + (N_FAST_FIELDS,))
    out[..., :N_FIELDS] = d
    kt = kalker_table(nu)
    for i in range(d.shape[0]):
        for k in range(d.shape[1]):
            if d[i, k, F_VALID] < 0.5:
                continue
            A = 0.5 * d[i, k, F_CURV_X]
            B = 0.5 * (d[i, k, F_CURV_WHEEL] + d[i, k, F_CURV_RAIL])
            A = max(A, MIN_CURVATURE_RATIO * B)
            B = max(B, MIN_CURVATURE_RATIO * A)
            a1, b1, p1, delta1 = hertz_kernel(A, B, 1.0, e_star)
            ca = math.cos(d[i, k, F_ANGLE])
            out[i, k, X_KV] = ca ** 2.5 / delta1 ** 1.5
            out[i, k, X_A1], out[i, k, X_B1], out[i, k, X_P1] = a1, b1, p1
            out[i, k, X_C11], out[i, k, X_C22], out[i, k, X_C23], out[i, k, X_C33] = kalker_kernel(a1 / b1, kt)
            out[i, k, X_COS], out[i, k, X_SIN] = ca, math.sin(d[i, k, F_ANGLE])
            out[i, k, X_N13] = (out[i, k, X_KV] / ca) ** (1.0 / 3.0)
            out[i, k, X_KSPIN] = 1.0 + 6.3 * (1.0 - math.exp(-a1 / b1))
            out[i, k, X_SIN_C], out[i, k, X_COS_C] = out[i, k, X_SIN], out[i, k, X_COS]
            out[i, k, X_D1] = 1.0
    return out
