"""The elastic ring track reduced for the coupled step (issue #16): the modes of its Bloch blocks
below a cut-off become coordinates of the multibody state, integrated with the coach by the
same explicit RK4; the truncated modes are kept as their residual static flexibility at the
rail crown (the static correction, as for the elastic wheelset).

Why modes of the blocks. The track's coordinates (rail modes, sleeper harmonics) are coupled by
the pads within each Bloch block (`model`), and its stiffest motions are the 3 kHz rail modes: an
explicit step resolves them only at dt < 0.15 ms. In the block modes (K_b Φ = M_b Φ Ω², Φᵀ M_b Φ = I)
the stiffness is diagonal, so a cut-off at ω·dt ≤ 2 (637 Hz at 0.5 ms, as for the wheelset's
modes) makes the whole track explicit-stable; the damping Φᵀ C_b Φ stays a full (small) matrix
per block (pads and ballast damp non-proportionally: off-diagonal terms up to 85 % of the
diagonal, measured). What the cut modes carried statically — the rail head's local bending and
the section's deformation, 7–8 % of the vertical and 4 % of the lateral crown compliance at 637 Hz
— is their residual flexibility G_res(x) = G(x) − Σ_kept ψ_k ψ_kᵀ/ω_k² at the crown, exact at
any cut-off against the assembled track's static compliance G = gᵀ K⁻¹ g (block solves),
tabulated over one sleeper bay (the track is periodic in Δx_S) and put in series with the
normal contact (`bodies.contact_compliance`). Between different contacts (the bogie's other
wheelset 2.56 m away, the other rail through the sleepers) the cut modes carry little, but it
varies over the bay, and the sleeper-passing ripple is that variation: without it the static
deflection's variation under the coach errs by −2.5 / +5.0 / −0.7 / −7.4 % at 300 / 637 / 800 /
1000 Hz (measured). So `cross_residual` tabulates, over the bay, the residual displacement each
crown gets from the other wheels' static loads (a displacement, not a compliance: their load
variations through the cut modes are neglected, second order).

The light part of the rail head in the kept modes — an apparent lateral mass 1/Σψ_y² of 13 kg at
637 Hz (4 kg with all 3 kHz modes), vertical 53–59 kg — meets the creep damping f/V at the
contact; the model's sub-stepping criterion includes it (`model._creep_rate`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from rail_env import _validation as val

#: samples of the residual flexibility over one sleeper bay (linear, periodic interpolation;
#: the vertical residual varies by 14 % over the bay, smoothly: between two samples kept +
#: residual is the static compliance within 5e-5, measured)
N_BAY = 24


@dataclass(frozen=True, eq=False)
class ModalTrack:
    """The ring track in its block modes below ``max_frequency`` (build with :func:`modal_track`).

    Per block b (of ``track.blocks()``): kept modes ``mode_ptr[b]:mode_ptr[b+1]`` (contiguous),
    their rail part ``phi`` (flat, row-major (2 n_i, n_k) from ``phi_ptr[b]``: the coefficients of
    the block's rail modes ``rail_mode[rail_ptr[b]:rail_ptr[b+1]]`` (n_i of them) of rail 0, then
    rail 1, in each kept mode, mass-normalised [1/sqrt(kg)]·sqrt(kg)), and their damping
    ``damping`` (flat (n_k, n_k) from ``damping_ptr[b]``, [1/s])."""

    track: object  #: the assembled `ElasticTrack`
    max_frequency: float  #: [Hz]
    omega: np.ndarray  #: (n_k,) [rad/s]
    mode_ptr: np.ndarray  #: (n_blocks + 1,) int64
    rail_ptr: np.ndarray  #: (n_blocks + 1,) int64
    rail_mode: np.ndarray  #: (Σ n_i,) int64 rail-mode index within one rail
    phi_ptr: np.ndarray  #: (n_blocks + 1,) int64
    phi: np.ndarray  #: flat rail rows of the kept modes [-]
    damping_ptr: np.ndarray  #: (n_blocks + 1,) int64
    damping: np.ndarray  #: flat modal damping [1/s]
    #: (N_BAY, 2, 4, 4) residual static flexibility at the crown of rail 0/1, track frame over
    #: (x, y, z, θ_x), at x = j Δx_S / N_BAY in the bay [m/N, m/(N m), rad/(N m)]
    residual: np.ndarray
    crown_y: np.ndarray  #: (2,) lateral position of each rail's crown, track frame [m]
    build_time: float = field(default=0.0)

    @property
    def n_modes(self) -> int:
        return int(self.omega.shape[0])

    @property
    def n_blocks(self) -> int:
        return int(self.mode_ptr.shape[0] - 1)

    @cached_property
    def stiffness_damping(self):
        """(K, C) dense (n_k, n_k) of the kept modes: diag(ω²) and the block damping."""
        n = self.n_modes
        K = np.diag(self.omega ** 2)
        C = np.zeros((n, n))
        for b in range(self.n_blocks):
            lo, hi = self.mode_ptr[b], self.mode_ptr[b + 1]
            nk = hi - lo
            C[lo:hi, lo:hi] = self.damping[self.damping_ptr[b]:self.damping_ptr[b] + nk * nk].reshape(nk, nk)
        return K, C

    def modal_load(self, x, rail, load) -> np.ndarray:
        """(n_k,) generalised forces on the kept modes of contact loads ``load`` (n_c, 4)
        (F_x, F_y, F_z [N], M_x [N m], track frame, on the rail at its crown) at x (n_c,) [m] on
        ``rail`` (n_c,)."""
        g = sum(self.track.load_vector(float(xi), int(r), li)
                for xi, r, li in zip(np.atleast_1d(x), np.atleast_1d(rail), np.atleast_2d(load)))
        return self._project(g)

    def _project(self, g) -> np.ndarray:
        """Φᵀ g over all blocks for a full-track vector g (n_dof,)."""
        out = np.empty(self.n_modes)
        for b, (dofs, _, _) in enumerate(self.track.blocks()):
            lo, hi = self.mode_ptr[b], self.mode_ptr[b + 1]
            out[lo:hi] = self._shapes[b].T @ g[dofs]
        return out

    @cached_property
    def _shapes(self):
        return _block_modes(self.track, self.max_frequency)[1]

    def static_modes(self, x, rail, load) -> np.ndarray:
        """(n_k,) static modal coordinates Ω⁻² Φᵀ Q under the contact loads (as `modal_load`)."""
        return self.modal_load(x, rail, load) / self.omega ** 2

    def residual_at(self, x: float, rail: int) -> np.ndarray:
        """(4, 4) residual flexibility at the crown of ``rail`` at x [m] (periodic interpolation
        of ``residual``, as the kernel does)."""
        dx = self.track.parameters.sleeper_spacing
        t = (float(x) % dx) / dx * N_BAY
        j = int(t) % N_BAY
        w = t - int(t)
        return (1 - w) * self.residual[j, rail] + w * self.residual[(j + 1) % N_BAY, rail]

    def cross_residual(self, x, rail, load) -> np.ndarray:
        """(N_BAY, n_c, 4) what the cut modes carry between different contacts: the residual
        displacement (u_x, u_y, u_z [m], θ_x [rad], track frame) at the crown of each of n_c
        contacts that the *other* contacts' loads cause, with all of them moved together by
        s = j Δx_S / N_BAY along the ring (the track is periodic in Δx_S). x (n_c,) [m] are the
        contacts' positions at s = 0, ``rail`` (n_c,) their rails, ``load`` (n_c, 4) the loads on
        the rails (as `modal_load`). Per bay sample: the assembled track's static displacement
        under all loads (one set of block solves), minus the kept modes' Ω⁻² Φᵀ Q, minus each
        contact's own residual (``residual``). Memoised per ModalTrack and inputs (the last few)."""
        x = np.asarray(x, float)
        rail = np.asarray(rail, np.int64)
        load = np.asarray(load, float).reshape(len(x), 4)
        key = (x.tobytes(), rail.tobytes(), load.tobytes())
        return _memo(_CROSS_CACHE, self, key, lambda: self._cross_residual(x, rail, load)).copy()

    def _cross_residual(self, x, rail, load) -> np.ndarray:
        """`cross_residual` without the memo."""
        dx = self.track.parameters.sleeper_spacing
        out = np.empty((N_BAY, len(x), 4))
        eye = np.eye(4)
        for j in range(N_BAY):
            xs = x + j * dx / N_BAY
            u = self.track.static_state(xs, rail, load)
            g = [np.array([self.track.load_vector(float(xi), int(r), e) for e in eye]) for xi, r in zip(xs, rail)]
            psi = [np.array([self._project(gc) for gc in gi]) for gi in g]  # (4, n_k) per contact
            q = sum(p.T @ f for p, f in zip(psi, load)) / self.omega ** 2
            for c in range(len(x)):
                out[j, c] = g[c] @ u - psi[c] @ q - self.residual_at(xs[c], int(rail[c])) @ load[c]
        return out


