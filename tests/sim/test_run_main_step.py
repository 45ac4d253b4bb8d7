"""The Fig. 1 scene's own timestep (``sim.timestep`` in ``origami/data/main_scene.json``)
against a reference run at a quarter of it.

The scene is quasi-static (feet driven at 0.5 and 1 Hz, a ball rolling on the table top), so
its step is set in the file, not derived.  The evidence for the value: the whole 4 s run at
the scene's step stays within these tolerances of the same run at 0.25 ms, and a step
twice as large breaks them (so they are not vacuous).  Measured (this machine, 2026-12-17)
against 0.25 ms: 0.5 ms 0.12 / 0.06 / 0.0004 deg, ball 0.31 mm; 1 ms 0.43 / 0.15 / 0.0016
deg, ball 0.50 mm, lowest z -1.3 um, final ball 0.04 mm; 2 ms ball 3.1 mm.  Against 0.125 ms
the 1 ms run is within 0.50 / 0.18 deg and 0.56 mm (the discrete integrator's error is first
order in the step).
"""

from __future__ import annotations

import numpy as np
import pytest

from origami.sim.run import simulate
from origami.sim.scene import builtin_scene_path, load_scene

REFERENCE_DT = 2.5e-4
#: Fold angles over the whole run (the start shape settles under gravity and the springs in
#: its first ~0.2 s), deg: the package's usual fold-angle accuracy target.
FOLD_DEG = 0.5
#: Fold angles once settled (t >= 0.2 s), deg.
FOLD_SETTLED_DEG = 0.2
#: Ball position along the run, m: the sheet's contact radius (``contact.radius``).
BALL_M = 1e-3
#: The ball's lowest height and its final position, m; final fold angles, deg.
LOWEST_Z_M = 1e-5
FINAL_BALL_M = 1e-4
FINAL_FOLD_DEG = 0.01


def _run(scene, dt):
    res = simulate(scene.replace(sim={"timestep": dt}))
    d = res.data
    return d["time"], np.degrees(d["fold_angles"]), d["object_pos"][:, 0], res.summary


def _errors(ref, run):
    (t, fa0, b0, _), (t1, fa1, b1, s1) = ref, run
    np.testing.assert_allclose(t1, t, rtol=0, atol=1e-9)  # same 50 Hz record times
    fold = np.abs(fa1 - fa0).max(axis=1)
    ball = np.abs(b1 - b0).max(axis=1)
    return {"fold": fold.max(), "fold_settled": fold[t >= 0.2].max(),
            "final_fold": fold[-1], "ball": ball.max(), "final_ball": ball[-1],
            "lowest_z": abs(b1[:, 2].min() - b0[:, 2].min()), "strain": s1["max_edge_strain"]}


def _within(err):
    return (err["fold"] <= FOLD_DEG and err["fold_settled"] <= FOLD_SETTLED_DEG
            and err["final_fold"] <= FINAL_FOLD_DEG and err["ball"] <= BALL_M
            and err["final_ball"] <= FINAL_BALL_M and err["lowest_z"] <= LOWEST_Z_M)


@pytest.fixture(scope="module")
def runs():
    scene = load_scene(builtin_scene_path("main_scene"))
    dt = scene.sim.timestep
    return dt, _run(scene, REFERENCE_DT), _run(scene, dt), _run(scene, 2 * dt)


def test_the_scene_step_stays_within_tolerance_of_a_quarter_step(runs):
    dt, ref, run, _ = runs
    assert dt == pytest.approx(1e-3)  # the value the evidence below is for
    err = _errors(ref, run)
    assert _within(err), err
    assert err["strain"] < 1e-3  # the edges hold (0.5 ms: 2.7e-5, 1 ms: 9e-5)
    # the README's printed result lines: final fold angles (2 decimals) and lowest z
    s = run[3]
    assert [round(v, 2) for v in s["final_fold_angles_deg"].values()] == [-75.72, 15.75, -75.71]
    assert round(s["objects"]["ball"]["min_z"], 4) == 0.0384


def test_twice_the_scene_step_breaks_the_tolerance(runs):
    """The tolerances discriminate: at 2 ms the ball's path is off by about 3 mm."""
    _, ref, _, coarse = runs
    err = _errors(ref, coarse)
    assert not _within(err), err
    assert err["ball"] > BALL_M
