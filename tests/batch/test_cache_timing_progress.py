"""The compile-cache folder rules, a second process reading the cache, the compile timer, the progress line."""
from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from gaitfit.batch.internal import Progress, format_eta
from gaitfit.batch import xla_environment
from gaitfit.compile_cache import cache_dir
from gaitfit.timing import union_s

ROOT = Path(__file__).resolve().parents[2]


def test_cache_folder_rules(tmp_path):
    assert cache_dir({"XDG_CACHE_HOME": "/x/c"}) == Path("/x/c/gaitfit/jax")
    assert cache_dir({"GAITFIT_COMPILE_CACHE": str(tmp_path), "XDG_CACHE_HOME": "/x"}) == tmp_path
    for off in ("off", "0", "", "False"):
        assert cache_dir({"GAITFIT_COMPILE_CACHE": off}) is None
    assert cache_dir({"HOME": "/h"}).parts[-2:] == ("gaitfit", "jax")


PROBE = """
import json, sys
from gaitfit.compile_cache import enable_compile_cache
enable_compile_cache(sys.argv[1])
import jax, jax.numpy as jnp
from gaitfit.timing import CompileTimer
with CompileTimer() as t:
    jax.jit(lambda x: jnp.sin(x) @ jnp.cos(x).T + 1.0)(jnp.ones((7, 7))).block_until_ready()
print(json.dumps(t.as_dict()))
"""


def test_second_process_reads_the_persistent_cache(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = lambda: json.loads(subprocess.run([sys.executable, "-c", PROBE, str(tmp_path / "c")], env=env, check=True,
                                            capture_output=True, text=True).stdout)
    first, second = run(), run()
    assert first["compile_cache_hits"] == 0 and second["compile_cache_hits"] >= 1
    assert any((tmp_path / "c").iterdir())
    assert 0 < second["compile_s"] <= second["total_s"]


def test_union_of_nested_spans():
    assert union_s([(0, 2), (1, 3), (5, 6), (5.5, 5.7)]) == pytest.approx(4.0)
    assert union_s([]) == 0.0


def test_xla_environment_holds_threads():
    env = xla_environment(1, {"XLA_FLAGS": "--xla_foo=1"})
    assert env["XLA_FLAGS"] == "--xla_foo=1 --xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
    assert env["OMP_NUM_THREADS"] == "1"
    assert "intra_op_parallelism_threads=2" in xla_environment(2, {})["XLA_FLAGS"]


def test_progress_line_counts_and_eta():
    out = io.StringIO()
    p = Progress(10, 4, stream=out, width=10)
    p.done, p.failed, p.running = 2, 1, 2
    p.t0 -= 30.0                                     # 3 finished in 30 s, 3 to go: ETA 30 s
    line = p.line()
    assert "7/10" in line and "done 2" in line and "failed 1" in line and "running 2" in line and "skipped 4" in line
    assert "ETA 00:30" in line and line.startswith("[#######---]")
    p.show(), p.show()
    assert out.getvalue().count("\n") == 1           # not a terminal: a line only when a count changes
    assert format_eta(3725) == "1:02:05" and format_eta(None) == "--:--"
