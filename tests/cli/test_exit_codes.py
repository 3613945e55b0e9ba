"""Exit codes scripts can rely on: 0, 1, 2 and 130 only, under CPU load and with piped output.

The issue's case: 44 of 61 `fit` error exits printed their one-line error and then aborted with
"terminate called after throwing an instance of ''" (exit 134). The executable cache's prefetch
thread (gaitfit._aot.start_prefetch) was still inside XLA's deserialiser when the interpreter tore
down. What reproduces it: a cache folder whose recent-entries list names executables, and an
error raised right after the cache is enabled (a missing trial file), so the process exits while
the thread is loading. Two CPU-bound processes beside it stretch the window the way a loaded
machine does. The old code fails this test in most runs; gaitfit.cli now stops and joins the
thread before returning.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PROBE = Path(__file__).resolve().parent / "prefetch_probe.py"
# 50 runs (the count) take ~10 min on 2 cores: CI runs 10 (the old code aborted 10 of 10);
# GAITFIT_EXIT_CODE_RUNS=50 gives the measurement.
RUNS = int(os.environ.get("GAITFIT_EXIT_CODE_RUNS", "10"))
N_ENTRIES = 12


def _env(**extra):
    return {**os.environ, "PYTHONPATH": str(ROOT), **extra}


@pytest.fixture(scope="module")
def prefetching_cache(tmp_path_factory):
    """A cache folder with N_ENTRIES executables of an unrolled chain (prefetch_probe.py), all named in
    this environment's recent list: what a new process starts loading in the background. (With the old
    code, 12 entries of 8 steps made 10 of 10 such error exits abort with 134 on a loaded 2-core machine.)"""
    folder = tmp_path_factory.mktemp("cache")
    subprocess.run([sys.executable, str(PROBE), str(folder), str(N_ENTRIES), "8"], env=_env(), check=True,
                   capture_output=True)
    recent = list((folder / "executables").glob("recent-*.txt"))
    assert len(recent) == 1 and len(recent[0].read_text().split()) == N_ENTRIES
    return folder


@pytest.fixture
def cpu_load():
    """Two CPU-bound processes beside the test (stopped after it)."""
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    yield
    for p in procs:
        p.kill()
        p.wait()


@pytest.mark.slow
def test_fit_error_exits_2_every_time_under_load_with_piped_output(prefetching_cache, cpu_load, tmp_path):
    argv = [sys.executable, "-m", "gaitfit", "fit", "--trial", f"{tmp_path / 'missing.csv'},belt_speed=3",
            "--out", str(tmp_path / "p.json")]
    codes = []
    for _ in range(RUNS):
        r = subprocess.run(argv, env=_env(GAITFIT_COMPILE_CACHE=str(prefetching_cache)), stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, timeout=300)
        codes.append(r.returncode)
        assert "missing.csv" in r.stderr and "terminate called" not in r.stderr, r.stderr
    assert codes == [2] * RUNS, {c: codes.count(c) for c in set(codes)}
    assert not (tmp_path / "p.json").exists()


def test_stop_prefetch_joins_the_thread(prefetching_cache):
    """After stop_prefetch no prefetch thread is alive (the process may exit), and a call that then
    wants an entry the thread did not load reads it itself."""
    import threading

    from gaitfit import _aot
    was = _aot.folder()
    try:
        _aot._prefetch_folder = None
        _aot.set_folder(prefetching_cache)
        _aot.stop_prefetch()
        assert not any(t.name == "gaitfit-executable-prefetch" and t.is_alive() for t in threading.enumerate())
        assert all(job[0].is_set() for job in _aot._prefetch.values())     # no waiter can hang
    finally:
        _aot._prefetch.clear()
        _aot.set_folder(was)


@pytest.mark.parametrize("code, expected", [(0, 0), (1, 1), (2, 2), (130, 130), (3, 1), (134, 1), (-1, 1)])
def test_main_returns_only_the_documented_codes(code, expected, monkeypatch):
    from gaitfit import cli
    from gaitfit.commands import pulses
    monkeypatch.setattr(pulses, "run", lambda args: code)
    assert cli.main(["pulses", "x.csv"]) == expected


@pytest.mark.parametrize("exc, expected, needle", [
    (KeyboardInterrupt(), 130, "interrupted"), (PermissionError(13, "Permission denied", "x.csv"), 2, "x.csv"),
    (RuntimeError("boom"), 1, "internal error"), (UnicodeDecodeError("utf-8", b"\xe9", 0, 1, "invalid"), 2, "UTF-8"),
])
def test_every_outcome_maps_to_a_documented_code(exc, expected, needle, monkeypatch, capsys):
    from gaitfit import cli
    from gaitfit.commands import pulses

    def boom(args):
        raise exc
    monkeypatch.setattr(pulses, "run", boom)
    assert cli.main(["pulses", "x.csv"]) == expected
    assert needle in capsys.readouterr().err
