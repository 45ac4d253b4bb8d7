"""Fold-angle error against run time over simulation settings (data for the Pareto figure).

For each driven case of :mod:`analysis.driving` and each :class:`~analysis.driving.Settings`
of the sweep (one factor at a time around the package's defaults: timestep, integrator,
solver, iterations, tolerance, edge-constraint ``solref``, face bending stiffness, mesh
refinement, layout; plus the seed paper's layout with MuJoCo's default options at several
timesteps) the case is simulated, the fold-angle error against theory and the CPU time of
stepping are measured in the same process over ``repeats`` runs (median, with the min-max
range as error bars; unstable runs are rows too, at the time they failed; the wall time is
kept beside it), and the rows are
written to ``error_vs_time.{csv,md,json}`` with the Pareto front and a summary (what the
defaults cost, whether they are on the front and which settings dominate them, and how much
faster they reach the baseline's error).

Large sheets (:func:`run_large`): the corner-driven Miura-ori of :mod:`origami.validate`
at 10 x 10 and 20 x 20 cells (spring drive, against ``rigid_fold_path``), a few settings
each (:data:`LARGE_SETTINGS`), CPU time of stepping from the case's own clock.  The
package defaults are run without a timestep everywhere, so their point is where
:func:`origami.sim.build.derive_options` puts it on the tree that runs.

Run ``python analysis/error_vs_time.py [--quick] [--no-large] [-o DIR]`` (the benchmark
``benchmarks/bench_error_vs_time.py`` adds printing, the cross-check and the plot).

>>> pareto_front([1.0, 2.0, 3.0], [0.5, 0.1, 0.3])
[0, 1]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from analysis.common import OUT_DIR, write_json, write_table  # noqa: E402
from analysis.driving import (  # noqa: E402
    BENCH_CASES,
    CASES,
    MUJOCO_DEFAULTS,
    PACKAGE_DEFAULTS,
    Settings,
    run_driving,
)

__all__ = ["API_CASES", "COLUMNS", "LARGE_CASES", "LARGE_SETTINGS", "NOT_DEFAULT_BECAUSE",
           "TIME_KEYS", "api_crosscheck", "combine", "machine", "main", "timed_row",
           "pareto_front", "run_large", "run_sweep", "summarize", "sweep_settings",
           "uptime"]

#: Table columns written to CSV/markdown.
COLUMNS = ("case", "setting", "group", "stable", "max_error_deg", "rms_error_deg", "max_strain",
           "time_s", "time_min_s", "time_max_s", "repeats", "wall_time_s", "compile_time_s",
           "steps", "timestep", "pareto", "message")
#: The time axis of the rows: ``time_s`` is the median CPU time (``time.process_time``) of
#: stepping over the repeats, ``time_min_s``/``time_max_s`` its range (the error bars);
#: ``wall_time_s`` is the median wall time of the same stepping (inflated by the load).
TIME_KEYS = ("time_s", "time_min_s", "time_max_s")
#: Large-sheet cases of :mod:`origami.validate` (benchmark case name -> validation case).
LARGE_CASES = {"miura_10x10": "miura_corner_10x10", "miura_20x20": "miura_corner_20x20"}
#: Per large case: ``(group, label, validate settings, repeats)`` of its rows.  The
#: defaults carry no timestep: :func:`origami.sim.build.derive_options` picks it when the
#: case runs, so a change of the package's default step moves that point on a re-run.
#: Repeats give the time's spread (the short runs of the small cases need them most); a
#: 20 x 20 run steps for minutes of CPU, so it runs once.
LARGE_SETTINGS = {
    "miura_10x10": (
        ("defaults", "package defaults", {}, 2),
        ("face", "face_rigidity 1000", {"face_rigidity": 1000.0}, 2),
        ("timestep", "dt=0.001", {"timestep": 1e-3}, 2),
        ("timestep", "dt=0.002", {"timestep": 2e-3}, 2),
        ("timestep", "dt=0.005", {"timestep": 5e-3}, 2),
        ("timestep", "dt=0.01", {"timestep": 1e-2}, 2),
    ),
    "miura_20x20": (
        ("defaults", "package defaults", {}, 1),
        ("face", "face_rigidity 1000", {"face_rigidity": 1000.0}, 1),
        ("timestep", "dt=0.002", {"timestep": 2e-3}, 1),
    ),
}


def sweep_settings(quick: bool = False) -> list[tuple[str, Settings]]:
    """``(group, Settings)`` pairs of the sweep.

    Groups: ``defaults``, ``baseline`` (seed layout + MuJoCo defaults at several timesteps),
    ``timestep``, ``integrator``, ``solver``, ``iterations``, ``edge``, ``face``, ``mesh``,
    ``layout``.

    >>> [g for g, _ in sweep_settings(quick=True)][:2]
    ['defaults', 'baseline']
    """
    d = PACKAGE_DEFAULTS
    rep = dataclasses.replace
    out: list[tuple[str, Settings]] = [("defaults", d)]
    base_dts = (2e-3, 1e-3, 5e-4, 2e-4) if not quick else (2e-3, 5e-4, 2e-4)
    for dt in base_dts:
        out.append(("baseline", rep(MUJOCO_DEFAULTS, timestep=dt,
                                    name=f"seed layout + MuJoCo defaults dt={dt:g}")))
    dts = (2e-4, 5e-4, 2e-3, 5e-3, 1e-2, 2e-2) if not quick else (2e-3, 5e-3, 1e-2)
    out += [("timestep", rep(d, timestep=dt, name="")) for dt in dts]
    eul = (1e-3, 5e-4, 2e-4) if not quick else (5e-4,)
    out += [("integrator", rep(d, integrator="euler", timestep=dt, name="")) for dt in eul]
    out.append(("integrator", rep(d, integrator="rk4", name="")))
    out.append(("solver", rep(d, solver="Newton", name="")))
    if not quick:
        out.append(("solver", rep(d, solver="PGS", name="")))
        out.append(("solver", rep(d, solver="PGS", integrator="euler", timestep=5e-4,
                                  name="")))
        out += [("iterations", rep(d, iterations=it, name="")) for it in (5, 20)]
        out += [("iterations", rep(d, tolerance=tol, name="")) for tol in (1e-4, 1e-6)]
    refs = (0.25, 1.0, 2.0, 5.0, 20.0, "mujoco") if not quick else (2.0, "mujoco")
    out += [("edge", rep(d, edge_solref=r, name="")) for r in refs]
    faces = (1.0, 10.0, 1000.0) if not quick else (1.0,)
    out += [("face", rep(d, face_rigidity=f, name="")) for f in faces]
    out += [("mesh", rep(d, refine=k, name="")) for k in ((1, 2) if not quick else (1,))]
    out.append(("layout", rep(d, layout="per_face", name="")))
    if not quick:
        out.append(("layout", rep(d, layout="per_face", timestep=5e-3, name="")))
        out.append(("layout", rep(d, layout="per_face", solver="Newton", name="")))
    return out


def pareto_front(times, errors) -> list[int]:
    """Indices of the non-dominated points (no other point is both faster and more accurate),
    sorted by time; NaN points never belong.

    >>> pareto_front([1, 1, 2, 4], [3, 2, 2, 1])
    [1, 3]
    """
    t = np.asarray(times, dtype=float)
    e = np.asarray(errors, dtype=float)
    ok = np.flatnonzero(np.isfinite(t) & np.isfinite(e))
    order = ok[np.lexsort((e[ok], t[ok]))]
    front, best = [], math.inf
    for i in order:
        if e[i] < best:
            front.append(int(i))
            best = e[i]
    return front


def timed_row(runs: list) -> dict:
    """One row from repeated runs of one setting: the median CPU time of stepping with its
    min-max range (stable runs only, unless none was stable), and the median wall time."""
    ok = [r for r in runs if r.stable]
    use = ok or runs
    cpus = sorted(r.cpu_time_s for r in use)
    row = use[len(use) // 2].row() if ok else runs[-1].row()
    row.pop("cpu_time_s", None)
    row["time_s"] = round(float(np.median(cpus)), 5)
    row["time_min_s"] = round(float(cpus[0]), 5)
    row["time_max_s"] = round(float(cpus[-1]), 5)
    row["wall_time_s"] = round(float(np.median([r.wall_time_s for r in use])), 5)
    row["repeats"] = len(use)
    return row


def _mark_pareto(rows: list[dict]) -> None:
    for case in sorted({r["case"] for r in rows}):
        idx = [i for i, r in enumerate(rows) if r["case"] == case]
        t = [rows[i]["time_s"] if rows[i]["stable"] else math.nan for i in idx]
        e = [rows[i]["max_error_deg"] if rows[i]["stable"] else math.nan for i in idx]
        e = [math.nan if x is None else x for x in e]
        front = {idx[j] for j in pareto_front(t, e)}
        for i in idx:
            rows[i]["pareto"] = i in front


def run_sweep(quick: bool = False, *, cases=None, repeats: int | None = None,
              duration: float = 1.0, progress: bool = False) -> list[dict]:
    """Run every setting on every case; one row per setting (median CPU time of stepping
    over ``repeats`` runs, ``time_s``, with ``time_min_s``/``time_max_s``; an unstable
    setting is a row with ``stable = False`` and its time to failure)."""
    cases = list(BENCH_CASES) if cases is None else list(cases)
    repeats = (1 if quick else 3) if repeats is None else int(repeats)
    rows = []
    settings = sweep_settings(quick)
    for case in cases:
        for k, (group, s) in enumerate(settings):
            runs = []
            for _ in range(max(1, repeats)):
                r = run_driving(case, s, duration=duration)
                runs.append(r)
                if not r.stable:
                    break
            row = timed_row(runs)
            row["group"] = group
            rows.append(row)
            if progress:
                print(f"[{case} {k + 1}/{len(settings)}] {row['setting']}: "
                      f"err {row['max_error_deg']} deg, {row['time_s']:.3f} s CPU",
                      file=sys.stderr, flush=True)
    _mark_pareto(rows)
    return rows


def run_large(quick: bool = False, *, repeats: int | None = None, cases=None,
              groups=None, progress: bool = False) -> list[dict]:
    """Rows of the corner-driven large Miura-ori cases (:data:`LARGE_CASES`).

    ``quick``: the 10 x 10 sheet at the defaults only, once.  Time is the CPU time of
    stepping (``extra["step_cpu_s"]``: on a loaded machine the wall clock of a minutes-long
    run measures the load), median over the repeats of :data:`LARGE_SETTINGS` (or
    ``repeats``); an unstable setting stops repeating at its first failure.  ``cases``
    (benchmark names) and ``groups`` (setting groups or labels) select a part of the plan, so that
    the plan can run in several processes (rows are independent; ``combine`` them).
    """
    from origami.validate.cases import run_case

    rows = []
    sel = (["miura_10x10"] if quick else list(LARGE_CASES)) if cases is None else list(cases)
    for bench in sel:
        vcase = LARGE_CASES[bench]
        plan = LARGE_SETTINGS[bench][:1] if quick else LARGE_SETTINGS[bench]
        plan = [p for p in plan if groups is None or p[0] in groups or p[1] in groups]
        for group, label, st, n_rep in plan:
            n_rep = 1 if quick else (n_rep if repeats is None else int(repeats))
            cpus, walls, res = [], [], None
            for _ in range(max(1, n_rep)):
                res = run_case(vcase, settings=st)
                cpus.append(float(res.extra.get("step_cpu_s", math.nan)))
                walls.append(float(res.wall_time_s))
                if res.error:
                    break
            stable = res.error is None and res.max_error_deg is not None
            rows.append({
                "case": bench, "setting": label, "group": group, "stable": stable,
                "max_error_deg": res.max_error_deg, "rms_error_deg": res.rms_error_deg,
                "max_strain": res.max_strain, "time_s": round(float(np.median(cpus)), 5),
                "time_min_s": round(min(cpus), 5), "time_max_s": round(max(cpus), 5),
                "wall_time_s": round(float(np.median(walls)), 5),
                "repeats": len(cpus), "compile_time_s": None, "steps": res.steps,
                "timestep": res.extra.get("timestep"), "message": res.error or "",
                "passed": res.passed, "uncompared": res.extra.get("uncompared"),
                "driving_range_deg": res.extra.get("driving_range_deg"),
                "validate_case": vcase, "s_validate_settings": st})
            if progress:
                print(f"[{bench}] {label}: err {res.max_error_deg} deg, "
                      f"{rows[-1]['time_s']:.2f} s CPU", file=sys.stderr, flush=True)
    _mark_pareto(rows)
    return rows


def _dominating(rows: list[dict], ref: dict) -> list[dict]:
    """Stable rows with a lower error than ``ref`` at no more time; ``beyond_noise`` when
    even their slowest repeat is faster than ``ref``'s fastest."""
    if not ref["stable"] or ref["max_error_deg"] is None:
        return []
    out = []
    for r in rows:
        if (r is ref or not r["stable"] or r["max_error_deg"] is None
                or r["max_error_deg"] >= ref["max_error_deg"]
                or r["time_s"] > ref["time_s"]):
            continue
        out.append({"setting": r["setting"], "max_error_deg": r["max_error_deg"],
                    "time_s": r["time_s"],
                    "beyond_noise": bool(r.get("time_max_s", r["time_s"])
                                         < ref.get("time_min_s", ref["time_s"]))})
    return out


