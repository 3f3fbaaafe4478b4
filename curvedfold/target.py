"""Fitting a design to a target shape: points or a mesh in mm (``curvedfold fit``).

What a designer does with a scan, and what the C++ original's EvaluateOptimization
branch does for hand-given points: robust least squares (:mod:`curvedfold.fitting`, the
machinery the RGBD fit uses) over the control values that leave the crease pattern alone
and the rigid pose of the model in the target's frame, starting from the spec.

* One-crease models (:class:`~curvedfold.model.FoldModel`): the free control values of
  :func:`curvedfold.fitting.free_fields` (mode "2d": alpha and tau) and a pose (rotation
  vector, translation).
* Rotational designs (:class:`~curvedfold.rotational.RotationalDesign`): the folded
  state's alpha and tau control values, the segment pose (``State.pose``) and a pose of the
  whole model; with ``gap_weight`` the gap between neighbouring segments (9.2.2) joins the
  residuals, so that the fitted state stays one sheet.

Residuals: the signed distance of each target point (at most ``max_points``, drawn
uniformly; a mesh target is sampled by area) to the model's surface (exact: the nearest
point of the triangles not ruled out by a lower bound, by Ericson's method, signed by
that triangle's normal) over ``sigma`` mm, soft-L1 so that points off
the sheet or stray points cannot pull, plus the prior of the design's shape along the
crease. The start pose is the best of a few rigid ICP runs (identity and the principal
axes of the points against the model's, each sign). The result reports the distance of
every used point to the fitted surface (RMS, largest), each control value's change, the
pose, and the fitted model's developability. A solution whose rulings cross (which the design's
did not) is pulled back towards the start until they do not (:func:`_admissible`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import GeometryError
from .fitting import Controls, kabsch, pose_matrix, rotation_vector, solve
from .closest import closest_on_triangles, point_mesh_distance

__all__ = ["TargetFit", "fit_target", "sample_target", "MAX_FIT_POINTS"]

MAX_FIT_POINTS = 20_000   #: upper bound of ``max_points``


def sample_target(points: np.ndarray, triangles: np.ndarray | None, count: int, *, seed: int = 0) -> np.ndarray:
    """``count`` points of a target: drawn from a point set, or by area on a mesh's triangles."""
    rng = np.random.default_rng(seed)
    points = np.asarray(points, dtype=float)
    if triangles is None or len(triangles) == 0:
        if len(points) <= count:
            return points
        return points[rng.choice(len(points), count, replace=False)]
    tri = points[triangles]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    if not np.any(area > 0):
        raise GeometryError("the target mesh has no triangle of non-zero area", field="target")
    pick = rng.choice(len(tri), count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1
    u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
    t = tri[pick]
    return t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])


#: the relative cost reduction of one step at which a fit stops: with exact distances a fit
#: reaches the noise in a few steps and then creeps along its poorly seen directions (the end
#: control values) by 1e-7..1e-6 of the cost per step, to the evaluation limit
FIT_FTOL = 1e-5


