"""Validation cases: the MuJoCo sheet against ideal-origami theory.

How a motion case is driven
---------------------------
One face is pinned (its vertices sit on the world body, removing the rigid-body motions),
every fold is a free hinge except the *driven* folds, which are torsional springs whose
rest angle is ramped slowly (a smooth ``(1 - cos)`` ramp over ``drive_time``) through the
motion by rewriting their bending coefficients before every step (the same coefficients
:func:`origami.sim.build.fold_bending_block` writes).  A spring drive is internal to the
sheet, needs no external actuator and is exact for any fold direction.  The sheet starts
at rest in the theory's state at the first driving angle (a little off the flat state, so
that the branch is chosen), gravity is off, contact is off.

The comparison is made at the **measured** driving angles: the lag of the drive behind its
rest angle does not count as error; what counts is how far the other folds are from the
rigid-folding prediction for the driven folds' actual angles.  The errors therefore come
from the compliance of the edge constraints and of the faces (strain, face bending) and
from the inertial loads of a finite driving speed.

Each :class:`CaseResult` also reports the edge strain and face flatness (the isometry
assumptions) and the near-zero stiffness modes of the start shape with every fold free and
nothing pinned (:func:`origami.sim.modes.soft_modes`) next to the isometry count of the
theory (:func:`origami.kinematics.counting.dof_report`): ``soft_modes`` with the faces
kept as the model keeps them (quads with a diagonal stay planar through face bending,
compared with ``planar_faces_isometries``) and ``extra["soft_modes_bars"]`` with the edge
constraints alone (compared with ``isometries``).

Cases (:data:`CASES`)
---------------------
``degree4_flat_b0/b1``, ``degree4_generic_b0/b1``
    Degree-4 vertices, flat-foldable (60, 100, 120, 80) and generic (80, 100, 95, 85), on
    both branches; theory :func:`origami.kinematics.vertex.degree4_fold_angles`.
``miura_2x2``, ``miura_3x3``
    Miura-ori sheets; theory :func:`origami.kinematics.miura.miura_edge_fold_angles` at the
    folding parameter measured from a driven zigzag fold.
``waterbomb``
    The degree-6 waterbomb vertex (three degrees of freedom): three folds driven, the other
    three against :func:`origami.kinematics.vertex.solve_closure`.
``square_twist``
    Twisting the square twist (its four central creases driven together as mountains, the
    flat-foldable assignment) is not rigid: the theory
    (:func:`origami.kinematics.folding.rigid_fold_path`) must raise KinematicsError and the
    simulation must show strain or bent faces.
``square_twist_rigid_mode``
    With a *single* central crease driven the square twist folds rigidly, with a
    mountain-valley assignment that is not the flat-foldable one
    (:data:`TWIST_RIGID_SIGNS`); compared with ``rigid_fold_path`` on that branch.
``self_folding``, ``self_folding_unique_b0/b1``
    A flat-foldable degree-4 vertex with fold springs (rest angles thetabar) released from
    near flat: branch taken against the energy-gradient prediction
    (:func:`origami.kinematics.energy.select_branch`; the ``unique`` variants have rest
    angles along one branch's tangent, so Tachi & Hull's condition selects it alone), final
    angles against the energy minimum along that branch -- both of the quadratic energy
    ``1/2 sum k (theta - thetabar)^2`` and of the energy MuJoCo integrates, ``sum k (1 -
    cos(theta - thetabar))`` -- the two energies along the trajectory, and the work of
    MuJoCo's spring forces along the rigid branch against ``-k sin`` and ``-k (theta -
    thetabar)``.
``modes_*``
    Soft-mode counts of flat and folded sheets (degree-4, 3x3 Miura-ori, waterbomb).

Defaults and why
----------------
The sheet is 10 cm of 0.3 mm card (``Settings.size``); the driving spring's stiffness is
set so that the simulator's own estimate of its angular frequency
(:func:`origami.sim.build.derive_options`) is ``drive_omega = 100`` rad/s, and the rest
angle is ramped over 2 s; the simulator's derived timestep (``0.05 / omega`` = 0.5 ms) and
constraint solref (``dt / 2``) are used unchanged.  Measured (``benchmarks/
bench_extreme.py``): the degree-4 error scales with ``dt^2`` -- edge compliance under the
drive's prestress (MuJoCo's bending is not force-free at a folded rest angle, see
:mod:`origami.sim.modes`) -- 0.055 degree at 0.5 ms, 0.22 at 1 ms, 0.85 at 2 ms; the
Miura-ori's stays at 0.055 degree up to 2 ms.  A 1 m sheet of the same card folds its
quads instead of its creases (faces bend by ~80 degrees under the drive): rigid-face
theory does not apply there.

Examples
--------
>>> sorted(fast_cases())[:3]
['degree4_flat_b0', 'degree4_flat_b1', 'degree4_generic_b0']
>>> r = run_case("modes_degree4_flat")
>>> r.soft_modes, r.predicted_isometries, r.passed
(8, 8, True)
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

import mujoco
import numpy as np

from origami.errors import KinematicsError, OrigamiError, SceneError, SimulationError
from origami.kinematics.counting import dof_report
from origami.pattern import library
from origami.sim.build import (
    build_model,
    derive_options,
    fold_drive,
    triangulate_sheet,
    vertex_masses,
)
from origami.sim.modes import soft_modes
from origami.sim.run import Simulation
from origami.sim.scene import load_scene
from origami.validate.compare import (
    angle_errors,
    classify_branch,
    cosine_energy_minimum,
    energy_comparison,
)

__all__ = [
    "CASES",
    "QUICK_CASES",
    "Case",
    "CaseResult",
    "Settings",
    "fast_cases",
    "run_case",
    "run_cases",
    "standard_cases",
]


# ----------------------------------------------------------------------------- settings
@dataclasses.dataclass(frozen=True)
class Settings:
    """Simulation settings a case runs with (``None``: the package default).

    Attributes
    ----------
    timestep : float or None
        Step (s); None derives it (:func:`origami.sim.build.derive_options`).
    integrator : {"discrete", "euler"}
    solver : {"CG", "Newton"}
    iterations : int
        Constraint solver iterations.
    tolerance : float or None
        MuJoCo solver tolerance (``opt.tolerance``; None keeps MuJoCo's 1e-8).
    edge_solref : (2,) float or None
        Solref of the edge-length constraints (time constant, damping ratio; or negative
        stiffness, damping); None keeps the builder's ``[2 dt, 1]``.
    face_rigidity : float
        Factor on the face bending stiffness (``material.face_rigidity``).
    young, thickness, density : float or None
        Material overrides (Pa, m, kg/m^3).
    max_area : float or None
        Mesh refinement: largest triangle area as a fraction of the sheet's area
        (``pattern.mesh.max_area``).
    layout : {"single", "per_face"}
    size : float
        Sheet size in metres (the pattern is scaled so that its largest extent is ``size``;
        default 10 cm, a paper model: a 1 m sheet of 0.3 mm card has faces so floppy that
        its bending modes are slower than any practical drive).
    drive_time : float or None
        Duration of the driving ramp (s); None uses the case's default (quasi-static).
    drive_omega : float
        Angular frequency (rad/s) of the driving springs on the lightest vertex.
    spring_omega : float
        Angular frequency (rad/s) of the self-folding fold springs on the lightest vertex
        (their prestress strains the soft edge constraints by about ``(omega * 2 dt)^2``).
    samples : int
        Number of comparison samples over the motion.
    """

    timestep: float | None = None
    integrator: str = "discrete"
    solver: str = "CG"
    iterations: int = 100
    tolerance: float | None = None
    edge_solref: tuple | None = None
    face_rigidity: float = 1.0
    young: float | None = None
    thickness: float | None = None
    density: float | None = None
    max_area: float | None = None
    layout: str = "single"
    size: float = 0.1
    drive_time: float | None = None
    drive_omega: float = 100.0
    spring_omega: float = 20.0
    samples: int = 60

    def replace(self, **changes) -> Settings:
        """A copy with some fields changed (unknown names raise TypeError).

        >>> Settings().replace(timestep=1e-3).timestep
        0.001
        """
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """Plain dict (JSON-ready)."""
        d = dataclasses.asdict(self)
        if d["edge_solref"] is not None:
            d["edge_solref"] = list(d["edge_solref"])
        return d


def _settings(settings) -> Settings:
    if settings is None:
        return Settings()
    if isinstance(settings, Settings):
        return settings
    if isinstance(settings, dict):
        unknown = set(settings) - {f.name for f in dataclasses.fields(Settings)}
        if unknown:
            raise SceneError(f"unknown settings {sorted(unknown)}; accepted: "
                             f"{[f.name for f in dataclasses.fields(Settings)]}",
                             key="settings")
        return Settings(**settings)
    raise SceneError(f"settings must be a Settings or a dict, got {type(settings).__name__}",
                     key="settings")


# ----------------------------------------------------------------------------- results
@dataclasses.dataclass(eq=False)
class CaseResult:
    """Outcome of one validation case.

    Attributes
    ----------
    case, kind, description : str
        ``kind`` is ``motion``, ``not_rigid``, ``self_folding`` or ``modes``.
    max_error_deg, rms_error_deg : float or None
        Fold angles against theory over the whole motion (None where nothing is compared).
    max_strain : float or None
        Largest absolute edge strain seen.
    max_flatness_deg : float or None
        Largest change of a panel dihedral inside a face (degrees).
    soft_modes, predicted_isometries : int or None
        Near-zero stiffness modes of the simulated start shape and the theory's count.
    wall_time_s : float
        Wall time of the whole case (build, run, theory, modes).
    steps : int
        Simulation steps.
    tolerance_deg : float or None
        The case's stated tolerance on ``max_error_deg``.
    passed : bool or None
        Every check of the case held (see ``checks``).
    checks : dict of str -> bool
    theory : str
        What the theory says (``rigidly foldable`` or the KinematicsError message).
    settings : dict
    extra : dict
        Case-specific figures (branches, energies, spectra, ...).
    series : dict of str -> ndarray
        ``time`` (S,), ``driving_deg`` (S, d), ``simulated_deg`` and ``predicted_deg``
        (S, N), ``strain`` (S,), ``flatness_deg`` (S,), ``driven_edges`` (d,),
        ``compared_edges`` (N,), and for modes cases ``eigenvalues``.
    error : str or None
        The SimulationError message when the run went unstable.
    """

    case: str
    kind: str
    description: str = ""
    max_error_deg: float | None = None
    rms_error_deg: float | None = None
    max_strain: float | None = None
    max_flatness_deg: float | None = None
    soft_modes: int | None = None
    predicted_isometries: int | None = None
    wall_time_s: float = 0.0
    steps: int = 0
    tolerance_deg: float | None = None
    passed: bool | None = None
    checks: dict = dataclasses.field(default_factory=dict)
    theory: str = ""
    settings: dict = dataclasses.field(default_factory=dict)
    extra: dict = dataclasses.field(default_factory=dict)
    series: dict = dataclasses.field(default_factory=dict)
    error: str | None = None

    def to_dict(self, *, series: bool = False) -> dict:
        """JSON-ready dict (``series`` as lists when asked)."""
        out = {
            "case": self.case, "kind": self.kind, "description": self.description,
            "max_error_deg": _num(self.max_error_deg), "rms_error_deg": _num(self.rms_error_deg),
            "max_strain": _num(self.max_strain), "max_flatness_deg": _num(self.max_flatness_deg),
            "soft_modes": self.soft_modes, "predicted_isometries": self.predicted_isometries,
            "wall_time_s": round(float(self.wall_time_s), 4), "steps": int(self.steps),
            "tolerance_deg": self.tolerance_deg, "passed": self.passed,
            "checks": {k: bool(v) for k, v in self.checks.items()}, "theory": self.theory,
            "settings": self.settings, "extra": _jsonable(self.extra), "error": self.error,
        }
        if series:
            out["series"] = _jsonable(self.series)
        return out


def _num(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (float, np.floating)):
        return _num(x)
    return x


# ----------------------------------------------------------------------------- cases
@dataclasses.dataclass(frozen=True)
class Case:
    """A named validation case.

    Attributes
    ----------
    name, kind, description : str
    run : callable
        ``run(settings: Settings) -> CaseResult``.
    fast : bool
        Part of :func:`fast_cases` (the test subset).
    tolerance_deg : float or None
    """

    name: str
    kind: str
    description: str
    run: Callable
    fast: bool = True
    tolerance_deg: float | None = None


@dataclasses.dataclass(frozen=True)
class _Motion:
    """Internal description of a driven motion."""

    name: str
    pattern: dict                 # scene "pattern" entry
    cp: object                    # flat CreasePattern
    start: np.ndarray             # (E,) start fold angles (rad)
    pinned: tuple                 # pinned vertices
    driven: tuple                 # driven edges
    schedule: Callable            # s in [0, 1] -> (d,) rest angles
    compared: tuple               # compared edges
    predict: Callable             # (S, d) measured driven -> (S, N) predicted compared
    drive_time: float = 2.0
    max_strain: float = 0.05


def _smooth(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return 0.5 - 0.5 * math.cos(math.pi * s)


def _scene_doc(mo: _Motion, st: Settings, *, springs: dict, pinned=True, duration=1.0,
               max_strain=0.05) -> dict:
    """Scene document of a motion: ``springs`` maps edge -> (k, rest_deg)."""
    fa = {str(e): float(np.degrees(a)) for e, a in enumerate(mo.start)
          if np.isfinite(a) and mo.cp.edges_assignment[e] in ("M", "V", "U")}
    material: dict = {"face_rigidity": float(st.face_rigidity)}
    for k in ("young", "thickness", "density"):
        if getattr(st, k) is not None:
            material[k] = float(getattr(st, k))
    pat = dict(mo.pattern)
    pat["scale"] = _scale(mo, st)
    if st.max_area is not None:
        xy = mo.cp.vertices_coords[:, :2]
        area = float(np.ptp(xy[:, 0]) * np.ptp(xy[:, 1])) * _scale(mo, st) ** 2 or 1.0
        pat["mesh"] = {"max_area": float(st.max_area) * area}
    sim = {"duration": float(duration), "integrator": st.integrator, "solver": st.solver,
           "iterations": int(st.iterations), "layout": st.layout, "record": [],
           "max_strain": float(max_strain)}
    if st.timestep is not None:
        sim["timestep"] = float(st.timestep)
    doc = {"version": 1, "name": mo.name, "pattern": pat, "shape": {"fold_angles": fa},
           "material": material, "gravity": [0.0, 0.0, 0.0], "sim": sim,
           "folds": {"default": {"model": "free"},
                     "edges": {str(e): {"model": "spring", "stiffness": float(k),
                                        "rest_angle": float(r)}
                               for e, (k, r) in springs.items()}}}
    if pinned and mo.pinned:
        doc["joints"] = [{"vertices": [int(v) for v in mo.pinned], "type": "pinned"}]
    return doc


def _scale(mo: _Motion, st: Settings) -> float:
    """Factor from the library pattern's units to metres (largest extent = st.size)."""
    ext = float(np.ptp(mo.cp.vertices_coords, axis=0).max()) or 1.0
    if not (math.isfinite(st.size) and st.size > 0):
        raise SceneError(f"size must be a positive length in metres, got {st.size!r}",
                         key="settings.size")
    return float(st.size) / ext


def _tune_model(m: mujoco.MjModel, st: Settings) -> None:
    if st.tolerance is not None:
        m.opt.tolerance = float(st.tolerance)
    if st.edge_solref is not None:
        for i in range(m.neq):
            if int(m.eq_type[i]) == int(mujoco.mjtEq.mjEQ_FLEX):
                m.eq_solref[i] = np.asarray(st.edge_solref, dtype=float)


def _drive_stiffness(mo: _Motion, st: Settings) -> float:
    """k = omega^2 m_min h_min^2 over the driven folds (N m / rad)."""
    # the unrefined sheet: refinement vertices are not what the drive moves (their small
    # masses and flap heights would make the drive too weak to be quasi-static)
    sc = _scale(mo, st)
    mesh = triangulate_sheet(mo.cp.replace(vertices_coords=mo.cp.vertices_coords * sc))
    density = 800.0 if st.density is None else st.density
    thickness = 3e-4 if st.thickness is None else st.thickness
    masses = vertex_masses(mesh, density, thickness)
    x = mesh.pattern.vertices_coords
    ev = mesh.pattern.edges_vertices
    hs = []
    for e in mo.driven:
        a, b = ev[e]
        length = float(np.linalg.norm(x[b] - x[a]))
        tri = np.flatnonzero([(a in t) and (b in t) for t in mesh.triangles.tolist()])
        for t in tri:
            opp = [v for v in mesh.triangles[t] if v not in (a, b)][0]
            hs.append(float(np.linalg.norm(np.cross(x[b] - x[a], x[opp] - x[a]))) / length)
    return float(st.drive_omega**2 * masses.min() * min(hs) ** 2)


def _calibrate(k: float, doc_for_k: Callable, omega: float) -> float:
    """Rescale a fold-spring stiffness so that the simulator's own estimate of the springs'
    angular frequency (:func:`origami.sim.build.derive_options`, which sets the derived
    timestep) equals ``omega``; ``k`` unchanged if the simulator reports none."""
    if k <= 0 or omega <= 0:
        return k
    got = float(derive_options(load_scene(doc_for_k(k)))["omega"])
    if not (math.isfinite(got) and got > 0):
        return k
    return float(k * (omega / got) ** 2)


def _bending_blocks(doc_for, driven, m_base) -> list:
    """For each driven edge: (addresses, Bc, Bs) with block(theta) = cos Bc + sin Bs."""
    base = np.asarray(m_base.flex_bending).copy()
    out = []
    for e in driven:
        m90 = build_model(load_scene(doc_for({e: 90.0}))).model
        b90 = np.asarray(m90.flex_bending)
        if b90.shape != base.shape:
            raise SimulationError(f"internal: models of the drive of edge {e} differ in layout")
        diff = np.flatnonzero(np.abs(b90 - base) > 1e-300)
        blocks = np.unique(diff // 17)
        if len(blocks) == 0:
            raise SimulationError(f"edge {e}: its fold spring has no bending coefficients to "
                                  "drive (is it a fold between two triangles?)")
        adr = (blocks[:, None] * 17 + np.arange(17)[None, :]).ravel()
        bc = base[adr]
        c90, s90 = math.cos(math.pi / 2), math.sin(math.pi / 2)
        bs = (b90[adr] - c90 * bc) / s90
        out.append((adr, bc, bs))
    return out


def _edge_lookup(built) -> dict:
    src = built.mesh.source_edge[built.fold_edges]
    return {int(e): i for i, e in enumerate(src) if e >= 0}


def _modes_for(doc: dict, cp_positions, *, extra: dict) -> tuple:
    """Soft modes of the scene ``doc`` with nothing pinned and free folds.

    Returns ``(count, predicted, spectrum)``: the near-zero modes with the faces as the
    model keeps them against the theory's ``planar_faces_isometries`` of the pattern at its
    start positions; ``extra`` gets the edge-constraint-only count against the isometries of
    the simulated triangulation (which includes refinement vertices).
    """
    d = dict(doc)
    d.pop("joints", None)
    d["folds"] = {"default": {"model": "free"}}
    built = build_model(load_scene(d))
    res = soft_modes(built)
    rep = dof_report(cp_positions)
    tri = built.mesh.pattern
    rep_bars = dof_report(tri.replace(vertices_coords=built.start)) if (
        tri.num_vertices != cp_positions.num_vertices) else rep
    extra.update({
        "soft_modes_bars": res.constraint_count,
        "predicted_isometries_bars": rep_bars["isometries"],
        "mode_gap": res.gap, "mode_gap_bars": res.constraint_gap, "modes_ambiguous":
        res.ambiguous, "theory_flat": rep["flat"], "theory_predicted": rep["predicted"]})
    return res.count, int(rep["planar_faces_isometries"]), res


def _run_motion(mo: _Motion, st: Settings, *, tolerance: float | None, kind: str = "motion",
                description: str = "", theory: str = "rigidly foldable") -> CaseResult:
    t0 = time.perf_counter()
    drive_time = mo.drive_time if st.drive_time is None else float(st.drive_time)
    rest0 = mo.schedule(0.0)

    def doc_for(rest_deg: dict, k_drive: float | None = None) -> dict:
        kk = k if k_drive is None else k_drive
        springs = {e: (kk, rest_deg.get(e, 0.0)) for e in mo.driven}
        return _scene_doc(mo, st, springs=springs, duration=drive_time,
                          max_strain=mo.max_strain)

    k = _calibrate(_drive_stiffness(mo, st), lambda kk: doc_for({}, kk), st.drive_omega)

    result = CaseResult(case=mo.name, kind=kind, description=description,
                        tolerance_deg=tolerance, settings=st.to_dict(), theory=theory)
    built = build_model(load_scene(doc_for({})))
    _tune_model(built.model, st)
    drive = fold_drive(built, mo.driven)  # force-free at every rest angle
    sim = Simulation(built)
    m = sim.model
    lookup = _edge_lookup(built)
    try:
        idx_d = [lookup[int(e)] for e in mo.driven]
        idx_c = [lookup[int(e)] for e in mo.compared]
    except KeyError as exc:
        raise SimulationError(f"edge {exc.args[0]} is not a fold of the built sheet") from None

    def set_drive(s: float) -> None:
        drive(m, mo.schedule(_smooth(s)))

    set_drive(0.0)
    dt = sim.timestep
    nsteps = max(1, int(math.ceil(drive_time / dt - 1e-9)))
    every = max(1, nsteps // max(int(st.samples), 1))
    rec_t, rec_d, rec_c, rec_strain, rec_flat = [], [], [], [], []

    def record():
        fa = sim.fold_angles()
        rec_t.append(sim.time)
        rec_d.append(fa[idx_d])
        rec_c.append(fa[idx_c])
        rec_strain.append(float(np.abs(sim.edge_strain()).max(initial=0.0)))
        rec_flat.append(float(np.degrees(sim.face_flatness().max(initial=0.0))))

    record()
    done = 0
    try:
        while done < nsteps:
            n = min(every, nsteps - done)
            for _ in range(n):
                set_drive(sim.time / drive_time)
                sim.step(1, check=False)
            done += n
            sim.check()
            record()
    except SimulationError as exc:
        result.error = str(exc)
    result.steps = done
    drv = np.array(rec_d)
    simc = np.array(rec_c)
    result.max_strain = float(max(rec_strain))
    result.max_flatness_deg = float(max(rec_flat))
    result.series = {"time": np.array(rec_t), "driving_deg": np.degrees(drv),
                     "simulated_deg": np.degrees(simc), "strain": np.array(rec_strain),
                     "flatness_deg": np.array(rec_flat), "driven_edges": np.array(mo.driven),
                     "compared_edges": np.array(mo.compared),
                     "rest_deg": np.degrees(np.array([mo.schedule(_smooth(t / drive_time))
                                                      for t in rec_t]))}
    result.extra["drive_stiffness"] = k
    result.extra["timestep"] = dt
    result.extra["drive_time"] = drive_time
    result.extra["start_rest_deg"] = np.degrees(np.asarray(rest0)).tolist()
    if mo.predict is not None and result.error is None:
        pred = mo.predict(drv)
        result.series["predicted_deg"] = np.degrees(pred)
        err = angle_errors(simc, pred)
        result.max_error_deg = err["max_error_deg"]
        result.rms_error_deg = err["rms_error_deg"]
        result.extra["per_fold_max_error_deg"] = err["per_fold_max_deg"]
        result.extra["driving_range_deg"] = [float(np.degrees(drv).min()),
                                             float(np.degrees(drv).max())]
    x0 = built.start[: mo.cp.num_vertices]
    count, pred_iso, _ = _modes_for(doc_for({}), mo.cp.replace(vertices_coords=x0),
                                    extra=result.extra)
    result.soft_modes, result.predicted_isometries = count, pred_iso
    result.checks["soft_modes_exact"] = count == pred_iso
    result.checks["soft_modes_bars_exact"] = (result.extra["soft_modes_bars"]
                                              == result.extra["predicted_isometries_bars"])
    if kind == "motion":
        result.checks["stable"] = result.error is None
        if tolerance is not None and result.max_error_deg is not None:
            result.checks["within_tolerance"] = result.max_error_deg <= tolerance
    result.passed = all(result.checks.values()) if result.checks else None
    result.wall_time_s = time.perf_counter() - t0
    return result


# ----------------------------------------------------------------------------- degree 4
def _degree4_motion(name, sectors_deg, branch, *, driving_fold=0, start_deg=10.0,
                    end_deg=170.0, drive_time=2.0) -> _Motion:
    from origami.kinematics.vertex import degree4_fold_angles

    s = np.radians(sectors_deg)
    cp = library.degree4_vertex(sectors_deg, assignments="UUUU")
    # the branch may end at a dead point before end_deg: stop 2 degrees before it
    grid = np.radians(np.linspace(start_deg, end_deg, 321))
    vals = degree4_fold_angles(s, grid, driving_fold, branch)
    finite = np.isfinite(vals).all(axis=1)
    if not finite[0]:
        raise KinematicsError(f"{name}: branch {branch} does not reach {start_deg} degrees")
    last = int(np.flatnonzero(~finite)[0]) - 1 if (~finite).any() else len(grid) - 1
    hi = float(grid[last]) - (math.radians(2.0) if last < len(grid) - 1 else 0.0)
    lo = math.radians(start_deg)
    start = np.full(cp.num_edges, np.nan)
    start[:4] = degree4_fold_angles(s, lo, driving_fold, branch)
    others = tuple(i for i in range(4) if i != driving_fold)

    def predict(drv):
        full = degree4_fold_angles(s, np.clip(drv[:, 0], -2 * np.pi + 1e-12, 2 * np.pi),
                                   driving_fold, branch)
        return np.atleast_2d(full)[:, list(others)]

    # pin the face between creases driving_fold and driving_fold + 1 (vertices 0, d+1, d+2)
    pinned = (0, driving_fold + 1, (driving_fold + 1) % 4 + 1)
    return _Motion(name=name, pattern={"library": "degree4_vertex", "params": {
        "sector_angles": list(map(float, sectors_deg)), "assignments": "UUUU"}}, cp=cp,
        start=start, pinned=pinned, driven=(driving_fold,),
        schedule=lambda u: np.array([lo + (hi - lo) * u]), compared=others, predict=predict,
        drive_time=drive_time)


def _degree4_case(name, sectors, branch, desc):
    def run(st):
        return _run_motion(_degree4_motion(name, sectors, branch), st, tolerance=0.5,
                           description=desc)
    return Case(name, "motion", desc, run, fast=True, tolerance_deg=0.5)


# ----------------------------------------------------------------------------- Miura
def _miura_motion(name, m, n, alpha_deg=60.0, start_deg=5.0, end_deg=80.0,
                  drive_time=2.0) -> _Motion:
    from origami.kinematics.miura import miura_edge_fold_angles, miura_theta

    cp = library.miura_ori(m, n, sector_angle=alpha_deg, folded=False)
    alpha = math.radians(alpha_deg)
    start = miura_edge_fold_angles(cp, alpha, math.radians(start_deg))
    x = cp.vertices_coords
    ev = cp.edges_vertices
    fold = np.isin(cp.edges_assignment, ("M", "V"))
    zig = fold & (np.abs(x[ev[:, 1], 0] - x[ev[:, 0], 0]) > 1e-9)
    centre = x.mean(axis=0)
    mid = 0.5 * (x[ev[:, 0]] + x[ev[:, 1]])
    dist = np.linalg.norm(mid - centre, axis=1)
    drive = int(np.flatnonzero(zig)[np.argmin(dist[zig])])
    sign = 1.0 if cp.edges_assignment[drive] == "V" else -1.0
    compared = tuple(int(e) for e in np.flatnonzero(fold) if e != drive)
    # pin the face nearest the centre
    fc = np.array([x[list(f)].mean(axis=0) for f in cp.faces_vertices])
    face = cp.faces_vertices[int(np.argmin(np.linalg.norm(fc - centre, axis=1)))]
    lo, hi = 2 * math.radians(start_deg), 2 * math.radians(end_deg)

    def predict(drv):
        out = []
        for z in drv[:, 0]:
            th = float(miura_theta(alpha, zigzag=min(abs(float(z)), math.pi)))
            out.append(miura_edge_fold_angles(cp, alpha, th)[list(compared)])
        return np.array(out)

    return _Motion(name=name, pattern={"library": "miura_ori", "params": {
        "m": m, "n": n, "sector_angle": alpha_deg, "folded": False}}, cp=cp, start=start,
        pinned=tuple(int(v) for v in face), driven=(drive,),
        schedule=lambda u: np.array([sign * (lo + (hi - lo) * u)]), compared=compared,
        predict=predict, drive_time=drive_time)


def _miura_case(name, m, n, fast):
    desc = f"{m}x{n} Miura-ori (60 deg), zigzag fold driven 10..160 deg"

    def run(st):
        return _run_motion(_miura_motion(name, m, n), st, tolerance=0.5, description=desc)
    return Case(name, "motion", desc, run, fast=fast, tolerance_deg=0.5)


# ----------------------------------------------------------------------------- waterbomb
def _waterbomb_motion(name="waterbomb", drive_time=2.0) -> _Motion:
    from origami.kinematics.vertex import solve_closure

    cp = library.waterbomb_vertex()
    sectors = np.radians([45.0, 90.0, 45.0, 45.0, 90.0, 45.0])
    # alternate creases as coordinates: their closure Jacobian of the other three is
    # well conditioned along the whole symmetric motion (smallest singular value >= 0.13)
    driven = (0, 2, 4)
    compared = (1, 3, 5)

    def symmetric(valley):
        """The symmetric state with every valley at ``valley`` (mountains from closure)."""
        guess = np.array([-valley, valley, valley, -valley, valley, valley])
        return solve_closure(sectors, guess, fixed=[1, 2, 4, 5])

    lo_state = symmetric(math.radians(15.0))
    hi_state = symmetric(math.radians(120.0))
    # an asymmetric path: the three driven folds move at different rates
    lo_d = lo_state[list(driven)]
    hi_d = hi_state[list(driven)] * np.array([1.0, 0.9, 1.0])

    def schedule(u):
        return lo_d + (hi_d - lo_d) * u

    start = np.full(cp.num_edges, np.nan)
    start[:6] = lo_state

    def predict(drv):
        out, prev = [], lo_state.copy()
        for row in drv:
            guess = prev.copy()
            guess[list(driven)] = row
            prev = solve_closure(sectors, guess, fixed=list(driven), tol=1e-13)
            out.append(prev[list(compared)])
        return np.array(out)

    return _Motion(name=name, pattern={"library": "waterbomb_vertex", "params": {}}, cp=cp,
                   start=start, pinned=(0, 1, 2), driven=driven, schedule=schedule,
                   compared=compared, predict=predict, drive_time=drive_time)


def _waterbomb_case():
    desc = "waterbomb vertex (degree 6, 3 dof): folds 0, 2, 4 driven, 1, 3, 5 against closure"

    def run(st):
        return _run_motion(_waterbomb_motion(), st, tolerance=0.5, description=desc)
    return Case("waterbomb", "motion", desc, run, fast=False, tolerance_deg=0.5)


# ----------------------------------------------------------------------------- square twist
#: strain / face-flatness levels that count as "the sheet had to deform" (a rigidly foldable
#: sheet under the same drive stays below 1e-4 strain and 0.1 degree)
TWIST_STRAIN = 1e-3
TWIST_FLATNESS_DEG = 1.0


def _square_twist_case():
    desc = ("square twist (30 deg) twisting: the four central creases driven together to "
            "-60 deg (mountains, the flat-foldable assignment); theory must refuse, "
            "simulation must strain or bend faces")

    def run(st):
        from origami.kinematics import folding
        from origami.kinematics.folding import rigid_fold_path

        # (renamed from flat_branches in the kinematics module; accept either)
        flat_tangents = getattr(folding, "flat_fold_tangents", None) or folding.flat_branches

        t0 = time.perf_counter()
        cp = library.square_twist()
        target = -math.radians(60.0)
        signs = np.where(cp.edges_assignment == "V", 1.0,
                         np.where(cp.edges_assignment == "M", -1.0, 0.0))
        theory = "rigidly foldable"
        refused = False
        try:
            rigid_fold_path(cp, dict.fromkeys(range(4), target), steps=20, signs=signs)
        except KinematicsError as exc:
            theory = f"not rigidly foldable (KinematicsError: {exc})"
            refused = True
        # the other rigid modes of the twist (other mountain-valley assignments)
        lines = flat_tangents(cp)
        hinge = np.isfinite(lines).any(axis=0)
        match = [bool(np.all(np.sign(np.nan_to_num(r))[hinge] * signs[hinge] > 0) or np.all(
            np.sign(np.nan_to_num(r))[hinge] * signs[hinge] < 0)) for r in lines]
        start = np.zeros(cp.num_edges)
        start[cp.edges_assignment == "B"] = np.nan
        centre = cp.vertices_coords.mean(axis=0)
        fc = np.array([cp.vertices_coords[list(f)].mean(axis=0) for f in cp.faces_vertices])
        centre_face = int(np.argmin(np.linalg.norm(fc - centre, axis=1)))
        folds = [int(e) for e in np.flatnonzero(np.isin(cp.edges_assignment, ("M", "V")))]
        mo = _Motion(name="square_twist", pattern={"library": "square_twist", "params": {}},
                     cp=cp, start=start,
                     pinned=tuple(int(v) for v in cp.faces_vertices[centre_face][:3]),
                     driven=(0, 1, 2, 3), schedule=lambda u: np.full(4, target * u),
                     compared=tuple(e for e in folds if e > 3), predict=None, drive_time=2.0,
                     max_strain=0.5)
        res = _run_motion(mo, st, tolerance=None, kind="not_rigid", description=desc,
                          theory=theory)
        res.checks["theory_refuses"] = refused
        deformed = (res.max_strain >= TWIST_STRAIN) or (res.max_flatness_deg
                                                          >= TWIST_FLATNESS_DEG)
        res.checks["simulation_deforms"] = bool(deformed)
        res.extra["final_driven_deg"] = res.series["driving_deg"][-1].tolist()
        res.extra["final_rest_deg"] = res.series["rest_deg"][-1].tolist()
        res.extra["flat_branch_lines"] = int(len(lines))
        res.extra["branches_with_assignment_signs"] = int(sum(match))
        res.passed = all(res.checks.values())
        res.wall_time_s = time.perf_counter() - t0
        return res

    return Case("square_twist", "not_rigid", desc, run, fast=True)


#: fold signs (edges 0-11: the central square, then each corner's valley and mountain) of a
#: rigid mode of the square twist with a mountain-valley assignment that is not the
#: flat-foldable one: what the simulation follows when one central crease is driven
TWIST_RIGID_SIGNS = (-1, 1, 1, -1, 1, -1, -1, -1, -1, 1, 1, 1)


def _twist_rigid_motion(name="square_twist_rigid_mode") -> _Motion:
    from origami.kinematics.folding import rigid_fold_path

    cp = library.square_twist()
    signs = np.zeros(cp.num_edges)
    signs[:12] = TWIST_RIGID_SIGNS
    path = rigid_fold_path(cp, {0: -math.radians(100.0)}, steps=200, signs=signs)
    drive_path = path.fold_angles[:, 0]
    folds = [int(e) for e in np.flatnonzero(np.isin(cp.edges_assignment, ("M", "V")))]
    compared = tuple(e for e in folds if e != 0)
    lo, hi = -math.radians(5.0), -math.radians(90.0)
    start = np.array([np.interp(-lo, -drive_path, path.fold_angles[:, e])
                      if cp.edges_assignment[e] in ("M", "V") else np.nan
                      for e in range(cp.num_edges)])

    def predict(drv):
        x = -drv[:, 0]
        return np.column_stack([np.interp(x, -drive_path, path.fold_angles[:, e],
                                          left=np.nan, right=np.nan) for e in compared])

    centre = cp.vertices_coords.mean(axis=0)
    fc = np.array([cp.vertices_coords[list(f)].mean(axis=0) for f in cp.faces_vertices])
    far = int(np.argmax(np.linalg.norm(fc - centre, axis=1)))
    return _Motion(name=name, pattern={"library": "square_twist", "params": {}}, cp=cp,
                   start=start, pinned=tuple(int(v) for v in cp.faces_vertices[far][:3]),
                   driven=(0,), schedule=lambda u: np.array([lo + (hi - lo) * u]),
                   compared=compared, predict=predict, drive_time=2.0)


def _twist_rigid_case():
    desc = ("square twist (30 deg) with one central crease driven to -90 deg: it folds "
            "rigidly with a non-flat-foldable assignment (TWIST_RIGID_SIGNS), against "
            "rigid_fold_path on that branch")

    def run(st):
        return _run_motion(_twist_rigid_motion(), st, tolerance=0.5, description=desc)

    return Case("square_twist_rigid_mode", "motion", desc, run, fast=True, tolerance_deg=0.5)


# ----------------------------------------------------------------------------- self-folding
SELF_FOLD_SECTORS = (60.0, 100.0, 120.0, 80.0)
#: rest angles (degrees) of the self-folding case: near branch 1's state at 90 degrees but
#: not on it, so the quadratic and the cosine energies have different minima
SELF_FOLD_REST = (100.0, -75.0, 80.0, 70.0)


def _self_folding_case(name="self_folding", rest_deg=SELF_FOLD_REST, note=""):
    desc = ("degree-4 vertex (60,100,120,80) with fold springs released near flat: branch "
            "vs energy gradient, final angles vs energy minimum, quadratic vs MuJoCo energy"
            + note)

    def run(st):
        rest = rest_deg() if callable(rest_deg) else rest_deg
        return _run_self_folding(st, desc, rest_deg=rest, name=name)

    return Case(name, "self_folding", desc, run, fast=True, tolerance_deg=0.5)


def _tangent_rest(label: int, peak_deg: float = 90.0):
    """Rest angles along branch ``label``'s flat-state tangent (largest = ``peak_deg``):
    the gradient is then perpendicular to the other branch (Tachi & Hull)."""
    from origami.kinematics.vertex import degree4_branches

    t = degree4_branches(np.radians(SELF_FOLD_SECTORS))[label].tangent
    return tuple(float(x) for x in peak_deg * t / np.abs(t).max())


def _run_self_folding(st: Settings, desc: str, *, rest_deg=SELF_FOLD_REST,
                      duration: float | None = None, name: str = "self_folding") -> CaseResult:
    from origami.kinematics.energy import branch_energy_minimum, select_branch
    from origami.kinematics.vertex import degree4_branches, degree4_fold_angles

    t0 = time.perf_counter()
    sectors = np.radians(SELF_FOLD_SECTORS)
    cp = library.degree4_vertex(SELF_FOLD_SECTORS, assignments="UUUU")
    tb = np.radians(np.asarray(rest_deg, dtype=float))
    brs = degree4_branches(sectors)
    mo = _Motion(name=name, pattern={"library": "degree4_vertex", "params": {
        "sector_angles": list(SELF_FOLD_SECTORS), "assignments": "UUUU"}}, cp=cp,
        start=np.full(cp.num_edges, np.nan), pinned=(0, 1, 2), driven=(), schedule=None,
        compared=(0, 1, 2, 3), predict=None)
    # springs of equal stiffness on all four folds (omega on the lightest vertex)
    mo_k = dataclasses.replace(mo, driven=(0, 1, 2, 3))
    def doc_k(kk):
        return _scene_doc(mo, st, springs={e: (kk, float(rest_deg[e])) for e in range(4)},
                          duration=2.0 if duration is None else duration)

    k = _calibrate(_drive_stiffness(mo_k, st.replace(drive_omega=st.spring_omega)), doc_k,
                   st.spring_omega)
    doc = doc_k(k)
    # near flat: the two free vertices lifted by 1e-3 of the size (a z offset that is not a
    # state of either branch; the start shape's angle defect at the vertex is ~1e-6 rad)
    sc = _scale(mo, st)
    lift = 1e-3 * float(st.size)
    doc["shape"] = {"vertices": {str(v): [float(c) * sc for c in cp.vertices_coords[v, :2]]
                                 + [lift] for v in (3, 4)}}
    result = CaseResult(case=name, kind="self_folding", description=desc,
                        tolerance_deg=0.5, settings=st.to_dict(), theory="rigidly foldable")
    built = build_model(load_scene(doc))
    _tune_model(built.model, st)
    sim = Simulation(built)
    m, d = sim.model, sim.data
    lookup = _edge_lookup(built)
    idx = [lookup[e] for e in range(4)]
    # mass-proportional damping, critical for the spring frequency
    dof_mass = np.zeros(m.nv)
    for v, dofs in enumerate(built.vertex_qpos):
        for adr, _ax in dofs:
            dof_mass[adr] = built.masses[v]
    c = st.spring_omega  # damping ratio about 1/2 for the spring mode
    total = 2.0 if duration is None else duration
    dt = sim.timestep
    nsteps = max(1, int(math.ceil(total / dt - 1e-9)))
    every = max(1, nsteps // max(st.samples, 1))
    rec_t, rec_a, rec_s, rec_f = [], [], [], []

    def record():
        rec_t.append(sim.time)
        rec_a.append(sim.fold_angles()[idx])
        rec_s.append(float(np.abs(sim.edge_strain()).max(initial=0.0)))
        rec_f.append(float(np.degrees(sim.face_flatness().max(initial=0.0))))

    record()
    done = 0
    try:
        while done < nsteps:
            n = min(every, nsteps - done)
            for _ in range(n):
                d.qfrc_applied[:] = -c * dof_mass * d.qvel
                sim.step(1, check=False)
            done += n
            sim.check()
            record()
    except SimulationError as exc:
        result.error = str(exc)
    result.steps = done
    ang = np.array(rec_a)
    final = ang[-1]
    result.max_strain = float(max(rec_s))
    result.max_flatness_deg = float(max(rec_f))
    result.series = {"time": np.array(rec_t), "simulated_deg": np.degrees(ang),
                     "strain": np.array(rec_s), "flatness_deg": np.array(rec_f)}
    if result.error is not None:
        result.checks["stable"] = False
        result.passed = False
        result.wall_time_s = time.perf_counter() - t0
        return result
    # prediction: energy gradient at the flat state
    sel = select_branch([b.tangent for b in brs], k, tb)
    slopes = np.abs(sel.slopes)
    predicted = int(brs[int(np.argmax(slopes))].label) if len(sel.selected) else -1
    direction = int(sel.directions[int(np.argmax(slopes))])
    cand = np.array([degree4_fold_angles(sectors, float(final[0]), 0, b.label) for b in brs])
    observed, dist = classify_branch(final, cand)
    observed = int(brs[observed].label) if observed >= 0 else -1
    result.extra.update({
        "rest_deg": list(map(float, rest_deg)), "stiffness": k,
        "gradient_slopes": sel.slopes.tolist(), "selected": list(sel.selected),
        "unique": bool(sel.unique), "predicted_branch": predicted,
        "predicted_direction": direction, "observed_branch": observed,
        "branch_distance_deg": np.degrees(dist).tolist(),
        "final_deg": np.degrees(final).tolist()})
    result.checks["branch_as_predicted"] = observed == predicted
    # energy minimum along the observed branch: quadratic (theory) and cosine (MuJoCo)
    sign = 1.0 if final[0] >= 0 else -1.0
    bounds = (0.0, math.pi) if sign > 0 else (-math.pi, 0.0)
    br = observed if observed >= 0 else predicted

    def path(u):
        return degree4_fold_angles(sectors, u, 0, br)

    _, th_q, e_q = branch_energy_minimum(path, k, tb, bounds)
    _, th_c, e_c = cosine_energy_minimum(path, k, tb, bounds)
    err_q = angle_errors(final[None, :], th_q[None, :])["max_error_deg"]
    err_c = angle_errors(final[None, :], th_c[None, :])["max_error_deg"]
    en = energy_comparison(ang, k, tb)
    law = _torque_law(built, sectors, k, tb, br, np.linspace(0.2, 2.8, 14) * (
        1.0 if sign > 0 else -1.0))
    result.max_error_deg = err_c
    result.rms_error_deg = angle_errors(final[None, :], th_c[None, :])["rms_error_deg"]
    result.extra.update({
        "minimum_quadratic_deg": np.degrees(th_q).tolist(),
        "minimum_cosine_deg": np.degrees(th_c).tolist(),
        "error_vs_quadratic_minimum_deg": err_q, "error_vs_cosine_minimum_deg": err_c,
        "quadratic_vs_cosine_minimum_deg": angle_errors(th_q[None, :], th_c[None, :])[
            "max_error_deg"],
        "energy_quadratic_at_min": e_q, "energy_cosine_at_min": e_c,
        "energy_max_rel_difference": en["max_rel_difference"],
        "final_energy_quadratic": float(en["quadratic"][-1]),
        "final_energy_cosine": float(en["cosine"][-1]),
        "final_speed": float(np.abs(d.qvel).max(initial=0.0)),
        "torque_law_rel_error_cosine": law["cosine"],
        "torque_law_rel_error_quadratic": law["quadratic"]})
    result.checks["stable"] = result.error is None
    result.checks["final_at_cosine_minimum"] = err_c <= 0.5
    result.series.update(energy_quadratic=en["quadratic"], energy_cosine=en["cosine"])
    result.passed = all(result.checks.values())
    result.wall_time_s = time.perf_counter() - t0
    return result


def _torque_law(built, sectors, k, tb, branch, drives) -> dict:
    """How well MuJoCo's fold springs follow ``-k sin`` and ``-k (theta - thetabar)``.

    The sheet is placed on the rigid branch (pinned face fixed) at each driving angle; the
    virtual work of MuJoCo's passive forces along the branch, ``qfrc_spring . dq/du``, is
    compared with ``-dE/du`` of the cosine and of the quadratic fold energy.  Returns the
    largest difference relative to the largest work, for each energy.
    """
    from origami.kinematics.positions import positions_from_fold_angles
    from origami.kinematics.vertex import degree4_fold_angles

    m = built.model
    d = mujoco.MjData(m)
    cp = built.mesh.pattern
    ne = cp.num_edges

    def state(u):
        fa = np.zeros(ne)
        fa[:4] = degree4_fold_angles(sectors, u, 0, branch)
        x = positions_from_fold_angles(cp, fa)
        q = np.zeros(m.nq)
        for v, dofs in enumerate(built.vertex_qpos):
            for adr, ax in dofs:
                q[adr] = (x[v] - built.start[v]) @ ax
        return q, fa[:4]

    h = 1e-6
    w_mj, w_cos, w_quad = [], [], []
    for u in drives:
        q, th = state(float(u))
        qp, tp = state(float(u) + h)
        qm, tm = state(float(u) - h)
        d.qpos[:] = q
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        dq = (qp - qm) / (2 * h)
        dth = (tp - tm) / (2 * h)
        w_mj.append(float(d.qfrc_spring @ dq))
        w_cos.append(float(-np.sum(k * np.sin(th - tb) * dth)))
        w_quad.append(float(-np.sum(k * (th - tb) * dth)))
    w_mj, w_cos, w_quad = map(np.array, (w_mj, w_cos, w_quad))
    scale = max(np.abs(w_mj).max(), 1e-300)
    return {"cosine": float(np.abs(w_mj - w_cos).max() / scale),
            "quadratic": float(np.abs(w_mj - w_quad).max() / scale)}


# ----------------------------------------------------------------------------- modes only
def _modes_case(name, pattern: dict, cp, fold_angles_rad, desc, fast=True):
    def run(st):
        t0 = time.perf_counter()
        fa = {str(e): float(np.degrees(a)) for e, a in enumerate(fold_angles_rad)
              if np.isfinite(a) and cp.edges_assignment[e] in ("M", "V", "U")}
        mo = _Motion(name=name, pattern=pattern, cp=cp, start=np.asarray(fold_angles_rad),
                     pinned=(), driven=(), schedule=None, compared=(), predict=None)
        doc = _scene_doc(mo, st, springs={}, pinned=False)
        doc["shape"] = {"fold_angles": fa} if fa else {}
        built = build_model(load_scene(doc))
        x0 = built.start[: cp.num_vertices]
        res = CaseResult(case=name, kind="modes", description=desc, settings=st.to_dict(),
                         theory="counting theory")
        count, pred, spec = _modes_for(doc, cp.replace(vertices_coords=x0), extra=res.extra)
        res.soft_modes, res.predicted_isometries = count, pred
        res.checks["soft_modes_exact"] = count == pred
        res.checks["soft_modes_bars_exact"] = (res.extra["soft_modes_bars"]
                                               == res.extra["predicted_isometries_bars"])
        res.checks["gap_clear"] = not spec.ambiguous
        res.series = {"eigenvalues": spec.eigenvalues,
                      "constraint_eigenvalues": spec.constraint_eigenvalues}
        res.passed = all(res.checks.values())
        res.wall_time_s = time.perf_counter() - t0
        return res

    return Case(name, "modes", desc, run, fast=fast)


def _modes_cases() -> list:
    from origami.kinematics.miura import miura_edge_fold_angles
    from origami.kinematics.vertex import degree4_fold_angles

    out = []
    cp4 = library.degree4_vertex(SELF_FOLD_SECTORS, assignments="UUUU")
    flat4 = np.where(cp4.edges_assignment == "B", np.nan, 0.0)
    fold4 = flat4.copy()
    fold4[:4] = degree4_fold_angles(np.radians(SELF_FOLD_SECTORS), math.radians(50.0), 0, 1)
    p4 = {"library": "degree4_vertex", "params": {"sector_angles": list(SELF_FOLD_SECTORS),
                                                  "assignments": "UUUU"}}
    out.append(_modes_case("modes_degree4_flat", p4, cp4, flat4,
                           "degree-4 vertex, flat: V_b + V_i + 3 = 8 isometries"))
    out.append(_modes_case("modes_degree4_folded", p4, cp4, fold4,
                           "degree-4 vertex, folded: V_b + 3 = 7 isometries"))
    cpm = library.miura_ori(3, 3, folded=False)
    pm = {"library": "miura_ori", "params": {"m": 3, "n": 3, "folded": False}}
    flatm = np.where(cpm.edges_assignment == "B", np.nan, 0.0)
    foldm = miura_edge_fold_angles(cpm, math.radians(60.0), math.radians(30.0))
    out.append(_modes_case("modes_miura_flat", pm, cpm, flatm,
                           "3x3 Miura-ori flat, quads kept planar by face bending"))
    out.append(_modes_case("modes_miura_folded", pm, cpm, foldm,
                           "3x3 Miura-ori folded (theta 30 deg), quads kept planar"))
    cpw = library.waterbomb_vertex()
    out.append(_modes_case("modes_waterbomb_flat", {"library": "waterbomb_vertex",
                                                    "params": {}}, cpw,
                           np.where(cpw.edges_assignment == "B", np.nan, 0.0),
                           "waterbomb vertex, flat: V_b + V_i + 3 = 10", fast=False))
    return out


# ----------------------------------------------------------------------------- registry
def _registry() -> dict:
    cases = [
        _degree4_case("degree4_flat_b0", (60.0, 100.0, 120.0, 80.0), 0,
                      "flat-foldable degree-4 vertex (60,100,120,80), branch 0"),
        _degree4_case("degree4_flat_b1", (60.0, 100.0, 120.0, 80.0), 1,
                      "flat-foldable degree-4 vertex (60,100,120,80), branch 1"),
        _degree4_case("degree4_generic_b0", (80.0, 100.0, 95.0, 85.0), 0,
                      "generic degree-4 vertex (80,100,95,85), branch 0"),
        _degree4_case("degree4_generic_b1", (80.0, 100.0, 95.0, 85.0), 1,
                      "generic degree-4 vertex (80,100,95,85), branch 1"),
        _miura_case("miura_2x2", 2, 2, fast=True),
        _miura_case("miura_3x3", 3, 3, fast=False),
        _waterbomb_case(),
        _square_twist_case(),
        _twist_rigid_case(),
        _self_folding_case(),
        _self_folding_case("self_folding_unique_b0", lambda: _tangent_rest(0),
                           "; rest angles along branch 0's tangent (unique selection)"),
        _self_folding_case("self_folding_unique_b1", lambda: _tangent_rest(1),
                           "; rest angles along branch 1's tangent (unique selection)"),
        *_modes_cases(),
    ]
    return {c.name: c for c in cases}


#: Every validation case by name.
CASES: dict = _registry()


#: Names of the fast subset (same as :func:`fast_cases`).
QUICK_CASES: tuple = tuple(n for n, c in CASES.items() if c.fast)


def standard_cases() -> list[str]:
    """Names of the standard set (what ``origami validate`` runs): every case.

    >>> "miura_3x3" in standard_cases()
    True
    """
    return list(CASES)


def fast_cases() -> list[str]:
    """Names of the fast subset (the tests, ``origami validate --fast``).

    >>> "miura_3x3" in fast_cases(), "miura_2x2" in fast_cases()
    (False, True)
    """
    return [n for n, c in CASES.items() if c.fast]


def run_case(name: str, *, settings: Settings | dict | None = None) -> CaseResult:
    """Run one validation case.

    Parameters
    ----------
    name : str
        A key of :data:`CASES`.
    settings : Settings or dict, optional
        Overrides of the simulation settings (see :class:`Settings`).

    Returns
    -------
    CaseResult

    Raises
    ------
    SceneError
        Unknown case or settings.
    """
    if name not in CASES:
        raise SceneError(f"unknown validation case {name!r}; cases: {', '.join(CASES)}",
                         key="case")
    st = _settings(settings)
    try:
        return CASES[name].run(st)
    except SimulationError as exc:
        return CaseResult(case=name, kind=CASES[name].kind, description=CASES[name].description,
                          error=str(exc), passed=False, settings=st.to_dict(),
                          tolerance_deg=CASES[name].tolerance_deg)
    except OrigamiError:
        raise


def run_cases(names=None, *, settings=None, progress: Callable | None = None) -> list:
    """Run several cases (default the standard set); ``progress(name)`` is called first.

    >>> [r.soft_modes for r in run_cases(["modes_degree4_flat", "modes_degree4_folded"])]
    [8, 7]
    """
    out = []
    for n in standard_cases() if names is None else names:
        if progress is not None:
            progress(n)
        out.append(run_case(n, settings=settings))
    return out
