"""gaitfit demo: the whole path on the embedded sample (data/rbds_sample), into one folder.

1. the paper's laws next to a simulated runner's; a stick figure of a stride
2. a side-view video rendered from the real runner's markers, tracked back to markers;
   2b. markerless: BlazePose on a short real clip (data/sports2d_walk), an overlay frame
3. the personal fit of the three trials: profile file and report
4. the real runner's strides (events from the treadmill force and the foot markers)
   against the fitted laws and the paper's laws at the same belt speeds
5. a pulse log for a treadmill session
6. the fitted runner and the paper's runner replayed side by side from the same pulses
7. the same pulses in the browser viewer (a screenshot, where a browser is installed)
8. the product's own path: the three trials rendered with the landmark set, tracked with
   automatic labels, fitted from the video tracks and pulse logs alone, the video profile
   beside the lab-marker profile and the force plate, and replayed
"""
from __future__ import annotations

from pathlib import Path

HELP = ("run the whole path on the embedded sample: laws, real strides, pulses, fit, replay (MP4 + BVH), "
        "and the video-only fit")
DEMO_SPEEDS_MPS = (2.5, 3.5, 4.5)
DEMO_SEED = 1
SAMPLE_DIR = Path(__file__).resolve().parents[2] / "data" / "rbds_sample"
SAMPLE_TRIALS = {2.5: "RBDS0041runT252.txt", 3.5: "RBDS0041runT352.txt", 4.5: "RBDS0041runT452.txt"}
SAMPLE_FORCES = {2.5: "RBDS0041runT252forces.txt"}
SAMPLE_STATIC = "RBDS0041static.txt"
REPLAY_SPEED_MPS = 3.5
REPLAY_DURATION_S = 6.0
REPLAY_FPS = 60.0   # the replay command's --fps default (runtime.render.DEFAULT_FPS), as its help says
VIEWER_FREEZE_S = 2.0      # the viewer's screenshot: this far into the replayed log
VIDEO_SPEED_MPS = 2.5
VIDEO_SECONDS = 4.0
VIDEO_FPS = 60.0
VIDEO_FIT_SECONDS = 6.0


def add_arguments(p):
    from gaitfit.defaults import DEMO_OUT_DIR
    p.add_argument("--out", default=DEMO_OUT_DIR, help=f"output folder (default {DEMO_OUT_DIR}, git-ignored)")


def _heading(text: str):
    print(f"\n{text}\n")


def laws_table(runner, speeds) -> str:
    from gaitfit.model.laws import GaitLaws, gait_timing
    paper = GaitLaws()
    head = (f"{'speed':>6} | {'':8} {'stride m':>9} {'cycle s':>8} {'support s':>9} {'flight s':>8} "
            f"{'cadence steps/min':>17} {'duty':>5} {'closure s':>9}")
    lines = [head, "-" * len(head)]
    for v in speeds:
        for label, laws in (("paper", paper), ("runner", runner.laws)):
            t = gait_timing(laws, v, runner.body)
            lines.append(f"{v:6.2f} | {label:8} {float(t.stride_length_m):9.3f} {float(t.cycle_time_s):8.3f} "
                         f"{float(t.support_time_s):9.3f} {float(t.flight_time_s):8.3f} {float(t.cadence_spm):17.1f} "
                         f"{float(t.duty_factor):5.2f} {float(t.closure_error_s):9.3f}")
    return "\n".join(lines)


def stride_frames(seed: int, speed_mps: float, n: int = 8):
    """Sagittal model points [n, point, 2] at phases 0, 1/n, ... of one stride of the planted simulated
    runner (its markers: the stance foot on the belt, docs/simulation.md), and that runner."""
    import numpy as np

    from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run
    sim = simulate_run(sample_runner(seed, planted=True), SpeedSchedule.constant(speed_mps), duration_s=2.5, seed=seed,
                       plant_feet=True)
    t0, t1 = sim.events["R"]["strike_s"][1:3]
    times = t0 + (t1 - t0) * np.arange(n) / n
    m = sim.markers
    xy = np.stack([[np.interp(times, m.times_s, m.positions_m[:, j, d]) for d in (0, 1)] for j in range(len(m.names))])
    return np.transpose(xy, (2, 0, 1)), sim.runner


