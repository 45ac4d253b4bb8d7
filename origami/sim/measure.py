"""Measurements of a simulated sheet: fold angles, strain, flatness, contacts, energies.

Plain functions of vertex positions (so they can be checked against
:mod:`origami.pattern.geometry` on constructed shapes) plus the MuJoCo-side readers used by
:class:`origami.sim.run.Simulation`.

* Fold angles are the signed dihedral angles of :func:`origami.pattern.geometry.fold_angles`
  (valley positive, radians).  :class:`Unwrapper` continues them through +-180 degrees over
  time: each new sample is placed within 180 degrees of the previous one, so sampling must be
  fine enough that no fold turns by more than 180 degrees between two samples.
* Edge strain is ``(|x_b - x_a| - L0) / L0`` with ``L0`` the start-shape lengths.
* Face flatness is, per face of the original pattern, the largest change of the dihedral
  angle of its interior (panel) edges from the start shape, radians (0 for triangles).
* The fold-spring energy is what MuJoCo integrates: its bending acts as the torque
  ``-k sin(theta - theta0)``, whose energy is ``k (1 - cos(theta - theta0))`` (equal to
  ``k (theta - theta0)^2 / 2`` to second order).
"""

from __future__ import annotations

import mujoco
import numpy as np

from origami.errors import SceneError
from origami.pattern.geometry import fold_angles
from origami.tolerances import GEOMETRY_RTOL, scaled

__all__ = [
    "Unwrapper",
    "check_start_shape",
    "contact_forces",
    "edge_strain",
    "face_flatness",
    "fold_spring_energy",
    "sheet_fold_angles",
    "stencil_fold_angles",
    "fold_angle_stencil",
]


def sheet_fold_angles(positions: np.ndarray, triangles: np.ndarray, edges: np.ndarray,
                      pairs: np.ndarray) -> np.ndarray:
    """Signed fold angles (rad, valley +) of ``edges`` between their two triangles.

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0.5, 0, 1], [0.5, -1, 0]])
    >>> tri = np.array([[0, 1, 2], [1, 0, 3]])
    >>> np.degrees(sheet_fold_angles(x, tri, np.array([[0, 1]]), np.array([[0, 1]])))
    array([90.])

    Notes
    -----
    The formula of :func:`origami.pattern.geometry.hinge_angles` (``atan2(-(n_l x n_r) . e,
    n_l . n_r)`` with unit normals ``n`` and unit edge direction ``e``), evaluated with a few
    whole-array operations on the triangles of ``pairs`` only: it runs every record and
    every check of a simulation, where :func:`~origami.pattern.geometry.fold_angles`
    (normals of all triangles, ``np.cross``) cost several times more on small sheets.  A
    test compares the two.
    """
    stencil = fold_angle_stencil(triangles, edges, pairs) if len(pairs) else None
    if stencil is None:
        return fold_angles(positions, triangles, edges, pairs)
    return stencil_fold_angles(positions, stencil)


def fold_angle_stencil(triangles: np.ndarray, edges: np.ndarray,
                       pairs: np.ndarray) -> np.ndarray | None:
    """The vertex indices :func:`stencil_fold_angles` reads, gathered once per sheet.

    Parameters
    ----------
    triangles : (T, 3) int
    edges : (N, 2) int
    pairs : (N, 2) int
        The two triangles of each edge (a negative entry: no second triangle).

    Returns
    -------
    (8, N) int or None
        Rows: the corners 0, 1, 2 of the left triangle, of the right triangle, then the
        edge's two ends; None when an edge lacks a second triangle (use
        :func:`sheet_fold_angles`, which falls back to the reference there).

    Examples
    --------
    >>> fold_angle_stencil(np.array([[0, 1, 2], [1, 0, 3]]), np.array([[0, 1]]),
    ...                    np.array([[0, 1]])).ravel().tolist()
    [0, 1, 2, 1, 0, 3, 0, 1]
    """
    p = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if (p < 0).any():
        return None
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    return np.ascontiguousarray(np.vstack([t[p[:, 0]].T, t[p[:, 1]].T, e.T]))


