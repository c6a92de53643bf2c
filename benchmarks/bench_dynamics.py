"""Vehicle–track dynamics: simulated seconds per wall second (docs/architecture.md §4: rigid coach, fast
contact, single env ≥ 100 simulated s per wall s per core).

Cases: one coach, fast contact (the default hybrid creep law — Polach on the tread, FASTSIM on
the flange —, Polach alone, and FASTSIM 10×10) at rail_env.mbs's default step 0.5 ms and at the
environment's 1 ms; N = 64 coaches batched (parallel over the batch, both steps); one coach with
contact="detailed" (the detailed solver evaluated every 10 ms on the fast trajectory). All in
the passive hunting limit cycle at 410 km/h (flange contact), the hardest case.
"""

from __future__ import annotations

from harness import Row, timed_row

from rail_env.mbs.dynamics import step
from rail_env.mbs.model import build_model, static_state
from rail_env.mbs.parameters import passive_hunting_parameters

SPEED = 410 / 3.6


def _case(n, dt, creep="hybrid", contact="fast", sim=1.0, repeat=5):
    m = build_model(passive_hunting_parameters(), dt=dt, creep=creep, contact=contact)
    s = static_state(m, n, speed=SPEED, lateral=5e-3)
    step(m, s, n_sub=int(round(0.5 / dt)) if contact == "fast" else 10)  # into the limit cycle
    n_sub = int(round(sim / dt))
    if contact == "detailed":
        n_sub = int(round(0.01 / dt))
        sim = 0.01

    def run():
        step(m, s, n_sub=n_sub)

    row = timed_row(f"{n} coach(es), {contact}/{creep}, dt = {dt * 1e3:.2f} ms, {sim:g} s simulated", run,
                    repeat=repeat, warmup=1, budget="≥ 100 sim-s/wall-s per core (1 coach, fast)")
    row.ratio = n * sim / row.median_s
    row.note = f"{row.ratio:.1f} coach-seconds per wall second; {row.median_s / (n * sim / dt * 4) * 1e6:.2f} µs per RHS"
    return row


def run() -> list[Row]:
    return [
        _case(1, 5e-4),
        _case(1, 1e-3),
        _case(1, 5e-4, creep="polach"),
        _case(1, 5e-4, creep="fastsim"),
        _case(64, 5e-4, sim=0.2, repeat=3),
        _case(64, 1e-3, sim=0.2, repeat=3),
        _case(1, 5e-4, contact="detailed", repeat=3),
    ]


if __name__ == "__main__":
    for r in run():
        print(r)
