"""Property-based tests (hypothesis) of RailEnv/Hunting-v0's input handling, over the real plant.

Issue #21: "Add a property-based test (hypothesis) over the env's kwargs, actions and reset
options: either a clear ValueError/TypeError naming the argument, or finite observations."

Every input drawn here is tagged by what the specification (the ``HuntingEnv`` docstring, the
validation of ``HuntingConfig``, ``rail_env.envs.vector``, ``rail_env.mbs.parameters`` and
``rail_env.mbs.model.build_model``) says about it:

- VALID: must be accepted, and the env must then run with finite observations (inside the
  observation space), finite rewards and finite numeric ``info`` arrays;
- INVALID: must raise ValueError or TypeError whose message names the argument (the keyword, the
  ``model_options`` entry, ``action``/``actions``, the reset-option key or ``options``).

The contract (issue #21's fixes): a number is a real number of any numeric type (int, float,
numpy scalar; stored as a Python float) — a bool, a string (also a numeric one, "0.3"), bytes or a
complex value is rejected naming the argument, as are bool, string and complex action and
reset-option arrays. The ranges are closed: ``speed_kmh`` [1, 600] km/h, ``mu`` [0.01, 1] (also
``mu_range`` and the reset options), ``power_reference`` [1, 1e9] W; ``model_options``
``friction_coefficient`` is (0, 1] (at most 1 as ``mu``, which the env applies at every reset). A
range keyword is a pair (low, high) of numbers with low ≤ high (``damping_range`` has no None);
``model_options`` is None, a dict or a sequence of (name, value) pairs; a bool parameter field
takes a bool only; ``bump_stop_curve`` is ≥ 2 pairs of numbers; ``fastsim_grid`` two integers in
[1, 100]; ``dt`` [1e-6, 1e-3] s; the detailed contact takes no synthetic geometry;
``autoreset_mode`` is "same_step"/"next_step" (or gymnasium's spellings); reset options are
checked even when ``reset_mask`` restarts nobody.

The physics is rail_env.mbs's (not the plant double), because the claim is "finite observations".
``derandomize=True`` and no example database: every run tests the same examples, so a CI failure
reproduces locally. The ``test_*_rejected_*``/``test_*_accepted`` tests after the properties pin
the inputs that broke the property before issue #21's fixes, as ordinary regression tests.

The second round of findings — an int beyond the float range, a 0-d numpy array, a set or a dict
as a range keyword, a 0-d array as ``fastsim_grid`` or ``bump_stop_curve`` — is fixed and pinned by
the tests at the end of the file; ``model_options=[]`` or ``()`` means no overrides.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from hypothesis import given, settings
from hypothesis import strategies as st

from rail_env.envs.hunting import HuntingEnv
from rail_env.envs.task import ACTION_MODES
from rail_env.envs.vector import HuntingVectorEnv
from rail_env.mbs.parameters import TrackParameters, VehicleParameters
from tests.envs.conftest import needs_dynamics

pytestmark = needs_dynamics

ENV_ID = "RailEnv/Hunting-v0"
VALID, INVALID = "valid", "invalid"
NAN, INF = math.nan, math.inf

#: every test: the same examples on every run (derandomize, no database), no per-example deadline
#: (the first construction in a process loads the numba kernels)
COMMON = dict(deadline=None, derandomize=True, database=None, print_blob=True)


# -- the property ------------------------------------------------------------------------------------
def _names_in(message: str, names) -> bool:
    """Whether ``message`` names one of ``names`` as a word ("mu" is not in "must")."""
    return any(re.search(rf"(?<![A-Za-z0-9_]){re.escape(str(n))}(?![A-Za-z0-9_])", message) for n in names)


def _assert_rejection_names(exc: BaseException, names, what) -> None:
    assert names, f"{what}: a valid input was rejected: {type(exc).__name__}: {exc}"
    assert _names_in(str(exc), names), (
        f"{what}: {type(exc).__name__} does not name any of {sorted(map(str, names))}: {exc}")


#: the info keys the spec gives as numbers, and as flags
NUMERIC_INFO = ("sim_time", "speed", "mu", "frictional_power", "total_frictional_power", "contact_force",
                "y_over_q", "wheelset_lateral", "hunting_amplitude", "action_effort")
FLAG_INFO = ("derailed", "diverged", "converged")


def _assert_finite_info(info: dict, where: str = "info") -> None:
    """Numeric info entries are numbers (not strings or bools) and finite; flags are bools."""
    for key in NUMERIC_INFO + FLAG_INFO:
        if where == "info" or key in info:
            kind = np.asarray(info[key]).dtype.kind
            assert kind == "b" if key in FLAG_INFO else kind in "fiu", f"{where}[{key!r}] has dtype kind {kind}"
    for key, value in info.items():
        if isinstance(value, dict):
            _assert_finite_info(value, f"{where}[{key!r}]")
        elif key == "final_obs":
            for obs in value:
                if obs is not None:
                    assert np.isfinite(obs).all(), f"{where}['final_obs'] not finite: {obs}"
        else:
            arr = np.asarray(value)
            if arr.dtype.kind in "fiuc":
                assert np.isfinite(arr).all(), f"{where}[{key!r}] not finite: {arr}"


def _assert_obs(env, obs) -> None:
    space = env.observation_space
    assert obs.shape == space.shape and obs.dtype == np.float32, (obs.shape, obs.dtype)
    assert np.isfinite(obs).all(), f"non-finite observation: {obs}"
    assert space.contains(obs)


def _assert_step(env, out, vector: bool) -> None:
    obs, reward, terminated, truncated, info = out
    _assert_obs(env, obs)
    assert np.isfinite(reward).all(), f"non-finite reward {reward}"
    if vector:
        n = env.num_envs
        assert reward.shape == terminated.shape == truncated.shape == (n,)
        assert terminated.dtype == truncated.dtype == bool
    else:
        assert isinstance(terminated, bool) and isinstance(truncated, bool)
    _assert_finite_info(info)


def _run(env, vector: bool, seed: int, steps: int) -> None:
    """reset(seed) and ``steps`` steps of actions in ±1.5 (beyond the box: clipped), resetting the
    single env by hand at an episode's end; every output finite."""
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    _assert_obs(env, obs)
    _assert_finite_info(info)
    for _ in range(steps):
        out = env.step(rng.uniform(-1.5, 1.5, env.action_space.shape))
        _assert_step(env, out, vector)
        if not vector and (out[2] or out[3]):
            obs, info = env.reset()
            _assert_obs(env, obs)
            _assert_finite_info(info)


def _make(kwargs: dict, use_make: bool = False):
    kwargs = dict(kwargs)
    if use_make:
        return gym.make(ENV_ID, max_episode_steps=2, **kwargs)
    return HuntingVectorEnv(kwargs.pop("num_envs", 2), **{"max_episode_steps": 2, **kwargs})


