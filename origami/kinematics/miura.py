"""Analytic rigid folding of the Miura-ori (unit cell and whole sheet).

Geometry (Schenk & Guest, PNAS 2013): identical parallelogram faces with sides ``a`` (along
the *straight* crease lines, which zigzag in side view once folded) and ``b`` (along the
*zigzag* crease lines) meeting at the acute sector angle ``alpha``.  The folding parameter
``theta`` in ``[0, pi/2]`` is the angle between each face and the horizontal plane (0
flat, ``pi/2`` folded flat).  In the folded state every zigzag crease line lies in a
horizontal plane and every straight crease line in a vertical plane; the unit cell
(2 x 2 faces) measures ``2S x 2L x H`` with

    H = a sin(theta) sin(alpha)
    S = b cos(theta) tan(alpha) / sqrt(1 + cos^2(theta) tan^2(alpha))
    L = a sqrt(1 - sin^2(theta) sin^2(alpha))
    V = b / sqrt(1 + cos^2(theta) tan^2(alpha))

(``V`` is the offset of the zigzag in its plane).  Vertex ``(i, j)`` (``i`` along the
zigzags, ``j`` along the straight lines) sits at ``(i S, j L + (i mod 2) V, (j mod 2) H)``.

Fold angles (derived here from the degree-4 closed form, each vertex having sectors
``(alpha, alpha, pi - alpha, pi - alpha)`` from a zigzag crease): the zigzag creases fold by
``|rho_z| = 2 theta`` (the two faces are inclined by ``+-theta``), the straight ones by
``tan(|rho_s| / 2) = cos(alpha) tan(theta)``.  The in-plane Poisson ratio is

    nu_SL = -(dL / L) / (dS / S) = -tan^2(alpha) cos^2(theta),

which is ``-1`` only when ``tan(alpha) cos(theta) = 1`` (the product ``nu_SL nu_LS = 1``
holds for every one-degree-of-freedom mechanism).  Derivation: ``d ln L = -sin^2(alpha)
sin(theta) cos(theta) / (1 - sin^2 theta sin^2 alpha) dtheta`` and ``d ln S = -tan(theta) /
(1 + cos^2 theta tan^2 alpha) dtheta``, and ``1 + cos^2 theta tan^2 alpha = (1 - sin^2
theta sin^2 alpha) / cos^2 alpha``.
"""

from __future__ import annotations

import numpy as np

from origami.errors import KinematicsError
from origami.pattern.model import CreasePattern
from origami.tolerances import DEGENERACY_RTOL, GEOMETRY_RTOL

__all__ = [
    "miura_cell_dimensions",
    "miura_edge_fold_angles",
    "miura_fold_angles",
    "miura_pattern",
    "miura_poisson_ratio",
    "miura_positions",
    "miura_theta",
]


def _check(sector_angle, theta=None):
    a = float(sector_angle)
    if not 0 < a < np.pi / 2:
        raise KinematicsError(f"sector_angle {a!r} rad must be in (0, pi/2) (acute)")
    if theta is None:
        return a
    t = np.asarray(theta, dtype=float)
    if not np.isfinite(t).all() or (t < 0).any() or (t > np.pi / 2 + DEGENERACY_RTOL).any():
        raise KinematicsError("theta must lie in [0, pi/2] (0 flat, pi/2 folded flat)")
    return a, t


def miura_fold_angles(sector_angle, theta):
    """Fold-angle magnitudes of the zigzag and straight creases at folding parameter theta.

    Parameters
    ----------
    sector_angle : float
        Acute face angle ``alpha`` (radians).
    theta : float or array
        Face inclination in ``[0, pi/2]``.

    Returns
    -------
    rho_zigzag, rho_straight : float or array
        ``2 theta`` and ``2 atan(cos(alpha) tan(theta))`` (radians, both reach ``pi`` at
        ``theta = pi/2``).  Signs on a sheet: :func:`miura_edge_fold_angles`.

    Examples
    --------
    >>> z, s = miura_fold_angles(np.radians(60), np.radians(30))
    >>> round(float(np.degrees(z)), 9), round(float(np.degrees(s)), 6)
    (60.0, 32.204228)
    """
    a, t = _check(sector_angle, theta)
    return 2.0 * t, 2.0 * np.arctan2(np.cos(a) * np.sin(t), np.cos(t))


def miura_theta(sector_angle, *, zigzag=None, straight=None):
    """Folding parameter theta from the fold angle of a zigzag or a straight crease.

    Examples
    --------
    >>> round(float(np.degrees(miura_theta(np.radians(60), straight=np.radians(90)))), 6)
    63.434949
    """
    a = _check(sector_angle)
    if (zigzag is None) == (straight is None):
        raise KinematicsError("give exactly one of zigzag= or straight=")
    if zigzag is not None:
        z = np.abs(np.asarray(zigzag, dtype=float))
        if (z > np.pi).any():
            raise KinematicsError("zigzag fold angle must be in [-pi, pi]")
        return 0.5 * z
    s = np.abs(np.asarray(straight, dtype=float))
    if (s > np.pi).any():
        raise KinematicsError("straight fold angle must be in [-pi, pi]")
    return np.arctan2(np.sin(0.5 * s), np.cos(a) * np.cos(0.5 * s))


