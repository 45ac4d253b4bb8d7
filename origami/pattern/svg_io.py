"""SVG crease patterns in the Origami Simulator convention.

Reading (:func:`svg_to_pattern`, :func:`read_svg`)
--------------------------------------------------
The drawing is parsed with svgelements (paths with every command, absolute and relative,
``line``, ``rect``, ``polygon``, ``polyline``; groups, CSS ``<style>`` rules, inline
``style`` and ``transform`` s, all applied by svgelements).  Each drawn element is read as
follows.

* **Stroke colour -> assignment** (exact colour, as Origami Simulator's ``typeForStroke``):

  ========  ===========================================  ==========  =================
  letter    colours                                      meaning     target angle
  ========  ===========================================  ==========  =================
  ``B``     ``#000``, ``#000000``, ``black``             boundary    none (NaN)
  ``M``     ``#f00``, ``#ff0000``, ``red``               mountain    ``-180 * o``
  ``V``     ``#00f``, ``#0000ff``, ``blue``              valley      ``+180 * o``
  ``C``     ``#0f0``, ``#00ff00``, ``green``, ``lime``   cut         none (NaN)
  ``F``     ``#ff0``, ``#ffff00``, ``yellow``            facet       0
  ``U``     ``#f0f``, ``#ff00ff``, ``magenta``,          undriven    none (NaN, free)
            ``fuchsia``
  ``J``     ``#0ff``, ``#00ffff``, ``cyan``, ``aqua``    join        0
  ========  ===========================================  ==========  =================

  ``J`` (cyan) is this package's extension so that its own triangulated exports read
  back; Origami Simulator reports cyan as a bad colour.  Hex digits in either case,
  ``rgb(r, g, b)`` with integers or percentages, and ``rgba()``/``#rrggbbaa`` (the alpha
  multiplies the opacity) are accepted.  Note that
  the *word* ``green`` means a cut (as in Origami Simulator) although CSS's ``green`` is
  ``#008000``; the value ``#008000`` itself is not a known colour.
* **Opacity -> fold angle.**  ``o`` = product of the ``opacity`` of the element and of
  every enclosing group (what the drawing shows; Origami Simulator reads only the
  element's own computed opacity) x the (inherited) ``stroke-opacity`` x the colour's
  alpha, each defaulting to 1 and clipped to [0, 1].  ``1.0`` is 180 degrees.
* **Unknown colours** (any other stroke, including none) are not used: they are counted
  and reported in one :class:`~origami.pattern.planarize.PatternWarning` listing each
  colour and its count; if *nothing* usable remains a
  :class:`~origami.errors.PatternError` is raised.  Circles, ellipses, text and images are
  reported the same way (Origami Simulator ignores them too).
* **``<use>``** elements are expanded (svgelements inlines the referenced element, a
  shape or a group, possibly from ``<defs>``): the use's ``x``/``y`` and ``transform``
  are composed with the referenced element's own, and the use's stroke, opacity and
  ``style`` are inherited where the referenced element does not set them (SVG's rules).
  The number expanded is ``metadata["origami:svg"]["uses_expanded"]``; a ``<use>`` whose
  reference does not exist is reported in the warning and ignored.
* **Limits** (checked on the XML before svgelements expands anything, so a 2 KB file
  cannot expand to 2^30 lines): at most :data:`MAX_SVG_USES` ``<use>`` copies and
  :data:`MAX_SVG_ELEMENTS` elements plus path segments after expansion, nesting at most
  :data:`MAX_SVG_DEPTH` deep, :data:`MAX_PATH_CHARS` characters per ``d``/``points``,
  :data:`MAX_SVG_SEGMENTS` segments read, coordinates and curve radii at most
  :data:`~origami.pattern.model.MAX_COORDINATE` in magnitude; a ``<use>`` cycle and a
  non-finite number in a group's or ``<use>``'s ``transform``/``x``/``y`` are refused
  like one on a shape.  Each refusal is one line naming the element and the limit.
* **Curves.**  None of the shared patterns has curves.  Should a path contain Bezier or
  arc segments they are flattened into straight chords (enough that the chord deviates
  from the curve by at most ``1e-3`` of the drawing size, at most 64 per curve) and a
  warning says how many curves were flattened.
* **Coordinates.**  The SVG y axis points down; the pattern is ``(x, -y)`` (y up), so the
  picture is not mirrored and faces come out counter-clockwise.  Units are the user units
  of the root ``<svg>`` (its viewBox coordinates; element and group transforms applied,
  the viewBox-to-viewport mapping not).
* **Planarization** (:func:`origami.pattern.planarize.planarize`) splits segments at
  crossings and T-junctions and merges vertices within ``tol``.  The default is
  ``1e-3`` times the drawing's diameter (:data:`SVG_RTOL`).  Measured on the shared
  Origami Simulator files: coordinates are rounded to 1e-3 px (endpoints that should meet
  miss by <= 3e-6 of the size), but some lines were drawn to stop 0.3-0.9 px short of the
  line they should end on (up to 7e-4 of the size: ``hypar.svg``, ``huffmanTower.svg``,
  ``huffmanRectangularWeave.svg``, ``huffmanWaterbomb.svg``), while the smallest genuine
  feature is 2.4e-3 of the size (``hypar.svg``).  Every shared file gives the same graph
  for tolerances from 1e-3 to 2e-3 of the size except ``huffmanTower.svg`` (two vertices
  2-4 px apart merge at 2e-3).  Origami Simulator itself uses an absolute 3 px.
  Duplicate lines keep the higher-priority assignment
  (:data:`~origami.pattern.planarize.PRIORITY`) and disagreements are reported.
* **Cuts** (green) are opened: :func:`open_cuts` splits every vertex where a cut
  separates the paper into one copy per side, so the sheet is really cut and each side has
  its own boundary.  The cut edges become boundary edges ``B`` (one per side) and are
  flagged in the per-edge metadata array ``edges_origami:cut``.  Because
  :class:`~origami.pattern.model.CreasePattern` refuses coincident vertices, the copies are
  moved apart by ``1e-5`` of the pattern size into their own side (a slit of that width);
  pass ``open_cuts=False`` to keep the cut as ``C`` edges of an uncut graph.

Writing (:func:`pattern_to_svg`, :func:`write_svg`)
---------------------------------------------------
One ``<line>`` per edge in the same convention (B ``#000``, M ``#f00``, V ``#00f``,
C ``#0f0``, F ``#ff0``, U ``#f0f``, J ``#0ff``), ``opacity`` = ``|angle| / 180`` for M and
V (1 when the angle is NaN), y flipped back, a viewBox with a 5 % margin.  Edges flagged
in ``edges_origami:cut`` are written green so the cut survives a round trip.  Only flat
patterns can be written.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import re
import warnings
from collections import Counter
from pathlib import Path

import numpy as np

from origami.errors import PatternError
from origami.pattern.cuts import open_cuts as _open_cuts
from origami.pattern.model import MAX_COORDINATE, CreasePattern, refuse_first
from origami.pattern.planarize import PatternWarning, planarize
from origami.pattern.svg_colors import COLORS, EXPORT_COLORS, css_opacity, parse_color
from origami.pattern.svg_limits import (
    MAX_PATH_CHARS,
    MAX_SVG_DEPTH,
    MAX_SVG_ELEMENTS,
    MAX_SVG_SEGMENTS,
    MAX_SVG_USES,
    check_expansion,
    check_geometry_attrs,
    check_segment_count,
    finite_number,
)

__all__ = [
    "COLORS",
    "EXPORT_COLORS",
    "MAX_PATH_CHARS",
    "MAX_SVG_DEPTH",
    "MAX_SVG_ELEMENTS",
    "MAX_SVG_SEGMENTS",
    "MAX_SVG_USES",
    "parse_color",
    "pattern_to_svg",
    "read_svg",
    "svg_to_pattern",
    "write_svg",
]

_SHAPES = ("Path", "SimpleLine", "Line", "Rect", "Polygon", "Polyline")
#: Relative merge tolerance of SVG drawings (see the module docstring for the measurements).
SVG_RTOL = 1e-3
#: Relative gap between the two sides of an opened cut.
CUT_GAP = 1e-5


def _load_text(path_or_text, source):
    if isinstance(path_or_text, bytes):
        return path_or_text, source
    if isinstance(path_or_text, str) and "<" in path_or_text:
        return path_or_text.encode("utf-8"), source
    path = Path(path_or_text)
    return path.read_bytes(), source or str(path)


def _flatten_curve(seg, size: float, element: str, source) -> list:
    """Points along a curved segment (start excluded, end included)."""
    for name in ("rx", "ry", "radius"):
        r = getattr(seg, name, None)
        if r is not None and not finite_number(r):
            raise PatternError(
                f"curve has radius {r}; expected a finite radius of at most "
                f"{MAX_COORDINATE:g} (MAX_COORDINATE)",
                source=source,
                element=element,
            )
    try:
        length = float(seg.length(error=1e-6))
    except Exception:  # noqa: BLE001 - svgelements may fail on degenerate arcs
        length = float(abs(seg.end - seg.start))
    if not (math.isfinite(length) and finite_number(length)):
        raise PatternError(
            f"curve of length {length} cannot be flattened; expected a finite curve",
            source=source,
            element=element,
        )
    # chord error ~ L^2 / (8 n^2 R); bound it crudely via n ~ sqrt(L / (8e-3 size)) * ...
    n = int(np.clip(math.ceil(math.sqrt(max(length, 0.0) / max(1e-3 * size, 1e-300))), 2, 64))
    return [seg.point(k / n) for k in range(1, n + 1)]


def svg_to_pattern(
    path_or_text,
    *,
    source: str | None = None,
    tol: float | None = None,
    open_cuts: bool = True,
) -> CreasePattern:
    """A :class:`CreasePattern` from an SVG drawing in the Origami Simulator convention.

    Parameters
    ----------
    path_or_text : str, path-like or bytes
        A file name, or the SVG text itself (a string containing ``<``, or bytes).
    source : str, optional
        Name for messages (defaults to the file name).
    tol : float, optional
        Merge / touch distance in drawing units; default ``1e-4`` times the drawing's
        diameter.
    open_cuts : bool
        Open green cut lines into real slits (default); see the module docstring.

    Returns
    -------
    CreasePattern
        Flat, planar, with faces; ``metadata["origami:svg"]`` records what was read.

    Raises
    ------
    PatternError
        Malformed XML (with line and column), a non-``<svg>`` root, non-finite or invalid
        geometry (naming the element), or no usable line at all.

    Examples
    --------
    >>> svg = '''<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">
    ...   <rect x="0" y="0" width="10" height="10" stroke="#000"/>
    ...   <line x1="0" y1="0" x2="10" y2="10" stroke="blue" opacity="0.46"/>
    ... </svg>'''
    >>> cp = svg_to_pattern(svg)
    >>> cp.num_vertices, cp.num_edges, cp.num_faces
    (4, 5, 2)
    >>> round(float(cp.edges_foldAngle[cp.edges_mask("V")][0]), 6)
    82.8
    """
    data, source = _load_text(path_or_text, source)
    check_expansion(data, source)
    doc = _parse_document(data, source)
    drawing = _Drawing(doc, source)
    try:
        drawing.walk(doc, 1.0)
    except RecursionError:
        raise PatternError("groups are nested too deeply to read", source=source) from None
    problems = drawing.problems()
    if not drawing.segments:
        detail = ("; " + "; ".join(problems)) if problems else ""
        raise PatternError(
            "no usable line: expected path/line/rect/polygon/polyline elements stroked in "
            f"black, red, blue, green, yellow or magenta{detail}",
            source=source,
        )
    seg = _drawing_units(np.array(drawing.segments, dtype=float), doc)
    refuse_first(
        ~(np.abs(seg) <= MAX_COORDINATE).all(axis=1),
        lambda k: f"segment {k} has coordinates {seg[k].tolist()}; expected finite numbers of "
        f"magnitude at most {MAX_COORDINATE:g} (MAX_COORDINATE)",
        element=lambda k: f"element {drawing.seg_element[k]}",
        source=source,
    )
    verts = seg.reshape(-1, 2)
    edges = np.arange(len(verts)).reshape(-1, 2)
    size = float(np.linalg.norm(np.ptp(verts, axis=0)))
    if size == 0:
        raise PatternError("all lines have zero length", source=source)
    if tol is None:
        tol = SVG_RTOL * size
    with _named(source):
        v, e, a, f, rep = planarize(
            verts, edges, np.array(drawing.seg_assign), np.array(drawing.seg_angle), tol=tol,
            return_report=True,
        )
    if rep.conflicts:
        problems.append(_conflicts_message(rep.conflicts, drawing.seg_element))
    if problems:
        warnings.warn(f"{source or 'SVG'}: " + "; ".join(problems), PatternWarning, stacklevel=2)
    meta = _svg_metadata(drawing, tol, rep)
    with _named(source):
        if open_cuts and (a == "C").any():
            v, e, a, f, cut = _open_cuts(v, e, a, f, gap=CUT_GAP * size)
            meta["edges_origami:cut"] = cut.tolist()
        cp = CreasePattern(v, e, a, f, metadata=meta, source=source)
        return _with_svg_faces(cp, tol, source)


def _parse_document(data: bytes, source: str | None):
    """The svgelements document of ``data`` (one-line errors with line and column)."""
    import svgelements as se

    try:
        doc = se.SVG.parse(io.BytesIO(data), reify=True)
    except RecursionError:
        raise PatternError(
            "elements are nested too deeply to read (or a <use> refers to an element "
            "containing itself)",
            source=source,
        ) from None
    except Exception as exc:  # noqa: BLE001 - expat, svgelements and value errors
        pos = getattr(exc, "position", None)
        where = f" at line {pos[0]} column {pos[1] + 1}" if pos else ""
        msg = str(exc).split(":")[0] if pos else str(exc)
        raise PatternError(f"malformed SVG{where}: {msg}", source=source) from None
    if not isinstance(doc, se.SVG):
        raise PatternError("the document root is not an <svg> element", source=source)
    return doc


class _Drawing:
    """The straight segments of a parsed SVG, with what was read, ignored or flattened.

    ``segments`` are ``(x0, y0, x1, y1)`` in the viewport (svgelements') units, with the
    assignment letter, target angle and drawing-order element index of each.
    """

    def __init__(self, doc, source: str | None):
        self.source = source
        self.size_guess = _doc_size(doc)
        self.segments: list[tuple[float, float, float, float]] = []
        self.seg_assign: list[str] = []
        self.seg_angle: list[float] = []
        self.seg_element: list[int] = []  # document-order index of the element drawing it
        self.unknown: Counter = Counter()
        self.ignored: Counter = Counter()
        self.bad_opacity: Counter = Counter()
        self.curves = 0
        self.shape_count = 0
        self.used: Counter = Counter()
        self.uses = 0  # <use> elements expanded

    def walk(self, node, parent_opacity: float) -> None:
        """Read ``node`` and its children (groups and ``<use>`` copies are descended)."""
        import svgelements as se

        attrs = node.values.get("attributes", {}) if hasattr(node, "values") else {}
        own = css_opacity(attrs.get("opacity"), "opacity", self.bad_opacity) if attrs else 1.0
        opacity = parent_opacity * own
        if isinstance(node, se.Use):
            # svgelements inlines the referenced element as the child of the <use>, with the
            # use's x/y and transform composed into it and the use's styles inherited
            if len(node) == 0:
                href = attrs.get("{http://www.w3.org/1999/xlink}href", attrs.get("href"))
                self.ignored[f"<use> of a missing element {href!r}"] += 1
                return
            self.uses += 1
            for child in node:
                self.walk(child, opacity)
            return
        if isinstance(node, se.Group):
            for child in node:
                self.walk(child, opacity)
            return
        if not isinstance(node, se.Shape):
            tag = attrs.get("tag") if attrs else None
            if tag in ("text", "image"):
                self.ignored[f"<{tag}>"] += 1
            return
        self._shape(node, attrs, opacity)

    def _shape(self, node, attrs: dict, opacity: float) -> None:
        """Read one drawn shape: its assignment from the stroke, its segments."""
        import svgelements as se

        source = self.source
        tag = attrs.get("tag", type(node).__name__.lower())
        ident = f" id={attrs['id']!r}" if "id" in attrs else ""
        element = f"element {self.shape_count} (<{tag}>{ident})"
        self.shape_count += 1
        if type(node).__name__ not in _SHAPES:
            self.ignored[f"<{tag}>"] += 1
            return
        check_geometry_attrs(attrs, element, source)
        stroke = node.values.get("stroke")
        parsed = parse_color(stroke)
        letter = COLORS.get(parsed[0]) if parsed else None
        if letter is None:
            self.unknown[str(stroke).strip() if stroke not in (None, "") else "none"] += 1
            return
        o = opacity * css_opacity(node.values.get("stroke-opacity"), "stroke-opacity",
                                  self.bad_opacity)
        angle = _target_angle(letter, o * parsed[1])
        try:
            path = se.Path(node)
            segs = list(path.segments())
        except Exception as exc:  # noqa: BLE001 - svgelements geometry errors
            raise PatternError(
                f"cannot read its geometry: {exc}", source=source, element=element
            ) from None
        n_before = len(self.segments)
        for seg in segs:
            if isinstance(seg, se.Move) or seg.start is None or seg.end is None:
                continue
            if isinstance(seg, se.Line | se.Close):
                pts = [seg.start, seg.end]
            else:
                self.curves += 1
                pts = [seg.start, *_flatten_curve(seg, self.size_guess, element, source)]
            check_segment_count(len(self.segments) + len(pts), element, source)
            for p, q in zip(pts[:-1], pts[1:], strict=True):
                self.segments.append((float(p.x), float(p.y), float(q.x), float(q.y)))
                self.seg_assign.append(letter)
                self.seg_angle.append(angle)
                self.seg_element.append(self.shape_count - 1)
        if len(self.segments) > n_before:
            self.used[letter] += 1

    def problems(self) -> list[str]:
        """What was ignored or approximated, one phrase each (for the warning)."""
        out = []
        if self.unknown:
            out.append(
                "ignored lines with colours it does not know: "
                + ", ".join(f"{c} x{n}" for c, n in self.unknown.most_common())
            )
        if self.ignored:
            out.append(
                "ignored elements it does not read: "
                + ", ".join(f"{c} x{n}" for c, n in self.ignored.most_common())
            )
        if self.bad_opacity:
            out.append(
                "unreadable opacities taken as 1: "
                + ", ".join(f"{c} x{n}" for c, n in self.bad_opacity.most_common())
            )
        if self.curves:
            out.append(f"flattened {self.curves} curved segments into straight chords")
        return out


def _target_angle(letter: str, opacity: float) -> float:
    """Target fold angle (degrees) of a line of assignment ``letter`` drawn at ``opacity``."""
    if letter == "M":
        return -180.0 * opacity
    if letter == "V":
        return 180.0 * opacity
    if letter in ("F", "J"):
        return 0.0
    return math.nan


def _drawing_units(seg: np.ndarray, doc) -> np.ndarray:
    """Segments ``(S, 4)`` from viewport units to the drawing's own, y up.

    svgelements maps the root viewBox to the viewport; undo that so the pattern is in the
    drawing's own user units, then flip y (SVG y points down).
    """
    import svgelements as se

    vt = getattr(doc, "viewbox_transform", None)
    if vt:
        inv = ~se.Matrix(vt)
        pts = seg.reshape(-1, 2)
        x = inv.a * pts[:, 0] + inv.c * pts[:, 1] + inv.e
        y = inv.b * pts[:, 0] + inv.d * pts[:, 1] + inv.f
        seg = np.column_stack([x, y]).reshape(-1, 4)
    seg[:, [1, 3]] = 0.0 - seg[:, [1, 3]]  # (0.0 - y, not -y: no negative zeros)
    return seg


def _conflicts_message(conflicts: list, seg_element: list[int]) -> str:
    """The warning phrase for overlapping lines of different assignments."""
    shown = ", ".join(
        f"{ka} over {kb} (elements {seg_element[i]} and {seg_element[j]})"
        for i, j, ka, kb, *_ in conflicts[:5]
    )
    more = f" and {len(conflicts) - 5} more" if len(conflicts) > 5 else ""
    return f"{len(conflicts)} overlapping lines disagree, kept {shown}{more}"


def _svg_metadata(drawing: _Drawing, tol: float, rep) -> dict:
    """FOLD metadata of a pattern read from SVG (``origami:svg`` records what was read)."""
    return {
        "file_classes": ["singleModel"],
        "frame_classes": ["creasePattern"],
        "origami:svg": {
            "elements": dict(sorted(drawing.used.items())),
            "uses_expanded": drawing.uses,
            "unknown_colors": dict(drawing.unknown),
            "tolerance": tol,
            "merged_vertices": rep.merged_vertices,
            "split_edges": rep.splits,
            "duplicates": rep.duplicates,
            "conflicts": len(rep.conflicts),
        },
    }


def _with_svg_faces(cp: CreasePattern, tol: float, source: str | None) -> CreasePattern:
    """``with_faces(cp)``; a dangling line is named in SVG coordinates with a tol hint."""
    from origami.pattern.faces import with_faces

    try:
        return with_faces(cp)
    except PatternError as exc:
        if "ends inside a face" not in str(exc):
            raise
        where = ""
        m = re.fullmatch(r"edge (\d+)", exc.element or "")
        if m and int(m.group(1)) < cp.num_edges:
            p, q = cp.vertices_coords[cp.edges_vertices[int(m.group(1))], :2]
            where = (
                f" [the line from ({p[0]:.6g}, {0.0 - p[1]:.6g}) to ({q[0]:.6g}, "
                f"{0.0 - q[1]:.6g}) in SVG coordinates]"
            )
        hint = (
            f"{where} [SVG merge tolerance {tol:.3g} drawing units; a line that stops "
            "short of another by more than that is dangling - pass a larger tol to snap it]"
        )
        raise PatternError(exc.detail + hint, source=source, element=exc.element) from None


@contextlib.contextmanager
def _named(source):
    """Give errors raised by the geometry helpers the file name."""
    try:
        yield
    except PatternError as exc:
        if exc.source is None and source:
            raise PatternError(exc.detail, source=source, element=exc.element) from None
        raise


def _doc_size(doc) -> float:
    """Diagonal of the viewport (the units svgelements reports points in)."""
    try:
        size = float(math.hypot(float(doc.width), float(doc.height)))
    except (TypeError, ValueError):
        size = 0.0
    return size if math.isfinite(size) and size > 0 else 1000.0


def read_svg(
    path: str | os.PathLike, *, tol: float | None = None, open_cuts: bool = True
) -> CreasePattern:
    """Read an SVG file (see :func:`svg_to_pattern`).

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "v.svg")
    >>> _ = open(path, "w").write('<svg xmlns="http://www.w3.org/2000/svg">'
    ...     '<rect width="2" height="2" stroke="black"/>'
    ...     '<path d="M0,1 h2 M1,0 v2" stroke="red"/></svg>')
    >>> cp = read_svg(path)
    >>> cp.num_faces, int(cp.edges_mask("M").sum()), cp.source == path
    (4, 4, True)
    """
    path = Path(path)
    return svg_to_pattern(path.read_bytes(), source=str(path), tol=tol, open_cuts=open_cuts)


def _fmt(x: float) -> str:
    return f"{x:.10g}"


def pattern_to_svg(cp: CreasePattern) -> str:
    """SVG text of a flat pattern, one ``<line>`` per edge (Origami Simulator colours).

    Examples
    --------
    >>> cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                    [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBM",
    ...                    [np.nan] * 4 + [-90.0])
    >>> text = pattern_to_svg(cp)
    >>> '<line x1="0" y1="0" x2="1" y2="-1" stroke="#f00" opacity="0.5"' in text
    True
    >>> svg_to_pattern(text).num_edges
    5
    """
    if not cp.is_flat:
        raise PatternError(
            "only flat patterns can be written as SVG (this one has non-zero z)", source=cp.source
        )
    xy = cp.vertices_coords[:, :2]
    cut = cp.metadata.get("edges_origami:cut")
    if not (isinstance(cut, list) and len(cut) == cp.num_edges):
        cut = [False] * cp.num_edges
    if len(xy):
        lo, hi = xy.min(axis=0), xy.max(axis=0)
    else:
        lo = hi = np.zeros(2)
    span = max(float(np.max(hi - lo)), 1e-12)
    pad = 0.05 * span
    x0, y0 = lo[0] - pad, -hi[1] - pad
    w, h = (hi[0] - lo[0]) + 2 * pad, (hi[1] - lo[1]) + 2 * pad
    width = 1e-3 * span
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<svg xmlns="http://www.w3.org/2000/svg" '
        f'viewBox="{_fmt(x0)} {_fmt(y0)} {_fmt(w)} {_fmt(h)}">',
        "<!-- written by origami: stroke colour = assignment, opacity = |fold angle| / 180 -->",
        f'<g fill="none" stroke-width="{_fmt(width)}">',
    ]
    for k, (i, j) in enumerate(cp.edges_vertices.tolist()):
        letter = str(cp.edges_assignment[k])
        if cut[k] and letter == "B":
            letter = "C"
        angle = float(cp.edges_foldAngle[k])
        attrs = f'stroke="{EXPORT_COLORS[letter]}"'
        if letter in ("M", "V") and math.isfinite(angle):
            attrs += f' opacity="{_fmt(abs(angle) / 180.0)}"'
        p, q = xy[i], xy[j]
        out.append(
            f'<line x1="{_fmt(p[0])}" y1="{_fmt(0.0 - p[1])}" x2="{_fmt(q[0])}" '
            f'y2="{_fmt(0.0 - q[1])}" '
            f"{attrs}/>"
        )
    out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def write_svg(cp: CreasePattern, path: str | os.PathLike) -> None:
    """Write :func:`pattern_to_svg` to ``path`` atomically (temporary file + ``os.replace``).

    Examples
    --------
    >>> import os, tempfile
    >>> cp = CreasePattern([[0, 0], [1, 0], [0, 1]], [[0, 1], [1, 2], [2, 0]], "BBB")
    >>> path = os.path.join(tempfile.mkdtemp(), "t.svg")
    >>> write_svg(cp, path)
    >>> read_svg(path).num_edges
    3
    """
    from origami.atomic import atomic_write_text

    atomic_write_text(path, pattern_to_svg(cp))
