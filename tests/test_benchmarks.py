"""The benchmark script runs (a smoke run; no timing is asserted here)."""

import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "run.py"


def test_benchmark_script_runs_and_agrees_with_its_baseline():
    out = subprocess.run([sys.executable, str(BENCH), "--quick"], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    assert "speed-up" in out.stdout
    line = [l for l in out.stdout.splitlines() if l.startswith("figures at N=100")][0]
    iso = line.split("isometry ")[1].split(" mm")[0].split(" / ")
    assert abs(float(iso[0]) - float(iso[1])) <= 1e-3 * float(iso[0])
