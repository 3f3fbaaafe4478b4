"""The documentation runs: docstring examples, every command and Python snippet of the README and
of docs/*.md, every image they link, and every quoted output is what its command prints.

Commands are the lines of ```bash blocks and the inline code spans that are whole commands
(``curvedfold ...`` with no placeholder such as SPEC or FILE). Each page runs in a temporary
folder of its own, in order, after ``curvedfold example NAME -o work/`` of each bundled example it
uses as ``work/NAME.toml`` without writing it itself; every example spec the page works on is
cut to 30 samples (small inputs: the commands and their options are what is tested here, the
figures at 100 samples by the quoted-output test below and by the other test files).
The heavy ones (pictures, sweeps, rotational optimisation, RGBD, benchmarks) run in the slow tier. Not run: the
install and test commands themselves (``pip install``, ``pytest``, ``.ci/run``), which are what
runs this test, and the commands of :data:`NO_INPUT`, whose input no documented command makes.
"""

import doctest
import glob
import importlib
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

#: the modules with docstring examples (each must run at least one)
MODULES = ["curvedfold.crease", "curvedfold.model", "curvedfold.geometry", "curvedfold.rulings",
           "curvedfold.multicrease.sheet", "curvedfold.contracts", "curvedfold.study", "curvedfold.rgbd.pattern"]
ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README] + sorted((ROOT / "docs").glob("*.md"))

#: commands that are what runs this test, not something it can run
NOT_RUN = ("pip install", "pytest", ".ci/run", "npm ", "node ")
#: commands whose input no documented command makes (the page says where it came from)
NO_INPUT = {"curvedfold fit curvedfold/examples/one-crease.toml --target work/cylinder.ply -o cyl.toml --max-points 1500":
            "docs/fit.md's targets are made by benchmarks/fit_targets.py, a script the pages' runner does not run",
            "curvedfold fit curvedfold/examples/one-crease.toml --target work/known.csv -o known.toml --report known.json"
            " --max-points 1500 --sigma 0.5": "the same"}
#: words that make a command or snippet heavy (slow tier)
#: (pictures too: each takes seconds; tests/test_picture.py and test_viewer.py cover them everyday)
HEAVY = ("curvedfold rotational", "curvedfold rgbd", "benchmarks/", "optimise_keyframes", "keyframes.toml",
         "fitted.toml", "curvedfold fit", "curvedfold render", "curvedfold view", "curvedfold sweep")
#: placeholders of syntax descriptions (not commands to run)
PLACEHOLDER = re.compile(r"\b(SPEC|DIR|FILE|NAME|PATH|ADDR|CAPTURE|N|OUT|FIGURE|COMMAND)\b|\\\||\.\.\.|\[")


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0, f"{name} has no docstring examples to run"
    assert result.failed == 0


def rel(page: Path) -> str:
    return str(page.relative_to(ROOT))


def commands_of(page: Path) -> list[str]:
    """The page's commands in order: ```bash lines (comments dropped) and whole inline commands
    (``curvedfold ...``, ``python benchmarks/...``) that hold no placeholder."""
    text = page.read_text()
    out = []
    for m in re.finditer(r"```(\w*)\n(.*?)```|`((?:curvedfold|python benchmarks/)[^`]*)`", text, flags=re.S):
        if m.group(3):
            cmd = " ".join(m.group(3).split())
            if not PLACEHOLDER.search(cmd) and len(cmd.split()) > 2 or cmd.startswith("python "):
                out.append(cmd)
        elif m.group(1) == "bash":
            for line in m.group(2).splitlines():
                line = re.sub(r"\s+#.*$", "", line).strip()
                if line and not line.startswith("#"):
                    out.append(line)
    return out


def snippets_of(page: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.S)


def heavy(text: str) -> bool:
    return any(h in text for h in HEAVY)


def benchmark(line: str) -> bool:
    return line.startswith("python benchmarks/")


def cases(slow: bool):
    """Pages with something for the tier: the everyday tier runs a page's light commands and
    snippets, the slow tier the whole page in order (the heavy ones need the light ones before)."""
    out = []
    for page in PAGES:
        items = [c for c in commands_of(page) if not benchmark(c)] + snippets_of(page)
        if (any(heavy(i) for i in items) if slow else any(not heavy(i) for i in items)):
            out.append(pytest.param(page, id=rel(page)))
    return out


def benchmarks_named():
    return sorted({c.split()[1] for p in PAGES for c in commands_of(p) if benchmark(c)})


#: the docs' commands run on the bundled examples at this many samples (the docs use 100)
SMALL_SAMPLES = 30


def shrink_examples(folder: Path = Path("work")) -> None:
    """Small inputs: the example specs in ``folder`` at :data:`SMALL_SAMPLES` samples."""
    for spec in folder.glob("*.toml"):
        text = spec.read_text()
        small = re.sub(r"(?m)^samples = (\d+)", lambda m: f"samples = {min(int(m.group(1)), SMALL_SAMPLES)}", text)
        if small != text:
            spec.write_text(small)


