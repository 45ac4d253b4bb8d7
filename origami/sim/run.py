"""Running a scene: the interactive :class:`Simulation` and the batch :func:`simulate`.

Low-level stepping (for GUIs and scripts)
-----------------------------------------
>>> from origami.sim.scene import load_scene, _SQUARE_FOLD
>>> sim = Simulation(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
...                              "joints": [{"vertices": [0, 2], "type": "pinned"}]}))
>>> sim.step(100)                      # 100 steps of sim.timestep, instability-checked
>>> round(sim.time, 6)
0.2
>>> bool(sim.fold_angles()[0] != 0.0)  # the free flap fell: the fold moved
True
>>> sim.vertex_positions().shape
(4, 3)
>>> sim.reset(); sim.time
0.0

``Simulation(scene_or_built, controls=None)`` builds the model; ``step(n)`` advances ``n``
steps applying the actuator signals (or values held by ``set_ctrl(name, value)``, released by
``clear_ctrl(name)``); ``vertex_positions()``, ``fold_angles()`` (unwrapped, radians, valley
+), ``edge_strain()``, ``face_flatness()``, ``object_poses()``, ``contact_forces()``,
``energies()`` read the state; ``reset()`` returns to the start shape; ``check()`` raises
:class:`~origami.errors.SimulationError` on instability (``step`` calls it unless
``check=False``).  ``model``/``data`` are the raw MuJoCo objects.

Batch runs
----------
:func:`simulate` steps for ``sim.duration``, records the requested quantities at
``sim.record_rate`` and returns a :class:`SimResult` (``save(dir)`` writes ``results.npz``,
``summary.json`` and ``fold_angles.csv`` atomically).

Instability is never returned silently: NaN/Inf state, any MuJoCo warning
(``d.warning``: bad qacc -> MuJoCo would silently reset the state, constraint buffers full,
...), edge strain above ``sim.max_strain`` or a vertex faster than ``sim.max_speed`` stop the
run with a SimulationError naming the step, the time and what to change.  Every check is
NaN-safe (a NaN strain or speed fails it) and a NaN in a recorded quantity stops the run too.

How often: ``step(n)`` advances in chunks whose size adapts so that one chunk takes at most
about :data:`CHECK_WALL_S` of wall time (so a run with a tiny timestep is checked within a
fraction of a second, however many steps a record interval holds); after every chunk the
MuJoCo warning counters and the full :meth:`Simulation.check` are evaluated.  A warning
inside a chunk is located exactly by replaying the chunk one step at a time from a saved
state, so the error names the step that warned and its time (MuJoCo resets the state after
a bad acceleration, so the time read afterwards would be wrong).  MuJoCo's own printed
"WARNING: ..." text is captured (``mujoco.set_mju_user_warning``) and becomes part of the
one-line error instead of being printed.

Output set: :meth:`SimResult.save` first removes ``manifest.json``, then writes the files,
then writes ``manifest.json`` (names, sizes and SHA-256 of the set) last; a run killed in
between leaves no manifest, and :func:`read_results` refuses a folder whose manifest is
missing or does not match its files.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import os
import sys
import time as _time
from collections.abc import Callable, Mapping
from pathlib import Path

import mujoco
import numpy as np

from origami.atomic import atomic_output
from origami.errors import OrigamiError, SimulationError
from origami.sim.build import BuiltModel, build_model
from origami.sim.measure import (
    Unwrapper,
    contact_forces,
    edge_strain,
    face_flatness,
    fold_spring_energy,
    sheet_fold_angles,
)
from origami.sim.scene import Scene, load_scene

__all__ = ["CHECK_WALL_S", "SimResult", "Simulation", "read_results", "signal_values", "simulate"]

#: Longest stretch of wall time (s) stepped between two stability checks.
CHECK_WALL_S = 0.2
_MAX_CHUNK = 1 << 20
_CTRL_BLOCK = 4096  # steps whose controls are evaluated at once
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
_MANIFEST = "manifest.json"
_MAX_MESSAGE = 300


@contextlib.contextmanager
def _captured_mujoco_warnings(sink: list):
    """Collect MuJoCo's warning texts in ``sink`` instead of letting MuJoCo print them."""
    prev = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(sink.append)
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(prev)


