"""The sheet: vertex masses and inertias from mm to m, light vertices, one triangulator,
refinement keeping faces rigid in the start shape."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from sim_scenes import D4, degree4

from origami.errors import SceneError
from origami.pattern.mesh import triangulate
from origami.sim.build import build_model
from origami.sim.run import Simulation, simulate
from origami.sim.scene import load_scene
from origami.sim.sheet import (
    MIN_VERTEX_INERTIA,
    start_positions,
    triangulate_sheet,
    vertex_inertias,
)


@pytest.mark.parametrize("size", [1e-3, 1e-2, 1.0])
def test_sheets_from_mm_to_m_compile_and_run(size):
    sc = degree4(size=size)
    b = build_model(sc)  # compiled: no "mass and inertia ... mjMINVAL"
    assert (b.model.body_inertia[1:] >= MIN_VERTEX_INERTIA).all()
    res = simulate(sc)
    fa = np.degrees(res["fold_angles"][-1])
    assert np.isfinite(fa).all() and abs(fa[1]) > 30.0  # the servo folded crease 1 further
    assert res.summary["max_edge_strain"] < 5e-3


def test_light_vertices_1e_6_kg_and_exported_xml_loads(tmp_path):
    sc = degree4(density=800.0 * 1e-6 / 2e-4 * 1e-2)  # lightest vertex ~1e-8 kg
    b = build_model(sc)
    assert b.masses[3] < 1e-6
    path = tmp_path / "m.xml"
    path.write_text(b.spec.to_xml(), encoding="utf-8")
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.nbody == b.model.nbody
    res = simulate(sc)
    assert np.isfinite(res["fold_angles"]).all()


def test_vertex_inertia_has_no_dynamic_effect():
    """Slide joints see only the mass: scaling every inertia by 1e6 changes nothing."""
    sc = degree4(size=1e-2, duration=0.05)
    a, b = Simulation(sc), Simulation(sc)
    b.model.body_inertia[1:] *= 1e6
    mujoco.mj_setConst(b.model, b.data)
    b.reset()
    a.step(100)
    b.step(100)
    np.testing.assert_allclose(a.vertex_positions(), b.vertex_positions(), rtol=0,
                               atol=1e-12)


def test_vertex_inertias_rule():
    cp = load_scene({"version": 1, "pattern": {**D4, "scale": 0.01}}).pattern
    mesh = triangulate_sheet(cp)
    m = np.full(cp.num_vertices, 2.0)
    x, e = cp.vertices_coords, cp.edges_vertices
    le = np.linalg.norm(x[e[:, 1]] - x[e[:, 0]], axis=1)
    short = min(le[(e == 0).any(axis=1)])
    assert vertex_inertias(mesh, m)[0] == pytest.approx(0.4 * 2.0 * (short / 2) ** 2, rel=1e-12)
    assert vertex_inertias(mesh, m * 1e-30).min() == MIN_VERTEX_INERTIA
    m_in = m.copy()
    vertex_inertias(mesh, m_in)
    assert (m_in == 2.0).all()


def test_too_light_vertex_is_a_clear_error():
    with pytest.raises(SceneError, match=r"vertex \d+ has mass .* mjMINVAL"):
        build_model(degree4(density=1e-9))


def test_the_sheet_uses_the_package_triangulator():
    cp = load_scene({"version": 1, "pattern": {"library": "miura_ori",
                                               "params": {"m": 2, "n": 2}}}).pattern
    mesh = triangulate_sheet(cp)
    ref = triangulate(cp)
    np.testing.assert_array_equal(mesh.triangles, np.asarray(ref.faces_vertices))


def test_mesh_refinement_keeps_faces_rigid_in_the_start_shape():
    sc = load_scene({"version": 1, "pattern": {
        "library": "miura_ori", "params": {"m": 2, "n": 2, "a": 0.05, "b": 0.05,
                                           "fold_angle": 40},
        "mesh": {"max_area": 2e-4}}, "gravity": [0, 0, 0]})
    b = build_model(sc)
    assert b.mesh.pattern.num_vertices > sc.pattern.num_vertices
    np.testing.assert_allclose(b.start[: sc.pattern.num_vertices], start_positions(sc),
                               atol=1e-15)
    # every edge of the refined start shape has its flat (pattern) length
    ref = b.mesh.pattern.vertices_coords
    e = b.mesh.pattern.edges_vertices
    np.testing.assert_allclose(b.rest_lengths, np.linalg.norm(ref[e[:, 1]] - ref[e[:, 0]],
                                                              axis=1), rtol=1e-9)
    sim = Simulation(b)
    sim.step(10)
    assert np.abs(sim.face_flatness()).max() < 1e-6  # nothing loads the faces
