"""Periodic tessellations of the library: Miura-ori, Yoshimura, Kresling and the square twist.

Generators re-exported by :mod:`origami.pattern.library` (use them from there:
``library.miura_ori(...)``); :func:`miura_state` gives the closed-form rigid-folding state
of the Miura-ori unit cell.

>>> miura_ori(m=2, n=2).num_faces
4
"""

from __future__ import annotations

import math

import numpy as np

from origami.errors import PatternError
from origami.pattern.library_tools import (
    check_budget,
    check_count,
    check_number,
    check_positive,
    edges_from_faces,
    library_pattern,
)
from origami.pattern.model import CreasePattern
from origami.tolerances import DEGENERACY_RTOL, GEOMETRY_RTOL

__all__ = [
    "kresling",
    "miura_ori",
    "miura_state",
    "square_twist",
    "yoshimura",
]


# -- Miura-ori -------------------------------------------------------------------------
def miura_state(theta: float, sector_angle: float = 60.0, a: float = 1.0, b: float = 1.0):
    """Schenk & Guest (2013) closed form of the rigidly folded Miura-ori cell.

    The parallelogram facets have sides ``a`` and ``b`` and acute angle ``gamma``
    (``sector_angle``); ``theta`` (degrees, 0 flat, 90 folded flat) is the angle between a
    facet and the xy plane.  Then

    * ``H = a sin(theta) sin(gamma)`` (height),
    * ``S = b cos(theta) tan(gamma) / sqrt(1 + cos^2(theta) tan^2(gamma))``,
    * ``L = a sqrt(1 - sin^2(theta) sin^2(gamma))``,
    * ``V = b / sqrt(1 + cos^2(theta) tan^2(gamma))``,

    and vertex ``(i, j)`` sits at ``(i S, j L + (i mod 2) V, (j mod 2) H)``.  Edges
    ``(i, j)-(i+1, j)`` have length ``b`` (``S^2 + V^2 = b^2``) and ``(i, j)-(i, j+1)``
    length ``a`` (``L^2 + H^2 = a^2``), and the facets stay congruent parallelograms.
    The crease fold angles have magnitudes ``2 theta`` on the zigzag (``b``) creases and
    ``arccos(1 - 2 sin^2(theta) / (1 + cos^2(theta) tan^2(gamma)))`` on the straight
    (``a``) creases.

    Returns
    -------
    dict
        ``H S L V`` (lengths) and ``rho_zigzag rho_straight`` (fold-angle magnitudes,
        degrees).

    Examples
    --------
    >>> st = miura_state(0.0)
    >>> round(st["S"], 12), round(st["V"], 12), st["rho_zigzag"]
    (0.866025403784, 0.5, 0.0)
    """
    th = math.radians(float(theta))
    g = math.radians(float(sector_angle))
    if not 0.0 <= th <= math.pi / 2:
        raise PatternError(f"fold_angle (theta) must be in [0, 90] degrees, got {theta!r}")
    if not 0.0 < g < math.pi / 2:
        raise PatternError(f"sector_angle must be in (0, 90) degrees, got {sector_angle!r}")
    a, b = check_positive("a", a), check_positive("b", b)
    ct, st, tg, sg = math.cos(th), math.sin(th), math.tan(g), math.sin(g)
    root = math.sqrt(1.0 + ct * ct * tg * tg)
    hh = a * st * sg
    s = b * ct * tg / root
    ll = a * math.sqrt(1.0 - st * st * sg * sg)
    v = b / root
    c_straight = 1.0 - 2.0 * st * st / (1.0 + ct * ct * tg * tg)
    return {
        "H": hh, "S": s, "L": ll, "V": v,
        "rho_zigzag": math.degrees(2.0 * th),
        "rho_straight": math.degrees(math.acos(max(-1.0, min(1.0, c_straight)))),
    }


def _miura_coords(m, n, theta, sector_angle, a, b):
    st = miura_state(theta, sector_angle, a, b)
    i, j = np.meshgrid(np.arange(m + 1), np.arange(n + 1))
    i, j = i.reshape(-1), j.reshape(-1)
    return np.column_stack([i * st["S"], j * st["L"] + (i % 2) * st["V"], (j % 2) * st["H"]])


