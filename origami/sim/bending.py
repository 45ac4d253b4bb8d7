"""Bending blocks of a flex edge that are force-free at their rest configuration.

MuJoCo's bending of a ``dim=2`` flex acts on every interior edge through its stencil
``X = (x0, x1, x2, x3)`` (the edge's two vertices, then the two flap vertices, in the order
of ``flex_edge`` and ``flex_edgeflap``) with 17 coefficients: a symmetric 4 x 4 matrix ``K``
(entries 0..15, applied to each coordinate) and a factor ``b`` (entry 16) on the signed
volume ``V(X) = (x1 - x0) . ((x2 - x0) x (x3 - x0))``.  The force on the stencil is
``-(K X + b grad V(X))``, the gradient of the energy

    ``E(X) = X' K X / 2 + b V(X)``.

Choosing ``K`` as a sum of pair terms ``K = sum_ab w_ab (e_a - e_b)(e_a - e_b)'`` over the six
vertex pairs makes ``E = sum_ab w_ab |x_a - x_b|^2 / 2 + b V``: a function of the six pair
distances and the signed volume only, so it is invariant under translations and rotations.

Force-free at rest
    The force at a rest stencil ``X0`` vanishes iff ``sum_ab w_ab g_ab(X0) + b grad V(X0) = 0``
    with ``g_ab`` the gradient of ``|x_a - x_b|^2 / 2``: twelve equations in the seven
    unknowns ``(w, b)``.  All seven columns are self-equilibrated loads (zero net force and
    torque), which span six dimensions, and for a non-degenerate stencil the six pair
    columns are independent (a tetrahedron is a rigid truss; a flat stencil has one
    self-stress, and then ``b = 0``).  The solution is therefore one null vector
    (:func:`force_free_blocks`), found by a batched SVD.
Scaled to the hinge stiffness ``k``
    Turning flap ``x3`` rigidly about the edge by ``phi`` moves it with ``x3' = u x p3`` and
    ``x3'' = -p3`` (``u`` the unit edge, ``p3`` the flap's offset perpendicular to it, of
    length the flap height ``h3``).  At a force-free rest the gradient term drops, ``V`` is
    linear in ``x3``, and ``d2E/dphi2 = (w03 + w13 + w23) h3^2``; the null vector is scaled to
    make this ``k``.  Along rigid folding only ``|x2 - x3|^2 = P + 2 h2 h3 cos(theta)`` and
    ``V = L h2 h3 sin(theta)`` vary (``theta`` the dihedral measured from flat), so the energy
    is exactly ``k (1 - cos(theta - theta0))`` plus a constant: a torsional spring of
    stiffness ``k`` and rest angle ``theta0`` with no in-plane force at its rest.

This generalises MuJoCo's own block of a flat compile, ``K = D / (A1 + A2) c c'`` with ``c``
the cotangent weights (the flat stencil's self-stress; ``b = 0``), to any rest angle.  The
blocks MuJoCo compiles for a folded reference (and the earlier
``(k / L^2) c c' cos(theta0)``, ``-k sin(theta0) / (L h1 h2)`` blocks of this package) give
zero hinge torque at rest but in-plane forces that the edge constraints had to cancel every
step (``docs`` of ``benchmarks/bench_sim.py``).

Panel edges of an elastic sheet (``material.in_plane = "elastic"``) are hinges too, of
stiffness ``D* |e|^2 / (A1 + A2)``: which plate such a sheet is, and why ``D*`` is ``D``
scaled by :func:`origami.sim.plate_bending.plate_rigidity_factor`, is in
:mod:`origami.sim.plate_bending`.

Examples
--------
A fold of stiffness 2 resting at 90 degrees exerts no force there:

>>> x = np.array([[[0., 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, 0, 1]]])
>>> blk = force_free_blocks(x, np.array([2.0]))
>>> float(np.abs(stencil_forces(x, blk)).max()) < 1e-12
True
>>> round(float(hinge_stiffness(x, blk)[0]), 9)
2.0
"""

