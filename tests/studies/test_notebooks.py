"""The example notebooks run from top to bottom (so they cannot rot).

Each notebook in ``notebooks/`` is executed in a fresh kernel of this interpreter with a
timeout per cell, from a copy (the repository's files are never written) and with
``ORIGAMI_NB_OUT`` pointing at a temporary folder, where the notebooks write every output.
The notebooks assert their own science (the simulated vertex on the rigid branch, the
optimiser at the known optimum), so a drift fails here.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
pytest.importorskip("matplotlib")

REPO = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))
#: Seconds per cell (a cell runs ~13 short simulations at most; generous under load).
CELL_TIMEOUT = 300


@pytest.fixture
def kernel(tmp_path, monkeypatch):
    """A kernel spec that runs this interpreter (not whatever ``python`` is on PATH)."""
    spec = tmp_path / "jupyter" / "kernels" / "origami-test"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "origami test", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    return "origami-test"


def test_there_are_two_notebooks():
    assert [p.name for p in NOTEBOOKS] == ["01_design_simulate_validate.ipynb",
                                           "02_study_with_plots.ipynb"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, tmp_path, kernel, monkeypatch):
    out = tmp_path / "out"
    monkeypatch.setenv("ORIGAMI_NB_OUT", str(out))
    work = tmp_path / "notebooks"  # a copy beside a link to the repository's analysis/
    work.mkdir()
    (tmp_path / "analysis").symlink_to(REPO / "analysis", target_is_directory=True)
    shutil.copy(path, work / path.name)
    nb = nbformat.read(work / path.name, as_version=4)
    assert not any(c.get("outputs") for c in nb.cells if c.cell_type == "code"), \
        "commit notebooks without outputs"
    client = nbclient.NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name=kernel,
                                     resources={"metadata": {"path": str(work)}})
    t0 = time.perf_counter()
    client.execute()  # raises CellExecutionError naming the cell on any error
    wall = time.perf_counter() - t0
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if o.output_type == "error"]
    assert not errors
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs, f"{path.name} wrote no figure into ORIGAMI_NB_OUT"
    print(f"{path.name}: {wall:.1f} s wall, figures {pngs}")
