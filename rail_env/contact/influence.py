"""Influence coefficients of the Boussinesq–Cerruti equations (paper eq. 31–33) on a regular grid.

Element choice: **piecewise-constant** tractions on rectangular dx × dy elements, displacements
collocated at the element centres (Kalker 1990, ch. 5; the CONTACT discretisation). The paper
uses bilinear "hat" functions (eq. 34–36); piecewise-constant elements are used here because
their influence coefficients are exact closed forms (no quadrature of the 1/R singularity), the
discrete total force is simply Σ p dx dy, the disc constraint |τ| ≤ μp is imposed element by
element without the coupling a nodal basis brings, and their accuracy is the same O(h²) for the
smooth interior fields (O(h) at the edge of the contact either way).

With u = X − x', v = Y − y' the coefficients are mixed differences over the element corners of
antiderivatives (Love 1929 for the normal part, Kalker 1990 for the tangential parts):

    ∬ 1/R           →  F(u, v) = u asinh(v/|u|) + v asinh(u/|v|)
    ∬ u²/R³          →  v asinh(u/|v|)            (v² /R³: u asinh(v/|u|))
    ∬ u v/R³         →  −R

(terms that depend on u or v alone cancel in the mixed difference, which is why asinh may stand
for the logarithms). For identical bodies (eq. 31–33, displacement DIFFERENCE of the two
surfaces, traction on body 1):

    A_n  = (1−ν)/(πG) ∬ 1/R,      A_xx = 1/(πG) ∬ [(1−ν)/R + ν u²/R³],
    A_yy = 1/(πG) ∬ [(1−ν)/R + ν v²/R³],    A_xy = ν/(πG) ∬ u v /R³.

They depend only on index offsets (Toeplitz), so a table (2nx−1, 2ny−1) per component holds
all of them, and convolutions with a field (nx, ny) use the FFT on a (2nx, 2ny) zero-padded grid
("DC-FFT", Liu, Wang & Liu 2000): the kernel is laid out in wrap-around order with the unused
middle row and column set to zero, so the cyclic convolution equals the linear one exactly.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from rail_env import _validation as v
from rail_env.contact.material import Material


def _fft():
    """``scipy.fft``, imported on first use: importing it costs ~0.5 s, and only the detailed
    contact needs it."""
    import scipy.fft

    return scipy.fft


def _F(u, v):
    """Antiderivative of 1/R: u asinh(v/|u|) + v asinh(u/|v|), 0 where an argument is 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(u != 0.0, u * np.arcsinh(v / np.abs(u)), 0.0)
        b = np.where(v != 0.0, v * np.arcsinh(u / np.abs(v)), 0.0)
    return a + b