from __future__ import annotations

import math

import numpy as np

from origami.errors import SceneError
from origami.pattern.geometry import fold_angles
from origami.sim.scene import Scene
from origami.sim.sheet import SheetMesh
from origami.tolerances import DEGENERACY_RTOL

__all__ = [
    "PAIRS",
    "cotangent_weights",
    "flat_bending_block",
    "fold_bending_block",
    "fold_rest_angles",
    "fold_stiffness",
    "force_free_blocks",
    "hinge_stiffness",
    "rest_stencils",
    "sheet_stencils",
    "stencil_energy",
    "stencil_forces",
]

#: The six vertex pairs of a stencil, in the order of the pair weights.
PAIRS = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))
_PA = np.array([p[0] for p in PAIRS])
_PB = np.array([p[1] for p in PAIRS])


def _grad_volume(x: np.ndarray) -> np.ndarray:
    """(N, 4, 3) gradient of the signed volume of stencils ``x`` (N, 4, 3)."""
    e0, e1, e2 = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0], x[:, 3] - x[:, 0]
    g = np.empty_like(x)
    g[:, 1] = np.cross(e1, e2)
    g[:, 2] = np.cross(e2, e0)
    g[:, 3] = np.cross(e0, e1)
    g[:, 0] = -(g[:, 1] + g[:, 2] + g[:, 3])
    return g


def _volume(x: np.ndarray) -> np.ndarray:
    e0, e1, e2 = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0], x[:, 3] - x[:, 0]
    return np.einsum("ni,ni->n", e0, np.cross(e1, e2))


def _pair_columns(x: np.ndarray) -> np.ndarray:
    """(N, 12, 6): gradient of ``|x_a - x_b|^2 / 2`` for every pair, flattened."""
    n = len(x)
    cols = np.zeros((n, 4, 3, 6))
    d = x[:, _PA] - x[:, _PB]  # (N, 6, 3)
    for j, (a, b) in enumerate(PAIRS):
        cols[:, a, :, j] += d[:, j]
        cols[:, b, :, j] -= d[:, j]
    return cols.reshape(n, 12, 6)


def _k_matrix(w: np.ndarray) -> np.ndarray:
    """(N, 4, 4) ``sum_ab w_ab (e_a - e_b)(e_a - e_b)'`` of pair weights (N, 6)."""
    k = np.zeros((len(w), 4, 4))
    for j, (a, b) in enumerate(PAIRS):
        k[:, a, a] += w[:, j]
        k[:, b, b] += w[:, j]
        k[:, a, b] -= w[:, j]
        k[:, b, a] -= w[:, j]
    return k


