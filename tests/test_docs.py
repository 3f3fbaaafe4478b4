"""Docstring examples run, and the README's quoted figures are what the commands print."""

import doctest
import importlib
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

MODULES = ["curvedfold.crease", "curvedfold.model", "curvedfold.geometry", "curvedfold.rulings", "curvedfold.multicrease.sheet",
           "curvedfold.mesh", "curvedfold.developability", "curvedfold.spec", "curvedfold.rgbd.pattern"]
README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def readme_blocks(marker: str) -> list[str]:
    """Blocks of the README introduced by ``<!-- marker: COMMAND -->`` then a fenced block."""
    text = README.read_text()
    return re.findall(rf"<!-- {marker}: (.*?) -->\s*```text\n(.*?)```", text, flags=re.S)


def test_readme_study_tables_are_what_study_prints(tmp_path):
    from curvedfold.cli import main

    blocks = readme_blocks("printed by")
    assert blocks, "the README quotes at least one command's output"
    runner = CliRunner()
    for name in ("one-crease", "s-crease", "three-creases"):
        assert runner.invoke(main, ["example", name, "-o", str(tmp_path / "work")]).exit_code == 0
    for command, quoted in blocks:
        args = command.split()
        assert args[0] == "curvedfold"
        args = [a.replace("work/", f"{tmp_path}/work/") for a in args[1:]]
        result = runner.invoke(main, args)
        assert result.exit_code in (0, 1), result.output
        assert result.output.strip() == quoted.strip(), command
