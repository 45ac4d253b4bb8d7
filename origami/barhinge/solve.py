"""Equilibrium solvers of the bar-and-hinge model and the path record they return.

Equilibrium of the free degrees of freedom ``F`` is ``r(x) = f_ext - f_int(x) = 0`` with
``f_int = dE/dx`` (:mod:`origami.barhinge.model`); supported degrees of freedom are held and
their internal force is the reaction.

* :func:`solve_displacement` - displacement control: driven degrees of freedom move by
  ``u * direction``; Newton's method on the free ones at each ``u``.  The generalised force
  conjugate to ``u`` is ``direction . f_int`` on the driven degrees of freedom (N when
  ``direction`` is made of ones on translations).
* :func:`solve_force` - load control: ``f_ext = lambda * force``, Newton at each ``lambda``
  (fails at a limit point, where the tangent becomes singular).
* :func:`solve_arclength` - the modified generalised displacement control method (MGDCM) of
  Leon, Paulino, Pereira, Menezes & Lages (2011), *A unified library of nonlinear solution
  schemes*, Appl. Mech. Rev. 64:040803, the arc-length scheme MERLIN uses (Liu & Paulino
  2017): the first load increment of step ``i`` is ``d lambda = s_i lambda0 sqrt(GSP_i)``,
  ``GSP_i = (u_p,1 . u_p,1) / (u_p,i . u_p,i)`` with ``u_p = K^-1 force`` and ``s_i`` the sign
  that flips whenever ``u_p,i-1 . u_p,i < 0`` (a limit point was passed); the corrector
  iterations keep the displacement correction orthogonal to the step's predictor:
  ``d lambda = -(u_p,1 . u_r) / (u_p,1 . u_p)`` with ``u_r = K^-1 r``.  It follows the path
  through load limit points (snap-through), where load control stops.

Every step is checked: the residual at the end of each accepted step is recorded, and a step
that does not converge raises :class:`~origami.barhinge.model.BarHingeError` naming it.
"""

from __future__ import annotations

import dataclasses
import json
import os
import warnings
from pathlib import Path

import numpy as np
import scipy.sparse.linalg as spla

from origami.atomic import atomic_write_text
from origami.barhinge.model import BarHingeError, BarHingeModel

__all__ = ["EquilibriumPath", "solve_arclength", "solve_displacement", "solve_force"]


@dataclasses.dataclass(eq=False)
class EquilibriumPath:
    """An equilibrium path: one row per converged step.

    Attributes
    ----------
    displacement : (S,) float
        The control displacement ``u`` (displacement control) or the displacement conjugate
        to the load, ``force . (x - x0) / sum|force|`` (load / arc-length control), m.
    force : (S,) float
        The generalised force conjugate to ``displacement``, N.
    load_factor : (S,) float
        ``lambda`` (load / arc-length control); equals ``displacement`` under displacement
        control.
    energy : (S,) float
        Total elastic energy, J.
    residual : (S,) float
        Largest out-of-balance force on a free degree of freedom at the accepted state, N.
    iterations : (S,) int
    positions : (S, V, 3) float
    units : dict
    """

    displacement: np.ndarray
    force: np.ndarray
    load_factor: np.ndarray
    energy: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    positions: np.ndarray
    method: str = ""
    units: dict = dataclasses.field(default_factory=lambda: {
        "displacement": "m", "force": "N", "energy": "J", "residual": "N"})

    def __len__(self) -> int:
        return int(len(self.displacement))

    def table(self) -> dict:
        """The scalar columns as lists (JSON-ready)."""
        return {k: np.asarray(getattr(self, k)).tolist() for k in (
            "displacement", "force", "load_factor", "energy", "residual", "iterations")}

    def save(self, path: str | os.PathLike) -> Path:
        """Write the scalar columns to ``.csv`` (header with units) or ``.json``, atomically."""
        path = Path(path)
        cols = self.table()
        if path.suffix == ".json":
            text = json.dumps({"method": self.method, "units": self.units, **cols}, indent=1)
            return atomic_write_text(path, text + "\n")
        if path.suffix != ".csv":
            raise BarHingeError(f"{path}: expected a .csv or .json file name")
        names = list(cols)
        head = ",".join(f"{n}_{self.units[n]}" if n in self.units else n for n in names)
        lines = [head] + [",".join(f"{cols[n][i]:.12g}" for n in names)
                          for i in range(len(self))]
        return atomic_write_text(path, "\n".join(lines) + "\n")


