"""The assembled elastic ring track (:class:`ElasticTrack`): its coordinates, block structure and
the multibody interface (state, contact loads, rail-head motion, static state, trapezoidal step).

Coordinates. q = [rail-0 modal coordinates (n_r), rail-1 modal coordinates (n_r), sleeper
coordinates (n_S × 6)], unit modal mass for the rails. The sleeper coordinates are not the
sleepers' own motions but their real discrete Fourier components over the ring (sleeper j's
motion s_j = Σ_k E[j, k] ŝ_k, E orthonormal, :func:`sleeper_basis`, ``sleeper_motion``). In these
coordinates the periodic track splits exactly into independent blocks, one per Bloch index
m = 0 … n_S/2: rail modes with c ≡ ±m (mod n_S) couple only to the sleeper harmonic m (the
sleepers sample cos(κ_c x) at x_j = jΔx_S, and c and c ± n_S give the same samples). So

    M q̈ + C q̇ + K q = Q(t),   M diagonal, K and C block diagonal (≈ 65 dense blocks of ~50),

which is what makes a step cheap: O(Σ n_b²) instead of O(n²) for ~3500 coordinates.

The block layout documented on :class:`ElasticTrack` is written by
:mod:`rail_env.mbs.track.assembly` and read by the kernels (:mod:`rail_env.mbs.track.kernels`)
through :attr:`ElasticTrack.kernel_args`; the sleeper basis is here because it defines the
coordinates both sides use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from rail_env import _validation as val
from rail_env.mbs.track.kernels import rail_head_motion, track_accelerations, track_newmark_step
from rail_env.mbs.track.moving_load import MovingLoadMixin
from rail_env.mbs.track.parameters import ElasticTrackParameters
from rail_env.mbs.track.receptance import ReceptanceMixin


def sleeper_basis(n: int) -> np.ndarray:
    """(n, n) orthonormal real DFT basis E[j, k] over n sleepers; column k has Bloch index
    m = 0 (k = 0), m = (k+1)//2 (cos for odd k, sin for even k), m = n/2 (k = n − 1)."""
    j = np.arange(n)
    E = np.empty((n, n))
    E[:, 0] = 1.0 / math.sqrt(n)
    for m in range(1, n // 2):
        E[:, 2 * m - 1] = math.sqrt(2.0 / n) * np.cos(2 * np.pi * m * j / n)
        E[:, 2 * m] = math.sqrt(2.0 / n) * np.sin(2 * np.pi * m * j / n)
    E[:, n - 1] = np.cos(np.pi * j) / math.sqrt(n)
    return E


def _bloch_of_column(n: int) -> np.ndarray:
    k = np.arange(n)
    m = (k + 1) // 2
    m[-1] = n // 2
    return m


@dataclass(frozen=True)
class ElasticTrack(ReceptanceMixin, MovingLoadMixin):
    """The assembled elastic ring track (build with :func:`elastic_track`). All arrays SI.

    Block structure: ``block_ptr`` (n_blocks + 1,) into ``block_dofs`` (n_dof,) lists the dofs of
    each block; ``matrix_ptr`` (n_blocks + 1,) into the flat ``K_blocks``, ``C_blocks`` gives each
    block's dense (n_b, n_b) stiffness [N/m] and damping [N s/m] in those dofs, row-major.

    The frequency-domain methods (``receptance``, ``static_deflection``) come from
    :class:`~rail_env.mbs.track.receptance.ReceptanceMixin`, ``moving_load`` from
    :class:`~rail_env.mbs.track.moving_load.MovingLoadMixin`."""

    parameters: ElasticTrackParameters
    modes: object  #: rail_env.fem.rail_modes.RailModes (both rails use the same section modes)
    mass: np.ndarray  #: (n_dof,) diagonal mass [kg] or [kg m²] (rail modes: 1)
    block_ptr: np.ndarray  #: (n_blocks + 1,) int64
    block_dofs: np.ndarray  #: (n_dof,) int64
    matrix_ptr: np.ndarray  #: (n_blocks + 1,) int64
    K_blocks: np.ndarray  #: flat block stiffness [N/m]
    C_blocks: np.ndarray  #: flat block damping [N s/m]
    head: np.ndarray  #: (n_r, 4) a_i·(U0, V0, W0, Θ) of each rail mode, section frame [1/sqrt(kg)]
    mode_c: np.ndarray  #: (n_r,) int64 wavenumber index
    mode_sin: np.ndarray  #: (n_r,) int64 1 if β = π/2 (cos(φ+π/2) = −sin φ), else 0
    rail_angle: np.ndarray  #: (2,) roll of each rail's section frame [rad] (left +, right −)
    build_time: float = field(default=0.0)  #: assembly time incl. rail modes [s]

    # --- sizes --------------------------------------------------------------------------------
    @property
    def n_rail_modes(self) -> int:
        """Modal coordinates per rail."""
        return int(self.head.shape[0])

    @property
    def n_dof(self) -> int:
        """All coordinates: 2 n_r rail modes + 6 n_S sleeper harmonics."""
        return int(self.mass.shape[0])

    @property
    def ring_length(self) -> float:
        return self.parameters.ring_length

    @cached_property
    def kernel_args(self) -> tuple:
        """The arrays the njit kernels take after their own arguments, in order. From an njit
        step: ``track_accelerations(q, v, x, rail, load, *args, out)`` and
        ``rail_head_motion(q, v, x, rail, *args, disp, vel)`` with ``args = track.kernel_args``:
        (block_ptr, block_dofs, matrix_ptr, KC (flat rows [K_b | C_b]), inverse mass (n_dof,),
        head (4, n_r), mode_c (n_r,), mode_sin (n_r,), cos θ_r (2,), sin θ_r (2,),
        2π/l_R, c_max)."""
        kc = np.empty(2 * len(self.K_blocks))
        for b, (dofs, K, C) in enumerate(self.blocks()):
            lo, n = self.matrix_ptr[b], len(dofs)
            kc[2 * lo:2 * lo + 2 * n * n] = np.hstack([K, C]).ravel()
        return (self.block_ptr, self.block_dofs, self.matrix_ptr, kc, 1.0 / self.mass,
                np.ascontiguousarray(self.head.T), self.mode_c, self.mode_sin,
                np.cos(self.rail_angle), np.sin(self.rail_angle),
                2 * np.pi / self.ring_length, int(self.mode_c.max()))

    # --- the multibody interface -----------------------------------------------------------------
    def initial_state(self, n_env: int = 1):
        """(q, v): zeros (n_env, n_dof) — the track at rest in its unloaded equilibrium."""
        n = int(val.in_range("n_env", n_env, 1))
        return np.zeros((n, self.n_dof)), np.zeros((n, self.n_dof))

    def _check_contacts(self, q, v, x, rail, load=None):
        q = val.finite_array("q", q, ndim=2)
        v = val.finite_array("v", v, shape=q.shape)
        if q.shape[1] != self.n_dof:
            raise ValueError(f"q: expected shape (n_env, {self.n_dof}), got {q.shape}")
        x = val.finite_array("x", x, ndim=2)
        if x.shape[0] != q.shape[0]:
            raise ValueError(f"x: expected shape ({q.shape[0]}, n_contacts), got {x.shape}")
        rail = np.asarray(rail, dtype=np.int64)
        if rail.shape != (x.shape[1],) or np.any((rail < 0) | (rail > 1)):
            raise ValueError(f"rail: expected ({x.shape[1]},) of 0 (left) or 1 (right), got {rail!r}")
        if load is not None:
            load = val.finite_array("load", load, shape=(x.shape[0], x.shape[1], 4))
        return q, v, x, rail, load

    def accelerations(self, q, v, x, rail, load, out=None) -> np.ndarray:
        """q̈ (n_env, n_dof) of the track under contact loads.

        q, v : (n_env, n_dof) coordinates and velocities.
        x : (n_env, n_c) contact positions along the ring [m] (any real, taken modulo l_R).
        rail : (n_c,) int 0 = left, 1 = right rail of each contact.
        load : (n_env, n_c, 4) (F_x, F_y, F_z [N], M_x [N m]) ON the rail, track frame, at the
            rail crown point (move a force acting elsewhere on the head with M_x = y F_z − z F_y).
        """
        q, v, x, rail, load = self._check_contacts(q, v, x, rail, load)
        out = np.empty_like(q) if out is None else out
        track_accelerations(q, v, x, rail, load, *self.kernel_args, out)
        return out

    def rail_head(self, q, v, x, rail):
        """Rail-head motion at the moving coupling nodes (paper Fig. 7), track frame.

        Returns (displacement, velocity), each (n_env, n_c, 4): (u_x, u_y, u_z) [m] of the crown
        point and the head roll θ_x [rad] (and their rates) at positions x (n_env, n_c) on rails
        ``rail`` (n_c,). The head is rigid: a point p (y, z) of the profile relative to the crown
        moves by (u_y − θ_x z, u_z + θ_x y)."""
        q, v, x, rail, _ = self._check_contacts(q, v, x, rail)
        d = np.empty(x.shape + (4,))
        w = np.empty(x.shape + (4,))
        rail_head_motion(q, v, x, rail, *self.kernel_args, d, w)
        return d, w

    def sleeper_motion(self, q) -> np.ndarray:
        """(n_env, n_S, 6) sleeper motions (x, y, z [m], roll, pitch, yaw [rad]) at their CoG."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        n = self.parameters.n_sleepers
        s = q[:, 2 * self.n_rail_modes:].reshape(len(q), n, 6)
        return np.einsum("jk,ekd->ejd", sleeper_basis(n), s)

    def load_vector(self, x: float, rail: int, load) -> np.ndarray:
        """(n_dof,) generalised forces of one contact load (4,) at x on ``rail``."""
        q = np.zeros((1, self.n_dof))
        a = np.empty_like(q)
        ld = np.asarray(load, dtype=float).reshape(1, 1, 4)
        track_accelerations(q, q, np.array([[float(x)]]), np.array([int(rail)]), ld,
                            *self.kernel_args, a)
        return a[0] * self.mass

    def static_state(self, x, rail, load) -> np.ndarray:
        """(n_dof,) static equilibrium K q = Q of the track under contact loads: x (n_c,) [m],
        rail (n_c,), load (n_c, 4) as in :meth:`accelerations` (e.g. the start of a run)."""
        x = val.finite_array("x", x, ndim=1)
        ld = val.finite_array("load", load, shape=(len(x), 4))
        g = sum(self.load_vector(xi, int(r), li) for xi, r, li in zip(x, np.asarray(rail), ld))
        q = np.zeros(self.n_dof)
        for dofs, K, _ in self.blocks():
            q[dofs] = np.linalg.solve(K, g[dofs])
        return q

    def blocks(self):
        """Yield (dofs (n_b,), K_b, C_b) per block (views)."""
        for b in range(len(self.block_ptr) - 1):
            dofs = self.block_dofs[self.block_ptr[b]:self.block_ptr[b + 1]]
            n = len(dofs)
            lo = self.matrix_ptr[b]
            yield dofs, self.K_blocks[lo:lo + n * n].reshape(n, n), self.C_blocks[lo:lo + n * n].reshape(n, n)

    def newmark_matrix(self, dt: float) -> np.ndarray:
        """Flat block inverses of (M + dt/2 C + dt²/4 K) for :func:`track_newmark_step` [1/kg]."""
        h = val.positive("dt", dt)
        A = np.empty_like(self.K_blocks)
        for b, (dofs, K, C) in enumerate(self.blocks()):
            lo, n = self.matrix_ptr[b], len(dofs)
            A[lo:lo + n * n] = np.linalg.inv(np.diag(self.mass[dofs]) + 0.5 * h * C + 0.25 * h * h * K).ravel()
        return A

    def newmark_step(self, q, v, a, x, rail, load, dt: float, A=None) -> None:
        """Advance (q, v, a) (n_env, n_dof) in place by one trapezoidal step of ``dt`` [s] with
        the contact loads ``load`` (n_env, n_c, 4) at the positions ``x`` (n_env, n_c) of the
        END of the step. ``A`` = :meth:`newmark_matrix` (dt) (computed if omitted)."""
        q, v, x, rail, load = self._check_contacts(q, v, x, rail, load)
        A = self.newmark_matrix(dt) if A is None else A
        track_newmark_step(q, v, a, x, rail, load, float(dt), A, *self.kernel_args)