#: Why a dominating setting is not the package's default, by the dominating row's group
#: (the summary quotes it next to the measured numbers).
NOT_DEFAULT_BECAUSE = {
    "face": "face_rigidity is the sheet's material (face bending stiffness relative to the "
            "card's), not a solver option: stiffer faces fold closer to rigid origami, but "
            "the package simulates the material the scene states",
    "timestep": "the default step is derived per scene (derive_options) to hold on every "
                "scene; a fixed step tuned on this case is not safe on others",
    "edge": "a softer or stiffer edge constraint than the derived 0.5 dt time constant",
    "iterations": "fewer solver iterations or a looser tolerance: cheaper here, but the "
                  "solver stops before convergence on stiffer scenes",
    "solver": "another constraint solver",
    "integrator": "an explicit integrator, unstable at the derived step on stiff scenes",
    "mesh": "a refined mesh: more vertices to step on every scene",
    "layout": "one flex per face (the seed paper's layout): issue 11 (item 7) measured "
              "it 2.3-2.6x slower than the single flex on large sheets",
}


def summarize(rows: list[dict]) -> dict:
    """Per case: the defaults, the baseline, and how much faster the defaults reach its error.

    ``baseline`` is the seed layout with MuJoCo's defaults at dt = 0.002 s, or, when that is
    unstable, at the largest stable timestep of the baseline group.  ``speedup_same_error`` is
    the baseline's CPU time over that of the fastest package-layout run (defaults with only
    the timestep changed) whose error is at most the baseline's; ``baseline_best_error`` is
    the smallest error the baseline group reaches at any timestep.  ``defaults_on_front``
    says whether the defaults are on the Pareto front; ``dominating_defaults`` lists the
    settings that are both more accurate and no slower (median times), with
    ``beyond_noise`` when their time ranges do not overlap; ``unstable`` the settings that
    failed.  Cases without a baseline group (the large sheets) get the defaults' entries
    only.
    """
    out = {}
    for case in sorted({r["case"] for r in rows}):
        rs = [r for r in rows if r["case"] == case]
        dflt = next((r for r in rs if r["group"] == "defaults"), None)
        if dflt is None:  # a part of a split run without the defaults: rows only
            out[case] = {"pareto": [r["setting"] for r in sorted(
                (r for r in rs if r.get("pareto")), key=lambda r: r["time_s"])],
                "unstable": [r["setting"] for r in rs if not r["stable"]]}
            continue
        base_all = [r for r in rs if r["group"] == "baseline"]
        base_ok = [r for r in base_all if r["stable"]]
        base = next((r for r in base_all if r["stable"] and r["timestep"] == 2e-3), None)
        if base is None and base_ok:
            base = max(base_ok, key=lambda r: r["timestep"])
        fam = [dflt] + [r for r in rs if r["group"] == "timestep" and r["stable"]]
        entry = {
            "defaults": {k: dflt[k] for k in ("setting", "max_error_deg", "rms_error_deg",
                                              "time_s", "timestep", "max_strain")},
            "baseline_dt_0.002_stable": any(r["stable"] and r["timestep"] == 2e-3
                                            for r in base_all),
            "baseline_unstable": [r["setting"] for r in base_all if not r["stable"]],
        }
        if base is not None:
            entry["baseline"] = {k: base[k] for k in ("setting", "max_error_deg",
                                                      "rms_error_deg", "time_s",
                                                      "timestep", "max_strain")}
            entry["baseline_best_error"] = min(r["max_error_deg"] for r in base_ok)
            reach = [r for r in fam if r["stable"]
                     and r["max_error_deg"] <= base["max_error_deg"]]
            if reach:
                fast = min(reach, key=lambda r: r["time_s"])
                entry["fastest_reaching_baseline_error"] = {
                    k: fast[k] for k in ("setting", "max_error_deg", "time_s", "timestep")}
                entry["speedup_same_error"] = base["time_s"] / fast["time_s"]
            if dflt["stable"]:
                entry["defaults_speedup"] = base["time_s"] / dflt["time_s"]
                entry["defaults_error_ratio"] = (base["max_error_deg"] / dflt["max_error_deg"]
                                                 if dflt["max_error_deg"] else math.inf)
        entry["pareto"] = [r["setting"] for r in sorted(
            (r for r in rs if r.get("pareto")), key=lambda r: r["time_s"])]
        entry["defaults_on_front"] = bool(dflt.get("pareto"))
        entry["dominating_defaults"] = _dominating(rs, dflt)
        groups = {r["setting"]: r["group"] for r in rs}
        for dom in entry["dominating_defaults"]:
            dom["group"] = groups[dom["setting"]]
            dom["why_not_default"] = NOT_DEFAULT_BECAUSE.get(dom["group"], dom["group"])
        entry["unstable"] = [r["setting"] for r in rs if not r["stable"]]
        out[case] = entry
    return out


