"""Linear algebra of the closure system: dense reference and sparse back end.

Each vertex's three closure rows involve only its own creases, so the Jacobian has
``3 N`` nonzeros per degree-``N`` vertex.  Two interchangeable back ends (``method=``):
``"dense"`` (the reference: SVD ranks, LAPACK minimum-norm least squares, cubic in the
number of hinges) and ``"sparse"`` (CSR Jacobian; Gauss-Newton steps from a sparse LU of
``J^T J + mu I`` refined against the unregularised normal equations, with the kernel of
the free columns projected out so that steps stay minimum-norm; ranks, free directions
and the flat-state first-order space from the smallest singular triplets by block
inverse iteration with that factorisation and a Rayleigh-Ritz step on ``J`` itself, so a
singular value is resolved to about ``eps |J|^2 / sigma_next``, not ``sqrt(eps) |J|``;
the block grows until it contains a nonzero singular value, so the counts are exact for
any nullity).  ``"auto"`` uses the sparse path above :data:`DENSE_MAX_HINGES` hinges.  On a
Miura sheet the sparse step time grows about linearly with the number of hinges (see
``benchmarks/bench_folding.py``).  One difference: a direction whose singular value lies
below about ``1e-6 |J|`` (but above the rank threshold) is damped by the regularisation
in the sparse path, where the dense least squares takes the full ``r / sigma`` step along
it; both end on the manifold, the sparse one usually closer to the start.

The one estimate of ``sigma_max`` is :func:`origami.kinematics.rank.sigma_max_estimate`
(shared with the isometry counts).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from origami.errors import KinematicsError
from origami.kinematics.rank import sigma_max_estimate
from origami.tolerances import LSTSQ_RCOND

__all__ = ["DENSE_MAX_HINGES", "SparseLS", "lstsq", "numerical_rank", "rot_x", "rot_z",
           "sparse_det", "use_sparse"]


def _plane_rotation(t, axis: int) -> np.ndarray:
    """Rotations by angles ``t`` about coordinate ``axis``: (...,) -> (..., 3, 3) float."""
    t = np.asarray(t, dtype=float)
    i, j = [k for k in range(3) if k != axis]
    c, s = np.cos(t), np.sin(t)
    out = np.zeros(t.shape + (3, 3))
    out[..., axis, axis] = 1.0
    out[..., i, i], out[..., i, j] = c, -s
    out[..., j, i], out[..., j, j] = s, c
    return out


def rot_x(t):
    """Rotations about x by angles ``t``: (...,) float -> (..., 3, 3) float.

    >>> import numpy as np
    >>> rot_x(np.pi / 2).round(12) @ [0.0, 1.0, 0.0]
    array([0., 0., 1.])
    """
    return _plane_rotation(t, 0)


def rot_z(a):
    """Rotations about z by angles ``a``: (...,) float -> (..., 3, 3) float.

    >>> import numpy as np
    >>> rot_z(np.pi / 2).round(12) @ [1.0, 0.0, 0.0]
    array([0., 1., 0.])
    """
    return _plane_rotation(a, 2)


def lstsq(a, b, cond=LSTSQ_RCOND):
    """Minimum-norm least squares by complete orthogonal factorisation (LAPACK gelsy)."""
    if a.size == 0:
        return np.zeros(a.shape[1])
    return scipy.linalg.lstsq(a, b, cond=cond, lapack_driver="gelsy", check_finite=False)[0]


def numerical_rank(sv, tol):
    """Number of singular values ``sv`` (k,) above ``tol * max(1, max(sv))``."""
    return int((sv > tol * max(1.0, sv.max(initial=0.0))).sum())


#: Systems with more hinges than this use the sparse path under ``method="auto"``.
DENSE_MAX_HINGES = 150


def use_sparse(method, n_hinges):
    """Whether ``method`` ("auto", "dense" or "sparse") picks the sparse back end."""
    if method not in ("auto", "dense", "sparse"):
        raise KinematicsError(f"method must be 'auto', 'dense' or 'sparse', got {method!r}")
    return method == "sparse" or (method == "auto" and n_hinges > DENSE_MAX_HINGES)


def _perm_sign(p):
    """Sign of a permutation given as an index array."""
    p = np.asarray(p)
    seen = np.zeros(len(p), bool)
    cycles = 0
    for i in range(len(p)):
        if not seen[i]:
            cycles += 1
            j = i
            while not seen[j]:
                seen[j] = True
                j = p[j]
    return -1.0 if (len(p) - cycles) % 2 else 1.0


class SparseLS:
    """Least squares and small singular values of a sparse ``a`` (M, n) via ``a^T a``.

    ``a^T a + mu I`` (``mu = 1e-12`` times its largest diagonal entry) is factorised once
    by sparse LU; least-squares solves are refined against the unregularised normal
    equations (the regularisation only fixes the component in ``ker a``, which the caller
    projects out for a minimum-norm solution).  The smallest singular triplets come from
    block inverse iteration with that factorisation followed by a Rayleigh-Ritz step on
    ``a`` itself, so that the singular values are not squared: a null vector computed this
    way has ``|a v|`` near ``eps |a|^2 / sigma_next`` rather than ``sqrt(eps) |a|``.
    """

    def __init__(self, a):
        self.a = a.tocsr()
        self.at = self.a.T.tocsr()
        n = self.a.shape[1]
        ata = (self.at @ self.a).tocsc()
        dmax = float(ata.diagonal().max(initial=0.0))
        self.mu = LSTSQ_RCOND * max(dmax, 1.0)
        self.lu = scipy.sparse.linalg.splu(
            (ata + self.mu * scipy.sparse.identity(n, format="csc")).tocsc(),
            permc_spec="MMD_AT_PLUS_A")
        self._smax = None

    @property
    def smax(self):
        if self._smax is None:
            self._smax = sigma_max_estimate(self.a)
        return self._smax

    def lstsq(self, b, null=None):
        """Least-squares solution of ``a x = b``; minimum-norm when ``null`` spans ``ker a``."""
        g = self.at @ b
        x = self.lu.solve(g)
        gn = np.linalg.norm(g)
        for _ in range(6):
            res = g - self.at @ (self.a @ x)
            if np.linalg.norm(res) <= 1e-14 * gn:
                break
            x = x + self.lu.solve(res)
        if null is not None and null.shape[1]:
            x = x - null @ (null.T @ x)
        return x

    def smallest(self, p, iters=8, seed=0):
        """The ``p`` smallest singular values (ascending) and right singular vectors."""
        n = self.a.shape[1]
        p = min(p, n)
        if p == 0:
            return np.zeros(0), np.zeros((n, 0))
        x = np.random.default_rng(seed).standard_normal((n, p))
        x = np.linalg.qr(x)[0]
        prev = None
        for _ in range(iters):
            x = np.linalg.qr(self.lu.solve(x))[0]
            ax = self.a @ x
            # convergence check only: Gram eigenvalues (squared, fine at this tolerance)
            sv = np.sqrt(np.clip(np.linalg.eigvalsh(ax.T @ ax), 0.0, None))
            if prev is not None and np.allclose(sv, prev, rtol=1e-6, atol=1e-13 * self.smax):
                break
            prev = sv
        ax = self.a @ x
        if ax.shape[0] > p:  # the singular values of a x are those of its R factor
            ax = np.linalg.qr(ax, mode="r")
        _, sv, vt = np.linalg.svd(ax, full_matrices=True)
        sv = np.concatenate([sv, np.zeros(p - len(sv))])  # fewer rows than p: exact zeros
        return sv[::-1], (x @ vt.T)[:, ::-1]

    def null_space(self, tol, hint=0):
        """Orthonormal basis of the numerical kernel: singular values ``<= tol max(1, smax)``.

        The block grows until it holds a singular value above the threshold, so the count
        is exact for any nullity (``hint`` is only the starting guess).
        """
        n = self.a.shape[1]
        thr = tol * max(1.0, self.smax)
        p = min(n, max(hint, 0) + 3)
        while True:
            sv, v = self.smallest(p)
            k = int((sv <= thr).sum())
            if k < p or p == n:
                return v[:, :k]
            p = min(n, 2 * p + 4)

    def nullity(self, tol, hint=0):
        return self.null_space(tol, hint).shape[1]


def sparse_det(a):
    """Determinant of a square sparse matrix by sparse LU (0.0 when singular)."""
    if a.shape[0] == 0:
        return 1.0
    try:
        lu = scipy.sparse.linalg.splu(a.tocsc())
    except RuntimeError:  # exactly singular
        return 0.0
    d = lu.U.diagonal()
    return float(np.prod(np.sign(d)) * _perm_sign(lu.perm_r) * _perm_sign(lu.perm_c)
                 * np.exp(np.sum(np.log(np.abs(d)))))
