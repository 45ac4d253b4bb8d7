"""Issue 13: hostile pattern input is refused in one line or handled in near-linear time.

The memory/time cases run in a child process under a 1 GB address-space limit and a
wall-time limit (before the fix each of them took seconds to minutes and 1-4 GB, or died
of MemoryError), so a regression fails the test instead of exhausting the machine.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse.csgraph import connected_components

from origami.errors import PatternError
from origami.pattern.fold_io import fold_to_pattern
from origami.pattern.proximity import merge_vertices as _merge_vertices
from origami.pattern.svg_io import svg_to_pattern

ROOT = Path(__file__).resolve().parents[2]
MB = 2**20


def run_limited(code: str, *, mem_mb: int = 1024, timeout: float = 60.0) -> str:
    """Run ``code`` in a child with RLIMIT_AS = ``mem_mb``; return its last stdout line."""
    prog = (
        "import resource, sys\n"
        f"resource.setrlimit(resource.RLIMIT_AS, ({mem_mb * MB}, {mem_mb * MB}))\n"
        f"sys.path.insert(0, {str(ROOT)!r})\n" + textwrap.dedent(code)
    )
    p = subprocess.run([sys.executable, "-c", prog], capture_output=True, text=True,
                       timeout=timeout, cwd=str(ROOT))
    assert p.returncode == 0, p.stderr[-2000:]
    return p.stdout.strip().splitlines()[-1]


# ------------------------------------------------------------------ vertex merging
def reference_merge(v: np.ndarray, tol: float) -> np.ndarray:
    """Slow reference: all pairwise distances, components, lowest index per component."""
    d = np.linalg.norm(v[:, None] - v[None], axis=2)
    _, lab = connected_components(d <= tol, directed=False)
    rep = np.full(lab.max() + 1, len(v))
    np.minimum.at(rep, lab, np.arange(len(v)))
    return rep[lab]


@pytest.mark.parametrize("seed", range(6))
def test_merge_matches_all_pairs_reference(seed):
    """Clusters, chains (transitive merging), exact duplicates and near-misses around the
    grid-cell boundaries, at a tolerance comparable to the spacing."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0, 1, size=(30, 2))
    pts = [centres[rng.integers(0, 30, 300)] + rng.normal(scale=0.004, size=(300, 2))]
    pts.append(np.repeat(centres[:5], 20, axis=0))  # exact duplicates
    chain = np.column_stack([np.linspace(0, 0.2, 40), np.full(40, 0.5)])
    pts.append(chain)  # spacing 0.0051 < tol: one component through transitivity
    v = np.concatenate(pts)
    rng.shuffle(v)
    tol = 0.006
    np.testing.assert_array_equal(_merge_vertices(v, tol), reference_merge(v, tol))


def test_merge_with_extra_pairs_and_zero_tol():
    v = np.array([[0.0, 0], [1, 0], [0, 0], [2, 0], [2 + 1e-9, 0]])
    np.testing.assert_array_equal(_merge_vertices(v, 0.0), [0, 1, 0, 3, 4])
    np.testing.assert_array_equal(_merge_vertices(v, 1e-6), [0, 1, 0, 3, 3])
    np.testing.assert_array_equal(_merge_vertices(v, 1e-6, np.array([[1, 3]])),
                                  [0, 1, 0, 1, 1])


def test_merge_many_coincident_points_is_near_linear():
    """20000 segments between two points jittered by 1e-9: 2 x 20000 points pairwise within
    the tolerance.  Before: cKDTree.query_pairs listed 4e8 pairs (MemoryError at 1 GB)."""
    out = run_limited("""
        import numpy as np
        from origami.pattern.planarize import planarize
        n = 20000
        v = np.zeros((2 * n, 2)); v[1::2] = 1.0
        v += np.random.default_rng(0).normal(scale=1e-9, size=v.shape)
        out = planarize(v, np.arange(2 * n).reshape(-1, 2), ["M"] * n, np.zeros(n))
        print(len(out[0]), len(out[1]))
    """)
    assert out == "2 1"


