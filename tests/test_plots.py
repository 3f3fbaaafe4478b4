"""Pictures for people in SVG: the print-style crease pattern, the parameter graphs, sweep plots."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from importlib import resources

import numpy as np
import pytest
from click.testing import CliRunner

from curvedfold.cli import main
from curvedfold.exchange.svg import SECTION_FILL, nice_ticks, plot

NS = "{http://www.w3.org/2000/svg}"


@pytest.fixture
def runner():
    return CliRunner()


def example(runner, tmp_path, name):
    assert runner.invoke(main, ["example", name, "-o", str(tmp_path)]).exit_code == 0
    return tmp_path / f"{name}.toml"


def groups(root):
    return {g.get("class"): g for g in root.iter(f"{NS}g") if g.get("class")}


def test_build_style_print_and_the_import_style_unchanged(runner, tmp_path):
    spec = example(runner, tmp_path, "three-creases")
    for style in ("import", "print"):
        r = runner.invoke(main, ["build", str(spec), "-o", str(tmp_path / style), "--format", "svg",
                                 "--style", style, "-q"])
        assert r.exit_code == 0, r.output
    imp = ET.parse(tmp_path / "import" / "three-creases.svg").getroot()
    prn = ET.parse(tmp_path / "print" / "three-creases.svg").getroot()
    # the import file keeps Origami Simulator's contract: yellow rulings, opacity = angle / 180
    g = groups(imp)
    assert g["rulings"].get("stroke") == "#FFFF00" and g["mountain"].get("stroke") == "#FF0000"
    opacities = [float(l.get("stroke-opacity")) for l in g["mountain"].iter(f"{NS}line")]
    assert opacities and max(opacities) < 1.0
    # the print file: same physical scale (10 units per mm), opaque wide creases, thin rulings
    assert prn.get("width").endswith("mm") and float(prn.get("width")[:-2]) > 200.0
    vb = [float(v) for v in prn.get("viewBox").split()]
    assert vb[2] == pytest.approx(float(prn.get("width")[:-2]) * 10)
    p = groups(prn)
    assert float(p["mountain"].get("stroke-opacity")) == 1.0 and float(p["valley"].get("stroke-opacity")) == 1.0
    assert float(p["mountain"].get("stroke-width")) >= 4 * float(p["ruling"].get("stroke-width"))
    assert p["ruling"].get("stroke") != "#FFFF00"
    assert len(list(p["mountain"].iter(f"{NS}line"))) == len(list(g["mountain"].iter(f"{NS}line")))
    texts = [t.text for t in prn.iter(f"{NS}text")]
    assert {"mountain", "valley", "ruling", "outline"} <= set(texts)
    assert any("50 mm" in t for t in texts)  # a scale bar of a round length
    bar = [l for l in p["scale-bar"].iter(f"{NS}line")][0]
    assert float(bar.get("x2")) - float(bar.get("x1")) == pytest.approx(500.0)  # 50 mm at 10 units / mm


def test_nice_ticks():
    assert nice_ticks(0, 300, 7).tolist() == [0, 50, 100, 150, 200, 250, 300]
    assert nice_ticks(-0.0084, 0.0084, 4).tolist() == pytest.approx([-0.005, 0, 0.005])
    t = nice_ticks(0.13, 0.91, 5)
    assert t.min() >= 0.13 and t.max() <= 0.91 and 3 <= len(t) <= 7


def test_parameter_graphs_have_ticks_and_grey_sections(runner, tmp_path):
    spec = example(runner, tmp_path, "s-crease")
    out = tmp_path / "s.svg"
    assert runner.invoke(main, ["plot", str(spec), "-o", str(out)]).exit_code == 0
    root = ET.parse(out).getroot()
    panels = [g for g in root.iter(f"{NS}g") if (g.get("class") or "").startswith("panel")]
    for panel in panels:
        ticks = [g for g in panel.iter(f"{NS}g") if g.get("class") == "ticks"][0]
        assert len(list(ticks)) >= 5 + 3  # x ticks (0..300 by 50) and y ticks
        labels = [t.text for t in panel.iter(f"{NS}text")]
        assert "150" in labels and "300" in labels
    fills = {r.get("fill") for r in root.iter(f"{NS}rect") if (r.get("class") or "").startswith("section")}
    assert fills == set(SECTION_FILL.values())
    strokes = {l.get("stroke") for l in panels[0].iter(f"{NS}polyline")}
    # no series is drawn in a shading's colour; "before" is dashed
    assert not strokes & fills
    assert any(l.get("stroke-dasharray") for l in panels[0].iter(f"{NS}polyline"))


def test_sweep_plot_marks_failing_designs(runner, tmp_path):
    svg = plot([("a", [1, 2, 3, 4], [0.1, 0.2, np.nan, 0.4], [False, True, True, False])],
               xlabel="x", ylabel="y")
    root = ET.fromstring(svg)
    failed = [g for g in root.iter(f"{NS}g") if g.get("class") == "failed"]
    assert len(failed) == 2  # the failing point, and the design that was not built on the axis
    assert any("failed design" in (t.text or "") for t in root.iter(f"{NS}text"))
    spec = tmp_path / "sw.toml"
    text = example(runner, tmp_path, "one-crease").read_text().replace('"one-crease"', '"sw"')
    assert "isometry_mm = 0.1\n" in text
    spec.write_text(text.replace("samples = 100", "samples = 20").replace("isometry_mm = 0.1\n", "isometry_mm = 0.01\n"))
    r = runner.invoke(main, ["sweep", str(spec), "--set", "crease[0].alpha_deg[1]=10:70:20", "-o",
                             str(tmp_path / "sweep"), "-q"])
    rows = __import__("json").loads((tmp_path / "sweep" / "sweep.json").read_text())
    rows = rows["designs"] if isinstance(rows, dict) else rows
    n_bad = sum(1 for row in rows if row.get("ok") is not True)
    assert 0 < n_bad < len(rows), r.output
    root = ET.parse(tmp_path / "sweep" / "sweep.svg").getroot()
    assert len([g for g in root.iter(f"{NS}g") if g.get("class") == "failed"]) == n_bad
