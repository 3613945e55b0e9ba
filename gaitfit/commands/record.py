"""`gaitfit record`: record a live treadmill session to a pulse log, optionally with a camera.

With --camera INDEX|URL|FILE, --out is a folder: pulses.csv, video.avi (MJPG) and
frames.csv (each frame's capture time), all on one monotonic clock (time.perf_counter,
t0 = the start of the recording), so `gaitfit track --frame-times` and the fit line
video and pulses up without a clock offset to guess.
"""
from __future__ import annotations

import math
import signal
import sys
import time
from pathlib import Path

HELP = "record treadmill pulses from a USB HID or Bluetooth FTMS treadmill into a pulse log, optionally with a camera (Ctrl-C stops)"


def add_arguments(parser) -> None:
    from gaitfit.checks import number_in
    parser.add_argument("--treadmill", default="generic",
                        help="layout name in configs/treadmills/ or a path to a .toml (default: generic)")
    parser.add_argument("--out", required=True, help="pulse log to write (CSV text, appended and flushed live); "
                                                     "with --camera a folder for pulses.csv, video.avi, frames.csv")
    parser.add_argument("--camera", default=None, metavar="INDEX|URL",
                        help="also record this camera (OpenCV index, stream URL, or a video file standing in)")
    parser.add_argument("--serial", default=None, help="serial number, to pick one of several alike devices")
    parser.add_argument("--duration", type=number_in(0, 86400, lo_open=True, unit="s"), default=None,
                        help="stop after this many seconds")
    parser.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    parser.add_argument("--replay-reports", metavar="FILE", default=None,
                        help="replay a recorded reports file through the fake transport instead of a USB device "
                             "(testing and demos; format in docs/treadmill.md)")
    parser.add_argument("--save-reports", metavar="FILE", default=None,
                        help="also save every raw HID report (with arrival times) for a later --replay-reports")
    from gaitfit.hardware.ftms_reader import add_ftms_arguments
    add_ftms_arguments(parser, record=True)
    parser.add_argument("--progress-interval", type=number_in(0, 3600, lo_open=True, unit="s"), default=0.5,
                        help="seconds between progress lines")


class _Session:
    """The recorder's side: writes what the reader sends, keeps the live speed, prints progress."""

    def __init__(self, writer, estimator, t0_s: float, reports=None, notifications=None):
        self.writer, self.est, self.t0, self.reports = writer, estimator, t0_s, reports
        self.notifications = notifications            # FTMS: the notification times beside the pulses
        self.told_speed_mps = None
        self.unplugged_at, self.gaps, self.events, self.end = None, 0, {}, None

    def handle(self, msg) -> None:
        kind = msg[0]
        if kind == "pulses":
            rows = [(s, t - self.t0) for s, t in msg[1]]
            self.writer.write([r[0] for r in rows], [r[1] for r in rows])
            for s, t in rows:
                self.est.push(s, t)
        elif kind == "unplugged":
            self.unplugged_at = msg[1] - self.t0
            self.est.mark_gap(self.unplugged_at, math.inf)
            print(f"\ntreadmill unplugged ({msg[2]}); waiting for it to come back", file=sys.stderr)
        elif kind == "report" and self.reports is not None:
            self.reports.report(msg[1], msg[2])
        elif kind == "gap":
            self.writer.mark_gap(msg[1] - self.t0, msg[2] - self.t0, msg[3])
            if self.reports is not None:
                self.reports.unplug(msg[1], msg[2])
            self.unplugged_at, self.gaps = None, self.gaps + 1
        elif kind == "notification" and self.notifications is not None:
            self.notifications.row(*msg[1:])
            self.told_speed_mps = msg[2]              # FTMS: pulses come in bursts; show what the treadmill says
        elif kind == "events":
            self.events = msg[1]
        elif kind in ("end", "fatal"):
            self.end = msg

    def progress(self, now_s: float) -> str:
        t = now_s - self.t0
        v = self.est.speed_at(t) if self.est.pulses else float("nan")
        v = v if self.told_speed_mps is None else self.told_speed_mps
        speed = "  -- m/s" if math.isnan(v) else f"{v:5.2f} m/s"
        return f"{t:7.1f} s  {self.est.pulses:7d} pulses  {speed}  {self.est.distance_m:8.2f} m"


def _open_reader(args, config, t0_s: float = 0.0):
    from gaitfit.errors import InputError
    from gaitfit.hardware.ftms_reader import open_ftms_reader, reader_source
    from gaitfit.hardware.reader import ReaderProcess, ReaderSpec

    address, replay = reader_source(config, args)
    if config.transport == "ftms":
        reader, first = open_ftms_reader(config, address=address, replay_capture=replay, capture=args.capture,
                                         t0_s=t0_s, live=False)
        return reader, first[2]

    if args.replay_reports:
        from gaitfit.hardware.fake import load_report_script

        load_report_script(args.replay_reports)          # fail early on a bad file
    spec = ReaderSpec(config, serial_number=args.serial, replay_path=args.replay_reports,
                      forward_reports=bool(args.save_reports))
    reader = ReaderProcess(spec).start()
    first = reader.get(timeout_s=30.0)
    if first is None or first[0] != "connected":
        reader.stop()
        raise InputError(first[1] if first else "the treadmill reader did not start within 30 s")
    return reader, first[2]


