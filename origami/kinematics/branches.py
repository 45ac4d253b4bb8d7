r"""Branches of a flat triangulated sheet: second-order constraints and their real solutions.

Second-order constraints (Chen & Santangelo, PRX 2018; Santangelo's review, Eq. 4)
-----------------------------------------------------------------------------------
Let the flat sheet have positions ``X_n`` in the plane and move along
``x_n(t) = X_n + t (u1_n + h_n z) + t^2 u2_n + ...``.  Keeping the length of bar
``e = (n, m)``, ``d_e = X_n - X_m``, to second order gives

* order ``t``:   ``d_e . (u1_n - u1_m) = 0`` -- the vertical velocities ``h`` are free, and
  the in-plane ``u1`` is a planar rigid motion (a triangulated disk is rigid in its plane;
  its second-order effect is absorbed by a uniform contraction in ``u2``);
* order ``t^2``: ``2 d_e . (u2_n - u2_m) = -(h_n - h_m)^2``, i.e. ``R_2D u2 = -q(h)/2``.

This linear system for ``u2`` is solvable exactly when ``q(h)`` is orthogonal to the left
kernel of the in-plane rigidity matrix ``R_2D``, the *self-stresses* ``omega``
(``sum_m omega_nm (X_n - X_m) = 0`` at every vertex).  Hence one quadratic form per
independent self-stress,

    Q_k(h) = sum_e omega^k_e (h_n - h_m)^2 = 0,

and a flat triangulated disk has exactly ``V_i`` of them (``E - (2V - 3)``; ``V_i + 3h``
with ``h`` holes).  Each ``Q_k`` vanishes on the affine heights ``a + b x + c y`` (the
rigid rotations out of the plane) and is blind to them in its polarisation (equilibrium:
``sum_e omega_e d_e d_e^T = 0``), so the constraints live on the quotient of the heights
by the affine functions, of dimension ``V - 3 = V_b + V_i - 3``.

Counting branches
-----------------
For ``V_b = 4`` the quotient has dimension ``V_i + 1``: ``V_i`` homogeneous quadrics on the
projective space ``P^{V_i}``, generically finitely many points -- at most ``2^{V_i}``
(Bezout), each a *line* of first-order motions ``h`` through the flat state.  Every line
gives two *rays* ``+h`` and ``-h`` (a branch and its mirror image, the sheet turned over).
:func:`second_order_branches` finds every complex solution by total-degree homotopy continuation
(2^{V_i} paths, gamma trick), keeps the real ones, and cross-checks them with Newton's
method from random starts on the sphere.  The published statement (review, after Eq. 4)
is that there are ``2^{V_i - 1}`` solutions; ``lines``, ``rays``, ``complex_solutions`` and
the Bezout number are reported side by side so that the claim can be compared with what
is computed (see the tests and the report for what was found).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from origami.errors import KinematicsError
from origami.kinematics.rigidity import check_arrays, rigidity_matrix
from origami.tolerances import GEOMETRY_RTOL

__all__ = [
    "BranchResult",
    "SecondOrderSystem",
    "branch_fold_angles",
    "pattern_second_order_branches",
    "second_order_branches",
    "second_order_constraints",
    "second_order_system",
    "self_stresses",
]


@dataclasses.dataclass(frozen=True)
class SecondOrderSystem:
    """The quadratic constraints of a flat framework.

    Attributes
    ----------
    quadrics : (k, V, V) float
        ``Q_k`` in vertex heights (symmetric; ``h^T Q_k h = sum_e omega_e (h_n - h_m)^2``).
    basis : (V, d) float
        Orthonormal basis of the heights orthogonal to the affine functions
        (``d = V - 3``).
    reduced : (k, d, d) float
        ``basis^T Q_k basis``.
    stresses : (k, E) float
        Orthonormal basis of the self-stresses of the in-plane framework.
    singular_gap : float
        Smallest nonzero over largest singular value of ``R_2D`` (conditioning of the
        stress basis).
    """

    quadrics: np.ndarray
    basis: np.ndarray
    reduced: np.ndarray
    stresses: np.ndarray
    singular_gap: float


def _flat_xy(x: np.ndarray) -> np.ndarray:
    z = x[:, 2]
    scale = float(np.ptp(x, axis=0).max()) if len(x) else 0.0
    if np.ptp(z) > GEOMETRY_RTOL * max(scale, 1e-300):
        raise KinematicsError(
            "the second-order branch analysis needs a flat state (all z equal); "
            f"z spans {np.ptp(z):.3g} for a pattern of size {scale:.3g}"
        )
    return x[:, :2] - x[:, :2].mean(axis=0)


def self_stresses(vertices, edges, *, rtol: float | None = None, max_size: int = 6000):
    """Orthonormal basis of the self-stresses of the in-plane framework of a flat sheet.

    Parameters
    ----------
    vertices : (V, 3) float, flat (z constant)
    edges : (E, 2) int
    rtol : float, optional
        Relative tolerance on singular values (default ``max(E, 2V) * eps``).
    max_size : int
        Dense SVD limit on ``min(E, 2V)``.

    Returns
    -------
    stresses : (k, E) float
        ``omega`` with ``sum_m omega_nm (X_n - X_m) = 0`` at every vertex (raw, unnormalised
        rows of ``R``).
    gap : float
        Smallest nonzero singular value over the largest.

    Examples
    --------
    A flat degree-4 vertex (one interior vertex) has one self-stress:

    >>> x = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    >>> e = [[0, 1], [0, 2], [0, 3], [0, 4], [1, 2], [2, 3], [3, 4], [4, 1]]
    >>> w, gap = self_stresses(x, e)
    >>> w.shape
    (1, 8)
    """
    x, e = check_arrays(vertices, edges)
    xy = _flat_xy(x)
    nv = len(x)
    if min(len(e), 2 * nv) > max_size:
        raise KinematicsError(f"self-stress basis is dense; min(E, 2V) exceeds {max_size}")
    x3 = np.column_stack([xy, np.zeros(nv)])
    r = rigidity_matrix(x3, e).toarray()[:, np.arange(3 * nv) % 3 != 2]
    norms = np.linalg.norm(r, axis=1)
    rn = r / norms[:, None]
    u, s, _ = np.linalg.svd(rn, full_matrices=True)
    tol = (max(rn.shape) * np.finfo(float).eps if rtol is None else rtol) * s[0]
    rank = int(np.count_nonzero(s > tol))
    gap = float(s[rank - 1] / s[0]) if rank else 0.0
    w_norm = u[:, rank:].T  # stresses of the normalised rows
    w = w_norm / norms[None, :]  # omega for raw rows: sum omega_e d_e = 0
    if len(w):
        q, _ = np.linalg.qr(w.T)
        w = q.T
    return w, gap


def second_order_system(vertices, edges, *, rtol: float | None = None) -> SecondOrderSystem:
    """The quadratic constraints ``Q_k`` of a flat sheet and their reduced form.

    Parameters
    ----------
    vertices : (V, 3) float, flat
    edges : (E, 2) int
        Bars (all edges of the triangulated sheet).
    rtol : float, optional
        Tolerance of the self-stress computation.

    Returns
    -------
    SecondOrderSystem

    Examples
    --------
    >>> x = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    >>> e = [[0, 1], [0, 2], [0, 3], [0, 4], [1, 2], [2, 3], [3, 4], [4, 1]]
    >>> s = second_order_system(x, e)
    >>> s.quadrics.shape, s.reduced.shape
    ((1, 5, 5), (1, 2, 2))
    """
    x, e = check_arrays(vertices, edges)
    nv = len(x)
    w, gap = self_stresses(x, e, rtol=rtol)
    xy = _flat_xy(x)
    q = np.zeros((len(w), nv, nv))
    a, b = e[:, 0], e[:, 1]
    for k, om in enumerate(w):
        np.add.at(q[k], (a, a), om)
        np.add.at(q[k], (b, b), om)
        np.add.at(q[k], (a, b), -om)
        np.add.at(q[k], (b, a), -om)
    aff = np.column_stack([np.ones(nv), xy])
    qa, _ = np.linalg.qr(aff, mode="complete")
    basis = qa[:, 3:]
    reduced = np.einsum("vi,kvw,wj->kij", basis, q, basis)
    return SecondOrderSystem(q, basis, reduced, w, gap)


def _pattern_arrays(cp_or_vertices, edges=None):
    if edges is not None:
        return cp_or_vertices, edges
    cp = cp_or_vertices
    from origami.kinematics.counting import triangulate_faces

    if cp.faces_vertices is None:
        from origami.pattern.faces import with_faces

        cp = with_faces(cp)
    x = np.asarray(cp.vertices_coords, dtype=float)
    tris, _, polys = triangulate_faces(x, cp.faces_vertices)
    if polys:
        raise KinematicsError(
            f"the branch analysis needs a triangulated pattern; {len(polys)} faces have more "
            "than three vertices (triangulate them, e.g. with assignment J, first)"
        )
    te = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    bars = np.unique(np.sort(te, axis=1), axis=0)
    return x, bars


def second_order_constraints(cp_or_vertices, edges=None) -> list[np.ndarray]:
    """The ``V_i`` quadratic constraints ``Q_k`` (V x V, symmetric) of a flat sheet.

    Parameters
    ----------
    cp_or_vertices : CreasePattern or (V, 3) float
        A flat triangulated pattern, or vertex positions (then pass ``edges``).
    edges : (E, 2) int, optional

    Returns
    -------
    list of (V, V) float
        ``h^T Q_k h = sum_e omega^k_e (h_n - h_m)^2``; every affine height is in the kernel.

    Examples
    --------
    >>> from origami.pattern import library
    >>> qs = second_order_constraints(library.degree4_vertex())
    >>> len(qs), qs[0].shape
    (1, (5, 5))
    """
    x, e = _pattern_arrays(cp_or_vertices, edges)
    return list(second_order_system(x, e).quadrics)


# -- solving V_i quadrics in V_i + 1 unknowns ----------------------------------------------
def _eval(qs: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.einsum("kij,i,j->k", qs, y, y)


def _jac(qs: np.ndarray, y: np.ndarray) -> np.ndarray:
    return 2.0 * np.einsum("kij,j->ki", qs, y)


def _track(qs, start, c, gamma, *, max_steps=20000, tol=1e-11, max_dt=0.05):
    """Track one path of H = (1-t) gamma G + t F in the patch c.y = 1; return (y, ok)."""
    n = qs.shape[1]
    k = qs.shape[0]

    def g(y):
        return y[1:] ** 2 - y[0] ** 2

    def gj(y):
        j = np.zeros((k, n), dtype=complex)
        j[:, 0] = -2 * y[0]
        j[np.arange(k), np.arange(1, n)] = 2 * y[1:]
        return j

    def h(y, t):
        return np.concatenate([(1 - t) * gamma * g(y) + t * _eval(qs, y), [c @ y - 1]])

    def hy(y, t):
        return np.vstack([(1 - t) * gamma * gj(y) + t * _jac(qs, y), c[None, :]])

    def ht(y):
        return np.concatenate([_eval(qs, y) - gamma * g(y), [0.0]])

    y = start.astype(complex)
    t = 0.0
    dt = 0.01
    steps = 0
    while t < 1.0 and steps < max_steps:
        steps += 1
        dt = min(dt, 1.0 - t)
        # RK4 predictor on dy/dt = -H_y^{-1} H_t
        def f(yy, tt):
            return -np.linalg.solve(hy(yy, tt), ht(yy))

        try:
            k1 = f(y, t)
            k2 = f(y + 0.5 * dt * k1, t + 0.5 * dt)
            k3 = f(y + 0.5 * dt * k2, t + 0.5 * dt)
            k4 = f(y + dt * k3, t + dt)
        except np.linalg.LinAlgError:
            dt *= 0.5
            if dt < 1e-14:
                return y, False
            continue
        yp = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        tn = t + dt
        ok = False
        yc = yp
        for _ in range(4):
            try:
                delta = np.linalg.solve(hy(yc, tn), h(yc, tn))
            except np.linalg.LinAlgError:
                break
            yc = yc - delta
            if np.linalg.norm(delta) <= 1e-10 * max(1.0, np.linalg.norm(yc)):
                ok = True
                break
        if ok and np.linalg.norm(yc - yp) <= 0.1 * max(1.0, np.linalg.norm(yc)):
            y, t = yc, tn
            dt = min(1.5 * dt, max_dt)
        else:
            dt *= 0.5
            if dt < 1e-14:
                return y, False
    if t < 1.0:
        return y, False
    # final polish of F = 0 on the patch
    for _ in range(10):
        jac = np.vstack([_jac(qs, y), c[None, :]])
        res = np.concatenate([_eval(qs, y), [c @ y - 1]])
        try:
            delta = np.linalg.solve(jac, res)
        except np.linalg.LinAlgError:
            break
        y = y - delta
        if np.linalg.norm(delta) <= tol * np.linalg.norm(y):
            break
    return y, True


def _refine_real(qs, y, iters=30):
    """Newton on F(y) = 0, |y| = 1 in the reals; return (y, residual, jacobian cond)."""
    y = y / np.linalg.norm(y)
    for _ in range(iters):
        jac = np.vstack([_jac(qs, y), 2 * y[None, :]])
        res = np.concatenate([_eval(qs, y), [y @ y - 1]])
        delta = np.linalg.lstsq(jac, res, rcond=None)[0]
        y = y - delta
        if np.linalg.norm(delta) < 1e-15:
            break
    jac = np.vstack([_jac(qs, y), 2 * y[None, :]])
    return y / np.linalg.norm(y), float(np.linalg.norm(_eval(qs, y))), float(np.linalg.cond(jac))


def _dedupe_lines(vs, atol=1e-7):
    out = []
    for v in vs:
        if not any(min(np.linalg.norm(v - w), np.linalg.norm(v + w)) < atol for w in out):
            out.append(v)
    return out


def _canonical_sign(v):
    i = int(np.argmax(np.abs(v)))
    return v if v[i] > 0 else -v


@dataclasses.dataclass(frozen=True)
class BranchResult:
    """Real branches (lines of first-order motions) through a flat state.

    Attributes
    ----------
    lines : int
        Distinct real lines ``{+h, -h}``.
    rays : int
        ``2 * lines``: each line is a branch and its mirror image.
    complex_solutions : int or None
        Isolated complex projective solutions found by homotopy (None for Newton only).
    bezout : int
        ``2^{V_i}``.
    published : int
        ``2^{V_i - 1}`` (the review's count).
    method : str
    heights : (lines, V) float
        Unit height vectors (orthogonal to affine heights), canonical sign.
    reduced : (lines, V_i + 1) float
        The same in the reduced basis.
    residuals : (lines,) float
        ``max_k |h^T Q_k h|`` on the unit vectors.
    conditions : (lines,) float
        Condition numbers of the Jacobian (large: a singular, non-isolated solution).
    interior_vertices : int
    paths_failed : int
        Homotopy paths that did not reach ``t = 1`` (0 on success).
    newton_lines : int or None
        Lines found independently by random-start Newton (cross-check).
    complete : bool
        Homotopy tracked every path and found ``2^{V_i}`` distinct isolated solutions, so
        ``lines`` is the exact number of real lines (not just a lower bound).
    pop_patterns : int
        Distinct sign patterns of the interior vertices' heights relative to the plane
        fitted to the boundary vertices, over all rays ("pop up / pop down").
    """

    lines: int
    rays: int
    complex_solutions: int | None
    bezout: int
    published: int
    method: str
    heights: np.ndarray
    reduced: np.ndarray
    residuals: np.ndarray
    conditions: np.ndarray
    interior_vertices: int
    paths_failed: int
    newton_lines: int | None
    complete: bool
    pop_patterns: int


def _pop_patterns(vertices, edges, heights) -> int:
    """Distinct up/down patterns of interior heights (both rays of every line)."""
    x, e = check_arrays(vertices, edges)
    nv = len(x)
    deg = np.zeros(nv, dtype=np.int64)
    und = np.unique(np.sort(e, axis=1), axis=0)
    # boundary vertices: on an edge of a single triangle is not known here; use the convex
    # hull-free rule: a vertex is interior when its link is a cycle (edges among neighbours)
    nbrs = [set() for _ in range(nv)]
    for a, b in und.tolist():
        nbrs[a].add(b)
        nbrs[b].add(a)
        deg[a] += 1
        deg[b] += 1
    und_set = {tuple(p) for p in und.tolist()}
    interior = []
    for v in range(nv):
        link = nbrs[v]
        ldeg = {w: sum((min(w, u), max(w, u)) in und_set for u in link if u != w) for w in link}
        if link and all(d == 2 for d in ldeg.values()):
            interior.append(v)
    interior = np.array(interior, dtype=np.int64)
    boundary = np.setdiff1d(np.arange(nv), interior)
    if not len(interior) or len(boundary) < 3:
        return 0
    a = np.column_stack([np.ones(len(boundary)), x[boundary, :2]])
    pats = set()
    for h in heights:
        coef = np.linalg.lstsq(a, h[boundary], rcond=None)[0]
        ref = coef[0] + x[interior, :2] @ coef[1:]
        s = np.sign(h[interior] - ref)
        pats.add(tuple(s.astype(int).tolist()))
        pats.add(tuple((-s).astype(int).tolist()))
    return len(pats)


def _newton_lines(qs, starts, seed):
    rng = np.random.default_rng(seed)
    n = qs.shape[1]
    found = []
    for _ in range(starts):
        y = rng.standard_normal(n)
        y, res, cond = _refine_real(qs, y, iters=60)
        if res < 1e-11 and cond < 1e10:
            found.append(_canonical_sign(y))
    return _dedupe_lines(found, atol=1e-6)


def second_order_branches(
    vertices,
    edges,
    *,
    method: str = "homotopy",
    seed: int = 0,
    newton_starts: int = 400,
    max_interior: int = 10,
) -> BranchResult:
    """All real branches through the flat state of a triangulated disk with ``V_b = 4``.

    Parameters
    ----------
    vertices : (V, 3) float, flat
    edges : (E, 2) int
        All edges of the triangulated sheet.
    method : {"homotopy", "newton"}
        ``homotopy``: total-degree continuation (every complex solution), cross-checked by
        Newton; ``newton``: random-start Newton on the sphere only.
    seed : int
        Seed of the random patch, gamma and Newton starts.
    newton_starts : int
        Random starts of the Newton cross-check.
    max_interior : int
        Refuse more than this many quadrics (2^k paths).

    Returns
    -------
    BranchResult

    Raises
    ------
    KinematicsError
        Not flat, or the system is not ``k`` quadrics in ``k + 1`` unknowns (``V_b != 4`` for
        a disk: the solution set is then not finitely many lines), or too large.

    Examples
    --------
    The degree-4 vertex: one quadric in two unknowns, two lines (four rays).

    >>> from origami.pattern import library
    >>> cp = library.degree4_vertex([80, 100, 95, 85])
    >>> r = pattern_second_order_branches(cp)
    >>> r.lines, r.rays, r.complex_solutions, r.bezout, r.published
    (2, 4, 2, 2, 1)
    """
    if method not in ("homotopy", "newton"):
        raise KinematicsError(f"method must be 'homotopy' or 'newton', got {method!r}")
    system = second_order_system(vertices, edges)
    n = system.basis.shape[1]
    qs = np.asarray(system.reduced, dtype=float).reshape(-1, n, n)
    k = qs.shape[0]
    if n != k + 1:
        raise KinematicsError(
            f"{k} quadratic constraints on {n} nontrivial vertical modes: finitely many "
            "branch lines need exactly one more mode than constraints (V_b = 4 for a "
            f"triangulated disk); here the solution set has dimension {n - 1 - k} "
            "(projectively) or is overdetermined"
        )
    if k > max_interior:
        raise KinematicsError(
            f"{k} quadrics need 2^{k} homotopy paths (max_interior={max_interior})")
    if k == 0:
        # no interior vertex: no second-order constraint, the one vertical mode is the
        # whole answer (a single line {+h, -h}, e.g. the fold about a hinge)
        y = _canonical_sign(np.ones(1))
        heights = y[None, :] @ system.basis.T
        return BranchResult(
            lines=1, rays=2, complex_solutions=1 if method == "homotopy" else None,
            bezout=1, published=1, method=method, heights=heights, reduced=y[None, :],
            residuals=np.zeros(1), conditions=np.ones(1), interior_vertices=0,
            paths_failed=0, newton_lines=1, complete=True,
            pop_patterns=_pop_patterns(vertices, edges, heights),
        )
    # scale the quadrics (the solution set does not change)
    qs = np.array([q / (np.linalg.norm(q) or 1.0) for q in qs])
    rng = np.random.default_rng(seed)
    complex_count = None
    failed = 0
    candidates = []
    if method == "homotopy":
        c = rng.standard_normal(n) + 1j * rng.standard_normal(n)
        gamma = np.exp(2j * np.pi * rng.random())
        def solve_all(max_dt):
            sols, nfail = [], 0
            for signs in range(2**k):
                s = np.array([1.0] + [(-1.0) ** ((signs >> j) & 1) for j in range(k)])
                y, ok = _track(qs, s / (c @ s), c, gamma, max_dt=max_dt)
                if ok:
                    sols.append(y)
                else:
                    nfail += 1
            distinct = []  # distinct projective points
            for y in sols:
                v = y / np.linalg.norm(y)
                if not any(abs(abs(np.vdot(v, w)) - 1) < 1e-8 for w in distinct):
                    distinct.append(v)
            return distinct, nfail

        distinct, failed = solve_all(0.05)
        if failed or len(distinct) < 2**k:  # path jumping or a hard path: retry finer
            distinct2, failed2 = solve_all(0.005)
            if len(distinct2) > len(distinct) or (len(distinct2) == len(distinct)
                                                  and failed2 < failed):
                distinct, failed = distinct2, failed2
        complex_count = len(distinct)
        for v in distinct:
            i = int(np.argmax(np.abs(v)))
            v = v * np.exp(-1j * np.angle(v[i]))
            if np.linalg.norm(v.imag) <= 1e-7:
                candidates.append(v.real)
    newton = _newton_lines(qs, newton_starts, seed + 1)
    # every candidate is verified below (residual, condition); the union of both searches
    # is reported, completeness is claimed only when homotopy found every Bezout solution
    candidates = list(candidates) + list(newton)
    lines = []
    for v in candidates:
        y, res, cond = _refine_real(qs, v)
        lines.append((_canonical_sign(y), res, cond))
    good = sorted(((v, res, cond) for v, res, cond in lines if res < 1e-10),
                  key=lambda item: item[2])
    # isolated (well-conditioned) roots are polished to ~1e-15 and are distinct beyond
    # 1e-7; singular roots converge slowly, so their copies are merged more loosely
    kept: list[tuple[np.ndarray, float, float]] = []
    for v, res, cond in good:
        dup = False
        for w, _, cw in kept:
            atol = 1e-3 if max(cond, cw) > 1e6 else 1e-7
            if min(np.linalg.norm(v - w), np.linalg.norm(v + w)) < atol:
                dup = True
                break
        if not dup:
            kept.append((v, res, cond))
    uniq = [v for v, _, _ in kept]
    info = [(res, cond) for _, res, cond in kept]
    reduced = np.array(uniq).reshape(len(uniq), n)
    heights = reduced @ system.basis.T if len(uniq) else np.zeros((0, system.basis.shape[0]))
    pops = _pop_patterns(vertices, edges, heights)
    return BranchResult(
        lines=len(uniq),
        rays=2 * len(uniq),
        complex_solutions=complex_count,
        bezout=2**k,
        published=2 ** (k - 1) if k >= 1 else 1,
        method=method,
        heights=heights,
        reduced=reduced,
        residuals=np.array([r for r, _ in info]),
        conditions=np.array([c for _, c in info]),
        interior_vertices=k,
        paths_failed=failed,
        newton_lines=len(newton),
        # complete when homotopy tracked every path to 2^k distinct solutions, or when 2^k
        # distinct nonsingular real lines are verified: by Bezout's theorem k quadrics in
        # P^k have at most 2^k isolated solutions, so none can be missing
        complete=bool((method == "homotopy" and failed == 0 and complex_count == 2**k)
                      or (len(uniq) == 2**k and all(c < 1e8 for _, c in info))),
        pop_patterns=pops,
    )


def branch_fold_angles(vertices, triangles, edges, heights, *, step: float = 1e-6):
    """First-order fold angles (radians per unit height) of the folds for height vectors.

    Parameters
    ----------
    vertices : (V, 3) float, flat
    triangles : (T, 3) int, counter-clockwise
    edges : (E, 2) int
    heights : (L, V) float
    step : float
        Finite-difference step relative to the pattern size.

    Returns
    -------
    (L, E) float
        ``d theta_e / ds`` along ``X + s h z``; NaN for boundary edges (FOLD sign: valley +).

    Examples
    --------
    Lifting one corner of a square folded along its diagonal 0-2 (vertex 3 up) gives a
    fold on the diagonal only:

    >>> x = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> t = [[0, 1, 2], [0, 2, 3]]
    >>> a = branch_fold_angles(x, t, [[0, 2], [0, 1]], [[0, 0, 0, 1.0]])
    >>> bool(abs(abs(a[0, 0]) - np.sqrt(2)) < 1e-6), bool(np.isnan(a[0, 1]))
    (True, True)
    """
    from origami.pattern.geometry import edge_triangle_pairs, fold_angles

    x = np.asarray(vertices, dtype=float)
    t = np.asarray(triangles, dtype=np.int64)
    e = np.asarray(edges, dtype=np.int64)
    hs = np.atleast_2d(np.asarray(heights, dtype=float))
    size = float(np.ptp(x, axis=0).max()) or 1.0
    eps = step * size
    pairs = edge_triangle_pairs(t, e)
    out = np.empty((len(hs), len(e)))
    for i, h in enumerate(hs):
        up = x.copy()
        up[:, 2] += eps * h
        dn = x.copy()
        dn[:, 2] -= eps * h
        out[i] = (fold_angles(up, t, e, pairs) - fold_angles(dn, t, e, pairs)) / (2 * eps)
    return out


def pattern_second_order_branches(cp, **kwargs) -> BranchResult:
    """:func:`second_order_branches` for a flat triangulated :class:`CreasePattern`.

    Examples
    --------
    >>> from origami.pattern import library
    >>> pattern_second_order_branches(library.degree4_vertex()).lines
    2
    """
    x, bars = _pattern_arrays(cp)
    return second_order_branches(x, bars, **kwargs)
