"""The drive harness: a sheet driven through a rigid-folding motion by its own fold springs.

How a motion case is driven
---------------------------
One face is pinned (its vertices sit on the world body, removing the rigid-body motions),
every fold is a free hinge except the *driven* folds, which are torsional springs whose
rest angle is ramped slowly (a smooth ``(1 - cos)`` ramp over ``drive_time``) through the
motion by rewriting their bending coefficients before every step
(:func:`origami.sim.build.fold_bending_block`, computed directly for each driven fold: a
block is ``cos(theta0) B_c + sin(theta0) B_s``).  A spring drive is internal to the sheet,
needs no external actuator and is exact for any fold direction.  The sheet starts at rest in
the theory's state at the first driving angle (a little off the flat state, so that the
branch is chosen), gravity is off, contact is off.

The comparison is made at the **measured** driving angles: the lag of the drive behind its
rest angle does not count as error; what counts is how far the other folds are from the
rigid-folding prediction for the driven folds' actual angles.  The errors therefore come
from the compliance of the edge constraints and of the faces (strain, face bending) and
from the inertial loads of a finite driving speed.

Each :class:`~origami.validate.result.CaseResult` also reports the edge strain and face
flatness (the isometry assumptions) and the near-zero stiffness modes of the start shape
with every fold free and nothing pinned (:func:`origami.sim.modes.soft_modes`) next to the
isometry count of the theory (:func:`origami.kinematics.counting.dof_report`):
``soft_modes`` with the faces kept as the model keeps them (quads with a diagonal stay
planar through face bending, compared with ``planar_faces_isometries``) and
``extra["soft_modes_bars"]`` with the edge constraints alone (compared with
``isometries``).

Work per motion case with ``d`` driven folds: 3 scene parses, 3 triangulations and 2
compiles (the calibration of the drive's frequency reuses the triangulation made for its
stiffness; the driven model; the soft-mode model), where the first layout took 3 + d
parses, 4 + d triangulations and 2 + d compiles (one compile per driven fold only to diff
its bending block out of the model).

Defaults and why
----------------
The sheet is 10 cm of 0.3 mm card (``Settings.size``); the driving spring's stiffness is
set so that the simulator's own estimate of its angular frequency
(:func:`origami.sim.build.derive_options`) is ``drive_omega = 100`` rad/s, and the rest
angle is ramped over 2 s; the simulator's derived timestep (``0.05 / omega`` = 0.5 ms) and
constraint solref are used unchanged.  Measured (``benchmarks/bench_extreme.py``): the
degree-4 error scales with ``dt^2`` -- edge compliance under the drive's prestress
(MuJoCo's bending is not force-free at a folded rest angle, see :mod:`origami.sim.modes`).
A 1 m sheet of the same card folds its quads instead of its creases: rigid-face theory does
not apply there.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

import mujoco
import numpy as np

from origami.errors import SimulationError
from origami.kinematics.counting import dof_report
from origami.sim.build import build_model, derive_options, fold_drive, triangulate_sheet
from origami.sim.build import vertex_masses as _vertex_masses
from origami.sim.modes import soft_modes
from origami.sim.run import Simulation
from origami.sim.scene import MaterialSpec, load_scene
from origami.validate.compare import angle_errors
from origami.validate.result import CaseResult
from origami.validate.settings import Settings, apply_scene_overrides

__all__ = ["Motion", "modes_for", "run_motion", "scene_doc", "sheet_scale",
           "smooth", "tune_model"]


@dataclasses.dataclass(frozen=True)
class Motion:
    """A driven motion: what a case family hands to :func:`run_motion`.

    Attributes
    ----------
    name : str
    pattern : dict
        The scene's ``pattern`` entry (``library`` and ``params``).
    cp : CreasePattern
        The flat pattern (library units).
    start : (E,) float
        Start fold angles (rad; NaN on boundary edges).
    pinned : tuple of int
        Pinned vertices (one face).
    driven : tuple of int
        Driven edges (fold springs with ramped rest angles).
    schedule : callable
        ``s in [0, 1] -> (d,)`` rest angles (rad) of the driven edges.
    compared : tuple of int
        Compared edges.
    predict : callable or None
        ``(S, d)`` measured driving angles -> ``(S, N)`` predicted angles of ``compared``.
    drive_time : float
        Default ramp duration (s).
    max_strain : float
        ``sim.max_strain`` of the run (instability threshold).
    """

    name: str
    pattern: dict
    cp: object
    start: np.ndarray
    pinned: tuple
    driven: tuple
    schedule: Callable | None
    compared: tuple
    predict: Callable | None
    drive_time: float = 2.0
    max_strain: float = 0.05


def smooth(s: float) -> float:
    """The drive's ramp ``(1 - cos(pi s)) / 2`` on ``[0, 1]`` (clipped).

    >>> smooth(0.0), round(smooth(0.5), 12), smooth(2.0)
    (0.0, 0.5, 1.0)
    """
    s = min(max(s, 0.0), 1.0)
    return 0.5 - 0.5 * math.cos(math.pi * s)


def sheet_scale(mo: Motion, st: Settings) -> float:
    """Factor from the library pattern's units to metres (largest extent = ``st.size``)."""
    ext = float(np.ptp(mo.cp.vertices_coords, axis=0).max()) or 1.0
    return float(st.size) / ext


