"""RGBD pipeline (thesis chapter 5): each stage on its own, then end to end on synthetic captures."""

from __future__ import annotations

import json
import os
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

try:
    import cv2  # noqa: F401
except ImportError:  # the test extra installs it; CI must not pass by skipping
    if os.environ.get("CI", "").lower() == "true":
        raise
    pytest.skip("OpenCV (opencv-contrib-python-headless, in the test and rgbd extras) is not installed",
                allow_module_level=True)

import curvedfold as cf  # noqa: E402
from curvedfold.errors import GeometryError, SpecError  # noqa: E402
from curvedfold.exchange.capture import (dumps_toml, read_capture, read_image, read_rig, rig_toml,  # noqa: E402
                                         write_image, write_ply)
from curvedfold.rgbd import calibrate, cloud, detect, ruled, synth  # noqa: E402
from curvedfold.rgbd.camera import Camera, Rig, rotation_from_vector  # noqa: E402
from curvedfold.rgbd.fit import fit_model, kabsch  # noqa: E402
from curvedfold.rgbd.locate import locate  # noqa: E402
from curvedfold.rgbd.pattern import DotPattern, window_codes  # noqa: E402
from curvedfold.rgbd.reconstruct import CaptureError, reconstruct  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import rgbd_accuracy  # noqa: E402

EXAMPLES = resources.files("curvedfold") / "examples"


def example(name):
    return cf.read_spec(EXAMPLES / f"{name}.toml")


@pytest.fixture(scope="module")
def one_crease():
    return example("one-crease").model()


@pytest.fixture(scope="module")
def rig():
    return Rig.default()


# -- pattern ---------------------------------------------------------------------------------
def test_every_window_is_unique_and_the_seed_repeats():
    p = DotPattern.generate(rows=20, cols=20, seed=7)
    codes = window_codes(p.colours)
    assert codes.shape == (18, 18) and np.unique(codes).size == codes.size
    assert np.array_equal(p.colours, DotPattern.generate(rows=20, cols=20, seed=7).colours)
    assert not np.array_equal(p.colours, DotPattern.generate(rows=20, cols=20, seed=8).colours)
    # the index names each window's centre
    r, c = p.window_index[int(codes[4, 9])]
    assert (r, c) == (5, 10)


def test_window_codes_see_a_repeated_window():
    colours = np.zeros((4, 4), dtype=int)
    assert np.unique(window_codes(colours)).size == 1  # all four windows alike


def test_pattern_errors_name_the_field():
    with pytest.raises(GeometryError, match="dots"):
        DotPattern.generate(rows=2, cols=20)
    with pytest.raises(GeometryError, match="pitch"):
        DotPattern.generate(pitch=0.0)
    with pytest.raises(GeometryError, match="radius"):
        DotPattern.generate(pitch=10.0, radius=6.0)


def test_pattern_over_the_sheet_is_centred(one_crease):
    p = DotPattern.over(one_crease.paper, seed=1)
    assert p.pitch == pytest.approx(10.0)
    assert np.allclose(p.positions[0, 0], [5.0, 5.0]) and np.allclose(p.positions[-1, -1], [195.0, 195.0])
    assert DotPattern.from_dict(json.loads(json.dumps(p.to_dict()))).colours.tolist() == p.colours.tolist()


# -- cameras and rendering ---------------------------------------------------------------------
def test_rays_invert_projection(rig):
    px = np.random.default_rng(0).uniform([0, 0], [1279, 719], (500, 2))
    assert np.abs(rig.colour.project(rig.colour.rays(px)) - px).max() < 1e-8
    cam = Camera.from_fov(320, 240, 74.0, 57.9)
    assert cam.fx == pytest.approx(160 / np.tan(np.radians(37)))


def test_depth_image_matches_the_surface_and_its_noise(one_crease, rig):
    p = DotPattern.over(one_crease.paper, seed=1)
    # (the colour image is not looked at here: rendered without supersampling)
    clean = synth.capture(one_crease, p, rig, settings=synth.Settings(depth_noise_mm=0.0, colour_noise=0.0,
                                                                     supersample=1))
    noisy = synth.capture(one_crease, p, rig, settings=synth.Settings(depth_noise_mm=2.0, seed=3, supersample=1))
    both = (clean.depth > 0) & (noisy.depth > 0)
    diff = noisy.depth[both].astype(float) - clean.depth[both]
    assert 1.8 < diff.std() < 2.4 and abs(diff.mean()) < 0.2
    # every valid depth pixel lies on the model: back-project and compare with the mesh
    pts = cloud.register(clean.depth, rig).points
    R, t = (np.array(clean.truth["colour_pose"][k]) for k in ("rotation", "translation_mm"))
    world = (pts - t) @ R
    mesh = one_crease.mesh()
    tri = mesh.vertices_3d[mesh.triangles]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    # distance to the nearest triangle plane among the nearest centroids (the mesh is fine)
    from scipy.spatial import cKDTree

    _, k = cKDTree(tri.mean(axis=1)).query(world, k=6)
    d = np.abs(np.einsum("pkj,pkj->pk", world[:, None] - tri[k, 0], n[k])).min(axis=1)
    assert np.median(d) < 0.4 and np.percentile(d, 95) < 1.0  # quantised to 1 mm