def _Fuu(u, v):
    """Antiderivative of u²/R³: v asinh(u/|v|)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(v != 0.0, v * np.arcsinh(u / np.abs(v)), 0.0)


def _Fuv(u, v):
    """Antiderivative of u v/R³: −R."""
    return -np.hypot(u, v)


def _mixed(f, U, V, dx, dy):
    """∬ over the element [U − dx/2, U + dx/2] × [V − dy/2, V + dy/2] via the four corners."""
    u1, u2 = U - 0.5 * dx, U + 0.5 * dx
    v1, v2 = V - 0.5 * dy, V + 0.5 * dy
    return f(u2, v2) - f(u1, v2) - f(u2, v1) + f(u1, v1)


def rectangle_integrals(U, V, dx, dy):
    """Closed-form integrals over a dx × dy rectangle centred at offset (U, V) [m] from the field
    point: returns (∬1/R, ∬u²/R³, ∬v²/R³, ∬uv/R³) [m] (arrays broadcast like U, V)."""
    U = np.asarray(U, dtype=float)
    V = np.asarray(V, dtype=float)
    i_r = _mixed(_F, U, V, dx, dy)
    i_uu = _mixed(_Fuu, U, V, dx, dy)
    i_vv = _mixed(lambda a, b: _Fuu(b, a), U, V, dx, dy)
    i_uv = _mixed(_Fuv, U, V, dx, dy)
    return i_r, i_uu, i_vv, i_uv


def _pad_kernel(table: np.ndarray, nx: int, ny: int) -> np.ndarray:
    """Lay a (2nx−1, 2ny−1) offset table (index nx−1 = offset 0) out on the (2nx, 2ny) cyclic
    grid: offset d goes to index d mod 2n; the middle row/column (offset ±n) stays zero."""
    k = np.zeros((2 * nx, 2 * ny))
    di = np.arange(-(nx - 1), nx) % (2 * nx)
    dj = np.arange(-(ny - 1), ny) % (2 * ny)
    k[np.ix_(di, dj)] = table
    return k


@dataclass(frozen=True)
class InfluenceCoefficients:
    """Influence coefficients of one (grid, material) pair; tables are indexed by the offset
    (i − k + nx − 1, j − l + ny − 1) of the field element (i, j) from the loaded element (k, l).

    Displacement difference u = (wheel − rail) at element centres caused by the traction on the
    wheel: u_n = A_n ∗ p, u_x = A_xx ∗ τx + A_xy ∗ τy, u_y = A_xy ∗ τx + A_yy ∗ τy.
    """

    nx: int  #: elements along x
    ny: int  #: elements along y
    dx: float  #: element size along x [m]
    dy: float  #: element size along y [m]
    normal: np.ndarray  #: (2nx−1, 2ny−1) A_n [m/Pa]
    xx: np.ndarray  #: (2nx−1, 2ny−1) A_xx [m/Pa]
    yy: np.ndarray  #: (2nx−1, 2ny−1) A_yy [m/Pa]
    xy: np.ndarray  #: (2nx−1, 2ny−1) A_xy [m/Pa]
    normal_fft: np.ndarray  #: rfft2 of the padded A_n, (2nx, ny+1) complex
    xx_fft: np.ndarray  #: rfft2 of the padded A_xx
    yy_fft: np.ndarray  #: rfft2 of the padded A_yy
    xy_fft: np.ndarray  #: rfft2 of the padded A_xy
    E: float = 0.0  #: Young's modulus of the material they were computed for [Pa]
    nu: float = 0.0  #: Poisson's ratio of that material [-]

    @property
    def shape(self) -> tuple[int, int]:
        return (self.nx, self.ny)

    def convolve(self, kernel_fft: np.ndarray, field: np.ndarray) -> np.ndarray:
        """Linear (non-periodic) convolution of a (nx, ny) ``field`` with a padded kernel FFT."""
        s, fft = (2 * self.nx, 2 * self.ny), _fft()
        return fft.irfft2(kernel_fft * fft.rfft2(field, s), s)[: self.nx, : self.ny]

    def normal_displacement(self, p: np.ndarray) -> np.ndarray:
        """Normal displacement difference (nx, ny) [m] from pressure p (nx, ny) [Pa] (eq. 33)."""
        return self.convolve(self.normal_fft, p)

    def tangential_displacement(self, tau: np.ndarray) -> np.ndarray:
        """Tangential displacement difference (2, nx, ny) [m] from traction (2, nx, ny) [Pa]
        (eq. 31–32)."""
        s, fft = (2 * self.nx, 2 * self.ny), _fft()
        f1 = fft.rfft2(tau[0], s)
        f2 = fft.rfft2(tau[1], s)
        u1 = fft.irfft2(self.xx_fft * f1 + self.xy_fft * f2, s)[: self.nx, : self.ny]
        u2 = fft.irfft2(self.xy_fft * f1 + self.yy_fft * f2, s)[: self.nx, : self.ny]
        return np.stack([u1, u2])

    def dense_normal(self) -> np.ndarray:
        """Dense (nx·ny, nx·ny) matrix of A_n (for the reference solver and tests) [m/Pa]."""
        return _dense(self.normal, self.nx, self.ny)


def _dense(table, nx, ny):
    i = np.arange(nx)
    j = np.arange(ny)
    di = (i[:, None] - i[None, :]) + nx - 1  # (nx, nx)
    dj = (j[:, None] - j[None, :]) + ny - 1
    m = table[di[:, None, :, None], dj[None, :, None, :]]  # (nx, ny, nx, ny)
    return m.reshape(nx * ny, nx * ny)


@njit(cache=True, inline="always")
def _asinh_term(u, v):
    """u asinh(v/|u|), 0 where u = 0."""
    return u * math.asinh(v / abs(u)) if u != 0.0 else 0.0


@njit(cache=True)
def table_kernel(nx, ny, dx, dy, nu, G, out):
    """The four offset tables (A_n, A_xx, A_yy, A_xy) of a (nx, ny) grid into out (4, 2nx−1,
    2ny−1) [m/Pa]: the closed forms of `rectangle_integrals` at every offset (module docstring).
    Compiled so that the contact kernels can fill the tables of a new grid themselves."""
    c = 1.0 / (math.pi * G)
    for a in range(2 * nx - 1):
        U = (a - (nx - 1)) * dx
        u1 = U - 0.5 * dx
        u2 = U + 0.5 * dx
        for b in range(2 * ny - 1):
            V = (b - (ny - 1)) * dy
            v1 = V - 0.5 * dy
            v2 = V + 0.5 * dy
            # mixed differences over the corners: F = u asinh(v/|u|) + v asinh(u/|v|)
            f_uv = _asinh_term(u2, v2) - _asinh_term(u1, v2) - _asinh_term(u2, v1) + _asinh_term(u1, v1)
            f_vu = _asinh_term(v2, u2) - _asinh_term(v2, u1) - _asinh_term(v1, u2) + _asinh_term(v1, u1)
            i_r = f_uv + f_vu
            i_uu = f_vu  # ∬ u²/R³ → v asinh(u/|v|)
            i_vv = f_uv
            i_uv = -(math.hypot(u2, v2) - math.hypot(u1, v2) - math.hypot(u2, v1) + math.hypot(u1, v1))
            out[0, a, b] = (1.0 - nu) * c * i_r
            out[1, a, b] = c * ((1.0 - nu) * i_r + nu * i_uu)
            out[2, a, b] = c * ((1.0 - nu) * i_r + nu * i_vv)
            out[3, a, b] = nu * c * i_uv


@functools.lru_cache(maxsize=64)
def _cached(nx: int, ny: int, dx: float, dy: float, E: float, nu: float) -> InfluenceCoefficients:
    G = Material(E, nu).G
    out = np.empty((4, 2 * nx - 1, 2 * ny - 1))
    table_kernel(nx, ny, dx, dy, nu, G, out)
    tables = dict(zip(("normal", "xx", "yy", "xy"), out))
    ffts = {}
    for name, t in tables.items():
        t = np.ascontiguousarray(t)
        tables[name] = t
        t.setflags(write=False)
        f = _fft().rfft2(_pad_kernel(t, nx, ny))
        f.setflags(write=False)
        ffts[name + "_fft"] = f
    return InfluenceCoefficients(nx, ny, dx, dy, **tables, **ffts, E=E, nu=nu)


def _influence(nx, ny, dx, dy, material) -> InfluenceCoefficients:
    """`influence_coefficients` without the argument checks (callers have validated)."""
    return _cached(int(nx), int(ny), float(dx), float(dy), material.E, material.nu)


def influence_coefficients(nx: int, ny: int, dx: float, dy: float,
                           material: Material | None = None) -> InfluenceCoefficients:
    """Influence coefficients for a grid of nx × ny elements of size dx × dy [m] and a material
    (default steel); computed once per (grid, material) and cached."""
    material = Material() if material is None else material
    nx = int(v.in_range("nx", nx, 1, 100_000))
    ny = int(v.in_range("ny", ny, 1, 100_000))
    return _cached(nx, ny, v.positive("dx", dx), v.positive("dy", dy), material.E, material.nu)