def check_kwargs(kwargs: dict, statuses: dict, *, use_make: bool = False, seed: int = 0,
                 steps: int = 3):
    """The property over env keywords: construction raises ValueError/TypeError naming one of the
    INVALID names of ``statuses``, or the env runs finite (and nothing INVALID was given). Returns
    the env if it was accepted."""
    flagged = {n for n, s in statuses.items() if s != VALID}
    try:
        env = _make(kwargs, use_make)
    except (ValueError, TypeError) as exc:
        _assert_rejection_names(exc, flagged, f"kwargs {kwargs!r}")
        return None
    assert not flagged, f"invalid kwargs {sorted(flagged)} accepted: {kwargs!r}"
    _run(env, not use_make, seed, steps)
    return env


def assert_rejected(kwargs: dict, name: str) -> None:
    """``HuntingVectorEnv(2, **kwargs)`` raises ValueError naming ``name`` (the regression tests:
    the contract says which error, and which name)."""
    with pytest.raises(ValueError) as info:
        _make(kwargs)
    _assert_rejection_names(info.value, {name}, f"kwargs {kwargs!r}")


def assert_reset_rejected(options: dict, name: str) -> None:
    """``reset(options=options)`` of a fresh vector env raises ValueError naming ``name``."""
    env = HuntingVectorEnv(2, max_episode_steps=2)
    with pytest.raises(ValueError) as info:
        env.reset(seed=0, options=options)
    _assert_rejection_names(info.value, {name}, f"options {options!r}")
    assert _names_in(str(info.value), {"options"}), info.value


# -- strategies: env keywords ------------------------------------------------------------------------
def _floats(lo, hi, **kw):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, **kw)


def _real(lo, hi, *, ints=False):
    """A number in [lo, hi] (the edges drawn on purpose) as a float or np.float64 — and, with
    ``ints``, as an int or np.int64: every real numeric type is a number (stored as a float)."""
    out = st.one_of(_floats(lo, hi), st.sampled_from([lo, hi])).flatmap(lambda x: st.sampled_from([x, np.float64(x)]))
    if ints:
        out = st.one_of(out, st.integers(math.ceil(lo), math.floor(hi)).flatmap(
            lambda i: st.sampled_from([i, np.int64(i)] if i < 2**63 else [i])))
    return out


def _below(edge):
    """Numbers just below ``edge`` (> 0), down to 0, a subnormal and negative numbers."""
    return st.one_of(_floats(0.0, edge, exclude_max=True),
                     st.sampled_from([0.0, 5e-324, float(np.nextafter(edge, 0.0)), -edge]), _NEGATIVE)


def _above(edge):
    return st.one_of(_floats(edge, 1e308, exclude_min=True), st.just(float(np.nextafter(edge, INF))))


_NEGATIVE = _floats(-1e308, -1e-300)
_NONFINITE = st.sampled_from([NAN, INF, -INF, np.float32("nan"), "nan", "inf"])
#: not a real number: bools, strings (also numeric ones), bytes, complex values, containers, None
_NOT_REAL = st.sampled_from([True, False, np.True_, "0.3", "410", " 300 ", "1e3", "", "abc", b"1",
                             1 + 0j, np.complex128(0.5), None, [1.0], np.array([1.0]), {}, (), object()])


def _number(valid, below=st.nothing(), above=st.nothing()):
    """(valid, invalid) for a finite number; invalid: below or above its range, NaN/inf (also as
    strings), or not a real number."""
    return valid, st.one_of(below, above, _NONFINITE, _NOT_REAL)


_POSITIVE = _number(_real(1e-300, 1e300, ints=True), st.one_of(st.just(0.0), _NEGATIVE))  # (0, inf)
_NON_NEGATIVE = _number(_real(0.0, 1e300, ints=True), _NEGATIVE)  # [0, inf)


@st.composite
def _pair(draw, lo, hi):
    edges = st.one_of(_floats(lo, hi), st.sampled_from([lo, hi]))
    a, b = sorted((draw(edges), draw(edges)))
    return draw(st.sampled_from([tuple, list, np.array]))((a, b))


def _range(lo, hi, *, bad_low, optional=True):
    """(valid, invalid) for a (low, high) range within [lo, hi]: None (if ``optional``) or a pair
    with low ≤ high; invalid: low > high, an end outside or not a real number, not a pair."""
    invalid = st.one_of(
        _pair(lo, hi).filter(lambda p: p[0] < p[1]).map(lambda p: (p[1], p[0])),  # low > high
        st.tuples(st.sampled_from([bad_low, float(np.nextafter(lo, -INF)), NAN, -INF, None, True, "1", lo + 0j]),
                  _floats(lo, hi)),
        st.tuples(_floats(lo, hi), st.sampled_from([hi * 1.5, float(np.nextafter(hi, INF)), NAN, INF, "1e3", None])),
        st.sampled_from([(), (hi,), (lo, hi, hi), [lo], hi, np.float64(hi), "ab", b"ab", (str(lo), str(hi)),
                         np.array([str(lo), str(hi)]), (np.True_, np.True_), np.array([[lo, hi]])]),
        st.just(None) if not optional else st.nothing(),
    )
    return st.one_of(st.none(), _pair(lo, hi)) if optional else _pair(lo, hi), invalid


def _choice(valid, invalid):
    return st.sampled_from(valid), st.sampled_from(invalid)


#: keyword -> (valid, invalid) value strategies (a 0-d array, a set or a dict as a range keyword:
#: the tests at the end)
KWARGS = {
    "speed_kmh": _number(_real(1.0, 600.0, ints=True), _below(1.0), _above(600.0)),
    "speed_range_kmh": _range(1.0, 600.0, bad_low=0.5),
    "mu": _number(_real(0.01, 1.0), _below(0.01), _above(1.0)),
    "mu_range": _range(0.01, 1.0, bad_low=0.005),
    "contact": _choice(["fast", "detailed"], ["Fast", "exact", "", None, 0, ("fast",)]),
    "action_mode": _choice(list(ACTION_MODES), ["none", "yaw-damper", "", None, 1]),
    "observation": _choice(["sensors", "full"], ["all", "Sensors", None, 19]),
    # valid rates are multiples of every integrator step drawn below (1 ms ... 1 µs); 300 Hz and
    # 10 kHz are inside [1, 10000] but not multiples: rejected naming control_hz
    "control_hz": _choice([100, 100.0, 200, 1000.0, 50, np.float64(100.0), np.float32(100.0), np.int64(200)],
                          [0, 0.5, -100.0, 10001.0, NAN, INF, None, "fast", "100", True, np.True_, 100 + 0j,
                           [100], 300.0, 10000.0]),
    "disturbance": _number(_real(0.0, 0.02), _NEGATIVE, _above(0.02)),
    "force_limit": _POSITIVE,
    "damping_range": _range(0.0, 1e9, bad_low=-1.0, optional=False),
    "torque_limit": _POSITIVE,
    "power_reference": _number(_real(1.0, 1e9, ints=True), _below(1.0), _above(1e9)),
    "effort_weight": _NON_NEGATIVE,
    "failure_penalty": _number(_real(0.0, 1.7e308), _NEGATIVE),
    # strings only: gym.make itself calls render_mode.endswith before the env sees a non-string
    "render_mode": (st.none(), st.sampled_from(["human", "rgb_array", "ansi"])),
}
#: keywords only the vector env has
VECTOR_KWARGS = {
    "num_envs": _choice([1, 2, np.int64(2)], [0, -1, 2.5, 2.0, True, np.True_, "2", None]),
    "render_mode": (st.none(), st.sampled_from(["human", "rgb_array", "ansi", 1])),
    "max_episode_steps": _choice([2, 3, None, np.int64(2)], [0, -1, 2.5, "3", np.float64(3.0), True, False, np.True_]),
    "autoreset_mode": _choice(["same_step", "next_step", "SameStep", "NextStep", AutoresetMode.SAME_STEP,
                               AutoresetMode.NEXT_STEP],
                              ["Disabled", AutoresetMode.DISABLED, None, 1, True, "same-step", "SAME_STEP",
                               "nextstep", ""]),
}
#: names that are not keywords of the env (a top-level "dt" is a model option; "seed" belongs to reset)
UNKNOWN_NAMES = ["colour", "dt", "speed", "Mu", "seed", "num_env", "max_steps", "yaw_dampers"]

