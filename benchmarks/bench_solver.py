"""CG, Newton and ``sim.solver = "auto"`` (origami.sim.solver_choice) on batch runs.

Sections:

``breakeven``
    From the same states, 40 CG steps (CPU and iterations of each) and 40 Newton steps:
    the CG iteration count at which a CG step costs a Newton step, bounded above by
    ``median iterations x Newton / CG`` (CG's cost ``a + b n`` with ``a >= 0``), and fitted
    where the counts spread.  This is the evidence for
    :data:`origami.sim.solver_choice.SWITCH_ITERATIONS`.  States: flat Miura sheets
    folding under springs (100 / 441 / 1024 / 2601 vertices, after 30 Newton steps), the
    servo-driven corner Miura of ``analysis.driving`` (3 x 3, 9 x 9 cells, after 0.1 s) and
    bench_sim's folded Miura resting on the ground (441 / 1024 vertices, after landing).
``cases``
    Whole runs with CG, Newton and auto, interleaved (the order rotates every round),
    CPU time (``time.process_time``) and the largest difference from a Newton run
    converged to a tolerance of 1e-14 (vertex positions / sheet size, fold angles in
    degrees): the self-folding Miura validation case (``self_folding_miura_3x3``), the
    corner-driven Miura 9 x 9 of :mod:`origami.validate.miura` (2 s ramp), bench_sim's
    441- and 1024-vertex Miura sheets folding under springs from flat (the GUI's design,
    1 cm cells, springs resting at 30 degrees; 0.01 s), and the 1024-vertex folded Miura
    landing on the ground from 2 mm and resting (1 s at its derived step).

Usage::

    python benchmarks/bench_solver.py --quick          # small sizes, one round (~1-2 min)
    python benchmarks/bench_solver.py                  # everything (~10-15 min CPU)
    python benchmarks/bench_solver.py --sections cases --rounds 3 --json bench_solver.json

Output: ``benchmarks/out/bench_solver.json`` (or ``--json NAME`` in benchmarks/out), with
``uptime`` before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import mujoco
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.dirname(__file__))

from bench_sim import miura_scene  # noqa: E402

import origami.sim.simulation as _simulation  # noqa: E402
from origami.atomic import atomic_write_text  # noqa: E402
from origami.pattern.library import miura_ori  # noqa: E402
from origami.sim.build import build_model  # noqa: E402
from origami.sim.run import Simulation  # noqa: E402
from origami.sim.scene import load_scene  # noqa: E402

OUT = os.path.join(os.path.dirname(__file__), "out")
SOLVERS = ("CG", "Newton", "auto")


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""


def flat_spring_miura(m: int, rest: float = 30.0, k: float = 1e-4) -> dict:
    """A flat m x m Miura, 1 cm cells, fold springs resting at +-rest degrees (valley +):
    the GUI's ``fold_to_targets`` design of bench_gui (folds fast from flat)."""
    cp = miura_ori(m, m, a=0.01, b=0.01)
    edges = {str(e): {"model": "spring", "stiffness": k,
                      "rest_angle": rest if a == "V" else -rest}
             for e, a in enumerate(cp.edges_assignment) if a in ("M", "V")}
    return {"version": 1, "name": f"flat_spring_miura{m}",
            "pattern": {"library": "miura_ori", "params": {"m": m, "n": m, "a": 0.01,
                                                            "b": 0.01}},
            "folds": {"default": {"model": "free"}, "edges": edges}, "sim": {}}


def _corner_doc(n: int) -> dict:
    """The servo-driven corner Miura of ``analysis.driving`` with n x n cells (as bench_sim's
    corner-driven accuracy rows), 1 s."""
    import analysis.driving as drv

    keep = drv.MIURA_CELLS
    try:
        drv.MIURA_CELLS = (n, n)
        return drv.driving_scene("miura", drv.PACKAGE_DEFAULTS, duration=1.0)
    finally:
        drv.MIURA_CELLS = keep


