"""Pictures of folded models for people: the folded state shaded, the creases coloured by
mountain and valley, the rulings drawn on the surface, the crease pattern beside it.

Headless (no GPU, no display): the triangles go through the project's z-buffer
rasteriser (:func:`curvedfold.raster.rasterise`) at ``supersample`` times the size,
edges are drawn as depth-tested dots along their length, and the picture is box
filtered down (antialiasing). Text (title, legend, frame labels) is drawn with
pillow's bundled font. Images are ``(H, W, 3) uint8`` arrays; PNG files are written
by :mod:`curvedfold.exchange.png`.

Views (``view=``), as azimuth and elevation in degrees of the eye seen from the
model's centre (azimuth from +x towards +y, elevation from the sheet's plane
towards +z, the sheet's front):

=====  ==========  ==========================================
iso    -60, 30     from the front right, above
top    -90, 90     from +z: the crease pattern's orientation
front  -90, 0      from -y
side   0, 0        from +x
=====  ==========  ==========================================

Colours: the sheet's front (+z while flat) cream, its back light blue; mountain
creases red, valley blue, outline dark grey, rulings brown and thin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ExportError
from .raster import rasterise

__all__ = ["VIEWS", "Camera", "render", "filmstrip", "frames", "camera_for"]

VIEWS = {"iso": (-60.0, 30.0), "top": (-90.0, 90.0), "front": (-90.0, 0.0), "side": (0.0, 0.0)}

FRONT = np.array([238.0, 228.0, 204.0])
BACK = np.array([186.0, 206.0, 232.0])
BACKGROUND = np.array([250.0, 250.0, 250.0])
#: assignment -> (RGB, width in output pixels, opacity), drawn in this order
LINES = {"F": ((120, 96, 52), 0.8, 0.42), "B": ((45, 45, 45), 1.5, 1.0),
         "C": ((0, 150, 60), 2.0, 1.0), "V": ((31, 95, 191), 2.5, 1.0), "M": ((214, 39, 40), 2.5, 1.0)}
LEGEND = (("M", "mountain"), ("V", "valley"), ("F", "ruling"), ("B", "outline"))
#: the largest picture side, pixels (memory grows with the square of it times supersample^2)
MAX_SIDE = 4096


@dataclass(frozen=True)
class Camera:
    """A perspective camera looking at ``centre`` from azimuth/elevation (degrees), framing
    a sphere of ``radius`` mm with a narrow field of view (near orthographic)."""

    azimuth: float
    elevation: float
    centre: np.ndarray
    radius: float
    fov_deg: float = 20.0

    @property
    def basis(self):
        az, el = np.radians(self.azimuth), np.radians(self.elevation)
        d = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        right = np.array([-np.sin(az), np.cos(az), 0.0])
        up = np.cross(d, right)
        return d, right, up

    @property
    def eye(self) -> np.ndarray:
        d, _, _ = self.basis
        return self.centre + d * self.radius / np.sin(np.radians(self.fov_deg) / 2)

    def to_camera(self, p: np.ndarray) -> np.ndarray:
        """World points ``(..., 3)`` in the camera frame: x right, y down, z forward."""
        d, right, up = self.basis
        q = p - self.eye
        return np.stack([q @ right, -(q @ up), -(q @ d)], axis=-1)


def camera_for(meshes, *, view: str = "iso", azimuth: float | None = None,
               elevation: float | None = None) -> Camera:
    """The camera that frames every mesh of ``meshes`` (all frames of a motion) at once."""
    if view not in VIEWS:
        raise ExportError(f"unknown view {view!r}; expected one of {', '.join(VIEWS)}")
    az, el = VIEWS[view]
    az = az if azimuth is None else float(azimuth)
    el = el if elevation is None else float(elevation)
    pts = np.concatenate([m.vertices_3d for m in meshes])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    radius = float(np.linalg.norm(pts - centre, axis=1).max()) or 1.0
    return Camera(az, el, centre, radius)


@dataclass
class _Canvas:
    """A supersampled RGB float image with a depth buffer."""

    rgb: np.ndarray
    depth: np.ndarray

    @classmethod
    def blank(cls, h: int, w: int):
        return cls(np.broadcast_to(BACKGROUND, (h, w, 3)).copy(), np.full((h, w), np.inf))


def _fit(points_2d: np.ndarray, w: int, h: int, margin: float):
    """Scale and offset that map ``points_2d`` into a ``w x h`` grid with a margin."""
    lo, hi = points_2d.min(axis=0), points_2d.max(axis=0)
    span = np.maximum(hi - lo, 1e-9)
    scale = float(min((w - 2 * margin) / span[0], (h - 2 * margin) / span[1]))
    mid = (lo + hi) / 2
    return scale, mid - np.array([w / 2, h / 2]) / scale


def _shade(canvas: _Canvas, mesh, cam: Camera, scale: float, lo: np.ndarray) -> None:
    """Fill the canvas with the shaded triangles of ``mesh`` (two-sided, Lambert)."""
    h, w = canvas.depth.shape
    tri = cam.to_camera(mesh.vertices_3d)[mesh.triangles]
    ids = rasterise(tri, lo=lo, cells=scale, size=(w, h))
    p3 = mesh.vertices_3d[mesh.triangles]
    n = np.cross(p3[:, 1] - p3[:, 0], p3[:, 2] - p3[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    d, right, up = cam.basis
    light = d + 0.6 * up - 0.5 * right
    light /= np.linalg.norm(light)
    facing = n @ d
    lambert = 0.55 + 0.45 * np.abs(n @ light)
    colour = np.where((facing >= 0)[:, None], FRONT, BACK) * lambert[:, None]
    hit = ids >= 0
    yy, xx = np.nonzero(hit)
    t = ids[hit]
    ray = np.stack([lo[0] + xx / scale, lo[1] + yy / scale, np.ones(len(xx))], axis=-1)
    c0 = tri[t, 0]
    nc = np.cross(tri[t, 1] - c0, tri[t, 2] - c0)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.einsum("ij,ij->i", nc, c0) / np.einsum("ij,ij->i", nc, ray)
    canvas.depth[yy, xx] = np.where(np.isfinite(z), z, np.inf)
    canvas.rgb[yy, xx] = colour[t]


def _disc(radius: float) -> np.ndarray:
    r = max(radius, 0.5)
    k = int(np.ceil(r))
    oy, ox = np.mgrid[-k:k + 1, -k:k + 1]
    keep = ox ** 2 + oy ** 2 <= r * r + 0.25
    return np.stack([oy[keep], ox[keep]], axis=-1)


def _draw_edges(canvas: _Canvas, mesh, pts: np.ndarray, project, *, ss: int, depth_tol: float | None,
                step: float = 0.5, widths: float = 1.0) -> None:
    """Edges of ``mesh`` (vertex positions ``pts``, 2D or 3D) as dots every ``step``
    pixels, by assignment (:data:`LINES`).

    ``project(points (P, 3 or 2)) -> (x, y, z)`` in canvas pixels; with ``depth_tol`` a
    dot is drawn where it is not behind the surface by more than that (mm)."""
    h, w = canvas.depth.shape
    every = _ruling_stride(mesh, pts, project, ss)
    for key, (rgb, width, opacity) in LINES.items():
        sel = np.flatnonzero(mesh.edge_assignment == key)
        if key == "F" and every > 1:
            sel = sel[mesh.edges[sel].min(axis=1) % every == 0]
        if not sel.size:
            continue
        a, b = pts[mesh.edges[sel, 0]], pts[mesh.edges[sel, 1]]
        xa, ya, _ = project(a)
        xb, yb, _ = project(b)
        n = np.ceil(np.hypot(xb - xa, yb - ya) / step).astype(np.int64) + 1
        n = np.where(np.isfinite(n), np.minimum(n, 4 * (w + h)), 1)
        e = np.repeat(np.arange(len(sel)), n)
        t = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.maximum(n[e] - 1, 1)
        p = a[e] + t[:, None] * (b[e] - a[e])
        x, y, z = project(p)
        disc = _disc(width * widths * ss / 2)
        px = np.rint(x)[:, None].astype(np.int64) + disc[:, 1]
        py = np.rint(y)[:, None].astype(np.int64) + disc[:, 0]
        inside = (px >= 0) & (px < w) & (py >= 0) & (py < h)
        px, py = np.where(inside, px, 0), np.where(inside, py, 0)
        ok = inside
        if depth_tol is not None:
            ok = ok & (z[:, None] <= canvas.depth[py, px] + depth_tol)
        mask = np.zeros((h, w), dtype=bool)
        mask[py[ok], px[ok]] = True
        canvas.rgb[mask] = canvas.rgb[mask] * (1 - opacity) + np.asarray(rgb, float) * opacity


def _ruling_stride(mesh, pts, project, ss: int, spacing_px: float = 3.0) -> int:
    """Draw every n-th ruling (by crease vertex) so that drawn rulings are about
    ``spacing_px`` output pixels apart along the creases, not a solid fill."""
    sel = np.flatnonzero(np.isin(mesh.edge_assignment, ("M", "V")))
    if not sel.size:
        return 1
    xa, ya, _ = project(pts[mesh.edges[sel, 0]])
    xb, yb, _ = project(pts[mesh.edges[sel, 1]])
    length = float(np.nansum(np.hypot(xb - xa, yb - ya))) / ss
    if not length > 0:
        return 1
    return max(1, int(np.ceil(spacing_px * len(sel) / length)))


def _panel_3d(mesh, cam: Camera, w: int, h: int, ss: int, fit=None) -> np.ndarray:
    """The folded state, ``(h*ss, w*ss, 3)`` float; ``fit`` = (scale, lo) shared by frames."""
    canvas = _Canvas.blank(h * ss, w * ss)
    if fit is None:
        fit = _projection_fit([mesh], cam, w * ss, h * ss)
    scale, lo = fit
    _shade(canvas, mesh, cam, scale, lo)

    def project(p):
        c = cam.to_camera(p)
        return (c[:, 0] / c[:, 2] - lo[0]) * scale, (c[:, 1] / c[:, 2] - lo[1]) * scale, c[:, 2]

    _draw_edges(canvas, mesh, mesh.vertices_3d, project, ss=ss, depth_tol=6e-3 * cam.radius)
    return canvas.rgb


def _projection_fit(meshes, cam: Camera, w: int, h: int):
    uv = []
    for m in meshes:
        c = cam.to_camera(m.vertices_3d)
        uv.append(c[:, :2] / c[:, 2:3])
    return _fit(np.concatenate(uv), w, h, margin=0.06 * min(w, h))


def _panel_2d(mesh, w: int, h: int, ss: int, bounds) -> np.ndarray:
    """The crease pattern seen from the top (+y up), ``(h*ss, w*ss, 3)`` float."""
    W, H = w * ss, h * ss
    canvas = _Canvas.blank(H, W)
    xmin, ymin, xmax, ymax = bounds
    corners = np.array([[xmin, -ymax], [xmax, -ymin]])
    scale, lo = _fit(corners, W, H, margin=0.06 * min(W, H))
    flip = np.c_[mesh.vertices_2d[:, 0], -mesh.vertices_2d[:, 1]]
    tri = np.concatenate([flip, np.ones((len(flip), 1))], axis=1)[mesh.triangles]
    ids = rasterise(tri, lo=lo, cells=scale, size=(W, H))
    canvas.rgb[ids >= 0] = FRONT

    def project(p):
        return (p[:, 0] - lo[0]) * scale, (-p[:, 1] - lo[1]) * scale, np.zeros(len(p))

    _draw_edges(canvas, mesh, mesh.vertices_2d, project, ss=ss, depth_tol=None)
    return canvas.rgb


def _bounds_2d(meshes):
    v2 = np.concatenate([m.vertices_2d for m in meshes])
    return (*v2.min(axis=0), *v2.max(axis=0))


def _pattern_width(bounds, h: int) -> int:
    """The crease pattern panel's width for height ``h``: the sheet's aspect, within 1/2 to 2."""
    xmin, ymin, xmax, ymax = bounds
    return int(round(np.clip(h * (xmax - xmin) / max(ymax - ymin, 1e-9), h / 2, 2 * h)))


def _down(rgb: np.ndarray, ss: int) -> np.ndarray:
    h, w = rgb.shape[0] // ss, rgb.shape[1] // ss
    out = rgb[:h * ss, :w * ss].reshape(h, ss, w, ss, 3).mean(axis=(1, 3))
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # pillow < 10.1: the bitmap font only
        return ImageFont.load_default()


def _annotate(image: np.ndarray, texts, *, legend: bool) -> np.ndarray:
    """Draw ``texts`` ``[(x, y, string, size)]`` and, with ``legend``, the colour legend."""
    from PIL import Image, ImageDraw

    img = Image.fromarray(image)
    draw = ImageDraw.Draw(img)
    for x, y, s, size in texts:
        draw.text((x, y), s, fill=(20, 20, 20), font=_font(size))
    if legend:
        size = max(11, min(16, image.shape[0] // 40))
        font = _font(size)
        x, y = 10, image.shape[0] - size - 10
        for key, label in LEGEND:
            rgb, width, _ = LINES[key]
            draw.line([(x, y + size // 2 + 1), (x + 22, y + size // 2 + 1)], fill=tuple(rgb),
                      width=max(1, int(round(width * 1.2))))
            draw.text((x + 27, y), label, fill=(20, 20, 20), font=font)
            x += 27 + int(draw.textlength(label, font=font)) + 16
    return np.asarray(img)


def _mesh_of(obj):
    from .exchange._common import finite_mesh

    return finite_mesh(obj)


def _check_size(w: int, h: int) -> None:
    if not (16 <= w <= MAX_SIDE and 16 <= h <= MAX_SIDE):
        raise ExportError(f"expected a picture size between 16 and {MAX_SIDE} pixels a side, got {w} x {h}")


def render(model, *, view: str = "iso", azimuth: float | None = None, elevation: float | None = None,
           size: tuple[int, int] = (800, 600), pattern: bool = False, title: str | None = None,
           legend: bool = True, supersample: int = 2) -> np.ndarray:
    """A picture ``(H, W, 3) uint8`` of ``model`` (a FoldModel, Sheet, rotational frame or Mesh).

    ``size = (width, height)`` of the folded view in pixels; with ``pattern`` the crease
    pattern is drawn beside it (same height, the sheet's aspect). ``title`` defaults to
    the model's name and the view.
    """
    w, h = (int(v) for v in size)
    _check_size(w, h)
    mesh = _mesh_of(model)
    cam = camera_for([mesh], view=view, azimuth=azimuth, elevation=elevation)
    panels = [_down(_panel_3d(mesh, cam, w, h, supersample), supersample)]
    if pattern:
        bounds = _bounds_2d([mesh])
        panels.append(_down(_panel_2d(mesh, _pattern_width(bounds, h), h, supersample, bounds), supersample))
    image = np.concatenate(panels, axis=1)
    if title is None:
        title = f"{getattr(model, 'name', 'model')}  ({view}: azimuth {cam.azimuth:g}, elevation {cam.elevation:g})"
    size_pt = max(12, min(18, h // 32))
    texts = [(10, 8, title, size_pt)]
    if pattern:
        texts.append((w + 10, 8, "crease pattern (top)", size_pt))
    return _annotate(image, texts, legend=legend)


def frames(motion, *, view: str = "iso", azimuth: float | None = None, elevation: float | None = None,
           size: tuple[int, int] = (320, 240), pattern: bool = False, supersample: int = 3,
           labels: bool = True) -> list[np.ndarray]:
    """One picture per frame of ``motion``, all from the same camera at the same scale (so
    the pictures can be played as an animation), each labelled with its frame and alpha."""
    w, h = (int(v) for v in size)
    _check_size(w, h)
    meshes = [_mesh_of(m) for m in motion.meshes]
    cam = camera_for(meshes, view=view, azimuth=azimuth, elevation=elevation)
    fit = _projection_fit(meshes, cam, w * supersample, h * supersample)
    reports = motion.reports()
    bounds = _bounds_2d(meshes)
    out = []
    size_pt = max(10, min(15, h // 18))
    for f, (mesh, report) in enumerate(zip(meshes, reports)):
        panels = [_down(_panel_3d(mesh, cam, w, h, supersample, fit), supersample)]
        if pattern:
            panels.append(_down(_panel_2d(mesh, _pattern_width(bounds, h), h, supersample, bounds), supersample))
        image = np.concatenate(panels, axis=1)
        if labels:
            image = _annotate(image, [(6, 4, f"frame {f}: {_alpha_label(report)}", size_pt)], legend=False)
        out.append(image)
    return out


def _alpha_label(report) -> str:
    lo, hi = getattr(report, "alpha_min_deg", None), getattr(report, "alpha_max_deg", None)
    if lo is None or hi is None:
        return ""
    return f"alpha {lo:.1f}-{hi:.1f} deg" if abs(hi - lo) >= 0.05 else f"alpha {lo:.1f} deg"


def filmstrip(motion, *, columns: int = 5, view: str = "iso", azimuth: float | None = None,
              elevation: float | None = None, size: tuple[int, int] = (320, 240), pattern: bool = False,
              supersample: int = 3, gap: int = 6) -> np.ndarray:
    """The frames of ``motion`` in a grid, ``columns`` a row, with a title and the legend."""
    pics = frames(motion, view=view, azimuth=azimuth, elevation=elevation, size=size, pattern=pattern,
                  supersample=supersample)
    ph, pw = pics[0].shape[:2]
    cols = max(1, min(columns, len(pics)))
    rows = -(-len(pics) // cols)
    top, bottom = 34, 34
    sheet = np.full((top + rows * (ph + gap) - gap + bottom, cols * (pw + gap) - gap, 3), 255, dtype=np.uint8)
    for f, pic in enumerate(pics):
        r, c = divmod(f, cols)
        y, x = top + r * (ph + gap), c * (pw + gap)
        sheet[y:y + ph, x:x + pw] = pic
    title = (f"{getattr(motion, 'name', 'motion')}: {len(pics)} frames of the fold motion"
             f" ({view}: azimuth {VIEWS.get(view, (0, 0))[0] if azimuth is None else azimuth:g},"
             f" elevation {VIEWS.get(view, (0, 0))[1] if elevation is None else elevation:g})")
    return _annotate(sheet, [(8, 8, title, 16)], legend=True)
