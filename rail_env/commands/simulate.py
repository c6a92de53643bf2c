"""``rail-env simulate``: run a vehicle–track scenario and plot it.

    rail-env simulate --scenario hunting --speed 410 --plot hunting.png
    rail-env simulate --scenario hunting --speed 410 --wheelsets elastic
    rail-env simulate --scenario centred --speed 200 --wheelsets elastic --track elastic
"""

from __future__ import annotations

from rail_env import units


def add_arguments(parser) -> None:
    parser.add_argument("--scenario", default="hunting", choices=["centred", "hunting", "run_down"],
                        help="scenario (default: hunting)")
    parser.add_argument("--speed", type=units.argument("km/h"), default=410.0, help="running speed [km/h] (default 410)")
    parser.add_argument("--duration", type=units.argument("s"), default=3.0, help="simulated time [s] (default 3)")
    parser.add_argument("--contact", default="fast", choices=["fast", "detailed"], help="wheel-rail contact model")
    parser.add_argument("--wheelsets", default="rigid", choices=["rigid", "elastic"],
                        help="rigid or elastic wheelsets (modes to 500 Hz with the static correction)")
    parser.add_argument("--track", default="simple", choices=["simple", "elastic"],
                        help="the simple track bodies of paper Fig. 6 or the elastic ring track (rail and sleeper "
                             "modes with the static correction); elastic wheelsets on the elastic track are the "
                             "paper's elastic model")
    parser.add_argument("--kick", type=units.argument("mm"), default=5.0, help="initial lateral kick of the wheelsets [mm]")
    parser.add_argument("--yaw-dampers", action="store_true",
                        help="fit the reference yaw dampers (default for hunting: none, the passive hunting coach)")
    parser.add_argument("--plot", metavar="FILE", help="write the phase portrait, time history and pressure figure")


def run(args) -> int:
    import rail_env
    from rail_env.mbs.parameters import VehicleParameters, passive_hunting_parameters
    from rail_env.units import from_si, to_si
    from rail_env.viz.simulation_figures import plot_simulation

    params = VehicleParameters() if (args.yaw_dampers or args.scenario == "centred") else passive_hunting_parameters()
    options = {"parameters": params, "kick": to_si(args.kick, "mm"), "wheelsets": args.wheelsets,
               "track_model": args.track}
    if args.contact == "detailed":
        options["output_interval"] = 0.01  # the detailed solver runs at every output sample
    res = rail_env.simulate(args.scenario, speed_kmh=args.speed, duration=args.duration, contact=args.contact,
                            **options)
    print(f"{args.scenario} at {args.speed:.0f} km/h, {res.t[-1]:.2f} s simulated in {res.wall_time:.1f} s "
          f"(dt = {res.dt * 1e3:.2f} ms, contact = {args.contact})")
    print(f"  hunting amplitude (wheelset 1, last second): {from_si(res.hunting_amplitude, 'mm'):.2f} mm, "
          f"frequency {res.hunting_frequency:.2f} Hz")
    print(f"  max |y| wheelset 1: {from_si(abs(res.wheelset_lateral[:, 0]).max(), 'mm'):.2f} mm, "
          f"mean frictional power {res.total_frictional_power.mean() / 1e3:.1f} kW, max Y/Q {res.y_over_q.max():.2f}")
    if res.wheel_deformation is not None:
        w = from_si(abs(res.wheel_deformation).max(axis=(0, 1, 2)), "mm")
        print(f"  elastic wheelsets: largest wheel deformation at the contact x/y/z {w[0]:.3f} / {w[1]:.3f} / "
              f"{w[2]:.3f} mm, largest modal energy {res.modal_energy.max():.1f} J")
    if res.rail_deformation is not None:
        r = from_si(abs(res.rail_deformation).max(axis=(0, 1, 2)), "mm")
        print(f"  elastic track: largest rail deformation under a wheel x/y/z {r[0]:.3f} / {r[1]:.3f} / {r[2]:.3f} mm, "
              f"largest track modal energy {res.track_energy.max():.1f} J")
    if res.derailed or res.diverged:
        print(f"  flagged: {res.reason}")
    if args.plot:
        print(f"  figure: {plot_simulation(res, args.plot, title=f'{args.scenario}, {args.speed:.0f} km/h')}")
    return 0
