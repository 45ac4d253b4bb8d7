"""Offscreen rendering of simulations to PNG images and GIF animations (optional extra).

Rendering uses :class:`mujoco.Renderer` with an OpenGL context that needs no display:
``MUJOCO_GL=egl`` (Mesa's llvmpipe on machines without a GPU) or ``MUJOCO_GL=osmesa``.
The variable must be set before :mod:`mujoco` is first imported; ``origami simulate`` sets
``MUJOCO_GL=egl`` when it is unset.  On Debian/Ubuntu the system packages are::

    apt-get install libosmesa6 libegl1 libegl-mesa0 libgl1-mesa-dri

PNG files are written with :mod:`zlib` (no dependency); GIF animations need Pillow
(``pip install pillow``), else :func:`render_animation` writes numbered PNG frames into a
directory.  When no OpenGL context can be created, :func:`rendering_available` says why and
the CLI skips images with that message.

Cost (Mesa llvmpipe, 2 cores): creating a :class:`mujoco.Renderer` allocates the model's
shadow map (``visual.quality.shadowsize``, 4096^2 by default) even when no light casts a
shadow; the package's models have only the headlight, which casts none, so the renderers here
use a zero-size shadow map for them (the same pixels, a test compares them; about 0.25 s less
per renderer).  One renderer is made per image or animation: the first one made also answers
:func:`rendering_available`, so ``origami simulate`` never makes a probe context.
"""

from __future__ import annotations

import os
import struct
import threading
import zlib
from pathlib import Path

import mujoco
import numpy as np

from origami.atomic import atomic_output, atomic_write_bytes
from origami.errors import SimulationError

__all__ = [
    "ImageWorker",
    "open_renderer",
    "render_animation",
    "render_image",
    "rendering_available",
    "scene_capacity",
    "set_sample_state",
    "spare_core",
    "write_png",
]

_STATUS: tuple[bool, str] | None = None


def _unavailable(exc: Exception) -> tuple[bool, str]:
    backend = os.environ.get("MUJOCO_GL", "")
    return (False, f"offscreen rendering unavailable (MUJOCO_GL={backend or 'unset'}): {exc}. "
            "Install libosmesa6 libegl1 libegl-mesa0 libgl1-mesa-dri and set MUJOCO_GL=egl "
            "or osmesa before mujoco is first imported (importing origami.sim before mujoco "
            "does that automatically)")


def rendering_available() -> tuple[bool, str]:
    """(True, backend) if an offscreen OpenGL context works, else (False, reason).

    Answered once per process: by a 16x16 probe context, or by the first renderer this
    module made (:func:`open_renderer`).
    """
    global _STATUS
    if _STATUS is None:
        try:
            m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/>"
                                               "</worldbody></mujoco>")
            open_renderer(m, 16, 16).close()
        except SimulationError:
            pass  # open_renderer recorded why
    return _STATUS


def _casts_shadows(m: mujoco.MjModel) -> bool:
    """Whether any light of ``m`` casts a shadow (the headlight never does)."""
    return bool(m.nlight and np.any(m.light_castshadow))


def open_renderer(m: mujoco.MjModel, height: int, width: int, *,
                  max_geom: int = 10000) -> mujoco.Renderer:
    """A :class:`mujoco.Renderer` for ``m`` (close it, or use it in a ``with`` block).

    Without shadow-casting lights the shadow map is not allocated (``shadowsize`` 0 while
    the context is made; ``m`` is left as it was).  ``max_geom`` is the visual scene's
    geom capacity (:func:`scene_capacity` gives what a state needs).  Records the answer
    of :func:`rendering_available`.

    Raises
    ------
    SimulationError
        When no offscreen OpenGL context can be created (the message says what to install).
    """
    global _STATUS
    if _STATUS is not None and not _STATUS[0]:
        raise SimulationError(_STATUS[1])
    q = m.vis.quality
    shadow = int(q.shadowsize)
    if not _casts_shadows(m):
        q.shadowsize = 0
    try:
        r = mujoco.Renderer(m, height, width, max_geom=max_geom)
    except Exception as exc:  # any GL failure means: no rendering here
        _STATUS = _unavailable(exc)
        raise SimulationError(_STATUS[1]) from None
    finally:
        q.shadowsize = shadow
    _STATUS = (True, os.environ.get("MUJOCO_GL", "") or "default")
    return r


