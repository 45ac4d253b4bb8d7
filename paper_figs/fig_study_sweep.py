"""Study figure: a parameter sweep of the main scene (lines and a heat map).

Reads the results folder ``<data>/study_sweep`` written by ``origami study``; when it is
missing, runs ``examples/studies/main_scene_actuators.json`` there first (``quick``: a
3 x 3 grid of 1 s runs instead of the file's 4 x 3 grid of 2 s runs).  Left: the largest
horizontal travel of the sphere against the left feet's amplitude, one line per
frequency (Hz), zero marked; right: the lowest height of the sphere's centre over
amplitude x frequency (mm, each cell labelled; unstable runs hatched, runs in which the
sphere left the sheet crossed, from the ``contact`` metric).

``python paper_figs/fig_study_sweep.py [-o OUT] [--data DIR] [--full]``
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

from analysis.study_plots import load_table, plot_heatmap, plot_lines  # noqa: E402
from paper_figs import style  # noqa: E402

__all__ = ["load_rows", "make", "plot"]

STEM = "fig_h_study_sweep"
STUDY = style.REPO_ROOT / "examples" / "studies" / "main_scene_actuators.json"


def load_rows(data_dir=None, *, quick: bool = True) -> list[dict]:
    """The sweep's table, running the study first when its folder has no table."""
    folder = style.data_dir(data_dir) / "study_sweep"
    if not (folder / "results.csv").is_file():
        from origami.studies.runner import run_study

        doc = json.loads(STUDY.read_text())
        if quick:
            doc["set"]["sim.duration"] = 1.0
            doc["parameters"]["amplitude"]["num"] = 3
        run_study(doc, folder, resume=True)
    return load_table(folder)


def plot(rows: list[dict]):
    """The two-panel figure (lengths in mm, frequencies in Hz)."""
    style.setup()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(7.2, 3.0), constrained_layout=True)
    rows = [dict(r) for r in rows]
    for r in rows:
        for k in ("ball_max_travel", "ball_min_z"):
            if r.get(k) is not None:
                r[k] = 1e3 * r[k]
        r["amplitude_mm"] = 1e3 * r["amplitude"]
    plot_lines(rows, "amplitude_mm", "ball_max_travel", "frequency", ax=ax, by_unit="Hz",
               by_label="f")
    ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
    ax.set_xlabel("left-feet amplitude (mm)")
    ax.set_ylabel("largest sphere travel (mm)")
    ax.set_title("sphere travel against actuator amplitude")
    flag = "ball_stays_on_sheet" if any("ball_stays_on_sheet" in r for r in rows) else None
    plot_heatmap(rows, "amplitude_mm", "frequency", "ball_min_z", ax=bx, cmap="viridis",
                 label="lowest sphere centre (mm)", flag=flag, flag_label="left the sheet",
                 annotate=True, fmt="{:.1f}")
    bx.set_xlabel("left-feet amplitude (mm)")
    bx.set_ylabel("left-feet frequency (Hz)")
    title = "how low the sphere sinks"
    if flag and all(r.get(flag) is not False for r in rows):
        title += "\n(it stays on the sheet in every run)"
    bx.set_title(title)
    return fig


def make(out_dir=None, *, data_dir=None, quick: bool = True) -> list[Path]:
    """Write the figure (PNG + PDF) and return the paths."""
    return style.save(plot(load_rows(data_dir, quick=quick)), out_dir, STEM)


def main(argv=None) -> int:
    """Command line."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", default=None, help="output directory (paper_figs/out)")
    ap.add_argument("--data", default=None, help="analysis output directory (analysis/out)")
    ap.add_argument("--full", action="store_true", help="the study file's full grid")
    args = ap.parse_args(argv)
    for p in make(args.out, data_dir=args.data, quick=not args.full):
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