_NOT_A_BOOL = ["no", "True", 1, 0, 1.0, None, np.int64(1)]
_BUMP_STOP_CURVE = VehicleParameters().bump_stop_curve

#: model_options entries -> (valid, invalid) (a 0-d array as fastsim_grid or bump_stop_curve: the
#: tests at the end)
MODEL_OPTIONS = {
    # every step divides every valid control period above (1 µs: 1000 sub-steps at 1 kHz)
    "dt": _choice([1e-3, 5e-4, 2.5e-4, 1e-4, 1e-6, np.float64(5e-4), None],
                  [2e-3, 0.0, -1e-3, 1e-7, float(np.nextafter(1e-6, 0.0)), float(np.nextafter(1e-3, 1.0)), NAN, INF,
                   1.0, True, np.True_, "abc", "1e-3", b"1e-3", 1e-3 + 0j, [1e-3]]),
    "creep": _choice(["hybrid", "polach", "fastsim", None], ["kalker", "Hybrid", "", 1]),
    "geometry": (st.one_of(st.just("synthetic"), st.fixed_dictionaries({"conicity": _floats(0.05, 0.6)})),
                 st.sampled_from(["S1002", 3, {"conicity": -1.0}, {"conicity": NAN}, {"foo": 1.0}])),
    "fastsim_grid": _choice([(4, 4), (5, 5), (1, 1), [3, 6], (4.0, 4.0), np.array([4, 4]), (np.int64(2), 8), None],
                            [(0, 0), (0, 4), (4, -1), (101, 4), (4.5, 4), (True, 4), (NAN, 4), ("4", "4"), 3, (4,),
                             (4, 4, 4), "44", np.array([[4, 4]])]),
    "yaw_dampers": (st.sampled_from([True, False, np.True_, np.False_]), st.sampled_from(_NOT_A_BOOL)),
    "carbody_mass": (st.one_of(_real(2e4, 4e4, ints=True), _floats(2e4, 4e4).map(np.float32)),
                     st.sampled_from([0.0, -1.0, NAN, INF, -INF, np.float32("nan"), "heavy", "32000", None, True,
                                      3e4 + 0j, b"3e4", [3e4]])),
    "k_primary_y": (_real(0.0, 1e8, ints=True), st.sampled_from([-1.0, NAN, INF, np.float32("inf"), "1e6", False])),
    # (0, 1]: at most 1 as the env's mu (which the env applies at every reset); the model takes any
    # μ > 0, only the user-facing mu, mu_range and reset option ask μ >= 0.01
    "friction_coefficient": (st.one_of(_real(0.01, 1.0), st.sampled_from([5e-324, 1e-200, 0.005])),
                             st.one_of(st.sampled_from([0.0, -0.3, 1.5, 2.0, NAN, True, "0.3", 0.3 + 0j]),
                                       _NEGATIVE, _above(1.0))),
    "yaw_damper_damping": (_real(0.0, 1e7, ints=True), st.sampled_from([-1.0, NAN, None, "4.9e6"])),
    "k_y": (_real(1e6, 1e9, ints=True), st.sampled_from([-1.0, NAN, INF, "8e7", np.True_])),
    "rigid": (st.sampled_from([True, False, np.False_]), st.sampled_from(_NOT_A_BOOL)),
    "bump_stop_curve": (
        st.sampled_from([_BUMP_STOP_CURVE, [list(p) for p in _BUMP_STOP_CURVE], np.array(_BUMP_STOP_CURVE),
                         ((0.02, 0.0), (0.05, 1e4)), [(0, 0), (1, 600)]]),
        st.sampled_from([3, 3.0, None, "ab", [], [(0.025, 0.0)], [0.025, 0.03], ((1, 2, 3), (4, 5, 6)),
                         ((0.03, 0.0), (0.025, 600.0)), ((0.025, -1.0), (0.03, 600.0)), ((0.025, NAN), (0.03, 600.0)),
                         ((0.025, "0"), (0.03, 600.0)), ((0.025, True), (0.03, 600.0))])),
}


def _parameter_fields():
    """Every other number of VehicleParameters and TrackParameters: valid 0.5–2 × its default
    (0–10^4 where the default is 0) as a float, np.float64 or np.float32; invalid negative, NaN,
    inf, not a real number, and 0 where it must be > 0."""
    out = {}
    for cls in (VehicleParameters, TrackParameters):
        default = cls()
        for f in dataclasses.fields(cls):
            value = getattr(default, f.name)
            if f.name in MODEL_OPTIONS or isinstance(value, bool) or not isinstance(value, float):
                continue
            positive = any(w in f.name for w in ("mass", "inertia", "radius", "semi_", "spacing", "height"))
            valid = _floats(0.5 * value, 2.0 * value) if value > 0 else _floats(0.0, 1e4)
            valid = valid.flatmap(lambda x: st.sampled_from([x, np.float64(x), np.float32(x)]))
            out[f.name] = (valid, st.sampled_from([-1.0, NAN, INF, np.float32("nan"), "1.0", "abc", None, True,
                                                   1 + 0j] + [0.0] * positive))
    return out


PARAMETER_FIELDS = _parameter_fields()
MODEL_OPTIONS_UNKNOWN = ["foo", "Dt", "mu", "speed_kmh", "contact", "yaw_damper"]
#: a model_options that is neither None, a dict nor (name, value) pairs (named "model_options";
#: an empty sequence is no overrides, as None)
MODEL_OPTIONS_NOT_PAIRS = st.sampled_from(["x", "", b"x", 3, 0, 1.5, False, (1, 2), ["dt"], [("dt",)], [(1, 2)],
                                           {1: 2}, {None: 1e-3}, {("dt", 1e-3)}, np.array([["dt", "1e-3"]])])


def _draw_status(draw, spec, want):
    """A status for one entry: ``want`` VALID/INVALID when the spec has it, else any."""
    have = [s for s, strat in zip((VALID, INVALID), spec) if strat is not None]
    if want in have:
        return want
    return draw(st.sampled_from(have)) if want is None else VALID


