"""Figure (f): fold-angle error against run time over simulation settings, Pareto front.

Reads ``error_vs_time_summary.json`` written by ``analysis/error_vs_time.py`` (or by
``benchmarks/bench_error_vs_time.py``); when it is missing, runs the quick sweep first.
One panel per driven case (the servo-driven degree-4 vertex and 3 x 3 Miura-ori, and the
corner-driven 10 x 10 and 20 x 20 Miura-ori of ``origami validate``): every setting as a
point (marker by group) at its median CPU time of stepping with the min-max range of the
repeats as a horizontal error bar, the Pareto front as a step line, the package defaults and the
seed-layout/MuJoCo-default baseline highlighted, and the defaults' place against the front
stated in the panel (on it, or dominated by which setting).  Unstable or rejected settings
are drawn too, as crosses on the panel's top edge at their time to failure.  The defaults'
point is the run without a timestep (derived by ``derive_options`` when it ran); its label
gives that step.

``python paper_figs/fig_error_vs_time.py [-o OUT] [--data DIR]``
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is first imported
os.environ.setdefault("MPLBACKEND", "Agg")
if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

from paper_figs import style  # noqa: E402

__all__ = ["GROUP_STYLE", "drawn_rows", "load_doc", "load_rows", "make", "plot", "row_gid"]

STEM = "fig_f_error_vs_time"
#: Marker, colour and legend text per sweep group.
GROUP_STYLE = {
    "defaults": ("*", "#d62728", "package defaults"),
    "baseline": ("X", "#444444", "seed layout + MuJoCo defaults"),
    "timestep": ("o", "#1f77b4", "timestep"),
    "integrator": ("s", "#ff7f0e", "integrator (Euler, RK4)"),
    "solver": ("D", "#2ca02c", "solver"),
    "iterations": ("v", "#9467bd", "iterations / tolerance"),
    "edge": ("^", "#8c564b", "edge solref"),
    "face": ("P", "#e377c2", "face stiffness"),
    "mesh": ("h", "#17becf", "mesh refinement"),
    "layout": ("<", "#bcbd22", "per-face layout"),
}
CASE_TITLE = {"degree4": "degree-4 vertex (60/120/120/60), servo",
              "miura": "Miura-ori 3 x 3, servo",
              "miura_10x10": "Miura-ori 10 x 10, corner spring drive",
              "miura_20x20": "Miura-ori 20 x 20, corner spring drive"}


def _tick(v, _pos=None) -> str:
    return f"{v:g}"


def _minor_tick(v, _pos=None) -> str:
    if v <= 0:
        return ""
    mant = v / 10 ** math.floor(math.log10(v) + 1e-9)
    return f"{v:g}" if round(mant) in (2, 5) and abs(mant - round(mant)) < 1e-6 else ""


def load_rows(data_dir=None, *, quick: bool = True) -> tuple[list[dict], dict]:
    """(rows, summary) from ``error_vs_time_summary.json``, running the sweep if missing."""
    rows, summary, _ = load_doc(data_dir, quick=quick)
    return rows, summary


def load_doc(data_dir=None, *, quick: bool = True) -> tuple[list[dict], dict, dict | None]:
    """(rows, summary, run record) from ``error_vs_time_summary.json``, running the sweep
    if missing."""
    path = style.data_dir(data_dir) / "error_vs_time_summary.json"
    if path.is_file():
        from analysis.common import read_json

        doc = read_json(path)
        return doc["rows"], doc.get("summary", {}), doc.get("run")
    from analysis import error_vs_time as evt
    from analysis.common import write_json

    rows = evt.run_sweep(quick)
    summary = evt.summarize(rows)
    write_json(path, {"quick": quick, "summary": summary, "rows": rows})
    return rows, summary, None


def _t(r: dict, key: str = "time_s") -> float:
    """A row's time (CPU time of stepping; older rows: their stepping wall time)."""
    alt = {"time_s": ("cpu_time_s", "wall_time_s"), "time_min_s": ("time_s", "wall_time_min"),
           "time_max_s": ("time_s", "wall_time_max")}[key]
    for k in (key, *alt):
        if r.get(k) is not None:
            return float(r[k])
    return math.nan


