"""Rigid against elastic: the passive coach hunting at 410 km/h (paper §3.2, Fig. 15).

Runs `rail_env.simulate` three times on the same coach: the paper's rigid model (rigid
wheelsets on the simple track), elastic wheelsets on the simple track (`wheelsets="elastic"`:
modes to 500 Hz plus the static correction), and the paper's elastic model (`model="elastic"`:
elastic wheelsets on the elastic ring track). Prints the limit cycle of each, the wheels' and
rails' largest deformation at the contacts, and writes the phase portraits of the front
wheelset (lateral displacement against velocity) to ``elastic_wheelsets.png`` (or the path
given as the first argument).

    python examples/elastic_wheelsets.py [FIGURE] [--duration SECONDS]
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import rail_env  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("figure", nargs="?", default="elastic_wheelsets.png")
parser.add_argument("--duration", type=float, default=4.0, help="simulated time [s] (default 4)")
args = parser.parse_args()

runs = {name: rail_env.simulate("hunting", speed_kmh=410.0, duration=args.duration, **kw)
        for name, kw in (("rigid", {}), ("elastic wheelsets", {"wheelsets": "elastic"}),
                         ("elastic", {"model": "elastic"}))}
fig, ax = plt.subplots(figsize=(6, 4.5))
for name, res in runs.items():
    late = res.t >= res.t[-1] / 2  # the limit cycle, after the start transient
    print(f"{name}: amplitude {1e3 * res.hunting_amplitude:.2f} mm, frequency {res.hunting_frequency:.2f} Hz, "
          f"{res.t[-1]:.1f} s in {res.wall_time:.2f} s")
    ax.plot(1e3 * res.wheelset_lateral[late, 0], res.wheelset_lateral_velocity[late, 0], lw=0.8, label=name)
w, r = runs["elastic"].wheel_deformation, runs["elastic"].rail_deformation
print(f"elastic: largest wheel deformation at the contact, lateral {1e3 * abs(w[..., 1]).max():.2f} mm, "
      f"vertical {1e3 * abs(w[..., 2]).max():.3f} mm; rail under the wheel, lateral {1e3 * abs(r[..., 1]).max():.2f} mm, "
      f"vertical {1e3 * abs(r[..., 2]).max():.3f} mm")
ax.set(xlabel="lateral displacement of wheelset 1 [mm]", ylabel="lateral velocity [m/s]",
       title="passive coach at 410 km/h: rigid and elastic models")
ax.legend()
fig.tight_layout()
fig.savefig(args.figure, dpi=120)
print(f"figure: {args.figure}")
