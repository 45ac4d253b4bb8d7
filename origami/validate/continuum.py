"""The elastic sheet (``material.in_plane = "elastic"``) against continuum mechanics.

Two cases on structured, refined meshes of a rectangular strip (length ``L`` along x, width
``w``, thickness ``t``, Young's modulus ``E``, Poisson's ratio ``nu``), each solved for its
static equilibrium under MuJoCo's own passive forces (Newton's method on ``qfrc_passive``
with a finite-difference Jacobian; no dynamics, so neither the integrator nor the timestep
enters):

``strip_stretch``
    The left end held in x (one vertex also in y), the right end pulled by a total force
    ``F`` spread over its vertices as a uniform traction.  Plane-stress linear elasticity
    gives a uniform strain ``eps_x = F / (E t w)`` and lateral contraction
    ``eps_y = -nu eps_x``; the case reports the measured ``E`` and ``nu``.
``plate_strip``
    Both ends simply supported, loaded by its own weight.  Cylindrical bending of a plate of
    rigidity ``D = E t^3 / (12 (1 - nu^2))`` gives the deflection curve; the case reports the
    fitted amplitude against it.  (A clamped end cannot be expressed with vertex joints on
    the refined mesh without an O(h) uncertainty in the clamp line, hence simple supports on
    the exact boundary lines.)

The membrane is MuJoCo's flex stretch elasticity (``elastic2d`` "both": stretch and
bending); the bending blocks are the package's (:mod:`origami.sim.bending`), with the face
rigidity factor 1 so that faces bend with the physical ``D``.

Examples
--------
>>> r = strip_stretch(4)
>>> abs(r["young_error"]) < 0.05, abs(r["poisson_error"]) < 0.05
(True, True)
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "convergence_table",
    "cylinder_energy_ratio",
    "navier_deflection",
    "plate_navier",
    "plate_strip",
    "static_equilibrium",
    "strip_fold",
    "strip_stretch",
]


def strip_fold(length: float, width: float, nx: int, ny: int) -> dict:
    """A structured triangulated strip as an inline FOLD (``nx x ny`` cells, two triangles
    each, diagonals alternating so the mesh has no preferred shear direction); interior
    edges are ``J`` (joins between faces, not creases: they bend with the sheet's ``D``).

    >>> f = strip_fold(1.0, 0.5, 2, 1)
    >>> len(f["vertices_coords"]), len(f["faces_vertices"])
    (6, 4)
    """
    xs, ys = np.linspace(0.0, length, nx + 1), np.linspace(0.0, width, ny + 1)

    def vid(i, j):
        return j * (nx + 1) + i

    verts = [[float(x), float(y)] for y in ys for x in xs]
    faces = []
    for j in range(ny):
        for i in range(nx):
            a, b, c, d = vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)
            if (i + j) % 2 == 0:
                faces += [[a, b, c], [a, c, d]]
            else:
                faces += [[a, b, d], [b, c, d]]
    edges: dict = {}
    for f in faces:
        for k in range(3):
            e = tuple(sorted((f[k], f[(k + 1) % 3])))
            edges[e] = edges.get(e, 0) + 1
    ev = sorted(edges)
    return {"vertices_coords": verts, "edges_vertices": [list(e) for e in ev],
            "edges_assignment": ["B" if edges[e] == 1 else "J" for e in ev],
            "faces_vertices": faces}


def _rectangle_fold(length: float, width: float, n: int) -> dict:
    """One rectangular face whose boundary carries ``n`` segments per width (and as many per
    unit length): its vertices are pattern vertices (joints may name them), and
    ``pattern.mesh`` refinement fills the inside."""
    nx = int(round(n * length / width))
    pts = ([[length * i / nx, 0.0] for i in range(nx)]
           + [[length, width * j / n] for j in range(n)]
           + [[length * (nx - i) / nx, width] for i in range(nx)]
           + [[0.0, width * (n - j) / n] for j in range(n)])
    k = len(pts)
    return {"vertices_coords": pts, "edges_vertices": [[i, (i + 1) % k] for i in range(k)],
            "edges_assignment": ["B"] * k, "faces_vertices": [list(range(k))]}


def _scene(fold: dict, young, poisson, thickness, joints) -> dict:
    return {"version": 1, "name": "continuum", "pattern": {"fold": fold},
            "material": {"young": young, "poisson": poisson, "thickness": thickness,
                         "density": 1000.0, "face_rigidity": 1.0, "in_plane": "elastic"},
            "gravity": [0, 0, 0], "joints": joints,
            "sim": {"timestep": 1e-4, "record": ["positions"]}}


def static_equilibrium(built, load: np.ndarray, *, iterations: int = 8,
                       rtol: float = 1e-10) -> np.ndarray:
    """``qpos`` where MuJoCo's passive force balances the generalised load ``(nv,)``.

    Newton's method with a central finite-difference Jacobian of ``qfrc_passive``; stops
    when the residual is below ``rtol`` x the load.
    """
    import mujoco

    m = built.model
    d = mujoco.MjData(m)
    f = np.asarray(load, dtype=float)
    q = m.qpos0.copy()
    scale = float(np.abs(built.start).max()) or 1.0
    h = 1e-7 * scale

    def passive(qq):
        d.qpos[:] = qq
        d.qvel[:] = 0.0
        # positions and velocities only: the passive force needs no acceleration solve
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fwdVelocity(m, d)
        return d.qfrc_passive.copy()

    for _ in range(iterations):
        r = passive(q) + f
        if np.abs(r).max() <= rtol * max(np.abs(f).max(), 1e-300):
            break
        jac = np.empty((m.nv, m.nv))
        for j in range(m.nv):
            e = np.zeros(m.nv)
            e[j] = h
            jac[:, j] = (passive(q + e) - passive(q - e)) / (2 * h)
        q = q - np.linalg.solve(jac, r)
    return q


def _positions(built, q: np.ndarray) -> np.ndarray:
    x = built.start.copy()
    for v, dofs in enumerate(built.vertex_qpos):
        for adr, ax in dofs:
            x[v] += q[adr] * ax
    return x


def strip_stretch(n: int, *, length: float = 0.1, width: float = 0.04, young: float = 1e6,
                  poisson: float = 0.3, thickness: float = 1e-3,
                  strain: float = 1e-4) -> dict:
    """Uniaxial stretch of a strip meshed with ``(2n) x n`` cells (see the module docs).

    Returns a dict with ``vertices``, the measured ``young`` and ``poisson``, and their
    relative errors.
    """
    from origami.sim.build import build_model
    from origami.sim.scene import load_scene

    nx, ny = 2 * n, n
    fold = strip_fold(length, width, nx, ny)
    x = np.array(fold["vertices_coords"])
    left = np.flatnonzero(np.isclose(x[:, 0], 0.0))
    right = np.flatnonzero(np.isclose(x[:, 0], length))
    anchor = int(left[np.argmin(x[left, 1])])
    rest = [v for v in range(len(x)) if v not in set(left.tolist())]
    joints = [{"vertices": [int(v) for v in left if v != anchor], "type": "slide", "axes": "y"},
              {"vertex": anchor, "type": "pinned"},
              {"vertices": [int(v) for v in rest], "type": "slide", "axes": "xy"}]
    built = build_model(load_scene(_scene(fold, young, poisson, thickness, joints)))
    force = young * thickness * width * strain
    # a uniform traction: each right-end vertex carries its share of the end's length
    yr = np.sort(x[right, 1])
    share = np.zeros(len(yr))
    share[:-1] += np.diff(yr) / 2
    share[1:] += np.diff(yr) / 2
    load = np.zeros(built.model.nv)
    order = right[np.argsort(x[right, 1])]
    for v, s in zip(order, share / width, strict=True):
        for adr, ax in built.vertex_qpos[v]:
            load[adr] += force * s * ax[0]
    q = static_equilibrium(built, load)
    p = _positions(built, q)
    eps_x = float(np.mean(p[right, 0] - x[right, 0])) / length
    mid = np.flatnonzero(np.isclose(x[:, 0], x[nx // 2, 0]))
    ymin, ymax = mid[np.argmin(x[mid, 1])], mid[np.argmax(x[mid, 1])]
    eps_y = float((p[ymax, 1] - p[ymin, 1]) - width) / width
    e_meas = force / (thickness * width * eps_x)
    nu_meas = -eps_y / eps_x
    return {"case": "strip_stretch", "n": n, "vertices": len(x), "young": e_meas,
            "poisson": nu_meas, "young_error": e_meas / young - 1.0,
            "poisson_error": nu_meas / poisson - 1.0}


def plate_strip(n: int, *, length: float = 0.1, width: float = 0.02, young: float = 1e10,
                poisson: float = 0.3, thickness: float = 5e-4, density: float = 1000.0,
                gravity: float = 9.81) -> dict:
    """Simply supported plate strip under its own weight, refined to about ``n`` triangles
    across the width (module docs).

    The strip is the pattern's one rectangular face refined by ``pattern.mesh`` (so every
    interior edge is a face edge and bends with ``D``); the lines ``x = 0`` and ``x = L``
    are held in z.  Cylindrical bending under the load ``q = rho g t`` per area gives
    ``w(x) = q x (L^3 - 2 L x^2 + x^3) / (24 D)``; the measured deflections are fitted by
    ``a w(x)`` (least squares over all vertices) and the case reports ``a - 1``.
    """
    from origami.sim.build import build_model
    from origami.sim.scene import load_scene

    h = width / n
    fold = _rectangle_fold(length, width, n)
    doc = _scene(fold, young, poisson, thickness, [])
    doc["pattern"]["mesh"] = {"max_area": 0.5 * h * h, "min_angle": 28}
    doc["material"]["density"] = density
    x = np.array(fold["vertices_coords"])
    ends = np.flatnonzero(np.isclose(x[:, 0], 0.0) | np.isclose(x[:, 0], length))
    anchor = int(ends[0])
    other = int(ends[np.argmax(np.abs(x[ends, 0] - x[anchor, 0]))])
    joints = [{"vertices": [int(v) for v in ends if v not in (anchor, other)], "type": "slide",
               "axes": "xy"},
              {"vertex": anchor, "type": "pinned"},
              {"vertex": other, "type": "slide", "axes": "x"}]
    doc["joints"] = joints
    built = build_model(load_scene(doc))
    load = np.zeros(built.model.nv)
    for v, dofs in enumerate(built.vertex_qpos):
        for adr, ax in dofs:
            load[adr] -= built.masses[v] * gravity * ax[2]
    q = static_equilibrium(built, load)
    p = _positions(built, q)
    got = -(p[:, 2] - built.start[:, 2])
    d_plate = young * thickness**3 / (12 * (1 - poisson**2))
    qa = density * gravity * thickness
    xx = built.start[:, 0]
    theory = qa * xx * (length**3 - 2 * length * xx**2 + xx**3) / (24 * d_plate)
    amp = float(got @ theory / (theory @ theory))
    return {"case": "plate_strip", "n": n, "vertices": int(built.mesh.pattern.num_vertices),
            "max_deflection": float(got.max()), "theory_max": float(theory.max()),
            "error": amp - 1.0}


def cylinder_energy_ratio(nx: int, ny: int, axis: int = 0, *, length: float = 0.1,
                          width: float = 0.02) -> float:
    """Bending energy of the strip mesh wrapped on a cylinder, over ``D kappa^2 A / 2``.

    The package's panel blocks at flat rest are MuJoCo's cotangent blocks (hinge stiffness
    ``D |e|^2 / (A1 + A2)``, energy ``k (1 - cos theta)``), so this is their energy for a
    uniform curvature along ``axis`` (0: about y, 1: about x), with ``D = kappa = 1``.
    Boundary edges carry no bending, so the ratio is below 1 by the half cells along the
    two boundary lines the curvature crosses: ``1 - 1/nx`` (``1 - 1/ny`` for axis 1).

    >>> round(cylinder_energy_ratio(20, 4), 4)
    0.95
    """
    from origami.pattern.geometry import edge_triangle_pairs, fold_angles

    f = strip_fold(length, width, nx, ny)
    x2 = np.array(f["vertices_coords"])
    tri = np.array(f["faces_vertices"])
    ev = np.array(f["edges_vertices"])
    e1, e2 = x2[tri[:, 1]] - x2[tri[:, 0]], x2[tri[:, 2]] - x2[tri[:, 0]]
    cross = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    tri[cross < 0] = tri[cross < 0][:, [0, 2, 1]]
    area = 0.5 * np.abs(cross)
    x = np.column_stack([x2, np.zeros(len(x2))])
    s = x2[:, axis]
    x[:, axis], x[:, 2] = np.sin(s), 1.0 - np.cos(s)  # radius 1: kappa = 1
    pairs = edge_triangle_pairs(tri, ev)
    inner = (pairs >= 0).all(axis=1)
    theta = fold_angles(x, tri, ev[inner], pairs[inner])
    l2 = np.sum((x2[ev[inner, 1]] - x2[ev[inner, 0]]) ** 2, axis=1)
    k = l2 / (area[pairs[inner, 0]] + area[pairs[inner, 1]])
    return float(np.sum(k * (1 - np.cos(theta))) / (0.5 * length * width))


def navier_deflection(x: np.ndarray, y: np.ndarray, a: float, b: float, q: float,
                      d_plate: float, terms: int = 99) -> np.ndarray:
    """Navier series of a plate ``a x b`` simply supported on all edges, uniform load ``q``.

    ``w = sum_{m,n odd} 16 q / (pi^6 D m n (m^2/a^2 + n^2/b^2)^2) sin(m pi x/a) sin(n pi y/b)``

    >>> w = navier_deflection(np.array([0.5]), np.array([0.5]), 1.0, 1.0, 1.0, 1.0)
    >>> round(float(w[0]), 5)  # Timoshenko: 0.00406 q a^4 / D for the square
    0.00406
    """
    w = np.zeros(np.broadcast(x, y).shape)
    for m in range(1, terms + 1, 2):
        for n in range(1, terms + 1, 2):
            c = 16 * q / (np.pi**6 * d_plate * m * n * (m**2 / a**2 + n**2 / b**2) ** 2)
            w = w + c * np.sin(m * np.pi * x / a) * np.sin(n * np.pi * y / b)
    return w


def plate_navier(n: int, *, side: float = 0.1, young: float = 1e10, poisson: float = 0.3,
                 thickness: float = 5e-4, density: float = 1000.0,
                 gravity: float = 9.81) -> dict:
    """A square plate simply supported on all four edges under its own weight, on an
    ``n x n``-cell structured mesh, against the Navier series with ``D``.

    With ``w = 0`` on the whole boundary the Gaussian-curvature term of the plate energy
    integrates to zero, so this case measures ``D`` alone (unlike :func:`plate_strip`,
    whose free edges also test that term).
    """
    from origami.sim.build import build_model
    from origami.sim.scene import load_scene

    fold = strip_fold(side, side, n, n)
    x = np.array(fold["vertices_coords"])
    edge = np.flatnonzero(np.isclose(x[:, 0], 0.0) | np.isclose(x[:, 0], side)
                          | np.isclose(x[:, 1], 0.0) | np.isclose(x[:, 1], side))
    anchor, other = 0, n  # (0, 0) and (side, 0)
    joints = [{"vertices": [int(v) for v in edge if v not in (anchor, other)], "type": "slide",
               "axes": "xy"},
              {"vertex": anchor, "type": "pinned"},
              {"vertex": other, "type": "slide", "axes": "x"}]
    doc = _scene(fold, young, poisson, thickness, joints)
    doc["material"]["density"] = density
    built = build_model(load_scene(doc))
    load = np.zeros(built.model.nv)
    for v, dofs in enumerate(built.vertex_qpos):
        for adr, ax in dofs:
            load[adr] -= built.masses[v] * gravity * ax[2]
    q = static_equilibrium(built, load)
    p = _positions(built, q)
    got = -(p[:, 2] - built.start[:, 2])
    d_plate = young * thickness**3 / (12 * (1 - poisson**2))
    theory = navier_deflection(built.start[:, 0], built.start[:, 1], side, side,
                               density * gravity * thickness, d_plate)
    centre = int(np.argmin(np.hypot(x[:, 0] - side / 2, x[:, 1] - side / 2)))
    return {"case": "plate_navier", "n": n, "vertices": len(x),
            "centre_deflection": float(got[centre]), "theory_centre": float(theory[centre]),
            "error": float(got[centre] / theory[centre]) - 1.0}


def convergence_table(ns=(2, 4, 8)) -> list[dict]:
    """Both cases at increasing refinement (rows of :func:`strip_stretch`/:func:`plate_strip`)."""
    rows = [strip_stretch(n) for n in ns]
    rows += [plate_navier(2 * n) for n in ns]
    return rows
