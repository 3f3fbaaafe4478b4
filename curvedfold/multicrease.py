"""Several creases on one sheet: added B-spline creases, costs, optimisation, trimming (chapter 8).

The primary crease (crease 0) is a :class:`~curvedfold.model.FoldModel`.
An *added* crease lies on one side of a crease already on the sheet, on the
developable surface there, and makes a new surface beyond it (8.1.2):

1. Its 2D curve is a cubic B-spline with six control points and the knot
   vector {0,0,0,0,1,2,3,3,3,3}; a free-form polyline is fitted by least
   squares (its ends kept), see :func:`fit_bspline`.
2. It is discretised at its intersections with the rulings of the surface it
   lies on (Newton on the exact spline), so every vertex ``Y_i`` sits on a
   ruling ``O_i + s_i r_i`` of that surface and its 3D position is exactly
   ``O3_i + s_i r3_i``: the lifted 3D curve lies on the surface.
3. Its Frenet frame, curvature and torsion come from the 3D vertices as a
   function of the spline parameter, by local quartic fits (five vertices,
   unequal spacing): tangent to fourth order, curvature to third, torsion to
   second. This replaces the thesis's three-vertex formulas (6.1)-(6.5),
   which are first order on unequal spacing.
4. Folding angle (8.1.2 asks for the angle between N and the inner rulings
   projected to the normal plane; this is the same angle, written without a
   projection): with ``N_s`` the unit vector in the inner surface normal to T
   pointing to the right of the added crease and ``n_s = T x N_s``, the
   curvature vector splits into ``k cos(alpha) = kappa . N_s`` (the geodesic
   curvature, which must equal the 2D curvature of the spline: a check,
   reported as ``geodesic_error``) and ``k sin(alpha) = +- kappa . n_s`` (the
   normal curvature; + where the inner side is the crease's left). So
   ``alpha = atan(k_n / k2d)`` with the sign of DESIGN.md (alpha > 0 is a
   mountain, seen from the front), and k sin(alpha), the denominator of
   (2.8), (2.9), is the normal curvature itself. Everything is computed in
   the physical frame (a valley primary is already mirrored), where (2.8) to
   (2.11) hold unchanged.
5. The inner ruling angle is exact (the inner surface's ruling reversed,
   8.1.2: ``r_L^Rj = -r_Ri``); adding (2.8) and (2.9) gives the outer one,
   ``cot beta_out = 2 tau / (k sin alpha) - cot beta_in``; 3D and 2D outer
   rulings by (2.10), (2.11), cast to the outline. Where k sin(alpha) = 0
   (the sheet flat there) the outer rulings continue the inner ones.
6. Knots: the cubic B-spline's third derivative jumps at t = 1 and 2, so the
   torsion and the outer ruling angle jump there (by tens of degrees for a
   spline that only approximates a circle). A vertex at each knot carries two
   outer rulings, the left and right limits, and the planar fan between them
   (the smooth surface's cone at that point is a planar sector: both limits
   lie in the outer tangent plane there). Its inner side gets a ruling too,
   interpolated between its two neighbours from a point on the inner crease's
   chord, so its angle sum closes. A crossing within 2 % of a spacing of a
   knot carries the fan itself. Knots and cut ends sit on the smooth lifted
   curve (the polynomial fit), not on the chordal mesh: the outer rulings are
   made for the curve, and a point on a chord would be off it by the chord's
   sag, a first-order angle defect.
A crease's mountain or valley is not a free choice here: the inner surface
and the 2D curve fix alpha. A spec's ``assignment`` for an added crease is
checked against it.

Crease ends (8.1.1): where the spline crosses the outline between two rulings
of its surface, the crease is cut there. Where it ends inside the sheet, it is
extended straight along its end tangent to the outline, as in the core
(``"extension"``); where it runs past the last ruling of its surface, over a
flat end face of the crease it lies on, it goes on there (``"flat"``). In both
cases the outer side there is one flat face (the plane of the last outer
ruling and the end tangent), the inner side stays the surface it lies on, and
the two do not meet: the mesh gets a slit along that stretch and
:attr:`AddedGeometry.gaps` measures it (figure 8-5 (c)). Faces on both sides
stay isometric to their pieces of the sheet.

Assembly: the sheet starts as the primary's mesh. Each added crease cuts the
faces of its surface along its 2D path (faces clipped with shapely, new
vertices snapped to the path's vertices or interpolated on the edge they lie
on), drops what lies beyond, and adds its own strip: one quad per pair of
neighbouring outer rulings, end faces, paper corners placed by the face's
rigid map. Creases are processed in the order given; each must lie on a
surface already built. Trims (8.1.4) come first: the sheet is cut along them
(the side away from the primary crease's middle removed) and everything is cast
onto what is left, so rulings end on the trim and no face is cut afterwards.

Costs (8.1.3): :func:`cost_area` (7.1), :func:`cost_tau` (7.2),
:func:`cost_beta` (7.3), and :func:`cost_pairs` (every crossing pair, which
Cost_A misses when rulings cross far from their neighbours); :func:`try_move`
(input mode ii) and :func:`optimize` (mode iii: the thesis's local search, or
a scipy method), both per crease on its surface.

Limits. A fan at a knot of an added crease is planar; a further crease that
crosses it could not fold there (its normal curvature is 0 on the fan), which
is not modelled: the derivative fits stop at the fan and the report fails the
design, naming the crease (``fans_crossed``). The sheet is built one design at a time (a motion loops over frames in
Python); the primary's own construction stays batched.
"""

from __future__ import annotations

import math
from contextvars import ContextVar
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Sequence

import numpy as np

from .errors import GeometryError

__all__ = [
    "KNOTS", "fit_bspline", "bspline", "AddedCrease", "Trim", "Surface", "AddedGeometry",
    "added_geometry", "cost_area", "cost_tau", "cost_beta", "COSTS",
]

#: Knot vector of an added crease's B-spline (8.1.2): cubic, six control points.
KNOTS = np.array([0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0])
DEGREE = 3
N_CONTROL = 6
T_END = 3.0


def bspline(control: np.ndarray):
    """The scipy BSpline of six 2D control points on :data:`KNOTS`."""
    from scipy.interpolate import BSpline

    c = np.asarray(control, dtype=float)
    if c.shape != (N_CONTROL, 2):
        raise GeometryError(f"expected {N_CONTROL} control points [x, y], got an array of shape {c.shape}",
                            field="control_points")
    return BSpline(KNOTS, c, DEGREE)


def fit_bspline(points) -> np.ndarray:
    """Six control points of the B-spline fitting a free-form polyline (8.1.2), (6, 2).

    The polyline is resampled evenly along its length (so a hand-drawn curve
    with few or unevenly spaced points is fitted as drawn), parameterised by
    arc length on [0, 3]; the end control points are the polyline's ends and
    the four inner ones are the least-squares fit.
    """
    from scipy.interpolate import BSpline

    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise GeometryError(f"expected a list of points [x, y], got an array of shape {p.shape}",
                            field="points")
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    p = p[np.r_[True, seg > 1e-9]]
    if len(p) < 2:
        raise GeometryError(f"expected at least 2 distinct points, got {len(p)}", field="points")
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
    u = np.linspace(0.0, s[-1], 64)
    q = np.c_[np.interp(u, s, p[:, 0]), np.interp(u, s, p[:, 1])]
    t = np.clip(T_END * u / s[-1], 0.0, T_END)
    basis = BSpline.design_matrix(t, KNOTS, DEGREE).toarray()  # (64, 6)
    rhs = q - np.outer(basis[:, 0], p[0]) - np.outer(basis[:, -1], p[-1])
    inner, *_ = np.linalg.lstsq(basis[:, 1:-1], rhs, rcond=None)
    return np.vstack([p[0], inner, p[-1]])


@dataclass(frozen=True, eq=False)
class AddedCrease:
    """An added crease as designed: the surface it lies on and its B-spline.

    ``on`` is the index of the crease whose surface it lies on (0 the primary),
    ``side`` "left" or "right" of that crease. ``assignment`` (optional) is
    checked against the fold the geometry gives. ``optimize`` (optional):
    ``{"cost": "crossing", "then": "torsion", "method": "local"}``.
    """

    on: int
    side: str
    control_points: np.ndarray
    assignment: str | None = None
    optimize: dict | None = None

    def __post_init__(self) -> None:
        if self.side not in ("left", "right"):
            raise GeometryError(f"expected 'left' or 'right', got {self.side!r}", field="side")
        c = np.array(self.control_points, dtype=float)
        if c.shape != (N_CONTROL, 2) or not np.all(np.isfinite(c)):
            raise GeometryError(f"expected {N_CONTROL} finite control points [x, y], got shape {c.shape}",
                                field="control_points")
        c.setflags(write=False)
        object.__setattr__(self, "control_points", c)

    @classmethod
    def from_points(cls, points, *, on: int = 0, side: str = "right", **kw) -> "AddedCrease":
        """An added crease fitted to a free-form polyline (see :func:`fit_bspline`)."""
        return cls(on=on, side=side, control_points=fit_bspline(points), **kw)

    def moved(self, index: int, delta) -> "AddedCrease":
        """This crease with control point ``index`` moved by ``delta`` (mm)."""
        c = np.array(self.control_points)
        c[index] += np.asarray(delta, dtype=float)
        return replace(self, control_points=c)


