"""Fold angles <-> 3D vertex positions of a sheet made of rigid faces.

A folded state of an ideal origami sheet is fixed (up to a rigid motion) by the fold angles
of its creases: every face moves rigidly, and two faces sharing a crease differ by a rotation
about that crease.  :func:`positions_from_fold_angles` propagates these rotations over a
breadth-first spanning tree of the face-adjacency graph; the creases that are not in the
tree must then be consistent (this is the loop closure), which is checked and reported as a
position residual.  :func:`fold_angles_from_positions` is the inverse.

Sign convention (FOLD, the one of :mod:`origami.pattern.geometry`): for an edge ``a -> b``
the *left* face ``L`` has ``a -> b`` in its counter-clockwise vertex order and the *right*
face ``R`` has ``b -> a``; with the unit normals of both faces (from their vertex order) and
``u = (x_b - x_a) / |x_b - x_a|``

    theta = atan2(-(n_L x n_R) . u, n_L . n_R)

so a valley fold is positive, 0 is flat, +pi a valley folded flat, -pi a mountain folded
flat.  The fold angle is ``pi`` minus the dihedral angle between the faces' top sides, with
the sign of the fold.  Rotating ``R`` by ``-d`` about ``u`` (right-hand rule) changes
``theta`` by ``+d``.  Positions depend on fold angles modulo ``2 pi`` only: a fold angle
beyond ``+-pi`` means the two faces have passed through each other.

Faces may be any simple planar polygons (triangles, quads, ...); their normals are taken
with Newell's formula, so a non-planar face is measured by its best-fit plane.
"""

from __future__ import annotations

import dataclasses
from collections import deque

import numpy as np

from origami.errors import KinematicsError
from origami.pattern.geometry import fold_angles as _triangle_fold_angles
from origami.pattern.geometry import hinge_angles
from origami.pattern.model import CreasePattern
from origami.tolerances import GEOMETRY_RTOL

__all__ = [
    "SheetTopology",
    "face_normals",
    "face_transforms",
    "fold_angles_from_positions",
    "hinge_faces",
    "polygon_fold_angles",
    "positions_from_fold_angles",
    "sheet_topology",
]


def face_normals(vertices: np.ndarray, faces) -> np.ndarray:
    """Unit normals of polygonal faces by Newell's formula (right-hand rule on the order).

    Parameters
    ----------
    vertices : (V, 3) float
    faces : sequence of sequences of int
        Each face's vertex cycle.

    Returns
    -------
    (F, 3) float

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    >>> face_normals(x, [[0, 1, 2, 3]])
    array([[0., 0., 1.]])
    """
    x = np.asarray(vertices, dtype=float)
    out = np.zeros((len(faces), 3))
    for k, _size in _group_by_size(faces):
        idx = np.array([faces[i] for i in k], dtype=np.int64)
        p = x[idx]
        q = np.roll(p, -1, axis=1)
        n = np.cross(p, q).sum(axis=1)
        out[k] = n
    norm = np.linalg.norm(out, axis=1, keepdims=True)
    if (norm <= 0).any():
        i = int(np.flatnonzero(norm[:, 0] <= 0)[0])
        raise KinematicsError(f"face {i}: degenerate (zero area), its normal is undefined")
    return out / norm


def _group_by_size(faces):
    sizes = np.array([len(f) for f in faces], dtype=np.int64)
    for s in np.unique(sizes):
        yield np.flatnonzero(sizes == s), int(s)


