"""The compiled detailed contact (issue #14, docs/architecture.md §4): `wheelset_contact` from Python, the
Manchester-benchmark-style sweep, the public Hertz-with-spin solver pair, and the batched detailed
element warm-started along a hunting trajectory.

References in the same process, so the host's speed (which moves 2–4× between days here) cancels:
- the element against the same wheels solved one patch at a time through the public API
  (`contact_patches` + `solve_normal` + `solve_tangential`, the path `wheel_rail_detailed` took
  before the element): the ratio is the speed-up;
- the sweep against CONTACT's 1.5 s for one wheel (the field's reference code, measured on this
  machine when the issue was filed; it is not installed here), ratio = 1.5 s / sweep.
Every note gives the load average at the start of the case.
"""

from __future__ import annotations

import os
import time

import numpy as np

from harness import Row, measure, timed_row

from rail_env.contact import Material, solve_normal, solve_tangential, wheelset_contact
from rail_env.contact.element import DetailedElement

M = Material()
CONTACT_SWEEP_S = 1.5  #: CONTACT, 21 shifts of one wheel at 0.2 mm (issue #14, this machine)
SHIFTS = np.arange(0.0, 10.01, 0.5) * 1e-3


def _load() -> str:
    return f"load avg {os.getloadavg()[0]:.1f}"


def _sweep():
    return [wheelset_contact(-y, yaw=0.0, wheel_load=10e3, mu=0.3, grid_size=0.2e-3) for y in SHIFTS]


def _hertz_pair():
    """19 × 15 elements of 0.75 mm, 60 kN, creepage (1e-3, 1e-3, 0.1 1/m): an S1002/UIC60-size
    Hertz patch with spin (issue #14)."""
    dx = 0.75e-3
    x = (np.arange(19) - 9) * dx
    y = (np.arange(15) - 7) * dx
    gap = 1.09 * x[:, None] ** 2 + 1.67 * y[None, :] ** 2
    return lambda: solve_tangential(solve_normal(gap, dx, dx, M, force=60e3), creepage=(1e-3, 1e-3, 0.1),
                                    mu=0.3, velocity=200 / 3.6, material=M)


def _hunting_trajectory(steps: int = 200):
    """Poses and velocities of the passive coach's wheelsets over ``steps`` steps of 0.5 ms on
    its 410 km/h limit cycle (fast model)."""
    from rail_env.mbs import dynamics
    from rail_env.mbs.forces.wheel_rail_detailed import pose_velocity
    from rail_env.mbs.model import build_model, static_state
    from rail_env.mbs.parameters import VehicleParameters

    m = build_model(VehicleParameters(yaw_dampers=False), contact="fast", dt=5e-4)
    s = static_state(m, 1, speed=410 / 3.6, lateral=np.full((1, 4), 0.004))
    out = dynamics.StepOutput.allocate(m, 1)
    dynamics.step(m, s, None, 2000, out)  # 1 s: onto the limit cycle
    poses, vels = [], []
    for _ in range(steps):
        dynamics.step(m, s, None, 1, out)
        p, v = pose_velocity(m, s.y, s.speed)
        poses.append(p)
        vels.append(v)
    return m, np.array(poses), np.array(vels)


def _public_api_coach(track, pose, vel):
    """The same 8 wheels one patch at a time through the public Python API (the reference)."""
    from rail_env.contact.gap import WheelsetVelocity, contact_patches
    from rail_env.contact.geometry import WheelsetPose

    for i in range(pose.shape[1]):
        p = WheelsetPose(*pose[0, i, 0])  # a rigid wheelset: both wheels' frames are the axle's
        w = vel[0, i, 0]
        v = WheelsetVelocity(V=w[0], y_dot=w[1], z_dot=w[2], roll_rate=w[3], yaw_rate=w[4], chi_dot=w[5])
        for side in (0, 1):
            for g in contact_patches(track, p, side, velocity=v):
                if g.approach > 0:
                    n = solve_normal(g.gap, g.dx, g.dy, M, approach=g.approach)
                    solve_tangential(n, creepage=g.creepage, mu=0.3, velocity=v.V, material=M, x=g.x, y=g.y)


