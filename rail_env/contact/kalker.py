"""Kalker's linear creep coefficients C11, C22, C23, C33 (Kalker 1990, Table E.3).

    Fx = −G c² C11 ξ,   Fy = −G c² C22 η − G c³ C23 φ,   Mz = G c³ C23 η − G c⁴ C33 φ,
    c = sqrt(ab), a along the rolling direction (../shared/reference/contact.md).

Interpolation rules (documented choices):

- in ν: 1/C is quadratic in ν through the table nodes ν = 0, 0.25, 0.5 (Kalker's rule, as in the
  reference file). The source table gives C33 only at ν = 0.25; that value is used for every ν
  (C33 enters only the spin moment, whose ν-dependence is weak next to FASTSIM's ~20 % error).
- in a/b within the table (0.1 … 10): a cubic spline (not-a-knot) of log C over log(a/b).
  The coefficients follow power laws at both ends, so log–log is their natural scale; dropping
  one interior node and predicting it from the others gives errors ≤ 0.7 % for this rule,
  against ≤ 4.7 % for piecewise power laws and up to 32 % for linear interpolation in a/b.
- a/b < 0.1: C11, C22 linear in a/b between the asymptote at a/b → 0 (C11 = π²/(4(1−ν)),
  C22 = π²/4) and the node 0.1; C23 ∝ sqrt(a/b) and C33 ∝ (a/b)⁻¹ (their leading-order
  asymptotic behaviour, Kalker 1967), scaled to the node 0.1.
- a/b > 10: power law with the spline's end slope.

``kalker_table(nu)`` builds the table once per ν (columns a/b, C11, C22, C23, C33, then the
spline coefficients); the numba-callable ``kalker_kernel(a_over_b, table)`` evaluates it.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

from rail_env import _validation as v

#: Kalker 1990, Table E.3: a/b | C11 (ν=0, .25, .5) | C22 (ν=0, .25, .5) | C23 (ν=0, .25, .5) | C33 (ν=.25)
_TABLE_E3 = np.array(
    [
        [0.1, 2.51, 3.31, 4.85, 2.51, 2.52, 2.53, 0.334, 0.473, 0.731, 8.28],
        [0.2, 2.59, 3.37, 4.81, 2.59, 2.63, 2.66, 0.483, 0.603, 0.809, 4.27],
        [0.3, 2.68, 3.44, 4.80, 2.68, 2.75, 2.81, 0.607, 0.715, 0.889, 2.96],
        [0.5, 2.88, 3.62, 4.83, 2.88, 3.01, 3.14, 0.827, 0.929, 1.07, 1.93],
        [0.7, 3.09, 3.81, 4.97, 3.09, 3.28, 3.48, 1.03, 1.14, 1.29, 1.50],
        [1.0, 3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63, 1.19],
        [2.0, 4.37, 5.10, 6.11, 4.37, 4.90, 5.56, 2.35, 2.62, 2.96, 0.819],
        [3.33, 5.57, 6.34, 7.34, 5.57, 6.40, 7.51, 3.79, 4.32, 5.01, 0.674],
        [5.0, 6.96, 7.78, 8.82, 6.96, 8.14, 9.79, 5.72, 6.63, 7.89, 0.601],
        [10.0, 10.7, 11.7, 12.9, 10.7, 12.8, 16.0, 12.2, 14.6, 18.0, 0.526],
    ]
)
_NU_NODES = (0.0, 0.25, 0.5)


def _in_nu(c0, c25, c50, nu):
    """Interpolate quadratically in ν on 1/C through ν = 0, 0.25, 0.5 (Kalker's rule)."""
    l0 = (nu - 0.25) * (nu - 0.5) / 0.125
    l1 = -nu * (nu - 0.5) / 0.0625
    l2 = nu * (nu - 0.25) / 0.125
    return 1.0 / (l0 / c0 + l1 / c25 + l2 / c50)


@functools.lru_cache(maxsize=32)
def _table_cached(nu: float) -> np.ndarray:
    t = _TABLE_E3
    n = t.shape[0]
    out = np.zeros((n + 1, 5 + 16))
    # row 0: the a/b → 0 asymptotes C11 = π²/(4(1−ν)), C22 = π²/4 (C23, C33 have none finite)
    out[0, :5] = (0.0, math.pi**2 / (4.0 * (1.0 - nu)), math.pi**2 / 4.0, 0.0, math.inf)
    out[1:, 0] = t[:, 0]
    out[1:, 1] = _in_nu(t[:, 1], t[:, 2], t[:, 3], nu)
    out[1:, 2] = _in_nu(t[:, 4], t[:, 5], t[:, 6], nu)
    out[1:, 3] = _in_nu(t[:, 7], t[:, 8], t[:, 9], nu)
    out[1:, 4] = t[:, 10]
    # spline of log C over log(a/b): columns 5 + 4m … 8 + 4m of row 1 + i hold the cubic
    # coefficients (highest power first) of coefficient m on the interval starting at node i;
    # the last node's columns hold the power-law extrapolation (0, 0, end slope, log C).
    from scipy.interpolate import CubicSpline  # here, not at import: scipy.interpolate costs ~1 s

    lx = np.log(out[1:, 0])
    for m in range(4):
        ly = np.log(out[1:, 1 + m])
        sp = CubicSpline(lx, ly, bc_type="not-a-knot")
        cols = slice(5 + 4 * m, 9 + 4 * m)
        out[1:n, cols] = sp.c.T
        out[n, cols] = (0.0, 0.0, float(sp(lx[-1], 1)), ly[-1])
    out.setflags(write=False)
    return out


def kalker_table(nu: float) -> np.ndarray:
    """Kalker's Table E.3 interpolated to Poisson's ratio ``nu`` ∈ [0, 0.5].

    Returns a read-only array (11, 21): columns a/b [-], C11, C22, C23, C33 [-], then the spline
    coefficients; row 0 holds the a/b → 0 asymptotes, rows 1… the table nodes. Pass it to
    ``kalker_kernel``.
    """
    nu = v.in_range("nu", nu, 0.0, 0.5)
    return _table_cached(nu)


@njit(cache=True)
def _spline(table, j, m, dt):
    """exp of the cubic for coefficient m on the interval of row j at offset dt = log(g/g_j)."""
    k = 5 + 4 * m
    return math.exp(((table[j, k] * dt + table[j, k + 1]) * dt + table[j, k + 2]) * dt + table[j, k + 3])


@njit(cache=True)
def kalker_kernel(a_over_b, table):
    """Interpolate Kalker's coefficients at axis ratio ``a_over_b`` > 0 (a along x) in ``table``
    from ``kalker_table(nu)``.  Returns (C11, C22, C23, C33) [-].  Rules: module docstring."""
    n = table.shape[0]
    g = a_over_b
    if g < table[1, 0]:
        # row 0 holds the a/b → 0 asymptotes (C11, C22); C23 ∝ sqrt(a/b), C33 ∝ 1/(a/b)
        s = g / table[1, 0]
        C11 = table[0, 1] + (table[1, 1] - table[0, 1]) * s
        C22 = table[0, 2] + (table[1, 2] - table[0, 2]) * s
        C23 = table[1, 3] * math.sqrt(s)
        C33 = table[1, 4] / s
        return C11, C22, C23, C33
    j = 1
    if g >= table[n - 1, 0]:
        j = n - 1  # power-law extrapolation stored in the last row
    else:
        while table[j + 1, 0] <= g:
            j += 1
    dt = math.log(g / table[j, 0])
    return _spline(table, j, 0, dt), _spline(table, j, 1, dt), _spline(table, j, 2, dt), _spline(table, j, 3, dt)


def kalker_coefficients(a_over_b, nu) -> tuple[float, float, float, float]:
    """Kalker's linear creep coefficients (C11, C22, C23, C33) [-] at axis ratio ``a_over_b``
    (a along the rolling direction) and Poisson's ratio ``nu`` ∈ [0, 0.5]."""
    g = v.positive("a_over_b", a_over_b)
    return tuple(float(c) for c in kalker_kernel(g, kalker_table(nu)))
