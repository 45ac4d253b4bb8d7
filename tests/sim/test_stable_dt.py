"""The derived step of a sheet holding its shape, re-derived from the stable-dt evidence.

``benchmarks/bench_timestep.py`` (section ``models``) measures the largest stable step of
the ``discrete`` integrator on folded Miura sheets of 100..5041 vertices; these tests redo
that measurement on small sheets at the step the package now derives: the step is inside the
measured stable range (stable at it and at 2 x it), the fold angles stay on the rigid
Miura (an independent reference: ``miura_edge_fold_angles`` at the best-fitting folding
parameter), and the edge strain the weight causes is below the sag rule's prediction
(``SAG_COEFF`` is an upper bound, not a fit to this run).  Scenes that must resolve their
springs (driven or prestressed springs, the validation drives, explicit integrators, the
elastic sheet, free objects) keep the old rules.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from sim_scenes import spring_miura_doc

from origami.sim.bending import fold_stiffness
from origami.sim.build import build_model
from origami.sim.run import Simulation
from origami.sim.scene import load_scene
from origami.sim.sheet import scene_mesh
from origami.sim.timestep import (
    ACCURACY_CAP,
    CONTACT_TIMECONST,
    DISCRETE_CAP,
    EDGE_DMAX,
    EDGE_DMIN_MAX,
    FOLD_RAD_PER_STEP,
    SAG_COEFF,
    SAG_IMPEDANCE_COEFF,
    SAG_STRAIN,
    derive_options,
    holding_edge_solimp,
    resting_springs,
)


def _miura_doc(m: int, *, ground: bool = True, duration: float = 1.0) -> dict:
    return spring_miura_doc(m, ground=ground, sim={"duration": duration,
                                                   "record": ["positions"]})


def _rigid_error_deg(built, m: int, got: np.ndarray) -> float:
    from origami.kinematics.miura import miura_edge_fold_angles
    from origami.pattern import library

    a = 0.2 / m
    flat = library.miura_ori(m, m, a=a, b=a, sector_angle=60.0, folded=False)
    src = built.mesh.source_edge[built.fold_edges]

    def pred(th):
        return miura_edge_fold_angles(flat, math.radians(60.0), th)[src]

    res = minimize_scalar(lambda th: float(np.mean((pred(th) - got) ** 2)),
                          bounds=(1e-3, math.pi / 2 - 1e-3), method="bounded",
                          options={"xatol": 1e-10})
    return float(np.degrees(np.abs(pred(res.x) - got).max()))


def _land(doc: dict, dt: float, m: int, edge_solimp=None) -> tuple:
    """Run ``doc`` at ``dt`` from 2 mm above the ground; (fold error deg, largest edge
    strain during the run, largest edge strain at rest at the end, sink into the ground m).
    ``edge_solimp`` replaces the edge constraints' ``solimp`` in the compiled model."""
    d = {**doc, "sim": {**doc["sim"], "timestep": dt}}
    b = build_model(load_scene(d))
    if edge_solimp is not None:
        b.model.eq_solimp[:] = edge_solimp
    sim = Simulation(b)
    zmin = float(b.start[:, 2].min())
    for dofs in b.vertex_qpos:
        for adr, ax in dofs:
            sim.data.qpos[adr] = (0.002 - zmin) * ax[2]
    strain = 0.0
    n = int(round(d["sim"]["duration"] / dt))
    for _ in range(0, n, 5):
        sim.step(5)  # raises SimulationError when unstable (NaN, warnings, tearing)
        strain = max(strain, float(np.abs(sim.edge_strain()).max()))
    end = float(np.abs(sim.edge_strain()).max())
    sink = -float(sim.vertex_positions()[:, 2].min())
    return _rigid_error_deg(b, m, sim.fold_angles()), strain, end, sink


