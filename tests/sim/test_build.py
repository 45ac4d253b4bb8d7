"""Model builder: lean compiled models, exact fold coefficients, MJCF round trip."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from origami.errors import SceneError
from origami.pattern.geometry import fold_angles
from origami.sim.build import (
    build_model,
    derive_options,
    mjcf_exact,
    start_positions,
    triangulate_sheet,
)
from origami.sim.scene import FoldSpec, builtin_scene_path, load_scene

SQUARE = {
    "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
    "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    "edges_assignment": ["B", "B", "B", "B", "V"],
    "faces_vertices": [[0, 1, 2], [0, 2, 3]],
}
DSBL = mujoco.mjtDisableBit


def scene(**extra):
    d = {"version": 1, "pattern": {"fold": SQUARE, "scale": 0.1}}
    d.update(extra)
    return load_scene(d)


def test_lean_counts_free_sheet_no_contact():
    b = build_model(scene(joints=[{"vertices": [0, 2], "type": "pinned"}]))
    m = b.model
    assert (m.nbody, m.njnt, m.nv, m.nu, m.ngeom, m.nflex, m.neq) == (3, 6, 6, 0, 0, 1, 1)
    assert m.opt.disableflags & DSBL.mjDSBL_CONTACT
    assert not m.opt.disableflags & DSBL.mjDSBL_GRAVITY
    assert m.flex_contype[0] == 0 and m.flex_conaffinity[0] == 0
    assert m.flex_selfcollide[0] == mujoco.mjtFlexSelf.mjFLEXSELF_NONE
    assert m.opt.enableflags & mujoco.mjtEnableBit.mjENBL_ENERGY  # energy is recorded
    assert b.vertex_body.tolist()[0] == -1 and b.vertex_body[1] > 0


def test_lean_counts_with_what_the_scene_uses():
    s = scene(gravity=[0, 0, 0], ground={"height": -0.01},
              joints=[{"vertices": [0, 2, 3], "type": "pinned"},
                      {"vertex": 1, "type": "slide", "axes": "z"}],
              actuators=[{"joint": "v1_z", "kp": 10}],
              objects=[{"shape": "sphere", "size": [0.01], "mass": 0.01, "pos": [0, 0, 0.1]}],
              sim={"record": ["positions"]})
    m = build_model(s).model
    assert (m.nbody, m.njnt, m.nu, m.ngeom) == (3, 2, 1, 2)  # v1 + ball; slide + free joint
    assert not m.opt.disableflags & DSBL.mjDSBL_CONTACT
    assert m.opt.disableflags & DSBL.mjDSBL_GRAVITY
    assert not m.opt.enableflags & mujoco.mjtEnableBit.mjENBL_ENERGY
    assert (m.flex_contype[0], m.flex_conaffinity[0]) == (2, 1)
    # sheet/ground/ball bits: sheet touches ground and ball, ball touches ground
    assert (m.geom_contype.tolist(), m.geom_conaffinity.tolist()) == ([1, 1], [2, 3])
    # contact off when the sheet does not collide and a lone ball has nothing to touch
    s2 = scene(contact={"sheet": False},
               objects=[{"shape": "box", "size": [0.01] * 3, "mass": 0.01}])
    assert build_model(s2).model.opt.disableflags & DSBL.mjDSBL_CONTACT


def test_pinned_all_and_per_face_layout():
    s = scene(vertices="pinned", joints=[{"vertex": 1, "type": "free"}],
              sim={"layout": "per_face"})
    b = build_model(s)
    assert (b.model.nflex, b.model.neq, b.model.njnt) == (2, 1, 3)  # face1 is rigid: no eq
    assert mjcf_exact(b)
    with pytest.raises(SceneError, match="self-collision needs layout 'single'"):
        build_model(scene(contact={"self_collision": "auto"}, sim={"layout": "per_face"}))


def test_single_layout_free_fold_is_zeroed_and_panels_kept():
    s = load_scene({"version": 1, "pattern": {"library": "single_crease",
                                              "params": {"width": 0.2, "height": 0.1}}})
    b = build_model(s)
    mesh = b.mesh
    assert len(mesh.fold_edges) == 1 and len(mesh.panel_edges) == 2
    blocks = b.model.flex_bending.reshape(-1, 17)
    assert len(b.edits) == 1  # the fold; the face diagonals keep MuJoCo's (flat) blocks
    nonzero = [k for k in range(len(blocks)) if np.abs(blocks[k]).max() > 0]
    assert len(nonzero) == 2  # the two face diagonals keep their bending
    m = b.model
    fold = [int(a) for a in b.edit_adr
            if sorted(b.mesh.pattern.edges_vertices[b.mesh.fold_edges[0]].tolist())
            == sorted(m.flex_edge[a].tolist())]
    assert len(fold) == 1 and np.all(blocks[fold[0]] == 0.0)  # a free hinge


def test_start_shape_from_fold_angles_and_transform():
    s = scene(shape={"fold_angles": {"4": -60}, "offset": [0, 0, 0.5], "euler": [0, 0, 90]})
    x = start_positions(s)
    mesh = triangulate_sheet(s.pattern)
    ang = fold_angles(x, mesh.triangles, mesh.pattern.edges_vertices[mesh.fold_edges])
    assert np.degrees(ang[0]) == pytest.approx(-60.0, abs=1e-9)
    assert x[0].tolist() == pytest.approx([0, 0, 0.5], abs=1e-12)
    assert x[1].tolist() == pytest.approx([0, 0.1, 0.5], abs=1e-12)  # (0.1, 0) turned 90 deg


def test_derived_timestep_follows_the_stiffest_resolved_element():
    soft = derive_options(scene())
    assert soft["timestep"] == 2e-3 and soft["reason"].startswith("accuracy")
    stiff = derive_options(scene(actuators=[{"joint": "v1_z", "kp": 1e4}]))
    assert stiff["timestep"] < 2e-3 and stiff["reason"] == "actuator act0"
    m_a = 0  # a critically damped servo: kv = 2 sqrt(kp m_a) > 0
    assert stiff["kv"]["act0"] > m_a
    fixed = derive_options(scene(sim={"timestep": 1e-4}))
    assert fixed["timestep"] == 1e-4 and fixed["edge_solref"] == (5e-5, 1.0)


def test_mjcf_round_trip(tmp_path):
    """Free folds, per-face layout: no post-compile edits, so the MJCF is the model."""
    s = load_scene(builtin_scene_path())
    assert not mjcf_exact(build_model(s, layout="per_face"))  # spring folds: edited blocks
    s = s.replace(folds=FoldSpec(), fold_overrides={})
    b = build_model(s, layout="per_face")
    assert mjcf_exact(b)
    path = tmp_path / "model.xml"
    path.write_text(b.spec.to_xml())
    m2 = mujoco.MjModel.from_xml_path(str(path))
    m1 = b.model
    for attr in ("nbody", "njnt", "nv", "nu", "nflex", "ngeom", "neq", "nflexedge"):
        assert getattr(m2, attr) == getattr(m1, attr), attr
    # MJCF prints numbers with ~7 significant digits (e.g. the hinge flexes' Young's modulus)
    np.testing.assert_allclose(m2.flex_bending, m1.flex_bending, rtol=1e-5, atol=0)
    np.testing.assert_allclose(m2.body_mass, m1.body_mass, rtol=1e-6, atol=0)
    d1, d2 = mujoco.MjData(m1), mujoco.MjData(m2)
    for _ in range(200):
        mujoco.mj_step(m1, d1)
        mujoco.mj_step(m2, d2)
    np.testing.assert_allclose(d2.qpos, d1.qpos, rtol=0, atol=1e-6)


def test_self_collision_single_layout():
    sc = load_scene({"version": 1, "pattern": {"fold": SQUARE, "scale": 0.1},
                     "contact": {"self_collision": "auto"}, "gravity": [0, 0, 0]})
    m = build_model(sc).model
    assert m.flex_selfcollide[0] == mujoco.mjtFlexSelf.mjFLEXSELF_AUTO
    assert not m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT


def test_per_edge_overrides_and_continuum_stiffness():
    sc = load_scene({"version": 1, "pattern": {"library": "degree4_vertex",
                                              "params": {"radius": 0.1}},
                     "material": {"young": 4e9, "thickness": 5e-4, "poisson": 0.25},
                     "folds": {"default": {"model": "continuum", "width": 1e-3},
                               "edges": {"1": {"model": "free"},
                                         "2": {"model": "spring", "stiffness": 0.3,
                                               "rest_angle": -20}}}})
    b = build_model(sc)
    d_rig = 4e9 * 5e-4**3 / (12 * (1 - 0.25**2))
    expect_k = d_rig * 0.1 / (4 * 1e-3)
    np.testing.assert_allclose(b.fold_k, [expect_k, 0.0, 0.3, expect_k], rtol=1e-12)
    assert b.fold_rest[2] == pytest.approx(np.radians(-20))
    assert b.fold_rest[0] == 0.0  # "initial": the flat start


def test_elastic_sheet_uses_flex_stretch_instead_of_edge_constraints():
    el = scene(material={"in_plane": "elastic", "young": 1e7},
               folds={"default": {"model": "spring", "stiffness": 1e-3}})
    b = build_model(el)
    m = b.model
    assert m.neq == 0  # no <equality><flex>: MuJoCo refuses it together with stretch
    assert m.flex_stiffness.size and np.abs(m.flex_stiffness).max() > 0
    assert np.abs(m.flex_bending).max() > 0  # the fold spring: the package's block
    assert build_model(scene()).model.neq == 1
    with pytest.raises(SceneError, match="material.in_plane: an elastic sheet needs layout"):
        build_model(scene(material={"in_plane": "elastic"}, sim={"layout": "per_face"}))
    with pytest.raises(SceneError, match="material.in_plane: in-plane behaviour must be one of"):
        scene(material={"in_plane": "rubber"})


def test_mujoco_model_error_is_one_line():
    """MuJoCo's compile errors carry a second line ("Element name ..., id ..."); the
    SceneError joins them into one (issue 13 item 10)."""
    from origami.sim.scene import _SQUARE_FOLD

    flat = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]  # coplanar: no convex hull
    doc = {"version": 1, "pattern": {"fold": _SQUARE_FOLD},
           "objects": [{"name": "flat", "shape": "mesh", "mass": 0.01, "pos": [0, 0, 0.5],
                        "mesh": {"vertices": flat,
                                 "faces": [[0, 1, 2], [1, 3, 2], [0, 2, 3], [0, 3, 1]]}}]}
    with pytest.raises(SceneError) as info:
        build_model(load_scene(doc))
    msg = str(info.value)
    assert msg.startswith("MuJoCo rejected the model:") and "coplanar" in msg
    assert "\n" not in msg and "flat_mesh" in msg
