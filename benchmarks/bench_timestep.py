"""Largest stable timestep of the ``discrete`` integrator: the evidence for the derived step.

Sections (``--sections``, comma-separated):

``defaults``
    The inextensible sheets (``--sizes``, free and on the ground, or ``--ground-only``) at
    the step the package derives (``derive_options``) for each ``sim.duration`` of
    ``--durations`` (1 s: the step is held to ``duration / 50`` = 20 ms; 2.5 s: the step rule
    alone), landing from 2 mm.  Each row: real-time factor (CPU time of the package's
    ``Simulation.step``, checks included) and of ``mj_step`` alone, fold-angle deviation from
    the rigid Miura, largest edge strain, sink into the ground, and what limits the speed:
    MuJoCo's per-step timers (CPU time via ``mjcb_time``: constraint solver, position stage
    with kinematics / constraint making / collision, velocity, the rest of ``mj_step``, the
    runner's own checks), CG iterations, contacts and constraint rows.  The target row:
    1024 vertices on the ground, real-time factor >= 1 with fold angles within 0.5 degree.
``options``
    The 1024-vertex sheet on the ground at its derived step (2.5 s) with one MuJoCo option
    changed at a time, interleaved for ``--repeats`` rounds: elliptic cones, Newton,
    MuJoCo 4's sleeping (``mjENBL_SLEEP``), MuJoCo's default edge impedance.
``models``
    Per size (folded Miura of ``bench_sim.miura_scene``, 100, 441, 1024, 2601, 5041
    vertices, fold springs resting at the 60 degree start) and model (free, falling / landing
    on the ground from 2 mm with contact; inextensible edges / the elastic sheet, E 3 GPa),
    every step of a grid from small to large until the first unstable one.  **Stable**: the
    runner's own check (NaN, MuJoCo warnings such as a failed flex solve, edge strain above
    5 %, runaway speed) passes after every 10 steps for ``max(2 s, 20 steps)`` simulated
    (over 0.4 s, the earlier table's span, a sheet that tears at 0.7 s looked stable).
    Each row: real-time factor (CPU time), fold-angle deviation from the rigid Miura at the
    best-fitting folding parameter, largest edge strain, its growth over the second half of
    the run (``strain_growth`` > 1.2: still creeping) and sink into the ground at the end.
    The model is built anew for each step (MuJoCo precomputes a step-dependent flex
    preconditioner at compile time).  The options are the package's for the scene at that
    step (a sheet holding its shape: near-hard edges, contacts at 0.02 s).
``elastic_e``
    The elastic strip (10 x 4 cells, 10 cm x 4 cm x 0.3 mm, pinned along a short side,
    sagging 0.2 s) as E grows from 1 MPa to 1 TPa: largest stable step of the grid
    0.1 ms .. 50 ms, the derived step, the tip sag.

Usage::

    python benchmarks/bench_timestep.py --quick                            # ~4 min
    python benchmarks/bench_timestep.py --sections defaults --sizes 31 --ground-only \
        --json benchmarks/out/bench_timestep_target.json                  # ~20 s
    python benchmarks/bench_timestep.py --sections defaults,options       # ~5 min
    python benchmarks/bench_timestep.py --sections models --sizes 9,20,31 \
        --json benchmarks/out/bench_timestep_models.json                  # ~10 min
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


#: MuJoCo's timers reported per step (ms of CPU time): ``other`` is the rest of ``mj_step``
#: (the ``discrete`` integrator's implicit flex solve, passive forces, sensors).
_TIMERS = {"step": "mjTIMER_STEP", "position": "mjTIMER_POSITION",
           "kinematics": "mjTIMER_POS_KINEMATICS", "make": "mjTIMER_POS_MAKE",
           "collision": "mjTIMER_POS_COLLISION", "velocity": "mjTIMER_VELOCITY",
           "actuation": "mjTIMER_ACTUATION", "constraint": "mjTIMER_CONSTRAINT"}


def _timer_totals(d) -> dict:
    return {k: float(d.timer[int(getattr(mujoco.mjtTimer, v))].duration)
            for k, v in _TIMERS.items()}


def sweep_row(built: BuiltModel, m_: int, dt: float, sim_time: float, min_steps: int,
              contact: bool, timers: bool = False) -> dict:
    """One model at one step: run ``max(sim_time, min_steps dt)`` s with the runner's check
    every 10 steps (stable = it never fires); real-time factor from CPU time; fold-angle
    deviation from the rigid Miura, largest edge strain and ground penetration at the end.
    With ``timers``, MuJoCo's own timers (CPU time, ``mjcb_time``) give the per-step
    breakdown (``ms_per_step``: ``step`` is ``mj_step``, ``runner`` the package's checks
    and controls around it), plus CG iterations per step and the constraint counts."""
    sim = Simulation(built)
    sim.max_strain = STRAIN_LIMIT
    if contact:
        _lift_to_ground(built, sim)
    n = max(min_steps, int(round(sim_time / dt)))
    ok, why, cpu, done = True, "", 0.0, 0
    if timers:
        mujoco.set_mjcb_time(time.process_time)
        t0 = _timer_totals(sim.data)
    iters = nefc = 0
    half = None
    sleep = bool(built.model.opt.enableflags & int(mujoco.mjtEnableBit.mjENBL_SLEEP))
    awake_steps = 0
    try:
        while done < n:
            if half is None and done >= n // 2:
                half = float(np.abs(sim.edge_strain()).max())
            k = min(1 if sleep else 10, n - done)
            c0 = time.process_time()
            try:
                sim.step(k)
            except SimulationError as exc:
                ok, why = False, str(exc)[:160]
                cpu += time.process_time() - c0
                break
            cpu += time.process_time() - c0
            done += k
            awake_steps += k if sim.data.nv_awake > 0 else 0
            iters += int(sim.data.solver_niter[0]) * k
            nefc = max(nefc, int(sim.data.nefc))
    finally:
        if timers:
            t1 = _timer_totals(sim.data)
            mujoco.set_mjcb_time(None)
    row = {"vertices": (m_ + 1) ** 2, "dt": dt, "steps": done, "stable": ok,
           "rtf": (done * dt / cpu) if cpu > 0 and done else None, "why": why,
           "ncon": int(sim.data.ncon)}
    if timers and done:
        ms = {k: 1e3 * (t1[k] - t0[k]) / done for k in _TIMERS}
        ms["other"] = ms["step"] - ms["position"] - ms["velocity"] - ms["actuation"] \
            - ms["constraint"]
        ms["runner"] = 1e3 * cpu / done - ms["step"]
        row["ms_per_step"] = {k: round(v, 3) for k, v in ms.items()}
        row["rtf_mj_step"] = dt / (ms["step"] * 1e-3) if ms["step"] > 0 else None
        row["cg_iterations"] = iters / done  # sampled at the end of each chunk of 10 steps
        row["nefc_max"] = nefc
        if sleep:  # steps with some vertex awake (MuJoCo 4 sleeping)
            row["awake_steps"] = awake_steps
    if ok:
        row["rigid_error_deg"] = _rigid_miura_error_deg(built, m_, sim.fold_angles())
        row["max_edge_strain"] = float(np.abs(sim.edge_strain()).max())
        # > 1.2: the strain still grows in the second half of the run (creep)
        row["strain_growth"] = row["max_edge_strain"] / half if half else None
        if contact:
            row["penetration_mm"] = float(max(0.0, -sim.vertex_positions()[:, 2].min()) * 1e3)
    return row


def model_sweep(sizes, dts=(1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1), sim_time: float = 2.0,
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
                          f"{row.get('penetration_mm', float('nan')):6.2f} mm  growth "
                          f"{row.get('strain_growth') or float('nan'):5.2f}  ncon "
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



def default_table(sizes, durations=(1.0, 2.5), contacts=(False, True)) -> list[dict]:
    """Each size's inextensible folded Miura, free and on the ground, at the step the
    package derives (:func:`~origami.sim.timestep.derive_options`) for each
    ``sim.duration`` (a run of 1 s is held to ``duration / 50`` = 20 ms; from 2.5 s the
    step rule alone decides), with the measurements of :func:`model_sweep` and MuJoCo's
    per-step timers: the target row (1024 vertices on the ground: real-time factor >= 1,
    fold angles within 0.5 degree of the rigid Miura) and what limits it."""
    from origami.sim.timestep import derive_options

    rows = []
    for m_ in sizes:
        for contact in contacts:
            for duration in durations:
                doc = miura_scene(m_, contact=contact, layout="single", solver="CG")
                doc["sim"]["duration"] = duration
                opts = derive_options(load_scene(doc))
                built = build_model(load_scene(doc))
                row = sweep_row(built, m_, opts.timestep, duration, 1, contact, timers=True)
                row.update({"contact": contact, "in_plane": "inextensible", "default": True,
                            "duration": duration, "reason": opts.reason,
                            "omega_fold_dt": opts.omega * opts.timestep,
                            "edge_solimp": opts.edge_solimp,
                            "contact_solref": opts.contact_solref,
                            "load": os.getloadavg()[0]})
                rows.append(row)
                ms = row.get("ms_per_step", {})
                print(f"  {row['vertices']:5d} {'ground' if contact else 'free  '} "
                      f"{duration:4.1f} s: default dt {opts.timestep * 1e3:5.1f} ms "
                      f"({opts.reason}) {'stable' if row['stable'] else 'UNSTABLE'} rtf "
                      f"{row['rtf'] or float('nan'):6.3f}  rigid error "
                      f"{row.get('rigid_error_deg', float('nan')):.3f} deg  strain "
                      f"{row.get('max_edge_strain', float('nan')):.2e}  penetration "
                      f"{row.get('penetration_mm', float('nan')):.3f} mm  load "
                      f"{row['load']:.1f} {row['why']}", flush=True)
                if ms:
                    print(f"        ms/step: mj_step {ms['step']:.2f} = constraint "
                          f"{ms['constraint']:.2f} + position {ms['position']:.2f} (kinematics "
                          f"{ms['kinematics']:.2f}, make {ms['make']:.2f}, collision "
                          f"{ms['collision']:.2f}) + velocity {ms['velocity']:.2f} + other "
                          f"{ms['other']:.2f}; runner {ms['runner']:.2f}; CG iterations "
                          f"{row['cg_iterations']:.1f}, ncon {row['ncon']}, nefc "
                          f"{row['nefc_max']}", flush=True)
    return rows


def option_table(m_: int = 31, duration: float = 2.5, repeats: int = 2,
                 variants=("default", "elliptic", "newton", "sleep", "mujoco_edges",
                           "contacts_2dt"), dts=()) -> list[dict]:
    """The ``m_`` x ``m_`` sheet on the ground at its derived step with one MuJoCo option
    changed at a time, interleaved round by round (CPU time): ``default`` (the package's
    model), ``elliptic`` (elliptic friction cones: 3 rows a contact instead of the
    pyramid's 4), ``newton`` (the Newton solver), ``sleep`` (MuJoCo 4's ``mjENBL_SLEEP``:
    resting vertex bodies stop being simulated; the row reports the steps awake and
    asleep), ``mujoco_edges`` (MuJoCo's default edge ``solimp`` instead of the holding
    sheet's near-hard edges) and ``contacts_2dt`` (contact ``solref [max(0.02, 2 dt), 1]``,
    the rule of the other scenes, instead of MuJoCo's 0.02 s; ``dts`` adds steps to try it
    at).  Each row carries the measurements of :func:`sweep_row`."""
    from origami.sim.timestep import derive_options

    doc = miura_scene(m_, contact=True, layout="single", solver="CG")
    doc["sim"]["duration"] = duration
    derived = derive_options(load_scene(doc)).timestep
    runs = [(name, derived) for name in variants] + [
        (name, t) for t in dts for name in ("default", "contacts_2dt") if t != derived]
    rows = []
    for rep in range(repeats):
        for name, dt in runs[rep % len(runs):] + runs[:rep % len(runs)]:
            d = json.loads(json.dumps(doc))
            if dt != derived:
                d["sim"]["timestep"] = dt
            if name == "newton":
                d["sim"]["solver"] = "Newton"
            built = build_model(load_scene(d))
            mo = built.model
            if name == "elliptic":
                mo.opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
            elif name == "sleep":
                mo.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
            elif name == "mujoco_edges":
                for i in range(mo.neq):
                    if mo.eq_type[i] == mujoco.mjtEq.mjEQ_FLEX:
                        mo.eq_solimp[i] = [0.9, 0.95, 0.001, 0.5, 2.0]
            elif name == "contacts_2dt":
                tau = max(0.02, 2 * dt)
                mo.geom_solref[:] = [tau, 1.0]
                mo.flex_solref[:] = [tau, 1.0]
            row = sweep_row(built, m_, dt, duration, 1, True, timers=True)
            row.update({"variant": name, "round": rep, "load": os.getloadavg()[0]})
            rows.append(row)
            print(f"  {name:13s} dt {dt * 1e3:4.0f} ms {'stable' if row['stable'] else 'UNSTABLE'}"
                  f" rtf {row['rtf'] or float('nan'):6.3f}  mj_step "
                  f"{row.get('ms_per_step', {}).get('step', float('nan')):6.2f} ms  CG/Newton "
                  f"iterations {row.get('cg_iterations', float('nan')):4.1f}  nefc "
                  f"{row.get('nefc_max', 0)}  ncon at end {row['ncon']}  awake steps "
                  f"{row.get('awake_steps', row['steps'])}/{row['steps']}  rigid error "
                  f"{row.get('rigid_error_deg', float('nan')):.3f} deg  strain "
                  f"{row.get('max_edge_strain', float('nan')):.2e}  load {row['load']:.1f} "
                  f"{row['why'][:60]}", flush=True)
    return rows


def _dts_for(nv: int) -> tuple:
    """The steps tried per size (the largest sheets skip the small steps: minutes each)."""
    if nv > 4000:
        return (1e-2, 2e-2, 5e-2, 1e-1)
    if nv > 2000:
        return (5e-3, 1e-2, 2e-2, 5e-2, 1e-1)
    return (1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes")
    ap.add_argument("--sections", default="defaults,options,models,elastic_e",
                    help="comma-separated subset of defaults,options,models,elastic_e")
    ap.add_argument("--sizes", default=None,
                    help="Miura cells per side for the defaults and models tables (default "
                         "9,20,31,50,70; --quick 9,20,31 for defaults, 9,20 for models)")
    ap.add_argument("--durations", default="1,2.5",
                    help="sim.duration values (s) of the defaults table (default 1,2.5)")
    ap.add_argument("--ground-only", action="store_true",
                    help="defaults table: only the sheets on the ground")
    ap.add_argument("--in-planes", default="inextensible,elastic",
                    help="models table: in-plane models (default inextensible,elastic)")
    ap.add_argument("--option-variants", default=None,
                    help="options table: comma-separated variants (default all: default, "
                         "elliptic, newton, sleep, mujoco_edges, contacts_2dt)")
    ap.add_argument("--option-dts", default=None,
                    help="options table: further steps (s) at which default and "
                         "contacts_2dt also run, e.g. 0.025,0.03")
    ap.add_argument("--repeats", type=int, default=2,
                    help="rounds of the options table (interleaved; default 2)")
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "out",
                                                   "bench_timestep.json"),
                    help="write all rows to this JSON file (default benchmarks/out/)")
    args = ap.parse_args(argv)
    sections = set(args.sections.split(","))
    given = [int(v) for v in args.sizes.split(",")] if args.sizes else None
    out: dict = {"load": os.getloadavg(), "mujoco": mujoco.__version__,
                 "argv": sys.argv[1:] if argv is None else list(argv)}
    if "defaults" in sections:
        durations = tuple(float(v) for v in args.durations.split(","))
        print(f"the derived (default) step per size, inextensible folded Miura, sim.duration "
              f"{', '.join(f'{v:g}' for v in durations)} s:")
        out["defaults"] = default_table(given or ([9, 20, 31] if args.quick
                                                  else [9, 20, 31, 50, 70]),
                                        durations=durations,
                                        contacts=(True,) if args.ground_only else (False, True))
    if "options" in sections:
        print("the 1024-vertex sheet on the ground at its derived step, one MuJoCo option "
              "changed at a time (interleaved):")
        kw = {}
        if args.option_variants:
            kw["variants"] = tuple(args.option_variants.split(","))
        if args.option_dts:
            kw["dts"] = tuple(float(t) for t in args.option_dts.split(","))
        out["options"] = option_table(31, repeats=1 if args.quick else args.repeats, **kw)
    if "models" in sections:
        sizes = given or ([9, 20] if args.quick else [9, 20, 31, 50, 70])
        print("largest stable discrete step per size and model (folded Miura, springs at "
              "rest at the start):")
        out["models"] = model_sweep(sizes, dts_for=_dts_for,
                                    in_planes=tuple(args.in_planes.split(",")))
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
