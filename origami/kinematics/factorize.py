"""Sparse symmetric factorisations behind the certified ranks of :mod:`origami.kinematics.rank`.

* :func:`positive_definite_gram` -- is ``B B^T - tau I`` positive definite?  CHOLMOD
  (``cholesky_AAt`` with ``beta = -tau``) or SciPy's SuperLU in symmetric mode without
  pivoting, where positive definiteness means every pivot positive and no row interchange.
* :func:`gram_factor` -- one symbolic analysis of ``A^T A`` shared by the shifted solve of
  the kernel search and the pinned-column certificate.
* :func:`single_blas_thread` -- the dense parts here are small or tall-and-skinny; one BLAS
  thread (and one OpenMP thread, CHOLMOD's pool) is faster on a loaded machine.

The reasoning that turns a successful factorisation into a certificate is in
:mod:`origami.kinematics.rank`.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
from typing import Any

import numpy as np
import scipy.sparse as sp

__all__ = [
    "GramFactor",
    "cholesky_backend",
    "gram_factor",
    "lower_gram",
    "positive_definite_gram",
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
    """Run ``func`` with one BLAS and one OpenMP thread when threadpoolctl is available.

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
        # every pool: BLAS and OpenMP (CHOLMOD links libgomp; a limit on BLAS alone left
        # its OpenMP pool at the core count)
        ctx = (controller.limit(limits=1) if controller is not None
               else contextlib.nullcontext())
        with ctx:
            return func(*args, **kwargs)

    return wrapper


def cholesky_backend() -> str:
    """``"cholmod"`` when scikit-sparse is importable, else ``"superlu"``.

    Examples
    --------
    >>> cholesky_backend() in ("cholmod", "superlu")
    True
    """
    return "cholmod" if importlib.util.find_spec("sksparse") is not None else "superlu"


def positive_definite_gram(b: sp.spmatrix, tau: float, backend: str) -> tuple[bool, dict]:
    """Is ``B B^T - tau I`` positive definite?  (``b`` is (k, n); the Gram is k x k.)

    Returns ``(ok, info)``; ``info`` names the backend and the factor size.

    Examples
    --------
    >>> b = sp.csr_matrix([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    >>> positive_definite_gram(b, 0.5, "superlu")[0], positive_definite_gram(b, 1.5, "superlu")[0]
    (True, False)
    """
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
        lu = _symmetric_splu(gram)
    except RuntimeError:  # exactly singular pivot
        return False, info
    pivots = lu.U.diagonal()
    no_interchange = bool(np.array_equal(lu.perm_r, lu.perm_c))
    info["factor_nnz"] = int(lu.L.nnz + lu.U.nnz)
    info["no_row_interchange"] = no_interchange
    ok = no_interchange and bool(np.all(np.isfinite(pivots)) and np.all(pivots > 0))
    return ok, info


def _symmetric_splu(gram: sp.csc_matrix):
    """SuperLU of a symmetric matrix without pivoting (``L D L^T`` when it succeeds)."""
    import scipy.sparse.linalg as spla  # SuperLU backend only (0.4 s import)

    return spla.splu(gram, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                     options={"SymmetricMode": True})


def lower_gram(a: sp.spmatrix) -> sp.csc_matrix:
    """Lower triangle of ``A^T A`` (CSC) with every diagonal entry stored (zeros kept).

    Examples
    --------
    >>> lower_gram(sp.csr_matrix([[1.0, 2.0, 0.0]])).toarray()
    array([[1., 0., 0.],
           [2., 4., 0.],
           [0., 0., 0.]])
    """
    a = sp.csr_matrix(a)
    n = a.shape[1]
    # A^T A is symmetric: its CSR arrays are those of its CSC, and the upper triangle of
    # the CSR is the lower triangle of the CSC (one masked copy instead of COO round trips)
    g = sp.csr_matrix(a.T.tocsr() @ a)
    g.sum_duplicates()
    g.sort_indices()
    row = np.repeat(np.arange(n), np.diff(g.indptr))
    if np.count_nonzero(g.indices == row) == n:
        keep = g.indices >= row
        counts = np.bincount(row[keep], minlength=n)
        indptr = np.concatenate([[0], np.cumsum(counts)])
        return sp.csc_matrix((g.data[keep], g.indices[keep], indptr), shape=(n, n))
    g = sp.tril(sp.csc_matrix(g), format="coo")  # some diagonal entry not stored
    idx = np.arange(n)
    g = sp.coo_matrix((np.concatenate([g.data, np.zeros(n)]),
                       (np.concatenate([g.row, idx]), np.concatenate([g.col, idx]))),
                      shape=(n, n))
    g = g.tocsc()
    g.sum_duplicates()
    return g


