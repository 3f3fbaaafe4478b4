"""The sphere metric: least-squares spheres, distances to triangles, flaps and visible faces."""

from __future__ import annotations

import numpy as np
import pytest

from curvedfold.closest import closest_on_triangles, point_mesh_distance
from curvedfold.rotational import RotationalDesign, State
from curvedfold.rotational.sphere import (chord_bound, fit_sphere, flap_faces, lune_bound, ruling_bound,
                                          sphere_metric, visible_points)


def _on_sphere(centre, radius, count=400, seed=0):
    u = np.random.default_rng(seed).normal(size=(count, 3))
    return centre + radius * u / np.linalg.norm(u, axis=1)[:, None]


def test_fit_sphere_is_exact_on_a_sphere_and_keeps_the_centre_on_the_axis():
    c, r = fit_sphere(_on_sphere(np.array([3.0, -4.0, 50.0]), 120.0))
    assert np.allclose(c, [3.0, -4.0, 50.0], atol=1e-9) and r == pytest.approx(120.0, abs=1e-9)
    c, r = fit_sphere(_on_sphere(np.array([0.0, 0.0, -20.0]), 80.0), on_axis=True)
    assert np.allclose(c, [0, 0, -20.0], atol=1e-9) and r == pytest.approx(80.0, abs=1e-9)
    # a fixed radius fits only the centre: points of a sphere of 80 seen with radius 90
    c, r = fit_sphere(_on_sphere(np.array([0.0, 0.0, 10.0]), 80.0)[:200], on_axis=True, radius=90.0)
    assert r == 90.0 and np.isfinite(c).all()
    # a cap (a quarter of the sphere) is enough
    p = _on_sphere(np.zeros(3), 100.0, 2000)
    c, r = fit_sphere(p[p[:, 2] > 50.0])
    assert r == pytest.approx(100.0, abs=1e-8)


def test_point_mesh_distance_against_brute_force_sampling():
    rng = np.random.default_rng(2)
    tri = rng.normal(size=(30, 3, 3)) * 10
    pts = rng.normal(size=(50, 3)) * 15
    d, near = point_mesh_distance(pts, tri, chunk=64)
    w = rng.dirichlet(np.ones(3), size=4000)
    dense = np.einsum("sk,mkd->msd", w, tri).reshape(-1, 3)
    brute = np.linalg.norm(pts[:, None] - dense[None], axis=2).min(axis=1)
    assert np.all(d <= brute + 1e-9) and np.all(brute - d < 1.0)
    assert np.allclose(np.linalg.norm(near - pts, axis=1), d)
    # exact cases: above the face, beyond an edge, beyond a vertex
    t = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    q = closest_on_triangles(np.array([[0.2, 0.3, 5.0], [0.5, -2.0, 0.0], [-1.0, -1.0, 1.0], [2.0, 2.0, 0]]), t)
    assert np.allclose(q, [[0.2, 0.3, 0], [0.5, 0, 0], [0, 0, 0], [0.5, 0.5, 0]])


# keyframe 0 that `curvedfold rotational` computed for the bundled sphere-n6
N6_STATE = State(np.radians([59.266749951723725, 59.26673696347992, 59.267414223026584, 59.266631437802616]),
                 np.array([0.0050459269296330034, 0.005045905808953926, 0.005045539594249938, 0.00504650739701161]),
                 np.array([0.0924342161887523, -1.4421361141994375, 3.652076371062203, 9.745918073551751]))


@pytest.fixture(scope="module")
def n6():
    return RotationalDesign(n=6, k2d=[0.001, 0.001], samples=100, name="sphere-n6")


def test_flaps_are_faces_against_the_neighbour(n6):
    flap = flap_faces(n6, N6_STATE)
    mesh = n6.segment(N6_STATE).mesh()
    assert 0 < flap.sum() < mesh.n_faces
    # a tolerance of 0 keeps nothing, a huge one everything
    assert flap_faces(n6, N6_STATE, flap_mm=0.0).sum() <= flap.sum()
    assert flap_faces(n6, N6_STATE, flap_mm=1e4).all()
    pts, counts = visible_points(n6, N6_STATE)
    assert counts["flap_faces"] == flap.sum() and len(pts) > 100


