"""How far a reconstruction can be trusted: per-stage quality figures with thresholds.

Each stage says what it measured, so that a poor capture is said rather than silently
turned into a poor model:

=====================  ==================================================================
named_fraction         named dots over the blobs that look like dots of the sheet (a blob
                       within 1.5 local pitches of a named dot); steep views, dim or blurred
                       images and unseen sheet shapes leave dots unnamed
spacing_ratio          median 3D distance of grid-neighbour dots on one surface over their
                       printed distance: the sheet is isometric to its print, so this is 1
                       up to noise, and a wrong depth unit shows as its factor (5 for TUM's
                       0.2 mm read as mm)
dot_residual_mm        RMS of the neighbour distances' misfit |3D - printed| (outliers
                       aside); a dot whose misfit (the median over its neighbour distances,
                       or its distance from the midpoint of its two neighbours along a grid
                       row or column, the smaller of the two lines, whichever is larger)
                       exceeds ``outlier_mm`` (or five robust deviations) is an *outlier*:
                       flagged in dots.json, left out of the fit
outlier_fraction       the outliers' share of the dots in 3D
reprojection_px        median distance from a dot's 3D position, projected into the colour
                       camera, to where the dot was found (registration and calibration)
=====================  ==================================================================

The fit adds its own (:func:`fit_quality`): the dots' and the cloud's RMS residuals,
the standard errors of the fitted alpha (from the Jacobian), how far a fit of the dots
alone puts alpha from the fit of dots and depth (a bias the standard error cannot see),
the error estimate of alpha from the two (standard error + 2 x spread, validated in
docs/rgbd.md), the dots the fit left out, and the share of the dots the fitted model says
the camera sees that were named.

Thresholds are a :class:`Thresholds` (defaults measured on the synthetic captures of
``benchmarks/rgbd_accuracy.py``: good captures pass with margin, the degraded rows
there do not); :func:`problems` lists the figures outside them, as sentences.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["Thresholds", "dot_checks", "fit_quality", "named_fraction", "problems"]


@dataclass(frozen=True)
class Thresholds:
    """Limits of the quality figures (lengths mm, angles degrees, fractions 0-1)."""

    min_named_fraction: float = 0.92
    max_spacing_error: float = 0.06        #: |spacing_ratio - 1|
    max_dot_residual_mm: float = 1.5
    outlier_mm: float = 4.0
    max_outlier_fraction: float = 0.05
    max_reprojection_px: float = 2.0
    max_fit_dot_rms_mm: float = 2.0
    max_fit_cloud_rms_mm: float = 3.5
    max_alpha_bound_deg: float = 1.5      #: alpha's error estimate (standard error + 2 x dots-alone spread)
    min_seen_named_fraction: float = 0.9   #: named over the dots the fitted model says are seen


def named_fraction(xy: np.ndarray, named: np.ndarray) -> tuple[float, int]:
    """Share of the dot-like blobs near the named ones that are named, and how many such
    blobs there are. ``xy (n, 2)`` blob centres, ``named (n,)`` bool."""
    if named.sum() < 2:
        return 0.0, int(len(xy))
    tree = cKDTree(xy[named])
    pitch = tree.query(xy[named], k=2)[0][:, 1]
    d, j = tree.query(xy)
    near = d <= 1.5 * pitch[j]
    return float(named[near].sum() / max(int(near.sum()), 1)), int(near.sum())


_STEPS = ((0, 1), (1, 0))


def dot_checks(row, col, surface, xyz, pitch: float, *, outlier_mm: float = 4.0) -> dict:
    """The spacing ratio, dot residual and outliers of named dots (module docstring).

    ``row, col, surface (m,)``, ``xyz (m, 3)`` (NaN where not lifted), ``pitch`` the printed
    spacing (mm). Returns ``spacing_ratio``, ``dot_residual_mm``, per dot ``misfit_mm (m,)``
    (median over its neighbours, NaN without one) and ``outlier (m,)``."""
    m = len(row)
    index = {(int(r), int(c)): i for i, (r, c) in enumerate(zip(row, col))}
    a, b = [], []
    for i, (r, c) in enumerate(zip(row, col)):
        for dr, dc in _STEPS:
            j = index.get((int(r) + dr, int(c) + dc))
            if j is not None and surface[i] == surface[j] and surface[i] >= 0:
                a.append(i)
                b.append(j)
    a, b = np.array(a, dtype=np.int64), np.array(b, dtype=np.int64)
    d3 = np.linalg.norm(xyz[a] - xyz[b], axis=1) if len(a) else np.zeros(0)
    ok = np.isfinite(d3)
    a, b, d3 = a[ok], b[ok], d3[ok]
    misfit = np.full(m, np.nan)
    outlier = np.zeros(m, dtype=bool)
    if not len(d3):
        return {"spacing_ratio": float("nan"), "dot_residual_mm": float("nan"), "misfit_mm": misfit,
                "outlier": outlier, "pairs": 0}
    ratio = float(np.median(d3) / pitch)
    err = np.abs(d3 - pitch * ratio)  # misfit after the overall scale (said by the ratio)
    per = [[] for _ in range(m)]
    for i, j, e in zip(a, b, err):
        per[i].append(e)
        per[j].append(e)
    misfit = np.array([np.median(p) if p else np.nan for p in per])
    # off the sheet (along its normal) shows little in the distances: the distance from a dot
    # to the midpoint of its two neighbours on a grid line, the smaller over its row and column
    # (a neighbour of a bad dot has one good line), is the sheet's bending, well under a mm
    mid = np.full(m, np.inf)
    for dr, dc in _STEPS:
        for i, (r, c) in enumerate(zip(row, col)):
            j, k = index.get((int(r) - dr, int(c) - dc)), index.get((int(r) + dr, int(c) + dc))
            if j is None or k is None or not surface[i] == surface[j] == surface[k]:
                continue
            e = float(np.linalg.norm(xyz[i] - (xyz[j] + xyz[k]) / 2))
            if np.isfinite(e):
                mid[i] = min(mid[i], e)
    misfit = np.where(np.isfinite(mid), np.fmax(misfit, mid), misfit)
    sigma = 1.4826 * float(np.nanmedian(misfit)) + 1e-9
    outlier = np.isfinite(misfit) & (misfit > max(outlier_mm, 5 * sigma))
    good = ~(outlier[a] | outlier[b])
    residual = float(np.sqrt(np.mean(err[good] ** 2))) if good.any() else float("nan")
    return {"spacing_ratio": ratio, "dot_residual_mm": residual, "misfit_mm": misfit, "outlier": outlier,
            "pairs": int(len(d3))}


def fit_quality(fit, rig, pattern, dots_uv, named_rc, *, max_incidence_deg: float = 72.0) -> dict:
    """The fit's figures: RMS residuals, alpha's standard error, its spread against the dots
    alone and the error estimate from both (deg, the largest along the crease inside the
    sheet), the dots the fit left out (``fit_outliers``), and
    the share of the pattern dots the fitted model shows the colour camera (front side, in
    the frame, at most ``max_incidence_deg`` from face-on, not hidden) that were named."""
    from .locate import on_mesh
    from .render import nearest_hit

    mesh = fit.model.mesh()
    pos = pattern.positions.reshape(-1, 2)
    x, w, normal = on_mesh(mesh, pos)
    on = w >= 0
    xc = x @ fit.R.T + fit.t
    nc = normal @ fit.R.T
    front = on & (xc[:, 2] > 1e-6)
    pix = rig.colour.project(np.where(front[:, None], xc, 1.0))
    cam = rig.colour
    margin = 2 * pattern.pitch * cam.fx / max(float(np.nanmedian(np.where(front, xc[:, 2], np.nan))), 1e-6)
    seen = front & (pix[:, 0] >= margin) & (pix[:, 0] <= cam.width - 1 - margin) & (pix[:, 1] >= margin) \
        & (pix[:, 1] <= cam.height - 1 - margin)
    view = -xc / np.maximum(np.linalg.norm(xc, axis=1, keepdims=True), 1e-300)
    cos = np.einsum("ij,ij->i", nc, view)
    seen &= np.abs(cos) >= np.cos(np.radians(max_incidence_deg))
    # the printed side faces the camera (the normal's sign follows the fitted pose)
    printed = cos > 0 if np.sum(cos[seen] > 0) >= np.sum(cos[seen] < 0) else cos < 0
    seen &= printed
    if seen.any():
        tris = (mesh.vertices_3d @ fit.R.T + fit.t)[mesh.triangles]
        rays = xc[seen] / xc[seen, 2:3]
        first = nearest_hit(tris, rays)
        seen[np.flatnonzero(seen)[first < xc[seen, 2] - 0.5]] = False
    cols = pattern.shape[1]
    named = np.zeros(len(pos), dtype=bool)
    named[np.asarray(named_rc[0]) * cols + np.asarray(named_rc[1])] = True
    n_seen = int(seen.sum())
    def top(a):
        return float(np.nanmax(a)) if len(a) else float("nan")

    return {"dot_rms_mm": fit.dot_rms, "cloud_rms_mm": fit.cloud_rms,
            "alpha_se_deg": top(fit.alpha_se_deg), "alpha_spread_deg": top(fit.alpha_spread_deg),
            "alpha_bound_deg": top(fit.alpha_bound_deg),
            "fit_outliers": int(fit.left_out),
            "seen_dots": n_seen,
            "seen_named_fraction": float((named & seen).sum() / n_seen) if n_seen else float("nan")}


def problems(figures: dict, t: Thresholds = Thresholds()) -> list[str]:
    """The figures outside their thresholds, each as a sentence (empty when all pass)."""
    out = []

    def has(key):
        v = figures.get(key)
        return v is not None and np.isfinite(v)

    if has("named_fraction") and figures["named_fraction"] < t.min_named_fraction:
        out.append(f"only {100 * figures['named_fraction']:.1f} % of the {figures.get('dot_like_blobs', '?')} "
                   f"dot-like blobs were named (threshold {100 * t.min_named_fraction:.0f} %): a steep view, "
                   "a dim or blurred image, or a pattern file that is not the printed one")
    if has("spacing_ratio") and abs(figures["spacing_ratio"] - 1) > t.max_spacing_error:
        out.append(f"the dots' 3D spacing is {figures['spacing_ratio']:.3f} x the printed pitch (threshold "
                   f"+-{100 * t.max_spacing_error:.0f} %): a wrong depth unit (--depth-scale) or camera file")
    if has("dot_residual_mm") and figures["dot_residual_mm"] > t.max_dot_residual_mm:
        out.append(f"the dots' neighbour distances misfit the print by {figures['dot_residual_mm']:.2f} mm RMS "
                   f"(threshold {t.max_dot_residual_mm} mm): noisy depth or a poor calibration")
    if has("outlier_fraction") and figures["outlier_fraction"] > t.max_outlier_fraction:
        out.append(f"{100 * figures['outlier_fraction']:.1f} % of the dots are outliers (threshold "
                   f"{100 * t.max_outlier_fraction:.0f} %)")
    if has("reprojection_px") and figures["reprojection_px"] > t.max_reprojection_px:
        out.append(f"the dots' 3D positions reproject {figures['reprojection_px']:.2f} px from where they were "
                   f"found (threshold {t.max_reprojection_px} px): the camera file does not fit this capture")
    if has("dot_rms_mm") and figures["dot_rms_mm"] > t.max_fit_dot_rms_mm:
        out.append(f"the fitted model misses the dots by {figures['dot_rms_mm']:.2f} mm RMS (threshold "
                   f"{t.max_fit_dot_rms_mm} mm)")
    if has("cloud_rms_mm") and figures["cloud_rms_mm"] > t.max_fit_cloud_rms_mm:
        out.append(f"the fitted model misses the depth by {figures['cloud_rms_mm']:.2f} mm RMS (threshold "
                   f"{t.max_fit_cloud_rms_mm} mm)")
    if has("alpha_bound_deg") and figures["alpha_bound_deg"] > t.max_alpha_bound_deg:
        out.append(f"the fitted alpha may be off by up to {figures['alpha_bound_deg']:.2f} deg (standard error "
                   f"{figures.get('alpha_se_deg', float('nan')):.2f} + 2 x {figures.get('alpha_spread_deg', float('nan')):.2f}"
                   f" between the fit and the dots alone; threshold {t.max_alpha_bound_deg} deg)")
    if has("seen_named_fraction") and figures["seen_named_fraction"] < t.min_seen_named_fraction:
        out.append(f"of the {figures['seen_dots']} dots the fitted model shows the camera, only "
                   f"{100 * figures['seen_named_fraction']:.1f} % were named (threshold "
                   f"{100 * t.min_seen_named_fraction:.0f} %)")
    return out
