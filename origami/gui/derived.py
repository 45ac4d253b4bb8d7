"""What the page shows beside the design: the triangulated sheet, its 3D start, the DOF count.

:func:`compute_derived` gives the simulator's own triangulation and start shape of the sheet
(so the preview is what a run starts from); :func:`compute_dof` the live degrees-of-freedom
readout (:func:`origami.kinematics.counting.dof_report`).  Both are pure functions of the
design; :func:`dof_in_process` runs the count in a worker process so that a long count never
holds the server's interpreter (edits and simulation frames go on meanwhile).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from origami.errors import OrigamiError
from origami.gui.state import Design

__all__ = ["compute_derived", "compute_dof", "dof_input", "dof_run", "jsonable"]


def compute_derived(design: Design) -> dict[str, Any]:
    """Triangulated sheet and its 3D start shape for the page.

    The triangulation and the start shape are the simulator's own
    (:func:`origami.sim.build.triangulate_sheet`, :func:`origami.sim.build.start_positions`:
    target fold angles solved into positions, then repositioned vertices), so the preview
    is what a run starts from.

    Returns
    -------
    dict
        ``{"mesh": None | {...}, "messages": [...]}``; the mesh holds ``vertex_ids`` (design
        ids, -1 for vertices the triangulation added), ``coords`` (3D start), ``triangles``,
        ``edges`` and ``kinds`` of the triangulated sheet, ``fold_edges`` (design ids of
        fold edges) and ``preview`` (what the coordinates show).

    Examples
    --------
    >>> from origami.pattern.model import CreasePattern
    >>> d = Design(CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                          [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
    ...                          faces_vertices=[[0, 1, 2], [0, 2, 3]]))
    >>> _ = d.apply({"op": "set_edges", "ids": [4], "angle": 90})
    >>> mesh = compute_derived(d)["mesh"]
    >>> mesh["preview"], [round(abs(c), 6) for c in mesh["coords"][3]]
    ('target fold angles', [0.5, 0.5, 0.707107])
    """
    out: dict[str, Any] = {"mesh": None, "messages": []}
    if not design.doc["faces"]:
        return out
    try:
        sheet, vids, eids = design.sheet()
        from origami.sim.build import triangulate_sheet

        mesh = triangulate_sheet(sheet)
    except OrigamiError as exc:
        out["messages"].append(f"cannot triangulate the faces: {exc}")
        return out
    tcp = mesh.pattern
    nv = len(vids)
    xyz = np.array(tcp.vertices_coords, dtype=float)
    xyz[:nv] = design.start_positions(vids)
    preview = "start positions" if design.has_positions() else "flat"
    wants_angles = any(design.doc["edges"][e]["angle"] for e in eids)
    if wants_angles or design.has_positions():
        try:
            from origami.sim.build import start_positions
            from origami.sim.scene import load_scene

            x0 = start_positions(load_scene(design.to_scene_dict(sheet_only=True)))
            if len(x0) == tcp.num_vertices:
                xyz = x0
            else:
                xyz[:nv] = x0[:nv]
            preview = "target fold angles" if wants_angles else preview
        except OrigamiError as exc:
            out["messages"].append(f"start shape: {exc}")
    fold = np.asarray(mesh.fold_edges, dtype=np.int64)
    src = np.asarray(mesh.source_edge, dtype=np.int64)
    out["mesh"] = {
        "vertex_ids": vids + [-1] * (tcp.num_vertices - nv),
        "coords": np.round(xyz, 12).tolist(),
        "triangles": np.asarray(mesh.triangles).tolist(),
        "edges": tcp.edges_vertices.tolist(),
        "kinds": tcp.edges_assignment.tolist(),
        "fold_edges": [int(eids[k]) if k >= 0 else -1 for k in src[fold].tolist()],
        "preview": preview,
    }
    return out


def compute_dof(design: Design, derived: dict[str, Any]) -> dict[str, Any]:
    """Live DOF readout of the sheet in its 3D start shape.

    :func:`origami.kinematics.counting.dof_report` of the sheet (defined faces, start
    positions): infinitesimal isometries of the triangulated sheet with free folds, the
    nontrivial flexes (minus the six rigid motions), the counting theory's prediction, and
    the count with the original faces kept planar.  A degenerate start shape (vertices
    coinciding, e.g. folded flat) is counted flat, with a note.

    Examples
    --------
    >>> from origami.pattern.model import CreasePattern
    >>> d = Design(CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                          [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
    ...                          faces_vertices=[[0, 1, 2], [0, 2, 3]]))
    >>> r = compute_dof(d, compute_derived(d))
    >>> r["isometries"], r["nontrivial"], r["predicted"]
    (7, 1, 7)
    """
    prepared = dof_input(design, derived)
    return prepared if isinstance(prepared, dict) else dof_run(*prepared)


def dof_input(design: Design, derived: dict[str, Any]):
    mesh = derived.get("mesh")
    if mesh is None:
        return {"available": False, "message": "define faces to see the degrees of freedom"}
    try:
        sheet, vids, _ = design.sheet()
    except OrigamiError as exc:
        return {"available": False, "message": str(exc)}
    x = np.array(mesh["coords"], dtype=float)[: len(vids)]
    note = None
    try:
        cp = sheet.replace(vertices_coords=x)
    except OrigamiError as exc:  # e.g. a start shape folded flat: vertices coincide
        cp = sheet
        note = f"counted on the flat sheet: the start shape is degenerate ({exc})"
    return cp, note, mesh["preview"], len(design.doc["actuators"])


def dof_run(cp, note: str | None, preview: str, n_actuators: int) -> dict[str, Any]:
    try:
        from origami.kinematics.counting import dof_report
    except ImportError as exc:
        return {"available": False, "message": f"origami.kinematics unavailable: {exc}"}
    try:
        t0 = time.perf_counter()
        rep = dof_report(cp)
        dt = time.perf_counter() - t0
    except OrigamiError as exc:
        return {"available": False, "message": str(exc)}
    keys = ("vertices", "edges", "faces", "boundary_vertices", "interior_vertices", "flat",
            "isometries", "rigid", "nontrivial", "predicted", "planar_faces_isometries",
            "planar_faces_nontrivial", "ambiguous", "theory_applies", "notes")
    out = {k: jsonable(rep[k]) for k in keys if k in rep}
    out["available"] = True
    out["shape"] = "flat" if note else preview
    if note:
        out["notes"] = [note, *(out.get("notes") or [])]
    out["seconds"] = round(dt, 4)
    out["actuators"] = n_actuators
    return out


def jsonable(x: Any) -> Any:
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, list | tuple):
        return [jsonable(y) for y in x]
    if isinstance(x, dict):
        return {str(k): jsonable(y) for k, y in x.items()}
    return x


