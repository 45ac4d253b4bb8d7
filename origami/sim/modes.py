"""Soft modes of a compiled sheet: the stiffness spectrum and its near-zero modes.

The stiffness of the simulated sheet about a state ``q`` (qvel = 0) has two parts:

* the edge-length constraints (``<equality><flex>``), which MuJoCo enforces as soft
  constraints.  Near a state satisfying them (``r = 0``, qvel = 0, no other force) the
  constraint force is ``f = (A + R)^{-1} aref`` with ``A = J M^{-1} J^T``, ``R`` the
  regulariser (``d.efc_R``) and the reference acceleration ``aref = -kappa r`` linear in
  the violation (``kappa`` follows from solref, the impedance and the integrator; it is
  measured from ``d.efc_aref``), so the linearised generalised force is ``-K_c dq`` with

      K_c = kappa J^T (A + R)^{-1} J

  (one ``kappa`` because every edge row has the same solref and impedance; checked against
  finite differences of ``qfrc_constraint`` in the tests).  ``ker K_c = ker
  J``: the infinitesimal isometries of the bar framework -- the same space as ``ker R`` of
  :mod:`origami.kinematics.rigidity`, here from MuJoCo's own Jacobian;
* the flex elasticity (face bending; fold bending is zero for free folds), whose Hessian
  ``K_b = -d qfrc_spring / dq`` is taken by central finite differences of ``mj_forward``.

The soft modes are the near-zero eigenvalues of the mass-normalised stiffness
``M^{-1/2} K M^{-1/2}`` (squared angular frequencies, rad^2/s^2).  ``K_c`` alone gives the
isometries of the triangulated sheet (the counting theory's ``V_b + 3`` generic,
``V_b + V_i + 3`` flat); ``K_c + K_b`` keeps the faces that have panel diagonals planar
(the count ``planar_faces_isometries``).  Since both are positive semi-definite,
``ker(K_c + K_b) = ker K_c  cap  ker K_b``: the full count is taken on ``Z^T K_b Z`` with
``Z`` an orthonormal basis of the near-kernel of ``K_c``, each spectrum judged on its own
scale (face bending may be 1e9 times stiffer than the soft edge constraints, so a single
relative threshold over the summed spectrum counts constraint modes as zero).  Both
include the six rigid-body motions when no vertex is pinned.

The linearisation assumes no prestress (every fold free, or springs at rest in a flat
state).  MuJoCo's bending is not force-free at a *folded* rest shape: it exerts zero torque
about the fold but self-equilibrated in-plane forces of order ``k (1 - cos theta0) / h``
(measured in the tests), which the edge constraints carry; the stiffness of such a state
also has a geometric part from the constraint forces, which is not included.

Counting uses the spectral gap: the eigenvalues are sorted and the count is placed at the
largest ratio ``lambda_{i+1} / lambda_i`` among the eigenvalues that are still tiny
(``lambda_i <= zero_rtol * lambda_max``), so the answer does not depend on a fixed
threshold; a gap below ``min_gap`` is flagged as ambiguous.

Examples
--------
>>> from origami.sim.scene import load_scene
>>> from origami.sim.build import build_model
>>> built = build_model(load_scene({"version": 1, "gravity": [0, 0, 0],
...     "pattern": {"library": "degree4_vertex", "params": {"sector_angles": [60, 100, 120, 80]}}}))
>>> res = soft_modes(built)
>>> res.count, res.constraint_count, res.gap > 1e6
(8, 8, True)
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from origami.errors import SimulationError

__all__ = ["ModeSpectrum", "count_near_zero", "soft_modes", "stiffness_matrices"]


@dataclasses.dataclass(frozen=True, eq=False)
class ModeSpectrum:
    """Stiffness spectrum of a compiled sheet and its near-zero-mode counts.

    Attributes
    ----------
    eigenvalues : (n,) float
        Sorted eigenvalues of ``M^{-1/2} (K_c + K_b) M^{-1/2}`` (rad^2/s^2).
    constraint_eigenvalues : (n,) float
        The same for ``K_c`` alone (edge constraints only: bar-framework isometries).
    count : int
        Near-zero modes of the full stiffness (faces kept as stiff as the model keeps them).
    constraint_count : int
        Near-zero modes of the edge constraints alone.
    gap, constraint_gap : float
        Ratio of the first eigenvalue above the count to the last one below it.
    ambiguous : bool
        A gap below ``min_gap``: the count cannot be trusted.
    modes : (n, count) float
        Orthonormal (in mass-weighted coordinates) basis of the near-zero modes.
    method : str
        ``"jacobian"`` (constraint Jacobian + finite-differenced elasticity) or ``"fd"``.
    """

    eigenvalues: np.ndarray
    constraint_eigenvalues: np.ndarray
    count: int
    constraint_count: int
    gap: float
    constraint_gap: float
    ambiguous: bool
    modes: np.ndarray
    method: str

    def to_dict(self) -> dict:
        """JSON-ready summary (spectra as lists)."""
        return {"count": self.count, "constraint_count": self.constraint_count,
                "gap": float(self.gap), "constraint_gap": float(self.constraint_gap),
                "ambiguous": bool(self.ambiguous), "method": self.method,
                "eigenvalues": [float(x) for x in self.eigenvalues],
                "constraint_eigenvalues": [float(x) for x in self.constraint_eigenvalues]}


def count_near_zero(eigenvalues, *, zero_rtol: float = 1e-8, min_gap: float = 1e3):
    """Number of near-zero eigenvalues, placed at the largest spectral gap.

    Parameters
    ----------
    eigenvalues : (n,) float
        Any order; absolute values are used (round-off can make zeros slightly negative).
    zero_rtol : float
        Only eigenvalues up to ``zero_rtol * max`` can be counted as zero.
    min_gap : float
        Gaps smaller than this mark the count as ambiguous.

    Returns
    -------
    count : int
    gap : float
        ``lambda_count / lambda_{count-1}`` (inf when the zeros are exact zeros; the
        largest eigenvalue over the noise floor when nothing is near zero).
    ambiguous : bool

    Examples
    --------
    >>> count_near_zero([1e-15, 3e-16, 2.0, 1.0, 1e-14])
    (3, 100000000000000.0, False)
    >>> count_near_zero([1.0, 2.0, 3.0])
    (0, inf, False)
    """
    w = np.sort(np.abs(np.asarray(eigenvalues, dtype=float)))
    if len(w) == 0:
        return 0, float("inf"), False
    if not np.isfinite(w).all():
        raise SimulationError("the stiffness spectrum contains NaN/Inf")
    top = float(w[-1])
    if top <= 0:
        return len(w), float("inf"), False
    floor = top * np.finfo(float).eps * len(w)  # round-off level: below it all is zero
    small = np.flatnonzero(w <= zero_rtol * top)
    if len(small) == 0:
        return 0, float("inf"), False
    # candidate boundaries: after index i (count = i + 1) for every tiny eigenvalue i
    ratios = np.maximum(w[small + 1], floor) / np.maximum(w[small], floor) if (
        small[-1] + 1 < len(w)) else None
    if ratios is None:  # every eigenvalue is tiny relative to the largest: all near zero
        return len(w), float("inf"), False
    i = int(np.argmax(ratios))
    gap = float(ratios[i])
    return int(small[i] + 1), gap, bool(gap < min_gap)


def _dense_jacobian(m, d) -> np.ndarray:
    if d.nefc == 0:
        return np.zeros((0, m.nv))
    if mujoco.mj_isSparse(m):
        j = np.zeros((d.nefc, m.nv))
        mujoco.mju_sparse2dense(j, d.efc_J, d.efc_J_rownnz, d.efc_J_rowadr, d.efc_J_colind)
        return j
    return np.asarray(d.efc_J).reshape(d.nefc, m.nv).copy()


def stiffness_matrices(model: mujoco.MjModel, qpos=None, *, step: float | None = None,
                       method: str = "jacobian"):
    """Stiffness matrices ``(K_c, K_b, M)`` of a model at ``qpos`` (qvel = 0).

    Parameters
    ----------
    model : mujoco.MjModel
        Not modified (a copy is used for the Jacobian option).
    qpos : (nq,) float, optional
        State (default ``qpos0``).
    step : float, optional
        Finite-difference step (m); default ``1e-6`` times the model's extent.
    method : {"jacobian", "fd"}
        ``"jacobian"``: ``K_c`` from the constraint Jacobian (exact), ``K_b`` by finite
        differences of ``qfrc_spring``; ``"fd"``: both by finite differences of
        ``qfrc_spring + qfrc_constraint`` (``K_c`` is then returned as the total minus
        ``K_b``).

    Returns
    -------
    K_c, K_b, M : (nv, nv) float

    Examples
    --------
    >>> from origami.sim.scene import load_scene, _SQUARE_FOLD
    >>> from origami.sim.build import build_model
    >>> m = build_model(load_scene({"version": 1, "pattern": {"fold": _SQUARE_FOLD}})).model
    >>> kc, kb, mass = stiffness_matrices(m)
    >>> kc.shape, bool(np.allclose(kc, kc.T, atol=1e-9 * abs(kc).max()))
    ((12, 12), True)
    """
    if method not in ("jacobian", "fd"):
        raise ValueError(f"method must be 'jacobian' or 'fd', got {method!r}")
    m = model
    d = mujoco.MjData(m)
    q0 = m.qpos0.copy() if qpos is None else np.array(qpos, dtype=float).reshape(m.nq)
    if not np.isfinite(q0).all():
        raise SimulationError("stiffness_matrices: qpos contains NaN/Inf")
    nv = m.nv
    d.qpos[:] = q0
    d.qvel[:] = 0.0
    mujoco.mj_forward(m, d)
    if step is None:
        ext = float(m.stat.extent) if m.stat.extent > 0 else 1.0
        step = 1e-6 * ext
    mass = np.zeros((nv, nv))
    mujoco.mj_fullM(m, d, mass)
    kb = np.zeros((nv, nv))
    kt = np.zeros((nv, nv))
    for i in range(nv):
        out = []
        for sgn in (1.0, -1.0):
            d.qpos[:] = q0
            d.qpos[i] += sgn * step
            mujoco.mj_forward(m, d)
            out.append((d.qfrc_spring.copy(), d.qfrc_constraint.copy()))
        kb[:, i] = -(out[0][0] - out[1][0]) / (2 * step)
        if method == "fd":
            kt[:, i] = -(out[0][0] + out[0][1] - out[1][0] - out[1][1]) / (2 * step)
    d.qpos[:] = q0
    mujoco.mj_forward(m, d)
    kb = 0.5 * (kb + kb.T)
    if method == "fd":
        kc = 0.5 * (kt + kt.T) - kb
        return kc, kb, mass
    eq_rows = np.flatnonzero(np.asarray(d.efc_type) == int(mujoco.mjtConstraint.mjCNSTR_EQUALITY))
    j = _dense_jacobian(m, d)[eq_rows]
    if len(j) == 0:
        return np.zeros((nv, nv)), kb, mass
    r = np.asarray(d.efc_R)[eq_rows]
    a = j @ np.linalg.solve(mass, j.T)
    gain = _aref_gain(m, d, q0, step)
    kc = gain * (j.T @ np.linalg.solve(a + np.diag(r), j))
    kc = 0.5 * (kc + kc.T)
    return kc, kb, mass


def _aref_gain(m, d, q0, step) -> float:
    """``kappa`` in ``aref = -kappa * efc_pos`` for the edge rows at qvel = 0.

    MuJoCo's reference acceleration of a soft constraint is linear in the violation; its
    gain depends on solref, the impedance and the integrator, so it is measured: the state
    is displaced by ``step`` along a fixed pseudo-random direction and ``kappa`` is the
    least-squares ratio of ``-efc_aref`` to ``efc_pos`` over the equality rows.
    """
    rng = np.random.default_rng(12345)
    dq = rng.standard_normal(m.nv)
    dq *= step / np.linalg.norm(dq)
    try:
        d.qpos[:] = q0
        mujoco.mj_integratePos(m, d.qpos, dq, 1.0)
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        eq = np.asarray(d.efc_type) == int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        pos = np.asarray(d.efc_pos)[eq]
        aref = np.asarray(d.efc_aref)[eq]
    finally:
        d.qpos[:] = q0
        mujoco.mj_forward(m, d)
    den = float(pos @ pos)
    if den <= 0:
        raise SimulationError("cannot measure the edge-constraint gain: no constraint "
                              "violation under a finite-difference displacement")
    return float(-(aref @ pos) / den)


def _normalised(k: np.ndarray, mass: np.ndarray) -> np.ndarray:
    dm = np.diag(mass)
    if np.allclose(mass, np.diag(dm), atol=1e-12 * max(dm.max(), 1e-300)):
        s = 1.0 / np.sqrt(dm)
        return k * np.outer(s, s)
    lc = np.linalg.cholesky(mass)
    li = np.linalg.inv(lc)
    return li @ k @ li.T


def soft_modes(built, qpos=None, *, method: str = "jacobian", zero_rtol: float = 1e-8,
               min_gap: float = 1e3, step: float | None = None) -> ModeSpectrum:
    """Near-zero stiffness modes of a built sheet (fold bending as compiled).

    Parameters
    ----------
    built : origami.sim.build.BuiltModel or mujoco.MjModel
        Build the scene with free folds (``folds.default = free``, the default) to count
        mechanisms; springs make fold modes stiff.
    qpos : (nq,) float, optional
        State (default the compile state, i.e. the scene's start shape).
    method : {"jacobian", "fd"}
        See :func:`stiffness_matrices`.
    zero_rtol, min_gap : float
        See :func:`count_near_zero`.
    step : float, optional
        Finite-difference step.

    Returns
    -------
    ModeSpectrum
    """
    m = built.model if hasattr(built, "model") else built
    kc, kb, mass = stiffness_matrices(m, qpos, step=step, method=method)
    kcn, kbn = _normalised(kc, mass), _normalised(kb, mass)
    wc, vc = np.linalg.eigh(kcn)
    order = np.argsort(np.abs(wc))
    wc, vc = wc[order], vc[:, order]
    wt = np.linalg.eigvalsh(kcn + kbn)
    n_c, gap_c, amb_c = count_near_zero(wc, zero_rtol=zero_rtol, min_gap=min_gap)
    # The soft modes of K_c + K_b lie in ker K_c (both are PSD): count them on the
    # projection Z^T K_b Z onto the constraint kernel, with the bending spectrum's own scale.
    # Counting the full spectrum against its largest eigenvalue (face bending can be 1e9
    # times stiffer than MuJoCo's soft edge constraints) called every constraint mode
    # "near zero": hypar.svg gave 288 soft modes against 101 bar modes (issue 12).
    z = vc[:, :n_c]
    proj = z.T @ kbn @ z
    wp, vp = np.linalg.eigh(0.5 * (proj + proj.T))
    op = np.argsort(np.abs(wp))
    wp, vp = wp[op], vp[:, op]
    if n_c:
        n_t, gap_t, amb_t = count_near_zero(wp, zero_rtol=zero_rtol, min_gap=min_gap)
    else:
        n_t, gap_t, amb_t = 0, float("inf"), False
    modes = z @ vp[:, :n_t]
    return ModeSpectrum(eigenvalues=np.sort(np.abs(wt)), constraint_eigenvalues=np.sort(
        np.abs(wc)), count=n_t, constraint_count=n_c, gap=gap_t, constraint_gap=gap_c,
        ambiguous=bool(amb_t or amb_c), modes=modes, method=method)
