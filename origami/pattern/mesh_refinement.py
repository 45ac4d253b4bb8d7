"""Refined triangulations of planar faces for simulation meshes (``max_area``, ``min_angle``).

:func:`refine_faces` meshes every face of a pattern: with ``split_edges`` long edges are
first subdivided, which is what gives well-shaped triangles along them (without it the
original edges stay whole, so small triangles next to a long side are slivers); then each
face gets Steiner points on a triangular lattice inside it (kept away from its sides),
Delaunay triangulated and checked to keep every side (else inserted one by one into the
constrained triangulation, ``_Refiner``, with Lawson flips); then circumcentres of
triangles still too large or too sharp (centroids when a circumcentre falls outside the face
or encroaches on a side).  :func:`triangle_stats` gives the area and smallest angle the
criteria use.  The pattern itself is assembled by :func:`origami.pattern.mesh.triangulate`.
"""

from __future__ import annotations

import math

import numpy as np

from origami.errors import PatternError
from origami.pattern.face_triangulation import (
    cdt_polygon,
    check_planar_polygon,
    cross2,
    face_frames,
)
from origami.pattern.int_arrays import unique_ints
from origami.tolerances import DEGENERACY_RTOL, GEOMETRY_RTOL

__all__ = ["refine_faces", "triangle_stats"]


