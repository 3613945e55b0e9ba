"""The executable cache (gaitfit._aot): a new process loads a compiled executable instead of
tracing, lowering and compiling; every change of the signature misses; a bad entry is
compiled afresh and replaced; off means off; `gaitfit fit` in a second process loads its
solver and gives the same answer."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import jax
import numpy as np
import pytest

from gaitfit import _aot
from gaitfit.compile_cache import enable_compile_cache

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
import aot_probe  # noqa: E402


def probe(cache, n=5, shift=0.5, scale=2, name="a") -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, str(HERE / "aot_probe.py"), str(cache), str(n), str(shift), str(scale), name],
                         env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def floats(hexes) -> np.ndarray:
    return np.array([float.fromhex(h) for h in hexes])


@pytest.fixture
def cache_on(tmp_path):
    """The executable cache on in a fresh folder for this process; the earlier state afterwards."""
    was = _aot.folder()
    _aot.set_folder(tmp_path / "c")
    yield tmp_path / "c"
    _aot.set_folder(was)


def test_second_process_loads_without_tracing(tmp_path):
    first, second = probe(tmp_path / "c"), probe(tmp_path / "c")
    assert first["stats"]["misses"] == 1 and first["stats"]["hits"] == 0 and first["lower_s"] > 0
    assert len(list((tmp_path / "c" / "executables").glob("solve-*.bin"))) == 1
    assert second["stats"]["hits"] == 1 and second["stats"]["misses"] == 0 and second["executable_hits"] == 1
    assert second["stats"]["prefetched"] == 1                           # read back beside the set-up (recent-*.txt)
    assert second["trace_s"] == 0.0 and second["lower_s"] == 0.0         # nothing traced or lowered
    assert second["x"] == first["x"]                                      # the same executable: bit for bit
    np.testing.assert_allclose(floats(second["x"]), floats(second["ref"]), rtol=1e-12, atol=0)
    assert second["successful"] and second["label"] == "a"                # the output's static parts come back


def test_every_change_of_signature_misses(cache_on):
    system, b = aot_probe.inputs(5, 0.5, "a")
    before = dict(_aot.stats)
    calls = [((system, b), 2), ((system, b), 2),                          # the second: the same key, from memory
             (aot_probe.inputs(6, 0.5, "a"), 2),                          # a shape
             (aot_probe.inputs(5, 0.7, "a"), 2),                          # a static field's value
             (aot_probe.inputs(5, 0.5, "b"), 2),                          # another static field
             ((system, b), 3),                                            # a static keyword
             (aot_probe.inputs(5, 0.5, "a", np.float32), 2)]              # a dtype
    for (s, v), scale in calls:
        out = aot_probe.solve(s, v, scale=scale)
        ref = aot_probe.plain(s, v, scale)
        np.testing.assert_allclose(np.asarray(out.x), np.asarray(ref.x), rtol=1e-5 if v.dtype == np.float32 else 1e-12)
        assert out.label == s.name
    assert _aot.stats["misses"] - before["misses"] == 6 and _aot.stats["hits"] == before["hits"]
    assert len(list((cache_on / "executables").glob("solve-*.bin"))) == 6


class Opaque:
    """A static value whose only text is its memory address."""


def test_a_static_value_without_stable_text_runs_uncached(cache_on):
    system, b = aot_probe.inputs(4, 0.5, "a")
    before = _aot.stats["uncacheable"]
    out = aot_probe.solve(aot_probe.System(system.a, 0.5, Opaque()), b, scale=1)
    assert _aot.stats["uncacheable"] == before + 1 and not (cache_on / "executables").exists()
    np.testing.assert_allclose(np.asarray(out.x), np.asarray(aot_probe.plain(system, b, 1).x), rtol=1e-12)
    with pytest.raises(_aot.Uncacheable):
        _aot.stable_text(lambda x: x)
    assert _aot.stable_text(("leg", 3, 0.5, None)) == _aot.stable_text(("leg", 3, 0.5, None))
    assert _aot.stable_text(1) != _aot.stable_text(1.0) != _aot.stable_text("1")


def test_a_host_callback_is_not_stored(cache_on):
    """A host callback's address is baked into the executable: another process must not load it."""
    before, seen = _aot.stats["store_failures"], len(aot_probe.SEEN)
    out = aot_probe.noisy(jax.device_put(np.arange(3.0)))
    jax.effects_barrier()
    assert np.array_equal(np.asarray(out), [0.0, 2.0, 4.0]) and len(aot_probe.SEEN) == seen + 1
    assert _aot.stats["store_failures"] == before + 1 and not list((cache_on / "executables").glob("noisy-*"))


def test_closures_are_not_cached(cache_on):
    scale = 3.0

    @_aot.cached_jit
    def scaled(x):
        return x * scale

    before = dict(_aot.stats)
    assert np.array_equal(np.asarray(scaled(jax.device_put(np.ones(2)))), [3.0, 3.0])
    assert _aot.stats == before and not (cache_on / "executables").exists()


