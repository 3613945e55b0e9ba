"""`gaitfit --help` answers without importing JAX: its wall time against a bare `python -c pass`
(the interpreter's own start) and against `python -c "import jax"`, in the same run.

    python bench/bench_cli_help.py [REPEATS]

Prints the median of REPEATS runs of each and the ratios. A loaded machine stretches all three.
"""
from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _median_s(argv, repeats: int) -> float:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(argv, env=env, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(repeats: int = 7) -> None:
    bare = _median_s([sys.executable, "-c", "pass"], repeats)
    help_s = _median_s([sys.executable, "-m", "gaitfit", "--help"], repeats)
    jax_s = _median_s([sys.executable, "-c", "import jax"], repeats)
    print(f"python -c pass        {1000 * bare:7.0f} ms")
    print(f"gaitfit --help        {1000 * help_s:7.0f} ms  ({1000 * (help_s - bare):.0f} ms over the interpreter's start)")
    print(f"python -c 'import jax' {1000 * jax_s:6.0f} ms  (--help takes {help_s / jax_s:.2f} of it)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
