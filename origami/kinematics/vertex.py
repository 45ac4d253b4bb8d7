"""Single vertices: the closure product, configuration spaces and degree-4 branches.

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

Degree-4 branches
-----------------
At the flat state of a developable vertex (sector angles summing to ``2 pi``) the
first-order constraint ``sum_i theta_i c_i = 0`` leaves an ``N - 2`` dimensional space and
the second-order condition ``sum_{i<j} theta_i theta_j sin(phi_j - phi_i) = 0`` cuts the
tangent cone (dimension ``N - 3``).  For ``N = 4`` the cone is two lines: the two rigid
folding branches through the flat state.  On each branch one crease folds opposite to the
other three (the *minority* crease; none on the straight-line branch of a vertex with two
collinear creases).  Branch ``p`` (0 or 1) is the one on which the opposite creases ``p``
and ``p + 2`` fold in opposite directions (the other pair folds alike); this label is
always defined and the two branches always get different labels
(:func:`degree4_branches`).  Numerically, the two minority creases bound the sector ``k``
minimising ``s_k - s_{k+2}`` (for flat-foldable vertices the smallest sector, as the
big-little-big lemma requires).  Beyond the flat state a branch is followed continuously;
fold angles are reported unwrapped in ``(-2 pi, 2 pi]``.

Closure and the 3D geometry are the same thing: :func:`crease_directions` builds the
folded creases by the frame composition, and the tests fold
:func:`vertex_pattern` sheets with :mod:`origami.kinematics.positions`, measure their fold
angles with :mod:`origami.pattern.geometry` and find closure residuals below ``1e-12``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation

from origami.errors import KinematicsError
from origami.kinematics.linalg import rot_x, rot_z
from origami.kinematics.rank import single_blas_thread
from origami.pattern.model import CreasePattern
from origami.tolerances import DEGENERACY_RTOL, GEOMETRY_RTOL, LSTSQ_RCOND, RANK_RTOL

__all__ = [
    "Degree4Branch",
    "VertexConfigurationSpace",
    "closure_jacobian",
    "closure_product",
    "closure_residual",
    "crease_directions",
    "degree4_branches",
    "degree4_fold_angles",
    "flat_tangent_cone",
    "frame_product",
    "is_flat_foldable",
    "solve_closure",
    "vertex_configuration_space",
    "vertex_pattern",
]

TWO_PI = 2.0 * np.pi



def _check_sectors(sector_angles, *, developable=False, atol=GEOMETRY_RTOL):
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


def _check_folds(fold_angles, n):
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
    s = _check_sectors(sector_angles)
    t = _check_folds(fold_angles, len(s))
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
    s = _check_sectors(sector_angles)
    t = _check_folds(fold_angles, len(s))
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
    s = _check_sectors(sector_angles)
    t = _check_folds(fold_angles, len(s)).reshape(-1)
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
    s = _check_sectors(sector_angles)
    t = _check_folds(fold_angles, len(s)).reshape(-1)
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
    s = _check_sectors(sector_angles)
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
    s = _check_sectors(sector_angles, developable=True)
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


def solve_closure(sector_angles, guess, *, fixed=(), tol: float = 1e-13, maxiter: int = 50):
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
    s = _check_sectors(sector_angles)
    t = _check_folds(guess, len(s)).astype(float).copy()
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
    s = _check_sectors(sector_angles, developable=True)
    phi = np.concatenate([[0.0], np.cumsum(s)[:-1]])
    lin = np.vstack([np.cos(phi), np.sin(phi)])
    d = np.sin(phi[None, :] - phi[:, None])  # sin(phi_j - phi_i)
    q = np.triu(d, 1)
    return lin, 0.5 * (q + q.T)


@dataclasses.dataclass(frozen=True)
class Degree4Branch:
    """A rigid folding branch of a degree-4 vertex through the flat state.

    Attributes
    ----------
    label : int
        0 or 1: on branch ``p`` the opposite creases ``p`` and ``p + 2`` fold in opposite
        directions (their tangent product is the smaller of the two opposite-pair
        products); the creases of the other pair fold the same way.
    minority : int or None
        The crease folding opposite to the other three (Maekawa-like 3-1 pattern), None
        when the tangent has zero entries (e.g. the straight-line branch of a vertex with
        two collinear creases, on which only those two fold).
    tangent : (4,) float
        Unit tangent at the flat state, oriented with more valleys (positive entries) than
        mountains; the opposite ray is the same branch (the sheet flipped over).
    """

    label: int
    minority: int | None
    tangent: np.ndarray


def degree4_branches(sector_angles, *, atol: float = GEOMETRY_RTOL) -> tuple[Degree4Branch, ...]:
    """The two branches through the flat state of a developable degree-4 vertex.

    Solves the second-order closure at the flat state (:func:`flat_tangent_cone`): in the
    2D space of first-order motions the quadratic form is indefinite and vanishes on two
    lines.

    Parameters
    ----------
    sector_angles : (4,) float
    atol : float
        Tolerance for the developability check.

    Returns
    -------
    tuple of Degree4Branch
        ``(branch 0, branch 1)``.

    Examples
    --------
    A Miura-ori vertex (sectors 60, 60, 120, 120 degrees; creases 1 and 3 collinear):
    branch 0 is the straight fold along creases 1 and 3, branch 1 the Miura mode with
    minority crease 1.

    >>> br = degree4_branches(np.radians([60, 60, 120, 120]))
    >>> [(b.label, b.minority) for b in br]
    [(0, None), (1, 1)]
    >>> (br[1].tangent / abs(br[1].tangent).max()).round(6).tolist()
    [1.0, -0.5, 1.0, 0.5]
    """
    s = _check_sectors(sector_angles, developable=True, atol=atol)
    if len(s) != 4:
        raise KinematicsError(f"degree4_branches needs 4 sector angles, got {len(s)}")
    if (s >= np.pi).any():
        i = int(np.flatnonzero(s >= np.pi)[0])
        raise KinematicsError(f"sector angle {i} is >= pi: such a degree-4 vertex has no "
                              "two-branch flat state")
    lin, q = flat_tangent_cone(s)
    basis = np.linalg.svd(lin)[2][2:].T  # (4, 2) orthonormal null space
    qr = basis.T @ q @ basis
    w, v = np.linalg.eigh(qr)
    if not (w[0] < 0 < w[1]):
        raise KinematicsError(
            f"the second-order form at the flat state is not indefinite (eigenvalues {w}); "
            "the vertex has no two distinct branches"
        )
    out = []
    for sgn in (1.0, -1.0):
        u = v[:, 0] * np.sqrt(w[1]) + sgn * v[:, 1] * np.sqrt(-w[0])
        tan = basis @ u
        tan /= np.linalg.norm(tan)
        tan = np.where(np.abs(tan) < DEGENERACY_RTOL, 0.0, tan)
        signs = np.sign(tan)
        if signs.sum() < 0:
            tan, signs = -tan, -signs
        label = 0 if tan[0] * tan[2] < tan[1] * tan[3] else 1
        minority = int(np.flatnonzero(signs < 0)[0]) if (
            (signs > 0).sum() == 3 and (signs < 0).sum() == 1) else None
        out.append(Degree4Branch(label, minority, tan + 0.0))
    out.sort(key=lambda b: b.label)
    if out[0].label == out[1].label:
        raise KinematicsError(
            f"both branches fold the same opposite pair oppositely (tangents "
            f"{out[0].tangent}, {out[1].tangent}): degenerate vertex"
        )
    return tuple(out)


def _branch(sector_angles, branch):
    brs = degree4_branches(sector_angles)
    if branch is None:
        raise KinematicsError(
            "degree-4 vertex: choose a branch: branch=0 (creases 0 and 2 fold oppositely) "
            "or branch=1 (creases 1 and 3 fold oppositely)"
        )
    for b in brs:
        if b.label == int(branch):
            return b
    raise KinematicsError(
        f"branch {branch!r} is not 0 or 1 (branch p: creases p and p + 2 fold oppositely)"
    )


# -- spherical four-bar closed form ----------------------------------------------------------
def _fourbar_candidates(s, t1):
    """Both closed-form configurations at driving angles t1 (crease 0 driven).

    Returns (K, 2, 4) fold angles in (-pi, pi] (NaN where no configuration exists) and a
    (K,) flag for degenerate points (creases 1 and 3 parallel).
    """
    t1 = np.asarray(t1, dtype=float).reshape(-1)
    k = len(t1)
    c1 = np.broadcast_to([1.0, 0.0, 0.0], (k, 3))
    c2 = np.broadcast_to([np.cos(s[0]), np.sin(s[0]), 0.0], (k, 3))
    c4 = np.column_stack([np.full(k, np.cos(s[3])), -np.sin(s[3]) * np.cos(t1),
                          np.sin(s[3]) * np.sin(t1)])
    g = np.einsum("ij,ij->i", c2, c4)
    den = 1.0 - g * g
    # near-parallel neighbours of the driving crease: the cone intersection is
    # ill-conditioned (error ~ eps / sqrt(den)); such points are solved by Newton instead
    degenerate = den < 1e-8
    den = np.where(degenerate, 1.0, den)
    p = (np.cos(s[1]) - g * np.cos(s[2])) / den
    q = (np.cos(s[2]) - g * np.cos(s[1])) / den
    r2 = 1.0 - (p * p + q * q + 2 * p * q * g)
    n = np.cross(c2, c4) / np.sqrt(den)[:, None]
    out = np.full((k, 2, 4), np.nan)
    # allow tiny negative r2 from rounding at dead points / flat states
    ok = (r2 > -DEGENERACY_RTOL) & ~degenerate
    r = np.sqrt(np.clip(r2, 0.0, None))
    for j, sgn in enumerate((1.0, -1.0)):
        c3 = p[:, None] * c2 + q[:, None] * c4 + (sgn * r)[:, None] * n
        cs = [c1, c2, c3, c4]
        normals = [np.cross(cs[i], cs[(i + 1) % 4]) / np.sin(s[i]) for i in range(4)]
        for i in range(4):
            nl, nr = normals[i], normals[i - 1]
            y = -np.einsum("ij,ij->i", np.cross(nl, nr), cs[i])
            x = np.einsum("ij,ij->i", nl, nr)
            out[:, j, i] = np.arctan2(y, x)
        out[:, j, 0] = np.arctan2(np.sin(t1), np.cos(t1))
    out[~ok] = np.nan
    return out, degenerate


def _track_fourbar(s, tangent, targets, h):
    """Follow a branch (crease 0 driven) through targets of one sign, starting flat."""
    targets = np.asarray(targets, dtype=float)
    res = np.full((len(targets), 4), np.nan)
    if len(targets) == 0:
        return res
    tmax = targets[np.argmax(np.abs(targets))]
    nstep = max(int(np.ceil(abs(tmax) / h)), 1)
    grid = np.unique(np.concatenate([np.linspace(0.0, tmax, nstep + 1), targets]))
    if tmax < 0:
        grid = grid[::-1]
    cands, degen = _fourbar_candidates(s, grid)
    values = {}
    prev_t, prev = 0.0, np.zeros(4)
    slope = tangent / tangent[0]
    for i in range(1, len(grid)):
        t = grid[i]
        if degen[i]:
            continue
        pred = prev + (t - prev_t) * slope
        c = cands[i]
        if np.isnan(c).any():
            break
        c = c + TWO_PI * np.round((pred - c) / TWO_PI)
        d = np.abs(c - pred).max(axis=1)
        best = c[int(np.argmin(d))]
        if t != prev_t:
            slope = (best - prev) / (t - prev_t)
        prev_t, prev = t, best
        values[t] = best
    done = prev_t
    for k, t in enumerate(targets):
        if t == 0:
            res[k] = 0.0
        elif t in values:
            res[k] = values[t]
        elif abs(t) <= abs(done):
            # a target at a degenerate point: Newton from the neighbouring tracked states
            near = min(values, key=lambda u: abs(u - t), default=None)
            if near is None:
                continue
            guess = values[near].copy()
            guess[0] = t
            try:
                res[k] = solve_closure(s, guess, fixed=[0], tol=1e-14)
            except KinematicsError:
                continue
    return res


#: Below this driving angle (radians) the four-bar is solved by the near-flat formula.
NEAR_FLAT_ANGLE = 0.05


def _near_flat_fourbar(s, tangent, t):
    """Fold angles near the flat state without cancellation (crease 0 driven by ``t``).

    With crease ``c_1`` on the x axis, ``c_2`` at angle ``s_0`` in the fixed face and
    ``c_4 = (cos s_3, -sin s_3 cos t, sin s_3 sin t)``, write the unknown crease as
    ``c_3 = cos s_1 c_2 + sin s_1 (cos psi e_1 + sin psi e_2)`` (``e_1`` the in-plane normal
    of ``c_2``, ``e_2 = z``; ``psi`` is the fold angle at ``c_2``).  ``c_3 . c_4 = cos s_2``
    reads ``A cos psi + B sin psi = C`` and, with ``u = tan(psi / 2)`` and
    ``tau = 1 - cos t = 2 sin^2(t/2)``, ``(A + C) u^2 - 2 B u + (C - A) = 0`` where, using
    ``s_0 + s_1 + s_2 + s_3 = 2 pi`` exactly,

        B = sin s_1 sin s_3 sin t,   C - A = -tau sin s_3 sin(s_0 + s_1),
        A + C = cos s_2 - cos(s_0 + s_3 - s_1) + tau sin s_3 sin(s_1 - s_0).

    Every coefficient is computed to full relative accuracy (the closed form of
    :func:`_fourbar_candidates` subtracts O(1) numbers to get O(t^2) ones, which is
    where it lost the root at ``t ~ 1e-8``).  The roots are taken in the stable form
    ``u_1 = q / (A + C)``, ``u_2 = (C - A) / q``, ``q = B + sign(B) sqrt(B^2 - (A + C)(C - A))``;
    the root whose ratio ``psi / t`` is nearest the branch tangent is the branch.  The
    opposite creases then follow from the exact invariants of a degree-4 vertex (spherical
    law of cosines in the triangles cut by a diagonal):
    ``sin^2(theta_0/2) sin s_3 sin s_0 = sin^2(theta_2/2) sin s_1 sin s_2`` and
    ``sin^2(theta_1/2) sin s_0 sin s_1 = sin^2(theta_3/2) sin s_2 sin s_3``, with the signs
    of the branch tangent (no fold angle but the driving one's changes sign on a half
    branch).  Returns (K, 4), NaN where the formula does not apply (``c_2``, ``c_4``
    nearly collinear or no real root).
    """
    s0, s1, s2, s3 = (float(v) for v in s)
    t = np.asarray(t, dtype=float)
    out = np.full((len(t), 4), np.nan)
    tau = 2.0 * np.sin(0.5 * t) ** 2
    b = np.sin(s1) * np.sin(s3) * np.sin(t)
    cma = -tau * np.sin(s3) * np.sin(s0 + s1)
    apc = np.cos(s2) - np.cos(s0 + s3 - s1) + tau * np.sin(s3) * np.sin(s1 - s0)
    disc = b * b - apc * cma
    ok = (np.abs(apc) > 1e-6) & (disc >= 0) & (t != 0)
    q = b + np.copysign(np.sqrt(np.clip(disc, 0.0, None)), b)
    with np.errstate(divide="ignore", invalid="ignore"):
        psi = 2.0 * np.arctan(np.stack([q / apc, cma / q], axis=1))
        ratio = psi / t[:, None]
    slope = tangent / tangent[0]
    pick = np.argmin(np.abs(ratio - slope[1]), axis=1)
    th1 = psi[np.arange(len(t)), pick]
    k02 = np.sqrt(np.sin(s3) * np.sin(s0) / (np.sin(s1) * np.sin(s2)))
    k13 = np.sqrt(np.sin(s0) * np.sin(s1) / (np.sin(s2) * np.sin(s3)))
    a2 = k02 * np.abs(np.sin(0.5 * t))
    a3 = k13 * np.abs(np.sin(0.5 * th1))
    ok &= np.isfinite(th1) & (a2 <= 1.0) & (a3 <= 1.0)
    sg = np.sign(t)
    out[:, 0] = t
    out[:, 1] = th1
    out[:, 2] = np.sign(slope[2]) * sg * 2.0 * np.arcsin(np.clip(a2, 0.0, 1.0))
    out[:, 3] = np.sign(slope[3]) * sg * 2.0 * np.arcsin(np.clip(a3, 0.0, 1.0))
    out[~ok] = np.nan
    return out


def _wrap_range(v):
    """Map angles to (-2 pi, 2 pi]."""
    return np.where(v <= -TWO_PI, v + 2 * TWO_PI, np.where(v > TWO_PI, v - 2 * TWO_PI, v))


@single_blas_thread
def degree4_fold_angles(sector_angles, driving_angle, driving_fold: int = 0, branch=None, *,
                        method: str = "auto", step: float | None = None):
    """The four fold angles of a developable degree-4 vertex on one branch through the flat state.

    Parameters
    ----------
    sector_angles : (4,) float
        Radians, ``sector_angles[i]`` between creases ``i`` and ``i + 1``; each in
        ``(0, pi)``, summing to ``2 pi``.
    driving_angle : float or (K,) float
        Fold angle(s) of the driving crease, in ``(-2 pi, 2 pi]``.
    driving_fold : int
        The driving crease.
    branch : {0, 1}
        The branch (see :func:`degree4_branches`): on branch ``p`` the opposite creases
        ``p`` and ``p + 2`` fold in opposite directions.
    method : {"auto", "tan", "fourbar", "newton"}
        ``"tan"``: flat-foldable vertices only; on each branch ``tan(theta_i / 2) =
        m_i tan(theta_d / 2)`` with constant multipliers (Huffman; Tachi & Hull 2017): with
        ``alpha, beta`` the sectors after the driving crease ``d`` (``theta_d`` driven), on
        the branch where creases ``d, d+2`` fold alike ``theta_{d+2} = theta_d``,
        ``theta_{d+3} = -theta_{d+1}``, ``tan(theta_{d+1}/2) = -cos((alpha+beta)/2) /
        cos((alpha-beta)/2) tan(theta_d/2)``; on the other ``theta_{d+2} = -theta_d``,
        ``theta_{d+3} = theta_{d+1}``, ``tan(theta_{d+1}/2) = sin((alpha+beta)/2) /
        sin((alpha-beta)/2) tan(theta_d/2)``; evaluated as ``2 atan2(m_i sin(theta_d/2),
        cos(theta_d/2))`` so the angles run continuously through ``+-pi``.
        ``"fourbar"``: the spherical four-bar solution (the driving angle fixes the two
        creases next to the driving one; the opposite crease lies on the intersection of
        two cones, two closed-form roots), followed continuously from the flat state.
        ``"newton"``: numerical continuation of the closure equations
        (:func:`solve_closure`).  ``"auto"`` is ``"tan"`` for
        flat-foldable vertices and ``"fourbar"`` otherwise.
    step : float, optional
        Continuation step (radians of the driving angle) of ``"fourbar"`` (default
        ``pi / 720``) and ``"newton"`` (default ``pi / 90``); it only decides which root is
        followed.  Below ``NEAR_FLAT_ANGLE`` (0.05 rad) of driving angle both methods use a
        cancellation-free form of the four-bar equation (relative accuracy ~1e-15 down to
        1e-12 rad and below, where the closure residual no longer sees the solution).

    Returns
    -------
    (4,) or (K, 4) float
        Fold angles (radians, valley positive), unwrapped continuously from the flat state
        and reported in ``(-2 pi, 2 pi]``.  NaN where the branch does not reach the driving
        angle: at a dead point of the linkage (the closure Jacobian restricted to the three
        other creases is singular; the two roots of the four-bar coincide there) the
        driving crease reaches its extreme value and the configuration turns back onto the
        other root, so larger driving angles do not exist on this branch.

    Notes
    -----
    Angles beyond ``+-pi``: at ``|theta| = pi`` two faces lie on each other (for a
    flat-foldable vertex all four creases reach ``+-pi`` together: the flat-folded state);
    beyond, faces pass through each other, so a physical sheet stops there.  At
    ``|theta_d| = 2 pi`` a flat-foldable vertex is back to the flat state geometrically
    (every angle a multiple of ``2 pi``); with self-intersection allowed the two branches
    form one closed curve on the torus of fold angles.

    Examples
    --------
    A flat-foldable vertex, both branches, driving crease 0 at 60 degrees:

    >>> s = np.radians([60, 100, 120, 80])
    >>> a = degree4_fold_angles(s, np.radians(60), branch=1)
    >>> b = degree4_fold_angles(s, np.radians(60), branch=1, method="fourbar")
    >>> bool(np.allclose(a, b, atol=1e-10)), bool(closure_residual(s, a) < 1e-12)
    (True, True)
    """
    s = _check_sectors(sector_angles, developable=True)
    if len(s) != 4:
        raise KinematicsError(f"degree4_fold_angles needs 4 sector angles, got {len(s)}")
    if not 0 <= int(driving_fold) < 4:
        raise KinematicsError(f"driving_fold {driving_fold!r} is not a crease index 0..3")
    d = int(driving_fold)
    scalar = np.ndim(driving_angle) == 0
    t = np.array(driving_angle, dtype=float).reshape(-1)
    if not np.isfinite(t).all():
        raise KinematicsError("driving_angle contains NaN or infinity")
    if (t <= -TWO_PI).any() or (t > TWO_PI).any():
        raise KinematicsError("driving_angle must lie in (-2 pi, 2 pi]")
    b = _branch(s, branch)
    sr = np.roll(s, -d)
    tan = np.roll(b.tangent, -d)
    if abs(tan[0]) < DEGENERACY_RTOL:
        raise KinematicsError(
            f"crease {d} does not move to first order on branch {b.label}; drive another crease"
        )
    if method == "auto":
        method = "tan" if is_flat_foldable(s) else "fourbar"
    if method == "tan":
        if not is_flat_foldable(s):
            raise KinematicsError("method 'tan' needs a flat-foldable vertex (Kawasaki)")
        m = _flat_foldable_multipliers(sr, (b.label - d) % 2)
        half = 0.5 * t[:, None]
        m = np.where(np.abs(m) < DEGENERACY_RTOL, 0.0, m)  # collinear creases: a straight-line fold
        out = 2.0 * np.arctan2(m[None, :] * np.sin(half), np.cos(half))
        out[:, m == 0.0] = 0.0
        out[:, 0] = t
    elif method in ("fourbar", "newton"):
        if method == "fourbar":
            h = np.pi / 720 if step is None else float(step)
            track = lambda tt: _track_fourbar(sr, tan, tt, h)  # noqa: E731
        else:
            h = np.pi / 90 if step is None else float(step)
            track = lambda tt: _track_newton(sr, tan, tt, h)  # noqa: E731
        out = np.full((len(t), 4), np.nan)
        pos, neg = t >= 0, t < 0
        out[pos] = track(t[pos])
        out[neg] = track(t[neg])
        # near the flat state both closed-form roots and the closure residual lose their
        # relative accuracy (O(t^2) quantities from O(1) ones): use the cancellation-free
        # formula there, on both methods' results
        near = (np.abs(t) <= NEAR_FLAT_ANGLE) & (t != 0)
        if near.any() and np.all(np.abs(tan) > DEGENERACY_RTOL):
            nf = _near_flat_fourbar(sr, tan, t[near])
            good = np.isfinite(nf).all(axis=1)
            idx = np.flatnonzero(near)[good]
            out[idx] = nf[good]
    else:
        raise KinematicsError(f"method {method!r} is not one of auto, tan, fourbar, newton")
    out = _wrap_range(np.roll(out, d, axis=1))
    return out[0] if scalar else out


def _flat_foldable_multipliers(s, label):
    """Constant tan-half-angle multipliers of a flat-foldable vertex, crease 0 driven."""
    a, b = s[0], s[1]
    if label == 1:  # creases 1, 3 fold oppositely; 0 and 2 alike
        p = np.cos(0.5 * (a + b)) / np.cos(0.5 * (a - b))
        return np.array([1.0, -p, 1.0, p])
    den = np.sin(0.5 * (a - b))
    if abs(den) < 1e-15:
        raise KinematicsError("crease 0 does not fold on this branch (straight-line fold)")
    q = np.sin(0.5 * (a + b)) / den
    return np.array([1.0, q, -1.0, q])


def _track_newton(s, tangent, targets, h):
    """Newton continuation (crease 0 driven) from the flat state through targets of one sign.

    A grid point where Newton fails or jumps (at a singular crossing such as the
    flat-folded state) is stepped over with the secant predictor; targets skipped that way
    are polished from the nearest tracked state afterwards.
    """
    targets = np.asarray(targets, dtype=float)
    res = np.full((len(targets), 4), np.nan)
    if len(targets) == 0:
        return res
    tmax = targets[np.argmax(np.abs(targets))]
    nstep = max(int(np.ceil(abs(tmax) / h)), 1)
    grid = np.unique(np.concatenate([np.linspace(0.0, tmax, nstep + 1), targets]))
    if tmax < 0:
        grid = grid[::-1]
    prev_t, prev = 0.0, np.zeros(4)
    slope = tangent / tangent[0]
    values = {0.0: prev}
    skipped = 0
    for t in grid[1:]:
        guess = prev + (t - prev_t) * slope
        guess[0] = t
        try:
            cur = solve_closure(s, guess, fixed=[0], tol=1e-14)
            bad = np.abs(cur - guess).max() > 0.25 + 10 * abs(t - prev_t)
        except KinematicsError:
            bad = True
        if bad:
            skipped += 1
            if skipped > 3:
                break  # past a dead point: the branch does not continue
            continue
        skipped = 0
        slope = (cur - prev) / (t - prev_t)
        prev_t, prev = t, cur
        values[t] = cur
    for k, t in enumerate(targets):
        if t in values:
            res[k] = values[t]
        elif abs(t) < abs(prev_t):
            near = min(values, key=lambda u: abs(u - t))
            guess = values[near].copy()
            guess[0] = t
            try:
                res[k] = solve_closure(s, guess, fixed=[0], tol=1e-14)
            except KinematicsError:
                continue
    return res


# -- configuration space -----------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class VertexConfigurationSpace:
    """The fold-angle configuration space of a vertex near a configuration.

    Attributes
    ----------
    dimension : int
        Dimension of the configuration space (``N - 3`` at a regular point).
    point : (N,) float
        The configuration analysed (the flat state by default).
    rank : int
        Rank of the closure Jacobian at ``point`` (3 regular, 2 at the flat state).
    tangent : (N, k) float
        Orthonormal basis of the first-order motions at ``point`` (``k = N - rank``).
    samples : (S, N) float
        Configurations on the space found by a random walk from ``point``.
    residuals : (S,) float
        Closure residuals of the samples.
    """

    dimension: int
    point: np.ndarray
    rank: int
    tangent: np.ndarray
    samples: np.ndarray
    residuals: np.ndarray


def _null_and_rank(j, tol):
    u, sv, vt = np.linalg.svd(j)
    rank = int((sv > tol * max(1.0, sv.max(initial=0.0))).sum())
    return rank, vt[rank:].T


@single_blas_thread
def vertex_configuration_space(sector_angles, fold_angles=None, *, samples: int = 0,
                               step: float = 0.1, seed: int = 0, tol: float = RANK_RTOL):
    """Dimension, tangent space and samples of a vertex's fold-angle configuration space.

    Parameters
    ----------
    sector_angles : (N,) float
    fold_angles : (N,) float, optional
        A closed configuration (default: the flat state, which needs a developable vertex).
    samples : int
        Number of configurations to sample by a random walk (steps along random tangent
        directions of length ``step``, each projected back by :func:`solve_closure`).  From
        the flat state the first step follows a random real direction of the second-order
        tangent cone.
    step : float
    seed : int
    tol : float
        Relative singular-value tolerance for the rank.

    Returns
    -------
    VertexConfigurationSpace
        ``dimension`` is ``N - rank`` at a regular point; at the flat state (rank 2) it is
        the dimension at the first sample (``N - 3``) or, without real second-order
        motions (a rigid vertex, e.g. degree 3), 0.  At other singular points it is the
        first-order count ``N - rank`` (an upper bound).

    Examples
    --------
    >>> cs = vertex_configuration_space(np.radians([60, 70, 80, 50, 100]), samples=5)
    >>> cs.dimension, cs.rank, cs.samples.shape, bool(cs.residuals.max() < 1e-12)
    (2, 2, (5, 5), True)
    """
    s = _check_sectors(sector_angles)
    n = len(s)
    if fold_angles is None:
        _check_sectors(s, developable=True)
        point = np.zeros(n)
    else:
        point = _check_folds(fold_angles, n).astype(float)
        if closure_residual(s, point) > 1e-8:
            raise KinematicsError(
                f"fold_angles do not close (residual {closure_residual(s, point):.3g})"
            )
    rng = np.random.default_rng(seed)
    rank, tangent = _null_and_rank(closure_jacobian(s, point), tol)
    singular = rank < 3
    out, res = [], []
    cur = point.copy()
    dimension = n - rank
    flat = abs(s.sum() - TWO_PI) < GEOMETRY_RTOL and np.allclose(cur, 0.0)
    if singular and flat:
        first = _second_order_direction(s, tangent, rng)
        if first is None:
            dimension = 0  # no real second-order motion: the vertex is rigid
        else:
            cur = solve_closure(s, cur + step * first)
            r2, _ = _null_and_rank(closure_jacobian(s, cur), tol)
            dimension = n - r2
            out.append(cur.copy())
            res.append(closure_residual(s, cur))
    while samples > len(out) and dimension > 0:
        r_now, basis = _null_and_rank(closure_jacobian(s, cur), tol)
        if r_now < 3:
            break
        direction = basis @ rng.standard_normal(basis.shape[1])
        direction /= np.linalg.norm(direction)
        try:
            nxt = solve_closure(s, cur + step * direction)
        except KinematicsError:
            continue
        cur = nxt
        out.append(cur.copy())
        res.append(closure_residual(s, cur))
    smp = np.array(out[:samples]).reshape(-1, n)
    return VertexConfigurationSpace(int(dimension), point, int(rank), tangent, smp,
                                    np.array(res[:samples]))


def _second_order_direction(s, tangent, rng, tries: int = 64):
    """A random real direction of the flat-state second-order cone, or None."""
    lin, q = flat_tangent_cone(s)
    basis = np.linalg.svd(lin)[2][2:].T
    qr = basis.T @ q @ basis
    w = np.linalg.eigvalsh(qr)
    scale = max(np.abs(w).max(initial=0.0), 1e-300)
    if (w > 1e-10 * scale).all() or (w < -1e-10 * scale).all():
        return None  # definite: only the trivial second-order motion
    for _ in range(tries):
        u, v = rng.standard_normal((2, basis.shape[1]))
        a, b, c = v @ qr @ v, 2 * u @ qr @ v, u @ qr @ u
        if abs(a) < 1e-14:
            continue
        disc = b * b - 4 * a * c
        if disc < 0:
            continue
        x = (-b + np.sqrt(disc)) / (2 * a)
        d = basis @ (u + x * v)
        norm = np.linalg.norm(d)
        if norm < RANK_RTOL * (np.linalg.norm(u) + abs(x) * np.linalg.norm(v)):
            continue  # the cone is only the origin (e.g. a rigid degree-3 vertex)
        return d / norm
    return None
