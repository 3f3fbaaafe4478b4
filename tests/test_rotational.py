"""Rotationally symmetric designs (thesis chapter 9): symmetry, the flat frame, the gap
metric, keyframe interpolation, isometry of the segments, the optimiser, spec and CLI."""

import json
import math
import os
import tomllib

import numpy as np
import pytest

from curvedfold.developability import face_isometry
from curvedfold.errors import GeometryError, SpecError
from curvedfold.rotational import (
    RotationalDesign,
    RotationalMotion,
    State,
    check_state,
    gap_between,
    keep_rulings,
    optimise_keyframes,
    optimise_state,
    resample,
)
from curvedfold.spec import RotationalSpec, spec_from_dict

EXAMPLES = ("sphere-n6", "sphere-n6-k1", "sphere-n5", "sphere-n8", "sphere-n6-skew")


def design(n=6, samples=60, **kw):
    return RotationalDesign(n=n, k2d=[0.001, 0.001], samples=samples, **kw)


def folded(alpha_deg=60.0, cot=2.6, k2d=0.001):
    """A state with every boundary crease in a plane region of its segment (rulings
    slanted to the rim), its pose fitted: the family the optimiser finds."""
    a = np.radians([alpha_deg] * 4)
    return State(a, cot * k2d * np.tan(a), np.zeros(4))


def posed(d, state):
    mesh = d.segment(state).mesh()
    return State(state.alpha, state.tau, d.fit_pose(mesh, d.aligned_pose(mesh)))


@pytest.fixture(scope="module")
def n6():
    d = design()
    return d, posed(d, folded())


# -- symmetry and the flat frame -----------------------------------------------------------------

@pytest.mark.parametrize("n", [3, 5, 6, 8])
def test_whole_model_has_exact_n_fold_symmetry(n):
    d = design(n)
    state = posed(d, folded(50.0))
    whole = d.whole_mesh(state)
    seg = d.segment(state).mesh()
    v = len(seg.vertices_3d)
    assert len(whole.vertices_3d) == n * v
    first = whole.vertices_3d[:v]
    for i in range(n):
        c, s = math.cos(2 * math.pi * i / n), math.sin(2 * math.pi * i / n)
        rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        np.testing.assert_allclose(whole.vertices_3d[i * v:(i + 1) * v], first @ rz.T, rtol=0, atol=1e-12)
        np.testing.assert_allclose(whole.vertices_2d[i * v:(i + 1) * v], seg.vertices_2d @ rz[:2, :2].T,
                                   rtol=0, atol=1e-12)


def test_flat_frame_is_the_whole_crease_pattern():
    d = design(6)
    whole = d.whole_mesh(d.flat)
    np.testing.assert_allclose(whole.vertices_3d[:, :2], whole.vertices_2d, atol=1e-12)
    assert np.abs(whole.vertices_3d[:, 2]).max() < 1e-12
    area = 0.0
    for ring in whole.faces:
        p = whole.vertices_2d[ring]
        area += 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))
    assert area == pytest.approx(math.pi * (300.0 ** 2 - 8.0 ** 2), rel=2e-3)   # the disc, tiled
    kinds = set(whole.edge_kind.tolist())
    assert "boundary" in kinds and "crease" in kinds
    assert set(whole.edge_assignment[whole.edge_kind == "boundary"].tolist()) == {"M"}


def test_flat_frame_has_zero_gap_and_its_motion_frame_is_the_pattern(n6):
    d, state = n6
    mesh = d.segment(d.flat).mesh()
    assert d.gap(mesh, d.flat.pose).max() < 1e-9
    motion = RotationalMotion(d.with_keyframe(0, state))
    last = motion.meshes[-1]
    np.testing.assert_allclose(last.vertices_3d[:, :2], last.vertices_2d, atol=1e-12)


