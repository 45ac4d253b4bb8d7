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
    One flex over the whole sheet.  After compiling, the 17 bending coefficients of every fold
    edge (``m.flex_bending``) are replaced by the fold's model: zero for a free hinge, or a
    torsional spring of stiffness ``k`` and rest angle ``theta0``.  MuJoCo's bending of an edge
    acts, for rigid faces, as the torque ``-k_e sin(theta - theta0)`` with
    ``k_e = D |e|^2 / (A1 + A2)``; its coefficients are ``Khat cos(theta0)`` (16 entries) and
    ``-ghat sin(theta0)`` (entry 16) with, in the flat state, ``Khat = D/(A1+A2) c c^T`` (``c``
    the cotangent weights of the edge's four vertices) and ``ghat = D |e| / ((A1+A2) h1 h2)``
    (``h1, h2`` the heights of the two flap vertices over the edge).  A fold edge of target
    stiffness ``k`` therefore gets ``(k / |e|^2) c c^T cos(theta0)`` and
    ``-(k / (|e| h1 h2)) sin(theta0)`` (tested against MuJoCo's own coefficients of folded
    compiles).  These edits are not expressible in MJCF (see :func:`mjcf_exact`).
``per_face``
    The seed paper's layout: one flex per face of the crease pattern, the faces sharing the
    vertex bodies along the folds, so a fold is a free hinge by construction.  A spring fold
    is an extra two-triangle flex over the fold (no contact, no mass, no edge constraint)
    whose Young's modulus gives it the bending stiffness ``k``; its rest angle is the start
    shape's fold angle (another rest angle is set by editing its coefficients as above).

Derived solver parameters (:func:`derive_options`)
--------------------------------------------------
* Integrator (``sim.integrator``): ``discrete`` by default (MuJoCo 4 integrates flex
  elasticity implicitly only in it; measured stable for E = 1e6..1e12 Pa, vertex masses
  1e-6..1e-2 kg, dt up to 0.1 s).  ``euler`` and ``rk4`` integrate the face bending
  explicitly (both run flex elasticity in MuJoCo 4.0.1; only ``implicit``/``implicitfast``
  reject it at run time, so the scene refuses those two).
* Timestep: the fast dynamics the user asked for must be resolved.  With ``m_a`` the mass an
  actuator moves (the moving mass of the sheet and free objects divided among the
  actuators; the edge constraints make a driven vertex carry its faces), the angular
  frequencies are ``sqrt(kp/m_a)`` for position servos, ``kv/m_a`` for velocity servos and
  ``sqrt(k / (m h^2))`` for fold springs (``m`` and ``h`` the mass and height over the
  fold of each moving flap vertex of the *unrefined* triangulation, ``k`` the pattern edge's
  stiffness: :func:`_fold_omegas`).  On a refined mesh the rule used to take the flap
  vertices next to the fold, light and at small ``h``, as if each swung alone: a refined
  Miura got a 100x smaller step (250000 steps of 2 us for 0.5 s, 650 s wall, now 2500 steps
  of 0.2 ms, 3.5 s).  Such a vertex cannot move without bending its face (a mode the discrete
  integrator is stable for).  (A face's whole moment of inertia about the fold would give an
  up to 4x larger step, measured too coarse: 0.10 instead of 0.004 degree error on the
  E = 1e12 Miura extreme case.)  Contacts need no extra rule: the 2 ms cap keeps MuJoCo's
  default contact time constant (0.02 s) at 10 steps or more.
  ``dt = min(2e-3 s, 0.25 / omega_servo, 0.05 / omega_fold, duration / 50)``, rounded down to
  1, 2 or 5 x 10^n.  The servos are critically damped, so resolving their time scale is
  enough; an oscillating fold spring is damped numerically by the ``discrete`` integrator by
  about ``pi omega dt`` of its amplitude per period (measured in
  ``benchmarks/bench_layout.py``: 6.7 % at omega dt = 0.022), hence the finer step; set
  ``sim.timestep`` for less damping.  With ``discrete`` face bending is not resolved (it is
  stable for it, so the faces' stiffness does not shrink the step).  The explicit
  integrators must resolve it: ``dt <= 0.5 c / omega_max`` with ``c`` the integrator's
  stability limit for an undamped oscillator (semi-implicit Euler 2, RK4 2 sqrt(2)) and
  ``omega_max`` a Gershgorin bound on the stiffest bending mode (see
  :func:`_stiffness_omega`).  Measured on a 3 x 3 Miura at face rigidity 1000: Euler stable
  at 4x its derived step and unstable at 16x, RK4 unstable at 4x.
* Edge-length constraints: a critically damped ``solref = [tau, 1]`` with a time constant
  that depends on the integrator (:data:`EDGE_TIMECONST`).  MuJoCo treats the constraint as
  a spring-damper of reference acceleration ``-b v - k r`` with ``b = 2 / tau`` (at damping
  ratio 1) and ``k = 1 / tau^2``.  The ``discrete`` integrator takes the constraint force
  implicitly, so any ``tau`` is stable and a short one holds the edges best: ``tau = dt / 2``
  with MuJoCo's ``refsafe`` clamp (``tau >= 2 dt``) disabled; measured over four scenes and
  dt = 2 ms and 10 ms, ``dt / 2`` gives 3-10x less strain than ``2 dt`` (e.g. a falling free
  crease at dt = 2 ms: 1.1e-2 -> 2.1e-3; the main scene: 1.6e-2 -> 1.6e-3).  ``euler`` and
  ``rk4`` step the velocity with the damping term explicitly, and the damper alone is
  stable only for ``b dt < 2`` i.e. ``tau > dt``, with the stiffness and the constraint
  impedance eating the margin: ``tau = 2 dt`` (MuJoCo's own ``refsafe`` minimum, clamp kept
  on).  Measured on a servo-driven degree-4 vertex with ``euler``: ``tau = dt / 2`` and
  ``tau = dt`` diverge within 4-65 steps at every dt from 1e-5 to 1e-2 s, ``tau = 2 dt`` is
  stable up to dt = 2 ms; ``rk4`` with ``2 dt`` is stable up to 10 ms there.
* Contacts: ``solref = [max(0.02, 2 dt), 1]``.
* A position servo without ``kv`` gets the critical damping ``kv = 2 sqrt(kp m_a)`` of the mass
  ``m_a`` it moves (the moving mass of the sheet and free objects divided among the
  actuators).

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
import math

import mujoco
import numpy as np

from origami.errors import KinematicsError, PatternError, SceneError
from origami.pattern.geometry import edge_triangle_pairs, fold_angles
from origami.pattern.mesh import triangulate
from origami.pattern.model import CreasePattern
from origami.sim.measure import check_start_shape
from origami.sim.scene import FoldSpec, Scene

__all__ = [
    "BuiltModel",
    "SheetMesh",
    "build_model",
    "build_spec",
    "derive_options",
    "fold_bending_block",
    "mjcf_exact",
    "start_positions",
    "triangulate_sheet",
    "vertex_inertias",
    "vertex_masses",
]

#: Edge assignments that are folds (hinges); F and J edges are inside faces.
FOLD_LETTERS = ("M", "V", "U")
_SHEET_BITS = (2, 1)
_GROUND_BITS = (1, 2)
_OBJECT_BITS = (1, 3)


# ----------------------------------------------------------------------------- mesh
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
            tcp.vertices_coords[: cp.num_vertices], cp.vertices_coords, atol=1e-12 * max(
                cp.scale, 1e-300)):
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
    fold |= cross_face & ~np.isin(tcp.edges_assignment, ("B", "C"))
    panel = interior & ~fold
    # source edges of the original pattern (by vertex pair)
    if "origami:edges_parent" in tcp.metadata:
        src = np.asarray(tcp.metadata["origami:edges_parent"], dtype=np.int64)
    else:
        lookup = {tuple(sorted(e)): i for i, e in enumerate(cp.edges_vertices.tolist())}
        src = np.array([lookup.get(tuple(sorted(e)), -1)
                        for e in tcp.edges_vertices.tolist()], dtype=np.int64)
    return SheetMesh(pattern=tcp, triangles=tri, triangle_face=parent, pairs=pairs,
                     fold_edges=np.flatnonzero(fold), panel_edges=np.flatnonzero(panel),
                     source_edge=src)


def _scene_mesh(scene: Scene) -> SheetMesh:
    return triangulate_sheet(scene.pattern, **scene.pattern_source.mesh)


# ----------------------------------------------------------------------------- shape, mass
def _euler_matrix(euler_deg) -> np.ndarray:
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
    r = _euler_matrix(scene.shape.euler)
    return x @ r.T + np.asarray(scene.shape.offset, dtype=float)


def _kabsch(ref: np.ndarray, cur: np.ndarray):
    """Rotation r and translation t minimising |ref @ r.T + t - cur|."""
    cr, cc = ref.mean(axis=0), cur.mean(axis=0)
    u, _, vt = np.linalg.svd((ref - cr).T @ (cur - cc))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return r, cc - cr @ r.T


def _extend_start(scene: Scene, mesh: SheetMesh, x: np.ndarray) -> np.ndarray:
    """Start positions of refinement vertices: moved rigidly with their face."""
    nv0, nv = scene.pattern.num_vertices, mesh.pattern.num_vertices
    if nv == nv0:
        return x
    ref = mesh.pattern.vertices_coords
    out = np.vstack([x, ref[nv0:]])
    owner = np.full(nv, -1)
    for t, f in zip(mesh.triangles, mesh.triangle_face, strict=True):
        owner[t] = np.where(owner[t] < 0, f, owner[t])
    for f, face in enumerate(scene.pattern.faces_vertices):
        extra = np.flatnonzero(owner[nv0:] == f) + nv0
        if len(extra):
            r, t = _kabsch(ref[list(face)], x[list(face)])
            out[extra] = ref[extra] @ r.T + t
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


# ----------------------------------------------------------------------------- bending
def _cot(p: np.ndarray, a: int, b: int, c: int) -> float:
    e1, e2 = p[b] - p[a], p[c] - p[a]
    return float(e1 @ e2 / np.linalg.norm(np.cross(e1, e2)))


def fold_bending_block(ref: np.ndarray, stencil, k: float, theta0: float, sign: int):
    """MuJoCo bending coefficients (17,) of a fold edge as a torsional spring.

    Parameters
    ----------
    ref : (V, 3) float
        Flat (reference) vertex coordinates of the flex (only the stencil's are used).
    stencil : (4,) int
        ``[v0, v1, flap0, flap1]`` in MuJoCo's order (``flex_edge`` then ``flex_edgeflap``).
    k : float
        Torsional stiffness, N m/rad, of the spring ``E = k (theta - theta0)^2 / 2``.
    theta0 : float
        Rest fold angle, radians, valley positive.
    sign : {+1, -1}
        +1 when the triangle of ``flap0`` has the directed edge ``v0 -> v1``
        counter-clockwise (then MuJoCo's dihedral has the valley-positive sign).

    Returns
    -------
    (17,) float

    Examples
    --------
    >>> ref = np.array([[0., 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0]])
    >>> b = fold_bending_block(ref, [0, 1, 2, 3], 2.0, 0.0, 1)
    >>> round(float(b[:16].reshape(4, 4)[3, 3]), 12), float(b[16])
    (2.0, -0.0)
    """
    v = [int(i) for i in stencil]
    p = np.asarray(ref, dtype=float)
    c = _cot_c(p, v)
    e = p[v[1]] - p[v[0]]
    length = float(np.linalg.norm(e))
    h1 = float(np.linalg.norm(np.cross(e, p[v[2]] - p[v[0]]))) / length
    h2 = float(np.linalg.norm(np.cross(e, p[v[3]] - p[v[0]]))) / length
    out = np.empty(17)
    out[:16] = (k / length**2) * np.outer(c, c).ravel() * math.cos(theta0)
    out[16] = -(k / (length * h1 * h2)) * math.sin(sign * theta0)
    return out


def _stencils(m: mujoco.MjModel, f: int):
    """(edge index in flex, [v0, v1, flap0, flap1] local) for the flex's interior edges."""
    adr, num = int(m.flex_edgeadr[f]), int(m.flex_edgenum[f])
    edges = m.flex_edge[adr: adr + num]
    flaps = m.flex_edgeflap[adr: adr + num]
    return edges, flaps, adr


def _flap_sign(tri_local: np.ndarray, v0: int, v1: int, flap0: int) -> int:
    """+1 if the triangle (v0, v1, flap0) lists v0 -> v1 in its CCW order."""
    for t in tri_local:
        s = set(t.tolist())
        if s == {v0, v1, flap0}:
            t = t.tolist()
            i = t.index(v0)
            return 1 if t[(i + 1) % 3] == v1 else -1
    raise SceneError(f"internal: no triangle ({v0}, {v1}, {flap0}) in the flex")


# ----------------------------------------------------------------------------- options
def _round_down_125(x: float) -> float:
    e = math.floor(math.log10(x))
    for mant in (5.0, 2.0, 1.0):
        if mant * 10**e <= x * (1 + 1e-12):
            return mant * 10**e
    return 10 ** (e - 1) * 5.0


#: Edge-constraint time constant, in timesteps, per integrator (see the module docstring).
EDGE_TIMECONST = {"discrete": 0.5, "euler": 2.0, "rk4": 2.0}
#: Largest omega * dt of an undamped oscillator the explicit integrators keep stable
#: (semi-implicit Euler: 2; classical RK4: 2 sqrt(2)), before the safety factor 0.5.
_EXPLICIT_LIMIT = {"euler": 2.0, "rk4": 2.0 * math.sqrt(2.0)}


def _fold_omegas(scene: Scene, mesh: SheetMesh, masses: np.ndarray, moving: np.ndarray,
                 k_edges: np.ndarray) -> float:
    """Fastest fold-spring angular frequency, rad/s (0 without springs).

    ``sqrt(k / (m h^2))`` for each fold edge and each flap vertex (mass ``m``, height ``h``
    over the edge) of the *unrefined* triangulation of the pattern, ``k`` the whole pattern
    edge's stiffness.  Refinement changes neither the fold stiffness nor the faces'
    inertia, so the rule is evaluated on the coarse mesh: on the refined one the flap
    vertices next to a fold are light and at small ``h`` and gave a step 10-100x smaller,
    although such a vertex cannot move without bending its face (a face-bending mode the
    discrete integrator is stable for).  ``mesh``, ``masses`` and ``k_edges`` are used as
    they are when the mesh is unrefined.
    """
    if mesh.pattern.num_vertices != scene.pattern.num_vertices or len(mesh.fold_edges) != len(
            np.unique(mesh.source_edge[mesh.fold_edges])):
        mesh = triangulate_sheet(scene.pattern)
        masses = vertex_masses(mesh, scene.material.density, scene.material.thickness)
        moving = moving[: scene.pattern.num_vertices]
        k_edges = _fold_stiffness(scene, mesh)
    x = mesh.pattern.vertices_coords
    best = 0.0
    for i, e in enumerate(mesh.fold_edges):
        k = float(k_edges[i])
        if k <= 0:
            continue
        a, b = mesh.pattern.edges_vertices[e]
        length = float(np.linalg.norm(x[b] - x[a]))
        for t in mesh.pairs[e]:
            opp = [v for v in mesh.triangles[t] if v not in (a, b)][0]
            if not moving[opp]:
                continue
            h = float(np.linalg.norm(np.cross(x[b] - x[a], x[opp] - x[a]))) / length
            best = max(best, math.sqrt(k / (float(masses[opp]) * h**2)))
    return best


def _stiffness_omega(scene: Scene, mesh: SheetMesh, masses: np.ndarray, moving: np.ndarray,
                     k_edges: np.ndarray) -> float:
    """Upper bound (Gershgorin) on the angular frequency of face bending + fold springs.

    Each interior edge's bending acts on its four stencil vertices with the stiffness matrix
    ``kappa c c^T`` (``c`` the cotangent weights, ``kappa = D_face / (A1 + A2)`` for a panel
    edge, ``k / |e|^2`` for a fold spring; see :func:`fold_bending_block`).  The largest
    eigenvalue of ``M^-1 K`` is at most the largest row sum ``sum |K_vj| / m_v`` over moving
    vertices (pinned vertices do not move: their rows drop out, their columns still count).
    Only explicit integrators need it; the ``discrete`` one is stable for face bending.
    """
    x = mesh.pattern.vertices_coords
    ev = mesh.pattern.edges_vertices
    d_face = scene.material.bending_rigidity * scene.material.face_rigidity
    t = mesh.triangles
    area = 0.5 * np.linalg.norm(np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]),
                                axis=1)
    rows = np.zeros(len(x))
    fold_pos = {int(e): i for i, e in enumerate(mesh.fold_edges)}
    for e in np.concatenate([mesh.panel_edges, mesh.fold_edges]).astype(int):
        t0, t1 = mesh.pairs[e]
        a, b = (int(v) for v in ev[e])
        f0 = [int(v) for v in t[t0] if v not in (a, b)][0]
        f1 = [int(v) for v in t[t1] if v not in (a, b)][0]
        st = [a, b, f0, f1]
        length2 = float(np.sum((x[b] - x[a]) ** 2))
        if e in fold_pos:
            kappa = float(k_edges[fold_pos[e]]) / length2
        else:
            kappa = d_face / float(area[t0] + area[t1])
        if kappa <= 0:
            continue
        c = np.abs(_cot_c(x, st))
        rows[st] += kappa * c * c.sum()
    rows = rows[moving] / masses[moving]
    return float(math.sqrt(rows.max())) if len(rows) else 0.0


