"""Figure (j): the MuJoCo sheet against the bar-and-hinge model and the analytic references.

Left: a Miura sheet (2 x 2 cells, 5 cm panels, alpha = 60 deg) compressed in-plane by servos
on one side, quasi-statically: force against displacement from MuJoCo (the whole ramp and
the final hold), the bar-and-hinge model and rigid folding with the same fold springs.
Middle: the in-plane Poisson's ratio against Schenk & Guest's -tan^2(alpha) cos^2(theta),
both models at two folding states.  Right: a Kresling cell's energy against its height,
bar-and-hinge vs the truss model: two stable states and the barrier between them (the MuJoCo
sheet cannot snap until it is elastic in-plane, so it is not drawn).

``python paper_figs/fig_barhinge.py [-o OUT] [--data DIR]`` (computes its data, ~10 s)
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

    miura = {f"{t:g}": run_miura(MiuraCase(theta_deg=t)) for t in THETAS}
    return {"miura": miura, "kresling": kresling_landscape(), "alpha_deg": 60.0}


def plot(data: dict):
    """The three-panel figure."""
    style.setup()
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(7.2, 2.7))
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
    cx.set_title("Kresling n = 6, R = 1 m")
    cx.legend(fontsize=6.5, frameon=False, loc="lower center")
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