def test_fold_files_join_outline_edges_too_short_for_the_fold_library(n6):
    # a ruling end a fraction of a micrometre from a corner of the disc's polygon makes an
    # outline edge that the FOLD library cannot order around its vertex; the exporter drops
    # that corner (it carries no fold) and moves the outline by less than the tolerance
    d, state = n6
    mesh = d.whole_mesh(state)
    e = mesh.edges
    length = np.linalg.norm(mesh.vertices_2d[e[:, 0]] - mesh.vertices_2d[e[:, 1]], axis=1)
    outline = length[mesh.edge_kind == "outline"]
    tol = float(np.sort(outline)[0]) * 1.0001            # the shortest (one per segment)
    clean = mesh.without_short_outline_edges(tol)
    dropped = len(mesh.vertices_2d) - len(clean.vertices_2d)
    assert dropped == np.count_nonzero(outline < tol) == d.n
    assert len(mesh.edges) - len(clean.edges) == dropped and clean.n_faces == mesh.n_faces
    assert clean.face_sizes.sum() == mesh.face_sizes.sum() - dropped
    kept = {tuple(np.round(p, 9)) for p in clean.vertices_2d}
    assert all(tuple(np.round(p, 9)) in kept for p in mesh.vertices_2d[mesh.vertex_interior])
    assert face_isometry(clean).max() <= face_isometry(mesh).max() + 1e-12
    assert mesh.without_short_outline_edges(1e-12) is mesh


# -- the gap metric (9.2.2) -----------------------------------------------------------------------

def test_gap_of_identical_boundary_creases_is_zero():
    t = np.linspace(0, 1, 200)
    curve = np.c_[250 * t, 30 * np.sin(3 * t), 40 * t ** 2]
    assert gap_between(resample(curve, 50), curve).max() < 1e-12


@pytest.mark.parametrize("offset", [0.4, 1.7, 6.0])
def test_gap_metric_gives_a_known_offset(offset):
    # a circular arc and the concentric arc offset by `offset`: every reference point is
    # `offset` from the other polyline (less the chord sagitta of its fine edges)
    a = np.linspace(0.0, 1.2, 2001)
    inner = 200.0 * np.c_[np.cos(a), np.sin(a), np.zeros_like(a)]
    outer = (200.0 + offset) * np.c_[np.cos(a), np.sin(a), np.zeros_like(a)] + [0, 0, 0]
    d = gap_between(resample(outer, 50), inner)
    np.testing.assert_allclose(d, offset, atol=1e-3)
    # a straight pair lifted out of plane by the offset: exact
    line = np.c_[np.linspace(0, 300, 7), np.zeros(7), np.zeros(7)]
    assert gap_between(resample(line + [0, 0, offset], 50), line) == pytest.approx(np.full(50, offset))


def test_gap_of_a_design_matches_its_definition(n6):
    d, state = n6
    mesh = d.segment(state).mesh()
    ri, li = d.boundary_vertices(mesh)
    left = d.place(mesh.vertices_3d[li], state.pose, 0)
    right1 = d.place(mesh.vertices_3d[ri], state.pose, 1)
    ref = resample(left, 50)
    brute = [min(np.linalg.norm(p - (a + np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1) * (b - a)))
                 for a, b in zip(right1[:-1], right1[1:])) for p in ref]
    np.testing.assert_allclose(d.gap(mesh, state.pose), brute, atol=1e-9)
    # the left boundary reference points run from the hole to the rim at equal intervals
    steps = np.linalg.norm(np.diff(ref, axis=0), axis=1)
    assert steps.std() < 0.02 * steps.mean() or np.ptp(steps) < 1e-6 * d.radius


def test_plane_boundary_regions_close_the_gap(n6):
    # rulings slanted to the rim leave each straight boundary crease in a plane region of
    # its segment: a straight line in 3D, and the pyramid pose puts neighbours together
    d, state = n6
    mean, top, crossings = check_state(d, state)
    assert crossings == 0
    assert mean < 0.2 and top < 2.0
    # rulings perpendicular to the crease (tau = 0) reach the boundaries and bend them
    bent = posed(d, folded(cot=0.0))
    assert check_state(d, bent)[0] > 5 * mean


def test_boundary_folds_are_mountains_and_overfolding_is_refused(n6):
    d, state = n6
    whole = d.whole_mesh(state)
    boundary = whole.edge_kind == "boundary"
    crease = whole.edge_kind == "crease"
    assert set(whole.edge_assignment[crease].tolist()) == {"V"}
    assert set(whole.edge_assignment[boundary].tolist()) == {"M"}
    assert np.all(whole.edge_fold_angle[boundary] < 0) and np.all(whole.edge_fold_angle[crease] > 0)
    # the whole model is the segments' mirror image: the crease a valley
    seg = d.segment(state).mesh()
    np.testing.assert_allclose(whole.vertices_3d[:len(seg.vertices_3d)],
                               d.place(seg.vertices_3d, state.pose) * [1, 1, -1], atol=1e-12)
    assert d.overfolded(seg, state) == 0
    report = RotationalMotion(d.with_keyframe(0, state)).frames[0].report(collisions=True)
    assert report.boundary_overfolded == 0 and report.collisions == 0 and report.ok
    assert report.boundary_fold_max_deg == pytest.approx(-whole.edge_fold_angle[boundary].min())
    # folded on to the meridian's alpha the boundaries pass 180 degrees: inadmissible
    far = posed(d, folded(84.7, 2.8))
    assert d.overfolded(d.segment(far).mesh(), far) > 0
    assert check_state(d, far)[2] > 0