def _flap_heights(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    e = x[:, 1] - x[:, 0]
    length = np.linalg.norm(e, axis=1)
    h2 = np.linalg.norm(np.cross(e, x[:, 2] - x[:, 0]), axis=1) / length
    h3 = np.linalg.norm(np.cross(e, x[:, 3] - x[:, 0]), axis=1) / length
    return length, h2, h3


def force_free_blocks(stencils: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Bending coefficients (N, 17) force-free at the rest stencils, of hinge stiffness ``k``.

    Parameters
    ----------
    stencils : (N, 4, 3) float
        Rest positions ``[x0, x1, flap0, flap1]`` of each stencil (MuJoCo's vertex order).
    k : (N,) float
        Hinge stiffness (N m/rad) of each stencil; 0 gives an all-zero block (a free hinge).

    Returns
    -------
    (N, 17) float
        ``K`` (16 entries, row-major) and ``b``.  See the module docstring for the
        derivation.

    Raises
    ------
    SceneError
        For a degenerate stencil (a flap on the edge line, or a null space that is not
        one-dimensional), naming the stencil.

    Examples
    --------
    A flat stencil reproduces MuJoCo's flat block ``k / L^2 c c'``:

    >>> x = np.array([[[0., 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0]]])
    >>> blk = force_free_blocks(x, np.array([2.0]))
    >>> bool(np.allclose(blk[0], flat_bending_block(x[0], 2.0), atol=1e-12))
    True
    """
    x = np.asarray(stencils, dtype=float).reshape(-1, 4, 3)
    kk = np.asarray(k, dtype=float).reshape(-1)
    out = np.zeros((len(x), 17))
    live = np.flatnonzero(kk != 0)
    if not len(live):
        return out
    xs = x[live]
    length, h2, h3 = _flap_heights(xs)
    scale = np.maximum(length, np.max(np.abs(xs - xs[:, :1]), axis=(1, 2)))
    bad = (h2 <= DEGENERACY_RTOL * scale) | (h3 <= DEGENERACY_RTOL * scale)
    if bad.any():
        raise SceneError(f"bending stencil {int(live[np.argmax(bad)])} is degenerate (a flap "
                         "vertex lies on the edge line)", key="pattern.mesh")
    # normalised stencils: unit edge length, origin at x0 (the null vector is scale-free)
    y = (xs - xs[:, :1]) / length[:, None, None]
    a = np.concatenate([_pair_columns(y), _grad_volume(y).reshape(-1, 12, 1)], axis=2)
    _, sv, vt = np.linalg.svd(a)
    null = vt[:, -1, :]
    if (sv[:, -2] < 1e3 * DEGENERACY_RTOL * sv[:, 0]).any():
        i = int(np.argmax(sv[:, -2] < 1e3 * DEGENERACY_RTOL * sv[:, 0]))
        raise SceneError(f"bending stencil {int(live[i])} has no unique force-free block",
                         key="pattern.mesh")
    # back to the physical scale: w (N/m) x L^2 of y-units, b x L^3; force balance needs
    # w L : b L^2 = w_y : b_y, i.e. w = c w_y and b = c b_y / L
    w = null[:, :6]
    b = null[:, 6] / length
    stiff = (w[:, 2] + w[:, 4] + w[:, 5]) * h3**2
    if (np.abs(stiff) <= DEGENERACY_RTOL * np.abs(w).max(axis=1) * h3**2).any():
        i = int(np.argmax(np.abs(stiff) <= DEGENERACY_RTOL * np.abs(w).max(axis=1) * h3**2))
        raise SceneError(f"bending stencil {int(live[i])} has no hinge stiffness",
                         key="pattern.mesh")
    c = kk[live] / stiff
    out[live, :16] = _k_matrix(w * c[:, None]).reshape(-1, 16)
    out[live, 16] = b * c
    return out


def stencil_energy(stencils: np.ndarray, blocks: np.ndarray) -> np.ndarray:
    """(N,) energy ``X' K X / 2 + b V(X)`` of stencils (N, 4, 3) under blocks (N, 17)."""
    x = np.asarray(stencils, dtype=float).reshape(-1, 4, 3)
    blk = np.asarray(blocks, dtype=float).reshape(-1, 17)
    k = blk[:, :16].reshape(-1, 4, 4)
    return 0.5 * np.einsum("nic,nij,njc->n", x, k, x) + blk[:, 16] * _volume(x)


def stencil_forces(stencils: np.ndarray, blocks: np.ndarray) -> np.ndarray:
    """(N, 4, 3) force ``-(K X + b grad V)`` MuJoCo applies to each stencil vertex."""
    x = np.asarray(stencils, dtype=float).reshape(-1, 4, 3)
    blk = np.asarray(blocks, dtype=float).reshape(-1, 17)
    k = blk[:, :16].reshape(-1, 4, 4)
    return -(np.einsum("nij,njc->nic", k, x) + blk[:, 16, None, None] * _grad_volume(x))


def hinge_stiffness(stencils: np.ndarray, blocks: np.ndarray, flap: int = 3) -> np.ndarray:
    """(N,) ``d2E/dphi2`` of turning one flap (2 or 3) rigidly about the edge, at the stencil.

    Exact at a force-free stencil: ``(w_0f + w_1f + w_23) h_f^2`` (see the module docstring).
    """
    x = np.asarray(stencils, dtype=float).reshape(-1, 4, 3)
    k = np.asarray(blocks, dtype=float).reshape(-1, 17)[:, :16].reshape(-1, 4, 4)
    _, h2, h3 = _flap_heights(x)
    return k[:, flap, flap] * (h3 if flap == 3 else h2) ** 2


def _rotate_flap(x: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Stencils with flap ``x3`` turned by ``phi`` (N,) about the edge ``x0 -> x1``."""
    u = x[:, 1] - x[:, 0]
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    r = x[:, 3] - x[:, 0]
    par = np.einsum("ni,ni->n", r, u)[:, None] * u
    perp = r - par
    c, s = np.cos(phi)[:, None], np.sin(phi)[:, None]
    out = x.copy()
    out[:, 3] = x[:, 0] + par + c * perp + s * np.cross(u, perp)
    return out


def _stencil_angles(x: np.ndarray, left_has_flap0: np.ndarray) -> np.ndarray:
    """Valley-positive fold angles of stencils, with the package's one signed-angle formula.

    ``left_has_flap0`` (N,) bool: the triangle ``(x0, x1, flap0)`` has ``x0 -> x1`` in its
    counter-clockwise order (else ``(x1, x0, flap0)`` is CCW).
    """
    n = len(x)
    base = 4 * np.arange(n)
    t0 = np.where(left_has_flap0[:, None], np.array([0, 1, 2]), np.array([1, 0, 2]))
    t1 = np.where(left_has_flap0[:, None], np.array([1, 0, 3]), np.array([0, 1, 3]))
    tris = np.concatenate([t0 + base[:, None], t1 + base[:, None]])
    edges = np.column_stack([base, base + 1])
    pairs = np.where(left_has_flap0[:, None], np.column_stack([np.arange(n), np.arange(n) + n]),
                     np.column_stack([np.arange(n) + n, np.arange(n)]))
    return fold_angles(x.reshape(-1, 3), tris, edges, pairs)


def rest_stencils(stencils: np.ndarray, left_has_flap0: np.ndarray,
                  rest: np.ndarray) -> np.ndarray:
    """The stencils (N, 4, 3) with flap ``x3`` turned about the edge to fold angle ``rest``.

    Parameters
    ----------
    stencils : (N, 4, 3) float
        Current (start) stencils.
    left_has_flap0 : (N,) bool
        Orientation, see :func:`_stencil_angles`.
    rest : (N,) float
        Target fold angles, radians, valley positive (the package's sign convention,
        :func:`origami.pattern.geometry.fold_angles`).

    Examples
    --------
    >>> x = np.array([[[0., 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0]]])
    >>> y = rest_stencils(x, np.array([True]), np.array([math.pi / 2]))
    >>> np.degrees(_stencil_angles(y, np.array([True]))).round(9).tolist()
    [90.0]
    """
    x = np.asarray(stencils, dtype=float).reshape(-1, 4, 3)
    side = np.asarray(left_has_flap0, dtype=bool).reshape(-1)
    target = np.asarray(rest, dtype=float).reshape(-1)
    now = _stencil_angles(x, side)
    delta = np.angle(np.exp(1j * (target - now)))
    # which way a positive turn of flap x3 moves the valley-positive angle
    probe = _stencil_angles(_rotate_flap(x, np.full(len(x), 1e-3)), side)
    sense = np.where(np.angle(np.exp(1j * (probe - now))) >= 0, 1.0, -1.0)
    return _rotate_flap(x, sense * delta)


def cotangent_weights(p: np.ndarray, v) -> np.ndarray:
    """Cotangent weights ``c`` (4,) of a bending stencil ``[v0, v1, flap0, flap1]`` of ``p``."""
    p = np.asarray(p, dtype=float)

    def cot(a, b, c):
        e1, e2 = p[b] - p[a], p[c] - p[a]
        return float(e1 @ e2 / np.linalg.norm(np.cross(e1, e2)))

    a01, a02 = cot(v[0], v[1], v[2]), cot(v[0], v[3], v[1])
    a03, a04 = cot(v[1], v[2], v[0]), cot(v[1], v[0], v[3])
    return np.array([a03 + a04, a01 + a02, -(a01 + a03), -(a02 + a04)])


def flat_bending_block(stencil: np.ndarray, k: float) -> np.ndarray:
    """MuJoCo's block of a flat stencil (4, 3) scaled to hinge stiffness ``k``: ``k/L^2 c c'``.

    An independent reference for :func:`force_free_blocks` at flat rest.
    """
    x = np.asarray(stencil, dtype=float)
    c = cotangent_weights(x, [0, 1, 2, 3])
    length = float(np.linalg.norm(x[1] - x[0]))
    out = np.zeros(17)
    out[:16] = (k / length**2) * np.outer(c, c).ravel()
    return out


def fold_bending_block(ref: np.ndarray, stencil, k: float, theta0: float, sign: int):
    """Force-free bending coefficients (17,) of one fold edge as a torsional spring.

    Parameters
    ----------
    ref : (V, 3) float
        Flat (reference) vertex coordinates (only the stencil's are used).
    stencil : (4,) int
        ``[v0, v1, flap0, flap1]`` in MuJoCo's order (``flex_edge`` then ``flex_edgeflap``).
    k : float
        Hinge stiffness, N m/rad: the energy is ``k (1 - cos(theta - theta0))``.
    theta0 : float
        Rest fold angle, radians, valley positive.
    sign : {+1, -1}
        +1 when the triangle of ``flap0`` has the directed edge ``v0 -> v1``
        counter-clockwise.

    Returns
    -------
    (17,) float
        The block of :func:`force_free_blocks` at the stencil folded to ``theta0`` (the
        energy depends only on distances and the signed volume, so any rigid placement of
        the rest stencil gives the same block).

    Examples
    --------
    >>> ref = np.array([[0., 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0]])
    >>> b = fold_bending_block(ref, [0, 1, 2, 3], 2.0, 0.0, 1)
    >>> round(float(b[:16].reshape(4, 4)[3, 3]), 12), abs(float(b[16])) < 1e-15
    (2.0, True)
    """
    x = np.asarray(ref, dtype=float)[[int(i) for i in stencil]][None]
    rest = rest_stencils(x, np.array([sign > 0]), np.array([float(theta0)]))
    return force_free_blocks(rest, np.array([float(k)]))[0]


# ----------------------------------------------------------------------------- scene level
def fold_stiffness(scene: Scene, mesh: SheetMesh) -> np.ndarray:
    """Torsional stiffness (N m/rad) of every fold edge of the mesh (``mesh.fold_edges``).

    The fold model gives the stiffness of a whole pattern edge; a piece of an edge split by
    refinement gets its share ``k |piece| / |edge|`` (so the pieces sum to the edge's k, and
    the continuum model ``k = kappa L / (4 w)`` is unchanged).

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> from origami.sim.sheet import scene_mesh
    >>> s = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...                 "folds": {"default": {"model": "spring", "stiffness": 0.5}}})
    >>> fold_stiffness(s, scene_mesh(s)).tolist()
    [0.5]
    """
    x = mesh.pattern.vertices_coords
    ev = mesh.pattern.edges_vertices[mesh.fold_edges]
    length = np.linalg.norm(x[ev[:, 1]] - x[ev[:, 0]], axis=1)
    src = mesh.source_edge[mesh.fold_edges]
    x0, ev0 = scene.pattern.vertices_coords, scene.pattern.edges_vertices
    out = np.empty(len(ev))
    added = src < 0
    out[added] = [scene.folds.edge_stiffness(float(le), scene.material) for le in length[added]]
    if (~added).any():
        uniq, inv = np.unique(src[~added], return_inverse=True)
        whole = np.linalg.norm(x0[ev0[uniq, 1]] - x0[ev0[uniq, 0]], axis=1)
        per_whole = np.array([scene.fold_spec(int(e)).edge_stiffness(float(w), scene.material)
                              / w for e, w in zip(uniq, whole, strict=True)])
        out[~added] = per_whole[inv] * length[~added]
    return out


def fold_rest_angles(scene: Scene, mesh: SheetMesh, start_angles: np.ndarray) -> np.ndarray:
    """Rest angle (rad) of every fold edge: the fold model's ``rest_angle`` or the start's."""
    src = mesh.source_edge[mesh.fold_edges]
    out = np.asarray(start_angles, dtype=float).copy()
    for i, e in enumerate(src):
        spec = scene.fold_spec(int(e)) if e >= 0 else scene.folds
        if spec.rest_angle is not None:
            out[i] = math.radians(spec.rest_angle)
    return out


def sheet_stencils(mesh: SheetMesh, flex_edges: np.ndarray, flex_flaps: np.ndarray,
                   local_to_vertex: np.ndarray):
    """Map a flex's interior edges to mesh edges and orientations.

    Parameters
    ----------
    mesh : SheetMesh
    flex_edges, flex_flaps : (K, 2) int
        ``m.flex_edge`` and ``m.flex_edgeflap`` of one flex (local vertex indices).
    local_to_vertex : (n,) int
        Sheet vertex of each local flex vertex.

    Returns
    -------
    interior : (J,) int
        Positions (into the flex's edges) of the interior edges.
    stencil : (J, 4) int
        Sheet vertices ``[v0, v1, flap0, flap1]``.
    edge : (J,) int
        Mesh edge of each (index into ``mesh.pattern.edges_vertices``).
    left_has_flap0 : (J,) bool
        The triangle ``(v0, v1, flap0)`` lists ``v0 -> v1`` counter-clockwise.

    A dictionary from sorted vertex pairs to edges (sorted keys and a binary search): linear
    in the size of the mesh, no scan over triangles per edge.
    """
    interior = np.flatnonzero(flex_flaps[:, 1] >= 0)
    loc = local_to_vertex
    st = np.column_stack([loc[flex_edges[interior, 0]], loc[flex_edges[interior, 1]],
                          loc[flex_flaps[interior, 0]], loc[flex_flaps[interior, 1]]])
    ev = mesh.pattern.edges_vertices
    nv = int(max(ev.max(initial=0), st.max(initial=0))) + 1
    keys = np.minimum(ev[:, 0], ev[:, 1]) * nv + np.maximum(ev[:, 0], ev[:, 1])
    order = np.argsort(keys)
    want = np.minimum(st[:, 0], st[:, 1]) * nv + np.maximum(st[:, 0], st[:, 1])
    pos = np.clip(np.searchsorted(keys[order], want), 0, len(order) - 1)
    if not (keys[order][pos] == want).all():
        raise SceneError("internal: a flex edge is not an edge of the sheet mesh")
    edge = order[pos]
    # the left triangle of the mesh edge a -> b (edge_triangle_pairs) holds a -> b in CCW
    # order; flap0 lies in it iff (v0, v1) runs the mesh edge's way and flap0 is in left
    left = mesh.triangles[mesh.pairs[edge, 0]]
    flap0_in_left = (left == st[:, 2:3]).any(axis=1)
    same_way = ev[edge, 0] == st[:, 0]
    return interior, st, edge, flap0_in_left == same_way
