"""Study parameters: what is varied, where it is written, which values it takes.

:class:`Parameter` is one varied parameter (its target key paths with an optional
``scale * value + offset``, its values or range); :func:`parse_parameter` reads one from a
study file's ``parameters`` table.  :func:`run_id` names a run by the hash of its parameter
values and :func:`fingerprint` hashes the fixed part of a study.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from origami.studies.errors import StudyError
from origami.studies.paths import apply_path, parse_path

__all__ = ["PARAMETER_KEYS", "Parameter", "canonical", "fingerprint", "parse_parameter",
           "run_id"]

#: Keys of a parameter spec.
PARAMETER_KEYS = ("name", "path", "values", "range", "num", "spacing", "integer")


def _err(key: str, msg: str, source: str | None) -> StudyError:
    return StudyError(msg, key=key, source=source)


def canonical(x: Any) -> Any:
    """Plain Python scalars/lists (numpy scalars converted) for JSON and hashing."""
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return [canonical(v) for v in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [canonical(v) for v in x]
    if isinstance(x, dict):
        return {str(k): canonical(v) for k, v in x.items()}
    return x


def run_id(params: Mapping) -> str:
    """The id of a run: 16 hex digits of the SHA-256 of its parameter values.

    The values are written as canonical JSON (sorted keys, shortest round-trip floats), so
    the same parameters always get the same id, whichever process computes it.

    >>> run_id({"a": 1.0, "b": 2}) == run_id({"b": 2, "a": 1.0}), len(run_id({}))
    (True, 16)
    """
    text = json.dumps(canonical(dict(params)), sort_keys=True, separators=(",", ":"),
                      allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def fingerprint(obj: Any) -> str:
    """SHA-256 (16 hex digits) of a JSON-able object (the study's fixed part)."""
    text = json.dumps(canonical(obj), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclasses.dataclass(frozen=True)
class Parameter:
    """One varied parameter.

    Attributes
    ----------
    name : str
        Column name in the results table.
    targets : tuple of (path, scale, offset)
        Where the value is written (``scale * value + offset``).
    values : tuple or None
        Explicit values.
    range : (lo, hi) or None
    num : int or None
        Points of a range in grid/zip designs.
    spacing : {"linear", "log"}
    integer : bool
        Round values to integers.
    """

    name: str
    targets: tuple
    values: tuple | None = None
    range: tuple | None = None
    num: int | None = None
    spacing: str = "linear"
    integer: bool = False

    def _finish(self, x):
        return int(round(float(x))) if self.integer else float(x)

    def grid_values(self) -> list:
        """The values of a grid or zip design.

        >>> Parameter("k", (("k", 1.0, 0.0),), range=(2.5e-4, 4e-3), num=5,
        ...           spacing="log").grid_values()
        [0.00025, 0.0005, 0.001, 0.002, 0.004]
        """
        if self.values is not None:
            return list(self.values)
        lo, hi = self.range
        if self.spacing == "log":
            xs = np.geomspace(lo, hi, self.num)
        else:
            xs = np.linspace(lo, hi, self.num)
        # 12 significant digits: 5e-4, not 0.0004999999999999999 (ids and tables stay tidy)
        return [self._finish(float(f"{x:.12g}")) for x in xs]

    def from_unit(self, u: float):
        """The value at ``u`` in [0, 1] of the range (log-spaced ranges in log space), or
        the list entry ``floor(u * n)`` of a list.

        >>> p = Parameter("k", (("k", 1.0, 0.0),), range=(1.0, 100.0), spacing="log")
        >>> round(p.from_unit(0.5), 12), p.from_unit(1.0)
        (10.0, 100.0)
        """
        u = min(max(float(u), 0.0), 1.0)
        if self.values is not None:
            return self.values[min(int(u * len(self.values)), len(self.values) - 1)]
        lo, hi = self.range
        if self.spacing == "log":
            x = math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo)))
        else:
            x = lo + u * (hi - lo)
        return self._finish(min(max(x, lo), hi))

    def to_unit(self, x: float) -> float:
        """Inverse of :meth:`from_unit` for ranged parameters."""
        lo, hi = self.range
        if self.spacing == "log":
            return (math.log(x) - math.log(lo)) / (math.log(hi) - math.log(lo))
        return (float(x) - lo) / (hi - lo)

    def write(self, doc: Any, value: Any) -> Any:
        """``doc`` with ``value`` written at every target path (a new document)."""
        for path, scale, offset in self.targets:
            v = value
            if (scale, offset) != (1.0, 0.0):
                if isinstance(value, bool) or not isinstance(value, int | float) \
                        or not _finite(value):
                    raise StudyError(f"a scaled parameter takes finite numbers, got "
                                     f"{str(value)[:40]}", key=f"parameters.{self.name}")
                v = scale * float(value) + offset
            doc = apply_path(doc, path, v)
        return doc


