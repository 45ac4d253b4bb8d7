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
    Both ends simply supported, free long edges, loaded by its own weight: the beam curve
    of rigidity ``E t^3 / 12 = D (1 - nu^2)`` (the free edges curl anticlastically).
``plate_cylinder``
    The same strip supported on all four edges: cylindrical bending across the width,
    rigidity ``D = E t^3 / (12 (1 - nu^2))``, against the Navier series.

(A clamped end cannot be expressed with vertex joints without an O(h) uncertainty in the
clamp line, hence simple supports on the exact boundary lines.)  Both plate cases run on the
package's refined meshing of the rectangle or on an equilateral lattice
(:func:`lattice_strip_fold`), by MuJoCo's static equilibrium or by the linear hinge solve.

The membrane is MuJoCo's flex stretch elasticity (``elastic2d`` "both": stretch and
bending); the bending blocks are the package's (:mod:`origami.sim.bending`), with the face
rigidity factor 1: hinges of stiffness ``D* |e|^2 / (A1 + A2)``, a plate of Poisson ratio
-1/3 whatever the material's (:mod:`origami.sim.plate_bending`).

Examples
--------
>>> r = strip_stretch(4)
>>> abs(r["young_error"]) < 0.05, abs(r["poisson_error"]) < 0.05
(True, True)
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "convergence_table",
    "lattice_strip_fold",
    "plate_cylinder",
    "cases",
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
    return _fold_from_faces(verts, faces)


def lattice_strip_fold(length: float, width: float, n: int) -> dict:
    """A strip meshed by the equilateral lattice: ``n`` rows across the width, rows along
    ``x``, alternate rows offset by half a cell, the two ends cut straight (half cells
    there).  Interior edges are ``J``.  Away from its ends every edge has the same stencil,
    so the sheet is the ``nu = -1/3`` plate of :mod:`origami.sim.plate_bending` exactly.

    >>> f = lattice_strip_fold(0.1, 0.02, 2)
    >>> len(f["vertices_coords"]), len(f["faces_vertices"])
    (31, 38)
    """
    dy = width / n
    nx = int(round(length / (2 * dy / math.sqrt(3))))
    verts, rows = [], []
    for j in range(n + 1):
        off = 0.5 * (j % 2)
        xs = sorted({0.0, length, *[(i + off) * length / nx for i in range(nx + 1)
                                    if (i + off) * length / nx < length * (1 - 1e-12)]})
        rows.append(list(range(len(verts), len(verts) + len(xs))))
        verts += [[float(x), j * dy] for x in xs]
    faces = []
    for j in range(n):
        a, b = rows[j], rows[j + 1]
        i = k = 0
        while i < len(a) - 1 or k < len(b) - 1:  # zip the two rows together
            if k == len(b) - 1 or (i < len(a) - 1 and verts[a[i + 1]][0] <= verts[b[k + 1]][0]):
                faces.append([a[i], a[i + 1], b[k]])
                i += 1
            else:
                faces.append([a[i], b[k + 1], b[k]])
                k += 1
    return _fold_from_faces(verts, faces)


def _fold_from_faces(verts: list, faces: list) -> dict:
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


