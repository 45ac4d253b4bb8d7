"""Named, generated crease patterns.

Every generator is a plain function of its parameters returning a
:class:`~origami.pattern.model.CreasePattern` with ``faces_vertices`` filled
(counter-clockwise, the faces the pattern naturally has: quadrilaterals for the Miura-ori,
triangles for triangulated sheets, ...).  Angles given as parameters are in degrees.
Target fold angles (``edges_foldAngle``) follow FOLD (valley +, mountain -); boundary
edges get NaN.  :data:`LIBRARY` maps names to generators and :func:`get` builds one by
name.

>>> from origami.pattern import library
>>> cp = library.degree4_vertex()
>>> cp.num_vertices, cp.num_faces
(5, 4)
>>> sorted(library.LIBRARY)[:3]
['degree4_vertex', 'kresling', 'miura_ori']
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Callable, Sequence

import numpy as np

from origami.errors import PatternError
from origami.pattern.faces import unique_ints
from origami.pattern.model import ASSIGNMENTS, CreasePattern, short_list
from origami.tolerances import GEOMETRY_RTOL

__all__ = [
    "LIBRARY",
    "degree4_vertex",
    "get",
    "kresling",
    "miura_ori",
    "miura_state",
    "random_triangulated_disk",
    "single_crease",
    "square_twist",
    "triangulated_grid",
    "waterbomb_vertex",
    "yoshimura",
]


# -- helpers ---------------------------------------------------------------------------
#: Largest pattern a library function builds (estimated before allocating anything).
MAX_LIBRARY_VERTICES = 1_000_000


def _number(name: str, value) -> float:
    """``value`` as a float, or a one-line PatternError (strings, lists, None...)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise PatternError(f"{name} must be a number, got {reprlib.repr(value)}")
    return float(value)


def _number_array(name: str, values) -> np.ndarray:
    """``values`` as a float array, or a one-line PatternError (ragged, strings...)."""
    if isinstance(values, str | bytes | dict):
        raise PatternError(f"{name} must be a list of numbers, got {reprlib.repr(values)}")
    try:
        out = np.asarray(values, dtype=float)
    except (TypeError, ValueError, OverflowError, RecursionError):
        raise PatternError(f"{name} must be a list of numbers, got "
                           f"{reprlib.repr(values)}") from None
    if out.size > MAX_LIBRARY_VERTICES:
        raise PatternError(f"{name} has {out.size} entries, more than {MAX_LIBRARY_VERTICES}")
    return out


def _positive(name: str, value: float) -> float:
    v = _number(name, value)
    if not math.isfinite(v) or v <= 0:
        raise PatternError(f"{name} must be a positive finite number, got {reprlib.repr(value)}")
    return v


def _count(name: str, value: int, minimum: int = 1) -> int:
    ok = not isinstance(value, bool) and isinstance(value, int | float | np.integer | np.floating)
    if ok:
        v = float(value)
        ok = math.isfinite(v) and v == int(v) and v >= minimum
    if not ok:
        raise PatternError(f"{name} must be an integer >= {minimum}, got {reprlib.repr(value)}")
    return int(value)


def _budget(vertices: float, what: str) -> None:
    """Refuse a pattern estimated at more than :data:`MAX_LIBRARY_VERTICES` vertices."""
    if vertices > MAX_LIBRARY_VERTICES:
        raise PatternError(f"{what} would have about {vertices:.3g} vertices, more than the "
                           f"limit {MAX_LIBRARY_VERTICES} (MAX_LIBRARY_VERTICES)")


def _letter(name: str, value: str, allowed: Sequence[str] = ASSIGNMENTS) -> str:
    v = str(value).upper()
    if v not in allowed:
        raise PatternError(f"{name} must be one of {' '.join(allowed)}, got {reprlib.repr(value)}")
    return v


