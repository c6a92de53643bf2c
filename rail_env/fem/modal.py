"""The modal basis of a rotationally symmetric body and its on-disk cache (paper eq. 7–11).

A mode ``j`` of harmonic ``k = harmonics[j]`` has, in the cylindrical components (T, V, R) =
(tangential, axial, radial) of paper eq. 6–7, the amplitudes ``shapes[j]`` (n_nodes, 3) on the
nodes of the (r, y) mesh and the circumferential dependence of its ``family`` (eq. 9–10)::

    family 1:  T = T_k sin kφ,   V = V_k cos kφ,   R = R_k cos kφ      (u_{i,1}, eq. 9)
    family 2:  T = −T_k cos kφ,  V = V_k sin kφ,   R = R_k sin kφ      (u_{i,2}, eq. 10)

i.e. u_A = (0, V_k, R_k), u_B = (T_k, 0, 0) in eq. 7. For k ≠ 0 both members of a double mode
are listed, family 1 first, with the same amplitudes. For k = 0 the two families are different
modes: family 1 are the axial/radial ("umbrella", extensional) modes (T_k = 0) and family 2 the
torsional modes (V_k = R_k = 0). Shapes are mass-normalised over the full 3-D body,
∫ ρ w_i·w_j dV = δ_ij, so they carry the unit 1/sqrt(kg) and the modal coordinates q the unit
m·sqrt(kg).

Bases are cached on disk by `rail_env._cache` (``$RAIL_ENV_CACHE`` or ``~/.cache/rail_env``):
keyed by a hash of everything the basis depends on, the fem code included, written atomically,
verified on load and rebuilt with a warning when corrupt.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from rail_env import _cache


@dataclass(frozen=True, eq=False)
class ModalBasis:
    """Elastic modes of an axisymmetric body (rigid-body modes excluded), mass-normalised."""

    nodes: np.ndarray  #: (n_nodes, 2) node coordinates (r, y) [m]
    elements: np.ndarray  #: (n_elements, 6) int64 T6 connectivity of the (r, y) mesh
    frequencies: np.ndarray  #: (n_modes,) natural frequencies [Hz], ascending; double modes twice
    harmonics: np.ndarray  #: (n_modes,) int64 circumferential harmonic k (nodal diameters)
    family: np.ndarray  #: (n_modes,) int64 1 or 2: member u_{i,1} (eq. 9) or u_{i,2} (eq. 10)
    shapes: np.ndarray  #: (n_modes, n_nodes, 3) amplitudes (T_k, V_k, R_k) [1/sqrt(kg)]
    mass: float  #: total mass [kg] (body of revolution plus axis masses)
    spin_inertia: float  #: moment of inertia about the symmetry (y) axis [kg m²]
    tilt_inertia: float  #: moment of inertia about a diameter through the centre of mass [kg m²]
    centre: float  #: axial coordinate y of the centre of mass [m]
    rigid_frequencies: np.ndarray  #: (n_rigid,) frequencies of the separated rigid-body modes [Hz] (≈ 0)
    rigid_harmonics: np.ndarray  #: (n_rigid,) int64 their harmonic k (0: axial shift, spin; 1: lateral shift, tilt)
    axis_masses: np.ndarray  #: (n_am, 2) non-rotating point masses on the axis, rows (y [m], mass [kg])
    axis_mass_nodes: np.ndarray  #: (n_am,) int64 the axis nodes carrying them
    E: float  #: Young's modulus [Pa]
    nu: float  #: Poisson's ratio [-]
    rho: float  #: density [kg/m³]
    max_frequency: float  #: modes were kept up to this frequency [Hz]
    element_size: float  #: target element size of the mesh [m]
    build_time: float = 0.0  #: wall time to build the basis (mesh, assembly, eigensolves) [s]

    @property
    def n_modes(self) -> int:
        return int(self.frequencies.shape[0])

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def omega(self) -> np.ndarray:
        """(n_modes,) natural angular frequencies [rad/s]."""
        return 2.0 * np.pi * self.frequencies

    @cached_property
    def partner(self) -> np.ndarray:
        """(n_modes,) int64 index of the other member of a double mode (itself for k = 0)."""
        idx = np.arange(self.n_modes)
        p = idx.copy()
        double = self.harmonics != 0
        p[double & (self.family == 1)] += 1
        p[double & (self.family == 2)] -= 1
        return p

    def circumferential(self, j: int, phi) -> np.ndarray:
        """(…, 3) factors multiplying (T_k, V_k, R_k) of mode ``j`` at azimuth ``phi`` [rad]."""
        k = int(self.harmonics[j])
        phi = np.asarray(phi, dtype=float)
        c, s = np.cos(k * phi), np.sin(k * phi)
        if self.family[j] == 1:
            return np.stack([s, c, c], axis=-1)
        return np.stack([-c, s, s], axis=-1)

    def cylindrical(self, node: int, phi: float) -> np.ndarray:
        """(n_modes, 3) mode displacements (T, V, R) [1/sqrt(kg)] at ``node`` and azimuth ``phi``."""
        return self.shapes[:, node, :] * self.factors(phi)

    def factors(self, phi: float) -> np.ndarray:
        """(n_modes, 3) circumferential factors of all modes at azimuth ``phi`` [rad]."""
        k = self.harmonics.astype(float)
        c, s = np.cos(k * phi), np.sin(k * phi)
        f1 = np.stack([s, c, c], axis=1)
        f2 = np.stack([-c, s, s], axis=1)
        return np.where((self.family == 1)[:, None], f1, f2)

    def cartesian(self, node: int, theta: float) -> np.ndarray:
        """(3, n_modes) Cartesian mode vectors w_j (x, y, z) [1/sqrt(kg)] at ``node`` and azimuth
        ``theta`` (eq. 8/24): the body frame where ``theta`` is the material azimuth φ, the
        axle-fixed frame A where it is the contact-fixed azimuth θ."""
        t, v, r = self.cylindrical(node, theta).T
        c, s = np.cos(theta), np.sin(theta)
        return np.stack([t * c + r * s, v, -t * s + r * c])  # A_2(θ) (T, V, R), eq. 6

    def mode_table(self) -> list[dict]:
        """One row per distinct mode: frequency [Hz], k, multiplicity and a type label."""
        rows = []
        for j in range(self.n_modes):
            if self.harmonics[j] != 0 and self.family[j] == 2:
                continue
            rows.append({
                "frequency": float(self.frequencies[j]),
                "k": int(self.harmonics[j]),
                "multiplicity": 1 if self.harmonics[j] == 0 else 2,
                "type": mode_type(self, j),
            })
        return rows

    def truncated(self, max_frequency: float) -> "ModalBasis":
        """The basis with the modes up to ``max_frequency`` [Hz] only (both members of a double
        mode together), the same mesh and body; ``max_frequency`` must not exceed this basis's."""
        f = float(max_frequency)
        if not 0.0 < f <= self.max_frequency:
            raise ValueError(f"max_frequency: must lie in (0, {self.max_frequency}] Hz (the basis's own "
                             f"limit), got {max_frequency}")
        keep = self.frequencies <= f
        keep |= keep[self.partner]
        return dataclasses.replace(self, frequencies=self.frequencies[keep], harmonics=self.harmonics[keep],
                                   family=self.family[keep], shapes=self.shapes[keep], max_frequency=f)

    # --- files -------------------------------------------------------------------------------
    def arrays(self) -> dict:
        """The basis as named arrays (what `save` writes and the cache holds)."""
        return {f.name: np.asarray(getattr(self, f.name)) for f in dataclasses.fields(self)}

    @classmethod
    def from_arrays(cls, arrays: dict) -> "ModalBasis":
        kw = {}
        for f in dataclasses.fields(cls):
            a = arrays[f.name]
            kw[f.name] = a.item() if a.ndim == 0 else a
        return cls(**kw)

    def save(self, path) -> Path:
        """Write the basis to ``path`` (.npz) atomically, with a checksum (`rail_env._cache`)."""
        return _cache.save(Path(path), self.arrays())

    @classmethod
    def load(cls, path) -> "ModalBasis":
        """Read a basis written by :meth:`save` (verified; no pickle)."""
        return cls.from_arrays(_cache._load(Path(path)))