#: Cases of :mod:`origami.validate` used by :func:`api_crosscheck`.
API_CASES = ("degree4_flat_b0", "degree4_generic_b1")


def api_crosscheck(cases=API_CASES) -> list[dict]:
    """The defaults-against-baseline comparison repeated with :mod:`origami.validate`.

    Its cases drive the folds by ramping spring rest angles (no servo), so the comparison
    does not depend on how the sheet is driven.  Returns rows ``case, setting,
    max_error_deg, max_strain, steps`` (wall times there include theory and soft modes, so
    they are not compared); empty when :mod:`origami.validate.cases` is unavailable.
    """
    try:
        from origami.validate.cases import run_case
    except ImportError:
        return []
    variants = {
        "package defaults": {},
        "seed layout + MuJoCo defaults": {"layout": "per_face", "integrator": "euler",
                                          "solver": "Newton", "timestep": 2e-3,
                                          "edge_solref": (0.02, 1.0)},
        "seed layout + MuJoCo defaults, dt 5e-4": {"layout": "per_face", "integrator": "euler",
                                                   "solver": "Newton", "timestep": 5e-4,
                                                   "edge_solref": (0.02, 1.0)},
    }
    rows = []
    for case in cases:
        for label, st in variants.items():
            try:
                r = run_case(case, settings=st)
                rows.append({"case": case, "setting": label,
                             "max_error_deg": r.max_error_deg, "max_strain": r.max_strain,
                             "steps": r.steps, "passed": r.passed, "error": r.error})
            except Exception as exc:  # noqa: BLE001 - reported, not hidden
                rows.append({"case": case, "setting": label, "error": f"{exc}"})
    return rows