def _edges_from_faces(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique edges (sorted pairs, lexicographic order) of equal-size faces ``(F, k)`` and
    the number of faces on each."""
    faces = np.asarray(faces, dtype=np.int64)  # int32 keys would overflow
    a = faces.reshape(-1)
    b = np.roll(faces, -1, axis=1).reshape(-1)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    n = int(faces.max(initial=-1)) + 1
    key = np.sort(lo * n + hi)
    start = np.flatnonzero(np.concatenate([[True], key[1:] != key[:-1]]))
    counts = np.diff(np.concatenate([start, [len(key)]]))
    uk = key[start]
    return np.column_stack([uk // n, uk % n]), counts


def _cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _fold_targets(assignment: np.ndarray) -> np.ndarray:
    return np.where(np.isin(assignment, ["B", "C"]), np.nan, 0.0)


def _pattern(coords, edges, letters, faces, targets=None, name="", **meta) -> CreasePattern:
    letters = np.asarray(letters)
    fa = _fold_targets(letters) if targets is None else np.asarray(targets, dtype=float)
    metadata = {"file_creator": "origami.library", "origami:library": {"name": name, **meta}}
    return CreasePattern(coords, edges, letters, fa, [list(map(int, f)) for f in faces],
                         metadata=metadata, source=f"library:{name}")


# -- single crease ---------------------------------------------------------------------
def single_crease(
    width: float = 1.0, height: float = 1.0, fold_angle: float = 0.0, *, folded: bool = True
) -> CreasePattern:
    """A rectangle with one crease down the middle.

    Parameters
    ----------
    width, height : float
        Sheet size; the crease is the segment ``x = width / 2``.
    fold_angle : float
        Target fold angle in degrees (valley +, mountain -); the crease is ``V`` for
        ``fold_angle >= 0`` and ``M`` otherwise.
    folded : bool
        Coordinates in the folded state (the right half rotated about the crease by
        ``fold_angle``; the left half stays in the xy plane) rather than flat.

    Returns
    -------
    CreasePattern
        6 vertices, 7 edges (6 ``B``, the crease last), 2 quadrilateral faces.

    Examples
    --------
    >>> cp = single_crease(fold_angle=90)
    >>> cp.edges_assignment.tolist(), cp.faces_vertices
    (['B', 'B', 'B', 'B', 'B', 'B', 'V'], ((0, 1, 4, 5), (1, 2, 3, 4)))
    >>> cp.vertices_coords[2].round(12).tolist()  # the far corner swung up by 90 degrees
    [0.5, 0.0, 0.5]
    """
    w, h = _positive("width", width), _positive("height", height)
    rho = float(fold_angle)
    if not -180.0 <= rho <= 180.0:
        raise PatternError(f"fold_angle must be in [-180, 180] degrees, got {fold_angle!r}")
    coords = np.array([[0, 0, 0], [w / 2, 0, 0], [w, 0, 0], [w, h, 0], [w / 2, h, 0], [0, h, 0]],
                      dtype=float)
    if folded and rho != 0.0:
        # valley: the right half turns towards +z (the paper's front side closes up)
        r = math.radians(rho)
        for i in (2, 3):
            dx = coords[i, 0] - w / 2
            coords[i, 0] = w / 2 + dx * math.cos(r)
            coords[i, 2] = dx * math.sin(r)
    edges = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [1, 4]]
    letter = "V" if rho >= 0 else "M"
    fa = [np.nan] * 6 + [rho]
    return _pattern(coords, edges, ["B"] * 6 + [letter], [[0, 1, 4, 5], [1, 2, 3, 4]], fa,
                    name="single_crease", width=w, height=h, fold_angle=rho)


# -- single vertices -------------------------------------------------------------------
def _single_vertex(sectors_deg: Sequence[float], letters: Sequence[str], radius: float,
                   name: str, **meta) -> CreasePattern:
    """A vertex at the origin with creases to a boundary polygon through their endpoints.

    Crease ``k`` leaves at angle ``sum(sectors[:k])``.  Sector ``k`` (between creases ``k``
    and ``k + 1``) is the triangle ``0, k, k+1`` when it is below 180 degrees, else the
    polygon through an extra boundary vertex on the bisector.
    """
    s = _number_array("sector angles", sectors_deg).reshape(-1)
    n = len(s)
    if not np.isfinite(s).all() or (s <= 0).any():
        raise PatternError("sector angles must be positive and finite, got "
                           f"{short_list(s.tolist())}")
    if abs(s.sum() - 360.0) > 1e-9 * 360:
        raise PatternError(f"sector angles must sum to 360 degrees, got {s.sum():.12g}")
    r = _positive("radius", radius)
    phi = np.radians(np.concatenate([[0.0], np.cumsum(s)[:-1]]))
    coords = [[0.0, 0.0, 0.0]] + [[r * math.cos(p), r * math.sin(p), 0.0] for p in phi]
    edges = [[0, k + 1] for k in range(n)]
    assign = [str(x) for x in letters]
    boundary_edges, faces = [], []
    for k in range(n):
        a, b = k + 1, (k + 1) % n + 1
        if s[k] < 180.0:
            boundary_edges.append([a, b])
            faces.append([0, a, b])
        else:
            mid = phi[k] + math.radians(s[k]) / 2
            coords.append([r * math.cos(mid), r * math.sin(mid), 0.0])
            m = len(coords) - 1
            boundary_edges += [[a, m], [m, b]]
            faces.append([0, a, m, b])
    edges += boundary_edges
    assign += ["B"] * len(boundary_edges)
    return _pattern(np.array(coords), edges, assign, faces, name=name,
                    sector_angles=s.tolist(), radius=r, **meta)


def degree4_vertex(
    sector_angles: Sequence[float] = (90.0, 90.0, 90.0, 90.0),
    assignments: Sequence[str] | str | None = None,
    radius: float = 1.0,
) -> CreasePattern:
    """A single degree-4 vertex: four creases meeting at an interior vertex.

    Crease ``k`` goes from vertex 0 (the origin) to vertex ``k + 1`` at angle
    ``sum(sector_angles[:k])`` and distance ``radius``; the boundary is the polygon
    through the four crease endpoints, so with every sector below 180 degrees the sheet
    is a triangulated disk with 5 vertices (1 interior, 4 boundary), 8 edges (the 4
    creases first) and 4 triangular faces.  A sector of 180 degrees or more gets one more
    boundary vertex on its bisector (its face is then a quadrilateral).

    Parameters
    ----------
    sector_angles : 4 floats
        Degrees, positive, summing to 360; sector ``k`` lies between creases ``k`` and
        ``k + 1``.
    assignments : 4 letters, optional
        Of the creases.  Default: the Maekawa pattern a flat-foldable vertex needs, three
        ``M`` and one ``V``, the ``V`` on the second crease bounding the smallest sector
        (creases bounding a strictly smallest sector must differ, the big-little-big
        lemma): ``MVMM`` for equal sectors.
    radius : float

    Examples
    --------
    >>> cp = degree4_vertex()
    >>> cp.num_vertices, cp.edges_assignment.tolist()
    (5, ['M', 'V', 'M', 'M', 'B', 'B', 'B', 'B'])
    >>> degree4_vertex((100, 80, 80, 100)).edges_assignment[:4].tolist()
    ['M', 'M', 'V', 'M']
    """
    s = _number_array("sector_angles", sector_angles).reshape(-1)
    if s.shape != (4,):
        raise PatternError("a degree-4 vertex needs 4 sector angles, got "
                           f"{short_list(s.tolist())}")
    if assignments is None:
        k = int(np.argmin(s))
        letters = ["M"] * 4
        letters[(k + 1) % 4] = "V"
    else:
        letters = [str(x).upper() for x in assignments]
        if len(letters) != 4 or any(x not in ("M", "V", "F", "U") for x in letters):
            raise PatternError(f"assignments must be 4 letters of M V F U, got {assignments!r}")
    return _single_vertex(s, letters, radius, "degree4_vertex")


def waterbomb_vertex(radius: float = 1.0) -> CreasePattern:
    """The degree-6 vertex of the waterbomb tessellation.

    Two collinear mountain creases (at 0 and 180 degrees) and four valley diagonals (at
    45, 135, 225, 315 degrees), so the sectors are 45, 90, 45, 45, 90, 45 degrees.
    Maekawa (``M - V = -2``) and Kawasaki (alternate sums 180) hold.  The boundary is the
    hexagon through the crease endpoints: 7 vertices, 12 edges (creases first), 6
    triangles.

    Examples
    --------
    >>> cp = waterbomb_vertex()
    >>> cp.num_vertices, cp.num_faces, "".join(cp.edges_assignment[:6])
    (7, 6, 'MVVMVV')
    """
    return _single_vertex([45.0, 90.0, 45.0, 45.0, 90.0, 45.0],
                          ["M", "V", "V", "M", "V", "V"], radius, "waterbomb_vertex")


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
    a, b = _positive("a", a), _positive("b", b)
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

    m, n = _count("m", m), _count("n", n)
    _budget((m + 1.0) * (n + 1.0), f"miura_ori(m={m}, n={n})")
    theta = _number("fold_angle", fold_angle)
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
    return _pattern(coords, edges, assign, quads, fa, name="miura_ori", m=m, n=n,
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
    m, n = _count("m", m), _count("n", n)
    _budget((2.0 * m + 1.0) * (n + 1.0), f"yoshimura(m={m}, n={n})")
    w = _positive("width", width)
    ang = _number("angle", angle)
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
    edges, _ = _edges_from_faces(tris)
    dy = np.abs(x[edges[:, 0], 1] - x[edges[:, 1], 1])
    horiz = dy < 1e-12 * max(h, w)
    top = np.isclose(x[edges[:, 0], 1], n * h, rtol=0, atol=1e-12 * max(h, w))
    bottom = np.abs(x[edges[:, 0], 1]) < 1e-12 * max(h, w)
    sides = np.all(np.abs(x[edges][:, :, 0]) < 1e-12 * w, axis=1) | np.all(
        np.abs(x[edges][:, :, 0] - m * w) < 1e-12 * w, axis=1)
    boundary = (horiz & (top | bottom)) | sides
    assign = np.where(boundary, "B", np.where(horiz, "M", "V"))
    return _pattern(x, edges, assign, tris, name="yoshimura", m=m, n=n, width=w, angle=ang)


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
    ns, nt = _count("n_sides", n_sides, 3), _count("n_storeys", n_storeys)
    _budget((ns + 1.0) * (nt + 1.0), f"kresling(n_sides={ns}, n_storeys={nt})")
    s, h = _positive("side", side), _positive("height", height)
    sh = _number("shift", shift)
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
    edges, _ = _edges_from_faces(tris)
    iu, ju = edges[:, 0] % w, edges[:, 0] // w
    iv, jv = edges[:, 1] % w, edges[:, 1] // w
    horiz = ju == jv
    vert = iu == iv
    boundary = (horiz & ((ju == 0) | (ju == nt))) | (vert & ((iu == 0) | (iu == ns)))
    assign = np.where(boundary, "B", np.where(horiz | vert, "M", "V"))
    del iv, jv
    return _pattern(coords, edges, assign, tris, name="kresling", n_sides=ns, n_storeys=nt,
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
    s, big = _positive("side", side), _positive("sheet_size", sheet_size)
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
    return _pattern(coords3, edges, assign, faces, name="square_twist", twist_angle=al,
                    side=s, sheet_size=big)


# -- triangulated sheets ---------------------------------------------------------------
def triangulated_grid(
    n: int = 4,
    m: int | None = None,
    size: float = 1.0,
    diagonal: str = "alternate",
    *,
    assignment: str = "U",
    noise: float = 0.0,
    seed: int = 0,
) -> CreasePattern:
    """A square grid of ``n x m`` cells, each cut into two triangles.

    Vertex ``(i, j)`` (``i = 0..n`` along x, ``j = 0..m`` along y) has index
    ``j (n + 1) + i`` and sits at ``(i size, j size)``.

    Parameters
    ----------
    n, m : int
        Cells along x and y (``m`` defaults to ``n``).
    size : float
        Cell side.
    diagonal : {"alternate", "right", "left"}
        ``right``: every diagonal from ``(i, j)`` to ``(i+1, j+1)``; ``left``: from
        ``(i+1, j)`` to ``(i, j+1)``; ``alternate``: a checkerboard of the two (every
        interior vertex then has degree 4 or 8, a common test mesh).
    assignment : str
        Letter of every interior edge; default ``U`` (unassigned: every edge is a free
        hinge, the generic triangulated sheet of rigidity counting).  ``F`` makes a flat
        facet mesh, ``M``/``V`` a uniformly driven one.
    noise : float
        Standard deviation of a random z offset of every vertex, in units of ``size``:
        ``noise > 0`` gives a generic, non-flat state (faces stay the flat triangles).
    seed : int
        Seed of the z noise.

    Examples
    --------
    >>> cp = triangulated_grid(2)
    >>> cp.num_vertices, cp.num_edges, cp.num_faces
    (9, 16, 8)
    """
    n = _count("n", n)
    m = n if m is None else _count("m", m)
    _budget((m + 1.0) * (n + 1.0), f"triangulated_grid(n={n}, m={m})")
    h = _positive("size", size)
    letter = _letter("assignment", assignment, ("M", "V", "F", "U", "J"))
    if diagonal not in ("alternate", "right", "left"):
        raise PatternError(f"diagonal must be 'alternate', 'right' or 'left', got {diagonal!r}")
    nz = float(noise)
    if not math.isfinite(nz) or nz < 0:
        raise PatternError(f"noise must be a non-negative number, got {noise!r}")
    w = n + 1
    jj, ii = np.meshgrid(np.arange(m + 1), np.arange(n + 1), indexing="ij")
    coords = np.column_stack([ii.reshape(-1) * h, jj.reshape(-1) * h, np.zeros(jj.size)])
    if nz > 0:
        coords[:, 2] = np.random.default_rng(seed).normal(0.0, nz * h, len(coords))
    jj, ii = np.meshgrid(np.arange(m), np.arange(n), indexing="ij")
    ii, jj = ii.reshape(-1), jj.reshape(-1)
    a = jj * w + ii
    b, c, d = a + 1, a + 1 + w, a + w
    if diagonal == "right":
        right = np.ones(len(a), dtype=bool)
    elif diagonal == "left":
        right = np.zeros(len(a), dtype=bool)
    else:
        right = (ii + jj) % 2 == 0
    t1 = np.where(right[:, None], np.column_stack([a, b, c]), np.column_stack([a, b, d]))
    t2 = np.where(right[:, None], np.column_stack([a, c, d]), np.column_stack([b, c, d]))
    tris = np.empty((2 * len(a), 3), dtype=np.int64)
    tris[0::2], tris[1::2] = t1, t2
    edges, counts = _edges_from_faces(tris)
    assign = np.where(counts == 1, "B", letter)
    return _pattern(coords, edges, assign, tris, name="triangulated_grid", n=n, m=m, size=h,
                    diagonal=diagonal, assignment=letter, noise=nz, seed=int(seed))


def random_triangulated_disk(
    n_points: int = 50, seed: int = 0, *, radius: float = 1.0, assignment: str = "U"
) -> CreasePattern:
    """Delaunay triangulation of ``n_points`` uniform random points in a disk.

    The boundary (``B``) is the convex hull; every other edge gets ``assignment``.
    Points are drawn with ``numpy.random.default_rng(seed)``, so a seed always gives the
    same pattern.

    Parameters
    ----------
    n_points : int
        At least 3.
    seed : int
    radius : float
    assignment : str
        Letter of the interior edges (default ``U``).

    Examples
    --------
    >>> cp = random_triangulated_disk(30, seed=1)
    >>> v, e, f = cp.num_vertices, cp.num_edges, cp.num_faces
    >>> v - e + f
    1
    """
    from scipy.spatial import Delaunay

    npt = _count("n_points", n_points, 3)
    _budget(float(npt), f"random_triangulated_disk(n_points={npt})")
    r = _positive("radius", radius)
    letter = _letter("assignment", assignment, ("M", "V", "F", "U", "J"))
    rng = np.random.default_rng(seed)
    rad = r * np.sqrt(rng.random(npt))
    t = 2 * np.pi * rng.random(npt)
    xy = np.column_stack([rad * np.cos(t), rad * np.sin(t)])
    tri = Delaunay(xy)
    used = unique_ints(tri.simplices)
    if len(used) != npt:  # a point Qhull left out (coplanar): drop it
        remap = np.full(npt, -1)
        remap[used] = np.arange(len(used))
        xy = xy[used]
        simp = remap[tri.simplices]
    else:
        simp = tri.simplices.copy()
    area = _cross2(xy[simp[:, 1]] - xy[simp[:, 0]], xy[simp[:, 2]] - xy[simp[:, 0]])
    simp[area < 0] = simp[area < 0][:, [0, 2, 1]]
    edges, counts = _edges_from_faces(simp)
    assign = np.where(counts == 1, "B", letter)
    coords = np.column_stack([xy, np.zeros(len(xy))])
    return _pattern(coords, edges, assign, simp, name="random_triangulated_disk",
                    n_points=npt, seed=int(seed), radius=r, assignment=letter)


#: Generators by name.
LIBRARY: dict[str, Callable[..., CreasePattern]] = {
    "single_crease": single_crease,
    "degree4_vertex": degree4_vertex,
    "waterbomb_vertex": waterbomb_vertex,
    "miura_ori": miura_ori,
    "yoshimura": yoshimura,
    "kresling": kresling,
    "square_twist": square_twist,
    "triangulated_grid": triangulated_grid,
    "random_triangulated_disk": random_triangulated_disk,
}


def get(name: str, **params) -> CreasePattern:
    """Build the library pattern ``name`` with keyword parameters.

    Examples
    --------
    >>> get("miura_ori", m=2, n=1).num_faces
    2
    >>> get("crane")
    Traceback (most recent call last):
    ...
    origami.errors.PatternError: unknown library pattern 'crane'; known: degree4_vertex, \
kresling, miura_ori, random_triangulated_disk, single_crease, square_twist, \
triangulated_grid, waterbomb_vertex, yoshimura
    """
    try:
        fn = LIBRARY[name]
    except KeyError:
        raise PatternError(f"unknown library pattern {name!r}; known: "
                           f"{', '.join(sorted(LIBRARY))}") from None
    try:
        return fn(**params)
    except PatternError as exc:
        raise PatternError(f"library pattern {name!r}: {exc}") from None
    except (TypeError, ValueError, OverflowError) as exc:  # a parameter of a wrong type
        raise PatternError(f"library pattern {name!r}: bad parameter: {exc}") from None