# -- keyframes and interpolation -------------------------------------------------------------------

def test_frames_between_keyframes_are_linear_in_alpha_tau_and_pose():
    d = design()
    k0 = State(np.radians([60, 62, 64, 66]), [0.004, 0.005, 0.006, 0.007], [0.1, -0.2, 3.0, 4.0])
    k8 = State(np.radians([30, 31, 32, 33]), [0.001, 0.002, 0.001, 0.002], [0.05, -0.1, 1.0, 2.0])
    states = d.with_keyframe(0, k0).with_keyframe(8, k8).states()
    assert len(states) == d.frames + 1
    for f in range(9):
        w = f / 8
        np.testing.assert_allclose(states[f].vector, (1 - w) * k0.vector + w * k8.vector, atol=1e-15)
    for f in range(8, 21):
        w = (f - 8) / 12
        np.testing.assert_allclose(states[f].vector, (1 - w) * k8.vector, atol=1e-15)
    assert not np.any(states[-1].vector)
    # replacing a keyframe keeps one per frame
    again = d.with_keyframe(0, k0).with_keyframe(0, k8)
    assert [f for f, _ in again.keyframes] == [0]


def test_keep_rulings_keeps_the_ruling_angles():
    from curvedfold.rulings import ruling_angles

    ref = State(np.radians([70.0] * 4), [0.01] * 4, np.zeros(4))
    alpha = np.radians([35.0] * 4)
    tau = keep_rulings(ref, alpha)
    k2d = 0.001
    k_ref, k_new = k2d / np.cos(ref.alpha), k2d / np.cos(alpha)
    np.testing.assert_allclose(ruling_angles(k_new, tau, alpha, np.zeros(4)),
                               ruling_angles(k_ref, ref.tau, ref.alpha, np.zeros(4)), atol=1e-12)


# -- isometry of every segment ---------------------------------------------------------------------

def test_every_segment_is_isometric_to_its_pattern_at_second_order():
    worst = []
    for samples in (50, 100, 200):
        d = design(samples=samples)
        state = folded(55.0)
        mesh = d.segment(state).mesh()
        worst.append(face_isometry(mesh).max())
        whole = d.whole_mesh(state)
        assert face_isometry(whole).max() == pytest.approx(worst[-1], rel=1e-6, abs=1e-12)
    assert worst[0] / worst[1] > 3.5 and worst[1] / worst[2] > 3.5, worst


# -- the optimiser ----------------------------------------------------------------------------------

def test_gap_jacobian_matches_central_differences_and_the_pose_fit_lowers_the_gap(n6):
    d, state = n6
    mesh = d.segment(state).mesh()
    pose = d.aligned_pose(mesh) + np.array([0.01, -0.02, 0.3, 0.2])
    gap, jac = d._gap_with_jacobian(mesh, pose)
    np.testing.assert_allclose(gap, d.gap(mesh, pose), rtol=0, atol=1e-12)
    h = 1e-6
    numeric = np.stack([(d.gap(mesh, pose + h * e) - d.gap(mesh, pose - h * e)) / (2 * h) for e in np.eye(4)], -1)
    assert np.abs(jac - numeric).max() < 1e-4 * np.abs(numeric).max()
    np.testing.assert_allclose(d.gaps(mesh, np.stack([pose, pose + 0.01]))[0], gap, rtol=0, atol=1e-12)
    fitted = d.fit_pose(mesh, d.aligned_pose(mesh))
    assert d.gap(mesh, fitted).mean() < 0.5 * d.gap(mesh, d.aligned_pose(mesh)).mean()


