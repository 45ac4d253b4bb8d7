"""``origami validate``: the simulator against ideal-origami theory.

``origami validate [--fast | --slow] [--case NAME ...] [--extreme] [--json] [-o FILE]
[--list] [--timestep DT] [--integrator I] [--solver S] [--layout L] [--size M]``

Runs the standard set of :mod:`origami.validate.cases` (``--fast``: the test subset;
``--slow``: also the large sheets; with ``--case`` only the named ones; ``--extreme`` adds
the stiff-and-extreme matrix of :mod:`origami.validate.extreme`), prints a markdown table
(``--json``: a JSON list of objects with ``case``, ``max_error_deg``, ``rms_error_deg``,
``max_strain``, ``soft_modes``, ``predicted_isometries``, ``wall_time_s`` and more) and
optionally writes it to ``FILE`` (``.json`` includes the time series, ``.md`` the table).
Exit status 0 when every case passed its checks (and every extreme case was acceptable), 1
otherwise (2 for bad input).
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["register"]


def _cmd_validate(args: argparse.Namespace) -> int:
    from origami.validate.cases import CASES, fast_cases, run_cases, slow_cases, standard_cases
    from origami.validate.report import to_json, to_markdown, write_report

    if args.list:
        for name, case in CASES.items():
            print(f"{name:28s} {case.tier:8s}  {case.description}")
        return 0
    if args.fast and args.slow:
        from origami.errors import SceneError

        raise SceneError("--fast and --slow exclude each other", key="--slow")
    names = args.case or (fast_cases() if args.fast else standard_cases() + (
        slow_cases() if args.slow else []))
    settings = {}
    for key in ("timestep", "integrator", "solver", "layout", "size"):
        value = getattr(args, key)
        if value is not None:
            settings[key] = value

    def progress(name):
        if not args.quiet:
            sys.stderr.write(f"validate: {name}\n")
            sys.stderr.flush()

    from origami.errors import SceneError

    unknown = [n for n in names if n not in CASES]
    if unknown:
        raise SceneError(f"unknown case(s) {unknown}; `origami validate --list` shows them",
                         key="--case")
    results = run_cases(names, settings=settings or None, progress=progress)
    extremes = None
    if args.extreme:
        from origami.validate.extreme import EXTREMES, run_extreme

        extremes = []
        for n, x in EXTREMES.items():
            if x.slow and not args.slow:
                continue
            progress(f"extreme {n}")
            extremes.append(run_extreme(n))
    print(to_json(results, extremes=extremes) if args.json else to_markdown(
        results, extremes=extremes), end="" if not args.json else "\n")
    if args.output:
        write_report(results, args.output, series=True, extremes=extremes)
    ok = all(r.passed is not False for r in results) and all(
        x.acceptable for x in extremes or [])
    return 0 if ok else 1


def register(sub) -> None:
    """Add ``validate`` to the ``origami`` sub-command parser ``sub``."""
    p = sub.add_parser("validate", help="check the simulator against ideal-origami theory",
                       description=__doc__.split("\n\n")[1],
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fast", action="store_true", help="only the fast subset (the tests)")
    p.add_argument("--slow", action="store_true",
                   help="also the slow cases (large sheets, minutes each)")
    p.add_argument("--extreme", action="store_true",
                   help="also the stiff-and-extreme matrix (origami.validate.extreme)")
    p.add_argument("--case", action="append", metavar="NAME",
                   help="run this case (repeatable); --list shows the names")
    p.add_argument("--json", action="store_true", help="print a JSON list instead of a table")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="also write the report (.json with time series, or .md)")
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    p.add_argument("--timestep", type=float, help="override the timestep (s)")
    p.add_argument("--integrator", choices=("discrete", "euler"))
    p.add_argument("--solver", choices=("CG", "Newton", "auto"))
    p.add_argument("--layout", choices=("single", "per_face"))
    p.add_argument("--size", type=float, help="sheet size in metres (default 0.1)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=_cmd_validate)
