"""Plots of a study's results table: lines, heat maps and optimiser progress.

Reads ``results.csv`` (and ``optimize.csv``) written by ``origami study`` /
``origami optimize`` (:mod:`origami.studies.store`) and draws

* :func:`plot_lines`: a metric against one parameter, one line per value of another;
  unstable or failed runs are drawn as crosses on the axis and counted in the legend;
* :func:`plot_heatmap`: a metric over two parameters (one cell per grid point; cells of
  unstable runs hatched);
* :func:`plot_progress`: the optimiser's value per evaluation and the best so far.

Usage::

    python analysis/study_plots.py lines DIR --x amplitude --y ball_travel --by frequency
    python analysis/study_plots.py heatmap DIR --x material.young --y fold_stiffness \\
        --z max_strain
    python analysis/study_plots.py progress DIR
    # -o FILE.png (default DIR/<kind>_<y or z>.png)

>>> rows = [{"a": 1.0, "b": 0, "m": 2.0, "status": "ok"},
...         {"a": 2.0, "b": 0, "m": 3.0, "status": "ok"},
...         {"a": 1.0, "b": 1, "m": None, "status": "unstable"}]
>>> series(rows, "a", "m", "b")
{0: ([1.0, 2.0], [2.0, 3.0], []), 1: ([], [], [1.0])}
>>> grid(rows, "a", "b", "m")[2].tolist()
[[2.0, 3.0], [nan, nan]]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from origami.atomic import atomic_output  # noqa: E402
from origami.studies.store import read_table  # noqa: E402

__all__ = ["grid", "load_table", "main", "plot_heatmap", "plot_lines", "plot_progress",
           "save_figure", "series"]


def load_table(path: str | os.PathLike, stem: str = "results") -> list[dict]:
    """Rows of ``<stem>.csv`` in a results folder (or of a CSV file given directly)."""
    p = Path(path)
    if p.is_dir():
        p = p / f"{stem}.csv"
    if not p.is_file():
        raise FileNotFoundError(f"no study table at {p}")
    return read_table(p)


def _check_column(rows, name):
    if rows and not any(name in r for r in rows):
        raise KeyError(f"no column {name!r}; columns: {', '.join(rows[0])}")


def _ok(r, y) -> bool:
    v = r.get(y)
    return r.get("status", "ok") == "ok" and isinstance(v, (int, float)) and \
        not isinstance(v, bool) and math.isfinite(v)


def series(rows, x: str, y: str, by: str | None = None) -> dict:
    """``{by value: (xs, ys, xs of unstable runs)}``, each sorted by x."""
    for c in (x, y) + ((by,) if by else ()):
        _check_column(rows, c)
    out: dict = {}
    for r in rows:
        key = r.get(by) if by else None
        xs, ys, bad = out.setdefault(key, ([], [], []))
        if _ok(r, y):
            xs.append(r[x])
            ys.append(r[y])
        else:
            bad.append(r[x])
    for key, (xs, ys, bad) in out.items():
        order = np.argsort(xs, kind="stable")
        out[key] = ([xs[i] for i in order], [ys[i] for i in order], sorted(bad))
    return dict(sorted(out.items(), key=lambda kv: (kv[0] is None, kv[0])))


def grid(rows, x: str, y: str, z: str):
    """``(x values, y values, Z (ny, nx))`` with NaN where a run is missing or unstable."""
    for c in (x, y, z):
        _check_column(rows, c)
    xs = sorted({r[x] for r in rows})
    ys = sorted({r[y] for r in rows})
    zz = np.full((len(ys), len(xs)), np.nan)
    for r in rows:
        if _ok(r, z):
            zz[ys.index(r[y]), xs.index(r[x])] = r[z]
    return xs, ys, zz


def _log_spaced(v) -> bool:
    v = np.asarray([a for a in v if isinstance(a, (int, float))], dtype=float)
    if len(v) < 3 or (v <= 0).any():
        return False
    return v.max() / v.min() > 20


def plot_lines(rows, x: str, y: str, by: str | None = None, *, ax=None, logx=None,
               logy: bool = False, by_unit: str = "", by_label: str | None = None):
    """A metric ``y`` against parameter ``x``, one line per value of ``by``.

    Legend entries read ``<by_label or by> = <value> <by_unit>`` (give the unit: a legend
    ``frequency = 0.25`` does not say 0.25 of what)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(4.2, 3.2))
    data = series(rows, x, y, by)
    cmap = plt.get_cmap("viridis")
    n = max(len(data), 1)
    for i, (key, (xs, ys, bad)) in enumerate(data.items()):
        col = cmap(i / max(n - 1, 1) * 0.9)
        name = by_label or by
        unit = f" {by_unit}" if by_unit else ""
        label = f"{name} = {key:.3g}{unit}" if by and isinstance(key, (int, float)) else (
            f"{name} = {key}{unit}" if by else y)
        if bad:
            label += f" ({len(bad)} unstable)"
        ax.plot(xs, ys, "o-", color=col, ms=3.5, label=label)
        if bad:
            ax.plot(bad, [0.0] * len(bad), "x", color=col, ms=6, mew=1.5,
                    transform=ax.get_xaxis_transform(), clip_on=False)
    if logx if logx is not None else _log_spaced([r[x] for r in rows]):
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    if by or any(b for _, _, b in data.values()):
        ax.legend(frameon=False)
    return ax