def static_equilibrium(built, load: np.ndarray, *, iterations: int = 30,
                       rtol: float = 1e-5, basis: np.ndarray | None = None) -> np.ndarray:
    """``qpos`` where MuJoCo's passive force balances the generalised load ``(nv,)``.

    A chord (modified Newton) iteration: the central finite-difference Jacobian of
    ``qfrc_passive`` at the start, factored, then reused while the residual at least
    halves per step, refreshed when it does not (these small-strain cases are nearly
    linear, so this costs one or two Jacobians); stops when the residual is below
    ``rtol`` x the load.  The residual's floor is the finite-difference noise of MuJoCo's
    forces: measured 8e-7 x the load on the plate strips (Newton steps do not lower it),
    hence ``rtol = 1e-5``, which moves a deflection by about that fraction.

    ``basis`` (nv, r), optional: solve in the subspace ``qpos = basis @ r`` only (a linear
    kinematic constraint; the residual is then the load and passive force projected on it).

    Raises
    ------
    SimulationError
        When the residual does not fall below ``rtol`` within ``iterations``.
    """
    import mujoco
    from scipy.linalg import lu_factor, lu_solve

    from origami.errors import SimulationError

    m = built.model
    d = mujoco.MjData(m)
    t_mat = np.eye(m.nv) if basis is None else np.asarray(basis, dtype=float)
    f = t_mat.T @ np.asarray(load, dtype=float)
    r_q = np.linalg.lstsq(t_mat, m.qpos0, rcond=None)[0]
    scale = float(np.abs(built.start).max()) or 1.0
    h = 1e-7 * scale / max(float(np.abs(t_mat).max()), 1e-300)

    def passive(rr):
        d.qpos[:] = t_mat @ rr
        d.qvel[:] = 0.0
        # positions and velocities only: the passive force needs no acceleration solve
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fwdVelocity(m, d)
        return t_mat.T @ d.qfrc_passive

    def factor(rr):
        nr = len(rr)
        jac = np.empty((nr, nr))
        for j in range(nr):
            e = np.zeros(nr)
            e[j] = h
            jac[:, j] = (passive(rr + e) - passive(rr - e)) / (2 * h)
        return lu_factor(jac)

    q = r_q
    lu = factor(q)
    limit = rtol * max(np.abs(f).max(), 1e-300)
    last = np.inf
    for _ in range(iterations):
        r = passive(q) + f
        res = float(np.abs(r).max())
        if res <= limit:
            return t_mat @ q
        if res > 0.5 * last:  # the chord stalls: a Newton step (fresh Jacobian)
            lu = factor(q)
        last = res
        q = q - lu_solve(lu, r)
    raise SimulationError(f"static equilibrium: residual {res:.3g} above {limit:.3g} after "
                          f"{iterations} iterations")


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
                gravity: float = 9.81, mesh: str = "refined", linear: bool = False) -> dict:
    """Simply supported plate strip (free long edges) under its own weight (module docs).

    The lines ``x = 0`` and ``x = L`` are held in z.  Under the load ``q = rho g t`` per
    area, linear plate theory with free long edges gives the beam curve ``w(x) = q x (L^3 -
    2 L x^2 + x^3) / (24 D (1 - nu^2))``: the moment ``M`` per width bends the strip to ``w
    = -M (x^2 - nu y^2) / (2 D (1 - nu^2))``, which meets the free-edge conditions
    (``M_yy = 0``) exactly, so the strip curls anticlastically and its rigidity is ``D (1 -
    nu^2) = E t^3 / 12``, not ``D`` (``D`` holds where the curl is prevented,
    :func:`plate_cylinder`).  The deflections are fitted by ``a w(x)`` (least squares over
    all vertices): ``error = a - 1``, and ``plate_error`` the same against ``D``.

    ``mesh``: ``"refined"`` or ``"lattice"`` (``_strip_scene``); ``linear=True`` solves the
    linearised hinge problem (:func:`~origami.sim.plate_bending.hinge_deflection`: the same
    mesh, stiffnesses and lumped loads, no MuJoCo, so 10^4 vertices take seconds) instead
    of MuJoCo's static equilibrium (one finite-difference Jacobian of every dof).
    """
    doc, _ = _strip_scene(n, length, width, young, poisson, thickness, density, mesh)

    def ends(p):
        return np.isclose(p[:, 0], 0.0) | np.isclose(p[:, 0], length)

    xv, got = _deflection(doc, poisson, density, thickness, gravity, ends, linear)
    d_plate = young * thickness**3 / (12 * (1 - poisson**2))
    xx = xv[:, 0]
    plate = density * gravity * thickness * xx * (length**3 - 2 * length * xx**2 + xx**3) \
        / (24 * d_plate)
    beam = plate / (1 - poisson**2)  # free long edges: rigidity D (1 - nu^2) = E t^3 / 12
    amp = float(got @ beam / (beam @ beam))
    amp_plate = float(got @ plate / (plate @ plate))
    return {"case": "plate_strip", "mesh": mesh, "n": n, "poisson": poisson,
            "vertices": len(xv), "h": width / n, "max_deflection": float(got.max()),
            "theory_max": float(beam.max()), "error": amp - 1.0, "plate_error": amp_plate - 1.0}


