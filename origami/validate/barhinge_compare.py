"""The MuJoCo sheet against the bar-and-hinge model and the analytic references.

Cases (each function returns rows: ``case, quantity, unit, analytic, mujoco, barhinge``,
the relative errors against the analytic value, the MuJoCo-vs-bar-and-hinge disagreement and
its ``reason``):

* :func:`miura_poisson_rows` - in-plane Poisson's ratio of a Miura sheet under a small
  in-plane displacement of one side, against ``nu_SL = -tan^2(alpha) cos^2(theta)``
  (Schenk & Guest 2013).
* :func:`miura_stiffness_rows` - the force needed to compress the same sheet in-plane, against
  the rigid-folding force ``F = E'(theta) / X'(theta)`` of its fold springs
  (:func:`origami.barhinge.reference.miura_rigid_force`).
* :func:`kresling_rows` - the Kresling cell's two stable heights and energy barrier from the
  bar-and-hinge model (polygon bars 1e4 x stiffer) against the truss model (rigid polygons).
  This reference has no MuJoCo counterpart (MuJoCo's sheet has no rigid polygons), so its
  MuJoCo column is empty and the rows point to the next case.
* :mod:`origami.validate.barhinge_kresling` - the same cell with all panels elastic, driven
  through its snap by servos on the top ring's heights: the MuJoCo elastic sheet
  (``material.in_plane = "elastic"``) against the bar-and-hinge model
  with the exact plane-stress triangles (``in_plane="cst"``) and with the NNLS bars.
  MuJoCo's flex stretch and the ``"cst"`` membrane are the same Saint Venant-Kirchhoff
  plane-stress law: the static identity check reads MuJoCo's passive forces at the
  bar-and-hinge equilibria and finds them equal to round-off, so what remains between the
  two curves is the dynamics of the servo ramp (inertia of the top ring's twist), which
  shrinks as the ramp gets slower.  The bars snap with ~13x less energy (they are 0.03-1.7x
  as stiff as the plane-stress triangle over the uniform strains of these triangles).

The MuJoCo runs use :func:`origami.sim.loading.quasi_static_load` (servo displacement control,
the force read at the final hold where the servo is at rest); the bar-and-hinge runs use
:func:`origami.barhinge.solve_displacement` with the same supports, the same fold springs
(the MuJoCo sheet's ``k (1 - cos)`` law, ``law="cosine"``) and the same material.

Validation family (:mod:`origami.validate.cases`): :func:`cases` registers
``barhinge_kresling`` (fast: the bar-and-hinge landscape against the truss model, a few
seconds, no MuJoCo), ``barhinge_miura_30`` / ``barhinge_miura_50`` (standard: one MuJoCo
loading run and one bar-and-hinge path each, about 5 s of CPU) and
``barhinge_kresling_elastic`` (standard: one 300 s MuJoCo servo ramp, about 20 s of CPU).
Their rows are in ``CaseResult.extra["rows"]``.

>>> rows = kresling_rows()
>>> [(r["quantity"], abs(r["err_barhinge"]) < 1e-4, r["mujoco"]) for r in rows][:2]
[('barrier energy', True, None), ('barrier height', True, None)]
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.optimize import brentq

from origami.barhinge import barhinge_model, model_from_pattern, solve_displacement
from origami.barhinge.reference import (
    kresling_states,
    kresling_truss_energy,
    kresling_vertices,
    miura_rigid_force,
)
from origami.kinematics.miura import (
    miura_cell_dimensions,
    miura_pattern,
    miura_poisson_ratio,
    miura_positions,
)
from origami.tolerances import GEOMETRY_RTOL
from origami.validate.compare_rows import comparison_result as _result
from origami.validate.compare_rows import comparison_row as _row

__all__ = ["MiuraCase", "cases", "comparison_rows", "format_rows", "kresling_landscape",
           "kresling_rows", "main", "miura_poisson_rows", "miura_stiffness_rows", "run_miura"]


@dataclasses.dataclass(frozen=True)
class MiuraCase:
    """A Miura sheet compressed in-plane by servos on its right column (SI units)."""

    m: int = 2
    n: int = 2
    a: float = 0.05
    sector_angle_deg: float = 60.0
    theta_deg: float = 40.0
    fold_k: float = 1e-3  # N m / rad per fold edge
    young: float = 3e9
    thickness: float = 3e-4
    poisson: float = 0.3
    density: float = 800.0
    face_rigidity: float = 100.0
    displacement: float = -2e-4  # of the right column along x, m
    ramp_time: float = 2.0
    kp: float = 50.0

    @property
    def alpha(self) -> float:
        return float(np.radians(self.sector_angle_deg))

    @property
    def theta(self) -> float:
        return float(np.radians(self.theta_deg))

    def vid(self, i: int, j: int) -> int:
        return j * (2 * self.m + 1) + i

    def geometry(self):
        cp = miura_pattern(self.m, self.n, self.a, self.a, self.alpha)
        x = miura_positions(self.m, self.n, self.a, self.a, self.alpha, self.theta)
        return cp, x

    @property
    def left(self):
        return [self.vid(0, j) for j in range(2 * self.n + 1)]

    @property
    def right(self):
        return [self.vid(2 * self.m, j) for j in range(2 * self.n + 1)]

    def scene(self) -> dict:
        """The MuJoCo scene: left column held in x, rigid motions removed, servos on the
        right column's x."""
        cp, x = self.geometry()
        fold = {"vertices_coords": cp.vertices_coords.tolist(),
                "edges_vertices": cp.edges_vertices.tolist(),
                "edges_assignment": cp.edges_assignment.tolist(),
                "faces_vertices": [[int(v) for v in f] for f in cp.faces_vertices]}
        top = self.vid(0, 2 * self.n)
        joints = [{"vertex": self.vid(0, 0), "type": "pinned"},
                  {"vertex": top, "type": "slide", "axes": "y"}]
        joints += [{"vertex": v, "type": "slide", "axes": "yz"} for v in self.left[1:-1]]
        acts = [{"name": f"drive{v}", "joint": f"v{v}_x", "type": "position", "kp": self.kp}
                for v in self.right]
        return {"version": 1, "name": "miura_inplane", "pattern": {"fold": fold},
                "shape": {"vertices": {str(i): x[i].tolist() for i in range(len(x))}},
                "material": {"young": self.young, "poisson": self.poisson,
                             "thickness": self.thickness, "density": self.density,
                             "face_rigidity": self.face_rigidity},
                "folds": {"default": {"model": "spring", "stiffness": self.fold_k,
                                      "rest_angle": "initial"}},
                "gravity": [0, 0, 0], "joints": joints, "actuators": acts,
                "sim": {"duration": self.ramp_time}}

    def barhinge(self):
        cp, x = self.geometry()
        k = np.where(np.isin(cp.edges_assignment, ("M", "V")), self.fold_k, 0.0)
        model = model_from_pattern(cp, x, young=self.young, thickness=self.thickness,
                                   poisson=self.poisson, fold_k=k, law="cosine",
                                   panel_factor=self.face_rigidity)
        top = self.vid(0, 2 * self.n)
        fixed = np.r_[3 * np.array(self.left), 3 * self.vid(0, 0) + 1, 3 * self.vid(0, 0) + 2,
                      3 * top + 2]
        return model, fixed, 3 * np.array(self.right)

    def measure(self, x0, x1) -> dict:
        """Extents, Poisson ratio and the folding parameter at the end (rigid-folding inverse)."""
        r, lo, top = self.right, self.vid(0, 0), self.vid(0, 2 * self.n)
        X0 = x0[r, 0].mean() - x0[self.left, 0].mean()
        X1 = x1[r, 0].mean() - x1[self.left, 0].mean()
        L0, L1 = x0[top, 1] - x0[lo, 1], x1[top, 1] - x1[lo, 1]
        nu = -((L1 - L0) / L0) / ((X1 - X0) / X0)
        return {"X0": X0, "X1": X1, "nu": float(nu)}


