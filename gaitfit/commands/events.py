"""`gaitfit events TRIAL`: foot strikes and toe-offs, the per-stride table and its summary."""
from __future__ import annotations

import json
import math
import sys

HELP = "gait events and per-stride table (cycle, support, flight time, cadence) from a marker file"


def add_arguments(p) -> None:
    from gaitfit.checks import MAX_SPEED_MPS, number_in
    p.add_argument("trial", metavar="TRIAL", help="marker file (C3D, TRC or rbds text)")
    p.add_argument("--forces", metavar="auto|none|FILE", default="auto",
                   help="events from the vertical force: a force file (rbds text or C3D with plates); "
                        "auto (default): the trial's own C3D plates when it has any; none: markers only")
    p.add_argument("--belts", choices=("sum", "per-belt"), default="sum",
                   help="several plates (two-belt treadmill): sum them (default) or find each belt's contacts alone")
    p.add_argument("--force-threshold", type=number_in(0, 10000, lo_open=True, unit="N"), metavar="N",
                   help="contact = vertical force this far above the flight baseline (default 20 N)")
    p.add_argument("--belt-speed", type=number_in(0, MAX_SPEED_MPS, lo_open=True, unit="m/s"), metavar="V",
                   help="belt speed in m/s (default: from the file name, T252/T25/2.5ms, else from the stance feet)")
    p.add_argument("--pulses", metavar="LOG", help="treadmill pulse log: its mean speed is the given belt speed")
    p.add_argument("--trust-belt-speed", action="store_true",
                   help="use the given belt speed even when the stance feet show one more than 15 %% off")
    p.add_argument("--markerset", metavar="NAME", help="marker set name or .toml (default: detected from the marker names)")
    p.add_argument("--axes", metavar="FWD,UP",
                   help="file axes pointing forward and up, e.g. --axes=-y,+z, or 'detect' (default: the marker set's [axes], else detect)")
    p.add_argument("--marker-method", choices=("auto", "sole", "belt", "thresholds"), default="auto",
                   help="marker events: sole (the shoe's sole, placed from the static trial, reaches and leaves "
                        "the ground), belt (strike when a foot point moves with the belt, in units of the belt "
                        "speed) or thresholds (the first version's fixed 1.0 m/s); auto (default): sole where the "
                        "marker set has sole markers, else belt")
    p.add_argument("--static", metavar="auto|none|FILE", default="auto",
                   help="standing trial that places each sole under its markers: a marker file; auto (default): "
                        "the one file named *static* beside the trial that shares its name; none: assume the sole "
                        "from the flattest stance pose")
    p.add_argument("--compare-forces", action="store_true",
                   help="also detect events from the markers and report their agreement with the force events")
    p.add_argument("--json", action="store_true", help="print JSON (strides, summary, dropped) instead of a table")
    p.add_argument("--csv", metavar="OUT", help="write the per-stride table as CSV (atomically)")
    p.add_argument("--allow-implausible", action="store_true",
                   help="print events that fail the plausibility checks (duty factor, stride count, cycle-time "
                        "scatter, alternation, force file vs markers) instead of refusing them; exits 1")


def overground_speed(tracks, given, notes: list[str]) -> float | None:
    """The running speed of an overground trial (the body travels over a still ground), else None."""
    from gaitfit.events import body_travel_mps, is_overground
    if not is_overground(tracks):
        return None
    v = body_travel_mps(tracks)
    notes.append(f"overground trial: the body travels at {v:.2f} m/s over a still ground (no belt); the contact "
                 f"point's ground speed is 0" + (f"; the given belt speed {given:g} m/s is not used" if given else ""))
    return v


def belt_speed(args, tracks, ms, notes: list[str]) -> tuple[float, dict]:
    """The belt speed to use and {given, from_markers, sd}: the one policy of gaitfit.intake.belt
    (0 for an overground trial: the ground is still)."""
    ground = overground_speed(tracks, args.belt_speed, notes)
    if ground is not None:
        return 0.0, {"given": args.belt_speed, "from_markers": None, "sd": None, "overground": True,
                     "running_speed_mps": ground}
    from gaitfit.intake.belt import given_belt, resolve_belt_speed
    given = given_belt(speed_mps=args.belt_speed, pulses_path=args.pulses, name_path=args.trial)
    belt = resolve_belt_speed(given, tracks, ms, trust=args.trust_belt_speed, feet_may_give_it=True,
                              missing=f"{args.trial}: no belt speed given, none in the file name, and the foot "
                                      f"markers show no stance phases to read it from; pass --belt-speed V (m/s)")
    notes.extend(belt.notes + ((belt.warning,) if belt.warning else ()))
    return belt.speed_mps, belt.info()