def _finite(x) -> bool:
    """A finite number that converts to float (a huge int does not)."""
    try:
        return math.isfinite(float(x))
    except OverflowError:
        return False


def _number(x, key, src, *, positive=False):
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not _finite(x):
        raise _err(key, f"must be a finite number, got {x!r}", src)
    if positive and x <= 0:
        raise _err(key, f"must be > 0, got {x!r}", src)
    return x


def parse_parameter(name: str, spec: Any, key: str, src: str | None, kind: str) -> Parameter:
    """Read the parameter ``name`` from its spec (a table of :data:`PARAMETER_KEYS`).

    Parameters
    ----------
    name : str
    spec : mapping
        The spec without ``name``.
    key : str
        Its key path in the study (``parameters.kp``), for messages.
    src : str or None
        The study file.
    kind : {"scene", "case"}
        Case studies write validation settings (plain names), scene studies key paths.

    Raises
    ------
    StudyError
        Naming ``key`` (and the sub-key) of the first wrong value.

    Examples
    --------
    >>> parse_parameter("k", {"path": "material.young", "range": [1e8, 1e9], "num": 2},
    ...                 "parameters.k", None, "scene").grid_values()
    [100000000.0, 1000000000.0]
    """
    if not isinstance(spec, Mapping):
        raise _err(key, f"must be a table with values or range, got {spec!r}", src)
    unknown = set(spec) - set(PARAMETER_KEYS)
    if unknown:
        raise _err(key, f"unknown keys {sorted(unknown)}; accepted: {list(PARAMETER_KEYS)}", src)
    raw = spec.get("path", name)
    raw = raw if isinstance(raw, list) else [raw]
    if not raw:
        raise _err(f"{key}.path", "must name at least one key path", src)
    targets = []
    for i, t in enumerate(raw):
        tkey = f"{key}.path" if len(raw) == 1 else f"{key}.path[{i}]"
        if isinstance(t, Mapping):
            extra = set(t) - {"path", "scale", "offset"}
            if extra or "path" not in t:
                raise _err(tkey, "must be a key path or {path, scale, offset}", src)
            tp = t["path"]
            scale = float(_number(t.get("scale", 1.0), f"{tkey}.scale", src))
            offset = float(_number(t.get("offset", 0.0), f"{tkey}.offset", src))
        else:
            tp, scale, offset = t, 1.0, 0.0
        if not isinstance(tp, str):
            raise _err(tkey, f"must be a string key path, got {tp!r}", src)
        if kind == "case":
            from origami.validate.cases import Settings

            fields = [f.name for f in dataclasses.fields(Settings)]
            if tp not in fields:
                raise _err(tkey, f"{tp!r} is not a validation setting; settings: "
                           f"{', '.join(fields)}", src)
        else:
            try:
                parse_path(tp)
            except StudyError as exc:
                raise _err(tkey, exc.detail, src) from None
        targets.append((tp, scale, offset))
    spacing = spec.get("spacing", "linear")
    if spacing not in ("linear", "log"):
        raise _err(f"{key}.spacing", f"must be 'linear' or 'log', got {spacing!r}", src)
    integer = spec.get("integer", False)
    if not isinstance(integer, bool):
        raise _err(f"{key}.integer", f"must be true or false, got {integer!r}", src)
    values = rng = num = None
    if ("values" in spec) == ("range" in spec):
        raise _err(key, "needs exactly one of 'values' (a list) or 'range' ([lo, hi])", src)
    if "values" in spec:
        values = spec["values"]
        if not isinstance(values, list) or not values:
            raise _err(f"{key}.values", f"must be a non-empty list, got {values!r}", src)
        values = tuple(canonical(values))
        if "num" in spec:
            raise _err(f"{key}.num", "only applies to a range", src)
    else:
        r = spec["range"]
        if not isinstance(r, list) or len(r) != 2:
            raise _err(f"{key}.range", f"must be [lo, hi], got {r!r}", src)
        lo = float(_number(r[0], f"{key}.range[0]", src))
        hi = float(_number(r[1], f"{key}.range[1]", src))
        if not lo < hi:
            raise _err(f"{key}.range", f"needs lo < hi, got {r!r}", src)
        if spacing == "log" and lo <= 0:
            raise _err(f"{key}.range", f"log spacing needs lo > 0, got {r!r}", src)
        rng = (lo, hi)
        if "num" in spec:
            num = spec["num"]
            if isinstance(num, bool) or not isinstance(num, int) or num < 2:
                raise _err(f"{key}.num", f"must be an integer >= 2, got {num!r}", src)
    return Parameter(name=name, targets=tuple(targets), values=values, range=rng, num=num,
                     spacing=spacing, integer=integer)