def _drop_to_ground(built, sim) -> None:
    """Start bench_sim's sheet 2 mm above the ground (as bench_sim's contact rows)."""
    zmin = float(built.start[:, 2].min())
    for dofs in built.vertex_qpos:
        for adr, ax in dofs:
            sim.data.qpos[adr] = (0.002 - zmin) * ax[2]
    mujoco.mj_forward(built.model, sim.data)


# ----------------------------------------------------------------------------- breakeven
def breakeven(states, steps: int = 40) -> list[dict]:
    """Per state: ``steps`` CG steps at the default tolerance (CPU and iterations of each),
    then the same number of Newton steps from the same state; CG's cost per step fitted as
    ``a + b n`` over its iteration counts ``n`` (where they spread over >= 10), and the
    break-even ``(Newton - a) / b``.  (CG cannot be timed at a fixed iteration count: with
    tolerance 0 MuJoCo 4.1's inner M + K solve, which shares ``opt.iterations`` and
    ``opt.tolerance``, runs to the cap too.)"""
    return [_breakeven_row(label, doc, pre, ground, steps)
            for label, doc, pre, ground in states]


def _timed_steps(sim, solver: str, steps: int) -> tuple[list, list]:
    m, d = sim.model, sim.data
    m.opt.solver = (mujoco.mjtSolver.mjSOL_CG if solver == "CG"
                    else mujoco.mjtSolver.mjSOL_NEWTON)
    cpu, its = [], []
    for _ in range(steps):
        c0 = time.process_time()
        sim.step(1, check=False)
        cpu.append(time.process_time() - c0)
        its.append(int(d.solver_niter[0]))
    return cpu, its


def _breakeven_row(label, doc, pre, ground, steps) -> dict:
    built = build_model(load_scene(doc))
    sim = Simulation(built)
    m, d = sim.model, sim.data
    if ground:
        _drop_to_ground(built, sim)
    m.opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    sim.step(pre, check=False)
    saved = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_INTEGRATION))
    mujoco.mj_getState(m, d, saved, mujoco.mjtState.mjSTATE_INTEGRATION)
    cg_t, cg_n = _timed_steps(sim, "CG", steps)
    mujoco.mj_setState(m, d, saved, mujoco.mjtState.mjSTATE_INTEGRATION)
    nw_t, nw_n = _timed_steps(sim, "Newton", steps)
    newton = 1e3 * statistics.median(nw_t)
    row = {"state": label, "nv": int(m.nv), "ncon": int(d.ncon), "dt": float(m.opt.timestep),
           "steps": steps, "cg_ms_median": 1e3 * statistics.median(cg_t),
           "cg_iterations_median": statistics.median(cg_n),
           "cg_iterations_range": [min(cg_n), max(cg_n)],
           "newton_ms_median": newton, "newton_iterations_median": statistics.median(nw_n),
           "newton_over_cg": newton / (1e3 * statistics.median(cg_t)),
           "cg_ms_fixed": None, "cg_ms_per_iteration": None, "breakeven_iterations": None}
    # CG's cost a + b n with a >= 0: the break-even (Newton - a) / b is at most
    # n_median * Newton / CG (a = 0), the bound reported; the fit over the iteration counts
    # seen (when they spread over >= 10 and give a >= 0) is the estimate
    n_med = row["cg_iterations_median"]
    row["breakeven_bound"] = (float(n_med * row["newton_over_cg"]) if n_med >= 5 else None)
    if max(cg_n) - min(cg_n) >= 10:
        b, a = np.polyfit(np.array(cg_n, float), 1e3 * np.array(cg_t), 1)
        if a >= 0 and b > 0:
            row.update(cg_ms_fixed=float(a), cg_ms_per_iteration=float(b),
                       breakeven_iterations=float((newton - a) / b))
    be = row["breakeven_iterations"]
    bound = row["breakeven_bound"]
    print(f"{label:12s} nv {m.nv:5d} ncon {d.ncon:4d}  CG {row['cg_ms_median']:7.2f} ms at "
          f"{row['cg_iterations_median']:5.1f} it ({min(cg_n)}..{max(cg_n)}), Newton "
          f"{newton:7.2f} ms at {row['newton_iterations_median']:.0f} it (x"
          f"{row['newton_over_cg']:.2f})"
          + ("" if bound is None else f"; break-even <= {bound:.1f} it")
          + ("" if be is None else f" (fit CG {row['cg_ms_fixed']:.2f} + "
             f"{row['cg_ms_per_iteration']:.3f} ms/it: {be:.1f} it)"), flush=True)
    return row