def run_miura(case: MiuraCase = MiuraCase()) -> dict:
    """Run the case in both models: ``{"mujoco": {...}, "barhinge": {...}, "analytic": {...}}``
    with the Poisson ratio (secant over the displacement) and the total end force (N)."""
    from origami.sim.loading import quasi_static_load

    scene = case.scene()
    drives = [a["name"] for a in scene["actuators"]]
    rec = quasi_static_load(scene, drives, amplitude=case.displacement,
                            ramp_time=case.ramp_time, hold_time=0.5)
    mj = case.measure(rec.positions[0], rec.positions[-1])
    mj["force"] = float(rec.total_force[-1])
    mj["quasi_static"] = rec.quasi_static
    mj["displacement"] = float(rec.mean_displacement[-1])
    rest = quasi_static_load(scene, drives, amplitude=0.0, ramp_time=case.ramp_time,
                             hold_time=0.5)
    mj["force_unloaded"] = float(rest.total_force[-1])
    mj["curve"] = {"displacement_m": rec.mean_displacement.tolist(),
                   "force_N": rec.total_reaction.tolist(),  # the sheet's (origami.sim.loading)
                   "actuator_force_N": rec.total_force.tolist(), "time_s": rec.time.tolist()}
    model, fixed, driven = case.barhinge()
    u = np.linspace(0.0, mj["displacement"], 5)  # the displacement MuJoCo reached
    p = solve_displacement(model, fixed, driven, 1.0, u)
    bh = case.measure(p.positions[0], p.positions[-1])
    bh["force"] = float(p.force[-1])
    bh["curve"] = {"displacement_m": u.tolist(), "force_N": p.force.tolist()}
    # analytic: rigid folding from theta to the theta of the reached extent
    X_end = bh["X1"]

    def extent(t):
        return 2 * case.m * miura_cell_dimensions(case.a, case.a, case.alpha, t)["S"] - X_end

    th1 = brentq(extent, 1e-6, np.pi / 2 - 1e-6)
    cp, _ = case.geometry()
    xf = cp.vertices_coords
    crease = np.isin(cp.edges_assignment, ("M", "V"))
    e = cp.edges_vertices[crease]
    zig = np.abs(xf[e[:, 1], 0] - xf[e[:, 0], 0]) > GEOMETRY_RTOL * case.a
    k = np.full(len(e), case.fold_k)
    F, _ = miura_rigid_force(case.m, case.a, case.a, case.alpha, [th1], case.theta, k[zig],
                             k[~zig], law="cosine")
    # the right column's force conjugate to the mean x-displacement of its 2n+1 vertices:
    # F is conjugate to X = 2 m S, and every right vertex moves by dX, so the total is F
    dims0 = miura_cell_dimensions(case.a, case.a, case.alpha, case.theta)
    dims1 = miura_cell_dimensions(case.a, case.a, case.alpha, th1)
    X0 = 2 * case.m * dims0["S"]
    nu_secant = -((dims1["L"] - dims0["L"]) / dims0["L"]) / ((X_end - X0) / X0)
    an = {"nu": float(nu_secant), "nu_tangent": float(miura_poisson_ratio(case.alpha,
                                                                          case.theta)),
          "force": float(F[0]), "theta_end_deg": float(np.degrees(th1))}
    return {"mujoco": mj, "barhinge": bh, "analytic": an}


