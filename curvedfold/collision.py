"""Self-collision: faces of a folded mesh that pass through each other (thesis 10.2).

Broad phase: axis-aligned boxes of the mesh's triangles, sort and sweep along
the axis of largest extent, then the other two axes. Narrow phase: the
separating-axis test for two triangles, vectorised over the candidate pairs,
with the two normals, the nine edge-edge cross products and the six in-plane
edge normals as axes (the last make coplanar and nearly coplanar pairs exact).
Two triangles collide when no axis separates them by more than ``tol``: a
pair that only touches does not count. Faces that share a vertex are
neighbours, not collisions, and two triangles of one face are never tested.
"""

from __future__ import annotations

import numpy as np

from .geometry import cross
from .mesh import Mesh

__all__ = ["triangle_pairs_overlapping", "self_intersections"]


def _candidate_pairs(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Index pairs (i < j) of boxes (M, 3) that overlap on every axis."""
    m = len(lo)
    if m < 2:
        return np.zeros((0, 2), dtype=np.int64)
    axis = int(np.argmax(hi.max(0) - lo.min(0)))
    order = np.argsort(lo[:, axis], kind="stable")
    lo_s, hi_s = lo[order], hi[order]
    end = np.searchsorted(lo_s[:, axis], hi_s[:, axis], side="right")  # boxes starting before i ends
    count = np.maximum(end - np.arange(m) - 1, 0)
    first = np.repeat(np.arange(m), count)
    offset = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    second = first + 1 + offset
    ok = np.all((lo_s[second] <= hi_s[first]) & (lo_s[first] <= hi_s[second]), axis=1)
    pairs = np.stack([order[first[ok]], order[second[ok]]], axis=1)
    return np.sort(pairs, axis=1)


def _span(axis: np.ndarray, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Projections of the three vertices of ``tri (M, 3, 3)`` on ``axis (M, 3)``: min, max."""
    d = [tri[:, v, 0] * axis[:, 0] + tri[:, v, 1] * axis[:, 1] + tri[:, v, 2] * axis[:, 2]
         for v in range(3)]
    return np.minimum(np.minimum(d[0], d[1]), d[2]), np.maximum(np.maximum(d[0], d[1]), d[2])


def _separated_on(axis, a, b, tol, scale):
    length = np.sqrt(np.einsum("ij,ij->i", axis, axis))
    usable = length > 1e-12 * scale**2
    unit = axis / np.where(usable, length, 1.0)[:, None]
    lo_a, hi_a = _span(unit, a)
    lo_b, hi_b = _span(unit, b)
    return usable & (np.maximum(lo_a - hi_b, lo_b - hi_a) > -tol)


def triangle_pairs_overlapping(a: np.ndarray, b: np.ndarray, *, tol: float) -> np.ndarray:
    """Whether triangles ``a[i]`` and ``b[i]`` (M, 3, 3) intersect by more than ``tol``, (M,).

    The axes are tried cheapest first (the two normals separate most pairs);
    only pairs not yet separated go on to the next axis.
    """
    scale = 1.0 + max(float(np.abs(a).max(initial=0.0)), float(np.abs(b).max(initial=0.0)))
    live = np.arange(len(a))
    ea_all = np.roll(a, -1, axis=1) - a
    eb_all = np.roll(b, -1, axis=1) - b
    na_all = cross(ea_all[:, 0], ea_all[:, 1])
    nb_all = cross(eb_all[:, 0], eb_all[:, 1])
    axes = [lambda ea, eb, na, nb: na, lambda ea, eb, na, nb: nb]
    axes += [lambda ea, eb, na, nb, i=i, j=j: cross(ea[:, i], eb[:, j]) for i in range(3) for j in range(3)]
    axes += [lambda ea, eb, na, nb, i=i: cross(na, ea[:, i]) for i in range(3)]
    axes += [lambda ea, eb, na, nb, i=i: cross(nb, eb[:, i]) for i in range(3)]
    for make in axes:
        if live.size == 0:
            break
        axis = make(ea_all[live], eb_all[live], na_all[live], nb_all[live])
        live = live[~_separated_on(axis, a[live], b[live], tol, scale)]
    hit = np.zeros(len(a), dtype=bool)
    hit[live] = True
    return hit


def self_intersections(mesh: Mesh, *, tol: float = 1e-9) -> np.ndarray:
    """Face pairs ``(f, g)``, f < g, of ``mesh`` whose 3D faces pass through each other, (K, 2).

    ``tol`` (mm) is how deep two faces must interpenetrate to count.
    """
    tri = mesh.triangles
    owner = mesh.triangle_face
    p = mesh.vertices_3d[tri]                                     # (T, 3, 3)
    pairs = _candidate_pairs(p.min(axis=1) - tol, p.max(axis=1) + tol)
    pairs = pairs[owner[pairs[:, 0]] != owner[pairs[:, 1]]]
    if len(pairs) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    # faces sharing a vertex are neighbours: drop those pairs
    n_v = len(mesh.vertices_3d)
    sizes = mesh.face_sizes
    face_of = np.repeat(np.arange(mesh.n_faces), sizes)
    incidence = np.zeros((mesh.n_faces, n_v), dtype=bool)
    incidence[face_of, mesh.face_indices] = True
    fa, fb = owner[pairs[:, 0]], owner[pairs[:, 1]]
    shared = np.any(incidence[fa] & incidence[fb], axis=1)
    pairs = pairs[~shared]
    if len(pairs) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    hit = triangle_pairs_overlapping(p[pairs[:, 0]], p[pairs[:, 1]], tol=tol)
    faces = np.sort(np.stack([owner[pairs[hit, 0]], owner[pairs[hit, 1]]], axis=1), axis=1)
    return np.unique(faces, axis=0) if len(faces) else faces.astype(np.int64)
