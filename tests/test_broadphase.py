"""The chunked broad phase, the one 2D segment kernel and self-collision against brute force."""

import numpy as np
import pytest

from curvedfold.broadphase import box_pairs
from curvedfold.collision import neighbour_face_keys, self_intersections, triangle_pairs_overlapping
from curvedfold.segments import intersection_params, segment_crossings


def brute_boxes(lo, hi):
    m = len(lo)
    return {(i, j) for i in range(m) for j in range(i + 1, m)
            if np.all(lo[i] <= hi[j]) and np.all(lo[j] <= hi[i])}


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("chunk", [1, 7, 1 << 16])
def test_box_pairs_are_every_overlapping_pair_once(seed, chunk):
    rng = np.random.default_rng(seed)
    m, d = int(rng.integers(0, 80)), int(rng.integers(1, 4))
    lo = rng.uniform(0, 10, size=(m, d))
    hi = lo + rng.exponential(1.5, size=(m, d))
    if m > 3:
        hi[1] = lo[1]                  # a degenerate box
        lo[2], hi[2] = lo[0], hi[0]    # two equal boxes
    got = [p for p in box_pairs(lo, hi, chunk=chunk)]
    flat = [tuple(r) for p in got for r in p.tolist()]
    assert len(flat) == len(set(flat))
    assert set(flat) == brute_boxes(lo, hi)
    assert all(p.dtype == np.int64 and np.all(p[:, 0] < p[:, 1]) for p in got)


def test_box_pairs_chunks_are_bounded():
    lo = np.zeros((300, 2))  # every box overlaps every other: 44850 pairs
    sizes = [len(p) for p in box_pairs(lo, lo + 1.0, chunk=1000)]
    assert sum(sizes) == 300 * 299 // 2 and max(sizes) <= 1000 + 299


def brute_segments(a, b, tol=1e-9):
    out = []
    for i in range(len(a)):
        for j in range(i + 1, len(a)):
            t, u, den = intersection_params(a[i], b[i] - a[i], a[j], b[j] - a[j])
            if abs(den) > 1e-15 and tol < t < 1 - tol and tol < u < 1 - tol:
                out.append([i, j])
    return out


@pytest.mark.parametrize("seed", range(10))
def test_segment_crossings_match_all_pairs(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(0, 50))
    a = rng.normal(size=(m, 2))
    b = a + rng.normal(size=(m, 2)) * rng.choice([0.05, 1.0, 4.0])
    if m > 4:
        b[::4, 0] = a[::4, 0]  # vertical
        a[1] = b[0]            # a shared end point is not a crossing
    assert segment_crossings(a, b).tolist() == brute_segments(a, b)


def test_segment_kernel_exact_cases():
    # the diagonals of the unit square cross at their middles
    t, u, den = intersection_params(np.array([0.0, 0.0]), np.array([1.0, 1.0]),
                                    np.array([1.0, 0.0]), np.array([-1.0, 1.0]))
    assert (t, u, den) == (0.5, 0.5, 2.0)
    # parallel: den 0, no warning, no crossing
    with np.errstate(all="raise"):
        t, u, den = intersection_params(np.zeros(2), np.array([1.0, 0.0]), np.ones(2), np.array([2.0, 0.0]))
    assert den == 0 and not np.isfinite(t)
    a = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 5.0]])
    b = np.array([[1.0, 1.0], [0.0, 1.0], [1.0, 5.0]])
    assert segment_crossings(a, b).tolist() == [[0, 1]]


def _squares(v3):
    """What self_intersections reads of a mesh: two quads (faces 0, 1), two triangles each."""
    from types import SimpleNamespace

    tri = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    return SimpleNamespace(vertices_3d=v3, triangles=tri, triangle_face=np.array([0, 0, 1, 1]),
                           n_faces=2, face_sizes=np.array([4, 4]), face_indices=np.arange(8))


def test_self_intersections_of_two_crossing_squares():
    # two unit squares crossing at right angles through each other
    v3 = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                   [0.5, 0.5, -0.5], [0.5, 0.5, 0.5], [0.5, -0.5, 0.5], [0.5, -0.5, -0.5]], dtype=float)
    assert self_intersections(_squares(v3)).tolist() == [[0, 1]]
    assert len(neighbour_face_keys(_squares(v3))) == 0
    v3[4:, 0] += 2.0  # moved apart
    assert self_intersections(_squares(v3)).tolist() == []


def test_faces_sharing_a_vertex_are_neighbours_not_collisions():
    v3 = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                   [0.5, 0.5, -0.5], [0.5, 0.5, 0.5], [0.5, -0.5, 0.5], [0.5, -0.5, -0.5]], dtype=float)
    mesh = _squares(v3)
    mesh.face_indices = np.array([0, 1, 2, 3, 4, 5, 6, 0])  # face 1 also uses vertex 0
    assert neighbour_face_keys(mesh).tolist() == [0 * 2 + 1]
    assert self_intersections(mesh).tolist() == []


def test_triangle_overlap_touching_is_not_a_collision():
    a = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], dtype=float)
    b = a + [1.0, 0.0, 0.0]  # shares only the vertex (1, 0, 0)
    assert not triangle_pairs_overlapping(a, b, tol=1e-9)[0]
    c = np.array([[[0.2, 0.2, -0.5], [0.2, 0.2, 0.5], [0.3, 0.3, 0.5]]])  # pierces a
    assert triangle_pairs_overlapping(a, c, tol=1e-9)[0]
    assert not triangle_pairs_overlapping(a, c + [0.0, 0.0, 0.6], tol=1e-9)[0]
