"""Simulation speed: steps/s and real-time factor vs sheet size, layout, solver and contact.

Sheets are Miura-ori patterns (quads triangulated, so every face has a bending diagonal and
every crease is a fold) with ``(m + 1)^2`` vertices from 9 to 5041, pre-folded to 60 degrees,
fold springs holding the shape, falling under gravity, all at dt = 1 ms (the derived step of
these scenes is smaller; a common step makes the sizes comparable).  ``contact`` adds a
ground plane the sheet lands on (it starts 2 mm above it).  Each configuration is compiled
once, stepped ``warmup`` steps, then timed over ``steps`` steps with
``mj_step(m, d, steps)`` (MuJoCo's own loop, no Python per step; best of 2).  The growth
exponent is the slope of log(time per step) against log(vertices) between consecutive sizes.
Newton runs only up to 441 vertices (slower than CG everywhere, and from 441 vertices MuJoCo
warns that the flex stiffness is too ill-conditioned for its solve), ``per_face`` up to 1024.

The lean-model section compares the scene's lean model against the same sheet with what a
naive builder would leave in: collision detection on (a far-away ground plane and colliding
flex), the energy flag, and pinned vertices as bodies whose slide joints are held by
equality constraints.

The face-rigidity section measures what stiffer faces cost (derived timestep per integrator,
steps/s and stability at the derived step, 1 ms and 10 ms) and what they buy (fold error of
the servo-driven 3 x 3 Miura of ``analysis.driving`` against rigid theory); it is the
evidence for ``origami.sim.scene.DEFAULT_FACE_RIGIDITY``.

Usage::

    python benchmarks/bench_sim.py            # full table (several minutes on 2 cores)
    python benchmarks/bench_sim.py --quick    # small sizes only (~20 s)
    python benchmarks/bench_sim.py --json out.json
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

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

from origami.atomic import atomic_write_text  # noqa: E402
from origami.errors import SimulationError  # noqa: E402
from origami.sim.build import (  # noqa: E402
    BuiltModel,
    SheetMesh,
    build_model,
    build_spec,
    derive_options,
    triangulate_sheet,
)
from origami.sim.run import Simulation  # noqa: E402
from origami.sim.scene import load_scene  # noqa: E402


def miura_scene(m: int, *, contact: bool, layout: str, solver: str, dt: float | None = None,
                pinned: bool = False) -> dict:
    a = 0.2 / m
    doc = {
        "version": 1,
        "name": f"miura{m}",
        "pattern": {"library": "miura_ori", "params": {"m": m, "n": m, "a": a, "b": a,
                                                        "sector_angle": 60.0,
                                                        "fold_angle": 60.0}},
        "shape": {"offset": [0, 0, 0.05]},
        "material": {"young": 3e9, "thickness": 3e-4, "density": 800, "face_rigidity": 10},
        "folds": {"default": {"model": "spring", "stiffness": 1e-4 * a / 0.02}},
        "sim": {"layout": layout, "solver": solver, "record": ["positions"]},
    }
    if contact:
        doc["ground"] = {"height": 0.0}
    if pinned:
        doc["joints"] = [{"vertices": list(range(m + 1)), "type": "pinned"}]
    if dt is not None:
        doc["sim"]["timestep"] = dt
    return doc


def _best_wall(m, d, steps: int, repeats: int = 2) -> float:
    """Best of ``repeats`` timings of ``steps`` steps from the same state (the machine is
    shared, so the minimum is the least disturbed measurement)."""
    state = mujoco.MjData(m)
    mujoco.mj_copyData(state, m, d)
    best = math.inf
    for _ in range(repeats):
        mujoco.mj_copyData(d, m, state)
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, steps)
        best = min(best, time.perf_counter() - t0)
    return best


def time_steps(built: BuiltModel, steps: int, warmup: int, check: bool = True) -> dict:
    m = built.model
    sim = Simulation(built)
    if built.ground_geom >= 0:
        # start the sheet just above the ground so it lands during the timed steps
        zmin = float(built.start[:, 2].min())
        for dofs in built.vertex_qpos:
            for adr, ax in dofs:
                sim.data.qpos[adr] = (0.002 - zmin) * ax[2]
        mujoco.mj_forward(m, sim.data)
    d = sim.data
    mujoco.mj_step(m, d, warmup)
    wall = _best_wall(m, d, steps)
    ok = True
    if check:
        sim.steps = warmup + steps
        try:
            sim.check()
        except SimulationError:
            ok = False
    return {"steps_per_s": steps / wall, "rtf": steps * m.opt.timestep / wall,
            "us_per_step": 1e6 * wall / steps, "ncon": int(d.ncon), "stable": ok,
            "dt": float(m.opt.timestep), "nv": int(m.nv)}


def size_table(sizes, layouts, solvers, contacts, steps_for) -> list[dict]:
    rows = []
    for m_ in sizes:
        for layout in layouts:
            if layout == "per_face" and (m_ + 1) ** 2 > 1100:
                continue  # thousands of flexes; slower than single at every size measured
            for solver in solvers:
                if solver == "Newton" and (m_ + 1) ** 2 > 500:
                    continue  # Newton is slower everywhere and unstable from 441 vertices
                for contact in contacts:
                    scene = load_scene(miura_scene(m_, contact=contact, layout=layout,
                                                   solver=solver, dt=1e-3))
                    t0 = time.perf_counter()
                    built = build_model(scene)
                    compile_s = time.perf_counter() - t0
                    n = steps_for((m_ + 1) ** 2)
                    r = time_steps(built, n, max(5, n // 10))
                    row = {"vertices": (m_ + 1) ** 2, "layout": layout, "solver": solver,
                           "contact": contact, "compile_s": round(compile_s, 3), **r}
                    rows.append(row)
                    print(f"{row['vertices']:5d} {layout:8s} {solver:6s} "
                          f"{'contact' if contact else 'free   '} "
                          f"{row['steps_per_s']:9.1f} steps/s  rtf {row['rtf']:7.2f}  "
                          f"dt {row['dt']:.0e}  ncon {row['ncon']:4d}  "
                          f"{'stable' if row['stable'] else 'UNSTABLE'}  compile "
                          f"{compile_s:.2f} s", flush=True)
    return rows


def growth(rows) -> dict:
    out = {}
    keys = {(r["layout"], r["solver"], r["contact"]) for r in rows}
    for k in sorted(keys):
        rs = sorted([r for r in rows if (r["layout"], r["solver"], r["contact"]) == k],
                    key=lambda r: r["vertices"])
        ex = []
        for a, b in zip(rs, rs[1:], strict=False):
            ex.append(round(math.log(b["us_per_step"] / a["us_per_step"])
                            / math.log(b["vertices"] / a["vertices"]), 2))
        out[f"{k[0]}/{k[1]}/{'contact' if k[2] else 'free'}"] = ex
    return out


def lean_vs_bloated(m_: int, steps: int) -> list[dict]:
    """What leaving unused elements out buys (same sheet, pinned first row, no ground)."""
    scene = load_scene(miura_scene(m_, contact=False, layout="single", solver="CG",
                                   pinned=True, dt=1e-3))
    rows = []
    lean = build_model(scene)
    rows.append({"variant": "lean", **time_steps(lean, steps, steps // 10, check=False)})

    def bloated(kind):
        sc = scene
        if kind == "pinned as jointed bodies":
            doc = miura_scene(m_, contact=False, layout="single", solver="CG", pinned=False,
                              dt=1e-3)
            sc = load_scene(doc)
        spec, info = build_spec(sc)
        if kind == "collision detection on":
            g = spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.1],
                                        pos=[0, 0, -10])
            g.contype, g.conaffinity = 1, 1
            for f in spec.flexes:
                f.contype, f.conaffinity = 1, 1
            spec.option.disableflags = int(spec.option.disableflags
                                           & ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT))
        elif kind == "energy flag on":
            spec.option.enableflags = int(mujoco.mjtEnableBit.mjENBL_ENERGY)
        elif kind == "pinned as jointed bodies":
            for v in range(m_ + 1):
                for ax in "xyz":
                    spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=f"v{v}_{ax}")
        m = spec.compile()
        built = BuiltModel(**{**lean.__dict__, "model": m, "spec": spec})
        # same fold edits (the flex is identical: vertex order and elements unchanged)
        built.apply_edits()
        d = mujoco.MjData(m)
        mujoco.mj_step(m, d, steps // 10)
        wall = _best_wall(m, d, steps)
        return {"variant": kind, "steps_per_s": steps / wall,
                "rtf": steps * m.opt.timestep / wall, "us_per_step": 1e6 * wall / steps,
                "nv": int(m.nv), "neq": int(m.neq)}

    for kind in ("collision detection on", "energy flag on", "pinned as jointed bodies"):
        rows.append(bloated(kind))
    base = rows[0]["steps_per_s"]
    for r in rows:
        r["relative_speed"] = round(r["steps_per_s"] / base, 3)
        print(f"  {r['variant']:26s} {r['steps_per_s']:9.1f} steps/s  x{r['relative_speed']:.2f}",
              flush=True)
    return rows


def fold_model_cost(m_: int, steps: int) -> list[dict]:
    """Free folds vs springs resting at the folded start (same falling Miura sheet).

    MuJoCo's bending with a non-zero rest dihedral exerts in-plane forces at rest (zero
    torque about the fold) that the edge constraints must cancel every step; this shows
    what that costs the constraint solver.
    """
    rows = []
    for model in ("free", "spring"):
        doc = miura_scene(m_, contact=False, layout="single", solver="CG", dt=1e-3)
        if model == "free":
            doc["folds"] = {"default": {"model": "free"}}
        built = build_model(load_scene(doc))
        m = built.model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        residual = float(abs(d.qfrc_spring).max())
        mujoco.mj_step(m, d, steps // 10)
        wall = _best_wall(m, d, steps)
        mujoco.mj_step(m, d, 1)
        rows.append({"folds": model, "steps_per_s": steps / wall,
                     "solver_iterations": int(d.solver_niter[0]),
                     "rest_force_N": residual})
        print(f"  folds {model:6s} {steps / wall:9.1f} steps/s  CG iterations/step "
              f"{int(d.solver_niter[0]):3d}  largest force at rest {residual:.2e} N", flush=True)
    return rows


def face_rigidity_cost(m_: int, steps: int, factors=(1, 10, 100, 1000, 10000)) -> list[dict]:
    """What stiffer faces cost: derived timestep, steps/s and stability per face_rigidity.

    The falling Miura sheet (``miura_scene``) at its derived timestep and at fixed 1 ms /
    10 ms steps with the default ``discrete`` integrator, the derived step of the explicit
    integrators (which must resolve face bending), and the accuracy that buys: the largest
    fold-angle error against rigid theory of the servo-driven 3 x 3 Miura of
    ``analysis.driving`` (a servo pushing a corner vertex, the load that bends faces).
    """
    from analysis.driving import Settings, run_driving

    rows = []
    for f in factors:
        doc = miura_scene(m_, contact=False, layout="single", solver="CG")
        doc["material"]["face_rigidity"] = float(f)
        row: dict = {"face_rigidity": f}
        sc = load_scene(doc)
        row["dt_derived"] = derive_options(sc)["timestep"]
        for integ in ("euler", "rk4"):
            row[f"dt_derived_{integ}"] = derive_options(sc.replace(sim={"integrator": integ}))[
                "timestep"]
        for label, dt in (("derived", None), ("1ms", 1e-3), ("10ms", 1e-2)):
            sc_dt = sc if dt is None else sc.replace(sim={"timestep": dt})
            r = time_steps(build_model(sc_dt), steps, steps // 10)
            row[f"steps_per_s_{label}"] = r["steps_per_s"]
            row[f"stable_{label}"] = r["stable"]
        drv = run_driving("miura", Settings(face_rigidity=float(f)), duration=1.0)
        row["miura_servo_error_deg"] = drv.max_error_deg
        row["miura_servo_steps_per_s"] = drv.steps / drv.wall_time_s
        rows.append(row)
        print(f"  face_rigidity {f:6g}: dt {row['dt_derived']:.0e} s (euler "
              f"{row['dt_derived_euler']:.0e}, rk4 {row['dt_derived_rk4']:.0e}); "
              f"{row['steps_per_s_derived']:8.0f} steps/s derived, "
              f"{row['steps_per_s_1ms']:8.0f} at 1 ms, {row['steps_per_s_10ms']:8.0f} at 10 ms "
              f"(stable {row['stable_derived']}/{row['stable_1ms']}/{row['stable_10ms']}); "
              f"servo-driven Miura error {drv.max_error_deg:.3f} deg "
              f"({row['miura_servo_steps_per_s']:.0f} steps/s)", flush=True)
    return rows


# ----------------------------------------------------------------------------- raw baseline
def raw_flat_sheet(built: BuiltModel, flat: SheetMesh) -> mujoco.MjModel:
    """A raw MuJoCo 4 flex sheet of the same mesh, flat, built without the package.

    The same triangles and vertex masses as ``built``; one body per vertex with three slide
    joints; one ``dim=2`` flex with MuJoCo's own compile-time bending (``elastic2d`` bend, the
    package's face Young's modulus, Poisson ratio and thickness); an ``<equality><flex>`` with
    the package's edge solref; the same integrator, solver, iterations, step and gravity; no
    contact.  Flat (``flat``: the :class:`~origami.sim.build.SheetMesh` of the same pattern
    unfolded, with the same triangles), because MuJoCo's compile-time bending of a folded
    sheet has negative stiffness past 90 degree dihedrals (see
    ``/work/shared/notes/sim-performance.md``).
    """
    mesh, sc = built.mesh, built.scene
    if not np.array_equal(flat.triangles, mesh.triangles):
        raise ValueError("the flat mesh does not have the package model's triangles")
    ref = flat.pattern.vertices_coords
    spec = mujoco.MjSpec()
    o = spec.option
    src = built.model.opt
    o.timestep, o.integrator, o.solver = src.timestep, src.integrator, src.solver
    o.iterations, o.tolerance = src.iterations, src.tolerance
    o.gravity = list(src.gravity)
    o.disableflags = int(mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_REFSAFE)
    names = []
    for v in range(len(ref)):
        b = spec.worldbody.add_body(name=f"r{v}", pos=ref[v].tolist(),
                                    mass=float(built.masses[v]), ipos=[0, 0, 0],
                                    inertia=[1e-9, 1e-9, 1e-9])
        for ax in ((1, 0, 0), (0, 1, 0), (0, 0, 1)):
            b.add_joint(type=mujoco.mjtJoint.mjJNT_SLIDE, axis=list(ax))
        names.append(f"r{v}")
    mat = sc.material
    fl = spec.add_flex(name="raw", dim=2, radius=0.001, vertbody=names, vert=[0.0] * 3 * len(ref),
                       elem=mesh.triangles.ravel().tolist(), young=mat.young * mat.face_rigidity,
                       poisson=mat.poisson, thickness=mat.thickness, damping=mat.damping,
                       elastic2d=1)
    fl.contype = fl.conaffinity = 0
    spec.add_equality(type=mujoco.mjtEq.mjEQ_FLEX, name1="raw",
                      solref=list(built.options["edge_solref"]))
    return spec.compile()


def _model_structure(m: mujoco.MjModel) -> dict:
    """What sets the cost of a step besides the state: element counts and solver options."""
    counts = ("nq", "nv", "nbody", "njnt", "ngeom", "nu", "nsensor", "neq", "nflex",
              "nflexvert", "nflexedge", "nflexelem", "ntendon", "nefm0L")
    opts = ("timestep", "integrator", "solver", "iterations", "tolerance", "ls_iterations",
            "cone", "jacobian", "disableflags", "enableflags", "noslip_iterations")
    out = {k: int(getattr(m, k)) for k in counts}
    out.update({k: float(getattr(m.opt, k)) for k in opts})
    out["flex_contype"] = m.flex_contype.tolist()
    out["dof_damping"] = float(np.abs(m.dof_damping).max(initial=0.0))
    out["eq_solref"] = m.eq_solref.tolist()
    return out


def _cg_iterations(m, d, n: int) -> float:
    """Mean solver iterations per step over ``n`` steps (stepped one by one, not timed)."""
    total = 0
    for _ in range(n):
        mujoco.mj_step(m, d)
        total += int(d.solver_niter[0])
    return total / n


def baseline_table(sizes, steps_for, rounds: int = 5) -> list[dict]:
    """Package vs raw flat flex sheet of the same mesh, in the same run, interleaved.

    For each size: whole package build time (CPU), the package's derived timestep for the
    scene, steps/s of ``mj_step(m, d, n)`` from CPU time for both models at dt = 1 ms
    (``rounds`` interleaved rounds, the order swapped every round, medians), the ratio, and
    the mean CG iterations per step of each.
    """
    import statistics

    rows = []
    for m_ in sizes:
        doc = miura_scene(m_, contact=False, layout="single", solver="CG", dt=1e-3)
        scene = load_scene(doc)
        c0 = time.process_time()
        built = build_model(scene)
        build_s = time.process_time() - c0
        dt_derived = derive_options(load_scene({**doc, "sim": {
            k: v for k, v in doc["sim"].items() if k != "timestep"}}))["timestep"]
        flat_doc = miura_scene(m_, contact=False, layout="single", solver="CG", dt=1e-3)
        flat_doc["pattern"]["params"]["fold_angle"] = 0.0
        raw = raw_flat_sheet(built, triangulate_sheet(load_scene(flat_doc).pattern))
        n = steps_for((m_ + 1) ** 2)
        models = {"package": built.model, "raw": raw}
        datas, states = {}, {}
        for key, mm in models.items():
            d = mujoco.MjData(mm)
            mujoco.mj_step(mm, d, max(5, n // 10))
            datas[key] = d
            states[key] = mujoco.MjData(mm)
            mujoco.mj_copyData(states[key], mm, d)
        rates: dict[str, list[float]] = {"package": [], "raw": []}
        paired = []  # package/raw of each round: both measured back to back, same load
        for r in range(rounds):
            order = ("package", "raw") if r % 2 == 0 else ("raw", "package")
            for key in order:
                mm, d = models[key], datas[key]
                mujoco.mj_copyData(d, mm, states[key])
                c0 = time.process_time()
                mujoco.mj_step(mm, d, n)
                rates[key].append(n / max(time.process_time() - c0, 1e-9))
            paired.append(rates["package"][-1] / rates["raw"][-1])
        iters = {}
        for key, mm in models.items():
            d = datas[key]
            mujoco.mj_copyData(d, mm, states[key])
            iters[key] = _cg_iterations(mm, d, min(n, 50))
        pkg, rw = statistics.median(rates["package"]), statistics.median(rates["raw"])
        ratio = statistics.median(paired)
        row = {"vertices": (m_ + 1) ** 2, "package_steps_per_s": round(pkg, 1),
               "raw_steps_per_s": round(rw, 1), "ratio": round(ratio, 3),
               "ratio_of_medians": round(pkg / rw, 3),
               "ratio_min": round(min(paired), 3), "ratio_max": round(max(paired), 3),
               "same_structure": _model_structure(built.model) == _model_structure(raw),
               "package_cg_iterations": round(iters["package"], 2),
               "raw_cg_iterations": round(iters["raw"], 2), "build_s": round(build_s, 3),
               "dt_derived": dt_derived, "steps": n, "rounds": rounds}
        rows.append(row)
        print(f"{row['vertices']:5d} package {pkg:9.1f}  raw {rw:9.1f}  ratio {ratio:5.2f} "
              f"({min(paired):.2f}..{max(paired):.2f})  "
              f"CG it {iters['package']:5.1f} / {iters['raw']:4.1f}  build {build_s:6.2f} s  "
              f"derived dt {dt_derived:.0e} s", flush=True)
    return rows


def corner_driven_accuracy(cells=(3, 9), duration: float = 1.0) -> list[dict]:
    """Fold-angle error of the corner-driven Miura (``analysis.driving``) against rigid
    theory, at the package defaults, for ``n x n`` cells (the 3 x 3 case of the
    error-against-time benchmark, and larger sheets by changing its cell count)."""
    import analysis.driving as drv

    rows = []
    keep = drv.MIURA_CELLS
    try:
        for n in cells:
            drv.MIURA_CELLS = (n, n)
            r = drv.run_driving("miura", drv.PACKAGE_DEFAULTS, duration=duration)
            rows.append({"cells": n, "max_error_deg": r.max_error_deg,
                         "rms_error_deg": r.rms_error_deg, "steps": r.steps,
                         "stable": r.stable, "wall_time_s": r.wall_time_s})
            print(f"  Miura {n}x{n} corner-driven: max error {r.max_error_deg:.4f} deg "
                  f"(rms {r.rms_error_deg:.4f}), {r.steps} steps, stable {r.stable}",
                  flush=True)
    finally:
        drv.MIURA_CELLS = keep
    return rows


_BUILD_CHILD = """
import json, sys, time
sys.path.insert(0, "benchmarks")
from bench_sim import miura_scene
from origami.sim.build import build_model, build_spec
from origami.sim.scene import load_scene
# warm-up: a small build first, so that the timed one pays no first-use imports (a
# lazily imported module would otherwise count in one tree and not in the other)
build_model(load_scene(miura_scene(3, contact=False, layout="single", solver="CG", dt=1e-3)))
scene = load_scene(miura_scene({m}, contact=False, layout="single", solver="CG", dt=1e-3))
c0 = time.process_time()
built = build_model(scene)
build_s = time.process_time() - c0
c0 = time.process_time()
spec, _ = build_spec(scene)
spec_s = time.process_time() - c0
c0 = time.process_time()
spec.compile()
compile_s = time.process_time() - c0
print(json.dumps({{"build_s": build_s, "spec_s": spec_s, "compile_s": compile_s,
                  "nefm0L": int(built.model.nefm0L)}}))
