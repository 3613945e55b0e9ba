"""gaitfit simulate: a virtual treadmill runner with known parameters."""
from __future__ import annotations

from gaitfit.errors import InputError

HELP = "simulate a treadmill runner (or a cohort): pulse log, 3D/2D markers, true events and parameters"


def add_arguments(p):
    from gaitfit import defaults as d
    from gaitfit.checks import MAX_SPEED_MPS, number_in
    p.add_argument("--speed", type=number_in(0, MAX_SPEED_MPS, lo_open=True, unit="m/s"), help="constant belt speed in m/s")
    p.add_argument("--schedule", help="speed schedule 'T:V,T:V,...' (seconds:m/s), steps unless --ramp; "
                                      "e.g. 0:2.5,10:3.5,20:4.5")
    p.add_argument("--ramp", action="store_true", help="linear ramps between the schedule's points")
    p.add_argument("--duration", type=number_in(0, 3600, lo_open=True, unit="s"),
                   help=f"seconds of each trial (default {d.SIM_DURATION_S:g}; {d.COHORT_TRIAL_S:g} with --cohort)")
    p.add_argument("--seed", type=number_in(0, 2**32 - 1, kind=int), default=1,
                   help="random seed: same seed, same runner and files")
    p.add_argument("--delta-s", type=number_in(0, 1, lo_open=True, unit="m"), default=d.SIM_DELTA_S_M,
                   help=f"belt metres per pulse (default {d.SIM_DELTA_S_M})")
    p.add_argument("--jitter-ms", type=number_in(0, 100, unit="ms"), default=d.SIM_PULSE_JITTER_S * 1e3,
                   help="pulse timing jitter SD in ms")
    p.add_argument("--stance-slowdown", type=number_in(0, 0.5), default=0.0,
                   help="belt slowdown fraction at mid-stance (e.g. 0.03)")
    p.add_argument("--marker-noise-mm", type=number_in(0, 100, unit="mm"), default=0.0, help="marker noise SD in mm")
    p.add_argument("--marker-rate", type=number_in(1, 10000, unit="Hz"), default=d.SIM_MARKER_RATE_HZ,
                   help="marker sampling rate in Hz")
    p.add_argument("--paper-kinematics", action="store_true",
                   help="the runner of the paper's gait laws and gaitfit's default profile inside Table 1, exactly as "
                        "the fit's model draws it (its stance foot slides, so marker events on it are wrong); "
                        "default: a planted runner, whose stance foot stays on the belt and whose feet leave and meet "
                        "it as a real runner's (docs/simulation.md)")
    p.add_argument("--plant-feet", action="store_true", help="the planted runner (the default; kept for older scripts)")
    p.add_argument("--cohort", type=number_in(1, 100000, kind=int), metavar="N",
                   help="N runners from gaitfit.sim.cohort.POPULATION at 2-4 speeds each, a manifest for "
                        "`gaitfit batch` and the population truth (--speed/--schedule not used)")
    p.add_argument("--cohort-trials", default="2:4", metavar="MIN:MAX",
                   help="with --cohort: trials (distinct speeds) per runner, from MIN to MAX (default 2:4)")
    p.add_argument("--out", required=True, help="output folder")


def parse_schedule(text: str, ramp: bool):
    from gaitfit.sim.simulate import SpeedSchedule
    try:
        pairs = [tuple(map(float, item.split(":"))) for item in text.split(",")]
        times, speeds = zip(*pairs)
    except ValueError:
        raise InputError(f"--schedule {text!r}: expected 'T:V,T:V,...' with seconds and m/s, e.g. 0:2.5,10:3.5") from None
    return SpeedSchedule(tuple(times), tuple(speeds), ramp=ramp)


