"""Running a scene: the batch :func:`simulate` (and the interactive :class:`Simulation`).

Batch runs
----------
:func:`simulate` steps for ``sim.duration``, records the requested quantities at
``sim.record_rate`` and returns a :class:`SimResult` (``save(dir)`` writes ``results.npz``,
``summary.json`` and ``fold_angles.csv`` atomically).

It steps a :class:`Simulation` (instability-checked: an unstable run stops with a
SimulationError naming the step, the time and what to change, see
:mod:`origami.sim.simulation`), stops too on a NaN in a recorded quantity, and builds the
run summary (sizes, timing, final fold angles by pattern edge, object poses).

Module layout
-------------
:mod:`origami.sim.simulation` (:class:`Simulation`, :data:`CHECK_WALL_S`),
:mod:`origami.sim.controls` (:func:`signal_values`), :mod:`origami.sim.results`
(:class:`SimResult`, :func:`read_results`: the output set and its manifest); this module
steps and records a batch run.  Every name above stays importable from here.
"""

from __future__ import annotations

import math
import os
import sys
import time as _time
from collections.abc import Callable, Mapping

import mujoco
import numpy as np

from origami.errors import SimulationError
from origami.sim.build import BuiltModel
from origami.sim.controls import signal_values
from origami.sim.measure import contact_forces, edge_strain
from origami.sim.results import SimResult, read_results
from origami.sim.scene import Scene
from origami.sim.simulation import CHECK_WALL_S, Simulation

__all__ = ["CHECK_WALL_S", "SimResult", "Simulation", "read_results", "signal_values", "simulate"]


def _progress(frac: float, t: float, total: float, t0: float) -> None:
    width = 30
    n = int(round(frac * width))
    el = _time.perf_counter() - t0
    eta = el / frac - el if frac > 0 else 0.0
    sys.stderr.write(f"\r[{'#' * n}{'-' * (width - n)}] {100 * frac:5.1f}%  t={t:.3f}/"
                     f"{total:.3f} s  elapsed {el:.1f} s  eta {eta:.1f} s")
    sys.stderr.flush()


def simulate(scene: Scene | BuiltModel | Mapping | str | os.PathLike, *,
             controls: Mapping[str, Callable[[float], float]] | None = None,
             progress: bool = False, duration: float | None = None) -> SimResult:
    """Run a scene for ``sim.duration`` (or ``duration``) and record it.

    Parameters
    ----------
    scene : Scene, BuiltModel, mapping or path
    controls : mapping of str -> callable(t) -> float, optional
        Actuator signals replacing the scene's.
    progress : bool
        Draw a progress bar on stderr (runs longer than about a second).
    duration : float, optional
        Overrides ``sim.duration``.

    Returns
    -------
    SimResult

    Raises
    ------
    SimulationError
        On instability (step, time and a remedy in the message).

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> res = simulate(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...     "joints": [{"vertices": [0, 2], "type": "pinned"}], "sim": {"duration": 0.1}}))
    >>> res["positions"].shape[1:], res.summary["steps"]
    ((4, 3), 50)
    """
    sim = Simulation(scene, controls=controls)
    sc = sim.scene
    total = sc.sim.duration if duration is None else float(duration)
    if not (math.isfinite(total) and total > 0):
        from origami.errors import SceneError

        raise SceneError(f"must be a finite number > 0, got {total}", key="sim.duration")
    dt = sim.timestep
    nsteps = max(1, int(math.ceil(total / dt - 1e-9)))
    every = _record_every(sc.sim.record_rate, dt)
    rec = set(sc.sim.record)
    series: dict[str, list] = {k: [] for k in (
        "time", "positions", "fold_angles", "strain", "flatness", "contact_objects",
        "contact_objects_sheet", "contact_objects_ground", "contact_ground",
        "ncon", "kinetic", "potential", "fold_energy", "object_pos",
        "object_quat", "ctrl", "actuator_force")}
    max_strain = 0.0

    def finite(name, value):
        v = np.asarray(value, dtype=float)
        if not np.isfinite(v).all():
            k = int(np.flatnonzero(~np.isfinite(v.ravel()))[0]) if v.ndim else 0
            raise SimulationError(f"{name} became NaN/Inf (entry {k}); {sim._remedy()}",
                                  step=sim.steps, time=sim.time)
        return value

    def record():
        nonlocal max_strain
        series["time"].append(sim.time)
        # one read of the positions and one evaluation of every dihedral per record
        x = finite("vertex positions", sim.vertex_positions())
        if "positions" in rec:
            series["positions"].append(x)
        raw, panel = sim._sheet_angles(x)
        fa = finite("fold angles", sim._unwrap(raw))
        if "fold_angles" in rec:
            series["fold_angles"].append(fa)
        s = finite("edge strain", edge_strain(x, sim._edges, sim.built.rest_lengths))
        max_strain = max(max_strain, float(np.abs(s).max(initial=0.0)))
        if "strain" in rec:
            series["strain"].append(s)
        if "flatness" in rec:
            series["flatness"].append(sim._flatness(panel))
        if "contacts" in rec:
            # mech (issue 15): the object's contact force split by partner (sheet / ground)
            obj, ground, ncon, parts = contact_forces(
                sim.model, sim.data, sim.built.object_geom, sim.built.ground_geom,
                by_partner=True)
            series["contact_objects"].append(obj)
            series["contact_objects_sheet"].append(parts[:, 0])
            series["contact_objects_ground"].append(parts[:, 1])
            series["contact_ground"].append(ground)
            series["ncon"].append(ncon)
        if "energy" in rec:
            en = sim._energies(raw)
            finite("kinetic energy", en["kinetic"])
            finite("fold energy", en["fold"])
            series["kinetic"].append(en["kinetic"])
            series["potential"].append(en.get("potential", np.nan))
            series["fold_energy"].append(en["fold"])
        if "objects" in rec and sim.built.object_body:
            poses = sim.object_poses()
            series["object_pos"].append(np.array([p for p, _ in poses.values()]))
            series["object_quat"].append(np.array([q for _, q in poses.values()]))
        if "ctrl" in rec and sim.model.nu:
            series["ctrl"].append(sim.data.ctrl.copy())
            series["actuator_force"].append(sim.data.actuator_force.copy())

    t0 = _time.perf_counter()
    last_bar = t0
    record()
    done = 0
    since = 0  # steps since the last record
    while done < nsteps:
        # pieces of at most a few check chunks, so that the progress bar moves even when a
        # record interval holds a huge number of steps
        n = min(every - since, nsteps - done, 4 * sim._chunk)
        sim.step(n)
        done += n
        since += n
        if since == every or done == nsteps:
            record()
            since = 0
        if progress and _time.perf_counter() - last_bar > 0.25:
            last_bar = _time.perf_counter()
            _progress(done / nsteps, sim.time, total, t0)
    wall = _time.perf_counter() - t0
    if progress:
        _progress(1.0, sim.time, total, t0)
        sys.stderr.write("\n")
    built = sim.built
    data = {k: np.asarray(v) for k, v in series.items() if v}
    data["fold_edges"] = np.asarray(built.fold_edges)
    data["fold_source_edges"] = built.mesh.source_edge[built.fold_edges]
    data["edges"] = built.mesh.pattern.edges_vertices.copy()
    data["triangles"] = built.mesh.triangles.copy()
    summary = _summary(sim, nsteps, wall, total, max_strain, data)
    return SimResult(data=data, summary=summary, simulation=sim)


