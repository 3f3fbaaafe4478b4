"""Developability metrics and the DevelopabilityReport.

* angle-sum error (6.19): ``2 pi - sum of the 3D corner angles`` at every
  vertex not on the outline;
* flatness (6.20): distance of a face's vertices from the plane through its
  crease edge and one ruling end (for quads exactly the thesis's measure);
* isometry: the largest ``| |p - q|_3D - |p - q|_2D |`` over every pair of
  vertices of every face (all edges and diagonals: for a quad six distances,
  which fix it up to a rigid motion; corner polygons included);
* ruling crossings (7.1): pairs of rulings of one side that cross in 2D, and
  the non-injective area: the area the faces of a side cover more than once.

A model whose 3D shape is consistent but is not the fold of its own crease
pattern (a wrong sign of tau or alpha') keeps a small angle-sum error; only
isometry and flatness see it (DESIGN.md, "The trap").
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from .mesh import Mesh

__all__ = [
    "Tolerance",
    "DevelopabilityReport",
    "angle_sum_errors",
    "face_flatness",
    "face_isometry",
    "overlap_area",
]


@dataclass(frozen=True)
class Tolerance:
    """Tolerances of the verdict; defaults from thesis 6.3.1 for a 200 mm sheet."""

    angle_rad: float = 8.7e-4     #: angle-sum error, 0.05 degrees
    flatness_mm: float = 0.1      #: quad flatness
    isometry_mm: float = 0.1      #: largest edge or diagonal length change
    crossings: int = 0            #: ruling crossings allowed


def _corner_tables(mesh: Mesh):
    o = mesh.face_offsets
    sizes = np.diff(o)
    flat = mesh.face_indices
    pos = np.arange(len(flat))
    start = np.repeat(o[:-1], sizes)
    size = np.repeat(sizes, sizes)
    prev = flat[start + (pos - start - 1) % size]
    nxt = flat[start + (pos - start + 1) % size]
    return flat, prev, nxt


def _angles(points, at, a, b):
    u = points[a] - points[at]
    v = points[b] - points[at]
    cross = np.cross(u, v)
    cross = np.linalg.norm(cross, axis=-1) if cross.ndim > 1 else np.abs(cross)
    return np.arctan2(cross, np.einsum("ij,ij->i", u, v))


def angle_sum_errors(mesh: Mesh) -> np.ndarray:
    """``2 pi - sum of corner angles`` (6.19) at each interior vertex, (V_interior,)."""
    at, prev, nxt = _corner_tables(mesh)
    ang = _angles(mesh.vertices_3d, at, prev, nxt)
    total = np.bincount(at, weights=ang, minlength=len(mesh.vertices_3d))
    return 2.0 * np.pi - total[mesh.vertex_interior]


def face_flatness(mesh: Mesh) -> np.ndarray:
    """Largest distance of a face's vertices from its plane (6.20), (F,); 0 for triangles."""
    p = mesh.vertices_3d
    tri = mesh.face_plane
    n = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    norm = np.linalg.norm(n, axis=1)
    n = n / np.where(norm > 0, norm, 1.0)[:, None]
    sizes = mesh.face_sizes
    face = np.repeat(np.arange(mesh.n_faces), sizes)
    d = np.abs(np.einsum("ij,ij->i", p[mesh.face_indices] - p[tri[face, 0]], n[face]))
    out = np.zeros(mesh.n_faces)
    np.maximum.at(out, face, d)
    return out


def _face_pairs(mesh: Mesh):
    pairs, owner = [], []
    for f, verts in enumerate(mesh.faces):
        i, j = np.triu_indices(len(verts), 1)
        pairs.append(np.c_[verts[i], verts[j]])
        owner.append(np.full(len(i), f))
    return np.concatenate(pairs), np.concatenate(owner)


def face_isometry(mesh: Mesh) -> np.ndarray:
    """Largest length change over all vertex pairs of each face, (F,), mm."""
    pairs, owner = _face_pairs(mesh)
    d3 = np.linalg.norm(mesh.vertices_3d[pairs[:, 0]] - mesh.vertices_3d[pairs[:, 1]], axis=1)
    d2 = np.linalg.norm(mesh.vertices_2d[pairs[:, 0]] - mesh.vertices_2d[pairs[:, 1]], axis=1)
    out = np.zeros(mesh.n_faces)
    np.maximum.at(out, owner, np.abs(d3 - d2))
    return out


def overlap_area(mesh: Mesh, side: str) -> float:
    """Area of the 2D pattern that the faces of ``side`` cover more than once, mm^2."""
    import shapely

    polys = [shapely.Polygon(mesh.vertices_2d[f]) for f, s in zip(mesh.faces, mesh.face_side)
             if s == side]
    polys = [p if p.is_valid else p.buffer(0) for p in polys]
    total = sum(p.area for p in polys)
    return float(max(total - shapely.union_all(polys).area, 0.0))


def _stats(values: np.ndarray) -> tuple[float, float]:
    if values.size == 0:
        return 0.0, 0.0
    a = np.abs(values)
    return float(a.mean()), float(a.max())


