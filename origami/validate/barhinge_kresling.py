"""The Kresling cell with elastic panels: the MuJoCo elastic sheet against the bar-and-hinge
model, through the snap (part of the ``barhinge_compare`` validation family).

The bottom ring is held and servos drive the top ring's heights from the design state to
the second stable height, slowly (:func:`origami.sim.loading.quasi_static_load`); the top
ring is free in x and y.  The MuJoCo sheet is elastic in-plane (``material.in_plane =
"elastic"``: MuJoCo's flex stretch elasticity), its folds are free; the bar-and-hinge model
(:func:`origami.barhinge.solve_displacement`, exact height control) has the same triangles
with either in-plane law: ``"cst"``, the plane-stress constant-strain triangle
(:mod:`origami.barhinge.membrane`), or ``"bars"``, the NNLS-matched truss.

What the comparison finds (the rows' ``reason`` and :data:`KRESLING_ELASTIC_NOTE`):

* MuJoCo's flex stretch and the ``"cst"`` membrane are the same law: at the bar-and-hinge
  equilibria along the path MuJoCo's passive forces have no x-y residual and z reactions
  equal to the bar-and-hinge ones, both to ~1e-13 relative (:func:`kresling_static_identity`;
  both are Saint Venant-Kirchhoff plane stress: energy quadratic in the changes of the
  squared edge lengths).
* The dynamic MuJoCo curve differs from the static one by the ramp's inertia: the top ring
  twists by ~40 deg while it descends, and the twist is a slow membrane mode; the deviation
  falls as the ramp gets slower (:data:`KRESLING_ELASTIC_NOTE`: 5.3 % of the peak force at
  a 300 s ramp, whose kinetic energy reaches 2.5 % of the driver work, above the package's
  1 % quasi-static criterion; 1.4 % at the default 600 s ramp, kinetic energy at most 0.7 %
  of the driver work: quasi-static by the criterion, which the case requires).
* The bars snap with ~13x less barrier energy and ~15x less peak force: over the uniform
  strains of these triangles the truss stores 0.03-1.7x the plane-stress energy
  (:func:`origami.barhinge.laws.truss_plate_ratio`).

>>> KreslingCase().scene()["material"]["in_plane"]
'elastic'
"""

from __future__ import annotations

import dataclasses

import numpy as np

from origami.barhinge import barhinge_model, solve_displacement
from origami.barhinge.reference import kresling_states, kresling_vertices
from origami.validate.compare_rows import comparison_result as _result
from origami.validate.compare_rows import comparison_row as _row

__all__ = ["KRESLING_ELASTIC_NOTE", "KRESLING_ELASTIC_TOLERANCES", "KreslingCase",
           "curve_metrics", "kresling_elastic_case", "kresling_elastic_rows",
           "kresling_static_identity", "run_kresling"]

#: Stated tolerances of the elastic Kresling case: the static identity of the two laws
#: (relative to the largest reaction; measured 1e-13) and, for the 600 s servo ramp, the
#: largest deviation of the MuJoCo curve from the bar-and-hinge membrane's over the ramp
#: relative to its peak force (a dynamic effect, see KRESLING_ELASTIC_NOTE).
KRESLING_ELASTIC_TOLERANCES = {"static_identity": 1e-9, "curve_deviation": 0.05}
#: Why the dynamic MuJoCo curve deviates from the static one (measured by ramp time).
KRESLING_ELASTIC_NOTE = ("the largest deviation of the MuJoCo reaction from the static "
                         "bar-and-hinge membrane path (relative to its peak force) falls with "
                         "the ramp time as ~1/T^2, as an inertial (acceleration) effect "
                         "does: 0.21 at a 150 s ramp, 0.053 at 300 s (peak push +4.4 %, "
                         "barrier +1.3 %), 0.014 at 600 s (push +0.4 %, barrier +0.4 %, "
                         "kinetic energy <= 0.7 % of the driver work); with membrane damping "
                         "1 s it stays 0.059 at 300 s, "
                         "so it is not a free vibration; most likely the lag of the top "
                         "ring's twist (~40 deg over the ramp, a slow membrane mode); the servo's "
                         "actuator_force would add kp dt dq/dt (0.35 at 150 s), hence the "
                         "sheet's reaction is compared")

