"""Waterbomb cases: the degree-6 waterbomb vertex (three degrees of freedom).

``waterbomb``
    Three alternate creases driven along an asymmetric path, the other three against the
    closure of the vertex (:func:`origami.kinematics.vertex.solve_closure`).
``waterbomb_tessellation``
    A 3 x 3 patch of the waterbomb tessellation (:func:`waterbomb_tessellation`: 14
    vertices, 3 of them interior degree-6 waterbomb vertices, 8 folding degrees of
    freedom), started in its uniform tube state (every mountain and every valley at one
    angle, which closes every interior vertex), the 8 folds outside a well-conditioned
    closure basis (QR with column pivoting of the closure Jacobian) driven at different
    rates, the other 9 against the closure of the whole sheet solved at the measured
    driving angles (:func:`origami.kinematics.folding.rigid_state` with the driven folds
    fixed).

>>> [c.name for c in cases()]
['waterbomb', 'waterbomb_tessellation']
"""

from __future__ import annotations

import math

import numpy as np

from origami.pattern import library
from origami.validate.harness import Motion, run_motion
from origami.validate.result import Case

__all__ = ["cases", "tessellation_motion", "waterbomb_motion", "waterbomb_tessellation"]


def waterbomb_motion(name="waterbomb", drive_time=2.0) -> Motion:
    from origami.kinematics.vertex import solve_closure

    cp = library.waterbomb_vertex()
    sectors = np.radians([45.0, 90.0, 45.0, 45.0, 90.0, 45.0])
    # alternate creases as coordinates: their closure Jacobian of the other three is
    # well conditioned along the whole symmetric motion (smallest singular value >= 0.13)
    driven = (0, 2, 4)
    compared = (1, 3, 5)

    def symmetric(valley):
        """The symmetric state with every valley at ``valley`` (mountains from closure)."""
        guess = np.array([-valley, valley, valley, -valley, valley, valley])
        return solve_closure(sectors, guess, fixed=[1, 2, 4, 5])

    lo_state = symmetric(math.radians(15.0))
    hi_state = symmetric(math.radians(120.0))
    # an asymmetric path: the three driven folds move at different rates
    lo_d = lo_state[list(driven)]
    hi_d = hi_state[list(driven)] * np.array([1.0, 0.9, 1.0])

    def schedule(u):
        return lo_d + (hi_d - lo_d) * u

    start = np.full(cp.num_edges, np.nan)
    start[:6] = lo_state

    def predict(drv):
        out, prev = [], lo_state.copy()
        for row in drv:
            guess = prev.copy()
            guess[list(driven)] = row
            prev = solve_closure(sectors, guess, fixed=list(driven), tol=1e-13)
            out.append(prev[list(compared)])
        return np.array(out)

    return Motion(name=name, pattern={"library": "waterbomb_vertex", "params": {}}, cp=cp,
                   start=start, pinned=(0, 1, 2), driven=driven, schedule=schedule,
                   compared=compared, predict=predict, drive_time=drive_time)


def _waterbomb_case():
    desc = "waterbomb vertex (degree 6, 3 dof): folds 0, 2, 4 driven, 1, 3, 5 against closure"

    def run(st):
        return run_motion(waterbomb_motion(), st, tolerance=0.5, description=desc)
    return Case("waterbomb", "motion", desc, run, tier="standard", tolerance_deg=0.5,
                family="waterbomb")




def waterbomb_tessellation(nx: int = 3, ny: int = 3):
    """A patch of the waterbomb tessellation: right isosceles triangles between the lines
    ``y = j`` (mountains), with diagonals (valleys) from the lattice points ``x + y`` even,
    ``0 <= x <= 2 nx``, ``0 <= y <= ny``; every interior vertex is the degree-6 waterbomb
    vertex (sectors 45, 90, 45, 45, 90, 45).

    Returns
    -------
    CreasePattern
        Counter-clockwise triangles; boundary edges ``B``.

    >>> cp = waterbomb_tessellation(3, 3)
    >>> cp.num_vertices, cp.num_edges, cp.num_faces
    (14, 28, 15)
    """
    from origami.pattern.model import CreasePattern

    width = 2 * int(nx)
    pts: dict = {}

    def vid(p):
        return pts.setdefault(p, len(pts))

    tris = []
    for j in range(int(ny)):
        for x in range(0, width - 1):
            if (x + j) % 2 == 0:  # base on y = j, apex above
                tris.append(((x, j), (x + 2, j), (x + 1, j + 1)))
            if (x + j + 1) % 2 == 0:  # base on y = j + 1, apex below
                tris.append(((x + 1, j), (x + 2, j + 1), (x, j + 1)))
    faces = [[vid(p) for p in t] for t in tris]
    xy = np.array(sorted(pts, key=pts.get), dtype=float)
    for f in faces:
        a, b, c = xy[f]
        if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) < 0:
            f[1], f[2] = f[2], f[1]
    count: dict = {}
    for f in faces:
        for k in range(3):
            e = tuple(sorted((f[k], f[(k + 1) % 3])))
            count[e] = count.get(e, 0) + 1
    ev = np.array(sorted(count), dtype=np.int64)
    letters = np.array(["B" if count[(a, b)] == 1 else ("M" if xy[a, 1] == xy[b, 1] else "V")
                        for a, b in ev.tolist()])
    return CreasePattern(xy, ev, letters, None, [tuple(f) for f in faces],
                         source=f"origami.validate:waterbomb_tessellation({nx},{ny})")


