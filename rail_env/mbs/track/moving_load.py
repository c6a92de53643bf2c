"""Standalone moving-load runs of the elastic track: a constant load moving over both rails (a
wheelset) from rest, integrated by the trapezoidal rule in one njit loop, and the rail-head motion
it records (:class:`MovingLoadResult`, with its sleeper-passing frequency, paper eq. 44).

The coupled model advances the track itself (:func:`~rail_env.mbs.track.kernels.track_newmark_step`
from its own step); this is the track alone, for checks and figures. The method lives in
:class:`MovingLoadMixin`, a base of :class:`~rail_env.mbs.track.model.ElasticTrack`, so it stays
``track.moving_load(…)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from rail_env import _validation as val
from rail_env.mbs.track.kernels import rail_head_motion, track_newmark_step


@dataclass(frozen=True)
class MovingLoadResult:
    """Rail-head motion under a moving load (:meth:`ElasticTrack.moving_load`)."""

    t: np.ndarray  #: (n_t,) time [s]
    x: np.ndarray  #: (n_t,) load position [m]
    head: np.ndarray  #: (n_t, n_rails, 4) crown (u_x, u_y, u_z) [m] and roll [rad] under the load
    speed: float  #: [m/s]
    sleeper_spacing: float  #: Δx_S [m]

    @property
    def sleeper_passing_frequency(self) -> float:
        """v / Δx_S [Hz] (paper eq. 44)."""
        return self.speed / self.sleeper_spacing

    def dominant_frequency(self, t_start: float, component: int = 2, rail: int = 0,
                           band=(5.0, 500.0)) -> float:
        """Frequency [Hz] of the largest spectral peak of the head motion after ``t_start`` [s]
        (mean removed, Hann window, zero-padded FFT with parabolic peak interpolation)."""
        sel = self.t >= t_start
        y = self.head[sel, rail, component]
        y = (y - y.mean()) * np.hanning(len(y))
        n = 16 * len(y)
        spec = np.abs(np.fft.rfft(y, n))
        f = np.fft.rfftfreq(n, self.t[1] - self.t[0])
        ok = (f >= band[0]) & (f <= band[1])
        i = int(np.flatnonzero(ok)[np.argmax(spec[ok])])
        a, b, c = np.log(spec[i - 1:i + 2] + 1e-300)
        shift = 0.5 * (a - c) / (a - 2 * b + c)
        return float(f[i] + shift * (f[1] - f[0]))


class MovingLoadMixin:
    """Time-domain method of :class:`~rail_env.mbs.track.model.ElasticTrack`; it uses its
    ``newmark_matrix``, ``kernel_args`` and ``parameters``."""

    # --- time domain (standalone; the coupled model integrates q̈ itself) ---------------------
    def moving_load(self, speed: float, *, load=(0.0, 0.0, -100e3, 0.0), duration: float = 0.5,
                    dt: float = 1e-4, ramp: float = 0.05, x0: float = 0.0, rails=(0, 1)):
        """A constant load moving at ``speed`` [m/s] over both rails (a wheelset), integrated by
        the trapezoidal rule (Newmark γ = 1/2, β = 1/4: unconditionally stable, no numerical
        damping) with the block structure (each block's iteration matrix inverted once).

        ``load`` (4,) (F_x, F_y, F_z [N], M_x [N m]) on each rail, track frame, switched on by a
        half-cosine ramp over ``ramp`` [s] from rest. Returns a :class:`MovingLoadResult`."""
        v0 = val.positive("speed", speed)
        T = val.positive("duration", duration)
        h = val.positive("dt", dt)
        tr = val.non_negative("ramp", ramp)
        ld = val.finite_array("load", load, shape=(4,))
        rails = np.asarray(rails, dtype=np.int64)
        n_t = int(round(T / h))
        A = self.newmark_matrix(h)
        disp = np.zeros((n_t + 1, len(rails), 4))
        _newmark_moving_load(v0, float(x0), ld, rails, h, n_t, tr, A, *self.kernel_args, disp)
        t = np.arange(n_t + 1) * h
        return MovingLoadResult(t=t, x=x0 + v0 * t, head=disp, speed=v0,
                                sleeper_spacing=self.parameters.sleeper_spacing)


@njit(cache=True)
def _newmark_moving_load(speed, x0, load, rails, dt, n_t, ramp, A, block_ptr, block_dofs, matrix_ptr,
                         KC, inv_mass, head, mode_c, mode_sin, cos_a, sin_a, dk, c_max, disp):
    n_dof = inv_mass.shape[0]
    n_c = rails.shape[0]
    q = np.zeros((1, n_dof))
    v = np.zeros((1, n_dof))
    a = np.zeros((1, n_dof))
    xs = np.empty((1, n_c))
    ld = np.empty((1, n_c, 4))
    d = np.empty((1, n_c, 4))
    w = np.empty((1, n_c, 4))
    for n in range(n_t):
        t = (n + 1) * dt
        s = 1.0 if t >= ramp else 0.5 - 0.5 * math.cos(math.pi * t / ramp)
        for k in range(n_c):
            xs[0, k] = x0 + speed * t
            for j in range(4):
                ld[0, k, j] = s * load[j]
        track_newmark_step(q, v, a, xs, rails, ld, dt, A, block_ptr, block_dofs, matrix_ptr, KC,
                           inv_mass, head, mode_c, mode_sin, cos_a, sin_a, dk, c_max)
        rail_head_motion(q, v, xs, rails, block_ptr, block_dofs, matrix_ptr, KC, inv_mass, head,
                         mode_c, mode_sin, cos_a, sin_a, dk, c_max, d, w)
        for k in range(n_c):
            for j in range(4):
                disp[n + 1, k, j] = d[0, k, j]