# -- incremental constrained Delaunay insertion (refinement) ---------------------------
class _Refiner:
    """A constrained Delaunay triangulation of one planar face that accepts new points.

    Points are inserted by splitting the triangle (or unconstrained edge) that contains
    them and restoring the Delaunay property with Lawson flips of unconstrained edges;
    constrained edges (the face's sides) are never flipped or split.
    """

    def __init__(self, pts: np.ndarray, tris: np.ndarray, constrained: set):
        cap = max(16, 4 * len(pts))
        self.p = np.zeros((cap, 2))
        self.np = len(pts)
        self.p[: self.np] = pts
        self.t = np.zeros((max(16, 4 * len(tris)), 3), dtype=np.int64)
        self.alive = np.zeros(len(self.t), dtype=bool)
        self.nt = 0
        self.he: dict[tuple[int, int], int] = {}
        self.cons = constrained
        for tr in np.asarray(tris, dtype=np.int64):
            self._add(int(tr[0]), int(tr[1]), int(tr[2]))

    def _add(self, a: int, b: int, c: int) -> int:
        if self.nt == len(self.t):
            self.t = np.vstack([self.t, np.zeros_like(self.t)])
            self.alive = np.concatenate([self.alive, np.zeros(len(self.alive), dtype=bool)])
        k = self.nt
        self.nt += 1
        self.t[k] = (a, b, c)
        self.alive[k] = True
        self.he[(a, b)] = k
        self.he[(b, c)] = k
        self.he[(c, a)] = k
        return k

    def _remove(self, k: int) -> None:
        a, b, c = (int(v) for v in self.t[k])
        for key in ((a, b), (b, c), (c, a)):
            if self.he.get(key) == k:
                del self.he[key]
        self.alive[k] = False

    def _point(self, q) -> int:
        if self.np == len(self.p):
            self.p = np.vstack([self.p, np.zeros_like(self.p)])
        self.p[self.np] = q
        self.np += 1
        return self.np - 1

    def _orient(self, a: int, b: int, q) -> float:
        pa, pb = self.p[a], self.p[b]
        return (pb[0] - pa[0]) * (q[1] - pa[1]) - (pb[1] - pa[1]) * (q[0] - pa[0])

    def _incircle(self, a: int, b: int, c: int, d: int) -> bool:
        m = self.p[[a, b, c]] - self.p[d]
        w = np.einsum("ij,ij->i", m, m)
        det = (m[0, 0] * (m[1, 1] * w[2] - w[1] * m[2, 1])
               - m[0, 1] * (m[1, 0] * w[2] - w[1] * m[2, 0])
               + w[0] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]))
        scale = float(np.abs(m).max()) ** 4
        return det > DEGENERACY_RTOL * scale

    def _legalize(self, edges) -> None:
        stack = list(edges)
        while stack:
            a, b = stack.pop()
            if frozenset((a, b)) in self.cons:
                continue
            k1, k2 = self.he.get((a, b)), self.he.get((b, a))
            if k1 is None or k2 is None:
                continue
            c = next(int(v) for v in self.t[k1] if v != a and v != b)
            d = next(int(v) for v in self.t[k2] if v != a and v != b)
            if not self._incircle(a, b, c, d):
                continue
            # flip a-b to c-d (the quad a d b c is convex when d is in the circle of abc)
            if self._orient(d, c, self.p[a]) <= 0 or self._orient(c, d, self.p[b]) <= 0:
                continue
            self._remove(k1)
            self._remove(k2)
            self._add(d, c, a)
            self._add(c, d, b)
            stack += [(a, d), (d, b), (b, c), (c, a)]

    def locate(self, q, hint: int | None = None) -> int:
        """Index of a live triangle containing q (-1 if none): walk from hint, else scan."""
        k = hint if hint is not None and hint < self.nt and self.alive[hint] else None
        steps = 0
        while k is not None and steps < 4 * self.nt + 8:
            steps += 1
            a, b, c = (int(v) for v in self.t[k])
            moved = False
            for u, w in ((a, b), (b, c), (c, a)):
                if self._orient(u, w, q) < 0:
                    nk = self.he.get((w, u))
                    k = nk
                    moved = True
                    break
            if not moved:
                return k
        idx = np.flatnonzero(self.alive[: self.nt])
        t = self.t[idx]
        pa, pb, pc = self.p[t[:, 0]], self.p[t[:, 1]], self.p[t[:, 2]]
        area = cross2(pb - pa, pc - pa)
        eps = DEGENERACY_RTOL * np.abs(area)
        ok = ((cross2(pb - pa, q - pa) >= -eps) & (cross2(pc - pb, q - pb) >= -eps)
              & (cross2(pa - pc, q - pc) >= -eps))
        hits = np.flatnonzero(ok)
        return int(idx[hits[0]]) if len(hits) else -1

    def insert(self, q, hint: int | None = None, min_dist: float = 0.0) -> bool:
        """Insert point q; False when it is outside, on a constrained edge or too close."""
        q = np.asarray(q, dtype=float)
        k = self.locate(q, hint)
        if k < 0:
            return False
        a, b, c = (int(v) for v in self.t[k])
        if min(np.hypot(*(self.p[[a, b, c]] - q).T)) <= max(min_dist, 0.0):
            return False
        area = self._orient(a, b, self.p[c])
        near = [(u, w, o) for u, w, o in ((a, b, c), (b, c, a), (c, a, b))
                if self._orient(u, w, q) <= GEOMETRY_RTOL * area]
        if near:
            u, w, o = near[0]
            if frozenset((u, w)) in self.cons:
                return False
            k2 = self.he.get((w, u))
            n = self._point(q)
            self._remove(k)
            self._add(u, n, o)
            self._add(n, w, o)
            out = [(w, o), (o, u)]
            if k2 is not None:
                d = next(int(v) for v in self.t[k2] if v != u and v != w)
                self._remove(k2)
                self._add(w, n, d)
                self._add(n, u, d)
                out += [(u, d), (d, w)]
            self._legalize(out)
            return True
        n = self._point(q)
        self._remove(k)
        self._add(a, b, n)
        self._add(b, c, n)
        self._add(c, a, n)
        self._legalize([(a, b), (b, c), (c, a)])
        return True

    def points(self) -> np.ndarray:
        return self.p[: self.np].copy()

    def triangles(self) -> np.ndarray:
        return self.t[: self.nt][self.alive[: self.nt]].copy()


