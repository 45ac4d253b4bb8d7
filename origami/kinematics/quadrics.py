"""Real solutions of ``k`` homogeneous quadrics in ``k + 1`` unknowns (projective points).

The solver behind :func:`origami.kinematics.branches.second_order_branches`: the quadrics
``Q_k`` are given as a ``(k, n, n)`` array ``qs`` with ``F_k(y) = y^T Q_k y``.
:func:`track_path` follows one path of the total-degree homotopy
``H = (1 - t) gamma G + t F`` (``G_k = y_{k+1}^2 - y_0^2``, gamma trick) in an affine patch
``c . y = 1``; :func:`refine_real` polishes a real solution on the unit sphere by Newton's
method; :func:`newton_lines` is the independent cross-check from random real starts;
:func:`dedupe_lines` and :func:`canonical_sign` identify the lines ``{+y, -y}``.

>>> import numpy as np
>>> qs = np.array([[[1.0, 0.0], [0.0, -1.0]]])   # y0^2 - y1^2 = 0: the lines y0 = +-y1
>>> len(newton_lines(qs, 50, seed=0))
2
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "homotopy_real_candidates",
    "verified_lines",
    "canonical_sign",
    "dedupe_lines",
    "newton_lines",
    "quadrics_jacobian",
    "quadrics_value",
    "refine_real",
    "track_path",
]


def quadrics_value(qs: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``F_k(y) = y^T Q_k y`` for every ``k``: (k,)."""
    return np.einsum("kij,i,j->k", qs, y, y)


