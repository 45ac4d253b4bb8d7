"""Quasi-static loading of a scene: force-displacement curves from the MuJoCo simulator.

:func:`quasi_static_load` drives chosen actuators of a scene slowly and records, at every
sample, the displacement of each driven joint (m, from the start shape), the force its
actuator applies (N; at equilibrium it is the reaction of the sheet), the kinetic energy and
the work done by the drivers, and the *reaction* of the sheet on each driven joint.

* ``mode="displacement"``: the actuators must be ``position`` servos; their targets follow
  ``amplitude * s(t / ramp_time)`` with the smooth ramp ``s(u) = 3u^2 - 2u^3`` (zero velocity at
  both ends, so that the ramp excites no vibration), then hold.  The recorded displacement is
  the joint's *actual* position (a servo lags its target by ``force / kp``).
* ``mode="force"``: the actuators must be ``motor`` actuators; their force (N, times
  ``gear``) follows the same ramp.

Two force columns.  ``force`` is MuJoCo's ``actuator_force`` as the step leaves it; a
position servo's is computed from the control of the step just taken against the state
before it, so during a ramp it leads the sheet's force by about ``kp dt dq/dt`` (measured on
the Kresling cell: 0.006 N per servo at ``kp = 1e3 N/m``, ``dt = 2 ms``, ``3 mm/s``, 12 % of the
peak force at a 150 s ramp, falling as 1/ramp time).  ``reaction`` is the sheet's own force
on each driven joint at the recorded state, ``-(qfrc_passive + qfrc_constraint)`` on the
joint's degree of freedom after ``mj_forward`` (elastic, fold and constraint forces; no
inertia of the driven vertex): what a quasi-static driver must apply, and the quantity a
static model (the bar-and-hinge ``solve_displacement`` force) computes.  At a hold both
columns agree.

Quasi-static criterion (checked, reported, and enforced with ``require=True``): after the
first quarter of the ramp, the kinetic energy stays below ``ke_fraction`` times the work done by
the drivers, ``W(t) = sum_i int F_i dq_i`` (for a conservative sheet loaded quasi-statically
``W`` is its elastic energy).  Inertial forces then stay a small fraction of the elastic
ones.  A run that fails it says by how much and asks for a longer ``ramp_time``.

Only the public :class:`~origami.sim.run.Simulation` API is used (signals are replaced
through ``controls=``).  A scene may declare its loading in a ``loading`` section
(:class:`~origami.sim.scene.LoadingSpec`: ``actuators``, ``amplitude``, ``mode``,
``ramp_time``, ``hold_time``, ``samples``, ``ke_fraction``, ``require``); then
``quasi_static_load(scene)`` needs no other argument and :func:`run_scene_loading` writes
the record (the entry point for ``origami simulate`` on a scene with that section).

>>> import numpy as np
>>> from origami.sim.scene import _SQUARE_FOLD
>>> scene = {"version": 1, "pattern": {"fold": _SQUARE_FOLD}, "gravity": [0, 0, 0],
...     "material": {"density": 8.0}, "folds": {"default": {"model": "spring", "stiffness": 1}},
...     "joints": [{"vertices": [0, 2, 3], "type": "pinned"}],
...     "actuators": [{"name": "push", "joint": "v1_z", "type": "position", "kp": 50}]}
>>> rec = quasi_static_load(scene, ["push"], amplitude=0.1, ramp_time=1.0, hold_time=0.1)
>>> rec.units["force"], bool(rec.quasi_static["ok"]), bool(rec.force[-1, 0] > 0)
('N', True, True)
>>> scene["loading"] = {"actuators": ["push"], "amplitude": 0.1, "hold_time": 0.1}
>>> rec = quasi_static_load(scene)  # the scene's loading section
>>> rec.mode, rec.units["target"], bool(rec.quasi_static["ok"])
('displacement', 'm', True)
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from origami.atomic import atomic_write_text
from origami.errors import SceneError, SimulationError
from origami.sim.run import Simulation
from origami.sim.scene import load_scene, scene_to_dict

__all__ = ["RECORD_FILES", "LoadingRecord", "quasi_static_load", "run_scene_loading",
           "smooth_ramp"]


def smooth_ramp(u):
    """``3u^2 - 2u^3`` clipped to ``[0, 1]`` (zero slope at both ends).

    >>> smooth_ramp(np.array([-1.0, 0.5, 2.0])).tolist()
    [0.0, 0.5, 1.0]
    """
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    return 3 * u**2 - 2 * u**3


@dataclasses.dataclass(eq=False)
class LoadingRecord:
    """A force-displacement record of driven actuators (one row per sample).

    Attributes
    ----------
    time : (S,) s
    displacement : (S, n) m
        Actual displacement of each driven joint from the start shape.
    force : (S, n) N
        Force of each driver on the sheet (``actuator_force``; the sheet's reaction at
        equilibrium, see the module notes for its lead during a ramp).
    target : (S, n)
        The ramped control: target displacement (m) or force (N).
    kinetic : (S,) J;  work : (S,) J
    positions : (S, V, 3) m
    drives : list of str;  mode : str
    quasi_static : dict
        ``criterion``, ``ke_fraction``, ``max_ratio`` (largest KE / W after a quarter of the
        ramp), ``ok``.
    built : BuiltModel
        The model that ran (mesh, start shape, fold springs: :mod:`origami.sim.fields`).
    """

    time: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    target: np.ndarray
    kinetic: np.ndarray
    work: np.ndarray
    positions: np.ndarray
    drives: list
    mode: str
    quasi_static: dict
    units: dict = dataclasses.field(default_factory=lambda: {
        "time": "s", "displacement": "m", "force": "N", "kinetic": "J", "work": "J"})
    #: the :class:`~origami.sim.build.BuiltModel` of the run (for its fields)
    built: object = None
    #: (S, n) N: the sheet's force on each driven joint at the recorded state (module notes)
    reaction: np.ndarray | None = None

    @property
    def total_reaction(self) -> np.ndarray:
        """(S,) sum of the sheet's reactions on the driven joints, N."""
        return self.reaction.sum(axis=1)

    @property
    def total_force(self) -> np.ndarray:
        """(S,) sum of the drivers' forces, N."""
        return self.force.sum(axis=1)

    @property
    def mean_displacement(self) -> np.ndarray:
        """(S,) mean displacement of the driven joints, m."""
        return self.displacement.mean(axis=1)

    def columns(self) -> dict:
        """Scalar and per-drive columns, name -> list (names carry the units)."""
        out = {"time_s": self.time.tolist(),
               "mean_displacement_m": self.mean_displacement.tolist(),
               "total_force_N": self.total_force.tolist(),
               "total_reaction_N": self.total_reaction.tolist(),
               "kinetic_J": self.kinetic.tolist(), "work_J": self.work.tolist()}
        for i, d in enumerate(self.drives):
            out[f"{d}_displacement_m"] = self.displacement[:, i].tolist()
            out[f"{d}_force_N"] = self.force[:, i].tolist()
            out[f"{d}_reaction_N"] = self.reaction[:, i].tolist()
        return out

    def save(self, path: str | os.PathLike, *, meta: Mapping | None = None) -> Path:
        """Write the columns to ``.csv`` or ``.json`` (with mode, units, the quasi-static
        check and the entries of ``meta``) atomically; positions are not written (use the
        fields exporter)."""
        path = Path(path)
        cols = self.columns()
        if path.suffix == ".json":
            doc = {**(meta or {}), "mode": self.mode, "drives": list(self.drives),
                   "units": self.units, "quasi_static": self.quasi_static, **cols}
            return atomic_write_text(path, json.dumps(doc, indent=1) + "\n")
        if path.suffix != ".csv":
            raise ValueError(f"{path}: expected a .csv or .json file name")
        names = list(cols)
        rows = [",".join(names)] + [",".join(f"{cols[n][i]:.12g}" for n in names)
                                    for i in range(len(self.time))]
        return atomic_write_text(path, "\n".join(rows) + "\n")


