"""`gaitfit live`: the avatar driven by the treadmill as it runs (or by a fake replayed bus)."""
from __future__ import annotations

import signal

HELP = "drive the avatar live from a USB HID or Bluetooth FTMS treadmill (paper's defaults without a profile); Ctrl-C stops"


def add_arguments(parser) -> None:
    from gaitfit.checks import number_in
    from gaitfit.commands.replay import add_runtime_arguments
    from gaitfit.hardware.ftms_reader import add_ftms_arguments

    add_runtime_arguments(parser)
    parser.add_argument("--treadmill", default="generic",
                        help="layout name in configs/treadmills/ or a path to a .toml (default: generic)")
    parser.add_argument("--serial", default=None, help="serial number, to pick one of several alike devices")
    parser.add_argument("--replay-reports", metavar="FILE", default=None,
                        help="replay a recorded reports file through the fake transport instead of a USB device")
    add_ftms_arguments(parser)
    parser.add_argument("--duration", type=number_in(0, 86400, lo_open=True, unit="s"), default=None,
                        help="stop after this many seconds")
    parser.add_argument("--out", default=None, help="also save the session: FILE.csv, FILE.bvh, FILE.glb or FILE.mp4")
    parser.add_argument("--progress-interval", type=number_in(0, 3600, lo_open=True, unit="s"), default=0.5,
                        help="seconds between status lines")


def _open_reader(args, config):
    from gaitfit.hardware.ftms_reader import reader_source
    from gaitfit.hardware.reader import open_reader

    serial, replay = reader_source(config, args)
    return open_reader(config, serial=serial, replay_reports=replay)


def _status(f, source) -> str:
    state = "unplugged" if source.unplugs > source.reconnects else ("running" if f.speed_mps > 0.05 else "stopped")
    return (f"{f.t_s:7.2f} s  {f.speed_mps:5.2f} m/s  cadence {f.cadence_spm:5.0f} steps/min  "
            f"phase {f.phase % 1.0:4.2f}  {state}")


def run(args) -> int:
    from pathlib import Path

    from gaitfit.commands.replay import (
        export_options,
        load_runner,
        print_export,
        write_metrics,
    )
    from gaitfit.hardware.config import load_treadmill_config
    from gaitfit.atomic import check_outputs
    from gaitfit.runtime.loop import render_realtime
    from gaitfit.runtime.metrics import RunMetrics, format_summary
    from gaitfit.export.writers import write_frames as _write
    from gaitfit.runtime.render import (
        ANIMATION_SUFFIXES,
        OUTPUT_SUFFIXES,
        export_summary,
        make_runtimes,
    )
    from gaitfit.runtime.sources import LiveReader
    from gaitfit.model.speed import SpeedSettings

    check_outputs(args, out=OUTPUT_SUFFIXES, metrics_json=(".json",))
    runner = load_runner(args.profile)
    config = load_treadmill_config(args.treadmill)
    settings = SpeedSettings(debounce_s=config.debounce_s, infer_dropouts=config.infer_dropouts)
    runtimes = make_runtimes([runner], config.delta_s_m, mode=args.mode, pin_feet=args.pin_feet,
                             pulses_per_keyframe=args.pulses_per_keyframe,
                             keyframes_per_stride=args.keyframes_per_stride, speed_settings=settings)
    metrics = [RunMetrics(runtimes[0], clock="wall clock (live)")]
    stop: list = []
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)   # the spawned reader inherits "ignore"
    try:
        reader, first = _open_reader(args, config)
    finally:
        signal.signal(signal.SIGINT, lambda *_: stop.append("interrupted"))
    source, frames, next_print = LiveReader(reader, first[1]), [], 0.0
    try:
        for (f,) in render_realtime(runtimes, source, fps=args.fps, duration_s=args.duration, metrics=metrics,
                                    stop=lambda: bool(stop), t0_wall_s=first[1]):
            if args.out:
                frames.append((f,))
            if f.t_s >= next_print:
                print(_status(f, source), flush=True)
                next_print = f.t_s + args.progress_interval
    finally:
        reader.stop()
        signal.signal(signal.SIGINT, old)
    summary = metrics[0].summary() | {"unplugs": source.unplugs, "reconnects": source.reconnects,
                                      "end": source.why or (stop[0] if stop else "duration reached")}
    print(f"{summary['end']}; {source.unplugs} unplug(s), {source.reconnects} reconnect(s)")
    print(format_summary(summary))
    if args.out:
        written = _write(Path(args.out), iter(frames), [runner], [runner.name], args.fps, export=export_options(args))
        print(f"wrote {args.out} ({len(frames)} frames)")
        if Path(args.out).suffix.lower() in ANIMATION_SUFFIXES:
            print_export(summary | {"export": export_summary(written[1])}, args.pin_feet)
    if args.metrics_json:
        write_metrics(args.metrics_json, summary)
    return 1 if source.why and source.why.startswith("fatal") else 0
