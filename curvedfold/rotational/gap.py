"""The gap between neighbouring segments (9.2.2): nearest-edge distances of points resampled along a polyline."""

from __future__ import annotations

import numpy as np


def gap_between(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance of each point (..., m, 3) to the nearest edge of a polyline (..., k, 3), (..., m)."""
    a, b = polyline[..., :-1, :], polyline[..., 1:, :]
    e = b - a
    ee = np.maximum((e * e).sum(-1), 1e-300)[..., None, :]
    rel = points[..., :, None, :] - a[..., None, :, :]                 # (..., m, k-1, 3)
    lam = np.clip((rel * e[..., None, :, :]).sum(-1) / ee, 0.0, 1.0)
    d = rel - lam[..., None] * e[..., None, :, :]
    return np.sqrt((d * d).sum(-1)).min(axis=-1)


def resample(polyline: np.ndarray, count: int) -> np.ndarray:
    """``count`` points at equal arc-length intervals along a polyline."""
    seg = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    u = np.linspace(0.0, s[-1], count)
    return np.stack([np.interp(u, s, polyline[:, j]) for j in range(polyline.shape[1])], -1)