def _fold_angle_table(src: np.ndarray, fold_edges: np.ndarray, fa: np.ndarray) -> dict:
    """``{"edge<k>": deg}`` by pattern edge; the pieces of an edge split by refinement are
    ``edge<k>``, ``edge<k>.1``, ... (in mesh order), added folds ``edgeJ<mesh edge>``."""
    out: dict = {}
    seen: dict = {}
    for e, k, a in zip(src, fold_edges, fa, strict=True):
        if e < 0:
            key = f"edgeJ{int(k)}"
        else:
            n = seen.get(int(e), 0)
            seen[int(e)] = n + 1
            key = f"edge{int(e)}" + (f".{n}" if n else "")
        out[key] = round(float(np.degrees(a)), 4)
    return out


def _record_every(rate: float, dt: float) -> int:
    """Steps between two records of :func:`simulate`: ``max(1, round(1 / (rate dt)))``
    (at most one sample per step, so a step longer than ``1 / rate`` records every step).

    >>> _record_every(100.0, 1e-3), _record_every(100.0, 0.05)
    (10, 1)
    """
    return max(1, int(round(1.0 / (rate * dt))))


def _summary(sim: Simulation, nsteps: int, wall: float, total: float, max_strain: float,
             data: dict) -> dict:
    b, sc, m = sim.built, sim.scene, sim.model
    fa = sim.fold_angles()
    src = b.mesh.source_edge[b.fold_edges]
    out = {
        "scene": sc.name,
        "layout": b.layout,
        "vertices": int(b.mesh.pattern.num_vertices),
        "triangles": int(len(b.mesh.triangles)),
        "folds": int(len(b.fold_edges)),
        "dof": int(m.nv),
        "actuators": int(m.nu),
        "timestep": float(m.opt.timestep),
        "timestep_reason": b.options["reason"],
        "integrator": sc.sim.integrator,
        "solver": sc.sim.solver,
        "contact": not bool(m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT),
        "steps": int(nsteps),
        "duration": float(total),
        # samples per second asked for and recorded: at most one sample per step, so a
        # step longer than 1 / record_rate (e.g. a sheet holding its shape, 50 ms) records
        # every step, more slowly than asked
        "record_rate": float(sc.sim.record_rate),
        "record_rate_recorded": 1.0 / (_record_every(sc.sim.record_rate, float(m.opt.timestep))
                                       * float(m.opt.timestep)),
        "wall_time_s": round(wall, 4),
        "steps_per_s": round(nsteps / wall, 1) if wall > 0 else None,
        "realtime_factor": round(total / wall, 3) if wall > 0 else None,
        "final_fold_angles_deg": _fold_angle_table(src, b.fold_edges, fa),
        "max_edge_strain": float(max_strain),
    }
    if "flatness" in data:
        out["max_face_flatness_deg"] = float(np.degrees(np.max(data["flatness"], initial=0.0)))
    if b.object_body:
        poses = sim.object_poses()
        out["objects"] = {n: {"pos": [round(float(c), 6) for c in p]} for n, (p, _) in
                          poses.items()}
        if "object_pos" in data:
            for i, n in enumerate(poses):
                out["objects"][n]["min_z"] = float(data["object_pos"][:, i, 2].min())
    return out
