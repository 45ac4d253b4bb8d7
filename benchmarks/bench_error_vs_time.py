"""Fold-angle error against run time: which simulation settings buy accuracy, at what cost.

For the two driven rigid-folding cases of ``analysis/driving.py`` (a degree-4 vertex lifted
by a servo; a 3 x 3 Miura-ori pushed by a servo) every setting of the sweep
(``analysis/error_vs_time.py``: timestep, integrator, solver, iterations and tolerance,
edge-constraint solref, face bending stiffness, mesh refinement, layout, and the seed
paper's per-face layout with MuJoCo 4's default options as the baseline) is simulated; the
largest fold-angle error against the rigid-folding theory at the same driving angle and
the CPU time of stepping are measured in the same run (median of ``--repeats`` runs, the
min-max range as error bars; unstable settings are rows and points too, at their time to
failure).  The large sheets of :mod:`origami.validate` (the corner-driven Miura-ori at
10 x 10 and 20 x 20 cells against ``rigid_fold_path``) add rows at a few settings each
(``analysis.error_vs_time.LARGE_SETTINGS``; ``--no-large`` skips them, ``--quick`` runs the
10 x 10 defaults only).  The package defaults are run without a timestep, so their point
is wherever :func:`origami.sim.build.derive_options` puts it on the tree that runs.  The
script prints the table, writes ``error_vs_time.{csv,md,json}`` and
``error_vs_time_summary.json`` (with the machine, ``uptime`` before and after, and the
run's CPU time), plots error against CPU time with the Pareto front
(``error_vs_time.{png,pdf}``, the drawing of ``paper_figs/fig_error_vs_time.py``), and
states which settings the package's defaults use, why, whether they are on the front (and
what dominates them and why that is not the default), and how much faster they reach the
baseline's error.

MuJoCo 4.0.1's defaults (``mujoco.MjModel.from_xml_string('<mujoco/>').opt``): timestep
0.002 s, integrator Euler, solver Newton, 100 iterations, tolerance 1e-8, solref
(0.02, 1) for every constraint (so also the flex edge equality).

Usage::

    python benchmarks/bench_error_vs_time.py --quick        # ~1-2 min CPU, small sweep
    nice -n 10 python benchmarks/bench_error_vs_time.py     # full (~15-20 min CPU)
    python benchmarks/bench_error_vs_time.py --no-large     # small cases only (~4 min)
    python benchmarks/bench_error_vs_time.py -o analysis/out   # the data figure (f) reads
    # the same run split over processes (rows are independent), then one output:
    python benchmarks/bench_error_vs_time.py --sections small --no-plot -o /tmp/p1
    python benchmarks/bench_error_vs_time.py --sections miura_10x10 --no-plot -o /tmp/p2
    python benchmarks/bench_error_vs_time.py --sections miura_20x20 --no-plot -o /tmp/p3
    python benchmarks/bench_error_vs_time.py --combine /tmp/p1 /tmp/p2 /tmp/p3
    # only the large-sheet runs an existing output lacks (absent rows; repeats short of 2),
    # then that output and the new runs as one, the repeats of a row pooled:
    python benchmarks/bench_error_vs_time.py --fill benchmarks/out --sections miura_20x20 \
        --large-repeats 2 -o /tmp/fill20
    python benchmarks/bench_error_vs_time.py --combine benchmarks/out /tmp/fill20 \
        --pool-repeats -o benchmarks/out
    # rows re-run in full on a changed tree (pooling refuses runs that disagree) replace
    # the old ones:
    python benchmarks/bench_error_vs_time.py --combine benchmarks/out /tmp/p3 --replace-rows
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis import error_vs_time as evt  # noqa: E402
from analysis.common import write_json, write_table  # noqa: E402
from analysis.driving import CASES, PACKAGE_DEFAULTS, driving_scene  # noqa: E402

OUT = Path(__file__).resolve().parent / "out"


def _fmt(x, spec=".3g") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return format(x, spec)


def print_table(rows: list[dict]) -> None:
    """Fixed-width table on stdout (time: median CPU time of stepping, then the min-max)."""
    head = f"{'case':11s} {'group':10s} {'setting':48s} {'dt':>7s} {'max err':>8s} " \
           f"{'rms err':>8s} {'strain':>8s} {'cpu s':>8s} {'range':>15s} {'n':>2s} {'P':1s}"
    print(head)
    print("-" * len(head))
    for r in rows:
        rng = f"{_fmt(r.get('time_min_s'), '.4f')}-{_fmt(r.get('time_max_s'), '.4f')}"
        print(f"{r['case']:11s} {r['group']:10s} {r['setting'][:48]:48s} "
              f"{_fmt(r['timestep'], 'g'):>7s} {_fmt(r['max_error_deg']):>8s} "
              f"{_fmt(r['rms_error_deg']):>8s} {_fmt(r['max_strain'], '.1e'):>8s} "
              f"{_fmt(r['time_s'], '.4f'):>8s} {rng:>15s} {r.get('repeats', 1):>2d} "
              f"{'*' if r.get('pareto') else ' '}"
              + ("" if r["stable"] else f"  UNSTABLE: {r['message'][:70]}"))


def _best(rows, case, group, **match):
    """The most accurate stable row of ``group`` matching ``s_<key> == value``."""
    rs = [r for r in rows if r["case"] == case and r["group"] == group and r["stable"]
          and all(r.get(f"s_{k}") == v for k, v in match.items())]
    return min(rs, key=lambda r: r["max_error_deg"]) if rs else None


def evidence(rows: list[dict], case: str) -> list[str]:
    """Measured reasons for the defaults, from the sweep rows of one case."""
    out = []
    d = next(r for r in rows if r["case"] == case and r["group"] == "defaults")
    bad = [r for r in rows if r["case"] == case and r["group"] == "integrator"
           and not r["stable"]]
    tot = [r for r in rows if r["case"] == case and r["group"] == "integrator"]
    if tot:
        out.append(f"explicit integrators (Euler, RK4): {len(bad)} of {len(tot)} runs unstable")
    for r in rows:
        if r["case"] == case and r["group"] == "edge" and r["s_edge_solref"] == "mujoco":
            out.append(f"edge solref (0.02, 1): {r['max_error_deg'] or float('nan'):.3g} deg "
                       f"vs {d['max_error_deg']:.3g} (strain {r['max_strain'] or 0:.1e} vs "
                       f"{d['max_strain']:.1e})")
    n = _best(rows, case, "solver", s_solver="Newton", s_integrator="discrete")
    if n:
        out.append(f"Newton: {n['max_error_deg']:.3g} deg in {n['time_s']:.3g} s vs CG "
                   f"{d['max_error_deg']:.3g} deg in {d['time_s']:.3g} s")
    pf = next((r for r in rows if r["case"] == case and r["group"] == "layout"
               and r["s_timestep"] is None and r["s_solver"] == "CG" and r["stable"]), None)
    if pf:
        out.append(f"per-face layout: {pf['max_error_deg']:.3g} deg in {pf['time_s']:.3g} s"
                   f" vs single {d['max_error_deg']:.3g} deg in {d['time_s']:.3g} s")
    f1 = next((r for r in rows if r["case"] == case and r["group"] == "face"
               and r["s_face_rigidity"] == 1.0 and r["stable"]), None)
    if f1:
        out.append(f"material default face_rigidity 1: {f1['max_error_deg']:.3g} deg "
                   "(the cases use 100)")
    return out


def _derived(case: str, summary: dict) -> str:
    """The defaults' step of ``case``: from ``derive_options`` on the tree that runs (the
    servo cases' scene), or as the validation run derived and recorded it (large sheets)."""
    from origami.sim.build import derive_options
    from origami.sim.scene import load_scene

    if case not in CASES:
        if "defaults" not in summary[case]:
            return "defaults not run in this part"
        return (f"timestep {summary[case]['defaults']['timestep']:g} s, derived by "
                "derive_options inside the validation run")
    o = derive_options(load_scene(driving_scene(case, PACKAGE_DEFAULTS)))
    tc = o["edge_solref"][0]
    return (f"derived timestep {o['timestep']:g} s ({o['reason']}), edge solref "
            f"({tc:g}, {o['edge_solref'][1]:g}) = {tc / o['timestep']:g} dt")


