"""The CLI through click's CliRunner: outputs, exit codes 0/1/2, one-line messages."""

import json
import re

import pytest
from click.testing import CliRunner

from curvedfold.cli import main

OUTPUTS = ("obj", "glb", "svg", "fold", "report.json")


@pytest.fixture
def runner():
    return CliRunner()


@pytest.fixture
def spec(runner, tmp_path):
    result = runner.invoke(main, ["example", "one-crease", "-o", str(tmp_path / "work")])
    assert result.exit_code == 0, result.output
    return tmp_path / "work" / "one-crease.toml"


def no_traceback(result):
    assert "Traceback" not in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)


@pytest.mark.parametrize("args", [[], ["build"], ["check"], ["example"], ["study"], ["render"], ["view"]])
def test_help_on_every_command(runner, args):
    result = runner.invoke(main, args + ["--help"])
    assert result.exit_code == 0 and "Usage:" in result.output


def test_example_list_and_no_overwrite(runner, spec):
    listed = runner.invoke(main, ["example", "--list"])
    assert set(listed.output.split()) == {"one-crease", "one-crease-3d", "one-crease-curves",
                                          "one-crease-rulings", "s-crease", "three-creases",
                                          "added-optimize", "sphere-n6", "sphere-n6-k1", "sphere-n5",
                                          "sphere-n8", "sphere-n6-skew"}
    again = runner.invoke(main, ["example", "one-crease", "-o", str(spec.parent)])
    assert again.exit_code == 2 and "--overwrite" in again.output
    assert runner.invoke(main, ["example", "one-crease", "-o", str(spec.parent), "--overwrite"]).exit_code == 0
    bad = runner.invoke(main, ["example", "nope"])
    assert bad.exit_code == 2 and "one-crease" in bad.output


