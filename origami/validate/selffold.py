"""Self-folding cases: fold springs release a sheet from near flat; which branch it takes.

``self_folding``, ``self_folding_unique_b0/b1``
    A flat-foldable degree-4 vertex with fold springs (rest angles thetabar) released from
    near flat: branch taken against the energy-gradient prediction
    (:func:`origami.kinematics.energy.select_branch`; the ``unique`` variants have rest
    angles along one branch's tangent, so Tachi & Hull's condition selects it alone), final
    angles against the energy minimum along that branch -- both of the quadratic energy
    ``1/2 sum k (theta - thetabar)^2`` and of the energy MuJoCo integrates, ``sum k (1 -
    cos(theta - thetabar))`` -- the two energies along the trajectory, and the work of
    MuJoCo's spring forces along the rigid branch against ``-k sin`` and ``-k (theta -
    thetabar)``.

>>> [c.name for c in cases()][:2]
['self_folding', 'self_folding_unique_b0']
"""

from __future__ import annotations

import dataclasses
import math
import time

import mujoco
import numpy as np

from origami.errors import SimulationError
from origami.pattern import library
from origami.sim.build import build_model
from origami.sim.run import Simulation
from origami.sim.scene import load_scene
from origami.validate.compare import (
    angle_errors,
    classify_branch,
    cosine_energy_minimum,
    energy_comparison,
)
from origami.validate.harness import (
    Motion,
    calibrate,
    drive_stiffness,
    edge_lookup,
    scene_doc,
    sheet_scale,
    tune_model,
)
from origami.validate.result import Case, CaseResult
from origami.validate.settings import Settings

__all__ = ["SELF_FOLD_REST", "SELF_FOLD_SECTORS", "cases", "run_self_folding",
           "tangent_rest", "torque_law"]

SELF_FOLD_SECTORS = (60.0, 100.0, 120.0, 80.0)
#: rest angles (degrees) of the self-folding case: near branch 1's state at 90 degrees but
#: not on it, so the quadratic and the cosine energies have different minima
SELF_FOLD_REST = (100.0, -75.0, 80.0, 70.0)


def _self_folding_case(name="self_folding", rest_deg=SELF_FOLD_REST, note=""):
    desc = ("degree-4 vertex (60,100,120,80) with fold springs released near flat: branch "
            "vs energy gradient, final angles vs energy minimum, quadratic vs MuJoCo energy"
            + note)

    def run(st):
        rest = rest_deg() if callable(rest_deg) else rest_deg
        return run_self_folding(st, desc, rest_deg=rest, name=name)

    return Case(name, "self_folding", desc, run, tier="fast", tolerance_deg=0.5,
                family="selffold")


def tangent_rest(label: int, peak_deg: float = 90.0):
    """Rest angles along branch ``label``'s flat-state tangent (largest = ``peak_deg``):
    the gradient is then perpendicular to the other branch (Tachi & Hull)."""
    from origami.kinematics.vertex import degree4_branches

    t = degree4_branches(np.radians(SELF_FOLD_SECTORS))[label].tangent
    return tuple(float(x) for x in peak_deg * t / np.abs(t).max())


