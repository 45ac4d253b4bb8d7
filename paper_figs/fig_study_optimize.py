"""Study figure: an optimiser finding a known optimum (a self-folding degree-4 vertex).

Reads the results folder ``<data>/study_optimize`` written by ``origami optimize``; when it
is missing, runs ``examples/studies/optimize_degree4_track.json`` there first (CMA-ES as in
the file; ``quick``: Brent's bounded method on the same problem, ~13 evaluations instead of
~100).  Left: the distance of the settled fold angles from the targets (-30, 45) deg for
every evaluation, generations shaded and numbered, the best so far, the best design
starred and the search step on the right axis; middle: the sector angle of every
evaluation against the rigid vertex's optimum a* = 49.69 deg (dotted); right: the target
error against the sector angle, with a*.

``python paper_figs/fig_study_optimize.py [-o OUT] [--data DIR] [--full]``
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis.study_plots import load_table, plot_progress  # noqa: E402
from paper_figs import style  # noqa: E402

__all__ = ["load_history", "make", "plot"]

STEM = "fig_i_study_optimize"
STUDY = style.REPO_ROOT / "examples" / "studies" / "optimize_degree4_track.json"


def load_history(data_dir=None, *, quick: bool = True) -> list[dict]:
    """The optimiser's history, running the optimisation first when it is missing."""
    folder = style.data_dir(data_dir) / "study_optimize"
    if not (folder / "optimize.csv").is_file():
        from origami.studies.optimize import optimize

        doc = json.loads(STUDY.read_text())
        if quick:  # Brent's method on the same problem: ~13 instead of ~100 evaluations
            doc["optimize"] = {k: v for k, v in doc["optimize"].items()
                               if k not in ("popsize", "sigma0")}
            doc["optimize"]["method"] = "bounded"
        optimize(doc, folder, resume=True)
    return load_table(folder, "optimize")


def analytic_optimum() -> float:
    """The sector angle (deg) at which the rigid vertex has fold angles (-30, 45) deg on
    creases 0 and 1: :func:`origami.kinematics.vertex.degree4_fold_angles` root-found on
    the sector angle (``tests/studies/test_optimize.py`` derives it independently)."""
    from scipy.optimize import brentq

    from origami.kinematics.vertex import degree4_fold_angles

    def rho0(a):
        s = np.radians([a, 180 - a, 180 - a, a])
        return np.degrees(degree4_fold_angles(s, np.radians(45.0), 1, 0)[0]) + 30.0

    return float(brentq(rho0, 40.0, 85.0, xtol=1e-12))


def plot(history: list[dict], best: dict | None = None):
    """The three-panel figure: progress, the sector angle per evaluation, the landscape."""
    style.setup()
    a_star = analytic_optimum()
    fig, (ax, cx, bx) = plt.subplots(1, 3, figsize=(7.2, 2.8), constrained_layout=True)
    plot_progress(history, ax=ax, objective="target error, deg")
    reason = (best or {}).get("stop_reason")
    method = {"cma": "CMA-ES", "bounded": "Brent", "nelder-mead": "Nelder-Mead",
              "powell": "Powell"}.get((best or {}).get("method"), "optimiser")
    ax.set_title(f"{method} progress" + (f" (stop: {reason})" if reason else ""))
    ev = np.array([h["eval"] for h in history])
    a = np.array([h["sector_angle"] for h in history], dtype=float)
    f = np.array([h["f"] for h in history], dtype=float)
    i = int(np.argmin(f))
    cx.axhline(a_star, color="#2ca02c", ls=":", lw=1.2,
               label=f"rigid optimum {a_star:.2f}\N{DEGREE SIGN}")
    cx.plot(ev, a, "o", ms=3, mfc="#4c72b0", mec="none", label="evaluation")
    cx.plot(ev[i], a[i], "*", ms=13, mfc="#ffbf00", mec="k", mew=0.8, zorder=6,
            label=f"best {a[i]:.2f}\N{DEGREE SIGN}")
    cx.set_xlabel("evaluation")
    cx.set_ylabel("sector angle a (deg)")
    cx.set_title("search")
    cx.legend(frameon=False, fontsize=6, loc="upper right")
    order = np.argsort(a)
    bx.plot(a[order], f[order], "-", color="0.75", lw=0.8, zorder=1)
    bx.plot(a, f, "o", ms=3, mfc="#4c72b0", mec="none", zorder=2)
    bx.plot(a[i], f[i], "*", ms=13, mfc="#ffbf00", mec="k", mew=0.8, zorder=6,
            label=f"best: {f[i]:.2g} deg at {a[i]:.2f}\N{DEGREE SIGN}")
    bx.axvline(a_star, color="#2ca02c", ls=":", lw=1.2, label="rigid optimum")
    if (f > 0).all():
        bx.set_yscale("log")
    bx.set_xlabel("sector angle a (deg)")
    bx.set_ylabel("target error (deg)")
    bx.set_title("evaluated designs")
    bx.legend(frameon=False, fontsize=6, loc="upper left")
    return fig


def make(out_dir=None, *, data_dir=None, quick: bool = True) -> list[Path]:
    """Write the figure (PNG + PDF) and return the paths."""
    hist = load_history(data_dir, quick=quick)
    best_path = style.data_dir(data_dir) / "study_optimize" / "best.json"
    best = json.loads(best_path.read_text()) if best_path.is_file() else None
    return style.save(plot(hist, best), out_dir, STEM)


def main(argv=None) -> int:
    """Command line."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", default=None, help="output directory (paper_figs/out)")
    ap.add_argument("--data", default=None, help="analysis output directory (analysis/out)")
    ap.add_argument("--full", action="store_true", help="the study file's full budget")
    args = ap.parse_args(argv)
    for p in make(args.out, data_dir=args.data, quick=not args.full):
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
