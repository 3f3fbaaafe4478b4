"""The benchmark script: its library and baseline builds agree (everyday, in-process), and the
whole script runs (slow: a smoke run of every row). No timing is asserted here."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "run.py"


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(BENCH.parent))
    try:
        spec = importlib.util.spec_from_file_location("_bench_run", BENCH)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.path.remove(str(BENCH.parent))


def test_library_and_per_vertex_baseline_compute_the_same_figures(bench):
    lib, base = bench.full_build(100), bench.baseline(100)
    assert lib.isometry_max == pytest.approx(base["isometry_max"], rel=1e-3)
    assert lib.isometry_max > 0


def test_batch_and_looped_reports_agree(bench):
    alpha, samples = bench.batch_members(3, 40)
    batched = bench.batched_reports(alpha, samples)
    looped = bench.looped_reports(alpha, samples)
    assert [r.isometry_max for r in batched] == pytest.approx([r.isometry_max for r in looped], rel=1e-12)


@pytest.mark.slow
def test_benchmark_script_runs_and_agrees_with_its_baseline():
    out = subprocess.run([sys.executable, str(BENCH), "--quick"], capture_output=True, text=True,
                         timeout=1200)
    assert out.returncode == 0, out.stderr
    assert "speed-up" in out.stdout
    line = [l for l in out.stdout.splitlines() if l.startswith("figures at N=100")][0]
    iso = line.split("isometry ")[1].split(" mm")[0].split(" / ")
    assert abs(float(iso[0]) - float(iso[1])) <= 1e-3 * float(iso[0])
