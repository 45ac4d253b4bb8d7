"""Limits and hostile-input checks of SVG files, applied before svgelements expands them.

An SVG can expand without bound (``<use>`` chains doubling at every step, nested groups,
megabyte path strings) or carry non-finite numbers.  :func:`check_expansion` reads the XML
once with the standard library's expat parser and refuses a file that would pass the
limits below, or that has a ``<use>`` cycle; :func:`check_geometry_attrs` checks the
geometry attributes of one shape as it is read.  Each refusal is a
:class:`~origami.errors.PatternError` naming the element.

>>> check_expansion(b'<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0 L1 1"/></svg>', None)
"""

from __future__ import annotations

import re

from origami.errors import PatternError
from origami.pattern.model import MAX_COORDINATE

__all__ = [
    "check_segment_count",
    "MAX_PATH_CHARS",
    "MAX_SVG_DEPTH",
    "MAX_SVG_ELEMENTS",
    "MAX_SVG_SEGMENTS",
    "MAX_SVG_USES",
    "check_expansion",
    "check_geometry_attrs",
    "finite_number",
]


_PATH_CHARS = re.compile(r"^[\sMmZzLlHhVvCcSsQqTtAa0-9eE.,+\-]*$")


_BAD_NUMBER = re.compile(r"(?i)\b(nan|inf|infinity)\b")


_GEOMETRY_ATTRS = ("x", "y", "width", "height", "x1", "y1", "x2", "y2", "points", "d", "transform")


def check_geometry_attrs(attrs: dict, element: str, source: str | None) -> None:
    for key in _GEOMETRY_ATTRS:
        val = attrs.get(key)
        if isinstance(val, str) and _BAD_NUMBER.search(val):
            raise PatternError(
                f"{key}={val[:60]!r} is not a finite number", source=source, element=element
            )
    d = attrs.get("d")
    if isinstance(d, str) and not _PATH_CHARS.match(d):
        bad = re.search(r"[^\sMmZzLlHhVvCcSsQqTtAa0-9eE.,+\-]", d)
        raise PatternError(
            f"path data has an invalid character {bad.group(0)!r} at position {bad.start()} "
            f"(d={d[:60]!r}); expected SVG path commands and numbers",
            source=source,
            element=element,
        )


#: Limits on what an SVG may expand to (checked on the XML before anything is expanded).
#: Elements plus path segments after expanding every ``<use>`` (10^5 lines is a huge
#: crease pattern).
MAX_SVG_ELEMENTS = 200_000


#: ``<use>`` copies after expansion (svgelements copies each one, ~1 ms apiece).
MAX_SVG_USES = 20_000


#: Depth of nested groups / ``<use>`` references after expansion.
MAX_SVG_DEPTH = 200


#: Characters of one ``d`` or ``points`` attribute.
MAX_PATH_CHARS = 2_000_000


#: Straight segments read from the whole drawing (curves count their chords).
MAX_SVG_SEGMENTS = 500_000


_XLINK = "{http://www.w3.org/1999/xlink}href"


_NOT_DRAWN = ("defs", "symbol", "clipPath", "mask", "pattern", "marker")


_SHAPE_TAGS = ("path", "line", "rect", "polygon", "polyline", "circle", "ellipse")


def _local(tag) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def finite_number(x) -> bool:
    try:
        return abs(float(x)) <= MAX_COORDINATE
    except (TypeError, ValueError):
        return False


