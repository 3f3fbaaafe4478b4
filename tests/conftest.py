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
