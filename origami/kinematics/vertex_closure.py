"""The closure condition of a single vertex: products, residuals, Jacobians and solves.

Conventions
-----------
A vertex of degree ``N`` has creases ``0 .. N-1`` in counter-clockwise order (seen from +z,
the top side of the sheet) and sector angles ``sector_angles[i]`` between crease ``i`` and
crease ``i + 1`` (mod N).  ``fold_angles[i]`` is the fold angle of crease ``i`` in radians,
valley positive (FOLD; ``pi`` minus the dihedral angle between the two faces' top sides, see
:mod:`origami.pattern.geometry`).  In the flat state crease ``i`` points along
``(cos phi_i, sin phi_i, 0)`` with ``phi_0 = 0`` and ``phi_i = sum_{j<i} sector_angles[j]``.

The closure condition (Santangelo's review, Eq. 3, with creases numbered from 1 there) is

    R(theta_1, x) R(alpha_N1, z) R(theta_N, x) ... R(theta_2, x) R(alpha_12, z) = 1,

with ``R(phi, n)`` the right-handed rotation by ``phi`` about ``n``.  Its frame form is

    R(alpha_12, z) R(theta_2, x) R(alpha_23, z) ... R(alpha_N1, z) R(theta_1, x) = 1:

start in the frame of face (1, 2) with crease 1 on +x; ``R(alpha_12, z)`` turns to crease 2
and ``R(theta_2, x)`` crosses it into face (2, 3); after the last crease the frame must be
the original one.  With valley folds positive the rotation about each crease is
``+theta`` (a valley lifts the next face towards +z).  The two products are conjugate
(``P_review = S M^{-1} S`` with ``S = diag(1, -1, 1)``), so they vanish together; the
tests check both against folded 3D vertices built by :mod:`origami.kinematics.positions`.

Closure and the 3D geometry are the same thing: :func:`crease_directions` builds the
folded creases by the frame composition, and the tests fold
:func:`vertex_pattern` sheets with :mod:`origami.kinematics.positions`, measure their fold
angles with :mod:`origami.pattern.geometry` and find closure residuals below ``1e-12``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from origami.errors import KinematicsError
from origami.kinematics.linalg import rot_x, rot_z
from origami.pattern.model import CreasePattern
from origami.tolerances import CLOSURE_SOLVE_ATOL, GEOMETRY_RTOL, LSTSQ_RCOND

__all__ = [
    "TWO_PI",
    "check_folds",
    "check_sectors",
    "closure_jacobian",
    "closure_product",
    "closure_residual",
    "crease_directions",
    "flat_tangent_cone",
    "frame_product",
    "is_flat_foldable",
    "solve_closure",
    "vertex_pattern",
]


TWO_PI = 2.0 * np.pi


def check_sectors(sector_angles, *, developable=False, atol=GEOMETRY_RTOL):
    s = np.array(sector_angles, dtype=float).reshape(-1)
    if len(s) < 3:
        raise KinematicsError(f"a vertex needs at least 3 sector angles, got {len(s)}")
    for i, a in enumerate(s.tolist()):
        if not np.isfinite(a) or a <= 0 or a >= TWO_PI:
            raise KinematicsError(f"sector angle {i}: {a!r} rad is not in (0, 2 pi)")
    if developable and abs(s.sum() - TWO_PI) > atol:
        raise KinematicsError(
            f"sector angles sum to {s.sum():.12g} rad, not 2 pi: the vertex is not developable "
            "(it has no flat state)"
        )
    return s


def check_folds(fold_angles, n):
    t = np.array(fold_angles, dtype=float)
    if t.shape[-1:] != (n,):
        raise KinematicsError(f"fold_angles must have last dimension {n}, got shape {t.shape}")
    if not np.isfinite(t).all():
        raise KinematicsError("fold_angles contain NaN or infinity")
    return t


def _review_factors(s, t):
    """Factors of the review's product, left to right, and the index of each crease."""
    n = len(s)
    factors = [rot_x(t[..., 0])]
    crease_pos = {0: 0}
    for k in range(n - 1, 0, -1):  # alpha_{k, k+1} then theta_k (0-based creases)
        factors.append(rot_z(s[k]) * np.ones(t.shape[:-1] + (1, 1)))
        crease_pos[k] = len(factors)
        factors.append(rot_x(t[..., k]))
    factors.append(rot_z(s[0]) * np.ones(t.shape[:-1] + (1, 1)))
    return factors, crease_pos


