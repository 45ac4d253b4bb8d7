"""Rigidity matrix, rigid motions, kernel bases and the certified counts."""

from __future__ import annotations

import functools
import warnings

import numpy as np
import pytest
import scipy.sparse as sp
from kin_fixtures import grid_sheet, square_disk

from origami.errors import KinematicsError
from origami.kinematics.exact import exact_isometry_count
from origami.kinematics.rigidity import (
    RankWarning,
    isometry_basis,
    isometry_count,
    nontrivial_flexes,
    planarity_matrix,
    rigid_motions,
    rigidity_matrix,
)


def _exact_reference(x, e):
    """Independent reference: exact rational rank of the very coordinates (sympy).

    (It used to be numpy's ``matrix_rank``, whose rule ``max(m, n) eps sigma_max`` is the
    package's own rule: no check at all of the tolerance.)
    """
    return exact_isometry_count(x, e)


def test_rigidity_matrix_entries_match_definition():
    x = np.array([[0.0, 0, 0], [1, 2, 3], [-1, 0.5, 2]])
    e = np.array([[0, 1], [2, 1], [0, 2]])
    r = rigidity_matrix(x, e)
    assert isinstance(r, sp.csr_matrix) and r.shape == (3, 9)
    dense = r.toarray()
    for k, (n, m) in enumerate(e):
        expect = np.zeros(9)
        expect[3 * n:3 * n + 3] = x[n] - x[m]
        expect[3 * m:3 * m + 3] = x[m] - x[n]
        np.testing.assert_allclose(dense[k], expect, atol=0, rtol=0)
    rn = rigidity_matrix(x, e, normalize=True).toarray()
    np.testing.assert_allclose(np.linalg.norm(rn, axis=1), np.sqrt(2), rtol=1e-14)


def test_rigidity_matrix_does_not_mutate_inputs():
    x = np.array([[0.0, 0, 0], [1, 0, 0]])
    e = np.array([[1, 0]])
    x0, e0 = x.copy(), e.copy()
    rigidity_matrix(x, e, normalize=True)
    isometry_count(x, e)
    np.testing.assert_array_equal(x, x0)
    np.testing.assert_array_equal(e, e0)


def test_velocity_preserves_lengths_to_first_order():
    """R u equals the derivative of the squared lengths / 2 (finite differences)."""
    rng = np.random.default_rng(3)
    x, e, _ = grid_sheet(5, z=0.4, seed=3)
    u = rng.standard_normal(x.shape)
    r = rigidity_matrix(x, e)
    h = 1e-6

    def half_sq(y):
        d = y[e[:, 0]] - y[e[:, 1]]
        return 0.5 * np.einsum("ij,ij->i", d, d)

    fd = (half_sq(x + h * u) - half_sq(x - h * u)) / (2 * h)
    np.testing.assert_allclose(r @ u.ravel(), fd, rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("z", [0.0, 0.3])
def test_rigid_motions_lie_in_kernel(z):
    x, e, _ = grid_sheet(7, z=z, seed=1)
    t = rigid_motions(x)
    assert t.shape == (6, 3 * len(x))
    np.testing.assert_allclose(t @ t.T, np.eye(6), atol=1e-12)
    r = rigidity_matrix(x, e)
    scale = sp.linalg.norm(r) * np.linalg.norm(t)
    assert np.linalg.norm(r @ t.T) <= 1e-10 * scale


def test_rigid_motions_of_degenerate_point_sets():
    assert rigid_motions([[0, 0, 0], [1, 1, 1], [2, 2, 2]]).shape[0] == 5
    assert rigid_motions([[1.0, 2.0, 3.0]]).shape[0] == 3
    assert rigid_motions([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]).shape[0] == 6


def test_generic_disk_has_full_row_rank():
    x, e, _ = grid_sheet(6, z=0.5, seed=2)
    r = rigidity_matrix(x, e).toarray()
    assert np.linalg.matrix_rank(r) == len(e)
    res = isometry_count(x, e)
    assert res.rank == len(e) and res.count == 3 * len(x) - len(e)


@functools.cache
def _dyadic_grid(z: float):
    """A 7 x 7 grid sheet with coordinates rounded to multiples of 2^-10: the exact rank of
    dyadic rationals stays cheap (generic floats make sympy's rank take minutes)."""
    x, e, _ = grid_sheet(7, z=z, seed=4)
    x = np.round(x * 1024) / 1024
    return x, e, _exact_reference(x, e)


@pytest.mark.parametrize("method", ["dense", "sparse"])
@pytest.mark.parametrize("z", [0.0, 0.4])
def test_methods_agree_with_reference(method, z):
    x, e, exact = _dyadic_grid(z)
    res = isometry_count(x, e, method=method)
    assert res.count == exact
    assert not res.ambiguous and res.margin > 100


@pytest.mark.parametrize("backend", ["cholmod", "superlu"])
def test_backends_agree(backend):
    if backend == "cholmod":
        pytest.importorskip("sksparse.cholmod")
    for z in (0.0, 0.3):
        x, e, _ = grid_sheet(20, z=z, seed=5)
        res = isometry_count(x, e, method="sparse", backend=backend)
        assert res.certificate.get("backend", res.certificate.get("in_plane", {}).get(
            "backend")) == backend
        nv = len(x)
        expected = nv + 3 if z == 0 else 4 * 19 + 3
        assert res.count == expected


def test_exact_certifies_numeric_on_small_rational_frameworks():
    x, e, _ = grid_sheet(4, z=0.5, seed=7)
    xq = np.round(x * 8) / 8  # dyadic rationals: exact in binary
    for pts in (xq, np.column_stack([xq[:, :2], np.zeros(len(xq))])):
        assert isometry_count(pts, e).count == exact_isometry_count(pts, e)


@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e6])
@pytest.mark.parametrize("n,z", [(6, 0.4), (6, 0.0), (20, 0.4), (20, 0.0)])
def test_scale_invariance(scale, n, z):
    x, e, _ = grid_sheet(n, z=z, seed=11)
    ref = isometry_count(x, e)
    res = isometry_count(x * scale, e)
    assert res.count == ref.count
    assert res.method == ref.method
    assert res.margin == pytest.approx(ref.margin, rel=1e-3)


