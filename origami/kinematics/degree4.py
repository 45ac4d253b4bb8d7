"""Degree-4 vertices: the two rigid folding branches through the flat state, followed.

Conventions (crease order, sector angles, valley-positive fold angles) are those of
:mod:`origami.kinematics.vertex_closure`.

At the flat state of a developable vertex (sector angles summing to ``2 pi``) the
first-order constraint ``sum_i theta_i c_i = 0`` leaves an ``N - 2`` dimensional space and
the second-order condition ``sum_{i<j} theta_i theta_j sin(phi_j - phi_i) = 0`` cuts the
tangent cone (dimension ``N - 3``).  For ``N = 4`` the cone is two lines: the two rigid
folding branches through the flat state.  On each branch one crease folds opposite to the
other three (the *minority* crease; none on the straight-line branch of a vertex with two
collinear creases).  Branch ``p`` (0 or 1) is the one on which the opposite creases ``p``
and ``p + 2`` fold in opposite directions (the other pair folds alike); this label is
always defined and the two branches always get different labels
(:func:`degree4_branches`).  Numerically, the two minority creases bound the sector ``k``
minimising ``s_k - s_{k+2}`` (for flat-foldable vertices the smallest sector, as the
big-little-big lemma requires).  Beyond the flat state a branch is followed continuously;
fold angles are reported unwrapped in ``(-2 pi, 2 pi]``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from origami.errors import KinematicsError
from origami.kinematics.rank import single_blas_thread
from origami.kinematics.vertex_closure import (
    TWO_PI,
    check_sectors,
    flat_tangent_cone,
    is_flat_foldable,
    solve_closure,
)
from origami.tolerances import CLOSURE_POLISH_ATOL, DEGENERACY_RTOL, GEOMETRY_RTOL

__all__ = [
    "Degree4Branch",
    "NEAR_FLAT_ANGLE",
    "degree4_branches",
    "degree4_fold_angles",
    "flat_foldable_multipliers",
]


@dataclasses.dataclass(frozen=True)
class Degree4Branch:
    """A rigid folding branch of a degree-4 vertex through the flat state.

    Attributes
    ----------
    label : int
        0 or 1: on branch ``p`` the opposite creases ``p`` and ``p + 2`` fold in opposite
        directions (their tangent product is the smaller of the two opposite-pair
        products); the creases of the other pair fold the same way.
    minority : int or None
        The crease folding opposite to the other three (Maekawa-like 3-1 pattern), None
        when the tangent has zero entries (e.g. the straight-line branch of a vertex with
        two collinear creases, on which only those two fold).
    tangent : (4,) float
        Unit tangent at the flat state, oriented with more valleys (positive entries) than
        mountains; the opposite ray is the same branch (the sheet flipped over).
    """

    label: int
    minority: int | None
    tangent: np.ndarray


def degree4_branches(sector_angles, *, atol: float = GEOMETRY_RTOL) -> tuple[Degree4Branch, ...]:
    """The two branches through the flat state of a developable degree-4 vertex.

    Solves the second-order closure at the flat state (:func:`flat_tangent_cone`): in the
    2D space of first-order motions the quadratic form is indefinite and vanishes on two
    lines.

    Parameters
    ----------
    sector_angles : (4,) float
    atol : float
        Tolerance for the developability check.

    Returns
    -------
    tuple of Degree4Branch
        ``(branch 0, branch 1)``.

    Examples
    --------
    A Miura-ori vertex (sectors 60, 60, 120, 120 degrees; creases 1 and 3 collinear):
    branch 0 is the straight fold along creases 1 and 3, branch 1 the Miura mode with
    minority crease 1.

    >>> br = degree4_branches(np.radians([60, 60, 120, 120]))
    >>> [(b.label, b.minority) for b in br]
    [(0, None), (1, 1)]
    >>> (br[1].tangent / abs(br[1].tangent).max()).round(6).tolist()
    [1.0, -0.5, 1.0, 0.5]
    """
    s = check_sectors(sector_angles, developable=True, atol=atol)
    if len(s) != 4:
        raise KinematicsError(f"degree4_branches needs 4 sector angles, got {len(s)}")
    if (s >= np.pi).any():
        i = int(np.flatnonzero(s >= np.pi)[0])
        raise KinematicsError(f"sector angle {i} is >= pi: such a degree-4 vertex has no "
                              "two-branch flat state")
    lin, q = flat_tangent_cone(s)
    basis = np.linalg.svd(lin)[2][2:].T  # (4, 2) orthonormal null space
    qr = basis.T @ q @ basis
    w, v = np.linalg.eigh(qr)
    if not (w[0] < 0 < w[1]):
        raise KinematicsError(
            f"the second-order form at the flat state is not indefinite (eigenvalues {w}); "
            "the vertex has no two distinct branches"
        )
    out = []
    for sgn in (1.0, -1.0):
        u = v[:, 0] * np.sqrt(w[1]) + sgn * v[:, 1] * np.sqrt(-w[0])
        tan = basis @ u
        tan /= np.linalg.norm(tan)
        tan = np.where(np.abs(tan) < DEGENERACY_RTOL, 0.0, tan)
        signs = np.sign(tan)
        if signs.sum() < 0:
            tan, signs = -tan, -signs
        label = 0 if tan[0] * tan[2] < tan[1] * tan[3] else 1
        minority = int(np.flatnonzero(signs < 0)[0]) if (
            (signs > 0).sum() == 3 and (signs < 0).sum() == 1) else None
        out.append(Degree4Branch(label, minority, tan + 0.0))
    out.sort(key=lambda b: b.label)
    if out[0].label == out[1].label:
        raise KinematicsError(
            f"both branches fold the same opposite pair oppositely (tangents "
            f"{out[0].tangent}, {out[1].tangent}): degenerate vertex"
        )
    return tuple(out)


def _branch(sector_angles, branch):
    brs = degree4_branches(sector_angles)
    if branch is None:
        raise KinematicsError(
            "degree-4 vertex: choose a branch: branch=0 (creases 0 and 2 fold oppositely) "
            "or branch=1 (creases 1 and 3 fold oppositely)"
        )
    for b in brs:
        if b.label == int(branch):
            return b
    raise KinematicsError(
        f"branch {branch!r} is not 0 or 1 (branch p: creases p and p + 2 fold oppositely)"
    )


# -- spherical four-bar closed form ----------------------------------------------------------
def _fourbar_candidates(s, t1):
    """Both closed-form configurations at driving angles t1 (crease 0 driven).

    Returns (K, 2, 4) fold angles in (-pi, pi] (NaN where no configuration exists) and a
    (K,) flag for degenerate points (creases 1 and 3 parallel).
    """
    t1 = np.asarray(t1, dtype=float).reshape(-1)
    k = len(t1)
    c1 = np.broadcast_to([1.0, 0.0, 0.0], (k, 3))
    c2 = np.broadcast_to([np.cos(s[0]), np.sin(s[0]), 0.0], (k, 3))
    c4 = np.column_stack([np.full(k, np.cos(s[3])), -np.sin(s[3]) * np.cos(t1),
                          np.sin(s[3]) * np.sin(t1)])
    g = np.einsum("ij,ij->i", c2, c4)
    den = 1.0 - g * g
    # near-parallel neighbours of the driving crease: the cone intersection is
    # ill-conditioned (error ~ eps / sqrt(den)); such points are solved by Newton instead
    degenerate = den < 1e-8
    den = np.where(degenerate, 1.0, den)
    p = (np.cos(s[1]) - g * np.cos(s[2])) / den
    q = (np.cos(s[2]) - g * np.cos(s[1])) / den
    r2 = 1.0 - (p * p + q * q + 2 * p * q * g)
    n = np.cross(c2, c4) / np.sqrt(den)[:, None]
    out = np.full((k, 2, 4), np.nan)
    # allow tiny negative r2 from rounding at dead points / flat states
    ok = (r2 > -DEGENERACY_RTOL) & ~degenerate
    r = np.sqrt(np.clip(r2, 0.0, None))
    for j, sgn in enumerate((1.0, -1.0)):
        c3 = p[:, None] * c2 + q[:, None] * c4 + (sgn * r)[:, None] * n
        cs = [c1, c2, c3, c4]
        normals = [np.cross(cs[i], cs[(i + 1) % 4]) / np.sin(s[i]) for i in range(4)]
        for i in range(4):
            nl, nr = normals[i], normals[i - 1]
            y = -np.einsum("ij,ij->i", np.cross(nl, nr), cs[i])
            x = np.einsum("ij,ij->i", nl, nr)
            out[:, j, i] = np.arctan2(y, x)
        out[:, j, 0] = np.arctan2(np.sin(t1), np.cos(t1))
    out[~ok] = np.nan
    return out, degenerate


def _track_fourbar(s, tangent, targets, h):
    """Follow a branch (crease 0 driven) through targets of one sign, starting flat."""
    targets = np.asarray(targets, dtype=float)
    res = np.full((len(targets), 4), np.nan)
    if len(targets) == 0:
        return res
    grid = _target_grid(targets, h)
    cands, degen = _fourbar_candidates(s, grid)
    values = {}
    prev_t, prev = 0.0, np.zeros(4)
    slope = tangent / tangent[0]
    for i in range(1, len(grid)):
        t = grid[i]
        if degen[i]:
            continue
        pred = prev + (t - prev_t) * slope
        c = cands[i]
        if np.isnan(c).any():
            break
        c = c + TWO_PI * np.round((pred - c) / TWO_PI)
        d = np.abs(c - pred).max(axis=1)
        best = c[int(np.argmin(d))]
        if t != prev_t:
            slope = (best - prev) / (t - prev_t)
        prev_t, prev = t, best
        values[t] = best
    done = prev_t
    for k, t in enumerate(targets):
        if t == 0:
            res[k] = 0.0
        elif t in values:
            res[k] = values[t]
        elif abs(t) <= abs(done):
            # a target at a degenerate point: Newton from the neighbouring tracked states
            res[k] = _polish_from_nearest(s, values, t)
    return res


def _target_grid(targets: np.ndarray, h: float) -> np.ndarray:
    """Driving angles from 0 to the farthest of ``targets`` (one sign) in steps of at
    most ``h``, with every target included, ordered away from 0 (0 first)."""
    tmax = targets[np.argmax(np.abs(targets))]
    nstep = max(int(np.ceil(abs(tmax) / h)), 1)
    grid = np.unique(np.concatenate([np.linspace(0.0, tmax, nstep + 1), targets]))
    return grid[::-1] if tmax < 0 else grid


def _polish_from_nearest(s, values: dict, t: float) -> np.ndarray:
    """Newton solve (crease 0 fixed at ``t``) from the tracked state nearest to ``t``.

    ``values`` maps driving angles to tracked fold angles (4,); NaN when it is empty or
    Newton fails.
    """
    near = min(values, key=lambda u: abs(u - t), default=None)
    if near is None:
        return np.full(4, np.nan)
    guess = values[near].copy()
    guess[0] = t
    try:
        return solve_closure(s, guess, fixed=[0], tol=CLOSURE_POLISH_ATOL)
    except KinematicsError:
        return np.full(4, np.nan)


#: Below this driving angle (radians) the four-bar is solved by the near-flat formula.
NEAR_FLAT_ANGLE = 0.05


def _near_flat_fourbar(s, tangent, t):
    """Fold angles near the flat state without cancellation (crease 0 driven by ``t``).

    With crease ``c_1`` on the x axis, ``c_2`` at angle ``s_0`` in the fixed face and
    ``c_4 = (cos s_3, -sin s_3 cos t, sin s_3 sin t)``, write the unknown crease as
    ``c_3 = cos s_1 c_2 + sin s_1 (cos psi e_1 + sin psi e_2)`` (``e_1`` the in-plane normal
    of ``c_2``, ``e_2 = z``; ``psi`` is the fold angle at ``c_2``).  ``c_3 . c_4 = cos s_2``
    reads ``A cos psi + B sin psi = C`` and, with ``u = tan(psi / 2)`` and
    ``tau = 1 - cos t = 2 sin^2(t/2)``, ``(A + C) u^2 - 2 B u + (C - A) = 0`` where, using
    ``s_0 + s_1 + s_2 + s_3 = 2 pi`` exactly,

        B = sin s_1 sin s_3 sin t,   C - A = -tau sin s_3 sin(s_0 + s_1),
        A + C = cos s_2 - cos(s_0 + s_3 - s_1) + tau sin s_3 sin(s_1 - s_0).

    Every coefficient is computed to full relative accuracy (the closed form of
    :func:`_fourbar_candidates` subtracts O(1) numbers to get O(t^2) ones, which is
    where it lost the root at ``t ~ 1e-8``).  The roots are taken in the stable form
    ``u_1 = q / (A + C)``, ``u_2 = (C - A) / q``, ``q = B + sign(B) sqrt(B^2 - (A + C)(C - A))``;
    the root whose ratio ``psi / t`` is nearest the branch tangent is the branch.  The
    opposite creases then follow from the exact invariants of a degree-4 vertex (spherical
    law of cosines in the triangles cut by a diagonal):
    ``sin^2(theta_0/2) sin s_3 sin s_0 = sin^2(theta_2/2) sin s_1 sin s_2`` and
    ``sin^2(theta_1/2) sin s_0 sin s_1 = sin^2(theta_3/2) sin s_2 sin s_3``, with the signs
    of the branch tangent (no fold angle but the driving one's changes sign on a half
    branch).  Returns (K, 4), NaN where the formula does not apply (``c_2``, ``c_4``
    nearly collinear or no real root).
    """
    s0, s1, s2, s3 = (float(v) for v in s)
    t = np.asarray(t, dtype=float)
    out = np.full((len(t), 4), np.nan)
    tau = 2.0 * np.sin(0.5 * t) ** 2
    b = np.sin(s1) * np.sin(s3) * np.sin(t)
    cma = -tau * np.sin(s3) * np.sin(s0 + s1)
    apc = np.cos(s2) - np.cos(s0 + s3 - s1) + tau * np.sin(s3) * np.sin(s1 - s0)
    disc = b * b - apc * cma
    ok = (np.abs(apc) > 1e-6) & (disc >= 0) & (t != 0)
    q = b + np.copysign(np.sqrt(np.clip(disc, 0.0, None)), b)
    with np.errstate(divide="ignore", invalid="ignore"):
        psi = 2.0 * np.arctan(np.stack([q / apc, cma / q], axis=1))
        ratio = psi / t[:, None]
    slope = tangent / tangent[0]
    pick = np.argmin(np.abs(ratio - slope[1]), axis=1)
    th1 = psi[np.arange(len(t)), pick]
    k02 = np.sqrt(np.sin(s3) * np.sin(s0) / (np.sin(s1) * np.sin(s2)))
    k13 = np.sqrt(np.sin(s0) * np.sin(s1) / (np.sin(s2) * np.sin(s3)))
    a2 = k02 * np.abs(np.sin(0.5 * t))
    a3 = k13 * np.abs(np.sin(0.5 * th1))
    ok &= np.isfinite(th1) & (a2 <= 1.0) & (a3 <= 1.0)
    sg = np.sign(t)
    out[:, 0] = t
    out[:, 1] = th1
    out[:, 2] = np.sign(slope[2]) * sg * 2.0 * np.arcsin(np.clip(a2, 0.0, 1.0))
    out[:, 3] = np.sign(slope[3]) * sg * 2.0 * np.arcsin(np.clip(a3, 0.0, 1.0))
    out[~ok] = np.nan
    return out


def _wrap_range(v):
    """Map angles to (-2 pi, 2 pi]."""
    return np.where(v <= -TWO_PI, v + 2 * TWO_PI, np.where(v > TWO_PI, v - 2 * TWO_PI, v))


@single_blas_thread
def degree4_fold_angles(sector_angles, driving_angle, driving_fold: int = 0, branch=None, *,
                        method: str = "auto", step: float | None = None):
    """The four fold angles of a developable degree-4 vertex on one branch through the flat state.

    Parameters
    ----------
    sector_angles : (4,) float
        Radians, ``sector_angles[i]`` between creases ``i`` and ``i + 1``; each in
        ``(0, pi)``, summing to ``2 pi``.
    driving_angle : float or (K,) float
        Fold angle(s) of the driving crease, in ``(-2 pi, 2 pi]``.
    driving_fold : int
        The driving crease.
    branch : {0, 1}
        The branch (see :func:`degree4_branches`): on branch ``p`` the opposite creases
        ``p`` and ``p + 2`` fold in opposite directions.
    method : {"auto", "tan", "fourbar", "newton"}
        ``"tan"``: flat-foldable vertices only; on each branch ``tan(theta_i / 2) =
        m_i tan(theta_d / 2)`` with constant multipliers (Huffman; Tachi & Hull 2017): with
        ``alpha, beta`` the sectors after the driving crease ``d`` (``theta_d`` driven), on
        the branch where creases ``d, d+2`` fold alike ``theta_{d+2} = theta_d``,
        ``theta_{d+3} = -theta_{d+1}``, ``tan(theta_{d+1}/2) = -cos((alpha+beta)/2) /
        cos((alpha-beta)/2) tan(theta_d/2)``; on the other ``theta_{d+2} = -theta_d``,
        ``theta_{d+3} = theta_{d+1}``, ``tan(theta_{d+1}/2) = sin((alpha+beta)/2) /
        sin((alpha-beta)/2) tan(theta_d/2)``; evaluated as ``2 atan2(m_i sin(theta_d/2),
        cos(theta_d/2))`` so the angles run continuously through ``+-pi``.
        ``"fourbar"``: the spherical four-bar solution (the driving angle fixes the two
        creases next to the driving one; the opposite crease lies on the intersection of
        two cones, two closed-form roots), followed continuously from the flat state.
        ``"newton"``: numerical continuation of the closure equations
        (:func:`solve_closure`).  ``"auto"`` is ``"tan"`` for
        flat-foldable vertices and ``"fourbar"`` otherwise.
    step : float, optional
        Continuation step (radians of the driving angle) of ``"fourbar"`` (default
        ``pi / 720``) and ``"newton"`` (default ``pi / 90``); it only decides which root is
        followed.  Below ``NEAR_FLAT_ANGLE`` (0.05 rad) of driving angle both methods use a
        cancellation-free form of the four-bar equation (relative accuracy ~1e-15 down to
        1e-12 rad and below, where the closure residual no longer sees the solution).

    Returns
    -------
    (4,) or (K, 4) float
        Fold angles (radians, valley positive), unwrapped continuously from the flat state
        and reported in ``(-2 pi, 2 pi]``.  NaN where the branch does not reach the driving
        angle: at a dead point of the linkage (the closure Jacobian restricted to the three
        other creases is singular; the two roots of the four-bar coincide there) the
        driving crease reaches its extreme value and the configuration turns back onto the
        other root, so larger driving angles do not exist on this branch.

    Notes
    -----
    Angles beyond ``+-pi``: at ``|theta| = pi`` two faces lie on each other (for a
    flat-foldable vertex all four creases reach ``+-pi`` together: the flat-folded state);
    beyond, faces pass through each other, so a physical sheet stops there.  At
    ``|theta_d| = 2 pi`` a flat-foldable vertex is back to the flat state geometrically
    (every angle a multiple of ``2 pi``); with self-intersection allowed the two branches
    form one closed curve on the torus of fold angles.

    Examples
    --------
    A flat-foldable vertex, both branches, driving crease 0 at 60 degrees:

    >>> from origami.kinematics.vertex_closure import closure_residual
    >>> s = np.radians([60, 100, 120, 80])
    >>> a = degree4_fold_angles(s, np.radians(60), branch=1)
    >>> b = degree4_fold_angles(s, np.radians(60), branch=1, method="fourbar")
    >>> bool(np.allclose(a, b, atol=1e-10)), bool(closure_residual(s, a) < 1e-12)
    (True, True)
    """
    s = check_sectors(sector_angles, developable=True)
    if len(s) != 4:
        raise KinematicsError(f"degree4_fold_angles needs 4 sector angles, got {len(s)}")
    if not 0 <= int(driving_fold) < 4:
        raise KinematicsError(f"driving_fold {driving_fold!r} is not a crease index 0..3")
    d = int(driving_fold)
    scalar = np.ndim(driving_angle) == 0
    t = np.array(driving_angle, dtype=float).reshape(-1)
    if not np.isfinite(t).all():
        raise KinematicsError("driving_angle contains NaN or infinity")
    if (t <= -TWO_PI).any() or (t > TWO_PI).any():
        raise KinematicsError("driving_angle must lie in (-2 pi, 2 pi]")
    b = _branch(s, branch)
    sr = np.roll(s, -d)
    tan = np.roll(b.tangent, -d)
    if abs(tan[0]) < DEGENERACY_RTOL:
        raise KinematicsError(
            f"crease {d} does not move to first order on branch {b.label}; drive another crease"
        )
    if method == "auto":
        method = "tan" if is_flat_foldable(s) else "fourbar"
    if method == "tan":
        if not is_flat_foldable(s):
            raise KinematicsError("method 'tan' needs a flat-foldable vertex (Kawasaki)")
        m = flat_foldable_multipliers(sr, (b.label - d) % 2)
        half = 0.5 * t[:, None]
        m = np.where(np.abs(m) < DEGENERACY_RTOL, 0.0, m)  # collinear creases: a straight-line fold
        out = 2.0 * np.arctan2(m[None, :] * np.sin(half), np.cos(half))
        out[:, m == 0.0] = 0.0
        out[:, 0] = t
    elif method in ("fourbar", "newton"):
        if method == "fourbar":
            h = np.pi / 720 if step is None else float(step)
            track = lambda tt: _track_fourbar(sr, tan, tt, h)  # noqa: E731
        else:
            h = np.pi / 90 if step is None else float(step)
            track = lambda tt: _track_newton(sr, tan, tt, h)  # noqa: E731
        out = np.full((len(t), 4), np.nan)
        pos, neg = t >= 0, t < 0
        out[pos] = track(t[pos])
        out[neg] = track(t[neg])
        # near the flat state both closed-form roots and the closure residual lose their
        # relative accuracy (O(t^2) quantities from O(1) ones): use the cancellation-free
        # formula there, on both methods' results
        near = (np.abs(t) <= NEAR_FLAT_ANGLE) & (t != 0)
        if near.any() and np.all(np.abs(tan) > DEGENERACY_RTOL):
            nf = _near_flat_fourbar(sr, tan, t[near])
            good = np.isfinite(nf).all(axis=1)
            idx = np.flatnonzero(near)[good]
            out[idx] = nf[good]
    else:
        raise KinematicsError(f"method {method!r} is not one of auto, tan, fourbar, newton")
    out = _wrap_range(np.roll(out, d, axis=1))
    return out[0] if scalar else out


def flat_foldable_multipliers(s, label: int) -> np.ndarray:
    """Constant tangent-half multipliers of a flat-foldable degree-4 vertex, crease 0 driven.

    ``tan(rho_k / 2) = m_k tan(rho_0 / 2)`` along the branch.

    Parameters
    ----------
    s : (4,) float
        Sector angles, rad (``s[0]`` between creases 0 and 1).
    label : int
        1: creases 0 and 2 fold alike (1 and 3 oppositely); 2: creases 1 and 3 fold alike.

    Raises
    ------
    KinematicsError
        Crease 0 does not fold on this branch (a straight-line fold).

    Examples
    --------
    >>> m = flat_foldable_multipliers(np.radians([90, 90, 90, 90]), 1)
    >>> np.round(m, 12).tolist()
    [1.0, -0.0, 1.0, 0.0]
    """
    a, b = s[0], s[1]
    if label == 1:  # creases 1, 3 fold oppositely; 0 and 2 alike
        p = np.cos(0.5 * (a + b)) / np.cos(0.5 * (a - b))
        return np.array([1.0, -p, 1.0, p])
    den = np.sin(0.5 * (a - b))
    if abs(den) < 1e-15:
        raise KinematicsError("crease 0 does not fold on this branch (straight-line fold)")
    q = np.sin(0.5 * (a + b)) / den
    return np.array([1.0, q, -1.0, q])


def _track_newton(s, tangent, targets, h):
    """Newton continuation (crease 0 driven) from the flat state through targets of one sign.

    A grid point where Newton fails or jumps (at a singular crossing such as the
    flat-folded state) is stepped over with the secant predictor; targets skipped that way
    are polished from the nearest tracked state afterwards.
    """
    targets = np.asarray(targets, dtype=float)
    res = np.full((len(targets), 4), np.nan)
    if len(targets) == 0:
        return res
    grid = _target_grid(targets, h)
    prev_t, prev = 0.0, np.zeros(4)
    slope = tangent / tangent[0]
    values = {0.0: prev}
    skipped = 0
    for t in grid[1:]:
        guess = prev + (t - prev_t) * slope
        guess[0] = t
        try:
            cur = solve_closure(s, guess, fixed=[0], tol=CLOSURE_POLISH_ATOL)
            bad = np.abs(cur - guess).max() > 0.25 + 10 * abs(t - prev_t)
        except KinematicsError:
            bad = True
        if bad:
            skipped += 1
            if skipped > 3:
                break  # past a dead point: the branch does not continue
            continue
        skipped = 0
        slope = (cur - prev) / (t - prev_t)
        prev_t, prev = t, cur
        values[t] = cur
    for k, t in enumerate(targets):
        if t in values:
            res[k] = values[t]
        elif abs(t) < abs(prev_t):
            res[k] = _polish_from_nearest(s, values, t)
    return res
