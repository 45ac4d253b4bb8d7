"""The GUI's stepping thread (issue 14 item 7): solver choice, pacing, priority, frames.

The solver switch must not change the physics: CG and Newton solve the same convex
constraint problem, so a run that switches between them agrees with a run that does not
to the solver's tolerance (compared with a tightly converged CG reference).  The stepping
thread must leave the event loop free: frames go out at the fixed rate with a new state in
each, and a coroutine on the loop keeps running, while a step costs more than a frame.
"""

from __future__ import annotations

import asyncio
import os
import threading
import time

import mujoco
import numpy as np
import pytest

from origami.gui.stepping import SolverChoice, Stepper, _set_solver, lower_thread_priority


def _miura_spring_scene(m=4, n=4, k=1e-4, rest=30.0):
    from origami.gui.state import Design
    from origami.pattern.library import miura_ori

    d = Design(miura_ori(m=m, n=n, a=0.01, b=0.01))
    d.apply({"op": "fold_to_targets", "angle": rest, "stiffness": k})
    return d.to_scene_dict()


def _run(doc, steps, solvers=None, tol=None, iterations=None):
    from origami.sim.build import build_model
    from origami.sim.run import Simulation
    from origami.sim.scene import load_scene

    built = build_model(load_scene(doc))
    if tol is not None:
        built.model.opt.tolerance = tol
    if iterations is not None:
        built.model.opt.iterations = iterations
    sim = Simulation(built)
    for i in range(steps):
        if solvers is not None:
            _set_solver(built.model, solvers[i % len(solvers)])
        sim.step(1)
    return sim


def test_switching_solvers_keeps_the_trajectory_of_a_converged_solve():
    """A flat Miura folding under springs (fast motion: CG works hard): CG, Newton and a
    run alternating them every step end where a tightly converged CG run ends."""
    doc = _miura_spring_scene()
    steps = 150
    ref = _run(doc, steps, tol=1e-14, iterations=2000)
    ref_x, ref_a = ref.vertex_positions(), np.degrees(ref.fold_angles())
    assert np.abs(ref_a).max() > 5.0  # it did fold: the comparison is not of a resting sheet
    scale = float(np.ptp(ref_x[:, :2], axis=0).max())
    for solvers in (["CG"], ["Newton"], ["CG", "Newton"], ["Newton", "Newton", "CG"]):
        sim = _run(doc, steps, solvers)
        np.testing.assert_allclose(sim.vertex_positions(), ref_x, rtol=0, atol=1e-6 * scale,
                                   err_msg=str(solvers))
        np.testing.assert_allclose(np.degrees(sim.fold_angles()), ref_a, rtol=0, atol=1e-3,
                                   err_msg=str(solvers))


def test_newton_needs_one_iteration_where_cg_needs_many():
    """The cause of the slow steps: CG's iterations grow with the sheet's motion (a sheet
    at rest needs ~1), Newton's stay at ~1 (the edge equalities are a quadratic problem)."""
    doc = _miura_spring_scene(m=8, n=8)
    its = {}
    for name in ("CG", "Newton"):
        sim = _run(doc, 0)
        _set_solver(sim.model, name)
        n = []
        for _ in range(30):
            sim.step(1)
            n.append(int(sim.data.solver_niter[0]))
        its[name] = float(np.mean(n[10:]))
    assert its["Newton"] <= 2.0
    assert its["CG"] >= 5 * its["Newton"], its
    rest = _miura_spring_scene(m=8, n=8, rest=0.0)  # no drive: at rest
    sim = _run(rest, 10)
    assert int(sim.data.solver_niter[0]) <= 2


def test_solver_choice_follows_the_cost():
    c = SolverChoice("CG", probe_s=1.0)
    t = 0.0
    for _ in range(5):  # a fast sheet: CG at 60 ms, Newton at 20 ms
        t += 0.1
        c.record(0.060 if c.current == "CG" else 0.020, now=t)
    assert c.current == "Newton"
    seen = set()
    for _ in range(40):  # the sheet comes to rest: CG at 4 ms, Newton still 17 ms
        t += 0.1
        seen.add(c.current)
        c.record(0.004 if c.current == "CG" else 0.017, now=t)
    assert c.current == "CG" and seen == {"CG", "Newton"}
    n = c.switches
    for _ in range(5):  # it stays with CG between probes
        t += 0.1
        c.record(0.004, now=t)
    assert c.switches == n


