"""The FTMS treadmill reader: Bluetooth notifications -> the HID reader's messages.

Connects (by address, or to the strongest treadmill advertising 0x1826), reads the
Supported Speed Range (0x2AD4) when it can, subscribes to Treadmill Data (0x2ACD),
decodes and reassembles each record, places pulses by integrating the speed
(gaitfit.hardware.ftms_pulses) and sends the messages gaitfit.hardware.reader documents
("connected", "pulses", "unplugged", "gap", "events", "end", "fatal"), plus

    ("notification", t_s, speed_mps, distance_m | None, last_seq)   one per whole record

so `record`, `live` and `view` consume it unchanged. A dropped link keeps every pulse
already sent (they were placed up to the last notification), backs off and reconnects to
the same address; the time in between becomes a gap. `time_shift_s` (the config's
display_delay_s, for live consumers) is added to every time sent except "connected":
the avatar then runs that far behind the belt and a notification period's pulses are all
known before they are shown. Malformed packets are dropped, counted and the last error
kept (named) in the "events" counts; a device without 0x2ACD is refused as "not a treadmill".
"""
from __future__ import annotations

import multiprocessing
import signal
import time
from datetime import datetime, timezone
from dataclasses import dataclass

from gaitfit.errors import InputError
from gaitfit.hardware.ble import BleakBus, short_uuid
from gaitfit.hardware.ftms_capture import CaptureBus, CaptureWriter, load_capture
from gaitfit.hardware.ftms_config import FtmsConfig, is_ftms
from gaitfit.hardware.ftms_decode import (
    FTMS_SERVICE_UUID,
    SPEED_RANGE_UUID,
    TREADMILL_DATA_UUID,
    TreadmillDataAssembler,
    decode_speed_range,
)
from gaitfit.hardware.ftms_pulses import PulsePlacer
from gaitfit.hardware.process import ReaderProcess

POLL_S = 0.1
BACKOFF_INITIAL_S = 0.05
BACKOFF_MAX_S = 0.5
REPLAY_BACKOFF_S = 0.02    # a replay retries at once: the capture says when the device came back


@dataclass(frozen=True)
class FtmsReaderSpec:
    """Everything the FTMS reader process needs (picklable, for spawn)."""

    config: FtmsConfig
    address: str | None = None
    replay_path: str | None = None
    capture_path: str | None = None       # also write every notification here (CSV), times from the reader's start
    t0_s: float = 0.0                     # the recording's t0 (the capture header keeps both, to line them up)
    time_shift_s: float = 0.0
    backoff_initial_s: float = BACKOFF_INITIAL_S
    backoff_max_s: float = BACKOFF_MAX_S


def _find(bus, spec: FtmsReaderSpec):
    cfg = spec.config
    address = spec.address or cfg.address
    for info in bus.scan(FTMS_SERVICE_UUID, cfg.scan_timeout_s):
        if (address is None or info.address.lower() == address.lower()) and info.name.startswith(cfg.name_prefix):
            return info
    return None


def _open(bus, spec: FtmsReaderSpec, info):
    """A subscribed link and the device identity; InputError if it is not a treadmill."""
    link = bus.connect(info, spec.config.connect_timeout_s)
    chars = link.characteristics()
    if TREADMILL_DATA_UUID not in chars:
        link.disconnect()
        offered = sorted(short_uuid(u) for u in chars)
        raise InputError(f"{info.label()} is not a treadmill: it has no Treadmill Data characteristic 0x2acd "
                         f"(it offers {offered}; an FTMS bike or rower sends 0x2ad2 / 0x2ad1 instead)")
    identity = {**info.identity(), "transport": "ftms"}
    if SPEED_RANGE_UUID in chars:
        try:
            identity["speed_range"] = decode_speed_range(link.read(SPEED_RANGE_UUID)).identity()
        except (ConnectionError, InputError) as exc:
            identity["speed_range"] = f"unreadable: {exc}"
    link.subscribe(TREADMILL_DATA_UUID)
    return link, identity


