r"""Rulings and a polygon model of one surface from its point cloud (thesis 5.1.4, after
Perriollat and Bartoli 2013).

Sample points are placed along the surface's boundary on the sheet (creases and
sheet edges); the segments between them that lie inside the surface are the
candidate rulings. A candidate is judged by the cloud points within a band around
it (sheet coordinates; the 3D points from the depth camera): on a developable
surface the tangent plane is constant along a ruling, so in a frame with ``s`` along
the segment and ``y`` across it, the points' height over their mean plane,

.. math::  z = a + b s + c y + d\,s y + e y^2 + f s^2 + g\,s y^2,

has no twist, ``d = 0``. At an angle ``delta`` to the ruling, ``d`` is about
``kappa delta`` (``kappa`` the curvature across the rulings), so the twist, a
least-squares coefficient over the whole band, sees the direction to first order,
where the straightness of a thin line would see it only to second. From each
boundary sample the candidates are taken in order of direction; where ``d`` changes
sign smoothly and significantly, and the bending along (``f``) is small there (the
twist vanishes across the rulings too), the ruling's direction is interpolated, with
the standard error ``se(d) / |dd/dtheta|``. Directions less precise than a bound are
not kept (where the surface is too flat for the noise, no direction stands out); a
ruling crossing a more precise one, or ending within ``min_gap`` of both ends of one,
is dropped, and so is one that no neighbour confirms (within 40 mm, turned by at most
8 degrees). Each face between the rulings gets a least-squares plane (an affine map
of the sheet into 3D fitted to its points): the polygon model (figure 5-9).

The directions are only as good as the curvature across the rulings allows against
the depth noise; ``benchmarks/rgbd_accuracy.py`` measures them against the model's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["EstimatedRulings", "estimate_rulings"]


@dataclass(frozen=True, eq=False)
class EstimatedRulings:
    """Rulings of one surface on the sheet: ``segments (m, 2, 2)`` mm, ``error_deg (m,)``
    (the direction's standard error),
    ``coverage (m,)`` and ``points (m,)`` in their bands; and the polygon model: one
    ``(polygon (k, 2) on the sheet, its 3D vertices (k, 3), points in the face)`` per face."""

    segments: np.ndarray
    error_deg: np.ndarray
    coverage: np.ndarray
    points: np.ndarray
    faces: list

    def to_dict(self) -> dict:
        return {"rulings": [{"from_mm": s[0].round(4).tolist(), "to_mm": s[1].round(4).tolist(),
                             "error_deg": round(float(t), 4), "coverage": round(float(c), 4),
                             "points": int(n)}
                            for s, t, c, n in zip(self.segments, self.error_deg, self.coverage, self.points)],
                "faces": [{"sheet_mm": p.round(4).tolist(), "points": int(n)} for p, _, n in self.faces]}


def _boundary_samples(region, spacing: float) -> np.ndarray:
    ring = region.exterior
    n = max(8, int(np.ceil(ring.length / spacing)))
    return np.array([ring.interpolate(t, normalized=True).coords[0] for t in np.arange(n) / n])


def _band_twist(uv, points, p, t, L, band):
    """Twist, its standard error and the coverage of the band of the segment ``p + s t``."""
    n = np.array([-t[1], t[0]])
    d = uv - p
    s, y = d @ t, d @ n
    m = (s >= 0) & (s <= L) & (np.abs(y) <= band / 2)
    count = int(m.sum())
    if count < 30:
        return np.nan, np.inf, 0.0, count, np.nan
    # covered along its length on both sides: a band cut by the boundary is biased
    along = np.minimum((s[m] / L * 10).astype(int), 9)
    side = y[m] > 0
    coverage = float(min(np.mean(np.bincount(along[side], minlength=10) >= 2),
                         np.mean(np.bincount(along[~side], minlength=10) >= 2)))
    pts = points[m]
    centre = pts.mean(axis=0)
    normal = np.linalg.svd(pts - centre, full_matrices=False)[2][2]
    if normal @ centre > 0:  # one side for every band: towards the camera
        normal = -normal
    z = (pts - centre) @ normal
    d_, se, f = _twist(s[m] - L / 2, y[m], z)
    return d_, se, coverage, count, f


def _twist(s, y, z):
    """Twist ``d`` (1/mm), its standard error, and the bending along, ``f``, of the fit in
    the module docstring."""
    a = np.c_[np.ones_like(s), s, y, s * y, y * y, s * s, s * y * y]
    scale = np.array([1.0, 1e-2, 1e-2, 1e-4, 1e-4, 1e-4, 1e-6])  # conditioning; undone below
    coef, _, rank, _ = np.linalg.lstsq(a / scale, z, rcond=None)
    if rank < a.shape[1] or len(z) <= a.shape[1] + 3:
        return np.nan, np.inf, np.nan
    coef = coef / scale
    dof = len(z) - a.shape[1]
    sigma2 = float(np.sum((z - a @ coef) ** 2)) / dof
    cov = np.linalg.pinv((a / scale).T @ (a / scale)) * sigma2
    return coef[3], float(np.sqrt(cov[3, 3])) / scale[3], coef[5]


def estimate_rulings(region, uv: np.ndarray, points: np.ndarray, *, spacing: float = 6.0,
                     band: float = 36.0, min_length: float = 25.0, max_error_deg: float = 1.0,
                     min_coverage: float = 0.8, min_gap: float = 8.0) -> EstimatedRulings:
    """Rulings and polygon model of the surface ``region`` (a shapely polygon on the sheet)
    from its cloud: sheet positions ``uv (n, 2)`` and 3D points ``(n, 3)``.

    From each boundary sample, the twist of the candidates to the other samples, in
    order of direction, changes sign where the ruling is; the ruling's direction is
    interpolated there and its standard error is ``se(d) / |dd/dtheta|``. Rulings whose
    error exceeds ``max_error_deg`` (where the surface is too flat for the noise to
    tell directions apart) are not kept.
    """
    import shapely

    ends = _boundary_samples(region, spacing)
    grown = region.buffer(1e-6)
    found = []
    for a in range(len(ends)):
        p = ends[a]
        d = ends - p
        length = np.linalg.norm(d, axis=1)
        ok = length >= min_length
        if not ok.any():
            continue
        lines = shapely.linestrings(np.stack([np.broadcast_to(p, d.shape), ends], axis=1)[ok])
        idx = np.flatnonzero(ok)[shapely.contains(grown, lines)]
        if len(idx) < 2:
            continue
        theta = np.arctan2(d[idx, 1], d[idx, 0])
        order = np.argsort(theta)
        idx, theta = idx[order], theta[order]
        rows = [_band_twist(uv, points, p, d[b] / length[b], length[b], band) for b in idx]
        tw = np.array([r[0] for r in rows])
        se = np.array([r[1] for r in rows])
        cov = np.array([r[2] for r in rows])
        bend = np.array([r[4] for r in rows])
        good = np.isfinite(tw) & (cov >= min_coverage)
        for k in range(len(idx) - 1):
            step = theta[k + 1] - theta[k]
            if not (good[k] and good[k + 1]) or tw[k] * tw[k + 1] > 0 or not 1e-9 < step <= 0.2:
                continue
            # d(theta) near the sign change: a line through the good neighbours
            w = np.arange(max(k - 4, 0), min(k + 6, len(idx)))
            w = w[good[w] & (np.abs(theta[w] - theta[k]) < 0.25)]
            if len(w) < 4:
                continue
            slope, icpt = np.polyfit(theta[w] - theta[k], tw[w], 1)
            th = theta[k] - icpt / slope
            if not theta[k] - step <= th <= theta[k + 1] + step:
                continue
            # a significant change (on a flat piece every direction has no twist) ...
            if abs(slope) * 0.25 < 5 * np.sqrt(np.mean(se[w] ** 2)):
                continue
            # ... and a smooth one, not a jump where the band meets the boundary
            misfit = np.sqrt(np.mean((tw[w] - (slope * (theta[w] - theta[k]) + icpt)) ** 2))
            if misfit > 3 * np.sqrt(np.mean(se[w] ** 2)):
                continue
            # twist also vanishes across the rulings; there the bending along is largest
            if abs(np.interp(th, theta[w], bend[w])) > 0.2 * np.nanmax(np.abs(bend[good])):
                continue
            error = float(np.sqrt(np.mean(se[w] ** 2) / len(w) * 3)) / abs(slope)
            if np.degrees(error) > max_error_deg:
                continue
            q = _exit(grown, p, th)
            if q is None or np.linalg.norm(q - p) < min_length:
                continue
            found.append((np.degrees(error), min(cov[k], cov[k + 1]), int(rows[k][3]), p, q))
    chosen = _supported(_non_crossing(found, min_gap))
    segs = np.array([[c[3], c[4]] for c in chosen]).reshape(-1, 2, 2)
    faces = _faces(region, segs, uv, points)
    return EstimatedRulings(segs, np.array([c[0] for c in chosen]), np.array([c[1] for c in chosen]),
                            np.array([c[2] for c in chosen], dtype=np.int64), faces)


def _exit(region, p, theta):
    """Where the ray from ``p`` (on the boundary) at angle ``theta`` leaves the region."""
    import shapely

    far = p + 1e4 * np.array([np.cos(theta), np.sin(theta)])
    inter = shapely.LineString([p, far]).intersection(region)
    parts = getattr(inter, "geoms", [inter])
    best = None
    for g in parts:
        if g.geom_type != "LineString" or g.is_empty:
            continue
        c = np.asarray(g.coords)
        if np.linalg.norm(c[0] - p) < 1e-3:
            best = c[-1]
    return best


def _non_crossing(found, min_gap):
    """Most precise first; no crossings, no near-duplicates."""
    chosen = []
    for c in sorted(found, key=lambda c: (c[0], -c[1])):
        p, q = c[3], c[4]
        clash = False
        for d in chosen:
            r, s = d[3], d[4]
            near = min(np.linalg.norm(p - r) + np.linalg.norm(q - s), np.linalg.norm(p - s) + np.linalg.norm(q - r))
            if _cross(p, q, r, s) or near < 2 * min_gap:
                clash = True
                break
        if not clash:
            chosen.append(c)
    return chosen


def _supported(chosen, *, near: float = 40.0, max_turn_deg: float = 8.0):
    """The rulings that a neighbour within ``near`` mm (between midpoints) confirms, turned by at
    most ``max_turn_deg``: rulings turn smoothly across a surface, and a direction found once
    on its own is as likely noise."""
    if len(chosen) < 2:
        return []
    mid = np.array([(c[3] + c[4]) / 2 for c in chosen])
    d = np.array([(c[4] - c[3]) / np.linalg.norm(c[4] - c[3]) for c in chosen])
    dist = np.linalg.norm(mid[:, None] - mid[None], axis=-1)
    turn = np.degrees(np.arccos(np.clip(np.abs(d @ d.T), 0, 1)))
    ok = (dist <= near) & (turn <= max_turn_deg)
    np.fill_diagonal(ok, False)
    return [c for c, keep in zip(chosen, ok.any(axis=1)) if keep]


def _cross(p, q, r, s) -> bool:
    """Whether segments pq and rs cross at a point inside both (shared ends do not count)."""
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    d1, d2 = orient(p, q, r), orient(p, q, s)
    d3, d4 = orient(r, s, p), orient(r, s, q)
    eps = 1e-9
    return (d1 * d2 < -eps) and (d3 * d4 < -eps)


def _faces(region, segs, uv, points):
    """Split the region by the rulings; fit each face's affine map sheet -> 3D."""
    import shapely
    from shapely.ops import split

    pieces = [region]
    for seg in segs:
        # a hair longer than the segment, so that it reaches across the boundary
        cut = shapely.LineString([seg[0] - (seg[1] - seg[0]) * 1e-6, seg[1] + (seg[1] - seg[0]) * 1e-6])
        pieces = [g for piece in pieces for g in split(piece, cut).geoms if g.area > 1e-6]
    faces = []
    for piece in pieces:
        poly = np.asarray(piece.exterior.coords)[:-1]
        inside = shapely.contains_xy(piece, uv[:, 0], uv[:, 1])
        n = int(inside.sum())
        if n >= 3:
            a = np.c_[uv[inside], np.ones(n)]
            coef = np.linalg.lstsq(a, points[inside], rcond=None)[0]
            xyz = np.c_[poly, np.ones(len(poly))] @ coef
        else:
            xyz = np.full((len(poly), 3), np.nan)
        faces.append((poly, xyz, n))
    return faces
