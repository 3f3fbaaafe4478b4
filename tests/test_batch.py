"""Batch builds, sweeps, JUnit reports and Dask: exit codes, rows, atomic outputs, identity."""

import json
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from importlib import resources
from pathlib import Path

import pytest
from click.testing import CliRunner

from curvedfold import batch
from curvedfold.cli import main

EXAMPLE = (resources.files("curvedfold") / "examples" / "one-crease.toml").read_text()


def designs(folder: Path, n: int, *, bad: bool = False, failing: bool = False) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(n):
        p = folder / f"d{i:03d}.toml"
        text = EXAMPLE.replace('name = "one-crease"', f'name = "d{i:03d}"')
        p.write_text(text.replace("alpha_deg = [30.0, 32.0, 34.0, 36.0]",
                                  f"alpha_deg = [30.0, {31 + (i % 5) * 0.5}, 34.0, 36.0]"))
        paths.append(p)
    if bad:
        p = folder / "invalid.toml"
        p.write_text(EXAMPLE.replace("alpha_deg =", "alpha_degs ="))
        paths.append(p)
    if failing:
        p = folder / "failing.toml"
        p.write_text(EXAMPLE.replace('name = "one-crease"', 'name = "failing"')
                     .replace("flatness_mm = 0.1 ", "flatness_mm = 1e-9 "))
        paths.append(p)
    return paths


def test_one_invalid_and_one_failing_spec_do_not_stop_the_others(tmp_path):
    specs = designs(tmp_path / "in", 3, bad=True, failing=True)
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["batch", *map(str, specs), "-o", str(out), "-j", "2"])
    assert result.exit_code == 2, result.output
    rows = {r["design"]: r for r in json.loads((out / "summary.json").read_text())}
    assert rows["invalid"]["status"] == "invalid" and "did you mean 'alpha_deg'" in rows["invalid"]["error"]
    assert rows["failing"]["status"] == "failed" and "flatness" in rows["failing"]["error"]
    for i in range(3):
        assert rows[f"d{i:03d}"]["status"] == "built" and rows[f"d{i:03d}"]["ok"] is True
        for ext in ("obj", "glb", "svg", "fold", "report.json"):
            assert (out / f"d{i:03d}.{ext}").stat().st_size > 0
    csv = (out / "summary.csv").read_text().splitlines()
    assert len(csv) == 6 and csv[0].startswith("design,status,ok,angle_sum_max")
    only_failing = CliRunner().invoke(main, ["batch", str(specs[0]), str(specs[-1]), "-o", str(out),
                                            "--report-only", "--overwrite"])
    assert only_failing.exit_code == 1


def _complete(path: Path) -> bool:
    data = path.read_bytes()
    if path.suffix in (".json", ".fold"):
        json.loads(data)
    elif path.suffix == ".glb":
        assert int.from_bytes(data[8:12], "little") == len(data)
    elif path.suffix == ".svg":
        ET.fromstring(data)
    elif path.suffix == ".obj":
        assert data.endswith(b"\n") and b"\nf " in data
    return True


def test_interrupted_batch_leaves_no_partial_file_and_resumes(tmp_path):
    specs = designs(tmp_path / "in", 30)
    out = tmp_path / "out"
    # run from tmp_path: in the repository's root `python -m` would find the source tree first
    proc = subprocess.Popen([sys.executable, "-m", "curvedfold.cli", "batch", *map(str, specs),
                             "-o", str(out), "-q"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            cwd=tmp_path)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob("*.report.json"))) < 5:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert out.is_dir(), proc.stderr.read().decode()
    finals = [p for p in out.iterdir() if not p.name.startswith(".")]
    assert 0 < len(finals) < 5 * 30, "killed midway"
    for p in finals:
        assert _complete(p), p
    before = {p.name: p.stat().st_mtime_ns for p in finals}
    result = CliRunner().invoke(main, ["batch", *map(str, specs), "-o", str(out), "-q"])
    assert result.exit_code == 0, result.output
    assert not list(out.glob(".*.part"))
    rows = json.loads((out / "summary.json").read_text())
    skipped = {r["design"] for r in rows if r["status"] == "skipped"}
    assert skipped and len(skipped) < 30
    for name, mtime in before.items():
        design = name.split(".")[0]
        if design in skipped:
            assert (out / name).stat().st_mtime_ns == mtime  # not written again
    for s in specs:
        for ext in ("obj", "glb", "svg", "fold", "report.json"):
            assert _complete(out / f"{s.stem}.{ext}")


def test_any_executor_gives_the_same_rows(tmp_path):
    specs = designs(tmp_path / "in", 5)
    local = batch.run(specs, tmp_path / "a", formats=["json"])
    with ThreadPoolExecutor(2) as pool:
        threaded = batch.run(specs, tmp_path / "b", formats=["json"], executor=pool, chunk=2)
    assert [r.design for r in local] == [r.design for r in threaded] == [s.stem for s in specs]
    assert [r.isometry_max for r in local] == [r.isometry_max for r in threaded]
    for s in specs:
        assert (tmp_path / "a" / f"{s.stem}.report.json").read_bytes() == \
            (tmp_path / "b" / f"{s.stem}.report.json").read_bytes()