class _State:
    def __init__(self, spec: FtmsReaderSpec, emit, clock):
        cfg = spec.config
        self.spec, self.emit, self.clock, self.shift = spec, emit, clock, spec.time_shift_s
        self.assembler = TreadmillDataAssembler()
        self.placer = PulsePlacer(cfg.delta_s_m, cfg.distance_tolerance_m, cfg.distance_jump_m)
        self.counts = {"malformed": 0, "other_characteristics": 0}
        self.last_error = None
        self.last_t = self.gap_start = self.last_distance = None
        self.capture = None

    def events(self) -> dict:
        out = {**self.counts, **self.assembler.counts, **self.placer.counts}
        if self.last_error:
            out["last_error"] = self.last_error
        if self.placer.last_event:
            out["last_distance_event"] = self.placer.last_event
        return out

    def notification(self, t: float, uuid: str, payload: bytes) -> None:
        if self.capture is not None:
            self.capture.row(t, uuid, payload)
        if uuid != TREADMILL_DATA_UUID:
            self.counts["other_characteristics"] += 1
            return
        try:
            record = self.assembler.feed(payload)
        except InputError as exc:
            self.counts["malformed"] += 1
            self.last_error = f"t = {t - self.spec.t0_s:.3f} s: {exc}"
            self.emit(("events", self.events()))
            return
        if record is not None:
            self.record(t, record)

    def record(self, t: float, record) -> None:
        backwards = self.placer.counts["distance_backwards"] + self.placer.counts["distance_jumps"]
        if self.gap_start is not None:
            self.emit(("gap", self.gap_start + self.shift, t + self.shift, self._gap_reason(record)))
            self.gap_start = None
        pulses = self.placer.feed(t, record.speed_mps, record.total_distance_m)
        self.last_t, self.last_distance = t, record.total_distance_m
        if pulses:
            self.emit(("pulses", [(s, ts + self.shift) for s, ts in pulses]))
        self.emit(("notification", t + self.shift, record.speed_mps, record.total_distance_m, self.placer.pulses - 1))
        if backwards != self.placer.counts["distance_backwards"] + self.placer.counts["distance_jumps"]:
            self.emit(("events", self.events()))

    def _gap_reason(self, record) -> str:
        if self.last_distance is None or record.total_distance_m is None:
            return "disconnected"
        return f"disconnected (odometer advanced {record.total_distance_m - self.last_distance:g} m)"

    def dropped(self, why: str) -> None:
        if self.gap_start is None:
            self.gap_start = self.last_t if self.last_t is not None else self.clock()
            self.emit(("unplugged", self.gap_start + self.shift, why))
            if self.capture is not None:
                self.capture.row(self.clock(), "disconnected")
        self.assembler.reset()
        self.placer.rebaseline()


def _connect(bus, spec, info=None):
    info = info or _find(bus, spec)
    if info is None:
        cfg = spec.config
        want = spec.address or cfg.address
        raise ConnectionError(f"no FTMS treadmill {'at ' + want if want else 'advertising service 0x1826'}"
                              f"{' named ' + repr(cfg.name_prefix) + '...' if cfg.name_prefix else ''} "
                              f"found in {cfg.scan_timeout_s:g} s (is it on, awake and not connected to another app?)")
    link, identity = _open(bus, spec, info)
    return link, info, identity


def run_ftms_reader(bus, spec: FtmsReaderSpec, emit, should_stop, *, clock=time.perf_counter, sleep=time.sleep) -> str:
    """Read until should_stop() or the end of a replay; returns why it stopped."""
    state = _State(spec, emit, clock)
    start_s = clock()
    try:
        link, info, identity = _connect(bus, spec)
    except (ConnectionError, InputError) as exc:
        emit(("fatal", str(exc)))
        return str(exc)
    if spec.capture_path:
        state.capture = CaptureWriter(spec.capture_path, info, start_s, link.characteristics(),
                                      recording_t0_s=spec.t0_s)
        if isinstance(identity.get("speed_range"), dict):
            r = identity["speed_range"]
            state.capture.row(clock(), SPEED_RANGE_UUID, b"".join(
                round(r[k] * 100).to_bytes(2, "little") for k in ("min_kmh", "max_kmh", "increment_kmh")))
    emit(("connected", clock(), identity))
    try:
        return _loop(bus, spec, state, link, info, should_stop, sleep)
    finally:
        if state.capture is not None:
            state.capture.close()


def _loop(bus, spec, state, link, info, should_stop, sleep) -> str:
    delay, emit, why = spec.backoff_initial_s, state.emit, "stopped"
    while not should_stop():
        if link is None:
            try:
                link, _, _ = _connect(bus, spec, info)
                delay = spec.backoff_initial_s
                if state.capture is not None:
                    state.capture.row(state.clock(), "connected")
            except ConnectionError:
                sleep(delay)
                delay = min(2 * delay, spec.backoff_max_s)
                continue
        try:
            item = link.next_notification(POLL_S)
        except EOFError:
            why = "replay finished"
            break
        except ConnectionError as exc:
            link.disconnect()
            link = None
            state.dropped(str(exc))
            continue
        if item is not None:
            state.notification(*item)
    if link is not None:
        link.disconnect()
    emit(("events", state.events()))
    if state.gap_start is not None:
        emit(("gap", state.gap_start + state.shift, state.clock() + state.shift, "disconnected (recording stopped)"))
    emit(("end", why))
    return why


