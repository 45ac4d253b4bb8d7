"""Driven rigid-folding cases: simulate, compare fold angles with theory, time the run.

The error-against-run-time benchmark (``benchmarks/bench_error_vs_time.py``) and the
validation scripts share these two cases, each a sheet whose ideal motion has one degree of
freedom and a closed-form prediction:

``degree4`` (and the ``degree4_*`` variants of :data:`DEGREE4`)
    A degree-4 vertex (sector angles 60/120/120/60 degrees, radius 10 cm), face 0 pinned,
    started rigidly folded at 30 degrees (crease 1) on branch 0 and driven by a position
    servo lifting the tip of crease 2 to where the rigid branch puts it at 90 degrees; every
    sample's fold angles are compared with
    :func:`origami.kinematics.vertex.degree4_fold_angles` at the measured angle of crease 1
    (the driving angle).  The variants: a flat-foldable (60/100/120/80) and a generic
    (60/110/110/80) vertex on both branches.
``miura``
    A 3 x 3 Miura-ori (parallelograms 4 cm x 4 cm, 60 degrees), face 0 pinned, started
    rigidly folded at ``theta = 30`` degrees and driven by a position servo pushing the far
    corner of the first zigzag row along x; every fold angle is compared with
    :func:`origami.kinematics.miura.miura_edge_fold_angles` at the folding parameter
    ``theta`` measured from one zigzag crease (``|rho_z| = 2 theta``).

The error of a run is the largest (and RMS) difference, over all compared folds and all
recorded samples, between the simulated and the predicted fold angle at the same driving
angle, in degrees.  The wall time is that of stepping the model (compile time reported
separately), measured with :func:`time.perf_counter`.

Settings (:class:`Settings`) cover what the benchmark sweeps: the model layout, timestep,
integrator, solver, iterations, tolerance, the edge-constraint ``solref`` (edge stiffness),
the face bending stiffness (``face_rigidity``) and mesh refinement.  Settings the scene schema
has no key for (``tolerance``, ``edge_solref``, the RK4 integrator) are written into the
compiled ``MjModel`` before stepping.

Examples
--------
>>> r = run_driving("degree4", Settings(timestep=0.005), duration=0.2)
>>> r.stable, r.max_error_deg < 1.0, r.steps
(True, True, 40)
"""

from __future__ import annotations

import dataclasses
import math
import time

import mujoco
import numpy as np

from origami.errors import KinematicsError, SceneError, SimulationError
from origami.kinematics.miura import miura_edge_fold_angles
from origami.kinematics.positions import positions_from_fold_angles
from origami.kinematics.vertex import degree4_fold_angles
from origami.pattern import library
from origami.sim.build import build_model
from origami.sim.run import Simulation
from origami.sim.scene import load_scene

__all__ = [
    "BENCH_CASES",
    "CASES",
    "DEGREE4",
    "DrivingResult",
    "MUJOCO_DEFAULTS",
    "PACKAGE_DEFAULTS",
    "Settings",
    "driving_scene",
    "run_driving",
]

#: Degree-4 cases: sector angles (deg), branch, start and end angle of crease 1 (deg).
DEGREE4 = {
    "degree4": ((60.0, 120.0, 120.0, 60.0), 0, 30.0, 90.0),
    "degree4_ff_b0": ((60.0, 100.0, 120.0, 80.0), 0, 20.0, 100.0),
    "degree4_ff_b1": ((60.0, 100.0, 120.0, 80.0), 1, 10.0, 60.0),
    "degree4_gen_b0": ((60.0, 110.0, 110.0, 80.0), 0, 20.0, 100.0),
    "degree4_gen_b1": ((60.0, 110.0, 110.0, 80.0), 1, 10.0, 60.0),
}
#: The driven cases (name -> short description).
CASES = {
    "degree4": "degree-4 vertex 60/120/120/60 (flat-foldable), branch 0, crease 1 30->90 deg",
    "degree4_ff_b0": "flat-foldable degree-4 vertex 60/100/120/80, branch 0",
    "degree4_ff_b1": "flat-foldable degree-4 vertex 60/100/120/80, branch 1",
    "degree4_gen_b0": "generic degree-4 vertex 60/110/110/80, branch 0",
    "degree4_gen_b1": "generic degree-4 vertex 60/110/110/80, branch 1",
    "miura": "3x3 Miura-ori (60 deg), far corner pushed along x by a servo",
}
#: The cases of the error-against-run-time benchmark.
BENCH_CASES = ("degree4", "miura")