def test_casting_in_chunks_hits_what_casting_at_once_hits(one_crease, rig):
    from curvedfold.rgbd import render

    mesh = one_crease.mesh()
    tri = synth._camera_triangles(mesh, synth.default_pose(mesh, rig.depth))
    rays = render.pixel_rays(rig.depth, supersample=2)
    whole = render.cast(tri, rays, cells=render.cells_for(rig.depth, 2))
    parts = render.cast_in_chunks(tri, rays, cells=render.cells_for(rig.depth, 2), chunk=10_000)
    assert (whole.triangle >= 0).mean() > 0.2  # the sheet fills a quarter of the frame
    for name in ("triangle", "point", "barycentric", "cos_incidence"):
        assert np.array_equal(getattr(whole, name), getattr(parts, name)), name


# -- detection and naming -------------------------------------------------------------------
@pytest.fixture(scope="module")
def flat_capture(one_crease, rig):
    """The sheet lying flat, seen straight on."""
    mesh = one_crease.mesh()
    flat = mesh.with_vertices_3d(np.c_[mesh.vertices_2d, np.zeros(len(mesh.vertices_2d))])
    p = DotPattern.over(one_crease.paper, seed=2)
    cap = synth.capture(one_crease, p, rig, mesh=flat, settings=synth.Settings(tilt_deg=0.0))
    return cap, p, flat


def test_detection_on_a_flat_fronto_parallel_image(flat_capture):
    cap, p, _ = flat_capture
    blobs = detect.detect_blobs(cap.rgb)
    truth = np.array(cap.truth["dots"]["pixel"])
    colours = p.colours.ravel()
    from scipy.spatial import cKDTree

    d, j = cKDTree(blobs.xy).query(truth)
    # centres to a few hundredths of a pixel; a dot the printed crease line runs over is biased
    assert len(blobs) == 400 and np.percentile(d, 90) < 0.1 and d.max() < 3.0
    assert np.array_equal(blobs.colour[j], colours)
    ident = detect.identify(blobs, p)
    assert len(ident.named) == 400
    assert np.array_equal(ident.grid(p.shape).ravel(), j)


def test_matching_with_dots_removed_and_spurious_blobs(flat_capture):
    cap, p, _ = flat_capture
    blobs = detect.detect_blobs(cap.rgb)
    rng = np.random.default_rng(5)
    keep = rng.permutation(len(blobs))[: int(0.9 * len(blobs))]
    kept = blobs.select(np.sort(keep))
    n_fake = int(0.05 * len(blobs))
    lo, hi = kept.xy.min(axis=0), kept.xy.max(axis=0)
    fake = detect.Blobs(rng.uniform(lo, hi, (n_fake, 2)), rng.integers(0, 3, n_fake),
                        np.full(n_fake, 80.0), np.full(n_fake, 1e4), np.tile(kept.moments.mean(0), (n_fake, 1)))
    mixed = detect.Blobs(*(np.concatenate([getattr(kept, f), getattr(fake, f)])
                           for f in ("xy", "colour", "area", "strength", "moments")))
    ident = detect.identify(mixed, p)
    truth = np.array(cap.truth["dots"]["pixel"])
    named = ident.named
    real = named[named < len(kept)]
    idx = ident.row[real] * p.shape[1] + ident.col[real]
    from scipy.spatial import cKDTree

    assert np.array_equal(cKDTree(truth).query(mixed.xy[real])[1], idx)  # none named wrongly
    assert np.all(named < len(kept)) or np.sum(named >= len(kept)) <= 1  # fakes stay unnamed
    assert len(real) >= 0.9 * len(kept)


def test_a_dot_named_as_one_far_away_on_the_grid_is_unnamed():
    # a named 10 x 10 grid of blobs; one blob carries the name of a dot 15 rows away (a window of
    # the sheet's edge matching elsewhere); its true dot's blob is left unnamed
    r, c = np.divmod(np.arange(100), 10)
    xy = np.c_[c, r] * 20.0 + 100.0
    row, col = r.copy(), c.copy()
    row[44], col[44] = 19, 4
    assert np.flatnonzero(detect._strangers(xy, row, col)).tolist() == [44]
    # a fold seen edge-on: another part of the sheet (rows 10-12, shifted 15 px) beside the grid's
    # last column keeps every name
    extra = np.c_[np.full(3, 9 * 20.0 + 115.0), np.arange(3) * 20.0 + 100.0]
    xy2 = np.r_[np.c_[c, r] * 20.0 + 100.0, extra]
    row2, col2 = np.r_[r, [10, 11, 12]], np.r_[c, [9, 9, 9]]
    assert not detect._strangers(xy2, row2, col2)[:100].any()


def test_too_few_dots_is_a_capture_error(one_crease, rig, flat_capture):
    cap, p, _ = flat_capture
    blank = np.full_like(cap.rgb, 200)
    with pytest.raises(CaptureError, match="found 0 dot"):
        reconstruct(blank, cap.depth, rig, one_crease, p)


# -- surfaces, lifting, fits ------------------------------------------------------------------
def test_dot_checks_flag_an_outlier_and_see_a_wrong_depth_unit():
    from curvedfold.rgbd.quality import Thresholds, dot_checks, problems

    rng = np.random.default_rng(2)
    r, c = np.divmod(np.arange(100), 10)
    uv = np.c_[c, r] * 10.0
    xyz = np.c_[uv, np.full(100, 500.0)] + rng.normal(0, 0.2, (100, 3))
    xyz[55] += [0.0, 0.0, 6.0]               # one dot off the sheet by 6 mm (its distances change by 1.7)
    got = dot_checks(r, c, np.zeros(100, int), xyz, 10.0)
    assert np.flatnonzero(got["outlier"]).tolist() == [55]
    assert abs(got["spacing_ratio"] - 1) < 0.01 and got["dot_residual_mm"] < 0.5
    scaled = dot_checks(r, c, np.zeros(100, int), xyz * 5, 10.0)
    assert abs(scaled["spacing_ratio"] - 5) < 0.05
    said = problems({"spacing_ratio": 1.1, "named_fraction": 0.5, "dot_like_blobs": 300}, Thresholds())
    assert len(said) == 2 and "depth unit" in said[1] and "50.0 % of the 300" in said[0]
    assert problems({"spacing_ratio": 1.01, "named_fraction": 0.99}) == []


