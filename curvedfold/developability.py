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

from dataclasses import asdict, dataclass, field

import numpy as np

from .geometry import cross
from .mesh import Mesh
from .segments import cross2, intersection_params
from .strips import Strips

__all__ = [
    "strip_figures",
    "strip_face_figures",
    "crossing_areas",
    "ring_figures",
    "face_figures",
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


def _corner_angles(g: np.ndarray, at: np.ndarray, prev: np.ndarray, nxt: np.ndarray) -> np.ndarray:
    """Corner angles in [0, pi] at points ``g[:, at]`` of coordinates ``g (d, M)`` (d = 2 or 3)
    between the edges to ``g[:, prev]`` and ``g[:, nxt]``."""
    p = g[:, at]
    u, w = g[:, prev] - p, g[:, nxt] - p
    if len(g) == 2:
        c = np.abs(u[0] * w[1] - u[1] * w[0])
        dot = u[0] * w[0] + u[1] * w[1]
    else:
        cx = u[1] * w[2] - u[2] * w[1]
        cy = u[2] * w[0] - u[0] * w[2]
        cz = u[0] * w[1] - u[1] * w[0]
        c = np.sqrt(cx * cx + cy * cy + cz * cz)
        dot = u[0] * w[0] + u[1] * w[1] + u[2] * w[2]
    return np.arctan2(c, dot)


def face_figures(v2: np.ndarray, v3: np.ndarray, groups, plane: np.ndarray, at: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The developability figures of polygon faces: the one implementation behind the mesh
    functions (:func:`ring_figures`) and :func:`strip_figures` (a batch is its members'
    faces one after another).

    Parameters
    ----------
    v2 (V, 2), v3 (V, 3) : the pattern and the folded state
    groups : ``(faces, rings)`` pairs, the faces of one size s together: face numbers
        (F_s,) and their vertices (F_s, s) in ring order, s >= 3
    plane (F, 3) : three vertices of each face that define its plane for (6.20)
    at (V,) : bool, the vertices whose angle sums are wanted (the others' corners are skipped)

    Returns
    -------
    excess (V,) : sum of a vertex's 2D corner angles minus the sum of its 3D ones (6.19), rad;
        0 where ``at`` is False
    flatness (F,) : largest distance of a face's vertices from its plane (6.20), mm
    isometry (F,) : largest ``| |p - q|_3D - |p - q|_2D |`` over every vertex pair of a face, mm

    Coordinates are gathered component by component, ``(d, F_s, s)``, so that every step
    runs over contiguous rows.
    """
    n_f, n_v = len(plane), len(v3)
    c2, c3 = np.ascontiguousarray(v2.T), np.ascontiguousarray(v3.T)
    flatness, isometry = np.zeros(n_f), np.zeros(n_f)
    where, angle = [], []
    p0 = c3[:, plane[:, 0]]
    normal = cross((c3[:, plane[:, 1]] - p0).T, (c3[:, plane[:, 2]] - p0).T).T
    norm = np.sqrt(normal[0] ** 2 + normal[1] ** 2 + normal[2] ** 2)
    normal = normal / np.where(norm > 0, norm, 1.0)
    for fs, ring in groups:
        s = ring.shape[1]
        g2, g3 = c2[:, ring], c3[:, ring]                            # (d, F_s, s)
        rel = g3 - p0[:, fs, None]
        n_s = normal[:, fs, None]
        flatness[fs] = np.abs(rel[0] * n_s[0] + rel[1] * n_s[1] + rel[2] * n_s[2]).max(-1)
        worst = np.zeros(len(fs))
        for i, j in zip(*np.triu_indices(s, 1)):       # every vertex pair: edges and diagonals
            e3, e2 = g3[:, :, i] - g3[:, :, j], g2[:, :, i] - g2[:, :, j]
            d3 = np.sqrt(e3[0] * e3[0] + e3[1] * e3[1] + e3[2] * e3[2])
            np.maximum(worst, np.abs(d3 - np.sqrt(e2[0] * e2[0] + e2[1] * e2[1])), out=worst)
        isometry[fs] = worst
        wanted = at[ring].ravel()
        k = np.flatnonzero(wanted)
        f, c = np.divmod(k, s)
        prev, nxt = f * s + (c - 1) % s, f * s + (c + 1) % s
        where.append(ring.ravel()[k])
        angle.append(_corner_angles(g2.reshape(2, -1), k, prev, nxt)
                     - _corner_angles(g3.reshape(3, -1), k, prev, nxt))
    excess = (np.bincount(np.concatenate(where), weights=np.concatenate(angle), minlength=n_v)
              if where else np.zeros(n_v))
    return excess, flatness, isometry


def ring_figures(v2: np.ndarray, v3: np.ndarray, indices: np.ndarray, offsets: np.ndarray,
                 plane: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`face_figures` of faces given as rings in shapely's ragged layout
    (``indices``, ``offsets (F + 1,)``), as a :class:`Mesh` holds them."""
    sizes = np.diff(offsets)
    groups = []
    for s in np.unique(sizes):
        fs = np.flatnonzero(sizes == s)
        groups.append((fs, indices[offsets[fs][:, None] + np.arange(s)]))
    return face_figures(v2, v3, groups, plane, at)


def _mesh_rings(mesh: Mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(excess, flatness, isometry) of :func:`ring_figures` for a mesh (cached on it)."""
    cache = mesh.__dict__.get("_ring_figures")
    if cache is None:
        cache = ring_figures(mesh.vertices_2d, mesh.vertices_3d, mesh.face_indices, mesh.face_offsets,
                             mesh.face_plane, np.asarray(mesh.vertex_interior, dtype=bool))
        object.__setattr__(mesh, "_ring_figures", cache)
    return cache


def angle_sum_errors(mesh: Mesh) -> np.ndarray:
    """Angle-sum error (6.19) at each interior vertex, (V_interior,).

    ``sum of 2D corner angles - sum of 3D corner angles``; both measured between
    a corner's two edges (in [0, pi]), so a reflex corner of a merged flat face
    (rectification) compares like with like. Where every corner is convex the 2D
    sum is 2 pi and this is the thesis's ``2 pi - sum``.
    """
    return _mesh_rings(mesh)[0][mesh.vertex_interior]


def face_flatness(mesh: Mesh) -> np.ndarray:
    """Largest distance of a face's vertices from its plane (6.20), (F,); 0 for triangles."""
    return _mesh_rings(mesh)[1]


def face_isometry(mesh: Mesh) -> np.ndarray:
    """Largest length change over all vertex pairs of each face, (F,), mm."""
    return _mesh_rings(mesh)[2]


def crossing_areas(o0, y0, o1, y1, use) -> np.ndarray:
    """Eq. (7.1), the one Cost_A kernel: for neighbouring rulings ``o0 -> y0`` and
    ``o1 -> y1`` (2D, ``(..., 2)``) that cross at ``I`` (where ``use``), the area of the
    triangle ``I y0 y1``; 0 elsewhere, (...). Cost_A is their sum."""
    d0, d1 = y0 - o0, y1 - o1
    t, u, den = intersection_params(o0, d0, o1, d1)
    hit = use & (np.abs(den) > 1e-300) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
    i = o0 + np.where(hit, t, 0.0)[..., None] * d0
    area = 0.5 * np.abs(cross2(y0 - i, y1 - i))
    return np.where(hit, area, 0.0)


def _cost_a(st: Strips, P2: np.ndarray, Q2: np.ndarray) -> np.ndarray:
    """Cost_A, Eq. (7.1): the areas of the triangles I Y_i Y_i+1 of neighbouring rulings
    that cross at I, summed over both sides, (...)."""
    o0, o1 = P2[..., None, :-1, :], P2[..., None, 1:, :]
    y0, y1 = Q2[..., :-1, :], Q2[..., 1:, :]
    p = np.arange(st.n_path - 1)
    spokes = (p > st.a[..., None]) & (p + 1 < st.b[..., None] + 2)  # both are rulings
    return crossing_areas(o0, y0, o1, y1, spokes[..., None, :]).sum(axis=(-2, -1))


def _add_paper_corners(st: Strips, flatness, isometry, sizes, normal) -> None:
    """Add the paper corners to the faces that hold them, in place: a corner's pairs with
    the face's quad vertices and with the face's other corners (isometry), its height over
    the face's plane (flatness), and one more vertex in the face's size. A ring's figure is
    the largest over its pairs and vertices, so these maxima with the quad's are the ring's
    figures exactly. ``normal`` (3, ..., 2, N+1): the faces' unit normals."""
    held = st.corner_side >= 0                                                           # (..., C)
    if not held.any():
        return
    shape, n1, n_c = st.batch_shape, st.samples + 1, held.shape[-1]
    side, face = np.where(held, st.corner_side, 0), st.corner_face
    quad = st.face_slots[side, face].reshape(shape + (n_c * 4, 1))                      # their quads
    q2 = np.take_along_axis(st.x2d, quad, -2).reshape(shape + (n_c, 4, 2))
    q3 = np.take_along_axis(st.x3d, quad, -2).reshape(shape + (n_c, 4, 3))
    c2, c3 = st.x2d[..., st.corner(0):, :], st.x3d[..., st.corner(0):, :]               # (..., C, d)

    def iso(e2, e3):
        d3 = np.sqrt(e3[..., 0] * e3[..., 0] + e3[..., 1] * e3[..., 1] + e3[..., 2] * e3[..., 2])
        return np.abs(d3 - np.sqrt(e2[..., 0] * e2[..., 0] + e2[..., 1] * e2[..., 1]))

    worst = iso(c2[..., None, :] - q2, c3[..., None, :] - q3).max(-1)                   # (..., C)
    row = side * n1 + face                                                               # face of each corner
    together = (held[..., :, None] & held[..., None, :] & (row[..., :, None] == row[..., None, :])
                & ~np.eye(n_c, dtype=bool))
    if together.any():
        pair = iso(c2[..., :, None, :] - c2[..., None, :, :], c3[..., :, None, :] - c3[..., None, :, :])
        worst = np.maximum(worst, np.where(together, pair, 0.0).max(-1))
    n = np.moveaxis(normal.reshape((3,) + shape + (2 * n1,)), 0, -1)                     # (..., 2(N+1), 3)
    n = np.take_along_axis(n, row[..., None], -2)                                        # (..., C, 3)
    o = np.take_along_axis(st.x3d, face[..., None], -2)                                  # P_f (the plane's origin)
    rel = c3 - o
    height = np.abs(rel[..., 0] * n[..., 0] + rel[..., 1] * n[..., 1] + rel[..., 2] * n[..., 2])
    members = int(np.prod(shape, dtype=int))
    at = (np.arange(members).reshape(shape + (1,)) * (2 * n1) + row)[held]
    np.maximum.at(isometry.reshape(-1), at, worst[held])
    np.maximum.at(flatness.reshape(-1), at, height[held])
    np.add.at(sizes.reshape(-1), at, 1)


def _corner(u0, u1, u2, w0, w1, w2):
    """Corner angles between edge vectors ``u`` and ``w`` by components (2D when the third
    components are None), as :func:`_corner_angles` computes them."""
    if u2 is None:
        return np.arctan2(np.abs(u0 * w1 - u1 * w0), u0 * w0 + u1 * w1)
    cx = u1 * w2 - u2 * w1
    cy = u2 * w0 - u0 * w2
    cz = u0 * w1 - u1 * w0
    return np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), u0 * w0 + u1 * w1 + u2 * w2)


def strip_face_figures(st: Strips) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`face_figures` of every member of ``st`` read off its fixed slots.

    The faces of a strip are quads ``[P_f, P_f+1, Q_f+1, Q_f]`` of consecutive path slots
    and spoke ends (an end face's repeated S or E adds only zero-length pairs), so every
    figure is a slice of the slot arrays: no gathered rings. The few faces that hold paper
    corners get their isometry and flatness from :func:`face_figures` on their rings, and
    the angle sums are added in the order :func:`face_figures` adds them (faces by size,
    then in face order), so the figures are the same numbers, bit for bit, as those of
    :meth:`Strips.mesh`.

    Returns
    -------
    excess (..., N+2) : angle-sum error (6.19) at the path slots (meaningful at a+1 .. b+1)
    flatness, isometry (..., 2, N+1) : per face slot [side, f]; 0 for inactive slots
    """
    shape, n1, n_path = st.batch_shape, st.samples + 1, st.n_path
    c2 = np.moveaxis(st.x2d, -1, 0)                         # (d, ..., V) views
    c3 = np.moveaxis(st.x3d, -1, 0)
    p2, p3 = c2[..., :n_path], c3[..., :n_path]             # (d, ..., N+2)
    q2 = c2[..., n_path: 3 * n_path].reshape((2,) + shape + (2, n_path))   # (d, ..., side, N+2)
    q3 = c3[..., n_path: 3 * n_path].reshape((3,) + shape + (2, n_path))
    p2s, p3s = p2[..., None, :], p3[..., None, :]

    def iso(x3, y3, x2, y2):
        e3, e2 = x3 - y3, x2 - y2
        d3 = np.sqrt(e3[0] * e3[0] + e3[1] * e3[1] + e3[2] * e3[2])
        return np.abs(d3 - np.sqrt(e2[0] * e2[0] + e2[1] * e2[1]))

    crease = iso(p3[..., :-1], p3[..., 1:], p2[..., :-1], p2[..., 1:])[..., None, :]      # (..., 1, N+1)
    spoke = iso(p3s, q3, p2s, q2)                                                        # (..., 2, N+2)
    outer = iso(q3[..., :-1], q3[..., 1:], q2[..., :-1], q2[..., 1:])
    diag0 = iso(p3s[..., :-1], q3[..., 1:], p2s[..., :-1], q2[..., 1:])
    diag1 = iso(p3s[..., 1:], q3[..., :-1], p2s[..., 1:], q2[..., :-1])
    isometry = np.maximum(np.maximum(np.maximum(crease, spoke[..., :-1]), np.maximum(spoke[..., 1:], outer)),
                          np.maximum(diag0, diag1))

    # flatness (6.20): the plane through the crease edge and Q_f (Q_f+1 for the first face)
    f = np.arange(n1)
    later = f > st.a[..., None, None]                                                    # (..., 1, N+1)
    o = p3s[..., :-1]
    u = p3s[..., 1:] - o
    v = np.where(later, q3[..., :-1], q3[..., 1:]) - o
    normal = np.stack([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])
    norm = np.sqrt(normal[0] ** 2 + normal[1] ** 2 + normal[2] ** 2)
    normal = normal / np.where(norm > 0, norm, 1.0)

    def height(x):
        rel = x - o
        return np.abs(rel[0] * normal[0] + rel[1] * normal[1] + rel[2] * normal[2])

    flatness = np.maximum(np.maximum(height(o), height(p3s[..., 1:])),
                          np.maximum(height(q3[..., 1:]), height(q3[..., :-1])))

    active = (f >= st.a[..., None, None]) & (f <= st.b[..., None, None] + 1)
    isometry = np.where(active, isometry, 0.0)
    flatness = np.where(active, flatness, 0.0)
    sizes = np.where(active, 4 - ((f == st.a[..., None, None]) | (f == st.b[..., None, None] + 1)), 0)
    sizes = np.broadcast_to(sizes, shape + (2, n1)).copy()

    _add_paper_corners(st, flatness, isometry, sizes, normal)

    # angle sums (6.19) at the crease vertices: the corners of the faces before and after
    back2, back3 = p2[..., :-2] - p2[..., 1:-1], p3[..., :-2] - p3[..., 1:-1]            # P_p-1 - P_p
    fwd2, fwd3 = p2[..., 2:] - p2[..., 1:-1], p3[..., 2:] - p3[..., 1:-1]                # P_p+1 - P_p
    r2 = q2[..., 1:-1] - p2s[..., 1:-1]                                                  # Q_p - P_p
    r3 = q3[..., 1:-1] - p3s[..., 1:-1]

    def excess(e2, e3):
        e2, e3 = e2[:, ..., None, :], e3[:, ..., None, :]
        return (_corner(e2[0], e2[1], None, r2[0], r2[1], None)
                - _corner(e3[0], e3[1], e3[2], r3[0], r3[1], r3[2]))

    back, fwd = excess(back2, back3), excess(fwd2, fwd3)                                 # (..., 2, N)
    terms = [back[..., 0, :], fwd[..., 0, :], back[..., 1, :], fwd[..., 1, :]]           # face order
    total = ((terms[0] + terms[1]) + terms[2]) + terms[3]
    fsize = np.stack([sizes[..., 0, :-1], sizes[..., 0, 1:], sizes[..., 1, :-1], sizes[..., 1, 1:]], -1)
    mixed = np.flatnonzero((fsize != fsize[..., :1]).any(-1))
    if len(mixed):       # faces of different sizes: face_figures adds the smaller faces' first
        t = np.stack([x.ravel()[mixed] for x in terms], -1)
        t = np.take_along_axis(t, np.argsort(fsize.reshape(-1, 4)[mixed], axis=-1, kind="stable"), -1)
        flat_total = total.reshape(-1)
        flat_total[mixed] = ((t[:, 0] + t[:, 1]) + t[:, 2]) + t[:, 3]
    out = np.zeros(shape + (n_path,))
    out[..., 1:-1] = total
    return out, flatness, isometry


def strip_figures(st: Strips) -> dict[str, np.ndarray]:
    """Developability figures of every member of ``st``, each an array of the batch shape.

    :func:`strip_face_figures` of every member at once: the same numbers as
    :func:`angle_sum_errors`, :func:`face_flatness` and :func:`face_isometry` on
    :meth:`Strips.mesh`.
    """
    shape = st.batch_shape
    n1 = st.samples + 1
    excess, face_flat, face_iso = strip_face_figures(st)
    f = np.arange(n1)
    rows = np.broadcast_to((f >= st.a[..., None, None]) & (f <= st.b[..., None, None] + 1), shape + (2, n1))

    # angle sums at the crease vertices on the paper (path slots a+1 .. b+1)
    p = np.arange(1, st.n_path - 1)
    interior = (p >= st.a[..., None] + 1) & (p <= st.b[..., None] + 1)
    ang = np.where(interior, np.abs(excess[..., 1: st.n_path - 1]), 0.0)

    def mean_max(values, mask):
        count = mask.sum(axis=tuple(range(len(shape), mask.ndim)))
        axes = tuple(range(len(shape), values.ndim))
        vals = np.where(mask, values, 0.0)
        return vals.sum(axis=axes) / np.maximum(count, 1), vals.max(axis=axes, initial=0.0)

    between = rows & (f > st.a[..., None, None]) & (f < st.b[..., None, None] + 1)
    sides = np.arange(2)
    ang_avg, ang_max = mean_max(ang, interior)
    P2 = st.x2d[..., : st.n_path, :]
    Q2 = np.stack([st.x2d[..., st.n_path: 2 * st.n_path, :], st.x2d[..., 2 * st.n_path: 3 * st.n_path, :]], -3)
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
