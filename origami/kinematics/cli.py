"""``origami dof`` and ``origami branches``: isometry counts and flat-state branches.

``origami dof PATTERN [--json]`` prints V, E, F, V_b, V_i, whether the state is flat, the
computed infinitesimal isometries, the nontrivial flexes and the predicted count (see
:func:`origami.kinematics.counting.dof_report` for every key).

``origami branches PATTERN [--json]`` prints, for a flat triangulated pattern with four
boundary vertices, the real branches through the flat state: ``lines`` (distinct lines
``{+h, -h}``), ``rays`` (``2 lines``), the method, and every branch's direction as
normalised fold-angle rates per fold and as a height vector.

PATTERN is a ``.fold``/``.json``/``.svg`` file or a library name (``-p NAME=VALUE`` sets
library parameters).  Bad input (a face that cannot be triangulated, a pattern the theory
does not cover) prints one line and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

import numpy as np

__all__ = ["branches_report", "register"]

#: Keys printed by ``origami dof`` in text mode, in order.
DOF_TEXT_KEYS = (
    "vertices", "edges", "faces", "triangles", "boundary_vertices", "interior_vertices",
    "components", "holes", "flat", "isometries", "rigid", "nontrivial", "predicted",
    "planar_faces_isometries", "planar_faces_nontrivial", "planar_constraints", "tolerance",
    "margin", "ambiguous", "method",
)


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def _load(args: argparse.Namespace):
    from origami.pattern.cli import load_pattern, parse_params

    return load_pattern(args.pattern, params=parse_params(args.param), frame=args.frame,
                        planarize=args.planarize)


def branches_report(cp, *, seed: int = 0) -> dict[str, Any]:
    """The branches of a flat triangulated pattern as a JSON-ready dict.

    Returns
    -------
    dict
        ``lines, rays, method, complete, complex_solutions, bezout, published,
        interior_vertices, paths_failed, newton_lines, folds`` (edge indices of the folds)
        and ``branches`` (each with ``fold_angles`` -- unit vector of fold-angle rates over
        ``folds``, valley + -- ``heights`` -- unit height vector -- and ``residual``).

    Examples
    --------
    >>> from origami.pattern import library
    >>> r = branches_report(library.degree4_vertex())
    >>> r["lines"], r["rays"], len(r["branches"]), r["folds"]
    (2, 4, 2, [0, 1, 2, 3])
    """
    from origami.kinematics.branches import branch_fold_angles, pattern_second_order_branches

    res = pattern_second_order_branches(cp, seed=seed)
    x = np.asarray(cp.vertices_coords, dtype=float)
    edges = np.asarray(cp.edges_vertices)
    folds = np.flatnonzero(~np.isin(cp.edges_assignment, ["B", "C"]))
    tris = np.array(cp.faces_vertices, dtype=np.int64)
    rates = branch_fold_angles(x, tris, edges[folds], res.heights) if len(res.heights) else (
        np.zeros((0, len(folds))))
    branches = []
    for h, a, r in zip(res.heights, rates, res.residuals, strict=True):
        a = np.nan_to_num(a)
        n = float(np.linalg.norm(a))
        branches.append({
            "fold_angles": (a / n if n > 0 else a).round(12).tolist(),
            "heights": np.asarray(h).round(12).tolist(),
            "residual": float(r),
        })
    return {
        "lines": res.lines,
        "rays": res.rays,
        "method": res.method,
        "complete": res.complete,
        "complex_solutions": res.complex_solutions,
        "bezout": res.bezout,
        "published": res.published,
        "interior_vertices": res.interior_vertices,
        "paths_failed": res.paths_failed,
        "newton_lines": res.newton_lines,
        "folds": folds.tolist(),
        "branches": branches,
    }


def _cmd_dof(args: argparse.Namespace) -> int:
    from origami.kinematics.counting import dof_report

    cp = _load(args)
    report = dof_report(cp, rtol=args.rtol)
    if args.json:
        print(json.dumps(_jsonable(report), indent=2, sort_keys=True))
        return 0
    name = cp.source or args.pattern
    print(f"{name}:")
    for key in DOF_TEXT_KEYS:
        value = report[key]
        if isinstance(value, float):
            value = f"{value:.6g}"
        print(f"  {key}: {value}")
    for note in report["notes"]:
        print(f"  note: {note}")
    return 0


def _cmd_branches(args: argparse.Namespace) -> int:
    cp = _load(args)
    report = branches_report(cp, seed=args.seed)
    if args.json:
        print(json.dumps(_jsonable(report), indent=2, sort_keys=True))
        return 0
    print(f"{cp.source or args.pattern}:")
    for key in ("lines", "rays", "method", "complete", "complex_solutions", "bezout",
                "published", "interior_vertices"):
        print(f"  {key}: {report[key]}")
    print(f"  folds (edge indices): {report['folds']}")
    for k, b in enumerate(report["branches"]):
        angles = " ".join(f"{v:+.4f}" for v in b["fold_angles"])
        print(f"  branch {k}: fold-angle direction [{angles}]")
    return 0


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("pattern", metavar="PATTERN", help="a .fold/.json/.svg file or library name")
    p.add_argument("--json", action="store_true", help="print a JSON object for scripts")
    p.add_argument("-p", "--param", action="append", metavar="NAME=VALUE",
                   help="parameter of a library pattern (repeatable; VALUE is JSON)")
    p.add_argument("--frame", default=None,
                   help="FOLD frame: index (0 = key frame) or frame class")
    p.add_argument("--planarize", action="store_true",
                   help="FOLD input: split crossing edges instead of refusing them")


def _frame(text):
    if text is None:
        return None
    try:
        return int(text)
    except ValueError:
        return text


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``dof`` and ``branches`` sub-commands to the ``origami`` parser."""
    dof = sub.add_parser(
        "dof",
        help="infinitesimal isometries of a pattern next to the counting theory",
        description="Count the infinitesimal isometries (first-order flexes) of a pattern's "
        "triangulated sheet, with faces free and with faces kept planar, and print the "
        "counting-theory prediction (V_b + 3 generic, V_b + V_i + 3 flat for a disk).",
    )
    _common(dof)
    dof.add_argument("--rtol", type=float, default=None,
                     help="relative rank tolerance (default max(E, 3V) * eps)")
    dof.set_defaults(func=lambda a: _cmd_dof(_fix(a)))
    br = sub.add_parser(
        "branches",
        help="real branches through the flat state of a triangulated pattern (V_b = 4)",
        description="Solve the second-order (quadratic) constraints of a flat triangulated "
        "sheet with four boundary vertices and print the real branches through the flat "
        "state: lines {+h, -h}, rays, and each branch's fold-angle direction.",
    )
    _common(br)
    br.add_argument("--seed", type=int, default=0, help="seed of the homotopy and Newton starts")
    br.set_defaults(func=lambda a: _cmd_branches(_fix(a)))


def _fix(args: argparse.Namespace) -> argparse.Namespace:
    args.frame = _frame(args.frame)
    return args