def defaults_text(summary: dict, rows: list[dict] | None = None) -> str:
    """What the defaults are, why, and the speed-up against the baseline (plain text)."""
    lines = ["Package defaults: layout 'single' (one flex, fold-edge bending zeroed), "
             "integrator 'discrete', solver CG, 100 iterations, tolerance 1e-8, timestep and "
             "edge solref derived from the scene (origami.sim.build.derive_options, "
             "evaluated when this ran).  Times: CPU time of stepping, median of the repeats."]
    for case in summary:
        try:
            lines.append(f"  {case}: {_derived(case, summary)}")
        except Exception as exc:  # noqa: BLE001 - reported, the rows hold the measured dt
            lines.append(f"  {case}: derive_options not evaluated here ({exc})")
    lines.append("Why: the discrete integrator integrates the faces' bending implicitly, so a "
                 "step set by the actuators is stable; the edge-constraint time constant sets "
                 "the edge strain, which dominates the fold-angle error; CG matches Newton's "
                 "error at a lower cost; the single flex matches the per-face layout.  "
                 "Measured here:")
    for case in summary:
        if case in CASES:
            for e in evidence(rows or [], case):
                lines.append(f"  {case}: {e}")
    for case, s in summary.items():
        if "defaults" not in s:
            continue
        d = s["defaults"]
        err = "unstable" if d["max_error_deg"] is None else f"{d['max_error_deg']:.3g} deg"
        lines.append(f"{case}: defaults {err} in {d['time_s']:.3g} s"
                     f" (dt {d['timestep']:g} s); on the Pareto front: "
                     f"{'yes' if s.get('defaults_on_front') else 'NO'}.")
        for dom in s.get("dominating_defaults", []):
            lines.append(f"  dominated by {dom['setting']}: {dom['max_error_deg']:.3g} deg in "
                         f"{dom['time_s']:.3g} s"
                         + ("" if dom["beyond_noise"] else " (time ranges overlap: within "
                            "the run-to-run noise)")
                         + f"; not the default because {dom['why_not_default']}")
        if s.get("unstable"):
            lines.append(f"  unstable: {', '.join(s['unstable'])}")
        if "baseline" in s:
            b = s["baseline"]
            note = "" if s["baseline_dt_0.002_stable"] else (
                " (MuJoCo's default 0.002 s is unstable; largest stable step of the sweep)")
            lines.append(f"  baseline {b['setting']}: {b['max_error_deg']:.3g} deg in "
                         f"{b['time_s']:.3g} s{note}; best error of the baseline at any "
                         f"timestep {s['baseline_best_error']:.3g} deg.")
            if "defaults_speedup" in s:
                lines.append(f"  defaults vs baseline: {s['defaults_speedup']:.2f}x the speed "
                             f"at {s['defaults_error_ratio']:.3g}x lower error.")
            if "speedup_same_error" in s:
                f = s["fastest_reaching_baseline_error"]
                lines.append(f"  baseline's error reached by {f['setting']} "
                             f"({f['max_error_deg']:.3g} deg) {s['speedup_same_error']:.2f}x "
                             "faster than the baseline.")
        elif any(r["case"] == case and r["group"] == "baseline" for r in rows or []):
            lines.append("  baseline: unstable at every timestep of the sweep.")
    return "\n".join(lines)


