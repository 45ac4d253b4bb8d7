"""Figure (j): the MuJoCo sheet against the bar-and-hinge model and the analytic references.

(a) A Miura sheet (2 x 2 cells, 5 cm panels, alpha = 60 deg) compressed in-plane by servos
on one side, quasi-statically: force against displacement from MuJoCo (the whole ramp and
the final hold), the bar-and-hinge model and rigid folding with the same fold springs.
(b) The in-plane Poisson's ratio against Schenk & Guest's -tan^2(alpha) cos^2(theta), both
models at two folding states.  (c) A Kresling cell's energy against its height, bar-and-hinge
(rigid polygons) vs the truss model: two stable states and the barrier between them.
(d) The same cell with elastic panels driven through its snap by servos on the top ring's
heights: the MuJoCo elastic sheet (``material.in_plane = "elastic"``, quasi-static ramp),
the bar-and-hinge model with the exact plane-stress triangles (``in_plane="cst"``, the same
law) and with the NNLS-matched bars (drawn x10).

``python paper_figs/fig_barhinge.py [-o OUT] [--data DIR]`` (computes its data: two Miura
runs and one 600 s Kresling ramp, ~1 min of CPU)
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is first imported
os.environ.setdefault("MPLBACKEND", "Agg")
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from paper_figs import style  # noqa: E402

__all__ = ["compute", "make", "plot"]

STEM = "fig_j_barhinge"
THETAS = (30.0, 50.0)


def compute() -> dict:
    """Fresh runs: two Miura cases (MuJoCo + bar-and-hinge + analytic) and the Kresling path."""
    from origami.validate.barhinge_compare import MiuraCase, kresling_landscape, run_miura
    from origami.validate.barhinge_kresling import KreslingCase, run_kresling

    miura = {f"{t:g}": run_miura(MiuraCase(theta_deg=t)) for t in THETAS}
    return {"miura": miura, "kresling": kresling_landscape(), "alpha_deg": 60.0,
            "kresling_elastic": run_kresling(KreslingCase(), static_states=3)}


def plot(data: dict):
    """The three-panel figure."""
    style.setup()
    fig, ((ax, bx), (cx, dx)) = plt.subplots(2, 2, figsize=(7.2, 5.4))
    r = data["miura"][f"{THETAS[0]:g}"]
    mj, bh = r["mujoco"]["curve"], r["barhinge"]["curve"]
    ax.plot(-np.asarray(mj["displacement_m"]) * 1e3, -np.asarray(mj["force_N"]) * 1e3,
            color="#d62728", lw=1.0, label="MuJoCo (ramp + hold)")
    ax.plot(-np.asarray(bh["displacement_m"]) * 1e3, -np.asarray(bh["force_N"]) * 1e3, "s",
            ms=3.5, mfc="white", mec="#08519c", label="bar-and-hinge")
    ax.plot(-r["mujoco"]["displacement"] * 1e3, -r["analytic"]["force"] * 1e3, "k+", ms=8,
            label="rigid folding")
    ax.set_xlabel("in-plane compression (mm)")
    ax.set_ylabel("force (mN)")
    ax.set_title(rf"Miura, $\theta$ = {THETAS[0]:g} deg")
    ax.legend(fontsize=6.5, frameon=False, loc="upper left")
    al = np.radians(data["alpha_deg"])
    th = np.linspace(0, 80, 161)
    bx.plot(th, -np.tan(al) ** 2 * np.cos(np.radians(th)) ** 2, color="#333333", lw=1.0,
            label=r"$-\tan^2\alpha\,\cos^2\theta$")
    for i, t in enumerate(THETAS):
        rr = data["miura"][f"{t:g}"]
        bx.plot(t - 1.0, rr["mujoco"]["nu"], "o", ms=4, mfc="white", mec="#d62728",
                label="MuJoCo" if i == 0 else None)
        bx.plot(t + 1.0, rr["barhinge"]["nu"], "s", ms=3.5, mfc="white", mec="#08519c",
                label="bar-and-hinge" if i == 0 else None)
    bx.set_xlabel(r"folding parameter $\theta$ (deg)")
    bx.set_ylabel(r"Poisson's ratio $\nu_{SL}$ (-)")
    bx.set_title(r"Miura, $\alpha$ = 60 deg")
    bx.legend(fontsize=6.5, frameon=False, loc="lower right")
    k = data["kresling"]
    h = np.asarray(k["height_m"])
    cx.plot(h, np.asarray(k["energy_truss_J"]) * 1e3, color="#333333", lw=1.0,
            label="truss model")
    cx.plot(h[::4], np.asarray(k["energy_barhinge_J"])[::4] * 1e3, "s", ms=3, mfc="white",
            mec="#08519c", label="bar-and-hinge")
    for s in k["stable_m"]:
        cx.axvline(s, color="#bbbbbb", lw=0.6, ls=":")
    cx.set_xlabel("cell height $h$ (m)")
    cx.set_ylabel("elastic energy (mJ)")
    cx.set_title("Kresling n = 6, R = 1 m, rigid polygons")
    cx.legend(fontsize=6.5, frameon=False, loc="lower center")
    ke = data["kresling_elastic"]
    h0 = ke["case"]["height"]
    mj = ke["mujoco"]["curve"]
    dx.plot(h0 + np.asarray(mj["displacement_m"]), np.asarray(mj["force_N"]) * 1e3,
            color="#d62728", lw=1.0,
            label=f"MuJoCo elastic sheet ({ke['case']['ramp_time']:g} s ramp)")
    cst, bars = ke["cst"]["curve"], ke["bars"]["curve"]
    dx.plot(h0 + np.asarray(cst["displacement_m"])[::4], np.asarray(cst["force_N"])[::4] * 1e3,
            "s", ms=3, mfc="white", mec="#08519c", label="bar-and-hinge, CST membrane")
    dx.plot(h0 + np.asarray(bars["displacement_m"]), np.asarray(bars["force_N"]) * 1e4,
            color="#6baed6", lw=1.0, ls="--", label=r"bar-and-hinge, bars ($\times$10)")
    dx.axhline(0.0, color="#bbbbbb", lw=0.6)
    for s in ke["stable_m"]:
        dx.axvline(s, color="#bbbbbb", lw=0.6, ls=":")
    dx.set_xlabel("top ring height $h$ (m)")
    dx.set_ylabel("force on the top ring (mN)")
    dx.set_title(f"Kresling, elastic panels: E = {ke['case']['young']:g} Pa, "
                 f"t = {ke['case']['thickness'] * 1e3:g} mm", fontsize=8.5, loc="right")
    dx.invert_xaxis()
    dx.legend(fontsize=6.5, frameon=False, loc="lower right")
    for k, a in zip("abcd", (ax, bx, cx, dx), strict=True):
        a.text(-0.14, 1.04, f"({k})", transform=a.transAxes, fontsize=9, fontweight="bold")
    fig.tight_layout()
    return fig


def make(out_dir=None, *, data_dir=None, quick: bool = True) -> list[Path]:
    """Write the figure (PNG + PDF) from fresh runs and return the paths."""
    del data_dir, quick
    return style.save(plot(compute()), out_dir, STEM)


def main(argv=None) -> int:
    """Command line: ``[-o OUT] [--data DIR]``."""
    return style.figure_main(make, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
