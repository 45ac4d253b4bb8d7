"""The bar-and-hinge comparison as a validation family: registered, tiered, checks live."""

from __future__ import annotations

import pytest

from origami.validate import barhinge_compare
from origami.validate.cases import CASES, FAMILIES, fast_cases, run_case, standard_cases


def test_family_is_registered_with_honest_tiers():
    assert "barhinge_compare" in FAMILIES
    assert CASES["barhinge_kresling"].tier == "fast"  # no MuJoCo, a few seconds
    for name in ("barhinge_miura_30", "barhinge_miura_50",
                 "barhinge_kresling_elastic"):  # one MuJoCo run each
        assert CASES[name].tier == "standard" and name in standard_cases()
        assert name not in fast_cases()
    assert all(c.family == "barhinge_compare" and c.kind == "mechanics"
               for c in barhinge_compare.cases())


def test_kresling_case_passes_and_its_checks_can_fail(monkeypatch):
    r = run_case("barhinge_kresling")
    assert r.passed and len(r.checks) == 4 and all(r.checks.values())
    rows = r.extra["rows"]
    assert all(row["mujoco"] is None and "barhinge_kresling_elastic" in row["reason"]
               for row in rows)
    assert "barhinge_kresling_elastic" in r.extra["mujoco"]
    assert "mujoco n/a" in r.extra["summary"] and "pending" not in r.extra["summary"]
    assert max(abs(row["err_barhinge"]) for row in rows) < barhinge_compare.KRESLING_TOLERANCE
    # the same run against a bound below its own error fails
    worst = max(abs(row["err_barhinge"]) for row in rows)
    monkeypatch.setattr(barhinge_compare, "KRESLING_TOLERANCE", worst / 2)
    bad = run_case("barhinge_kresling")
    assert bad.passed is False and not all(bad.checks.values())
    assert r.to_dict()["extra"]["rows"][0]["quantity"] == "barrier energy"


@pytest.mark.slow
def test_miura_case_applies_material_settings_and_passes():
    r = run_case("barhinge_miura_50", settings={"face_rigidity": 1000.0})
    assert r.passed, {k: v for k, v in r.checks.items() if not v}
    assert r.settings["face_rigidity"] == 1000.0 and r.extra["settings_not_applied"] == []
    secant, tangent, force, stiff, unloaded = r.extra["rows"]
    assert secant["quantity"].startswith("poisson") and force["unit"] == "N"
    assert r.extra["quasi_static"]["ok"]
