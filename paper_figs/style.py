"""Common figure style and output of the paper figures (matplotlib, Agg backend).

Every figure script calls :func:`setup` before plotting and :func:`save` to write
``<stem>.png`` (300 dpi) and ``<stem>.pdf`` atomically into the output directory.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported (offscreen rendering)
os.environ.setdefault("MPLBACKEND", "Agg")

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import matplotlib  # noqa: E402

from origami.atomic import atomic_output

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = [
    "ASSIGNMENT_STYLE", "FIG_DIR", "REPO_ROOT", "data_dir", "figure_main", "save", "setup"]

REPO_ROOT = Path(__file__).resolve().parents[1]
#: Default output directory of the figures.
FIG_DIR = REPO_ROOT / "paper_figs" / "out"

#: Line style of each crease assignment (colour, line style, width, label).  Convention of
#: every figure: mountain folds red dash-dot, valley folds blue dashed (the colours of
#: Origami Simulator and the FOLD viewer; the line styles tell them apart in greyscale).
ASSIGNMENT_STYLE = {
    "M": ("#c0392b", (0, (6, 2, 1, 2)), 1.8, "mountain"),
    "V": ("#2166ac", (0, (4, 2)), 1.8, "valley"),
    "B": ("#222222", "-", 1.4, "boundary"),
    "F": ("#999999", ":", 1.0, "flat"),
    "U": ("#7b3294", "-", 1.4, "unassigned"),
    "J": ("#bbbbbb", ":", 0.8, "triangulation"),
    "C": ("#e08214", "-", 1.2, "cut"),
}


def setup() -> None:
    """Publication rcParams (serif-free, 8-9 pt text, thin axes)."""
    plt.rcParams.update({
        "font.size": 9,
        "axes.labelsize": 9,
        "axes.titlesize": 9.5,
        "legend.fontsize": 7.5,
        "xtick.labelsize": 8,
        "ytick.labelsize": 8,
        "axes.linewidth": 0.8,
        "lines.linewidth": 1.4,
        "savefig.dpi": 300,
        "figure.dpi": 110,
        "pdf.fonttype": 42,
        "axes.spines.top": False,
        "axes.spines.right": False,
    })


def data_dir(path: str | os.PathLike | None = None) -> Path:
    """The analysis output directory the figures read (default ``analysis/out``)."""
    return Path(path) if path is not None else REPO_ROOT / "analysis" / "out"


def _atomic_savefig(fig, path: Path, **kw) -> None:
    with atomic_output(path) as tmp:
        fig.savefig(tmp, **kw)


def save(fig, out_dir: str | os.PathLike | None, stem: str) -> list[Path]:
    """Write ``stem.png`` and ``stem.pdf`` into ``out_dir`` (default ``paper_figs/out``),
    close the figure and return the paths."""
    out = Path(out_dir) if out_dir is not None else FIG_DIR
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in ("png", "pdf"):
        p = out / f"{stem}.{ext}"
        _atomic_savefig(fig, p, bbox_inches="tight", pad_inches=0.03)
        paths.append(p)
    plt.close(fig)
    return paths


def figure_main(make, doc: str, argv=None) -> int:
    """The command line every figure script shares: ``[-o OUT] [--data DIR]``.

    Parameters
    ----------
    make : callable
        The script's ``make(out_dir, *, data_dir=None, ...) -> list[Path]``.
    doc : str
        The script's docstring (its first paragraph is the description).
    argv : list of str, optional
    """
    import argparse

    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("-o", "--out", default=None, help="output directory (paper_figs/out)")
    ap.add_argument("--data", default=None, help="analysis output directory (analysis/out)")
    args = ap.parse_args(argv)
    for p in make(args.out, data_dir=args.data):
        print(p)
    return 0

