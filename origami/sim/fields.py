"""Fields on the sheet from recorded positions: membrane strain and bending per triangle, fold
angle and moment per crease; export to VTK/XDMF (through meshio), drawing and animation.

Membrane strain (per triangle)
------------------------------
Each triangle's reference edges ``Dm = [X1 - X0, X2 - X0]`` (written in an orthonormal frame
``B = [b1, b2]`` of its reference plane, 2 x 2) and current edges ``Ds = [x1 - x0, x2 - x0]``
(3 x 2) give the constant deformation gradient ``F = Ds Dm^-1`` (3 x 2) and the Green-Lagrange
strain ``E = (F'F - I) / 2`` (2 x 2, reference frame), exact for any stretch and invariant
under rigid motions.  It is returned in 3D, ``B E B'`` (3 x 3, world axes of the reference
state), with its principal values.

Bending (per triangle)
----------------------
The integrated mean curvature of a triangulated surface is ``int H dA = sum_e theta_e |e| / 2``
over its edges (``theta_e`` the change of the signed dihedral angle, ``H = (k1 + k2)/2``;
e.g. a prism of N sides around a cylinder of radius R gives ``pi L`` against the exact
``A / (2R)``).  Splitting each edge's share equally between its two triangles,

    H_T = (1 / A_T) sum_{e in T} (theta_e - theta_e0) |e| / 4

(1/m, valley +); on the triangulated prism ``H_T = pi / (2 N R sin(pi/N)) -> 1/(2R)``.
Only the edges in ``edge_mask`` count (default the panel edges, so that folds are left to the
crease fields).

Creases
-------
Fold angle by :func:`origami.pattern.geometry.fold_angles` and the moment of the fold spring,
``M = k sin(theta - theta0)`` for the MuJoCo sheet's ``k (1 - cos)`` springs
(:mod:`origami.sim.build`) or ``k (theta - theta0)`` for a linear spring, N m.

Export and drawing
------------------
:func:`export_fields` writes one frame to any format meshio writes (``.vtu``, ``.vtk``, ...)
or a time series to ``.xdmf`` (self-contained XML: mesh of the start shape,
``displacement`` as point data: ParaView's *Warp By Vector* shows the motion).  In a single
frame, triangle fields and crease fields are two cell blocks (triangles and lines), each field
NaN on the other block; a time series puts the crease fields in ``<stem>_creases.xdmf``.
The series stays text XML on purpose: meshio 5.3's other XDMF formats are ``HDF`` (needs
h5py, which bundles its own libhdf5, a heavy dependency for this) and ``Binary``, which
writes one raw ``.bin`` file per array into the *current directory*, named after the
(temporary) file's stem -- neither beside the ``.xdmf`` nor atomic.  The single-frame ``.vtu``
is already binary (meshio's default: base64, zlib-compressed).
meshio is the optional dependency ``origami[fields]``.  :func:`plot_field` draws a triangle
field on the sheet (matplotlib), :func:`animate_field` writes a GIF (pillow) or MP4 (ffmpeg).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np

from origami.atomic import atomic_output
from origami.pattern.geometry import edge_triangle_pairs, fold_angles

__all__ = [
    "animate_field",
    "crease_fields",
    "result_fields",
    "export_fields",
    "membrane_strain",
    "plot_field",
    "sheet_fields",
    "triangle_bending",
    "write_run_fields",
    "RUN_FIELD_FILES",
    "RUN_FIELD_UNITS",
]


def _frames(ref, t):
    """Orthonormal frame (b1, b2) of each reference triangle and its 2 x 2 edge matrix."""
    e1 = ref[t[:, 1]] - ref[t[:, 0]]
    e2 = ref[t[:, 2]] - ref[t[:, 0]]
    n = np.cross(e1, e2)
    area = 0.5 * np.linalg.norm(n, axis=1)
    b1 = e1 / np.linalg.norm(e1, axis=1, keepdims=True)
    b2 = np.cross(n / (2 * area)[:, None], b1)
    Dm = np.stack([np.stack([np.einsum("ij,ij->i", e, b) for e in (e1, e2)], axis=1)
                   for b in (b1, b2)], axis=1)  # (T, 2, 2): rows b, columns edges
    return b1, b2, Dm, area


def membrane_strain(reference: np.ndarray, positions: np.ndarray, triangles: np.ndarray):
    """Green-Lagrange membrane strain of each triangle (module notes).

    Parameters
    ----------
    reference : (V, 3) float
        Unstrained shape.
    positions : (V, 3) float
        Current shape.
    triangles : (T, 3) int

    Returns
    -------
    strain : (T, 3, 3) float
        ``B E B'`` in the world axes of the reference state.
    principal : (T, 2) float
        Principal strains, largest first.

    Examples
    --------
    A 1 % stretch along x of a flat triangle:

    >>> X = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> E, p = membrane_strain(X, X * [1.01, 1, 1], np.array([[0, 1, 2]]))
    >>> round(float(E[0, 0, 0]), 8), round(float(p[0, 1]), 12)
    (0.01005, 0.0)
    """
    ref = np.asarray(reference, dtype=float)
    x = np.asarray(positions, dtype=float)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    b1, b2, Dm, _ = _frames(ref, t)
    Ds = np.stack([x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]], axis=2)  # (T, 3, 2)
    F = Ds @ np.linalg.inv(Dm)
    E2 = 0.5 * (np.transpose(F, (0, 2, 1)) @ F - np.eye(2))
    B = np.stack([b1, b2], axis=2)  # (T, 3, 2)
    E3 = B @ E2 @ np.transpose(B, (0, 2, 1))
    w = np.linalg.eigvalsh(E2)[:, ::-1]
    return E3, w


def triangle_bending(reference: np.ndarray, positions: np.ndarray, triangles: np.ndarray,
                     edges: np.ndarray, edge_mask: np.ndarray | None = None,
                     pairs: np.ndarray | None = None) -> np.ndarray:
    """Mean-curvature change ``H_T`` (1/m, valley +) of each triangle (module notes).

    Parameters
    ----------
    reference, positions : (V, 3) float
    triangles : (T, 3) int
    edges : (E, 2) int
        Edges of the triangulation (those between two triangles contribute).
    edge_mask : (E,) bool, optional
        Edges that count (default all).
    pairs : (E, 2) int, optional
        :func:`~origami.pattern.geometry.edge_triangle_pairs` of ``edges``.

    Returns
    -------
    (T,) float
    """
    ref = np.asarray(reference, dtype=float)
    x = np.asarray(positions, dtype=float)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    p = edge_triangle_pairs(t, e) if pairs is None else np.asarray(pairs, dtype=np.int64)
    mask = np.ones(len(e), bool) if edge_mask is None else np.asarray(edge_mask, bool)
    ok = mask & (p >= 0).all(axis=1)
    d = fold_angles(x, t, e[ok], p[ok]) - fold_angles(ref, t, e[ok], p[ok])
    d = np.angle(np.exp(1j * d))  # through +-pi
    length = np.linalg.norm(x[e[ok, 1]] - x[e[ok, 0]], axis=1)
    share = 0.25 * d * length
    area = 0.5 * np.linalg.norm(np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]),
                                axis=1)
    h = np.zeros(len(t))
    np.add.at(h, p[ok, 0], share)
    np.add.at(h, p[ok, 1], share)
    return h / area


def crease_fields(positions: np.ndarray, triangles: np.ndarray, fold_edges: np.ndarray,
                  stiffness, rest, *, law: str = "cosine", pairs=None):
    """Fold angle (rad, valley +) and spring moment (N m) of each crease (module notes).

    Parameters
    ----------
    fold_edges : (N, 2) int
        Vertex pairs of the creases.
    stiffness, rest : (N,) float or float
        Spring k (N m/rad) and rest angle (rad).
    law : {"cosine", "linear"}

    Examples
    --------
    >>> x = np.array([[0., 0, 0], [1, 0, 0], [0.5, 0, 1], [0.5, -1, 0]])
    >>> a, m = crease_fields(x, np.array([[0, 1, 2], [1, 0, 3]]), np.array([[0, 1]]), 2.0, 0.0)
    >>> round(float(np.degrees(a[0])), 6), round(float(m[0]), 6)
    (90.0, 2.0)
    """
    e = np.asarray(fold_edges, dtype=np.int64).reshape(-1, 2)
    a = fold_angles(positions, triangles, e, pairs)
    d = a - np.asarray(rest, dtype=float)
    k = np.asarray(stiffness, dtype=float)
    if law == "cosine":
        return a, k * np.sin(d)
    if law == "linear":
        return a, k * d
    raise ValueError(f"law must be 'cosine' or 'linear', got {law!r}")


def sheet_fields(positions: np.ndarray, triangles: np.ndarray, edges: np.ndarray,
                 fold_edges: np.ndarray, *, reference: np.ndarray | None = None,
                 fold_k=0.0, fold_rest=None, law: str = "cosine") -> dict:
    """All fields of a recorded run, per sample.

    Parameters
    ----------
    positions : (S, V, 3) float
        Recorded shapes (``SimResult["positions"]``).
    triangles : (T, 3) int;  edges : (E, 2) int
    fold_edges : (N,) int
        Indices into ``edges`` of the creases (``SimResult["fold_edges"]``); the other
        interior edges are panel edges and make the bending field.
    reference : (V, 3) float, optional
        Unstrained shape (default the first sample).
    fold_k, fold_rest : (N,) float
        Springs of the creases (``BuiltModel.fold_k`` / ``fold_rest``); rest defaults to the
        reference angles.

    Returns
    -------
    dict
        ``strain (S, T, 3, 3)``, ``principal_strain (S, T, 2)``, ``bending (S, T)`` (1/m),
        ``fold_angle (S, N)`` (rad), ``fold_moment (S, N)`` (N m).
    """
    X = np.asarray(positions, dtype=float)
    if X.ndim == 2:
        X = X[None]
    t = np.asarray(triangles, dtype=np.int64)
    e = np.asarray(edges, dtype=np.int64)
    fe = np.asarray(fold_edges, dtype=np.int64)
    ref = X[0] if reference is None else np.asarray(reference, dtype=float)
    pairs = edge_triangle_pairs(t, e)
    panel = np.ones(len(e), bool)
    panel[fe] = False
    rest = (fold_angles(ref, t, e[fe], pairs[fe]) if fold_rest is None
            else np.asarray(fold_rest, dtype=float))
    out = {k: [] for k in ("strain", "principal_strain", "bending", "fold_angle",
                           "fold_moment")}
    for x in X:
        E, w = membrane_strain(ref, x, t)
        out["strain"].append(E)
        out["principal_strain"].append(w)
        out["bending"].append(triangle_bending(ref, x, t, e, panel, pairs))
        a, m = crease_fields(x, t, e[fe], fold_k, rest, law=law, pairs=pairs[fe])
        out["fold_angle"].append(a)
        out["fold_moment"].append(m)
    return {k: np.asarray(v) for k, v in out.items()}


def result_fields(result, built=None) -> dict:
    """:func:`sheet_fields` of a :class:`~origami.sim.run.SimResult` (recorded with
    ``positions``), with the fold springs of its :class:`~origami.sim.build.BuiltModel` when
    given (else moments are zero).

    Returns the :func:`sheet_fields` dict plus ``time`` (S,).
    """
    kw = {}
    if built is not None:
        kw = {"fold_k": built.fold_k, "fold_rest": built.fold_rest}
    out = sheet_fields(result["positions"], result["triangles"], result["edges"],
                       result["fold_edges"], **kw)
    out["time"] = np.asarray(result["time"])
    return out


# ----------------------------------------------------------------------------- export
_CELL_KINDS = ("triangle", "line")


def _blocks(fields: dict, nt: int, nl: int):
    """Cell data as meshio blocks: triangle fields NaN on lines and the reverse."""
    out = {}
    for name, v in fields.items():
        v = np.asarray(v, dtype=float)
        if v.shape[0] == nt:
            other = np.full((nl,) + v.shape[1:], np.nan)
            out[name] = [v, other]
        elif v.shape[0] == nl:
            other = np.full((nt,) + v.shape[1:], np.nan)
            out[name] = [other, v]
        else:
            raise ValueError(f"field {name!r} has {v.shape[0]} rows; expected {nt} "
                             f"(triangles) or {nl} (creases)")
    return out


def export_fields(path: str | os.PathLike, positions: np.ndarray, triangles: np.ndarray,
                  fields: dict, *, crease_edges: np.ndarray | None = None,
                  times: np.ndarray | None = None) -> Path:
    """Write fields on the sheet through meshio, atomically (module notes).

    Parameters
    ----------
    path : str or PathLike
        ``.xdmf`` for a time series, any other meshio format (``.vtu``) for one frame.
    positions : (V, 3) or (S, V, 3) float
    triangles : (T, 3) int
    fields : dict
        ``name -> (T, ...)`` or ``(N, ...)`` arrays (one frame) or ``(S, T, ...)`` /
        ``(S, N, ...)`` (a series), e.g. from :func:`sheet_fields`.
    crease_edges : (N, 2) int, optional
        Vertex pairs of the creases (a second cell block of lines).
    times : (S,) float, optional
        Sample times of a series (default 0, 1, ...).

    Returns
    -------
    Path
    """
    try:
        import meshio
    except ImportError as exc:  # pragma: no cover - the extra is installed in CI
        raise ImportError("exporting fields needs meshio: pip install 'origami[fields]'") from exc
    path = Path(path)
    X = np.asarray(positions, dtype=float)
    t = np.asarray(triangles, dtype=np.int64)
    lines = (np.zeros((0, 2), np.int64) if crease_edges is None
             else np.asarray(crease_edges, dtype=np.int64).reshape(-1, 2))
    cells = [("triangle", t), ("line", lines)]
    nt, nl = len(t), len(lines)
    if path.suffix.lower() == ".xdmf":
        series = X if X.ndim == 3 else X[None]
        ts = np.arange(len(series), dtype=float) if times is None else np.asarray(times)
        # meshio 5.3's XDMF time series cannot mix lines and triangles in one grid, so the
        # crease fields go to a second file <stem>_creases.xdmf on the same points
        tri_f = {n: v for n, v in fields.items() if np.asarray(v).shape[1] == nt}
        line_f = {n: v for n, v in fields.items() if n not in tri_f}
        if any(np.asarray(v).shape[1] != nl for v in line_f.values()):
            bad = next(n for n, v in line_f.items() if np.asarray(v).shape[1] != nl)
            raise ValueError(f"field {bad!r}: expected {nt} (triangles) or {nl} (creases) "
                             "columns per sample")
        jobs = [(path, "triangle", t, tri_f)]
        if nl:
            jobs.append((path.with_name(path.stem + "_creases.xdmf"), "line", lines, line_f))
        for target, kind, conn, fl in jobs:
            with atomic_output(target) as tmp:
                # XML data inside the .xdmf file: self-contained, no h5py needed
                with meshio.xdmf.TimeSeriesWriter(str(tmp), data_format="XML") as w:
                    w.write_points_cells(series[0], [(kind, conn)])
                    for k, x in enumerate(series):
                        w.write_data(float(ts[k]), point_data={"displacement": x - series[0]},
                                     cell_data={n: [np.asarray(v, dtype=float)[k]]
                                                for n, v in fl.items()})
        return path
    if X.ndim == 3:
        raise ValueError(f"{path.name}: one frame per file; use .xdmf for a time series")
    mesh = meshio.Mesh(X, cells, cell_data=_blocks(fields, nt, nl))
    with atomic_output(path) as tmp:
        meshio.write(str(tmp), mesh)  # the temporary name keeps the suffix: same format
    return path


#: Files :func:`write_run_fields` writes into its directory.
RUN_FIELD_FILES = ("fields.xdmf", "fields_creases.xdmf", "fields_final.vtu")
#: The fields :func:`write_run_fields` exports, with their units.
RUN_FIELD_UNITS = {"strain_max": "1", "strain_min": "1", "bending": "1/m",
                   "fold_angle": "rad", "fold_moment": "N m"}


def write_run_fields(directory: str | os.PathLike, positions: np.ndarray, times: np.ndarray,
                     built) -> dict:
    """Export the fields of a recorded run (``origami simulate --fields``).

    Computes :func:`sheet_fields` against the unstrained start shape ``built.start`` with
    the fold springs of ``built`` (the MuJoCo sheet's ``k (1 - cos)`` law: moment
    ``k sin(theta - theta0)``), and writes, each atomically, :data:`RUN_FIELD_FILES`: the
    time series ``fields.xdmf`` (triangles: ``strain_max``, ``strain_min`` -- principal
    Green-Lagrange membrane strains --, ``bending``; ``displacement`` as point data),
    ``fields_creases.xdmf`` (creases: ``fold_angle``, ``fold_moment``) and the last sample as
    ``fields_final.vtu`` (both cell blocks).  Units: :data:`RUN_FIELD_UNITS`.

    Parameters
    ----------
    directory : path
        Created if needed.
    positions : (S, V, 3) float
        Recorded vertex positions.
    times : (S,) float
        Sample times, s.
    built : origami.sim.build.BuiltModel
        The model of the run (mesh, start shape, fold springs).

    Returns
    -------
    dict
        ``{file name: path}``.
    """
    X = np.asarray(positions, dtype=float)
    ts = np.asarray(times, dtype=float)
    if X.ndim != 3 or len(ts) != len(X):
        raise ValueError(f"positions (S, V, 3) and times (S,) expected, got {X.shape}, "
                         f"{ts.shape}")
    mesh = built.mesh
    tris = mesh.triangles
    edges = mesh.pattern.edges_vertices
    fe = np.asarray(built.fold_edges, dtype=np.int64)
    f = sheet_fields(X, tris, edges, fe, reference=built.start, fold_k=built.fold_k,
                     fold_rest=built.fold_rest)
    series = {"strain_max": f["principal_strain"][..., 0],
              "strain_min": f["principal_strain"][..., 1], "bending": f["bending"],
              "fold_angle": f["fold_angle"], "fold_moment": f["fold_moment"]}
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    creases = edges[fe]
    export_fields(out / RUN_FIELD_FILES[0], X, tris, series, crease_edges=creases, times=ts)
    export_fields(out / RUN_FIELD_FILES[2], X[-1], tris, {k: v[-1] for k, v in series.items()},
                  crease_edges=creases)
    names = RUN_FIELD_FILES if len(creases) else RUN_FIELD_FILES[::2]
    return {n: str(out / n) for n in names}


# ----------------------------------------------------------------------------- drawing
def plot_field(positions: np.ndarray, triangles: np.ndarray, values: np.ndarray, *, ax=None,
               cmap: str = "viridis", label: str = "", vmin=None, vmax=None,
               edges: np.ndarray | None = None):
    """Draw a per-triangle field on the (3D) sheet with a colour bar.

    Parameters
    ----------
    positions : (V, 3) float;  triangles : (T, 3) int;  values : (T,) float
    ax : mpl_toolkits.mplot3d.Axes3D, optional
    label : str
        Colour-bar label (give the unit).
    edges : (N, 2) int, optional
        Creases drawn on top (black lines).

    Returns
    -------
    (figure, axes, collection)
    """
    import matplotlib.pyplot as plt
    from matplotlib import colors
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    x = np.asarray(positions, dtype=float)
    t = np.asarray(triangles, dtype=np.int64)
    v = np.asarray(values, dtype=float)
    if v.shape != (len(t),):
        raise ValueError(f"values have shape {v.shape}, expected ({len(t)},) per triangle")
    if ax is None:
        fig = plt.figure(figsize=(4.5, 3.6))
        ax = fig.add_subplot(projection="3d")
    fig = ax.figure
    lo = np.nanmin(v) if vmin is None else vmin
    hi = np.nanmax(v) if vmax is None else vmax
    if not hi > lo:
        hi = lo + 1e-300 + abs(lo) * 1e-12
    norm = colors.Normalize(lo, hi)
    cm = plt.get_cmap(cmap)
    coll = Poly3DCollection(x[t], facecolors=cm(norm(v)), edgecolors="none")
    ax.add_collection3d(coll)
    if edges is not None:
        e = np.asarray(edges, dtype=np.int64)
        ax.add_collection3d(Line3DCollection(x[e], colors="k", linewidths=0.6))
    mn, mx = x.min(axis=0), x.max(axis=0)
    c, r = 0.5 * (mn + mx), 0.5 * float((mx - mn).max()) or 1.0
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cm)
    fig.colorbar(sm, ax=ax, shrink=0.7, label=label)
    return fig, ax, coll


def animate_field(path: str | os.PathLike, positions: np.ndarray, triangles: np.ndarray,
                  values: np.ndarray, *, fps: float = 20.0, size: tuple = (4.5, 3.6),
                  dpi: int = 100, label: str = "", cmap: str = "viridis",
                  edges: np.ndarray | None = None) -> Path:
    """Animate a per-triangle field over the samples: ``.gif`` (pillow) or ``.mp4`` (ffmpeg).

    Parameters
    ----------
    positions : (S, V, 3) float;  values : (S, T) float
    fps : float
        Frame rate (frames per second of the file).
    size, dpi : the frame size in inches and its resolution (pixels = size x dpi).

    Returns
    -------
    Path
    """
    import matplotlib.pyplot as plt
    from matplotlib import animation

    path = Path(path)
    X = np.asarray(positions, dtype=float)
    V = np.asarray(values, dtype=float)
    if X.ndim != 3 or V.shape != (len(X), len(triangles)):
        raise ValueError(f"positions (S, V, 3) and values (S, T) expected, got {X.shape}, "
                         f"{V.shape}")
    suffix = path.suffix.lower()
    if suffix == ".gif":
        writer = animation.PillowWriter(fps=fps)
    elif suffix == ".mp4":
        if shutil.which("ffmpeg") is None or not animation.writers.is_available("ffmpeg"):
            raise RuntimeError("MP4 export needs ffmpeg on the PATH; write a .gif instead")
        writer = animation.FFMpegWriter(fps=fps)
    else:
        raise ValueError(f"{path.name}: expected a .gif or .mp4 file name")
    lo, hi = float(np.nanmin(V)), float(np.nanmax(V))
    fig = plt.figure(figsize=size, dpi=dpi)
    ax = fig.add_subplot(projection="3d")
    _, ax, coll = plot_field(X[0], triangles, V[0], ax=ax, cmap=cmap, label=label, vmin=lo,
                             vmax=hi, edges=edges)
    from matplotlib import colors

    norm = colors.Normalize(lo, hi if hi > lo else lo + 1e-300)
    cm = plt.get_cmap(cmap)
    t = np.asarray(triangles, dtype=np.int64)
    try:
        with atomic_output(path) as tmp, writer.saving(fig, str(tmp), dpi):
            for x, v in zip(X, V, strict=True):
                coll.set_verts(x[t])
                coll.set_facecolor(cm(norm(v)))
                writer.grab_frame()
    finally:
        plt.close(fig)
    return path
