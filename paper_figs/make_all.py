"""Regenerate every paper figure with one command, from fresh runs (PNG + PDF + manifest).

By default every input is computed afresh into the data folder (``--data``, default
``analysis/out``): the analysis scripts (validation results, DOF table, fold energy, mode
spectra, the error-against-run-time sweep) and the two studies (the main-scene sweep and the
degree-4 optimisation, their old result folders removed first); then every figure is drawn
into ``-o`` (default ``paper_figs/out``) with ``MANIFEST.json``: each figure's files and the
SHA-256 of every data file it was drawn from, the package version and the git commit.
``--quick`` uses the quick forms (short sweeps, Brent instead of CMA-ES); ``--from-data``
draws from the data folder as it is (computing only what is missing).

The figures and the data are build products and are not committed (see
``paper_figs/README.md``): a PNG or PDF cannot be compared byte for byte across matplotlib,
FreeType and font versions, and most inputs hold run times.  CI runs this script
(``--quick`` into a temporary folder) and ``tests/test_figures.py`` checks every figure.

Usage::

    python paper_figs/make_all.py                    # fresh full runs, then the figures
    python paper_figs/make_all.py --quick -o /tmp/figs --data /tmp/data
    python paper_figs/make_all.py --from-data --only c e
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paper_figs import (  # noqa: E402
    fig_barhinge,
    fig_degree4_branches,
    fig_design_to_sim,
    fig_error_vs_time,
    fig_fold_energy,
    fig_isometry,
    fig_miura,
    fig_soft_modes,
    fig_study_optimize,
    fig_study_sweep,
    style,
)

__all__ = ["FIGURES", "STUDY_FOLDERS", "fresh_studies", "main", "make_all", "manifest",
           "run_analysis"]

#: Result folders of the study figures inside the data folder.
STUDY_FOLDERS = ("study_sweep", "study_optimize")

#: Figure letter -> module (each has ``make(out_dir, data_dir=..., quick=...)``); every
#: module's file stem is ``fig_<letter>_...`` (``tests/studies/test_outputs.py`` checks it).
FIGURES = {
    "a": fig_design_to_sim,
    "b": fig_isometry,
    "c": fig_miura,
    "d": fig_fold_energy,
    "e": fig_degree4_branches,
    "f": fig_error_vs_time,
    "g": fig_soft_modes,
    "h": fig_study_sweep,
    "i": fig_study_optimize,
    "j": fig_barhinge,
}


def run_analysis(data_dir, *, quick: bool = True) -> None:
    """Run the analysis scripts that write the figures' inputs into ``data_dir``."""
    from analysis import (
        dof_counts,
        error_vs_time,
        fold_energy,
        mode_spectra,
        validation_results,
    )

    d = str(style.data_dir(data_dir))
    validation_results.main(["-o", d] + (["--quick"] if quick else []))
    fold_energy.main(["-o", d])
    mode_spectra.main(["-o", d])
    dof_counts.main(["-o", d] + (["--no-shared"] if quick else []))
    error_vs_time.main(["-o", d] + (["--quick"] if quick else []))


def fresh_studies(data_dir) -> None:
    """Remove the study result folders from ``data_dir`` so that the figures re-run them
    (only folders that hold a study's ``study.json`` are removed)."""
    d = style.data_dir(data_dir)
    for name in STUDY_FOLDERS:
        folder = d / name
        if (folder / "study.json").is_file():
            shutil.rmtree(folder)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _git_commit() -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(style.REPO_ROOT), "rev-parse", "HEAD"],
                             capture_output=True, text=True, timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    dirty = subprocess.run(["git", "-C", str(style.REPO_ROOT), "status", "--porcelain",
                            "--untracked-files=no"], capture_output=True, text=True,
                           timeout=10).stdout.strip()
    return out.stdout.strip() + ("+dirty" if dirty else "")


def manifest(made: dict, out_dir, data_dir, *, quick: bool, fresh: bool) -> Path:
    """Write ``MANIFEST.json`` into ``out_dir``: what was drawn, from which data, by what."""
    import origami

    out = Path(out_dir) if out_dir is not None else style.FIG_DIR
    d = style.data_dir(data_dir)
    data = {}
    if d.is_dir():
        for p in sorted(d.rglob("*")):
            rel = p.relative_to(d)
            if p.is_file() and "runs" not in rel.parts and p.suffix in (".json", ".csv"):
                data[str(rel)] = _sha256(p)
    doc = {"origami": getattr(origami, "__version__", None), "git_commit": _git_commit(),
           "quick": quick, "fresh_runs": fresh, "data_dir": str(d),
           "figures": {k: {p.name: _sha256(p) for p in v} for k, v in made.items()},
           "data": data}
    from origami.atomic import atomic_write_text

    return atomic_write_text(out / "MANIFEST.json", json.dumps(doc, indent=1) + "\n")


def make_all(out_dir=None, *, data_dir=None, quick: bool = True, only=None) -> dict:
    """Make the figures; returns ``{letter: [paths]}``."""
    out = {}
    for letter, mod in FIGURES.items():
        if only and letter not in only:
            continue
        t0 = time.perf_counter()
        out[letter] = mod.make(out_dir, data_dir=data_dir, quick=quick)
        print(f"({letter}) {mod.__name__.split('.')[-1]}: "
              f"{', '.join(p.name for p in out[letter])} ({time.perf_counter() - t0:.1f} s)")
    return out


def main(argv=None) -> int:
    """Command line."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", default=None, help="output directory (paper_figs/out)")
    ap.add_argument("--data", default=None, help="data directory (analysis/out)")
    ap.add_argument("--quick", action="store_true",
                    help="quick forms of the sweeps and studies")
    ap.add_argument("--from-data", action="store_true",
                    help="draw from the data folder as it is (compute only what is missing)")
    ap.add_argument("--only", nargs="*", choices=sorted(FIGURES), default=None)
    args = ap.parse_args(argv)
    fresh = not args.from_data
    if fresh:
        run_analysis(args.data, quick=args.quick)
        fresh_studies(args.data)
    made = make_all(args.out, data_dir=args.data, quick=args.quick or args.from_data,
                    only=args.only)
    print(manifest(made, args.out, args.data, quick=args.quick, fresh=fresh))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