D4_RADIUS = 0.1
MIURA_CELLS = (3, 3)
MIURA_SIDE = 0.04
MIURA_ALPHA_DEG = 60.0
MIURA_START_DEG = 30.0
MIURA_PUSH = 0.25  # fraction of the x extent
#: Face bending factor of the cases: panels 100x stiffer in bending than the card (with the
#: package's material default, 1, the corner servo bends the Miura's quads by degrees; see
#: the benchmark's ``face`` rows).
CASE_FACE_RIGIDITY = 100.0


@dataclasses.dataclass(frozen=True)
class Settings:
    """Simulation settings of one benchmark run (None: the package's derived default).

    Parameters
    ----------
    layout : {"single", "per_face"}
    timestep : float or None
        Seconds; None lets :func:`origami.sim.build.derive_options` choose.
    integrator : {"discrete", "euler", "rk4"}
        ``rk4`` is set on the compiled model (the scene schema rejects it).
    solver : {"CG", "Newton", "PGS"}
        ``PGS`` is set on the compiled model.
    iterations : int
    tolerance : float or None
        ``opt.tolerance``; None keeps MuJoCo's default (1e-8).
    edge_solref : float, "mujoco" or None
        Time constant of the edge-length constraints: None the package's derived value
        (:func:`origami.sim.build.derive_options`); a float ``c`` means ``c * dt``;
        ``"mujoco"`` MuJoCo's default ``(0.02, 1)`` with its ``refsafe`` clamp enabled.
    face_rigidity : float or None
        Factor on the face bending stiffness (None: the cases' ``CASE_FACE_RIGIDITY``).
    young : float or None
        Young's modulus (None: the case's material).
    refine : int
        Mesh refinement level: triangles refined to at most ``area / 4**refine`` of the
        largest face (0: the faces' own triangulation).
    name : str
        Label.
    """

    layout: str = "single"
    timestep: float | None = None
    integrator: str = "discrete"
    solver: str = "CG"
    iterations: int = 100
    tolerance: float | None = None
    edge_solref: float | str | None = None
    face_rigidity: float | None = None
    young: float | None = None
    refine: int = 0
    name: str = ""

    def label(self) -> str:
        """A short, unique text for tables.

        >>> Settings(timestep=0.001, solver="Newton").label()
        'single/discrete/Newton dt=0.001'
        """
        if self.name:
            return self.name
        parts = [f"{self.layout}/{self.integrator}/{self.solver}"]
        if self.timestep is not None:
            parts.append(f"dt={self.timestep:g}")
        if self.iterations != 100:
            parts.append(f"it={self.iterations}")
        if self.tolerance is not None:
            parts.append(f"tol={self.tolerance:g}")
        if self.edge_solref is not None:
            ref = (self.edge_solref if isinstance(self.edge_solref, str)
                   else f"{self.edge_solref:g}dt")
            parts.append(f"solref={ref}")
        if self.face_rigidity is not None:
            parts.append(f"face={self.face_rigidity:g}")
        if self.young is not None:
            parts.append(f"E={self.young:g}")
        if self.refine:
            parts.append(f"refine={self.refine}")
        return " ".join(parts)

    def as_dict(self) -> dict:
        """Plain dict (JSON-friendly)."""
        return dataclasses.asdict(self)


#: The package's defaults (single flex, discrete integrator, CG, derived timestep/solref).
PACKAGE_DEFAULTS = Settings(name="package defaults")
#: The seed paper's layout (one flex per face) with MuJoCo 4's default options: timestep
#: 0.002 s, Euler, Newton, 100 iterations, tolerance 1e-8, solref (0.02, 1) (checked on
#: ``mujoco.MjModel.from_xml_string('<mujoco/>').opt`` of MuJoCo 4.0.1).
MUJOCO_DEFAULTS = Settings(layout="per_face", timestep=0.002, integrator="euler",
                           solver="Newton", iterations=100, tolerance=1e-8,
                           edge_solref="mujoco", name="seed layout + MuJoCo defaults")


