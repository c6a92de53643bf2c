"""Time integration: classical explicit Runge–Kutta 4 at a fixed step, batched over coaches.

Why explicit RK4. The stiffest motion is the wheelset bouncing and rolling on the Hertz contact
against the track body (k ≈ 2 × 1.5 GN/m between 1813 kg and 1306 kg: ≈ 320 Hz, ω ≈ 2000 1/s)
and, in flange contact, the same laterally; the creep damping f/V (spin: ≈ 430 1/s at 410 km/h,
growing as 1/V) and the yaw dampers' blow-off branch (k_s/c2 = 800 1/s) come next. RK4's
stability interval is 2.79/dt on the negative real axis and ±2.83i/dt on the imaginary axis, so
0.5 ms (ωh ≈ 1, where RK4 damps the contact mode by < 1 % per step) is stable with margin and
1 ms (ωh ≈ 2, stable on the tread, but the 300 Hz contact vibration is damped numerically by
≈ 25 % per step; see below for flange impacts) is the fastest usable step. Below the speed
where λ_creep·dt > 1.5 the step is sub-divided automatically (`_substeps`). An implicit method
would allow larger steps only with Jacobians of the non-smooth contact at every step and would
damp the flange impacts numerically; explicit keeps the right-hand side lean (≈ 1.8–1.9 µs per
coach, 129–139 coach-seconds per wall second at 1 ms on one core), which is what the speed
budget needs. The friction bristle state is projected back onto |σ0 z| ≤ M0 after each step.

Measured (halve dt, compare; ``tests/mbs/test_integrator.py``): a coach kicked by 2 mm at
200 km/h, wheelset lateral displacement after 0.3 s against dt = 62.5 µs: max error 3.2 µm
(dt = 1 ms), 0.39 µm (0.5 ms), 0.19 µm (0.25 ms), 0.12 µm (0.125 ms) — 3rd order from 1 to
0.5 ms, then limited by the kinks of the tabulated contact geometry (grid 20 µm). In the
flange-contact limit cycle at 410 km/h (6 s, last 4 s) dt = 0.1 / 0.5 / 1 ms give amplitudes
7.41 / 7.41 / 7.39–7.44 mm, frequency 5.90 Hz for all three and mean frictional power
76.5 / 76.4–77.4 / 76.6–77.1 kW (the trajectories themselves decorrelate after the first flange
impacts, as a non-smooth system's do); dt = 2 ms diverges.

Eigenvalues of the finite-difference Jacobian at 120 states of that limit cycle: the fastest
damped modes reach |λ| ≈ 2000–2800 1/s on the tread (|λ|·1 ms ≤ 2.8, inside RK4's region), but
at a few flange-impact states a lightly damped 645 Hz mode appears (λ ≈ −70 ± 4050i 1/s: |λ|h
= 4.1 at 1 ms, outside RK4's region; 2.0 at 0.5 ms, inside). At 1 ms that mode is amplified for
the few steps an impact lasts and then decays again with the tread modes — hence the measured
agreement above, but also why 0.5 ms stays rail_env.mbs's default (every linearised mode
resolved) and 1 ms is the environment's (rail_env.envs: half the cost, limit-cycle measures
within 0.5 %).

``advance`` integrates N coaches over ``n_sub`` steps in one numba call, parallel over the batch
(prange), running the `monitors` after every step: divergence (non-finite or out-of-bounds
state: the member is frozen at its last finite state and flagged) and derailment (Nadal Y/Q
above the limit for ``nadal_time``, or the wheel offset beyond the flange-climb limit).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numba import njit, prange

from rail_env.mbs.forces.friction_yaw import project
from rail_env.mbs.forces.wheel_rail import O_P
from rail_env.mbs.monitors import derailment, divergence, nadal_limit
from rail_env.mbs.rhs import _work, rhs, rhs_inline

#: minimum running speed the run-down is clamped to [m/s] (creepages divide by V)
V_MIN = 1.0
#: batches at least this large are integrated in parallel over the members (numba prange)
PARALLEL_THRESHOLD = 4


@njit(cache=True, inline="always")
def rk4_step(A, y, V, Vdot, u, mu, hq, hw, dt, k1, k2, k3, k4, yt, w, e_fric, start, k1_ready=False):
    """One RK4 step of length dt [s] in place on y; adds the frictional energy of the step
    (RK-weighted) per wheel into e_fric (n_ws, 2) [J]; copies the per-wheel outputs at the start
    of the step into ``start`` (n_ws, 2, N_OUT). ``k1_ready``: k1 and the outputs in w already
    hold the right-hand side at (y, V, Vdot) (the previous sample's end-state evaluation in
    `_record_samples`), so stage 0 reuses them instead of evaluating it again (the same
    numbers: the trajectory keeps its bits)."""
    n = y.shape[0]
    # one call site of the right-hand side (it is inlined): stages c = 0, ½, ½, 1
    for stage in range(4):
        if stage == 0:
            for i in range(n):
                yt[i] = y[i]
            k = k1
            c = 0.0
        elif stage == 1:
            for i in range(n):
                yt[i] = y[i] + 0.5 * dt * k1[i]
            k = k2
            c = 0.5
        elif stage == 2:
            for i in range(n):
                yt[i] = y[i] + 0.5 * dt * k2[i]
            k = k3
            c = 0.5
        else:
            for i in range(n):
                yt[i] = y[i] + dt * k3[i]
            k = k4
            c = 1.0
        if stage != 0 or not k1_ready:
            rhs_inline(A, yt, V + c * dt * Vdot, Vdot, u, mu, hq, hw, k, w)
        if stage == 0:  # (element-wise: a slice assignment may allocate, and the loop runs without NRT)
            wh = w[1]
            for i in range(wh.shape[0]):
                for j in range(wh.shape[1]):
                    for m in range(wh.shape[2]):
                        start[i, j, m] = wh[i, j, m]
        _acc_power(w[1], dt * (1.0 if stage == 0 or stage == 3 else 2.0) / 6.0, e_fric)
    h = dt / 6.0
    for i in range(n):
        y[i] += h * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True, inline="always")
def _acc_power(wheel, h, e):
    for i in range(wheel.shape[0]):
        for j in range(2):
            e[i, j] += h * wheel[i, j, O_P]


# The sub-step loop is compiled without numba's reference counting (_nrt=False; it allocates
# nothing, the scratch comes from `_scratch`, once per thread block). With it, every inlined call that passes the
# model tuple A (~45 arrays) increments and decrements one atomic counter per array, which
# perf sampling put at 28 % of the step, and the two threads of `advance` contend for those
# counters (shared arrays): 2.9 -> 2.2 us per right-hand side, batch scaling 1.5 -> 1.8x.
# error_model="numpy": a division by zero gives inf/nan, which the divergence check below turns
# into a flagged member, instead of a ZeroDivisionError that would stop the whole batch.
@njit(cache=True, _nrt=False, error_model="numpy")
def _substeps(A, y, t, speed, rate, u, mu, hq, hw, n_sub, dt, timer, flags, k1, k2, k3, k4, yt, y0, w,
              start, e_fric, k1_ready=False):
    """The ``n_sub`` steps of `_advance_one` on preallocated scratch (k1..k4, yt, y0 (n_y,), w the
    `_work` tuple, start (n_ws, 2, N_OUT), e_fric (n_ws, 2)); returns the number of steps done.
    ``k1_ready``: k1 and w hold the right-hand side at the current state with V = max(speed,
    V_MIN) and rate (see `rk4_step`)."""
    n_y = y.shape[0]
    n_fr0 = 2 * A.n_q + A.n_yd
    done = 0
    nadal = nadal_limit(A, mu)
    for s in range(n_sub):
        # creepages divide by V: a member at (or set to) standstill runs at V_MIN
        V = max(speed[0], V_MIN)
        Vd = rate[0]
        if V + Vd * dt < V_MIN:
            Vd = 0.0
        for i in range(n_y):
            y0[i] = y[i]
        # creep damping grows as 1/V: sub-divide the step at low speed so that λ h <= 1.5
        n_in = int(np.ceil(A.creep_rate * dt / (1.5 * max(V, V_MIN))))
        h = dt / n_in
        for j in range(n_in):
            reuse = k1_ready and s == 0 and j == 0 and Vd == rate[0]
            rk4_step(A, y, V + j * h * Vd, Vd, u, mu, hq, hw, h, k1, k2, k3, k4, yt, w, e_fric, start, reuse)
        project(A, y[n_fr0:])
        bad = divergence(A, y)                            # monitor: divergence
        if bad:
            for i in range(n_y):
                y[i] = y0[i]
            flags[1] = 1
            flags[2] = bad
            break
        speed[0] = V + Vd * dt
        t[0] += dt
        done += 1
        derailment(A, start, nadal, dt, timer, flags)     # monitor: at the (last inner) step's start
    return done


@njit(cache=True)
def _scratch(A, n_y, wheel_shape, power_shape):
    """Work arrays of `_advance_one`, allocated once per thread and call, not per member:
    (k (6, n_y): k1..k4, the stage state and the state at the start of a step; w the `_work`
    tuple; start (n_ws, 2, N_OUT); e_fric (n_ws, 2))."""
    return np.empty((6, n_y)), _work(A), np.zeros(wheel_shape), np.zeros(power_shape)


class Members(NamedTuple):
    """What the integrator reads and advances per member (batch axis first, in place)."""

    y: np.ndarray  #: (N, n_y) state vectors
    t: np.ndarray  #: (N,) time [s]
    speed: np.ndarray  #: (N,) running speed V [m/s]
    rate: np.ndarray  #: (N,) its rate dV/dt [m/s²]
    u: np.ndarray  #: (N, n_act) actuator commands, held over the call
    mu: np.ndarray  #: (N,) friction coefficients [-]
    hq: np.ndarray  #: (N, n_q) held generalised-force corrections (`rhs.held_corrections`)
    hw: np.ndarray  #: (N, n_ws, 2, N_OUT) held wheel-output corrections
    timer: np.ndarray  #: (N, n_ws, 2) Nadal timers [s]
    flags: np.ndarray  #: (N, 3) int64 [derailed, diverged, reason]


class Outputs(NamedTuple):
    """What the integrator writes per member at the end state (batch axis first)."""

    wheel: np.ndarray  #: (N, n_ws, 2, N_OUT) wheel–rail element outputs
    branch: np.ndarray  #: (N, n_ws, 2, n_branch, 4) per patch N [N], a, b [m], p0 [Pa]
    stroke: np.ndarray  #: (N, n_yd) yaw-damper strokes [m]
    force: np.ndarray  #: (N, n_yd) yaw-damper forces [N]
    acc: np.ndarray  #: (N, n_q) accelerations
    power: np.ndarray  #: (N, n_ws, 2) frictional power averaged over the call [W]


# without reference counting, as `_substeps` and for the same reason: its calls pass the model
# tuple A (to `_substeps` and `rhs`) once per member and call. Inlined into its callers: as a
# call of its own, once per recorded sample, it made simulate 4 % slower (interleaved A/B)
@njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def _advance_one(A, B, O, m, n_sub, dt, scratch, k1_ready=False):
    """Advance member m of the `Members` B by n_sub steps, its outputs into the `Outputs` O;
    scratch from `_scratch`. ``k1_ready``: the scratch still holds this member's end-state
    right-hand side of the previous call, nothing having changed since (`_record_samples`)."""
    k, w, start, e_fric = scratch
    for i in range(e_fric.shape[0]):
        for j in range(e_fric.shape[1]):
            e_fric[i, j] = 0.0
    y = B.y[m]
    speed = B.speed[m:m + 1]
    rate = B.rate[m:m + 1]
    u = B.u[m]
    mu = B.mu[m]
    hq = B.hq[m]
    hw = B.hw[m]
    done = _substeps(A, y, B.t[m:m + 1], speed, rate, u, mu, hq, hw, n_sub, dt, B.timer[m], B.flags[m], k[0], k[1],
                     k[2], k[3], k[4], k[5], w, start, e_fric, k1_ready)
    # outputs at the end state (element-wise copies: a slice assignment may allocate)
    k1 = k[0]
    rhs(A, y, max(speed[0], V_MIN), rate[0], u, mu, hq, hw, k1, w)
    wheel, branch, stroke, force = w[1], w[2], w[3], w[4]
    for i in range(wheel.shape[0]):
        for j in range(wheel.shape[1]):
            for c in range(wheel.shape[2]):
                O.wheel[m, i, j, c] = wheel[i, j, c]
            for b in range(branch.shape[2]):
                for c in range(branch.shape[3]):
                    O.branch[m, i, j, b, c] = branch[i, j, b, c]
            O.power[m, i, j] = e_fric[i, j] / (done * dt) if done > 0 else wheel[i, j, O_P]
    for i in range(stroke.shape[0]):
        O.stroke[m, i] = stroke[i]
        O.force[m, i] = force[i]
    for i in range(A.n_q):
        O.acc[m, i] = k1[A.n_q + i]


@njit(cache=True)
def advance_serial(A, B, O, n_sub, dt):
    """As `advance`, on one thread (for N = 1 and small batches, where waking a thread pool on a
    loaded machine costs more than it saves)."""
    scratch = _scratch(A, B.y.shape[1], O.wheel.shape[1:], O.power.shape[1:])
    for m in range(B.y.shape[0]):
        if B.flags[m, 1] == 0:
            _advance_one(A, B, O, m, n_sub, dt, scratch)


@njit(cache=True, parallel=True)
def advance(A, B, O, n_sub, dt, n_block):
    """Advance the N coaches of the `Members` B by ``n_sub`` RK4 steps of ``dt`` [s], in place,
    the outputs at the end state into the `Outputs` O. Diverged members are skipped.

    The members are split into ``n_block`` contiguous blocks (one per thread, as numba's static
    schedule would), and each block allocates its scratch once: per member it cost ~1 µs, 2 % of
    a member's 10 ms step. (``n_block`` is an argument: numba cannot cache a function that asks
    for the thread count itself.)
    """
    n = B.y.shape[0]
    n_block = max(1, min(n_block, n))
    for c in prange(n_block):
        scratch = _scratch(A, B.y.shape[1], O.wheel.shape[1:], O.power.shape[1:])
        for m in range(c * n // n_block, (c + 1) * n // n_block):
            if B.flags[m, 1] == 0:
                _advance_one(A, B, O, m, n_sub, dt, scratch)


@njit(cache=True)
def advance_recorded(A, B, n_out, n_sub, dt, rec_t, rec_v, rec_y, rec_wheel, rec_power, rec_stroke):
    """One coach (the `Members` B with N = 1) over ``n_out`` output samples of ``n_sub`` steps
    each, recording inside the compiled loop (what `simulate` calls): sample 0 is the initial
    state, sample i the state after i·n_sub steps. Records rec_t, rec_v (n_out,) [s, m/s], rec_y
    (n_out, n_y), rec_wheel (n_out, n_ws, 2, N_OUT), rec_power (n_out, n_ws, 2) [W] (mean over
    the interval before the sample), rec_stroke (n_out, n_yd) [m]. Stops after the sample at
    which the coach diverged; returns the number of samples recorded."""
    n_ws = rec_wheel.shape[1]
    scratch = _scratch(A, B.y.shape[1], rec_wheel.shape[1:], rec_power.shape[1:])
    unrecorded = (np.zeros((1, n_ws, 2, A.wr_table.shape[1], 4)), np.zeros((1, A.n_yd)), np.zeros((1, A.n_q)))
    return _record_samples(A, B, n_out, n_sub, dt, rec_t, rec_v, rec_y, rec_wheel, rec_power, rec_stroke, scratch,
                           unrecorded)


# The sample loop of `advance_recorded`, without reference counting (as `_substeps`): a call per
# sample from a function with it passed the model tuple A (~50 arrays) with an atomic increment
# and decrement per array each time, which cost as much as the sample's steps at one step per
# sample (measured: 224 against 124 ms for simulate("hunting", duration=6) at 0.5 against 100 ms
# output intervals). Each sample is one `_advance_one` writing into the records' rows (views).
@njit(cache=True, _nrt=False, error_model="numpy")
def _record_samples(A, B, n_out, n_sub, dt, rec_t, rec_v, rec_y, rec_wheel, rec_power, rec_stroke, scratch,
                    unrecorded):
    branch, force, acc = unrecorded
    y = B.y[0]
    for i in range(n_out):
        O = Outputs(rec_wheel[i:i + 1], branch, rec_stroke[i:i + 1], force, acc, rec_power[i:i + 1])
        # from the second sample on, the first stage of the interval is the previous sample's
        # end-state evaluation: reused, so recording costs no extra right-hand side
        _advance_one(A, B, O, 0, 0 if i == 0 else n_sub, dt, scratch, i > 0)
        for a in range(y.shape[0]):
            rec_y[i, a] = y[a]
        rec_t[i] = B.t[0]
        rec_v[i] = B.speed[0]
        if B.flags[0, 1] != 0:
            return i + 1
    return n_out


@njit(cache=True)
def rhs_batch(A, Y, V, Vdot, U, mu, HQ, HW, Ydot, wheel_out):
    """The right-hand side of every member: Ydot (N, n_y) and the wheel outputs (N, n_ws, 2,
    N_OUT) at the states Y (N, n_y), speeds V and rates Vdot (N,), commands U (N, n_act), friction
    mu (N,) and held corrections HQ, HW (for an integrator written outside the compiled loop, e.g.
    `multirate.stagewise`)."""
    w = _work(A)
    for m in range(Y.shape[0]):
        rhs(A, Y[m], V[m], Vdot[m], U[m], mu[m], HQ[m], HW[m], Ydot[m], w)
        wheel_out[m] = w[1]


@njit(cache=True)
def project_batch(A, Y):
    """The friction bristles of every member projected back onto their bound (after a step)."""
    n_fr0 = 2 * A.n_q + A.n_yd
    for m in range(Y.shape[0]):
        project(A, Y[m, n_fr0:])


def members(state, control, hq, hw, flags) -> Members:
    """The `Members` record of a `State` (its arrays, not copies) with the commands (N, n_act),
    held corrections and the int64 flags (N, 3)."""
    return Members(state.y, state.t, state.speed, state.speed_rate, control, state.mu, hq, hw, state.nadal_timer,
                   flags)


def integrate(model, state, control, n_sub: int, out, hq, hw) -> None:
    """Advance ``state`` (N coaches) in place by ``n_sub`` steps of ``model.dt`` under ``control``
    (N, n_act) and the held corrections hq (N, n_q), hw (N, n_ws, 2, N_OUT), with the monitors;
    the outputs at the end state go into ``out`` (a `dynamics.StepOutput`). One compiled call,
    parallel over the members for batches of PARALLEL_THRESHOLD or more."""
    f = out.flags
    f[:, 0] = state.derailed
    f[:, 1] = state.diverged
    f[:, 2] = state.reason
    B = members(state, control, hq, hw, f)
    O = Outputs(out.wheel, out.branch, out.yaw_damper_stroke, out.yaw_damper_force, out.acceleration,
                out.frictional_power)
    if state.n >= PARALLEL_THRESHOLD:
        advance(model.arrays, B, O, int(n_sub), model.dt, numba.get_num_threads())
    else:
        advance_serial(model.arrays, B, O, int(n_sub), model.dt)
    state.derailed[:] = f[:, 0] != 0
    state.diverged[:] = f[:, 1] != 0
    state.reason[:] = f[:, 2]