def test_optimise_state_lowers_the_gap_and_stays_admissible(n6):
    d, state = n6
    start = State(state.alpha * 0.95, state.tau, state.pose)
    out, info = optimise_state(d, start, max_evaluations=5)
    assert info["after"] <= info["before"] and info["inadmissible"] <= check_state(d, start)[2]
    assert check_state(d, out)[0] == pytest.approx(info["after"], rel=1e-9)


@pytest.mark.slow
def test_optimised_keyframes_keep_every_frame_under_the_bound():
    d = RotationalDesign(n=6, k2d=[0.001, 0.001], samples=50, frames=6)
    seen = []
    out, log = optimise_keyframes(d, progress=lambda f, info: seen.append(f))
    assert seen and seen[0] == 0 and [e["frame"] for e in log] == seen
    keys = dict(out.keyframes)
    assert 0 in keys and all(0 <= f < d.frames for f in keys)
    checks = [check_state(out, s) for s in out.states()]
    assert all(c[0] < 0.6 * d.gap_bound for c in checks), checks
    assert all(c[2] == 0 for c in checks), checks
    assert np.degrees(keys[0].alpha).min() > 40.0      # a folded state, not the flat sheet


# -- monotone motions -----------------------------------------------------------------------------------

def small_design(frames=4):
    return RotationalDesign(n=5, k2d=[0.001, 0.001], samples=20, frames=frames)


def test_a_motion_that_folds_further_on_the_way_to_flat_is_reported_not_monotone():
    from curvedfold.rotational.search import shape_of

    d = small_design()
    k0, k2 = posed(d, folded(40.0)), posed(d, folded(55.0))   # frame 2 more folded than frame 0
    motion = RotationalMotion(d.with_keyframe(0, k0).with_keyframe(2, k2))
    rows = motion.summary()["frame_reports"]
    assert rows[0]["height_mm"] == pytest.approx(shape_of(d, k0).height_mm, rel=1e-9)
    assert rows[2]["boundary_fold_max_deg"] == pytest.approx(shape_of(d, k2).boundary_fold_deg, rel=1e-9)
    mono = motion.summary()["monotone"]
    assert not mono["ok"]
    assert {(b["frame"], b["quantity"]) for b in mono["breaks"]} == {
        (f, q) for f in (1, 2) for q in ("height_mm", "boundary_fold_deg")}
    steady = RotationalMotion(d.with_keyframe(0, k2).with_keyframe(2, k0)).summary()["monotone"]
    assert steady == {"ok": True, "breaks": []}
    # what the keyframe search checks over a keyframe's span, interpolated frames included
    from curvedfold.rotational.search import span_breaks

    text = span_breaks(d.with_keyframe(0, k0).with_keyframe(2, k2), 0, 4)
    assert [t.split()[:3] for t in text] == [["frame", "1", "height_mm"], ["frame", "1", "boundary_fold_deg"],
                                            ["frame", "2", "height_mm"], ["frame", "2", "boundary_fold_deg"]]
    assert span_breaks(d.with_keyframe(0, k2).with_keyframe(2, k0), 0, 4) == []


def _fake_optimiser(monkeypatch, d, result, gap):
    """optimise_state returning ``result``; every frame but the keyframes checked at ``gap``."""
    from curvedfold.rotational import search

    calls = []

    def optimise(design, start, **kw):
        calls.append(start)
        return result, {"before": 1.0, "after": 0.1, "max": 0.2, "inadmissible": 0, "evaluations": 1}

    def checks(design, states, **kw):
        keys = set(dict(design.keyframes)) | {design.frames}
        return [search.StateCheck(0.0 if f in keys else gap, 0.0, 0) for f in range(len(states))]

    monkeypatch.setattr(search, "optimise_state", optimise)
    monkeypatch.setattr(search, "frame_checks", checks)
    return calls


@pytest.mark.parametrize("gap, added", [(2.0, False), (3.0, True)])
def test_a_keyframe_outside_its_neighbours_is_retried_then_rejected_or_reported(monkeypatch, gap, added):
    from curvedfold.rotational import search

    d = small_design(frames=2)
    k0 = posed(d, folded(40.0))
    calls = _fake_optimiser(monkeypatch, d, posed(d, folded(55.0)), gap)
    out, log = optimise_keyframes(d.with_keyframe(0, k0), collisions=False, monotone=True)
    assert len(calls) == search.MONOTONE_TRIES          # the next best starts were tried
    (entry,) = log
    assert entry["frame"] == 1 and "height_mm" in entry["non_monotone"]
    assert "keyframes 0 and 2" in entry["non_monotone"]
    # under the bound the interpolated frame stays; over it the keyframe is kept, and said so
    assert (1 in dict(out.keyframes)) == added and entry.get("rejected", False) == (not added)


