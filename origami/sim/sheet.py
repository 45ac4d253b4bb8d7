"""The sheet a model is built from: triangulated mesh, vertex masses, start shape.

Everything here is a plain function of the scene (no MuJoCo model is compiled): the
triangulation and classification of edges (:func:`triangulate_sheet`), lumped masses and
inertias of the vertex bodies (:func:`vertex_masses`, :func:`vertex_inertias`), the start
shape (:func:`start_positions`, :func:`extend_start`) and the joints of each vertex
(:func:`vertex_kinds`, :func:`moving_vertices`).

Examples
--------
>>> from origami.sim.scene import load_scene, _SQUARE_FOLD
>>> s = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}})
>>> mesh = scene_mesh(s)
>>> len(mesh.triangles), vertex_masses(mesh, 800.0, 3e-4).round(4).tolist()
(2, [0.08, 0.04, 0.08, 0.04])
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from origami.errors import KinematicsError, PatternError, SceneError
from origami.pattern.geometry import edge_triangle_pairs
from origami.pattern.mesh import triangulate
from origami.pattern.model import CreasePattern
from origami.sim.scene import Scene
from origami.tolerances import DEGENERACY_RTOL, scaled

__all__ = [
    "FOLD_LETTERS",
    "MIN_VERTEX_INERTIA",
    "BODY_ORDER_MIN_VERTICES",
    "MIN_VERTEX_MASS",
    "SheetMesh",
    "euler_matrix",
    "extend_start",
    "moving_vertices",
    "scene_mesh",
    "start_positions",
    "triangulate_sheet",
    "vertex_inertias",
    "vertex_body_order",
    "vertex_kinds",
    "vertex_masses",
]

#: Edge assignments that are folds (hinges); F and J edges are inside faces.
FOLD_LETTERS = ("M", "V", "U")
#: Slide axes of a free vertex.
FREE_AXES = (("x", (1.0, 0.0, 0.0)), ("y", (0.0, 1.0, 0.0)), ("z", (0.0, 0.0, 1.0)))


@dataclasses.dataclass(frozen=True, eq=False)
class SheetMesh:
    """The triangulated sheet the model is built from.

    Attributes
    ----------
    pattern : CreasePattern
        Triangulated pattern (the original vertices first, in the same order).
    triangles : (T, 3) int
        Counter-clockwise triangles.
    triangle_face : (T,) int
        Face of the original pattern each triangle lies in.
    pairs : (E, 2) int
        :func:`~origami.pattern.geometry.edge_triangle_pairs` of the triangulated edges.
    fold_edges : (N,) int
        Triangulated edges that are folds (M/V/U with two triangles).
    panel_edges : (P,) int
        Interior edges inside faces (F/J or face diagonals).
    source_edge : (E,) int
        Edge of the original pattern each triangulated edge lies on (-1 for added edges).
    """

    pattern: CreasePattern
    triangles: np.ndarray
    triangle_face: np.ndarray
    pairs: np.ndarray
    fold_edges: np.ndarray
    panel_edges: np.ndarray
    source_edge: np.ndarray


def triangulate_sheet(cp: CreasePattern, *, max_area: float | None = None,
                      min_angle: float | None = None, split_edges: bool = True) -> SheetMesh:
    """Triangulate the faces of a pattern and classify its edges.

    Uses :func:`origami.pattern.mesh.triangulate` (the package's one triangulator).

    Parameters
    ----------
    cp : CreasePattern
        A pattern with ``faces_vertices``.
    max_area, min_angle : float, optional
        Refinement (see :func:`origami.pattern.mesh.triangulate`); new vertices are appended
        after the pattern's.
    split_edges : bool
        With refinement, subdivide long pattern edges too (default): triangles along folds
        and boundaries are then well shaped instead of slivers next to a whole long edge.
        The pieces of a split edge keep its assignment, and ``source_edge`` maps each piece
        to the original edge.

    Returns
    -------
    SheetMesh

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [2, 0], [2, 1], [0, 1], [1, 0], [1, 1]],
    ...     [[0, 4], [4, 1], [1, 2], [2, 5], [5, 3], [3, 0], [4, 5]], "BBBBBBV",
    ...     faces_vertices=[[0, 4, 5, 3], [4, 1, 2, 5]])
    >>> mesh = triangulate_sheet(cp)
    >>> len(mesh.triangles), mesh.fold_edges.tolist(), len(mesh.panel_edges)
    (4, [6], 2)
    """
    if cp.faces_vertices is None:
        raise PatternError("has no faces_vertices; cannot build a sheet", source=cp.source)
    refine = {k: v for k, v in (("max_area", max_area), ("min_angle", min_angle))
              if v is not None}
    if cp.is_triangulated and not refine:
        tcp = cp
        parent = np.arange(cp.num_faces)
    else:
        if refine:
            refine["split_edges"] = split_edges
        tcp = triangulate(cp, **refine)
        parent = np.asarray(tcp.metadata["origami:faces_parent"], dtype=np.int64)
    if tcp.num_vertices < cp.num_vertices or not np.allclose(
            tcp.vertices_coords[: cp.num_vertices], cp.vertices_coords, atol=scaled(DEGENERACY_RTOL,
                                                                 cp.scale)):
        raise PatternError("triangulation did not keep the pattern's vertices first and in "
                           "order", source=cp.source)
    tri = np.array(tcp.faces_vertices, dtype=np.int64).reshape(-1, 3)
    try:
        pairs = edge_triangle_pairs(tri, tcp.edges_vertices)
    except ValueError as exc:
        raise PatternError(f"triangles are not consistently oriented: {exc}",
                           source=cp.source) from None
    interior = (pairs >= 0).all(axis=1)
    fold = interior & np.isin(tcp.edges_assignment, FOLD_LETTERS)
    # triangles sharing an edge across different faces count as a fold even when unassigned
    cross_face = interior & (parent[np.maximum(pairs[:, 0], 0)] != parent[np.maximum(
        pairs[:, 1], 0)])
    # ... except J ("join", FOLD: an edge between faces that is not a crease): a panel edge
    fold |= cross_face & ~np.isin(tcp.edges_assignment, ("B", "C", "J"))
    panel = interior & ~fold
    # source edges of the original pattern (by vertex pair)
    if "origami:edges_parent" in tcp.metadata:
        src = np.asarray(tcp.metadata["origami:edges_parent"], dtype=np.int64)
    else:
        src = _edge_lookup(cp.edges_vertices, tcp.edges_vertices)
    return SheetMesh(pattern=tcp, triangles=tri, triangle_face=parent, pairs=pairs,
                     fold_edges=np.flatnonzero(fold), panel_edges=np.flatnonzero(panel),
                     source_edge=src)


def _edge_lookup(edges: np.ndarray, query: np.ndarray) -> np.ndarray:
    """(Q,) index of each query edge's vertex pair among ``edges`` (either direction; the
    last of duplicates), -1 where absent: a sorted key array and a binary search.

    >>> _edge_lookup(np.array([[0, 1], [2, 1]]), np.array([[1, 2], [1, 0], [0, 2]])).tolist()
    [1, 0, -1]
    """
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    q = np.asarray(query, dtype=np.int64).reshape(-1, 2)
    if not len(e):
        return np.full(len(q), -1, dtype=np.int64)
    n = int(max(e.max(), q.max(initial=0))) + 1
    keys = e.min(axis=1) * n + e.max(axis=1)
    order = np.argsort(keys, kind="stable")
    sk = keys[order]
    want = q.min(axis=1) * n + q.max(axis=1)
    pos = np.searchsorted(sk, want, side="right") - 1
    hit = (pos >= 0) & (sk[np.maximum(pos, 0)] == want)
    return np.where(hit, order[np.maximum(pos, 0)], -1)


def scene_mesh(scene: Scene) -> SheetMesh:
    """The scene's :class:`SheetMesh` (its pattern with ``pattern.mesh`` refinement)."""
    return triangulate_sheet(scene.pattern, **scene.pattern_source.mesh)


