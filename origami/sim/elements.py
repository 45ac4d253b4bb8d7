"""MjSpec element writers: the pieces :func:`origami.sim.build.build_spec` assembles.

Each function adds one kind of element to a spec, exactly as the scene asks (the order of the
calls in ``build_spec`` fixes the element ids):

* :func:`vertex_block` -- a new spec holding one body per moving vertex and its slide joints,
  written as one MJCF block (the Python-bound part of building a large sheet);
  :func:`check_vertex_ids` checks the compiled ids against it;
* :func:`add_flex` -- one ``dim=2`` flex (sheet, face or hinge) and its edge equality;
* :func:`add_hinge_flexes` -- the ``per_face`` layout's two-triangle flexes of spring folds,
  whose Young's modulus gives the fold stiffness ``k``;
* :func:`add_ground`, :func:`add_objects`, :func:`add_actuators`;
* :func:`has_contact` -- whether anything can touch (else contact is disabled);
* :func:`mujoco_stretch_parameters` -- the material mapping of an elastic membrane.

Contact bits (``(contype, conaffinity)``): sheet :data:`SHEET_BITS`, ground
:data:`GROUND_BITS`, objects :data:`OBJECT_BITS`.

Examples
--------
>>> from origami.sim.scene import load_scene, _SQUARE_FOLD
>>> has_contact(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}}))
False
>>> has_contact(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
...                         "ground": {"height": -0.1}}))
True
"""

from __future__ import annotations

import mujoco
import numpy as np

from origami.sim.scene import Scene
from origami.sim.sheet import euler_matrix
from origami.tolerances import DEFAULT_FRICTION

__all__ = [
    "GROUND_BITS",
    "OBJECT_BITS",
    "SHEET_BITS",
    "add_actuators",
    "add_flex",
    "add_ground",
    "add_hinge_flexes",
    "add_objects",
    "check_vertex_ids",
    "has_contact",
    "mujoco_stretch_parameters",
    "vertex_block",
]

#: ``(contype, conaffinity)`` of the sheet: faces of the ``per_face`` layout never collide
#: with one another.
SHEET_BITS = (2, 1)
#: ``(contype, conaffinity)`` of the ground plane.
GROUND_BITS = (1, 2)
#: ``(contype, conaffinity)`` of rigid objects.
OBJECT_BITS = (1, 3)


def vertex_block(kinds, x0: np.ndarray, masses: np.ndarray, inertias: np.ndarray,
                 order=None):
    """A new MjSpec holding one body per moving vertex and its slide joints.

    The bodies and joints are written as one MJCF block and parsed by MuJoCo: the same
    elements as ``add_body``/``add_joint`` calls (a test compares the compiled models byte
    for byte), but one call instead of four per vertex, which was the Python-bound part of
    building a large sheet.  Numbers are written with ``repr`` (exact round trip).

    Parameters
    ----------
    kinds : list of (kind, axes)
        :func:`~origami.sim.sheet.vertex_kinds`.
    x0 : (V, 3) float
    masses, inertias : (V,) float
    order : (V,) int, optional
        The order in which the vertices get their bodies (default vertex order;
        :func:`~origami.sim.sheet.vertex_body_order`).

    Returns
    -------
    spec : mujoco.MjSpec
    joint_names : list of str
        In body order.
    vertex_body_ids : (V,) int
        Body id of each vertex, -1 for pinned vertices (they sit on the world body).
    vertex_joint_ids : tuple of tuple of (int, (3,) float)
        Per vertex (in vertex order).
    """
    parts = ["<mujoco><worldbody>"]
    joint_names: list[str] = []
    body_ids = np.full(len(kinds), -1, dtype=np.int64)
    joint_ids: list = [()] * len(kinds)
    xs, ms, js = np.asarray(x0, dtype=float).tolist(), np.asarray(masses, dtype=float).tolist(), (
        np.asarray(inertias, dtype=float).tolist())  # Python floats: repr is exact
    nb = nj = 0
    for v in (range(len(kinds)) if order is None else np.asarray(order).tolist()):
        kind, axes = kinds[v]
        if kind == "pinned":
            continue
        nb += 1
        body_ids[v] = nb
        p = xs[v]
        i = js[v]
        parts.append(f'<body name="v{v}" pos="{p[0]!r} {p[1]!r} {p[2]!r}"><inertial pos="0 0 0" '
                     f'mass="{ms[v]!r}" diaginertia="{i!r} {i!r} {i!r}"/>')
        joints = []
        for a, ax in axes:
            ax = np.array(ax, dtype=float)
            c = ax.tolist()
            parts.append(f'<joint name="v{v}_{a}" type="slide" '
                         f'axis="{c[0]!r} {c[1]!r} {c[2]!r}"/>')
            joint_names.append(f"v{v}_{a}")
            joints.append((nj, ax))
            nj += 1
        parts.append("</body>")
        joint_ids[v] = tuple(joints)
    parts.append("</worldbody></mujoco>")
    spec = mujoco.MjSpec.from_string("".join(parts))
    return spec, joint_names, body_ids, tuple(joint_ids)


