"""Set operations on integer arrays, sort-based (fast for 10^5-10^6 vertex or edge ids).

>>> import numpy as np
>>> unique_ints(np.array([3, 1, 3, 2])).tolist()
[1, 2, 3]
>>> isin_ints(np.array([1, 5]), np.array([1, 2])).tolist()
[True, False]
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "isin_ints",
    "unique_ints",
]


def unique_ints(a: np.ndarray) -> np.ndarray:
    """Sorted unique values (sort-based: NumPy 2.4's hash-based ``np.unique`` is ~50x
    slower on 10^5-10^6 integers on this kind of machine)."""
    s = np.sort(np.asarray(a).reshape(-1))
    if len(s) < 2:
        return s
    keep = np.empty(len(s), dtype=bool)
    keep[0] = True
    np.not_equal(s[1:], s[:-1], out=keep[1:])
    return s[keep]


def isin_ints(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.isin(a, b)`` for integer arrays, sort-based."""
    a = np.asarray(a)
    bs = np.sort(np.asarray(b).reshape(-1))
    if not len(bs):
        return np.zeros(a.shape, dtype=bool)
    idx = np.minimum(np.searchsorted(bs, a), len(bs) - 1)
    return bs[idx] == a
