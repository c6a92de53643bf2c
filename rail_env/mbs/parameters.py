"""Parameters of the coach and of the simple track, SI, every value with its source.

The paper's coach comes from works that are not public (Diepen, Kim); the public set below is the
Manchester Benchmarks vehicle 1 (Iwnicki 1998/1999, a passenger coach) for masses, inertias and
suspension, with bolsters, the dry-friction carbody–bolster yaw joint and yaw dampers added as
documented in ../shared/reference/vehicle_track.md ("assumed" marks those additions). Replace any
value with ``dataclasses.replace(VehicleParameters(), name=value)``.

Suspension values are per element: "per axlebox" (8 on the coach), "per side" of a bogie (4).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rail_env import _validation as v
from rail_env.constants import FRICTION_COEFFICIENT, GRAVITY, NOMINAL_WHEEL_RADIUS

_MB = "Manchester benchmark vehicle 1 (Iwnicki 1998)"


def _check(obj) -> None:
    """Every float field must be a finite number (of any numeric type; stored as float); masses,
    inertias and lengths > 0; stiffnesses, dampings, torques and clearances >= 0. A bool field
    must be a bool. Raises ValueError naming the field."""
    for f in dataclasses.fields(obj):
        val, name = getattr(obj, f.name), f.name
        if f.type in ("bool", bool):
            if not isinstance(val, (bool, np.bool_)):
                raise ValueError(f"{name}: expected True or False, got {val!r}")
            object.__setattr__(obj, name, bool(val))
        elif f.type in ("float", float):
            if any(w in name for w in ("mass", "inertia", "radius", "semi_", "spacing", "height")):
                x = v.positive(name, val)
            else:
                x = v.non_negative(name, val)
            object.__setattr__(obj, name, x)


@dataclass(frozen=True)
class VehicleParameters:
    """The coach of paper Fig. 1: carbody, 2 bolsters, 2 bogie frames, 4 wheelsets.

    Heights are above the top of rail, lateral distances are semi-spacings from the centre line.
    """

    # --- masses and inertias (principal axes at the CoG) ---
    carbody_mass: float = 32_000.0  #: [kg] (MB)
    carbody_inertia_x: float = 56_800.0  #: roll [kg m²] (MB)
    carbody_inertia_y: float = 1_970_000.0  #: pitch [kg m²] (MB)
    carbody_inertia_z: float = 1_970_000.0  #: yaw [kg m²] (MB)
    bogie_mass: float = 2_615.0  #: [kg] (MB)
    bogie_inertia_x: float = 1_722.0  #: [kg m²] (MB)
    bogie_inertia_y: float = 1_476.0  #: [kg m²] (MB)
    bogie_inertia_z: float = 3_067.0  #: [kg m²] (MB)
    wheelset_mass: float = 1_813.0  #: [kg] (MB)
    wheelset_inertia_x: float = 1_120.0  #: roll [kg m²] (MB)
    wheelset_inertia_y: float = 112.0  #: spin about the axle [kg m²] (MB)
    wheelset_inertia_z: float = 1_120.0  #: yaw [kg m²] (MB)
    bolster_mass: float = 600.0  #: [kg] (assumed, vehicle_track.md); lumped into the carbody
    bolster_inertia_z: float = 300.0  #: yaw [kg m²] (assumed, vehicle_track.md)

    # --- geometry ---
    wheel_radius: float = NOMINAL_WHEEL_RADIUS  #: nominal rolling radius r0 [m] (MB, paper)
    semi_wheelbase: float = 1.28  #: half axle distance in a bogie [m] (MB)
    semi_bogie_distance: float = 9.5  #: half bogie-centre distance [m] (MB)
    primary_lateral_spacing: float = 1.0  #: primary springs at ±this [m] (MB)
    secondary_lateral_spacing: float = 1.0  #: secondary springs at ±this [m] (MB)
    carbody_cog_height: float = 1.8  #: [m] (MB)
    secondary_height: float = 0.8275  #: height of the secondary suspension plane [m] (MB)
    bogie_cog_height: float = 0.6  #: [m] (MB)

    # --- primary suspension, per axlebox ---
    k_primary_x: float = 31.391e6  #: longitudinal stiffness [N/m] (MB)
    k_primary_y: float = 3.884e6  #: lateral stiffness [N/m] (MB)
    k_primary_z: float = 1.22e6  #: vertical stiffness [N/m] (MB)
    c_primary_x: float = 15e3  #: longitudinal damping [N s/m] (MB)
    c_primary_y: float = 2e3  #: lateral damping [N s/m] (MB)
    c_primary_z: float = 4e3  #: vertical damping [N s/m] (MB)

    # --- secondary suspension, per side of a bogie ---
    k_secondary_x: float = 160e3  #: [N/m] (MB)
    k_secondary_y: float = 160e3  #: [N/m] (MB)
    k_secondary_z: float = 430e3  #: [N/m] (MB)
    c_secondary_x: float = 0.0  #: [N s/m] (MB: none)
    c_secondary_y: float = 32e3  #: [N s/m] (MB)
    c_secondary_z: float = 20e3  #: [N s/m] (MB)
    k_anti_roll: float = 940e3  #: anti-roll bar, per bogie, bogie–carbody roll [N m/rad] (MB)

    # --- lateral bump stop, bogie–carbody, one per bogie (MB: free play then stiffening) ---
    bump_stop_clearance: float = 0.025  #: free play [m] (MB)
    #: force–deflection points beyond the play, (total lateral displacement [m], force [N]) (MB)
    bump_stop_curve: tuple = ((0.025, 0.0), (0.030, 600.0), (0.060, 29.2e3), (0.065, 230e3))

    # --- dry-friction yaw joint carbody–bolster, one per bogie (assumed, vehicle_track.md) ---
    friction_torque: float = 20e3  #: sliding torque M0 [N m] (assumed: middle of 10–30 kN m)
    #: stiffness of the stick (bristle) phase, LuGre σ0 [N m/rad]: 10 MN m/rad puts the stick
    #: mode of the bolster (Izz 300 kg m²) at 29 Hz, resolved by the integrator (assumed)
    friction_stick_stiffness: float = 10e6
    friction_stick_damping_ratio: float = 0.5  #: LuGre σ1 as a damping ratio of the stick mode [-]

    # --- yaw dampers: 2 per bogie, longitudinal, carbody–bogie at ±1.25 m (vehicle_track.md) ---
    yaw_damper_lateral_spacing: float = 1.25  #: [m]
    yaw_damper_series_stiffness: float = 8e6  #: Maxwell series stiffness [N/m] (5–10 MN/m)
    yaw_damper_damping: float = 4.9e6  #: slope below blow-off [N s/m] (public high-speed set)
    yaw_damper_blowoff_velocity: float = 0.015  #: [m/s]
    yaw_damper_damping_blowoff: float = 10e3  #: slope above blow-off [N s/m]
    yaw_dampers: bool = True  #: fitted (False: the coach without yaw dampers)

    # --- wheel–rail ---
    friction_coefficient: float = FRICTION_COEFFICIENT  #: μ [-] (paper)

    def __post_init__(self):
        _check(self)
        # at most 1 as the env's mu and simulate's; the model itself takes any μ > 0 (the
        # energy test runs at 1e-9: frictionless), the user-facing calls ask μ >= 0.01 (config.MU)
        v.in_range("friction_coefficient", self.friction_coefficient, 0.0, 1.0, low_open=True)
        v.in_range("friction_stick_damping_ratio", self.friction_stick_damping_ratio, 0.0, 10.0)
        pts = v.sequence("bump_stop_curve", self.bump_stop_curve, None, "(displacement, force) pairs")
        if len(pts) < 2:
            raise ValueError(f"bump_stop_curve: expected >= 2 (displacement, force) pairs, got {pts!r:.80}")
        for k, p in enumerate(pts):
            p = v.sequence(f"bump_stop_curve[{k}]", p, 2, "numbers (displacement, force)")
            v.finite_scalar(f"bump_stop_curve[{k}][0]", p[0])
            v.finite_scalar(f"bump_stop_curve[{k}][1]", p[1])
        ys = [float(p[0]) for p in pts]
        fs = [float(p[1]) for p in pts]
        if any(b <= a for a, b in zip(ys, ys[1:])) or any(b < a for a, b in zip(fs, fs[1:])) or fs[0] < 0:
            raise ValueError("bump_stop_curve: displacements must increase and forces be >= 0, non-decreasing")

    @property
    def total_mass(self) -> float:
        """Mass of the coach [kg]."""
        return (self.carbody_mass + 2 * self.bolster_mass + 2 * self.bogie_mass
                + 4 * self.wheelset_mass)

    @property
    def static_wheel_load(self) -> float:
        """Static vertical wheel load Q0 = m g / 8 [N] (symmetric coach)."""
        return self.total_mass * GRAVITY / 8.0

    @property
    def axle_height(self) -> float:
        """Height of the axle above the rail = r0 [m]."""
        return self.wheel_radius


@dataclass(frozen=True)
class TrackParameters:
    """The simple track of paper Fig. 6: one rigid body under each wheelset with lateral y,
    vertical z and roll φ on springs and dampers to ground, carrying both rails.

    Chosen so that its lowest modes match the low-frequency receptance of the elastic track
    (vehicle_track.md, "Track"): a UIC60 rail (EI = 210 GPa × 30.55e-6 m⁴) on a foundation of rail
    pad (200 MN/m) in series with ballast (90 MN/m per sleeper end) every 0.6 m has the static
    point stiffness 8 E I β³ = 145 MN/m per rail (β = (k_f/4EI)^(1/4), k_f = 62 MN/m / 0.6 m),
    so 290 MN/m for the two rails. Its mass puts the vertical mode at the full-track resonance of
    the elastic track, 75 Hz with middle values: m = k/ω² = 1306 kg. The roll inertia is that mass
    at the rails (±0.75 m), so roll is at 75 Hz too. Lateral: 40 MN/m per rail (pads in shear and
    sleeper–ballast lateral resistance, a typical public value; assumed) gives 39 Hz. Damping:
    about four sleepers under a wheel, 50 kN s/m per sleeper end (Ripke range 47–60) ⇒ 400 kN s/m
    vertical (ζ ≈ 0.33); lateral the same ratio.
    """

    mass: float = 1306.0  #: [kg] (see above)
    roll_inertia: float = 735.0  #: [kg m²] = mass × 0.75²
    k_y: float = 80e6  #: lateral stiffness to ground, both rails [N/m]
    k_z: float = 290e6  #: vertical stiffness, both rails [N/m]
    k_roll: float = 163e6  #: roll stiffness [N m/rad] = 145 MN/m × 2 × 0.75²
    c_y: float = 210e3  #: [N s/m] (ζ ≈ 0.33)
    c_z: float = 400e3  #: [N s/m]
    c_roll: float = 225e3  #: [N m s/rad] (ζ ≈ 0.33)
    rigid: bool = False  #: True: rails fixed to ground (no track body), for tests

    def __post_init__(self):
        _check(self)

    def frequencies(self) -> tuple[float, float, float]:
        """Undamped (lateral, vertical, roll) frequencies of the unloaded track body [Hz]."""
        w = lambda k, m: math.sqrt(k / m) / (2 * math.pi)  # noqa: E731
        return w(self.k_y, self.mass), w(self.k_z, self.mass), w(self.k_roll, self.roll_inertia)


def passive_hunting_parameters(**changes) -> VehicleParameters:
    """The passive coach that hunts at the paper's 410 km/h (§3.2): the reference coach without
    its yaw dampers. With the reference yaw dampers (4.9 MN s/m) the coach is stable up to about
    500–530 km/h (speed sweep / run-down, see rail_env.mbs.scenarios), so they are left out; the
    dry-friction carbody–bolster joint stays. Without yaw dampers the nonlinear critical speed is
    about 175–200 km/h (run-down / sweep) and at 410 km/h the wheelsets run into a limit cycle with flange contact at
    about ±7 mm (paper Fig. 15: flange bends near ±6.5 mm). ``changes`` override further fields.
    """
    return dataclasses.replace(VehicleParameters(yaw_dampers=False), **changes)
