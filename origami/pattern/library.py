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
from collections.abc import Callable, Sequence

import numpy as np

from origami.errors import PatternError
from origami.pattern.int_arrays import unique_ints
from origami.pattern.library_tools import (  # noqa: F401  (MAX_LIBRARY_VERTICES: old path)
    MAX_LIBRARY_VERTICES,
    check_budget,
    check_count,
    check_letter,
    check_number_array,
    check_positive,
    cross2,
    edges_from_faces,
    library_pattern,
)
from origami.pattern.model import CreasePattern, short_list
from origami.pattern.tessellations import kresling, miura_ori, miura_state, square_twist, yoshimura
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
    w, h = check_positive("width", width), check_positive("height", height)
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
    return library_pattern(coords, edges, ["B"] * 6 + [letter], [[0, 1, 4, 5], [1, 2, 3, 4]], fa,
                    name="single_crease", width=w, height=h, fold_angle=rho)


# -- single vertices -------------------------------------------------------------------
def _single_vertex(sectors_deg: Sequence[float], letters: Sequence[str], radius: float,
                   name: str, **meta) -> CreasePattern:
    """A vertex at the origin with creases to a boundary polygon through their endpoints.

    Crease ``k`` leaves at angle ``sum(sectors[:k])``.  Sector ``k`` (between creases ``k``
    and ``k + 1``) is the triangle ``0, k, k+1`` when it is below 180 degrees, else the
    polygon through an extra boundary vertex on the bisector.
    """
    s = check_number_array("sector angles", sectors_deg).reshape(-1)
    n = len(s)
    if not np.isfinite(s).all() or (s <= 0).any():
        raise PatternError("sector angles must be positive and finite, got "
                           f"{short_list(s.tolist())}")
    if abs(s.sum() - 360.0) > GEOMETRY_RTOL * 360:
        raise PatternError(f"sector angles must sum to 360 degrees, got {s.sum():.12g}")
    r = check_positive("radius", radius)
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
    return library_pattern(np.array(coords), edges, assign, faces, name=name,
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
    s = check_number_array("sector_angles", sector_angles).reshape(-1)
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
    n = check_count("n", n)
    m = n if m is None else check_count("m", m)
    check_budget((m + 1.0) * (n + 1.0), f"triangulated_grid(n={n}, m={m})")
    h = check_positive("size", size)
    letter = check_letter("assignment", assignment, ("M", "V", "F", "U", "J"))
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
    edges, counts = edges_from_faces(tris)
    assign = np.where(counts == 1, "B", letter)
    return library_pattern(coords, edges, assign, tris, name="triangulated_grid", n=n, m=m, size=h,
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

    npt = check_count("n_points", n_points, 3)
    check_budget(float(npt), f"random_triangulated_disk(n_points={npt})")
    r = check_positive("radius", radius)
    letter = check_letter("assignment", assignment, ("M", "V", "F", "U", "J"))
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
    area = cross2(xy[simp[:, 1]] - xy[simp[:, 0]], xy[simp[:, 2]] - xy[simp[:, 0]])
    simp[area < 0] = simp[area < 0][:, [0, 2, 1]]
    edges, counts = edges_from_faces(simp)
    assign = np.where(counts == 1, "B", letter)
    coords = np.column_stack([xy, np.zeros(len(xy))])
    return library_pattern(coords, edges, assign, simp, name="random_triangulated_disk",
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
