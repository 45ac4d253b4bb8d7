"""Stroke colours and opacities of SVG crease patterns (Origami Simulator's convention).

:data:`COLORS` maps an RGB triple to an assignment letter, :data:`EXPORT_COLORS` gives the
colour written for each letter, :func:`parse_color` reads a CSS colour (hex, ``rgb()``,
``rgba()``, the names listed in :mod:`origami.pattern.svg_io`) and :func:`css_opacity` an
opacity value.

>>> COLORS[parse_color("blue")[0]], EXPORT_COLORS["M"]
('V', '#f00')
"""

from __future__ import annotations

import math
import re
from collections import Counter

__all__ = [
    "COLORS",
    "EXPORT_COLORS",
    "css_opacity",
    "parse_color",
]


#: RGB of each assignment (Origami Simulator convention).
COLORS = {
    (0, 0, 0): "B",
    (255, 0, 0): "M",
    (0, 0, 255): "V",
    (0, 255, 0): "C",
    (255, 255, 0): "F",
    (255, 0, 255): "U",
    (0, 255, 255): "J",
}


#: Colour names accepted (Origami Simulator's words; ``green`` is a cut here).
_NAMES = {
    "black": (0, 0, 0),
    "red": (255, 0, 0),
    "blue": (0, 0, 255),
    "green": (0, 255, 0),
    "lime": (0, 255, 0),
    "yellow": (255, 255, 0),
    "magenta": (255, 0, 255),
    "fuchsia": (255, 0, 255),
    "cyan": (0, 255, 255),
    "aqua": (0, 255, 255),
}


#: Colour written for each assignment.
EXPORT_COLORS = {
    "B": "#000",
    "M": "#f00",
    "V": "#00f",
    "C": "#0f0",
    "F": "#ff0",
    "U": "#f0f",
    "J": "#0ff",
}


_NUM = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"


_RGB = re.compile(
    rf"^rgba?\(\s*({_NUM}%?)\s*[,\s]\s*({_NUM}%?)\s*[,\s]\s*({_NUM}%?)\s*(?:[,/]\s*({_NUM}%?)\s*)?\)$"
)


def _channel(text: str) -> float:
    if text.endswith("%"):
        return float(text[:-1]) * 255.0 / 100.0
    return float(text)


def parse_color(text: str | None) -> tuple[tuple[int, int, int], float] | None:
    """``((r, g, b), alpha)`` of a CSS colour string, or None if it is not one we read.

    Parameters
    ----------
    text : str
        ``#rgb``, ``#rgba``, ``#rrggbb``, ``#rrggbbaa``, ``rgb()``/``rgba()`` (integers or
        percentages) or one of the names in the module docstring.

    Examples
    --------
    >>> parse_color("#F00"), parse_color("rgb(0, 0, 100%)"), parse_color("Green")
    (((255, 0, 0), 1.0), ((0, 0, 255), 1.0), ((0, 255, 0), 1.0))
    >>> parse_color("#ff000080")[1], parse_color("orange") is None, parse_color("#12345")
    (0.5019607843137255, True, None)
    """
    if text is None:
        return None
    s = text.strip().lower()
    if s in _NAMES:
        return _NAMES[s], 1.0
    if s.startswith("#") and re.fullmatch(r"#[0-9a-f]+", s) and len(s) in (4, 5, 7, 9):
        h = s[1:]
        if len(h) in (3, 4):
            h = "".join(c * 2 for c in h)
        rgb = (int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16))
        alpha = int(h[6:8], 16) / 255.0 if len(h) == 8 else 1.0
        return rgb, alpha
    m = _RGB.match(s)
    if m:
        vals = [_channel(m.group(k)) for k in (1, 2, 3)]
        if not all(0.0 <= x <= 255.0 for x in vals):
            return None
        rgb = tuple(int(round(x)) for x in vals)
        alpha = 1.0
        if m.group(4) is not None:
            g = m.group(4)
            alpha = float(g[:-1]) / 100.0 if g.endswith("%") else float(g)
        return rgb, min(max(alpha, 0.0), 1.0)
    return None


def css_opacity(value, what: str, bad: Counter) -> float:
    """A CSS opacity number or percentage, clipped to [0, 1]; unparseable -> 1 (counted)."""
    if value is None or value == "":
        return 1.0
    s = str(value).strip()
    try:
        x = float(s[:-1]) / 100.0 if s.endswith("%") else float(s)
    except ValueError:
        bad[f"{what}={s!r}"] += 1
        return 1.0
    if not math.isfinite(x):
        bad[f"{what}={s!r}"] += 1
        return 1.0
    return min(max(x, 0.0), 1.0)