def row_gid(r: dict) -> str:
    """The ``gid`` of the marker drawn for row ``r`` (``case|setting``)."""
    return f"{r['case']}|{r['setting']}"


def plot(rows: list[dict], summary: dict | None = None, *, run: dict | None = None):
    """The figure (one panel per case) of error against CPU time of stepping.

    Every row is drawn: a stable row with an error as a marker of its group at (time,
    error) with the repeats' min-max time range as an error bar; an unstable row, or one
    without an error, as a cross on the panel's top edge at its time to failure.  Each
    marker's ``gid`` is :func:`row_gid` of its row.  ``run`` (the benchmark's ``run``
    record) adds the machine and load below the panels.
    """
    style.setup()
    cases = [c for c in CASE_TITLE if any(r["case"] == c for r in rows)] + sorted(
        {r["case"] for r in rows} - set(CASE_TITLE))
    ncol = min(len(cases), 2 if len(cases) == 4 else 3)
    nrow = math.ceil(len(cases) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 3.1 * nrow), squeeze=False)
    for ax in axes.ravel()[len(cases):]:
        ax.set_visible(False)
    seen = set()
    for ax, case in zip(axes.ravel(), cases, strict=False):
        rs = [r for r in rows if r["case"] == case and r["stable"]
              and r["max_error_deg"] is not None]
        for r in rs:
            mk, col, lab = GROUP_STYLE.get(r["group"], ("o", "k", r["group"]))
            big = r["group"] == "defaults" or (r["group"] == "baseline"
                                               and r["timestep"] == 2e-3)
            t = _t(r)
            lo, hi = _t(r, "time_min_s"), _t(r, "time_max_s")
            if hi > lo:
                ax.errorbar(t, r["max_error_deg"], xerr=[[t - lo], [hi - t]], fmt="none",
                            ecolor=col, elinewidth=0.6, capsize=1.5, zorder=2)
            ax.scatter(t, r["max_error_deg"], marker=mk, color=col,
                       s=70 if big else 22, edgecolor="k" if big else "none", linewidth=0.5,
                       zorder=4 if big else 3, label=None if lab in seen else lab,
                       gid=row_gid(r))
            seen.add(lab)
        front = sorted((r for r in rs if r.get("pareto")), key=_t)
        if front:
            t = [_t(r) for r in front]
            e = [r["max_error_deg"] for r in front]
            ax.step(t + [t[-1] * 3], e + [e[-1]], where="post", color="#555555", lw=0.9,
                    ls="--", zorder=2, label=None if "Pareto" in seen else "Pareto front")
            seen.add("Pareto")
        unstable = [r for r in rows if r["case"] == case
                    and (not r["stable"] or r["max_error_deg"] is None)]
        if unstable:
            top = max([r["max_error_deg"] for r in rs] + [1.0]) * 3
            for r in unstable:
                t = _t(r)
                ax.scatter(max(t if math.isfinite(t) else 0.0, 1e-4), top, marker="x",
                           color=GROUP_STYLE.get(r["group"], ("x", "#d62728"))[1],
                           s=26, linewidth=1.0, zorder=5, gid=row_gid(r),
                           label=None if "unstable" in seen else
                           "unstable / rejected (time to failure; colour: group)")
                seen.add("unstable")
        ax.set_xscale("log")
        ax.set_yscale("log")
        _room(ax, rs)
        for axis, lim in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
            axis.set_major_formatter(FuncFormatter(_tick))
            # minor labels (2, 5) only where they do not crowd: spans up to 2 decades
            wide = lim[0] > 0 and lim[1] / lim[0] > 100.0
            axis.set_minor_formatter(FuncFormatter(lambda v, p=None: "") if wide
                                     else FuncFormatter(_minor_tick))
        ax.set_xlabel("CPU time of stepping (s; median, min-max bar)")
        ax.set_ylabel("max fold-angle error vs theory (deg)")
        title = CASE_TITLE.get(case, case)
        if unstable:
            title += f"\n({len(unstable)} unstable or rejected: crosses at the top)"
        ax.set_title(title)
        ax.axhline(0.5, color="#999999", lw=0.7, ls=":")
        ax.annotate("0.5 deg", (1.0, 0.5), xycoords=("axes fraction", "data"), ha="right",
                    va="bottom", fontsize=6.5, color="#777777")
        base_dt = max((q["timestep"] for q in rs if q["group"] == "baseline"), default=None)
        for r in rs:
            if r["group"] == "defaults" or (r["group"] == "baseline"
                                            and r["timestep"] == base_dt):
                txt = (f"defaults\n(derived dt = {r['timestep']:g} s)"
                       if r["group"] == "defaults"
                       else f"MuJoCo defaults\n(dt = {r['timestep']:g} s)")
                ax.annotate(txt, (_t(r), r["max_error_deg"]), xytext=(6, -2),
                            textcoords="offset points", fontsize=6.5, va="top")
        s = (summary or {}).get(case, {})
        notes = []
        if "speedup_same_error" in s and math.isfinite(s["speedup_same_error"]):
            notes.append(f"baseline's error reached {s['speedup_same_error']:.1f}x faster")
        if "defaults_on_front" in s:
            dom = s.get("dominating_defaults", [])
            if s["defaults_on_front"] or not dom:
                notes.append("defaults on the Pareto front")
            else:
                best = min(dom, key=lambda d: d["max_error_deg"])
                noise = "" if best["beyond_noise"] else " (times within noise)"
                notes.append(f"defaults dominated by\n{best['setting']}{noise}")
        if notes:
            ax.text(0.02, 0.02, "\n".join(notes), transform=ax.transAxes, ha="left",
                    va="bottom", fontsize=6.0)
        ax.grid(True, which="major", lw=0.3, alpha=0.5)
    handles, labels = [], []
    for ax in axes.ravel()[:len(cases)]:
        h, lab = ax.get_legend_handles_labels()
        for hh, ll in zip(h, lab, strict=True):
            if ll not in labels:
                handles.append(hh)
                labels.append(ll)
    nleg = math.ceil(len(labels) / 4)
    fig.legend(handles, labels, loc="lower center", ncol=min(4, len(labels)), frameon=False,
               bbox_to_anchor=(0.5, -0.02 - 0.045 * nleg))
    if run:
        m = run.get("machine", {})
        fig.text(0.5, -0.05 - 0.045 * nleg,
                 f"{m.get('cpu', '?')} x {m.get('cores', '?')}, MuJoCo {m.get('mujoco', '?')};"
                 f" {run.get('uptime_start', '')}", ha="center", va="top", fontsize=5.5,
                 color="#555555")
    fig.tight_layout()
    return fig