@dataclasses.dataclass(frozen=True)
class KreslingCase:
    """A Kresling cell compressed by servos on its top ring's heights, in both models.

    The bottom ring is held; the top ring's vertices are free in x and y and driven in z
    from the design height ``height`` to the second stable height (SI units; the material
    of :mod:`analysis.kresling_membrane`).  The MuJoCo sheet is elastic in-plane
    (``material.in_plane = "elastic"``, free folds, no gravity); the bar-and-hinge model has
    the same triangles with either in-plane law (``"cst"``: the same plane-stress membrane;
    ``"bars"``: the NNLS-matched truss) and no hinge stiffness.
    """

    n: int = 6
    radius: float = 1.0
    height: float = 1.5
    twist_deg: float = 100.0
    young: float = 1e3
    thickness: float = 1e-2
    poisson: float = 1 / 3
    density: float = 1000.0
    damping: float = 0.0  # flex damping (Rayleigh time constant of the membrane), s
    kp: float = 1e3  # N/m per servo: >> the cell's negative stiffness (~2 N/m)
    ramp_time: float = 600.0
    hold_time: float = 5.0
    samples: int = 240

    def geometry(self):
        """``(vertices (2n, 3), faces (2n, 3))`` of the design state."""
        return kresling_vertices(self.n, self.radius, self.height, np.radians(self.twist_deg))

    def stable_heights(self):
        """The design height and the second stress-free height, m."""
        (h0, _), (h1, _) = kresling_states(self.n, self.radius, self.height,
                                           np.radians(self.twist_deg))
        return h0, h1

    def scene(self) -> dict:
        """The MuJoCo scene (inline FOLD of the folded cell: ring edges ``B``, diagonals
        ``M``/``V``)."""
        x, faces = self.geometry()
        count: dict = {}
        for f in faces:
            for k in range(3):
                e = tuple(sorted((int(f[k]), int(f[(k + 1) % 3]))))
                count[e] = count.get(e, 0) + 1
        ev = sorted(count)
        asg = ["B" if count[e] == 1 else ("M" if e[1] - e[0] == self.n else "V") for e in ev]
        fold = {"vertices_coords": x.tolist(), "edges_vertices": [list(e) for e in ev],
                "edges_assignment": asg, "faces_vertices": faces.tolist()}
        top = range(self.n, 2 * self.n)
        return {"version": 1, "name": "kresling_elastic", "pattern": {"fold": fold},
                "material": {"young": self.young, "poisson": self.poisson,
                             "thickness": self.thickness, "density": self.density,
                             "face_rigidity": 1.0, "in_plane": "elastic",
                             "damping": self.damping},
                "folds": {"default": "free"}, "gravity": [0, 0, 0],
                "joints": [{"vertices": list(range(self.n)), "type": "pinned"}],
                "actuators": [{"name": f"z{v}", "joint": f"v{v}_z", "type": "position",
                               "kp": self.kp} for v in top],
                "sim": {"duration": self.ramp_time + self.hold_time}}

    def barhinge(self, in_plane: str = "cst"):
        """``(model, fixed dofs, driven dofs)`` of the bar-and-hinge cell."""
        x, faces = self.geometry()
        m = barhinge_model(x, faces, young=self.young, thickness=self.thickness,
                           poisson=self.poisson, in_plane=in_plane)
        return m, np.arange(3 * self.n), 3 * np.arange(self.n, 2 * self.n) + 2


def _crossing(u, f):
    """First ``u`` where ``f`` changes sign from negative to positive (linear), or None."""
    i = np.flatnonzero((f[:-1] < 0) & (f[1:] >= 0))
    if not len(i):
        return None
    i = int(i[0])
    return float(u[i] - f[i] * (u[i + 1] - u[i]) / (f[i + 1] - f[i]))


def curve_metrics(u, f) -> dict:
    """Peak push (most negative force), peak pull, the zero crossing (the unstable state)
    and the barrier ``int_0^u* F du`` (trapezoid) of a force-displacement curve."""
    u, f = np.asarray(u, dtype=float), np.asarray(f, dtype=float)
    uc = _crossing(u, f)
    barrier = None
    if uc is not None:
        k = int(np.searchsorted(-u, -uc))  # u decreases from 0
        uu = np.r_[u[:k], uc]
        ff = np.r_[f[:k], 0.0]
        barrier = float(np.sum(0.5 * (ff[1:] + ff[:-1]) * np.diff(uu)))
    return {"push_N": float(f.min()), "pull_N": float(f.max()), "unstable_u_m": uc,
            "barrier_J": barrier}


