"""Random designs in every mode on random star-shaped sheets: valid meshes, tiling, exports.

Seeded, so a failure is reproducible; complements the hypothesis tests, which stay on the
rectangle."""

import json

import numpy as np
import pytest

import curvedfold as cf
from foldcheck import check_fold


def signed_area(p):
    return 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])


def random_model(rng):
    nv = rng.integers(3, 9)
    ang = np.sort(rng.uniform(0, 2 * np.pi, nv))
    rad = rng.uniform(60, 140, nv)
    paper = cf.Paper.polygon(np.c_[100 + rad * np.cos(ang), 100 + rad * np.sin(ang)])
    mode = rng.choice(["2d", "3d", "curves", "rulings"])
    n_c = rng.integers(2, 6)
    place = dict(length=rng.uniform(80, 400), samples=int(rng.integers(10, 120)),
                 start=rng.uniform(-20, 220, 2), heading=rng.uniform(-np.pi, np.pi),
                 assignment=rng.choice(["mountain", "valley"]))
    sign = rng.choice([-1, 1])
    if mode == "2d":
        c = cf.Crease.from_2d(k2d=sign * rng.uniform(0.003, 0.012, n_c), tau=rng.uniform(-0.001, 0.001, n_c),
                              alpha=np.radians(rng.uniform(10, 60, n_c)), **place)
    elif mode == "3d":
        c = cf.Crease.from_3d(k=sign * rng.uniform(0.004, 0.014, n_c), tau=rng.uniform(-0.001, 0.001, n_c),
                              alpha=np.radians(rng.uniform(10, 60, n_c)), **place)
    elif mode == "curves":
        k2d = sign * rng.uniform(0.003, 0.012, n_c)
        c = cf.Crease.from_curves(k2d=k2d, k=k2d / np.cos(np.radians(rng.uniform(15, 55, n_c))),
                                  tau=rng.uniform(-0.001, 0.001, n_c), **place)
    else:
        c = cf.Crease.from_ruling_angles(k2d=sign * rng.uniform(0.003, 0.012, n_c),
                                         beta_left=np.radians(rng.uniform(75, 105, n_c)),
                                         beta_right=np.radians(rng.uniform(75, 105, n_c)),
                                         alpha_mid=np.radians(rng.uniform(15, 50)), **place)
    return cf.FoldModel(paper, (c,), method=rng.choice(["analytic", "exact"]))


@pytest.mark.parametrize("seed", range(4))
def test_random_designs_tile_their_sheet_and_export_valid_files(seed, tmp_path):
    from test_exchange import fold_library_check

    rng = np.random.default_rng(1000 + seed)
    checked = 0
    written = []
    for _ in range(120):
        try:
            model = random_model(rng)
            mesh = model.mesh()
            report = model.report()
        except cf.CurvedFoldError:
            continue
        assert np.all(np.isfinite(mesh.vertices_3d))
        if report.crossings or report.rulings_across_crease:
            continue
        areas = np.array([signed_area(mesh.vertices_2d[f]) for f in mesh.faces])
        assert np.all(areas > -1e-9)
        assert areas.sum() == pytest.approx(model.paper.area, rel=1e-9)
        check_fold(json.loads(cf.to_bytes(model, "fold")), isometry_mm=max(1.0, 10 * report.isometry_max))
        for fmt in ("obj", "gltf", "svg", "report"):
            assert cf.to_bytes(model, fmt)
        written.append((cf.export(model, tmp_path / f"d{checked}.fold"), report.isometry_max))
        checked += 1
    assert checked >= 10
    for (path, iso), result in zip(written, fold_library_check([p for p, _ in written])):
        assert result["faces_not_found"] == 0, path
        # mesh hygiene (edges under 0.5 mm merged, docs/origami-simulator.md) costs the file
        # at most 0.02 mm of isometry beyond the model's own figure (measured: 0.011 mm, where
        # bunched ruling ends on a bending surface thin out)
        assert result["worst_isometry"] <= max(1e-9, 1.01 * iso + 1e-12) + 0.02, path