@dataclasses.dataclass
class DrivingResult:
    """Outcome of one driven run.

    Attributes
    ----------
    case : str
    settings : Settings
    stable : bool
        False when the run stopped with a :class:`~origami.errors.SimulationError` (or the
        model was rejected); ``message`` says why.
    max_error_deg, rms_error_deg : float
        Fold-angle error against theory over the run (NaN when unstable).
    max_strain : float
        Largest absolute edge strain seen.
    wall_time_s : float
        Stepping time (to the failure for an unstable run).
    compile_time_s : float
    cpu_time_s : float
        CPU time (``time.process_time``) of the same stepping: what a loaded machine does
        not inflate.
    steps : int
    timestep : float
    time, driving_deg, measured_deg, theory_deg : ndarray
        Samples: time (S,), driving angle (S,), fold angles (S, N) simulated and predicted.
    message : str
    """

    case: str
    settings: Settings
    stable: bool
    max_error_deg: float
    rms_error_deg: float
    max_strain: float
    wall_time_s: float
    compile_time_s: float
    steps: int
    timestep: float
    time: np.ndarray
    driving_deg: np.ndarray
    measured_deg: np.ndarray
    theory_deg: np.ndarray
    message: str = ""
    cpu_time_s: float = float("nan")

    def row(self) -> dict:
        """One flat table row (JSON-friendly)."""
        return {
            "case": self.case,
            "setting": self.settings.label(),
            "stable": self.stable,
            "max_error_deg": _num(self.max_error_deg),
            "rms_error_deg": _num(self.rms_error_deg),
            "max_strain": _num(self.max_strain),
            "wall_time_s": round(self.wall_time_s, 5),
            "compile_time_s": round(self.compile_time_s, 5),
            "cpu_time_s": _num(round(self.cpu_time_s, 5)),
            "steps": self.steps,
            "timestep": self.timestep,
            **{f"s_{k}": v for k, v in self.settings.as_dict().items()},
            "message": self.message,
        }


def _num(x: float):
    return None if not np.isfinite(x) else float(x)


# ----------------------------------------------------------------------------- scenes
def _d4_angles(case: str, crease1: float) -> np.ndarray:
    sectors, branch, _, _ = DEGREE4[case]
    return degree4_fold_angles(np.radians(sectors), math.radians(crease1), driving_fold=1,
                               branch=branch)


def _d4_start_and_lift(case: str) -> tuple[np.ndarray, float]:
    """Start fold angles (rad) and the z travel of vertex 3 (tip of crease 2) that takes
    crease 1 from its start to its end angle on the rigid branch (face 0 fixed)."""
    sectors, _, a0, a1 = DEGREE4[case]
    cp = library.degree4_vertex(list(sectors), radius=D4_RADIUS)
    z = []
    for a in (a0, a1):
        fa = np.zeros(cp.num_edges)
        fa[:4] = _d4_angles(case, a)
        z.append(float(positions_from_fold_angles(cp, fa, root_face=0)[3, 2]))
    return _d4_angles(case, a0), z[1] - z[0]


