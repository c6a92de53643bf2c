"""Normal contact problem (paper eq. 30, 33, 38–39): pressure from the undeformed gap.

Discrete complementarity on the element grid (piecewise-constant pressure, `influence`):

    e_i = gap_i − δ + (A_n p)_i ≥ 0,   p_i ≥ 0,   p_i e_i = 0          (eq. 30)

e the deformed separation, δ the approach (rigid interpenetration = δ − gap).

Methods (string choice, ``method=``):

- ``"cg"`` (default): bound-constrained conjugate gradients (Polonsky & Keer 1999). Prescribed
  force: the mean separation over the contact set is removed each iteration and p is scaled to
  the force (the original algorithm); prescribed approach: the same iteration on e without that
  constraint. Only the box where contact is possible is iterated on — {gap < δ} (prescribed δ)
  or {gap < cut} with cut from the start's approach estimate (re-solved with a larger cut in the
  rare case δ comes close to it): outside it gap ≥ δ and e ≥ 0 hold for any p ≥ 0 — and within
  it the iteration starts on the smaller box {gap < gmin + SMALL_BOX (δ − gmin)} (the contact
  of a Hertzian gap is {gap < gmin + δ/2}), verified on the whole box and grown where pressure
  would enter. The products A_n p are summed directly in one numba kernel for boxes up to
  `FFT_THRESHOLD` elements, as long vectorised axpys on a compact box layout
  (`rail_env.contact._box`; the displacement is updated incrementally, one product per
  iteration), by the zero-padded FFT (DC-FFT) on the cropped box above. 15–20 iterations on the
  S1002/UIC60 patches, 8 from the previous time step's pressure (warm start, ``initial``).
- ``"gauss_seidel"``: the paper's reference (eq. 38–39) — projected Gauss–Seidel sweeps on the
  dense Toeplitz system, p_i ← max(0, (δ_i − Σ_{j≠i} A_ij p_j)/A_ii); for a prescribed force
  the approach is updated after each converged inner solve with Hertz's δ ∝ F^(2/3). Slow (the
  1/R kernel makes Gauss–Seidel's smooth error modes decay slowly: 140–170 sweeps on the
  S1002/UIC60 patches), kept to compare against.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numba import njit

from rail_env import _validation as v
from rail_env.contact.influence import _influence
from rail_env.contact.material import Material
from rail_env.contact._box import FASTMATH, box_displacement, flip_y, product, source_windows


#: fewest elements a loaded patch must span along x and along y for a meaningful pressure
MIN_ELEMENTS_ACROSS = 5


@dataclass(frozen=True)
class NormalSolution:
    """Solution of the normal contact problem on a (nx, ny) grid."""

    pressure: np.ndarray  #: (nx, ny) normal pressure p [Pa]
    force: float  #: total normal force Σ p dx dy [N]
    approach: float  #: approach δ of the two bodies [m]
    contact: np.ndarray  #: (nx, ny) bool, p > 0
    iterations: int  #: iterations (CG steps or Gauss–Seidel sweeps)
    converged: bool  #: tolerance met within max_iter
    residual: float  #: final relative pressure change Σ|Δp| / Σp [-]
    dx: float  #: element size along x [m]
    dy: float  #: element size along y [m]
    method: str = "cg"  #: solver used

    @property
    def pmax(self) -> float:
        """Maximum pressure [Pa]."""
        return float(self.pressure.max()) if self.pressure.size else 0.0

    @property
    def area(self) -> float:
        """Contact area [m²]."""
        return float(self.contact.sum()) * self.dx * self.dy

    @property
    def shape(self) -> tuple[int, int]:
        return self.pressure.shape

    @property
    def resolved(self) -> bool:
        """The loaded area spans at least MIN_ELEMENTS_ACROSS elements along x and along y (or
        there is none); solve_normal warns otherwise."""
        nxs, nys, _ = _extent(self.pressure)
        return not 0 < min(nxs, nys) < MIN_ELEMENTS_ACROSS


# ---------------------------------------------------------------- conjugate gradients (default)

#: the first box of `_solve_verified`: {gap < gmin + SMALL_BOX·(δ_estimate − gmin)} (Hertz:
#: contact = {gap < gmin + δ/2}; the S1002/UIC60 patches reach 0.52–0.57)
SMALL_BOX = 0.6

#: above this many elements in the box where contact is possible, the CG products use the FFT
#: (on the cropped box) instead of direct summation
FFT_THRESHOLD = 4000


@njit(cache=True)
def _bccg_direct(table, gap, p, force, approach, load_control, dA, tol, max_iter, i0, i1, j0, j1):
    """Polonsky–Keer BCCG in one kernel with direct products; p (nx, ny) is the start and is
    overwritten with the solution (it must be zero outside the box). Only the box
    [i0, i1) × [j0, j1) is iterated on (the caller guarantees no pressure can appear outside
    it), stored compactly (`rail_env.contact._box`). The displacement u = A p is updated
    incrementally (one product A t per iteration plus the few projected elements).
    Returns (δ, iterations, eps)."""
    K = source_windows(table, p.shape[0], p.shape[1], i1 - i0, j1 - j0)
    return _bccg_core(K, gap, p, force, approach, load_control, dA, tol, max_iter, i0, i1, j0, j1)


@njit(cache=True)
def _bccg_core(K, gap, p, force, approach, load_control, dA, tol, max_iter, i0, i1, j0, j1):
    """`_bccg_direct` with the box's `source_windows` K given."""
    bh = i1 - i0
    bw = j1 - j0
    m = bh * bw
    g = np.empty(m)
    pb = np.empty(m)
    for i in range(bh):
        for j in range(bw):
            g[i * bw + j] = gap[i0 + i, j0 + j]
            pb[i * bw + j] = p[i0 + i, j0 + j]
    u = np.zeros(m)
    product(K, pb, u, bh, bw, 1.0)
    t = np.zeros(m)
    e = np.empty(m)
    r = np.empty(m)
    dp = np.zeros(m)
    G_old = 1.0
    delta_flag = False
    d = approach
    eps = np.inf
    it = 0
    for it in range(1, max_iter + 1):
        # deformed separation e = u + gap − δ; δ = mean over the contact set under load control
        n_c = 0
        se = 0.0
        for f in range(m):
            e[f] = u[f] + g[f]
            if pb[f] > 0.0:
                n_c += 1
                se += e[f]
        if n_c == 0:
            break
        if load_control:
            d = se / n_c
        G = 0.0
        for f in range(m):
            e[f] -= d
            if pb[f] > 0.0:
                G += e[f] * e[f]
        beta = G / G_old if delta_flag else 0.0
        for f in range(m):
            t[f] = e[f] + beta * t[f] if pb[f] > 0.0 else 0.0
        G_old = G
        r[:] = 0.0
        product(K, t, r, bh, bw, 1.0)
        rmean = 0.0
        if load_control:
            for f in range(m):
                if pb[f] > 0.0:
                    rmean += r[f]
            rmean /= n_c
        num = 0.0
        den = 0.0
        for f in range(m):
            if pb[f] > 0.0:
                num += e[f] * t[f]
                den += (r[f] - rmean) * t[f]
        if den == 0.0:
            if G == 0.0:
                eps = 0.0  # no residual on the contact set: solved (e.g. a single element)
            break
        step = num / den
        # new p; u follows linearly: u −= step·(A t), plus corrections where the projection acted
        overlap = False
        total = 0.0
        n_corr = 0
        for f in range(m):
            old = pb[f]
            new = old - step * t[f]
            dp[f] = 0.0
            if new < 0.0:
                dp[f] = -new  # clipped: the product assumed −step·t, the truth is −old
                n_corr += 1
                new = 0.0
            elif old == 0.0 and e[f] < 0.0:
                new = -step * e[f]  # overlap outside the contact set: let pressure in
                dp[f] = new
                n_corr += 1
                overlap = True
            pb[f] = new
            total += new
        for f in range(m):
            u[f] -= step * r[f]
        if n_corr > 0:
            product(K, dp, u, bh, bw, 1.0)
        delta_flag = not overlap
        scale = 1.0
        if load_control and total > 0.0:
            scale = force / (total * dA)
        change = 0.0
        ptot = 0.0
        for f in range(m):
            old = pb[f] + step * t[f] - dp[f]  # value before this iteration
            pb[f] *= scale
            u[f] *= scale
            change += abs(pb[f] - old)
            ptot += pb[f]
        eps = change / ptot if ptot > 0.0 else 0.0
        if eps < tol:
            break
    if load_control:
        n_c = 0
        se = 0.0
        for f in range(m):
            if pb[f] > 0.0:
                n_c += 1
                se += u[f] + g[f]
        if n_c > 0:
            d = se / n_c
    for i in range(bh):
        for j in range(bw):
            p[i0 + i, j0 + j] = pb[i * bw + j]
    return d, it, eps


