"""curvedfold fit: target readers, the fit to points of a known design and to an analytic target."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from curvedfold.cli import main
from curvedfold.errors import GeometryError, SpecError
from curvedfold.exchange.points import read_target
from curvedfold.fitting import Controls, rotation_vector
from curvedfold.geometry import rotation_from_vector
from curvedfold.spec import read_spec
from curvedfold.target import fit_target, sample_target

EXAMPLES = Path(__file__).parent.parent / "curvedfold" / "examples"


@pytest.fixture(scope="module")
def known():
    """A design near the bundled one-crease (alpha +3 deg and scaled by 1.1 along the
    crease, tau shifted), its mesh, and its points posed by a rigid motion."""
    model = read_spec(EXAMPLES / "one-crease.toml").model()
    c = Controls(model)
    m = len(c.design_values[0])
    truth = c.start.copy()
    truth[:m] = 1.1 * truth[:m] + np.radians(3.0)
    truth[m:] += 3e-4
    mesh = c.build(truth).mesh()
    R = rotation_from_vector(np.array([0.1, -0.2, 0.3]))
    t = np.array([20.0, -10.0, 5.0])
    return model, c, truth, mesh, R, t


def _posed_points(known, count, noise, seed):
    model, c, truth, mesh, R, t = known
    pts = sample_target(mesh.vertices_3d, mesh.triangles, count, seed=seed)
    rng = np.random.default_rng(seed)
    return pts @ R.T + t + rng.normal(scale=noise, size=pts.shape)


def _pose_error(fit, R, t):
    return np.degrees(np.linalg.norm(rotation_vector(fit.R @ R.T))), np.linalg.norm(fit.t - t)


def test_fit_recovers_a_known_design_from_noisy_points(known):
    model, c, truth, mesh, R, t = known
    noise = 0.2
    fit = fit_target(model, _posed_points(known, 500, noise, 1), max_points=500)
    # distances fall to the noise (the normal component of isotropic noise is its sigma)
    assert fit.start_rms_mm > 1.0
    assert fit.rms_mm < 1.3 * noise
    m = len(c.design_values[0])
    # the interior control values are well seen; the end ones (whose splines reach past the
    # sheet) less so
    alpha_err = np.degrees(np.abs(fit.values[:m] - truth[:m]))
    tau_err = np.abs(fit.values[m:] - truth[m:])
    assert alpha_err[1:-1].max() < 1.0 and alpha_err.max() < 3.0
    assert tau_err[1:-1].max() < 5e-4 and tau_err.max() < 4e-3
    rot, shift = _pose_error(fit, R, t)
    assert rot < 0.6 and shift < 1.5
    assert fit.report.crossings == 0
    # the fit moved every alpha towards the truth
    assert np.all(np.abs(fit.values[:m] - truth[:m]) < np.abs(c.start[:m] - truth[:m]))


@pytest.mark.slow
def test_fit_recovers_a_known_design_at_half_a_millimetre_of_noise(known):
    model, c, truth, mesh, R, t = known
    fit = fit_target(model, _posed_points(known, 3000, 0.5, 2), max_points=1500)
    assert fit.rms_mm < 0.6
    m = len(c.design_values[0])
    assert np.degrees(np.abs(fit.values[:m] - truth[:m])).max() < 2.0
    rot, shift = _pose_error(fit, R, t)
    assert rot < 0.5 and shift < 1.5


def _cylinder(radius=150.0, width=200.0, height=160.0, count=2500, seed=0):
    """Points on a section of a cylinder (axis along y), arc length ``width`` across."""
    rng = np.random.default_rng(seed)
    s = rng.uniform(-width / 2, width / 2, count)
    y = rng.uniform(-height / 2, height / 2, count)
    phi = s / radius
    return np.c_[radius * np.sin(phi), y, radius * (np.cos(phi) - 1.0)]


@pytest.mark.slow
def test_fit_to_an_analytic_cylinder_gets_nearer():
    model = read_spec(EXAMPLES / "one-crease.toml").model()
    pts = _cylinder()
    fit = fit_target(model, pts, max_points=1200)
    # a creased sheet cannot be a cylinder: the fit unfolds it towards one (alpha falls) and gets
    # nearer, no more (measured: RMS 8.3 -> 6.7 mm on the CLI's cylinder of docs/fit.md)
    assert fit.report.crossings == 0
    assert fit.rms_mm < 0.95 * fit.start_rms_mm
    assert np.isfinite(fit.max_mm)


def test_sample_target_lies_on_the_mesh(known):
    *_, mesh, R, t = known
    pts = sample_target(mesh.vertices_3d, mesh.triangles, 200, seed=0)
    from curvedfold.closest import point_mesh_distance

    d, _ = point_mesh_distance(pts, mesh.vertices_3d[mesh.triangles])
    assert d.max() < 1e-9


# -- readers ------------------------------------------------------------------------------

def _write_ply_binary(path, pts, faces):
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(pts)}\nproperty float x\n"
            f"property float y\nproperty float z\nproperty uchar red\nelement face {len(faces)}\n"
            "property list uchar int vertex_indices\nend_header\n").encode()
    body = b"".join(struct.pack("<fffB", *p, 7) for p in pts)
    body += b"".join(struct.pack("<Biii", 3, *f) for f in faces)
    path.write_bytes(head + body)


def test_readers_agree_on_one_mesh(tmp_path, known):
    *_, mesh, _, _ = known
    arr = mesh.vertices_3d.astype(np.float32).astype(float)
    pts, tri = arr.tolist(), mesh.triangles.tolist()
    (tmp_path / "a.csv").write_text("x,y,z\n" + "\n".join(f"{x!r},{y!r},{z!r}" for x, y, z in pts) + "\n")
    (tmp_path / "a.obj").write_text("# mesh\n" + "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in pts)
                                    + "".join(f"f {a + 1}/1 {b + 1} {c - len(pts)}\n" for a, b, c in tri))
    (tmp_path / "a.ply").write_text(f"ply\nformat ascii 1.0\nelement vertex {len(pts)}\nproperty double x\n"
                                    f"property double y\nproperty double z\nelement face {len(tri)}\n"
                                    "property list uchar int vertex_indices\nend_header\n"
                                    + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in pts)
                                    + "".join(f"3 {a} {b} {c}\n" for a, b, c in tri))
    _write_ply_binary(tmp_path / "b.ply", pts, tri)
    p, f = read_target(tmp_path / "a.csv")
    assert f is None and np.allclose(p, arr)
    for name in ("a.obj", "a.ply", "b.ply"):
        p, f = read_target(tmp_path / name)
        assert np.allclose(p, arr, atol=1e-4), name
        assert np.array_equal(f, mesh.triangles), name


def test_glb_reader_reads_our_own_export_in_mm(tmp_path, known):
    import trimesh

    model = known[0]
    from curvedfold.exchange import export

    export(model, tmp_path / "m.glb")
    p, f = read_target(tmp_path / "m.glb")
    scene = trimesh.load(tmp_path / "m.glb", force="mesh")
    assert np.allclose(np.sort(p, axis=0), np.sort(1000.0 * scene.vertices, axis=0), atol=1e-3)
    assert len(f) == len(scene.faces)
    mesh = model.mesh()
    assert abs(p[:, 2].max() - mesh.vertices_3d[:, 2].max()) < 0.05 or abs(p.max() - mesh.vertices_3d.max()) < 0.05


@pytest.mark.parametrize("name, text, field", [
    ("bad.csv", "1,2,3\n4,five,6\n", "row 2"),
    ("bad.csv", "1,2\n", "row 1"),
    ("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "face[0]"),
    ("bad.obj", "v 0 0 nan\n", "vertex[0]"),
    ("bad.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nend_header\n1 2\n3 4\n", "vertex.z"),
    ("bad.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\nproperty float y\n"
                "property float z\nend_header\n", "element vertex"),
    ("bad.glb", "glTF....", "header"),
    ("bad.xyz", "1 2 3", ""),
])
def test_bad_target_files_name_the_file_and_field(tmp_path, name, text, field):
    path = tmp_path / name
    path.write_bytes(text.encode())
    with pytest.raises(SpecError) as err:
        read_target(path)
    assert str(path) in str(err.value) and field in str(err.value)
    assert "\n" not in str(err.value)


# -- the command ----------------------------------------------------------------------------

def test_cli_fit_writes_a_spec_that_builds_the_fitted_design(tmp_path, known):
    """The design's own points (shifted): the fit stays at the design, and OUT.toml builds
    the fitted model with the values of the report."""
    model = known[0]
    mesh = model.mesh()
    pts = sample_target(mesh.vertices_3d, mesh.triangles, 300, seed=4) + [5.0, -3.0, 2.0]
    (tmp_path / "t.csv").write_text("\n".join(",".join(repr(v) for v in p) for p in pts.tolist()))
    run = CliRunner().invoke(main, ["fit", str(EXAMPLES / "one-crease.toml"), "--target", str(tmp_path / "t.csv"),
                                    "-o", str(tmp_path / "fit.toml"), "--report", str(tmp_path / "fit.json"),
                                    "--max-points", "300", "--max-evaluations", "120"])
    assert run.exit_code == 0, run.output
    assert "RMS" in run.output and "alpha[0]" in run.output and "developability" in run.output
    rep = json.loads((tmp_path / "fit.json").read_text())
    # exact distances: the fit returns to the design and the shift (measured 1e-8 mm RMS, the
    # shift to 1e-8 mm; with the old nearest-candidate search it stopped early, 0.5 mm off
    # on one machine and not on another)
    assert rep["rms_mm"] < 1e-3 and set(rep["controls"]) == set(Controls(model).names)
    assert np.allclose(rep["pose"]["translation_mm"], [5.0, -3.0, 2.0], atol=1e-3)
    again = read_spec(tmp_path / "fit.toml").model()
    alpha = [rep["controls"][f"alpha[{i}]"]["fitted"] for i in range(len(again.creases[0].controls["alpha"]))]
    assert np.allclose(again.creases[0].controls["alpha"], alpha, rtol=0, atol=1e-12)
    # no overwrite without --overwrite
    run = CliRunner().invoke(main, ["fit", str(EXAMPLES / "one-crease.toml"), "--target", str(tmp_path / "t.csv"),
                                    "-o", str(tmp_path / "fit.toml")])
    assert run.exit_code == 2


def test_cli_fit_bad_input_is_one_line_exit_2(tmp_path):
    (tmp_path / "t.csv").write_text("1,2,3\nx,y\n")
    spec = str(EXAMPLES / "one-crease.toml")
    for args, field in ((["--target", str(tmp_path / "t.csv")], "t.csv: row 2"),
                         (["--target", str(tmp_path / "missing.ply")], "missing.ply"),
                         (["--target", str(tmp_path / "t.csv"), "--max-points", "0"], "--max-points")):
        run = CliRunner().invoke(main, ["fit", spec, *args, "-o", str(tmp_path / "o.toml")])
        assert run.exit_code == 2, run.output
        last = run.output.strip().splitlines()
        assert field in last[-1]
        if "max-points" not in field:
            assert len(last) == 1
    assert not (tmp_path / "o.toml").exists()


def test_a_fit_of_an_unfit_crease_mode_says_why():
    spec = read_spec(EXAMPLES / "one-crease-3d.toml")
    with pytest.raises(GeometryError, match="mode"):
        fit_target(spec.model(), np.zeros((10, 3)))


@pytest.mark.slow
def test_fit_of_a_rotational_design_moves_its_folded_state_towards_the_points():
    """Points on the whole model of the bundled sphere-n6's folded state (0.3 mm noise); the
    fit starts 2 degrees less folded with 10 % less torsion (about 3.5 minutes here)."""
    from test_spheres import N6_STATE

    from curvedfold.rotational import RotationalDesign, State
    from curvedfold.target import _RotationalProblem

    design = RotationalDesign(n=6, k2d=[0.001, 0.001], samples=50, name="n6")
    truth = N6_STATE
    tri = _RotationalProblem(design.with_keyframe(0, truth), 0.0).triangles(truth.vector)
    pts = sample_target(tri.reshape(-1, 3), np.arange(3 * len(tri)).reshape(-1, 3), 1500, seed=0)
    pts += np.random.default_rng(0).normal(scale=0.3, size=pts.shape)
    start = State(truth.alpha - np.radians(2.0), 0.9 * truth.tau, truth.pose)
    fit = fit_target(design.with_keyframe(0, start), pts, max_points=800, pose=(np.eye(3), np.zeros(3)))
    # Measured 0.136 of the start (0.307 of 2.26 mm: the noise), alpha within 0.35 degrees,
    # 19 steps, 75 s CPU on the loaded machine, since the distances are exact (target._closest). The candidate search before missed the
    # nearest of the long thin triangles by up to 2 mm and jumped with the mesh's last bits:
    # the finite differences broke and the fit stopped early (xtol) at 0.35-0.61 of the start.
    assert fit.rms_mm < 0.35 * fit.start_rms_mm
    assert fit.rms_mm < 1.3 * 0.3
    assert np.degrees(np.abs(fit.values[:4] - truth.alpha)).max() < 0.5
    assert 0 in dict(fit.fitted.keyframes)


def test_a_fit_of_a_sheet_with_added_creases_is_refused_in_one_line(tmp_path):
    run = CliRunner().invoke(main, ["fit", str(EXAMPLES / "three-creases.toml"), "--target",
                                    str(EXAMPLES / "three-creases.toml"), "-o", str(tmp_path / "o.toml")])
    assert run.exit_code == 2 and "expected a target file ending in" in run.output
    (tmp_path / "t.csv").write_text("0,0,0\n1,0,0\n0,1,0\n1,1,1\n")
    run = CliRunner().invoke(main, ["fit", str(EXAMPLES / "three-creases.toml"), "--target",
                                    str(tmp_path / "t.csv"), "-o", str(tmp_path / "o.toml")])
    assert run.exit_code == 1 and "added creases" in run.output
    assert len(run.output.strip().splitlines()) == 1 and not (tmp_path / "o.toml").exists()


def test_nearest_points_are_exact_on_long_thin_triangles():
    """The ruled strips of a folded sheet are triangles 300 mm long and a few wide; every
    point's distance is the brute-force one, signed by the nearest triangle's normal."""
    from curvedfold.closest import point_mesh_distance
    from curvedfold.target import _closest

    rng = np.random.default_rng(3)
    s = np.linspace(0.0, 1.0, 61)
    lo = np.c_[20 * np.cos(2 * s), 20 * np.sin(2 * s), 5 * s]                 # the crease side
    hi = np.c_[300 * np.cos(2 * s + 0.1), 300 * np.sin(2 * s + 0.1), 40 * s ** 2]   # the rim
    tri = np.concatenate([np.stack([lo[:-1], hi[:-1], hi[1:]], 1), np.stack([lo[:-1], hi[1:], lo[1:]], 1)])
    pts = tri[rng.integers(len(tri), size=400)].mean(axis=1) + rng.normal(scale=4.0, size=(400, 3))
    d, near = _closest(pts, tri)
    brute, _ = point_mesh_distance(pts, tri)
    np.testing.assert_allclose(np.abs(d), brute, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(near - pts, axis=1), brute, rtol=0, atol=1e-9)
