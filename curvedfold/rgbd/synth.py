"""Synthetic RGBD captures of folded models, and checkerboard images for calibration.

The test bed of chapter 5 without a camera: a folded mesh textured with its crease
pattern and dot pattern is rendered into the colour camera (supersampled, lens
distortion, Lambert shading with the light at the camera, Gaussian blur and noise)
and into the depth camera (z along its optical axis in mm, Gaussian noise, missing
where the surface is more oblique than a limit or nothing is hit; what the depth
camera cannot see is missing by the z-buffer). The back of the sheet is unprinted.
The ground truth holds the camera poses and every dot's 3D position, pixel and
whether the colour camera sees it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .calibrate import board_points
from .camera import Camera, Rig, look_at, rotation_from_vector
from .locate import on_mesh
from .pattern import PAPER_RGB, DotPattern, texture
from .render import cast, cast_in_chunks, cells_for, nearest_hit, pixel_rays

__all__ = ["Capture", "Settings", "board_views", "capture", "checkerboards", "default_pose", "depth_pose"]


@dataclass(frozen=True)
class Settings:
    """How a synthetic capture is made (lengths mm, angles degrees)."""

    depth_noise_mm: float = 2.0
    colour_noise: float = 2.0          #: 8-bit levels
    blur_px: float = 0.8               #: Gaussian sigma of the colour image
    supersample: int = 2               #: colour samples per pixel along each axis
    max_incidence_deg: float = 75.0    #: depth is missing beyond this angle to the surface normal
    distance_mm: float | None = None   #: colour camera to the sheet's centre; None fits the frame
    tilt_deg: float = 20.0             #: view direction from the sheet's mean normal
    azimuth_deg: float = 30.0          #: around the mean normal
    seed: int = 0
    light: float = 1.0                 #: brightness of the light (0.3: a dim room)
    depth_scale_mm: float = 1.0        #: mm per unit of the depth image (0.2: TUM's 5000 per metre)
    depth_frame: str = "depth"         #: "depth" (the depth camera's image) or "colour" (aligned)


@dataclass(frozen=True, eq=False)
class Capture:
    """One RGBD capture: ``rgb (H, W, 3) uint8``, ``depth (h, w) uint16`` (mm, 0 missing)
    and the ground truth (a JSON-ready dict; absent for real captures)."""

    rgb: np.ndarray
    depth: np.ndarray
    truth: dict = field(default_factory=dict)


def _shade(texture_image, to_pixel, uv, cos, front):
    import cv2

    n = len(uv)
    width = 4096  # remap's maps must stay below 2**15 on each side
    px = np.zeros((-(-n // width) * width, 2), dtype=np.float32)
    px[:n] = to_pixel(uv)
    maps = px.reshape(-1, width, 2)
    colour = cv2.remap(texture_image.astype(np.float32), maps[..., 0], maps[..., 1],
                       cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE).reshape(-1, 3)[:n]
    colour = np.where(front[:, None], colour, PAPER_RGB)
    return colour * (0.3 + 0.7 * np.abs(cos))[:, None]


def default_pose(mesh, camera: Camera, settings: Settings = Settings()):
    """World-to-colour pose looking at the folded sheet's centre from its printed side.

    The view direction leans ``tilt_deg`` from the area-weighted mean top normal; the
    image's up is the sheet's +y; the distance fits the sheet's bounding sphere in 95 % of the frame height.
    """
    tris = mesh.triangles
    v3 = mesh.vertices_3d[tris]
    n = np.cross(v3[:, 1] - v3[:, 0], v3[:, 2] - v3[:, 0])
    area = np.linalg.norm(n, axis=1) / 2
    centre = (v3.mean(axis=1) * area[:, None]).sum(0) / area.sum()
    normal = n.sum(0)
    normal /= np.linalg.norm(normal)
    # the sheet's +y in 3D: a least-squares affine map from the pattern
    a = np.c_[mesh.vertices_2d, np.ones(len(mesh.vertices_2d))]
    coef = np.linalg.lstsq(a, mesh.vertices_3d, rcond=None)[0]
    up = coef[1] - normal * (coef[1] @ normal)
    up /= np.linalg.norm(up)
    side = np.cross(up, normal)
    tilt, az = np.radians(settings.tilt_deg), np.radians(settings.azimuth_deg)
    view = normal * np.cos(tilt) + np.sin(tilt) * (np.cos(az) * side + np.sin(az) * up)
    if settings.distance_mm is None:
        radius = np.max(np.linalg.norm(mesh.vertices_3d - centre, axis=1))
        distance = radius / (0.95 * camera.height / 2 / camera.fy)
    else:
        distance = settings.distance_mm
    return look_at(centre + distance * view, centre, up)


def depth_pose(rig: Rig, pose):
    """World-to-depth pose from the world-to-colour pose."""
    R, t = pose
    return rig.R.T @ R, rig.R.T @ (t - rig.t)


def _camera_triangles(mesh, pose):
    R, t = pose
    return (mesh.vertices_3d @ R.T + t)[mesh.triangles]


def render_colour(mesh, texture_image, to_pixel, camera: Camera, pose, settings: Settings, rng):
    """The colour image ``(H, W, 3) uint8`` of a textured mesh."""
    import cv2

    s = settings.supersample
    rays = pixel_rays(camera, supersample=s)
    hits = cast_in_chunks(_camera_triangles(mesh, pose), rays, cells=cells_for(camera, s))
    del rays
    tri = hits.triangle.ravel()
    hit = tri >= 0
    uv = np.einsum("pi,pij->pj", hits.barycentric.reshape(-1, 3)[hit],
                   mesh.vertices_2d[mesh.triangles[tri[hit]]])
    cos = hits.cos_incidence.ravel()[hit]
    colour = np.zeros((tri.size, 3))
    colour[:] = 25.0  # the background: a dark table
    colour[hit] = _shade(texture_image, to_pixel, uv, cos, cos > 0) * settings.light
    image = colour.reshape(camera.height, camera.width, s * s, 3).mean(axis=2)
    if settings.blur_px > 0:
        image = cv2.GaussianBlur(image, (0, 0), settings.blur_px)
    image = image + rng.normal(0.0, settings.colour_noise, image.shape)
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def render_depth(mesh, camera: Camera, pose, settings: Settings, rng) -> np.ndarray:
    """The depth image ``(h, w) uint16``: z in units of ``settings.depth_scale_mm``, 0 where missing."""
    rays = pixel_rays(camera)[:, :, 0]
    hits = cast(_camera_triangles(mesh, pose), rays, cells=cells_for(camera))
    z = hits.depth
    ok = (hits.triangle >= 0) & (np.abs(hits.cos_incidence) >= np.cos(np.radians(settings.max_incidence_deg)))
    z = (z + rng.normal(0.0, settings.depth_noise_mm, z.shape)) / settings.depth_scale_mm
    z = np.where(ok & (z > 0), np.rint(z), 0)
    return np.clip(z, 0, 65535).astype(np.uint16)


def dot_truth(mesh, pattern: DotPattern, rig: Rig, pose, *, max_incidence_deg: float = 75.0) -> dict:
    """Every dot's world position, colour-camera pixel and visibility (JSON-ready).

    A dot's centre is seen when it is on the sheet, in the frame, on the side facing
    the camera and not hidden by the sheet itself; the dot is visible when its centre
    and eight points of its rim are seen and its normal is within ``max_incidence_deg``
    of the direction to the camera.
    """
    R, t = pose
    pos = pattern.positions.reshape(-1, 2)
    angles = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    rim = pos[:, None] + pattern.radius * np.stack([np.cos(angles), np.sin(angles)], -1)
    probes = np.concatenate([pos[:, None], rim], axis=1)           # (D, 9, 2): centre, rim
    xp, wp, normal = on_mesh(mesh, probes.reshape(-1, 2))
    x, on_sheet = xp.reshape(-1, 9, 3)[:, 0], wp.reshape(-1, 9)[:, 0] >= 0
    ok = wp >= 0
    xc = np.where(ok[:, None], xp, 0.0) @ R.T + t
    front = ok & (xc[:, 2] > 1e-6)
    pix = rig.colour.project(np.where(front[:, None], xc, 1.0))
    cam = rig.colour
    ok &= front & (pix[:, 0] >= 0) & (pix[:, 0] <= cam.width - 1) & (pix[:, 1] >= 0) & (pix[:, 1] <= cam.height - 1)
    view = -xc / np.maximum(np.linalg.norm(xc, axis=1, keepdims=True), 1e-300)
    cos = np.einsum("ij,ij->i", np.where(ok[:, None], normal, 0.0) @ R.T, view)
    ok &= cos > 0
    if ok.any():
        rays = xc[ok] / xc[ok, 2:3]
        first = nearest_hit(_camera_triangles(mesh, pose), rays)
        ok[np.flatnonzero(ok)[first < xc[ok, 2] - 0.05]] = False
    ok = ok.reshape(-1, 9)
    incidence = np.degrees(np.arccos(np.clip(cos.reshape(-1, 9)[:, 0], -1, 1)))
    visible = ok.all(axis=1) & (incidence <= max_incidence_deg)
    centre_pix = pix.reshape(-1, 9, 2)[:, 0]
    rows, cols = pattern.shape
    r, c = np.divmod(np.arange(rows * cols), cols)
    return {"row": r.tolist(), "col": c.tolist(), "on_sheet": on_sheet.tolist(),
            "visible": visible.tolist(),
            "centre_seen": ok[:, 0].tolist(), "incidence_deg": incidence.round(3).tolist(),
            "world_mm": np.where(on_sheet[:, None], x, 0.0).round(6).tolist(),
            "pixel": np.where(on_sheet[:, None], centre_pix, 0.0).round(4).tolist()}


def capture(model, pattern: DotPattern, rig: Rig, *, mesh=None, pose=None,
            settings: Settings = Settings()) -> Capture:
    """A synthetic capture of ``model`` (a FoldModel or Sheet; or the frame ``mesh`` of a
    motion, with ``model`` its design for the paper)."""
    mesh = model.mesh() if mesh is None else mesh
    rng = np.random.default_rng(settings.seed)
    pose = default_pose(mesh, rig.colour, settings) if pose is None else pose
    image, to_pixel = texture(pattern, mesh, model.paper)
    rgb = render_colour(mesh, image, to_pixel, rig.colour, pose, settings, rng)
    if settings.depth_frame == "colour":  # what the SDKs' "aligned to colour" streams give
        dpose = pose
        depth = render_depth(mesh, rig.colour, pose, settings, rng)
    else:
        dpose = depth_pose(rig, pose)
        depth = render_depth(mesh, rig.depth, dpose, settings, rng)
    truth = {"colour_pose": {"rotation": pose[0].tolist(), "translation_mm": pose[1].tolist()},
             "depth_pose": {"rotation": dpose[0].tolist(), "translation_mm": dpose[1].tolist()},
             "dots": dot_truth(mesh, pattern, rig, pose),
             "settings": {k: getattr(settings, k) for k in settings.__dataclass_fields__}}
    return Capture(rgb, depth, truth)


# -- checkerboards ----------------------------------------------------------------------------
def _board_image(camera, rays, pose, board, square_mm, settings, rng, *, grey: bool, chunk: int = 1 << 18):
    """A checkerboard (with a white margin of one square) in ``pose``, seen by the unit
    ``rays`` ``(H, W, s*s, 3)`` (float32): each ray met exactly by the board's plane. Only
    the rays of the pixels around the board's outline (projected through the lens) are
    cast; the rest see the background."""
    import cv2

    cols, rows = board
    # the squares span [-1, cols] x [-1, rows] squares; a white margin of one square around
    lo, hi = -2 * square_mm, (np.array([cols, rows]) + 1) * square_mm
    R, t = pose
    f = np.linspace(0.0, 1.0, 65)[:, None]
    corners = np.array([[lo, lo], [hi[0], lo], [hi[0], hi[1]], [lo, hi[1]], [lo, lo]])
    outline = np.concatenate([a + f * (b - a) for a, b in zip(corners[:-1], corners[1:])])
    px = camera.project(np.c_[outline, np.zeros(len(outline))] @ R.T + t)
    (c0, r0), (c1, r1) = np.floor(px.min(axis=0)) - 2, np.ceil(px.max(axis=0)) + 3
    c0, c1 = int(np.clip(c0, 0, camera.width)), int(np.clip(c1, 0, camera.width))
    r0, r1 = int(np.clip(r0, 0, camera.height)), int(np.clip(r1, 0, camera.height))
    s = settings.supersample
    value = np.full((camera.height, camera.width, s * s), 20.0, dtype=np.float32)  # the background
    frame = np.c_[R[:, 2], R[:, 0], R[:, 1]].T.astype(np.float32)  # the board's normal, x and y
    height, (tx, ty) = float(R[:, 2] @ t), t @ R[:, :2]
    flat = rays[r0:r1, c0:c1].reshape(-1, 3)
    out = np.empty(len(flat), dtype=np.float32)
    for a in range(0, len(flat), chunk):
        along, ru, rv = frame @ flat[a:a + chunk].T
        with np.errstate(divide="ignore", invalid="ignore"):
            d = height / along
        x, y = d * ru - tx, d * rv - ty  # back into the board's plane
        on = (d > 0) & (x >= lo) & (x <= hi[0]) & (y >= lo) & (y <= hi[1])
        i = np.floor(np.where(on, x, 0) / square_mm).astype(np.int32)
        j = np.floor(np.where(on, y, 0) / square_mm).astype(np.int32)
        bright = ((i + j) % 2 == 1) | (i < -1) | (j < -1) | (i >= cols) | (j >= rows)
        shade = np.where(bright, np.float32(255 * 0.9), np.float32(255 * 0.08)) * (0.35 + 0.65 * np.abs(along))
        out[a:a + chunk] = np.where(on, shade, np.float32(20.0))
    value[r0:r1, c0:c1] = out.reshape(r1 - r0, c1 - c0, s * s)
    image = value.mean(axis=2, dtype=np.float64)
    image = cv2.GaussianBlur(image, (0, 0), settings.blur_px) if settings.blur_px > 0 else image
    image = np.clip(np.rint(image + rng.normal(0, settings.colour_noise, image.shape)), 0, 255)
    image = image.astype(np.uint8)
    return image if grey else np.repeat(image[..., None], 3, axis=2)


def checkerboards(rig: Rig, *, views: int = 20, board=(9, 6), square_mm: float = 20.0,
                  settings: Settings = Settings(blur_px=0.6), seed: int = 0):
    """``views`` triples ``(colour (H, W, 3), depth-camera amplitude (h, w), board pose)`` of a
    checkerboard in random poses seen whole by both cameras (world = colour camera)."""
    return list(board_views(rig, views=views, board=board, square_mm=square_mm, settings=settings, seed=seed))


def board_views(rig: Rig, *, views: int = 20, board=(9, 6), square_mm: float = 20.0,
                settings: Settings = Settings(blur_px=0.6), seed: int = 0):
    """:func:`checkerboards` one view at a time (a generator), for progress on long runs."""
    rng = np.random.default_rng(seed)
    pts = board_points(board, square_mm)
    centre = pts.mean(axis=0)
    made = 0
    tries = 0
    colour_rays, depth_rays = ((r / np.linalg.norm(r, axis=-1, keepdims=True)).astype(np.float32)
                               for r in (pixel_rays(c, supersample=settings.supersample)
                                         for c in (rig.colour, rig.depth)))
    while made < views:
        tries += 1
        if tries > 100 * views:
            raise RuntimeError("could not place the checkerboard in view of both cameras")
        tilt = rotation_from_vector(rng.uniform(-0.6, 0.6, 3) * np.array([1, 1, 0.5]))
        R = tilt @ np.diag([1.0, -1.0, -1.0])  # board facing the camera
        distance = rng.uniform(300, 480)
        offset = np.r_[rng.uniform(-0.25, 0.25, 2) * distance, distance]
        t = offset - R @ centre
        corners_c = pts @ R.T + t
        corners_d = (corners_c - rig.t) @ rig.R
        pc, pd = rig.colour.project(corners_c), rig.depth.project(corners_d)
        if not (_within(pc, rig.colour, 30) and _within(pd, rig.depth, 12)):
            continue
        colour = _board_image(rig.colour, colour_rays, (R, t), board, square_mm, settings, rng,
                              grey=False)
        amplitude = _board_image(rig.depth, depth_rays, (rig.R.T @ R, rig.R.T @ (t - rig.t)), board,
                                 square_mm, settings, rng, grey=True)
        made += 1
        yield colour, amplitude, (R, t)


def _within(px, camera, margin):
    return bool(np.all((px[:, 0] > margin) & (px[:, 0] < camera.width - margin)
                       & (px[:, 1] > margin) & (px[:, 1] < camera.height - margin)))