def _entries(draw, specs: dict, keys, want, unknown_names, bad_key):
    """Values and statuses for ``keys`` of ``specs``: all VALID except ``bad_key``, which gets
    status ``want``; with ``want`` None every entry draws its own status. An entry "?" is an unknown
    name (always INVALID)."""
    values, statuses = {}, {}
    for k in keys:
        if k == "?":
            name = draw(st.sampled_from(unknown_names))
            values[name] = draw(st.sampled_from([1.0, None, "x"]))
            statuses[name] = INVALID
            continue
        status = _draw_status(draw, specs[k], None) if want is None else (
            _draw_status(draw, specs[k], want) if k == bad_key else VALID)
        values[k] = draw(dict(zip((VALID, INVALID), specs[k]))[status])
        statuses[k] = status
    return values, statuses


def _draw_keys(draw, names, want, max_size):
    """Keys to set, and the one that carries status ``want`` (INVALID)."""
    keys = draw(st.lists(st.sampled_from(names), unique=True, min_size=int(want == INVALID), max_size=max_size))
    bad = draw(st.sampled_from(keys)) if keys and want == INVALID else None
    return keys, bad


@st.composite
def model_options(draw, want):
    """(value, statuses) of a model_options keyword with overall status ``want`` (None: any); the
    value a dict, a tuple of (name, value) tuples or a list of [name, value] lists."""
    if want in (INVALID, None) and draw(st.integers(0, 5)) == 0:
        return draw(MODEL_OPTIONS_NOT_PAIRS), {"model_options": INVALID}
    if want in (VALID, None) and draw(st.integers(0, 7)) == 0:
        return draw(st.sampled_from([None, {}])), {"model_options": VALID}  # no overrides
    specs = {**MODEL_OPTIONS, **PARAMETER_FIELDS}

    def usable(names):
        return [k for k in names if specs[k][1] is not None] if want == INVALID else list(names)

    named, fields = usable(MODEL_OPTIONS) + (["?"] if want in (INVALID, None) else []), usable(PARAMETER_FIELDS)
    keys = draw(st.lists(st.sampled_from(named), unique=True, max_size=3)) if named else []
    keys += draw(st.lists(st.sampled_from(fields), unique=True, max_size=2)) if fields else []
    bad = None
    if want == INVALID:
        keys = keys or [draw(st.sampled_from(named + fields))]
        bad = draw(st.sampled_from(keys))
        others = [k for k in specs if k not in keys]
        keys = keys + draw(st.lists(st.sampled_from(others), unique=True, max_size=2))
    values, statuses = _entries(draw, specs, keys, want, MODEL_OPTIONS_UNKNOWN, bad)
    # empty pairs ((), []) mean no overrides: test_empty_model_options_sequence_means_no_overrides
    form = draw(st.sampled_from(["dict", "dict", "tuple", "list"])) if values else "dict"
    value = {"dict": values, "tuple": tuple(sorted(values.items())),
             "list": [[k, v] for k, v in sorted(values.items())]}[form]
    return value, statuses


def _as_dict(mo):
    """model_options as a dict, if it is one or (name, value) pairs with string names."""
    if isinstance(mo, dict):
        return mo
    if isinstance(mo, (tuple, list)) and all(isinstance(p, (tuple, list)) and len(p) == 2 for p in mo):
        return dict(mo)
    return {}


@dataclass
class KwargsCase:
    kwargs: dict
    statuses: dict
    use_make: bool = False
    seed: int = 0


_MO_SPEC = (model_options(VALID), model_options(INVALID))


@st.composite
def kwargs_cases(draw):
    """A subset of the env keywords, each valid or invalid: all valid, exactly one invalid, or each
    its own (the oracle is the statuses)."""
    use_make = draw(st.integers(0, 2)) == 0
    specs = dict(KWARGS) if use_make else {**KWARGS, **VECTOR_KWARGS}
    want = draw(st.sampled_from([VALID, VALID, INVALID, INVALID, None]))
    names = list(specs) + (["?"] if want in (INVALID, None) else [])
    keys = draw(st.lists(st.sampled_from(names), unique=True, max_size=5))
    if draw(st.booleans()):  # model_options in half the cases: it has many entries of its own
        keys.append("model_options")
    if not keys and want == INVALID:
        keys = [draw(st.sampled_from(names + ["model_options"]))]
    bad = draw(st.sampled_from(keys)) if want == INVALID else None
    kwargs, statuses = {}, {}
    for k in keys:
        if k == "model_options":
            w = want if want is None or k == bad else VALID
            status = _draw_status(draw, _MO_SPEC, w)
            value, inner = draw(dict(zip((VALID, INVALID), _MO_SPEC))[status])
            kwargs[k] = value
            statuses.update(inner)
            statuses[k] = INVALID if INVALID in inner.values() else VALID
            continue
        values, st_ = _entries(draw, specs, [k], want, UNKNOWN_NAMES, bad)
        kwargs.update(values)
        statuses.update(st_)
    inner = _as_dict(kwargs.get("model_options"))
    # the detailed contact solves on real profiles: a synthetic geometry is rejected, naming geometry
    if kwargs.get("contact") == "detailed" and "geometry" in inner and statuses.get("geometry") == VALID:
        statuses["geometry"] = statuses["model_options"] = INVALID
    # "semi_active" actuates the yaw dampers: without them the pair is rejected, naming both
    if (kwargs.get("action_mode") == "semi_active" and statuses.get("yaw_dampers") == VALID
            and not inner["yaw_dampers"]):
        statuses["action_mode"] = statuses["yaw_dampers"] = statuses["model_options"] = INVALID
    return KwargsCase(kwargs, statuses, use_make, draw(st.integers(0, 2**31 - 1)))


@settings(max_examples=800, **COMMON)
@given(case=kwargs_cases())
def test_kwargs_rejected_by_name_or_finite_run(case):
    """Issue #21, over the env's keyword arguments (HuntingConfig's, model_options entries, the
    vector env's own, unknown names): ``HuntingVectorEnv(**kwargs)`` or ``gym.make`` either raises
    ValueError/TypeError naming an offending argument (never for valid values), or the env runs —
    reset and three steps of actions beyond the box, with an autoreset/time limit at step 2 — with
    finite observations inside the observation space, finite rewards and finite info arrays."""
    check_kwargs(case.kwargs, case.statuses, use_make=case.use_make, seed=case.seed)


# -- strategies: actions and reset options over shared envs -----------------------------------------
@functools.lru_cache(maxsize=None)
def _shared_env(kind: str):
    """One env per kind for all examples (a rejected input leaves it as it was, which the tests
    check; an accepted one is followed from a fresh reset): "vector" (N = 2, SAME_STEP), "next"
    (N = 2, NEXT_STEP), "single" (gym.make)."""
    if kind == "single":
        return gym.make(ENV_ID, max_episode_steps=2)
    return HuntingVectorEnv(2, max_episode_steps=2,
                            autoreset_mode=AutoresetMode.NEXT_STEP if kind == "next" else AutoresetMode.SAME_STEP)


def _sim_time(env):
    return env.unwrapped.batch.plant.time().copy()


def _last_action(env):
    return np.array(env.unwrapped.last_action, copy=True)


