"""Exact plane-stress in-plane law of the bar-and-hinge model: the constant-strain triangle.

The alternative to the bars of :func:`origami.barhinge.laws.triangle_bar_stiffness` (which
match a plane-stress triangle only in the least-squares sense): each triangle stores the
plane-stress energy of its Green-Lagrange strain (a Saint Venant-Kirchhoff membrane, the law
of MuJoCo's flex stretch elasticity), exact for every uniform strain and objective under any
rigid rotation.

Derivation (edge form)
----------------------
Let a triangle's reference edges be ``d_k`` (``k = 0, 1, 2`` for the corner pairs
``(0,1), (1,2), (2,0)``), written in an orthonormal frame of its plane as
``(dx_k, dy_k)``, and its current edges ``x_b - x_a``.  The Green-Lagrange strain ``E`` of a
constant-strain triangle is the symmetric 2 x 2 tensor with ``d' F'F d = d'(I + 2E) d`` for
every reference edge, so

    s_k = (|x_b - x_a|^2 - |d_k|^2) / 2 = d_k' E d_k = V_k . e,
    V_k = (dx_k^2, dy_k^2, dx_k dy_k),      e = (E_xx, E_yy, 2 E_xy)   (Voigt).

The three equations determine ``e = V^-1 s`` (``V`` is invertible for a non-degenerate
triangle: its rows are three distinct directions' quadratic forms).  The plane-stress energy
``W = A t e' C e / 2`` with ``C = E/(1 - nu^2) [[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu)/2]]``
is then a quadratic form in the squared-length changes,

    W = s' Q s / 2,     Q = A t V^-T C V^-1     (3 x 3, symmetric positive definite),

and with ``G_k = ds_k/dx`` (``-(x_b - x_a)`` on ``a``, ``+(x_b - x_a)`` on ``b``) and the
constant ``H_k = d2 s_k / dx2`` (``+I`` on the ``aa`` and ``bb`` blocks, ``-I`` on ``ab``):

    dW/dx = sum_k (Q s)_k G_k,        d2W/dx2 = G' Q G + sum_k (Q s)_k H_k,

exact, with no linearisation.  ``Q`` is computed once from the reference shape.  The energy is
the same as the deformation-gradient form ``A t e(F)' C e(F) / 2`` of
:func:`origami.sim.fields.membrane_strain` (an independent computation, compared in
``tests/barhinge/test_barhinge_cst.py``), and for a uniaxially stretched strip (stretch
``lambda`` along x, free edges) it gives the nominal force ``E t w lambda (lambda^2 - 1) / 2``
and the lateral stretch ``sqrt(1 - nu (lambda^2 - 1))``: ``E t w eps`` and ``-nu eps`` to first
order.
"""

from __future__ import annotations

import numpy as np

__all__ = ["EDGE_PAIRS", "cst_matrices", "cst_terms"]

#: Corner pairs of a triangle's three edges, in the order of ``s_k``.
EDGE_PAIRS = ((0, 1), (1, 2), (2, 0))


def _plane_stress(young: float, poisson: float) -> np.ndarray:
    nu = float(poisson)
    return float(young) / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0],
                                                  [0, 0, (1 - nu) / 2]])