def stencil_fold_angles(positions: np.ndarray, stencil: np.ndarray) -> np.ndarray:
    """:func:`sheet_fold_angles` on a precomputed :func:`fold_angle_stencil` (which
    :func:`sheet_fold_angles` itself builds per call): a simulation gathers the stencil once
    per sheet and evaluates this at every record and check, the two triangles' normals
    computed together.

    Parameters
    ----------
    positions : (V, 3) float
    stencil : (8, N) int

    Returns
    -------
    (N,) float
        Signed fold angles, rad, valley +.

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0.5, 0, 1], [0.5, -1, 0]])
    >>> st = fold_angle_stencil(np.array([[0, 1, 2], [1, 0, 3]]), np.array([[0, 1]]),
    ...                         np.array([[0, 1]]))
    >>> np.degrees(stencil_fold_angles(x, st))
    array([90.])
    """
    g = np.asarray(positions, dtype=float)[stencil]  # (8, N, 3)
    d = g[_HEADS] - g[_TAILS]  # (5, N, 3): l1-l0, r1-r0, l2-l0, r2-r0, b-a
    v = np.empty((3,) + d.shape[1:])
    v[:2] = _cross(d[0:2], d[2:4])  # both triangles' normals at once
    v[2] = d[4]
    v /= np.sqrt((v * v).sum(axis=2))[..., None]
    nl, nr, ev = v
    s = -(_cross(nl, nr) * ev).sum(axis=1)
    return np.arctan2(s, (nl * nr).sum(axis=1))


#: Rows of a stencil subtracted by :func:`stencil_fold_angles` (heads minus tails).
_HEADS = np.array([1, 4, 2, 5, 7])
_TAILS = np.array([0, 3, 0, 3, 6])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (..., 3) arrays."""
    out = np.empty_like(a)
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def check_start_shape(positions, edges, triangles, *, rtol: float = GEOMETRY_RTOL) -> None:
    """Refuse a start shape the simulation cannot measure strain or fold angles on.

    A start shape (after ``shape.fold_angles``, ``shape.vertices`` and the transform) with
    a non-finite coordinate, an edge shorter than ``rtol`` x the shape's size (zero rest
    length: strain divides by it) or a triangle whose area is below ``rtol`` x its longest
    edge squared (no normal: NaN fold angles) raises a one-line
    :class:`~origami.errors.SceneError` naming the edge or triangle and its vertices.

    Parameters
    ----------
    positions : (V, 3) float
    edges : (E, 2) int
    triangles : (T, 3) int
    rtol : float
        Relative length below which a rest length or triangle height counts as zero.

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0]])
    >>> check_start_shape(x[:3], np.array([[0, 1], [1, 2], [2, 0]]), np.array([[0, 1, 2]]))
    >>> check_start_shape(x, np.array([[0, 1], [1, 3]]), np.zeros((0, 3), int))
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    origami.errors.SceneError: shape: edge 1 (vertices 1-3) has zero rest length in the ...
    """
    x = np.asarray(positions, dtype=float)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    bad = ~np.isfinite(x).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise SceneError(f"vertex {i} of the start shape is not finite ({x[i].tolist()})",
                         key="shape")
    if len(x) == 0:
        return
    size = float(np.linalg.norm(np.ptp(x, axis=0)))
    length = np.linalg.norm(x[e[:, 1]] - x[e[:, 0]], axis=1)
    short = np.flatnonzero(~(length > scaled(rtol, size)))
    if len(short):
        k = int(short[0])
        a, b = (int(i) for i in e[k])
        more = f" ({len(short) - 1} more such edges)" if len(short) > 1 else ""
        raise SceneError(
            f"edge {k} (vertices {a}-{b}) has zero rest length in the start shape (vertices "
            f"{a} and {b} coincide){more}; move them apart (shape.vertices / "
            "shape.fold_angles)", key="shape")
    if len(t):
        p0, p1, p2 = x[t[:, 0]], x[t[:, 1]], x[t[:, 2]]
        area2 = np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1)
        longest = np.max([np.linalg.norm(p1 - p0, axis=1), np.linalg.norm(p2 - p1, axis=1),
                          np.linalg.norm(p0 - p2, axis=1)], axis=0)
        flat = np.flatnonzero(~(area2 > rtol * longest**2))
        if len(flat):
            k = int(flat[0])
            more = f" ({len(flat) - 1} more)" if len(flat) > 1 else ""
            raise SceneError(
                f"triangle {k} (vertices {'-'.join(str(int(i)) for i in t[k])}) is collapsed "
                f"to a line in the start shape{more}; move its vertices apart "
                "(shape.vertices / shape.fold_angles)", key="shape")


def edge_strain(positions: np.ndarray, edges: np.ndarray, rest_lengths: np.ndarray):
    """Engineering strain of every edge, ``(|x_b - x_a| - L0) / L0``.

    Examples
    --------
    >>> edge_strain(np.array([[0., 0, 0], [1.01, 0, 0]]), np.array([[0, 1]]), np.array([1.0]))
    array([0.01])
    """
    x = np.asarray(positions, dtype=float)
    e = np.asarray(edges, dtype=np.int64)
    length = np.linalg.norm(x[e[:, 1]] - x[e[:, 0]], axis=1)
    return length / rest_lengths - 1.0


def face_flatness(angles: np.ndarray, rest: np.ndarray, face_of_edge: np.ndarray,
                  num_faces: int) -> np.ndarray:
    """Per face, the largest ``|angle - rest|`` of its panel edges (0 for faces without).

    Parameters
    ----------
    angles, rest : (P,) float
        Dihedral angles of the panel edges now and in the start shape.
    face_of_edge : (P,) int
    num_faces : int

    Examples
    --------
    >>> face_flatness(np.array([0.1, -0.3, 0.2]), np.zeros(3), np.array([0, 0, 2]), 3)
    array([0.3, 0. , 0.2])
    """
    out = np.zeros(num_faces)
    if len(angles):
        np.maximum.at(out, face_of_edge, np.abs(np.asarray(angles) - np.asarray(rest)))
    return out


def fold_spring_energy(angles: np.ndarray, rest: np.ndarray, k: np.ndarray) -> float:
    """Energy ``sum k (1 - cos(theta - theta0))`` of the fold springs (J).

    >>> round(fold_spring_energy(np.array([np.pi / 2]), np.array([0.0]), np.array([2.0])), 12)
    2.0
    """
    return float(np.sum(np.asarray(k) * (1.0 - np.cos(np.asarray(angles) - np.asarray(rest)))))


class Unwrapper:
    """Continue angle time series through +-pi.

    Examples
    --------
    >>> u = Unwrapper()
    >>> [round(float(u(np.array([a]))[0]), 3) for a in (3.0, -3.0, -2.5)]
    [3.0, 3.283, 3.783]
    """

    def __init__(self):
        self.prev: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the history."""
        self.prev = None

    def __call__(self, angles: np.ndarray) -> np.ndarray:
        a = np.asarray(angles, dtype=float)
        if self.prev is None or self.prev.shape != a.shape:
            out = a.copy()
        else:
            out = self.prev + (a - self.prev + np.pi) % (2 * np.pi) - np.pi
            # keep NaN where the angle is undefined
            out = np.where(np.isnan(a), np.nan, out)
        self.prev = np.where(np.isnan(out), self.prev if self.prev is not None else out, out)
        return out