def test_regions_are_the_two_sides(one_crease):
    regions = cloud.regions(one_crease.mesh())
    assert len(regions) == 2
    assert sum(r.area for r in regions) == pytest.approx(one_crease.paper.area, rel=1e-9)


def test_quadratic_fit_is_exact_on_a_quadric_and_drops_outliers():
    rng = np.random.default_rng(0)
    d = rng.uniform(-10, 10, (80, 2))
    f = np.c_[3 + 0.2 * d[:, 0] - 0.1 * d[:, 1] + 0.01 * d[:, 0] ** 2 - 0.02 * d[:, 0] * d[:, 1],
              d[:, 0], -d[:, 1] + 0.03 * d[:, 1] ** 2]
    value, rms = cloud.quadratic_at(d, f)
    assert np.allclose(value, [3, 0, 0], atol=1e-10) and rms < 1e-10
    f[:5] += 40.0
    value, _ = cloud.quadratic_at(d, f)
    assert np.allclose(value, [3, 0, 0], atol=1e-8)


def test_kabsch_and_locate():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(20, 3))
    R = rotation_from_vector([0.3, -0.2, 0.9])
    Rf, tf = kabsch(a, a @ R.T + [1, 2, 3])
    assert np.allclose(Rf, R, atol=1e-12) and np.allclose(tf, [1, 2, 3], atol=1e-12)
    tri = np.array([[[0, 0], [1, 0], [0, 1]], [[1, 0], [1, 1], [0, 1]]], dtype=float)
    which, bary = locate(np.array([[0.2, 0.2], [0.8, 0.9], [2.0, 2.0]]), tri)
    assert which.tolist() == [0, 1, -1] and np.allclose(bary[0], [0.6, 0.2, 0.2])


def _ruled_surface(kind):
    """A cylinder (rulings along y) or a cone (rulings through the apex, at the sheet's
    origin), isometric to a region of the sheet: region, map sheet -> 3D, ruling direction."""
    import shapely

    if kind == "cylinder":
        r = 80.0

        def surface(uv):
            phi = uv[:, 0] / r
            return np.c_[r * np.sin(phi), uv[:, 1], r * (1 - np.cos(phi))]

        return shapely.box(0, 0, 150, 150), surface, lambda p: np.array([0.0, 1.0])
    s = 0.6  # sin of the cone's half angle: it develops to a sector of angle 2 pi s

    def surface(uv):
        rho, theta = np.linalg.norm(uv, axis=1), np.arctan2(uv[:, 1], uv[:, 0])
        psi = theta / s
        return np.c_[rho * s * np.cos(psi), rho * s * np.sin(psi), rho * np.sqrt(1 - s * s)]

    return (shapely.Polygon([(40, -60), (160, -60), (160, 60), (40, 60)]), surface,
            lambda p: p / np.linalg.norm(p))


@pytest.mark.parametrize("kind", ["cylinder", "cone"])
def test_rulings_of_a_cylinder_and_a_cone(kind):
    rng = np.random.default_rng(3)
    region, surface, direction = _ruled_surface(kind)
    lo, hi = np.array(region.bounds[:2]), np.array(region.bounds[2:])
    uv = rng.uniform(lo, hi, (6000, 2))
    offset = np.array([0, 0, 400.0])
    pts = surface(uv) + offset + rng.normal(0, 0.5, (len(uv), 3))
    est = ruled.estimate_rulings(region, uv, pts)
    assert len(est.segments) >= 4
    err = []
    for seg in est.segments:
        u = (seg[1] - seg[0]) / np.linalg.norm(seg[1] - seg[0])
        err.append(np.degrees(np.arccos(min(1.0, abs(u @ direction(seg.mean(axis=0)))))))
    assert max(err) < 3.0, err
    # the polygon model: each face's plane, fitted to noisy points, is nearly as close to the true
    # surface as the best plane for the face can be
    import shapely

    assert sum(n for _, _, n in est.faces) == len(uv)
    for poly, xyz, n in est.faces:
        if n >= 20:
            inside = shapely.contains_xy(shapely.Polygon(poly), uv[:, 0], uv[:, 1])
            coef = np.linalg.lstsq(np.c_[poly, np.ones(len(poly))], xyz, rcond=None)[0]
            a = np.c_[uv[inside], np.ones(inside.sum())]
            true = surface(uv[inside]) + offset
            best = a @ np.linalg.lstsq(a, true, rcond=None)[0]  # the best affine piece for the truth
            rms = np.sqrt(np.mean(np.sum((a @ coef - true) ** 2, axis=1)))
            assert rms < np.sqrt(np.mean(np.sum((best - true) ** 2, axis=1))) + 0.3


