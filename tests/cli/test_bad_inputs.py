"""Bad and awkward input across the commands: a clear one-line-or-more error naming the file or
option, the documented exit code, no traceback, and never exit 0 with a wrong answer.

Runs the CLI in-process (cli.main) for speed; argparse refusals arrive as SystemExit(2).
Every case fails before any fit or render work, so the whole table takes seconds.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.io.profile_file import profile_to_dict
from gaitfit.model.profile import paper_default_profile

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "rbds"
RBDS = next((p for p in (Path("data/rbds"), SHARED) if (p / "RBDS0041runT252.txt").exists()), SHARED)
needs_rbds = pytest.mark.skipif(not (RBDS / "RBDS0041runT252.txt").exists(), reason="rbds sample not found")


def run_cli(argv, capsys):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err


# profiles with the law forms that landed after the issue (gaitfit.model.laws: InverseSpeed, StepClosure, the
# saturating eq 1): each form's outputs are checked over the profile's speeds (2-6 m/s without fitted trials)
FORM_PROFILES = {
    # support = leg x (k / V_R + t0) falls below 0 as the speed rises
    "speed_form_negative_support": {"support": {"form": "inverse_speed", "k": 0.5, "t0": -0.2}},
    # flight = T_c / 2 - support: a support longer than half the cycle is a double support beyond the margin
    "closure_negative_flight": {"support": {"form": "inverse_speed", "k": 2.5, "t0": 0.2},
                                "flight": {"form": "step_closure"}},
    "saturating_negative_v_sat": {"stride": {"form": "saturating", "a": 2.0, "b": 0.8, "v_sat": -1.0}},
    "unknown_form": {"support": {"form": "inverse_sped", "k": 0.9, "t0": 0.0}},
    "flight_only_form_as_support": {"support": {"form": "step_closure"}},
    "timing_form_as_stride": {"stride": {"form": "inverse_speed", "k": 1.0, "t0": 0.1}},
    "missing_coefficient": {"support": {"form": "inverse_speed", "k": 0.9}},
    "coefficient_of_another_form": {"support": {"form": "inverse_speed", "k": 0.9, "t0": 0.0, "per_cycle": 0.04}},
    "coefficient_not_a_number": {"support": {"form": "inverse_speed", "k": "0.9", "t0": 0.0}},
}
# [fit] tables with values of the wrong kind or outside their range (the stance term's key included)
CONFIGS = {"stance_negative": "stance_sd_mps = -0.03", "stance_string": 'stance_sd_mps = "0.03"',
           "rate_string": 'fit_rate_hz = "25"', "drift_negative": "drift_per_s = -1.0",
           "cadence_sd_negative": "trial_cadence_sd = -0.05", "harmonics_float": "n_harmonics = 2.5",
           "timing_form_unknown": 'timing_form = "bogus"', "law_prior_unknown": "law_prior_sd = {zz = 1.0}",
           "law_prior_zero": "law_prior_sd = {support_k = 0.0}", "flag_string": 'speed_dependent_profile = "yes"',
           "gearing_unknown": 'speed_slope_gearing = "cadence"'}


@pytest.fixture(scope="module")
def w(tmp_path_factory):
    """A folder with a short simulated run (the paper's kinematics, whose stance foot slides: the issue's
    silent wrong events), profiles good and bad, and files that are not UTF-8."""
    d = tmp_path_factory.mktemp("bad")
    assert main(["simulate", "--speed", "3", "--duration", "4", "--marker-noise-mm", "2", "--paper-kinematics",
                 "--out", str(d / "sim")]) == 0
    good = profile_to_dict(paper_default_profile())
    laws = good["laws"]
    variants = {"good": {}, "neg_support": {"laws": {**laws, "support": {**laws["support"], "per_cycle": -5.0}}},
                "thigh": {"skeleton": {**good["skeleton"], "lengths_m": {**good["skeleton"]["lengths_m"], "r_thigh": 1e6}}},
                "v99": {"fit": {"fit_format_version": 99}},
                **{name: {"laws": {**laws, **change}} for name, change in FORM_PROFILES.items()}}
    for name, change in variants.items():
        (d / f"{name}.json").write_text(json.dumps({**good, **change}))
    (d / "latin1.json").write_bytes(json.dumps(good).encode().replace(b'"paper default"', b'"caf\xe9"'))
    (d / "latin1_events.csv").write_bytes(b"foot,event,t_s\nR,strike,0.1\xe9\n")
    (d / "latin1.toml").write_bytes(b"[fit]\n# r\xe9glages\n")
    (d / "latin1_labels.csv").write_bytes(b"marker,frame,x_px,y_px\nR.kn\xe9e,0,1,2\n")
    for name, text in CONFIGS.items():
        (d / f"{name}.toml").write_text(f"[fit]\n{text}\n")
    (d / "existing.txt").write_text("keep me\n")
    (d / "folder").mkdir()
    return d


@pytest.fixture(scope="module")
def video(w):
    out = w / "tiny.avi"
    assert main(["render", str(w / "sim" / "markers3d.csv"), "--out", str(out), "--size", "160x120",
                 "--seconds", "0.3", "--markerset", "all"]) == 0
    return out


@pytest.fixture(scope="module")
def one_foot_nan(tmp_path_factory):
    """The real running trial with the left foot's markers deleted, as TRC."""
    from gaitfit.intake.markers import load_markers, load_markerset
    from gaitfit.io.trc import save_trc
    tracks = load_markers(RBDS / "RBDS0041runT252.txt")
    ms = load_markerset("rbds")
    pos = tracks.positions_m.copy()
    for n in [n for g in ms.foot_markers("L") for n in g]:
        pos[:, tracks.index(n), :] = np.nan
    out = tmp_path_factory.mktemp("nan") / "RBDS0041runT252_nofoot.trc"
    save_trc(out, type(tracks)(times_s=tracks.times_s, positions_m=pos, names=tracks.names, rate_hz=tracks.rate_hz,
                               source=str(out)))
    return out


