"""The drive harness: bending blocks computed directly, model tunings actually applied."""

import math

import numpy as np
import pytest

from origami.sim.build import build_model, fold_drive
from origami.sim.scene import load_scene
from origami.validate.cases import run_case
from origami.validate.degree4 import FLAT_SECTORS, degree4_motion
from origami.validate.harness import scene_doc
from origami.validate.miura import miura_motion
from origami.validate.settings import Settings


@pytest.mark.parametrize("layout", ["single", "per_face"])
@pytest.mark.parametrize("which", ["degree4", "miura"])
def test_fold_drive_matches_compiled_models(layout, which):
    """The slow reference: compile the scene with the spring's rest angle set to each
    angle and read MuJoCo's coefficients; the drive, moved there at run time from a model
    compiled at rest angle 0, must write the same coefficients."""
    mo = (degree4_motion("d4", FLAT_SECTORS, 0) if which == "degree4"
          else miura_motion("mi", 2, 2))
    st = Settings(layout=layout)
    k = 2.5e-3

    def build(rest_deg):
        doc = scene_doc(mo, st, springs={e: (k, rest_deg) for e in mo.driven})
        return build_model(load_scene(doc))

    base = build(0.0)
    drive = fold_drive(base, mo.driven)
    adr = 17 * np.asarray(base.edit_adr)[:, None] + np.arange(17)
    for rest_deg in (90.0, 37.0, -120.0):
        ref = build(rest_deg)
        assert np.array_equal(ref.edit_adr, base.edit_adr)
        want = np.asarray(ref.model.flex_bending)[adr]
        drive(base.model, [math.radians(rest_deg)] * len(mo.driven))
        got = np.asarray(base.model.flex_bending)[adr]
        assert np.abs(want).max() > 0
        assert np.allclose(got, want, rtol=1e-10, atol=1e-12 * np.abs(want).max())


def test_edge_solref_override_is_applied():
    """A time constant below 2 dt is applied (MuJoCo's refsafe clamp would raise it to
    2 dt silently): with Euler it diverges as the builder's notes say, while 2 dt gives
    the default's numbers to every digit (the builder's Euler default is 2 dt)."""
    dt = 2e-4
    base = {"integrator": "euler", "timestep": dt, "drive_time": 0.02}
    default = run_case("degree4_flat_b0", settings=base)
    same = run_case("degree4_flat_b0", settings={**base, "edge_solref": (2 * dt, 1.0)})
    short = run_case("degree4_flat_b0", settings={**base, "edge_solref": (0.5 * dt, 1.0)})
    assert default.error is None and same.error is None
    assert same.max_strain == default.max_strain
    assert same.max_error_deg == default.max_error_deg
    assert short.error is not None and short.passed is False