def _band_fit_by_hand(uv, points, p, t, L, band):
    """The band fit of rgbd/ruled.py's docstring for one segment, straightforwardly: the band's
    points, their plane by SVD, the heights' least-squares fit with s from the segment's middle."""
    n = np.array([-t[1], t[0]])
    s, y = (uv - p) @ t, (uv - p) @ n
    m = (s >= 0) & (s <= L) & (np.abs(y) <= band / 2)
    pts = points[m]
    centre = pts.mean(axis=0)
    normal = np.linalg.svd(pts - centre)[2][2]
    normal = -normal if normal @ centre > 0 else normal
    z = (pts - centre) @ normal
    s, y = s[m] - L / 2, y[m]
    a = np.c_[np.ones_like(s), s, y, s * y, y * y, s * s, s * y * y]
    coef = np.linalg.lstsq(a, z, rcond=None)[0]
    sigma2 = np.sum((z - a @ coef) ** 2) / (len(z) - 7)
    se = np.sqrt(np.linalg.inv(a.T @ a)[3, 3] * sigma2)
    return coef[3], se, int(m.sum()), coef[5]


def _noisy_cloud(kind: str, *, seed: int, count: int):
    """``count`` points of a ruled surface 400 mm in front of the camera with 0.5 mm noise:
    (region, sheet coordinates uv, points)."""
    rng = np.random.default_rng(seed)
    region, surface, _ = _ruled_surface(kind)
    lo, hi = np.array(region.bounds[:2]), np.array(region.bounds[2:])
    uv = rng.uniform(lo, hi, (count, 2))
    return region, uv, surface(uv) + [0, 0, 400.0] + rng.normal(0, 0.5, (count, 3))


@pytest.mark.parametrize("kind", ["cylinder", "cone"])
def test_the_coarse_to_fine_search_finds_what_every_segment_finds(kind):
    region, uv, pts = _noisy_cloud(kind, seed=6, count=4000)
    every = ruled.estimate_rulings(region, uv, pts, coarse=1)
    coarse = ruled.estimate_rulings(region, uv, pts)
    assert len(every.segments) >= 4
    # the same rulings (to the last bits of the batched sums, which depend on the batches)
    assert coarse.segments.shape == every.segments.shape
    assert np.allclose(coarse.segments, every.segments, rtol=0, atol=1e-9)
    assert np.allclose(coarse.error_deg, every.error_deg, rtol=1e-9)


@pytest.mark.parametrize("kind", ["cylinder", "cone"])
def test_all_bands_at_once_match_each_band_fitted_by_hand(kind):
    region, uv, pts = _noisy_cloud(kind, seed=5, count=3000)
    lo, hi = np.array(region.bounds[:2]), np.array(region.bounds[2:])
    p = lo + [1.0, 2.0]
    ends = np.array([hi, [hi[0], lo[1] + 10], [lo[0] + 60, hi[1]], [lo[0] + 5, hi[1]], [hi[0] - 20, hi[1] - 70]])
    d = ends - p
    L = np.linalg.norm(d, axis=1)
    offset = pts.mean(axis=0)
    twist, se, coverage, count, bend, _ = ruled._band_twists(uv, pts - offset, p, d / L[:, None], L, 36.0, offset)
    assert np.all(coverage > 0.5)
    # the same bands from their other ends, each with its own origin
    back = ruled._band_twists(uv, pts - offset, ends, -d / L[:, None], L, 36.0, offset)
    for b in range(len(ends)):
        want = _band_fit_by_hand(uv, pts, p, d[b] / L[b], L[b], 36.0)
        assert count[b] == want[2] and back[3][b] == want[2] and back[2][b] == coverage[b]
        assert back[0][b] == pytest.approx(want[0], rel=1e-6, abs=1e-12)
        assert twist[b] == pytest.approx(want[0], rel=1e-6, abs=1e-12)
        assert se[b] == pytest.approx(want[1], rel=1e-6)
        assert bend[b] == pytest.approx(want[3], rel=1e-6, abs=1e-12)


def test_face_planes_of_a_flat_sheet():
    import shapely

    rng = np.random.default_rng(4)
    region = shapely.box(0, 0, 100, 100)
    uv = rng.uniform(0, 100, (3000, 2))
    pts = np.c_[uv, np.full(len(uv), 300.0)] + rng.normal(0, 0.3, (len(uv), 3))
    est = ruled.estimate_rulings(region, uv, pts)
    # on a plane every line is a ruling and no direction stands out: at most a stray one
    assert len(est.segments) <= 2
    assert sum(n for _, _, n in est.faces) == 3000
    for poly, xyz, n in est.faces:
        tol = 0.15 if n >= 500 else 0.6  # the plane of 0.3 mm noise, to its corners
        assert np.abs(xyz[:, 2] - 300.0).max() < tol and np.abs(xyz[:, :2] - poly).max() < tol


# -- calibration ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def boards(rig):
    return synth.checkerboards(rig, views=8, seed=1)


def test_calibration_recovers_focal_lengths_and_baseline(rig, boards):
    colour = [calibrate.find_corners(c) for c, _, _ in boards]
    depth = [calibrate.find_corners(d) for _, d, _ in boards]
    assert sum(c is not None for c in colour) >= 7 and sum(d is not None for d in depth) >= 5
    cal = calibrate.calibrate_rig(colour, depth, colour_size=(1280, 720), depth_size=(320, 240))
    for got, want in ((cal.rig.colour, rig.colour), (cal.rig.depth, rig.depth)):
        assert abs(got.fx / want.fx - 1) < 0.005 and abs(got.fy / want.fy - 1) < 0.005
    assert np.linalg.norm(cal.rig.t - rig.t) < 1.0
    assert cal.stereo_rms < 0.5


