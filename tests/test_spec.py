"""Spec loading: TOML and JSON alike, and one-line errors naming file, field, expected and got."""

import json
import tomllib
from importlib import resources

import numpy as np
import pytest

import curvedfold as cf

EXAMPLES = sorted(p.name for p in (resources.files("curvedfold") / "examples").iterdir()
                  if p.name.endswith(".toml") and not p.name.startswith("sphere-"))
#: the rotational designs are read in tests/test_rotational.py


def example_dict(name="one-crease.toml"):
    return tomllib.loads((resources.files("curvedfold") / "examples" / name).read_text())


@pytest.mark.parametrize("name", EXAMPLES)
def test_bundled_examples_load_and_pass(name, tmp_path):
    path = tmp_path / name
    path.write_bytes((resources.files("curvedfold") / "examples" / name).read_bytes())
    spec = cf.read_spec(path)
    model = spec.model()
    assert isinstance(model, cf.Sheet if spec.added or spec.trims else cf.FoldModel)
    assert model.name == name[:-5]
    assert model.report().ok


def test_json_and_toml_give_the_same_model(tmp_path):
    data = example_dict()
    (tmp_path / "a.json").write_text(json.dumps(data))
    a = cf.load_spec(tmp_path / "a.json")
    b = cf.spec_from_dict(data).model()
    np.testing.assert_array_equal(a.mesh().vertices_3d, b.mesh().vertices_3d)


def test_degrees_in_specs_radians_in_the_api():
    model = cf.spec_from_dict(example_dict()).model()
    assert np.isclose(model.crease.controls["alpha"][0], np.radians(30.0))


def test_polygon_paper():
    data = example_dict()
    data["paper"] = {"polygon": [[0, 0], [220, 0], [220, 120], [120, 200], [0, 180]]}
    model = cf.spec_from_dict(data).model()
    assert len(model.paper.outline) == 5


def spec_error(data, tmp_path, suffix=".json"):
    path = tmp_path / f"bad{suffix}"
    path.write_text(json.dumps(data) if suffix == ".json" else data)
    with pytest.raises(cf.SpecError) as err:
        cf.load_spec(path)
    message = str(err.value)
    assert "\n" not in message and message.startswith(str(path))
    return err.value


def test_wrong_type_names_path_expected_and_got(tmp_path):
    data = example_dict()
    data["crease"][0]["alpha_deg"][2] = "forty"
    err = spec_error(data, tmp_path)
    assert err.path == "crease[0].alpha_deg[2]"
    assert "expected a finite number" in str(err) and "'forty'" in str(err)


def test_missing_field(tmp_path):
    data = example_dict()
    del data["crease"][0]["length"]
    err = spec_error(data, tmp_path)
    assert err.path == "crease[0].length" and "missing" in str(err)


@pytest.mark.parametrize("table, key, closest", [
    ("crease", "alpha_degs", "alpha_deg"), ("paper", "widht", "width"), ("top", "nmae", "name"),
    ("tolerance", "flatness", "flatness_mm"),
])
def test_unknown_key_names_the_closest_valid_one(tmp_path, table, key, closest):
    data = example_dict()
    target = data if table == "top" else data["crease"][0] if table == "crease" else data[table]
    target[key] = 1.0
    err = spec_error(data, tmp_path)
    assert key in err.path and f"did you mean '{closest}'" in str(err)


def test_non_simple_polygon(tmp_path):
    data = example_dict()
    data["paper"] = {"polygon": [[0, 0], [200, 200], [200, 0], [0, 200]]}
    err = spec_error(data, tmp_path)
    assert err.path == "paper.polygon" and "crosses itself" in str(err)


def test_crease_that_never_enters_the_paper(tmp_path):
    data = example_dict()
    data["crease"][0]["start"] = [500.0, 500.0]
    err = spec_error(data, tmp_path)
    assert err.path == "crease[0]" and "never enters the paper" in str(err)


def test_inflection_is_built_and_the_report_says_where(tmp_path):
    data = example_dict()
    data["crease"][0]["k2d"] = [0.006, -0.006]
    report = cf.spec_from_dict(data).model().report()
    assert not report.ok
    assert report.undefined_rulings > 0 or report.crossings > 0
    if report.undefined_rulings:
        assert "mm" in report.undefined_at and any("rectify" in f for f in report.failures)


def test_alpha_out_of_range_names_alpha_deg(tmp_path):
    data = example_dict()
    data["crease"][0]["alpha_deg"] = [30, 95]
    err = spec_error(data, tmp_path)
    assert err.path == "crease[0].alpha_deg[1]"  # the control value itself


@pytest.mark.parametrize("mutate, path", [
    (lambda d: d.update(version=2), "version"),
    (lambda d: d["crease"][0].update(samples=2), "crease[0].samples"),
    (lambda d: d["crease"][0].update(mode="4d"), "crease[0].mode"),
    (lambda d: d["crease"][0].update(k2d=[0.006]), "crease[0].k2d"),
    (lambda d: d["crease"][0].update(start=[1.0]), "crease[0].start"),
    (lambda d: d["paper"].update(width=-1), "paper.width"),
    (lambda d: d.update(crease=[]), "crease"),
    (lambda d: d["crease"].append(dict(d["crease"][0])), "crease[1].mode"),
])
def test_other_bad_fields(tmp_path, mutate, path):
    data = example_dict()
    mutate(data)
    assert spec_error(data, tmp_path).path == path


def test_invalid_toml_and_unreadable_file(tmp_path):
    err = spec_error("version = 1\n[paper\nwidth = 2", tmp_path, suffix=".toml")
    assert "invalid TOML" in str(err)
    with pytest.raises(cf.SpecError, match="cannot read"):
        cf.load_spec(tmp_path / "missing.toml")
    (tmp_path / "x.yaml").write_text("a: 1")
    with pytest.raises(cf.SpecError, match="expected a .toml or .json"):
        cf.load_spec(tmp_path / "x.yaml")
