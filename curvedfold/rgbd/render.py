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

import numpy as np

from ..raster import Hits, _grid_for, cast, rasterise  # noqa: F401  (moved to the core; names kept)
from .camera import Camera

__all__ = ["Hits", "cast", "cast_in_chunks", "rasterise"]


def cast_in_chunks(tri: np.ndarray, rays: np.ndarray, *, cells: float, chunk: int = 1 << 18) -> Hits:
    """:func:`cast` with the rays met ``chunk`` at a time (the synthetic capture's many
    supersampled rays), so that its temporary arrays stay a chunk's."""
    return cast(tri, rays, cells=cells, chunk=chunk)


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
