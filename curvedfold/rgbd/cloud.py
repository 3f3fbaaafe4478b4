"""From a depth image and named dots to 3D: the point cloud of each surface (thesis 5.1.4).

1. Registration: every depth pixel is back-projected through the depth camera
   (undistorted), moved into the colour camera by the rig and projected into the
   colour image, where it takes its colour: the coloured point cloud.
2. Sheet coordinates: the named dots are the corners of a triangulation of the
   pattern (two triangles per grid cell); a triangle is kept when its three dots
   lie in one developable surface of the crease pattern, the triangle does not
   cross a crease, and it keeps its orientation in the image (a fold seen from
   behind flips it). A cloud point whose colour pixel falls in a kept triangle gets
   its sheet position by the barycentric coordinates there, and the triangle's
   surface (figure 5-8).
3. Dots in 3D: each dot's 3D position is a quadratic fit, in sheet coordinates,
   of its surface's cloud points within ``radius`` mm of it, evaluated at the dot
   (robust: points farther than three times the residual's median deviation are
   dropped and the fit repeated). Sensor noise averages out over the neighbourhood.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .camera import Rig


__all__ = ["Cloud", "SurfaceCloud", "lift_dots", "register", "regions", "sheet_coordinates"]


@dataclass(frozen=True, eq=False)
class Cloud:
    """Registered depth: ``points (n, 3)`` in the colour camera's frame (mm), their colour
    pixel ``pixel (n, 2)`` and colour ``rgb (n, 3)`` (NaN outside the colour image)."""

    points: np.ndarray
    pixel: np.ndarray
    rgb: np.ndarray


@dataclass(frozen=True, eq=False)
class SurfaceCloud:
    """Cloud points with sheet coordinates: ``uv (n, 2)`` mm, ``points (n, 3)``, and the
    ``surface (n,)`` index into :func:`regions`."""

    uv: np.ndarray
    points: np.ndarray
    surface: np.ndarray

    def of(self, k: int) -> "SurfaceCloud":
        m = self.surface == k
        return SurfaceCloud(self.uv[m], self.points[m], self.surface[m])


def register(depth: np.ndarray, rig: Rig, rgb: np.ndarray | None = None) -> Cloud:
    """The coloured point cloud of a depth image ``(h, w)`` (mm, 0 missing)."""
    v, u = np.nonzero(depth > 0)
    z = depth[v, u].astype(float)
    rays = rig.depth.rays(np.c_[u, v].astype(float))
    points = (rays * z[:, None]) @ rig.R.T + rig.t
    pixel = rig.colour.project(points)
    colour = np.full((len(points), 3), np.nan)
    if rgb is not None:
        ij = np.rint(pixel).astype(np.int64)
        inside = ((ij[:, 0] >= 0) & (ij[:, 0] < rgb.shape[1]) & (ij[:, 1] >= 0) & (ij[:, 1] < rgb.shape[0])
                  & (points[:, 2] > 0))
        colour[inside] = rgb[ij[inside, 1], ij[inside, 0]]
    return Cloud(points, pixel, colour)


def regions(mesh) -> list:
    """The developable surfaces of a flat mesh as shapely polygons on the sheet: faces
    joined across rulings and extensions, never across a crease."""
    import shapely

    n = mesh.n_faces
    parent = np.arange(n)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    # faces sharing an edge that is not a crease belong to one surface
    owner: dict[tuple[int, int], list[int]] = {}
    for f, face in enumerate(mesh.faces):
        for a, b in zip(face, np.roll(face, -1)):
            owner.setdefault((min(a, b), max(a, b)), []).append(f)
    crease = {(min(a, b), max(a, b)) for (a, b), kind in zip(mesh.edges, mesh.edge_kind)
              if kind == "crease"}
    for key, faces in owner.items():
        if key in crease or len(faces) < 2:
            continue
        for g in faces[1:]:
            ra, rb = find(faces[0]), find(g)
            if ra != rb:
                parent[rb] = ra
    roots = np.array([find(i) for i in range(n)])
    polys = [shapely.Polygon(mesh.vertices_2d[face]) for face in mesh.faces]
    out = []
    for r in np.unique(roots):
        merged = shapely.make_valid(shapely.unary_union([polys[i] for i in np.flatnonzero(roots == r)]))
        parts = getattr(merged, "geoms", [merged])
        out.extend(p for p in parts if p.geom_type == "Polygon" and p.area > 1e-6)
    out.sort(key=lambda p: -p.area)
    return out


def dot_triangles(grid: np.ndarray, image_xy: np.ndarray, sheet_xy: np.ndarray, surfaces: list):
    """Triangles of named dots that lie in one surface: ``(m, 3)`` blob indices, their
    surface ``(m,)``. ``grid (R, C)`` holds blob indices, -1 where not named; ``sheet_xy``
    the sheet positions of the pattern's dots ``(R, C, 2)``."""
    import shapely

    A, B = grid[:-1, :-1].ravel(), grid[:-1, 1:].ravel()
    C, D = grid[1:, :-1].ravel(), grid[1:, 1:].ravel()
    sA, sB = sheet_xy[:-1, :-1].reshape(-1, 2), sheet_xy[:-1, 1:].reshape(-1, 2)
    sC, sD = sheet_xy[1:, :-1].reshape(-1, 2), sheet_xy[1:, 1:].reshape(-1, 2)
    a, b, c, d = A >= 0, B >= 0, C >= 0, D >= 0
    full = a & b & c & d
    # a full cell gives two triangles; a cell with three named dots the one they make
    options = [((A, B, C), (sA, sB, sC), full | (a & b & c & ~d)),
               ((D, C, B), (sD, sC, sB), full | (d & c & b & ~a)),
               ((A, B, D), (sA, sB, sD), ~full & a & b & d & ~c),
               ((A, D, C), (sA, sD, sC), ~full & a & d & c & ~b)]
    ids = np.concatenate([np.stack(t, axis=-1)[m] for t, _, m in options])
    pos = np.concatenate([np.stack(q, axis=-2)[m] for _, q, m in options])
    if not len(ids):
        return np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64)
    # orientation kept in the image (the sheet is seen from its printed side, y down)
    img = image_xy[ids]
    sheet_area = _area(pos)
    image_area = _area(img)
    ok = np.sign(sheet_area) == -np.sign(image_area)
    shapes = shapely.polygons(pos)
    surface = np.full(len(ids), -1, dtype=np.int64)
    for k, region in enumerate(surfaces):
        inside = shapely.contains(region.buffer(1e-6), shapes)
        surface[inside & (surface < 0)] = k
    keep = ok & (surface >= 0)
    return ids[keep], surface[keep]