def _short(text: str, limit: int = _MAX_MESSAGE) -> str:
    """``text`` on one line, cut to ``limit`` characters with the count of the rest."""
    one = " ".join(str(text).split())
    if len(one) <= limit:
        return one
    return f"{one[:limit]}... ({len(one) - limit} more characters)"

_WARNINGS = {
    int(mujoco.mjtWarning.mjWARN_INERTIA): "bad inertia",
    int(mujoco.mjtWarning.mjWARN_CONTACTFULL): "contact buffer full",
    int(mujoco.mjtWarning.mjWARN_CNSTRFULL): "constraint buffer full",
    int(mujoco.mjtWarning.mjWARN_BADQPOS): "bad qpos (NaN/Inf or huge)",
    int(mujoco.mjtWarning.mjWARN_BADQVEL): "bad qvel (NaN/Inf or huge)",
    int(mujoco.mjtWarning.mjWARN_BADQACC): "bad qacc (MuJoCo would reset the state)",
    int(mujoco.mjtWarning.mjWARN_BADCTRL): "bad ctrl (NaN/Inf)",
}


def signal_values(signal: Callable[[float], float], times: np.ndarray) -> np.ndarray:
    """``signal(t)`` for every ``t`` in ``times``, vectorised for the scene's signal kinds.

    The same arithmetic as :meth:`origami.sim.scene.signals.Signal.__call__` (so the same
    values to the last bit; a test compares them), array-wise for ``constant``, ``ramp`` and
    ``piecewise``; ``sine`` evaluates :func:`math.sin` per time (NumPy's ``sin`` may differ
    in the last bit); anything else (library callables) is called once per time.

    Parameters
    ----------
    signal : callable(t) -> float
        A :class:`~origami.sim.scene.signals.Signal` or any callable.
    times : (n,) float

    Returns
    -------
    (n,) float

    Examples
    --------
    >>> from origami.sim.scene.signals import Signal
    >>> ramp = Signal("ramp", {"from": 0.0, "to": 1.0, "start": 1.0, "end": 3.0})
    >>> signal_values(ramp, np.array([0.0, 2.0, 4.0])).tolist()
    [0.0, 0.5, 1.0]
    """
    t = np.asarray(times, dtype=float)
    kind = getattr(signal, "kind", None)
    p = getattr(signal, "params", None)
    if kind == "constant":
        return np.full(t.shape, float(p.get("value", 0.0)))
    if kind == "ramp":
        t0, t1 = float(p.get("start", 0.0)), float(p["end"])
        a, b = float(p.get("from", 0.0)), float(p["to"])
        with np.errstate(divide="ignore", invalid="ignore"):
            mid = a + (b - a) * (t - t0) / (t1 - t0)
        return np.where(t <= t0, a, np.where(t >= t1, b, mid))
    if kind == "piecewise":
        times_p, values = p["times"], p["values"]
        if p.get("interp", "linear") == "step":
            k = np.searchsorted(times_p, t, side="right") - 1
            return np.asarray(values, dtype=float)[np.maximum(k, 0)]
        return np.interp(t, times_p, values).astype(float)
    if kind == "sine":
        start = float(p.get("start", 0.0))
        off = float(p.get("offset", 0.0))
        w = 2.0 * math.pi * float(p["frequency"])
        amp, ph = float(p["amplitude"]), math.radians(float(p.get("phase", 0.0)))
        arg = w * (t - start) + ph
        out = off + amp * np.fromiter(map(math.sin, arg.tolist()), dtype=float, count=len(t))
        return np.where(t < start, off, out)
    return np.fromiter((float(signal(float(x))) for x in t.tolist()), dtype=float,
                       count=len(t))


