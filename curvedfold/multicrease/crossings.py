"""Where the (extended) spline of an added crease meets rulings, the outline and other creases."""

from __future__ import annotations

import numpy as np

from ..segments import crossings_between
from ._vectors import _cross2
from .bspline import T_END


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
    s0, s1 = np.sign(f[:, :-1]), np.sign(f[:, 1:])
    # a sign change, or a sample exactly on an edge's line (an end point drawn on the
    # outline meets it): the zero is the left end of its interval, or the last sample
    zero_last = np.zeros_like(s0, dtype=bool)
    zero_last[:, -1] = (s1[:, -1] == 0) & (s0[:, -1] != 0)
    j, k = np.nonzero((s0 * s1 < 0) | ((s0 == 0) & (s1 != 0)) | zero_last)
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(f[j, k] == 0, 0.0,
                        np.where(f[j, k + 1] == 0, 1.0, f[j, k] / (f[j, k] - f[j, k + 1])))
    t = td[k] + frac * (td[k + 1] - td[k])
    for _ in range(4):  # Newton on cross(e, C(t) - a) = 0
        g = _cross2(e[j], curve(t) - a[j])
        dg = _cross2(e[j], tangent(t))
        t = np.clip(t - np.where(dg != 0, g / np.where(dg == 0, 1.0, dg), 0.0), td[k], td[k + 1])
    u = np.einsum("ij,ij->i", curve(t) - a[j], e[j]) / np.einsum("ij,ij->i", e[j], e[j])
    ok = (u >= -1e-12) & (u <= 1 + 1e-12)
    return np.unique(t[ok])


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


def _segments_cross(p: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """For a polyline p (n, 2) and segments a-b (m, 2): index pairs (segment of p, segment)
    that cross at interior points of both (:func:`curvedfold.segments.crossings_between`)."""
    return crossings_between(p[:-1], p[1:], a, b, tol=tol)
