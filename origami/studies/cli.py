"""``origami study`` and ``origami optimize``: design studies and optimisation.

``origami study STUDY [-o DIR] [--workers N | --dask ADDRESS] [--resume] [--quiet]``

Runs every run of the study file (JSON/TOML, see :mod:`origami.studies.spec`) and writes
``DIR/results.csv`` (and ``.parquet`` with pyarrow): one row per run, parameters and
metrics as columns, unstable runs with their error, plus each run's recording in
``DIR/runs/<id>.npz``.  ``--resume`` continues an interrupted study without redoing
finished runs.  ``--workers N`` runs on N processes, ``--dask tcp://host:8786`` on a Dask
cluster.  Exit status 0 when every run is stable, 1 when some went unstable or failed.

``origami optimize STUDY [same options]`` optimises the study's ``optimize.objective``
(CMA-ES or scipy.optimize, see :mod:`origami.studies.optimize`) and writes
``DIR/optimize.csv`` (progress), ``DIR/best.json`` and ``DIR/results.csv``, and says why
the search stopped (``xtol``/``ftol``/``ftarget``: converged; ``budget``: not).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["register"]


def _out(args, study) -> Path:
    return Path(args.output) if args.output else Path(f"study_{study.name}")


def _cmd_study(args: argparse.Namespace) -> int:
    from origami.studies.runner import make_backend, run_study
    from origami.studies.spec import load_study

    study = load_study(args.study)
    backend = make_backend(workers=args.workers, dask=args.dask)
    res = run_study(study, _out(args, study), backend=backend, resume=args.resume,
                    progress=not args.quiet)
    bad = res.unstable
    print(f"study {study.name}: {len(res.rows)} runs ({res.executed} run now, {res.reused} "
          f"resumed) on {backend.name} in {res.wall_time_s:.1f} s; {len(bad)} unstable/failed")
    for r in bad[:10]:
        print(f"  run {r['index']} {r['run']} {r['status']}: {r['error']}")
    if len(bad) > 10:
        print(f"  ... and {len(bad) - 10} more (column 'error' of the table)")
    print(f"table: {res.table}")
    return 0 if not bad else 1


def _cmd_optimize(args: argparse.Namespace) -> int:
    from origami.studies.optimize import optimize
    from origami.studies.runner import make_backend
    from origami.studies.spec import load_study

    study = load_study(args.study)
    backend = make_backend(workers=args.workers, dask=args.dask)
    res = optimize(study, _out(args, study), backend=backend, resume=args.resume,
                   progress=not args.quiet)
    obj = study.optimize["objective"]
    print(f"optimize {study.name}: {len(res.history)} evaluations ({res.executed} run now, "
          f"{res.reused} resumed) on {backend.name} in {res.wall_time_s:.1f} s")
    print(f"best: {res.best_params}  {obj} = {res.best_row.get(obj)}  (f = "
          f"{res.best_value:.6g}, run {res.history and res.best_row['run']})")
    verdict = "converged" if res.converged else \
        "not converged: raise optimize.budget or loosen optimize.xtol"
    print(f"stopped: {res.stop_reason} ({verdict}) after {res.generations} generations")
    print(f"progress: {res.out / 'optimize.csv'}  best: {res.out / 'best.json'}")
    return 0


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("study", help="study file (.json or .toml)")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="results folder (default study_<name>)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, metavar="N", help="run on a pool of N processes")
    g.add_argument("--dask", metavar="ADDRESS",
                   help="run on the Dask scheduler at ADDRESS (tcp://host:8786)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted run in DIR without redoing finished runs")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


def register(sub) -> None:
    """Add ``study`` and ``optimize`` to the ``origami`` sub-command parser ``sub``."""
    doc = __doc__.split("\n\n")
    p = sub.add_parser("study", help="run a parameter study (sweep) of a scene",
                       description="\n\n".join(doc[1:3]),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    _common(p)
    p.set_defaults(func=_cmd_study)
    p = sub.add_parser("optimize", help="optimise a design objective over scene parameters",
                       description=doc[3], formatter_class=argparse.RawDescriptionHelpFormatter)
    _common(p)
    p.set_defaults(func=_cmd_optimize)


if __name__ == "__main__":  # pragma: no cover
    from origami.cli import main

    sys.exit(main(["study", *sys.argv[1:]]))
