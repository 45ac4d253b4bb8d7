"""Stiff and extreme cases: stable within a stated error, or a clear SimulationError.

Each :class:`Extreme` runs a validation case (:mod:`origami.validate.cases`) with extreme
settings.  The outcome is one of

``stable``
    The run finished, every recorded number is finite, the faces stayed within the case's
    face-flatness bound (``flatness_bound_deg``, largest change of a dihedral inside a face;
    default :data:`FLATNESS_BOUND_DEG`) and, when the case states an error bound, the
    fold-angle error is within it (``within_bound``);
``bent``
    The run finished with finite numbers, but faces bent beyond the flatness bound: the
    rigid-face assumption of the theory failed, so no accuracy is claimed (a case that
    states an error bound and ends ``bent`` is a failure);
``refused``
    The run stopped with the package's :class:`~origami.errors.SimulationError` (message
    naming the step, the time and a remedy);
``rejected``
    The scene could not be built (another :class:`~origami.errors.OrigamiError`, e.g. MuJoCo
    rejecting the model): a clear error, but the case was not simulated;
``garbage``
    NaN/Inf in the results, or another exception: never acceptable.

An error bound of ``None`` means the theory does not claim the case (for example faces so
thin that they bend under the drive: the ideal-origami assumption of rigid faces fails,
which the face flatness shows, and the status says ``bent``); such a case must still be
finite or refused.

:func:`stability_sweep` steps one case over a list of timesteps per integrator and reports
where each integrator stops being stable and where it stops being accurate.

Examples
--------
>>> r = run_extreme("size_1cm")
>>> r.status, r.within_bound
('stable', True)
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from origami.errors import OrigamiError
from origami.validate.cases import CASES, run_case
from origami.validate.result import CaseResult
from origami.validate.settings import Settings, as_settings

__all__ = ["EXTREMES", "FLATNESS_BOUND_DEG", "Extreme", "ExtremeResult", "run_extreme",
           "stability_sweep"]

#: Default face-flatness bound (degrees): largest change of a dihedral angle inside a face
#: for which a run still counts as a rigid-face run (``stable``); beyond it ``bent``.
FLATNESS_BOUND_DEG = 1.0


@dataclasses.dataclass(frozen=True)
class Extreme:
    """An extreme variant of a validation case.

    Attributes
    ----------
    name, description : str
    case : str
        The validation case it runs.
    settings : dict
        :class:`~origami.validate.cases.Settings` overrides.
    bound_deg : float or None
        Stated fold-angle error bound when stable (None: no accuracy claim).
    slow : bool
        Too long for the default tests.
    flatness_bound_deg : float
        Face-flatness bound (degrees) of a ``stable`` run; beyond it the run is ``bent``.
    """

    name: str
    description: str
    case: str
    settings: dict
    bound_deg: float | None = 0.5
    slow: bool = False
    flatness_bound_deg: float = FLATNESS_BOUND_DEG


@dataclasses.dataclass(eq=False)
class ExtremeResult:
    """Outcome of an extreme case (see the module docstring for ``status``)."""

    name: str
    case: str
    description: str
    status: str
    bound_deg: float | None
    within_bound: bool | None
    max_error_deg: float | None
    rms_error_deg: float | None
    max_strain: float | None
    max_flatness_deg: float | None
    wall_time_s: float
    steps: int
    error: str | None
    settings: dict
    result: CaseResult | None = dataclasses.field(default=None, repr=False)
    flatness_bound_deg: float | None = None

    @property
    def acceptable(self) -> bool:
        """Stable within its bounds, refused with a clear error, or bent where no accuracy
        is claimed; never rejected or garbage."""
        if self.status == "stable":
            return self.within_bound is not False
        if self.status == "bent":
            return self.bound_deg is None
        return self.status == "refused"

    def to_dict(self) -> dict:
        """JSON-ready dict (without the full case result)."""
        out = {k: getattr(self, k) for k in (
            "name", "case", "description", "status", "bound_deg", "within_bound",
            "max_error_deg", "rms_error_deg", "max_strain", "flatness_bound_deg",
            "max_flatness_deg", "wall_time_s", "steps", "error", "settings", "acceptable")}
        for k in ("max_error_deg", "rms_error_deg", "max_strain", "max_flatness_deg"):
            v = out[k]
            out[k] = None if v is None or not math.isfinite(v) else float(v)
        return out


def _finite_series(r: CaseResult) -> bool:
    for v in r.series.values():
        a = np.asarray(v, dtype=float)
        if a.size and not np.isfinite(a).all():
            return False
    for v in (r.max_error_deg, r.rms_error_deg, r.max_strain, r.max_flatness_deg):
        if v is not None and not math.isfinite(v):
            return False
    return True


def _list() -> list:
    d4 = "degree4_flat_b0"
    mi = "miura_2x2"
    out = []
    # Young's modulus: face bending stiffness (Miura quads have panel diagonals)
    # (below ~1e8 Pa the 0.3 mm faces bend under the drive: no accuracy claim)
    for e, bound in ((1e3, None), (1e6, None), (1e9, 0.5), (1e12, 0.5)):
        out.append(Extreme(f"young_{e:.0e}".replace("+", ""), f"Miura 2x2, E = {e:.0e} Pa",
                           mi, {"young": e}, bound))
    # thickness down to 1e-5 of the sheet size (0.1 m): masses and face bending shrink
    for rel, bound in ((1e-3, 0.5), (1e-4, 0.5), (1e-5, 0.5)):
        out.append(Extreme(f"thickness_{rel:.0e}".replace("-0", "-"),
                           f"degree-4 vertex, thickness {rel:g} x size", d4,
                           {"thickness": rel * 0.1}, bound))
    out.append(Extreme("thickness_1e-5_miura", "Miura 2x2, thickness 1e-5 x size (faces "
                       "bend: no accuracy claim)", mi, {"thickness": 1e-6}, None))
    # vertex masses down to 1e-6 kg (density scaled; the 0.1 m vertex has ~2e-4 kg)
    for m_target in (1e-4, 1e-6):
        dens = 800.0 * m_target / 2.0e-4
        out.append(Extreme(f"mass_{m_target:.0e}".replace("-0", "-"),
                           f"degree-4 vertex, lightest vertex ~{m_target:g} kg", d4,
                           {"density": dens}, 0.5))
    # sheet sizes from millimetres to metres
    for size, bound in ((1e-3, 0.5), (1e-2, 0.5), (1.0, 0.5)):
        name = {1e-3: "size_1mm", 1e-2: "size_1cm", 1.0: "size_1m"}[size]
        out.append(Extreme(name, f"degree-4 vertex, sheet size {size:g} m", d4,
                           {"size": size}, bound))
    out.append(Extreme("size_1m_miura", "Miura 2x2 of 0.3 mm card, 1 m: faces bend under the "
                       "drive (no accuracy claim)", mi, {"size": 1.0}, None))
    # near flat and near fully folded
    out.append(Extreme("near_flat", "degree-4 vertex driven 0.1..5 degrees", "near_flat", {},
                       0.5))
    # near the flat-folded state the faces nearly coincide and a given edge strain moves the
    # fold angles more (the drive's own prestress strain, ~1e-4, is fixed by the derived
    # step), so the stated bound is 1 degree
    out.append(Extreme("near_folded", "degree-4 vertex driven 170..179 degrees",
                       "near_folded", {}, 1.0))
    # sliver triangles: a 2-degree sector
    # sliver faces: the big sector's triangle (170..178 degrees at the vertex) is nearly
    # degenerate, so its edge constraints hold its shape only to second order
    out.append(Extreme("sliver_10", "degree-4 vertex (10, 100, 170, 80): 170-degree sliver",
                       "sliver_10", {}, 0.5))
    out.append(Extreme("sliver_5", "degree-4 vertex (5, 100, 175, 80): 175-degree sliver",
                       "sliver_5", {}, 2.0))
    out.append(Extreme("sliver_2", "degree-4 vertex (2, 100, 178, 80): 178-degree sliver "
                       "(the sliver face is not held rigid: no accuracy claim)", "sliver_2",
                       {}, None))
    # very stiff fold springs with large rest angles (self-folding)
    out.append(Extreme("stiff_springs_derived", "self-folding, springs 50x stiffer (omega "
                       "1000 rad/s), rest angles up to 100 deg, derived timestep",
                       "self_folding", {"spring_omega": 1000.0}, 0.5))
    out.append(Extreme("stiff_springs_170", "self-folding, springs omega 1000 rad/s, rest "
                       "angles along branch 1 up to 170 deg, derived timestep",
                       "self_folding_170", {"spring_omega": 1000.0}, 0.5))
    out.append(Extreme("stiff_springs_2ms", "self-folding, springs omega 1000 rad/s with a "
                       "fixed 2 ms step (omega dt = 2)", "self_folding",
                       {"spring_omega": 1000.0, "timestep": 2e-3}, 0.5))
    # large timesteps
    for dt, bound in ((1e-2, None), (1e-1, None)):
        out.append(Extreme(f"timestep_{dt:g}", f"degree-4 vertex, dt = {dt:g} s (drive "
                           "coarsely resolved: no accuracy claim)", d4,
                           {"timestep": dt}, bound))
    out.append(Extreme("euler_2ms", "degree-4 vertex, Euler integrator, dt = 2 ms (stability "
                       "only: no accuracy claim, the error is reported)", d4,
                       {"integrator": "euler", "timestep": 2e-3}, None))
    return out


#: Extreme cases by name.
EXTREMES: dict = {x.name: x for x in _list()}


def _degree4_nearest_branch(res: CaseResult, sectors) -> None:
    """Replace the errors by those against the nearer branch at each sample.

    Near the flat state (and for sliver faces) the two branches are closer than the sheet's
    compliance can tell, and the simulation follows the branch the drive prefers; what is
    checked then is that it is on *a* rigid-folding branch.  ``extra`` keeps the error
    against the prescribed branch and says whether the sheet switched.
    """
    from origami.kinematics.vertex import degree4_fold_angles
    from origami.validate.compare import angle_errors

    if res.error is not None or "predicted_deg" not in res.series:
        return
    s = np.radians(sectors)
    drv = np.radians(res.series["driving_deg"][:, 0])
    sim = np.radians(res.series["simulated_deg"])
    errs = []
    for b in (0, 1):
        pred = degree4_fold_angles(s, np.clip(drv, -2 * np.pi + 1e-12, 2 * np.pi), 0, b)
        errs.append(np.abs(angle_errors(sim, pred[:, 1:])["error_deg"]).max(axis=1))
    errs = np.array(errs)  # (2, S), NaN where a branch does not reach the angle
    nearest = np.nanmin(np.where(np.isnan(errs), np.inf, errs), axis=0)
    res.extra["error_prescribed_branch_deg"] = res.max_error_deg
    res.extra["branch_switched"] = bool(np.nanargmin(np.where(np.isnan(errs[:, -1]), np.inf,
                                                              errs[:, -1])) != int(
        res.case[-1]) if res.case[-1] in "01" else False)
    res.extra["final_branch"] = int(np.argmin(np.where(np.isnan(errs[:, -1]), np.inf,
                                                       errs[:, -1])))
    res.max_error_deg = float(nearest.max())
    res.rms_error_deg = float(np.sqrt(np.mean(nearest**2)))


def _extra_case(name: str, st: Settings) -> CaseResult:
    """Cases that need other motions than the registry's (degree-4, prescribed branch 0)."""
    from origami.validate.degree4 import degree4_motion
    from origami.validate.harness import run_motion
    from origami.validate.selffold import run_self_folding, tangent_rest

    if name == "self_folding_170":
        return run_self_folding(st, "self-folding, rest angles up to 170 deg",
                                rest_deg=tangent_rest(1, 170.0), name=name)
    specs = {"near_flat": ((60.0, 100.0, 120.0, 80.0), 0, 0.1, 5.0, 1.0),
             "near_folded": ((60.0, 100.0, 120.0, 80.0), 0, 170.0, 179.0, 1.0),
             "sliver_10": ((10.0, 100.0, 170.0, 80.0), 0, 10.0, 120.0, 2.0),
             "sliver_5": ((5.0, 100.0, 175.0, 80.0), 0, 10.0, 120.0, 2.0),
             "sliver_2": ((2.0, 100.0, 178.0, 80.0), 0, 10.0, 120.0, 2.0)}
    sectors, branch, lo, hi, tdrive = specs[name]
    mo = degree4_motion(f"{name}_b{branch}", sectors, branch, start_deg=lo, end_deg=hi,
                        drive_time=tdrive)
    res = run_motion(mo, st, tolerance=0.5)
    _degree4_nearest_branch(res, sectors)
    return res


