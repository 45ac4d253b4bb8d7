"""The bar-and-hinge model: assembly from a crease pattern, energy, internal force, tangent.

A sheet is reduced to its vertices (3 translational degrees of freedom each), *bars* along
every edge of a triangulation of its faces (stretching and shear of the panels; or, with
``in_plane="cst"``, exact plane-stress constant-strain triangles,
:mod:`origami.barhinge.membrane`), *fold
hinges* on the creases and *panel-bending hinges* on the diagonals that split a panel
(Schenk & Guest 2011; Filipov et al. 2017; Liu & Paulino 2017).  The stiffness laws and their
sources are in :mod:`origami.barhinge.laws`, the element derivatives in
:mod:`origami.barhinge.elements`.

The total energy ``E(x)`` is the sum of the bar (or membrane) and hinge energies; the internal
force is
``f(x) = dE/dx`` (3V,) and the tangent stiffness ``K(x) = d2E/dx2`` (a ``scipy.sparse``
CSR matrix), both assembled from the exact element derivatives.  Degrees of freedom are
ordered ``(x0, y0, z0, x1, ...)``.

>>> from origami.kinematics.miura import miura_pattern
>>> m = model_from_pattern(miura_pattern(1, 1), young=1e9, thickness=1e-3, poisson=0.3,
...                        fold_stiffness=0.1)
>>> m.num_vertices, len(m.bars), int((m.hinge_kind == "fold").sum()), int(
...     (m.hinge_kind == "panel").sum())
(9, 16, 4, 4)
>>> float(m.energy(m.nodes))
0.0
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp

from origami.barhinge.elements import bar_terms, dihedral_angles, dihedral_terms
from origami.barhinge.laws import (
    fold_moment,
    panel_bending_stiffness,
    triangle_bar_stiffness,
)
from origami.barhinge.membrane import EDGE_PAIRS, cst_matrices, cst_terms
from origami.errors import OrigamiError
from origami.tolerances import DEGENERACY_RTOL, scaled

__all__ = ["BarHingeError", "BarHingeModel", "barhinge_model", "model_from_pattern"]


class BarHingeError(OrigamiError, ValueError):
    """A bar-and-hinge model cannot be built or solved (names the element and the remedy)."""


@dataclasses.dataclass(frozen=True, eq=False)
class BarHingeModel:
    """Arrays of a bar-and-hinge model (thin container; the physics is in plain functions).

    Attributes
    ----------
    nodes : (V, 3) float
        Reference (stress-free for the bars) positions, m.
    triangles : (T, 3) int
        The triangulated panels.
    bars : (B, 2) int;  bar_k : (B,) N/m;  bar_rest : (B,) m
    hinges : (H, 4) int
        ``(a, b, c, d)``, see :mod:`origami.barhinge.elements`.
    hinge_k : (H,) N m/rad;  hinge_rest : (H,) rad (valley +)
    hinge_kind : (H,) str
        ``"fold"`` or ``"panel"``.
    hinge_edge : (H,) int
        The pattern edge of a fold hinge, -1 for a panel diagonal.
    law : str
        Moment law of the fold hinges (``"linear"``, ``"cosine"``, ``"enhanced"``); panel
        hinges are linear.
    limit : float
        ``rho1`` of the enhanced law, rad.
    bar_residual : float
        Largest per-triangle mismatch of the bar law (see ``laws.triangle_bar_stiffness``);
        0 with ``in_plane="cst"``.
    in_plane : str
        ``"bars"`` (the bars carry stretching and shear) or ``"cst"`` (no bars: every
        triangle is a plane-stress constant-strain membrane, :mod:`origami.barhinge.membrane`).
    cst_q : (T, 3, 3) float or None
        The membrane matrices ``Q`` of the triangles (``in_plane="cst"``), N/m^3.
    cst_rest_sq : (T, 3) float or None
        Reference squared edge lengths of the triangles, m^2.
    """

    nodes: np.ndarray
    triangles: np.ndarray
    bars: np.ndarray
    bar_k: np.ndarray
    bar_rest: np.ndarray
    hinges: np.ndarray
    hinge_k: np.ndarray
    hinge_rest: np.ndarray
    hinge_kind: np.ndarray
    hinge_edge: np.ndarray
    law: str = "linear"
    limit: float = float(np.radians(135.0))
    bar_residual: float = 0.0
    in_plane: str = "bars"
    cst_q: np.ndarray | None = None
    cst_rest_sq: np.ndarray | None = None

    @property
    def num_vertices(self) -> int:
        return int(len(self.nodes))

    @property
    def ndof(self) -> int:
        return 3 * self.num_vertices

    @property
    def in_plane_stiffness(self) -> float:
        """The largest in-plane stiffness, N/m: of the bars, or ``max Q l^4 / l^2`` of the
        membrane triangles (a force scale for the solvers' tolerances)."""
        k = float(self.bar_k.max(initial=0.0))
        if self.cst_q is not None and len(self.cst_q):
            k = max(k, float((np.abs(self.cst_q).max(axis=(1, 2))
                              * self.cst_rest_sq.max(axis=1)).max()))
        return k

    def _membrane(self, x, hessian):
        if self.cst_q is None:
            return np.zeros(0), np.zeros((0, 9)), np.zeros((0, 9, 9)) if hessian else None
        return cst_terms(x, self.triangles, self.cst_q, self.cst_rest_sq, hessian=hessian)

    # -- evaluation --------------------------------------------------------------------
    def _x(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float).reshape(-1, 3)
        if x.shape != self.nodes.shape:
            raise BarHingeError(f"positions have shape {x.shape}, expected {self.nodes.shape}")
        if not np.isfinite(x).all():
            bad = int(np.flatnonzero(~np.isfinite(x).all(axis=1))[0])
            raise BarHingeError(f"vertex {bad}: position is NaN/Inf")
        return x

    def fold_angles(self, x) -> np.ndarray:
        """(H,) hinge angles (rad, valley +), unwrapped to the branch nearest the rest angle."""
        rho = dihedral_angles(self._x(x), self.hinges)
        return self.hinge_rest + np.angle(np.exp(1j * (rho - self.hinge_rest)))

    def _hinge_laws(self, rho):
        fold = self.hinge_kind == "fold"
        e = np.empty_like(rho)
        m = np.empty_like(rho)
        s = np.empty_like(rho)
        e[fold], m[fold], s[fold] = fold_moment(rho[fold], self.hinge_rest[fold],
                                                self.hinge_k[fold], law=self.law,
                                                limit=self.limit)
        p = ~fold
        e[p], m[p], s[p] = fold_moment(rho[p], self.hinge_rest[p], self.hinge_k[p])
        return e, m, s

    def energies(self, x) -> dict:
        """``{"bars", "membrane", "folds", "panels", "total"}`` elastic energies, J."""
        x = self._x(x)
        eb, _, _ = bar_terms(x, self.bars, self.bar_k, self.bar_rest)
        em, _, _ = self._membrane(x, False)
        eh, _, _ = self._hinge_laws(self.fold_angles(x))
        fold = self.hinge_kind == "fold"
        out = {"bars": float(eb.sum()), "membrane": float(em.sum()),
               "folds": float(eh[fold].sum()), "panels": float(eh[~fold].sum())}
        out["total"] = out["bars"] + out["membrane"] + out["folds"] + out["panels"]
        return out

    def energy(self, x) -> float:
        """Total elastic energy, J."""
        return self.energies(x)["total"]

    def internal_force(self, x) -> np.ndarray:
        """(3V,) ``dE/dx``, N."""
        return self.evaluate(x, tangent=False)[1]

    def tangent(self, x) -> sp.csr_matrix:
        """(3V, 3V) ``d2E/dx2`` (CSR), N/m."""
        return self.evaluate(x)[2]

    def evaluate(self, x, *, tangent: bool = True):
        """Energy, internal force and (optionally) tangent stiffness in one pass.

        Returns
        -------
        energy : float
        force : (3V,) float
        K : scipy.sparse.csr_matrix or None
        """
        x = self._x(x)
        n = self.ndof
        eb, gb, hb = bar_terms(x, self.bars, self.bar_k, self.bar_rest)
        em, gm, hm = self._membrane(x, tangent)
        raw, gh, hh = dihedral_terms(x, self.hinges, hessian=tangent)
        rho = self.hinge_rest + np.angle(np.exp(1j * (raw - self.hinge_rest)))
        eh, mh, sh = self._hinge_laws(rho)
        if not (np.isfinite(eh).all() and np.isfinite(eb).all()):
            bad = int(np.flatnonzero(~np.isfinite(eh))[0]) if not np.isfinite(eh).all() else -1
            raise BarHingeError(f"hinge {bad}: energy is infinite (a fold closed flat under "
                                "the enhanced law); reduce the load step")
        dof_b = (3 * self.bars[:, :, None] + np.arange(3)).reshape(len(self.bars), 6)
        dof_h = (3 * self.hinges[:, :, None] + np.arange(3)).reshape(len(self.hinges), 12)
        nm = len(em)
        dof_m = (3 * self.triangles[:nm, :, None] + np.arange(3)).reshape(nm, 9)
        f = np.zeros(n)
        np.add.at(f, dof_b, gb)
        np.add.at(f, dof_m, gm)
        np.add.at(f, dof_h, mh[:, None] * gh)
        K = None
        if tangent:
            kh = sh[:, None, None] * gh[:, :, None] * gh[:, None, :] + mh[:, None, None] * hh
            rows = np.concatenate([np.repeat(dof_b, 6, axis=1).ravel(),
                                   np.repeat(dof_m, 9, axis=1).ravel(),
                                   np.repeat(dof_h, 12, axis=1).ravel()])
            cols = np.concatenate([np.tile(dof_b, (1, 6)).ravel(),
                                   np.tile(dof_m, (1, 9)).ravel(),
                                   np.tile(dof_h, (1, 12)).ravel()])
            vals = np.concatenate([hb.ravel(), hm.ravel(), kh.ravel()])
            K = sp.coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()
        return float(eb.sum() + em.sum() + eh.sum()), f, K


# ----------------------------------------------------------------------------- assembly
def _triangulate(x: np.ndarray, faces, tol: float):
    """Split faces into triangles; quads along the shorter diagonal (Filipov's N4B5), larger
    convex polygons as a fan.  Returns triangles and the list of added diagonals."""
    tris, diags = [], []
    for k, f in enumerate(faces):
        f = [int(v) for v in f]
        if len(f) < 3:
            raise BarHingeError(f"face {k}: has {len(f)} vertices, expected >= 3")
        if len(f) == 3:
            tris.append(f)
            continue
        if len(f) == 4:
            d02 = np.linalg.norm(x[f[2]] - x[f[0]])
            d13 = np.linalg.norm(x[f[3]] - x[f[1]])
            if d02 <= d13:
                tris += [[f[0], f[1], f[2]], [f[0], f[2], f[3]]]
                diags.append((f[0], f[2]))
            else:
                tris += [[f[1], f[2], f[3]], [f[1], f[3], f[0]]]
                diags.append((f[1], f[3]))
            continue
        for i in range(1, len(f) - 1):
            tris.append([f[0], f[i], f[i + 1]])
        diags += [(f[0], f[i]) for i in range(2, len(f) - 1)]
    t = np.array(tris, dtype=np.int64)
    n = np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]])
    area2 = np.linalg.norm(n, axis=1)
    if (area2 <= tol).any():
        bad = int(np.flatnonzero(area2 <= tol)[0])
        raise BarHingeError(f"triangle {bad} {t[bad].tolist()} is degenerate (zero area); "
                            "non-convex faces must be triangulated first")
    return t, diags