@njit(cache=True)
def _box_of(gap, cut):
    """Bounding box (i0, i1, j0, j1) of {gap < cut} (the whole grid if empty)."""
    nx, ny = gap.shape
    i0, i1, j0, j1 = nx, 0, ny, 0
    for i in range(nx):
        for j in range(ny):
            if gap[i, j] < cut:
                i0 = min(i0, i)
                i1 = max(i1, i + 1)
                j0 = min(j0, j)
                j1 = max(j1, j + 1)
    if i1 == 0:
        return 0, nx, 0, ny
    return i0, i1, j0, j1


@njit(cache=True)
def _crop(p, i0, i1, j0, j1, force, dA, load_control):
    """Zero p outside the box; under load control rescale it to the force. Returns Σp."""
    nx, ny = p.shape
    s = 0.0
    for i in range(nx):
        for j in range(ny):
            if i < i0 or i >= i1 or j < j0 or j >= j1:
                p[i, j] = 0.0
            else:
                s += p[i, j]
    if load_control and s > 0.0:
        c = force / (s * dA)
        for i in range(i0, i1):
            for j in range(j0, j1):
                p[i, j] *= c
    return s


def _fifth(gap):
    """The gap value below which lie a fifth of the elements (..., nx, ny) → (...)."""
    flat = gap.reshape(gap.shape[:-2] + (-1,))
    k = flat.shape[-1] // 5
    lo = np.partition(flat, k, axis=-1)[..., k]
    return float(lo) if lo.ndim == 0 else np.ascontiguousarray(lo)