def scene_doc(mo: Motion, st: Settings, *, springs: dict, pinned=True, duration=1.0,
              max_strain=0.05) -> dict:
    """Scene document of a motion: ``springs`` maps edge -> (k, rest_deg); ``st``'s scene
    overrides are written last."""
    fa = {str(e): float(np.degrees(a)) for e, a in enumerate(mo.start)
          if np.isfinite(a) and mo.cp.edges_assignment[e] in ("M", "V", "U")}
    pat = dict(mo.pattern)
    pat["scale"] = sheet_scale(mo, st)
    sim = {"duration": float(duration), "record": [], "max_strain": float(max_strain)}
    doc = {"version": 1, "name": mo.name, "pattern": pat, "shape": {"fold_angles": fa},
           "material": {}, "gravity": [0.0, 0.0, 0.0], "sim": sim,
           "folds": {"default": {"model": "free"},
                     "edges": {str(e): {"model": "spring", "stiffness": float(k),
                                        "rest_angle": float(r)}
                               for e, (k, r) in springs.items()}}}
    if pinned and mo.pinned:
        doc["joints"] = [{"vertices": [int(v) for v in mo.pinned], "type": "pinned"}]
    return apply_scene_overrides(doc, st)


def tune_model(m: mujoco.MjModel, st: Settings) -> None:
    """Write the settings the scene has no key for (``tolerance``, ``edge_solref``).

    An ``edge_solref`` time constant below ``2 dt`` is applied as given: MuJoCo's
    ``refsafe`` clamp (which silently raises any time constant to ``2 dt``) is disabled
    for it, as the builder does for its own ``dt / 2`` (without this an ``euler`` run with
    ``0.5 dt`` gave the numbers of ``2 dt`` to every digit).
    """
    if st.tolerance is not None:
        m.opt.tolerance = float(st.tolerance)
    if st.edge_solref is not None:
        n = 0
        for i in range(m.neq):
            if int(m.eq_type[i]) == int(mujoco.mjtEq.mjEQ_FLEX):
                m.eq_solref[i] = np.asarray(st.edge_solref, dtype=float)
                n += 1
        if n == 0:
            raise SimulationError("edge_solref given but the model has no edge-length "
                                  "constraint (mjEQ_FLEX) to apply it to")
        tau = float(st.edge_solref[0])
        if 0 < tau < 2 * float(m.opt.timestep):
            m.opt.disableflags = int(m.opt.disableflags) | int(
                mujoco.mjtDisableBit.mjDSBL_REFSAFE)


def _material(st: Settings, key: str) -> float:
    over = st.scene_overrides()
    return float(over.get(f"material.{key}", getattr(MaterialSpec(), key)))


def _unrefined_mesh(mo: Motion, st: Settings):
    sc = sheet_scale(mo, st)
    return triangulate_sheet(mo.cp.replace(vertices_coords=mo.cp.vertices_coords * sc))


def drive_stiffness(mo: Motion, st: Settings, omega: float, mesh=None) -> float:
    """``k = omega^2 m_min h_min^2`` over the driven folds (N m / rad), on the unrefined
    sheet: refinement vertices are not what the drive moves (their small masses and flap
    heights would make the drive too weak to be quasi-static)."""
    mesh = _unrefined_mesh(mo, st) if mesh is None else mesh
    masses = _vertex_masses(mesh, _material(st, "density"), _material(st, "thickness"))
    x = mesh.pattern.vertices_coords
    ev = mesh.pattern.edges_vertices
    tris = mesh.triangles
    hs = []
    for e in mo.driven:
        a, b = ev[e]
        length = float(np.linalg.norm(x[b] - x[a]))
        for t in np.flatnonzero((tris == a).any(axis=1) & (tris == b).any(axis=1)):
            opp = [v for v in tris[t] if v not in (a, b)][0]
            hs.append(float(np.linalg.norm(np.cross(x[b] - x[a], x[opp] - x[a]))) / length)
    return float(omega**2 * masses.min() * min(hs) ** 2)


def calibrate(k: float, doc_for_k: Callable, omega: float, mesh=None) -> float:
    """Rescale a fold-spring stiffness so that the simulator's own estimate of the springs'
    angular frequency (:func:`origami.sim.build.derive_options`, which sets the derived
    timestep) equals ``omega``; ``k`` unchanged if the simulator reports none.  ``mesh``:
    the scene's triangulation when known (saves one)."""
    if k <= 0 or omega <= 0:
        return k
    got = float(derive_options(load_scene(doc_for_k(k)), mesh)["omega"])
    if not (math.isfinite(got) and got > 0):
        return k
    return float(k * (omega / got) ** 2)