def sim(w, name):
    return w / "sim" / name


# (id, argv(w) -> list, exit code, strings that must all appear in stderr)
CASES = [
    # events that are wrong must not pass with exit 0
    ("events-belt-40pct-high-sim", lambda w: ["events", sim(w, "markers3d.csv"), "--belt-speed", "4.5"], 2,
     ["markers3d.csv", "implausible", "belt speed"]),
    ("fit-no-events-wrong-belt", lambda w: ["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=4.5",
                                            "--out", w / "p.json"], 2, ["markers2d.csv", "implausible"]),
    ("fit-belt-speed-out-of-range", lambda w: ["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=100",
                                               "--out", w / "p.json"], 2, ["belt_speed=", "(0, 12.5] m/s"]),
    ("events-belt-speed-out-of-range", lambda w: ["events", sim(w, "markers3d.csv"), "--belt-speed", "300"], 2,
     ["--belt-speed", "(0, 12.5] m/s"]),
    # profiles that describe no runner
    ("replay-negative-support", lambda w: ["replay", w / "neg_support.json", "--pulses", sim(w, "pulses.csv"),
                                           "--out", w / "r.csv"], 2, ["neg_support.json", "support time"]),
    ("report-km-thigh", lambda w: ["report", w / "thigh.json", "--out", w / "rep"], 2, ["thigh.json", "r_thigh"]),
    ("replay-km-thigh", lambda w: ["replay", w / "thigh.json", "--pulses", sim(w, "pulses.csv"), "--out", w / "r.csv"],
     2, ["thigh.json", "stride length"]),
    ("report-fit-format-99", lambda w: ["report", w / "v99.json", "--out", w / "rep"], 2,
     ["v99.json", "fit_format_version = 99"]),
    # former tracebacks
    ("report-out-onto-profile", lambda w: ["report", w / "good.json", "--out", w / "good.json"], 2,
     ["--out", "good.json", "existing file"]),
    ("simulate-out-existing-file", lambda w: ["simulate", "--speed", "3", "--duration", "1", "--out", w / "existing.txt"],
     2, ["--out", "existing.txt"]),
    ("fit-report-existing-file", lambda w: ["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3,"
                                            f"events={sim(w, 'events.csv')}", "--out", w / "p.json",
                                            "--report", w / "existing.txt"], 2, ["--report", "existing.txt"]),
    ("simulate-marker-rate-zero", lambda w: ["simulate", "--speed", "3", "--marker-rate", "0", "--out", w / "s0"], 2,
     ["--marker-rate", "[1, 10000] Hz"]),
    # files that are not UTF-8
    ("profile-not-utf8", lambda w: ["report", w / "latin1.json", "--out", w / "rep"], 2, ["latin1.json", "UTF-8"]),
    ("config-not-utf8", lambda w: ["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3", "--config",
                                   w / "latin1.toml", "--out", w / "p.json"], 2, ["latin1.toml", "line 2", "UTF-8"]),
    ("events-csv-not-utf8", lambda w: ["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3,"
                                       f"events={w / 'latin1_events.csv'}", "--out", w / "p.json"], 2,
     ["latin1_events.csv", "line 2", "UTF-8"]),
    # output paths checked before the work
    ("render-wrong-extension", lambda w: ["render", sim(w, "markers3d.csv"), "--out", w / "v.mp4"], 2, ["--out", ".avi"]),
    ("replay-wrong-extension", lambda w: ["replay", "--pulses", sim(w, "pulses.csv"), "--out", w / "r.avi"], 2,
     ["--out", ".mp4"]),
    ("fit-out-wrong-extension", lambda w: ["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3",
                                           "--out", w / "p.txt"], 2, ["--out", ".json"]),
    ("fit-out-is-folder", lambda w: ["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3",
                                     "--out", w / "folder"], 2, ["--out", "folder"]),
    ("events-csv-is-folder", lambda w: ["events", sim(w, "markers3d.csv"), "--belt-speed", "3", "--csv", w / "folder"],
     2, ["--csv", "folder"]),
    ("out-deep-missing-folder", lambda w: ["simulate", "--speed", "3", "--duration", "1", "--out", w / "a" / "b" / "c"],
     2, ["--out", "does not exist", "last folder level"]),
    ("replay-metrics-wrong-extension", lambda w: ["replay", "--pulses", sim(w, "pulses.csv"), "--out", w / "r.csv",
                                                  "--metrics-json", w / "m.txt"], 2, ["--metrics-json", ".json"]),
    ("replay-fps-zero", lambda w: ["replay", "--pulses", sim(w, "pulses.csv"), "--out", w / "r.csv", "--fps", "0"], 2,
     ["--fps", "(0, 1000] frames/s"]),
    # the first case: the paper-kinematics runner's markers at its true belt speed (its stance foot slides)
    ("events-sliding-sim", lambda w: ["events", sim(w, "markers3d.csv"), "--belt-speed", "3"], 2,
     ["markers3d.csv", "duty factor"]),
    ("fit-no-events-sliding-sim", lambda w: ["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3",
                                             "--out", w / "p.json"], 2, ["markers2d.csv", "duty factor"]),
    ("report-negative-support", lambda w: ["report", w / "neg_support.json", "--out", w / "rep"], 2,
     ["neg_support.json", "support time"]),
    ("replay-fit-format-99", lambda w: ["replay", w / "v99.json", "--pulses", sim(w, "pulses.csv"), "--out", w / "r.csv"],
     2, ["v99.json", "fit_format_version = 99"]),
    # profiles with the new law forms: each form's outputs over the speed range, the form's name and coefficients
    ("replay-speed-form-negative-support", lambda w: ["replay", w / "speed_form_negative_support.json", "--pulses",
                                                      sim(w, "pulses.csv"), "--out", w / "r.csv"], 2,
     ["speed_form_negative_support.json", "support time", "> 0 s"]),
    ("report-closure-negative-flight", lambda w: ["report", w / "closure_negative_flight.json", "--out", w / "rep"], 2,
     ["closure_negative_flight.json", "flight time", "[-0.05, inf] s"]),
    ("replay-saturating-negative-v-sat", lambda w: ["replay", w / "saturating_negative_v_sat.json", "--pulses",
                                                    sim(w, "pulses.csv"), "--out", w / "r.csv"], 2,
     ["saturating_negative_v_sat.json", "stride length nan"]),
    ("replay-unknown-form", lambda w: ["replay", w / "unknown_form.json", "--pulses", sim(w, "pulses.csv"),
                                       "--out", w / "r.csv"], 2,
     ["unknown_form.json", "laws.support.form = 'inverse_sped'", "inverse_speed", "linear_in_cycle"]),
    ("replay-flight-only-form-as-support", lambda w: ["replay", w / "flight_only_form_as_support.json", "--pulses",
                                                      sim(w, "pulses.csv"), "--out", w / "r.csv"], 2,
     ["flight_only_form_as_support.json", "step_closure", "flight-only"]),
    ("report-timing-form-as-stride", lambda w: ["report", w / "timing_form_as_stride.json", "--out", w / "rep"], 2,
     ["timing_form_as_stride.json", "laws.stride.form", "power", "saturating"]),
    ("replay-missing-coefficient", lambda w: ["replay", w / "missing_coefficient.json", "--pulses", sim(w, "pulses.csv"),
                                              "--out", w / "r.csv"], 2, ["missing_coefficient.json", "laws.support.'t0'"]),
    ("replay-coefficient-of-another-form", lambda w: ["replay", w / "coefficient_of_another_form.json", "--pulses",
                                                      sim(w, "pulses.csv"), "--out", w / "r.csv"], 2,
     ["coefficient_of_another_form.json", "per_cycle", "inverse_speed", "'k', 't0'"]),
    ("replay-coefficient-not-a-number", lambda w: ["replay", w / "coefficient_not_a_number.json", "--pulses",
                                                   sim(w, "pulses.csv"), "--out", w / "r.csv"], 2,
     ["coefficient_not_a_number.json", "laws.support.'k'", "float"]),
    # the fit's form options and settings: the option or the config file named, with what is allowed
    *[(f"fit-{opt.lstrip('-')}-{val or 'empty'}", lambda w, opt=opt, val=val: [
        "fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3,events={sim(w, 'events.csv')}", opt, val,
        "--out", w / "p.json"], 2, [opt, repr(val), *allowed]) for opt, val, allowed in [
        ("--timing-form", "bogus", ["linear_in_cycle", "inverse_speed+step_closure"]),
        ("--timing-form", "step_closure", ["(both roles)", "SUPPORT+FLIGHT"]),     # flight-only, not for eq 3
        ("--timing-form", "step_closure+inverse_speed", ["inverse_speed+step_closure"]),
        ("--timing-form", "inverse_speed+bogus", ["inverse_speed+step_closure"]),
        ("--timing-form", "", ["linear_in_cycle"]),
        ("--law-form", "bogus", ["power", "saturating"]),
        ("--law-form", "inverse_speed", ["power", "saturating"]),                  # a timing form is not eq 1
    ]],
    *[(f"fit-config-{name}", lambda w, name=name: [
        "fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3,events={sim(w, 'events.csv')}",
        "--config", w / f"{name}.toml", "--out", w / "p.json"], 2, [f"{name}.toml", *needles]) for name, needles in [
        ("stance_negative", ["stance_sd_mps = -0.03", "[0, inf)", "0 = no stance term"]),
        ("stance_string", ["stance_sd_mps = '0.03'", "expected float"]),
        ("rate_string", ["fit_rate_hz = '25'", "expected float"]),
        ("drift_negative", ["drift_per_s = -1.0", "[0, inf)"]),
        ("cadence_sd_negative", ["trial_cadence_sd = -0.05", "[0, 1]"]),
        ("harmonics_float", ["n_harmonics = 2.5", "expected int"]),
        ("timing_form_unknown", ["timing_form = 'bogus'", "inverse_speed+step_closure"]),
        ("law_prior_unknown", ["law_prior_sd.zz", "support_k"]),
        ("law_prior_zero", ["law_prior_sd.support_k = 0.0", "(0, inf)"]),
        ("flag_string", ["speed_dependent_profile = 'yes'", "expected bool"]),
        ("gearing_unknown", ["speed_slope_gearing = 'cadence'", "stride_length", "speed"]),
    ]],
    # calibrate, live, record, defaults, batch: output paths before the work (no video, device or results needed)
    ("calibrate-out-wrong-extension", lambda w: ["calibrate", "intrinsics", w / "no-video.avi", "--out", w / "c.txt"], 2,
     ["--out", ".toml"]),
    ("calibrate-out-deep-missing-folder", lambda w: ["calibrate", "intrinsics", w / "no-video.avi",
                                                     "--out", w / "q" / "r" / "c.toml"], 2, ["--out", "does not exist"]),
    ("calibrate-plane-out-is-folder", lambda w: ["calibrate", "plane", w / "no-calib.toml", "--two-points", "1,2", "3,4",
                                                 "--distance-m", "1", "--out", w / "folder"], 2, ["--out", "folder"]),
    ("calibrate-plane-in-place-wrong-extension", lambda w: ["calibrate", "plane", w / "existing.txt", "--two-points",
                                                            "1,2", "3,4", "--distance-m", "1"], 2,
     ["calibration", "existing.txt", ".toml"]),
    ("live-out-wrong-extension", lambda w: ["live", "--replay-reports", w / "no-reports.txt", "--out", w / "s.avi"], 2,
     ["--out", ".mp4"]),
    ("live-metrics-wrong-extension", lambda w: ["live", "--replay-reports", w / "no-reports.txt",
                                                "--metrics-json", w / "m.txt"], 2, ["--metrics-json", ".json"]),
    ("live-out-deep-missing-folder", lambda w: ["live", "--replay-reports", w / "no-reports.txt",
                                                "--out", w / "q" / "r" / "s.csv"], 2, ["--out", "does not exist"]),
    ("record-out-deep-missing-folder", lambda w: ["record", "--replay-reports", w / "no-reports.txt",
                                                  "--out", w / "q" / "r" / "p.csv"], 2, ["--out", "does not exist"]),
    ("record-save-reports-is-folder", lambda w: ["record", "--replay-reports", w / "no-reports.txt", "--out",
                                                 w / "p_unused.csv", "--save-reports", w / "folder"], 2,
     ["--save-reports", "folder"]),
    ("defaults-out-wrong-extension", lambda w: ["defaults", w / "no-results", "--out", w / "d.txt"], 2, ["--out", ".json"]),
    ("demo-out-existing-file", lambda w: ["demo", "--out", w / "existing.txt"], 2, ["--out", "existing.txt", "existing file"]),
    ("batch-out-existing-file", lambda w: ["batch", w / "no-manifest.csv", "--out", w / "existing.txt"], 2,
     ["--out", "existing.txt", "existing file"]),
    # numeric options: argparse names the option and its range
    *[(f"{argv[0]}-{argv[-2].lstrip('-')}-{argv[-1]}", lambda w, argv=argv: argv, 2, [argv[-2], rng]) for argv, rng in [
        (["calibrate", "intrinsics", "v.avi", "--out", "c.toml", "--square-m", "0"], "(0, 1] m"),
        (["calibrate", "intrinsics", "v.avi", "--out", "c.toml", "--every", "0"], "[1, 100000]"),
        (["calibrate", "plane", "c.toml", "--two-points", "1,2", "3,4", "--distance-m", "-1"], "(0, 100] m"),
        (["calibrate", "plane", "c.toml", "--charuco-image", "i.png", "--marker-m", "0"], "(0, 1] m"),
        (["live", "--duration", "0"], "(0, 86400] s"),
        (["live", "--progress-interval", "0"], "(0, 3600] s"),
        (["record", "--out", "p.csv", "--duration", "-1"], "(0, 86400] s"),
        (["replay", "--pulses", "p.csv", "--out", "r.csv", "--pulses-per-keyframe", "0"], "[1, 10000]"),
        (["replay", "--pulses", "p.csv", "--out", "r.csv", "--keyframes-per-stride", "0"], "[1, 10000]"),
        (["replay", "--pulses", "p.csv", "--out", "r.csv", "--speedup", "0"], "(0, 1000]"),
        (["render", "m.csv", "--out", "v.avi", "--fps", "0"], "(0, 1000] frames/s"),
        (["render", "m.csv", "--out", "v.avi", "--seconds", "0"], "(0, 3600] s"),
        (["render", "m.csv", "--out", "v.avi", "--seed", "-1"], "[0, 4294967295]"),
        (["fit", "--trial", "m.csv", "--out", "p.json", "--harmonics", "0"], "[1, 20]"),
        (["simulate", "--out", "s", "--speed", "13"], "(0, 12.5] m/s"),
        (["simulate", "--out", "s", "--speed", "3", "--seed", "-1"], "[0, 4294967295]"),
        (["simulate", "--out", "s", "--cohort", "0"], "[1, 100000]"),
        (["batch", "m.csv", "--out", "b", "--workers", "0"], "[1, 1024]"),
        (["batch", "m.csv", "--out", "b", "--xla-threads", "0"], "[1, 1024]"),
        (["defaults", "r", "--out", "d.json", "--height", "5"], "[1, 2.3] m"),
        (["track", "v.avi", "--markerset", "video_side", "--out", "t.csv", "--max-gap-frames", "-1"], "[0, 100000]"),
        (["pulses", "p.csv", "--debounce", "2"], "[0, 1] s"),
        (["view", "--pulses", "p.csv", "--port", "70000"], "[0, 65535]"),
        (["view", "--pulses", "p.csv", "--max-clients", "0"], "[1, 1000]"),
        (["view", "--pulses", "p.csv", "--fps", "0"], "(0, 1000] frames/s"),
        (["events", "m.csv", "--force-threshold", "0"], "(0, 10000] N"),
        (["events", "m.csv", "--belt-speed", "0"], "(0, 12.5] m/s"),
        (["replay", "--pulses", "p.csv", "--out", "r.csv", "--fps", "abc"], "expected a number"),
    ]],
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input(case, w, capsys):
    _, argv, code, needles = case
    got, out, err = run_cli(argv(w), capsys)
    assert got == code, (got, out, err)
    assert "Traceback" not in err
    for n in needles:
        assert n in err, (n, err)


def test_every_numeric_option_names_its_range():
    """No command takes a bare float or int: each numeric option's type is a checks.number_in range
    (refused by argparse with the option and the range), or it is listed here with why it needs none."""
    import argparse

    from gaitfit.cli import build_parser
    bare = []
    for name, sub in next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)).choices.items():
        for parser in [sub, *(c for a in sub._actions if isinstance(a, argparse._SubParsersAction) for c in a.choices.values())]:
            bare += [f"{name} {a.option_strings}" for a in parser._actions if a.type in (float, int)]
    assert bare == [], bare


