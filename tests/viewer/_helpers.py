"""Helpers of the viewer tests: steady pulse logs, a `gaitfit view` server in a subprocess,
a page and its metrics."""
from __future__ import annotations

import queue
import re
import socket
import subprocess
import sys
import threading

import numpy as np

from gaitfit.model.pulses import PulseLog

SPEED_MPS = 3.0
DELTA_S_M = 0.01
LOG_S = 3.0


def steady_log(duration_s: float = LOG_S, speed_mps: float = SPEED_MPS) -> PulseLog:
    """A belt at exactly speed_mps: one pulse every DELTA_S_M / speed_mps seconds."""
    n = int(round(duration_s * speed_mps / DELTA_S_M)) + 1
    return PulseLog(np.arange(n), np.arange(n) * DELTA_S_M / speed_mps, DELTA_S_M, {}, ())


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ViewProcess:
    """`gaitfit view ...` in a subprocess; .url once it has printed where to open it."""

    def __init__(self, *args, port: int = 0, timeout_s: float = 90.0):
        self.proc = subprocess.Popen([sys.executable, "-m", "gaitfit", "view", *map(str, args), "--port", str(port)],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.lines: queue.Queue = queue.Queue()
        self.stderr: list[str] = []
        threading.Thread(target=self._pump, args=(self.proc.stdout, True), daemon=True).start()
        threading.Thread(target=self._pump, args=(self.proc.stderr, False), daemon=True).start()
        try:
            line = self.lines.get(timeout=timeout_s)
        except queue.Empty:
            self.stop()
            raise RuntimeError(f"gaitfit view did not start: {''.join(self.stderr)}") from None
        m = re.search(r"http://\S+/", line or "")
        if not m:
            self.stop()
            raise RuntimeError(f"gaitfit view printed {line!r}; stderr: {''.join(self.stderr)}")
        self.url = m.group(0)

    def _pump(self, stream, out: bool) -> None:
        for line in stream:
            (self.lines.put if out else self.stderr.append)(line)
        if out:
            self.lines.put(None)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def open_page(browser, url: str, query: str = ""):
    page = browser.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url + (f"?{query}" if query else ""))
    page.errors = errors
    return page


def metrics(page) -> dict:
    return page.evaluate("window.gaitfit.metrics()")


def wait_for(page, js: str, timeout_s: float = 20.0):
    page.wait_for_function(js, timeout=timeout_s * 1000)
