"""Specs from strangers (issue 15, docs/untrusted-input.md): names never make paths, outputs
that cannot be written and malformed files are one-line exit-2 errors, nothing partial is left."""

import json
import re

import numpy as np
import pytest
from click.testing import CliRunner

import curvedfold as cf
from curvedfold.cli import main
from curvedfold.errors import ExportError, SpecError
from curvedfold.exchange import output_path
from curvedfold.spec import NAME_MAX, name_problem, read_spec, spec_from_dict
from designs import one_crease_toml

BASE = one_crease_toml("n", 40, assignment=None)


def spec_text(**top):
    text = BASE
    for key, value in top.items():
        text = re.sub(rf"^{key} = .*$", f"{key} = {value}", text, count=1, flags=re.M)
    return text


@pytest.fixture
def runner():
    return CliRunner()


def one_line_error(result, code=2):
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, result.output
    return lines[0]


@pytest.mark.parametrize("name", ["../../escape", "a/b", "a\\b", "bad\x01name", "nul\x00", ".hidden",
                                  "a..b", "", "x" * (NAME_MAX + 1), "tab\tname", "ünïcode", "a b"])
def test_bad_names_are_refused_naming_name(name):
    assert name_problem(name)
    data = json.loads(json.dumps({"version": 1, "name": name,
                                  "paper": {"width": 200.0, "height": 200.0},
                                  "crease": [{"length": 100.0, "start": [10.0, 100.0], "k2d": [0.001, 0.001],
                                              "alpha_deg": [30.0, 30.0], "tau": [0.0, 0.0]}]}))
    with pytest.raises(SpecError, match=r"^<spec>: name: expected a design name"):
        spec_from_dict(data)


@pytest.mark.parametrize("name", ["one-crease", "a.b", "base__c0_alpha_deg1=30", "x1e+06", "A_9",
                                  "x" * NAME_MAX])
def test_good_names_pass(name):
    assert name_problem(name) is None


def test_output_path_stays_in_the_folder(tmp_path):
    assert output_path(tmp_path, "a.b", ".obj") == tmp_path / "a.b.obj"
    for name, suffix in [("../x", ".obj"), ("x", "/../../y.obj")]:
        with pytest.raises(SpecError):
            output_path(tmp_path, name, suffix)