@st.composite
def actions(draw, shape):
    """(action, status) for an env whose action shape is ``shape``."""
    finite = _floats(-1e308, 1e308)
    unit = _floats(-1.0, 1.0)
    kind = draw(st.sampled_from(["unit", "unit", "beyond", "ints", "nonfinite", "shape", "type", "strings", "bools",
                                 "complex"]))
    n = int(np.prod(shape))
    if kind in ("unit", "beyond"):
        values = np.array(draw(st.lists(unit if kind == "unit" else finite, min_size=n, max_size=n))).reshape(shape)
        forms = [lambda a: a, lambda a: a.tolist()] + ([lambda a: a.astype(np.float32)] if kind == "unit" else [])
        return draw(st.sampled_from(forms))(values), VALID
    if kind == "ints":  # integer arrays are numbers
        values = np.array(draw(st.lists(st.sampled_from([-2, -1, 0, 1, 2]), min_size=n, max_size=n))).reshape(shape)
        form = draw(st.sampled_from([np.int8, np.int64, np.uint8, list]))
        if form is list:
            return values.tolist(), VALID
        return (np.abs(values) if form is np.uint8 else values).astype(form), VALID
    if kind == "nonfinite":
        values = np.array(draw(st.lists(unit, min_size=n, max_size=n)))
        idx = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n, unique=True))
        values[idx] = draw(st.sampled_from([NAN, INF, -INF]))
        values = values.reshape(shape)
        return (values.tolist() if draw(st.booleans()) else values), INVALID
    if kind == "shape":
        wrong = [s for s in [(), (4,), (shape[0],), shape + (1,), (shape[0] + 1,) + shape[1:], (1, 4), (0, 4), (4, 4)]
                 if s != shape]
        s = draw(st.sampled_from(wrong))
        return np.array(draw(st.lists(unit, min_size=int(np.prod(s)), max_size=int(np.prod(s))))).reshape(s), INVALID
    if kind == "type":
        ragged = [[0.0] * 4, [0.0] * 3] if len(shape) == 2 else [[0.0], 0.0, 0.0, 0.0]
        return draw(st.sampled_from([None, "abc", {}, ragged, np.full(shape, None, dtype=object),
                                     np.full(shape, "a"), [["left"] * 4] * 2, set()])), INVALID
    # bools, strings (also numeric ones), bytes and complex numbers are not numbers: named "action"
    values = np.array(draw(st.lists(unit, min_size=n, max_size=n))).reshape(shape)
    if kind == "bools":
        return draw(st.sampled_from([lambda a: a > 0, lambda a: (a > 0).tolist()]))(values), INVALID
    if kind == "complex":
        return values + draw(st.sampled_from([0j, 1j])), INVALID
    return draw(st.sampled_from([lambda a: a.astype(str), lambda a: a.astype(bytes),
                                 lambda a: np.full(shape, "0.5")]))(values), INVALID


@settings(max_examples=300, **COMMON)
@given(data=st.data(), kind=st.sampled_from(["vector", "next", "single"]), seed=st.integers(0, 2**31 - 1))
def test_actions_rejected_by_name_or_clipped_and_finite(data, kind, seed):
    """Issue #21, over actions (right and wrong shapes, NaN/inf entries, huge values, None, lists,
    integer, bool, string, bytes and complex dtypes) on a shared env: ``step`` either raises
    ValueError/TypeError naming "action" and leaves the env untouched (same simulated time and last
    action, and it steps on), or — the spec: "actions outside are clipped, non-finite actions raise
    ValueError" — the env applies the action clipped to [-1, 1] and its observation, reward and
    info are finite."""
    env = _shared_env(kind)
    vector = kind != "single"
    env.reset(seed=seed)
    shape = env.action_space.shape
    action, status = data.draw(actions(shape), label="action")
    t0, a0 = _sim_time(env), _last_action(env)
    try:
        out = env.step(action)
    except (ValueError, TypeError) as exc:
        assert status != VALID, f"valid action {action!r} rejected: {exc}"
        _assert_rejection_names(exc, {"action", "actions"}, f"action {action!r:.200}")
        np.testing.assert_array_equal(_sim_time(env), t0)
        np.testing.assert_array_equal(_last_action(env), a0)
        _assert_step(env, env.step(np.zeros(shape)), vector)
        return
    assert status != INVALID, f"invalid action accepted: {action!r}"
    _assert_step(env, out, vector)
    np.testing.assert_array_equal(_last_action(env), np.clip(np.asarray(action, dtype=float), -1.0, 1.0))
    _assert_step(env, env.step(action), vector)  # the time limit (2) ends the episode here


def _numbers(lo, hi, shape):
    elements = st.one_of(_floats(lo, hi), st.sampled_from([lo, hi]))
    if shape == ():
        return elements.flatmap(lambda x: st.sampled_from([x, np.float64(x)]))
    n = int(np.prod(shape))
    return st.lists(elements, min_size=n, max_size=n).map(lambda v: np.array(v).reshape(shape)).flatmap(
        lambda a: st.sampled_from([a, a.tolist()]))


def _option_spec(key, n):
    """(valid, invalid) of one reset option for N = n members."""
    if key in ("speed_kmh", "mu"):
        lo, hi = (1.0, 600.0) if key == "speed_kmh" else (0.01, 1.0)
        shapes, wrong = [(), (n,)], [(n + 1,), (1, 1), (4,), (n, 4)]
        wrong = [s for s in wrong if s not in shapes]
        valid = st.sampled_from(shapes).flatmap(lambda s: _numbers(lo, hi, s))
        if key == "speed_kmh":
            valid = st.one_of(valid, st.integers(1, 600).flatmap(lambda i: st.sampled_from([i, np.int64(i)])))
        invalid = st.one_of(
            st.sampled_from(wrong).flatmap(lambda s: _numbers(lo, hi, s)),
            st.sampled_from([0.0, float(np.nextafter(lo, 0.0)), lo / 2, 5e-324, -1.0, float(np.nextafter(hi, INF)),
                             hi * 1.001, 1e308, NAN, INF, -INF, None, "abc", str(hi), True, np.True_, hi + 0j, b"1",
                             [hi, "x"], {}, np.ones(n, bool), np.full(n, str(hi))]),
            st.sampled_from(shapes[1:]).flatmap(lambda s: _numbers(lo, hi, s)).map(
                lambda a: np.where(np.arange(n) == 0, NAN, a)),
            st.sampled_from(shapes[1:]).flatmap(lambda s: _numbers(lo, hi, s)).map(
                lambda a: np.where(np.arange(n) == n - 1, lo * 0.99, a)),  # one member just below
        )
        return valid, invalid
    shapes, wrong = [(4,), (n, 4)], [(), (n,), (4, n), (3,), (n, 4, 1), (n + 1, 4)]
    wrong = [s for s in wrong if s not in shapes]
    valid = st.sampled_from(shapes).flatmap(lambda s: _numbers(-0.02, 0.02, s))
    invalid = st.one_of(
        st.sampled_from(wrong).flatmap(lambda s: _numbers(-0.02, 0.02, s)),
        st.sampled_from(shapes).flatmap(lambda s: _numbers(-0.02, 0.02, s)).map(
            lambda a: np.where(np.arange(4) == 1, 0.0201, np.asarray(a))),  # just outside ±0.02
        st.sampled_from([None, "abc", 0.0, [0.0] * 4 + ["x"], {}, np.array(["0.001"] * 4), np.zeros(4, bool),
                         np.zeros((n, 4), bool).tolist(), np.zeros(4, complex)]),
    )
    return valid, invalid


