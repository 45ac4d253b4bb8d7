r"""Counting theory of triangulated origami: predicted and computed isometry counts.

Derivation (generic state)
--------------------------
Let a triangulated sheet have ``V`` vertices, ``E`` edges and ``F`` triangles, with every
edge in one triangle (boundary, ``E_b`` of them) or two (interior, ``E_i``), ``c``
connected components and ``h`` holes, each component a planar surface (a disk with holes).
Then

* Euler: ``V - E + F = chi = c - h`` (a disk has ``chi = 1``, each hole removes one);
* incidences: ``3F = 2E_i + E_b = 2E - E_b``.

Eliminating ``F``: ``E = V + (2E - E_b)/3 - chi``, so ``E = 3V - E_b - 3 chi``.  For a
generic (non-flat) state the bars are independent (a triangulated planar surface is a
subset of a triangulated sphere, whose edges are independent by Gluck's theorem), so

    D_generic = 3V - E = E_b + 3 chi = V_b + 3c - 3h,

using ``E_b = V_b`` (every boundary cycle is a polygon).  A disk gives the published
``V_b + 3``; two disjoint disks ``V_b + 6``; an annulus ``V_b`` (filling a hole of ``k``
boundary vertices with one apex vertex adds 3 coordinates and ``k`` bars, which checks).
An isolated vertex has ``E_b = 0`` and ``chi = 1``: 3, as it should; a closed
triangulated sphere has ``E_b = 0`` and ``chi = 2``: 6, Gluck's rigidity of generic
closed polyhedra.  The report therefore uses ``D_generic = E_b + 3 chi`` directly.

Derivation (flat state)
-----------------------
In a flat state the out-of-plane columns of ``R`` vanish, so every one of the ``V``
vertical velocities is an isometry, and the in-plane block is a planar triangulated
framework, infinitesimally rigid in the plane (nullity ``3`` per component) as long as
the triangles of each component are connected through shared *edges* (two triangles
meeting only at a vertex hinge about it in the plane; :func:`dof_report` then declines
the formula).  Hence

    D_flat = V + 3c = D_generic + V_i + 3h.

The difference ``D_flat - D_generic`` is the number of in-plane self-stresses,
``E - (2V - 3c) = V_i + 3h``: for a disk the published ``V_b + V_i + 3``, but **every hole
adds three more** -- "``D_generic + V_i``" is only the disk formula.

Faces kept planar
-----------------
A face with ``k > 3`` vertices is triangulated with ``k - 3`` diagonals (``J`` edges); keeping
it planar adds ``k - 3`` linear constraints (:func:`~origami.kinematics.rigidity.planarity_matrix`,
the derivative of the signed volume of four of its points), each removing one isometry
when independent.  Both counts are reported.

The report states the assumptions (every edge in one or two triangles, polygonal boundary
cycles) and flags patterns that violate them instead of applying a wrong formula.
"""

from __future__ import annotations

import itertools

import numpy as np

from origami.errors import KinematicsError, PatternError
from origami.kinematics.rigidity import component_labels, isometry_count
from origami.tolerances import GEOMETRY_RTOL

__all__ = [
    "MeshTopology",
    "dof_report",
    "locally_flat_interior_vertices",
    "mesh_topology",
    "pattern_isometry_count",
    "predicted_flat",
    "predicted_generic",
    "sheet_bars",
    "triangulate_faces",
]


def _sorted_unique(keys, return_counts: bool = False):
    """``np.unique`` of 1-D integer keys by one sort and a mask.

    NumPy 2's hash-based ``unique`` took 0.6 s on the 9 x 10^5 edge keys of a 10^5-vertex
    sheet, a sort 0.06 s.  Same values (sorted) and counts as ``np.unique``.
    """
    s = np.sort(np.asarray(keys).ravel())
    first = np.ones(len(s), dtype=bool)
    first[1:] = s[1:] != s[:-1]
    u = s[first]
    if not return_counts:
        return u
    return u, np.diff(np.append(np.flatnonzero(first), len(s)))


