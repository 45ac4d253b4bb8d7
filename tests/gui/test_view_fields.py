"""Colour-map fields of the GUI (issue 14 item 10): membrane strain per triangle and fold-angle
error per crease, against hand cases and an independent edge-length derivation, and the
``/api/run_fields`` endpoint on a running simulation."""

from __future__ import annotations

import time

import numpy as np
import pytest
from gui_helpers import write_lift_scene, ws_until

from origami.gui.view_fields import crease_error, crease_ribbons, triangle_strain

RNG = np.random.default_rng(14)


@pytest.fixture
def dof_workers():
    """These tests count no DOF: the session runs without a DOF worker process."""
    return 0


def _strain_from_edge_lengths(X, x):
    """Green strain of one triangle from its three edge lengths (independent of F).

    Each reference edge D (in the triangle's plane) satisfies (|d|^2 - |D|^2) / 2 = D' E D;
    three edges give the three components of the symmetric 2 x 2 E.
    """
    b1 = (X[1] - X[0]) / np.linalg.norm(X[1] - X[0])
    n = np.cross(X[1] - X[0], X[2] - X[0])
    b2 = np.cross(n / np.linalg.norm(n), b1)
    rows, rhs = [], []
    for i, j in ((0, 1), (1, 2), (2, 0)):
        D = X[j] - X[i]
        u, v = D @ b1, D @ b2
        rows.append([u * u, 2 * u * v, v * v])
        rhs.append(0.5 * (np.sum((x[j] - x[i]) ** 2) - np.sum(D ** 2)))
    exx, exy, eyy = np.linalg.solve(np.array(rows), np.array(rhs))
    return np.linalg.eigvalsh(np.array([[exx, exy], [exy, eyy]]))


def _rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_stretched_triangle_has_its_hand_strain():
    """A 20 % stretch along x, then any rotation and shift: E_xx = (1.2^2 - 1) / 2 = 0.22."""
    X = np.array([[0.0, 0, 0], [2, 0, 0], [0.5, 1.5, 0]])
    x = X * [1.2, 1.0, 1.0]
    R = _rotation([0.3, -1.0, 0.4], 1.1)
    x = x @ R.T + [3.0, -2.0, 0.7]
    np.testing.assert_allclose(triangle_strain(X, x, [[0, 1, 2]]), [0.22], rtol=0, atol=1e-12)
    # compression shows as its magnitude: 10 % shorter along y, (0.81 - 1) / 2 = -0.095
    np.testing.assert_allclose(triangle_strain(X, X * [1, 0.9, 1], [[0, 1, 2]]), [0.095],
                               rtol=0, atol=1e-12)


def test_strain_agrees_with_the_edge_length_derivation():
    X = RNG.normal(size=(3 * 20, 3))
    x = X + 0.05 * RNG.normal(size=X.shape)
    tri = np.arange(len(X)).reshape(-1, 3)
    got = triangle_strain(X, x, tri)
    want = [np.abs(_strain_from_edge_lengths(X[t], x[t])).max() for t in tri]
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)
    assert np.all(got > 0)
    # a rigid motion strains nothing
    R = _rotation([1, 2, 3], 0.7)
    np.testing.assert_allclose(triangle_strain(X, X @ R.T + 5.0, tri), 0.0, atol=1e-12)


def _hinge(phi_deg):
    """Two unit triangles on the x axis; the first flap turned by phi (valley +)."""
    p = np.radians(phi_deg)
    x = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.cos(p), np.sin(p)], [0.5, -1, 0]])
    return x, np.array([[0, 1, 2], [1, 0, 3]]), np.array([[0, 1]])


@pytest.mark.parametrize(("phi", "reference", "error"),
                         [(37.0, 50.0, -13.0), (90.0, 90.0, 0.0), (-60.0, -45.0, -15.0),
                          (-120.0, 170.0, 70.0), (150.0, -150.0, -60.0)])
def test_crease_at_a_known_angle_has_its_error(phi, reference, error):
    x, tri, crease = _hinge(phi)
    a, err = crease_error(x, tri, crease, [reference])
    assert a[0] == pytest.approx(phi, abs=1e-9)
    assert err[0] == pytest.approx(error, abs=1e-9)  # wrapped into (-180, 180]
    assert -180.0 < err[0] <= 180.0


def test_crease_error_refuses_mismatched_references_and_ribbons_find_apexes():
    x, tri, crease = _hinge(30.0)
    with pytest.raises(ValueError, match="1 creases but 2 reference angles"):
        crease_error(x, tri, crease, [1.0, 2.0])
    # a boundary edge has one triangle: the other side is -1
    assert crease_ribbons(tri, [[0, 1], [1, 2]]).tolist() == [[0, 1, 2, 3], [1, 2, 0, -1]]


# ----------------------------------------------------------------------- the endpoint
WS = "ws://127.0.0.1:8765/ws"


