"""Structure-aware Hypothesis strategies for the parsers (issue 13 fuzz suite).

Each strategy mixes well-formed documents (built from valid templates) with hostile
mutations: extreme numbers (NaN, +-inf, 1e308, 5e-324, 10^400 integers), wrong types,
deep nesting, coincident points, ``<use>`` chains and cycles, huge counts.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]

EXTREME = [0, 1, -1, 2, 0.5, -0.0, 1e-12, 1e-308, 5e-324, 1e6, 1e9, 1e15, 1e100, 1e300,
           1e308, -1e308, 2**31, 2**63, 10**30, float("nan"), float("inf"), float("-inf")]
ODD = ["", "x", "1", "NaN", "1e400", "four", None, True, False, [], {}, [1, 2], {"a": 1}]

numbers = st.one_of(
    st.sampled_from(EXTREME),
    st.integers(-5, 20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-10, 10),
)
anything = st.one_of(numbers, st.sampled_from(ODD), st.text(max_size=8))


def deep(value, depth: int, kind: str = "list"):
    for _ in range(depth):
        value = [value] if kind == "list" else {"a": value}
    return value


json_leaf = st.one_of(numbers, st.sampled_from(ODD), st.text(max_size=6))
json_values = st.recursive(
    json_leaf,
    lambda c: st.one_of(st.lists(c, max_size=4), st.dictionaries(st.text(max_size=5), c,
                                                                    max_size=4)),
    max_leaves=12,
)
nested = st.builds(deep, json_leaf, st.integers(10, 3000), st.sampled_from(["list", "dict"]))


def _paths(doc, prefix=()):
    """Every key path (tuples of keys / indices, at most 8 deep) into a JSON document."""
    out = [prefix]
    if len(prefix) >= 8:
        return out
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:20]):
            out += _paths(v, (*prefix, i))
    return out


def _set(doc, path, value):
    if not path:
        return value
    cur = doc
    for k in path[:-1]:
        cur = cur[k]
    cur[path[-1]] = value
    return doc


def _delete(doc, path):
    if not path:
        return doc
    cur = doc
    for k in path[:-1]:
        cur = cur[k]
    del cur[path[-1]]
    return doc


@st.composite
def mutated(draw, bases: list, max_mutations: int = 4):
    """A deep copy of one of ``bases`` with a few random mutations at random key paths:
    replace by an extreme number / wrong type / nested value, delete, duplicate a list
    entry, or add an unknown key."""
    doc = copy.deepcopy(draw(st.sampled_from(bases)))
    for _ in range(draw(st.integers(0, max_mutations))):
        paths = _paths(doc)
        path = draw(st.sampled_from(paths))
        op = draw(st.sampled_from(["replace", "replace", "replace", "delete", "dup", "extra",
                                   "nest"]))
        try:
            if op == "replace":
                doc = _set(doc, path, draw(st.one_of(anything, json_values)))
            elif op == "nest":
                doc = _set(doc, path, draw(nested))
            elif op == "delete" and path:
                doc = _delete(doc, path)
            elif op == "dup":
                cur = doc
                for k in path:
                    cur = cur[k]
                if isinstance(cur, list) and cur:
                    cur.extend(cur[: draw(st.integers(1, 50))] * draw(st.integers(1, 20)))
            elif op == "extra":
                cur = doc
                for k in path:
                    cur = cur[k]
                if isinstance(cur, dict):
                    cur[draw(st.text(max_size=6))] = draw(anything)
        except (KeyError, IndexError, TypeError):
            pass
    return doc


# ----------------------------------------------------------------------------- FOLD
SQUARE_FOLD = {
    "vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]],
    "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
    "edges_assignment": ["B", "B", "B", "B", "V"],
    "edges_foldAngle": [None, None, None, None, 90],
    "faces_vertices": [[0, 1, 2], [0, 2, 3]],
}
FOLD_BASES = [
    SQUARE_FOLD,
    {k: v for k, v in SQUARE_FOLD.items() if k != "faces_vertices"},
    {"file_spec": 1.1, "file_frames": [{"frame_classes": ["foldedForm"],
                                        "vertices_coords": [[0, 0, 0], [1, 0, 0], [0, 1, 1]],
                                        "edges_vertices": [[0, 1], [1, 2], [2, 0]],
                                        "faces_vertices": [[0, 1, 2]]}],
     **SQUARE_FOLD},
]


@st.composite
def random_fold(draw):
    """Vertices on a coarse grid (many coincident points), random edges and faces."""
    n = draw(st.integers(0, 30))
    coord = st.one_of(st.integers(0, 3), st.sampled_from([0.5, 1e-9, 1 + 1e-12]), numbers)
    v = [[draw(coord), draw(coord)] for _ in range(n)]
    idx = st.integers(-1, max(n, 1))
    e = draw(st.lists(st.lists(idx, min_size=2, max_size=2), max_size=60))
    doc = {"vertices_coords": v, "edges_vertices": e,
           "edges_assignment": draw(st.lists(st.sampled_from(list("BMVFUCJ") + ["X", "", 3]),
                                             min_size=len(e), max_size=len(e)))}
    if draw(st.booleans()):
        doc["faces_vertices"] = draw(st.lists(st.lists(idx, min_size=0, max_size=6),
                                              max_size=10))
    if draw(st.booleans()):
        doc["edges_foldAngle"] = draw(st.lists(numbers, min_size=len(e), max_size=len(e)))
    return doc


@st.composite
def star_fold(draw):
    """Many segments through one point (coincident crossings)."""
    import math

    n = draw(st.integers(2, 60))
    v, e = [], []
    for k in range(n):
        a = math.pi * k / n
        v += [[-math.cos(a), -math.sin(a)], [math.cos(a), math.sin(a)]]
        e.append([2 * k, 2 * k + 1])
    copies = draw(st.integers(1, 5))
    e = e * copies
    return {"vertices_coords": v, "edges_vertices": e, "edges_assignment": ["M"] * len(e)}


fold_docs = st.one_of(mutated(FOLD_BASES), random_fold(), star_fold())

# ----------------------------------------------------------------------------- SVG
COLORS = ["#000", "#f00", "#00f", "#0f0", "#ff0", "#f0f", "#0ff", "red", "blue", "none",
          "rgb(255,0,0)", "rgba(0,0,255,0.5)", "#12", "url(#x)", ""]
NUMS_TXT = st.one_of(
    st.sampled_from(["0", "1", "10", "-1", "5", "5.0000001", "1e308", "-1e308", "1e300",
                     "1e-300", "NaN", "inf", "1e400", "0.1e2", ".5", "", "x", "1,2"]),
    st.integers(-3, 12).map(str),
)


@st.composite
def path_d(draw):
    parts = [f"M{draw(NUMS_TXT)} {draw(NUMS_TXT)}"]
    for _ in range(draw(st.integers(0, 12))):
        c = draw(st.sampled_from("LlHhVvCcSsQqTtAaZzM"))
        k = {"L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0, "M": 2}
        nums = [draw(NUMS_TXT) for _ in range(k[c.upper()])]
        parts.append(c + " ".join(nums))
    return " ".join(parts)


@st.composite
def svg_element(draw):
    kind = draw(st.sampled_from(["line", "rect", "path", "polyline", "polygon", "circle",
                                 "text"]))
    stroke = draw(st.sampled_from(COLORS))
    extra = ""
    if draw(st.booleans()):
        extra += f' opacity="{draw(NUMS_TXT)}"'
    if draw(st.booleans()):
        extra += (f' transform="{draw(st.sampled_from(["translate", "scale", "rotate"]))}'
                  f'({draw(NUMS_TXT)},{draw(NUMS_TXT)})"')
    if kind == "line":
        a = " ".join(f'{k}="{draw(NUMS_TXT)}"' for k in ("x1", "y1", "x2", "y2"))
    elif kind == "rect":
        a = " ".join(f'{k}="{draw(NUMS_TXT)}"' for k in ("x", "y", "width", "height"))
    elif kind == "path":
        a = f'd="{draw(path_d())}"'
    elif kind in ("polyline", "polygon"):
        a = 'points="' + " ".join(draw(NUMS_TXT) for _ in range(draw(st.integers(0, 10)))) + '"'
    elif kind == "circle":
        a = f'cx="1" cy="1" r="{draw(NUMS_TXT)}"'
    else:
        return "<text>t</text>"
    return f'<{kind} {a} stroke="{stroke}"{extra}/>'


@st.composite
def svg_docs(draw):
    head = ('<svg xmlns="http://www.w3.org/2000/svg" '
            'xmlns:xlink="http://www.w3.org/1999/xlink"')
    if draw(st.booleans()):
        head += f' viewBox="0 0 {draw(NUMS_TXT)} {draw(NUMS_TXT)}"'
    body = ['<rect x="0" y="0" width="10" height="10" stroke="#000"/>'] if draw(
        st.booleans()) else []
    body += draw(st.lists(svg_element(), max_size=8))
    shape = draw(st.sampled_from(["plain", "chain", "nest", "cycle", "star", "dups"]))
    if shape == "chain":  # <use> doubling chain, possibly far too long
        k = draw(st.integers(1, 40))
        defs = ['<defs><g id="g0">' + draw(svg_element()) + "</g>"]
        defs += [f'<g id="g{i}"><use xlink:href="#g{i - 1}"/><use xlink:href="#g{i - 1}"'
                 f' x="{draw(NUMS_TXT)}"/></g>' for i in range(1, k + 1)]
        body += defs + [f'</defs><use xlink:href="#g{k}"/>']
    elif shape == "nest":
        d = draw(st.integers(1, 2000))
        g = draw(st.sampled_from(["<g>", '<g transform="translate(NaN,0)">', "<svg>"]))
        close = "</svg>" if g == "<svg>" else "</g>"
        body.append(g * d + draw(svg_element()) + close * d)
    elif shape == "cycle":
        body.append('<g id="a"><use xlink:href="#b"/></g><g id="b"><use xlink:href="#a"/></g>')
    elif shape == "star":
        import math

        n = draw(st.integers(2, 80))
        for i in range(n):
            a = math.pi * i / n
            body.append(f'<line x1="{5 - 5 * math.cos(a):.9g}" y1="{5 - 5 * math.sin(a):.9g}" '
                        f'x2="{5 + 5 * math.cos(a):.9g}" y2="{5 + 5 * math.sin(a):.9g}" '
                        'stroke="#f00"/>')
    elif shape == "dups":
        body += [draw(svg_element())] * draw(st.integers(2, 300))
    text = head + ">" + "".join(body) + "</svg>"
    if draw(st.integers(0, 20)) == 0:  # truncated / garbage
        cut = draw(st.integers(0, len(text)))
        text = text[:cut] + draw(st.sampled_from(["", "<", "&x;", "\x00", "<!DOCTYPE x>"]))
    return text


# ----------------------------------------------------------------------------- scenes
def _load_examples(pattern: str) -> list:
    out = []
    for p in sorted((ROOT / "examples").glob(pattern)):
        if p.suffix == ".json":
            out.append(json.loads(p.read_text()))
    return out


_SCENE_FOLD = {"version": 1, "pattern": {"fold": SQUARE_FOLD},
               "joints": [{"vertices": [0, 2], "type": "pinned"}],
               "actuators": [{"name": "a", "joint": "v1_z", "kp": 20,
                              "signal": {"type": "constant", "value": 0.0}}],
               "shape": {"fold_angles": {"4": 30}},
               "sim": {"duration": 0.1, "timestep": 1e-3}}
SCENE_BASES = [_SCENE_FOLD, {"version": 1, "pattern": {"library": "miura_ori",
                                                        "params": {"m": 2, "n": 2}}},
               *_load_examples("*.json")]
scene_docs = mutated(SCENE_BASES)

raw_documents = st.one_of(
    st.binary(max_size=200),
    st.builds(lambda d: json.dumps(d).encode(), json_values),
    st.builds(lambda n: ("[" * n + "]" * n).encode(), st.integers(100, 200000)),
    st.builds(lambda n: ("a = " + "[" * n + "]" * n).encode(), st.integers(100, 100000)),
    st.sampled_from([b"\xff\xfe{}", b"[]", b"null", b'{"version": NaN}', b"\xef\xbb\xbf{}"]),
)

# ----------------------------------------------------------------------------- studies
def _study_bases() -> list:
    out = []
    for d in _load_examples("studies/*.json"):
        d = dict(d)
        if isinstance(d.get("scene"), str) and d["scene"].startswith(".."):
            d["scene"] = copy.deepcopy(_SCENE_FOLD)
        out.append(d)
    out.append({"study": 1, "scene": "main_scene", "design": "lhs", "samples": 3,
                "parameters": {"material.young": {"range": [1e8, 1e9]}}})
    return out


STUDY_BASES = _study_bases()
study_docs = mutated(STUDY_BASES)

# ----------------------------------------------------------------------------- GUI
EDIT_TEMPLATES = [
    {"op": "add_vertex", "x": 0.5, "y": 0.5},
    {"op": "move_vertex", "id": 0, "x": 1, "y": 2},
    {"op": "add_edge", "a": 0, "b": 1, "assignment": "M"},
    {"op": "set_edges", "ids": [0], "assignment": "V"},
    {"op": "delete_vertices", "ids": [0]},
    {"op": "delete_edges", "ids": [0]},
    {"op": "define_all_faces"},
    {"op": "define_face", "vertices": [0, 1, 2]},
    {"op": "add_joint", "vertices": [0], "type": "pinned"},
    {"op": "add_actuator", "joint": "v1_z", "kp": 10},
    {"op": "set_folds", "ids": [0], "angle": 45},
    {"op": "set_position", "id": 0, "position": [0, 0, 1]},
    {"op": "drag_position", "id": 0, "position": [0, 0, 1]},
    {"op": "set_ground", "height": 0.0},
    {"op": "add_object", "type": "sphere", "radius": 0.01, "position": [0, 0, 1]},
    {"op": "set_settings", "duration": 1.0},
    {"op": "set_scene", "scene": _SCENE_FOLD},
    {"op": "clear"}, {"op": "undo"}, {"op": "redo"},
]
gui_requests = st.lists(
    st.one_of(mutated(EDIT_TEMPLATES, 2), json_values, nested,
              st.binary(max_size=40)),
    min_size=1, max_size=8,
)