def run_extreme(name: str, *, settings: Settings | dict | None = None) -> ExtremeResult:
    """Run one extreme case (``settings`` add to / override the case's own).

    Returns
    -------
    ExtremeResult
        ``status`` is ``stable``, ``refused`` (SimulationError) or ``garbage``.
    """
    from origami.errors import SceneError

    if name not in EXTREMES:
        raise SceneError(f"unknown extreme case {name!r}; cases: {', '.join(EXTREMES)}",
                         key="case")
    x = EXTREMES[name]
    st = dict(x.settings)
    if isinstance(settings, Settings):
        settings = settings.to_dict()
    st.update(settings or {})
    t0 = time.perf_counter()
    err = None
    res = None
    try:
        if x.case in CASES:
            res = run_case(x.case, settings=st)
        else:
            res = _extra_case(x.case, as_settings(st))
        err = res.error
    except OrigamiError as exc:  # a clear error of the package (e.g. MuJoCo rejected it)
        return ExtremeResult(name, x.case, x.description, "rejected", x.bound_deg, None, None,
                             None, None, None, time.perf_counter() - t0, 0,
                             f"{type(exc).__name__}: {exc}", st,
                             flatness_bound_deg=x.flatness_bound_deg)
    except Exception as exc:  # anything else is garbage
        return ExtremeResult(name, x.case, x.description, "garbage", x.bound_deg, None, None,
                             None, None, None, time.perf_counter() - t0, 0,
                             f"{type(exc).__name__}: {exc}", st,
                             flatness_bound_deg=x.flatness_bound_deg)
    finite = _finite_series(res)
    if not finite:
        status = "garbage"
    elif err is not None:
        status = "refused"
    elif res.max_flatness_deg is None or res.max_flatness_deg > x.flatness_bound_deg:
        status = "bent"
    else:
        status = "stable"
    within = None
    if status in ("stable", "bent") and x.bound_deg is not None:
        within = (status == "stable" and res.max_error_deg is not None
                  and res.max_error_deg <= x.bound_deg)
    return ExtremeResult(name, x.case, x.description, status, x.bound_deg, within,
                         res.max_error_deg, res.rms_error_deg, res.max_strain,
                         res.max_flatness_deg, time.perf_counter() - t0, res.steps, err, st,
                         res, flatness_bound_deg=x.flatness_bound_deg)