def test_calibration_needs_three_views(boards):
    corners = [calibrate.find_corners(boards[0][0])]
    with pytest.raises(calibrate.CalibrationError, match="at least 3 views"):
        calibrate.calibrate_camera(corners, (1280, 720))


# -- files ----------------------------------------------------------------------------------
def test_camera_file_round_trip_and_errors(tmp_path, rig):
    path = tmp_path / "cam.toml"
    path.write_text(rig_toml(rig, comment="test"))
    back = read_rig(path)
    assert back.colour.fx == rig.colour.fx and np.array_equal(back.depth.distortion, rig.depth.distortion)
    assert np.allclose(back.R, rig.R, atol=1e-15) and np.array_equal(back.t, rig.t)
    text = path.read_text()
    path.write_text(text.replace("fy = ", "fz = ", 1))
    with pytest.raises(SpecError, match=r"cam\.toml: colour\.fy: missing field 'fy'"):
        read_rig(path)
    path.write_text(text.replace("[depth_to_colour]", "[depth_to_color]"))
    with pytest.raises(SpecError, match="unknown table \\[depth_to_color\\]; expected"):
        read_rig(path)
    path.write_text(text.split("[depth_to_colour]")[0])
    with pytest.raises(SpecError, match="missing table \\[depth_to_colour\\]"):
        read_rig(path)
    # depth aligned to colour: the colour camera alone is a rig
    path.write_text(text.split("[depth]")[0])
    aligned = read_rig(path, depth_required=False)
    assert aligned.depth is aligned.colour and np.array_equal(aligned.t, np.zeros(3))


def test_png_capture_ids_and_sizes(tmp_path, rig):
    write_image(tmp_path / "rgb.png", np.zeros((720, 1280, 3), np.uint8), capture_id="a")
    write_image(tmp_path / "depth.png", np.ones((240, 320), np.uint16) * 500, capture_id="b")
    image, cid = read_image(tmp_path / "depth.png", kind="depth")
    assert cid == "b" and image.dtype == np.uint16 and image[0, 0] == 500
    with pytest.raises(SpecError, match="must come from one capture"):
        read_capture(tmp_path, rig)
    write_image(tmp_path / "depth.png", np.ones((120, 160), np.uint16), capture_id="a")
    with pytest.raises(SpecError, match=r"depth\.png: expected 320 x 240 pixels"):
        read_capture(tmp_path, rig)
    (tmp_path / "rgb.png").write_bytes(b"not a png")
    with pytest.raises(SpecError, match=r"rgb\.png: not a readable image"):
        read_capture(tmp_path, rig)


def test_ply_and_toml_read_back_independently(tmp_path):
    import tomllib

    import trimesh

    pts = np.random.default_rng(0).normal(size=(50, 3))
    write_ply(tmp_path / "c.ply", pts, np.full((50, 3), 128.0))
    cloud_ = trimesh.load(tmp_path / "c.ply")
    assert np.allclose(np.asarray(cloud_.vertices), pts, atol=1e-4)
    data = {"a": 1, "b": [1.5, 2.0], "t": {"x": "y"}, "arr": [{"k": 1}, {"k": 2}]}
    assert tomllib.loads(dumps_toml(data)) == data


# -- end to end ------------------------------------------------------------------------------
CASES = [(name, label) for name in rgbd_accuracy.DESIGNS for label in ("design", "half-flat", "folded-45")]


@pytest.mark.slow
@pytest.mark.parametrize("name,label", CASES)
def test_end_to_end_on_three_designs_at_three_states(name, label):
    spec = example(name)
    mesh, alpha = next((m, a) for lab, m, a in rgbd_accuracy.states(spec) if lab == label)
    r = rgbd_accuracy.measure(name, label, mesh, alpha, rulings=False)
    assert r["named_visible_pct"] >= 95.0, r
    assert r["wrong"] == 0, r
    assert r["fit_rms_mm"] <= 1.0, r
    assert r["alpha_err_deg"] <= 2.0, r


@pytest.mark.slow
@pytest.mark.parametrize("name", ["one-crease", "one-crease-rulings"])
def test_rulings_of_a_capture_follow_the_model(name):
    spec = example(name)
    mesh, alpha = next((m, a) for lab, m, a in rgbd_accuracy.states(spec) if lab == "folded-45")
    r = rgbd_accuracy.measure(name, "folded-45", mesh, alpha, rulings=True)
    assert r["rulings"] >= 8
    assert r["ruling_err_max_deg"] < 3.0, r
    assert r["fit_ruling_err_median_deg"] < 2.0, r


def test_a_fit_leaves_out_a_dot_it_misses_by_far():
    model = example("one-crease").model()
    from curvedfold.rgbd.locate import on_mesh

    rng = np.random.default_rng(0)
    uv = DotPattern.over(model.paper, seed=0).positions.reshape(-1, 2)[::3]
    xyz, w, _ = on_mesh(model.mesh(), uv)
    uv, xyz = uv[w >= 0], xyz[w >= 0] + [0.0, 0.0, 500.0] + rng.normal(0, 0.3, (int((w >= 0).sum()), 3))
    xyz[10] += [0.0, 0.0, 12.0]   # one dot lifted 12 mm off, by a depth gone wrong
    fit = fit_model(model, uv, xyz)
    assert fit.left_out == 1 and np.flatnonzero(~fit.dots_used).tolist() == [10]
    assert fit.dot_rms < 0.8
    assert len(fit.alpha_spread_deg) == len(fit.alpha_se_deg) and not np.any(fit.alpha_spread_deg)  # no cloud


