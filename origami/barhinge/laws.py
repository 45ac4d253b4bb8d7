"""Stiffness laws of the bar-and-hinge model (which formula, from where, under what assumption).

Plate rigidity ``D = E t^3 / (12 (1 - nu^2))`` (Kirchhoff plate) throughout.

Fold hinges -- Liu & Paulino (2017)
-----------------------------------
A fold of length ``L`` with stiffness per unit length ``k0`` (N m / rad / m) is a rotational
spring ``k = L k0`` (Liu & Paulino 2017, Proc. R. Soc. A 473:20170348: the rotational
stiffness is proportional to the length of the fold).  Two moment laws:

* ``"linear"``: ``M = k (rho - rho0)``.
* ``"cosine"``: ``E = k (1 - cos(rho - rho0))``, ``M = k sin(rho - rho0)``: the law of the
  MuJoCo sheet's fold springs (:mod:`origami.sim.build`), offered so that the two models can
  be compared with the same spring; it equals ``"linear"`` to second order in ``rho - rho0``.
* ``"enhanced"``: Liu & Paulino's enhanced linear law, linear for
  ``|rho| <= rho1`` and stiffening to infinity as a fold closes flat, so that panels cannot
  pass through each other.  Written for the signed fold angle ``rho`` (0 flat, +-pi folded
  flat; their dihedral angle is ``theta = pi -+ rho`` with ``theta1 = pi - rho1``): for
  ``rho > rho1``, with ``c = 2 (pi - rho1) / pi`` and ``u = (rho - rho1) / c``,

      M = k (rho1 - rho0) + k c tan(u),        dM/drho = k sec^2(u),
      E = k (rho1 - rho0)^2 / 2 + k (rho1 - rho0)(rho - rho1) - k c^2 ln cos(u),

  and the mirror image for ``rho < -rho1``.  ``M`` and ``dM/drho`` are continuous at
  ``rho1`` (``tan 0 = 0``, ``sec^2 0 = 1``) and ``E -> infinity`` as ``rho -> +-pi``.

Fold stiffness from the material: Filipov, Liu, Tachi, Schenk & Paulino (2017), Int. J. Solids
Struct. 124:26-45, model a crease as a strip of plate of width ``L*``:
``k0 = D / L*`` (:func:`fold_stiffness_per_length`).  ``L*`` is a property of the crease, not
of the material; Filipov et al. fit it to experiments.  The scenes' fold springs (N m/rad per
fold edge) can be given directly instead (``fold_k`` of
:func:`~origami.barhinge.model.barhinge_model`).

Panel bending -- Filipov et al. (2017)
--------------------------------------
A quadrilateral panel is split along its shorter diagonal (their N4B5 model); the diagonal is
a bending hinge of stiffness (fitted to shell finite-element analyses of
square and skew panels)

    k_B = C_B D (d / t)^(1/3),   C_B = 0.55,

with ``d`` the length of that diagonal (:func:`panel_bending_stiffness`).  The ``1/3`` power
captures that a thin panel bends over a band whose width grows with ``(d/t)^(1/3)``.
Caution: the paper is not in the project's shared papers and ``C_B = 0.55`` was written from
its N4B5 model as published; one public implementation of the N5B8 model uses
``0.441 D (L/t)^(1/3)`` with ``L`` the panel side instead.  The paper's text could not be
read here (only its title page is reachable through the search tool), so neither ``0.55``
nor the shell cases it was fitted to were checked against it.  Check ``C_B`` against the paper
before relying on absolute panel stiffness; the validation cases here use stiffened panels
(``panel_factor``).  What can be derived: by dimensional analysis a hinge standing for a
Kirchhoff plate in pure (developable) bending is ``D`` times a function of the in-plane shape
only, with no ``(d/t)^(1/3)``; the power is Filipov et al.'s fit to non-developable panel
bending (a band of width ~ ``t^(1/3) d^(2/3)``), and ``C_B`` is a fitted number that cannot
be derived.  This package also gives flat (``F``) pattern edges this law (with ``d`` their
length).  Tested (``tests/barhinge/test_barhinge_panels.py``): a cantilever strip of
square panels under a tip load matches the hand formula of its hinges exactly, and against
Kirchhoff's ``P L^3 / (3 D b)`` its deflection ratio falls as ``(a/t)^(-1/3)``: about 1 at
``a/t = 30``, 0.45 at 300, 0.30 at 1000 (8 panels) -- for developable bending of thin
panels the law is stiffer than the plate.

Bars -- a truss matched to the plane-stress stiffness of each triangle (derived here)
------------------------------------------------------------------------------------
(The exact alternative, ``barhinge_model(..., in_plane="cst")``, replaces the bars by
plane-stress constant-strain triangles: :mod:`origami.barhinge.membrane`.)

Filipov et al. give bar areas for rectangular-ish N5B8/N4B5 panels.  For triangulated panels
of any shape this package matches, triangle by triangle, the in-plane stiffness of the truss
to that of a constant-strain plane-stress triangle (:func:`triangle_bar_stiffness`).  Under a
uniform strain ``eps`` (Voigt ``(e_xx, e_yy, g_xy)``) a bar of direction ``(c, s)`` and length
``l`` stretches by ``l v.eps`` with ``v = (c^2, s^2, c s)``, so the triangle's three bars store
``eps' (sum_i w_i v_i v_i') eps / 2`` with ``w_i = k_i l_i^2``, and the plate stores
``eps' (A t C) eps / 2`` with ``C = E/(1 - nu^2) [[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu)/2]]``.
The ``w_i >= 0`` solve the six equations ``sum_i w_i v_i v_i' = A t C`` in the least-squares
sense (non-negative least squares).  Three weights cannot match six entries in general; the
match is exact for an equilateral triangle at ``nu = 1/3`` (then ``w_i = E t A``), the
classical triangular-lattice result, and the residual is returned so that a user sees how far
a mesh is from it.  A bar shared by two triangles sums their contributions.
:func:`truss_plate_ratio` gives the whole range of the mismatch: the generalised eigenvalues
of ``(sum w v v', A t C)``, the truss's energy over the plate's for every uniform strain.  On
the Kresling cell of the validation (triangles of 26.7, 47.8 and 105.5 deg) they span
0.033-1.7: the truss is up to 30x softer than the plane-stress membrane in its softest strain
mode, and along the bar-and-hinge snap path the plane-stress energy of the same shapes is
~17x the bars' (``tests/barhinge/test_barhinge_membrane.py``) -- why the MuJoCo elastic sheet
(a constant-strain plane-stress membrane, checked against ``E t w`` in
:mod:`origami.validate.continuum`) needs several times the bar-and-hinge force to snap.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls

__all__ = [
    "FILIPOV_CB",
    "fold_moment",
    "fold_stiffness_per_length",
    "panel_bending_stiffness",
    "plate_rigidity",
    "triangle_bar_stiffness",
    "truss_plate_ratio",
]

#: Filipov et al. (2017) panel-bending coefficient ``C_B``.
FILIPOV_CB: float = 0.55


def plate_rigidity(young: float, thickness: float, poisson: float) -> float:
    """``D = E t^3 / (12 (1 - nu^2))``, N m.

    >>> plate_rigidity(12.0, 1.0, 0.0)
    1.0
    """
    return float(young) * float(thickness) ** 3 / (12.0 * (1.0 - float(poisson) ** 2))


def fold_stiffness_per_length(young: float, thickness: float, poisson: float,
                              crease_width: float) -> float:
    """Filipov et al.'s fold stiffness per unit length ``k0 = D / L*`` (N m/rad per m).

    >>> fold_stiffness_per_length(12.0, 1.0, 0.0, 0.5)
    2.0
    """
    if crease_width <= 0:
        raise ValueError(f"crease_width must be > 0, got {crease_width!r}")
    return plate_rigidity(young, thickness, poisson) / float(crease_width)


def panel_bending_stiffness(young: float, thickness: float, poisson: float,
                            diagonal: np.ndarray, coefficient: float = FILIPOV_CB) -> np.ndarray:
    """Filipov et al.'s panel-bending hinge ``k_B = C_B D (d/t)^(1/3)`` (N m/rad).

    Parameters
    ----------
    diagonal : (n,) float
        Lengths of the bending diagonals, m.

    Examples
    --------
    >>> float(panel_bending_stiffness(12.0, 1.0, 0.0, np.array([8.0]))[0])
    1.1
    """
    d = np.asarray(diagonal, dtype=float)
    return coefficient * plate_rigidity(young, thickness, poisson) * (d / thickness) ** (1 / 3)


def triangle_bar_stiffness(p: np.ndarray, young: float, thickness: float, poisson: float):
    """Bar stiffnesses of one triangle matched to its plane-stress stiffness (module notes).

    Parameters
    ----------
    p : (3, 2) or (3, 3) float
        The triangle's corners (any orientation in space).

    Returns
    -------
    k : (3,) float
        Axial stiffness (N/m) of the edges ``(0,1), (1,2), (2,0)``.
    residual : float
        Relative mismatch ``|sum w v v' - A t C| / |A t C|`` (Frobenius), 0 when exact.

    Examples
    --------
    An equilateral triangle at ``nu = 1/3`` matches exactly, with ``k l^2 = E t A``:

    >>> p = np.array([[0, 0], [1, 0], [0.5, np.sqrt(3) / 2]])
    >>> k, r = triangle_bar_stiffness(p, 1.0, 1.0, 1 / 3)
    >>> np.allclose(k, np.sqrt(3) / 4, rtol=1e-12), r < 1e-12
    (True, True)
    """
    p = np.asarray(p, dtype=float)
    if p.shape[1] == 2:
        p = np.column_stack([p, np.zeros(3)])
    u1 = p[1] - p[0]
    u2 = p[2] - p[0]
    nrm = np.cross(u1, u2)
    area = 0.5 * float(np.linalg.norm(nrm))
    if area <= 0:
        raise ValueError("degenerate triangle (zero area)")
    ex = u1 / np.linalg.norm(u1)
    ey = np.cross(nrm / (2 * area), ex)
    edges = [(0, 1), (1, 2), (2, 0)]
    rows = []
    lengths = []
    for a, b in edges:
        d = p[b] - p[a]
        ln = float(np.linalg.norm(d))
        c, s = d @ ex / ln, d @ ey / ln
        v = np.array([c * c, s * s, c * s])
        vv = np.outer(v, v)
        rows.append(vv[np.triu_indices(3)])
        lengths.append(ln)
    nu = float(poisson)
    C = young / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    target = (area * thickness * C)[np.triu_indices(3)]
    M = np.array(rows).T  # 6 x 3
    w, _ = nnls(M, target)
    res = float(np.linalg.norm(M @ w - target) / np.linalg.norm(target))
    return w / np.asarray(lengths) ** 2, res


def truss_plate_ratio(p: np.ndarray, young: float, thickness: float,
                      poisson: float) -> np.ndarray:
    """Truss energy over plane-stress energy of one triangle, over all uniform strains.

    Parameters
    ----------
    p : (3, 2) or (3, 3) float
        The triangle's corners.

    Returns
    -------
    (3,) float
        Generalised eigenvalues of ``(sum_i w_i v_i v_i', A t C)`` (module notes), ascending:
        1 everywhere when the bars of :func:`triangle_bar_stiffness` match exactly.

    Examples
    --------
    >>> p = np.array([[0, 0], [1, 0], [0.5, np.sqrt(3) / 2]])
    >>> np.allclose(truss_plate_ratio(p, 1.0, 1.0, 1 / 3), 1.0, rtol=1e-9)
    True
    """
    from scipy.linalg import eigh

    p = np.asarray(p, dtype=float)
    if p.shape[1] == 2:
        p = np.column_stack([p, np.zeros(3)])
    k, _ = triangle_bar_stiffness(p, young, thickness, poisson)
    u1, u2 = p[1] - p[0], p[2] - p[0]
    nrm = np.cross(u1, u2)
    area = 0.5 * float(np.linalg.norm(nrm))
    ex = u1 / np.linalg.norm(u1)
    ey = np.cross(nrm / (2 * area), ex)
    truss = np.zeros((3, 3))
    for (a, b), kk in zip(((0, 1), (1, 2), (2, 0)), k, strict=True):
        d = p[b] - p[a]
        ln = float(np.linalg.norm(d))
        c, s = d @ ex / ln, d @ ey / ln
        v = np.array([c * c, s * s, c * s])
        truss += kk * ln**2 * np.outer(v, v)
    nu = float(poisson)
    C = young / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    return eigh(truss, area * thickness * C, eigvals_only=True)


def fold_moment(rho: np.ndarray, rest: np.ndarray, k: np.ndarray, *, law: str = "linear",
                limit: float = np.radians(135.0)):
    """Energy, moment and tangent stiffness of fold/panel hinges (module notes).

    Parameters
    ----------
    rho, rest, k : (H,) float
        Fold angle, rest angle (rad, valley +) and stiffness (N m/rad).
    law : {"linear", "cosine", "enhanced"}
    limit : float
        ``rho1`` of the enhanced law (rad, in (0, pi)); ignored by the others.

    Returns
    -------
    energy, moment, stiffness : (H,) float
        ``E``, ``dE/drho`` and ``d2E/drho2``; ``inf`` energy where an enhanced fold has
        reached +-pi.

    Examples
    --------
    >>> e, m, s = fold_moment(np.array([0.5]), np.array([0.0]), np.array([2.0]))
    >>> float(e[0]), float(m[0]), float(s[0])
    (0.25, 1.0, 2.0)
    """
    rho = np.asarray(rho, dtype=float)
    rest = np.broadcast_to(np.asarray(rest, dtype=float), rho.shape)
    k = np.broadcast_to(np.asarray(k, dtype=float), rho.shape)
    d = rho - rest
    energy = 0.5 * k * d**2
    moment = k * d
    stiff = np.array(k, dtype=float, copy=True)
    if law == "linear":
        return energy, moment, stiff
    if law == "cosine":
        return k * (1.0 - np.cos(d)), k * np.sin(d), k * np.cos(d)
    if law != "enhanced":
        raise ValueError(f"law must be 'linear', 'cosine' or 'enhanced', got {law!r}")
    r1 = float(limit)
    if not 0 < r1 < np.pi:
        raise ValueError(f"limit must be in (0, pi), got {limit!r}")
    c = 2.0 * (np.pi - r1) / np.pi
    for sgn in (1.0, -1.0):
        m = sgn * rho > r1
        if not m.any():
            continue
        edge = sgn * r1
        u = (rho[m] - edge) / c
        with np.errstate(invalid="ignore", divide="ignore"):
            cu = np.cos(u)
            energy[m] = (0.5 * k[m] * (edge - rest[m]) ** 2 + k[m] * (edge - rest[m])
                         * (rho[m] - edge) - k[m] * c**2 * np.log(np.where(cu > 0, cu, 0.0)))
            moment[m] = k[m] * (edge - rest[m]) + k[m] * c * np.tan(u)
            stiff[m] = k[m] / cu**2
        bad = np.abs(u) >= np.pi / 2
        if bad.any():
            idx = np.flatnonzero(m)[bad]
            energy[idx] = np.inf
            moment[idx] = np.inf * sgn
            stiff[idx] = np.inf
    return energy, moment, stiff