def hinge_faces(faces, edges: np.ndarray) -> np.ndarray:
    """For each edge ``(a, b)``: the face with ``a -> b`` in its order and the face with ``b -> a``.

    Parameters
    ----------
    faces : sequence of sequences of int
        Consistently oriented (counter-clockwise) vertex cycles.
    edges : (E, 2) int

    Returns
    -------
    (E, 2) int
        ``[left, right]`` face indices, ``-1`` where there is no face on that side.

    Raises
    ------
    KinematicsError
        If a directed edge occurs in two faces (inconsistent orientation).

    Examples
    --------
    >>> hinge_faces([[0, 1, 2, 3], [0, 3, 4]], np.array([[0, 3], [3, 0], [0, 1]]))
    array([[ 1,  0],
           [ 0,  1],
           [ 0, -1]])
    """
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    directed: dict[tuple[int, int], int] = {}
    for fi, f in enumerate(faces):
        n = len(f)
        for k in range(n):
            key = (int(f[k]), int(f[(k + 1) % n]))
            if key in directed:
                raise KinematicsError(
                    f"faces {directed[key]} and {fi}: both contain the directed edge "
                    f"{key[0]} -> {key[1]}; faces must be consistently oriented"
                )
            directed[key] = fi
    out = np.full((len(e), 2), -1, dtype=np.int64)
    for i, (a, b) in enumerate(e.tolist()):
        out[i, 0] = directed.get((a, b), -1)
        out[i, 1] = directed.get((b, a), -1)
    return out


def polygon_fold_angles(vertices: np.ndarray, faces, edges: np.ndarray,
                        pairs: np.ndarray | None = None) -> np.ndarray:
    """Signed fold angles (valley +) of edges between two polygonal faces.

    Same convention as :func:`origami.pattern.geometry.fold_angles`, for faces of any size
    (normals by Newell's formula).

    Parameters
    ----------
    vertices : (V, 3) float
    faces : sequence of sequences of int
    edges : (E, 2) int
    pairs : (E, 2) int, optional
        Precomputed :func:`hinge_faces`.

    Returns
    -------
    (E,) float
        In ``(-pi, pi]``, NaN for edges without a face on both sides.

    Examples
    --------
    A square folded 90 degrees (valley) along its middle line x = 1:

    >>> x = np.array([[0., 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 1], [1, 1, 1]])
    >>> faces = [[0, 1, 2, 3], [1, 4, 5, 2]]
    >>> np.degrees(polygon_fold_angles(x, faces, np.array([[1, 2]]))).round(6)
    array([90.])
    """
    x = np.asarray(vertices, dtype=float)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    p = hinge_faces(faces, e) if pairs is None else np.asarray(pairs, dtype=np.int64)
    return hinge_angles(x, e, face_normals(x, faces), p)


@dataclasses.dataclass(frozen=True, eq=False)
class SheetTopology:
    """Face/hinge structure of a pattern, precomputed once for repeated folding.

    Attributes
    ----------
    faces : tuple of tuple of int
        Counter-clockwise face cycles.
    edges : (E, 2) int
    pairs : (E, 2) int
        ``[left, right]`` faces of each edge (:func:`hinge_faces`), -1 on the boundary.
    hinges : (H,) int
        Indices of the edges with a face on both sides (the creases that can fold).
    order : (F,) int
        Breadth-first order of the faces from ``root``.
    parent : (F,) int
        Parent face in the spanning tree (-1 for the root).
    parent_edge : (F,) int
        Edge joining a face to its parent (-1 for the root).
    child_is_left : (F,) bool
        Whether the face is the left face of its ``parent_edge``.
    depth : (F,) int
        Depth in the tree.
    root : int
        The face that stays fixed.
    reference : (V, 3) float
        Reference positions (the pattern's coordinates).
    reference_angles : (E,) float
        Fold angles of the reference state (0 on every hinge of a flat pattern), NaN off hinges.
    probe : (H,) int
        For each hinge, the vertex of its right face farthest from the hinge line (used to
        check that the two faces of every hinge, tree or not, meet at the requested angle).
    assignment : (E,) str
        The pattern's edge assignments.
    """

    faces: tuple
    edges: np.ndarray
    pairs: np.ndarray
    hinges: np.ndarray
    order: np.ndarray
    parent: np.ndarray
    parent_edge: np.ndarray
    child_is_left: np.ndarray
    depth: np.ndarray
    root: int
    reference: np.ndarray
    reference_angles: np.ndarray
    probe: np.ndarray
    assignment: np.ndarray

    @property
    def num_vertices(self) -> int:
        """Number of vertices."""
        return int(self.reference.shape[0])