def scene_capacity(m: mujoco.MjModel, d: mujoco.MjData, camera: mujoco.MjvCamera, *,
                   start: int | None = None) -> int:
    """A visual-scene geom capacity that holds state ``d`` seen from ``camera``.

    :class:`mujoco.Renderer` allocates 10,000 geoms by default, which takes ~0.1 s here; the
    Fig. 1 scene draws 3.  A dry :func:`mujoco.mjv_updateScene` (no OpenGL) with the
    renderer's default options counts them; the capacity is grown until the scene is not
    full, so every geom is drawn as with the default (the same pixels; a test compares
    them).  ``start`` is the first capacity tried (default ``2 (ngeom + nsite) + 64``).
    """
    cap = max(1, int(start)) if start is not None else 2 * (int(m.ngeom) + int(m.nsite)) + 64
    said: list[str] = []  # a full scene makes MuJoCo warn ("... buffer is full"): hold it
    prev = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(said.append)
    try:
        while True:
            scn = mujoco.MjvScene(m, maxgeom=cap)
            mujoco.mjv_updateScene(m, d, mujoco.MjvOption(), None, camera,
                                   mujoco.mjtCatBit.mjCAT_ALL, scn)
            if scn.ngeom < cap:
                return cap
            cap *= 4
    finally:
        mujoco.set_mju_user_warning(prev)


