"""Z-buffered rasterisation of triangles into a pinhole grid, in vectorised numpy.

The project's one renderer: the synthetic RGBD captures (:mod:`curvedfold.rgbd.render`)
and the pictures of :mod:`curvedfold.picture` both go through :func:`rasterise`
(triangle index per cell, z-buffered over all fragments at once) and :func:`cast`
(every ray intersected exactly with the plane of its cell's triangle: 3D point,
depth along the optical axis, barycentric coordinates). Triangles are given in a
camera frame looking along +z; a cell's normalised coordinates are ``(x / z, y / z)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Hits", "cast", "rasterise"]


@dataclass(frozen=True, eq=False)
class Hits:
    """What the rays of a camera hit: per ray ``triangle`` (-1 none), ``point`` (camera
    frame, mm), ``barycentric`` (3,), ``cos_incidence`` (> 0 where the triangle's
    front faces the camera)."""

    triangle: np.ndarray
    point: np.ndarray
    barycentric: np.ndarray
    cos_incidence: np.ndarray

    @property
    def depth(self) -> np.ndarray:
        """z along the optical axis (mm), NaN where nothing was hit."""
        return np.where(self.triangle >= 0, self.point[..., 2], np.nan)


def _grid_for(rays_xy: np.ndarray, cells: float):
    """A pinhole grid covering the normalised ray coordinates, ``cells`` per unit."""
    lo = rays_xy.min(axis=0) - 2.0 / cells
    hi = rays_xy.max(axis=0) + 2.0 / cells
    size = np.ceil((hi - lo) * cells).astype(int) + 1
    return lo, size


def rasterise(tri: np.ndarray, *, lo, cells: float, size) -> np.ndarray:
    """Nearest triangle per cell of a pinhole grid, ``(rows, cols)`` int, -1 empty.

    ``tri (T, 3, 3)`` are camera-frame triangles (z > 0); cell ``(i, j)`` is centred on
    the normalised coordinates ``lo + (j, i) / cells``.
    """
    cols, rows = int(size[0]), int(size[1])
    z = tri[..., 2]
    ok = np.all(z > 1e-6, axis=1)
    ids = np.flatnonzero(ok)
    t = tri[ids]
    u = (t[..., 0] / t[..., 2] - lo[0]) * cells
    v = (t[..., 1] / t[..., 2] - lo[1]) * cells
    y0 = np.clip(np.ceil(v.min(axis=1)), 0, rows - 1).astype(np.int64)
    y1 = np.clip(np.floor(v.max(axis=1)), 0, rows - 1).astype(np.int64)
    n_rows = np.maximum(y1 - y0 + 1, 0)
    which = np.repeat(np.arange(len(ids)), n_rows)
    y = (np.arange(n_rows.sum()) - np.repeat(np.cumsum(n_rows) - n_rows, n_rows) + y0[which]).astype(float)
    # the row's span: where the horizontal line crosses the triangle's three edges
    ua, va = u[which], v[which]
    ub, vb = np.roll(ua, -1, axis=1), np.roll(va, -1, axis=1)
    yy = y[:, None]
    crosses = ((va - yy) * (vb - yy) <= 0) & (va != vb)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = ua + (yy - va) * (ub - ua) / (vb - va)
    xl = np.where(crosses, x, np.inf).min(axis=1)
    xr = np.where(crosses, x, -np.inf).max(axis=1)
    xl = np.clip(np.ceil(xl), 0, cols - 1)
    xr = np.clip(np.floor(xr), 0, cols - 1)
    count = np.where(np.isfinite(xl) & np.isfinite(xr), np.maximum(xr - xl + 1, 0), 0).astype(np.int64)
    frag = np.repeat(np.arange(len(y)), count)
    fx = (np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count) + xl[frag]).astype(np.int64)
    fy = y[frag].astype(np.int64)
    ft = which[frag]
    # depth of each fragment: its ray against the triangle's plane
    # (the plane n . p = offset once per triangle, then z = offset / (n . (x, y, 1)))
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    offset = np.einsum("ij,ij->i", n, t[:, 0])
    nf = n[ft]
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = offset[ft] / (nf[:, 0] * (lo[0] + fx / cells) + nf[:, 1] * (lo[1] + fy / cells) + nf[:, 2])
    depth = np.where(np.isfinite(depth) & (depth > 0), depth, np.inf)
    cell = fy * cols + fx
    order = np.lexsort((depth, cell))
    cell, first = np.unique(cell[order], return_index=True)
    out = np.full(rows * cols, -1, dtype=np.int64)
    out[cell] = ids[ft[order][first]]
    return out.reshape(rows, cols)


def cast(tri: np.ndarray, rays: np.ndarray, *, cells: float, chunk: int | None = None) -> Hits:
    """Intersect rays ``(..., 3)`` (normalised, z = 1) with triangles ``(T, 3, 3)``.

    ``chunk``: the rays are met ``chunk`` at a time against the one grid, so that the
    temporary arrays stay a chunk's (the same hits, bit for bit); ``None``: all at once."""
    shape = rays.shape[:-1]
    r = rays.reshape(-1, 3)
    lo, size = _grid_for(r[:, :2], cells)
    grid = rasterise(tri, lo=lo, cells=cells, size=size)
    n = len(r)
    tri_out = np.full(n, -1, dtype=np.int64)
    point = np.zeros((n, 3))
    bary = np.zeros((n, 3))
    cos = np.zeros(n)
    # per triangle: the plane and the dual basis that gives barycentric coordinates
    p0, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    nrm = np.cross(e1, e2)
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
        offset = np.einsum("ij,ij->i", unit, p0)
        d00, d01, d11 = (e1 * e1).sum(1), (e1 * e2).sum(1), (e2 * e2).sum(1)
        den = (d00 * d11 - d01 * d01)[:, None]
        u1 = (d11[:, None] * e1 - d01[:, None] * e2) / den
        u2 = (d00[:, None] * e2 - d01[:, None] * e1) / den
    step = n if chunk is None else max(1, int(chunk))
    for a in range(0, n, step):
        rc = r[a:a + step]
        j = np.clip(np.rint((rc[:, 0] - lo[0]) * cells), 0, size[0] - 1).astype(np.int64)
        i = np.clip(np.rint((rc[:, 1] - lo[1]) * cells), 0, size[1] - 1).astype(np.int64)
        hit = grid[i, j]
        with np.errstate(divide="ignore", invalid="ignore"):
            sel = np.flatnonzero(hit >= 0)
            h, rs = hit[sel], rc[sel]
            along = np.einsum("ij,ij->i", unit[h], rs)
            s = offset[h] / along
            p = s[:, None] * rs
            q = p - p0[h]
            b1 = np.einsum("ij,ij->i", q, u1[h])
            b2 = np.einsum("ij,ij->i", q, u2[h])
            c = -along / np.linalg.norm(rs, axis=1)
        good = np.isfinite(s) & (s > 0) & np.isfinite(b1) & np.isfinite(b2)
        at = a + sel[good]
        tri_out[at] = h[good]
        point[at] = p[good]
        bary[at] = np.stack([1 - b1 - b2, b1, b2], axis=-1)[good]
        cos[at] = c[good]
    return Hits(tri_out.reshape(shape), point.reshape(*shape, 3), bary.reshape(*shape, 3),
                cos.reshape(shape))
