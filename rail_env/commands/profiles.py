"""``rail-env profiles``: draw S1002 and UIC60, and the wheelset on the inclined rails."""

from __future__ import annotations

from rail_env import units
from rail_env.units import to_si


def add_arguments(parser):
    parser.add_argument("--plot", metavar="FILE", required=True, help="figure to write (.png, .pdf, .svg)")
    parser.add_argument("--y", metavar="MM", type=units.argument("mm"), default=0.0,
                        help="lateral shift of the wheelset [mm], positive to the left (default 0)")
    parser.add_argument("--gauge", metavar="MM", type=units.argument("mm"), default=1435.0, help="track gauge [mm]")


def run(args) -> int:
    from rail_env.contact.geometry import Track
    from rail_env.viz.profile_figures import profiles_figure

    track = Track(gauge=to_si(args.gauge, "mm"))
    path = profiles_figure(args.plot, lateral_shift=to_si(args.y, "mm"), track=track)
    print(f"wrote {path}")
    return 0
