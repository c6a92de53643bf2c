"""The detailed wheel–rail element inside the equations of motion: multirate coupling.

The detailed element (`rail_env.contact.element.DetailedElement`, a few ms per coach and call)
cannot be solved at each of the four RK stages of every 0.5 ms step. It is solved every
``Model.detailed_every`` integrator steps (default 4, i.e. 2 ms or 500 Hz) at the current state
y_k, together with the fast element at the same state, and their difference

    ΔQ = Q_detailed(y_k) − Q_fast(y_k)    generalised forces on the wheelset and track coordinates
    ΔW = W_detailed(y_k) − W_fast(y_k)    per-wheel outputs (forces, power, Y/Q, p_max, …)

is held until the next solve (`rhs.held_corrections`). The right-hand side is then
Q_fast(y) + ΔQ: equal to the detailed element's at every solve, and in between the fast law
supplies the increments — its contact stiffness and creep damping carry the fast motion of the
interval, the detailed solution its level. The monitors (Nadal, flange climb) and the frictional
power see the corrected wheel outputs. With ``detailed_every = 0`` the detailed element is solved
at every RK stage (`stagewise`): the reference the multirate error is measured against
(``tests/mbs/test_multirate.py``, ``benchmarks/bench_dynamics.py``). The reference runs without
the sub-stepping at low speed and without the derailment monitors.

Between `dynamics.step` calls the held correction is kept in ``State.extra`` with the state it
was left at, so that consecutive calls continue one schedule of solves; a state changed in
between (a reset member, a copied state) starts with a solve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rail_env.mbs.forces.wheel_rail import N_OUT, O_P
from rail_env.mbs.forces.wheel_rail import generalised_forces as fast_forces
from rail_env.mbs.forces.wheel_rail_detailed import (DETAILED_OUTPUTS, element, generalised_forces,
                                                     pose_velocity)
from rail_env.mbs.integrators import V_MIN, integrate, project_batch, rhs_batch
from rail_env.mbs.monitors import NON_FINITE

#: key of the held correction in State.extra
HELD = "detailed_held"
_OUT = np.array(DETAILED_OUTPUTS)


@dataclass(eq=False)
class Held:
    """A detailed solve and the correction it gives, held over the following steps."""

    hq: np.ndarray  #: (N, n_q) ΔQ, generalised forces [N, N m]
    hw: np.ndarray  #: (N, n_ws, 2, N_OUT) ΔW, per-wheel outputs
    converged: np.ndarray  #: (N,) bool, every wheel's solves met the tolerance
    iterations: np.ndarray  #: (N, 2) int, CG iterations and Gauss–Seidel sweeps over the wheels
    age: int = 0  #: integrator steps taken since the solve
    y: np.ndarray = None  #: (N, n_y) the state the correction was last carried to
    t: np.ndarray = None  #: (N,) its time [s]

    def continues(self, state) -> bool:
        """The correction belongs to ``state``: it is where the last step left it."""
        return (self.y is not None and self.y.shape == state.y.shape and np.array_equal(self.t, state.t)
                and np.array_equal(self.y, state.y))

    def carried_to(self, state) -> None:
        self.y = state.y.copy()
        self.t = state.t.copy()


def solve(model, el, Y, speed, mu, live) -> Held:
    """Solve the detailed element at the states Y (N, n_y), speeds (N,) [m/s], friction mu (N,)
    and return the correction against the fast element at the same states. Members not ``live``
    (diverged, frozen) get no correction and count as converged."""
    speed = np.maximum(speed, V_MIN)  # as the integrator: creepages divide by V
    Qf = np.zeros((Y.shape[0], model.n_q))
    Wf = np.zeros((Y.shape[0], model.n_wheelsets, 2, N_OUT))
    fast_forces(model.arrays, np.ascontiguousarray(Y), speed, mu, Qf, Wf)
    pose, vel = pose_velocity(model, Y, speed, Wf)  # (the fast loads: an elastic wheel's static correction)
    pose[~live] = 0.0  # a frozen member is solved at the nominal pose, its correction dropped
    o = el.evaluate(pose, vel, mu)
    Qd, Wd = generalised_forces(model, Y, pose, o)
    hq = Qd - Qf
    hw = np.zeros_like(Wd)
    hw[..., _OUT] = Wd[..., _OUT] - Wf[..., _OUT]
    hq[~live] = 0.0
    hw[~live] = 0.0
    return Held(hq, hw, o.converged.all(axis=(1, 2)) | ~live, o.iterations.sum(axis=(1, 2)))


def advance(model, state, control, n_sub: int, out) -> None:
    """`dynamics.step` for contact="detailed": ``n_sub`` steps with a detailed solve every
    ``model.detailed_every`` steps (module docstring); the outputs at the end state are the
    detailed element's when a solve falls there (always when n_sub is a multiple of the rate).
    ``out.info``: "detailed" True, "converged" (N,) every solve of the call converged, "solves"
    the number of solves, "iterations" (N, 2) their CG iterations and Gauss–Seidel sweeps, and
    "element" the element (its ``fields`` are those of the last solve)."""
    el = element(model, state.n, cache=state.extra)
    if model.detailed_every == 0:
        return stagewise(model, state, control, n_sub, out, el)
    n = state.n
    held = state.extra.get(HELD)
    if held is not None and not held.continues(state):
        held = None
    conv = np.ones(n, bool)
    iters = np.zeros((n, 2), int)
    solves = 0
    energy = np.zeros(out.frictional_power.shape)
    done = 0
    fresh = False
    while True:
        if held is None or held.age >= model.detailed_every:
            held = solve(model, el, state.y, state.speed, state.mu, ~state.diverged)
            conv &= held.converged
            iters += held.iterations
            solves += 1
            fresh = True
        if done == n_sub:
            break
        k = min(model.detailed_every - held.age, n_sub - done)
        integrate(model, state, control, k, out, held.hq, held.hw)
        energy += k * out.frictional_power
        held.age += k
        done += k
        fresh = False
    if fresh:  # solved at the end state: its outputs with the new correction
        integrate(model, state, control, 0, out, held.hq, held.hw)
    if n_sub > 0:
        out.frictional_power[:] = energy / n_sub
    held.carried_to(state)
    state.extra[HELD] = held
    out.info = {"detailed": True, "converged": conv, "solves": solves, "iterations": iters, "element": el}


_RK4_C = (0.0, 0.5, 0.5, 1.0)
_RK4_B = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)


def stagewise(model, state, control, n_sub: int, out, el) -> None:
    """The reference: RK4 with the detailed element solved at every stage (module docstring)."""
    a = model.arrays
    n = state.n
    dt = model.dt
    conv = np.ones(n, bool)
    iters = np.zeros((n, 2), int)
    k = np.zeros((4,) + state.y.shape)
    wheel = np.zeros(out.wheel.shape)
    power = np.zeros(out.frictional_power.shape)
    solves = 0
    for _ in range(n_sub):
        live = ~state.diverged
        y0 = state.y.copy()
        V = np.maximum(state.speed, V_MIN)
        Vd = np.where(V + state.speed_rate * dt < V_MIN, 0.0, state.speed_rate)
        for s, (c, b) in enumerate(zip(_RK4_C, _RK4_B)):
            yt = y0 + (c * dt) * k[s - 1] if s else y0
            held = solve(model, el, yt, V + c * dt * Vd, state.mu, live)
            conv &= held.converged
            iters += held.iterations
            solves += 1
            rhs_batch(a, np.ascontiguousarray(yt), V + c * dt * Vd, Vd, control, state.mu, held.hq, held.hw,
                      k[s], wheel)
            power += (b / n_sub) * wheel[..., O_P]
        y = y0 + (dt / 6.0) * (k[0] + 2.0 * k[1] + 2.0 * k[2] + k[3])
        project_batch(a, y)
        bad = live & ~np.isfinite(y).all(axis=1)
        y[bad] = y0[bad]
        state.diverged |= bad
        state.reason[bad] = NON_FINITE
        state.y[live] = y[live]
        state.speed[live] = V[live] + Vd[live] * dt
        state.t[live] += dt
    held = solve(model, el, state.y, state.speed, state.mu, ~state.diverged)
    solves += 1
    conv &= held.converged
    integrate(model, state, control, 0, out, held.hq, held.hw)
    if n_sub > 0:
        out.frictional_power[:] = power
    state.extra.pop(HELD, None)
    out.info = {"detailed": True, "converged": conv, "solves": solves, "iterations": iters, "element": el}


__all__ = ["advance", "stagewise", "solve", "Held", "HELD", "N_OUT"]
