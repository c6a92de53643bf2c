"""Unit conversion at the package boundary.

Everything inside rail_env is SI (m, s, kg, N, Pa, W). Users and plots often speak mm, km/h,
W/mm² or MPa; convert only here, at input and output, never with scattered factors.
"""

from __future__ import annotations

import numpy as np

#: factor that turns the named unit into SI
_TO_SI = {
    "m": 1.0,
    "mm": 1e-3,
    "cm": 1e-2,
    "um": 1e-6,
    "cm2": 1e-4,
    "mm2": 1e-6,
    "cm4": 1e-8,
    "km/h": 1.0 / 3.6,
    "m/s": 1.0,
    "N": 1.0,
    "kN": 1e3,
    "Pa": 1.0,
    "MPa": 1e6,
    "GPa": 1e9,
    "W": 1.0,
    "kW": 1e3,
    "W/m2": 1.0,
    "W/mm2": 1e6,
    "rad": 1.0,
    "mrad": 1e-3,
    "deg": np.pi / 180.0,
    "s": 1.0,
    "ms": 1e-3,
    "Hz": 1.0,
}


def _factor(unit: str) -> float:
    try:
        return _TO_SI[unit]
    except KeyError:
        raise ValueError(f"unit: unknown unit {unit!r}; known units are {sorted(_TO_SI)}") from None


def to_si(value, unit: str):
    """Convert ``value`` given in ``unit`` to SI (same shape as ``value``)."""
    return np.asarray(value, dtype=float) * _factor(unit) if np.ndim(value) else float(value) * _factor(unit)


def from_si(value, unit: str):
    """Convert an SI ``value`` to ``unit`` (same shape as ``value``)."""
    return np.asarray(value, dtype=float) / _factor(unit) if np.ndim(value) else float(value) / _factor(unit)


#: units of one physical dimension: a quantity written with one of them converts to the others
_DIMENSIONS = ({"m", "mm", "cm", "um"}, {"km/h", "m/s"}, {"N", "kN"}, {"Pa", "MPa", "GPa"}, {"W", "kW"},
               {"W/m2", "W/mm2"}, {"rad", "mrad", "deg"}, {"s", "ms"}, {"Hz"}, {"cm2", "mm2"}, {"cm4"})


def _dimension(unit: str) -> set:
    _factor(unit)
    return next(d for d in _DIMENSIONS if unit in d)


def parse(text: str, unit: str) -> float:
    """A quantity typed by a user, in ``unit``: a bare number is taken in ``unit``; a number with
    a unit of the same dimension is converted ("3mm", "0.003 m", "200km/h" → 3.0 with unit "mm")."""
    text = str(text).strip()
    try:
        return float(text)
    except ValueError:
        pass
    for u in sorted(_dimension(unit), key=len, reverse=True):  # "mm" before "m"
        if text.endswith(u):
            try:
                number = float(text[: -len(u)])
            except ValueError:
                break
            return float(to_si(number, u) / _factor(unit))
    raise ValueError(f"not a quantity in {unit}: {text!r} (a number in {unit}, or with one of the units "
                     f"{sorted(_dimension(unit))}, e.g. 3{unit})")


def argument(unit: str):
    """An argparse ``type`` for a quantity in ``unit`` (bare numbers in ``unit``, or with a unit)."""

    def quantity(text: str) -> float:
        return parse(text, unit)

    quantity.__name__ = f"quantity in {unit}"  # argparse names the type in its error message
    return quantity
