"""``origami info`` and ``origami convert``.

``PATTERN`` is a ``.fold``/``.json``/``.svg`` file or the name of a built-in library pattern
(``origami info miura_ori --json``); ``-p key=value`` passes parameters to a library
pattern (values are read as JSON, so ``-p m=4 -p flat=false`` work).

Exit status: 0 on success, 2 on bad input (the message names the file and element; no
traceback), as for every ``origami`` command.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path
from typing import Any

from origami.errors import PatternError
from origami.pattern.io import FORMATS, load, save
from origami.pattern.model import CreasePattern

__all__ = ["load_pattern", "pattern_summary", "register"]

#: Integer keys of ``origami info --json`` (plus the mapping ``edges_by_assignment``).
SUMMARY_KEYS = (
    "vertices",
    "edges",
    "faces",
    "boundary_vertices",
    "interior_vertices",
    "components",
    "holes",
)


def parse_params(items: list[str] | None) -> dict[str, Any]:
    params: dict[str, Any] = {}
    for item in items or []:
        key, sep, raw = item.partition("=")
        if not sep or not key.isidentifier():
            raise PatternError(f"library parameter must look like name=value, got {item!r}")
        try:
            params[key] = json.loads(raw)
        except json.JSONDecodeError:
            params[key] = raw
    return params


def load_pattern(
    spec: str,
    *,
    params: dict[str, Any] | None = None,
    frame: int | str | None = None,
    planarize: bool = False,
) -> CreasePattern:
    """A pattern from a file path or a library name.

    Parameters
    ----------
    spec : str
        A file with a known suffix (see :data:`origami.pattern.io.FORMATS`), or a name in
        :data:`origami.pattern.library.LIBRARY`.
    params : dict, optional
        Library parameters (only for a library name).
    frame, planarize
        Passed to :func:`~origami.pattern.io.load` for files.

    Raises
    ------
    PatternError
        Neither an existing file nor a library name (the message lists the names).

    Examples
    --------
    >>> load_pattern("miura_ori", params={"m": 2, "n": 1}).num_faces
    2
    """
    from origami.pattern import library

    path = Path(spec)
    looks_like_file = path.suffix.lower() in FORMATS or path.exists()
    if looks_like_file or (path.suffix and spec not in library.LIBRARY):
        if params:
            raise PatternError("-p/--param only applies to library patterns", source=spec)
        return load(path, frame=frame, planarize=planarize)

    if spec in library.LIBRARY:
        try:
            return library.get(spec, **(params or {}))
        except TypeError as exc:  # unknown or missing parameter names
            raise PatternError(f"bad parameters for library pattern {spec!r}: {exc}") from None
    names = ", ".join(sorted(library.LIBRARY))
    raise PatternError(
        f"not a pattern file (expected a suffix {', '.join(sorted(FORMATS))}) and not a "
        f"library pattern; library patterns: {names}",
        source=spec,
    )


def pattern_summary(cp: CreasePattern) -> dict[str, Any]:
    """The counts shown by ``origami info`` (see :func:`origami.pattern.topology.topology_summary`).

    Returns
    -------
    dict
        Integer keys :data:`SUMMARY_KEYS` and ``edges_by_assignment`` (letter -> count).

    Examples
    --------
    >>> s = pattern_summary(load_pattern("single_crease"))
    >>> s["faces"], s["holes"], s["components"]
    (2, 0, 1)
    """
    from origami.pattern.topology import topology_summary

    summary = dict(topology_summary(cp))
    out: dict[str, Any] = {k: int(summary[k]) for k in SUMMARY_KEYS}
    out["edges_by_assignment"] = {
        str(k): int(v) for k, v in sorted(summary["edges_by_assignment"].items())
    }
    return out


def _load_reporting(args: argparse.Namespace, spec: str) -> CreasePattern:
    """Load, printing the package's warnings as one ``origami CMD: warning:`` line each."""
    from origami.pattern.planarize import PatternWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PatternWarning)
        cp = load_pattern(
            spec, params=parse_params(args.param), frame=args.frame, planarize=args.planarize
        )
    for w in caught:
        if issubclass(w.category, PatternWarning):
            print(f"origami {args.command}: warning: {w.message}", file=sys.stderr)
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return cp


def _cmd_info(args: argparse.Namespace) -> int:
    cp = _load_reporting(args, args.pattern)
    summary = pattern_summary(cp)
    if args.json:
        print(json.dumps({"pattern": args.pattern, **summary}, indent=2))
        return 0
    by = ", ".join(f"{k} {n}" for k, n in summary["edges_by_assignment"].items())
    kind = "flat crease pattern" if cp.is_flat else "3D (folded) pattern"
    lines = [
        f"pattern:    {args.pattern} ({kind})",
        f"vertices:   {summary['vertices']} (boundary {summary['boundary_vertices']}, "
        f"interior {summary['interior_vertices']})",
        f"edges:      {summary['edges']} ({by})",
        f"faces:      {summary['faces']}",
        f"components: {summary['components']}",
        f"holes:      {summary['holes']}",
    ]
    print("\n".join(lines))
    return 0


def _cmd_convert(args: argparse.Namespace) -> int:
    cp = _load_reporting(args, args.input)
    out = Path(args.output)
    if out.suffix.lower() not in FORMATS:
        save(cp, out)  # raises the unknown-suffix PatternError before any directory is made
    out.parent.mkdir(parents=True, exist_ok=True)
    save(cp, out)
    print(
        f"wrote {args.output} ({cp.num_vertices} vertices, {cp.num_edges} edges, "
        f"{cp.num_faces} faces)",
        file=sys.stderr,
    )
    return 0


def _frame_arg(text: str) -> int | str:
    try:
        return int(text)
    except ValueError:
        return text


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--frame",
        type=_frame_arg,
        default=None,
        help="FOLD frame: index (0 = key frame) or frame class such as creasePattern",
    )
    p.add_argument(
        "--planarize",
        action="store_true",
        help="FOLD input: split crossing edges at their intersections instead of refusing them",
    )
    p.add_argument(
        "-p",
        "--param",
        action="append",
        metavar="NAME=VALUE",
        help="parameter of a library pattern (repeatable; VALUE is JSON, e.g. -p m=4)",
    )


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``info`` and ``convert`` sub-commands to the ``origami`` parser.

    Examples
    --------
    >>> parser = argparse.ArgumentParser(prog="origami")
    >>> register(parser.add_subparsers(dest="command"))
    >>> parser.parse_args(["info", "miura_ori", "--json"]).json
    True
    """
    info = sub.add_parser(
        "info",
        help="counts of a crease pattern (vertices, edges by assignment, faces, holes)",
        description="Print the counts of a crease pattern file or library pattern.",
    )
    info.add_argument("pattern", metavar="PATTERN", help="a .fold/.json/.svg file or library name")
    info.add_argument("--json", action="store_true", help="print a JSON object for scripts")
    _common(info)
    info.set_defaults(func=_cmd_info)

    conv = sub.add_parser(
        "convert",
        help="convert between SVG and FOLD (SVG->FOLD, FOLD->FOLD, FOLD->SVG)",
        description="Read IN (file or library name) and write OUT; the format follows the "
        "suffix.  Missing parent directories of OUT are created.",
    )
    conv.add_argument("input", metavar="IN", help="input .fold/.json/.svg file or library name")
    conv.add_argument("output", metavar="OUT", help="output .fold/.json/.svg file")
    _common(conv)
    conv.set_defaults(func=_cmd_convert)
