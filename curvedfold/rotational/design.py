"""A rotational design (chapter 9): the crease pattern of its segments, their pose and gap, keyframes, the whole model."""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import shapely
from scipy.optimize import least_squares

from ..collision import cyclic_count, cyclic_intersections
from ..crease import Crease
from ..errors import GeometryError
from ..geometry import rigid_fit, rodrigues, rotation_from_vector
from ..mesh import Mesh
from ..model import FoldModel
from ..paper import Paper
from .gap import gap_between, resample
from .state import State


#: boundary-crease vertex indices of segment meshes, with the design's layout they were
#: found for (a mesh is looked at many times while a pose is fitted to it)
_BOUNDARY_VERTICES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _rotz(a: float) -> np.ndarray:
    """The turn by ``a`` (radians) about the vertical axis, (3, 3)."""
    return rotation_from_vector((0.0, 0.0, a))


#: how deep (mm) faces of the whole model must pass through each other to count as a
#: collision: neighbouring segments meet within the gap along the boundary creases
COLLISION_DEPTH_MM = 0.1


@dataclass(frozen=True, eq=False)
class RotationalDesign:
    """An origami sphere: n segments, the segment crease's k2d, the boundary creases'
    k2d, the disc, and keyframes (see the module docstring)."""

    n: int
    k2d: np.ndarray
    radius: float = 300.0
    inner_radius: float = 8.0
    boundary_k2d: float = 0.0
    samples: int = 100
    frames: int = 20
    keyframes: tuple = ()              #: ((frame, State), ...) besides the flat frame F
    name: str = "sphere"
    gap_bound: float = 2.5             #: mm, for :func:`optimise_keyframes`
    control_count: int = 4             #: alpha and tau control values of a state

    def __post_init__(self) -> None:
        if not (isinstance(self.n, (int, np.integer)) and self.n >= 3):
            raise GeometryError(f"expected a whole number of segments >= 3, got {self.n!r}",
                                field="segments")
        if not 0 < self.inner_radius < self.radius:
            raise GeometryError(f"expected 0 < inner_radius < radius, got {self.inner_radius!r}"
                                f" and {self.radius!r}", field="inner_radius")
        if self.frames < 2:
            raise GeometryError(f"expected at least 2 frames, got {self.frames}", field="frames")
        for f, state in self.keyframes:
            if not 0 <= f < self.frames:
                raise GeometryError(f"expected keyframe frames in 0..{self.frames - 1} (frame"
                                    f" {self.frames} is the flat state), got {f}", field="keyframe")
            if state.alpha.shape != (self.control_count,):
                raise GeometryError(f"expected {self.control_count} alpha and tau control values in"
                                    f" keyframe {f} (control_count), got {len(state.alpha)}",
                                    field="keyframe")
        object.__setattr__(self, "k2d", np.array(self.k2d, dtype=float))
        if self.k2d.ndim != 1 or len(self.k2d) < 2 or not np.all(np.isfinite(self.k2d)):
            raise GeometryError(f"expected at least 2 finite k2d control values, got {self.k2d.tolist()}",
                                field="k2d")
        _ = self.outline  # checks the boundary creases

    # -- the crease pattern -------------------------------------------------------------------
    @cached_property
    def boundary(self) -> np.ndarray:
        """The right boundary crease of segment 0, from the hole to the rim, (m, 2)."""
        a0 = -math.pi / self.n
        k = float(self.boundary_k2d)
        s = np.linspace(0.0, 2.0 * self.radius, 4001)
        heading = a0 - k * s          # d(theta)/ds = -k2d (DESIGN.md)
        if abs(k) < 1e-12:
            x = np.c_[np.cos(a0) * s, np.sin(a0) * s]
        else:
            x = np.c_[(np.sin(heading) - np.sin(a0)) / -k, (np.cos(a0) - np.cos(heading)) / -k]
        p = self.inner_radius * np.array([math.cos(a0), math.sin(a0)]) + x
        r = np.hypot(p[:, 0], p[:, 1])
        out = np.flatnonzero(r >= self.radius)
        if not len(out) or np.any(np.diff(r[: out[0] + 1]) <= 0):
            raise GeometryError(f"the boundary crease (k2d {k:g}) curls back before it reaches the"
                                " rim, so neighbouring segments would overlap in the pattern",
                                field="boundary_k2d")
        j = int(out[0])
        w = (self.radius - r[j - 1]) / (r[j] - r[j - 1])
        end = p[j - 1] + w * (p[j] - p[j - 1])
        keep = np.arange(0, j, 40)
        return np.vstack([p[keep], end])

    @cached_property
    def outline(self) -> np.ndarray:
        """Segment 0's outline: right boundary, rim, left boundary, the hole's arc."""
        right = self.boundary
        turn = _rotz(2 * math.pi / self.n)[:2, :2]
        left = right @ turn.T
        a_r, a_l = (math.atan2(p[1], p[0]) for p in (right[-1], left[-1]))
        if a_l <= a_r:
            a_l += 2 * math.pi
        rim = self.radius * np.c_[np.cos(np.linspace(a_r, a_l, 33)), np.sin(np.linspace(a_r, a_l, 33))]
        h0, h1 = math.pi / self.n, -math.pi / self.n
        hole = self.inner_radius * np.c_[np.cos(np.linspace(h0, h1, 9)), np.sin(np.linspace(h0, h1, 9))]
        ring = np.vstack([right, rim[1:-1], left[::-1], hole[1:-1]])
        poly = shapely.Polygon(ring)
        if not poly.is_valid or shapely.LineString(right).intersects(shapely.LineString(left)):
            raise GeometryError(f"with boundary k2d {self.boundary_k2d:g} the segments overlap in"
                                " the crease pattern", field="boundary_k2d")
        if abs(poly.area * self.n - math.pi * (self.radius ** 2 - self.inner_radius ** 2)) > 1e-3 * poly.area * self.n:
            raise GeometryError("the segments do not tile the disc (overlapping boundary creases)",
                                field="boundary_k2d")
        return ring

    @cached_property
    def paper(self):
        return Paper.polygon(self.outline)

    @cached_property
    def disc(self):
        """The whole sheet (for bounds and texture coordinates)."""
        a = np.linspace(0, 2 * math.pi, 97)[:-1]
        return Paper.polygon(self.radius * np.c_[np.cos(a), np.sin(a)])

    @cached_property
    def heading(self) -> float:
        """The crease's heading at its start: half its total turn, so that its chord runs
        along the segment's bisector."""
        k = np.interp(np.linspace(0, 1, 201), np.linspace(0, 1, len(self.k2d)), self.k2d)
        return 0.5 * float(np.trapezoid(k, dx=self.crease_length / 200))

    @property
    def crease_length(self) -> float:
        return self.radius - self.inner_radius + 4.0

    def segment(self, state: State, samples: int | None = None):
        """Segment 0 as a FoldModel in ``state`` (its own pose, before :meth:`place`)."""
        c = Crease.from_2d(k2d=self.k2d, alpha=state.alpha, tau=state.tau,
                           length=self.crease_length, samples=samples or self.samples,
                           start=(self.inner_radius - 2.0, 0.0), heading=self.heading)
        return FoldModel(self.paper, (c,), name=self.name)

    def segments(self, alpha: np.ndarray, tau: np.ndarray, samples: int | None = None):
        """Segment 0 in several shapes at once: a FoldModel with a leading batch axis over the
        rows of ``alpha`` and ``tau`` (B, control values)."""
        c = Crease.from_2d(k2d=np.broadcast_to(self.k2d, (len(alpha), len(self.k2d))), alpha=alpha, tau=tau,
                           length=self.crease_length, samples=samples or self.samples,
                           start=(self.inner_radius - 2.0, 0.0), heading=self.heading)
        return FoldModel(self.paper, (c,), name=self.name)

    # -- boundaries, pose, gap ---------------------------------------------------------------
    def boundary_vertices(self, mesh) -> tuple[np.ndarray, np.ndarray]:
        """Mesh vertex indices on segment 0's right and left boundary creases, from the
        hole outwards."""
        out = []
        key = (self.n, float(self.boundary_k2d), float(self.radius), float(self.inner_radius))
        cached = _BOUNDARY_VERTICES.get(mesh)
        if cached is not None and cached[0] == key:
            return cached[1]
        right = self.boundary
        rim = np.flatnonzero(~np.asarray(mesh.vertex_interior, dtype=bool))
        p = mesh.vertices_2d[rim]
        radius = np.hypot(p[:, 0], p[:, 1])
        tol = 1e-6 * self.radius
        for curve in (right, right @ _rotz(2 * math.pi / self.n)[:2, :2].T):
            # the curve runs outwards (its radius rises: see boundary), so a point within tol
            # of it is within tol of the edges whose radii span its own; three edges from there
            r = np.hypot(curve[:, 0], curve[:, 1])
            first = np.clip(np.searchsorted(r, radius - tol) - 1, 0, len(curve) - 2)
            edge = np.minimum(first[:, None] + np.arange(3), len(curve) - 2)      # (v, 3)
            a, e = curve[edge], curve[edge + 1] - curve[edge]
            lam = np.clip(np.einsum("vij,vij->vi", p[:, None, :] - a, e) / np.einsum("vij,vij->vi", e, e), 0, 1)
            d = np.linalg.norm(a + lam[..., None] * e - p[:, None, :], axis=2)
            on = np.flatnonzero(d.min(axis=1) < tol)
            out.append(rim[on[np.argsort(radius[on])]])
        _BOUNDARY_VERTICES[mesh] = (key, (out[0], out[1]))
        return out[0], out[1]

    def place(self, points: np.ndarray, pose: np.ndarray, segment: int = 0) -> np.ndarray:
        """3D points of segment 0 placed by ``pose`` and turned to segment ``segment``."""
        r = rotation_from_vector(np.r_[pose[:2], 0.0])
        p = points @ r.T + np.r_[pose[2:4], 0.0]
        return p @ _rotz(2 * math.pi * segment / self.n).T

    def gap(self, mesh, pose, *, count: int = 50) -> np.ndarray:
        """Distances (count,) of reference points on segment 0's left boundary to segment
        1's right boundary (9.2.2), mm."""
        return self.gaps(mesh, np.asarray(pose, dtype=float)[None], count=count)[0]

    def _gap_with_jacobian(self, mesh, pose: np.ndarray, *, count: int = 50):
        """:meth:`gap` and its derivative (count, 4) with respect to the pose
        (:class:`_PoseGap`)."""
        g = _PoseGap(self, mesh, count)
        return g.gap(pose), g.jacobian(pose)

    def gaps(self, mesh, poses: np.ndarray, *, count: int = 50) -> np.ndarray:
        """:meth:`gap` for a batch of poses (P, 4) of one segment mesh, (P, count). The
        reference points are resampled in the segment's own frame (a rigid motion keeps
        arc length) and both boundaries placed by every pose at once."""
        ri, li = self.boundary_vertices(mesh)
        left = resample(mesh.vertices_3d[li], count)
        right = mesh.vertices_3d[ri]
        poses = np.asarray(poses, dtype=float)
        rot = rodrigues(np.concatenate([poses[:, :2], np.zeros((len(poses), 1))], -1))   # (P, 3, 3)
        shift = np.concatenate([poses[:, 2:4], np.zeros((len(poses), 1))], -1)[:, None, :]
        turn = _rotz(2 * math.pi / self.n)
        placed_left = left @ np.swapaxes(rot, -1, -2) + shift
        placed_right = (right @ np.swapaxes(rot, -1, -2) + shift) @ turn.T
        return gap_between(placed_left, placed_right)

    def _fit_pose_from(self, mesh, p0: np.ndarray):
        """Least squares of the gap over the pose from ``p0`` (scipy's Levenberg-Marquardt)
        with the gap's own Jacobian (:class:`_PoseGap`: both from one evaluation a pose)."""
        g = _PoseGap(self, mesh)
        return least_squares(g.gap, p0, jac=g.jacobian, method="lm", max_nfev=200)

    def aligned_pose(self, mesh) -> np.ndarray:
        """The pose that puts the boundary creases' fitted lines on two neighbouring lateral
        edges of an equilateral pyramid with its apex on the vertical axis (9.1.3)."""
        ri, li = self.boundary_vertices(mesh)
        c = mesh.vertices_3d[np.argmin(np.hypot(*mesh.vertices_2d.T))]
        dirs = []
        for idx in (ri, li):
            q = mesh.vertices_3d[idx] - c
            _, _, vt = np.linalg.svd(q, full_matrices=False)
            d = vt[0] * np.sign(vt[0] @ q[-1])
            dirs.append(d)
        dr, dl = dirs
        half = 0.5 * math.acos(float(np.clip(dr @ dl, -1, 1)))   # half the angle between them
        # pyramid edges at azimuth -+pi/n, elevation chosen so that they make the same angle
        s = math.sin(half) / math.sin(math.pi / self.n)
        el = -math.acos(float(np.clip(s, -1, 1)))                 # pointing down from the apex
        er = np.array([math.cos(el) * math.cos(-math.pi / self.n), math.cos(el) * math.sin(-math.pi / self.n), math.sin(el)])
        ell = np.array([math.cos(el) * math.cos(math.pi / self.n), math.cos(el) * math.sin(math.pi / self.n), math.sin(el)])
        src = np.array([[0, 0, 0], dr, dl, np.cross(dr, dl)])
        dst = np.array([[0, 0, 0], er, ell, np.cross(er, ell) * np.linalg.norm(np.cross(dr, dl)) / max(np.linalg.norm(np.cross(er, ell)), 1e-12)])
        rot, _ = rigid_fit(src[None], dst[None])
        rot = rot[0]
        # drop the turn about the vertical axis (the symmetry takes it up): rot = Rz(phi) @ h
        # with h a rotation about a horizontal axis, h @ u = e_z for u = rot.T @ e_z
        u = rot[2]
        axis = np.array([u[1], -u[0], 0.0])
        angle = math.acos(float(np.clip(u[2], -1.0, 1.0)))
        v = axis / np.linalg.norm(axis) * angle if np.linalg.norm(axis) > 1e-15 else np.zeros(3)
        h = rotation_from_vector(v)
        t = -(h @ c)
        return np.r_[v[:2], t[:2]]

    def fit_pose(self, mesh, *starts) -> np.ndarray:
        """The pose with the smallest mean gap for a segment mesh: least squares from each
        of ``starts`` (and the flat pose), the best kept."""
        best = None
        for p0 in (*starts, np.zeros(4)):
            res = self._fit_pose_from(mesh, np.asarray(p0, float))
            g = float(self.gap(mesh, res.x).mean())
            if best is None or g < best[0]:
                best = (g, res.x)
        return best[1]

    @property
    def control_k2d(self) -> np.ndarray:
        """The crease's k2d at the alpha and tau control points."""
        m = self.control_count
        return np.interp(np.linspace(0, 1, m), np.linspace(0, 1, len(self.k2d)), self.k2d)

    # -- states and frames ---------------------------------------------------------------
    @property
    def flat(self) -> State:
        m = self.control_count
        return State(np.zeros(m), np.zeros(m), np.zeros(4))

    @property
    def sphere_curvature(self) -> float:
        """Curvature of the target sphere's meridian: half its circumference is the crease's
        length on the sheet, 1/mm."""
        return math.pi / (self.radius - self.inner_radius)

    def meridian_guess(self, *, samples: int | None = None) -> State:
        """The sensible start of the issue: the crease a planar meridian of the target sphere
        (case C: tau = 0, alpha = arccos(k2d / k)), the pose aligned (9.1.3) and then fitted
        to the gap (pose only)."""
        k2d = self.control_k2d
        alpha = np.arccos(np.clip(k2d / self.sphere_curvature, 0.0, 0.999))
        alpha = np.clip(alpha, math.radians(2.0), math.radians(85.0))
        state = State(alpha, np.zeros(len(alpha)), np.zeros(4))
        mesh = self.segment(state, samples).mesh()
        return replace(state, pose=self.fit_pose(mesh, self.aligned_pose(mesh)))

    def states(self) -> list[State]:
        """The state of every frame 0..F from the keyframes and the flat frame F."""
        keys = dict(self.keyframes)
        keys[self.frames] = self.flat
        if 0 not in keys:
            raise GeometryError("no folded state (keyframe 0); run optimise_keyframes or give one",
                                field="keyframe")
        order = sorted(keys)
        out = []
        for f in range(self.frames + 1):
            j = int(np.searchsorted(order, f))
            if order[j] == f:
                out.append(keys[f])
                continue
            a, b = order[j - 1], order[j]
            out.append(keys[a].mix(keys[b], (f - a) / (b - a)))
        return out

    def with_keyframe(self, frame: int, state: State) -> RotationalDesign:
        """This design with keyframe ``frame`` added or replaced."""
        keys = dict(self.keyframes)
        keys[int(frame)] = state
        return replace(self, keyframes=tuple(sorted(keys.items())))

    # -- the whole model -----------------------------------------------------------------
    def whole_mesh(self, state: State, *, samples: int | None = None, segment_mesh=None):
        """All n segments as one Mesh (vertices of neighbouring segments on a boundary
        crease are separate: between them is the gap). A segment's crease with alpha >= 0 is
        a mountain seen from the front (DESIGN.md); the whole model is its mirror image
        (z -> -z, fold angles negated), so that the curved creases are valleys and the
        boundary creases, which fold the other way, mountains, as in the origami sphere.
        A boundary edge's fold angle is measured between its face and the neighbouring
        segment's face at the same place of the pattern (a flat boundary is a mountain
        of 0 degrees). ``segment_mesh``: segment 0's mesh in ``state`` when it is at hand."""
        seg = segment_mesh if segment_mesh is not None else self.segment(state, samples).mesh()
        n_v = len(seg.vertices_2d)
        ri, li = self.boundary_vertices(seg)
        angle = self._boundary_angles(seg, state, ri, li)
        parts = []
        for i in range(self.n):
            turn2 = _rotz(2 * math.pi * i / self.n)[:2, :2]
            parts.append((seg.vertices_2d @ turn2.T, self.place(seg.vertices_3d, state.pose, i)))
        on_boundary = np.zeros(n_v, dtype=bool)
        on_boundary[np.r_[ri, li]] = True
        e = seg.edges
        boundary_edge = (seg.edge_assignment == "B") & on_boundary[e[:, 0]] & on_boundary[e[:, 1]]
        kind = np.where(boundary_edge, "boundary", seg.edge_kind)
        fold = np.where(boundary_edge, angle, seg.edge_fold_angle)
        assign = seg.edge_assignment
        mirror = float(np.mean(state.alpha)) >= 0.0
        if mirror:   # the crease a valley, as in the origami sphere: the mirror image (z -> -z)
            fold = -fold
            assign = np.select([assign == "M", assign == "V"], ["V", "M"], assign)
        assign = np.where(boundary_edge, np.where(fold > 0, "V", "M"), assign)
        interior = seg.vertex_interior.copy()
        z = np.array([1.0, 1.0, -1.0 if mirror else 1.0])
        return Mesh(
            vertices_2d=np.vstack([p[0] for p in parts]), vertices_3d=np.vstack([p[1] * z for p in parts]),
            face_indices=np.concatenate([seg.face_indices + i * n_v for i in range(self.n)]),
            face_offsets=np.r_[0, np.concatenate([seg.face_offsets[1:] + i * len(seg.face_indices)
                                                  for i in range(self.n)])].astype(np.int64),
            face_side=np.tile(seg.face_side, self.n),
            face_crease=np.repeat(np.arange(self.n), seg.n_faces),
            face_kind=np.tile(seg.face_kind, self.n),
            face_plane=np.concatenate([seg.face_plane + i * n_v for i in range(self.n)]),
            face_between_rulings=np.tile(seg.face_between_rulings, self.n),
            edges=np.concatenate([e + i * n_v for i in range(self.n)]),
            edge_assignment=np.tile(assign, self.n), edge_kind=np.tile(kind, self.n),
            edge_crease=np.concatenate([np.where(seg.edge_crease >= 0, i, -1) for i in range(self.n)]),
            edge_fold_angle=np.tile(fold, self.n), vertex_interior=np.tile(interior, self.n))

    def collisions(self, state: State, *, depth: float | None = None, mesh=None, segment_mesh=None) -> int:
        """Face pairs of the whole model in ``state`` (its ``mesh`` when it is at hand) that
        pass through each other deeper than ``depth`` (mm, ``COLLISION_DEPTH_MM`` by
        default); 0 for the flat state (the collision test cannot separate coplanar faces;
        the segments tile the disc). The model is n-fold symmetric and its segments share no
        vertex, so segment 0 is tested against itself and segments 1..n/2 only
        (:func:`curvedfold.collision.cyclic_intersections`), with the triangles of
        ``segment_mesh`` (segment 0's mesh in ``state``, built when not given)."""
        if not np.any(state.alpha):
            return 0
        seg = segment_mesh if segment_mesh is not None else self.segment(state).mesh()
        if mesh is not None:
            copies = np.asarray(mesh.vertices_3d).reshape(self.n, len(seg.vertices_3d), 3)
        else:
            z = np.array([1.0, 1.0, -1.0 if float(np.mean(state.alpha)) >= 0.0 else 1.0])
            copies = np.stack([self.place(seg.vertices_3d, state.pose, i) * z for i in range(self.n)])
        tol = COLLISION_DEPTH_MM if depth is None else depth
        return cyclic_count(cyclic_intersections(seg, copies, tol=tol), self.n)

    def overfolded(self, mesh, state: State) -> int:
        """Boundary-crease edges of a segment mesh folded through 180 degrees: their fold
        has the sign opposite to the one every small fold of the crease gives them (a
        valley for a mountain crease, alpha > 0)."""
        ri, li = self.boundary_vertices(mesh)
        angle = self._boundary_angles(mesh, state, ri, li)
        sign = 1.0 if float(np.mean(state.alpha)) >= 0 else -1.0
        return int(np.count_nonzero(angle * sign < -1e-9))

    def _boundary_angles(self, seg, state: State, ri, li) -> np.ndarray:
        """Fold angle (degrees) across each boundary edge of the segment: between its face
        and the neighbouring segment's face at the same place of the pattern, positive where
        the neighbour bends to the front (a valley seen from the front, FOLD's sign). Each
        boundary edge of one side is matched to the other side's edge nearest to it once
        turned there (2D midpoints); arrays over the faces and boundary edges."""
        e = seg.edges
        n_e, n_v = len(e), len(seg.vertices_2d)
        idx, off = np.asarray(seg.face_indices), np.asarray(seg.face_offsets)
        sizes = np.diff(off)
        face = np.repeat(np.arange(len(sizes)), sizes)
        nxt = np.arange(len(idx)) + 1
        nxt[off[1:] - 1] = off[:-1]                                   # the next vertex of its ring
        u, v = idx, idx[nxt]
        owner = dict(zip((np.minimum(u, v) * n_v + np.maximum(u, v)).tolist(), face.tolist()))
        first = np.zeros(n_v, dtype=np.int64)                         # a vertex's first face
        seen, at = np.unique(idx, return_index=True)
        first[seen] = face[at]

        def faces_of(edges):
            a, b = edges[:, 0], edges[:, 1]
            keys = (np.minimum(a, b) * n_v + np.maximum(a, b)).tolist()
            return np.array([owner.get(k, int(first[w])) for k, w in zip(keys, a.tolist())], dtype=np.int64)

        p3 = self.place(seg.vertices_3d, state.pose, 0)
        q0 = p3[idx[off[:-1]]]
        normal = np.cross(p3[idx[off[:-1] + 1]] - q0, p3[idx[off[1:] - 1]] - q0)
        normal /= np.maximum(np.linalg.norm(normal, axis=1), 1e-300)[:, None]
        centre = np.add.reduceat(p3[idx], off[:-1], axis=0) / sizes[:, None]
        on_r, on_l = np.zeros(n_v, dtype=bool), np.zeros(n_v, dtype=bool)
        on_r[ri], on_l[li] = True, True
        right_edges = np.flatnonzero(on_r[e[:, 0]] & on_r[e[:, 1]])
        left_edges = np.flatnonzero(on_l[e[:, 0]] & on_l[e[:, 1]])
        mid2 = 0.5 * (seg.vertices_2d[e[:, 0]] + seg.vertices_2d[e[:, 1]])
        turn = _rotz(2 * math.pi / self.n)
        out = np.zeros(n_e)
        for mine, theirs, rot in ((left_edges, right_edges, turn), (right_edges, left_edges, turn.T)):
            if not len(theirs) or not len(mine):
                continue
            back = mid2[theirs] @ rot[:2, :2].T       # their edges in my place of the pattern
            near = theirs[np.argmin(np.linalg.norm(back[None] - mid2[mine][:, None], axis=2), axis=1)]
            f_me, f_th = faces_of(e[mine]), faces_of(e[near])
            n_me, n_th = normal[f_me], normal[f_th] @ rot.T
            angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", n_me, n_th), -1, 1)))
            # the neighbour's face bends to the front (valley, > 0) or the back
            toward = centre[f_th] @ rot.T - 0.5 * (p3[e[mine, 0]] + p3[e[mine, 1]])
            out[mine] = np.where(np.einsum("ij,ij->i", toward, n_me) > 0, angle, -angle)
        return out


