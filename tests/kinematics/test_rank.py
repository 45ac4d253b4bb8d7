"""Rank decisions: tolerance rule, dense reference, certified sparse factorisations."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from kin_fixtures import annulus, grid_sheet

from origami.errors import KinematicsError
from origami.kinematics import rank
from origami.kinematics.rigidity import rigid_motions, rigidity_matrix

BACKENDS = ["superlu"] + (["cholmod"] if rank.cholesky_backend() == "cholmod" else [])


def test_tolerance_rule_and_override():
    eps = np.finfo(float).eps
    assert rank.rank_tolerance((5, 12), 3.0) == pytest.approx(12 * eps * 3.0, rel=1e-15)
    assert rank.rank_tolerance((5, 12), 3.0, rtol=1e-6) == pytest.approx(3e-6, rel=1e-15)
    with pytest.raises(KinematicsError, match="rtol must be positive"):
        rank.rank_tolerance((2, 2), 1.0, rtol=0.0)


def test_normalize_rows_keeps_zero_rows_and_input():
    a = np.array([[0.0, 2.0], [0.0, 0.0], [3.0, 4.0]])
    a0 = a.copy()
    out = rank.normalize_rows(a).toarray()
    np.testing.assert_allclose(out, [[0, 1], [0, 0], [0.6, 0.8]], atol=1e-15)
    np.testing.assert_array_equal(a, a0)


def test_dense_rank_margin_and_ambiguity():
    s = np.diag([1.0, 1e-3, 0.0])
    r = rank.dense_rank(s, normalize=False)
    assert (r.rank, r.nullity, r.ambiguous) == (2, 1, False)
    assert r.margin == pytest.approx(1e-3 / r.tolerance, rel=1e-12)
    near = np.diag([1.0, 30 * r.tolerance, 0.0])
    assert rank.dense_rank(near, normalize=False).ambiguous


def test_dense_rank_refuses_huge():
    with pytest.raises(KinematicsError, match="dense rank"):
        rank.dense_rank(sp.identity(50, format="csr"), max_size=10)


def test_sigma_max_estimate_close_to_dense():
    x, e, _ = grid_sheet(12, z=0.3, seed=1)
    r = rigidity_matrix(x, e, normalize=True)
    exact = np.linalg.norm(r.toarray(), 2)
    est = rank.sigma_max_estimate(r)
    assert 0.97 * exact <= est <= exact * (1 + 1e-9)


@pytest.mark.parametrize("backend", BACKENDS)
def test_row_certificate_on_generic_sheet(backend):
    x, e, _ = grid_sheet(15, z=0.4, seed=2)
    r = rigidity_matrix(x, e, normalize=True)
    res = rank.certified_full_row_rank(r, backend=backend)
    assert res is not None and res.rank == len(e) and res.method == "cholesky-rows"
    s = np.linalg.svd(r.toarray(), compute_uv=False)
    assert s[-1] >= res.sigma_above  # the certified lower bound holds
    assert res.certificate["backend"] == backend


@pytest.mark.parametrize("backend", BACKENDS)
def test_row_certificate_refuses_self_stressed_flat_sheet(backend):
    """A flat sheet has V_i self-stresses: R R^T is singular and must not be certified."""
    for n in (6, 30):
        x, e, _ = grid_sheet(n, z=0.0, seed=3)
        r = rigidity_matrix(x, e, normalize=True)
        assert rank.certified_full_row_rank(r, backend=backend) is None
    # annulus: 3 self-stresses per hole even without interior vertices
    x, e, _ = annulus(10, rings=2)
    assert rank.certified_full_row_rank(rigidity_matrix(x, e, normalize=True),
                                        backend=backend) is None


@pytest.mark.parametrize("backend", BACKENDS)
def test_column_certificate_with_rigid_kernel(backend):
    """Flat in-plane block (pinned planar motions) and a rigid closed surface."""
    # closed octahedron: infinitesimally rigid, kernel = the 6 rigid motions
    x = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1.1, 0], [0, -1, 0], [0, 0, 1.2],
                  [0.05, 0, -1]])
    e = [[0, 2], [2, 1], [1, 3], [3, 0], [4, 0], [4, 1], [4, 2], [4, 3],
         [5, 0], [5, 1], [5, 2], [5, 3]]
    r = rigidity_matrix(x, e, normalize=True)
    assert rank.certified_full_row_rank(r, backend=backend) is not None  # 12 = 3V - 6
    res = rank.certified_full_column_rank(r, rigid_motions(x), backend=backend)
    assert res is not None and res.nullity == 6
    # missing one kernel vector: cannot certify (R_S keeps a kernel direction)
    assert rank.certified_full_column_rank(r, rigid_motions(x)[:5], backend=backend) is None


def test_column_certificate_rejects_non_kernel_vectors():
    r = sp.csr_matrix(np.array([[1.0, -1.0, 0.0]]))
    with pytest.raises(KinematicsError, match="not in the kernel"):
        rank.certified_full_column_rank(r, np.array([[1.0, 0.0, 0.0]]))


def test_unshifted_factorisation_trap_is_avoided():
    """Exactly singular Gram matrices are refused even when rounding would hide it."""
    rng = np.random.default_rng(0)
    b = rng.standard_normal((40, 200))
    a = sp.csr_matrix(np.vstack([b, b[0] + b[1]]))
    assert rank.certified_full_row_rank(rank.normalize_rows(a)) is None
    assert rank.certified_full_row_rank(rank.normalize_rows(sp.csr_matrix(b))) is not None


def _svd_nullity(a):
    """Independent reference: nullity from LAPACK singular values with NumPy's rule."""
    s = np.linalg.svd(a.toarray(), compute_uv=False)
    tol = max(a.shape) * np.finfo(float).eps * s[0]
    gap_lo = s[s > tol].min()
    gap_hi = s[s <= tol].max() if np.any(s <= tol) else 0.0
    return a.shape[1] - int(np.count_nonzero(s > tol)), gap_lo, gap_hi