def test_dask_local_cluster_reports_are_byte_identical(tmp_path):
    pytest.importorskip("dask.distributed", reason="the dask extra is not installed")
    specs = designs(tmp_path / "in", 4)
    runner = CliRunner()
    assert runner.invoke(main, ["batch", *map(str, specs), "-o", str(tmp_path / "local"),
                                "--format", "json,fold", "-q"]).exit_code == 0
    result = runner.invoke(main, ["batch", *map(str, specs), "-o", str(tmp_path / "dask"),
                                  "--format", "json,fold", "-q", "--dask-local", "2"])
    assert result.exit_code == 0, result.output
    for s in specs:
        for ext in ("report.json", "fold"):
            assert (tmp_path / "local" / f"{s.stem}.{ext}").read_bytes() == \
                (tmp_path / "dask" / f"{s.stem}.{ext}").read_bytes()
    bad = runner.invoke(main, ["batch", str(specs[0]), "-o", str(tmp_path / "x"),
                               "--scheduler", "tcp://127.0.0.1:1", "--dask-local", "1"])
    assert bad.exit_code == 2


def test_sweep_names_grid_and_batch_axis_equals_one_at_a_time(tmp_path):
    spec = designs(tmp_path / "in", 1)[0]
    runner = CliRunner()
    args = ["sweep", str(spec), "--set", "crease[0].alpha_deg[1]=30:34:1",
            "--set", "crease[0].tau[2]=-0.001,0,0.001", "-q"]
    fast = runner.invoke(main, args + ["-o", str(tmp_path / "fast")])
    slow = runner.invoke(main, args + ["-o", str(tmp_path / "slow"), "--one-at-a-time"])
    assert fast.exit_code == 0 and slow.exit_code == 0, fast.output + slow.output
    a = json.loads((tmp_path / "fast" / "sweep.json").read_text())
    b = json.loads((tmp_path / "slow" / "sweep.json").read_text())
    assert len(a) == len(b) == 5 * 3
    assert a[0]["design"].startswith("d000__") and "=30" in a[0]["design"] and "=-0.001" in a[0]["design"]
    assert [r["design"] for r in a] == [r["design"] for r in b]
    assert len({r["design"] for r in a}) == 15
    for x, y in zip(a, b):
        assert x["crease[0].alpha_deg[1]"] == y["crease[0].alpha_deg[1]"]
        assert x["isometry_max"] == pytest.approx(y["isometry_max"], rel=1e-9, abs=1e-11)  # mm
        assert x["flatness_max"] == pytest.approx(y["flatness_max"], rel=1e-9, abs=1e-11)
    assert ET.parse(tmp_path / "fast" / "sweep.svg").getroot().tag.endswith("svg")
    assert batch.parse_set("x.y=1:2:0.25")[1] == [1.0, 1.25, 1.5, 1.75, 2.0]
    # a path the spec lacks names the spec file; a bad value names the option
    bad = runner.invoke(main, ["sweep", str(spec), "--set", "crease[0].nope[1]=1:2:1", "-o", str(tmp_path / "z")])
    assert bad.exit_code == 2
    assert f"{spec.name}: crease[0].nope[1]: no such field in the spec (--set crease[0].nope[1])" in bad.output
    bad = runner.invoke(main, ["sweep", str(spec), "--set", "crease[0].alpha_deg[1]=1:2:-1", "-o", str(tmp_path / "z")])
    assert bad.exit_code == 2 and "--set: crease[0].alpha_deg[1]: expected start:stop:step" in bad.output
    assert "<spec>" not in bad.output


def test_sweep_over_a_non_control_field_builds_each_design(tmp_path):
    spec = designs(tmp_path / "in", 1)[0]
    result = CliRunner().invoke(main, ["sweep", str(spec), "--set", "crease[0].length=240,260",
                                       "-o", str(tmp_path / "o"), "--format", "json", "-q"])
    assert result.exit_code == 0, result.output
    rows = json.loads((tmp_path / "o" / "sweep.json").read_text())
    assert [r["crease[0].length"] for r in rows] == [240.0, 260.0]
    assert (tmp_path / "o" / f"{rows[0]['design']}.report.json").exists()


def test_check_junit_is_parsed_back(tmp_path):
    specs = designs(tmp_path / "in", 2, bad=True, failing=True)
    junit = tmp_path / "report.xml"
    result = CliRunner().invoke(main, ["check", *map(str, specs), "--junit", str(junit)])
    assert result.exit_code == 2
    suite = ET.parse(junit).getroot()
    assert suite.tag == "testsuite" and suite.get("tests") == "4"
    assert suite.get("failures") == "1" and suite.get("errors") == "1"
    cases = {c.get("name"): c for c in suite.iter("testcase")}
    assert set(cases) == {"d000", "d001", "invalid", "failing"}
    failure = cases["failing"].find("failure")
    assert "flatness" in failure.get("message") and "5.7" in failure.text
    assert cases["invalid"].find("error") is not None
    assert cases["d000"].find("failure") is None and cases["d000"].find("error") is None
