"""Nearest points on triangle meshes: Ericson's closest point on a triangle (by Voronoi
regions), vectorised and broadcast, and the distance of points to a triangle soup with
linear memory (the point-triangle pairs a chunk at a time)."""

from __future__ import annotations

import numpy as np

__all__ = ["closest_on_triangles", "point_mesh_distance"]


def point_mesh_distance(points: np.ndarray, triangles: np.ndarray, *, chunk: int = 200_000
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each point (n, 3) to the nearest of ``triangles (m, 3, 3)`` and that
    nearest point, ``(n,), (n, 3)`` (Ericson's closest point on a triangle, by Voronoi
    regions). Memory stays linear: the point-triangle pairs are taken ``chunk`` at a time."""
    p = np.asarray(points, dtype=float)
    tri = np.asarray(triangles, dtype=float)
    n, m = len(p), len(tri)
    best = np.full(n, np.inf)
    near = np.zeros((n, 3))
    if m == 0:
        return best, near
    rows = max(1, chunk // m)
    for s in range(0, n, rows):
        q = closest_on_triangles(p[s:s + rows, None, :], tri[None])
        d = np.linalg.norm(q - p[s:s + rows, None, :], axis=2)
        j = np.argmin(d, axis=1)
        k = np.arange(len(j))
        best[s:s + rows] = d[k, j]
        near[s:s + rows] = q[k, j]
    return best, near


def closest_on_triangles(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """The point of triangle ``tri (..., 3, 3)`` nearest to ``p (..., 3)`` (broadcast), (..., 3)."""
    a, b, c = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.sum(ab * ap, -1), np.sum(ac * ap, -1)
    bp, cp = p - b, p - c
    d3, d4 = np.sum(ab * bp, -1), np.sum(ac * bp, -1)
    d5, d6 = np.sum(ab * cp, -1), np.sum(ac * cp, -1)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    tiny = 1e-300
    # inside the face
    den = np.maximum(va + vb + vc, tiny)
    v, w = vb / den, vc / den
    out = a + v[..., None] * ab + w[..., None] * ac
    # edges
    bc = (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0)
    wbc = (d4 - d3) / np.maximum((d4 - d3) + (d5 - d6), tiny)
    out = np.where(bc[..., None], b + wbc[..., None] * (c - b), out)
    e_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
    wac = d2 / np.maximum(d2 - d6, tiny)
    out = np.where(e_ac[..., None], a + wac[..., None] * ac, out)
    e_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
    vab = d1 / np.maximum(d1 - d3, tiny)
    out = np.where(e_ab[..., None], a + vab[..., None] * ab, out)
    # vertices
    out = np.where(((d6 >= 0) & (d5 <= d6))[..., None], c, out)
    out = np.where(((d3 >= 0) & (d4 <= d3))[..., None], b, out)
    out = np.where(((d1 <= 0) & (d2 <= 0))[..., None], a, out)
    return out