def _fmt(v) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def plot_heatmap(rows, x: str, y: str, z: str, *, ax=None, cmap: str = "magma",
                 log: bool = False, label: str | None = None, reference=None,
                 reference_label: str = "", flag: str | None = None, flag_label: str = "",
                 annotate: bool = False, fmt: str = "{:.3g}"):
    """A metric ``z`` over parameters ``x`` and ``y`` (one cell per grid point; colour-bar
    label ``label``, default ``z``; unstable cells hatched).

    ``reference`` draws a line on the colour bar at that value (``reference_label``
    beside it); ``flag`` names a boolean column whose false cells get a white cross
    (``flag_label`` in the legend), e.g. ``ball_stays_on_sheet``; ``annotate`` writes each
    cell's value (``fmt``) into it."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    if ax is None:
        _, ax = plt.subplots(figsize=(4.4, 3.4))
    xs, ys, zz = grid(rows, x, y, z)
    finite = zz[np.isfinite(zz)]
    norm = LogNorm(finite[finite > 0].min(), finite.max()) if log and (finite > 0).any() \
        else None
    im = ax.imshow(np.ma.masked_invalid(zz), origin="lower", aspect="auto", cmap=cmap,
                   norm=norm, interpolation="nearest")
    for j, i in zip(*np.nonzero(~np.isfinite(zz)), strict=True):
        ax.add_patch(plt.Rectangle((i - 0.5, j - 0.5), 1, 1, fill=False, hatch="xx",
                                   ec="0.5", lw=0))
    ax.set_xticks(range(len(xs)), [_fmt(v) for v in xs], rotation=45 if len(xs) > 5 else 0)
    ax.set_yticks(range(len(ys)), [_fmt(v) for v in ys])
    if flag is not None:
        _check_column(rows, flag)
        bad = [(xs.index(r[x]), ys.index(r[y])) for r in rows
               if r.get("status", "ok") == "ok" and r.get(flag) is False]
        if bad:
            bx, by = np.array(bad, dtype=float).T
            ax.plot(bx, by, "x", color="w", mec="k", ms=7, mew=1.6, ls="none",
                    label=flag_label or f"{flag} false")
            ax.legend(frameon=True, fontsize=6, loc="upper left")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    if annotate:
        lo, hi = (np.nanmin(zz), np.nanmax(zz)) if np.isfinite(zz).any() else (0, 1)
        for j, i in zip(*np.nonzero(np.isfinite(zz)), strict=True):
            light = (zz[j, i] - lo) < 0.5 * (hi - lo)
            ax.text(i, j, fmt.format(zz[j, i]), ha="center", va="center", fontsize=6,
                    color="w" if light else "k")
    cb = ax.figure.colorbar(im, ax=ax, label=label or z)
    lo, hi = cb.mappable.get_clim()
    if reference is not None and lo <= reference <= hi:  # a line outside the scale says nothing
        cb.ax.axhline(reference, color="#2ca02c", lw=2)
        if reference_label:
            cb.ax.text(-0.2, reference, reference_label, transform=cb.ax.get_yaxis_transform(),
                       ha="right", va="center", fontsize=6, color="#2ca02c")
    return ax


def plot_progress(history, *, ax=None, objective: str | None = None, reference=None,
                  reference_label: str = "optimum", step_ax: bool = True):
    """Optimiser progress: the minimised value of every evaluation and the best so far.

    Generations are discrete: alternate generations are shaded and numbered along the top
    (no colour scale to read), every evaluation is a marker, unstable/failed runs are red
    crosses, the best design is a large star drawn above everything, ``reference`` (e.g. the
    known optimum's value) a dotted line.  With ``step_ax`` the search step of CMA-ES (the
    ``step`` column, unit-cube units) is drawn on a log-scaled right axis: the convergence
    evidence beside the values.

    Returns
    -------
    Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(4.2, 3.2))
    ev = np.array([h["eval"] for h in history])
    f = np.array([h["f"] for h in history], dtype=float)
    best = np.array([h["best_f"] for h in history], dtype=float)
    gen = np.array([h["generation"] for h in history])
    ok = np.array([h["status"] == "ok" for h in history])
    gens = sorted(set(gen.tolist()))
    if len(gens) < len(ev):  # population methods: shade and number the generations
        every = max(1, int(np.ceil(len(gens) / 10)))
        for k, g in enumerate(gens):
            sel = np.flatnonzero(gen == g)
            lo, hi = ev[sel].min() - 0.5, ev[sel].max() + 0.5
            if k % 2 == 0:
                ax.axvspan(lo, hi, color="0.92", lw=0, zorder=0)
            if k % every == 0:
                ax.text((lo + hi) / 2, 0.01, str(g), transform=ax.get_xaxis_transform(),
                        ha="center", va="bottom", fontsize=5.5, color="0.4")
        ax.text(0.99, 0.06, "generation (shaded)", transform=ax.transAxes, ha="right",
                va="bottom", fontsize=5.5, color="0.4")
    ax.plot(ev[ok], f[ok], "o", ms=3.2, mfc="#4c72b0", mec="none", label="evaluation",
            zorder=3)
    if (~ok).any():
        ax.plot(ev[~ok], f[~ok], "x", color="#d62728", ms=5, mew=1.3,
                label="unstable/failed", zorder=3)
    ax.step(ev, best, where="post", color="k", lw=1.3, label="best so far", zorder=4)
    i = int(np.argmin(f))
    ax.plot(ev[i], f[i], "*", ms=13, mfc="#ffbf00", mec="k", mew=0.8, zorder=6,
            label=f"best: {f[i]:.3g}", clip_on=False)
    if reference is not None:
        ax.axhline(reference, color="#2ca02c", ls=":", lw=1.2, label=reference_label,
                   zorder=2)
    if (f > 0).all() and f.max() / max(f.min(), 1e-300) > 50:
        ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel(f"f ({objective})" if objective else "f (minimised)")
    steps = [h.get("step") for h in history]
    if step_ax and any(isinstance(v, (int, float)) for v in steps):
        sx = ax.twinx()
        st = np.array([np.nan if v is None else float(v) for v in steps])
        sx.plot(ev, st, "-", color="#dd8452", lw=1.0, zorder=1)
        sx.set_yscale("log")
        sx.set_ylabel("search step (unit cube)", color="#dd8452")
        sx.tick_params(axis="y", colors="#dd8452")
        sx.spines["right"].set_visible(True)
        ax.plot([], [], "-", color="#dd8452", lw=1.0, label="search step (right)")
    ax.legend(frameon=False, fontsize=6)
    return ax