@dataclass(frozen=True, eq=False)
class Trim:
    """A free-form trimming curve (8.1.4): the sheet beyond it, on the side away
    from the primary crease, is removed. A polyline, extended straight at both
    ends to the outline."""

    points: np.ndarray

    def __post_init__(self) -> None:
        p = np.array(self.points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 2 or not np.all(np.isfinite(p)):
            raise GeometryError(f"expected at least 2 finite points [x, y], got shape {p.shape}",
                                field="points")
        p.setflags(write=False)
        object.__setattr__(self, "points", p)


@dataclass(frozen=True, eq=False)
class Surface:
    """The rulings of one side of one crease on the sheet, in crease order.

    ``origin_*`` are crease vertices, ``direction_*`` unit rulings, ``length``
    the ruling length in the sheet (2D = 3D); ``tau`` the torsion of the
    crease at each origin (mountain form for the primary) and ``vertex`` the
    index of that crease vertex.
    """

    crease: int
    side: str
    origin_2d: np.ndarray
    origin_3d: np.ndarray
    direction_2d: np.ndarray
    direction_3d: np.ndarray
    length: np.ndarray
    tau: np.ndarray
    vertex: np.ndarray

    @property
    def letter(self) -> str:
        return "L" if self.side == "left" else "R"

    @cached_property
    def end_2d(self) -> np.ndarray:
        return self.origin_2d + self.length[:, None] * self.direction_2d

    @cached_property
    def end_3d(self) -> np.ndarray:
        return self.origin_3d + self.length[:, None] * self.direction_3d


def _cross2(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def _local_derivatives(t: np.ndarray, x: np.ndarray, order: int = 3, width: int = 5,
                       group: np.ndarray | None = None) -> list[np.ndarray]:
    """Derivatives 1..order of samples ``x (m, d)`` at their own parameters ``t (m,)``.

    A polynomial of degree ``width - 1`` through ``width`` neighbouring samples
    (shifted inwards at the ends), differentiated at the sample; batched.
    With ``group (m,)`` (sorted labels) a stencil never mixes groups: the
    B-spline's third derivative jumps at its knots, and a stencil across a
    knot would smear that jump into its neighbours.
    """
    m = len(t)
    if group is None:
        group = np.zeros(m, dtype=np.int64)
    bounds = np.flatnonzero(np.r_[True, group[1:] != group[:-1], True])
    lo = np.repeat(bounds[:-1], np.diff(bounds))
    hi = np.repeat(bounds[1:], np.diff(bounds))          # group of sample j is [lo_j, hi_j)
    few = hi - lo < min(width, m)                         # too small a group: use its neighbours
    lo, hi = np.where(few, 0, lo), np.where(few, m, hi)
    w = np.minimum(width, hi - lo)                        # (m,)
    wmax = int(w.max())
    start = np.clip(np.arange(m) - w // 2, lo, hi - w)
    k = np.arange(wmax)
    idx = np.minimum(start[:, None] + k, hi[:, None] - 1)   # padded by repeats beyond w
    real = k[None, :] < w[:, None]
    dt = t[idx] - t[:, None]
    scale = np.maximum(np.abs(np.where(real, dt, 0.0)).max(axis=1), 1e-300)[:, None]
    # padded rows and columns become the identity, so every system keeps its own degree
    v = np.where(real[:, :, None] & real[:, None, :], (dt / scale)[:, :, None] ** k, 0.0)
    v = v + (~real)[:, :, None] * np.eye(wmax)[None]
    rhs = np.where(real[:, :, None], x[idx], 0.0)
    coef = np.linalg.solve(v, rhs)                        # (m, wmax, d)
    out = []
    for j in range(1, order + 1):
        cj = coef[:, j, :] if j < wmax else np.zeros_like(x)
        cj = np.where((j < w)[:, None], cj, 0.0)
        out.append(math.factorial(j) * cj / scale ** j)
    return out


@dataclass(frozen=True, eq=False)
class AddedGeometry:
    """An added crease computed on its surface (8.1.2): vertices, frames, parameters,
    outer rulings, ends.

    Path vertices run from the outline (``x2d[0]``) to the outline
    (``x2d[-1]``); ``curved`` marks the vertices on the spline: its crossings
    with the inner surface's rulings (``ruling`` >= 0) and its knots t = 1, 2
    (``ruling`` = -2); the others are the two outline ends (-1) and the
    crossings on straight extensions. ``x3d`` is every vertex on the inner
    surface. The arrays ``T2d, N2d, T, N, B, k2d, k, tau, alpha, beta_in,
    beta_out`` are given per outer ruling (``outer``): one per curved vertex,
    two at a knot (its left and right limits: the torsion, and so the outer
    ruling angle, jumps there), in the physical frame (alpha > 0 a mountain).
    """

    index: int
    crease: AddedCrease
    inner: Surface
    control_points: np.ndarray
    t: np.ndarray
    x2d: np.ndarray
    x3d: np.ndarray
    curved: np.ndarray
    ruling: np.ndarray            # index into inner's rulings, -1 at the two outline ends
    T2d: np.ndarray
    N2d: np.ndarray
    T: np.ndarray
    N: np.ndarray
    B: np.ndarray
    k2d: np.ndarray
    k: np.ndarray
    tau: np.ndarray
    alpha: np.ndarray
    beta_in: np.ndarray
    beta_out: np.ndarray
    undefined: np.ndarray
    outer: Surface
    outer_param: np.ndarray       # outline parameter of each outer ruling's end
    end_kind: tuple[str, str]     # "cut", "extension" or "flat" (see the module docstring)
    end_param: tuple[float, float]
    flat_maps: tuple              # (origin2, origin3, frame2 (2,2), frame3 (2,3)) at both ends
    geodesic_error: float         # max |kappa . N_s - k2d| over the curved vertices, 1/mm
    tau_inner: np.ndarray         # torsion of the crease it lies on, at each outer ruling
    #: (path index, inner ruling i, origin_2d, origin_3d): path vertices between the inner
    #: rulings i and i + 1 (knots, outline ends) and the interpolated inner ruling to them
    interpolated: tuple = ()
    #: fans of the inner surface the crease crosses (see the module docstring, Limits)
    fans_crossed: int = 0

    @cached_property
    def s(self) -> np.ndarray:
        """Arc length along the 2D crease path at each outer ruling, mm."""
        along = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(self.x2d, axis=0), axis=1))]
        return along[self.outer.vertex]

    @property
    def beta_left(self) -> np.ndarray:
        """beta_L at each outer ruling (the inner side's for a crease on a right side)."""
        return self.beta_in if self.crease.side == "right" else self.beta_out

    @property
    def beta_right(self) -> np.ndarray:
        return self.beta_out if self.crease.side == "right" else self.beta_in

    @cached_property
    def flat_ratio(self) -> tuple[np.ndarray, np.ndarray]:
        """``(t, 2 tau / (k sin alpha))`` at the outer rulings (increasing t): what a flat
        state of the same crease takes as its limit (see :func:`added_geometry`)."""
        t = self.t[self.outer.vertex]
        ratio = 1.0 / np.tan(self.beta_out) + 1.0 / np.tan(self.beta_in)
        return t, ratio

    @property
    def outer_side(self) -> str:
        return "left" if self.inner_side == "right" else "right"

    @property
    def inner_side(self) -> str:
        """The side of the added crease that faces the surface it lies on."""
        return "left" if self.crease.side == "right" else "right"

    @cached_property
    def assignment(self) -> str:
        """"mountain" or "valley", by the mean folding angle (flat: as designed, else mountain)."""
        mean = float(np.mean(self.alpha))
        if abs(mean) <= 1e-12:
            return self.crease.assignment or "mountain"
        return "mountain" if mean > 0 else "valley"

    @cached_property
    def extension_vertices(self) -> tuple[np.ndarray, np.ndarray]:
        """Path indices of the start and the end stretch outside the curved run that lie on
        a straight extension (the outline end included), empty where the end is cut."""
        c = np.flatnonzero(self.curved)
        first, last = int(c[0]), int(c[-1])
        start = np.arange(0, first) if self.end_kind[0] != "cut" else np.arange(0)
        end = np.arange(last + 1, len(self.t)) if self.end_kind[1] != "cut" else np.arange(0)
        return start, end

    def flat_position(self, which: int, p2: np.ndarray) -> np.ndarray:
        """3D position of 2D points on the flat end face ``which`` (0 start, 1 end)."""
        o2, o3, f2, f3 = self.flat_maps[which]
        return o3 + ((p2 - o2) @ f2.T) @ f3

    @cached_property
    def gaps(self) -> tuple[float, float]:
        """Largest distance, mm, between the inner surface and the outer flat face along
        each straight extension (0 where the crease is cut at the outline)."""
        out = []
        for which, idx in enumerate(self.extension_vertices):
            if len(idx) == 0:
                out.append(0.0)
                continue
            d = np.linalg.norm(self.flat_position(which, self.x2d[idx]) - self.x3d[idx], axis=1)
            out.append(float(d.max()))
        return out[0], out[1]


def _samples(t_lo: float, t_hi: float, dense: int) -> np.ndarray:
    """Parameters sampling the extended curve: dense on the spline, one step on each
    straight extension (where every test is linear and so exact)."""
    return np.r_[min(t_lo, 0.0) - 1e-12, np.linspace(0.0, T_END, dense), max(t_hi, T_END) + 1e-12]


def _ruling_crossings(spline, origin, direction, length, t_lo, t_hi, *, dense: int = 601):
    """Every crossing of the (extended) spline with the ruling segments: (ruling, t, s).

    ``t`` may run below 0 and above 3, where the curve continues straight along
    its end tangent.
    """
    d1 = spline.derivative(1)
    c0, c3 = spline(0.0), spline(T_END)
    e0, e3 = d1(0.0), d1(T_END)

    def curve(t):
        t = np.asarray(t, dtype=float)
        inside = np.clip(t, 0.0, T_END)
        p = spline(inside)
        p = np.where((t < 0)[..., None], c0 + t[..., None] * e0, p)
        return np.where((t > T_END)[..., None], c3 + (t - T_END)[..., None] * e3, p)

    def tangent(t):
        t = np.asarray(t, dtype=float)
        d = d1(np.clip(t, 0.0, T_END))
        d = np.where((t < 0)[..., None], e0, d)
        return np.where((t > T_END)[..., None], e3, d)

    td = _samples(t_lo, t_hi, dense)
    pd = curve(td)
    f = _cross2(direction[:, None, :], pd[None, :, :] - origin[:, None, :])   # (n, dense)
    i, k = np.nonzero(np.sign(f[:, :-1]) * np.sign(f[:, 1:]) <= 0)
    keep = ~((f[i, k] == 0) & (k > 0))                       # a zero sample counts once
    i, k = i[keep], k[keep]
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(f[i, k] != f[i, k + 1], f[i, k] / (f[i, k] - f[i, k + 1]), 0.0)
    t = td[k] + frac * (td[k + 1] - td[k])
    for _ in range(4):  # Newton on cross(d, C(t) - o) = 0
        g = _cross2(direction[i], curve(t) - origin[i])
        dg = _cross2(direction[i], tangent(t))
        step = np.where(np.abs(dg) > 1e-300, g / np.where(dg == 0, 1.0, dg), 0.0)
        t = np.clip(t - step, td[k], td[k + 1])
    s = np.einsum("ij,ij->i", curve(t) - origin[i], direction[i])
    ok = (s > -1e-9) & (s < length[i] + 1e-9)
    return i[ok], t[ok], s[ok], curve, tangent


