"""The elastic Kresling comparison: MuJoCo's flex stretch against the bar-and-hinge
plane-stress membrane.

The fast test is a certificate that does not involve the dynamics: MuJoCo's passive forces
(its own C implementation of the flex stretch) at equilibria found by the bar-and-hinge
Newton solver (numpy, the edge form of :mod:`origami.barhinge.membrane`) must balance in x
and y and equal the bar-and-hinge reactions in z.  The bars do not pass it (a check that
can fail).  The slow test runs the validation case (one 600 s servo ramp).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from origami.validate.barhinge_kresling import (
    KRESLING_ELASTIC_TOLERANCES,
    KreslingCase,
    curve_metrics,
    kresling_static_identity,
)


def test_mujoco_flex_stretch_is_the_bar_and_hinge_membrane_at_its_equilibria():
    si = kresling_static_identity(KreslingCase(), states=3)
    assert si["max_reaction_N"] > 1e-3
    assert si["xy_residual_rel"] < KRESLING_ELASTIC_TOLERANCES["static_identity"]
    assert si["z_difference_rel"] < KRESLING_ELASTIC_TOLERANCES["static_identity"]


def test_static_identity_holds_for_another_poisson_ratio_and_fails_for_the_bars(monkeypatch):
    case = dataclasses.replace(KreslingCase(), poisson=0.1, young=5e3)
    si = kresling_static_identity(case, states=2)
    assert max(si["xy_residual_rel"], si["z_difference_rel"]) < 1e-9
    # the same check with the bar-and-hinge bars instead of the membrane: far off
    real = KreslingCase.barhinge
    monkeypatch.setattr(KreslingCase, "barhinge", lambda self, law="cst": real(self, "bars"))
    bad = kresling_static_identity(case, states=2)
    assert bad["xy_residual_rel"] > 0.1 or bad["z_difference_rel"] > 0.1, bad


def test_curve_metrics_on_a_hand_curve():
    """F(u) = sin(pi u / a) on u from 0 to -1.5 a: push -1 at u = -a/2, zero crossing at
    u = -a, barrier int_0^-a F du = [-(a/pi) cos(pi u/a)]_0^-a = 2a/pi."""
    a = 0.2
    u = np.linspace(0.0, -1.5 * a, 3001)
    f = np.sin(np.pi * u / a)  # negative on (-a, 0): the cell pushes back
    m = curve_metrics(u, f)
    np.testing.assert_allclose(m["push_N"], -1.0, atol=1e-6)
    np.testing.assert_allclose(m["pull_N"], 1.0, atol=1e-6)
    np.testing.assert_allclose(m["unstable_u_m"], -a, atol=1e-9)
    np.testing.assert_allclose(m["barrier_J"], 2 * a / np.pi, rtol=1e-6)
    assert curve_metrics(u, -np.abs(f) - 1)["unstable_u_m"] is None


@pytest.mark.slow  # one 600 s servo ramp of the MuJoCo sheet (~25 s of CPU quiet)
def test_kresling_elastic_case_passes_and_reports_the_bars():
    from origami.validate.cases import run_case

    r = run_case("barhinge_kresling_elastic")
    assert r.passed, {k: v for k, v in r.checks.items() if not v}
    rows = {row["quantity"]: row for row in r.extra["rows"]}
    cst = rows["barrier energy (bar-and-hinge: cst)"]
    bars = rows["barrier energy (bar-and-hinge: bars)"]
    assert abs(cst["err_mujoco"]) < 0.25  # MuJoCo vs the static membrane path
    assert bars["barhinge"] < cst["barhinge"] / 8  # the truss is far softer
