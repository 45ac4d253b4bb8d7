"""File import and planarization speed.

* ``BoxPleatPyramid.fold`` (../shared/patterns, 2704 vertices): :func:`origami.pattern.io.load`
  as written (faces in the file) and with ``faces_vertices`` removed (faces rebuilt).
* Planarization of ``n`` random segments in a unit square, each of length ~``3 / sqrt(n)``
  (so every segment crosses a few others, as in a drawn crease pattern): time and the
  number of vertices/edges produced, for n = 10^2 .. 10^5 (``--quick``: up to 10^4), with the
  growth exponent ``k`` fitted to ``time ~ n^k``.  Times are CPU seconds of this process
  (``time.process_time``: the machine is shared, wall time is noisier) and wall seconds.
* FOLD import (:func:`origami.pattern.io.load`) of a generated Miura-ori with ``k x k``
  cells written by :func:`~origami.pattern.fold_io.write_fold`, with faces in the file and
  without (faces rebuilt), up to ~10^5 vertices (``--quick``: ~10^4).
* SVG import of a generated grid drawing of ``n`` crossing lines written as one ``<line>``
  each (parse + planarize + faces).

Times are the best of ``--repeat`` runs in this process.

``--hostile`` instead runs the hostile SVGs of issue 13 item 1 (``tests/fuzz/hostile.py``:
a ``<use>`` chain doubling to 4096 identical lines, 500 lines through one point, a
``<use>`` chain 30 deep, and 20000 coincident points given to ``planarize``), each in its
own subprocess under a memory limit (``--mem-gb``, RLIMIT_AS) and a wall-time limit
(``--timeout``), and prints per case the outcome (ok / the error's first line / killed),
CPU seconds and peak RSS of the child.  ``--root`` runs the cases against another checkout
(e.g. ``--root /work/main`` for the numbers before the fix).  Output:
``benchmarks/out/bench_io_hostile.json``.

    python benchmarks/bench_io.py --quick
    python benchmarks/bench_io.py --hostile [--root DIR]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run from a clone without installing

from origami.pattern.fold_io import fold_to_pattern  # noqa: E402
from origami.pattern.io import load  # noqa: E402
from origami.pattern.planarize import planarize  # noqa: E402
from origami.pattern.svg_io import svg_to_pattern  # noqa: E402

SHARED = ROOT / ".." / "shared" / "patterns"


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def best_cpu(fn, repeat):
    """(CPU seconds, wall seconds, result): the best of ``repeat`` runs."""
    cpu, wall = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - t)
    return min(cpu), min(wall), out


def random_segments(n, seed=0):
    rng = np.random.default_rng(seed)
    mid = rng.random((n, 2))
    ang = rng.random(n) * np.pi
    half = 1.5 / math.sqrt(n)
    d = half * np.column_stack([np.cos(ang), np.sin(ang)])
    pts = np.concatenate([mid - d, mid + d])
    edges = np.column_stack([np.arange(n), np.arange(n, 2 * n)])
    return pts, edges


def grid_svg(k):
    lines = [
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 1000">',
        '<rect x="0" y="0" width="1000" height="1000" stroke="#000"/>',
    ]
    for i in range(1, k):
        x = 1000.0 * i / k
        color = "#f00" if i % 2 else "#00f"
        lines.append(f'<line x1="{x}" y1="0" x2="{x}" y2="1000" stroke="{color}"/>')
        lines.append(f'<line x1="0" y1="{x}" x2="1000" y2="{x}" stroke="{color}"/>')
    lines.append("</svg>")
    return "\n".join(lines)


_HOSTILE_CHILD = r"""
import resource, sys, time, warnings
sys.path.insert(0, sys.argv[1])
import importlib.util
spec = importlib.util.spec_from_file_location("hostile", sys.argv[2] + "/tests/fuzz/hostile.py")
hostile = importlib.util.module_from_spec(spec)
spec.loader.exec_module(hostile)
resource.setrlimit(resource.RLIMIT_AS, (int(float(sys.argv[4]) * 2**30),) * 2)
import numpy as np
from origami.pattern.svg_io import svg_to_pattern
from origami.pattern.planarize import planarize
case = sys.argv[3]
t0 = time.process_time()
try:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if case == "coincident_points":
            n = 20000
            v = np.zeros((2 * n, 2)); v[1::2] = 1.0
            v += np.random.default_rng(0).normal(scale=1e-9, size=v.shape)
            out = planarize(v, np.arange(2 * n).reshape(-1, 2), ["M"] * n, np.zeros(n))
            res = f"ok: {len(out[0])} vertices, {len(out[1])} edges"
        else:
            name, arg = case.split(":")
            cp = svg_to_pattern(getattr(hostile, name)(int(arg)))
            res = f"ok: {cp.num_vertices} vertices, {cp.num_edges} edges"