def driving_scene(case: str, settings: Settings = PACKAGE_DEFAULTS, *, duration: float = 1.0):
    """The scene document (dict) of a driven case under ``settings``.

    Parameters
    ----------
    case : str
        A key of :data:`CASES`.
    settings : Settings
    duration : float
        Simulated time, s; the servo ramp ends at 60 % of it.

    Examples
    --------
    >>> doc = driving_scene("degree4", Settings(layout="per_face"))
    >>> doc["sim"]["layout"], doc["actuators"][0]["joint"]
    ('per_face', 'v3_z')
    """
    if case not in CASES:
        raise ValueError(f"unknown case {case!r}; cases: {', '.join(CASES)}")
    if duration <= 0:
        raise ValueError(f"duration must be > 0, got {duration!r}")
    material = {"face_rigidity": CASE_FACE_RIGIDITY}
    if settings.face_rigidity is not None:
        material["face_rigidity"] = float(settings.face_rigidity)
    if settings.young is not None:
        material["young"] = float(settings.young)
    sim = {"duration": float(duration), "layout": settings.layout,
           "integrator": "euler" if settings.integrator == "euler" else "discrete",
           "solver": "Newton" if settings.solver == "Newton" else "CG",
           "iterations": int(settings.iterations), "record": ["fold_angles", "strain"],
           "record_rate": 50.0 / duration}
    if settings.timestep is not None:
        sim["timestep"] = float(settings.timestep)
    ramp_end = 0.6 * duration
    if case in DEGREE4:
        sectors, branch, a0, a1 = DEGREE4[case]
        start, lift = _d4_start_and_lift(case)
        pattern = {"library": "degree4_vertex",
                   "params": {"sector_angles": list(sectors), "radius": D4_RADIUS}}
        if settings.refine:
            area = 0.5 * D4_RADIUS**2 * math.sin(math.radians(max(sectors)))
            pattern["mesh"] = {"max_area": area / 4**settings.refine}
        return {"version": 1, "name": f"{case}_driven", "pattern": pattern,
                "shape": {"fold_angles": {str(i): float(np.degrees(a))
                                          for i, a in enumerate(start)}},
                "material": material, "gravity": [0, 0, 0],
                "joints": [{"vertices": [0, 1, 2], "type": "pinned"}],
                "actuators": [{"name": "lift", "joint": "v3_z", "kp": 50,
                               "signal": {"type": "ramp", "to": lift, "end": ramp_end}}],
                "sim": sim}
    m, n = MIURA_CELLS
    cp = _miura_flat()
    x0 = _miura_folded()
    pattern = {"library": "miura_ori",
               "params": {"m": m, "n": n, "sector_angle": MIURA_ALPHA_DEG, "a": MIURA_SIDE,
                          "b": MIURA_SIDE, "fold_angle": MIURA_START_DEG, "folded": False}}
    if settings.refine:
        area = MIURA_SIDE**2 * math.sin(math.radians(MIURA_ALPHA_DEG))
        pattern["mesh"] = {"max_area": 0.5 * area / 4**settings.refine}
    w = m + 1
    corner = m  # vertex (m, 0)
    extent = float(np.ptp(x0[:, 0]))
    del cp
    return {"version": 1, "name": "miura_driven", "pattern": pattern,
            "shape": {"vertices": {str(i): x0[i].tolist() for i in range(len(x0))}},
            "material": material, "gravity": [0, 0, 0],
            "joints": [{"vertices": [0, 1, w], "type": "pinned"}],
            "actuators": [{"name": "push", "joint": f"v{corner}_x", "kp": 50,
                           "signal": {"type": "ramp", "to": -MIURA_PUSH * extent,
                                      "end": ramp_end}}],
            "sim": sim}


def _miura_flat():
    m, n = MIURA_CELLS
    return library.miura_ori(m, n, sector_angle=MIURA_ALPHA_DEG, a=MIURA_SIDE, b=MIURA_SIDE,
                             fold_angle=MIURA_START_DEG, folded=False)


def _miura_folded() -> np.ndarray:
    m, n = MIURA_CELLS
    return library.miura_ori(m, n, sector_angle=MIURA_ALPHA_DEG, a=MIURA_SIDE, b=MIURA_SIDE,
                             fold_angle=MIURA_START_DEG, folded=True).vertices_coords


def _miura_driving_edge(cp) -> int:
    """An interior zigzag crease next to the pinned face (its angle measures theta)."""
    x, e = cp.vertices_coords, cp.edges_vertices
    zig = (np.abs(x[e[:, 1], 0] - x[e[:, 0], 0]) > 1e-9 * cp.scale) & (
        cp.edges_assignment != "B")
    return int(np.flatnonzero(zig)[0])


# ----------------------------------------------------------------------------- theory
def _theory(case: str, source_edges: np.ndarray, measured: np.ndarray):
    """(driving angle (S,), predicted (S, N), compared mask (N,)) in radians."""
    if case in DEGREE4:
        # the vertex's creases are its edges 0..3; a refined mesh splits each into pieces,
        # every piece compared with its crease's angle
        sectors, branch, _, _ = DEGREE4[case]
        col = int(np.flatnonzero(source_edges == 1)[0])
        drive = measured[:, col]
        pred = degree4_fold_angles(np.radians(sectors), drive, driving_fold=1, branch=branch)
        return drive, pred[:, :4][:, source_edges], source_edges != 1
    cp = _miura_flat()
    k = _miura_driving_edge(cp)
    col = int(np.flatnonzero(source_edges == k)[0])
    drive = measured[:, col]
    theta = np.clip(np.abs(drive) / 2.0, 0.0, np.pi / 2)
    alpha = math.radians(MIURA_ALPHA_DEG)
    pred = np.array([miura_edge_fold_angles(cp, alpha, t)[source_edges] for t in theta])
    mask = np.ones(measured.shape[1], bool)
    mask[col] = False
    return drive, pred, mask


