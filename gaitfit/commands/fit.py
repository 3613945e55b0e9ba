"""gaitfit fit: personalise the gait laws, skeleton and joint profiles of one runner.

--trial MARKERS[,pulses=LOG|,belt_speed=V][,forces=FILE][,events=CSV]   (repeat per trial)

MARKERS: an rbds .txt, a gaitfit markers CSV (model point names, as `gaitfit simulate`
writes), TRC/C3D, a video tracks CSV of `gaitfit track` (plane metres; markerset=NAME
names its video marker set, default video_sagittal), or a video file with
markerset=NAME,calibration=CAL (tracked first, labels from the template). Lab markers
become model points through the marker set (--markerset, default: the configured set the
marker names fit) and the standing trial (--static). Events come from events=CSV
(foot,event,t_s), else from forces=FILE (vertical force; rbds text or a C3D with plates),
else from the foot markers. The belt: pulses=LOG (same clock as the markers) or belt_speed=V (m/s; rbds file
names T252/T352/T452 give it).
"""
from __future__ import annotations

import sys
from pathlib import Path

from gaitfit.intake.trials import (  # noqa: F401  (moved to io; names kept here for callers)
    TRIAL_KEYS, VIDEO_SUFFIXES, check_given_speed, load_fit_config, load_trial, parse_trial)

HELP = "fit a runner's gait laws (eq 1-4), skeleton and joint profiles to marker tracks, events and pulses"


def add_arguments(p):
    from gaitfit.checks import number_in
    p.add_argument("--trial", action="append", required=True, metavar="MARKERS[,key=value...]",
                   help="one trial: MARKERS[,pulses=LOG|,belt_speed=V][,forces=FILE][,events=CSV]; or video "
                        "TRACKS.csv[,markerset=NAME],pulses=LOG; or VIDEO,markerset=NAME,calibration=CAL,pulses=LOG; "
                        "repeat per trial")
    p.add_argument("--static", help="standing calibration trial (needed for lab marker sets with joint centres)")
    p.add_argument("--markerset", help="marker set name or .toml (default: detected from the marker names)")
    p.add_argument("--trust-belt-speed", action="store_true",
                   help="use a given belt speed even when the stance feet show one more than 15 %% off")
    p.add_argument("--config", help="fit settings TOML with a [fit] table (e.g. configs/fit.toml: lab trials); "
                                    "default: the FitSettings defaults")
    p.add_argument("--normalization", choices=("si", "leg", "height", "froude"), help="normalisation of eq 1 V_R")
    p.add_argument("--harmonics", type=number_in(1, 20, kind=int), help="Fourier harmonics of the joint profiles")
    p.add_argument("--law-form", metavar="NAME|auto",
                   help="eq 1's form: power (the paper's, default), saturating, ...; auto: fit each and keep the "
                        "lowest AIC (the comparison goes into the profile)")
    p.add_argument("--timing-form", metavar="NAME|auto",
                   help="eq 3-4's form: linear_in_cycle (the paper's, default), inverse_speed (t = k / V_R + t0), "
                        "or SUPPORT+FLIGHT such as inverse_speed+step_closure (flight = T_c / 2 - support); "
                        "auto: the paper's unless a lack-of-fit test on the trials' mean support and flight times "
                        "rejects it, then the speed form with the closure for flight unless the means reject the "
                        "closure (the tests go into the profile)")
    p.add_argument("--sides", choices=("symmetric", "asymmetric", "auto"),
                   help="symmetric: both legs one joint profile and one set of lengths (default); asymmetric: each "
                        "leg its own; auto: fit both and keep the lower AIC (the comparison and each side's knee, "
                        "ankle and foot strike angle with 95 %% intervals go into the profile)")
    p.add_argument("--name", default="runner", help="runner name in the profile")
    p.add_argument("--out", required=True, help="profile file to write (JSON)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--report", help="also write the report figures to this folder")
    p.add_argument("--no-compile-cache", action="store_true",
                   help="do not use JAX's persistent compilation cache (default: in the user's cache folder, "
                        "or $GAITFIT_COMPILE_CACHE; 'off' there turns it off too)")
    p.add_argument("--allow-implausible", action="store_true",
                   help="fit events that fail the plausibility checks (duty factor, stride count, cycle-time scatter, "
                        "alternation, force file vs markers); the profile records that and why")


