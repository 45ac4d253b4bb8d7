"""The GUI's stepping thread: real-time pacing, chunks bounded in wall time, solver choice.

The simulation of a GUI run steps in a thread of its own (:class:`Stepper`), never in the
server's event loop: ``mujoco.mj_step`` releases the Python interpreter lock, so edits and
frames go on while a step runs.  The thread

* paces the run to real time (or the chosen speed factor): it sleeps while the simulated
  time is ahead of the wall clock, and when it cannot keep up it does not pile up a debt
  to catch up later (the lag is capped at :data:`MAX_LAG_S`);
* steps in chunks of at most about :data:`CHUNK_S` wall seconds (at least one step) and,
  after each chunk, leaves a snapshot of the state for the frame sender, which sends the
  newest snapshot at a fixed rate whatever a step costs;
* runs at a lower OS priority than the server's threads (:data:`STEP_NICE`, per thread on
  Linux), so that on a busy machine an edit gets the processor first;
* chooses the constraint solver by cost (:class:`SolverChoice`).

Why the solver choice: MuJoCo's CG stops at a tolerance that is absolute in acceleration
units (the improvement and gradient scaled by the mean inertia, 1e-8 by default) and its
preconditioner (mass plus bending) leaves out the edge-length constraints.  A sheet that
moves fast (a 1 cm Miura cell folding under springs accelerates at hundreds of m/s^2)
changes its constraint forces every step, and CG then needs about as many iterations as
the sheet is wide to reach that tolerance: the 441-vertex Miura hits the 100-iteration cap
(47-70 ms a step), while at rest it needs one.  Newton solves the same convex problem (for
the edge equalities alone, exactly quadratic) in one iteration at the cost of factoring the
Hessian (~20 ms there, also at rest).  Both give the same state to the solver tolerance
(``tests/gui/test_stepping.py``).

Batch runs choose deterministically, from iteration counts (``sim.solver = "auto"``,
:mod:`origami.sim.solver_choice`, whose solver helpers this module uses).  The live view
keeps its choice by measured cost instead: a GUI run is paced by the wall clock, so it is
not reproducible whatever the solver rule, and what matters is the cost of a step on this
machine now.  The iteration rule stands for a cost through one break-even count (25 CG
iterations per Newton step), while the measured break-even ranges over a factor 2 or more
between scenes (at most 16 to 38 iterations on moving Miura sheets, up to 69 in a noisy
sample; ``benchmarks/bench_solver.py``, section ``breakeven``) and with the machine's
load: measuring picks the cheaper solver directly.  So the GUI takes whichever is
cheaper now and tries the other again every :data:`PROBE_S` seconds, also for a scene that
says ``"auto"`` (its deterministic chooser is turned off for the live run).
"""

from __future__ import annotations

import math
import os
import threading
import time
from typing import Any

from origami.sim.solver_choice import set_solver, solver_name

__all__ = ["CHUNK_S", "MAX_LAG_S", "PROBE_S", "STEP_NICE", "SolverChoice", "Stepper",
           "lower_thread_priority"]

#: Wall seconds of steps between two snapshots (at least one step).
CHUNK_S = 0.012
#: Largest lag (simulated seconds / speed) of a run behind the wall clock: a run that
#: cannot keep up does not race later to catch up.
MAX_LAG_S = 0.1
#: Wall seconds between two tries of the solver not in use.
PROBE_S = 2.0
#: How much nicer (lower priority) the stepping thread runs than the server's threads.
STEP_NICE = 5


def lower_thread_priority(by: int = STEP_NICE) -> bool:
    """Raise the calling thread's nice value by ``by``; False where the OS does not allow it.

    On Linux the nice value is per thread (``setpriority`` on the thread id).

    Examples
    --------
    >>> isinstance(lower_thread_priority(0), bool)
    True
    """
    try:
        tid = threading.get_native_id()
        now = os.getpriority(os.PRIO_PROCESS, tid)
        os.setpriority(os.PRIO_PROCESS, tid, min(19, now + int(by)))
        return True
    except (AttributeError, OSError):
        return False