def stride_figure(seed: int, speed_mps, path: Path):
    from gaitfit.model.laws import gait_timing
    from gaitfit.plots.stick import save_stride_figure
    from gaitfit.model.skeleton import MODEL_POINTS

    frames, runner = stride_frames(seed, speed_mps)
    t = gait_timing(runner.laws, speed_mps, runner.body)
    title = (f"planted simulated runner at {speed_mps} m/s, one stride (phase 0 = right foot strike, step 1/8): "
             f"stride {float(t.stride_length_m):.2f} m, cadence {float(t.cadence_spm):.0f} steps/min")
    return save_stride_figure(path, frames, MODEL_POINTS, title=title, spacing_m=0.9)


def step_laws(out: Path):
    from gaitfit.model.laws import DEFAULT_NORMALIZATION
    from gaitfit.sim.simulate import sample_runner
    runner = sample_runner(DEMO_SEED)
    _heading(f"1. The paper's gait laws (eq 1-4, normalisation {DEFAULT_NORMALIZATION!r}) next to a simulated "
             f"runner (seed {DEMO_SEED}, height {float(runner.skeleton.height_m):.2f} m, "
             f"leg {float(runner.skeleton.leg_length_m):.2f} m):")
    print(laws_table(runner, DEMO_SPEEDS_MPS))
    print(f"\n   stick figure of one stride (the same runner, stance foot planted): "
          f"{stride_figure(DEMO_SEED, DEMO_SPEEDS_MPS[1], out / 'stride.png')}")
    return runner


def measured_strides(speed_mps: float):
    """Events and stride summary of one embedded trial (force events where the sample has forces)."""
    from gaitfit.events import detect_events, stride_table
    from gaitfit.intake.markers import load_markerset
    from gaitfit.io.rbds import load_rbds_forces, load_rbds_markers
    from gaitfit.intake.trials import FIT_MARKER_METHOD
    tracks = load_rbds_markers(SAMPLE_DIR / SAMPLE_TRIALS[speed_mps])
    forces = load_rbds_forces(SAMPLE_DIR / SAMPLE_FORCES[speed_mps]) if speed_mps in SAMPLE_FORCES else None
    events = detect_events(tracks, markerset=load_markerset("rbds"), belt_speed_mps=speed_mps, forces=forces,
                           marker_method=FIT_MARKER_METHOD)        # the strides the fit was given
    return events, stride_table(events).summary()


def step_real_strides(fitted):
    from gaitfit.model.laws import GaitLaws, gait_timing
    _heading("4. The real runner's strides (RBDS0041, 10 s per belt speed, CC BY 4.0) against the fitted laws "
             "and the paper's, at the same speeds (the paper's for the fitted leg length):")
    cols = ("cycle_time_s", "support_time_s", "flight_time_s", "cadence_spm")
    print(f"{'speed':>6} {'events':>8} | " + " ".join(f"{c:>22}" for c in cols))
    print(f"{'m/s':>6} {'':>8} | " + " ".join(f"{'real  fitted   paper':>22}" for _ in cols))
    for v in DEMO_SPEEDS_MPS:
        events, s = measured_strides(v)
        fit = gait_timing(fitted.laws, v, fitted.body)
        paper = gait_timing(GaitLaws(), v, fitted.body)
        cells = [f"{s[c]['mean']:6.3f} {float(getattr(fit, c)):7.3f} {float(getattr(paper, c)):7.3f}" for c in cols]
        print(f"{v:6.2f} {events.method:>8} | " + " ".join(f"{c:>22}" for c in cells))


def step_video(out: Path):
    import numpy as np

    from gaitfit.cli import main as cli
    from gaitfit.io.video_tracks import load_video_tracks
    video, stem = out / "video.avi", out / "video"
    trial = SAMPLE_DIR / SAMPLE_TRIALS[VIDEO_SPEED_MPS]
    _heading(f"2. Video: {VIDEO_SECONDS:g} s of the real {VIDEO_SPEED_MPS} m/s trial rendered at 1280x720, "
             f"{VIDEO_FPS:g} fps, then tracked:")
    for argv in (["render", str(trial), "--out", str(video), "--fps", str(VIDEO_FPS), "--seconds", str(VIDEO_SECONDS)],
                 ["track", str(video), "--markerset", "video_side", "--calibration", f"{stem}.camera.toml",
                  "--out", f"{stem}.tracks.csv", "--overlay", f"{stem}.overlay.avi"]):
        if cli(argv) != 0:
            raise RuntimeError(f"gaitfit {' '.join(argv)} failed")
    tracked, truth = load_video_tracks(f"{stem}.tracks.csv"), load_video_tracks(f"{stem}.truth.csv")
    err = np.linalg.norm(tracked.pixels - truth.select(tracked.names).pixels, axis=-1)
    print(f"   marker centres vs the renderer's truth: {np.sqrt(np.nanmean(err ** 2)):.3f} px RMS over "
          f"{np.isfinite(err).sum()} samples; overlay for a person to check: {stem}.overlay.avi")