def _cot_c(p: np.ndarray, v) -> np.ndarray:
    """Cotangent weights ``c`` of a bending stencil ``[v0, v1, flap0, flap1]``."""
    a01, a02 = _cot(p, v[0], v[1], v[2]), _cot(p, v[0], v[3], v[1])
    a03, a04 = _cot(p, v[1], v[2], v[0]), _cot(p, v[1], v[0], v[3])
    return np.array([a03 + a04, a01 + a02, -(a01 + a03), -(a02 + a04)])


def derive_options(scene: Scene, mesh: SheetMesh | None = None,
                   masses: np.ndarray | None = None) -> dict:
    """Solver parameters derived from the scene's masses and stiffnesses.

    Returns a dict with ``timestep``, ``edge_solref``, ``contact_solref``, ``omega`` (the
    fastest resolved angular frequency, rad/s, or 0), ``reason`` (what set the step) and
    ``kv`` (per actuator, the damping used).  See the module docstring for the derivation.

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> o = derive_options(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}}))
    >>> o["timestep"], o["edge_solref"]
    (0.002, (0.001, 1.0))
    >>> o = derive_options(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...                                "sim": {"integrator": "euler"}}))
    >>> o["edge_solref"] == (2 * o["timestep"], 1.0)
    True
    """
    mesh = _scene_mesh(scene) if mesh is None else mesh
    if masses is None:
        masses = vertex_masses(mesh, scene.material.density, scene.material.thickness)
    moving = _moving_vertices(scene, mesh.pattern.num_vertices)
    m_min = float(masses[moving].min()) if moving.any() else float(masses.min())
    omegas: dict[str, float] = {}
    n_act = len(scene.actuators)
    m_moving = float(masses[moving].sum()) + sum(o.mass for o in scene.objects if not o.fixed)
    kvs = {}
    for a in scene.actuators:
        m_a = max(m_moving / max(n_act, 1), m_min)
        if a.kind == "position":
            omegas[f"actuator {a.name}"] = math.sqrt(a.kp / m_a)
            kvs[a.name] = a.kv if a.kv is not None else 2.0 * math.sqrt(a.kp * m_a)
        elif a.kind == "velocity":
            omegas[f"actuator {a.name}"] = a.kv / m_a
            kvs[a.name] = a.kv
    k_edges = _fold_stiffness(scene, mesh)
    w_fold = _fold_omegas(scene, mesh, masses, moving, k_edges)
    if w_fold > 0:
        omegas["fold springs"] = w_fold
    # servos are critically damped: resolving their period (0.25 rad per step) suffices;
    # oscillating fold springs are damped numerically by the discrete integrator by about
    # pi * omega * dt per period, so they get 0.05 rad per step (~15 % per period).
    limits = {r: (0.05 if r == "fold springs" else 0.25) / w for r, w in omegas.items() if w > 0}
    integ = scene.sim.integrator
    if integ in _EXPLICIT_LIMIT:
        w_stiff = _stiffness_omega(scene, mesh, masses, moving, k_edges)
        if w_stiff > 0:
            limits["explicit stability (face bending, fold springs)"] = (
                0.5 * _EXPLICIT_LIMIT[integ] / w_stiff)
    dt, reason = 2e-3, "accuracy cap 2 ms"
    omega = max(omegas.values(), default=0.0)
    if limits and min(limits.values()) < dt:
        reason = min(limits, key=limits.get)
        dt = limits[reason]
    if scene.sim.duration / 50 < dt:
        dt, reason = scene.sim.duration / 50, "duration / 50"
    dt = _round_down_125(dt)
    if scene.sim.timestep is not None:
        dt, reason = scene.sim.timestep, "scene"
    return {"timestep": dt, "edge_solref": (EDGE_TIMECONST[integ] * dt, 1.0),
            "contact_solref": (max(0.02, 2 * dt), 1.0), "omega": omega, "reason": reason,
            "kv": kvs}