def save_figure(fig, path: str | os.PathLike, dpi: int = 200) -> Path:
    """Save ``fig`` to ``path`` through a temporary file and a rename (no half files)."""
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    return path


def main(argv=None) -> int:
    """Command line (see the module docs)."""
    import matplotlib.pyplot as plt

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("kind", choices=("lines", "heatmap", "progress"))
    ap.add_argument("folder", help="study results folder (or a CSV table)")
    ap.add_argument("--x")
    ap.add_argument("--y")
    ap.add_argument("--z")
    ap.add_argument("--by")
    ap.add_argument("--log", action="store_true", help="log colour scale / y axis")
    ap.add_argument("-o", "--output")
    args = ap.parse_args(argv)
    folder = Path(args.folder)
    if args.kind == "progress":
        ax = plot_progress(load_table(folder, "optimize"))
        name = "progress"
    else:
        rows = load_table(folder)
        if args.kind == "lines":
            if not (args.x and args.y):
                ap.error("lines needs --x and --y")
            ax = plot_lines(rows, args.x, args.y, args.by, logy=args.log)
            name = f"lines_{args.y}"
        else:
            if not (args.x and args.y and args.z):
                ap.error("heatmap needs --x, --y and --z")
            ax = plot_heatmap(rows, args.x, args.y, args.z, log=args.log)
            name = f"heatmap_{args.z}"
    out = Path(args.output) if args.output else (folder if folder.is_dir() else
                                                 folder.parent) / f"{name}.png"
    save_figure(ax.figure, out)
    plt.close(ax.figure)
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