def test_isometry_basis_and_flexes():
    x, e, _ = square_disk(3, seed=1)
    k = isometry_basis(x, e)
    assert k.shape == (len(x) + 3, 3 * len(x))  # flat: V + 3
    np.testing.assert_allclose(k @ k.T, np.eye(len(k)), atol=1e-10)
    r = rigidity_matrix(x, e)
    assert np.linalg.norm(r @ k.T) <= 1e-10 * sp.linalg.norm(r)
    f = nontrivial_flexes(x, e)
    assert f.shape[0] == len(k) - 6
    assert np.linalg.norm(f @ rigid_motions(x).T) <= 1e-10
    # flat sheet: the nontrivial flexes are vertical
    np.testing.assert_allclose(f.reshape(len(f), -1, 3)[:, :, :2], 0.0, atol=1e-10)


def test_two_components_have_twelve_rigid_motions():
    x, e, _ = grid_sheet(4, z=0.3, seed=2)
    x2 = np.concatenate([x, x + [10.0, 0, 0]])
    e2 = np.concatenate([e, e + len(x)])
    res = isometry_count(x2, e2)
    assert res.components == 2 and res.rigid == 12
    assert res.count == 2 * isometry_count(x, e).count
    assert nontrivial_flexes(x2, e2).shape[0] == res.count - 12


def test_planarity_rows_reduce_count_and_are_exact():
    # a folded, non-planar quad with one diagonal: 1 flex (the fold) that planarity removes
    x = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0.5], [0, 1, 0]])
    e = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]
    assert isometry_count(x, e).count == 7
    # kept planar: the group is not coplanar, but the *linearised* constraint is what counts
    p = planarity_matrix(x, [[0, 1, 2, 3]])
    assert p.shape == (1, 12)
    t = rigid_motions(x)
    assert np.linalg.norm(p @ t.T) <= 1e-12  # rigid motions keep the volume
    assert isometry_count(x, e, planar_groups=[[0, 1, 2, 3]]).count == 6


def test_zero_length_and_bad_edges_raise():
    with pytest.raises(KinematicsError, match="edge 1: has zero length"):
        isometry_count([[0, 0, 0], [1, 0, 0], [1, 0, 0]], [[0, 1], [1, 2]])
    with pytest.raises(KinematicsError, match="edge 0: refers to vertex"):
        rigidity_matrix([[0, 0, 0]], [[0, 3]])
    with pytest.raises(KinematicsError, match="edge 0: joins vertex 0 to itself"):
        rigidity_matrix([[0, 0, 0]], [[0, 0]])
    with pytest.raises(KinematicsError, match="vertex 1: coordinates must be finite"):
        rigidity_matrix([[0, 0, 0], [np.nan, 0, 0]], [[0, 1]])
    with pytest.raises(KinematicsError, match="method must be"):
        isometry_count([[0, 0, 0], [1, 0, 0]], [[0, 1]], method="magic")


def test_collinear_triangle_gets_its_extra_flex_counted():
    """A 'triangle' with collinear vertices has a first-order flex; count = exact."""
    x = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    e = [[0, 1], [1, 2], [0, 2]]
    res = isometry_count(x, e)
    assert res.count == exact_isometry_count(x, e) == 9 - 2  # rank 2: two rows parallel
    assert not res.ambiguous