def kresling_static_identity(case: KreslingCase = KreslingCase(), states: int = 5) -> dict:
    """MuJoCo's passive forces at the bar-and-hinge (``"cst"``) equilibria along the path.

    At each equilibrium ``x`` of the bar-and-hinge membrane, MuJoCo's ``qfrc_passive`` of the
    elastic sheet (positions set, zero velocity) is read on the top ring: if the two models
    store the same energy its x, y parts vanish and its z parts are the bar-and-hinge
    reactions.  Returns the largest differences relative to the largest reaction.
    """
    import mujoco

    from origami.sim.build import build_model
    from origami.sim.scene import load_scene

    built = build_model(load_scene(case.scene()))
    m, d = built.model, mujoco.MjData(built.model)
    model, fixed, driven = case.barhinge("cst")
    h0, h1 = case.stable_heights()
    us = np.linspace(0.0, h1 - case.height, states + 2)[1:-1]
    path = solve_displacement(model, fixed, driven, 1.0, np.r_[0.0, us])
    worst_xy = worst_z = scale = 0.0
    for xs in path.positions[1:]:
        q = m.qpos0.copy()
        for v in range(case.n, 2 * case.n):
            for adr, ax in built.vertex_qpos[v]:
                q[adr] = ax @ (xs[v] - built.start[v])
        d.qpos[:], d.qvel[:] = q, 0.0
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fwdVelocity(m, d)
        f_mj = np.zeros((case.n, 3))
        for v in range(case.n, 2 * case.n):
            for adr, ax in built.vertex_qpos[v]:
                f_mj[v - case.n] -= d.qfrc_passive[adr] * ax
        f_bh = model.internal_force(xs).reshape(-1, 3)[case.n:]
        scale = max(scale, float(np.abs(f_bh[:, 2]).max()))
        worst_xy = max(worst_xy, float(np.abs(f_mj[:, :2]).max()))
        worst_z = max(worst_z, float(np.abs(f_mj[:, 2] - f_bh[:, 2]).max()))
    return {"states": int(states), "max_reaction_N": scale, "xy_residual_rel": worst_xy / scale,
            "z_difference_rel": worst_z / scale}


def run_kresling(case: KreslingCase = KreslingCase(), *, static_states: int = 5) -> dict:
    """The Kresling cell in MuJoCo (quasi-static servo loading) and in the bar-and-hinge
    model (``"cst"`` and ``"bars"``), with the curves' metrics (:func:`curve_metrics`),
    the MuJoCo curve's largest deviation from the ``"cst"`` path over the ramp (relative to
    the largest ``"cst"`` force) and the static identity (:func:`kresling_static_identity`).
    """
    import time

    from origami.sim.loading import quasi_static_load

    h0, h1 = case.stable_heights()
    amp = h1 - case.height
    scene = case.scene()
    drives = [a["name"] for a in scene["actuators"]]
    t0 = time.process_time()
    rec = quasi_static_load(scene, drives, amplitude=amp, ramp_time=case.ramp_time,
                            hold_time=case.hold_time, samples=case.samples)
    cpu = time.process_time() - t0
    # the sheet's reaction on the servos' joints (actuator_force leads it by kp dt dq/dt:
    # origami.sim.loading)
    u_mj, f_mj = rec.mean_displacement, rec.total_reaction
    ramp = rec.time <= case.ramp_time + 1e-9
    out = {"case": dataclasses.asdict(case), "stable_m": [h0, h1],
           "mujoco": {"curve": {"displacement_m": u_mj.tolist(), "force_N": f_mj.tolist(),
                                "actuator_force_N": rec.total_force.tolist(),
                                "time_s": rec.time.tolist(),
                                "kinetic_J": rec.kinetic.tolist()},
                      "quasi_static": rec.quasi_static, "cpu_s": cpu,
                      **curve_metrics(u_mj[ramp], f_mj[ramp])}}
    ug = np.linspace(0.0, amp, 121)
    for law in ("cst", "bars"):
        model, fixed, driven = case.barhinge(law)
        p = solve_displacement(model, fixed, driven, 1.0, ug)
        out[law] = {"curve": {"displacement_m": ug.tolist(), "force_N": p.force.tolist(),
                              "energy_J": p.energy.tolist()}, **curve_metrics(ug, p.force)}
    f_ref = np.interp(-u_mj[ramp], -ug, np.asarray(out["cst"]["curve"]["force_N"]))
    out["mujoco"]["max_deviation_rel"] = float(np.abs(f_mj[ramp] - f_ref).max()
                                               / np.abs(out["cst"]["curve"]["force_N"]).max())
    out["static_identity"] = kresling_static_identity(case, static_states)
    return out