def check_vertex_ids(m: mujoco.MjModel, body_ids: np.ndarray, joint_ids) -> None:
    """The compiled model names the first and last vertex body and joint as planned."""
    moving = np.flatnonzero(body_ids >= 0)
    moving = moving[np.argsort(body_ids[moving])]  # in body order
    for v in moving[[0, -1]] if len(moving) else ():
        if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"v{v}") != body_ids[v]:
            raise AssertionError(f"vertex {v}: body id differs from the build plan")
        for j, _ in joint_ids[v]:
            if not mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j).startswith(f"v{v}_"):
                raise AssertionError(f"vertex {v}: joint {j} differs from the build plan")


def mujoco_stretch_parameters(young: float, poisson: float) -> tuple[float, float]:
    """MuJoCo flex ``(young, poisson)`` that give a membrane of plane-stress ``(E, nu)``.

    The identity: MuJoCo 4.1.0's flex stretch (``elastic2d`` stretch/both) was measured to
    be plane stress (a uniaxially stretched strip gives ``E`` and ``nu`` to 1.5e-4 and 6.5e-5,
    :func:`origami.validate.continuum.strip_stretch`), so nothing needs converting.
    """
    return float(young), float(poisson)


def _fr(f) -> list:
    f = list(f) + list(DEFAULT_FRICTION[1:])[len(f) - 1:]
    return f[:3]


def _quat(euler_deg) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, euler_matrix(euler_deg).ravel())
    return q


def add_flex(spec, name, tris, names_by_vertex, x0, radius, young, mat, bits, selfc, selfon,
              csolref, edge_solref, *, poisson=None, elastic2d=1, edge_solimp=None):
    verts = sorted(set(tris.ravel().tolist()))
    local = {v: i for i, v in enumerate(verts)}
    vertbody = [names_by_vertex[v] for v in verts]
    vert = []
    for v, body in zip(verts, vertbody, strict=True):
        vert.extend(x0[v].tolist() if body == "world" else [0.0, 0.0, 0.0])
    elem = [local[v] for v in tris.ravel().tolist()]
    fl = spec.add_flex(name=name, dim=2, radius=radius, vertbody=vertbody, vert=vert, elem=elem,
                       young=young, poisson=mat.poisson if poisson is None else poisson,
                       thickness=mat.thickness, damping=mat.damping, elastic2d=elastic2d)
    fl.contype, fl.conaffinity = bits
    fl.rgba = [0.93, 0.88, 0.74, 1.0]
    fl.selfcollide = selfc
    fl.solref = list(csolref)
    if not selfon:
        fl.selfcollide = mujoco.mjtFlexSelf.mjFLEXSELF_NONE
    if edge_solref is not None and any(b != "world" for b in vertbody):
        eq = spec.add_equality(type=mujoco.mjtEq.mjEQ_FLEX, name=f"{name}_edges", name1=name,
                               solref=list(edge_solref))
        if edge_solimp is not None:
            eq.solimp = list(edge_solimp)
    return fl


def has_contact(scene: Scene) -> bool:
    sheet_touch = scene.contact.sheet and (scene.ground is not None or bool(scene.objects))
    objects_touch = bool(scene.objects) and (scene.ground is not None or len(scene.objects) > 1
                                             or scene.contact.sheet)
    return bool(sheet_touch or objects_touch or scene.contact.self_collision != "none")


def add_ground(spec: mujoco.MjSpec, scene: Scene, scale: float, csolref):
    """The ground plane of ``scene`` (a geom of the world body), or None without ground.

    ``scale`` (m) sizes the drawn plane; ``csolref`` is the contact solref.
    """
    if scene.ground is None:
        return None
    g = spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE,
                                size=[5 * scale, 5 * scale, 0.1 * scale],
                                pos=[0, 0, scene.ground.height],
                                friction=_fr(scene.ground.friction), solref=csolref,
                                rgba=[0.75, 0.78, 0.8, 1])
    g.contype, g.conaffinity = GROUND_BITS
    return g