def closure_product(sector_angles, fold_angles) -> np.ndarray:
    """The review's closure product ``R(t1,x) R(a_N1,z) ... R(t2,x) R(a_12,z)``.

    Parameters
    ----------
    sector_angles : (N,) float
        ``sector_angles[i]`` between crease ``i`` and ``i + 1`` (radians).
    fold_angles : (..., N) float
        Fold angles (radians, valley positive); leading dimensions are batched.

    Returns
    -------
    (..., 3, 3) float
        The identity exactly when the folded vertex closes.

    Examples
    --------
    The flat state of a developable vertex closes; a single fold does not:

    >>> s = np.radians([80, 100, 90, 90])
    >>> bool(np.allclose(closure_product(s, np.zeros(4)), np.eye(3)))
    True
    >>> bool(np.allclose(closure_product(s, [0.3, 0, 0, 0]), np.eye(3)))
    False
    """
    s = check_sectors(sector_angles)
    t = check_folds(fold_angles, len(s))
    factors, _ = _review_factors(s, t)
    out = factors[0]
    for f in factors[1:]:
        out = out @ f
    return out


def frame_product(sector_angles, fold_angles) -> np.ndarray:
    """The frame form ``R(a_12,z) R(t2,x) ... R(a_N1,z) R(t1,x)`` (see module notes).

    Parameters
    ----------
    sector_angles : (N,) float
    fold_angles : (..., N) float

    Returns
    -------
    (..., 3, 3) float
        The identity exactly when :func:`closure_product` is.

    Examples
    --------
    >>> s = np.radians([90, 90, 90, 90])
    >>> bool(np.allclose(frame_product(s, [0, np.pi / 3, 0, np.pi / 3]), np.eye(3)))
    True
    """
    s = check_sectors(sector_angles)
    t = check_folds(fold_angles, len(s))
    out = np.broadcast_to(np.eye(3), t.shape[:-1] + (3, 3)).copy()
    n = len(s)
    for k in range(1, n + 1):
        out = out @ rot_z(s[k - 1]) @ rot_x(t[..., k % n])
    return out


def closure_residual(sector_angles, fold_angles):
    """Frobenius norm ``|P - 1|`` of the closure product (about ``sqrt(2)`` times its angle).

    Parameters
    ----------
    sector_angles : (N,) float
    fold_angles : (..., N) float

    Returns
    -------
    float or (...,) float

    Examples
    --------
    >>> float(closure_residual(np.radians([90, 90, 90, 90]), [0, np.pi, 0, np.pi])) < 1e-12
    True
    """
    p = closure_product(sector_angles, fold_angles)
    r = np.linalg.norm(p - np.eye(3), axis=(-2, -1))
    return float(r) if np.ndim(r) == 0 else r


def closure_jacobian(sector_angles, fold_angles) -> np.ndarray:
    """Derivative of the closure rotation vector with respect to the fold angles.

    Column ``k`` is the (spatial) axis of crease ``k`` in the frame of the product,
    ``dP = [J dtheta]_x P``; at a closed configuration (``P = 1``) it is the exact
    Jacobian of the rotation vector ``log P``.

    Parameters
    ----------
    sector_angles : (N,) float
    fold_angles : (N,) float

    Returns
    -------
    (3, N) float

    Examples
    --------
    At the flat state every crease axis lies in the plane (rank 2):

    >>> j = closure_jacobian(np.radians([90, 90, 90, 90]), np.zeros(4))
    >>> (j.round(12) + 0.0).tolist()
    [[1.0, 0.0, -1.0, 0.0], [0.0, -1.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0]]
    """
    s = check_sectors(sector_angles)
    t = check_folds(fold_angles, len(s)).reshape(-1)
    factors, pos = _review_factors(s, t)
    left = [np.eye(3)]
    for f in factors[:-1]:
        left.append(left[-1] @ f)
    out = np.zeros((3, len(s)))
    for k, j in pos.items():
        out[:, k] = left[j][:, 0]
    return out