"""


def _build_in_child(python: str, cwd: str, m_: int) -> dict:
    """One whole build (then ``build_spec`` and ``MjSpec.compile`` alone) of the ``m_`` x
    ``m_`` Miura in a fresh child process of the tree at ``cwd``: CPU seconds."""
    import subprocess

    r = subprocess.run([python, "-c", _BUILD_CHILD.format(m=m_)], check=True,
                       capture_output=True, text=True, cwd=cwd)
    return json.loads(r.stdout.strip().splitlines()[-1])


def build_time_table(sizes, before: str | None = None, rounds: int = 1) -> dict:
    """Whole build (scene -> compiled model with bending edits) CPU time per size and the
    growth exponent between the smallest and the largest size; ``build_spec`` and
    ``MjSpec.compile`` alone beside it, and the non-zeros of MuJoCo's constant bending factor
    (``nefm0L``).  Each build runs in a fresh child process after a warm-up build of a 3 x 3
    sheet (first-use imports are not counted; the command section has them); with
    ``before`` (another checkout with its own ``.venv``) the two trees alternate, round by
    round, and the rows give both (medians)."""
    import statistics

    here = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
    trees = {"after": (sys.executable, here)}
    if before:
        trees["before"] = (os.path.join(before, ".venv", "bin", "python"), before)
    rows = []
    for m_ in sizes:
        got: dict = {k: [] for k in trees}
        for r in range(rounds):
            names = list(trees) if r % 2 == 0 else list(trees)[::-1]
            for name in names:
                got[name].append(_build_in_child(*trees[name], m_))
        nv = (m_ + 1) ** 2
        row: dict = {"vertices": nv}
        for name, runs in got.items():
            med = {k: round(statistics.median(x[k] for x in runs), 3)
                   for k in ("build_s", "spec_s", "compile_s")}
            med["nefm0L"] = runs[0]["nefm0L"]
            if name == "after":
                row.update(med)
            else:
                row["before"] = med
        text = (f"  {nv:6d} vertices: whole build {row['build_s']:6.2f} s (spec "
                f"{row['spec_s']:5.2f} s, MjSpec.compile {row['compile_s']:5.2f} s, factor "
                f"{row['nefm0L'] / 1e6:.2f} M)")
        if before:
            b = row["before"]
            row["build_ratio_after_before"] = round(row["build_s"] / b["build_s"], 3)
            text += (f"; before {b['build_s']:6.2f} s (compile {b['compile_s']:5.2f} s, "
                     f"factor {b['nefm0L'] / 1e6:.2f} M): after/before "
                     f"{row['build_ratio_after_before']:.2f}")
        rows.append(row)
        print(text, flush=True)
    a, b = rows[0], rows[-1]
    k = math.log(b["build_s"] / a["build_s"]) / math.log(b["vertices"] / a["vertices"])
    out = {"rows": rows, "exponent": round(k, 3), "load": os.getloadavg()}
    msg = f"  growth exponent {a['vertices']}..{b['vertices']} vertices: {k:.2f}"
    if before:
        kb = math.log(b["before"]["build_s"] / a["before"]["build_s"]) / math.log(
            b["vertices"] / a["vertices"])
        out["exponent_before"] = round(kb, 3)
        msg += f" (before {kb:.2f})"
    print(msg)
    return out


def _run_command(python: str, cwd: str, extra: list,
                 env: dict | None = None) -> tuple[float, float, float]:
    """One ``python -m origami simulate`` in a child process: (wall s, CPU s, the summary's
    real-time factor).  ``cwd`` is the tree whose package the child imports; ``env`` the
    child's environment (default: this one)."""
    import resource
    import subprocess
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        w0 = time.perf_counter()
        subprocess.run([python, "-m", "origami", "simulate", "-o", tmp, *extra], check=True,
                       capture_output=True, cwd=cwd, env=env)
        wall = time.perf_counter() - w0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime
        with open(os.path.join(tmp, "summary.json"), encoding="utf-8") as fh:
            rtf = json.load(fh)["realtime_factor"]
    return wall, cpu, rtf