def _outline_hits(paper, curve, tangent, t_lo, t_hi, *, dense: int = 601):
    """Parameters in [t_lo, t_hi] where the curve crosses the paper outline (sorted)."""
    td = _samples(t_lo, t_hi, dense)
    pd = curve(td)
    a, e = paper.edges
    f = _cross2(e[:, None, :], pd[None, :, :] - a[:, None, :])          # (edges, samples)
    j, k = np.nonzero(np.sign(f[:, :-1]) * np.sign(f[:, 1:]) < 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = f[j, k] / (f[j, k] - f[j, k + 1])
    t = td[k] + frac * (td[k + 1] - td[k])
    for _ in range(4):  # Newton on cross(e, C(t) - a) = 0
        g = _cross2(e[j], curve(t) - a[j])
        dg = _cross2(e[j], tangent(t))
        t = np.clip(t - np.where(dg != 0, g / np.where(dg == 0, 1.0, dg), 0.0), td[k], td[k + 1])
    u = np.einsum("ij,ij->i", curve(t) - a[j], e[j]) / np.einsum("ij,ij->i", e[j], e[j])
    ok = (u >= -1e-12) & (u <= 1 + 1e-12)
    return np.unique(t[ok])


#: a crossing nearer a knot than this fraction of the spacing there carries the knot's fan
_SNAP = 0.02


def _poly_at(t: np.ndarray, x: np.ndarray, at: float, order: int) -> list[np.ndarray]:
    """Value and derivatives 1..order at ``at`` of the polynomial through samples ``x (w, d)``."""
    dt = t - at
    scale = max(float(np.abs(dt).max()), 1e-300)
    v = (dt / scale)[:, None] ** np.arange(len(t))
    coef = np.linalg.solve(v, x)
    return [math.factorial(j) * coef[j] / scale ** j if j < len(t) else np.zeros(x.shape[1])
            for j in range(order + 1)]


def _interpolated_ruling(inner: Surface, i: int, p2: np.ndarray):
    """The ruling through 2D point ``p2`` between the surface's rulings ``i`` and ``i + 1``:
    its origin moves linearly along the crease chord and its direction linearly between
    the two rulings'. Returns ``(origin_2d, origin_3d, point_3d, direction_2d,
    direction_3d)``, or None where p2 lies outside that strip."""
    if not 0 <= i < len(inner.length) - 1:
        return None
    o2, o3 = inner.origin_2d[i], inner.origin_3d[i]
    e2, e3 = inner.origin_2d[i + 1] - o2, inner.origin_3d[i + 1] - o3
    a, dv = inner.direction_2d[i], inner.direction_2d[i + 1] - inner.direction_2d[i]
    q = p2 - o2
    c0 = float(_cross2(a, q))
    c1 = float(_cross2(dv, q) - _cross2(a, e2))
    c2 = float(-_cross2(dv, e2))
    if abs(c2) > 1e-14 * (abs(c1) + abs(c0) + 1e-300):
        disc = c1 * c1 - 4 * c2 * c0
        if disc < 0:
            return None
        r = np.sqrt(disc)
        roots = [(-c1 - r) / (2 * c2), (-c1 + r) / (2 * c2)]
    elif abs(c1) > 0:
        roots = [-c0 / c1]
    else:
        return None
    roots = [lam for lam in roots if -1e-9 <= lam <= 1 + 1e-9]
    if not roots:
        return None
    lam = float(np.clip(min(roots, key=lambda x: abs(x - 0.5)), 0.0, 1.0))
    x2, x3 = o2 + lam * e2, o3 + lam * e3
    d2 = p2 - x2
    dist = float(np.linalg.norm(d2))
    if dist <= 0 or float(d2 @ ((1 - lam) * a + lam * inner.direction_2d[i + 1])) <= 0:
        return None
    d3 = _unit((1 - lam) * inner.direction_3d[i] + lam * inner.direction_3d[i + 1])
    return x2, x3, x3 + dist * d3, d2 / dist, d3


def _crease_frame(side: str, d1, d2, d3, c1, c2, in2, in3, limit=None) -> dict:
    """Frames and parameters of an added crease at some points (steps 3-5 of the module
    docstring): 3D derivatives ``d1..d3`` of the lifted curve and 2D ones ``c1, c2`` of
    the spline in its parameter, the inner surface's unit rulings ``in2, in3`` there."""
    speed = np.linalg.norm(d1, axis=1)
    T = d1 / speed[:, None]
    kappa = (d2 - np.einsum("ij,ij->i", d2, T)[:, None] * T) / speed[:, None] ** 2
    b_vec = np.cross(d1, d2)
    bb = np.einsum("ij,ij->i", b_vec, b_vec)
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.where(bb > 1e-300, np.einsum("ij,ij->i", b_vec, d3) / bb, 0.0)
    sp2 = np.linalg.norm(c1, axis=1)
    T2d = c1 / sp2[:, None]
    N2d = np.c_[T2d[:, 1], -T2d[:, 0]]
    k2d = -_cross2(c1, c2) / sp2 ** 3
    sign = 1.0 if side == "right" else -1.0   # the inner side is the crease's left / right
    # N_s: in the inner surface, normal to T, pointing right of the added crease
    Ns = sign * _unit(in3 - np.einsum("ij,ij->i", in3, T)[:, None] * T)
    ns = np.cross(T, Ns)
    k_geo = np.einsum("ij,ij->i", kappa, Ns)
    k_n = sign * np.einsum("ij,ij->i", kappa, ns)            # = k sin(alpha)
    alpha = np.arctan(k_n / np.where(k2d == 0, 1e-300, k2d))  # in (-pi/2, pi/2)
    cos_a, sin_a = np.cos(alpha), np.sin(alpha)
    k = k2d / cos_a
    N = cos_a[:, None] * Ns + sign * sin_a[:, None] * ns
    B = np.cross(T, N)
    back2 = -in2                                              # the inner ruling, reversed
    cos_bi = np.einsum("ij,ij->i", back2, T2d)
    sin_bi = np.abs(_cross2(T2d, back2))
    beta_in = np.arctan2(sin_bi, cos_bi)
    y = k * sin_a
    small = np.abs(y) <= 1e-9 * np.maximum(np.abs(k2d), 1e-12)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(small, 0.0 if limit is None else limit, 2.0 * tau / np.where(small, 1.0, y))
    beta_out = np.arctan2(1.0, ratio - cos_bi / sin_bi)       # (2.8) + (2.9)
    out = sign                                                # outer: the crease's right / left
    r2 = np.cos(beta_out)[:, None] * T2d + out * np.sin(beta_out)[:, None] * N2d
    u3 = out * cos_a[:, None] * N + sin_a[:, None] * B        # in the outer surface, normal to T
    r3 = np.cos(beta_out)[:, None] * T + np.sin(beta_out)[:, None] * u3
    return dict(T=T, N=N, B=B, T2d=T2d, N2d=N2d, k2d=k2d, k=k, tau=tau, alpha=alpha,
                beta_in=beta_in, beta_out=beta_out, undefined=small & (np.abs(tau) > 1e-9),
                r2=r2, r3=r3, u3=u3, k_geo=k_geo)


def added_geometry(index: int, crease: AddedCrease, inner: Surface, paper, *, lift=None,
                   others=None, flat_limit=None, field_path: str = "") -> AddedGeometry:
    """Compute an added crease on its surface (8.1.2); ``index`` is its crease id.

    ``lift(points_2d) -> points_3d`` places the two outline ends on the inner
    surface (the sheet's mesh does this); without it they are placed in the
    plane of the nearest crossed ruling, which is all a cost evaluation needs.
    ``others = (a, b, crease)``: segments of the creases already on the sheet, which
    the crease's path must not cross. ``flat_limit = (t, ratio)``: where the sheet is
    flat (k sin(alpha) = 0) the outer rulings take ``2 tau / (k sin alpha) = ratio``
    interpolated at the spline parameter (a motion's flat end: the limit along the
    path); without it they continue the inner rulings.
    """
    fp = field_path or f"crease[{index}]"
    control = np.asarray(crease.control_points, dtype=float)
    spline = bspline(control)
    diag = float(np.hypot(*np.subtract(paper.bounds[2:], paper.bounds[:2])))
    reach = 2.0 * diag / max(float(np.linalg.norm(spline.derivative(1)(0.0))), 1e-9)
    reach_end = 2.0 * diag / max(float(np.linalg.norm(spline.derivative(1)(T_END))), 1e-9)
    i, t, s, curve, tangent = _ruling_crossings(spline, inner.origin_2d, inner.direction_2d,
                                                inner.length, -reach, T_END + reach_end)
    if len(i) < 3:
        raise GeometryError(f"the crease crosses {len(i)} rulings of crease[{crease.on}]'s"
                            f" {crease.side} surface; expected at least 3 (does it lie on that"
                            " surface?)", field=f"{fp}.on")
    # the crease runs from the outline to the outline: the spline's own crossings where it
    # has them, else its straight extension's
    hits = _outline_hits(paper, curve, tangent, -reach, T_END + reach_end)
    lo_t, hi_t = float(t.min()), float(t.max())
    before, after = hits[hits < lo_t], hits[hits > hi_t]
    if np.any((hits > lo_t) & (hits < hi_t)):
        raise GeometryError("the crease leaves the sheet and enters it again", field=f"{fp}.points")
    if not len(before) or not len(after):
        raise GeometryError("the crease does not run across the sheet (neither it nor its"
                            " straight extension meets the outline)", field=f"{fp}.points")
    t0, t1 = float(before.max()), float(after.min())
    counts = np.bincount(i, minlength=len(inner.length))
    if np.any(counts > 1):
        bad = int(np.flatnonzero(counts > 1)[0])
        raise GeometryError(f"the crease crosses the ruling at crease[{crease.on}] vertex"
                            f" {int(inner.vertex[bad])} {counts[bad]} times; it leaves its surface"
                            " and comes back, or bends back on itself", field=f"{fp}.points")
    order = np.argsort(t)
    i, t, s = i[order], t[order], s[order]
    step = np.diff(i)
    if not (np.all(step == 1) or np.all(step == -1)):
        gap = int(np.flatnonzero(np.abs(step) != 1)[0])
        raise GeometryError(f"the crease leaves crease[{crease.on}]'s {crease.side} surface between"
                            f" its rulings at vertices {int(inner.vertex[i[gap]])} and"
                            f" {int(inner.vertex[i[gap + 1]])}", field=f"{fp}.points")
    if step[0] < 0:  # run along the crease it lies on: reverse the spline
        if flat_limit is not None:
            flat_limit = (T_END - flat_limit[0][::-1], flat_limit[1][::-1])
        return added_geometry(index, replace(crease, control_points=control[::-1].copy()), inner,
                              paper, lift=lift, others=others, flat_limit=flat_limit,
                              field_path=field_path)
    x2d_r = curve(t)
    x3d_r = inner.origin_3d[i] + s[:, None] * inner.direction_3d[i]
    curved = (t >= 0.0) & (t <= T_END)
    c = np.flatnonzero(curved)
    if len(c) < 5:
        raise GeometryError(f"only {len(c)} of the crease's ruling crossings lie on its spline;"
                            " expected at least 5", field=f"{fp}.points")

    # 3D derivatives in the spline parameter, by knot span (the third derivative jumps at
    # the knots t = 1, 2: there the outer ruling angle jumps and a fan of two rulings
    # from the knot's vertex closes the gap between them)
    tc = t[c]
    span = np.clip(np.floor(tc), 0, T_END - 1).astype(np.int64)
    # nor across a fan of the inner surface (two rulings from one vertex: a knot of the
    # crease it lies on), where that surface's ruling direction jumps
    fans = np.flatnonzero(inner.vertex[:-1] == inner.vertex[1:])
    piece = np.searchsorted(fans, i[c], side="left")
    group = span * (len(fans) + 1) + piece
    fans_crossed = int(np.sum((fans >= i[c].min()) & (fans < i[c].max())))
    d1, d2, d3 = _local_derivatives(tc, x3d_r[c], order=3, width=5, group=group)
    limit = None if flat_limit is None else np.interp(tc, *flat_limit)
    fr = _crease_frame(crease.side, d1, d2, d3, spline.derivative(1)(tc), spline.derivative(2)(tc),
                       inner.direction_2d[i[c]], inner.direction_3d[i[c]], limit)
    knots = [kn for kn in (1.0, 2.0) if tc[0] < kn < tc[-1]
             and np.sum(tc < kn) >= 3 and np.sum(tc > kn) >= 3]
    on_knot = {}       # crossing (index into c) that lies on a knot
    path2, path3, path_t, path_curved, path_ruling = [], [], [], [], []
    rows = {key: [] for key in fr}
    ruling_vertex = []
    knot_data = []
    for kn in knots:
        left = np.flatnonzero(tc < kn)[-6:]
        right = np.flatnonzero(tc > kn)[:6]
        near = np.abs(tc - kn) <= _SNAP * (tc[right[0]] - tc[left[-1]])
        left, right = left[~near[left]][-5:], right[~near[right]][:5]
        pl = _poly_at(tc[left], x3d_r[c][left], kn, 3)
        pr = _poly_at(tc[right], x3d_r[c][right], kn, 3)
        local = tc[right[0]] - tc[left[-1]]
        at = np.flatnonzero(np.abs(tc - kn) <= _SNAP * local)
        if len(at):
            # a crossing (almost) on the knot carries the fan itself, both limits there: a
            # knot vertex microns from a crossing would leave the next crease on this
            # surface two rulings microns apart, and an ill-conditioned fit
            q = int(at[0])
            pl = _poly_at(tc[left], x3d_r[c][left], float(tc[q]), 3)
            pr = _poly_at(tc[right], x3d_r[c][right], float(tc[q]), 3)
            kn = float(tc[q])
            two = lambda a, b: np.vstack([a, b])  # noqa: E731
            on_knot[q] = _crease_frame(
                crease.side, two(pl[1], pr[1]), two(pl[2], pr[2]), two(pl[3], pr[3]),
                spline.derivative(1)(np.array([kn, kn])), spline.derivative(2)(np.array([kn, kn])),
                two(inner.direction_2d[i[c][q]], inner.direction_2d[i[c][q]]),
                two(inner.direction_3d[i[c][q]], inner.direction_3d[i[c][q]]))
            continue
        k2 = curve(np.array([kn]))[0]
        interp = _interpolated_ruling(inner, int(i[c][left[-1]]), k2)
        if interp is None:  # cannot happen for a knot between two crossed rulings
            raise GeometryError("a knot of the crease lies off its surface", field=f"{fp}.points")
        # the knot on the smooth lifted curve (the interpolated ruling's own point is off it
        # by the chord's sag, which the outer rulings, made for the curve, would feel as a
        # first-order angle defect); the interpolated ruling gives the inner direction
        pos = 0.5 * (pl[0] + pr[0])
        in2 = interp[3][None]
        in3 = _unit(pos - interp[1])[None]
        c1 = spline.derivative(1)(np.array([kn, kn]))
        c2 = spline.derivative(2)(np.array([kn, kn]))
        both = _crease_frame(crease.side, np.vstack([pl[1], pl[1]]), np.vstack([pl[2], pl[2]]),
                             np.vstack([pl[3], pr[3]]), c1, c2, np.vstack([in2, in2]),
                             np.vstack([in3, in3]))
        knot_data.append((kn, pos, both, interp))
    # merge crossings and knots in parameter order
    events = [(float(tt), "x", j) for j, tt in enumerate(t)] + [(kd[0], "k", q) for q, kd in enumerate(knot_data)]
    interpolated = []
    events.sort(key=lambda e: e[0])
    for tt, kind, j in events:
        vertex = len(path2) + 1
        if kind == "x":
            path2.append(x2d_r[j]); path3.append(x3d_r[j]); path_t.append(tt)
            path_curved.append(bool(curved[j])); path_ruling.append(int(i[j]))
            if curved[j]:
                q = int(np.searchsorted(c, j))
                if q in on_knot:
                    for side_k in (0, 1):
                        for key in fr:
                            rows[key].append(on_knot[q][key][side_k])
                        ruling_vertex.append(vertex)
                    continue
                for key in fr:
                    rows[key].append(fr[key][q])
                ruling_vertex.append(vertex)
        else:
            kn, pos, both, interp = knot_data[j]
            interpolated.append((vertex, int(i[np.searchsorted(t, kn) - 1]), interp[0], interp[1]))
            path2.append(curve(np.array([kn]))[0]); path3.append(pos); path_t.append(kn)
            path_curved.append(True); path_ruling.append(-2)
            for side_k in (0, 1):
                for key in fr:
                    rows[key].append(both[key][side_k])
                ruling_vertex.append(vertex)
    fr = {key: np.array(v) for key, v in rows.items()}
    ruling_vertex = np.array(ruling_vertex)
    path2, path3 = np.array(path2), np.array(path3)
    origin2, origin3 = path2[ruling_vertex - 1], path3[ruling_vertex - 1]
    length, param = paper.cast(origin2, fr["r2"])
    if not np.all(np.isfinite(length)):
        raise GeometryError("an outer ruling finds no outline to end on", field=fp)
    tau_in = np.interp(np.array(path_t)[ruling_vertex - 1], t, inner.tau[i])
    outer = Surface(crease=index, side=crease.side, origin_2d=origin2, origin_3d=origin3,
                    direction_2d=fr["r2"], direction_3d=fr["r3"], length=length, tau=fr["tau"],
                    vertex=ruling_vertex)

    # outline ends and the whole path
    ends2 = curve(np.array([t0, t1]))
    if others is not None:
        path = np.vstack([ends2[0], curve(np.linspace(t0, t1, 400)[1:-1]), ends2[1]])
        hit = _segments_cross(path, others[0], others[1])
        if len(hit):
            raise GeometryError(f"the crease crosses crease[{others[2][int(hit[0, 1])]}]",
                                field=f"{fp}.points")
    if lift is not None:
        try:
            ends3 = lift(ends2)
        except GeometryError as err:
            raise GeometryError(f"the crease does not stay on crease[{crease.on}]'s {crease.side}"
                                f" surface ({err.detail}; does it cross another crease?)",
                                field=f"{fp}.points") from err
    else:
        ends3 = np.vstack([_near_plane(inner, i[0], x2d_r[0], x3d_r[0], ends2[0]),
                           _near_plane(inner, i[-1], x2d_r[-1], x3d_r[-1], ends2[1])])
    # an end between two rulings sits on the ruling interpolated through it, so the faces
    # beside it stay ruled quads (a lift onto the face would bend it by the face's sag)
    n_path = len(path2) + 2
    kinds = ["extension" if t0 < 0.0 else "cut", "extension" if t1 > T_END else "cut"]
    for end, (pi, lower) in enumerate(((0, int(i[0]) - 1), (n_path - 1, int(i[-1])))):
        interp = _interpolated_ruling(inner, lower, ends2[end])
        if interp is not None:
            ends3[end] = interp[2]
            interpolated.append((pi, lower, interp[0], interp[1]))
        if interp is None and kinds[end] == "cut":
            # past the surface's last ruling the spline runs over a flat face of it (an end
            # face of the crease it lies on): flat there on the outer side too, as at an
            # extension, and a gap is measured
            kinds[end] = "flat"
        if interp is not None and 0.0 <= (t0, t1)[end] <= T_END:
            # a cut end: on the smooth lifted curve, like the knots (continued from the
            # five crossings next to it, less than one spacing away)
            near = np.arange(5) if end == 0 else np.arange(len(c) - 5, len(c))
            ends3[end] = _poly_at(tc[near], x3d_r[c][near], (t0, t1)[end], 0)[0]
    sp, ep = outline_param(paper, ends2)
    maps = []
    for j in (0, -1):
        maps.append((origin2[j], origin3[j], np.vstack([fr["T2d"][j], (1.0 if crease.side == "right" else -1.0) * fr["N2d"][j]]),
                     np.vstack([fr["T"][j], fr["u3"][j]])))
    geo = AddedGeometry(
        index=index, crease=crease, inner=inner, control_points=control,
        t=np.r_[t0, path_t, t1], x2d=np.vstack([ends2[0], path2, ends2[1]]),
        x3d=np.vstack([ends3[0], path3, ends3[1]]), curved=np.r_[False, path_curved, False],
        ruling=np.r_[-1, path_ruling, -1], T2d=fr["T2d"], N2d=fr["N2d"], T=fr["T"], N=fr["N"],
        B=fr["B"], k2d=fr["k2d"], k=fr["k"], tau=fr["tau"], alpha=fr["alpha"],
        beta_in=fr["beta_in"], beta_out=fr["beta_out"], undefined=fr["undefined"], outer=outer,
        outer_param=param, end_kind=(kinds[0], kinds[1]),
        end_param=(float(sp), float(ep)), flat_maps=tuple(maps),
        geodesic_error=float(np.abs(fr["k_geo"] - fr["k2d"]).max()), tau_inner=tau_in,
        interpolated=tuple(sorted(interpolated)), fans_crossed=fans_crossed)
    if crease.assignment is not None and crease.assignment != geo.assignment:
        raise GeometryError(
            f"on this surface the crease folds as a {geo.assignment} (alpha from"
            f" {math.degrees(fr['alpha'].min()):.3g} to {math.degrees(fr['alpha'].max()):.3g}"
            f" degrees), not a {crease.assignment}", field=f"{fp}.assignment")
    return geo


def outline_param(paper, points) -> np.ndarray:
    """Outline parameter (arc length from the first vertex) of points on the outline, (n,)."""
    a, e = paper.edges
    p = np.asarray(points, dtype=float)[:, None, :]
    rel = p - a
    u = np.clip((rel[..., 0] * e[:, 0] + rel[..., 1] * e[:, 1]) / (e[:, 0] ** 2 + e[:, 1] ** 2), 0, 1)
    gap = np.hypot(rel[..., 0] - u * e[:, 0], rel[..., 1] - u * e[:, 1])
    edge = np.argmin(gap, axis=1)
    lengths = np.diff(paper.cumulative)
    return (paper.cumulative[edge] + u[np.arange(len(edge)), edge] * lengths[edge]) % paper.perimeter


def _near_plane(inner: Surface, i: int, y2, y3, p2):
    """A point of the sheet near a crossing, in the plane of the ruling there and the
    in-surface normal to it (the inner surface's tangent plane at the crossing)."""
    d2, d3 = inner.direction_2d[i], inner.direction_3d[i]
    j = i + 1 if i + 1 < len(inner.length) else i - 1
    w3 = inner.origin_3d[j] - inner.origin_3d[i]
    w2 = inner.origin_2d[j] - inner.origin_2d[i]
    perp2 = np.array([-d2[1], d2[0]])
    perp3 = _unit(w3 - (w3 @ d3) * d3) * (1.0 if float(w2 @ perp2) >= 0 else -1.0)
    v = p2 - y2
    return y3 + float(v @ d2) * d3 + float(v @ perp2) * perp3


# -- costs (8.1.3) ----------------------------------------------------------------------

def cost_area(geo: AddedGeometry) -> float:
    """Cost_A (7.1): total area, mm^2, of the triangles ``I Y_i Y_i+1`` between neighbouring
    outer rulings that cross at ``I`` (``Y`` their ends)."""
    return _surface_cost_a(geo.outer)


def cost_tau(geo: AddedGeometry) -> float:
    """Cost_tau (7.2): mean |tau - tau^Rj| over the added crease's rulings, 1/mm (torsion
    of the crease it lies on, at the same rulings, against the added crease's)."""
    return float(np.mean(np.abs(geo.tau_inner - geo.tau)))


def cost_beta(geo: AddedGeometry) -> float:
    """Cost_beta (7.3): mean |beta_L - beta_R| of the added crease, radians."""
    return float(np.mean(np.abs(geo.beta_in - geo.beta_out)))


def cost_pairs(geo: AddedGeometry) -> float:
    """Number of crossing pairs among all the outer rulings (not only neighbours; beyond
    the thesis: Cost_A is zero for rulings that cross far from their neighbours)."""
    return float(len(crossing_pairs(geo.outer)))


def crossing_pairs(surface: Surface) -> np.ndarray:
    """Pairs (i, j) of rulings of a surface that cross in 2D (every pair tested), (M, 2)."""
    from .rulings import segment_crossings

    pairs = segment_crossings(surface.origin_2d, surface.end_2d)
    if len(pairs):  # rulings of one knot vertex share their origin: not a crossing
        pairs = pairs[surface.vertex[pairs[:, 0]] != surface.vertex[pairs[:, 1]]]
    return pairs


#: cost names of specs and of :func:`optimize`: Cost_A (7.1), Cost_tau (7.2), Cost_beta
#: (7.3), and the number of crossing pairs
COSTS = {"crossing": cost_area, "torsion": cost_tau, "beta": cost_beta, "pairs": cost_pairs}


# -- the sheet's mesh, assembled ----------------------------------------------------------

def _polygons(rings):
    """shapely polygons of rings of different lengths, as an array."""
    import shapely

    return np.array([shapely.Polygon(r) for r in rings], dtype=object)


def _flat_polygons(geom) -> list:
    """The polygons in a shapely geometry (collections flattened; lines and points dropped)."""
    if geom.geom_type == "Polygon":
        return [geom]
    return [p for g in getattr(geom, "geoms", []) for p in _flat_polygons(g)]


def _signed_area(p: np.ndarray) -> float:
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))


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
        letter = "L" if side == "left" else "R"
        return [f for f in range(len(self.faces)) if self.crease[f] == crease and self.side[f] == letter]

    def lift(self, points2d: np.ndarray, faces: Sequence[int]) -> np.ndarray:
        """3D positions of 2D points on the given faces: barycentric in the triangle of the
        face's triangulation that holds the point."""
        import shapely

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
        from .mesh import triangulate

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
        import shapely
        from shapely.geometry import LineString, Point, Polygon
        from shapely.ops import split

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
        for k, (f, a, ob) in enumerate(zip(faces, area, out_area)):
            if ob <= small:
                kept.append(f)
                continue
            remove.append(f)
            if a - ob <= small:
                continue
            clipped = shapely.intersection(polys[k], keep)
            for geom in _flat_polygons(clipped):
                if geom.area <= small:
                    continue
                ring = self._snap(np.asarray(geom.exterior.coords)[:-1], self.faces[f], path2, path_ids)
                if len(ring) >= 3:
                    add.append((f, ring))
        first_new = len(self.faces)
        for f, ring in add:
            self._add_face_like(f, ring)
        self._remove(remove)
        shift = len(remove)
        return [f - sum(1 for r in remove if r < f) for f in kept] + list(
            range(first_new - shift, len(self.faces)))

    def _snap(self, coords, ring, path2, path_ids) -> np.ndarray:
        """Vertex ids of a clipped ring: face and path vertices where the point is one, else
        a point on a face edge (shared with the neighbour), else lifted onto the face."""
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
            a2, b2 = self.v2[ring], self.v2[np.roll(ring, -1)]
            e = b2 - a2
            lam = np.clip(np.einsum("ij,ij->i", q - a2, e) / np.einsum("ij,ij->i", e, e), 0, 1)
            gap = np.linalg.norm(a2 + lam[:, None] * e - q, axis=1)
            k = int(np.argmin(gap))
            if gap[k] <= 10 * self.tol:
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
        from .mesh import Mesh

        used = np.unique(np.concatenate(self.faces))
        remap = np.full(len(self.v2), -1, dtype=np.int64)
        remap[used] = np.arange(len(used))
        rings = [remap[r] for r in self.faces]
        v2, v3 = self.v2[used], self.v3[used]
        pairs = np.concatenate([np.c_[r, np.roll(r, -1)] for r in rings])
        pairs = np.sort(pairs, axis=1)
        edges, count = np.unique(pairs, axis=0, return_counts=True)
        # label edges by the crease segments they lie on
        p, q = v2[edges[:, 0]], v2[edges[:, 1]]
        a, b = self.seg_a, self.seg_b
        e = b - a
        ee = np.maximum(np.einsum("ij,ij->i", e, e), 1e-300)

        def dist(x):
            lam = np.clip(np.einsum("ksj,sj->ks", x[:, None, :] - a[None], e) / ee, 0, 1)
            return np.linalg.norm(a[None] + lam[..., None] * e[None] - x[:, None, :], axis=2)

        on = (dist(p) <= 10 * self.tol) & (dist(q) <= 10 * self.tol) & (dist(0.5 * (p + q)) <= 10 * self.tol)
        seg = np.where(on.any(axis=1), np.argmax(on, axis=1), -1)
        boundary = count == 1
        n_e = len(edges)
        assignment = np.where(boundary, "B", "F").astype(object)
        kind = np.where(boundary, "outline", "ruling").astype(object)
        crease = np.full(n_e, -1, dtype=np.int64)
        angle = np.zeros(n_e)
        face_of_edge = {}
        for f, r in enumerate(rings):
            for u, v in zip(r, np.roll(r, -1)):
                face_of_edge.setdefault((min(u, v), max(u, v)), f)
        fc = np.array([self.crease[face_of_edge[(int(u), int(v))]] for u, v in edges])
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