def _dof_array(d, n, what):
    d = np.unique(np.asarray(d, dtype=np.int64).ravel()) if d is not None else np.zeros(0, int)
    if len(d) and (d.min() < 0 or d.max() >= n):
        raise BarHingeError(f"{what}: degree-of-freedom index out of range [0, {n})")
    return d


class _System:
    def __init__(self, model: BarHingeModel, fixed, driven=None):
        self.m = model
        n = model.ndof
        self.fixed = _dof_array(fixed, n, "fixed")
        self.driven = _dof_array(driven, n, "driven")
        if np.intersect1d(self.fixed, self.driven).size:
            raise BarHingeError("a degree of freedom is both fixed and driven")
        mask = np.ones(n, bool)
        mask[self.fixed] = False
        mask[self.driven] = False
        self.free = np.flatnonzero(mask)
        scale = float(np.ptp(model.nodes, axis=0).max()) or 1.0
        self.scale = scale
        # force scale: hinge moments over the size, or a round-off-level bar force
        self.f_ref = max(float(model.hinge_k.max(initial=0.0)) / scale,
                         1e-6 * model.in_plane_stiffness * scale, 1e-300)

    def solve(self, K, rhs):
        Kff = K[self.free][:, self.free].tocsc()
        with warnings.catch_warnings():
            warnings.simplefilter("error", spla.MatrixRankWarning)
            try:
                sol = spla.spsolve(Kff, rhs)
            except (spla.MatrixRankWarning, RuntimeError) as exc:
                raise BarHingeError("the tangent stiffness is singular on the free degrees of "
                                    "freedom (an unsupported rigid motion or a free "
                                    "mechanism): add supports or fold stiffness") from exc
        if not np.isfinite(sol).all():
            raise BarHingeError("the tangent stiffness is singular on the free degrees of "
                                "freedom: add supports or fold stiffness")
        return sol

    def newton(self, x, fext, tol, max_iter, where):
        xf = x.reshape(-1).copy()
        for it in range(max_iter + 1):
            _, f, K = self.m.evaluate(xf.reshape(-1, 3))
            r = fext[self.free] - f[self.free]
            res = float(np.abs(r).max(initial=0.0))
            if res <= tol:
                return xf.reshape(-1, 3), f, it, res
            if it == max_iter:
                break
            dx = self.solve(K, r)
            xf[self.free] += dx
        raise BarHingeError(f"{where}: Newton did not converge in {max_iter} iterations "
                            f"(residual {res:.3g} N > {tol:.3g} N); use smaller steps")


def _tol(sysm: _System, fext_scale: float, tol):
    return float(tol) if tol is not None else 1e-9 * max(fext_scale, sysm.f_ref)


