"""The elastic sheet against continuum mechanics (origami.validate.continuum)."""

from __future__ import annotations

import pytest

from origami.sim.plate_bending import PlateBendingWarning, plate_bending_error
from origami.validate import cases as C
from origami.validate.continuum import (
    CONTINUUM_RTOL,
    plate_cylinder,
    plate_strip,
    strip_stretch,
)


@pytest.mark.parametrize("n", [2, 4])
def test_uniaxial_stretch_gives_young_and_poisson(n):
    """Linear triangles represent a uniform strain exactly (the patch test), so every mesh
    gives E and nu to the geometric nonlinearity of the strain (~1e-4)."""
    r = strip_stretch(n)
    assert abs(r["young_error"]) < 1e-3
    assert abs(r["poisson_error"]) < 1e-3


def test_stretch_with_another_poisson_ratio():
    """(nu = 0.45 is beyond the hinge sheet's bending range: the build warns, naming it.)"""
    with pytest.warns(PlateBendingWarning, match="material.poisson 0.45"):
        r = strip_stretch(3, poisson=0.45, young=2e7)
    assert abs(r["young_error"]) < 1e-3 and abs(r["poisson_error"]) < 1e-3


def test_continuum_family_registered_with_convergence_table():
    assert {"continuum_strip_stretch", "continuum_plate_strip"} <= set(C.CASES)
    r = C.run_case("continuum_strip_stretch")
    rows = r.extra["convergence"]
    assert [row["n"] for row in rows] == [2, 4, 8]
    assert rows[0]["vertices"] < rows[1]["vertices"] < rows[2]["vertices"]
    assert r.passed and max(abs(e) for e in r.extra["errors"]["young_error"]) < 1e-3
    from origami.validate.report import to_markdown
    assert "n=8 (153 vertices)" in to_markdown([r])


@pytest.mark.parametrize("mesh", ["lattice", "refined"])
@pytest.mark.parametrize("case", [plate_strip, plate_cylinder])
def test_linear_hinge_solve_is_mujocos_static_equilibrium(mesh, case):
    """The fast path (linearised hinge energy, sparse solve) against MuJoCo's passive
    forces brought to equilibrium (finite-difference Newton): the same deflection to the
    geometric nonlinearity and the membrane coupling (measured below 2e-4 relative)."""
    a = case(2, mesh=mesh)
    b = case(2, mesh=mesh, linear=True)
    assert a["vertices"] == b["vertices"]
    assert abs(a["error"] - b["error"]) < 2e-3 * (1 + abs(a["error"]))
    assert abs(a["max_deflection"] / b["max_deflection"] - 1) < 2e-3


@pytest.mark.slow
@pytest.mark.parametrize("n", [2, 4, 8])
def test_plate_strip_against_free_edge_plate_theory(n):
    """Simply supported strip (free long edges, the package's refined mesh) under its
    weight against linear plate theory: rigidity D (1 - nu^2) at nu = 0.3 (measured -0.9,
    +3.2, -2.4 % at n = 2, 4, 8); against D itself it is 8-14 % soft, the anticlastic curl
    of the free edges."""
    r = plate_strip(n)
    assert abs(r["error"]) < CONTINUUM_RTOL
    assert r["plate_error"] > 0.05


@pytest.mark.slow
@pytest.mark.parametrize("nu", [0.0, 0.3, 0.45])
def test_lattice_strip_converges_to_the_minus_one_third_plate(nu):
    """Equilateral-lattice strips (linear hinge solve, n = 8 ... 32 rows): both strip
    references converge to the error the derivation predicts for a nu = -1/3 sheet with
    the balanced rigidity (plate_bending_error): +6.1/-5.7 % at nu = 0, +1.2/-1.2 % at
    0.3, -5.3/+5.6 % at 0.45 (deflection errors).  Measured at n = 32: free +5.3, +0.5,
    -6.0 %; cylinder -5.9, -1.4, +5.3 %."""
    e = plate_bending_error(nu)
    want_free, want_cyl = 1 / (1 + e["free_strip"]) - 1, 1 / (1 + e["cylinder"]) - 1
    free = [plate_strip(n, poisson=nu, mesh="lattice", linear=True)["error"]
            for n in (8, 16, 32)]
    cyl = [plate_cylinder(n, poisson=nu, mesh="lattice", linear=True)["error"]
           for n in (8, 16, 32)]
    assert abs(free[-1] - want_free) < 0.012
    assert abs(cyl[-1] - want_cyl) < 0.004
    assert abs(cyl[-1] - want_cyl) < abs(cyl[0] - want_cyl) + 1e-3


@pytest.mark.slow
def test_plate_case_within_five_percent_at_nu_03():
    r = C.run_case("continuum_plate_strip")
    assert r.passed
    rows = r.extra["convergence"]
    assert abs(rows[-1]["error"]) < CONTINUUM_RTOL
    assert abs(rows[-1]["cylinder_error"]) < CONTINUUM_RTOL
    assert {row["poisson"] for row in r.extra["poisson_table"]} == {0.0, 0.3, 0.45}


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="a hinge sheet is a nu = -1/3 plate (docs/science.md, "
                   "'Plate bending of the flex'): at nu = 0 the balanced rigidity leaves the "
                   "free-edge strip +6.1 % soft and cylindrical bending 5.7 % stiff, and the "
                   "refined mesh adds +-4 %; no per-edge coefficients reach nu = 0")
def test_plate_strip_with_zero_poisson_ratio():
    r = plate_strip(4, poisson=0.0)
    assert abs(r["error"]) < CONTINUUM_RTOL
