"""Project a flat pattern onto rigid flat-foldability when it is off by rounding only.

Drawing programs round coordinates.  Origami Simulator's ``miura-ori.svg`` has a Kawasaki
defect of 8.2e-5 rad (alternating sector sums off by half that) and its quad faces no
longer close: on such an overconstrained quad mesh the flat state has no real folding
branch (the vertices are rigid to second order), and the fold slider would fall back to
the simulation.  :func:`project_flat_foldable` moves the vertices by the least amount that
makes the pattern exactly rigid and flat foldable, so that a rigid path exists.

Conditions (derived for this module; tests: ``tests/gui/test_flat_projection.py``):

* Kawasaki at every interior vertex with an even number of folding creases (M, V, U) at
  directions ``phi_0 < ... < phi_{2n-1}`` (counted from a fixed crease of the vertex, so
  the order does not flip as vertices move): ``sum_k (-1)^k a_k = 0`` with sectors
  ``a_k = phi_{k+1} - phi_k``.
* Face closure of a quad mesh: a flat-foldable degree-4 vertex folds with constant
  tangent-half multipliers, ``tan(rho_k / 2) = m_k tan(rho_0 / 2)``
  (closed form from two adjacent sectors and the mountain/valley pairing, as in
  :mod:`origami.kinematics.degree4`: the pair of opposite creases of equal kind folds alike).  A
  face whose corners are all such vertices passes the fold of one of its creases around
  its corners, and it comes back to itself only if ``sum over corners of
  log |m(next crease) / m(previous crease)| = 0``.

The step is Gauss-Newton, least norm (``dx = -J^+ r``), with the Jacobian by central
differences evaluated locally (a vertex moves only the conditions of its own and its
neighbours' stars and of their faces).  Tolerance (scale-aware, :data:`PROJECTION_RTOL`):
a pattern is projected only when its largest residual is at most ``PROJECTION_RTOL``
(radians, or log-multipliers) and no vertex moves by more than ``PROJECTION_RTOL`` times
the shortest crease; anything larger is a design that is not rigidly flat foldable, and
it is left as it is.

Examples
--------
A 4 x 4 Miura-ori with every vertex moved by about 1e-5 of its cell: no longer flat
foldable, and after the projection exactly so again (residuals at rounding level).

>>> import numpy as np
>>> from origami.pattern.library import miura_ori
>>> cp = miura_ori(m=4, n=4)
>>> x = np.array(cp.vertices_coords, dtype=float)
>>> x[:, :2] += 1e-5 * np.random.default_rng(1).standard_normal((len(x), 2))
>>> bad = cp.replace(vertices_coords=x)
>>> bool(np.abs(flatness_residuals(bad)).max() > 1e-5)
True
>>> out, info = project_flat_foldable(bad)
>>> info["projected"], bool(info["residual_after"] < 1e-12), bool(info["moved"] < 1e-4)
(True, True, True)
"""

from __future__ import annotations

from typing import Any

import numpy as np

from origami.errors import KinematicsError
from origami.kinematics.degree4 import flat_foldable_multipliers

__all__ = ["PROJECTION_RTOL", "flatness_residuals", "project_flat_foldable"]

#: Largest residual (rad) and largest vertex move (times the shortest crease) that
#: :func:`project_flat_foldable` treats as the rounding of a file's coordinates.
PROJECTION_RTOL = 1e-3
_FOLDING = ("M", "V", "U")


def _multipliers(s: np.ndarray, label: int) -> np.ndarray | None:
    """:func:`~origami.kinematics.degree4.flat_foldable_multipliers`, or None for a
    straight-line fold (crease 0 does not fold on that branch)."""
    try:
        return flat_foldable_multipliers(np.asarray(s, dtype=float), label)
    except KinematicsError:
        return None


