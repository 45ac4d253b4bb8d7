"""FOLD reading and writing: frames, metadata, flat 3D files, folded forms, round trips."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from origami.errors import PatternError
from origami.pattern.fold_io import fold_to_pattern, pattern_to_fold, read_fold, write_fold
from origami.pattern.model import CreasePattern


def square(diagonal="V", angle=180.0, **extra):
    d = {
        "file_spec": 1.1,
        "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
        "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
        "edges_assignment": ["B", "B", "B", "B", diagonal],
        "edges_foldAngle": [None, None, None, None, angle],
    }
    d.update(extra)
    return d


def test_minimal_dict_gets_ccw_faces():
    cp = fold_to_pattern(square())
    assert cp.num_faces == 2
    xy = cp.vertices_coords[:, :2]
    for face in cp.faces_vertices:
        p = xy[list(face)]
        area = 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
        assert area == pytest.approx(0.5, abs=1e-12)


def test_missing_fold_angle_means_flat_targets_and_null_is_nan():
    d = square()
    del d["edges_foldAngle"]
    cp = fold_to_pattern(d)
    np.testing.assert_array_equal(np.isnan(cp.edges_foldAngle), [True] * 4 + [False])
    assert cp.edges_foldAngle[4] == 0.0
    cp2 = fold_to_pattern(square(angle=None))
    assert np.isnan(cp2.edges_foldAngle[4])


def test_fold_10_plural_angle_key():
    d = square()
    d["edges_foldAngles"] = d.pop("edges_foldAngle")
    assert fold_to_pattern(d).edges_foldAngle[4] == 180.0


def test_unknown_and_namespaced_keys_round_trip():
    d = square(**{"cpedit:page": {"xMax": 1}, "frame_title": "t", "myKey": [1, 2, 3]})
    cp = fold_to_pattern(d)
    assert cp.metadata["cpedit:page"] == {"xMax": 1}
    out = pattern_to_fold(cp)
    assert out["cpedit:page"] == {"xMax": 1}
    assert out["myKey"] == [1, 2, 3]
    assert out["frame_title"] == "t"
    assert out["file_spec"] == 1.2 and out["file_creator"] == "origami"


def test_stale_index_arrays_are_not_written():
    d = square(vertices_edges=[[0, 3], [0, 1], [1, 2], [2, 3]], **{"edges_x:flag": [0] * 5})
    cp = fold_to_pattern(d)
    assert "vertices_edges" in pattern_to_fold(cp)
    assert pattern_to_fold(cp)["edges_x:flag"] == [0] * 5
    smaller = CreasePattern(
        [[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB", metadata=cp.metadata
    )
    assert "vertices_edges" not in pattern_to_fold(smaller)
    assert "edges_x:flag" not in pattern_to_fold(smaller)


def test_frames_inherit_from_parent():
    d = square()
    d["file_frames"] = [
        {
            "frame_classes": ["foldedForm"],
            "frame_inherit": True,
            "frame_parent": 0,
            "vertices_coords": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 0, 0]],
        },
        {"frame_inherit": True, "frame_parent": 1, "frame_title": "grandchild"},
        {
            "vertices_coords": [[0, 0], [2, 0], [0, 2]],
            "edges_vertices": [[0, 1], [1, 2], [2, 0]],
            "edges_assignment": ["B", "B", "B"],
        },
    ]
    key = fold_to_pattern(d)
    assert key.num_vertices == 4 and "file_frames" in key.metadata
    child = fold_to_pattern(d, frame=1)  # inherits edges/assignment, own coords
    assert child.num_edges == 5
    np.testing.assert_array_equal(child.vertices_coords[3], [1, 0, 0])  # folded flat
    assert "file_frames" not in child.metadata
    grand = fold_to_pattern(d, frame=2)  # inherits coords from frame 1, edges from 0
    assert grand.metadata["frame_title"] == "grandchild"
    np.testing.assert_array_equal(grand.vertices_coords, child.vertices_coords)
    alone = fold_to_pattern(d, frame=3)  # no inheritance
    assert alone.num_vertices == 3 and alone.num_faces == 1
    assert fold_to_pattern(d, frame="foldedForm").num_edges == 5


def test_frame_errors():
    d = square()
    d["file_frames"] = [
        {"frame_inherit": True, "frame_parent": 2},
        {"frame_inherit": True, "frame_parent": 1},
    ]
    with pytest.raises(PatternError, match="cycle"):
        fold_to_pattern(d, frame=2)
    with pytest.raises(PatternError, match="frames 0..2"):
        fold_to_pattern(d, frame=7)
    with pytest.raises(PatternError, match="no frame has frame_classes containing 'x:y'"):
        fold_to_pattern(square(), frame="x:y")
    with pytest.raises(PatternError, match="frame must be an index"):
        fold_to_pattern(square(), frame=1.5)
    d["file_frames"] = [{"frame_inherit": True, "frame_parent": 9}]
    with pytest.raises(PatternError, match="frame 1.*frame_parent"):
        fold_to_pattern(d, frame=1)


def test_key_frame_without_geometry_uses_first_frame_with_it():
    d = {"file_spec": 1.1, "file_frames": [square()]}
    assert fold_to_pattern(d).num_edges == 5


@pytest.mark.parametrize(
    ("axis", "mapping"),
    [(1, lambda x, y, z: (x, -z)), (0, lambda x, y, z: (y, z)), (2, lambda x, y, z: (x, y))],
)
def test_axis_aligned_3d_is_flat_with_a_proper_rotation(axis, mapping):
    rng = np.random.default_rng(3)
    xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]) + rng.normal(0, 0.01, (4, 2))
    v3 = np.insert(xy, axis, 0.0, axis=1)
    d = square()
    d["vertices_coords"] = v3.tolist()
    cp = fold_to_pattern(d)
    assert cp.is_flat
    expected = np.array([mapping(*p) for p in v3])
    np.testing.assert_allclose(cp.vertices_coords[:, :2], expected, atol=1e-15)
    # a proper rotation keeps orientation: the triangle 0-1-2 keeps its handedness seen
    # from the former zero axis
    tri = v3[[0, 1, 2]]
    n = np.cross(tri[1] - tri[0], tri[2] - tri[0])
    p = cp.vertices_coords[[0, 1, 2], :2]
    area2 = (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[2, 0] - p[0, 0]) * (p[1, 1] - p[0, 1])
    assert np.sign(area2) == np.sign(n[axis])


def test_clockwise_faces_are_reoriented_and_face_keys_dropped():
    d = square(faces_vertices=[[0, 2, 1], [0, 3, 2]], faces_edges=[[4, 1, 0], [3, 2, 4]])
    cp = fold_to_pattern(d)
    assert cp.faces_vertices == ((1, 2, 0), (2, 3, 0))
    assert "faces_edges" not in cp.metadata


def test_folded_form_keeps_3d_coordinates_and_coincident_vertices():
    d = {
        "frame_classes": ["foldedForm"],
        "vertices_coords": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 0.0]],
        "edges_vertices": [[0, 1], [1, 2], [2, 0], [1, 3], [3, 2]],
        "edges_assignment": ["V", "B", "B", "B", "B"],
        "faces_vertices": [[0, 1, 2], [3, 2, 1]],
    }
    with pytest.raises(PatternError, match="coincides"):
        fold_to_pattern({k: v for k, v in d.items() if k != "frame_classes"})
    cp = fold_to_pattern(d)
    assert cp.num_vertices == 4 and cp.faces_vertices == ((0, 1, 2), (3, 2, 1))
    d3 = dict(d, vertices_coords=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    cp3 = fold_to_pattern(d3)
    assert not cp3.is_flat
    assert pattern_to_fold(cp3)["vertices_coords"][3] == [0, 0, 1]


def test_folded_form_zero_length_edge_refused():
    d = {
        "frame_classes": ["foldedForm"],
        "vertices_coords": [[0, 0, 1], [0, 0, 1], [0, 1, 0]],
        "edges_vertices": [[0, 1], [1, 2], [2, 0]],
        "edges_assignment": ["B", "B", "B"],
    }
    with pytest.raises(PatternError, match="edge 0: has zero length"):
        fold_to_pattern(d)


def test_edges_and_assignment_derived_from_faces():
    d = {
        "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
        "faces_vertices": [[0, 1, 2], [0, 2, 3]],
    }
    cp = fold_to_pattern(d)
    assert cp.num_edges == 5
    assert sorted(cp.edges_assignment.tolist()) == ["B", "B", "B", "B", "U"]


def test_crossing_edges_refused_unless_planarized():
    d = {
        "vertices_coords": [[0, 0], [2, 0], [2, 2], [0, 2]],
        "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]],
        "edges_assignment": ["B", "B", "B", "B", "M", "V"],
    }
    with pytest.raises(PatternError, match=r"edge 4: crosses or \w+ edge 5.*planarize"):
        fold_to_pattern(d, source="x.fold")
    cp = fold_to_pattern(d, planarize=True)
    assert (cp.num_vertices, cp.num_edges, cp.num_faces) == (5, 8, 4)
    assert sorted(cp.edges_assignment.tolist()).count("M") == 2


def test_write_read_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(7)
    v = rng.random((4, 2)) * [[1, 0.3]] + [[0, 0]]
    v = np.array([[0, 0], [1.1, 0.0], [1.3, 0.9], [0.1, 1.2]]) + rng.normal(0, 1e-3, (4, 2))
    cp = CreasePattern(
        v, [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBM", [np.nan] * 4 + [-123.456789]
    )
    path = tmp_path / "p.fold"
    write_fold(cp, path)
    back = read_fold(path)
    np.testing.assert_array_equal(back.vertices_coords, cp.vertices_coords)
    np.testing.assert_array_equal(back.edges_vertices, cp.edges_vertices)
    np.testing.assert_array_equal(back.edges_assignment, cp.edges_assignment)
    np.testing.assert_array_equal(back.edges_foldAngle, cp.edges_foldAngle)
    d = json.loads(path.read_text())
    assert d["edges_foldAngle"][0] is None and d["faces_vertices"]
    assert d["frame_classes"] == ["creasePattern"]


def test_write_is_atomic(tmp_path, monkeypatch):
    path = tmp_path / "keep.fold"
    path.write_text("original")
    cp = fold_to_pattern(square())

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        write_fold(cp, path)
    assert path.read_text() == "original"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.fold"]


def test_read_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.fold"
    bad.write_text('{"vertices_coords": [[0, 0], [1, 0]], "edges_vertices": [[0, 1]],\n oops}')
    with pytest.raises(PatternError, match=r"bad\.fold: malformed JSON at line 2 column 2"):
        read_fold(bad)
    bad.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(PatternError, match="bad.fold: "):
        read_fold(bad)
    with pytest.raises(FileNotFoundError, match="nothere.fold"):
        read_fold(tmp_path / "nothere.fold")


def test_three_d_write_keeps_3d_and_attributes():
    cp = CreasePattern(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0.5]],
        [[0, 1], [1, 2], [2, 0]],
        "BBB",
        metadata={"frame_attributes": ["2D"]},
    )
    d = pattern_to_fold(cp)
    assert len(d["vertices_coords"][0]) == 3
    assert d["frame_attributes"] == ["3D"]
    assert d["frame_classes"] == ["foldedForm"]


def test_flat_folded_form_with_overlapping_layers_is_a_folded_state():
    # a square folded along x = 1 so the right half lies (shifted) over the left half
    d = {
        "frame_classes": ["foldedForm"],
        "vertices_coords": [[0, 0], [1, 0], [0.2, 0.1], [0.2, 1.1], [1, 1], [0, 1]],
        "edges_vertices": [[0, 1], [1, 4], [4, 5], [5, 0], [1, 2], [2, 3], [3, 4]],
        "edges_assignment": ["B", "V", "B", "B", "B", "B", "B"],
        "faces_vertices": [[0, 1, 4, 5], [1, 2, 3, 4]],
    }
    cp = fold_to_pattern(d)
    assert cp.faces_vertices == ((0, 1, 4, 5), (1, 2, 3, 4))  # kept as written
    d.pop("frame_classes")
    with pytest.raises(PatternError, match="crosses or touches"):
        fold_to_pattern(d)


def test_unserialisable_metadata_refused_before_writing(tmp_path):
    cp = CreasePattern(
        [[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB", metadata={"x:bad": float("nan")}
    )
    with pytest.raises(PatternError, match="key 'x:bad': cannot be written as FOLD JSON"):
        write_fold(cp, tmp_path / "n.fold")
    assert list(tmp_path.iterdir()) == []


def _random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def _area2(p):
    return (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[2, 0] - p[0, 0]) * (p[1, 1] - p[0, 1])


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4, 5])
def test_tilted_plane_is_flat_by_a_proper_rotation(seed):
    from origami.pattern.fold_geometry import plane_frame as _plane_frame

    rng = np.random.default_rng(seed)
    xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]]) + rng.normal(0, 0.01, (4, 2))
    rot = _random_rotation(rng)
    offset = rng.normal(0, 5, 3)
    v3 = np.column_stack([xy, np.zeros(4)]) @ rot.T + offset
    # faces CCW in the original picture, i.e. seen from the tip of rot @ e_z
    d = square(vertices_coords=v3.tolist(), faces_vertices=[[0, 1, 2], [0, 2, 3]],
               faces_edges=[[0, 1, 4], [4, 2, 3]])
    cp = fold_to_pattern(d)
    assert cp.is_flat
    p2 = cp.vertices_coords[:, :2]
    # an isometry of the sheet
    dist = lambda p: np.linalg.norm(p[:, None] - p[None], axis=-1)  # noqa: E731
    np.testing.assert_allclose(dist(p2), dist(xy), rtol=0, atol=1e-12)
    # the documented rotation: normal with its largest component positive
    n = rot[:, 2] * np.sign(rot[np.argmax(np.abs(rot[:, 2])), 2])
    frame = _plane_frame(rot[:, 2])
    np.testing.assert_allclose(frame[2], n, atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(frame), 1.0, atol=1e-12)
    np.testing.assert_allclose(p2, v3 @ frame[:2].T, atol=1e-12)
    # handedness: orientation in 2D = orientation seen from the tip of n
    for tri in ([0, 1, 2], [1, 3, 2], [3, 0, 1]):
        t3 = v3[tri]
        s3 = np.sign(np.cross(t3[1] - t3[0], t3[2] - t3[0]) @ n)
        assert np.sign(_area2(p2[tri])) == s3
    same_side = np.sign(rot[:, 2] @ n) > 0
    if same_side:  # faces were CCW seen from n: kept as written, face keys kept
        assert cp.faces_vertices == ((0, 1, 2), (0, 2, 3))
        assert "faces_edges" in cp.metadata
    else:  # seen from the other side: reoriented CCW and the face keys dropped
        assert cp.faces_vertices == ((2, 1, 0), (3, 2, 0))
        assert "faces_edges" not in cp.metadata


def test_plane_frame_reduces_to_the_axis_aligned_maps():
    from origami.pattern.fold_geometry import plane_frame as _plane_frame

    p = np.array([[0.3, -0.7, 1.9]])
    np.testing.assert_array_equal((p @ _plane_frame([0, 0, 1])[:2].T)[0], [0.3, -0.7])
    np.testing.assert_array_equal((p @ _plane_frame([0, -1, 0])[:2].T)[0], [0.3, -1.9])
    np.testing.assert_array_equal((p @ _plane_frame([2, 0, 0])[:2].T)[0], [-0.7, 1.9])
    # continuity: a plane tilted by 1e-6 from x-z gives nearly the (x, -z) picture
    t = 1e-6
    v3 = np.array([[0, 0, 0], [1, t, 0], [1, t, 1], [0, 0, 1.0]])
    cp = fold_to_pattern(square(vertices_coords=v3.tolist()))
    assert cp.is_flat
    np.testing.assert_allclose(cp.vertices_coords[:, :2], v3[:, [0, 2]] * [1, -1], atol=1e-11)


def test_slightly_non_planar_3d_is_not_flat():
    rng = np.random.default_rng(7)
    rot = _random_rotation(rng)
    xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    v3 = np.column_stack([xy, [0, 0, 1e-6, 0]]) @ rot.T  # one vertex 1e-6 off the plane
    cp = fold_to_pattern(square(vertices_coords=v3.tolist()))
    assert not cp.is_flat
    np.testing.assert_allclose(cp.vertices_coords, v3, atol=0)


def _with_frames():
    folded = {"frame_classes": ["foldedForm"], "frame_inherit": True, "frame_parent": 0,
              "vertices_coords": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 0, 0.0]]}
    return square(file_frames=[folded], vertices_edges=[[0, 3, 4], [0, 1], [1, 2, 4], [2, 3]],
                  faceOrders=[[0, 1, 1]], faces_vertices=[[0, 1, 2], [0, 2, 3]],
                  **{"cpedit:page": {"xMax": 1}})


def test_unchanged_pattern_writes_frames_and_element_keys_back():
    from origami.pattern.fold_io import DIGEST_KEY

    cp = fold_to_pattern(_with_frames())
    assert DIGEST_KEY in cp.metadata
    out = pattern_to_fold(cp)
    assert DIGEST_KEY not in out
    assert out["file_frames"] == _with_frames()["file_frames"]
    assert out["vertices_edges"] == _with_frames()["vertices_edges"]
    assert out["faceOrders"] == [[0, 1, 1]]
    # and through a file: the frame still reads
    again = fold_to_pattern(json.loads(json.dumps(out)), frame=1)
    np.testing.assert_array_equal(again.vertices_coords[3], [1, 0, 0])


@pytest.mark.parametrize("change", ["move", "angle", "triangulate", "renumber"])
def test_changed_pattern_drops_stale_frames_and_element_keys(change):
    cp = fold_to_pattern(_with_frames())
    if change == "move":  # same sizes, different geometry
        v = cp.vertices_coords.copy()
        v[2, :2] = [1.2, 1.1]
        cp2 = CreasePattern(v, cp.edges_vertices, cp.edges_assignment, cp.edges_foldAngle,
                            cp.faces_vertices, metadata=cp.metadata)
    elif change == "angle":
        f = cp.edges_foldAngle.copy()
        f[4] = 90.0
        cp2 = CreasePattern(cp.vertices_coords, cp.edges_vertices, cp.edges_assignment, f,
                            cp.faces_vertices, metadata=cp.metadata)
    elif change == "renumber":  # same sizes, edges listed in another order
        perm = [4, 0, 1, 2, 3]
        cp2 = CreasePattern(cp.vertices_coords, cp.edges_vertices[perm],
                            cp.edges_assignment[perm], cp.edges_foldAngle[perm],
                            cp.faces_vertices, metadata=cp.metadata)
    else:
        from origami.pattern.mesh import triangulate

        cp2 = triangulate(cp, max_area=0.05)
        assert cp2.num_vertices > 4
    out = pattern_to_fold(cp2)
    for key in ("file_frames", "vertices_edges", "faceOrders"):
        assert key not in out, key
    assert out["cpedit:page"] == {"xMax": 1}  # does not describe the arrays: kept
    assert out["frame_classes"] == ["creasePattern"]


def test_without_digest_frames_checked_by_length():
    cp = fold_to_pattern(_with_frames())
    meta = {k: v for k, v in cp.metadata.items() if k != "origami:fold_digest"}
    same = CreasePattern(cp.vertices_coords, cp.edges_vertices, cp.edges_assignment,
                         cp.edges_foldAngle, cp.faces_vertices, metadata=meta)
    assert "file_frames" in pattern_to_fold(same)
    bigger = CreasePattern(np.vstack([cp.vertices_coords, [[2, 0, 0]]]),
                           np.vstack([cp.edges_vertices, [[1, 4]]]),
                           [*cp.edges_assignment, "B"], [*cp.edges_foldAngle, np.nan],
                           metadata={**meta, "ns:vertices_w": [1, 2, 3, 4]}, validate=False)
    out = pattern_to_fold(bigger)
    assert "file_frames" not in out and "vertices_edges" not in out
    assert "ns:vertices_w" not in out
