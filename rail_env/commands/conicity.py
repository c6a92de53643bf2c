"""``rail-env conicity``: rolling-radius-difference table and equivalent conicity (EN 15302)."""

from __future__ import annotations

import numpy as np

from rail_env import units
from rail_env.units import from_si, to_si


def add_arguments(parser):
    parser.add_argument("--gauge", metavar="MM", type=units.argument("mm"), default=1435.0, help="track gauge [mm] (default 1435)")
    parser.add_argument("--inclination", metavar="1/N", type=float, default=40.0,
                        help="rail inclination as N of 1:N (default 40)")
    parser.add_argument("--amplitudes", metavar="MM", type=units.argument("mm"), nargs="+", default=[1.0, 2.0, 3.0, 4.0],
                        help="lateral amplitudes for the equivalent conicity [mm] (default 1 2 3 4)")
    parser.add_argument("--max-y", metavar="MM", type=units.argument("mm"), default=10.0, help="end of the Δr table [mm]")


def run(args) -> int:
    from rail_env.contact.conicity import equivalent_conicity
    from rail_env.contact.table import contact_table

    if not args.inclination > 0:
        raise ValueError(f"--inclination: must be > 0, got {args.inclination}")
    gauge, incl = to_si(args.gauge, "mm"), 1.0 / args.inclination
    y_print = to_si(np.arange(0.0, args.max_y + 1e-9, 0.5), "mm")
    tab = contact_table(y_print, gauge=gauge, inclination=incl)
    print(f"S1002 / UIC60 1:{args.inclination:g}, gauge {args.gauge:g} mm, back-to-back 1360 mm, r0 = 460 mm")
    print(f"{'y [mm]':>7} {'Δr [mm]':>9} {'roll [mrad]':>11} {'r_L [mm]':>9} {'r_R [mm]':>9} "
          f"{'γ_L [°]':>7} {'γ_R [°]':>7}  contact")
    for k in range(len(tab)):
        two = "two-point " if (tab.two_point_left[k] or tab.two_point_right[k]) else ""
        flange = "flange" if max(tab.contact_angle_left[k], tab.contact_angle_right[k]) > np.radians(45) else ""
        print(f"{from_si(tab.y[k], 'mm'):7.1f} {from_si(tab.delta_r[k], 'mm'):9.4f} {tab.roll[k] * 1e3:11.4f} "
              f"{from_si(tab.rolling_radius_left[k], 'mm'):9.3f} {from_si(tab.rolling_radius_right[k], 'mm'):9.3f} "
              f"{np.degrees(tab.contact_angle_left[k]):7.2f} {np.degrees(tab.contact_angle_right[k]):7.2f}  {two}{flange}")
    amax = max(args.amplitudes)
    fine = contact_table(to_si(np.arange(0.0, amax + 0.0251, 0.025), "mm"), gauge=gauge, inclination=incl)
    print("\nequivalent conicity (harmonic linearisation, EN 15302):")
    for a in args.amplitudes:
        print(f"  amplitude {a:4.1f} mm: tan γe = {equivalent_conicity(fine, to_si(a, 'mm')):.4f}")
    return 0