def _segments_cross(p: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """For a polyline p (n, 2) and segments a-b (m, 2): index pairs (segment of p, segment)
    that cross at interior points of both."""
    if len(a) == 0:
        return np.zeros((0, 2), dtype=int)
    p0, p1 = p[:-1, None, :], p[1:, None, :]
    d1 = p1 - p0
    d2 = (b - a)[None]
    den = _cross2(d1, d2)
    w = a[None] - p0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = _cross2(w, d2) / den
        u = _cross2(w, d1) / den
    hit = (np.abs(den) > 1e-15) & (t > tol) & (t < 1 - tol) & (u > tol) & (u < 1 - tol)
    return np.argwhere(hit)


def _add_crease(asm: _Assembly, geo: AddedGeometry, faces: list[int]) -> None:
    """Cut the inner surface along an added crease and add its outer strip."""
    paper = asm.paper
    n = len(geo.t)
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

    o = geo.outer
    side = "L" if geo.crease.side == "left" else "R"
    z_ids = asm.add_vertices(o.end_2d, o.end_3d)
    y_ids = ids[o.vertex]
    # positions along the outline arc beyond the crease, from its start to its end
    per = paper.perimeter
    s_par, e_par = geo.end_param
    fwd_total = (e_par - s_par) % per
    probe = float(geo.outer_param[len(geo.outer_param) // 2])
    forward = (probe - s_par) % per < fwd_total
    if forward:
        def w(x):
            return (np.asarray(x) - s_par) % per
        total = fwd_total
    else:
        def w(x):
            return (s_par - np.asarray(x)) % per
        total = (s_par - e_par) % per
    wz = w(geo.outer_param)
    cpar = paper.cumulative[:-1]
    wc = w(cpar)
    corner_on = (wc > 1e-9) & (wc < total - 1e-9)

    def corners_between(w_from, w_to):
        """Corner positions strictly between two arc positions, ordered from w_from to w_to."""
        lo, hi = min(w_from, w_to), max(w_from, w_to)
        sel = np.flatnonzero(corner_on & (wc > lo + 1e-9) & (wc < hi - 1e-9))
        sel = sel[np.argsort(wc[sel])]
        return sel if w_from <= w_to else sel[::-1]

    def corner_ids(sel, src2, src3):
        if len(sel) == 0:
            return []
        from .strips import rigid_fit_batch

        p2 = paper.outline[sel]
        s3 = np.c_[src2, np.zeros(len(src2))]
        rot, tr = rigid_fit_batch(s3[None], src3[None])
        p3 = np.c_[p2, np.zeros(len(p2))] @ rot[0].T + tr[0]
        return list(asm.add_vertices(p2, p3))

    def flat_ids(which, sel):
        if len(sel) == 0:
            return []
        p2 = paper.outline[sel]
        return list(asm.add_vertices(p2, geo.flat_position(which, p2)))

    # ruled quads and the fans at knots
    m = len(o.length)
    for q in range(m - 1):
        if o.vertex[q] == o.vertex[q + 1]:
            ring = [y_ids[q], z_ids[q + 1]] + corner_ids(corners_between(wz[q + 1], wz[q]),
                                                       np.array([o.origin_2d[q], o.end_2d[q], o.end_2d[q + 1]]),
                                                       np.array([o.origin_3d[q], o.end_3d[q], o.end_3d[q + 1]])) + [z_ids[q]]
            asm.add_face(ring, side, geo.index, "ruled", False, plane=(y_ids[q], z_ids[q], z_ids[q + 1]))
            continue
        src2 = np.array([o.origin_2d[q], o.origin_2d[q + 1], o.end_2d[q + 1], o.end_2d[q]])
        src3 = np.array([o.origin_3d[q], o.origin_3d[q + 1], o.end_3d[q + 1], o.end_3d[q]])
        ring = [y_ids[q], y_ids[q + 1], z_ids[q + 1]] + corner_ids(
            corners_between(wz[q + 1], wz[q]), src2, src3) + [z_ids[q]]
        asm.add_face(ring, side, geo.index, "ruled", True, plane=(y_ids[q], y_ids[q + 1], z_ids[q]))
    # end faces: from the outline end to the first (last) ruling
    ext_start, ext_end = geo.extension_vertices
    first_v, last_v = int(o.vertex[0]), int(o.vertex[-1])
    if geo.end_kind[0] != "cut":
        copies = list(asm.add_vertices(geo.x2d[ext_start], geo.flat_position(0, geo.x2d[ext_start])))
        kind0 = "flat"
    else:
        copies = [ids[0]] + list(ids[1:first_v])
        kind0 = "ruled"
    ring = copies + [ids[first_v], z_ids[0]] + flat_ids(0, corners_between(wz[0], 0.0))
    asm.add_face(ring, side, geo.index, kind0, False, plane=(ids[first_v], z_ids[0]))
    if geo.end_kind[1] != "cut":
        copies = list(asm.add_vertices(geo.x2d[ext_end], geo.flat_position(1, geo.x2d[ext_end])))
        kind1 = "flat"
    else:
        copies = list(ids[last_v + 1:n - 1]) + [ids[n - 1]]
        kind1 = "ruled"
    ring = [ids[last_v]] + copies + flat_ids(1, corners_between(total, wz[-1])) + [z_ids[-1]]
    asm.add_face(ring, side, geo.index, kind1, False, plane=(ids[last_v], z_ids[-1]))

    # crease segments: fold angle 2 alpha (negative for mountains), per path segment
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
    from shapely.geometry import LineString, Polygon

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


# -- the sheet ------------------------------------------------------------------------------

def _primary_surfaces(model) -> dict:
    """The primary crease's two surfaces as :class:`Surface` (the mesh's rulings)."""
    c = model.crease
    if model.method == "exact":
        left, right = model.exact[0], model.exact[1]
    else:
        left, right = model.rulings
    keep = np.asarray(left.inside) & ~np.asarray(c.eliminated if model.method == "analytic"
                                                 else np.zeros(c.samples, dtype=bool))
    tau = np.asarray(c.tau) * (1.0 if c.assignment == "mountain" else -1.0)  # physical torsion
    out = {}
    for side, r in (("left", left), ("right", right)):
        out[(0, side)] = Surface(
            crease=0, side=side, origin_2d=np.asarray(r.origin_2d)[keep],
            origin_3d=np.asarray(r.origin_3d)[keep], direction_2d=np.asarray(r.direction_2d)[keep],
            direction_3d=np.asarray(r.direction_3d)[keep], length=np.asarray(r.length)[keep],
            tau=np.broadcast_to(tau, keep.shape)[keep], vertex=np.flatnonzero(keep))
    return out


@dataclass(frozen=True)
class Optimisation:
    """What :func:`optimize` did: costs before and after, evaluations, the new control points."""

    cost: str
    then: str | None
    method: str
    before: float
    after: float
    then_before: float | None
    then_after: float | None
    evaluations: int
    control_points: np.ndarray = field(repr=False)

    def to_dict(self) -> dict:
        return {"cost": self.cost, "then": self.then, "method": self.method,
                "before": self.before, "after": self.after, "then_before": self.then_before,
                "then_after": self.then_after, "evaluations": self.evaluations,
                "control_points": self.control_points.tolist()}


def _costs_of(crease: AddedCrease, inner: Surface, paper, index: int, names) -> tuple[float, ...]:
    try:
        geo = added_geometry(index, replace(crease, assignment=None), inner, paper)
    except GeometryError:
        return tuple(math.inf for _ in names)
    a = geo.alpha
    if (a.max() > 0 and a.min() < 0) or np.abs(a).max() >= _ALPHA_LIMIT:
        # a fold that changes between mountain and valley (k2d through 0: the rulings are
        # undefined there) or folds flat is not a design the search may move to
        return tuple(math.inf for _ in names)
    return tuple(COSTS[n](geo) for n in names)


#: |alpha| an optimisation may not reach (a crease folded nearly flat onto itself)
_ALPHA_LIMIT = math.radians(85.0)


#: called as ``hook(crease_index, evaluations, max_evaluations)`` while a Sheet optimises
#: an added crease (a CLI sets it to show progress; the library itself never prints)
OPTIMISATION_PROGRESS: ContextVar = ContextVar("curvedfold_optimisation_progress", default=None)


def try_move(crease: AddedCrease, inner: Surface, paper, *, point: int, delta, cost: str = "crossing",
             index: int = 1) -> tuple[AddedCrease, bool]:
    """Input mode (ii) of 8.1.1: move control point ``point`` by ``delta`` only if the cost
    does not increase. Returns the crease (moved or not) and whether it moved."""
    if cost not in COSTS:
        raise GeometryError(f"expected one of {', '.join(COSTS)}, got {cost!r}", field="cost")
    moved = crease.moved(point, delta)
    (before,) = _costs_of(crease, inner, paper, index, (cost,))
    (after,) = _costs_of(moved, inner, paper, index, (cost,))
    if after <= before:
        return moved, True
    return crease, False


def optimize(crease: AddedCrease, inner: Surface, paper, *, cost: str = "crossing",
             then: str | None = None, method: str = "local", step: float | None = None,
             max_evaluations: int = 4000, index: int = 1, progress=None) -> Optimisation:
    """Input mode (iii) of 8.1.1: move the control points to lower ``cost``; then, if
    ``then`` is given, lower that cost without raising the first above what it reached.

    A move is admissible only where the crease can be built, keeps one fold direction
    (alpha does not change sign) and folds less than 85 degrees.

    ``method="local"`` is the thesis's search: each control point in turn is tried at
    ``step`` in eight directions and the best move that lowers the cost is kept; when a
    pass over all points finds none the step is halved, down to 1/64 of the first.
    ``method`` may also name a scipy.optimize.minimize method (e.g. "Nelder-Mead",
    "Powell") working on all twelve coordinates. ``progress(evaluations)`` is called
    now and then.
    """
    for name in (cost, then):
        if name is not None and name not in COSTS:
            raise GeometryError(f"expected one of {', '.join(COSTS)}, got {name!r}", field="optimize.cost")
    count = [0]
    base = replace(crease, assignment=None, optimize=None)

    def values(cp):
        count[0] += 1
        if progress is not None and count[0] % 50 == 0:
            progress(count[0])
        return _costs_of(replace(base, control_points=cp), inner, paper, index,
                         (cost,) + ((then,) if then else ()))

    if step is None:
        span = np.ptp(base.control_points, axis=0).max()
        step = 0.02 * float(span)
    start = np.array(base.control_points)
    first = values(start)
    if not math.isfinite(first[0]):
        raise GeometryError("the crease cannot be built as given, so it cannot be optimised",
                            field="optimize")

    def search(cp, objective):
        best = objective(cp)
        if method == "local":
            h = step
            dirs = np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, -1], [-1, 1], [-1, -1]],
                            dtype=float)
            dirs[4:] /= math.sqrt(2.0)
            while h >= step / 64 and count[0] < max_evaluations and best > 0:
                improved = False
                for k in range(N_CONTROL):
                    trials = []
                    for d in dirs:
                        c2 = cp.copy()
                        c2[k] += h * d
                        trials.append((objective(c2), c2))
                        if count[0] >= max_evaluations:
                            break
                    value, c2 = min(trials, key=lambda x: x[0])
                    if value < best:
                        best, cp, improved = value, c2, True
                    if count[0] >= max_evaluations:
                        break
                if not improved:
                    h /= 2
            return cp, best
        from scipy.optimize import minimize

        def f(x):
            v = objective(x.reshape(N_CONTROL, 2))
            return v if math.isfinite(v) else 1e30

        res = minimize(f, cp.ravel(), method=method,
                       options={"maxfev": max(1, max_evaluations - count[0]), "xatol": step / 64,
                                "fatol": 0.0} if method == "Nelder-Mead" else {"maxfev": max(1, max_evaluations - count[0])})
        x = res.x.reshape(N_CONTROL, 2)
        v = objective(x)
        return (x, v) if v <= best else (cp, best)

    cp, after = search(start, lambda c: values(c)[0])
    then_before = first[1] if then else None
    then_after = None
    if then:
        bound = after

        def second(c):
            a, b = values(c)
            return b if a <= bound + 1e-12 else math.inf

        cp, then_after = search(cp, second)
        after = values(cp)[0]
    return Optimisation(cost=cost, then=then, method=method, before=float(first[0]), after=float(after),
                        then_before=None if then_before is None else float(then_before),
                        then_after=None if then_after is None else float(then_after),
                        evaluations=count[0], control_points=cp)


