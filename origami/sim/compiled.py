"""The compiled model: :class:`BuiltModel` and what reads or rewrites it.

:func:`origami.sim.build.build_model` returns a :class:`BuiltModel`: the ``MjModel``, the
maps between scene and MuJoCo indices, and the post-compile bending edits (coefficients not
expressible in MJCF), which :meth:`BuiltModel.apply_edits` writes.  This module also holds

* :func:`fold_drive` -- a function that moves the rest angles of fold springs (rewriting
  their force-free blocks);
* :func:`mjcf_exact` -- whether the spec's MJCF reproduces the model (no edits);
* :func:`rest_force` -- the largest spring force at the start shape (prestress certificate).

Examples
--------
>>> from origami.sim.build import build_model
>>> from origami.sim.scene import load_scene, _SQUARE_FOLD
>>> b = build_model(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}}))
>>> isinstance(b, BuiltModel), b.triangles.shape
(True, (2, 3))
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from origami.errors import SceneError
from origami.sim.bending import force_free_blocks, rest_stencils
from origami.sim.scene import Scene
from origami.sim.sheet import SheetMesh
from origami.sim.timestep import DerivedOptions

__all__ = ["BuiltModel", "fold_drive", "mjcf_exact", "rest_force"]


@dataclasses.dataclass(eq=False)
class BuiltModel:
    """A compiled model and the maps between scene and MuJoCo indices.

    Attributes
    ----------
    model : mujoco.MjModel
    spec : mujoco.MjSpec
    scene : Scene
    mesh : SheetMesh
    start : (V, 3) float
        Start positions (the compile positions: joint displacements are measured from them).
    masses : (V,) float
    vertex_body : (V,) int
        Body id of each vertex (-1 for pinned vertices, which sit on the world body).
    vertex_qpos : list of list of (qpos address, (3,) axis)
    joint_names, actuator_names : tuple of str
    flex_ids : (nflex,) int
        Sheet flexes (faces for ``per_face``; the single flex otherwise); hinge flexes of
        spring folds in ``hinge_flex_ids``.
    fold_edges : (N,) int
        Triangulated edges that are folds (index into ``mesh.pattern``).
    fold_k : (N,) float
        Torsional stiffness (N m/rad) of each fold edge (0 for free).
    fold_rest : (N,) float
        Rest angle (rad) of each fold edge.
    rest_lengths : (E,) float
        Edge lengths of the start shape.
    object_body, object_geom : dict of str -> int
    ground_geom : int
        -1 without ground.
    options : DerivedOptions
        :func:`~origami.sim.timestep.derive_options` of the scene.
    edit_adr : (n,) int
        Flex edge addresses whose bending coefficients are written after compiling.
    edit_blocks : (n, 17) float
        The coefficients (not expressible in MJCF).
    edit_edge : (n,) int
        Mesh edge of each edited block.
    edit_stencil : (n, 4, 3) float
        Start positions of each edited stencil (MuJoCo's vertex order).
    edit_side : (n,) bool
        Orientation of each stencil (:func:`origami.sim.bending.rest_stencils`).
    edit_k : (n,) float
        Hinge stiffness of each edited block.
    layout : str
    """

    model: mujoco.MjModel
    spec: mujoco.MjSpec
    scene: Scene
    mesh: SheetMesh
    start: np.ndarray
    masses: np.ndarray
    vertex_body: np.ndarray
    vertex_qpos: list
    joint_names: tuple
    actuator_names: tuple
    flex_ids: np.ndarray
    hinge_flex_ids: np.ndarray
    fold_edges: np.ndarray
    fold_k: np.ndarray
    fold_rest: np.ndarray
    rest_lengths: np.ndarray
    object_body: dict
    object_geom: dict
    ground_geom: int
    options: DerivedOptions
    edit_adr: np.ndarray
    edit_blocks: np.ndarray
    edit_edge: np.ndarray
    edit_stencil: np.ndarray
    edit_side: np.ndarray
    edit_k: np.ndarray
    layout: str

    @property
    def triangles(self) -> np.ndarray:
        """(T, 3) triangles of the sheet."""
        return self.mesh.triangles

    @property
    def edits(self) -> list:
        """``[(flex edge address, (17,) block), ...]`` written after compiling."""
        return list(zip(self.edit_adr.tolist(), self.edit_blocks, strict=True))

    def apply_edits(self, model: mujoco.MjModel | None = None) -> None:
        """Write the post-compile bending coefficients into ``model`` (default own model)."""
        m = self.model if model is None else model
        if not len(self.edit_adr):
            return
        bend = m.flex_bending.reshape(-1, 17)
        bend[self.edit_adr] = self.edit_blocks
        mujoco.mj_setConst(m, mujoco.MjData(m))


def fold_drive(built: BuiltModel, pattern_edges):
    """A function ``set_rest(model, rest)`` that moves the rest angles of fold springs.

    Parameters
    ----------
    built : BuiltModel
    pattern_edges : sequence of int
        Pattern edges whose springs are driven (every mesh piece of each).

    Returns
    -------
    callable
        ``set_rest(model, rest)`` writes, for each driven edge, the force-free block
        (:func:`origami.sim.bending.force_free_blocks`) of its spring at rest angle
        ``rest[i]`` (radians) into ``model.flex_bending`` (a drive that moves the rest
        angle leaves no in-plane force at the moving rest, unlike a cos/sin blend of two
        blocks, which is force-free only at its two ends).

    Examples
    --------
    >>> from origami.sim.build import build_model
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> b = build_model(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...     "folds": {"default": {"model": "spring", "stiffness": 1.0}}}))
    >>> set_rest = fold_drive(b, [4])
    >>> set_rest(b.model, [0.5]); rest_force(b) > 0
    True
    """
    src = built.mesh.source_edge[built.edit_edge]
    groups = []
    for e in pattern_edges:
        sel = np.flatnonzero(src == int(e))
        if not len(sel):
            raise SceneError(f"edge {int(e)} has no fold spring to drive (a spring fold "
                             "between two triangles is needed)", key="folds")
        groups.append(sel)

    def set_rest(model: mujoco.MjModel, rest) -> None:
        sel = np.concatenate(groups)
        r = np.concatenate([np.full(len(g), float(a)) for g, a in zip(groups, rest,
                                                                      strict=True)])
        x = rest_stencils(built.edit_stencil[sel], built.edit_side[sel], r)
        bend = model.flex_bending.reshape(-1, 17)
        bend[built.edit_adr[sel]] = force_free_blocks(x, built.edit_k[sel])

    return set_rest


def mjcf_exact(built: BuiltModel) -> bool:
    """True when ``built.spec.to_xml()`` reproduces the model exactly (no post-compile edits).

    >>> from origami.sim.build import build_model
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> doc = {"version": 1, "pattern": {"fold": _SQUARE_FOLD}}
    >>> mjcf_exact(build_model(load_scene(doc)))
    False
    >>> doc["sim"] = {"layout": "per_face"}
    >>> mjcf_exact(build_model(load_scene(doc)))
    True
    """
    return not len(built.edit_adr)


def rest_force(built: BuiltModel) -> float:
    """Largest passive (spring) force, N, at the start shape at rest: the prestress certificate.

    Zero up to round-off when every bending block is force-free at the start (all rest
    angles at their start values); gravity, contacts and actuators do not enter.

    >>> from origami.sim.build import build_model
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> b = build_model(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...     "folds": {"default": {"model": "spring", "stiffness": 1.0}}}))
    >>> rest_force(b) < 1e-12
    True
    """
    m = built.model
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return float(np.abs(d.qfrc_spring).max(initial=0.0))