def test_a_fit_needs_a_crease_fixed_on_the_sheet():
    model = example("one-crease-3d").model()
    with pytest.raises(GeometryError, match="mode '3d'"):
        fit_model(model, np.zeros((5, 2)), np.zeros((5, 3)))


# -- command line ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def cli_capture(tmp_path_factory):
    """One synthetic capture through the CLI (with 6 checkerboard views, enough for the calibration
    bounds below), its spec and folder."""
    from click.testing import CliRunner

    from curvedfold.cli import main

    root = tmp_path_factory.mktemp("rgbd")
    runner = CliRunner()
    assert runner.invoke(main, ["example", "one-crease", "-o", str(root)]).exit_code == 0
    spec = root / "one-crease.toml"
    result = runner.invoke(main, ["rgbd", "synth", str(spec), "-o", str(root / "capture"), "--views", "6"])
    assert result.exit_code == 0, result.output
    return runner, main, root, spec


def test_cli_pattern_writes_svg_png_json(cli_capture):
    runner, main, root, spec = cli_capture
    out = root / "print" / "one-crease.dots.svg"
    result = runner.invoke(main, ["pattern", str(spec), "-o", str(out), "--dot-seed", "4"])
    assert result.exit_code == 0, result.output
    svg = out.read_text()
    assert svg.count("<circle") == 400 and 'width="200mm"' in svg
    png, _ = read_image(out.with_suffix(".png"), kind="rgb")
    assert png.shape == (2401, 2401, 3)
    pattern = DotPattern.from_dict(json.loads(out.with_suffix(".json").read_text()))
    assert pattern.windows_unique and pattern.seed == 4
    again = runner.invoke(main, ["pattern", str(spec), "-o", str(out)])
    assert again.exit_code == 2 and "exists" in again.output


def test_cli_calibrate_reconstruct_fit(cli_capture):
    runner, main, root, spec = cli_capture
    cap = root / "capture"
    boards = sorted(str(p) for p in (cap / "checkerboard").glob("*.png"))
    cam = root / "cam.toml"
    result = runner.invoke(main, ["rgbd", "calibrate", *boards, "-o", str(cam)])
    assert result.exit_code == 0, result.output
    truth = read_rig(cap / "camera.true.toml")
    got = read_rig(cam)
    assert abs(got.colour.fx / truth.colour.fx - 1) < 0.005 and np.linalg.norm(got.t - truth.t) < 1.5
    rec = root / "recon"
    result = runner.invoke(main, ["rgbd", "reconstruct", str(cap), "--camera", str(cam), "--spec", str(spec),
                                  "-o", str(rec)])
    assert result.exit_code == 0, result.output
    dots = json.loads((rec / "dots.json").read_text())["dots"]
    assert len(dots) >= 380
    import trimesh

    assert len(trimesh.load(rec / "cloud.ply").vertices) > 5000
    surfaces = json.loads((rec / "summary.json").read_text())["surfaces"]
    faces = sum(line.startswith("f ") for line in (rec / "polygon.obj").read_text().splitlines())
    assert faces == sum(s["faces"] for s in surfaces if s["faces"]) - sum(
        1 for s in json.loads((rec / "rulings.json").read_text())["surfaces"] if s
        for f in s["faces"] if f["points"] < 3)
    fitted = root / "fitted.toml"
    result = runner.invoke(main, ["rgbd", "fit", str(cap), "--camera", str(cam), "--spec", str(spec),
                                  "-o", str(fitted), "--report", str(root / "fit.json")])
    assert result.exit_code == 0, result.output
    model = cf.load_spec(fitted)
    want = np.degrees(example("one-crease").model().creases[0].params["alpha"])
    assert np.abs(np.degrees(model.creases[0].params["alpha"]) - want).max() < 2.0
    report = json.loads((root / "fit.json").read_text())
    assert report["dot_rms_mm"] < 2.0
    # alpha's error estimate: the standard error plus twice the spread against the dots alone
    q = report["quality"]
    assert q["alpha_bound_deg"] == pytest.approx(max(np.add(report["alpha_se_deg"],
                                                            2 * np.asarray(report["alpha_spread_deg"]))), rel=1e-3)
    assert q["alpha_bound_deg"] >= np.abs(np.degrees(model.creases[0].params["alpha"]) - want).max()


def test_cli_hand_corners_file(cli_capture, tmp_path):
    runner, main, root, spec = cli_capture
    hand = {}
    for p in sorted((root / "capture" / "checkerboard").glob("*.png")):
        found = calibrate.find_corners(read_image(p, kind="grey")[0])
        if found is not None:
            hand[p.name] = found.tolist()
    boards = [p for p in sorted((root / "capture" / "checkerboard").glob("*.png")) if p.name in hand]
    corners = tmp_path / "corners.json"
    corners.write_text(json.dumps(hand))
    # blank images: only the file's corners can calibrate them
    blanks = []
    for p in boards:
        image, _ = read_image(p, kind="grey")
        write_image(tmp_path / p.name, np.zeros_like(image))
        blanks.append(str(tmp_path / p.name))
    result = runner.invoke(main, ["rgbd", "calibrate", *blanks, "--corners", str(corners),
                                  "-o", str(tmp_path / "cam.toml")])
    assert result.exit_code == 0, result.output
    hand[boards[0].name] = hand[boards[0].name][:5]
    corners.write_text(json.dumps(hand))
    bad = runner.invoke(main, ["rgbd", "calibrate", *blanks, "--corners", str(corners),
                               "-o", str(tmp_path / "cam2.toml")])
    assert bad.exit_code == 2 and "expected 54 corners" in bad.output


