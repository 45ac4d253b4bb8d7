"""The interactive, instability-checked :class:`Simulation` of a scene.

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
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import time as _time
from collections.abc import Callable, Mapping

import mujoco
import numpy as np

from origami.errors import SimulationError
from origami.sim.build import BuiltModel, build_model
from origami.sim.controls import signal_values
from origami.sim.measure import (
    Unwrapper,
    contact_forces,
    edge_strain,
    face_flatness,
    fold_angle_stencil,
    fold_spring_energy,
    sheet_fold_angles,
    stencil_fold_angles,
)
from origami.sim.scene import Scene, load_scene
from origami.sim.solver_choice import auto_solver

__all__ = ["CHECK_WALL_S", "Simulation"]

#: Longest stretch of wall time (s) stepped between two stability checks.
CHECK_WALL_S = 0.2
_MAX_CHUNK = 1 << 20
_CTRL_BLOCK = 4096  # steps whose controls are evaluated at once, at most
_CTRL_MIN_BLOCK = 512  # ... and at least (kept across step calls, see _controls)
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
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
        # fold and panel edges in one precomputed stencil: one evaluation per record
        self._nfold = len(self._fold_e)
        self._stencil = fold_angle_stencil(mesh.triangles,
                                           np.vstack([self._fold_e, self._panel_e]),
                                           np.vstack([self._fold_p, self._panel_p]))
        self._moving = np.flatnonzero(built.vertex_body >= 0)
        self._bodies = built.vertex_body[self._moving]
        self._signals = [a.signal for a in self.scene.actuators]
        self._held: dict[int, float] = {}
        self._ctrl_block: tuple | None = None  # (times, controls, dt): see _controls
        self._ctrl_next = 0
        self._unwrap = Unwrapper()
        scale = max(mesh.pattern.scale, 1e-9)
        g = float(np.linalg.norm(self.scene.gravity))
        self.max_speed = self.scene.sim.max_speed or max(20.0, 5.0 * g * self.scene.sim.duration,
                                                         1000.0 * scale)
        self.max_strain = self.scene.sim.max_strain
        self._chunk = 1
        self._state = np.empty(mujoco.mj_stateSize(self.model, _STATE))
        # sim.solver "auto": CG or Newton chosen before each step (origami.sim.solver_choice)
        self._auto = auto_solver(self.scene, self.model)
        self._mj_step = mujoco.mj_step if self._auto is None else self._auto.step
        self._auto_saved = None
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
        if self._auto is not None:
            self._auto.reset()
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
        self._ctrl_block = None
        self._apply_ctrl()

    def clear_ctrl(self, name: str | None = None) -> None:
        """Return actuator ``name`` (all when None) to its scene signal."""
        if name is None:
            self._held.clear()
        else:
            self._held.pop(self._actuator(name), None)
        self._ctrl_block = None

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
            self._mj_step(m, d, n)
            return
        # the controls of a block of steps are evaluated at once (signal_values), then
        # applied before each step: the same values as calling _apply_ctrl every step
        ctrl = d.ctrl
        while n > 0:
            u = self._controls(n)
            for row in u:
                ctrl[:] = row
                self._mj_step(m, d)
            n -= len(u)

    def _controls(self, n: int) -> np.ndarray:
        """(k, nu) controls of the next k <= n steps, from a block of
        :data:`_CTRL_MIN_BLOCK` to :data:`_CTRL_BLOCK` steps evaluated at once and kept
        across calls (a batch run advances ~20-40 steps between records).  The block is
        used only while the data's time equals its next step time exactly (its times are
        MuJoCo's own sequential sums) and the timestep is the block's, so a reset, a
        restored state or a new timestep starts a new one; so does a changed held value
        (set_ctrl, clear_ctrl)."""
        d = self.data
        dt = float(self.model.opt.timestep)
        block = self._ctrl_block
        if (block is None or self._ctrl_next >= len(block[0]) or block[2] != dt
                or block[0][self._ctrl_next] != d.time):
            size = min(_CTRL_BLOCK, max(int(n), _CTRL_MIN_BLOCK))
            steps = np.full(size, dt)
            steps[0] = d.time
            times = np.cumsum(steps)  # sequential sums: MuJoCo's own time += timestep
            u = np.empty((size, len(self._signals)))
            for i, s in enumerate(self._signals):
                u[:, i] = self._held[i] if i in self._held else signal_values(s, times)
            block = self._ctrl_block = (times, u, dt)
            self._ctrl_next = 0
        j = self._ctrl_next
        k = min(n, len(block[0]) - j)
        self._ctrl_next = j + k
        return block[1][j: j + k]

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
                    self._auto_saved = self._auto and self._auto.snapshot()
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
        if self._auto is not None:
            self._auto.restore(self._auto_saved)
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

    def _sheet_angles(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(raw fold angles (N,), panel-edge dihedrals (P,)) of positions ``x``, rad."""
        if self._stencil is not None:
            a = stencil_fold_angles(x, self._stencil)
            return a[: self._nfold], a[self._nfold:]
        tri = self.built.mesh.triangles
        return (sheet_fold_angles(x, tri, self._fold_e, self._fold_p),
                sheet_fold_angles(x, tri, self._panel_e, self._panel_p))

    def _raw_fold_angles(self) -> np.ndarray:
        return self._sheet_angles(self.vertex_positions())[0]

    def fold_angles(self) -> np.ndarray:
        """(N,) fold angles (rad, valley +) of ``built.fold_edges``, unwrapped through +-pi
        relative to the previous call."""
        return self._unwrap(self._raw_fold_angles())

    def edge_strain(self) -> np.ndarray:
        """(E,) strain of every triangulated edge relative to the start shape."""
        return edge_strain(self.vertex_positions(), self._edges, self.built.rest_lengths)

    def _flatness(self, panel_angles: np.ndarray) -> np.ndarray:
        return face_flatness(panel_angles, self._panel_rest, self._panel_face, self._nfaces)

    def face_flatness(self) -> np.ndarray:
        """(F,) largest change (rad) of a panel-edge dihedral within each face."""
        return self._flatness(self._sheet_angles(self.vertex_positions())[1])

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
        return self._energies(self._raw_fold_angles())

    def _energies(self, raw_fold_angles: np.ndarray) -> dict:
        out = {}
        m, d = self.model, self.data
        if m.opt.enableflags & mujoco.mjtEnableBit.mjENBL_ENERGY:
            out["potential"] = float(d.energy[0])
            out["kinetic"] = float(d.energy[1])
        else:
            v = np.zeros(m.nv)
            mujoco.mj_mulM(m, d, v, d.qvel)
            out["kinetic"] = 0.5 * float(d.qvel @ v)
        out["fold"] = fold_spring_energy(raw_fold_angles, self.built.fold_rest,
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