def quasi_static_load(scene, drives: Sequence[str] | None = None, *, amplitude=None,
                      mode: str | None = None, ramp_time: float | None = None,
                      hold_time: float | None = None, record_every: int | None = None,
                      ke_fraction: float | None = None, require: bool | None = None,
                      samples: int | None = None) -> LoadingRecord:
    """Drive actuators slowly and record the force-displacement curve (module notes).

    Every argument left at None is taken from the scene's ``loading`` section
    (:class:`~origami.sim.scene.LoadingSpec`), so ``quasi_static_load(scene)`` runs the
    loading the scene declares; without that section ``drives`` and ``amplitude`` are
    required and the rest default to ``mode="displacement"``, ``ramp_time=1``,
    ``hold_time=0.2``, 200 samples, ``ke_fraction=0.01``, ``require=False``.

    Parameters
    ----------
    scene : Scene, mapping or path
        Must define the actuators named in ``drives``.
    drives : sequence of str, optional
        Actuator names (``loading.actuators``).
    amplitude : float or (n,) float, optional
        Final displacement (m, ``"displacement"``) or force (N, ``"force"``) per drive.
    mode : {"displacement", "force"}, optional
    ramp_time, hold_time : float, optional
        Ramp duration and a hold at the final value, s.
    record_every : int, optional
        Steps between samples (default: ``samples`` samples over the run).
    ke_fraction : float, optional
        Quasi-static bound on kinetic energy / work.
    require : bool, optional
        Raise :class:`~origami.errors.SimulationError` when the bound is exceeded.
    samples : int, optional
        Samples over ramp and hold (when ``record_every`` is not given).

    Returns
    -------
    LoadingRecord

    Raises
    ------
    SceneError
        Neither the arguments nor a ``loading`` section say what to drive.
    """
    sc = load_scene(scene) if not isinstance(scene, Mapping) else load_scene(dict(scene))
    sec = sc.loading

    def pick(value, name, fallback):
        if value is not None:
            return value
        return getattr(sec, name) if sec is not None else fallback

    if drives is None and sec is None:
        raise SceneError("the scene has no loading section and no drives were given; add "
                         "loading = {actuators = [...], amplitude = ...}", key="loading")
    drives = list(pick(drives, "actuators", None))
    amplitude = pick(amplitude, "amplitude", None)
    if amplitude is None:
        raise SceneError("give the loading amplitude (m or N)", key="loading.amplitude")
    mode = pick(mode, "mode", "displacement")
    ramp_time = float(pick(ramp_time, "ramp_time", 1.0))
    hold_time = float(pick(hold_time, "hold_time", 0.2))
    ke_fraction = float(pick(ke_fraction, "ke_fraction", 0.01))
    require = bool(pick(require, "require", False))
    samples = int(pick(samples, "samples", 200))
    if mode not in ("displacement", "force"):
        raise ValueError(f"mode must be 'displacement' or 'force', got {mode!r}")
    acts = {a.name: a for a in sc.actuators}
    want = "position" if mode == "displacement" else "motor"
    for d in drives:
        if d not in acts:
            raise SimulationError(f"no actuator named {d!r} to drive; actuators: "
                                  f"{sorted(acts)}")
        if acts[d].kind != want:
            raise SimulationError(f"actuator {d!r} is a {acts[d].kind!r} actuator; "
                                  f"{mode} control needs {want!r} actuators")
        if (acts[d].gear or 1.0) != 1.0:
            raise SimulationError(f"actuator {d!r} has gear {acts[d].gear}; driven actuators "
                                  "need gear 1 (the record is in joint units, m and N)")
    amp = np.broadcast_to(np.asarray(amplitude, dtype=float), (len(drives),)).copy()
    if ramp_time <= 0 or hold_time < 0:
        raise ValueError("ramp_time must be > 0 and hold_time >= 0")

    controls = {d: (lambda t, a=a: a * float(smooth_ramp(t / ramp_time)))
                for d, a in zip(drives, amp, strict=True)}
    import mujoco

    sim = Simulation(sc, controls=controls)
    ids = [sim.built.actuator_names.index(d) for d in drives]
    mm = sim.model
    dofs = np.array([int(mm.jnt_dofadr[mm.actuator_trnid[i, 0]])
                     if mm.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_JOINT else -1
                     for i in ids])
    dt = sim.timestep
    total = ramp_time + hold_time
    nsteps = max(1, int(np.ceil(total / dt - 1e-9)))
    every = record_every or max(1, nsteps // max(1, samples))
    rows = {k: [] for k in ("t", "q", "f", "c", "ke", "x", "r")}

    def record():
        d = sim.data
        rows["t"].append(sim.time)
        rows["q"].append(d.actuator_length[ids].copy())
        rows["f"].append(d.actuator_force[ids].copy())
        rows["c"].append(d.ctrl[ids].copy())
        rows["ke"].append(sim.energies()["kinetic"])
        rows["x"].append(sim.vertex_positions())
        # the derived quantities of the recorded state (a step leaves them one step old);
        # mj_forward changes no state variable
        mujoco.mj_forward(mm, d)
        r = -(d.qfrc_passive[dofs] + d.qfrc_constraint[dofs])
        rows["r"].append(np.where(dofs >= 0, r, np.nan))

    record()
    done = 0
    while done < nsteps:
        n = min(every, nsteps - done)
        sim.step(n)
        done += n
        record()
    t = np.array(rows["t"])
    q = np.array(rows["q"])
    f = np.array(rows["f"])
    # driver work, trapezoid rule over the samples
    dw = 0.5 * (f[1:] + f[:-1]) * np.diff(q, axis=0)
    work = np.concatenate([[0.0], np.cumsum(dw.sum(axis=1))])
    ke = np.array(rows["ke"])
    late = t >= 0.25 * ramp_time
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(np.abs(work) > 0, ke / np.abs(work), np.inf)
    max_ratio = float(ratio[late].max(initial=0.0))
    qs = {"criterion": "kinetic energy <= ke_fraction x driver work after a quarter of the ramp",
          "ke_fraction": float(ke_fraction), "max_ratio": max_ratio,
          "ok": bool(max_ratio <= ke_fraction), "ramp_time_s": float(ramp_time),
          "timestep_s": float(dt)}
    if require and not qs["ok"]:
        raise SimulationError(f"loading is not quasi-static: kinetic energy reached "
                              f"{max_ratio:.3g} x the driver work (bound {ke_fraction:.3g}); "
                              f"increase ramp_time (now {ramp_time:.3g} s) or add damping")
    units = {"time": "s", "displacement": "m", "force": "N", "kinetic": "J", "work": "J",
             "reaction": "N", "target": "m" if mode == "displacement" else "N"}
    return LoadingRecord(time=t, displacement=q, force=f, target=np.array(rows["c"]),
                         kinetic=ke, work=work, positions=np.array(rows["x"]),
                         drives=list(drives), mode=mode, quasi_static=qs, units=units,
                         built=sim.built, reaction=np.array(rows["r"]))


#: Files :func:`run_scene_loading` writes into its output directory.
RECORD_FILES = ("force_displacement.csv", "force_displacement.json")


def run_scene_loading(scene, out_dir: str | os.PathLike) -> LoadingRecord:
    """Run the scene's ``loading`` section and write its force-displacement record.

    Writes :data:`RECORD_FILES` into ``out_dir`` (created if needed), each atomically: the
    CSV columns (names carry the units) and a JSON document with ``mode``, ``drives``,
    ``units``, the ``quasi_static`` check, the ``loading`` section as given, the scene
    ``name`` and the same columns.  Nothing is written when the run fails (an unstable run,
    or a quasi-static bound broken with ``loading.require``).

    Parameters
    ----------
    scene : Scene, mapping or path
        Must have a ``loading`` section.
    out_dir : path

    Returns
    -------
    LoadingRecord

    Raises
    ------
    SceneError
        The scene has no ``loading`` section.
    SimulationError
        The run was unstable or not quasi-static while ``loading.require`` is true.
    """
    sc = load_scene(scene) if not isinstance(scene, Mapping) else load_scene(dict(scene))
    if sc.loading is None:
        raise SceneError("the scene has no loading section (loading = {actuators = [...], "
                         "amplitude = ...})", key="loading")
    rec = quasi_static_load(sc)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    meta = {"scene": sc.name, "loading": scene_to_dict(sc)["loading"]}
    rec.save(out / RECORD_FILES[0])
    rec.save(out / RECORD_FILES[1], meta=meta)
    return rec
