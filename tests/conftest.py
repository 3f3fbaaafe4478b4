"""Shared fixtures: a 200 mm sheet and the bundled one-crease design."""

from __future__ import annotations

import pytest

import curvedfold as cf
from designs import DESIGNS, make_crease


@pytest.fixture
def paper200() -> cf.Paper:
    return cf.Paper.rectangle(200.0, 200.0)


@pytest.fixture
def one_crease(paper200) -> cf.FoldModel:
    return cf.FoldModel(paper200, (make_crease("2d", DESIGNS["2d"][0], 100),), name="one-crease")
