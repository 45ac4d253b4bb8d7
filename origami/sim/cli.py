"""``origami simulate`` and ``origami mjcf``.

``origami simulate [SCENE] [-o DIR] [--duration T] [--layout L] [--json] [--no-render]
[--animate [--fps F] [--frames N] [--size WxH]] [--fields]``
runs a scene (default: the built-in seed-paper scene ``main_scene``), prints a summary (fold
angles, object positions, strain, run time), writes ``results.npz``, ``summary.json``,
``fold_angles.csv`` and, when offscreen rendering works, ``final.png`` (and with
``--animate`` ``animation.gif``: ``--frames`` samples of the run, at ``--fps`` frames per
second (default: the run's own pace), ``--size`` pixels up to the offscreen buffer's
640x480) into ``DIR`` (default ``./out``).  ``SCENE`` is a
JSON/TOML file or a built-in scene name.  A scene with a ``loading`` section runs that
quasi-static loading instead (:func:`origami.sim.loading.run_scene_loading`) and writes its
force-displacement curve, ``force_displacement.csv`` and ``.json`` (units in the column
names and the JSON).  ``--fields`` also writes the fields on the sheet of every recorded
sample (per-triangle membrane strain and bending, per-crease fold angle and moment:
``fields.xdmf``, ``fields_creases.xdmf``, ``fields_final.vtu``, for ParaView;
:func:`origami.sim.fields.write_run_fields`).

``origami mjcf [SCENE] -o model.xml [--layout L]`` exports the scene's MuJoCo model as MJCF
(``MjSpec.to_xml``) and, beside it, the exact compiled model ``model.mjb``
(``mujoco.mj_saveModel``: it keeps the bending coefficients written after compiling, which
MJCF cannot hold).  The output says which file is exact.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

# importing origami.sim (this package) chose the offscreen GL backend before mujoco
from origami.atomic import atomic_write_text

__all__ = ["OFFSCREEN_MAX", "animation_options", "exact_model_path", "register", "resolve_scene"]


def resolve_scene(arg: str | None):
    """Load ``arg`` as a scene file or built-in scene name (None: the main scene)."""
    from origami.sim.scene import builtin_scene_path, load_scene

    if arg is None:
        return load_scene(builtin_scene_path("main_scene"))
    p = Path(arg)
    if p.is_file():
        return load_scene(p)
    if p.suffix == "" and not p.exists():
        return load_scene(builtin_scene_path(arg))
    return load_scene(p)  # reports the missing file


#: MuJoCo's default offscreen buffer (``visual.global.offwidth`` x ``offheight``), pixels.
OFFSCREEN_MAX = (640, 480)


def animation_options(args: argparse.Namespace) -> dict:
    """``--fps``, ``--frames`` and ``--size`` checked: keyword arguments of
    :func:`origami.sim.render.render_animation`.

    >>> ns = argparse.Namespace(fps=12.0, frames=30, size="320x240")
    >>> animation_options(ns)
    {'fps': 12.0, 'max_frames': 30, 'width': 320, 'height': 240}
    >>> try:
    ...     animation_options(argparse.Namespace(fps=None, frames=60, size="1920x1080"))
    ... except Exception as exc:
    ...     print(exc)
    --size: must be WxH pixels within the offscreen buffer's 640x480, got '1920x1080'
    """
    from origami.errors import SceneError

    if args.fps is not None and not (math.isfinite(args.fps) and 0 < args.fps <= 100):
        raise SceneError(f"must be a frame rate in (0, 100] frames/s, got {args.fps}",
                         key="--fps")
    if not 2 <= args.frames <= 10_000:
        raise SceneError(f"must be a number of frames in [2, 10000], got {args.frames}",
                         key="--frames")
    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        w = h = -1
    if not (16 <= w <= OFFSCREEN_MAX[0] and 16 <= h <= OFFSCREEN_MAX[1]):
        raise SceneError("must be WxH pixels within the offscreen buffer's "
                         f"{OFFSCREEN_MAX[0]}x{OFFSCREEN_MAX[1]}, got {args.size!r}",
                         key="--size")
    return {"fps": args.fps, "max_frames": args.frames, "width": w, "height": h}


def _cmd_simulate(args: argparse.Namespace) -> int:
    from origami.sim.run import simulate

    anim = animation_options(args) if args.animate else None
    scene = resolve_scene(args.scene)
    changes = {}
    if args.duration is not None:
        if not args.duration > 0:
            from origami.errors import SceneError

            raise SceneError(f"must be > 0, got {args.duration}", key="--duration")
        changes["duration"] = args.duration
    if args.layout:
        changes["layout"] = args.layout
    if changes:
        scene = scene.replace(sim=changes)
    if scene.loading is not None:
        return _simulate_loading(scene, args)
    if args.fields and "positions" not in scene.sim.record:
        from origami.errors import SceneError

        raise SceneError("--fields needs the recorded positions; add \"positions\" to "
                         "sim.record", key="sim.record")
    worker = built = None
    if not args.no_render:
        from origami.sim.build import build_model
        from origami.sim.render import ImageWorker

        # the final image's OpenGL context and first frame are made in a worker thread
        # while the scene runs (on the run's own model: no second build)
        built = build_model(scene)
        worker = ImageWorker(built.model, built.start)
    try:
        res = simulate(built or scene, progress=not args.json and sys.stderr.isatty())
    except BaseException:
        if worker is not None:
            worker.cancel()
        raise
    out = Path(args.output)
    image = str(out / "final.png")
    if worker is not None:
        from origami.sim.render import set_sample_state

        # the run's own simulation, back at the start and then put into the last sample:
        # the same state as a freshly built Simulation(scene), without building it again
        sim = res.simulation
        sim.reset()
        d = res.data
        set_sample_state(sim, d["positions"][-1], d["object_pos"][-1] if "object_pos" in d
                         else None, d["object_quat"][-1] if "object_quat" in d else None)
        out.mkdir(parents=True, exist_ok=True)
        worker.start(sim, image)  # rendered while the results are written
    no_image = None
    try:
        paths = res.save(out)
    finally:
        if worker is not None:
            from origami.errors import SimulationError

            try:
                worker.result()
            except SimulationError as exc:  # no offscreen OpenGL here: say why, skip images
                no_image = exc
    if worker is not None and no_image is None:
        paths["final.png"] = image
        if args.animate:
            from origami.sim.render import render_animation

            try:
                paths["animation"] = render_animation(res.simulation, res,
                                                      out / "animation.gif", **anim)
            except SimulationError as exc:
                no_image = exc
    if no_image is not None:
        print(f"origami simulate: no image: {no_image}", file=sys.stderr)
    if args.fields:
        paths.update(_write_fields(out, res["positions"], res["time"], scene, built))
    s = res.summary
    if args.json:
        print(json.dumps({**s, "files": paths}, indent=2))
        return 0
    print(f"scene {s['scene']}: {s['vertices']} vertices, {s['triangles']} triangles, "
          f"{s['folds']} folds, {s['dof']} dof, {s['actuators']} actuators, layout {s['layout']}")
    print(f"simulated {s['duration']:g} s in {s['steps']} steps of {s['timestep']:g} s "
          f"({s['timestep_reason']}): {s['wall_time_s']:.3g} s wall, "
          f"{s['steps_per_s']:.0f} steps/s, {s['realtime_factor']:.3g}x real time")
    if s["record_rate_recorded"] < s["record_rate"] * (1 - 1e-9):
        print(f"recorded every step, {s['record_rate_recorded']:.3g} samples/s: "
              f"sim.record_rate asks {s['record_rate']:g}, more than one per "
              f"{s['timestep']:g} s step (set sim.timestep for finer records)")
    folds = list(s["final_fold_angles_deg"].items())
    shown = ", ".join(f"{k} {v:+.2f}" for k, v in folds[:12])
    more = f", ... ({len(folds)} folds, all in summary.json)" if len(folds) > 12 else ""
    print(f"final fold angles (deg): {shown}{more}")
    print(f"max edge strain {s['max_edge_strain']:.2e}, max face flatness "
          f"{s.get('max_face_flatness_deg', float('nan')):.3g} deg")
    for name, o in s.get("objects", {}).items():
        pos = ", ".join(f"{c:+.4f}" for c in o["pos"])
        print(f"{name}: final position ({pos}) m, lowest z {o.get('min_z', np.nan):+.4f} m")
    print("wrote " + ", ".join(paths.values()))
    return 0


def _write_fields(out: Path, positions, times, scene, built=None) -> dict:
    from origami.sim.build import build_model
    from origami.sim.fields import write_run_fields

    if built is None:
        built = build_model(scene)
    return write_run_fields(out, positions, times, built)


def _simulate_loading(scene, args: argparse.Namespace) -> int:
    """``origami simulate`` on a scene with a ``loading`` section."""
    from origami.sim.loading import RECORD_FILES, run_scene_loading

    out = Path(args.output)
    rec = run_scene_loading(scene, out)
    paths = {n: str(out / n) for n in RECORD_FILES}
    if args.fields:
        paths.update(_write_fields(out, rec.positions, rec.time, scene, rec.built))
    qs = rec.quasi_static
    if args.json:
        print(json.dumps({"scene": scene.name, "mode": rec.mode, "drives": rec.drives,
                          "units": rec.units, "quasi_static": qs,
                          "final_displacement_m": rec.displacement[-1].tolist(),
                          "final_force_N": rec.force[-1].tolist(), "files": paths},
                         indent=2))
        return 0
    target = "m" if rec.mode == "displacement" else "N"
    print(f"scene {scene.name}: quasi-static {rec.mode} loading of {', '.join(rec.drives)} "
          f"over {rec.time[-1]:g} s ({len(rec.time)} samples; control in {target})")
    for i, d in enumerate(rec.drives):
        print(f"{d}: final displacement {rec.displacement[-1, i]:+.6g} m, force "
              f"{rec.force[-1, i]:+.6g} N")
    state = "quasi-static" if qs["ok"] else "NOT quasi-static"
    print(f"{state}: kinetic energy at most {qs['max_ratio']:.3g} x the driver work "
          f"(bound {qs['ke_fraction']:.3g})")
    print("force-displacement curve (time_s, displacement_m, force_N columns) in "
          + ", ".join(paths.values()))
    return 0


def exact_model_path(xml_path: str | Path) -> Path:
    """Where ``origami mjcf -o X.xml`` writes the exact compiled model: ``X.mjb``."""
    return Path(xml_path).with_suffix(".mjb")


def _cmd_mjcf(args: argparse.Namespace) -> int:
    import tempfile

    import mujoco

    from origami.atomic import atomic_write_bytes
    from origami.sim.build import build_model, mjcf_exact

    scene = resolve_scene(args.scene)
    built = build_model(scene, layout=args.layout or scene.sim.layout)
    out = Path(args.output)
    exact_path = exact_model_path(out)
    if exact_path == out:
        from origami.errors import SceneError

        raise SceneError("the MJCF file must not end in .mjb (the exact model goes there)",
                         key="--output")
    atomic_write_text(out, built.spec.to_xml())
    with tempfile.TemporaryDirectory() as tmp:
        tmp_mjb = Path(tmp) / "model.mjb"
        mujoco.mj_saveModel(built.model, str(tmp_mjb), None)
        atomic_write_bytes(exact_path, tmp_mjb.read_bytes())
    m = mujoco.MjModel.from_xml_path(str(out))
    mujoco.MjModel.from_binary_path(str(exact_path))
    print(f"wrote {out} ({m.nbody} bodies, {m.njnt} joints, {m.nu} actuators, {m.nflex} "
          f"flexes, {m.ngeom} geoms; layout {built.layout}) and {exact_path}")
    if mjcf_exact(built):
        print(f"both are exact: {out} compiles to the model in {exact_path}")
    else:
        print(f"exact: {exact_path} (the compiled model, with the {len(built.edit_adr)} "
              "force-free bending blocks written after compiling; load it with "
              "mujoco.MjModel.from_binary_path).  Not exact: " + str(out) + " (MJCF cannot "
              "hold those blocks; compiled, its bending is MuJoCo's own, resting at the "
              "start shape)")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``simulate`` and ``mjcf`` sub-commands."""
    p = sub.add_parser("simulate", help="run a scene (default: the seed paper's Fig. 1 scene)",
                       description=__doc__.split("\n\n")[1],
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", nargs="?", help="scene file (.json/.toml) or built-in scene name")
    p.add_argument("-o", "--output", default="out", help="output directory (default ./out)")
    p.add_argument("--duration", type=float, help="simulated time in s (overrides the scene)")
    p.add_argument("--layout", choices=("single", "per_face"), help="flex layout")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--no-render", action="store_true", help="do not render final.png")
    p.add_argument("--animate", action="store_true",
                   help="also write animation.gif (Pillow; else PNG frames)")
    p.add_argument("--fps", type=float, default=None,
                   help="animation frame rate, frames/s (default: the run's own pace)")
    p.add_argument("--frames", type=int, default=60,
                   help="animation frames, sampled evenly from the run (default 60)")
    p.add_argument("--size", default="480x360",
                   help="animation size WxH in pixels, up to 640x480 (default 480x360)")
    p.add_argument("--fields", action="store_true",
                   help="also write the fields on the sheet per recorded sample (strain, "
                        "bending, fold angle and moment) to fields.xdmf/.vtu (meshio)")
    p.set_defaults(func=_cmd_simulate)
    q = sub.add_parser("mjcf", help="export a scene's MuJoCo model (MJCF XML + exact .mjb)")
    q.add_argument("scene", nargs="?", help="scene file or built-in name (default main scene)")
    q.add_argument("-o", "--output", required=True, help="XML file to write")
    q.add_argument("--layout", choices=("single", "per_face"), help="flex layout")
    q.set_defaults(func=_cmd_mjcf)