def kresling_elastic_rows(result: dict | None = None, case: KreslingCase = KreslingCase()):
    """Rows of the elastic Kresling comparison: MuJoCo against the bar-and-hinge ``"cst"``
    (first rows) and ``"bars"`` (last rows); ``analytic`` holds the ``"cst"`` static path,
    the exact equilibrium of the same energy (the static identity certifies it)."""
    r = result or run_kresling(case)
    name = (f"kresling n={case.n} h0={case.height:g} phi0={case.twist_deg:g} deg, elastic "
            f"sheet E={case.young:g} Pa t={case.thickness:g} m")
    si, mj, qs = r["static_identity"], r["mujoco"], r["mujoco"]["quasi_static"]
    dyn = (f"MuJoCo: the sheet's reaction during a servo ramp of {case.ramp_time:g} s "
           f"(KE/work <= {qs['max_ratio']:.2g}): the difference is the ramp's inertia (the "
           "top ring's twist lags; ~1/T^2), not the law -- MuJoCo's passive forces at the "
           f"bar-and-hinge equilibria equal its reactions to {si['z_difference_rel']:.1g} "
           "(relative)")
    bars = ("bar-and-hinge bars: NNLS-matched truss, 0.03-1.7x the plane-stress triangle's "
            "energy over the uniform strains of these triangles, so it snaps with less force")
    rows = [_row(name, "static passive force at the bar-and-hinge equilibria (max |dF|/F)",
                 "-", 0.0, si["z_difference_rel"], 0.0,
                 f"{si['states']} equilibria of the bar-and-hinge membrane; x-y residual "
                 f"{si['xy_residual_rel']:.1g}: both models store the same Saint "
                 "Venant-Kirchhoff plane-stress energy")]
    for key, unit, what in (("push_N", "N", "peak push force"), ("pull_N", "N",
                                                                  "peak pull force"),
                            ("barrier_J", "J", "barrier energy"),
                            ("unstable_u_m", "m", "displacement at the unstable state")):
        rows.append(_row(name, f"{what} (bar-and-hinge: cst)", unit, r["cst"][key], mj[key],
                         r["cst"][key], dyn))
    for key, unit, what in (("push_N", "N", "peak push force"),
                            ("barrier_J", "J", "barrier energy")):
        rows.append(_row(name, f"{what} (bar-and-hinge: bars)", unit, r["cst"][key], mj[key],
                         r["bars"][key], bars))
    rows.append(_row(name, "largest force deviation over the ramp / peak force", "-", 0.0,
                     mj["max_deviation_rel"], 0.0, dyn))
    return rows


def kresling_elastic_case():
    """The ``barhinge_kresling_elastic`` validation case (standard tier)."""
    name = "barhinge_kresling_elastic"
    desc = ("Kresling n=6 with elastic panels driven through its snap: the MuJoCo elastic "
            "sheet vs the bar-and-hinge plane-stress membrane (and its bars)")

    def run(st):
        import time

        t0 = time.perf_counter()
        given = {k: getattr(st, k) for k in ("young", "thickness", "density")
                 if getattr(st, k) is not None}
        case = dataclasses.replace(KreslingCase(), **given)
        r = run_kresling(case)
        rows = kresling_elastic_rows(r, case)
        tol = KRESLING_ELASTIC_TOLERANCES
        si = r["static_identity"]
        checks = {
            "static_identity": max(si["z_difference_rel"], si["xy_residual_rel"])
            <= tol["static_identity"],
            "curve_deviation": r["mujoco"]["max_deviation_rel"] <= tol["curve_deviation"],
            "quasi_static": bool(r["mujoco"]["quasi_static"]["ok"]),
            "snaps_through": r["mujoco"]["unstable_u_m"] is not None,
        }
        return _result(name, desc, rows, checks, st, t0,
                       {"tolerances": tol, "note": KRESLING_ELASTIC_NOTE,
                        "quasi_static": r["mujoco"]["quasi_static"],
                        "static_identity": si, "mujoco_cpu_s": r["mujoco"]["cpu_s"]})

    from origami.validate.result import Case

    return Case(name=name, kind="mechanics", description=desc, run=run, tier="standard",
                family="barhinge_compare")
