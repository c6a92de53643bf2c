"""``rail-env sweep``: a critical-speed map over vehicle parameters, on Ray.

Example (a 8 × 6 map, Ray embedded on this machine; ``--address auto`` or ``ray://head:10001``
runs the same on a cluster)::

    rail-env sweep --param conicity=0.05:0.4:8 --param yaw_damper=0:5e6:6 --out maps/conicity

Writes ``DIR/table.csv`` (one row per point) and ``DIR/map.png``; every finished point is kept in
``DIR/points/`` as it completes, so ``--resume`` continues a killed sweep. Needs the ``scale``
extra (Ray).
"""

from __future__ import annotations

import math
from pathlib import Path

from rail_env import units


def parse_param(text: str) -> tuple[str, list]:
    """``NAME=START:STOP:N`` (N values, ends included), ``NAME=V1,V2,...`` or ``NAME=V``."""
    if "=" not in text:
        raise ValueError(f"--param: expected NAME=START:STOP:N or NAME=V1,V2,..., got {text!r}")
    name, spec = (s.strip() for s in text.split("=", 1))
    try:
        if ":" in spec:
            parts = spec.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
            if n < 1 or not (math.isfinite(start) and math.isfinite(stop)):
                raise ValueError
            values = [start + (stop - start) * k / (n - 1) for k in range(n)] if n > 1 else [start]
        else:
            values = [float(s) for s in spec.split(",")]
    except ValueError:
        raise ValueError(f"--param {name}: expected START:STOP:N (N ≥ 1 an integer) or V1,V2,... numbers, "
                         f"got {spec!r}") from None
    return name, values


def add_arguments(parser) -> None:
    from rail_env.studies.stability import MAP_PARAMETERS

    names = "; ".join(f"{k} {v}" for k, v in MAP_PARAMETERS.items())
    parser.add_argument("--param", action="append", default=[], required=True, metavar="NAME=SPEC",
                        help=f"a grid axis, repeatable: NAME=START:STOP:N or NAME=V1,V2,... Names: {names}; "
                             f"or any float field of VehicleParameters (SI units)")
    parser.add_argument("--out", type=Path, required=True, help="study directory (table.csv, map.png, points/)")
    parser.add_argument("--resume", action="store_true",
                        help="continue the study in --out, computing only the points not finished yet")
    parser.add_argument("--address", default=None,
                        help="Ray cluster address ('auto', 'ray://head:10001'); default: Ray embedded here")
    parser.add_argument("--num-cpus", type=int, default=None,
                        help="cores of the embedded Ray (default all); one point runs per core")
    parser.add_argument("--method", choices=("run_down", "sweep"), default="run_down",
                        help="critical-speed method (rail_env.critical_speed; default run_down)")
    parser.add_argument("--start-kmh", type=units.argument("km/h"), default=410.0, help="start speed [km/h] (default 410)")
    parser.add_argument("--end-kmh", type=units.argument("km/h"), default=100.0, help="end speed [km/h] (default 100)")
    parser.add_argument("--rate", type=float, default=-10.0,
                        help="run-down deceleration [km/h per s], negative (default -10)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args) -> int:
    from rail_env.studies.stability import critical_speed_map, map_figure

    grid = dict(parse_param(p) for p in args.param)
    if len(grid) != len(args.param):
        raise ValueError("--param: each name once")
    records = critical_speed_map(grid, method=args.method, address=args.address, out=args.out, resume=args.resume,
                                 num_cpus=args.num_cpus, progress=not args.no_progress, start_kmh=args.start_kmh,
                                 end_kmh=args.end_kmh, rate_kmh_s=args.rate)
    figure = map_figure(records, args.out / "map.png")
    names = list(grid)
    print("  ".join(f"{n:>14s}" for n in names) + "  critical speed [km/h]")
    for r in records:
        res = r["result"] or {}
        speed = "failed: " + r["error"] if r["error"] else f"{res.get('critical_speed_kmh', math.nan):8.1f}"
        bound = {"above_start": " (stable at the start speed)", "below_end": " (hunting at the end speed)"}.get(
            res.get("bound"), "")
        print("  ".join(f"{r[n]:14.6g}" for n in names) + f"  {speed}{bound}")
    failed = sum(r["error"] is not None for r in records)
    print(f"wrote {args.out / 'table.csv'} and {figure}; {len(records)} points, {failed} failed")
    return 0
