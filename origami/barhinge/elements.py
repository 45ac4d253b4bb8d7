"""Element kinematics of the bar-and-hinge model: bar length and the signed dihedral angle,
with their exact first and second derivatives.

Bars
----
A bar ``(a, b)`` with current vector ``u = x_b - x_a``, length ``L = |u|``, unit ``e = u/L``
and energy ``phi(L)`` has the force ``dphi/dL [-e, e]`` on ``(x_a, x_b)`` and the 6 x 6
Hessian ``[[K, -K], [-K, K]]`` with ``K = phi'' e e' + (phi'/L) (I - e e')``.  For the linear
law ``phi = k (L - L0)^2 / 2`` used here (Liu & Paulino 2017 use an Ogden-type law for large
strains; at the strains of the validation cases, <= 1e-3, both are the same to first order)
``phi' = k (L - L0)`` and ``phi'' = k``.

Hinges
------
A hinge ``(a, b, c, d)`` is the edge ``a -> b`` with ``c`` the third vertex of the triangle
that has ``a -> b`` in its counter-clockwise order (the *left* triangle) and ``d`` that of the
other (``b -> a``) triangle.  With ``e = x_b - x_a``,

    n_L = e x (x_c - x_a),      n_R = (x_d - x_b) x e,

(the normals of the two triangles from their counter-clockwise orders), the signed fold angle
is that of :func:`origami.pattern.geometry.hinge_angles` (valley positive, 0 flat):

    rho = atan2(-(n_L x n_R) . e/|e|, n_L . n_R).

Gradient (derived from ``d rho = (n_hat_L . dx_c) / h_c`` for a flap vertex moving off its
plane, ``h_c = |n_L| / |e|`` its distance from the axis, and from the invariance of ``rho``
under translations and rotations, which fixes the axis terms):

    g_c = |e| n_L / |n_L|^2,                g_d = |e| n_R / |n_R|^2,
    g_a = -(1 - s_c) g_c - (1 - s_d) g_d,   g_b = -s_c g_c - s_d g_d,
    s_c = (x_c - x_a) . e / |e|^2,          s_d = (x_d - x_a) . e / |e|^2.

This is the form of Liu & Paulino (2017), Proc. R. Soc. A 473:20170348 (after
Schenk & Guest 2011), written for the signed angle.  The Hessian is the exact Jacobian of
this gradient, computed here by forward-mode differentiation (dual numbers carrying the 12
partial derivatives through the same arithmetic), so it is exact to round-off without a
hand-expanded formula; ``tests/barhinge`` check it against central finite differences.
"""

from __future__ import annotations

import numpy as np

__all__ = ["bar_terms", "dihedral_angles", "dihedral_terms"]


def bar_terms(x: np.ndarray, bars: np.ndarray, k: np.ndarray, rest: np.ndarray):
    """Energies, forces and Hessians of linear bars ``k (L - L0)^2 / 2``.

    Parameters
    ----------
    x : (V, 3) float
    bars : (B, 2) int
    k : (B,) float
        Axial stiffness, N/m.
    rest : (B,) float
        Rest lengths, m.

    Returns
    -------
    energy : (B,) float
    grad : (B, 6) float
        d energy / d (x_a, x_b).
    hess : (B, 6, 6) float

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [2, 0, 0]])
    >>> e, g, h = bar_terms(x, np.array([[0, 1]]), np.array([3.0]), np.array([1.0]))
    >>> float(e[0]), g[0].tolist()
    (1.5, [-3.0, -0.0, -0.0, 3.0, 0.0, 0.0])
    """
    x = np.asarray(x, dtype=float)
    b = np.asarray(bars, dtype=np.int64).reshape(-1, 2)
    u = x[b[:, 1]] - x[b[:, 0]]
    L = np.linalg.norm(u, axis=1)
    e = u / L[:, None]
    s = L - rest
    energy = 0.5 * k * s**2
    f = (k * s)[:, None] * e
    grad = np.concatenate([-f, f], axis=1)
    ee = e[:, :, None] * e[:, None, :]
    K = k[:, None, None] * ee + (k * s / L)[:, None, None] * (np.eye(3) - ee)
    hess = np.empty((len(b), 6, 6))
    hess[:, :3, :3] = K
    hess[:, 3:, 3:] = K
    hess[:, :3, 3:] = -K
    hess[:, 3:, :3] = -K
    return energy, grad, hess