def test_a_keyframe_in_order_is_not_taken_for_one_that_is_less_admissible(monkeypatch):
    from curvedfold.rotational import search

    d = small_design(frames=2)
    early, late = posed(d, folded(55.0)), posed(d, folded(30.0))   # out of order, in order
    calls = _fake_optimiser(monkeypatch, d, None, 3.0)
    results = iter([(early, 0), (late, 4), (late, 0)])

    def optimise(design, start, **kw):
        calls.append(start)
        state, bad = next(results)
        return state, {"before": 1.0, "after": 0.1, "max": 0.2, "inadmissible": bad, "evaluations": 1}

    monkeypatch.setattr(search, "optimise_state", optimise)
    out, log = optimise_keyframes(d.with_keyframe(0, posed(d, folded(40.0))), collisions=False, monotone=True)
    # the second try is in order but inadmissible: the third, in order and admissible, is taken
    assert len(calls) == 3 and log[0]["tries"] == 3 and "non_monotone" not in log[0]
    assert np.allclose(dict(out.keyframes)[1].alpha, late.alpha)


def test_a_keyframe_between_its_neighbours_is_taken_at_the_first_try(monkeypatch):
    d = small_design(frames=2)
    calls = _fake_optimiser(monkeypatch, d, posed(d, folded(30.0)), 2.0)
    out, log = optimise_keyframes(d.with_keyframe(0, posed(d, folded(40.0))), collisions=False, monotone=True)
    assert len(calls) == 1 and 1 in dict(out.keyframes)
    assert "non_monotone" not in log[0] and log[0]["tries"] == 1


# -- bad input ------------------------------------------------------------------------------------------

def spec(**rot):
    return {"version": 1, "name": "s", "rotational": {"segments": 6, "k2d": [0.001, 0.001], **rot}}


@pytest.mark.parametrize("rot, path, words", [
    ({"segments": 2}, "rotational.segments", ">= 3"),
    ({"boundary_k2d": 0.02}, "rotational.boundary_k2d", "overlap"),
    ({"boundary_k2d": -0.0075}, "rotational.boundary_k2d", "overlap"),
    ({"keyframe": [{"frame": 20, "alpha_deg": [1, 1], "tau": [0, 0], "pose": [0, 0, 0, 0]}]},
     "rotational.keyframe[0].frame", "0..19"),
    ({"keyframe": [{"frame": -1, "alpha_deg": [1, 1], "tau": [0, 0], "pose": [0, 0, 0, 0]}]},
     "rotational.keyframe[0].frame", ">= 0"),
    ({"keyframe": [{"frame": 3, "alpha_deg": [1, 1], "tau": [0, 0], "pose": [0, 0, 0]}]},
     "rotational.keyframe[0].pose", "4"),
])
def test_bad_rotational_specs_name_the_field(rot, path, words):
    with pytest.raises(SpecError) as err:
        spec_from_dict(spec(**rot), source="bad.toml")
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(f"bad.toml: {path}: ") and words in msg, msg


@pytest.mark.parametrize("kw, field", [({"n": 2}, "segments"), ({"boundary_k2d": -0.02}, "boundary_k2d"),
                                       ({"keyframes": ((21, None),)}, "keyframe"),
                                       ({"keyframes": ((3, State([0.1] * 3, [0.0] * 3, [0.0] * 4)),)},
                                        "keyframe"),
                                       ({"k2d": [0.001]}, "k2d")])
def test_bad_designs_in_python_name_the_field(kw, field):
    base = {"n": 6, "k2d": [0.001, 0.001]}
    with pytest.raises(GeometryError) as err:
        RotationalDesign(**{**base, **kw})
    assert err.value.field == field and "\n" not in str(err.value)


def test_spec_reads_keyframes():
    parsed = spec_from_dict(spec(frames=10, keyframe=[
        {"frame": 0, "alpha_deg": [40, 41], "tau": [0.002, 0.003], "pose": [0.1, 0.2, 1.0, 2.0]}]))
    assert isinstance(parsed, RotationalSpec)
    (f, s), = parsed.design.keyframes
    assert f == 0 and np.allclose(np.degrees(s.alpha), [40, 41]) and np.allclose(s.pose, [0.1, 0.2, 1, 2])


