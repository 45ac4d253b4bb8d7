"""The crease pattern: FOLD parallel arrays and their validation.

A :class:`CreasePattern` is a thin, immutable holder of the FOLD arrays
(``vertices_coords``, ``edges_vertices``, ``edges_assignment``, ``edges_foldAngle``,
``faces_vertices``).  Algorithms live in plain functions of the topic modules
(:mod:`origami.pattern.faces`, :mod:`origami.pattern.mesh`, ...), which take a pattern
or arrays first.

Conventions
-----------
* ``edges_assignment`` letters follow FOLD: ``B`` boundary, ``M`` mountain, ``V`` valley,
  ``F`` flat (facet), ``U`` unassigned/undriven, ``C`` cut, ``J`` join (triangulation
  edge added by the package).
* ``edges_foldAngle`` is in degrees with the FOLD sign (valley positive, mountain
  negative); ``NaN`` stands for FOLD's ``null`` (free / no target).
* ``faces_vertices`` are counter-clockwise seen from +z in the flat state.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from origami.errors import PatternError
from origami.tolerances import ANGLE_SLACK_DEG, GEOMETRY_RTOL, scaled

__all__ = [
    "ASSIGNMENTS",
    "FOLD_ASSIGNMENTS",
    "MAX_COORDINATE",
    "CreasePattern",
    "short_list",
    "validate_arrays",
]

#: Every FOLD edge assignment letter.
ASSIGNMENTS = ("B", "M", "V", "F", "U", "C", "J")
#: Assignments that are creases of the sheet (a dihedral angle lives on them).
FOLD_ASSIGNMENTS = ("M", "V", "F", "U", "J")


def short_list(seq, limit: int = 12) -> str:
    """``seq`` as a list for a message, cut after ``limit`` entries with the count of the
    rest (a face of 10^5 vertices must not make a 900 KB message).

    Examples
    --------
    >>> short_list(range(3)), short_list(range(20), 4)
    ('[0, 1, 2]', '[0, 1, 2, 3, ... (16 more)]')
    """
    items = [int(x) if isinstance(x, int | np.integer) else x for x in list(seq)]
    if len(items) <= limit:
        return str(items)
    return str(items[:limit])[:-1] + f", ... ({len(items) - limit} more)]"


#: Largest coordinate magnitude a pattern may have: squared lengths and areas of a pattern
#: this large stay far below the float maximum (1.8e308).
MAX_COORDINATE = 1e100


def _as_faces(faces: Sequence[Sequence[int]] | None) -> tuple[tuple[int, ...], ...] | None:
    if faces is None:
        return None
    if isinstance(faces, np.ndarray):  # rectangular input: one C-level conversion
        return tuple(map(tuple, faces.astype(np.int64, copy=False).tolist()))
    if isinstance(faces, tuple) and all(type(f) is tuple for f in faces):
        if all(type(v) is int for f in faces for v in f):
            return faces  # already canonical (e.g. from another CreasePattern)
    return tuple(tuple(int(v) for v in f) for f in faces)


@dataclasses.dataclass(frozen=True, eq=False)
class CreasePattern:
    """A crease pattern as FOLD parallel arrays.

    Parameters
    ----------
    vertices_coords : (V, 2) or (V, 3) float
        Vertex positions.  A pattern is *flat* when it is 2D or its z is zero.
    edges_vertices : (E, 2) int
        Vertex indices of each edge.
    edges_assignment : (E,) str
        One of ``B M V F U C J`` per edge.
    edges_foldAngle : (E,) float, optional
        Target fold angle in degrees (valley +, mountain -), NaN for none.  Missing means
        flat targets: 0 for creases and NaN for boundary edges.
    faces_vertices : sequence of sequences of int, optional
        Counter-clockwise vertex cycles of the faces of the sheet.
    metadata : dict, optional
        Other FOLD keys (``file_*``, ``frame_*``, unknown and namespaced keys), kept for
        round trips.
    source : str, optional
        Where the pattern came from (a file name), used in error messages.
    validate : bool
        Check the arrays (shapes, finiteness, indices, assignments); default True.

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                    [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    ...                    ["B", "B", "B", "B", "V"])
    >>> cp.num_vertices, cp.num_edges, cp.is_flat
    (4, 5, True)
    >>> cp.edges_foldAngle.tolist()
    [nan, nan, nan, nan, 0.0]
    >>> cp.vertices_coords.shape
    (4, 3)
    """

    vertices_coords: np.ndarray
    edges_vertices: np.ndarray
    edges_assignment: np.ndarray
    edges_foldAngle: np.ndarray | None = None
    faces_vertices: tuple[tuple[int, ...], ...] | None = None
    metadata: dict[str, Any] = dataclasses.field(default_factory=dict)
    source: str | None = None
    validate: dataclasses.InitVar[bool] = True

    def __post_init__(self, validate: bool) -> None:
        v, e, a, f = _convert(
            self.vertices_coords,
            self.edges_vertices,
            self.edges_assignment,
            self.edges_foldAngle,
            source=self.source,
        )
        faces = _as_faces(self.faces_vertices)
        if validate:
            classes = self.metadata.get("frame_classes") or ()
            folded = isinstance(classes, list | tuple) and "foldedForm" in classes
            validate_arrays(v, e, a, f, faces, source=self.source, allow_coincident=folded)
        for arr in (v, e, a, f):
            arr.setflags(write=False)
        object.__setattr__(self, "vertices_coords", v)
        object.__setattr__(self, "edges_vertices", e)
        object.__setattr__(self, "edges_assignment", a)
        object.__setattr__(self, "edges_foldAngle", f)
        object.__setattr__(self, "faces_vertices", faces)
        object.__setattr__(self, "metadata", dict(self.metadata))

    # -- derived sizes ---------------------------------------------------------------
    @property
    def num_vertices(self) -> int:
        """Number of vertices V."""
        return int(self.vertices_coords.shape[0])

    @property
    def num_edges(self) -> int:
        """Number of edges E."""
        return int(self.edges_vertices.shape[0])

    @property
    def num_faces(self) -> int:
        """Number of faces F (0 when faces are not known)."""
        return 0 if self.faces_vertices is None else len(self.faces_vertices)

    @property
    def is_flat(self) -> bool:
        """True when every z coordinate is zero (to 1e-9 of the pattern size)."""
        z = self.vertices_coords[:, 2]
        return bool(np.all(np.abs(z) <= scaled(GEOMETRY_RTOL, self.scale)))

    @property
    def scale(self) -> float:
        """Diameter of the vertex bounding box (a length scale for tolerances)."""
        if self.num_vertices == 0:
            return 0.0
        return float(np.linalg.norm(np.ptp(self.vertices_coords, axis=0)))

    @property
    def is_triangulated(self) -> bool:
        """True when faces are known and all are triangles."""
        return self.faces_vertices is not None and all(len(f) == 3 for f in self.faces_vertices)

    def edges_mask(self, *assignments: str) -> np.ndarray:
        """Boolean mask of edges whose assignment is one of ``assignments``.

        >>> cp = CreasePattern([[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BMB")
        >>> cp.edges_mask("M").tolist()
        [False, True, False]
        """
        return np.isin(self.edges_assignment, list(assignments))

    def replace(self, **changes: Any) -> CreasePattern:
        """A copy with some arrays replaced (validated again).

        >>> cp = CreasePattern([[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB")
        >>> cp.replace(vertices_coords=[[0, 0, 0], [2, 0, 0], [0, 2, 0]]).scale
        2.8284271247461903
        """
        return dataclasses.replace(self, **changes)

    def __repr__(self) -> str:
        letters, n = np.unique(self.edges_assignment, return_counts=True)
        counts = {str(a): int(k) for a, k in zip(letters, n, strict=True)}
        src = f", source={self.source!r}" if self.source else ""
        return (
            f"CreasePattern(V={self.num_vertices}, E={self.num_edges}, F={self.num_faces}, "
            f"assignments={counts}{src})"
        )


def _convert(vertices, edges, assignment, fold_angle, *, source=None):
    """Convert inputs once, at the boundary, to fresh arrays of the canonical dtypes."""
    try:
        v = np.array(vertices, dtype=float, copy=True)
    except (TypeError, ValueError) as exc:
        raise PatternError(f"vertices_coords is not numeric: {exc}", source=source) from None
    if v.size == 0:
        v = v.reshape(0, 3)
    if v.ndim != 2 or v.shape[1] not in (2, 3):
        raise PatternError(
            f"vertices_coords must have shape (V, 2) or (V, 3), got {v.shape}", source=source
        )
    if v.shape[1] == 2:
        v = np.column_stack([v, np.zeros(len(v))])
    try:
        e_raw = np.array(edges, dtype=float, copy=True)
    except (TypeError, ValueError) as exc:
        raise PatternError(f"edges_vertices is not numeric: {exc}", source=source) from None
    if e_raw.size == 0:
        e_raw = e_raw.reshape(0, 2)
    if e_raw.ndim != 2 or e_raw.shape[1] != 2:
        raise PatternError(
            f"edges_vertices must have shape (E, 2), got {e_raw.shape}", source=source
        )
    bad = ~np.isfinite(e_raw).all(axis=1) | (e_raw != np.round(e_raw)).any(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise PatternError(
            f"vertex indices must be whole numbers, got {e_raw[i].tolist()}",
            source=source,
            element=f"edge {i}",
        )
    e = e_raw.astype(np.int64)
    if isinstance(assignment, str):
        assignment = list(assignment)
    if isinstance(assignment, np.ndarray) and assignment.dtype.kind == "U":
        a = np.char.upper(assignment.astype("<U1"))
        if assignment.dtype.itemsize > 4 and (np.char.str_len(assignment) > 1).any():
            a = np.asarray(assignment, dtype=str)  # let validation name the bad letter
    else:
        a = np.array(["U" if x is None else str(x).upper() for x in assignment])
        if a.size == 0:
            a = a.astype("<U1")
    if a.shape != (len(e),):
        raise PatternError(
            f"edges_assignment must have one letter per edge ({len(e)}), got {a.shape[0]}",
            source=source,
        )
    if fold_angle is None:
        f = np.where(np.isin(a, ["B", "C"]), np.nan, 0.0)
    else:
        f = np.array([np.nan if x is None else x for x in fold_angle], dtype=float)
        if f.shape != (len(e),):
            raise PatternError(
                f"edges_foldAngle must have one value per edge ({len(e)}), got {f.shape}",
                source=source,
            )
    return v, e, a, f


def validate_arrays(
    vertices_coords: np.ndarray,
    edges_vertices: np.ndarray,
    edges_assignment: np.ndarray,
    edges_foldAngle: np.ndarray,
    faces_vertices: Sequence[Sequence[int]] | None = None,
    *,
    source: str | None = None,
    rtol: float = 1e-10,
    allow_coincident: bool = False,
) -> None:
    """Check FOLD arrays; raise :class:`~origami.errors.PatternError` naming the element.

    Parameters
    ----------
    vertices_coords : (V, 3) float
    edges_vertices : (E, 2) int
    edges_assignment : (E,) str
    edges_foldAngle : (E,) float
    faces_vertices : sequence of sequences of int, optional
    source : str, optional
        File name for messages.
    rtol : float
        Vertices closer than ``rtol`` times the pattern size are duplicates; edges shorter
        than that are zero-length.
    allow_coincident : bool
        Accept distinct vertices at one position (a folded form, FOLD ``frame_classes``
        containing ``"foldedForm"``, where different points of paper meet in space).
        :class:`CreasePattern` sets it from its metadata.

    Examples
    --------
    >>> import numpy as np
    >>> v = np.array([[0.0, 0, 0], [np.nan, 0, 0]])
    >>> validate_arrays(v, np.array([[0, 1]]), np.array(["B"]), np.array([np.nan]))
    Traceback (most recent call last):
    ...
    origami.errors.PatternError: vertex 1: coordinates must be finite, got [nan, 0.0, 0.0]
    """
    v, e, a, f = vertices_coords, edges_vertices, edges_assignment, edges_foldAngle
    nv = len(v)
    finite = np.isfinite(v).all(axis=1)
    if not finite.all():
        i = int(np.flatnonzero(~finite)[0])
        raise PatternError(
            f"coordinates must be finite, got {v[i].tolist()}", source=source, element=f"vertex {i}"
        )
    huge = (np.abs(v) > MAX_COORDINATE).any(axis=1) if v.size else np.zeros(0, bool)
    if huge.any():
        i = int(np.flatnonzero(huge)[0])
        raise PatternError(
            f"coordinates must be at most {MAX_COORDINATE:g} in magnitude (MAX_COORDINATE; "
            f"lengths and areas would overflow), got {v[i].tolist()}",
            source=source,
            element=f"vertex {i}",
        )
    if len(e):
        out = (e < 0) | (e >= nv)
        if out.any():
            i = int(np.flatnonzero(out.any(axis=1))[0])
            raise PatternError(
                f"refers to vertex {e[i].tolist()} but there are {nv} vertices (0..{nv - 1})",
                source=source,
                element=f"edge {i}",
            )
        loops = e[:, 0] == e[:, 1]
        if loops.any():
            i = int(np.flatnonzero(loops)[0])
            raise PatternError(
                f"joins vertex {e[i, 0]} to itself", source=source, element=f"edge {i}"
            )
    unknown = ~np.isin(a, ASSIGNMENTS)
    if unknown.any():
        i = int(np.flatnonzero(unknown)[0])
        raise PatternError(
            f"unknown assignment {str(a[i])!r}, expected one of {' '.join(ASSIGNMENTS)}",
            source=source,
            element=f"edge {i}",
        )
    bad_angle = np.isinf(f) | (np.abs(np.nan_to_num(f)) > 180.0 + ANGLE_SLACK_DEG)
    if bad_angle.any():
        i = int(np.flatnonzero(bad_angle)[0])
        raise PatternError(
            f"fold angle {f[i]} is outside [-180, 180] degrees", source=source, element=f"edge {i}"
        )
    scale = float(np.linalg.norm(np.ptp(v, axis=0))) if nv else 0.0
    tol = rtol * scale
    if len(e):
        lengths = np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
        short = lengths <= tol
        if short.any():
            i = int(np.flatnonzero(short)[0])
            raise PatternError(
                f"has zero length (vertices {e[i, 0]} and {e[i, 1]} coincide)",
                source=source,
                element=f"edge {i}",
            )
        key = np.sort(e, axis=1)
        _, first, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
        if (counts > 1).any():
            k = key[first[counts > 1][0]]
            dup = np.flatnonzero((key == k).all(axis=1))
            raise PatternError(
                f"duplicates edge {int(dup[0])} (both join vertices {k[0]} and {k[1]})",
                source=source,
                element=f"edge {int(dup[1])}",
            )
    if nv > 1 and not allow_coincident:
        from scipy.spatial import cKDTree

        pairs = cKDTree(v).query_pairs(max(tol, 0.0) if tol > 0 else 0.0, output_type="ndarray")
        if len(pairs):
            i, j = sorted(pairs[0].tolist())
            raise PatternError(
                f"coincides with vertex {i} at {v[i].tolist()}",
                source=source,
                element=f"vertex {j}",
            )
    if faces_vertices is not None:
        for k, face in enumerate(faces_vertices):
            if len(face) < 3:
                raise PatternError(
                    f"has {len(face)} vertices, expected at least 3",
                    source=source,
                    element=f"face {k}",
                )
            if any(x < 0 or x >= nv for x in face):
                raise PatternError(
                    f"refers to a vertex outside 0..{nv - 1}: {short_list(face)}",
                    source=source,
                    element=f"face {k}",
                )
            if len(set(face)) != len(face):
                raise PatternError(
                    f"repeats a vertex: {short_list(face)}", source=source, element=f"face {k}"
                )