# ----------------------------------------------------------------------------- cases
class _Tally:
    """Keeps the AutoSolver a Simulation makes (to report its choices)."""

    def __init__(self):
        self.made = []
        self._orig = _simulation.auto_solver

    def __enter__(self):
        def spy(scene, model, **kw):
            a = self._orig(scene, model, **kw)
            if a is not None:
                self.made.append(a)
            return a
        _simulation.auto_solver = spy
        return self

    def __exit__(self, *exc):
        _simulation.auto_solver = self._orig


def _sheet_run(doc: dict, steps: int, *, ground: bool):
    def run(solver: str, tol: float | None = None):
        d = dict(doc)
        d["sim"] = dict(d.get("sim", {}), solver=solver)
        built = build_model(load_scene(d))
        sim = Simulation(built)
        if tol is not None:
            sim.model.opt.tolerance = tol
        if ground:
            _drop_to_ground(built, sim)
        c0 = time.process_time()
        sim.step(steps)
        cpu = time.process_time() - c0
        x = sim.vertex_positions()
        return {"cpu_s": cpu, "positions": x, "angles_deg": np.degrees(sim.fold_angles()),
                "scale": float(np.ptp(x[:, :2], axis=0).max()), "steps": steps,
                "dt": sim.timestep}
    return run


def _main_scene_doc() -> dict:
    from origami.documents import read_document
    from origami.sim.scene import builtin_scene_path

    return read_document(builtin_scene_path("main_scene"))


def _case_run(name: str):
    def run(solver: str, tol: float | None = None):
        from origami.validate.cases import run_case
        from origami.validate.harness import run_motion
        from origami.validate.miura import miura_corner_motion
        from origami.validate.settings import Settings

        st = {"solver": solver}
        if tol is not None:
            st["tolerance"] = tol
        c0 = time.process_time()
        if name == "self_folding_miura_3x3":
            r = run_case(name, settings=st)
        else:
            m = int(name.split("_")[-1].split("x")[0])
            r = run_motion(miura_corner_motion(name, m, m, drive_time=2.0), Settings(**st),
                           tolerance=0.5, modes=False)
        cpu = time.process_time() - c0
        return {"cpu_s": cpu, "angles_deg": np.asarray(r.series["simulated_deg"]),
                "max_error_deg": r.max_error_deg, "passed": r.passed, "error": r.error,
                "steps": r.steps}
    return run