# -- CLI ---------------------------------------------------------------------------------------------------

def run_cli(*args, cwd):
    """The command in-process through click's CliRunner, run from ``cwd``."""
    from types import SimpleNamespace

    from click.testing import CliRunner

    from curvedfold.cli import main

    here = os.getcwd()
    os.chdir(cwd)
    try:
        result = CliRunner().invoke(main, list(args))
    finally:
        os.chdir(here)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return SimpleNamespace(returncode=result.exit_code, stdout=result.stdout, stderr=result.stderr)


def test_examples_are_bundled_and_valid(tmp_path):
    for name in EXAMPLES:
        out = run_cli("example", name, "-o", str(tmp_path), cwd=tmp_path)
        assert out.returncode == 0, out.stderr
        data = tomllib.loads((tmp_path / f"{name}.toml").read_text())
        parsed = spec_from_dict(data, source=name)
        assert isinstance(parsed, RotationalSpec) and parsed.design.radius == 300.0


SMALL = ('version = 1\nname = "small"\n[rotational]\nsegments = 5\nk2d = [0.001, 0.001]\n'
         'samples = 40\nframes = {frames}\n')


def _values(v):
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def _keyframe_toml(frame, state):
    values = _values
    return (f"[[rotational.keyframe]]\nframe = {frame}\nalpha_deg = {values(np.degrees(state.alpha))}\n"
            f"tau = {values(state.tau)}\npose = {values(state.pose)}\n")


def _read_back_outputs(o, frames):
    summary = json.loads((o / "small.gap.json").read_text())
    assert summary["frames"] == frames + 1 and summary["ok"] and len(summary["frame_reports"]) == frames + 1
    assert summary["gap_mean_max_mm"] < 2.5
    rows = summary["frame_reports"]
    assert all(r["collisions"] == 0 and r["boundary_overfolded"] == 0 and r["crossings"] == 0 for r in rows)
    assert rows[0]["boundary_fold_max_deg"] > rows[-2]["boundary_fold_max_deg"] > 0 == rows[-1]["boundary_fold_max_deg"]
    svg = (o / "small.svg").read_text()
    assert svg.count("<line") > 0
    # the sphere metric of every folded frame, in the JSON and beside the gaps in the gap SVG
    import xml.etree.ElementTree as ET

    sph = summary["sphere"]
    assert sph["fit_radius_mm"] > 0 and 0 < sph["rms_rel"] <= sph["max_rel"]
    assert 0 < sph["ruling_bound_rel"] < 1      # the exact bound of its straight rulings
    assert rows[-1]["sphere"] is None and all(r["sphere"]["faces"] > 0 for r in rows[:-1])
    panels = ET.parse(o / "small.gap.svg").getroot().findall("{http://www.w3.org/2000/svg}svg")
    assert len(panels) == 2 and "% of R" in ET.tostring(panels[1], encoding="unicode")
    return summary


def _validate_files(o, frames):
    """The GLB files through the Khronos validator, the FOLD files through the FOLD library."""
    from test_exchange import fold_library_check, validate_glb

    for name in ("small.glb", "small.motion.glb"):
        issues = validate_glb(o / name)
        assert issues["numErrors"] == 0, issues
    results = fold_library_check([o / "small.fold", o / "small.motion.fold"])
    assert [r["frames"] for r in results] == [2, frames + 2] or [r["frames"] for r in results][1] == frames + 1
    for r, name in zip(results, ("small.fold", "small.motion.fold")):
        # one sheet: a vertex shared by two segments sits at the midpoint of its positions on
        # them (curvedfold:shared_vertices), so a face is isometric to within half the gap
        frames_ = json.loads((o / name).read_text())["file_frames"]
        gap = max(f.get("curvedfold:shared_vertices", {}).get("largest_gap_mm", 0.0) for f in frames_)
        assert r["faces_not_found"] == 0 and r["worst_isometry"] < 1e-2 + 0.5 * gap


