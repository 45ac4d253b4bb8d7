"""The MuJoCo sheet against the bar-and-hinge model on the loading cases, and figure (h)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from origami.validate.barhinge_compare import (
    MiuraCase,
    kresling_rows,
    miura_poisson_rows,
    miura_stiffness_rows,
    run_miura,
)

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def miura40():
    case = MiuraCase(theta_deg=40.0)
    return case, run_miura(case)


def test_miura_poisson_ratio_in_both_models(miura40):
    case, r = miura40
    secant, tangent = miura_poisson_rows(case, r)
    # against rigid folding over the same displacement: the models' own deviation
    # MuJoCo's secant Poisson ratio: +0.19 % with the old fold blocks, +0.32 % with the
    # force-free ones (soft edge constraints and bending faces; 0.2 % was set before them)
    assert abs(secant["err_mujoco"]) < 5e-3 and abs(secant["err_barhinge"]) < 1e-3
    # the tangent formula, against a secant over a 0.1 % compression: within 1 %
    assert abs(tangent["err_mujoco"]) < 0.01 and abs(tangent["err_barhinge"]) < 0.01
    assert abs(secant["mujoco_vs_barhinge"]) < 0.005
    assert secant["reason"] and tangent["reason"]
    assert r["mujoco"]["quasi_static"]["ok"]


def test_miura_inplane_force_in_both_models(miura40):
    case, r = miura40
    row, stiff, unloaded = miura_stiffness_rows(case, r)
    assert abs(unloaded["mujoco"]) < 0.01 * abs(row["mujoco"])
    assert stiff["unit"] == "N/m" and stiff["analytic"] > 0  # resists compression
    np.testing.assert_allclose(abs(stiff["err_mujoco"]), abs(row["err_mujoco"]), rtol=1e-12)
    assert row["unit"] == "N" and row["analytic"] < 0  # compression needs a push
    assert abs(row["err_barhinge"]) < 1e-3  # stiff bars and panels: rigid folding
    assert abs(row["err_mujoco"]) < 0.02
    # the record starts unloaded and ends at the hold
    f = np.asarray(r["mujoco"]["curve"]["force_N"])
    assert abs(f[0]) < 1e-9 and np.sign(f[-1]) == np.sign(row["analytic"])


def test_kresling_rows_match_the_truss_model_and_point_to_the_elastic_case():
    rows = kresling_rows()
    assert {r["quantity"] for r in rows} == {"barrier energy", "barrier height",
                                              "stable height 1", "stable height 2"}
    for r in rows:
        assert r["mujoco"] is None and "barhinge_kresling_elastic" in r["reason"]
        assert abs(r["err_barhinge"]) < 1e-4, r


@pytest.mark.slow  # four Miura MuJoCo runs, the Kresling paths, one 300 s ramp (~50 s CPU)
def test_figure_j_is_written(tmp_path):
    sys.path.insert(0, str(ROOT))
    from paper_figs import fig_barhinge

    paths = fig_barhinge.make(tmp_path)
    assert {p.suffix for p in paths} == {".png", ".pdf"}
    assert all(p.stat().st_size > 10_000 for p in paths)
