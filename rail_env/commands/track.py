"""``rail-env track``: the elastic track — rail section properties and dispersion, rail waves
(paper Fig. 5), track receptance above and between sleepers, deflection under a moving load.

    rail-env track                                 # section properties and receptance peaks
    rail-env track --receptance --plot rec.png
    rail-env track --dispersion --plot disp.png
    rail-env track --waves --plot fig5.png
    rail-env track --moving-load 100 200 --plot moving.png
"""

from __future__ import annotations

import time

import numpy as np

from rail_env import units
from rail_env.units import from_si, to_si


def add_arguments(parser):
    what = parser.add_mutually_exclusive_group()
    what.add_argument("--receptance", action="store_true", help="track receptance (default)")
    what.add_argument("--dispersion", action="store_true", help="free-rail dispersion curves")
    what.add_argument("--waves", action="store_true", help="rail cross-section waves at 2.4 m (Fig. 5)")
    what.add_argument("--moving-load", metavar="KMH", type=units.argument("km/h"), nargs="+",
                      help="a 100 kN load per rail moving at these speeds [km/h]")
    parser.add_argument("--plot", metavar="FILE", help="figure to write (.png, .pdf, .svg)")
    parser.add_argument("--element-size", metavar="MM", type=units.argument("mm"), default=6.0,
                        help="cross-section element size [mm] (default 6)")
    parser.add_argument("--max-frequency", metavar="HZ", type=units.argument("Hz"), default=3000.0,
                        help="rail-mode frequency limit [Hz] (default 3000)")


def _track(args):
    from rail_env.mbs.track import ElasticTrackParameters, elastic_track

    p = ElasticTrackParameters(element_size=to_si(args.element_size, "mm"), max_frequency=args.max_frequency)
    t0 = time.perf_counter()
    track = elastic_track(p)
    print(f"basis: {track.n_rail_modes} modes per rail, {track.n_dof} coordinates, "
          f"{len(track.block_ptr) - 1} blocks, built in {time.perf_counter() - t0:.1f} s")
    return track


def _section_report(section) -> None:
    print(f"section: A = {from_si(section.area, 'cm2'):.2f} cm², "
          f"I_vertical = {from_si(section.second_moment_vertical, 'cm4'):.1f} cm⁴, "
          f"I_lateral = {from_si(section.second_moment_lateral, 'cm4'):.1f} cm⁴, "
          f"J = {from_si(section.torsion_constant, 'cm4'):.1f} cm⁴")
    yc, zc = from_si(section.centroid, "mm")
    ys, zs = from_si(section.shear_centre, "mm")
    print(f"         centroid (y, z) = ({yc:.1f}, {zc:.1f}) mm, shear centre = ({ys:.1f}, {zs:.1f}) mm "
          f"(z from the crown); {section.mesh.n_nodes} nodes")


def run(args) -> int:
    from rail_env.fem.waveguide import rail_section
    from rail_env.viz import track_figures as tf

    if args.dispersion or args.waves:
        section = rail_section(element_size=to_si(args.element_size, "mm"))
        _section_report(section)
        if args.plot:
            fig = tf.dispersion_figure if args.dispersion else tf.rail_waves_figure
            print(f"wrote {fig(args.plot, section)}")
        else:
            for kappa in (0.0, 2 * np.pi / 2.4, 2 * np.pi / 1.2):
                print(f"κ = {kappa:5.2f} rad/m: " + ", ".join(f"{f:.0f}" for f in section.frequencies(kappa, 8)) + " Hz")
        return 0
    track = _track(args)
    _section_report(track.modes.section)
    if args.moving_load:
        results = []
        for kmh in args.moving_load:
            r = track.moving_load(to_si(kmh, "km/h"), duration=0.5, dt=1e-4)
            results.append(r)
            print(f"{kmh:.0f} km/h: deflection under the load {from_si(r.head[r.t > 0.25, 0, 2].mean(), 'mm'):.3f} mm, "
                  f"oscillation {r.dominant_frequency(0.25):.2f} Hz (v/Δx_S = {r.sleeper_passing_frequency:.2f} Hz)")
        if args.plot:
            print(f"wrote {tf.moving_load_figure(args.plot, results)}")
        return 0
    from rail_env.mbs.track import resonances

    f = np.arange(20.0, 2500.0, 5.0)
    half = 0.5 * track.parameters.sleeper_spacing
    for direction in ("vertical", "lateral"):
        for x, where in ((0.0, "above a sleeper"), (half, "between sleepers")):
            H = track.receptance(f, x, direction=direction)
            k0 = 1.0 / track.static_deflection(x, direction=direction)
            print(f"{direction:8s} {where:16s}: static {k0 / 1e6:6.1f} MN/m, peaks at "
                  + ", ".join(f"{fp:.0f}" for fp in resonances(f, H)) + " Hz")
    if args.plot:
        print(f"wrote {tf.receptance_figure(args.plot, track, f)}")
    return 0
