"""`curvedfold view`: one self-contained HTML file, checked as text and in a real browser."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from curvedfold.cli import main

CHECK_JS = Path(__file__).parent / "browser" / "viewer_check.js"

SPEC = """version = 1
name = "viewed"
[paper]
width = 200.0
height = 160.0
[[crease]]
mode = "2d"
samples = 40
length = 260.0
start = [-14.0, 17.0]
heading_deg = 50.0
k2d = [0.00625, 0.00714, 0.00667, 0.00625]
alpha_deg = [30.0, 32.0, 34.0, 36.0]
tau = [0.0, 0.001, 0.0, -0.001]
assignment = "valley"
"""


def write_view(tmp_path, *args):
    spec = tmp_path / "viewed.toml"
    spec.write_text(SPEC)
    out = tmp_path / "viewed.html"
    result = CliRunner().invoke(main, ["view", str(spec), "-o", str(out), *args])
    assert result.exit_code == 0, result.output
    return out


def payload(html: str) -> dict:
    m = re.search(r'<script id="curvedfold-data" type="application/json">(.*?)</script>', html, re.S)
    return json.loads(m.group(1))


def test_the_file_is_self_contained_and_carries_every_frame(tmp_path):
    html = write_view(tmp_path, "--frames", "5").read_text()
    # nothing is loaded from elsewhere, and the page forbids it
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", html)
    assert "default-src 'none'" in html
    assert "Three.js Authors" in html and "SPDX-License-Identifier: MIT" in html
    d = payload(html)
    assert len(d["frames"]) == 5 and "topology" in d["frames"][0]
    first, last = d["frames"][0], d["frames"][-1]
    # the rulings move: the flat frame's 2D pattern differs from the design's
    assert np.abs(np.array(first["pattern"]) - np.array(last["pattern"])).max() > 1.0
    assert np.abs(np.array(last["positions"]).reshape(-1, 3)[:, 2]).max() < 1e-6  # flat at the end
    assert len(first["topology"]["edges"]["V"]) > 0 and len(first["topology"]["edges"]["M"]) == 0
    rows = dict(map(tuple, first["report"]))
    assert rows["verdict"] == "ok" and rows["samples"] == 40 and "isometry_max" in rows


def test_view_refuses_a_wrong_name_and_an_existing_file(tmp_path):
    out = write_view(tmp_path)
    runner = CliRunner()
    r = runner.invoke(main, ["view", str(tmp_path / "viewed.toml"), "-o", str(out)])
    assert r.exit_code == 2 and "exists" in r.output
    r = runner.invoke(main, ["view", str(tmp_path / "viewed.toml"), "-o", str(tmp_path / "x.png")])
    assert r.exit_code == 2 and ".html" in r.output


def browser_env() -> dict:
    """NODE_PATH with puppeteer-core and the chromium to drive (skip, or fail under CI, without)."""
    chromium = os.environ.get("CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    node = shutil.which("node")
    candidates = [os.environ.get("CURVEDFOLD_NODE_PATH", ""), os.environ.get("NODE_PATH", ""),
                  str(Path(__file__).resolve().parents[1] / ".ci" / "node" / "node_modules")]
    npm = shutil.which("npm")
    if npm:
        candidates.append(subprocess.run([npm, "root", "-g"], capture_output=True, text=True).stdout.strip())
    found = next((c for c in candidates if c and (Path(c) / "puppeteer-core").is_dir()), None)
    if chromium and node and found:
        return {**os.environ, "NODE_PATH": found, "CHROMIUM": chromium}
    missing = ", ".join(n for n, ok in (("chromium", chromium), ("node", node), ("npm's puppeteer-core", found))
                        if not ok)
    reason = f"the browser test needs {missing} (.ci/run installs them)"
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(reason)
    pytest.skip(reason)


def stats(path):
    from PIL import Image

    a = np.asarray(Image.open(path).convert("RGB")).astype(float)
    return a, (np.abs(a - a[0, 0]).max(axis=-1) > 12).mean()


@pytest.mark.browser
@pytest.mark.slow
def test_the_viewer_in_chromium(tmp_path):
    """No console error, a canvas that is not blank, a slider that changes the picture, and the
    mouse orbits. CURVEDFOLD_SCREENSHOTS=DIR keeps the screenshots."""
    env = browser_env()
    html = write_view(tmp_path, "--frames", "6")
    shots = Path(os.environ.get("CURVEDFOLD_SCREENSHOTS") or tmp_path / "shots")
    shots.mkdir(parents=True, exist_ok=True)
    run = subprocess.run(["node", str(CHECK_JS), str(html), str(shots)], capture_output=True, text=True,
                         env=env, timeout=180)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out["errors"] == [], out["errors"]
    assert out["frames"] == 6
    by = {s["name"]: s for s in out["shots"]}
    first, covered = stats(by["first"]["canvas"])
    assert covered > 0.05, f"the 3D view is blank ({covered:.1%} of it differs from the background)"
    assert first.std() > 5
    # the model's colours are there: the valley crease's blue and the sheet
    assert np.any(np.all(np.abs(first - [31, 95, 191]) < 40, axis=-1))
    _, covered_2d = stats(by["first"]["pattern"])
    assert covered_2d > 0.2
    last, _ = stats(by["last"]["canvas"])
    assert by["last"]["label"].startswith("frame 5 of 5")
    assert np.abs(first - last).mean() > 1.0, "moving the slider did not change the 3D picture"
    last_2d, _ = stats(by["last"]["pattern"])
    first_2d, _ = stats(by["first"]["pattern"])
    assert np.abs(first_2d - last_2d).mean() > 0.3, "the rulings of the 2D pattern did not move"
    orbited, _ = stats(by["orbited"]["canvas"])
    assert np.abs(orbited - last).mean() > 1.0, "dragging did not orbit the view"
