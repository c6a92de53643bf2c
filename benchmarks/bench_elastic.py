"""The elastic models (issue #16): elastic wheelsets on the simple track, rigid wheelsets on the
elastic ring track, and the full elastic model (both) — `simulate` end to end against the rigid
coach's in the same rounds, where the time of a right-hand side goes (per body and element), and
the detailed contact.

Case: the passive coach hunting at 410 km/h (flange contact), fast contact, dt = 0.5 ms; elastic
wheelsets with the default 15 modes to 500 Hz, the ring track with its block modes below 637 Hz
(the integrator sub-divides the step for the creep damping on the modes' apparent mass at the
contacts, `model._creep_rate`: two sub-steps with elastic wheelsets, three with the ring track).
The budget of the full elastic model (docs/architecture.md §4) is ≥ 1× real time with fast
contact and ≥ 0.2× with detailed contact.
"""

from __future__ import annotations

import os
import time

import numpy as np

from harness import Row

from rail_env.mbs.simulation import simulate


def _load() -> str:
    return f"load avg {os.getloadavg()[0]:.1f}"


def _stage_rows(m, label="elastic wheelsets") -> list[Row]:
    """Time per stage of the model's right-hand side (`stage_timing`), on its limit cycle."""
    import stage_timing

    from rail_env.mbs.dynamics import step
    from rail_env.mbs.model import static_state

    s = static_state(m, 1, speed=410 / 3.6, lateral=5e-3)
    step(m, s, n_sub=2000)
    t = stage_timing.measure(m, s)
    total = t["right-hand side (all of them)"]
    load = _load()
    return [Row(f"{label}, stage: {name}" + (" (one evaluation)" if name != "RK4 step with monitors" else ""),
                sec, sec, sec, ratio=sec / total, note=f"ratio = share of one right-hand side; {load}")
            for name, sec in t.items() if m.elastic_track is not None or "ring track" not in name]


def _detailed_rows() -> list[Row]:
    """contact="detailed" on elastic wheelsets (multirate, a solve every 2 ms), 0.5 s of the 410 km/h
    hunting run, interleaved with the rigid coach's detailed run."""
    kw = dict(duration=0.5, contact="detailed", output_interval=5e-3)
    simulate("hunting", wheelsets="elastic", **{**kw, "duration": 0.05})  # compile, warm the element
    el, rg = [], []
    for _ in range(3):
        el.append(simulate("hunting", wheelsets="elastic", **kw).wall_time)
        rg.append(simulate("hunting", **kw).wall_time)
    el, rg = np.array(el), np.array(rg)
    return [Row("simulate('hunting', 0.5 s, wheelsets='elastic', contact='detailed'), a solve every 2 ms",
                float(np.median(el)), float(el.min()), float(el.max()), budget="full elastic, detailed: ≥ 0.2× real time",
                ratio=0.5 / float(np.median(el)),
                note=f"ratio = simulated / wall time (the integration loop); the rigid coach's detailed run "
                     f"{0.5 / float(np.median(rg)):.2f}× in the same rounds; {_load()}")]


def _ring_rows() -> list[Row]:
    """The elastic ring track: the full elastic model and rigid wheelsets on the ring, 3 s of the
    410 km/h hunting run end to end, interleaved with the rigid coach; the full model's stages;
    its detailed contact (0.2 s, a solve every 2 ms)."""
    full = dict(model="elastic")
    ring = dict(track_model="elastic")
    for kw in (full, ring):
        simulate("hunting", duration=0.2, **kw)  # compile, build the bases
    t = {"full": [], "ring": [], "rigid": []}
    for _ in range(3):
        for key, kw in (("full", full), ("ring", ring), ("rigid", {})):
            t0 = time.perf_counter()
            res = simulate("hunting", duration=3.0, **kw)
            t[key].append(time.perf_counter() - t0)
            if key == "full":
                m = res.info["model"]
    med = {k: float(np.median(v)) for k, v in t.items()}
    rows = []
    for key, name in (("full", "model='elastic' (elastic wheelsets on the ring track)"),
                      ("ring", "track_model='elastic' (rigid wheelsets on the ring track)")):
        rows.append(Row(f"simulate('hunting', duration=3, {name}), n_q = {m.n_q}"
                        + (f" ({m.elastic_track.n_modes} track modes)" if key == "full" else "") + ", end to end",
                        med[key], float(min(t[key])), float(max(t[key])), budget="full elastic model ≥ 1× real time",
                        ratio=3.0 / med[key],
                        note=f"ratio = simulated / wall time; the rigid coach in the same rounds "
                             f"{3.0 / med['rigid']:.1f}×; {_load()}"))
    rows += _stage_rows(m, "full elastic model")
    kw = dict(duration=0.2, contact="detailed", output_interval=5e-3, model="elastic")
    simulate("hunting", **{**kw, "duration": 0.02})
    det = [simulate("hunting", **kw).wall_time for _ in range(2)]
    rows.append(Row("simulate('hunting', 0.2 s, model='elastic', contact='detailed'), a solve every 2 ms",
                    float(np.median(det)), float(min(det)), float(max(det)),
                    budget="full elastic, detailed: ≥ 0.2× real time", ratio=0.2 / float(np.median(det)),
                    note=f"ratio = simulated / wall time (the integration loop); {_load()}"))
    return rows


def run() -> list[Row]:
    simulate("hunting", duration=0.5, wheelsets="elastic")  # compile, build the basis
    simulate("hunting", duration=0.5)
    el, rg = [], []
    for _ in range(5):  # interleaved: the machine's speed drifts between rounds
        t0 = time.perf_counter()
        res = simulate("hunting", duration=6.0, wheelsets="elastic")
        el.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        simulate("hunting", duration=6.0)
        rg.append(time.perf_counter() - t0)
    el, rg = np.array(el), np.array(rg)
    m = res.info["model"]
    n_rhs = 6.0 / m.dt * 4 * 2  # RK4 stages, the step halved at 410 km/h
    return [*_stage_rows(m), *_detailed_rows(), *_ring_rows(), Row(f"simulate('hunting', duration=6, wheelsets='elastic'), {m.elastic_wheelset.n_modes} modes per "
                f"wheelset, n_q = {m.n_q}, end to end", float(np.median(el)), float(el.min()), float(el.max()),
                budget="full elastic model ≥ 1× real time", ratio=6.0 / float(np.median(el)),
                note=f"ratio = simulated / wall time; the rigid coach's simulate in the same rounds "
                     f"{6.0 / float(np.median(rg)):.1f}× (elastic / rigid wall time "
                     f"{float(np.median(el)) / float(np.median(rg)):.2f}); ≈ {float(np.median(el)) / n_rhs * 1e6:.2f} µs "
                     f"per RHS; {_load()}")]


if __name__ == "__main__":
    for r in run():
        print(r)
