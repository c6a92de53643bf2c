"""Contact mechanics: normal + tangential solves on S1002/UIC60 patches (docs/architecture.md §4), the
paper's Gauss–Seidel reference on the same cases, FASTSIM/Hertz kernels, batched throughput.

Cases (geometry from `wheelset_contact`, so the gap fields are the real profile pair):
- centred: y = 0, 50 kN per wheel, 0.75 mm grid (paper §3.1), right wheel;
- Manchester-style: y = 3 mm, 10 kN per wheel, 0.2 mm grid, left wheel (towards its flange).
"cold" solves from nothing; "warm" is one time step later (force and creepages changed by
0.1 %) from the previous pressure and tractions. The tolerances are the defaults (normal CG and
tangential sweeps: 1e-5 relative change per iteration). Times are the fastest of 15 runs on a
machine shared with other jobs: the load average at the start of each case is in its note.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from harness import Row, measure, timed_row

from rail_env.contact import Material, solve_normal, solve_tangential
from rail_env.contact.batch import contact_batch, fastsim_batch
from rail_env.contact.fastsim import fastsim_kernel
from rail_env.contact.hertz import hertz_kernel
from rail_env.contact.kalker import kalker_coefficients
from rail_env.contact.wheelset import wheelset_contact

M = Material()
V = 200 / 3.6
TOL_T = 1e-5


def _case(y, load, grid, side):
    w = wheelset_contact(y, wheel_load=load, grid_size=grid)[side]
    p = max(w.patches, key=lambda q: q.normal_force)
    return p.geometry, p.normal.force


def _solve(geo, F, *, method="cg", prev=None, scale=1.0):
    n = solve_normal(geo.gap, geo.dx, geo.dy, M, force=F * scale, method=method,
                     initial=None if prev is None else prev[0].pressure)
    cr = tuple(c * scale for c in geo.creepage)
    t = solve_tangential(n, creepage=cr, mu=0.3, velocity=V, material=M, x=geo.x, y=geo.y,
                         previous=None if prev is None else prev[1], tol=TOL_T)
    return n, t


def _rows_for(name, geo, F, budget_cold, budget_warm, gs_repeat):
    rows = []
    ref = _solve(geo, F)
    n, t = ref
    size = f"grid {geo.gap.shape[0]}×{geo.gap.shape[1]}, {int(n.contact.sum())} in contact"
    load = os.getloadavg()[0]
    cold = timed_row(f"{name}: normal + tangential, cold", lambda: _solve(geo, F), repeat=15,
                     budget=budget_cold,
                     note=f"{size}; CG {n.iterations} it, GS sweeps {t.iterations}; load avg {load:.1f}")
    rows.append(cold)
    warm_it = _solve(geo, F, prev=ref, scale=1.001)
    load = os.getloadavg()[0]
    rows.append(timed_row(f"{name}: normal + tangential, warm step", lambda: _solve(geo, F, prev=ref, scale=1.001),
                          repeat=15, budget=budget_warm,
                          note=f"CG {warm_it[0].iterations} it, GS sweeps {warm_it[1].iterations}; load avg {load:.1f}"))
    nrm = lambda: solve_normal(geo.gap, geo.dx, geo.dy, M, force=F)  # noqa: E731
    rows.append(timed_row(f"{name}: normal alone, cold", nrm, repeat=15))
    tng = lambda: solve_tangential(n, creepage=geo.creepage, mu=0.3, velocity=V, material=M,  # noqa: E731
                                   x=geo.x, y=geo.y, tol=TOL_T)
    rows.append(timed_row(f"{name}: tangential alone, cold", tng, repeat=15))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        gs = _solve(geo, F, method="gauss_seidel")
        med, lo, hi = measure(lambda: _solve(geo, F, method="gauss_seidel"), repeat=gs_repeat, warmup=0)
    dp = abs(gs[0].pmax / n.pmax - 1)
    df = np.abs(gs[1].force - t.force).max() / np.abs(t.force).max()
    dP = abs(gs[1].power / t.power - 1) if t.power > 0 else 0.0
    rows.append(Row(f"{name}: paper's Gauss–Seidel (eq. 38–39) + tangential", med, lo, hi,
                    budget="fast ≥ 20× faster, same result within 0.5 %", ratio=lo / cold.min_s,
                    note=f"ratio of the fastest runs (the shared machine's load makes medians noisy); "
                         f"{gs[0].iterations} GS sweeps; Δpmax {dp:.2%}, ΔF {df:.2%}, ΔP {dP:.2%}"))
    return rows


def run() -> list[Row]:
    # compile everything once on a small case
    _solve(*_case(0.0, 50e3, 1.5e-3, "right"))
    rows = []
    geo, F = _case(0.0, 50e3, 0.75e-3, "right")
    rows += _rows_for("centred S1002/UIC60 0.75 mm", geo, F, "≤ 2 ms", "≤ 0.5 ms", 3)
    geo, F = _case(0.003, 10e3, 0.2e-3, "left")
    rows += _rows_for("Manchester-style y = 3 mm, 10 kN, 0.2 mm", geo, F, "≤ 5 ms", "", 1)

    # kernels called by the dynamics
    C11, C22, C23, _ = kalker_coefficients(1.3, M.nu)
    rows.append(timed_row("hertz_kernel (one call, from Python)", lambda: hertz_kernel(1.09, 1.67, 5e4, M.E_star),
                          repeat=20, number=2000, note="includes the Python→numba call (~0.3 µs)"))
    rows.append(timed_row("fastsim_kernel 10×10 (one call, from Python)",
                          lambda: fastsim_kernel(5e-3, 4e-3, 1e-3, 1e-3, 0.1, 5e4, 0.3, M.G, C11, C22, C23, 10, 10, V),
                          repeat=20, number=500))
    # batched throughput: N = 64 environments × 8 wheels
    rng = np.random.default_rng(0)
    shape = (64, 8)
    A = np.full(shape, 1.09)
    B = rng.uniform(1.2, 3.0, shape)
    Fn = rng.uniform(30e3, 70e3, shape)
    cr = np.stack([rng.normal(0, 1e-3, shape), rng.normal(0, 1e-3, shape), rng.normal(0, 0.2, shape)], -1)
    for par in (False, True):
        f = lambda par=par: fastsim_batch(A, B, Fn, cr, mu=0.3, velocity=V, material=M, parallel=par)
        f()
        med, lo, hi = measure(f, repeat=15)
        rows.append(Row(f"fastsim_batch 64×8 contacts, {'parallel (2 threads)' if par else 'serial'}", med, lo, hi,
                        note=f"{512 / med:,.0f} contacts/s"))
    geo, F = _case(0.0, 50e3, 0.75e-3, "right")
    K = 8
    gap = np.stack([geo.gap] * K)
    Fk = F * np.linspace(0.9, 1.1, K)
    crk = np.tile(geo.creepage, (K, 1))
    for par in (False, True):
        f = lambda par=par: contact_batch(gap, geo.dx, geo.dy, Fk, crk, mu=0.3, velocity=V, material=M,
                                          x=geo.x, y=geo.y, parallel=par)
        prev = f()
        med, lo, hi = measure(f, repeat=5)
        g = lambda par=par: contact_batch(gap, geo.dx, geo.dy, Fk * 1.001, crk * 1.001, mu=0.3, velocity=V,
                                          material=M, x=geo.x, y=geo.y, previous=prev, parallel=par)
        wmed, _, _ = measure(g, repeat=5)
        rows.append(Row(f"contact_batch 8 centred patches (full solvers), {'parallel' if par else 'serial'}",
                        med, lo, hi, note=f"{K / med:,.0f} contacts/s cold, {K / wmed:,.0f} warm"))
    return rows


if __name__ == "__main__":  # pragma: no cover
    for r in run():
        print(r)
