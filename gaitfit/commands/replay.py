"""`gaitfit replay`: a pulse log through the avatar runtime into an MP4, a humanoid BVH or glb, or a pose CSV."""
from __future__ import annotations

HELP = ("replay a pulse log through the avatar runtime (paper's defaults without a profile) into .mp4, "
        ".bvh or .glb (humanoid animation) or .csv")


def add_runtime_arguments(parser) -> None:
    """Options shared by `replay` and `live`."""
    from gaitfit.checks import number_in
    parser.add_argument("profile", nargs="?", default=None,
                        help="runner profile JSON (from the fit); default: the paper's default runner")
    parser.add_argument("--mode", choices=("lt", "exact"), default="lt",
                        help="lt: the paper's keyframe per pulse + L-theta in-betweens (eq 13-14); "
                             "exact: the profile at the current phase (default lt)")
    parser.add_argument("--fps", type=number_in(0, 1000, lo_open=True, unit="frames/s"), default=60.0,
                        help="render rate, frames per second (default 60)")
    parser.add_argument("--pin-feet", action="store_true", help="pin the stance foot to the belt")
    parser.add_argument("--pulses-per-keyframe", type=number_in(1, 10000, kind=int), default=1,
                        help="lt mode: one keyframe every N pulses (default 1, the paper's)")
    parser.add_argument("--keyframes-per-stride", type=number_in(1, 10000, kind=int), default=None, metavar="N",
                        help="lt mode: one keyframe per 1/N of the current stride, whatever the belt's delta_s "
                             "(overrides --pulses-per-keyframe)")
    parser.add_argument("--metrics-json", metavar="FILE", default=None, help="also write the run's metrics as JSON")
    add_export_arguments(parser)


def add_export_arguments(parser) -> None:
    """Options of the .bvh / .glb humanoid animation (gaitfit.export.humanoid; one home for the defaults)."""
    from gaitfit.export import humanoid_options as h

    g = parser.add_argument_group("animation export (.bvh, .glb)")
    g.add_argument("--names", choices=tuple(h.NAMINGS), default=h.DEFAULT_NAMING,
                   help=f"bone naming convention (default {h.DEFAULT_NAMING})")
    g.add_argument("--rest-pose", choices=h.REST_POSES, default=h.DEFAULT_REST_POSE,
                   help=f"rest pose: T (arms out sideways) or A (arms {h.A_POSE_DROP_DEG:g} degrees down) "
                        f"(default {h.DEFAULT_REST_POSE})")
    g.add_argument("--units", choices=tuple(h.UNITS), default=h.DEFAULT_UNITS,
                   help=f"BVH length unit (default {h.DEFAULT_UNITS}; glTF is always metres)")
    g.add_argument("--root-motion", choices=h.ROOT_MOTIONS, default=h.DEFAULT_ROOT_MOTION,
                   help="track: the root moves forward at belt speed; treadmill: it stays over the belt "
                        f"(default {h.DEFAULT_ROOT_MOTION})")
    g.add_argument("--no-floor-contact", dest="floor_contact", action="store_false",
                   help="keep the runtime's pelvis height (by default the body is shifted vertically so the "
                        "stance foot's heel or toe is on the floor)")


def export_options(args):
    from gaitfit.export.humanoid_options import HumanoidOptions

    return HumanoidOptions(naming=args.names, rest_pose=args.rest_pose, units=args.units,
                           root_motion=args.root_motion, floor_contact=args.floor_contact)


def print_export(summary: dict, pin_feet: bool) -> None:
    """Say how the export moved the body (floor contact; fore-aft foot pinning)."""
    e = summary["export"]
    s = e["floor_shift_m"]
    print(f"humanoid: {e['joints']} joints, {e['naming']} names, {e['rest_pose']}-pose rest, {e['units']}, "
          f"root motion {e['root_motion']}; axes X left, Y up, Z forward")
    if e["floor_contact"]:
        print(f"floor contact: the body is shifted vertically by {100 * s['min']:+.1f} to {100 * s['max']:+.1f} cm "
              f"(mean {100 * s['mean']:+.1f} cm) so that the stance foot's heel or toe is on the floor; "
              "joint angles are unchanged")
        b = e["foot_below_floor"]
        if b["frames"]:
            print(f"floor contact: in {b['frames']} frame(s) the swing foot is lower than the stance foot in the "
                  f"profile and goes below the floor by up to {100 * b['max_m']:.1f} cm")
    if pin_feet:
        print(f"foot pinning: the body is shifted fore-aft by up to {100 * summary['max_pin_offset_m']:.1f} cm "
              "so that the stance foot does not slide on the belt")


def add_arguments(parser) -> None:
    from gaitfit.checks import number_in
    add_runtime_arguments(parser)
    parser.add_argument("--pulses", required=True, metavar="LOG", help="pulse log (gaitfit pulse log format)")
    parser.add_argument("--speedup", type=number_in(0, 1000, lo_open=True), default=None, metavar="K",
                        help="pace the replay at K times real time on the wall clock (1 = real time; "
                             "default: offline, as fast as possible)")
    parser.add_argument("--out", required=True, help="output: FILE.mp4 (avatar video), FILE.bvh or FILE.glb "
                                                     "(humanoid animation) or FILE.csv (pose stream)")


def load_runner(path):
    from gaitfit.model.profile import paper_default_profile

    if path is None:
        return paper_default_profile()
    from gaitfit.io.profile_file import load_profile

    return load_profile(path)


def write_metrics(path, summaries) -> None:
    import json

    from gaitfit.atomic import write_atomic

    write_atomic(path, json.dumps(summaries, indent=2, allow_nan=False) + "\n")


def run(args) -> int:
    from gaitfit.io.pulselog import load_pulse_log
    from gaitfit.runtime.metrics import format_summary
    from gaitfit.atomic import check_outputs
    from gaitfit.runtime.render import OUTPUT_SUFFIXES, replay_to_file
    check_outputs(args, out=OUTPUT_SUFFIXES, metrics_json=(".json",))      # --fps, --speedup: ranges in argparse
    runner = load_runner(args.profile)
    from gaitfit.checks import check_pulse_log
    log = check_pulse_log(load_pulse_log(args.pulses), args.pulses)      # before frames are made (a 10^6 s gap)
    summary = replay_to_file(runner, log, args.out, mode=args.mode, fps=args.fps, pin_feet=args.pin_feet,
                             speedup=args.speedup, pulses_per_keyframe=args.pulses_per_keyframe,
                             keyframes_per_stride=args.keyframes_per_stride, export=export_options(args))
    from gaitfit.plots import avatar
    codec = f", {avatar.last_codec}" if args.out.lower().endswith(".mp4") else ""
    print(f"wrote {args.out} ({summary['frames']} frames at {args.fps:g} fps{codec})")
    if "export" in summary:
        print_export(summary, args.pin_feet)
    print(format_summary(summary))
    if args.metrics_json:
        write_metrics(args.metrics_json, summary)
    return 0
