"""The treadmill reader's process: a spawned interpreter that runs a reader entry point and
sends its messages back on a queue (shared by the HID and the Bluetooth FTMS readers)."""
from __future__ import annotations

import multiprocessing
import queue
import time


class ReaderProcess:
    """A treadmill reader in its own process (multiprocessing spawn context).
    target(spec, queue, stop_event) is the process entry point (the HID or the FTMS reader's)."""

    def __init__(self, spec, target):
        ctx = multiprocessing.get_context("spawn")
        self.queue, self.stop_event = ctx.Queue(), ctx.Event()
        self.process = ctx.Process(target=target, args=(spec, self.queue, self.stop_event),
                                   name="gaitfit-treadmill-reader", daemon=True)

    def start(self) -> "ReaderProcess":
        self.process.start()
        return self

    def get(self, timeout_s: float):
        """The next message, or None after timeout_s."""
        try:
            return self.queue.get(timeout=timeout_s)
        except queue.Empty:
            return None

    def stop(self, timeout_s: float = 3.0) -> list:
        """Ask the reader to stop; return the messages still queued (through its final 'end')."""
        self.stop_event.set()
        rest, deadline = [], time.perf_counter() + timeout_s
        while time.perf_counter() < deadline:
            msg = self.get(0.05)
            if msg is not None:
                rest.append(msg)
                if msg[0] in ("end", "fatal"):
                    break
            elif not self.process.is_alive():
                break
        self.process.join(timeout=1.0)
        if self.process.is_alive():
            self.process.terminate()
        return rest