def combine(docs: list[dict]) -> tuple[list[dict], dict]:
    """Rows and summary of several parts of one sweep (the ``error_vs_time_summary.json``
    documents of runs that each ran some cases or settings): rows concatenated, the Pareto
    front marked again over the union, the summary recomputed.  A ``(case, setting)``
    present in two parts is an error (the parts must not overlap)."""
    rows, seen = [], set()
    for d in docs:
        for r in d["rows"]:
            key = (r["case"], r["setting"])
            if key in seen:
                raise ValueError(f"row {key} is in two of the combined parts")
            seen.add(key)
            rows.append(dict(r))
    _mark_pareto(rows)
    return rows, summarize(rows)


def uptime() -> str:
    """``uptime``'s line (the load next to the numbers), or the load average alone."""
    import os
    import subprocess

    try:
        return subprocess.run(["uptime"], capture_output=True, text=True,
                              timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "load average: " + " ".join(f"{x:.2f}" for x in os.getloadavg())


def machine() -> dict:
    """The machine the numbers come from: host, CPU model, cores, Python, MuJoCo, uptime."""
    import os
    import platform

    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh
                        if ln.startswith("model name")), cpu)
    except OSError:
        pass
    try:
        import mujoco

        mj = mujoco.__version__
    except ImportError:  # pragma: no cover - the sweep needs it anyway
        mj = None
    return {"host": platform.node(), "platform": platform.platform(), "cpu": cpu,
            "cores": os.cpu_count(), "python": platform.python_version(), "mujoco": mj,
            "uptime": uptime()}


