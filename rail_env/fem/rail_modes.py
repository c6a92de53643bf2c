"""Ring modes of the rail: the shape functions of paper eq. 28 on the ring track of length l_R.

On a ring of length l_R the longitudinal dependence must be periodic, so κ_i = c_i·2π/l_R with an
integer c_i ≥ 0; each wave (c, k) of the cross-section eigenproblem at κ_c gives two ring modes,
β = 0 and β = π/2 (the same frequency, shifted by a quarter wavelength). At c = 0 the problem
splits: in-plane waves (V, W, with β = 0: cos β = 1) and axial waves (U, with β = π/2).

Cut-offs (defaults, and why)
- Frequency: all waves below ``max_frequency`` (default 3 kHz). This keeps the vertical
  (≈ 1.0–1.1 kHz) and lateral (≈ 0.5 kHz) pinned–pinned waves of the 0.6 m sleeper bay with room
  above them, and the first cross-section waves (web bending, foot flapping), which cut on between
  1 and 3 kHz for UIC60. The time step of an explicit integrator stays ~1e-4 s.
- Wavenumber: c runs until the lowest wave at κ_c lies above ``max_frequency`` (for UIC60 and
  3 kHz, c ≈ 250, λ_min = l_R/c ≈ 0.30 m = Δx_S/2); so the pinned–pinned wave (λ = 2Δx_S,
  c = 64) and its first sleeper-generated harmonics (c = 128 ± 64) are in the basis wherever their
  frequency is below the limit, i.e. several wavenumbers per sleeper bay.
- Convergence (UIC60, default track): the static point compliance above a sleeper is within
  2.3 % of an 8 kHz basis, and its variation over a sleeper bay (what a load feels as
  sleeper-passing excitation) within 8 % (2 kHz: −79 %, 4 kHz: +20 %, 6 and 8 kHz agree).
- Contact: the patch is ~1 cm long, far shorter than the shortest retained wave, so a force
  spread over the patch acts on every mode like a point force (sinc(κa) > 0.997). What is
  neglected is rail deformation at wavelengths below ~0.3 m (and above 3 kHz); the local
  deformation around the patch is the half-space part of the contact model (Boussinesq).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from rail_env._validation import in_range, positive
from rail_env.fem.waveguide import RailSection

#: ring length of the paper's track: 128 sleepers × 0.6 m [m]
RING_LENGTH = 76.8


def _lowest(K, M, n: int, sigma: float):
    """Lowest ``n`` eigenpairs of (K, M) by shift-invert about ``sigma`` < 0; shapes M-normalised."""
    n = min(n, K.shape[0] - 2)
    lam, vec = spla.eigsh(K.tocsc(), k=n, M=M.tocsc(), sigma=sigma, which="LM")
    order = np.argsort(lam)
    lam, vec = lam[order], vec[:, order]
    vec /= np.sqrt(np.einsum("ik,ik->k", vec, M @ vec))
    return np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi), vec


def _waves_below(section: RailSection, kappa: float, f_max: float, dofs=None, start: int = 12):
    """All waves of wavenumber κ below f_max [Hz]: (frequencies (k,), shapes (k, n_dof)).
    ``dofs`` restricts the problem to a subset of degrees of freedom (used at κ = 0)."""
    k0, k1, k2, M = section.matrices
    K = k0 + kappa * k1 + kappa**2 * k2
    if dofs is not None:
        K, M = K[dofs][:, dofs], M[dofs][:, dofs]
    sigma = -((2 * np.pi * 10.0) ** 2)  # below the rigid waves at κ = 0
    n = start
    while True:
        f, v = _lowest(K, M, n, sigma)
        if f[-1] > f_max or n >= K.shape[0] - 2:
            keep = f <= f_max
            return f[keep], v[:, keep].T
        n *= 2


@dataclass(frozen=True)
class RailModes:
    """Ring modes of one rail (paper eq. 28), unit modal mass over the ring.

    A *wave* is one cross-section eigenvector at κ_c; a *mode* is a wave with a phase β. Mode i:

        w_i(x, y, z) = a_i [U_w sin(κ x + β), V_w cos(κ x + β), W_w cos(κ x + β)],

    with w = ``wave[i]``, κ = ``wavenumbers[i]`` and a_i = ``scale[i]`` = sqrt(2/l_R) (c > 0) or
    sqrt(1/l_R) (c = 0), so ∫_ring ρ w_i·w_i dV = 1 kg.
    """

    section: RailSection  #: the cross-section the waves belong to
    ring_length: float  #: l_R [m]
    max_frequency: float  #: frequency limit of the basis [Hz]
    wave_c: np.ndarray  #: (n_waves,) int64 wavenumber index c ≥ 0 of each wave
    wave_frequencies: np.ndarray  #: (n_waves,) [Hz]
    wave_shapes: np.ndarray  #: (n_waves, n_nodes, 3) (U, V, W) per node, φᵀMφ = 1 kg/m
    wave: np.ndarray  #: (n_modes,) int64 wave index of each mode
    beta: np.ndarray  #: (n_modes,) phase β [rad], 0 or π/2
    build_time: float  #: wall time of the eigen-solutions [s]

    @property
    def n_modes(self) -> int:
        return int(self.wave.shape[0])

    @property
    def c(self) -> np.ndarray:
        """(n_modes,) int64 wavenumber index c_i."""
        return self.wave_c[self.wave]

    @property
    def wavenumbers(self) -> np.ndarray:
        """(n_modes,) κ_i = c_i 2π / l_R [rad/m]."""
        return self.c * (2 * np.pi / self.ring_length)

    @property
    def frequencies(self) -> np.ndarray:
        """(n_modes,) [Hz] (free rail, no support)."""
        return self.wave_frequencies[self.wave]

    @property
    def scale(self) -> np.ndarray:
        """(n_modes,) a_i [1/sqrt(m)] turning a unit-per-length wave into a unit-modal-mass mode."""
        return np.where(self.c > 0, np.sqrt(2.0 / self.ring_length), np.sqrt(1.0 / self.ring_length))

    @cached_property
    def _node_weights(self) -> np.ndarray:
        """(n_nodes,) area [m²] lumped to the nodes (HRZ: the diagonal of the consistent mass
        matrix scaled to the section's mass; T6 row sums vanish at the corners)."""
        d = self.section.matrices[3].diagonal()[0::3]
        return d * (self.section.area / d.sum())

    def head_motion(self, head_depth: float = 0.037) -> np.ndarray:
        """(n_waves, 4) rigid-body motion of the rail head per wave, in the section frame:
        (U0, V0, W0, Θ) = axial, lateral and vertical displacement of the crown point (y = 0,
        z = z_max) and roll about x [rad] (positive y → z), per unit wave amplitude.

        The head is taken as rigid (paper §2.3: the profiles move with one node and stay
        undeformed); its motion is the area-weighted least-squares rigid fit over the nodes less
        than ``head_depth`` [m] below the crown."""
        nodes = self.section.mesh.nodes
        crown = np.array([0.0, nodes[:, 1].max()])
        sel = nodes[:, 1] > crown[1] - positive("head_depth", head_depth)
        w = self._node_weights[sel]
        d = nodes[sel] - crown
        phi = self.wave_shapes[:, sel, :]  # (n_w, n_h, 3)
        # V = v0 − Θ dz, W = w0 + Θ dy: weighted normal equations in (v0, w0, Θ)
        A = np.zeros((2 * len(w), 3))
        A[0::2, 0], A[0::2, 2] = 1.0, -d[:, 1]
        A[1::2, 1], A[1::2, 2] = 1.0, d[:, 0]
        sw = np.repeat(np.sqrt(w), 2)
        rhs = phi[:, :, 1:].reshape(len(phi), -1) * sw
        sol = np.linalg.lstsq(A * sw[:, None], rhs.T, rcond=None)[0].T  # (n_w, 3)
        u0 = (phi[:, :, 0] * w).sum(1) / w.sum()
        return np.column_stack([u0, sol])

    def values_at(self, points) -> np.ndarray:
        """(n_waves, n_points, 3) wave shapes (U, V, W) interpolated at section points (n, 2) [m]
        with the T6 shape functions of the element that contains each point."""
        from rail_env.fem.elements import t6_shape

        mesh = self.section.mesh
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        corners = mesh.nodes[mesh.elements[:, :3]]
        out = np.zeros((len(self.wave_c), len(pts), 3))
        n, dn = np.empty(6), np.empty((6, 2))
        for j, p in enumerate(pts):
            # reference coordinates in every (straight-sided) element; keep the best inside one
            d1, d2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
            det = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
            r = p - corners[:, 0]
            xi = (r[:, 0] * d2[:, 1] - r[:, 1] * d2[:, 0]) / det
            eta = (d1[:, 0] * r[:, 1] - d1[:, 1] * r[:, 0]) / det
            outside = np.maximum.reduce([-xi, -eta, xi + eta - 1.0])
            e = int(np.argmin(outside))
            if outside[e] > 1e-6:
                raise ValueError(f"points: point {p} lies outside the section mesh")
            t6_shape(xi[e], eta[e], n, dn)
            out[:, j, :] = np.einsum("a,wac->wc", n, self.wave_shapes[:, mesh.elements[e], :])
        return out


def _ritz_basis(section: RailSection, kappas, f_limit: float):
    """M-orthonormal basis Q (n_dof, n_b) spanning the exact waves below ``f_limit`` at the
    sample wavenumbers ``kappas`` [rad/m]; also returns the lowest frequency at each sample."""
    vecs, lowest = [], []
    for kappa in kappas:
        f, v = _waves_below(section, kappa, f_limit, start=16)
        vecs.append(v)
        lowest.append(f[0] if len(f) else np.inf)
    B = np.concatenate(vecs).T
    M = section.matrices[3]
    S = B.T @ (M @ B)
    lam, X = np.linalg.eigh(0.5 * (S + S.T))
    keep = lam > 1e-13 * lam.max()  # drop numerically repeated directions
    return B @ (X[:, keep] / np.sqrt(lam[keep])), np.array(lowest)


def rail_modes(section: RailSection, *, ring_length: float = RING_LENGTH,
               max_frequency: float = 3000.0, max_c: int | None = None,
               sample_step: int = 16, cache: bool = False) -> RailModes:
    """All ring modes of ``section`` below ``max_frequency`` [Hz] on a ring of ``ring_length`` [m].

    ``max_c`` caps the wavenumber index (default: stop at the first c whose lowest wave lies
    above ``max_frequency``; see the module docstring for why that is enough).

    The waves at c = 0 are exact eigen-solutions. For c ≥ 1 the problem is solved exactly at
    sample wavenumbers (c = 1, 2, 4, … up to ``sample_step``, then every ``sample_step``) (waves up to 1.5·max_frequency), and at
    every c by Rayleigh–Ritz in the span of all sampled waves: the cross-section shapes change
    smoothly with κ, so the reduced problem (a few hundred dof, dense) reproduces the exact
    frequencies to < 0.1 % (tests/fem/test_rail_modes.py) at a small fraction of the cost.

    ``cache``: read/write the basis in the rail_env cache directory (``$RAIL_ENV_CACHE`` or
    ``~/.cache/rail_env``), keyed by a hash of the mesh, the material and these arguments."""
    l_r = positive("ring_length", ring_length)
    f_max = in_range("max_frequency", max_frequency, 1.0, 50e3)
    c_cap = 100_000 if max_c is None else int(in_range("max_c", max_c, 0, 100_000))
    step = int(in_range("sample_step", sample_step, 1, 1000))
    if cache:
        from rail_env import _cache

        t0 = time.perf_counter()
        names = ("wave_c", "wave_frequencies", "wave_shapes", "wave", "beta")

        def build():
            m = rail_modes(section, ring_length=l_r, max_frequency=f_max, max_c=max_c, sample_step=step)
            return {k: getattr(m, k) for k in names}

        parts = {"nodes": section.mesh.nodes, "elements": section.mesh.elements, "E": section.E, "nu": section.nu,
                 "rho": section.rho, "ring_length": l_r, "max_frequency": f_max, "max_c": max_c, "sample_step": step}
        arrays = _cache.load_or_build("rail_modes", parts, build, sources=("fem",))
        return RailModes(section=section, ring_length=l_r, max_frequency=f_max,
                         build_time=time.perf_counter() - t0, **{k: arrays[k] for k in names})
    t0 = time.perf_counter()
    n_dof = 3 * section.mesh.n_nodes
    dk = 2 * np.pi / l_r
    wc, wf, ws, mode_wave, mode_beta = [], [], [], [], []

    def add(c, f, shapes, betas):
        for fk, sk in zip(f, shapes):
            wc.append(c)
            wf.append(fk)
            ws.append(sk.reshape(-1, 3))
            for b in betas:
                mode_wave.append(len(wc) - 1)
                mode_beta.append(b)

    # c = 0: in-plane waves (β = 0) and axial waves (β = π/2) separately, so that the degenerate
    # rigid waves (y, z, roll | x) do not mix between the two phases.
    inplane = np.sort(np.concatenate([np.arange(1, n_dof, 3), np.arange(2, n_dof, 3)]))
    axial = np.arange(0, n_dof, 3)
    for dofs, beta in ((inplane, 0.0), (axial, np.pi / 2)):
        f, v = _waves_below(section, 0.0, f_max, dofs)
        full = np.zeros((len(f), n_dof))
        full[:, dofs] = v
        add(0, f, full, (beta,))
    # sample wavenumbers until the lowest wave has passed the limit (or the cap)
    # (geometric at small c, where the bending waves change shape fastest relative to κ)
    samples = [1]
    while samples[-1] < c_cap:
        lowest = _waves_below(section, samples[-1] * dk, 1.5 * f_max, start=4)[0]
        if len(lowest) == 0 or lowest[0] > f_max:
            break
        c_s = samples[-1]
        samples.append(min(2 * c_s if 2 * c_s <= step else c_s + step, c_cap))
    Q, _ = _ritz_basis(section, np.array(samples) * dk, 1.5 * f_max)
    k0, k1, k2, M = section.matrices
    R0, R1, R2 = (Q.T @ (k @ Q) for k in (k0, k1, k2))
    w_max2 = (2 * np.pi * f_max) ** 2
    for c in range(1, samples[-1] + 1):
        kappa = c * dk
        # only the eigenpairs below the limit (LAPACK ?syevr by value range)
        lam, y = sla.eigh(R0 + kappa * R1 + kappa**2 * R2, subset_by_value=(-np.inf, w_max2),
                          check_finite=False)
        if len(lam) == 0:
            break
        f = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
        add(c, f, (Q @ y).T, (0.0, np.pi / 2))
    return RailModes(
        section=section, ring_length=l_r, max_frequency=f_max,
        wave_c=np.array(wc, dtype=np.int64), wave_frequencies=np.array(wf),
        wave_shapes=np.array(ws), wave=np.array(mode_wave, dtype=np.int64),
        beta=np.array(mode_beta), build_time=time.perf_counter() - t0,
    )
