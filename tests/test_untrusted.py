"""Specs from strangers (issue 15, docs/untrusted-input.md): names never make paths, outputs
that cannot be written and malformed files are one-line exit-2 errors, nothing partial is left."""

import json
import re

import pytest
from click.testing import CliRunner

import curvedfold as cf
from curvedfold.cli import main
from curvedfold.errors import ExportError, SpecError
from curvedfold.exchange import output_path
from curvedfold.spec import NAME_MAX, name_problem, read_spec, spec_from_dict

BASE = """version = 1
name = "n"
[paper]
width = 200.0
height = 200.0
[[crease]]
mode = "2d"
samples = 40
length = 260.0
start = [-14.0, 17.0]
heading_deg = 50.0
k2d = [0.00625, 0.00714, 0.00667, 0.00625]
alpha_deg = [30.0, 32.0, 34.0, 36.0]
tau = [0.0, 0.001, 0.0, -0.001]
"""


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