def clock_offsets(result) -> dict:
    """Per trial with a fitted clock offset: the pulses' clock minus the video's (s), with its 95 % interval."""
    import numpy as np
    out = {}
    for k, t in enumerate(result.trials):
        name = f"{t['name']}.clock_s"
        if name in result.free_names:
            i = result.free_names.index(name)
            v, se = -float(result.params.clock_s[k]), float(np.sqrt(max(result.cov[i, i], 0.0)))
            out[t["name"]] = {"offset_s": v, "ci95": [v - 1.96 * se, v + 1.96 * se]}
    return out


def load_settings(args):
    """FitSettings: the defaults, the --config file's [fit] table over them, the options over both;
    a bad value's error names the file or the option."""
    from gaitfit.fit import settings_from_dict
    from gaitfit.fit import AUTO_FORM
    settings = settings_from_dict(load_fit_config(args.config), where=f"{args.config}: [fit]")
    form = None if getattr(args, "law_form", None) in (None, AUTO_FORM) else args.law_form
    timing = None if getattr(args, "timing_form", None) in (None, AUTO_FORM) else args.timing_form
    for key, option, value in (("normalization", "--normalization", args.normalization),
                               ("n_harmonics", "--harmonics", args.harmonics), ("law_form", "--law-form", form),
                               ("timing_form", "--timing-form", timing), ("sides", "--sides", getattr(args, "sides", None))):
        if value is not None:
            settings = settings_from_dict({**settings.to_dict(), key: value}, where=option)
    return settings


def _input_problems(trials) -> list[str]:
    """Marker clocks and pulse logs against the table of plausible ranges (gaitfit.checks.PLAUSIBLE)."""
    from gaitfit.checks import marker_problems, pulse_log_problems
    out = []
    for t in trials:
        out += marker_problems(t.tracks, t.sources.get("markers", t.name))
        if t.pulses is not None:
            out += pulse_log_problems(t.pulses, t.sources.get("pulses", t.name))
    return out


def _plausible_or_allowed(problems: list[str], allowed: list | None, what: str) -> None:
    """InputError (exit 2) listing `problems`, unless --allow-implausible (`allowed` is a list): then
    they are recorded there (the profile's provenance, exit 1)."""
    if not problems:
        return
    if allowed is None:
        from gaitfit.errors import InputError
        raise InputError(f"{what}: not a plausible runner's:\n" + "\n".join(f"  * {p}" for p in problems)
                         + "\n(--allow-implausible writes the profile anyway, records why, and exits 1)")
    allowed.extend(problems)


def _write_results(args, profile, *, trusted: bool) -> list[tuple[str, str]]:
    """The profile and the report folder, each whole or not at all (gaitfit.atomic). An untrusted
    result (exit 1) does not destroy earlier ones: they are moved aside first; returns [(old, aside)]."""
    from gaitfit.atomic import atomic_folder, keep_previous
    from gaitfit.io.profile_file import save_profile
    kept = []
    if args.report:
        from gaitfit.plots.report import write_report
        with atomic_folder(args.report) as tmp:       # renamed in once every figure is made
            write_report(profile, tmp)
            if not trusted and Path(args.report).is_dir() and any(Path(args.report).iterdir()):
                kept.append((args.report, keep_previous(args.report)))
    if not trusted and Path(args.out).exists():
        kept.append((args.out, keep_previous(args.out)))
    save_profile(args.out, profile)
    return kept


