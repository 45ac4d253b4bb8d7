"""Projection of a rounded pattern onto rigid flat-foldability (issue 14: Origami Simulator's
``miura-ori.svg`` has no rigid path as written; after the projection it has one).

Certificates: the residuals of the conditions after the projection (Kawasaki and face
closure, zero for an exactly rigid flat-foldable quad mesh); the closure residual of the
folded state on the projected sheet, from the kinematics' own closure system (a different
computation: rotations around each vertex); the vertex moves against the scale-aware bound.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from origami.gui.flat_projection import PROJECTION_RTOL, flatness_residuals, project_flat_foldable
from origami.gui.folding import closed_state_at, fold_path, fold_targets, set_fold_percent
from origami.gui.state import Design
from origami.pattern.library import miura_ori

PATTERNS = Path(__file__).resolve().parents[2].parent / "shared" / "patterns"


def _closure(cp, th) -> float:
    from origami.kinematics.closure import closure_system

    s = closure_system(cp)
    return float(np.abs(s.residual(th[s.hinges])).max(initial=0.0))


def _rounded_miura(scale=1.0, noise=2e-5, seed=3):
    """A 4 x 4 Miura, scaled, with its coordinates off by ``noise`` of a cell (rounding)."""
    cp = miura_ori(m=4, n=4)
    x = np.array(cp.vertices_coords, dtype=float) * scale
    x[:, :2] += noise * scale * np.random.default_rng(seed).standard_normal((len(x), 2))
    return cp.replace(vertices_coords=x)


@pytest.mark.parametrize("scale", [1.0, 970.0])
def test_rounded_miura_gets_a_rigid_path_after_projection(scale):
    d = Design(_rounded_miura(scale))
    cp, targets, vids, eids, _ = fold_targets(d, 90.0)
    assert np.abs(flatness_residuals(cp)).max() > 1e-6  # not flat foldable as given
    r = fold_path(cp, targets, vids, eids)
    assert r["method"] == "rigid", r.get("reason")
    info = r["projection"]  # it needed the projection
    assert info["projected"] and info["residual_after"] < 1e-12
    lmin = min(np.linalg.norm(np.subtract(*np.asarray(cp.vertices_coords)[list(e), :2]))
               for e, k in zip(cp.edges_vertices, cp.edges_assignment, strict=True) if k in "MV")
    assert 0 < info["moved"] <= PROJECTION_RTOL * lmin
    moved = np.linalg.norm(np.asarray(r["cp"].vertices_coords)[:, :2]
                           - np.asarray(cp.vertices_coords)[:, :2], axis=1).max()
    assert moved == pytest.approx(info["moved"], rel=1e-9)
    assert np.abs(flatness_residuals(r["cp"])).max() < 1e-12
    th, x, res = closed_state_at(r, 60.0)
    assert res < 1e-9 and _closure(r["cp"], th) < 1e-9  # folded, and closed on that sheet
    # the slider's edit moves the design onto the projected sheet and says so
    out = set_fold_percent(d, r, eids, 60.0, vids)
    assert any("projected onto flat-foldability" in n for n in out["notices"])
    cp2, *_ = fold_targets(d, 90.0)
    np.testing.assert_allclose(cp2.vertices_coords[:, :2], r["cp"].vertices_coords[:, :2],
                               rtol=0, atol=1e-12 * scale)
    th2 = np.array([np.radians(d.doc["edges"][e]["angle"] or 0.0) for e in eids])
    assert _closure(cp2, th2) < 1e-8


def test_a_pattern_that_is_not_flat_foldable_is_left_alone():
    """A degree-4 vertex 10 degrees off Kawasaki is a design, not a rounding: refused."""
    from origami.pattern.model import CreasePattern

    a = np.radians([0, 60, 170, 280])
    xy = np.vstack([[0.0, 0.0], np.c_[np.cos(a), np.sin(a)]])
    cp = CreasePattern(xy, [[0, 1], [0, 2], [0, 3], [0, 4], [1, 2], [2, 3], [3, 4], [4, 1]],
                       "MVMMBBBB")
    # sectors 60, 110, 110, 80 degrees: alternating sum -20 degrees
    assert np.abs(flatness_residuals(cp)).max() == pytest.approx(np.radians(20), abs=1e-12)
    out, info = project_flat_foldable(cp)
    assert out is cp and not info["projected"] and "not a rounding error" in info["reason"]


def test_an_exact_pattern_is_not_moved():
    cp = miura_ori(m=3, n=3)
    out, info = project_flat_foldable(cp)
    assert out is cp and info["reason"] == "already flat foldable"


@pytest.mark.slow
def test_origami_simulator_miura_svg_folds_rigidly_after_projection(client, session, tmp_path):
    """The file of the issue: no rigid branch as written (second-order rigid flat state),
    a rigid path to 100 % after the projection; the slider sets a closed start and Run
    starts from it."""
    src = PATTERNS / "miura-ori.svg"
    if not src.is_file():
        pytest.skip(f"{src} is not on this machine")
    shutil.copy(src, tmp_path / src.name)
    assert client.post("/api/open", json={"path": src.name}).status_code == 200
    import time

    deadline = time.monotonic() + 900  # the path is computed in a thread: wait for it
    r = client.get("/api/fold", params={"wait": 60}).json()
    while r.get("state") == "computing" and time.monotonic() < deadline:
        r = client.get("/api/fold", params={"wait": 60}).json()
    assert r["state"] == "rigid", r
    assert r["projection"]["projected"] and r["reached"] == 100.0
    assert r["projection"]["residual_before"] > 1e-5  # the file's rounding
    assert "projected onto flat-foldability" in r["message"]
    out = client.post("/api/fold/set", json={"percent": 40}).json()
    assert out["result"]["method"] == "rigid", out
    assert any("projected onto flat-foldability" in n for n in out["result"]["notices"])
    cp, targets, vids, eids, _ = fold_targets(session.design)
    assert np.abs(flatness_residuals(cp)).max() < 1e-10
    th = np.array([np.radians(session.design.doc["edges"][e]["angle"] or 0.0) for e in eids])
    assert _closure(cp, th) < 1e-8
    session.scene()  # the start shape is accepted by the scene (closure check)