@pytest.mark.skipif(not hasattr(os, "getpriority"), reason="no nice values on this OS")
def test_stepping_thread_runs_nicer_than_the_server():
    before = os.getpriority(os.PRIO_PROCESS, threading.get_native_id())
    got = {}

    def worker():
        got["ok"] = lower_thread_priority(3)
        got["nice"] = os.getpriority(os.PRIO_PROCESS, threading.get_native_id())

    th = threading.Thread(target=worker)
    th.start()
    th.join()
    assert got["ok"] and got["nice"] == min(19, before + 3)
    # only that thread: this one keeps its priority
    assert os.getpriority(os.PRIO_PROCESS, threading.get_native_id()) == before


class _SlowSim:
    """A stand-in simulation whose step costs ``cost`` seconds of sleep (the interpreter
    lock released, as mj_step releases it)."""

    def __init__(self, cost):
        self.cost, self.time, self.timestep, self.steps = cost, 0.0, 1e-3, 0
        self.model = mujoco.MjModel.from_xml_string("<mujoco/>")

    def step(self, n):
        for _ in range(n):
            time.sleep(self.cost)
            self.time += self.timestep
            self.steps += 1


class _Runner:
    def __init__(self, sim):
        self.sim, self.state, self.speed, self.duration = sim, "running", 1.0, None
        self._lock = threading.Lock()
        self.snapshots = []

    def _take_snapshot(self):
        self.snapshots.append((time.perf_counter(), self.sim.time))

    def _step_failed(self, exc):
        raise AssertionError(exc)

    def _duration_reached(self):
        self.state = "paused"


def test_stepper_is_paced_to_real_time_and_leaves_the_loop_free():
    """A cheap step: the run keeps to the wall clock (not faster), in chunks; while it runs
    a coroutine on the event loop keeps its 10 ms ticks."""
    sim = _SlowSim(1e-5)
    r = _Runner(sim)
    st = Stepper(r)

    async def ticks():
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < 1.0:
            await asyncio.sleep(0.01)
            n += 1
        return n

    t0 = time.perf_counter()
    st.start()
    n_ticks = asyncio.run(ticks())
    wall = time.perf_counter() - t0
    st.stop()
    st.thread.join(5)
    assert n_ticks >= 30  # the loop was not starved (>= 100 on an idle machine)
    assert sim.time <= wall * 1.0 + 0.02  # never ahead of real time
    assert sim.time >= 0.3 * wall  # and not far behind with a 10 us step
    assert len(r.snapshots) >= 20  # a snapshot for the frames many times a second


def test_an_expensive_step_does_not_pile_up_a_debt():
    """A step slower than real time: the run goes as fast as it can, then, once steps get
    cheap, does not race to catch up the lost time (the lag is capped)."""
    from origami.gui.stepping import MAX_LAG_S

    sim = _SlowSim(0.01)  # 10 ms of wall per 1 ms step: RTF 0.1
    r = _Runner(sim)
    st = Stepper(r)
    st.start()
    time.sleep(0.5)
    sim.cost = 1e-5
    t_switch, s_switch = time.perf_counter(), sim.time
    time.sleep(0.4)
    st.stop()
    st.thread.join(5)
    ran = sim.time - s_switch
    assert ran <= (time.perf_counter() - t_switch) + MAX_LAG_S + 0.02


def test_an_auto_scene_runs_live_on_the_cost_choice():
    """A scene with sim.solver "auto": the live view turns the deterministic chooser off
    (its steps are plain mj_step with the solver the stepping thread sets) and starts on
    CG, the chooser's first solver."""
    from origami.sim.run import Simulation
    from origami.sim.scene import load_scene

    doc = _miura_spring_scene(m=2, n=2)
    doc["sim"] = {**doc.get("sim", {}), "solver": "auto"}
    sim = Simulation(load_scene(doc))
    assert sim._auto is not None and sim._auto.enabled
    st = Stepper(_Runner(sim))
    assert not sim._auto.enabled and st.choice.current == "CG"
    _set_solver(sim.model, "Newton")
    sim.step(3)
    assert sim.model.opt.solver == mujoco.mjtSolver.mjSOL_NEWTON  # left as the GUI set it
    assert sim._auto.steps == {"CG": 0, "Newton": 0}
