"""Isometry counts vs size: certified sparse paths against dense SVD and pyrigi.

Times are CPU seconds of the worker process (``time.process_time``, all its threads), the
wall time is kept as ``wall`` in the JSON: on a shared machine wall time measures the load.

Every measurement runs in its own subprocess so that the peak resident memory
(``resource.getrusage(...).ru_maxrss``, which also sees CHOLMOD's C allocations) and the
Python-level peak (``tracemalloc``) belong to that case alone.  Sheets are
``origami.pattern.library.triangulated_grid`` patterns: *generic* with z noise of standard
deviation 0.3 cells, *flat* with none; and Miura-ori sheets ``miura_ori(m=n, n=n)``:
*miura-folded* (fold angle 40 deg) and *miura-flat*.  Methods:

``auto``      :func:`origami.kinematics.rigidity.isometry_count` as users call it
``sparse``    the certified sparse path only (CHOLMOD if installed, else SuperLU)
``superlu``   the certified sparse path forced onto the pure-SciPy SuperLU backend
``build``     building the rigidity matrix only (the floor)
``dense``     ``numpy.linalg.matrix_rank`` of the dense rigidity matrix (reference)
``pyrigi``    ``pyrigi.Framework.rigidity_matrix_rank(numerical=True)`` (if installed)
``panels``    the rigid-panel count (quads kept planar; Miura rows only)
``dof``       the whole :func:`origami.kinematics.counting.dof_report` (both counts and the
              theory; Miura rows only)

Every count is checked against the counting theory (``V_b + 3`` generic, ``V + 3`` flat;
Miura triangulated ``V_b + 3`` folded, ``V + 3`` flat) and the rigid-panel counts against
``7`` folded (six rigid motions and the one mechanism) and ``2n + 4`` flat (3 in-plane
motions and ``2n + 1`` piecewise-affine vertical fields, checked against dense SVD for
n = 2..7).  Same-run ratios: panels / auto and the folded / flat time at the largest size.
Growth exponents are log-log slopes between consecutive sizes.  Run::

    python benchmarks/bench_rigidity.py --quick      # up to 10^4 vertices, ~1 minute
    python benchmarks/bench_rigidity.py              # up to 10^5 vertices
    python benchmarks/bench_rigidity.py --json out.json

Named rows (the issue-12 targets, a few minutes), each in its own process, CPU seconds after
a warm-up call (imports excluded), optionally interleaved with a frozen earlier tree::

    python benchmarks/bench_rigidity.py --rows all --repeats 2 --before /work/wt/before
    python benchmarks/bench_rigidity.py --rows grid-1e4,miura-1e5-folded

writes ``benchmarks/out/bench_rigidity_rows.json`` (``--json`` to change).  Rows:
``grid-1e4`` / ``grid-1e5`` (the perturbed triangulated grid, heights 0.05 x spacing, seed
7, 10,201 / 100,489 vertices: :func:`~origami.kinematics.counting.pattern_isometry_count`
from the pattern), ``miura-1e4-folded`` / ``miura-1e4-flat`` / ``miura-1e5-folded`` (whole
:func:`~origami.kinematics.counting.dof_report` of ``miura_ori`` with 99 / 315 cells, fold
angle 40 deg or flat).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: Largest V each method is run at (quick mode, full mode).
LIMITS = {
    "build": (10**4 + 500, 10**5 + 1000),
    "auto": (10**4 + 500, 10**5 + 1000),
    "sparse": (10**4 + 500, 10**5 + 1000),
    "superlu": (10**4 + 500, 10**5 + 1000),
    "panels": (10**4 + 500, 10**5 + 1000),
    "dof": (10**4 + 500, 10**5 + 1000),
    "dense": (300, 1100),
    "pyrigi": (100, 300),
}


MIURA_KINDS = ("miura-folded", "miura-flat")
#: The shared real patterns: $ORIGAMI_PATTERNS, else ``<repo>/../shared/patterns`` (the tests'
#: convention), else one level further up (a worktree under ``wt/``).
PATTERNS = os.environ.get("ORIGAMI_PATTERNS") or next(
    (p for p in (os.path.join(ROOT, "..", "shared", "patterns"),
                 os.path.join(ROOT, "..", "..", "shared", "patterns")) if os.path.isdir(p)),
    os.path.join(ROOT, "..", "shared", "patterns"))


def _maze_files() -> list[str]:
    """Folded-maze FOLD files among the shared patterns (none may be present)."""
    if not os.path.isdir(PATTERNS):
        return []
    return sorted(os.path.join(PATTERNS, f) for f in os.listdir(PATTERNS)
                  if "maze" in f.lower() and f.lower().endswith(".fold"))


def _sheet(cells: int, kind: str):
    from origami.pattern import library

    if kind.startswith("file:"):
        from origami.kinematics.counting import sheet_bars
        from origami.pattern.cli import load_pattern

        cp = load_pattern(kind[5:])
        x, _t, bars, polys = sheet_bars(cp)
        return x, bars, 0, polys, cp

    if kind in MIURA_KINDS:
        from origami.kinematics.counting import sheet_bars

        fold = 40.0 if kind == "miura-folded" else 0.0
        cp = library.miura_ori(m=cells, n=cells, fold_angle=fold) if fold else (
            library.miura_ori(m=cells, n=cells))
        x, _t, bars, polys = sheet_bars(cp)
        return x, bars, 4 * cells, polys, cp
    noise = 0.3 if kind == "generic" else 0.0
    cp = library.triangulated_grid(cells, noise=noise, seed=1)
    return cp.vertices_coords, cp.edges_vertices, 4 * cells, None, cp


def _expected(kind: str, method: str, nv: int, vb: int, cells: int) -> int:
    if method == "panels":
        return 7 if kind == "miura-folded" else 2 * cells + 4
    return vb + 3 if kind in ("generic", "miura-folded") else nv + 3


def worker(method: str, cells: int, kind: str) -> dict:
    """Run one case in this process; return timings, count and memory."""
    import resource
    import tracemalloc

    import numpy as np

    x, e, vb, polys, cp = _sheet(cells, kind)
    nv = len(x)
    expected = _expected(kind, method, nv, vb, cells)
    from origami.kinematics.counting import dof_report
    from origami.kinematics.rigidity import isometry_count, rigidity_matrix

    f = None
    if method == "pyrigi":
        import networkx as nx
        from pyrigi import Framework, Graph

        g = Graph(nx.Graph([tuple(map(int, p)) for p in e]))
        f = Framework(g, {i: [float(c) for c in x[i]] for i in range(nv)})
    base_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    tracemalloc.start()
    t0 = time.perf_counter()
    c0 = time.process_time()
    count = None
    if method == "build":
        rigidity_matrix(x, e, normalize=True)
    elif method in ("auto", "sparse", "superlu"):
        kw = {"method": "auto" if method == "auto" else "sparse"}
        if method == "superlu":
            kw["backend"] = "superlu"
        count = isometry_count(x, e, **kw).count
    elif method == "panels":
        count = isometry_count(x, e, planar_groups=polys).count
    elif method == "dof" and kind.startswith("file:"):
        rep = dof_report(cp)
        count, expected = rep["isometries"], None  # no theory for a file: dense in the tests
    elif method == "dof":
        rep = dof_report(cp)
        count = rep["planar_faces_isometries"]
        expected = _expected(kind, "panels", nv, vb, cells)
        assert rep["isometries"] == _expected(kind, "auto", nv, vb, cells)
    elif method == "dense":
        r = rigidity_matrix(x, e, normalize=True).toarray()
        count = 3 * nv - int(np.linalg.matrix_rank(r))
    elif method == "pyrigi":
        count = 3 * nv - int(f.rigidity_matrix_rank(numerical=True))
    else:
        raise SystemExit(f"unknown method {method}")
    wall = time.perf_counter() - t0
    dt = time.process_time() - c0  # CPU seconds: the machine is shared (wall in "wall")
    _, py_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {
        "method": method, "kind": kind, "V": nv, "E": len(e), "seconds": dt, "wall": wall,
        "count": count, "expected": expected,
        "correct": None if count is None or expected is None else count == expected,
        "py_peak_mb": py_peak / 2**20, "rss_peak_mb": rss, "rss_growth_mb": rss - base_rss,
    }


#: Named target rows: (cells, kind, what is timed, targets in CPU seconds on a quiet machine).
ROWS = {
    "grid-1e4": (100, "grid", "count", 0.5),
    "grid-1e5": (316, "grid", "count", 5.0),
    "miura-1e4-folded": (99, "miura-folded", "dof", 2.0),
    "miura-1e4-flat": (99, "miura-flat", "dof", 2.0),
    "miura-1e5-folded": (315, "miura-folded", "dof", 20.0),
}


def row_worker(name: str) -> dict:
    """One named row in this process (works on older trees too: public API only)."""
    import resource

    from origami.kinematics.counting import dof_report, pattern_isometry_count
    from origami.pattern import library

    cells, kind, what, _target = ROWS[name]
    if kind == "grid":
        make = lambda c: library.triangulated_grid(c, noise=0.05, seed=7)  # noqa: E731
    else:
        fold = 40.0 if kind == "miura-folded" else 0.0
        make = lambda c: (library.miura_ori(m=c, n=c, fold_angle=fold) if fold  # noqa: E731
                          else library.miura_ori(m=c, n=c))
    warm = make(4)  # imports and first-call costs out of the timing
    (pattern_isometry_count if what == "count" else dof_report)(warm)
    cp = make(cells)
    c0, t0 = time.process_time(), time.perf_counter()
    if what == "count":
        r = pattern_isometry_count(cp)
        out = {"count": int(r.count), "method": r.method, "margin": float(r.margin),
               "ambiguous": bool(r.ambiguous), "expected": 4 * cells + 3}
    else:
        r = dof_report(cp)
        out = {"count": int(r["isometries"]), "planar": int(r["planar_faces_isometries"]),
               "method": r["method"], "planar_method": r["planar_faces_method"],
               "margin": float(r["margin"]), "ambiguous": bool(r["ambiguous"]),
               "expected": ((cells + 1) ** 2 + 3 if kind == "miura-flat" else 4 * cells + 3),
               "expected_planar": 2 * cells + 4 if kind == "miura-flat" else 7}
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    out.update({"row": name, "V": (cells + 1) ** 2, "cpu": cpu, "wall": wall,
                "rss_peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024})
    out["correct"] = bool(out["count"] == out["expected"]
                          and out.get("planar", 7) == out.get("expected_planar", 7))
    return out


def run_rows(names, repeats: int, before: str | None, timeout: float) -> list[dict]:
    """The named rows, each in its own process; with ``before`` interleaved run by run."""
    trees = [("after", ROOT, sys.executable)]
    if before:
        py = os.path.join(before, ".venv", "bin", "python")
        trees.insert(0, ("before", os.path.abspath(before), py if os.path.exists(py)
                         else sys.executable))
    out = []
    for name in names:
        for rep in range(repeats):
            for label, root, py in trees:
                env = dict(os.environ, PYTHONPATH=root)
                cmd = [py, os.path.abspath(__file__), "--row-worker", name]
                load = os.getloadavg()[0]
                try:
                    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                                          env=env, cwd=root)
                    if proc.returncode:
                        raise RuntimeError((proc.stderr.strip().splitlines() or ["failed"])[-1])
                    r = json.loads(proc.stdout.strip().splitlines()[-1])
                except (subprocess.TimeoutExpired, RuntimeError) as exc:
                    r = {"row": name, "error": str(exc)[:200]}
                r.update({"tree": label, "repeat": rep, "load_before": load})
                out.append(r)
                if "error" in r:
                    print(f"{name:18} {label:6} error: {r['error']}", flush=True)
                else:
                    print(f"{name:18} {label:6} V={r['V']:6d} cpu {r['cpu']:7.3f} s wall "
                          f"{r['wall']:7.3f} s count {r['count']} "
                          f"{'ok' if r['correct'] else 'WRONG'} (load {load:.1f})", flush=True)
    return out


def summarize_rows(rows: list[dict]) -> dict:
    """Per row and tree: min and median CPU seconds, the target, and after/before ratio."""
    import statistics

    summary: dict[str, dict] = {}
    for name in dict.fromkeys(r["row"] for r in rows):
        entry: dict = {"target_cpu_s": ROWS[name][3]}
        for tree in ("before", "after"):
            cpus = [r["cpu"] for r in rows if r["row"] == name and r.get("tree") == tree
                    and "cpu" in r]
            if cpus:
                entry[tree] = {"min_cpu_s": min(cpus), "median_cpu_s": statistics.median(cpus),
                               "runs": len(cpus)}
        if "before" in entry and "after" in entry:
            entry["after_over_before"] = (entry["after"]["median_cpu_s"]
                                          / entry["before"]["median_cpu_s"])
        summary[name] = entry
    return summary


def run_case(method: str, cells: int, kind: str, timeout: float) -> dict:
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", method, str(cells), kind]
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return {"method": method, "kind": kind, "V": (cells + 1) ** 2, "error": "timeout"}
    if proc.returncode != 0:
        msg = (proc.stderr.strip().splitlines() or ["failed"])[-1]
        return {"method": method, "kind": kind, "V": (cells + 1) ** 2, "error": msg}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _blas() -> list[str]:
    """The BLAS libraries loaded once CHOLMOD is imported (which one CHOLMOD runs on)."""
    try:
        import sksparse.cholmod  # noqa: F401
    except ImportError:
        pass
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return ["unknown"]
    return [f"{os.path.basename(i['filepath'])} ({i.get('internal_api')})"
            for i in threadpool_info() if i.get("user_api") == "blas"]


def _slopes(rows, field="seconds", floor=0.0):
    """Log-log slopes of ``field`` against V between consecutive sizes (values above floor)."""
    out = {}
    for key in sorted({(r["method"], r["kind"]) for r in rows}):
        pts = sorted((r["V"], r[field]) for r in rows
                     if (r["method"], r["kind"]) == key and r.get(field) is not None
                     and r[field] > floor)
        out[key] = [math.log(t2 / t1) / math.log(v2 / v1)
                    for (v1, t1), (v2, t2) in zip(pts, pts[1:], strict=False)]
    return out


def _overall_slope(rows, key, field, floor):
    """One least-squares log-log slope over all sizes (the memory growth exponent)."""
    pts = [(r["V"], r[field]) for r in rows if (r["method"], r["kind"]) == key
           and r.get(field) is not None and r[field] > floor]
    if len(pts) < 2:
        return None
    lv = [math.log(v) for v, _ in pts]
    lm = [math.log(m) for _, m in pts]
    mv, mm = sum(lv) / len(lv), sum(lm) / len(lm)
    den = sum((a - mv) ** 2 for a in lv)
    return sum((a - mv) * (b - mm) for a, b in zip(lv, lm, strict=True)) / den if den else None


def cli_ratio(cells: int, fold: float, repeats: int = 2) -> dict:
    """CPU seconds of whole ``origami dof`` and ``origami info`` calls, interleaved."""
    import resource

    exe = os.path.join(os.path.dirname(sys.executable), "origami")
    args = ["miura_ori", "-p", f"m={cells}", "-p", f"n={cells}"]
    if fold:
        args += ["-p", f"fold_angle={fold}"]
    times: dict[str, list[float]] = {"info": [], "dof": []}
    for _ in range(repeats):
        for cmd in ("info", "dof"):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            subprocess.run([exe, cmd, *args, "--json"], check=True, capture_output=True)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            times[cmd].append((after.ru_utime - before.ru_utime)
                              + (after.ru_stime - before.ru_stime))
    info, dof = min(times["info"]), min(times["dof"])
    return {"V": (cells + 1) ** 2, "fold_angle": fold, "info_cpu": info, "dof_cpu": dof,
            "ratio": dof / info, "load": list(os.getloadavg())}


def _run_and_print(method: str, cells: int, kind: str, timeout: float, width: int) -> dict:
    """One case in its own process, printed as a table row; returns the row."""
    r = run_case(method, cells, kind, timeout)
    if "error" in r:
        print(f"{method:8} {kind:{width}} {r['V']:7d} {'':>7} {r['error']}")
        return r
    ok = "-" if r["correct"] is None else ("yes" if r["correct"] else "NO")
    count = "-" if r["count"] is None else str(r["count"])
    print(f"{method:8} {kind:{width}} {r['V']:7d} {r['E']:7d} {r['seconds']:9.4f} "
          f"{count:>7} {ok:>4} {r['rss_growth_mb']:8.1f} {r['py_peak_mb']:8.1f}", flush=True)
    return r


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="sizes up to 10^4 vertices")
    p.add_argument("--json", metavar="FILE", help="also write the rows as JSON")
    p.add_argument("--methods", default="build,auto,sparse,superlu,dense,pyrigi")
    p.add_argument("--miura-methods", default="auto,panels,dof,dense",
                   help="methods of the Miura rows (folded and flat)")
    p.add_argument("--timeout", type=float, default=300.0, help="seconds per case")
    p.add_argument("--no-cli", dest="cli", action="store_false",
                   help="skip the whole-CLI dof/info CPU ratio")
    p.add_argument("--worker", nargs=3, metavar=("METHOD", "CELLS", "KIND"),
                   help=argparse.SUPPRESS)
    p.add_argument("--rows", help="named rows only (comma separated, or 'all'): "
                   + ", ".join(ROWS))
    p.add_argument("--repeats", type=int, default=1, help="runs per named row and tree")
    p.add_argument("--before", metavar="TREE",
                   help="also run the named rows on this tree (its .venv), interleaved")
    p.add_argument("--row-worker", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.row_worker:
        print(json.dumps(row_worker(args.row_worker)))
        return 0
    if args.rows:
        names = list(ROWS) if args.rows == "all" else [n.strip() for n in args.rows.split(",")]
        unknown = [n for n in names if n not in ROWS]
        if unknown:
            p.error(f"unknown rows {unknown}; known: {', '.join(ROWS)}")
        load0 = os.getloadavg()
        rows = run_rows(names, args.repeats, args.before, args.timeout)
        summary = summarize_rows(rows)
        for name, entry in summary.items():
            parts = [f"{t} median {entry[t]['median_cpu_s']:.3f} s" for t in ("before", "after")
                     if t in entry]
            ratio = (f", after/before {entry['after_over_before']:.2f}"
                     if "after_over_before" in entry else "")
            print(f"{name:18} " + ", ".join(parts) + ratio
                  + f" (target < {entry['target_cpu_s']} s)")
        out = args.json or os.path.join(ROOT, "benchmarks", "out", "bench_rigidity_rows.json")
        doc = {"rows": rows, "summary": summary, "blas": _blas(), "load_start": list(load0),
               "load_end": list(os.getloadavg()), "before_tree": args.before,
               "cpu_count": os.cpu_count()}
        os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
        tmp = out + ".tmp"
        with open(tmp, "w") as fh:
            json.dump(doc, fh, indent=1)
        os.replace(tmp, out)
        print(f"wrote {out}")
        return 1 if any(r.get("correct") is False for r in rows) else 0
    if args.worker:
        m, c, k = args.worker
        print(json.dumps(worker(m, int(c), k)))
        return 0
    cells_list = [9, 16, 31, 99] if args.quick else [9, 16, 31, 99, 316]
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    if "pyrigi" in methods:
        import importlib.util

        if importlib.util.find_spec("pyrigi") is None:
            print("pyrigi not installed: skipped (pip install pyrigi)")
            methods.remove("pyrigi")
    rows = []
    print(f"{'method':8} {'kind':8} {'V':>7} {'E':>7} {'seconds':>9} {'count':>7} "
          f"{'ok':>4} {'rss MB':>8} {'py MB':>8}")
    miura_methods = [m.strip() for m in args.miura_methods.split(",") if m.strip()]
    miura_cells = [9, 20, 49, 99] if args.quick else [9, 20, 49, 99, 315]
    for kinds, kind_methods, sizes, width in ((("generic", "flat"), methods, cells_list, 8),
                                              (MIURA_KINDS, miura_methods, miura_cells, 12)):
        for kind in kinds:
            for method in kind_methods:
                limit = LIMITS[method][0 if args.quick else 1]
                for cells in sizes:
                    if (cells + 1) ** 2 <= limit:
                        rows.append(_run_and_print(method, cells, kind, args.timeout, width))
    print("\ngrowth exponents (time ~ V^k between consecutive sizes):")
    for (method, kind), ks in _slopes(rows).items():
        print(f"  {method:8} {kind:8} " + " ".join(f"{k:5.2f}" for k in ks))
    # memory: one least-squares exponent over V >= 10^3 (peak RSS growth of the case, which
    # sees CHOLMOD's C allocations, and the tracemalloc peak of the Python/numpy side)
    big = [r for r in rows if r.get("V", 0) >= 900 and "seconds" in r]
    mem_exp: dict[str, dict[str, float | None]] = {}
    print("\nmemory growth exponents (peak ~ V^k, least squares over V >= 10^3):")
    for key in sorted({(r["method"], r["kind"]) for r in big}):
        rss = _overall_slope(big, key, "rss_growth_mb", 1.0)
        py = _overall_slope(big, key, "py_peak_mb", 1.0)
        mem_exp[f"{key[0]} {key[1]}"] = {"rss": rss, "tracemalloc": py}
        fmt = lambda v: "  -  " if v is None else f"{v:5.2f}"  # noqa: E731
        print(f"  {key[0]:8} {key[1]:12} rss {fmt(rss)}  tracemalloc {fmt(py)}")
    cli_rows = []
    if args.cli:
        print("\nwhole CLI calls, CPU seconds (min of 2, interleaved): origami dof / origami info")
        for cells in ([99] if args.quick else [99, 315]):
            for fold in (40.0, 0.0):
                c = cli_ratio(cells, fold)
                cli_rows.append(c)
                print(f"  miura {c['V']:7d} fold {fold:4.0f}: dof {c['dof_cpu']:.2f} s, info "
                      f"{c['info_cpu']:.2f} s, ratio {c['ratio']:.2f} (load {c['load'][0]:.1f})",
                      flush=True)
    maze_rows = []
    for path in _maze_files():
        r = run_case("dof", 0, "file:" + path, args.timeout)
        maze_rows.append(r)
        rows.append(r)
        print(f"folded maze {os.path.basename(path)}: " + (r.get("error") or
              f"V={r['V']} count {r['count']} in {r['seconds']:.3f} s"))
    if not maze_rows:
        print(f"no maze FOLD file in {PATTERNS}: the folded-maze row is absent")
    # same-run ratios at the largest common size with the dense reference
    ratios: list[str] = []
    for kind in ("generic", "flat"):
        dense = {r["V"]: r["seconds"] for r in rows
                 if r.get("method") == "dense" and r["kind"] == kind and "seconds" in r}
        ours = {r["V"]: r["seconds"] for r in rows
                if r.get("method") == "auto" and r["kind"] == kind and "seconds" in r}
        common = sorted(set(dense) & set(ours))
        if common:
            v = common[-1]
            ratios.append(f"dense / auto at V={v} ({kind}): {dense[v] / ours[v]:.1f}x")
            print(ratios[-1])
    times = {(r["method"], r["kind"], r["V"]): r["seconds"] for r in rows if "seconds" in r}
    for v in sorted({r["V"] for r in rows if r.get("kind") in MIURA_KINDS}):
        a = times.get(("auto", "miura-folded", v))
        b = times.get(("panels", "miura-folded", v))
        c = times.get(("auto", "miura-flat", v))
        if a and b and c:
            ratios.append(f"V={v}: panels / triangulated (folded) {b / a:.2f}x, folded / "
                          f"flat (triangulated) {a / c:.2f}x")
            print(ratios[-1])
    load = os.getloadavg()
    print(f"load average at the end: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    out = args.json or os.path.join(ROOT, "benchmarks", "out", "bench_rigidity.json")
    if out:
        os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
        args.json = out
    if args.json:
        slopes = {f"{m} {k}": ks for (m, k), ks in _slopes(rows).items()}
        doc = {"rows": rows, "growth_exponents": slopes, "ratios": ratios, "blas": _blas(),
               "memory_growth_exponents": mem_exp, "cli": cli_rows,
               "load_average_end": list(load)}
        tmp = args.json + ".tmp"
        with open(tmp, "w") as fh:
            json.dump(doc, fh, indent=1)
        os.replace(tmp, args.json)
        md = os.path.splitext(args.json)[0] + ".md"
        lines = [f"load average at the end: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; "
                 f"BLAS: {', '.join(_blas())}", "",
                 "| method | kind | V | E | CPU s | wall s | count | ok | rss MB | py MB |",
                 "|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            if "error" in r:
                lines.append(f"| {r['method']} | {r['kind']} | {r['V']} | | {r['error']} | | | | "
                             "| |")
                continue
            ok = "-" if r["correct"] is None else ("yes" if r["correct"] else "NO")
            lines.append(f"| {r['method']} | {r['kind']} | {r['V']} | {r['E']} | "
                         f"{r['seconds']:.4f} | {r['wall']:.3f} | {r['count']} | {ok} | "
                         f"{r['rss_growth_mb']:.1f} | {r['py_peak_mb']:.1f} |")
        lines += ["", "growth exponents: " + "; ".join(
            f"{k}: " + " ".join(f"{v:.2f}" for v in ks) for k, ks in slopes.items())]
        lines += [f"- {r}" for r in ratios]
        lines += ["", "memory growth exponents (V >= 10^3): " + "; ".join(
            f"{k}: rss {v['rss'] if v['rss'] is None else round(v['rss'], 2)}, tracemalloc "
            f"{v['tracemalloc'] if v['tracemalloc'] is None else round(v['tracemalloc'], 2)}"
            for k, v in mem_exp.items())]
        lines += [f"- CLI miura V={c['V']} fold {c['fold_angle']:.0f}: dof {c['dof_cpu']:.2f} s "
                  f"CPU, info {c['info_cpu']:.2f} s, ratio {c['ratio']:.2f} (load "
                  f"{c['load'][0]:.1f})" for c in cli_rows]
        if not maze_rows:
            lines.append(f"- folded maze: no maze FOLD file in {PATTERNS} (row absent)")
        tmp = md + ".tmp"
        with open(tmp, "w") as fh:
            fh.write("\n".join(lines) + "\n")
        os.replace(tmp, md)
        print(f"wrote {args.json} and {md}")
    bad = [r for r in rows if r.get("correct") is False]
    if bad:
        print(f"WRONG COUNTS: {len(bad)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