def plate_cylinder(n: int, *, length: float = 0.1, width: float = 0.02, young: float = 1e10,
                   poisson: float = 0.3, thickness: float = 5e-4, density: float = 1000.0,
                   gravity: float = 9.81, mesh: str = "refined", linear: bool = False) -> dict:
    """The plate strip of :func:`plate_strip` in cylindrical bending, against ``D``.

    The same mesh, now simply supported on all four edges: it bends across its width
    between the long edges, and the supported short ends keep it from curling the other
    way, so away from the ends (``length = 5 width``) the plate is in cylindrical bending,
    ``w = q y (b^3 - 2 b y^2 + y^3) / (24 D)``, rigidity ``D`` itself.  The reference is the
    exact Navier series of the supported rectangle (:func:`navier_deflection`; it differs
    from that strip curve by 0.4 % at the centre); the deflections of all vertices are
    fitted by ``a w_navier``: ``error = a - 1``.  ``mesh``, ``linear``: as :func:`plate_strip`.
    """
    doc, _ = _strip_scene(n, length, width, young, poisson, thickness, density, mesh)

    def rim(p):
        return (np.isclose(p[:, 0], 0.0) | np.isclose(p[:, 0], length)
                | np.isclose(p[:, 1], 0.0) | np.isclose(p[:, 1], width))

    xv, got = _deflection(doc, poisson, density, thickness, gravity, rim, linear)
    d_plate = young * thickness**3 / (12 * (1 - poisson**2))
    ref = navier_deflection(xv[:, 0], xv[:, 1], length, width,
                            density * gravity * thickness, d_plate)
    amp = float(got @ ref / (ref @ ref))
    return {"case": "plate_cylinder", "mesh": mesh, "n": n, "poisson": poisson,
            "vertices": len(xv), "h": width / n, "max_deflection": float(got.max()),
            "theory_max": float(ref.max()), "error": amp - 1.0}


def _deflection(doc, poisson, density, thickness, gravity, line, linear):
    """``(xy (V, 2), w (V,))`` of the sheet of ``doc`` under its weight, ``w = 0`` on the
    vertices where ``line(xy)``: MuJoCo's static equilibrium or the linear hinge solve."""
    if linear:
        young = doc["material"]["young"]
        d_plate = young * thickness**3 / (12 * (1 - poisson**2))
        return _linear_deflection(doc, poisson, d_plate, density, thickness, gravity, line)
    doc = _supported_dofs_doc(doc, line)
    built, got = _self_weight_deflection(doc, gravity)
    return built.start[:, :2], got


def _strip_scene(n: int, length: float, width: float, young: float, poisson: float,
                 thickness: float, density: float, mesh: str = "refined"):
    """The plate strip's scene document and its pattern vertices (V, 2).

    ``mesh``: ``"refined"`` (one rectangular face refined by ``pattern.mesh`` to about ``n``
    triangles across, the package's meshing of a user's sheet) or ``"lattice"``
    (:func:`lattice_strip_fold`, ``n`` rows).
    """
    if mesh == "lattice":
        fold = lattice_strip_fold(length, width, n)
        doc = _scene(fold, young, poisson, thickness, [])
    elif mesh == "refined":
        h = width / n
        # 2n boundary segments per width: the refinement splits coarser boundary segments
        # in two (the same mesh either way), and only pattern vertices can carry joints
        fold = _rectangle_fold(length, width, 2 * n)
        doc = _scene(fold, young, poisson, thickness, [])
        doc["pattern"]["mesh"] = {"max_area": 0.5 * h * h, "min_angle": 28}
    else:
        raise ValueError(f"mesh must be 'refined' or 'lattice', not {mesh!r}")
    doc["material"]["density"] = density
    return doc, np.array(fold["vertices_coords"])[:, :2]


