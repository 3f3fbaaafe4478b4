"""Mesh: the crease pattern and its folded state as one polygon mesh (DESIGN.md, Mesh).

The crease path runs across the sheet from an outline point S to an outline
point E: S is where the crease enters the paper (a *cut*, 6.1.2) or the end of
its straight extension to the outline (an *extension*, figure 6-4 (b)); E
likewise. The path splits the sheet into a left and a right region; each
region is split into faces by *spokes*: the rulings of the crease vertices,
with S and E as zero-length spokes at the two ends. The face between spokes j
and j + 1 is the crease segment, the two spoke ends and the outline corners
between them (a quad, or a triangle at the ends, or a polygon around a paper
corner). Corners and crease ends take their 3D position from the rigid map
of their face (least squares over the face's other vertices), so every face
is as congruent to its 2D piece as the ruling model allows.

Faces are counter-clockwise in 2D. Ragged face lists are stored flat, as
``face_indices`` plus ``face_offsets`` (shapely's layout).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .errors import GeometryError

__all__ = ["Mesh", "build_mesh", "rigid_fit", "triangulate"]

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

    def __post_init__(self) -> None:
        for f in self.__dataclass_fields__:
            a = getattr(self, f)
            if isinstance(a, np.ndarray):
                a.setflags(write=False)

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
        """Triangulation (T, 3) of every face (ear clipping in 2D), counter-clockwise."""
        return triangulate(self.vertices_2d, self.faces)

    @cached_property
    def triangle_face(self) -> np.ndarray:
        """Face of each triangle (T,)."""
        return np.repeat(np.arange(self.n_faces), np.maximum(self.face_sizes - 2, 0))

    def with_vertices_3d(self, vertices_3d: np.ndarray) -> "Mesh":
        """The same topology and pattern with other 3D positions."""
        fields = {f: getattr(self, f) for f in self.__dataclass_fields__}
        fields["vertices_3d"] = np.asarray(vertices_3d, dtype=float)
        return Mesh(**fields)


def rigid_fit(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares rigid map ``dst ~ src @ R.T + t`` (Kabsch), no reflection.

    ``src (n, 3)``, ``dst (n, 3)`` with n >= 3 points not on one line.
    """
    cs, cd = src.mean(0), dst.mean(0)
    h = (src - cs).T @ (dst - cd)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return r, cd - cs @ r.T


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


@dataclass
class _End:
    p2d: np.ndarray
    p3d: np.ndarray
    param: float
    kind: str  # "cut" or "extension"


def _crease_end(paper, x2d, x3d, t2d, t3d, inner: int, outer: int | None, sign: float, cid: int):
    """Where the crease path meets the outline beyond sample ``inner``."""
    if outer is not None:  # the crease leaves the paper between inner and outer: cut it
        d2, d3 = x2d[outer] - x2d[inner], x3d[outer] - x3d[inner]
        t, param = paper.cast(x2d[inner], d2, t_max=1.0 + 1e-12)
        if not np.isfinite(t):
            raise GeometryError("could not cut the crease at the outline", field=f"crease[{cid}]")
        return _End(x2d[inner] + t * d2, x3d[inner] + t * d3, float(param), "cut")
    t, param = paper.cast(x2d[inner], sign * t2d[inner])
    if not np.isfinite(t):
        raise GeometryError("could not extend the crease to the outline", field=f"crease[{cid}]")
    return _End(x2d[inner] + t * sign * t2d[inner], x3d[inner] + t * sign * t3d[inner],
                float(param), "extension")


def inside_range(inside: np.ndarray, cid: int = 0) -> tuple[int, int]:
    """First and last sample of the one run of crease samples inside the paper."""
    idx = np.flatnonzero(inside)
    if idx.size == 0:
        raise GeometryError("the crease never enters the paper", field=f"crease[{cid}]")
    if np.any(np.diff(idx) > 1):
        raise GeometryError(
            "the crease leaves the paper and enters it again; only one stretch of a crease"
            " may lie on the sheet", field=f"crease[{cid}]")
    if idx.size < 2:
        raise GeometryError("fewer than 2 crease samples lie on the paper", field=f"crease[{cid}]")
    return int(idx[0]), int(idx[-1])


