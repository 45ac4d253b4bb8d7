"""Plate bending of a flex: which Kirchhoff plate a sheet of hinge energies is.

A flat interior edge of MuJoCo's flex bends through a 4 x 4 block ``B`` on its stencil
``(a, b, c, d)`` (edge, then flaps) applied to every coordinate.  At a flat rest the block
must annihilate the constant and the two linear coordinate vectors (else it pushes the flat
sheet in its plane), which leaves ``B = k s s'`` with ``s`` the unique stencil vector that
annihilates affine functions: the linearised fold angle (:func:`hinge_vectors`).  For a
small deflection ``w`` of a flat sheet the edge's energy is ``k (s . w)^2 / 2``; for a
uniform curvature field ``w = x' K x / 2`` it is ``s . w = M : K / 2`` with the edge's
curvature moment ``M = sum_i s_i x_i x_i'`` (:func:`curvature_moments`).  In the edge's frame
(``a = (0, 0)``, ``b = (L, 0)``, ``c = (p, h)``, ``d = (q, -k)``)

    ``M = [[p (p - L) / h + q (q - L) / k,  p - q], [p - q,  h + k]]``,

whose trace ``L (cot gamma_c + cot gamma_d)`` is the cotangent weight of the edge.  A sheet
bent to a uniform ``K`` therefore stores ``sum_e k_e (M_e : K)^2 / 8``: a sum of rank-one
forms in the three components of ``K``.  A plate of rigidity ``D`` and Poisson ratio ``nu``
stores ``A D / 2 [nu tr(K)^2 + (1 - nu) |K|^2]``.  Only the scalars ``k_e`` are free, so
which ``(D, nu)`` the affine fields of a mesh represent is a property of its geometry
(docs/science.md, "Plate bending of the flex"):

* an equilateral mesh: isotropic only with equal ``k_e``, and then ``nu = -1/3`` (MuJoCo's
  ``k_e = D |e|^2 / (A_1 + A_2)`` is that choice and gives ``D`` exactly, with that ``nu``);
* square cells with alternating diagonals, and square cells split by both diagonals: exactly
  ``nu = 0`` for the affine field (axis edges carry no ``K_xx K_yy`` coupling, the diagonals
  only twist), but these meshes relax (below);
* square cells with one diagonal direction: no isotropic plate at all (the axis edges couple
  ``K_yy`` with the twist).

Those are the forms of the affine field.  The sheet is free to relax: its vertices take the
deflection of least energy, and on a mesh with more than one vertex per cell that lowers the
energy (:func:`effective_bending_form` measures it).  A lower bound holds on every mesh: the
fold angles ``theta_e`` of a piecewise-linear ``w`` give its mean Hessian ``A K = sum_e
theta_e L_e n_e n_e'``, and minimising ``sum_e k_e theta_e^2 / 2`` under that constraint alone
gives the form ``(sum_e (L_e^2 / k_e) r_e r_e' / A)^-1`` with ``r_e = (n_x^2, n_y^2, n_x
n_y)`` (:func:`hinge_bound_form`).  For any weights whose form is isotropic, that bound is a
plate with ``nu = -1/3`` exactly (the fourth moment of the edge normals is isotropic, with
bulk and shear compliances in the ratio 2 : 1).  On the equilateral lattice, on square cells
with alternating diagonals (with equal ``k_e``) and on the package's refined meshes the
relaxed sheet attains the bound: a hinge sheet is a ``nu = -1/3`` plate.  MuJoCo's
``k_e = D |e|^2 / (A_1 + A_2)`` gives the rigidity ``D`` itself there.

No choice of ``k_e >= 0`` gives the material's ``nu``.  What can be chosen is the rigidity:
:func:`plate_rigidity_factor` scales ``D`` so that cylindrical bending (rigidity ``D``) and a
strip with free edges (``E t^3 / 12 = D (1 - nu^2)``) are off by reciprocal factors, both
within 5 % for ``0.141 <= |nu| <= 0.440`` (:func:`plate_bending_error`).

Examples
--------
The hinge vector of a flat stencil annihilates affine functions and measures the fold angle:

>>> x = np.array([[[0., 0], [1, 0], [0.4, 0.8], [0.7, -0.5]]])
>>> s = hinge_vectors(x)
>>> bool(np.abs(s[0] @ np.column_stack([np.ones(4), x[0]])).max() < 1e-12)
True
>>> curvature_moments(x)[0].round(6).tolist()
[[-0.72, -0.3], [-0.3, 1.3]]
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "MESH_POISSON",
    "PLATE_RTOL_NU_RANGE",
    "PlateBendingWarning",
    "balanced_rigidity",
    "bending_form",
    "curvature_moments",
    "effective_bending_form",
    "elastic_sheet_rigidity_factor",
    "hinge_bound_form",
    "hinge_deflection",
    "hinge_vectors",
    "plate_bending_error",
    "plate_bending_warning",
    "plate_form",
    "plate_rigidity_factor",
    "stencil_frames",
]

#: The Poisson ratio of a sheet of hinge energies (the module docstring).
MESH_POISSON = -1.0 / 3.0
#: ``|nu|`` for which both strip references are met within 5 % (:func:`plate_bending_error`).
PLATE_RTOL_NU_RANGE = (0.141, 0.440)


def stencil_frames(stencils: np.ndarray) -> np.ndarray:
    """Coordinates (N, 4, 2) of planar stencils in their edge frame.

    Parameters
    ----------
    stencils : (N, 4, 2) or (N, 4, 3) float
        ``[a, b, c, d]``: the edge, then the flap on its left and the flap on its right
        (any order of the flaps: the frame puts ``c`` at positive height).

    Returns
    -------
    (N, 4, 2) float
        ``a = (0, 0)``, ``b = (L, 0)``, ``c = (p, h)`` with ``h > 0``, ``d = (q, -k)``.
    """
    x = np.asarray(stencils, dtype=float)
    if x.shape[-1] == 2:
        x = np.concatenate([x, np.zeros(x.shape[:-1] + (1,))], axis=-1)
    r = x - x[:, :1]
    length = np.linalg.norm(r[:, 1], axis=1)
    u = r[:, 1] / length[:, None]
    pc = np.einsum("ni,ni->n", r[:, 2], u)
    nc = r[:, 2] - pc[:, None] * u
    h = np.linalg.norm(nc, axis=1)
    n = nc / h[:, None]
    out = np.empty(x.shape[:2] + (2,))
    out[..., 0] = np.einsum("nvi,ni->nv", r, u)
    out[..., 1] = np.einsum("nvi,ni->nv", r, n)
    return out


def hinge_vectors(stencils: np.ndarray) -> np.ndarray:
    """Linearised fold angle ``s`` (N, 4) of flat stencils: ``theta = s . w`` for small ``w``.

    With the edge frame of :func:`stencil_frames`: ``s_c = 1 / h``, ``s_d = 1 / k``,
    ``s_a = -(1 - p/L)/h - (1 - q/L)/k``, ``s_b = -(p/L)/h - (q/L)/k`` (each face's slope
    across the edge, summed; positive when both flaps rise, a valley).  ``s`` annihilates
    ``1``, ``x`` and ``y``.  MuJoCo's cotangent vector of the same stencil is ``-L s``.
    """
    y = stencil_frames(stencils)
    length = y[:, 1, 0]
    p, h = y[:, 2, 0], y[:, 2, 1]
    q, k = y[:, 3, 0], -y[:, 3, 1]
    s = np.empty((len(y), 4))
    s[:, 2] = 1.0 / h
    s[:, 3] = 1.0 / k
    s[:, 0] = -(1 - p / length) / h - (1 - q / length) / k
    s[:, 1] = -(p / length) / h - (q / length) / k
    return s


def curvature_moments(stencils: np.ndarray, frame: np.ndarray | None = None) -> np.ndarray:
    """Curvature moments ``M_e = sum_i s_i x_i x_i'`` (N, 2, 2): ``s . w = M_e : K / 2``.

    Parameters
    ----------
    stencils : (N, 4, 2) or (N, 4, 3) float
        Planar stencils (see :func:`stencil_frames`).
    frame : (N, 3, 2) float, optional
        An orthonormal in-plane basis per stencil: ``M`` is returned in it (default: the
        global ``x, y`` of 2D stencils, the edge frame of 3D ones).
    """
    x = np.asarray(stencils, dtype=float)
    s = hinge_vectors(x)
    if frame is None and x.shape[-1] == 2:
        r = x - x[:, :1]
    elif frame is None:
        r = stencil_frames(x)
    else:
        r = np.einsum("nvi,nij->nvj", x - x[:, :1], np.asarray(frame, dtype=float))
    return np.einsum("nv,nvi,nvj->nij", s, r, r)


def _g(moments: np.ndarray) -> np.ndarray:
    """(N, 3): ``theta = g . (K_xx, K_yy, K_xy)`` from curvature moments (N, 2, 2)."""
    m = np.asarray(moments, dtype=float)
    return np.column_stack([m[:, 0, 0] / 2, m[:, 1, 1] / 2, m[:, 0, 1]])


def bending_form(moments: np.ndarray, k: np.ndarray) -> np.ndarray:
    """The (3, 3) form ``Q`` of edges with hinge stiffness ``k`` under uniform curvature.

    The energy of the affine-curvature field ``w = x' K x / 2`` is ``kappa' Q kappa / 2``
    with ``kappa = (K_xx, K_yy, K_xy)``: ``Q = sum_e k_e g_e g_e'``.
    """
    g = _g(moments)
    return np.einsum("n,ni,nj->ij", np.asarray(k, dtype=float), g, g)


def plate_form(d_plate: float, nu: float, area: float = 1.0) -> np.ndarray:
    """Kirchhoff's (3, 3) form: ``area D [[1, nu, 0], [nu, 1, 0], [0, 0, 2 (1 - nu)]]``.

    >>> plate_form(2.0, 0.25).tolist()
    [[2.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 3.0]]
    """
    return area * d_plate * np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, 2 * (1 - nu)]])


def balanced_rigidity(d_plate: float, nu: float, nu_mesh: float) -> float:
    """The rigidity ``D*`` of a ``nu_mesh`` plate closest to a ``(D, nu)`` plate.

    Two isotropic forms differ by their bulk (``tr K``) and shear (deviatoric) moduli,
    ``D (1 + nu)`` and ``D (1 - nu)``; ``D* = D sqrt((1 - nu^2) / (1 - nu_mesh^2))`` makes
    the two energy ratios reciprocal, so the largest relative energy error over all
    curvature states is as small as it can be.  It also splits the error evenly between
    cylindrical bending (rigidity ``D``) and a strip with free edges (``D (1 - nu^2)``).

    >>> round(balanced_rigidity(1.0, 0.3, 0.0), 6)
    0.953939
    """
    return float(d_plate) * math.sqrt((1 - nu**2) / (1 - nu_mesh**2))


def plate_rigidity_factor(nu: float) -> float:
    """Factor on ``D`` for the panel hinges of an elastic sheet of Poisson ratio ``nu``.

    ``sqrt(9 (1 - nu^2) / 8)``: :func:`balanced_rigidity` against the sheet's ``nu = -1/3``.

    >>> round(plate_rigidity_factor(1 / 3), 12), round(plate_rigidity_factor(0.0), 4)
    (1.0, 1.0607)
    """
    return balanced_rigidity(1.0, nu, MESH_POISSON)


class PlateBendingWarning(UserWarning):
    """The elastic sheet's material Poisson ratio is out of the hinge sheet's reach."""


def elastic_sheet_rigidity_factor(nu: float) -> float:
    """:func:`plate_rigidity_factor`, warning (:class:`PlateBendingWarning`) when the sheet
    misses plate theory by more than 5 % (:func:`plate_bending_warning`)."""
    import warnings

    msg = plate_bending_warning(nu)
    if msg is not None:
        warnings.warn(msg, PlateBendingWarning, stacklevel=3)
    return plate_rigidity_factor(nu)


def plate_bending_warning(nu: float, rtol: float = 0.05) -> str | None:
    """A one-line warning when a hinge sheet misses plate theory by more than ``rtol``.

    >>> plate_bending_warning(0.3) is None
    True
    >>> plate_bending_warning(0.0)[:40]
    'material.poisson 0: the elastic sheet be'
    """
    e = plate_bending_error(nu, MESH_POISSON)
    if max(abs(e["cylinder"]), abs(e["free_strip"])) <= rtol:
        return None
    return (f"material.poisson {nu:g}: the elastic sheet bends as a plate of Poisson ratio "
            f"-1/3 (MuJoCo's per-edge bending cannot take another); its rigidity is balanced, "
            f"so cylindrical bending is off by {100 * e['cylinder']:+.1f} % and a strip with "
            f"free edges by {100 * e['free_strip']:+.1f} % (within {100 * rtol:g} % for "
            f"{PLATE_RTOL_NU_RANGE[0]} <= |nu| <= {PLATE_RTOL_NU_RANGE[1]}; no mesh refinement "
            "or diagonal pattern changes this)")


def plate_bending_error(nu: float, nu_mesh: float = MESH_POISSON) -> dict:
    """Relative errors of a ``nu_mesh`` sheet fitted with :func:`balanced_rigidity`.

    Returns ``worst`` (the largest energy error over all curvature states), ``cylinder``
    (cylindrical bending against ``D``) and ``free_strip`` (a strip with free long edges
    against ``E t^3 / 12``), each as stiffness ratio minus one.

    >>> e = plate_bending_error(0.3, 0.0)
    >>> round(e["cylinder"], 4), round(e["free_strip"], 4), round(e["worst"], 4)
    (-0.0461, 0.0483, 0.3628)
    """
    r = balanced_rigidity(1.0, nu, nu_mesh)
    bulk = r * (1 + nu_mesh) / (1 + nu)
    shear = r * (1 - nu_mesh) / (1 - nu)
    return {"cylinder": r - 1.0, "free_strip": r * (1 - nu_mesh**2) / (1 - nu**2) - 1.0,
            "worst": max(bulk, shear, 1 / bulk, 1 / shear) - 1.0}


def hinge_bound_form(vertices: np.ndarray, stencils: np.ndarray, k: np.ndarray,
                     area: float) -> np.ndarray:
    """The lower bound (3, 3) on the relaxed bending form of hinges, per unit ``area``.

    ``(sum_e (L_e^2 / k_e) r_e r_e' / area)^-1``, ``r_e = (n_x^2, n_y^2, n_x n_y)``, ``n_e``
    the edge's in-plane normal (module docstring): the fold angles constrained only by the
    mean Hessian they produce.

    >>> x = np.array([[0., 0], [1, 0], [0.5, 0.8], [0.5, -0.8], [0, 1], [1, 1]])
    >>> st = np.array([[0, 1, 2, 3], [0, 2, 4, 1], [1, 2, 0, 5]])
    >>> hinge_bound_form(x, st, np.ones(3), 1.0).shape
    (3, 3)
    """
    xv = np.asarray(vertices, dtype=float)[:, :2]
    st = np.asarray(stencils, dtype=np.int64)
    e = xv[st[:, 1]] - xv[st[:, 0]]
    length2 = np.sum(e**2, axis=1)
    n = np.column_stack([-e[:, 1], e[:, 0]]) / np.sqrt(length2)[:, None]
    r = np.column_stack([n[:, 0] ** 2, n[:, 1] ** 2, n[:, 0] * n[:, 1]])
    comp = np.einsum("n,ni,nj->ij", length2 / np.asarray(k, dtype=float), r, r) / area
    return np.linalg.inv(comp)


def effective_bending_form(vertices: np.ndarray, triangles: np.ndarray, stencils: np.ndarray,
                           k: np.ndarray, *, margin: float,
                           count_margin: float | None = None) -> np.ndarray:
    """The (3, 3) bending form per unit area of a flat mesh patch, fluctuations relaxed.

    For six curvature fields ``w = x' K x / 2`` the vertices within ``margin`` of the
    patch's boundary vertices are held at ``w`` and the others take the deflection that
    minimises the hinge energy ``sum_e k_e (s_e . w)^2 / 2`` (a linear solve); the energy of
    the triangles farther than ``count_margin`` (default ``2 margin``) from the boundary
    (each edge lends half its energy to each of its triangles), over their area, gives the
    form.  On a lattice with one vertex per cell the affine field is already the minimiser
    and this equals :func:`bending_form` per area.  Elsewhere the held rim keeps the
    fluctuations from relaxing fully near it, and the form falls towards the periodic
    (homogenised) one as the patch grows (algebraically: 6 % above it on a 12-cell square
    with alternating diagonals, 2 % on 24 cells).

    Parameters
    ----------
    vertices : (V, 2) float
    triangles : (T, 3) int
    stencils : (N, 4) int
        Vertex indices ``[a, b, c, d]`` of the bending edges.
    k : (N,) float
    margin : float
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.linalg import spsolve

    xv = np.asarray(vertices, dtype=float)[:, :2]
    st = np.asarray(stencils, dtype=np.int64)
    kk = np.asarray(k, dtype=float)
    s = hinge_vectors(xv[st])
    nv = len(xv)
    lo, hi = xv.min(axis=0), xv.max(axis=0)
    tri = np.asarray(triangles, dtype=np.int64)
    half = np.sort(tri[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    uniq, times = np.unique(half, axis=0, return_counts=True)
    rim = np.unique(uniq[times == 1])
    from scipy.spatial import cKDTree

    inner = cKDTree(xv[rim]).query(xv)[0] > margin
    free = np.flatnonzero(inner)
    fixed = np.flatnonzero(~inner)
    rows = np.repeat(np.arange(len(st)), 4)
    a = coo_matrix((s.ravel(), (rows, st.ravel())), shape=(len(st), nv)).tocsr()
    h = (a.T @ coo_matrix((kk, (np.arange(len(kk)), np.arange(len(kk))))) @ a).tocsr()
    hff = h[free][:, free].tocsc()
    hfx = h[free][:, fixed]
    e1, e2 = xv[tri[:, 1]] - xv[tri[:, 0]], xv[tri[:, 2]] - xv[tri[:, 0]]
    tri_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    # each edge lends half its energy to each of its two triangles; the triangles counted
    # have all three vertices free (so their three edges are bending edges)
    edge_of = {(min(i, j), max(i, j)): e for e, (i, j) in enumerate(st[:, :2])}
    far = cKDTree(xv[rim]).query(xv)[0] > (2 * margin if count_margin is None
                                          else count_margin)
    counted = np.flatnonzero(far[tri].all(axis=1))
    tri_edges = np.array([[edge_of[(min(p, q), max(p, q))]
                           for p, q in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))]
                          for t in tri[counted]], dtype=np.int64).reshape(-1, 3)
    total_area = float(tri_area[counted].sum())
    xc = xv - 0.5 * (lo + hi)

    def energy(kap):
        kap = np.asarray(kap, dtype=float)
        w = 0.5 * np.einsum("ni,ij,nj->n", xc, kap, xc)
        w[free] = spsolve(hff, -(hfx @ w[fixed]))
        theta = a @ w
        per_edge = 0.5 * kk * theta**2
        return float(0.5 * per_edge[tri_edges].sum()) / total_area

    basis = [np.array([[1.0, 0], [0, 0]]), np.array([[0.0, 0], [0, 1]]),
             np.array([[0.0, 1], [1, 0]])]
    q = np.zeros((3, 3))
    for i in range(3):
        q[i, i] = 2 * energy(basis[i])
    for i in range(3):
        for j in range(i + 1, 3):
            q[i, j] = q[j, i] = energy(basis[i] + basis[j]) - 0.5 * (q[i, i] + q[j, j])
    return q


def hinge_deflection(vertices: np.ndarray, stencils: np.ndarray, k: np.ndarray,
                     load: np.ndarray, fixed: np.ndarray,
                     basis: np.ndarray | None = None) -> np.ndarray:
    """Small deflection ``w`` (V,) of a flat hinge sheet under a transverse load (V,).

    Minimises ``sum_e k_e (s_e . w)^2 / 2 - load . w`` with ``w = 0`` at ``fixed`` (a sparse
    linear solve): the linearisation of MuJoCo's bending force ``-(K X + b grad V)`` about a
    flat rest, where the membrane decouples (an independent fast path to the static
    equilibrium of :mod:`origami.validate.continuum`).  ``basis`` (V, r), optional,
    restricts ``w`` to ``basis @ r`` (a kinematic constraint such as ``w = w(x)``).

    >>> x = np.array([[0., 0], [1, 0], [0.5, 0.8], [0.5, -0.8]])
    >>> w = hinge_deflection(x, np.array([[0, 1, 2, 3]]), np.ones(1), np.array([0, 0, 1.0, 0]),
    ...                      np.array([0, 1, 3]))
    >>> round(float(w[2]), 6)  # k theta = F h: theta = 0.8, w = 0.64
    0.64
    """
    from scipy.sparse import coo_matrix, diags
    from scipy.sparse.linalg import spsolve

    xv = np.asarray(vertices, dtype=float)[:, :2]
    st = np.asarray(stencils, dtype=np.int64)
    s = hinge_vectors(xv[st])
    nv = len(xv)
    a = coo_matrix((s.ravel(), (np.repeat(np.arange(len(st)), 4), st.ravel())),
                   shape=(len(st), nv)).tocsr()
    h = (a.T @ diags(np.asarray(k, dtype=float)) @ a).tocsr()
    f = np.asarray(load, dtype=float)
    free = np.setdiff1d(np.arange(nv), np.asarray(fixed, dtype=np.int64))
    w = np.zeros(nv)
    if basis is None:
        w[free] = spsolve(h[free][:, free].tocsc(), f[free])
        return w
    b = np.asarray(basis, dtype=float)
    b = b.copy()
    b[np.asarray(fixed, dtype=np.int64)] = 0.0
    r = np.linalg.solve(b.T @ (h @ b), b.T @ f)
    return b @ r