def _supported_dofs_doc(doc: dict, line) -> dict:
    """Simple supports (``w = 0``, in-plane free) on every vertex of the meshed sheet where
    ``line(xy) (V,) bool``; these must be pattern vertices (joints name only those)."""
    from origami.errors import SceneError
    from origami.sim.scene import load_scene
    from origami.sim.sheet import scene_mesh

    xv = scene_mesh(load_scene(doc)).pattern.vertices_coords[:, :2]
    on = np.flatnonzero(line(xv))
    if on.max() >= len(doc["pattern"]["fold"]["vertices_coords"]):
        raise SceneError("internal: the refinement added a vertex on a support line",
                         key="pattern.mesh")
    anchor = int(on[0])
    other = int(on[np.argmax(np.abs(xv[on, 0] - xv[anchor, 0]))])
    doc["joints"] = _simple_supports(on, anchor, other)
    return doc


def _linear_deflection(doc, poisson, d_plate, density, thickness, gravity, supported):
    """Mesh ``doc``'s sheet, solve the linear hinge problem under self weight with
    ``w = 0`` where ``supported(xy) (V,) bool``: ``(xy (V, 2), w (V,))``."""
    from origami.sim.plate_bending import hinge_deflection, plate_rigidity_factor
    from origami.sim.scene import load_scene
    from origami.sim.sheet import scene_mesh, vertex_masses

    mesh = scene_mesh(load_scene(doc))
    xv = mesh.pattern.vertices_coords[:, :2]
    tri = mesh.triangles
    ev = mesh.pattern.edges_vertices
    inner = (mesh.pairs >= 0).all(axis=1)
    e, pr = ev[inner], mesh.pairs[inner]
    flap = [(tp * ((tp != e[:, :1]) & (tp != e[:, 1:]))).sum(axis=1)
            for tp in (tri[pr[:, 0]], tri[pr[:, 1]])]
    st = np.column_stack([e, flap[0], flap[1]])
    e1, e2 = xv[tri[:, 1]] - xv[tri[:, 0]], xv[tri[:, 2]] - xv[tri[:, 0]]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    length2 = np.sum((xv[e[:, 1]] - xv[e[:, 0]]) ** 2, axis=1)
    k = d_plate * plate_rigidity_factor(poisson) * length2 / area[pr].sum(axis=1)
    load = vertex_masses(mesh, density, thickness) * gravity
    got = hinge_deflection(xv, st, k, load, np.flatnonzero(supported(xv)))
    return xv, got


def _simple_supports(supported, anchor: int, other: int) -> list:
    """Joints holding the vertices ``supported`` in z (free in x, y), with ``anchor`` pinned
    and ``other`` sliding in x only (the in-plane rigid motions removed)."""
    return [{"vertices": [int(v) for v in supported if v not in (anchor, other)],
             "type": "slide", "axes": "xy"},
            {"vertex": int(anchor), "type": "pinned"},
            {"vertex": int(other), "type": "slide", "axes": "x"}]


def _self_weight_deflection(doc: dict, gravity: float):
    """Build ``doc``, load every vertex with its weight, solve the static equilibrium:
    ``(built, deflection (V,))``, downward positive."""
    from origami.sim.build import build_model
    from origami.sim.scene import load_scene

    built = build_model(load_scene(doc))
    load = np.zeros(built.model.nv)
    for v, dofs in enumerate(built.vertex_qpos):
        for adr, ax in dofs:
            load[adr] -= built.masses[v] * gravity * ax[2]
    q = static_equilibrium(built, load)
    return built, -(_positions(built, q)[:, 2] - built.start[:, 2])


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
    fold = strip_fold(side, side, n, n)
    x = np.array(fold["vertices_coords"])
    edge = np.flatnonzero(np.isclose(x[:, 0], 0.0) | np.isclose(x[:, 0], side)
                          | np.isclose(x[:, 1], 0.0) | np.isclose(x[:, 1], side))
    anchor, other = 0, n  # (0, 0) and (side, 0)
    doc = _scene(fold, young, poisson, thickness, _simple_supports(edge, anchor, other))
    doc["material"]["density"] = density
    built, got = _self_weight_deflection(doc, gravity)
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


# ----------------------------------------------------------------------------- the family
#: Mesh parameters ``n`` of the registered cases (cells across the width) and their tolerance
#: (relative error on the finest mesh, issue 11: 5 %).
STRETCH_MESHES = (2, 4, 8)
PLATE_MESHES = (2, 4, 8)
CONTINUUM_RTOL = 0.05
#: The plate case's Poisson ratio (within the hinge sheet's 5 % range, plate_bending), and
#: the ratios and meshes of its recorded table.
PLATE_POISSON = 0.3
POISSON_TABLE = (0.0, 0.3, 0.45)
POISSON_TABLE_MESHES = (4, 8)


