"""Interactive MuJoCo simulation for the GUI: step, stream frames, take slider controls.

The model is the package's own (:func:`origami.sim.build.build_model` of the design's scene),
stepped by :class:`origami.sim.run.Simulation` in a thread of its own
(:class:`origami.gui.stepping.Stepper`: paced to real time or a chosen speed factor, lower
OS priority than the server, the cheaper constraint solver), never in the event loop.  At a
fixed rate of about 30 frames a second the newest state (vertex positions, fold angles,
strain and object poses) is encoded by :func:`encode_frame` and pushed to every subscribed
WebSocket, however long a step takes (a frame is sent only when the state changed).

Actuator controls follow their scene signal until the user moves that actuator's slider;
from then on the slider value holds (``set_ctrl``, the actuator is "manual") until the user
returns it to its signal (``follow_signal``).  About 6 times a second a ``{"type": "ctrl"}``
message gives every actuator's control value and mode, so the page shows both.  A run
stops with a clear message when the simulator's checks fail (non-finite state, MuJoCo
warnings, runaway speed, edge strain over ``sim.max_strain``), with its message naming the
step, the time and what to change.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import struct
import threading
import time
from typing import Any

import numpy as np

from origami.errors import OrigamiError, SimulationError

__all__ = ["FRAME_MAGIC", "SimRunner", "decode_frame", "encode_frame"]

#: First four bytes of every binary frame.
FRAME_MAGIC = b"OGF1"
_HEADER = struct.Struct("<4sIIIIff")  # magic, seq, vertices, folds, objects, time, max strain
FRAME_RATE = 30.0


def encode_frame(seq: int, t: float, positions: np.ndarray, fold_angles: np.ndarray,
                 max_strain: float, objects: np.ndarray | None = None) -> bytes:
    """One simulation frame as compact little-endian bytes.

    Layout: ``magic "OGF1"``, ``uint32 seq``, ``uint32 V``, ``uint32 F``, ``uint32 O``,
    ``float32 time``, ``float32 max strain``, then ``float32[3 V]`` vertex positions,
    ``float32[F]`` fold angles in degrees and ``float32[7 O]`` object poses (position and
    quaternion w x y z): 28 + 12 V + 4 F + 28 O bytes.

    Parameters
    ----------
    seq : int
        Frame counter.
    t : float
        Simulated time, s.
    positions : (V, 3) float
    fold_angles : (F,) float
        Degrees, valley +.
    max_strain : float
    objects : (O, 7) float, optional

    Examples
    --------
    >>> b = encode_frame(3, 0.5, np.zeros((2, 3)), np.array([90.0]), 0.01)
    >>> len(b), decode_frame(b)["fold_angles"].tolist()
    (56, [90.0])
    """
    x = np.ascontiguousarray(positions, dtype="<f4").reshape(-1, 3)
    f = np.ascontiguousarray(fold_angles, dtype="<f4").reshape(-1)
    o = np.ascontiguousarray(np.zeros((0, 7)) if objects is None else objects,
                             dtype="<f4").reshape(-1, 7)
    head = _HEADER.pack(FRAME_MAGIC, int(seq) & 0xFFFFFFFF, len(x), len(f), len(o), float(t),
                        float(max_strain))
    return head + x.tobytes() + f.tobytes() + o.tobytes()


def decode_frame(data: bytes) -> dict[str, Any]:
    """Inverse of :func:`encode_frame` (used by tests and scripts).

    Examples
    --------
    >>> d = decode_frame(encode_frame(1, 2.0, np.ones((1, 3)), np.zeros(0), 0.0))
    >>> d["seq"], d["time"], d["positions"].tolist()
    (1, 2.0, [[1.0, 1.0, 1.0]])
    """
    magic, seq, nv, nf, no, t, strain = _HEADER.unpack_from(data, 0)
    if magic != FRAME_MAGIC:
        raise ValueError(f"not an origami frame (magic {magic!r})")
    if len(data) != _HEADER.size + 12 * nv + 4 * nf + 28 * no:
        raise ValueError(f"frame of {len(data)} bytes does not hold {nv} vertices, {nf} folds "
                         f"and {no} objects")
    off = _HEADER.size
    x = np.frombuffer(data, "<f4", 3 * nv, off).reshape(nv, 3).astype(float)
    f = np.frombuffer(data, "<f4", nf, off + 12 * nv).astype(float)
    o = np.frombuffer(data, "<f4", 7 * no, off + 12 * nv + 4 * nf).reshape(no, 7).astype(float)
    return {"seq": seq, "time": t, "max_strain": strain, "positions": x, "fold_angles": f,
            "objects": o}


class SimRunner:
    """The simulation of one GUI session, around :class:`origami.sim.run.Simulation`.

    Parameters
    ----------
    session : origami.gui.server.GuiSession
        Provides the scene (``session.scene()``) and the design (for id maps).
    """

    def __init__(self, session: Any):
        self.session = session
        self.sim = None
        self.state = "idle"
        self.error: str | None = None
        self.seq = 0
        self.speed = 1.0
        self.rtf = 0.0
        self.revision: int | None = None
        #: Simulated time at which the run pauses (the scene's ``sim.duration`` when the
        #: design sets it; None: runs until stopped).
        self.duration: float | None = None
        self._lock = threading.Lock()
        self._task: asyncio.Task | None = None
        self._subscribers: set[asyncio.Queue] = set()
        self._manual: set[str] = set()
        self._versions: dict[str, int] = {}  # per actuator: how many times the user set it
        self._hello: dict | None = None
        self._last_frame: bytes | None = None
        self._objects: list[str] = []
        self._event_loop: asyncio.AbstractEventLoop | None = None
        self._snapshot = None  # (time, positions, fold angles, max strain, object poses)
        self._snap_id = 0
        self._sent_snap = 0
        self._stepper = None
        #: Seconds a run goes on without any page watching it (a reload reconnects sooner).
        self.orphan_grace = 3.0

    # ---------------------------------------------------------------- subscribers
    def subscribe(self) -> asyncio.Queue:
        """A queue receiving frames (bytes) and messages (dicts); latest frames win."""
        q: asyncio.Queue = asyncio.Queue(maxsize=4)
        self._event_loop = asyncio.get_running_loop()
        self._subscribers.add(q)
        if self._hello is not None:
            q.put_nowait(self.describe())
        if self._last_frame is not None:
            q.put_nowait(self._last_frame)
        return q

    def unsubscribe(self, q: asyncio.Queue) -> None:
        """Stop sending to ``q``."""
        self._subscribers.discard(q)

    def _publish(self, item: bytes | dict) -> None:
        loop = self._event_loop
        if loop is not None and loop.is_running():
            try:
                on_loop = asyncio.get_running_loop() is loop
            except RuntimeError:
                on_loop = False
            if not on_loop:  # from a worker thread (an open or New): hand it to the loop
                loop.call_soon_threadsafe(self._publish_now, item)
                return
        self._publish_now(item)

    def _publish_now(self, item: bytes | dict) -> None:
        for q in list(self._subscribers):
            if q.full():
                with contextlib.suppress(asyncio.QueueEmpty):
                    q.get_nowait()
            q.put_nowait(item)

    def describe(self) -> dict | None:
        """The ``{"type": "sim", ...}`` message describing the running model (or None).

        Each actuator's ``value`` is its control now (not at t = 0), so that a page that
        connects during a run (a reload) shows the real slider positions.
        """
        hello, sim = self._hello, self.sim
        if hello is None or sim is None:
            return hello
        ctrl = [float(c) for c in np.array(sim.data.ctrl)]  # no lock: a step may be running
        acts = [{**a, "value": ctrl[i]} if i < len(ctrl) else a
                for i, a in enumerate(hello["actuators"])]
        return {**hello, "actuators": acts, "state": self.state}

    def status(self) -> dict[str, Any]:
        """State, time, steps, speed, controls and the last error."""
        sim = self.sim
        out = {"state": self.state, "error": self.error,
               "steps": sim.steps if sim is not None else 0,
               "time": sim.time if sim is not None else 0.0, "rtf": round(self.rtf, 3),
               "speed": self.speed, "frames": self.seq, "revision": self.revision,
               "duration": self.duration, "solver": self.solver_status()}
        if sim is not None:
            out["ctrl"] = {n: float(sim.data.ctrl[i])
                           for i, n in enumerate(sim.built.actuator_names)}
            out["manual"] = sorted(self._manual)
            out["modes"] = {n: ("manual" if n in self._manual else "signal")
                            for n in sim.built.actuator_names}
        return out

    # ---------------------------------------------------------------- control
    async def start(self, options: dict | None = None) -> None:
        """Build the design's model and start stepping it (a running one is replaced)."""
        options = options or {}
        speed = options.get("speed", 1.0)
        if isinstance(speed, bool) or not isinstance(speed, int | float) or not (
                0.01 <= speed <= 100):
            raise SimulationError(f"'speed' must be a real-time factor in [0.01, 100], got "
                                  f"{speed!r}")
        self.stop()
        self.error = None
        self._event_loop = asyncio.get_running_loop()  # the stepping thread publishes here
        try:
            await asyncio.to_thread(self._build)
        except OrigamiError as exc:
            self.state = "error"
            self.error = str(exc)
            raise
        self.speed = float(speed)
        self.state = "running"
        self._publish(self._hello)
        self._publish(self._frame())
        self._task = asyncio.get_running_loop().create_task(self._loop())

    def _build(self) -> None:
        from origami.sim.build import build_model
        from origami.sim.run import Simulation

        with self.session.lock:
            scene = self.session.scene()
            revision = self.session.design.revision
            _, vids, eids = self.session.design.sheet()
            own_sim = self.session.design.doc["scene"].get("sim") or {}
        duration = scene.sim.duration if "duration" in own_sim else None
        built = build_model(scene)
        sim = Simulation(built)
        mesh = built.mesh
        fold = np.asarray(built.fold_edges, dtype=np.int64)
        src = np.asarray(mesh.source_edge, dtype=np.int64)
        scale = max(float(mesh.pattern.scale), 1e-9)
        acts = []
        for i, name in enumerate(built.actuator_names):
            spec = scene.actuators[i]
            lo, hi = _slider_range(spec, scale, built)
            acts.append({"name": name, "type": spec.kind, "joint": spec.joint,
                         "range": [lo, hi], "value": float(spec.signal(0.0)),
                         "signal": spec.signal.kind})
        hello = {
            "type": "sim",
            "revision": revision,
            "vertex_ids": vids + [-1] * (mesh.pattern.num_vertices - len(vids)),
            "triangles": np.asarray(mesh.triangles).tolist(),
            "edges": mesh.pattern.edges_vertices.tolist(),
            "kinds": mesh.pattern.edges_assignment.tolist(),
            "fold_edges": [int(eids[k]) if k >= 0 else -1 for k in src[fold].tolist()],
            "actuators": acts,
            "objects": [_object_hello(o) for o in scene.objects],
            "timestep": sim.timestep,
            "duration": duration,
            "layout": built.layout,
            "ground": None if scene.ground is None else scene.ground.height,
            "rest_angles": np.degrees(np.asarray(built.fold_rest, dtype=float)).round(6).tolist(),
        }
        with self._lock:
            self.sim = sim
            self.revision = revision
            self.duration = duration
            self.seq = 0
            self._manual = set()
            self._versions = {}
            self._objects = [o.name for o in scene.objects]
            self._hello = hello

    def _actuator_names(self, name: str) -> list:
        """The running model's actuator names, refusing a missing run or ``name``."""
        if self.sim is None:
            raise SimulationError("no simulation is running; press Run first")
        names = self.sim.built.actuator_names
        if name not in names:
            raise SimulationError(f"no actuator named {name!r}; actuators: "
                                  f"{', '.join(names) or 'none'}")
        return names

    def set_ctrl(self, name: str, value: float) -> float:
        """Hold actuator ``name`` at ``value`` (clamped to its range); return the value set."""
        names = self._actuator_names(name)
        lo, hi = self._hello["actuators"][names.index(name)]["range"]
        v = min(max(float(value), lo), hi)
        with self._lock:
            self.sim.set_ctrl(name, v)
            self._manual.add(name)
            self._versions[name] = self._versions.get(name, 0) + 1
        self._publish(self.ctrl_message())
        return v

    def follow_signal(self, name: str) -> float:
        """Return actuator ``name`` to its scene signal; return its control value now."""
        names = self._actuator_names(name)
        with self._lock:
            self.sim.clear_ctrl(name)
            self._manual.discard(name)
            self._versions[name] = self._versions.get(name, 0) + 1
            i = names.index(name)
            value = float(self.sim.scene.actuators[i].signal(self.sim.time))
            self.sim.data.ctrl[i] = value
        self._publish(self.ctrl_message())
        return value

    def ctrl_version(self, name: str) -> int:
        """How many times the user has set actuator ``name`` (slider or follow signal)."""
        return self._versions.get(name, 0)

    def ctrl_message(self) -> dict[str, Any]:
        """``{"type": "ctrl", "values", "modes", "versions"}`` keyed by actuator name.

        ``modes`` are ``"signal"`` or ``"manual"``; ``versions`` count the user's settings of
        each actuator (``set_ctrl`` and ``follow_signal`` return the new count), so that a
        page can tell a message older than its own last setting.
        """
        sim = self.sim
        if sim is None:
            return {"type": "ctrl", "values": {}, "modes": {}, "versions": {}}
        names = sim.built.actuator_names
        # read without the lock (the stepping thread holds it for a chunk of steps; the
        # event loop must not wait for that): the values of the last finished step or so
        ctrl = np.array(sim.data.ctrl)
        return {"type": "ctrl", "time": sim.time, "rtf": round(self.rtf, 4),
                "duration": self.duration,
                "values": {n: float(ctrl[i]) for i, n in enumerate(names)},
                "modes": {n: ("manual" if n in self._manual else "signal") for n in names},
                "versions": {n: self._versions.get(n, 0) for n in names}}

    def pause(self) -> None:
        """Stop stepping (the state is kept); no step happens after this returns."""
        if self.state == "running":
            self.state = "paused"
            with self._lock:  # wait for a chunk of steps in progress to finish
                pass

    def resume(self) -> None:
        """Continue a paused run."""
        if self.state == "paused":
            self.state = "running"

    def reset(self) -> None:
        """Back to the start shape at t = 0 with the scene's controls."""
        if self.sim is None:
            raise SimulationError("no simulation to reset; press Run first")
        with self._lock:
            self.sim.clear_ctrl()
            self._manual = set()
            self._versions = {n: k + 1 for n, k in self._versions.items()}
            self.sim.reset()
        self._publish(self.ctrl_message())
        with self._lock:
            if self.state == "error":
                self.state = "paused"
                self.error = None
        self._publish(self._frame())

    def stop(self, *, forget: bool = False) -> None:
        """Stop stepping; the last model stays for inspection until the next start.

        With ``forget`` (a new design was opened or started) the model is dropped too and
        every page is told (``{"type": "reset"}``) to draw the design instead of the old run.
        """
        if self.state in ("running", "paused"):
            self.state = "idle"
        if self._task is not None:
            self._task.cancel()
            self._task = None
        if self._stepper is not None:
            self._stepper.stop()
        with self._lock:
            if forget:
                self.sim = None
                self._hello = None
                self._last_frame = None
                self.revision = None
                self.error = None
                self.state = "idle"
        if forget:
            self._publish({"type": "reset"})

    def orphaned(self) -> None:
        """A page went away: stop the run if no page is watching after :attr:`orphan_grace` s.

        A reload reconnects well within the grace time and keeps the run going; a closed tab
        stops it.  Call from the event loop.
        """
        if self._subscribers or self.state != "running":
            return
        loop = asyncio.get_running_loop()

        def check() -> None:
            if not self._subscribers and self.state == "running":
                self.stop()

        loop.call_later(self.orphan_grace, check)

    # ---------------------------------------------------------------- stepping
    def _take_snapshot(self) -> None:
        """Copy what a frame shows (under :attr:`_lock`, called by the stepping thread)."""
        sim = self.sim
        poses = sim.object_poses()
        self._snapshot = (sim.time, sim.vertex_positions().copy(),
                          np.degrees(sim.fold_angles()),
                          float(np.max(np.abs(sim.edge_strain()), initial=0.0)),
                          np.array([np.concatenate(poses[n]) for n in self._objects]
                                   ).reshape(-1, 7))
        self._snap_id += 1

    def _step_failed(self, exc: Exception) -> None:
        """The stepping thread's step raised (under :attr:`_lock`): report it."""
        self.state = "error"
        self.error = str(exc)
        self._take_snapshot()
        self._publish({"type": "error", "message": self.error})

    def _duration_reached(self) -> None:
        """The run reached the scene's duration: pause there (stepping thread)."""
        if self.state == "running":
            self.state = "paused"
            self._publish(self.ctrl_message())

    def _frame(self) -> bytes:
        with self._lock:
            self._take_snapshot()
            return self._encode_snapshot()

    def _encode_snapshot(self) -> bytes:
        t, x, ang, strain, objs = self._snapshot
        self.seq += 1
        frame = encode_frame(self.seq, t, x, np.nan_to_num(ang), strain, objs)
        self._last_frame = frame
        self._sent_snap = self._snap_id
        return frame

    async def _loop(self) -> None:
        """Send the newest state at :data:`FRAME_RATE` (only when it changed), whatever a
        step costs; the stepping thread (:class:`origami.gui.stepping.Stepper`) steps."""
        from origami.gui.stepping import Stepper

        stepper = self._stepper = Stepper(self)
        stepper.start()
        period = 1.0 / FRAME_RATE
        last_ctrl = 0.0
        rtf_t, rtf_sim = time.perf_counter(), self.sim.time
        try:
            next_t = time.perf_counter()
            while True:
                next_t += period
                now = time.perf_counter()
                if next_t < now:  # fell behind (a busy machine): no burst of frames
                    next_t = now + period
                await asyncio.sleep(next_t - now)
                if self._snap_id != self._sent_snap:
                    self._publish(self._encode_snapshot())
                    if self.state == "error":
                        return
                now = time.perf_counter()
                t_sim = self._snapshot[0]
                if self.state == "running" or t_sim != rtf_sim:  # a pause keeps the last
                    rate = max(t_sim - rtf_sim, 0.0) / max(now - rtf_t, 1e-9)
                    self.rtf = 0.8 * self.rtf + 0.2 * rate
                rtf_t, rtf_sim = now, t_sim
                if now - last_ctrl >= 1.0 / 6.0 and self.state == "running":
                    last_ctrl = now
                    self._publish(self.ctrl_message())
        except asyncio.CancelledError:
            pass
        finally:
            stepper.stop()

    def solver_status(self) -> dict[str, Any] | None:
        """The stepping thread's solver choice and speed (None without a run)."""
        st = getattr(self, "_stepper", None)
        if st is None:
            return None
        return {"solver": st.choice.current, "switches": st.choice.switches,
                "steps_per_s": round(st.steps_per_s, 1),
                "cost_ms": {k: None if v is None else round(1e3 * v, 3)
                            for k, v in st.choice.cost.items()}}


def _object_hello(o: Any) -> dict[str, Any]:
    """What the page needs to draw a rigid object (a mesh object sends its triangles)."""
    out = {"name": o.name, "shape": o.shape, "size": list(o.size)}
    if o.shape == "mesh":
        out["mesh"] = {"vertices": [list(p) for p in o.mesh_vertices],
                       "faces": [list(f) for f in o.mesh_faces]}
    return out


def _slider_range(spec: Any, scale: float, built: Any) -> tuple[float, float]:
    """Slider range of an actuator: its ctrlrange, or a range fitting the sheet size."""
    if spec.ctrlrange is not None:
        return float(spec.ctrlrange[0]), float(spec.ctrlrange[1])
    if spec.kind == "position":
        return -0.5 * scale, 0.5 * scale
    if spec.kind == "velocity":
        return -scale, scale
    weight = float(np.sum(built.masses)) * 9.81
    f = 10.0 ** math.ceil(math.log10(max(weight * 5.0, 1e-12)))
    return -f, f
