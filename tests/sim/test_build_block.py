"""The MJCF-parsed vertex block of :func:`origami.sim.build.build_spec` against the
element-by-element MjSpec calls it replaced (the slow reference): byte-identical models."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import origami.sim.build as build
from origami.sim.scene import builtin_scene_path, load_scene


def _api_vertex_block(kinds, x0, masses, inertias, order=None):
    """Reference: one ``add_body`` and one ``add_joint`` per element (bodies in ``order``)."""
    spec = mujoco.MjSpec()
    names, body_ids, joint_ids = [], np.full(len(kinds), -1, dtype=np.int64), [()] * len(kinds)
    nb = nj = 0
    for v in (range(len(kinds)) if order is None else order):
        kind, axes = kinds[v]
        if kind == "pinned":
            continue
        b = spec.worldbody.add_body(name=f"v{v}", pos=x0[v].tolist(), mass=float(masses[v]),
                                    ipos=[0, 0, 0], inertia=[float(inertias[v])] * 3)
        nb += 1
        body_ids[v] = nb
        js = []
        for a, ax in axes:
            b.add_joint(name=f"v{v}_{a}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=list(ax))
            names.append(f"v{v}_{a}")
            js.append((nj, np.array(ax, dtype=float)))
            nj += 1
        joint_ids[v] = tuple(js)
    return spec, names, body_ids, tuple(joint_ids)


def _bytes(m: mujoco.MjModel) -> bytes:
    buf = np.zeros(mujoco.mj_sizeModel(m), dtype=np.uint8)
    mujoco.mj_saveModel(m, None, buf)
    return buf.tobytes()


@pytest.mark.parametrize("doc", [
    builtin_scene_path("main_scene"),
    {"version": 1, "pattern": {"library": "miura_ori", "params": {"m": 3, "n": 3}},
     "ground": {"height": -0.01}, "folds": {"default": {"model": "spring", "stiffness": 1e-4}}},
    {"version": 1, "pattern": {"library": "miura_ori", "params": {"m": 2, "n": 2}},
     "joints": [{"vertices": [0, 1], "type": "pinned"}], "sim": {"layout": "per_face"}},
], ids=["main_scene", "miura_ground", "pinned_per_face"])
def test_vertex_block_compiles_to_the_api_model(doc, monkeypatch):
    scene = load_scene(doc)
    fast = build.build_model(scene)
    monkeypatch.setattr(build, "vertex_block", _api_vertex_block)
    slow = build.build_model(scene)
    assert _bytes(fast.model) == _bytes(slow.model)
    np.testing.assert_array_equal(fast.vertex_body, slow.vertex_body)
    for p, q in zip(fast.vertex_qpos, slow.vertex_qpos, strict=True):
        assert [a for a, _ in p] == [b for b, _ in q]
        for (_, u), (_, w) in zip(p, q, strict=True):
            np.testing.assert_array_equal(u, w)
    assert fast.joint_names == slow.joint_names


def test_vertex_block_in_body_order_compiles_to_the_api_model(monkeypatch):
    """The MJCF block and the API reference agree in the fill-reducing body order too."""
    import origami.sim.sheet as sheet

    monkeypatch.setattr(sheet, "BODY_ORDER_MIN_VERTICES", 0)
    scene = load_scene({"version": 1, "pattern": {"library": "miura_ori",
                                                  "params": {"m": 4, "n": 4}},
                        "joints": [{"vertices": [0, 1], "type": "pinned"}],
                        "folds": {"default": {"model": "spring", "stiffness": 1e-4}}})
    fast = build.build_model(scene)
    mov = fast.vertex_body >= 0
    assert not np.array_equal(fast.vertex_body[mov], np.arange(1, mov.sum() + 1))
    monkeypatch.setattr(build, "vertex_block", _api_vertex_block)
    slow = build.build_model(scene)
    assert _bytes(fast.model) == _bytes(slow.model)
    np.testing.assert_array_equal(fast.vertex_body, slow.vertex_body)
    assert fast.joint_names == slow.joint_names
