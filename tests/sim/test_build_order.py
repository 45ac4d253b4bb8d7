"""The fill-reducing order of the vertex bodies: the same model, a smaller bending factor."""

from __future__ import annotations

import numpy as np
import pytest
from sim_scenes import spring_miura_doc

import origami.sim.sheet as sheet
from origami.sim.build import build_model
from origami.sim.scene import load_scene
from origami.sim.simulation import Simulation


def _miura(m: int, pinned: bool = False) -> dict:
    return spring_miura_doc(m, pinned=pinned, sim={"timestep": 1e-3, "record": ["positions"]})


def _both(doc: dict, monkeypatch, force: bool = True):
    """(ordered, natural) models of a scene; ``force`` applies the order at any size."""
    scene = load_scene(doc)
    with monkeypatch.context() as mp:
        if force:
            mp.setattr(sheet, "BODY_ORDER_MIN_VERTICES", 0)
        ordered = build_model(scene)
    with monkeypatch.context() as mp:
        mp.setattr(sheet, "BODY_ORDER_MIN_VERTICES", 10**9)
        natural = build_model(scene)
    return ordered, natural


@pytest.mark.parametrize("pinned", [False, True])
def test_body_order_is_the_same_model(monkeypatch, pinned):
    """441 vertices in the nested-dissection order: bodies permuted, every per-vertex field
    and the flex (its vertex list is in vertex order either way) the same, and the
    trajectories the same to round-off."""
    ordered, natural = _both(_miura(20, pinned), monkeypatch)
    mo, mn = ordered.model, natural.model
    mov = np.flatnonzero(natural.vertex_body >= 0)
    assert np.array_equal(natural.vertex_body[mov], np.arange(1, len(mov) + 1))
    assert not np.array_equal(ordered.vertex_body, natural.vertex_body)
    assert sorted(ordered.vertex_body[mov].tolist()) == list(range(1, len(mov) + 1))
    for f in ("body_mass", "body_inertia", "body_pos"):
        np.testing.assert_array_equal(getattr(mo, f)[ordered.vertex_body[mov]],
                                      getattr(mn, f)[natural.vertex_body[mov]])
    for f in ("nq", "nv", "nbody", "njnt", "nflexedge", "neq"):
        assert getattr(mo, f) == getattr(mn, f)
    # the flex lists its vertices in vertex order: same edges, same bending coefficients
    np.testing.assert_array_equal(mo.flex_edge, mn.flex_edge)
    np.testing.assert_array_equal(mo.flex_bending, mn.flex_bending)
    np.testing.assert_array_equal(mo.flex_vertbodyid, np.maximum(ordered.vertex_body, 0))
    so, sn = Simulation(ordered), Simulation(natural)
    so.step(300)
    sn.step(300)
    xo, xn = so.vertex_positions(), sn.vertex_positions()
    # CG stops at opt.tolerance (relative): the two numberings' iterates agree to that, not
    # to the last bit (measured 5e-10 m on this 0.2 m sheet with the pinned row)
    size = float(np.ptp(natural.start, axis=0).max())
    np.testing.assert_allclose(xo, xn, rtol=0, atol=mn.opt.tolerance * size)
    assert np.abs(xn - natural.start).max() > 1e-4  # it moved (falling, folding)


def test_body_order_shrinks_the_bending_factor(monkeypatch):
    """1681 vertices (above the threshold): MuJoCo's constant bending factor has fewer
    non-zeros than in vertex order (0.76 x measured; both compiled, nothing stepped)."""
    from origami.sim.build import build_spec

    scene = load_scene(_miura(40))
    counts = []
    for limit in (sheet.BODY_ORDER_MIN_VERTICES, 10**9):
        with monkeypatch.context() as mp:
            mp.setattr(sheet, "BODY_ORDER_MIN_VERTICES", limit)
            spec, plan = build_spec(scene)
            counts.append(spec.compile().nefm0L)
        if limit < 10**9:
            mov = plan.vertex_body_ids >= 0
            assert mov.sum() >= limit
            assert not np.array_equal(plan.vertex_body_ids[mov], np.arange(1, mov.sum() + 1))
    assert counts[0] < 0.8 * counts[1]


def test_small_sheets_keep_vertex_order():
    """Below the threshold the bodies are in vertex order (small models unchanged)."""
    b = build_model(load_scene(_miura(9)))
    mov = np.flatnonzero(b.vertex_body >= 0)
    assert len(mov) < sheet.BODY_ORDER_MIN_VERTICES
    assert np.array_equal(b.vertex_body[mov], np.arange(1, len(mov) + 1))
    assert sheet.vertex_body_order(b.mesh, b.vertex_body >= 0) is None


def test_body_order_is_a_nested_dissection(monkeypatch):
    """The order is a permutation whose first vertices (the top separator, eliminated
    last by MuJoCo's reverse factorisation) split the sheet: removing them leaves no
    bending stencil with vertices on both sides of the cut."""
    scene = load_scene(_miura(24))
    mesh = sheet.scene_mesh(scene)
    nv = mesh.pattern.num_vertices
    monkeypatch.setattr(sheet, "BODY_ORDER_MIN_VERTICES", 0)
    order = sheet.vertex_body_order(mesh, np.ones(nv, bool))
    assert sorted(order.tolist()) == list(range(nv))
    indptr, indices = sheet._flap_adjacency(mesh)
    xy = np.asarray(mesh.pattern.vertices_coords)[:, :2]
    axis = int(np.argmax(np.ptp(xy, axis=0)))
    med = np.median(xy[:, axis])
    left = xy[:, axis] < med
    cross = [v for v in np.flatnonzero(left)
             if (~left[indices[indptr[v]: indptr[v + 1]]]).any()]
    assert len(cross) and set(order[: len(cross)].tolist()) == set(cross)
    assert len(cross) < 0.1 * nv
