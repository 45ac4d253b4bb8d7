"""FOLD 1.0/1.1/1.2 files: read and write crease patterns and folded forms.

FOLD (https://github.com/edemaine/fold, ``doc/spec.md``) is JSON with parallel arrays
(``vertices_coords``, ``edges_vertices``, ``edges_assignment``, ``edges_foldAngle``,
``faces_vertices``) plus ``file_*``/``frame_*`` metadata and optional extra frames in
``file_frames``.

Reading (:func:`fold_to_pattern`, :func:`read_fold`)
----------------------------------------------------
* **Frames.**  Frame 0 is the top-level (key) frame and frame ``i >= 1`` is
  ``file_frames[i - 1]``.  ``frame`` may be an index or a frame class such as
  ``"creasePattern"`` (the first frame listing it).  By default the key frame is read if it
  has ``vertices_coords``, else the first frame that does.  A frame with
  ``frame_inherit: true`` starts from its ``frame_parent`` (recursively, default parent 0)
  and overrides the parent's keys with its own; ``file_*`` keys are never inherited.
* **Unknown and namespaced keys** (``cpedit:page``, ``faceOrders``, ``vertices_edges``...)
  are kept in :attr:`CreasePattern.metadata` and written back by :func:`pattern_to_fold`
  as long as they still describe the arrays: a file with ``file_frames`` or per-element
  keys gets ``metadata["origami:fold_digest"]`` (:func:`arrays_digest`), and a pattern
  whose arrays no longer match it (moved, re-meshed, renumbered...) is written without
  them (see :func:`pattern_to_fold`).
  Keys holding face indices (``faces_*``, ``*_faces``, ``faceOrders``) are dropped when the
  faces are rebuilt or re-oriented, because they would no longer match.  When a frame other
  than 0 is read, the result is a single-frame pattern and ``file_frames`` is dropped.
* **Flat 3D files.**  Origami Simulator writes crease patterns with 3D coordinates in the
  x-z plane (``y == 0``, e.g. ``BoxPleatPyramid.fold``); other tools write sheets lying
  in a tilted plane.  A 3D ``vertices_coords`` whose vertices all lie within ``1e-9`` of
  the pattern size of one plane (the plane of the two largest singular vectors of the
  centred coordinates; the smallest singular value must be at most ``1e-9 * size *
  sqrt(V)`` and then the largest distance at most ``1e-9 * size``) is a flat pattern.
  It is turned into the xy plane by a *proper rotation* (determinant +1, never a
  mirror), so the drawing keeps its handedness (a mirrored twist would be a different
  pattern).  The rotation takes the plane normal ``n`` to ``+z``, with the sign of ``n``
  chosen so that its largest component is positive; the new x axis is the old x axis
  projected into the plane (the old y axis when ``n`` is closest to x), and the new y
  axis is ``n x`` (new x).  The point ``p`` goes to ``(p . u, p . w)`` (no shift).  The
  axis-aligned files are exact special cases:
  ``z == 0``: ``(x, y, z) -> (x, y)``;
  ``y == 0``: ``(x, y, z) -> (x, -z)`` (a +90 degree turn about x; Origami Simulator
  stores an SVG point ``(u, v)`` as ``(u, 0, v)``, so this is exactly the SVG picture seen
  with the y axis up, the same frame :mod:`origami.pattern.svg_io` uses);
  ``x == 0``: ``(x, y, z) -> (y, z)`` (cyclic).  A face that is counter-clockwise seen
  from the tip of ``n`` stays counter-clockwise.
  Faces of a flat crease pattern are then made counter-clockwise (Origami Simulator's are
  clockwise in this frame); M/V and fold angles are unchanged by that.
* **Folded forms.**  A frame whose ``frame_classes`` contain ``"foldedForm"`` and whose
  geometry is not a flat, overlap-free sheet (3D coordinates like ``simple.fold`` and
  ``box.fold``, or a flat-folded state with coincident vertices like
  ``diagonal-folded.fold`` or with crossing edges) is loaded *as the folded state*: the
  coordinates are kept as they are (3D stays 3D), vertices may coincide (different points
  of paper meet in space), faces are kept as written and are not rebuilt when absent.
  Such a pattern is built with ``validate=False`` after the same checks as
  :func:`~origami.pattern.model.validate_arrays` except the coincident-vertex one
  (zero-length edges are still refused).
* **Faces** of a flat crease pattern that has no ``faces_vertices`` are rebuilt from the
  planar embedding (:func:`origami.pattern.faces.with_faces`).  Crossing edges make that
  impossible: they raise :class:`~origami.errors.PatternError` naming two crossing edges
  unless ``planarize=True`` (then :func:`origami.pattern.planarize.planarize` splits them).
* ``edges_foldAngle`` missing means flat targets (0 for creases, NaN for B/C edges);
  ``null`` entries become NaN.  FOLD 1.0's ``edges_foldAngles`` is read as well.  Missing
  ``edges_assignment`` is derived from faces when they exist (edges of one face are ``B``,
  others ``U``), else ``U``.

Writing (:func:`pattern_to_fold`, :func:`write_fold`)
-----------------------------------------------------
``file_spec`` 1.2, ``file_creator`` ``"origami"``, 2D coordinates for flat patterns (3D
otherwise), NaN angles as ``null``, ``faces_vertices`` always (rebuilt for flat patterns
without faces), metadata keys written back.  :func:`write_fold` writes a temporary file in
the target directory and renames it over the target (``os.replace``), so a failed write
never leaves half a file.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import reprlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from origami.atomic import atomic_write_text
from origami.errors import PatternError
from origami.pattern.model import ASSIGNMENTS, CreasePattern, short_list, validate_arrays
from origami.tolerances import ANGLE_SLACK_DEG, GEOMETRY_RTOL

__all__ = [
    "DIGEST_KEY",
    "FOLD_SPEC",
    "arrays_digest",
    "fold_to_pattern",
    "pattern_to_fold",
    "read_fold",
    "write_fold",
]

#: The FOLD specification version written by :func:`pattern_to_fold`.
FOLD_SPEC = 1.2
#: The arrays that become the fields of a :class:`CreasePattern`.
_CORE = (
    "vertices_coords",
    "edges_vertices",
    "edges_assignment",
    "edges_foldAngle",
    "edges_foldAngles",
    "faces_vertices",
)
#: Relative tolerance for an identically zero coordinate axis (as in ``CreasePattern.is_flat``).
_FLAT_RTOL = GEOMETRY_RTOL
#: Relative tolerance for coincident vertices (as in ``validate_arrays``).
_DUP_RTOL = 1e-10


# --------------------------------------------------------------------------------------
# frames
# --------------------------------------------------------------------------------------
def _frames(d: Mapping[str, Any], source: str | None) -> list[Mapping[str, Any]]:
    frames: list[Mapping[str, Any]] = [d]
    extra = d.get("file_frames")
    if extra is None:
        return frames
    if not isinstance(extra, list):
        raise PatternError(
            f"file_frames must be an array of frame objects, got {type(extra).__name__}",
            source=source,
        )
    for i, fr in enumerate(extra):
        if not isinstance(fr, dict):
            raise PatternError(
                f"must be a JSON object, got {type(fr).__name__}",
                source=source,
                element=f"file_frames[{i}] (frame {i + 1})",
            )
        frames.append(fr)
    return frames


def _resolve_frame(frames, index: int, source: str | None) -> dict[str, Any]:
    """The keys of frame ``index`` with ``frame_inherit`` applied (``file_*`` excluded)."""
    chain: list[int] = []
    i = index
    while True:
        if i in chain:
            loop = " -> ".join(str(k) for k in [*chain, i])
            raise PatternError(f"frame_parent chain is a cycle: {loop}", source=source)
        chain.append(i)
        fr = frames[i]
        if i == 0 or not fr.get("frame_inherit", False):
            break
        parent = fr.get("frame_parent", 0)
        if isinstance(parent, bool) or not isinstance(parent, int) or not 0 <= parent < len(frames):
            raise PatternError(
                f"frame_parent must be a frame index 0..{len(frames) - 1}, got {parent!r}",
                source=source,
                element=f"frame {i}",
            )
        i = parent
    merged: dict[str, Any] = {}
    for k in reversed(chain):
        for key, value in frames[k].items():
            if key.startswith("file_"):
                continue
            merged[key] = value
    merged.pop("frame_inherit", None)
    merged.pop("frame_parent", None)
    return merged


def _choose_frame(frames, frame, source: str | None) -> int:
    n = len(frames)
    if frame is None:
        if "vertices_coords" in frames[0]:
            return 0
        for i in range(n):
            if "vertices_coords" in _resolve_frame(frames, i, source):
                return i
        raise PatternError("no frame has vertices_coords", source=source)
    if isinstance(frame, str):
        for i in range(n):
            classes = _resolve_frame(frames, i, source).get("frame_classes") or []
            if isinstance(classes, list) and frame in classes:
                return i
        raise PatternError(f"no frame has frame_classes containing {frame!r}", source=source)
    if isinstance(frame, bool) or not isinstance(frame, int | np.integer):
        raise PatternError(f"frame must be an index or a frame class, got {frame!r}", source=source)
    if not -n <= frame < n:
        raise PatternError(
            f"frame {frame} does not exist; the file has frames 0..{n - 1}", source=source
        )
    return int(frame) % n


# --------------------------------------------------------------------------------------
# array parsing with element-level messages
# --------------------------------------------------------------------------------------
_NUMBER_TYPES = frozenset((int, float))
#: Indices beyond this are refused before they reach int64 arrays.
_MAX_INDEX = 2**53


_ANGLE_TYPES = frozenset((int, float, type(None)))
_LETTERS = frozenset(ASSIGNMENTS) | frozenset(x.lower() for x in ASSIGNMENTS)


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict, _REPR.maxstring, _REPR.maxother = 3, 6, 4, 30, 30


def _brief(x: Any, limit: int) -> str:
    """A short repr of a value from a file (depth- and length-limited: a value nested
    thousands deep must not raise RecursionError while being described)."""
    return _REPR.repr(x)[:limit]


def _fast_array(raw: list, dtype, types: frozenset) -> np.ndarray | None:
    """``raw`` (a list of equal-length lists) as an array when every entry has one of
    ``types`` (checked in C, so ``True`` or ``"1"`` never pass); else None (the caller's
    element-by-element checks then name the bad entry)."""
    if not raw or set(map(type, raw)) != {list}:
        return None
    if not set(map(type, itertools.chain.from_iterable(raw))) <= types:
        return None
    try:
        return np.array(raw, dtype=dtype)
    except (ValueError, OverflowError):
        return None


_MAX_FLOAT_INT = 2**1023  # integers beyond this overflow float conversion


def _is_number(x: Any) -> bool:
    return type(x) in _NUMBER_TYPES or (
        isinstance(x, int | float | np.number) and not isinstance(x, bool | np.bool_)
    )


def _all_numbers(row: list) -> bool:
    types = set(map(type, row))
    return types <= _NUMBER_TYPES or all(_is_number(x) for x in row)


def _all_indices(row: list) -> bool:
    """Whole, finite numbers (ints, or floats like ``3.0``)."""
    types = set(map(type, row))
    if types == {int}:
        return not row or (-_MAX_INDEX < min(row) and max(row) < _MAX_INDEX)
    return all(
        _is_number(x) and abs(x) < _MAX_INDEX and math.isfinite(x) and float(x).is_integer()
        for x in row
    )


def _parse_coords(raw: Any, source: str | None) -> np.ndarray:
    if not isinstance(raw, list):
        raise PatternError(
            f"vertices_coords must be an array of coordinate arrays, got {type(raw).__name__}",
            source=source,
        )
    fast = _fast_array(raw, float, _NUMBER_TYPES)
    if fast is not None and fast.ndim == 2 and fast.shape[1] in (2, 3):
        v = fast
        bad = ~np.isfinite(v).all(axis=1)
        if not bad.any():
            return v
    dims = set()
    for i, row in enumerate(raw):
        if not isinstance(row, list) or not 2 <= len(row) <= 3:
            raise PatternError(
                f"coordinates must be an array of 2 or 3 numbers, got {_brief(row, 80)}",
                source=source,
                element=f"vertex {i}",
            )
        if not _all_numbers(row):
            raise PatternError(
                f"coordinates must be numbers, got {_brief(row, 80)}",
                source=source,
                element=f"vertex {i}",
            )
        for x in row:
            if isinstance(x, int) and not -_MAX_FLOAT_INT < x < _MAX_FLOAT_INT:
                raise PatternError(
                    f"coordinate {_brief(x, 40)} is too large for a floating-point number",
                    source=source,
                    element=f"vertex {i}",
                )
        dims.add(len(row))
    if not raw:
        return np.zeros((0, 2))
    if dims == {2}:
        v = np.array(raw, dtype=float)
    elif dims == {3}:
        v = np.array(raw, dtype=float)
    else:  # mixed: FOLD says unspecified coordinates are zero
        v = np.array([list(r) + [0.0] * (3 - len(r)) for r in raw], dtype=float)
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise PatternError(
            f"coordinates must be finite numbers, got {v[i].tolist()}",
            source=source,
            element=f"vertex {i}",
        )
    return v


def _parse_edges(raw: Any, source: str | None) -> np.ndarray:
    if not isinstance(raw, list):
        raise PatternError(
            f"edges_vertices must be an array of [u, v] pairs, got {type(raw).__name__}",
            source=source,
        )
    fast = _fast_array(raw, np.int64, frozenset((int,)))
    if fast is not None and fast.ndim == 2 and fast.shape[1] == 2:
        if not len(fast) or np.abs(fast).max() < _MAX_INDEX:
            return fast
    for i, row in enumerate(raw):
        ok = isinstance(row, list) and len(row) == 2 and _all_indices(row)
        if not ok:
            raise PatternError(
                f"expected a pair [u, v] of vertex indices, got {_brief(row, 80)}",
                source=source,
                element=f"edge {i}",
            )
    return np.array(raw, dtype=np.int64).reshape(-1, 2)


def _parse_assignment(raw: Any, n_edges: int, source: str | None) -> list[str]:
    if not isinstance(raw, list):
        raise PatternError(
            f"edges_assignment must be an array of letters, got {type(raw).__name__}",
            source=source,
        )
    if len(raw) != n_edges:
        raise PatternError(
            f"edges_assignment has {len(raw)} entries but there are {n_edges} edges",
            source=source,
        )
    if set(map(type, raw)) <= {str} and set(raw) <= _LETTERS:
        return [a.upper() for a in raw]
    out = []
    for i, a in enumerate(raw):
        letter = a.upper() if isinstance(a, str) else None
        if letter not in ASSIGNMENTS:
            raise PatternError(
                f"unknown assignment {_brief(a, 40)}, expected one of {' '.join(ASSIGNMENTS)}",
                source=source,
                element=f"edge {i}",
            )
        out.append(letter)
    return out


def _parse_angles(raw: Any, n_edges: int, key: str, source: str | None) -> np.ndarray:
    if not isinstance(raw, list):
        raise PatternError(
            f"{key} must be an array of numbers or null, got {type(raw).__name__}", source=source
        )
    if len(raw) != n_edges:
        raise PatternError(
            f"{key} has {len(raw)} entries but there are {n_edges} edges", source=source
        )
    if set(map(type, raw)) <= _ANGLE_TYPES and not any(
            type(x) is int and abs(x) > 1000 for x in raw):
        out = np.array(raw, dtype=float)  # None -> NaN
        ok = np.isnan(out) | ((out >= -180.0 - ANGLE_SLACK_DEG) & (out <= 180.0 + ANGLE_SLACK_DEG))
        finite_or_none = np.isfinite(out) | np.array([x is None for x in raw], dtype=bool)
        if ok.all() and finite_or_none.all():
            return np.clip(out, -180.0, 180.0)
    out = np.empty(n_edges)
    for i, x in enumerate(raw):
        if x is None:
            out[i] = np.nan
        elif _is_number(x) and -180.0 - ANGLE_SLACK_DEG <= x <= 180.0 + ANGLE_SLACK_DEG:
            out[i] = min(max(float(x), -180.0), 180.0)
        else:
            raise PatternError(
                "fold angle must be a number of degrees in [-180, 180] or null, got "
                f"{_brief(x, 40)}",
                source=source,
                element=f"edge {i}",
            )
    return out


def _parse_faces(raw: Any, n_vertices: int, source: str | None) -> list[list[int]]:
    if not isinstance(raw, list):
        raise PatternError(
            f"faces_vertices must be an array of vertex-index arrays, got {type(raw).__name__}",
            source=source,
        )
    if set(map(type, raw)) <= {list}:
        lengths = np.fromiter(map(len, raw), dtype=np.int64, count=len(raw))
        types = set(map(type, itertools.chain.from_iterable(raw)))
        if types <= {int} and (not len(raw) or lengths.min() >= 3):
            try:
                flat = np.fromiter(
                    itertools.chain.from_iterable(raw), dtype=np.int64, count=int(lengths.sum())
                ) if len(raw) else np.zeros(0, dtype=np.int64)
            except OverflowError:  # an index beyond int64: the loop below names the face
                flat = None
            if flat is not None and (
                    not len(flat) or (flat.min() >= 0 and flat.max() < n_vertices)):
                return list(raw)
    faces = []
    for k, face in enumerate(raw):
        ok = isinstance(face, list) and _all_indices(face)
        if not ok:
            raise PatternError(
                f"expected an array of vertex indices, got {_brief(face, 80)}",
                source=source,
                element=f"face {k}",
            )
        f = face if set(map(type, face)) == {int} else [int(x) for x in face]
        if len(f) < 3:
            raise PatternError(
                f"has {len(f)} vertices, expected at least 3", source=source, element=f"face {k}"
            )
        if min(f) < 0 or max(f) >= n_vertices:
            raise PatternError(
                f"refers to a vertex outside 0..{n_vertices - 1}: {short_list(f)}",
                source=source,
                element=f"face {k}",
            )
        faces.append(f)
    return faces


def _edges_from_faces(faces: list[list[int]]) -> tuple[np.ndarray, list[str]]:
    count: dict[tuple[int, int], int] = {}
    order: list[tuple[int, int]] = []
    for f in faces:
        for a, b in zip(f, f[1:] + f[:1], strict=True):
            key = (min(a, b), max(a, b))
            if key not in count:
                count[key] = 0
                order.append(key)
            count[key] += 1
    edges = np.array(order, dtype=np.int64).reshape(-1, 2)
    return edges, ["B" if count[k] == 1 else "U" for k in order]


# --------------------------------------------------------------------------------------
# geometry helpers
# --------------------------------------------------------------------------------------
def _plane_frame(normal: np.ndarray) -> np.ndarray:
    """Rows ``u, w, n``: a proper rotation taking the unit ``normal`` to ``+z``.

    The sign of ``n`` makes its largest component (the first of equal ones) positive;
    ``u`` is the x axis projected into the plane, or the y axis when ``n`` is closest to x;
    ``w = n x u``.  For ``n = +z, +y, +x`` this gives the maps ``(x, y)``, ``(x, -z)`` and
    ``(y, z)`` of the axis-aligned cases.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    k = int(np.argmax(np.abs(n)))
    if n[k] < 0:
        n = -n
    axis = np.eye(3)[1 if k == 0 else 0]
    u = axis - (axis @ n) * n
    u /= np.linalg.norm(u)
    w = np.cross(n, u)
    return np.array([u, w, n])