@pytest.mark.parametrize("backend", BACKENDS)
def test_kernel_search_counts_self_stressed_folded_sheet(backend):
    """Self-stresses and flexes together (a folded grid, flat halves): equals dense SVD."""
    from kin_fixtures import folded_grid

    x, e, _ = folded_grid(9, 1.0, seed=2)
    a = rigidity_matrix(x, e, normalize=True)
    assert rank.certified_full_row_rank(a, backend=backend) is None  # self-stresses
    ref, lo, hi = _svd_nullity(a)
    assert lo > 1e6 * hi  # a clear gap, so the reference itself is unambiguous
    res = rank.certified_nullity(a, known=rigid_motions(x), backend=backend)
    assert res is not None and res.method == "kernel-search"
    assert res.nullity == ref and res.rank == a.shape[1] - ref
    assert res.sigma_below <= res.tolerance < res.sigma_above <= lo
    assert not res.ambiguous


def test_kernel_search_matches_exact_rank_on_small_self_stressed_matrix():
    """Exact rational rank (sympy) as the reference, on a folded 4 x 4 grid."""
    import sympy
    from kin_fixtures import folded_grid

    x, e, _ = folded_grid(4, np.pi / 2, jitter=0.0)
    x = np.round(x, 12)  # cos(pi/2) ~ 6e-17: make the halves exactly perpendicular
    a = rigidity_matrix(x, e, normalize=False)
    exact = a.shape[1] - sympy.Matrix(
        [[sympy.Rational(v).limit_denominator(10**6) for v in row] for row in a.toarray()]
    ).rank()
    res = rank.certified_nullity(rank.normalize_rows(a))
    assert res is not None and res.nullity == exact


def test_kernel_search_refuses_gap_below_resolution():
    """Near-flat: singular values between tol and the shift, no certificate (None)."""
    x, e, _ = grid_sheet(9, z=1e-9, seed=0)
    a = rigidity_matrix(x, e, normalize=True)
    assert rank.certified_nullity(a) is None


def _miura_planar(cells, fold=40.0):
    """Rows of a folded Miura sheet with its quads kept planar (7 isometries), normalised."""
    from origami.kinematics.counting import sheet_bars
    from origami.kinematics.rigidity import planarity_matrix
    from origami.pattern import library

    x, _t, bars, polys = sheet_bars(library.miura_ori(m=cells, n=cells, fold_angle=fold))
    a = sp.vstack([rigidity_matrix(x, bars, normalize=True), planarity_matrix(x, polys)],
                  format="csr")
    return x, rank.normalize_rows(a)


@pytest.mark.skipif(rank.cholesky_backend() != "cholmod", reason="needs CHOLMOD")
@pytest.mark.parametrize("cells", [4, 8])
def test_overpinned_certificate_uses_one_factorisation_and_matches_dense(cells):
    """More pins than kernel (k' < k): the one-factorisation bound, against dense SVD."""
    x, a = _miura_planar(cells)
    ref, lo, hi = _svd_nullity(a)
    assert ref == 7 and lo > 1e6 * hi
    res = rank.certified_nullity(a, known=rigid_motions(x), backend="cholmod")
    assert res is not None and res.certificate["factorizations"] == 1
    assert res.certificate["pinned"] > res.nullity  # the k' < k branch of the bound
    assert res.nullity == ref
    # both sides of the gap, and the lower bound below the true smallest nonzero value
    assert res.sigma_below <= res.tolerance < res.sigma_above <= lo
    assert not res.ambiguous
    # the two-factorisation search (no extra pins) decides the same count
    old = rank.certified_nullity(a, known=rigid_motions(x), backend="cholmod", extra_pins=0)
    assert old is not None and "factorizations" not in old.certificate
    assert old.nullity == res.nullity


@pytest.mark.skipif(rank.cholesky_backend() != "cholmod", reason="needs CHOLMOD")
def test_overpinned_certificate_falls_back_when_kernel_exceeds_pins():
    """A folded grid with flat halves has more flexes than pins: the search decides."""
    from kin_fixtures import folded_grid

    x, e, _ = folded_grid(9, 1.0, seed=2)
    a = rigidity_matrix(x, e, normalize=True)
    ref, _lo, _hi = _svd_nullity(a)
    assert ref > 6 + 8  # more than the pins of the one-factorisation attempt
    res = rank.certified_nullity(a, known=rigid_motions(x), backend="cholmod")
    assert res is not None and "factorizations" not in res.certificate
    assert res.nullity == ref


@pytest.mark.skipif(rank.cholesky_backend() != "cholmod", reason="needs CHOLMOD")
def test_overpinned_certificate_refuses_gap_below_resolution():
    """Near-flat (singular values between tol and the shift): no count, pins or not."""
    x, e, _ = grid_sheet(9, z=1e-9, seed=0)
    a = rigidity_matrix(x, e, normalize=True)
    assert rank.certified_nullity(a, known=rigid_motions(x), backend="cholmod") is None
