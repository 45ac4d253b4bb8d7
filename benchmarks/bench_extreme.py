"""Stiff and extreme cases, and where each integrator's stability limit lies.

Runs every case of :mod:`origami.validate.extreme` (stable within its stated error, refused
with a SimulationError, rejected with another clear error, or -- never acceptable --
garbage) and sweeps the timestep per integrator on reference validation cases, printing
markdown tables: for each integrator the largest stable step and the largest step that
still meets the 0.5 degree fold-angle tolerance.

The integrators: ``discrete`` (the package default, edge solref ``0.5 dt``), ``euler``
with the builder's edge-constraint time constant for it (``2 dt``,
``origami.sim.build.EDGE_TIMECONST``) and ``euler`` with an override ``solref = 0.5 dt``
(MuJoCo's ``refsafe`` clamp disabled so that it is applied: before that fix the override
was silently raised to ``2 dt`` and the two euler variants agreed to every digit).

Writes ``benchmarks/out/bench_extreme.json`` and ``.md`` (the markdown is the report's
"stiff and extreme" section, :func:`origami.validate.report.extremes_markdown`).

``--elastic`` (alone: only this section) measures the elastic sheet
(``material.in_plane = "elastic"``) as Young's modulus grows: per integrator the largest
stable step on a geometric grid of 1e-5 .. 0.02 s (a 10 x 4-cell strip, 10 cm x 4 cm x
0.3 mm, pinned along one short side, sagging under gravity for 0.05 s; stable = the
runner's instability check passed and every position finite), the step the package
derives for the scene, and for a scene whose derived step would need more than
``MAX_STEPS`` steps, the refusal message (which must name a remedy).  Written to
``benchmarks/out/bench_elastic_dt.json``.

Usage::

    python benchmarks/bench_extreme.py            # all cases, 3 steps per decade sweep
    python benchmarks/bench_extreme.py --quick    # a few cases, 4 timesteps (~1 min)
    python benchmarks/bench_extreme.py --json out.json
    python benchmarks/bench_extreme.py --elastic [--quick]   # only the elastic-dt table
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from origami.atomic import atomic_write_text  # noqa: E402
from origami.validate.extreme import EXTREMES, run_extreme, stability_sweep  # noqa: E402
from origami.validate.report import extremes_markdown  # noqa: E402

OUT = Path(__file__).resolve().parent / "out"

QUICK_CASES = ("young_1e03", "young_1e12", "thickness_1e-5", "mass_1e-6", "size_1m",
               "near_folded", "sliver_5", "stiff_springs_2ms", "timestep_0.1", "euler_2ms")


def _f(x, fmt):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(
        x, fmt)


def extremes_table(names) -> tuple[str, list]:
    results = [run_extreme(n) for n in names]
    return extremes_markdown(results), [r.to_dict() for r in results]


def sweep_table(case, timesteps, drive_time) -> tuple[str, list]:
    variants = (("discrete", "discrete", None),
                ("euler (builder default, solref 2 dt)", "euler", None),
                ("euler (solref 0.5 dt override)", "euler", 0.5))
    rows_out = []
    table = ["| integrator | dt (s) | status | max err (deg) | max strain | steps | wall (s) |",
             "|" + "---|" * 7]
    limits = []
    for label, integ, extra in variants:
        stable, accurate = [], []
        for dt in timesteps:
            st = {"drive_time": drive_time}
            if extra is not None:
                st["edge_solref"] = (extra * dt, 1.0)
            r = stability_sweep(case, timesteps=(dt,), integrators=(integ,), settings=st)[0]
            r["variant"] = label
            rows_out.append(r)
            if r["status"] == "stable":
                stable.append(dt)
                if r["accurate"]:
                    accurate.append(dt)
            table.append(f"| {label} | {dt:g} | {r['status']} | {_f(r['max_error_deg'], '.3f')}"
                         f" | {_f(r['max_strain'], '.1e')} | {r['steps']} | "
                         f"{r['wall_time_s']:.2f} |")
        limits.append(f"| {label} | {max(stable) if stable else '-'} | "
                      f"{max(accurate) if accurate else '-'} | "
                      f"{min((t for t in timesteps if t not in stable), default='-')} |")
    summary = ["| integrator | largest stable dt (s) | largest dt within 0.5 deg (s) | "
               "smallest unstable dt (s) |", "|---|---|---|---|", *limits]
    return "\n".join(table) + "\n\n" + "\n".join(summary), rows_out


def _elastic_doc(young, integrator, dt, duration):
    import numpy as np

    from origami.validate.continuum import strip_fold

    fold = strip_fold(0.1, 0.04, 10, 4)
    x = np.array(fold["vertices_coords"])
    left = [int(v) for v in np.flatnonzero(np.isclose(x[:, 0], 0.0))]
    sim = {"duration": duration, "record": ["positions"], "integrator": integrator}
    if dt is not None:
        sim["timestep"] = dt
    return {"version": 1, "pattern": {"fold": fold},
            "material": {"young": young, "thickness": 3e-4, "density": 800,
                         "face_rigidity": 1.0, "in_plane": "elastic"},
            "joints": [{"vertices": left, "type": "pinned"}], "sim": sim}


def elastic_dt_table(youngs, integrators=("discrete", "euler"), duration=0.05) -> tuple:
    """Largest stable step of the elastic strip per E and integrator (module docs)."""
    import numpy as np

    from origami.errors import OrigamiError, SceneError
    from origami.sim.build import derive_options
    from origami.sim.run import Simulation
    from origami.sim.scene import load_scene

    grid = [float(f"{10 ** (e / 3):.1g}") for e in range(-15, -4)]  # 1e-5 .. 0.02 s
    rows = []
    for integ in integrators:
        for young in youngs:
            best, first_bad = None, None
            for dt in grid:
                t0 = time.process_time()
                try:
                    sim = Simulation(load_scene(_elastic_doc(young, integ, dt, duration)))
                    sim.step(max(1, int(round(duration / dt))))
                    ok = bool(np.isfinite(sim.data.qpos).all())
                except OrigamiError:
                    ok = False
                if ok:
                    best = dt
                elif best is not None:
                    first_bad = dt
                    break
                if time.process_time() - t0 > 60:
                    break
            try:
                derived = float(derive_options(load_scene(
                    _elastic_doc(young, integ, None, duration))).timestep)
            except SceneError as exc:
                derived = str(exc)
            rows.append({"integrator": integ, "young": young, "largest_stable_dt": best,
                         "first_unstable_dt": first_bad, "derived_dt": derived})
            print(f"  {integ:8s} E {young:8.0e} Pa: largest stable dt {best} s, first "
                  f"unstable {first_bad}, derived {derived}", flush=True)
    # a scene whose derived step needs hours of steps: the largest E, euler, one hour
    doc = _elastic_doc(max(youngs), "euler", None, 3600.0)
    try:
        derive_options(load_scene(doc))
        refusal = None
    except SceneError as exc:
        refusal = str(exc)
    print(f"  refusal (euler, largest E, derived step, sim.duration 1 h): {refusal}")
    return rows, refusal


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="a few cases and 4 timesteps")
    p.add_argument("--json", metavar="FILE", help="write all rows as JSON")
    p.add_argument("--elastic", action="store_true",
                   help="only the elastic sheet's stable step as E grows")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    if args.elastic:
        import os

        youngs = (1e6, 1e9, 1e12) if args.quick else (1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12)
        rows, refusal = elastic_dt_table(youngs)
        doc = {"quick": bool(args.quick), "load": os.getloadavg(), "rows": rows,
               "refusal_hours": refusal, "cpu_s": time.process_time()}
        OUT.mkdir(parents=True, exist_ok=True)
        atomic_write_text(OUT / "bench_elastic_dt.json", json.dumps(doc, indent=2) + "\n")
        return 0
    names = QUICK_CASES if args.quick else tuple(EXTREMES)
    text, ext_rows = extremes_table(names)
    print("## Extreme cases\n")
    print(text)
    md = ["## Stiff and extreme cases", "", text]
    drive = 2.0  # the validation cases' quasi-static drive
    if args.quick:
        dts = (1e-4, 1e-3, 1e-2, 1e-1)
    else:
        dts = tuple(float(f"{10 ** (e / 3):.1g}") for e in range(-15, -2))  # 1e-5 .. 0.1
    sweeps = {}
    for case in ("degree4_flat_b0", "miura_2x2"):
        text, rows = sweep_table(case, dts, drive)
        sweeps[case] = rows
        print(f"\n## Timestep sweep: {case} (drive {drive:g} s)\n")
        print(text)
        md += ["", f"## Timestep sweep: {case} (drive {drive:g} s)", "", text]
    import os

    load = os.getloadavg()
    print(f"\ntotal wall time {time.perf_counter() - t0:.1f} s (load {load[0]:.2f})")
    doc = {"quick": bool(args.quick), "load": load, "extremes": ext_rows, "sweeps": sweeps}
    text = json.dumps(doc, indent=2, default=str) + "\n"
    OUT.mkdir(parents=True, exist_ok=True)
    atomic_write_text(OUT / "bench_extreme.json", text)
    atomic_write_text(OUT / "bench_extreme.md", "\n".join(md) + "\n")
    if args.json:
        atomic_write_text(Path(args.json), text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