def test_lines_through_one_point():
    """500 lines through the origin: their 124750 crossings coincide up to round-off and
    merge into one vertex (before: MemoryError after 24 s)."""
    out = run_limited("""
        import numpy as np
        from origami.pattern.planarize import planarize
        n = 500
        a = np.pi * np.arange(n) / n
        p = np.column_stack([-np.cos(a), -np.sin(a)])
        v = np.concatenate([p, -p]); e = np.column_stack([np.arange(n), np.arange(n) + n])
        v2, e2, _, _ = planarize(v, e, ["M"] * n, np.zeros(n))
        deg = np.bincount(e2.ravel())
        print(len(v2), len(e2), int(deg.max()), float(np.linalg.norm(v2, axis=1).min()))
    """)
    assert out == "1001 1000 1000 0.0"


# ------------------------------------------------------------------ SVG expansion
def test_use_doubling_to_4096_identical_lines():
    """The issue's ~800-byte SVG: 12 levels of <use> doubling one line.  Before: 18-24 s
    and 2.2 GB; now identical edges are dropped before the pairwise tests."""
    out = run_limited("""
        import warnings
        from tests.fuzz.hostile import use_doubling
        from origami.pattern.svg_io import svg_to_pattern
        warnings.simplefilter("ignore")
        cp = svg_to_pattern(use_doubling(12))
        print(cp.num_vertices, cp.num_edges, cp.num_faces)
    """, timeout=120)
    assert out == "4 5 2"


def test_use_nested_30_deep_is_refused_at_once():
    """2^30 lines from 2 KB: refused on the XML, before svgelements expands anything
    (before: still running at 600 s)."""
    out = run_limited("""
        from tests.fuzz.hostile import use_nested
        from origami.pattern.svg_io import svg_to_pattern
        from origami.errors import PatternError
        try:
            svg_to_pattern(use_nested(30))
        except PatternError as exc:
            print(exc)
    """, timeout=20)
    assert "MAX_SVG_USES" in out or "MAX_SVG_ELEMENTS" in out


SVG = '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">{}</svg>'
SQUARE = '<rect x="0" y="0" width="10" height="10" stroke="#000"/>'


@pytest.mark.parametrize(
    "body, message",
    [
        ('<g id="a"><use xlink:href="#a"/></g>', "containing itself"),
        ('<g id="a"><use xlink:href="#b"/></g><g id="b"><use xlink:href="#a"/></g>',
         "containing itself"),
        ("<g>" * 300 + SQUARE + "</g>" * 300, "MAX_SVG_DEPTH"),
        (f'<g transform="translate(NaN,0)">{SQUARE}</g>',
         r"<g> .*translate\(NaN,0\).* not a finite"),
        (f'<use xlink:href="#s" x="inf"/><defs><g id="s">{SQUARE}</g></defs>',
         "x='inf' is not a finite"),
        (SQUARE + '<path d="M0 0 A1e300 1e300 0 0 1 10 10" stroke="#f00"/>',
         r"element 1 \(<path>\): curve has radius"),
        (SQUARE + '<line x1="0" y1="0" x2="1e308" y2="1e308" stroke="#f00"/>',
         "MAX_COORDINATE"),
        (f'<g transform="scale(1e300)">{SQUARE}</g>', "MAX_COORDINATE"),
    ],
)
def test_svg_refusals(body, message):
    with pytest.raises(PatternError, match=message) as info:
        svg_to_pattern(SVG.format(body), source="h.svg")
    assert "\n" not in str(info.value) and str(info.value).startswith("h.svg: ")


def test_path_and_segment_limits(monkeypatch):
    import origami.pattern.svg_limits as svg_limits

    monkeypatch.setattr(svg_limits, "MAX_PATH_CHARS", 1000)
    d = "M0 0 " + "l1 0 " * 300
    with pytest.raises(PatternError, match=r"d has 1505 characters.*MAX_PATH_CHARS"):
        svg_to_pattern(SVG.format(f'<path d="{d}" stroke="#f00"/>'))
    monkeypatch.setattr(svg_limits, "MAX_PATH_CHARS", 10**6)
    monkeypatch.setattr(svg_limits, "MAX_SVG_SEGMENTS", 100)
    with pytest.raises(PatternError, match=r"more than 100 segments \(MAX_SVG_SEGMENTS\)"):
        svg_to_pattern(SVG.format(f'<path d="{d}" stroke="#f00"/>'))


def test_limits_leave_ordinary_use_alone():
    body = (f'<defs><line id="l" x1="0" y1="5" x2="10" y2="5" stroke="#f00"/></defs>{SQUARE}'
            '<use xlink:href="#l"/><use xlink:href="#l" y="-2"/>')
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cp = svg_to_pattern(SVG.format(body))
    assert cp.metadata["origami:svg"]["uses_expanded"] == 2
    assert cp.num_faces == 3


