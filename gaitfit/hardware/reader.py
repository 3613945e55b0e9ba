"""The treadmill reader: reads reports, timestamps them on arrival, decodes pulses,
survives unplugging (close, back off, re-enumerate by vendor/product/serial, go on).

`run_reader` is the loop (testable in-process with a FakeBus and a VirtualClock);
`ReaderProcess` runs it in its own process, started with the spawn context, and hands
messages to the recording process through a queue. Messages (plain tuples):

    ("connected", t_s, identity_dict)     ("pulses", [(seq, t_s), ...])
    ("unplugged", t_start_s, why)         ("gap", t_start_s, t_end_s, reason)
    ("events", counts_dict)               ("end", why)          ("fatal", why)
    ("report", t_s, bytes)                only with ReaderSpec.forward_reports

seq counts every pulse the decoder saw since the first report (the first pulse is 0);
t_s are on the shared monotonic clock (time.perf_counter). "unplugged" is sent when a
read fails; its t_start_s, like the gap's, is the arrival of the last report decoded.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

from gaitfit.hardware.config import TreadmillConfig
from gaitfit.hardware.decoder import CounterDecoder
from gaitfit.hardware.process import ReaderProcess as _Process
from gaitfit.hardware.transport import find_device

READ_TIMEOUT_MS = 100
BACKOFF_INITIAL_S = 0.05
BACKOFF_MAX_S = 0.5


@dataclass(frozen=True)
class ReaderSpec:
    """Everything the reader process needs (picklable, for spawn)."""

    config: TreadmillConfig
    serial_number: str | None = None
    replay_path: str | None = None
    read_timeout_ms: int = READ_TIMEOUT_MS
    backoff_initial_s: float = BACKOFF_INITIAL_S
    backoff_max_s: float = BACKOFF_MAX_S
    forward_reports: bool = False          # also send every raw report: ("report", t_s, bytes)


def _connect(bus, spec: ReaderSpec, serial_number: str | None = None):
    info = find_device(bus, spec.config, serial_number or spec.serial_number)
    if info is None:
        return None, None
    try:
        return bus.open(info), info
    except OSError:
        return None, info


def run_reader(bus, spec: ReaderSpec, emit, should_stop, *, clock=time.perf_counter, sleep=time.sleep) -> str:
    """Read until should_stop() or the end of a replay; returns why it stopped."""
    decoder = CounterDecoder(spec.config.report)
    max_len = max(64, spec.config.report.length)
    transport, info = _connect(bus, spec)
    if transport is None:
        why = (f"no HID device matches treadmill {spec.config.name!r} (vendor 0x{spec.config.vendor_id:04x}, "
               f"product 0x{spec.config.product_id:04x}, serial {spec.serial_number or spec.config.serial_number or 'any'})"
               if info is None else f"cannot open {info.label()} (permissions? see the udev rule in docs/treadmill.md)")
        emit(("fatal", why))
        return why
    emit(("connected", clock(), info.identity()))
    state = _LoopState(spec, info.serial_number or None)    # come back to this very device
    while not should_stop():
        if transport is None:
            transport = state.reconnect(bus, emit, clock, sleep)
            if transport is None:
                continue
            decoder.rebaseline()
        try:
            data = transport.read(max_len, spec.read_timeout_ms)
        except EOFError:
            transport.close()
            emit(("events", dict(decoder.counts)))
            emit(("end", "replay finished"))
            return "replay finished"
        except OSError as exc:
            transport.close()
            transport = state.unplugged(clock(), str(exc), emit)
            continue
        t_arrival = clock()
        if data:
            state.report(decoder, data, t_arrival, emit)
    if transport is not None:
        transport.close()
    emit(("events", dict(decoder.counts)))
    if state.gap_start is not None:
        emit(("gap", state.gap_start, clock(), "unplugged (recording stopped)"))
    emit(("end", "stopped"))
    return "stopped"


class _LoopState:
    """Sequence numbers, the open gap and the back-off of one reader loop.

    A gap runs from the last report decoded before an unplug to the first report after
    the reconnect (the new baseline): exactly the time in which pulses went uncounted.
    """

    def __init__(self, spec: ReaderSpec, serial_number: str | None):
        self.spec, self.serial, self.seq, self.delay = spec, serial_number, -1, spec.backoff_initial_s
        self.gap_start = self.last_report_t = None
        self.seen: dict = {}

    def unplugged(self, t: float, why: str, emit):
        if self.gap_start is None:
            self.gap_start = t if self.last_report_t is None else self.last_report_t
            emit(("unplugged", self.gap_start, why))
        return None

    def reconnect(self, bus, emit, clock, sleep):
        transport, info = _connect(bus, self.spec, self.serial)
        if transport is None:
            sleep(self.delay)
            self.delay = min(2 * self.delay, self.spec.backoff_max_s)
            return None
        self.delay = self.spec.backoff_initial_s
        emit(("connected", clock(), info.identity()))
        return transport

    def report(self, decoder, data: bytes, t_arrival: float, emit) -> None:
        dec = decoder.feed(data, t_arrival)
        if dec.kind == "garbage" or dec.kind == "suspect":
            pass
        else:
            self.last_report_t = t_arrival
        if dec.kind == "baseline" and self.gap_start is not None:
            emit(("gap", self.gap_start, t_arrival, "unplugged"))
            self.gap_start = None
        if self.spec.forward_reports:
            emit(("report", t_arrival, bytes(data)))
        if dec.pulses:
            self.seq += dec.pulses
            emit(("pulses", [(self.seq, dec.t_s)]))
        if dec.kind not in ("pulses", "repeat") and decoder.counts != self.seen:
            self.seen = dict(decoder.counts)
            emit(("events", self.seen))


def _reader_main(spec: ReaderSpec, queue, stop_event) -> None:
    """Entry point of the reader process (spawned: a fresh interpreter imports this module)."""
    import multiprocessing
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)      # Ctrl-C is the recorder's to handle
    parent = multiprocessing.parent_process()
    if spec.replay_path:
        from gaitfit.hardware.fake import FakeBus, load_report_script

        bus = FakeBus(load_report_script(spec.replay_path))
    else:
        from gaitfit.hardware.transport import HidBus

        bus = HidBus()
    checked = [time.perf_counter()]

    def should_stop() -> bool:
        if stop_event.is_set():
            return True
        now = time.perf_counter()
        if now - checked[0] > 0.2:
            checked[0] = now
            return parent is not None and not parent.is_alive()
        return False

    try:
        run_reader(bus, spec, queue.put, should_stop)
    except Exception as exc:                          # report, never hang the recorder
        queue.put(("fatal", f"reader failed: {type(exc).__name__}: {exc}"))


class ReaderProcess(_Process):
    """The HID reader in its own process; target: another entry point (the FTMS reader's)."""

    def __init__(self, spec, target=None):
        super().__init__(spec, target or _reader_main)


def open_reader(config, *, serial: str | None = None, replay_reports=None):
    """Start the treadmill reader process and wait for its first message: (reader, first).
    replay_reports: a fake transport's report script instead of a device (checked first).
    An FTMS config goes to the Bluetooth reader: serial is then its address and
    replay_reports a capture (the live consumer's display delay applied)."""
    from gaitfit.errors import InputError
    from gaitfit.hardware.ftms_config import is_ftms

    if is_ftms(config):
        from gaitfit.hardware.ftms_reader import open_ftms_reader

        return open_ftms_reader(config, address=serial, replay_capture=replay_reports)
    if replay_reports:
        from gaitfit.hardware.fake import load_report_script
        load_report_script(replay_reports)          # fail early on a bad file
    reader = ReaderProcess(ReaderSpec(config, serial_number=serial, replay_path=replay_reports)).start()
    first = reader.get(timeout_s=30.0)
    if first is None or first[0] != "connected":
        reader.stop()
        raise InputError(first[1] if first else "the treadmill reader did not start within 30 s")
    return reader, first
