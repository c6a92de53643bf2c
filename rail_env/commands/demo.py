"""``rail-env demo``: a short passive hunting run, written as a rerun recording and a PNG.

The coach of RailEnv/Hunting-v0 at 410 km/h with zero actuator commands (the passive coach),
kicked laterally at the start; within about a second it settles into the hunting limit cycle.
Writes ``DIR/demo.rrd`` (open with ``rerun DIR/demo.rrd``) and ``DIR/demo.png``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rail_env import units
from rail_env._validation import in_range


CONTROL_HZ = 200.0


def _lateral_velocity(plant):
    """(4,) wheelset lateral velocities of member 0 [m/s], or None if the plant has none."""
    f = getattr(plant, "wheelset_lateral_velocity", None)
    return None if f is None else f()[0].copy()


def add_arguments(parser) -> None:
    parser.add_argument("--out", default="out", help="output directory (default: out)")
    parser.add_argument("--duration", type=units.argument("s"), default=3.0, help="simulated time [s] (default 3)")
    parser.add_argument("--speed", type=units.argument("km/h"), default=410.0, help="running speed [km/h] (default 410)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the initial disturbance")
    parser.add_argument("--contact", default="fast", choices=["fast", "detailed"],
                        help="wheel-rail contact model (default fast)")


def run(args) -> int:
    import gymnasium as gym

    import rail_env  # noqa: F401  (registers the ids)
    from rail_env.viz.recording import RerunRecorder
    from rail_env.viz.demo_figure import demo_figure

    duration = in_range("--duration", args.duration, 0.0, 600.0, low_open=True)
    out = Path(args.out)
    # 200 Hz: a passive run has no controller; the finer sampling draws a smooth phase portrait
    env = gym.make("RailEnv/Hunting-v0", speed_kmh=args.speed, contact=args.contact,
                   control_hz=CONTROL_HZ, max_episode_steps=10**9)
    plant = env.unwrapped.batch.plant
    steps = max(1, round(duration * env.unwrapped.config.control_hz))
    # the time series at 200 Hz, the contact fields at 50 Hz: smooth to watch, and a quarter of
    # the fields' logging time, which is most of the demo's
    env = RerunRecorder(env, out / "demo.rrd", fields="front", field_every=4)
    _, info = env.reset(seed=args.seed)
    keys = ("sim_time", "wheelset_lateral", "total_frictional_power", "y_over_q")
    hist = {k: [info[k]] for k in keys}
    velocity = [_lateral_velocity(plant)]
    end = "time limit"
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(np.zeros(env.action_space.shape))
        for k in keys:
            hist[k].append(info[k])
        velocity.append(_lateral_velocity(plant))
        if terminated:
            end = "diverged" if info["diverged"] else "derailed"
            break
    env.close()
    h = {k: np.asarray(v) for k, v in hist.items()}
    v = None if velocity[0] is None else np.asarray(velocity)
    png = demo_figure(h["sim_time"], h["wheelset_lateral"], h["total_frictional_power"], h["y_over_q"],
                      out / "demo.png", lateral_velocity=v,
                      title=f"passive coach at {args.speed:g} km/h, {args.contact} contact")
    y = h["wheelset_lateral"][:, 0]
    late = y[len(y) // 2:]
    print(f"simulated {h['sim_time'][-1]:.2f} s ({end}); front wheelset lateral amplitude in the "
          f"second half {0.5e3 * (late.max() - late.min()):.2f} mm; mean frictional power "
          f"{1e-3 * h['total_frictional_power'].mean():.2f} kW")
    print(f"wrote {out / 'demo.rrd'} (view: rerun {out / 'demo.rrd'}) and {png}")
    return 0