def euler_matrix(euler_deg) -> np.ndarray:
    """(3, 3) rotation of Euler angles in degrees, applied x, then y, then z."""
    ax, ay, az = np.radians(euler_deg)
    rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    rz = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    return rz @ ry @ rx


def start_positions(scene: Scene) -> np.ndarray:
    """The start shape (V, 3): pattern -> fold-angle solve -> vertex overrides -> transform.

    ``shape.fold_angles`` (degrees, valley +) is turned into positions with
    :func:`origami.kinematics.positions.positions_from_fold_angles` (fold edges not listed get
    ``all`` or 0); ``shape.vertices`` then overrides single vertices (pattern frame); finally
    the rotation ``shape.euler`` (degrees, x then y then z) and ``shape.offset`` are applied.

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> s = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...                 "shape": {"fold_angles": {"4": 90}, "offset": [0, 0, 1]}})
    >>> start_positions(s)[3].round(6).tolist()
    [0.5, 0.5, 1.707107]
    """
    cp = scene.pattern
    x = cp.vertices_coords.copy()
    fa = scene.shape.fold_angles
    if fa:
        try:
            from origami.kinematics.positions import positions_from_fold_angles
        except ImportError:
            raise SceneError("needs origami.kinematics.positions, which is unavailable",
                             key="shape.fold_angles") from None
        fold = np.isin(cp.edges_assignment, FOLD_LETTERS)
        ang = np.where(fold, float(fa.get("all", 0.0)), 0.0)
        for k, v in fa.items():
            if k != "all":
                ang[k] = v
        try:
            # closure to 1e-6 of the sheet size: the start shape is compiled as the rest
            # shape, so a residual this small only shifts rest lengths by ~1e-6
            x = positions_from_fold_angles(cp, np.radians(ang), atol=1e-6)
        except KinematicsError as exc:
            raise SceneError(str(exc), key="shape.fold_angles") from None
    for k, p in scene.shape.vertices.items():
        x[k] = p
    r = euler_matrix(scene.shape.euler)
    return x @ r.T + np.asarray(scene.shape.offset, dtype=float)