def _write(out: Path, rows, summary, text, api, run, *, quick, repeats, plot=True) -> list:
    paths = write_table(out, "error_vs_time", rows, evt.COLUMNS,
                        title=(f"Fold-angle error against CPU time of stepping "
                               f"({run['machine']['cpu']} x {run['machine']['cores']}; "
                               f"uptime at the start: {run['uptime_start']}; at the end: "
                               f"{run['uptime_end']})"))
    write_json(out / "error_vs_time_summary.json",
               {"quick": bool(quick), "repeats": repeats, "run": run,
                "summary": summary, "defaults_text": text, "api_crosscheck": api,
                "rows": rows})
    written = [paths["csv"], paths["md"], paths["json"], out / "error_vs_time_summary.json"]
    if plot:
        from paper_figs import fig_error_vs_time, style

        fig = fig_error_vs_time.plot(rows, summary, run=run)
        written += style.save(fig, out, "error_vs_time")
    return written


def repeat_times(row: dict) -> list[float]:
    """The CPU times of a row's repeats, where its columns determine them (one repeat: its
    time; two: the min and the max); a ValueError otherwise."""
    n = int(row.get("repeats") or 1)
    if n == 1:
        return [float(row["time_s"])]
    if n == 2:
        return [float(row["time_min_s"]), float(row["time_max_s"])]
    raise ValueError(f"row {(row['case'], row['setting'])} has {n} repeats: its times are not "
                     "all in the row (only median, min, max); pool rows of at most 2 repeats")


