"""Property-based test of `wheelset_contact` over the working range of a wheelset on straight
track: lateral shift ±15 mm, yaw ±15 mrad, roll free (None) or held at a few mrad, wheel load
1–250 kN, default grid (0.75 mm), μ = 0.3, 200 km/h.

Properties, for every drawn input:

- the call raises nothing;
- every pressure, traction, power density, force, power and the axle rate are finite;
- pressure ≥ 0;
- the vertical equilibrium converges (``equilibrium_converged``);
- vertical load Σ N_k cos δ_k equal to the requested load within 0.1 % — the issue's acceptance
  criterion, "total normal force equal to the requested load within 0.1 %" (the solver's own
  ``tol`` is 1e-4, ten times tighter): per wheel for ``roll=None`` (each wheel carries
  ``wheel_load``), for both wheels together for a given roll (2·``wheel_load``);
- a wheel out of contact has no patches and a non-empty ``reason``.

Three tests, one per group of properties (a call that raises fails the first and is rejected by
the other two, so that each reports its own smallest failing case). Derandomised so that CI
draws the same examples on every run.
"""

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, reject, settings
from hypothesis import strategies as st

from rail_env.contact import wheelset_contact

#: the issue's acceptance criterion: total normal force equal to the requested load within 0.1 %
LOAD_RTOL = 1e-3

shifts = st.floats(-15e-3, 15e-3, allow_nan=False)
yaws = st.floats(-15e-3, 15e-3, allow_nan=False)
rolls = st.none() | st.floats(-3e-3, 3e-3, allow_nan=False)
loads = st.floats(1e3, 250e3, allow_nan=False)


@pytest.fixture(scope="module")
def warm():
    # the first call in a process compiles (or loads from cache) the numba kernels: keep it out of
    # the examples' timing
    wheelset_contact(0.0)


def vertical_load(wheel):
    """Vertical force carried by the normal forces of a wheel's patches [N]."""
    return sum(p.normal.force * math.cos(p.geometry.plane_angle) for p in wheel.patches)


def structural_violations(result):
    """Exception-free properties broken by one result: finite fields, pressure ≥ 0, a wheel out
    of contact without patches and with a reason (empty list: none)."""
    bad = []
    for side in ("left", "right"):
        w = result[side]
        if not w.in_contact:
            if w.patches:
                bad.append(f"{side}: out of contact but {len(w.patches)} patches")
            if not w.reason:
                bad.append(f"{side}: out of contact without a reason")
            continue
        if not np.isfinite(w.chi_dot):
            bad.append(f"{side}: chi_dot = {w.chi_dot}")
        for k, p in enumerate(w.patches):
            fields = {"pressure": p.normal.pressure, "normal.force": p.normal.force,
                      "plane_angle": p.geometry.plane_angle}
            if p.tangential is not None:
                t = p.tangential
                fields.update({"traction": t.traction, "power_density": t.power_density,
                               "tangential.force": t.force, "power": t.power})
            for name, a in fields.items():
                if not np.all(np.isfinite(a)):
                    bad.append(f"{side} patch {k}: non-finite {name}")
            if np.any(p.normal.pressure < 0):
                bad.append(f"{side} patch {k}: negative pressure {p.normal.pressure.min():.3e} Pa")
    return bad


def load_violations(result, *, roll, wheel_load):
    """The vertical-load balance broken by one result, checked where the equilibrium reports
    convergence (its failure is `test_equilibrium_converges`'s)."""
    bad = []
    L, R = result["left"], result["right"]
    if roll is None:
        for side, w in (("left", L), ("right", R)):
            if w.in_contact and w.equilibrium_converged:
                fz = vertical_load(w)
                if not abs(fz - wheel_load) <= LOAD_RTOL * wheel_load:
                    bad.append(f"{side}: vertical load {fz:.6g} N for {wheel_load:.6g} N "
                               f"(error {fz / wheel_load - 1:+.2e})")
    elif L.equilibrium_converged and R.equilibrium_converged:
        fz = vertical_load(L) + vertical_load(R)
        if not abs(fz - 2 * wheel_load) <= LOAD_RTOL * 2 * wheel_load:
            bad.append(f"both: vertical load {fz:.6g} N for 2 × {wheel_load:.6g} N "
                       f"(error {fz / (2 * wheel_load) - 1:+.2e})")
    return bad


def equilibrium_violations(result):
    """Wheels in contact whose vertical equilibrium did not converge."""
    return [f"{side}: equilibrium not converged ({w.equilibrium_iterations} iterations)"
            for side, w in result.items() if w.in_contact and not w.equilibrium_converged]


def run(lateral_shift, yaw, roll, wheel_load):
    """`wheelset_contact` at the module's defaults; its RuntimeWarning on non-convergence is
    silenced here (``equilibrium_converged`` is checked instead)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return wheelset_contact(lateral_shift, yaw=yaw, roll=roll, wheel_load=wheel_load, mu=0.3,
                                velocity=200 / 3.6, grid_size=0.75e-3)


def run_or_reject(**kwargs):
    """`run`, rejecting the example if it raises (that failure is
    `test_no_exception_finite_fields`'s), so that each property is tested on its own."""
    try:
        return run(**kwargs)
    except ValueError:
        reject()


# a call takes ~1–150 ms (median ~4 ms, mean ~9 ms): 3 × 100 examples run in ~3 s once the
# kernels are compiled, and at most ~45 s if every call took the slowest time seen
PROPERTY_SETTINGS = settings(max_examples=100, deadline=None, derandomize=True)
inputs = {"lateral_shift": shifts, "yaw": yaws, "roll": rolls, "wheel_load": loads}


@PROPERTY_SETTINGS
@given(**inputs)
def test_no_exception_finite_fields(warm, lateral_shift, yaw, roll, wheel_load):
    result = run(lateral_shift, yaw, roll, wheel_load)
    assert structural_violations(result) == []


@PROPERTY_SETTINGS
@given(**inputs)
def test_equilibrium_converges(warm, lateral_shift, yaw, roll, wheel_load):
    result = run_or_reject(lateral_shift=lateral_shift, yaw=yaw, roll=roll, wheel_load=wheel_load)
    assert equilibrium_violations(result) == []


@PROPERTY_SETTINGS
@given(**inputs)
def test_vertical_load_within_0p1_percent(warm, lateral_shift, yaw, roll, wheel_load):
    result = run_or_reject(lateral_shift=lateral_shift, yaw=yaw, roll=roll, wheel_load=wheel_load)
    assert load_violations(result, roll=roll, wheel_load=wheel_load) == []
