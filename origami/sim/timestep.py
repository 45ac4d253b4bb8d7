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
  rounded down to 1, 2 or 5 x 10^n.  The servos are critically damped, so resolving their
  time scale is enough.  Fold springs: the ``discrete`` integrator takes the force-free
  bending blocks (:mod:`origami.sim.bending`) implicitly and was measured stable far past
  ``omega dt = 1``; the rule :data:`FOLD_RAD_PER_STEP` is an accuracy rule (see there for
  the evidence).  With ``discrete`` face bending is not resolved
  (it is stable for it).  The explicit integrators must resolve it: ``dt <= 0.5 c /
  omega_max`` with ``c`` the integrator's stability limit for an undamped oscillator
  (semi-implicit Euler 2, RK4 2 sqrt(2)) and ``omega_max`` a Gershgorin bound on the
  stiffest bending mode (:func:`stiffness_omega`).
* Refusal: a step that would need more than :data:`MAX_STEPS` steps for ``sim.duration`` is
  refused with a :class:`~origami.errors.SceneError` naming the parameter that set it.
* Edge-length constraints: a critically damped ``solref = [tau, 1]`` with ``tau`` per
  integrator (:data:`EDGE_TIMECONST`): ``dt / 2`` for ``discrete`` (the constraint force is
  implicit there; MuJoCo's ``refsafe`` clamp is disabled), ``2 dt`` for the explicit ones
  (their damper is stable only for ``tau > dt``).
* Contacts: ``solref = [max(0.02, 2 dt), 1]``.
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
    "EDGE_TIMECONST",
    "FOLD_RAD_PER_STEP",
    "MAX_STEPS",
    "DerivedOptions",
    "derive_options",
    "fold_omega",
    "stiffness_omega",
]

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
#: ``benchmarks/bench_sim.py``), so stability does not bound it.  But at omega dt = 1 the
#: servo-driven validation cases lose accuracy (``degree4_flat_b0``: 0.76 degree against
#: the 0.5 degree tolerance), and a freely oscillating spring is damped numerically by
#: ~ pi omega dt per period; hence 0.05 (~15 % per period).  Set ``sim.timestep`` for speed:
#: the stable-dt table shows the error that buys.
FOLD_RAD_PER_STEP = {"discrete": 0.05, "euler": 0.05, "rk4": 0.05}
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
    omega : float
        Fastest resolved angular frequency, rad/s (0 without servos or springs).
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
    w_fold = fold_omega(scene, mesh, masses, moving, k_edges)
    if w_fold > 0:
        omegas["fold springs"] = w_fold
        keys["fold springs"] = "folds"
    integ = scene.sim.integrator
    limits = {r: (FOLD_RAD_PER_STEP[integ] if r == "fold springs" else SERVO_RAD_PER_STEP) / w
              for r, w in omegas.items() if w > 0}
    if integ in _EXPLICIT_LIMIT:
        w_stiff = stiffness_omega(scene, mesh, masses, moving, k_edges)
        if w_stiff > 0:
            label = "explicit stability (face bending, fold springs)"
            limits[label] = 0.5 * _EXPLICIT_LIMIT[integ] / w_stiff
            keys[label] = "sim.integrator"
    dt, reason, key = ACCURACY_CAP, f"accuracy cap {ACCURACY_CAP * 1e3:g} ms", None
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
                  "folds": "lower the fold springs' stiffness (folds)"}.get(
            key, f"lower {key}" if key else "shorten sim.duration")
        raise SceneError(f"the step {dt:.3g} s (set by {reason}) needs {steps:.3g} steps for "
                         f"sim.duration {scene.sim.duration:g} s, more than {MAX_STEPS:.0e}; "
                         f"{remedy}, or set sim.timestep", key=key or "sim.duration")
    return DerivedOptions(timestep=dt, edge_solref=(EDGE_TIMECONST[integ] * dt, 1.0),
                          contact_solref=(max(0.02, 2 * dt), 1.0), omega=omega, reason=reason,
                          key=key, kv=kvs)
