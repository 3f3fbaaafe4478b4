"""Rotationally symmetric curved folding: origami spheres (thesis chapter 9).

A design of ``n`` segments on a disc (radius ``radius``, a small hole of
``inner_radius`` at the centre, where the segments' tips would meet in one
point): segment 0 is the wedge between two *boundary creases* that leave the
hole radially at the angles -pi/n (right) and +pi/n (left) and run to the rim
with a constant 2D curvature ``boundary_k2d`` (the two are congruent: the left
one is the right one turned by 2 pi/n, so the segments tile the disc, 9.1.2).
The segment holds one curved crease along its bisector, given as in the core by
k2d control values (mode "2d", case B: the 2D crease is fixed; alpha and tau
control values make its 3D shape). Its surfaces end at the boundary creases or
the rim: the segment is a :class:`~curvedfold.model.FoldModel` whose paper is
the wedge.

The crease starts on the bisector inside the hole, heading at half its total turn
so that its chord runs along the bisector.

The whole model is n copies: segment i is segment 0 placed by its *pose* (a
rotation about a horizontal axis, as its rotation vector ``(rx, ry)``, and a
horizontal offset ``(dx, dy)``; a turn about the vertical axis and a vertical
offset are taken up by the symmetry, so leaving them out makes the pose unique)
and then turned by 2 pi i / n about the vertical axis: exact n-fold symmetry.
Neighbouring segments keep their own vertices on a shared boundary crease: the
gap lies between them.

Gap (9.2.2): reference points at equal arc-length intervals on segment 0's
left boundary crease in 3D, the distance of each to the nearest edge of
segment 1's right boundary crease (segment 0's right one turned by 2 pi / n),
averaged (and the largest). Rotational symmetry makes every pair alike.

States and keyframes (9.1.1, 9.1.3): a state is the crease's alpha and tau
control values and the pose. Frame 0 is the folded state, frame F the flat one
(alpha = tau = 0, pose zero: the crease pattern itself); frames between two
keyframes interpolate alpha, tau and pose linearly.

Pose alignment (9.1.3, figures 9-9, 9-10): a line through the segment's centre
(its vertex nearest the disc's centre) is fitted to each boundary crease by
least squares, and the segment is turned so that the two lines lie on two
neighbouring lateral edges of an equilateral pyramid with n edges and its apex
on the vertical axis. :meth:`RotationalDesign.fit_pose` then minimises the gap
over the pose (Levenberg-Marquardt from the aligned pose, the given ones and
zero).

Why gaps can close. A straight 2D crease that is folded (neither flat nor
folded completely) must be a straight line in 3D, a ruling of both surfaces
beside it (9.2.4); with rulings reaching it from the central crease it bends,
and the gap opens (16-22 mm mean at the bundled designs' meridian states). But
where the rulings slant forward (cot beta = (tau -+ alpha') / (k2d tan alpha) > 0
on both sides, tau > 0), they run out to the rim and leave a plane region
beside each boundary crease, which then *is* a straight line through the
segment's centre; the pyramid pose puts neighbouring lines together and the gap
falls to hundredths of a millimetre (the thesis saw the same slant, 9.2.3: "most rulings
end at the edge of the paper instead of the boundary crease"). On the crease's
concave side slanted rulings converge, so the slant has a limit before they
cross; segments with crossing rulings are not surfaces and are never accepted.
A curved boundary crease in plane regions on both sides is a plane curve in two
different planes, so it can close only where it is folded little: those designs
get a less folded final state (below). Folding on, the boundary creases close
towards 180 degrees (the neighbouring segments lie against each other) and would
then pass through each other; the folded state stops before that. The folded
states found are therefore pleated, cone-like forms, not ori-revo's sphere.

The folded state is computed here (the thesis took it from ori-revo):
:func:`folded_state` starts from the meridian guess of the issue (a planar
crease, tau = 0, the 3D curve a meridian of the sphere whose half circumference
is the crease's length, so alpha = arccos(k2d / k), which is case C), tries a
ladder of ruling slants (torsion) with the pose fitted to each, keeps the best
that is admissible (no crossing rulings, no boundary crease folded through 180
degrees), scales the fold down until one is and meets the gap target,
and refines alpha, tau and pose by least squares (:func:`optimise_state`: the
residuals are the gap's distances at the reference points, an anchor holding
alpha near its start so the frame keeps its stage of the fold, and a small
smoothness term on the control values).

:func:`optimise_keyframes` goes on beyond the thesis (9.2.4 asks for it): with
keyframes 0 and F, it takes the frame whose interpolated state is worst (ruling
inadmissible ones first, then the mean gap), starts it either from its interpolated
state or from its alpha with the torsion that keeps the ruling angles of the
keyframe before it (tau proportional to tan alpha, :func:`keep_rulings`: linear
interpolation of tau does not keep them, because k sin alpha = k2d tan alpha),
optimises it and makes it a keyframe, until every frame's mean gap is under 0.6
of the bound and no frame's rulings cross.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from .errors import GeometryError
from .geometry import rotation_from_vector

__all__ = [
    "RotationalDesign",
    "State",
    "check_state",
    "folded_state",
    "frame_checks",
    "gap_between",
    "keep_rulings",
    "optimise_keyframes",
    "optimise_state",
]


#: boundary-crease vertex indices of segment meshes, with the design's layout they were
#: found for (a mesh is looked at many times while a pose is fitted to it)
_BOUNDARY_VERTICES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _rotz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def gap_between(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance of each point (m, 3) to the nearest edge of a polyline (k, 3), (m,)."""
    a, b = polyline[:-1], polyline[1:]
    e = b - a
    ee = np.maximum(np.einsum("ij,ij->i", e, e), 1e-300)
    rel = points[:, None, :] - a[None]
    lam = np.clip(np.einsum("mij,ij->mi", rel, e) / ee, 0.0, 1.0)
    d = np.linalg.norm(a[None] + lam[..., None] * e[None] - points[:, None, :], axis=2)
    return d.min(axis=1)


