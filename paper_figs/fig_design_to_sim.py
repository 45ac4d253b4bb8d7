"""Figure (a): from design to simulation (the seed paper's Fig. 1, main scene).

Left: the design view of the built-in main scene -- the crease pattern as a graph (vertices,
boundary edges, mountain/valley folds with their start angles), the vertex joints (slide
joints along x on the four feet, free vertices elsewhere) and the position-servo actuators
with their signals.  Right: a frame of the simulated mechanism with the sphere on its top
face after ``--time`` seconds (default 1 s), rendered offscreen by
:func:`origami.sim.render.render_image` (``MUJOCO_GL=egl`` or ``osmesa``); when no OpenGL
context is available the frame is drawn with matplotlib's 3D axes instead, and the figure
says which was used (also in ``paper_figs/out/fig_a_design_to_sim.txt``).

``python paper_figs/fig_design_to_sim.py [-o OUT] [--time T] [--no-render]``
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is first imported
os.environ.setdefault("MPLBACKEND", "Agg")
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from origami.sim.run import Simulation  # noqa: E402
from origami.sim.scene import builtin_scene_path, load_scene  # noqa: E402
from paper_figs import style  # noqa: E402

__all__ = ["draw_design", "make", "plot", "simulated_frame"]

STEM = "fig_a_design_to_sim"


#: The seed paper's GUI colours (Fig. 1): purple moving vertices, yellow linear actuators
#: (folds: mountain red, valley blue, from :data:`paper_figs.style.ASSIGNMENT_STYLE`).
GUI_PURPLE, GUI_YELLOW = "#7b3294", "#ffd92f"


def draw_design(ax, scene) -> None:
    """The pattern graph of a scene in the seed paper's GUI style (2D, pattern frame).

    Black boundary edges; folds in the convention of :data:`paper_figs.style.ASSIGNMENT_STYLE`
    (mountain red dash-dot, valley blue dashed, as in Origami Simulator and the FOLD
    viewer; start angle labelled, valley positive), purple moving vertices, yellow
    highlights on actuated vertices with the slide axis as a double arrow, black triangles
    for pinned vertices.  (The seed paper's GUI draws every fold red; a figure must tell
    mountain from valley without the angle labels.)
    """
    cp = scene.pattern
    x = cp.vertices_coords[:, :2]
    fa = cp.edges_foldAngle
    shown = set()
    for i, ((a, b), c) in enumerate(zip(cp.edges_vertices.tolist(), cp.edges_assignment,
                                        strict=True)):
        col, ls, lw, lab = style.ASSIGNMENT_STYLE.get(c, style.ASSIGNMENT_STYLE["U"])
        fold = c in ("M", "V", "U", "F")
        label = f"{lab} fold" if fold else "boundary edge" if c == "B" else lab
        ax.plot(*x[[a, b]].T, color=col, ls=ls, lw=lw + 0.5,
                label=None if label in shown else label, zorder=2)
        shown.add(label)
        if c in ("M", "V"):
            mid = x[[a, b]].mean(axis=0)
            angle = fa[i] if fa is not None and np.isfinite(fa[i]) else 0.0
            ax.annotate(f"fold {i}\n{angle:+.0f}\N{DEGREE SIGN}", mid, xytext=(3, 0),
                        textcoords="offset points", fontsize=6, color=col, rotation=90,
                        va="center", ha="left")
    kinds = {v: scene.default_joint for v in range(cp.num_vertices)}
    axes_of = {}
    for j in scene.joints:
        for v in j.vertices:
            kinds[v] = j.kind
            axes_of[v] = [a for a, _ in j.axes]
    actuated = {int(a.joint[1:].split("_")[0]) for a in scene.actuators}
    span = float(np.ptp(x, axis=0).max())
    for v in range(cp.num_vertices):
        if v in actuated:
            ax.plot(*x[v], "o", ms=13, color=GUI_YELLOW, alpha=0.9, zorder=3)
        for a in axes_of.get(v, []):
            d = {"x": (1, 0), "y": (0, 1)}.get(a)
            if d is None:
                continue
            dx, dy = 0.075 * span * d[0], 0.075 * span * d[1]
            ax.annotate("", xy=(x[v, 0] + dx, x[v, 1] + dy),
                        xytext=(x[v, 0] - dx, x[v, 1] - dy),
                        arrowprops=dict(arrowstyle="<->", color="#e6550d", lw=1.2), zorder=3)
        if kinds[v] == "pinned":
            ax.plot(*x[v], "^", ms=6, color="k", zorder=4)
        else:
            ax.plot(*x[v], "o", ms=5, color=GUI_PURPLE, zorder=4)
        ax.annotate(str(v), x[v], xytext=(-8, 4), textcoords="offset points", fontsize=6)
    for a in scene.actuators:
        v = int(a.joint[1:].split("_")[0])
        p = a.signal.params
        sig = (f"{a.signal.kind} {p.get('amplitude', '')}"
               + (f" m @ {p['frequency']} Hz" if "frequency" in p else ""))
        off = -16 if x[v, 1] < x[:, 1].mean() else 10
        ax.annotate(f"{a.name}: {a.kind} servo on {a.joint}\nkp {a.kp:g} N/m, {sig}", x[v],
                    xytext=(0, off), textcoords="offset points", fontsize=5.5,
                    ha="center", va="top" if off < 0 else "bottom", color="#a63603")
    ax.plot([], [], "o", ms=5, color=GUI_PURPLE, label="moving vertex")
    ax.plot([], [], "o", ms=10, color=GUI_YELLOW, label="linear actuator")
    ax.plot([], [], color="#e6550d", lw=1.2, label="slide axis")
    ax.set_aspect("equal")
    ax.margins(0.12, 0.3)
    ax.set_axis_off()
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize=6,
              frameon=False)


def simulated_frame(scene, t: float, *, render: bool = True, size=(640, 480)):
    """Simulate ``t`` seconds; return (image or None, positions, sphere poses, backend)."""
    sim = Simulation(scene)
    n = int(round(t / sim.timestep))
    sim.step(n)
    img, backend = None, "matplotlib 3D (offscreen rendering not used)"
    if render:
        import warnings

        from origami.sim.render import rendering_available

        with warnings.catch_warnings():  # GLFW warns when it is probed without a display
            warnings.simplefilter("ignore")
            ok, why = rendering_available()
        if ok:
            img = _render(sim, size)
            backend = f"MuJoCo offscreen renderer (MUJOCO_GL={why})"
        else:
            backend = f"matplotlib 3D ({why.split('.')[0]})"
    objs = {k: v[0] for k, v in sim.object_poses().items()}
    return img, sim.vertex_positions(), objs, sim.built.mesh.triangles, backend


def _render(sim, size) -> np.ndarray:
    """Offscreen frame with a camera framing the sheet and the sphere closely."""
    import mujoco

    m = sim.model
    w = min(size[0], int(m.vis.global_.offwidth))
    h = min(size[1], int(m.vis.global_.offheight))
    x = sim.vertex_positions()
    pts = np.vstack([x] + [p[None] for p, _ in sim.object_poses().values()])
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = (pts.min(axis=0) + pts.max(axis=0)) / 2
    cam.distance = 1.25 * float(np.linalg.norm(np.ptp(pts, axis=0)))
    cam.azimuth, cam.elevation = 125.0, -38.0
    with mujoco.Renderer(m, h, w) as r:
        r.update_scene(sim.data, camera=cam)
        return r.render().copy()


def _draw_3d(ax, x, tris, objs, scene) -> None:
    ax.computed_zorder = False
    g = scene.ground.height if scene.ground is not None else x[:, 2].min()
    lo, hi = x.min(axis=0), x.max(axis=0)
    pad = 0.3 * (hi - lo).max()
    gx, gy = np.meshgrid([lo[0] - pad, hi[0] + pad], [lo[1] - pad, hi[1] + pad])
    ax.plot_surface(gx, gy, np.full_like(gx, g), color="#c8ccd0", alpha=0.5, linewidth=0,
                    zorder=1)
    ax.add_collection3d(Poly3DCollection([x[t] for t in tris], facecolor="#eee0bd",
                                         edgecolor="#555555", linewidths=0.4, zorder=2))
    for ob in scene.objects:
        c = objs[ob.name]
        r = ob.size[0]
        u, v = np.mgrid[0:2 * np.pi:24j, 0:np.pi:12j]
        ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                        c[2] + r * np.cos(v), color=ob.rgba[:3], linewidth=0, zorder=3)
    mid, half = (lo + hi) / 2, (hi - lo).max() / 2 + pad / 2
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(g, g + 2 * half)
    ax.set_box_aspect((1, 1, 1), zoom=1.2)
    ax.view_init(elev=22, azim=-60)
    ax.set_axis_off()


def plot(t: float = 1.0, *, render: bool = True):
    """The two-panel figure and the name of the backend used for the frame."""
    style.setup()
    scene = load_scene(builtin_scene_path())
    img, x, objs, tris, backend = simulated_frame(scene, t, render=render)
    fig = plt.figure(figsize=(7.2, 3.0))
    a1 = fig.add_axes([0.03, 0.12, 0.43, 0.78])
    draw_design(a1, scene)
    a1.set_title("design: pattern, folds, joints, actuators")
    if img is not None:
        a2 = fig.add_axes([0.52, 0.08, 0.48, 0.8])
        a2.imshow(img)
        a2.set_axis_off()
    else:
        a2 = fig.add_axes([0.5, 0.0, 0.5, 0.92], projection="3d")
        _draw_3d(a2, x, tris, objs, scene)
    a2.set_title(f"simulation at t = {t:g} s (MuJoCo 4 flex)")
    fig.text(0.75, 0.01, f"frame: {backend}", ha="center", fontsize=5.5, color="#666666")
    return fig, backend


def make(out_dir=None, *, data_dir=None, quick: bool = True, t: float = 1.0,
         render: bool = True) -> list[Path]:
    """Write the figure (PNG + PDF, and a .txt naming the frame's backend)."""
    del data_dir, quick
    fig, backend = plot(t, render=render)
    paths = style.save(fig, out_dir, STEM)
    from analysis.common import atomic_write_text

    paths.append(atomic_write_text(paths[0].with_suffix(".txt"), backend + "\n"))
    return paths


def main(argv=None) -> int:
    """Command line."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", default=None, help="output directory (paper_figs/out)")
    ap.add_argument("--time", type=float, default=1.0, help="simulated time of the frame (s)")
    ap.add_argument("--no-render", action="store_true", help="draw the frame with matplotlib")
    args = ap.parse_args(argv)
    for p in make(args.out, t=args.time, render=not args.no_render):
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
