"""Vehicle–track dynamics: simulated seconds per wall second (docs/architecture.md §4: rigid coach, fast
contact, single env ≥ 100 simulated s per wall s per core).

Cases: one coach, fast contact (the default hybrid creep law — Polach on the tread, FASTSIM on
the flange —, Polach alone, and FASTSIM 10×10) at rail_env.mbs's default step 0.5 ms and at the
environment's 1 ms; N = 64 coaches batched (parallel over the batch, both steps); one coach with
contact="detailed" integrated (`rail_env.mbs.multirate`: a detailed solve every 1, 4 or 8 steps) at
410 km/h and 200 km/h. All in the passive hunting limit cycle at 410 km/h (flange contact), the
hardest case, unless said otherwise.

The multirate error: two 10 ms env steps from 8 phases of one hunting period (`PHASES`), the
multirate scheme against the detailed element solved at every RK stage (``detailed_every = 0``):
the difference of the wheelset lateral displacements and of the vertical wheel forces at the end
and of the total frictional power over the window, mean and largest over the phases.

`simulate` end to end, against the integrator alone over the same 6 s in the same rounds.

Time per stage of the fast step, from separately compiled calls of the same kernels
(`stage_timing`).
"""

from __future__ import annotations

import dataclasses
import os
import time

import numpy as np

from harness import Row, timed_row

from rail_env.mbs.dynamics import step
from rail_env.mbs.model import build_model, static_state
from rail_env.mbs.parameters import passive_hunting_parameters

SPEED = 410 / 3.6


def _load() -> str:
    return f"load avg {os.getloadavg()[0]:.1f}"


def _case(n, dt, creep="hybrid", contact="fast", sim=1.0, repeat=5, every=4, speed=SPEED):
    m = build_model(passive_hunting_parameters(), dt=dt, creep=creep, contact="fast")
    s = static_state(m, n, speed=speed, lateral=5e-3)
    step(m, s, n_sub=int(round(0.5 / dt)))  # into the limit cycle (fast)
    if contact == "detailed":
        m = dataclasses.replace(m, contact="detailed", detailed_every=every)
        step(m, s, n_sub=20)  # the first solves (compilation, warm starts)
    n_sub = int(round(sim / dt))

    def run():
        step(m, s, n_sub=n_sub)

    what = f"{contact}/{creep}" + (f", solved every {every} steps" if contact == "detailed" else "")
    at = "" if speed == SPEED else f" at {speed * 3.6:.0f} km/h"
    budget = "≥ 0.5× real time (2 threads)" if contact == "detailed" else "≥ 100 sim-s/wall-s per core (1 coach, fast)"
    row = timed_row(f"{n} coach(es), {what}, dt = {dt * 1e3:.2f} ms, {sim:g} s simulated{at}", run,
                    repeat=repeat, warmup=1, budget=budget)
    row.ratio = n * sim / row.median_s
    row.note = f"{row.ratio:.2f} coach-seconds per wall second; {row.median_s / (n * sim / dt * 4) * 1e6:.2f} µs per RHS; {_load()}"
    return row


#: start states of the multirate comparison: 8 phases over one hunting period (≈ 170 ms at
#: 5.9 Hz) after 1 s on the limit cycle [s]; each compared over two 10 ms env steps
PHASES = tuple(0.021 * k for k in range(8))
N_ENV_STEPS = 2


def multirate_errors(states=PHASES, rates=(1, 2, 4, 8)):
    """{rate: (lateral [m], vertical force [N], power [-]) (N_STATES, 3) per start state} against
    the stage-wise reference: the largest wheelset lateral deviation at the end, the largest
    vertical wheel-force deviation at the end instant, the relative error of the total frictional
    power averaged over the window."""
    m = build_model(passive_hunting_parameters(), dt=5e-4)
    s = static_state(m, 1, speed=SPEED, lateral=4e-3)
    step(m, s, n_sub=2000)
    lat = [m.dof_index(f"wheelset{k}", "y") for k in range(4)]
    err = {r: [] for r in rates}
    t_prev = 0.0
    for t in states:
        step(m, s, n_sub=int(round((t - t_prev) / m.dt)))
        t_prev = t
        res = {}
        for r in (0,) + tuple(rates):
            md = dataclasses.replace(m, contact="detailed", detailed_every=r)
            st = s.copy()
            st.extra = {}
            power = 0.0
            for _ in range(N_ENV_STEPS):
                o = step(md, st, n_sub=20)
                power += o.frictional_power[0].sum() / N_ENV_STEPS
            res[r] = (st.y[0, lat].copy(), o.contact_force[0, :, :, 2].copy(), power)
        y0, f0, p0 = res[0]
        for r in rates:
            y, f, p = res[r]
            err[r].append([np.abs(y - y0).max(), np.abs(f - f0).max(), abs(p / p0 - 1.0)])
    return {r: np.array(e) for r, e in err.items()}