#: keys that are not reset options
UNKNOWN_OPTIONS = ["speed", "Mu", "seed", "lateral_velocity", 0, "reset"]


@st.composite
def reset_options(draw, n: int, vector: bool):
    """(options, statuses) for an env with N = n members; "options" is a non-dict options."""
    if draw(st.integers(0, 7)) == 0:
        options = draw(st.sampled_from([1, "speed_kmh", [("mu", 0.3)], ("mu",), 0.3, np.array([0.3]), []]))
        return options, {"options": INVALID}
    specs = {k: _option_spec(k, n) for k in ("speed_kmh", "mu", "lateral", "yaw")}
    if vector:
        # an all-False mask restarts nobody, but the other options are checked all the same
        specs["reset_mask"] = (
            st.lists(st.booleans(), min_size=n, max_size=n).map(lambda v: np.array(v)).flatmap(
                lambda a: st.sampled_from([a, a.tolist()]) if a.any() else st.just(a)),
            st.sampled_from([np.ones(n, int), np.ones(n + 1, bool), np.ones((n, 1), bool), None, "all", True]))
    want = draw(st.sampled_from([VALID, VALID, INVALID, None]))
    names = list(specs) + (["?"] if want in (INVALID, None) else [])
    keys, bad = _draw_keys(draw, names, want, 5)
    unknown = UNKNOWN_OPTIONS + ([] if vector else ["reset_mask"])  # the single env has no partial reset
    return _entries(draw, specs, keys, want, unknown, bad)


@settings(max_examples=300, **COMMON)
@given(data=st.data(), kind=st.sampled_from(["vector", "next", "single"]), seed=st.integers(0, 2**31 - 1))
def test_reset_options_rejected_by_name_or_applied_and_finite(data, kind, seed):
    """Issue #21, over ``reset(options=...)`` (speed_kmh, mu as scalars or (N,), lateral, yaw as
    (4,) or (N, 4), the vector env's reset_mask; NaN, out-of-range, wrong shapes, bool, string and
    complex values, unknown keys, non-dict options) on a shared env: ``reset`` either raises
    ValueError/TypeError naming the key (or "options") and leaves the simulation untouched — also
    when the reset_mask restarts nobody — or it applies the options — the members' speed, μ and
    wheelset lateral displacement are the given ones — with a finite observation and info, and two
    steps stay finite."""
    env = _shared_env(kind)
    vector = kind != "single"
    n = env.num_envs if vector else 1
    env.reset(seed=seed)
    env.step(np.zeros(env.action_space.shape))
    options, statuses = data.draw(reset_options(n, vector), label="options")
    t0 = _sim_time(env)
    flagged = {k for k, s in statuses.items() if s != VALID}
    try:
        obs, info = env.reset(seed=seed + 1, options=options)
    except (ValueError, TypeError) as exc:
        _assert_rejection_names(exc, flagged, f"options {options!r:.300}")
        assert _names_in(str(exc), {"options"}), f"message does not say 'options': {exc}"
        np.testing.assert_array_equal(_sim_time(env), t0)
        _assert_step(env, env.step(np.zeros(env.action_space.shape)), vector)
        return
    assert not flagged, f"invalid options accepted: {options!r} {statuses}"
    _assert_obs(env, obs)
    _assert_finite_info(info)
    mask = np.asarray(options.get("reset_mask", np.ones(n, bool)), bool) if options else np.ones(n, bool)
    info_n = {k: np.reshape(v, (n,) + np.shape(v)[1:] if vector else (1,) + np.shape(v)) for k, v in info.items()
              if not k.startswith("_")}
    np.testing.assert_array_equal(info_n["sim_time"][mask], 0.0)
    for key, got, scale in (("speed_kmh", "speed", 1 / 3.6), ("mu", "mu", 1.0), ("lateral", "wheelset_lateral", 1.0)):
        if options and key in options:
            want = np.broadcast_to(np.asarray(options[key], float) * scale, info_n[got].shape)
            np.testing.assert_allclose(info_n[got][mask], want[mask], rtol=1e-12, atol=1e-15)
    for _ in range(2):
        _assert_step(env, env.step(np.zeros(env.action_space.shape)), vector)


# -- regression tests: the inputs that broke the property before issue #21's fixes -------------------
@pytest.mark.parametrize("kwargs", [dict(speed_range_kmh=400.0), dict(mu_range=0.3), dict(damping_range=1e6),
                                    dict(speed_range_kmh=("a", "b")), dict(mu_range=(None, 0.4)),
                                    dict(mu_range=("0.1", "0.2")), dict(speed_range_kmh="ab")],
                         ids=["speed_range_scalar", "mu_range_scalar", "damping_range_scalar",
                              "speed_range_strings", "mu_range_none", "mu_range_numeric_strings",
                              "speed_range_string"])
def test_range_keyword_not_a_pair_is_rejected_by_name(kwargs):
    """Issue #21: a range keyword that is not a pair of numbers is rejected with a ValueError
    naming it (it used to escape as "'int' object is not iterable" and the like)."""
    assert_rejected(kwargs, next(iter(kwargs)))


@pytest.mark.parametrize("kwargs", [dict(control_hz="100"), dict(disturbance="0.001"), dict(force_limit="2e4"),
                                    dict(power_reference="5e4"), dict(effort_weight="0.1"),
                                    dict(failure_penalty="100"), dict(torque_limit="1e4", action_mode="suspension"),
                                    dict(speed_kmh="410"), dict(speed_kmh=" 300 ")],
                         ids=lambda kw: next(iter(kw)))
def test_numeric_string_keyword_is_rejected_by_name(kwargs):
    """Issue #21: a numeric string where a number is expected is rejected naming the keyword (it
    used to pass the range check unconverted and fail at the first arithmetic)."""
    assert_rejected(kwargs, next(iter(kwargs)))


@pytest.mark.parametrize("kwargs", [dict(mu=True), dict(mu=np.True_), dict(mu="0.3"),
                                    dict(mu="0.3", mu_range=(0.03, 0.09)), dict(speed_kmh=True), dict(mu=0.3 + 0j)],
                         ids=["bool", "numpy_bool", "string", "string_with_range", "speed_bool", "complex"])
def test_bool_string_or_complex_number_keyword_is_rejected_by_name(kwargs):
    """Issue #21: mu=True or mu="0.3" is rejected naming mu (it used to be stored as given, so the
    batch kept a bool or string μ array); likewise a bool speed and a complex μ."""
    assert_rejected(kwargs, next(iter(kwargs)))


