"""`curvedfold view`: one self-contained HTML file, checked as text and in a real browser."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from curvedfold.cli import main
from designs import one_crease_toml

SPEC = one_crease_toml("viewed", 40, height=160.0)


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


def crop(path, rect):
    from PIL import Image

    a = np.asarray(Image.open(path).convert("RGB")).astype(float)
    x, y, w, h = (int(round(rect[k])) for k in ("x", "y", "width", "height"))
    return a[y:y + h, x:x + w]


def covered(a):
    """The share of pixels that differ from the corner's (the background)."""
    return (np.abs(a - a[0, 0]).max(axis=-1) > 12).mean()


RECTS = """const r = (s) => { const b = document.querySelector(s).getBoundingClientRect();
  return {x: b.x, y: b.y, width: b.width, height: b.height}; };
return {view: r("#view3d canvas"), pattern: r("#pattern"), label: document.querySelector("#frame-label").textContent,
        frames: window.curvedfoldViewer.frames};"""


@pytest.mark.browser
@pytest.mark.slow
def test_the_viewer_in_chromium(tmp_path, browser, serve_folder):
    """Through the shared harness (tests/browser): no console or page error, a 3D canvas that is
    not blank, a slider that changes both pictures, the wheel zooms. CURVEDFOLD_SCREENSHOTS=DIR
    keeps the screenshots (DIR/viewer-first.png, -last.png, -zoomed.png)."""
    html = write_view(tmp_path, "--frames", "6")
    shots = Path(os.environ.get("CURVEDFOLD_SCREENSHOTS") or tmp_path / "shots")
    shots.mkdir(parents=True, exist_ok=True)
    first, last, zoomed = (str(shots / f"viewer-{n}.png") for n in ("first", "last", "zoomed"))
    base = serve_folder(tmp_path)
    out = browser.run(f"{base}/{html.name}", [
        {"wait": "window.curvedfoldViewer !== undefined"},
        {"sleep_ms": 300},
        {"eval": RECTS, "name": "first"},
        {"screenshot": first},
        {"eval": """const s = document.querySelector("#frame"); s.value = s.max;
                    s.dispatchEvent(new Event("input", {bubbles: true}));""", "name": "moved"},
        {"sleep_ms": 300},
        {"eval": RECTS, "name": "last"},
        {"screenshot": last},
        {"eval": """const c = document.querySelector("#view3d canvas"); const b = c.getBoundingClientRect();
                    for (let i = 0; i < 5; i++) c.dispatchEvent(new WheelEvent("wheel", {deltaY: -200, deltaMode: 0,
                      clientX: b.x + b.width / 2, clientY: b.y + b.height / 2, bubbles: true, cancelable: true}));""",
         "name": "zoom"},
        {"sleep_ms": 300},
        {"screenshot": zoomed},
    ], viewport=(1400, 800))
    assert out["ok"], out.get("error")
    assert out["console_errors"] == [] and out["page_errors"] == [], out
    r0, r1 = out["results"]["first"], out["results"]["last"]
    assert r0["frames"] == 6 and r1["label"].startswith("frame 5 of 5")
    view0 = crop(first, r0["view"])
    share = covered(view0)
    assert share > 0.05, f"the 3D view is blank ({share:.1%} of it differs from the background)"
    assert view0.std() > 5
    assert np.any(np.all(np.abs(view0 - [31, 95, 191]) < 40, axis=-1)), "no valley-blue crease in 3D"
    pattern0 = crop(first, r0["pattern"])
    assert covered(pattern0) > 0.2
    view1, pattern1 = crop(last, r1["view"]), crop(last, r1["pattern"])
    assert np.abs(view0 - view1).mean() > 1.0, "moving the slider did not change the 3D picture"
    assert np.abs(pattern0 - pattern1).mean() > 0.3, "the rulings of the 2D pattern did not move"
    view2 = crop(zoomed, r1["view"])
    assert covered(view2) > covered(view1) * 1.1, "the wheel did not zoom in"