def pool_rows(a: dict, b: dict) -> dict:
    """One row from two runs of the same ``(case, setting)``: the repeats' CPU times pooled
    (median, min-max), wall time the median of the two rows' medians.  The runs must agree
    on the physics (same timestep, stability and fold-angle error to 1e-9 relative: the
    runs are deterministic), so rows of different trees are never pooled."""
    key = (a["case"], a["setting"])
    ea, eb = a.get("max_error_deg"), b.get("max_error_deg")
    same = (a.get("timestep") == b.get("timestep") and a["stable"] == b["stable"]
            and ((ea is None and eb is None) or (ea is not None and eb is not None
                                                 and math.isclose(ea, eb, rel_tol=1e-9))))
    if not same:
        raise ValueError(f"row {key}: the runs differ (timestep {a.get('timestep')} / "
                         f"{b.get('timestep')}, max error {ea} / {eb} deg): not the same "
                         "tree or settings; rerun the row in full instead of pooling")
    times = repeat_times(a) + repeat_times(b)
    out = dict(a)
    out.update(time_s=round(float(statistics.median(times)), 5),
               time_min_s=round(min(times), 5), time_max_s=round(max(times), 5),
               repeats=len(times),
               wall_time_s=round(float(statistics.median([a["wall_time_s"],
                                                          b["wall_time_s"]])), 5))
    return out


def pool_repeats(docs: list[dict]) -> list[dict]:
    """``--pool-repeats``: a ``(case, setting)`` present in several parts becomes one row
    (:func:`pool_rows`), kept in the first part that has it."""
    docs = [dict(d, rows=[dict(r) for r in d["rows"]]) for d in docs]
    first: dict = {}
    for i, d in enumerate(docs):
        keep = []
        for r in d["rows"]:
            key = (r["case"], r["setting"])
            if key in first:
                j, k = first[key]
                docs[j]["rows"][k] = pool_rows(docs[j]["rows"][k], r)
            else:
                first[key] = (i, len(keep))
                keep.append(r)
        d["rows"] = keep
    return docs


def replace_rows(docs: list[dict]) -> list[dict]:
    """``--replace-rows``: a ``(case, setting)`` present in several parts keeps only the row
    of the last part that has it (a row re-run on a changed tree replaces the old one)."""
    last = {}
    for i, d in enumerate(docs):
        for r in d["rows"]:
            last[(r["case"], r["setting"])] = i
    return [dict(d, rows=[r for r in d["rows"] if last[(r["case"], r["setting"])] == i])
            for i, d in enumerate(docs)]


def missing_plan(existing: dict, sections, repeats: int | None) -> list[tuple]:
    """``--fill``: the large-sheet runs missing from an existing output: ``(case, setting
    label, runs)`` for every setting of :data:`analysis.error_vs_time.LARGE_SETTINGS` in
    ``sections`` that has fewer repeats there than wanted (``repeats``, else the plan's
    own), an absent row counting as none."""
    have = {(r["case"], r["setting"]): int(r.get("repeats") or 1) for r in existing["rows"]
            if r.get("stable")}
    plan = []
    for bench in evt.LARGE_CASES:
        if bench not in sections:
            continue
        for _group, label, _st, n_rep in evt.LARGE_SETTINGS[bench]:
            want = n_rep if repeats is None else int(repeats)
            got = have.get((bench, label), 0)
            if got < want:
                plan.append((bench, label, want - got))
    return plan


