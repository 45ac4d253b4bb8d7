"""Scene -> MuJoCo model: a lean MjSpec built as a pure function of the scene.

Model layout
------------
Every vertex that can move is a body carrying its lumped mass (density x thickness x one
third of the area of the triangles around it) and the slide joints the scene gives it (three
for a free vertex, none for a pinned one: a pinned vertex is a flex vertex on the world body,
so it has no body, joint or degree of freedom at all).  Its rotational inertia is
:func:`vertex_inertias` (a sphere of half its shortest edge, floored at 1e3 mjMINVAL; no
dynamic effect, since slide joints see only the mass).  The triangulated sheet is a ``dim=2``
flex whose edges are held near-inextensible by an ``<equality><flex>`` constraint and whose
faces are kept nearly flat by the flex's bending elasticity (``elastic2d="bend"``).

Two layouts (``sim.layout``):

``single`` (default)
    One flex over the whole sheet.  After compiling, the 17 bending coefficients of every
    interior edge (``m.flex_bending``) are replaced by blocks that are force-free at their
    rest configuration (:func:`origami.sim.bending.force_free_blocks`): a fold edge gets zero
    (a free hinge) or a torsional spring of stiffness ``k`` and rest angle ``theta0``; a panel
    edge gets the face's bending stiffness ``k_e = D_face |e|^2 / (A1 + A2)`` (MuJoCo's own)
    resting at its start dihedral.  These edits are not expressible in MJCF (see
    :func:`mjcf_exact`; ``origami mjcf`` also writes the exact compiled ``.mjb``).
``per_face``
    The seed paper's layout: one flex per face of the crease pattern, the faces sharing the
    vertex bodies along the folds, so a fold is a free hinge by construction.  A spring fold
    is an extra two-triangle flex over the fold (no contact, no mass, no edge constraint)
    whose Young's modulus gives it the bending stiffness ``k``; its coefficients are then
    replaced by the force-free block of its rest angle, as above.

Derived solver parameters
-------------------------
:func:`origami.sim.timestep.derive_options` (a frozen record: timestep, edge and contact
solref, servo damping, what set the step).

Module layout
-------------
:mod:`origami.sim.sheet` (mesh, masses, start shape), :mod:`origami.sim.bending` (the
force-free bending blocks), :mod:`origami.sim.timestep` (derived options),
:mod:`origami.sim.elements` (the MjSpec element writers: vertex block, flexes, ground,
objects, actuators, contact bits, :func:`~origami.sim.elements.mujoco_stretch_parameters`),
:mod:`origami.sim.compiled` (:class:`BuiltModel`, :func:`fold_drive`, :func:`mjcf_exact`,
:func:`rest_force`); this module only assembles the MjSpec (:func:`build_spec` returns it
with a typed :class:`BuildPlan`), compiles it and computes the post-compile bending edits
(:func:`build_model`).  Every name above stays importable from here.

Lean model
----------
No joints on pinned vertices, no actuators, geoms, lights or cameras the scene does not ask
for; contact is disabled (``mjDSBL_CONTACT``) and the flex gets ``contype = conaffinity = 0``
when nothing can touch (no ground, no objects, no self-collision); gravity is disabled when it
is zero; the energy flag is set only when energies are recorded.  Contact bits: sheet
``(contype 2, conaffinity 1)`` (so faces of the ``per_face`` layout never collide with one
another), ground ``(1, 2)``, objects ``(1, 3)``.

Examples
--------
>>> from origami.sim.scene import load_scene, _SQUARE_FOLD
>>> scene = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
...                     "joints": [{"vertices": [0, 2], "type": "pinned"}]})
>>> built = build_model(scene)
>>> built.model.njnt, built.model.nu, built.model.ngeom, built.model.nflex
(6, 0, 0, 1)
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from origami.errors import SceneError
from origami.pattern.geometry import fold_angles
from origami.sim import plate_bending
from origami.sim.bending import (
    fold_bending_block,
    fold_rest_angles,
    fold_stiffness,
    force_free_blocks,
    rest_stencils,
    sheet_stencils,
)
from origami.sim.compiled import BuiltModel, fold_drive, mjcf_exact, rest_force
from origami.sim.elements import (
    SHEET_BITS,
    add_actuators,
    add_flex,
    add_ground,
    add_hinge_flexes,
    add_objects,
    check_vertex_ids,
    has_contact,
    mujoco_stretch_parameters,
    vertex_block,
)
from origami.sim.measure import check_start_shape
from origami.sim.scene import Scene
from origami.sim.sheet import (
    FOLD_LETTERS,
    MIN_VERTEX_INERTIA,
    MIN_VERTEX_MASS,
    SheetMesh,
    extend_start,
    scene_mesh,
    start_positions,
    triangulate_sheet,
    vertex_body_order,
    vertex_inertias,
    vertex_kinds,
    vertex_masses,
)
from origami.sim.timestep import EDGE_TIMECONST, DerivedOptions, derive_options

__all__ = [
    "EDGE_TIMECONST",
    "FOLD_LETTERS",
    "MIN_VERTEX_INERTIA",
    "MIN_VERTEX_MASS",
    "BuildPlan",
    "BuiltModel",
    "SheetMesh",
    "build_model",
    "build_spec",
    "derive_options",
    "fold_bending_block",
    "fold_drive",
    "mjcf_exact",
    "mujoco_stretch_parameters",
    "rest_force",
    "start_positions",
    "triangulate_sheet",
    "vertex_inertias",
    "vertex_masses",
]


@dataclasses.dataclass(frozen=True, eq=False)
class BuildPlan:
    """What :func:`build_spec` decided, besides the spec itself (typed, ids as elements).

    Attributes
    ----------
    mesh : SheetMesh
    start : (V, 3) float
        Start (compile) positions.
    masses : (V,) float
    options : DerivedOptions
    layout : {"single", "per_face"}
    joint_names : tuple of str
    vertex_body_ids : (V,) int
        Body id of each vertex in the compiled model, -1 for a pinned vertex (on the world
        body).  The vertex bodies are the first bodies and their joints the first joints
        (:func:`~origami.sim.elements.vertex_block`), so ids are known before compiling:
        in vertex order, or for a ``single`` sheet of at least
        :data:`~origami.sim.sheet.BODY_ORDER_MIN_VERTICES` moving vertices in the
        fill-reducing order of :func:`~origami.sim.sheet.vertex_body_order` (use these
        maps, never ``v + 1``).
    vertex_joint_ids : tuple of tuple of (joint id, (3,) axis)
    flexes, hinges : tuple of spec flexes
        Sheet flexes (one, or one per face) and the per-face layout's hinge flexes.
    hinge_edges : (H,) int
        Mesh edge of each hinge flex.
    fold_k, fold_rest, start_angles : (N,) float
        Stiffness (N m/rad), rest angle and start angle (rad) of each fold edge.
    object_bodies, object_geoms : dict of str -> spec element
    ground : spec geom or None
    """

    mesh: SheetMesh
    start: np.ndarray
    masses: np.ndarray
    options: DerivedOptions
    layout: str
    joint_names: tuple
    vertex_body_ids: np.ndarray
    vertex_joint_ids: tuple
    flexes: tuple
    hinges: tuple
    hinge_edges: np.ndarray
    fold_k: np.ndarray
    fold_rest: np.ndarray
    start_angles: np.ndarray
    object_bodies: dict
    object_geoms: dict
    ground: object


def build_spec(scene: Scene, *, layout: str | None = None):
    """Build the MjSpec of a scene (pure: the same scene gives the same spec).

    Parameters
    ----------
    scene : Scene
    layout : {"single", "per_face"}, optional
        Overrides ``scene.sim.layout``.

    Returns
    -------
    spec : mujoco.MjSpec
    plan : BuildPlan
        What :func:`build_model` needs besides the spec (mesh, start, masses, options, the
        spec elements of vertices, joints and flexes, fold parameters).
    """
    layout = scene.sim.layout if layout is None else layout
    if layout == "per_face" and scene.contact.self_collision != "none":
        raise SceneError("self-collision needs layout 'single' (faces of the per_face layout "
                         "share vertices along folds and would touch permanently)",
                         key="contact.self_collision")
    mesh = scene_mesh(scene)
    mat = scene.material
    masses = vertex_masses(mesh, mat.density, mat.thickness)
    kinds = vertex_kinds(scene, mesh.pattern.num_vertices)
    moving = np.array([kind != "pinned" for kind, _ in kinds], dtype=bool)
    light = np.flatnonzero(moving & ~(masses > MIN_VERTEX_MASS))
    if len(light):
        v = int(light[0])
        raise SceneError(f"vertex {v} has mass {masses[v]:.3g} kg, below {MIN_VERTEX_MASS:g} kg "
                         "(MuJoCo needs moving bodies heavier than mjMINVAL = "
                         f"{mujoco.mjMINVAL:g}); raise material.density or "
                         "material.thickness, or coarsen pattern.mesh", key="material")
    fold_k = fold_stiffness(scene, mesh)  # once per build
    opts = derive_options(scene, mesh, masses, fold_k)
    x0 = extend_start(scene, mesh, start_positions(scene))
    ev = mesh.pattern.edges_vertices
    check_start_shape(x0, ev, mesh.triangles)  # no zero rest lengths, no collapsed faces
    start_angles = fold_angles(x0, mesh.triangles, ev[mesh.fold_edges],
                               mesh.pairs[mesh.fold_edges])
    fold_rest = fold_rest_angles(scene, mesh, start_angles)
    dt = opts.timestep
    scale = max(mesh.pattern.scale, 1e-9)
    order = vertex_body_order(mesh, moving) if layout == "single" else None
    spec, joint_names, vertex_body_ids, vertex_joint_ids = vertex_block(
        kinds, x0, masses, vertex_inertias(mesh, masses), order)
    spec.modelname = scene.name
    o = spec.option
    o.timestep = dt
    o.integrator = {"discrete": mujoco.mjtIntegrator.mjINT_DISCRETE,
                    "euler": mujoco.mjtIntegrator.mjINT_EULER,
                    "rk4": mujoco.mjtIntegrator.mjINT_RK4}[scene.sim.integrator]
    # "auto" starts on CG (origami.sim.solver_choice), so an exported model does too
    o.solver = mujoco.mjtSolver.mjSOL_NEWTON if scene.sim.solver == "Newton" else (
        mujoco.mjtSolver.mjSOL_CG)
    o.iterations = scene.sim.iterations
    o.gravity = list(scene.gravity)
    contact = has_contact(scene)
    dis = 0
    if not contact:
        dis |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    if not any(scene.gravity):
        dis |= mujoco.mjtDisableBit.mjDSBL_GRAVITY
    if opts.edge_solref[0] < 2 * dt:
        dis |= mujoco.mjtDisableBit.mjDSBL_REFSAFE  # edge solref dt/2 (see derive_options)
    o.disableflags = int(dis)
    if "energy" in scene.sim.record:
        o.enableflags = int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    csolref = list(opts.contact_solref)
    spec.visual.headlight.ambient = [0.45, 0.45, 0.45]
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]

    ground = add_ground(spec, scene, scale, csolref)

    # vertex bodies and joints: vertex_block, above (the first bodies and joints)
    radius = scene.contact.radius or max(mat.thickness / 2, 1e-3 * scale)
    names_by_vertex = ["world" if kind == "pinned" else f"v{v}"
                       for v, (kind, _) in enumerate(kinds)]

    sheet_bits = SHEET_BITS if (scene.contact.sheet and contact) else (0, 0)
    if scene.contact.self_collision != "none":
        sheet_bits = (2, 3)
    selfc = {"none": mujoco.mjtFlexSelf.mjFLEXSELF_NONE,
             "auto": mujoco.mjtFlexSelf.mjFLEXSELF_AUTO,
             "narrow": mujoco.mjtFlexSelf.mjFLEXSELF_NARROW,
             "bvh": mujoco.mjtFlexSelf.mjFLEXSELF_BVH,
             "sap": mujoco.mjtFlexSelf.mjFLEXSELF_SAP}[scene.contact.self_collision]
    young_face = mat.young * mat.face_rigidity
    elastic = mat.in_plane == "elastic"
    if elastic and layout != "single":
        raise SceneError("an elastic sheet needs layout 'single' (its face bending is set "
                         "per edge after compiling)", key="material.in_plane")
    flexes = []
    groups = ([np.arange(len(mesh.triangles))] if layout == "single" else
              [np.flatnonzero(mesh.triangle_face == f)
               for f in range(int(mesh.triangle_face.max()) + 1)])
    for gi, tids in enumerate(groups):
        if len(tids) == 0:
            continue
        name = "sheet" if layout == "single" else f"face{gi}"
        if elastic:
            # stretch elasticity instead of edge constraints (MuJoCo rejects both together);
            # the bending blocks are replaced after compiling, so young/poisson here are the
            # membrane's (mujoco_stretch_parameters)
            e_mj, nu_mj = mujoco_stretch_parameters(mat.young, mat.poisson)
            flexes.append(add_flex(spec, name, mesh.triangles[tids], names_by_vertex, x0,
                                   radius, e_mj, mat, sheet_bits, selfc,
                                   scene.contact.self_collision != "none", csolref, None,
                                   poisson=nu_mj, elastic2d=3))
            continue
        flexes.append(add_flex(spec, name, mesh.triangles[tids], names_by_vertex, x0, radius,
                               young_face, mat, sheet_bits, selfc,
                               scene.contact.self_collision != "none", csolref,
                               opts.edge_solref, edge_solimp=opts.edge_solimp))
    hinges, hinge_edges = (add_hinge_flexes(spec, mesh, fold_k, names_by_vertex, x0, radius,
                                            mat, csolref)
                           if layout == "per_face" else ([], []))
    object_bodies, object_geoms = add_objects(spec, scene, csolref)
    add_actuators(spec, scene, opts.kv)

    plan = BuildPlan(mesh=mesh, start=x0, masses=masses, options=opts, layout=layout,
                     joint_names=tuple(joint_names), vertex_body_ids=vertex_body_ids,
                     vertex_joint_ids=vertex_joint_ids, flexes=tuple(flexes),
                     hinges=tuple(hinges), hinge_edges=np.array(hinge_edges, dtype=np.int64),
                     fold_k=fold_k, fold_rest=fold_rest, start_angles=start_angles,
                     object_bodies=object_bodies, object_geoms=object_geoms, ground=ground)
    return spec, plan


def build_model(scene: Scene, *, layout: str | None = None) -> BuiltModel:
    """Compile a scene into a :class:`BuiltModel` (MjModel + index maps + bending edits).

    Parameters
    ----------
    scene : Scene
    layout : {"single", "per_face"}, optional
        Overrides ``scene.sim.layout``.

    Returns
    -------
    BuiltModel

    Raises
    ------
    SceneError
        When MuJoCo rejects the model (the message is MuJoCo's).
    """
    spec, plan = build_spec(scene, layout=layout)
    try:
        m = spec.compile()
    except ValueError as exc:
        # MuJoCo's message has a second line ("Element name ..., id ..."): one line here
        text = "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())
        raise SceneError(f"MuJoCo rejected the model: {text}") from None
    mesh = plan.mesh
    vertex_body = plan.vertex_body_ids
    check_vertex_ids(m, vertex_body, plan.vertex_joint_ids)
    vertex_qpos = [[(int(m.jnt_qposadr[j]), ax) for j, ax in joints]
                   for joints in plan.vertex_joint_ids]
    flex_ids = np.array([f.id for f in plan.flexes], dtype=np.int64)
    hinge_ids = np.array([f.id for f in plan.hinges], dtype=np.int64)
    d_face = scene.material.bending_rigidity * scene.material.face_rigidity
    if scene.material.in_plane == "elastic":  # plate bending of the flex (plate_bending)
        d_face *= plate_bending.elastic_sheet_rigidity_factor(scene.material.poisson)
    # an elastic sheet's flex carries the membrane's E: its panel blocks are replaced too
    ed = _bending_edits(m, plan, flex_ids, hinge_ids, d_face,
                        panels=scene.material.in_plane == "elastic")
    x0 = plan.start
    ev = mesh.pattern.edges_vertices
    built = BuiltModel(
        model=m, spec=spec, scene=scene, mesh=mesh, start=x0, masses=plan.masses,
        vertex_body=vertex_body, vertex_qpos=vertex_qpos, joint_names=plan.joint_names,
        actuator_names=tuple(a.name for a in scene.actuators), flex_ids=flex_ids,
        hinge_flex_ids=hinge_ids, fold_edges=mesh.fold_edges, fold_k=plan.fold_k,
        fold_rest=plan.fold_rest,
        rest_lengths=np.linalg.norm(x0[ev[:, 1]] - x0[ev[:, 0]], axis=1),
        object_body={k: b.id for k, b in plan.object_bodies.items()},
        object_geom={k: g.id for k, g in plan.object_geoms.items()},
        ground_geom=-1 if plan.ground is None else plan.ground.id,
        options=plan.options, edit_adr=ed.adr, edit_blocks=ed.blocks, edit_edge=ed.edge,
        edit_stencil=ed.stencil, edit_side=ed.side, edit_k=ed.k, layout=plan.layout,
    )
    built.apply_edits()
    return built


def _bending_edits(m: mujoco.MjModel, plan: BuildPlan, flex_ids, hinge_ids, d_face: float,
                   panels: bool = False):
    """Force-free bending blocks (flex edge addresses, (n, 17)) to write after compiling.

    Single layout: every fold edge of the sheet flex (its stiffness and rest angle).  Panel
    edges keep MuJoCo's own blocks, compiled at the start shape, where the faces are planar
    and those blocks are force-free already (MuJoCo's flat cotangent block; replacing them
    by the SVD construction lost accuracy on sliver faces: the extreme case ``sliver_5``
    went from 1.34 to 3.61 degrees); ``panels=True`` replaces them too (the face's
    stiffness ``D_face |e|^2 / (A1 + A2)`` at its start dihedral).  Per-face layout: the
    hinge flexes of spring folds.
    """
    mesh, x0 = plan.mesh, plan.start
    fold_pos = np.full(len(mesh.pattern.edges_vertices), -1, dtype=np.int64)
    fold_pos[mesh.fold_edges] = np.arange(len(mesh.fold_edges))
    if plan.layout == "single":
        targets = [(int(flex_ids[0]), mesh.triangles)]
    else:
        targets = [(int(f), mesh.triangles[mesh.pairs[e]])
                   for f, e in zip(hinge_ids, plan.hinge_edges, strict=True)]
    t = mesh.triangles
    area = 0.5 * np.linalg.norm(np.cross(x0[t[:, 1]] - x0[t[:, 0]], x0[t[:, 2]] - x0[t[:, 0]]),
                                axis=1)
    all_adr, all_st, all_k, all_rest, all_side, all_edge = [], [], [], [], [], []
    for f, tris in targets:
        adr, num = int(m.flex_edgeadr[f]), int(m.flex_edgenum[f])
        local = np.unique(tris.ravel())  # a flex's local vertices: its sorted list (add_flex)
        inner, st, edge, side = sheet_stencils(mesh, m.flex_edge[adr: adr + num],
                                               m.flex_edgeflap[adr: adr + num], local)
        fp = fold_pos[edge]
        is_fold = fp >= 0
        if not panels:
            keep = is_fold
            inner, st, edge, side, fp = (inner[keep], st[keep], edge[keep], side[keep],
                                         fp[keep])
            is_fold = fp >= 0
        length2 = np.sum((x0[st[:, 1]] - x0[st[:, 0]]) ** 2, axis=1)
        pr = mesh.pairs[edge]
        k = np.where(is_fold, np.append(plan.fold_k, 0.0)[fp],
                     d_face * length2 / (area[pr[:, 0]] + area[pr[:, 1]]))
        start = fold_angles(x0, t, mesh.pattern.edges_vertices[edge], pr)
        rest = np.where(is_fold, np.append(plan.fold_rest, 0.0)[fp], start)
        all_adr.append(adr + inner)
        all_st.append(st)
        all_k.append(k)
        all_rest.append(rest)
        all_side.append(side)
        all_edge.append(edge)
    if not all_adr:
        return _Edits(np.zeros(0, dtype=np.int64), np.zeros((0, 17)),
                      np.zeros(0, dtype=np.int64), np.zeros((0, 4, 3)), np.zeros(0, bool),
                      np.zeros(0))
    st = x0[np.concatenate(all_st)]
    side, k = np.concatenate(all_side), np.concatenate(all_k)
    rest_x = rest_stencils(st, side, np.concatenate(all_rest))
    return _Edits(np.concatenate(all_adr), force_free_blocks(rest_x, k),
                  np.concatenate(all_edge), st, side, k)


@dataclasses.dataclass(frozen=True)
class _Edits:
    adr: np.ndarray
    blocks: np.ndarray
    edge: np.ndarray
    stencil: np.ndarray
    side: np.ndarray
    k: np.ndarray
