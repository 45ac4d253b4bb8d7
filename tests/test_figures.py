"""Paper figures: every figure is produced (PNG + PDF), non-empty and not blank.

The figures are made by ``paper_figs/make_all.py`` from small inputs computed here (short
driven runs, a one-case error/run-time sweep, the degree-4 stiffness spectra), so the whole
module runs in well under a minute; the full regeneration reads ``analysis/out``.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported (offscreen frames)

import dataclasses  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402

from analysis import (  # noqa: E402
    common,
    driving,
    error_vs_time,
    fold_energy,
    mode_spectra,
    validation_results,  # noqa: E402
)
from paper_figs import fig_design_to_sim, make_all  # noqa: E402


@pytest.fixture(scope="module")
def small_data(tmp_path_factory) -> Path:
    """Small analysis outputs in the format the figures read."""
    d = tmp_path_factory.mktemp("analysis_out")
    cases = ["degree4_ff_b0", "degree4_ff_b1", "degree4_gen_b0", "degree4_gen_b1", "miura"]
    _, series = validation_results.driving_rows(cases, duration=0.4)
    common.write_json(d / "degree4_branches.json",
                      {k: v for k, v in series.items() if k != "miura"})
    common.write_json(d / "miura_series.json", series["miura"])
    fe = fold_energy.run(widths=(3e-4, 3e-3))
    common.write_json(d / "fold_energy.json", fe)
    sec = mode_spectra.SHEETS[0]
    common.write_json(d / "mode_spectra.json", [mode_spectra.spectrum(*sec)])
    rows = []
    base = dataclasses.replace(driving.MUJOCO_DEFAULTS, name="")
    for group, s in (("defaults", driving.PACKAGE_DEFAULTS), ("baseline", base),
                     ("timestep", dataclasses.replace(driving.PACKAGE_DEFAULTS, timestep=5e-3,
                                                      name="")),
                     ("integrator", dataclasses.replace(driving.PACKAGE_DEFAULTS,
                                                        integrator="euler", timestep=0.05,
                                                        name=""))):
        r = error_vs_time.timed_row([driving.run_driving("degree4", s, duration=0.3)])
        r["group"] = group
        rows.append(r)
    t = [r["time_s"] if r["stable"] else np.nan for r in rows]
    e = [r["max_error_deg"] if r["stable"] else np.nan for r in rows]
    front = set(error_vs_time.pareto_front(t, [np.nan if x is None else x for x in e]))
    for i, r in enumerate(rows):
        r["pareto"] = i in front
    common.write_json(d / "error_vs_time_summary.json",
                      {"quick": True, "summary": error_vs_time.summarize(rows), "rows": rows})
    return d


@pytest.fixture(scope="module")
def figures(small_data, tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("figs")
    made = make_all.make_all(out, data_dir=small_data)
    return out, made


def _check_png(path: Path) -> None:
    assert path.is_file() and path.stat().st_size > 10_000
    img = mpimg.imread(str(path))
    assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 600
    rgb = img[..., :3]
    assert float(rgb.std()) > 0.02  # not blank
    # some dark ink (text, lines) and some light background
    assert (rgb.mean(axis=2) < 0.3).mean() > 1e-3 and (rgb.mean(axis=2) > 0.9).mean() > 0.2


@pytest.mark.parametrize("letter", sorted(make_all.FIGURES))
def test_figure_is_produced_and_not_empty(figures, letter):
    out, made = figures
    paths = made[letter]
    png = [p for p in paths if p.suffix == ".png"]
    pdf = [p for p in paths if p.suffix == ".pdf"]
    assert len(png) == 1 and len(pdf) == 1
    assert png[0].parent == out
    _check_png(png[0])
    head = pdf[0].read_bytes()[:5]
    assert head == b"%PDF-" and pdf[0].stat().st_size > 5_000


def test_no_temporary_files_left(figures):
    out, _ = figures
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


def test_design_figure_fallback_without_rendering(tmp_path):
    paths = fig_design_to_sim.make(tmp_path, render=False, t=0.2)
    _check_png(paths[0])
    assert paths[-1].read_text().startswith("matplotlib 3D")


def test_make_all_command_line(small_data, tmp_path):
    assert make_all.main(["-o", str(tmp_path), "--data", str(small_data), "--from-data",
                          "--only", "d", "e"]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["MANIFEST.json", "fig_d_fold_energy.pdf", "fig_d_fold_energy.png",
                     "fig_e_degree4_branches.pdf", "fig_e_degree4_branches.png"]
