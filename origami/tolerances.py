"""Named numerical tolerances: the one place the package's tolerance rules live.

Every numerical predicate in the package takes an explicit tolerance; when the caller gives
none, the default comes from here, scaled by the problem's own size (a length scale, an
area, the largest entry of a matrix).  A tolerance is therefore always *relative*: multiply
it by the scale it refers to.

=============================  =======  ====================================================
name                           value    meaning
=============================  =======  ====================================================
:data:`GEOMETRY_RTOL`          1e-9     lengths below this x the pattern size are zero:
                                        coincident vertices, points on edges, flatness of a
                                        pattern, planarity of faces
:data:`DEGENERACY_RTOL`        1e-12    a determinant, cross product or area below this x
                                        its scale is degenerate (parallel segments, sliver
                                        triangles); also round-off slack on range checks
:data:`CLOSURE_ATOL`           1e-12    closure / constraint residual (radians, or
                                        relative) that counts as solved
:data:`CLOSURE_SOLVE_ATOL`     1e-13    closure residual (radians) a Newton solve of a
                                        vertex aims at (below :data:`CLOSURE_ATOL`)
:data:`CLOSURE_POLISH_ATOL`    1e-14    the same when polishing a state already on a
                                        branch (degree-4 continuation)
:data:`LSTSQ_RCOND`            1e-12    singular values below this x the largest are
                                        dropped in least-squares solves
:data:`ANGLE_SLACK_DEG`        1e-9     round-off slack on angle ranges, degrees
:data:`COINCIDENT_RTOL`        1e-10    vertices closer than this x the pattern size are
                                        duplicates; edges shorter are zero-length
:data:`SHOELACE_RTOL`          1e-13    a face walk's signed area below this x size^2 is
                                        round-off of the shoelace sum (zero)
:data:`RANK_RTOL`              1e-9     closure-Jacobian rank threshold (continuation)
:data:`DEFAULT_FRICTION`       -        MuJoCo contact friction (slide, torsion, roll)
=============================  =======  ====================================================

Examples
--------
>>> from origami.tolerances import GEOMETRY_RTOL, scaled
>>> scaled(GEOMETRY_RTOL, 2.0)
2e-09
>>> scaled(GEOMETRY_RTOL, 0.0)   # a zero scale never gives a zero tolerance
1e-309
"""

from __future__ import annotations

__all__ = [
    "ANGLE_SLACK_DEG",
    "CLOSURE_ATOL",
    "CLOSURE_POLISH_ATOL",
    "CLOSURE_SOLVE_ATOL",
    "COINCIDENT_RTOL",
    "DEFAULT_FRICTION",
    "DEGENERACY_RTOL",
    "GEOMETRY_RTOL",
    "LSTSQ_RCOND",
    "RANK_RTOL",
    "SHOELACE_RTOL",
    "scaled",
]

GEOMETRY_RTOL: float = 1e-9
DEGENERACY_RTOL: float = 1e-12
CLOSURE_ATOL: float = 1e-12
CLOSURE_POLISH_ATOL: float = 1e-14
CLOSURE_SOLVE_ATOL: float = 1e-13
LSTSQ_RCOND: float = 1e-12
ANGLE_SLACK_DEG: float = 1e-9
COINCIDENT_RTOL: float = 1e-10
SHOELACE_RTOL: float = 1e-13

#: Rank threshold of closure Jacobians in continuation and of second-order branch tests:
#: singular values (or components) below this x ``max(1, sigma_max)`` are zero.
RANK_RTOL: float = 1e-9
DEFAULT_FRICTION: tuple[float, float, float] = (1.0, 0.005, 1e-4)

_TINY = 1e-300


def scaled(rtol: float, scale: float) -> float:
    """A relative tolerance times its scale, never exactly zero.

    Parameters
    ----------
    rtol : float
        Relative tolerance, e.g. :data:`GEOMETRY_RTOL`.
    scale : float
        The size it refers to (pattern size, area, matrix norm); its absolute value is used.

    Returns
    -------
    float
        ``rtol * max(|scale|, 1e-300)``.
    """
    return float(rtol) * max(abs(float(scale)), _TINY)
