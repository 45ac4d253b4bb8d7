"""Edit operations on the drawing: vertices, edges and faces, keeping the graph planar.

A new edge is split where it crosses edges or passes through vertices, a vertex placed on an
edge splits it, and a move that would make edges cross is refused.  Faces that an edit
invalidates (an edge now runs through them, one of their edges was deleted) are removed
with a notice.  Faces are defined by clicking inside a region (the seed paper's rule: the
smallest cycle around the point that contains at least one fold edge,
:func:`origami.pattern.faces.face_at_point`).

:class:`GraphOps` is a mixin of :class:`origami.gui.state.Design`; each ``_op_<name>``
method takes the working copy of the document and the request.

Examples
--------
>>> from origami.gui.state import Design
>>> d = Design()
>>> a = d.apply({"op": "add_vertex", "x": 0, "y": 0})["id"]
>>> r = d.apply({"op": "add_edge", "a": a, "b": [1, 0], "kind": "B"})
>>> r["ids"], d.apply({"op": "add_vertex", "x": 0.5, "y": 0})["id"], len(d.doc["edges"])
([0], 2, 2)
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from origami.errors import PatternError
from origami.gui.document import ANGLE_KINDS, EDGE_KINDS
from origami.gui.planar import (
    as_cycle,
    contains,
    cross2,
    point_on_segments,
    points_on_segment,
    segment_hits,
    signed_area,
)
from origami.gui.requests import (
    LIMITS,
    DesignError,
    boolean,
    id_list,
    integer,
    number,
    snap,
    string,
)

__all__ = ["GraphOps"]


class GraphOps:
    """Vertex, edge and face operations (a mixin; see :class:`origami.gui.state.Design`)."""

    # ---------------------------------------------------------------- vertices
    def _point(self, doc, req: Mapping, xkey="x", ykey="y") -> tuple[float, float]:
        x, y = number(req, xkey), number(req, ykey)
        use_snap = boolean(req, "snap", doc["settings"]["snap"])
        if use_snap:
            g = doc["settings"]["grid"]
            x, y = snap(x, g), snap(y, g)
        return x, y

    def _insert_vertex(self, doc, x: float, y: float) -> int:
        """A vertex at (x, y): an existing one there, or a new one (splitting an edge)."""
        tol = self._tol(doc, [(x, y)])
        p = np.array([x, y])
        for vid, v in doc["vertices"].items():
            if abs(v["x"] - x) <= tol and abs(v["y"] - y) <= tol:
                return vid
        if len(doc["vertices"]) >= LIMITS["vertices"]:
            raise DesignError(f"a design has at most {LIMITS['vertices']} vertices")
        vid = self._new_id(doc, "v")
        doc["vertices"][vid] = {"x": x, "y": y, "pos": None}
        if doc["edges"]:
            eids = list(doc["edges"])
            a = np.array([self._xy(doc, doc["edges"][e]["a"]) for e in eids])
            b = np.array([self._xy(doc, doc["edges"][e]["b"]) for e in eids])
            # distance from p to each segment
            d = b - a
            t = np.einsum("ij,ij->i", p - a, d) / np.einsum("ij,ij->i", d, d)
            dist = np.abs(cross2(p - a, d)) / np.hypot(d[:, 0], d[:, 1])
            ln = np.hypot(d[:, 0], d[:, 1])
            on = (dist <= tol) & (t * ln > tol) & ((1 - t) * ln > tol)
            for k in np.flatnonzero(on):
                self._split_edge(doc, eids[k], vid)
        return vid

    def _split_edge(self, doc, eid: int, vid: int) -> int:
        """Split edge ``eid`` at vertex ``vid``; faces through it gain the vertex."""
        e = doc["edges"].pop(eid)
        a, b = e["a"], e["b"]
        e1 = {k: x for k, x in e.items() if k not in ("a", "b", "fold")}
        e2 = dict(e1)
        e1.update(a=a, b=vid)
        e2.update(a=vid, b=b)
        if e.get("fold"):  # both halves keep the fold model (and target) of the edge
            e1["fold"], e2["fold"] = dict(e["fold"]), dict(e["fold"])
        doc["edges"][eid] = e1
        new = self._new_id(doc, "e")
        doc["edges"][new] = e2
        for f in doc["faces"].values():
            c = f["cycle"]
            n = len(c)
            for i in range(n):
                if {c[i], c[(i + 1) % n]} == {a, b}:
                    c.insert(i + 1, vid)
                    break
            if eid in f.get("inner_e", ()):
                f["inner_e"] = [*f["inner_e"], new]
                f["inner_v"] = [*f.get("inner_v", ()), vid]
        return new

    def _op_add_vertex(self, doc, req):
        """``x``, ``y`` (and ``snap``): a new vertex; on an edge it splits the edge."""
        x, y = self._point(doc, req)
        tol = self._tol(doc, [(x, y)])
        for vid, v in doc["vertices"].items():
            if abs(v["x"] - x) <= tol and abs(v["y"] - y) <= tol:
                raise DesignError(f"already at ({x:g}, {y:g})", element=f"vertex {vid}")
        vid = self._insert_vertex(doc, x, y)
        self._revalidate_faces(doc, [(x, y)])
        return {"id": vid, "x": x, "y": y}

    def _op_move_vertex(self, doc, req):
        """``id``, ``x``, ``y`` (and ``snap``): move a vertex in the blueprint plane.

        Refused when the vertex would land on another vertex or edge or make edges cross.
        A vertex without its own 3D position keeps following the blueprint.
        """
        vid = integer(req, "id")
        v = self._vertex(doc, vid)
        x, y = self._point(doc, req)
        old = (v["x"], v["y"])
        tol = self._tol(doc, [(x, y)])
        p = np.array([x, y])
        for uid, u in doc["vertices"].items():
            if uid != vid and abs(u["x"] - x) <= tol and abs(u["y"] - y) <= tol:
                raise DesignError(f"cannot move onto vertex {uid}", element=f"vertex {vid}")
        v["x"], v["y"] = x, y
        incident = [eid for eid, e in doc["edges"].items() if vid in (e["a"], e["b"])]
        others = [eid for eid in doc["edges"] if eid not in set(incident)]
        if others:
            a = np.array([self._xy(doc, doc["edges"][e]["a"]) for e in others])
            b = np.array([self._xy(doc, doc["edges"][e]["b"]) for e in others])
            on = point_on_segments(p, a, b, tol)
            if on.any():
                k = others[int(np.flatnonzero(on)[0])]
                raise DesignError(f"cannot move onto edge {k}", element=f"vertex {vid}")
            for eid in incident:
                e = doc["edges"][eid]
                w = e["b"] if e["a"] == vid else e["a"]
                q = self._xy(doc, w)
                t, _ = segment_hits(p, q, a, b, tol)
                hit = np.flatnonzero(np.isfinite(t))
                if len(hit):
                    raise DesignError(
                        f"moving vertex {vid} there makes edge {eid} cross edge {others[hit[0]]}",
                        element=f"vertex {vid}",
                    )
        pts = np.array([[u["x"], u["y"]] for uid, u in doc["vertices"].items() if uid != vid])
        for eid in incident:
            e = doc["edges"][eid]
            w = e["b"] if e["a"] == vid else e["a"]
            q = self._xy(doc, w)
            if len(pts) and np.isfinite(points_on_segment(p, q, pts, tol)).any():
                raise DesignError(f"edge {eid} would pass through a vertex",
                                  element=f"vertex {vid}")
        self._revalidate_faces(doc, [old, (x, y)], moved=vid)
        return {"id": vid, "x": x, "y": y}

    def _op_delete_vertices(self, doc, req):
        """``ids``: delete vertices with their edges, faces, joints, actuators and pins."""
        ids = id_list(req, "ids")
        for vid in ids:
            self._vertex(doc, vid)
        gone = set(ids)
        for eid in [eid for eid, e in doc["edges"].items() if {e["a"], e["b"]} & gone]:
            del doc["edges"][eid]
        for vid in gone:
            del doc["vertices"][vid]
        self._drop_dangling(doc)
        return {"ids": ids}

    # ---------------------------------------------------------------- edges
    def _endpoint(self, doc, req, key) -> int:
        v = req.get(key)
        if isinstance(v, list | tuple):
            if len(v) != 2:
                raise DesignError(f"{key!r} must be a vertex id or a point [x, y], got {v!r}")
            x, y = self._point(doc, {"x": v[0], "y": v[1], "snap": req.get("snap",
                                                                          doc["settings"]["snap"])})
            return self._insert_vertex(doc, x, y)
        vid = integer(req, key)
        self._vertex(doc, vid)
        return vid

    def _op_add_edge(self, doc, req):
        """``a``, ``b`` (vertex ids or points ``[x, y]``), ``kind``: draw a segment.

        The segment is split at vertices it passes through and at edges it crosses (those are
        split too); existing pieces get the new kind.  Faces the segment runs through are
        removed with a notice.
        """
        kind = string(req, "kind", EDGE_KINDS, default="M", upper=True)
        angle = number(req, "angle", lo=-180.0, hi=180.0, default=None, allow_none=True)
        if angle is not None and kind not in ANGLE_KINDS:
            raise DesignError(f"a target fold angle needs a fold (M, V, U), not {kind}")
        a = self._endpoint(doc, req, "a")
        b = self._endpoint(doc, req, "b")
        if a == b:
            raise DesignError("an edge needs two different vertices", element=f"vertex {a}")
        p, q = self._xy(doc, a), self._xy(doc, b)
        tol = self._tol(doc)
        stops = [(0.0, a), (1.0, b)]
        others = [vid for vid in doc["vertices"] if vid not in (a, b)]
        if others:
            pts = np.array([self._xy(doc, vid) for vid in others])
            t = points_on_segment(p, q, pts, tol)
            stops += [(float(t[k]), others[k]) for k in np.flatnonzero(np.isfinite(t))]
        eids = [eid for eid, e in doc["edges"].items()]
        if eids:
            ea = np.array([self._xy(doc, doc["edges"][e]["a"]) for e in eids])
            eb = np.array([self._xy(doc, doc["edges"][e]["b"]) for e in eids])
            t, _ = segment_hits(p, q, ea, eb, tol)
            for k in np.flatnonzero(np.isfinite(t)):
                x, y = p + t[k] * (q - p)
                if len(doc["vertices"]) >= LIMITS["vertices"]:
                    raise DesignError(f"a design has at most {LIMITS['vertices']} vertices")
                vid = self._new_id(doc, "v")
                doc["vertices"][vid] = {"x": float(x), "y": float(y), "pos": None}
                self._split_edge(doc, eids[k], vid)
                stops.append((float(t[k]), vid))
        stops.sort()
        index = self._edge_index(doc)
        made = []
        for (_, u), (_, w) in zip(stops, stops[1:], strict=False):
            key = frozenset((u, w))
            if key in index:
                doc["edges"][index[key]]["kind"] = kind
                doc["edges"][index[key]]["angle"] = angle
                made.append(index[key])
                continue
            if len(doc["edges"]) >= LIMITS["edges"]:
                raise DesignError(f"a design has at most {LIMITS['edges']} edges")
            eid = self._new_id(doc, "e")
            doc["edges"][eid] = {"a": u, "b": w, "kind": kind, "angle": angle}
            index[key] = eid
            made.append(eid)
        self._revalidate_faces(doc, [tuple(p), tuple(q)])
        return {"ids": made, "a": a, "b": b}

    def _op_set_edges(self, doc, req):
        """``ids`` with ``kind``, ``angle`` (start fold angle, degrees, or null) and/or
        ``target`` (fold target for ``fold_to_targets``, degrees, or null)."""
        ids = id_list(req, "ids")
        kind = string(req, "kind", EDGE_KINDS, default=None, upper=True)
        has_angle = "angle" in req
        angle = number(req, "angle", lo=-180.0, hi=180.0, default=None, allow_none=True,
                       label="fold angle")
        has_target = "target" in req
        target = number(req, "target", lo=-180.0, hi=180.0, default=None, allow_none=True,
                        label="fold target")
        if kind is None and not has_angle and not has_target:
            raise DesignError("set_edges needs 'kind', 'angle' or 'target'")
        for eid in ids:
            e = self._edge(doc, eid)
            if kind is not None:
                e["kind"] = kind
                if kind not in ANGLE_KINDS:
                    e["angle"] = None
                    e.pop("fold", None)
                    e.pop("target", None)
            if has_angle:
                if angle is not None and e["kind"] not in ANGLE_KINDS:
                    raise DesignError(
                        f"a target fold angle needs a fold (M, V, U), this edge is {e['kind']}",
                        element=f"edge {eid}",
                    )
                e["angle"] = angle
            if has_target:
                if target is not None and e["kind"] not in ANGLE_KINDS:
                    raise DesignError(f"a fold target needs a fold (M, V, U), this edge is "
                                      f"{e['kind']}", element=f"edge {eid}")
                if target is None:
                    e.pop("target", None)
                else:
                    e["target"] = target
        return {"ids": ids}

    def _op_delete_edges(self, doc, req):
        """``ids``: delete edges (faces bounded by them are removed)."""
        ids = id_list(req, "ids")
        for eid in ids:
            self._edge(doc, eid)
        for eid in ids:
            del doc["edges"][eid]
        self._drop_dangling(doc)
        return {"ids": ids}

    # ---------------------------------------------------------------- faces
    def _revalidate_faces(self, doc, points, moved: int | None = None) -> None:
        """Remove faces that now have a vertex or an edge inside; fix orientation."""
        if not doc["faces"]:
            return
        pts = np.array(points, dtype=float).reshape(-1, 2)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        tol = self._tol(doc)
        xy = {v: (r["x"], r["y"]) for v, r in doc["vertices"].items()}
        # only faces whose bounding box meets the edit's (or that hold the moved vertex)
        polys = {fid: np.array([xy[v] for v in f["cycle"]]) for fid, f in doc["faces"].items()}
        near = [fid for fid, poly in polys.items()
                if moved in doc["faces"][fid]["cycle"]
                or ((poly.min(axis=0) <= hi + tol).all() and (poly.max(axis=0) >= lo - tol).all())]
        if not near:
            self._drop_dangling(doc)
            return
        vids = list(xy)
        vxy = np.array([xy[v] for v in vids], dtype=float).reshape(-1, 2)
        edges = list(doc["edges"].values())
        emid = np.array([((xy[e["a"]][0] + xy[e["b"]][0]) / 2, (xy[e["a"]][1] + xy[e["b"]][1]) / 2)
                         for e in edges], dtype=float).reshape(-1, 2)
        ekeys = [frozenset((e["a"], e["b"])) for e in edges]
        for fid in near:
            f = doc["faces"][fid]
            c = f["cycle"]
            poly = polys[fid]
            area = signed_area(poly)
            if abs(area) <= tol * tol:
                del doc["faces"][fid]
                self.notices.append(f"face {fid} was removed: it has no area")
                continue
            if area < 0:
                c.reverse()
                poly = poly[::-1]
            cset = set(c) | set(f.get("inner_v", ()))
            own = {frozenset((c[i], c[(i + 1) % len(c)])) for i in range(len(c))}
            own |= {frozenset((doc["edges"][e]["a"], doc["edges"][e]["b"]))
                    for e in f.get("inner_e", ()) if e in doc["edges"]}
            mask_v = np.array([v not in cset for v in vids])
            mask_e = np.array([k not in own for k in ekeys], dtype=bool)
            inside = contains(poly, vxy[mask_v], tol).any() or (
                len(emid) and contains(poly, emid[mask_e], tol).any())
            if inside:
                del doc["faces"][fid]
                self.notices.append(
                    f"face {fid} was removed: an edge or vertex now lies inside it; "
                    "click inside the new regions to define their faces"
                )
        self._drop_dangling(doc)

    def _op_define_face(self, doc, req):
        """``x``, ``y``: define the face around the point (the seed paper's rule)."""
        from origami.pattern.faces import face_at_point

        x, y = number(req, "x"), number(req, "y")
        cp, vids, _ = self._graph_pattern(doc)
        if cp.num_edges == 0:
            raise DesignError("draw edges first: there is no face without edges")
        try:
            face = face_at_point(cp, (x, y))
        except PatternError as exc:
            raise DesignError(f"no face at ({x:g}, {y:g}): {exc.detail}") from None
        cycle = [vids[int(i)] for i in as_cycle(face)]
        key = frozenset(cycle)
        for fid, f in doc["faces"].items():
            if frozenset(f["cycle"]) == key:
                raise DesignError(f"({x:g}, {y:g}) is inside face {fid}, already defined",
                                  element=f"face {fid}")
        fid = self._add_face(doc, cycle, [x, y])
        # the smallest cycle with a fold may enclose edges without folds (a union of planar
        # faces): remember them so that the face is not taken as cut by them later
        f = doc["faces"][fid]
        poly = np.array([self._xy(doc, v) for v in f["cycle"]])
        tol = self._tol(doc)
        cset = set(f["cycle"])
        vv = [v for v in doc["vertices"] if v not in cset]
        if vv:
            ins = contains(poly, np.array([self._xy(doc, v) for v in vv]), tol)
            f["inner_v"] = [v for v, k in zip(vv, ins, strict=True) if k]
        ee = list(doc["edges"])
        mids = np.array([(self._xy(doc, doc["edges"][e]["a"]) + self._xy(doc, doc["edges"][e]["b"]))
                         / 2 for e in ee])
        ins = contains(poly, mids, tol)
        f["inner_e"] = [e for e, k in zip(ee, ins, strict=True) if k]
        for fid2, g in list(doc["faces"].items()):
            if fid2 != fid and len(g["cycle"]) and contains(
                    poly, np.array([np.mean([self._xy(doc, v) for v in g["cycle"]], axis=0)]),
                    tol)[0]:
                raise DesignError(f"the smallest cycle with a fold around ({x:g}, {y:g}) "
                                  f"encloses face {fid2}; delete that face first",
                                  element=f"face {fid2}")
        return {"id": fid, "cycle": f["cycle"]}

    def _add_face(self, doc, cycle, seed) -> int:
        if len(doc["faces"]) >= LIMITS["faces"]:
            raise DesignError(f"a design has at most {LIMITS['faces']} faces")
        poly = np.array([self._xy(doc, v) for v in cycle])
        if signed_area(poly) < 0:
            cycle = cycle[::-1]
        fid = self._new_id(doc, "f")
        doc["faces"][fid] = {"cycle": list(cycle), "seed": seed}
        return fid

    def _op_define_all_faces(self, doc, req):
        """Define every bounded face of the planar graph (replacing the defined faces)."""
        from origami.pattern.faces import planar_faces

        cp, vids, _ = self._graph_pattern(doc)
        if cp.num_edges == 0:
            raise DesignError("draw edges first: there is no face without edges")
        faces = planar_faces(cp.vertices_coords, cp.edges_vertices,
                             edges_assignment=cp.edges_assignment, source=cp.source)
        doc["faces"] = {}
        ids = [self._add_face(doc, [vids[int(i)] for i in as_cycle(f)], None) for f in faces]
        self._drop_dangling(doc)
        return {"ids": ids}

    def _op_delete_faces(self, doc, req):
        """``ids``: forget defined faces (objects resting on them go too)."""
        return self._delete_items(doc, req, "faces", "face", dangling=True)

