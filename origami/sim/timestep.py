"""Solver options derived from the scene: timestep, constraint time constants, servo damping.

:func:`derive_options` returns a frozen :class:`DerivedOptions` record.

* Integrator (``sim.integrator``): ``discrete`` by default (MuJoCo 4 integrates flex
  elasticity implicitly only in it).  ``euler`` and ``rk4`` integrate the face bending
  explicitly (``implicit``/``implicitfast`` reject flex elasticity at run time, so the scene
  refuses those two).
* Timestep: the fast dynamics the user asked for must be resolved.  With ``m_a`` the mass an
  actuator moves (the moving mass of the sheet and free objects divided among the
  actuators), the angular frequencies are ``sqrt(kp/m_a)`` for position servos, ``kv/m_a``
  for velocity servos and ``sqrt(k / (m h^2))`` for fold springs (``m`` and ``h`` the mass
  and height over the fold of each moving flap vertex of the *unrefined* triangulation,
  ``k`` the pattern edge's stiffness: :func:`fold_omega`).  Refinement changes neither the
  fold stiffness nor the faces' inertia, so the rule is evaluated on the coarse mesh.

  ``dt = min(cap, 0.25 / omega_servo, FOLD_RAD_PER_STEP / omega_fold, duration / 50)``,
  rounded down to 1, 2 or 5 x 10^n.

  *Sheets holding their shape* (``discrete``, inextensible, fold springs that all rest at
  the start shape, :func:`resting_springs`, no joints, no actuators, no ``loading`` and no
  free objects: only gravity and contact move the sheet, and gravity alone moves a free
  sheet rigidly; a pinned or guided sheet sags against its springs, so joints keep the
  fold-spring rule -- a cantilevered single crease at 2 ms was 0.4 degree, a factor 2, off
  its converged fold angle after 0.1 s): the fold-spring term is
  dropped and ``cap`` is :data:`DISCRETE_CAP` (50 ms) or, smaller, the step at which the
  weight strains the edge constraints by :data:`SAG_STRAIN` (:func:`sag_timestep`,
  ``sqrt(SAG_STRAIN l_min / (SAG_COEFF g))``); such a sheet's edges are near-hard
  (:func:`holding_edge_solimp`: up to 55 times less sag than MuJoCo's default impedance,
  ``d_min`` derived from the step) and its
  contacts keep MuJoCo's 0.02 s time constant at every step.  The evidence is the stable-dt
  table of ``benchmarks/bench_timestep.py`` (``bench_timestep_models_holding.json``: folded
  Miura 100..5041 vertices, free and landing on the ground, 2 s, 1..100 ms): on the ground
  100..1024 vertices stable and steady up to 100 ms, 2601 up to 50 ms (at 100 ms its
  strain crept to 8.7e-3), 5041 at 10 and 20 ms (at 50 ms it crept to 3.2e-3, at 100 ms it
  tore); at the derived steps (50 ms up to 2601 vertices, 20 ms at 5041) the fold angles
  stay within 0.065 degree of the rigid Miura, the edge strain at 1.15e-3 or less and the
  sink into the ground at 0.37-0.38 mm as at 1 ms, though ``omega_fold dt`` reaches 30;
  free sheets are stable at every step.  With MuJoCo's default edge impedance and contacts at
  ``2 dt`` the 1024-vertex sheet tore at 20 ms and the rule had to stop at 5 ms.  The flap
  vertex's own mode is suppressed by the edge constraints and face bending and damped by
  the integrator.  Springs that do not rest at the start (self-folding, the validation
  drives, whose rest angles the harness moves) keep the fold-spring rule: there the
  measured fold error of ``degree4_flat_b0`` is 2.0 degree ``(omega dt)^2`` (0.005,
  0.022, 0.086, 0.49 degree at ``omega dt`` 0.05, 0.1, 0.2, 0.5), so 0.05 keeps it a
  hundredth of the 0.5 degree tolerance.  The elastic sheet keeps the 2 ms cap (on the
  ground its fold angles leave the rigid Miura by ~1 degree at 5 ms), scenes with free
  objects or actuators too (not in the table; a servo-compressed Miura,
  ``barhinge_compare``, lost accuracy at the servo rule's larger step).

  The servos are critically damped, so resolving their time scale is enough. Fold springs:
  the ``discrete`` integrator takes the force-free bending blocks
  (:mod:`origami.sim.bending`) implicitly and was measured stable far past ``omega dt = 1``;
  the rule :data:`FOLD_RAD_PER_STEP` is an accuracy rule (see there for the evidence). With
  ``discrete`` face bending is not resolved (it is stable for it). The explicit integrators
  must resolve it: ``dt <= 0.5 c / omega_max`` with ``c`` the integrator's stability limit
  for an undamped oscillator (semi-implicit Euler 2, RK4 2 sqrt(2)) and ``omega_max`` a
  Gershgorin bound on the stiffest bending mode (:func:`stiffness_omega`) and, for the
  elastic sheet (``material.in_plane = "elastic"``), on the stiffest membrane mode
  (:func:`membrane_omega`).
* Refusal: a step that would need more than :data:`MAX_STEPS` steps for ``sim.duration`` is
  refused with a :class:`~origami.errors.SceneError` naming the parameter that set it.
* Edge-length constraints: a critically damped ``solref = [tau, 1]`` with ``tau`` per
  integrator (:data:`EDGE_TIMECONST`): ``dt / 2`` for ``discrete`` (the constraint force is
  implicit there; MuJoCo's ``refsafe`` clamp is disabled), ``2 dt`` for the explicit ones
  (their damper is stable only for ``tau > dt``).
* Contacts: ``solref = [max(0.02, 2 dt), 1]``; for a sheet holding its shape ``[0.02, 1]``
  (MuJoCo's default) at every step, so the sheet sinks into the ground as at 1 ms
  (0.375 mm; with ``2 dt`` it sank 2.3 / 3.3 / 7.1 mm at 25 / 30 / 50 ms, ``bench_timestep.py
  --sections options``, ``bench_timestep_contacts.json``), and its edge
  constraints get ``solimp`` :func:`holding_edge_solimp`.
* A position servo without ``kv`` gets the critical damping ``kv = 2 sqrt(kp m_a)``.

Examples
--------
>>> from origami.sim.scene import load_scene, _SQUARE_FOLD
>>> o = derive_options(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}}))
>>> o.timestep, o.edge_solref, o["timestep"]
(0.002, (0.001, 1.0), 0.002)
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from origami.errors import SceneError
from origami.sim.bending import fold_stiffness
from origami.sim.scene import Scene
from origami.sim.sheet import (
    SheetMesh,
    moving_vertices,
    scene_mesh,
    triangulate_sheet,
    vertex_masses,
)
from origami.tolerances import DEGENERACY_RTOL

__all__ = [
    "ACCURACY_CAP",
    "CONTACT_TIMECONST",
    "DISCRETE_CAP",
    "EDGE_DMAX",
    "EDGE_DMIN_MAX",
    "EDGE_TIMECONST",
    "FOLD_RAD_PER_STEP",
    "MAX_STEPS",
    "SAG_COEFF",
    "SAG_IMPEDANCE_COEFF",
    "SAG_STRAIN",
    "DerivedOptions",
    "derive_options",
    "fold_omega",
    "holding_edge_solimp",
    "resting_springs",
    "sag_timestep",
    "membrane_omega",
    "stiffness_omega",
]

#: Contact time constant (MuJoCo's default ``solref[0]``), s.
CONTACT_TIMECONST = 0.02
#: Edge-constraint time constant, in timesteps, per integrator.
EDGE_TIMECONST = {"discrete": 0.5, "euler": 2.0, "rk4": 2.0}
#: Largest omega * dt of an undamped oscillator the explicit integrators keep stable
#: (semi-implicit Euler: 2; classical RK4: 2 sqrt(2)), before the safety factor 0.5.
_EXPLICIT_LIMIT = {"euler": 2.0, "rk4": 2.0 * math.sqrt(2.0)}
#: Upper bound on the derived step, s.
ACCURACY_CAP = 2e-3
#: omega * dt of the fastest fold spring, per integrator: 0.05, an accuracy rule, not a
#: stability limit.  With the force-free blocks the ``discrete`` integrator was measured
#: stable at every step tried up to 50 ms on folded Miura sheets of 100, 441 and 1024
#: vertices, falling and landing on the ground (omega dt up to 15-30, stable-dt table of
#: ``benchmarks/bench_timestep.py``), so stability does not bound it.  But at omega dt = 1 the
#: servo-driven validation cases lose accuracy (``degree4_flat_b0``: 0.76 degree against
#: the 0.5 degree tolerance), and a freely oscillating spring is damped numerically by
#: ~ pi omega dt per period; hence 0.05 (~15 % per period).  Set ``sim.timestep`` for speed:
#: the stable-dt table shows the error that buys.
FOLD_RAD_PER_STEP = {"discrete": 0.05, "euler": 0.05, "rk4": 0.05}
#: Upper bound on the derived ``discrete`` step of an inextensible sheet whose fold springs
#: all rest at the start shape (no free objects), s.  With the near-hard edges of
#: :func:`holding_edge_solimp` and contacts at MuJoCo's default time constant
#: (``contact_solref = (0.02, 1)`` at every step) the stable-dt table
#: (``benchmarks/bench_timestep.py``, section ``models``) has the folded Miura of 100..1024
#: vertices on the ground stable and steady up to 100 ms (fold angles within 0.07 degree of
#: the rigid Miura, edge strain 1.3e-3 or less, the sink into the ground 0.37-0.38 mm as at
#: 1 ms), 2601 vertices up to 50 ms; the cap keeps a factor 2 to the 100 ms of the smaller
#: sheets (the sag rule holds 5041 vertices to 20 ms).  (With MuJoCo's default edge
#: ``solimp`` and ``contact_solref = max(0.02, 2 dt)`` the 1024-vertex sheet
#: tore at 20 ms within 1 s and sank 1.4 mm into the ground.)
DISCRETE_CAP = 5e-2
#: Edge strain the weight may put on the edge constraints at the derived step (see
#: :func:`sag_timestep`); also the stretch over which the edges' impedance rises to its
#: maximum (:func:`holding_edge_solimp`).  With MuJoCo's default edge ``solimp`` the linear
#: sag law held up to a predicted 3e-3 and broke above it (2601 vertices at 10 ms: 2.0e-2,
#: torn at 20 ms), so 2e-3.
SAG_STRAIN = 2e-3
#: Edge-constraint impedance of a sheet holding its shape: ``d_min`` of MuJoCo's
#: ``solimp = (d_min, EDGE_DMAX, SAG_STRAIN l_min, 0.5, 2)`` (``l_min`` the shortest edge)
#: is derived from the step (:func:`holding_edge_solimp`), so that the weight's sag
#: ``SAG_IMPEDANCE_COEFF (1 - d_min) / d_min g dt^2 / l_min`` is :data:`SAG_STRAIN`, between
#: MuJoCo's default 0.9 (small steps: cheapest) and :data:`EDGE_DMIN_MAX`; ``d`` rises to
#: ``EDGE_DMAX`` as an edge stretches by :data:`SAG_STRAIN`.  The law: under a steady load
#: ``a`` MuJoCo's soft constraint settles at the violation ``r = a (1 - d) / (d k)`` with
#: ``k = 1 / (d_max^2 tau^2)``, ``tau = dt / 2``, i.e. ``r / (a dt^2) ~ (1 - d) / (4 d)``.
#: Measured (1024 vertices landing on the ground, 20 ms, 1 s, width 1 mm): MuJoCo's default
#: ``solimp`` (0.9, 0.95) tore the sheet (edge strain 5.6 % at 0.7 s); ``d_min`` 0.99
#: strained 6e-4 at 3.6 CG iterations a step, 0.999 1e-4 at 7.8 iterations (1.45 x the CPU
#: time of a step); with width 1 mm the 2601-vertex sheet at 50 ms crept (strain x10 in
#: 0.75 s at ``d_min`` 0.995), with width ``SAG_STRAIN l_min`` it is steady.  A fixed
#: ``d_min`` 0.998 made small steps 2.8 x slower (100 vertices at 1 and 5 ms: 48 CG
#: iterations a step against 11.5), hence the derived ``d_min``.
EDGE_DMAX = 0.9999
#: Largest derived ``d_min`` (the hardest edges; 0.998 costs the CPU time of 0.995 at
#: 1024 vertices and 50 ms, 23.9 / 23.2 ms a step, with half the strain).
EDGE_DMIN_MAX = 0.998
#: MuJoCo's default ``solimp[0]``, the softest ``d_min`` :func:`holding_edge_solimp` gives.
_MUJOCO_DMIN = 0.9
#: ``C`` of the sag law ``strain = C (1 - d) / d  g dt^2 / l_min`` of the edge constraints
#: (``d`` their impedance ``d_min``).  Measured at rest on the ground after 2 s (largest
#: edge strain) with ``d`` = 0.998: ``C`` = 0.12 / 0.08 / 0.04 at 1024 vertices and 20 / 50
#: / 100 ms, 0.14 at 100 vertices (50 ms), 0.10 / 0.07 at 2601 (20 / 50 ms), 0.08 at 5041
#: (20 ms); with MuJoCo's default 0.9: 0.09..0.15 on 100..1024 vertices at 5 and 10 ms.
#: 0.15 bounds them (``C`` falls at large steps, where the impedance rises).  With the
#: derived impedance the strain at rest is 0.6e-3..1.15e-3 on 100..5041 vertices at 10 ms
#: and above (``bench_timestep_models_holding.json``), inside the 2e-3 budget.
SAG_IMPEDANCE_COEFF = 0.15
#: Ratio of the edge strain under a steady load ``a`` to ``a dt^2 / l`` at the hardest
#: edges (``SAG_IMPEDANCE_COEFF (1 - EDGE_DMIN_MAX) / EDGE_DMIN_MAX`` = 3.0e-4): the sag
#: rule (:func:`sag_timestep`) sets 50 ms up to 2601 vertices and 20 ms at 5041; at 5041
#: vertices and 50 ms the strain crept (1.3e-3 at 0.5 s, 3.2e-3 at 2 s).
SAG_COEFF = SAG_IMPEDANCE_COEFF * (1.0 - EDGE_DMIN_MAX) / EDGE_DMIN_MAX
#: omega * dt of the fastest servo (critically damped: resolving its time scale suffices).
SERVO_RAD_PER_STEP = 0.25
#: Most steps a derived (or given) timestep may need for ``sim.duration``.
MAX_STEPS = 1e8


@dataclasses.dataclass(frozen=True)
class DerivedOptions:
    """Solver options derived from a scene (see the module docstring).

    Attributes
    ----------
    timestep : float
        s.
    edge_solref, contact_solref : (2,) tuple
        MuJoCo ``solref`` of the edge constraints and contacts.
    edge_solimp : (5,) tuple or None
        MuJoCo ``solimp`` of the edge constraints (None: MuJoCo's default); a sheet
        holding its shape gets :func:`holding_edge_solimp`.
    omega : float
        Fastest angular frequency of the servos and fold springs, rad/s (0 without
        either; a sheet holding its shape does not resolve its springs' one).
    reason : str
        What set the step.
    key : str or None
        Scene key path of the parameter that set the step (None for the cap).
    kv : dict of str -> float
        Damping of each position/velocity actuator.

    ``options["timestep"]`` (item access) is kept for callers written for the older dict.
    """

    timestep: float
    edge_solref: tuple
    contact_solref: tuple
    omega: float
    reason: str
    key: str | None
    kv: dict
    edge_solimp: tuple | None = None

    def __getitem__(self, name: str):
        return getattr(self, name)


def _round_down_125(x: float) -> float:
    e = math.floor(math.log10(x))
    for mant in (5.0, 2.0, 1.0):
        if mant * 10**e <= x * (1 + DEGENERACY_RTOL):
            return mant * 10**e
    return 10 ** (e - 1) * 5.0


def fold_omega(scene: Scene, mesh: SheetMesh, masses: np.ndarray, moving: np.ndarray,
               k_edges: np.ndarray) -> float:
    """Fastest fold-spring angular frequency, rad/s (0 without springs).

    ``sqrt(k / (m h^2))`` for each fold edge and each moving flap vertex (mass ``m``,
    height ``h`` over the edge) of the *unrefined* triangulation of the pattern, ``k`` the
    whole pattern edge's stiffness.  ``mesh``, ``masses`` and ``k_edges``
    (:func:`~origami.sim.bending.fold_stiffness`) are used as they are when the mesh is
    unrefined.
    """
    if mesh.pattern.num_vertices != scene.pattern.num_vertices or len(mesh.fold_edges) != len(
            np.unique(mesh.source_edge[mesh.fold_edges])):
        mesh = triangulate_sheet(scene.pattern)
        masses = vertex_masses(mesh, scene.material.density, scene.material.thickness)
        moving = moving[: scene.pattern.num_vertices]
        k_edges = fold_stiffness(scene, mesh)
    live = k_edges > 0
    if not live.any():
        return 0.0
    x = mesh.pattern.vertices_coords
    ev = mesh.pattern.edges_vertices[mesh.fold_edges[live]]
    tri = mesh.triangles[mesh.pairs[mesh.fold_edges[live]]]  # (N, 2, 3)
    opp = np.where((tri != ev[:, None, :1]) & (tri != ev[:, None, 1:]), tri, -1).max(axis=2)
    e = x[ev[:, 1]] - x[ev[:, 0]]
    length = np.linalg.norm(e, axis=1)
    h = np.linalg.norm(np.cross(e[:, None, :], x[opp] - x[ev[:, None, 0]]), axis=2)
    h = h / length[:, None]
    w = np.sqrt(k_edges[live][:, None] / (masses[opp] * h**2))
    w = np.where(moving[opp], w, 0.0)
    return float(w.max())


def _cot_weights(p: np.ndarray, st: np.ndarray) -> np.ndarray:
    """(N, 4) cotangent weights of stencils ``st`` (N, 4) of positions ``p``."""

    def cot(a, b, c):
        e1, e2 = p[b] - p[a], p[c] - p[a]
        return np.einsum("ni,ni->n", e1, e2) / np.linalg.norm(np.cross(e1, e2), axis=1)

    a01, a02 = cot(st[:, 0], st[:, 1], st[:, 2]), cot(st[:, 0], st[:, 3], st[:, 1])
    a03, a04 = cot(st[:, 1], st[:, 2], st[:, 0]), cot(st[:, 1], st[:, 0], st[:, 3])
    return np.column_stack([a03 + a04, a01 + a02, -(a01 + a03), -(a02 + a04)])


def stiffness_omega(scene: Scene, mesh: SheetMesh, masses: np.ndarray, moving: np.ndarray,
                    k_edges: np.ndarray) -> float:
    """Upper bound (Gershgorin) on the angular frequency of face bending + fold springs.

    Each interior edge's bending acts on its four stencil vertices with the stiffness matrix
    ``kappa c c^T`` (``c`` the cotangent weights, ``kappa = D_face / (A1 + A2)`` for a panel
    edge, ``k / |e|^2`` for a fold spring).  The largest eigenvalue of ``M^-1 K`` is at most
    the largest row sum ``sum |K_vj| / m_v`` over moving vertices.  Only explicit integrators
    need it; the ``discrete`` one is stable for face bending.
    """
    x = mesh.pattern.vertices_coords
    ev = mesh.pattern.edges_vertices
    d_face = scene.material.bending_rigidity * scene.material.face_rigidity
    t = mesh.triangles
    area = 0.5 * np.linalg.norm(np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]),
                                axis=1)
    edges = np.concatenate([mesh.panel_edges, mesh.fold_edges]).astype(np.int64)
    if not len(edges):
        return 0.0
    pr = mesh.pairs[edges]
    a, b = ev[edges, 0], ev[edges, 1]
    tri = t[pr]  # (N, 2, 3)
    opp = np.where((tri != a[:, None, None]) & (tri != b[:, None, None]), tri, -1).max(axis=2)
    st = np.column_stack([a, b, opp[:, 0], opp[:, 1]])
    length2 = np.sum((x[b] - x[a]) ** 2, axis=1)
    kappa = d_face / (area[pr[:, 0]] + area[pr[:, 1]])
    nf = len(mesh.panel_edges)
    kappa[nf:] = k_edges / length2[nf:]
    c = np.abs(_cot_weights(x, st))
    rows = np.zeros(len(x))
    np.add.at(rows, st.ravel(), (np.maximum(kappa, 0.0)[:, None] * c * c.sum(axis=1)[:, None])
              .ravel())
    rows = rows[moving] / masses[moving]
    return float(math.sqrt(rows.max())) if len(rows) else 0.0


def membrane_omega(scene: Scene, mesh: SheetMesh, masses: np.ndarray,
                   moving: np.ndarray) -> float:
    """Upper bound (Gershgorin) on the angular frequency of the elastic sheet's stretching.

    A linear (constant-strain) triangle of area ``A`` and thickness ``t`` has the stiffness
    blocks ``K_ij = t A G_i^T C G_j`` (``G_i`` the gradient of vertex ``i``'s shape
    function, ``|G_i| = l_i / (2 A)`` with ``l_i`` the opposite side; ``C`` the plane-stress
    elasticity, spectral norm ``E / (1 - nu)``), so ``||K_ij|| <= t E l_i l_j /
    (4 A (1 - nu))``.  A 3x3 block's absolute row sums are at most ``sqrt(3)`` times its
    norm, hence ``omega^2 <= max_v sqrt(3) sum_j ||K_vj|| / m_v`` over the moving vertices.
    0 for the inextensible sheet (its edges are constraints, not springs).

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> from origami.sim.sheet import scene_mesh, vertex_masses
    >>> sc = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...                  "material": {"in_plane": "elastic"}})
    >>> mesh = scene_mesh(sc)
    >>> m = vertex_masses(mesh, sc.material.density, sc.material.thickness)
    >>> membrane_omega(sc, mesh, m, moving_vertices(sc, mesh.pattern.num_vertices)) > 0
    True
    """
    mat = scene.material
    if mat.in_plane != "elastic":
        return 0.0
    x = mesh.pattern.vertices_coords
    t = np.asarray(mesh.triangles, dtype=np.int64)
    side = np.stack([np.linalg.norm(x[t[:, (k + 2) % 3]] - x[t[:, (k + 1) % 3]], axis=1)
                     for k in range(3)], axis=1)  # (T, 3): side opposite vertex k
    area = 0.5 * np.linalg.norm(np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]),
                                axis=1)
    scale = mat.thickness * mat.young / (4.0 * np.maximum(area, np.finfo(float).tiny)
                                         * (1.0 - mat.poisson))
    rows = np.zeros(len(x))
    np.add.at(rows, t.ravel(), (scale[:, None] * side * side.sum(axis=1)[:, None]).ravel())
    rows = math.sqrt(3.0) * rows[moving] / masses[moving]
    return float(math.sqrt(rows.max())) if len(rows) else 0.0


def resting_springs(scene: Scene, mesh: SheetMesh, k_edges: np.ndarray) -> np.ndarray:
    """(N,) bool: fold springs (``k > 0``) of ``mesh.fold_edges`` that rest at the start shape.

    A spring rests at the start when its fold model has no ``rest_angle`` (the start's) or
    one within :data:`~origami.tolerances.ANGLE_SLACK_DEG` of the start's fold angle (measured
    on the start positions of the pattern's vertices; an edge added by refinement rests at
    the start of its face).  A sheet whose springs all rest holds its shape: only external
    loads move it, and the ``discrete`` integrator does not need to resolve the springs'
    own oscillation for its fold angles (stable-dt table: within 0.33 degree of the rigid
    Miura at ``omega dt`` up to 12).

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> from origami.sim.sheet import scene_mesh
    >>> from origami.sim.bending import fold_stiffness
    >>> sc = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...                  "folds": {"default": {"model": "spring", "stiffness": 1e-3}}})
    >>> mesh = scene_mesh(sc)
    >>> resting_springs(sc, mesh, fold_stiffness(sc, mesh)).tolist()
    [True]
    """
    from origami.pattern.geometry import fold_angles
    from origami.sim.sheet import start_positions
    from origami.tolerances import ANGLE_SLACK_DEG

    k_edges = np.asarray(k_edges, dtype=float)
    live = k_edges > 0
    src = mesh.source_edge[mesh.fold_edges]
    rest = [None if e < 0 else scene.fold_spec(int(e)).rest_angle for e in src]
    out = live.copy()
    given = np.array([live[i] and r is not None for i, r in enumerate(rest)], dtype=bool)
    if given.any():
        coarse = triangulate_sheet(scene.pattern)
        x0 = start_positions(scene)
        ev = coarse.pattern.edges_vertices[coarse.fold_edges]
        start = fold_angles(x0, coarse.triangles, ev, coarse.pairs[coarse.fold_edges])
        by_edge = dict(zip(coarse.source_edge[coarse.fold_edges].tolist(), start.tolist(),
                           strict=True))
        for i in np.flatnonzero(given):
            theta = by_edge.get(int(src[i]))
            out[i] = theta is not None and abs(rest[i] - math.degrees(theta)) <= ANGLE_SLACK_DEG
    return out


def sag_timestep(scene: Scene, mesh: SheetMesh) -> float:
    """Largest step at which the weight strains the edge constraints by :data:`SAG_STRAIN`.

    The ``discrete`` integrator's edge constraints (``solref = [dt / 2, 1]``) give under a
    steady load ``a`` a strain ``SAG_COEFF a dt^2 / l`` (``l`` the shortest edge,
    :data:`SAG_COEFF` measured), so ``dt = sqrt(SAG_STRAIN l / (SAG_COEFF g))``; ``inf``
    without gravity.  (Only sheets without free objects use it: an object's weight on the
    sheet is not in it.)

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> from origami.sim.sheet import scene_mesh
    >>> sc = load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}})
    >>> mesh = scene_mesh(sc)
    >>> dt = sag_timestep(sc, mesh)
    >>> l = np.linalg.norm(np.diff(mesh.pattern.vertices_coords[
    ...     mesh.pattern.edges_vertices], axis=1), axis=2).min()
    >>> bool(abs(SAG_COEFF * 9.81 * dt**2 / l - SAG_STRAIN) < 1e-12)
    True
    """
    g = float(np.linalg.norm(scene.gravity))
    if g <= 0:
        return math.inf
    return math.sqrt(SAG_STRAIN * _shortest_edge(mesh) / (SAG_COEFF * g))


def _shortest_edge(mesh: SheetMesh) -> float:
    x = mesh.pattern.vertices_coords
    ev = mesh.pattern.edges_vertices
    return float(np.linalg.norm(x[ev[:, 1]] - x[ev[:, 0]], axis=1).min())


def holding_edge_solimp(mesh: SheetMesh, dt: float, g: float) -> tuple:
    """(5,) MuJoCo ``solimp`` of the edge constraints of a sheet holding its shape.

    ``(d_min, EDGE_DMAX, SAG_STRAIN l_min, 0.5, 2)`` with ``l_min`` the shortest edge of
    ``mesh``: ``d_min`` is the softest impedance whose sag under the weight at the step
    ``dt`` is :data:`SAG_STRAIN`, ``(1 - d_min) / d_min = SAG_STRAIN l_min /
    (SAG_IMPEDANCE_COEFF g dt^2)``, kept between MuJoCo's default 0.9 and
    :data:`EDGE_DMIN_MAX`; the impedance rises to :data:`EDGE_DMAX` as the shortest edge
    stretches by :data:`SAG_STRAIN`.

    Parameters
    ----------
    mesh : SheetMesh
    dt : float
        The step, s.
    g : float
        Gravity, m/s^2 (0: ``d_min`` 0.9).

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> from origami.sim.sheet import scene_mesh
    >>> mesh = scene_mesh(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}}))
    >>> holding_edge_solimp(mesh, 1e-3, 9.81)[:2], holding_edge_solimp(mesh, 1.0, 9.81)[0]
    ((0.9, 0.9999), 0.998)
    """
    l_min = _shortest_edge(mesh)
    d = (1.0 / (1.0 + SAG_STRAIN * l_min / (SAG_IMPEDANCE_COEFF * g * dt**2)) if g > 0
         else _MUJOCO_DMIN)
    d_min = min(max(d, _MUJOCO_DMIN), EDGE_DMIN_MAX)
    return (d_min, EDGE_DMAX, SAG_STRAIN * l_min, 0.5, 2.0)


def _actuator_key(scene: Scene, name: str) -> str:
    for i, a in enumerate(scene.actuators):
        if a.name == name:
            return f"actuators[{i}].{'kp' if a.kind == 'position' else 'kv'}"
    return "actuators"


def derive_options(scene: Scene, mesh: SheetMesh | None = None,
                   masses: np.ndarray | None = None,
                   k_edges: np.ndarray | None = None) -> DerivedOptions:
    """Solver parameters derived from the scene's masses and stiffnesses.

    Parameters
    ----------
    scene : Scene
    mesh : SheetMesh, optional
        The scene's mesh (computed when not given).
    masses : (V,) float, optional
        Vertex masses of ``mesh``.
    k_edges : (N,) float, optional
        :func:`~origami.sim.bending.fold_stiffness` of ``mesh`` (pass it to compute it once
        per build).

    Returns
    -------
    DerivedOptions

    Raises
    ------
    SceneError
        When the step would need more than :data:`MAX_STEPS` steps for ``sim.duration``;
        the message names the parameter that set it.

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> o = derive_options(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...                                "sim": {"integrator": "euler"}}))
    >>> o.edge_solref == (2 * o.timestep, 1.0)
    True
    """
    mesh = scene_mesh(scene) if mesh is None else mesh
    if masses is None:
        masses = vertex_masses(mesh, scene.material.density, scene.material.thickness)
    if k_edges is None:
        k_edges = fold_stiffness(scene, mesh)
    moving = moving_vertices(scene, mesh.pattern.num_vertices)
    m_min = float(masses[moving].min()) if moving.any() else float(masses.min())
    omegas: dict[str, float] = {}
    keys: dict[str, str] = {}
    n_act = len(scene.actuators)
    m_moving = float(masses[moving].sum()) + sum(o.mass for o in scene.objects if not o.fixed)
    kvs = {}
    for a in scene.actuators:
        m_a = max(m_moving / max(n_act, 1), m_min)
        label = f"actuator {a.name}"
        if a.kind == "position":
            omegas[label] = math.sqrt(a.kp / m_a)
            kvs[a.name] = a.kv if a.kv is not None else 2.0 * math.sqrt(a.kp * m_a)
        elif a.kind == "velocity":
            omegas[label] = a.kv / m_a
            kvs[a.name] = a.kv
        keys[label] = _actuator_key(scene, a.name)
    integ = scene.sim.integrator
    w_fold = fold_omega(scene, mesh, masses, moving, k_edges)
    holding = (integ == "discrete" and scene.material.in_plane == "inextensible"
               and not scene.actuators and scene.loading is None and not scene.joints
               and not any(not o.fixed for o in scene.objects)
               and bool((k_edges > 0).any())
               and bool(resting_springs(scene, mesh, k_edges)[k_edges > 0].all()))
    if w_fold > 0:
        omegas["fold springs"] = w_fold
        keys["fold springs"] = "folds"
    limits = {r: (FOLD_RAD_PER_STEP[integ] if r == "fold springs" else SERVO_RAD_PER_STEP) / w
              for r, w in omegas.items() if w > 0 and not (holding and r == "fold springs")}
    if integ in _EXPLICIT_LIMIT:
        w_stiff = stiffness_omega(scene, mesh, masses, moving, k_edges)
        if w_stiff > 0:
            label = "explicit stability (face bending, fold springs)"
            limits[label] = 0.5 * _EXPLICIT_LIMIT[integ] / w_stiff
            keys[label] = "sim.integrator"
        w_membrane = membrane_omega(scene, mesh, masses, moving)
        if w_membrane > 0:
            label = "explicit stability (elastic stretching)"
            limits[label] = 0.5 * _EXPLICIT_LIMIT[integ] / w_membrane
            keys[label] = "material.young"
    dt, reason, key = ACCURACY_CAP, f"accuracy cap {ACCURACY_CAP * 1e3:g} ms", None
    if holding:
        dt, reason = DISCRETE_CAP, f"discrete cap {DISCRETE_CAP * 1e3:g} ms"
        sag = sag_timestep(scene, mesh)
        if sag < dt:
            dt, reason, key = sag, "edge sag under the weight", "gravity"
    omega = max(omegas.values(), default=0.0)
    if limits and min(limits.values()) < dt:
        reason = min(limits, key=limits.get)
        dt, key = limits[reason], keys[reason]
    if scene.sim.duration / 50 < dt:
        dt, reason, key = scene.sim.duration / 50, "duration / 50", "sim.duration"
    dt = _round_down_125(dt)
    if scene.sim.timestep is not None:
        dt, reason, key = scene.sim.timestep, "scene", "sim.timestep"
    steps = scene.sim.duration / dt
    if steps > MAX_STEPS:
        remedy = {"sim.timestep": "raise sim.timestep or shorten sim.duration",
                  "sim.integrator": "use sim.integrator 'discrete' or lower "
                                    "material.face_rigidity",
                  "folds": "lower the fold springs' stiffness (folds)",
                  "material.young": "use sim.integrator 'discrete' (implicit stretching) or "
                                    "lower material.young",
                  "gravity": "shorten sim.duration"}.get(
            key, f"lower {key}" if key else "shorten sim.duration")
        raise SceneError(f"the step {dt:.3g} s (set by {reason}) needs {steps:.3g} steps for "
                         f"sim.duration {scene.sim.duration:g} s, more than {MAX_STEPS:.0e}; "
                         f"{remedy}, or set sim.timestep", key=key or "sim.duration")
    # a sheet holding its shape: near-hard edges and contacts at MuJoCo's default time
    # constant at every step (DISCRETE_CAP, holding_edge_solimp); otherwise the contacts'
    # time constant is kept at least 2 dt
    contact_tau = CONTACT_TIMECONST if holding else max(CONTACT_TIMECONST, 2 * dt)
    return DerivedOptions(timestep=dt, edge_solref=(EDGE_TIMECONST[integ] * dt, 1.0),
                          contact_solref=(contact_tau, 1.0), omega=omega, reason=reason,
                          key=key, kv=kvs,
                          edge_solimp=(holding_edge_solimp(mesh, dt, float(
                              np.linalg.norm(scene.gravity))) if holding else None))