def stability_sweep(case: str = "miura_2x2", timesteps=(1e-4, 3e-4, 1e-3, 3e-3, 1e-2),
                    integrators=("discrete", "euler"), *, settings: dict | None = None,
                    bound_deg: float = 0.5) -> list[dict]:
    """Run ``case`` at each timestep with each integrator; one row per run.

    Returns
    -------
    list of dict
        ``integrator, timestep, status, max_error_deg, max_strain, wall_time_s, steps,
        error``; ``status`` is ``stable`` (and ``accurate`` when within ``bound_deg``),
        ``refused`` or ``garbage``.
    """
    rows = []
    for integ in integrators:
        for dt in timesteps:
            st = dict(settings or {})
            st.update(integrator=integ, timestep=float(dt))
            t0 = time.perf_counter()
            try:
                r = run_case(case, settings=st)
                status = ("garbage" if not _finite_series(r) else
                          "refused" if r.error else "stable")
                row = dict(integrator=integ, timestep=float(dt), status=status,
                           accurate=bool(status == "stable" and r.max_error_deg is not None
                                         and r.max_error_deg <= bound_deg),
                           max_error_deg=r.max_error_deg, max_strain=r.max_strain,
                           wall_time_s=time.perf_counter() - t0, steps=r.steps, error=r.error)
            except Exception as exc:  # reported, never hidden
                row = dict(integrator=integ, timestep=float(dt), status="garbage",
                           accurate=False, max_error_deg=None, max_strain=None,
                           wall_time_s=time.perf_counter() - t0, steps=0,
                           error=f"{type(exc).__name__}: {exc}")
            rows.append(row)
    return rows
