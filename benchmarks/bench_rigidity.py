"""Isometry counts vs size: certified sparse paths against dense SVD and pyrigi.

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


def _sheet(cells: int, kind: str):
    from origami.pattern import library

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
    dt = time.perf_counter() - t0
    _, py_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {
        "method": method, "kind": kind, "V": nv, "E": len(e), "seconds": dt,
        "count": count, "expected": expected,
        "correct": None if count is None else count == expected,
        "py_peak_mb": py_peak / 2**20, "rss_peak_mb": rss, "rss_growth_mb": rss - base_rss,
    }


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


def _slopes(rows):
    out = {}
    for key in sorted({(r["method"], r["kind"]) for r in rows}):
        pts = sorted((r["V"], r["seconds"]) for r in rows
                     if (r["method"], r["kind"]) == key and "seconds" in r and r["seconds"] > 0)
        out[key] = [math.log(t2 / t1) / math.log(v2 / v1)
                    for (v1, t1), (v2, t2) in zip(pts, pts[1:], strict=False)]
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="sizes up to 10^4 vertices")
    p.add_argument("--json", metavar="FILE", help="also write the rows as JSON")
    p.add_argument("--methods", default="build,auto,sparse,superlu,dense,pyrigi")
    p.add_argument("--miura-methods", default="auto,panels,dof,dense",
                   help="methods of the Miura rows (folded and flat)")
    p.add_argument("--timeout", type=float, default=300.0, help="seconds per case")
    p.add_argument("--worker", nargs=3, metavar=("METHOD", "CELLS", "KIND"),
                   help=argparse.SUPPRESS)
    args = p.parse_args(argv)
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
    for kind in ("generic", "flat"):
        for method in methods:
            limit = LIMITS[method][0 if args.quick else 1]
            for cells in cells_list:
                if (cells + 1) ** 2 > limit:
                    continue
                r = run_case(method, cells, kind, args.timeout)
                rows.append(r)
                if "error" in r:
                    print(f"{method:8} {kind:8} {r['V']:7d} {'':>7} {r['error']}")
                    continue
                ok = "-" if r["correct"] is None else ("yes" if r["correct"] else "NO")
                count = "-" if r["count"] is None else str(r["count"])
                print(f"{method:8} {kind:8} {r['V']:7d} {r['E']:7d} {r['seconds']:9.4f} "
                      f"{count:>7} {ok:>4} {r['rss_growth_mb']:8.1f} {r['py_peak_mb']:8.1f}",
                      flush=True)
    miura_methods = [m.strip() for m in args.miura_methods.split(",") if m.strip()]
    miura_cells = [9, 20, 49, 99] if args.quick else [9, 20, 49, 99, 315]
    for kind in MIURA_KINDS:
        for method in miura_methods:
            limit = LIMITS[method][0 if args.quick else 1]
            for cells in miura_cells:
                if (cells + 1) ** 2 > limit:
                    continue
                r = run_case(method, cells, kind, args.timeout)
                rows.append(r)
                if "error" in r:
                    print(f"{method:8} {kind:12} {r['V']:7d} {'':>7} {r['error']}")
                    continue
                ok = "-" if r["correct"] is None else ("yes" if r["correct"] else "NO")
                count = "-" if r["count"] is None else str(r["count"])
                print(f"{method:8} {kind:12} {r['V']:7d} {r['E']:7d} {r['seconds']:9.4f} "
                      f"{count:>7} {ok:>4} {r['rss_growth_mb']:8.1f} {r['py_peak_mb']:8.1f}",
                      flush=True)
    print("\ngrowth exponents (time ~ V^k between consecutive sizes):")
    for (method, kind), ks in _slopes(rows).items():
        print(f"  {method:8} {kind:8} " + " ".join(f"{k:5.2f}" for k in ks))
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
               "load_average_end": list(load)}
        tmp = args.json + ".tmp"
        with open(tmp, "w") as fh:
            json.dump(doc, fh, indent=1)
        os.replace(tmp, args.json)
        md = os.path.splitext(args.json)[0] + ".md"
        lines = [f"load average at the end: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; "
                 f"BLAS: {', '.join(_blas())}", "",
                 "| method | kind | V | E | seconds | count | ok | rss MB |",
                 "|---|---|---|---|---|---|---|---|"]
        for r in rows:
            if "error" in r:
                lines.append(f"| {r['method']} | {r['kind']} | {r['V']} | | {r['error']} | | | |")
                continue
            ok = "-" if r["correct"] is None else ("yes" if r["correct"] else "NO")
            lines.append(f"| {r['method']} | {r['kind']} | {r['V']} | {r['E']} | "
                         f"{r['seconds']:.4f} | {r['count']} | {ok} | "
                         f"{r['rss_growth_mb']:.1f} |")
        lines += ["", "growth exponents: " + "; ".join(
            f"{k}: " + " ".join(f"{v:.2f}" for v in ks) for k, ks in slopes.items())]
        lines += [f"- {r}" for r in ratios]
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