def gram_factor(a: sp.spmatrix, sigma: float, backend: str):
    """``(solve, certify)`` for ``a`` (m, n) and ``sigma > 0``.

    ``solve(b)`` solves ``(A^T A + sigma I) x = b``; ``certify(pinned, tau)`` decides
    whether ``A_S^T A_S - tau I`` is positive definite, ``A_S`` being ``A`` without the
    ``pinned`` columns, returning ``(ok, info)`` like :func:`positive_definite_gram`.
    A thin wrapper of :class:`GramFactor` (which see).

    Examples
    --------
    >>> solve, certify = gram_factor(sp.csr_matrix([[1.0, 0.0], [0.0, 0.0]]), 1e-6, "superlu")
    >>> bool(np.allclose(solve(np.array([1.0, 1.0])), [1 / (1 + 1e-6), 1e6]))
    True
    >>> certify([1], 1e-6)[0], certify([], 1e-6)[0]
    (True, False)
    """
    gf = GramFactor(a, backend)
    return gf.shifted_solver(sigma), gf.certify


class GramFactor:
    """Factorisations of ``A^T A`` sharing one symbolic analysis (CHOLMOD).

    * :meth:`shifted_solver` ``(sigma)``: solves with ``A^T A + sigma I``;
    * :meth:`certify` ``(pinned, tau)``: is ``A_S^T A_S - tau I`` positive definite
      (``A_S`` = ``A`` without the ``pinned`` columns)?  After a success,
      :meth:`pinned_solve` solves with that matrix on the kept columns (pinned entries
      of the right-hand side must be zero; they stay zero).

    With CHOLMOD the certificate factors ``G' - tau I`` where ``G'`` is ``A^T A`` with the
    pinned rows and columns replaced by those of ``(1 + tau) I``, stored in the same
    pattern.  ``G' - tau I`` is block diagonal (``A_S^T A_S - tau I`` and ``I``), so by
    Sylvester's law of inertia it is positive definite exactly when ``A_S^T A_S - tau I``
    is: the certificate is the one of the deleted-column matrix.  Each numeric
    factorisation overwrites the previous one (one factor in memory).

    Examples
    --------
    >>> gf = GramFactor(sp.csr_matrix([[1.0, 0.0], [0.0, 0.0]]), "superlu")
    >>> gf.certify([1], 1e-6)[0]
    True
    """

    def __init__(self, a: sp.spmatrix, backend: str):
        self.a = sp.csr_matrix(a)
        self.n = self.a.shape[1]
        self.backend = backend
        self._factor = None
        self._state = None
        if backend == "cholmod":
            from sksparse.cholmod import analyze

            self._g = lower_gram(self.a)
            # AMD: CHOLMOD's default also tries METIS on large meshes, whose analysis cost
            # more than its smaller fill saves over the factorisations (measured at
            # 10^5 vertices: 6.1 s analysis + 2 x 5.2 s against 0.7 s + 2 x 7 s)
            self._factor = analyze(self._g, ordering_method="amd")

    def shifted_solver(self, sigma: float):
        """A solver of ``(A^T A + sigma I) x = b`` (factorises now)."""
        if self.backend == "cholmod":
            self._factor.cholesky_inplace(self._g, beta=sigma)
            self._state = ("shifted", sigma)
            factor = self._factor
            state = self._state

            def solve(b):
                if self._state is not state:
                    raise RuntimeError("the shifted factor was overwritten")
                return factor(b)

            return solve
        gram = sp.csc_matrix(self.a.T @ self.a) + sigma * sp.identity(self.n, format="csc")
        return _symmetric_splu(gram).solve

    def certify(self, pinned, tau: float) -> tuple[bool, dict]:
        """Is ``A_S^T A_S - tau I`` positive definite?  ``(ok, info)``."""
        pinned = np.asarray(pinned, dtype=np.int64)
        if self.backend != "cholmod":
            keep = np.setdiff1d(np.arange(self.n), pinned)
            return positive_definite_gram(sp.csr_matrix(sp.csc_matrix(self.a)[:, keep].T), tau,
                                          self.backend)
        from sksparse.cholmod import CholmodNotPositiveDefiniteError

        g, n = self._g, self.n
        info: dict[str, Any] = {"backend": self.backend, "symbolic_analysis": "shared"}
        pin = np.zeros(n, dtype=bool)
        pin[pinned] = True
        cols = np.repeat(np.arange(n), np.diff(g.indptr))
        rows = g.indices
        data = g.data.copy()
        data[pin[rows] | pin[cols]] = 0.0
        data[pin[rows] & (rows == cols)] = 1.0 + tau
        g2 = sp.csc_matrix((data, g.indices, g.indptr), shape=g.shape)
        self._state = ("pinned", tau)
        try:
            self._factor.cholesky_inplace(g2, beta=-tau)
            d = self._factor.D()
        except CholmodNotPositiveDefiniteError:
            self._state = None
            return False, info
        ok = bool(np.all(np.isfinite(d)) and np.all(d > 0))
        if not ok:
            self._state = None
        self._pin = pin
        return ok, info

    def pinned_solve(self, b: np.ndarray) -> np.ndarray:
        """Solve with ``A_S^T A_S - tau I`` after a successful :meth:`certify` (CHOLMOD)."""
        if self.backend != "cholmod" or self._state is None or self._state[0] != "pinned":
            raise RuntimeError("pinned_solve needs a successful CHOLMOD certify first")
        b = np.array(b, dtype=float, copy=True)
        b[self._pin] = 0.0
        out = np.asarray(self._factor(b))
        out[self._pin] = 0.0
        return out