def contact_forces(m: mujoco.MjModel, d: mujoco.MjData, object_geoms: dict, ground_geom: int,
                   *, by_partner: bool = False):
    """Total contact force (world frame, N) on each object and on the ground.

    Returns
    -------
    objects : (n_objects, 3) float
        In the order of ``object_geoms``; the force the rest of the world exerts on it.
    ground : (3,) float
        Force exerted on the ground.
    ncon : int
    partners : (n_objects, 3, 3) float
        Only with ``by_partner=True``: ``objects`` split by what touches the object, rows
        ``[sheet, ground, other objects]`` (the sheet: a flex, or any geom that is neither
        the ground nor an object); the rows sum to ``objects``.
    """
    names = list(object_geoms)
    gid = {g: i for i, g in enumerate(object_geoms.values())}
    obj = np.zeros((len(names), 3))
    parts = np.zeros((len(names), 3, 3))
    ground = np.zeros(3)
    f6 = np.zeros(6)

    def partner(g):  # g = -1 on a flex (the sheet); ground_geom = -1 without a ground
        return 1 if g == ground_geom >= 0 else 2 if g in gid else 0

    for i in range(d.ncon):
        c = d.contact[i]
        mujoco.mj_contactForce(m, d, i, f6)
        frame = np.asarray(c.frame).reshape(3, 3)
        fw = frame.T @ f6[:3]  # force on geom2 (normal points from geom1 to geom2)
        g1, g2 = int(c.geom[0]), int(c.geom[1])  # -1 on a flex side
        if g1 in gid:
            obj[gid[g1]] -= fw
            parts[gid[g1], partner(g2)] -= fw
        if g2 in gid:
            obj[gid[g2]] += fw
            parts[gid[g2], partner(g1)] += fw
        if g1 == ground_geom >= 0:  # (a flex side is -1 too: not the ground)
            ground -= fw
        if g2 == ground_geom >= 0:
            ground += fw
    if by_partner:
        return obj, ground, int(d.ncon), parts
    return obj, ground, int(d.ncon)