@pytest.mark.parametrize("m", [9, 20, 31])
def test_holding_sheet_on_the_ground_at_the_derived_step(m):
    """100, 441 and 1024 vertices, 2.5 s: the derived step (the 50 ms cap) is stable, keeps
    the fold angles within 0.1 degree of the rigid Miura (measured 0.03-0.04), the sink
    into the ground as at 1 ms (0.375 mm: MuJoCo's contact at its default time constant),
    and the strain at rest (after landing from 2 mm) below the sag rule's
    ``SAG_COEFF g dt^2 / l`` and ``SAG_STRAIN``; 2 x the step is still stable."""
    doc = _miura_doc(m, duration=2.5)
    sc = load_scene(doc)
    o = derive_options(sc)
    mesh = scene_mesh(sc)
    x, ev = mesh.pattern.vertices_coords, mesh.pattern.edges_vertices
    l_min = float(np.linalg.norm(x[ev[:, 1]] - x[ev[:, 0]], axis=1).min())
    sag = math.sqrt(SAG_STRAIN * l_min / (SAG_COEFF * 9.81))
    assert o.timestep <= min(DISCRETE_CAP, sag) * (1 + 1e-12)
    assert o.timestep >= 0.4 * min(DISCRETE_CAP, sag)  # 1-2-5 rounding at most
    assert o.reason in ("discrete cap 50 ms", "edge sag under the weight")
    assert o.omega * o.timestep > 10 * FOLD_RAD_PER_STEP["discrete"]  # flap mode unresolved
    d = o.edge_solimp[0]
    q = SAG_STRAIN * l_min / (SAG_IMPEDANCE_COEFF * 9.81 * o.timestep**2)
    assert o.edge_solimp == pytest.approx(
        (min(EDGE_DMIN_MAX, max(0.9, 1 / (1 + q))), EDGE_DMAX, SAG_STRAIN * l_min, 0.5, 2.0),
        rel=1e-12)
    if o.reason == "edge sag under the weight":
        assert d == EDGE_DMIN_MAX  # the sag step is where the hardest edges meet the budget
    err, peak, end, sink = _land(doc, o.timestep, m)
    assert err < 0.1
    assert sink < 0.45e-3
    # the sag law's bound at this impedance (SAG_COEFF at the hardest), and the budget
    bound = SAG_IMPEDANCE_COEFF * (1 - d) / d * 9.81 * o.timestep**2 / l_min
    assert end <= min(bound, SAG_STRAIN)
    _land({**doc, "sim": {**doc["sim"], "duration": 1.0}}, 2 * o.timestep, m)


@pytest.mark.parametrize("m, duration", [(9, 0.5), (31, 1.0)])
def test_derived_edge_impedance_holds_the_sag_budget_at_shorter_steps(m, duration):
    """A short run is held to ``duration / 50`` (10 / 20 ms): the edges' ``d_min`` is the
    softest meeting the sag budget, ``(1 - d) / d = SAG_STRAIN l / (C g dt^2)``; the strain
    at rest stays below ``SAG_STRAIN`` and the fold angles on the rigid Miura."""
    doc = _miura_doc(m, duration=duration)
    sc = load_scene(doc)
    o = derive_options(sc)
    assert o.reason == "duration / 50"
    l_min = float(o.edge_solimp[2]) / SAG_STRAIN
    q = SAG_STRAIN * l_min / (SAG_IMPEDANCE_COEFF * 9.81 * o.timestep**2)
    d = o.edge_solimp[0]
    assert 0.9 <= d < EDGE_DMIN_MAX
    assert d == pytest.approx(max(0.9, 1 / (1 + q)), rel=1e-12)
    err, peak, end, sink = _land(doc, o.timestep, m)
    assert err < 0.1
    assert end <= SAG_STRAIN
    assert sink < 0.45e-3


def test_derived_edge_impedance_is_mujocos_default_at_small_steps():
    """At small steps the default impedance (0.9) already meets the sag budget: ``d_min``
    0.9, so the near-hard edges do not cost CG iterations there (a fixed 0.998 needed 48
    a step against 11.5 at 1 ms on 100 vertices); without gravity too."""
    doc = _miura_doc(9, duration=1.0)
    sc = load_scene(doc)
    mesh = scene_mesh(sc)
    assert holding_edge_solimp(mesh, 1e-3, 9.81)[:2] == (0.9, EDGE_DMAX)
    assert holding_edge_solimp(mesh, 1.0, 0.0)[0] == 0.9
    assert holding_edge_solimp(mesh, 1.0, 9.81)[0] == EDGE_DMIN_MAX
    o = derive_options(load_scene({**doc, "sim": {**doc["sim"], "timestep": 1e-3}}))
    assert o.edge_solimp[0] == 0.9


