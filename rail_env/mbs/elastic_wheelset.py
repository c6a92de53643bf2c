"""The elastic wheelset in Eulerian (contact-fixed) modal coordinates (paper §2.1, eq. 12–27).

The wheelset's rigid-body motion is that of the axle-fixed frame A (all motions of the body frame
B except the spin χ, eq. 12) plus the spin χ(t); its deformation is the modal synthesis of the
axisymmetric free–free modes (:func:`rail_env.fem.axisymmetric_modes`, eq. 7–11) written in the
transformed coordinates q* of eq. 18 at the space-fixed azimuth θ = φ + χ (eq. 14), so a force at
the contact (θ = π, the bottom of the wheel) acts at fixed shape functions:

    w^A(θ) = Σ_j w_j(θ) q*_j                                                       (eq. 24)

Kinematics of a material particle seen in A (θ = φ + χ, so a particle at θ moves with θ̇ = χ̇):
for a double mode (j, p) of harmonic k, with J the quarter turn in the (q*_j, q*_p) plane,
(J q*)_j = −q*_p, (J q*)_p = q*_j,

    v = q̇* − k χ̇ J q*      (the particle's modal velocity)                        (eq. 23, 25)
    w*^A = Σ_j w_j(θ) v_j,   ẇ^A = w*^A + ω_AB × w^A,  ω_AB = (0, χ̇, 0)             (eq. 25, 26)

Note on the sign: for a deformation pattern fixed in A (q̇* = 0) a particle passes through it at
θ̇ = +χ̇, so ∂w/∂t|_φ = χ̇ ∂w/∂θ; with ∂u_{i,1}/∂θ = −k u_{i,2} (eq. 21) this gives the coefficient
q̇*_1 + kχ̇ q*_2 of u_{i,1}. The paper's eq. 21–23 take dθ/dt = −χ̇ and print the opposite sign of
the kχ̇ terms; the brute-force check in material coordinates (tests/mbs) decides for the form here.

Equations of motion. In material coordinates (body frame B spinning at χ̇ about y) the modes obey

    q̈ + 2ζω q̇ + ω² q + χ̇ G q̇ + ½ χ̈ G q + χ̇² (K_g − S) q = f + χ̇² f_c

with G_ab = 2 ∫ ρ w_a·(e_y × w_b) dV (Coriolis; ½ χ̈ G is the Euler term), S = ∫ ρ w_a⊥·w_b⊥ dV
(spin softening), K_g the geometric stiffness of the centrifugal prestress and f_c the
centrifugal load (k = 0 only: the static stretch of the wheels, ≈ 20 µm at 200 km/h), all from
:func:`rail_env.fem.axisymmetric.spin_matrices`. These are the terms a consistent linear theory of
a spinning body needs: K_g equals S exactly for the rigid rotation about the axis (so spin does
not load it), and G with S turn a lateral motion fixed in space into the correct motion seen in
B (a slender shaft keeps its bending frequency in the fixed frame). The free–free modes are
orthogonal to the rigid-body modes, so the rigid-body accelerations do not load them (A is a
mean-axis frame to first order). With q = R(−kχ) q* (eq. 18; G, S, K_g couple only modes of equal
k and commute with R) this becomes

    q̈* = f* + χ̇² f_c − 2ζω v − ω² q* − χ̇² (K_g − S) q* + k²χ̇² q* + 2kχ̇ J q̇* + kχ̈ J q*
          − χ̇ G v − ½ χ̈ G q*

with f* = Σ_c w_j(θ_c)·F_c the generalised forces of the coupling forces F_c (given in A) at the
coupling points: in q* the pair sees the gyroscopic term 2kχ̇J, the centrifugal-like k²χ̇² and
the χ̈ coupling; without the spin-inertia terms (``gyroscopic=False``, the paper's eq. 18–23
alone) the natural frequencies seen in the θ-fixed frame are exactly ω ± kχ̇.

Coupling points (Fig. 7 and Fig. 11): the two wheel–rail contacts (tape circle, θ = π) and the
two axle bearings (journal centres on the axis, where only k = 0, 1 move). The coupling
coordinates (`coupling_coordinates`) are their displacements plus the rim rotations at the
contacts; `static_flexibility` and `residual_flexibility` give the static correction of a basis
cut off at any frequency (`cut_off`; `rail_env.fem.static_flexibility`).

Mass properties (issue #16). The FE body (1788 kg, spin 113.2 kg m², tilt 976 kg m²) and
`VehicleParameters` (1813 / 112 / 1120, the Manchester benchmark's) differ. The reference for
the rigid-body motion is `VehicleParameters`, in both models: the paper's point is the rigid
against the elastic model of the same coach, and a stiffened elastic model can only reproduce
the rigid one if their rigid-body masses agree. The free–free modes are orthogonal to the
rigid-body motion (mean-axis frame), so the FE body supplies the deformation only. Its outline
cannot meet all three reference numbers at once (`rail_env.fem.wheelset_geometry`: the reference
evidently includes non-rotating parts), and the gap (−1.4 % mass, −13 % tilt inertia) is mass
that the modes do not carry.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numba import njit

from rail_env._validation import finite_array, in_range
from rail_env.constants import STEEL_E, STEEL_NU, STEEL_RHO

#: names of the default coupling points, in order
COUPLING_NAMES = ("wheel_rail_left", "wheel_rail_right", "bearing_left", "bearing_right")
#: the rim rotations at each wheel–rail coupling point, right-handed about the axes of A [rad]:
#: roll (about x, the tread line's inclination), pitch (about y, the tread's slope along the
#: rolling direction), yaw (about z, the rim's lateral bending along the rolling direction)
RIM_ROTATIONS = ("roll", "pitch", "yaw")
#: default modal damping ratio [-] (light structural damping of a shrink-fitted steel wheelset,
#: typically 0.1–2 %; an assumption, not from the paper)
DEFAULT_DAMPING = 0.01
#: lateral offset of the two tread points used for the rim rotation [m] (± from the tape circle)
_TREAD_BASE = 0.02


def default_coupling_points(nominal_radius: float = 0.46, tape_circle: float = 0.75,
                            journal_centre: float = 1.0) -> np.ndarray:
    """(4, 3) coupling points as rows (r [m], y [m], θ [rad]): left/right wheel–rail contact at the
    tape circle, bottom of the wheel (θ = π), left/right bearing at the journal centre on the axis."""
    return np.array([[nominal_radius, tape_circle, np.pi], [nominal_radius, -tape_circle, np.pi],
                     [0.0, journal_centre, 0.0], [0.0, -journal_centre, 0.0]])


@dataclass(frozen=True, eq=False)
class ElasticWheelset:
    """Modal body of the elastic wheelset in contact-fixed coordinates q* (paper eq. 18–27).

    Build with :meth:`default` (the cached default basis) or from any :class:`ModalBasis`.
    Arrays of the batch interface have the batch axis first; forces and displacements are in the
    axle-fixed frame A (x forward, y along the axle to the left, z up at rest).

    Use in a multibody step (state per wheelset: rigid-body pose/velocity of A, spin rate χ̇, and
    q*, q̇* (n,)):

    1. ``w, wdot = ws.kinematics(q, qd, chi_dot)`` (or the kernel :func:`coupling_kinematics`
       inside compiled code): deformation and particle deformation velocity (B, 4, 3) at the two
       contacts and the two bearings. Add ``w`` to the rigid-body position of each coupling point
       (``coupling_positions``) and ``wdot`` to its rigid-body velocity before the contact
       geometry / creepages and the axlebox spring deflections; ``tread_rotation(q)`` is the
       rim inclination that tilts the wheel profile at the contact (Fig. 10–11).
    2. Evaluate the wheel–rail and axlebox forces on the wheelset, rotate them into A, stack them
       (B, 4, 3) in the order of :data:`COUPLING_NAMES`.
    3. ``qdd = ws.acceleration(q, qd, chi_dot, chi_ddot, F)`` (kernel :func:`modal_acceleration`
       with ``*ws._kernel_args()``); the rigid-body equations use ``mass``, ``spin_inertia``,
       ``tilt_inertia`` and the same forces at the deformed points — the free–free modes do not
       enter the rigid-body mass matrix (mean-axis frame).

    The stiffest retained mode (5 kHz) needs an explicit step below ≈ 2.8/(2π·5 kHz) ≈ 90 µs
    (RK4); use ``dataclasses.replace(ws, basis=...)`` with a lower ``max_frequency`` for coarser
    steps.
    """

    basis: object  #: rail_env.fem.ModalBasis (elastic modes, rigid-body modes excluded)
    damping_ratio: float = DEFAULT_DAMPING  #: modal damping ratio ζ [-] (same for all modes)
    coupling_points: np.ndarray = field(default_factory=default_coupling_points)  #: (n_c, 3) (r [m], y [m], θ [rad])
    gyroscopic: bool = True  #: include the spin-inertia terms (Coriolis, Euler, softening, prestress, centrifugal load)
    #: harmonics the static flexibility sums (`static_flexibility`); None: those of ``basis``.
    #: `cut_off` keeps the full basis's, so that the correction refers to the same body.
    static_harmonics: tuple | None = None

    def __post_init__(self):
        in_range("damping_ratio", self.damping_ratio, 0.0, 1.0)
        cp = finite_array("coupling_points", self.coupling_points, ndim=2)
        if cp.shape[1] != 3:
            raise ValueError(f"coupling_points: expected shape (n_c, 3), got {cp.shape}")
        object.__setattr__(self, "coupling_points", cp)

    @classmethod
    def default(cls, *, max_frequency: float = 5000.0, element_size: float = 0.02,
                **kwargs) -> "ElasticWheelset":
        """The default passenger-coach wheelset (:mod:`rail_env.fem.wheelset_geometry`), all modes
        up to ``max_frequency`` [Hz]; the basis is read from the on-disk cache when present."""
        from rail_env.fem.axisymmetric import axisymmetric_modes
        from rail_env.fem.wheelset_geometry import (WheelsetDimensions, default_wheelset_axis_masses,
                                                    default_wheelset_outline)

        d = WheelsetDimensions()
        basis = axisymmetric_modes(default_wheelset_outline(d), E=STEEL_E, nu=STEEL_NU, rho=STEEL_RHO,
                                   max_frequency=max_frequency, element_size=element_size,
                                   axis_masses=default_wheelset_axis_masses(d))
        cp = default_coupling_points(_mm(d.nominal_radius), _mm(d.tape_circle), _mm(d.journal_centre))
        return cls(basis=basis, coupling_points=kwargs.pop("coupling_points", cp), **kwargs)

    # ------------------------------------------------------------------ modal data
    @property
    def n_modes(self) -> int:
        return self.basis.n_modes

    @property
    def n_coupling(self) -> int:
        return int(self.coupling_points.shape[0])

    @property
    def mass(self) -> float:
        """Total mass of the wheelset body [kg] (for the rigid-body equations)."""
        return self.basis.mass

    @property
    def spin_inertia(self) -> float:
        """Moment of inertia about the axle [kg m²]."""
        return self.basis.spin_inertia

    @property
    def tilt_inertia(self) -> float:
        """Moment of inertia about a diameter through the centre of mass (roll, yaw) [kg m²]."""
        return self.basis.tilt_inertia

    @cached_property
    def omega(self) -> np.ndarray:
        """(n,) natural angular frequencies ω_j [rad/s]."""
        return np.ascontiguousarray(self.basis.omega, dtype=np.float64)

    @cached_property
    def k(self) -> np.ndarray:
        """(n,) float64 harmonic k_j of each mode."""
        return self.basis.harmonics.astype(np.float64)

    @cached_property
    def partner(self) -> np.ndarray:
        """(n,) int64 index of the other member of the double mode (itself for k = 0)."""
        return np.ascontiguousarray(self.basis.partner, dtype=np.int64)

    @cached_property
    def j_sign(self) -> np.ndarray:
        """(n,) float64 s_j with (J q*)_j = s_j q*_partner(j): −1 for u_{i,1}, +1 for u_{i,2}, 0 for k = 0."""
        s = np.where(self.basis.family == 1, -1.0, 1.0)
        return np.where(self.basis.harmonics == 0, 0.0, s)

    @cached_property
    def coupling_nodes(self) -> np.ndarray:
        """(n_c,) int64 mesh node of each coupling point (the nearest node)."""
        nodes = self.basis.nodes
        return np.array([int(np.argmin(np.hypot(nodes[:, 0] - r, nodes[:, 1] - y)))
                         for r, y, _ in self.coupling_points], dtype=np.int64)

    @cached_property
    def coupling_shapes(self) -> np.ndarray:
        """(n_c, 3, n) mode vectors w_j(θ_c) (x, y, z) in A at the coupling points [1/sqrt(kg)]."""
        out = [self.basis.cartesian(n, th) for n, (_, _, th) in zip(self.coupling_nodes, self.coupling_points)]
        return np.ascontiguousarray(np.array(out), dtype=np.float64)

    @cached_property
    def coupling_positions(self) -> np.ndarray:
        """(n_c, 3) undeformed positions c^A (x, y, z) [m] of the coupling nodes in A (centre at the
        origin of the y axis of the outline)."""
        rn = self.basis.nodes[self.coupling_nodes]
        th = self.coupling_points[:, 2]
        return np.column_stack([rn[:, 0] * np.sin(th), rn[:, 1], rn[:, 0] * np.cos(th)])

    @cached_property
    def _spin(self) -> dict:
        """The spin matrices of the basis (`rail_env.fem.axisymmetric.spin_matrices`), cached on
        disk: a FE assembly of about a second that every model build would otherwise repeat."""
        from rail_env import _cache
        from rail_env.fem.axisymmetric import spin_matrices

        b = self.basis
        parts = {"nodes": np.asarray(b.nodes), "elements": np.asarray(b.elements), "shapes": np.asarray(b.shapes),
                 "harmonics": np.asarray(b.harmonics), "family": np.asarray(b.family), "E": float(b.E),
                 "nu": float(b.nu), "rho": float(b.rho), "axis_masses": np.asarray(b.axis_masses, float)}
        return _cache.load_or_build("wheelset_spin", parts, lambda: dict(spin_matrices(b)),
                                    sources=("fem", "mbs/elastic_wheelset.py"))

    @property
    def gyroscopic_matrix(self) -> np.ndarray:
        """(n, n) G_ab = 2 ∫ ρ w_a·(e_y × w_b) dV [-] (skew; per unit spin rate), including the
        non-rotating axis masses (a particle's Coriolis term does not care whether it spins)."""
        return self._spin["G"]

    @property
    def spin_stiffness(self) -> np.ndarray:
        """(n, n) K_g − S per unit χ̇² [-]: prestress stiffening minus spin softening."""
        return self._spin["Kg"] - self._spin["S"]

    @property
    def centrifugal_load(self) -> np.ndarray:
        """(n,) f_c per unit χ̇² [m sqrt(kg)]: generalised centrifugal load (k = 0 modes only)."""
        return self._spin["fc"]

    @cached_property
    def _tread_nodes(self) -> list:
        """Per wheel–rail coupling point (i, side, (inner node, field-side node), Δy [m]): the two
        tread nodes ±20 mm from the contact that give the rim's roll."""
        out = []
        nodes = self.basis.nodes
        bnd = np.unique(_boundary_nodes(self.basis))
        for i, (r, y, th) in enumerate(self.coupling_points):
            if r <= 0:
                continue
            side = np.sign(y)
            pick = []
            for dy in (-_TREAD_BASE, _TREAD_BASE):
                target = y + side * dy
                cand = bnd[np.abs(nodes[bnd, 1] - target) < 0.01]
                cand = cand[nodes[cand, 0] > r - 0.01] if len(cand) else cand
                n = cand[np.argmax(nodes[cand, 0])] if len(cand) else int(np.argmin(np.abs(nodes[bnd, 1] - target)))
                pick.append(int(n))
            out.append((i, side, tuple(pick), float(nodes[pick[1], 1] - nodes[pick[0], 1])))
        return out

    @property
    def coupling_coordinates(self) -> tuple:
        """Names of the coupling coordinates, in order: the displacements x, y, z (A frame) of
        each coupling point, then the rim rotations (`RIM_ROTATIONS`) of each wheel–rail point."""
        names = [f"{COUPLING_NAMES[c] if c < len(COUPLING_NAMES) else f'point{c}'}.{a}"
                 for c in range(self.n_coupling) for a in "xyz"]
        names += [f"{COUPLING_NAMES[i] if i < len(COUPLING_NAMES) else f'point{i}'}.{rot}"
                  for i, _, _, _ in self._tread_nodes for rot in RIM_ROTATIONS]
        return tuple(names)

    @cached_property
    def coupling_functionals(self) -> list:
        """The coupling coordinates as linear functionals of the displacement field
        (`rail_env.fem.static_flexibility`): the Cartesian displacements at the coupling nodes;
        the roll from the vertical displacements of the two tread nodes (right-handed about x,
        ∂w_z/∂y); pitch and yaw from the circumferential slopes at the contact: at the bottom of
        the wheel (θ = π) the arc s = rθ runs against x, so θ_y = −∂w_z/∂x = +∂w_z/∂s and
        θ_z = ∂w_y/∂x = −∂w_y/∂s (for θ = π; other azimuths take the same slopes)."""
        from rail_env.fem.static_flexibility import cartesian_functional, circumferential_slope_functional

        out = [cartesian_functional(n, th, a) for n, (_, _, th) in zip(self.coupling_nodes, self.coupling_points)
               for a in range(3)]
        for i, _, (n0, n1), dy in self._tread_nodes:
            r, _, th = self.coupling_points[i]
            z0, z1 = cartesian_functional(n0, th, 2)[0], cartesian_functional(n1, th, 2)[0]
            out.append([(z1[0], z1[1], z1[2] / dy), (z0[0], z0[1], -z0[2] / dy)])
            out.append(circumferential_slope_functional(self.coupling_nodes[i], th, r, 2))
            yaw = circumferential_slope_functional(self.coupling_nodes[i], th, r, 1)[0]
            out.append([(yaw[0], yaw[1], -yaw[2])])
        return out

    @cached_property
    def running_surfaces(self) -> tuple:
        """Per wheel–rail coupling point (wheel 0 left, 1 right) the mesh nodes of the wheel's
        running surface, from the flange tip to the field-side chamfer, ordered by their distance
        |y| from the wheelset centre: (nodes (m,) int64, |y| (m,) [m], r (m,) [m]). The contact
        moves along this contour (tread, flange root, flange face)."""
        nodes = self.basis.nodes
        bnd = np.unique(_boundary_nodes(self.basis))
        out = []
        for r0, y0, _ in self.coupling_points[self.coupling_points[:, 0] > 0]:
            side = np.sign(y0)
            d = side * nodes[bnd, 1]  # distance from the centre, positive on this wheel
            rim = bnd[(d > 0) & (nodes[bnd, 0] > r0 - 0.03)]
            d = side * nodes[rim, 1]
            tip = rim[np.argmax(nodes[rim, 0])]  # the flange tip: the largest radius
            face = d.max()  # the field-side face (a vertical edge of the outline)
            keep = (d >= side * nodes[tip, 1]) & (d < face - 1e-9)
            sel = rim[keep]
            # one node per distance: the outermost (the running surface, not the faces)
            order = np.lexsort((-nodes[sel, 0], side * nodes[sel, 1]))
            sel = sel[order]
            dist = side * nodes[sel, 1]
            first = np.concatenate([[True], np.diff(dist) > 1e-9])
            sel = sel[first]
            out.append((sel.astype(np.int64), side * nodes[sel, 1], nodes[sel, 0].copy()))
        return tuple(out)

    def tread_functionals(self, wheel: int, distance: float) -> list:
        """The six coupling coordinates (x, y, z, then `RIM_ROTATIONS`) of wheel ``wheel`` (0 left,
        1 right) at the point of its running surface ``distance`` [m] from the wheelset centre
        (|y| in A; the contact's actual position, not the tape circle), at the bottom of the
        wheel (θ = π): linear interpolation between the surface nodes; the roll from the vertical
        displacements ±20 mm along the surface, as for the coupling points."""
        from rail_env.fem.static_flexibility import cartesian_functional, circumferential_slope_functional

        nodes, dist, rad = self.running_surfaces[int(in_range("wheel", wheel, 0, len(self.running_surfaces) - 1))]
        d = float(in_range("distance", distance, dist[0], dist[-1]))
        side = 1.0 if wheel == 0 else -1.0
        th = np.pi

        def at(x):  # [(node, weight)] of the surface point at distance x (clipped to the surface)
            x = min(max(x, dist[0]), dist[-1])
            i = int(np.clip(np.searchsorted(dist, x) - 1, 0, len(dist) - 2))
            t = (x - dist[i]) / (dist[i + 1] - dist[i])
            return [(int(nodes[i]), 1.0 - t), (int(nodes[i + 1]), t)], (1.0 - t) * rad[i] + t * rad[i + 1]

        here, r = at(d)

        def combine(make, points):
            terms = []
            for node, wgt in points:
                for n, thn, w in make(node):
                    terms.append((n, thn, w * wgt))
            return terms

        out = [combine(lambda n, a=a: cartesian_functional(n, th, a), here) for a in range(3)]
        lo, _ = at(d - _TREAD_BASE)
        hi, _ = at(d + _TREAD_BASE)
        dy = side * (min(d + _TREAD_BASE, dist[-1]) - max(d - _TREAD_BASE, dist[0]))  # Δy in A
        roll = combine(lambda n: cartesian_functional(n, th, 2), hi)
        roll = [(n, thn, w / dy) for n, thn, w in roll]
        roll += [(n, thn, -w / dy) for n, thn, w in combine(lambda n: cartesian_functional(n, th, 2), lo)]
        out.append(roll)
        out.append(combine(lambda n: circumferential_slope_functional(n, th, r, 2), here))
        out.append([(n, thn, -w) for n, thn, w in combine(lambda n: circumferential_slope_functional(n, th, r, 1), here)])
        return out

    def tread_coupling(self, wheel: int, distance: float) -> np.ndarray:
        """(6, n) values of the modes at the six coupling coordinates of `tread_functionals`."""
        from rail_env.fem.static_flexibility import functional_values

        return functional_values(self.basis, self.tread_functionals(wheel, distance))

    @cached_property
    def coupling_matrix(self) -> np.ndarray:
        """(n_cc, n) values of the modes at the coupling coordinates (`coupling_coordinates`)
        [1/sqrt(kg), rad/(m sqrt(kg))]: the first 3 n_c rows are `coupling_shapes`."""
        from rail_env.fem.static_flexibility import functional_values

        return np.ascontiguousarray(functional_values(self.basis, self.coupling_functionals))

    @cached_property
    def tread_rotation_shapes(self) -> np.ndarray:
        """(n_wheels, n) rotation of the tread line at each wheel–rail coupling point about the
        rolling direction, per unit q*, positive when the rim inclines outwards (the field side
        moves towards the rail) [rad/(m sqrt(kg))]; from the vertical displacements of two tread
        nodes ±20 mm from the contact (the roll coupling coordinate, sign turned outward)."""
        n3 = 3 * self.n_coupling
        return np.array([-side * self.coupling_matrix[n3 + 3 * w]
                         for w, (_, side, _, _) in enumerate(self._tread_nodes)])

    @cached_property
    def static_flexibility(self) -> np.ndarray:
        """(n_cc, n_cc) exact static flexibility of the free wheelset at the coupling coordinates,
        with inertia relief [m/N, rad/(N m), m/(N m)] (`rail_env.fem.static_flexibility`),
        summed over `static_harmonics` (the harmonics above them are the contact's local
        deformation). Cached on disk."""
        from rail_env import _cache
        from rail_env.fem.static_flexibility import static_flexibility

        b = self.basis
        ks = tuple(sorted({int(k) for k in b.harmonics})) if self.static_harmonics is None \
            else tuple(int(k) for k in self.static_harmonics)
        parts = {"nodes": np.asarray(b.nodes), "elements": np.asarray(b.elements), "E": float(b.E),
                 "nu": float(b.nu), "rho": float(b.rho), "axis_masses": np.asarray(b.axis_masses, float),
                 "coupling_points": self.coupling_points, "harmonics": list(ks)}
        arrays = _cache.load_or_build(
            "wheelset_flexibility", parts,
            lambda: {"G": static_flexibility(b, self.coupling_functionals, harmonics=ks)},
            sources=("fem", "mbs/elastic_wheelset.py"))
        return arrays["G"]

    @cached_property
    def residual_flexibility(self) -> np.ndarray:
        """(n_cc, n_cc) residual flexibility R = G − Φ Ω⁻² Φᵀ of the modes this wheelset keeps
        against `static_flexibility` G: the quasi-static deformation of the truncated modes at
        the coupling coordinates (static correction), symmetric positive semidefinite."""
        from rail_env.fem.static_flexibility import residual_flexibility

        return residual_flexibility(self.static_flexibility, self.coupling_matrix, self.omega)

    def static_loads(self, wheel_load: float, bearing_load: float) -> np.ndarray:
        """(n_cc,) the coupling loads (`coupling_coordinates`) of the wheelset in static running:
        ``wheel_load`` [N] up at each contact, ``bearing_load`` [N] down at each journal."""
        F = np.zeros(len(self.coupling_coordinates))
        for side in ("left", "right"):
            F[self.coupling_coordinates.index(f"wheel_rail_{side}.z")] = wheel_load
            F[self.coupling_coordinates.index(f"bearing_{side}.z")] = -bearing_load
        return F

    def cut_off(self, max_frequency: float) -> "ElasticWheelset":
        """This wheelset with the modes up to ``max_frequency`` [Hz] only; its
        `residual_flexibility` then carries the rest, against the static flexibility of the
        full basis's harmonics."""
        import dataclasses

        ks = self.static_harmonics
        if ks is None:
            ks = tuple(sorted({int(k) for k in self.basis.harmonics}))
        return dataclasses.replace(self, basis=self.basis.truncated(max_frequency), static_harmonics=ks)

    def static_response(self, loads, *, corrected: bool = True) -> np.ndarray:
        """(B, n_cc) quasi-static values of the coupling coordinates under the generalised loads
        ``loads`` (B, n_cc) conjugate to them (forces [N] at the points in A, moments [N m] about
        the rim axes), without spin, with inertia relief: the kept modes' static deflection, plus
        the residual flexibility's share with ``corrected`` (then exact for any cut-off)."""
        F = np.atleast_2d(finite_array("loads", loads))
        n_cc = len(self.coupling_functionals)
        if F.shape[1] != n_cc:
            raise ValueError(f"loads: expected shape (B, {n_cc}) (coupling_coordinates), got {F.shape}")
        Phi = self.coupling_matrix
        w = ((F @ Phi) / self.omega**2) @ Phi.T
        if corrected:
            w = w + F @ self.residual_flexibility
        return w

    # ------------------------------------------------------------------ matrices
    @property
    def generalised_mass(self) -> np.ndarray:
        """(n, n) modal mass matrix [-]: the identity (mass-normalised modes)."""
        return np.eye(self.n_modes)

    @property
    def generalised_stiffness(self) -> np.ndarray:
        """(n, n) modal stiffness diag(ω²) [1/s²] (without spin)."""
        return np.diag(self.omega**2)

    @property
    def damping_matrix(self) -> np.ndarray:
        """(n, n) modal damping diag(2ζω) [1/s]."""
        return np.diag(2.0 * self.damping_ratio * self.omega)

    def jk_matrix(self) -> np.ndarray:
        """(n, n) the matrix kJ with (kJ q*)_j = k_j s_j q*_partner(j) [-]."""
        n = self.n_modes
        m = np.zeros((n, n))
        m[np.arange(n), self.partner] = self.k * self.j_sign
        return m

    def system_matrices(self, chi_dot: float, chi_ddot: float = 0.0):
        """(M, C, K), each (n, n), of M q̈* + C q̇* + K q* = f* + χ̇² f_c at spin rate ``chi_dot``
        [rad/s] and spin acceleration ``chi_ddot`` [rad/s²]: the generalised mass (identity), the
        damping + gyroscopic matrix [1/s] and the stiffness + circulatory matrix [1/s²]
        (f_c: :attr:`centrifugal_load`, zero with ``gyroscopic=False``)."""
        n = self.n_modes
        kJ = self.jk_matrix()
        d = np.diag(2 * self.damping_ratio * self.omega)
        G = self.gyroscopic_matrix if self.gyroscopic else np.zeros((n, n))
        P = self.spin_stiffness if self.gyroscopic else np.zeros((n, n))
        K = (np.diag(self.omega**2) - chi_dot * d @ kJ - (self.k * chi_dot) ** 2 * np.eye(n)
             - chi_ddot * kJ - chi_dot**2 * G @ kJ + 0.5 * chi_ddot * G + chi_dot**2 * P)
        C = d - 2 * chi_dot * kJ + chi_dot * G
        return np.eye(n), C, K

    # ------------------------------------------------------------------ batch interface
    @cached_property
    def _spin_csr(self):
        """G and K_g − S in CSR form (indptr, indices, data) each, and f_c: they couple only modes
        of equal k (and, for k = 0, torsion with axial/radial for G), so they are mostly zeros."""
        import scipy.sparse as sp

        n = self.n_modes
        out = []
        for A in ((self.gyroscopic_matrix, self.spin_stiffness) if self.gyroscopic else (np.zeros((n, n)),) * 2):
            A = sp.csr_matrix(A)
            out += [A.indptr.astype(np.int64), A.indices.astype(np.int64), A.data.astype(np.float64)]
        fc = self.centrifugal_load if self.gyroscopic else np.zeros(n)
        return (*out, np.ascontiguousarray(fc, dtype=np.float64))

    def _kernel_args(self):
        """The model arrays of :func:`modal_acceleration` after the state arrays, in order."""
        return (self.coupling_shapes, self.omega, float(self.damping_ratio), self.k, self.partner,
                self.j_sign, *self._spin_csr)

    def acceleration(self, q_star, q_star_dot, chi_dot, chi_ddot, forces, out=None) -> np.ndarray:
        """Modal accelerations q̈* (B, n) [m sqrt(kg)/s²].

        ``q_star``, ``q_star_dot`` (B, n); ``chi_dot`` [rad/s], ``chi_ddot`` [rad/s²] (B,);
        ``forces`` (B, n_c, 3) [N]: the forces on the wheelset at the coupling points, in A
        (rail on wheel at the contacts, axlebox on journal at the bearings).
        """
        n, nc = self.n_modes, self.n_coupling
        q = np.ascontiguousarray(finite_array("q_star", q_star, ndim=2, shape=(None, n)))
        B = q.shape[0]
        qd = np.ascontiguousarray(finite_array("q_star_dot", q_star_dot, shape=(B, n)))
        cd = np.ascontiguousarray(np.broadcast_to(finite_array("chi_dot", chi_dot), (B,)))
        cdd = np.ascontiguousarray(np.broadcast_to(finite_array("chi_ddot", chi_ddot), (B,)))
        F = np.ascontiguousarray(finite_array("forces", forces, shape=(B, nc, 3)))
        if out is None:
            out = np.empty_like(q)
        modal_acceleration(q, qd, cd, cdd, F, *self._kernel_args(), out)
        return out

    def deformation(self, q_star) -> np.ndarray:
        """(B, n_c, 3) deformation w^A [m] at the coupling points (eq. 24)."""
        return np.einsum("cxn,bn->bcx", self.coupling_shapes, np.atleast_2d(q_star))

    def kinematics(self, q_star, q_star_dot, chi_dot, w_out=None, wdot_out=None):
        """(w^A, ẇ^A), each (B, n_c, 3), at the coupling points by the compiled kernel
        :func:`coupling_kinematics`: deformation [m] (eq. 24) and the particle's deformation
        velocity relative to its rigid-body motion seen in A [m/s] (eq. 25–26)."""
        q = np.ascontiguousarray(np.atleast_2d(q_star), dtype=np.float64)
        qd = np.ascontiguousarray(np.atleast_2d(q_star_dot), dtype=np.float64)
        cd = np.ascontiguousarray(np.broadcast_to(np.asarray(chi_dot, dtype=np.float64), (q.shape[0],)))
        shape = (q.shape[0], self.n_coupling, 3)
        w_out = np.empty(shape) if w_out is None else w_out
        wdot_out = np.empty(shape) if wdot_out is None else wdot_out
        coupling_kinematics(q, qd, cd, self.coupling_shapes, self.k, self.partner, self.j_sign, w_out, wdot_out)
        return w_out, wdot_out

    def deformation_velocity(self, q_star, q_star_dot, chi_dot, *, relative: bool = True) -> np.ndarray:
        """(B, n_c, 3) deformation velocity [m/s] at the coupling points: with ``relative`` the
        velocity of the particle relative to its rigid-body motion seen in A, ẇ^A = w*^A +
        ω_AB × w^A (eq. 26); otherwise w*^A alone (eq. 25)."""
        q = np.atleast_2d(q_star)
        v = np.atleast_2d(q_star_dot) - np.asarray(chi_dot, dtype=float).reshape(-1, 1) * self._kj_apply(q)
        wstar = np.einsum("cxn,bn->bcx", self.coupling_shapes, v)
        if not relative:
            return wstar
        w = self.deformation(q)
        om = np.zeros((q.shape[0], 1, 3))
        om[:, 0, 1] = chi_dot
        return wstar + np.cross(om, w)

    def tread_rotation(self, q_star) -> np.ndarray:
        """(B, n_wheels) outward rim inclination at the contacts [rad] (positive: field side down)."""
        return np.atleast_2d(q_star) @ self.tread_rotation_shapes.T

    def static_deflection(self, forces) -> np.ndarray:
        """q* (B, n) of the static deformation under balanced coupling ``forces`` (B, n_c, 3) [N]
        without spin (inertia relief: the free–free modes ignore the rigid-body share)."""
        f = np.einsum("cxn,bcx->bn", self.coupling_shapes, np.atleast_3d(forces).reshape(-1, self.n_coupling, 3))
        return f / self.omega**2

    def _kj_apply(self, q):
        return q[:, self.partner] * (self.k * self.j_sign)


def _mm(x: float) -> float:
    from rail_env.units import to_si

    return to_si(x, "mm")


def _boundary_nodes(basis) -> np.ndarray:
    from rail_env.fem.mesh import Mesh

    return Mesh(nodes=basis.nodes, elements=basis.elements).boundary_edges.ravel()


@njit(cache=True)
def modal_acceleration(q, qd, chid, chidd, forces, phi, omega, zeta, k, partner, sgn,
                       g_indptr, g_indices, g_data, p_indptr, p_indices, p_data, fc, out):
    """q̈* (B, n) of the modal coordinates in θ-fixed form (module docstring); writes ``out``.

    q, qd (B, n); chid, chidd (B,) [rad/s, rad/s²]; forces (B, n_c, 3) [N] in A; phi (n_c, 3, n)
    mode vectors at the coupling points; omega, k, sgn (n,); partner (n,) int64; the gyroscopic
    matrix G and the spin stiffness K_g − S in CSR form (indptr (n+1,), indices, data); the
    centrifugal load fc (n,).
    """
    nb, n = q.shape
    nc = phi.shape[0]
    v = np.empty(n)
    jq = np.empty(n)
    jqd = np.empty(n)
    for b in range(nb):
        cd, cdd = chid[b], chidd[b]
        for j in range(n):
            p = partner[j]
            jq[j] = k[j] * sgn[j] * q[b, p]
            jqd[j] = k[j] * sgn[j] * qd[b, p]
            v[j] = qd[b, j] - cd * jq[j]  # eq. 23: the particle's modal velocity
        for j in range(n):
            f = 0.0
            for c in range(nc):  # generalised force of the coupling forces at fixed θ
                f += phi[c, 0, j] * forces[b, c, 0] + phi[c, 1, j] * forces[b, c, 1] + phi[c, 2, j] * forces[b, c, 2]
            g = 0.0
            for m in range(g_indptr[j], g_indptr[j + 1]):
                i = g_indices[m]
                g += g_data[m] * (cd * v[i] + 0.5 * cdd * q[b, i])
            for m in range(p_indptr[j], p_indptr[j + 1]):
                g += cd * cd * p_data[m] * q[b, p_indices[m]]
            f += cd * cd * fc[j]
            kc = k[j] * cd
            out[b, j] = (f - 2.0 * zeta * omega[j] * v[j] - (omega[j] * omega[j] - kc * kc) * q[b, j]
                         + 2.0 * cd * jqd[j] + cdd * jq[j] - g)


@njit(cache=True)
def coupling_kinematics(q, qd, chid, phi, k, partner, sgn, w_out, wdot_out):
    """Deformation w^A (eq. 24) and particle deformation velocity ẇ^A = Σ w_j v_j + ω_AB × w^A
    (eq. 25–26) at the coupling points; q, qd (B, n), chid (B,), phi (n_c, 3, n); writes
    w_out, wdot_out (B, n_c, 3) [m, m/s]."""
    nb, n = q.shape
    nc = phi.shape[0]
    for b in range(nb):
        cd = chid[b]
        for c in range(nc):
            for x in range(3):
                w_out[b, c, x] = 0.0
                wdot_out[b, c, x] = 0.0
        for j in range(n):
            vj = qd[b, j] - cd * k[j] * sgn[j] * q[b, partner[j]]  # eq. 23
            for c in range(nc):
                for x in range(3):
                    w_out[b, c, x] += phi[c, x, j] * q[b, j]
                    wdot_out[b, c, x] += phi[c, x, j] * vj
        for c in range(nc):  # ω_AB × w with ω_AB = (0, χ̇, 0): (χ̇ w_z, 0, −χ̇ w_x)
            wdot_out[b, c, 0] += cd * w_out[b, c, 2]
            wdot_out[b, c, 2] -= cd * w_out[b, c, 0]
