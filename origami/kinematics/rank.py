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

Backends: CHOLMOD through scikit-sparse (``sksparse.cholmod``) when importable, otherwise
SciPy's SuperLU in symmetric mode without pivoting (``diag_pivot_thresh=0``, minimum-degree
ordering of ``A + A^T`` after a seeded random symmetric permutation that breaks the
ordering's ties on regular meshes); then the factorisation is ``L D L^T`` with
``D = diag(U)`` and the matrix is positive definite exactly when every pivot is positive
and no row interchange happened (both are checked).

Methods that square ``R`` cannot resolve singular values below about ``1e-8 sigma_max``;
a certificate is only issued above the shift, so a near-degenerate state fails the
certificate and is passed on to the rank-revealing dense method (or refused when too big),
never counted wrongly.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import importlib.util
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from origami.errors import KinematicsError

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

try:  # optional: BLAS threads only slow down the small dense problems of this package
    from threadpoolctl import ThreadpoolController as _ThreadpoolController
except ImportError:  # pragma: no cover - depends on the environment
    _ThreadpoolController = None

_CONTROLLER: list = []


def _blas_controller():
    """One cached threadpoolctl controller (building one scans every loaded library:
    45 ms measured, paid on every decorated call before).  CHOLMOD is imported first so
    that the system BLAS it links (OpenBLAS when installed) is limited too."""
    if _ThreadpoolController is None:  # pragma: no cover - depends on the environment
        return None
    if not _CONTROLLER:
        if importlib.util.find_spec("sksparse") is not None:
            with contextlib.suppress(ImportError):
                import sksparse.cholmod  # noqa: F401
        _CONTROLLER.append(_ThreadpoolController())
    return _CONTROLLER[0]