def _meta(config, identity: dict, t0_s: float, out=None) -> dict:
    from datetime import datetime, timezone

    if config.transport == "ftms":
        from gaitfit.hardware.ftms_capture import notifications_path
        from gaitfit.hardware.ftms_reader import ftms_meta

        return ftms_meta(config, identity, t0_s, notifications_path(out).name)

    return {"device": identity, "treadmill": config.name, "clock": "monotonic",
            "clock_source": "time.perf_counter, reports timestamped on arrival"
                            + (" (device timestamps mapped)" if config.report.timestamp_offset is not None else ""),
            "start_wall_time": datetime.now(timezone.utc).isoformat(timespec="milliseconds"),
            "t0_monotonic_s": t0_s, "debounce_s": config.debounce_s, "infer_dropouts": config.infer_dropouts}


def run(args) -> int:
    from gaitfit.errors import InputError
    from gaitfit.hardware.config import load_treadmill_config

    from gaitfit.atomic import FOLDER, check_outputs

    check_outputs(args, out=FOLDER if args.camera is not None else (), save_reports=(), capture=())
    config = load_treadmill_config(args.treadmill)
    if args.camera is not None:
        folder = Path(args.out)
        if folder.exists() and any(folder.iterdir()) and not args.force:
            raise InputError(f"{folder}: exists and is not empty; choose another --out or add --force")
        folder.mkdir(parents=True, exist_ok=True)
        args.out = str(folder / "pulses.csv")
    if Path(args.out).exists() and not args.force:
        raise InputError(f"{args.out}: exists already; choose another --out or add --force")
    if config.transport == "ftms":
        from gaitfit.hardware.ftms_capture import notifications_path

        if notifications_path(args.out).exists() and not args.force:
            raise InputError(f"{notifications_path(args.out)}: exists already (the notification times beside "
                             f"--out); choose another --out or add --force")
    t0 = time.perf_counter()
    stop = []
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)   # the spawned reader inherits "ignore"
    try:
        reader, identity = _open_reader(args, config, t0)
    finally:
        signal.signal(signal.SIGINT, lambda *_: stop.append("interrupted (Ctrl-C)"))
    camera = None
    try:
        if args.camera is not None:
            from gaitfit.vision.capture import CameraRecorder
            try:
                camera = CameraRecorder(args.camera, Path(args.out).parent, t0).start()
            except BaseException:
                reader.stop()
                raise
        return _record(args, config, reader, identity, t0, stop, camera)
    finally:
        if camera is not None:
            camera.stop()
        signal.signal(signal.SIGINT, old)


def _record(args, config, reader, identity, t0, stop, camera=None) -> int:
    from gaitfit.io.pulselog import PulseLogWriter
    from gaitfit.model.speed import SpeedEstimator, SpeedSettings

    try:
        writer = PulseLogWriter(args.out, delta_s_m=config.delta_s_m, meta=_meta(config, identity, t0, args.out),
                                overwrite=args.force)
    except BaseException:
        reader.stop()
        raise
    settings = SpeedSettings(debounce_s=config.debounce_s, infer_dropouts=config.infer_dropouts)
    reports = None
    if args.save_reports:
        from gaitfit.hardware.fake import ReportScriptWriter
        from gaitfit.hardware.transport import DeviceInfo

        ident = {k: v for k, v in identity.items() if k != "path"}
        reports = ReportScriptWriter(args.save_reports, DeviceInfo(**ident), t0)
    notifications = None
    if config.transport == "ftms":
        from gaitfit.hardware.ftms_capture import NotificationLogWriter, notifications_path

        notifications = NotificationLogWriter(notifications_path(args.out), t0)
    session = _Session(writer, SpeedEstimator(delta_s_m=config.delta_s_m, settings=settings), t0, reports, notifications)
    tty, reason, next_print = sys.stdout.isatty(), "stopped", t0
    try:
        while session.end is None:
            if stop:
                reason = stop[0]
                break
            if args.duration is not None and time.perf_counter() - t0 >= args.duration:
                reason = "duration reached"
                break
            if camera is not None and camera.finished:
                reason = "camera stream ended" if camera.error is None else f"camera error: {camera.error}"
                break
            msg = reader.get(timeout_s=0.05)
            while msg is not None:
                session.handle(msg)
                msg = None if session.end else reader.get(timeout_s=0.0)
            now = time.perf_counter()
            if now >= next_print:
                line = session.progress(now) + (f"  {camera.frames:6d} frames" if camera is not None else "")
                print(("\r" if tty else "") + line, end="" if tty else "\n", flush=True)
                next_print = now + args.progress_interval
    finally:
        if camera is not None:
            camera.stop()
        for msg in reader.stop():
            session.handle(msg)
        if session.end is not None and session.end[0] == "end" and session.end[1] == "replay finished":
            reason = "replay finished"
        writer.close(reason, pulses=session.est.pulses, gaps=session.gaps, report_events=session.events)
        if reports is not None:
            reports.close()
        if notifications is not None:
            notifications.close()
    print(("\r" if tty else "") + session.progress(time.perf_counter()), flush=True)
    print(f"{reason}: wrote {writer.rows} rows to {args.out} ({session.gaps} gap(s); "
          f"report events {session.events}); summary: gaitfit pulses {args.out}")
    if camera is not None:
        print(f"camera: {camera.frames} frames -> {camera.video_path}, their capture times -> {camera.times_path}")
    if session.end is not None and session.end[0] == "fatal":
        print(f"gaitfit record: reader error: {session.end[1]}", file=sys.stderr)
        return 1
    return 0
