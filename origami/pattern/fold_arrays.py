"""FOLD dictionaries as parsed JSON: frames and arrays checked element by element.

The reading half of :mod:`origami.pattern.fold_io` that knows nothing of geometry: which
frame to read (:func:`fold_frames`, :func:`choose_frame`, :func:`resolve_frame` with
``frame_inherit``) and the parsers of the FOLD arrays (``vertices_coords``,
``edges_vertices``, ``edges_assignment``, ``edges_foldAngle``, ``faces_vertices``), each
of which raises :class:`~origami.errors.PatternError` naming the offending element
(``vertex 3``, ``edge 7``...) and what was expected.  Well-formed arrays take a fast
vectorised path; the element-by-element loop only runs to name the bad entry.

>>> parse_edges([[0, 1], [1, 2]], None).tolist()
[[0, 1], [1, 2]]
>>> parse_assignment(["b", "M"], 2, None)
['B', 'M']
"""

from __future__ import annotations

import itertools
import math
import reprlib
from collections.abc import Mapping
from typing import Any

import numpy as np

from origami.errors import PatternError
from origami.pattern.model import ASSIGNMENTS, refuse_first, short_list
from origami.tolerances import ANGLE_SLACK_DEG

__all__ = [
    "choose_frame",
    "edges_from_faces",
    "fold_frames",
    "parse_angles",
    "parse_assignment",
    "parse_coords",
    "parse_edges",
    "parse_faces",
    "resolve_frame",
]


def fold_frames(d: Mapping[str, Any], source: str | None) -> list[Mapping[str, Any]]:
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


def resolve_frame(frames, index: int, source: str | None) -> dict[str, Any]:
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


def choose_frame(frames, frame, source: str | None) -> int:
    n = len(frames)
    if frame is None:
        if "vertices_coords" in frames[0]:
            return 0
        for i in range(n):
            if "vertices_coords" in resolve_frame(frames, i, source):
                return i
        raise PatternError("no frame has vertices_coords", source=source)
    if isinstance(frame, str):
        for i in range(n):
            classes = resolve_frame(frames, i, source).get("frame_classes") or []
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


def parse_coords(raw: Any, source: str | None) -> np.ndarray:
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
    refuse_first(~np.isfinite(v).all(axis=1),
                 lambda i: f"coordinates must be finite numbers, got {v[i].tolist()}",
                 source=source)
    return v


def parse_edges(raw: Any, source: str | None) -> np.ndarray:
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


def parse_assignment(raw: Any, n_edges: int, source: str | None) -> list[str]:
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


def parse_angles(raw: Any, n_edges: int, key: str, source: str | None) -> np.ndarray:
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


def parse_faces(raw: Any, n_vertices: int, source: str | None) -> list[list[int]]:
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


def edges_from_faces(faces: list[list[int]]) -> tuple[np.ndarray, list[str]]:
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