def resample(polyline: np.ndarray, count: int) -> np.ndarray:
    """``count`` points at equal arc-length intervals along a polyline."""
    seg = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    u = np.linspace(0.0, s[-1], count)
    return np.stack([np.interp(u, s, polyline[:, j]) for j in range(polyline.shape[1])], -1)


@dataclass(frozen=True, eq=False)
class State:
    """The crease's alpha (rad) and tau (1/mm) control values and the segment pose
    ``(rx, ry, dx, dy)``: a rotation about a horizontal axis (its rotation vector; a turn
    about the vertical axis is taken up by the symmetry) and a horizontal offset, mm."""

    alpha: np.ndarray
    tau: np.ndarray
    pose: np.ndarray

    def __post_init__(self) -> None:
        for name in ("alpha", "tau", "pose"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        if self.pose.shape != (4,):
            raise GeometryError(f"expected a pose of 4 numbers (horizontal rotation vector rx, ry;"
                                f" offset dx, dy), got shape {self.pose.shape}", field="pose")
        if self.alpha.shape != self.tau.shape or self.alpha.ndim != 1:
            raise GeometryError(f"expected as many alpha as tau control values, got"
                                f" {self.alpha.shape} and {self.tau.shape}", field="tau")

    @property
    def vector(self) -> np.ndarray:
        return np.r_[self.alpha, self.tau, self.pose]

    def mix(self, other: State, w: float) -> State:
        """Linear interpolation, ``w`` = 0 this state, 1 the other."""
        return State((1 - w) * self.alpha + w * other.alpha, (1 - w) * self.tau + w * other.tau,
                     (1 - w) * self.pose + w * other.pose)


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
        import shapely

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
        from .paper import Paper

        return Paper.polygon(self.outline)

    @cached_property
    def disc(self):
        """The whole sheet (for bounds and texture coordinates)."""
        from .paper import Paper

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
        from .crease import Crease
        from .model import FoldModel

        c = Crease.from_2d(k2d=self.k2d, alpha=state.alpha, tau=state.tau,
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
        for curve in (right, right @ _rotz(2 * math.pi / self.n)[:2, :2].T):
            a, b = curve[:-1], curve[1:]
            e = b - a
            p = mesh.vertices_2d[rim]
            lam = np.clip(np.einsum("vij,ij->vi", p[:, None, :] - a[None], e)
                          / np.einsum("ij,ij->i", e, e), 0, 1)
            d = np.linalg.norm(a[None] + lam[..., None] * e[None] - p[:, None, :], axis=2)
            on = np.flatnonzero(d.min(axis=1) < 1e-6 * self.radius)
            out.append(rim[on[np.argsort(np.hypot(p[on, 0], p[on, 1]))]])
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
        ri, li = self.boundary_vertices(mesh)
        left = self.place(mesh.vertices_3d[li], pose, 0)
        right1 = self.place(mesh.vertices_3d[ri], pose, 1)
        return gap_between(resample(left, count), right1)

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
        from .strips import rigid_fit_batch

        src = np.array([[0, 0, 0], dr, dl, np.cross(dr, dl)])
        dst = np.array([[0, 0, 0], er, ell, np.cross(er, ell) * np.linalg.norm(np.cross(dr, dl)) / max(np.linalg.norm(np.cross(er, ell)), 1e-12)])
        rot, _ = rigid_fit_batch(src[None], dst[None])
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
        from scipy.optimize import least_squares

        best = None
        for p0 in (*starts, np.zeros(4)):
            res = least_squares(lambda p: self.gap(mesh, p), np.asarray(p0, float), diff_step=1e-6,
                                method="lm", max_nfev=200)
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
        from .mesh import Mesh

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

    def collisions(self, state: State, *, depth: float | None = None, mesh=None) -> int:
        """Face pairs of the whole model in ``state`` (its ``mesh`` when it is at hand) that
        pass through each other deeper than ``depth`` (mm, ``COLLISION_DEPTH_MM`` by
        default); 0 for the flat state (the collision test cannot separate coplanar faces;
        the segments tile the disc)."""
        if not np.any(state.alpha):
            return 0
        from .collision import self_intersections

        return len(self_intersections(mesh if mesh is not None else self.whole_mesh(state),
                                      tol=COLLISION_DEPTH_MM if depth is None else depth))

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
        the neighbour bends to the front (a valley seen from the front, FOLD's sign)."""
        e = seg.edges
        n_e = len(e)
        faces = seg.faces
        owner, of_vertex = {}, {}
        for f, ring in enumerate(faces):
            for u, v in zip(ring.tolist(), np.roll(ring, -1).tolist()):
                owner[(min(u, v), max(u, v))] = f
                of_vertex.setdefault(u, f)

        def face_of(edge):
            u, v = int(edge[0]), int(edge[1])
            return owner.get((min(u, v), max(u, v)), of_vertex.get(u, 0))

        p3 = self.place(seg.vertices_3d, state.pose, 0)
        normals = []
        for ring in faces:
            q = p3[ring]
            n = np.cross(q[1] - q[0], q[-1] - q[0])
            normals.append(n / max(np.linalg.norm(n), 1e-300))
        normals = np.array(normals)
        rset, lset = set(ri.tolist()), set(li.tolist())
        mid2 = 0.5 * (seg.vertices_2d[e[:, 0]] + seg.vertices_2d[e[:, 1]])
        turn = _rotz(2 * math.pi / self.n)
        right_edges = [k for k in range(n_e) if e[k, 0] in rset and e[k, 1] in rset]
        left_edges = [k for k in range(n_e) if e[k, 0] in lset and e[k, 1] in lset]
        out = np.zeros(n_e)
        for mine, theirs, rot in ((left_edges, right_edges, turn), (right_edges, left_edges, turn.T)):
            if not theirs:
                continue
            back = mid2[theirs] @ rot[:2, :2].T       # their edges in my place of the pattern
            for k in mine:
                j = theirs[int(np.argmin(np.linalg.norm(back - mid2[k], axis=1)))]
                f_me, f_th = face_of(e[k]), face_of(e[j])
                n_me = normals[f_me]
                n_th = normals[f_th] @ rot.T
                angle = math.degrees(math.acos(float(np.clip(n_me @ n_th, -1, 1))))
                # the neighbour's face bends to the front (valley, > 0) or the back
                toward = (p3[faces[f_th]].mean(axis=0) @ rot.T) - 0.5 * (p3[e[k, 0]] + p3[e[k, 1]])
                out[k] = angle if toward @ n_me > 0 else -angle
        return out


def check_state(design: RotationalDesign, state: State, *, samples: int | None = None, model=None):
    """``(mean gap, largest gap, inadmissible)`` of a state: the gap (mm, 9.2.2) with the
    state's own pose, and how many things make it no folded sheet: the segment's ruling
    crossings (pairs that cross inside the paper, rulings across the crease) plus the
    boundary-crease edges folded through 180 degrees (the neighbouring segments have
    passed through each other: the boundary folds the other way from the flat start).
    ``model``: the segment's FoldModel for the state's alpha and tau when it is at hand."""
    if not np.any(state.alpha):
        return 0.0, 0.0, 0
    try:
        fm = model if model is not None else design.segment(state, samples)
        mesh = fm.mesh()
    except GeometryError:
        return math.inf, math.inf, 1 << 30
    d = design.gap(mesh, state.pose)
    r = fm.report()
    return float(d.mean()), float(d.max()), int(r.crossings + r.rulings_across_crease
                                                + design.overfolded(mesh, state))


def keep_rulings(reference: State, alpha: np.ndarray) -> np.ndarray:
    """Torsion control values that keep the rulings' angles of ``reference`` at the fold
    angles ``alpha``: by (2.8), (2.9) with k sin(alpha) = k2d tan(alpha) (case B),
    cot(beta) stays as it is when tau scales with tan(alpha)."""
    ref = np.tan(np.clip(reference.alpha, 1e-9, None))
    return reference.tau * np.tan(alpha) / ref


def optimise_state(design: RotationalDesign, start: State, *, samples: int | None = None,
                   anchor: float = 0.5, smooth: float = 0.05, tau_max: float = 0.05,
                   max_evaluations: int = 40) -> tuple[State, dict]:
    """Lower the gap over the alpha and tau control values and the pose, from ``start``
    (least squares, scipy's Levenberg-Marquardt: the gap's nearest-edge distances are only
    piecewise smooth, where it converges far better than the trust-region methods; alpha
    within 0.2-88 degrees and |tau| <= ``tau_max`` are checked afterwards). The residuals
    are the gap's distances at its reference points (mm), ``anchor`` times the change of
    alpha from ``start`` (degrees: the frame stays at its stage of the fold instead of
    drifting to the trivially gapless flat sheet) and ``smooth`` times the steps between
    neighbouring alpha (degrees) and tau (1e-3/mm) control values. A result less admissible
    than the start (:func:`check_state`) or with a larger gap is pulled back along the way
    from the start until it is not. ``max_evaluations`` is scipy's ``max_nfev``. Returns the
    state and ``{"before", "after", "max", "inadmissible", "evaluations"}`` (mean and
    largest gaps, mm; the count of :func:`check_state`)."""
    from scipy.optimize import least_squares

    m = design.control_count
    count = [0]
    ref = 50
    a0 = np.degrees(start.alpha)

    def residuals(x):
        count[0] += 1
        state = State(x[:m], x[m:2 * m], x[2 * m:])
        try:
            d = design.gap(design.segment(state, samples).mesh(), state.pose, count=ref)
        except GeometryError:
            d = np.full(ref, 1e3)
        alpha = np.degrees(x[:m])
        return np.r_[d, anchor * (alpha - a0), smooth * np.diff(alpha), smooth * 1e3 * np.diff(x[m:2 * m])]

    lo = np.r_[np.full(m, math.radians(0.2)), np.full(m, -tau_max), np.full(2, -math.pi),
               np.full(2, -design.radius)]
    hi = np.r_[np.full(m, math.radians(88.0)), np.full(m, tau_max), np.full(2, math.pi),
               np.full(2, design.radius)]
    x0 = np.clip(start.vector, lo + 1e-12, hi - 1e-12)
    start = State(x0[:m], x0[m:2 * m], x0[2 * m:])
    before, _, crossed0 = check_state(design, start, samples=samples)
    res = least_squares(residuals, x0, diff_step=1e-6, method="lm", max_nfev=max_evaluations)
    x = res.x
    for _ in range(12):
        state = State(x[:m], x[m:2 * m], x[2 * m:])
        mean, top, crossed = check_state(design, state, samples=samples)
        if crossed <= crossed0 and mean <= before and np.all((x >= lo) & (x <= hi)):
            break
        x = 0.5 * (x + x0)
    else:
        state, (mean, top, crossed) = start, check_state(design, start, samples=samples)
    return state, {"before": before, "after": mean, "max": top, "inadmissible": crossed,
                   "evaluations": count[0]}


def folded_state(design: RotationalDesign, *, target: float | None = None,
                 samples: int | None = None) -> tuple[State, dict]:
    """The folded state (frame 0), computed. From :meth:`RotationalDesign.meridian_guess`
    (alpha of the meridian, tau = 0), torsion is tried at a ladder of ruling slants
    (cot beta = tau / (k2d tan alpha) in 0, +-1, +-2, 2.5, +-3, 4, the pose fitted to each)
    and the best admissible one is kept (:func:`check_state`: no crossing rulings, no
    boundary crease folded through 180 degrees). Where none is admissible, even the best
    leaves a mean gap over ``target`` (mm; 0.6 of the design's bound by default) or the
    whole model's faces pass through each other (:meth:`RotationalDesign.collisions`), the
    fold is scaled down (alpha times 0.95, 0.9, ...) until none of that holds: the most
    folded state that can meet the bound (the meridian's alpha folds the boundary creases through
    each other; a curved boundary crease can only close where it is folded little, see
    the module docstring). :func:`optimise_state` refines the result."""
    target = 0.6 * design.gap_bound if target is None else target
    guess = design.meridian_guess(samples=samples)
    k2d = np.abs(design.control_k2d)
    for scale in np.arange(1.0, 0.24, -0.05):
        alpha = scale * guess.alpha
        best = None
        for cot in (0.0, 1.0, -1.0, 2.0, -2.0, 2.5, 3.0, -3.0, 4.0):
            tau = cot * k2d * np.tan(alpha)
            trial = State(alpha, tau, guess.pose)
            try:
                fm = design.segment(trial, samples)
                mesh = fm.mesh()
            except GeometryError:
                continue
            trial = replace(trial, pose=design.fit_pose(mesh, guess.pose, design.aligned_pose(mesh)))
            mean, _, crossed = check_state(design, trial, samples=samples, model=fm)
            if best is None or (crossed > 0, mean) < best[0]:
                best = ((crossed > 0, mean), trial)
        if (best is not None and not best[0][0] and best[0][1] <= target
                and not design.collisions(best[1])):
            break
    if best is None:
        raise GeometryError("no folded state could be built for this crease pattern", field="k2d")
    state, info = optimise_state(design, best[1], samples=samples)
    if design.collisions(state):    # the refinement moved alpha into a collision
        state = best[1]
        info.update(zip(("after", "max", "inadmissible"), check_state(design, state, samples=samples)))
    info["start"] = float(check_state(design, guess, samples=samples)[0])
    info["scale"] = float(scale)
    return state, info


def frame_checks(design: RotationalDesign, states=None, *, samples: int | None = None) -> list[tuple]:
    """:func:`check_state` of every frame 0..F."""
    return [check_state(design, s, samples=samples) for s in (states or design.states())]


def _keyframe(design: RotationalDesign, frame: int, states, *, samples) -> tuple[State, dict]:
    """Frame ``frame`` optimised as a keyframe: started from its interpolated state or
    from its alpha with the torsion that keeps the rulings of the keyframe before it
    (times 0.7-1.4), whichever is admissible with the smallest gap once its pose is fitted."""
    keys = dict(design.keyframes)
    before = max(k for k in keys if k < frame)
    interp = states[frame]
    kept = keep_rulings(keys[before], interp.alpha)
    starts = [interp] + [State(interp.alpha, f * kept, interp.pose) for f in (1.0, 0.85, 1.2, 0.7, 1.4)]
    best = None
    for st in starts:
        try:
            fm = design.segment(st, samples)
            mesh = fm.mesh()
        except GeometryError:
            continue
        st = replace(st, pose=design.fit_pose(mesh, st.pose, design.aligned_pose(mesh)))
        mean, _, crossed = check_state(design, st, samples=samples, model=fm)
        if best is None or (crossed > 0, mean) < best[0]:
            best = ((crossed > 0, mean), st)
    return optimise_state(design, best[1], samples=samples)


def optimise_keyframes(design: RotationalDesign, *, bound: float | None = None,
                       margin: float = 0.6, collisions: bool = True, samples: int | None = None,
                       progress=None, max_keyframes: int | None = None):
    """The folded state (keyframe 0, from :func:`folded_state` unless the design has one)
    and further keyframes until every frame's mean gap is under ``margin`` times ``bound``
    (the design's ``gap_bound`` by default; the margin keeps frames clear of the bound
    rather than just under it) and every frame is admissible (:func:`check_state`). Each
    round takes the worst frame (inadmissible first, then the gap), optimises it as a
    keyframe (:func:`_keyframe`, :func:`optimise_state`) and interpolates again. Then, with
    ``collisions``, every other frame whose whole model passes through itself
    (:meth:`RotationalDesign.collisions`; typically neighbours crossing within a gap of an
    interpolated frame) is made a keyframe the same way. Returns the design with its
    keyframes and a log of what was done; ``progress(frame, info)`` is called after each
    keyframe."""
    bound = (design.gap_bound if bound is None else bound) * margin
    log = []

    def add(frame, state, info):
        nonlocal design
        design = design.with_keyframe(frame, state)
        log.append({"frame": frame, **info})
        if progress:
            progress(frame, info)

    if 0 not in dict(design.keyframes):
        add(0, *folded_state(design, target=bound, samples=samples))
    limit = max_keyframes if max_keyframes is not None else design.frames
    tried = set()
    while len(dict(design.keyframes)) < limit:
        states = design.states()
        checks = frame_checks(design, states, samples=samples)
        keyset = set(dict(design.keyframes)) | {design.frames}
        bad = [f for f in range(design.frames + 1) if f not in keyset and f not in tried
               and (checks[f][2] > 0 or checks[f][0] >= bound)]
        if not bad:
            break
        worst = max(bad, key=lambda f: (checks[f][2] > 0, checks[f][0]))
        tried.add(worst)
        state, info = _keyframe(design, worst, states, samples=samples)
        add(worst, state, {**info, "before": float(checks[worst][0])})
    while collisions and len(dict(design.keyframes)) < limit:
        states = design.states()
        keyset = set(dict(design.keyframes)) | {design.frames}
        hit = next((f for f in range(design.frames + 1) if f not in keyset | tried
                    and design.collisions(states[f])), None)
        if hit is None:
            break
        tried.add(hit)
        state, info = _keyframe(design, hit, states, samples=samples)
        add(hit, state, {**info, "before": float(check_state(design, states[hit], samples=samples)[0]),
                         "collided": True})
    return design, log


# -- the whole model, its motion and reports ----------------------------------------------------

from .developability import DevelopabilityReport

#: how deep (mm) faces of the whole model must pass through each other to count as a
#: collision: neighbouring segments meet within the gap along the boundary creases
COLLISION_DEPTH_MM = 0.1


@dataclass(frozen=True)
class RotationalReport(DevelopabilityReport):
    """A frame's report: the developability of one segment (the core's figures), the gap
    between neighbouring segments (9.2.2), the boundary creases' largest fold and how many
    boundary edges have folded through 180 degrees, and (when asked for) the face pairs of
    the whole model that pass through each other deeper than ``COLLISION_DEPTH_MM``."""

    frame: int = 0
    gap_mean: float = 0.0
    gap_max: float = 0.0
    gap_bound: float = 2.5
    boundary_fold_max_deg: float = 0.0
    boundary_overfolded: int = 0

    @property
    def failures(self) -> list[str]:
        out = list(super().failures)
        if self.gap_mean > self.gap_bound:
            out.append(f"mean gap {self.gap_mean:.3g} mm > {self.gap_bound:.3g} mm")
        if self.boundary_overfolded:
            out.append(f"{self.boundary_overfolded} boundary-crease edges folded through 180 degrees")
        return out

    def rows(self):
        return list(super().rows()) + [
            ("gap between segments mean / max [mm]", f"{self.gap_mean:.3e} / {self.gap_max:.3e}",
             f"{self.gap_bound:.3e}", "ok" if self.gap_mean <= self.gap_bound else "FAIL"),
            ("boundary fold max [deg] / edges past 180",
             f"{self.boundary_fold_max_deg:.1f} / {self.boundary_overfolded}", "0",
             "ok" if not self.boundary_overfolded else "FAIL")]


@dataclass(frozen=True, eq=False)
class RotationalFrame:
    """The whole model in one state: what the static exporters take."""

    design: RotationalDesign
    state: State
    frame: int = 0

    @property
    def name(self) -> str:
        return self.design.name

    @property
    def paper(self):
        return self.design.disc

    @cached_property
    def segment(self):
        return self.design.segment(self.state)

    def mesh(self):
        return self._mesh

    @cached_property
    def _mesh(self):
        return self.design.whole_mesh(self.state, segment_mesh=self.segment.mesh())

    def report(self, *, tolerance=None, collisions: bool = False) -> RotationalReport:
        """The frame's report; ``collisions`` also counts the whole model's face pairs that
        pass through each other deeper than ``COLLISION_DEPTH_MM`` (folded frames only: the
        collision test cannot separate the flat frame's coplanar faces)."""
        seg = self.segment
        base = seg.report(tolerance=tolerance)
        folded = bool(np.any(self.state.alpha))
        if folded:
            d = self.design.gap(seg.mesh(), self.state.pose)
            mean, top = float(d.mean()), float(d.max())
        else:
            mean = top = 0.0   # the flat frame is the pattern: the segments tile the disc
        fields = {f: getattr(base, f) for f in base.__dataclass_fields__}
        if collisions:
            fields["collisions"] = self.design.collisions(self.state, mesh=self.mesh())
        whole = self.mesh()
        folds = np.abs(whole.edge_fold_angle[whole.edge_kind == "boundary"])
        return RotationalReport(**fields, frame=self.frame, gap_mean=mean, gap_max=top,
                                gap_bound=self.design.gap_bound,
                                boundary_fold_max_deg=float(folds.max(initial=0.0)),
                                boundary_overfolded=self.design.overfolded(seg.mesh(), self.state))


@dataclass(frozen=True, eq=False)
class RotationalMotion:
    """Frames 0 (folded) .. F (flat) of a design: meshes, reports, for the motion exporters."""

    design: RotationalDesign

    @property
    def name(self) -> str:
        return self.design.name

    @property
    def paper(self):
        return self.design.disc

    @cached_property
    def frames(self) -> list[RotationalFrame]:
        return [RotationalFrame(self.design, s, f) for f, s in enumerate(self.design.states())]

    @property
    def model(self) -> RotationalFrame:
        """The folded state (frame 0)."""
        return self.frames[0]

    @property
    def n_frames(self) -> int:
        return len(self.frames)

    @cached_property
    def t(self) -> np.ndarray:
        return np.linspace(0.0, 1.0, self.n_frames)

    @cached_property
    def meshes(self) -> list:
        return [f.mesh() for f in self.frames]

    @cached_property
    def constant_topology(self) -> bool:
        m0 = self.meshes[0]
        return all(np.array_equal(m.face_indices, m0.face_indices)
                   and np.array_equal(m.face_offsets, m0.face_offsets) for m in self.meshes[1:])

    def reports(self, *, collisions: bool = False) -> list[RotationalReport]:
        if collisions not in self._reports:
            self._reports[collisions] = [f.report(collisions=collisions) for f in self.frames]
        return self._reports[collisions]

    @cached_property
    def _reports(self) -> dict:
        return {}

    def frame_rows(self, *, collisions: bool = False) -> list[dict]:
        keys = set(dict(self.design.keyframes)) | {self.design.frames}
        rows = []
        for r in self.reports(collisions=collisions):
            d = r.to_dict()
            d.pop("tolerance")
            rows.append({"frame": r.frame, "t": float(self.t[r.frame]), "keyframe": r.frame in keys, **d})
        return rows

    def summary(self, *, collisions: bool = False) -> dict:
        rows = self.frame_rows(collisions=collisions)
        return {"name": self.name, "segments": self.design.n, "frames": self.n_frames,
                "gap_bound_mm": self.design.gap_bound,
                "keyframes": sorted(set(dict(self.design.keyframes)) | {self.design.frames}),
                "gap_mean_max_mm": max(r["gap_mean"] for r in rows),
                "ok": all(r["ok"] for r in rows), "frame_reports": rows}
