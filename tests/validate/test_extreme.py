"""Stiff and extreme cases: stable within the stated error, or a clear SimulationError.

Never NaN, Inf or an unexplained exception.  Stated bounds (see
:mod:`origami.validate.extreme`): 0.5 degree where the theory applies, 1 degree within 10
degrees of the flat-folded state, 2 degrees for the 175-degree sliver, none where rigid
faces cannot be expected (faces bending, a 178-degree sliver, coarse steps).
"""

import math

import numpy as np
import pytest

from origami.validate.extreme import EXTREMES, run_extreme, stability_sweep

MUST_REFUSE = {"stiff_springs_2ms", "timestep_0.1"}
FAST = [n for n, x in EXTREMES.items() if not x.slow]


@pytest.mark.parametrize("name", FAST)
def test_extreme_stable_or_refused(name):
    r = run_extreme(name)
    assert r.status in ("stable", "bent", "refused"), r.error
    assert r.acceptable
    if r.status == "bent":
        # faces bent beyond the stated flatness bound: only where no accuracy is claimed,
        # and never reported as within an error bound
        assert r.bound_deg is None and r.within_bound is None
        assert r.max_flatness_deg > r.flatness_bound_deg
    elif r.status == "refused":
        assert name in MUST_REFUSE or r.bound_deg is None, r.error
        # the package's message: step, time and a remedy
        assert r.error.startswith("step ") and " t=" in r.error
        assert "reduce sim.timestep" in r.error
    else:
        assert name not in MUST_REFUSE
        assert r.max_flatness_deg <= r.flatness_bound_deg
        for v in (r.max_strain, r.max_flatness_deg):
            assert v is not None and math.isfinite(v)
        series = r.result.series
        assert all(np.isfinite(np.asarray(a, dtype=float)).all() for a in series.values())
        if r.bound_deg is not None:
            assert r.within_bound, (r.max_error_deg, r.bound_deg)


def test_faces_that_bend_are_visible():
    """Where no accuracy is claimed because faces bend, the face flatness says so."""
    soft = run_extreme("young_1e03")
    stiff = run_extreme("young_1e12")
    assert soft.status == "bent" and stiff.status == "stable"
    assert not soft.within_bound and stiff.within_bound is True
    assert soft.max_flatness_deg > 10.0 > 0.01 > stiff.max_flatness_deg
    assert soft.max_error_deg > 10.0 and stiff.max_error_deg < 0.05


def test_near_flat_switches_to_a_rigid_branch():
    r = run_extreme("near_flat")
    assert r.status == "stable" and r.within_bound
    e = r.result.extra
    # within the sheet's compliance the two branches are indistinguishable near flat: the
    # sheet may leave the prescribed branch, but stays on a rigid one
    assert e["error_prescribed_branch_deg"] >= r.max_error_deg


def test_sweep_reports_every_run():
    rows = stability_sweep("degree4_flat_b0", timesteps=(1e-3, 0.1), integrators=("discrete",))
    assert [r["status"] for r in rows] == ["stable", "refused"]
    assert rows[0]["accurate"] and rows[0]["max_error_deg"] < 0.5
    assert "exceeds sim.max_strain" in rows[1]["error"] or "warned" in rows[1]["error"]


def test_euler_gets_a_stable_constraint_time_constant():
    """Euler with the builder's edge solref runs (2 dt for explicit integrators).

    The builder once used the ``discrete`` integrator's 0.5 dt for every integrator, and
    Euler diverged within a few steps at every timestep; the integrator-aware default
    (``origami.sim.build.EDGE_TIMECONST``) must keep it stable, with and without an explicit
    2 dt override giving the same verdict.
    """
    default = stability_sweep("degree4_flat_b0", timesteps=(1e-4,), integrators=("euler",),
                              settings={"drive_time": 0.05})[0]
    explicit = stability_sweep("degree4_flat_b0", timesteps=(1e-4,), integrators=("euler",),
                               settings={"drive_time": 0.05, "edge_solref": (2e-4, 1.0)})[0]
    assert default["status"] == "stable", default
    assert explicit["status"] == "stable", explicit


def test_euler_solref_override_is_applied():
    """An edge time constant below 2 dt reaches the model (``refsafe`` disabled for it).

    Before the fix MuJoCo raised the 0.5 dt override to 2 dt and the two euler variants of
    ``bench_extreme.py`` agreed to every digit; applied, 0.5 dt is beyond explicit Euler's
    limit and the run is refused where the 2 dt default is stable.
    """
    st = {"drive_time": 0.05}
    default = stability_sweep("degree4_flat_b0", timesteps=(1e-4,), integrators=("euler",),
                              settings=st)[0]
    override = stability_sweep("degree4_flat_b0", timesteps=(1e-4,), integrators=("euler",),
                               settings={**st, "edge_solref": (0.5e-4, 1.0)})[0]
    assert default["status"] == "stable", default
    assert override["status"] == "refused", override
    assert override["steps"] < default["steps"]


def test_tune_model_writes_the_override_and_lifts_refsafe():
    import mujoco

    from origami.sim.build import build_model
    from origami.sim.scene import load_scene
    from origami.validate.cases import CASES
    from origami.validate.harness import tune_model
    from origami.validate.settings import as_settings

    assert "degree4_flat_b0" in CASES
    doc = {"version": 1, "pattern": {"library": "degree4_vertex"},
           "sim": {"integrator": "euler", "timestep": 1e-4}}
    m = build_model(load_scene(doc)).model
    flex = m.eq_type == int(mujoco.mjtEq.mjEQ_FLEX)
    assert flex.any()
    np.testing.assert_allclose(m.eq_solref[flex][:, 0], 2e-4, rtol=1e-12)  # builder: 2 dt
    assert not int(m.opt.disableflags) & int(mujoco.mjtDisableBit.mjDSBL_REFSAFE)
    tune_model(m, as_settings({"edge_solref": (0.5e-4, 1.0)}))
    np.testing.assert_allclose(m.eq_solref[flex], [[0.5e-4, 1.0]] * int(flex.sum()),
                               rtol=1e-12)
    assert int(m.opt.disableflags) & int(mujoco.mjtDisableBit.mjDSBL_REFSAFE)
