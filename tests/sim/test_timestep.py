"""Derived solver options: edge time constants per integrator, explicit-integrator steps,
the refused implicit integrators, refined meshes, face rigidity, the step-count refusal."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest
from sim_scenes import D4, degree4, miura, refined_crease, spring_miura_doc

from origami.errors import SceneError
from origami.sim.bending import fold_stiffness
from origami.sim.build import build_model
from origami.sim.run import Simulation, simulate
from origami.sim.scene import DEFAULT_FACE_RIGIDITY, MaterialSpec, load_scene
from origami.sim.sheet import moving_vertices
from origami.sim.timestep import EDGE_TIMECONST, derive_options, stiffness_omega


@pytest.mark.parametrize("integrator", ["discrete", "euler", "rk4"])
def test_edge_time_constant_per_integrator(integrator):
    sc = degree4(integrator=integrator, timestep=1e-3)
    b = build_model(sc)
    tau = EDGE_TIMECONST[integrator] * 1e-3
    np.testing.assert_allclose(b.model.eq_solref[:, 0], tau, rtol=1e-12)
    refsafe_off = bool(b.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_REFSAFE)
    assert refsafe_off == (integrator == "discrete")
    assert b.model.opt.integrator == {"discrete": mujoco.mjtIntegrator.mjINT_DISCRETE,
                                      "euler": mujoco.mjtIntegrator.mjINT_EULER,
                                      "rk4": mujoco.mjtIntegrator.mjINT_RK4}[integrator]


@pytest.mark.parametrize("dt", [1e-4, 1e-3, 2e-3])
def test_euler_is_stable_with_its_default_time_constant(dt):
    """With tau = dt / 2 Euler diverged within a few steps at every dt; 2 dt runs."""
    res = simulate(degree4(integrator="euler", timestep=dt, duration=0.2))
    assert np.isfinite(res["fold_angles"]).all()
    assert res.summary["max_edge_strain"] < 0.02


def test_euler_with_the_discrete_time_constant_diverges():
    """The reason for the per-integrator rule (guards against unifying it back)."""
    sim = Simulation(degree4(integrator="euler", timestep=1e-3, duration=0.2))
    sim.model.eq_solref[:, 0] = 0.5e-3
    sim.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_REFSAFE)
    sim.reset()
    sim.step(100, check=False)
    p = sim.vertex_positions()
    assert not np.isfinite(p).all() or np.abs(p).max() > 1.0 or any(
        w.number for w in sim.data.warning)


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_explicit_integrators_get_a_stable_derived_step(integrator):
    """Stiff faces (rigidity 1000): the derived step resolves face bending and runs."""
    sc = miura(integrator=integrator)
    o = derive_options(sc)
    assert o["reason"].startswith("explicit stability")
    assert o["timestep"] < derive_options(miura())["timestep"]
    res = simulate(sc)
    assert np.isfinite(res["fold_angles"]).all()
    assert res.summary["max_edge_strain"] < 5e-3


def test_explicit_step_bound_is_an_upper_bound_on_the_bending_frequency():
    """The Gershgorin bound is >= the largest eigenfrequency of M^-1 K (finite differences
    of MuJoCo's own passive forces)."""
    sc = miura().replace(gravity=(0.0, 0.0, 0.0))
    b = build_model(sc)
    w = _passive_frequency(b.model, 1e-7)
    moving = moving_vertices(sc, sc.pattern.num_vertices)
    bound = stiffness_omega(sc, b.mesh, b.masses, moving, fold_stiffness(sc, b.mesh))
    assert w <= bound * 1.001
    assert w > 0.1 * bound  # and not wildly loose


def _passive_frequency(m, h: float) -> float:
    """Largest angular frequency of M^-1 K, K by forward differences (step ``h``) of MuJoCo's
    passive forces at ``qpos0``; slide joints, so M is diagonal."""
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    f0 = d.qfrc_passive.copy()
    k = np.zeros((m.nv, m.nv))
    for j in range(m.nv):
        d.qpos[:] = m.qpos0
        d.qpos[j] += h
        mujoco.mj_forward(m, d)
        k[:, j] = -(d.qfrc_passive - f0) / h
    mass = m.body_mass[m.dof_bodyid]
    return math.sqrt(np.linalg.eigvalsh(0.5 * (k + k.T) / np.sqrt(np.outer(mass, mass))).max())


@pytest.mark.parametrize("name", ["implicit", "implicitfast", "IMPLICIT"])
def test_implicit_integrators_are_refused_truthfully(name):
    with pytest.raises(SceneError, match="rejected by MuJoCo 4 at run time"):
        load_scene({"version": 1, "pattern": D4, "sim": {"integrator": name}})


def test_mujoco_really_rejects_implicit_with_face_bending():
    """What the refusal states: MuJoCo 4 stops implicit runs of flex elasticity."""
    b = build_model(miura())
    assert np.abs(b.model.flex_bending).max() > 0
    b.model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    d = mujoco.MjData(b.model)
    with pytest.raises(Exception, match="no longer integrated implicitly"):
        mujoco.mj_step(b.model, d)


def test_refined_timestep_is_that_of_the_coarse_mesh():
    """Refinement changes neither the fold stiffness nor the faces' inertia: the derived
    fold-spring rate is the coarse mesh's (the old per-flap rule on the refined mesh gave a
    much faster rate from the light refinement vertices next to the fold), which bounds the
    rate the refined sheet really swings at."""
    coarse, fine = refined_crease(), refined_crease(1e-4)
    oc, of = derive_options(coarse), derive_options(fine)
    assert of["omega"] == oc["omega"] > 0 and of["timestep"] == oc["timestep"]
    b = build_model(fine)
    assert b.mesh.pattern.num_vertices > 20
    # what the rule would give on the refined mesh itself (the old behaviour)
    x, ev = b.mesh.pattern.vertices_coords, b.mesh.pattern.edges_vertices
    w_fine = 0.0
    for i, e in enumerate(b.fold_edges):
        for t in b.mesh.pairs[e]:
            opp = [v for v in b.mesh.triangles[t] if v not in ev[e]][0]
            h = np.linalg.norm(np.cross(x[ev[e, 1]] - x[ev[e, 0]], x[opp] - x[ev[e, 0]]))
            h /= np.linalg.norm(x[ev[e, 1]] - x[ev[e, 0]])
            w_fine = max(w_fine, math.sqrt(b.fold_k[i] / (b.masses[opp] * h**2)))
    assert w_fine > 3 * of["omega"]
    res = simulate(fine.replace(sim={"timestep": 2.5e-4}))
    t, fa = res["time"], res["fold_angles"].mean(axis=1)
    down = t[1:][(fa[:-1] > 0) & (fa[1:] <= 0)]
    assert len(down) >= 2
    omega = 2 * math.pi / np.mean(np.diff(down))
    # the refined sheet swings as a rigid plate of mass M about its side: I = M a^2 / 3
    mat = fine.material
    plate = mat.density * mat.thickness * 0.05 * 0.05 * 0.05**2 / 3
    assert omega == pytest.approx(math.sqrt(2e-3 / plate), rel=0.05)
    assert of["omega"] >= omega  # and the derived step resolves it


def test_default_face_rigidity_is_near_rigid():
    assert MaterialSpec().face_rigidity == DEFAULT_FACE_RIGIDITY == 100.0
    sc = load_scene({"version": 1, "pattern": D4})
    assert sc.material.face_rigidity == 100.0
    # near-rigid at no cost in the derived step of the default integrator
    soft = miura(face_rigidity=1.0).replace(material={"face_rigidity": 1.0})
    assert derive_options(miura(face_rigidity=DEFAULT_FACE_RIGIDITY))["timestep"] == (
        derive_options(soft)["timestep"])
    res = simulate(miura(face_rigidity=DEFAULT_FACE_RIGIDITY, duration=0.1))
    assert res.summary["max_face_flatness_deg"] < 0.5


def _landing_miura(m=4, dt=None):
    sim = {"duration": 0.3, "record": ["fold_angles"]}
    if dt is not None:
        sim["timestep"] = dt
    return load_scene(spring_miura_doc(m, ground=True, sim=sim))


def test_derived_fold_spring_step_has_the_measured_stability_margin():
    """The stable-dt table's evidence: the fold-spring rule (omega dt = 0.05) is accuracy,
    not stability -- a folded Miura with springs resting at its start, landing on the
    ground, runs stable at 100x the fold rule's step (omega dt = 5); such a sheet holding
    its shape therefore derives its step without it (``tests/sim/test_stable_dt.py``), and
    at that step its fold angles stay on the rigid Miura."""
    from origami.kinematics.miura import miura_edge_fold_angles
    from origami.pattern import library

    sc = _landing_miura()
    o = derive_options(sc)
    assert o.reason in ("discrete cap 10 ms", "edge sag under the weight", "duration / 50")
    fold_rule = 0.05 / o.omega
    assert o.timestep > 2 * fold_rule
    for dt, dur in ((o.timestep, 0.3), (100 * fold_rule, 2.0)):
        res = simulate(sc.replace(sim={"timestep": dt, "duration": dur}))  # raises if unstable
        assert np.isfinite(res["fold_angles"]).all()
    res = simulate(sc)
    b = build_model(sc)
    flat = library.miura_ori(4, 4, a=0.05, b=0.05, sector_angle=60.0, folded=False)
    src = b.mesh.source_edge[b.fold_edges]
    got = res["fold_angles"][-1]
    ths = np.linspace(0.3, 1.3, 2001)
    errs = [np.abs(miura_edge_fold_angles(flat, math.radians(60), t)[src] - got).max()
            for t in ths]
    assert math.degrees(min(errs)) < 0.05


def test_a_step_needing_more_than_1e8_steps_is_refused_naming_the_parameter():
    sc = degree4(duration=1.0)
    stiff = sc.replace(actuators=(dataclasses.replace(sc.actuators[0], kp=1e15),))
    with pytest.raises(SceneError, match=r"actuators\[0\]\.kp: the step .* needs .* steps "
                                         r"for sim.duration 1 s, more than 1e\+08; lower "
                                         r"actuators\[0\]\.kp"):
        derive_options(stiff)
    with pytest.raises(SceneError, match=r"sim.timestep: .*raise sim.timestep"):
        derive_options(sc.replace(sim={"timestep": 1e-9}))
    assert derive_options(sc.replace(sim={"timestep": 1e-8})).timestep == 1e-8  # 1e8 steps


def _elastic_strip(integrator="euler", young=1e6, timestep=None, duration=0.02):
    from origami.validate.continuum import strip_fold

    fold = strip_fold(0.1, 0.04, 10, 4)
    x = np.array(fold["vertices_coords"])
    left = [int(v) for v in np.flatnonzero(np.isclose(x[:, 0], 0.0, atol=1e-12))]
    sim = {"duration": duration, "integrator": integrator}
    if timestep is not None:
        sim["timestep"] = timestep
    return load_scene({"version": 1, "pattern": {"fold": fold},
                       "material": {"young": young, "thickness": 3e-4, "density": 800,
                                    "face_rigidity": 1.0, "in_plane": "elastic"},
                       "joints": [{"vertices": left, "type": "pinned"}], "sim": sim})


def test_membrane_bound_is_an_upper_bound_on_the_stretching_frequency():
    """The Gershgorin bound of the elastic sheet's stretching is >= the largest
    eigenfrequency of M^-1 K, K by finite differences of MuJoCo's own passive forces (the
    strip's face bending, E t^3 / 12, is negligible against its stretching, E t)."""
    from origami.sim.timestep import membrane_omega

    sc = _elastic_strip()
    sc = sc.replace(gravity=(0.0, 0.0, 0.0))
    b = build_model(sc)
    w = _passive_frequency(b.model, 1e-9)
    moving = moving_vertices(sc, sc.pattern.num_vertices)
    bound = membrane_omega(sc, b.mesh, b.masses, moving)
    assert w <= bound * 1.001
    assert w > 0.1 * bound  # and not wildly loose


def test_explicit_elastic_sheet_gets_a_stable_derived_step():
    """Measured (benchmarks/out/bench_elastic_dt.json): euler at E = 1 MPa is stable at
    0.2 ms and not at 0.5 ms; the derived step (1 ms before the membrane bound) must lie
    below the stable one and the run stay finite."""
    sc = _elastic_strip()
    o = derive_options(sc)
    assert o.reason == "explicit stability (elastic stretching)" and o.key == "material.young"
    assert o.timestep <= 2e-4
    sim = Simulation(sc)
    sim.step(int(round(0.02 / o.timestep)))
    assert np.isfinite(sim.data.qpos).all()
    assert np.abs(sim.data.qvel).max() < 10.0