def _ftms_main(spec: FtmsReaderSpec, queue, stop_event) -> None:
    """Entry point of the FTMS reader process (spawned)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = multiprocessing.parent_process()
    try:
        if spec.replay_path:
            bus = CaptureBus(load_capture(spec.replay_path))
        else:
            bus = BleakBus()

        def should_stop() -> bool:
            return stop_event.is_set() or (parent is not None and not parent.is_alive())

        run_ftms_reader(bus, spec, queue.put, should_stop)
    except InputError as exc:
        queue.put(("fatal", str(exc)))
    except Exception as exc:                          # report, never hang the recorder
        queue.put(("fatal", f"FTMS reader failed: {type(exc).__name__}: {exc}"))


def open_ftms_reader(config: FtmsConfig, *, address=None, replay_capture=None, capture=None, t0_s=0.0,
                     live: bool = True):
    """Start the FTMS reader process and wait for its first message: (reader, first).
    live: shift times by the config's display_delay_s (for the avatar; a recording keeps true times)."""
    if replay_capture:
        load_capture(replay_capture)                  # fail early on a bad file
    backoff = {"backoff_initial_s": REPLAY_BACKOFF_S, "backoff_max_s": REPLAY_BACKOFF_S} if replay_capture else {}
    spec = FtmsReaderSpec(config, address=address, replay_path=replay_capture, capture_path=capture, t0_s=t0_s,
                          time_shift_s=config.display_delay_s if live else 0.0, **backoff)
    reader = ReaderProcess(spec, target=_ftms_main).start()
    first = reader.get(timeout_s=config.scan_timeout_s + config.connect_timeout_s + 30.0)
    if first is None or first[0] != "connected":
        reader.stop()
        raise InputError(first[1] if first else "the FTMS reader did not start in time")
    return reader, first


def ftms_meta(config: FtmsConfig, identity: dict, t0_s: float, notifications: str | None) -> dict:
    """The pulse log header of an FTMS recording."""
    return {"device": identity, "treadmill": config.name, "clock": "monotonic",
            "clock_source": "time.perf_counter; pulses placed by integrating FTMS speed between notifications "
                            "(timestamped on arrival), reconciled with the odometer",
            "start_wall_time": datetime.now(timezone.utc).isoformat(timespec="milliseconds"),
            "t0_monotonic_s": t0_s, "debounce_s": config.debounce_s, "infer_dropouts": config.infer_dropouts,
            "pulse_source": "ftms", "notifications": notifications}


def reader_source(config, args) -> tuple[str | None, str | None]:
    """(serial or address, replay file) for open_reader from a command's options, which must fit
    the treadmill's kind: --address/--replay-capture for FTMS, --serial/--replay-reports for HID."""
    keys = ("serial", "replay_reports", "save_reports", "address", "replay_capture", "capture")
    given = {k: getattr(args, k, None) for k in keys}
    wrong = keys[:3] if is_ftms(config) else keys[3:]
    bad = [f"--{k.replace('_', '-')}" for k in wrong if given[k]]
    if bad:
        kind = "a Bluetooth FTMS treadmill" if is_ftms(config) else "a USB HID treadmill"
        fits = "--address, --replay-capture, --capture" if is_ftms(config) else "--serial, --replay-reports, --save-reports"
        raise InputError(f"{', '.join(bad)} do(es) not apply to treadmill {config.name!r} ({kind}); use {fits}")
    if is_ftms(config):
        return given["address"], given["replay_capture"]
    return given["serial"], given["replay_reports"]


def add_ftms_arguments(parser, *, record: bool = False) -> None:
    """The options of the FTMS source, beside the HID ones."""
    parser.add_argument("--address", default=None,
                        help="with an FTMS treadmill: its Bluetooth address (default: the strongest one advertising)")
    parser.add_argument("--replay-capture", metavar="FILE", default=None,
                        help="with an FTMS treadmill: replay a notification capture (CSV) instead of Bluetooth")
    if record:
        parser.add_argument("--capture", metavar="FILE", default=None,
                            help="with an FTMS treadmill: also write every raw notification (CSV: time_s, uuid, "
                                 "payload_hex) for a later --replay-capture")


def list_ftms_treadmills(bus, configs, *, scan_timeout_s: float, connect_timeout_s: float = 10.0) -> list[dict]:
    """The FTMS treadmills advertising now: identity, the configs that match, and the Supported
    Speed Range (0x2AD4) where a short connection can read it."""
    rows = []
    for info in bus.scan(FTMS_SERVICE_UUID, scan_timeout_s):
        row = {**info.identity(), "transport": "ftms", "speed_range": None,
               "treadmills": [c.name for c in configs if is_ftms(c) and c.matches_ble(info)]}
        try:
            link = bus.connect(info, connect_timeout_s)
            try:
                if SPEED_RANGE_UUID in link.characteristics():
                    row["speed_range"] = decode_speed_range(link.read(SPEED_RANGE_UUID)).identity()
            finally:
                link.disconnect()
        except (ConnectionError, InputError) as exc:
            row["speed_range"] = f"unreadable: {exc}"
        rows.append(row)
    return rows