def quadrics_jacobian(qs: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``dF_k / dy = 2 Q_k y`` (``Q_k`` symmetric): (k, n)."""
    return 2.0 * np.einsum("kij,j->ki", qs, y)


def track_path(qs, start, c, gamma, *, max_steps=20000, tol=1e-11, max_dt=0.05):
    """Track one path of H = (1-t) gamma G + t F in the patch c.y = 1; return (y, ok)."""
    n = qs.shape[1]
    k = qs.shape[0]

    def g(y):
        return y[1:] ** 2 - y[0] ** 2

    def gj(y):
        j = np.zeros((k, n), dtype=complex)
        j[:, 0] = -2 * y[0]
        j[np.arange(k), np.arange(1, n)] = 2 * y[1:]
        return j

    def h(y, t):
        return np.concatenate([(1 - t) * gamma * g(y) + t * quadrics_value(qs, y), [c @ y - 1]])

    def hy(y, t):
        return np.vstack([(1 - t) * gamma * gj(y) + t * quadrics_jacobian(qs, y), c[None, :]])

    def ht(y):
        return np.concatenate([quadrics_value(qs, y) - gamma * g(y), [0.0]])

    y = start.astype(complex)
    t = 0.0
    dt = 0.01
    steps = 0
    while t < 1.0 and steps < max_steps:
        steps += 1
        dt = min(dt, 1.0 - t)
        # RK4 predictor on dy/dt = -H_y^{-1} H_t
        def f(yy, tt):
            return -np.linalg.solve(hy(yy, tt), ht(yy))

        try:
            k1 = f(y, t)
            k2 = f(y + 0.5 * dt * k1, t + 0.5 * dt)
            k3 = f(y + 0.5 * dt * k2, t + 0.5 * dt)
            k4 = f(y + dt * k3, t + dt)
        except np.linalg.LinAlgError:
            dt *= 0.5
            if dt < 1e-14:
                return y, False
            continue
        yp = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        tn = t + dt
        ok = False
        yc = yp
        for _ in range(4):
            try:
                delta = np.linalg.solve(hy(yc, tn), h(yc, tn))
            except np.linalg.LinAlgError:
                break
            yc = yc - delta
            if np.linalg.norm(delta) <= 1e-10 * max(1.0, np.linalg.norm(yc)):
                ok = True
                break
        if ok and np.linalg.norm(yc - yp) <= 0.1 * max(1.0, np.linalg.norm(yc)):
            y, t = yc, tn
            dt = min(1.5 * dt, max_dt)
        else:
            dt *= 0.5
            if dt < 1e-14:
                return y, False
    if t < 1.0:
        return y, False
    # final polish of F = 0 on the patch
    for _ in range(10):
        jac = np.vstack([quadrics_jacobian(qs, y), c[None, :]])
        res = np.concatenate([quadrics_value(qs, y), [c @ y - 1]])
        try:
            delta = np.linalg.solve(jac, res)
        except np.linalg.LinAlgError:
            break
        y = y - delta
        if np.linalg.norm(delta) <= tol * np.linalg.norm(y):
            break
    return y, True


def refine_real(qs, y, iters=30):
    """Newton on F(y) = 0, |y| = 1 in the reals; return (y, residual, jacobian cond)."""
    y = y / np.linalg.norm(y)
    for _ in range(iters):
        jac = np.vstack([quadrics_jacobian(qs, y), 2 * y[None, :]])
        res = np.concatenate([quadrics_value(qs, y), [y @ y - 1]])
        delta = np.linalg.lstsq(jac, res, rcond=None)[0]
        y = y - delta
        if np.linalg.norm(delta) < 1e-15:
            break
    jac = np.vstack([quadrics_jacobian(qs, y), 2 * y[None, :]])
    residual = float(np.linalg.norm(quadrics_value(qs, y)))
    return y / np.linalg.norm(y), residual, float(np.linalg.cond(jac))


def dedupe_lines(vs, atol=1e-7):
    out = []
    for v in vs:
        if not any(min(np.linalg.norm(v - w), np.linalg.norm(v + w)) < atol for w in out):
            out.append(v)
    return out


def canonical_sign(v):
    i = int(np.argmax(np.abs(v)))
    return v if v[i] > 0 else -v


def newton_lines(qs, starts, seed):
    rng = np.random.default_rng(seed)
    n = qs.shape[1]
    found = []
    for _ in range(starts):
        y = rng.standard_normal(n)
        y, res, cond = refine_real(qs, y, iters=60)
        if res < 1e-11 and cond < 1e10:
            found.append(canonical_sign(y))
    return dedupe_lines(found, atol=1e-6)


def homotopy_real_candidates(qs: np.ndarray, rng: np.random.Generator):
    """Real lines among all complex solutions found by total-degree homotopy.

    Tracks the ``2^k`` paths from the start system's roots (patch ``c`` and ``gamma``
    drawn from ``rng``); if a path fails or fewer than ``2^k`` distinct projective points
    are reached (path jumping), every path is tracked again with a finer step and the
    better run kept.

    Returns
    -------
    candidates : list of (n,) float
        Real representatives of the solutions that are real up to a complex phase.
    complex_count : int
        Distinct projective solutions reached.
    failed : int
        Paths that did not reach ``t = 1``.
    """
    k, n = qs.shape[0], qs.shape[1]
    c = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    gamma = np.exp(2j * np.pi * rng.random())

    def solve_all(max_dt):
        sols, nfail = [], 0
        for signs in range(2**k):
            s = np.array([1.0] + [(-1.0) ** ((signs >> j) & 1) for j in range(k)])
            y, ok = track_path(qs, s / (c @ s), c, gamma, max_dt=max_dt)
            if ok:
                sols.append(y)
            else:
                nfail += 1
        distinct = []  # distinct projective points
        for y in sols:
            v = y / np.linalg.norm(y)
            if not any(abs(abs(np.vdot(v, w)) - 1) < 1e-8 for w in distinct):
                distinct.append(v)
        return distinct, nfail

    distinct, failed = solve_all(0.05)
    if failed or len(distinct) < 2**k:  # path jumping or a hard path: retry finer
        distinct2, failed2 = solve_all(0.005)
        if len(distinct2) > len(distinct) or (len(distinct2) == len(distinct)
                                              and failed2 < failed):
            distinct, failed = distinct2, failed2
    candidates = []
    for v in distinct:
        i = int(np.argmax(np.abs(v)))
        v = v * np.exp(-1j * np.angle(v[i]))
        if np.linalg.norm(v.imag) <= 1e-7:
            candidates.append(v.real)
    return candidates, len(distinct), failed


def verified_lines(qs: np.ndarray, candidates) -> list[tuple[np.ndarray, float, float]]:
    """Distinct real lines among ``candidates``, each polished and verified.

    Every candidate is refined by :func:`refine_real` and kept when its residual is below
    ``1e-10``; copies are merged, best-conditioned first: isolated (well-conditioned) roots
    are polished to ~1e-15 and are distinct beyond 1e-7, singular roots (condition above
    1e6) converge slowly, so their copies are merged within 1e-3.

    Returns
    -------
    list of (y, residual, condition)
        ``y`` unit, canonical sign; sorted by condition number.
    """
    lines = []
    for v in candidates:
        y, res, cond = refine_real(qs, v)
        lines.append((canonical_sign(y), res, cond))
    good = sorted(((v, res, cond) for v, res, cond in lines if res < 1e-10),
                  key=lambda item: item[2])
    kept: list[tuple[np.ndarray, float, float]] = []
    for v, res, cond in good:
        dup = False
        for w, _, cw in kept:
            atol = 1e-3 if max(cond, cw) > 1e6 else 1e-7
            if min(np.linalg.norm(v - w), np.linalg.norm(v + w)) < atol:
                dup = True
                break
        if not dup:
            kept.append((v, res, cond))
    return kept
