"""The shared real-browser harness: a folder served on 127.0.0.1, Debian's chromium driven by
npm's puppeteer-core through ``harness.js`` (next to this file).

Python side of the tier marked ``browser`` (pyproject markers). Usage from a test::

    def test_page(browser, serve_folder):
        base = serve_folder(some_folder)                  # http://127.0.0.1:PORT
        out = browser.run(f"{base}/index.html", [
            {"wait": "document.readyState === 'complete'"},
            {"eval": "return document.title", "name": "title"},
            {"screenshot": str(tmp_path / "page.png")},
        ])
        assert out["ok"], out["error"]
        assert not out["console_errors"]

The fixtures ``browser`` and ``serve_folder`` live in tests/conftest.py. Where chromium, node or
puppeteer-core is absent the ``browser`` fixture skips with the reason, and fails instead under
CI=true (``.ci/run`` installs chromium with apt-get and puppeteer-core into ``.ci/node``).
"""

from __future__ import annotations

import functools
import http.server
import json
import os
import shutil
import subprocess
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HARNESS_JS = Path(__file__).with_name("harness.js")


def chromium_path() -> str | None:
    """The installed Chromium binary (``CURVEDFOLD_CHROMIUM`` first, then Debian's names)."""
    for c in (os.environ.get("CURVEDFOLD_CHROMIUM"), "chromium", "chromium-browser"):
        if c and shutil.which(c):
            return shutil.which(c)
    return None


def node_modules_with(package: str) -> str | None:
    """A node_modules folder holding ``package``: ``CURVEDFOLD_NODE_PATH``, ``.ci/node``, npm's global root."""
    candidates = [os.environ.get("CURVEDFOLD_NODE_PATH", ""), str(ROOT / ".ci" / "node" / "node_modules")]
    npm = shutil.which("npm")
    if npm:
        out = subprocess.run([npm, "root", "-g"], capture_output=True, text=True)
        candidates.append(out.stdout.strip())
    for c in candidates:
        if c and (Path(c) / package).is_dir():
            return c
    return None


def missing_tools() -> str | None:
    """Why the browser tier cannot run here, or None when it can."""
    if not shutil.which("node"):
        return "node is not installed (.ci/run needs node and npm)"
    if chromium_path() is None:
        return "chromium is not installed (Debian: apt-get install -y chromium; .ci/run does it)"
    if node_modules_with("puppeteer-core") is None:
        return "npm's puppeteer-core is not installed (.ci/run installs it into .ci/node)"
    return None


@dataclass(frozen=True)
class Browser:
    """Runs ``harness.js`` jobs: one page, a list of steps, one JSON answer."""

    executable: str
    node_path: str

    def run(self, url: str, steps: list[dict], *, timeout_s: float = 600.0, step_timeout_ms: int = 60000,
            viewport: tuple[int, int] = (800, 600)) -> dict:
        """Open ``url`` in a fresh headless Chromium, run ``steps`` (see harness.js), and return
        ``{"ok", "results", "console_errors", "page_errors", "error"?, "step"?}``."""
        job = {"executablePath": self.executable, "url": url, "steps": steps,
               "timeout_ms": step_timeout_ms, "viewport": list(viewport)}
        with tempfile.TemporaryDirectory(prefix="cf-browser-") as tmp:
            path = Path(tmp) / "job.json"
            path.write_text(json.dumps(job))
            env = {**os.environ, "NODE_PATH": self.node_path, "HOME": os.environ.get("HOME", tmp)}
            out = subprocess.run(["node", str(HARNESS_JS), str(path)], capture_output=True, text=True,
                                 env=env, timeout=timeout_s)
        lines = out.stdout.strip().splitlines()
        if out.returncode != 0 or not lines:
            raise RuntimeError(f"harness.js exited {out.returncode}: {out.stderr.strip()[-2000:]}")
        return json.loads(lines[-1])


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:  # keep pytest's output clean
        pass


class FolderServer:
    """A folder served over HTTP on 127.0.0.1 on a free port, in a thread."""

    def __init__(self, folder: str | Path):
        handler = functools.partial(_QuietHandler, directory=str(folder))
        self._httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        self._httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self._httpd.server_address[1]}"
        self._thread = threading.Thread(target=self._httpd.serve_forever, daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._httpd.shutdown()
        self._httpd.server_close()
        self._thread.join(timeout=5)
