"""The pseudo-random colour dot pattern of thesis 5.1.3 (after Scholz et al. 2005).

An ``R x C`` grid of red, green and blue dots, drawn at random from a seed and
redrawn until every 3 x 3 window of colours occurs once in the whole pattern, so
that any window found in an image names the dots it holds. Laid over a crease
pattern at a pitch (mm); dot ``(r, c)`` lies at ``origin + (c, r) * pitch`` on
the sheet (rows along +y, columns along +x, the sheet seen from the top).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import GeometryError
from ..palette import COLOUR_NAMES, CREASE_RGB, PAPER_RGB, PRINT_RGB

__all__ = ["DotPattern", "COLOUR_NAMES", "PRINT_RGB", "PAPER_RGB", "CREASE_RGB", "window_codes", "texture"]


def window_codes(colours: np.ndarray) -> np.ndarray:
    """Base-3 code of every 3 x 3 window, ``(R - 2, C - 2)`` int; digit order row-major."""
    rows, cols = colours.shape
    code = np.zeros((rows - 2, cols - 2), dtype=np.int64)
    for i in range(3):
        for j in range(3):
            code = code * 3 + colours[i:rows - 2 + i, j:cols - 2 + j]
    return code


@dataclass(frozen=True, eq=False)
class DotPattern:
    """Colours ``(R, C)`` (0 red, 1 green, 2 blue) at ``pitch`` mm from ``origin`` (mm).

    Examples
    --------
    >>> p = DotPattern.generate(rows=20, cols=20, seed=3)
    >>> p.colours.shape, p.windows_unique
    ((20, 20), True)
    """

    colours: np.ndarray
    pitch: float = 10.0
    origin: np.ndarray = None
    radius: float = 2.5
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "colours", np.asarray(self.colours, dtype=np.int64))
        origin = np.zeros(2) if self.origin is None else np.asarray(self.origin, dtype=float)
        object.__setattr__(self, "origin", origin)
        for a in (self.colours, self.origin):
            a.setflags(write=False)

    @classmethod
    def generate(cls, *, rows: int = 20, cols: int = 20, seed: int = 0, pitch: float = 10.0,
                 origin=(0.0, 0.0), radius: float | None = None, max_tries: int = 100_000) -> "DotPattern":
        """A pattern whose 3 x 3 windows are all distinct, drawn from ``seed``.

        Raises :class:`GeometryError` when the grid is smaller than 3 x 3 or no such
        pattern turns up in ``max_tries`` draws (more than 3**9 windows cannot be distinct).
        """
        if rows < 3 or cols < 3:
            raise GeometryError(f"expected at least 3 x 3 dots, got {rows} x {cols}", field="dots")
        if (rows - 2) * (cols - 2) > 3 ** 9:
            raise GeometryError(f"{rows} x {cols} dots have more 3 x 3 windows than colourings "
                                f"(3**9 = {3 ** 9})", field="dots")
        if not pitch > 0:
            raise GeometryError(f"expected a positive pitch in mm, got {pitch}", field="pitch")
        radius = 0.25 * pitch if radius is None else float(radius)
        if not 0 < radius < 0.5 * pitch:
            raise GeometryError(f"expected a dot radius in (0, pitch / 2), got {radius}", field="radius")
        rng = np.random.default_rng(seed)
        for _ in range(max_tries):
            colours = rng.integers(0, 3, size=(rows, cols))
            codes = window_codes(colours)
            if np.unique(codes).size == codes.size:
                return cls(colours, float(pitch), np.asarray(origin, dtype=float), radius, seed)
        raise GeometryError(f"no {rows} x {cols} pattern with distinct windows in {max_tries} draws "
                            f"from seed {seed}", field="seed")

    @classmethod
    def over(cls, paper, *, rows: int = 20, cols: int = 20, seed: int = 0, pitch: float | None = None,
             radius: float | None = None) -> "DotPattern":
        """A pattern centred on ``paper``'s bounding box; the pitch fills it by default."""
        xmin, ymin, xmax, ymax = paper.bounds
        if pitch is None:
            pitch = min((xmax - xmin) / cols, (ymax - ymin) / rows)
        centre = np.array([xmin + xmax, ymin + ymax]) / 2
        origin = centre - pitch * np.array([cols - 1, rows - 1]) / 2
        return cls.generate(rows=rows, cols=cols, seed=seed, pitch=pitch, origin=origin, radius=radius)

    @property
    def shape(self) -> tuple[int, int]:
        return self.colours.shape

    @cached_property
    def positions(self) -> np.ndarray:
        """Dot centres on the sheet, ``(R, C, 2)`` mm."""
        rows, cols = self.shape
        r, c = np.mgrid[0:rows, 0:cols]
        return self.origin + self.pitch * np.stack([c, r], axis=-1).astype(float)

    @cached_property
    def codes(self) -> np.ndarray:
        """:func:`window_codes` of this pattern, ``(R - 2, C - 2)``."""
        return window_codes(self.colours)

    @property
    def windows_unique(self) -> bool:
        return bool(np.unique(self.codes).size == self.codes.size)

    @cached_property
    def window_index(self) -> dict[int, tuple[int, int]]:
        """Code -> centre dot ``(r, c)`` of the window with that code."""
        rr, cc = np.nonzero(np.ones_like(self.codes, dtype=bool))
        return {int(k): (int(r) + 1, int(c) + 1) for k, r, c in zip(self.codes.ravel(), rr, cc)}

    def to_dict(self) -> dict:
        return {"rows": self.shape[0], "cols": self.shape[1], "seed": self.seed, "pitch_mm": self.pitch,
                "origin_mm": self.origin.tolist(), "radius_mm": self.radius,
                "colours": self.colours.tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> "DotPattern":
        return cls(np.asarray(d["colours"]), float(d["pitch_mm"]), np.asarray(d["origin_mm"]),
                   float(d["radius_mm"]), int(d.get("seed", 0)))


def texture(pattern: DotPattern, mesh, paper, *, px_per_mm: float = 8.0):
    """The printed sheet as an RGB image (float, 0-255) and its placement.

    Returns ``(image (H, W, 3), to_pixel)`` where ``to_pixel(p (..., 2)) -> (..., 2)``
    maps sheet mm to image pixel coordinates (x right, y down; pixel centres at
    integers). Dots inside the outline, crease lines (0.5 mm) over them; the paper
    outside the outline is left white.
    """
    import cv2

    xmin, ymin, xmax, ymax = paper.bounds
    w = int(np.ceil((xmax - xmin) * px_per_mm)) + 1
    h = int(np.ceil((ymax - ymin) * px_per_mm)) + 1

    def to_pixel(p):
        p = np.asarray(p, dtype=float)
        return np.stack([(p[..., 0] - xmin) * px_per_mm, (ymax - p[..., 1]) * px_per_mm], axis=-1)

    shift = 4  # fixed-point bits of cv2's anti-aliased drawing
    scale = float(1 << shift)
    image = np.empty((h, w, 3), dtype=np.uint8)
    image[:] = PAPER_RGB.astype(np.uint8)
    inside = paper.contains(pattern.positions.reshape(-1, 2)).reshape(pattern.shape)
    centres = np.round(to_pixel(pattern.positions) * scale).astype(np.int64)
    r = int(round(pattern.radius * px_per_mm * scale))
    for (i, j) in zip(*np.nonzero(inside)):
        colour = tuple(int(v) for v in PRINT_RGB[pattern.colours[i, j]])
        cv2.circle(image, (int(centres[i, j, 0]), int(centres[i, j, 1])), r, colour, -1,
                   cv2.LINE_AA, shift)
    crease = np.isin(mesh.edge_assignment, ("M", "V"))
    ends = np.round(to_pixel(mesh.vertices_2d[mesh.edges[crease]]) * scale).astype(np.int64)
    thick = max(1, int(round(0.5 * px_per_mm)))
    for a, b in ends:
        cv2.line(image, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])),
                 tuple(int(v) for v in CREASE_RGB), thick, cv2.LINE_AA, shift)
    return image.astype(float), to_pixel
