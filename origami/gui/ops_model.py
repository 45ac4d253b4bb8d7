"""Edit operations on the model put on the sheet: joints, actuators, pins, start shape, scene.

Slide joints on chosen axes of vertices (the seed paper's linear joints), actuators on joints,
pinned vertices, 3D start positions (typed or dragged in the 3D view), fold models of edges,
the ground plane, rigid objects and the other scene sections.  Records use the scene
schema's names (:mod:`origami.sim.scene`); values the scene owns are checked by the scene
loader on the design's own scene (:meth:`origami.gui.scene_bridge.SceneBridge._check_scene`).

:class:`ModelOps` is a mixin of :class:`origami.gui.state.Design`.

Examples
--------
>>> from origami.gui.state import Design
>>> from origami.pattern.model import CreasePattern
>>> d = Design(CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
...                          [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBV",
...                          faces_vertices=[[0, 1, 2], [0, 2, 3]]))
>>> j = d.apply({"op": "add_joint", "vertices": [2], "axes": "z"})["ids"][0]
>>> a = d.apply({"op": "add_actuator", "joint": j, "type": "velocity", "kv": 3.0})["id"]
>>> {k: d.doc["actuators"][a][k] for k in ("type", "kv")}
{'type': 'velocity', 'kv': 3.0}
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from origami.gui.document import ANGLE_KINDS, empty_doc
from origami.gui.requests import (
    LIMITS,
    DesignError,
    boolean,
    id_list,
    integer,
    interval,
    number,
    snap,
    string,
    vec3,
)
from origami.tolerances import DEGENERACY_RTOL, scaled

__all__ = ["AXES", "DEFAULT_JOINTS", "EDITABLE_SHAPES", "GAIN_DEFAULTS", "GAIN_KEYS",
           "SCENE_KEYS", "ModelOps"]

#: Unit vectors of the named slide axes (the scene's ``joints[i].axes`` letters).
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
#: The scene's ``vertices`` choices: what vertices without joints do in the simulation.
DEFAULT_JOINTS = ("free", "pinned")
#: The scene's actuator gain keys.
GAIN_KEYS = ("kp", "kv", "gear")
#: The gain a new actuator of each type gets in the page (the scene requires kp for a
#: position servo and kv for a velocity servo; a motor's gear defaults to 1).
GAIN_DEFAULTS = {"position": ("kp", 100.0), "velocity": ("kv", 100.0), "motor": ("gear", 1.0)}
#: Object shapes the page creates, with the number of ``size`` values each takes (mesh
#: objects of a scene file are kept, not created).
EDITABLE_SHAPES = {"sphere": 1, "box": 3, "capsule": 2}
SIZE_MEANING = {"sphere": "[radius]", "box": "half sizes [a, b, c]",
                "capsule": "[radius, half length]"}
#: Scene sections edited as a whole (see :mod:`origami.sim.scene`).
SCENE_KEYS = ("material", "folds", "gravity", "contact", "sim")


class ModelOps:
    """Joint, actuator, pin, start-shape and scene operations (a mixin)."""

    # ---------------------------------------------------------------- joints, actuators, pins
    def _op_add_joint(self, doc, req):
        """``vertices``, ``axis`` ("x", "y", "z" or [ax, ay, az]).

        One slide joint per vertex on that axis (the seed paper's linear joints).  A vertex
        has slide joints on a subset of x, y, z or a single joint on an arbitrary axis.
        """
        vids = id_list(req, "vertices")
        axis_req = req.get("axes", req.get("axis", "z"))
        if isinstance(axis_req, str):
            if axis_req not in AXES:
                raise DesignError(f"'axes' must be one of x, y, z (or 'axis' [ax, ay, az]), "
                                  f"got {axis_req!r}", key="axes")
            axis, axes = np.array(AXES[axis_req]), axis_req
        else:
            axis = np.array(vec3(axis_req, "axis"))
            n = float(np.linalg.norm(axis))
            if n <= scaled(DEGENERACY_RTOL, float(np.abs(axis).max())) or n == 0.0:
                raise DesignError("'axis' must not be the zero vector", key="axis")
            axis, axes = axis / n, None
        label = axes or "an arbitrary axis"
        ids = []
        for vid in vids:
            self._vertex(doc, vid)
            if vid in doc["pins"]:
                raise DesignError("is pinned; unpin it before adding joints",
                                  element=f"vertex {vid}")
            mine = [j for j in doc["joints"].values() if j["vertex"] == vid]
            if axes is not None and any(j["axes"] == axes for j in mine):
                raise DesignError(f"already has a slide joint on {label}",
                                  element=f"vertex {vid}")
            if mine and None in [axes] + [j["axes"] for j in mine]:
                have = ", ".join(j["axes"] or "an arbitrary axis" for j in mine)
                raise DesignError(
                    "a vertex has slide joints on some of x, y, z or one joint on an arbitrary "
                    f"axis, not both; it has {have}", element=f"vertex {vid}")
            if len(doc["joints"]) >= LIMITS["joints"]:
                raise DesignError(f"a design has at most {LIMITS['joints']} joints")
            jid = self._new_id(doc, "j")
            doc["joints"][jid] = {"vertex": vid, "axes": axes, "axis": axis.tolist()}
            ids.append(jid)
        return {"ids": ids}

    def _op_delete_joints(self, doc, req):
        """``ids``: remove joints (and their actuators)."""
        return self._delete_items(doc, req, "joints", "joint", dangling=True)

    def _actuator_fields(self, req, act: dict) -> None:
        """Copy the scene actuator fields of ``req`` into ``act`` (types checked here, values
        by the scene loader when the design is checked)."""
        if "type" in req:
            kind = string(req, "type")
            if kind != act.get("type"):
                for k in GAIN_KEYS:  # the gains of the old type do not carry over
                    act.pop(k, None)
                act["type"] = kind
        for k in GAIN_KEYS:
            if k in req:
                act[k] = number(req, k, lo=0.0, hi=math.inf, allow_none=True, default=None)
                if act[k] is None:
                    del act[k]
        key, default = GAIN_DEFAULTS.get(act["type"], (None, None))
        if key is not None and key not in act:
            act[key] = default
        for k in ("ctrlrange", "forcerange"):
            if k in req:
                act[k] = interval(req, k)
        if "signal" in req:
            sig = req["signal"]
            if not isinstance(sig, Mapping):
                raise DesignError(f"'signal' must be a signal table such as "
                                  f"{{'type': 'constant', 'value': 0}}, got {sig!r}", key="signal")
            act["signal"] = dict(sig)
        if "name" in req:
            name = string(req, "name")
            if not name or not all(ch.isalnum() or ch in "_-." for ch in name):
                raise DesignError(f"actuator name {name!r} must be letters, digits, _ - .",
                                  key="name")
            act["name"] = name

    def _op_add_actuator(self, doc, req):
        """``joint`` (a joint id) and the scene's actuator fields.

        ``type`` (position/velocity/motor, default position), its gain ``kp`` / ``kv`` /
        ``gear`` (default :data:`GAIN_DEFAULTS`), ``ctrlrange``, ``forcerange``, ``signal``
        and ``name`` (``act<id>``).  The values are checked by the scene loader.
        """
        jid = integer(req, "joint")
        if jid not in doc["joints"]:
            raise DesignError("no such joint", element=f"joint {jid}")
        for a in doc["actuators"].values():
            if a["joint"] == jid:
                raise DesignError(f"already driven by actuator {a['name']}",
                                  element=f"joint {jid}")
        if len(doc["actuators"]) >= LIMITS["actuators"]:
            raise DesignError(f"a design has at most {LIMITS['actuators']} actuators")
        aid = self._new_id(doc, "a")
        act = {"joint": jid, "name": f"act{aid}", "type": "position"}
        self._actuator_fields(req, act)
        self._unique_name(doc, act["name"], aid)
        doc["actuators"][aid] = act
        self._check_scene(doc, f"actuator {act['name']}")
        return {"id": aid, "name": act["name"]}

    @staticmethod
    def _unique_name(doc, name, aid) -> None:
        for other, a in doc["actuators"].items():
            if other != aid and a["name"] == name:
                raise DesignError(f"actuator name {name!r} is taken by actuator {other}")

    def _op_set_actuator(self, doc, req):
        """``id`` with any of the fields of :meth:`_op_add_actuator`."""
        aid = integer(req, "id")
        if aid not in doc["actuators"]:
            raise DesignError("no such actuator", element=f"actuator {aid}")
        act = doc["actuators"][aid]
        self._actuator_fields(req, act)
        self._unique_name(doc, act["name"], aid)
        self._check_scene(doc, f"actuator {act['name']}")
        return {"id": aid}

    def _op_delete_actuators(self, doc, req):
        """``ids``: remove actuators."""
        return self._delete_items(doc, req, "actuators", "actuator", dangling=False)

    def _op_pin(self, doc, req):
        """``ids``: pin vertices (fixed in space; they cannot have joints)."""
        ids = id_list(req, "ids")
        for vid in ids:
            self._vertex(doc, vid)
            if any(j["vertex"] == vid for j in doc["joints"].values()):
                raise DesignError("has slide joints; delete them before pinning",
                                  element=f"vertex {vid}")
        doc["pins"] = sorted(set(doc["pins"]) | set(ids))
        return {"ids": ids}

    def _op_unpin(self, doc, req):
        """``ids``: unpin vertices."""
        ids = id_list(req, "ids")
        for vid in ids:
            self._vertex(doc, vid)
        doc["pins"] = [p for p in doc["pins"] if p not in set(ids)]
        return {"ids": ids}

    # ---------------------------------------------------------------- 3D start shape
    def _op_set_position(self, doc, req):
        """``id`` with ``z`` or ``xyz`` ([x, y, z]): the vertex's 3D start position."""
        vid = integer(req, "id")
        v = self._vertex(doc, vid)
        if "xyz" in req:
            pos = list(vec3(req["xyz"], "xyz"))
        else:
            z = number(req, "z")
            base = v["pos"] or [v["x"], v["y"], 0.0]
            pos = [base[0], base[1], z]
        v["pos"] = pos
        return {"id": vid, "pos": pos}

    def _op_drag_position(self, doc, req):
        """Move a vertex's 3D start position by dragging it in the 3D view.

        ``id``; the pointer ray ``origin`` and ``direction`` ([x, y, z] each, the camera
        ray through the pointer); ``constraint`` ``"x"``, ``"y"``, ``"z"`` (move along that
        axis through the vertex: the point of the axis line closest to the ray) or
        ``"plane"`` (move in the plane through the vertex with ``normal``, e.g. the view
        direction: where the ray meets it); optional ``from`` ([x, y, z], where the page
        shows the vertex, default its start position) and ``snap`` (round the dragged
        axis coordinate to the grid).

        Refused when the ray is parallel to the axis or to the plane, or the plane lies
        behind the camera.
        """
        vid = integer(req, "id")
        v = self._vertex(doc, vid)
        o = np.array(vec3(req.get("origin"), "origin"))
        d = np.array(vec3(req.get("direction"), "direction"))
        nd = float(np.linalg.norm(d))
        if nd == 0.0:
            raise DesignError("'direction' must not be the zero vector")
        d = d / nd
        if req.get("from") is not None:
            b = np.array(vec3(req["from"], "from"))
        else:
            b = np.array(v["pos"] if v["pos"] is not None else [v["x"], v["y"], 0.0])
        con = string(req, "constraint", ("x", "y", "z", "plane"))
        if con == "plane":
            n = np.array(vec3(req.get("normal"), "normal"))
            nn = float(np.linalg.norm(n))
            if nn == 0.0:
                raise DesignError("'normal' must not be the zero vector")
            n = n / nn
            den = float(n @ d)
            if abs(den) < 1e-9:
                raise DesignError("the pointer ray is parallel to the drag plane",
                                  element=f"vertex {vid}")
            s = float(n @ (b - o)) / den
            if s <= 0:
                raise DesignError("the drag plane is behind the camera", element=f"vertex {vid}")
            pos = o + s * d
        else:
            a = np.array(AXES[con])
            w = b - o
            ad = float(a @ d)
            den = 1.0 - ad * ad
            if den < 1e-9:
                raise DesignError(f"the view looks along the {con} axis; orbit the view to "
                                  "drag along it", element=f"vertex {vid}")
            t = (ad * float(d @ w) - float(a @ w)) / den
            pos = b + t * a
            if boolean(req, "snap", False):
                k = "xyz".index(con)
                pos[k] = snap(pos[k], doc["settings"]["grid"])
        lim = LIMITS["coordinate"]
        if not np.all(np.abs(pos) <= lim):
            raise DesignError(f"the dragged position {pos.tolist()} is outside [-{lim}, {lim}]",
                              element=f"vertex {vid}")
        v["pos"] = [float(c) for c in np.round(pos, 12)]
        return {"id": vid, "pos": v["pos"]}

    def _op_set_folds(self, doc, req):
        """``ids`` of fold edges (M, V, U) and ``fold``: their fold model, or null for the default.

        ``fold`` is a scene fold table (:mod:`origami.sim.scene`): ``{"model": "free"}``,
        ``{"model": "spring", "stiffness": k, "rest_angle": deg | "initial"}`` or
        ``{"model": "continuum", "kappa": .., "width": .., "rest_angle": ..}``; it is checked
        by the scene loader on the design's scene and stored as given.
        """
        ids = id_list(req, "ids")
        if "fold" not in req:
            raise DesignError("set_folds needs 'fold' (a fold model table, or null)")
        fold = req["fold"]
        if fold is not None and not isinstance(fold, Mapping):
            raise DesignError(f"'fold' must be a fold model table or null, got {fold!r}",
                              key="fold")
        for eid in ids:
            e = self._edge(doc, eid)
            if e["kind"] not in ANGLE_KINDS:
                raise DesignError(f"a fold model needs a fold (M, V, U), this edge is "
                                  f"{e['kind']}", element=f"edge {eid}")
        for eid in ids:
            e = doc["edges"][eid]
            if fold is None:
                e.pop("fold", None)
            else:
                e["fold"] = dict(fold)
        self._check_scene(doc, "folds.edges")
        return {"ids": ids, "fold": fold}

    def _op_fold_to_targets(self, doc, req):
        """Fold the sheet towards its fold targets with springs (the route to fold a flat sheet).

        ``percent`` (0-100, default 100) of each edge's target angle becomes the rest angle of
        a spring fold model with ``stiffness`` (N m / rad, default 0.01) on that edge.  An
        edge's target is its ``target`` (e.g. an Origami Simulator SVG's fold angle) or, when
        ``angle`` (degrees, > 0) is given, that magnitude signed by the edge's kind: valley
        ``+angle``, mountain ``-angle``.  ``ids`` limits it to some edges (default every
        mountain and valley, and every edge with a target).  Run then folds the sheet.
        """
        percent = number(req, "percent", lo=0.0, hi=100.0, default=100.0,
                         label="fold percent")
        k = number(req, "stiffness", lo=0.0, hi=math.inf, default=0.01,
                   label="spring stiffness")
        mag = number(req, "angle", lo=0.0, hi=180.0, default=None, allow_none=True,
                     label="fold angle")
        ids = id_list(req, "ids") if "ids" in req else sorted(doc["edges"])
        done = []
        for eid in ids:
            e = self._edge(doc, eid)
            target = e.get("target")
            if mag is not None and e["kind"] in ("M", "V"):
                target = mag if e["kind"] == "V" else -mag
            if target is None or e["kind"] not in ANGLE_KINDS:
                continue
            e["fold"] = {"model": "spring", "stiffness": k,
                         "rest_angle": round(percent / 100.0 * float(target), 9)}
            done.append(eid)
        if not done:
            raise DesignError("no fold edge has a target angle: give 'angle' (degrees, signed "
                              "by mountain/valley) or set edge targets", key="angle")
        self._check_scene(doc, "folds.edges")
        return {"ids": done}

    def _op_clear_positions(self, doc, req):
        """Optional ``ids``: drop 3D start positions (all when no ids).

        With ``"angles": true`` the target fold angles of all edges are cleared too, so the
        sheet starts flat.
        """
        ids = id_list(req, "ids") if "ids" in req else list(doc["vertices"])
        for vid in ids:
            self._vertex(doc, vid)["pos"] = None
        if boolean(req, "angles", False):
            for e in doc["edges"].values():
                e["angle"] = None
        return {"ids": ids}

    # ---------------------------------------------------------------- scene
    def _op_set_ground(self, doc, req):
        """``enabled`` and optional ``height`` (and ``friction``): the ground plane."""
        g = dict(doc["ground"])
        g["enabled"] = boolean(req, "enabled", g["enabled"])
        g["height"] = number(req, "height", default=g["height"], label="ground height")
        if "friction" in req:
            g["friction"] = req["friction"]
        doc["ground"] = g
        self._check_scene(doc, "ground")
        return {}

    def _op_add_object(self, doc, req):
        """A rigid object: ``shape`` sphere/box/capsule, ``size``, ``mass``, ``face`` or ``pos``.

        ``size`` is [radius] for a sphere, [hx, hy, hz] half sizes for a box and
        [radius, half length] for a capsule.  With ``face`` the object rests on that face
        (on its +z side, at its centroid), following the face's 3D start position.
        """
        if len(doc["objects"]) >= LIMITS["objects"]:
            raise DesignError(f"a design has at most {LIMITS['objects']} objects")
        shape = string(req, "shape", tuple(EDITABLE_SHAPES), default="sphere")
        nsize = EDITABLE_SHAPES[shape]
        size = req.get("size")
        if size is None:  # a tenth of the drawing
            size = [0.1 * max(self._sheet_scale(doc), 1e-3)] * nsize
        if isinstance(size, int | float) and not isinstance(size, bool):
            size = [size]
        if not isinstance(size, list) or len(size) != nsize:
            raise DesignError(f"a {shape} needs 'size' with {nsize} numbers "
                              f"({SIZE_MEANING[shape]}), got {size!r}", key="size")
        size = [number({"size": s}, "size", lo=0.0, hi=math.inf, label=f"{shape} size")
                for s in size]
        if min(size) <= 0:
            raise DesignError(f"the {shape}'s size ({SIZE_MEANING[shape]}) must be > 0, "
                              f"got {size}", key="size")
        mass = number(req, "mass", lo=0.0, hi=math.inf, default=0.01, label="object mass")
        face = None
        pos = None
        if "face" in req and req["face"] is not None:
            face = integer(req, "face")
            if face not in doc["faces"]:
                raise DesignError("no such face", element=f"face {face}")
        elif "pos" in req:
            pos = list(vec3(req["pos"], "pos"))
        else:
            raise DesignError("an object needs a 'face' to rest on or a 'pos'")
        oid = self._new_id(doc, "o")
        doc["objects"][oid] = {"shape": shape, "size": size, "mass": mass, "face": face,
                               "pos": pos}
        self._check_scene(doc, f"object {oid}")
        return {"id": oid}

    def _op_delete_objects(self, doc, req):
        """``ids``: remove rigid objects."""
        return self._delete_items(doc, req, "objects", "object", dangling=False)

    def _op_set_settings(self, doc, req):
        """``grid`` (> 0), ``snap`` (bool), ``others`` (free/pinned), ``name`` of the design.

        ``others`` is what vertices without joints do in the simulation: move freely with
        the sheet (``free``, the default) or stay fixed (``pinned``).
        """
        s = dict(doc["settings"])
        s["grid"] = number(req, "grid", lo=1e-9, default=s["grid"])
        s["snap"] = boolean(req, "snap", s["snap"])
        s["others"] = string(req, "others", DEFAULT_JOINTS, default=s["others"])
        doc["settings"] = s
        if "name" in req:
            doc["name"] = string(req, "name")
        return {}

    def _op_set_scene(self, doc, req):
        """``key`` (one of :data:`SCENE_KEYS`) and ``value``: a scene section, checked now.

        ``value`` null removes the section (scene defaults apply).  The design's scene is
        checked by :func:`origami.sim.scene.load_scene` (once faces are defined), so a wrong
        value gets the scene's own message naming the key path and range.
        """
        key = string(req, "key", SCENE_KEYS)
        value = req.get("value")
        if value is None:
            doc["scene"].pop(key, None)
            return {}
        if key == "folds" and isinstance(value, Mapping) and value.get("edges"):
            raise DesignError("per-edge fold models are set on the edges (op set_folds); "
                              "the folds section holds only folds.default", key="folds.edges")
        doc["scene"][key] = value
        self._check_scene(doc, key)
        return {}

    def _op_clear(self, doc, req):
        """Start an empty design (undoable)."""
        settings = doc["settings"]
        doc.clear()
        doc.update(empty_doc())
        doc["settings"] = settings
        return {}

