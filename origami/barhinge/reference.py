"""Closed-form references the bar-and-hinge model is checked against (derived here).

Kresling cell -- the truss model
--------------------------------
Two regular ``n``-gons of circumradius ``R``, the bottom one at ``z = 0`` with vertices at
angles ``2 pi i / n``, the top one at height ``h`` turned by ``phi``.  Each of the ``n``
panels pairs is cut by two diagonals: ``a_i`` from bottom ``i`` to top ``i`` and ``b_i``
from bottom ``i`` to top ``i - 1``, with squared lengths (law of cosines on the chord)

    La^2 = h^2 + 2 R^2 (1 - cos phi),     Lb^2 = h^2 + 2 R^2 (1 - cos(phi - beta)),

``beta = 2 pi / n``.  With rigid polygons and elastic diagonals of stiffness ``ka, kb`` and rest
lengths ``a, b`` (those of a design state), the energy is

    E(h, phi) = n [ka (La - a)^2 + kb (Lb - b)^2] / 2,

and the cell is stress-free wherever ``La = a`` and ``Lb = b``.  Subtracting the two length
equations, ``cos(phi - beta) - cos(phi) = 2 sin(beta/2) sin(phi - beta/2) = (a^2 - b^2)/(2R^2)``
has the two roots ``phi`` and ``pi + beta - phi`` in ``(beta/2, pi + beta/2)``: two stress-free
heights ``h0 != h1`` whenever both give ``h^2 > 0`` -- the bistability (Guest & Pellegrino 1994;
Cai, Deng, Zhou & Feng 2015 use this truss model).  Under displacement control of ``h`` the
energy landscape is ``E(h) = min_phi E(h, phi)`` (:func:`kresling_truss_energy`).

Miura-ori -- the rigid-folding force
------------------------------------
Along Schenk & Guest's rigid folding (:mod:`origami.kinematics.miura`) a sheet whose folds are
springs ``k_e (rho_e - rho_e0)`` stores ``E(theta) = sum_e k_e (rho_e(theta) - rho_e0)^2 / 2``;
the force conjugate to the sheet's extent ``X(theta) = 2 m S(theta)`` is
``F = E'(theta) / X'(theta)``
(:func:`miura_rigid_force`), the reference for a bar-and-hinge Miura whose bars are stiff.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from origami.barhinge.model import BarHingeError

__all__ = ["kresling_states", "kresling_truss_energy", "kresling_vertices", "miura_rigid_force"]


def kresling_vertices(n: int, radius: float, height: float, twist: float):
    """Vertices and faces of a Kresling cell (bottom ring, then top ring).

    Returns
    -------
    vertices : (2n, 3) float
    faces : (2n, 3) int
        Triangles ``(b_i, b_{i+1}, t_i)`` and ``(b_i, t_i, t_{i-1})``, oriented with their
        normals pointing out of the cell.
    """
    n = int(n)
    if n < 3:
        raise BarHingeError(f"a Kresling cell needs n >= 3 sides, got {n}")
    ang = 2 * np.pi * np.arange(n) / n
    bot = np.column_stack([radius * np.cos(ang), radius * np.sin(ang), np.zeros(n)])
    top = np.column_stack([radius * np.cos(ang + twist), radius * np.sin(ang + twist),
                           np.full(n, float(height))])
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces.append([i, j, n + i])
        faces.append([i, n + i, n + (i - 1) % n])
    return np.vstack([bot, top]), np.array(faces, dtype=np.int64)


def _lengths(n, R, h, phi):
    beta = 2 * np.pi / n
    la = np.sqrt(h**2 + 2 * R**2 * (1 - np.cos(phi)))
    lb = np.sqrt(h**2 + 2 * R**2 * (1 - np.cos(phi - beta)))
    return la, lb


def kresling_states(n: int, radius: float, height: float, twist: float):
    """The two stress-free states ``(h, phi)`` of the truss model sharing one design's lengths.

    Examples
    --------
    >>> (h0, p0), (h1, p1) = kresling_states(6, 1.0, 1.5, np.radians(100))
    >>> round(h0, 9), round(float(np.degrees(p0)), 9), round(float(np.degrees(p1)), 9)
    (1.5, 100.0, 140.0)
    >>> round(h1, 6)
    1.032089
    """
    R = float(radius)
    beta = 2 * np.pi / n
    a, b = _lengths(n, R, height, twist)
    s = (a**2 - b**2) / (4 * R**2 * np.sin(beta / 2))
    if abs(s) > 1:
        raise BarHingeError("no second state: the diagonals' lengths admit one twist only")
    p0 = beta / 2 + np.arcsin(s)
    roots = [p0, np.pi + beta - p0]
    states = []
    for p in roots:
        h2 = a**2 - 2 * R**2 * (1 - np.cos(p))
        if h2 <= 0:
            raise BarHingeError("the second state has no positive height (the cell collapses "
                                "flat first); choose a taller or less twisted design")
        states.append((float(np.sqrt(h2)), float(p)))
    states.sort(key=lambda s_: abs(s_[1] - twist))
    return states[0], states[1]


def kresling_truss_energy(n: int, radius: float, rest_a: float, rest_b: float, ka: float,
                          kb: float, heights, *, twist_bounds=(0.0, np.pi)):
    """``E(h) = min_phi E(h, phi)`` of the truss model (module notes), with the minimising twist.

    Parameters
    ----------
    heights : (S,) float
    twist_bounds : (2,) float
        Search interval of ``phi`` (rad).

    Returns
    -------
    energy : (S,) float, J
    twist : (S,) float, rad
    """
    out_e, out_p = [], []
    for h in np.asarray(heights, dtype=float).ravel():
        def e(p, h=h):
            la, lb = _lengths(n, radius, h, p)
            return 0.5 * n * (ka * (la - rest_a) ** 2 + kb * (lb - rest_b) ** 2)
        grid = np.linspace(*twist_bounds, 721)
        vals = [e(p) for p in grid]
        i = int(np.argmin(vals))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        r = minimize_scalar(e, bounds=(lo, hi), method="bounded",
                            options={"xatol": 1e-13})
        out_e.append(float(r.fun))
        out_p.append(float(r.x))
    return np.array(out_e), np.array(out_p)


def miura_rigid_force(m: int, a: float, b: float, sector_angle: float, theta, theta0: float,
                      k_zigzag: np.ndarray, k_straight: np.ndarray, *, law: str = "linear"):
    """Force conjugate to the x-extent ``X = 2 m S`` along rigid folding (module notes).

    Parameters
    ----------
    theta : (S,) float
        Folding parameters.
    theta0 : float
        Rest state of the fold springs.
    k_zigzag, k_straight : (nz,), (ns,) float
        Stiffness of every zigzag and straight crease (N m/rad).
    law : {"linear", "cosine"}
        Spring energy ``k d^2 / 2`` or ``k (1 - cos d)`` of the fold-angle change ``d``.

    Returns
    -------
    force : (S,) float, N
        ``dE/dX`` (positive: the sheet pushes back when stretched in x).
    energy : (S,) float, J
    """
    from origami.kinematics.miura import miura_cell_dimensions, miura_fold_angles

    th = np.asarray(theta, dtype=float).ravel()
    kz = float(np.sum(k_zigzag))
    ks = float(np.sum(k_straight))
    z0, s0 = miura_fold_angles(sector_angle, theta0)

    if law not in ("linear", "cosine"):
        raise BarHingeError(f"law must be 'linear' or 'cosine', got {law!r}")

    def spring(d):
        return 0.5 * d**2 if law == "linear" else 1.0 - np.cos(d)

    def energy(t):
        z, s = miura_fold_angles(sector_angle, t)
        return kz * spring(z - z0) + ks * spring(s - s0)

    def extent(t):
        return 2 * m * miura_cell_dimensions(a, b, sector_angle, t)["S"]

    h = 1e-6
    dE = (energy(th + h) - energy(th - h)) / (2 * h)
    dX = (extent(th + h) - extent(th - h)) / (2 * h)
    return dE / dX, energy(th)