class SolverChoice:
    """Pick, between CG and Newton, the solver whose steps cost less right now.

    Costs are exponential moving averages of CPU seconds per step, one per solver; the
    one not in use is tried again for a chunk every ``probe_s`` wall seconds (its old cost
    may be stale: the sheet came to rest, or started to move).

    Parameters
    ----------
    first : str
        ``"CG"`` or ``"Newton"``: the scene's own solver, used first.
    probe_s : float

    Examples
    --------
    >>> c = SolverChoice("CG", probe_s=10.0)
    >>> c.current
    'CG'
    >>> c.record(0.060, now=0.0)   # expensive CG: Newton has not been tried yet
    'Newton'
    >>> c.record(0.020, now=0.1)   # Newton cheaper: kept
    'Newton'
    >>> c.record(0.020, now=10.2)  # probe time: CG again, in case it got cheaper
    'CG'
    >>> c.record(0.004, now=10.3)  # the sheet came to rest: CG wins
    'CG'
    >>> c.record(0.005, now=10.4), c.switches
    ('CG', 2)
    """

    SOLVERS = ("CG", "Newton")

    def __init__(self, first: str = "CG", probe_s: float = PROBE_S):
        self.current = first if first in self.SOLVERS else "CG"
        self.cost: dict[str, float | None] = {s: None for s in self.SOLVERS}
        self.probe_s = float(probe_s)
        self._last_probe = None
        self._stale: set[str] = set()  # estimates older than the last switch
        self.switches = 0

    def record(self, cost_per_step: float, *, now: float | None = None) -> str:
        """Record the cost of the last chunk with :attr:`current`; return the next solver."""
        now = time.monotonic() if now is None else now
        if self._last_probe is None:
            self._last_probe = now
        s = self.current
        old = self.cost[s]
        if old is None or s in self._stale:  # the first chunk since a switch replaces it
            self.cost[s] = cost_per_step
            self._stale.discard(s)
        else:
            self.cost[s] = 0.7 * old + 0.3 * cost_per_step
        other = self.SOLVERS[1 - self.SOLVERS.index(s)]
        c_other = self.cost[other]
        if c_other is None:
            # never tried: try it once this solver looks expensive (a step over a chunk)
            nxt = other if self.cost[s] > CHUNK_S else s
        elif now - self._last_probe >= self.probe_s:
            nxt = other
        else:
            nxt = other if c_other < self.cost[s] else s
        if nxt != s:
            if c_other is None or now - self._last_probe >= self.probe_s:
                self._last_probe = now
            self.switches += 1
            self._stale.add(nxt)
            self.current = nxt
        return nxt


class Stepper:
    """The stepping thread of one run.

    Parameters
    ----------
    runner : origami.gui.simulation.SimRunner
        Gives the state (``runner.state``), the speed, the duration, the lock and the
        simulation; receives snapshots (``runner._take_snapshot``) and errors
        (``runner._step_failed``, ``runner._duration_reached``).
    """

    def __init__(self, runner: Any):
        self.runner = runner
        self.stop_event = threading.Event()
        auto = getattr(runner.sim, "_auto", None)  # sim.solver "auto": the live view
        if auto is not None:                        # chooses by cost instead
            auto.enabled = False
        self.choice = SolverChoice(solver_name(runner.sim.model))
        self.steps_per_s = 0.0
        self.thread = threading.Thread(target=self._run, daemon=True, name="sim-step")

    def start(self) -> None:
        self.thread.start()

    def stop(self) -> None:
        """Ask the thread to end (it ends after the chunk in progress)."""
        self.stop_event.set()

    def _run(self) -> None:
        lower_thread_priority()
        r = self.runner
        sim = r.sim
        dt = float(sim.timestep)
        step_cost = None
        base = None  # (wall, simulated time) the pacing counts from
        rate_t, rate_steps = time.perf_counter(), 0
        while not self.stop_event.is_set():
            if r.state != "running" or r.sim is not sim:
                base = None
                self.stop_event.wait(0.02)
                continue
            now = time.perf_counter()
            if base is None:
                base = (now, sim.time)
            target = base[1] + r.speed * (now - base[0])
            if sim.time - target > 0.5 * dt:  # ahead of the wall clock: wait
                self.stop_event.wait(min((sim.time - target) / r.speed, 0.05))
                continue
            if target - sim.time > MAX_LAG_S * r.speed:  # cannot keep up: no debt
                base = (now, sim.time)
                target = sim.time + dt
            want = max(1, int(math.ceil((target - sim.time) / dt)))
            if r.duration is not None:
                left = int(math.ceil((r.duration - sim.time) / dt - 1e-9))
                if left <= 0:
                    r._duration_reached()
                    continue
                want = min(want, left)
            n = want if step_cost is None else min(want, max(1, int(CHUNK_S / step_cost)))
            if step_cost is None:
                n = 1  # the cost of a step is not known yet
            with r._lock:
                if r.state != "running" or self.stop_event.is_set():
                    continue
                set_solver(sim.model, self.choice.current)
                c0 = time.thread_time()
                w0 = time.perf_counter()
                try:
                    sim.step(n)
                except Exception as exc:  # noqa: BLE001 - a SimulationError, reported
                    r._step_failed(exc)
                    return
                wall = time.perf_counter() - w0
                cpu = time.thread_time() - c0
                r._take_snapshot()
            per = wall / n
            step_cost = per if step_cost is None else 0.7 * step_cost + 0.3 * per
            self.choice.record(cpu / n)
            rate_steps += n
            t = time.perf_counter()
            if t - rate_t >= 0.5:
                self.steps_per_s = rate_steps / (t - rate_t)
                rate_t, rate_steps = t, 0
            time.sleep(0)  # let a waiting thread have the interpreter


# the names the GUI tests import (the helpers live in origami.sim.solver_choice)
_solver_name, _set_solver = solver_name, set_solver
