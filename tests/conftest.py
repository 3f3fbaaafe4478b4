"""Shared fixtures: a 200 mm sheet and the bundled one-crease design."""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

import curvedfold as cf
from designs import DESIGNS, make_crease

# Under CI the property tests draw the same examples every run (a submission must not land or
# fail by chance); elsewhere they explore new ones each time.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI", "").lower() == "true":
    settings.load_profile("ci")


@pytest.fixture
def paper200() -> cf.Paper:
    return cf.Paper.rectangle(200.0, 200.0)


@pytest.fixture
def one_crease(paper200) -> cf.FoldModel:
    return cf.FoldModel(paper200, (make_crease("2d", DESIGNS["2d"][0], 100),), name="one-crease")


# The shared real-browser harness (tests/browser/harness.py): tests marked `browser` use these.
@pytest.fixture(scope="session")
def browser():
    """A :class:`browser.harness.Browser` (chromium + puppeteer-core); skips with the reason where
    they are absent, fails instead under CI=true."""
    from browser.harness import Browser, chromium_path, missing_tools, node_modules_with

    reason = missing_tools()
    if reason:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(reason)
        pytest.skip(reason)
    return Browser(chromium_path(), node_modules_with("puppeteer-core"))


@pytest.fixture(scope="session")
def serve_folder():
    """``serve_folder(path) -> "http://127.0.0.1:PORT"``: the folder served on loopback on a free
    port until the session ends."""
    from browser.harness import FolderServer

    servers = []

    def serve(folder):
        servers.append(FolderServer(folder))
        return servers[-1].url

    yield serve
    for s in servers:
        s.close()
