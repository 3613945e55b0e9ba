"""`gaitfit view`: the avatar live in a browser, fed by the treadmill or a pulse log."""
from __future__ import annotations

import sys

HELP = "serve the avatar to a browser on this machine, driven by the treadmill or a pulse log"


def add_arguments(p) -> None:
    from gaitfit.checks import number_in
    p.add_argument("profiles", nargs="*", metavar="PROFILE",
                   help="runner profile JSON files, one figure each; the paper's default runner is added beside them "
                        "(alone when none is given)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--treadmill", metavar="NAME", help="a layout in configs/treadmills/ or a .toml path")
    src.add_argument("--pulses", metavar="LOG", help="a pulse log to replay")
    p.add_argument("--realtime", action="store_true",
                   help="with --pulses: pace the log on the wall clock and apply each pulse when it arrives (as live); "
                        "default: the deterministic offline replay (frames at n / fps of the log clock), paced for watching")
    p.add_argument("--serial", default=None, help="with --treadmill: serial number of the device")
    p.add_argument("--replay-reports", metavar="FILE", default=None,
                   help="with --treadmill: replay a recorded reports file through the fake transport")
    from gaitfit.hardware.ftms_reader import add_ftms_arguments
    add_ftms_arguments(p)
    p.add_argument("--port", type=number_in(0, 65535, kind=int), default=None,
                   help="TCP port (default 8765; 0 = any free port)")
    p.add_argument("--host", default=None,
                   help="address to bind (default 127.0.0.1, this machine only); anything else exposes the viewer")
    p.add_argument("--allow-origin", action="append", default=[], metavar="URL",
                   help="another page origin allowed to open the stream, e.g. http://myhost:8765 (repeatable)")
    p.add_argument("--max-clients", type=number_in(1, 1000, kind=int), default=None, help="viewers at once (default 4)")
    p.add_argument("--fps", type=number_in(0, 1000, lo_open=True, unit="frames/s"), default=None,
                   help="runtime render rate on the server (default 120)")
    p.add_argument("--no-default", action="store_true", help="do not add the paper's default runner")


def _profiles(args):
    from gaitfit.commands.replay import load_runner
    from gaitfit.model.profile import paper_default_profile

    runners = [load_runner(p) for p in args.profiles]
    labels = [r.name for r in runners]
    if not args.no_default or not runners:
        height = float(runners[0].skeleton.height_m) if runners else None
        runners.append(paper_default_profile(height) if height else paper_default_profile())
        labels.append("paper default")
    return runners, labels


def _spec(args):
    from gaitfit.errors import InputError
    from gaitfit.viewer import StreamSpec
    from gaitfit.viewer import DEFAULT_FPS

    fps = DEFAULT_FPS if args.fps is None else args.fps
    if not fps > 0:
        raise InputError(f"--fps must be > 0, got {fps}")
    if args.realtime and not args.pulses:
        raise InputError("--realtime goes with --pulses (the treadmill is always real time)")
    runners, labels = _profiles(args)
    if args.pulses:
        from gaitfit.io.pulselog import load_pulse_log

        from gaitfit.checks import check_pulse_log
        log = check_pulse_log(load_pulse_log(args.pulses), args.pulses)
        if log.t_s.size < 2:
            raise InputError(f"{args.pulses}: needs at least 2 pulses to replay, found {log.t_s.size}")
        return StreamSpec(runners, labels, fps=fps, log=log, realtime=args.realtime)
    from gaitfit.hardware.config import load_treadmill_config
    from gaitfit.hardware.ftms_reader import reader_source

    treadmill = load_treadmill_config(args.treadmill)
    serial, replay = reader_source(treadmill, args)          # an FTMS treadmill: its address and capture
    return StreamSpec(runners, labels, fps=fps, treadmill=treadmill, serial=serial, replay_reports=replay)


def run(args) -> int:
    import asyncio
    import threading

    from gaitfit.viewer import DEFAULT_PORT, ViewerServer
    from gaitfit.viewer import DEFAULT_MAX_CLIENTS, LOOPBACK

    host = args.host or LOOPBACK
    if host not in (LOOPBACK, "localhost", "::1"):
        print(f"gaitfit view: warning: listening on {host}, reachable from other machines; the stream is "
              f"unauthenticated. Pages on other origins need --allow-origin.", file=sys.stderr, flush=True)
    spec = _spec(args)
    server = ViewerServer(spec, host=host, port=DEFAULT_PORT if args.port is None else args.port,
                          max_clients=args.max_clients or DEFAULT_MAX_CLIENTS, extra_origins=args.allow_origin)

    def announce():
        server.started.wait()
        print(f"gaitfit view: open http://{'127.0.0.1' if host == '0.0.0.0' else host}:{server.port}/ "
              f"({', '.join(spec.labels)}; Ctrl-C stops)", flush=True)

    threading.Thread(target=announce, daemon=True).start()
    try:
        asyncio.run(server.serve())
    except KeyboardInterrupt:
        print("gaitfit view: stopped (Ctrl-C)", flush=True)
        return 130              # gaitfit.cli.EXIT_INTERRUPTED: a script can tell it was stopped
    except OSError as exc:
        from gaitfit.errors import InputError
        raise InputError(f"cannot listen on {host}:{server.port}: {exc.strerror or exc}") from exc
    return 0