def miura_ori(
    m: int = 3,
    n: int = 3,
    sector_angle: float = 60.0,
    a: float = 1.0,
    b: float = 1.0,
    fold_angle: float = 0.0,
    *,
    folded: bool = True,
) -> CreasePattern:
    """An ``m x n`` Miura-ori, flat or rigidly folded (Schenk & Guest 2013).

    Vertex ``(i, j)`` (``i = 0..m`` along the zigzag creases, ``j = 0..n`` along the
    straight ones) has index ``j (m + 1) + i``; see :func:`miura_state` for positions.
    Faces are the ``m n`` parallelograms (sides ``a``, ``b``, acute angle
    ``sector_angle``), counter-clockwise in the flat state.  Edges: first the ``b`` edges
    ``(i, j)-(i+1, j)`` row by row, then the ``a`` edges ``(i, j)-(i, j+1)``.
    Mountain/valley come from the sign of the fold angles of the folded state (valley +,
    FOLD): every zigzag crease line is all mountain or all valley (alternating from line
    to line), along each straight line the assignment alternates segment by segment, and
    every interior vertex has three of one and one of the other.

    Parameters
    ----------
    m, n : int
        Cells along x (zigzag direction) and y (straight creases).
    sector_angle : float
        Acute parallelogram angle ``gamma`` in degrees, in (0, 90).
    a, b : float
        Side lengths (``a`` along the straight creases).
    fold_angle : float
        Schenk & Guest's ``theta`` in degrees, in [0, 90]: the angle of every facet with
        the xy plane (0 flat).  ``edges_foldAngle`` gets the fold angles of that state.
    folded : bool
        Coordinates in that folded state (default); ``False`` gives the flat sheet with
        the same targets (what a simulation folds towards).

    Examples
    --------
    >>> cp = miura_ori(2, 2, fold_angle=30)
    >>> cp.num_vertices, cp.num_edges, cp.num_faces
    (9, 12, 4)
    >>> import numpy as np
    >>> e = cp.edges_vertices
    >>> np.linalg.norm(np.diff(cp.vertices_coords[e], axis=1)[:, 0], axis=1).round(12)[[0, 11]]
    array([1., 1.])
    """
    from origami.pattern.geometry import fold_angles

    m, n = check_count("m", m), check_count("n", n)
    check_budget((m + 1.0) * (n + 1.0), f"miura_ori(m={m}, n={n})")
    theta = check_number("fold_angle", fold_angle)
    flat = _miura_coords(m, n, 0.0, sector_angle, a, b)
    ref = _miura_coords(m, n, theta if theta > 0 else 45.0, sector_angle, a, b)
    state = _miura_coords(m, n, theta, sector_angle, a, b)
    w = m + 1
    jj, ii = np.meshgrid(np.arange(n + 1), np.arange(m), indexing="ij")
    e_b = np.column_stack([(jj * w + ii).reshape(-1), (jj * w + ii + 1).reshape(-1)])
    b_row = jj.reshape(-1)
    jj, ii = np.meshgrid(np.arange(n), np.arange(m + 1), indexing="ij")
    e_a = np.column_stack([(jj * w + ii).reshape(-1), ((jj + 1) * w + ii).reshape(-1)])
    a_col = ii.reshape(-1)
    edges = np.vstack([e_b, e_a])
    on_b = np.concatenate([(b_row == 0) | (b_row == n), (a_col == 0) | (a_col == m)])
    jj, ii = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    v0 = (jj * w + ii).reshape(-1)
    quads = np.column_stack([v0, v0 + 1, v0 + 1 + w, v0 + w])
    tris = np.vstack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    sign = np.sign(fold_angles(ref, tris, edges))
    rho = np.degrees(fold_angles(state, tris, edges)) if theta > 0 else np.zeros(len(edges))
    assign = np.where(on_b, "B", np.where(sign > 0, "V", "M"))
    fa = np.where(on_b, np.nan, rho)
    coords = state if folded else flat
    st = miura_state(theta, sector_angle, a, b)
    return library_pattern(coords, edges, assign, quads, fa, name="miura_ori", m=m, n=n,
                    sector_angle=float(sector_angle), a=float(a), b=float(b), theta=theta,
                    folded=bool(folded), **{k: float(v) for k, v in st.items()})