def edge_lookup(built) -> dict:
    """``{pattern edge: index into built.fold_edges}``."""
    src = built.mesh.source_edge[built.fold_edges]
    return {int(e): i for i, e in enumerate(src) if e >= 0}


def modes_for(doc: dict, cp_positions, *, extra: dict) -> tuple:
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


def _recorder(sim, idx_d, idx_c):
    rec = {"t": [], "d": [], "c": [], "strain": [], "flat": []}

    def record():
        fa = sim.fold_angles()
        rec["t"].append(sim.time)
        rec["d"].append(fa[idx_d])
        rec["c"].append(fa[idx_c])
        rec["strain"].append(float(np.abs(sim.edge_strain()).max(initial=0.0)))
        rec["flat"].append(float(np.degrees(sim.face_flatness().max(initial=0.0))))

    return rec, record


def run_motion(mo: Motion, st: Settings, *, tolerance: float | None, kind: str = "motion",
               description: str = "", theory: str = "rigidly foldable",
               modes: bool = True) -> CaseResult:
    """Drive ``mo`` with ``st`` and compare it with its prediction (see the module docs).

    ``modes=False`` skips the soft-mode count (large sheets: it is a dense eigenproblem).
    """
    t0 = time.perf_counter()
    drive_time = mo.drive_time if st.drive_time is None else float(st.drive_time)
    rest0 = mo.schedule(0.0)

    def doc_for(k_drive: float) -> dict:
        springs = {e: (k_drive, 0.0) for e in mo.driven}
        return scene_doc(mo, st, springs=springs, duration=drive_time,
                         max_strain=mo.max_strain)

    mesh0 = _unrefined_mesh(mo, st)
    refined = "pattern.mesh.max_area" in st.scene_overrides()
    k = calibrate(drive_stiffness(mo, st, st.drive_omega, mesh0), doc_for, st.drive_omega,
                  None if refined else mesh0)
    result = CaseResult(case=mo.name, kind=kind, description=description,
                        tolerance_deg=tolerance, settings=st.to_dict(), theory=theory)
    doc = doc_for(k)
    built = build_model(load_scene(doc))
    tune_model(built.model, st)
    lookup = edge_lookup(built)
    try:
        idx_d = [lookup[int(e)] for e in mo.driven]
        idx_c = [lookup[int(e)] for e in mo.compared]
    except KeyError as exc:
        raise SimulationError(f"edge {exc.args[0]} is not a fold of the built sheet") from None
    drive = fold_drive(built, mo.driven)  # force-free blocks at every rest angle
    sim = Simulation(built)
    m = sim.model

    def set_drive(s: float) -> None:
        drive(m, mo.schedule(smooth(s)))

    set_drive(0.0)
    dt = sim.timestep
    nsteps = max(1, int(math.ceil(drive_time / dt - 1e-9)))
    every = max(1, nsteps // max(int(st.samples), 1))
    rec, record = _recorder(sim, idx_d, idx_c)
    record()
    done = 0
    t_step, c_step = time.perf_counter(), time.process_time()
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
    result.extra["step_time_s"] = time.perf_counter() - t_step
    result.extra["step_cpu_s"] = time.process_time() - c_step
    result.steps = done
    drv = np.array(rec["d"])
    simc = np.array(rec["c"])
    result.max_strain = float(max(rec["strain"]))
    result.max_flatness_deg = float(max(rec["flat"]))
    result.series = {"time": np.array(rec["t"]), "driving_deg": np.degrees(drv),
                     "simulated_deg": np.degrees(simc), "strain": np.array(rec["strain"]),
                     "flatness_deg": np.array(rec["flat"]), "driven_edges": np.array(mo.driven),
                     "compared_edges": np.array(mo.compared),
                     "rest_deg": np.degrees(np.array([mo.schedule(smooth(t / drive_time))
                                                      for t in rec["t"]]))}
    result.extra["drive_stiffness"] = k
    result.extra["timestep"] = dt
    result.extra["drive_time"] = drive_time
    result.extra["start_rest_deg"] = np.degrees(np.asarray(rest0)).tolist()
    if mo.predict is not None and result.error is None:
        pred = mo.predict(drv)
        result.series["predicted_deg"] = np.degrees(pred)
        err = angle_errors(simc, pred)
        # a sample the theory cannot predict (beyond its range) is reported, never dropped
        uncompared = int((np.isfinite(simc) & ~np.isfinite(pred)).sum())
        result.extra["uncompared"] = uncompared
        result.checks["all_compared"] = uncompared == 0
        result.max_error_deg = err["max_error_deg"]
        result.rms_error_deg = err["rms_error_deg"]
        result.extra["per_fold_max_error_deg"] = err["per_fold_max_deg"]
        result.extra["driving_range_deg"] = [float(np.degrees(drv).min()),
                                             float(np.degrees(drv).max())]
    if modes:
        x0 = built.start[: mo.cp.num_vertices]
        count, pred_iso, _ = modes_for(doc, mo.cp.replace(vertices_coords=x0),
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
