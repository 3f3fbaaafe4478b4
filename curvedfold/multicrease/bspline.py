"""The added crease's B-spline (8.1.2): knot vector, evaluation, least-squares fit of a polyline."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import BSpline

from ..errors import GeometryError


#: Knot vector of an added crease's B-spline (8.1.2): cubic, six control points.
KNOTS = np.array([0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0])


DEGREE = 3


N_CONTROL = 6


T_END = 3.0


def bspline(control: np.ndarray):
    """The scipy BSpline of six 2D control points on :data:`KNOTS`."""
    c = np.asarray(control, dtype=float)
    if c.shape != (N_CONTROL, 2):
        raise GeometryError(f"expected {N_CONTROL} control points [x, y], got an array of shape {c.shape}",
                            field="control_points")
    return BSpline(KNOTS, c, DEGREE)


def fit_bspline(points) -> np.ndarray:
    """Six control points of the B-spline fitting a free-form polyline (8.1.2), (6, 2).

    The polyline is resampled evenly along its length (so a hand-drawn curve
    with few or unevenly spaced points is fitted as drawn), parameterised by
    arc length on [0, 3]; the end control points are the polyline's ends and
    the four inner ones are the least-squares fit.
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise GeometryError(f"expected a list of points [x, y], got an array of shape {p.shape}",
                            field="points")
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    p = p[np.r_[True, seg > 1e-9]]
    if len(p) < 2:
        raise GeometryError(f"expected at least 2 distinct points, got {len(p)}", field="points")
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))]
    u = np.linspace(0.0, s[-1], 64)
    q = np.c_[np.interp(u, s, p[:, 0]), np.interp(u, s, p[:, 1])]
    t = np.clip(T_END * u / s[-1], 0.0, T_END)
    basis = BSpline.design_matrix(t, KNOTS, DEGREE).toarray()  # (64, 6)
    rhs = q - np.outer(basis[:, 0], p[0]) - np.outer(basis[:, -1], p[-1])
    inner, *_ = np.linalg.lstsq(basis[:, 1:-1], rhs, rcond=None)
    return np.vstack([p[0], inner, p[-1]])