def _area(t):
    a, b = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]


def sheet_coordinates(cloud: Cloud, triangles: np.ndarray, surface: np.ndarray,
                      image_xy: np.ndarray, sheet_of_blob: np.ndarray) -> SurfaceCloud:
    """Sheet positions of the cloud points that fall in the dot triangles (step 2)."""
    from .locate import locate

    which, bary = locate(cloud.pixel, image_xy[triangles])
    hit = which >= 0
    uv = np.einsum("pi,pij->pj", bary[hit], sheet_of_blob[triangles[which[hit]]])
    return SurfaceCloud(uv, cloud.points[hit], surface[which[hit]])


def lift_dots(surface_cloud: SurfaceCloud, dot_uv: np.ndarray, dot_surface: np.ndarray, *,
              radius: float, min_points: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """3D position ``(m, 3)`` of dots at sheet positions ``dot_uv (m, 2)`` on their surfaces
    (NaN with fewer than ``min_points`` cloud points near), and the RMS residual of each fit."""
    out = np.full((len(dot_uv), 3), np.nan)
    rms = np.full(len(dot_uv), np.nan)
    for k in np.unique(dot_surface[dot_surface >= 0]):
        sc = surface_cloud.of(int(k))
        if len(sc.uv) < min_points:
            continue
        tree = cKDTree(sc.uv)
        for i in np.flatnonzero(dot_surface == k):
            near = tree.query_ball_point(dot_uv[i], r=radius)
            if len(near) < min_points:
                continue
            value, res = quadratic_at(sc.uv[near] - dot_uv[i], sc.points[near])
            out[i], rms[i] = value, res
    return out, rms


def quadratic_at(d: np.ndarray, values: np.ndarray, *, rounds: int = 2):
    """Value at 0 of a least-squares quadratic in ``d (n, 2)`` through ``values (n, k)``,
    refitted without points beyond three median deviations; and the residual RMS."""
    a = np.c_[np.ones(len(d)), d, d[:, 0] ** 2, d[:, 0] * d[:, 1], d[:, 1] ** 2]
    keep = np.ones(len(d), dtype=bool)
    for _ in range(rounds):
        coef = np.linalg.lstsq(a[keep], values[keep], rcond=None)[0]
        res = np.linalg.norm(values - a @ coef, axis=1)
        mad = np.median(res[keep]) + 1e-12
        new = res <= 3.0 * 1.4826 * mad
        if new.sum() < 6 or np.array_equal(new, keep):
            break
        keep = new
    return coef[0], float(np.sqrt(np.mean(res[keep] ** 2)))