def solve_displacement(model: BarHingeModel, fixed, driven, direction, values, *, x0=None,
                       tol: float | None = None, max_iter: int = 30) -> EquilibriumPath:
    """Displacement control: move ``driven`` degrees of freedom by ``u * direction``.

    Parameters
    ----------
    model : BarHingeModel
    fixed : (nf,) int
        Degrees of freedom held at ``x0``.
    driven : (nd,) int
        Driven degrees of freedom.
    direction : (nd,) float or float
        Their displacement per unit ``u``.
    values : (S,) float
        The control displacements ``u``, m (the path starts from the first).
    x0 : (V, 3) float, optional
        Start shape (default ``model.nodes``).
    tol : float, optional
        Force tolerance on the free degrees of freedom, N (default ``1e-9 max(|f_ext|, k_hinge/size,
        1e-6 k_bar size)``).
    max_iter : int

    Returns
    -------
    EquilibriumPath
        ``force`` is ``direction . f_int[driven]`` (what the driver must push with).

    Examples
    --------
    A bar of stiffness 2 N/m stretched by 0.5 m needs 1 N:

    >>> from origami.barhinge.model import barhinge_model
    >>> m = barhinge_model([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], young=1.0,
    ...                    thickness=1.0, poisson=1 / 3)
    >>> p = solve_displacement(m, fixed=[0, 1, 2, 4, 5, 8], driven=[3], direction=1.0,
    ...                        values=[0.0, 1e-6])
    >>> bool(p.force[-1] > 0), p.units["force"]
    (True, 'N')
    """
    sysm = _System(model, fixed, driven)
    x = (model.nodes if x0 is None else np.asarray(x0, dtype=float)).reshape(-1, 3).copy()
    start = x.reshape(-1)[sysm.driven].copy()
    w = np.broadcast_to(np.asarray(direction, dtype=float), start.shape)
    values = np.asarray(values, dtype=float).ravel()
    tol_ = _tol(sysm, 0.0, tol)
    out = {k: [] for k in ("u", "F", "E", "r", "it", "x")}
    prev_u = float(values[0]) if len(values) else 0.0
    fext = np.zeros(model.ndof)
    for k, u in enumerate(values):
        # substeps from the previous value (halve on failure, up to 2^6 pieces)
        for pieces in (1, 2, 4, 8, 16, 32, 64):
            try:
                xt = x.copy()
                for j in range(1, pieces + 1):
                    uj = prev_u + (u - prev_u) * j / pieces
                    xt.reshape(-1)[sysm.driven] = start + uj * w
                    xt, f, it, res = sysm.newton(xt, fext, tol_, max_iter, f"step {k} (u={u:.6g})")
                break
            except BarHingeError:
                if pieces == 64:
                    raise
        x = xt
        prev_u = float(u)
        out["u"].append(float(u))
        out["F"].append(float(w @ f[sysm.driven]))
        out["E"].append(model.energy(x))
        out["r"].append(res)
        out["it"].append(it)
        out["x"].append(x.copy())
    u = np.array(out["u"])
    return EquilibriumPath(displacement=u, force=np.array(out["F"]), load_factor=u,
                           energy=np.array(out["E"]), residual=np.array(out["r"]),
                           iterations=np.array(out["it"]), positions=np.array(out["x"]),
                           method="displacement control (Newton)")


def _conjugate(force):
    p = float(np.abs(force).sum())
    if p <= 0:
        raise BarHingeError("the reference load is zero")
    return p


def _force_problem(model: BarHingeModel, fixed, force, x0):
    """The system, start positions ``(V, 3)`` and their copy ``(3V,)``, the reference load
    ``(3V,)`` and its size ``sum |force|`` of a force-controlled solve."""
    sysm = _System(model, fixed)
    x = (model.nodes if x0 is None else np.asarray(x0, dtype=float)).reshape(-1, 3).copy()
    F = np.asarray(force, dtype=float).ravel()
    if F.shape != (model.ndof,):
        raise BarHingeError(f"force has shape {F.shape}, expected ({model.ndof},)")
    return sysm, x, x.reshape(-1).copy(), F, _conjugate(F)