def combine_main(dirs: list[str], out: Path, plot: bool = True, pool: bool = False,
                 replace: bool = False) -> int:
    """``--combine``: one output from the parts run in separate processes (``pool``: the
    same row in several parts is one row with their repeats pooled)."""
    from analysis.common import read_json

    docs = [read_json(Path(d) / "error_vs_time_summary.json") for d in dirs]
    if pool and replace:
        raise ValueError("--pool-repeats and --replace-rows exclude each other")
    if pool:
        docs = pool_repeats(docs)
    if replace:
        docs = replace_rows(docs)
    rows, summary = evt.combine(docs)
    print_table(rows)
    text = defaults_text(summary, rows)
    print("\n" + text)
    parts = [d["run"] for d in docs]
    run = {"machine": parts[0]["machine"], "uptime_start": parts[0]["uptime_start"],
           "uptime_end": evt.uptime(),  # at the combine; each part's own in "parts"
           "cpu_s": round(sum(p["cpu_s"] for p in parts), 1),
           "wall_s": round(max(p["wall_s"] for p in parts), 1),
           "command": "python benchmarks/bench_error_vs_time.py --combine " + " ".join(dirs)
                      + (" --pool-repeats" if pool else "")
                      + (" --replace-rows" if replace else ""),
           "parts": parts}
    api = [r for d in docs for r in d.get("api_crosscheck", [])]
    written = _write(out, rows, summary, text, api, run,
                     quick=any(d.get("quick") for d in docs),
                     repeats=max(d.get("repeats") or 0 for d in docs), plot=plot)
    print(f"\ncombined {len(docs)} parts ({run['cpu_s']:.0f} s CPU in all); wrote "
          f"{', '.join(str(p) for p in written)}")
    return 0


SECTIONS = ("small", *evt.LARGE_CASES)


def fill_main(args, out: Path) -> int:
    """``--fill DIR``: run the missing large-sheet runs (:func:`missing_plan`) into ``out``."""
    from analysis.common import read_json

    existing = read_json(Path(args.fill) / "error_vs_time_summary.json")
    sections = set(evt.LARGE_CASES if args.sections is None else args.sections)
    plan = missing_plan(existing, sections, args.large_repeats)
    if args.large_groups:
        plan = [p for p in plan if p[1] in args.large_groups or any(
            p[1] == lab and g in args.large_groups
            for g, lab, _s, _n in evt.LARGE_SETTINGS[p[0]])]
    t0, c0 = time.perf_counter(), time.process_time()
    before = evt.machine()
    print(f"machine: {before['cpu']} x {before['cores']}; uptime at the start: "
          f"{before['uptime']}", flush=True)
    print("missing runs: " + ("; ".join(f"{c} {lab} x{n}" for c, lab, n in plan) or "none"),
          flush=True)
    rows = []
    for case, label, n in plan:
        rows += evt.run_large(cases=[case], groups=[label], repeats=n, progress=True)
    evt._mark_pareto(rows)
    summary = evt.summarize(rows)
    print_table(rows)
    after = evt.uptime()
    cpu_s, wall_s = time.process_time() - c0, time.perf_counter() - t0
    run = {"machine": before, "uptime_start": before["uptime"], "uptime_end": after,
           "cpu_s": round(cpu_s, 1), "wall_s": round(wall_s, 1),
           "command": "python benchmarks/bench_error_vs_time.py " + " ".join(sys.argv[1:]),
           "filled_from": str(args.fill), "plan": [list(p) for p in plan]}
    written = _write(out, rows, summary, defaults_text(summary, rows), [], run, quick=False,
                     repeats=None, plot=False)
    print(f"uptime at the end: {after}; run {cpu_s:.0f} s CPU; wrote "
          f"{', '.join(str(p) for p in written)}")
    return 0