def test_static_values_by_content():
    import dataclasses

    @dataclasses.dataclass(frozen=True)
    class Settings:
        rate_hz: float
        table: np.ndarray

    a, b = Settings(25.0, np.arange(3.0)), Settings(25.0, np.arange(3.0) + 1)
    assert _aot.stable_text(a) != _aot.stable_text(b)                  # an array in a static field: its values
    assert _aot.stable_text(a) == _aot.stable_text(Settings(25.0, np.arange(3.0)))
    with pytest.raises(_aot.Uncacheable):
        _aot.stable_text(Opaque())


def test_a_bad_entry_is_compiled_afresh_and_replaced(tmp_path):
    import pickle
    first = probe(tmp_path / "c")
    (entry,) = (tmp_path / "c" / "executables").glob("solve-*.bin")
    good = entry.read_bytes()
    data = pickle.loads(good)
    for bad in (b"not an executable" * 10, good[: len(good) // 2],
                pickle.dumps({**data, "key": data["key"] + "\nsomething else"})):   # garbage, truncated, another key
        entry.write_bytes(bad)
        again = probe(tmp_path / "c")
        assert again["stats"]["load_failures"] == 1 and again["stats"]["misses"] == 1 and again["x"] == first["x"]
        assert entry.read_bytes() != bad                                   # replaced by a good one
    third = probe(tmp_path / "c")
    assert third["stats"]["hits"] == 1 and third["stats"]["load_failures"] == 0 and third["x"] == first["x"]


def test_off_means_off(tmp_path, monkeypatch):
    out = probe("off")
    assert out["stats"] == {k: 0 for k in out["stats"]} and out["executable_hits"] == 0
    np.testing.assert_allclose(floats(out["x"]), floats(out["ref"]), rtol=1e-12)
    was = _aot.folder()
    try:
        monkeypatch.setenv("GAITFIT_COMPILE_CACHE", "off")
        assert enable_compile_cache() is None and _aot.folder() is None
        assert enable_compile_cache(tmp_path / "c", enabled=False) is None and _aot.folder() is None
        assert not (tmp_path / "c").exists()
    finally:
        _aot.set_folder(was)
        jax.config.update("jax_enable_compilation_cache", True)


def test_key_covers_the_environment_and_the_source(tmp_path, monkeypatch):
    key = _aot.environment_key()
    for part in (f"jax={jax.__version__}", "jax_enable_x64=True", f"backend={jax.default_backend()}",
                 f"gaitfit_src={_aot.source_hash()}", "XLA_FLAGS="):
        assert part in key
    (tmp_path / "m.py").write_text("x = 1\n")
    monkeypatch.setattr(_aot, "_PACKAGE", tmp_path)
    h = _aot.source_hash()
    (tmp_path / "m.py").write_text("x = 2\n")
    assert _aot.source_hash() != h


@pytest.mark.slow
def test_fit_in_a_second_process_loads_its_solver(tmp_path, cohort):
    """`gaitfit fit --json` twice in new processes on one simulated runner (2 trials of 2.5 s): the
    second loads the solver, Jacobian and residuals (nothing of them traced) and answers the same."""
    from gaitfit.io.manifest import load_manifest
    row = load_manifest(cohort)[0]
    config = tmp_path / "fit.toml"
    config.write_text("[fit]\nouter_iterations = 1\nn_harmonics = 2\n")
    cmd = [sys.executable, "-m", "gaitfit", "fit", *sum((["--trial", t] for t in row.trials), []),
           "--config", str(config), "--out", str(tmp_path / "p.json"), "--json"]
    env = dict(os.environ, PYTHONPATH=str(ROOT), GAITFIT_COMPILE_CACHE=str(tmp_path / "c"))
    run = lambda: json.loads(subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT).stdout)
    first, second = run(), run()
    assert first["timings"]["executable_cache_hits"] == 0
    assert second["timings"]["executable_cache_hits"] >= 4
    assert second["timings"]["compile_s"] < first["timings"]["compile_s"] / 3
    strip = lambda r: {k: v for k, v in r.items() if k not in ("timings", "solve_s")}
    assert strip(second) == strip(first)


def test_a_call_that_takes_its_entry_before_the_prefetch_thread_still_returns(tmp_path, monkeypatch):
    """The thread reads the recent entries in order; a call for a later one pops it and waits. The
    thread must still finish that entry (it once looked the popped entry up again, died with a
    KeyError and left the call waiting forever: `gaitfit demo` hung in its first fit)."""
    import threading
    (tmp_path / "executables").mkdir()
    _aot._recent_path(tmp_path).write_text("first\nsecond\n", encoding="utf-8")
    gate = threading.Event()

    def slow_read(path):
        if path.name == "first":
            gate.wait(10)
        raise OSError(f"{path.name}: not an entry")

    monkeypatch.setattr(_aot, "read_entry", slow_read)
    monkeypatch.setattr(_aot, "_prepare_kernels", lambda: None)
    monkeypatch.setattr(_aot, "_prefetch", {})
    monkeypatch.setattr(_aot, "_prefetch_folder", None)
    _aot.start_prefetch(tmp_path)
    got = []
    caller = threading.Thread(target=lambda: got.append(_aot._prefetched(tmp_path / "executables" / "second")))
    caller.start()
    caller.join(0.2)                 # the call has popped "second" and waits; the thread is still on "first"
    gate.set()
    caller.join(10)
    assert not caller.is_alive() and got == [None]      # a failed read: the call compiles afresh