@dataclass(frozen=True, eq=False)
class Sheet:
    """A sheet with its primary crease (a :class:`~curvedfold.model.FoldModel`), added
    creases and trims: one mesh, one report, one set of exports.

    Examples
    --------
    >>> import curvedfold as cf
    >>> from curvedfold.multicrease import AddedCrease, Sheet
    >>> crease = cf.Crease.from_2d(k2d=[0.004] * 2, alpha=[0.5] * 2, tau=[0.0] * 2,
    ...                            length=240.0, samples=60, start=(-20.0, 140.0))
    >>> model = cf.FoldModel(cf.Paper.rectangle(200.0, 200.0), (crease,))
    >>> arc = [[-20 + 190 * np.sin(p), -110 + 190 * np.cos(p)] for p in np.radians(range(-10, 80, 5))]
    >>> sheet = Sheet(model, (AddedCrease.from_points(arc, on=0, side="right"),))
    >>> sheet.geometries[0].assignment
    'valley'
    """

    model: object
    added: tuple = ()
    trims: tuple = ()
    #: per added crease, the ``flat_limit`` of :func:`added_geometry` (a motion's flat end)
    flat_limits: tuple = ()

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def paper(self):
        return self.model.paper

    @property
    def tolerance(self):
        return self.model.tolerance

    @property
    def creases(self) -> tuple:
        return self.model.creases

    @property
    def crease(self):
        """The primary crease."""
        return self.model.crease

    @cached_property
    def primary(self):
        """The primary's FoldModel on the trimmed sheet (the model itself without trims)."""
        return self.model if not self.trims else self.model.replace(paper=self.trimmed_paper)

    @cached_property
    def trimmed_paper(self):
        """The sheet that is left after the trims (the paper itself without any)."""
        paper = self.model.paper
        if not self.trims:
            return paper
        from shapely.geometry import LineString, Point, Polygon
        from shapely.ops import split

        from .paper import Paper

        region = Polygon(paper.outline)
        crease = self.model.crease
        x_mid = Point(np.asarray(crease.X2d)[crease.middle])
        for k, trim in enumerate(self.trims):
            fp = f"trim[{k}].points"
            path = _trim_path(paper, trim.points, fp)
            d0, d1 = _unit(path[0] - path[1]), _unit(path[-1] - path[-2])
            far = 1e-6 * float(np.hypot(*np.subtract(paper.bounds[2:], paper.bounds[:2])))
            line = LineString(np.vstack([path[0] + far * d0, path, path[-1] + far * d1]))
            pieces = [g for g in split(region, line).geoms if g.area > 0]
            if len(pieces) < 2:
                continue  # the trim lies beyond an earlier one: nothing more to remove
            region = min(pieces, key=lambda g: g.distance(x_mid))
            if region.distance(x_mid) > 0:
                raise GeometryError("the trim removes the middle of the primary crease",
                                    field=fp)
        coords = np.asarray(region.exterior.coords)[:-1]
        try:
            return Paper.polygon(coords)
        except GeometryError as err:
            raise GeometryError(err.detail, field="trim") from err

    @cached_property
    def _built(self):
        # Trims (8.1.4) make the sheet smaller before anything is cast onto it: every ruling
        # then ends on the trimmed outline, so no face is cut afterwards (a face whose rulings
        # cross would have no consistent fold after a cut).
        model = self.primary
        paper = model.paper
        asm = _Assembly(paper, model.mesh())
        surfaces = _primary_surfaces(model)
        carried: dict = {}
        geos, opts = [], []
        for j, ac in enumerate(self.added, start=1):
            fp = f"crease[{j}]"
            if not (isinstance(ac.on, (int, np.integer)) and 0 <= ac.on < j):
                raise GeometryError(f"expected the index of an earlier crease (0 to {j - 1}), got"
                                    f" {ac.on!r}", field=f"{fp}.on")
            key = (int(ac.on), ac.side)
            if key in carried:
                raise GeometryError(f"crease[{ac.on}]'s {ac.side} surface already carries"
                                    f" crease[{carried[key]}]; a crease beyond it lies on that one"
                                    f" (on = {carried[key]})", field=f"{fp}.on")
            if key not in surfaces:
                other = "left" if ac.side == "right" else "right"
                raise GeometryError(f"crease[{ac.on}] has no surface of its own on its {ac.side}"
                                    f" side (that side faces the crease it lies on); expected"
                                    f" side = {other!r}", field=f"{fp}.side")
            inner = surfaces[key]
            faces = asm.faces_of(*key)
            if ac.optimize:
                settings = dict(ac.optimize)
                hook = OPTIMISATION_PROGRESS.get()
                if hook is not None:
                    limit = settings.get("max_evaluations", 4000)
                    settings["progress"] = lambda n, j=j, limit=limit: hook(j, n, limit)
                res = optimize(ac, inner, paper, index=j, cost=settings.pop("cost", "crossing"),
                               **settings)
                opts.append(res)
                ac = replace(ac, control_points=res.control_points, optimize=None)
            else:
                opts.append(None)
            limit = self.flat_limits[j - 1] if j - 1 < len(self.flat_limits) else None
            geo = added_geometry(j, ac, inner, paper, lift=lambda p, f=faces: asm.lift(p, f),
                                 others=(asm.seg_a, asm.seg_b, asm.seg_crease), flat_limit=limit,
                                 field_path=fp)
            hit = _segments_cross(geo.x2d, asm.seg_a, asm.seg_b)
            if len(hit):
                raise GeometryError(f"the crease crosses crease[{asm.seg_crease[int(hit[0, 1])]}]",
                                    field=f"{fp}.points")
            _add_crease(asm, geo, faces)
            carried[key] = j
            surfaces[(j, ac.side)] = geo.outer
            geos.append(geo)
        mesh, remap = asm.mesh()
        paths = {j: remap[ids][remap[ids] >= 0] for j, ids in asm.paths.items()}
        return mesh, tuple(geos), tuple(opts), paths

    @property
    def geometries(self) -> tuple[AddedGeometry, ...]:
        """The added creases as computed on their surfaces, in order (crease 1, 2, ...)."""
        return self._built[1]

    @property
    def optimisations(self) -> tuple:
        """What each added crease's ``optimize`` did (None where it had none)."""
        return self._built[2]

    def mesh(self, index=(), *, method=None):
        """The whole sheet as one :class:`~curvedfold.mesh.Mesh`."""
        if method is not None and method != self.model.method:
            return self.replace(model=self.model.replace(method=method)).mesh()
        return self._built[0]

    def replace(self, **changes) -> "Sheet":
        return replace(self, **changes)

    def optimized(self) -> "Sheet":
        """This sheet with every added crease at its optimised control points (no
        ``optimize`` left): what a motion folds."""
        added = tuple(replace(a, control_points=g.control_points, optimize=None)
                      for a, g in zip(self.added, self.geometries))
        return replace(self, added=added)

    def report(self, *, tolerance=None, collisions: bool = False) -> "SheetReport":
        """Developability of the whole sheet, and per crease (Tables 8-1, 8-2)."""
        return _sheet_report(self, tolerance or self.tolerance, collisions)

    def motion(self, *, frames: int = 20, to: str = "flat", alpha_max: float = np.radians(89.0)):
        """The fold motion of the whole sheet (8.1.1): the primary crease's alpha and tau
        are interpolated as in :func:`curvedfold.motion.fold_motion`; the added creases'
        3D curves, folding angles and outer rulings are recomputed in every frame."""
        from .motion import fold_motion

        primary = fold_motion(self.model, frames=frames, to=to, alpha_max=alpha_max)
        design = self.optimized()
        return SheetMotion(model=design, frames=primary.frames, t=primary.t, to=primary.to,
                           alpha_max=primary.alpha_max, primary=primary)