def miura_poisson_rows(case: MiuraCase = MiuraCase(), result: dict | None = None) -> list:
    """Poisson's ratio row of a Miura case (module notes)."""
    r = result or run_miura(case)
    name = f"miura {case.m}x{case.n} theta={case.theta_deg:g} deg"
    an = r["analytic"]
    why = ("MuJoCo's edges are soft constraints and its faces bend (face_rigidity x D), the "
           "bar-and-hinge's bars stretch (E t) and its panels bend (Filipov x "
           "face_rigidity): both deviate slightly from rigid folding")
    return [_row(name, "poisson nu_SL (secant)", "-", an["nu"], r["mujoco"]["nu"],
                 r["barhinge"]["nu"], "analytic: rigid folding over the same displacement; "
                 + why),
            _row(name, "poisson nu_SL (tangent formula)", "-", an["nu_tangent"],
                 r["mujoco"]["nu"], r["barhinge"]["nu"],
                 "analytic: -tan^2(alpha) cos^2(theta) at the start; the models give the "
                 f"secant over {abs(r['mujoco']['displacement']):.2g} m, hence most of the "
                 "error; " + why)]


def miura_stiffness_rows(case: MiuraCase = MiuraCase(), result: dict | None = None) -> list:
    """In-plane compression force row of a Miura case (module notes)."""
    r = result or run_miura(case)
    name = f"miura {case.m}x{case.n} theta={case.theta_deg:g} deg"
    qs = r["mujoco"]["quasi_static"]
    why = ("analytic: rigid folding with k (1 - cos) fold springs; MuJoCo force read at the "
           f"hold after a {case.ramp_time:g} s ramp (KE/work <= {qs['max_ratio']:.2g}); "
           "differences come from face bending and edge compliance, which carry part of the "
           "load in the non-rigid models")
    u = r["mujoco"]["displacement"]
    f = [r["analytic"]["force"], r["mujoco"]["force"], r["barhinge"]["force"]]
    f0 = r["mujoco"]["force_unloaded"]
    return [_row(name, f"in-plane force at dX={u:.3g} m", "N", *f, why),
            _row(name, "in-plane secant stiffness F/dX", "N/m", *(v / u for v in f), why),
            _row(name, "servo force at zero displacement", "N", 0.0, f0, 0.0,
                 "the unloaded MuJoCo sheet is not in equilibrium at its start shape: its "
                 "fold-spring bending blocks are not force-free at rest (issue 11 item 1); "
                 f"this offset ({f0:.2g} N) is a candidate for the force disagreement")]