def crease_directions(sector_angles, fold_angles) -> np.ndarray:
    """Unit crease directions of the folded vertex, in the frame of face (0, 1).

    Crease 0 lies on +x and face (0, 1) in the xy-plane (its top side towards +z).

    Parameters
    ----------
    sector_angles : (N,) float
    fold_angles : (N,) float

    Returns
    -------
    (N, 3) float

    Examples
    --------
    >>> c = crease_directions(np.radians([90, 90, 90, 90]), np.radians([0, 90, 0, 90]))
    >>> (c.round(12) + 0.0).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]
    """
    s = check_sectors(sector_angles)
    t = check_folds(fold_angles, len(s)).reshape(-1)
    g = np.eye(3)
    out = [g[:, 0].copy()]
    for k in range(1, len(s)):
        g = g @ rot_z(s[k - 1]) @ rot_x(t[k])
        out.append(g[:, 0].copy())
    return np.array(out)


def is_flat_foldable(sector_angles, *, atol: float = GEOMETRY_RTOL) -> bool:
    """Kawasaki's condition: even degree, alternating sector angles each summing to ``pi``.

    Examples
    --------
    >>> is_flat_foldable(np.radians([60, 100, 120, 80]))
    True
    >>> is_flat_foldable(np.radians([60, 110, 110, 80]))
    False
    """
    s = check_sectors(sector_angles)
    if len(s) % 2:
        return False
    return bool(abs(s[0::2].sum() - np.pi) <= atol and abs(s[1::2].sum() - np.pi) <= atol)


def vertex_pattern(sector_angles, *, radius: float = 1.0, assignment: str = "U") -> CreasePattern:
    """A flat single-vertex pattern: the vertex at the origin, one crease per sector boundary.

    Vertex 0 is the centre, vertex ``1 + i`` the end of crease ``i`` (at distance
    ``radius``); edge ``i`` is crease ``i`` (directed outwards, ``0 -> 1 + i``), then come
    the boundary edges.  Sectors smaller than ``2 pi / 3`` are triangles, larger ones get
    extra boundary vertices so every face is a polygon with angles below ``pi`` except at
    the centre.

    Parameters
    ----------
    sector_angles : (N,) float
        Must sum to at most ``2 pi`` (equality for a developable vertex; a smaller sum leaves
        a gap, i.e. a cone with positive curvature once closed, which is not representable
        flat and raises).
    radius : float
    assignment : str
        Assignment letter of the creases.

    Returns
    -------
    CreasePattern

    Examples
    --------
    >>> cp = vertex_pattern(np.radians([90, 90, 90, 90]))
    >>> cp.num_vertices, cp.num_edges, cp.num_faces
    (5, 8, 4)
    """
    s = check_sectors(sector_angles, developable=True)
    n = len(s)
    phi = np.concatenate([[0.0], np.cumsum(s)[:-1]])
    verts = [[0.0, 0.0]] + [[radius * np.cos(p), radius * np.sin(p)] for p in phi]
    edges = [[0, 1 + i] for i in range(n)]
    assign = [assignment] * n
    faces = []
    for i in range(n):
        extra = int(np.ceil(s[i] / (TWO_PI / 3))) - 1
        ring = [1 + i]
        for k in range(1, extra + 1):
            a = phi[i] + s[i] * k / (extra + 1)
            verts.append([radius * np.cos(a), radius * np.sin(a)])
            ring.append(len(verts) - 1)
        ring.append(1 + (i + 1) % n)
        for a, b in zip(ring[:-1], ring[1:], strict=True):
            edges.append([a, b])
            assign.append("B")
        faces.append([0, *ring])
    return CreasePattern(verts, edges, assign, faces_vertices=faces)


