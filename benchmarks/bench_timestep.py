"""Largest stable timestep of the ``discrete`` integrator: the evidence for the derived step.

Sections (``--sections``, comma-separated):

``models``
    Per size (folded Miura of ``bench_sim.miura_scene``, 100, 441, 1024, 2601, 5041
    vertices, fold springs resting at the 60 degree start) and model (free, falling / landing
    on the ground from 2 mm with contact; inextensible edges / the elastic sheet, E 3 GPa),
    every step of a grid from small to large until the first unstable one.  **Stable**: the
    runner's own check (NaN, MuJoCo warnings such as a failed flex solve, edge strain above
    5 %, runaway speed) passes after every 10 steps for ``max(0.4 s, 20 steps)`` simulated.
    Each row: real-time factor (CPU time), fold-angle deviation from the rigid Miura at the
    best-fitting folding parameter, largest edge strain and sink into the ground at the end.
    The model is built anew for each step (MuJoCo precomputes a step-dependent flex
    preconditioner at compile time).
``defaults``
    The inextensible sheets at the step the package derives (``derive_options``).
``elastic_e``
    The elastic strip (10 x 4 cells, 10 cm x 4 cm x 0.3 mm, pinned along a short side,
    sagging 0.2 s) as E grows from 1 MPa to 1 TPa: largest stable step of the grid
    0.1 ms .. 50 ms, the derived step, the tip sag.
(The older tables moved here from ``bench_sim.py``, a 0.3 s stable-dt table and a
four-step elastic table, are superseded by ``models`` and ``elastic_e``: over 0.3 s a
sheet that tears at 0.7 s looked stable.)

Usage::

    python benchmarks/bench_timestep.py --quick                      # ~3 min
    python benchmarks/bench_timestep.py --sections defaults,elastic_e    # ~5 min
    python benchmarks/bench_timestep.py --sections models --sizes 9,20,31 \
        --json benchmarks/out/bench_timestep_models.json             # ~10 min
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

from origami.atomic import atomic_write_text  # noqa: E402
from origami.errors import SimulationError  # noqa: E402
from origami.sim.build import BuiltModel, build_model  # noqa: E402
from origami.sim.run import Simulation  # noqa: E402
from origami.sim.scene import load_scene  # noqa: E402

#: Edge strain above which a run counts as unstable (the runner's default check is 5 %).
STRAIN_LIMIT = 0.05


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



def _lift_to_ground(built: BuiltModel, sim: Simulation, gap: float = 0.002) -> None:
    zmin = float(built.start[:, 2].min())
    for dofs in built.vertex_qpos:
        for adr, ax in dofs:
            sim.data.qpos[adr] = (gap - zmin) * ax[2]
    mujoco.mj_forward(built.model, sim.data)


def sweep_row(built: BuiltModel, m_: int, dt: float, sim_time: float, min_steps: int,
              contact: bool) -> dict:
    """One model at one step: run ``max(sim_time, min_steps dt)`` s with the runner's check
    every 10 steps (stable = it never fires); real-time factor from CPU time; fold-angle
    deviation from the rigid Miura, largest edge strain and ground penetration at the end."""
    sim = Simulation(built)
    sim.max_strain = STRAIN_LIMIT
    if contact:
        _lift_to_ground(built, sim)
    n = max(min_steps, int(round(sim_time / dt)))
    ok, why, cpu, done = True, "", 0.0, 0
    while done < n:
        k = min(10, n - done)
        c0 = time.process_time()
        try:
            sim.step(k)
        except SimulationError as exc:
            ok, why = False, str(exc)[:160]
            cpu += time.process_time() - c0
            break
        cpu += time.process_time() - c0
        done += k
    row = {"vertices": (m_ + 1) ** 2, "dt": dt, "steps": done, "stable": ok,
           "rtf": (done * dt / cpu) if cpu > 0 and done else None, "why": why,
           "ncon": int(sim.data.ncon)}
    if ok:
        row["rigid_error_deg"] = _rigid_miura_error_deg(built, m_, sim.fold_angles())
        row["max_edge_strain"] = float(np.abs(sim.edge_strain()).max())
        if contact:
            row["penetration_mm"] = float(max(0.0, -sim.vertex_positions()[:, 2].min()) * 1e3)
    return row


def model_sweep(sizes, dts=(1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1), sim_time: float = 0.4,
                min_steps: int = 20, contacts=(False, True),
                in_planes=("inextensible", "elastic"), dts_for=None) -> list[dict]:
    """Largest stable ``discrete`` step per size and model (module docs): the folded Miura of
    ``bench_sim.miura_scene`` (fold springs resting at the 60 degree start), free (falling)
    or landing on the ground, with inextensible edges or the elastic sheet (E 3 GPa), built
    at every ``dt`` (``dts_for(vertices)`` or ``dts``) from small to large, stopping at the
    first unstable one.  The model is built anew for each ``dt``: MuJoCo precomputes a
    step-dependent preconditioner of the flex (``efm0_L``) at compile time, so changing
    ``opt.timestep`` of a compiled model is not the same model.  Each row also carries the
    step the package derives for the scene and what set it."""
    from origami.sim.timestep import derive_options

    rows = []
    for m_ in sizes:
        for in_plane in in_planes:
            for contact in contacts:
                doc = miura_scene(m_, contact=contact, layout="single", solver="CG")
                doc["material"]["in_plane"] = in_plane
                doc["sim"]["duration"] = sim_time
                opts = derive_options(load_scene(doc))
                for dt in (dts_for((m_ + 1) ** 2) if dts_for else dts):
                    doc["sim"]["timestep"] = dt
                    c0 = time.process_time()
                    built = build_model(load_scene(doc))
                    build_s = time.process_time() - c0
                    row = sweep_row(built, m_, dt, sim_time, min_steps, contact)
                    row.update({"contact": contact, "in_plane": in_plane,
                                "derived_dt": opts.timestep, "derived_reason": opts.reason,
                                "build_s": round(build_s, 2), "load": os.getloadavg()[0]})
                    rows.append(row)
                    print(f"  {row['vertices']:5d} {in_plane:12s} "
                          f"{'ground' if contact else 'free  '} dt {dt * 1e3:6.1f} ms "
                          f"{'stable  ' if row['stable'] else 'UNSTABLE'} rtf "
                          f"{row['rtf'] or float('nan'):7.3f}  rigid error "
                          f"{row.get('rigid_error_deg', float('nan')):6.3f} deg  strain "
                          f"{row.get('max_edge_strain', float('nan')):.2e}  penetration "
                          f"{row.get('penetration_mm', float('nan')):6.2f} mm  ncon "
                          f"{row['ncon']} {row['why']}", flush=True)
                    if not row["stable"]:
                        break
    return rows


def elastic_e_table(youngs=(1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12),
                    dts=(1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2),
                    sim_time: float = 0.2) -> list[dict]:
    """Largest stable ``discrete`` step of an elastic strip as
    E grows, the full grid: per E every ``dt`` from small to large until the first unstable
    one, with the step the package derives for the scene and the sag of the free end."""
    from origami.sim.timestep import derive_options
    from origami.validate.continuum import strip_fold

    fold = strip_fold(0.1, 0.04, 10, 4)
    x = np.array(fold["vertices_coords"])
    left = [int(v) for v in np.flatnonzero(np.isclose(x[:, 0], 0.0))]
    tip = np.flatnonzero(np.isclose(x[:, 0], x[:, 0].max()))
    rows = []
    for young in youngs:
        best = None
        for dt in dts:
            doc = {"version": 1, "pattern": {"fold": fold},
                   "material": {"young": young, "thickness": 3e-4, "density": 800,
                                "face_rigidity": 1.0, "in_plane": "elastic"},
                   "joints": [{"vertices": left, "type": "pinned"}],
                   "sim": {"timestep": dt, "duration": sim_time, "record": ["positions"]}}
            sc = load_scene(doc)
            sim = Simulation(sc)
            c0 = time.process_time()
            try:
                sim.step(max(1, int(round(sim_time / dt))))
                ok = bool(np.isfinite(sim.data.qpos).all())
                why = ""
            except SimulationError as exc:
                ok, why = False, str(exc)[:160]
            cpu = time.process_time() - c0
            del doc["sim"]["timestep"]
            derived = derive_options(load_scene(doc)).timestep
            row = {"young": young, "dt": dt, "stable": ok, "derived_dt": derived,
                   "rtf": sim.time / cpu if cpu > 0 else None, "why": why}
            if ok:
                row["tip_sag_mm"] = float(-sim.vertex_positions()[tip, 2].mean() * 1e3)
                best = dt
            rows.append(row)
            if not ok:
                break
        print(f"  E {young:8.0e} Pa: largest stable dt {best if best else 'none'} s "
              f"(grid {dts[0]:g}..{dts[-1]:g}), derived {rows[-1]['derived_dt']:g} s",
              flush=True)
    return rows



def default_table(sizes, sim_time: float = 1.0) -> list[dict]:
    """Each size's inextensible folded Miura, free and on the ground, at the step the
    package derives (:func:`~origami.sim.timestep.derive_options`, ``sim.duration`` 1 s),
    with the same measurements as :func:`model_sweep`: the target row (1024 vertices on
    the ground: real-time factor >= 1, fold angles within 0.5 degree of the rigid Miura)."""
    from origami.sim.timestep import derive_options

    rows = []
    for m_ in sizes:
        for contact in (False, True):
            doc = miura_scene(m_, contact=contact, layout="single", solver="CG")
            doc["sim"]["duration"] = sim_time
            opts = derive_options(load_scene(doc))
            built = build_model(load_scene(doc))
            row = sweep_row(built, m_, opts.timestep, sim_time, 1, contact)
            row.update({"contact": contact, "in_plane": "inextensible", "default": True,
                        "reason": opts.reason, "omega_fold_dt": opts.omega * opts.timestep,
                        "load": os.getloadavg()[0]})
            rows.append(row)
            print(f"  {row['vertices']:5d} {'ground' if contact else 'free  '} default dt "
                  f"{opts.timestep * 1e3:5.1f} ms ({opts.reason}) "
                  f"{'stable' if row['stable'] else 'UNSTABLE'} rtf "
                  f"{row['rtf'] or float('nan'):6.3f}  rigid error "
                  f"{row.get('rigid_error_deg', float('nan')):.3f} deg  strain "
                  f"{row.get('max_edge_strain', float('nan')):.2e}  load "
                  f"{row['load']:.1f} {row['why']}", flush=True)
    return rows

def _dts_for(nv: int) -> tuple:
    """The steps tried per size (the largest sheets skip the small steps: minutes each)."""
    if nv > 4000:
        return (1e-2, 5e-2)
    if nv > 2000:
        return (5e-3, 1e-2, 2e-2, 5e-2, 1e-1)
    return (1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes")
    ap.add_argument("--sections", default="defaults,models,elastic_e",
                    help="comma-separated subset of defaults,models,elastic_e")
    ap.add_argument("--sizes", default=None,
                    help="Miura cells per side for the models table (default 9,20,31,50,70; "
                         "--quick 9,20)")
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "out",
                                                   "bench_timestep.json"),
                    help="write all rows to this JSON file (default benchmarks/out/)")
    args = ap.parse_args(argv)
    sections = set(args.sections.split(","))
    out: dict = {"load": os.getloadavg(), "mujoco": mujoco.__version__}
    if "defaults" in sections:
        print("the derived (default) step per size, inextensible folded Miura, 1 s:")
        out["defaults"] = default_table([9, 20] if args.quick else [9, 20, 31, 50])
    if "models" in sections:
        sizes = ([int(v) for v in args.sizes.split(",")] if args.sizes
                 else ([9, 20] if args.quick else [9, 20, 31, 50, 70]))
        print("largest stable discrete step per size and model (folded Miura, springs at "
              "rest at the start):")
        out["models"] = model_sweep(sizes, dts_for=_dts_for)
    if "elastic_e" in sections:
        print("elastic strip: largest stable discrete step as E grows (full grid):")
        out["elastic_e"] = elastic_e_table((1e6, 1e9, 1e12) if args.quick else
                                           (1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12))
    out["load_after"] = os.getloadavg()
    if args.json:
        atomic_write_text(args.json, json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
