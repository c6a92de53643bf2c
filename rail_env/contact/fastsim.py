"""FASTSIM: Kalker's simplified theory of rolling contact (Kalker 1982).

The half-space is replaced by a bed of independent springs: u = L τ with flexibilities
(../shared/reference/contact.md)

    L1 = 8a/(3G C11),   L2 = 8a/(3G C22),   L3 = π a sqrt(a/b) / (4G C23),

chosen so that the linear (no-slip) limit reproduces Kalker's creep coefficients exactly.
Steady rolling, slip s = w − ∂u/∂x, is integrated strip by strip from the leading edge x = a(y)
(the wheel rolls towards +x, material enters at the leading edge). In adhesion
∂τ/∂x = w/L, with the rigid slip of the wheel relative to the rail

    w_x = ξ − φ y,   w_y = η + φ x        (Kalker's sign convention)

so that the traction on the wheel τ = −(a(y) − x) w / L opposes the creepage and
Fx = −G c² C11 ξ. Where |τ| exceeds the traction bound μ p_n the traction is scaled back onto
the bound and the element slips (the bound is normalised so that its discrete integral is the
normal force, so that full sliding gives exactly μF); the local slip is s = (L/h)(τ − τ_trial) for a step h, opposite to τ.

Traction bound: ``elliptic`` (default) uses the Hertz pressure p0 sqrt(1 − x²/a² − y²/b²),
``parabolic`` Kalker's original 2F/(πab)(1 − x²/a² − y²/b²), which lets about 33 % more
traction through near the edges. The single flexibility that converts traction excess into slip
is the creepage-weighted L = (L1|ξ| + L2|η| + L3 c|φ|)/sqrt(ξ² + η² + c²φ²) (Kalker 1982),
c = sqrt(ab).

``fastsim_kernel`` is the numba-callable scalar kernel used inside the time integration (forces,
moment, frictional power, no arrays allocated); ``fastsim`` returns the full fields as a
`TangentialSolution` on FASTSIM's own elliptic grid (strip j at y_j = −b + (j + ½)2b/ny,
node i at the element centre x_ij = a(y_j)(1 − (2i + 1)/nx), i = 0 … nx−1).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rail_env import _validation as v
from rail_env.contact.kalker import kalker_kernel, kalker_table
from rail_env.contact.material import Material

#: LLVM fast-math flags of the creep-law kernels (FASTSIM here, Polach in rail_env.mbs.forces.creep):
#: approximate functions and no signed zeros only. Not the no-NaN/no-Inf assumptions — a NaN stays
#: a NaN, so a bad state is still caught by the integrator's divergence check. Not the flags that
#: let LLVM choose the arithmetic by context (reassociation, reciprocals, contraction into FMAs):
#: with them the same source compiled to different rounding depending on what else the process
#: had compiled — the kernel compiled fresh against the one loaded from numba's cache ("reassoc" +
#: "arcp": 1e-14, tests/contact/test_fastsim.py), and the batch integrator compiled after the
#: contact benchmarks against the one compiled first ("arcp" + "contract": 1.5e-12 after 0.3 s of
#: hunting). The hunting limit cycle amplifies such differences into different trajectories, so the
#: same seed would not give the same rollout across installations. Cost of dropping them: ~1 %.
FASTMATH = {"nsz", "afn"}
_BOUNDS = {"elliptic": 0, "parabolic": 1}


@njit(cache=True, inline="always", fastmath=FASTMATH)
def _fastsim_cell(px, py, h, wx, wy, bound, Lh):
    """One step h along a strip from the traction (px, py) [Pa] of the previous node: the
    adhesion trial p − h w/L, scaled back onto the bound μ p_n where it exceeds it. Returns the
    traction and the slip (L/h)(p − p_trial) [-] (zero in adhesion)."""
    qx = px - h * wx
    qy = py - h * wy
    m2 = qx * qx + qy * qy
    if m2 > bound * bound:  # compare squares: the square root only where the element slips
        lam = bound / math.sqrt(m2)
        px = lam * qx
        py = lam * qy
        return px, py, Lh * (px - qx), Lh * (py - qy)
    return qx, qy, 0.0, 0.0


#: layout of a FASTSIM grid (`grid_constants`): header, then per step i, then per strip pair j
G_NX, G_NY, G_NORM, G_HEAD = 0, 1, 2, 3


@njit(cache=True)
def grid_constants(nx, ny, parabolic=False):
    """FASTSIM's grid constants for nx steps × ny strips: a float64 array of
    3 + 2 nx + 3 ⌈ny/2⌉ with the header (nx, ny, Σ bound weights), then per step i the node's
    t_i = x/a(y) = 1 − (2i + 1)/nx and the bound's factor in x, sqrt(1 − t_i²) (elliptic) or
    1 − t_i² (parabolic), then per strip pair j: y_j/b, sqrt(r_j) = a(y_j)/a with
    r_j = 1 − y_j²/b², and the bound's factor in y, sqrt(r_j) or r_j.

    They depend on the grid only, so the time integration builds them once per model
    (`rail_env.mbs`) instead of taking ~20 square roots and divisions per call."""
    npair = (ny + 1) // 2
    g = np.empty(G_HEAD + 2 * nx + 3 * npair)
    g[G_NX] = nx
    g[G_NY] = ny
    sx_sum = 0.0
    for i in range(nx):
        t = 1.0 - (2.0 * i + 1.0) / nx
        g[G_HEAD + i] = t
        g[G_HEAD + nx + i] = (1.0 - t * t) if parabolic else math.sqrt(1.0 - t * t)
        sx_sum += g[G_HEAD + nx + i]
    sy_sum = 0.0
    for j in range(ny):
        yb = -1.0 + (j + 0.5) * 2.0 / ny
        r = 1.0 - yb * yb
        # Δx_j ∝ a(y_j) = a sqrt(r): the strip's weight in the discrete integral
        sy_sum += r * math.sqrt(r) if parabolic else r
        if j < npair:
            o = G_HEAD + 2 * nx + 3 * j
            g[o] = yb
            g[o + 1] = math.sqrt(r)
            g[o + 2] = r if parabolic else math.sqrt(r)
    # discrete integral of the unit bound over the unit-semi-axis patch: (2/nx) Σ_x · (2/ny) Σ_y
    g[G_NORM] = (2.0 / nx) * sx_sum * (2.0 / ny) * sy_sum
    return g


@njit(cache=True, fastmath=FASTMATH)
def _fastsim_core(a, b, xi, eta, phi, force, mu, G, C11, C22, C23, V, grid, tx, ty, sx, sy, xs, ys):
    """FASTSIM on the grid ``grid`` (`grid_constants`). Returns (Fx, Fy, Mz, power); unless the
    output arrays are None the nodal traction [Pa], slip [-] and coordinates [m] are written
    into them (nx, ny) (None: numba prunes the stores at compile time, nothing is allocated)."""
    if force <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    nx = int(grid[G_NX])
    ny = int(grid[G_NY])
    npair = (ny + 1) // 2
    L1 = 8.0 * a / (3.0 * G * C11)
    L2 = 8.0 * a / (3.0 * G * C22)
    L3 = math.pi * a * math.sqrt(a / b) / (4.0 * G * C23)
    c = math.sqrt(a * b)
    wn = math.sqrt(xi * xi + eta * eta + c * c * phi * phi)
    L = (L1 * abs(xi) + L2 * abs(eta) + L3 * c * abs(phi)) / wn if wn > 0.0 else L1
    # Peak of the pressure bound, scaled so that the discrete pressure sums exactly to the
    # normal force (then full sliding saturates at μF exactly): with r = 1 − y²/b² and
    # t = x/a(y), p_n ∝ r^e (1 − t²)^e and Δx_j ∝ sqrt(r), so the discrete integral is a product
    # of two short sums (G_NORM); e = 1/2 (elliptic) or 1 (parabolic).
    dy = 2.0 * b / ny
    mup = mu * force / (a * b * grid[G_NORM])  # μ p_max
    wy0 = eta / L2
    wphi = phi / L3
    wx0 = xi / L1
    Fx = 0.0
    Fy = 0.0
    Mz = 0.0
    P = 0.0
    # The strips y_j and y_(ny−1−j) = −y_j have the same length: they are swept together, two
    # independent recursions in one loop, so that the CPU overlaps their dependency chains (a
    # square root and a division per slipping element) — 1.8× faster at 5 × 5.
    o_t = G_HEAD
    o_g = G_HEAD + nx
    for j in range(npair):
        j2 = ny - 1 - j
        o = G_HEAD + 2 * nx + 3 * j
        y1 = b * grid[o]
        ay = a * grid[o + 1]  # half-length a(y) of both strips
        dx = 2.0 * ay / nx
        bound_j = mup * grid[o + 2]
        L_dx = L / dx  # converts a traction change over one step into slip
        wx1 = wx0 - wphi * y1  # (ξ − φy)/L: constant along a strip
        wx2 = wx0 + wphi * y1
        p1x = p1y = p2x = p2y = 0.0
        f1x = f1y = m1 = e1 = 0.0
        f2x = f2y = m2 = e2 = 0.0
        for i in range(nx):
            # nodes at the element centres x_i = a(y) − (i + ½)Δx (midpoint rule, exact for
            # the linear adhesion traction); the first step from the leading edge is Δx/2
            h = 0.5 * dx if i == 0 else dx
            Lh = 2.0 * L_dx if i == 0 else L_dx
            x = ay * grid[o_t + i]
            # bound μ p_n at (x, ±y): 1 − x²/a² − y²/b² = r (1 − t²)
            bound = bound_j * grid[o_g + i]
            wy = wy0 + wphi * (x + 0.5 * h)  # ∫ φx/L3 over the step, exact for the linear term
            p1x, p1y, s1x, s1y = _fastsim_cell(p1x, p1y, h, wx1, wy, bound, Lh)
            f1x += p1x
            f1y += p1y
            m1 += x * p1y - y1 * p1x
            e1 -= p1x * s1x + p1y * s1y
            if tx is not None:
                tx[i, j], ty[i, j], sx[i, j], sy[i, j] = p1x, p1y, s1x, s1y
                xs[i, j], ys[i, j] = x, y1
            if j2 != j:
                p2x, p2y, s2x, s2y = _fastsim_cell(p2x, p2y, h, wx2, wy, bound, Lh)
                f2x += p2x
                f2y += p2y
                m2 += x * p2y + y1 * p2x
                e2 -= p2x * s2x + p2y * s2y
                if tx is not None:
                    tx[i, j2], ty[i, j2], sx[i, j2], sy[i, j2] = p2x, p2y, s2x, s2y
                    xs[i, j2], ys[i, j2] = x, -y1
        dA = dx * dy
        Fx += (f1x + f2x) * dA
        Fy += (f1y + f2y) * dA
        Mz += (m1 + m2) * dA
        P += V * (e1 + e2) * dA
    return Fx, Fy, Mz, P


@njit(cache=True, fastmath=FASTMATH)
def fastsim_grid_kernel(a, b, xi, eta, phi, force, mu, G, C11, C22, C23, grid, V):
    """``fastsim_kernel`` on a prebuilt grid (`grid_constants`): allocates nothing, for loops
    (the time integration's right-hand side)."""
    return _fastsim_core(a, b, xi, eta, phi, force, mu, G, C11, C22, C23, V, grid,
                         None, None, None, None, None, None)


@njit(cache=True)
def fastsim_kernel(a, b, xi, eta, phi, force, mu, G, C11, C22, C23, nx, ny, V):
    """FASTSIM with the elliptic traction bound (numba-callable).

    a, b: semi-axes [m] (a along the rolling direction x); xi, eta: creepages [-]; phi: spin
    [1/m]; force: normal force [N]; mu: friction coefficient [-]; G: shear modulus [Pa];
    C11, C22, C23: Kalker coefficients [-] (``kalker_kernel``); nx, ny: steps per strip and
    number of strips (e.g. 20, 20); V: rolling speed [m/s].
    Returns (Fx, Fy, Mz, power): forces [N] and moment about the normal [N m] exerted by the rail
    on the wheel, frictional power ∫ −τ·s V dA ≥ 0 [W]. Builds the grid at every call: in a
    loop, build it once (`grid_constants`) and call `fastsim_grid_kernel`.
    """
    return fastsim_grid_kernel(a, b, xi, eta, phi, force, mu, G, C11, C22, C23,
                               grid_constants(nx, ny, False), V)


@njit(cache=True)
def fastsim_field_kernel(a, b, xi, eta, phi, force, mu, G, C11, C22, C23, V, parabolic,
                         tx, ty, sx, sy, xs, ys):
    """As ``fastsim_kernel`` but writes the nodal fields into the preallocated (nx, ny) arrays
    tx, ty [Pa], sx, sy [-], xs, ys [m]; nx, ny are taken from their shape."""
    nx, ny = tx.shape
    return _fastsim_core(a, b, xi, eta, phi, force, mu, G, C11, C22, C23, V,
                         grid_constants(nx, ny, parabolic), tx, ty, sx, sy, xs, ys)


def fastsim(a, b, *, creepage, force, mu, velocity, material: Material | None = None,
            nx: int = 40, ny: int = 40, bound: str = "elliptic"):
    """Steady-rolling FASTSIM on an elliptic patch with semi-axes ``a`` (rolling direction) and
    ``b`` [m].

    creepage: (ξ, η, φ) [-, -, 1/m]; force: normal force [N] ≥ 0; mu > 0; velocity: rolling
    speed V [m/s] (for the slip velocity and the frictional power); nx, ny: nodes per strip and
    strips; bound: "elliptic" (default) or "parabolic" (Kalker 1982's original).
    Returns a `TangentialSolution` whose fields live on FASTSIM's elliptic grid: ``.x``, ``.y``
    (nx, ny) [m] give the node coordinates, ``iterations`` = 1 and ``converged`` = True (the
    method is explicit).
    """
    from rail_env.contact.tangential import TangentialSolution

    material = Material() if material is None else material
    a = v.positive("a", a)
    b = v.positive("b", b)
    xi, eta, phi = (v.finite_scalar(n, c) for n, c in zip(("xi", "eta", "phi"), _triple(creepage)))
    force = v.non_negative("force", force)
    mu = v.positive("mu", mu)
    V = v.non_negative("velocity", velocity)
    nx = int(v.in_range("nx", nx, 2, 10_000))
    ny = int(v.in_range("ny", ny, 1, 10_000))
    parabolic = bool(_BOUNDS[v.choice("bound", bound, _BOUNDS)])
    C11, C22, C23, _ = kalker_kernel(a / b, kalker_table(material.nu))
    f = [np.zeros((nx, ny)) for _ in range(6)]
    Fx, Fy, Mz, P = fastsim_field_kernel(a, b, xi, eta, phi, force, mu, material.G, C11, C22, C23,
                                         V, parabolic, *f)
    tx, ty, sx, sy, xs, ys = f
    traction = np.stack([tx, ty])
    slip_velocity = V * np.stack([sx, sy])
    slip = (sx != 0.0) | (sy != 0.0)
    power_density = -(traction * slip_velocity).sum(axis=0)
    contact = np.ones((nx, ny), dtype=bool) if force > 0 else np.zeros((nx, ny), dtype=bool)
    return TangentialSolution(
        traction=traction, slip=slip & contact, slip_velocity=slip_velocity,
        power_density=power_density, force=np.array([Fx, Fy]), moment=Mz, power=P,
        iterations=1, converged=True, residual=0.0, contact=contact, x=xs, y=ys,
    )


def _triple(creepage):
    c = tuple(creepage)
    if len(c) != 3:
        raise ValueError(f"creepage: expected (xi, eta, phi), got {creepage!r}")
    return c
