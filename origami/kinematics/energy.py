"""Fold energy ``E = 1/2 sum_f k_f (theta_f - thetabar_f)^2`` and self-folding branch selection.

In fold angles the gradient is ``k (theta - thetabar)`` and the Hessian ``diag(k)``.  In
vertex positions the fold angle of a hinge (edge ``x0 -> x1``, apex ``x2`` of its left
triangle, apex ``x3`` of its right triangle) is, with ``m = x1 - x0``, ``a = x2 - x0``,
``b = x3 - x0``,

    theta = atan2(|m| det[m, a, b], (m.a)(m.b) - |m|^2 (a.b)),

the same signed angle as :func:`origami.pattern.geometry.fold_angles` (valley +); this
follows from ``n_L ~ m x a``, ``n_R ~ b x m``, ``(m x a) x (b x m) = -det[m, a, b] m`` and the
Binet-Cauchy identity.  Its gradient and Hessian are exact polynomial derivatives pushed
through ``atan2`` (vectorised over hinges), and the energy Hessian is
``sum_f k_f (grad theta_f grad theta_f^T + (theta_f - thetabar_f) hess theta_f)``.

Continuum mapping (Santangelo's review, Eqs. 6-7): a fold of width ``w`` and length ``L``
bent uniformly into a cylinder by the angle ``theta`` has curvature ``theta / w``.  With
``E = 1/2 kappa int (H - H0)^2 dA`` and ``H`` the *sum* of principal curvatures this is
``kappa L / (2 w) (theta - H0 w)^2``; with ``H`` their *mean* it is ``kappa L / (8 w)
(theta - 2 H0 w)^2``.  The review's Eq. 7, ``kappa L / (8 w) (theta - H0 w)^2``, i.e.
``k = kappa L / (4 w)`` with ``thetabar = H0 w``, takes its prefactor from the mean and
its rest angle from the sum convention; :func:`continuum_fold_parameters` returns the
review's values by default and either consistent convention on request.  Units: ``kappa``
is an energy (J), ``L`` and ``w`` lengths, ``H0`` an inverse length; ``k`` is J/rad^2.

Branch selection (Tachi & Hull 2017, as summarised in the review): at the flat state the
gradient is ``-k thetabar`` (Eq. 8); along a branch with tangent ``t`` the energy changes
as ``E(s) = E(0) + s g.t + O(s^2)``, so the energy decreases along ``+t`` if ``g.t < 0``,
along ``-t`` if ``g.t > 0``; a branch perpendicular to ``g`` is not selected at first
order.  A unique self-folding branch needs ``g`` perpendicular to every other branch.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.optimize
import scipy.sparse

from origami.errors import KinematicsError
from origami.kinematics.positions import hinge_faces
from origami.pattern.model import CreasePattern
from origami.tolerances import RANK_RTOL

__all__ = [
    "BranchSelection",
    "branch_energy_minimum",
    "continuum_fold_parameters",
    "dihedral_angle_derivatives",
    "fold_energy",
    "fold_energy_gradient",
    "fold_energy_hessian",
    "hinge_stencils",
    "position_energy",
    "select_branch",
]


def _arrays(theta, k, theta_bar):
    t = np.asarray(theta, dtype=float)
    kk = np.broadcast_to(np.asarray(k, dtype=float), t.shape)
    tb = np.broadcast_to(np.asarray(theta_bar, dtype=float), t.shape)
    if (kk < 0).any():
        raise KinematicsError(f"fold stiffness {int(np.flatnonzero(kk < 0)[0])} is negative")
    return t, kk, tb


def fold_energy(theta, k, theta_bar) -> float:
    """``1/2 sum k (theta - thetabar)^2`` over folds (NaN entries are skipped).

    Examples
    --------
    >>> fold_energy([0.0, 1.0], [2.0, 1.0], [0.5, 0.0])
    0.75
    """
    t, kk, tb = _arrays(theta, k, theta_bar)
    d = t - tb
    ok = np.isfinite(d)
    return float(0.5 * np.sum(kk[ok] * d[ok] ** 2))


def fold_energy_gradient(theta, k, theta_bar) -> np.ndarray:
    """``k (theta - thetabar)`` (0 where NaN); at the flat state ``-k thetabar`` (Eq. 8).

    Examples
    --------
    >>> fold_energy_gradient([0.0, 0.0], [2.0, 1.0], [0.5, -1.0]).tolist()
    [-1.0, 1.0]
    """
    t, kk, tb = _arrays(theta, k, theta_bar)
    return np.nan_to_num(kk * (t - tb))


def fold_energy_hessian(theta, k, theta_bar) -> np.ndarray:
    """``diag(k)`` (0 where the fold angle is NaN).

    Examples
    --------
    >>> fold_energy_hessian([0.0, 0.0], [2.0, 1.0], 0.0).tolist()
    [[2.0, 0.0], [0.0, 1.0]]
    """
    t, kk, _ = _arrays(theta, k, theta_bar)
    return np.diag(np.where(np.isfinite(t), kk, 0.0))


def continuum_fold_parameters(kappa, H0, length, width, *, convention: str = "review"):
    """Fold stiffness and rest angle of a fold from continuum sheet parameters.

    Parameters
    ----------
    kappa : float
        Bending rigidity (energy, J).
    H0 : float
        Spontaneous curvature (1/m).
    length, width : float or array
        Fold length ``L`` and width ``w`` (m).
    convention : {"review", "mean", "sum"}
        ``"review"``: Eq. 7 as printed, ``k = kappa L / (4 w)``, ``thetabar = H0 w``;
        ``"mean"`` (``H`` the mean curvature): ``k = kappa L / (4 w)``, ``thetabar =
        2 H0 w``; ``"sum"`` (``H`` the sum of principal curvatures): ``k = kappa L / w``,
        ``thetabar = H0 w``.

    Returns
    -------
    k, theta_bar

    Examples
    --------
    >>> continuum_fold_parameters(1e-3, 10.0, 0.02, 0.001)
    (0.005, 0.01)
    """
    L = np.asarray(length, dtype=float)
    w = np.asarray(width, dtype=float)
    if (w <= 0).any() or (L <= 0).any():
        raise KinematicsError("fold length and width must be positive")
    if kappa < 0:
        raise KinematicsError(f"bending rigidity kappa={kappa!r} must be >= 0")
    if convention == "review":
        k, tb = kappa * L / (4 * w), H0 * w
    elif convention == "mean":
        k, tb = kappa * L / (4 * w), 2 * H0 * w
    elif convention == "sum":
        k, tb = kappa * L / w, H0 * w
    else:
        raise KinematicsError(f"convention {convention!r} is not one of review, mean, sum")
    k, tb = np.broadcast_arrays(k, tb)
    return (float(k), float(tb)) if k.ndim == 0 else (k, tb)


# -- positions ----------------------------------------------------------------------------------
def hinge_stencils(cp: CreasePattern) -> tuple[np.ndarray, np.ndarray]:
    """Four-vertex stencils ``(x0, x1, x2, x3)`` of every crease between two faces.

    ``x0 -> x1`` is the edge as stored, ``x2`` a vertex of the left face, ``x3`` of the right
    face (for polygons the vertex making the largest triangle with the edge in the flat
    state; a rigid planar face gives the same angle with any of its vertices).

    Returns
    -------
    stencils : (H, 4) int
    edges : (H,) int
        Edge index of each stencil.

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                    [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
    ...                    faces_vertices=[[0, 1, 2], [0, 2, 3]])
    >>> st, e = hinge_stencils(cp)
    >>> st.tolist(), e.tolist()
    ([[0, 2, 3, 1]], [4])
    """
    if cp.faces_vertices is None:
        raise KinematicsError("hinge_stencils needs faces_vertices")
    faces = cp.faces_vertices
    e = cp.edges_vertices
    pairs = hinge_faces(faces, e)
    hinge = np.flatnonzero((pairs >= 0).all(axis=1))
    x = cp.vertices_coords
    out = np.zeros((len(hinge), 4), dtype=np.int64)
    for row, h in enumerate(hinge.tolist()):
        a, b = int(e[h, 0]), int(e[h, 1])
        out[row, :2] = a, b
        for col, f in ((2, pairs[h, 0]), (3, pairs[h, 1])):
            cand = [v for v in faces[f] if v not in (a, b)]
            area = [np.linalg.norm(np.cross(x[b] - x[a], x[v] - x[a])) for v in cand]
            out[row, col] = cand[int(np.argmax(area))]
    return out, hinge


def _skew(v):
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


# map (m, a, b) -> (x0, x1, x2, x3): T is 9 x 12
_T = np.zeros((9, 12))
for _blk, _col in ((0, 1), (1, 2), (2, 3)):
    _T[3 * _blk:3 * _blk + 3, 0:3] = -np.eye(3)
    _T[3 * _blk:3 * _blk + 3, 3 * _col:3 * _col + 3] = np.eye(3)


def dihedral_angle_derivatives(vertices, stencils, *, hessian: bool = True):
    """Fold angles of hinges with their exact gradients and Hessians in the 12 coordinates.

    Parameters
    ----------
    vertices : (V, 3) float
    stencils : (H, 4) int
        From :func:`hinge_stencils`.
    hessian : bool

    Returns
    -------
    theta : (H,) float
        Valley positive, in ``(-pi, pi]``.
    grad : (H, 12) float
        Derivatives with respect to ``(x0, x1, x2, x3)`` flattened.
    hess : (H, 12, 12) float
        Only when ``hessian``.

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0.5, 0, 1], [0.5, -1, 0]])
    >>> th, g, h = dihedral_angle_derivatives(x, np.array([[0, 1, 2, 3]]))
    >>> round(float(np.degrees(th[0])), 9)
    90.0
    """
    x = np.asarray(vertices, dtype=float)
    st = np.asarray(stencils, dtype=np.int64).reshape(-1, 4)
    x0, x1, x2, x3 = (x[st[:, i]] for i in range(4))
    m, a, b = x1 - x0, x2 - x0, x3 - x0
    ell = np.linalg.norm(m, axis=1)
    if (ell <= 0).any():
        raise KinematicsError(f"hinge {int(np.flatnonzero(ell <= 0)[0])}: zero-length edge")
    det = np.einsum("ij,ij->i", m, np.cross(a, b))
    p, q = np.einsum("ij,ij->i", m, a), np.einsum("ij,ij->i", m, b)
    s, t = ell**2, np.einsum("ij,ij->i", a, b)
    y = ell * det
    z = p * q - s * t
    theta = np.arctan2(y, z)
    rho = y * y + z * z
    if (rho <= 0).any():
        raise KinematicsError(f"hinge {int(np.flatnonzero(rho <= 0)[0])}: degenerate triangle")
    n = len(st)
    # gradients in (m, a, b)
    gdet = np.concatenate([np.cross(a, b), np.cross(b, m), np.cross(m, a)], axis=1)
    gell = np.concatenate([m / ell[:, None], np.zeros((n, 6))], axis=1)
    gy = det[:, None] * gell + ell[:, None] * gdet
    gz = np.concatenate([q[:, None] * a + p[:, None] * b - 2 * t[:, None] * m,
                         q[:, None] * m - s[:, None] * b,
                         p[:, None] * m - s[:, None] * a], axis=1)
    gth9 = (z[:, None] * gy - y[:, None] * gz) / rho[:, None]
    grad = gth9 @ _T
    if not hessian:
        return theta, grad
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    hdet = np.zeros((n, 9, 9))
    hdet[:, 0:3, 3:6] = -_skew(b)
    hdet[:, 0:3, 6:9] = _skew(a)
    hdet[:, 3:6, 6:9] = -_skew(m)
    hdet = hdet + hdet.transpose(0, 2, 1)
    hell = np.zeros((n, 9, 9))
    mh = m / ell[:, None]
    hell[:, 0:3, 0:3] = (eye - np.einsum("ki,kj->kij", mh, mh)) / ell[:, None, None]
    hy = (det[:, None, None] * hell + np.einsum("ki,kj->kij", gell, gdet)
          + np.einsum("ki,kj->kij", gdet, gell) + ell[:, None, None] * hdet)
    hz = np.zeros((n, 9, 9))
    outer = lambda u, v: np.einsum("ki,kj->kij", u, v)  # noqa: E731
    hz[:, 0:3, 0:3] = outer(a, b) + outer(b, a) - 2 * t[:, None, None] * eye
    hz[:, 0:3, 3:6] = q[:, None, None] * eye + outer(b, m) - 2 * outer(m, b)
    hz[:, 0:3, 6:9] = p[:, None, None] * eye + outer(a, m) - 2 * outer(m, a)
    hz[:, 3:6, 6:9] = outer(m, m) - s[:, None, None] * eye
    hz[:, 3:6, 0:3] = hz[:, 0:3, 3:6].transpose(0, 2, 1)
    hz[:, 6:9, 0:3] = hz[:, 0:3, 6:9].transpose(0, 2, 1)
    hz[:, 6:9, 3:6] = hz[:, 3:6, 6:9].transpose(0, 2, 1)
    u = z[:, None] * gy - y[:, None] * gz
    v = 2 * (y[:, None] * gy + z[:, None] * gz)
    h9 = (z[:, None, None] * hy - y[:, None, None] * hz) / rho[:, None, None]
    uv = outer(u, v)
    h9 = h9 - 0.5 * (uv + uv.transpose(0, 2, 1)) / (rho**2)[:, None, None]
    # the antisymmetric part gz gy^T - gy gz^T cancels on symmetrisation
    hess = _T.T @ h9 @ _T
    return theta, grad, hess


def position_energy(vertices, stencils, k, theta_bar, *, hessian: bool = True):
    """Fold energy of a sheet in vertex positions with its gradient and sparse Hessian.

    Parameters
    ----------
    vertices : (V, 3) float
    stencils : (H, 4) int
        :func:`hinge_stencils`.
    k, theta_bar : (H,) float or scalar
        Stiffness and rest angle of each hinge.
    hessian : bool

    Returns
    -------
    energy : float
    gradient : (3V,) float
        Ordered ``x0, y0, z0, x1, ...``.
    hessian : (3V, 3V) scipy.sparse.csr_matrix
        Only when ``hessian``.

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0.5, 0, 1], [0.5, -1, 0]])
    >>> e, g, h = position_energy(x, np.array([[0, 1, 2, 3]]), 2.0, 0.0)
    >>> round(e, 9), g.shape, h.shape
    (2.4674011, (12,), (12, 12))
    """
    x = np.asarray(vertices, dtype=float)
    st = np.asarray(stencils, dtype=np.int64).reshape(-1, 4)
    nh = len(st)
    kk = np.broadcast_to(np.asarray(k, dtype=float), (nh,))
    tb = np.broadcast_to(np.asarray(theta_bar, dtype=float), (nh,))
    if hessian:
        th, g, hth = dihedral_angle_derivatives(x, st, hessian=True)
    else:
        th, g = dihedral_angle_derivatives(x, st, hessian=False)
    d = th - tb
    energy = float(0.5 * np.sum(kk * d * d))
    dof = (3 * st[:, :, None] + np.arange(3)[None, None, :]).reshape(nh, 12)
    grad = np.zeros(3 * len(x))
    np.add.at(grad, dof, (kk * d)[:, None] * g)
    if not hessian:
        return energy, grad
    hloc = kk[:, None, None] * (np.einsum("ki,kj->kij", g, g) + d[:, None, None] * hth)
    rows = np.repeat(dof, 12, axis=1).ravel()
    cols = np.tile(dof, (1, 12)).ravel()
    hmat = scipy.sparse.coo_matrix((hloc.ravel(), (rows, cols)),
                                   shape=(3 * len(x), 3 * len(x))).tocsr()
    return energy, grad, hmat


# -- branch selection ---------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class BranchSelection:
    """Which branches a fold energy decreases along at the flat state.

    Attributes
    ----------
    gradient : (E,) float
        ``-k thetabar``.
    slopes : (B,) float
        ``g . t_b`` for unit tangents (the directional derivative along ``+t_b``).
    directions : (B,) int
        ``-1``/``+1``: the energy decreases along ``-t_b``/``+t_b``; 0: perpendicular
        (no first-order decrease).
    selected : tuple of int
        Branches along which the energy decreases.
    unique : bool
        Exactly one branch is selected (Tachi & Hull's condition holds).
    """

    gradient: np.ndarray
    slopes: np.ndarray
    directions: np.ndarray
    selected: tuple
    unique: bool


def select_branch(tangents, k, theta_bar, *, rtol: float = RANK_RTOL) -> BranchSelection:
    """Branch selection by the flat-state energy gradient (Tachi & Hull's perpendicularity).

    Parameters
    ----------
    tangents : (B, E) float
        Branch tangents at the flat state (any scale; NaN entries count as 0), e.g.
        :func:`origami.kinematics.vertex.degree4_branches` or the flat-branch solvers.
    k, theta_bar : (E,) float or scalar
    rtol : float
        A branch counts as perpendicular when ``|g . t| <= rtol |g| |t|``.

    Returns
    -------
    BranchSelection

    Examples
    --------
    Rest angles proportional to branch 0's tangent of a flat-foldable vertex, with equal
    stiffness: the gradient is perpendicular to branch 1, so only branch 0 is selected.

    >>> from origami.kinematics.vertex import degree4_branches
    >>> br = degree4_branches(np.radians([60, 100, 120, 80]))
    >>> sel = select_branch([b.tangent for b in br], 1.0, 0.5 * br[0].tangent)
    >>> sel.selected, sel.directions.tolist(), sel.unique
    ((0,), [1, 0], True)
    """
    t = np.nan_to_num(np.atleast_2d(np.asarray(tangents, dtype=float)))
    ne = t.shape[1]
    kk = np.broadcast_to(np.asarray(k, dtype=float), (ne,))
    tb = np.broadcast_to(np.nan_to_num(np.asarray(theta_bar, dtype=float)), (ne,))
    g = -kk * tb
    norms = np.linalg.norm(t, axis=1)
    if (norms == 0).any():
        raise KinematicsError(f"tangent {int(np.flatnonzero(norms == 0)[0])} is zero")
    slopes = t @ g / norms
    gn = np.linalg.norm(g)
    directions = np.where(np.abs(slopes) <= rtol * gn, 0, np.where(slopes < 0, 1, -1))
    selected = tuple(int(i) for i in np.flatnonzero(directions != 0))
    return BranchSelection(g, slopes, directions.astype(np.int64), selected,
                           len(selected) == 1)


def branch_energy_minimum(path, k, theta_bar, bounds, *, xatol: float = 1e-10, energy=None):
    """Minimum of the fold energy along a branch parametrisation ``s -> theta(s)``.

    Parameters
    ----------
    path : callable
        ``path(s) -> (E,)`` fold angles on the branch (e.g. ``lambda s:
        degree4_fold_angles(sectors, s, branch=0)``); NaN entries are skipped.
    k, theta_bar : (E,) float or scalar
    bounds : (float, float)
        Parameter interval searched (bounded Brent).
    xatol : float
    energy : callable, optional
        ``energy(theta, k, theta_bar) -> float``; default :func:`fold_energy` (the quadratic
        spring).  Pass another law, e.g. MuJoCo's ``k (1 - cos)``, to minimise that instead.

    Returns
    -------
    s : float
    theta : (E,) float
    energy : float

    Examples
    --------
    >>> from origami.kinematics.vertex import degree4_fold_angles
    >>> s = np.radians([60, 100, 120, 80])
    >>> target = degree4_fold_angles(s, 1.0, branch=0)
    >>> t, th, e = branch_energy_minimum(lambda u: degree4_fold_angles(s, u, branch=0),
    ...                                  1.0, target, (0.0, 3.0))
    >>> round(t, 6), e < 1e-16
    (1.0, True)
    """
    law = fold_energy if energy is None else energy
    lo, hi = map(float, bounds)
    if not lo < hi:
        raise KinematicsError(f"bounds {bounds!r} must be increasing")

    def f(s):
        th = np.asarray(path(s), dtype=float)
        if np.isnan(th).all():
            return np.inf
        return law(th, k, theta_bar)

    res = scipy.optimize.minimize_scalar(f, bounds=(lo, hi), method="bounded",
                                         options={"xatol": xatol})
    th = np.asarray(path(res.x), dtype=float)
    return float(res.x), th, float(law(th, k, theta_bar))