# -- the report -------------------------------------------------------------------------------

from .developability import DevelopabilityReport  # noqa: E402  (after the geometry above)


@dataclass(frozen=True)
class SheetReport(DevelopabilityReport):
    """The report of a whole sheet: the core's figures over all of its mesh, plus one
    entry per crease (:attr:`creases`; for an added crease the figures of Tables 8-1
    and 8-2: angle sums on its vertices, flatness of the faces inside and outside it)."""

    creases: tuple = ()
    gap_max: float = 0.0  #: widest gap along a straight extension of an added crease, mm

    @property
    def failures(self) -> list[str]:
        out = list(super().failures)
        for c in self.creases:
            if c["crease"] > 0 and c["undefined_rulings"]:
                out.append(f"crease[{c['crease']}]: {c['undefined_rulings']} outer rulings undefined"
                           " (k sin(alpha) = 0 with torsion: an inflection of the fold)")
        for c in self.creases:
            if c.get("fans_crossed"):
                out.append(f"crease[{c['crease']}] crosses {c['fans_crossed']} ruling fan(s) of"
                           f" crease[{c['on']}] (at its knots, where that surface is planar: the"
                           " crease cannot fold there, which is not modelled)")
        if self.gap_max > self.tolerance.isometry_mm:
            out.append(f"a gap of {self.gap_max:.3g} mm opens along the straight extension of an"
                       " added crease (its end lies inside the sheet; extend it to the outline)")
        return out

    def rows(self):
        rows = list(super().rows())
        rows.append(("gap at crease extensions max [mm]", f"{self.gap_max:.3e}",
                     f"{self.tolerance.isometry_mm:.3e}",
                     "ok" if self.gap_max <= self.tolerance.isometry_mm else "FAIL"))
        return rows

    def to_text(self) -> str:
        lines = [super().to_text(), "", "per crease (Tables 8-1, 8-2: angle sums on the crease's vertices;"
                 " flatness of the faces between rulings inside and outside it)"]
        head = ("crease", "on", "M/V", "alpha [deg]", "angle-sum avg/max [deg]",
                "flat in avg/max [mm]", "flat out avg/max [mm]", "crossings", "Cost_A [mm^2]",
                "Cost_tau [1/mm]", "Cost_beta [deg]", "ends", "gap [mm]")
        rows = [head]
        for c in self.creases:
            on = "-" if c["on"] is None else f"{c['on']} {c['side'][0].upper()}"
            rows.append((str(c["crease"]), on, c["assignment"][0].upper(),
                         f"{c['alpha_min_deg']:.2f}..{c['alpha_max_deg']:.2f}",
                         f"{c['angle_sum_avg_deg']:.2e} / {c['angle_sum_max_deg']:.2e}",
                         f"{c['flatness_inside_avg']:.2e} / {c['flatness_inside_max']:.2e}",
                         f"{c['flatness_outside_avg']:.2e} / {c['flatness_outside_max']:.2e}",
                         str(c["crossings"]), f"{c['crossing_area']:.2e}",
                         "-" if c["cost_tau"] is None else f"{c['cost_tau']:.2e}",
                         "-" if c["cost_beta_deg"] is None else f"{c['cost_beta_deg']:.3f}",
                         "/".join(c["ends"]), f"{max(c['gaps']):.2e}"))
        widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
        for r in rows:
            lines.append("  ".join(x.ljust(w) for x, w in zip(r, widths)).rstrip())
        for c in self.creases:
            if c.get("optimisation"):
                o = c["optimisation"]
                line = (f"crease[{c['crease']}] optimised ({o['method']}, {o['evaluations']} evaluations):"
                        f" {o['cost']} {o['before']:.4g} -> {o['after']:.4g}")
                if o["then"]:
                    line += f"; then {o['then']} {o['then_before']:.4g} -> {o['then_after']:.4g}"
                lines.append(line)
        return "\n".join(lines)