def test_cli_bad_input_is_one_line_exit_2(cli_capture, tmp_path):
    runner, main, root, spec = cli_capture
    cap = root / "capture"

    def run(*args):
        result = runner.invoke(main, ["rgbd", *args])
        assert result.exit_code == 2, result.output
        assert "Traceback" not in result.output and len(result.output.strip().splitlines()) == 1
        return result.output

    true_cam = str(cap / "camera.true.toml")
    # a missing image
    missing = tmp_path / "missing"
    missing.mkdir()
    assert "rgb.png: cannot read the image" in run("reconstruct", str(missing), "--spec", str(spec), "-o",
                                                   str(tmp_path / "r"), "--camera", true_cam)
    # depth and colour of different captures
    other = tmp_path / "other"
    result = runner.invoke(main, ["rgbd", "synth", str(spec), "-o", str(other), "--views", "0", "--seed", "1"])
    assert result.exit_code == 0
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    (mixed / "rgb.png").write_bytes((cap / "rgb.png").read_bytes())
    (mixed / "depth.png").write_bytes((other / "depth.png").read_bytes())
    assert "must come from one capture" in run("reconstruct", str(mixed), "--spec", str(spec), "-o", str(tmp_path / "r"),
                                               "--camera", true_cam)
    # a camera file without a needed field
    cam = tmp_path / "cam.toml"
    cam.write_text((cap / "camera.true.toml").read_text().replace("cx = ", "c_x = ", 1))
    assert "colour.cx: missing field 'cx'" in run("fit", str(cap), "--camera", str(cam), "--spec", str(spec),
                                                  "-o", str(tmp_path / "f.toml"))
    # a pattern where fewer than 3 dots are found
    blank = tmp_path / "blank"
    blank.mkdir()
    write_image(blank / "rgb.png", np.full((720, 1280, 3), 200, np.uint8))
    (blank / "depth.png").write_bytes((cap / "depth.png").read_bytes())
    # no pattern.json and no --dots: the pattern is never assumed
    out = run("reconstruct", str(blank), "--spec", str(spec), "-o", str(tmp_path / "r"), "--camera", true_cam)
    assert "no pattern.json" in out and "--pattern" in out
    out = run("reconstruct", str(blank), "--spec", str(spec), "-o", str(tmp_path / "r"), "--camera", true_cam,
              "--dots", "20x20")
    assert "found 0 dot(s)" in out
    assert not (tmp_path / "r").exists()  # nothing written, not even an empty folder
    # an unreadable image and a missing frame
    (blank / "rgb.png").write_bytes(b"junk")
    assert "rgb.png: not a readable image" in run("fit", str(blank), "--spec", str(spec), "-o", str(tmp_path / "f.toml"),
                                                  "--camera", true_cam)
    # a spec the fit cannot take is refused before any work (this capture folder does not even exist)
    runner.invoke(main, ["example", "one-crease-3d", "-o", str(tmp_path)])
    out = run("fit", str(tmp_path / "nowhere"), "--spec", str(tmp_path / "one-crease-3d.toml"), "-o",
              str(tmp_path / "f.toml"))
    assert "mode '3d'" in out
    # a depth scale that is not one
    assert "millimetres per unit" in runner.invoke(main, ["rgbd", "reconstruct", str(cap), "--spec", str(spec), "-o",
                                                          str(tmp_path / "r"), "--depth-scale", "cm"]).output
    assert "--frame 99" in run("synth", str(spec), "-o", str(tmp_path / "s"), "--frame", "99", "--views", "0")


def test_cli_without_opencv_says_how_to_install(cli_capture, monkeypatch):
    runner, main, root, spec = cli_capture
    monkeypatch.setitem(sys.modules, "cv2", None)  # import cv2 now raises ImportError
    result = runner.invoke(main, ["rgbd", "synth", str(spec), "-o", str(root / "x")])
    assert result.exit_code == 1 and "pip install 'curvedfold[rgbd]'" in result.output
    result = runner.invoke(main, ["pattern", str(spec), "-o", str(root / "x.svg")])
    assert result.exit_code == 1 and "OpenCV" in result.output
    result = runner.invoke(main, ["pattern", str(spec), "-o", str(root / "y.svg"), "--png-px-per-mm", "0"])
    assert result.exit_code == 0, result.output


def _small_rig_file(path: Path) -> str:
    """A camera file of the default rig at a quarter of its resolution (cheap to render: for
    tests of the folders, not of what is in the images)."""
    def small(cam):
        return Camera(cam.width // 4, cam.height // 4, cam.fx / 4, cam.fy / 4, (cam.cx + 0.5) / 4 - 0.5,
                      (cam.cy + 0.5) / 4 - 0.5, cam.distortion)

    rig = Rig.default()
    path.write_text(rig_toml(Rig(small(rig.colour), small(rig.depth), rig.R, rig.t), comment="small"))
    return str(path)


