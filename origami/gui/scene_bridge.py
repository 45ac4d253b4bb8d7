"""The bridge between the GUI's design document and a scene (:mod:`origami.sim.scene`).

:meth:`SceneBridge.to_scene_dict` writes the design as a scene document; :meth:`load_scene`
and :meth:`load_pattern` make a scene or a crease pattern the design.  The design document
already uses the scene's names, so the bridge only renumbers (design ids -> sheet indices),
builds the joint names the scene uses (``v<vertex>_<axis>``) and passes through every scene
value the GUI does not edit (``description``, ``pattern.mesh``, ``shape.offset``,
``shape.euler``, an actuator's ``signal`` and ``forcerange``, an object's ``rgba``,
``fixed``, ``euler`` ...), so that a scene survives open -> save unchanged.

A folded pattern (3D coordinates, e.g. a FOLD written by ``origami convert ... -p
fold_angle=40``) is unfolded into its crease pattern (:func:`origami.gui.unfold.unfold`);
the folded coordinates become the start positions.

:class:`SceneBridge` is a mixin of :class:`origami.gui.state.Design`.

Examples
--------
>>> from origami.gui.state import Design
>>> from origami.sim.scene import load_scene
>>> d = Design()
>>> d.load_scene(load_scene("origami/data/main_scene.json"))
>>> doc = d.to_scene_dict()
>>> doc["ground"]["height"], [a["joint"] for a in doc["actuators"]][:2]
(-0.0015, ['v0_x', 'v1_x'])
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from origami.errors import OrigamiError, SceneError
from origami.gui.document import ANGLE_KINDS, empty_doc
from origami.gui.ops_model import AXES, SCENE_KEYS
from origami.gui.requests import LIMITS, DesignError
from origami.pattern.model import CreasePattern

__all__ = ["PASS_THROUGH", "SceneBridge", "joint_name"]

#: Scene values kept by key path in ``doc["scene"]`` (not edited in the page, but saved).
PASS_THROUGH = ("description", "pattern.mesh", "shape.offset", "shape.euler")
_JOINT_NAME = re.compile(r"^v(\d+)_([xyza])$")


def sheet_key(doc: dict) -> str:
    """A digest of the drawing and its start shape (vertices, edges, faces), nothing else."""
    import hashlib
    import json

    parts = [sorted((k, v["x"], v["y"], v["pos"]) for k, v in doc["vertices"].items()),
             sorted((k, e["a"], e["b"], e["kind"], e["angle"]) for k, e in doc["edges"].items()),
             sorted((k, f["cycle"]) for k, f in doc["faces"].items()),
             doc["scene"].get("shape.offset"), doc["scene"].get("shape.euler")]
    return hashlib.sha256(json.dumps(parts, default=str).encode()).hexdigest()


def joint_name(vertex: int, axes: str | None) -> str:
    """The scene's name of a slide joint: ``v<vertex>_<axis>`` (``a`` for an arbitrary axis).

    Examples
    --------
    >>> joint_name(3, "z"), joint_name(4, None)
    ('v3_z', 'v4_a')
    """
    return f"v{int(vertex)}_{axes or 'a'}"


class SceneBridge:
    """Design <-> scene conversion (a mixin; see :class:`origami.gui.state.Design`)."""

    # ---------------------------------------------------------------- loading
    def load_pattern(self, cp: CreasePattern, *, name: str | None = None) -> None:
        """Replace the design by a crease pattern (undoable).

        Its faces become defined faces; ``J`` edges become facets ``F``.  A folded pattern
        (3D, or flat-folded with coincident vertices) is unfolded into its crease pattern and
        its coordinates become the start positions.  Target fold angles of a flat pattern
        that do not close (Origami Simulator's opacity-as-angle SVGs) are kept as the edges'
        fold ``target`` and the sheet starts flat: fold it with op ``fold_to_targets``.
        """
        self.notices = []
        self._commit(self._pattern_doc(cp, name))

    def _pattern_doc(self, cp: CreasePattern, name: str | None) -> dict[str, Any]:
        if cp.num_vertices > LIMITS["vertices"] or cp.num_edges > LIMITS["edges"]:
            raise DesignError(
                f"pattern has {cp.num_vertices} vertices and {cp.num_edges} edges; the GUI "
                f"edits at most {LIMITS['vertices']} and {LIMITS['edges']}"
            )
        from origami.gui.unfold import unfold

        doc = empty_doc()
        doc["settings"] = dict(self.doc["settings"])
        doc["name"] = name or (cp.source or "pattern")
        xyz = np.asarray(cp.vertices_coords, dtype=float)
        flat = cp.is_flat and not _has_coincident(xyz[:, :2], cp)
        xy = xyz[:, :2]
        if not flat:
            try:
                xy = unfold(cp)
                self.notices.append("the pattern is folded: the 2D view shows its unfolded "
                                    "crease pattern; its folded coordinates are the start "
                                    "positions")
            except OrigamiError as exc:
                self.notices.append(f"the pattern is not flat and cannot be unfolded ({exc}); "
                                    "the 2D view shows its projection onto the xy plane")
        for i in range(cp.num_vertices):
            doc["vertices"][i] = {"x": float(xy[i, 0]), "y": float(xy[i, 1]),
                                  "pos": None if flat else xyz[i].tolist()}
        for i, ((a, b), k, ang) in enumerate(zip(cp.edges_vertices.tolist(),
                                                 cp.edges_assignment.tolist(),
                                                 cp.edges_foldAngle.tolist(), strict=True)):
            kind = "F" if k == "J" else k
            angle = None if (not math.isfinite(ang) or kind not in ANGLE_KINDS
                             or ang == 0.0 or not flat) else float(ang)
            doc["edges"][i] = {"a": a, "b": b, "kind": kind, "angle": angle}
        doc["next"].update(v=cp.num_vertices, e=cp.num_edges)
        index = self._edge_index(doc)
        skipped = 0
        for f in cp.faces_vertices or ():
            if all(frozenset((f[i], f[(i + 1) % len(f)])) in index for i in range(len(f))):
                self._add_face(doc, list(f), None)
            else:
                skipped += 1
        if skipped:
            self.notices.append(f"{skipped} face(s) of the file are not bounded by its edges "
                                "and were left out; click inside them to define faces")
        if flat:
            self._targets_if_open(doc)
        # a square grid of ~40 cells over the pattern
        s = float(np.ptp(xy, axis=0).max()) if len(xy) else 0.0
        if s > 0:
            doc["settings"]["grid"] = float(10 ** math.floor(math.log10(s / 8)))
        return doc

    def _targets_if_open(self, doc) -> None:
        """Target angles that do not close become fold targets; the sheet starts flat."""
        if not any(e["angle"] for e in doc["edges"].values()) or not doc["faces"]:
            return
        from origami.sim.build import start_positions
        from origami.sim.scene import load_scene

        try:
            start_positions(load_scene(self._scene_doc(doc, sheet_only=True)))
            return
        except OrigamiError as exc:
            reason = str(exc)
        n = 0
        for e in doc["edges"].values():
            if e["angle"]:
                e["target"] = e["angle"]
                e["angle"] = None
                n += 1
        short = reason if len(reason) < 160 else reason[:157] + "..."
        self.notices.append(
            f"the file's fold angles ({n} edges) are not a closed folded state ({short}); "
            "the sheet starts flat and they are kept as fold targets: press 'Fold to targets' "
            "(springs at a chosen percent of each target, signed by mountain/valley) and Run")

    # ---------------------------------------------------------------- checking
    def _check_scene(self, doc, what: str) -> None:
        """Check the design's own scene with the scene loader (once it has a sheet).

        Raises :class:`DesignError` with the scene's message (key path and range) naming
        ``what`` was being edited.  Without defined faces there is no scene yet: the values
        are checked when faces exist (every later edit, save and run checks them).
        """
        from origami.sim.scene import load_scene

        try:
            scene_doc = self._scene_doc(doc)
        except DesignError:
            return  # no sheet yet (or a joint off the sheet): nothing to load
        try:
            load_scene(scene_doc)
        except SceneError as exc:
            raise DesignError(str(exc), key=exc.key, element=None) from None

    # ---------------------------------------------------------------- exports
    def to_scene_dict(self, *, sheet_only: bool = False) -> dict[str, Any]:
        """The design as a scene document (:mod:`origami.sim.scene` schema, version 1).

        The sheet (defined faces) is inlined as FOLD; vertices are numbered as in
        :meth:`sheet`, so joint names are ``v<sheet index>_<axis>``.  With ``sheet_only``
        joints, pins, actuators, objects and ground are left out (the sheet and its start
        shape only).

        Raises
        ------
        DesignError
            No face is defined, or a vertex with a joint or pin is on no face.

        Examples
        --------
        >>> from origami.gui.state import Design
        >>> from origami.pattern.model import CreasePattern
        >>> d = Design(CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
        ...                          [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
        ...                          faces_vertices=[[0, 1, 2], [0, 2, 3]]))
        >>> _ = d.apply({"op": "pin", "ids": [0, 1, 2]})
        >>> doc = d.to_scene_dict()
        >>> doc["joints"], doc["vertices"]
        ([{'vertices': [0, 1, 2], 'type': 'pinned'}], 'free')
        """
        return self._scene_doc(self.doc, sheet_only=sheet_only)

    def _scene_doc(self, doc, *, sheet_only: bool = False) -> dict[str, Any]:
        from origami.pattern.fold_io import pattern_to_fold

        cp, vids, eids = self.sheet(doc)
        vindex = {v: i for i, v in enumerate(vids)}
        eindex = {e: i for i, e in enumerate(eids)}

        def sheet_vertex(vid: int, what: str) -> int:
            if vid not in vindex:
                raise DesignError(f"has {what} but is on no face; define its faces or remove "
                                  f"the {what}", element=f"vertex {vid}")
            return vindex[vid]

        sc = doc["scene"]
        shape: dict[str, Any] = {}
        pos = {str(vindex[v]): list(r["pos"]) for v, r in sorted(doc["vertices"].items())
               if r["pos"] is not None and v in vindex}
        if pos:
            shape["vertices"] = pos
        angles = {str(eindex[e]): r["angle"] for e, r in sorted(doc["edges"].items())
                  if r["angle"] is not None and e in eindex and r["kind"] in ANGLE_KINDS}
        if angles:
            shape["fold_angles"] = angles
        for k in ("offset", "euler"):
            if f"shape.{k}" in sc:
                shape[k] = list(sc[f"shape.{k}"])
        pattern: dict[str, Any] = {"fold": pattern_to_fold(cp)}
        if "pattern.mesh" in sc:
            pattern["mesh"] = dict(sc["pattern.mesh"])
        src = doc.get("source")
        if (src is not None and src["key"] == sheet_key(doc) and vids == list(range(len(vids)))
                and eids == list(range(len(eids)))):
            # the sheet is as it was opened, numbered as in the file: keep its source (a
            # library name and parameters, a scale) and its start shape as written
            pattern = {k: x for k, x in src["pattern"].items() if k != "mesh"}
            if "pattern.mesh" in sc:
                pattern["mesh"] = dict(sc["pattern.mesh"])
            shape = dict(src["shape"])
        out: dict[str, Any] = {"version": 1, "name": doc["name"]}
        if "description" in sc:
            out["description"] = sc["description"]
        out["pattern"] = pattern
        if shape:
            out["shape"] = shape
        overrides = {str(eindex[e]): dict(r["fold"]) for e, r in sorted(doc["edges"].items())
                     if r.get("fold") and e in eindex and r["kind"] in ANGLE_KINDS}
        for key in SCENE_KEYS:
            if key in sc:
                out[key] = sc[key]
        if overrides:
            folds = dict(out.get("folds") or {})
            folds["edges"] = overrides
            out["folds"] = folds
        if sheet_only:
            return out
        joints: list[dict[str, Any]] = []
        pins = [sheet_vertex(v, "a pin") for v in doc["pins"]]
        if pins:
            joints.append({"vertices": sorted(pins), "type": "pinned"})
        by_vertex: dict[int, list[dict]] = {}
        for _, j in sorted(doc["joints"].items()):
            by_vertex.setdefault(j["vertex"], []).append(j)
        groups: dict[str, dict[str, Any]] = {}  # vertices with the same axes share an entry
        for vid, js in sorted(by_vertex.items()):
            i = sheet_vertex(vid, "a joint")
            if js[0]["axes"] is None:
                joints.append({"vertices": [i], "type": "slide", "axis": list(js[0]["axis"])})
                continue
            have = {j["axes"] for j in js}
            if (doc["settings"]["others"] == "free" and have == set(AXES)
                    and all(j.get("implicit") for j in js)):
                continue  # free by the scene's default: the scene did not list it
            axes = "".join(a for a in AXES if a in have)
            if axes not in groups:
                groups[axes] = {"vertices": [], "type": "slide", "axes": axes}
                joints.append(groups[axes])
            groups[axes]["vertices"].append(i)
        jname = {jid: joint_name(vindex[j["vertex"]], j["axes"])
                 for jid, j in doc["joints"].items() if j["vertex"] in vindex}
        acts = []
        for _, a in sorted(doc["actuators"].items()):
            rec = {k: x for k, x in a.items() if k != "joint"}
            rec["joint"] = jname[a["joint"]]
            acts.append(rec)
        objpos = self.object_positions(doc)
        objs = []
        for oid, o in sorted(doc["objects"].items()):
            rec = {"name": f"object{oid}"}
            rec.update({k: x for k, x in o.items() if k not in ("face", "pos")})
            rec["pos"] = objpos[oid]
            if rec.get("shape") == "mesh":  # a mesh (from a scene file) has no size
                rec.pop("size", None)
            objs.append(rec)
        out["vertices"] = doc["settings"]["others"]
        out["joints"] = joints
        out["actuators"] = acts
        out["objects"] = objs
        if doc["ground"]["enabled"]:
            out["ground"] = {k: x for k, x in doc["ground"].items() if k != "enabled"}
        return out

    def load_scene(self, scene: Any, *, name: str | None = None) -> None:
        """Replace the design by a scene (a :class:`origami.sim.scene.Scene`; undoable).

        Pattern, start shape, joints, pins, actuators, objects, ground and the other scene
        sections become the design; scene values the page does not edit are kept.  A vertex
        that is free by the scene's default and drives an actuator gets explicit x, y, z
        joints.
        """
        from origami.sim.scene import scene_to_dict

        self.notices = []
        d = scene_to_dict(scene)
        doc = self._pattern_doc(scene.pattern, name or scene.name)
        for e in doc["edges"].values():
            e.pop("target", None)
        self.notices = [n for n in self.notices if "fold targets" not in n]
        shape = d.get("shape", {})
        for v in doc["vertices"].values():  # a scene's start shape is its shape section
            v["pos"] = None
        for k, x in shape.get("vertices", {}).items():
            doc["vertices"][int(k)]["pos"] = [float(c) for c in x]
        fa = shape.get("fold_angles", {})
        for eid, e in doc["edges"].items():
            # in a scene the pre-fold is shape.fold_angles (the pattern's edges_foldAngle
            # does not shape the start), so that is what the edges' target angles show
            e["angle"] = None
            if e["kind"] in ANGLE_KINDS:
                if "all" in fa:
                    e["angle"] = float(fa["all"])
                if str(eid) in fa:
                    e["angle"] = float(fa[str(eid)])
        for k, f in d.get("folds", {}).get("edges", {}).items():
            doc["edges"][int(k)]["fold"] = dict(f)
        doc["settings"]["others"] = scene.default_joint
        names: dict[str, int] = {}

        def add_joint(vid: int, axes: str | None, axis, implicit: bool = False) -> None:
            jid = self._new_id(doc, "j")
            doc["joints"][jid] = {"vertex": vid, "axes": axes, "axis": [float(c) for c in axis]}
            if implicit:  # made for an actuator on a vertex free by the scene's default
                doc["joints"][jid]["implicit"] = True
            names[joint_name(vid, axes)] = jid

        for j in scene.joints:
            for vid in j.vertices:
                if j.kind == "pinned":
                    doc["pins"].append(int(vid))
                elif j.kind == "free":
                    for a in AXES:
                        add_joint(int(vid), a, AXES[a])
                else:
                    for label, axis in j.axes:
                        add_joint(int(vid), None if label == "a" else label, axis)
        listed = {int(v) for j in scene.joints for v in j.vertices}
        for a in d.get("actuators", []):
            jn = a["joint"]
            if jn not in names:  # a joint of a vertex that is free by default
                m = _JOINT_NAME.match(jn)
                vid = int(m.group(1)) if m else -1
                if m is None or vid in listed or vid not in doc["vertices"]:
                    raise DesignError(f"actuator {a['name']!r} drives {jn!r}, which the scene "
                                      "does not define", key="actuators")
                for ax in AXES:
                    add_joint(vid, ax, AXES[ax], implicit=True)
                listed.add(vid)
            aid = self._new_id(doc, "a")
            rec = {k: x for k, x in a.items() if k != "joint"}
            rec["joint"] = names[jn]
            doc["actuators"][aid] = rec
        doc["pins"] = sorted(set(doc["pins"]))
        for o in d.get("objects", []):
            oid = self._new_id(doc, "o")
            if o["shape"] == "mesh":
                self.notices.append(f"object {o['name']!r} is a mesh: shown, simulated and "
                                    "saved with the scene, not editable in the GUI")
            rec = dict(o)
            rec.setdefault("size", [])
            rec["face"] = None
            rec["pos"] = list(o["pos"])
            doc["objects"][oid] = rec
        if "ground" in d:
            doc["ground"] = {"enabled": True, **d["ground"]}
        sc = {k: d[k] for k in SCENE_KEYS if k in d}
        if "folds" in sc:
            sc["folds"] = {"default": sc["folds"]["default"]}
        if d.get("description"):
            sc["description"] = d["description"]
        if d["pattern"].get("mesh"):
            sc["pattern.mesh"] = dict(d["pattern"]["mesh"])
        for k in ("offset", "euler"):
            if any(shape.get(k, (0.0, 0.0, 0.0))):
                sc[f"shape.{k}"] = list(shape[k])
        doc["scene"] = sc
        doc["source"] = {"pattern": {k: x for k, x in d["pattern"].items() if k != "mesh"},
                         "shape": {k: x for k, x in shape.items()
                                   if x not in ({}, [0.0, 0.0, 0.0])},
                         "key": sheet_key(doc)}
        self._commit(doc)


def _has_coincident(xy: np.ndarray, cp: CreasePattern) -> bool:
    """Two vertices at the same place in the plane (a flat-folded form, not a pattern)."""
    if len(xy) < 2:
        return False
    from scipy.spatial import cKDTree

    from origami.tolerances import GEOMETRY_RTOL, scaled

    tol = scaled(GEOMETRY_RTOL, float(np.hypot(*np.ptp(xy, axis=0))))
    dist, _ = cKDTree(xy).query(xy, k=2)  # nearest other vertex: linear in V
    return bool((dist[:, 1] <= tol).any())