def test_build_writes_every_output_and_the_table(runner, spec, tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(main, ["build", str(spec), "-o", str(out)])
    assert result.exit_code == 0, result.output
    for ext in OUTPUTS:
        assert (out / f"one-crease.{ext}").stat().st_size > 0
    assert "angle-sum error max" in result.output and "verdict: ok" in result.output
    report = json.loads((out / "one-crease.report.json").read_text())
    assert f"{report['flatness_max']:.3e}" in result.output


def test_build_does_not_overwrite(runner, spec, tmp_path):
    out = tmp_path / "out"
    assert runner.invoke(main, ["build", str(spec), "-o", str(out), "--format", "obj"]).exit_code == 0
    before = (out / "one-crease.obj").stat().st_mtime_ns
    result = runner.invoke(main, ["build", str(spec), "-o", str(out), "--format", "obj,svg"])
    assert result.exit_code == 2 and "exists" in result.output
    assert (out / "one-crease.obj").stat().st_mtime_ns == before
    assert not (out / "one-crease.svg").exists()
    assert runner.invoke(main, ["build", str(spec), "-o", str(out), "--format", "obj",
                                "--overwrite"]).exit_code == 0


def test_build_format_option(runner, spec, tmp_path):
    result = runner.invoke(main, ["build", str(spec), "-o", str(tmp_path / "o"), "--format", "stl"])
    assert result.exit_code == 2 and "expected a comma-separated list" in result.output


def test_check_exit_codes(runner, spec, tmp_path):
    ok = runner.invoke(main, ["check", str(spec)])
    assert ok.exit_code == 0 and "verdict: ok" in ok.output
    strict = tmp_path / "strict.toml"
    strict.write_text(spec.read_text().replace("flatness_mm = 0.1 ", "flatness_mm = 1e-9 "))
    fail = runner.invoke(main, ["check", str(spec), str(strict)])
    assert fail.exit_code == 1 and "FAIL" in fail.output and "flatness" in fail.output
    bad = tmp_path / "bad.toml"
    bad.write_text(spec.read_text().replace("alpha_deg = [", "alpha_degs = ["))
    invalid = runner.invoke(main, ["check", str(spec), str(bad), str(strict)])
    assert invalid.exit_code == 2
    line = [l for l in invalid.output.splitlines() if l.startswith("error:")]
    assert len(line) == 1 and str(bad) in line[0] and "crease[0].alpha_degs" in line[0]
    assert "did you mean 'alpha_deg'" in line[0]
    no_traceback(invalid)
    missing = runner.invoke(main, ["check", str(tmp_path / "nope.toml")])
    assert missing.exit_code == 2 and "cannot read" in missing.output
    no_traceback(missing)


def test_check_json(runner, spec):
    result = runner.invoke(main, ["check", "--json", str(spec)])
    data = json.loads(result.output)
    assert result.exit_code == 0 and data[0]["ok"] is True


def test_study_prints_the_thesis_layout(runner, spec):
    result = runner.invoke(main, ["study", str(spec), "--samples", "20,40,80"])
    assert result.exit_code == 0, result.output
    assert "Angle-sum error (6.19)" in result.output and "Flatness of quads (6.20)" in result.output
    head = [l for l in result.output.splitlines() if l.startswith("resolution")][0]
    assert head.split()[1:] == ["20", "40", "80"]
    orders = [l for l in result.output.splitlines() if l.startswith("order")][-1].split()[1:]
    assert all(float(o) > 2.5 for o in orders)
    bad = runner.invoke(main, ["study", str(spec), "--samples", "20,x"])
    assert bad.exit_code == 2 and "whole numbers" in bad.output


def test_inflection_without_rectification_is_built_and_fails_the_check(runner, spec, tmp_path):
    bad = tmp_path / "inflection.toml"
    bad.write_text(re.sub(r"k2d = \[[^\]]*\]", "k2d = [0.006, -0.006]", spec.read_text()))
    result = runner.invoke(main, ["build", str(bad), "-o", str(tmp_path / "o")])
    assert result.exit_code == 0, result.output
    assert "undefined rulings (samples)" in result.output
    check = runner.invoke(main, ["check", str(bad)])
    assert check.exit_code == 1 and "FAIL" in check.output
    no_traceback(check)
    for f in (tmp_path / "o").iterdir():
        assert "nan" not in f.read_bytes()[:200000].decode(errors="ignore").lower().split("name")[0]


def test_geometry_error_is_one_line_exit_2(runner, spec, tmp_path):
    bad = tmp_path / "negative.toml"
    bad.write_text(spec.read_text().replace("alpha_deg = [30.0, 32.0, 34.0, 36.0]",
                                            "alpha_deg = [30.0, -5.0, 34.0, 36.0]"))
    result = runner.invoke(main, ["build", str(bad), "-o", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert "crease[0].alpha_deg" in result.output and "0 < alpha < 90" in result.output
    assert not (tmp_path / "o").exists()  # an invalid spec leaves no empty output folder
    no_traceback(result)


def test_several_creases_through_the_cli(runner, tmp_path):
    work = tmp_path / "work"
    for name in ("three-creases", "added-optimize"):
        assert runner.invoke(main, ["example", name, "-o", str(work)]).exit_code == 0
    out = tmp_path / "out"
    built = runner.invoke(main, ["build", str(work / "three-creases.toml"), "-o", str(out)])
    assert built.exit_code == 0, built.output
    for suffix in OUTPUTS + ("motion.glb", "motion.fold", "motion.svg", "motion.json"):
        assert (out / f"three-creases.{suffix}").stat().st_size > 0
    report = json.loads((out / "three-creases.report.json").read_text())
    assert report["ok"] and [c["crease"] for c in report["creases"]] == [0, 1, 2]
    assert "per crease (Tables 8-1, 8-2" in built.output
    checked = runner.invoke(main, ["check", str(work / "added-optimize.toml")])
    assert checked.exit_code == 0, checked.output
    assert re.search(r"crease\[1\] optimised \(local, \d+ evaluations\): crossing [0-9.e+]+ -> 0", checked.output)
    # an added crease naming a crease that does not exist: exit 2, one line naming the field
    bad = work / "bad.toml"
    bad.write_text((work / "three-creases.toml").read_text().replace("on = 0\nside = \"right\"", "on = 7\nside = \"right\""))
    result = runner.invoke(main, ["check", str(bad)])
    assert result.exit_code == 2
    assert "bad.toml: crease[2].on: expected the index of an earlier crease" in result.output
    no_traceback(result)
    study = runner.invoke(main, ["study", str(work / "three-creases.toml"), "--samples", "60,100"])
    assert study.exit_code == 0 and "Isometry" in study.output


def test_plot_of_an_added_crease(runner, tmp_path):
    import xml.etree.ElementTree as ET

    work = tmp_path / "work"
    assert runner.invoke(main, ["example", "three-creases", "-o", str(work)]).exit_code == 0
    out = tmp_path / "c2.svg"
    result = runner.invoke(main, ["plot", str(work / "three-creases.toml"), "--crease", "2",
                                  "--frames", "3", "-o", str(out)])
    assert result.exit_code == 0, result.output
    root = ET.parse(out).getroot()
    texts = "".join(t.text or "" for t in root.iter("{http://www.w3.org/2000/svg}text"))
    assert "added crease[2]" in texts and "beta_R [deg]" in texts
    lines = [p for p in root.iter("{http://www.w3.org/2000/svg}polyline")]
    assert len(lines) == 6 * 3                     # six panels, design and two frames
    bad = runner.invoke(main, ["plot", str(work / "three-creases.toml"), "--crease", "3", "-o",
                               str(tmp_path / "x.svg")])
    assert bad.exit_code == 2 and "creases 0 to 2" in bad.output