def _moving_vertices(scene: Scene, nv: int | None = None) -> np.ndarray:
    nv = scene.pattern.num_vertices if nv is None else nv
    kinds = np.full(nv, scene.default_joint, dtype=object)
    for j in scene.joints:
        for v in j.vertices:
            kinds[v] = j.kind
    return kinds != "pinned"


def _has_contact(scene: Scene) -> bool:
    sheet_touch = scene.contact.sheet and (scene.ground is not None or bool(scene.objects))
    objects_touch = bool(scene.objects) and (scene.ground is not None or len(scene.objects) > 1
                                             or scene.contact.sheet)
    return bool(sheet_touch or objects_touch or scene.contact.self_collision != "none")


# ----------------------------------------------------------------------------- built model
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
    options : dict
        :func:`derive_options` output.
    edits : list of (flex edge address, (17,) float)
        Bending coefficients written after compiling (not in MJCF).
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
    options: dict
    edits: list
    layout: str

    @property
    def triangles(self) -> np.ndarray:
        """(T, 3) triangles of the sheet."""
        return self.mesh.triangles

    def apply_edits(self, model: mujoco.MjModel | None = None) -> None:
        """Write the post-compile bending coefficients into ``model`` (default own model)."""
        m = self.model if model is None else model
        for adr, block in self.edits:
            m.flex_bending[17 * adr: 17 * adr + 17] = block
        if self.edits:
            d = mujoco.MjData(m)
            mujoco.mj_setConst(m, d)