class Simulation:
    """An interactive, instability-checked simulation of a scene (see the module docs).

    Parameters
    ----------
    scene : Scene, BuiltModel, dict or path
        Anything :func:`~origami.sim.scene.load_scene` accepts, or a built model.
    controls : mapping of str -> callable(t) -> float, optional
        Replace the signals of these actuators (library use).
    """

    def __init__(self, scene: Scene | BuiltModel | Mapping | str | os.PathLike, *,
                 controls: Mapping[str, Callable[[float], float]] | None = None):
        if isinstance(scene, BuiltModel):
            built = scene
            if controls:
                built = dataclasses.replace(built, scene=load_scene(built.scene,
                                                                    controls=controls))
        else:
            built = build_model(load_scene(scene, controls=controls))
        self.built = built
        self.scene = built.scene
        self.model = built.model
        self.data = mujoco.MjData(self.model)
        mesh = built.mesh
        self._edges = mesh.pattern.edges_vertices
        self._fold_e = self._edges[built.fold_edges]
        self._fold_p = mesh.pairs[built.fold_edges]
        self._panel_e = self._edges[mesh.panel_edges]
        self._panel_p = mesh.pairs[mesh.panel_edges]
        self._panel_face = mesh.triangle_face[mesh.pairs[mesh.panel_edges, 0]]
        self._nfaces = int(mesh.triangle_face.max()) + 1 if len(mesh.triangle_face) else 0
        self._panel_rest = sheet_fold_angles(built.start, mesh.triangles, self._panel_e,
                                             self._panel_p)
        self._moving = np.flatnonzero(built.vertex_body >= 0)
        self._bodies = built.vertex_body[self._moving]
        self._signals = [a.signal for a in self.scene.actuators]
        self._held: dict[int, float] = {}
        self._unwrap = Unwrapper()
        scale = max(mesh.pattern.scale, 1e-9)
        g = float(np.linalg.norm(self.scene.gravity))
        self.max_speed = self.scene.sim.max_speed or max(20.0, 5.0 * g * self.scene.sim.duration,
                                                         1000.0 * scale)
        self.max_strain = self.scene.sim.max_strain
        self._chunk = 1
        self._state = np.empty(mujoco.mj_stateSize(self.model, _STATE))
        self.reset()

    # -- state -------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time, s."""
        return float(self.data.time)

    @property
    def timestep(self) -> float:
        """The model's timestep, s."""
        return float(self.model.opt.timestep)

    def reset(self) -> None:
        """Back to the start shape at t = 0 (held controls are kept)."""
        mujoco.mj_resetData(self.model, self.data)
        self._mj_messages: list[str] = []
        with _captured_mujoco_warnings(self._mj_messages):
            self._apply_ctrl()
            mujoco.mj_forward(self.model, self.data)
        self._unwrap.reset()
        self._clear_warnings()
        self.steps = 0
        self._unwrap(self._raw_fold_angles())

    # -- controls ----------------------------------------------------------------------
    def _actuator(self, name: str) -> int:
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        if i < 0:
            raise KeyError(f"no actuator named {name!r}; actuators: "
                           f"{list(self.built.actuator_names)}")
        return i

    def set_ctrl(self, name: str, value: float) -> None:
        """Hold actuator ``name`` at ``value`` (overrides its signal until clear_ctrl)."""
        self._held[self._actuator(name)] = float(value)
        self._apply_ctrl()

    def clear_ctrl(self, name: str | None = None) -> None:
        """Return actuator ``name`` (all when None) to its scene signal."""
        if name is None:
            self._held.clear()
        else:
            self._held.pop(self._actuator(name), None)

    def _apply_ctrl(self) -> None:
        if not self._signals:
            return
        t = float(self.data.time)
        for i, s in enumerate(self._signals):
            self.data.ctrl[i] = self._held[i] if i in self._held else s(t)

    def _advance(self, n: int) -> None:
        m, d = self.model, self.data
        n = int(n)
        if not self._signals:
            mujoco.mj_step(m, d, n)
            return
        # the controls of a block of steps are evaluated at once (signal_values), then
        # applied before each step: the same values as calling _apply_ctrl every step
        dt = float(m.opt.timestep)
        ctrl = d.ctrl
        while n > 0:
            k = min(n, _CTRL_BLOCK)
            steps = np.full(k, dt)
            steps[0] = d.time
            times = np.cumsum(steps)  # sequential sums: MuJoCo's own time += timestep
            u = np.empty((k, len(self._signals)))
            for i, s in enumerate(self._signals):
                u[:, i] = self._held[i] if i in self._held else signal_values(s, times)
            for row in u:
                ctrl[:] = row
                mujoco.mj_step(m, d)
            n -= k

    def _warning_counts(self) -> np.ndarray:
        return self.data.warning.number.copy()

    def _clear_warnings(self) -> None:
        """Zero MuJoCo's warning counters.  They are the only reliable signal: MuJoCo's own
        reset after a bad acceleration zeroes them before counting that warning, so a
        count compared with an older non-zero count can miss it; and MuJoCo only reports
        the text of a warning whose counter was zero."""
        self.data.warning.number[:] = 0
        self._warn0 = self._warning_counts()

    def step(self, n: int = 1, *, check: bool = True) -> None:
        """Advance ``n`` steps (controls are evaluated before every step).

        With ``check`` (default) the state is checked after every chunk of at most about
        :data:`CHECK_WALL_S` wall seconds, and a MuJoCo warning is located to its step.
        """
        n = int(n)
        if not check:
            with _captured_mujoco_warnings(self._mj_messages):
                self._advance(n)
            self.steps += n
            return
        m, d = self.model, self.data
        done = 0
        with _captured_mujoco_warnings(self._mj_messages):
            while done < n:
                k = min(n - done, self._chunk)
                if k > 1:
                    mujoco.mj_getState(m, d, self._state, _STATE)
                self._clear_warnings()
                t_before = float(d.time)
                w0 = _time.perf_counter()
                self._advance(k)
                elapsed = _time.perf_counter() - w0
                if (self._warning_counts() > self._warn0).any() or not (
                        np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
                    self._locate(k, t_before)
                done += k
                self.steps += k
                self.check()
                if elapsed < 0.25 * CHECK_WALL_S:
                    self._chunk = min(2 * self._chunk, _MAX_CHUNK)
                elif elapsed > CHECK_WALL_S:
                    self._chunk = max(1, self._chunk // 2)

    def _locate(self, k: int, t_before: float) -> None:
        """A warning or non-finite state appeared within the last ``k`` steps (the state
        before them saved when ``k > 1``): replay them one at a time and raise naming the
        first bad step and the time at which it started."""
        m, d = self.model, self.data
        if k == 1:
            self._raise_bad(self.steps + 1, t_before)
        mujoco.mj_setState(m, d, self._state, _STATE)
        self._mj_messages.clear()
        self._clear_warnings()  # (the counters are not part of the saved state)
        for i in range(k):
            t = float(d.time)
            self._advance(1)
            if (self._warning_counts() > 0).any() or not (
                    np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
                self._raise_bad(self.steps + i + 1, t)
        # not reproduced by the replay: fall through to check() at the end of the chunk

    def _raise_bad(self, step: int, t: float) -> None:
        now = self._warning_counts()
        new = np.flatnonzero(now > self._warn0)
        self._warn0 = now
        self.steps = step
        where = dict(step=step, time=t)
        if len(new):
            names = [_WARNINGS.get(int(j), f"warning {int(j)}") for j in new]
            said = f" ({_short(self._mj_messages[0], 160)})" if self._mj_messages else ""
            raise SimulationError(f"MuJoCo warned: {', '.join(names)}{said}; "
                                  f"{self._remedy()}", **where)
        raise SimulationError(f"the state became NaN/Inf; {self._remedy()}", **where)

    # -- readers -----------------------------------------------------------------------
    def vertex_positions(self) -> np.ndarray:
        """(V, 3) current vertex positions (pinned vertices at their start)."""
        x = self.built.start.copy()
        x[self._moving] = self.data.xpos[self._bodies]
        return x

    def _raw_fold_angles(self) -> np.ndarray:
        return sheet_fold_angles(self.vertex_positions(), self.built.mesh.triangles, self._fold_e,
                                 self._fold_p)

    def fold_angles(self) -> np.ndarray:
        """(N,) fold angles (rad, valley +) of ``built.fold_edges``, unwrapped through +-pi
        relative to the previous call."""
        return self._unwrap(self._raw_fold_angles())

    def edge_strain(self) -> np.ndarray:
        """(E,) strain of every triangulated edge relative to the start shape."""
        return edge_strain(self.vertex_positions(), self._edges, self.built.rest_lengths)

    def face_flatness(self) -> np.ndarray:
        """(F,) largest change (rad) of a panel-edge dihedral within each face."""
        a = sheet_fold_angles(self.vertex_positions(), self.built.mesh.triangles, self._panel_e,
                              self._panel_p)
        return face_flatness(a, self._panel_rest, self._panel_face, self._nfaces)

    def object_poses(self) -> dict:
        """``{name: (pos (3,), quat (4,))}`` of the rigid objects."""
        return {n: (self.data.xpos[b].copy(), self.data.xquat[b].copy())
                for n, b in self.built.object_body.items()}

    def contact_forces(self):
        """(objects (n, 3), ground (3,), ncon): total contact forces in N, world frame."""
        return contact_forces(self.model, self.data, self.built.object_geom,
                              self.built.ground_geom)

    def energies(self) -> dict:
        """Kinetic, gravitational+spring potential (MuJoCo, when the energy flag is on) and
        fold-spring energies, J."""
        out = {}
        m, d = self.model, self.data
        if m.opt.enableflags & mujoco.mjtEnableBit.mjENBL_ENERGY:
            out["potential"] = float(d.energy[0])
            out["kinetic"] = float(d.energy[1])
        else:
            v = np.zeros(m.nv)
            mujoco.mj_mulM(m, d, v, d.qvel)
            out["kinetic"] = 0.5 * float(d.qvel @ v)
        out["fold"] = fold_spring_energy(self._raw_fold_angles(), self.built.fold_rest,
                                         self.built.fold_k)
        return out

    # -- checks ------------------------------------------------------------------------
    def _remedy(self) -> str:
        dt = self.timestep
        return (f"reduce sim.timestep (now {dt:.3g} s, try {dt / 4:.3g}), keep integrator "
                "'discrete', or lower the stiffest element (actuator kp, fold stiffness, "
                "material.young)")

    def check(self) -> None:
        """Raise SimulationError if the state is unstable (see the module docs).

        NaN-safe: a NaN speed or strain fails (``not value <= limit``).
        """
        d = self.data
        where = dict(step=self.steps, time=self.time)
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            raise SimulationError(f"the state became NaN/Inf; {self._remedy()}", **where)
        now = self._warning_counts()
        new = np.flatnonzero(now > self._warn0)
        if len(new):
            names = [_WARNINGS.get(int(i), f"warning {int(i)}") for i in new]
            self._warn0 = now
            said = f" ({_short(self._mj_messages[0], 160)})" if self._mj_messages else ""
            raise SimulationError(f"MuJoCo warned: {', '.join(names)}{said}; {self._remedy()}",
                                  **where)
        if len(self._moving):
            speed = float(np.abs(d.qvel).max(initial=0.0))
            if not speed <= self.max_speed:
                raise SimulationError(f"a vertex/object moves at {speed:.3g} m/s (limit "
                                      f"{self.max_speed:.3g}, sim.max_speed): runaway energy; "
                                      f"{self._remedy()}", **where)
        s = np.abs(self.edge_strain())
        strain = float(s.max(initial=0.0))
        if not strain <= self.max_strain:
            k = int(np.flatnonzero(~(s <= self.max_strain))[0])
            raise SimulationError(f"edge strain {strain:.3g} (edge {k}) exceeds sim.max_strain "
                                  f"{self.max_strain:.3g}: the sheet is tearing apart; "
                                  f"{self._remedy()}", **where)


# ----------------------------------------------------------------------------- batch runs
@dataclasses.dataclass(eq=False)
class SimResult:
    """Recorded time series of a run and its summary.

    ``data`` maps names to arrays with the sample axis first: ``time (S,)``, ``positions
    (S, V, 3)``, ``fold_angles (S, N)`` (rad, unwrapped), ``strain (S, E)``, ``flatness
    (S, F)``, ``contact_objects (S, n_obj, 3)`` (and its parts from the sheet and from the
    ground, ``contact_objects_sheet``/``contact_objects_ground``), ``contact_ground (S, 3)``,
    ``ncon (S,)``,
    ``kinetic``/``potential``/``fold_energy (S,)``, ``object_pos (S, n_obj, 3)``,
    ``object_quat (S, n_obj, 4)``, ``ctrl``/``actuator_force (S, nu)``; plus the index arrays
    ``fold_edges``, ``fold_source_edges``, ``edges``, ``triangles``.
    """

    data: dict
    summary: dict

    def __getitem__(self, key: str) -> np.ndarray:
        return self.data[key]

    def save(self, directory: str | os.PathLike) -> dict:
        """Write ``results.npz``, ``summary.json``, ``fold_angles.csv`` and, last,
        ``manifest.json`` into ``directory`` (created if needed; each file written to a
        temporary file and renamed).

        The old ``manifest.json`` is removed first, so a run killed half-way leaves a folder
        without a manifest (or with files that do not match it): :func:`read_results`
        refuses both.  Files of an older run that this one does not write are removed.

        Returns ``{kind: path}``.
        """
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        (out / _MANIFEST).unlink(missing_ok=True)
        paths = {}

        def atomic(name, write):
            with atomic_output(out / name) as tmp:
                write(str(tmp))
            paths[name] = str(out / name)

        def write_npz(tmp):
            with open(tmp, "wb") as fh:
                np.savez_compressed(fh, **self.data)

        atomic("results.npz", write_npz)
        atomic("summary.json", lambda tmp: Path(tmp).write_text(
            _json_text(self.summary), encoding="utf-8"))
        if "fold_angles" in self.data:
            src = self.data["fold_source_edges"]
            head = "time," + ",".join(f"edge{int(e)}_deg" for e in src)
            rows = np.column_stack([self.data["time"], np.degrees(self.data["fold_angles"])])
            atomic("fold_angles.csv", lambda tmp: np.savetxt(
                tmp, rows, delimiter=",", header=head, comments="", fmt="%.9g"))
        else:
            (out / "fold_angles.csv").unlink(missing_ok=True)
        files = {name: {"bytes": Path(p).stat().st_size, "sha256": _sha256(p)}
                 for name, p in paths.items()}
        atomic(_MANIFEST, lambda tmp: Path(tmp).write_text(
            _json_text({"complete": True, "files": files}), encoding="utf-8"))
        return paths


def _sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _json_safe(x):
    """``x`` with every non-finite float replaced by None (JSON has no NaN)."""
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_json_safe(v) for v in x]
    if isinstance(x, float | np.floating) and not math.isfinite(float(x)):
        return None
    if isinstance(x, np.floating):
        return float(x)
    if isinstance(x, np.integer):
        return int(x)
    return x


def _json_text(doc) -> str:
    """Strict JSON (never a bare NaN/Infinity), indented, newline-terminated."""
    return json.dumps(_json_safe(doc), indent=2, allow_nan=False) + "\n"


def read_results(directory: str | os.PathLike) -> tuple[dict, dict]:
    """The ``(data, summary)`` of a folder written by :meth:`SimResult.save`.

    Raises
    ------
    OrigamiError
        No ``manifest.json`` (the run that wrote the folder did not finish), or a file
        missing or different from what the manifest records (a mixed set of two runs).

    Examples
    --------
    >>> import tempfile
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> res = simulate(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
    ...     "joints": [{"vertices": [0, 2], "type": "pinned"}], "sim": {"duration": 0.1}}))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     _ = res.save(tmp)
    ...     data, summary = read_results(tmp)
    >>> summary["steps"], data["positions"].shape[1:]
    (50, (4, 3))
    """
    out = Path(directory)
    man = out / _MANIFEST
    if not man.is_file():
        raise OrigamiError(f"{out}: no {_MANIFEST}: the run that wrote this folder did not "
                           "finish (or it predates manifests); run it again")
    from origami.documents import read_document

    files = read_document(man).get("files", {})
    for name, meta in files.items():
        p = out / name
        if not p.is_file() or p.stat().st_size != meta.get("bytes") or (
                _sha256(p) != meta.get("sha256")):
            raise OrigamiError(f"{p}: missing or not the file {_MANIFEST} records (a mixed "
                               "set of outputs from two runs); run it again")
    with np.load(out / "results.npz") as z:
        data = {k: z[k] for k in z.files}
    return data, read_document(out / "summary.json")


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
    every = max(1, int(round(1.0 / (sc.sim.record_rate * dt))))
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
        x = finite("vertex positions", sim.vertex_positions())
        if "positions" in rec:
            series["positions"].append(x)
        fa = finite("fold angles", sim.fold_angles())
        if "fold_angles" in rec:
            series["fold_angles"].append(fa)
        s = finite("edge strain", sim.edge_strain())
        max_strain = max(max_strain, float(np.abs(s).max(initial=0.0)))
        if "strain" in rec:
            series["strain"].append(s)
        if "flatness" in rec:
            series["flatness"].append(sim.face_flatness())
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
            en = sim.energies()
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
    return SimResult(data=data, summary=summary)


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
