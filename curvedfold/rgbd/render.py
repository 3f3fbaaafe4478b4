"""Rendering a textured triangle mesh into a camera: the synthetic capture's renderer.

A software renderer in vectorised numpy. The mesh is first rasterised into an
undistorted pinhole grid (triangle index per cell, z-buffered over all fragments at
once); every sample ray of the real (distorted) camera then takes the triangle of
its cell and is intersected exactly with that triangle's plane, which gives the 3D
point, the depth along the optical axis, the barycentric coordinates and so the
point on the sheet (mm) where the texture is read. Only rays next to a silhouette
can pick a neighbouring triangle (within one grid cell).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .camera import Camera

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
    d = np.stack([lo[0] + fx / cells, lo[1] + fy / cells, np.ones(len(fx))], axis=-1)
    p0 = t[ft, 0]
    n = np.cross(t[ft, 1] - p0, t[ft, 2] - p0)
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = np.einsum("ij,ij->i", n, p0) / np.einsum("ij,ij->i", n, d)
    depth = np.where(np.isfinite(depth) & (depth > 0), depth, np.inf)
    cell = fy * cols + fx
    order = np.lexsort((depth, cell))
    cell, first = np.unique(cell[order], return_index=True)
    out = np.full(rows * cols, -1, dtype=np.int64)
    out[cell] = ids[ft[order][first]]
    return out.reshape(rows, cols)


def cast(tri: np.ndarray, rays: np.ndarray, *, cells: float) -> Hits:
    """Intersect rays ``(..., 3)`` (normalised, z = 1) with triangles ``(T, 3, 3)``."""
    shape = rays.shape[:-1]
    r = rays.reshape(-1, 3)
    lo, size = _grid_for(r[:, :2], cells)
    grid = rasterise(tri, lo=lo, cells=cells, size=size)
    j = np.clip(np.rint((r[:, 0] - lo[0]) * cells), 0, size[0] - 1).astype(np.int64)
    i = np.clip(np.rint((r[:, 1] - lo[1]) * cells), 0, size[1] - 1).astype(np.int64)
    hit = grid[i, j]
    tri_out = np.full(len(r), -1, dtype=np.int64)
    point = np.zeros((len(r), 3))
    bary = np.zeros((len(r), 3))
    cos = np.zeros(len(r))
    # per triangle: the plane and the dual basis that gives barycentric coordinates
    p0, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    n = np.cross(e1, e2)
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = n / np.linalg.norm(n, axis=1, keepdims=True)
        offset = np.einsum("ij,ij->i", unit, p0)
        d00, d01, d11 = (e1 * e1).sum(1), (e1 * e2).sum(1), (e2 * e2).sum(1)
        den = (d00 * d11 - d01 * d01)[:, None]
        u1 = (d11[:, None] * e1 - d01[:, None] * e2) / den
        u2 = (d00[:, None] * e2 - d01[:, None] * e1) / den
        sel = np.flatnonzero(hit >= 0)
        h, rs = hit[sel], r[sel]
        along = np.einsum("ij,ij->i", unit[h], rs)
        s = offset[h] / along
        p = s[:, None] * rs
        q = p - p0[h]
        b1 = np.einsum("ij,ij->i", q, u1[h])
        b2 = np.einsum("ij,ij->i", q, u2[h])
        c = -along / np.linalg.norm(rs, axis=1)
    good = np.isfinite(s) & (s > 0) & np.isfinite(b1) & np.isfinite(b2)
    sel, s_hit = sel[good], h[good]
    tri_out[sel] = s_hit
    point[sel] = p[good]
    bary[sel] = np.stack([1 - b1 - b2, b1, b2], axis=-1)[good]
    cos[sel] = c[good]
    return Hits(tri_out.reshape(shape), point.reshape(*shape, 3), bary.reshape(*shape, 3),
                cos.reshape(shape))


def pixel_rays(camera: Camera, *, supersample: int = 1) -> np.ndarray:
    """Rays ``(H, W, s*s, 3)`` through ``s x s`` sub-pixel centres of every pixel.

    Pixel centres are undistorted exactly; the sub-pixel rays follow from the ray
    field's gradient (the distortion varies on a scale of hundreds of pixels, so the
    linear step is exact to about 1e-7 pixel).
    """
    s = supersample
    yy, xx = np.mgrid[0:camera.height, 0:camera.width]
    centre = camera.rays(np.stack([xx, yy], axis=-1).astype(float))
    if s == 1:
        return centre[:, :, None, :]
    d_dy, d_dx = np.gradient(centre[..., :2], axis=(0, 1))
    offsets = (np.arange(s) + 0.5) / s - 0.5
    oy, ox = (a.ravel() for a in np.meshgrid(offsets, offsets, indexing="ij"))
    xy = (centre[:, :, None, :2] + d_dx[:, :, None] * ox[:, None] + d_dy[:, :, None] * oy[:, None])
    return np.concatenate([xy, np.ones((*xy.shape[:-1], 1))], axis=-1)


def cells_for(camera: Camera, supersample: int = 1) -> float:
    """Grid cells per normalised unit: the camera's sampling."""
    return float(supersample * max(camera.fx, camera.fy))


def nearest_hit(tri: np.ndarray, rays: np.ndarray, *, chunk: int = 256) -> np.ndarray:
    """Exact depth (z, mm) of the first triangle each ray ``(P, 3)`` meets, inf for none.

    Every ray against every triangle (Moller-Trumbore), for the few rays of a ground
    truth; :func:`cast` is the renderer's fast path.
    """
    p0, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    out = np.full(len(rays), np.inf)
    for s in range(0, len(rays), chunk):
        d = rays[s:s + chunk, None, :]
        h = np.cross(d, e2)
        a = np.einsum("rtj,tj->rt", h, e1)
        with np.errstate(divide="ignore", invalid="ignore"):
            f = 1.0 / a
            sv = -p0
            u = f * np.einsum("rtj,tj->rt", h, sv)
            q = np.cross(sv, e1)
            v = f * np.einsum("rj,tj->rt", d[:, 0], q)
            z = f * np.einsum("tj,tj->t", e2, q)[None, :] * d[:, 0, 2:3]
        ok = (np.abs(a) > 1e-12) & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (z > 0)
        out[s:s + chunk] = np.where(ok, z, np.inf).min(axis=1)
    return out
