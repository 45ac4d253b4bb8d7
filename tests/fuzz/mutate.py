"""Fast structure-aware mutations (plain ``random``), applied to every Hypothesis example.

Hypothesis generation costs tens of milliseconds per structured example on a loaded
2-core machine; parsing one costs about a millisecond.  Each generated example is
therefore also run with :data:`VARIANTS` cheap mutations of itself (seeded by a number
Hypothesis draws, so a run is reproducible): extreme numbers and wrong types at random key
paths, deleted keys, duplicated list entries (coincident points, repeated elements),
nesting; for SVG text, numbers replaced by extreme ones, elements repeated or wrapped in
groups, and truncation.
"""

from __future__ import annotations

import copy
import random
import re

VARIANTS = 49

EXTREME = [0, 1, -1, 0.5, -0.0, 1e-308, 5e-324, 1e9, 1e100, 1e300, 1e308, -1e308, 2**63,
           10**400, float("nan"), float("inf"), float("-inf"), "1", "x", "NaN", None, True,
           [], {}, [0, 0], {"a": None}]
TEXT_NUMBERS = ["0", "-1", "1e308", "-1e308", "1e300", "1e-300", "NaN", "inf", "1e400",
                "5e-324", "", "x", "9" * 400, "1.0000000001", "10"]


def _containers(doc, out, depth=0):
    if depth > 8:
        return
    if isinstance(doc, dict):
        out.append(doc)
        for v in doc.values():
            _containers(v, out, depth + 1)
    elif isinstance(doc, list):
        out.append(doc)
        for v in doc[:30]:
            _containers(v, out, depth + 1)


def mutate_json(doc, rng: random.Random, n: int | None = None):
    """A mutated deep copy of a JSON-like document."""
    doc = copy.deepcopy(doc)
    for _ in range(n if n is not None else rng.randint(1, 3)):
        conts = []
        _containers(doc, conts)
        if not conts:
            return rng.choice(EXTREME)
        c = rng.choice(conts)
        if not c:
            continue
        key = rng.choice(list(c.keys())) if isinstance(c, dict) else rng.randrange(len(c))
        op = rng.random()
        if op < 0.5:
            c[key] = copy.deepcopy(rng.choice(EXTREME))
        elif op < 0.6 and isinstance(c, dict):
            del c[key]
        elif op < 0.75 and isinstance(c, list):
            c.extend(copy.deepcopy(c[: rng.randint(1, 8)]) * rng.randint(1, 30))
        elif op < 0.85:
            v = c[key]
            for _ in range(rng.choice([2, 50, 1500])):
                v = [v]
            c[key] = v
        elif op < 0.95 and isinstance(c, list):
            c[key] = copy.deepcopy(c[rng.randrange(len(c))])
        else:
            c[key] = str(c[key])[:20] if rng.random() < 0.5 else [c[key]]
    return doc


_NUM = re.compile(r"-?\d+(?:\.\d+)?(?:e-?\d+)?")
_ELEMENT = re.compile(r"<(line|rect|path|polyline|polygon|use|g)\b[^>]*/>")


def mutate_svg(text: str, rng: random.Random) -> str:
    for _ in range(rng.randint(1, 3)):
        op = rng.random()
        if op < 0.5:
            nums = list(_NUM.finditer(text))
            if nums:
                m = rng.choice(nums)
                text = text[: m.start()] + rng.choice(TEXT_NUMBERS) + text[m.end():]
        elif op < 0.7:
            els = list(_ELEMENT.finditer(text))
            if els:
                m = rng.choice(els)
                text = text[: m.end()] + m.group(0) * rng.choice([2, 10, 200]) + text[m.end():]
        elif op < 0.85:
            els = list(_ELEMENT.finditer(text))
            if els:
                m = rng.choice(els)
                d = rng.choice([1, 5, 300])
                g = rng.choice(["<g>", '<g transform="scale(1e300)">', '<g opacity="NaN">'])
                text = text[: m.start()] + g * d + m.group(0) + "</g>" * d + text[m.end():]
        elif op < 0.95:
            text = text[: rng.randrange(len(text) + 1)]
        else:
            text = text.replace('stroke="', 'stroke="#', 1)
    return text


def variants(value, kind: str, rng: random.Random) -> list:
    out = []
    for _ in range(VARIANTS):
        if kind == "svg" and isinstance(value, str):
            out.append(mutate_svg(value, rng))
        elif isinstance(value, dict | list):
            out.append(mutate_json(value, rng))
    return out