def dihedral_angles(x: np.ndarray, hinges: np.ndarray) -> np.ndarray:
    """Signed fold angles (rad, valley +, in (-pi, pi]) of hinges ``(a, b, c, d)``.

    Examples
    --------
    A valley of 90 degrees along x (same as ``origami.pattern.geometry.fold_angles``):

    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0.5, 0, 1], [0.5, -1, 0]])
    >>> np.degrees(dihedral_angles(x, np.array([[0, 1, 2, 3]]))).round(6)
    array([90.])
    """
    x = np.asarray(x, dtype=float)
    h = np.asarray(hinges, dtype=np.int64).reshape(-1, 4)
    xa, xb, xc, xd = (x[h[:, i]] for i in range(4))
    e = xb - xa
    nl = np.cross(e, xc - xa)
    nr = np.cross(xd - xb, e)
    el = np.linalg.norm(e, axis=1)
    s = -np.einsum("ij,ij->i", np.cross(nl, nr), e) / el
    c = np.einsum("ij,ij->i", nl, nr)
    return np.arctan2(s, c)


# -- forward-mode dual numbers (value, derivative w.r.t. the 12 hinge coordinates) ----------
def _d_cross(u, w):
    uv, ud = u
    wv, wd = w
    v = np.cross(uv, wv)
    d = np.cross(ud, wv[:, :, None], axis=1) + np.cross(uv[:, :, None], wd, axis=1)
    return v, d


def _d_dot(u, w):
    uv, ud = u
    wv, wd = w
    return (np.einsum("hi,hi->h", uv, wv),
            np.einsum("hi,hik->hk", wv, ud) + np.einsum("hi,hik->hk", uv, wd))


def _d_scale(s, u):
    sv, sd = s
    uv, ud = u
    return sv[:, None] * uv, sd[:, None, :] * uv[:, :, None] + sv[:, None, None] * ud


def _d_sub(u, w):
    return u[0] - w[0], u[1] - w[1]


def _d_add(u, w):
    return u[0] + w[0], u[1] + w[1]


def _d_div(s, t):
    sv, sd = s
    tv, td = t
    return sv / tv, sd / tv[:, None] - (sv / tv**2)[:, None] * td


def _d_sqrt(s):
    v = np.sqrt(s[0])
    return v, s[1] / (2.0 * v)[:, None]


def _d_neg(u):
    return -u[0], -u[1]


def _gradient(xa, xb, xc, xd):
    """The analytic gradient (module notes) as dual numbers; returns 4 dual 3-vectors."""
    e = _d_sub(xb, xa)
    rc = _d_sub(xc, xa)
    rd = _d_sub(xd, xa)
    nl = _d_cross(e, rc)
    nr = _d_cross(_d_sub(xd, xb), e)
    ee = _d_dot(e, e)
    el = _d_sqrt(ee)
    gc = _d_scale(_d_div(el, _d_dot(nl, nl)), nl)
    gd = _d_scale(_d_div(el, _d_dot(nr, nr)), nr)
    sc = _d_div(_d_dot(rc, e), ee)
    sd = _d_div(_d_dot(rd, e), ee)
    one = (np.ones_like(sc[0]), np.zeros_like(sc[1]))
    ga = _d_neg(_d_add(_d_scale(_d_sub(one, sc), gc), _d_scale(_d_sub(one, sd), gd)))
    gb = _d_neg(_d_add(_d_scale(sc, gc), _d_scale(sd, gd)))
    return ga, gb, gc, gd


def dihedral_terms(x: np.ndarray, hinges: np.ndarray, *, hessian: bool = True):
    """Fold angles of hinges with their exact gradients and Hessians.

    Parameters
    ----------
    x : (V, 3) float
    hinges : (H, 4) int
        ``(a, b, c, d)`` as in the module notes.
    hessian : bool
        Also return the Hessians (default True).

    Returns
    -------
    rho : (H,) float
        Signed angles (valley +).
    grad : (H, 12) float
        d rho / d (x_a, x_b, x_c, x_d).
    hess : (H, 12, 12) float or None

    Examples
    --------
    Lifting the flap vertex ``c`` by ``dz`` folds by ``dz / h_c`` (here ``h_c = 1``):

    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0]])
    >>> rho, g, _ = dihedral_terms(x, np.array([[0, 1, 2, 3]]), hessian=False)
    >>> abs(float(rho[0])), g[0, 6:9].tolist()
    (0.0, [0.0, 0.0, 1.0])
    """
    x = np.asarray(x, dtype=float)
    h = np.asarray(hinges, dtype=np.int64).reshape(-1, 4)
    nh = len(h)
    rho = dihedral_angles(x, h)
    pts = []
    for i in range(4):
        d = np.zeros((nh, 3, 12))
        d[:, np.arange(3), 3 * i + np.arange(3)] = 1.0
        pts.append((x[h[:, i]], d))
    g4 = _gradient(*pts)
    grad = np.concatenate([g[0] for g in g4], axis=1)
    if not hessian:
        return rho, grad, None
    hess = np.concatenate([g[1] for g in g4], axis=1)
    hess = 0.5 * (hess + np.transpose(hess, (0, 2, 1)))
    return rho, grad, hess