def sheet_topology(cp: CreasePattern, *, root_face: int = 0) -> SheetTopology:
    """Precompute the hinge and spanning-tree structure of a pattern with faces.

    Parameters
    ----------
    cp : CreasePattern
        Must have ``faces_vertices`` (counter-clockwise) forming one connected sheet.
    root_face : int
        The face kept fixed when positions are built.

    Returns
    -------
    SheetTopology

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                    [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
    ...                    faces_vertices=[[0, 1, 2], [0, 2, 3]])
    >>> top = sheet_topology(cp)
    >>> top.hinges.tolist(), top.order.tolist(), top.parent.tolist()
    ([4], [0, 1], [-1, 0])
    """
    if cp.faces_vertices is None or len(cp.faces_vertices) == 0:
        raise KinematicsError(
            f"pattern {cp.source or '(unnamed)'} has no faces_vertices; rigid folding needs "
            "the faces (compute them with origami.pattern.faces first)"
        )
    faces = cp.faces_vertices
    nf = len(faces)
    if not 0 <= root_face < nf:
        raise KinematicsError(f"root_face {root_face} out of range [0, {nf})")
    edges = np.asarray(cp.edges_vertices, dtype=np.int64)
    pairs = hinge_faces(faces, edges)
    hinges = np.flatnonzero((pairs >= 0).all(axis=1))
    adj: list[list[tuple[int, int, bool]]] = [[] for _ in range(nf)]
    for h in hinges.tolist():
        left, right = int(pairs[h, 0]), int(pairs[h, 1])
        adj[left].append((right, h, False))  # neighbour is the right face of edge h
        adj[right].append((left, h, True))  # neighbour is the left face of edge h
    parent = np.full(nf, -1, dtype=np.int64)
    parent_edge = np.full(nf, -1, dtype=np.int64)
    child_left = np.zeros(nf, dtype=bool)
    depth = np.full(nf, -1, dtype=np.int64)
    depth[root_face] = 0
    order = [root_face]
    queue = deque([root_face])
    while queue:
        f = queue.popleft()
        for g, h, g_left in adj[f]:
            if depth[g] < 0:
                depth[g] = depth[f] + 1
                parent[g] = f
                parent_edge[g] = h
                child_left[g] = g_left
                order.append(g)
                queue.append(g)
    if len(order) != nf:
        missing = int(np.flatnonzero(depth < 0)[0])
        raise KinematicsError(
            f"face {missing}: not connected to face {root_face} through creases; the sheet "
            "must be one connected piece"
        )
    x = np.asarray(cp.vertices_coords, dtype=float)
    ref_angles = polygon_fold_angles(x, faces, edges, pairs)
    probe = np.zeros(len(hinges), dtype=np.int64)
    for k, h in enumerate(hinges.tolist()):
        a, b = x[edges[h, 0]], x[edges[h, 1]]
        u = (b - a) / np.linalg.norm(b - a)
        cand = np.array(faces[pairs[h, 1]], dtype=np.int64)
        d = x[cand] - a
        dist = np.linalg.norm(d - np.outer(d @ u, u), axis=1)
        probe[k] = cand[int(np.argmax(dist))]
    for arr in (edges, pairs, hinges, parent, parent_edge, child_left, depth, x, ref_angles,
                probe):
        arr.setflags(write=False)
    order_arr = np.array(order, dtype=np.int64)
    order_arr.setflags(write=False)
    return SheetTopology(tuple(tuple(f) for f in faces), edges, pairs, hinges, order_arr,
                         parent, parent_edge, child_left, depth, int(root_face), x, ref_angles,
                         probe, np.asarray(cp.edges_assignment))