def _kabsch(ref: np.ndarray, cur: np.ndarray):
    """Rotation r and translation t minimising |ref @ r.T + t - cur|."""
    cr, cc = ref.mean(axis=0), cur.mean(axis=0)
    u, _, vt = np.linalg.svd((ref - cr).T @ (cur - cc))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return r, cc - cr @ r.T


def extend_start(scene: Scene, mesh: SheetMesh, x: np.ndarray) -> np.ndarray:
    """Start positions of refinement vertices: moved rigidly with their face."""
    nv0, nv = scene.pattern.num_vertices, mesh.pattern.num_vertices
    if nv == nv0:
        return x
    ref = mesh.pattern.vertices_coords
    out = np.vstack([x, ref[nv0:]])
    owner = np.full(nv, -1)
    # the first face listing a vertex owns it (reversed assignment: the first write wins)
    owner[mesh.triangles.ravel()[::-1]] = np.repeat(mesh.triangle_face, 3)[::-1]
    extra = np.arange(nv0, nv)
    order = np.argsort(owner[extra], kind="stable")
    faces, starts = np.unique(owner[extra][order], return_index=True)
    for f, group in zip(faces, np.split(extra[order], starts[1:]), strict=True):
        if f < 0:
            continue
        face = list(scene.pattern.faces_vertices[int(f)])
        r, t = _kabsch(ref[face], x[face])
        out[group] = ref[group] @ r.T + t
    return out


def vertex_masses(mesh: SheetMesh, density: float, thickness: float) -> np.ndarray:
    """Lumped vertex masses (V,): each triangle's mass split equally among its corners.

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB",
    ...                    faces_vertices=[[0, 1, 2]])
    >>> vertex_masses(triangulate_sheet(cp), 3.0, 2.0).tolist()
    [1.0, 1.0, 1.0]
    """
    x = mesh.pattern.vertices_coords
    t = mesh.triangles
    area = 0.5 * np.linalg.norm(np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]),
                                axis=1)
    m = np.zeros(len(x))
    np.add.at(m, t.ravel(), np.repeat(area * density * thickness / 3.0, 3))
    return m