def build_mesh(crease, left, right, paper, *, crease_id: int = 0) -> Mesh:
    """The mesh of one (unbatched) crease with its clipped rulings on ``paper``."""
    x2d, x3d = crease.X2d, crease.X
    t2d, t3d = crease.T2d, crease.T
    a, b = inside_range(left.inside, crease_id)
    n = crease.samples
    start = _crease_end(paper, x2d, x3d, t2d, t3d, a, a - 1 if a > 0 else None, -1.0, crease_id)
    end = _crease_end(paper, x2d, x3d, t2d, t3d, b, b + 1 if b < n - 1 else None, 1.0, crease_id)
    m = b - a + 1
    n_p = m + 2
    path2d = np.concatenate([start.p2d[None], x2d[a : b + 1], end.p2d[None]])
    path3d = np.concatenate([start.p3d[None], x3d[a : b + 1], end.p3d[None]])
    alpha_path = np.r_[crease.alpha[a], crease.alpha[a : b + 1], crease.alpha[b]]

    verts2d = [path2d, left.end_2d[a : b + 1], right.end_2d[a : b + 1]]
    verts3d = [path3d, left.end_3d[a : b + 1], right.end_3d[a : b + 1]]
    n_base = n_p + 2 * m
    perimeter = paper.perimeter
    corner_param = paper.cumulative[:-1]
    corner_2d = paper.outline

    faces, side, kind, plane, between = [], [], [], [], []
    outline_vertices = [(start.param, 0), (end.param, n_p - 1)]
    corner_faces: list[tuple[int, list[int], list[int]]] = []
    next_vertex = n_base
    new2d: list[np.ndarray] = []
    for s_name, ruling, offset in (("L", left, n_p), ("R", right, n_p + m)):
        spoke_idx = np.r_[0, offset + np.arange(m), n_p - 1]
        spoke_param = np.r_[start.param, ruling.end_param[a : b + 1], end.param]
        if s_name == "L":
            w = (start.param - spoke_param) % perimeter
            wc = (start.param - corner_param) % perimeter
        else:
            w = (spoke_param - start.param) % perimeter
            wc = (corner_param - start.param) % perimeter
        w[0] = 0.0
        w[-1] = (start.param - end.param) % perimeter if s_name == "L" else (end.param - start.param) % perimeter
        for p, v in zip(spoke_param[1:-1], spoke_idx[1:-1]):
            outline_vertices.append((float(p), int(v)))
        lo, hi = w[:-1], w[1:]
        member = (wc[None, :] > lo[:, None] + _EPS) & (wc[None, :] < hi[:, None] - _EPS)
        for j in range(n_p - 1):
            qj, qj1 = spoke_idx[j], spoke_idx[j + 1]
            cs = np.flatnonzero(member[j])
            corner_ids = []
            if cs.size:
                order = np.argsort(wc[cs])
                cs = cs[order][::-1] if s_name == "L" else cs[order]
                for c in cs:
                    corner_ids.append(next_vertex)
                    new2d.append(corner_2d[c])
                    outline_vertices.append((float(corner_param[c]), next_vertex))
                    next_vertex += 1
            if s_name == "L":
                ring = [j, j + 1, qj1, *corner_ids, qj]
            else:
                ring = [j + 1, j, qj, *corner_ids, qj1]
            ring = [v for k, v in enumerate(ring) if v != ring[k - 1]]
            faces.append(ring)
            side.append(s_name)
            ext = (j == 0 and start.kind == "extension") or (j == n_p - 2 and end.kind == "extension")
            kind.append("flat" if ext else "ruled")
            plane.append((j, j + 1, qj) if j >= 1 else (j, j + 1, qj1))
            between.append(1 <= j <= n_p - 3)
            if corner_ids:
                primary = [v for v in ring if v < n_base]
                corner_faces.append((len(faces) - 1, primary, corner_ids))

    v2d = np.concatenate(verts2d + ([np.array(new2d)] if new2d else []))
    v3d = np.concatenate(verts3d + ([np.zeros((len(new2d), 3))] if new2d else []))
    for _, primary, corner_ids in corner_faces:
        src = np.c_[v2d[primary], np.zeros(len(primary))]
        r, t = rigid_fit(src, v3d[primary])
        v3d[corner_ids] = np.c_[v2d[corner_ids], np.zeros(len(corner_ids))] @ r.T + t

    # edges: crease path, rulings, outline
    assign = "M" if crease.assignment == "mountain" else "V"
    sign = -1.0 if assign == "M" else 1.0
    e_crease = np.c_[np.arange(n_p - 1), np.arange(1, n_p)]
    crease_kind = np.full(n_p - 1, "crease", dtype=object)
    if start.kind == "extension":
        crease_kind[0] = "extension"
    if end.kind == "extension":
        crease_kind[-1] = "extension"
    crease_angle = sign * np.degrees(alpha_path[:-1] + alpha_path[1:])
    e_rule = np.r_[np.c_[np.arange(1, n_p - 1), n_p + np.arange(m)],
                   np.c_[np.arange(1, n_p - 1), n_p + m + np.arange(m)]]
    outline_vertices.sort()
    ov = np.array([v for _, v in outline_vertices])
    e_out = np.c_[ov, np.roll(ov, -1)]
    e_out = e_out[np.linalg.norm(v2d[e_out[:, 0]] - v2d[e_out[:, 1]], axis=1) > 1e-12]
    edges = np.concatenate([e_crease, e_rule, e_out]).astype(np.int64)
    n_c, n_r, n_o = len(e_crease), len(e_rule), len(e_out)
    interior = np.ones(len(v2d), dtype=bool)
    interior[ov] = False

    sizes = np.array([len(f) for f in faces])
    return Mesh(
        vertices_2d=v2d,
        vertices_3d=v3d,
        face_indices=np.concatenate([np.asarray(f) for f in faces]).astype(np.int64),
        face_offsets=np.r_[0, np.cumsum(sizes)].astype(np.int64),
        face_side=np.array(side),
        face_crease=np.full(len(faces), crease_id),
        face_kind=np.array(kind),
        face_plane=np.array(plane, dtype=np.int64),
        face_between_rulings=np.array(between),
        edges=edges,
        edge_assignment=np.array([assign] * n_c + ["F"] * n_r + ["B"] * n_o),
        edge_kind=np.array(list(crease_kind) + ["ruling"] * n_r + ["outline"] * n_o),
        edge_crease=np.r_[np.full(n_c + n_r, crease_id), np.full(n_o, -1)].astype(np.int64),
        edge_fold_angle=np.r_[crease_angle, np.zeros(n_r + n_o)],
        vertex_interior=interior,
    )
