"""``rail-env wheelset``: the elastic wheelset's mode table and mode-shape plots (paper §2.1)."""

from __future__ import annotations

import numpy as np

from rail_env import units
from rail_env.units import from_si


def add_arguments(parser):
    parser.add_argument("--modes", action="store_true", help="print the table of all modes below the limit")
    parser.add_argument("--plot", metavar="FILE", help="draw mode shapes to FILE (png, pdf, svg)")
    parser.add_argument("--select", metavar="J", type=int, nargs="+",
                        help="mode indices to draw (default: the first --n distinct modes)")
    parser.add_argument("--n", type=int, default=8, help="number of distinct modes to draw (default 8)")
    parser.add_argument("--static", metavar="FILE", help="draw the static bending under 56 kN per wheel (Fig. 11)")
    parser.add_argument("--speed", metavar="KMH", type=units.argument("km/h"),
                        help="also print the lowest frequencies seen in the contact-fixed frame at this speed")
    parser.add_argument("--max-frequency", metavar="HZ", type=units.argument("Hz"), default=5000.0,
                        help="keep modes up to this frequency [Hz] (default 5000, as the paper)")
    parser.add_argument("--element-size", metavar="MM", type=units.argument("mm"), default=20.0,
                        help="FE element size [mm] (default 20); the basis is cached on disk")


def run(args) -> int:
    from rail_env.constants import GRAVITY
    from rail_env.mbs.elastic_wheelset import ElasticWheelset
    from rail_env.units import to_si

    ws = ElasticWheelset.default(max_frequency=args.max_frequency, element_size=to_si(args.element_size, "mm"))
    b = ws.basis
    print(f"default wheelset: mass {b.mass:.1f} kg, spin inertia {b.spin_inertia:.1f} kg m², "
          f"roll/yaw inertia {b.tilt_inertia:.1f} kg m²; {b.n_modes} elastic modes up to "
          f"{b.max_frequency:g} Hz (double modes counted twice); basis built in {b.build_time:.1f} s")
    if args.modes or not (args.plot or args.static or args.speed is not None):
        print(f"{'#':>3} {'f [Hz]':>9} {'k':>2} {'x':>2}  type")
        for i, row in enumerate(b.mode_table()):
            print(f"{i:3d} {row['frequency']:9.1f} {row['k']:2d} {row['multiplicity']:2d}  {row['type']}")
    if args.speed is not None:
        _print_contact_frame(ws, to_si(args.speed, "km/h"))
    if args.plot:
        from rail_env.viz.wheelset_figures import mode_shapes_figure

        if args.select and any(not 0 <= j < b.n_modes for j in args.select):
            raise ValueError(f"--select: mode indices must lie in [0, {b.n_modes - 1}]")
        print("wrote", mode_shapes_figure(args.plot, b, args.select, n=args.n))
    if args.static:
        from rail_env.viz.wheelset_figures import static_bending_figure

        F = np.zeros((ws.n_coupling, 3))
        F[:2, 2] = 56e3
        F[2:4, 2] = -(56e3 - 0.5 * ws.mass * GRAVITY)
        print("wrote", static_bending_figure(args.static, ws, F))
        q = ws.static_deflection(F[None])
        rot = ws.tread_rotation(q)[0]
        w = ws.deformation(q)[0]
        sag = np.mean(w[:2, 2]) - np.mean(w[2:, 2])
        print(f"rim inclination outwards at 56 kN per wheel: {rot[0] * 1e3:.3f} / {rot[1] * 1e3:.3f} mrad "
              f"(left / right); journal sag relative to the contacts {from_si(sag, 'mm'):.3f} mm")
    return 0


def _print_contact_frame(ws, speed: float, n: int = 12) -> None:
    """Lowest undamped frequencies seen in the θ-fixed frame at ``speed`` [m/s] (spin χ̇ = V/r0),
    with and without the spin-inertia terms (the bare transformation gives ω ± kχ̇)."""
    import dataclasses

    from rail_env.constants import NOMINAL_WHEEL_RADIUS

    chi_dot = speed / NOMINAL_WHEEL_RADIUS
    rows = []
    for model in (dataclasses.replace(ws, damping_ratio=0.0), dataclasses.replace(ws, damping_ratio=0.0, gyroscopic=False)):
        M, C, K = model.system_matrices(chi_dot)
        m = model.n_modes
        A = np.block([[np.zeros((m, m)), np.eye(m)], [-K, -C]])
        rows.append(np.sort(np.abs(np.linalg.eigvals(A).imag))[::2][:n] / (2 * np.pi))
    print(f"\nfrequencies seen in the contact-fixed frame at {from_si(speed, 'km/h'):g} km/h "
          f"(spin {chi_dot:.1f} rad/s) [Hz]:")
    print("  with spin-inertia terms:   " + " ".join(f"{f:7.1f}" for f in rows[0]))
    print("  bare ω ± kχ̇ (eq. 18–23):   " + " ".join(f"{f:7.1f}" for f in rows[1]))
