"""Comparison helpers, reports and the ``origami validate`` command."""

import json
import math

import numpy as np
import pytest

from origami.cli import main
from origami.kinematics.energy import branch_energy_minimum, fold_energy
from origami.kinematics.vertex import degree4_fold_angles
from origami.validate.cases import CaseResult
from origami.validate.compare import (
    angle_errors,
    classify_branch,
    cosine_energy_minimum,
    cosine_fold_energy,
    energy_comparison,
    wrap_difference,
)
from origami.validate.report import to_json, to_markdown, write_report


def test_angle_errors_wrap_and_nan():
    sim = np.radians([[179.0, 10.0], [np.nan, 20.0]])
    pred = np.radians([[-179.0, 10.5], [3.0, 20.0]])
    e = angle_errors(sim, pred)
    assert e["max_error_deg"] == pytest.approx(2.0, abs=1e-9)
    assert e["compared"] == 3
    assert e["rms_error_deg"] == pytest.approx(math.sqrt((4 + 0.25 + 0) / 3), abs=1e-9)
    assert angle_errors(sim, pred, wrap=False)["max_error_deg"] == pytest.approx(358.0)
    with pytest.raises(ValueError):
        angle_errors(np.zeros((2, 2)), np.zeros((2, 3)))
    caller = sim.copy()
    angle_errors(sim, pred)
    assert np.array_equal(caller, sim, equal_nan=True)
    assert float(wrap_difference(np.pi, -np.pi)) == pytest.approx(0.0, abs=1e-12)


def test_classify_branch():
    s = np.radians([60, 100, 120, 80])
    a = degree4_fold_angles(s, 1.0, 0, 0)
    b = degree4_fold_angles(s, 1.0, 0, 1)
    rng = np.random.default_rng(0)
    noisy = b + rng.normal(scale=1e-3, size=4)
    k, dist = classify_branch(noisy, [a, b])
    assert k == 1 and dist[1] < 5e-3 < dist[0]
    assert classify_branch([0.0], [[np.nan]])[0] == -1


def test_energies_agree_to_second_order():
    rng = np.random.default_rng(1)
    k = rng.uniform(0.5, 2.0, 4)
    tb = rng.uniform(-1, 1, 4)
    th = tb + 1e-3 * rng.normal(size=4)
    q = fold_energy(th, k, tb)
    assert cosine_fold_energy(th, k, tb) == pytest.approx(q, rel=1e-5)
    r = energy_comparison(th[None, :], k, tb)
    assert r["max_rel_difference"] < 1e-5
    big = energy_comparison(np.array([[1.0]]), np.array([1.0]), np.array([0.0]))
    assert big["max_rel_difference"] == pytest.approx((0.5 - (1 - math.cos(1.0))) / 0.5)


def test_cosine_minimum_equals_quadratic_when_rest_is_on_branch():
    s = np.radians([60, 100, 120, 80])
    tb = degree4_fold_angles(s, 1.2, 0, 1)

    def path(u):
        return degree4_fold_angles(s, u, 0, 1)

    uq, thq, eq = branch_energy_minimum(path, 1.0, tb, (0.0, 3.0))
    uc, thc, ec = cosine_energy_minimum(path, 1.0, tb, (0.0, 3.0))
    assert uq == pytest.approx(1.2, abs=1e-7) and uc == pytest.approx(1.2, abs=1e-7)
    assert ec < 1e-12
    off = tb + np.radians([20.0, -10.0, 0.0, 15.0])
    uc2 = cosine_energy_minimum(path, 1.0, off, (0.0, 3.0))[0]
    uq2 = branch_energy_minimum(path, 1.0, off, (0.0, 3.0))[0]
    assert abs(uc2 - uq2) > 1e-4


def _result(**kw):
    base = dict(case="c1", kind="motion", max_error_deg=0.1, rms_error_deg=0.05,
                max_strain=1e-5, max_flatness_deg=0.0, soft_modes=7, predicted_isometries=7,
                wall_time_s=0.25, steps=100, tolerance_deg=0.5, passed=True,
                checks={"within_tolerance": True},
                series={"time": np.arange(3.0), "simulated_deg": np.ones((3, 2))})
    base.update(kw)
    return CaseResult(**base)


def test_report_formats(tmp_path):
    rs = [_result(), _result(case="c2", max_error_deg=float("nan"), passed=False,
                             checks={"within_tolerance": False}, error="step 3: NaN")]
    md = to_markdown(rs)
    lines = md.splitlines()
    assert lines[0].startswith("| case | kind | max err")
    assert "| c1 | motion | 0.100 |" in md and "| c2 | motion | - |" in md
    assert "c2: step 3: NaN" in md and "failed checks: within_tolerance" in md
    data = json.loads(to_json(rs))
    keys = {"case", "max_error_deg", "rms_error_deg", "max_strain", "soft_modes",
            "predicted_isometries", "wall_time_s"}
    assert all(keys <= set(d) for d in data)
    assert data[1]["max_error_deg"] is None
    assert "series" not in data[0]
    p = write_report(rs, tmp_path / "out" / "v.json", series=True)
    full = json.loads(p.read_text())
    assert full[0]["series"]["simulated_deg"] == [[1.0, 1.0]] * 3
    assert write_report(rs, tmp_path / "v.md").read_text() == md
    assert not list(tmp_path.glob("**/.*.tmp"))


def test_cli_json_and_list(capsys, tmp_path):
    assert main(["validate", "--list"]) == 0
    out = capsys.readouterr().out
    assert "degree4_flat_b0" in out and "square_twist" in out
    rc = main(["validate", "--case", "modes_degree4_folded", "--json", "-q",
               "-o", str(tmp_path / "r.json")])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert data[0]["case"] == "modes_degree4_folded"
    assert data[0]["soft_modes"] == data[0]["predicted_isometries"] == 7
    assert (tmp_path / "r.json").is_file()


def test_cli_bad_case(capsys):
    assert main(["validate", "--case", "nope", "-q"]) == 2
    assert "unknown case" in capsys.readouterr().err


def test_report_includes_the_extreme_matrix():
    from origami.validate.extreme import ExtremeResult

    r = CaseResult(case="demo", kind="motion", max_error_deg=0.04, passed=True)
    bent = ExtremeResult("soft", "miura_2x2", "faces bend", "bent", None, None, 125.6, 30.0,
                         6.8e-5, 97.8, 4.5, 4000, None, {}, flatness_bound_deg=1.0)
    claimed = ExtremeResult("claimed", "miura_2x2", "faces bend", "bent", 0.5, False, 3.0,
                            1.0, 6.8e-5, 12.0, 4.5, 4000, None, {}, flatness_bound_deg=1.0)
    assert bent.acceptable and not claimed.acceptable
    md = to_markdown([r], extremes=[bent, claimed])
    assert "## Stiff and extreme cases" in md
    row = next(line for line in md.splitlines() if line.startswith("| soft |"))
    assert "| bent |" in row and "97.800" in row and row.rstrip().endswith("| yes |  |")
    assert "| claimed |" in md and "| NO |" in md
    doc = json.loads(to_json([r], extremes=[bent]))
    assert doc["cases"][0]["case"] == "demo"
    assert doc["extremes"][0]["status"] == "bent"
    assert doc["extremes"][0]["flatness_bound_deg"] == 1.0
