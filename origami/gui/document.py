"""The GUI's design document and its history: what is drawn, as plain JSON-like records.

The document (:func:`empty_doc`) holds the drawing (vertices, edges, faces), the model put on
it (joints, actuators, pins, ground, objects) and the other scene sections; every record uses
the scene schema's names (:mod:`origami.sim.scene`): a joint has ``axes`` (``"x"``, ``"y"``,
``"z"``) or an arbitrary ``axis``, an actuator has ``type`` with ``kp`` / ``kv`` / ``gear``,
the ground has ``height``, an object has ``shape``.  Scene values the GUI does not edit
(``pattern.mesh``, ``shape.offset``, an object's ``rgba`` ...) are kept under their key paths
so that a scene survives open -> save unchanged.

:class:`DesignBase` keeps the undo/redo history (every successful edit is one step) and
derives the exports the page and the scene bridge use: the drawing as a
:class:`~origami.pattern.model.CreasePattern`, the sheet (defined faces only), start
positions, warnings and the page's JSON.  The edit operations are in
:mod:`origami.gui.ops_graph` and :mod:`origami.gui.ops_model`; :class:`origami.gui.state.Design`
puts them together.

Examples
--------
>>> doc = empty_doc()
>>> sorted(doc["ground"]), doc["scene"]
(['enabled', 'height'], {})
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from origami.gui.requests import LIMITS, DesignError, id_list
from origami.pattern.model import ASSIGNMENTS, FOLD_ASSIGNMENTS, CreasePattern
from origami.tolerances import GEOMETRY_RTOL, scaled

__all__ = [
    "ANGLE_KINDS",
    "EDGE_KINDS",
    "FOLD_KINDS",
    "DesignBase",
    "copy_doc",
    "empty_doc",
]

#: Edge kinds a user can draw (FOLD letters; J is reserved for triangulation edges).
EDGE_KINDS = tuple(k for k in ASSIGNMENTS if k != "J")
#: Kinds across which two faces meet along a crease.
FOLD_KINDS = tuple(k for k in FOLD_ASSIGNMENTS if k != "J")
#: Kinds that can carry a target fold angle (the scene's ``shape.fold_angles``).
ANGLE_KINDS = tuple(k for k in FOLD_KINDS if k != "F")


def empty_doc() -> dict[str, Any]:
    """A new, empty design document (records keyed by integer id, scene schema names)."""
    return {
        "vertices": {},  # id -> {"x", "y", "pos": [x, y, z] | None}
        "edges": {},  # id -> {"a", "b", "kind", "angle": deg | None, "fold"?: fold model}
        "faces": {},  # id -> {"cycle": [vertex ids, ccw], "seed": [x, y] | None}
        # id -> {"vertex", "axes": "x"|"y"|"z"|None, "axis": [3] (unit; set when axes None)}
        "joints": {},
        # id -> scene actuator record with "joint" a joint id: name, type, kp/kv/gear, ...
        "actuators": {},
        "pins": [],
        "ground": {"enabled": False, "height": 0.0},  # + other scene ground keys
        # id -> scene object record with "face" (rests on it) or "pos": shape, size, mass, ...
        "objects": {},
        "settings": {"grid": 0.25, "snap": True, "others": "free"},
        # other scene values by key path: material, folds, gravity, contact, sim,
        # description, pattern.mesh, shape.offset, shape.euler (checked by the scene loader)
        "scene": {},
        "next": {"v": 0, "e": 0, "f": 0, "j": 0, "a": 0, "o": 0},
        "name": "untitled",
    }


def copy_doc(doc: dict[str, Any]) -> dict[str, Any]:
    """A copy of ``doc`` that an edit may change without touching ``doc``.

    Records (two levels down) and their lists are copied; nested values deeper than that
    (a signal table, a mesh) are shared, so operations replace them instead of mutating.
    """
    out = {}
    for k, v in doc.items():
        if isinstance(v, dict):
            out[k] = {
                kk: ({k3: (list(v3) if isinstance(v3, list) else v3) for k3, v3 in vv.items()}
                     if isinstance(vv, dict) else vv)
                for kk, vv in v.items()
            }
        elif isinstance(v, list):
            out[k] = list(v)
        else:
            out[k] = v
    return out


class DesignBase:
    """The document with its undo/redo history and its exports (see :mod:`origami.gui.state`).

    Subclasses provide the ``_op_<name>`` methods listed in :attr:`OPS`.
    """

    #: The edit operations :meth:`apply` accepts.
    OPS: tuple[str, ...] = ()

    def __init__(self):
        self.doc = empty_doc()
        self._undo: list[dict[str, Any]] = []
        self._redo: list[dict[str, Any]] = []
        self.revision = 0
        self.notices: list[str] = []

    # ---------------------------------------------------------------- basics
    @property
    def can_undo(self) -> bool:
        """True when there is an edit to undo."""
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        """True when there is an undone edit to redo."""
        return bool(self._redo)

    def clear_history(self) -> None:
        """Forget the undo/redo history (the design itself is kept)."""
        self._undo.clear()
        self._redo.clear()

    def _new_id(self, doc, kind: str) -> int:
        i = doc["next"][kind]
        doc["next"][kind] = i + 1
        return i

    def _tol(self, doc, extra: Iterable[Iterable[float]] = ()) -> float:
        pts = [(v["x"], v["y"]) for v in doc["vertices"].values()] + [tuple(p) for p in extra]
        if not pts:
            return GEOMETRY_RTOL
        a = np.asarray(pts, dtype=float)
        scale = float(np.hypot(*np.ptp(a, axis=0))) if len(a) > 1 else 0.0
        # a drawing near the origin still gets the tolerance of a millimetre-sized one
        return scaled(GEOMETRY_RTOL, max(scale, float(np.abs(a).max()), 1e-3))

    def _vertex(self, doc, vid: int) -> dict:
        try:
            return doc["vertices"][vid]
        except KeyError:
            raise DesignError("no such vertex", element=f"vertex {vid}") from None

    def _edge(self, doc, eid: int) -> dict:
        try:
            return doc["edges"][eid]
        except KeyError:
            raise DesignError("no such edge", element=f"edge {eid}") from None

    @staticmethod
    def _xy(doc, vid: int) -> np.ndarray:
        v = doc["vertices"][vid]
        return np.array([v["x"], v["y"]])

    @staticmethod
    def _edge_index(doc) -> dict[frozenset, int]:
        return {frozenset((e["a"], e["b"])): eid for eid, e in doc["edges"].items()}

    # ---------------------------------------------------------------- apply

    def apply(self, request: Mapping[str, Any]) -> dict[str, Any]:
        """Apply one edit; return ``{"ok": True, ...}`` with ids of what it created.

        Parameters
        ----------
        request : mapping
            ``{"op": name, ...}`` with the operation's arguments (see the ``_op_*``
            methods).

        Returns
        -------
        dict
            ``ok``, ``revision`` and operation results (``id``/``ids`` of new entities,
            ``notices`` about faces removed or split).

        Raises
        ------
        DesignError
            Unknown operation or a bad argument; the design is unchanged.
        """
        if not isinstance(request, Mapping):
            raise DesignError(f"an edit must be a JSON object, got {type(request).__name__}")
        op = request.get("op")
        if op not in self.OPS:
            raise DesignError(f"unknown edit op {op!r}, expected one of {', '.join(self.OPS)}")
        if op == "undo":
            if not self._undo:
                raise DesignError("nothing to undo")
            self._redo.append(self.doc)
            self.doc = self._undo.pop()
            self.revision += 1
            return {"ok": True, "revision": self.revision, "notices": []}
        if op == "redo":
            if not self._redo:
                raise DesignError("nothing to redo")
            self._undo.append(self.doc)
            self.doc = self._redo.pop()
            self.revision += 1
            return {"ok": True, "revision": self.revision, "notices": []}
        work = copy_doc(self.doc)
        self.notices = []
        result = getattr(self, f"_op_{op}")(work, request) or {}
        self._commit(work)
        return {"ok": True, "revision": self.revision, "notices": list(self.notices), **result}

    def _commit(self, work) -> None:
        self._undo.append(self.doc)
        if len(self._undo) > LIMITS["undo"]:
            del self._undo[0]
        self._redo.clear()
        self.doc = work
        self.revision += 1

    # ---------------------------------------------------------------- shared by the ops
    def _drop_dangling(self, doc) -> None:
        """Remove faces, joints, actuators, pins and objects whose elements are gone."""
        index = self._edge_index(doc)
        for fid in list(doc["faces"]):
            c = doc["faces"][fid]["cycle"]
            if any(frozenset((c[i], c[(i + 1) % len(c)])) not in index for i in range(len(c))):
                del doc["faces"][fid]
                self.notices.append(f"face {fid} was removed: one of its edges is gone")
        for jid in list(doc["joints"]):
            if doc["joints"][jid]["vertex"] not in doc["vertices"]:
                del doc["joints"][jid]
        for aid in list(doc["actuators"]):
            if doc["actuators"][aid]["joint"] not in doc["joints"]:
                del doc["actuators"][aid]
        doc["pins"] = [p for p in doc["pins"] if p in doc["vertices"]]
        for oid in list(doc["objects"]):
            f = doc["objects"][oid].get("face")
            if f is not None and f not in doc["faces"]:
                del doc["objects"][oid]
                self.notices.append(f"object {oid} was removed: its face {f} is gone")

    def _delete_items(self, doc, req, key: str, label: str, *, dangling: bool):
        """Delete ``req["ids"]`` from ``doc[key]`` (all checked first); optionally drop what
        referred to them."""
        ids = id_list(req, "ids")
        missing = [i for i in ids if i not in doc[key]]
        if missing:
            raise DesignError(f"no such {label}", element=f"{label} {missing[0]}")
        for i in ids:
            del doc[key][i]
        if dangling:
            self._drop_dangling(doc)
        return {"ids": ids}

    # ---------------------------------------------------------------- exports
    def _graph_pattern(self, doc=None):
        """The whole drawing as a CreasePattern, with the id lists of its numbering."""
        doc = self.doc if doc is None else doc
        vids = sorted(doc["vertices"])
        eids = sorted(doc["edges"])
        vindex = {v: i for i, v in enumerate(vids)}
        coords = [[doc["vertices"][v]["x"], doc["vertices"][v]["y"]] for v in vids]
        edges = [[vindex[doc["edges"][e]["a"]], vindex[doc["edges"][e]["b"]]] for e in eids]
        kinds = [doc["edges"][e]["kind"] for e in eids]
        angles = [self._fold_angle(doc["edges"][e]) for e in eids]
        faces = [[vindex[v] for v in doc["faces"][f]["cycle"]] for f in sorted(doc["faces"])]
        cp = CreasePattern(np.array(coords, dtype=float).reshape(-1, 2),
                           np.array(edges, dtype=np.int64).reshape(-1, 2),
                           np.array(kinds, dtype="<U1"), np.array(angles, dtype=float),
                           faces or None, source=doc["name"])
        return cp, vids, eids

    @staticmethod
    def _fold_angle(e) -> float:
        if e["kind"] in ("B", "C"):
            return math.nan
        return 0.0 if e["angle"] is None else float(e["angle"])

    def pattern(self) -> CreasePattern:
        """The whole drawing (every vertex and edge, defined faces) as a flat pattern.

        Vertices and edges are numbered in id order.
        """
        return self._graph_pattern()[0]

    def sheet(self, doc: dict | None = None) -> tuple[CreasePattern, list[int], list[int]]:
        """The sheet: the defined faces with their vertices and edges only.

        Returns
        -------
        pattern : CreasePattern
            Flat blueprint coordinates, the face boundary edges, the faces (CCW).
        vertex_ids : list of int
            The design id of each pattern vertex.
        edge_ids : list of int
            The design id of each pattern edge.

        Raises
        ------
        DesignError
            When no face is defined.

        Examples
        --------
        >>> from origami.pattern.model import CreasePattern
        >>> from origami.gui.state import Design
        >>> d = Design(CreasePattern([[0, 0], [1, 0], [1, 1], [5, 5]],
        ...                          [[0, 1], [1, 2], [2, 0]], "BBM",
        ...                          faces_vertices=[[0, 1, 2]]))
        >>> cp, vids, eids = d.sheet()
        >>> cp.num_vertices, vids
        (3, [0, 1, 2])
        """
        doc = self.doc if doc is None else doc
        if not doc["faces"]:
            raise DesignError("define at least one face (click inside a region in face mode)")
        index = self._edge_index(doc)
        used_v: set[int] = set()
        used_e: set[int] = set()
        for f in doc["faces"].values():
            c = f["cycle"]
            used_v.update(c)
            used_e.update(index[frozenset((c[i], c[(i + 1) % len(c)]))] for i in range(len(c)))
        vids = sorted(used_v)
        eids = sorted(used_e)
        vindex = {v: i for i, v in enumerate(vids)}
        coords = [[doc["vertices"][v]["x"], doc["vertices"][v]["y"]] for v in vids]
        edges = [[vindex[doc["edges"][e]["a"]], vindex[doc["edges"][e]["b"]]] for e in eids]
        kinds = [doc["edges"][e]["kind"] for e in eids]
        angles = [self._fold_angle(doc["edges"][e]) for e in eids]
        faces = [[vindex[v] for v in doc["faces"][f]["cycle"]] for f in sorted(doc["faces"])]
        cp = CreasePattern(coords, edges, kinds, angles, faces, source=doc["name"])
        return cp, vids, eids

    def start_positions(self, vertex_ids: Iterable[int] | None = None,
                        doc: dict | None = None) -> np.ndarray:
        """(V, 3) float: the 3D start position of each vertex (blueprint with z = 0 when unset).

        Examples
        --------
        >>> from origami.gui.state import Design
        >>> d = Design()
        >>> v = d.apply({"op": "add_vertex", "x": 1, "y": 2})["id"]
        >>> _ = d.apply({"op": "set_position", "id": v, "z": 0.5})
        >>> d.start_positions().tolist()
        [[1.0, 2.0, 0.5]]
        """
        doc = self.doc if doc is None else doc
        vids = sorted(doc["vertices"]) if vertex_ids is None else list(vertex_ids)
        out = np.zeros((len(vids), 3))
        for i, v in enumerate(vids):
            rec = self._vertex(doc, v)
            out[i] = rec["pos"] if rec["pos"] is not None else (rec["x"], rec["y"], 0.0)
        return out

    def geometry_key(self) -> str:
        """A digest of everything the sheet's triangulation and start shape depend on.

        The vertices and edges on faces (kinds, target angles), the faces and the scene
        sections; joints, pins, actuators, objects, ground, settings and whatever is drawn
        off the sheet do not change it.

        Examples
        --------
        >>> from origami.gui.state import Design
        >>> d = Design()
        >>> v = d.apply({"op": "add_vertex", "x": 0, "y": 0})["id"]
        >>> k = d.geometry_key()
        >>> _ = d.apply({"op": "pin", "ids": [v]})
        >>> d.geometry_key() == k
        True
        >>> _ = d.apply({"op": "set_scene", "key": "gravity", "value": [0, 0, -1]})
        >>> d.geometry_key() == k
        False
        """
        import hashlib
        import json

        doc = self.doc
        # only what is on a face: a vertex or edge drawn beside the sheet changes nothing
        on = {v for f in doc["faces"].values() for v in f["cycle"]}
        verts = doc["vertices"]
        parts = [
            sorted((k, verts[k]["x"], verts[k]["y"], verts[k]["pos"]) for k in on),
            sorted((k, e["a"], e["b"], e["kind"], e["angle"]) for k, e in doc["edges"].items()
                   if e["a"] in on and e["b"] in on),
            sorted((k, f["cycle"]) for k, f in doc["faces"].items()),
            doc["scene"],
            doc["name"],
        ]
        text = json.dumps(parts, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()

    def has_positions(self) -> bool:
        """True when some vertex has a 3D start position of its own."""
        return any(v["pos"] is not None for v in self.doc["vertices"].values())

    def object_positions(self, doc: dict | None = None) -> dict[int, list[float]]:
        """Centre of each rigid object (objects on a face rest on its +z side)."""
        doc = self.doc if doc is None else doc
        out = {}
        for oid, o in doc["objects"].items():
            if o["face"] is None:
                out[oid] = list(o["pos"])
                continue
            cyc = doc["faces"][o["face"]]["cycle"]
            x = self.start_positions(cyc, doc)
            c = x.mean(axis=0)
            # Newell normal of the (ccw in the blueprint) cycle
            n = np.cross(x, np.roll(x, -1, axis=0)).sum(axis=0)
            n = n / max(np.linalg.norm(n), scaled(GEOMETRY_RTOL, 0.0))
            # half height above the face: a sphere's or capsule's radius, a box's half z
            h = o["size"][2] if o["shape"] == "box" else o["size"][0]
            out[oid] = (c + n * h * 1.001).tolist()
        return out

    def _sheet_scale(self, doc) -> float:
        """Diagonal of the drawing's bounding box (1 for an empty drawing)."""
        if not doc["vertices"]:
            return 1.0
        xy = np.array([[v["x"], v["y"]] for v in doc["vertices"].values()])
        return float(np.hypot(*np.ptp(xy, axis=0)))

    def warnings(self) -> list[str]:
        """Design problems worth showing (not errors): loose edges, fold kinds on borders."""
        doc = self.doc
        out = []
        if not doc["faces"]:
            return out
        index = self._edge_index(doc)
        count: dict[int, int] = {}
        for f in doc["faces"].values():
            c = f["cycle"]
            for i in range(len(c)):
                eid = index[frozenset((c[i], c[(i + 1) % len(c)]))]
                count[eid] = count.get(eid, 0) + 1
        loose = [eid for eid in doc["edges"] if eid not in count]
        if loose:
            out.append(f"{len(loose)} edge(s) on no face (not part of the sheet): "
                       + ", ".join(map(str, loose[:10])) + (" ..." if len(loose) > 10 else ""))
        border_folds = [eid for eid, n in count.items()
                        if n == 1 and doc["edges"][eid]["kind"] in FOLD_KINDS]
        if border_folds:
            out.append("fold edge(s) bordering only one face: "
                       + ", ".join(map(str, border_folds[:10])))
        inner_b = [eid for eid, n in count.items() if n == 2 and doc["edges"][eid]["kind"] == "B"]
        if inner_b:
            out.append("boundary edge(s) between two faces (should they be folds?): "
                       + ", ".join(map(str, inner_b[:10])))
        return out

    def to_json(self) -> dict[str, Any]:
        """The design as plain JSON types, for the page (ids, not indices)."""
        doc = self.doc
        objpos = self.object_positions()
        return {
            "revision": self.revision,
            "name": doc["name"],
            "can_undo": self.can_undo,
            "can_redo": self.can_redo,
            "settings": dict(doc["settings"]),
            "vertices": [{"id": vid, "x": v["x"], "y": v["y"], "pos": v["pos"]}
                         for vid, v in sorted(doc["vertices"].items())],
            "edges": [{"id": eid, "a": e["a"], "b": e["b"], "kind": e["kind"],
                       "angle": e["angle"], "target": e.get("target"), "fold": e.get("fold")}
                      for eid, e in sorted(doc["edges"].items())],
            "faces": [{"id": fid, "cycle": list(f["cycle"]), "seed": f["seed"]}
                      for fid, f in sorted(doc["faces"].items())],
            "joints": [{"id": jid, "vertex": j["vertex"], "axis": j["axis"],
                        "axes": j["axes"]}
                       for jid, j in sorted(doc["joints"].items())],
            "actuators": [{"id": aid, **a} for aid, a in sorted(doc["actuators"].items())],
            "pins": list(doc["pins"]),
            "ground": dict(doc["ground"]),
            "scene": dict(doc["scene"]),
            "objects": [{"id": oid, **o, "center": objpos[oid]}
                        for oid, o in sorted(doc["objects"].items())],
            "warnings": self.warnings(),
        }