def run_self_folding(st: Settings, desc: str, *, rest_deg=SELF_FOLD_REST,
                      duration: float | None = None, name: str = "self_folding") -> CaseResult:
    from origami.kinematics.energy import branch_energy_minimum, select_branch
    from origami.kinematics.vertex import degree4_branches, degree4_fold_angles

    t0 = time.perf_counter()
    sectors = np.radians(SELF_FOLD_SECTORS)
    cp = library.degree4_vertex(SELF_FOLD_SECTORS, assignments="UUUU")
    tb = np.radians(np.asarray(rest_deg, dtype=float))
    brs = degree4_branches(sectors)
    mo = Motion(name=name, pattern={"library": "degree4_vertex", "params": {
        "sector_angles": list(SELF_FOLD_SECTORS), "assignments": "UUUU"}}, cp=cp,
        start=np.full(cp.num_edges, np.nan), pinned=(0, 1, 2), driven=(), schedule=None,
        compared=(0, 1, 2, 3), predict=None)
    # springs of equal stiffness on all four folds (omega on the lightest vertex)
    mo_k = dataclasses.replace(mo, driven=(0, 1, 2, 3))
    def doc_k(kk):
        return scene_doc(mo, st, springs={e: (kk, float(rest_deg[e])) for e in range(4)},
                          duration=2.0 if duration is None else duration)

    k = calibrate(drive_stiffness(mo_k, st, st.spring_omega), doc_k,
                   st.spring_omega)
    doc = doc_k(k)
    # near flat: the two free vertices lifted by 1e-3 of the size (a z offset that is not a
    # state of either branch; the start shape's angle defect at the vertex is ~1e-6 rad)
    sc = sheet_scale(mo, st)
    lift = 1e-3 * float(st.size)
    doc["shape"] = {"vertices": {str(v): [float(c) * sc for c in cp.vertices_coords[v, :2]]
                                 + [lift] for v in (3, 4)}}
    result = CaseResult(case=name, kind="self_folding", description=desc,
                        tolerance_deg=0.5, settings=st.to_dict(), theory="rigidly foldable")
    built = build_model(load_scene(doc))
    tune_model(built.model, st)
    sim = Simulation(built)
    m, d = sim.model, sim.data
    lookup = edge_lookup(built)
    idx = [lookup[e] for e in range(4)]
    # mass-proportional damping, critical for the spring frequency
    dof_mass = np.zeros(m.nv)
    for v, dofs in enumerate(built.vertex_qpos):
        for adr, _ax in dofs:
            dof_mass[adr] = built.masses[v]
    c = st.spring_omega  # damping ratio about 1/2 for the spring mode
    total = 2.0 if duration is None else duration
    dt = sim.timestep
    nsteps = max(1, int(math.ceil(total / dt - 1e-9)))
    every = max(1, nsteps // max(st.samples, 1))
    rec_t, rec_a, rec_s, rec_f = [], [], [], []

    def record():
        rec_t.append(sim.time)
        rec_a.append(sim.fold_angles()[idx])
        rec_s.append(float(np.abs(sim.edge_strain()).max(initial=0.0)))
        rec_f.append(float(np.degrees(sim.face_flatness().max(initial=0.0))))

    record()
    done = 0
    try:
        while done < nsteps:
            n = min(every, nsteps - done)
            for _ in range(n):
                d.qfrc_applied[:] = -c * dof_mass * d.qvel
                sim.step(1, check=False)
            done += n
            sim.check()
            record()
    except SimulationError as exc:
        result.error = str(exc)
    result.steps = done
    ang = np.array(rec_a)
    final = ang[-1]
    result.max_strain = float(max(rec_s))
    result.max_flatness_deg = float(max(rec_f))
    result.series = {"time": np.array(rec_t), "simulated_deg": np.degrees(ang),
                     "strain": np.array(rec_s), "flatness_deg": np.array(rec_f)}
    if result.error is not None:
        result.checks["stable"] = False
        result.passed = False
        result.wall_time_s = time.perf_counter() - t0
        return result
    # prediction: energy gradient at the flat state
    sel = select_branch([b.tangent for b in brs], k, tb)
    slopes = np.abs(sel.slopes)
    predicted = int(brs[int(np.argmax(slopes))].label) if len(sel.selected) else -1
    direction = int(sel.directions[int(np.argmax(slopes))])
    cand = np.array([degree4_fold_angles(sectors, float(final[0]), 0, b.label) for b in brs])
    observed, dist = classify_branch(final, cand)
    observed = int(brs[observed].label) if observed >= 0 else -1
    result.extra.update({
        "rest_deg": list(map(float, rest_deg)), "stiffness": k,
        "gradient_slopes": sel.slopes.tolist(), "selected": list(sel.selected),
        "unique": bool(sel.unique), "predicted_branch": predicted,
        "predicted_direction": direction, "observed_branch": observed,
        "branch_distance_deg": np.degrees(dist).tolist(),
        "final_deg": np.degrees(final).tolist()})
    result.checks["branch_as_predicted"] = observed == predicted
    # energy minimum along the observed branch: quadratic (theory) and cosine (MuJoCo)
    sign = 1.0 if final[0] >= 0 else -1.0
    bounds = (0.0, math.pi) if sign > 0 else (-math.pi, 0.0)
    br = observed if observed >= 0 else predicted

    def path(u):
        return degree4_fold_angles(sectors, u, 0, br)

    _, th_q, e_q = branch_energy_minimum(path, k, tb, bounds)
    _, th_c, e_c = cosine_energy_minimum(path, k, tb, bounds)
    err_q = angle_errors(final[None, :], th_q[None, :])["max_error_deg"]
    err_c = angle_errors(final[None, :], th_c[None, :])["max_error_deg"]
    en = energy_comparison(ang, k, tb)
    law = torque_law(built, sectors, k, tb, br, np.linspace(0.2, 2.8, 14) * (
        1.0 if sign > 0 else -1.0))
    result.max_error_deg = err_c
    result.rms_error_deg = angle_errors(final[None, :], th_c[None, :])["rms_error_deg"]
    result.extra.update({
        "minimum_quadratic_deg": np.degrees(th_q).tolist(),
        "minimum_cosine_deg": np.degrees(th_c).tolist(),
        "error_vs_quadratic_minimum_deg": err_q, "error_vs_cosine_minimum_deg": err_c,
        "quadratic_vs_cosine_minimum_deg": angle_errors(th_q[None, :], th_c[None, :])[
            "max_error_deg"],
        "energy_quadratic_at_min": e_q, "energy_cosine_at_min": e_c,
        "energy_max_rel_difference": en["max_rel_difference"],
        "final_energy_quadratic": float(en["quadratic"][-1]),
        "final_energy_cosine": float(en["cosine"][-1]),
        "final_speed": float(np.abs(d.qvel).max(initial=0.0)),
        "torque_law_rel_error_cosine": law["cosine"],
        "torque_law_rel_error_quadratic": law["quadratic"]})
    result.checks["stable"] = result.error is None
    result.checks["final_at_cosine_minimum"] = err_c <= 0.5
    result.series.update(energy_quadratic=en["quadratic"], energy_cosine=en["cosine"])
    result.passed = all(result.checks.values())
    result.wall_time_s = time.perf_counter() - t0
    return result


def torque_law(built, sectors, k, tb, branch, drives) -> dict:
    """How well MuJoCo's fold springs follow ``-k sin`` and ``-k (theta - thetabar)``.

    The sheet is placed on the rigid branch (pinned face fixed) at each driving angle; the
    virtual work of MuJoCo's passive forces along the branch, ``qfrc_spring . dq/du``, is
    compared with ``-dE/du`` of the cosine and of the quadratic fold energy.  Returns the
    largest difference relative to the largest work, for each energy.
    """
    from origami.kinematics.positions import positions_from_fold_angles
    from origami.kinematics.vertex import degree4_fold_angles

    m = built.model
    d = mujoco.MjData(m)
    cp = built.mesh.pattern
    ne = cp.num_edges

    def state(u):
        fa = np.zeros(ne)
        fa[:4] = degree4_fold_angles(sectors, u, 0, branch)
        x = positions_from_fold_angles(cp, fa)
        q = np.zeros(m.nq)
        for v, dofs in enumerate(built.vertex_qpos):
            for adr, ax in dofs:
                q[adr] = (x[v] - built.start[v]) @ ax
        return q, fa[:4]

    h = 1e-6
    w_mj, w_cos, w_quad = [], [], []
    for u in drives:
        q, th = state(float(u))
        qp, tp = state(float(u) + h)
        qm, tm = state(float(u) - h)
        d.qpos[:] = q
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        dq = (qp - qm) / (2 * h)
        dth = (tp - tm) / (2 * h)
        w_mj.append(float(d.qfrc_spring @ dq))
        w_cos.append(float(-np.sum(k * np.sin(th - tb) * dth)))
        w_quad.append(float(-np.sum(k * (th - tb) * dth)))
    w_mj, w_cos, w_quad = map(np.array, (w_mj, w_cos, w_quad))
    scale = max(np.abs(w_mj).max(), 1e-300)
    return {"cosine": float(np.abs(w_mj - w_cos).max() / scale),
            "quadratic": float(np.abs(w_mj - w_quad).max() / scale)}




def cases() -> list[Case]:
    """The self-folding cases."""
    return [
        _self_folding_case(),
        _self_folding_case("self_folding_unique_b0", lambda: tangent_rest(0),
                           "; rest angles along branch 0's tangent (unique selection)"),
        _self_folding_case("self_folding_unique_b1", lambda: tangent_rest(1),
                           "; rest angles along branch 1's tangent (unique selection)"),
    ]