def main(argv=None) -> int:
    """Command line: run the sweep (and, unless ``--quick`` or ``--no-large``, the large
    sheets) and write ``error_vs_time.*`` into ``-o`` (analysis/out), with the machine and
    ``uptime`` of the run."""
    import time

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sweep, one repeat (~1 min)")
    ap.add_argument("-o", "--out", default=str(OUT_DIR), help="output directory")
    ap.add_argument("--cases", nargs="*", choices=list(CASES), default=None)
    ap.add_argument("--repeats", type=int, default=None)
    ap.add_argument("--no-large", action="store_true",
                    help="skip the 10x10 / 20x20 corner-driven Miura rows (~12 min CPU)")
    args = ap.parse_args(argv)
    t0, c0 = time.perf_counter(), time.process_time()
    before = machine()
    rows = run_sweep(args.quick, cases=args.cases, repeats=args.repeats, progress=True)
    if not (args.quick or args.no_large):
        rows += run_large(progress=True)
    summary = summarize(rows)
    run = {"machine": before, "uptime_start": before["uptime"], "uptime_end": uptime(),
           "cpu_s": round(time.process_time() - c0, 1),
           "wall_s": round(time.perf_counter() - t0, 1),
           "command": "python analysis/error_vs_time.py " + " ".join(
               sys.argv[1:] if argv is None else argv)}
    paths = write_table(args.out, "error_vs_time", rows, COLUMNS,
                        title=f"Fold-angle error against CPU time of stepping ({before['cpu']}"
                              f" x {before['cores']}; uptime at the start: "
                              f"{before['uptime']}; at the end: {run['uptime_end']})")
    write_json(Path(args.out) / "error_vs_time_summary.json",
               {"quick": bool(args.quick), "run": run, "summary": summary, "rows": rows})
    print(f"wrote {paths['csv']} and {Path(args.out) / 'error_vs_time_summary.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