# -- Yoshimura, Kresling ---------------------------------------------------------------
def yoshimura(m: int = 4, n: int = 2, width: float = 1.0, angle: float = 30.0) -> CreasePattern:
    """The Yoshimura (diamond) pattern: ``n`` rows of isosceles triangles.

    Rows ``j = 0..n`` of vertices at height ``j h`` with ``h = (width / 2) tan(angle)``;
    even rows at ``x = k width`` (``k = 0..m``), odd rows staggered by half a cell with
    extra vertices on the sheet sides.  Horizontal interior creases are mountains, the
    diagonals valleys; every interior vertex is a degree-6 waterbomb-type vertex
    (Maekawa ``M - V = -2``, Kawasaki holds for any ``angle``).  Faces are triangles.

    Parameters
    ----------
    m : int
        Cells (diamond widths) across.
    n : int
        Rows of triangles.
    width : float
        Cell width.
    angle : float
        Angle of the diagonals with the horizontal, degrees in (0, 90).

    Examples
    --------
    >>> cp = yoshimura(2, 2)
    >>> cp.num_vertices, cp.num_faces
    (10, 10)
    """
    m, n = check_count("m", m), check_count("n", n)
    check_budget((2.0 * m + 1.0) * (n + 1.0), f"yoshimura(m={m}, n={n})")
    w = check_positive("width", width)
    ang = check_number("angle", angle)
    if not 0.0 < ang < 90.0:
        raise PatternError(f"angle must be in (0, 90) degrees, got {angle!r}")
    h = w / 2 * math.tan(math.radians(ang))
    rows, coords = [], []
    for j in range(n + 1):
        xs = np.arange(m + 1) * w if j % 2 == 0 else np.concatenate(
            [[0.0], (np.arange(m) + 0.5) * w, [m * w]])
        rows.append(np.arange(len(coords), len(coords) + len(xs)))
        coords += [[x, j * h, 0.0] for x in xs]
    tris = []
    for j in range(n):
        lo, hi = rows[j], rows[j + 1]
        if j % 2 == 0:  # even below, odd above
            e, o = lo, hi
            tris.append([e[0], o[1], o[0]])
            for k in range(m):
                tris.append([e[k], e[k + 1], o[k + 1]])
                tris.append([e[k + 1], o[k + 2], o[k + 1]])
        else:
            o, e = lo, hi
            tris.append([o[0], o[1], e[0]])
            for k in range(m):
                tris.append([o[k + 1], e[k + 1], e[k]])
                tris.append([o[k + 1], o[k + 2], e[k + 1]])
    tris = np.array(tris)
    x = np.array(coords)
    edges, _ = edges_from_faces(tris)
    dy = np.abs(x[edges[:, 0], 1] - x[edges[:, 1], 1])
    horiz = dy < DEGENERACY_RTOL * max(h, w)
    top = np.isclose(x[edges[:, 0], 1], n * h, rtol=0, atol=DEGENERACY_RTOL * max(h, w))
    bottom = np.abs(x[edges[:, 0], 1]) < DEGENERACY_RTOL * max(h, w)
    sides = np.all(np.abs(x[edges][:, :, 0]) < DEGENERACY_RTOL * w, axis=1) | np.all(
        np.abs(x[edges][:, :, 0] - m * w) < DEGENERACY_RTOL * w, axis=1)
    boundary = (horiz & (top | bottom)) | sides
    assign = np.where(boundary, "B", np.where(horiz, "M", "V"))
    return library_pattern(x, edges, assign, tris, name="yoshimura", m=m, n=n, width=w, angle=ang)


def kresling(
    n_sides: int = 6,
    n_storeys: int = 1,
    side: float = 1.0,
    height: float = 0.75,
    shift: float = 0.5,
) -> CreasePattern:
    """The flat Kresling pattern: ``n_storeys`` strips of ``n_sides`` parallelograms.

    Vertex ``(i, j)`` (``i = 0..n_sides``, ``j = 0..n_storeys``, index
    ``j (n_sides + 1) + i``) is at ``(i side + j shift, j height)``.  Each parallelogram
    is cut by its diagonal ``(i, j)-(i+1, j+1)`` into two triangles.  Horizontal interior
    creases (the polygon edges of the folded tower) and the parallelogram sides are
    mountains, the diagonals valleys; the bottom and top rows and the two end sides (the
    seam glued when the tube is closed) are boundary.

    Parameters
    ----------
    n_sides : int
        Sides of the tower's polygon (>= 3).
    n_storeys : int
    side, height : float
        Polygon side and storey height in the flat pattern.
    shift : float
        Horizontal offset of each row relative to the one below (the twist).

    Examples
    --------
    >>> cp = kresling(6, 2)
    >>> cp.num_vertices, cp.num_faces, int((cp.edges_assignment == "V").sum())
    (21, 24, 12)
    """
    ns, nt = check_count("n_sides", n_sides, 3), check_count("n_storeys", n_storeys)
    check_budget((ns + 1.0) * (nt + 1.0), f"kresling(n_sides={ns}, n_storeys={nt})")
    s, h = check_positive("side", side), check_positive("height", height)
    sh = check_number("shift", shift)
    if not math.isfinite(sh):
        raise PatternError(f"shift must be finite, got {shift!r}")
    w = ns + 1
    jj, ii = np.meshgrid(np.arange(nt + 1), np.arange(w), indexing="ij")
    coords = np.column_stack([(ii * s + jj * sh).reshape(-1), (jj * h).reshape(-1),
                              np.zeros(jj.size)])
    jj, ii = np.meshgrid(np.arange(nt), np.arange(ns), indexing="ij")
    v0 = (jj * w + ii).reshape(-1)
    t1 = np.column_stack([v0, v0 + 1, v0 + 1 + w])
    t2 = np.column_stack([v0, v0 + 1 + w, v0 + w])
    tris = np.vstack([t1, t2])
    edges, _ = edges_from_faces(tris)
    iu, ju = edges[:, 0] % w, edges[:, 0] // w
    iv, jv = edges[:, 1] % w, edges[:, 1] // w
    horiz = ju == jv
    vert = iu == iv
    boundary = (horiz & ((ju == 0) | (ju == nt))) | (vert & ((iu == 0) | (iu == ns)))
    assign = np.where(boundary, "B", np.where(horiz | vert, "M", "V"))
    del iv, jv
    return library_pattern(coords, edges, assign, tris, name="kresling", n_sides=ns, n_storeys=nt,
                    side=s, height=h, shift=sh)