def test_cli_capture_folders_are_written_whole(cli_capture, tmp_path, monkeypatch):
    runner, main, root, spec = cli_capture
    out = tmp_path / "cap"
    small = ["--camera", _small_rig_file(tmp_path.parent / f"{tmp_path.name}-small.toml")]
    assert runner.invoke(main, ["rgbd", "synth", str(spec), "-o", str(out), "--views", "1", *small]).exit_code == 0
    assert len(list((out / "checkerboard").glob("*.png"))) == 2
    again = runner.invoke(main, ["rgbd", "synth", str(spec), "-o", str(out), "--views", "0", *small])
    assert again.exit_code == 2 and "--overwrite" in again.output
    # a re-run with fewer views replaces the whole folder: no stale view of the first run is left
    assert runner.invoke(main, ["rgbd", "synth", str(spec), "-o", str(out), "--views", "0",
                                "--overwrite", *small]).exit_code == 0
    assert not (out / "checkerboard").exists() and (out / "rgb.png").exists()
    # a folder of something else is never replaced
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("keep")
    refused = runner.invoke(main, ["rgbd", "synth", str(spec), "-o", str(other), "--views", "0", "--overwrite", *small])
    assert refused.exit_code == 2 and "something else" in refused.output
    assert (other / "notes.txt").read_text() == "keep"
    # an interrupted run leaves neither the folder nor a partial one
    import curvedfold.exchange.capture as capture_files

    calls = []

    def interrupted(path, *args, **kwargs):
        calls.append(path)
        if len(calls) > 1:
            raise KeyboardInterrupt
        return write_image(path, *args, **kwargs)

    monkeypatch.setattr(capture_files, "write_image", interrupted)
    runner.invoke(main, ["rgbd", "synth", str(spec), "-o", str(tmp_path / "killed"), "--views", "0", *small])
    assert len(calls) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cap", "mine"]


def test_cli_depth_in_tum_units_needs_its_scale(cli_capture, tmp_path):
    runner, main, root, spec = cli_capture
    cap = root / "capture"
    tum = tmp_path / "tum"
    tum.mkdir()
    depth, capture_id = read_image(cap / "depth.png", kind="depth")
    write_image(tum / "depth.png", (depth.astype(np.int64) * 5).astype(np.uint16), capture_id=capture_id)
    for name in ("rgb.png", "pattern.json"):
        (tum / name).write_bytes((cap / name).read_bytes())
    common = ["--spec", str(spec), "--camera", str(cap / "camera.true.toml"), "--no-rulings"]
    wrong = runner.invoke(main, ["rgbd", "reconstruct", str(tum), "-o", str(tmp_path / "r0"), *common])
    assert wrong.exit_code == 2 and "4.9" in wrong.output and "--depth-scale" not in wrong.output.split("Error")[0]
    assert "depth unit is wrong" in wrong.output and "0.2" in wrong.output
    good = runner.invoke(main, ["rgbd", "reconstruct", str(tum), "-o", str(tmp_path / "r1"), "--depth-scale", "tum",
                                *common])
    assert good.exit_code == 0, good.output
    mm = runner.invoke(main, ["rgbd", "reconstruct", str(cap), "-o", str(tmp_path / "r2"), *common])
    assert mm.exit_code == 0, mm.output
    a = json.loads((tmp_path / "r1" / "dots.json").read_text())["dots"]
    b = json.loads((tmp_path / "r2" / "dots.json").read_text())["dots"]
    assert [d["xyz_mm"] for d in a] == [d["xyz_mm"] for d in b]  # 5 x 0.2 mm is the same depth exactly
    # a depth unit a little off is a quality warning on stderr and exit 1; --accept-poor goes on
    poor = runner.invoke(main, ["rgbd", "reconstruct", str(tum), "-o", str(tmp_path / "r4"), "--depth-scale", "0.22",
                                *common])
    assert poor.exit_code == 1 and "warning: the dots' 3D spacing is 1.09" in poor.output, poor.output
    assert "depth unit" in poor.output
    assert json.loads((tmp_path / "r4" / "summary.json").read_text())["problems"]
    accepted = runner.invoke(main, ["rgbd", "reconstruct", str(tum), "-o", str(tmp_path / "r4"), "--depth-scale",
                                    "0.22", "--accept-poor", "--overwrite", *common])
    assert accepted.exit_code == 0 and "warning:" in accepted.output
    # capture.toml says it as well as the option
    (tum / "capture.toml").write_text('depth_scale_mm = 0.2\ndepth_frame = "depth"\n')
    assert runner.invoke(main, ["rgbd", "reconstruct", str(tum), "-o", str(tmp_path / "r3"), *common]).exit_code == 0


@pytest.mark.slow
def test_cli_depth_aligned_to_colour_and_no_camera_file(cli_capture, tmp_path):
    runner, main, root, spec = cli_capture
    cap = tmp_path / "aligned"
    made = runner.invoke(main, ["rgbd", "synth", str(spec), "-o", str(cap), "--views", "0", "--depth-frame", "colour"])
    assert made.exit_code == 0, made.output
    depth, _ = read_image(cap / "depth.png", kind="depth")
    assert depth.shape == (720, 1280)
    # the camera file of an aligned capture needs only the colour camera
    colour_only = tmp_path / "colour.toml"
    colour_only.write_text(dumps_toml({"colour": Rig.default().colour.to_dict()}))
    result = runner.invoke(main, ["rgbd", "reconstruct", str(cap), "--spec", str(spec), "--camera", str(colour_only),
                                  "-o", str(tmp_path / "rec"), "--no-rulings"])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "rec" / "summary.json").read_text())
    assert abs(summary["quality"]["spacing_ratio"] - 1) < 0.03 and summary["named"] >= 380
    # without a camera file the default rig is used only with a warning
    result = runner.invoke(main, ["rgbd", "reconstruct", str(cap), "--spec", str(spec), "-o", str(tmp_path / "rec2"),
                                  "--no-rulings"])
    assert "warning: no camera file" in result.output