def add_hinge_flexes(spec: mujoco.MjSpec, mesh, fold_k: np.ndarray, names_by_vertex, x0,
                     radius: float, mat, csolref):
    """The ``per_face`` layout's hinge flexes: one two-triangle flex per spring fold.

    The flex's Young's modulus gives the plate bending rigidity ``D = k A / |e|^2`` (``A``
    the area of the two triangles, ``|e|`` the fold length), so its bending stiffness is the
    fold's ``k``; no contact, no edge constraint.  Free folds (``k <= 0``) get none.

    Returns
    -------
    hinges : list of spec flexes
    hinge_edges : list of int
        Mesh edge of each hinge flex.
    """
    hinges, hinge_edges = [], []
    for i, e in enumerate(mesh.fold_edges):
        if fold_k[i] <= 0:
            continue
        tri = mesh.triangles[mesh.pairs[e]]
        a, b = mesh.pattern.edges_vertices[e]
        length = float(np.linalg.norm(mesh.pattern.vertices_coords[b]
                                      - mesh.pattern.vertices_coords[a]))
        area = 0.5 * sum(float(np.linalg.norm(np.cross(
            mesh.pattern.vertices_coords[t[1]] - mesh.pattern.vertices_coords[t[0]],
            mesh.pattern.vertices_coords[t[2]] - mesh.pattern.vertices_coords[t[0]])))
            for t in tri)
        d_needed = fold_k[i] * area / length**2
        young = d_needed * 12 * (1 - mat.poisson**2) / mat.thickness**3
        hinges.append(add_flex(spec, f"fold{int(e)}", tri, names_by_vertex, x0, radius,
                               young, mat, (0, 0), mujoco.mjtFlexSelf.mjFLEXSELF_NONE,
                               False, csolref, None))
        hinge_edges.append(int(e))
    return hinges, hinge_edges


def add_objects(spec: mujoco.MjSpec, scene: Scene, csolref) -> tuple[dict, dict]:
    """The rigid objects of ``scene``: a body (free joint unless fixed) and a geom each.

    Returns
    -------
    object_bodies, object_geoms : dict of str -> spec element
    """
    object_bodies, object_geoms = {}, {}
    for ob in scene.objects:
        body = spec.worldbody.add_body(name=ob.name, pos=list(ob.pos),
                                       quat=_quat(ob.euler).tolist())
        if not ob.fixed:
            body.add_freejoint(name=f"{ob.name}_free")
        kw = dict(name=ob.name, mass=ob.mass, friction=_fr(ob.friction), rgba=list(ob.rgba),
                  solref=csolref)
        if ob.shape == "mesh":
            mesh_el = spec.add_mesh(name=f"{ob.name}_mesh")
            mesh_el.uservert = np.asarray(ob.mesh_vertices, float).ravel().tolist()
            mesh_el.userface = np.asarray(ob.mesh_faces, int).ravel().tolist()
            geom = body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"{ob.name}_mesh",
                                 **kw)
        else:
            gtype = {"sphere": mujoco.mjtGeom.mjGEOM_SPHERE, "box": mujoco.mjtGeom.mjGEOM_BOX,
                     "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE}[ob.shape]
            size = list(ob.size) + [0.0] * (3 - len(ob.size))
            geom = body.add_geom(type=gtype, size=size, **kw)
        geom.contype, geom.conaffinity = OBJECT_BITS
        object_bodies[ob.name], object_geoms[ob.name] = body, geom
    return object_bodies, object_geoms


def add_actuators(spec: mujoco.MjSpec, scene: Scene, kv: dict) -> None:
    """The actuators of ``scene`` on their joints; ``kv`` maps a position servo's name to
    its derived damping (:attr:`origami.sim.timestep.DerivedOptions.kv`)."""
    for a in scene.actuators:
        act = spec.add_actuator(name=a.name, target=a.joint,
                                trntype=mujoco.mjtTrn.mjTRN_JOINT)
        if a.kind == "position":
            act.set_to_position(kp=a.kp, kv=kv[a.name])
        elif a.kind == "velocity":
            act.set_to_velocity(kv=a.kv)
        else:
            act.set_to_motor()
        act.gear = [a.gear, 0, 0, 0, 0, 0]
        if a.ctrlrange is not None:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = list(a.ctrlrange)
        if a.forcerange is not None:
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = list(a.forcerange)
