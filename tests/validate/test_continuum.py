"""The elastic sheet against continuum mechanics (origami.validate.continuum)."""

from __future__ import annotations

import numpy as np
import pytest

from origami.validate import cases as C
from origami.validate.continuum import (
    CONTINUUM_RTOL,
    bending_moduli,
    plate_strip,
    strip_fold,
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


def test_bending_moduli_structured_mesh_by_hand():
    """Structured strip, curvature along x: every interior hinge across x carries its
    cylinder energy, the half cells at x = 0 and x = L are missing: 1 - 1/nx; turning the
    mesh by 90 degrees swaps the two cylinders (a certificate of the directions)."""
    f = strip_fold(0.1, 0.02, 20, 4)
    x = np.array(f["vertices_coords"])
    r = bending_moduli(x, f["faces_vertices"], f["edges_vertices"])
    assert abs(r["cylinder_x"] - (1 - 1 / 20)) < 1e-6
    turned = bending_moduli(x[:, ::-1] * [1, -1], f["faces_vertices"], f["edges_vertices"])
    assert abs(turned["cylinder_y"] - r["cylinder_x"]) < 1e-6
    assert abs(turned["cylinder_x"] - r["cylinder_y"]) < 1e-6


@pytest.mark.slow
@pytest.mark.parametrize("n", [2, 4, 8])
def test_plate_strip_against_free_edge_plate_theory(n):
    """Simply supported strip (free long edges) under its weight against linear plate
    theory: rigidity D (1 - nu^2) (measured errors +0.4, +4.5, -1.2 % at n = 2, 4, 8);
    against D itself it is 9-15 % soft, the anticlastic curl of the free edges."""
    r = plate_strip(n)
    assert abs(r["error"]) < CONTINUUM_RTOL
    assert r["plate_error"] > 0.05


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="limit of MuJoCo's per-edge (hinge) bending: its "
                   "Poisson coupling is the mesh's (nu_saddle about -0.3 on these refined "
                   "meshes), not the material's, and its cylinder energy varies 0.99-1.09 "
                   "with the mesh without converging; at nu = 0.3 the two (1 - nu^2) agree "
                   "and the strip is within 5 %, at nu = 0 it is 13-15 % soft")
def test_plate_strip_with_zero_poisson_ratio():
    r = plate_strip(4, poisson=0.0)
    assert abs(r["error"]) < CONTINUUM_RTOL