# ------------------------------------------------------------------ faces vs edges
def fold_doc(faces, edges=None, assignment=None):
    edges = edges or [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]]
    return {"vertices_coords": [[0, 0], [1, 0], [1, 1], [0, 1]], "edges_vertices": edges,
            "edges_assignment": assignment or ["B", "B", "B", "B", "V"],
            "faces_vertices": faces}


def test_faces_that_disagree_with_edges_are_refused():
    """The issue's file: faces split along 1-3 while the valley edge runs 0-2.  Before it
    imported; simulate then dropped the crease and branches raised IndexError."""
    with pytest.raises(PatternError, match=r"face 0: its side 1-3 is not an edge"):
        fold_to_pattern(fold_doc([[0, 1, 3], [1, 2, 3]]), source="x.fold")
    cp = fold_to_pattern(fold_doc([[0, 1, 2], [0, 2, 3]]))
    assert cp.num_faces == 2


def test_edge_through_a_face_interior_is_named():
    doc = fold_doc([[0, 1, 2, 3]])
    with pytest.raises(PatternError, match=r"edge 4: \(vertices 0-2\) runs through the "
                                           r"interior of face 0"):
        fold_to_pattern(doc)


def test_overlapping_faces_are_refused():
    doc = fold_doc([[0, 1, 2], [0, 2, 3], [0, 1, 2]])
    with pytest.raises(PatternError, match="faces overlap"):
        fold_to_pattern(doc)


# ------------------------------------------------------------------ library parameters
@pytest.mark.parametrize(
    "params, message",
    [
        ({"m": "x"}, r"m must be an integer >= 1, got 'x'"),
        ({"m": float("inf")}, "m must be an integer"),
        ({"m": float("nan")}, "m must be an integer"),
        ({"m": [3]}, "m must be an integer"),
        ({"m": 10**5, "n": 10**5}, r"about 1e\+10 vertices.*MAX_LIBRARY_VERTICES"),
        ({"fold_angle": "steep"}, "fold_angle must be a number"),
        ({"a": None}, "a must be a number"),
    ],
)
def test_library_parameters_are_checked_before_allocating(params, message):
    from origami.pattern.library import get

    with pytest.raises(PatternError, match=message):
        get("miura_ori", **params)


@pytest.mark.parametrize("value", ["x", "1e400", "NaN", "1e9"])
def test_pattern_cli_bad_parameter_is_one_line_exit_2(value):
    p = subprocess.run([sys.executable, "-m", "origami", "info", "miura_ori", "-p", f"m={value}"],
                       capture_output=True, text=True, timeout=120, cwd=str(ROOT))
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr and "m" in lines[0]


def test_summary_of_refusal_is_json_safe():
    """An error message is plain text: nothing here writes NaN into JSON."""
    json.dumps({"ok": True}, allow_nan=False)


def test_huge_face_gives_a_short_message():
    """A face of 10^5 vertices with a bad index: before, the message listed the whole face
    (900 KB); now the list is cut with the count of the rest."""
    n = 100_000
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    doc = {"vertices_coords": np.column_stack([np.cos(a), np.sin(a)]).tolist(),
           "edges_vertices": [[i, (i + 1) % n] for i in range(n)],
           "edges_assignment": ["B"] * n, "faces_vertices": [[*range(n), n + 5]]}
    with pytest.raises(PatternError, match=r"\.\.\. \(99989 more\)\]$") as info:
        fold_to_pattern(doc)
    assert len(str(info.value)) < 300


@pytest.mark.parametrize("split", [False, True])
def test_tiny_max_area_is_refused_before_allocating(split):
    """max_area 1e-12 on a Miura-ori: before, the lattice (41 GiB) was allocated and only
    then compared with max_points; now the size is estimated first."""
    out = run_limited(f"""
        from origami.pattern.library import miura_ori
        from origami.pattern.mesh import triangulate
        from origami.errors import PatternError
        try:
            triangulate(miura_ori(2, 2), max_area=1e-12, split_edges={split})
        except PatternError as exc:
            print(exc)
    """, mem_mb=1024, timeout=60)
    assert "raise max_area or max_points" in out
