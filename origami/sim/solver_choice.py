"""A deterministic choice between MuJoCo's CG and Newton solvers for batch runs.

``sim.solver = "auto"`` makes :class:`~origami.sim.simulation.Simulation` step with
:class:`AutoSolver`, which chooses the solver before every step from the solvers' own
iteration counts (``data.solver_niter``), never from timings, so the same run gives the
same trajectory on any machine and under any load.

Why: MuJoCo's CG stops at a tolerance that is absolute in acceleration units and its
preconditioner (mass plus bending) leaves out the edge-length constraints.  On a sheet
that folds fast (a flat 441-vertex Miura folding under springs, the self-folding Miura,
a corner-driven Miura) the constraint forces change every step and CG needs 60 to 100
iterations (its cap), while Newton solves the same problem (the edge equalities alone are
exactly quadratic) in one iteration at the cost of factoring its Hessian.  At rest CG
needs 0-1 iterations and is 3-7 times cheaper than Newton (441 and 1024 vertices).

The rule, all in iteration counts:

* CG first.  A CG step that needs more than ``switch_iterations`` iterations makes the
  next step a Newton step.  The break-even, measured on the same states with both solvers
  (``benchmarks/bench_solver.py --sections breakeven``, ``bench_solver_breakeven.json``,
  load 3-4: a CG step's cost is ``a + b n`` with ``a >= 0``, so the break-even is at most
  ``n x Newton / CG``): at most 29 / 21 / 38 CG iterations on flat Miura sheets folding
  under springs at 100 / 441 / 2601 vertices (69 at 1024 in one noisy sample), 18 and 16
  on the servo-driven corner Miura at 3 x 3 and 9 x 9 cells; at rest on the ground CG
  needs 0-1 iterations and is 2.9-6.6 times cheaper than Newton.  25 is the default
  (:data:`SWITCH_ITERATIONS`).
* A CG step that reaches its iteration cap (``opt.iterations``: not converged) is redone
  from the saved state with Newton, so that every step kept is converged to MuJoCo's
  tolerance (a plain CG run keeps the unconverged step).
* Newton's own iteration count says nothing of what CG would need, so after
  ``probe_steps`` Newton steps one step is tried with CG (subject to the two rules above:
  a probe that needs more than ``switch_iterations`` goes back to Newton).  A failed probe
  doubles the interval up to ``max_probe_steps``; a successful one resets it.  A failed
  try costs about what 4-5 Newton steps cost (CG to its cap, then the step redone): 16-20 %
  over a pure Newton run in the first 100 steps of a Newton phase (tries after 10, 20, 40
  steps; measured), an estimated 3 % once the interval is 160.  A sheet that comes to rest
  is back on CG within about as many steps as it spent moving, at most
  ``max_probe_steps``.

Every decision depends only on the states MuJoCo computes, so two runs from the same
state give identical trajectories (``tests/sim/test_solver_choice.py``).

Measured (``benchmarks/bench_solver.py``, ``bench_solver.json``, CPU s of whole runs,
medians of 2 interleaved rounds, load 2.4-4.3): auto / CG = 0.44 and 0.47 on the 441- and
1024-vertex Miura folding under springs from flat (Newton on 97 of 100 steps; 1.16-1.20 x
a pure Newton run, the cost of the tries of CG), 0.86 on the self-folding Miura validation
case, 0.92 on the corner-driven Miura 9 x 9, 1.03 on the 1024-vertex sheet landing and
resting on the ground (the last three never leave CG).  Largest fold-angle difference from
a Newton run converged to 1e-14: where auto switches, 3e-8 / 7e-8 degree (CG: 1.2e-5 /
2.5e-5); where it stays on CG, CG's own (0.10 degree on the corner-driven 9 x 9 after a
2 s ramp, 2.5e-3 on the self-folding Miura, against 1e-8 and 2e-7 for Newton at the
default tolerance).  It is not the default: a run with auto steps one step at a time in
Python and saves the state before each CG step, which made the main scene (4000 steps of
1 ms, servos and a ball) 1.20 times slower than CG (``benchmarks/bench_solver.py --sections
cases --cases main_scene``, ``bench_solver_main_scene.json``, 3 rounds interleaved).

Examples
--------
>>> import mujoco
>>> from origami.sim.build import build_model
>>> from origami.sim.scene import load_scene, _SQUARE_FOLD
>>> built = build_model(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD},
...                                 "sim": {"solver": "auto"}}))
>>> auto = auto_solver(built.scene, built.model)
>>> auto.current, built.model.opt.solver == mujoco.mjtSolver.mjSOL_CG
('CG', True)
>>> d = mujoco.MjData(built.model)
>>> auto.step(built.model, d, 10)
>>> auto.steps["CG"] + auto.steps["Newton"], auto.current   # a falling square: easy
(10, 'CG')
>>> auto_solver(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}}),
...             built.model) is None    # the scene's own solver: no choice
True
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["AUTO", "MAX_PROBE_STEPS", "PROBE_STEPS", "SWITCH_ITERATIONS", "AutoSolver",
           "auto_solver", "set_solver", "solver_iterations", "solver_name"]

#: The ``sim.solver`` value that selects :class:`AutoSolver`.
AUTO = "auto"
#: CG iterations above which a Newton step is cheaper (measured break-even at most 16-38
#: from 9 to 2601 vertices; see the module docs).
SWITCH_ITERATIONS = 25
#: Newton steps before the first try of CG.
PROBE_STEPS = 10
#: Longest interval (Newton steps) between two tries of CG.
MAX_PROBE_STEPS = 160

_CG = mujoco.mjtSolver.mjSOL_CG
_NEWTON = mujoco.mjtSolver.mjSOL_NEWTON
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION


def solver_name(model: mujoco.MjModel) -> str:
    """``"Newton"`` or ``"CG"``: the solver ``model.opt.solver`` is set to (PGS counts as CG).

    Examples
    --------
    >>> m = mujoco.MjModel.from_xml_string("<mujoco/>")   # MuJoCo's default is Newton
    >>> solver_name(m), (set_solver(m, "CG"), solver_name(m))[1]
    ('Newton', 'CG')
    """
    return "Newton" if int(model.opt.solver) == int(_NEWTON) else "CG"


def set_solver(model: mujoco.MjModel, name: str) -> None:
    """Set ``model.opt.solver`` to ``"Newton"`` or (anything else) CG."""
    model.opt.solver = _NEWTON if name == "Newton" else _CG


def solver_iterations(model: mujoco.MjModel, data: mujoco.MjData) -> int:
    """Iterations the last step's constraint solve took (the largest over islands).

    Examples
    --------
    >>> m = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    >>> solver_iterations(m, mujoco.MjData(m))
    0
    """
    n = max(1, int(data.nisland))
    return max(data.solver_niter[:n].tolist())


class AutoSolver:
    """Choose CG or Newton before every step from iteration counts (see the module docs).

    Parameters
    ----------
    model : mujoco.MjModel
        Its ``opt.solver`` is set to CG now and switched before each step.
    switch_iterations : int
        CG iterations above which the next step uses Newton.
    probe_steps, max_probe_steps : int
        First and longest interval (Newton steps) between two tries of CG.

    Attributes
    ----------
    current : str
        ``"CG"`` or ``"Newton"``: the solver of the next step.
    steps : dict
        Steps kept per solver (a redone step counts once, as Newton).
    switches : int
        Changes of solver between kept steps.
    redone : int
        CG steps that reached the cap and were redone with Newton.
    enabled : bool
        False: :meth:`step` is plain ``mujoco.mj_step`` with whatever solver the model has
        (the GUI, which chooses by measured cost, turns it off).
    """

    def __init__(self, model: mujoco.MjModel, *, switch_iterations: int = SWITCH_ITERATIONS,
                 probe_steps: int = PROBE_STEPS, max_probe_steps: int = MAX_PROBE_STEPS):
        if not (int(switch_iterations) >= 1 and 1 <= int(probe_steps) <= int(max_probe_steps)):
            raise ValueError("need switch_iterations >= 1 and 1 <= probe_steps <= "
                             f"max_probe_steps, got {switch_iterations}, {probe_steps}, "
                             f"{max_probe_steps}")
        self.model = model
        self.switch_iterations = int(switch_iterations)
        self.probe_steps = int(probe_steps)
        self.max_probe_steps = int(max_probe_steps)
        self._state = np.empty(mujoco.mj_stateSize(model, _STATE))
        self._opt = model.opt
        self._data = self._niter = None
        self.enabled = True
        self.reset()

    def reset(self) -> None:
        """Back to the first step's choice (CG); counters zeroed."""
        self.current = "CG"
        self.model.opt.solver = _CG
        self._set = "CG"  # the solver set in the model
        self._interval = self.probe_steps
        self._left = 0  # Newton steps before the next try of CG
        self.steps = {"CG": 0, "Newton": 0}
        self.switches = 0
        self.redone = 0
        self._last = "CG"
        self._probing = False  # the next CG step is a try after a Newton phase

    def snapshot(self) -> tuple:
        """The decision state (restore it with :meth:`restore` to replay steps exactly)."""
        return (self.current, self._interval, self._left, dict(self.steps), self.switches,
                self.redone, self._last, self._probing)

    def restore(self, snap: tuple) -> None:
        """Return to a :meth:`snapshot`."""
        (self.current, self._interval, self._left, steps, self.switches, self.redone,
         self._last, self._probing) = snap
        self.steps = dict(steps)

    def step(self, model: mujoco.MjModel, data: mujoco.MjData, nstep: int = 1) -> None:
        """Advance ``nstep`` steps with ``mujoco.mj_step``, choosing the solver before each
        (same signature as ``mujoco.mj_step``)."""
        if model is not self.model:
            raise ValueError("AutoSolver.step: not the model this chooser was made for")
        if not self.enabled:
            mujoco.mj_step(model, data, nstep)
            return
        if data is not self._data:  # views of this data, made once (each access allocates)
            self._data, self._niter = data, data.solver_niter
        opt, state, niter, step = self._opt, self._state, self._niter, mujoco.mj_step
        cap = opt.iterations
        for _ in range(nstep):
            if self.current == "CG":
                probing, self._probing = self._probing, False
                if self._set != "CG":
                    opt.solver, self._set = _CG, "CG"
                mujoco.mj_getState(model, data, state, _STATE)
                step(model, data)
                n = niter[0] if data.nisland <= 1 else solver_iterations(model, data)
                if n >= cap:  # not converged: redo this step with Newton
                    mujoco.mj_setState(model, data, state, _STATE)
                    opt.solver, self._set = _NEWTON, "Newton"
                    step(model, data)
                    self.redone += 1
                    self._kept("Newton")
                    self._to_newton(probing)
                else:
                    self._kept("CG")
                    if n > self.switch_iterations:
                        self._to_newton(probing)
                    else:
                        self._interval = self.probe_steps  # CG is cheap: a fresh backoff
            else:
                if self._set != "Newton":
                    opt.solver, self._set = _NEWTON, "Newton"
                step(model, data)
                self._kept("Newton")
                self._left -= 1
                if self._left <= 0:
                    self.current = "CG"  # try CG on the next step
                    self._probing = True

    def _kept(self, solver: str) -> None:
        self.steps[solver] += 1
        if solver != self._last:
            self.switches += 1
            self._last = solver

    def _to_newton(self, probing: bool) -> None:
        """CG was (or would have been) dearer than Newton: Newton for the next interval;
        a failed try of CG after a Newton phase doubles the interval."""
        if probing:
            self._interval = min(2 * self._interval, self.max_probe_steps)
        self.current = "Newton"
        self._left = self._interval


def auto_solver(scene, model: mujoco.MjModel, **options) -> AutoSolver | None:
    """The :class:`AutoSolver` of a scene whose ``sim.solver`` is ``"auto"``, else None.

    ``options`` go to :class:`AutoSolver`.  The builder compiles an ``"auto"`` scene with
    CG, the chooser's first solver (so an exported model matches the run's start).
    """
    if str(scene.sim.solver).lower() != AUTO:
        return None
    return AutoSolver(model, **options)