def write_png(path: str | os.PathLike, rgb: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 image as PNG (atomically, no dependency).

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.png"
    >>> write_png(p, np.zeros((2, 3, 3), np.uint8)); p.read_bytes()[:4]
    b'\\x89PNG'
    """
    img = np.ascontiguousarray(np.asarray(rgb, dtype=np.uint8))
    h, w = img.shape[:2]
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + tag + data
                + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    atomic_write_bytes(path, png)


def _sim_camera(sim) -> mujoco.MjvCamera:
    """:func:`_camera` framing ``sim``'s current sheet and rigid objects."""
    objs = (np.array([p for p, _ in sim.object_poses().values()])
            if sim.built.object_body else None)
    return _camera(sim.vertex_positions(), objs)


def _camera(positions: np.ndarray, objects: np.ndarray | None) -> mujoco.MjvCamera:
    pts = positions if objects is None or not len(objects) else np.vstack([positions, objects])
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    cam.lookat[:] = (lo + hi) / 2
    cam.distance = 2.2 * max(float(np.linalg.norm(hi - lo)), 1e-3)
    cam.azimuth = 120.0
    cam.elevation = -25.0
    return cam


def set_sample_state(sim, positions: np.ndarray, object_pos=None, object_quat=None) -> None:
    """Put a :class:`~origami.sim.run.Simulation` into a recorded state (for replay).

    Slide-joint coordinates are the displacements of the recorded vertex positions from the
    start shape along each joint axis; free objects get their recorded pose.
    """
    b, m, d = sim.built, sim.model, sim.data
    x = np.asarray(positions, dtype=float)
    for v, dofs in enumerate(b.vertex_qpos):
        for adr, ax in dofs:
            d.qpos[adr] = float((x[v] - b.start[v]) @ ax)
    if object_pos is not None:
        for i, (name, body) in enumerate(b.object_body.items()):
            jid = m.body_jntadr[body]
            if jid >= 0 and m.jnt_type[jid] == mujoco.mjtJoint.mjJNT_FREE:
                adr = m.jnt_qposadr[jid]
                d.qpos[adr: adr + 3] = object_pos[i]
                d.qpos[adr + 3: adr + 7] = object_quat[i]
            del name
    mujoco.mj_forward(m, d)


def render_image(sim, path: str | os.PathLike | None = None, *, width: int = 640,
                 height: int = 480) -> np.ndarray:
    """Render the current state of a Simulation; write a PNG when ``path`` is given.

    Raises
    ------
    SimulationError
        When offscreen rendering is unavailable (the message says what to install).
    """
    m = sim.model
    w = min(width, int(m.vis.global_.offwidth))
    h = min(height, int(m.vis.global_.offheight))
    cam = _sim_camera(sim)
    with open_renderer(m, h, w, max_geom=scene_capacity(m, sim.data, cam)) as r:
        r.update_scene(sim.data, camera=cam)
        img = r.render().copy()
    if path is not None:
        write_png(path, img)
    return img


class ImageWorker:
    """One image of a simulation rendered in a worker thread, its OpenGL context and first
    frame made while the caller simulates (``origami simulate``).

    On Mesa's llvmpipe the context, MuJoCo's render context and the first frame (shader
    compilation) cost ~0.3 s; the worker makes them from the model's start state (a private
    :class:`mujoco.MjData`) as soon as it is created, while ``mj_step`` (which releases the
    GIL) runs in the caller's thread.  Every OpenGL call happens in the worker's own thread.
    :meth:`start` hands it the final state; :meth:`result` waits for the image, written to
    ``path``, with the pixels :func:`render_image` gives for that state (a test compares
    them).  Always end with :meth:`result` or :meth:`cancel`.

    Parameters
    ----------
    model : mujoco.MjModel
    start_positions : (V, 3) float
        The sheet's start shape (frames the warm-up picture, like :func:`render_image`).
    width, height : int
        Clipped to the model's offscreen buffer.
    threaded : bool or None
        Work in a thread (True), or render in :meth:`result` in the caller's thread with
        no warm-up frame (False).  None (default): a thread when a CPU core is idle by the
        one-minute load average (:func:`spare_core`); on a busy machine the thread only
        competes with the stepping (and ``MjrContext`` creation holds the GIL).
    """

    def __init__(self, model: mujoco.MjModel, start_positions: np.ndarray, *,
                 width: int = 640, height: int = 480, threaded: bool | None = None):
        self._m = model
        self._w = min(width, int(model.vis.global_.offwidth))
        self._h = min(height, int(model.vis.global_.offheight))
        d0 = mujoco.MjData(model)
        mujoco.mj_forward(model, d0)
        cam0 = _camera(np.asarray(start_positions, dtype=float), None)
        # sized here, in the caller's thread: the dry run swaps MuJoCo's warning callback,
        # which the caller's stepping uses
        self._cap = scene_capacity(model, d0, cam0)
        self._warm = (d0, cam0)
        self._go = threading.Event()
        self._job: tuple | None = None
        self._image: np.ndarray | None = None
        self._error: BaseException | None = None
        self.threaded = spare_core() if threaded is None else bool(threaded)
        self._thread = None
        if self.threaded:
            self._thread = threading.Thread(target=self._work, name="origami-image",
                                            daemon=True)
            self._thread.start()

    def _work(self) -> None:
        r = None
        try:
            r = open_renderer(self._m, self._h, self._w, max_geom=self._cap)
            if self.threaded:
                d0, cam0 = self._warm
                r.update_scene(d0, camera=cam0)
                r.render()  # the first frame compiles the shaders; its pixels are not used
            self._go.wait()
            if self._job is None:
                return
            d, cam, path, cap = self._job
            if cap > self._cap:  # (the final state draws more geoms than the start)
                r.close()
                r = open_renderer(self._m, self._h, self._w, max_geom=cap)
            r.update_scene(d, camera=cam)
            self._image = r.render().copy()
            write_png(path, self._image)
        except BaseException as exc:  # handed to the caller by result()
            self._error = exc
        finally:
            if r is not None:
                r.close()

    def start(self, sim, path: str | os.PathLike) -> None:
        """Render ``sim``'s current state (as :func:`render_image` frames it) into ``path``;
        ``sim.data`` must not change until :meth:`result` returns."""
        cam = _sim_camera(sim)
        self._job = (sim.data, cam, path, scene_capacity(self._m, sim.data, cam))
        self._go.set()

    def result(self) -> np.ndarray:
        """The image (H, W, 3) uint8, once written.

        Raises
        ------
        SimulationError
            When offscreen rendering is unavailable (the message says what to install).
        """
        if self._thread is None:
            if self._job is not None and self._image is None and self._error is None:
                self._work()
        else:
            self._thread.join()
        if self._error is not None:
            raise self._error
        return self._image

    def cancel(self) -> None:
        """Stop the worker without rendering (its context is freed in its thread)."""
        self._job = None
        self._go.set()
        if self._thread is not None:
            self._thread.join()


def spare_core() -> bool:
    """Whether a CPU core is idle: the one-minute load average is at most the cores - 1.

    >>> isinstance(spare_core(), bool)
    True
    """
    try:
        load = os.getloadavg()[0]
    except OSError:  # (no load average on this platform)
        return False
    return load <= (os.cpu_count() or 1) - 1


def render_animation(sim, result, path: str | os.PathLike, *, max_frames: int = 60,
                     width: int = 480, height: int = 360, fps: float | None = None) -> str:
    """Replay a :class:`~origami.sim.run.SimResult` into a GIF (Pillow) or PNG frames.

    Returns the path written: ``path`` (a ``.gif``) or, without Pillow, a directory
    ``<path stem>_frames`` of numbered PNGs.
    """
    data = result.data
    n = len(data["time"])
    idx = np.unique(np.linspace(0, n - 1, min(max_frames, n)).round().astype(int))
    frames = []
    m = sim.model
    w = min(width, int(m.vis.global_.offwidth))
    h = min(height, int(m.vis.global_.offheight))
    cam = _camera(data["positions"].reshape(-1, 3),
                  data["object_pos"].reshape(-1, 3) if "object_pos" in data else None)
    with open_renderer(m, h, w) as r:
        for i in idx:
            set_sample_state(sim, data["positions"][i],
                             data["object_pos"][i] if "object_pos" in data else None,
                             data["object_quat"][i] if "object_quat" in data else None)
            r.update_scene(sim.data, camera=cam)
            frames.append(r.render().copy())
    path = Path(path)
    duration = float(data["time"][-1] - data["time"][0]) or 1.0
    fps = fps or max(1.0, len(idx) / duration)
    try:
        from PIL import Image
    except ImportError:
        out = path.with_name(path.stem + "_frames")
        out.mkdir(parents=True, exist_ok=True)
        for k, f in enumerate(frames):
            write_png(out / f"frame{k:04d}.png", f)
        return str(out)
    imgs = [Image.fromarray(f) for f in frames]
    with atomic_output(path) as tmp:
        imgs[0].save(tmp, format="GIF", save_all=True, append_images=imgs[1:],
                     duration=int(1000 / fps), loop=0)
    return str(path)
