"""Derivatives of samples at unequal parameters by local polynomial fits (step 3 of :mod:`curvedfold.multicrease`)."""

from __future__ import annotations

import math

import numpy as np


def _local_derivatives(t: np.ndarray, x: np.ndarray, order: int = 3, width: int = 5,
                       group: np.ndarray | None = None) -> list[np.ndarray]:
    """Derivatives 1..order of samples ``x (m, d)`` at their own parameters ``t (m,)``.

    A polynomial of degree ``width - 1`` through ``width`` neighbouring samples
    (shifted inwards at the ends), differentiated at the sample; batched.
    With ``group (m,)`` (sorted labels) a stencil never mixes groups: the
    B-spline's third derivative jumps at its knots, and a stencil across a
    knot would smear that jump into its neighbours.
    """
    m = len(t)
    if group is None:
        group = np.zeros(m, dtype=np.int64)
    bounds = np.flatnonzero(np.r_[True, group[1:] != group[:-1], True])
    lo = np.repeat(bounds[:-1], np.diff(bounds))
    hi = np.repeat(bounds[1:], np.diff(bounds))          # group of sample j is [lo_j, hi_j)
    few = hi - lo < min(width, m)                         # too small a group: use its neighbours
    lo, hi = np.where(few, 0, lo), np.where(few, m, hi)
    w = np.minimum(width, hi - lo)                        # (m,)
    wmax = int(w.max())
    start = np.clip(np.arange(m) - w // 2, lo, hi - w)
    k = np.arange(wmax)
    idx = np.minimum(start[:, None] + k, hi[:, None] - 1)   # padded by repeats beyond w
    real = k[None, :] < w[:, None]
    dt = t[idx] - t[:, None]
    scale = np.maximum(np.abs(np.where(real, dt, 0.0)).max(axis=1), 1e-300)[:, None]
    # padded rows and columns become the identity, so every system keeps its own degree
    v = np.where(real[:, :, None] & real[:, None, :], (dt / scale)[:, :, None] ** k, 0.0)
    v = v + (~real)[:, :, None] * np.eye(wmax)[None]
    rhs = np.where(real[:, :, None], x[idx], 0.0)
    coef = np.linalg.solve(v, rhs)                        # (m, wmax, d)
    out = []
    for j in range(1, order + 1):
        cj = coef[:, j, :] if j < wmax else np.zeros_like(x)
        cj = np.where((j < w)[:, None], cj, 0.0)
        out.append(math.factorial(j) * cj / scale ** j)
    return out


def _poly_at(t: np.ndarray, x: np.ndarray, at: float, order: int) -> list[np.ndarray]:
    """Value and derivatives 1..order at ``at`` of the polynomial through samples ``x (w, d)``."""
    dt = t - at
    scale = max(float(np.abs(dt).max()), 1e-300)
    v = (dt / scale)[:, None] ** np.arange(len(t))
    coef = np.linalg.solve(v, x)
    return [math.factorial(j) * coef[j] / scale ** j if j < len(t) else np.zeros(x.shape[1])
            for j in range(order + 1)]