def run() -> list[Row]:
    rows = []
    wheelset_contact(0.0)  # compile
    r = wheelset_contact(0.0)
    w = r["right"]
    rows.append(timed_row("wheelset_contact, centred, 50 kN, 0.75 mm, free rolling, from Python",
                          lambda: wheelset_contact(0.0), repeat=30, budget="≤ 3 ms",
                          note=f"equilibrium {w.equilibrium_iterations} it, free rolling {w.rolling_iterations} it; "
                               f"{_load()}"))
    r3 = wheelset_contact(0.003, yaw=0.002)
    rows.append(timed_row("wheelset_contact, y = 3 mm, yaw 2 mrad, 50 kN, 0.75 mm", lambda: wheelset_contact(0.003, yaw=0.002),
                          repeat=30, note=f"equilibrium {r3['left'].equilibrium_iterations} it, free rolling "
                                          f"{r3['left'].rolling_iterations} it; {_load()}"))
    _sweep()
    load = _load()
    t0 = time.perf_counter()
    res = _sweep()
    med, lo, hi = measure(_sweep, repeat=3, warmup=0)
    ok = all(wc.converged for rr in res for wc in rr.values())
    two = sum(1 for rr in res for wc in rr.values() if wc.two_point)
    _ = t0
    rows.append(Row("Manchester-style sweep: 21 shifts 0…10 mm, 10 kN, 0.2 mm, both wheels, free rolling",
                    med, lo, hi, budget="≤ 0.5 s (3× CONTACT's 1.5 s for one wheel)", ratio=CONTACT_SWEEP_S / med,
                    note=f"ratio = CONTACT 1.5 s / sweep; all converged: {ok}; {two} two-point wheels; {load}"))
    pair = _hertz_pair()
    pair()
    rows.append(timed_row("solve_normal + solve_tangential, Hertz 19×15 at 0.75 mm, 60 kN, spin 0.1 1/m, cold",
                          pair, repeat=30, budget="≤ 2 ms", note=_load()))

    # the batched element on a hunting trajectory (0.5 ms steps), one coach, numba's threads
    m, P, V = _hunting_trajectory()
    track = m.contact_geometry.track
    el = DetailedElement(1, track=track, material=M)
    el.evaluate(P[0], V[0], 0.3)
    load = _load()
    times = []
    its = []
    for k in range(1, P.shape[0]):
        t0 = time.perf_counter()
        o = el.evaluate(P[k], V[k], 0.3)
        times.append(time.perf_counter() - t0)
        its.append(o.iterations.sum(axis=(0, 1, 2)))
    times = np.array(times)
    its = np.mean(its, axis=0)
    conv = bool(o.converged.all())
    ref_med, ref_lo, _ = measure(lambda: _public_api_coach(track, P[-1], V[-1]), repeat=5, warmup=1)
    rows.append(Row("detailed element, 1 coach (8 wheels), warm across 0.5 ms steps of the 410 km/h limit cycle",
                    float(np.median(times)), float(times.min()), float(times.max()),
                    budget="≤ 1 ms per coach step (2 threads)", ratio=ref_med / float(np.median(times)),
                    note=f"{P.shape[0] - 1} steps; mean per step {its[0]:.0f} CG it, {its[1]:.0f} GS sweeps (8 wheels); "
                         f"converged {conv}; ratio = the public API one patch at a time "
                         f"({ref_med * 1e3:.1f} ms) / element; {load}"))

    def cold():
        el.reset()
        el.evaluate(P[-1], V[-1], 0.3)

    load = _load()
    rows.append(timed_row("detailed element, 1 coach (8 wheels), cold", cold, repeat=20, budget="≤ 4 ms",
                          note=load))
    el64 = DetailedElement(64, track=track, material=M)
    P64 = np.repeat(P[:, :1], 64, axis=1).reshape(P.shape[0], 64, 4, 4) + 0.0
    V64 = np.repeat(V[:, :1], 64, axis=1).reshape(V.shape[0], 64, 4, 6) + 0.0
    el64.evaluate(P64[0], V64[0], 0.3)
    load = _load()
    t64 = []
    for k in range(1, 21):
        t0 = time.perf_counter()
        el64.evaluate(P64[k], V64[k], 0.3)
        t64.append(time.perf_counter() - t0)
    t64 = np.array(t64)
    rows.append(Row("detailed element, 64 coaches (512 wheels), warm", float(np.median(t64)), float(t64.min()),
                    float(t64.max()), note=f"{np.median(t64) / 64 * 1e3:.2f} ms per coach step; {load}"))
    return rows


if __name__ == "__main__":  # pragma: no cover
    for row in run():
        print(row)