#: Lightest vertex body accepted (kg): 1e3 x MuJoCo's mjMINVAL, so that the mass and the
#: mass matrix stay far from MuJoCo's degeneracy threshold.
MIN_VERTEX_MASS = 1e3 * mujoco.mjMINVAL
#: Floor on a vertex body's rotational inertia (kg m^2), 1e3 x mjMINVAL.
MIN_VERTEX_INERTIA = 1e3 * mujoco.mjMINVAL


def vertex_inertias(mesh: SheetMesh, masses: np.ndarray) -> np.ndarray:
    """Rotational inertia (V,) of each vertex body: ``max(0.4 m r^2, 1e3 mjMINVAL)``.

    ``r`` is half the shortest mesh edge at the vertex, so the body is a solid sphere that
    fits in its own patch of sheet at every scale (the sphere of a contact radius, used
    before, fell below mjMINVAL for millimetre sheets).  The value has no dynamic effect:
    a vertex body carries only slide joints, so the mass matrix contains only its mass and
    the rotational inertia never enters the equations of motion (nor the constraint
    weights, whose rotational part is zero without rotational dofs).  It only has to pass
    MuJoCo's check that moving bodies have inertia above ``mjMINVAL`` (1e-15), hence the
    floor ``1e3 mjMINVAL`` for the lightest, smallest vertices (tested: the same motion
    with the floor and with inertia x 1e6).

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB",
    ...                    faces_vertices=[[0, 1, 2]])
    >>> mesh = triangulate_sheet(cp)
    >>> vertex_inertias(mesh, np.array([1.0, 1.0, 1e-13])).tolist()
    [0.1, 0.1, 1e-12]
    """
    x = mesh.pattern.vertices_coords
    ev = mesh.pattern.edges_vertices
    length = np.linalg.norm(x[ev[:, 1]] - x[ev[:, 0]], axis=1)
    shortest = np.full(len(x), np.inf)
    np.minimum.at(shortest, ev[:, 0], length)
    np.minimum.at(shortest, ev[:, 1], length)
    shortest[~np.isfinite(shortest)] = 0.0
    m = np.asarray(masses, dtype=float)
    return np.maximum(0.4 * m * (0.5 * shortest) ** 2, MIN_VERTEX_INERTIA)


def vertex_kinds(scene: Scene, nv: int) -> list:
    """Joint kind and axes of every sheet vertex (refinement vertices: the default)."""
    out: list = [("free", FREE_AXES) if scene.default_joint == "free" else ("pinned", ())] * nv
    for j in scene.joints:
        for v in j.vertices:
            if j.kind == "free":
                out[v] = ("free", FREE_AXES)
            else:
                out[v] = (j.kind, j.axes)
    return out


def moving_vertices(scene: Scene, nv: int | None = None) -> np.ndarray:
    """(V,) bool: the vertices that are not pinned."""
    nv = scene.pattern.num_vertices if nv is None else nv
    kinds = np.full(nv, scene.default_joint, dtype=object)
    for j in scene.joints:
        for v in j.vertices:
            kinds[v] = j.kind
    return kinds != "pinned"


#: Moving vertices from which :func:`vertex_body_order` reorders the vertex bodies.  Below,
#: the bodies stay in vertex order (small models unchanged): on the folded Miura sheets the
#: order's factor has 1.01 / 0.86 / 0.76 / 0.70 / 0.60 x the non-zeros of vertex order at
#: 441 / 1024 / 1681 / 2601 / 5041 vertices.
BODY_ORDER_MIN_VERTICES = 1000
#: Pieces of at most this many vertices are not split further.
_ND_LEAF = 32


