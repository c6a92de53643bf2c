"""Wheel–rail contact: geometry (contact points, interpenetration, rigid slip, tables) and
mechanics (Boussinesq–Cerruti half-space solvers, Hertz, Kalker, FASTSIM, frictional power).

Paper §2.3, eq. 29–43. Public names (docs/architecture.md §3) are imported lazily from their modules.
"""

from rail_env._lazy import lazy_exports

_NAMES = {
    # geometry (issue #2)
    "Track": "geometry",
    "WheelsetPose": "geometry",
    "contact_search": "geometry",
    "rigid_contact_pose": "geometry",
    "PatchGeometry": "gap",
    "WheelsetVelocity": "gap",
    "contact_patches": "gap",
    "ContactTable": "table",
    "contact_table": "table",
    "BranchTable": "table",
    "branch_table": "table",
    "equivalent_conicity": "conicity",
    # mechanics (issue #3)
    "Material": "material",
    "influence_coefficients": "influence",
    "NormalSolution": "normal",
    "solve_normal": "normal",
    "TangentialSolution": "tangential",
    "solve_tangential": "tangential",
    "HertzSolution": "hertz",
    "hertz": "hertz",
    "kalker_coefficients": "kalker",
    "fastsim": "fastsim",
    "WheelContact": "wheelset",
    "wheelset_contact": "wheelset",
}

__getattr__, __dir__ = lazy_exports(__name__, _NAMES)

# ``hertz`` and ``fastsim`` are both modules and the public functions of docs/architecture.md §3. Importing
# them here binds the package attributes to the functions; without it, the first import of the
# sub-module would bind the module and shadow the lazy lookup. Cheap: numba compiles on first call.
from rail_env.contact.fastsim import fastsim  # noqa: E402
from rail_env.contact.hertz import hertz  # noqa: E402
__all__ = sorted(_NAMES)
