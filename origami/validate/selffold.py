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
``self_folding_miura_3x3``
    A flat 3 x 3 Miura-ori sheet (centre face pinned) with equal fold springs on all 24
    folds, rest angles off the Miura branch (its state at theta = 50 degrees with the
    straight folds' rest angles scaled by 0.9), released from flat (a seeded 1e-4 x size
    random lift breaks the symmetry): the branch it leaves the flat state along (the flat
    tangent of :func:`origami.kinematics.folding.flat_fold_tangents` most parallel to its
    fold angles when they first reach 5 degrees) against the one
    :func:`origami.kinematics.energy.select_branch` predicts (the largest energy-gradient
    slope among the 40 flat branches), and the final state against the minimum of the
    cosine fold energy along the Miura branch
    (:func:`origami.kinematics.miura.miura_edge_fold_angles`).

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

__all__ = ["BRANCH_READ_DEG", "MIURA_REST_THETA_DEG", "MIURA_STRAIGHT_FACTOR",
           "SELF_FOLD_REST", "SELF_FOLD_SECTORS", "cases", "run_miura_self_folding",
           "run_self_folding", "tangent_rest", "torque_law"]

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




#: Rest state of the self-folding Miura: theta (degrees) and the factor on the straight folds.
MIURA_REST_THETA_DEG = 50.0
MIURA_STRAIGHT_FACTOR = 0.9
#: Fold-angle magnitude (degrees) at which the branch a sheet took is read.
BRANCH_READ_DEG = 5.0