@njit(cache=True)
def _start(table, gap, p, force, approach, load_control, dA, lo):
    """Start of the iteration, in place: p holds the warm start (clipped at 0) or zeros; a
    cold start is a Hertz-like field over the gaps below lo (`_fifth`: the lowest fifth, where
    contact must be),
    scaled to the force, or under a prescribed approach to the compliance of its own footprint
    (keeps the first step sane)."""
    nx, ny = p.shape
    s = 0.0
    for i in range(nx):
        for j in range(ny):
            if p[i, j] < 0.0:
                p[i, j] = 0.0
            s += p[i, j]
    if s <= 0.0:
        for i in range(nx):
            for j in range(ny):
                g = gap[i, j]
                p[i, j] = math.sqrt(max(lo - g, 0.0)) + (1.0 if g <= lo else 0.0)
                s += p[i, j]
    if load_control:
        c = force / (s * dA)
        for i in range(nx):
            for j in range(ny):
                p[i, j] *= c
        return
    i0, i1, j0, j1 = _box_of(-p, 0.0)  # the start's support
    u = box_displacement(table, p, i0, i1, j0, j1)
    num = 0.0
    den = 0.0
    for i in range(i0, i1):
        for j in range(j0, j1):
            if p[i, j] > 0.0:
                w = u[i - i0, j - j0]
                num += (approach - gap[i, j]) * w
                den += w * w
    c = max(num / max(den, 1e-300), 0.0)
    for i in range(nx):
        for j in range(ny):
            p[i, j] *= c


@njit(cache=True, fastmath=FASTMATH)
def _rowdot(a, b):
    s = 0.0
    for f in range(a.size):
        s += a[f] * b[f]
    return s