class _Conditions:
    """The conditions of one pattern: stars, faces, and their evaluation at positions x."""

    def __init__(self, cp):
        ev = np.asarray(cp.edges_vertices, dtype=np.int64)
        kinds = np.asarray(cp.edges_assignment)
        boundary = set(ev[kinds == "B"].ravel().tolist())
        ends: dict[int, list[int]] = {}
        self.kind: dict[tuple[int, int], str] = {}
        for (a, b), k in zip(ev.tolist(), kinds.tolist(), strict=True):
            if k in _FOLDING:
                ends.setdefault(a, []).append(b)
                ends.setdefault(b, []).append(a)
                self.kind[(a, b)] = self.kind[(b, a)] = k
        self.stars = {v: np.asarray(w) for v, w in sorted(ends.items())
                      if v not in boundary and len(w) >= 4 and len(w) % 2 == 0}
        self.star_ids = list(self.stars)
        quad = {v for v, w in self.stars.items() if len(w) == 4}
        self.faces = [list(map(int, f)) for f in (cp.faces_vertices or [])
                      if len(f) >= 3 and all(v in quad for v in f)
                      and all((f[i - 1], f[i]) in self.kind for i in range(len(f)))]
        crease = np.isin(kinds, _FOLDING)
        x = np.asarray(cp.vertices_coords, dtype=float)[:, :2]
        self.lmin = float(np.linalg.norm(x[ev[crease, 0]] - x[ev[crease, 1]], axis=1).min()) \
            if crease.any() else 0.0
        # which stars and faces a vertex's coordinates enter
        self.stars_of: dict[int, set[int]] = {}
        for v, w in self.stars.items():
            for u in [v, *w.tolist()]:
                self.stars_of.setdefault(u, set()).add(v)
        self.faces_of: dict[int, set[int]] = {}
        for i, f in enumerate(self.faces):
            for v in f:
                self.faces_of.setdefault(v, set()).add(i)

    @property
    def size(self) -> int:
        return len(self.stars) + len(self.faces)

    def star(self, x: np.ndarray, v: int):
        """Kawasaki residual and tangent-half multipliers (far end -> m) of star ``v``."""
        w = self.stars[v]
        d = x[w] - x[v]
        phi = np.arctan2(d[:, 1], d[:, 0])
        phi = np.mod(phi - phi[0], 2.0 * np.pi)  # from a fixed crease: no reordering
        order = np.argsort(phi)
        phi, w = phi[order], w[order]
        sectors = np.diff(np.append(phi, 2.0 * np.pi))
        sign = np.where(np.arange(len(w)) % 2 == 0, 1.0, -1.0)
        r = float(sign @ sectors)
        mult = None
        if len(w) == 4:
            label = 1 if self.kind[(v, int(w[0]))] == self.kind[(v, int(w[2]))] else 2
            m = _multipliers(sectors, label)
            mult = None if m is None else dict(zip(w.tolist(), m.tolist(), strict=True))
        return r, mult

    def face(self, f: list[int], mults: dict[int, dict | None]) -> float:
        total = 0.0
        for i, v in enumerate(f):
            m = mults.get(v)
            if m is None:
                return 0.0
            a, b = m[f[i - 1]], m[f[(i + 1) % len(f)]]
            if a == 0.0 or b == 0.0:
                return 0.0
            total += float(np.log(abs(b / a)))
        return total

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        stars = {v: self.star(x, v) for v in self.star_ids}
        mults = {v: s[1] for v, s in stars.items()}
        return np.array([stars[v][0] for v in self.star_ids]
                        + [self.face(f, mults) for f in self.faces])

    def jacobian(self, x: np.ndarray, h: float) -> np.ndarray:
        n_s = len(self.star_ids)
        index = {v: i for i, v in enumerate(self.star_ids)}
        jac = np.zeros((self.size, 2 * len(x)))
        for u in sorted(set(self.stars_of) | set(self.faces_of)):
            sts = self.stars_of.get(u, set())
            fcs = set(self.faces_of.get(u, set()))
            for v in sts:
                fcs |= self.faces_of.get(v, set())
            for c in range(2):
                vals = []
                for sgn in (1.0, -1.0):
                    xp = x.copy()
                    xp[u, c] += sgn * h
                    ev = {v: self.star(xp, v) for v in sts}
                    mults = {}
                    for f in fcs:
                        for v in self.faces[f]:
                            if v not in mults:
                                mults[v] = ev[v][1] if v in ev else self.star(xp, v)[1]
                    vals.append(({v: ev[v][0] for v in sts},
                                 {f: self.face(self.faces[f], mults) for f in fcs}))
                for v in sts:
                    jac[index[v], 2 * u + c] = (vals[0][0][v] - vals[1][0][v]) / (2 * h)
                for f in fcs:
                    jac[n_s + f, 2 * u + c] = (vals[0][1][f] - vals[1][1][f]) / (2 * h)
        return jac


