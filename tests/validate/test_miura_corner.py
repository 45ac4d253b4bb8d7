"""The corner-driven Miura cases' prediction (origami.validate.miura), checked without
simulating: against the closed-form Miura family, also just below the start angle."""

from __future__ import annotations

import math

import numpy as np

from origami.kinematics.miura import miura_edge_fold_angles, miura_theta
from origami.validate.miura import BACK_FRACTION, miura_corner_motion


def _closed_form(mo, alpha, zigzag):
    th = float(miura_theta(alpha, zigzag=abs(zigzag)))
    return miura_edge_fold_angles(mo.cp, alpha, th)[list(mo.compared)]


def test_corner_prediction_covers_the_drives_recoil():
    """The first samples of a corner drive can lie just below the start angle (the driven
    fold recoils as the ramp starts: 1e-4 degree on 20 x 20, which once left a whole sample
    uncompared); the rigid path covers them, and equals the closed-form Miura state there
    and far along the path (rigid_fold_path against miura_edge_fold_angles)."""
    alpha = math.radians(60.0)
    mo = miura_corner_motion("t", 3, 3)
    start = float(mo.schedule(0.0)[0])
    sign = math.copysign(1.0, start)
    drv = np.array([start, start - sign * math.radians(1e-4),
                    0.75 * start, sign * math.radians(100.0)])
    pred = mo.predict(drv[:, None])
    assert np.isfinite(pred).all()
    for z, p in zip(drv, pred, strict=True):
        assert np.abs(p - _closed_form(mo, alpha, z)).max() < 1e-6
    # outside the path (flatter than its back end) nothing is predicted, never extrapolated
    flatter = start * BACK_FRACTION * 0.5
    assert not np.isfinite(mo.predict(np.array([[flatter]]))).any()