def test_fields_endpoint_on_a_run(client, session, tmp_path):
    from origami.gui.simulation import decode_frame

    r = client.get("/api/run_fields")
    assert r.status_code == 200 and r.json() == {"available": False,
                                                 "message": "no run to show; press Run"}
    write_lift_scene(tmp_path, "lift.scene.json", to=0.5, end=0.5)
    assert client.post("/api/open", json={"path": "lift.scene.json"}).status_code == 200
    with client.websocket_connect(WS) as ws:
        assert client.post("/api/sim", json={"action": "start"}).status_code == 200
        ws_until(ws, lambda m: m["type"] == "ctrl" and m["time"] > 0.6)
        client.post("/api/sim", json={"action": "pause"})
        time.sleep(0.1)
        hello = session.sim.describe()
        # the crease gets a target after the run was built (the reference lookup is live)
        eid = hello["fold_edges"][0]
        session.design.doc["edges"][eid]["target"] = 120.0
        out = client.get("/api/run_fields").json()
        client.post("/api/sim", json={"action": "stop"})
    assert out["available"] and out["current"]
    frame = decode_frame(session.sim._last_frame)
    built = session.sim.sim.built
    x, tri = frame["positions"], np.asarray(built.mesh.triangles)
    want = [np.abs(_strain_from_edge_lengths(built.start[t], x[t])).max() for t in tri]
    np.testing.assert_allclose(out["strain"], want, rtol=1e-6, atol=1e-12)
    assert out["range"]["strain"][1] == pytest.approx(max(want), rel=1e-6)
    # the fold angle is the one the page's fold table shows (the frame's, float32)
    assert out["fold_angle"] == pytest.approx(frame["fold_angles"].tolist(), abs=1e-3)
    assert abs(out["fold_angle"][0]) > 10  # the ramp lifted the corner
    assert out["reference"] == [120.0] and out["reference_kind"] == ["target"]
    assert out["fold_error"][0] == pytest.approx(out["fold_angle"][0] - 120.0, abs=1e-6)
    a, b, c, d = out["creases"][0]
    assert sorted([a, b]) == sorted(built.mesh.pattern.edges_vertices[built.fold_edges[0]])
    assert {c, d} | {a, b} == {0, 1, 2, 3}
    assert {"kinetic", "fold"} <= set(out["energy"]) and all(
        np.isfinite(v) for v in out["energy"].values())
    assert out["info"]["strain"]["unit"] == "%" and out["info"]["fold_error"]["unit"] == "deg"


def test_fold_error_reference_is_the_rigid_prediction_at_the_same_stage():
    """Issue 14: on a sheet with a rigid path, the colour map's reference is rigid theory at
    the stage the sheet reached (its driven crease's angle).  A sheet in a closed rigid state
    (40 % of the way) has zero error against it, where against the file's targets it is off
    by most of the fold; the major and minor creases of a Miura differ there, so a single
    proportional guess (40 % of each target) is no substitute either."""
    from origami.gui.derived import compute_derived
    from origami.gui.folding import closed_state_at, fold_path, fold_targets
    from origami.gui.state import Design
    from origami.gui.view_fields import rigid_reference
    from origami.pattern.library import miura_ori

    d = Design(miura_ori(m=3, n=3))
    cp, targets, vids, eids, _ = fold_targets(d, 90.0)
    r = fold_path(cp, targets, vids, eids)
    assert r["method"] == "rigid"
    th, x, res = closed_state_at(r, 40.0)
    assert res < 1e-9
    mesh = compute_derived(d)["mesh"]
    assert len(mesh["coords"]) == len(x)  # the quads are split without new vertices
    tri = np.asarray(mesh["triangles"])
    fold_eids = mesh["fold_edges"]
    kinds = np.asarray(mesh["kinds"])
    edges = np.asarray(mesh["edges"])
    creases = edges[np.isin(kinds, ["M", "V"])]
    assert len(creases) == len(fold_eids)
    angle, _ = crease_error(x, tri, creases, np.zeros(len(creases)))
    ref = rigid_reference(r, eids, fold_eids, angle)
    assert ref is not None and np.isfinite(ref).all()
    _, err = crease_error(x, tri, creases, ref)
    np.testing.assert_allclose(err, 0.0, atol=1e-6)
    where = {e: i for i, e in enumerate(eids)}
    tgt = np.degrees([targets[where[e]] for e in fold_eids])
    _, err_target = crease_error(x, tri, creases, tgt)
    assert np.abs(err_target).min() > 20.0
    _, err_prop = crease_error(x, tri, creases, 0.4 * tgt)
    assert np.abs(err_prop).max() > 1.0
    # a sheet off the rigid state by 2 degrees on one undriven crease shows those 2 degrees
    # there (the reference follows the driven crease only)
    j = next(i for i, e in enumerate(fold_eids) if e != eids[r["driven"]])
    off = angle.copy()
    off[j] += 2.0
    ref2 = rigid_reference(r, eids, fold_eids, off)
    np.testing.assert_allclose(ref2, ref, atol=1e-9)
    np.testing.assert_allclose((off - ref2)[j], 2.0, atol=1e-6)
