"""Peak memory and time of `curvedfold check` (collisions included) against the samples.

    python benchmarks/check_memory.py                       # 500, 1000, 2000, 4000 samples
    python benchmarks/check_memory.py --samples 500 1000    # fewer
    python benchmarks/check_memory.py --example one-crease  # another bundled design

Each size runs `curvedfold check` in a fresh process (the bundled example with its
``samples`` replaced) and reads that process's own peak resident memory (wait4's
ru_maxrss), so one run cannot inflate the next. Prints a table and the fitted exponents
b of time ~ N^b and (peak - baseline) ~ N^b, the baseline being the peak of the same
command at the smallest N's process start (import cost), measured with ``--version``.
Targets (issue 15): a 1000-sample check under 500 MB peak and a few seconds; both
exponents no more than about 1.2 (N log N over this range).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from curvedfold.cli.example import bundled


def run(args: list[str]) -> tuple[float, float, int]:
    """Wall seconds, peak RSS in MB and exit code of ``curvedfold ARGS`` in a fresh process."""
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "curvedfold.cli", *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    seconds = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    proc.stderr.close()
    return seconds, usage.ru_maxrss / 1024.0, proc.returncode


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", type=int, nargs="+", default=[500, 1000, 2000, 4000])
    parser.add_argument("--example", default="one-crease-rulings")
    args = parser.parse_args()
    text = bundled()[args.example].decode()
    _, base_mb, _ = run(["--version"])
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.samples:
            path = Path(tmp) / f"{args.example}.toml"
            path.write_text(re.sub(r"^samples = \d+", f"samples = {n}", text, flags=re.M))
            seconds, peak, code = run(["check", str(path)])
            rows.append((n, seconds, peak, code))
            print(f"{args.example:>20}  samples {n:>5}  check {seconds:7.2f} s  peak {peak:8.1f} MB"
                  f"  exit {code}", flush=True)
    if len(rows) >= 2:
        n = np.log([r[0] for r in rows])
        t = np.log([r[1] for r in rows])
        m = np.log([max(r[2] - base_mb, 1.0) for r in rows])
        print(f"process start (imports only): {base_mb:.1f} MB")
        print(f"fitted exponents: time ~ N^{np.polyfit(n, t, 1)[0]:.2f},"
              f" peak above start ~ N^{np.polyfit(n, m, 1)[0]:.2f}")


if __name__ == "__main__":
    main()