def kresling_rows(n: int = 6, radius: float = 1.0, height: float = 1.5,
                  twist_deg: float = 100.0) -> list:
    """Kresling bistability: bar-and-hinge vs the truss model; no MuJoCo column (module
    notes)."""
    d = kresling_landscape(n, radius, height, twist_deg)
    hs = np.array(d["height_m"])
    e_bh, ref = np.array(d["energy_barhinge_J"]), np.array(d["energy_truss_J"])
    h0, h1 = d["stable_m"]
    i_bh, i_ref = int(np.argmax(e_bh)), int(np.argmax(ref))
    top_bh, top_ref = _local_minima(hs, -e_bh), _local_minima(hs, -ref)
    mins = sorted(_local_minima(hs, e_bh))
    if len(mins) != 2:
        raise RuntimeError(f"expected two energy minima on the Kresling path, found {mins}")
    pending = ("MuJoCo: none for this reference (rigid polygons); the elastic MuJoCo sheet "
               "is compared in barhinge_kresling_elastic")
    name = f"kresling n={n} h0={height:g} phi0={twist_deg:g} deg"
    why = "polygon bars 1e4 x stiffer than the diagonals (the reference's are rigid)"
    return [
        _row(name, "barrier energy", "J", float(ref[i_ref]), None, float(e_bh[i_bh]),
             f"{why}; {pending}"),
        _row(name, "barrier height", "m", top_ref[0], None, top_bh[0],
             f"parabola through the sampled maximum ({len(hs)} heights); {pending}"),
        _row(name, "stable height 1", "m", float(min(h0, h1)), None, float(mins[0]),
             f"parabola through the sampled minimum; {pending}"),
        _row(name, "stable height 2", "m", float(max(h0, h1)), None, float(mins[1]),
             f"parabola through the sampled minimum; {pending}"),
    ]