def run_command(line: str, runner, done: set | None = None) -> None:
    """Run the parts of ``line`` (``a && b``); a part already in ``done`` (a page that names a
    command twice, e.g. in a table of run times) is not run again."""
    from curvedfold.cli import main

    done = set() if done is None else done
    for part in line.split("&&"):
        part = part.strip()
        if any(part.startswith(n) for n in NOT_RUN) or part in done or part in NO_INPUT:
            continue
        done.add(part)
        args = shlex.split(part)
        args = [x for a in args for x in (sorted(glob.glob(a)) or [a] if "*" in a else [a])]
        if args[0] == "curvedfold":
            result = runner.invoke(main, args[1:])
            # 1 is a design failing its tolerances (the docs show such designs on purpose)
            assert result.exit_code in (0, 1), f"{part}\n{result.output}"
            assert "Traceback" not in result.output, part
            if args[1] == "example":
                shrink_examples()
        elif args[0] == "python":
            run = subprocess.run([sys.executable, *args[1:]], capture_output=True, text=True, cwd=os.getcwd(),
                                 env=os.environ)
            assert run.returncode == 0, f"{part}\n{run.stderr[-3000:]}"
        else:
            pytest.fail(f"{part}: not a command this test knows how to run; add it to NOT_RUN or run it")


def run_page(page: Path, tmp_path, monkeypatch, *, everything: bool) -> None:
    from curvedfold.cli import main

    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    text = page.read_text()
    made = set(re.findall(r"curvedfold example ([a-z0-9-]+) -o work/", text))
    for name in sorted(set(re.findall(r"work/([a-z0-9-]+)\.toml", text)) - made):
        assert runner.invoke(main, ["example", name, "-o", "work/"]).exit_code == 0, name
    shrink_examples()
    (tmp_path / "out").mkdir(exist_ok=True)
    (tmp_path / "docs" / "images").mkdir(parents=True, exist_ok=True)
    for name in ("curvedfold", "benchmarks"):  # pages that name files of the repository
        (tmp_path / name).symlink_to(ROOT / name)
    done: set = set()
    for line in commands_of(page):
        if not benchmark(line) and (everything or not heavy(line)):
            run_command(line, runner, done)
    for k, code in enumerate(snippets_of(page)):
        if not (everything or not heavy(code)):
            continue
        try:
            exec(compile(code, f"{rel(page)} snippet {k}", "exec"), {"__name__": "__doc__"})
        except Exception as err:  # the message is the point
            pytest.fail(f"{rel(page)}, Python snippet {k}: {type(err).__name__}: {err}")


@pytest.mark.parametrize("page", cases(slow=False))
def test_commands_and_snippets_run(page, tmp_path, monkeypatch):
    run_page(page, tmp_path, monkeypatch, everything=False)


@pytest.mark.slow
@pytest.mark.parametrize("page", cases(slow=True))
def test_heavy_commands_and_snippets_run(page, tmp_path, monkeypatch):
    run_page(page, tmp_path, monkeypatch, everything=True)


@pytest.mark.slow
@pytest.mark.parametrize("script", benchmarks_named())
def test_benchmark_scripts_the_docs_name_run(script, tmp_path, monkeypatch):
    """Each benchmark script a page names, once (minutes each: rotational_examples.py runs five
    sphere optimisations)."""
    monkeypatch.chdir(tmp_path)
    run_command(f"python {ROOT / script}", CliRunner())


def test_the_commands_left_out_are_still_in_the_docs():
    """NO_INPUT names commands of the pages, not forgotten ones."""
    every = {c for p in PAGES for c in commands_of(p)}
    assert set(NO_INPUT) <= every


def test_the_pages_hold_commands_and_the_readme_starts_with_the_two():
    first = commands_of(README)[:2]
    assert first == ["pip install . && curvedfold example one-crease -o work/ && curvedfold build work/one-crease.toml -o out/",
                     "pip install '.[test]' && pytest"]
    assert sum(len(commands_of(p)) for p in PAGES) >= 20
    assert sum(len(snippets_of(p)) for p in PAGES) >= 4


def test_every_linked_image_and_page_exists():
    missing = []
    for page in PAGES:
        text = page.read_text()
        for target in re.findall(r"\]\(([^)#\s]+)\)", text) + re.findall(r'<img src="([^"]+)"', text):
            if "://" in target:
                continue
            if not (page.parent / target).exists():
                missing.append(f"{rel(page)} -> {target}")
    assert not missing, missing
    text = README.read_text()
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text) + re.findall(r'<img src="([^"]+)"', text)
    assert len(images) >= 6  # what the first command made, and one for each thing you can do


def quoted_blocks(marker: str) -> list[tuple[str, str]]:
    """Blocks of every page introduced by ``<!-- marker: COMMAND -->`` then a fenced block."""
    out = []
    for page in PAGES:
        out += re.findall(rf"<!-- {marker}: (.*?) -->\s*```text\n(.*?)```", page.read_text(), flags=re.S)
    return out


def test_quoted_study_tables_are_what_study_prints(tmp_path):
    from curvedfold.cli import main

    blocks = quoted_blocks("printed by")
    assert blocks, "the docs quote at least one command's output"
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