def run(args) -> int:
    import json

    from gaitfit.compile_cache import enable_compile_cache
    from gaitfit.fit import fit_choosing_forms
    from gaitfit.fit import fit_json, result_to_profile
    from gaitfit.intake.markers import load_markers
    from gaitfit.provenance import provenance_inputs
    from gaitfit.timing import CompileTimer

    from gaitfit.atomic import FOLDER, check_outputs
    check_outputs(args, out=(".json",), report=FOLDER)
    enable_compile_cache(enabled=not args.no_compile_cache)
    settings = load_settings(args)
    static = load_markers(args.static) if args.static else None
    allowed = [] if args.allow_implausible else None
    loaded = [load_trial(s, markerset_name=args.markerset, static=static, trust_belt_speed=args.trust_belt_speed,
                         allowed_problems=allowed) for s in args.trial]
    trials = [t for t, _ in loaded]
    _plausible_or_allowed(_input_problems(trials), allowed, "the trials")
    from gaitfit.fit import AUTO_FORM, AUTO_FORM_KEYS
    auto = tuple(k for k in AUTO_FORM_KEYS if getattr(args, k, None) == AUTO_FORM)
    with CompileTimer() as timer:
        result, comparison, timing_test = fit_choosing_forms(trials, settings, auto)
    files = [p for t in trials for p in t.sources.values()] + ([args.static] if args.static else [])
    profile = result_to_profile(result, name=args.name, inputs=provenance_inputs(files),
                                event_methods=[m for _, m in loaded],
                                law_form_comparison=comparison, timing_form_choice=timing_test)
    from gaitfit.io.profile_checks import profile_problems
    _plausible_or_allowed([f"{args.out}: {p}" for p in profile_problems(profile)], allowed, "the fitted profile")
    if allowed:
        profile.provenance["implausible_events_allowed"] = allowed
    kept = _write_results(args, profile, trusted=result.status == "ok" and not allowed)
    out = args.out
    clocks = clock_offsets(result)
    if args.json:
        print(json.dumps({**fit_json(result), "timings": timer.as_dict(),
                          **({"clock_offsets": clocks} if clocks else {})}, indent=2))
    else:
        print(f"fit {result.status}: {result.message}\nprofile -> {out}")
        if timing_test is not None:
            print(f"  eq 3-4 form by lack of fit: {timing_test.summary()}")
        if comparison:
            print(f"  eq 1 form by AIC: {comparison['chosen']} (" + ", ".join(
                f"{k} {v['delta_aic']:+.1f}" for k, v in comparison["forms"].items()) + ")")
        print(f"  {timer.total_s:.2f} s: compile {timer.compile_s:.2f} s, solve {timer.solve_s:.2f} s")
        for t in fit_json(result)["trials"]:
            p = t["predicted"]
            print(f"  {t['name']}: {p['speed_mps']:.2f} m/s stride {p['stride_length_m']:.3f} m, cycle "
                  f"{p['cycle_time_s']:.3f} s, support {p['support_time_s']:.3f} s, flight {p['flight_time_s']:.3f} s, "
                  f"cadence {p['cadence_spm']:.1f} steps/min; marker RMSE {1000 * t['marker_rmse_m']:.1f} mm")
        for name, c in clocks.items():
            print(f"  {name}: pulse clock - video clock {1000 * c['offset_s']:+.1f} ms "
                  f"(95% {1000 * c['ci95'][0]:+.1f} to {1000 * c['ci95'][1]:+.1f} ms)")
    for p in allowed or ():
        print(f"warning: implausible events fitted (--allow-implausible): {p}", file=sys.stderr)
    if result.status != "ok":       # exit 1: what went wrong and what to do, where errors go
        print(f"gaitfit fit: {result.status}: {result.message} (the profile is written: {out})", file=sys.stderr)
    for old, aside in kept:
        print(f"gaitfit fit: the result is untrusted, so the previous {old} is kept as {aside}", file=sys.stderr)
    return 0 if result.status == "ok" and not allowed else 1