def test_deep_out_made_nothing(w, capsys):
    run_cli(["simulate", "--speed", "3", "--duration", "1", "--out", w / "x" / "y"], capsys)
    assert not (w / "x").exists()


def test_out_makes_the_last_folder_level(w, capsys):
    code, _, err = run_cli(["simulate", "--speed", "3", "--duration", "1", "--out", w / "new"], capsys)
    assert code == 0, err
    assert (w / "new" / "truth.json").exists()


def test_label_csv_not_utf8(w, video, capsys):
    code, _, err = run_cli(["track", video, "--markerset", "video_side", "--labels", w / "latin1_labels.csv",
                            "--out", w / "t.csv"], capsys)
    assert code == 2 and "latin1_labels.csv" in err and "UTF-8" in err and "Traceback" not in err


def test_track_overlay_wrong_extension(w, video, capsys):
    code, _, err = run_cli(["track", video, "--markerset", "video_side", "--out", w / "t.csv",
                            "--overlay", w / "o.mp4"], capsys)
    assert code == 2 and "--overlay" in err and ".avi" in err


@needs_rbds
@pytest.mark.parametrize("argv, needles", [
    (["events", RBDS / "RBDS0041static.txt", "--belt-speed", "2.5"], ["RBDS0041static.txt", "0 strides kept"]),
    (["events", RBDS / "RBDS0041runT252.txt", "--axes=+z,+y"], ["RBDS0041runT252.txt", "strides kept"]),
    (["events", RBDS / "RBDS0041runT252.txt", "--belt-speed", "3.5"], ["--belt-speed", "3.5 m/s"]),   # the feet's speed
    (["events", RBDS / "RBDS0041runT252.txt", "--belt-speed", "3.5", "--trust-belt-speed"],
     ["RBDS0041runT252.txt", "strides kept"]),           # then the stride gates (the soles never rest on a 3.5 m/s belt)
    (["events", RBDS / "RBDS0041runT352.txt", "--forces", RBDS / "RBDS0041runT252forces.txt"],
     ["RBDS0041runT352.txt", "force contacts and foot-marker contacts disagree"]),
    (["fit", "--trial", f"{RBDS / 'RBDS0041static.txt'},belt_speed=2.5", "--static", RBDS / "RBDS0041static.txt",
      "--out", "unused.json"], ["RBDS0041static.txt", "0 strides kept"]),
], ids=["standing-trial", "wrong-axes", "belt-40pct-high", "belt-40pct-high-trusted", "another-trials-forces",
        "fit-standing-trial"])
