"""Stability maps: the nonlinear critical speed over vehicle and wheel–rail parameters.

The railway engineer's map (e.g. Polach, "On non-linear methods of bogie stability assessment
using computer simulations", Proc. IMechE F 220, 2006): the critical speed of the coach as a
function of the equivalent conicity, the yaw-damper coefficient, the friction coefficient and any
suspension parameter. Each point is one `rail_env.critical_speed` run (by default the run-down:
start in the hunting limit cycle, let the speed fall, read where hunting stops).

Grid parameters (:data:`MAP_PARAMETERS`):

- ``conicity`` [-], (0, 0.6]: the wheel–rail geometry becomes the analytic coned tread with a
  flange (`rail_env.mbs.forces.wheel_rail.synthetic_table`) of that conicity, in place of
  S1002/UIC60 (whose equivalent conicity is fixed by the profiles: ``rail-env conicity``);
- ``yaw_damper`` [N s/m], [0, 1e8]: yaw-damper coefficient below blow-off per damper; 0 removes
  the yaw dampers (the passive hunting coach);
- ``mu`` [-], (0, 1]: wheel–rail friction coefficient;
- any float field of ``VehicleParameters`` by its name, in its SI unit (e.g. ``k_primary_x``,
  the primary longitudinal stiffness [N/m]).

Without ``yaw_damper`` in the grid the coach has no yaw dampers, as `critical_speed` uses it.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from pathlib import Path

import numpy as np

from rail_env import _validation as v
from rail_env.mbs.config import MU
from rail_env.studies.runner import RECORD_KEYS, StudyPointError, sweep

#: grid names with their own meaning (the VehicleParameters fields are allowed too)
MAP_PARAMETERS = {"conicity": "[-] coned tread of this conicity (0, 0.6]",
                  "yaw_damper": "[N s/m] yaw-damper coefficient per damper, 0 = none, [0, 1e8]",
                  "mu": "[-] wheel-rail friction coefficient [0.01, 1]"}


def _vehicle_fields() -> dict[str, dataclasses.Field]:
    from rail_env.mbs.parameters import VehicleParameters

    return {f.name: f for f in dataclasses.fields(VehicleParameters) if f.type in ("float", float)}


def check_map_parameters(names) -> None:
    """Raise ValueError naming a grid parameter that a stability map does not know."""
    allowed = set(MAP_PARAMETERS) | set(_vehicle_fields())
    unknown = [n for n in names if n not in allowed]
    if unknown:
        raise ValueError(f"grid: unknown parameters {unknown}; allowed are {sorted(MAP_PARAMETERS)} and the float "
                         f"fields of VehicleParameters ({', '.join(sorted(_vehicle_fields()))})")


def critical_speed_point(*, method: str = "run_down", model: str = "rigid", start_kmh: float = 410.0,
                         end_kmh: float = 100.0, rate_kmh_s: float = -10.0, threshold: float = 0.5e-3,
                         contact: str = "fast", dt: float | None = None, **parameters) -> dict:
    """One point of a map: the critical speed of the coach with ``parameters`` (module docstring).

    Returns ``{"critical_speed_kmh": v, "bound": b}``: v [km/h] is `critical_speed`'s answer (nan
    when there is none); b is None, "above_start" (the kick died out at once: the coach is stable
    at ``start_kmh``, its critical speed lies above it) or "below_end" (still hunting at
    ``end_kmh``). A diverged simulation raises `StudyPointError` (the sweep records it).
    """
    from rail_env.mbs.parameters import passive_hunting_parameters
    from rail_env.mbs.scenarios import critical_speed

    check_map_parameters(parameters)
    fields = _vehicle_fields()
    vehicle = {k: float(val) for k, val in parameters.items() if k in fields}
    options = {"contact": contact, "model": _check_model(model)}
    if dt is not None:
        options["dt"] = dt
    if "yaw_damper" in parameters:
        c = v.in_range("yaw_damper", parameters["yaw_damper"], 0.0, 1e8)
        vehicle.update(yaw_dampers=c > 0.0, yaw_damper_damping=c if c > 0.0 else fields["yaw_damper_damping"].default)
    if "conicity" in parameters:
        options["geometry"] = {"conicity": v.in_range("conicity", parameters["conicity"], 0.0, 0.6, low_open=True)}
    if "mu" in parameters:
        options["mu"] = v.in_range("mu", parameters["mu"], *MU)
    res = critical_speed(method, start_kmh=start_kmh, end_kmh=end_kmh, rate_kmh_s=rate_kmh_s, threshold=threshold,
                         parameters=passive_hunting_parameters(**vehicle), **options)
    run = res.details.get("result")
    if (run is not None and run.diverged) or (method == "sweep" and np.isnan(res.amplitudes).any()):
        raise StudyPointError("the simulation diverged (numerical failure); try a smaller dt")
    amps = np.asarray(res.amplitudes)
    bound = None
    if amps.size and not (amps[1:] >= threshold).any():
        bound = "above_start"
    elif amps.size and amps[-1] >= threshold:
        bound = "below_end"
    return {"critical_speed_kmh": float(res.speed_kmh), "bound": bound}


def _check_model(model: str) -> str:
    from rail_env.mbs.simulation import MODELS

    v.choice("model", model, MODELS)
    if model == "elastic":  # refused before any point runs, not once per point
        raise NotImplementedError("model='elastic' (elastic wheelsets and track in the coach) is the subject of a "
                                  "later issue; maps run on model='rigid'")
    return model


def critical_speed_map(grid, *, method: str = "run_down", model: str = "rigid", address: str | None = None,
                       out=None, resume: bool = False, num_cpus: int | None = None, progress: bool = True,
                       **options) -> list[dict]:
    """The critical speed at every point of ``grid`` (names in the module docstring), on Ray.

    model: "rigid" (rigid wheelsets on the simple track; "elastic" is a later issue). options go
    to `critical_speed_point` (``start_kmh``, ``end_kmh``, ``rate_kmh_s``, ``threshold``,
    ``contact``, ``dt``); address, out, resume, num_cpus and progress to `sweep`, whose records
    this returns (``result`` = `critical_speed_point`'s dict).
    """
    from rail_env.mbs.scenarios import METHODS

    v.choice("method", method, METHODS)
    _check_model(model)
    check_map_parameters(list(grid))
    allowed = {"start_kmh", "end_kmh", "rate_kmh_s", "threshold", "contact", "dt"}
    unknown = set(options) - allowed
    if unknown:
        raise ValueError(f"options: unknown {sorted(unknown)}; allowed are {sorted(allowed)}")
    fn = functools.partial(critical_speed_point, method=method, model=model, **options)
    return sweep(fn, grid, address=address, out=out, resume=resume, num_cpus=num_cpus, progress=progress)


def _axes_of(records: list[dict]) -> dict[str, list]:
    names = [k for k in records[0] if k not in RECORD_KEYS]
    return {n: list(dict.fromkeys(r[n] for r in records)) for n in names}


def map_figure(records: list[dict], path, *, x: str | None = None, y: str | None = None) -> Path:
    """Draw the map of ``records`` (`critical_speed_map`'s) to ``path`` (PNG) and return it.

    x, y: the parameters on the axes (default the first two that vary). One varying parameter
    gives a line; a third one a panel per value (at most 12). Failed points are marked ×, speeds
    that are only bounds (the coach stable at the start speed, or hunting at the end speed) ○.
    """
    from rail_env.viz._figure import pyplot, save_figure

    if not records:
        raise ValueError("records: empty; nothing to draw")
    axes = _axes_of(records)
    varying = [n for n, vals in axes.items() if len(vals) > 1] or list(axes)[:1]
    x = x or varying[0]
    y = y or next((n for n in varying if n != x), None)
    for name, value in (("x", x), ("y", y)):
        if value is not None and value not in axes:
            raise ValueError(f"{name}: {value!r} is not a parameter of the records; they have {sorted(axes)}")
    rest = [n for n in varying if n not in (x, y)]
    panels = [dict(zip(rest, combo)) for combo in itertools.product(*(axes[n] for n in rest))]
    if len(panels) > 12:
        raise ValueError(f"records: {len(panels)} panels for {rest}; pick x and y or slice the records first")
    plt = pyplot()
    fig, grid = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4.2), squeeze=False)
    for ax, fixed in zip(grid[0], panels):
        sel = [r for r in records if all(r[k] == val for k, val in fixed.items())]
        _panel(ax, sel, axes, x, y)
        ax.set_title(", ".join(f"{k} = {val:g}" for k, val in fixed.items()) or "critical speed")
    fig.tight_layout()
    return save_figure(fig, path, tight=False)


def _speed(rec) -> float:
    res = rec.get("result")
    if rec.get("error") is not None or not isinstance(res, dict):
        return math.nan
    return float(res.get("critical_speed_kmh", math.nan))


def _panel(ax, records, axes, x, y):
    bounded = [r for r in records if isinstance(r.get("result"), dict) and r["result"].get("bound")]
    failed = [r for r in records if r.get("error") is not None]
    if y is None:
        xs = [r[x] for r in records]
        ax.plot(xs, [_speed(r) for r in records], "o-", color="C0")
        ax.set_ylabel("critical speed [km/h]")
        ax.plot([r[x] for r in bounded], [_speed(r) for r in bounded], "o", mfc="none", ms=11, color="C3")
        ax.plot([r[x] for r in failed], [0.0] * len(failed), "x", color="k", ms=9)
    else:
        xv, yv = axes[x], axes[y]
        z = np.full((len(yv), len(xv)), np.nan)
        for r in records:
            z[yv.index(r[y]), xv.index(r[x])] = _speed(r)
        mesh = ax.pcolormesh(np.arange(len(xv) + 1) - 0.5, np.arange(len(yv) + 1) - 0.5, z, cmap="viridis",
                             shading="flat")
        ax.figure.colorbar(mesh, ax=ax, label="critical speed [km/h]")
        for r in records:
            s, bound = _speed(r), (r.get("result") or {}).get("bound")
            text = {"below_end": "hunting\nat end", "above_start": "stable\nat start"}.get(bound, f"{s:.0f}")
            if bound or not math.isnan(s):
                ax.text(xv.index(r[x]), yv.index(r[y]), text, ha="center", va="center", fontsize=7,
                        color="w" if not bound else "C3")
        ax.plot([xv.index(r[x]) for r in bounded], [yv.index(r[y]) for r in bounded], "o", mfc="none", ms=16,
                color="C3")
        ax.plot([xv.index(r[x]) for r in failed], [yv.index(r[y]) for r in failed], "x", color="r", ms=12)
        ax.set_xticks(range(len(xv)), [f"{val:g}" for val in xv], rotation=45)
        ax.set_yticks(range(len(yv)), [f"{val:g}" for val in yv])
        ax.set_ylabel(_label(y))
    ax.set_xlabel(_label(x))


def _label(name: str) -> str:
    """Axis label: the name and its unit ("yaw_damper [N s/m]"; VehicleParameters fields: SI)."""
    unit = MAP_PARAMETERS[name].split("]")[0] + "]" if name in MAP_PARAMETERS else "[SI]"
    return f"{name} {unit}"