def _cached_bytecode_env(prefix: str) -> dict:
    """This environment with bytecode written to and read from ``prefix``
    (``PYTHONPYCACHEPREFIX``; ``PYTHONDONTWRITEBYTECODE`` removed): what a user's install
    does after its first run, without writing ``__pycache__`` into the tree."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = prefix
    return env


def _command_rows(out: dict, trees: dict, envs: dict, repeats: int) -> None:
    """The three command variants of :func:`command_timing`, interleaved, into ``out``."""
    import statistics

    variants = (("no_render", ["--no-render"], None), ("with_render", [], None),
                ("with_render_bytecode_cached", [], envs))
    for label, extra, env in variants:
        runs: dict = {k: ([], [], []) for k in trees}
        for i in range(repeats):
            names = list(trees) if i % 2 == 0 else list(trees)[::-1]
            for name in names:
                for acc, v in zip(runs[name], _run_command(*trees[name], extra,
                                                           env and env[name]), strict=True):
                    acc.append(v)
        row: dict = {"bytecode_cached": True} if env else {}
        for name, (walls, cpus, rtf_wall) in runs.items():
            row[name] = {"wall_s": round(statistics.median(walls), 3),
                         "cpu_s": round(statistics.median(cpus), 3),
                         "wall_all": [round(w, 3) for w in walls],
                         "cpu_all": [round(c, 3) for c in cpus],
                         "summary_realtime_factor_wall": statistics.median(rtf_wall)}
        # the tree's own figures at the top level too (the README reads these keys)
        row.update({k: v for k, v in row["after"].items()})
        text = f"wall {row['wall_s']:.2f} s, CPU {row['cpu_s']:.2f} s"
        if "before" in row:
            b = row["before"]
            row["cpu_ratio_after_before"] = round(row["cpu_s"] / b["cpu_s"], 3)
            row["wall_ratio_after_before"] = round(row["wall_s"] / b["wall_s"], 3)
            text += (f"; before: wall {b['wall_s']:.2f} s, CPU {b['cpu_s']:.2f} s; after/"
                     f"before CPU {row['cpu_ratio_after_before']:.2f}, wall "
                     f"{row['wall_ratio_after_before']:.2f}")
        out[label] = row
        print(f"  origami simulate ({label}): {text} (medians of {repeats}, interleaved)",
              flush=True)


def command_timing(repeats: int = 3, before: str | None = None) -> dict:
    """The default ``origami simulate`` (the seed-paper main scene): the whole command's wall
    and CPU time (a child process, ``--no-render`` and with the final image), and the
    real-time factor of the run itself from CPU time (``simulate`` in this process) next to
    the command's own wall-clock figure (its ``summary.json``).  The README's real-time
    factor comes from this file.

    ``before`` is another checkout of the package with its own ``.venv`` (e.g. the tree this
    branch started from): its command runs interleaved with this tree's, round by round
    (the order alternating), and the rows give both and their ratio.  The children of
    ``no_render`` and ``with_render`` inherit this environment as it is (with
    ``PYTHONDONTWRITEBYTECODE=1`` and no ``__pycache__`` the package's own modules are
    compiled from source in every run; ``bytecode_cached`` says which);
    ``with_render_bytecode_cached`` runs with the bytecode cached in a temporary
    ``PYTHONPYCACHEPREFIX`` per tree, filled by one untimed warm-up run (what a user's
    install does from its second run on)."""
    import statistics

    from origami.sim.run import simulate
    from origami.sim.scene import builtin_scene_path

    here = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
    trees = {"after": (sys.executable, here)}
    if before:
        trees["before"] = (os.path.join(before, ".venv", "bin", "python"), before)
    import shutil
    import tempfile

    out: dict = {"bytecode_cached": not os.environ.get("PYTHONDONTWRITEBYTECODE"),
                 "trees": {k: v[1] for k, v in trees.items()}, "load_start": os.getloadavg()}
    # the third variant: the image, with the package's bytecode cached in a temporary
    # PYTHONPYCACHEPREFIX per tree (filled by one warm-up run each, not timed)
    caches = {k: tempfile.mkdtemp(prefix=f"pyc-{k}-") for k in trees}
    envs = {k: _cached_bytecode_env(caches[k]) for k in trees}
    try:
        for name in trees:
            _run_command(*trees[name], ["--no-render"], envs[name])
        _command_rows(out, trees, envs, repeats)
    finally:
        for c in caches.values():
            shutil.rmtree(c, ignore_errors=True)
    scene = load_scene(builtin_scene_path("main_scene"))
    cpu = []
    for _ in range(repeats):
        c0 = time.process_time()
        res = simulate(scene)
        cpu.append(time.process_time() - c0)
    dur = float(res.summary["duration"])
    out["main_scene"] = {"duration_s": dur, "steps": res.summary["steps"],
                         "timestep": res.summary["timestep"],
                         "simulate_cpu_s": round(statistics.median(cpu), 3),
                         "realtime_factor_cpu": round(dur / statistics.median(cpu), 2)}
    print(f"  main_scene: {dur:g} s simulated in {statistics.median(cpu):.2f} s CPU "
          f"(build, run, records, checks): real-time factor {dur / statistics.median(cpu):.2f}",
          flush=True)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes, fewer steps")
    ap.add_argument("--sections",
                    default="baseline,build,accuracy,sizes,lean,folds,faces,command",
                    help="comma-separated subset of baseline,build,accuracy,sizes,lean,folds,faces,"
                         "command (the stable-dt tables are in bench_timestep.py)")
    ap.add_argument("--baseline-sizes", default=None,
                    help="Miura cells per side for the baseline table (default 9,20,31 "
                         "or 9,20 with --quick; 50,70 add 2601 and 5041 vertices)")
    ap.add_argument("--before", default=None,
                    help="another checkout with its own .venv (e.g. /work/wt/before): the "
                         "build and command sections time it interleaved with this tree")
    ap.add_argument("--repeats", type=int, default=None,
                    help="rounds of the command section (default 3, 2 with --quick) and of the "
                         "build section (default 1)")
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "out",
                                                   "bench_sim.json"),
                    help="write all rows to this JSON file (default benchmarks/out/)")
    args = ap.parse_args(argv)
    sections = set(args.sections.split(","))
    out: dict = {"load": os.getloadavg(), "mujoco": mujoco.__version__}
    if args.quick:
        sizes = [2, 9, 31]

        def steps_for(nv):
            return 400 if nv < 200 else 100
    else:
        sizes = [2, 9, 20, 31, 50, 70]
        def steps_for(nv):
            return 2000 if nv < 200 else (400 if nv < 1100 else 60)
    if "baseline" in sections:
        bsizes = ([int(x) for x in args.baseline_sizes.split(",")] if args.baseline_sizes
                  else ([9, 20] if args.quick else [9, 20, 31]))
        print("package vs raw flat MuJoCo flex sheet (same mesh, dt 1 ms, no contact, CPU "
              "time, interleaved medians):")
        out["baseline"] = baseline_table(
            bsizes, lambda nv: 1000 if nv < 200 else (200 if nv < 1100 else 40),
            rounds=3 if args.quick else 9)
    if "build" in sections:
        print("build time (CPU) against size:")
        out["build"] = build_time_table([9, 20, 31] if args.quick else [9, 20, 31, 50, 70, 99],
                                        before=args.before, rounds=args.repeats or 1)
    if "accuracy" in sections:
        print("corner-driven Miura against rigid theory (package defaults):")
        out["accuracy"] = corner_driven_accuracy((3,) if args.quick else (3, 9))
    if "sizes" in sections:
        print("vertices layout   solver  contact   speed            real-time   step")
        rows = size_table(sizes, ("single", "per_face"), ("CG", "Newton"), (False, True),
                          steps_for)
        g = growth(rows)
        print("growth exponents (time per step ~ vertices^k between consecutive sizes):")
        for k, v in g.items():
            print(f"  {k:28s} {v}")
        out["sizes"], out["growth"] = rows, g
    if "lean" in sections:
        print("lean model vs leaving unused elements in (Miura 10x10, first row pinned):")
        out["lean"] = lean_vs_bloated(9, 400 if args.quick else 2000)
    if "folds" in sections:
        print("fold springs resting at the folded start vs free folds (Miura 21x21):")
        out["fold_models"] = fold_model_cost(20, 40 if args.quick else 200)
    if "faces" in sections:
        print("face rigidity: cost and accuracy (Miura 10x10 falling; 3x3 Miura servo-driven):")
        out["face_rigidity"] = face_rigidity_cost(9, 200 if args.quick else 1000)
    if "command" in sections:
        print("the default origami simulate command (main scene):")
        out["command"] = command_timing(args.repeats or (2 if args.quick else 3),
                                        before=args.before)
    out["load_after"] = os.getloadavg()
    if args.json:
        atomic_write_text(args.json, json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