def test_path_escape_refused_and_nothing_written(runner, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.toml").write_text(spec_text(name='"../../escape"'))
    line = one_line_error(runner.invoke(main, ["build", "p.toml", "-o", "out/pn", "-q"]))
    assert "p.toml: name:" in line
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["p.toml"]  # not even an empty out/pn


def test_name_from_a_file_name_keeps_the_rule(tmp_path):
    (tmp_path / "a b.toml").write_text(BASE.replace('name = "n"\n', ""))
    with pytest.raises(SpecError, match="name: the file name gives no valid design name"):
        read_spec(tmp_path / "a b.toml")


@pytest.mark.parametrize("command", [["build", "S", "-o", "afile/sub", "-q"], ["check", "S", "--junit", "afile/j.xml"],
                                     ["motion", "S", "-o", "afile/sub", "--frames", "2", "--format", "json"],
                                     ["batch", "S", "-o", "afile/sub", "-q"]])
def test_output_under_a_file_is_bad_input(runner, tmp_path, monkeypatch, command):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(BASE)
    (tmp_path / "afile").write_text("a file")
    result = runner.invoke(main, [str(tmp_path / "s.toml") if c == "S" else c for c in command])
    lines = [line for line in result.output.splitlines() if "afile" in line and "cannot create" in line]
    assert result.exit_code == 2 and len(lines) == 1 and "Traceback" not in result.output, result.output


@pytest.mark.parametrize("suffix,text", [(".json", '{"a":' * 100000 + "{}" + "}" * 100000),
                                         (".toml", "a = " + "[" * 100000 + "]" * 100000 + "\n"),
                                         (".json", '{"version": 1, "x": ' + "[" * 40 + "]" * 40 + "}"),
                                         (".json", '{"version": ' + "9" * 5000 + "}")])
def test_deep_or_huge_files_are_one_line(runner, tmp_path, suffix, text):
    path = tmp_path / f"deep{suffix}"
    path.write_text(text)
    line = one_line_error(runner.invoke(main, ["check", str(path)]))
    assert str(path) in line


def test_a_spec_file_over_the_size_bound_is_refused_before_it_is_parsed(runner, tmp_path):
    from curvedfold.spec import MAX_SPEC_BYTES

    # A 1e5-vertex polygon (about 4 MB of TOML): refused by its size, before any parsing.
    vertices = ", ".join(f"[{x:.9f}, {y:.9f}]" for x, y in np.random.default_rng(0).random((100_000, 2)))
    path = tmp_path / "big.toml"
    path.write_text(BASE.replace("width = 200.0\nheight = 200.0", f"polygon = [{vertices}]"))
    assert path.stat().st_size > MAX_SPEC_BYTES
    line = one_line_error(runner.invoke(main, ["check", str(path)]))
    assert str(path) in line and f"at most {MAX_SPEC_BYTES:_} bytes" in line
    with pytest.raises(SpecError, match="at most"):
        read_spec(path)


def test_csv_of_a_model_is_an_export_error(tmp_path):
    (tmp_path / "s.toml").write_text(BASE)
    model = cf.load_spec(tmp_path / "s.toml")
    with pytest.raises(ExportError, match="one row per frame"):
        cf.export(model, tmp_path / "x.csv")
    assert list(tmp_path.iterdir()) == [tmp_path / "s.toml"]


def test_invalid_spec_leaves_no_folder(runner, tmp_path):
    (tmp_path / "s.toml").write_text(spec_text(samples="2"))
    for command in (["build", "-q"], ["motion"]):
        out = tmp_path / f"out-{command[0]}"
        result = runner.invoke(main, [command[0], str(tmp_path / "s.toml"), "-o", str(out), *command[1:]])
        assert "samples" in one_line_error(result)
        assert not out.exists()


def test_rotational_no_optimise_without_keyframes_is_bad_input(runner, tmp_path):
    (tmp_path / "r.toml").write_text('version = 1\nname = "r"\n[rotational]\nsegments = 6\n'
                                     'k2d = [0.01, 0.01, 0.01, 0.01]\n')
    line = one_line_error(runner.invoke(main, ["rotational", str(tmp_path / "r.toml"), "-o",
                                               str(tmp_path / "o"), "--no-optimise"]))
    assert "rotational.keyframe" in line and not (tmp_path / "o").exists()


# -- limits (docs/untrusted-input.md) ------------------------------------------------------

def _data():
    import tomllib

    return tomllib.loads(BASE)


def _refused(data, path, bound):
    with pytest.raises(SpecError) as err:
        spec_from_dict(data)
    assert err.value.path == path and bound in err.value.detail, str(err.value)
    assert "\n" not in str(err.value)


def test_huge_sizes_are_refused_naming_the_bound():
    from curvedfold import spec as S

    d = _data()
    d["crease"][0]["samples"] = 10**7
    _refused(d, "crease[0].samples", f"<= {S.SAMPLES_MAX}")
    d = _data()
    d["motion"] = {"frames": 10**6}
    _refused(d, "motion.frames", f"<= {S.FRAMES_MAX}")
    d = _data()
    d["paper"] = {"polygon": [[100 + 50 * np.cos(t), 100 + 50 * np.sin(t)]
                              for t in np.linspace(0, 2 * np.pi, 10**5, endpoint=False)]}
    _refused(d, "paper.polygon", f"at most {S.POLYGON_MAX} vertices")
    d = _data()
    d["crease"][0]["k2d"] = [0.0065] * 10**5
    _refused(d, "crease[0].k2d", f"at most {S.CONTROL_MAX} control values")
    d = _data()
    d["crease"][0]["samples"] = 2**63
    _refused(d, "crease[0].samples", f"<= {S.SAMPLES_MAX}")


def test_frames_times_samples_squared_is_bounded(tmp_path):
    from curvedfold import spec as S

    d = _data()
    d["crease"][0]["samples"] = 5000
    d["motion"] = {"frames": 200}
    _refused(d, "motion.frames", f"at most {S.FRAME_WORK_MAX // 5000**2} frames")
    d["motion"] = {"frames": 20}
    parsed = spec_from_dict(d)
    with pytest.raises(SpecError, match=r"frames: expected at most 1000 frames"):
        parsed.fold_motion(frames=10**6)


@pytest.mark.parametrize("field,value,path", [
    ("tau", [1e308, 0.0, 0.0, 0.0], "crease[0].tau[0]"),
    ("k2d", [1e300, 0.0, 0.0, 0.0], "crease[0].k2d[0]"),
    ("k2d", [0.5, 0.0, 0.0, 0.0], "crease[0].k2d[0]"),      # pi per sample interval of 6.7 mm
    ("length", 0.001, "crease[0].length"),
    ("length", 1e9, "crease[0].length"),
    ("start", [1e300, 0.0], "crease[0].start[0]"),
    ("heading_deg", 1e200, "crease[0].heading_deg"),
])
def test_meaningless_magnitudes_are_refused_with_the_reason(field, value, path):
    d = _data()
    d["crease"][0][field] = value
    with pytest.raises(SpecError) as err:
        spec_from_dict(d)
    assert err.value.path == path


def test_thin_sheet_and_close_samples_are_refused():
    d = _data()
    d["paper"]["height"] = 5e-324
    _refused(d, "paper.height", "at least 0.01 mm")
    d = _data()
    d["crease"][0].update(length=0.01, samples=100)
    _refused(d, "crease[0].samples", "0.001 mm apart")


def test_sweep_size_is_bounded():
    from curvedfold.batch import parse_set, sweep_grid

    with pytest.raises(SpecError, match="at most 100000 values"):
        parse_set("crease[0].alpha_deg[0]=1:80:0.000001")
    sets = [parse_set("crease[0].alpha_deg[0]=1:80:0.01"), parse_set("crease[0].alpha_deg[1]=1:80:0.01")]
    with pytest.raises(SpecError, match="at most 100000 designs"):
        sweep_grid(_data(), sets, base="n")


def test_the_docs_carry_the_fields_table():
    from pathlib import Path

    from curvedfold.spec import fields_markdown

    doc = (Path(__file__).resolve().parents[1] / "docs" / "untrusted-input.md").read_text()
    assert fields_markdown() in doc


def test_fields_table_is_the_one_mapping():
    from curvedfold.spec import api_name, from_api, spec_name, to_api

    assert api_name("alpha_deg") == "alpha" and api_name("width_i_mm") == "width_i"
    assert spec_name("alpha_mid") == "alpha_deg" and spec_name("rectify.width_ii") == "rectify.width_ii_mm"
    assert to_api("beta_left_deg", 90.0) == pytest.approx(np.pi / 2)
    key, value = from_api("alpha", np.array([np.pi / 6]))
    assert key == "alpha_deg" and value.tolist() == pytest.approx([30.0])
    assert to_api("tau", 0.001) == 0.001


# -- one verdict (curvedfold.verdict) ------------------------------------------------------

def _examples(tmp_path, runner):
    work = tmp_path / "in"
    for name in ("one-crease", "three-creases"):
        assert runner.invoke(main, ["example", name, "-o", str(work)]).exit_code == 0
    text = (work / "one-crease.toml").read_text()
    (work / "fail.toml").write_text(text.replace('name = "one-crease"', 'name = "fail"')
                                    .replace("flatness_mm = 0.1", "flatness_mm = 1e-9"))
    three = (work / "three-creases.toml").read_text()
    (work / "motionfail.toml").write_text(three.replace('name = "three-creases"', 'name = "motionfail"')
                                          .replace('to = "folded"', 'to = "flat"')
                                          .replace("frames = 10 ", "frames = 3 "))
    return work


def test_check_and_batch_agree_and_a_rerun_keeps_the_verdict(runner, tmp_path):
    work = _examples(tmp_path, runner)
    specs = [str(work / f"{n}.toml") for n in ("one-crease", "fail", "motionfail")]
    checks = {n: runner.invoke(main, ["check", str(work / f"{n}.toml")]).exit_code
              for n in ("one-crease", "fail", "motionfail")}
    assert checks == {"one-crease": 0, "fail": 1, "motionfail": 1}
    out = tmp_path / "out"
    for run in range(2):  # the second run finds every output up to date
        result = runner.invoke(main, ["batch", *specs, "-o", str(out), "-q", "--format", "json"])
        assert result.exit_code == 1, result.output
        rows = {r["design"]: r for r in json.loads((out / "summary.json").read_text())}
        assert {n: rows[n]["ok"] for n in rows} == {"one-crease": True, "fail": False, "motionfail": False}
        assert rows["motionfail"]["status"] == "failed" and "motion frames 1, 2 break a tolerance or collide" in rows["motionfail"]["error"]
        assert rows["one-crease"]["status"] == ("built", "skipped")[run]
        assert rows["one-crease"]["collisions"] == 0


def test_invalid_and_error_mean_the_same_in_batch_and_sweep(tmp_path):
    from curvedfold.batch import build_job
    from curvedfold.errors import GeometryError
    from curvedfold.verdict import error_status, exit_status, summary_row

    assert error_status(SpecError("x")) == "invalid" and error_status(GeometryError("x")) == "error"
    row = summary_row("d", GeometryError("no fold"), source="s.toml")
    assert row["status"] == "error" and row["error"] == "s.toml: no fold" and exit_status([row]) == 1
    (tmp_path / "bad.toml").write_text(spec_text(samples="2"))
    assert build_job(str(tmp_path / "bad.toml"), None)["status"] == "invalid"


def test_motion_with_failing_frames_exits_1_and_leaves_them_out(runner, tmp_path):
    work = _examples(tmp_path, runner)
    out = tmp_path / "mo"
    result = runner.invoke(main, ["motion", str(work / "motionfail.toml"), "-o", str(out)])
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert "FAIL: frame 1 (t = 0.5): " in result.output and "ruling crossings" in result.output
    fold = json.loads((out / "motionfail.motion.fold").read_text())
    assert [x["frame"] for x in fold["curvedfold:frames_left_out"]] == [1, 2]
    assert len(fold["file_frames"]) == 1  # the design only: no failing frame as a mesh
    report = json.loads((out / "motionfail.motion.json").read_text())
    assert len(report["frame_reports"]) == 3 and report["curvedfold:frames_left_out"][0]["frame"] == 1


# -- valid input refused before -------------------------------------------------------------

ADDED = """
[[crease]]
mode = "added"
on = 0
side = "left"
points = {points}
{extra}
"""


def _with_added(points, extra=""):
    return BASE.replace("samples = 40", "samples = 100") + ADDED.format(points=points, extra=extra)


def test_added_crease_with_end_points_on_the_outline_meets_it(tmp_path):
    on = "[[0.0, 82.0], [50.0, 100.0], [100.0, 106.0], [150.0, 98.0], [200.0, 75.0]]"
    out = "[[-5.0, 82.0], [50.0, 100.0], [100.0, 106.0], [150.0, 98.0], [205.0, 75.0]]"
    reports = []
    for name, points in (("on", on), ("out", out)):
        (tmp_path / f"{name}.toml").write_text(_with_added(points))
        reports.append(read_spec(tmp_path / f"{name}.toml").model().report())  # builds: no SpecError
    assert all(r.creases[1]["crossings"] > 0 for r in reports)  # and both are judged alike


def test_optimise_says_which_condition_fails(tmp_path):
    out = "[[-5.0, 82.0], [50.0, 100.0], [100.0, 106.0], [150.0, 98.0], [205.0, 75.0]]"
    (tmp_path / "o.toml").write_text(_with_added(out, 'optimize = { cost = "pairs", max_evaluations = 20 }'))
    with pytest.raises(SpecError, match=r"crease\[1\]\.optimize: cannot optimise from the crease as given:"
                                        r" its folding angle changes sign along the crease"):
        read_spec(tmp_path / "o.toml").model()


def test_keyframe_without_a_buildable_start_is_a_geometry_error():
    from types import SimpleNamespace

    from curvedfold.errors import GeometryError
    from curvedfold.rotational import State, search

    s0 = State(np.radians([30.0] * 4), np.zeros(4), np.zeros(4))

    def segment(*args, **kwargs):
        raise GeometryError("no segment")

    design = SimpleNamespace(keyframes=((0, s0),), segment=segment)
    with pytest.raises(GeometryError, match="keyframe 3: no segment can be built"):
        search._keyframe(design, 3, {3: s0}, samples=20)
