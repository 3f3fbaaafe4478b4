"""Strips: the two quad strips of one crease as fixed-slot arrays, batched.

The crease path runs across the sheet from an outline point S to an outline
point E. S is where the crease enters the paper (a *cut*, 6.1.2: a point on
the chord between the last sample outside and the first inside) or the end of
its straight extension along the end tangent (an *extension*, figure 6-4 (b));
E likewise. The path splits the sheet into a left and a right region, and
the rulings ("spokes") split each region into faces. Corners of the paper sit
in the face whose two spokes bracket them along the outline and take their 3D
position from that face's rigid map (least squares over its four vertices).

Every batch member uses the same *slots*, so the topology arrays are shared
and everything is vectorised over the leading axes (frames of a motion,
members of a sweep). With ``N`` samples there are ``N + 2`` path slots: slot
``p`` holds sample ``p - 1``; S is written into the slot just before the first
sample inside (``a``) and E into the one just after the last (``b``):

* vertex slots: path ``0 .. N+1``, left ends ``N+2 .. 2N+3``, right ends
  ``2N+4 .. 3N+5`` (an end slot holding S or E repeats it: a zero-length
  spoke), then the paper's corners;
* face slot ``f`` of a side lies between path slots ``f`` and ``f + 1`` and is
  active for ``a <= f <= b + 1``: left ``[P_f, P_f+1, QL_f+1, QL_f]``, right
  ``[P_f+1, P_f, QR_f, QR_f+1]`` (counter-clockwise in 2D), the two end faces
  degenerating to triangles through the repeated S or E.

Ruling crossings are read off the order of the spoke ends along the outline:
the region of a side is a topological disc bounded by the crease path and its
arc of the outline, each ruling is a chord of it, and two straight chords
cross exactly when their end points interleave. So the crossing pairs are
the inversions of the outline parameter along the crease, plus any ruling
whose end lies on the other side's arc (it crossed the crease).

:meth:`Strips.mesh` compacts one member into a :class:`~curvedfold.mesh.Mesh`
for export: unused slots dropped, corners inserted into their faces, edges
and labels made.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .errors import GeometryError
from .geometry import as_shape
from .geometry import rigid_fit as rigid_fit_batch
from .mesh import Mesh

__all__ = ["Strips", "build_strips", "rigid_fit_batch"]

_EPS = 1e-9


def _rows(idx: np.ndarray) -> tuple:
    """Index tuple selecting, for every batch member, its own ``idx`` along the next axis."""
    idx = np.asarray(idx)
    if idx.ndim == 0:
        return (idx,)
    return tuple(np.indices(idx.shape, sparse=True)) + (idx,)


def _take(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``a[..., idx, :]`` with an index per batch member, idx (...)."""
    return a[_rows(idx)]


