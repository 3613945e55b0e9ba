"""`gaitfit pulses`: summarise a pulse log (duration, pulses, distance, speed, dropouts)."""
from __future__ import annotations

import json
import sys

HELP = "summarise a pulse log: duration, pulses, distance, mean/min/max speed, dropouts, speed per second"


def add_arguments(parser) -> None:
    from gaitfit.checks import number_in
    parser.add_argument("log", help="pulse log (from gaitfit record or gaitfit simulate)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--debounce", type=number_in(0, 1, unit="s"), default=None, metavar="S",
                        help="minimum pulse interval in seconds (default: the log's debounce_s, else "
                             "delta_s / 10 m/s; 0 turns debouncing off)")
    parser.add_argument("--dropouts", choices=("auto", "on", "off"), default="auto",
                        help="infer missed pulses from long intervals (auto: the log's infer_dropouts, else on)")


def settings_for(log, args):
    """SpeedSettings from the log's own recording settings, overridden by the command line."""
    from gaitfit.model.speed import SpeedSettings

    debounce = args.debounce if args.debounce is not None else log.meta.get("debounce_s")
    infer = {"on": True, "off": False}.get(args.dropouts, bool(log.meta.get("infer_dropouts", True)))
    return SpeedSettings(debounce_s=None if debounce is None else float(debounce), infer_dropouts=infer)


def _text(summary: dict, log) -> str:
    sp = summary["speed_mps"]
    lines = [f"{log.source}: {summary['duration_s']:.2f} s, {summary['pulses']} pulses of {log.delta_s_m} m",
             f"distance {summary['distance_m']:.3f} m (dropouts inferred: {summary['dropouts']}, "
             f"bounces dropped: {summary['bounces']}, duplicates dropped: {summary['duplicates']})",
             f"speed mean {sp['mean']:.3f} m/s, min {sp['min']:.3f}, max {sp['max']:.3f} (per whole second)",
             f"gaps {summary['gaps']['count']} ({summary['gaps']['duration_s']:.2f} s), stops {summary['stops']}"]
    per_s = " ".join("--" if v is None else f"{v:.2f}" for v in summary["speed_per_s_mps"])
    lines.append(f"speed per second [m/s]: {per_s}")
    lines += [f"note: {n}" for n in log.notes]
    return "\n".join(lines)


def run(args) -> int:
    from gaitfit.io.pulselog import load_pulse_log
    from gaitfit.model.speed import analyse_log, summarise

    log = load_pulse_log(args.log)
    summary = summarise(analyse_log(log, settings=settings_for(log, args)), gaps=log.gaps)
    if args.json:
        print(json.dumps({**summary, "notes": list(log.notes)}, indent=2))
    else:
        print(_text(summary, log))
    from gaitfit.checks import pulse_log_problems
    problems = pulse_log_problems(log, args.log)       # summarised, but not with exit 0
    for line in problems:
        print(f"gaitfit pulses: implausible: {line}", file=sys.stderr)
    return 1 if problems else 0