def triangle_stats(p: np.ndarray, t: np.ndarray):
    """Area, smallest angle (degrees) and sorted side lengths of triangles.

    ``p`` (V, 2) or (V, 3) float, ``t`` (T, 3) int.  Returns ``(area (T,), min_angle (T,),
    sides (T, 3))``.

    Examples
    --------
    >>> a, ang, ls = triangle_stats(np.array([[0., 0], [1, 0], [0, 1]]), np.array([[0, 1, 2]]))
    >>> float(a[0]), round(float(ang[0]), 9)
    (0.5, 45.0)
    """
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    la = np.linalg.norm(b - c, axis=-1)
    lb = np.linalg.norm(c - a, axis=-1)
    lc = np.linalg.norm(a - b, axis=-1)
    area = 0.5 * np.abs(cross2(b - a, c - a)) if p.shape[1] == 2 else 0.5 * np.linalg.norm(
        np.cross(b - a, c - a), axis=-1)
    # smallest angle is opposite the shortest side: sin(A) = 2 area / (b c)
    ls = np.sort(np.column_stack([la, lb, lc]), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.clip(2 * area / (ls[:, 1] * ls[:, 2]), 0.0, 1.0)
    min_angle = np.degrees(np.arcsin(s))
    return area, min_angle, ls


def _circumcentres(p: np.ndarray, t: np.ndarray) -> np.ndarray:
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    ab, ac = b - a, c - a
    d = 2 * cross2(ab, ac)
    ab2, ac2 = np.einsum("ij,ij->i", ab, ab), np.einsum("ij,ij->i", ac, ac)
    ux = (ac[:, 1] * ab2 - ab[:, 1] * ac2) / d
    uy = (ab[:, 0] * ac2 - ac[:, 0] * ab2) / d
    return a + np.column_stack([ux, uy])


#: Refinement geometry: lattice spacing (times the equilateral side of max_area), the
#: gap kept between lattice points and face sides, and the split length of sides (both
#: times the lattice spacing).
_LATTICE, _EDGE_GAP, _SPLIT = 0.95, 0.6, 0.8


def _lattice(bounds, h: float) -> np.ndarray:
    """A triangular lattice of spacing h covering the box ``bounds``."""
    x0, y0, x1, y1 = bounds
    dy = h * math.sqrt(3) / 2
    ny = int(math.floor((y1 - y0) / dy)) + 2
    nx = int(math.floor((x1 - x0) / h)) + 2
    j, i = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    x = x0 + (i + 0.5 * (j % 2)) * h
    y = y0 + j * dy
    return np.column_stack([x.reshape(-1), y.reshape(-1)])


def _mesh_face(p2: np.ndarray, h: float, max_area, min_angle, max_points: int, cp, k: int,
               tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Refined triangulation of one face polygon ``p2`` (its vertices come first)."""
    import shapely
    from scipy.spatial import Delaunay

    n = len(p2)
    poly = shapely.Polygon(p2)
    ring = shapely.LinearRing(p2)
    interior = np.zeros((0, 2))
    if math.isfinite(h) and h > 0:
        x0, y0, x1, y1 = poly.bounds
        # size of the lattice estimated before allocating it (max_area 1e-12 on a metre-size
        # sheet would otherwise ask for tens of GB)
        est = ((x1 - x0) / h + 2.0) * ((y1 - y0) / (h * math.sqrt(3) / 2) + 2.0)
        if not est <= 4 * max_points:
            raise PatternError(f"refinement would add about {est:.3g} points (max_points="
                               f"{max_points}); raise max_area or max_points",
                               source=cp.source, element=f"face {k}")
        pts = _lattice(poly.bounds, h)
        if len(pts) > 4 * max_points:
            raise PatternError(f"refinement would add about {len(pts)} points (max_points="
                               f"{max_points}); raise max_area or max_points",
                               source=cp.source, element=f"face {k}")
        inside = shapely.contains_xy(poly, pts[:, 0], pts[:, 1])
        pts = pts[inside]
        far = shapely.distance(ring, shapely.points(pts)) >= _EDGE_GAP * h
        interior = pts[far][:max_points]
    allp = np.vstack([p2, interior])
    sides = {frozenset((i, (i + 1) % n)) for i in range(n)}
    t = None
    if len(interior):
        try:
            simp = Delaunay(allp).simplices.astype(np.int64)
        except Exception:  # noqa: BLE001 - Qhull failures fall back to insertion below
            simp = None
        if simp is not None:
            ar = cross2(allp[simp[:, 1]] - allp[simp[:, 0]], allp[simp[:, 2]] - allp[simp[:, 0]])
            simp[ar < 0] = simp[ar < 0][:, [0, 2, 1]]
            ar = np.abs(ar) / 2
            cen = allp[simp].mean(axis=1)
            keep = (ar > 1e-14 * poly.area) & shapely.contains_xy(poly, cen[:, 0], cen[:, 1])
            cand = simp[keep]
            edges = {frozenset((int(a), int(b))) for tr in cand.tolist()
                     for a, b in ((tr[0], tr[1]), (tr[1], tr[2]), (tr[2], tr[0]))}
            if sides <= edges and abs(ar[keep].sum() - poly.area) <= 1e-9 * poly.area:
                t = cand
    r = None
    if t is None:
        base = cdt_polygon(p2, cp.source, k, tol)
        r = _Refiner(p2, base, sides)
        for q in interior:
            r.insert(q)
        allp, t = r.points(), r.triangles()
    if max_area is None and min_angle is None:
        return allp, t
    # Ruppert-style improvement: circumcentres of bad triangles (centroids for the area
    # criterion when a circumcentre is outside the face or encroaches on a face side)
    if r is None:
        r = _Refiner(allp, t, sides)
    seg_a, seg_b = p2, np.roll(p2, -1, axis=0)
    mid, rad = (seg_a + seg_b) / 2, np.linalg.norm(seg_b - seg_a, axis=1) / 2
    # corners sharper than min_angle cannot be fixed without splitting their sides
    added, skipped = 0, set()
    budget = min(max_points, 4 * len(allp) + 100)
    for _ in range(64):
        live = np.flatnonzero(r.alive[: r.nt])
        p, t = r.points(), r.t[live]
        area, ang, _ = triangle_stats(p, t)
        too_big = (area > max_area * (1 + DEGENERACY_RTOL) if max_area is not None
                   else np.zeros(len(t), bool))
        too_sharp = ang < min_angle if min_angle is not None else np.zeros(len(t), bool)
        bad = np.flatnonzero(too_big | too_sharp)
        bad = [b for b in bad[np.argsort(ang[bad])] if tuple(sorted(t[b])) not in skipped]
        if not bad or added >= budget:
            break
        cc = _circumcentres(p, t[bad])
        progress = False
        for j, b in enumerate(bad):
            if not r.alive[live[b]]:
                continue  # destroyed by an earlier insertion of this round
            tri_key = tuple(sorted(t[b]))
            c = cc[j]
            ok = bool(shapely.contains_xy(poly, c[0], c[1])) and not (
                np.hypot(*(mid - c).T) < rad * (1 - GEOMETRY_RTOL)).any()
            if not ok:
                if too_big[b]:
                    c = p[t[b]].mean(axis=0)
                else:
                    skipped.add(tri_key)
                    continue
            shortest = float(triangle_stats(p, t[b:b + 1])[2][0, 0])
            if r.insert(c, hint=int(live[b]), min_dist=1e-3 * shortest):
                added += 1
                progress = True
            else:
                skipped.add(tri_key)
            if added >= budget:
                break
        if not progress:
            break
    return r.points(), r.triangles()


def refine_faces(cp, normals, max_area, min_angle, split_edges, tol, max_points):
    """Refined triangles of every face of ``cp``, as the arrays of the triangulated pattern.

    Parameters
    ----------
    cp : CreasePattern
        With planar faces; ``normals`` (F, 3) float their nonzero normals.
    max_area, min_angle, split_edges, max_points
        As in :func:`origami.pattern.mesh.triangulate`; ``tol`` its length tolerance.

    Returns
    -------
    tuple
        ``(coords (V', 3), edges (E', 2), assignment (E',), fold_angle (E',),
        triangles (T, 3), parent (T,), side_keys, edges_parent)``: the base edges (original
        ones first, then the pieces of split edges), the sorted keys of every face side and,
        with ``split_edges``, the original edge of every base edge (else ``None``); what
        ``triangulate`` assembles into a pattern.
    """
    x = cp.vertices_coords
    faces = cp.faces_vertices
    e = cp.edges_vertices
    ne = len(e)
    u, v, n = face_frames(x, faces, normals)
    side_len = [np.linalg.norm(x[list(f)] - x[list((*f[1:], f[0]))], axis=1) for f in faces]
    if max_area is not None:
        h_face = np.full(len(faces), _LATTICE * math.sqrt(4 * float(max_area) / math.sqrt(3)))
    else:
        h_face = np.array([float(s.mean()) for s in side_len])
    ekey = {(int(min(a, b)), int(max(a, b))): k for k, (a, b) in enumerate(e.tolist())}
    chains = {k: [int(a), int(b)] for k, (a, b) in enumerate(e.tolist())}
    coords = [x]
    nxt = len(x)
    base_e = [list(map(int, r)) for r in e.tolist()]
    base_a = list(cp.edges_assignment)
    base_f = list(cp.edges_foldAngle)
    edges_parent = list(range(ne))
    if split_edges:
        h_edge = np.full(ne, np.inf)
        for k, f in enumerate(faces):
            for a, b in zip(f, (*f[1:], f[0]), strict=True):
                idx = ekey.get((min(a, b), max(a, b)))
                if idx is not None:
                    h_edge[idx] = min(h_edge[idx], _SPLIT * h_face[k])
        length = np.linalg.norm(x[e[:, 1]] - x[e[:, 0]], axis=1)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            nsegf = np.where(np.isfinite(h_edge), np.ceil(length / h_edge - 1e-9), 1.0)
        total = float(np.sum(nsegf - 1.0))
        if not total <= max_points:
            raise PatternError(f"splitting the edges would add about {total:.3g} points "
                               f"(max_points={max_points}); raise max_area or max_points",
                               source=cp.source)
        nseg = nsegf.astype(int)
        for idx in np.flatnonzero(nseg > 1):
            a, b = (int(q) for q in e[idx])
            m = int(nseg[idx])
            t = np.arange(1, m)[:, None] / m
            coords.append(x[a] + t * (x[b] - x[a]))
            ids = list(range(nxt, nxt + m - 1))
            nxt += m - 1
            chain = [a, *ids, b]
            chains[idx] = chain
            base_e[idx] = [chain[0], chain[1]]
            for j in range(1, m):
                base_e.append([chain[j], chain[j + 1]])
                base_a.append(cp.edges_assignment[idx])
                base_f.append(cp.edges_foldAngle[idx])
                edges_parent.append(int(idx))
    out_t, out_p = [], []
    side_keys = []
    allx = np.vstack(coords)
    for k, f in enumerate(faces):
        gf = []
        for a, b in zip(f, (*f[1:], f[0]), strict=True):
            idx = ekey.get((min(a, b), max(a, b)))
            ch = [a, b] if idx is None else chains[idx]
            if ch[0] != a:
                ch = ch[::-1]
            gf += ch[:-1]
        gf = np.array(gf, dtype=np.int64)
        rel = allx[gf] - x[f[0]]
        check_planar_polygon(cp.source, cp.scale, k, rel, n[k], tol)
        p2 = np.column_stack([rel @ u[k], rel @ v[k]])
        pts, tl = _mesh_face(p2, float(h_face[k]), max_area, min_angle, max_points, cp, k, tol)
        extra = pts[len(gf):]
        if len(extra):
            coords.append(x[f[0]] + extra[:, :1] * u[k] + extra[:, 1:2] * v[k])
        glob = np.concatenate([gf, np.arange(nxt, nxt + len(extra))])
        nxt += len(extra)
        out_t.append(glob[tl])
        out_p.append(np.full(len(tl), k))
        side_keys.append(np.sort(np.column_stack([gf, np.roll(gf, -1)]), axis=1))
    allx = np.vstack(coords)
    sk = np.vstack(side_keys)
    return (allx, np.array(base_e, dtype=np.int64).reshape(-1, 2),
            np.array(base_a, dtype="<U1"), np.array(base_f, dtype=float),
            np.vstack(out_t), np.concatenate(out_p), unique_ints(sk[:, 0] * len(allx) + sk[:, 1]),
            edges_parent if split_edges else None)