def kresling_landscape(n: int = 6, radius: float = 1.0, height: float = 1.5,
                       twist_deg: float = 100.0, samples: int = 93) -> dict:
    """Energy and force along the height of the Kresling cell: bar-and-hinge and truss model.

    Returns ``{"height_m", "energy_barhinge_J", "energy_truss_J", "force_barhinge_N",
    "stable_m"}``.
    """
    twist = np.radians(twist_deg)
    (h0, _), (h1, _) = kresling_states(n, radius, height, twist)
    x, faces = kresling_vertices(n, radius, height, twist)
    m = barhinge_model(x, faces, young=1e3, thickness=1e-2, poisson=1 / 3)
    poly = (m.bars[:, 0] < n) == (m.bars[:, 1] < n)
    m = dataclasses.replace(m, bar_k=np.where(poly, m.bar_k * 1e4, m.bar_k))
    lo, hi = min(h0, h1), max(h0, h1)
    hs = np.linspace(hi + 0.08 * (hi - lo), lo - 0.08 * (hi - lo), samples)
    p = solve_displacement(m, np.arange(3 * n), 3 * np.arange(n, 2 * n) + 2, 1.0, hs - height)
    a_bar = ~poly & (m.bars[:, 1] - m.bars[:, 0] == n)
    b_bar = ~poly & ~a_bar
    ref, _ = kresling_truss_energy(n, radius, m.bar_rest[a_bar][0], m.bar_rest[b_bar][0],
                                   m.bar_k[a_bar][0], m.bar_k[b_bar][0], hs)
    return {"height_m": hs.tolist(), "energy_barhinge_J": p.energy.tolist(),
            "energy_truss_J": ref.tolist(), "force_barhinge_N": p.force.tolist(),
            "stable_m": [lo, hi]}


def _local_minima(x, y):
    """Interior local minima of samples ``y(x)``, refined by the parabola through 3 points."""
    out = []
    for i in range(1, len(y) - 1):
        if y[i] < y[i - 1] and y[i] <= y[i + 1]:
            c = np.polyfit(x[i - 1:i + 2], y[i - 1:i + 2], 2)
            out.append(float(-c[1] / (2 * c[0])))
    return out


def comparison_rows(cases=(MiuraCase(theta_deg=30.0), MiuraCase(theta_deg=50.0)),
                    kresling="default") -> list:
    """All rows: the Miura cases (Poisson and stiffness, one MuJoCo run each), the Kresling
    truss reference and (unless ``kresling`` is None) the elastic Kresling run of that
    :class:`~origami.validate.barhinge_kresling.KreslingCase` (``"default"``: its defaults)."""
    rows: list = []
    for c in cases:
        r = run_miura(c)
        rows += miura_poisson_rows(c, r) + miura_stiffness_rows(c, r)
    rows += kresling_rows()
    if kresling is not None:
        from origami.validate.barhinge_kresling import KreslingCase, kresling_elastic_rows

        case = KreslingCase() if kresling == "default" else kresling
        rows += kresling_elastic_rows(case=case)
    return rows


# ----------------------------------------------------------------------------- validation family
#: Stated tolerances of the Miura cases (relative errors; the Miura rows' ``err_*``).
MIURA_TOLERANCES = {
    "poisson_secant_mujoco": 5e-3, "poisson_secant_barhinge": 1e-3,
    "poisson_tangent": 1e-2, "poisson_mujoco_vs_barhinge": 5e-3,
    "force_mujoco": 2e-2, "force_barhinge": 1e-3, "unloaded_force_fraction": 1e-2,
}
#: Stated tolerance of the Kresling case: bar-and-hinge against the truss model (relative).
KRESLING_TOLERANCE = 1e-4
#: Settings fields a Miura case applies to both models (other settings are not applied).
_MIURA_SETTINGS = ("young", "thickness", "density", "face_rigidity")


def _miura_case(theta_deg: float):
    name = f"barhinge_miura_{theta_deg:g}"
    desc = (f"Miura 2x2 at {theta_deg:g} deg compressed in-plane: Poisson ratio and force, "
            "MuJoCo vs bar-and-hinge vs rigid folding")

    def run(st):
        import time

        t0 = time.perf_counter()
        given = {k: getattr(st, k) for k in _MIURA_SETTINGS if getattr(st, k) is not None}
        case = dataclasses.replace(MiuraCase(theta_deg=theta_deg), **given)
        r = run_miura(case)
        secant, tangent = miura_poisson_rows(case, r)
        force, stiff, unloaded = miura_stiffness_rows(case, r)
        tol = MIURA_TOLERANCES
        checks = {
            "poisson_secant_mujoco": abs(secant["err_mujoco"]) <= tol["poisson_secant_mujoco"],
            "poisson_secant_barhinge":
                abs(secant["err_barhinge"]) <= tol["poisson_secant_barhinge"],
            "poisson_tangent_formula": max(abs(tangent["err_mujoco"]),
                                           abs(tangent["err_barhinge"])) <= tol["poisson_tangent"],
            "poisson_mujoco_vs_barhinge":
                abs(secant["mujoco_vs_barhinge"]) <= tol["poisson_mujoco_vs_barhinge"],
            "force_mujoco": abs(force["err_mujoco"]) <= tol["force_mujoco"],
            "force_barhinge": abs(force["err_barhinge"]) <= tol["force_barhinge"],
            "unloaded_force_small": abs(unloaded["mujoco"])
            <= tol["unloaded_force_fraction"] * abs(force["mujoco"]),
            "quasi_static": bool(r["mujoco"]["quasi_static"]["ok"]),
        }
        defaults = type(st)().to_dict()
        ignored = [k for k, v in st.to_dict().items()
                   if k not in _MIURA_SETTINGS and v != defaults.get(k)]
        return _result(name, desc, [secant, tangent, force, stiff, unloaded], checks, st, t0,
                       {"tolerances": tol, "quasi_static": r["mujoco"]["quasi_static"],
                        "settings_not_applied": ignored})

    from origami.validate.result import Case

    return Case(name=name, kind="mechanics", description=desc, run=run, tier="standard",
                family="barhinge_compare")