def step_pulses(out: Path, runner):
    from gaitfit.io.pulselog import save_pulse_log
    from gaitfit.sim.simulate import SpeedSchedule, simulate_run
    from gaitfit.model.speed import analyse_log, summarise
    sim = simulate_run(runner, SpeedSchedule.constant(REPLAY_SPEED_MPS), duration_s=REPLAY_DURATION_S,
                       seed=DEMO_SEED, stance_slowdown=0.02)
    path = save_pulse_log(out / "pulses.csv", sim.pulses)
    _heading(f"5. A treadmill pulse log at {REPLAY_SPEED_MPS} m/s (simulated belt, 2% slowdown at mid-stance): {path}")
    s = summarise(analyse_log(sim.pulses))
    v = s["speed_mps"]
    print(f"   {s['pulses']} pulses over {s['duration_s']:.2f} s, {s['distance_m']:.2f} m; speed mean {v['mean']:.3f}, "
          f"min {v['min']:.3f}, max {v['max']:.3f} m/s (1 s windows); dropouts {s['dropouts']}")
    return sim.pulses


def step_fit(out: Path):
    from gaitfit.cli import main as cli
    from gaitfit.defaults import config_dir
    from gaitfit.io.profile_file import load_profile
    _heading("3. Personal fit of the three trials (eq 1-4, segment lengths, joint profiles; configs/fit.toml):")
    trials = []
    for v, name in SAMPLE_TRIALS.items():
        spec = str(SAMPLE_DIR / name)
        if v in SAMPLE_FORCES:
            spec += f",forces={SAMPLE_DIR / SAMPLE_FORCES[v]}"
        trials += ["--trial", spec]
    argv = ["fit", "--config", str(config_dir() / "fit.toml"), "--static", str(SAMPLE_DIR / SAMPLE_STATIC),
            *trials, "--name", "RBDS0041 (fitted)", "--out", str(out / "profile.json"), "--report", str(out / "report")]
    if cli(argv) != 0:
        raise RuntimeError("the demo's fit did not converge; see the message above")
    return load_profile(out / "profile.json")


def step_replay(out: Path, fitted, log):
    from gaitfit.model.profile import paper_default_profile
    from gaitfit.runtime.render import render_side_by_side, write_bvh
    paper = paper_default_profile(float(fitted.skeleton.height_m))
    mp4, summaries = render_side_by_side(fitted, paper, log, out / "replay.mp4",
                                         labels=[fitted.name, "paper default"], fps=REPLAY_FPS)
    bvh, _ = write_bvh(fitted, log, out / "replay.bvh", fps=2 * REPLAY_FPS)
    _heading(f"6. Replay from the same pulses: {fitted.name} beside the paper's default runner")
    print(f"   video: {mp4}\n   BVH:   {bvh}")
    return mp4, bvh


def _video_trial(out: Path, v: float) -> str:
    """Render one embedded trial with the landmark set, track it (automatic labels); a --trial spec."""
    from gaitfit.cli import main as cli
    from gaitfit.io.pulselog import save_pulse_log
    from gaitfit.vision.evaluate import belt_pulse_log
    stem = out / f"landmarks_{SAMPLE_TRIALS[v][:-4]}"
    for argv in (["render", str(SAMPLE_DIR / SAMPLE_TRIALS[v]), "--static", str(SAMPLE_DIR / SAMPLE_STATIC),
                  "--markerset", "video_sagittal", "--out", f"{stem}.avi", "--fps", str(VIDEO_FPS),
                  "--seconds", str(VIDEO_FIT_SECONDS)],
                 ["track", f"{stem}.avi", "--markerset", "video_sagittal", "--calibration", f"{stem}.camera.toml",
                  "--out", f"{stem}.tracks.csv"]):
        if cli(argv) != 0:
            raise RuntimeError(f"gaitfit {' '.join(argv)} failed")
    save_pulse_log(f"{stem}.pulses.csv", belt_pulse_log(v, VIDEO_FIT_SECONDS, seed=int(10 * v)))
    return f"{stem}.tracks.csv,pulses={stem}.pulses.csv"


