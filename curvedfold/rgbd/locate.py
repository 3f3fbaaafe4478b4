"""Points of the sheet located in a mesh's triangles, and carried to the folded state."""

from __future__ import annotations

import numpy as np

__all__ = ["barycentric_2d", "locate", "on_mesh"]


def barycentric_2d(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Barycentric coordinates ``(..., 3)`` of 2D points in triangles (broadcasting)."""
    v0, v1, q = b - a, c - a, p - a
    den = v0[..., 0] * v1[..., 1] - v0[..., 1] * v1[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        l1 = (q[..., 0] * v1[..., 1] - q[..., 1] * v1[..., 0]) / den
        l2 = (v0[..., 0] * q[..., 1] - v0[..., 1] * q[..., 0]) / den
    return np.stack([1 - l1 - l2, l1, l2], axis=-1)


def locate(points: np.ndarray, tri2d: np.ndarray, *, eps: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """The triangle holding each 2D point and its barycentric coordinates.

    ``points (P, 2)``, ``tri2d (T, 3, 2)``; returns ``(triangle (P,) int, -1 outside;
    barycentric (P, 3))``. Candidates come from a bucket grid over the triangles'
    bounding boxes, so the cost grows with P + T, not P * T.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.full(len(points), -1, dtype=np.int64)
    bary = np.zeros((len(points), 3))
    if len(points) == 0 or len(tri2d) == 0:
        return out, bary
    lo_t, hi_t = tri2d.min(axis=1), tri2d.max(axis=1)
    lo = lo_t.min(axis=0)
    extent = np.maximum(hi_t.max(axis=0) - lo, 1e-9)
    n = int(np.clip(np.sqrt(len(tri2d)) * 2, 1, 512))
    cell = extent / n
    c0 = np.clip(((lo_t - lo) / cell).astype(np.int64), 0, n - 1)
    c1 = np.clip(((hi_t - lo) / cell).astype(np.int64), 0, n - 1)
    span = c1 - c0 + 1
    count = span[:, 0] * span[:, 1]
    tri_id = np.repeat(np.arange(len(tri2d)), count)
    k = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    cx = c0[tri_id, 0] + k % span[tri_id, 0]
    cy = c0[tri_id, 1] + k // span[tri_id, 0]
    key = cy * n + cx
    order = np.argsort(key, kind="stable")
    key, tri_id = key[order], tri_id[order]
    starts = np.searchsorted(key, np.arange(n * n))
    ends = np.searchsorted(key, np.arange(n * n), side="right")
    pc = np.floor((points - lo) / cell).astype(np.int64)
    inside_grid = np.all((pc >= 0) & (pc < n), axis=1)
    pk = np.where(inside_grid, pc[:, 1] * n + pc[:, 0], 0)
    m = np.where(inside_grid, ends[pk] - starts[pk], 0)
    pid = np.repeat(np.arange(len(points)), m)
    j = np.arange(m.sum()) - np.repeat(np.cumsum(m) - m, m)
    cand = tri_id[starts[pk][pid] + j]
    t = tri2d[cand]
    b = barycentric_2d(points[pid], t[:, 0], t[:, 1], t[:, 2])
    ok = np.all(b >= -eps, axis=1)
    # the first containing triangle per point
    pid_ok, cand_ok, b_ok = pid[ok][::-1], cand[ok][::-1], b[ok][::-1]
    out[pid_ok] = cand_ok
    bary[pid_ok] = b_ok
    return out, bary


def on_mesh(mesh, points: np.ndarray, *, triangles: np.ndarray | None = None):
    """3D positions ``(P, 3)`` of sheet points ``(P, 2)`` on a mesh's folded state (NaN
    off the sheet), their triangle ``(P,)`` and the triangle's unit top normal ``(P, 3)``."""
    tris = mesh.triangles if triangles is None else triangles
    which, bary = locate(points, mesh.vertices_2d[tris])
    v3 = mesh.vertices_3d[tris[np.maximum(which, 0)]]
    x = np.einsum("pi,pij->pj", bary, v3)
    n = np.cross(v3[:, 1] - v3[:, 0], v3[:, 2] - v3[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    off = which < 0
    x[off] = np.nan
    n[off] = np.nan
    return x, which, n
