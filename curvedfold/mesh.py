"""Mesh: one model's crease pattern and folded state as a polygon mesh (DESIGN.md, Mesh).

Both coordinate sets, faces as ragged lists (``face_indices`` plus
``face_offsets``, shapely's layout), labels per face and edge. Faces are
counter-clockwise in 2D. Built by :meth:`curvedfold.strips.Strips.mesh`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


__all__ = ["Mesh", "triangulate"]

_EPS = 1e-9


@dataclass(frozen=True, eq=False)
class Mesh:
    """A polygon mesh with both coordinate sets and labels.

    Attributes
    ----------
    vertices_2d (V, 2), vertices_3d (V, 3) : float
        The crease pattern and the folded state, mm.
    face_indices (sum of face sizes,), face_offsets (F + 1,) : int
        Face ``f`` is ``face_indices[face_offsets[f]:face_offsets[f + 1]]``.
    face_side (F,) : "L" or "R";  face_crease (F,) : int;  face_kind (F,) : "ruled" or "flat"
    face_plane (F, 3) : int
        Three vertices of each face that define its plane for the flatness
        measure (6.20): the crease edge and one ruling end.
    face_between_rulings (F,) : bool
        The face lies between two rulings (the faces of 6.3.1 (b)).
    edges (E, 2) : int
    edge_assignment (E,) : "M", "V", "F" (ruling) or "B" (outline)
    edge_kind (E,) : "crease", "extension", "ruling" or "outline"
    edge_crease (E,) : int, -1 for outline edges
    edge_fold_angle (E,) : float, degrees; 2 alpha, negative for mountains
    vertex_interior (V,) : bool, not on the outline
    shared : dict or None
        Vertices shared by pieces that do not meet in the folded state (the welded boundary
        creases of a rotational design, :func:`curvedfold.hygiene.weld`): vertex -> (k, 3)
        positions on the k pieces; ``vertices_3d`` holds their mean.
    """

    vertices_2d: np.ndarray
    vertices_3d: np.ndarray
    face_indices: np.ndarray
    face_offsets: np.ndarray
    face_side: np.ndarray
    face_crease: np.ndarray
    face_kind: np.ndarray
    face_plane: np.ndarray
    face_between_rulings: np.ndarray
    edges: np.ndarray
    edge_assignment: np.ndarray
    edge_kind: np.ndarray
    edge_crease: np.ndarray
    edge_fold_angle: np.ndarray
    vertex_interior: np.ndarray
    shared: dict | None = None

    def __post_init__(self) -> None:
        for f in self.__dataclass_fields__:
            a = getattr(self, f)
            if isinstance(a, np.ndarray):
                a.setflags(write=False)

    def without_short_outline_edges(self, tol: float) -> Mesh:
        """This mesh with the two ends of every outline edge shorter than ``tol`` (mm, in 2D)
        made one vertex: a corner of the paper's polygon that a ruling end almost meets
        (the corner goes), or ruling ends that bunch on the outline (a quad between them
        becomes a triangle). The pattern and the folded state move by less than ``tol``
        (the mesh is isometric). Readers that rebuild faces from edges and angles (the
        FOLD library) cannot order edges a fraction of a micrometre long."""
        e = self.edges
        n_v = len(self.vertices_2d)
        outline = self.edge_kind == "outline"
        length = np.linalg.norm(self.vertices_2d[e[:, 0]] - self.vertices_2d[e[:, 1]], axis=1)
        short = np.flatnonzero(outline & (length < tol))
        if not len(short):
            return self
        corner = np.bincount(e.ravel(), minlength=n_v) == np.bincount(e[outline].ravel(), minlength=n_v)
        target = np.arange(n_v)
        touched = np.zeros(n_v, dtype=bool)
        for k in short[np.argsort(length[short])]:
            a, b = e[k]
            if touched[a] or touched[b]:
                continue
            gone, kept = (a, b) if corner[a] and not corner[b] else (b, a)
            target[gone] = kept
            touched[a] = touched[b] = True
        keep = target == np.arange(n_v)
        remap = (np.cumsum(keep) - 1)[target]
        rings, sizes = [], []
        for ring in self.faces:
            r = remap[ring]
            r = r[r != np.roll(r, 1)]
            rings.append(r)
            sizes.append(len(r))
        edges = remap[e]
        ok = edges[:, 0] != edges[:, 1]
        _, first = np.unique(np.sort(edges, axis=1), axis=0, return_index=True)
        unique = np.zeros(len(e), dtype=bool)
        unique[first] = True
        keep_edge = ok & unique
        from dataclasses import replace

        return replace(
            self, vertices_2d=self.vertices_2d[keep], vertices_3d=self.vertices_3d[keep],
            face_indices=np.concatenate(rings).astype(np.int64),
            face_offsets=np.r_[0, np.cumsum(sizes)].astype(np.int64),
            face_plane=remap[self.face_plane], edges=edges[keep_edge],
            edge_assignment=self.edge_assignment[keep_edge], edge_kind=self.edge_kind[keep_edge],
            edge_crease=self.edge_crease[keep_edge], edge_fold_angle=self.edge_fold_angle[keep_edge],
            vertex_interior=self.vertex_interior[keep])

    @property
    def n_faces(self) -> int:
        return len(self.face_offsets) - 1

    @cached_property
    def faces(self) -> list[np.ndarray]:
        """Faces as a list of vertex index arrays."""
        o = self.face_offsets
        return [self.face_indices[o[f] : o[f + 1]] for f in range(self.n_faces)]

    @cached_property
    def face_sizes(self) -> np.ndarray:
        return np.diff(self.face_offsets)

    @cached_property
    def triangles(self) -> np.ndarray:
        """Triangulation (T, 3) of every face, counter-clockwise, in face order.

        Quads are split along the diagonal that keeps both triangles
        counter-clockwise in 2D; larger polygons by ear clipping.
        """
        sizes = self.face_sizes
        out = np.zeros((int(np.maximum(sizes - 2, 0).sum()), 3), dtype=np.int64)
        start = np.r_[0, np.cumsum(np.maximum(sizes - 2, 0))[:-1]]
        o = self.face_offsets
        tri = sizes == 3
        out[start[tri]] = self.face_indices[o[:-1][tri, None] + np.arange(3)]
        quad = np.flatnonzero(sizes == 4)
        if quad.size:
            q = self.face_indices[o[:-1][quad, None] + np.arange(4)]
            p = self.vertices_2d[q]

            def area(i, j, k):
                a, b = p[:, j] - p[:, i], p[:, k] - p[:, i]
                return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]

            use13 = (area(0, 1, 2) <= 0) | (area(0, 2, 3) <= 0)
            first = np.where(use13[:, None], q[:, [0, 1, 3]], q[:, [0, 1, 2]])
            second = np.where(use13[:, None], q[:, [1, 2, 3]], q[:, [0, 2, 3]])
            out[start[quad]] = first
            out[start[quad] + 1] = second
        big = np.flatnonzero(sizes > 4)
        for f in big:
            t = triangulate(self.vertices_2d, [self.face_indices[o[f] : o[f + 1]]])
            out[start[f] : start[f] + len(t)] = t
        return out

    @cached_property
    def triangle_face(self) -> np.ndarray:
        """Face of each triangle (T,)."""
        return np.repeat(np.arange(self.n_faces), np.maximum(self.face_sizes - 2, 0))

    def with_vertices_3d(self, vertices_3d: np.ndarray) -> "Mesh":
        """The same topology and pattern with other 3D positions."""
        return self.with_arrays(vertices_3d=np.asarray(vertices_3d, dtype=float))

    def with_arrays(self, **arrays) -> "Mesh":
        """The same topology with some arrays (coordinates, fold angles) replaced."""
        fields = {f: getattr(self, f) for f in self.__dataclass_fields__}
        fields.update(arrays)
        return Mesh(**fields)


def _cross2(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def triangulate(points_2d: np.ndarray, faces: list[np.ndarray]) -> np.ndarray:
    """Ear-clipping triangulation of counter-clockwise simple polygons."""
    out: list[tuple[int, int, int]] = []
    for face in faces:
        idx = list(int(v) for v in face)
        if len(idx) == 3:
            out.append(tuple(idx))
            continue
        guard = 0
        while len(idx) > 3 and guard < 4 * len(face):
            guard += 1
            n = len(idx)
            for k in range(n):
                i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % n]
                p0, p1, p2 = points_2d[i0], points_2d[i1], points_2d[i2]
                if _cross2(p1 - p0, p2 - p1) <= 0:
                    continue
                others = [points_2d[j] for j in idx if j not in (i0, i1, i2)]
                if any(_inside_triangle(q, p0, p1, p2) for q in others):
                    continue
                out.append((i0, i1, i2))
                del idx[k]
                break
            else:  # degenerate polygon: fall back to a fan
                break
        for k in range(1, len(idx) - 1):
            out.append((idx[0], idx[k], idx[k + 1]))
    return np.array(out, dtype=np.int64).reshape(-1, 3)


def _inside_triangle(q, a, b, c) -> bool:
    return _cross2(b - a, q - a) > 0 and _cross2(c - b, q - b) > 0 and _cross2(a - c, q - c) > 0