@pytest.mark.parametrize("action_mode", ["semi_active", "yaw_damper"])
def test_damping_range_none_is_rejected_by_name(action_mode):
    """Issue #21: damping_range=None (which has no None meaning) is rejected naming damping_range,
    whatever the action mode (semi_active used to fail at the first step)."""
    assert_rejected(dict(damping_range=None, action_mode=action_mode), "damping_range")


@pytest.mark.parametrize("value", ["heavy", None, "32000", True, b"32000"],
                         ids=["word", "none", "numeric_string", "bool", "bytes"])
def test_model_parameter_not_a_number_is_rejected_by_name(value):
    """Issue #21: model_options={"carbody_mass": <not a number>} is rejected naming carbody_mass
    (it used to skip the parameter check and fail in the model builder)."""
    assert_rejected(dict(model_options={"carbody_mass": value}), "carbody_mass")


@pytest.mark.parametrize("value", [1, "no", None, 0.0])
def test_model_bool_field_not_a_bool_is_rejected_by_name(value):
    """Issue #21: a bool field of the parameters (yaw_dampers) takes True or False only."""
    assert_rejected(dict(model_options={"yaw_dampers": value}), "yaw_dampers")


@pytest.mark.parametrize("grid", [(0, 0), 3, (-1, 4), (4.5, 4), (101, 101), (4,)],
                         ids=["zero", "scalar", "negative", "fractional", "too_fine", "one_number"])
def test_bad_fastsim_grid_is_rejected_by_name(grid):
    """Issue #21: a model_options fastsim_grid that is not two integers in [1, 100] is rejected
    naming fastsim_grid (zero used to raise ZeroDivisionError, a negative or fractional grid was
    accepted silently)."""
    assert_rejected(dict(model_options={"fastsim_grid": grid, "creep": "fastsim"}), "fastsim_grid")


def test_numeric_string_model_dt_is_rejected_by_name():
    """Issue #21: model_options={"dt": "1e-3"} is rejected naming dt (it used to stay a string)."""
    assert_rejected(dict(model_options={"dt": "1e-3"}), "dt")


@pytest.mark.parametrize("contact", ["fast", "detailed"])
def test_smallest_documented_model_dt_runs_finite(contact):
    """Issue #21: the smallest integrator step of the documented range [1e-6, 1e-3] s runs finite,
    with either contact (its detailed_every of 2000 used to be rejected, naming detailed_every)."""
    env = check_kwargs(dict(model_options={"dt": 1e-6}, control_hz=1000.0, contact=contact), {}, steps=1)
    assert env.unwrapped._batch.plant.model.dt == 1e-6


@pytest.mark.parametrize("value", [1.5, 2.0, 0.0, -0.3], ids=["above_one", "two", "zero", "negative"])
def test_friction_coefficient_outside_its_range_is_rejected_by_name(value):
    """Issue #21: a model_options friction_coefficient outside (0, 1] (at most 1 as the env's mu) is
    rejected naming friction_coefficient (in (1, 2] it used to pass VehicleParameters and fail in
    static_state, naming "mu")."""
    assert_rejected(dict(model_options={"friction_coefficient": value}), "friction_coefficient")


@pytest.mark.parametrize("curve", [3, [], [(0.025, 0.0)], ((0.025, "0"), (0.03, 600.0)), None],
                         ids=["scalar", "empty", "one_pair", "string_force", "none"])
def test_bump_stop_curve_not_pairs_is_rejected_by_name(curve):
    """Issue #21: a bump_stop_curve that is not ≥ 2 pairs of numbers is rejected naming it
    (3 used to raise "object of type 'int' has no len()")."""
    assert_rejected(dict(model_options={"bump_stop_curve": curve}), "bump_stop_curve")


@pytest.mark.parametrize("value", [(1, 2), "", 0, False, ["dt"], [(1, 2)]],
                         ids=["tuple_of_ints", "empty_string", "zero", "false", "list_of_names", "int_names"])
def test_model_options_not_pairs_is_rejected_by_name(value):
    """Issue #21: a model_options that is neither None, a dict nor (name, value) pairs is rejected
    naming model_options ((1, 2) used to raise dict()'s "cannot convert dictionary update sequence
    element #0 to a sequence")."""
    assert_rejected(dict(model_options=value), "model_options")


@pytest.mark.parametrize("value", [None, {}, (("dt", 1e-3),), [["dt", 1e-3]], [("creep", "polach")]],
                         ids=["none", "empty_dict", "tuple_pairs", "list_pairs", "list_tuple_pair"])
def test_model_options_none_dict_or_pairs_are_accepted(value):
    """Issue #21: model_options None (no overrides), a dict or a sequence of (name, value) pairs."""
    check_kwargs(dict(model_options=value), {}, steps=1)


@pytest.mark.parametrize("geometry", ["synthetic", {"conicity": 0.3}], ids=["synthetic", "dict"])
def test_detailed_contact_with_synthetic_geometry_is_rejected_naming_geometry(geometry):
    """Issue #21: the detailed contact with the synthetic coned-tread table is rejected naming
    geometry (it used to raise AttributeError "'NoneType' object has no attribute 'track'")."""
    assert_rejected(dict(contact="detailed", model_options={"geometry": geometry}), "geometry")


@pytest.mark.parametrize("mode, want", [("same_step", AutoresetMode.SAME_STEP), ("next_step", AutoresetMode.NEXT_STEP),
                                        ("SameStep", AutoresetMode.SAME_STEP), (AutoresetMode.NEXT_STEP,
                                                                                AutoresetMode.NEXT_STEP)])
def test_documented_autoreset_mode_names_are_accepted(mode, want):
    """Issue #21: the documented autoreset_mode spellings ("same_step", "next_step", which the
    error message gives) are accepted, as are gymnasium's, and select that mode."""
    env = check_kwargs(dict(autoreset_mode=mode), {})
    assert env.autoreset_mode is want and env.metadata["autoreset_mode"] is want


@pytest.mark.parametrize("value", [True, np.True_, False])
def test_bool_max_episode_steps_is_rejected_by_name(value):
    """Issue #21: max_episode_steps=True is not the integer 1."""
    assert_rejected(dict(max_episode_steps=value), "max_episode_steps")


@pytest.mark.parametrize("where", ["kwarg", "option"])
def test_subnormal_speed_is_rejected_naming_speed_kmh(where):
    """Issue #21: speed_kmh=5e-324 is below the range [1, 600] km/h and rejected naming speed_kmh
    (it used to underflow to 0 m/s and be rejected naming the internal "speed")."""
    if where == "kwarg":
        assert_rejected(dict(speed_kmh=5e-324), "speed_kmh")
    else:
        assert_reset_rejected({"speed_kmh": 5e-324}, "speed_kmh")


@pytest.mark.parametrize("where", ["kwarg", "option"])
def test_tiny_mu_is_rejected_naming_mu(where):
    """Issue #21: mu=1e-200 is below the range [0.01, 1] and rejected naming mu (it used to give
    NaN info['contact_force'] at reset and diverge)."""
    if where == "kwarg":
        assert_rejected(dict(mu=1e-200), "mu")
    else:
        assert_reset_rejected({"mu": 1e-200}, "mu")


