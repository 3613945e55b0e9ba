"""Pruning of the executable cache: least recently used entries first, past the cap, never one being
written, used lately, rewritten since it was measured, or while another process prunes."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitfit import _aot_prune
from gaitfit.compile_cache import DEFAULT_MAX_MB, MAX_MB_ENV_VAR, max_cache_bytes
from gaitfit.errors import InputError

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
OLD_S = 2 * 3600.0


def _entries(folder, n, size=100, age_s=OLD_S):
    """n entries of `size` bytes, e{i} used age_s - i seconds ago (e0 the longest ago)."""
    folder.mkdir(parents=True, exist_ok=True)
    now = time.time()
    paths = []
    for i in range(n):
        p = folder / f"solve-e{i}.bin"
        p.write_bytes(b"x" * size)
        os.utime(p, (now - age_s + i, now - age_s + i))
        paths.append(p)
    return paths


def _names(folder):
    return sorted(p.name for p in folder.iterdir())


def test_the_cap_is_one_stated_number_with_an_override():
    assert max_cache_bytes({}) == DEFAULT_MAX_MB * 10**6
    assert max_cache_bytes({MAX_MB_ENV_VAR: "2.5"}) == 2_500_000
    assert max_cache_bytes({MAX_MB_ENV_VAR: "0"}) is None                 # no cap
    for bad in ("-1", "lots", "inf", "nan"):
        with pytest.raises(InputError, match=MAX_MB_ENV_VAR):
            max_cache_bytes({MAX_MB_ENV_VAR: bad})


def test_least_recently_used_go_first_and_the_rest_stay(tmp_path):
    folder = tmp_path / "executables"
    paths = _entries(folder, 6)
    recent = folder / "solve-recent.bin"                                    # used just now
    recent.write_bytes(b"x" * 100)
    partial = folder / ".solve-new.bin.gaitfit-partial-999999.bin"          # another process writing an entry
    partial.write_bytes(b"y" * 10_000)
    (folder / "recent-0123.txt").write_text("solve-e0.bin\n")
    removed = _aot_prune.prune(folder, 350, keep={"solve-e1.bin"})
    # 700 bytes of entries: e0, e2, e3, e4 go (oldest first, e1 kept by name); 300 left
    assert sorted(p.name for p in removed) == ["solve-e0.bin", "solve-e2.bin", "solve-e3.bin", "solve-e4.bin"]
    assert _names(folder) == sorted([".prune.lock", partial.name, "recent-0123.txt", "solve-e1.bin", "solve-e5.bin",
                                     recent.name])
    assert _aot_prune.prune(folder, 350) == []                             # at the cap: nothing more
    assert paths[5].is_file() and partial.stat().st_size == 10_000


def test_entries_used_lately_are_kept_past_the_cap(tmp_path):
    folder = tmp_path / "executables"
    _entries(folder, 4, age_s=60.0)                                         # all used in the last minute
    assert _aot_prune.prune(folder, 10) == [] and len(list(folder.glob("*.bin"))) == 4
    later = time.time() + _aot_prune.MIN_IDLE_S + 60
    assert len(_aot_prune.prune(folder, 150, now=later)) == 3              # once idle, down to the cap


def test_another_pruner_or_a_rewritten_entry_is_left_alone(tmp_path, monkeypatch):
    folder = tmp_path / "executables"
    paths = _entries(folder, 3)
    with _aot_prune._exclusive(folder) as mine:                             # another pruner holds the lock
        assert mine and _aot_prune.prune(folder, 0) == []
    assert all(p.is_file() for p in paths)
    measured = _aot_prune.entries(folder)
    paths[0].with_name("tmp").write_bytes(b"z" * 100)                      # rewritten (atomically) since measured
    os.replace(paths[0].with_name("tmp"), paths[0])
    os.utime(paths[0], (time.time() - OLD_S, time.time() - OLD_S))
    monkeypatch.setattr(_aot_prune, "entries", lambda f: measured)
    assert [p.name for p in _aot_prune.prune(folder, 0)] == ["solve-e1.bin", "solve-e2.bin"]
    assert paths[0].read_bytes() == b"z" * 100


def _probe(cache, n, max_mb=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if max_mb is not None:
        env[MAX_MB_ENV_VAR] = repr(max_mb)
    out = subprocess.run([sys.executable, str(HERE / "aot_probe.py"), str(cache), str(n), "0.5", "2", "a"],
                         env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_a_new_entry_past_the_cap_drops_the_oldest_and_a_hit_counts_as_use(tmp_path):
    folder = tmp_path / "c" / "executables"
    assert _probe(tmp_path / "c", 5)["stats"]["misses"] == 1
    (a,) = folder.glob("solve-*.bin")
    old = time.time() - OLD_S
    os.utime(a, (old, old))
    assert _probe(tmp_path / "c", 5)["stats"]["hits"] == 1 and a.stat().st_mtime > old + 3000   # touched by the hit
    os.utime(a, (old, old))
    cap_mb = 1.5 * a.stat().st_size / 1e6                                   # room for one entry, not two
    second = _probe(tmp_path / "c", 6, max_mb=cap_mb)                        # another signature: a new entry
    assert second["stats"]["misses"] == 1 and second["stats"]["pruned"] == 1
    (b,) = folder.glob("solve-*.bin")
    assert b != a and not a.exists()
    again = _probe(tmp_path / "c", 6, max_mb=cap_mb)
    assert again["stats"]["hits"] == 1 and again["stats"]["pruned"] == 0 and again["x"] == second["x"]


def test_an_entry_that_cannot_be_removed_is_skipped_not_raised(tmp_path, monkeypatch):
    """A shared cache may hold another user's entry: removing it fails, and pruning goes on to the next
    (an entry left is not counted as freed), without the error reaching the user's call."""
    folder = tmp_path / "executables"
    paths = _entries(folder, 4)
    real_unlink = Path.unlink

    def unlink(self, *a, **k):
        if self.name == paths[0].name:
            raise PermissionError(13, "Permission denied", str(self))
        return real_unlink(self, *a, **k)

    monkeypatch.setattr(Path, "unlink", unlink)
    removed = _aot_prune.prune(folder, max_bytes=250)
    assert [p.name for p in removed] == [paths[1].name, paths[2].name]     # e0 stays, so two more go
    assert _names(folder) == [".prune.lock", paths[0].name, paths[3].name]