def _rebuilds_the_same_motion(tmp_path, summary):
    """The keyframes written build the same motion again, without optimising."""
    again = run_cli("rotational", str(tmp_path / "out" / "small.keyframes.toml"), "-o", "again",
                    "--no-optimise", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    redo = json.loads((tmp_path / "again" / "small.gap.json").read_text())
    assert [r["gap_mean"] for r in redo["frame_reports"]] == pytest.approx(
        [r["gap_mean"] for r in summary["frame_reports"]], abs=1e-6)


def test_cli_writes_every_output_and_they_read_back(tmp_path):
    # every frame but the flat one a keyframe given in the spec: the CLI's own path without
    # the optimiser (which test_cli_optimises_keyframes_then_writes_every_output runs, slow);
    # 20 samples (the exporters' triangulation is most of this test's time)
    d = RotationalDesign(n=5, k2d=[0.001, 0.001], samples=20, frames=2)
    text = SMALL.replace("samples = 40", "samples = 20").format(frames=2) + "".join(
        _keyframe_toml(f, posed(d, folded(a))) for f, a in ((0, 40.0), (1, 20.0)))
    (tmp_path / "s.toml").write_text(text)
    out = run_cli("rotational", "s.toml", "-o", "out", "--collisions", "--no-optimise",
                  "--target-radius", "150", cwd=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    summary = _read_back_outputs(tmp_path / "out", 2)
    assert summary["sphere"]["target_radius_mm"] == 150.0 and "target (R 150.0 mm)" in out.stdout
    assert summary["keyframes"] == [0, 1, 2]
    assert summary["monotone"]["ok"] and "fall monotonically" in out.stdout
    # the keyframes written build the same motion again (the library on the written spec;
    # the slow test runs the CLI on it)
    from curvedfold.spec import read_spec

    again = RotationalMotion(read_spec(tmp_path / "out" / "small.keyframes.toml").design).summary()
    assert [r["gap_mean"] for r in again["frame_reports"]] == pytest.approx(
        [r["gap_mean"] for r in summary["frame_reports"]], abs=1e-6)
    _validate_files(tmp_path / "out", 2)


@pytest.mark.slow
def test_cli_optimises_keyframes_then_writes_every_output(tmp_path):
    (tmp_path / "s.toml").write_text(SMALL.format(frames=4))
    out = run_cli("rotational", "s.toml", "-o", "out", "--collisions", cwd=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "keyframe 0" in out.stderr           # progress
    summary = _read_back_outputs(tmp_path / "out", 4)
    _rebuilds_the_same_motion(tmp_path, summary)
    _validate_files(tmp_path / "out", 4)


def test_rotational_command_refuses_a_core_spec(tmp_path):
    assert run_cli("example", "one-crease", "-o", ".", cwd=tmp_path).returncode == 0
    out = run_cli("rotational", "one-crease.toml", "-o", "out", cwd=tmp_path)
    lines = [l for l in out.stderr.splitlines() if l.strip()]
    assert out.returncode == 2 and len(lines) == 1 and "not a rotational design" in lines[0], out.stderr


def test_core_commands_refuse_a_rotational_spec(tmp_path):
    assert run_cli("example", "sphere-n6", "-o", ".", cwd=tmp_path).returncode == 0
    for args in (["build", "sphere-n6.toml", "-o", "out"], ["check", "sphere-n6.toml"],
                 ["motion", "sphere-n6.toml", "-o", "out"]):
        out = run_cli(*args, cwd=tmp_path)
        lines = [l for l in out.stderr.splitlines() if l.strip()]
        assert out.returncode == 2 and len(lines) == 1 and "curvedfold rotational" in lines[0], out.stderr


@pytest.mark.parametrize("text, words", [
    ('version = 1\n[rotational]\nsegments = 2\nk2d = [0.001, 0.001]\n', "rotational.segments"),
    ('version = 1\n[rotational]\nsegments = 6\nk2d = [0.001, 0.001]\nboundary_k2d = 0.02\n',
     "rotational.boundary_k2d"),
    ('version = 1\n[rotational]\nsegments = 6\nk2d = [0.001, 0.001]\nframes = 5\n'
     '[[rotational.keyframe]]\nframe = 7\nalpha_deg = [1, 1]\ntau = [0, 0]\npose = [0, 0, 0, 0]\n',
     "rotational.keyframe[0].frame"),
])
def test_cli_bad_input_is_one_line_exit_2(tmp_path, text, words):
    (tmp_path / "bad.toml").write_text(text)
    out = run_cli("rotational", "bad.toml", "-o", "out", cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    lines = [l for l in out.stderr.splitlines() if l.strip()]
    assert len(lines) == 1 and "bad.toml" in lines[0] and words in lines[0], out.stderr
    assert not (tmp_path / "out").exists()