def miura_cell_dimensions(a, b, sector_angle, theta) -> dict:
    """Schenk & Guest's unit-cell dimensions ``H, S, L, V`` (cell ``2S x 2L x H``).

    Examples
    --------
    Flat state: ``S = b sin(alpha)``, ``L = a``, ``V = b cos(alpha)``, ``H = 0``:

    >>> d = miura_cell_dimensions(1.0, 2.0, np.radians(60), 0.0)
    >>> {k: round(float(v), 6) for k, v in d.items()}
    {'H': 0.0, 'S': 1.732051, 'L': 1.0, 'V': 1.0}
    """
    al, t = _check(sector_angle, theta)
    if a <= 0 or b <= 0:
        raise KinematicsError(f"side lengths must be positive, got a={a!r}, b={b!r}")
    ta = np.tan(al)
    root = np.sqrt(1.0 + np.cos(t) ** 2 * ta**2)
    return {
        "H": a * np.sin(t) * np.sin(al),
        "S": b * np.cos(t) * ta / root,
        "L": a * np.sqrt(1.0 - np.sin(t) ** 2 * np.sin(al) ** 2),
        "V": b / root,
    }


def miura_poisson_ratio(sector_angle, theta):
    """In-plane Poisson ratio ``nu_SL = -tan^2(alpha) cos^2(theta)`` (see module notes).

    Examples
    --------
    >>> round(float(miura_poisson_ratio(np.radians(45), 0.0)), 12)
    -1.0
    """
    al, t = _check(sector_angle, theta)
    return -np.tan(al) ** 2 * np.cos(t) ** 2


def miura_pattern(m: int, n: int, a: float = 1.0, b: float = 1.0,
                  sector_angle: float = np.radians(60)) -> CreasePattern:
    """A flat Miura-ori sheet of ``m x n`` unit cells with parallelogram (quad) faces.

    Vertex ``(i, j)``, ``0 <= i <= 2m``, ``0 <= j <= 2n``, has index ``j (2m + 1) + i`` and
    flat position ``(i b sin(alpha), j a + (i mod 2) b cos(alpha))``.  Zigzag creases
    (rows ``j``) are valleys for even ``j`` and mountains for odd ``j``; straight creases
    alternate.  Each edge's target fold angle is that of the fully folded state (+-180).

    Examples
    --------
    >>> cp = miura_pattern(2, 2)
    >>> cp.num_vertices, cp.num_faces, int(cp.edges_mask("M", "V").sum())
    (25, 16, 24)
    """
    if int(m) < 1 or int(n) < 1:
        raise KinematicsError(f"m and n must be >= 1, got {m!r}, {n!r}")
    m, n = int(m), int(n)
    al = _check(sector_angle)
    nx, ny = 2 * m + 1, 2 * n + 1
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny))
    ii, jj = ii.ravel(), jj.ravel()
    xy = np.column_stack([ii * b * np.sin(al), jj * a + (ii % 2) * b * np.cos(al)])

    def vid(i, j):
        return j * nx + i

    edges, assign = [], []
    for j in range(ny):  # zigzag segments
        for i in range(nx - 1):
            edges.append([vid(i, j), vid(i + 1, j)])
            assign.append("B" if j in (0, ny - 1) else ("V" if j % 2 == 0 else "M"))
    for i in range(nx):  # straight segments
        for j in range(ny - 1):
            edges.append([vid(i, j), vid(i, j + 1)])
            if i in (0, nx - 1):
                assign.append("B")
            else:
                assign.append("M" if (i + j) % 2 == 0 else "V")
    faces = [[vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)]
             for j in range(ny - 1) for i in range(nx - 1)]
    fa = np.array([np.nan if c == "B" else (180.0 if c == "V" else -180.0) for c in assign])
    return CreasePattern(xy, edges, assign, fa, faces_vertices=faces)


def miura_positions(m: int, n: int, a: float, b: float, sector_angle: float, theta: float):
    """Analytic folded positions of :func:`miura_pattern` (same vertex numbering).

    Returns
    -------
    (V, 3) float
        ``(i S, j L + (i mod 2) V, (j mod 2) H)`` with the cell dimensions at ``theta``.

    Examples
    --------
    >>> x = miura_positions(1, 1, 1.0, 1.0, np.radians(60), 0.0)
    >>> bool(np.allclose(x[:, :2], miura_pattern(1, 1).vertices_coords[:, :2]))
    True
    """
    d = miura_cell_dimensions(a, b, sector_angle, theta)
    nx, ny = 2 * int(m) + 1, 2 * int(n) + 1
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny))
    ii, jj = ii.ravel(), jj.ravel()
    return np.column_stack([ii * d["S"], jj * d["L"] + (ii % 2) * d["V"], (jj % 2) * d["H"]])


def miura_edge_fold_angles(cp: CreasePattern, sector_angle: float, theta: float):
    """Signed fold angles of every edge of a :func:`miura_pattern` sheet at ``theta``.

    The sign of each crease is its assignment (V +, M -); boundary edges get NaN.  A crease
    is *zigzag* when its end points differ in ``i`` (horizontal in the flat layout).

    Examples
    --------
    >>> cp = miura_pattern(1, 1)
    >>> th = miura_edge_fold_angles(cp, np.radians(60), np.radians(30))
    >>> sorted(set(np.degrees(th[~np.isnan(th)]).round(6).tolist()))
    [-60.0, -32.204228, 32.204228]
    """
    rz, rs = miura_fold_angles(sector_angle, theta)
    x = cp.vertices_coords
    e = cp.edges_vertices
    zig = np.abs(x[e[:, 1], 0] - x[e[:, 0], 0]) > GEOMETRY_RTOL * max(cp.scale, 1e-300)
    mag = np.where(zig, rz, rs)
    sign = np.select([cp.edges_assignment == "V", cp.edges_assignment == "M"], [1.0, -1.0],
                     np.nan)
    return sign * mag
