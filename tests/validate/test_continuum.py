"""The elastic sheet against continuum mechanics (origami.validate.continuum)."""

from __future__ import annotations

import pytest

from origami.validate.continuum import plate_strip, strip_stretch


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


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured: the discrete hinge bending on these "
                   "refined unstructured meshes is 9-15 % softer than D (errors +10.3 %, "
                   "+14.8 %, +8.6 % at n = 2, 4, 8; +14.8 % also with nu = 0, so not the "
                   "anticlastic effect); the 5 % target of issue 11 is not met")
@pytest.mark.parametrize("n", [2, 4, 8])
def test_plate_strip_bending_rigidity(n):
    """Simply supported strip under its own weight vs cylindrical bending with D."""
    r = plate_strip(n)
    assert abs(r["error"]) < 0.05
