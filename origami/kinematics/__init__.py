"""Ideal-origami theory: rigidity, isometry counts, branches, vertices, rigid folding, energy.

Pure numpy/scipy/sympy: importing this package never imports mujoco.

>>> from origami import library
>>> from origami.kinematics import dof_report
>>> r = dof_report(library.degree4_vertex())
>>> r["isometries"], r["predicted"], r["flat"]
(8, 8, True)
"""

from origami.lazy import lazy_attributes

#: Where each public name lives.  The submodules are imported on first use (PEP 562):
#: ``origami dof`` needs the counting modules only, and importing all of them (energy
#: pulls in ``scipy.optimize``) cost about 1 s of CPU per call.
_LOCATIONS = {
    "BranchResult": "origami.kinematics.branches",
    "FoldPath": "origami.kinematics.folding",
    "IsometryCount": "origami.kinematics.rigidity",
    "RankWarning": "origami.kinematics.rigidity",
    "branch_energy_minimum": "origami.kinematics.energy",
    "closure_product": "origami.kinematics.vertex",
    "closure_residual": "origami.kinematics.vertex",
    "continuum_fold_parameters": "origami.kinematics.energy",
    "degree4_branches": "origami.kinematics.vertex",
    "degree4_fold_angles": "origami.kinematics.vertex",
    "dof_report": "origami.kinematics.counting",
    "fold_angles_from_positions": "origami.kinematics.positions",
    "fold_energy": "origami.kinematics.energy",
    "fold_energy_gradient": "origami.kinematics.energy",
    "fold_energy_hessian": "origami.kinematics.energy",
    "isometry_basis": "origami.kinematics.rigidity",
    "isometry_count": "origami.kinematics.rigidity",
    "miura_cell_dimensions": "origami.kinematics.miura",
    "miura_fold_angles": "origami.kinematics.miura",
    "miura_positions": "origami.kinematics.miura",
    "nontrivial_flexes": "origami.kinematics.rigidity",
    "pattern_isometry_count": "origami.kinematics.counting",
    "pattern_second_order_branches": "origami.kinematics.branches",
    "position_energy": "origami.kinematics.energy",
    "positions_from_fold_angles": "origami.kinematics.positions",
    "rigid_fold_path": "origami.kinematics.folding",
    "rigid_motions": "origami.kinematics.rigidity",
    "rigid_state": "origami.kinematics.folding",
    "rigidity_matrix": "origami.kinematics.rigidity",
    "second_order_branches": "origami.kinematics.branches",
    "second_order_constraints": "origami.kinematics.branches",
    "select_branch": "origami.kinematics.energy",
    "vertex_configuration_space": "origami.kinematics.vertex",
}

__all__ = sorted(_LOCATIONS)


__getattr__, __dir__ = lazy_attributes(__name__, _LOCATIONS, submodules=True)