def predicted_generic(boundary_edges: int, euler_characteristic: int) -> int:
    """``D_generic = E_b + 3 chi`` (``= V_b + 3c - 3h`` with polygonal boundaries).

    Examples
    --------
    >>> predicted_generic(4, 1)  # a disk with 4 boundary vertices
    7
    >>> predicted_generic(8, 0)  # an annulus with 8 boundary vertices
    8
    """
    return int(boundary_edges) + 3 * int(euler_characteristic)


def predicted_flat(num_vertices: int, components: int) -> int:
    """``D_flat = V + 3c`` (each component rigid in its plane).

    Examples
    --------
    >>> predicted_flat(5, 1)  # a flat degree-4 vertex: V_b + V_i + 3
    8
    """
    return int(num_vertices) + 3 * int(components)


# -- triangulation of polygon faces ------------------------------------------------------
def triangulate_faces(vertices, faces) -> tuple[np.ndarray, np.ndarray, list[list[int]]]:
    """Triangulate polygon faces (no new vertices) with :func:`origami.pattern.mesh.triangulate`.

    Triangles keep the faces' orientation; faces must be planar and simple.

    Parameters
    ----------
    vertices : (V, 3) float
    faces : sequence of sequences of int

    Returns
    -------
    triangles : (T, 3) int
    parent : (T,) int
        Index of the face each triangle comes from.
    polygons : list of list of int
        The faces with more than three vertices (the groups to keep planar).

    Raises
    ------
    KinematicsError
        A face that is not a planar simple polygon (naming it).

    Examples
    --------
    >>> t, parent, polys = triangulate_faces([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
    ...                                      [[0, 1, 2, 3]])
    >>> t.tolist(), parent.tolist(), polys
    ([[0, 1, 2], [0, 2, 3]], [0, 0], [[0, 1, 2, 3]])
    """
    from origami.pattern.mesh import face_triangles

    x = np.asarray(vertices, dtype=float)
    lengths = np.fromiter(map(len, faces), dtype=np.int64, count=len(faces))
    short = np.flatnonzero(lengths < 3)
    if len(short):
        k = int(short[0])
        raise KinematicsError(f"face {k}: has {lengths[k]} vertices, expected at least 3")
    # the triangles only: no crease pattern is built (two were, 0.7 s at 10^4 faces)
    try:
        tris, parent = face_triangles(x, faces)
    except PatternError as exc:
        raise KinematicsError(f"cannot triangulate the faces: {exc}") from None
    big = np.flatnonzero(lengths > 3)
    if len(big) and np.all(lengths[big] == lengths[big[0]]):
        # one polygon size (a quad mesh): one C-level conversion instead of a loop
        chosen = faces if len(big) == len(faces) else (faces[k] for k in big.tolist())
        flat = np.fromiter(itertools.chain.from_iterable(chosen), dtype=np.int64,
                           count=int(lengths[big].sum()))
        polygons = flat.reshape(len(big), -1).tolist()
    else:
        polygons = [[int(v) for v in faces[k]] for k in big.tolist()]
    return tris, parent, polygons


class MeshTopology(dict):
    """Counts of a triangulated sheet (a dict with the keys listed in :func:`mesh_topology`)."""