@njit(cache=True)
def _u_at(tflip, p, i, j, i0, i1, j0, j1):
    """(A ∗ p) at element (i, j) from the pressure p on the box [i0, i1) × [j0, j1), one row of
    the box at a time; tflip = the table flipped along y (so the coefficients of a row run
    forward: table[r, ny−1+j−l] = tflip[r, ny−1−j+l])."""
    nx, ny = p.shape
    c0 = ny - 1 - j + j0
    s = 0.0
    for k in range(i0, i1):
        s += _rowdot(tflip[i - k + nx - 1, c0:c0 + j1 - j0], p[k, j0:j1])
    return s


@njit(cache=True)
def _solve_verified(table, gap, p, force, approach, load_control, dA, tol, max_iter, B, small_cut,
                    Kc):
    """BCCG on a small box first, verified on the box B where contact is possible.

    The contact lies well inside {gap < δ} (for Hertz exactly {gap < δ/2}), so the iteration
    runs on the bounding box of {gap < small_cut} grown by 1 element (half the elements of B
    on the Manchester-style patch; the products cost ∝ box size). Then the deformed
    separation e = A p + gap − δ is evaluated on all of B: where it is negative outside the
    small box (pressure would enter there), the box is grown over those elements and the
    iteration resumed warm. A solution that passes is that of the problem on B (p ≥ 0, e ≥ 0,
    p e = 0 everywhere). p must be zero outside B. Kc: `source_windows` of a previous call on
    this grid, used if the first box has its shape. Returns (δ, iterations, eps, windows of
    the first box)."""
    nx, ny = gap.shape
    I0, I1, J0, J1 = B
    tflip = flip_y(table)
    i0, i1, j0, j1 = _box_of(gap, small_cut)
    i0 = max(i0 - 1, I0)
    i1 = min(i1 + 1, I1)
    j0 = max(j0 - 1, J0)
    j1 = min(j1 + 1, J1)
    total = 0
    d = approach
    eps = np.inf
    first = True
    while True:
        if _crop(p, i0, i1, j0, j1, force, dA, load_control) <= 0.0:
            # the start lay outside the box: restart Hertz-like inside it
            sp = 0.0
            for i in range(i0, i1):
                for j in range(j0, j1):
                    p[i, j] = math.sqrt(max(small_cut - gap[i, j], 0.0))
                    sp += p[i, j]
            if sp <= 0.0:  # no gap below the cut: a uniform start
                p[i0:i1, j0:j1] = 1.0
                sp = (i1 - i0) * (j1 - j0)
            if load_control:
                for i in range(i0, i1):
                    for j in range(j0, j1):
                        p[i, j] *= force / (sp * dA)
        bh = i1 - i0
        bw = j1 - j0
        if first:
            first = False
            if Kc.shape[0] != bw or Kc.shape[1] != (2 * bh - 1) * bw:
                Kc = source_windows(table, nx, ny, bh, bw)
            K = Kc
        else:
            K = source_windows(table, nx, ny, bh, bw)
        d, it, eps = _bccg_core(K, gap, p, force, approach, load_control, dA, tol,
                                max_iter - total, i0, i1, j0, j1)
        total += it
        if (i0, i1, j0, j1) == (I0, I1, J0, J1) or total >= max_iter:
            return d, total, eps, Kc
        # e on B outside the small box, where gap < δ (elsewhere e ≥ gap − δ > 0 anyway)
        a0, a1, b0, b1 = I1, I0, J1, J0
        for i in range(I0, I1):
            for j in range(J0, J1):
                if (i0 <= i < i1 and j0 <= j < j1) or gap[i, j] >= d:
                    continue
                if _u_at(tflip, p, i, j, i0, i1, j0, j1) + gap[i, j] - d < 0.0:
                    a0 = min(a0, i)
                    a1 = max(a1, i + 1)
                    b0 = min(b0, j)
                    b1 = max(b1, j + 1)
        if a1 <= a0:
            return d, total, eps, Kc
        i0 = max(min(i0, a0) - 2, I0)
        i1 = min(max(i1, a1) + 2, I1)
        j0 = max(min(j0, b0) - 2, J0)
        j1 = min(max(j1, b1) + 2, J1)


