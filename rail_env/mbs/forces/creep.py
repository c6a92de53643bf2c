"""Fast creep-force laws for the wheel–rail element (contact="fast").

Both take Kalker's creepages (ξ, η, φ) of the wheel relative to the rail in the contact frame
(x rolling direction, y in the contact plane, z the normal into the wheel; docs/architecture.md §2) and return
the forces the rail exerts on the wheel (Fx, Fy) [N], the spin moment Mz [N m] and the
frictional power [W].

- ``polach`` — Polach's closed form (Polach 1999, VSD Suppl. 33, 728–739; 2000) with spin:
  saturation F = 2Qμ/π (ε/(1+ε²) + atan ε), ε = π G a b c_jj s/(4 Q μ) (so that the small-creep
  limit is exactly Kalker's linear theory G c² C_jj s), the spin contribution F_yS with
  K_M(ε_M) and the shape factor 1 + 6.3(1 − e^(−a/b)). Polach's signs are for forces along the
  creepage; here they are turned into Kalker's (force opposes creepage: Fx = −G c² C11 ξ).
  Mz is Kalker's linear moment scaled by the saturation ratio F/F_linear (Polach gives none).
  Frictional power −V(Fx ξ + Fy η + Mz φ).
- ``fastsim`` — Kalker's FASTSIM (rail_env.contact.fastsim) on an nx × ny grid.
- ``hybrid`` (the default of `build_model`) — Polach on the tread, FASTSIM on the flange root
  and flange (contact angle above ``HYBRID_ANGLES[1]``), blended linearly in the angle between
  the two ``HYBRID_ANGLES`` so that the force stays continuous. Polach's spin treatment fails
  where the spin dominates (flange root: φ ≈ 1.3 /m, |φ| √(ab) ≈ 5 × the translational
  creepage): measured on the hunting cycle against the detailed solver, Polach gets the flange
  root's lateral creep force with the wrong sign and 0.3 × its frictional power, FASTSIM
  0.8 ×; on the tread Polach is the closer of the two in power (0.97 × against 1.3 ×) and
  costs a fifth. Flange contact is rare, so the hybrid costs about Polach's time.
"""

from __future__ import annotations

import math

from numba import njit

from rail_env.contact.fastsim import FASTMATH, fastsim_grid_kernel

#: codes of the creep laws in the kernels (Arrays.wr_creep)
POLACH, FASTSIM, HYBRID = 0, 1, 2
CREEP_LAWS = {"polach": POLACH, "fastsim": FASTSIM, "hybrid": HYBRID}
#: contact angles [rad] between which the hybrid law blends Polach (below) into FASTSIM (above)
HYBRID_ANGLES = (0.15, 0.25)
_SIN_LO = math.sin(HYBRID_ANGLES[0])
_SIN_HI = math.sin(HYBRID_ANGLES[1])
_INV_PI = 1.0 / math.pi
_THIRD = 1.0 / 3.0
_SIXTH = 1.0 / 6.0


@njit(cache=True, fastmath=FASTMATH)
def polach(a, b, xi, eta, phi, N, mu, G, C11, C22, C23, C33, k=0.0):
    """Polach creep forces with spin; returns (Fx, Fy, Mz) in Kalker's sign convention. k: the
    spin shape factor 1 + 6.3(1 − e^(−a/b)) if precomputed (0: computed here)."""
    muN = mu * N
    if muN <= 0.0 or a <= 0.0:
        return 0.0, 0.0, 0.0
    c = math.sqrt(a * b)
    # lateral creepage including spin, when the spin adds to it (Polach 1999, eq. 12)
    eta_c = eta + phi * a
    if abs(eta_c) <= abs(eta):
        eta_c = eta
    s = math.sqrt(xi * xi + eta_c * eta_c)
    Fx = 0.0
    Fy = 0.0
    ratio = 1.0
    # (reciprocals taken once: this runs for every tread patch at every right-hand side)
    inv_s = 1.0 / s if s > 0.0 else 0.0
    inv_muN = 1.0 / muN
    if s > 0.0:
        cx = xi * inv_s
        cy = eta * inv_s
        cjj = math.sqrt((C11 * cx) ** 2 + (C22 * cy) ** 2)
        lin = G * a * b * cjj * s
        eps = 0.25 * math.pi * lin * inv_muN
        F = 2.0 * muN * _INV_PI * (eps / (1.0 + eps * eps) + math.atan(eps))
        ratio = F / lin if lin > 0.0 else 1.0
        Fx = -F * cx
        Fy = -F * cy
    if phi != 0.0 and s > 0.0:
        if k <= 0.0:
            k = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
        eps_m = 8.0 / 3.0 * G * b * c * C23 * s * inv_muN / k
        e2 = eps_m * eps_m
        d = (e2 - 1.0) / (e2 + 1.0)
        one_d2 = max(1.0 - d * d, 0.0)
        K_M = abs(eps_m) * (d * d * d * _THIRD - 0.5 * d * d + _SIXTH) - math.sqrt(one_d2 * one_d2 * one_d2) * _THIRD
        # K_M < 0; small-creep limit gives −G c³ C23 φ (Kalker)
        Fy += 9.0 / 16.0 * a * muN * K_M * k * phi * inv_s
    Mz = (G * c ** 3 * C23 * eta - G * c ** 4 * C33 * phi) * min(ratio, 1.0)
    return Fx, Fy, Mz


@njit(cache=True, fastmath=FASTMATH)
def creep_forces(law, a, b, xi, eta, phi, N, mu, G, C11, C22, C23, C33, V, grid, k=0.0, sin_gamma=0.0):
    """Dispatch on ``law`` (CREEP_LAWS); returns (Fx, Fy, Mz, power). sin_gamma: sine of the
    contact angle (the hybrid law's switch). The hybrid's FASTSIM power is that of steady
    rolling from the energy balance −V (Fx ξ + Fy η + Mz φ), as Polach's (FASTSIM's own grid
    sum over-estimates it: 1.4 × the detailed solver's on the flange against 0.94 ×). grid:
    FASTSIM's grid constants (`rail_env.contact.fastsim.grid_constants`)."""
    w = 0.0  # weight of FASTSIM
    if law == FASTSIM:
        w = 1.0
    elif law == HYBRID:
        sg = abs(sin_gamma)
        if sg >= _SIN_HI:
            w = 1.0
        elif sg > _SIN_LO:
            w = (sg - _SIN_LO) / (_SIN_HI - _SIN_LO)
    fx1, fy1, mz1, p1 = 0.0, 0.0, 0.0, 0.0
    if w > 0.0:
        fx1, fy1, mz1, p1 = fastsim_grid_kernel(a, b, xi, eta, phi, N, mu, G, C11, C22, C23, grid, V)
        if law == HYBRID:
            p1 = max(-V * (fx1 * xi + fy1 * eta + mz1 * phi), 0.0)
        if w >= 1.0:
            return fx1, fy1, mz1, p1
    fx0, fy0, mz0 = polach(a, b, xi, eta, phi, N, mu, G, C11, C22, C23, C33, k)
    p0 = max(-V * (fx0 * xi + fy0 * eta + mz0 * phi), 0.0)
    if w > 0.0:
        return (fx0 + w * (fx1 - fx0), fy0 + w * (fy1 - fy0), mz0 + w * (mz1 - mz0), p0 + w * (p1 - p0))
    return fx0, fy0, mz0, p0
