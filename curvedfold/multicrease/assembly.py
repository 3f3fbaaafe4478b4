"""The sheet's mesh, assembled: the primary's mesh cut along each added crease and trim, and each added crease's outer strip."""

from __future__ import annotations

from typing import Sequence

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import split

from ..broadphase import box_pairs
from ..errors import GeometryError
from ..mesh import Mesh, triangulate
from ..geometry import rigid_fit
from ._vectors import _cross2, _unit
from .design import side_letter
from .geometry import AddedGeometry


def _polygons(rings):
    """shapely polygons of rings of different lengths, as an array."""
    return np.array([shapely.Polygon(r) for r in rings], dtype=object)


def _flat_polygons(geom) -> list:
    """The polygons in a shapely geometry (collections flattened; lines and points dropped)."""
    if geom.geom_type == "Polygon":
        return [geom]
    return [p for g in getattr(geom, "geoms", []) for p in _flat_polygons(g)]


def _next(a: np.ndarray) -> np.ndarray:
    """``np.roll(a, -1, axis=0)`` without its per-call overhead (called per face)."""
    return np.concatenate([a[1:], a[:1]])


def _signed_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * _next(y) - _next(x) * y))


def _edges_on_segments(p, q, a, b, tol: float) -> np.ndarray:
    """For edges ``p -> q`` (E, 2), the first segment ``a -> b`` (S, 2) that both ends and
    the middle of the edge lie within ``tol`` of, or -1, (E,). Only the pairs whose boxes
    overlap (the segment's grown by ``tol``) are measured (:func:`curvedfold.broadphase.box_pairs`),
    never an edges-times-segments table."""
    n_e = len(p)
    seg = np.full(n_e, len(a), dtype=np.int64)
    if not n_e or not len(a):
        return np.full(n_e, -1, dtype=np.int64)
    e = b - a
    ee = np.maximum(np.einsum("ij,ij->i", e, e), 1e-300)
    mid = 0.5 * (p + q)
    lo = np.concatenate([np.minimum(p, q), np.minimum(a, b) - tol])
    hi = np.concatenate([np.maximum(p, q), np.maximum(a, b) + tol])

    def dist(x, s):
        lam = np.clip(np.einsum("kj,kj->k", x - a[s], e[s]) / ee[s], 0, 1)
        return np.linalg.norm(a[s] + lam[:, None] * e[s] - x, axis=1)

    for pairs in box_pairs(lo, hi):
        pairs = pairs[(pairs[:, 0] < n_e) & (pairs[:, 1] >= n_e)]      # an edge and a segment
        k, s = pairs[:, 0], pairs[:, 1] - n_e
        on = (dist(p[k], s) <= tol) & (dist(q[k], s) <= tol) & (dist(mid[k], s) <= tol)
        np.minimum.at(seg, k[on], s[on])
    return np.where(seg < len(a), seg, -1)