def cst_matrices(x: np.ndarray, triangles: np.ndarray, young: float, thickness: float,
                 poisson: float) -> np.ndarray:
    """The matrices ``Q = A t V^-T C V^-1`` of the triangles' reference shapes (module notes).

    Parameters
    ----------
    x : (V, 3) float
        Reference (stress-free) positions, m.
    triangles : (T, 3) int
    young, thickness, poisson : float
        E (Pa), t (m), nu.

    Returns
    -------
    (T, 3, 3) float
        N/m^3: ``W = s' Q s / 2`` with ``s`` the half squared-length changes (m^2).

    Examples
    --------
    A uniform ``E_xx = 0.01`` of the right isosceles triangle changes the half squared
    lengths of its edges ``(1, 0)`` and ``(-1, 1)`` by ``0.01`` each (``s_k = d_k' E d_k``)
    and stores ``A t E E_xx^2 / 2`` (``nu = 0``):

    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> Q = cst_matrices(x, np.array([[0, 1, 2]]), 1.0, 1.0, 0.0)[0]
    >>> s = np.array([0.01, 0.01, 0.0])
    >>> round(float(s @ Q @ s / 2), 12)
    2.5e-05
    """
    x = np.asarray(x, dtype=float)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    p0, p1, p2 = x[t[:, 0]], x[t[:, 1]], x[t[:, 2]]
    nrm = np.cross(p1 - p0, p2 - p0)
    a2 = np.linalg.norm(nrm, axis=1)
    if (a2 <= 0).any():
        raise ValueError(f"triangle {int(np.flatnonzero(a2 <= 0)[0])} is degenerate")
    ex = (p1 - p0) / np.linalg.norm(p1 - p0, axis=1)[:, None]
    ey = np.cross(nrm / a2[:, None], ex)
    V = np.empty((len(t), 3, 3))
    for k, (i, j) in enumerate(EDGE_PAIRS):
        d = x[t[:, j]] - x[t[:, i]]
        dx, dy = np.einsum("ij,ij->i", d, ex), np.einsum("ij,ij->i", d, ey)
        V[:, k] = np.column_stack([dx * dx, dy * dy, dx * dy])
    Vi = np.linalg.inv(V)
    C = _plane_stress(young, poisson)
    return (0.5 * a2 * float(thickness))[:, None, None] * (np.transpose(Vi, (0, 2, 1)) @ C @ Vi)


def cst_terms(x: np.ndarray, triangles: np.ndarray, Q: np.ndarray, rest_sq: np.ndarray, *,
              hessian: bool = True):
    """Energies, gradients and Hessians of constant-strain triangles (module notes).

    Parameters
    ----------
    x : (V, 3) float
        Current positions, m.
    triangles : (T, 3) int
    Q : (T, 3, 3) float
        From :func:`cst_matrices`.
    rest_sq : (T, 3) float
        Reference squared edge lengths (edges :data:`EDGE_PAIRS`), m^2.
    hessian : bool

    Returns
    -------
    energy : (T,) float, J
    grad : (T, 9) float
        d energy / d (x_0, x_1, x_2), N.
    hess : (T, 9, 9) float or None

    Examples
    --------
    Rigid motions store nothing:

    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> tri = np.array([[0, 1, 2]])
    >>> Q = cst_matrices(x, tri, 1.0, 1.0, 0.3)
    >>> r = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.]])
    >>> e, g, _ = cst_terms(x @ r.T + 5, tri, Q, np.array([[1.0, 2.0, 1.0]]))
    >>> float(abs(e[0])) < 1e-24, bool(np.abs(g).max() < 1e-12)
    (True, True)
    """
    x = np.asarray(x, dtype=float)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    nt = len(t)
    G = np.zeros((nt, 3, 9))
    s = np.empty((nt, 3))
    for k, (i, j) in enumerate(EDGE_PAIRS):
        u = x[t[:, j]] - x[t[:, i]]
        s[:, k] = 0.5 * (np.einsum("ij,ij->i", u, u) - rest_sq[:, k])
        G[:, k, 3 * i:3 * i + 3] = -u
        G[:, k, 3 * j:3 * j + 3] = u
    qs = np.einsum("tkl,tl->tk", Q, s)
    energy = 0.5 * np.einsum("tk,tk->t", s, qs)
    grad = np.einsum("tk,tkd->td", qs, G)
    if not hessian:
        return energy, grad, None
    hess = np.einsum("tkd,tkl,tle->tde", G, Q, G)
    eye = np.eye(3)
    for k, (i, j) in enumerate(EDGE_PAIRS):
        c = qs[:, k, None, None] * eye
        hess[:, 3 * i:3 * i + 3, 3 * i:3 * i + 3] += c
        hess[:, 3 * j:3 * j + 3, 3 * j:3 * j + 3] += c
        hess[:, 3 * i:3 * i + 3, 3 * j:3 * j + 3] -= c
        hess[:, 3 * j:3 * j + 3, 3 * i:3 * i + 3] -= c
    return energy, grad, hess
