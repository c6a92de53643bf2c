"""Parameters of the elastic ring track (paper §2.2, Fig. 4): the UIC60 rails and their
section mesh, the rail-mode cut-off, the pads, the ballast and the B70 sleepers.

Kept apart from the assembly so the values can be read, validated and varied
(``dataclasses.replace``) without building the model.
"""

from __future__ import annotations

from dataclasses import dataclass

from rail_env import _validation as val
from rail_env.constants import GAUGE, RAIL_INCLINATION, STEEL_E, STEEL_NU, STEEL_RHO


@dataclass(frozen=True)
class ElasticTrackParameters:
    """Parameters of the elastic track (vehicle_track.md, "Track", after the paper and Ripke).
    Replace any value with ``dataclasses.replace``. "assumed" marks values not in the reference."""

    n_sleepers: int = 128  #: sleepers on the ring (paper) [-], even
    sleeper_spacing: float = 0.6  #: Δx_S [m] (paper)
    rail_axis_y: float = 0.5 * (GAUGE + 0.072)  #: rail axis from the track centre [m] (gauge + head width)/2
    inclination: float = RAIL_INCLINATION  #: rail inclination towards the track centre [-] (paper 1:40)
    E: float = STEEL_E  #: rail Young's modulus [Pa]
    nu: float = STEEL_NU  #: rail Poisson's ratio [-]
    rho: float = STEEL_RHO  #: rail density [kg/m³]
    element_size: float = 0.006  #: cross-section T6 element size [m]
    max_frequency: float = 3000.0  #: rail-mode frequency limit [Hz] (rail_modes docstring)
    rail_damping: float = 0.005  #: modal damping ratio of the free rail [-] (assumed, steel + joints)
    pad_stiffness: float = 200e6  #: per rail seat, normal to the seat [N/m] (vehicle_track.md middle)
    pad_damping: float = 50e3  #: per rail seat, normal [N s/m] (vehicle_track.md 28–75)
    pad_shear_ratio: float = 0.25  #: pad lateral/longitudinal over normal stiffness and damping [-] (assumed)
    pad_length: float = 0.15  #: pad length along the rail [m] (assumed, 148 mm pads)
    ballast_stiffness: float = 90e6  #: vertical, per sleeper end [N/m] (vehicle_track.md 40–140)
    ballast_damping: float = 50e3  #: vertical, per sleeper end [N s/m] (vehicle_track.md 47–60)
    ballast_shear_ratio: float = 0.5  #: lateral/longitudinal over vertical, ballast [-] (assumed)
    ballast_footprint: tuple = (0.3, 0.9)  #: (along x, along y) of each sleeper end's support [m] (assumed, B70)
    sleeper_mass: float = 280.0  #: B70 monoblock [kg] (vehicle_track.md)
    sleeper_size: tuple = (0.3, 2.6, 0.2)  #: (width x, length y, height z) of the B70 prism [m] (assumed)
    pad_points: tuple = (2, 3)  #: Gauss points of the pad (along x, across the foot) [-]

    def __post_init__(self):
        if int(self.n_sleepers) != self.n_sleepers or self.n_sleepers < 4 or self.n_sleepers % 2:
            raise ValueError(f"n_sleepers: must be an even integer >= 4, got {self.n_sleepers!r}")
        for name in ("sleeper_spacing", "rail_axis_y", "E", "rho", "element_size", "max_frequency",
                     "pad_stiffness", "pad_length", "ballast_stiffness", "sleeper_mass"):
            val.positive(name, getattr(self, name))
        for name in ("inclination", "rail_damping", "pad_damping", "pad_shear_ratio",
                     "ballast_damping", "ballast_shear_ratio"):
            val.non_negative(name, getattr(self, name))
        val.in_range("nu", self.nu, 0.0, 0.5, high_open=True)
        for name in ("ballast_footprint", "sleeper_size"):
            for x in getattr(self, name):
                val.positive(name, x)

    @property
    def ring_length(self) -> float:
        """l_R = n_S Δx_S [m]."""
        return self.n_sleepers * self.sleeper_spacing

    @property
    def sleeper_inertia(self) -> tuple:
        """(I_xx, I_yy, I_zz) [kg m²] of the sleeper as a uniform prism of ``sleeper_size``."""
        w, l, h = self.sleeper_size
        m = self.sleeper_mass
        return (m * (l * l + h * h) / 12, m * (w * w + h * h) / 12, m * (l * l + w * w) / 12)