def _continuum_result(name, desc, rows, errors, st):
    from origami.validate.result import CaseResult

    res = CaseResult(case=name, kind="continuum", description=desc, settings=st.to_dict(),
                     theory="linear plane-stress elasticity / Kirchhoff plate")
    res.extra["convergence"] = rows
    res.extra["errors"] = {k: [float(r[k]) for r in rows] for k in errors}
    res.extra["rtol"] = CONTINUUM_RTOL
    for k in errors:
        res.checks[f"{k}_finest_within_rtol"] = abs(float(rows[-1][k])) <= CONTINUUM_RTOL
    res.passed = all(res.checks.values())
    return res


def cases() -> list:
    """The continuum cases of the elastic sheet (``kind = "continuum"``): each runs its
    meshes from coarse to fine and keeps the table in ``extra["convergence"]``.

    >>> [c.name for c in cases()]
    ['continuum_strip_stretch', 'continuum_plate_strip']
    """
    import time
    import warnings

    from origami.validate.result import Case

    def stretch(st):
        t0 = time.perf_counter()
        rows = [strip_stretch(n) for n in STRETCH_MESHES]
        res = _continuum_result("continuum_strip_stretch", d1, rows,
                                ("young_error", "poisson_error"), st)
        res.wall_time_s = time.perf_counter() - t0
        return res

    def plate(st):
        from origami.sim.plate_bending import PlateBendingWarning, plate_bending_error

        t0 = time.perf_counter()
        rows = []
        for n in PLATE_MESHES:
            free = plate_strip(n, poisson=PLATE_POISSON, mesh="lattice")
            cyl = plate_cylinder(n, poisson=PLATE_POISSON, mesh="lattice")
            rows.append({**free, "cylinder_error": cyl["error"]})
        res = _continuum_result("continuum_plate_strip", d2, rows,
                                ("error", "cylinder_error"), st)
        res.extra["plate_errors"] = [float(r["plate_error"]) for r in rows]
        # the Poisson ratios the hinge sheet cannot take, by the linear hinge solve (the
        # same model, checked against MuJoCo's static solve in the tests): recorded with
        # the error the derivation expects, not checked
        table = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PlateBendingWarning)
            for mesh in ("lattice", "refined"):
                for nu in POISSON_TABLE:
                    for n in POISSON_TABLE_MESHES:
                        a = plate_strip(n, poisson=nu, mesh=mesh, linear=True)
                        b = plate_cylinder(n, poisson=nu, mesh=mesh, linear=True)
                        e = plate_bending_error(nu)
                        table.append({"mesh": mesh, "poisson": nu, "n": n,
                                      "vertices": a["vertices"], "free_error": a["error"],
                                      "cylinder_error": b["error"],
                                      "expected_free": 1 / (1 + e["free_strip"]) - 1,
                                      "expected_cylinder": 1 / (1 + e["cylinder"]) - 1})
        res.extra["poisson_table"] = table
        res.wall_time_s = time.perf_counter() - t0
        return res

    d1 = ("elastic strip stretched uniaxially: E and nu measured against F = E t w strain "
          f"and eps_y = -nu eps_x, meshes n = {STRETCH_MESHES}")
    d2 = ("elastic plate strip under its weight on equilateral-lattice meshes, nu = "
          f"{PLATE_POISSON}: free long edges (ends supported) against plate theory's E t^3/12 "
          "and cylindrical bending (all edges supported) against D = E t^3/(12(1-nu^2)), "
          f"meshes n = {PLATE_MESHES}; nu = {POISSON_TABLE} by the linear hinge solve in "
          "extra['poisson_table'] (a hinge sheet is a nu = -1/3 plate: docs/science.md)")
    return [Case("continuum_strip_stretch", "continuum", d1, stretch, tier="fast",
                 family="continuum"),
            Case("continuum_plate_strip", "continuum", d2, plate, tier="standard",
                 family="continuum")]