def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sweep (~1-2 min CPU)")
    ap.add_argument("-o", "--out", default=str(OUT), help="output directory")
    ap.add_argument("--repeats", type=int, default=None,
                    help="repeats per setting of the small cases: median, min-max error "
                         "bars (3 quick, 5 full)")
    ap.add_argument("--cases", nargs="*", choices=list(CASES), default=None)
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument("--no-large", action="store_true",
                    help="skip the 10x10 / 20x20 corner-driven Miura rows")
    ap.add_argument("--sections", nargs="+", choices=SECTIONS, default=None,
                    help="run only these parts (small: the servo cases and the cross-check;"
                         " a large case: its rows), e.g. to run the parts in parallel and "
                         "--combine them")
    ap.add_argument("--large-groups", nargs="+", default=None,
                    help="only these setting groups of the large cases (defaults, face, "
                         "timestep)")
    ap.add_argument("--large-repeats", type=int, default=None,
                    help="repeats of every large setting (default: LARGE_SETTINGS' own)")
    ap.add_argument("--combine", nargs="+", metavar="DIR", default=None,
                    help="write one output into -o from the parts' output directories")
    ap.add_argument("--pool-repeats", action="store_true",
                    help="with --combine: a row in several parts becomes one row with the "
                         "repeats pooled (the runs must agree on timestep and error)")
    ap.add_argument("--replace-rows", action="store_true",
                    help="with --combine: a row in several parts keeps the last part's run "
                         "(rows re-run on a changed tree replace the old ones)")
    ap.add_argument("--fill", metavar="DIR", default=None,
                    help="run only the large-sheet runs missing from DIR's output (absent "
                         "rows, and repeats short of --large-repeats or the plan's own), "
                         "for the large cases of --sections; then --combine DIR and this "
                         "output with --pool-repeats")
    ap.add_argument("--no-api", action="store_true",
                    help="skip the cross-check with origami.validate's spring-driven cases")
    args = ap.parse_args(argv)
    out = Path(args.out)
    if args.combine:
        return combine_main(args.combine, out, plot=not args.no_plot, pool=args.pool_repeats,
                            replace=args.replace_rows)
    if args.fill:
        return fill_main(args, out)
    sections = set(SECTIONS if args.sections is None else args.sections)
    if args.no_large:
        sections -= set(evt.LARGE_CASES)
    t0, c0 = time.perf_counter(), time.process_time()
    before = evt.machine()
    print(f"machine: {before['cpu']} x {before['cores']} ({before['host']}); "
          f"uptime at the start: {before['uptime']}", flush=True)
    repeats = args.repeats if args.repeats is not None else (3 if args.quick else 5)
    rows = []
    if "small" in sections:
        rows += evt.run_sweep(args.quick, cases=args.cases, repeats=repeats, progress=True)
    large = [c for c in evt.LARGE_CASES if c in sections]
    if large:
        rows += evt.run_large(args.quick, cases=None if args.sections is None else large,
                              groups=args.large_groups, repeats=args.large_repeats,
                              progress=True)
    evt._mark_pareto(rows)
    summary = evt.summarize(rows)
    print_table(rows)
    print()
    text = defaults_text(summary, rows)
    print(text)
    api = [] if args.no_api or "small" not in sections else evt.api_crosscheck()
    if api:
        print("\nCross-check with origami.validate (folds driven by spring rest angles):")
        for r in api:
            err = _fmt(r.get("max_error_deg"))
            print(f"  {r['case']:20s} {r['setting']:40s} max err {err:>8s} deg, strain "
                  f"{_fmt(r.get('max_strain'), '.2e')}"
                  + (f"  FAILED: {r['error'][:60]}" if r.get("error") else ""))
    after = evt.uptime()
    cpu_s, wall_s = time.process_time() - c0, time.perf_counter() - t0
    print(f"uptime at the end: {after}; run {cpu_s:.0f} s CPU, {wall_s:.0f} s wall")
    run = {"machine": before, "uptime_start": before["uptime"], "uptime_end": after,
           "cpu_s": round(cpu_s, 1), "wall_s": round(wall_s, 1),
           "command": "python benchmarks/bench_error_vs_time.py "
                      + " ".join(sys.argv[1:] if argv is None else argv)}
    written = _write(out, rows, summary, text, api, run, quick=args.quick, repeats=repeats,
                     plot=not args.no_plot)
    print(f"\nwrote {', '.join(str(p) for p in written)} ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