def _block_modes(track, fmax: float):
    """Per block: (ω (n_k,), Φ (n_b, n_k)) of the block modes below ``fmax`` [Hz]."""
    from scipy.linalg import eigh

    key = (id(track), float(fmax))
    hit = _BLOCK_CACHE.get(key)
    if hit is not None and hit[0] is track:
        return hit[1]
    om, sh = [], []
    wmax = 2 * np.pi * fmax
    for dofs, K, _ in track.blocks():
        w2, V = eigh(K, np.diag(track.mass[dofs]))
        keep = w2 < wmax * wmax
        om.append(np.sqrt(np.maximum(w2[keep], 0.0)))
        sh.append(V[:, keep])
    _BLOCK_CACHE.clear()
    _BLOCK_CACHE[key] = (track, (om, sh))
    return om, sh


_BLOCK_CACHE: dict = {}


def modal_track(track=None, max_frequency: float = 637.0) -> ModalTrack:
    """Reduce the elastic ring ``track`` (an `ElasticTrack`, default `elastic_track()`) to its
    block modes below ``max_frequency`` [Hz] with the residual static flexibility of the rest at
    the crowns (module docstring). The last few reductions are kept in memory per track object
    (a ModalTrack is immutable): a parameter study or repeated `simulate` calls on the same
    track pay the ≈ 1.3 s once."""
    from rail_env.mbs.track.assembly import default_track

    if track is None:
        track = default_track()
    if not isinstance(max_frequency, (int, float, np.integer, np.floating)):
        return _reduce(track, max_frequency)  # (which names the parameter)
    return _memo(_MODAL_CACHE, track, float(max_frequency), lambda: _reduce(track, max_frequency))