def test_the_pleated_n6_is_no_sphere(n6):
    m = sphere_metric(n6, N6_STATE)
    assert m["rms_rel"] > 0.2           # the finding, on the visible surfaces
    t = sphere_metric(n6, N6_STATE, target_radius=150.0)
    assert t["target_radius_mm"] == 150.0 and t["rms_mm"] >= m["rms_mm"] - 1e-9


# -- the exact lower bound of straight rulings -------------------------------------------------

def _best_max_rel(points, centre):
    """min over R of max | |x - c| - R | / R: R halfway between the nearest and farthest."""
    r = np.linalg.norm(points - centre, axis=1)
    radius = 0.5 * (r.min() + r.max())
    return (r.max() - r.min()) / 2 / radius


@pytest.mark.parametrize("theta_deg, ends", [(60.0, (1.0, 1.0)), (36.0, (1.0, 1.0)), (72.0, (1.0, 0.8)),
                                             (45.0, (0.9, 1.1)), (120.0, (1.0, 1.0))])
def test_chord_bound_is_what_the_best_sphere_reaches_on_a_straight_segment(theta_deg, ends):
    th = np.radians(theta_deg)
    a = ends[0] * np.array([1.0, 0.0, 0.0])
    b = ends[1] * np.array([np.cos(th), np.sin(th), 0.0])
    seg = a + np.linspace(0.0, 1.0, 20001)[:, None] * (b - a)
    reached = _best_max_rel(seg, np.zeros(3))
    bound = float(chord_bound(th))
    assert reached >= bound - 1e-9
    if ends[0] == ends[1]:                           # a chord of a sphere reaches it
        assert reached == pytest.approx(bound, rel=1e-6)


def test_lune_bound_of_the_table_9_1_segment_counts():
    assert lune_bound(6) == pytest.approx(np.tan(np.pi / 12) ** 2) and 0.071 < lune_bound(6) < 0.072
    assert [round(lune_bound(n), 4) for n in (5, 6, 8)] == [0.1056, 0.0718, 0.0396]
    assert [round(lune_bound(n, 2), 4) for n in (5, 6, 8)] == [0.0251, 0.0173, 0.0097]
    assert lune_bound(6) > 0.05 > lune_bound(8)      # 5 % max: out of reach for N5, N6 lunes
    # an n-gonal sweep (regular n-gon sections of a sphere's radius) is that far at its best
    n, z = 6, np.linspace(-0.99, 0.99, 199)
    corner = np.exp(2j * np.pi * np.arange(n + 1) / n)
    u = np.linspace(0.0, 1.0, 201)
    ring = (corner[:-1, None] + u[None] * (corner[1:] - corner[:-1])[:, None]).ravel()
    rad = np.sqrt(1 - z ** 2)
    pts = np.stack([np.outer(rad, ring.real).ravel(), np.outer(rad, ring.imag).ravel(),
                    np.repeat(z, len(ring))], 1)
    assert _best_max_rel(pts, np.zeros(3)) == pytest.approx(lune_bound(n), rel=1e-6)
    with pytest.raises(ValueError):
        lune_bound(1)


def test_ruling_bound_holds_on_the_rulings_of_the_visible_surfaces(n6):
    m = sphere_metric(n6, N6_STATE)
    centre = np.array([0.0, 0.0, m["target_centre_z_mm"]])
    bound = ruling_bound(n6, N6_STATE, centre)
    assert bound == pytest.approx(m["ruling_bound_rel"], rel=1e-12) and 0 < bound <= m["max_rel"]
    # every point of the visible rulings, against the best radius at that centre
    seg = n6.segment(N6_STATE).mesh()
    p0 = n6.place(seg.vertices_3d, N6_STATE.pose, 0)
    flap = flap_faces(n6, N6_STATE)
    o = seg.face_offsets
    seen = {tuple(sorted(pair)) for f in np.flatnonzero(~flap)
            for ring in [seg.face_indices[o[f]:o[f + 1]].tolist()] for pair in zip(ring, ring[1:] + ring[:1])}
    rulings = [e for e in seg.edges[seg.edge_kind == "ruling"].tolist() if tuple(sorted(e)) in seen]
    u = np.linspace(0.0, 1.0, 101)[:, None]
    worst = max(_best_max_rel(p0[a] + u * (p0[b] - p0[a]), centre) for a, b in rulings)
    assert worst >= bound - 1e-9