def _multirate_rows() -> list[Row]:
    t0 = time.perf_counter()
    err = multirate_errors()
    wall = time.perf_counter() - t0
    rows = []
    for r, e in err.items():
        mx, mean = e.max(axis=0), e.mean(axis=0)
        rows.append(Row(f"multirate error, detailed solved every {r} step(s) ({r * 0.5:g} ms), "
                        f"{10 * N_ENV_STEPS} ms from {len(e)} phases of the limit cycle", wall / len(err), wall / len(err),
                        wall / len(err), budget="against every RK stage",
                        note=f"mean / largest over the phases: lateral {mean[0] * 1e6:.0f} / {mx[0] * 1e6:.0f} µm, "
                             f"vertical wheel force {mean[1] * 1e-3:.1f} / {mx[1] * 1e-3:.1f} kN, frictional power "
                             f"{mean[2] * 100:.1f} / {mx[2] * 100:.1f} %; time: the whole comparison / {len(err)}"))
    return rows


def _stage_rows() -> list[Row]:
    """Time per stage of the fast coach's step (`stage_timing`), each as a share of the RHS."""
    import stage_timing

    m = build_model(passive_hunting_parameters(), dt=5e-4)
    s = static_state(m, 1, speed=SPEED, lateral=5e-3)
    step(m, s, n_sub=2000)
    t = stage_timing.measure(m, s)
    total = t["right-hand side (all of them)"]
    load = _load()
    return [Row(f"stage: {name}" + (" (one evaluation)" if name != "RK4 step with monitors" else ""), sec, sec, sec,
                ratio=sec / total, note=f"ratio = share of one right-hand side; {load}") for name, sec in t.items()]


def _simulate_rows() -> list[Row]:
    """`simulate("hunting", duration=6)` end to end (building the model, the static state, the
    compiled recording loop, the result), interleaved with its reference: the integrator alone
    (`dynamics.step`) over the same 6 s of the same coach, in the same rounds."""
    from rail_env.mbs.simulation import simulate

    for oi in (1e-3, 5e-4):
        m = simulate("hunting", duration=0.5, output_interval=oi).info["model"]  # (compiles)
        ends, refs = [], []
        for _ in range(5):
            t0 = time.perf_counter()
            simulate("hunting", duration=6.0, output_interval=oi)
            ends.append(time.perf_counter() - t0)
            s = static_state(m, 1, speed=SPEED, lateral=5e-3)
            t0 = time.perf_counter()
            step(m, s, n_sub=int(round(6.0 / m.dt)))
            refs.append(time.perf_counter() - t0)
        ends, refs = np.array(ends), np.array(refs)
        med = float(np.median(ends))
        yield Row(f"simulate('hunting', duration=6), end to end, output every {oi * 1e3:g} ms, dt = 0.50 ms",
                  med, float(ends.min()), float(ends.max()), budget="≥ 100× real time", ratio=6.0 / med,
                  note=f"ratio = simulated / wall time; the integrator alone over the same 6 s "
                       f"{6.0 / float(np.median(refs)):.1f}× in the same rounds (simulate / it "
                       f"{med / float(np.median(refs)):.2f}); {_load()}")


def run() -> list[Row]:
    return [
        *_simulate_rows(),
        _case(1, 5e-4),
        _case(1, 1e-3),
        _case(1, 5e-4, creep="polach"),
        _case(1, 5e-4, creep="fastsim"),
        _case(64, 5e-4, sim=0.2, repeat=3),
        _case(64, 1e-3, sim=0.2, repeat=3),
        _case(1, 5e-4, contact="detailed", sim=0.1, repeat=3, every=4),
        _case(1, 5e-4, contact="detailed", sim=0.1, repeat=3, every=8),
        _case(1, 5e-4, contact="detailed", sim=0.1, repeat=3, every=4, speed=200 / 3.6),
        *_multirate_rows(),
        *_stage_rows(),
    ]


if __name__ == "__main__":
    for r in run():
        print(r)
