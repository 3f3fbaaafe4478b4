"""Pinhole cameras with lens distortion, and the colour + depth rig (thesis 5.1.1, 5.1.2).

Coordinates: a camera looks along +z, x right, y down (OpenCV's convention);
pixel centres at integer coordinates. Distortion is OpenCV's five-coefficient
model ``(k1, k2, p1, p2, k3)``. A pose ``(R, t)`` maps world points into the
camera, ``X_cam = R X_world + t``. The rig's ``R, t`` map depth-camera points into
the colour camera, ``X_colour = R X_depth + t`` (mm).

The defaults follow Table 5-1 (DepthSense 325): depth 320 x 240 with a 74 x 57.9
degree field of view, colour 1280 x 720 (the colour field of view, 63.2 degrees
across, is the maker's figure; the thesis does not give it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..geometry import rotation_from_vector

__all__ = ["Camera", "Rig", "look_at", "rotation_from_vector", "rotation_vector"]


@dataclass(frozen=True, eq=False)
class Camera:
    """Image size (pixels), focal lengths and principal point (pixels), distortion."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    distortion: np.ndarray = field(default_factory=lambda: np.zeros(5))

    def __post_init__(self) -> None:
        d = np.zeros(5)
        given = np.asarray(self.distortion, dtype=float).ravel()
        d[:given.size] = given[:5]
        d.setflags(write=False)
        object.__setattr__(self, "distortion", d)

    @classmethod
    def from_fov(cls, width: int, height: int, fov_x_deg: float, fov_y_deg: float | None = None,
                 *, distortion=(0.0, 0.0, 0.0, 0.0, 0.0)) -> "Camera":
        """Focal lengths from the field of view (square pixels when ``fov_y_deg`` is None)."""
        fx = (width / 2) / math.tan(math.radians(fov_x_deg) / 2)
        fy = fx if fov_y_deg is None else (height / 2) / math.tan(math.radians(fov_y_deg) / 2)
        return cls(width, height, fx, fy, (width - 1) / 2, (height - 1) / 2, np.asarray(distortion))

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def project(self, points: np.ndarray, *, distort: bool = True) -> np.ndarray:
        """Pixels ``(..., 2)`` of camera-frame points ``(..., 3)`` (mm)."""
        p = np.asarray(points, dtype=float)
        x, y = p[..., 0] / p[..., 2], p[..., 1] / p[..., 2]
        if distort:
            x, y = self._distort(x, y)
        return np.stack([self.fx * x + self.cx, self.fy * y + self.cy], axis=-1)

    def _distort(self, x, y):
        k1, k2, p1, p2, k3 = self.distortion
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        return (x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)

    def rays(self, pixels: np.ndarray) -> np.ndarray:
        """Undistorted normalised rays ``(..., 3)`` (z = 1) through pixels ``(..., 2)``.

        The distortion is inverted by fixed-point iteration (as OpenCV's
        ``undistortPoints``), to 1e-12 in normalised coordinates.
        """
        px = np.asarray(pixels, dtype=float)
        xd = (px[..., 0] - self.cx) / self.fx
        yd = (px[..., 1] - self.cy) / self.fy
        x, y = xd.copy(), yd.copy()
        if np.any(self.distortion):
            k1, k2, p1, p2, k3 = self.distortion
            for _ in range(50):
                r2 = x * x + y * y
                radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
                dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
                dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
                xn, yn = (xd - dx) / radial, (yd - dy) / radial
                step = max(float(np.max(np.abs(xn - x), initial=0.0)), float(np.max(np.abs(yn - y), initial=0.0)))
                x, y = xn, yn
                if step < 1e-12:
                    break
        return np.stack([x, y, np.ones_like(x)], axis=-1)

    def to_dict(self) -> dict:
        return {"width": self.width, "height": self.height, "fx": self.fx, "fy": self.fy,
                "cx": self.cx, "cy": self.cy, "distortion": [float(v) for v in self.distortion]}


@dataclass(frozen=True, eq=False)
class Rig:
    """A colour camera and a depth camera with ``X_colour = R X_depth + t`` (mm)."""

    colour: Camera
    depth: Camera
    R: np.ndarray
    t: np.ndarray

    def __post_init__(self) -> None:
        for name in ("R", "t"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @classmethod
    def default(cls) -> "Rig":
        """Table 5-1's device, with a small lens distortion and a 25 mm baseline."""
        colour = Camera.from_fov(1280, 720, 63.2, distortion=(0.06, -0.12, 0.0005, -0.0004, 0.0))
        depth = Camera.from_fov(320, 240, 74.0, 57.9, distortion=(-0.08, 0.05, 0.0, 0.0, 0.0))
        return cls(colour, depth, rotation_from_vector(np.radians([0.4, -0.6, 0.3])),
                   np.array([25.0, 0.8, -1.5]))

    def to_dict(self) -> dict:
        return {"colour": self.colour.to_dict(), "depth": self.depth.to_dict(),
                "depth_to_colour": {"rotation": self.R.tolist(), "translation_mm": self.t.tolist()}}


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """Rotation vector (radians) of a rotation matrix: the inverse of :func:`rotation_from_vector`
    (for angles below pi)."""
    angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))
    if angle < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w * angle / (2 * np.sin(angle))


def look_at(eye, target, up) -> tuple[np.ndarray, np.ndarray]:
    """The pose ``(R, t)`` of a camera at ``eye`` looking at ``target``, image up towards ``up``."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(-up, z)
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z])
    return R, -R @ eye