def _node_weights(basis: ModalBasis) -> np.ndarray:
    """(n_nodes,) lumped ∫ r dA share of each node [m³] (corner-free T6-like split by thirds)."""
    e = basis.elements
    p = basis.nodes[e[:, :3]]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    rc = p[:, :, 0].mean(axis=1)
    w = np.zeros(basis.n_nodes)
    np.add.at(w, e[:, 3:].ravel(), np.repeat(area * rc / 3.0, 3))  # mid-side nodes carry the mass
    return w


def mode_type(basis: ModalBasis, j: int) -> str:
    """A short label of mode ``j`` from its harmonic, its dominant displacement component and
    whether its kinetic energy sits in the axle (r < ¼ of the largest radius) or the wheels."""
    k = int(basis.harmonics[j])
    w = _node_weights(basis)
    u2 = basis.shapes[j] ** 2 * w[:, None]  # (n_nodes, 3) energy indicator per component
    axle = basis.nodes[:, 0] < 0.25 * basis.nodes[:, 0].max()
    total = u2.sum()
    axle_share = u2[axle].sum() / total if total > 0 else 0.0
    e = u2[~axle].sum(axis=0)  # wheel region, per component (T, V, R)
    axial = e[1] >= e[0] + e[2]
    if k == 0:
        if basis.family[j] == 2:
            return "torsion"
        if axle_share > 0.5:
            return "axle axial"
        return "wheel axial (umbrella, k=0)" if axial else "wheel radial (k=0)"
    if k == 1:
        if axle_share > 0.25:
            return "axle bending"
        return "bending, wheels tilting (k=1)" if axial else "wheel in-plane (k=1)"
    return f"wheel axial, {k} nodal diameters" if axial else f"wheel in-plane, {k} nodal diameters"
