"""Input checks shared by the thin Python wrappers around the numba kernels.

Every check raises ``ValueError`` naming the parameter and the allowed range, so that a user
sees at once which argument is wrong and what would be accepted.
"""

from __future__ import annotations

import math

import numpy as np


def finite_array(name: str, value, *, ndim: int | None = None, shape: tuple | None = None) -> np.ndarray:
    """Return ``value`` as a float64 array; raise if it is missing or not numeric, holds NaN/inf, or
    has the wrong shape."""
    if value is None:
        raise ValueError(f"{name}: expected an array of numbers, got None")
    try:
        raw = np.asarray(value)
        if raw.dtype.kind in "US":  # strings are not silently made numbers
            raise TypeError
        if raw.dtype.kind in "cb":  # nor complex values or booleans
            raise ValueError(f"{name}: expected an array of real numbers, got {raw.dtype} values")
        arr = np.asarray(raw, dtype=float)  # no copy of a float64 array: callers may write into it
    except (TypeError, ValueError, OverflowError) as exc:
        if str(exc).startswith(f"{name}:"):
            raise
        raise ValueError(f"{name}: expected an array of numbers, got {type(value).__name__} {value!r:.80}") from None
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name}: expected an array with {ndim} dimension(s), got shape {arr.shape}")
    if shape is not None and any(s is not None and s != a for s, a in zip(shape, arr.shape)) or (
        shape is not None and len(shape) != arr.ndim
    ):
        raise ValueError(f"{name}: expected shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite (got NaN or inf)")
    return arr


def sequence(name: str, value, length: int | None = None, what: str = "values") -> list:
    """``value`` as a list if it is an ordered sequence (list, tuple, range, an array of at least
    one dimension: its rows) of
    ``length`` items (any length if None); raise naming ``name`` otherwise (sets and dicts have
    no order to rely on, a string is not a sequence of values here)."""
    ok = isinstance(value, (list, tuple, range)) or (isinstance(value, np.ndarray) and value.ndim >= 1)
    if not ok or (length is not None and len(value) != length):
        n = f"{length} " if length is not None else ""
        raise ValueError(f"{name}: expected a sequence of {n}{what}, got {value!r:.80}")
    return list(value)


def finite_scalar(name: str, value) -> float:
    """Return ``value`` as float; raise if it is not a finite number. Booleans and strings are not
    numbers here: ``True`` for a speed or ``"0.3"`` for μ is a mistake to name, not to convert."""
    if isinstance(value, (bool, np.bool_, str, bytes)) or np.iscomplexobj(value):
        raise ValueError(f"{name}: expected a finite number, got {type(value).__name__} {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name}: expected a finite number, got {value!r:.80}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name}: must be finite, got {x}")
    return x


def in_range(name: str, value, low: float = -math.inf, high: float = math.inf, *,
             low_open: bool = False, high_open: bool = False) -> float:
    """Return ``value`` as float if it lies in the interval; raise naming the interval otherwise."""
    x = finite_scalar(name, value)
    lo_ok = x > low if low_open else x >= low
    hi_ok = x < high if high_open else x <= high
    if not (lo_ok and hi_ok):
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise ValueError(f"{name}: must lie in {lb}{low}, {high}{rb}, got {x}")
    return x


def integer(name: str, value, low: int, high: int) -> int:
    """Return ``value`` as int if it is a whole number in [low, high]; raise naming the range otherwise."""
    x = in_range(name, value, low, high)
    if x != int(x) or isinstance(value, bool):
        raise ValueError(f"{name}: must be a whole number in [{low}, {high}], got {value!r}")
    return int(x)


def positive(name: str, value) -> float:
    """Return ``value`` as float if it is finite and > 0."""
    return in_range(name, value, 0.0, math.inf, low_open=True)


def non_negative(name: str, value) -> float:
    """Return ``value`` as float if it is finite and >= 0."""
    return in_range(name, value, 0.0, math.inf)


def choice(name: str, value, allowed):
    """Return ``value`` if it is one of ``allowed``; raise listing the allowed values otherwise."""
    if value not in allowed:
        raise ValueError(f"{name}: must be one of {sorted(allowed)!r}, got {value!r}")
    return value
