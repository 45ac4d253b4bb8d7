"""Fields on the sheet: strain of a known homogeneous stretch, bending of a known folded
shape, crease moments, export read back by meshio, drawing and animation."""

from __future__ import annotations

import numpy as np
import pytest

from origami.pattern.geometry import fold_angles
from origami.sim.fields import (
    animate_field,
    crease_fields,
    export_fields,
    membrane_strain,
    plot_field,
    result_fields,
    sheet_fields,
    triangle_bending,
)

meshio = pytest.importorskip("meshio")


def _grid(nx=5, ny=4):
    xs, ys = np.meshgrid(np.linspace(0, 1, nx), np.linspace(0, 0.7, ny))
    X = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    tris = []
    for j in range(ny - 1):
        for i in range(nx - 1):
            a, b, c, d = j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i
            tris += [[a, b, c], [a, c, d]]
    return X, np.array(tris)


def _edges(tris):
    e = {tuple(sorted((int(t[i]), int(t[(i + 1) % 3])))) for t in tris for i in range(3)}
    return np.array(sorted(e))


def test_homogeneous_stretch_gives_its_green_strain_everywhere():
    X, t = _grid()
    F = np.array([[1.02, 0.01, 0.0], [-0.005, 0.97, 0.0], [0.0, 0.0, 1.0]])
    rng = np.random.default_rng(0)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))  # and a rotation: strain is invariant
    x = (X @ F.T) @ q.T + [0.3, 0.1, -2.0]
    E, w = membrane_strain(X, x, t)
    expect = 0.5 * (F.T @ F - np.eye(3))
    expect[2, :] = expect[:, 2] = 0.0
    np.testing.assert_allclose(E, np.broadcast_to(expect, E.shape), atol=1e-13)
    np.testing.assert_allclose(w, np.broadcast_to(np.linalg.eigvalsh(expect[:2, :2])[::-1],
                                                  w.shape), atol=1e-13)
    E0, _ = membrane_strain(X, X @ q.T, t)
    assert np.abs(E0).max() < 1e-13


@pytest.mark.parametrize("N", [8, 24])
def test_bending_of_a_strip_wrapped_on_a_cylinder(N):
    """A strip of N quads (each split into two triangles) wrapped on a prism of radius R:
    H_T = pi / (2 N R sin(pi / N)) on every triangle, -> 1 / (2R)."""
    R, Lz = 0.3, 0.5
    w = 2 * R * np.sin(np.pi / N)
    nx = N + 1  # open strip around the full circle but not closed
    flat = np.array([[i * w, j * Lz, 0.0] for j in range(2) for i in range(nx)])
    ang = np.arange(nx) * 2 * np.pi / N
    wrapped = np.array([[R * np.sin(a), j * Lz, R * (1 - np.cos(a))] for j in range(2)
                        for a in ang])
    tris = []
    for i in range(N):
        a, b, c, d = i, i + 1, nx + i + 1, nx + i
        tris += [[a, b, c], [a, c, d]]
    tris = np.array(tris)
    edges = _edges(tris)
    h = triangle_bending(flat, wrapped, tris, edges)
    # the two end triangles miss the neighbour across the free end
    inner = np.ones(len(tris), bool)
    inner[[0, 1, -2, -1]] = False
    np.testing.assert_allclose(np.abs(h[inner]), np.pi / (2 * N * R * np.sin(np.pi / N)),
                               rtol=1e-12)
    assert len(set(np.sign(h[inner]))) == 1  # one sign: the strip bends one way
    if N == 24:
        np.testing.assert_allclose(np.abs(h[inner]), 1 / (2 * R), rtol=3e-3)
    assert np.abs(triangle_bending(flat, flat, tris, edges)).max() == 0.0