def _rodrigues(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(K, 3, 3) rotations about unit axes (K, 3) by angles (K,)."""
    k = axis
    c, s = np.cos(angle), np.sin(angle)
    kx = np.zeros((len(k), 3, 3))
    kx[:, 0, 1], kx[:, 0, 2] = -k[:, 2], k[:, 1]
    kx[:, 1, 0], kx[:, 1, 2] = k[:, 2], -k[:, 0]
    kx[:, 2, 0], kx[:, 2, 1] = -k[:, 1], k[:, 0]
    eye = np.broadcast_to(np.eye(3), kx.shape)
    return eye + s[:, None, None] * kx + (1 - c)[:, None, None] * (kx @ kx)


def face_transforms(top: SheetTopology, fold_angles: np.ndarray):
    """Rigid transform ``X = Q_f x + t_f`` of every face for given fold angles.

    Parameters
    ----------
    top : SheetTopology
    fold_angles : (E,) float
        Radians, valley positive; only hinge entries are read.

    Returns
    -------
    Q : (F, 3, 3) float
    t : (F, 3) float
    """
    theta = np.asarray(fold_angles, dtype=float)
    if theta.shape != (len(top.edges),):
        raise KinematicsError(
            f"fold_angles must have shape ({len(top.edges)},) (one per edge), got {theta.shape}"
        )
    bad = top.hinges[~np.isfinite(theta[top.hinges])]
    if len(bad):
        raise KinematicsError(f"edge {int(bad[0])}: fold angle is not finite")
    nf = len(top.faces)
    q = np.zeros((nf, 3, 3))
    t = np.zeros((nf, 3))
    q[top.root] = np.eye(3)
    x = top.reference
    kids = np.flatnonzero(top.parent >= 0)
    e = top.parent_edge[kids]
    a, b = x[top.edges[e, 0]], x[top.edges[e, 1]]
    u = b - a
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    delta = theta[e] - top.reference_angles[e]
    # child on the right of a->b rotates by -delta about u; on the left by +delta
    sign = np.where(top.child_is_left[kids], 1.0, -1.0)
    rh = _rodrigues(u, sign * delta)
    th = a - np.einsum("kij,kj->ki", rh, a)
    rot_of = np.zeros((nf, 3, 3))
    tr_of = np.zeros((nf, 3))
    rot_of[kids], tr_of[kids] = rh, th
    depth = top.depth
    for d in range(1, int(depth.max()) + 1):
        fs = np.flatnonzero(depth == d)
        p = top.parent[fs]
        q[fs] = q[p] @ rot_of[fs]
        t[fs] = np.einsum("kij,kj->ki", q[p], tr_of[fs]) + t[p]
    return q, t


def _hinge_mismatch(top: SheetTopology, q, t, fold_angles) -> float:
    """Largest displacement of a probe vertex between its face and its hinge neighbour's map."""
    h = top.hinges
    if len(h) == 0:
        return 0.0
    theta = np.asarray(fold_angles, dtype=float)
    x = top.reference
    left, right = top.pairs[h, 0], top.pairs[h, 1]
    a, b = x[top.edges[h, 0]], x[top.edges[h, 1]]
    u = (b - a) / np.linalg.norm(b - a, axis=1, keepdims=True)
    rh = _rodrigues(u, -(theta[h] - top.reference_angles[h]))
    p = x[top.probe]
    local = np.einsum("kij,kj->ki", rh, p - a) + a
    via_left = np.einsum("kij,kj->ki", q[left], local) + t[left]
    own = np.einsum("kij,kj->ki", q[right], p) + t[right]
    return float(np.linalg.norm(via_left - own, axis=1).max())


def positions_from_fold_angles(
    cp: CreasePattern | SheetTopology,
    fold_angles: np.ndarray,
    *,
    root_face: int = 0,
    atol: float | None = GEOMETRY_RTOL,
    return_residual: bool = False,
):
    """3D vertex positions of the sheet folded to given fold angles.

    Face ``root_face`` keeps its reference position; every other face is placed by
    composing the crease rotations along a breadth-first spanning tree of faces.

    Parameters
    ----------
    cp : CreasePattern or SheetTopology
        A pattern with faces (flat or folded reference state), or its precomputed
        :func:`sheet_topology`.
    fold_angles : (E,) float
        Target fold angles in radians, valley positive, one per edge (entries of boundary
        edges are ignored).  For a folded reference the rotation at each crease is the
        difference from the reference fold angle.
    root_face : int
        Face kept fixed (ignored when a SheetTopology is passed).
    atol : float or None
        Tolerance, relative to the pattern size, on the loop-closure residual: the spread
        of a vertex's position over the faces containing it, and for every crease the
        displacement of a vertex of its right face between that face's placement and the
        one implied by its left face and the requested fold angle (this catches a wrong
        angle at a crease that closes a loop).  Exceeding it raises KinematicsError; None
        disables the check.
    return_residual : bool
        Also return the residual (absolute length).

    Returns
    -------
    positions : (V, 3) float
    residual : float
        Only when ``return_residual``.

    Raises
    ------
    KinematicsError
        If the fold angles are not compatible (they violate closure around a vertex or loop).

    Examples
    --------
    A square with one diagonal valley fold of 90 degrees:

    >>> cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                    [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
    ...                    faces_vertices=[[0, 1, 2], [0, 2, 3]])
    >>> x = positions_from_fold_angles(cp, np.radians([0, 0, 0, 0, 90]))
    >>> x[3].round(6).tolist()
    [0.5, 0.5, 0.707107]
    """
    top = cp if isinstance(cp, SheetTopology) else sheet_topology(cp, root_face=root_face)
    q, t = face_transforms(top, fold_angles)
    x = top.reference
    nv = len(x)
    out = np.full((nv, 3), np.nan)
    # place each vertex from the first face (in BFS order) that contains it
    fv = [(f, v) for f in top.order.tolist() for v in top.faces[f]]
    f_idx = np.array([p[0] for p in fv], dtype=np.int64)
    v_idx = np.array([p[1] for p in fv], dtype=np.int64)
    pos = np.einsum("kij,kj->ki", q[f_idx], x[v_idx]) + t[f_idx]
    first = np.unique(v_idx, return_index=True)[1]
    out[v_idx[first]] = pos[first]
    spread = float(np.max(np.linalg.norm(pos - out[v_idx], axis=1), initial=0.0))
    spread = max(spread, _hinge_mismatch(top, q, t, fold_angles))
    lonely = np.isnan(out[:, 0])
    out[lonely] = x[lonely]  # vertices in no face stay where they are
    if atol is not None:
        scale = float(np.linalg.norm(np.ptp(x, axis=0))) or 1.0
        if spread > atol * scale:
            raise KinematicsError(
                f"fold angles are not compatible with rigid faces: vertex positions from "
                f"different faces disagree by {spread:.3g} (tolerance {atol * scale:.3g}); "
                "they violate loop closure"
            )
    return (out, spread) if return_residual else out


def fold_angles_from_positions(cp: CreasePattern | SheetTopology, positions: np.ndarray):
    """Fold angles (radians, valley +) of every edge for given vertex positions.

    Uses :func:`origami.pattern.geometry.fold_angles` for triangulated patterns and
    :func:`polygon_fold_angles` (Newell normals) otherwise; the two agree on triangles.

    Parameters
    ----------
    cp : CreasePattern or SheetTopology
    positions : (V, 3) float

    Returns
    -------
    (E,) float
        In ``(-pi, pi]``; NaN on boundary edges.

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                    [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
    ...                    faces_vertices=[[0, 1, 2], [0, 2, 3]])
    >>> theta = np.radians([0, 0, 0, 0, -60])
    >>> x = positions_from_fold_angles(cp, theta)
    >>> np.degrees(fold_angles_from_positions(cp, x)[4]).round(9)
    np.float64(-60.0)
    """
    top = cp if isinstance(cp, SheetTopology) else sheet_topology(cp)
    x = np.asarray(positions, dtype=float)
    if x.shape != top.reference.shape:
        raise KinematicsError(f"positions must have shape {top.reference.shape}, got {x.shape}")
    if all(len(f) == 3 for f in top.faces):
        tri = np.array(top.faces, dtype=np.int64)
        return _triangle_fold_angles(x, tri, top.edges, top.pairs)
    return polygon_fold_angles(x, top.faces, top.edges, top.pairs)
