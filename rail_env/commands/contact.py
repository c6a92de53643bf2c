"""``rail-env contact``: solve the wheel–rail contact of a wheelset at a lateral shift, print the
patches (pressure, creep forces, frictional power) and optionally draw them (paper Fig. 10–13)."""

from __future__ import annotations

import math

from rail_env import units
from rail_env.units import from_si, to_si


def lateral_shift(text: str) -> float:
    """The ``--y`` value in mm: a number in mm, or with a unit ("3mm", "0.003m"). A bare non-zero
    number below 0.05 is refused: it is almost surely metres written without the unit."""
    value = units.parse(text, "mm")
    try:
        float(text)
        bare = True
    except ValueError:
        bare = False
    if bare and 0.0 < abs(value) < 0.05:
        raise ValueError(f"--y {text}: lengths on the command line are in mm; did you mean {text}m "
                         f"(= {float(text) * 1e3:g} mm)?")
    return value


def add_arguments(parser):
    parser.add_argument("--y", metavar="MM", type=str, default="0",
                        help="lateral shift of the wheelset, positive to the left [mm], or with a unit "
                             "(3, 3mm and 0.003m are the same; default 0)")
    parser.add_argument("--yaw", metavar="MRAD", type=units.argument("mrad"), default=0.0, help="yaw angle [mrad] (default 0)")
    parser.add_argument("--load", metavar="KN", type=units.argument("kN"), default=50.0, help="vertical load per wheel [kN] (default 50)")
    parser.add_argument("--mu", type=float, default=0.3, help="friction coefficient (default 0.3)")
    parser.add_argument("--speed", metavar="KM/H", type=units.argument("km/h"), default=200.0, help="forward speed [km/h] (default 200)")
    parser.add_argument("--grid", metavar="MM", type=units.argument("mm"), default=0.75, help="element size [mm] (default 0.75)")
    parser.add_argument("--side", choices=("left", "right", "both"), default="both", help="wheel(s) to draw")
    parser.add_argument("--plot", metavar="FILE", help="figure to write (.png, .pdf, .svg)")


def run(args) -> int:
    from rail_env.contact.wheelset import wheelset_contact

    y = to_si(lateral_shift(args.y), "mm")
    res = wheelset_contact(y, yaw=to_si(args.yaw, "mrad"), wheel_load=to_si(args.load, "kN"), mu=args.mu,
                           velocity=to_si(args.speed, "km/h"), grid_size=to_si(args.grid, "mm"))
    print(f"S1002 / UIC60 1:40, y = {from_si(y, 'mm'):.2f} mm, yaw = {args.yaw:g} mrad, "
          f"{args.load:g} kN per wheel, μ = {args.mu:g}, {args.speed:g} km/h, grid {args.grid:g} mm")
    print(f"{'wheel':>6} {'patch':>5} {'pos [mm]':>8} {'γ [°]':>6} {'N [kN]':>7} {'pmax [MPa]':>10} "
          f"{'area [mm²]':>10} {'ξ [‰]':>7} {'η [‰]':>7} {'φ [1/m]':>8} {'Fx [kN]':>8} {'Fy [kN]':>8} "
          f"{'P [W]':>8} {'max P/A [W/mm²]':>15} {'slip':>5}")
    for side, w in res.items():
        for k, p in enumerate(w.patches):
            t = p.tangential
            xi, eta, phi = p.creepage
            print(f"{side:>6} {k + 1:5d} {from_si(p.position, 'mm'):8.2f} {math.degrees(p.contact_angle):6.2f} "
                  f"{from_si(p.normal_force, 'kN'):7.2f} {from_si(p.pmax, 'MPa'):10.0f} "
                  f"{from_si(p.normal.area, 'mm2'):10.1f} {xi * 1e3:7.3f} {eta * 1e3:7.3f} {phi:8.4f} "
                  f"{from_si(t.force[0], 'kN'):8.3f} {from_si(t.force[1], 'kN'):8.3f} {t.power:8.1f} "
                  f"{from_si(t.power_density.max(), 'W/mm2'):15.2f} {t.slip.sum() / max(p.normal.contact.sum(), 1):5.0%}")
        if not w.converged:
            print(f"  warning: the {side} wheel did not converge")
    if args.plot:
        from rail_env.viz.contact_figures import contact_figure

        sides = ("left", "right") if args.side == "both" else (args.side,)
        path = contact_figure(res, args.plot, sides=sides,
                              title=f"y = {from_si(y, 'mm'):.1f} mm, {args.speed:g} km/h, μ = {args.mu:g}")
        print(f"wrote {path}")
    return 0