def test_mujocos_default_edge_impedance_tears_the_sheet_at_the_derived_step():
    """The evidence for :func:`holding_edge_solimp`: the 1024-vertex sheet at the derived
    step with MuJoCo's default edge ``solimp`` (0.9, 0.95, 1 mm) stretches past the 5 %
    tearing check within 1 s (the near-hard edges above hold it within 2e-3)."""
    from origami.errors import SimulationError

    doc = _miura_doc(31, duration=1.0)
    dt = derive_options(load_scene({**doc, "sim": {**doc["sim"], "duration": 2.5}})).timestep
    with pytest.raises(SimulationError, match="edge strain"):
        _land(doc, dt, 31, edge_solimp=[0.9, 0.95, 0.001, 0.5, 2.0])


def test_free_holding_sheet_and_what_keeps_the_old_rules():
    m = 9
    free = _miura_doc(m, ground=False, duration=2.5)
    o = derive_options(load_scene(free))
    assert o.timestep == DISCRETE_CAP
    assert o.contact_solref == (CONTACT_TIMECONST, 1.0)
    assert o.edge_solimp == holding_edge_solimp(scene_mesh(load_scene(free)), o.timestep,
                                                9.81)
    # the elastic sheet, a free object, an explicit integrator: the springs are resolved
    w = o.omega
    cases = {
        "elastic": {**free, "material": {**free["material"], "in_plane": "elastic"}},
        "object": {**free, "objects": [{"name": "ball", "shape": "sphere", "size": [0.01],
                                        "mass": 0.01, "pos": [0.1, 0.1, 0.2]}]},
        "euler": {**free, "sim": {**free["sim"], "integrator": "euler"}},
    }
    for name, doc in cases.items():
        od = derive_options(load_scene(doc))
        assert od.timestep <= ACCURACY_CAP, name
        assert od.timestep <= FOLD_RAD_PER_STEP["discrete"] / w * (1 + 1e-12), name
        assert od.edge_solimp is None, name  # MuJoCo's default impedance
        assert od.contact_solref == (max(CONTACT_TIMECONST, 2 * od.timestep), 1.0), name
    # servos moving a sheet with resting springs (the in-plane compressed Miura of
    # barhinge_compare lost its 0.5 % Poisson-ratio accuracy at the servo rule's step)
    from origami.validate.barhinge_compare import MiuraCase

    od = derive_options(load_scene(MiuraCase(theta_deg=40.0).scene()))
    assert od.reason == "fold springs"


def test_prestressed_springs_and_the_validation_drives_keep_the_fold_rule():
    """A spring whose rest angle is not the start's moves the sheet: its mode is resolved
    (the degree-4 drive's error grows as 2 deg (omega dt)^2); the validation harness's
    scenes (springs resting at 0 deg, started at the first driving angle) are such."""
    from origami.validate.degree4 import FLAT_SECTORS, degree4_motion
    from origami.validate.harness import scene_doc
    from origami.validate.settings import Settings

    doc = _miura_doc(9, ground=False, duration=0.4)
    doc["folds"]["default"]["rest_angle"] = 30.0
    sc = load_scene(doc)
    mesh = scene_mesh(sc)
    assert not resting_springs(sc, mesh, fold_stiffness(sc, mesh)).any()
    o = derive_options(sc)
    assert o.reason == "fold springs"
    assert o.omega * o.timestep <= FOLD_RAD_PER_STEP["discrete"] * (1 + 1e-12)
    same = _miura_doc(9, ground=False, duration=2.5)
    b = build_model(load_scene(same))
    e = int(b.mesh.source_edge[b.fold_edges][0])
    same["folds"]["edges"] = {str(e): {"model": "spring", "stiffness": 1e-4,
                                       "rest_angle": math.degrees(b.fold_rest[0])}}
    sc = load_scene(same)  # that edge's rest is the start's angle: still holding
    mesh = scene_mesh(sc)
    assert resting_springs(sc, mesh, fold_stiffness(sc, mesh)).all()
    assert derive_options(sc).timestep == DISCRETE_CAP
    mo = degree4_motion("d4", FLAT_SECTORS, 0)
    st = Settings()
    hd = scene_doc(mo, st, springs={e: (1e-3, 0.0) for e in mo.driven}, duration=2.0)
    od = derive_options(load_scene(hd))
    assert od.reason == "fold springs"
    assert od.omega * od.timestep <= FOLD_RAD_PER_STEP["discrete"] * (1 + 1e-12)
