"""The edge-length rigidity matrix and the infinitesimal isometries of a bar framework.

For vertex positions ``X_n`` and bars ``(n, m)`` with fixed lengths, a velocity ``u`` keeps
every length to first order when ``(X_n - X_m) . (u_n - u_m) = 0`` for each bar, i.e.
``R u = 0`` with the rigidity matrix ``R`` (one row per bar, three columns per vertex;
row ``e`` holds ``X_n - X_m`` in the columns of ``n`` and ``X_m - X_n`` in those of ``m``).
The *infinitesimal isometries* are ``ker R``; the rigid motions of each connected
component (three translations and three rotations, fewer when the component is a point or
collinear) always lie in it, and the rest are the nontrivial flexes.

The count ``dim ker R = 3V - rank R`` is decided by :mod:`origami.kinematics.rank`:

* small frameworks: dense SVD with the scale-invariant tolerance;
* flat frameworks (all vertices in one plane): the out-of-plane columns of ``R`` vanish, so
  ``dim ker R = V + dim ker R_2D`` with the in-plane block ``R_2D``, certified by a
  pinned, shifted Cholesky factorisation (its kernel is the planar rigid motions);
* other large frameworks: certified full row rank (shifted Cholesky of ``R R^T``), else the
  certified kernel search of :func:`~origami.kinematics.rank.certified_nullity` (states
  with self-stresses and flexes together: folded sheets with planar faces, folded sheets
  with flat regions), else the dense SVD when the size allows it (gaps below the
  squared-system resolution, near-flat states); otherwise
  :class:`~origami.errors.KinematicsError` -- never an uncertified count.

Results whose spectral gap is too small to decide emit :class:`RankWarning` and carry
``ambiguous = True``; so do nearly flat states (out-of-plane slope within 1000 rank
tolerances of the plane but not exactly planar), which get the flat count.
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any

import numpy as np
import scipy.sparse as sp

from origami.errors import KinematicsError
from origami.kinematics import rank as _rank
from origami.kinematics.framework import (
    candidate_columns,
    check_arrays,
    component_labels,
    component_motions,
    kernel_matrix,
    out_of_plane_slope,
    planarity_matrix,
    plane_frame,
    rigid_motions,
    rigidity_matrix,
)

__all__ = [
    "IsometryCount",
    "RankWarning",
    "component_labels",
    "isometry_basis",
    "isometry_count",
    "nontrivial_flexes",
    "pattern_bars",
    "planarity_matrix",
    "plane_frame",
    "rigid_motions",
    "rigidity_matrix",
]

#: Above this many columns (3V) the automatic method stops using the dense SVD first.
DENSE_AUTO_COLUMNS = 600
#: Largest ``min(E, 3V)`` for which the dense SVD is used as a fallback.
DENSE_FALLBACK_SIZE = 4500


class RankWarning(UserWarning):
    """The spectral gap of the rigidity matrix is too small to decide the rank reliably."""


@dataclasses.dataclass(frozen=True)
class IsometryCount:
    """Dimension of the space of infinitesimal isometries and how it was decided.

    Attributes
    ----------
    count : int
        ``dim ker R``.
    rank : int
        ``rank R``.
    tolerance : float
        Singular-value threshold (rows of ``R`` normalised to unit length).
    margin : float
        ``sigma_r / tolerance`` (a lower bound for the Cholesky paths).
    ambiguous : bool
        True when the gap is too small to decide (a :class:`RankWarning` was emitted).
    method : str
        ``dense``, ``flat+dense``, ``flat+cholesky-columns``, ``cholesky-rows``, ...
    certificate : dict
        Details: backend, shift, lower bound on the smallest nonzero singular value, ...
    rigid : int
        Number of independent rigid motions (summed over connected components).
    nontrivial : int
        ``count - rigid``.
    flat : bool
        All vertices in one plane (the decoupled path applies).
    components : int
        Connected components of the bar graph (isolated vertices included).
    sigma_max : float
    noise_ratio : float
        Largest singular value counted as zero over the tolerance (dense paths).
    """

    count: int
    rank: int
    tolerance: float
    margin: float
    ambiguous: bool
    method: str
    certificate: dict[str, Any]
    rigid: int
    nontrivial: int
    flat: bool
    components: int
    sigma_max: float
    noise_ratio: float = 0.0


def _count_with_kernel(m, smax, rtol, amb, backend, method, kernel=None, candidates=None,
                       shape=None, pin_known=True):
    """Nullity of ``m``: certified sparse paths, then dense when allowed; or None.

    Order: full row rank (one factorisation); the known kernel pinned (one factorisation,
    when ``pin_known``); the kernel search of :func:`~origami.kinematics.rank.certified_nullity`
    seeded with the known kernel (one factorisation when its extra pins cover the kernel,
    else two; any state); the dense SVD only for
    small matrices whose gap is below the squared-system resolution.
    """
    shape = m.shape if shape is None else shape
    if m.shape[0] == 0:
        tol = _rank.rank_tolerance(shape, smax, rtol) if smax else 0.0
        return _rank.RankResult(0, m.shape[1], tol, smax, None, None, np.inf, 0.0, False,
                                "empty", {"kind": "no rows"})
    res = _rank.certified_full_row_rank(m, sigma_max=smax, rtol=rtol, ambiguous_margin=amb,
                                        backend=backend)
    if res is None and callable(kernel):
        kernel, candidates = kernel()
    if (res is None and pin_known and kernel is not None
            and m.shape[1] * len(kernel) <= 4e7):
        res = _rank.certified_full_column_rank(m, kernel, candidates=candidates, sigma_max=smax,
                                               rtol=rtol, ambiguous_margin=amb, backend=backend)
    if res is None:
        res = _rank.certified_nullity(m, known=kernel, sigma_max=smax, rtol=rtol,
                                      ambiguous_margin=amb, backend=backend)
    if res is None and method == "auto" and min(m.shape) <= DENSE_FALLBACK_SIZE:
        sv = np.linalg.svd(m.toarray(), compute_uv=False)
        res = _rank._rank_from_singular_values(sv, shape, rtol, amb, "dense")
        res = dataclasses.replace(res, nullity=m.shape[1] - res.rank)
    if res is not None:
        tol = _rank.rank_tolerance(shape, smax, rtol)
        margin = (res.sigma_above / tol) if res.sigma_above else np.inf
        noise = (res.sigma_below / tol) if res.sigma_below else 0.0
        res = dataclasses.replace(res, tolerance=tol, margin=margin, noise_ratio=noise,
                                  ambiguous=bool(margin < amb or noise > 10.0 / amb))
    return res


@_rank.single_blas_thread
def isometry_count(
    vertices,
    edges,
    *,
    planar_groups=None,
    method: str = "auto",
    rtol: float | None = None,
    ambiguous_margin: float = _rank.DEFAULT_AMBIGUOUS_MARGIN,
    backend: str | None = None,
    warn: bool = True,
) -> IsometryCount:
    """Dimension of ``ker R``: the number of infinitesimal isometries.

    Parameters
    ----------
    vertices : (V, 3) float
    edges : (E, 2) int
        The bars.
    planar_groups : sequence of sequences of int, optional
        Vertex groups kept coplanar (faces with more than three vertices); adds the rows
        of :func:`planarity_matrix`.
    method : {"auto", "dense", "sparse"}
        ``dense``: SVD (small sizes); ``sparse``: certified factorisations only (raises when
        no certificate is obtained); ``auto``: dense for small sizes, else the certified
        sparse paths, else dense when the size allows it, else an error.
    rtol : float, optional
        Relative rank tolerance (default ``max(rows, 3V) * eps``).
    ambiguous_margin : float
        Margin below which the answer is flagged ambiguous.
    backend : {"cholmod", "superlu"}, optional
        Sparse factorisation backend (default: CHOLMOD when installed).
    warn : bool
        Emit :class:`RankWarning` for ambiguous results (default True).

    Returns
    -------
    IsometryCount

    Raises
    ------
    KinematicsError
        Bad input, a zero-length bar, or no certified answer within the size limits.

    Examples
    --------
    A triangle in space: only rigid motions.

    >>> r = isometry_count([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1], [1, 2], [2, 0]])
    >>> r.count, r.rigid, r.nontrivial, r.flat
    (6, 6, 0, True)

    A square with one diagonal, flat: the two free corners move vertically too; kept
    planar it is a rigid plate.

    >>> sq = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> bars = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]
    >>> isometry_count(sq, bars).count, isometry_count(sq, bars, planar_groups=[[0, 1, 2, 3]]).count
    (7, 6)
    """
    if method not in ("auto", "dense", "sparse"):
        raise KinematicsError(f"method must be 'auto', 'dense' or 'sparse', got {method!r}")
    x, e = check_arrays(vertices, edges)
    nv, ne = len(x), len(e)
    if nv == 0:
        return IsometryCount(0, 0, 0.0, np.inf, False, "empty", {}, 0, 0, True, 0, 0.0)
    r = rigidity_matrix(x, e, normalize=True)
    groups = list(planar_groups) if planar_groups is not None else []
    glen = np.fromiter(map(len, groups), dtype=np.int64, count=len(groups))
    if not np.all(glen >= 4):  # triangles (and smaller) need no planarity row
        groups = [groups[i] for i in np.flatnonzero(glen >= 4).tolist()]
    pm = planarity_matrix(x, groups) if groups else sp.csr_matrix((0, 3 * nv))
    full = sp.vstack([r, pm], format="csr")
    nrows = full.shape[0]
    shape = (nrows, 3 * nv)
    ncomp, labels = component_labels(nv, e)
    blocks3, rigid, _ = component_motions(x, labels, ncomp, 3)
    o, basis, normal = plane_frame(x)
    slope = out_of_plane_slope(x, e, normal)
    rel_tol = max(nrows, 3 * nv) * float(np.finfo(float).eps)
    flat = bool(nv <= 3 or slope <= 1e-2 * rel_tol)
    # exactly flat: all coordinates equal along the normal's axis (no rounding to doubt)
    axis = int(np.argmax(np.abs(normal)))
    exact_plane = bool(nv <= 3 or (abs(normal[axis]) == 1.0 and np.all(x[:, axis] == x[0, axis])))
    # out-of-plane geometry within 1000 tolerances of the plane: its singular values are
    # at the rank threshold, so "flat" (or not) is a tolerance decision -- say so
    nearly_flat = bool(not exact_plane and slope <= 1e3 * rel_tol
                       and (slope > 64 * float(np.finfo(float).eps) or abs(normal[axis]) == 1.0))
    small = 3 * nv <= DENSE_AUTO_COLUMNS
    result: _rank.RankResult | None = None
    if method == "dense" or (method == "auto" and small):
        if min(shape) > 3 * DENSE_FALLBACK_SIZE:
            raise KinematicsError(f"dense count refused for a {shape[0]} x {shape[1]} matrix")
        sv = np.linalg.svd(full.toarray(), compute_uv=False) if nrows else np.zeros(0)
        if nrows:
            result = _rank._rank_from_singular_values(sv, shape, rtol, ambiguous_margin,
                                                      "dense")
        else:
            result = _rank.RankResult(0, 3 * nv, 0.0, 0.0, None, None, np.inf, 0.0, False,
                                      "dense", {})
        used = "dense"
    elif flat:
        smax = _rank.sigma_max_estimate(full)
        p = (x - o) @ basis.T
        x2 = np.column_stack([p, np.zeros(nv)])
        xy = np.flatnonzero(np.arange(3 * nv) % 3 != 2)
        r2 = sp.csr_matrix(rigidity_matrix(x2, e, normalize=True)[:, xy])
        blocks2, k2, _ = component_motions(x2, labels, ncomp, 2)
        t2 = kernel_matrix(blocks2, k2, 2 * nv) if 2 * nv * k2 <= 4e7 else None
        cand = candidate_columns(x2, labels, ncomp, 2)
        res_xy = _count_with_kernel(r2, smax, rtol, ambiguous_margin, backend, method, t2, cand,
                                    shape)
        if groups:
            pz = planarity_matrix(x2, groups)[:, 2::3]
            pz = sp.csr_matrix(pz)
            res_z = _count_with_kernel(pz, smax, rtol, ambiguous_margin, backend, method,
                                       None, None, shape)
        else:
            res_z = _rank.RankResult(0, nv, 0.0, smax, None, None, np.inf, 0.0, False, "free",
                                     {"kind": "out-of-plane columns are zero"})
        if res_xy is not None and res_z is not None:
            margin = min(res_xy.margin, res_z.margin)
            result = _rank.RankResult(
                res_xy.rank + res_z.rank, res_xy.nullity + res_z.nullity,
                _rank.rank_tolerance(shape, smax, rtol), smax,
                min(v for v in (res_xy.sigma_above, res_z.sigma_above, np.inf) if v),
                None, margin, max(res_xy.noise_ratio, res_z.noise_ratio),
                bool(res_xy.ambiguous or res_z.ambiguous), "flat",
                {"in_plane": {"method": res_xy.method, **res_xy.certificate},
                 "out_of_plane": {"method": res_z.method, **res_z.certificate},
                 "out_of_plane_slope": slope},
            )
            used = f"flat({res_xy.method}+{res_z.method})"
    else:
        smax = _rank.sigma_max_estimate(full)

        def kernel3():
            if 3 * nv * rigid > 4e7:
                return None, None
            return (kernel_matrix(blocks3, rigid, 3 * nv),
                    candidate_columns(x, labels, ncomp, 3))

        result = _count_with_kernel(full, smax, rtol, ambiguous_margin, backend, method, kernel3,
                                    None, shape, pin_known=False)
        used = result.method if result is not None else None
    if result is None:
        raise KinematicsError(
            f"no certified isometry count for this framework (V={nv}, E={ne}): the sparse "
            "factorisations could not certify a rank (a state with self-stresses, or a "
            "spectral gap below the squared-system resolution) and the dense SVD is limited "
            f"to min(rows, 3V) <= {DENSE_FALLBACK_SIZE}"
        )
    count = int(result.nullity)
    if nearly_flat and not result.ambiguous:
        result = dataclasses.replace(result, ambiguous=True)
    out = IsometryCount(
        count=count,
        rank=int(3 * nv - count),
        tolerance=float(result.tolerance),
        margin=float(result.margin),
        ambiguous=bool(result.ambiguous),
        method=str(used),
        certificate=dict(result.certificate),
        rigid=int(rigid),
        nontrivial=int(count - rigid),
        flat=flat,
        components=int(ncomp),
        sigma_max=float(result.sigma_max),
        noise_ratio=float(result.noise_ratio),
    )
    if nearly_flat and warn:
        warnings.warn(
            f"nearly flat state: out-of-plane slope {slope:.3g} is within 1000 rank "
            f"tolerances ({rel_tol:.3g}) of the plane, so the count {out.count} is that of "
            "the flat state; the exact coordinates may have fewer isometries (round them to "
            "the plane, or fold them further)",
            RankWarning,
            stacklevel=2,
        )
    elif out.ambiguous and warn:
        warnings.warn(
            f"rank decision is ambiguous: margin sigma_r/tol = {out.margin:.3g}, noise "
            f"sigma_(r+1)/tol = {out.noise_ratio:.3g} (method {out.method}); the count "
            f"{out.count} may be wrong (degenerate geometry: slivers, collinear or "
            "nearly coincident vertices?)",
            RankWarning,
            stacklevel=2,
        )
    return out


def isometry_basis(vertices, edges, *, rtol: float | None = None,
                   max_columns: int = 3 * DENSE_FALLBACK_SIZE) -> np.ndarray:
    """Orthonormal basis of ``ker R`` (dense SVD; small and medium sizes).

    Parameters
    ----------
    vertices : (V, 3) float
    edges : (E, 2) int
    rtol : float, optional
        Relative rank tolerance (default ``max(E, 3V) * eps``).
    max_columns : int
        Refuse ``3V`` above this.

    Returns
    -------
    (k, 3V) float
        Orthonormal rows; velocity of vertex ``n`` is ``row[3n:3n+3]``.

    Examples
    --------
    >>> b = isometry_basis([[0, 0, 0], [1, 0, 0]], [[0, 1]])
    >>> b.shape, bool(np.allclose(b @ b.T, np.eye(5)))
    ((5, 6), True)
    """
    x, e = check_arrays(vertices, edges)
    if 3 * len(x) > max_columns:
        raise KinematicsError(
            f"isometry_basis is dense; 3V = {3 * len(x)} exceeds max_columns = {max_columns}"
        )
    r = rigidity_matrix(x, e, normalize=True).toarray()
    if r.shape[0] == 0:
        return np.eye(3 * len(x))
    _, s, vt = np.linalg.svd(r, full_matrices=True)
    tol = _rank.rank_tolerance(r.shape, s[0], rtol) if len(s) else 0.0
    rank = int(np.count_nonzero(s > tol))
    return vt[rank:]


def nontrivial_flexes(vertices, edges, *, rtol: float | None = None) -> np.ndarray:
    """Orthonormal basis of ``ker R`` with the rigid motions of every component removed.

    Returns
    -------
    (k - rigid, 3V) float
        Orthonormal rows orthogonal to every rigid motion of every component.

    Examples
    --------
    A flat square with one diagonal: the two non-rigid vertical modes are flexes, one of
    which is the fold about the diagonal.

    >>> sq = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> nontrivial_flexes(sq, [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]).shape
    (1, 12)
    """
    x, e = check_arrays(vertices, edges)
    k = isometry_basis(x, e, rtol=rtol)
    ncomp, labels = component_labels(len(x), e)
    blocks, nt, _ = component_motions(x, labels, ncomp, 3)
    t = kernel_matrix(blocks, nt, 3 * len(x))
    if nt:
        q, _ = np.linalg.qr(t.T)
        kp = k - (k @ q) @ q.T
    else:
        kp = k
    if kp.shape[0] == 0:
        return kp
    u, s, vt = np.linalg.svd(kp, full_matrices=False)
    keep = s > 0.5
    return vt[keep]


def pattern_bars(cp) -> np.ndarray:
    """The bars of a triangulated pattern: every edge except cuts (``C``).

    Examples
    --------
    >>> from origami.pattern.model import CreasePattern
    >>> cp = CreasePattern([[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BVB")
    >>> pattern_bars(cp).tolist()
    [[0, 1], [1, 2], [2, 0]]
    """
    mask = cp.edges_assignment != "C"
    return np.asarray(cp.edges_vertices)[mask]