def test_crease_moments_and_fields_of_a_sample_series():
    X, t = _grid(3, 3)
    e = _edges(t)
    # fold the grid about the line x = 0.5 (the middle column of vertices)
    fold = np.flatnonzero(np.isclose(X[e[:, 0], 0], 0.5) & np.isclose(X[e[:, 1], 0], 0.5))
    frames = []
    for a in np.radians([0.0, 30.0, 60.0]):
        x = X.copy()
        right = X[:, 0] > 0.5 + 1e-12
        x[right, 0] = 0.5 + (X[right, 0] - 0.5) * np.cos(a)
        x[right, 2] = (X[right, 0] - 0.5) * np.sin(a)
        frames.append(x)
    f = sheet_fields(np.array(frames), t, e, fold, fold_k=np.full(len(fold), 0.2))
    assert f["strain"].shape == (3, len(t), 3, 3) and np.abs(f["strain"]).max() < 1e-13
    assert np.abs(f["bending"]).max() < 1e-12  # panels flat: the fold is not bending
    ang = np.abs(f["fold_angle"][-1])
    np.testing.assert_allclose(ang, np.radians(60), atol=1e-12)
    np.testing.assert_allclose(np.abs(f["fold_moment"][-1]), 0.2 * np.sin(np.radians(60)),
                               rtol=1e-12)
    ref = fold_angles(frames[1], t, e[fold])
    np.testing.assert_allclose(f["fold_angle"][1], ref, atol=1e-15)
    _, m_lin = crease_fields(frames[2], t, e[fold], 0.2, 0.0, law="linear")
    np.testing.assert_allclose(np.abs(m_lin), 0.2 * np.radians(60), rtol=1e-12)


def test_vtu_and_xdmf_export_read_back_by_meshio(tmp_path):
    X, t = _grid()
    e = _edges(t)
    fold = np.arange(3)
    series = np.array([X, X * [1.01, 1.0, 1.0]])
    f = sheet_fields(series, t, e, fold)
    one = {"principal_strain": f["principal_strain"][1], "bending": f["bending"][1],
           "fold_angle": f["fold_angle"][1]}
    p = export_fields(tmp_path / "frame.vtu", series[1], t, one, crease_edges=e[fold])
    m = meshio.read(p)
    np.testing.assert_allclose(m.points, series[1])
    blocks = {c.type: c.data for c in m.cells}
    np.testing.assert_array_equal(blocks["triangle"], t)
    np.testing.assert_array_equal(blocks["line"], e[fold])
    np.testing.assert_allclose(m.cell_data["principal_strain"][0], one["principal_strain"])
    np.testing.assert_allclose(m.cell_data["fold_angle"][1], one["fold_angle"])
    assert np.isnan(m.cell_data["fold_angle"][0]).all()
    px = export_fields(tmp_path / "run.xdmf", series, t,
                       {"bending": f["bending"], "fold_moment": f["fold_moment"]},
                       crease_edges=e[fold], times=[0.0, 0.5])
    with meshio.xdmf.TimeSeriesReader(str(px)) as r:
        pts, cells = r.read_points_cells()
        steps = [r.read_data(k) for k in range(r.num_steps)]
    np.testing.assert_allclose(pts, X)
    assert [s[0] for s in steps] == [0.0, 0.5]
    np.testing.assert_allclose(steps[1][1]["displacement"], series[1] - X, atol=1e-15)
    np.testing.assert_allclose(steps[1][2]["bending"][0], f["bending"][1])
    with meshio.xdmf.TimeSeriesReader(str(tmp_path / "run_creases.xdmf")) as r:
        _, cells = r.read_points_cells()
        last = r.read_data(1)
    np.testing.assert_array_equal(cells[0].data, e[fold])
    np.testing.assert_allclose(last[2]["fold_moment"][0], f["fold_moment"][1])
    assert not list(tmp_path.glob(".*"))  # no temporary files left
    with pytest.raises(ValueError, match="one frame per file"):
        export_fields(tmp_path / "x.vtu", series, t, {})


