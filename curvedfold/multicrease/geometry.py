"""An added crease computed on the surface it lies on (8.1.2): :func:`added_geometry` and its result :class:`AddedGeometry`."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Callable, NamedTuple

import numpy as np

from ..errors import GeometryError
from ._vectors import _cross2, _unit
from .bspline import T_END, bspline
from .crossings import _outline_hits, _ruling_crossings, _segments_cross, outline_param
from .derivatives import _local_derivatives, _poly_at
from .design import AddedCrease, Surface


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


#: a crossing nearer a knot than this fraction of the spacing there carries the knot's fan
_SNAP = 0.02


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
    beta_out = np.arctan2(1.0, ratio - cos_bi / sin_bi)       # Eq. (2.8) + Eq. (2.9)
    out = sign                                                # outer: the crease's right / left
    r2 = np.cos(beta_out)[:, None] * T2d + out * np.sin(beta_out)[:, None] * N2d
    u3 = out * cos_a[:, None] * N + sin_a[:, None] * B        # in the outer surface, normal to T
    r3 = np.cos(beta_out)[:, None] * T + np.sin(beta_out)[:, None] * u3
    return dict(T=T, N=N, B=B, T2d=T2d, N2d=N2d, k2d=k2d, k=k, tau=tau, alpha=alpha,
                beta_in=beta_in, beta_out=beta_out, undefined=small & (np.abs(tau) > 1e-9),
                r2=r2, r3=r3, u3=u3, k_geo=k_geo)


class _Crossings(NamedTuple):
    """The spline's crossings with the rulings of its surface, in parameter order
    (:func:`_surface_crossings`): ruling index ``i``, spline parameter ``t``, distance
    ``s`` along the ruling, the extended curve and its tangent, the outline ends ``t0,
    t1``, and whether the spline runs against the crease it lies on."""

    i: np.ndarray
    t: np.ndarray
    s: np.ndarray
    curve: Callable
    tangent: Callable
    t0: float
    t1: float
    backwards: bool


def _surface_crossings(crease: AddedCrease, inner: Surface, paper, spline, fp: str) -> _Crossings:
    """Step 2 of the module docstring: where the (extended) spline crosses the rulings of
    its surface and the outline; refuses a path that leaves the surface or the sheet."""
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
    return _Crossings(i, t, s, curve, tangent, t0, t1, bool(step[0] < 0))


def _curved_frames(crease: AddedCrease, inner: Surface, spline, i, tc, x3c, flat_limit):
    """Steps 3-5 at the crossings on the spline (parameters ``tc``, 3D points ``x3c``):
    derivative fits by knot span and by piece of the inner surface between its fans, then
    frames and parameters. Returns ``(frames, fans crossed)``."""
    # 3D derivatives in the spline parameter, by knot span (the third derivative jumps at
    # the knots t = 1, 2: there the outer ruling angle jumps and a fan of two rulings
    # from the knot's vertex closes the gap between them)
    span = np.clip(np.floor(tc), 0, T_END - 1).astype(np.int64)
    # nor across a fan of the inner surface (two rulings from one vertex: a knot of the
    # crease it lies on), where that surface's ruling direction jumps
    fans = np.flatnonzero(inner.vertex[:-1] == inner.vertex[1:])
    piece = np.searchsorted(fans, i, side="left")
    group = span * (len(fans) + 1) + piece
    fans_crossed = int(np.sum((fans >= i.min()) & (fans < i.max())))
    d1, d2, d3 = _local_derivatives(tc, x3c, order=3, width=5, group=group)
    limit = None if flat_limit is None else np.interp(tc, *flat_limit)
    fr = _crease_frame(crease.side, d1, d2, d3, spline.derivative(1)(tc), spline.derivative(2)(tc),
                       inner.direction_2d[i], inner.direction_3d[i], limit)
    return fr, fans_crossed


def _knot_frames(crease: AddedCrease, inner: Surface, spline, curve, i, tc, x3c, fp: str):
    """Step 6: the two limits of the frame at each knot t = 1, 2 between the crossings.
    Returns ``(on_knot, knot_data)``: ``{crossing: frames}`` for a crossing (almost) on a
    knot, which carries the fan itself, and ``(t, 3D point, frames, interpolated inner
    ruling)`` for a knot that gets a vertex of its own."""
    knots = [kn for kn in (1.0, 2.0) if tc[0] < kn < tc[-1]
             and np.sum(tc < kn) >= 3 and np.sum(tc > kn) >= 3]
    on_knot = {}       # crossing (index into the curved ones) that lies on a knot
    knot_data = []
    for kn in knots:
        left = np.flatnonzero(tc < kn)[-6:]
        right = np.flatnonzero(tc > kn)[:6]
        near = np.abs(tc - kn) <= _SNAP * (tc[right[0]] - tc[left[-1]])
        left, right = left[~near[left]][-5:], right[~near[right]][:5]
        pl = _poly_at(tc[left], x3c[left], kn, 3)
        pr = _poly_at(tc[right], x3c[right], kn, 3)
        local = tc[right[0]] - tc[left[-1]]
        at = np.flatnonzero(np.abs(tc - kn) <= _SNAP * local)
        if len(at):
            # a crossing (almost) on the knot carries the fan itself, both limits there: a
            # knot vertex microns from a crossing would leave the next crease on this
            # surface two rulings microns apart, and an ill-conditioned fit
            q = int(at[0])
            pl = _poly_at(tc[left], x3c[left], float(tc[q]), 3)
            pr = _poly_at(tc[right], x3c[right], float(tc[q]), 3)
            kn = float(tc[q])
            on_knot[q] = _crease_frame(
                crease.side, _two(pl[1], pr[1]), _two(pl[2], pr[2]), _two(pl[3], pr[3]),
                spline.derivative(1)(np.array([kn, kn])), spline.derivative(2)(np.array([kn, kn])),
                _two(inner.direction_2d[i[q]], inner.direction_2d[i[q]]),
                _two(inner.direction_3d[i[q]], inner.direction_3d[i[q]]))
            continue
        k2 = curve(np.array([kn]))[0]
        interp = _interpolated_ruling(inner, int(i[left[-1]]), k2)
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
    return on_knot, knot_data


def _two(a, b):
    return np.vstack([a, b])


class _Path(NamedTuple):
    """The path vertices between the two outline ends, in parameter order (crossings and
    knot vertices), and the frames per outer ruling (two at a knot)."""

    x2d: np.ndarray
    x3d: np.ndarray
    t: list
    curved: list
    ruling: list
    frames: dict
    ruling_vertex: np.ndarray     # path index (outline start = 0) of each outer ruling
    interpolated: list


def _merge_path(cr: _Crossings, curved, c, x2d_r, x3d_r, fr: dict, on_knot: dict,
                knot_data: list) -> _Path:
    """Crossings and knot vertices merged in parameter order, with their frames."""
    i, t, curve = cr.i, cr.t, cr.curve
    path2, path3, path_t, path_curved, path_ruling = [], [], [], [], []
    rows = {key: [] for key in fr}
    ruling_vertex = []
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
    return _Path(np.array(path2), np.array(path3), path_t, path_curved, path_ruling,
                 {key: np.array(v) for key, v in rows.items()}, np.array(ruling_vertex), interpolated)


def _ends(crease: AddedCrease, inner: Surface, paper, cr: _Crossings, c, tc, x2d_r, x3d_r,
          n_path: int, lift, others, fp: str):
    """The two outline ends: their 2D and 3D points, kinds ("cut", "extension", "flat"),
    the interpolated inner rulings to them and their outline parameters; refuses a path
    that crosses another crease or leaves its surface."""
    i, curve, t0, t1 = cr.i, cr.curve, cr.t0, cr.t1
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
    kinds = ["extension" if t0 < 0.0 else "cut", "extension" if t1 > T_END else "cut"]
    interpolated = []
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
    return ends2, ends3, (kinds[0], kinds[1]), interpolated, (float(sp), float(ep))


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

    The steps of the module docstring: the crossings (:func:`_surface_crossings`),
    frames at them (:func:`_curved_frames`) and at the knots (:func:`_knot_frames`),
    the path in parameter order (:func:`_merge_path`), the outer rulings cast to the
    outline, and the ends (:func:`_ends`).
    """
    fp = field_path or f"crease[{index}]"
    control = np.asarray(crease.control_points, dtype=float)
    spline = bspline(control)
    cr = _surface_crossings(crease, inner, paper, spline, fp)
    if cr.backwards:  # run along the crease it lies on: reverse the spline
        if flat_limit is not None:
            flat_limit = (T_END - flat_limit[0][::-1], flat_limit[1][::-1])
        return added_geometry(index, replace(crease, control_points=control[::-1].copy()), inner,
                              paper, lift=lift, others=others, flat_limit=flat_limit,
                              field_path=field_path)
    i, t, s = cr.i, cr.t, cr.s
    x2d_r = cr.curve(t)
    x3d_r = inner.origin_3d[i] + s[:, None] * inner.direction_3d[i]
    curved = (t >= 0.0) & (t <= T_END)
    c = np.flatnonzero(curved)
    if len(c) < 5:
        raise GeometryError(f"only {len(c)} of the crease's ruling crossings lie on its spline;"
                            " expected at least 5", field=f"{fp}.points")
    tc = t[c]
    fr, fans_crossed = _curved_frames(crease, inner, spline, i[c], tc, x3d_r[c], flat_limit)
    on_knot, knot_data = _knot_frames(crease, inner, spline, cr.curve, i[c], tc, x3d_r[c], fp)
    path = _merge_path(cr, curved, c, x2d_r, x3d_r, fr, on_knot, knot_data)
    fr, ruling_vertex = path.frames, path.ruling_vertex
    origin2, origin3 = path.x2d[ruling_vertex - 1], path.x3d[ruling_vertex - 1]
    length, param = paper.cast(origin2, fr["r2"])
    if not np.all(np.isfinite(length)):
        raise GeometryError("an outer ruling finds no outline to end on", field=fp)
    tau_in = np.interp(np.array(path.t)[ruling_vertex - 1], t, inner.tau[i])
    outer = Surface(crease=index, side=crease.side, origin_2d=origin2, origin_3d=origin3,
                    direction_2d=fr["r2"], direction_3d=fr["r3"], length=length, tau=fr["tau"],
                    vertex=ruling_vertex)
    ends2, ends3, kinds, end_rulings, end_param = _ends(
        crease, inner, paper, cr, c, tc, x2d_r, x3d_r, len(path.x2d) + 2, lift, others, fp)
    out = 1.0 if crease.side == "right" else -1.0
    maps = tuple((origin2[j], origin3[j], np.vstack([fr["T2d"][j], out * fr["N2d"][j]]),
                  np.vstack([fr["T"][j], fr["u3"][j]])) for j in (0, -1))
    geo = AddedGeometry(
        index=index, crease=crease, inner=inner, control_points=control,
        t=np.r_[cr.t0, path.t, cr.t1], x2d=np.vstack([ends2[0], path.x2d, ends2[1]]),
        x3d=np.vstack([ends3[0], path.x3d, ends3[1]]), curved=np.r_[False, path.curved, False],
        ruling=np.r_[-1, path.ruling, -1], T2d=fr["T2d"], N2d=fr["N2d"], T=fr["T"], N=fr["N"],
        B=fr["B"], k2d=fr["k2d"], k=fr["k"], tau=fr["tau"], alpha=fr["alpha"],
        beta_in=fr["beta_in"], beta_out=fr["beta_out"], undefined=fr["undefined"], outer=outer,
        outer_param=param, end_kind=kinds, end_param=end_param, flat_maps=maps,
        geodesic_error=float(np.abs(fr["k_geo"] - fr["k2d"]).max()), tau_inner=tau_in,
        interpolated=tuple(sorted(path.interpolated + end_rulings)), fans_crossed=fans_crossed)
    if crease.assignment is not None and crease.assignment != geo.assignment:
        raise GeometryError(
            f"on this surface the crease folds as a {geo.assignment} (alpha from"
            f" {math.degrees(fr['alpha'].min()):.3g} to {math.degrees(fr['alpha'].max()):.3g}"
            f" degrees), not a {crease.assignment}", field=f"{fp}.assignment")
    return geo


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
