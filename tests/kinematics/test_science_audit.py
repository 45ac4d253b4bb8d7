"""Independent science audit of ``origami.kinematics`` (see ``docs/science.md``).

Every check here re-derives a count or formula with its own code -- exact rational
linear algebra (sympy ``DomainMatrix`` over QQ), Groebner bases, an independent
spherical-linkage closure written with fixed-axis rotations, an independent Miura cell
folded by solving edge-length constraints -- and only then compares with the package.
Each test's docstring states the claim, the published statement and what the test
shows.  The tests are small enough to run in well under a minute.
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest
import sympy
from scipy.optimize import least_squares
from scipy.spatial import Delaunay
from scipy.spatial.transform import Rotation
from sympy.polys.domains import QQ
from sympy.polys.matrices import DomainMatrix

# ---------------------------------------------------------------------------------------
# independent helpers (no package code)
# ---------------------------------------------------------------------------------------


def _edges_of(triangles):
    return sorted({tuple(sorted((int(t[a]), int(t[b]))))
                   for t in triangles for a, b in ((0, 1), (1, 2), (2, 0))})


def _boundary_edges(triangles):
    count: dict = {}
    for t in triangles:
        for a, b in ((0, 1), (1, 2), (2, 0)):
            key = tuple(sorted((int(t[a]), int(t[b]))))
            count[key] = count.get(key, 0) + 1
    return sorted(k for k, c in count.items() if c == 1)


def _exact_rigidity_rank(coords, edges):
    """Rank over QQ of the 3D edge-length rigidity matrix (rows X_n - X_m | X_m - X_n)."""
    nv = len(coords)
    rows = []
    for n, m in edges:
        row = [QQ(0)] * (3 * nv)
        for k in range(3):
            d = QQ(coords[n][k]) - QQ(coords[m][k])
            row[3 * n + k] = d
            row[3 * m + k] = -d
        rows.append(row)
    return DomainMatrix(rows, (len(edges), 3 * nv), QQ).rank()


def _grid_sheet(n, holes=(), offset=(0, 0)):
    """(n+1) x (n+1) integer grid, each unit square split by a diagonal; ``holes``: squares
    (i, j) left out.  Returns integer xy coordinates and triangles."""
    def vid(i, j):
        return j * (n + 1) + i

    xy = [(i + offset[0], j + offset[1]) for j in range(n + 1) for i in range(n + 1)]
    tris = []
    for j in range(n):
        for i in range(n):
            if (i, j) in holes:
                continue
            a, b, c, d = vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)
            if (i + j) % 2:
                tris += [(a, b, c), (a, c, d)]
            else:
                tris += [(a, b, d), (b, c, d)]
    used = sorted({v for t in tris for v in t})
    remap = {v: k for k, v in enumerate(used)}
    return [xy[v] for v in used], [tuple(remap[v] for v in t) for t in tris]


def _union(*sheets):
    xy, tris = [], []
    for pts, ts in sheets:
        base = len(xy)
        xy += list(pts)
        tris += [tuple(v + base for v in t) for t in ts]
    return xy, tris


def _lift(xy, seed, flat):
    """Rational 3D coordinates: z = 0 (flat) or random rationals (generic)."""
    rng = np.random.default_rng(seed)
    out = []
    for x, y in xy:
        if flat:
            out.append((Fraction(x), Fraction(y), Fraction(0)))
        else:
            jx, jy, z = (Fraction(int(v), 97) for v in rng.integers(-40, 41, size=3))
            out.append((Fraction(x) + jx / 4, Fraction(y) + jy / 4, z))
    return out


# ---------------------------------------------------------------------------------------
# claim 1: interior-edge count of a triangulated disk
# ---------------------------------------------------------------------------------------


def test_review_eq9_interior_edges_is_off_by_three():
    """Claim: for a triangulated disk ``E_i = V_b + 3 V_i - 3``, not review Eq. 9's
    ``E_i = V_b + 3 V_i``.

    Derivation: Euler ``V - E + F = 1`` and ``3F = 2E_i + E_b`` give ``E = 3V - E_b - 3``;
    with ``E_b = V_b``, ``E_i = E - E_b = V_b + 3V_i - 3``.  The test counts edges by brute
    force on Delaunay disks with ``V_i = 1..6`` (the degree-4 vertex: 4 folds, Eq. 9 says 7).
    """
    rng = np.random.default_rng(11)
    for vi in range(1, 7):
        pts = np.vstack([[0, 0], [1, 0], [1, 1], [0, 1], 0.1 + 0.8 * rng.random((vi, 2))])
        tris = Delaunay(pts).simplices.tolist()
        edges, bnd = _edges_of(tris), _boundary_edges(tris)
        vb = len({v for e in bnd for v in e})
        assert vb == 4 and len(pts) - vb == vi
        e_i = len(edges) - len(bnd)
        # the published Eq. 9 (E_i = V_b + 3 V_i) is off by three: 3 fewer interior edges
        assert e_i == vb + 3 * vi - 3


# ---------------------------------------------------------------------------------------
# claim 2: isometry counts with holes and components, exact rank
# ---------------------------------------------------------------------------------------

SHEETS = {
    # name: (sheet, components c, holes h)
    "disk": (_grid_sheet(3), 1, 0),
    "annulus": (_grid_sheet(4, holes={(1, 1)}), 1, 1),
    "two_holes": (_grid_sheet(5, holes={(1, 1), (3, 3)}), 1, 2),
    "two_disks": (_union(_grid_sheet(2), _grid_sheet(2, offset=(5, 0))), 2, 0),
    "disk_plus_annulus": (_union(_grid_sheet(2), _grid_sheet(3, holes={(1, 1)}, offset=(6, 0))),
                          2, 1),
}


@pytest.mark.parametrize("name", sorted(SHEETS))
@pytest.mark.parametrize("flat", [True, False])
def test_isometry_counts_with_holes_and_components_exact(name, flat):
    """Claim: ``D_generic = V_b + 3c - 3h`` and ``D_flat = V + 3c`` (so ``D_flat -
    D_generic = V_i + 3h``); published (review Sec. 1.1): ``V_b + 3`` generic and
    ``V_b + V_i + 3`` flat for a disk (no statement for holes or several components).

    Shows: the exact rank over QQ of our own rigidity matrix (random rational z and
    in-plane jitter for the generic state) gives these counts on a disk, an annulus, a
    sheet with two holes, two disjoint disks and a disk + annulus, and the package's
    numeric ``isometry_count`` and ``predicted_*`` agree with the exact value.
    """
    from origami.kinematics.counting import mesh_topology, predicted_flat, predicted_generic
    from origami.kinematics.rigidity import isometry_count

    (xy, tris), c, h = SHEETS[name]
    edges = _edges_of(tris)
    bnd = _boundary_edges(tris)
    nv = len(xy)
    vb = len({v for e in bnd for v in e})
    vi = nv - vb
    coords = _lift(xy, seed=len(name), flat=flat)
    exact = 3 * nv - _exact_rigidity_rank(coords, edges)
    expected = nv + 3 * c if flat else vb + 3 * c - 3 * h
    assert exact == expected
    if flat:
        assert exact - (vb + 3 * c - 3 * h) == vi + 3 * h
    # the package: numeric count and its own predicted value
    x = np.array([[float(v) for v in p] for p in coords])
    res = isometry_count(x, np.array(edges), warn=False)
    assert res.count == exact and not res.ambiguous
    topo = mesh_topology(nv, np.array(tris))
    assert (topo["components"], topo["holes"]) == (c, h)
    pred = (predicted_flat(nv, topo["components"]) if flat else
            predicted_generic(topo["boundary_edges"], topo["euler_characteristic"]))
    assert pred == exact
    # the published disk formulas: the flat one (V + 3) survives holes, fails for c > 1;
    # the generic one (V_b + 3) fails unless c - h = 1 (e.g. disk + annulus: 6 - 3 = 3)
    if flat:
        assert (vb + vi + 3 == exact) == (c == 1)
    else:
        assert (vb + 3 == exact) == (c - h == 1)


def test_flat_bowtie_count_is_not_v_plus_3c():
    """Claim checked: ``D_flat = V + 3c`` needs every component to be *edge*-connected
    (triangles glued along edges, hence rigid in the plane).  Two triangles sharing only a
    vertex (a "bowtie") are one vertex-connected component but hinge in the plane.

    Shows: exact rank gives ``D_flat = 9`` (``3V - 6``) for the bowtie while ``V + 3c``
    gives 8; the package's ``dof_report`` must not present 8 as the theory's prediction.
    """
    from origami.kinematics.counting import dof_report
    from origami.pattern.model import CreasePattern

    xy = [(0, 0), (2, 1), (2, -1), (-2, 1), (-2, -1)]
    tris = [(0, 1, 2), (0, 3, 4)]
    edges = _edges_of(tris)
    exact = 15 - _exact_rigidity_rank(_lift(xy, 0, flat=True), edges)
    assert exact == 9 and exact != 5 + 3
    cp = CreasePattern(np.array(xy, float), edges, ["B"] * len(edges),
                       faces_vertices=[list(t) for t in tris])
    rep = dof_report(cp)
    assert rep["isometries"] == exact
    # regression (audit fix in counting.py): the report used to predict V + 3c = 8 and
    # blame "special geometry"; it now declines the theory and gives the Maxwell count
    assert not rep["theory_applies"] and rep["predicted"] == exact
    assert any("edge-connected" in n for n in rep["notes"])


# ---------------------------------------------------------------------------------------
# claim 3: real branches through the flat state for V_b = 4, exact Groebner bases
# ---------------------------------------------------------------------------------------


def _square_disk(vi, seed, size=24):
    """Integer Delaunay disk: the 4 corners of a square and ``vi`` interior points, every
    interior vertex of degree >= 4 and no degenerate triangle."""
    rng = np.random.default_rng(seed)
    while True:
        inner = rng.integers(3, size - 2, size=(vi, 2))
        pts = np.vstack([[0, 0], [size, 0], [size, size], [0, size], inner])
        if len(np.unique(pts, axis=0)) < len(pts):
            continue
        tri = Delaunay(pts.astype(float))
        tris = tri.simplices.tolist()
        edges = _edges_of(tris)
        deg = np.bincount(np.array(edges).ravel(), minlength=len(pts))
        d = pts[np.array(tris)]
        area2 = (d[:, 1, 0] - d[:, 0, 0]) * (d[:, 2, 1] - d[:, 0, 1]) - \
                (d[:, 1, 1] - d[:, 0, 1]) * (d[:, 2, 0] - d[:, 0, 0])
        if len(tri.coplanar) or (area2 == 0).any() or (deg[4:] < 4).any():
            continue
        return pts, edges


def _exact_second_order(pts, edges):
    """Self-stresses over QQ (left kernel of the in-plane rigidity matrix) and the
    quadrics ``sum_e w_e (h_n - h_m)^2`` in the gauge h(corner 0, 1, 2) = 0 (removes the
    affine heights), h(corner 3) = 1 (dehomogenises), unknowns = interior heights."""
    nv = len(pts)
    rows = []
    for n, m in edges:
        r = [QQ(0)] * (2 * nv)
        for k in range(2):
            d = QQ(int(pts[n][k] - pts[m][k]))
            r[2 * n + k], r[2 * m + k] = d, -d
        rows.append(r)
    w = DomainMatrix(rows, (len(edges), 2 * nv), QQ).transpose().nullspace().to_Matrix()
    ys = sympy.symbols(f"y0:{nv - 4}")
    h = [0, 0, 0, 1, *ys]
    eqs = [sympy.expand(sum(w[k, i] * (h[a] - h[b]) ** 2 for i, (a, b) in enumerate(edges)))
           for k in range(w.shape[0])]
    return w, ys, eqs


def _exact_real_lines(pts, edges):
    """Real projective solutions, exactly: lex Groebner basis in shape position
    ``{y_i - g_i(y_last)}, p(y_last)``; ``deg p = 2^{V_i}`` and squarefree means 2^{V_i}
    distinct affine solutions, hence (Bezout) none at infinity (h(corner 3) = 0); the real
    ones are the real roots of ``p`` (Sturm count).  Returns (number of stresses, real
    solutions as float arrays of interior heights, deg p)."""
    w, ys, eqs = _exact_second_order(pts, edges)
    g = list(sympy.groebner(eqs, *ys, order="lex").exprs)
    p = sympy.Poly(g[-1], ys[-1])
    assert len(g) == len(ys) and p.free_symbols == {ys[-1]}
    assert sympy.degree(sympy.gcd(p, p.diff()), ys[-1]) == 0  # squarefree
    sols = []
    for root in p.real_roots():
        val = {ys[-1]: sympy.Float(root.evalf(40), 40)}
        for gi, yi in zip(g[:-1], ys[:-1], strict=True):
            lin = sympy.Poly(gi, *ys[:-1])
            assert lin.degree(yi) == 1 and all(lin.degree(u) == 0 for u in ys if u not in
                                               (yi, ys[-1]))
            c1 = lin.coeff_monomial(yi)
            val[yi] = (-(gi - c1 * yi) / c1).subs(val)
        sols.append(np.array([float(val[y]) for y in ys]))
    return w.shape[0], sols, p.degree()


@pytest.mark.parametrize("vi, seed", [(1, 0), (1, 1), (2, 0), (2, 1), (3, 0), (3, 1), (3, 2),
                                      (4, 61),  # a sheet whose Groebner basis takes ~5 s
                                      pytest.param(4, 0, marks=pytest.mark.slow)])  # ~100 s
def test_all_bezout_solutions_real_exact_and_package_agrees(vi, seed):
    """Claim: a flat triangulated disk with ``V_b = 4`` has ``2^{V_i}`` real lines of
    second-order motions (all of the Bezout bound), i.e. ``2^{V_i + 1}`` rays; published
    (review after Eq. 4): "always 2^{V_i - 1}" solutions.

    Shows: with our own exact derivation (stresses over QQ, quadrics in a gauge that fixes
    three corner heights, lex Groebner basis, Sturm count) the number of real projective
    solutions is ``2^{V_i}`` for ``V_i = 1..4`` (degree-4 vertex: 2); the package's
    homotopy solver returns the same number of lines with the same directions (1e-9).
    """
    from origami.kinematics.branches import second_order_branches

    pts, edges = _square_disk(vi, 10 * vi + seed)
    nstress, sols, deg = _exact_real_lines(pts, edges)
    assert nstress == vi and deg == 2 ** vi
    assert len(sols) == 2 ** vi  # every complex solution is real (published: 2^{V_i - 1})
    x = np.column_stack([pts, np.zeros(len(pts))]).astype(float)
    res = second_order_branches(x, np.array(edges), seed=seed)
    assert res.lines == len(sols) and res.rays == 2 * len(sols) and res.complete
    a = np.column_stack([np.ones(3), pts[:3].astype(float)])
    pkg = []
    for h in res.heights:  # same gauge: subtract the affine interpolant of corners 0, 1, 2
        c = np.linalg.solve(a, h[:3])
        g = h - (c[0] + pts.astype(float) @ c[1:])
        pkg.append(g[4:] / g[3])
    for s in sols:
        assert min(np.abs(p - s).max() for p in pkg) < 1e-9 * max(1.0, np.abs(s).max())


def _float_quadrics(pts, edges):
    """The exact quadrics as float matrices in ``z = (h(corner 3), interior heights)``
    (corners 0, 1, 2 gauged to 0), each scaled to unit max entry."""
    w, _, _ = _exact_second_order(pts, edges)
    nv = len(pts)
    qs = np.zeros((w.shape[0], nv, nv))
    for k in range(w.shape[0]):
        for i, (a, b) in enumerate(edges):
            c = float(w[k, i])
            qs[k, a, a] += c
            qs[k, b, b] += c
            qs[k, a, b] -= c
            qs[k, b, a] -= c
    qs = qs[:, 3:, 3:]
    return qs / np.abs(qs).max(axis=(1, 2), keepdims=True)


def _newton_real_lines(qs, starts, seed):
    """Distinct nonsingular real solutions of ``z^T Q_k z = 0, |z| = 1`` (up to sign) by
    plain Newton from random starts on the sphere."""
    rng = np.random.default_rng(seed)
    found: list = []
    for _ in range(starts):
        z = rng.standard_normal(qs.shape[1])
        z /= np.linalg.norm(z)
        for _ in range(40):
            f = np.r_[np.einsum("kij,i,j->k", qs, z, z), z @ z - 1]
            jac = np.vstack([2 * qs @ z, 2 * z])
            try:
                dz = np.linalg.solve(jac, -f)
            except np.linalg.LinAlgError:
                break
            z = z + dz
            if np.linalg.norm(dz) < 1e-14:
                break
        f = np.r_[np.einsum("kij,i,j->k", qs, z, z), z @ z - 1]
        jac = np.vstack([2 * qs @ z, 2 * z])
        if np.abs(f).max() < 1e-12 and np.linalg.cond(jac) < 1e8:
            z = z * np.sign(z[np.argmax(np.abs(z))])
            if not any(np.abs(z - u).max() < 1e-7 for u in found):
                found.append(z)
    return found


@pytest.mark.parametrize("vi", [4, 5, pytest.param(6, marks=pytest.mark.slow)])
def test_bezout_bound_attained_by_real_newton_solutions(vi):
    """Claim as above, for larger ``V_i`` (the engineer checked ``V_i = 1..6``).

    Shows: plain Newton on our own quadrics (from exact stresses) finds ``2^{V_i}``
    distinct nonsingular real lines; since ``V_i`` quadrics in ``P^{V_i}`` have at most
    ``2^{V_i}`` isolated solutions (Bezout), these are all the solutions and all are real.
    The package reports the same number with the same directions.
    """
    from origami.kinematics.branches import second_order_branches

    pts, edges = _square_disk(vi, 1000 + 10 * vi)
    mine = _newton_real_lines(_float_quadrics(pts, edges), 300 * 2 ** vi, seed=vi)
    assert len(mine) == 2 ** vi
    x = np.column_stack([pts, np.zeros(len(pts))]).astype(float)
    res = second_order_branches(x, np.array(edges))
    assert res.lines == 2 ** vi and res.complete
    a = np.column_stack([np.ones(3), pts[:3].astype(float)])
    for h in res.heights:
        c = np.linalg.solve(a, h[:3])
        z = (h - (c[0] + pts.astype(float) @ c[1:]))[3:]
        z = z / np.linalg.norm(z) * np.sign(z[np.argmax(np.abs(z))])
        assert min(np.abs(z - u).max() for u in mine) < 1e-7


def test_degree4_vertex_two_lines_both_signs_by_closure():
    """Claim: a flat degree-4 vertex has exactly 2 lines (4 rays) through the flat state --
    its two classical branches, each traversed with both signs (the sheet turned over).

    Shows: the single exact quadric (V_i = 1) has a positive discriminant (two real
    lines), and on each of the two lines our own closure solver (fixed-axis rotations,
    not the package's) closes the vertex at fold angle +0.3 and -0.3 of crease 0 with the
    other three on that line to first order.
    """
    pts = np.array([[0, 0], [24, 0], [24, 24], [0, 24], [9, 13]])
    tris = Delaunay(pts.astype(float)).simplices.tolist()
    _, ys, eqs = _exact_second_order(pts, _edges_of(tris))
    p = sympy.Poly(eqs[0], ys[0])
    assert p.degree() == 2 and p.discriminant() > 0
    s = np.radians([70.0, 95.0, 110.0, 85.0])
    phi = np.r_[0.0, np.cumsum(s)[:-1]]
    for t in _tangent_lines(phi):
        for r0 in (0.3, -0.3):
            rho = _follow_branch(phi, t, r0)
            assert np.abs(_closure(phi, rho)).max() < 1e-12
            assert np.sign(rho[0]) == np.sign(r0)
            # for a small angle the configuration is close to the line r0 * t / t[0]
            small = _follow_branch(phi, t, 1e-3 * np.sign(r0))
            np.testing.assert_allclose(small / small[0], t / t[0], atol=1e-2)


# ---------------------------------------------------------------------------------------
# claim 4: continuum mapping of the fold energy
# ---------------------------------------------------------------------------------------


def test_continuum_fold_energy_conventions():
    """Claim: review Eq. 7, ``E = kappa L (theta - H0 w)^2 / (8 w)``, mixes conventions.

    Derivation (sympy): a fold of width ``w``, length ``L`` is a cylinder of radius
    ``R = w / theta``; ``E = (kappa/2) L w (H - H0)^2``.  With ``H`` the mean curvature
    ``1/(2R)`` (as the review's text says) ``E = kappa L (theta - 2 H0 w)^2 / (8 w)``:
    ``k = kappa L / (4w)``, ``thetabar = 2 H0 w``.  With ``H = 1/R`` (sum of principal
    curvatures) ``k = kappa L / w``, ``thetabar = H0 w``.  The printed formula takes the
    prefactor of the first and the rest angle of the second.  The package's ``mean`` and
    ``sum`` conventions match the derivation; ``review`` reproduces Eq. 7 as printed.
    """
    from origami.kinematics.energy import continuum_fold_parameters

    kappa, h0, length, w, theta = sympy.symbols("kappa H0 L w theta", positive=True)
    radius = w / theta
    derived = {}
    for name, curv in (("mean", 1 / (2 * radius)), ("sum", 1 / radius)):
        e = sympy.Rational(1, 2) * kappa * length * w * (curv - h0) ** 2
        k = sympy.simplify(sympy.diff(e, theta, 2))
        tb = sympy.solve(sympy.diff(e, theta), theta)[0]
        assert sympy.simplify(e - k / 2 * (theta - tb) ** 2) == 0
        derived[name] = (k, tb)
    assert derived["mean"] == (kappa * length / (4 * w), 2 * h0 * w)
    assert derived["sum"] == (kappa * length / w, h0 * w)
    printed = kappa * length * (theta - h0 * w) ** 2 / (8 * w)
    for name, (k, tb) in derived.items():
        assert sympy.simplify(printed - k / 2 * (theta - tb) ** 2) != 0, name
    vals = {kappa: sympy.Rational(3, 1000), h0: 7, length: sympy.Rational(1, 20),
            w: sympy.Rational(1, 500)}
    for name in ("mean", "sum"):
        k, tb = continuum_fold_parameters(3e-3, 7.0, 0.05, 0.002, convention=name)
        np.testing.assert_allclose([k, tb], [float(derived[name][0].subs(vals)),
                                             float(derived[name][1].subs(vals))], rtol=1e-14)
    k, tb = continuum_fold_parameters(3e-3, 7.0, 0.05, 0.002, convention="review")
    th = 0.3
    np.testing.assert_allclose(0.5 * k * (th - tb) ** 2,
                               float(printed.subs(vals).subs(theta, th)), rtol=1e-14)


# ---------------------------------------------------------------------------------------
# claim 5: Miura-ori Poisson ratio and fold angles from an independently folded cell
# ---------------------------------------------------------------------------------------


def _fold_miura_cell(a, b, alpha, spans):
    """Fold a flat 2 x 2-face Miura cell by solving its constraints (four sides and one
    diagonal per face, each face planar) with the span |X(2,0) - X(0,0)| prescribed."""
    verts = [(i, j) for i in range(3) for j in range(3)]
    idx = {v: n for n, v in enumerate(verts)}
    x0 = np.array([[i * b * np.sin(alpha), j * a + (i % 2) * b * np.cos(alpha), 0.0]
                   for i, j in verts])
    faces = [[idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]]
             for i in range(2) for j in range(2)]
    pairs = sorted({tuple(sorted((f[k], f[(k + 1) % 4]))) for f in faces for k in range(4)}
                   | {tuple(sorted((f[0], f[2]))) for f in faces})
    lengths = np.array([np.linalg.norm(x0[p] - x0[q]) for p, q in pairs])
    x = x0.copy()
    x[[idx[i, 1] for i in range(3)], 2] = 0.05 * a  # initial guess on the Miura branch
    out = []
    for span in spans:
        def res(y, span=span):
            y = y.reshape(-1, 3)
            r = [np.linalg.norm(y[p] - y[q]) - ln for (p, q), ln in
                 zip(pairs, lengths, strict=True)]
            r += [np.linalg.det(y[f[1:]] - y[f[0]]) for f in faces]
            r.append(np.linalg.norm(y[idx[2, 0]] - y[idx[0, 0]]) - span)
            return np.array(r)

        sol = least_squares(res, x.ravel(), xtol=1e-15, ftol=1e-15, gtol=1e-15)
        assert np.abs(res(sol.x)).max() < 1e-12
        x = sol.x.reshape(-1, 3)
        out.append(x.copy())
    return out, faces, idx


def _unit_normal(x, f):
    n = np.cross(x[f[1]] - x[f[0]], x[f[3]] - x[f[0]])
    return n / np.linalg.norm(n)


@pytest.mark.parametrize("alpha_deg, frac", [(55.0, 0.9), (40.0, 0.6), (70.0, 0.97)])
def test_miura_poisson_ratio_and_fold_angles_independent_cell(alpha_deg, frac):
    """Claim: ``nu_SL = -(dL/L)/(dS/S) = -tan^2(alpha) cos^2(theta)`` (the package), with
    zigzag fold ``2 theta`` and straight fold ``tan(rho/2) = cos(alpha) tan(theta)``;
    published (Schenk & Guest 2013) ``nu_sl = -tan^2(phi)``, phi the plan-view angle of
    the zigzag (``tan(phi) = S / V = cos(theta) tan(alpha)``, the same expression).

    Shows: a Miura cell folded by our own constraint solver, ``theta`` measured as the
    angle between a face and the cell's mean plane, gives ``S, L`` equal to
    ``miura_cell_dimensions``, a finite-difference Poisson ratio equal to the formula
    (1e-6) and fold angles equal to ``miura_fold_angles`` (1e-10).
    """
    from origami.kinematics.miura import (
        miura_cell_dimensions,
        miura_fold_angles,
        miura_poisson_ratio,
    )

    a, b, al = 1.0, 1.3, np.radians(alpha_deg)
    s0 = 2 * b * np.sin(al) * frac
    eps = 1e-5
    path = list(2 * b * np.sin(al) * np.linspace(0.999, frac, 25)[:-1])  # continuation
    xs, faces, idx = _fold_miura_cell(a, b, al, path + [s0, s0 * (1 + eps), s0 * (1 - eps)])
    xs = xs[-3:]
    meas = []
    for x in xs:
        e_s = x[idx[2, 0]] - x[idx[0, 0]]
        e_l = x[idx[0, 2]] - x[idx[0, 0]]
        assert abs(e_s @ e_l) < 1e-10 * np.linalg.norm(e_s) * np.linalg.norm(e_l)
        n0 = np.cross(e_s, e_l) / np.linalg.norm(np.cross(e_s, e_l))
        theta = np.arccos(min(1.0, abs(_unit_normal(x, faces[0]) @ n0)))
        meas.append((np.linalg.norm(e_s) / 2, np.linalg.norm(e_l) / 2, theta))
    (s, ell, theta), (s_p, l_p, _), (s_m, l_m, _) = meas
    d = miura_cell_dimensions(a, b, al, theta)
    np.testing.assert_allclose([d["S"], d["L"]], [s, ell], rtol=1e-10)
    nu_fd = -((l_p - l_m) / ell) / ((s_p - s_m) / s)
    np.testing.assert_allclose(nu_fd, -np.tan(al) ** 2 * np.cos(theta) ** 2, rtol=1e-6)
    np.testing.assert_allclose(miura_poisson_ratio(al, theta), nu_fd, rtol=1e-6)
    np.testing.assert_allclose(s / d["V"], np.cos(theta) * np.tan(al), rtol=1e-10)
    x = xs[0]
    # faces 0 | 1 share a zigzag segment (0,1)-(1,1); faces 0 | 2 a straight one (1,0)-(1,1)
    rho_z = np.arccos(np.clip(_unit_normal(x, faces[0]) @ _unit_normal(x, faces[1]), -1, 1))
    rho_s = np.arccos(np.clip(_unit_normal(x, faces[0]) @ _unit_normal(x, faces[2]), -1, 1))
    z, st = miura_fold_angles(al, theta)
    np.testing.assert_allclose([rho_z, rho_s], [z, st], atol=1e-10)
    np.testing.assert_allclose(np.tan(rho_s / 2), np.cos(al) * np.tan(theta), rtol=1e-10)


# ---------------------------------------------------------------------------------------
# claim 6: degree-4 vertices: closure, tan(rho/2) multipliers, orthogonal tangents
# ---------------------------------------------------------------------------------------


def _closure(phi, rho):
    """Rotation vector of R(c_1, rho_1) ... R(c_N, rho_N), c_i the flat crease directions
    (fixed-axis form of the loop closure; zero iff the vertex closes)."""
    m = np.eye(3)
    for p, r in zip(phi, rho, strict=True):
        m = m @ Rotation.from_rotvec(r * np.array([np.cos(p), np.sin(p), 0.0])).as_matrix()
    return Rotation.from_matrix(m).as_rotvec()


def _tangent_lines(phi):
    """The two null lines of the second-order form ``sum_{i<j} v_i v_j sin(phi_j - phi_i)``
    on the first-order space ``sum v_i c_i = 0`` (BCH: the z part of sum [v_i X_i, v_j X_j])."""
    a = np.vstack([np.cos(phi), np.sin(phi)])
    null = np.linalg.svd(a)[2][2:].T
    n = len(phi)
    q = np.array([[0.5 * np.sin(phi[j] - phi[i]) * np.sign(j - i) for j in range(n)]
                  for i in range(n)])
    w, v = np.linalg.eigh(null.T @ q @ null)
    assert w[0] < 0 < w[1]
    out = []
    for sg in (1.0, -1.0):
        t = null @ (v[:, 0] * np.sqrt(w[1]) + sg * v[:, 1] * np.sqrt(-w[0]))
        out.append(t / np.linalg.norm(t))
    return out


def _follow_branch(phi, t, target, steps=60):
    """Continuation in rho_0 from the flat state along tangent t (our own solver)."""
    t = t / t[0]
    rho = None
    for r0 in np.linspace(0.0, target, steps + 1)[1:]:
        guess = t * r0 if rho is None else rho * (r0 / rho[0])
        sol = least_squares(lambda y, r0=r0: _closure(phi, np.r_[r0, y]), guess[1:],
                            xtol=1e-15, ftol=1e-15, gtol=1e-15)
        rho = np.r_[r0, sol.x]
    return rho


def test_flat_foldable_degree4_multipliers_and_orthogonal_tangents():
    """Claim: for a flat-foldable vertex (sectors alpha, beta, pi - alpha, pi - beta) the
    tan(rho/2) of the four folds are in constant ratios on each branch (Huffman; Tachi):
    ``(1, -p, 1, p)``, ``p = cos((a+b)/2)/cos((a-b)/2)`` and ``(1, q, -1, q)``,
    ``q = sin((a+b)/2)/sin((a-b)/2)``; hence the branch tangents are orthogonal, and
    rest angles proportional to one branch's tangent with equal stiffness make the flat
    gradient ``-k thetabar`` perpendicular to the other branch (Tachi-Hull).

    Shows: our closure solver at random sector angles and fold angles up to 2.5 rad gives
    those ratios to 1e-9 and the package's ``degree4_fold_angles`` agrees (1e-9); the
    tangents are orthogonal (1e-12), while for random non-flat-foldable vertices they are
    not (|cos| > 1e-3), so orthogonality is special to flat-foldability.
    """
    from origami.kinematics.energy import select_branch
    from origami.kinematics.vertex import degree4_fold_angles

    rng = np.random.default_rng(3)
    for _ in range(3):
        a, b = rng.uniform(0.4, 2.7, size=2)
        if abs(a - b) < 0.2 or abs(a + b - np.pi) < 0.2:
            continue
        s = np.array([a, b, np.pi - a, np.pi - b])
        phi = np.r_[0.0, np.cumsum(s)[:-1]]
        p = np.cos((a + b) / 2) / np.cos((a - b) / 2)
        q = np.sin((a + b) / 2) / np.sin((a - b) / 2)
        t1, t2 = _tangent_lines(phi)
        assert abs(t1 @ t2) < 1e-12
        for t in (t1, t2):
            label = 1 if t[1] * t[3] < 0 else 0  # package: branch p folds p, p + 2 oppositely
            mult = np.array([1, -p, 1, p]) if label == 1 else np.array([1, q, -1, q])
            for r0 in (rng.uniform(0.2, 2.5), -rng.uniform(0.2, 2.5)):
                rho = _follow_branch(phi, t, r0)
                assert np.abs(_closure(phi, rho)).max() < 1e-12
                np.testing.assert_allclose(np.tan(rho / 2) / np.tan(rho[0] / 2), mult,
                                           atol=1e-9)
                got = degree4_fold_angles(s, r0, branch=label)
                np.testing.assert_allclose(got, rho, atol=1e-9)
        # Tachi-Hull: rest angles along t1, equal stiffness -> gradient perpendicular to t2
        sel = select_branch(np.array([t1, t2]), np.ones(4), 0.1 * t1)
        assert sel.selected == (0,) and sel.directions.tolist() == [1, 0] and sel.unique
        g = -np.ones(4) * 0.1 * t1
        assert abs(g @ t2) < 1e-12 and abs(g @ t1) > 1e-3
    for _ in range(5):
        while True:
            cut = np.sort(rng.random(3)) * 2 * np.pi
            s = np.diff(np.r_[0, cut, 2 * np.pi])
            if (s < np.pi - 0.1).all() and (s > 0.3).all() and abs(s[0] + s[2] - np.pi) > 0.1:
                break
        t1, t2 = _tangent_lines(np.r_[0.0, np.cumsum(s)[:-1]])
        assert abs(t1 @ t2) > 1e-3


# ---------------------------------------------------------------------------------------
# claim 7: square twist
# ---------------------------------------------------------------------------------------


def _quad_pattern_lines(xy, edges, assignment):
    """Real lines of fold rates through the flat state of a pattern with rigid faces:
    first-order closure ``sum v_i c_i = 0`` at each interior vertex, then each vertex's
    second-order cone (two lines for a degree-4 vertex), enumerated over all 2^V_i
    choices as linear conditions.  Returns (lines, dim of first-order space, creases)."""
    xy = np.asarray(xy, float)
    creases = [k for k, a in enumerate(assignment) if a in "MVFU"]
    col = {k: n for n, k in enumerate(creases)}
    star: dict = {}
    for k in creases:
        a, b = edges[k]
        star.setdefault(a, []).append((k, b))
        star.setdefault(b, []).append((k, a))
    border = {v for k, a in enumerate(assignment) if a == "B" for v in edges[k]}
    rows, local = [], []
    for v in sorted(set(star) - border):
        ang = [(np.arctan2(*(xy[o] - xy[v])[::-1]), k) for k, o in star[v]]
        ang.sort()
        phi = np.array([g for g, _ in ang])
        cols = [col[k] for _, k in ang]
        for f in (np.cos, np.sin):
            r = np.zeros(len(creases))
            r[cols] = f(phi)
            rows.append(r)
        local.append((cols, phi))
    _, sv, vt = np.linalg.svd(np.array(rows))
    first = vt[int(np.sum(sv > 1e-9 * sv[0])):].T
    conds = []
    for cols, phi in local:
        assert len(cols) == 4
        null = np.linalg.svd(np.vstack([np.cos(phi), np.sin(phi)]))[2][2:].T
        pair = []
        for t in _tangent_lines(phi):
            ell = null.T @ t
            c = np.zeros(len(creases))
            c[cols] = null @ np.array([-ell[1], ell[0]])
            pair.append(c @ first)
        conds.append(pair)
    lines: list = []
    for choice in itertools.product((0, 1), repeat=len(conds)):
        m = np.array([conds[k][c] for k, c in enumerate(choice)])
        _, ss, vv = np.linalg.svd(m)
        kern = vv[int(np.sum(ss > 1e-9 * ss[0])):]
        assert len(kern) <= 1  # isolated lines only
        if len(kern):
            t = first @ kern[0]
            t = t / np.linalg.norm(t) * np.sign(t[np.argmax(np.abs(t))])
            if not any(np.allclose(t, u, atol=1e-8) for u in lines):
                lines.append(t)
    return np.array(lines), first.shape[1], creases


def test_square_twist_six_lines_none_with_its_mountain_valley_pattern():
    """Claim (folding.py): the square twist is not rigidly foldable with its flat-foldable
    mountain-valley assignment, but 6 real branch lines through the flat state exist with
    other assignments.  (Published: the square twist is the classic flat-foldable but not
    rigidly foldable twist.)

    Shows: our own second-order analysis (per-vertex cones on the 4-dimensional
    first-order space, all 16 cone choices) gives exactly 6 real lines, none with the
    sign pattern of the M/V assignment (or its flip), and the package's
    ``flat_fold_tangents`` finds the same 6 lines.
    """
    from origami.kinematics.folding import flat_fold_tangents
    from origami.pattern import library

    cp = library.square_twist()
    xy = np.asarray(cp.vertices_coords)[:, :2]
    asg = [str(a) for a in cp.edges_assignment]
    lines, dim_first, creases = _quad_pattern_lines(xy, np.asarray(cp.edges_vertices).tolist(),
                                                    asg)
    assert dim_first == 4 and len(lines) == 6
    mv = np.array([1.0 if asg[k] == "V" else -1.0 for k in creases])
    for t in lines:
        sg = np.sign(np.round(t, 9))
        assert not (np.array_equal(sg, mv) or np.array_equal(sg, -mv))
    pkg = np.asarray(flat_fold_tangents(cp))[:, creases]
    pkg = pkg / np.linalg.norm(pkg, axis=1, keepdims=True)
    assert len(pkg) == 6
    for t in lines:
        assert np.abs(pkg @ t).max() > 1 - 1e-8


@pytest.mark.parametrize("sectors", [[60, 100, 120, 80], [75, 110, 95, 80]])
def test_branch_fold_rates_of_cli_match_independent_vertex_tangents(sectors):
    """Claim: ``origami branches`` reports, for a flat degree-4 vertex, its two branches
    as unit fold-angle rate vectors (heights converted to fold angles).

    Shows: both rate vectors coincide (up to sign, 1e-9) with the two null lines of our
    own second-order closure cone, for a flat-foldable and a non-flat-foldable vertex.
    """
    from origami.kinematics.cli import branches_report
    from origami.pattern import library

    cp = library.degree4_vertex(sector_angles=sectors)
    x = np.asarray(cp.vertices_coords)
    ev = np.asarray(cp.edges_vertices)
    rep = branches_report(cp)
    folds = ev[rep["folds"]]
    centre = int(np.argmax(np.bincount(folds.ravel())))
    phi = np.array([np.arctan2(*(x[b if a == centre else a, :2] - x[centre, :2])[::-1])
                    for a, b in folds]) % (2 * np.pi)
    order = np.argsort(phi)
    mine = _tangent_lines(phi[order])
    assert rep["lines"] == 2 and rep["rays"] == 4
    hit = []
    for br in rep["branches"]:
        fa = np.array(br["fold_angles"])[order]
        fa = fa / np.linalg.norm(fa)
        cos = [abs(fa @ t) for t in mine]
        assert max(cos) > 1 - 1e-9
        hit.append(int(np.argmax(cos)))
    assert sorted(hit) == [0, 1]


@pytest.mark.parametrize("vi", [1, 2, 3])
def test_tachi_hull_perpendicularity_needs_few_branches(vi):
    """Claim (review, around Eq. 9): the Tachi-Hull condition (flat gradient perpendicular
    to every wrong branch) cannot in general be met because branches outnumber folds.

    Derivation: a gradient ``g`` acts on a branch with heights ``h`` through the
    injective map ``F`` from heights (mod affine) to fold rates, ``g . F h = (F^T g) . h``,
    and ``F^T g`` is an arbitrary vector of R^{V_i + 1}: the tunable freedom is ``V_i + 1``,
    whatever the number of folds.  Perpendicularity to all ``2^{V_i} - 1`` wrong lines is
    possible only if they span at most a hyperplane.

    Shows (exact solutions): for ``V_i = 1`` the single wrong line spans 1 < 2 dimensions
    (the condition can be met); for ``V_i = 2, 3`` every choice of the right branch leaves
    wrong lines spanning all of R^{V_i + 1}, so no gradient is perpendicular to all of them.
    """
    pts, edges = _square_disk(vi, 10 * vi)
    _, sols, _ = _exact_real_lines(pts, edges)
    z = np.array([np.r_[1.0, s] for s in sols])  # (h(corner 3), interior heights)
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    for right in range(len(z)):
        wrong = np.delete(z, right, axis=0)
        sv = np.linalg.svd(wrong, compute_uv=False)
        rank = int(np.sum(sv > 1e-9 * sv[0]))
        assert rank == (vi if vi == 1 else vi + 1)


def test_generic_degree4_fold_angles_match_independent_closure():
    """Claim: ``degree4_fold_angles`` gives, for any developable degree-4 vertex (not only
    flat-foldable ones), the other three fold angles on both branches from a closed form
    (spherical four-bar), over a wide range of the driving angle.

    Shows: for random non-flat-foldable vertices, our own fixed-axis closure followed by
    continuation from the flat state along each of our two cone lines agrees with the
    package (1e-8) at driving angles of both signs up to 2 rad, with closure residual
    < 1e-12.  Branch label as in the package: branch 0 when ``t0 t2 < t1 t3``.
    """
    from origami.kinematics.vertex import degree4_fold_angles

    rng = np.random.default_rng(8)
    done = 0
    while done < 3:
        cut = np.sort(rng.random(3)) * 2 * np.pi
        s = np.diff(np.r_[0, cut, 2 * np.pi])
        if not ((s < np.pi - 0.15).all() and (s > 0.35).all()
                and abs(s[0] + s[2] - np.pi) > 0.1):
            continue
        done += 1
        phi = np.r_[0.0, np.cumsum(s)[:-1]]
        for t in _tangent_lines(phi):
            if abs(t[0]) < 0.05:
                continue  # crease 0 barely folds on this branch: not a good driver
            label = 0 if t[0] * t[2] < t[1] * t[3] else 1
            for r0 in (rng.uniform(0.3, 2.0), -rng.uniform(0.3, 2.0)):
                rho = _follow_branch(phi, t, r0, steps=40)
                assert np.abs(_closure(phi, rho)).max() < 1e-12
                got = degree4_fold_angles(s, r0, branch=label)
                np.testing.assert_allclose(got, rho, atol=1e-8)
