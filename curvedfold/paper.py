"""Paper outline: any simple polygon; ray casting and point location, vectorised.

The outline is stored counter-clockwise without a repeated closing vertex.
A point on the outline is also named by its *outline parameter*: the arc
length from vertex 0 walking counter-clockwise, in [0, perimeter).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .errors import GeometryError

__all__ = ["Paper"]


@dataclass(frozen=True, eq=False)
class Paper:
    """A sheet: a simple polygon ``outline (V, 2)`` in mm, counter-clockwise."""

    outline: np.ndarray

    @classmethod
    def rectangle(cls, width: float, height: float) -> "Paper":
        """The sheet [0, width] x [0, height]."""
        if not (width > 0 and height > 0):
            raise GeometryError(f"expected positive width and height, got {width} x {height}",
                                field="width" if not width > 0 else "height")
        return cls.polygon([[0.0, 0.0], [width, 0.0], [width, height], [0.0, height]])

    @classmethod
    def polygon(cls, points) -> "Paper":
        """Any simple polygon; orientation and a repeated last vertex are normalised.

        Raises :class:`GeometryError` for fewer than 3 distinct vertices, zero
        area, or a self-intersecting outline.
        """
        import shapely

        pts = np.array(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise GeometryError(f"expected a list of [x, y] points, got shape {pts.shape}",
                                field="points")
        if not np.all(np.isfinite(pts)):
            raise GeometryError("expected finite coordinates", field="points")
        if len(pts) > 1 and np.allclose(pts[0], pts[-1]):
            pts = pts[:-1]
        keep = np.r_[True, np.any(np.abs(np.diff(pts, axis=0)) > 0, axis=1)]
        pts = pts[keep]
        if len(pts) < 3:
            raise GeometryError(f"expected at least 3 distinct vertices, got {len(pts)}",
                                field="points")
        ring = shapely.LinearRing(pts)
        if not ring.is_simple:
            raise GeometryError("the outline crosses itself (expected a simple polygon)",
                                field="points")
        area = 0.5 * np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1])
        if abs(area) < 1e-12:
            raise GeometryError("the outline has zero area", field="points")
        if area < 0:
            pts = pts[::-1].copy()
        pts.setflags(write=False)
        return cls(pts)

    # -- derived --------------------------------------------------------------------
    @cached_property
    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Edge start points (E, 2) and edge vectors (E, 2)."""
        a = self.outline
        return a, np.roll(a, -1, axis=0) - a

    @cached_property
    def cumulative(self) -> np.ndarray:
        """Outline parameter of each vertex, (V + 1,); the last entry is the perimeter."""
        return np.r_[0.0, np.cumsum(np.linalg.norm(self.edges[1], axis=1))]

    @property
    def perimeter(self) -> float:
        return float(self.cumulative[-1])

    @cached_property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax)."""
        lo, hi = self.outline.min(axis=0), self.outline.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    @cached_property
    def area(self) -> float:
        p = self.outline
        return float(0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))

    # -- queries ----------------------------------------------------------------------
    @cached_property
    def margin(self) -> float:
        """Points closer than this to the outline count as on it, not inside (mm)."""
        xmin, ymin, xmax, ymax = self.bounds
        return 1e-7 * float(np.hypot(xmax - xmin, ymax - ymin))

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether points (..., 2) lie inside, farther than :attr:`margin` from the outline, (...)."""
        a, e = self.edges
        p = np.asarray(points, dtype=float)[..., None, :]
        rel = p - a
        u = np.clip((rel[..., 0] * e[:, 0] + rel[..., 1] * e[:, 1]) / (e[:, 0] ** 2 + e[:, 1] ** 2), 0, 1)
        gap = np.hypot(rel[..., 0] - u * e[:, 0], rel[..., 1] - u * e[:, 1]).min(axis=-1)
        y0, y1 = a[:, 1], a[:, 1] + e[:, 1]
        straddle = (y0 > p[..., 1]) != (y1 > p[..., 1])
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # a near-horizontal edge
            x_at = a[:, 0] + (p[..., 1] - y0) * e[:, 0] / e[:, 1]
        crossings = np.sum(straddle & (x_at > p[..., 0]), axis=-1)
        return ((crossings % 2) == 1) & (gap > self.margin)

    def cast(self, origins: np.ndarray, directions: np.ndarray, *, t_max: float = np.inf,
             tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
        """First hit of rays ``origin + t direction`` (t > tol) with the outline.

        Returns ``t (...)`` (``inf`` where there is none within ``t_max``) and the
        outline parameter of the hit point ``(...)``.
        """
        a, e = self.edges
        t_max = np.asarray(t_max, dtype=float)[..., None]
        o = np.asarray(origins, dtype=float)[..., None, :]
        d = np.asarray(directions, dtype=float)[..., None, :]
        denom = d[..., 0] * e[:, 1] - d[..., 1] * e[:, 0]
        w = a - o
        with np.errstate(all="ignore"):
            t = (w[..., 0] * e[:, 1] - w[..., 1] * e[:, 0]) / denom
            u = (w[..., 0] * d[..., 1] - w[..., 1] * d[..., 0]) / denom
        ok = (np.abs(denom) > 1e-300) & (t > tol) & (t <= t_max) & (u >= -1e-12) & (u <= 1 + 1e-12)
        t = np.where(ok, t, np.inf)
        edge = np.argmin(t, axis=-1)
        t_hit = np.take_along_axis(t, edge[..., None], -1)[..., 0]
        u_hit = np.clip(np.take_along_axis(np.where(ok, u, 0.0), edge[..., None], -1)[..., 0], 0, 1)
        lengths = np.diff(self.cumulative)
        param = (self.cumulative[edge] + u_hit * lengths[edge]) % self.perimeter
        return t_hit, param