# -- Newton on closure -----------------------------------------------------------------------
def _rotvec(p):
    return Rotation.from_matrix(p).as_rotvec()


def solve_closure(sector_angles, guess, *, fixed=(), tol: float = CLOSURE_SOLVE_ATOL,
                  maxiter: int = 50):
    """Newton (minimum-norm Gauss-Newton) projection of fold angles onto the closure manifold.

    Parameters
    ----------
    sector_angles : (N,) float
    guess : (N,) float
        Starting fold angles (radians).
    fixed : sequence of int
        Creases whose fold angles are held at their ``guess`` values.
    tol : float
        Convergence tolerance on the closure rotation angle (radians).
    maxiter : int

    Returns
    -------
    (N,) float
        Closed fold angles.

    Raises
    ------
    KinematicsError
        When Newton does not converge (e.g. no configuration with these fixed angles).

    Examples
    --------
    >>> s = np.radians([80, 100, 100, 80])
    >>> t = solve_closure(s, [0.5, -0.45, 0.45, 0.45], fixed=[0])
    >>> bool(closure_residual(s, t) < 1e-12)
    True
    """
    s = check_sectors(sector_angles)
    t = check_folds(guess, len(s)).astype(float).copy()
    free = np.setdiff1d(np.arange(len(s)), np.asarray(fixed, dtype=np.int64))
    if len(free) == 0:
        raise KinematicsError("solve_closure: every crease is fixed, nothing to solve for")
    r = _rotvec(closure_product(s, t))
    for _ in range(maxiter):
        if np.linalg.norm(r) <= tol:
            return t
        j = closure_jacobian(s, t)[:, free]
        step = np.linalg.lstsq(j, -r, rcond=LSTSQ_RCOND)[0]
        t[free] += step
        r_new = _rotvec(closure_product(s, t))
        if not np.isfinite(r_new).all():
            break
        r = r_new
    if np.linalg.norm(r) <= tol * 10:
        return t
    raise KinematicsError(
        f"closure Newton did not converge (residual {np.linalg.norm(r):.3g} rad after {maxiter}"
        f" iterations) with creases {list(map(int, np.setdiff1d(np.arange(len(s)), free)))}"
        " fixed: no configuration nearby"
    )


# -- flat-state tangent cone -----------------------------------------------------------------
def flat_tangent_cone(sector_angles):
    """First- and second-order constraints on fold-angle velocities at the flat state.

    Parameters
    ----------
    sector_angles : (N,) float
        A developable vertex (sum ``2 pi``).

    Returns
    -------
    linear : (2, N) float
        ``linear @ v = 0``: the in-plane components of ``sum_i v_i c_i``.
    quadratic : (N, N) float
        Symmetric ``Q`` with ``v @ Q @ v = sum_{i<j} v_i v_j sin(phi_j - phi_i)``, the
        out-of-plane component of the second-order closure, which must vanish.

    Examples
    --------
    >>> lin, q = flat_tangent_cone(np.radians([90, 90, 90, 90]))
    >>> v = np.array([1.0, 1.0, 1.0, 1.0])   # all valleys: first order only
    >>> bool(np.allclose(lin @ v, [0, 0])), float(v @ q @ v)
    (True, 2.0)
    """
    s = check_sectors(sector_angles, developable=True)
    phi = np.concatenate([[0.0], np.cumsum(s)[:-1]])
    lin = np.vstack([np.cos(phi), np.sin(phi)])
    d = np.sin(phi[None, :] - phi[:, None])  # sin(phi_j - phi_i)
    q = np.triu(d, 1)
    return lin, 0.5 * (q + q.T)