def barhinge_model(vertices, faces, edges=None, assignment=None, *, young: float,
                   thickness: float, poisson: float = 0.3, fold_stiffness: float = 0.0,
                   fold_k=None, fold_rest=None, law: str = "linear",
                   limit: float = float(np.radians(135.0)),
                   panel_factor: float = 1.0, in_plane: str = "bars") -> BarHingeModel:
    """Build a bar-and-hinge model from vertices and (consistently oriented) faces.

    Parameters
    ----------
    vertices : (V, 3) float
        Positions of the stress-free state of the bars (and, unless ``fold_rest`` is given,
        of the hinges), m.
    faces : sequence of sequences of int
        Panels, consistently oriented (counter-clockwise seen from the same side).
    edges : (E, 2) int, optional
        Pattern edges; with ``assignment`` they mark which interior edges are folds.
    assignment : (E,) str, optional
        FOLD assignments; an interior pattern edge assigned ``F`` (flat) or ``B`` gets a
        panel hinge instead of a fold.  Without edges every interior face edge is a fold.
    young, thickness, poisson : float
        Sheet material: E (Pa), t (m), nu.
    fold_stiffness : float
        Fold stiffness per unit length ``k0``, N m/rad per m (``k = L k0``).
    fold_k : (E,) float, optional
        Stiffness of each pattern edge's fold, N m/rad (overrides ``fold_stiffness``).
    fold_rest : (E,) float, optional
        Rest angles of the pattern edges' folds, rad (valley +); default: their angle in
        ``vertices``.
    law : {"linear", "cosine", "enhanced"}
        Moment law of the folds (:func:`~origami.barhinge.laws.fold_moment`).
    limit : float
        ``rho1`` of the enhanced law, rad.
    panel_factor : float
        Multiplies the panel-bending stiffness (1 = Filipov et al.'s law).
    in_plane : {"bars", "cst"}
        In-plane law of the panels: bars matched to each triangle by non-negative least
        squares (:func:`~origami.barhinge.laws.triangle_bar_stiffness`), or the exact
        plane-stress constant-strain triangle (:mod:`origami.barhinge.membrane`; no bars).

    Returns
    -------
    BarHingeModel

    Examples
    --------
    >>> m = barhinge_model([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], young=1.0,
    ...                    thickness=1.0, poisson=0.3, in_plane="cst")
    >>> len(m.bars), m.cst_q.shape, m.energies(m.nodes * 1.01)["membrane"] > 0
    (0, (1, 3, 3), True)
    """
    x = np.array(vertices, dtype=float)
    if x.ndim != 2 or x.shape[1] not in (2, 3):
        raise BarHingeError(f"vertices have shape {x.shape}, expected (V, 3)")
    if x.shape[1] == 2:
        x = np.column_stack([x, np.zeros(len(x))])
    if not np.isfinite(x).all():
        raise BarHingeError(f"vertex {int(np.flatnonzero(~np.isfinite(x).all(1))[0])}: NaN/Inf")
    if young <= 0 or thickness <= 0 or not -1 < poisson < 0.5:
        raise BarHingeError(f"material must have E > 0, t > 0, -1 < nu < 0.5 (got {young}, "
                            f"{thickness}, {poisson})")
    if in_plane not in ("bars", "cst"):
        raise BarHingeError(f"in_plane must be 'bars' or 'cst', got {in_plane!r}")
    scale = float(np.ptp(x, axis=0).max()) if len(x) else 1.0
    tris, diags = _triangulate(x, faces, scaled(DEGENERACY_RTOL, scale**2))
    # bars from every triangle edge, with the per-triangle stiffness law
    stiff: dict[tuple[int, int], float] = {}
    worst = 0.0
    cst_q = cst_rest = None
    if in_plane == "cst":
        cst_q = cst_matrices(x, tris, young, thickness, poisson)
        cst_rest = np.column_stack([np.einsum("ij,ij->i", x[tris[:, j]] - x[tris[:, i]],
                                              x[tris[:, j]] - x[tris[:, i]])
                                    for i, j in EDGE_PAIRS])
    for t in tris if in_plane == "bars" else ():
        k3, res = triangle_bar_stiffness(x[t], young, thickness, poisson)
        worst = max(worst, res)
        for (i, j), kk in zip(EDGE_PAIRS, k3, strict=True):
            key = (min(t[i], t[j]), max(t[i], t[j]))
            stiff[key] = stiff.get(key, 0.0) + float(kk)
    keys = sorted(stiff)
    bars = np.array(keys, dtype=np.int64).reshape(-1, 2)
    bar_k = np.array([stiff[k] for k in keys])
    bar_rest = np.linalg.norm(x[bars[:, 1]] - x[bars[:, 0]], axis=1)
    # hinges: directed half-edges -> (left triangle apex)
    apex: dict[tuple[int, int], int] = {}
    for k, (a, b, c) in enumerate(tris):
        for u, v, w in ((a, b, c), (b, c, a), (c, a, b)):
            if (u, v) in apex:
                raise BarHingeError(f"faces are not consistently oriented: edge {u}->{v} "
                                    f"repeats (triangle {k})")
            apex[(u, v)] = w
    pattern_edge: dict[tuple[int, int], int] = {}
    if edges is not None:
        for i, (a, b) in enumerate(np.asarray(edges, dtype=np.int64).reshape(-1, 2)):
            pattern_edge[(min(a, b), max(a, b))] = i
    assign = None if assignment is None else np.asarray(assignment)
    diag_set = {(min(a, b), max(a, b)) for a, b in diags}
    hinges, hk, kind, hedge = [], [], [], []
    for (a, b), c in apex.items():
        if a > b or (b, a) not in apex:
            continue
        d = apex[(b, a)]
        key = (a, b)
        L = float(np.linalg.norm(x[b] - x[a]))
        if key in diag_set:
            hinges.append((a, b, c, d))
            hk.append(float(panel_factor * panel_bending_stiffness(
                young, thickness, poisson, np.array([L]))[0]))
            kind.append("panel")
            hedge.append(-1)
            continue
        ei = pattern_edge.get(key, -1)
        if assign is not None and ei >= 0 and assign[ei] in ("F", "B"):
            hinges.append((a, b, c, d))
            hk.append(float(panel_factor * panel_bending_stiffness(
                young, thickness, poisson, np.array([L]))[0]))
            kind.append("panel")
            hedge.append(ei)
            continue
        hinges.append((a, b, c, d))
        kind.append("fold")
        hedge.append(ei)
        if fold_k is not None:
            if ei < 0:
                raise BarHingeError(f"fold hinge {a}-{b} is not a pattern edge; fold_k needs "
                                    "edges")
            hk.append(float(np.asarray(fold_k, dtype=float)[ei]))
        else:
            hk.append(float(fold_stiffness) * L)
    h = np.array(hinges, dtype=np.int64).reshape(-1, 4)
    rest = dihedral_angles(x, h) if len(h) else np.zeros(0)
    hedge_a = np.array(hedge, dtype=np.int64)
    if fold_rest is not None:
        fr = np.asarray(fold_rest, dtype=float)
        sel = (np.array(kind) == "fold") & (hedge_a >= 0)
        rest = rest.copy()
        rest[sel] = fr[hedge_a[sel]]
    hk_a = np.array(hk, dtype=float)
    if (hk_a < 0).any() or not np.isfinite(hk_a).all():
        raise BarHingeError("hinge stiffness must be finite and >= 0")
    return BarHingeModel(nodes=x, triangles=tris, bars=bars, bar_k=bar_k, bar_rest=bar_rest,
                         hinges=h, hinge_k=hk_a, hinge_rest=rest,
                         hinge_kind=np.array(kind, dtype="<U5"), hinge_edge=hedge_a,
                         law=law, limit=float(limit), bar_residual=worst, in_plane=in_plane,
                         cst_q=cst_q, cst_rest_sq=cst_rest)


def model_from_pattern(cp, positions=None, **kw) -> BarHingeModel:
    """:func:`barhinge_model` of a :class:`~origami.pattern.model.CreasePattern`.

    Parameters
    ----------
    cp : CreasePattern
        Needs ``faces_vertices``.
    positions : (V, 3) float, optional
        Reference (stress-free) shape, e.g. a folded state; default the pattern's coordinates.
    **kw
        Passed to :func:`barhinge_model` (``young``, ``thickness``, ...).
    """
    faces = cp.faces_vertices
    if faces is None or len(faces) == 0:
        raise BarHingeError("the pattern has no faces_vertices; compute faces first")
    x = cp.vertices_coords if positions is None else positions
    return barhinge_model(x, faces, cp.edges_vertices, cp.edges_assignment, **kw)