# -- square twist ----------------------------------------------------------------------
def square_twist(
    twist_angle: float = 30.0, side: float = 1.0, sheet_size: float = 3.0
) -> CreasePattern:
    """A single square twist on a square sheet (flat-foldable, not rigidly foldable).

    A central square of side ``side`` (all mountains) centred on a square sheet of side
    ``sheet_size``.  From each corner ``c_k`` leave two perpendicular creases, at
    ``twist_angle`` from the extensions of the two sides that meet there: the one nearer
    to the extension of the incoming side is a valley, the other a mountain, so every
    corner has sectors ``90, 90 - a, 90, 90 + a`` (Kawasaki) and three mountains and one
    valley (Maekawa).  The parallel creases from neighbouring corners form the four
    pleats.  Faces: the square, four pleats, four corner regions.

    Parameters
    ----------
    twist_angle : float
        Degrees, in (0, 90).
    side, sheet_size : float

    Examples
    --------
    >>> cp = square_twist()
    >>> a = cp.edges_assignment
    >>> cp.num_faces, int((a == "M").sum()), int((a == "V").sum())
    (9, 8, 4)
    """
    from origami.pattern.faces import planar_faces

    al = float(twist_angle)
    if not 0.0 < al < 90.0:
        raise PatternError(f"twist_angle must be in (0, 90) degrees, got {twist_angle!r}")
    s, big = check_positive("side", side), check_positive("sheet_size", sheet_size)
    half = big / 2
    if half <= s / math.sqrt(2) * 1.0000001:
        raise PatternError(f"sheet_size {big} is too small for a central square of side {s}")
    rho = s / math.sqrt(2)
    phi = np.radians(45.0 + 90.0 * np.arange(4))
    c = rho * np.column_stack([np.cos(phi), np.sin(phi)])
    coords = [list(p) for p in c]
    edges = [[k, (k + 1) % 4] for k in range(4)]
    assign = ["M"] * 4
    hits = []
    for k in range(4):
        for delta, letter in ((45.0, "V"), (-45.0, "M")):
            d = np.array([math.cos(phi[k] + math.radians(delta + al)),
                          math.sin(phi[k] + math.radians(delta + al))])
            with np.errstate(divide="ignore"):
                ts = [(sgn * half - c[k, ax]) / d[ax] for ax in (0, 1) for sgn in (-1, 1)
                      if d[ax] != 0]
            t = min(x for x in ts if x > 0)
            hits.append(c[k] + t * d)
            coords.append(list(c[k] + t * d))
            edges.append([k, len(coords) - 1])
            assign.append(letter)
    corners = np.array([[half, half], [-half, half], [-half, -half], [half, -half]])
    ring = list(range(4, 12))
    for q in corners:
        coords.append(list(q))
        ring.append(len(coords) - 1)
    xy = np.array(coords)
    ang = np.arctan2(xy[ring, 1], xy[ring, 0])
    ring = [ring[k] for k in np.argsort(ang)]
    # a crease running exactly into a sheet corner would leave two coincident vertices
    ring_xy = xy[ring]
    gaps = np.linalg.norm(ring_xy - np.roll(ring_xy, 1, axis=0), axis=1)
    if (gaps <= GEOMETRY_RTOL * big).any():
        raise PatternError(f"twist_angle {al} sends a crease exactly into a sheet corner; "
                           "change twist_angle or sheet_size")
    for k in range(len(ring)):
        edges.append([ring[k], ring[(k + 1) % len(ring)]])
        assign.append("B")
    coords3 = np.column_stack([xy, np.zeros(len(xy))])
    faces = planar_faces(coords3, np.array(edges), edges_assignment=assign,
                         source="library:square_twist")
    return library_pattern(coords3, edges, assign, faces, name="square_twist", twist_angle=al,
                    side=s, sheet_size=big)
