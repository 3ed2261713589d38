"""The fracturing rock of [NIROM] (sec. 2.4, Algorithm 1): a combined finite-discrete
element (FEMDEM) body of linear triangles tied by breakable joints.

:mod:`~rombench.fom.fdem.laws` holds the joint and contact laws,
:mod:`~rombench.fom.fdem.body` the meshes, forces, energies and the explicit step (the
numpy reference), :mod:`~rombench.fom.fdem.kernels` the same forces compiled with numba.
The names below are the public API: ``from rombench.fom import fdem`` then
``fdem.build_solid(...)``.
"""

from rombench.errors import SolidStateError
from rombench.fom.fdem.body import (
    FDEMSolid,
    SolidMaterial,
    TriMesh,
    build_solid,
    contact,
    contact_energy,
    contact_forces,
    counter_clockwise,
    damping_forces,
    deformation_gradients,
    element_forces,
    interior_edges,
    internal_forces,
    joint_energy,
    joint_forces,
    joint_kinematics,
    rectangle_mesh,
    square_with_hole_mesh,
    stable_time_step,
    step,
    strain_energy,
    touching_triangles,
    triangle_areas,
)
from rombench.fom.fdem.laws import (
    CONTACT_DAMPING,
    MUNJIZA_ABC,
    SOFTENING,
    JointLaw,
    joint_state,
    joint_stresses,
    softening_factor,
    z_integral,
)

__all__ = [
    "CONTACT_DAMPING",
    "MUNJIZA_ABC",
    "SOFTENING",
    "FDEMSolid",
    "JointLaw",
    "SolidMaterial",
    "SolidStateError",
    "TriMesh",
    "build_solid",
    "contact",
    "contact_energy",
    "contact_forces",
    "counter_clockwise",
    "damping_forces",
    "deformation_gradients",
    "element_forces",
    "interior_edges",
    "internal_forces",
    "joint_energy",
    "joint_forces",
    "joint_kinematics",
    "joint_state",
    "joint_stresses",
    "rectangle_mesh",
    "softening_factor",
    "square_with_hole_mesh",
    "stable_time_step",
    "step",
    "strain_energy",
    "touching_triangles",
    "triangle_areas",
    "z_integral",
]
