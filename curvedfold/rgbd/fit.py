"""Fitting a FoldModel to a capture (thesis 10.2, "comparison with captured data").

The printed crease is fixed on the sheet, so the fit changes only what folding
changes: the control values that leave the 2D crease alone (mode "2d": alpha and
tau; "curves": k and tau; "rulings": beta_L, beta_R and alpha at the middle) and the
rigid pose of the model in the colour camera (a rotation vector and a
translation). ``scipy.optimize.least_squares`` (trust region, soft-L1 loss, so that
a stray dot or depth pixel cannot pull the fit) minimises

* for each named dot, the distance from the model's point at the dot's sheet
  position to the dot's 3D position (from the depth), over ``sigma_dot``;
* for each of up to ``max_cloud`` cloud points with sheet coordinates, its
  distance along the model's normal to the model's point at its sheet position,
  over ``sigma_depth``;
* the change of the second differences of each field's control values from the
  design's, over ``smooth_deg`` (angles) or ``smooth_curvature`` (1/mm): a prior that
  the fold keeps the design's shape of alpha (and tau) along the crease, as the
  motions of thesis 6.2.3 do (scaled and shifted), unless the data say otherwise; it
  keeps control values the data barely see (near a crease's ends, often outside the
  sheet or hidden) from wandering.

Every evaluation rebuilds the model (a few milliseconds) and carries the sheet
points onto its mesh. The start is the spec's design, posed onto the dots by
Kabsch's least-squares rotation. Sparse, noisy and partial data constrain the few
parameters of the model well where they could not constrain a free surface:
this is what the thesis's chapter 5 lacked.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import GeometryError
from ..fitting import build as _build
from ..fitting import free_fields, kabsch, solve
from ..fitting import split as _split
from ..model import FoldModel
from .camera import rotation_from_vector, rotation_vector
from .locate import on_mesh

__all__ = ["FitResult", "check_fittable", "fit_model", "free_fields", "kabsch"]


def check_fittable(model) -> tuple[str, ...]:
    """The free fields of a model a fit can take; :class:`GeometryError` naming the field
    when it cannot (added creases, a motion frame, a crease mode that moves the printed
    crease). Cheap: call it before any work on a capture."""
    if not isinstance(model, FoldModel) or len(model.creases) != 1:
        raise GeometryError("a fit needs a model with one crease (no added creases)", field="crease")
    crease = model.creases[0]
    if crease.mode == "frames":
        raise GeometryError("fit a design, not a motion frame", field="crease")
    return free_fields(crease)

@dataclass(frozen=True, eq=False)
class FitResult:
    """The fitted model, its pose ``(R, t)`` (model -> colour camera) and residuals (mm)."""

    model: FoldModel
    R: np.ndarray
    t: np.ndarray
    dot_rms: float
    cloud_rms: float
    evaluations: int
    controls: dict
    alpha_se_deg: np.ndarray = field(default_factory=lambda: np.zeros(0))  #: alpha's standard error inside the sheet
    #: |alpha of this fit - alpha of the dots alone| inside the sheet (0 without a cloud)
    alpha_spread_deg: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: the error estimate of alpha inside the sheet: ``alpha_se_deg + 2 alpha_spread_deg``
    alpha_bound_deg: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: per dot given: used by the fit (False: no 3D position, or missed by the fit by far more than the rest)
    dots_used: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    left_out: int = 0  #: dots with a 3D position that the fit left out

    def to_dict(self) -> dict:
        return {"dot_rms_mm": self.dot_rms, "cloud_rms_mm": self.cloud_rms, "evaluations": self.evaluations,
                "dots_left_out": self.left_out,
                "alpha_se_deg": np.asarray(self.alpha_se_deg).round(4).tolist(),
                "alpha_spread_deg": np.asarray(self.alpha_spread_deg).round(4).tolist(),
                "alpha_bound_deg": np.asarray(self.alpha_bound_deg).round(4).tolist(),
                "controls": {k: np.asarray(v).round(8).tolist() for k, v in self.controls.items()},
                "pose": {"rotation": self.R.round(10).tolist(), "translation_mm": self.t.round(6).tolist()}}


def _start(model, crease, fields, sizes, rulings, start, dot_uv, dot_xyz):
    """The design, or the design folded more or less (alpha shifted), whichever
    posed by Kabsch onto the dots lies nearest to them: a fit from far off can settle in a
    local minimum."""
    best = None
    angle = np.concatenate([np.full(s, f.startswith(("alpha", "beta"))) for f, s in zip(fields, sizes)]
                           + ([np.array([True])] if rulings else []))
    for shift in np.radians([0.0, -15.0, -7.5, 7.5, 15.0, 22.5, 30.0]):
        values = start.copy()
        if rulings:
            values[-1] += shift  # alpha at the middle; the ruling angles stay
        else:
            values[angle] += shift
        try:
            mesh = _build(model, crease, fields, _split(values, sizes, rulings)).mesh()
        except (GeometryError, ValueError):
            continue
        x, w, _ = on_mesh(mesh, dot_uv)
        seen = w >= 0
        if seen.sum() < 3:
            continue
        R, t = kabsch(x[seen], dot_xyz[seen])
        cost = np.mean(np.minimum(np.linalg.norm(x[seen] @ R.T + t - dot_xyz[seen], axis=1), 20.0) ** 2)
        if best is None or cost < best[0]:
            best = (cost, np.concatenate([values, rotation_vector(R), t]))
    if best is None:
        raise GeometryError("the design cannot be built for a fit", field="crease")
    return best[1]


def fit_model(model, dot_uv: np.ndarray, dot_xyz: np.ndarray, cloud_uv: np.ndarray | None = None,
              cloud_xyz: np.ndarray | None = None, *, sigma_dot: float = 1.0, sigma_depth: float = 2.0,
              max_cloud: int = 1500, seed: int = 0, max_evaluations: int = 400,
              smooth_deg: float = 1.0, smooth_curvature: float = 5e-4, outlier_mm: float = 4.0,
              bound_spread: float = 2.0) -> FitResult:
    """Fit ``model``'s free control values and pose to dots and cloud points (module docstring).

    ``dot_uv (m, 2)`` sheet positions (mm) and ``dot_xyz (m, 3)`` their 3D positions in the
    colour camera; likewise the cloud points. Raises :class:`GeometryError` for a model
    with added creases, a crease mode that moves the printed crease, or fewer than 3 dots.

    A dot the fit misses by more than ``outlier_mm`` and five robust deviations of the misses
    is left out and the fit repeated from there (``dots_used``). With a cloud, the dots alone
    are fitted once more from the solution; alpha's error estimate (``alpha_bound_deg``) is its
    standard error plus ``bound_spread`` times how far the two fits' alphas differ (the
    factor measured on synthetic captures, docs/rgbd.md: the depth biases both fits alike,
    so the disagreement shows only part of the bias).
    """
    fields = check_fittable(model)
    crease = model.creases[0]
    base = crease.base if crease.mode == "rectified" else crease
    ok = np.all(np.isfinite(dot_xyz), axis=1)
    dot_uv, dot_xyz = np.asarray(dot_uv)[ok], np.asarray(dot_xyz)[ok]
    if len(dot_uv) < 3:
        raise GeometryError(f"a fit needs at least 3 dots with 3D positions, got {len(dot_uv)}", field="dots")
    if cloud_uv is None or len(cloud_uv) == 0:
        cloud_uv, cloud_xyz = np.zeros((0, 2)), np.zeros((0, 3))
    if len(cloud_uv) > max_cloud:
        pick = np.random.default_rng(seed).choice(len(cloud_uv), max_cloud, replace=False)
        cloud_uv, cloud_xyz = cloud_uv[pick], cloud_xyz[pick]
    x_ctrl = [np.asarray(base.controls[f], dtype=float) for f in fields]
    sizes = [len(c) for c in x_ctrl]
    rulings = base.mode == "rulings"
    start = np.concatenate(x_ctrl + ([np.atleast_1d(float(base.alpha_mid))] if rulings else []))

    n_ctrl = len(start)
    p0 = _start(model, crease, fields, sizes, rulings, start, dot_uv, dot_xyz)
    # scales: angles in radians, torsion and curvature in 1/mm
    scale = np.concatenate([np.full(s, 0.05 if f.startswith(("alpha", "beta")) else 5e-4)
                            for f, s in zip(fields, sizes)] + ([np.array([0.05])] if rulings else []) +
                           [np.full(3, 0.05), np.full(3, 5.0)])
    evaluations = 0
    smooth = [np.radians(smooth_deg) if f.startswith(("alpha", "beta")) else smooth_curvature for f in fields]
    n_smooth = sum(max(s - 2, 0) for s in sizes)

    def unpack(p):
        return _split(p[:n_ctrl], sizes, rulings), rotation_from_vector(p[n_ctrl:n_ctrl + 3]), p[n_ctrl + 3:]

    def make_residuals(uv, xyz, cloud_uv, cloud_xyz):
        wrong = np.full(len(uv) * 3 + len(cloud_uv) + n_smooth, 50.0)

        def residuals(p):
            nonlocal evaluations
            evaluations += 1
            values, R, t = unpack(p)
            try:
                m = _build(model, crease, fields, values)
                mesh = m.mesh()
            except (GeometryError, ValueError):
                return wrong
            x, w, _ = on_mesh(mesh, uv)
            r_dot = np.where((w >= 0)[:, None], (x @ R.T + t - xyz) / sigma_dot, 50.0).ravel()
            xc, wc, nc = on_mesh(mesh, cloud_uv)
            r_cloud = np.einsum("ij,ij->i", xc @ R.T + t - cloud_xyz, nc @ R.T) / sigma_depth
            r_cloud = np.where(wc >= 0, r_cloud, 50.0)
            # the design's shape: second differences of each field's control values as the design's
            r_smooth = [(np.diff(v, 2) - np.diff(v0, 2)) / sig
                        for v, v0, sig in zip(values, x_ctrl, smooth) if len(v) > 2]
            return np.concatenate([r_dot, r_cloud, *r_smooth])

        return residuals

    sol = solve(make_residuals(dot_uv, dot_xyz, cloud_uv, cloud_xyz), p0, scale,
                max_evaluations=max_evaluations, f_scale=2.0)
    # dots the fitted model misses by far more than the rest (a dot lifted from a wrong depth,
    # moved with its neighbours so that their distances did not show it): out, and refitted
    miss = np.linalg.norm(sol.fun[:len(dot_uv) * 3].reshape(-1, 3) * sigma_dot, axis=1)
    outlier = miss > max(outlier_mm, 5 * 1.4826 * float(np.median(miss)))
    keep = ~outlier
    if outlier.any() and keep.sum() >= 3:
        sol = solve(make_residuals(dot_uv[keep], dot_xyz[keep], cloud_uv, cloud_xyz), sol.x, scale,
                    max_evaluations=max_evaluations, f_scale=2.0)
    values, R, t = unpack(sol.x)
    fitted = _build(model, crease, fields, values)
    r = sol.fun
    nd, nc = int(keep.sum()) * 3, len(cloud_uv)
    dot_rms = float(np.sqrt(np.mean((r[:nd].reshape(-1, 3) * sigma_dot) ** 2) * 3)) if nd else float("nan")
    cloud_rms = float(np.sqrt(np.mean((r[nd:nd + nc] * sigma_depth) ** 2))) if nc else float("nan")
    controls = dict(zip(fields, values[:len(fields)]))
    if rulings:
        controls["alpha_mid"] = float(values[-1][0])
    alpha_se = _alpha_errors(model, crease, fields, sizes, rulings, sol, n_ctrl, fitted)
    inside = model.paper.contains(fitted.creases[0].X2d)
    spread = np.zeros(int(inside.sum()))
    if nc:
        # the dots alone, from this fit: where they pull alpha elsewhere than dots and depth
        # together, the two disagree by more than their noise (a bias of the depth at a steep
        # view, of the sheet coordinates at an edge) that no standard error sees
        alone = solve(make_residuals(dot_uv[keep], dot_xyz[keep], np.zeros((0, 2)), np.zeros((0, 3))), sol.x,
                      scale, max_evaluations=max_evaluations // 2, f_scale=2.0)
        try:
            a_dots = _build(model, crease, fields, unpack(alone.x)[0]).creases[0].params["alpha"]
            spread = np.degrees(np.abs(fitted.creases[0].params["alpha"] - a_dots))[inside]
        except (GeometryError, ValueError):
            spread = np.full(int(inside.sum()), np.inf)
    dots_used = np.zeros(len(ok), dtype=bool)
    dots_used[np.flatnonzero(ok)[keep]] = True
    return FitResult(fitted, R, t, dot_rms, cloud_rms, evaluations, controls, alpha_se, spread,
                     alpha_se + bound_spread * spread, dots_used, int(outlier.sum()))


def _alpha_errors(model, crease, fields, sizes, rulings, sol, n_ctrl, fitted) -> np.ndarray:
    """Standard error (deg) of the fitted alpha at each crease vertex inside the sheet: the
    Gauss-Newton covariance of the control values (from the Jacobian at the solution, scaled
    by the reduced chi-square when that exceeds 1) carried to alpha along the crease by its
    derivative (finite differences)."""
    J = np.asarray(sol.jac, dtype=float)
    m, n = J.shape
    chi2 = float(np.sum(sol.fun ** 2)) / max(m - n, 1)
    cov = (np.linalg.pinv(J.T @ J) * max(chi2, 1.0))[:n_ctrl, :n_ctrl]
    base = fitted.creases[0].params["alpha"]
    x = sol.x[:n_ctrl]
    step = np.where(np.concatenate([np.full(s, f.startswith(("alpha", "beta"))) for f, s in zip(fields, sizes)]
                                   + ([np.array([True])] if rulings else [])), 1e-4, 1e-7)
    D = np.zeros((len(base), n_ctrl))
    for i in range(n_ctrl):
        xi = x.copy()
        xi[i] += step[i]
        try:
            alpha = _build(model, crease, fields, _split(xi, sizes, rulings)).creases[0].params["alpha"]
        except (GeometryError, ValueError):
            return np.full(len(base), np.inf)
        D[:, i] = (alpha - base) / step[i]
    se = np.sqrt(np.clip(np.einsum("ij,jk,ik->i", D, cov, D), 0, None))
    inside = model.paper.contains(fitted.creases[0].X2d)
    return np.degrees(se[inside])
