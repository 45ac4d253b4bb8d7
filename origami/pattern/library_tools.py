"""Parameter checks and array builders shared by the generators of :mod:`origami.pattern.library`.

Every check turns a bad parameter (a string, NaN, a negative count, a pattern larger than
:data:`MAX_LIBRARY_VERTICES`) into a one-line :class:`~origami.errors.PatternError`;
:func:`edges_from_faces` and :func:`library_pattern` build the FOLD arrays of a generated
sheet.

>>> check_count("m", 3), check_positive("a", 2)
(3, 2.0)
>>> edges_from_faces([[0, 1, 2], [0, 2, 3]])[0].tolist()
[[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Sequence

import numpy as np

from origami.errors import PatternError
from origami.pattern.model import ASSIGNMENTS, CreasePattern

__all__ = [
    "MAX_LIBRARY_VERTICES",
    "check_budget",
    "check_count",
    "check_letter",
    "check_number",
    "check_number_array",
    "check_positive",
    "cross2",
    "edges_from_faces",
    "fold_targets",
    "library_pattern",
]


# -- helpers ---------------------------------------------------------------------------
#: Largest pattern a library function builds (estimated before allocating anything).
MAX_LIBRARY_VERTICES = 1_000_000


def check_number(name: str, value) -> float:
    """``value`` as a float, or a one-line PatternError (strings, lists, None...)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise PatternError(f"{name} must be a number, got {reprlib.repr(value)}")
    return float(value)


def check_number_array(name: str, values) -> np.ndarray:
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


def check_positive(name: str, value: float) -> float:
    v = check_number(name, value)
    if not math.isfinite(v) or v <= 0:
        raise PatternError(f"{name} must be a positive finite number, got {reprlib.repr(value)}")
    return v


def check_count(name: str, value: int, minimum: int = 1) -> int:
    ok = not isinstance(value, bool) and isinstance(value, int | float | np.integer | np.floating)
    if ok:
        v = float(value)
        ok = math.isfinite(v) and v == int(v) and v >= minimum
    if not ok:
        raise PatternError(f"{name} must be an integer >= {minimum}, got {reprlib.repr(value)}")
    return int(value)


def check_budget(vertices: float, what: str) -> None:
    """Refuse a pattern estimated at more than :data:`MAX_LIBRARY_VERTICES` vertices."""
    if vertices > MAX_LIBRARY_VERTICES:
        raise PatternError(f"{what} would have about {vertices:.3g} vertices, more than the "
                           f"limit {MAX_LIBRARY_VERTICES} (MAX_LIBRARY_VERTICES)")


def check_letter(name: str, value: str, allowed: Sequence[str] = ASSIGNMENTS) -> str:
    v = str(value).upper()
    if v not in allowed:
        raise PatternError(f"{name} must be one of {' '.join(allowed)}, got {reprlib.repr(value)}")
    return v


def edges_from_faces(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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


def cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def fold_targets(assignment: np.ndarray) -> np.ndarray:
    return np.where(np.isin(assignment, ["B", "C"]), np.nan, 0.0)


def library_pattern(coords, edges, letters, faces, targets=None, name="", **meta) -> CreasePattern:
    letters = np.asarray(letters)
    fa = fold_targets(letters) if targets is None else np.asarray(targets, dtype=float)
    metadata = {"file_creator": "origami.library", "origami:library": {"name": name, **meta}}
    return CreasePattern(coords, edges, letters, fa, [list(map(int, f)) for f in faces],
                         metadata=metadata, source=f"library:{name}")