def _fold_dict(cp) -> dict:
    return {"vertices_coords": cp.vertices_coords.tolist(),
            "edges_vertices": cp.edges_vertices.tolist(),
            "edges_assignment": cp.edges_assignment.tolist(),
            "faces_vertices": [list(f) for f in cp.faces_vertices]}


def tessellation_motion(name="waterbomb_tessellation", nx=3, ny=3, valley_deg=30.0,
                        delta_deg=25.0, drive_time=2.0) -> Motion:
    """The uniform waterbomb state at ``valley_deg`` driven along the folds outside a
    closure basis by ``delta_deg`` times rates in [0.6, 1] (seeded)."""
    from scipy.linalg import qr

    from origami.kinematics.folding import closure_system, rigid_state
    from origami.kinematics.vertex import solve_closure

    cp = waterbomb_tessellation(nx, ny)
    sectors = np.radians([45.0, 90.0, 45.0, 45.0, 90.0, 45.0])
    v = math.radians(valley_deg)
    sym = solve_closure(sectors, np.array([-v, v, v, -v, v, v]), fixed=[1, 2, 4, 5])
    mountain = float(sym[0])
    fold = np.isin(cp.edges_assignment, ("M", "V"))
    start = np.where(cp.edges_assignment == "M", mountain,
                     np.where(cp.edges_assignment == "V", v, np.nan))
    system = closure_system(cp)
    hinges = np.asarray(system.hinges)
    jac = np.asarray(system.jacobian(start[hinges]))
    rank = int(np.linalg.matrix_rank(jac))
    _, _, piv = qr(jac, pivoting=True)
    compared = tuple(sorted(int(hinges[i]) for i in piv[:rank]))
    driven = tuple(int(e) for e in np.flatnonzero(fold) if int(e) not in compared)
    rates = np.random.default_rng(0).uniform(0.6, 1.0, len(driven))
    lo = start[list(driven)]
    hi = lo + np.sign(lo) * math.radians(delta_deg) * rates
    interior = set(map(int, system.interior))
    x = cp.vertices_coords
    fc = np.array([x[list(f)].mean(axis=0) for f in cp.faces_vertices])
    near = [i for i, f in enumerate(cp.faces_vertices) if interior & set(f)]
    face = near[int(np.argmin(np.linalg.norm(fc[near] - x.mean(axis=0), axis=1)))]

    def predict(drv):
        out, prev = [], start.copy()
        for row in drv:
            guess = prev.copy()
            guess[list(driven)] = row
            prev, _ = rigid_state(cp, guess, fixed=list(driven), root_face=face)
            out.append(prev[list(compared)])
        return np.array(out)

    return Motion(name=name, pattern={"fold": _fold_dict(cp)}, cp=cp, start=start,
                  pinned=tuple(int(q) for q in cp.faces_vertices[face]), driven=driven,
                  schedule=lambda u: lo + (hi - lo) * u, compared=compared, predict=predict,
                  drive_time=drive_time)


def _tessellation_case():
    desc = ("waterbomb tessellation 3x3 (3 interior degree-6 vertices, 8 dof): 8 folds "
            "driven from the uniform tube state, 9 against the sheet's closure")

    def run(st):
        return run_motion(tessellation_motion(), st, tolerance=0.5, description=desc)
    return Case("waterbomb_tessellation", "motion", desc, run, tier="fast",
                tolerance_deg=0.5, family="waterbomb")


def cases() -> list[Case]:
    """The waterbomb motion cases."""
    return [_waterbomb_case(), _tessellation_case()]
