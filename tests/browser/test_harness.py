"""The browser harness itself: a page served on 127.0.0.1, steps, results, console errors."""

import pytest

pytestmark = pytest.mark.browser


def test_harness_runs_steps_and_reports_console_errors(browser, serve_folder, tmp_path):
    (tmp_path / "index.html").write_text(
        "<!doctype html><title>t</title><input id='f' type='file'>"
        "<button id='b' onclick=\"document.title='clicked'\">b</button>"
        "<canvas id='c'></canvas><script>console.error('deliberate');</script>")
    (tmp_path / "upload.txt").write_text("hello")
    base = serve_folder(tmp_path)
    out = browser.run(f"{base}/index.html", [
        {"wait": "document.readyState === 'complete'"},
        {"click": "#b"},
        {"eval": "return document.title", "name": "title"},
        {"upload": "#f", "file": str(tmp_path / "upload.txt")},
        {"eval": "return await document.getElementById('f').files[0].text()", "name": "uploaded"},
        {"eval": "return !!document.getElementById('c').getContext('webgl')", "name": "webgl"},
        {"screenshot": str(tmp_path / "page.png")},
    ])
    assert out["ok"], out.get("error")
    assert out["results"] == {"title": "clicked", "uploaded": "hello", "webgl": True}
    assert "deliberate" in out["console_errors"]  # (a favicon 404 may come too)
    assert (tmp_path / "page.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_harness_names_the_failing_step(browser, serve_folder, tmp_path):
    (tmp_path / "index.html").write_text("<!doctype html><title>t</title>")
    out = browser.run(f"{serve_folder(tmp_path)}/index.html",
                      [{"eval": "return 1", "name": "one"}, {"click": "#absent", "timeout_ms": 500}],
                      step_timeout_ms=1000)
    assert not out["ok"] and out["step"] == 1 and out["results"] == {"one": 1}
