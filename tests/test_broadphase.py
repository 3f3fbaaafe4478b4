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


def brute_between(lo_a, hi_a, lo_b, hi_b):
    return {(i, j) for i in range(len(lo_a)) for j in range(len(lo_b))
            if np.all(lo_a[i] <= hi_b[j]) and np.all(lo_b[j] <= hi_a[i])}


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("chunk", [1, 7, 1 << 16])
def test_box_pairs_between_are_every_overlapping_pair_once(seed, chunk):
    from curvedfold.broadphase import box_pairs_between

    rng = np.random.default_rng(seed)
    m, k, d = int(rng.integers(0, 60)), int(rng.integers(0, 60)), int(rng.integers(1, 4))
    lo_a, lo_b = rng.uniform(0, 10, size=(m, d)), rng.uniform(0, 10, size=(k, d))
    hi_a, hi_b = lo_a + rng.exponential(1.5, size=(m, d)), lo_b + rng.exponential(1.5, size=(k, d))
    if m > 3 and k > 3:
        lo_b[0], hi_b[0] = lo_a[0], hi_a[0]     # equal boxes
        lo_b[1], hi_b[1] = lo_a[1], lo_a[1]     # a degenerate box at another's corner
        lo_b[2] = hi_a[2]                       # boxes that only touch
    got = [p for p in box_pairs_between(lo_a, hi_a, lo_b, hi_b, chunk=chunk)]
    flat = [tuple(r) for p in got for r in p.tolist()]
    assert len(flat) == len(set(flat))
    assert set(flat) == brute_between(lo_a, hi_a, lo_b, hi_b)
    assert all(p.dtype == np.int64 for p in got)


@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_cyclic_intersections_count_what_the_whole_model_has(n):
    """n copies, turned about z, of two squares crossing each other near the axis: copies
    collide at every offset (n = 4 and 6: also at n/2, counted n/2 times); the whole
    model's count from copy 0 against copies 0..n/2 equals the brute force over all n
    copies as one mesh."""
    from types import SimpleNamespace

    from curvedfold.collision import cyclic_count, cyclic_intersections
    from curvedfold.geometry import rotation_from_vector

    # two unit squares crossing through each other (2 faces, 4 triangles), off the axis
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                  [0.5, 0.5, -0.5], [0.5, 0.5, 0.5], [0.5, -0.5, 0.5], [0.5, -0.5, -0.5]], dtype=float)
    v[:4, 2] += 0.3 * v[:4, 0]      # the flat square tilted
    v += [-0.2, -0.5, 0.1]
    tri = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    copies = np.stack([v @ rotation_from_vector([0.0, 0.0, 2 * np.pi * i / n]).T for i in range(n)])
    seg = SimpleNamespace(vertices_3d=v, triangles=tri, triangle_face=np.array([0, 0, 1, 1]), n_faces=2,
                          face_sizes=np.array([4, 4]), face_indices=np.arange(8))
    whole = SimpleNamespace(vertices_3d=copies.reshape(-1, 3),
                            triangles=np.concatenate([tri + 8 * i for i in range(n)]),
                            triangle_face=np.repeat(np.arange(2 * n), 2), n_faces=2 * n,
                            face_sizes=np.full(2 * n, 4), face_indices=np.arange(8 * n))
    expected = self_intersections(whole)
    pairs = cyclic_intersections(seg, copies)
    assert sorted(pairs) == list(range(n // 2 + 1))
    assert pairs[0].tolist() == [[0, 1]]
    assert cyclic_count(pairs, n) == len(expected) > n
    assert all(len(p) for p in pairs.values())
    # each pair (copy 0 face f, copy d face g) is a pair of the whole model
    whole_keys = {tuple(p) for p in expected.tolist()}
    for d, p in pairs.items():
        for f, g in p.tolist():
            a, b = f, 2 * d + g
            assert (min(a, b), max(a, b)) in whole_keys