# ----------------------------------------------------------------------------- runs
def _apply_model_settings(m: mujoco.MjModel, settings: Settings, built) -> None:
    if settings.tolerance is not None:
        m.opt.tolerance = float(settings.tolerance)
    if settings.integrator == "rk4":
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    if settings.solver == "PGS":
        m.opt.solver = mujoco.mjtSolver.mjSOL_PGS
    if settings.edge_solref is not None and m.neq:
        flex_eq = m.eq_type == mujoco.mjtEq.mjEQ_FLEX
        if settings.edge_solref == "mujoco":
            ref = (0.02, 1.0)
            # MuJoCo's default also keeps the refsafe clamp (time constant >= 2 dt)
            m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_REFSAFE)
        else:
            ref = (float(settings.edge_solref) * float(m.opt.timestep), 1.0)
        m.eq_solref[flex_eq] = ref
    del built


def run_driving(case: str, settings: Settings = PACKAGE_DEFAULTS, *, duration: float = 1.0,
                samples: int = 50) -> DrivingResult:
    """Simulate a driven case and compare its fold angles with theory.

    Parameters
    ----------
    case : str
        A key of :data:`CASES`.
    settings : Settings
    duration : float
        Simulated seconds.
    samples : int
        Number of recorded samples (evenly spaced in time; the first at t = 0 is skipped).

    Returns
    -------
    DrivingResult
        ``stable=False`` (and NaN errors) when the model is rejected or the run becomes
        unstable; the error never comes from a diverged state.
    """
    t0 = time.perf_counter()
    nan = float("nan")
    empty = np.zeros((0,))
    try:
        scene = load_scene(driving_scene(case, settings, duration=duration))
        built = build_model(scene)
        _apply_model_settings(built.model, settings, built)
        sim = Simulation(built)
    except (SceneError, SimulationError, KinematicsError, ValueError,
            mujoco.FatalError) as exc:
        return DrivingResult(case, settings, False, nan, nan, nan, 0.0,
                             time.perf_counter() - t0, 0, nan, empty, empty,
                             np.zeros((0, 0)), np.zeros((0, 0)), f"rejected: {exc}", 0.0)
    compile_s = time.perf_counter() - t0
    dt = sim.timestep
    nsteps = max(1, int(math.ceil(duration / dt - 1e-9)))
    marks = np.unique(np.linspace(0, nsteps, samples + 1).round().astype(int))
    src = built.mesh.source_edge[built.fold_edges]
    times, fa, strain = [], [], 0.0
    wall = cpu = 0.0
    done = 0
    message = ""
    stable = True
    for target in marks[1:]:
        t1, c1 = time.perf_counter(), time.process_time()
        try:
            sim.step(int(target - done))
        except (SimulationError, mujoco.FatalError) as exc:
            wall += time.perf_counter() - t1
            cpu += time.process_time() - c1
            stable, message = False, str(exc)
            break
        wall += time.perf_counter() - t1
        cpu += time.process_time() - c1
        done = int(target)
        a = sim.fold_angles()
        times.append(sim.time)
        fa.append(a)
        strain = max(strain, float(np.abs(sim.edge_strain()).max(initial=0.0)))
    measured = np.array(fa).reshape(len(fa), len(src))
    if not stable or not len(measured) or not np.isfinite(measured).all():
        return DrivingResult(case, settings, False, nan, nan, strain, wall, compile_s, done, dt,
                             np.array(times), empty, np.degrees(measured), np.zeros((0, 0)),
                             message or "non-finite fold angles", cpu)
    drive, pred, mask = _theory(case, src, measured)
    err = np.degrees(np.abs(measured - pred))[:, mask]
    if not np.isfinite(err).all():  # past a dead point of the theory: report, never hide
        return DrivingResult(case, settings, False, nan, nan, strain, wall, compile_s, done, dt,
                             np.array(times), np.degrees(drive), np.degrees(measured),
                             np.degrees(pred), "theory undefined at the measured angle", cpu)
    return DrivingResult(case, settings, True, float(err.max()),
                         float(np.sqrt(np.mean(err**2))), strain, wall, compile_s, done, dt,
                         np.array(times), np.degrees(drive), np.degrees(measured),
                         np.degrees(pred), message, cpu)
