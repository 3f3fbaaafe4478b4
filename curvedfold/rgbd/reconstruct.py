"""The whole reconstruction of one capture: dots, 3D, surfaces, rulings (thesis 5.1.3, 5.1.4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import CurvedFoldError
from . import cloud as cl
from .detect import Blobs, Identified, detect_blobs, identify
from .camera import Rig
from .pattern import DotPattern
from .quality import Thresholds, dot_checks, named_fraction, problems
from .ruled import EstimatedRulings, estimate_rulings

__all__ = ["CaptureError", "Reconstruction", "reconstruct"]


class CaptureError(CurvedFoldError, ValueError):
    """A capture that cannot be reconstructed (too few dots found, no depth on the sheet)."""


@dataclass(frozen=True, eq=False)
class Reconstruction:
    """Everything recovered from one capture.

    ``dots``: per named dot ``row, col (m,)``, ``pixel (m, 2)``, ``uv (m, 2)`` (sheet mm),
    ``xyz (m, 3)`` (colour camera, mm; NaN where the depth did not reach), ``surface (m,)``,
    ``misfit_mm (m,)`` (its neighbour distances against the print) and ``outlier (m,)``
    (left out of a fit). ``quality``: the figures of :mod:`curvedfold.rgbd.quality`.
    """

    blobs: Blobs
    identified: Identified
    cloud: cl.Cloud
    surfaces: list
    surface_cloud: cl.SurfaceCloud
    dots: dict
    rulings: list[EstimatedRulings]
    quality: dict

    def summary(self) -> dict:
        d = self.dots
        return {"blobs": len(self.blobs), "named": int(len(d["row"])),
                "named_from_windows": int(self.identified.seeded.sum()),
                "lifted": int(np.isfinite(d["xyz"][:, 0]).sum()),
                "cloud_points": int(len(self.cloud.points)),
                "surfaces": [{"area_mm2": round(float(s.area), 3),
                              "points": int((self.surface_cloud.surface == k).sum()),
                              "dots": int((d["surface"] == k).sum()),
                              "rulings": int(len(r.segments)) if r is not None else None,
                              "faces": int(len(r.faces)) if r is not None else None}
                             for k, (s, r) in enumerate(zip(self.surfaces, self.rulings))],
                "quality": {k: (round(float(v), 6) if isinstance(v, float) else v) for k, v in self.quality.items()}}

    def problems(self, thresholds: Thresholds = Thresholds()) -> list[str]:
        """The quality figures outside ``thresholds``, as sentences."""
        return problems(self.quality, thresholds)

    def fit_dots(self) -> tuple[np.ndarray, np.ndarray]:
        """Sheet positions and 3D positions of the dots a fit should use (no outliers)."""
        keep = ~self.dots["outlier"]
        return self.dots["uv"][keep], self.dots["xyz"][keep]


def reconstruct(rgb: np.ndarray, depth: np.ndarray, rig, model, pattern: DotPattern, *,
                rulings: bool = True, lift_radius: float | None = None, progress=None,
                depth_scale: float = 1.0, depth_frame: str = "depth",
                thresholds: Thresholds = Thresholds()) -> Reconstruction:
    """Name the dots of ``rgb``, register ``depth``, give the cloud sheet coordinates, lift the
    dots, check them, and (``rulings``) estimate each surface's rulings and polygon model.

    ``depth`` holds ``depth_scale`` mm per unit (0 missing), along the depth camera's axis
    (``depth_frame`` "depth") or already aligned to the colour image ("colour": the colour
    camera's pixels and axis). ``model`` gives the crease pattern (its flat mesh is used);
    ``lift_radius`` (mm) is the neighbourhood of a dot's fit, 1.2 pitches by default;
    ``progress(stage: str)``, when given, is told each stage as it starts. Raises
    :class:`CaptureError` when too few dots are found, the depth is empty, or the dots' 3D
    spacing is so far from the print (a factor over 1.5) that the depth unit must be wrong.
    """
    import shapely

    def stage(name):
        if progress is not None:
            progress(name)

    stage("dots")
    blobs = detect_blobs(rgb)
    ident = identify(blobs, pattern)
    named = ident.named
    if len(named) < 3:
        raise CaptureError(f"found {len(named)} dot(s) of the pattern in the colour image "
                           f"({len(blobs)} blobs); at least 3 are needed")
    stage("point cloud")
    if depth_frame == "colour":
        rig = Rig(rig.colour, rig.colour, np.eye(3), np.zeros(3))
    elif depth_frame != "depth":
        raise ValueError(f"depth_frame: expected 'depth' or 'colour', got {depth_frame!r}")
    cloud = cl.register(np.asarray(depth, dtype=float) * depth_scale, rig, rgb)
    if len(cloud.points) == 0:
        raise CaptureError("the depth image has no valid pixel")
    surfaces = cl.regions(model.mesh())
    grid = ident.grid(pattern.shape)
    sheet_of_blob = np.full((len(blobs), 2), np.nan)
    sheet_of_blob[named] = pattern.positions[ident.row[named], ident.col[named]]
    tris, tri_surface = cl.dot_triangles(grid, blobs.xy, pattern.positions, surfaces)
    sc = cl.sheet_coordinates(cloud, tris, tri_surface, blobs.xy, sheet_of_blob)
    uv = sheet_of_blob[named]
    surface = np.full(len(named), -1, dtype=np.int64)
    for k, region in enumerate(surfaces):
        inside = shapely.contains_xy(region, uv[:, 0], uv[:, 1])
        surface[inside & (surface < 0)] = k
    radius = 1.2 * pattern.pitch if lift_radius is None else lift_radius
    xyz, _ = cl.lift_dots(sc, uv, surface, radius=radius)
    row, col = ident.row[named], ident.col[named]
    checks = dot_checks(row, col, surface, xyz, pattern.pitch, outlier_mm=thresholds.outlier_mm)
    ratio = checks["spacing_ratio"]
    if np.isfinite(ratio) and not 1 / 1.5 <= ratio <= 1.5:
        raise CaptureError(f"the dots' 3D spacing is {ratio:.2f} x the printed pitch: the depth unit is "
                           f"wrong (depth scale {depth_scale:g} mm per unit; about {depth_scale / ratio:.3g} "
                           "would fit; TUM's is 0.2) or the camera file is not this camera's")
    lifted = np.isfinite(xyz[:, 0])
    fraction, near = named_fraction(blobs.xy, ident.row >= 0)
    reproj = np.linalg.norm(rig.colour.project(xyz[lifted]) - blobs.xy[named][lifted], axis=1)
    quality = {"named_fraction": fraction, "dot_like_blobs": near, "spacing_ratio": ratio,
               "dot_residual_mm": checks["dot_residual_mm"], "outliers": int(checks["outlier"].sum()),
               "outlier_fraction": float(checks["outlier"].sum() / max(int(lifted.sum()), 1)),
               "reprojection_px": float(np.median(reproj)) if len(reproj) else float("nan")}
    dots = {"row": row, "col": col, "pixel": blobs.xy[named], "uv": uv, "xyz": xyz, "surface": surface,
            "misfit_mm": checks["misfit_mm"], "outlier": checks["outlier"]}
    est = []
    for k, region in enumerate(surfaces):
        part = sc.of(k)
        if rulings:
            stage(f"rulings of surface {k + 1} of {len(surfaces)}")
        est.append(estimate_rulings(region, part.uv, part.points) if rulings and len(part.uv) >= 100 else None)
    quality["rulings"] = int(sum(len(r.segments) for r in est if r is not None))
    return Reconstruction(blobs, ident, cloud, surfaces, sc, dots, est, quality)
