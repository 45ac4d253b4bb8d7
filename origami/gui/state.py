"""The design being edited in the GUI: a planar graph, faces, joints, actuators and a scene.

All design logic of the browser tool lives in this package's modules, so that it is
unit-testable without a browser: the page only draws the state :meth:`Design.to_json` gives
and sends edits (:meth:`Design.apply`).  :class:`Design` puts together

* :mod:`origami.gui.requests` -- request parsing (typed fields, :class:`DesignError`);
* :mod:`origami.gui.document` -- the design document (scene schema names) and its history;
* :mod:`origami.gui.ops_graph`, :mod:`origami.gui.ops_model` -- the edit operations;
* :mod:`origami.gui.scene_bridge` -- design <-> scene conversion.

The design holds

* vertices with a 2D blueprint position ``(x, y)`` and an optional 3D start position
  (the seed paper's "reposition each vertex by changing its coordinates"), typed in or
  dragged in the 3D view (``drag_position``: the page sends the pointer ray, the position
  along an axis or in the view plane is computed here);
* edges with a kind ``B M V F C U`` (boundary, mountain, valley, facet, cut, undriven), an
  optional start fold angle (degrees, valley +; the scene's ``shape.fold_angles``), an
  optional fold ``target`` (what the sheet folds towards by ``fold_to_targets``) and, for
  folds, an optional fold model of their own (``set_folds``: free, spring or continuum, the
  scene's ``folds.edges``);
* faces defined by clicking inside a region (the seed paper's rule: the smallest cycle around
  the point that contains at least one fold edge, :func:`origami.pattern.faces.face_at_point`);
* slide joints on chosen axes of vertices, actuators on joints, pinned vertices;
* a ground plane and rigid objects (a sphere resting on a face; mesh objects of a scene
  file are kept, shown and saved but not edited);
* an undo/redo history of every successful edit.

The graph is kept planar: a new edge is split where it crosses edges or passes through
vertices, a vertex placed on an edge splits it, and a move that would make edges cross is
refused.  Faces that an edit invalidates (an edge now runs through them, one of their edges
was deleted) are removed with a notice.

Every entity has a stable integer id (the page refers to ids); exports number vertices and
edges in id order.

Examples
--------
>>> d = Design()
>>> ids = [d.apply({"op": "add_vertex", "x": x, "y": y})["id"]
...        for x, y in [(0, 0), (1, 0), (1, 1), (0, 1)]]
>>> for a, b in zip(ids, ids[1:] + ids[:1]):
...     _ = d.apply({"op": "add_edge", "a": a, "b": b, "kind": "B"})
>>> _ = d.apply({"op": "add_edge", "a": ids[0], "b": ids[2], "kind": "V"})
>>> cp = d.pattern()
>>> cp.num_vertices, cp.num_edges, "".join(cp.edges_assignment)
(4, 5, 'BBBBV')
>>> d.apply({"op": "undo"})["ok"], d.pattern().num_edges
(True, 4)
"""

from __future__ import annotations

from origami.gui.document import ANGLE_KINDS, EDGE_KINDS, FOLD_KINDS, DesignBase
from origami.gui.ops_graph import GraphOps
from origami.gui.ops_model import SCENE_KEYS, ModelOps
from origami.gui.requests import LIMITS, DesignError, snap
from origami.gui.scene_bridge import SceneBridge
from origami.pattern.model import CreasePattern

__all__ = [
    "ANGLE_KINDS",
    "EDGE_KINDS",
    "FOLD_KINDS",
    "LIMITS",
    "SCENE_KEYS",
    "Design",
    "DesignError",
    "snap",
]


class Design(GraphOps, ModelOps, SceneBridge, DesignBase):
    """An editable origami design with undo/redo.

    Parameters
    ----------
    pattern : CreasePattern, optional
        Start from this pattern (its faces become defined faces).

    Notes
    -----
    Use :meth:`apply` with a JSON-like request ``{"op": name, ...}``; the operations are
    listed in :attr:`OPS`.  A failed edit raises :class:`DesignError` (or
    :class:`~origami.errors.PatternError`) and leaves the design unchanged.

    Examples
    --------
    >>> from origami.pattern.model import CreasePattern
    >>> cp = CreasePattern([[0, 0], [1, 0], [1, 1], [0, 1]],
    ...                    [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]], "BBBBM",
    ...                    faces_vertices=[[0, 1, 2], [0, 2, 3]])
    >>> d = Design(cp)
    >>> r = d.apply({"op": "add_joint", "vertices": [2], "axes": "z"})
    >>> r = d.apply({"op": "add_actuator", "joint": r["ids"][0], "type": "position",
    ...              "kp": 50.0})
    >>> [(a["name"], a["type"], a["kp"]) for a in d.to_json()["actuators"]]
    [('act0', 'position', 50.0)]
    """

    #: The edit operations :meth:`apply` accepts.
    OPS = (
        "add_vertex", "move_vertex", "delete_vertices", "add_edge", "set_edges",
        "delete_edges", "define_face", "define_all_faces", "delete_faces", "add_joint",
        "delete_joints", "add_actuator", "set_actuator", "delete_actuators", "pin", "unpin",
        "set_folds", "fold_to_targets", "set_position", "drag_position", "clear_positions",
        "set_ground", "add_object", "delete_objects",
        "set_settings", "set_scene", "clear", "undo", "redo",
    )

    def __init__(self, pattern: CreasePattern | None = None):
        super().__init__()
        if pattern is not None:
            self.load_pattern(pattern)
            self.clear_history()