def test_plot_and_animation(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from PIL import Image

    X, t = _grid()
    vals = np.linspace(0, 1, len(t))
    fig, ax, coll = plot_field(X, t, vals, label="strain (-)")
    fig.savefig(tmp_path / "f.png")
    assert len(coll.get_paths()) == len(t)
    fc = coll.get_facecolor()
    assert len(fc) == len(t) and not np.allclose(fc[0], fc[-1])  # coloured by the values
    frames = np.array([X + [0, 0, 0.1 * k] for k in range(4)])
    p = animate_field(tmp_path / "a.gif", frames, t, np.tile(vals, (4, 1)), fps=10,
                      size=(3.0, 2.0), dpi=50)
    im = Image.open(p)
    assert im.n_frames == 4 and im.size == (150, 100)
    assert im.info.get("duration") == 100  # ms per frame at 10 fps
    with pytest.raises(ValueError, match=".gif or .mp4"):
        animate_field(tmp_path / "a.avi", frames, t, np.tile(vals, (4, 1)))


def test_fields_of_a_recorded_run():
    from origami.sim.build import build_model
    from origami.sim.run import simulate
    from origami.sim.scene import _SQUARE_FOLD, load_scene

    built = build_model(load_scene({
        "version": 1, "pattern": {"fold": _SQUARE_FOLD},
        "folds": {"default": {"model": "spring", "stiffness": 0.05}},
        "joints": [{"vertices": [0, 2], "type": "pinned"}], "sim": {"duration": 0.1}}))
    res = simulate(built)
    f = result_fields(res, built)
    np.testing.assert_allclose(f["fold_angle"], res["fold_angles"], atol=1e-9)
    np.testing.assert_allclose(f["time"], res["time"])
    # the moment of the MuJoCo spring k sin(theta - theta0)
    np.testing.assert_allclose(f["fold_moment"], 0.05 * np.sin(res["fold_angles"]
                                                                 - built.fold_rest), atol=1e-9)
    # inextensible edges: the membrane strain is at the level of the recorded edge strain
    assert np.abs(f["principal_strain"]).max() <= 10 * np.abs(res["strain"]).max() + 1e-12


_TWO_SQUARES = {
    "vertices_coords": [[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]],
    "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 4]],
    "edges_assignment": ["B", "B", "B", "B", "B", "B", "V"],
    "faces_vertices": [[0, 1, 4, 5], [1, 2, 3, 4]],
}


def _turn(x, a, b, angle, moving):
    """``x`` with the vertices ``moving`` turned by ``angle`` about the line a-b."""
    from scipy.spatial.transform import Rotation

    axis = (b - a) / np.linalg.norm(b - a)
    out = x.copy()
    out[moving] = a + Rotation.from_rotvec(angle * axis).apply(x[moving] - a)
    return out


def test_run_fields_files_against_a_hand_case(tmp_path):
    """write_run_fields (origami simulate --fields) on frames built by hand: a rigid fold of
    the crease, a panel bent about its diagonal, a uniform stretch; read back by meshio."""
    from origami.sim.build import build_model
    from origami.sim.fields import RUN_FIELD_FILES, write_run_fields
    from origami.sim.scene import load_scene

    k = 0.3
    built = build_model(load_scene({
        "version": 1, "pattern": {"fold": _TWO_SQUARES},
        "folds": {"default": {"model": "spring", "stiffness": k}}}))
    X = built.start
    mesh = built.mesh
    ev = mesh.pattern.edges_vertices
    assert len(built.fold_edges) == 1 and len(mesh.panel_edges) == 2
    # frame 1: the right square turned by 40 deg about the crease 1-4
    a = np.radians(40.0)
    right = [2, 3]
    f1 = _turn(X, X[1], X[4], a, right)
    # frame 2: the left square's panel edge (its diagonal) bent by 25 deg
    diag = next(e for e in ev[mesh.panel_edges] if {0, 5} & set(e.tolist()))
    lone = ({0, 5} - set(diag.tolist())).pop()  # off the crease: its angle stays 0
    b = np.radians(25.0)
    f2 = _turn(X, X[diag[0]], X[diag[1]], b, [lone])
    # frame 3: 1 % stretch along x
    f3 = X * [1.01, 1.0, 1.0]
    frames = np.array([X, f1, f2, f3])
    paths = write_run_fields(tmp_path, frames, [0.0, 0.1, 0.2, 0.3], built)
    assert sorted(paths) == sorted(RUN_FIELD_FILES)
    with meshio.xdmf.TimeSeriesReader(paths["fields_creases.xdmf"]) as r:
        _, cells = r.read_points_cells()
        crease = [r.read_data(i) for i in range(r.num_steps)]
    np.testing.assert_array_equal(np.sort(cells[0].data, axis=1), [[1, 4]])
    angle = np.array([abs(s[2]["fold_angle"][0][0]) for s in crease])
    moment = np.array([abs(s[2]["fold_moment"][0][0]) for s in crease])
    np.testing.assert_allclose(angle, [0, a, 0, 0], atol=1e-12)
    np.testing.assert_allclose(moment, k * np.sin([0, a, 0, 0]), atol=1e-12)
    with meshio.xdmf.TimeSeriesReader(paths["fields.xdmf"]) as r:
        r.read_points_cells()
        tri = [r.read_data(i) for i in range(r.num_steps)]
    assert [s[0] for s in tri] == [0.0, 0.1, 0.2, 0.3]
    np.testing.assert_allclose(tri[1][1]["displacement"], f1 - X, atol=1e-15)
    # bending of the two triangles at the bent diagonal: b |e| / (4 A) = b sqrt(2) / 2
    h = np.abs(tri[2][2]["bending"][0])
    at_diag = np.array([set(diag.tolist()) <= set(t.tolist()) for t in mesh.triangles])
    np.testing.assert_allclose(h[at_diag], b * np.sqrt(2) / 2, rtol=1e-12)
    np.testing.assert_allclose(h[~at_diag], 0, atol=1e-12)
    assert np.abs(tri[1][2]["bending"][0]).max() < 1e-12  # a rigid fold is no bending
    # rigid motions carry no strain; the stretch gives (1.01^2 - 1) / 2 and 0
    for s in tri[:3]:
        assert np.abs(s[2]["strain_max"][0]).max() < 1e-12
    np.testing.assert_allclose(tri[3][2]["strain_max"][0], (1.01**2 - 1) / 2, rtol=1e-12)
    np.testing.assert_allclose(tri[3][2]["strain_min"][0], 0, atol=1e-12)
    last = meshio.read(paths["fields_final.vtu"])
    np.testing.assert_allclose(last.points, f3)
    np.testing.assert_allclose(last.cell_data["strain_max"][0], (1.01**2 - 1) / 2, rtol=1e-12)
    assert np.isnan(last.cell_data["strain_max"][1]).all()
    np.testing.assert_allclose(last.cell_data["fold_moment"][1], 0, atol=1e-12)


def test_origami_simulate_fields_flag_of_an_ordinary_run(tmp_path, capsys):
    import json

    from origami.cli import main
    from origami.sim.run import read_results
    from origami.sim.scene import _SQUARE_FOLD

    scene = {"version": 1, "pattern": {"fold": _SQUARE_FOLD},
             "folds": {"default": {"model": "spring", "stiffness": 0.05}},
             "joints": [{"vertices": [0, 2], "type": "pinned"}], "sim": {"duration": 0.1}}
    path = tmp_path / "s.json"
    path.write_text(json.dumps(scene))
    assert main(["simulate", str(path), "-o", str(tmp_path), "--no-render", "--fields"]) == 0
    assert "fields.xdmf" in capsys.readouterr().out
    data, _ = read_results(tmp_path)
    with meshio.xdmf.TimeSeriesReader(str(tmp_path / "fields_creases.xdmf")) as r:
        r.read_points_cells()
        steps = [r.read_data(i) for i in range(r.num_steps)]
    np.testing.assert_allclose([s[0] for s in steps], data["time"])
    # the exported fold angle is the one the run recorded (an independent code path)
    np.testing.assert_allclose([s[2]["fold_angle"][0][0] for s in steps],
                               data["fold_angles"][:, 0], atol=1e-9)
    scene["sim"]["record"] = ["fold_angles"]
    path.write_text(json.dumps(scene))
    assert main(["simulate", str(path), "-o", str(tmp_path / "b"), "--no-render",
                 "--fields"]) == 2
    assert "sim.record" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()  # refused before the run: nothing written
