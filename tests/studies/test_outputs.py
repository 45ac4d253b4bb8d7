"""Generated outputs: not committed (except those of other stages, listed), and the
manifest of ``paper_figs/make_all.py`` says what each figure was drawn from."""

from __future__ import annotations

import fnmatch
import hashlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

#: Generated files that may still be committed: none.  Everything under the two folders is a
#: build product of make_all.py (and the analysis scripts) and must not be committed: a
#: committed figure or table cannot be checked against the code that made it (PNG/PDF bytes
#: differ across matplotlib and FreeType versions; most tables hold run times).  CI
#: regenerates them with ``paper_figs/make_all.py --quick``.
OTHER_OWNERS: tuple[str, ...] = ()


def _tracked(*folders: str) -> list[str]:
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(["git", "-C", str(REPO), "ls-files", *folders], capture_output=True,
                         text=True, timeout=30)
    if out.returncode != 0:
        pytest.skip(f"git ls-files failed: {out.stderr.strip()}")
    return out.stdout.split()


def test_no_generated_output_is_committed():
    tracked = _tracked("paper_figs/out", "analysis/out")
    stray = [p for p in tracked if not any(fnmatch.fnmatch(p, g) for g in OTHER_OWNERS)]
    assert not stray, ("generated outputs are committed; regenerate them with "
                       f"paper_figs/make_all.py instead: {stray}")


def test_manifest_names_every_figure_and_input(tmp_path):
    from paper_figs import make_all

    data = tmp_path / "data"
    (data / "study_sweep" / "runs").mkdir(parents=True)
    (data / "a.json").write_text('{"x": 1}')
    (data / "study_sweep" / "results.csv").write_text("run,x\nr,1\n")
    (data / "study_sweep" / "runs" / "r.json").write_text("{}")  # per-run files: not listed
    figs = tmp_path / "figs"
    figs.mkdir()
    png = figs / "fig_x.png"
    png.write_bytes(b"\x89PNG fake")
    path = make_all.manifest({"x": [png]}, figs, data, quick=True, fresh=True)
    doc = json.loads(path.read_text())
    assert doc["figures"] == {"x": {"fig_x.png": hashlib.sha256(png.read_bytes()).hexdigest()}}
    assert sorted(doc["data"]) == ["a.json", "study_sweep/results.csv"]
    assert doc["data"]["a.json"] == hashlib.sha256(b'{"x": 1}').hexdigest()
    assert doc["quick"] is True and doc["fresh_runs"] is True and doc["origami"]
    # fresh runs remove a study's old results (and nothing that is not a study folder)
    (data / "study_sweep" / "study.json").write_text("{}")
    (data / "study_optimize").mkdir()
    (data / "study_optimize" / "keep.txt").write_text("not a study")
    make_all.fresh_studies(data)
    assert not (data / "study_sweep").exists()
    assert (data / "study_optimize" / "keep.txt").exists()


def test_every_figure_has_its_own_letter_and_make_all_draws_every_script():
    """Each figure letter names one script and its files (``fig_<letter>_*``); no two
    figures share a letter, and every figure script in paper_figs/ is in make_all."""
    from paper_figs import make_all

    stems = {letter: mod.STEM for letter, mod in make_all.FIGURES.items()}
    for letter, stem in stems.items():
        assert stem.startswith(f"fig_{letter}_"), (letter, stem)
    file_letters = [s.split("_")[1] for s in stems.values()]
    assert len(set(file_letters)) == len(file_letters) == len(stems)
    scripts = {p.stem for p in (REPO / "paper_figs").glob("fig_*.py")}
    drawn = {mod.__name__.split(".")[-1] for mod in make_all.FIGURES.values()}
    assert scripts == drawn, scripts ^ drawn