@dataclass(frozen=True)
class DevelopabilityReport:
    """Developability figures of one model and the verdict against its tolerances."""

    name: str
    samples: int
    angle_sum_avg: float
    angle_sum_max: float
    flatness_avg: float
    flatness_max: float
    flatness_left_avg: float
    flatness_left_max: float
    flatness_right_avg: float
    flatness_right_max: float
    isometry_max: float
    crossings: int
    crossing_area: float
    alpha_min_deg: float
    alpha_max_deg: float
    faces: int
    vertices: int
    tolerance: Tolerance = field(default_factory=Tolerance)

    @classmethod
    def from_mesh(cls, mesh: Mesh, *, name: str, samples: int, crossings: int,
                  alpha: np.ndarray, tolerance: Tolerance) -> "DevelopabilityReport":
        ang = angle_sum_errors(mesh)
        flat = face_flatness(mesh)
        sel = mesh.face_between_rulings
        left, right = sel & (mesh.face_side == "L"), sel & (mesh.face_side == "R")
        area = 0.0
        if crossings:
            area = overlap_area(mesh, "L") + overlap_area(mesh, "R")
        return cls(
            name=name,
            samples=samples,
            angle_sum_avg=_stats(ang)[0],
            angle_sum_max=_stats(ang)[1],
            flatness_avg=_stats(flat[sel])[0],
            flatness_max=float(flat.max()) if flat.size else 0.0,
            flatness_left_avg=_stats(flat[left])[0],
            flatness_left_max=_stats(flat[left])[1],
            flatness_right_avg=_stats(flat[right])[0],
            flatness_right_max=_stats(flat[right])[1],
            isometry_max=float(face_isometry(mesh).max()),
            crossings=int(crossings),
            crossing_area=area,
            alpha_min_deg=float(np.degrees(np.min(alpha))),
            alpha_max_deg=float(np.degrees(np.max(alpha))),
            faces=mesh.n_faces,
            vertices=len(mesh.vertices_2d),
            tolerance=tolerance,
        )

    @property
    def failures(self) -> list[str]:
        """One line per broken tolerance (empty when the model passes)."""
        t = self.tolerance
        out = []
        if self.angle_sum_max > t.angle_rad:
            out.append(f"angle-sum error {self.angle_sum_max:.3g} rad > {t.angle_rad:.3g} rad")
        if self.flatness_max > t.flatness_mm:
            out.append(f"flatness {self.flatness_max:.3g} mm > {t.flatness_mm:.3g} mm")
        if self.isometry_max > t.isometry_mm:
            out.append(f"isometry {self.isometry_max:.3g} mm > {t.isometry_mm:.3g} mm")
        if self.crossings > t.crossings:
            out.append(f"{self.crossings} ruling crossings > {t.crossings} allowed")
        return out

    @property
    def ok(self) -> bool:
        """True when every tolerance holds."""
        return not self.failures

    def to_dict(self) -> dict:
        """Plain JSON-ready mapping, with the verdict and failures."""
        d = asdict(self)
        d["ok"] = self.ok
        d["failures"] = self.failures
        return d

    def rows(self) -> list[tuple[str, str, str, str]]:
        """(metric, value, tolerance, verdict) rows of the text table."""
        t = self.tolerance

        def verdict(ok):
            return "ok" if ok else "FAIL"

        return [
            ("angle-sum error avg [rad]", f"{self.angle_sum_avg:.3e}", "", ""),
            ("angle-sum error max [rad]", f"{self.angle_sum_max:.3e}", f"{t.angle_rad:.3e}",
             verdict(self.angle_sum_max <= t.angle_rad)),
            ("flatness avg [mm]", f"{self.flatness_avg:.3e}", "", ""),
            ("flatness max [mm]", f"{self.flatness_max:.3e}", f"{t.flatness_mm:.3e}",
             verdict(self.flatness_max <= t.flatness_mm)),
            ("  left avg / max [mm]", f"{self.flatness_left_avg:.3e} / {self.flatness_left_max:.3e}", "", ""),
            ("  right avg / max [mm]", f"{self.flatness_right_avg:.3e} / {self.flatness_right_max:.3e}", "", ""),
            ("isometry max [mm]", f"{self.isometry_max:.3e}", f"{t.isometry_mm:.3e}",
             verdict(self.isometry_max <= t.isometry_mm)),
            ("ruling crossings", f"{self.crossings}", f"{t.crossings}",
             verdict(self.crossings <= t.crossings)),
            ("non-injective area [mm^2]", f"{self.crossing_area:.3e}", "", ""),
            ("alpha min / max [deg]", f"{self.alpha_min_deg:.3f} / {self.alpha_max_deg:.3f}", "", ""),
        ]

    def to_text(self) -> str:
        """The report as a text table for people; the same numbers as :meth:`to_dict`."""
        rows = [("metric", "value", "tolerance", "")] + self.rows()
        widths = [max(len(r[i]) for r in rows) for i in range(4)]
        lines = [f"{self.name}  (samples {self.samples}, {self.faces} faces, {self.vertices} vertices)"]
        for r in rows:
            lines.append("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
        lines.append("verdict: " + ("ok" if self.ok else "FAIL: " + "; ".join(self.failures)))
        return "\n".join(lines)