def check_expansion(data: bytes, source: str | None) -> None:
    """Refuse, before svgelements expands anything, an SVG that would expand past the
    limits (:data:`MAX_SVG_ELEMENTS`, :data:`MAX_SVG_DEPTH`, :data:`MAX_PATH_CHARS`,
    :data:`MAX_SVG_SEGMENTS`, :data:`MAX_SVG_USES`), a ``<use>`` cycle, or a non-finite
    number in the geometry attributes of a group, ``<use>`` or other non-shape element
    (shapes are checked as they are read).

    The XML is read with the standard library's expat parser (no entity is fetched);
    malformed XML is left to svgelements, which reports line and column.  Every element's
    expanded size is ``1 + sum(children)`` with a ``<use>`` counting as its target, computed
    once per element (memoised, iterative), so a chain of doubling ``<use>`` costs nothing.
    """
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(data)
    except Exception:  # noqa: BLE001 - malformed XML is reported by svgelements
        return
    by_id: dict = {}
    order = []  # document order
    for el in root.iter():
        order.append(el)
        ident = el.get("id")
        if ident is not None and ident not in by_id:
            by_id[ident] = el
    for k, el in enumerate(order):
        tag = _local(el.tag)
        ident = f" id={el.get('id')!r}" if el.get("id") is not None else ""
        for key in _GEOMETRY_ATTRS:
            val = el.get(key)
            if val is None:
                continue
            if key in ("d", "points") and len(val) > MAX_PATH_CHARS:
                raise PatternError(
                    f"{key} has {len(val)} characters, more than the limit "
                    f"{MAX_PATH_CHARS} (MAX_PATH_CHARS)",
                    source=source,
                    element=f"<{tag}>{ident} (XML element {k})",
                )
            if tag not in _SHAPE_TAGS and _BAD_NUMBER.search(val):
                # (shapes are checked as they are read, named by their drawing order)
                raise PatternError(
                    f"{key}={val[:60]!r} is not a finite number",
                    source=source,
                    element=f"<{tag}>{ident} (XML element {k})",
                )

    def target(el):
        if _local(el.tag) != "use":
            return None
        href = el.get(_XLINK, el.get("href"))
        if not href or not href.startswith("#"):
            return None
        return by_id.get(href[1:])

    def weight(el) -> int:
        n = 1
        for key in ("d", "points"):
            val = el.get(key)
            if val:
                n += len(val) // 4  # a segment takes at least ~4 characters ("l1,2")
        return n

    size: dict = {}
    depth: dict = {}
    uses: dict = {}
    on_stack: set = set()
    stack = [(root, False)]
    while stack:
        el, done = stack.pop()
        key = id(el)
        if done:
            on_stack.discard(key)
            # children that are not drawn (a <defs> block...) add nothing where they are;
            # they count where a <use> draws them
            kids = [c for c in el if _local(c.tag) not in _NOT_DRAWN]
            t = target(el)
            if t is not None:
                kids.append(t)
            size[key] = weight(el) + sum(size[id(c)] for c in kids)
            depth[key] = 1 + max((depth[id(c)] for c in kids), default=0)
            uses[key] = (t is not None) + sum(uses[id(c)] for c in kids)
            _check_expanded(el, uses[key], size[key], depth[key], source)
            continue
        if key in size:
            continue
        if key in on_stack:
            raise _element_error(el, source, _USE_CYCLE)
        on_stack.add(key)
        stack.append((el, True))
        t = target(el)
        for c in ([t] if t is not None else []) + list(el):
            ck = id(c)
            if ck in on_stack:
                raise _element_error(c, source, _USE_CYCLE)
            if ck not in size:
                stack.append((c, False))


_USE_CYCLE = "a <use> refers to an element containing itself"


def _element_error(el, source: str | None, message: str) -> PatternError:
    """The error naming XML element ``el`` by its tag and id."""
    return PatternError(message, source=source, element=f"<{_local(el.tag)}> id={el.get('id')!r}")


def _check_expanded(el, uses: int, size: int, depth: int, source: str | None) -> None:
    """Refuse element ``el`` when its expansion passes one of the limits."""
    if uses > MAX_SVG_USES:
        raise _element_error(
            el, source, f"expands to more than {MAX_SVG_USES} <use> copies (MAX_SVG_USES)")
    if size > MAX_SVG_ELEMENTS:
        raise _element_error(
            el, source, f"expands (through <use> references) to more than {MAX_SVG_ELEMENTS} "
            "elements and segments (MAX_SVG_ELEMENTS)")
    if depth > MAX_SVG_DEPTH:
        raise _element_error(
            el, source, f"groups and <use> references nest more than {MAX_SVG_DEPTH} deep "
            "(MAX_SVG_DEPTH)")


def check_segment_count(n: int, element: str, source: str | None) -> None:
    """Refuse a drawing of more than :data:`MAX_SVG_SEGMENTS` straight segments.

    ``n`` counts the segments read so far including those of ``element``, the shape being
    read (named in the message).
    """
    if n > MAX_SVG_SEGMENTS:
        raise PatternError(
            f"the drawing has more than {MAX_SVG_SEGMENTS} segments (MAX_SVG_SEGMENTS)",
            source=source,
            element=element,
        )
