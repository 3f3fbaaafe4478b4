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

Cost: a segment's band is fitted once for both of its ends, and the fans are searched
coarse to fine (every third direction first, then every direction near where the coarse
twist changes sign, unless the crossing there could not pass the tests below by twice
their margin); a crossing is judged only where every candidate of its window was
fitted. The rulings are those of the search over every segment (``coarse=1``), which the
tests check; ``benchmarks/rgbd_speed.py`` times it.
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


def _expansion(c, s_, s0, y0, j, k, exps):
    """Coefficients ``(B, m)`` of ``s^j y^k`` over the monomials ``exps`` of (dx, dy), with
    ``s = c dx + s_ dy - s0`` and ``y = -s_ dx + c dy - y0`` (one band per row)."""
    poly = {(0, 0): np.ones_like(c)}
    for lin in [(c, s_, -s0)] * j + [(-s_, c, -y0)] * k:
        new = {}
        for (a, b), v in poly.items():
            new[a + 1, b] = new.get((a + 1, b), 0) + v * lin[0]
            new[a, b + 1] = new.get((a, b + 1), 0) + v * lin[1]
            new[a, b] = new.get((a, b), 0) + v * lin[2]
        poly = new
    col = {e: i for i, e in enumerate(exps)}
    out = np.zeros((len(c), len(exps)))
    for e, v in poly.items():
        out[:, col[e]] = v
    return out


@dataclass(frozen=True, eq=False)
class _Features:
    """Per cloud point, once for all bands: its sheet offset from ``origin`` in units of
    ``_UNIT`` (``q (n, 2)``) and the monomials whose band sums give every band's fit:
    ``q``'s monomials of degree <= 6, those of degree <= 3 times the point, and the point's
    outer product, ``(n, 67)``."""

    origin: np.ndarray
    q: np.ndarray
    q1t: np.ndarray         #: ``(3, n)`` float32: ``q`` and a row of ones
    f: np.ndarray
    exps: list

    @classmethod
    def of(cls, uv, points):
        origin = uv.mean(axis=0) if len(uv) else np.zeros(2)
        q = (uv - origin) / _UNIT
        f6, exps = _monomials(q[:, 0], q[:, 1], 6)
        n = len(q)
        f3p = f6[:, :10, None] * points[:, None, :]
        pp = points[:, :, None] * points[:, None, :]
        return cls(origin, q, np.ascontiguousarray(np.c_[q, np.ones(n)].T, dtype=np.float32),
                   np.concatenate([f6, f3p.reshape(n, 30), pp.reshape(n, 9)], axis=1), exps)


def _band_twists(uv, points, p, t, L, band, offset, features=None):
    """The fit of the module docstring in the band of each segment ``p_b + s t_b``,
    ``0 <= s <= L_b`` (``p (B, 2)`` or one ``(2,)`` for all, ``t (B, 2)`` unit directions,
    ``L (B,)`` mm): twist ``d``, its standard error, the coverage of the band, its point
    count, the bending along ``f`` and across ``e`` (the ``y^2`` coefficient), each ``(B,)``.

    All bands at once from masked sums: the least-squares normal equations of the fit,
    the band's mean and scatter (its plane) and the heights' sum of squares are sums over
    the band's points of monomials of the points' offsets from one origin (``features``,
    made once per cloud), so one product of the band masks with the points' monomials gives
    them all; the sums of ``s^j y^k`` follow by expanding ``s`` and ``y`` in the offsets.
    (The fit's origin on the segment does not change ``d``, its error or ``f``: the basis
    spans the same space from any origin.) ``points`` are centred near 0 (the caller
    subtracts their mean, ``offset``, which orients each band's normal towards the camera);
    ``uv`` is in mm.
    """
    F = _Features.of(uv, points) if features is None else features
    B = len(t)
    p = np.broadcast_to(np.asarray(p, dtype=float), (B, 2))
    c, s_ = t[:, 0], t[:, 1]
    po = (p - F.origin) / _UNIT
    s0 = po[:, 0] * c + po[:, 1] * s_          # the band's start along and across, in q's frame
    y0 = -po[:, 0] * s_ + po[:, 1] * c
    # (B, n) in float32, where the work is (only which band holds a point, and where along it,
    # is taken from them): the offsets along and across each band scaled so that the band is
    # the square [-1, 1]^2, by one product
    Lu, h = L / _UNIT, band / 2 / _UNIT
    half = Lu / 2
    scale = np.concatenate([np.c_[c / half, s_ / half, -(s0 + half) / half],
                            np.c_[-s_ / h, c / h, -y0 / h]]).astype(np.float32)
    SY = scale @ F.q1t                                                # (2B, n): along, then across
    size = np.abs(SY)
    M = np.maximum(size[:B], size[B:]) <= 1
    del size
    b, pt = np.nonzero(M)
    # coverage along its length on both sides (a band cut by the boundary is biased): the
    # smaller over the two sides of the share of the ten stretches along the band holding
    # two points or more
    along = np.minimum(((SY[b, pt] + 1) * 5).astype(np.int32), 9)
    cells = np.bincount(b * 20 + along * 2 + (SY[B + b, pt] > 0), minlength=B * 20).reshape(B, 10, 2)
    del SY, pt, b, along
    count = cells.sum(axis=(1, 2))
    coverage = (cells >= 2).mean(axis=1).min(axis=1)
    G = M.astype(float) @ F.f
    exps = F.exps
    g6, g3p, gpp = G[:, :28], G[:, 28:58].reshape(B, 10, 3), G[:, 58:].reshape(B, 3, 3)
    sums = {}

    def moment(j, k):
        if (j, k) not in sums:
            sums[j, k] = np.einsum("bm,bm->b", _expansion(c, s_, s0, y0, j, k, exps), g6)
        return sums[j, k]

    ata = np.stack([np.stack([moment(a[0] + b[0], a[1] + b[1]) for b in _BASIS], -1) for a in _BASIS], -2)
    atp = np.stack([np.einsum("bm,bmx->bx", _expansion(c, s_, s0, y0, j, k, exps[:10]), g3p) for j, k in _BASIS], 1)
    twist = np.full(B, np.nan)
    se = np.full(B, np.inf)
    bend = np.full(B, np.nan)
    across = np.full(B, np.nan)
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