class _PoseGap:
    """:meth:`RotationalDesign.gap` of one segment mesh as a function of the pose, and its
    derivative (count, 4), for the pose fit: the reference points resampled once, and the
    nearest edges found once a pose (scipy's Levenberg-Marquardt asks for the Jacobian at
    the pose it has just evaluated). The distance to the nearest edge point
    ``y = A + lam (B - A)`` changes as ``n . (dx - dy)`` (n the unit vector from y to the
    point; lam is stationary inside the edge and fixed at its ends); the rotation's
    derivatives by central differences of Rodrigues' formula. The same numbers as
    :meth:`RotationalDesign.gap`, operation for operation (coordinates kept apart instead
    of summed over a last axis of 3)."""

    _H = 1e-7

    def __init__(self, design: RotationalDesign, mesh, count: int = 50) -> None:
        ri, li = design.boundary_vertices(mesh)
        self.left = resample(mesh.vertices_3d[li], count)           # in the segment's frame
        self.right = mesh.vertices_3d[ri]
        self.turn = _rotz(2 * math.pi / design.n)
        self._key = None

    def _evaluate(self, pose) -> None:
        pose = np.asarray(pose, dtype=float)
        key = pose.tobytes()
        if key == self._key:
            return
        omegas = np.zeros((5, 3))
        omegas[:, :2] = pose[:2]
        omegas[[1, 2, 3, 4], [0, 0, 1, 1]] += [self._H, -self._H, self._H, -self._H]
        rots = rodrigues(omegas)
        rot, shift = rots[0], np.r_[pose[2:4], 0.0]
        x = self.left @ rot.T + shift                                    # (m, 3)
        y = (self.right @ rot.T + shift) @ self.turn.T                   # (k, 3)
        e = y[1:] - y[:-1]
        ex, ey, ez = e[:, 0], e[:, 1], e[:, 2]
        ee = np.maximum(ex * ex + ey * ey + ez * ez, 1e-300)
        rx, ry, rz = (x[:, c, None] - y[None, :-1, c] for c in range(3))  # (m, k-1) each
        lam = np.clip((rx * ex + ry * ey + rz * ez) / ee, 0.0, 1.0)
        dx, dy, dz = rx - lam * ex, ry - lam * ey, rz - lam * ez
        dist2 = dx * dx + dy * dy + dz * dz
        j = np.argmin(dist2, axis=1)
        rows = np.arange(len(x))
        self._gap = np.sqrt(dist2[rows, j])
        self._near = (rots, j, np.stack([dx[rows, j], dy[rows, j], dz[rows, j]], -1), lam[rows, j])
        self._key = key

    def gap(self, pose) -> np.ndarray:
        self._evaluate(pose)
        return self._gap

    def jacobian(self, pose) -> np.ndarray:
        self._evaluate(pose)
        rots, j, vec, lj = self._near
        gap, left, right, turn, h = self._gap, self.left, self.right, self.turn, self._H
        d_rot = np.stack([(rots[1] - rots[2]) / (2 * h), (rots[3] - rots[4]) / (2 * h)])   # (2, 3, 3)
        unit = vec / np.where(gap > 0, gap, 1.0)[:, None]
        # derivatives of the points and of their nearest edge points, (4, m, 3)
        dx = np.concatenate([np.einsum("kab,mb->kma", d_rot, left),
                             np.broadcast_to(np.eye(3)[:2, None, :], (2, len(left), 3))])
        dr = np.concatenate([np.einsum("kab,mb->kma", d_rot, right) @ turn.T,
                             np.broadcast_to(turn[:, :2].T[:, None, :], (2, len(right), 3))])
        dy = (1.0 - lj)[None, :, None] * dr[:, j] + lj[None, :, None] * dr[:, j + 1]
        return np.einsum("ma,kma->mk", unit, dx - dy)
