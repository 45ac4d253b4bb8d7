"""Numerical rank of rigidity matrices: a scale-invariant rule and certified sparse paths.

The count of infinitesimal isometries is ``3V - rank(R)``, so everything hinges on a rank
that is right.  This module decides ranks three ways:

``dense``
    Singular values of the dense matrix (LAPACK ``gesdd``).  Rank-revealing; used for
    small sizes and as the reference.  Rows are normalised to unit length first and the
    tolerance is NumPy's rule ``tol = max(m, n) * eps * sigma_max`` (see
    ``../shared/notes/rigidity-numerics.md``: over 89 hard configurations it made no wrong
    count, while absolute tolerances and ``sqrt(eps)`` rules did).  The *margin* is
    ``sigma_r / tol`` (smallest singular value counted as nonzero over the tolerance); the
    *noise ratio* ``sigma_{r+1} / tol`` is the largest value counted as zero.
``cholesky`` (full row rank)
    A sparse Cholesky factorisation of the *shifted* Gram matrix ``R R^T - tau I`` with
    ``tau = (shift * sigma_max)^2``.  Sylvester's law of inertia turns its success into a
    certificate: ``lambda_min(R R^T) > tau``, i.e. ``sigma_min(R) > shift * sigma_max``, so
    ``R`` has full row rank and the nullity is ``n - m``.  The shift (default ``1e-7``,
    about ``50 eps`` in the squared system) keeps round-off pivots from passing an exactly
    singular ``R R^T`` (the trap reported in the notes: an unshifted factorisation can
    succeed on a singular matrix).  A failed factorisation proves nothing and the caller
    falls back to another method.
``over-pinned`` (one factorisation; tried first by :func:`certified_nullity`)
    More columns pinned than the kernel needs; the kernel from the same factor, both
    sides of the gap certified (:func:`_overpinned_nullity` derives the bound).
``kernel search`` (any state: self-stresses and flexes together)
    :func:`certified_nullity` finds an approximate kernel ``T`` (k orthonormal rows) by
    block inverse iteration with the Cholesky factor of ``R^T R + c^2 I``
    (``c = shift * sigma_max``) and Rayleigh-Ritz on ``R`` itself, then certifies both
    sides of the gap: ``sigma_{n-k+1}(R) <= delta = ||R T^T||_2`` (min-max, ``T``
    orthonormal) and ``sigma_{n-k}(R) >= c`` by the shifted Cholesky certificate of ``R``
    with ``k`` columns deleted where ``T`` is best conditioned (deleting columns can only
    lower singular values: ``R^T R`` restricted to the kept columns is a principal
    submatrix, Cauchy interlacing).  The count is certified when
    ``delta < tol < c``; neither side needs the kernel to be exact, so states with
    self-stresses (folded quad meshes with planar faces, folded mazes) are counted on the
    sparse path.
``cholesky`` (full column rank modulo a known kernel)
    When a basis ``T`` of part of the kernel is known (rigid motions), ``len(T)`` columns
    are deleted where ``T`` is best conditioned (pivoted QR on ``T``).  If the remaining
    matrix ``R_S`` has full column rank then ``ker R = span T`` exactly, and
    ``sigma_min(R_S)`` is a lower bound on the smallest nonzero singular value of ``R``:
    for a unit ``u`` orthogonal to ``T`` write ``u = t + w`` with ``t`` in ``span T`` and
    ``w`` supported on the kept columns; then ``|w| >= |u| = 1`` and
    ``|R u| = |R_S w| >= sigma_min(R_S)``.  ``R_S`` is certified like the row case, on
    ``R_S^T R_S - tau I``.

Backends (:mod:`origami.kinematics.factorize`): CHOLMOD through scikit-sparse
(``sksparse.cholmod``) when importable, otherwise SciPy's SuperLU in symmetric mode
without pivoting (``diag_pivot_thresh=0``, minimum-degree ordering of ``A + A^T`` after a
seeded random symmetric permutation that breaks the ordering's ties on regular meshes);
then the factorisation is ``L D L^T`` with ``D = diag(U)`` and the matrix is positive
definite exactly when every pivot is positive and no row interchange happened (both are
checked).

Methods that square ``R`` cannot resolve singular values below about ``1e-8 sigma_max``;
a certificate is only issued above the shift, so a near-degenerate state fails the
certificate and is passed on to the rank-revealing dense method (or refused when too big),
never counted wrongly.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import scipy.sparse as sp

from origami.errors import KinematicsError
from origami.kinematics.factorize import (
    GramFactor,
    cholesky_backend,
    positive_definite_gram,
    single_blas_thread,
)

__all__ = [
    "DEFAULT_AMBIGUOUS_MARGIN",
    "DEFAULT_CHOLESKY_SHIFT",
    "RankResult",
    "cholesky_backend",
    "certified_full_column_rank",
    "certified_full_row_rank",
    "certified_nullity",
    "dense_rank",
    "normalize_rows",
    "rank_tolerance",
    "sigma_max_estimate",
    "single_blas_thread",
]
#: Results whose margin ``sigma_r / tol`` is below this are flagged ambiguous.
DEFAULT_AMBIGUOUS_MARGIN = 100.0
#: Relative shift (in singular-value units) of the certified Cholesky factorisations.
DEFAULT_CHOLESKY_SHIFT = 1e-7
_EPS = float(np.finfo(float).eps)


@dataclasses.dataclass(frozen=True)
class RankResult:
    """Outcome of a rank decision.

    Attributes
    ----------
    rank : int
    nullity : int
        ``n_columns - rank``.
    tolerance : float
        Absolute threshold on singular values of the (row-normalised) matrix.
    sigma_max : float
        Largest singular value (estimate for sparse paths).
    sigma_above : float or None
        Smallest singular value counted as nonzero (dense) or its certified lower bound
        (Cholesky paths); ``None`` when the rank is 0.
    sigma_below : float or None
        Largest singular value counted as zero (dense only); ``None`` otherwise.
    margin : float
        ``sigma_above / tolerance`` (``inf`` for rank 0).
    noise_ratio : float
        ``sigma_below / tolerance`` (0 when unknown or none).
    ambiguous : bool
        ``margin < ambiguous_margin`` or ``noise_ratio > 10 / ambiguous_margin``: the gap
        between the values counted as nonzero and as zero is too small to decide.
    method : str
    certificate : dict
        How the answer was certified (shift, backend, pinned columns, ...).
    """

    rank: int
    nullity: int
    tolerance: float
    sigma_max: float
    sigma_above: float | None
    sigma_below: float | None
    margin: float
    noise_ratio: float
    ambiguous: bool
    method: str
    certificate: dict[str, Any]


def normalize_rows(matrix: sp.spmatrix | np.ndarray) -> sp.csr_matrix:
    """Scale every nonzero row of a matrix to unit Euclidean length.

    Parameters
    ----------
    matrix : (m, n) sparse or dense

    Returns
    -------
    scipy.sparse.csr_matrix
        A new matrix; zero rows stay zero.

    Examples
    --------
    >>> normalize_rows(np.array([[3.0, 4.0], [0.0, 0.0]])).toarray()
    array([[0.6, 0.8],
           [0. , 0. ]])
    """
    a = sp.csr_matrix(matrix, dtype=float, copy=True)
    norms = np.sqrt(np.asarray(a.multiply(a).sum(axis=1)).ravel())
    scale = np.divide(1.0, norms, out=np.zeros_like(norms), where=norms > 0)
    return sp.csr_matrix(sp.diags(scale) @ a)


def rank_tolerance(shape: tuple[int, int], sigma_max: float, rtol: float | None = None) -> float:
    """The rank threshold ``max(m, n) * eps * sigma_max`` (or ``rtol * sigma_max``).

    Parameters
    ----------
    shape : (m, n)
    sigma_max : float
        Largest singular value of the (row-normalised) matrix.
    rtol : float, optional
        Relative tolerance replacing ``max(m, n) * eps``.

    Examples
    --------
    >>> bool(rank_tolerance((10, 30), 2.0) == 30 * np.finfo(float).eps * 2.0)
    True
    """
    rel = max(shape) * _EPS if rtol is None else float(rtol)
    if not rel > 0:
        raise KinematicsError(f"rtol must be positive, got {rtol}")
    return rel * float(sigma_max)


def sigma_max_estimate(matrix: sp.spmatrix, *, iterations: int = 40) -> float:
    """Largest singular value of a sparse matrix, to a few per cent (power iteration).

    A tolerance only needs the order of magnitude of ``sigma_max``; the estimate is a lower
    bound, capped by the Gershgorin bound ``sqrt(max row sum of |R| |R|^T)``.

    Examples
    --------
    >>> a = sp.diags([1.0, 2.0, 5.0]).tocsr()
    >>> round(sigma_max_estimate(a), 6)
    5.0
    """
    a = sp.csr_matrix(matrix)
    m, n = a.shape
    if a.nnz == 0:
        return 0.0
    if min(m, n) <= 64:
        return float(np.linalg.norm(a.toarray(), 2))
    at = a.T.tocsr()
    absa = abs(a)
    upper = float(np.sqrt(np.max(absa @ (absa.T @ np.ones(m)))))
    x = np.random.default_rng(0).standard_normal(n)
    x /= np.linalg.norm(x)
    est = 0.0
    for _ in range(iterations):
        y = at @ (a @ x)
        ny = float(np.linalg.norm(y))
        if ny == 0.0:
            break
        new = np.sqrt(ny)
        x = y / ny
        if abs(new - est) <= 1e-3 * new:
            est = new
            break
        est = new
    return float(min(max(est, 0.0), upper))


def dense_rank(
    matrix: sp.spmatrix | np.ndarray,
    *,
    rtol: float | None = None,
    ambiguous_margin: float = DEFAULT_AMBIGUOUS_MARGIN,
    normalize: bool = True,
    max_size: int = 12_000,
) -> RankResult:
    """Rank from the singular values of the dense matrix (rank-revealing reference).

    Parameters
    ----------
    matrix : (m, n) sparse or dense
    rtol : float, optional
        Relative tolerance; default ``max(m, n) * eps``.
    ambiguous_margin : float
        Flag the result when ``sigma_r < ambiguous_margin * tol`` or
        ``sigma_{r+1} > 10 * tol / ambiguous_margin`` (zero singular values of an exact
        kernel lie near ``1e-3 tol`` or below).
    normalize : bool
        Normalise rows first (scale invariance; default True).
    max_size : int
        Refuse matrices with ``min(m, n)`` above this (memory/time guard).

    Examples
    --------
    >>> r = dense_rank(np.array([[1.0, 0.0], [2.0, 0.0]]))
    >>> r.rank, r.nullity, r.ambiguous
    (1, 1, False)
    """
    a = normalize_rows(matrix) if normalize else sp.csr_matrix(matrix, dtype=float)
    m, n = a.shape
    if min(m, n) > max_size:
        raise KinematicsError(
            f"dense rank of a {m} x {n} matrix refused (min size above {max_size}); "
            "use a sparse certified method"
        )
    if m == 0 or n == 0:
        return RankResult(0, n, 0.0, 0.0, None, None, np.inf, 0.0, False, "dense", {})
    s = np.linalg.svd(a.toarray(), compute_uv=False)
    return _rank_from_singular_values(s, (m, n), rtol, ambiguous_margin, "dense")


def _rank_from_singular_values(s, shape, rtol, ambiguous_margin, method) -> RankResult:
    m, n = shape
    smax = float(s[0]) if len(s) else 0.0
    if smax == 0.0:
        return RankResult(0, n, 0.0, 0.0, None, None, np.inf, 0.0, False, method, {})
    tol = rank_tolerance(shape, smax, rtol)
    rank = int(np.count_nonzero(s > tol))
    above = float(s[rank - 1]) if rank else None
    below = float(s[rank]) if rank < len(s) else None
    margin = above / tol if above is not None else np.inf
    noise = below / tol if below is not None else 0.0
    ambiguous = bool(margin < ambiguous_margin or noise > 10.0 / ambiguous_margin)
    return RankResult(
        rank, n - rank, tol, smax, above, below, margin, noise, ambiguous, method,
        {"singular_values": "all", "kind": "svd"},
    )


def certified_full_row_rank(
    matrix: sp.spmatrix,
    *,
    sigma_max: float | None = None,
    rtol: float | None = None,
    shift: float = DEFAULT_CHOLESKY_SHIFT,
    ambiguous_margin: float = DEFAULT_AMBIGUOUS_MARGIN,
    backend: str | None = None,
) -> RankResult | None:
    """Certify that a row-normalised sparse matrix has full row rank, or return None.

    Parameters
    ----------
    matrix : (m, n) sparse, rows already normalised
    sigma_max : float, optional
        Largest singular value (estimated when absent).
    rtol : float, optional
        Relative rank tolerance (reported; the certificate is the shift).
    shift : float
        Certified lower bound on ``sigma_min / sigma_max`` when successful.
    backend : {"cholmod", "superlu"}, optional

    Returns
    -------
    RankResult or None
        None when the shifted factorisation fails (no conclusion).

    Examples
    --------
    >>> r = certified_full_row_rank(sp.csr_matrix(np.eye(3)[:2]))
    >>> r.rank, r.nullity, r.method
    (2, 1, 'cholesky-rows')
    >>> certified_full_row_rank(sp.csr_matrix([[1.0, 0.0], [1.0, 0.0]])) is None
    True
    """
    a = sp.csr_matrix(matrix, dtype=float)
    m, n = a.shape
    if m > n:
        return None
    smax = sigma_max_estimate(a) if sigma_max is None else float(sigma_max)
    if smax == 0.0:
        return None
    backend = backend or cholesky_backend()
    tau = (shift * smax) ** 2
    ok, info = positive_definite_gram(a, tau, backend)
    if not ok:
        return None
    tol = rank_tolerance((m, n), smax, rtol)
    lower = shift * smax
    margin = lower / tol
    info.update({"kind": "shifted Cholesky of R R^T", "shift": shift, "sigma_min_lower": lower})
    return RankResult(
        m, n - m, tol, smax, lower, None, margin, 0.0, bool(margin < ambiguous_margin),
        "cholesky-rows", info,
    )


@single_blas_thread
def certified_nullity(
    matrix: sp.spmatrix,
    *,
    known: np.ndarray | None = None,
    sigma_max: float | None = None,
    rtol: float | None = None,
    shift: float = DEFAULT_CHOLESKY_SHIFT,
    ambiguous_margin: float = DEFAULT_AMBIGUOUS_MARGIN,
    backend: str | None = None,
    max_kernel: int = 4096,
    max_block_entries: float = 6e7,
    iterations: int = 6,
    seed: int = 0,
    extra_pins: int = 8,
) -> RankResult | None:
    """Certified nullity of a row-normalised sparse matrix of any rank (kernel search).

    Parameters
    ----------
    matrix : (m, n) sparse, rows normalised
    known : (k0, n) float, optional
        Vectors known to lie near the kernel (e.g. rigid motions); they seed the search.
    sigma_max, rtol, shift, ambiguous_margin, backend
        As in :func:`certified_full_row_rank`; ``shift * sigma_max`` is the certified
        lower bound on the smallest nonzero singular value.
    max_kernel : int
        Give up (return None) when the kernel seems larger than this.
    max_block_entries : float
        Give up when the search block (n x block) would exceed this many entries.
    iterations : int
        Inverse-iteration sweeps per block size.
    seed : int
        Seed of the random start block.
    extra_pins : int
        With ``known`` and CHOLMOD, first try the one-factorisation certificate of
        :func:`_overpinned_nullity` with this many columns pinned beyond those of the
        known kernel (0: skip it).

    Returns
    -------
    RankResult or None
        ``method="kernel-search"``; ``sigma_below`` is ``delta`` (upper bound on the
        values counted as zero), ``sigma_above`` the lower bound ``c`` on the others.
        None when no certificate was obtained (a gap below the squared-system resolution,
        or sizes beyond the limits): the caller falls back or refuses.

    Examples
    --------
    Two equal rows: rank 1 of 2 columns plus a self-stress.

    >>> r = certified_nullity(sp.csr_matrix([[0.6, 0.8], [0.6, 0.8]]))
    >>> r.rank, r.nullity, r.method
    (1, 1, 'kernel-search')
    """
    a = sp.csr_matrix(matrix, dtype=float)
    m, n = a.shape
    smax = sigma_max_estimate(a) if sigma_max is None else float(sigma_max)
    if smax == 0.0 or n == 0:
        return None
    backend = backend or cholesky_backend()
    c = shift * smax
    tol = rank_tolerance((m, n), smax, rtol)
    try:
        gf = GramFactor(a, backend)
    except Exception:  # noqa: BLE001 - a failed analysis proves nothing
        return None
    at = a.T.tocsr()
    k0 = 0 if known is None else int(np.atleast_2d(known).shape[0])
    if k0 and backend == "cholmod" and extra_pins > 0:
        res = _overpinned_nullity(a, at, np.atleast_2d(known), gf, smax, c, tol, shift,
                                  ambiguous_margin, extra_pins)
        if res is not None:
            return res
    try:
        solve = gf.shifted_solver(c * c)
    except Exception:  # noqa: BLE001 - a failed factorisation proves nothing
        return None
    certify = gf.certify
    rng = np.random.default_rng(seed)
    block = min(max(2 * k0, k0 + 8, 8), n)
    while True:
        if block * n > max_block_entries or block > max_kernel + 8:
            return None
        q = rng.standard_normal((n, block))
        if k0:
            q[:, :k0] = np.atleast_2d(known).T
        q, _ = np.linalg.qr(q)
        theta = None
        for _ in range(iterations):
            y = solve(q)
            q, _ = np.linalg.qr(np.asarray(y))
            # Rayleigh-Ritz on A itself (not on the squared system)
            w = np.asarray(a @ q)
            _, sv, vt = np.linalg.svd(w, full_matrices=False)
            q = q @ vt.T[:, ::-1]
            sv = sv[::-1]
            small = sv < c
            new = sv[small]
            if theta is not None and len(new) == len(theta) and (
                    not len(new) or new.max() <= 0.1 * tol or np.allclose(new, theta,
                                                                           rtol=1e-2)):
                theta = new
                break
            theta = new
        k = int(np.count_nonzero(sv < c))
        if k < block or block == n:
            break
        block = min(2 * block, n)
    t = q[:, :k].T  # (k, n) orthonormal, ascending residuals
    # ||R T^T||_2 <= ||R T^T||_F: a rigorous upper bound on the k smallest singular values
    delta = float(np.linalg.norm(np.asarray(a @ t.T))) if k else 0.0
    if delta > tol:
        # singular values between tol and c: the count at the rank threshold is not
        # decided by this certificate (near-flat states); the caller falls back or refuses
        return None
    if k:
        pinned = _pinned_columns(t)
        cond = float(np.linalg.cond(t[:, pinned]))
        if not np.isfinite(cond) or cond > 1e8:
            return None
    else:
        pinned = np.array([], dtype=np.int64)
        cond = 1.0
    if n - k > m:
        return None
    ok, info = certify(pinned, c * c)
    if not ok:
        return None
    margin = c / tol
    noise = delta / tol
    info.update({
        "kind": "kernel search: inverse iteration on R^T R + c^2 I, shifted Cholesky of R_S^T "
                "R_S (k columns pinned)",
        "shift": shift,
        "sigma_min_lower": c,
        "kernel_residual": delta,
        "block": int(block),
        "pinned_columns": pinned.tolist() if len(pinned) <= 64 else len(pinned),
        "pinned_condition": cond,
    })
    return RankResult(
        n - k, k, tol, smax, c, delta, margin, noise,
        bool(margin < ambiguous_margin or noise > 10.0 / ambiguous_margin),
        "kernel-search", info,
    )


def _overpinned_nullity(a, at, known, gf, smax, c, tol, shift, ambiguous_margin, extra):
    """Certified nullity from ONE factorisation: more columns pinned than the kernel needs.

    Pin ``P``: the ``k0`` columns where the known kernel is best conditioned plus ``extra``
    spread columns (``k = |P|``).  Factor ``A_S^T A_S - c^2 I`` (``S`` the other columns);
    success gives ``sigma_min(A_S) > c``.  The vectors ``v_p = e_p - A_S^+ a_p``
    (``p`` in ``P``; least squares refined against ``A`` with that factor) span a space
    ``span V`` that meets the ``S``-supported vectors ``U`` only in 0 and holds every
    kernel vector of ``A``.  With ``Q`` an orthonormal basis of ``span V`` and the SVD of
    ``A Q``: its ``k'`` singular values ``<= tol`` give ``k'`` orthonormal vectors ``T``
    with ``sigma_{n-k'+1}(A) <= delta = ||A T^T||_F <= tol`` (min-max).  Lower side: if
    ``k' = k`` interlacing gives ``sigma_{n-k}(A) >= sigma_min(A_S) > c``.  Otherwise let
    ``rho`` be the next singular value of ``A Q`` and ``eps = ||A_S^T A Q||`` (small: the
    least-squares residual); on the ``(n - k')``-dimensional space ``X = U + Q Y`` (``Y``
    the right singular vectors of ``A Q`` beyond the first ``k'``), for ``x = u + Q y``:
    ``|A x|^2 >= c^2 |u|^2 + rho^2 |y|^2 - 2 eps |u| |y| >= (min(c, rho)^2 - eps)
    (|u|^2 + |y|^2)`` and ``|x|^2 <= 2 (|u|^2 + |y|^2)``, so
    ``sigma_{n-k'}(A) >= sqrt((min(c, rho)^2 - eps) / 2)`` (max-min).  The count ``k'``
    is returned when that lower bound exceeds ``tol``; None (no conclusion) otherwise,
    or when the pinned factorisation fails (more kernel than pins, or badly placed pins).
    """
    m, n = a.shape
    k0 = known.shape[0]
    stride = max(1, n // 4096)  # a spread subset keeps the pivoted QR small
    p0 = _pinned_columns(known, np.arange(0, n, stride)) if k0 <= n // stride else None
    if p0 is None:
        return None
    spread = np.round(np.linspace(0, n - 1, extra + 2)[1:-1]).astype(np.int64)
    spread = (spread + np.arange(len(spread)) % 3) % n  # vary the coordinate
    pins = np.union1d(p0, spread)
    k = len(pins)
    if k >= n or n - k > m:
        return None
    try:
        ok, info = gf.certify(pins, c * c)
    except Exception:  # noqa: BLE001 - a failed factorisation proves nothing
        return None
    if not ok:
        return None
    v = np.zeros((n, k))
    v[pins, np.arange(k)] = 1.0
    # least squares A_S x_S = -a_p, refined against A itself; the certificate below holds
    # for any V with V_P = I (inexact least squares only enlarge ``delta`` and ``eps``),
    # so it is tried after every step and the first success is returned
    # (one step leaves the -c^2 shift's error, about tol on a 10^4 Miura; two steps left
    # 1e-5 tol there, so the bounds are first tried after two)
    found = None
    for step in range(3):
        r = -np.asarray(at @ np.asarray(a @ v))
        r[pins] = 0.0
        v += gf.pinned_solve(r)
        if step == 0:
            continue
        found = _overpinned_bounds(a, at, v, pins, c, tol)
        if found is not None:
            break
    if found is None:
        return None
    kk, lower, delta, cross = found
    margin, noise = lower / tol, delta / tol
    info.update({
        "kind": "over-pinned: shifted Cholesky of R_S^T R_S (k columns pinned), kernel in "
                "the span of e_p - R_S^+ r_p",
        "factorizations": 1,
        "shift": shift,
        "sigma_min_lower": lower,
        "kernel_residual": delta,
        "pinned": int(k),
        "least_squares_cross_term": cross,
        "pinned_columns": pins.tolist() if k <= 64 else k,
    })
    return RankResult(n - kk, kk, tol, smax, lower, delta, margin, noise,
                      bool(margin < ambiguous_margin or noise > 10.0 / ambiguous_margin),
                      "kernel-search", info)


def _tall_r(w: np.ndarray, rows: int = 16384) -> np.ndarray:
    """The R factor of a tall (m, k) matrix by Householder QR of row blocks (TSQR).

    Stacking the blocks' R factors and factoring again is backward stable like one QR, and
    much faster for ``m >> k`` (each block stays in cache): the singular values and right
    singular vectors of ``R`` are those of ``w``.
    """
    m, k = w.shape
    if m <= 2 * rows or k == 0:
        return np.linalg.qr(w, mode="r")
    rs = [np.linalg.qr(w[i:i + rows], mode="r") for i in range(0, m, rows)]
    return np.linalg.qr(np.vstack(rs), mode="r")


def _orthonormal_columns(v: np.ndarray) -> np.ndarray:
    """An orthonormal basis (n, k) of the columns of a full-rank tall ``v``: ``v R^{-1}``
    with the TSQR factor ``R``, then once more (orthogonal to rounding)."""
    import scipy.linalg as sla

    q = v
    for _ in range(2):
        r = _tall_r(q)
        if not np.all(np.isfinite(r)) or np.any(np.abs(np.diag(r)) == 0):
            return np.linalg.qr(v)[0]
        q = q @ sla.solve_triangular(r, np.eye(len(r)), lower=False)  # BLAS-3, k x k
    return q


def _overpinned_bounds(a, at, v, pins, c, tol):
    """``(k', lower, delta, eps)`` of :func:`_overpinned_nullity` for one ``V``, or None."""
    k = v.shape[1]
    q = _orthonormal_columns(v)
    w = np.asarray(a @ q)
    _, sv, yt = np.linalg.svd(_tall_r(w), full_matrices=False)  # those of w itself
    sv, y = sv[::-1], yt[::-1].T
    kk = int(np.count_nonzero(sv <= tol))
    t = (q @ y[:, :kk]).T
    delta = float(np.linalg.norm(np.asarray(a @ t.T))) if kk else 0.0
    if delta > tol:
        return None
    if kk == k:
        return kk, c, delta, 0.0
    z = np.asarray(at @ (w @ y[:, kk:]))  # A^T A Q Y on the kept columns
    z[pins] = 0.0
    cross = float(np.linalg.norm(z))
    val = min(c, float(sv[kk])) ** 2 - cross
    if not val > 0:
        return None
    lower = float(np.sqrt(val / 2.0))
    if not lower > tol:
        return None
    return kk, lower, delta, cross


def _pinned_columns(kernel: np.ndarray, candidates: np.ndarray | None = None) -> np.ndarray:
    """Columns where a kernel basis (k, n) is best conditioned (pivoted QR)."""
    import scipy.linalg as sla

    k, n = kernel.shape
    cols = np.arange(n) if candidates is None else np.asarray(candidates)
    _, _, piv = sla.qr(kernel[:, cols], pivoting=True, mode="economic")
    return np.sort(cols[piv[:k]])


def certified_full_column_rank(
    matrix: sp.spmatrix,
    kernel: np.ndarray,
    *,
    candidates: np.ndarray | None = None,
    sigma_max: float | None = None,
    rtol: float | None = None,
    shift: float = DEFAULT_CHOLESKY_SHIFT,
    ambiguous_margin: float = DEFAULT_AMBIGUOUS_MARGIN,
    backend: str | None = None,
) -> RankResult | None:
    """Certify ``ker R = span(kernel)`` by pinning ``len(kernel)`` columns, or return None.

    Parameters
    ----------
    matrix : (m, n) sparse, rows normalised
    kernel : (k, n) float
        Linearly independent vectors known to lie in ``ker R`` (e.g. rigid motions).
    candidates : (c,) int, optional
        Columns allowed to be pinned (default all; pass a few for large ``n``).
    sigma_max, rtol, shift, ambiguous_margin, backend
        As in :func:`certified_full_row_rank`.

    Returns
    -------
    RankResult or None
        Nullity ``k`` when certified, else None.

    Examples
    --------
    One bar between two points on a line: the kernel is the common translation.

    >>> r = certified_full_column_rank(sp.csr_matrix([[1.0, -1.0]]), np.array([[1.0, 1.0]]))
    >>> r.rank, r.nullity
    (1, 1)
    """
    a = sp.csr_matrix(matrix, dtype=float)
    m, n = a.shape
    t = np.atleast_2d(np.asarray(kernel, dtype=float))
    k = t.shape[0] if t.size else 0
    if k:
        resid = np.linalg.norm(a @ t.T, axis=0)
        smax_local = sigma_max_estimate(a) if sigma_max is None else float(sigma_max)
        bound = 1e3 * _EPS * max(smax_local, 1.0) * np.sqrt(n) * np.linalg.norm(t, axis=1)
        if np.any(resid > bound):
            raise KinematicsError("the vectors given as kernel are not in the kernel")
    if n - k > m:
        return None
    if k:
        pinned = _pinned_columns(t, candidates)
        sub = t[:, pinned]
        cond = np.linalg.cond(sub)
        if not np.isfinite(cond) or cond > 1e8:
            return None
    else:
        pinned = np.array([], dtype=np.int64)
        cond = 1.0
    keep = np.setdiff1d(np.arange(n), pinned)
    sub_a = sp.csc_matrix(a)[:, keep]
    smax = sigma_max_estimate(a) if sigma_max is None else float(sigma_max)
    if smax == 0.0:
        return None
    backend = backend or cholesky_backend()
    tau = (shift * smax) ** 2
    ok, info = positive_definite_gram(sp.csr_matrix(sub_a.T), tau, backend)
    if not ok:
        return None
    tol = rank_tolerance((m, n), smax, rtol)
    lower = shift * smax
    margin = lower / tol
    info.update({
        "kind": "shifted Cholesky of R_S^T R_S (known kernel pinned)",
        "shift": shift,
        "sigma_min_lower": lower,
        "pinned_columns": pinned.tolist() if len(pinned) <= 64 else len(pinned),
        "pinned_condition": float(cond),
    })
    return RankResult(
        n - k, k, tol, smax, lower, None, margin, 0.0, bool(margin < ambiguous_margin),
        "cholesky-columns", info,
    )
