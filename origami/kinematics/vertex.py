"""Single vertices: the closure condition, degree-4 branches and configuration spaces.

The one import path for single-vertex kinematics.  The closure condition (products,
residuals, Jacobians, solves; the crease and angle conventions) lives in
:mod:`origami.kinematics.vertex_closure`, the two rigid folding branches of a degree-4
vertex in :mod:`origami.kinematics.degree4`; both are re-exported here.  This module adds
the sampled configuration space of a vertex of any degree
(:func:`vertex_configuration_space`): its dimension at a state, from the rank of the
closure Jacobian, and whether it is a smooth manifold there.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from origami.errors import KinematicsError
from origami.kinematics.degree4 import (  # noqa: F401  (NEAR_FLAT_ANGLE: old import path)
    NEAR_FLAT_ANGLE,
    Degree4Branch,
    degree4_branches,
    degree4_fold_angles,
)
from origami.kinematics.rank import single_blas_thread
from origami.kinematics.vertex_closure import (
    TWO_PI,
    check_folds,
    check_sectors,
    closure_jacobian,
    closure_product,
    closure_residual,
    crease_directions,
    flat_tangent_cone,
    frame_product,
    is_flat_foldable,
    solve_closure,
    vertex_pattern,
)
from origami.tolerances import GEOMETRY_RTOL, RANK_RTOL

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
    s = check_sectors(sector_angles)
    n = len(s)
    if fold_angles is None:
        check_sectors(s, developable=True)
        point = np.zeros(n)
    else:
        point = check_folds(fold_angles, n).astype(float)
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