def _axes_pair(tracks, ms, axes_arg, notes: list[str]) -> tuple[str, str]:
    """(forward, up) file axes: --axes, else the marker set's [axes], else detected (with a note)."""
    from gaitfit.errors import InputError
    from gaitfit.model.tracks import detect_axes
    if axes_arg and axes_arg != "detect":
        parts = axes_arg.split(",")
        if len(parts) != 2:
            raise InputError(f"--axes: expected FWD,UP such as -y,+z or 'detect', got {axes_arg!r}")
        return parts[0], parts[1]
    if ms.axes is not None and axes_arg != "detect":
        return ms.axes
    found = detect_axes(tracks)
    notes.append(f"axes detected: forward {found['forward']}, up {found['up']}, right {found['right']}"
                 + ("; R/L labels look mirrored" if found["mirrored"] else ""))
    return found["forward"], found["up"]


def _clean(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    return x


def _markerset(args, tracks, notes: list[str]):
    from gaitfit.intake.markers import detect_markerset, load_markerset
    if args.markerset:
        return load_markerset(args.markerset)
    ms, note = detect_markerset(tracks)
    notes.append(note)
    return ms


def _print_comparison(c) -> None:
    print(f"markers vs force ({c['n_reference']} force contacts, {c['unmatched']} unmatched): both events within "
          f"{c['tol_ms']:.0f} ms for {100 * c['agree']:.1f}%, within 10 ms for {100 * c['agree_10ms']:.1f}%")
    for ev in ("strike", "toe_off"):
        s = c[ev]
        print(f"  {ev:<8} bias {s['mean_ms']:+.1f} ms  sd {s['sd_ms']:.1f} ms  p95 |d| {s['p95_abs_ms']:.1f} ms  "
              f"max |d| {s['max_abs_ms']:.1f} ms  within 5/10/15 ms {100 * s['within_5ms']:.0f}/"
              f"{100 * s['within_10ms']:.0f}/{100 * s['within_15ms']:.0f}%")
    for foot, f in c.get("feet", {}).items():
        for ev in ("strike", "toe_off"):
            s = f[ev]
            print(f"  {foot} {ev:<8} bias {s['mean_ms']:+.1f} ms  sd {s['sd_ms']:.1f} ms  p95 |d| {s['p95_abs_ms']:.1f} ms"
                  f"  within 5/10/15 ms {100 * s['within_5ms']:.0f}/{100 * s['within_10ms']:.0f}/"
                  f"{100 * s['within_15ms']:.0f}%  (n {s['n']})")
    st = c["support_time"]
    print(f"  support time: markers {1e3 * st['test_mean_s']:.1f} ms, force {1e3 * st['reference_mean_s']:.1f} ms, "
          f"difference {st['diff_mean_ms']:+.1f} ± {st['diff_sd_ms']:.1f} ms")


def _contacts(events) -> list[dict]:
    return [{"foot": str(f), "strike_s": float(a), "toe_off_s": float(b), "support_time_s": float(b - a)}
            for f, a, b in zip(events.side, events.strike_s, events.toe_off_s)]


def _print_table(table, summary, notes, comparison, events=None) -> None:
    from gaitfit.events import SUMMARY_KEYS
    for n in notes:
        print(f"note: {n}")
    if events is not None and events.meta.get("ground") == "overground":
        for c in _contacts(events):
            print(f"contact {c['foot']}  strike {c['strike_s']:.4f} s  toe-off {c['toe_off_s']:.4f} s  "
                  f"support {c['support_time_s']:.4f} s")
    print(f"events from {table.method}; {len(table.rows)} strides kept; dropped: "
          + (", ".join(f"{k} {v}" for k, v in table.dropped.items()) or "none"))
    print("foot  strike_s  " + "  ".join(SUMMARY_KEYS))
    for r in table.rows:
        print(f"{r['foot']:<4}  {r['strike_s']:8.3f}  " + "  ".join(f"{r[k]:{len(k)}.4f}" for k in SUMMARY_KEYS))
    print("summary (mean, sd, n); cadence in steps per minute:")
    for k, s in summary.items():
        print(f"  {k:<16} {s['mean']:10.4f} {s['sd']:8.4f} {s['n']:4d}")
    if comparison:
        _print_comparison(comparison)


def _static(args, ms, axes: tuple[str, str], notes: list[str]):
    """The static trial for the sole method, turned by the running trial's axes (a standing trial
    shows no motion to detect them from), or None (with a note saying what is assumed)."""
    from gaitfit.intake.markers import load_markers, static_beside
    from gaitfit.model.tracks import to_gaitfit_frame
    if not ms.sole or args.static == "none":
        return None
    path = static_beside(args.trial) if args.static == "auto" else args.static
    if path is None:
        notes.append("no static trial found beside the trial (--static FILE): each sole is placed from its "
                     "flattest stance pose, assumed parallel to the ground")
        return None
    static = to_gaitfit_frame(load_markers(path), forward=axes[0], up=axes[1])
    notes.append(f"soles placed from the static trial {path}")
    return static


def _marker_events(args, tracks, ms, belt, static):
    from gaitfit.events import detect_events
    return detect_events(tracks, markerset=ms, belt_speed_mps=belt, marker_method=args.marker_method, static=static)


def _during(events, t0: float, t1: float):
    """The contacts of `events` that strike within [t0, t1]."""
    from dataclasses import replace

    import numpy as np
    with np.errstate(invalid="ignore"):
        keep = (events.strike_s >= t0) & (events.strike_s <= t1)
    return replace(events, side=events.side[keep], strike_s=events.strike_s[keep],
                   toe_off_s=events.toe_off_s[keep], gap=events.gap[keep])


def _gates(args, tracks, ms, belt, forces, events, table, static=None) -> list[str]:
    """The plausibility gates (gaitfit.checks); raises unless --allow-implausible, else returns the problems."""
    import numpy as np

    from gaitfit.checks import check_events, force_marker_problems, foot_marker_problems, stride_problems
    problems = foot_marker_problems(tracks, ms)
    if forces is not None and not problems:
        markers = _marker_events(args, tracks, ms, belt, static)
        if events.meta.get("ground") == "overground":     # plates cover part of a walkway: compare there
            markers = _during(markers, float(np.nanmin(events.strike_s)) - 0.1, float(np.nanmax(events.toe_off_s)))
        problems += force_marker_problems(markers, events)
    if events.meta.get("ground") != "overground":       # a walkway holds a few contacts, not 3 strides
        problems += stride_problems(table.rows, table.dropped)
    return check_events(str(args.trial), problems, allow=args.allow_implausible)


def run(args) -> int:
    from gaitfit.errors import InputError
    from dataclasses import replace

    from gaitfit.events import compare_events, detect_events, event_quality, stride_csv_text, stride_table
    from gaitfit.events import FORCE_THRESHOLD_N
    from gaitfit.atomic import check_outputs, write_atomic
    from gaitfit.io.forces import trial_forces
    from gaitfit.intake.markers import load_markers
    from gaitfit.model.tracks import to_gaitfit_frame

    check_outputs(args, csv=(".csv",))
    notes: list[str] = []
    tracks = load_markers(args.trial)
    if "units_warning" in tracks.meta:
        notes.append(tracks.meta["units_warning"])
    ms = _markerset(args, tracks, notes)
    axes = _axes_pair(tracks, ms, args.axes, notes)
    tracks = to_gaitfit_frame(tracks, forward=axes[0], up=axes[1])
    belt, belt_info = belt_speed(args, tracks, ms, notes)
    forces = trial_forces(args.trial, args.forces, belts=args.belts)
    if args.compare_forces and forces is None:
        raise InputError("--compare-forces needs forces: --forces FILE, or a C3D trial with force plates")
    threshold = FORCE_THRESHOLD_N if args.force_threshold is None else args.force_threshold
    static = _static(args, ms, axes, notes) if forces is None or args.compare_forces else None
    if forces is None:
        events = _marker_events(args, tracks, ms, belt, static)
    else:
        events = detect_events(tracks, markerset=ms, belt_speed_mps=belt, forces=forces, threshold_n=threshold)
    if belt_info.get("overground"):
        events = replace(events, meta={**events.meta, "ground": "overground",
                                       "running_speed_mps": belt_info["running_speed_mps"]})
    comparison = None
    if args.compare_forces:
        comparison = compare_events(_marker_events(args, tracks, ms, belt, static), events)
        comparison = {k: v for k, v in comparison.items() if not k.endswith("_diff_s")}
    table = stride_table(events)
    implausible = _gates(args, tracks, ms, belt, forces, events, table, static)
    quality = event_quality(events, markerset=ms)
    if not quality.vouched:
        notes.append(f"{quality.method} events are not vouched for: {quality.reason} (validated SD "
                     f"{1e3 * quality.sd_s:.0f} ms, systematic error of support/flight up to "
                     f"{1e3 * quality.systematic_s:.0f} ms; docs/labdata.md)")
    summary = table.summary()
    if args.csv:
        write_atomic(args.csv, stride_csv_text(table))
    if args.json:
        out = {"trial": str(args.trial), "belt_speed_mps": {**belt_info, "used": belt}, "method": events.method,
               "markerset": ms.name, "force_threshold_n": threshold if forces is not None else None,
               "marker_method": events.meta.get("marker_method"), "event_quality": quality.as_dict(), "notes": notes,
               "contacts": _contacts(events), "strides": list(table.rows), "summary": summary,
               "dropped": table.dropped, "cadence_unit": "steps/min"}
        if "feet" in events.meta:
            out["sole"] = events.meta["feet"]
        if comparison:
            out["comparison"] = comparison
        if implausible:
            out["implausible"] = implausible
        json.dump(_clean(out), sys.stdout, indent=1)
        print()
    else:
        _print_table(table, summary, notes, comparison, events)
    for p in implausible:
        print(f"gaitfit events: implausible (allowed): {p}", file=sys.stderr)
    return 1 if implausible else 0