@pytest.mark.parametrize("angle", [1e-3, 1e-6, 1e-8, 1e-11])
def test_sliver_triangles_never_silently_wrong(angle):
    """A flat strip with one sliver: either the exact count or a RankWarning."""
    x, e, tris = square_disk(3, seed=2)
    # push interior vertex 4 almost onto the segment between two of its neighbours
    nb = sorted({int(v) for t in tris if 4 in t for v in t} - {4})
    a, b = x[nb[0]], x[nb[1]]
    mid = 0.5 * (a + b)
    d = b - a
    perp = np.array([-d[1], d[0], 0.0]) / np.linalg.norm(d)
    x = x.copy()
    x[4] = mid + angle * np.linalg.norm(d) * perp
    x[:, 2] = np.random.default_rng(0).uniform(-0.3, 0.3, len(x)) * (angle > 1e-7)
    exact = exact_isometry_count(x, e)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        res = isometry_count(x, e)
    warned = any(issubclass(w.category, RankWarning) for w in rec)
    assert res.count == exact or warned


def test_nearly_coincident_vertices_warn_or_are_right():
    x = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1e-13, 1e-13, 0.3]])
    e = [[0, 1], [1, 2], [2, 0], [0, 3], [1, 3], [2, 3]]
    exact = exact_isometry_count(x, e)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        res = isometry_count(x, e)
    assert res.count == exact or any(issubclass(w.category, RankWarning) for w in rec)


def test_large_ambiguous_state_is_refused_not_miscounted(monkeypatch):
    """Above the dense limit, an uncertifiable near-flat state raises instead of guessing."""
    from origami.kinematics import rigidity

    monkeypatch.setattr(rigidity, "DENSE_FALLBACK_SIZE", 10)
    monkeypatch.setattr(rigidity, "DENSE_AUTO_COLUMNS", 0)
    x, e, _ = grid_sheet(12, z=1e-9, seed=0)
    with pytest.raises(KinematicsError, match="no certified isometry count"):
        isometry_count(x, e)


@pytest.mark.parametrize("z,method", [(1e-1, "cholesky-rows"), (1e-8, "dense")])
def test_near_flat_states_fall_back_to_a_rank_revealing_method(z, method, monkeypatch):
    """Squared-system certificates fail near flatness; the dense SVD then decides."""
    from origami.kinematics import rigidity

    monkeypatch.setattr(rigidity, "DENSE_AUTO_COLUMNS", 0)
    x, e, _ = grid_sheet(12, z=z, seed=0)
    res = isometry_count(x, e)
    assert res.count == 4 * 11 + 3
    assert res.method == method
    assert not res.ambiguous


def _signed_volume_gradients(x, group, h=1e-6):
    """All 4-point signed-volume gradients of a group by central differences (reference)."""
    import itertools

    nv = len(x)
    rows = []
    for quad in itertools.combinations(group, 4):
        row = np.zeros(3 * nv)
        for v in quad:
            for k in range(3):
                xp, xm = x.copy(), x.copy()
                xp[v, k] += h
                xm[v, k] -= h
                vol = [np.linalg.det(np.stack([y[quad[1]] - y[quad[0]], y[quad[2]] - y[quad[0]],
                                               y[quad[3]] - y[quad[0]]])) for y in (xp, xm)]
                row[3 * v + k] = (vol[0] - vol[1]) / (2 * h)
        rows.append(row)
    return np.array(rows)


def test_vectorised_planarity_rows_span_the_signed_volume_gradients():
    """Rows of each group span exactly the gradients of all its 4-point signed volumes."""
    rng = np.random.default_rng(8)
    groups = [[0, 1, 2, 3], [2, 3, 4, 5, 6], [6, 7, 8, 9, 10, 11], [1, 4, 7, 10]]
    # planar groups: every group on its own random plane
    x = rng.standard_normal((12, 3))
    for g in groups[:3]:
        nrm = rng.standard_normal(3)
        nrm /= np.linalg.norm(nrm)
        for v in g:
            x[v] -= (x[v] - x[g[0]]) @ nrm * nrm
    pm = planarity_matrix(x, groups[:3]).toarray()
    assert pm.shape == (1 + 2 + 3, 36)
    np.testing.assert_allclose(np.linalg.norm(pm, axis=1), 1.0, rtol=1e-12)
    start = 0
    for g in groups[:3]:
        rows = pm[start:start + len(g) - 3]
        start += len(g) - 3
        ref = _signed_volume_gradients(x, g)
        u, s, _ = np.linalg.svd(ref.T, full_matrices=False)
        basis = u[:, s > 1e-6 * s[0]]
        assert basis.shape[1] == len(g) - 3
        # same span: projecting the rows onto the reference span changes nothing
        np.testing.assert_allclose(rows @ basis @ basis.T, rows, atol=1e-8)
        assert np.linalg.matrix_rank(rows, tol=1e-8) == len(g) - 3
    with pytest.raises(KinematicsError, match="planar group 1: vertex index"):
        planarity_matrix(x, [[0, 1, 2, 3], [0, 1, 2, 99]])