def run(args) -> int:
    from gaitfit import defaults as d
    from gaitfit.intake.simfiles import save_simulation, truth_dict
    from gaitfit.atomic import FOLDER, check_outputs
    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run

    if args.paper_kinematics and args.plant_feet:
        raise InputError("--plant-feet and --paper-kinematics exclude each other: the planted runner is the default")
    check_outputs(args, out=FOLDER)
    if args.cohort is not None:
        return run_cohort(args)
    args.duration = d.SIM_DURATION_S if args.duration is None else args.duration
    if (args.speed is None) == (args.schedule is None):
        raise InputError("give exactly one of --speed V or --schedule T:V,...")
    schedule = SpeedSchedule.constant(args.speed) if args.speed is not None else parse_schedule(args.schedule, args.ramp)
    plant = not args.paper_kinematics
    sim = simulate_run(sample_runner(args.seed, planted=plant), schedule, plant_feet=plant,
                       duration_s=args.duration, seed=args.seed,
                       delta_s_m=args.delta_s, marker_rate_hz=args.marker_rate, pulse_jitter_s=args.jitter_ms / 1e3,
                       stance_slowdown=args.stance_slowdown, marker_noise_m=args.marker_noise_mm / 1e3)
    from gaitfit.atomic import atomic_folder
    with atomic_folder(args.out) as tmp:              # whole or not at all (Ctrl-C leaves nothing)
        save_simulation(tmp, sim)
    out = args.out
    truth = truth_dict(sim)
    print(f"simulated {args.duration:g} s, {sim.pulses.n_pulses} pulses, {sim.markers.n_frames} marker frames -> {out}")
    for t in truth["timing"]:
        print(f"  {t['speed_mps']:.2f} m/s: stride {t['stride_length_m']:.3f} m, cycle {t['cycle_time_s']:.3f} s, "
              f"support {t['support_time_s']:.3f} s, flight {t['flight_time_s']:.3f} s, cadence {t['cadence_spm']:.1f} steps/min")
    return 0


def parse_trial_range(text: str) -> dict:
    lo, _, hi = text.partition(":")
    try:
        lo, hi = int(lo), int(hi or lo)
    except ValueError:
        raise InputError(f"--cohort-trials {text!r}: expected MIN:MAX, e.g. 2:4") from None
    if not 1 <= lo <= hi <= 5:
        raise InputError(f"--cohort-trials {text!r}: need 1 <= MIN <= MAX <= 5 (the population has 5 speeds)")
    return {"min_trials": lo, "max_trials": hi}


def run_cohort(args) -> int:
    from gaitfit import defaults as d
    from gaitfit.intake.cohort_files import runner_truth
    from gaitfit.sim.cohort import POPULATION, draw_cohort, simulate_trials
    from gaitfit.intake.cohort_files import save_cohort_index, save_cohort_runner

    if args.speed is not None or args.schedule is not None:
        raise InputError("--cohort draws each runner's speeds: leave out --speed and --schedule")
    if args.cohort < 1:
        raise InputError(f"--cohort N needs N >= 1, found {args.cohort}")
    overrides = {"marker_noise_m": args.marker_noise_mm / 1e3} if args.marker_noise_mm else {}
    overrides |= parse_trial_range(args.cohort_trials)
    pop = POPULATION.with_overrides(duration_s=args.duration or d.COHORT_TRIAL_S, **overrides)
    from gaitfit.atomic import atomic_folder
    rows, truths = [], []
    with atomic_folder(args.out) as tmp:              # whole or not at all (Ctrl-C leaves nothing)
        for cr in draw_cohort(args.cohort, args.seed, pop):
            rows.append(save_cohort_runner(tmp, cr, simulate_trials(cr, pop, marker_rate_hz=args.marker_rate)))
            truths.append(runner_truth(cr))
        save_cohort_index(tmp, rows, truths, pop, seed=args.seed)
    out = f"{args.out}/manifest.toml"
    n_trials = sum(len(r["trials"]) for r in rows)
    print(f"simulated {len(rows)} runners, {n_trials} trials of {pop.params['duration_s']:g} s -> {out}")
    return 0