def mesh_topology(num_vertices: int, triangles, bars=None) -> MeshTopology:
    """Euler counts of a triangulated sheet.

    Parameters
    ----------
    num_vertices : int
    triangles : (T, 3) int
    bars : (E, 2) int, optional
        The bars (default: the edges of the triangles).

    Returns
    -------
    MeshTopology
        ``vertices, edges, triangles, boundary_edges, interior_edges, free_edges,
        nonmanifold_edges, boundary_vertices, interior_vertices, isolated_vertices,
        components, euler_characteristic, boundary_cycles, holes, closed_components
        (components with triangles and no boundary edge), bar_components (components
        with bars but no triangle), manifold_boundary``.

    Examples
    --------
    >>> t = mesh_topology(4, [[0, 1, 2], [0, 2, 3]])
    >>> t["boundary_vertices"], t["interior_vertices"], t["euler_characteristic"], t["holes"]
    (4, 0, 1, 0)
    """
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    nv = int(num_vertices)
    te = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    tkeys, tcount = _sorted_unique(te[:, 0] * nv + te[:, 1], return_counts=True)
    if bars is None:
        b = np.column_stack([tkeys // nv, tkeys % nv]) if len(tkeys) else np.zeros((0, 2), int)
    else:
        b = np.sort(np.asarray(bars, dtype=np.int64).reshape(-1, 2), axis=1)
    bkeys = b[:, 0] * nv + b[:, 1]
    inc = np.zeros(len(bkeys), dtype=np.int64)
    if len(tkeys):
        pos = np.minimum(np.searchsorted(tkeys, bkeys), len(tkeys) - 1)
        hit = tkeys[pos] == bkeys
        inc[hit] = tcount[pos[hit]]
    missing = ~np.isin(tkeys, bkeys)
    boundary = b[inc == 1]
    eb = int(np.sum(inc == 1))
    ei = int(np.sum(inc == 2))
    free = int(np.sum(inc == 0))
    nonman = int(np.sum(inc > 2))
    vb_mask = np.zeros(nv, dtype=bool)
    vb_mask[boundary.ravel()] = True
    used = np.zeros(nv, dtype=bool)
    used[t.ravel()] = True
    used[b.ravel()] = True
    ncomp, comp = component_labels(nv, np.concatenate([b, t[:, [0, 1]], t[:, [1, 2]]]))
    chi = nv - len(b) + len(t)
    deg = np.bincount(boundary.ravel(), minlength=nv)
    manifold_boundary = bool(np.all((deg == 0) | (deg == 2)))
    if eb:
        _, lab = component_labels(nv, boundary)
        cycles = int(len(np.unique(lab[vb_mask])))
    else:
        cycles = 0
    tri_comp = int(ncomp - np.sum(~used))
    with_boundary = int(len(np.unique(comp[vb_mask]))) if eb else 0
    # components holding triangles, and those of them without a boundary edge (closed
    # surfaces); components made of bars only are neither
    tri_comps = np.unique(comp[t.ravel()]) if len(t) else np.zeros(0, dtype=comp.dtype)
    closed = int(len(np.setdiff1d(tri_comps, comp[vb_mask]))) if len(t) else 0
    bar_only = int(tri_comp - len(tri_comps))
    if free or nonman:
        holes = None
    elif manifold_boundary:
        holes = int(cycles - with_boundary)  # each bordered component: 1 outer cycle
    else:
        holes = int(max(tri_comp - (chi - int(np.sum(~used))), 0))
    return MeshTopology(
        vertices=nv,
        edges=int(len(b)),
        triangles=int(len(t)),
        boundary_edges=eb,
        interior_edges=ei,
        free_edges=free,
        nonmanifold_edges=nonman,
        triangle_edges_without_bar=int(missing.sum()),
        boundary_vertices=int(vb_mask.sum()),
        interior_vertices=int(np.sum(used & ~vb_mask)),
        isolated_vertices=int(np.sum(~used)),
        components=int(ncomp),
        euler_characteristic=int(chi),
        boundary_cycles=cycles,
        holes=holes,
        closed_components=closed,
        bar_components=bar_only,
        manifold_boundary=manifold_boundary,
    )


def locally_flat_interior_vertices(vertices, triangles, *, atol: float = GEOMETRY_RTOL) -> int:
    """Interior vertices whose incident triangles all lie in one plane.

    In a non-flat state each such vertex can move normal to its flat star to first order
    (a local flat state), an isometry beyond the generic count when the flat patches are
    disks with one interior vertex each (e.g. the walls of a folded box).

    Examples
    --------
    >>> x = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    >>> locally_flat_interior_vertices(x, [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]])
    1
    """
    x = np.asarray(vertices, dtype=float)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    nv = len(x)
    if not len(t):
        return 0
    n = np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    te = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    u, c = _sorted_unique(te[:, 0] * nv + te[:, 1], return_counts=True)
    boundary = np.zeros(nv, dtype=bool)
    ub = u[c == 1]
    boundary[ub // nv] = True
    boundary[ub % nv] = True
    owner = np.repeat(np.arange(len(t)), 3)
    verts = t.ravel()
    ref = np.full(nv, -1, dtype=np.int64)
    ref[verts[::-1]] = owner[::-1]  # first incident triangle of every vertex
    dev = np.zeros(nv)
    cosang = np.abs(np.einsum("ij,ij->i", n[owner], n[ref[verts]]))
    np.maximum.at(dev, verts, 1.0 - cosang)
    used = ref >= 0
    return int(np.sum(used & ~boundary & (dev <= atol)))


def _edge_connected_blocks(triangles) -> int:
    """Number of groups of triangles connected through shared edges (not just vertices)."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if not len(t):
        return 0
    te = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    nv = int(t.max()) + 1
    _, inv = np.unique(te[:, 0] * nv + te[:, 1], return_inverse=True)  # 1-D keys: fast
    owner = np.tile(np.arange(len(t)), 3)
    # bipartite graph triangle -- edge; its components restricted to triangles
    ntri = len(t)
    pairs = np.column_stack([owner, ntri + inv.ravel()])
    _, lab = component_labels(ntri + int(inv.max()) + 1, pairs)
    return int(len(np.unique(lab[:ntri])))


def _with_faces(cp):
    if cp.faces_vertices is not None and len(cp.faces_vertices):
        return cp
    if not cp.is_flat:
        raise KinematicsError(
            f"pattern{' ' + cp.source if cp.source else ''} has no faces and is not flat: "
            "cannot find its faces to count"
        )
    from origami.pattern.faces import with_faces

    return with_faces(cp)


def sheet_bars(cp) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[list[int]]]:
    """The triangulated sheet of a pattern: positions, triangles, bars and polygon faces.

    Faces with more than three vertices are triangulated by ear clipping; the bars are
    every pattern edge except cuts plus the added diagonals.

    Returns
    -------
    vertices : (V, 3) float
    triangles : (T, 3) int
    bars : (E, 2) int, sorted pairs
    polygons : list of list of int
        The faces with more than three vertices (to keep planar).

    Examples
    --------
    >>> from origami.pattern import library
    >>> x, t, bars, polys = sheet_bars(library.miura_ori(m=1, n=1))
    >>> len(t), len(bars), polys
    (2, 5, [[0, 1, 3, 2]])
    """
    try:
        cp = _with_faces(cp)
    except PatternError as exc:
        raise KinematicsError(f"cannot find the faces of the pattern: {exc}") from None
    x = np.array(cp.vertices_coords, dtype=float)
    faces = cp.faces_vertices
    # one C-level pass over the face lengths (a generator over 2 x 10^4 tuples cost 0.2 s)
    lengths = np.fromiter(map(len, faces), dtype=np.int64, count=len(faces))
    if np.all(lengths == 3):  # already triangulated: nothing to clip
        tris = np.fromiter(itertools.chain.from_iterable(faces), dtype=np.int64,
                           count=3 * len(faces)).reshape(-1, 3)
        polygons: list[list[int]] = []
    else:
        tris, _parent, polygons = triangulate_faces(x, faces)
    nv = max(len(x), 1)
    ev = np.sort(np.asarray(cp.edges_vertices, dtype=np.int64).reshape(-1, 2), axis=1)
    cut = np.asarray(cp.edges_assignment) == "C"
    te = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    keys_edges = ev[:, 0] * nv + ev[:, 1]
    keys_tri = te[:, 0] * nv + te[:, 1]
    # (edges - cuts) | triangle sides: a cut edge that is also a triangle side stays a bar
    keep = _sorted_unique(np.concatenate([keys_edges[~cut], keys_tri]))
    bars = np.column_stack([keep // nv, keep % nv]).astype(np.int64).reshape(-1, 2)
    return x, tris, bars, polygons


def pattern_isometry_count(cp, *, bars=None, planar_faces: bool = False, **kwargs):
    """:func:`~origami.kinematics.rigidity.isometry_count` of a pattern's triangulated sheet.

    Parameters
    ----------
    cp : CreasePattern
    bars : (E, 2) int, optional
        Default: :func:`sheet_bars`.
    planar_faces : bool
        Keep faces with more than three vertices planar.
    **kwargs
        Passed to :func:`~origami.kinematics.rigidity.isometry_count`.

    Examples
    --------
    >>> from origami.pattern import library
    >>> cp = library.miura_ori(m=2, n=2, fold_angle=30.0)
    >>> pattern_isometry_count(cp).count, pattern_isometry_count(cp, planar_faces=True).count
    (11, 7)
    """
    x, _tris, default_bars, polygons = sheet_bars(cp)
    b = default_bars if bars is None else np.asarray(bars, dtype=np.int64).reshape(-1, 2)
    return isometry_count(x, b, planar_groups=polygons if planar_faces else None, **kwargs)


def _planar_faces_count(x, bars, polygons, rtol, method):
    return isometry_count(x, bars, planar_groups=polygons, rtol=rtol, method=method)


def dof_report(cp, *, bars=None, rtol: float | None = None, method: str = "auto") -> dict:
    """Isometry counts of a pattern next to the counting theory.

    Faces with more than three vertices are triangulated by ear clipping (the added
    diagonals are the bars a triangulation adds); ``isometries`` counts the triangulated
    sheet with every fold free, ``planar_faces_isometries`` keeps the original faces planar.

    Parameters
    ----------
    cp : CreasePattern
        With faces, or flat (faces are then found from the planar embedding).
    bars : (E, 2) int, optional
        The bars; default every edge of the triangulated sheet (cuts excluded).
    rtol : float, optional
        Relative rank tolerance (default ``max(E, 3V) * eps``).
    method : str
        Passed to :func:`~origami.kinematics.rigidity.isometry_count`.

    Returns
    -------
    dict
        ``vertices, edges, faces, triangles, boundary_vertices, interior_vertices, flat,
        isometries, rigid, nontrivial, predicted, predicted_generic, predicted_flat,
        planar_faces_isometries, planar_faces_nontrivial, planar_constraints,
        tolerance, margin, ambiguous, method, components, holes,
        euler_characteristic, boundary_edges, interior_edges, added_diagonals,
        locally_flat_interior_vertices, theory_applies, notes``.

    Raises
    ------
    KinematicsError
        Faces that cannot be triangulated, or no certified count.

    Examples
    --------
    >>> from origami.pattern import library
    >>> r = dof_report(library.degree4_vertex())
    >>> r["isometries"], r["predicted"], r["boundary_vertices"], r["interior_vertices"]
    (8, 8, 4, 1)
    >>> r = dof_report(library.miura_ori(m=2, n=2, fold_angle=30.0))
    >>> r["flat"], r["isometries"], r["planar_faces_isometries"], r["planar_faces_nontrivial"]
    (False, 11, 7, 1)
    """
    try:
        cp = _with_faces(cp)
    except PatternError as exc:
        raise KinematicsError(f"cannot find the faces of the pattern: {exc}") from None
    x, tris, default_bars, polygons = sheet_bars(cp)
    nv = len(x)
    faces = cp.faces_vertices
    ev = np.sort(np.asarray(cp.edges_vertices, dtype=np.int64).reshape(-1, 2), axis=1)
    dkeys = default_bars[:, 0] * max(nv, 1) + default_bars[:, 1]  # sorted, unique
    added = dkeys[~np.isin(dkeys, ev[:, 0] * max(nv, 1) + ev[:, 1])]  # = np.setdiff1d
    bars_arr = default_bars if bars is None else np.asarray(bars, dtype=np.int64).reshape(-1, 2)
    topo = mesh_topology(nv, tris, bars_arr)
    notes: list[str] = []
    theory = bool(topo["free_edges"] == 0 and topo["nonmanifold_edges"] == 0
                  and topo["triangle_edges_without_bar"] == 0)
    if topo["free_edges"]:
        notes.append(f"{topo['free_edges']} bars lie on no face (the formulas assume none)")
    if topo["nonmanifold_edges"]:
        notes.append(f"{topo['nonmanifold_edges']} edges lie on more than two faces")
    if topo["triangle_edges_without_bar"]:
        notes.append(f"{topo['triangle_edges_without_bar']} triangle sides are not bars")
    if not topo["manifold_boundary"]:
        notes.append("boundary is not a union of simple polygons (E_b != V_b possible)")
    blocks = _edge_connected_blocks(tris)
    tri_components = topo["components"] - topo["isolated_vertices"]
    if len(tris) and blocks != tri_components:
        # triangles meeting only at a vertex hinge about it in the plane: V + 3c is wrong
        theory = False
        notes.append(f"{blocks} edge-connected groups of triangles form {tri_components} "
                     "components (some meet only at a vertex): the counting theory assumes "
                     "they coincide")
    res = isometry_count(x, bars_arr, rtol=rtol, method=method)
    gen = predicted_generic(topo["boundary_edges"], topo["euler_characteristic"])
    iso = topo["isolated_vertices"]
    flat_pred = predicted_flat(nv - iso, topo["components"] - iso) + 3 * iso
    if topo["closed_components"]:
        notes.append(f"{topo['closed_components']} closed triangulated components (chi = 2 "
                     "each, rigid when generic)")
    if topo["bar_components"]:
        notes.append(f"{topo['bar_components']} components made of bars only (on no face)")
    if theory:
        predicted = flat_pred if res.flat else gen
    else:
        predicted = 3 * nv - len(bars_arr)  # Maxwell count only
        notes.append("predicted is the Maxwell count 3V - E (counting theory does not apply)")
    local_flat = 0 if res.flat else locally_flat_interior_vertices(x, tris)
    if res.count != predicted:
        notes.append(
            f"computed {res.count} != predicted {predicted}: special geometry (self-stresses "
            "or extra flexes beyond the generic count)"
            + (f"; {local_flat} interior vertices have a flat star (each can move normal to "
               "it to first order)" if local_flat else "")
        )
    if polygons:
        pres = _planar_faces_count(x, bars_arr, polygons, rtol, method)
        planar_iso, planar_nontriv = pres.count, pres.nontrivial
        planar_method = pres.method
        planar_constraints = int(sum(map(len, polygons)) - 3 * len(polygons))
        ambiguous = bool(res.ambiguous or pres.ambiguous)
    else:
        planar_iso, planar_nontriv, planar_method = res.count, res.nontrivial, res.method
        planar_constraints = 0
        ambiguous = res.ambiguous
    return {
        "vertices": nv,
        "edges": int(len(bars_arr)),
        "faces": len(faces),
        "triangles": int(len(tris)),
        "boundary_vertices": int(topo["boundary_vertices"]),
        "interior_vertices": int(topo["interior_vertices"]),
        "boundary_edges": int(topo["boundary_edges"]),
        "interior_edges": int(topo["interior_edges"]),
        "components": int(topo["components"]),
        "holes": topo["holes"],
        "euler_characteristic": int(topo["euler_characteristic"]),
        "flat": bool(res.flat),
        "isometries": int(res.count),
        "rigid": int(res.rigid),
        "nontrivial": int(res.nontrivial),
        "predicted": int(predicted),
        "predicted_generic": int(gen) if theory else None,
        "predicted_flat": int(flat_pred) if theory else None,
        "planar_faces_isometries": int(planar_iso),
        "planar_faces_nontrivial": int(planar_nontriv),
        "planar_constraints": planar_constraints,
        "added_diagonals": len(added),
        "locally_flat_interior_vertices": int(local_flat),
        "tolerance": float(res.tolerance),
        "margin": float(res.margin),
        "ambiguous": ambiguous,
        "method": res.method,
        "planar_faces_method": planar_method,
        "theory_applies": theory,
        "notes": notes,
    }