except MemoryError:
    res = "MemoryError"
except Exception as exc:
    res = f"{type(exc).__name__}: {str(exc).splitlines()[0][:160]}"
cpu = time.process_time() - t0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(repr((res, cpu, rss)))
"""

HOSTILE_CASES = ["use_doubling:12", "star:500", "use_nested:30", "coincident_points"]


def hostile(root: Path, mem_gb: float, timeout: float) -> list:
    """Run every :data:`HOSTILE_CASES` in a child process; rows of outcome, CPU s, MB."""
    import ast
    import subprocess

    rows = []
    for case in HOSTILE_CASES:
        t0 = time.perf_counter()
        try:
            p = subprocess.run(
                [sys.executable, "-c", _HOSTILE_CHILD, str(root), str(ROOT), case, str(mem_gb)],
                capture_output=True, text=True, timeout=timeout, cwd=str(root),
            )
            last = p.stdout.strip().splitlines()[-1] if p.stdout.strip() else ""
            if last.startswith("("):
                res, cpu, rss = ast.literal_eval(last)
            else:
                res, cpu, rss = f"crashed (exit {p.returncode})", math.nan, math.nan
        except subprocess.TimeoutExpired:
            res, cpu, rss = f"killed after {timeout:g} s (still running)", math.nan, math.nan
        rows.append({"case": case, "outcome": res, "cpu_s": cpu, "peak_rss_mb": rss,
                     "wall_s": time.perf_counter() - t0})
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, one repeat")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print results as JSON")
    parser.add_argument("--hostile", action="store_true", help="issue-13 hostile SVG cases")
    parser.add_argument("--root", type=Path, default=ROOT, help="checkout to run --hostile on")
    parser.add_argument("--mem-gb", type=float, default=3.0)
    parser.add_argument("--timeout", type=float, default=120.0)
    args = parser.parse_args(argv)
    if args.hostile:
        rows = hostile(args.root.resolve(), args.mem_gb, args.timeout)
        out = ROOT / "benchmarks" / "out"
        out.mkdir(exist_ok=True)
        import os

        doc = {"root": str(args.root), "mem_limit_gb": args.mem_gb, "timeout_s": args.timeout,
               "load": os.getloadavg(), "rows": rows}
        same = args.root.resolve() == ROOT
        name = "bench_io_hostile.json" if same else "bench_io_hostile_root.json"
        (out / name).write_text(json.dumps(doc, indent=2) + "\n")
        for r in rows:
            print(f"{r['case']:<18} {r['cpu_s']:8.2f} s CPU {r['peak_rss_mb']:8.0f} MB  "
                  f"{r['outcome']}")
        print(f"load {os.getloadavg()}")
        return 0
    repeat = 1 if args.quick else args.repeat
    results = {}

    pyramid = SHARED / "BoxPleatPyramid.fold"
    if pyramid.is_file():
        load(pyramid)  # warm-up: module imports are not part of the import time
        t_file, cp = best(lambda: load(pyramid), max(repeat, 2))
        d = json.loads(pyramid.read_text())
        del d["faces_vertices"]
        with tempfile.TemporaryDirectory() as tmp:
            nofaces = Path(tmp) / "pyramid_nofaces.fold"
            nofaces.write_text(json.dumps(d))
            t_rebuild, cp2 = best(lambda: load(nofaces), max(repeat, 2))
        t_dict, _ = best(lambda: fold_to_pattern(d), max(repeat, 2))
        results["BoxPleatPyramid"] = {
            "vertices": cp.num_vertices,
            "edges": cp.num_edges,
            "faces": cp2.num_faces,
            "load_with_faces_s": t_file,
            "load_rebuilding_faces_s": t_rebuild,
            "from_dict_rebuilding_faces_s": t_dict,
        }

    sizes = [100, 1000, 10000] if args.quick else [100, 1000, 10000, 100000]
    rows = []
    for n in sizes:
        pts, edges = random_segments(n)
        labels = ["M"] * n
        angles = np.zeros(n)
        reps = 1 if n >= 100000 else repeat
        # warm-up at the smallest size: module imports are not part of the time
        if n == sizes[0]:
            planarize(pts, edges, labels, angles)
        cpu, wall, (v, e, _, _) = best_cpu(
            lambda: planarize(pts, edges, labels, angles), reps  # noqa: B023
        )
        row = {"segments": n, "vertices_out": len(v), "edges_out": len(e), "seconds": cpu,
               "wall_seconds": wall}
        rows.append(row)
    ns = np.array([r["segments"] for r in rows], float)
    es = np.array([r["edges_out"] for r in rows], float)
    ts = np.array([r["seconds"] for r in rows])
    slope = float(np.polyfit(np.log(ns[1:]), np.log(ts[1:]), 1)[0]) if len(ns) > 2 else math.nan
    slope_e = float(np.polyfit(np.log(es[1:]), np.log(ts[1:]), 1)[0]) if len(ns) > 2 else math.nan
    results["planarize"] = {"rows": rows, "growth_exponent": slope,
                            "growth_exponent_in_output_edges": slope_e}
    from origami.pattern.fold_io import write_fold
    from origami.pattern.library import miura_ori

    fold_rows = []
    for k in [10, 32, 100] if args.quick else [10, 32, 100, 316]:
        cp = miura_ori(k, k)
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "miura.fold"
            write_fold(cp, path)
            d = json.loads(path.read_text())
            del d["faces_vertices"]
            nofaces = Path(tmp) / "miura_nofaces.fold"
            nofaces.write_text(json.dumps(d))
            reps = 1 if k >= 316 else repeat
            c1, w1, _ = best_cpu(lambda: load(path), reps)  # noqa: B023
            c2, w2, _ = best_cpu(lambda: load(nofaces), reps)  # noqa: B023
        fold_rows.append({"vertices": cp.num_vertices, "edges": cp.num_edges,
                          "load_with_faces_s": c1, "load_rebuilding_faces_s": c2,
                          "wall_with_faces_s": w1, "wall_rebuilding_faces_s": w2})
    results["fold_import"] = fold_rows

    svg_rows = []
    for k in [10, 30, 60] if args.quick else [10, 30, 100, 200]:
        text = grid_svg(k)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t, cp = best(lambda text=text: svg_to_pattern(text), repeat)
        svg_rows.append(
            {
                "lines": 2 * (k - 1) + 4,
                "vertices": cp.num_vertices,
                "faces": cp.num_faces,
                "seconds": t,
            }
        )
    results["svg_grid"] = svg_rows

    if args.json:
        print(json.dumps(results, indent=2))
        return 0
    if "BoxPleatPyramid" in results:
        r = results["BoxPleatPyramid"]
        print(
            f"BoxPleatPyramid.fold: V={r['vertices']} E={r['edges']} F={r['faces']}: "
            f"load {r['load_with_faces_s'] * 1e3:.1f} ms (faces in file), "
            f"{r['load_rebuilding_faces_s'] * 1e3:.1f} ms (faces rebuilt)"
        )
    print("planarize random segments (CPU time):")
    for r in rows:
        print(
            f"  n={r['segments']:>7d} -> V={r['vertices_out']:>7d} E={r['edges_out']:>7d} "
            f"{r['seconds'] * 1e3:9.1f} ms  ({r['seconds'] / r['edges_out'] * 1e6:.2f} us/edge)"
        )
    p = results["planarize"]
    print(f"  growth exponent k (time ~ n^k): {slope:.2f}; in output edges "
          f"{p['growth_exponent_in_output_edges']:.2f}")
    print("FOLD import of a generated Miura-ori (CPU time):")
    for r in fold_rows:
        print(f"  V={r['vertices']:>7d} E={r['edges']:>7d}: {r['load_with_faces_s'] * 1e3:8.1f} ms "
              f"(faces in file), {r['load_rebuilding_faces_s'] * 1e3:8.1f} ms (faces rebuilt)")
    print("SVG grid import (parse + planarize + faces):")
    for r in svg_rows:
        print(
            f"  {r['lines']:>4d} lines -> V={r['vertices']:>6d} F={r['faces']:>6d} "
            f"{r['seconds'] * 1e3:8.1f} ms"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
