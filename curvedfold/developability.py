"""Developability metrics and the DevelopabilityReport.

* angle-sum error (6.19): ``2 pi - sum of the 3D corner angles`` at every
  vertex not on the outline;
* flatness (6.20): distance of a face's vertices from the plane through its
  crease edge and one ruling end (for quads exactly the thesis's measure);
* isometry: the largest ``| |p - q|_3D - |p - q|_2D |`` over every pair of
  vertices of every face (all edges and diagonals: for a quad six distances,
  which fix it up to a rigid motion; corner polygons included);
* ruling crossings (7.1): pairs of rulings of one side that cross in 2D, and
  the non-injective area Cost_A of (7.1): for every two neighbouring rulings
  that cross at I, the area of the triangle I Y_i Y_i+1 of their ends.

A model whose 3D shape is consistent but is not the fold of its own crease
pattern (a wrong sign of tau or alpha') keeps a small angle-sum error; only
isometry and flatness see it (DESIGN.md, "The trap").
"""

from __future__ import annotations

import functools
from dataclasses import asdict, dataclass, field

import numpy as np

from .geometry import cross
from .mesh import Mesh
from .segments import cross2, intersection_params
from .strips import Strips

__all__ = [
    "strip_figures",
    "Tolerance",
    "DevelopabilityReport",
    "angle_sum_errors",
    "face_flatness",
    "face_isometry",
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
    if u.shape[-1] == 2:
        c = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    else:
        c = np.linalg.norm(cross(u, v), axis=-1)
    return np.arctan2(c, np.einsum("ij,ij->i", u, v))


def angle_sum_errors(mesh: Mesh) -> np.ndarray:
    """Angle-sum error (6.19) at each interior vertex, (V_interior,).

    ``sum of 2D corner angles - sum of 3D corner angles``; both measured between
    a corner's two edges (in [0, pi]), so a reflex corner of a merged flat face
    (rectification) compares like with like. Where every corner is convex the 2D
    sum is 2 pi and this is the thesis's ``2 pi - sum``.
    """
    at, prev, nxt = _corner_tables(mesh)
    ang3 = _angles(mesh.vertices_3d, at, prev, nxt)
    ang2 = _angles(mesh.vertices_2d, at, prev, nxt)
    n = len(mesh.vertices_3d)
    total = np.bincount(at, weights=ang2, minlength=n) - np.bincount(at, weights=ang3, minlength=n)
    return total[mesh.vertex_interior]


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


def _gather(v: np.ndarray, slots: np.ndarray) -> np.ndarray:
    """``v[..., slots, :]`` for a slot array of any shape."""
    return np.take(v, slots, axis=-2)


def _dot(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    return sum(u[..., i] * w[..., i] for i in range(u.shape[-1]))


def _length(u: np.ndarray) -> np.ndarray:
    return np.sqrt(_dot(u, u))


def _angle(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    return np.arctan2(_length(cross(u, w)), _dot(u, w))


_PAIRS = np.array([(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)])


def _cost_a(st: Strips, P2: np.ndarray, Q2: np.ndarray) -> np.ndarray:
    """Cost_A (7.1): the areas of the triangles I Y_i Y_i+1 of neighbouring rulings that
    cross at I, summed over both sides, (...)."""
    o0, o1 = P2[..., None, :-1, :], P2[..., None, 1:, :]
    y0, y1 = Q2[..., :-1, :], Q2[..., 1:, :]
    d0, d1 = y0 - o0, y1 - o1
    t, u, den = intersection_params(o0, d0, o1, d1)
    p = np.arange(st.n_path - 1)
    spokes = (p > st.a[..., None]) & (p + 1 < st.b[..., None] + 2)  # both are rulings
    hit = spokes[..., None, :] & (np.abs(den) > 1e-300) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
    i = o0 + np.where(hit, t, 0.0)[..., None] * d0
    area = 0.5 * np.abs(cross2(y0 - i, y1 - i))
    return np.where(hit, area, 0.0).sum(axis=(-2, -1))


def strip_figures(st: Strips) -> dict[str, np.ndarray]:
    """Developability figures of every member of ``st``, each an array of the batch shape.

    The same quantities as :func:`angle_sum_errors`, :func:`face_flatness` and
    :func:`face_isometry` on :meth:`Strips.mesh`, computed on the fixed slots
    for all members at once.
    """
    shape = st.batch_shape
    n1 = st.samples + 1
    v2, v3 = st.x2d, st.x3d
    active = np.broadcast_to(st.face_active[..., None, :], shape + (2, n1))
    f = np.arange(n1)
    between = active & (f > st.a[..., None, None]) & (f < st.b[..., None, None] + 1)

    # isometry: every edge and diagonal of the quads, each computed once
    P3, P2 = v3[..., : st.n_path, :], v2[..., : st.n_path, :]
    Q3 = np.stack([_gather(v3, st.left(np.arange(st.n_path))), _gather(v3, st.right(np.arange(st.n_path)))], -3)
    Q2 = np.stack([_gather(v2, st.left(np.arange(st.n_path))), _gather(v2, st.right(np.arange(st.n_path)))], -3)
    P3s, P2s = P3[..., None, :, :], P2[..., None, :, :]

    def err(u3, u2):
        return np.abs(_length(u3) - _length(u2))

    e_crease = err(P3[..., 1:, :] - P3[..., :-1, :], P2[..., 1:, :] - P2[..., :-1, :])[..., None, :]
    e_rule = err(Q3 - P3s, Q2 - P2s)
    face_iso = functools.reduce(np.maximum, [
        e_crease, e_rule[..., :-1], e_rule[..., 1:],
        err(Q3[..., 1:, :] - Q3[..., :-1, :], Q2[..., 1:, :] - Q2[..., :-1, :]),
        err(Q3[..., 1:, :] - P3s[..., :-1, :], Q2[..., 1:, :] - P2s[..., :-1, :]),
        err(Q3[..., :-1, :] - P3s[..., 1:, :], Q2[..., :-1, :] - P2s[..., 1:, :]),
    ])
    face_iso = np.where(active, face_iso, 0.0)

    # flatness: distance of the quad's vertices from the plane through the crease edge
    # and one spoke end (Q_f, or Q_f+1 in the start face, where Q_f is S itself)
    start = (f == st.a[..., None, None])[..., None]
    edge = (P3[..., 1:, :] - P3[..., :-1, :])[..., None, :, :]
    third = np.where(start, Q3[..., 1:, :], Q3[..., :-1, :]) - P3s[..., :-1, :]
    normal = cross(edge, third)
    norm = _length(normal)[..., None]
    normal = normal / np.where(norm > 0, norm, 1.0)
    p0 = np.broadcast_to(P3s[..., :-1, :], normal.shape)
    dist = np.maximum(np.abs(_dot(Q3[..., 1:, :] - p0, normal)), np.abs(_dot(Q3[..., :-1, :] - p0, normal)))
    face_flat = np.where(active, dist, 0.0)

    # corners: isometry to their face's vertices and to each other, distance from its plane
    n_c = st.corner_side.shape[-1]
    if n_c:
        used = st.corner_side >= 0
        side = np.clip(st.corner_side, 0, 1)
        c3 = v3[..., 3 * st.n_path:, :]
        c2 = v2[..., 3 * st.n_path:, :]
        idx = (side * n1 + st.corner_face)                 # face id, (..., C)
        slots = st.face_slots[side, st.corner_face]          # (..., C, 4)
        cq3 = np.take_along_axis(v3[..., None, :, :], slots[..., None], -2)
        cq2 = np.take_along_axis(v2[..., None, :, :], slots[..., None], -2)
        e_face = np.abs(np.linalg.norm(c3[..., None, :] - cq3, axis=-1)
                        - np.linalg.norm(c2[..., None, :] - cq2, axis=-1)).max(-1)
        same = (idx[..., :, None] == idx[..., None, :]) & used[..., :, None] & used[..., None, :]
        e_cc = np.abs(np.linalg.norm(c3[..., :, None, :] - c3[..., None, :, :], axis=-1)
                      - np.linalg.norm(c2[..., :, None, :] - c2[..., None, :, :], axis=-1))
        e_corner = np.where(used, np.maximum(e_face, np.where(same, e_cc, 0.0).max(-1)), 0.0)
        cp0 = np.take_along_axis(p0.reshape(shape + (2 * n1, 3)), idx[..., None], -2)
        cn = np.take_along_axis(normal.reshape(shape + (2 * n1, 3)), idx[..., None], -2)
        c_flat = np.where(used, np.abs(np.einsum("...i,...i->...", c3 - cp0, cn)), 0.0)
        lead = np.arange(int(np.prod(shape, dtype=int))).reshape(shape + (1,)) * (2 * n1)
        flat_iso = face_iso.reshape(-1).copy()
        flat_fl = face_flat.reshape(-1).copy()
        np.maximum.at(flat_iso, (lead + idx).reshape(-1), e_corner.reshape(-1))
        np.maximum.at(flat_fl, (lead + idx).reshape(-1), c_flat.reshape(-1))
        face_iso = flat_iso.reshape(face_iso.shape)
        face_flat = flat_fl.reshape(face_flat.shape)

    # angle sums at the crease vertices on the paper (path slots a+1 .. b+1)
    P = v3[..., : st.n_path, :]
    lo, hi = [], []
    for q in (st.left, st.right):
        Q = _gather(v3, q(np.arange(st.n_path)))
        lo.append(_angle(P[..., 1:, :] - P[..., :-1, :], Q[..., :-1, :] - P[..., :-1, :]))
        hi.append(_angle(P[..., :-1, :] - P[..., 1:, :], Q[..., 1:, :] - P[..., 1:, :]))
    # at path slot p: faces p (angle at its P_p) and p - 1 (angle at its P_p)
    total = sum(lo_[..., 1:] + hi_[..., :-1] for lo_, hi_ in zip(lo, hi))  # slots 1 .. N
    p = np.arange(1, st.n_path - 1)
    interior = (p >= st.a[..., None] + 1) & (p <= st.b[..., None] + 1)
    ang = np.where(interior, np.abs(2.0 * np.pi - total), 0.0)

    def mean_max(values, mask):
        count = mask.sum(axis=tuple(range(len(shape), mask.ndim)))
        axes = tuple(range(len(shape), values.ndim))
        vals = np.where(mask, values, 0.0)
        return vals.sum(axis=axes) / np.maximum(count, 1), vals.max(axis=axes, initial=0.0)

    sides = np.arange(2)
    ang_avg, ang_max = mean_max(ang, interior)
    cost_a = _cost_a(st, P2, Q2)
    fl_avg, _ = mean_max(face_flat, between)
    left_avg, left_max = mean_max(face_flat, between & (sides == 0)[:, None])
    right_avg, right_max = mean_max(face_flat, between & (sides == 1)[:, None])
    k = np.arange(st.samples)
    on = (k >= st.a[..., None]) & (k <= st.b[..., None])
    return {
        "angle_sum_avg": ang_avg, "angle_sum_max": ang_max,
        "flatness_avg": fl_avg, "flatness_max": face_flat.max(axis=(-2, -1)),
        "flatness_left_avg": left_avg, "flatness_left_max": left_max,
        "flatness_right_avg": right_avg, "flatness_right_max": right_max,
        "isometry_max": face_iso.max(axis=(-2, -1)),
        "crossings": st.crossings,
        "crossing_area": cost_a,
        "rulings_across_crease": st.stray,
        "alpha_min_deg": np.degrees(np.where(on, st.alpha, np.inf).min(-1)),
        "alpha_max_deg": np.degrees(np.where(on, st.alpha, -np.inf).max(-1)),
    }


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
    rulings_across_crease: int
    undefined_rulings: int      #: samples where rulings are undefined or along the crease
    undefined_at: str           #: where, as arc-length stretches ("" when none)
    crossing_area: float
    alpha_min_deg: float
    alpha_max_deg: float
    faces: int
    vertices: int
    tolerance: Tolerance = field(default_factory=Tolerance)
    collisions: int | None = None  #: colliding face pairs; None where not checked
    exact_deviation_mm: float | None = None  #: exact construction: largest distance to the analytic mesh
    exact_margin: float | None = None  #: exact construction: smallest cone margin (see curvedfold.exact)

    @classmethod
    def from_row(cls, row: dict, *, name: str, samples: int, tolerance: Tolerance):
        """The report of one member from its row of :func:`strip_figures`' values."""
        row = dict(row)
        ints = {k: int(row.pop(k)) for k in ("crossings", "rulings_across_crease", "undefined_rulings",
                                             "faces", "vertices")}
        return cls(name=name, samples=samples, tolerance=tolerance, undefined_at=str(row.pop("undefined_at")),
                   **ints, **{k: float(v) for k, v in row.items()})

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
        if self.rulings_across_crease:
            out.append(f"{self.rulings_across_crease} rulings cross the crease")
        if self.undefined_rulings:
            out.append(f"rulings undefined or along the crease at s = {self.undefined_at}"
                       " (an inflection: not developable there; rectify the crease)")
        if self.collisions:
            out.append(f"{self.collisions} pairs of faces pass through each other")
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
            ("rulings across the crease", f"{self.rulings_across_crease}", "0",
             verdict(self.rulings_across_crease == 0)),
            ("undefined rulings (samples)", f"{self.undefined_rulings}", "0",
             verdict(self.undefined_rulings == 0)),
            ("self-collisions (face pairs)", "not checked" if self.collisions is None
             else f"{self.collisions}", "0", "" if self.collisions is None
             else verdict(self.collisions == 0)),
            *([("exact: distance to analytic [mm]", f"{self.exact_deviation_mm:.3e}", "", ""),
               ("exact: smallest cone margin", f"{self.exact_margin:.3e}", "", "")]
              if self.exact_deviation_mm is not None else []),
            ("non-injective area, Cost_A (7.1) [mm^2]", f"{self.crossing_area:.3e}", "", ""),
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