class _Assembly:
    """The sheet's mesh while creases and trims are added: vertices (2D and 3D), faces
    as vertex rings with their labels, and the crease segments that label edges."""

    def __init__(self, paper, mesh) -> None:
        self.paper = paper
        self.v2 = np.array(mesh.vertices_2d, dtype=float)
        self.v3 = np.array(mesh.vertices_3d, dtype=float)
        self.faces = [np.array(f, dtype=np.int64) for f in mesh.faces]
        self.side = list(mesh.face_side)
        self.crease = [int(c) for c in mesh.face_crease]
        self.kind = list(mesh.face_kind)
        self.plane = [tuple(int(v) for v in p) for p in mesh.face_plane]
        self.between = [bool(b) for b in mesh.face_between_rulings]
        diag = float(np.hypot(*np.subtract(paper.bounds[2:], paper.bounds[:2])))
        self.tol = 1e-7 * diag
        creases = np.isin(mesh.edge_kind, ("crease", "extension"))
        e = mesh.edges[creases]
        self.seg_a = self.v2[e[:, 0]].copy()
        self.seg_b = self.v2[e[:, 1]].copy()
        self.seg_letter = list(mesh.edge_assignment[creases])
        self.seg_kind = list(mesh.edge_kind[creases])
        self.seg_angle = list(mesh.edge_fold_angle[creases])
        self.seg_crease = [int(c) for c in mesh.edge_crease[creases]]
        self.on_edge: dict = {}
        self.paths: dict[int, np.ndarray] = {0: np.unique(e)}

    # vertices ------------------------------------------------------------------------
    def add_vertices(self, p2, p3) -> np.ndarray:
        p2, p3 = np.atleast_2d(p2), np.atleast_2d(p3)
        ids = np.arange(len(self.v2), len(self.v2) + len(p2))
        self.v2 = np.vstack([self.v2, p2])
        self.v3 = np.vstack([self.v3, p3])
        return ids

    def add_segments(self, a2, b2, letters, kinds, angles, crease: int) -> None:
        self.seg_a = np.vstack([self.seg_a, a2])
        self.seg_b = np.vstack([self.seg_b, b2])
        self.seg_letter += list(letters)
        self.seg_kind += list(kinds)
        self.seg_angle += [float(x) for x in angles]
        self.seg_crease += [crease] * len(a2)

    def faces_of(self, crease: int, side: str) -> list[int]:
        letter = side_letter(side)
        return [f for f in range(len(self.faces)) if self.crease[f] == crease and self.side[f] == letter]

    def lift(self, points2d: np.ndarray, faces: Sequence[int]) -> np.ndarray:
        """3D positions of 2D points on the given faces: barycentric in the triangle of the
        face's triangulation that holds the point."""
        polys = _polygons([self.v2[self.faces[f]] for f in faces])
        out = []
        for p in np.atleast_2d(points2d):
            d = shapely.distance(polys, shapely.points(p))
            f = faces[int(np.argmin(d))]
            if float(d.min()) > 1e3 * self.tol:
                raise GeometryError(f"the point ({p[0]:.6g}, {p[1]:.6g}) lies on no face of the"
                                    " surface", field="crease")
            out.append(self._lift_in(self.faces[f], p))
        return np.array(out)

    def _lift_in(self, ring: np.ndarray, p: np.ndarray) -> np.ndarray:
        """3D position of 2D point p in a face: barycentric in the triangle of the face's
        triangulation that holds it (the nearest one where none quite does)."""
        best = None
        for t3 in triangulate(self.v2, [ring]):
            a, b, c = self.v2[t3]
            m = np.array([b - a, c - a]).T
            if abs(np.linalg.det(m)) < 1e-18:
                continue
            w = np.linalg.solve(m, p - a)
            bary = np.array([1.0 - w.sum(), w[0], w[1]])
            if best is None or bary.min() > best[0]:
                best = (bary.min(), bary @ self.v3[t3])
        return best[1]

    def vertex_at(self, p2: np.ndarray, faces: Sequence[int]) -> int:
        """The vertex of the given faces at 2D point p2."""
        ids = np.unique(np.concatenate([self.faces[f] for f in faces]))
        d = np.linalg.norm(self.v2[ids] - p2, axis=1)
        j = int(np.argmin(d))
        if d[j] > 10 * self.tol:
            raise GeometryError("no vertex of the surface at a ruling's origin", field="crease")
        return int(ids[j])

    def split_edge(self, u: int, v: int, new: int) -> None:
        """Insert vertex ``new`` into every face side u-v (in either direction)."""
        for f, ring in enumerate(self.faces):
            n = len(ring)
            for k in range(n):
                a, b = int(ring[k]), int(ring[(k + 1) % n])
                if {a, b} == {u, v}:
                    self.faces[f] = np.insert(ring, k + 1, new)
                    break

    def split_face(self, u: int, w: int) -> None:
        """Split the face holding both u and w (not neighbours) along the chord u-w."""
        for f, ring in enumerate(self.faces):
            r = list(int(x) for x in ring)
            if u in r and w in r:
                i, j = sorted((r.index(u), r.index(w)))
                if j - i in (1, len(r) - 1):
                    return
                a, b = r[i:j + 1], r[j:] + r[:i + 1]
                self.faces[f] = np.array(a, dtype=np.int64)
                side, crease, kind, between = self.side[f], self.crease[f], self.kind[f], self.between[f]
                old = self.plane[f]
                plane = (old[0], old[1]) if old[0] in b and old[1] in b and old[2] not in a else None
                self.plane[f] = old if all(x in a for x in old) else self._plane(np.array(a))
                self.add_face(b, side, crease, kind, between, plane=plane)
                return

    def _plane(self, ring: np.ndarray) -> tuple:
        p0, p1 = int(ring[0]), int(ring[1])
        e = self.v2[p1] - self.v2[p0]
        rel = self.v2[ring] - self.v2[p0]
        return (p0, p1, int(ring[int(np.argmax(np.abs(_cross2(e[None], rel))))]))

    # cutting ---------------------------------------------------------------------------
    def _edge_point(self, u: int, v: int, q: np.ndarray) -> int:
        """The vertex at 2D point q on the edge (u, v): shared by both faces of the edge."""
        a, b = (u, v) if u < v else (v, u)
        e = self.v2[b] - self.v2[a]
        lam = float(np.clip((q - self.v2[a]) @ e / (e @ e), 0.0, 1.0))
        key = (a, b, round(lam, 9))
        hit = self.on_edge.get(key)
        if hit is None:
            hit = int(self.add_vertices(self.v2[a] + lam * e, self.v3[a] + lam * (self.v3[b] - self.v3[a]))[0])
            self.on_edge[key] = hit
        return hit

    def cut(self, path2: np.ndarray, path_ids: np.ndarray, keep_point: np.ndarray,
            faces: Sequence[int]) -> list[int]:
        """Cut ``faces`` along a path from the outline to the outline and drop what lies
        beyond it (the side away from ``keep_point``); returns the kept faces' indices."""
        d0 = _unit(path2[0] - path2[1])
        d1 = _unit(path2[-1] - path2[-2])
        far = 1e3 * self.tol
        line = LineString(np.vstack([path2[0] + far * d0, path2, path2[-1] + far * d1]))
        sheet = Polygon(self.paper.outline)
        pieces = list(split(sheet, line).geoms)
        if len(pieces) < 2:
            raise GeometryError("the curve does not divide the sheet", field="points")
        kp = Point(keep_point)
        k = int(np.argmin([p.distance(kp) for p in pieces]))
        keep = pieces[k]
        beyond = shapely.union_all([p for j, p in enumerate(pieces) if j != k])
        # a face whose rulings cross is a bow tie: clip its valid form (two triangles)
        polys = shapely.make_valid(_polygons([self.v2[self.faces[f]] for f in faces]))
        area = shapely.area(polys)
        out_area = shapely.area(shapely.intersection(polys, beyond))
        small = self.tol * self.tol * 1e2
        remove, kept, add = [], [], []
        across = np.flatnonzero((out_area > small) & (area - out_area > small))
        clipped = dict(zip(across.tolist(), shapely.intersection(polys[across], keep)))   # one GEOS call
        for k, (f, a, ob) in enumerate(zip(faces, area, out_area)):
            if ob <= small:
                kept.append(f)
                continue
            remove.append(f)
            if a - ob <= small:
                continue
            for geom in _flat_polygons(clipped[k]):
                if geom.area <= small:
                    continue
                ring = self._snap(np.asarray(geom.exterior.coords)[:-1], self.faces[f], path2, path_ids, line)
                if len(ring) >= 3:
                    add.append((f, ring))
        first_new = len(self.faces)
        for f, ring in add:
            self._add_face_like(f, ring)
        self._remove(remove)
        shift = len(remove)
        before = np.searchsorted(np.sort(np.asarray(remove, dtype=np.int64)), kept)   # removed faces before f
        return [f - int(n) for f, n in zip(kept, before)] + list(range(first_new - shift, len(self.faces)))

    def _snap(self, coords, ring, path2, path_ids, line) -> np.ndarray:
        """Vertex ids of a clipped ring: face and path vertices where the point is one, else
        a point on a face edge (shared with the neighbour) where the cut ``line`` crosses it,
        else lifted onto the face.

        A point on a face edge away from the cut line is the overlay's rounding, not a
        vertex: where the cut runs along an edge of the face within rounding (an outline
        crossing 1e-15 mm inside the outline, say) GEOS can place an intersection anywhere
        along the two nearly collinear segments, and whether it does changes with the last
        bit of the input. Such points are left out, so the mesh does not depend on them."""
        cand = np.r_[path_ids, ring]
        cand2 = self.v2[cand]
        out = []
        n = len(ring)
        for q in coords:
            d = np.linalg.norm(cand2 - q, axis=1)
            j = int(np.argmin(d))
            if d[j] <= 10 * self.tol:
                out.append(int(cand[j]))
                continue
            a2, b2 = self.v2[ring], self.v2[_next(ring)]
            e = b2 - a2
            lam = np.clip(np.einsum("ij,ij->i", q - a2, e) / np.einsum("ij,ij->i", e, e), 0, 1)
            gap = np.linalg.norm(a2 + lam[:, None] * e - q, axis=1)
            k = int(np.argmin(gap))
            if gap[k] <= 10 * self.tol:
                if line.distance(Point(q)) > 10 * self.tol:
                    continue
                out.append(self._edge_point(int(ring[k]), int(ring[(k + 1) % n]), q))
            else:
                out.append(int(self.add_vertices(q, self._lift_in(ring, q))[0]))
        ring_out = [v for k, v in enumerate(out) if v != out[k - 1]]
        return np.array(ring_out, dtype=np.int64)

    def _add_face_like(self, f: int, ring: np.ndarray) -> None:
        old = self.plane[f]
        p0, p1 = (old[0], old[1]) if old[0] in ring and old[1] in ring else (int(ring[0]), int(ring[1]))
        self.add_face(ring, self.side[f], self.crease[f], self.kind[f], self.between[f],
                      plane=(p0, p1) if abs(list(ring).index(p0) - list(ring).index(p1)) in (1, len(ring) - 1) else None)

    def add_face(self, ring, side: str, crease: int, kind: str, between: bool, plane=None) -> None:
        ring = np.asarray(ring, dtype=np.int64)
        if _signed_area(self.v2[ring]) < 0:
            ring = ring[::-1]
        if plane is None or len(plane) == 2:
            p0, p1 = plane if plane is not None else (int(ring[0]), int(ring[1]))
            e = self.v2[p1] - self.v2[p0]
            rel = self.v2[ring] - self.v2[p0]
            far = int(ring[int(np.argmax(np.abs(_cross2(e[None], rel))))])
            plane = (p0, p1, far)
        self.faces.append(ring)
        self.side.append(side)
        self.crease.append(crease)
        self.kind.append(kind)
        self.between.append(between)
        self.plane.append(tuple(int(v) for v in plane))

    def _remove(self, faces: Sequence[int]) -> None:
        gone = set(faces)
        keep = [f for f in range(len(self.faces)) if f not in gone]
        for name in ("faces", "side", "crease", "kind", "plane", "between"):
            values = getattr(self, name)
            setattr(self, name, [values[f] for f in keep])

    # the Mesh ----------------------------------------------------------------------------
    def mesh(self):
        used = np.unique(np.concatenate(self.faces))
        remap = np.full(len(self.v2), -1, dtype=np.int64)
        remap[used] = np.arange(len(used))
        rings = [remap[r] for r in self.faces]
        v2, v3 = self.v2[used], self.v3[used]
        pairs = np.concatenate([np.stack([r, _next(r)], -1) for r in rings])
        pairs = np.sort(pairs, axis=1)
        edges, count = np.unique(pairs, axis=0, return_counts=True)
        # label edges by the crease segments they lie on
        seg = _edges_on_segments(v2[edges[:, 0]], v2[edges[:, 1]], np.asarray(self.seg_a),
                                 np.asarray(self.seg_b), 10 * self.tol)
        boundary = count == 1
        n_e = len(edges)
        assignment = np.where(boundary, "B", "F").astype(object)
        kind = np.where(boundary, "outline", "ruling").astype(object)
        crease = np.full(n_e, -1, dtype=np.int64)
        angle = np.zeros(n_e)
        face_of_edge = {}
        for f, r in enumerate(rings):
            for u, v in zip(r.tolist(), _next(r).tolist()):
                face_of_edge.setdefault((min(u, v), max(u, v)), f)
        fc = np.array([self.crease[face_of_edge[(u, v)]] for u, v in edges.tolist()], dtype=np.int64)
        crease[~boundary] = fc[~boundary]
        hit = seg >= 0
        assignment[hit] = np.array(self.seg_letter, dtype=object)[seg[hit]]
        kind[hit] = np.array(self.seg_kind, dtype=object)[seg[hit]]
        angle[hit] = np.array(self.seg_angle)[seg[hit]]
        crease[hit] = np.array(self.seg_crease)[seg[hit]]
        interior = np.ones(len(v2), dtype=bool)
        interior[edges[boundary].ravel()] = False
        plane = np.array([[remap[v] for v in pl] for pl in self.plane], dtype=np.int64)
        return Mesh(
            vertices_2d=v2, vertices_3d=v3,
            face_indices=np.concatenate(rings), face_offsets=np.r_[0, np.cumsum([len(r) for r in rings])].astype(np.int64),
            face_side=np.array(self.side), face_crease=np.array(self.crease, dtype=np.int64),
            face_kind=np.array(self.kind), face_plane=plane,
            face_between_rulings=np.array(self.between, dtype=bool), edges=edges.astype(np.int64),
            edge_assignment=assignment.astype(str), edge_kind=kind.astype(str), edge_crease=crease,
            edge_fold_angle=angle, vertex_interior=interior), remap