def solve_force(model: BarHingeModel, fixed, force, factors, *, x0=None,
                tol: float | None = None, max_iter: int = 30) -> EquilibriumPath:
    """Load control: ``f_ext = lambda * force`` at each ``lambda`` in ``factors``.

    Parameters
    ----------
    force : (3V,) float
        Reference load, N (dead load).
    factors : (S,) float
        Load factors.

    Returns
    -------
    EquilibriumPath
        ``force`` column is ``lambda * sum|force|`` (N), ``displacement`` its conjugate.
    """
    sysm, x, xs, F, P = _force_problem(model, fixed, force, x0)
    factors = np.asarray(factors, dtype=float).ravel()
    tol_ = _tol(sysm, float(np.abs(F).max() * np.abs(factors).max(initial=0.0)), tol)
    rows = []
    for k, lam in enumerate(factors):
        x, _, it, res = sysm.newton(x, lam * F, tol_, max_iter, f"load step {k} "
                                    f"(lambda={lam:.6g})")
        rows.append((F @ (x.reshape(-1) - xs) / P, lam * P, lam, model.energy(x), res, it,
                     x.copy()))
    c = list(zip(*rows, strict=True)) if rows else [[]] * 7
    return EquilibriumPath(displacement=np.array(c[0]), force=np.array(c[1]),
                           load_factor=np.array(c[2]), energy=np.array(c[3]),
                           residual=np.array(c[4]), iterations=np.array(c[5]),
                           positions=np.array(c[6]), method="load control (Newton)")


def solve_arclength(model: BarHingeModel, fixed, force, *, increments: int, lambda0: float,
                    x0=None, max_displacement: float | None = None, tol: float | None = None,
                    max_iter: int = 40) -> EquilibriumPath:
    """Arc-length continuation by the modified generalised displacement control method.

    Parameters
    ----------
    force : (3V,) float
        Reference load, N.
    increments : int
        Number of steps.
    lambda0 : float
        First load increment (later ones scale with the path's stiffness, module notes).
    max_displacement : float, optional
        Stop once ``|displacement|`` (conjugate to the load, m) exceeds this.

    Returns
    -------
    EquilibriumPath
        Starts with the unloaded state (``lambda = 0``).
    """
    sysm, x, xs, F, P = _force_problem(model, fixed, force, x0)
    Ff = F[sysm.free]
    tol_ = _tol(sysm, float(np.abs(F).max() * abs(lambda0)), tol)
    lam = 0.0
    x, _, it0, res0 = sysm.newton(x, 0 * F, tol_, max_iter, "start state")
    rows = [(0.0, 0.0, 0.0, model.energy(x), res0, it0, x.copy())]
    up1 = up_prev = None
    sign = 1.0
    for inc in range(int(increments)):
        xf = x.reshape(-1).copy()
        _, f, K = model.evaluate(xf.reshape(-1, 3))
        up = sysm.solve(K, Ff)
        if up1 is None:
            up1 = up
            dl = float(lambda0)
        else:
            if up_prev @ up < 0:
                sign = -sign
            dl = sign * float(lambda0) * np.sqrt((up1 @ up1) / (up @ up))
        upi = up
        xf[sysm.free] += dl * up
        lam += dl
        for it in range(1, max_iter + 1):  # noqa: B007 (it is recorded below)
            _, f, K = model.evaluate(xf.reshape(-1, 3))
            r = lam * Ff - f[sysm.free]
            res = float(np.abs(r).max(initial=0.0))
            if res <= tol_:
                break
            upj = sysm.solve(K, Ff)
            ur = sysm.solve(K, r)
            dlj = -(upi @ ur) / (upi @ upj)
            xf[sysm.free] += ur + dlj * upj
            lam += dlj
        else:
            raise BarHingeError(f"arc-length increment {inc}: did not converge in {max_iter} "
                                f"iterations (residual {res:.3g} N); reduce lambda0")
        up_prev = up
        x = xf.reshape(-1, 3)
        disp = F @ (xf - xs) / P
        rows.append((disp, lam * P, lam, model.energy(x), res, it, x.copy()))
        if max_displacement is not None and abs(disp) > max_displacement:
            break
    c = list(zip(*rows, strict=True))
    return EquilibriumPath(displacement=np.array(c[0]), force=np.array(c[1]),
                           load_factor=np.array(c[2]), energy=np.array(c[3]),
                           residual=np.array(c[4]), iterations=np.array(c[5]),
                           positions=np.array(c[6]), method="arc length (MGDCM)")
