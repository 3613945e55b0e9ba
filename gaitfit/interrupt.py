"""Ctrl-C that always ends the program: 130, no partial outputs, no child process left.

Python runs its SIGINT handler (KeyboardInterrupt) only between bytecodes of the main thread:
a main thread inside a long C call (XLA compiling the solver, importing jax, waiting on a
cluster) does not see Ctrl-C for a minute or more. `watch_interrupts` points Python's signal
wakeup fd at a pipe: the interpreter's C-level handler writes to it at once, whatever the main
thread is doing. A watcher thread reading it gives the main thread GRACE_S to unwind normally
(KeyboardInterrupt: atomic writers remove their temp files, commands close their workers);
past that it removes the temp files still registered here (gaitfit.atomic registers each),
terminates this process's children and ends the process with 130.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import signal
import sys
import threading
from pathlib import Path

GRACE_S = 5.0
EXIT_INTERRUPTED = 130
_in_flight: set[Path] = set()          # temp files and folders being written (gaitfit.atomic)


def register(path: Path) -> None:
    _in_flight.add(Path(path))


def unregister(path: Path) -> None:
    _in_flight.discard(Path(path))


def _remove_in_flight() -> None:
    for p in list(_in_flight):
        with contextlib.suppress(OSError):
            shutil.rmtree(p) if p.is_dir() and not p.is_symlink() else p.unlink()


def _children() -> list[int]:
    """This process's children (Linux /proc; [] elsewhere)."""
    me, out = str(os.getpid()), []
    for d in Path("/proc").glob("[0-9]*"):
        with contextlib.suppress(OSError, IndexError):
            if d.joinpath("stat").read_text().rsplit(")", 1)[1].split()[1] == me:
                out.append(int(d.name))
    return out


def _force_exit(command: str) -> None:
    _remove_in_flight()
    for pid in _children():
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGTERM)
    with contextlib.suppress(Exception):
        print(f"gaitfit {command}: interrupted", file=sys.stderr, flush=True)
    os._exit(EXIT_INTERRUPTED)


def watch_interrupts(command: str) -> None:
    """Start the watcher (main thread only; once per process). Ctrl-C still raises KeyboardInterrupt
    in the main thread as usual; the watcher only acts when that does not end the process in GRACE_S."""
    if threading.current_thread() is not threading.main_thread():
        return
    r, w = os.pipe()
    os.set_blocking(w, False)
    try:
        signal.set_wakeup_fd(w, warn_on_full_buffer=False)
    except (ValueError, OSError):
        return

    def watch():
        while True:
            data = os.read(r, 64)
            if not data:
                return
            if signal.SIGINT in data:
                threading.Timer(GRACE_S, _force_exit, args=(command,)).start()
                return

    threading.Thread(target=watch, name="gaitfit-interrupt-watch", daemon=True).start()