def _flap_adjacency(mesh: SheetMesh) -> tuple[np.ndarray, np.ndarray]:
    """``(indptr (V + 1,), indices)``: the compressed rows of the bending coupling pattern
    (the four vertices of every interior edge's two triangles are mutually coupled, as in
    MuJoCo's bending stencils; every vertex is its own neighbour)."""
    nv = mesh.pattern.num_vertices
    pr, tri = mesh.pairs, mesh.triangles
    inner = np.flatnonzero((pr[:, 0] >= 0) & (pr[:, 1] >= 0))
    ev = mesh.pattern.edges_vertices[inner]
    # the flap (opposite) vertex of each triangle: its vertex sum minus the edge's two
    flaps = tri[pr[inner]].sum(axis=2) - ev.sum(axis=1)[:, None]
    groups = [np.column_stack([ev, flaps]), tri]
    keys = []
    for g in groups:
        k = g.shape[1]
        keys.append((np.repeat(g, k, axis=1) * nv + np.tile(g, (1, k))).ravel())
    key = np.sort(np.concatenate(keys))
    key = key[np.concatenate([[True], key[1:] != key[:-1]])]  # unique, sorted by row
    indptr = np.zeros(nv + 1, dtype=np.int64)
    np.cumsum(np.bincount(key // nv, minlength=nv), out=indptr[1:])
    return indptr, key % nv


def vertex_body_order(mesh: SheetMesh, moving: np.ndarray) -> np.ndarray | None:
    """Order in which to create the vertex bodies, or None for vertex order.

    MuJoCo 4 factors ``M + h^2 K_bend`` over the flex's vertex dofs once at compile time and
    again in ``mj_setConst`` (after the bending edits), eliminating from the last dof to the
    first; its fill, and so both factorisations, the symbolic sizing and every bending solve
    of the constraint solver, depend on the dof order, which is the body order.  This is a
    nested dissection of the flat crease pattern (recursive median bisection along the
    longer side, the vertices of the bending stencils that straddle the cut as separator),
    reversed so that separators come first: on the folded Miura sheets of
    ``benchmarks/bench_sim.py`` the factor of 5041 vertices has 2.8 M instead of 4.8 M
    non-zeros.  The model is the same up to the numbering of bodies and joints (a test
    compares the trajectories); ``None`` (vertex order) below
    :data:`BODY_ORDER_MIN_VERTICES` moving vertices.

    Parameters
    ----------
    mesh : SheetMesh
    moving : (V,) bool
        Vertices that get a body.

    Returns
    -------
    (V,) int or None
        A permutation of all vertices (pinned ones included; they get no body).
    """
    moving = np.asarray(moving, dtype=bool)
    if int(moving.sum()) < BODY_ORDER_MIN_VERTICES:
        return None
    indptr, indices = _flap_adjacency(mesh)
    xy = np.asarray(mesh.pattern.vertices_coords, dtype=float)[:, :2]
    nv = len(xy)
    elim: list[np.ndarray] = []
    right_mark = np.zeros(nv, dtype=bool)
    # an explicit stack of pending pieces and separators (eliminated after their parts)
    todo: list = [("piece", np.arange(nv))]
    while todo:
        kind, ids = todo.pop()
        if kind == "sep" or len(ids) <= _ND_LEAF:
            elim.append(ids)
            continue
        p = xy[ids]
        axis = int(np.argmax(np.ptp(p, axis=0)))
        med = float(np.median(p[:, axis]))
        left, right = ids[p[:, axis] < med], ids[p[:, axis] >= med]
        if not len(left) or not len(right):
            elim.append(ids)
            continue
        # separator: the left vertices with a neighbour on the right (every vertex is its
        # own neighbour in the pattern, so no row is empty)
        starts, counts = indptr[left], indptr[left + 1] - indptr[left]
        first = np.cumsum(counts) - counts
        flat = np.repeat(starts - first, counts) + np.arange(int(counts.sum()))
        right_mark[right] = True
        sep_mask = np.add.reduceat(right_mark[indices[flat]].astype(np.int64), first) > 0
        right_mark[right] = False
        # processed in pop order: left part, right part, then the separator
        todo.append(("sep", left[sep_mask]))
        todo.append(("piece", right))
        todo.append(("piece", left[~sep_mask]))
    order = np.concatenate(elim)[::-1]
    if len(order) != nv or len(np.unique(order)) != nv:
        raise AssertionError("internal: the body order is not a permutation")
    return order