def _closest(points: np.ndarray, tri: np.ndarray, *, chunk: int = 2_000_000):
    """The nearest point on the surface of triangles (m, 3, 3) to each point (n, 3):
    ``(signed distance (n,), nearest points (n, 3))``, signed by the triangle's normal.
    Exact, and fast on the long thin triangles of ruled surfaces: a triangle is no nearer
    than its longest edge less its height over that edge, so each point measures only the
    triangles that this bound does not rule out given the nearest triangle of its nearest
    vertex. (The owners of the nearest samples of the triangles, used before, missed the
    nearest of long thin triangles: up to 2 mm too far on a third of the points of a
    rotational model, and which they missed changed with the last bits of the mesh, so the
    fit's finite differences jumped.)"""
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=float)
    tri = np.asarray(tri, dtype=float)
    n, m = len(points), len(tri)
    e = np.linalg.norm(tri[:, [1, 2, 0]] - tri, axis=2)                 # edges ab, bc, ca
    k = np.argmax(e, axis=1)
    a = tri[np.arange(m), k]
    b = tri[np.arange(m), (k + 1) % 3]
    c = tri[np.arange(m), (k + 2) % 3]
    ab = b - a
    ll = np.maximum((ab * ab).sum(-1), 1e-300)
    height = np.linalg.norm(np.cross(ab, c - a), axis=1) / np.sqrt(ll)
    # an upper bound: the triangles at the nearest vertex
    verts = tri.reshape(-1, 3)
    _, v = cKDTree(verts).query(points)
    bound = np.linalg.norm(closest_on_triangles(points, tri[v // 3]) - points, axis=1)
    best, near, face = np.full(n, np.inf), np.zeros((n, 3)), np.zeros(n, dtype=np.int64)
    rows = max(1, chunk // max(m, 1))
    for s in range(0, n, rows):
        p = points[s:s + rows]
        rel = p[:, None, :] - a[None]
        lam = np.clip((rel * ab[None]).sum(-1) / ll[None], 0.0, 1.0)
        off = rel - lam[..., None] * ab[None]
        lower = np.sqrt((off * off).sum(-1)) - height[None]
        pi, ti = np.nonzero(lower <= bound[s:s + rows, None] + 1e-9)
        qi = closest_on_triangles(p[pi], tri[ti])
        di = np.linalg.norm(qi - p[pi], axis=1)
        order = np.lexsort((di, pi))                                    # each point's nearest first
        first = order[np.r_[True, pi[order][1:] != pi[order][:-1]]]
        at = s + pi[first]
        best[at], near[at], face[at] = di[first], qi[first], ti[first]
    t = tri[face]
    normal = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    side = np.sign(np.einsum("ij,ij->i", points - near, normal))
    return np.where(side == 0, 1.0, side) * best, near


def _signed_distance(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Signed distance of points (n, 3) to the surface of triangles (m, 3, 3) (:func:`_closest`)."""
    return _closest(points, tri)[0]


# -- what is fitted: one crease, or a rotational design ------------------------------------

@dataclass(frozen=True, eq=False)
class _CreaseProblem:
    controls: Controls

    @property
    def start(self):
        return self.controls.start

    @property
    def scale(self):
        return self.controls.scale

    names = property(lambda self: self.controls.names)

    def triangles(self, values):
        mesh = self.controls.build(values).mesh()
        return mesh.vertices_3d[mesh.triangles]

    def extra(self, values):
        return self.controls.prior(values)

    def result(self, values):
        return self.controls.build(values)

    def report(self, values):
        return self.controls.build(values).report()


@dataclass(frozen=True, eq=False)
class _RotationalProblem:
    design: object
    gap_weight: float = 1.0

    @property
    def state(self):
        keys = dict(self.design.keyframes)
        if 0 not in keys:
            raise GeometryError("a rotational fit starts from the folded state: give keyframe 0"
                                " (curvedfold rotational writes NAME.keyframes.toml)", field="rotational.keyframe")
        return keys[0]

    @property
    def start(self):
        return self.state.vector

    @property
    def scale(self):
        m = len(self.state.alpha)
        return np.r_[np.full(m, 0.05), np.full(m, 5e-4), np.full(2, 0.05), np.full(2, 5.0)]

    @property
    def names(self):
        m = len(self.state.alpha)
        return ([f"alpha[{i}]" for i in range(m)] + [f"tau[{i}]" for i in range(m)]
                + ["pose.rx", "pose.ry", "pose.dx", "pose.dy"])

    def _state(self, values):
        from .rotational import State

        m = len(self.state.alpha)
        return State(values[:m], values[m:2 * m], values[2 * m:])

    def triangles(self, values):
        state = self._state(values)
        seg = self.design.segment(state).mesh()
        tri = seg.triangles
        parts = [self.design.place(seg.vertices_3d, state.pose, i)[tri] for i in range(self.design.n)]
        return np.concatenate(parts) * np.array([1.0, 1.0, -1.0])   # the whole model is mirrored

    def extra(self, values):
        if not self.gap_weight:
            return np.zeros(0)
        state = self._state(values)
        try:
            return self.gap_weight * self.design.gap(self.design.segment(state).mesh(), state.pose)
        except GeometryError:
            return np.full(50, 1e3)

    def result(self, values):
        return self.design.with_keyframe(0, self._state(values))

    def report(self, values):
        from .rotational import RotationalFrame

        return RotationalFrame(self.design, self._state(values), 0).report()


@dataclass(frozen=True, eq=False)
class TargetFit:
    """A fit's result: the fitted model (or design), its pose ``(R, t)`` (model -> target),
    the distances of the used target points to the fitted surface and the changes."""

    fitted: object
    R: np.ndarray
    t: np.ndarray
    rms_mm: float
    max_mm: float
    start_rms_mm: float
    points: int
    evaluations: int
    names: list
    start_values: np.ndarray
    values: np.ndarray
    report: object = field(default=None)

    @property
    def changes(self) -> dict:
        """Each control value's start, fitted value and change."""
        return {n: {"start": float(a), "fitted": float(b), "change": float(b - a)}
                for n, a, b in zip(self.names, self.start_values, self.values)}

    def to_dict(self) -> dict:
        rep = self.report.to_dict() if self.report is not None else {}
        rep.pop("tolerance", None)
        return {"rms_mm": self.rms_mm, "max_mm": self.max_mm, "start_rms_mm": self.start_rms_mm,
                "points": self.points, "evaluations": self.evaluations, "controls": self.changes,
                "pose": {"rotation_vector": rotation_vector(self.R).tolist(), "translation_mm": self.t.tolist()},
                "developability": rep}


def _problem(model, gap_weight, smooth_deg, smooth_curvature):
    from .multicrease import Sheet
    from .rotational import RotationalDesign

    if isinstance(model, RotationalDesign):
        return _RotationalProblem(model, gap_weight)
    if isinstance(model, Sheet):
        raise GeometryError("fitting a sheet with added creases is not supported; fit its primary"
                            " crease's spec", field="crease")
    return _CreaseProblem(Controls(model, smooth_deg=smooth_deg, smooth_curvature=smooth_curvature))


def _icp(points, tri, R, t, steps=15):
    """Rigid ICP (closest points on the model's triangles, Kabsch) from ``(R, t)``."""
    for _ in range(steps):
        # the points in the model's frame, their nearest points on the model
        _, near = _closest((points - t) @ R, tri)
        R, t = kabsch(near, points)
    d = _closest((points - t) @ R, tri)[0]
    return R, t, float(np.mean(np.minimum(np.abs(d), 20.0) ** 2))


def _start_pose(points, tri):
    """The best of rigid ICP runs from identity and the principal axes (each sign)."""
    verts = tri.reshape(-1, 3)
    cm, cp = verts.mean(axis=0), points.mean(axis=0)
    _, _, vm = np.linalg.svd(verts - cm, full_matrices=False)
    _, _, vp = np.linalg.svd(points - cp, full_matrices=False)
    starts = [(np.eye(3), np.zeros(3)), (np.eye(3), cp - cm)]
    for sx in (1, -1):
        for sy in (1, -1):
            s = np.diag([sx, sy, sx * sy])
            R = vp.T @ s @ vm
            if np.linalg.det(R) < 0:
                R = vp.T @ np.diag([sx, sy, -sx * sy]) @ vm
            starts.append((R, cp - R @ cm))
    few = points[np.random.default_rng(1).choice(len(points), min(400, len(points)), replace=False)]
    best = None
    for R, t in starts:
        R, t, cost = _icp(few, tri, R, t, steps=8)
        if best is None or cost < best[0]:
            best = (cost, R, t)
    return best[1], best[2]


def fit_target(model, points: np.ndarray, *, triangles: np.ndarray | None = None, max_points: int = 2000,
               sigma: float = 1.0, seed: int = 0, max_evaluations: int = 400, gap_weight: float = 1.0,
               pose: tuple | None = None, smooth_deg: float = 10.0, smooth_curvature: float = 5e-3) -> TargetFit:
    """Fit ``model`` (a one-crease FoldModel or a RotationalDesign with keyframe 0) to target
    ``points (n, 3)`` mm (a mesh when ``triangles (m, 3)`` is given): see the module
    docstring. ``pose``: a start ``(R, t)`` instead of the ICP search. ``smooth_deg`` and
    ``smooth_curvature``: the prior's scales (:class:`~curvedfold.fitting.Controls`), weaker
    than the RGBD fit's: dense points see every control value."""
    if not 3 <= max_points <= MAX_FIT_POINTS:
        raise GeometryError(f"expected max_points in 3..{MAX_FIT_POINTS}, got {max_points}", field="max_points")
    prob = _problem(model, gap_weight, smooth_deg, smooth_curvature)
    pts = sample_target(points, triangles, max_points, seed=seed)
    if len(pts) < 3:
        raise GeometryError(f"a fit needs at least 3 target points, got {len(pts)}", field="target")
    x0 = np.asarray(prob.start, dtype=float)
    tri0 = prob.triangles(x0)
    R0, t0 = pose if pose is not None else _start_pose(pts, tri0)
    n = len(x0)
    p0 = np.r_[x0, rotation_vector(R0), t0]
    scale = np.r_[prob.scale, np.full(3, 0.05), np.full(3, 5.0)]
    count = [0]
    n_extra = len(prob.extra(x0))
    bad = np.full(len(pts) + n_extra, 50.0)

    def residuals(p):
        count[0] += 1
        R, t = pose_matrix(p[n:])
        try:
            tri = prob.triangles(p[:n])
        except (GeometryError, ValueError):
            return bad
        # the points in the model's frame: distances are the same, the model is not moved
        local = (pts - t) @ R
        d = _signed_distance(local, tri)
        return np.r_[d / sigma, prob.extra(p[:n])]

    start_rms = float(np.sqrt(np.mean(point_mesh_distance((pts - t0) @ R0, tri0)[0] ** 2)))
    sol = solve(residuals, p0, scale, max_evaluations=max_evaluations, f_scale=2.0, ftol=FIT_FTOL)
    x, report = _admissible(prob, sol.x, p0, n)
    values = x[:n]
    R, t = pose_matrix(x[n:])
    tri = prob.triangles(values)
    d = point_mesh_distance((pts - t) @ R, tri)[0]
    return TargetFit(prob.result(values), R, t, float(np.sqrt(np.mean(d ** 2))), float(d.max()), start_rms,
                     len(pts), count[0], list(prob.names), x0, values, report)


def _admissible(prob, x, p0, n, *, steps: int = 12):
    """The solution, or, when its rulings cross and the start's do not, the solution pulled back
    along the way from the start (halving) until they do not: a fit never hands back crossing
    rulings that the design did not have. Returns the values and the fitted model's report."""
    def crossings(values):
        try:
            rep = prob.report(values)
        except (GeometryError, ValueError):
            return None, 1 << 30
        return rep, int(rep.crossings)

    rep, crossed = crossings(x[:n])
    if crossed == 0:
        return x, rep
    rep0, crossed0 = crossings(p0[:n])
    if crossed0 > 0:
        return x, rep
    for _ in range(steps):
        x = 0.5 * (x + p0)
        rep, crossed = crossings(x[:n])
        if crossed == 0:
            return x, rep
    return p0, rep0