def _surface_cost_a(o: Surface) -> float:
    """Cost_A (7.1) of a surface's rulings: neighbours that cross (not two of one fan)."""
    o0, o1 = o.origin_2d[:-1], o.origin_2d[1:]
    y0, y1 = o.end_2d[:-1], o.end_2d[1:]
    d0, d1 = y0 - o0, y1 - o1
    den = _cross2(d0, d1)
    w = o1 - o0
    with np.errstate(divide="ignore", invalid="ignore"):
        a = _cross2(w, d1) / den
        b = _cross2(w, d0) / den
    hit = (o.vertex[:-1] != o.vertex[1:]) & (np.abs(den) > 1e-300) & (a > 0) & (a < 1) & (b > 0) & (b < 1)
    p = o0 + np.where(hit, a, 0.0)[:, None] * d0
    return float(np.where(hit, 0.5 * np.abs(_cross2(y0 - p, y1 - p)), 0.0).sum())


def _sheet_report(sheet: Sheet, tol, collisions: bool) -> SheetReport:
    from .developability import angle_sum_errors, face_flatness, face_isometry

    mesh, geos, opts, paths = sheet._built
    primary = sheet.primary
    base = primary.report(tolerance=tol)
    ang = angle_sum_errors(mesh)
    ang_all = np.zeros(len(mesh.vertices_2d))
    ang_all[mesh.vertex_interior] = ang
    flat = face_flatness(mesh)
    iso = face_isometry(mesh)
    between = mesh.face_between_rulings

    def mean_max(v, m):
        return (float(v[m].mean()), float(v[m].max())) if np.any(m) else (0.0, 0.0)

    def flatness_figures(inside, outside) -> dict:
        (ia, im), (oa, om) = mean_max(flat, inside), mean_max(flat, outside)
        return {"flatness_inside_avg": ia, "flatness_inside_max": im,
                "flatness_outside_avg": oa, "flatness_outside_max": om}

    surfaces = _primary_surfaces(primary)
    for g in geos:
        surfaces[(g.index, g.crease.side)] = g.outer
    # rulings end at the next crease on their surface
    clipped = {}
    for key, srf in surfaces.items():
        length = np.array(srf.length)
        for g in geos:
            if (g.crease.on, g.crease.side) == key:
                sel = g.ruling >= 0
                idx = g.ruling[sel]
                length[idx] = np.minimum(length[idx], np.linalg.norm(g.x2d[sel] - srf.origin_2d[idx], axis=1))
        clipped[key] = replace(srf, length=length)
    crossings = {key: len(crossing_pairs(s)) for key, s in clipped.items()}
    areas = {key: _surface_cost_a(s) for key, s in clipped.items()}

    creases = []
    c0 = sheet.model.crease
    p0 = paths.get(0, np.zeros(0, dtype=int))
    p0 = p0[mesh.vertex_interior[p0]] if len(p0) else p0
    a0 = np.degrees(np.abs(ang_all[p0])) if len(p0) else np.zeros(1)
    creases.append({
        "crease": 0, "on": None, "side": None, "assignment": c0.assignment,
        "alpha_min_deg": base.alpha_min_deg, "alpha_max_deg": base.alpha_max_deg,
        "angle_sum_avg_deg": float(a0.mean()), "angle_sum_max_deg": float(a0.max()),
        **flatness_figures(between & (mesh.face_crease == 0) & (mesh.face_side == "L"),
                           between & (mesh.face_crease == 0) & (mesh.face_side == "R")),
        "crossings": crossings[(0, "left")] + crossings[(0, "right")],
        "crossing_area": areas[(0, "left")] + areas[(0, "right")],
        "cost_tau": None, "cost_beta_deg": None, "undefined_rulings": base.undefined_rulings,
        "ends": ["primary", "primary"], "gaps": [0.0, 0.0], "geodesic_error": 0.0,
        "optimisation": None, "samples": int(c0.samples)})
    for g, opt in zip(geos, opts):
        pj = paths[g.index]
        pin = pj[mesh.vertex_interior[pj]]
        aj = np.degrees(np.abs(ang_all[pin])) if len(pin) else np.zeros(1)
        on_path = np.zeros(len(mesh.vertices_2d), dtype=bool)
        on_path[pj] = True
        touches = np.add.reduceat(on_path[mesh.face_indices], mesh.face_offsets[:-1]) >= 2
        inner_letter = "L" if g.crease.side == "left" else "R"
        inside = between & touches & (mesh.face_crease == g.crease.on) & (mesh.face_side == inner_letter)
        outside = between & (mesh.face_crease == g.index)
        key = (g.index, g.crease.side)
        creases.append({
            "crease": g.index, "on": int(g.crease.on), "side": g.crease.side,
            "assignment": g.assignment,
            "alpha_min_deg": float(np.degrees(g.alpha.min())), "alpha_max_deg": float(np.degrees(g.alpha.max())),
            "angle_sum_avg_deg": float(aj.mean()), "angle_sum_max_deg": float(aj.max()),
            **flatness_figures(inside, outside),
            "crossings": crossings[key], "crossing_area": areas[key],
            "cost_tau": cost_tau(g), "cost_beta_deg": float(np.degrees(cost_beta(g))),
            "undefined_rulings": int(g.undefined.sum()), "ends": list(g.end_kind),
            "gaps": list(g.gaps), "geodesic_error": g.geodesic_error,
            "optimisation": None if opt is None else opt.to_dict(), "samples": int(g.curved.sum()),
            "fans_crossed": g.fans_crossed})
    fl_avg, fl_max = mean_max(flat, between)
    l_avg, l_max = mean_max(flat, between & (mesh.face_side == "L"))
    r_avg, r_max = mean_max(flat, between & (mesh.face_side == "R"))
    n_coll = None
    if collisions:
        from .collision import self_intersections

        n_coll = int(len(self_intersections(mesh)))
    return SheetReport(
        name=sheet.name, samples=int(c0.samples),
        angle_sum_avg=float(np.abs(ang).mean()) if len(ang) else 0.0,
        angle_sum_max=float(np.abs(ang).max()) if len(ang) else 0.0,
        flatness_avg=fl_avg, flatness_max=fl_max, flatness_left_avg=l_avg, flatness_left_max=l_max,
        flatness_right_avg=r_avg, flatness_right_max=r_max, isometry_max=float(iso.max()),
        crossings=int(sum(crossings.values())), rulings_across_crease=base.rulings_across_crease,
        undefined_rulings=base.undefined_rulings, undefined_at=base.undefined_at,
        crossing_area=float(sum(areas.values())), alpha_min_deg=base.alpha_min_deg,
        alpha_max_deg=base.alpha_max_deg, faces=mesh.n_faces, vertices=len(mesh.vertices_2d),
        tolerance=tol, collisions=n_coll, creases=tuple(creases),
        gap_max=max([max(g.gaps) for g in geos], default=0.0))


