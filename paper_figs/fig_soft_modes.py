"""Figure (g): stiffness spectra of simulated sheets, showing the gap above the soft modes.

For each sheet of ``analysis/mode_spectra.py`` (``mode_spectra.json``, computed when
missing) the sorted eigenvalues of the mass-normalised stiffness of the compiled MuJoCo
model, relative to the largest, are plotted against their index: filled markers with the
faces' bending (faces kept planar), open markers for the edge constraints alone.  The
soft-mode count found at the largest gap is marked by a vertical line and compared with
the counting theory in the legend.

``python paper_figs/fig_soft_modes.py [-o OUT] [--data DIR]``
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

__all__ = ["load_spectra", "make", "plot"]

STEM = "fig_g_soft_modes"
COLORS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a")


def load_spectra(data_dir=None) -> list[dict]:
    """``mode_spectra.json`` (computed and written when missing)."""
    path = style.data_dir(data_dir) / "mode_spectra.json"
    if path.is_file():
        from analysis.common import read_json

        return read_json(path)
    from analysis import mode_spectra
    from analysis.common import write_json

    res = mode_spectra.run()
    write_json(path, res)
    return res


def plot(spectra: list[dict]):
    """Two panels: degree-4 sheets and Miura sheets (or all in order, two per panel)."""
    style.setup()
    groups = [spectra[i:i + 2] for i in range(0, len(spectra), 2)]
    fig, axes = plt.subplots(1, len(groups), figsize=(3.5 * len(groups), 3.6), squeeze=False)
    floor = 1e-17
    k = 0
    for ax, grp in zip(axes[0], groups, strict=True):
        top = 0
        for sp in grp:
            col = COLORS[k % len(COLORS)]
            k += 1
            full = np.asarray(sp["eigenvalues"], dtype=float)
            bars = np.asarray(sp["constraint_eigenvalues"], dtype=float)
            scale = full.max()
            n = np.arange(1, len(full) + 1)
            ax.semilogy(n, np.maximum(np.sort(full) / scale, floor), "o", ms=3, color=col,
                        label=f"{sp['label']}: {sp['count']} soft "
                              f"(theory {sp['planar_faces_isometries']})")
            ax.semilogy(n, np.maximum(np.sort(bars) / scale, floor), "o", ms=3.6, mfc="none",
                        mec=col, mew=0.6,
                        label=f"   edges only: {sp['constraint_count']} "
                              f"(theory {sp['isometries']})")
            ax.axvline(sp["count"] + 0.5, color=col, lw=0.9, ls="--")
            lo = np.sort(full)[sp["count"] - 1] / scale if sp["count"] else floor
            hi = np.sort(full)[sp["count"]] / scale if sp["count"] < len(full) else 1.0
            label = "no gap" if sp["gap"] is None else f"gap {sp['gap']:.0e}"
            ax.annotate(label, (sp["count"] + 0.5, np.sqrt(max(lo, floor)
                                                                         * hi)),
                        xytext=(4, 10 if k % 2 else -12), textcoords="offset points",
                        fontsize=6.5, color=col)
            top = max(top, len(full))
        ax.set_xlim(0, min(top, 40) + 1)
        ax.set_ylim(floor / 3, 3)
        ax.set_xlabel("mode index (sorted)")
        ax.set_ylabel(r"$\lambda_i / \lambda_{max}$ of $M^{-1/2} K M^{-1/2}$")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=6.5,
                  frameon=False)
        ax.grid(True, lw=0.3, alpha=0.5)
    for ax, grp in zip(axes[0], groups, strict=True):
        ax.set_title(grp[0]["label"].split(",")[0] + f" ({grp[0]['dof']} DOF)"
                     + ("; first 40 modes" if grp[0]["dof"] > 40 else ""))
    fig.suptitle("stiffness spectra of the compiled MuJoCo sheets (free folds, nothing "
                 "pinned)", fontsize=9)
    fig.text(0.5, -0.01, f"values below {floor:g} (round-off) drawn at {floor:g}; "
             "dashed: count at the largest gap", ha="center", fontsize=6.5, color="#555555")
    fig.tight_layout()
    return fig


def make(out_dir=None, *, data_dir=None, quick: bool = True) -> list[Path]:
    """Write the figure (PNG + PDF) and return the paths."""
    del quick
    return style.save(plot(load_spectra(data_dir)), out_dir, STEM)


def main(argv=None) -> int:
    """Command line: ``[-o OUT] [--data DIR]``."""
    return style.figure_main(make, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