def run_cases(cases, rounds: int) -> list[dict]:
    rows = []
    for label, run in cases:
        print(f"{label}: reference (Newton, tolerance 1e-14) ...", flush=True)
        ref = run("Newton", 1e-14)
        times = {s: [] for s in SOLVERS}
        diffs, stats, extra = {}, {}, {}
        for r in range(rounds):
            order = SOLVERS[r % 3:] + SOLVERS[:r % 3]
            for s in order:
                with _Tally() as tally:
                    out = run(s)
                times[s].append(out["cpu_s"])
                da = float(np.abs(out["angles_deg"] - ref["angles_deg"]).max())
                dx = (float(np.abs(out["positions"] - ref["positions"]).max()) / ref["scale"]
                      if "positions" in out else None)
                diffs[s] = {"fold_angle_deg": da, "position_rel": dx}
                if tally.made:
                    a = tally.made[-1]
                    stats[s] = {"steps": dict(a.steps), "switches": a.switches,
                                "redone": a.redone}
                extra[s] = {k: out[k] for k in ("max_error_deg", "passed", "error", "steps",
                                                "dt") if k in out}
        med = {s: statistics.median(times[s]) for s in SOLVERS}
        row = {"case": label, "cpu_s": times, "median_cpu_s": med,
               "auto_over_cg": med["auto"] / med["CG"],
               "auto_over_newton": med["auto"] / med["Newton"],
               "difference_from_reference": diffs, "auto_choices": stats.get("auto"),
               "runs": extra}
        rows.append(row)
        print(f"{label:24s} CPU s: CG {med['CG']:.2f}  Newton {med['Newton']:.2f}  auto "
              f"{med['auto']:.2f}  (auto/CG {row['auto_over_cg']:.2f}, auto/Newton "
              f"{row['auto_over_newton']:.2f}); max fold-angle difference from the reference "
              + ", ".join(f"{s} {diffs[s]['fold_angle_deg']:.1e}" for s in SOLVERS)
              + f" deg; auto {stats.get('auto')}", flush=True)
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small sizes, one round")
    p.add_argument("--sections", default="breakeven,cases")
    p.add_argument("--rounds", type=int, default=None, help="rounds of the cases (default 2)")
    p.add_argument("--json", default=None, help="output file name in benchmarks/out")
    p.add_argument("--cases", default=None,
                   help="comma-separated names of the whole-run cases to run (default all)")
    args = p.parse_args(argv)
    sections = set(args.sections.split(","))
    out = {"uptime_before": _uptime(), "quick": args.quick, "mujoco": mujoco.__version__}
    c_all = time.process_time()
    if "breakeven" in sections:
        states = [("flat100", flat_spring_miura(9), 30, False),
                  ("flat441", flat_spring_miura(20), 30, False),
                  ("corner3", _corner_doc(3), 100, False),
                  ("ground441", miura_scene(20, contact=True, layout="single", solver="CG"),
                   400, True)]
        if not args.quick:
            states += [("corner9", _corner_doc(9), 100, False),
                       ("flat1024", flat_spring_miura(31), 30, False),
                       ("ground1024", miura_scene(31, contact=True, layout="single",
                                                  solver="CG"), 200, True),
                       ("flat2601", flat_spring_miura(50), 10, False)]
        print("break-even: CG steps (cost against iterations) and Newton steps from the same "
              "states", flush=True)
        out["breakeven"] = breakeven(states)
    if "cases" in sections:
        rounds = args.rounds or (1 if args.quick else 2)
        if args.quick:
            cases = [("self_folding_miura_3x3", _case_run("self_folding_miura_3x3")),
                     ("corner_miura_3x3", _case_run("miura_corner_3x3")),
                     ("flat_spring_441", _sheet_run(flat_spring_miura(20), 30, ground=False)),
                     ("ground_441", _sheet_run(miura_scene(20, contact=True, layout="single",
                                                           solver="CG"), 100, ground=True))]
        else:
            cases = [("self_folding_miura_3x3", _case_run("self_folding_miura_3x3")),
                     ("corner_miura_9x9", _case_run("miura_corner_9x9")),
                     ("flat_spring_441", _sheet_run(flat_spring_miura(20), 100, ground=False)),
                     ("flat_spring_1024", _sheet_run(flat_spring_miura(31), 100,
                                                     ground=False)),
                     ("ground_1024", _sheet_run(miura_scene(31, contact=True, layout="single",
                                                            solver="CG"), 200, ground=True)),
                     # the main job's Fig. 1 scene (4 s at its own 1 ms step): small steps,
                     # where auto's one-step-at-a-time loop and state saves cost most
                     ("main_scene", _sheet_run(_main_scene_doc(), 4000, ground=False))]
        if args.cases:
            wanted = set(args.cases.split(","))
            cases = [c for c in cases if c[0] in wanted]
        print(f"whole runs, CPU s, {rounds} round(s) interleaved", flush=True)
        out["cases"] = run_cases(cases, rounds)
    out["cpu_s"] = time.process_time() - c_all
    out["uptime_after"] = _uptime()
    name = args.json or ("bench_solver_quick.json" if args.quick else "bench_solver.json")
    path = os.path.join(OUT, os.path.basename(name))
    atomic_write_text(path, json.dumps(out, indent=1, default=float))
    print(f"wrote {path} ({out['uptime_after']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
