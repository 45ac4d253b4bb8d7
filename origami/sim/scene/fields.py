"""The vocabulary of the scene schema: one :class:`Meta` record per document key.

Every scene value is declared once, as a dataclass field made by :func:`spec`, whose
metadata (a :class:`Meta`) says the key's kind, unit, range, choices, default, meaning and
user-facing label.  The parser (:mod:`.load`), the serialiser (:mod:`.dump`), the docs table
and the JSON Schema (:mod:`.docs`) all read these records; :class:`Checker` turns a wrong
value into a one-line :class:`~origami.errors.SceneError` naming the key path.

Examples
--------
>>> ck = Checker(None)
>>> m = Meta(kind="number", lo=0.0, lo_open=True, label="step")
>>> ck.value(m, 0.5, "sim.timestep")
0.5
>>> ck.value(m, -1, "sim.timestep")
Traceback (most recent call last):
...
origami.errors.SceneError: sim.timestep: step must be a finite number > 0, got -1
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from origami.errors import SceneError

__all__ = ["KINDS", "Checker", "Meta", "meta_of", "schema_fields", "show", "spec"]

#: Kinds of value a :class:`Meta` can declare.
KINDS = ("number", "integer", "string", "bool", "choice", "vector", "section", "list", "map",
         "custom")

_NOTHING = object()


@dataclasses.dataclass(frozen=True)
class Meta:
    """How one document key is read, written, documented and exposed as JSON Schema.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.  ``section``: a nested table read into ``cls``; ``list``: a
        list of such tables; ``map``: a table with integer-index keys (``"all"`` too when
        ``all_key``) whose values follow ``item``; ``custom``: read by the rule ``parse``
        names in :mod:`.load` (and written by the rule of the same name in :mod:`.dump`).
    doc : str
        Meaning, one sentence (goes into docs/scene.md and the JSON Schema description).
    key : str, optional
        Document key when it differs from the attribute name (e.g. ``"type"`` for
        ``JointSpec.kind``).
    unit, label : str
        SI unit, and the user-facing name used in messages and by the GUI.
    lo, hi, lo_open, hi_open : range of numbers (also of every vector entry).
    choices : tuple of str
        Accepted strings of a ``choice``; ``fold_case`` accepts any letter case.
    aliases : dict
        Other accepted inputs mapped to a choice (``{True: "auto"}``).
    rejected : dict
        Values refused with a specific explanation (``{"implicit": "why"}``).
    size : int or tuple of int
        Accepted lengths of a ``vector`` (``0``: any).
    auto : str, optional
        A string accepted instead of the value, meaning "derive it" (stored as None).
    required : bool or str
        The key must be present (a string is the hint shown when it is missing).
    missing : any
        Value used when the key is absent, when it differs from the dataclass default.
    cls : type, optional
        Dataclass of a ``section`` / ``list`` item / ``map`` item.
    item : Meta, optional
        Value declaration of a ``map`` item (when not a ``cls``).
    all_key : bool
        A ``map`` also accepts the key ``"all"``.
    parse : str, optional
        Rule name of a ``custom`` value.
    json : dict, optional
        JSON Schema of a ``custom`` value.
    extra : tuple of (key, doc)
        Further document keys read by a custom rule (documented beside this one).
    """

    kind: str
    doc: str = ""
    key: str | None = None
    unit: str = ""
    label: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple = ()
    fold_case: bool = False
    aliases: Mapping = dataclasses.field(default_factory=dict)
    rejected: Mapping = dataclasses.field(default_factory=dict)
    size: int | tuple = 3
    auto: str | None = None
    required: bool | str = False
    missing: Any = _NOTHING
    cls: type | None = None
    item: Meta | None = None
    all_key: bool = False
    parse: str | None = None
    json: Mapping | None = None
    extra: tuple = ()

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"Meta.kind must be one of {KINDS}, got {self.kind!r}")

    def range_text(self) -> str:
        """The accepted range as text, e.g. ``"in (0, 1e+13]"`` or ``"> 0"``."""
        return range_text(self.lo, self.hi, self.lo_open, self.hi_open)


def spec(default: Any = _NOTHING, *, compare: bool = True, **meta: Any) -> Any:
    """A dataclass field carrying its schema :class:`Meta` (``metadata["schema"]``).

    ``default`` may be a value or, for mutable defaults, a zero-argument ``factory=``.

    >>> import dataclasses
    >>> @dataclasses.dataclass(frozen=True)
    ... class A:
    ...     x: float = spec(1.0, kind="number", lo=0.0, doc="an x")
    >>> meta_of(dataclasses.fields(A)[0]).doc
    'an x'
    """
    factory = meta.pop("factory", None)
    md = {"schema": Meta(**meta)}
    if factory is not None:
        return dataclasses.field(default_factory=factory, compare=compare, metadata=md)
    if default is _NOTHING:
        return dataclasses.field(compare=compare, metadata=md)
    return dataclasses.field(default=default, compare=compare, metadata=md)


def meta_of(f: dataclasses.Field) -> Meta | None:
    """The :class:`Meta` of a dataclass field (None for fields outside the document)."""
    return f.metadata.get("schema")


def schema_fields(cls: type) -> list[tuple[dataclasses.Field, Meta, str]]:
    """``(field, meta, document key)`` of every schema field of ``cls``, in order."""
    return [(f, m, m.key or f.name) for f in dataclasses.fields(cls)
            if (m := meta_of(f)) is not None]


def field_default(f: dataclasses.Field, m: Meta) -> Any:
    """The value used when the key is absent (``Meta.missing``, else the field default)."""
    if m.missing is not _NOTHING:
        return m.missing
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return _NOTHING


def has_default(f: dataclasses.Field, m: Meta) -> bool:
    return field_default(f, m) is not _NOTHING


def range_text(lo, hi, lo_open=False, hi_open=False) -> str:
    if lo is None and hi is None:
        return ""
    if hi is None:
        return f"{'>' if lo_open else '>='} {lo:g}"
    if lo is None:
        return f"{'<' if hi_open else '<='} {hi:g}"
    return f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"


def show(x: Any, limit: int = 60) -> str:
    """``repr(x)`` cut to ``limit`` characters, so that a message stays one short line.

    >>> show(10**100), show("x" * 100)[-6:]
    ('1.000e+100', 'xxx...')
    """
    try:
        r = repr(x) if not isinstance(x, int) or abs(x) < 10**limit else f"{x:.3e}"
    except (ValueError, OverflowError):  # pragma: no cover - giant ints
        r = f"<{type(x).__name__}>"
    r = " ".join(r.split())
    return r if len(r) <= limit else r[:limit - 3] + "..."


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


class Checker:
    """Validation helpers producing one-line :class:`SceneError` s with key paths.

    Parameters
    ----------
    source : str, optional
        The scene file, prefixed to every message.
    """

    def __init__(self, source: str | None):
        self.source = source

    def err(self, key: str, msg: str) -> SceneError:
        return SceneError(msg, key=key, source=self.source)

    @staticmethod
    def _lead(label: str) -> str:
        return f"{label} " if label else ""

    def mapping(self, x: Any, key: str, allowed: tuple | None = None) -> dict:
        if not isinstance(x, Mapping):
            raise self.err(key, f"must be a table/object, got {type(x).__name__}")
        for k in x:
            if allowed is not None and k not in allowed:
                raise self.err(f"{key}.{k}" if key else str(k),
                               f"unknown key; accepted keys: {', '.join(allowed)}")
        return dict(x)

    def list(self, x: Any, key: str) -> list:
        if not isinstance(x, list | tuple):
            raise self.err(key, f"must be a list, got {type(x).__name__}")
        return list(x)

    def number(self, x: Any, key: str, lo: float | None = None, hi: float | None = None, *,
               lo_open: bool = False, hi_open: bool = False, label: str = "",
               alt: str | None = None) -> float:
        rng = range_text(lo, hi, lo_open, hi_open)
        what = f"{self._lead(label)}must be a finite number {rng}".rstrip()
        if alt is not None:
            what += f" or {alt!r}"
        if not _is_number(x):
            raise self.err(key, f"{what}, got {show(x)}")
        try:
            v = float(x)
        except OverflowError:  # an int beyond float range
            raise self.err(key, f"{what}, got {show(x)}") from None
        bad = not math.isfinite(v)
        if lo is not None:
            bad |= v <= lo if lo_open else v < lo
        if hi is not None:
            bad |= v >= hi if hi_open else v > hi
        if bad:
            raise self.err(key, f"{what}, got {show(x)}")
        return v

    def integer(self, x: Any, key: str, lo: int | None = None, hi: int | None = None, *,
                label: str = "") -> int:
        what = f"{self._lead(label)}must be an integer {range_text(lo, hi)}".rstrip()
        ok = _is_number(x) and (isinstance(x, int) or (math.isfinite(x) and x == int(x)))
        if not ok:
            raise self.err(key, f"{what}, got {show(x)}")
        v = int(x)
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise self.err(key, f"{what}, got {show(x)}")
        return v

    def choice(self, x: Any, key: str, options: tuple, *, fold_case: bool = False,
               label: str = "") -> str:
        if isinstance(x, str):
            for o in options:
                if x == o or (fold_case and x.lower() == o.lower()):
                    return o
        raise self.err(key, f"{self._lead(label)}must be one of "
                       f"{', '.join(map(repr, options))}, got {show(x)}")

    def vector(self, x: Any, key: str, n: int | tuple = 3, *, lo=None, hi=None, lo_open=False,
               hi_open=False, label: str = "") -> tuple:
        sizes = (n,) if isinstance(n, int) else n
        if not isinstance(x, list | tuple) or (0 not in sizes and len(x) not in sizes):
            want = " or ".join(str(s) for s in sizes if s) or "any number of"
            raise self.err(key, f"{self._lead(label)}must be a list of {want} numbers, "
                           f"got {show(x)}")
        return tuple(self.number(v, f"{key}[{i}]", lo, hi, lo_open=lo_open, hi_open=hi_open,
                                 label=label) for i, v in enumerate(x))

    def boolean(self, x: Any, key: str, *, label: str = "") -> bool:
        if not isinstance(x, bool):
            raise self.err(key, f"{self._lead(label)}must be true or false, got {show(x)}")
        return x

    def string(self, x: Any, key: str, *, label: str = "", nonempty: bool = False) -> str:
        if not isinstance(x, str) or (nonempty and not x):
            what = "a non-empty string" if nonempty else "a string"
            raise self.err(key, f"{self._lead(label)}must be {what}, got {show(x)}")
        return x

    def index_key(self, k: Any, key: str) -> int:
        """A table key that must be a non-negative integer index (``"3"`` -> 3)."""
        try:
            i = int(k)
        except (TypeError, ValueError):
            raise self.err(f"{key}.{k}", "keys must be integer indices") from None
        if i < 0 or str(i) != str(k).strip():
            raise self.err(f"{key}.{k}", "keys must be non-negative integer indices")
        return i

    def value(self, m: Meta, x: Any, key: str) -> Any:
        """Check a plain (non-section, non-custom) value against its declaration."""
        if m.auto is not None and x == m.auto:
            return None
        k, lab = m.kind, m.label
        if k == "number":
            return self.number(x, key, m.lo, m.hi, lo_open=m.lo_open, hi_open=m.hi_open,
                               label=lab, alt=m.auto)
        if k == "integer":
            return self.integer(x, key, m.lo, m.hi, label=lab)
        if k == "string":
            return self.string(x, key, label=lab, nonempty=m.required is not False)
        if k == "bool":
            return self.boolean(x, key, label=lab)
        if k == "choice":
            for a, to in m.aliases.items():
                if x is a or (type(x) is type(a) and x == a):
                    return to
            if isinstance(x, str):
                for bad, why in m.rejected.items():
                    if x.lower() == bad.lower():
                        raise self.err(key, f"{x!r} {why}")
            return self.choice(x, key, m.choices, fold_case=m.fold_case, label=lab)
        if k == "vector":
            return self.vector(x, key, m.size, lo=m.lo, hi=m.hi, lo_open=m.lo_open,
                               hi_open=m.hi_open, label=lab)
        raise TypeError(f"Checker.value cannot read kind {k!r}")  # pragma: no cover
