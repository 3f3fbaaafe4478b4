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
twist vanishes across the rulings too: there the bending along, ``f``, must stay under half the
bending across, ``e``), the ruling's direction is interpolated, with
the bound ``3 se(d) / |dd/dtheta|`` on its error (three standard errors of the crossing;
``benchmarks/rgbd_accuracy.py`` prints every ruling's true error beside it on synthetic
captures with known rulings, see docs/rgbd.md). Directions less precise than a bound are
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
    (a bound on the direction's error: three standard errors),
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


_BASIS = ((0, 0), (1, 0), (0, 1), (1, 1), (0, 2), (2, 0), (1, 2))  # exponents of s, y: 1 s y sy y2 s2 sy2
_UNIT = 100.0  # mm: sheet offsets are scaled to this unit so that the moments stay near 1


def _monomials(dx, dy, degree):
    """``dx^a dy^b`` for a + b <= degree, ``(n, m)``, and their exponents ``[(a, b), ...]``."""
    exps = [(a, k - a) for k in range(degree + 1) for a in range(k + 1)]
    px = [np.ones_like(dx)]
    py = [np.ones_like(dy)]
    for _ in range(degree):
        px.append(px[-1] * dx)
        py.append(py[-1] * dy)
    return np.stack([px[a] * py[b] for a, b in exps], axis=-1), exps


def _expansion(c, s_, j, k, exps):
    """Coefficients ``(B, m)`` of ``s^j y^k`` over the monomials ``exps`` of (dx, dy), with
    ``s = c dx + s_ dy`` and ``y = -s_ dx + c dy`` (one direction per row)."""
    poly = {(0, 0): np.ones_like(c)}
    for lin in [(c, s_)] * j + [(-s_, c)] * k:
        new = {}
        for (a, b), v in poly.items():
            new[a + 1, b] = new.get((a + 1, b), 0) + v * lin[0]
            new[a, b + 1] = new.get((a, b + 1), 0) + v * lin[1]
        poly = new
    col = {e: i for i, e in enumerate(exps)}
    out = np.zeros((len(c), len(exps)))
    for e, v in poly.items():
        out[:, col[e]] = v
    return out


def _band_twists(uv, points, p, t, L, band, offset):
    """The fit of the module docstring in the band of each segment ``p + s t_b``, ``0 <= s <= L_b``
    (``t (B, 2)`` unit directions, ``L (B,)`` mm): twist ``d``, its standard error, the
    coverage of the band, its point count, the bending along ``f`` and across ``e`` (the
    ``y^2`` coefficient), each ``(B,)``.

    All bands at once from masked sums: the least-squares normal equations of the fit,
    the band's mean and scatter (its plane) and the heights' sum of squares are sums over
    the band's points of monomials of the points' offsets from ``p``, so one product of the
    band masks with the points' monomials gives them all; the sums of ``s^j y^k`` follow by
    expanding ``s`` and ``y`` in the offsets. (The fit's origin on the segment does not change
    ``d``, its error or ``f``: the basis spans the same space from any origin.) ``points``
    are centred near 0 (the caller subtracts their mean, ``offset``, which orients each
    band's normal towards the camera); ``uv`` is in mm.
    """
    B, n = len(t), len(uv)
    q = (uv - p) / _UNIT
    nrm = np.c_[-t[:, 1], t[:, 0]]
    # (n, B) in float32, where the work is (only which band holds a point is taken from them)
    qx, qy = q[:, :1].astype(np.float32), q[:, 1:].astype(np.float32)
    S = qx * t[:, 0].astype(np.float32) + qy * t[:, 1].astype(np.float32)
    Y = qx * nrm[:, 0].astype(np.float32) + qy * nrm[:, 1].astype(np.float32)
    Lu, h = L / _UNIT, band / 2 / _UNIT
    M = (S >= 0) & (S <= Lu.astype(np.float32)) & (np.abs(Y) <= np.float32(h))
    count = M.sum(axis=0)
    f6, exps = _monomials(q[:, 0], q[:, 1], 6)                       # (n, 28), degree <= 6
    f3p = f6[:, :10, None] * points[:, None, :]                      # degree <= 3, times x, y, z
    pp = points[:, :, None] * points[:, None, :]
    G = M.T.astype(float) @ np.concatenate([f6, f3p.reshape(n, 30), pp.reshape(n, 9)], axis=1)
    g6, g3p, gpp = G[:, :28], G[:, 28:58].reshape(B, 10, 3), G[:, 58:].reshape(B, 3, 3)
    c, s_ = t[:, 0], t[:, 1]
    sums = {}

    def moment(j, k):
        if (j, k) not in sums:
            sums[j, k] = np.einsum("bm,bm->b", _expansion(c, s_, j, k, exps), g6)
        return sums[j, k]

    ata = np.stack([np.stack([moment(a[0] + b[0], a[1] + b[1]) for b in _BASIS], -1) for a in _BASIS], -2)
    atp = np.stack([np.einsum("bm,bmx->bx", _expansion(c, s_, j, k, exps[:10]), g3p) for j, k in _BASIS], 1)
    twist = np.full(B, np.nan)
    se = np.full(B, np.inf)
    bend = np.full(B, np.nan)
    across = np.full(B, np.nan)
    coverage = _coverage(M, S, Y, Lu)
    ok = count > len(_BASIS) + 3
    ok &= count >= 30
    if ok.any():
        k = np.flatnonzero(ok)
        m = count[k].astype(float)
        centre = g3p[k, 0] / m[:, None]
        scatter = gpp[k] - m[:, None, None] * centre[:, :, None] * centre[:, None, :]
        normal = np.linalg.eigh(scatter)[1][:, :, 0]
        normal = np.where((np.einsum("bx,bx->b", normal, centre + offset) > 0)[:, None],
                          -normal, normal)
        a = ata[k]
        atz = np.einsum("bix,bx->bi", atp[k], normal) - np.einsum("bx,bx->b", centre, normal)[:, None] * a[:, :, 0]
        zz = np.einsum("bx,bxy,by->b", normal, scatter, normal)
        w = np.linalg.eigvalsh(a)
        full = w[:, 0] > 1e-12 * w[:, -1]
        inv = np.linalg.pinv(a)
        coef = np.einsum("bij,bj->bi", inv, atz)
        # the residual sum of squares, written so that an error in coef enters at second order
        rss = zz - 2 * np.einsum("bi,bi->b", coef, atz) + np.einsum("bi,bij,bj->b", coef, a, coef)
        sigma2 = np.maximum(rss, 0.0) / (m - len(_BASIS))
        k = k[full]
        twist[k] = coef[full, 3] / _UNIT ** 2
        se[k] = np.sqrt(inv[full, 3, 3] * sigma2[full]) / _UNIT ** 2
        bend[k] = coef[full, 5] / _UNIT ** 2
        across[k] = coef[full, 4] / _UNIT ** 2
    return twist, se, coverage, count, bend, across


def _coverage(M, S, Y, Lu):
    """Covered along its length on both sides (a band cut by the boundary is biased): the
    smaller over the two sides of the share of the ten stretches along the band holding two
    points or more, ``(B,)``."""
    B = M.shape[1]
    along = np.minimum((S * (10 / Lu).astype(np.float32)).astype(np.int32), 9)
    cell = np.where(M, along * 2 + (Y > 0) + np.arange(B, dtype=np.int32) * 21, np.arange(B, dtype=np.int32) * 21 + 20)
    cells = np.bincount(cell.ravel(), minlength=B * 21).reshape(B, 21)[:, :20].reshape(B, 10, 2)
    return (cells >= 2).mean(axis=1).min(axis=1)


def estimate_rulings(region, uv: np.ndarray, points: np.ndarray, *, spacing: float = 6.0,
                     band: float = 36.0, min_length: float = 25.0, max_error_deg: float = 4.0,
                     min_coverage: float = 0.8, min_gap: float = 8.0) -> EstimatedRulings:
    """Rulings and polygon model of the surface ``region`` (a shapely polygon on the sheet)
    from its cloud: sheet positions ``uv (n, 2)`` and 3D points ``(n, 3)``.

    From each boundary sample, the twist of the candidates to the other samples, in
    order of direction, changes sign where the ruling is; the ruling's direction is
    interpolated there and its error bound is ``3 se(d) / |dd/dtheta|``. Rulings whose
    bound exceeds ``max_error_deg`` (where the surface is too flat for the noise to
    tell directions apart) are refused.
    """
    import shapely

    ends = _boundary_samples(region, spacing)
    offset = points.mean(axis=0) if len(points) else np.zeros(3)
    centred = points - offset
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
        tw, se, cov, counts, bend, across = _band_twists(uv, centred, p, d[idx] / length[idx, None], length[idx],
                                                 band, offset)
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
            # ... and it is the ruling's zero, not the one across the rulings: along a direction
            # delta off the ruling the bending is kappa/2 sin^2 delta, across it kappa/2 cos^2 delta
            if abs(np.interp(th, theta[w], bend[w])) >= 0.5 * abs(np.interp(th, theta[w], across[w])):
                continue
            # a bound, not a standard error: three standard errors of the crossing. The neighbouring
            # candidates share most of their points, so their errors are not averaged down
            error = 3 * float(np.sqrt(np.mean(se[w] ** 2))) / abs(slope)
            if np.degrees(error) > max_error_deg:
                continue
            q = _exit(grown, p, th)
            if q is None or np.linalg.norm(q - p) < min_length:
                continue
            found.append((np.degrees(error), min(cov[k], cov[k + 1]), int(counts[k]), p, q))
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