def flatness_residuals(cp) -> np.ndarray:
    """(N,) float: the Kawasaki residuals of the interior vertices (rad), then the face
    closure residuals of the quad faces (log multipliers); all zero for a rigidly flat
    foldable pattern."""
    cond = _Conditions(cp)
    return cond.evaluate(np.asarray(cp.vertices_coords, dtype=float)[:, :2])


def project_flat_foldable(cp, *, rtol: float = PROJECTION_RTOL, max_iter: int = 12,
                          atol: float = 1e-13) -> tuple[Any, dict[str, Any]]:
    """The nearest rigidly flat-foldable pattern, when ``cp`` is off by rounding only.

    Parameters
    ----------
    cp : CreasePattern
        Flat pattern (the first two coordinates move).
    rtol : float
        Largest residual and largest vertex move (times the shortest crease) accepted.
    max_iter : int
    atol : float
        Residual the Gauss-Newton iteration stops at.

    Returns
    -------
    cp : CreasePattern
        The projected pattern (``cp`` itself when nothing was done).
    info : dict
        ``projected`` (bool), ``residual_before``, ``residual_after``, ``moved`` (largest
        vertex move, length units), ``conditions`` (how many) and ``reason`` when not
        projected.
    """
    x0 = np.asarray(cp.vertices_coords, dtype=float)
    cond = _Conditions(cp)
    info: dict[str, Any] = {"projected": False, "conditions": cond.size, "moved": 0.0}
    if not cond.size:
        info.update(residual_before=0.0, residual_after=0.0, reason="no interior fold vertex")
        return cp, info
    x = x0[:, :2].copy()
    r = cond.evaluate(x)
    before = after = float(np.abs(r).max())
    info.update(residual_before=before, residual_after=before)
    if before <= atol:
        info["reason"] = "already flat foldable"
        return cp, info
    if before > rtol:
        info["reason"] = (f"flat-foldability residual {before:.3g} exceeds {rtol:g}: not a "
                          "rounding error")
        return cp, info
    h = 1e-6 * cond.lmin
    for _ in range(max_iter):
        dx = -np.linalg.lstsq(cond.jacobian(x, h), r, rcond=None)[0]
        x = x + dx.reshape(-1, 2)
        r = cond.evaluate(x)
        after = float(np.abs(r).max())
        if after <= atol:
            break
    moved = float(np.linalg.norm(x - x0[:, :2], axis=1).max())
    info.update(residual_after=after, moved=moved)
    if after > 1e3 * atol:
        info["reason"] = f"the projection did not converge (residual {after:.3g})"
        return cp, info
    if moved > rtol * cond.lmin:
        info["reason"] = (f"the projection moves a vertex by {moved:.3g}, more than {rtol:g} "
                          f"of the shortest crease ({cond.lmin:.3g})")
        return cp, info
    out = x0.copy()
    out[:, :2] = x
    info["projected"] = True
    return cp.replace(vertices_coords=out), info