def test_real_data_without_running_events_is_refused(argv, needles, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(argv, capsys)
    assert code == 2, (out, err)
    assert "Traceback" not in err
    for n in needles:
        assert n in err, (n, err)
    assert not (tmp_path / "unused.json").exists()


@needs_rbds
def test_one_foot_without_markers_names_the_foot(one_foot_nan, capsys):
    code, _, err = run_cli(["events", one_foot_nan, "--markerset", "rbds", "--belt-speed", "2.5",
                            "--forces", RBDS / "RBDS0041runT252forces.txt"], capsys)
    assert code == 2 and "the L foot's markers" in err and "have no data" in err


@needs_rbds
def test_real_running_trial_passes_the_gates(capsys):
    """The gates are not tuned to refuse: the real trial at its real belt speed passes, with and without forces."""
    for extra in ([], ["--forces", RBDS / "RBDS0041runT252forces.txt"]):
        code, out, err = run_cli(["events", RBDS / "RBDS0041runT252.txt", *extra], capsys)
        assert code == 0, err
        assert "76 strides kept" in out


def test_allow_implausible_is_recorded_and_not_exit_0(w, capsys):
    code, out, err = run_cli(["events", sim(w, "markers3d.csv"), "--belt-speed", "4.5", "--allow-implausible"], capsys)
    assert code == 1 and "implausible (allowed)" in err


@pytest.mark.slow
def test_fit_allow_implausible_is_recorded_in_the_profile_and_exits_1(w, capsys, recwarn):
    out = w / "implausible.json"
    code, _, err = run_cli(["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3", "--harmonics", "2",
                            "--allow-implausible", "--out", out], capsys)
    assert code == 1 and "implausible events fitted" in err
    prov = json.loads(out.read_text())["provenance"]
    assert any("duty factor" in p and "markers2d.csv" in p for p in prov["implausible_events_allowed"])
    assert not [str(x.message) for x in recwarn if "All-NaN" in str(x.message)]     # the warning per fit


def test_replay_mp4_is_60_fps_by_default_and_names_its_codec(tmp_path, capsys):
    """The issue's smaller cases: replay.mp4 came out at 30 fps while the help said 60, and in mp4v
    without saying so. Now 60 fps by default, and the codec printed is the one in the file."""
    import cv2
    assert main(["simulate", "--speed", "3", "--duration", "1", "--out", str(tmp_path / "s")]) == 0
    capsys.readouterr()
    code, out, err = run_cli(["replay", "--pulses", tmp_path / "s" / "pulses.csv", "--out", tmp_path / "r.mp4"], capsys)
    assert code == 0, err
    cap = cv2.VideoCapture(str(tmp_path / "r.mp4"))
    fps, fourcc = cap.get(cv2.CAP_PROP_FPS), int(cap.get(cv2.CAP_PROP_FOURCC))
    cap.release()
    assert fps == pytest.approx(60.0)
    tag = fourcc.to_bytes(4, "little").decode("ascii", "replace").lower()
    assert "at 60 fps" in out
    said = {"h264": "avc1", "avc1": "avc1", "fmp4": "mp4v", "mp4v": "mp4v"}[tag]     # FFmpeg's names for the two
    assert f"({said})" in out, (tag, out)


@pytest.mark.parametrize("value, needles", [("{file}", ["File exists"]), ("{file}/cache", ["Not a directory"])],
                         ids=["a-file", "under-a-file"])
def test_compile_cache_that_cannot_be_a_folder_is_named(w, value, needles, capsys, monkeypatch):
    """$GAITFIT_COMPILE_CACHE naming a file (or a folder under one) was a FileExistsError traceback."""
    monkeypatch.setenv("GAITFIT_COMPILE_CACHE", value.format(file=w / "existing.txt"))
    code, _, err = run_cli(["fit", "--trial", f"{sim(w, 'markers2d.csv')},belt_speed=3", "--out", w / "p.json"], capsys)
    assert code == 2 and "Traceback" not in err
    for n in ["$GAITFIT_COMPILE_CACHE", "existing.txt", "'off'", "--no-compile-cache", *needles]:
        assert n in err, (n, err)
    assert (w / "existing.txt").read_text() == "keep me\n"


def test_a_profile_with_the_closure_and_the_speed_form_in_range_replays(w, capsys, tmp_path):
    """The checks are not tuned to refuse the new forms: support = 0.9 leg lengths / speed and flight = T_c / 2 -
    support with the paper's eq 1 over 2-6 m/s are a runner's (support 0.40-0.13 s, flight 0.31-0.27 s for the
    default profile's 0.88 m leg), and replay."""
    good = json.loads((w / "good.json").read_text())
    good["laws"] |= {"support": {"form": "inverse_speed", "k": 0.9, "t0": 0.0}, "flight": {"form": "step_closure"}}
    (tmp_path / "closure.json").write_text(json.dumps(good))
    code, _, err = run_cli(["replay", tmp_path / "closure.json", "--pulses", sim(w, "pulses.csv"),
                            "--out", tmp_path / "r.csv"], capsys)
    assert code == 0, err