def _kresling_case():
    name = "barhinge_kresling"
    desc = ("Kresling n=6 bistability: bar-and-hinge energy landscape vs the truss model "
            "(rigid polygons; the MuJoCo sheet is compared in barhinge_kresling_elastic)")

    def run(st):
        import time

        t0 = time.perf_counter()
        rows = kresling_rows()
        checks = {f"{r['quantity'].replace(' ', '_')}_barhinge":
                  abs(r["err_barhinge"]) <= KRESLING_TOLERANCE for r in rows}
        return _result(name, desc, rows, checks, st, t0,
                       {"tolerance": KRESLING_TOLERANCE,
                        "mujoco": "see barhinge_kresling_elastic (this reference has rigid "
                                  "polygons, which the MuJoCo sheet has not)"})

    from origami.validate.result import Case

    return Case(name=name, kind="mechanics", description=desc, run=run, tier="fast",
                family="barhinge_compare")


def cases() -> list:
    """The validation family: ``barhinge_kresling`` (fast), ``barhinge_miura_30``,
    ``barhinge_miura_50`` and ``barhinge_kresling_elastic`` (standard); see the module notes.

    >>> [(c.name, c.tier) for c in cases()]  # doctest: +NORMALIZE_WHITESPACE
    [('barhinge_kresling', 'fast'), ('barhinge_miura_30', 'standard'),
     ('barhinge_miura_50', 'standard'), ('barhinge_kresling_elastic', 'standard')]
    """
    from origami.validate.barhinge_kresling import kresling_elastic_case

    return [_kresling_case(), _miura_case(30.0), _miura_case(50.0), kresling_elastic_case()]


def format_rows(rows: list) -> str:
    """A plain-text table of comparison rows (relative errors in %)."""
    def num(v):
        return "-" if v is None else f"{v:.6g}"

    def pct(v):
        return "-" if v is None else f"{100 * v:+.3f}%"

    head = ("case", "quantity", "unit", "analytic", "mujoco", "barhinge", "err mujoco",
            "err barhinge", "mujoco vs bh")
    lines = ["\t".join(head)]
    for r in rows:
        lines.append("\t".join([r["case"], r["quantity"], r["unit"], num(r["analytic"]),
                                num(r["mujoco"]), num(r["barhinge"]), pct(r["err_mujoco"]),
                                pct(r["err_barhinge"]), pct(r["mujoco_vs_barhinge"])]))
        lines.append("\t  reason: " + r["reason"])
    return "\n".join(lines)


def main(argv=None) -> int:
    """``python -m origami.validate.barhinge_compare [--json PATH]``: print the rows."""
    import argparse
    import json

    from origami.atomic import atomic_write_text

    ap = argparse.ArgumentParser(description="MuJoCo sheet vs bar-and-hinge vs analytic")
    ap.add_argument("--json", default=None, help="also write the rows to this JSON file")
    args = ap.parse_args(argv)
    rows = comparison_rows()
    print(format_rows(rows))
    if args.json:
        atomic_write_text(args.json, json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