@pytest.mark.parametrize("kwargs", [dict(mu=5e-324), dict(mu_range=(5e-324, 0.3))], ids=["mu", "mu_range"])
def test_detailed_contact_subnormal_mu_is_rejected_naming_mu(kwargs):
    """Issue #21: the detailed contact at a subnormal μ is rejected naming it (it used to raise
    SystemError from the numba kernel)."""
    assert_rejected(dict(contact="detailed", **kwargs), next(iter(kwargs)))


@pytest.mark.parametrize("value", [np.float32("nan"), np.float64("inf"), np.float16("-inf")],
                         ids=["float32_nan", "float64_inf", "float16_-inf"])
def test_numpy_non_finite_model_parameter_is_rejected_by_name(value):
    """Issue #21: a NaN model parameter is rejected naming it, whatever its numeric type (a numpy
    float32 NaN used to skip the check and give NaN info['contact_force'])."""
    assert_rejected(dict(model_options={"carbody_mass": value}), "carbody_mass")


@pytest.mark.parametrize("value", [1e-310, 0.5, 2e9], ids=["subnormal", "half_a_watt", "above_1e9"])
def test_power_reference_outside_its_range_is_rejected_by_name(value):
    """Issue #21: a power_reference outside [1, 1e9] W is rejected naming it (1e-310 used to be
    accepted and give reward -inf)."""
    assert_rejected(dict(power_reference=value), "power_reference")


def test_range_edges_are_accepted_and_run_finite():
    """Issue #21: the documented ranges are closed: speed 1 and 600 km/h, μ 0.01 and 1, P_ref 1 W
    and 1e9 W, and degenerate ranges (low == high) at the edges."""
    for kwargs in (dict(speed_kmh=1.0, mu=0.01, power_reference=1.0, model_options={"friction_coefficient": 0.01}),
                   dict(speed_kmh=600, mu=1, power_reference=1e9, model_options={"friction_coefficient": 1.0}),
                   dict(speed_range_kmh=(1.0, 1.0), mu_range=[0.01, 0.01], damping_range=(0.0, 0.0),
                        action_mode="semi_active"),
                   dict(speed_range_kmh=np.array([600.0, 600.0]), mu_range=(1.0, 1.0), damping_range=(1e9, 1e9),
                        action_mode="semi_active")):
        check_kwargs(kwargs, {}, steps=1)


def test_numpy_scalar_keywords_are_stored_as_floats():
    """Issue #21: numpy scalars are numbers, stored as Python floats (so nothing reaches the batch
    as a numpy or bool array of the wrong dtype)."""
    config = HuntingEnv(speed_kmh=np.float32(300.0), mu=np.float64(0.25), control_hz=np.int64(200),
                        power_reference=np.int64(50_000), mu_range=np.array([0.1, 0.2]),
                        model_options={"carbody_mass": np.float32(3e4), "yaw_dampers": np.False_}).config
    for name in ("speed_kmh", "mu", "control_hz", "power_reference"):
        assert type(getattr(config, name)) is float, (name, type(getattr(config, name)))
    assert config.mu_range == (0.1, 0.2) and all(type(x) is float for x in config.mu_range)


def test_reset_options_checked_with_all_false_mask():
    """Issue #21: reset options are validated even when reset_mask restarts nobody (they used to be
    ignored unread), and the rejection leaves the batch as it was."""
    env = HuntingVectorEnv(2, max_episode_steps=2)
    env.reset(seed=0)
    env.step(np.zeros((2, 4)))
    t0 = _sim_time(env)
    for options, name in (({"mu": NAN}, "mu"), ({"speed_kmh": 0.5}, "speed_kmh"), ({"lateral": "x"}, "lateral"),
                          ({"colour": 1}, "colour")):
        with pytest.raises(ValueError) as info:
            env.reset(options={**options, "reset_mask": np.zeros(2, bool)})
        _assert_rejection_names(info.value, {name}, f"options {options!r}")
        np.testing.assert_array_equal(_sim_time(env), t0)
    env.reset(options={"mu": 0.2, "reset_mask": np.zeros(2, bool)})  # valid: accepted, restarts nobody
    np.testing.assert_array_equal(_sim_time(env), t0)


def test_single_env_rejects_like_vector():
    """Issue #21 (anchor for the properties above): the single env and the vector env reject the
    same bad keyword with the same named message."""
    with pytest.raises(ValueError, match=r"^control_hz: must lie in \[1.0, 10000.0\]") as single:
        HuntingEnv(control_hz=0.5)
    with pytest.raises(ValueError, match=r"^control_hz") as vector:
        HuntingVectorEnv(2, control_hz=0.5)
    assert str(single.value) == str(vector.value)


# -- inputs found by the property tests after the first round of fixes (issue #21) ---------------------
@pytest.mark.parametrize("kwargs", [dict(speed_range_kmh=np.array(300.0)), dict(mu_range=np.array(0.3)),
                                    dict(damping_range=np.array(1e6)), dict(mu_range={0.1, 0.2}),
                                    dict(speed_range_kmh={100.0: "low", 200.0: "high"})],
                         ids=["speed_range_0d_array", "mu_range_0d_array", "damping_range_0d_array", "mu_range_set",
                              "speed_range_dict"])
def test_range_keyword_unsized_or_unordered_is_rejected_by_name(kwargs):
    """Issue #21: a range keyword that is a 0-d array, a set or a dict is not a pair: rejected
    naming it."""
    assert_rejected(kwargs, next(iter(kwargs)))


@pytest.mark.parametrize("name, value", [("fastsim_grid", np.array(4)), ("bump_stop_curve", np.array(3.0))])
def test_model_option_0d_array_is_rejected_by_name(name, value):
    """Issue #21: a 0-d numpy array where a sequence is expected is rejected naming the entry."""
    assert_rejected(dict(model_options={name: value, "creep": "fastsim"}), name)


def test_empty_model_options_sequence_means_no_overrides():
    """Issue #21: model_options=[] or () is an empty sequence of (name, value) pairs: no overrides,
    the same model as None."""
    from rail_env.envs.config import HuntingConfig

    assert HuntingConfig.from_kwargs(model_options=[]) == HuntingConfig.from_kwargs(model_options=()) \
        == HuntingConfig.from_kwargs(model_options=None) == HuntingConfig()


@pytest.mark.parametrize("where", ["keyword", "range", "model_parameter", "reset_option", "action"])
def test_int_too_large_for_a_float_is_rejected_by_name(where):
    """Issue #21: an integer beyond the float range (10**400) is out of every range: rejected naming
    the argument."""
    huge = 10**400
    if where == "keyword":
        assert_rejected(dict(force_limit=huge), "force_limit")
    elif where == "range":
        assert_rejected(dict(speed_range_kmh=(1, huge)), "speed_range_kmh")
    elif where == "model_parameter":
        assert_rejected(dict(model_options={"carbody_mass": huge}), "carbody_mass")
    elif where == "reset_option":
        assert_reset_rejected({"speed_kmh": huge}, "speed_kmh")
    else:
        env = HuntingVectorEnv(2, max_episode_steps=2)
        env.reset(seed=0)
        with pytest.raises(ValueError, match="action"):
            env.step([[huge] * 4] * 2)
