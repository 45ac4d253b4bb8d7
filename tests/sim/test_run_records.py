"""What runs record: every example scene runs; fold angles unwrap through 180 degrees;
split fold pieces are recorded under their pattern edge."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from sim_scenes import SQUARE, refined_crease

from origami.sim.build import build_model
from origami.sim.run import Simulation, simulate
from origami.sim.scene import load_scene

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.json")) + sorted(
    EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_example_scenes_run(path):
    sc = load_scene(path)
    sim = Simulation(sc)
    sim.step(20)
    assert np.isfinite(sim.vertex_positions()).all()
    assert np.abs(sim.edge_strain()).max() < 0.01


def test_fold_angles_unwrap_through_180():
    """A spring resting at 178 degrees started at 170: the flap swings past 180 and the
    recorded angle continues smoothly (no jump to -180)."""
    sc = load_scene({"version": 1, "pattern": {"fold": SQUARE, "scale": 0.1},
                     "joints": [{"vertices": [0, 2, 3], "type": "pinned"}],
                     "gravity": [0, 0, 0],
                     "folds": {"edges": {"4": {"model": "spring", "stiffness": 1e-4,
                                               "rest_angle": 178}}},
                     "shape": {"fold_angles": {"4": 170}},
                     "sim": {"duration": 0.5, "timestep": 2e-4, "record_rate": 1000}})
    res = simulate(sc)
    fa = np.degrees(res["fold_angles"][:, 0])
    assert fa.max() > 181.0
    assert np.abs(np.diff(fa)).max() < 5.0


def test_split_fold_pieces_share_the_fold_stiffness():
    sc = refined_crease(2e-4)
    b = build_model(sc)
    src = b.mesh.source_edge[b.fold_edges]
    assert len(b.fold_edges) > 1 and (src == 6).all()
    assert b.fold_k.sum() == pytest.approx(2e-3, rel=1e-12)
    res = simulate(sc.replace(sim={"duration": 0.01}))
    keys = list(res.summary["final_fold_angles_deg"])
    assert keys[0] == "edge6" and len(keys) == len(b.fold_edges)
    assert keys[1:] == [f"edge6.{j}" for j in range(1, len(keys))]


@pytest.mark.parametrize("dt, rate, recorded, samples", [
    (1e-3, 100.0, 100.0, 11),   # one sample every 10 steps, as asked
    (0.05, 100.0, 20.0, 3),     # a step longer than 1 / rate: every step, and said so
])
def test_summary_states_the_rate_actually_recorded(dt, rate, recorded, samples, tmp_path,
                                                   capsys):
    """At most one sample per step: a run whose step is longer than ``1 / record_rate``
    (a sheet holding its shape gets up to 50 ms) records every step, and the summary and
    the command line say so instead of implying the asked rate."""
    doc = {"version": 1, "pattern": {"fold": SQUARE, "scale": 0.1},
           "joints": [{"vertices": [0, 2, 3], "type": "pinned"}],
           "sim": {"duration": 0.1, "timestep": dt, "record_rate": rate}}
    res = simulate(load_scene(doc))
    assert res.summary["record_rate"] == rate
    assert res.summary["record_rate_recorded"] == pytest.approx(recorded, rel=1e-12)
    assert len(res["time"]) == samples
    np.testing.assert_allclose(np.diff(res["time"]), 1.0 / recorded, rtol=1e-9, atol=0)

    from origami.cli import main

    path = tmp_path / "s.json"
    path.write_text(__import__("json").dumps(doc))
    assert main(["simulate", str(path), "--out", str(tmp_path / "o"), "--no-render"]) == 0
    said = "recorded every step" in capsys.readouterr().out
    assert said == (recorded < rate)
