"""The whole reconstruction of one capture: dots, 3D, surfaces, rulings (thesis 5.1.3, 5.1.4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import CurvedFoldError
from . import cloud as cl
from .detect import Blobs, Identified, detect_blobs, identify
from .pattern import DotPattern
from .ruled import EstimatedRulings, estimate_rulings

__all__ = ["CaptureError", "Reconstruction", "reconstruct"]


class CaptureError(CurvedFoldError, ValueError):
    """A capture that cannot be reconstructed (too few dots found, no depth on the sheet)."""


@dataclass(frozen=True, eq=False)
class Reconstruction:
    """Everything recovered from one capture.

    ``dots``: per named dot ``row, col (m,)``, ``pixel (m, 2)``, ``uv (m, 2)`` (sheet mm),
    ``xyz (m, 3)`` (colour camera, mm; NaN where the depth did not reach), ``surface (m,)``.
    """

    blobs: Blobs
    identified: Identified
    cloud: cl.Cloud
    surfaces: list
    surface_cloud: cl.SurfaceCloud
    dots: dict
    rulings: list[EstimatedRulings]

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
                             for k, (s, r) in enumerate(zip(self.surfaces, self.rulings))]}


def reconstruct(rgb: np.ndarray, depth: np.ndarray, rig, model, pattern: DotPattern, *,
                rulings: bool = True, lift_radius: float | None = None, progress=None) -> Reconstruction:
    """Name the dots of ``rgb``, register ``depth``, give the cloud sheet coordinates, lift the
    dots, and (``rulings``) estimate each surface's rulings and polygon model.

    ``model`` gives the crease pattern (its flat mesh is used); ``lift_radius`` (mm) is the
    neighbourhood of a dot's fit, 1.2 pitches by default; ``progress(stage: str)``, when
    given, is told each stage as it starts.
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
    cloud = cl.register(depth, rig, rgb)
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
    dots = {"row": ident.row[named], "col": ident.col[named], "pixel": blobs.xy[named], "uv": uv,
            "xyz": xyz, "surface": surface}
    est = []
    for k, region in enumerate(surfaces):
        part = sc.of(k)
        if rulings:
            stage(f"rulings of surface {k + 1} of {len(surfaces)}")
        est.append(estimate_rulings(region, part.uv, part.points) if rulings and len(part.uv) >= 100 else None)
    return Reconstruction(blobs, ident, cloud, surfaces, sc, dots, est)