def _flatten(v: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Map a 3D vertex set lying in one plane to the xy plane by a proper rotation.

    Returns the (V, 2) coordinates and the rotation (rows ``u, w, n``; the 2D point is
    ``(p . u, p . w)``), or ``v`` itself and ``None`` when the set is not planar to
    ``_FLAT_RTOL`` of its diameter (largest distance from the best plane).
    """
    if v.shape[1] == 2 or len(v) == 0:
        return v, None
    scale = float(np.linalg.norm(np.ptp(v, axis=0)))
    tol = _FLAT_RTOL * max(scale, 1e-300)
    zero = np.abs(v).max(axis=0) <= tol
    # identically zero axes: the exact special cases of the rule in _plane_frame
    if zero[2]:
        return v[:, :2].copy(), np.eye(3)
    if zero[1]:
        return np.column_stack([v[:, 0], 0.0 - v[:, 2]]), _plane_frame([0.0, 1.0, 0.0])
    if zero[0]:
        return np.column_stack([v[:, 1], v[:, 2]]), _plane_frame([1.0, 0.0, 0.0])
    if len(v) < 3:
        return v, None
    centred = v - v.mean(axis=0)
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    if sv[-1] > tol * math.sqrt(len(v)):  # the RMS distance already exceeds tol
        return v, None
    normal = vt[-1]
    if np.abs(centred @ normal).max() > tol:
        return v, None
    rot = _plane_frame(normal)
    return v @ rot[:2].T, rot


def _crosses(v2: np.ndarray, e: np.ndarray) -> bool:
    """True if some edges cross (overlapping layers of a flat-folded state)."""
    from origami.pattern.planarize import find_crossings

    ok = len(e) == 0 or (e.min() >= 0 and e.max() < len(v2))
    return bool(ok and len(find_crossings(v2, e)))


def _has_coincident(v: np.ndarray) -> bool:
    if len(v) < 2:
        return False
    from scipy.spatial import cKDTree

    scale = float(np.linalg.norm(np.ptp(v, axis=0)))
    return cKDTree(v).query_pairs(_DUP_RTOL * scale, output_type="ndarray").shape[0] > 0


def _signed_areas(v2: np.ndarray, faces) -> np.ndarray:
    """Shoelace areas of ragged faces, vectorised."""
    if not faces:
        return np.zeros(0)
    lengths = np.fromiter((len(f) for f in faces), dtype=np.int64, count=len(faces))
    idx = np.fromiter((x for f in faces for x in f), dtype=np.int64, count=int(lengths.sum()))
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    nxt = np.arange(len(idx)) + 1
    ends = starts + lengths
    nxt[ends - 1] = starts
    p, q = v2[idx], v2[idx[nxt]]
    cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    return 0.5 * np.add.reduceat(cross, starts)


def _validate_folded(v, e, a, f, faces, source):
    """validate_arrays without the coincident-vertex check (a folded state may touch)."""
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise PatternError(
            f"coordinates must be finite, got {v[i].tolist()}", source=source, element=f"vertex {i}"
        )
    # distinct stand-in positions: every other check of validate_arrays applies unchanged
    proxy = np.column_stack([np.arange(len(v), dtype=float), np.zeros((len(v), 2))])
    validate_arrays(proxy, e, a, f, faces, source=source)
    if len(e):
        scale = float(np.linalg.norm(np.ptp(v, axis=0)))
        lengths = np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
        short = lengths <= _DUP_RTOL * scale
        if short.any():
            i = int(np.flatnonzero(short)[0])
            raise PatternError(
                f"has zero length (vertices {e[i, 0]} and {e[i, 1]} coincide)",
                source=source,
                element=f"edge {i}",
            )


_FACE_INDEXED = ("faceOrders",)  # face indices (edgeOrders index edges)


def _drop_face_keys(meta: dict[str, Any]) -> None:
    for key in list(meta):
        if key.startswith("faces_") or key.endswith("_faces") or key in _FACE_INDEXED:
            del meta[key]


#: FOLD keys indexing edges or faces without a ``edges_``/``faces_`` prefix.
_ORDER_KEYS = ("faceOrders", "edgeOrders")
#: Metadata key holding :func:`arrays_digest` of the arrays the FOLD metadata describes.
DIGEST_KEY = "origami:fold_digest"


def _per_element(key: str) -> str | None:
    """``"vertices_"``, ``"edges_"`` or ``"faces_"`` if ``key`` is a per-element array key.

    Also namespaced ones (``"cpedit:vertices_x"``, the part after the last ``:``).
    """
    base = key.rsplit(":", 1)[-1] if not key.startswith(("vertices_", "edges_", "faces_")) else key
    for prefix in ("vertices_", "edges_", "faces_"):
        if base.startswith(prefix):
            return prefix
    return None


def _describes_arrays(key: str) -> bool:
    """Metadata that describes the vertex/edge/face arrays (stale when they change)."""
    return key == "file_frames" or key in _ORDER_KEYS or _per_element(key) is not None


def arrays_digest(cp: CreasePattern) -> str:
    """A fingerprint of the arrays of ``cp`` (coordinates, edges, assignments, angles, faces).

    :func:`fold_to_pattern` stores it in ``metadata["origami:fold_digest"]`` when the file
    has metadata describing the arrays (``file_frames``, ``vertices_*``, ``edges_*``,
    ``faces_*``, ``faceOrders``, ``edgeOrders``); :func:`pattern_to_fold` compares it with
    the pattern it writes to tell whether that metadata still applies.

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB")
    >>> moved = CreasePattern([[0, 0], [2, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB")
    >>> arrays_digest(cp) == arrays_digest(cp), arrays_digest(cp) == arrays_digest(moved)
    (True, False)
    """
    import hashlib

    h = hashlib.blake2b(digest_size=16)
    h.update(np.ascontiguousarray(cp.vertices_coords, dtype=np.float64).tobytes())
    h.update(b"|")
    h.update(np.ascontiguousarray(cp.edges_vertices, dtype=np.int64).tobytes())
    h.update(b"|")
    h.update("".join(cp.edges_assignment.tolist()).encode())
    h.update(b"|")
    angles = np.asarray(cp.edges_foldAngle, dtype=np.float64)
    h.update(np.where(np.isnan(angles), np.inf, angles).tobytes())  # one NaN spelling
    h.update(b"|")
    if cp.faces_vertices is None:
        h.update(b"none")
    else:
        faces = cp.faces_vertices
        lengths = np.fromiter(map(len, faces), dtype=np.int64, count=len(faces))
        flat = np.fromiter(
            (x for fc in faces for x in fc), dtype=np.int64, count=int(lengths.sum())
        )
        h.update(lengths.tobytes())
        h.update(flat.tobytes())
    return h.hexdigest()


def _frames_consistent(frames: Any, sizes: dict[str, int]) -> bool:
    """Without a digest: every frame inheriting the key frame's arrays matches their sizes."""
    if not isinstance(frames, list):
        return False
    for fr in frames:
        if not isinstance(fr, dict):
            return False
        if not fr.get("frame_inherit", False):
            continue  # a self-contained frame
        for key, value in fr.items():
            prefix = _per_element(key)
            if prefix and (not isinstance(value, list) or len(value) != sizes[prefix]):
                return False
    return True


# --------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------
def fold_to_pattern(
    d: Mapping[str, Any],
    *,
    source: str | None = None,
    frame: int | str | None = None,
    planarize: bool = False,
) -> CreasePattern:
    """A :class:`CreasePattern` from a parsed FOLD dictionary.

    Parameters
    ----------
    d : dict
        The FOLD JSON object.
    source : str, optional
        File name for error messages and :attr:`CreasePattern.source`.
    frame : int or str, optional
        Frame index (0 = key frame, ``i`` = ``file_frames[i - 1]``) or a frame class
        (first frame listing it).  Default: the key frame if it has vertices, else the first
        frame that has them.
    planarize : bool
        Split crossing edges and merge near vertices (:func:`~origami.pattern.planarize.
        planarize`) before faces are built.  Without it, crossing edges in a flat crease
        pattern raise :class:`~origami.errors.PatternError`.

    Returns
    -------
    CreasePattern
        With ``faces_vertices`` (rebuilt if the file has none and the pattern is a flat
        crease pattern) and the other keys in ``metadata``.  See the module docstring for
        flat 3D files and folded forms.

    Raises
    ------
    PatternError
        Naming the file, the element (``vertex 3``, ``edge 12``, ``face 0``, ``frame 2``)
        and what was expected.

    Examples
    --------
    >>> d = {"vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
    ...      "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    ...      "edges_assignment": ["B", "B", "B", "B", "V"],
    ...      "edges_foldAngle": [None, None, None, None, 90],
    ...      "cpedit:page": {"xMax": 1}}
    >>> cp = fold_to_pattern(d)
    >>> cp.edges_foldAngle.tolist(), cp.metadata["cpedit:page"]
    ([nan, nan, nan, nan, 90.0], {'xMax': 1})
    >>> sorted(map(sorted, cp.faces_vertices))
    [[0, 1, 2], [0, 2, 3]]

    A 3D file in the x-z plane (as Origami Simulator writes) is flat:

    >>> cp = fold_to_pattern({"vertices_coords": [[0, 0, 0], [2, 0, 0], [0, 0, 1]],
    ...                       "edges_vertices": [[0, 1], [1, 2], [2, 0]],
    ...                       "edges_assignment": ["B", "B", "B"]})
    >>> cp.is_flat, cp.vertices_coords[:, :2].tolist()
    (True, [[0.0, 0.0], [2.0, 0.0], [0.0, -1.0]])
    """
    cp = _fold_to_pattern(d, source=source, frame=frame, planarize=planarize)
    if any(_describes_arrays(key) for key in cp.metadata):
        cp.metadata[DIGEST_KEY] = arrays_digest(cp)
    return cp


def _fold_to_pattern(d, *, source, frame, planarize) -> CreasePattern:
    if not isinstance(d, Mapping):
        raise PatternError(
            f"a FOLD file must be a JSON object, got {type(d).__name__}", source=source
        )
    frames = _frames(d, source)
    index = _choose_frame(frames, frame, source)
    fr = _resolve_frame(frames, index, source)
    where = f"frame {index}: " if index else ""

    def err_source() -> str | None:
        if index == 0:
            return source
        return f"{source}: frame {index}" if source else f"frame {index}"

    src = err_source()
    if "vertices_coords" not in fr:
        raise PatternError(
            f"{where}vertices_coords is missing (the frame has no geometry)", source=source
        )
    v = _parse_coords(fr["vertices_coords"], src)
    faces = None
    if fr.get("faces_vertices") is not None:
        faces = _parse_faces(fr["faces_vertices"], len(v), src)
    if fr.get("edges_vertices") is not None:
        e = _parse_edges(fr["edges_vertices"], src)
        if fr.get("edges_assignment") is not None:
            a = _parse_assignment(fr["edges_assignment"], len(e), src)
        elif faces is not None:
            face_edges, derived = _edges_from_faces(faces)
            kind = {tuple(p): x for p, x in zip(face_edges.tolist(), derived, strict=True)}
            a = [kind.get((min(p), max(p)), "U") for p in e.tolist()]
        else:
            a = ["U"] * len(e)
    elif faces is not None:
        e, a = _edges_from_faces(faces)
    else:
        e, a = np.zeros((0, 2), dtype=np.int64), []
    angle_key = "edges_foldAngle" if "edges_foldAngle" in fr else "edges_foldAngles"
    f = None
    if fr.get(angle_key) is not None:
        f = _parse_angles(fr[angle_key], len(e), angle_key, src)

    # metadata: everything that is not one of the arrays above
    meta: dict[str, Any] = {}
    if index == 0:
        meta.update({k: val for k, val in d.items() if k not in _CORE})
    else:
        meta.update(
            {k: val for k, val in d.items() if k.startswith("file_") and k != "file_frames"}
        )
        meta.update({k: val for k, val in fr.items() if k not in _CORE})
    classes = fr.get("frame_classes") or []
    folded_class = isinstance(classes, list) and "foldedForm" in classes

    v2, _axis = _flatten(v)
    flat = v2.shape[1] == 2
    if faces is not None:
        from origami.pattern.topology import check_faces_match_edges

        check_faces_match_edges(v, e, faces, source=src)
    if folded_class and (not flat or _has_coincident(v2) or _crosses(v2, e)):
        # a folded state: keep the coordinates as written
        cp = CreasePattern(v, e, a, f, faces, metadata=meta, source=source, validate=False)
        _validate_folded(
            cp.vertices_coords,
            cp.edges_vertices,
            cp.edges_assignment,
            cp.edges_foldAngle,
            cp.faces_vertices,
            src,
        )
        return cp

    if planarize and flat:
        from origami.pattern.planarize import planarize as _planarize

        ff = f
        if ff is None:
            ff = np.where(np.isin(np.array(a, dtype="<U1"), ["B", "C"]), np.nan, 0.0)
        try:
            v2, e, a, f, report = _planarize(v2, e, a, ff, return_report=True)
        except PatternError as exc:
            raise PatternError(exc.detail, source=src, element=exc.element) from None
        if report.changed:
            faces = None  # vertex/edge indices changed: rebuild the faces
            for key in [k for k in meta if k.startswith(("vertices_", "edges_"))]:
                del meta[key]
    if faces is None and flat:
        _drop_face_keys(meta)
    cp = CreasePattern(v2, e, a, f, faces, metadata=meta, source=source)
    if not flat:
        return cp
    if cp.faces_vertices is None:
        # with_faces refuses crossing edges itself (naming two of them), at no extra cost
        return _with_faces(cp)
    if not planarize:
        _refuse_crossings(cp, src)
    areas = _signed_areas(cp.vertices_coords[:, :2], cp.faces_vertices)
    cw = areas < 0
    if cw.any():
        fixed = tuple(
            tuple(fc[::-1]) if c else fc for fc, c in zip(cp.faces_vertices, cw, strict=True)
        )
        _drop_face_keys(meta)
        cp = CreasePattern(
            cp.vertices_coords,
            cp.edges_vertices,
            cp.edges_assignment,
            cp.edges_foldAngle,
            fixed,
            metadata=meta,
            source=source,
            validate=False,
        )
    return cp


def _refuse_crossings(cp: CreasePattern, source: str | None) -> None:
    try:
        from origami.pattern.planarize import find_crossings
    except ImportError:  # pragma: no cover - planarize is part of this package
        return
    pairs = find_crossings(cp.vertices_coords[:, :2], cp.edges_vertices)
    if len(pairs):
        i, j = (int(x) for x in pairs[0])
        raise PatternError(
            f"crosses or touches edge {j} away from a shared vertex ({len(pairs)} such pairs); "
            "the edges do not form a planar graph (load with planarize=True / --planarize to "
            "split them at their intersections)",
            source=source,
            element=f"edge {i}",
        )


def _with_faces(cp: CreasePattern) -> CreasePattern:
    try:
        from origami.pattern.faces import with_faces
    except ImportError:  # faces are written by another module; without it keep none
        return cp
    return with_faces(cp)


def _json_number(x: float) -> float | int | None:
    if not math.isfinite(x):
        return None
    xi = int(x)
    return xi if xi == x and abs(x) < 2**53 else float(x)


def pattern_to_fold(cp: CreasePattern) -> dict[str, Any]:
    """The FOLD 1.2 dictionary of a pattern (JSON-serialisable, NaN written as ``null``).

    Parameters
    ----------
    cp : CreasePattern

    Returns
    -------
    dict
        ``file_spec`` 1.2, ``file_creator`` ``"origami"``, the metadata keys of ``cp`` and
        the arrays: ``vertices_coords`` ((V, 2) for flat patterns, else (V, 3)),
        ``edges_vertices``, ``edges_assignment``, ``edges_foldAngle`` and
        ``faces_vertices`` (rebuilt for a flat pattern that has none).  Metadata that
        describes the arrays (``file_frames``, per-element arrays ``vertices_*``,
        ``edges_*``, ``faces_*`` - also namespaced, ``ns:edges_x`` - and ``faceOrders``,
        ``edgeOrders``) is written only while it still applies: when
        ``metadata["origami:fold_digest"]`` (set by :func:`fold_to_pattern`) differs from
        :func:`arrays_digest` of ``cp``, the pattern was changed after reading and all of
        that metadata is dropped; without a digest, a per-element array is dropped when
        its length differs from the pattern's and ``file_frames`` is dropped when a frame
        inheriting the key frame holds such an array of the wrong length.  The digest key
        itself is never written.

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB",
    ...                    faces_vertices=[[0, 1, 2]])
    >>> d = pattern_to_fold(cp)
    >>> d["file_spec"], d["vertices_coords"][1], d["edges_foldAngle"]
    (1.2, [1, 0], [None, None, None])
    """
    stored = cp.metadata.get(DIGEST_KEY)
    changed = stored is not None and stored != arrays_digest(cp)
    if cp.faces_vertices is None and cp.is_flat:
        cp = _with_faces(cp)
    out: dict[str, Any] = {"file_spec": FOLD_SPEC, "file_creator": "origami"}
    sizes = {"vertices_": cp.num_vertices, "edges_": cp.num_edges, "faces_": cp.num_faces}
    for key, value in cp.metadata.items():
        if key in ("file_spec", "file_creator", DIGEST_KEY) or key in _CORE:
            continue
        if changed and _describes_arrays(key):
            continue  # the arrays changed since the file was read
        prefix = _per_element(key)
        if prefix and (not isinstance(value, list) or len(value) != sizes[prefix]):
            continue
        if key in _ORDER_KEYS and cp.faces_vertices is None:
            continue
        if key == "file_frames" and stored is None and not _frames_consistent(value, sizes):
            continue
        out[key] = value
    flat = cp.is_flat
    coords = cp.vertices_coords[:, :2] if flat else cp.vertices_coords
    attrs = out.get("frame_attributes")
    if isinstance(attrs, list):
        dim = "2D" if flat else "3D"
        other = "3D" if flat else "2D"
        out["frame_attributes"] = [dim if x == other else x for x in attrs]
    if "frame_classes" not in out:
        out["frame_classes"] = ["creasePattern" if flat else "foldedForm"]
    out["vertices_coords"] = [[_json_number(x) for x in row] for row in coords.tolist()]
    out["edges_vertices"] = cp.edges_vertices.tolist()
    out["edges_assignment"] = cp.edges_assignment.tolist()
    out["edges_foldAngle"] = [_json_number(x) for x in cp.edges_foldAngle.tolist()]
    if cp.faces_vertices is not None:
        out["faces_vertices"] = [list(fc) for fc in cp.faces_vertices]
    return out


def _dumps(d: Mapping[str, Any]) -> str:
    """FOLD JSON with one top-level key per line and one array row per line."""
    lines = []
    for key, value in d.items():
        try:
            if isinstance(value, list) and value and all(isinstance(x, list) for x in value):
                rows = ",\n    ".join(json.dumps(x, allow_nan=False) for x in value)
                text = f"[\n    {rows}\n  ]"
            else:
                text = json.dumps(value, allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise PatternError(
                f"cannot be written as FOLD JSON (expected JSON values without NaN/inf): {exc}",
                element=f"key {key!r}",
            ) from None
        lines.append(f"  {json.dumps(key)}: {text}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def read_fold(
    path: str | os.PathLike, *, frame: int | str | None = None, planarize: bool = False
) -> CreasePattern:
    """Read a FOLD file (see :func:`fold_to_pattern` for ``frame`` and ``planarize``).

    Raises
    ------
    OSError
        The file cannot be read (the message names it).
    PatternError
        Malformed JSON (with line and column) or FOLD content.

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "bad.fold")
    >>> _ = open(path, "w").write('{"vertices_coords": [[0, 0],')
    >>> read_fold(path)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    origami.errors.PatternError: ...bad.fold: malformed JSON at line 1 column 29: Expecting value
    """
    path = Path(path)
    source = str(path)
    data = path.read_bytes()
    try:
        d = json.loads(data.decode("utf-8-sig"))
    except UnicodeDecodeError as exc:
        raise PatternError(
            f"not UTF-8 text ({exc.reason} at byte {exc.start})", source=source
        ) from None
    except json.JSONDecodeError as exc:
        raise PatternError(
            f"malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}", source=source
        ) from None
    except RecursionError:
        raise PatternError("JSON nested too deeply", source=source) from None
    return fold_to_pattern(d, source=source, frame=frame, planarize=planarize)


def write_fold(cp: CreasePattern, path: str | os.PathLike) -> None:
    """Write ``cp`` as a FOLD 1.2 file, atomically (temporary file + ``os.replace``).

    Examples
    --------
    >>> import tempfile, os
    >>> cp = CreasePattern([[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB",
    ...                    faces_vertices=[[0, 1, 2]])
    >>> path = os.path.join(tempfile.mkdtemp(), "t.fold")
    >>> write_fold(cp, path)
    >>> read_fold(path).num_faces
    1
    """
    atomic_write_text(path, _dumps(pattern_to_fold(cp)))