def _room(ax, rs: list[dict]) -> None:
    """At least a decade of time, and room under the lowest point for the panel's notes."""
    lo, hi = ax.get_xlim()
    if lo > 0 and hi / lo < 10.0:
        mid = math.sqrt(lo * hi)
        ax.set_xlim(mid / math.sqrt(10.0), mid * math.sqrt(10.0))
    e_min = min((r["max_error_deg"] for r in rs if r["max_error_deg"] > 0), default=None)
    if e_min is not None:
        lo, hi = ax.get_ylim()
        ax.set_ylim(min(lo, e_min / 6.0), hi)


def drawn_rows(fig) -> dict:
    """``{gid: (x, y)}`` of every row marker drawn by :func:`plot` (for checks)."""
    out = {}
    for ax in fig.axes:
        for coll in ax.collections:
            gid = coll.get_gid()
            if gid:
                x, y = coll.get_offsets()[0]
                out[gid] = (float(x), float(y))
    return out


def make(out_dir=None, *, data_dir=None, quick: bool = True) -> list[Path]:
    """Write the figure (PNG + PDF) and return the paths."""
    rows, summary, run = load_doc(data_dir, quick=quick)
    return style.save(plot(rows, summary, run=run), out_dir, STEM)


def main(argv=None) -> int:
    """Command line: ``[-o OUT] [--data DIR]``."""
    return style.figure_main(make, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