def _add_crease(asm: _Assembly, geo: AddedGeometry, faces: list[int]) -> None:
    """Cut the inner surface along an added crease and add its outer strip: the ruled
    quads and fans (:func:`_add_ruled_faces`), the end faces (:func:`_add_end_faces`)
    and the crease's segments (:func:`_add_crease_segments`)."""
    ids = _cut_inner(asm, geo, faces)
    o = geo.outer
    z_ids = asm.add_vertices(o.end_2d, o.end_3d)
    arc = _OutlineArc(asm.paper, geo)
    _add_ruled_faces(asm, geo, ids, z_ids, arc)
    _add_end_faces(asm, geo, ids, z_ids, arc)
    _add_crease_segments(asm, geo)


def _cut_inner(asm: _Assembly, geo: AddedGeometry, faces: list[int]) -> np.ndarray:
    """Add the crease's path vertices, cut its surface along it and split the faces
    beside the inner crease's chords at the interpolated inner rulings; the path's ids."""
    ids = asm.add_vertices(geo.x2d, geo.x3d)
    asm.paths[geo.index] = ids
    inner = geo.inner
    mid = np.flatnonzero(geo.ruling >= 0)
    mid = int(mid[len(mid) // 2])
    r = int(geo.ruling[mid])
    keep_point = 0.5 * (inner.origin_2d[r] + geo.x2d[mid])
    # interpolated inner rulings (to knots and to ends between two rulings): a vertex on the
    # inner crease's chord, in every face beside that chord
    chords = []
    for path_index, lower, x2, x3 in geo.interpolated:
        u = asm.vertex_at(inner.origin_2d[lower], faces)
        v = asm.vertex_at(inner.origin_2d[lower + 1], faces)
        new = int(asm.add_vertices(x2, x3)[0])
        asm.split_edge(u, v, new)
        chords.append((new, int(ids[path_index])))
    faces = asm.faces_of(geo.crease.on, geo.crease.side)
    asm.cut(geo.x2d, ids, keep_point, faces)
    for new, target in chords:
        asm.split_face(new, target)
    return ids


class _OutlineArc:
    """Positions along the outline arc beyond an added crease, from its start to its end,
    and the paper corners on that arc."""

    def __init__(self, paper, geo: AddedGeometry) -> None:
        per = paper.perimeter
        s_par, e_par = geo.end_param
        fwd_total = (e_par - s_par) % per
        probe = float(geo.outer_param[len(geo.outer_param) // 2])
        self.forward = (probe - s_par) % per < fwd_total
        self.start, self.perimeter = s_par, per
        self.total = fwd_total if self.forward else (s_par - e_par) % per
        self.outline = paper.outline
        self.ruling_ends = self.w(geo.outer_param)            # wz: the outer rulings' ends
        self.corners = self.w(paper.cumulative[:-1])          # wc
        self.corner_on = (self.corners > 1e-9) & (self.corners < self.total - 1e-9)

    def w(self, x) -> np.ndarray:
        if self.forward:
            return (np.asarray(x) - self.start) % self.perimeter
        return (self.start - np.asarray(x)) % self.perimeter

    def corners_between(self, w_from, w_to) -> np.ndarray:
        """Corner positions strictly between two arc positions, ordered from w_from to w_to."""
        wc = self.corners
        lo, hi = min(w_from, w_to), max(w_from, w_to)
        sel = np.flatnonzero(self.corner_on & (wc > lo + 1e-9) & (wc < hi - 1e-9))
        sel = sel[np.argsort(wc[sel])]
        return sel if w_from <= w_to else sel[::-1]


def _corner_ids(asm: _Assembly, sel, src2, src3) -> list:
    """New vertices at the paper corners ``sel``, placed by the rigid map of a face's
    2D points ``src2`` to its 3D points ``src3``."""
    if len(sel) == 0:
        return []
    p2 = asm.paper.outline[sel]
    s3 = np.c_[src2, np.zeros(len(src2))]
    rot, tr = rigid_fit(s3[None], src3[None])
    p3 = np.c_[p2, np.zeros(len(p2))] @ rot[0].T + tr[0]
    return list(asm.add_vertices(p2, p3))


def _flat_ids(asm: _Assembly, geo: AddedGeometry, which: int, sel) -> list:
    """New vertices at the paper corners ``sel`` on the flat end face ``which``."""
    if len(sel) == 0:
        return []
    p2 = asm.paper.outline[sel]
    return list(asm.add_vertices(p2, geo.flat_position(which, p2)))


def _add_ruled_faces(asm: _Assembly, geo: AddedGeometry, ids, z_ids, arc: _OutlineArc) -> None:
    """One ruled quad per pair of neighbouring outer rulings (a triangle for the fan at a
    knot), with the paper corners between their ends."""
    o = geo.outer
    side = side_letter(geo.crease.side)
    y_ids = ids[o.vertex]
    wz = arc.ruling_ends
    m = len(o.length)
    for q in range(m - 1):
        if o.vertex[q] == o.vertex[q + 1]:
            ring = [y_ids[q], z_ids[q + 1]] + _corner_ids(asm, arc.corners_between(wz[q + 1], wz[q]),
                                                       np.array([o.origin_2d[q], o.end_2d[q], o.end_2d[q + 1]]),
                                                       np.array([o.origin_3d[q], o.end_3d[q], o.end_3d[q + 1]])) + [z_ids[q]]
            asm.add_face(ring, side, geo.index, "ruled", False, plane=(y_ids[q], z_ids[q], z_ids[q + 1]))
            continue
        src2 = np.array([o.origin_2d[q], o.origin_2d[q + 1], o.end_2d[q + 1], o.end_2d[q]])
        src3 = np.array([o.origin_3d[q], o.origin_3d[q + 1], o.end_3d[q + 1], o.end_3d[q]])
        ring = [y_ids[q], y_ids[q + 1], z_ids[q + 1]] + _corner_ids(
            asm, arc.corners_between(wz[q + 1], wz[q]), src2, src3) + [z_ids[q]]
        asm.add_face(ring, side, geo.index, "ruled", True, plane=(y_ids[q], y_ids[q + 1], z_ids[q]))


def _add_end_faces(asm: _Assembly, geo: AddedGeometry, ids, z_ids, arc: _OutlineArc) -> None:
    """The end faces: from the outline end to the first (last) outer ruling, flat on a
    straight extension or a flat end, ruled where the crease is cut at the outline."""
    o = geo.outer
    n = len(geo.t)
    side = side_letter(geo.crease.side)
    wz = arc.ruling_ends
    ext_start, ext_end = geo.extension_vertices
    first_v, last_v = int(o.vertex[0]), int(o.vertex[-1])
    if geo.end_kind[0] != "cut":
        copies = list(asm.add_vertices(geo.x2d[ext_start], geo.flat_position(0, geo.x2d[ext_start])))
        kind0 = "flat"
    else:
        copies = [ids[0]] + list(ids[1:first_v])
        kind0 = "ruled"
    ring = copies + [ids[first_v], z_ids[0]] + _flat_ids(asm, geo, 0, arc.corners_between(wz[0], 0.0))
    asm.add_face(ring, side, geo.index, kind0, False, plane=(ids[first_v], z_ids[0]))
    if geo.end_kind[1] != "cut":
        copies = list(asm.add_vertices(geo.x2d[ext_end], geo.flat_position(1, geo.x2d[ext_end])))
        kind1 = "flat"
    else:
        copies = list(ids[last_v + 1:n - 1]) + [ids[n - 1]]
        kind1 = "ruled"
    ring = [ids[last_v]] + copies + _flat_ids(asm, geo, 1, arc.corners_between(arc.total, wz[-1])) + [z_ids[-1]]
    asm.add_face(ring, side, geo.index, kind1, False, plane=(ids[last_v], z_ids[-1]))


def _add_crease_segments(asm: _Assembly, geo: AddedGeometry) -> None:
    """The crease's segments: fold angle 2 alpha (negative for mountains), per path segment."""
    o = geo.outer
    n = len(geo.t)
    first_v, last_v = int(o.vertex[0]), int(o.vertex[-1])
    a_path = np.empty(n)
    a_path[o.vertex] = geo.alpha       # a knot vertex takes its right limit (alpha is continuous)
    known = np.zeros(n, dtype=bool)
    known[o.vertex] = True
    idx = np.flatnonzero(known)
    a_path = np.interp(np.arange(n), idx, a_path[idx])
    angle = -np.degrees(a_path[:-1] + a_path[1:])
    letter = np.where(angle < 0, "M", np.where(angle > 0, "V", "M" if geo.assignment == "mountain" else "V"))
    seg_kind = np.array(["crease"] * (n - 1), dtype=object)
    if geo.end_kind[0] == "extension":
        seg_kind[:first_v] = "extension"
    if geo.end_kind[1] == "extension":
        seg_kind[last_v:] = "extension"
    asm.add_segments(geo.x2d[:-1], geo.x2d[1:], letter, seg_kind, angle, geo.index)


def _trim_path(paper, points: np.ndarray, field_path: str) -> np.ndarray:
    """The part of a trim polyline (extended straight at both ends) inside the sheet."""
    diag = float(np.hypot(*np.subtract(paper.bounds[2:], paper.bounds[:2])))
    d0 = _unit(points[0] - points[1])
    d1 = _unit(points[-1] - points[-2])
    line = LineString(np.vstack([points[0] + 2 * diag * d0, points, points[-1] + 2 * diag * d1]))
    inside = line.intersection(Polygon(paper.outline))
    parts = [g for g in getattr(inside, "geoms", [inside]) if g.geom_type == "LineString" and g.length > 0]
    if not parts:
        raise GeometryError("the trim does not cross the sheet", field=field_path)
    if len(parts) > 1:
        raise GeometryError("the trim leaves the sheet and enters it again", field=field_path)
    return np.asarray(parts[0].coords)
