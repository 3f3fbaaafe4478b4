"""The exact construction: every face planar and congruent, angle sums 2 pi, to rounding."""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import curvedfold as cf
from curvedfold.developability import angle_sum_errors, face_flatness, face_isometry
from curvedfold.exact import cone_intersection
from curvedfold.exchange import to_bytes
from designs import DESIGNS, make_crease
from foldcheck import check_fold

PAPER = cf.Paper.rectangle(200.0, 200.0)


def exact(mode="2d", design=0, samples=100, **kw):
    return cf.FoldModel(PAPER, (make_crease(mode, DESIGNS[mode][design], samples, **kw),),
                        method="exact")


def assert_exact(mesh, tol_mm=1e-9, tol_rad=1e-11):
    assert face_flatness(mesh).max() <= tol_mm
    assert face_isometry(mesh).max() <= tol_mm
    assert np.abs(angle_sum_errors(mesh)).max() <= tol_rad


def test_cone_intersection_exact_case():
    u = np.array([1.0, 0.0, 0.0])
    v = np.array([0.0, 1.0, 0.0])
    e, margin = cone_intersection(u, v, np.cos(1.0), np.cos(1.2), np.array([0.0, 0.0, 1.0]))
    assert e @ u == pytest.approx(np.cos(1.0), abs=1e-15)
    assert e @ v == pytest.approx(np.cos(1.2), abs=1e-15)
    assert e[2] > 0 and abs(np.linalg.norm(e) - 1) < 1e-15 and margin > 0
    e2, _ = cone_intersection(u, v, np.cos(1.0), np.cos(1.2), np.array([0.0, 0.0, -1.0]))
    assert e2[2] < 0


@pytest.mark.parametrize("mode", list(DESIGNS))
@pytest.mark.parametrize("samples", [20, 40, 100, 1000])
def test_bundled_designs_are_exact_at_every_resolution(mode, samples):
    for design in range(3):
        model = exact(mode, design, samples)
        assert_exact(model.mesh())
        r = model.report()
        assert r.flatness_max <= 1e-9 and r.isometry_max <= 1e-9 and r.angle_sum_max <= 1e-11
        assert r.exact_margin > 0.1


@pytest.mark.parametrize("name", ["one-crease", "one-crease-3d", "one-crease-curves", "one-crease-rulings",
                                  "s-crease"])
def test_bundled_examples(name, tmp_path):
    from importlib import resources

    path = tmp_path / f"{name}.toml"
    text = (resources.files("curvedfold") / "examples" / f"{name}.toml").read_text()
    path.write_text(text + '\n[mesh]\nmethod = "exact"\n')
    model = cf.load_spec(path)
    assert model.method == "exact"
    assert_exact(model.mesh())
    for n in (20, 40, 1000):
        assert_exact(model.replace(creases=(model.crease.replace(samples=n),)).mesh())
    # FOLD and OBJ of the exact model pass the core's checks at 1e-9 mm
    assert model.report().crossings == 0
    check_fold(json.loads(to_bytes(model, "fold", min_edge_mm=0.0)), isometry_mm=1e-9)
    # with the default hygiene (edges under 0.5 mm merged) the exact model's file moves a
    # vertex by less than 0.5 mm where the surface barely bends: isometric to 1e-4 mm
    check_fold(json.loads(to_bytes(model, "fold")), isometry_mm=1e-4)
    obj = to_bytes(model, "obj").decode().splitlines()
    v = np.array([l.split()[1:] for l in obj if l.startswith("v ")], dtype=float)
    np.testing.assert_allclose(v, model.mesh().vertices_3d, atol=1e-9)


def test_distance_from_the_analytic_mesh_converges():
    dev = {n: exact(samples=n).report().exact_deviation_mm for n in (50, 100, 200)}
    assert dev[100] <= 0.5
    assert dev[50] / dev[100] >= 1.9 and dev[100] / dev[200] >= 1.9  # at least first order
    assert dev[50] / dev[100] >= 3.5  # measured: second order


def test_exact_keeps_the_analytic_pattern_and_mesh_method_switch():
    analytic = cf.FoldModel(PAPER, (make_crease("2d", DESIGNS["2d"][0], 80),))
    ex = analytic.mesh(method="exact")
    an = analytic.mesh()
    np.testing.assert_array_equal(ex.vertices_2d, an.vertices_2d)
    np.testing.assert_array_equal(ex.face_indices, an.face_indices)
    assert np.abs(ex.vertices_3d - an.vertices_3d).max() < 0.05
    assert_exact(ex)
    with pytest.raises(cf.GeometryError, match="analytic, exact"):
        cf.FoldModel(PAPER, analytic.creases, method="best")


def test_exact_motion_every_frame_and_flat_end():
    motion = exact(samples=60).motion(frames=9)
    for m in motion.meshes:
        assert_exact(m)
    end = motion.mesh(8)
    assert np.all(end.vertices_3d[:, 2] == 0.0)
    np.testing.assert_allclose(end.vertices_3d[:, :2], end.vertices_2d, atol=1e-12)
    margins = [r.exact_margin for r in motion.reports()]
    assert margins[-1] == 0.0 and all(m > 0 for m in margins[:-1])
    assert np.all(np.diff(margins) < 0)  # the cones close in as the sheet unfolds
    # the batch path (numpy) and the single path (floats) give the same frame
    frame = cf.FoldModel(PAPER, (motion.frames.crease[4],), method="exact",
                         flat_beta=motion.frames.flat_beta)
    np.testing.assert_allclose(frame.mesh().vertices_3d, motion.mesh(4).vertices_3d, atol=1e-12)


def test_near_flat_states_stay_exact_and_finite():
    for alpha in (1e-3, 1e-5, 1e-7):
        c = cf.Crease.from_2d(k2d=[0.00625, 0.00714, 0.00667], alpha=[alpha, 1.1 * alpha, alpha],
                              tau=[0.0, 1e-3 * alpha, 0.0], length=260.0, samples=60,
                              start=(-14.0, 17.0), heading=np.radians(50))
        mesh = cf.FoldModel(PAPER, (c,), method="exact").mesh()
        assert np.all(np.isfinite(mesh.vertices_3d))
        assert face_isometry(mesh).max() <= 1e-9
        assert np.abs(mesh.vertices_3d[:, 2]).max() < 1e3 * alpha


#: the generated cases of test_random_designs_are_exact that must be built (not rejected) for it to count (derandomized: the
#: same cases every run)
MIN_BUILT_RANDOM_DESIGNS_ARE_EXACT = 5


def test_random_designs_are_exact():
    built = []

    @settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
    @given(
        k2d=st.lists(st.floats(0.004, 0.01), min_size=2, max_size=5),
        alpha=st.lists(st.floats(5.0, 60.0), min_size=2, max_size=5),
        tau=st.lists(st.floats(-0.001, 0.001), min_size=2, max_size=5),
        samples=st.sampled_from([20, 40, 100]),
    )
    def case(k2d, alpha, tau, samples):
        try:
            c = cf.Crease.from_2d(k2d=k2d, alpha=np.radians(alpha), tau=tau, length=260.0,
                                  samples=samples, start=(-14.0, 17.0), heading=np.radians(50))
            model = cf.FoldModel(PAPER, (c,), method="exact")
            mesh = model.mesh()
        except cf.CurvedFoldError:
            return
        if model.report().crossings:
            return  # crossing rulings are no foldable pattern
        built.append(1)
        assert_exact(mesh)

    case()
    assert len(built) >= MIN_BUILT_RANDOM_DESIGNS_ARE_EXACT, f"only {len(built)} generated cases were built"


