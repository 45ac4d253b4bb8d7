"""Rigid folding of whole patterns: predictor-corrector continuation in fold-angle space.

The closure system (unknowns, constraints, why vertex closure) is described in
:mod:`origami.kinematics.closure`, the linear algebra in :mod:`origami.kinematics.linalg`.

Continuation
------------
Driven creases follow a prescribed schedule; the other hinge angles are corrected by
minimum-norm Gauss-Newton steps (exact Newton when the driven system is square).  When
the driven system has free directions left (more degrees of freedom than driven folds) the
minimum-norm choice follows the motion that changes the free angles least; the number of
such free directions is reported per step.  A step whose corrector fails is halved; if it
cannot be completed the path stops with :class:`~origami.errors.KinematicsError` (a dead
end or a pattern that does not fold rigidly).  Bifurcations are detected as rank changes of
the closure Jacobian and sign changes of the driven Jacobian's determinant.

:func:`rigid_state` projects given fold angles (e.g. targets read from a file) onto the
closure manifold and returns the folded positions: the way to pre-fold a sheet.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from origami.errors import KinematicsError
from origami.kinematics.closure import ClosureSystem, closure_system, flat_fold_tangents
from origami.kinematics.linalg import (
    DENSE_MAX_HINGES,
    SparseLS,
    lstsq,
    numerical_rank,
    sparse_det,
    use_sparse,
)
from origami.kinematics.positions import (
    positions_from_fold_angles,
    sheet_topology,
)
from origami.kinematics.rank import single_blas_thread
from origami.pattern.model import CreasePattern
from origami.tolerances import CLOSURE_ATOL, LSTSQ_RCOND, RANK_RTOL

__all__ = [
    "DENSE_MAX_HINGES",
    "Bifurcation",
    "ClosureSystem",
    "FoldPath",
    "closure_system",
    "flat_fold_tangents",
    "rigid_fold_path",
    "rigid_state",
]


@dataclasses.dataclass(frozen=True)
class Bifurcation:
    """A singular point met along a path.

    Attributes
    ----------
    step : int
        Index of the path state at (or just after) the singular point.
    parameter : float
        Path parameter there.
    kind : str
        ``"flat state"`` (several branches leave it), ``"rank drop"`` (the closure Jacobian
        loses rank) or ``"determinant sign change"`` (a simple bifurcation crossed between
        two steps of a square driven system).
    rank : int
        Rank of the closure Jacobian at ``step``.
    branches : int
        Number of real branch lines found (flat state only, else 0).
    """

    step: int
    parameter: float
    kind: str
    rank: int
    branches: int = 0


@dataclasses.dataclass(frozen=True)
class FoldPath:
    """A rigid folding path.

    Attributes
    ----------
    parameter : (S,) float
        Path parameter from 0 to 1 (fraction of the drive schedule).
    fold_angles : (S, E) float
        Radians, valley positive; NaN on edges that are not hinges.
    positions : (S, V, 3) float
        Vertex positions (face ``root_face`` fixed).
    residuals : (S,) float
        Largest vertex-closure residual (radians).  At a singular state (the flat state,
        a bifurcation) the fold angles are only determined to about the square root of it.
    position_residuals : (S,) float
        Largest disagreement of a vertex position between its faces (length).
    free_dof : (S,) int
        Directions left free by the drive at each state (0 = the drive fixes the motion).
    bifurcations : tuple of Bifurcation
    tangent : (E,) float or None
        Branch tangent used to leave the flat state.
    """

    parameter: np.ndarray
    fold_angles: np.ndarray
    positions: np.ndarray
    residuals: np.ndarray
    position_residuals: np.ndarray
    free_dof: np.ndarray
    bifurcations: tuple
    tangent: np.ndarray | None


def _schedule(drive, steps, n_edges, start):
    if not drive:
        raise KinematicsError("drive must map at least one edge index to target fold angles")
    sched = {}
    for e, v in drive.items():
        e = int(e)
        if not 0 <= e < n_edges:
            raise KinematicsError(f"edge {e}: driven edge index out of range [0, {n_edges})")
        arr = np.asarray(v, dtype=float)
        if arr.ndim == 0:
            arr = np.linspace(start[e], float(arr), steps + 1)
        elif arr.shape != (steps + 1,):
            raise KinematicsError(
                f"edge {e}: schedule must be a scalar target or have steps + 1 = {steps + 1} "
                f"values, got shape {arr.shape}"
            )
        if not np.isfinite(arr).all():
            raise KinematicsError(f"edge {e}: drive schedule is not finite")
        sched[e] = arr
    return sched


@single_blas_thread
def rigid_fold_path(
    cp: CreasePattern,
    drive: dict,
    *,
    steps: int = 20,
    start: np.ndarray | None = None,
    tangent: np.ndarray | None = None,
    branch: int | None = None,
    signs: np.ndarray | None = None,
    tol: float = CLOSURE_ATOL,
    max_halvings: int = 12,
    root_face: int = 0,
    seed: int = 0,
    method: str = "auto",
) -> FoldPath:
    """Follow the rigid-folding manifold while driving chosen creases.

    Parameters
    ----------
    cp : CreasePattern
        Pattern with counter-clockwise faces (triangles, quads, ...), a topological disk.
        Its coordinates are the reference state (flat or folded).
    drive : dict
        ``{edge_index: target}`` (linear schedule from the start value to ``target``) or
        ``{edge_index: (steps + 1,) schedule}``; radians, valley positive.  A global
        folding parameter is a schedule on one or several creases.
    steps : int
        Number of continuation steps.
    start : (E,) float, optional
        Starting fold angles (must close); default: the reference state's fold angles
        (0 for a flat pattern).
    tangent : (E,) float, optional
        Initial direction when starting at the flat state (NaN/ignored off hinges).
    branch : int, optional
        Index into :func:`flat_fold_tangents` for the drive (when ``tangent`` is not given).
    signs : (E,) float, optional
        Desired sign pattern (+1 valley, -1 mountain, 0 or NaN: any) on hinges, used to
        pick the flat-state branch when ``tangent`` and ``branch`` are not given.
    tol : float
        Closure tolerance (radians).
    max_halvings : int
        How often a failing step may be halved before giving up.
    root_face : int
        Face kept fixed in the positions.
    seed : int
        Seed of the flat-branch search.
    method : {"auto", "dense", "sparse"}
        Linear algebra of the continuation.  ``"dense"``: SVD ranks and LAPACK minimum-norm
        least squares (cubic in the number of hinges; the reference).  ``"sparse"``: the
        closure Jacobian as a sparse matrix, Gauss-Newton steps from a sparse LU of the
        regularised normal equations refined against the exact ones, with the kernel of
        the free columns (the free directions, found by sparse inverse iteration)
        projected out so that the steps are minimum-norm as in the dense path; ranks and
        free directions from the smallest singular values by inverse iteration and a
        Rayleigh-Ritz step on the Jacobian itself (no squared singular values).
        ``"auto"``: sparse above :data:`DENSE_MAX_HINGES` hinges.

    Returns
    -------
    FoldPath

    Raises
    ------
    KinematicsError
        Flat start without a branch choice when several branches exist; no real branch
        along the drive (not rigidly foldable); the corrector failing (dead end or rigid
        pattern); incompatible start.

    Examples
    --------
    A flat-foldable degree-4 vertex driven from flat to 90 degrees on one branch:

    >>> from origami.kinematics.vertex import vertex_pattern, degree4_fold_angles
    >>> s = np.radians([60, 100, 120, 80])
    >>> cp = vertex_pattern(s)
    >>> path = rigid_fold_path(cp, {0: np.pi / 2}, steps=10, signs=[1, -1, -1, -1, 0, 0, 0, 0])
    >>> ref = degree4_fold_angles(s, np.pi / 2, branch=0)
    >>> bool(np.allclose(path.fold_angles[-1, :4], ref, atol=1e-10))
    True
    """
    top = sheet_topology(cp, root_face=root_face)
    sys_ = closure_system(top)
    ne = len(top.edges)
    nh = len(sys_.hinges)
    nvi = len(sys_.interior)
    sparse = use_sparse(method, nh)
    if steps < 1:
        raise KinematicsError(f"steps must be >= 1, got {steps}")
    ref = np.where(np.isnan(top.reference_angles), 0.0, top.reference_angles)
    theta0 = ref.copy() if start is None else np.array(start, dtype=float).copy()
    if theta0.shape != (ne,):
        raise KinematicsError(f"start must have shape ({ne},), got {theta0.shape}")
    theta0 = np.where(np.isnan(theta0), 0.0, theta0)
    sched = _schedule(drive, steps, ne, theta0)
    driven_e = np.array(sorted(sched), dtype=np.int64)
    driven = sys_.hinge_of_edge[driven_e]
    if (driven < 0).any():
        raise KinematicsError(f"edge {int(driven_e[driven < 0][0])}: driven but not a crease "
                              "between two faces")
    free = np.setdiff1d(np.arange(nh), driven)
    h = theta0[sys_.hinges].copy()
    for e, k in zip(driven_e, driven, strict=True):
        h[k] = sched[int(e)][0]
    r0 = sys_.residual(h)
    if np.abs(r0).max(initial=0.0) > 1e-8:
        raise KinematicsError(
            f"the start state does not close (residual {np.abs(r0).max():.3g} rad at vertex "
            f"{int(sys_.interior[np.argmax(np.abs(r0)) // 3])})"
        )
    rate = np.array([sched[int(e)][1] - sched[int(e)][0] for e in driven_e])
    flat = bool(np.allclose(h - ref[sys_.hinges], 0.0, atol=CLOSURE_ATOL)) and cp.is_flat
    bifs: list[Bifurcation] = []
    if sparse and nvi and nh:
        ls0 = SparseLS(sys_.jacobian(h, sparse=True))
        rank0 = nh - ls0.nullity(RANK_RTOL, hint=max(nh - 2 * nvi, 1) if flat else 1)
    else:
        jac0 = sys_.jacobian(h)
        sv0 = np.linalg.svd(jac0, compute_uv=False) if jac0.size else np.zeros(0)
        rank0 = numerical_rank(sv0, RANK_RTOL)
    used_tangent = None
    first_pred = None
    if flat and len(sys_.interior) and rank0 < min(sys_.num_constraints, nh):
        if tangent is not None:
            t = np.asarray(tangent, dtype=float)
            if t.shape != (ne,):
                raise KinematicsError(f"tangent must have shape ({ne},), got {t.shape}")
            lam = np.where(np.isnan(t), 0.0, t)[sys_.hinges]
            if np.any(np.abs(lam[driven]) < 1e-14):
                raise KinematicsError("tangent does not move the driven creases")
            lam = lam * (rate[0] / lam[driven[0]])
            lin, quads = sys_.flat_constraints(sparse=sparse)
            bad = np.abs(lin @ lam).max(initial=0.0) + max(
                (abs(lam[hh] @ q @ lam[hh]) for hh, q in quads), default=0.0)
            if bad > 1e-6 * (1 + lam @ lam):
                raise KinematicsError(
                    f"tangent is not a branch of the flat state (first/second-order closure "
                    f"violated by {bad:.3g})"
                )
            nb = 0
        else:
            dd = dict(zip(driven_e.tolist(), rate.tolist(), strict=True))
            if signs is not None and branch is None:
                sg0 = np.asarray(signs, dtype=float)
                if sg0.shape != (ne,):
                    raise KinematicsError(f"signs must have shape ({ne},), got {sg0.shape}")
                brs = flat_fold_tangents(sys_, dd, seed=seed, starts=8,
                                         guesses=np.nan_to_num(sg0), method=method)
            else:
                brs = flat_fold_tangents(sys_, dd, seed=seed, method=method)
            nb = len(brs)
            if nb == 0:
                raise KinematicsError(
                    f"not rigidly foldable along this drive: no real branch leaves the flat "
                    f"state moving edge(s) {driven_e.tolist()} (the second-order closure "
                    "conditions have only the trivial solution)"
                )
            if branch is not None:
                if not 0 <= int(branch) < nb:
                    raise KinematicsError(f"branch {branch} out of range: {nb} branches found")
                pick = int(branch)
            elif signs is not None:
                sg = np.asarray(signs, dtype=float)
                if sg.shape != (ne,):
                    raise KinematicsError(f"signs must have shape ({ne},), got {sg.shape}")
                want = np.nan_to_num(sg)[sys_.hinges]
                match = [i for i in range(nb) if np.all(
                    (want == 0) | (np.sign(np.round(brs[i, sys_.hinges], 9)) == np.sign(want)))]
                if not match:
                    raise KinematicsError(
                        f"not rigidly foldable with this sign pattern: no real flat-state "
                        f"branch along the drive has it (the {nb} branch(es) found, from a "
                        "targeted second-order search started at the signs, have other "
                        "mountain-valley patterns)"
                    )
                if len(match) > 1:
                    raise KinematicsError(
                        f"signs match {len(match)} of the {nb} flat-state branches; give a "
                        "sign pattern that selects exactly one, or branch=/tangent="
                    )
                pick = match[0]
            elif nb == 1:
                pick = 0
            else:
                pats = [''.join('+' if v > RANK_RTOL else '-' if v < -RANK_RTOL else '0'
                                for v in b[sys_.hinges]) for b in brs]
                raise KinematicsError(
                    f"the flat state is a bifurcation point with {nb} branches along this "
                    f"drive (hinge sign patterns {pats}); choose one with branch=, signs= or "
                    "tangent="
                )
            lam = brs[pick, sys_.hinges]
        bifs.append(Bifurcation(0, 0.0, "flat state", rank0, nb))
        used_tangent = np.full(ne, np.nan)
        used_tangent[sys_.hinges] = lam
        first_pred = lam
    params = np.linspace(0.0, 1.0, steps + 1)
    states = [h.copy()]
    free_dof = []
    res_list = [float(np.abs(r0).max(initial=0.0))]

    def driven_at(s):
        out = np.empty(len(driven_e))
        for i, e in enumerate(driven_e):
            out[i] = np.interp(s, params, sched[int(e)])
        return out

    # last nullities of J[:, free] and J: starting block sizes of the sparse kernel searches
    hint = {"free": max(nh - rank0 - len(driven), 0), "null": nh - rank0}

    def free_solve(j, b, cond):
        """Minimum-norm least squares ``j[:, free] dx = b`` (dense array or sparse CSC)."""
        if not sparse:
            return lstsq(j[:, free], b, cond)
        if len(free) == 0 or j.shape[0] == 0:
            return np.zeros(len(free))
        ls = SparseLS(j[:, free])
        null = None
        if hint["free"] > 0:
            null = ls.null_space(RANK_RTOL, hint["free"])
            hint["free"] = null.shape[1]
        return ls.lstsq(b, null)

    def jacobian(x):
        return sys_.jacobian(x, sparse=True).tocsc() if sparse else sys_.jacobian(x)

    def correct(guess, s):
        x = guess.copy()
        x[driven] = driven_at(s)
        # iterate well below tol: at a singular point Newton converges only linearly and
        # the angles are then accurate to about sqrt(residual)
        last = np.inf
        for _ in range(40):
            r = sys_.residual(x)
            rn = np.abs(r).max(initial=0.0)
            if rn <= tol and (rn > 0.25 * last or rn <= 1e-15):
                return x  # converged and no longer improving
            last = rn
            dx = free_solve(jacobian(x), -r, 1e-13)
            x[free] += dx
            if not np.isfinite(x).all():
                return None
        r = sys_.residual(x)
        return x if np.abs(r).max(initial=0.0) <= tol * 10 else None

    def free_count(x):
        if sparse:
            if nvi == 0 or nh == 0:
                return len(free), nh, 0.0, 0.0
            j = jacobian(x)
            hint["null"] = SparseLS(j).nullity(RANK_RTOL, hint["null"])
            kf = SparseLS(j[:, free]).nullity(RANK_RTOL, hint["free"]) if len(free) else 0
            hint["free"] = kf
            jf = j[:, free]
            det = sparse_det(jf) if jf.shape[0] == jf.shape[1] and kf == 0 else 0.0
            return kf, nh - hint["null"], det, 0.0
        j = sys_.jacobian(x)
        if j.size == 0:
            return len(free), nh, 0.0, 0.0
        sv = np.linalg.svd(j, compute_uv=False)
        rk = numerical_rank(sv, RANK_RTOL)
        jf = j[:, free]
        svf = np.linalg.svd(jf, compute_uv=False)
        rkf = numerical_rank(svf, RANK_RTOL)
        det = np.linalg.det(jf) if jf.shape[0] == jf.shape[1] else 0.0
        return len(free) - rkf, rk, det, svf.min(initial=np.inf)

    cur = h.copy()
    prev = None
    s_cur = 0.0
    fd, rk_prev, det_prev, _ = free_count(cur)
    free_dof.append(fd)
    for k in range(1, steps + 1):
        s_target = params[k]
        ok = False
        sub = s_target - s_cur
        halvings = 0
        while not ok:
            s_try = s_cur + sub
            if first_pred is not None and prev is None:
                # the flat-state tangent is scaled to the drive's change per step
                pred = cur + (s_try - s_cur) * first_pred * steps
            elif prev is not None:
                pred = cur + (cur - prev[0]) * (s_try - s_cur) / (s_cur - prev[1])
            else:
                j = jacobian(cur)
                dd = driven_at(s_try) - cur[driven]
                step = np.zeros(nh)
                step[driven] = dd
                if j.shape[0] and j.shape[1]:
                    step[free] = free_solve(j, -(j[:, driven] @ dd), LSTSQ_RCOND)
                pred = cur + step
            new = correct(pred, s_try)
            span = np.abs(pred - cur).max(initial=0.0)
            if new is not None and np.abs(new - pred).max(initial=0.0) <= 0.5 * span + RANK_RTOL:
                ok = True
                prev = (cur.copy(), s_cur)
                cur, s_cur = new, s_try
                if s_cur < s_target - 1e-15:
                    sub = s_target - s_cur
                    ok = False
                    continue
            else:
                halvings += 1
                if halvings > max_halvings:
                    raise KinematicsError(
                        f"rigid folding stopped at parameter {s_cur:.6g} (step {k}): the "
                        f"corrector cannot reach the constraint manifold near parameter "
                        f"{s_try:.6g} (residual "
                        f"{np.abs(sys_.residual(pred)).max(initial=0.0):.3g} rad); the pattern "
                        "does not fold rigidly along this drive here (dead end, or rigid "
                        "beyond second order)"
                    )
                sub *= 0.5
        fd, rk, det, _ = free_count(cur)
        if rk != rk_prev and not (k == 1 and used_tangent is not None):
            bifs.append(Bifurcation(k, float(s_cur), "rank drop" if rk < rk_prev else
                                    "rank recovery", rk))
        elif det_prev and det and np.sign(det) != np.sign(det_prev):
            bifs.append(Bifurcation(k, float(s_cur), "determinant sign change", rk))
        rk_prev, det_prev = rk, det
        states.append(cur.copy())
        free_dof.append(fd)
        res_list.append(float(np.abs(sys_.residual(cur)).max(initial=0.0)))
    theta = np.full((len(states), ne), np.nan)
    theta[:, sys_.hinges] = np.array(states)
    pos, pres = [], []
    for st in states:
        full = np.zeros(ne)
        full[sys_.hinges] = st
        x, spread = positions_from_fold_angles(top, full, atol=1e-7, return_residual=True)
        pos.append(x)
        pres.append(spread)
    return FoldPath(params, theta, np.array(pos), np.array(res_list), np.array(pres),
                    np.array(free_dof, dtype=np.int64), tuple(bifs), used_tangent)


@single_blas_thread
def rigid_state(cp: CreasePattern, fold_angles, *, tol: float = CLOSURE_ATOL, maxiter: int = 50,
                root_face: int = 0, fixed=(), method: str = "auto"):
    """Project fold angles onto the rigid-folding manifold and build the folded positions.

    Gauss-Newton with minimum-norm corrections from the given angles: compatible angles
    (e.g. an analytic folded state) come back unchanged, slightly incompatible ones (targets
    read from a file, rounded degrees) are moved as little as the linearised closure
    allows.  Meant for pre-folding a sheet to target fold angles.

    Parameters
    ----------
    cp : CreasePattern
        Pattern with faces (a topological disk).
    fold_angles : (E,) float
        Radians, valley positive (NaN/ignored off hinges).
    tol : float
        Closure tolerance (radians).
    maxiter : int
    root_face : int
        Face kept fixed.
    fixed : sequence of int
        Edges whose angles must not change.
    method : {"auto", "dense", "sparse"}
        Linear algebra of the Gauss-Newton steps, as in :func:`rigid_fold_path`.

    Returns
    -------
    fold_angles : (E,) float
        Closed fold angles (NaN off hinges).
    positions : (V, 3) float

    Raises
    ------
    KinematicsError
        When no closed state is found near the given angles, or at a singular start (such
        as the flat state with nonzero requested changes) where the projection stalls.

    Examples
    --------
    >>> from origami.kinematics.miura import miura_edge_fold_angles, miura_pattern
    >>> cp = miura_pattern(2, 2)
    >>> target = miura_edge_fold_angles(cp, np.radians(60), np.radians(30))
    >>> th, x = rigid_state(cp, np.round(target, 3))   # rounded targets do not close
    >>> float(np.nanmax(np.abs(th - target))) < 2e-3
    True
    """
    top = sheet_topology(cp, root_face=root_face)
    sys_ = closure_system(top)
    ne = len(top.edges)
    t = np.asarray(fold_angles, dtype=float)
    if t.shape != (ne,):
        raise KinematicsError(f"fold_angles must have shape ({ne},), got {t.shape}")
    h = np.nan_to_num(t)[sys_.hinges].copy()
    fix = sys_.hinge_of_edge[np.asarray(fixed, dtype=np.int64)] if len(fixed) else np.zeros(
        0, dtype=np.int64)
    if (fix < 0).any():
        raise KinematicsError("fixed edges must be creases between two faces")
    free = np.setdiff1d(np.arange(len(h)), fix)
    sparse = use_sparse(method, len(h))
    r = sys_.residual(h)
    null_hint = 1
    for _ in range(maxiter):
        if np.abs(r).max(initial=0.0) <= tol:
            break
        if sparse and len(free) and len(r):
            ls = SparseLS(sys_.jacobian(h, sparse=True).tocsc()[:, free])
            null = ls.null_space(LSTSQ_RCOND, null_hint)
            null_hint = null.shape[1]
            h[free] += ls.lstsq(-r, null)
        else:
            j = sys_.jacobian(h)[:, free]
            h[free] += lstsq(j, -r)
        r = sys_.residual(h)
        if not np.isfinite(r).all():
            break
    if not np.abs(r).max(initial=0.0) <= tol:
        worst = int(sys_.interior[int(np.nanargmax(np.abs(r))) // 3]) if len(r) else -1
        raise KinematicsError(
            f"no rigidly folded state near the given fold angles: closure residual "
            f"{np.nanmax(np.abs(r)):.3g} rad remains (worst at vertex {worst})"
        )
    out = np.full(ne, np.nan)
    out[sys_.hinges] = h
    x = positions_from_fold_angles(top, np.nan_to_num(out), atol=1e-7)
    return out, x