@njit(cache=True)
def _bccg_boxed_direct(table, gap, p, force, approach, load_control, dA, tol, max_iter, warm,
                       max_box, small_box, Kc):
    """BCCG on the box where contact is possible (see `_bccg_boxed`), all in one kernel with
    direct products; the iteration starts on the smaller box of `_solve_verified` with
    small_box = SMALL_BOX. Returns (δ, iterations, eps, cut); cut = NaN when done, else the box for
    that cut exceeds ``max_box`` elements and the caller continues with the FFT (p is the
    current iterate then)."""
    nx, ny = gap.shape
    gmin = gap.min()
    if not load_control:
        cut = approach  # outside {gap < δ}: e ≥ gap − δ > 0
        d_est = approach
    else:
        # cut factor of the box (see `_bccg_boxed`): the start's δ₀ is within ~4 % of the
        # solution's on the S1002/UIC60 and Hertz patches cold, far closer warm
        factor = 1.15 if warm else 1.3
        # δ₀ ≈ mean of u + gap over the start's support, from an even sample of it (64
        # elements cold, 16 from a warm start — a converged pressure has u + gap = δ on all
        # its support)
        i0, i1, j0, j1 = _box_of(-p, 0.0)
        n0 = 0
        s0 = 0.0
        n_sup = 0
        for i in range(i0, i1):
            for j in range(j0, j1):
                if p[i, j] > 0.0:
                    n_sup += 1
        stride = max(n_sup // (16 if warm else 64), 1)
        q = 0
        tflip = flip_y(table)
        for i in range(i0, i1):
            for j in range(j0, j1):
                if p[i, j] > 0.0:
                    if q % stride == 0:
                        n0 += 1
                        s0 += _u_at(tflip, p, i, j, i0, i1, j0, j1) + gap[i, j]
                    q += 1
        d_est = s0 / max(n0, 1)
        cut = gmin + factor * max(d_est - gmin, 0.0)
    total = 0
    d = approach
    eps = np.inf
    while True:  # (one call site of _solve_verified: it is large to compile)
        i0, i1, j0, j1 = _box_of(gap, cut)
        if (i1 - i0) * (j1 - j0) > max_box:
            return d, total, eps, cut, Kc
        _crop(p, i0, i1, j0, j1, force, dA, load_control)
        small = gmin + small_box * max(d_est - gmin, 0.0)
        if warm:
            # the first box holds the warm start's support: cropping a converged pressure to a
            # smaller box would undo it (the non-Hertzian patches reach beyond SMALL_BOX)
            for i in range(i0, i1):
                for j in range(j0, j1):
                    if p[i, j] > 0.0 and gap[i, j] >= small:
                        small = gap[i, j] + 1e-15 * (1.0 + abs(gap[i, j]))
        d, it, eps, Kc = _solve_verified(table, gap, p, force, approach, load_control, dA, tol,
                                         max_iter - total, (i0, i1, j0, j1), small, Kc)
        d_est = d
        total += it
        full = i0 == 0 and i1 == nx and j0 == 0 and j1 == ny
        if not load_control or full or d < gmin + 0.9 * (cut - gmin) or total >= max_iter:
            return d, total, eps, np.nan, Kc
        cut = gmin + 2.0 * (d - gmin)


#: per grid (id of its `InfluenceCoefficients`, checked on use): the `source_windows` of the
#: last first box — a time integration meets the same box shape again and again
_WINDOWS: dict = {}
_NO_WINDOWS = np.zeros((0, 0))


def _bccg(gap, dx, dy, ic, force, approach, initial, tol, max_iter):
    """Polonsky–Keer bound-constrained CG. ``force`` or ``approach`` is None."""
    dA = dx * dy
    load_control = force is not None
    p = np.zeros_like(gap) if initial is None else np.array(initial, dtype=float)
    f = 0.0 if force is None else force
    a = 0.0 if approach is None else approach
    warm = initial is not None and initial.size > 0 and float(initial.max()) > 0.0
    _start(ic.normal, gap, p, f, a, load_control, dA, 0.0 if warm else _fifth(gap))
    factor = 1.15 if warm else 1.3  # as in _bccg_boxed_direct
    Kc = _WINDOWS.get(id(ic), (None, _NO_WINDOWS))
    d, it, eps, cut, K = _bccg_boxed_direct(ic.normal, gap, p, f, a, load_control, dA, tol,
                                            max_iter, warm, FFT_THRESHOLD, SMALL_BOX,
                                            Kc[1] if Kc[0] is ic else _NO_WINDOWS)
    if K.size:
        _WINDOWS[id(ic)] = (ic, K)
        if len(_WINDOWS) > 32:
            del _WINDOWS[next(iter(_WINDOWS))]
    if math.isnan(cut):
        return p, d, it, eps
    p, d, it2, eps = _bccg_boxed(gap, dx, dy, ic, p, force, approach, load_control, tol,
                                 max_iter - it, factor, cut)
    return p, d, it + it2, eps


def _box(gap, cut):
    """Bounding box (i0, i1, j0, j1) of {gap < cut}."""
    m = gap < cut
    if not m.any():
        return 0, gap.shape[0], 0, gap.shape[1]
    ii = np.flatnonzero(m.any(axis=1))
    jj = np.flatnonzero(m.any(axis=0))
    return int(ii[0]), int(ii[-1]) + 1, int(jj[0]), int(jj[-1]) + 1


def _bccg_boxed(gap, dx, dy, ic, p, force, approach, load_control, tol, max_iter, factor,
                cut=None):
    """BCCG on the box where contact is possible: {gap < δ} for a prescribed approach; under
    load control {gap < factor·δ₀} with δ₀ estimated from the start (1.3 cold, 1.15 from a warm
    start), enlarged and re-solved (warm) in the rare case the final δ comes close to the cut.
    Boxes up to FFT_THRESHOLD elements use direct products on the grid's own table, larger ones
    the FFT on the cropped box. p is updated in place. (Python driver, used when the box is
    above FFT_THRESHOLD; ``cut``: continue from that cut instead of estimating it.)"""
    nx, ny = gap.shape
    dA = dx * dy

    def solve_box(box, f, a, budget, cut):
        i0, i1, j0, j1 = box
        if (i1 - i0) * (j1 - j0) <= FFT_THRESHOLD:
            return _bccg_direct(ic.normal, gap, p, f, a, load_control, dA, tol, budget, *box)
        sub = np.ascontiguousarray(gap[i0:i1, j0:j1])
        ics = _influence(i1 - i0, j1 - j0, dx, dy, Material(ic.E, ic.nu))
        ps, d, it, eps = _bccg_fft(sub, dA, ics, p[i0:i1, j0:j1].copy(), force, approach, tol, budget)
        p[i0:i1, j0:j1] = ps
        return d, it, eps

    def crop(box):
        i0, i1, j0, j1 = box
        keep = np.zeros(p.shape, bool)
        keep[i0:i1, j0:j1] = True
        p[~keep] = 0.0
        if load_control and p.sum() > 0:
            p[:] *= force / (p.sum() * dA)

    if not load_control:
        box = _box(gap, approach)
        crop(box)
        d, it, eps = solve_box(box, 0.0, approach, max_iter, approach)
        return p, d, it, eps
    if cut is None:
        # δ₀ ≈ mean of u + gap over the start's support (evaluated on the support's box only)
        sup = p > 0
        i0, i1, j0, j1 = _box(np.where(sup, 0.0, 1.0), 0.5)
        u = box_displacement(ic.normal, p, i0, i1, j0, j1)
        d0 = float(np.mean((u + gap[i0:i1, j0:j1])[sup[i0:i1, j0:j1]]))
        cut = gap.min() + factor * max(d0 - gap.min(), 0.0)
    total = 0
    while True:
        box = _box(gap, cut)
        crop(box)
        if not np.any(p > 0):  # the start lay outside the box: restart Hertz-like inside it
            p[:] = np.sqrt(np.maximum(cut - gap, 0.0))
            p[:] *= force / (p.sum() * dA)
        d, it, eps = solve_box(box, force, 0.0, max_iter - total, cut)
        total += it
        full = box == (0, nx, 0, ny)
        if full or d < gap.min() + 0.9 * (cut - gap.min()) or total >= max_iter:
            return p, d, total, eps
        cut = gap.min() + 2.0 * (d - gap.min())


def _bccg_fft(gap, dA, ic, p, force, approach, tol, max_iter):
    """The same iteration with FFT products (large grids), in numpy."""
    load_control = force is not None
    conv = ic.normal_displacement
    delta_flag = False
    G_old = 1.0
    t = np.zeros_like(p)
    eps = math.inf
    it = 0
    d = approach if approach is not None else 0.0
    for it in range(1, max_iter + 1):
        e = conv(p) + gap
        Ic = p > 0.0
        if not Ic.any():
            break
        if load_control:
            d = e[Ic].mean()
        e -= d
        G = float(np.dot(e[Ic], e[Ic]))
        t = np.where(Ic, e + (G / G_old) * t, 0.0) if delta_flag else np.where(Ic, e, 0.0)
        G_old = G
        r = conv(t)
        if load_control:
            r -= r[Ic].mean()
        denom = float(np.dot(r[Ic], t[Ic]))
        if denom == 0.0:
            break
        step = float(np.dot(e[Ic], t[Ic])) / denom
        p_old = p
        p = p - step * t
        np.maximum(p, 0.0, out=p)
        overlap = (p == 0.0) & (e < 0.0) & ~Ic
        delta_flag = not overlap.any()
        if not delta_flag:
            p[overlap] -= step * e[overlap]
        if load_control:
            p *= force / (p.sum() * dA)
        total = p.sum()
        eps = float(np.abs(p - p_old).sum() / total) if total > 0 else 0.0
        if eps < tol:
            break
    if load_control and np.any(p > 0):
        d = float((conv(p) + gap)[p > 0].mean())
    return p, d, it, eps


# ---------------------------------------------------------------- Gauss–Seidel (paper, reference)

@njit(cache=True)
def _gs_sweeps(table, gap, p, approach, tol, max_iter):
    """Projected Gauss–Seidel (eq. 39) on the Toeplitz system at a prescribed approach; p is the
    start and is overwritten. Returns (sweeps, relative change of the last sweep)."""
    nx, ny = p.shape
    a0 = table[nx - 1, ny - 1]
    eps = np.inf
    it = 0
    for it in range(1, max_iter + 1):
        change = 0.0
        total = 0.0
        for i in range(nx):
            for j in range(ny):
                s = 0.0
                for k in range(nx):
                    row = i - k + nx - 1
                    for l in range(ny):
                        pk = p[k, l]
                        if pk != 0.0:
                            s += table[row, j - l + ny - 1] * pk
                s -= a0 * p[i, j]
                new = (approach - gap[i, j] - s) / a0
                if new < 0.0:
                    new = 0.0
                change += abs(new - p[i, j])
                total += new
                p[i, j] = new
        eps = change / total if total > 0.0 else 0.0
        if eps < tol:
            break
    return it, eps


def _gauss_seidel(gap, dx, dy, ic, force, approach, initial, tol, max_iter):
    p = np.zeros_like(gap) if initial is None else np.maximum(initial, 0.0).astype(float).copy()
    if force is None:
        it, eps = _gs_sweeps(ic.normal, gap, p, approach, tol, max_iter)
        return p, approach, it, eps
    # prescribed force: Gauss–Seidel at a fixed approach, then δ ← δ (F/F_k)^(2/3) (Hertz's
    # F ∝ δ^(3/2)) with p scaled alike, until the force matches
    dA = dx * dy
    d = float(np.partition(gap.ravel(), gap.size // 5)[gap.size // 5] - gap.min()) + gap.min()
    total_it = 0
    eps = math.inf
    for _ in range(50):
        it, eps = _gs_sweeps(ic.normal, gap, p, d, tol, max_iter - total_it)
        total_it += it
        f = p.sum() * dA
        if f <= 0.0:
            d = gap.min() + 2.0 * (d - gap.min())
            continue
        if abs(f / force - 1.0) < tol and eps < tol:
            break
        d = gap.min() + (d - gap.min()) * (force / f) ** (2.0 / 3.0)
        p *= force / f
        if total_it >= max_iter:
            eps = max(eps, abs(f / force - 1.0))
            break
    return p, d, total_it, eps


_METHODS = {"cg": _bccg, "gauss_seidel": _gauss_seidel}
_DEFAULT_TOL = {"cg": 1e-5, "gauss_seidel": 1e-6}
_DEFAULT_MAX = {"cg": 500, "gauss_seidel": 5000}


def solve_normal(gap, dx, dy, material: Material | None = None, *, force=None, approach=None,
                 method: str = "cg", initial=None, tol: float | None = None,
                 max_iter: int | None = None) -> NormalSolution:
    """Solve the normal contact problem on a regular grid.

    gap: (nx, ny) undeformed separation at zero approach [m] (interpenetration = approach − gap);
    dx, dy: element sizes [m]; material: `Material` (default steel); exactly one of ``force``
    [N] ≥ 0 or ``approach`` [m]; method: "cg" (default) or "gauss_seidel" (module docstring);
    initial: (nx, ny) warm-start pressure [Pa], e.g. the previous time step's; tol: relative
    pressure change Σ|Δp|/Σp that ends the iteration (default 1e-5 for CG, which leaves an
    error of about 1e-6 in the peak pressure on the S1002/UIC60 patches; 1e-6 for Gauss–Seidel);
    max_iter: iteration cap.

    Returns a `NormalSolution`. No interpenetration (approach ≤ min gap, or force 0) gives zero
    pressure with ``contact`` all False; non-convergence sets ``converged=False`` and warns.
    """
    material = Material() if material is None else material
    method = v.choice("method", method, _METHODS)
    gap = v.finite_array("gap", gap, ndim=2)
    dx, dy = v.positive("dx", dx), v.positive("dy", dy)
    if (force is None) == (approach is None):
        raise ValueError("force/approach: give exactly one of force [N] or approach [m]")
    if force is not None:
        force = v.non_negative("force", force)
    else:
        approach = v.finite_scalar("approach", approach)
    if initial is not None:
        initial = v.finite_array("initial", initial, shape=gap.shape)
    tol = _DEFAULT_TOL[method] if tol is None else v.positive("tol", tol)
    max_iter = _DEFAULT_MAX[method] if max_iter is None else int(v.in_range("max_iter", max_iter, 1))
    nx, ny = gap.shape

    if (force is not None and force == 0.0) or (approach is not None and approach <= gap.min()):
        z = np.zeros_like(gap)
        d = float(gap.min()) if force is not None else approach
        return NormalSolution(z, 0.0, d, z > 0, 0, True, 0.0, dx, dy, method)

    ic = _influence(nx, ny, dx, dy, material)
    p, d, it, eps = _METHODS[method](gap, dx, dy, ic, force, approach, initial, tol, max_iter)
    converged = bool(eps < tol)
    if not converged:
        warnings.warn(f"solve_normal({method!r}): not converged after {it} iterations "
                      f"(relative change {eps:.2e} > tol {tol:.1e})", RuntimeWarning, stacklevel=2)
    contact = p > 0.0
    nxs, nys, edge = _extent(p)
    if 0 < min(nxs, nys) < MIN_ELEMENTS_ACROSS:
        _warn_resolution(nxs, nys, dx, dy)
    if edge:
        warnings.warn("solve_normal: the contact area reaches the edge of the grid; enlarge the "
                      "grid (the pressure outside it is missing)", RuntimeWarning, stacklevel=2)
    return NormalSolution(p, float(p.sum() * dx * dy), float(d), contact, int(it), converged,
                          float(eps), dx, dy, method)


@njit(cache=True)
def _extent(p):
    """(rows, columns) of the grid holding pressure, and whether it touches the grid's edge."""
    nx, ny = p.shape
    rows = 0
    edge = False
    cols = np.zeros(ny, dtype=np.int64)
    for i in range(nx):
        hit = False
        for j in range(ny):
            if p[i, j] > 0.0:
                hit = True
                cols[j] = 1
                if i == 0 or i == nx - 1 or j == 0 or j == ny - 1:
                    edge = True
        if hit:
            rows += 1
    return rows, cols.sum(), edge


def _warn_resolution(nxs, nys, dx, dy, minimum: int = MIN_ELEMENTS_ACROSS):
    warnings.warn(f"solve_normal: the contact patch spans only {nxs} × {nys} elements "
                  f"(dx = {dx:.3g} m, dy = {dy:.3g} m); at least {minimum} across are needed "
                  "for a meaningful pressure — refine the grid", RuntimeWarning, stacklevel=3)
