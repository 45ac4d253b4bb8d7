"""The batch runs' solver choice (``sim.solver = "auto"``, origami.sim.solver_choice).

The choice must not change the physics beyond the solver tolerance, must be deterministic
(chosen from iteration counts, not timings), and must do what it is for: Newton where CG
works hard or hits its cap (a flat Miura folding fast under springs), CG again once the
sheet is at rest.  The reference is a Newton run converged to a tolerance of 1e-14 (an
independent solve: Newton's exact step on the quadratic edge equalities, not CG).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from origami.pattern.library import miura_ori
from origami.sim.run import Simulation
from origami.sim.scene import load_scene, scene_to_dict
from origami.sim.solver_choice import (
    SWITCH_ITERATIONS,
    AutoSolver,
    auto_solver,
    solver_iterations,
)

DAMP = 200.0  # 1/s: damping rate applied as qfrc_applied = -DAMP m v, so the sheet settles


def _flat_spring_miura(m=4, rest=30.0, k=1e-4, sim=None) -> dict:
    """A flat m x m Miura (1 cm cells) whose fold springs rest at +-``rest`` degrees
    (valley +): it folds fast from flat (the GUI's spring-folding design)."""
    cp = miura_ori(m, m, a=0.01, b=0.01)
    edges = {str(e): {"model": "spring", "stiffness": k,
                      "rest_angle": rest if a == "V" else -rest}
             for e, a in enumerate(cp.edges_assignment) if a in ("M", "V")}
    return {"version": 1, "pattern": {"library": "miura_ori",
                                      "params": {"m": m, "n": m, "a": 0.01, "b": 0.01}},
            "folds": {"default": {"model": "free"}, "edges": edges},
            "sim": dict(sim or {})}


def _run(doc, steps, *, solver, tol=None, damp=DAMP, trace=False, sim=None):
    if sim is None:
        d = dict(doc)
        d["sim"] = dict(d["sim"], solver=solver)
        sim = Simulation(load_scene(d))
    if tol is not None:
        sim.model.opt.tolerance = tol
    mass = np.zeros(sim.model.nv)
    for v, dofs in enumerate(sim.built.vertex_qpos):
        for adr, _ax in dofs:
            mass[adr] = sim.built.masses[v]
    used = []
    for _ in range(steps):
        sim.data.qfrc_applied[:] = -damp * mass * sim.data.qvel
        before = dict(sim._auto.steps) if (trace and sim._auto) else None
        sim.step(1)
        if before is not None:
            used.append("CG" if sim._auto.steps["CG"] > before["CG"] else "Newton")
    return sim, used


def test_auto_is_a_scene_value_that_round_trips():
    doc = _flat_spring_miura(2, sim={"solver": "AUTO"})
    scene = load_scene(doc)
    assert scene.sim.solver == "auto"
    assert scene_to_dict(scene)["sim"]["solver"] == "auto"
    assert load_scene(scene_to_dict(scene)).sim.solver == "auto"
    assert auto_solver(load_scene(_flat_spring_miura(2)), None) is None  # default: CG


def test_other_solvers_step_with_mujoco_itself():
    sim = Simulation(load_scene(_flat_spring_miura(2)))
    assert sim._auto is None and sim._mj_step is mujoco.mj_step


def test_the_same_run_twice_gives_identical_trajectories():
    doc = _flat_spring_miura(4)
    a, used_a = _run(doc, 200, solver="auto", trace=True)
    b, used_b = _run(doc, 200, solver="auto", trace=True)
    assert {"CG", "Newton"} <= set(used_a)  # it did switch: the test is not of one solver
    assert used_a == used_b
    assert np.array_equal(a.data.qpos, b.data.qpos) and np.array_equal(a.data.qvel, b.data.qvel)
    b.reset()  # reset starts the choice afresh: the same trajectory again
    assert b._auto.current == "CG" and b._auto.steps == {"CG": 0, "Newton": 0}
    b.data.qfrc_applied[:] = 0.0
    _, used_c = _run(doc, 200, solver="auto", trace=True, sim=b)
    assert used_c == used_a and np.array_equal(b.data.qpos, a.data.qpos)


@pytest.mark.parametrize("iterations", [100, 30])
def test_auto_agrees_with_a_tightly_converged_newton_run(iterations):
    """400 steps (40 ms) of a flat Miura folding under springs (to 36 degrees) and settling:
    auto within 1e-8 x the sheet size (measured 1.1e-10) and 1e-6 degree (measured 9e-8) of
    a Newton run converged to 1e-14.  With a cap of 30 iterations plain CG stops short
    (4e-8 x size, 1e-5 degree off), auto redoes those steps with Newton."""
    doc = _flat_spring_miura(4, sim={"iterations": iterations})
    steps = 400
    ref, _ = _run(doc, steps, solver="Newton", tol=1e-14)
    x_ref, a_ref = ref.vertex_positions(), np.degrees(ref.fold_angles())
    assert np.abs(a_ref).max() > 20.0  # it folded
    scale = float(np.ptp(x_ref[:, :2], axis=0).max())
    auto, _ = _run(doc, steps, solver="auto")
    np.testing.assert_allclose(auto.vertex_positions(), x_ref, rtol=0, atol=1e-8 * scale)
    np.testing.assert_allclose(np.degrees(auto.fold_angles()), a_ref, rtol=0, atol=1e-6)
    if iterations == 30:
        assert auto._auto.redone > 0
        cg, _ = _run(doc, steps, solver="CG")
        assert np.abs(cg.vertex_positions() - x_ref).max() > 1e-8 * scale  # CG alone fails


def test_newton_where_cg_hits_its_cap_and_cg_again_at_rest():
    """With the cap at 30 iterations CG reaches it while the sheet folds: those steps are
    redone with Newton and the run stays on Newton; once the damped sheet has settled, the
    probes find CG cheap again and the run ends on CG."""
    doc = _flat_spring_miura(4, sim={"iterations": 30})
    sim, used = _run(doc, 600, solver="auto", trace=True)
    auto = sim._auto
    assert auto.redone > 0
    assert used[:5].count("Newton") >= 1  # the fast start goes to Newton at once
    assert used[-50:] == ["CG"] * 50  # at rest: CG
    assert solver_iterations(sim.model, sim.data) <= SWITCH_ITERATIONS
    assert float(np.abs(sim.data.qvel).max()) < 0.05  # it is at rest (m/s)
    # while folding the run was mostly on Newton (CG only for the probes)
    assert used[:200].count("Newton") > 150


def test_probe_interval_backs_off_and_resets():
    doc = _flat_spring_miura(4)
    sim = Simulation(load_scene(dict(doc, sim={"solver": "auto"})))
    auto = AutoSolver(sim.model, switch_iterations=1, probe_steps=2, max_probe_steps=8)
    # switch_iterations 1: every CG try fails on the folding sheet, so the interval doubles
    seen = []
    for _ in range(60):
        auto.step(sim.model, sim.data)
        seen.append(auto._interval)
    assert max(seen) == 8 and 4 in seen
    auto.switch_iterations = 10**6  # now every try succeeds: the interval starts afresh
    for _ in range(10):
        auto.step(sim.model, sim.data)
    assert auto.current == "CG" and auto._interval == 2
    with pytest.raises(ValueError):
        AutoSolver(sim.model, probe_steps=0)