def mjcf_exact(built: BuiltModel) -> bool:
    """True when ``built.spec.to_xml()`` reproduces the model exactly (no post-compile edits).

    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> doc = {"version": 1, "pattern": {"fold": _SQUARE_FOLD}}
    >>> mjcf_exact(build_model(load_scene(doc)))
    False
    >>> doc["sim"] = {"layout": "per_face"}
    >>> mjcf_exact(build_model(load_scene(doc)))
    True
    """
    return not built.edits


def _vertex_kinds(scene: Scene, nv: int) -> list:
    """Joint kind and axes of every sheet vertex (refinement vertices: the default)."""
    out: list = [("free", (("x", (1.0, 0, 0)), ("y", (0, 1.0, 0)), ("z", (0, 0, 1.0))))
                 if scene.default_joint == "free" else ("pinned", ())] * nv
    for j in scene.joints:
        for v in j.vertices:
            if j.kind == "free":
                out[v] = ("free", (("x", (1.0, 0, 0)), ("y", (0, 1.0, 0)), ("z", (0, 0, 1.0))))
            else:
                out[v] = (j.kind, j.axes)
    return out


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
    info : dict
        Maps needed by :class:`BuiltModel` (mesh, start, masses, names, options, ...).
    """
    layout = scene.sim.layout if layout is None else layout
    if layout == "per_face" and scene.contact.self_collision != "none":
        raise SceneError("self-collision needs layout 'single' (faces of the per_face layout "
                         "share vertices along folds and would touch permanently)",
                         key="contact.self_collision")
    mesh = _scene_mesh(scene)
    mat = scene.material
    masses = vertex_masses(mesh, mat.density, mat.thickness)
    opts = derive_options(scene, mesh, masses)
    x0 = _extend_start(scene, mesh, start_positions(scene))
    check_start_shape(x0, mesh.pattern.edges_vertices, mesh.triangles)  # harden: issue 13.2
    dt = opts["timestep"]
    scale = max(mesh.pattern.scale, 1e-9)
    spec = mujoco.MjSpec()
    spec.modelname = scene.name
    o = spec.option
    o.timestep = dt
    o.integrator = {"discrete": mujoco.mjtIntegrator.mjINT_DISCRETE,
                    "euler": mujoco.mjtIntegrator.mjINT_EULER,
                    "rk4": mujoco.mjtIntegrator.mjINT_RK4}[scene.sim.integrator]
    o.solver = mujoco.mjtSolver.mjSOL_CG if scene.sim.solver == "CG" else (
        mujoco.mjtSolver.mjSOL_NEWTON)
    o.iterations = scene.sim.iterations
    o.gravity = list(scene.gravity)
    contact = _has_contact(scene)
    dis = 0
    if not contact:
        dis |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    if not any(scene.gravity):
        dis |= mujoco.mjtDisableBit.mjDSBL_GRAVITY
    if opts["edge_solref"][0] < 2 * dt:
        dis |= mujoco.mjtDisableBit.mjDSBL_REFSAFE  # edge solref dt/2 (see derive_options)
    o.disableflags = int(dis)
    if "energy" in scene.sim.record:
        o.enableflags = int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    csolref = list(opts["contact_solref"])
    spec.visual.headlight.ambient = [0.45, 0.45, 0.45]
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]

    # ground
    ground_geom_name = None
    if scene.ground is not None:
        g = spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE,
                                    size=[5 * scale, 5 * scale, 0.1 * scale],
                                    pos=[0, 0, scene.ground.height],
                                    friction=_fr(scene.ground.friction), solref=csolref,
                                    rgba=[0.75, 0.78, 0.8, 1])
        g.contype, g.conaffinity = _GROUND_BITS
        ground_geom_name = "ground"

    # vertex bodies and joints
    kinds = _vertex_kinds(scene, mesh.pattern.num_vertices)
    radius = scene.contact.radius or max(mat.thickness / 2, 1e-3 * scale)
    inertias = vertex_inertias(mesh, masses)
    names_by_vertex: list[str] = []
    joint_names: list[str] = []
    for v, (kind, axes) in enumerate(kinds):
        if kind == "pinned":
            names_by_vertex.append("world")
            continue
        m = float(masses[v])
        if not m > MIN_VERTEX_MASS:
            raise SceneError(f"vertex {v} has mass {m:.3g} kg, below {MIN_VERTEX_MASS:g} kg "
                             "(MuJoCo needs moving bodies heavier than mjMINVAL = "
                             f"{mujoco.mjMINVAL:g}); raise material.density or "
                             "material.thickness, or coarsen pattern.mesh", key="material")
        b = spec.worldbody.add_body(name=f"v{v}", pos=x0[v].tolist(), mass=m, ipos=[0, 0, 0],
                                    inertia=[float(inertias[v])] * 3)
        for a, ax in axes:
            b.add_joint(name=f"v{v}_{a}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=list(ax))
            joint_names.append(f"v{v}_{a}")
        names_by_vertex.append(f"v{v}")

    sheet_bits = _SHEET_BITS if (scene.contact.sheet and contact) else (0, 0)
    if scene.contact.self_collision != "none":
        sheet_bits = (2, 3)
    selfc = {"none": mujoco.mjtFlexSelf.mjFLEXSELF_NONE,
             "auto": mujoco.mjtFlexSelf.mjFLEXSELF_AUTO,
             "narrow": mujoco.mjtFlexSelf.mjFLEXSELF_NARROW,
             "bvh": mujoco.mjtFlexSelf.mjFLEXSELF_BVH,
             "sap": mujoco.mjtFlexSelf.mjFLEXSELF_SAP}[scene.contact.self_collision]
    young_face = mat.young * mat.face_rigidity
    flex_names, hinge_names = [], []
    groups = ([np.arange(len(mesh.triangles))] if layout == "single" else
              [np.flatnonzero(mesh.triangle_face == f)
               for f in range(int(mesh.triangle_face.max()) + 1)])
    for gi, tids in enumerate(groups):
        if len(tids) == 0:
            continue
        name = "sheet" if layout == "single" else f"face{gi}"
        _add_flex(spec, name, mesh.triangles[tids], names_by_vertex, x0, radius, young_face,
                  mat, sheet_bits, selfc, scene.contact.self_collision != "none", csolref,
                  opts["edge_solref"])
        flex_names.append(name)
    # fold stiffness and rest angles
    fold_k, fold_rest = _fold_parameters(scene, mesh, x0)
    if layout == "per_face":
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
            name = f"fold{int(e)}"
            _add_flex(spec, name, tri, names_by_vertex, x0, radius, young, mat, (0, 0),
                      mujoco.mjtFlexSelf.mjFLEXSELF_NONE, False, csolref, None)
            hinge_names.append(name)

    # objects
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
        geom.contype, geom.conaffinity = _OBJECT_BITS

    # actuators
    for a in scene.actuators:
        act = spec.add_actuator(name=a.name, target=a.joint,
                                trntype=mujoco.mjtTrn.mjTRN_JOINT)
        if a.kind == "position":
            act.set_to_position(kp=a.kp, kv=opts["kv"][a.name])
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

    info = dict(mesh=mesh, start=x0, masses=masses, options=opts, kinds=kinds,
                joint_names=tuple(joint_names), flex_names=tuple(flex_names),
                hinge_names=tuple(hinge_names), fold_k=fold_k, fold_rest=fold_rest,
                ground=ground_geom_name, layout=layout)
    return spec, info


def _fr(f) -> list:
    f = list(f) + [0.005, 1e-4][len(f) - 1:]
    return f[:3]


def _quat(euler_deg) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, _euler_matrix(euler_deg).ravel())
    return q


def _add_flex(spec, name, tris, names_by_vertex, x0, radius, young, mat, bits, selfc, selfon,
              csolref, edge_solref):
    verts = sorted(set(tris.ravel().tolist()))
    local = {v: i for i, v in enumerate(verts)}
    vertbody = [names_by_vertex[v] for v in verts]
    vert = []
    for v, body in zip(verts, vertbody, strict=True):
        vert.extend(x0[v].tolist() if body == "world" else [0.0, 0.0, 0.0])
    elem = [local[v] for v in tris.ravel().tolist()]
    fl = spec.add_flex(name=name, dim=2, radius=radius, vertbody=vertbody, vert=vert, elem=elem,
                       young=young, poisson=mat.poisson, thickness=mat.thickness,
                       damping=mat.damping, elastic2d=1)
    fl.contype, fl.conaffinity = bits
    fl.rgba = [0.93, 0.88, 0.74, 1.0]
    fl.selfcollide = selfc
    fl.solref = list(csolref)
    if not selfon:
        fl.selfcollide = mujoco.mjtFlexSelf.mjFLEXSELF_NONE
    if edge_solref is not None and any(b != "world" for b in vertbody):
        spec.add_equality(type=mujoco.mjtEq.mjEQ_FLEX, name=f"{name}_edges", name1=name,
                          solref=list(edge_solref))
    return fl


def _fold_stiffness(scene: Scene, mesh: SheetMesh) -> np.ndarray:
    """Torsional stiffness (N m/rad) of every fold edge of the mesh (``mesh.fold_edges``).

    The fold model gives the stiffness of a whole pattern edge; a piece of an edge split by
    refinement gets its share ``k |piece| / |edge|`` (so the pieces sum to the edge's k, and
    the continuum model ``k = kappa L / (4 w)`` is unchanged).
    """
    x = mesh.pattern.vertices_coords
    ev = mesh.pattern.edges_vertices
    x0, ev0 = scene.pattern.vertices_coords, scene.pattern.edges_vertices
    ks = []
    for e in mesh.fold_edges:
        src = int(mesh.source_edge[e])
        spec: FoldSpec = scene.fold_spec(src) if src >= 0 else scene.folds
        length = float(np.linalg.norm(x[ev[e, 1]] - x[ev[e, 0]]))
        if src >= 0:
            whole = float(np.linalg.norm(x0[ev0[src, 1]] - x0[ev0[src, 0]]))
            ks.append(spec.edge_stiffness(whole, scene.material) * length / whole)
        else:
            ks.append(spec.edge_stiffness(length, scene.material))
    return np.array(ks, dtype=float)


def _fold_parameters(scene: Scene, mesh: SheetMesh, x0: np.ndarray):
    ev = mesh.pattern.edges_vertices
    start_angles = fold_angles(x0, mesh.triangles, ev[mesh.fold_edges],
                               mesh.pairs[mesh.fold_edges])
    rests = []
    for i, e in enumerate(mesh.fold_edges):
        src = int(mesh.source_edge[e])
        spec: FoldSpec = scene.fold_spec(src) if src >= 0 else scene.folds
        rests.append(start_angles[i] if spec.rest_angle is None else math.radians(
            spec.rest_angle))
    return _fold_stiffness(scene, mesh), np.array(rests, dtype=float)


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
    spec, info = build_spec(scene, layout=layout)
    try:
        m = spec.compile()
    except ValueError as exc:
        raise SceneError(f"MuJoCo rejected the model: {exc}") from None
    mesh = info["mesh"]
    nv = mesh.pattern.num_vertices
    vertex_body = np.full(nv, -1, dtype=np.int64)
    vertex_qpos = []
    for v, (kind, axes) in enumerate(info["kinds"]):
        dofs = []
        if kind != "pinned":
            vertex_body[v] = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"v{v}")
            for a, ax in axes:
                j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"v{v}_{a}")
                dofs.append((int(m.jnt_qposadr[j]), np.array(ax, dtype=float)))
        vertex_qpos.append(dofs)
    flex_ids = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_FLEX, n)
                         for n in info["flex_names"]], dtype=np.int64)
    hinge_ids = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_FLEX, n)
                          for n in info["hinge_names"]], dtype=np.int64)
    fold_k, fold_rest = info["fold_k"], info["fold_rest"]
    x0 = info["start"]
    edits = _bending_edits(m, mesh, info, flex_ids, hinge_ids, x0)
    ev = mesh.pattern.edges_vertices
    built = BuiltModel(
        model=m, spec=spec, scene=scene, mesh=mesh, start=x0, masses=info["masses"],
        vertex_body=vertex_body, vertex_qpos=vertex_qpos, joint_names=info["joint_names"],
        actuator_names=tuple(a.name for a in scene.actuators), flex_ids=flex_ids,
        hinge_flex_ids=hinge_ids, fold_edges=mesh.fold_edges, fold_k=fold_k,
        fold_rest=fold_rest,
        rest_lengths=np.linalg.norm(x0[ev[:, 1]] - x0[ev[:, 0]], axis=1),
        object_body={o.name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, o.name)
                     for o in scene.objects},
        object_geom={o.name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, o.name)
                     for o in scene.objects},
        ground_geom=(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ground")
                     if info["ground"] else -1),
        options=info["options"], edits=edits, layout=info["layout"],
    )
    built.apply_edits()
    return built


def _bending_edits(m, mesh, info, flex_ids, hinge_ids, x0) -> list:
    """Bending coefficient blocks to write after compiling (see the module docstring)."""
    ref = mesh.pattern.vertices_coords
    fold_k, fold_rest = info["fold_k"], info["fold_rest"]
    ev = mesh.pattern.edges_vertices
    fold_index = {tuple(sorted(ev[e].tolist())): i for i, e in enumerate(mesh.fold_edges)}
    edits = []
    start_angles = fold_angles(x0, mesh.triangles, ev[mesh.fold_edges],
                               mesh.pairs[mesh.fold_edges])

    def local_maps(f):
        vadr, vnum = int(m.flex_vertadr[f]), int(m.flex_vertnum[f])
        eadr, enum_ = int(m.flex_elemadr[f]), int(m.flex_elemnum[f])
        dadr = int(m.flex_elemdataadr[f])
        elem = m.flex_elem[dadr: dadr + 3 * enum_].reshape(-1, 3)
        return vadr, vnum, elem, eadr

    if info["layout"] == "single":
        f = int(flex_ids[0])
        edges, flaps, adr = _stencils(m, f)
        _, _, elem, _ = local_maps(f)
        # local vertex order of a flex is its sorted vertex list (see _add_flex)
        verts = sorted(set(mesh.triangles.ravel().tolist()))
        for k, ((a, b), (f0, f1)) in enumerate(zip(edges, flaps, strict=True)):
            if f1 < 0:
                continue
            st = [verts[int(q)] for q in (a, b, f0, f1)]
            i = fold_index.get((min(st[0], st[1]), max(st[0], st[1])))
            if i is None:
                continue
            sign = _flap_sign(elem, int(a), int(b), int(f0))
            block = fold_bending_block(ref, st, float(fold_k[i]), float(fold_rest[i]), sign)
            edits.append((adr + k, block))
    else:
        for h, f in zip(info["hinge_names"], hinge_ids, strict=True):
            e = int(h[4:])
            i = int(np.flatnonzero(mesh.fold_edges == e)[0])
            if abs(fold_rest[i] - start_angles[i]) < 1e-12:
                continue
            edges, flaps, adr = _stencils(m, int(f))
            _, _, elem, _ = local_maps(int(f))
            verts = sorted(set(mesh.triangles[mesh.pairs[e]].ravel().tolist()))
            for k, ((a, b), (f0, f1)) in enumerate(zip(edges, flaps, strict=True)):
                if f1 < 0:
                    continue
                sign = _flap_sign(elem, int(a), int(b), int(f0))
                st = [verts[int(q)] for q in (a, b, f0, f1)]
                block = fold_bending_block(ref, st, float(fold_k[i]), float(fold_rest[i]),
                                           sign)
                edits.append((adr + k, block))
    return edits