def inside_range(inside: np.ndarray, cid: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """First and last sample ``a, b (...)`` of the one run of samples inside the paper."""
    n = inside.shape[-1]
    count = inside.sum(-1)
    a = np.argmax(inside, axis=-1)
    b = n - 1 - np.argmax(inside[..., ::-1], axis=-1)
    field = f"crease[{cid}]"
    if (count == 0).any():
        raise GeometryError("the crease never enters the paper", field=field)
    if (count != b - a + 1).any():
        raise GeometryError("the crease leaves the paper and enters it again; only one stretch"
                            " of a crease may lie on the sheet", field=field)
    if (count < 2).any():
        raise GeometryError("fewer than 2 crease samples lie on the paper", field=field)
    return a, b


@dataclass(frozen=True, eq=False)
class Strips:
    """Fixed-slot quad strips of one crease on a sheet, with leading batch axes.

    Attributes
    ----------
    x2d (..., V, 2), x3d (..., V, 3) : vertex slots (see the module docstring)
    a, b (...) : first and last sample on the paper
    start_cut, end_cut (...) : bool; the crease is cut at the outline there
        (False: extended straight to it)
    spoke_w (..., 2, N+2) : position of each spoke end along its side's arc
    corner_side (..., C) : 0 left, 1 right, -1 unused (on a spoke end)
    corner_face (..., C) : face slot holding the corner
    corner_w (..., C) : position along the side's arc (orders corners in a face)
    alpha (..., N) : folding angle of the samples, rad
    crossing (..., 2, N+2, N+2) : bool, spoke p crosses spoke q (p < q)
    stray (...) : int, rulings that cross the crease path (their end lies on the
        other side's arc of the outline)
    removed (..., N+2) : bool, rulings eliminated by rectification (thesis figure 7-3):
        the faces on both sides of them are one
    """

    samples: int
    x2d: np.ndarray
    x3d: np.ndarray
    a: np.ndarray
    b: np.ndarray
    start_cut: np.ndarray
    end_cut: np.ndarray
    spoke_w: np.ndarray
    corner_side: np.ndarray
    corner_face: np.ndarray
    corner_w: np.ndarray
    alpha: np.ndarray
    crossing: np.ndarray
    stray: np.ndarray
    removed: np.ndarray
    outline_param: np.ndarray
    assignment: str = "mountain"
    crease_id: int = 0
    #: members whose ``crossing`` can hold a pair (None: any); the others are all False
    tangled: np.ndarray | None = None

    # -- slot numbering ---------------------------------------------------------------
    @property
    def n_path(self) -> int:
        return self.samples + 2

    def left(self, p):
        return self.n_path + np.asarray(p)

    def right(self, p):
        return 2 * self.n_path + np.asarray(p)

    def corner(self, c):
        return 3 * self.n_path + np.asarray(c)

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return self.a.shape

    @cached_property
    def face_slots(self) -> np.ndarray:
        """Vertex slots of the quad faces, (2, N+1, 4): [side, f, corner]."""
        f = np.arange(self.samples + 1)
        left = np.stack([f, f + 1, self.left(f + 1), self.left(f)], -1)
        right = np.stack([f + 1, f, self.right(f), self.right(f + 1)], -1)
        return np.stack([left, right])

    @cached_property
    def face_active(self) -> np.ndarray:
        """(..., N+1): face slot f is part of the mesh (the same on both sides)."""
        f = np.arange(self.samples + 1)
        return (f >= self.a[..., None]) & (f <= self.b[..., None] + 1)

    @cached_property
    def rings(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The faces of every member as padded rings: ``table (..., 2, N+1, 4+C)`` of vertex
        slots (counter-clockwise in 2D: the quad's first three corners, the paper corners
        the face holds in their order along the outline, its fourth corner), ``plane
        (..., 2, N+1, 3)`` (the face's crease edge and one spoke end, for (6.20)) and
        ``keep`` (same shape as ``table``): the entries that are part of the face (none
        for an inactive face slot; the repeated S or E of an end face dropped). Rulings
        eliminated by rectification are not merged here (see :meth:`mesh`)."""
        shape, n = self.batch_shape, self.samples
        a, b = self.a[..., None], self.b[..., None]
        p = np.arange(n + 2)
        ends = np.where(p == a, a, np.where(p == b + 2, b + 2, 0))
        is_end = (p == a) | (p == b + 2)
        ql = np.where(is_end, ends, self.left(p))           # (..., N+2)
        qr = np.where(is_end, ends, self.right(p))
        f = np.arange(n + 1)
        ff = np.broadcast_to(f, shape + (n + 1,))
        left = np.stack([ff, ff + 1, ql[..., 1:], ql[..., :-1]], -1)
        right = np.stack([ff + 1, ff, qr[..., :-1], qr[..., 1:]], -1)
        base = np.stack([left, right], -3)                  # (..., 2, N+1, 4)
        third = np.where((f > a)[..., None, :], np.stack([ql[..., :-1], qr[..., :-1]], -2),
                         np.stack([ql[..., 1:], qr[..., 1:]], -2))
        plane = np.stack([np.broadcast_to(ff[..., None, :], third.shape),
                          np.broadcast_to(ff[..., None, :] + 1, third.shape), third], -1)
        # the corners each face holds, in their order along the ring
        n_c = self.corner_side.shape[-1]
        side = self.corner_side
        row = np.where(side >= 0, side * (n + 1) + self.corner_face, -1)          # (..., C)
        holds = row[..., None, :] == np.arange(2 * (n + 1))[:, None]              # (..., 2(N+1), C)
        key = np.where(side == 0, -self.corner_w, self.corner_w)   # left rings run against the outline
        key = np.where(holds, key[..., None, :], np.inf)
        order = np.argsort(key, axis=-1, kind="stable")
        slots = np.where(holds, self.corner(np.arange(n_c)), -1)
        corners = np.take_along_axis(slots, order, -1).reshape(shape + (2, n + 1, n_c))
        table = np.concatenate([base[..., :3], corners, base[..., 3:]], -1)
        keep = table >= 0
        keep[..., -1] &= table[..., -1] != table[..., 0]
        keep[..., 2] &= table[..., 2] != table[..., 1]
        active = (f >= a) & (f <= b + 1)
        keep &= active[..., None, :, None]
        return table, plane, keep

    @cached_property
    def crossings(self) -> np.ndarray:
        """Number of crossing ruling pairs, (...); only the :attr:`tangled` members' rows of
        the (..., 2, N+2, N+2) table are read."""
        if self.tangled is None:
            return self.crossing.sum(axis=(-3, -2, -1))
        count = np.zeros(self.batch_shape, dtype=np.int64)
        if self.tangled.any():
            count[self.tangled] = self.crossing[self.tangled].sum(axis=(-3, -2, -1))
        return count

    # -- one member as a compact Mesh -----------------------------------------------------
    def mesh(self, index=()) -> Mesh:
        """The compact :class:`Mesh` of one member (``index`` into the batch axes)."""
        return self._compact(index if isinstance(index, tuple) else (index,))[0]

    def _topology_key(self, index) -> tuple:
        return (int(self.a[index]), int(self.b[index]), bool(self.start_cut[index]),
                bool(self.end_cut[index]), self.corner_side[index].tobytes(),
                self.corner_face[index].tobytes(), self.removed[index].tobytes())

    def _fold_angles(self, index, n_edges: int) -> np.ndarray:
        a, b = int(self.a[index]), int(self.b[index])
        alpha = self.alpha[index]
        alpha_path = np.concatenate([alpha[a: a + 1], alpha[a : b + 1], alpha[b: b + 1]])
        sign = -1.0 if self.assignment == "mountain" else 1.0
        angle = sign * np.degrees(alpha_path[:-1] + alpha_path[1:])
        return np.concatenate([angle, np.zeros(n_edges - len(angle))])

    def meshes(self) -> list[Mesh]:
        """Compact meshes of every member, in C order of the batch axes.

        Members with the same topology (the usual case along a motion) share
        one compaction; only their coordinates and fold angles are gathered.
        """
        out, cache = [], {}
        for index in np.ndindex(*self.batch_shape):
            key = self._topology_key(index)
            hit = cache.get(key)
            if hit is not None:
                mesh, used, on_outline, order = hit
                if np.array_equal(np.argsort(self.outline_param[index][on_outline], kind="stable"), order):
                    out.append(mesh.with_arrays(
                        vertices_2d=self.x2d[index][used], vertices_3d=self.x3d[index][used],
                        edge_fold_angle=self._fold_angles(index, len(mesh.edges))))
                    continue
            mesh, used, on_outline, order = self._compact(index)
            cache[key] = (mesh, used, on_outline, order)
            out.append(mesh)
        return out

    def _compact(self, index):
        a, b = int(self.a[index]), int(self.b[index])
        corner_side, corner_face = self.corner_side[index], self.corner_face[index]
        corner_w = self.corner_w[index]
        if self.removed[index][a + 1 : b + 2].any():
            rings, side, kind, plane, between = _merged_rings(self, index, a, b, corner_side,
                                                              corner_face, corner_w)
            faces_flat = np.concatenate([np.asarray(r, dtype=np.int64) for r in rings])
            sizes = np.array([len(r) for r in rings])
            side, kind, between = np.array(side), np.array(kind), np.array(between)
            plane = np.array(plane, dtype=np.int64)
            return self._finish(index, a, b, faces_flat, sizes, side, kind, plane, between)
        table, planes, keep = (x[index] for x in self.rings)
        rows = keep.any(-1)                               # (2, N+1): faces a .. b+1 on each side
        faces_flat = table[keep]
        sizes = keep.sum(-1)[rows]
        plane = planes[rows]
        f = np.arange(a, b + 2)
        n_f = len(f)
        side = np.repeat(np.array(["L", "R"]), n_f)
        ends = np.zeros(n_f, dtype=bool)
        ends[0] = not self.start_cut[index]
        ends[-1] |= not self.end_cut[index]
        kind = np.where(np.tile(ends, 2), "flat", "ruled")
        between = np.tile((f > a) & (f < b + 1), 2)
        return self._finish(index, a, b, faces_flat, sizes, side, kind, plane, between)

    def _finish(self, index, a, b, faces_flat, sizes, side, kind, plane, between):
        """The compact Mesh from one member's faces: vertices used, edges, labels."""
        x2d, x3d = self.x2d[index], self.x3d[index]
        corner_side = self.corner_side[index]
        s_slot, e_slot = a, b + 2
        used = np.unique(faces_flat)
        remap = np.full(len(x2d), -1, dtype=np.int64)
        remap[used] = np.arange(len(used))

        assign = "M" if self.assignment == "mountain" else "V"
        path = np.arange(a, b + 3)
        e_crease = np.stack([path[:-1], path[1:]], -1)
        crease_kind = np.array(["crease"] * len(e_crease), dtype=object)
        if not self.start_cut[index]:
            crease_kind[0] = "extension"
        if not self.end_cut[index]:
            crease_kind[-1] = "extension"
        alpha = self.alpha[index]
        alpha_path = np.concatenate([alpha[a: a + 1], alpha[a : b + 1], alpha[b: b + 1]])
        sign = -1.0 if assign == "M" else 1.0
        angle = sign * np.degrees(alpha_path[:-1] + alpha_path[1:])
        spokes = np.arange(a + 1, b + 2)
        spokes = spokes[~self.removed[index][spokes]]
        e_rule = np.concatenate([np.stack([spokes, self.left(spokes)], -1), np.stack([spokes, self.right(spokes)], -1)])
        param = self.outline_param[index]
        on_outline = np.concatenate([[s_slot, e_slot], self.left(spokes), self.right(spokes),
                                     self.corner(np.flatnonzero(corner_side >= 0))]).astype(np.int64)
        rank = np.argsort(param[on_outline], kind="stable")
        order = on_outline[rank]
        e_out = np.stack([order, np.concatenate([order[1:], order[:1]])], -1)
        e_out = e_out[np.linalg.norm(x2d[e_out[:, 0]] - x2d[e_out[:, 1]], axis=1) > 1e-12]
        edges = np.concatenate([e_crease, e_rule, e_out]).astype(np.int64)
        n_c, n_r, n_o = len(e_crease), len(e_rule), len(e_out)
        interior = np.ones(len(used), dtype=bool)
        interior[remap[order]] = False
        mesh = Mesh(
            vertices_2d=x2d[used],
            vertices_3d=x3d[used],
            face_indices=remap[faces_flat],
            face_offsets=np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
            face_side=side,
            face_crease=np.full(len(sizes), self.crease_id),
            face_kind=kind,
            face_plane=remap[plane],
            face_between_rulings=between,
            edges=remap[edges],
            edge_assignment=np.array([assign] * n_c + ["F"] * n_r + ["B"] * n_o),
            edge_kind=np.array(list(crease_kind) + ["ruling"] * n_r + ["outline"] * n_o),
            edge_crease=np.concatenate([np.full(n_c + n_r, self.crease_id), np.full(n_o, -1)]).astype(np.int64),
            edge_fold_angle=np.concatenate([angle, np.zeros(n_r + n_o)]),
            vertex_interior=interior,
        )
        return mesh, used, on_outline, rank


def _merged_rings(self, index, a, b, corner_side, corner_face, corner_w):
    """Faces of one member whose eliminated rulings merge neighbouring quads."""
    s_slot, e_slot = a, b + 2
    removed = self.removed[index]
    kept = [a] + [p for p in range(a + 1, b + 2) if not removed[p]] + [b + 2]
    rings, side, kind, plane, between = [], [], [], [], []
    for s_i, name in enumerate("LR"):
        q = self.left if s_i == 0 else self.right

        def spoke(p, q=q):
            return s_slot if p == a else e_slot if p == b + 2 else int(q(p))

        for p0, p1 in zip(kept[:-1], kept[1:]):
            cs = np.flatnonzero((corner_side == s_i) & (corner_face >= p0) & (corner_face < p1))
            cs = cs[np.argsort(corner_w[cs])]
            cids = [int(self.corner(c)) for c in (cs[::-1] if s_i == 0 else cs)]
            path = list(range(p0, p1 + 1))
            if s_i == 0:
                ring = path + [spoke(p1), *cids, spoke(p0)]
            else:
                ring = path[::-1] + [spoke(p0), *cids, spoke(p1)]
            ring = [v for k, v in enumerate(ring) if v != ring[k - 1]]
            rings.append(ring)
            side.append(name)
            ends = (p0 == a and not self.start_cut[index]) or (p1 == b + 2 and not self.end_cut[index])
            kind.append("flat" if ends or p1 - p0 > 1 else "ruled")
            # the plane through the first crease edge and the face's vertex farthest from its line
            x2 = self.x2d[index]
            e = x2[p0 + 1] - x2[p0]
            rel = x2[ring] - x2[p0]
            far = ring[int(np.argmax(np.abs(e[0] * rel[:, 1] - e[1] * rel[:, 0])))]
            plane.append((p0, p0 + 1, far))
            between.append(p0 > a and p1 < b + 2)
    return rings, side, kind, plane, between


def _crease_ends(paper, x2d, x3d, t2d, t3d, a, b):
    """S and E of every member: 2D, 3D, outline parameter, and whether the crease is cut there.

    Both ends are cast against the outline in one call: index 0 is S (from sample
    a backwards), 1 is E (from sample b forwards).
    """
    n = x2d.shape[-2]
    inner = np.stack([a, b], -1)
    outer = inner + np.array([-1, 1])
    sign = np.array([-1.0, 1.0])[:, None]
    cut = (outer >= 0) & (outer < n)
    outer_c = np.clip(outer, 0, n - 1)
    x2d, x3d, t2d, t3d = (np.broadcast_to(v[..., None, :, :], v.shape[:-2] + (2,) + v.shape[-2:])
                          for v in (x2d, x3d, t2d, t3d))
    p2, p3 = _take(x2d, inner), _take(x3d, inner)
    d2 = np.where(cut[..., None], _take(x2d, outer_c) - p2, sign * _take(t2d, inner))
    d3 = np.where(cut[..., None], _take(x3d, outer_c) - p3, sign * _take(t3d, inner))
    t, param = paper.cast(p2, d2, t_max=np.where(cut, 1.0 + 1e-12, np.inf))
    if not np.isfinite(t).all():
        raise GeometryError("could not find where the crease meets the outline", field="crease")
    e2, e3 = p2 + t[..., None] * d2, p3 + t[..., None] * d3
    return ((e2[..., 0, :], e3[..., 0, :], param[..., 0], cut[..., 0]),
            (e2[..., 1, :], e3[..., 1, :], param[..., 1], cut[..., 1]))


def _exact_crossings(crossing, stray, path2, ends2, a, b):
    """Segment tests for the sides where the outline order does not decide."""
    from .rulings import segment_crossings

    crossing = crossing.copy()
    for index in zip(*np.nonzero(stray.any(-1))):
        member, side = index[:-1], index[-1]
        p = np.arange(int(a[member]) + 1, int(b[member]) + 2)
        pairs = segment_crossings(path2[member][p], ends2[side][member][p])
        exact = np.zeros(crossing.shape[-2:], dtype=bool)
        exact[p[pairs[:, 0]], p[pairs[:, 1]]] = True
        crossing[index] = exact
    return crossing


def build_strips(crease, left, right, paper, *, crease_id: int = 0, x3d=None, t3d=None,
                 eliminate: bool = True) -> Strips:
    """The strips of ``crease`` with its clipped rulings on ``paper`` (batched).

    ``x3d`` and ``t3d`` replace the crease's 3D polyline and tangents (the
    exact construction passes its own); the rulings' 3D ends come from
    ``left`` and ``right``. ``eliminate=False`` keeps the rulings that
    rectification would remove.
    """
    n = crease.samples
    shape = crease.batch_shape
    x2d = as_shape(crease.X2d, shape + (n, 2))
    x3d = as_shape(crease.X if x3d is None else x3d, shape + (n, 3))
    a, b = inside_range(as_shape(left.inside, shape + (n,)), crease_id)
    t2d = as_shape(crease.T2d, shape + (n, 2))
    t3d = as_shape(crease.T if t3d is None else t3d, shape + (n, 3))
    (s2, s3, s_par, s_cut), (e2, e3, e_par, e_cut) = _crease_ends(paper, x2d, x3d, t2d, t3d, a, b)
    ra, rb = _rows(a), _rows(b + 2)     # slot a (S) and b + 2 (E) of every member

    def slots(values, first, last):
        pad = values[..., :1, :]
        out = np.concatenate([pad, values, pad], axis=-2)
        out[ra] = first
        out[rb] = last
        return out

    path2, path3 = slots(x2d, s2, e2), slots(x3d, s3, e3)
    ends2 = [slots(as_shape(r.end_2d, shape + (n, 2)), s2, e2) for r in (left, right)]
    ends3 = [slots(as_shape(r.end_3d, shape + (n, 3)), s3, e3) for r in (left, right)]

    perimeter = paper.perimeter
    zero = np.zeros(shape + (1,))
    par = [np.concatenate([zero, as_shape(r.end_param, shape + (n,)), zero], -1)
           for r in (left, right)]
    for p in par:
        p[ra] = s_par
        p[rb] = e_par
    path_par = np.zeros(shape + (n + 2,))
    path_par[ra] = s_par
    path_par[rb] = e_par
    total_l = (s_par - e_par) % perimeter
    total_r = (e_par - s_par) % perimeter
    w = np.stack([(s_par[..., None] - par[0]) % perimeter, (par[1] - s_par[..., None]) % perimeter], -2)
    slot = np.arange(n + 2)
    w[..., 0, :][ra] = 0.0
    w[..., 1, :][ra] = 0.0
    total = np.stack([total_l, total_r], -1)
    w[..., 0, :][rb] = total_l
    w[..., 1, :][rb] = total_r

    # crossings: inversions of w among the rulings, and rulings that end on the wrong arc
    removed = np.zeros(shape + (n + 2,), dtype=bool)
    if eliminate:
        removed[..., 1:-1] = crease.eliminated
    spoke = (slot > a[..., None]) & (slot < b[..., None] + 2) & ~removed  # slots holding rulings
    stray = spoke[..., None, :] & ((w <= _EPS) | (w >= total[..., None] - _EPS))
    face_spoke = (slot >= a[..., None]) & (slot <= b[..., None] + 2)
    rising = np.where(face_spoke[..., None, 1:] & face_spoke[..., None, :-1],
                      np.diff(w, axis=-1) > 0, True).all(axis=(-2, -1))
    crossing = np.zeros(shape + (2, n + 2, n + 2), dtype=bool)
    tangled = ~rising  # only members whose spoke order is not monotone can have crossings
    if tangled.any():
        wt, st_ = w[tangled], spoke[tangled]
        later = slot[:, None] < slot[None, :]
        crossing[tangled] = (st_[:, None, :, None] & st_[:, None, None, :] & later
                             & (wt[..., :, None] > wt[..., None, :] + _EPS))
    if stray.any():  # a ruling ends on the other side's arc: it crossed the crease path
        crossing = _exact_crossings(crossing, stray, path2, ends2, a, b)

    # paper corners: the side and face that hold them
    cpar = paper.cumulative[:-1]
    wl = (s_par[..., None] - cpar) % perimeter
    wr = (cpar - s_par[..., None]) % perimeter
    on_left = (wl > _EPS) & (wl < total_l[..., None] - _EPS)
    on_right = (wr > _EPS) & (wr < total_r[..., None] - _EPS)
    corner_side = np.where(on_left, 0, np.where(on_right, 1, -1))
    wc = np.where(on_left, wl, wr)
    ws = np.take_along_axis(w, np.broadcast_to(np.where(on_left, 0, 1)[..., :, None],
                                               shape + (len(cpar), n + 2)), -2)
    below = (ws < wc[..., None]) & face_spoke[..., None, :]
    near = (np.abs(ws - wc[..., None]) <= _EPS) & face_spoke[..., None, :]
    corner_side = np.where(near.any(-1), -1, corner_side)
    corner_face = np.clip(a[..., None] + below.sum(-1) - 1, 0, n)

    # vertices: path, left ends, right ends, corners (3D from their face's rigid map)
    corners2 = as_shape(paper.outline, shape + paper.outline.shape)
    v2 = np.concatenate([path2, ends2[0], ends2[1], corners2], -2)
    v3 = np.concatenate([path3, ends3[0], ends3[1], np.zeros(shape + (len(cpar), 3))], -2)
    strips = Strips(
        samples=n, x2d=v2, x3d=v3, a=a, b=b, start_cut=s_cut, end_cut=e_cut, spoke_w=w,
        corner_side=corner_side, corner_face=corner_face, corner_w=wc,
        alpha=as_shape(crease.alpha, shape + (n,)), crossing=crossing,
        stray=stray.sum(axis=(-2, -1)), removed=removed,
        outline_param=np.concatenate([path_par, par[0], par[1],
                                      as_shape(cpar, shape + (len(cpar),))], -1),
        assignment=crease.assignment, crease_id=crease_id, tangled=tangled | stray.any(axis=(-2, -1)))
    if len(cpar):
        fs = strips.face_slots[np.clip(corner_side, 0, 1), corner_face]  # (..., C, 4)
        src = np.take_along_axis(v2, fs.reshape(shape + (-1,))[..., None], -2).reshape(fs.shape + (2,))
        dst = np.take_along_axis(v3, fs.reshape(shape + (-1,))[..., None], -2).reshape(fs.shape + (3,))
        # An end face can be a sliver (a cut just past a sample, a short extension): fit it
        # with one more point of its plane, far along the crease line it lies on.
        reach = 0.1 * float(np.hypot(*np.subtract(paper.bounds[2:], paper.bounds[:2])))
        aux2 = [np.where(s_cut[..., None], _take(x2d, np.maximum(a - 1, 0)), _take(x2d, a) - reach * _take(t2d, a)),
                np.where(e_cut[..., None], _take(x2d, np.minimum(b + 1, n - 1)), _take(x2d, b) + reach * _take(t2d, b))]
        aux3 = [np.where(s_cut[..., None], _take(x3d, np.maximum(a - 1, 0)), _take(x3d, a) - reach * _take(t3d, a)),
                np.where(e_cut[..., None], _take(x3d, np.minimum(b + 1, n - 1)), _take(x3d, b) + reach * _take(t3d, b))]
        first, last = corner_face == a[..., None], corner_face == b[..., None] + 1
        extra2 = np.where(first[..., None], aux2[0][..., None, :], np.where(last[..., None], aux2[1][..., None, :], src[..., 0, :]))
        extra3 = np.where(first[..., None], aux3[0][..., None, :], np.where(last[..., None], aux3[1][..., None, :], dst[..., 0, :]))
        src = np.concatenate([src, extra2[..., None, :]], -2)
        dst = np.concatenate([dst, extra3[..., None, :]], -2)
        src3 = np.concatenate([src, np.zeros(src.shape[:-1] + (1,))], -1)
        r, t = rigid_fit_batch(src3, dst)
        c3 = np.einsum("...ij,...j->...i", r, np.concatenate([corners2, np.zeros(corners2.shape[:-1] + (1,))], -1)) + t
        v3[..., 3 * (n + 2):, :] = c3
    return strips