# -- the motion -------------------------------------------------------------------------------

from .motion import FoldMotion  # noqa: E402


@dataclass(frozen=True, eq=False)
class SheetMotion(FoldMotion):
    """The fold motion of a whole sheet: ``frames`` are the primary's frames (a batched
    FoldModel), :attr:`sheets` the whole sheet in every frame."""

    primary: object = None

    @cached_property
    def _flat_limits(self) -> tuple:
        """The outer rulings' limit at a flat frame: those of the sheet folded by a
        thousandth of the design (the ratio 2 tau / (k sin alpha) has a finite limit)."""
        c = self.model.model.crease
        if c.mode == "rectified":
            return ()
        near = c.states(alpha_scale=np.array([1e-3]), alpha_shift=np.zeros(1), tau_scale=np.array([1e-3]))
        sheet = replace(self.model, model=self.model.model.replace(creases=(near[0],)))
        try:
            return tuple(g.flat_ratio for g in sheet.geometries)
        except GeometryError:
            return ()

    @cached_property
    def sheets(self) -> list[Sheet]:
        out = []
        for f in range(len(self.t)):
            try:
                frame = self.frames[f]
                flat = bool(np.all(np.asarray(frame.crease.alpha) == 0.0))
                out.append(replace(self.model, model=frame,
                                   flat_limits=self._flat_limits if flat else ()))
                out[-1]._built  # noqa: B018  (build now: name the frame that fails)
            except GeometryError as err:
                raise GeometryError(f"frame {f} (t = {self.t[f]:.3g}): {err.detail}",
                                    field=err.field) from err
        return out

    @cached_property
    def meshes(self) -> list:
        return [s.mesh() for s in self.sheets]

    @cached_property
    def _reports(self):
        return [s.report() for s in self.sheets]

    @cached_property
    def ruling_transition(self) -> np.ndarray:
        """Largest change of the primary's beta_L and beta_R against the design, degrees, (F, 2)."""
        return self.primary.ruling_transition

    def summary(self, *, collisions: bool = True) -> dict:
        out = super().summary(collisions=collisions)
        first = {}
        for c in range(1, len(self.model.added) + 1):
            hit = [f for f, r in enumerate(self.reports()) if r.creases[c]["crossings"]]
            first[f"crease[{c}]"] = hit[0] if hit else None
        out["first_crossing_frame_of_added"] = first
        return out