#: the last reductions per (track object, cut-off) and cross residuals per (ModalTrack, loads)
_MODAL_CACHE: dict = {}
_CROSS_CACHE: dict = {}
_MEMO_SIZE = 4


def _memo(store: dict, obj, key, build):
    """``build()`` memoised on the object's identity and ``key``, the last _MEMO_SIZE kept (the
    entry holds the object, so its id is not reused while the entry lives)."""
    k = (id(obj), key)
    hit = store.get(k)
    if hit is not None and hit[0] is obj:
        return hit[1]
    value = build()
    if len(store) >= _MEMO_SIZE:
        store.pop(next(iter(store)))
    store[k] = (obj, value)
    return value


def _reduce(track, max_frequency: float) -> ModalTrack:
    """`modal_track` without the memo."""
    import time

    from rail_env.mbs.track.model import ElasticTrack

    t0 = time.perf_counter()
    if not isinstance(track, ElasticTrack):
        raise ValueError(f"elastic_track: expected an ElasticTrack, got {type(track).__name__}")
    top = float(track.modes.frequencies.max())
    fmax = val.in_range("track_max_frequency", max_frequency, 1.0, top)
    om, sh = _block_modes(track, fmax)
    if sum(len(o) for o in om) == 0:
        raise ValueError(f"track_max_frequency: no mode of the track lies below {fmax} Hz")
    n_r = track.n_rail_modes
    mode_ptr, rail_ptr, phi_ptr, damping_ptr = [0], [0], [0], [0]
    rail_mode, phi, damping = [], [], []
    for (dofs, _, C), w, V in zip(track.blocks(), om, sh):
        rails = dofs < 2 * n_r
        rm = dofs[rails & (dofs < n_r)]
        rows = np.concatenate([np.flatnonzero(dofs == i) for i in rm]
                              + [np.flatnonzero(dofs == i + n_r) for i in rm]) if len(rm) else np.zeros(0, int)
        nk = len(w)
        mode_ptr.append(mode_ptr[-1] + nk)
        rail_mode.append(rm)
        rail_ptr.append(rail_ptr[-1] + len(rm))
        phi.append(V[rows].ravel())
        phi_ptr.append(phi_ptr[-1] + len(rows) * nk)
        damping.append((V.T @ C @ V).ravel())
        damping_ptr.append(damping_ptr[-1] + nk * nk)
    omega = np.concatenate(om)
    p = track.parameters
    crown_y = np.array([p.rail_axis_y, -p.rail_axis_y])
    mt = ModalTrack(track=track, max_frequency=fmax, omega=omega,
                    mode_ptr=np.array(mode_ptr, np.int64), rail_ptr=np.array(rail_ptr, np.int64),
                    rail_mode=np.concatenate(rail_mode).astype(np.int64), phi_ptr=np.array(phi_ptr, np.int64),
                    phi=np.concatenate(phi), damping_ptr=np.array(damping_ptr, np.int64),
                    damping=np.concatenate(damping), residual=np.zeros((N_BAY, 2, 4, 4)), crown_y=crown_y)
    res = np.empty((N_BAY, 2, 4, 4))
    for j in range(N_BAY):
        x = j * p.sleeper_spacing / N_BAY
        for r in range(2):
            g = np.array([track.load_vector(x, r, e) for e in np.eye(4)])  # (4, n_dof)
            full = np.empty((4, 4))
            for c in range(4):
                full[:, c] = g @ track.static_state([x], [r], [np.eye(4)[c]])
            psi = np.array([mt._project(gc) for gc in g])  # (4, n_k)
            modal = (psi / omega ** 2) @ psi.T
            res[j, r] = 0.5 * ((full - modal) + (full - modal).T)
    object.__setattr__(mt, "residual", res)
    object.__setattr__(mt, "build_time", time.perf_counter() - t0)
    return mt
