"""Request parsing for the GUI: typed fields of a JSON edit, each refused with one clear line.

Every edit the page sends is a JSON object; these helpers read one field each, check its
type and range and raise :class:`DesignError` naming the field (and, where the caller
passes it, the element) otherwise.  The size limits of a design live here too.

Examples
--------
>>> number({"x": 2}, "x"), integer({"id": 3.0}, "id"), id_list({"ids": [4, 4, 2]}, "ids")
(2.0, 3, [4, 2])
>>> number({"x": float("nan")}, "x")
Traceback (most recent call last):
...
origami.gui.requests.DesignError: 'x' must be finite, got nan
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

from origami.errors import OrigamiError

__all__ = [
    "LIMITS",
    "DesignError",
    "boolean",
    "id_list",
    "integer",
    "interval",
    "number",
    "snap",
    "string",
    "vec3",
]

#: Size limits of a design (requests beyond them are refused).
LIMITS = {
    "vertices": 50_000,
    "edges": 150_000,
    "faces": 60_000,
    "joints": 3_000,
    "actuators": 1_000,
    "objects": 64,
    "undo": 200,
    "coordinate": 1e6,
    "name": 64,
}


class DesignError(OrigamiError, ValueError):
    """An edit cannot be applied; the message names the element or key and what was expected.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    element : str, optional
        The offending element (``"vertex 7"``), prefixed to the message.
    key : str, optional
        The request field or scene key path the message is about.

    Examples
    --------
    >>> str(DesignError("no such vertex", element="vertex 7"))
    'vertex 7: no such vertex'
    >>> DesignError("must be > 0", key="material.young").key
    'material.young'
    """

    def __init__(self, message: str, *, element: str | None = None, key: str | None = None):
        # the message names the element, not the key (the page shows the key by its field)
        super().__init__(f"{element}: {message}" if element else message)
        self.element = element
        self.key = key
        self.detail = " ".join(str(message).split())


def snap(value: float, grid: float) -> float:
    """Round ``value`` to the nearest multiple of ``grid`` (no rounding when grid <= 0).

    Examples
    --------
    >>> snap(0.26, 0.25), snap(-0.13, 0.25), snap(0.3, 0)
    (0.25, -0.25, 0.3)
    """
    if grid <= 0:
        return float(value)
    q = round(float(value) / grid) * grid
    # remove binary noise (0.30000000000000004 -> 0.3) without changing the grid point
    return float(round(q, 12))


def number(req: Mapping, key: str, *, lo: float | None = None, hi: float | None = None,
           default: Any = ..., allow_none: bool = False, label: str | None = None) -> Any:
    """A finite number in ``[lo, hi]`` (default: the coordinate limit) from ``req[key]``.

    ``label`` is the user-facing name used in the message (default ``key``).
    """
    name = label or key
    if key not in req or (req[key] is None and not allow_none):
        if default is ...:
            raise DesignError(f"missing number {name!r}", key=name)
        return default
    v = req[key]
    if v is None and allow_none:
        return None
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise DesignError(f"{name!r} must be a number, got {v!r}", key=name)
    v = float(v)
    if not math.isfinite(v):
        raise DesignError(f"{name!r} must be finite, got {v}", key=name)
    lim = LIMITS["coordinate"]
    lo = -lim if lo is None else lo
    hi = lim if hi is None else hi
    if not lo <= v <= hi:
        raise DesignError(f"{name!r} = {v:g} is outside [{lo:g}, {hi:g}]", key=name)
    return v


def integer(req: Mapping, key: str, *, default: Any = ...) -> int:
    """An integer id from ``req[key]`` (a float with an integer value is accepted)."""
    if key not in req:
        if default is ...:
            raise DesignError(f"missing integer {key!r}", key=key)
        return default
    v = req[key]
    if isinstance(v, bool) or not isinstance(v, int):
        if isinstance(v, float) and v.is_integer():
            return int(v)
        raise DesignError(f"{key!r} must be an integer id, got {v!r}", key=key)
    return int(v)


def id_list(req: Mapping, key: str) -> list[int]:
    """A non-empty list of integer ids (one id alone is accepted), in order, each once."""
    v = req.get(key)
    if isinstance(v, int | float) and not isinstance(v, bool):
        v = [v]
    if not isinstance(v, list) or not v:
        raise DesignError(f"{key!r} must be a non-empty list of integer ids, got {v!r}",
                          key=key)
    if len(v) > LIMITS["vertices"]:
        raise DesignError(f"{key!r} lists {len(v)} ids, at most {LIMITS['vertices']}", key=key)
    return list(dict.fromkeys(integer({key: x}, key) for x in v))


def vec3(v: Any, key: str) -> tuple[float, float, float]:
    """Three finite numbers ``[x, y, z]``."""
    if not isinstance(v, list | tuple) or len(v) != 3:
        raise DesignError(f"{key!r} must be a list of 3 numbers, got {v!r}", key=key)
    return tuple(number({key: c}, key) for c in v)  # type: ignore[return-value]


def string(req: Mapping, key: str, choices: Iterable[str] | None = None, *,
           default: Any = ..., upper: bool = False) -> str:
    """A short string, optionally one of ``choices``."""
    if key not in req or req[key] is None:
        if default is ...:
            raise DesignError(f"missing {key!r}", key=key)
        return default
    v = req[key]
    if not isinstance(v, str) or len(v) > LIMITS["name"]:
        raise DesignError(f"{key!r} must be a string of at most {LIMITS['name']} characters",
                          key=key)
    if upper:
        v = v.upper()
    if choices is not None:
        choices = tuple(choices)
        if v not in choices:
            raise DesignError(f"{key!r} = {v!r}, expected one of {', '.join(choices)}", key=key)
    return v


def boolean(req: Mapping, key: str, default: Any = ...) -> bool:
    """``true`` or ``false``."""
    if key not in req:
        if default is ...:
            raise DesignError(f"missing true/false {key!r}", key=key)
        return default
    v = req[key]
    if not isinstance(v, bool):
        raise DesignError(f"{key!r} must be true or false, got {v!r}", key=key)
    return v


def interval(req: Mapping, key: str) -> list[float] | None:
    """``[low, high]`` with low < high, or None when absent."""
    v = req.get(key)
    if v is None:
        return None
    if not isinstance(v, list | tuple) or len(v) != 2:
        raise DesignError(f"{key!r} must be [low, high], got {v!r}", key=key)
    lo, hi = (number({key: c}, key) for c in v)
    if not lo < hi:
        raise DesignError(f"{key!r} must have low < high, got [{lo:g}, {hi:g}]", key=key)
    return [lo, hi]