def run_miura_self_folding(st: Settings, desc: str, *, m: int = 3, n: int = 3,
                           name: str = "self_folding_miura_3x3",
                           duration: float = 2.0) -> CaseResult:
    """A Miura-ori sheet folding itself from flat under fold springs (see the module docs).
    """
    from origami.kinematics.energy import select_branch
    from origami.kinematics.folding import flat_fold_tangents
    from origami.kinematics.miura import miura_edge_fold_angles
    from origami.validate.miura import zigzag_folds

    t0 = time.perf_counter()
    alpha = math.radians(60.0)
    cp = library.miura_ori(m, n, sector_angle=60.0, folded=False)
    fold = np.flatnonzero(np.isin(cp.edges_assignment, ("M", "V")))
    zig = zigzag_folds(cp)
    tb_all = miura_edge_fold_angles(cp, alpha, math.radians(MIURA_REST_THETA_DEG))
    tb_all = np.where(zig, tb_all, MIURA_STRAIGHT_FACTOR * tb_all)
    tb = tb_all[fold]
    x = cp.vertices_coords
    centre = x.mean(axis=0)
    fc = np.array([x[list(f)].mean(axis=0) for f in cp.faces_vertices])
    face = cp.faces_vertices[int(np.argmin(np.linalg.norm(fc - centre, axis=1)))]
    mo = Motion(name=name, pattern={"library": "miura_ori", "params": {
        "m": m, "n": n, "sector_angle": 60.0, "folded": False}}, cp=cp,
        start=np.full(cp.num_edges, np.nan), pinned=tuple(int(v) for v in face),
        driven=tuple(int(e) for e in fold), schedule=None, compared=(), predict=None)

    def doc_k(kk):
        return scene_doc(mo, st, springs={int(e): (kk, float(np.degrees(tb_all[e])))
                                          for e in fold}, duration=duration)

    k = calibrate(drive_stiffness(mo, st, st.spring_omega), doc_k, st.spring_omega)
    doc = doc_k(k)
    sc = sheet_scale(mo, st)
    rng = np.random.default_rng(0)
    lift = 1e-4 * float(st.size) * rng.uniform(-1.0, 1.0, cp.num_vertices)
    doc["shape"] = {"vertices": {str(v): [float(c) * sc for c in x[v, :2]] + [float(lift[v])]
                                 for v in range(cp.num_vertices) if v not in face}}
    result = CaseResult(case=name, kind="self_folding", description=desc,
                        tolerance_deg=0.5, settings=st.to_dict(), theory="rigidly foldable")
    built = build_model(load_scene(doc))
    tune_model(built.model, st)
    sim = Simulation(built)
    mj, d = sim.model, sim.data
    lookup = edge_lookup(built)
    idx = [lookup[int(e)] for e in fold]
    dof_mass = np.zeros(mj.nv)
    for v, dofs in enumerate(built.vertex_qpos):
        for adr, _ax in dofs:
            dof_mass[adr] = built.masses[v]
    c = st.spring_omega
    nsteps = max(1, int(math.ceil(duration / sim.timestep - 1e-9)))
    every = max(1, nsteps // max(st.samples, 1))
    rec_t, rec_a, rec_s, rec_f = [], [], [], []
    early = None

    def record():
        a = sim.fold_angles()[idx]
        rec_t.append(sim.time)
        rec_a.append(a)
        rec_s.append(float(np.abs(sim.edge_strain()).max(initial=0.0)))
        rec_f.append(float(np.degrees(sim.face_flatness().max(initial=0.0))))

    record()
    done = 0
    try:
        while done < nsteps:
            d.qfrc_applied[:] = -c * dof_mass * d.qvel
            sim.step(1, check=False)
            done += 1
            if early is None:
                a = sim.fold_angles()[idx]
                if np.abs(a).max() >= math.radians(BRANCH_READ_DEG):
                    early = a.copy()
            if done % every == 0 or done == nsteps:
                sim.check()
                record()
    except SimulationError as exc:
        result.error = str(exc)
    result.steps = done
    ang = np.array(rec_a)
    result.max_strain = float(max(rec_s))
    result.max_flatness_deg = float(max(rec_f))
    result.series = {"time": np.array(rec_t), "simulated_deg": np.degrees(ang),
                     "strain": np.array(rec_s), "flatness_deg": np.array(rec_f),
                     "compared_edges": fold}
    result.checks["stable"] = result.error is None
    if result.error is not None or early is None:
        if early is None and result.error is None:
            result.error = (f"the sheet never folded beyond {BRANCH_READ_DEG} degrees in "
                            f"{duration} s")
        result.checks["stable"] = False
        result.passed = False
        result.wall_time_s = time.perf_counter() - t0
        return result
    tangents = np.nan_to_num(flat_fold_tangents(cp))[:, fold]
    sel = select_branch(list(tangents), k, tb)
    predicted = int(np.argmax(np.abs(sel.slopes)))
    direction = int(sel.directions[predicted])
    unit = tangents / np.linalg.norm(tangents, axis=1, keepdims=True)
    cosines = unit @ (early / np.linalg.norm(early))
    observed = int(np.argmax(np.abs(cosines)))
    obs_dir = int(np.sign(cosines[observed]))
    # the Miura branch: the flat tangent most parallel to the Miura-ori's own motion
    miura_dir = miura_edge_fold_angles(cp, alpha, math.radians(1.0))[fold]
    miura_branch = int(np.argmax(np.abs(unit @ (miura_dir / np.linalg.norm(miura_dir)))))
    result.checks["branch_as_predicted"] = observed == predicted and obs_dir == direction
    sign = 1.0 if float(unit[miura_branch] @ miura_dir) * obs_dir >= 0 else -1.0
    final = ang[-1]

    def path(u):
        return sign * miura_edge_fold_angles(cp, alpha, float(u))[fold]

    _, th_c, e_c = cosine_energy_minimum(path, k, tb, (1e-6, math.radians(89.0)))
    err = angle_errors(final[None, :], th_c[None, :])
    result.max_error_deg = err["max_error_deg"]
    result.rms_error_deg = err["rms_error_deg"]
    result.checks["on_miura_branch"] = observed == miura_branch
    result.checks["final_at_cosine_minimum"] = err["max_error_deg"] <= 0.5
    result.extra.update({
        "stiffness": k, "branches": int(len(tangents)), "predicted_branch": predicted,
        "predicted_direction": direction, "observed_branch": observed,
        "observed_direction": obs_dir, "miura_branch": miura_branch,
        "unique": bool(sel.unique), "selected": len(sel.selected),
        "slopes_sorted": np.sort(np.abs(sel.slopes))[::-1][:3].tolist(),
        "cosines_sorted": np.sort(np.abs(cosines))[::-1][:3].tolist(),
        "minimum_cosine_deg": np.degrees(th_c).tolist(), "energy_cosine_at_min": e_c,
        "final_deg": np.degrees(final).tolist(),
        "final_speed": float(np.abs(d.qvel).max(initial=0.0)), "timestep": sim.timestep})
    result.passed = all(result.checks.values())
    result.wall_time_s = time.perf_counter() - t0
    return result


def cases() -> list[Case]:
    """The self-folding cases."""
    return [
        _self_folding_case(),
        _self_folding_case("self_folding_unique_b0", lambda: tangent_rest(0),
                           "; rest angles along branch 0's tangent (unique selection)"),
        _self_folding_case("self_folding_unique_b1", lambda: tangent_rest(1),
                           "; rest angles along branch 1's tangent (unique selection)"),
        _miura_self_folding_case(),
    ]


def _miura_self_folding_case() -> Case:
    desc = ("3x3 Miura-ori sheet with fold springs released from flat: branch vs energy "
            "gradient (select_branch over the flat branches), final state vs the cosine "
            "energy minimum along the Miura branch")

    def run(st):
        return run_miura_self_folding(st, desc)
    return Case("self_folding_miura_3x3", "self_folding", desc, run, tier="fast",
                tolerance_deg=0.5, family="selffold")
