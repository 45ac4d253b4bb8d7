"""Largest stable timestep of the ``discrete`` integrator: the evidence for the derived step.

Moved from ``benchmarks/bench_sim.py`` (its ``dt`` and ``elastic`` sections).

Usage::

    python benchmarks/bench_timestep.py --quick
    python benchmarks/bench_timestep.py --sections dt,elastic
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import mujoco
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from bench_sim import miura_scene  # noqa: E402

from origami.errors import SimulationError  # noqa: E402
from origami.sim.build import BuiltModel, build_model  # noqa: E402
from origami.sim.run import Simulation  # noqa: E402
from origami.sim.scene import load_scene  # noqa: E402


def _rigid_miura_error_deg(built: BuiltModel, m_: int, fold_angles_rad: np.ndarray) -> float:
    """Largest deviation (deg) of the fold angles from the rigid Miura at the best-fitting
    folding parameter (:func:`origami.kinematics.miura.miura_edge_fold_angles`)."""
    from scipy.optimize import minimize_scalar

    from origami.kinematics.miura import miura_edge_fold_angles
    from origami.pattern import library

    a = 0.2 / m_
    flat = library.miura_ori(m_, m_, a=a, b=a, sector_angle=60.0, folded=False)
    src = built.mesh.source_edge[built.fold_edges]
    got = np.asarray(fold_angles_rad, dtype=float)
    alpha = math.radians(60.0)

    def pred(th):
        return miura_edge_fold_angles(flat, alpha, th)[src]

    res = minimize_scalar(lambda th: float(np.mean((pred(th) - got) ** 2)),
                          bounds=(1e-3, math.pi / 2 - 1e-3), method="bounded",
                          options={"xatol": 1e-10})
    return float(np.degrees(np.abs(pred(res.x) - got).max()))


def stable_dt_table(sizes, dts=(1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2), sim_time: float = 0.3,
                    contacts=(False, True)) -> list[dict]:
    """Largest stable step of the ``discrete`` integrator per size, with and without ground.

    The folded Miura of :func:`miura_scene` (fold springs resting at the start, falling;
    with ``contact`` it starts 2 mm above the ground and lands), stepped ``sim_time`` s at
    each ``dt`` in turn with the runner's own instability check (NaN, MuJoCo warnings, edge
    strain > 5 %, runaway speed) every 10 steps, stopping at the first unstable step.  Each
    row also gives the real-time factor (CPU time), the fold-angle deviation from the rigid
    Miura at the end, and the fold-spring angular frequency ``omega`` of the derived-step
    rule (:func:`origami.sim.timestep.fold_omega`), so ``omega * dt`` at the stability limit
    is the evidence for the rule.
    """
    from origami.sim.sheet import moving_vertices
    from origami.sim.timestep import fold_omega

    rows = []
    for m_ in sizes:
        for contact in contacts:
            for dt in dts:
                doc = miura_scene(m_, contact=contact, layout="single", solver="CG", dt=dt)
                doc["sim"]["duration"] = sim_time
                built = build_model(load_scene(doc))
                sim = Simulation(built)
                if contact:
                    zmin = float(built.start[:, 2].min())
                    for dofs in built.vertex_qpos:
                        for adr, ax in dofs:
                            sim.data.qpos[adr] = (0.002 - zmin) * ax[2]
                    mujoco.mj_forward(built.model, sim.data)
                n = max(1, int(round(sim_time / dt)))
                ok, why, cpu = True, "", 0.0
                done = 0
                while done < n:
                    k = min(10, n - done)
                    c0 = time.process_time()
                    try:
                        sim.step(k)
                    except SimulationError as exc:
                        ok, why = False, str(exc)[:120]
                        break
                    cpu += time.process_time() - c0
                    done += k
                sc = built.scene
                w = fold_omega(sc, built.mesh, built.masses,
                               moving_vertices(sc, built.mesh.pattern.num_vertices),
                               built.fold_k)
                row = {"vertices": (m_ + 1) ** 2, "contact": contact, "dt": dt, "stable": ok,
                       "omega_fold": w, "omega_dt": w * dt,
                       "rtf": (done * dt / cpu) if cpu > 0 else None,
                       "ncon": int(sim.data.ncon), "why": why}
                if ok:
                    row["rigid_error_deg"] = _rigid_miura_error_deg(built, m_, sim.fold_angles())
                rows.append(row)
                print(f"  {row['vertices']:5d} {'ground' if contact else 'free  '} dt "
                      f"{dt * 1e3:5.1f} ms  omega dt {w * dt:8.2f}  "
                      f"{'stable' if ok else 'UNSTABLE'}  rtf "
                      f"{row['rtf'] if row['rtf'] is not None else float('nan'):6.3f}  "
                      f"rigid error {row.get('rigid_error_deg', float('nan')):.3f} deg  "
                      f"ncon {row['ncon']} {why}", flush=True)
                if not ok:
                    break
    return rows


def elastic_dt_table(youngs=(1e6, 1e8, 1e9, 1e10, 1e12),
                     dts=(1e-4, 1e-3, 5e-3, 2e-2), sim_time: float = 0.2) -> list[dict]:
    """Largest stable step of an elastic sheet (``material.in_plane = "elastic"``) as E grows.

    A 10 x 10-cell strip (``origami.validate.continuum.strip_fold``, 10 cm x 4 cm, 0.3 mm)
    pinned along one short side, sagging under gravity, stepped ``sim_time`` s with the
    runner's instability check at each ``dt`` from small to large.
    """
    from origami.validate.continuum import strip_fold

    fold = strip_fold(0.1, 0.04, 10, 4)
    x = np.array(fold["vertices_coords"])
    left = [int(v) for v in np.flatnonzero(np.isclose(x[:, 0], 0.0))]
    rows = []
    for young in youngs:
        best = None
        for dt in dts:
            doc = {"version": 1, "pattern": {"fold": fold},
                   "material": {"young": young, "thickness": 3e-4, "density": 800,
                                "face_rigidity": 1.0, "in_plane": "elastic"},
                   "joints": [{"vertices": left, "type": "pinned"}],
                   "sim": {"timestep": dt, "duration": sim_time, "record": ["positions"]}}
            sim = Simulation(load_scene(doc))
            try:
                sim.step(max(1, int(round(sim_time / dt))))
                best = dt
                ok = True
            except SimulationError:
                ok = False
            rows.append({"young": young, "dt": dt, "stable": ok})
            if not ok:
                break
        print(f"  E {young:8.0e} Pa: largest stable dt {best if best else 'none'} s "
              f"(of {', '.join(f'{d:g}' for d in dts)})", flush=True)
    return rows



def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes")
    ap.add_argument("--sections", default="dt,elastic", help="comma-separated subset of dt,elastic")
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "out",
                                                   "bench_timestep.json"),
                    help="write all rows to this JSON file (default benchmarks/out/)")
    args = ap.parse_args(argv)
    sections = set(args.sections.split(","))
    out: dict = {"load": os.getloadavg(), "mujoco": mujoco.__version__}
    if "elastic" in sections:
        print("elastic sheet: largest stable step as E grows (discrete integrator):")
        out["elastic_dt"] = elastic_dt_table()
    if "dt" in sections:
        print("largest stable step (discrete integrator, folded Miura, 0.3 s simulated):")
        out["stable_dt"] = stable_dt_table([9, 20] if args.quick else [9, 20, 31])
    out["load_after"] = os.getloadavg()
    if args.json:
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