def step_video_fit(out: Path, lab):
    from gaitfit.cli import main as cli
    from gaitfit.defaults import config_dir
    from gaitfit.io.profile_file import load_profile
    from gaitfit.model.laws import gait_timing
    _heading(f"8. Video only: each trial rendered with the landmark set (video_sagittal, {VIDEO_FIT_SECONDS:g} s, "
             f"{VIDEO_FPS:g} fps), tracked with automatic labels, fitted from the video tracks and pulse logs alone:")
    trials = [a for v in SAMPLE_TRIALS for a in ("--trial", _video_trial(out, v))]
    argv = ["fit", "--config", str(config_dir() / "fit.toml"), *trials, "--name", "RBDS0041 (video)",
            "--out", str(out / "video_profile.json")]
    if cli(argv) != 0:
        raise RuntimeError("the video fit did not converge; see the message above")
    video = load_profile(out / "video_profile.json")
    print(f"\n   {'coefficient':>11} {'video':>9} {'lab markers':>12}")
    cv, cl = video.laws.coefficients(), lab.laws.coefficients()
    for k in cv:
        print(f"   {k:>11} {float(cv[k]):9.4f} {float(cl.get(k, float('nan'))):12.4f}")
    events, s = measured_strides(2.5)
    print(f"\n   at 2.5 m/s ({events.method} events)   video   lab markers   measured")
    tv, tl = gait_timing(video.laws, 2.5, video.body), gait_timing(lab.laws, 2.5, lab.body)
    for c in ("cycle_time_s", "support_time_s", "flight_time_s"):
        print(f"   {c:>26} {float(getattr(tv, c)):7.3f} {float(getattr(tl, c)):13.3f} {s[c]['mean']:10.3f}")
    argv = ["replay", str(out / "video_profile.json"), "--pulses", str(out / "pulses.csv"),
            "--out", str(out / "video_replay.bvh")]
    if cli(argv) != 0:
        raise RuntimeError("the replay of the video profile failed")
    print(f"\n   video profile: {out / 'video_profile.json'}; its replay: {out / 'video_replay.bvh'}")
    return video


def step_viewer(out: Path, fitted, log):
    from gaitfit.model.profile import paper_default_profile
    from gaitfit.viewer.browser import screenshot_replay, unavailable_reason
    _heading("7. The same pulses in the browser viewer (gaitfit view):")
    why = unavailable_reason()
    if why:
        print(f"   skipped the viewer's screenshot: {why}")
        return None
    paper = paper_default_profile(float(fitted.skeleton.height_m))
    png = screenshot_replay([fitted, paper], [fitted.name, "paper default"], log, out / "viewer.png",
                            freeze_s=VIEWER_FREEZE_S)
    print(f"   screenshot at {VIEWER_FREEZE_S:g} s: {png}\n   live in a browser: gaitfit view {out / 'profile.json'} "
          f"--pulses {out / 'pulses.csv'}")
    return png


def run(args) -> int:
    from gaitfit.defaults import DEMO_OUT_DIR
    from gaitfit.atomic import FOLDER, check_outputs
    if args.out == DEMO_OUT_DIR:
        Path(DEMO_OUT_DIR).parent.mkdir(exist_ok=True)      # the git-ignored out/ of a fresh clone
    check_outputs(args, out=FOLDER)
    out = Path(args.out)
    out.mkdir(exist_ok=True)
    print(f"gaitfit demo -> {out}")
    runner = step_laws(out)
    step_video(out)
    from gaitfit.commands._demo_markerless import step_markerless
    step_markerless(out, _heading)
    fitted = step_fit(out)
    step_real_strides(fitted)
    log = step_pulses(out, runner)
    step_replay(out, fitted, log)
    step_viewer(out, fitted, log)
    step_video_fit(out, fitted)
    print(f"\ndone: everything is in {out}")
    return 0