def single_blas_thread(func):
    """Run ``func`` with one BLAS thread when threadpoolctl is available.

    The dense parts here are small or tall-and-skinny (a few hundred columns at most); on
    a loaded 2-core machine a multithreaded SVD of a 147 x 112 matrix took 60 times longer
    than a single-threaded one, and QR of a 30000 x 16 block 0.6 s instead of 0.01 s.

    Examples
    --------
    >>> single_blas_thread(lambda: 1 + 1)()
    2
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        controller = _blas_controller()
        ctx = (controller.limit(limits=1, user_api="blas") if controller is not None
               else contextlib.nullcontext())
        with ctx:
            return func(*args, **kwargs)

    return wrapper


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


def cholesky_backend() -> str:
    """``"cholmod"`` when scikit-sparse is importable, else ``"superlu"``.

    Examples
    --------
    >>> cholesky_backend() in ("cholmod", "superlu")
    True
    """
    return "cholmod" if importlib.util.find_spec("sksparse") is not None else "superlu"


def _positive_definite_gram(b: sp.spmatrix, tau: float, backend: str) -> tuple[bool, dict]:
    """Is ``B B^T - tau I`` positive definite?  (``b`` is (k, n); the Gram is k x k.)"""
    k = b.shape[0]
    info: dict[str, Any] = {"backend": backend}
    if k == 0:
        return True, info
    if backend == "cholmod":
        from sksparse.cholmod import CholmodNotPositiveDefiniteError, analyze_AAt

        bc = sp.csc_matrix(b)
        try:
            factor = analyze_AAt(bc)
            factor.cholesky_AAt_inplace(bc, beta=-tau)
            # simplicial factorisations report a failed pivot only when the factor is used
            d = factor.D()
            info["factor_nnz"] = int(factor.L().nnz) if k <= 20_000 else None
        except CholmodNotPositiveDefiniteError:
            return False, info
        ok = bool(np.all(np.isfinite(d)) and np.all(d > 0))
        return ok, info
    gram = sp.csc_matrix(b @ b.T) - tau * sp.identity(k, format="csc")
    # A seeded random symmetric permutation first: SuperLU's minimum-degree ordering ties
    # badly on regular meshes (47 s instead of 0.5 s measured on a 10^4-vertex grid);
    # inertia is invariant under symmetric permutations.
    perm = np.random.default_rng(0).permutation(k)
    gram = sp.csc_matrix(gram[perm][:, perm])
    try:
        lu = spla.splu(
            gram,
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
    except RuntimeError:  # exactly singular pivot
        return False, info
    pivots = lu.U.diagonal()
    no_interchange = bool(np.array_equal(lu.perm_r, lu.perm_c))
    info["factor_nnz"] = int(lu.L.nnz + lu.U.nnz)
    info["no_row_interchange"] = no_interchange
    ok = no_interchange and bool(np.all(np.isfinite(pivots)) and np.all(pivots > 0))
    return ok, info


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
    ok, info = _positive_definite_gram(a, tau, backend)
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


def _lower_gram(a: sp.spmatrix) -> sp.csc_matrix:
    """Lower triangle of ``A^T A`` (CSC) with every diagonal entry stored (zeros kept)."""
    n = a.shape[1]
    g = sp.tril(sp.csc_matrix(a.T @ a), format="coo")
    idx = np.arange(n)
    g = sp.coo_matrix((np.concatenate([g.data, np.zeros(n)]),
                       (np.concatenate([g.row, idx]), np.concatenate([g.col, idx]))),
                      shape=(n, n))
    g = g.tocsc()
    g.sum_duplicates()
    return g


def _gram_factor(a: sp.spmatrix, sigma: float, backend: str):
    """``(solve, certify)`` for ``a`` (m, n) and ``sigma > 0``.

    ``solve(b)`` solves ``(A^T A + sigma I) x = b``; ``certify(pinned, tau)`` decides
    whether ``A_S^T A_S - tau I`` is positive definite, ``A_S`` being ``A`` without the
    ``pinned`` columns, returning ``(ok, info)`` like :func:`_positive_definite_gram`.

    With CHOLMOD both factorisations share one symbolic analysis (ordering and supernodal
    structure of ``A^T A``): the certificate factors ``G' - tau I`` where ``G'`` is
    ``A^T A`` with the pinned rows and columns replaced by those of ``(1 + tau) I``, stored
    in the same pattern.  ``G' - tau I`` is block diagonal (``A_S^T A_S - tau I`` and
    ``I``), so by Sylvester's law of inertia it is positive definite exactly when
    ``A_S^T A_S - tau I`` is: the certificate is the one of the deleted-column matrix.
    """
    a = sp.csr_matrix(a)
    n = a.shape[1]
    if backend == "cholmod":
        from sksparse.cholmod import CholmodNotPositiveDefiniteError, analyze

        g = _lower_gram(a)
        factor = analyze(g)
        factor.cholesky_inplace(g, beta=sigma)

        def certify(pinned, tau):
            info: dict[str, Any] = {"backend": backend, "symbolic_analysis": "shared"}
            pin = np.zeros(n, dtype=bool)
            pin[np.asarray(pinned, dtype=np.int64)] = True
            cols = np.repeat(np.arange(n), np.diff(g.indptr))
            rows = g.indices
            data = g.data.copy()
            data[pin[rows] | pin[cols]] = 0.0
            data[pin[rows] & (rows == cols)] = 1.0 + tau
            g2 = sp.csc_matrix((data, g.indices, g.indptr), shape=g.shape)
            try:
                factor.cholesky_inplace(g2, beta=-tau)
                d = factor.D()
            except CholmodNotPositiveDefiniteError:
                return False, info
            return bool(np.all(np.isfinite(d)) and np.all(d > 0)), info

        return factor, certify
    gram = sp.csc_matrix(a.T @ a) + sigma * sp.identity(n, format="csc")
    lu = spla.splu(gram, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                   options={"SymmetricMode": True})

    def certify_superlu(pinned, tau):
        keep = np.setdiff1d(np.arange(n), pinned)
        return _positive_definite_gram(sp.csr_matrix(sp.csc_matrix(a)[:, keep].T), tau,
                                       backend)

    return lu.solve, certify_superlu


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
        solve, certify = _gram_factor(a, c * c, backend)
    except Exception:  # noqa: BLE001 - a failed factorisation proves nothing
        return None
    rng = np.random.default_rng(seed)
    k0 = 0 if known is None else int(np.atleast_2d(known).shape[0])
    block = min(max(2 * k0, k0 + 8, 8), n)
    at = sp.csr_matrix(a)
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
            w = np.asarray(at @ q)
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
    delta = float(np.linalg.norm(np.asarray(at @ t.T))) if k else 0.0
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
    ok, info = _positive_definite_gram(sp.csr_matrix(sub_a.T), tau, backend)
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