class _Pairs:
    """The band fits of the segments between boundary samples, each computed once (the
    segment from ``a`` to ``b`` is the one from ``b`` to ``a``: the same band, twist, error,
    bendings and coverage) and only when asked for, in batches."""

    _FIELDS = ("twist", "se", "coverage", "count", "bend", "across")

    def __init__(self, ends, uv, centred, offset, band, *, chunk_elements: int = 2_000_000):
        self.ends, self.uv, self.centred, self.offset, self.band = ends, uv, centred, offset, band
        self.features = _Features.of(uv, centred)
        m = len(ends)
        self.done = np.zeros((m, m), dtype=bool)
        self.values = {f: np.full((m, m), np.nan) for f in self._FIELDS}
        self.chunk = max(16, chunk_elements // max(len(uv), 1))

    def compute(self, a, b):
        """Fit the bands of the pairs ``(a, b)`` (index arrays) not fitted yet."""
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        key = np.unique(lo * len(self.ends) + hi)
        lo, hi = np.divmod(key, len(self.ends))
        todo = ~self.done[lo, hi]
        lo, hi = lo[todo], hi[todo]
        for i in range(0, len(lo), self.chunk):
            ia, ib = lo[i:i + self.chunk], hi[i:i + self.chunk]
            d = self.ends[ib] - self.ends[ia]
            L = np.linalg.norm(d, axis=1)
            got = _band_twists(self.uv, self.centred, self.ends[ia], d / L[:, None], L, self.band, self.offset,
                               features=self.features)
            for f, v in zip(self._FIELDS, got):
                self.values[f][ia, ib] = self.values[f][ib, ia] = v
            self.done[ia, ib] = self.done[ib, ia] = True

    def row(self, a, idx):
        return tuple(self.values[f][a, idx] for f in self._FIELDS)


def _fans(region, ends, min_length):
    """For each boundary sample, the other samples whose segment to it lies in the region and
    is at least ``min_length`` long, in order of direction: a list of ``(idx, theta)``."""
    import shapely

    grown = region.buffer(1e-6)
    shapely.prepare(grown)
    m = len(ends)
    ia, ib = np.triu_indices(m, 1)
    length = np.linalg.norm(ends[ib] - ends[ia], axis=1)
    ok = length >= min_length
    ia, ib = ia[ok], ib[ok]
    inside = shapely.contains(grown, shapely.linestrings(np.stack([ends[ia], ends[ib]], axis=1)))
    valid = np.zeros((m, m), dtype=bool)
    valid[ia[inside], ib[inside]] = valid[ib[inside], ia[inside]] = True
    fans = []
    for a in range(m):
        idx = np.flatnonzero(valid[a])
        d = ends[idx] - ends[a]
        theta = np.arctan2(d[:, 1], d[:, 0])
        order = np.argsort(theta)
        fans.append((idx[order], theta[order]))
    return grown, fans


def _near_sign_changes(theta, tw, se, bend, across, good, done, *, reach: int = 5, slack: float = 2.0):
    """Positions of a fan (sorted by direction) within ``reach`` of where, between two
    neighbouring fitted candidates (``done``), one of them usable (``good``), the twist
    changes sign or has no value: where the candidates in between may hold a ruling.
    Left out where :func:`_crossings` would refuse any crossing there by ``slack`` times its
    margin: the twist of the usable candidates around changes too slowly to be significant,
    or both candidates bend along more than across (the zero of the twist across the rulings).
    """
    k = np.flatnonzero(done)
    want = np.zeros(len(tw), dtype=bool)
    if len(k) < 2:
        return want
    i, j = k[:-1], k[1:]
    # a sign change by the twists of both (a candidate the boundary cuts has one too), or a
    # usable candidate next to one without a twist
    finite = np.isfinite(tw[i]) & np.isfinite(tw[j])
    change = (good[i] | good[j]) & ((finite & (tw[i] * tw[j] <= 0)) | (~finite & (good[i] != good[j])))
    usable = np.flatnonzero(good)
    for k0, k1 in zip(i[change], j[change]):
        ends = [e for e in (k0, k1) if good[e]]
        if all(abs(bend[e]) >= slack * 0.5 * abs(across[e]) for e in ends):
            continue
        w = usable[np.abs(theta[usable] - theta[ends[0]]) < 0.25]
        if len(w) >= 2:
            slope = np.polyfit(theta[w], tw[w], 1)[0]
            if abs(slope) * 0.25 * slack < 5 * np.sqrt(np.mean(se[w] ** 2)):
                continue
        want[max(k0 - reach, 0):k1 + reach + 1] = True
    return want


def estimate_rulings(region, uv: np.ndarray, points: np.ndarray, *, spacing: float = 6.0,
                     band: float = 36.0, min_length: float = 25.0, max_error_deg: float = 4.0,
                     min_coverage: float = 0.8, min_gap: float = 8.0, coarse: int = 3) -> EstimatedRulings:
    """Rulings and polygon model of the surface ``region`` (a shapely polygon on the sheet)
    from its cloud: sheet positions ``uv (n, 2)`` and 3D points ``(n, 3)``.

    From each boundary sample, the twist of the candidates to the other samples, in
    order of direction, changes sign where the ruling is; the ruling's direction is
    interpolated there and its error bound is ``3 se(d) / |dd/dtheta|``. Rulings whose
    bound exceeds ``max_error_deg`` (where the surface is too flat for the noise to
    tell directions apart) are refused.

    The fans are searched coarse to fine: first the segments between samples whose indices
    differ by a multiple of ``coarse`` (every ``coarse``-th direction of each fan; 1: every
    segment), then every segment near where the coarse twist changes sign or meets a band
    the boundary cuts; each segment's band is fitted once, whichever end it is seen from.
    """
    ends = _boundary_samples(region, spacing)
    offset = points.mean(axis=0) if len(points) else np.zeros(3)
    centred = points - offset
    grown, fans = _fans(region, ends, min_length)
    pairs = _Pairs(ends, uv, centred, offset, band)
    first = [idx[(idx - a) % coarse == 0] for a, (idx, _) in enumerate(fans)]
    pairs.compute(np.concatenate([np.full(len(f), a) for a, f in enumerate(first)] + [np.zeros(0, int)]).astype(int),
                  np.concatenate(first + [np.zeros(0, int)]).astype(int))
    if coarse > 1:
        more_a, more_b = [], []
        for a, (idx, theta) in enumerate(fans):
            tw, se, cov, _, bend, across = pairs.row(a, idx)
            done = pairs.done[a, idx]
            good = done & np.isfinite(tw) & (cov >= min_coverage)
            want = _near_sign_changes(theta, tw, se, bend, across, good, done) & ~done
            more_a.append(np.full(int(want.sum()), a))
            more_b.append(idx[want])
        pairs.compute(np.concatenate(more_a + [np.zeros(0, int)]).astype(int),
                      np.concatenate(more_b + [np.zeros(0, int)]).astype(int))
    found = []
    for a, (idx, theta) in enumerate(fans):
        if len(idx) < 2:
            continue
        tw, se, cov, counts, bend, across = pairs.row(a, idx)
        good = pairs.done[a, idx] & np.isfinite(tw) & (cov >= min_coverage)
        found += _crossings(grown, ends[a], theta, tw, se, cov, counts, bend, across, good, pairs.done[a, idx],
                            min_length=min_length, max_error_deg=max_error_deg)
    chosen = _supported(_non_crossing(found, min_gap))
    segs = np.array([[c[3], c[4]] for c in chosen]).reshape(-1, 2, 2)
    faces = _faces(region, segs, uv, points)
    return EstimatedRulings(segs, np.array([c[0] for c in chosen]), np.array([c[1] for c in chosen]),
                            np.array([c[2] for c in chosen], dtype=np.int64), faces)


def _crossings(grown, p, theta, tw, se, cov, counts, bend, across, good, done, *, min_length, max_error_deg):
    """The rulings of one fan: where the twist changes sign between two usable neighbouring
    candidates, smoothly and significantly, at the ruling's zero (not the one across); only
    where every candidate of the window around was fitted (``done``), as it is wherever the
    coarse search looked closer."""
    found = []
    if not good.any():
        return found
    top_bend = np.nanmax(np.abs(bend[good]))
    for k in range(len(theta) - 1):
        step = theta[k + 1] - theta[k]
        if not (good[k] and good[k + 1]) or tw[k] * tw[k + 1] > 0 or not 1e-9 < step <= 0.2:
            continue
        # d(theta) near the sign change: a line through the good neighbours
        w = np.arange(max(k - 4, 0), min(k + 6, len(theta)))
        if not done[w].all():
            continue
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
        if abs(np.interp(th, theta[w], bend[w])) > 0.2 * top_bend:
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
    return found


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
