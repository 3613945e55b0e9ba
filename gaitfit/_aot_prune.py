"""Pruning of the executable cache (gaitfit._aot): least recently used entries go first, past a size cap.

An entry's modification time is its last use: writing it sets it, and every hit touches it
(`touch`). After each new entry is written, `prune` removes the entries used longest ago
until the entries' total size is at most the cap (gaitfit.compile_cache.max_cache_bytes).
It is safe beside other processes using the same folder:

- one pruner at a time: an exclusive, non-blocking lock on `executables/.prune.lock` (a
  process that finds it taken skips its turn; the next write prunes again);
- only finished entries (`NAME-KEY.bin`) are candidates: an entry being written is a temp
  file (`.NAME-KEY.bin.gaitfit-partial-PID.bin`, gaitfit.atomic) and becomes the entry
  by an atomic rename, so a write in progress is never removed or seen half-done;
- an entry used in the last MIN_IDLE_S seconds is kept even past the cap (another process
  may be loading it, or has it in its list to read back), as are those `keep` names;
- an entry is removed only if it is still the file that was measured (same inode and
  modification time), so one that another process has just rewritten or used stays;
- a process that opened an entry before it was removed reads it to the end (POSIX), and
  one that looks for it after gets a miss and compiles: pruning costs compiles, never answers.
"""
from __future__ import annotations

import contextlib
import os
import time
from pathlib import Path

LOCK_NAME = ".prune.lock"
MIN_IDLE_S = 600.0


def touch(path: Path) -> None:
    """Mark an entry as used now (its modification time)."""
    with contextlib.suppress(OSError):
        os.utime(path)


def entries(folder: Path) -> list[tuple[Path, os.stat_result]]:
    """The finished entries of an executables folder, each with its stat (oldest use first)."""
    out = []
    with contextlib.suppress(OSError), os.scandir(folder) as it:
        for e in it:
            if e.name.endswith(".bin") and not e.name.startswith("."):
                with contextlib.suppress(OSError):
                    out.append((Path(e.path), e.stat(follow_symlinks=False)))
    return sorted(out, key=lambda x: x[1].st_mtime_ns)


@contextlib.contextmanager
def _exclusive(folder: Path):
    """Yield True holding the folder's prune lock, False where another process holds it."""
    try:
        import fcntl
    except ImportError:                   # no advisory locks here: prune without one
        yield True
        return
    try:
        fd = os.open(folder / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o600)
    except OSError:
        yield False
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        yield False
        return
    try:
        yield True
    finally:
        os.close(fd)                      # closing releases the lock


def _unchanged(path: Path, st: os.stat_result) -> bool:
    try:
        now = os.stat(path, follow_symlinks=False)
    except OSError:
        return False
    return (now.st_ino, now.st_mtime_ns, now.st_size) == (st.st_ino, st.st_mtime_ns, st.st_size)


def prune(folder: Path, max_bytes: int, *, keep=(), now: float | None = None) -> list[Path]:
    """Remove least recently used entries of `folder` (an executables folder) until their total is
    at most max_bytes, keeping `keep` (file names) and entries used in the last MIN_IDLE_S s;
    returns the removed paths (none where another process is pruning)."""
    now = time.time() if now is None else now
    with _exclusive(folder) as mine:
        if not mine:
            return []
        found = entries(folder)
        total = sum(st.st_size for _, st in found)
        removed = []
        for path, st in found:
            if total <= max_bytes:
                break
            if path.name in keep or now - st.st_mtime < MIN_IDLE_S or not _unchanged(path, st):
                continue
            try:
                path.unlink()
                removed.append(path)
            except FileNotFoundError:
                pass                  # another process removed it: freed all the same
            except OSError:
                continue              # not ours to remove (e.g. a shared folder's permissions): still there
            total -= st.st_size
        return removed
