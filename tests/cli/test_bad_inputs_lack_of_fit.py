"""A converged fit that does not follow the runner is not exit 0 (issue 13: no silent wrong answers).

The shared runner's sample fitted with FitSettings' defaults (no drift terms, one profile for all
speeds) converged with exit 0 and marker RMSE 64-163 mm, against 18-21 mm with configs/fit.toml:
its cadence wanders over a trial and its kinematics change with speed. The fit's own lack-of-fit
checks (gaitfit/fit/_status.py) now give status lack_of_fit, exit 1, and say which setting to use;
the config's fit of the same data still passes them.
"""
from __future__ import annotations

import json

import pytest

from gaitfit.cli import main
from gaitfit.commands.demo import SAMPLE_DIR, SAMPLE_FORCES, SAMPLE_STATIC, SAMPLE_TRIALS
from gaitfit.defaults import config_dir

MARKER_RATE_HZ = 150       # the sample's marker rate (data/README.md)
CUT_S = 6.0                # the first seconds of a trial: ~15 strides, enough for the serial test


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _cut(name, folder):
    """The sample trial's first CUT_S seconds, the same rbds text (header + frames): its name keeps the belt speed."""
    lines = (SAMPLE_DIR / name).read_text().splitlines(keepends=True)
    out = folder / name
    out.write_text("".join(lines[: 1 + int(CUT_S * MARKER_RATE_HZ)]))
    return out


@pytest.mark.slow
def test_the_defaults_on_real_trials_are_a_lack_of_fit_not_exit_0(tmp_path, capsys):
    trials = [_cut(SAMPLE_TRIALS[v], tmp_path) for v in (2.5, 4.5)]
    out = tmp_path / "p.json"
    code, _, err = _run(["fit", "--static", SAMPLE_DIR / SAMPLE_STATIC, *[a for t in trials for a in ("--trial", t)],
                         "--out", out], capsys)
    assert code == 1, err
    assert "Traceback" not in err and "lack_of_fit" in err and "lack of fit" in err
    for needle in ("RBDS0041runT252", "strike times wander", "drift_per_s", "speed_dependent_profile",
                   "configs/fit.toml"):
        assert needle in err, (needle, err)
    fit = json.loads(out.read_text())["fit"]             # nothing lost: the profile says what is wrong
    assert fit["status"] == "lack_of_fit"
    assert max(t["marker_rmse_m"] for t in fit["trials"]) > 0.05
    assert max(t["pose_misfit_m"] for t in fit["trials"]) > _settings(out)["marker_sd_m"]


def _settings(profile) -> dict:
    return json.loads(profile.read_text())["provenance"]["settings"]


@pytest.mark.slow
def test_the_lab_config_on_the_same_runner_passes_the_checks(tmp_path, capsys):
    """The demo's fit (the whole 10 s sample, configs/fit.toml; the same shapes, so the compiled
    solver is shared with tests/cli/test_demo.py through the compile cache)."""
    trials = []
    for v, name in SAMPLE_TRIALS.items():
        spec = str(SAMPLE_DIR / name) + (f",forces={SAMPLE_DIR / SAMPLE_FORCES[v]}" if v in SAMPLE_FORCES else "")
        trials += ["--trial", spec]
    out = tmp_path / "p.json"
    code, stdout, err = _run(["fit", "--config", config_dir() / "fit.toml", "--static", SAMPLE_DIR / SAMPLE_STATIC,
                              *trials, "--out", out], capsys)
    assert code == 0, err
    assert stdout.startswith("fit ok")
    fit = json.loads(out.read_text())["fit"]
    assert max(t["marker_rmse_m"] for t in fit["trials"]) < 0.025
    s = _settings(out)
    assert all(t["pose_misfit_m"] < s["marker_sd_m"] for t in fit["trials"])
    assert all(t["strike_wander"]["slow_s"] < s["event_sd_s"] for t in fit["trials"])
    _check_stride_gearing(out)
    _check_planted(out)


def _check_planted(path):
    """The config's stance term: the fitted profile, replayed from constant-speed pulses without
    pinning, slides its stance foot's contact point (gaitfit.model.contact) under 2 cm per stance at each
    fitted speed (1.5 cm is the target on the whole trials, bench/bench_sliding.py; this sample's fit
    slides at most 0.63 / 1.26 / 1.49 cm; without the term 3.84 / 3.37 / 2.71 cm)."""
    import numpy as np
    from gaitfit.io.profile_file import load_profile
    from gaitfit.model.pulses import PulseLog
    from gaitfit.runtime.render import replay_frames
    profile = load_profile(path)
    for v in (2.5, 3.5, 4.5):
        n = int(5.0 * v / 0.01)
        stream, metrics = replay_frames([profile], PulseLog(np.arange(n), np.arange(n) * 0.01 / v, 0.01, source="constant"),
                                        mode="lt", fps=120.0, pin_feet=False)
        for _ in stream:
            pass
        slides = [s["slide_contact_m"] for s in metrics[0].slide.stances if s["t_start_s"] > 1.0]
        assert len(slides) >= 8 and max(slides) < 0.02, (v, slides)


def _check_stride_gearing(path):
    """The fitted speed slope is geared by eq 1 of the profile's own laws and skeleton (as the fit's
    residuals were): dv(v) = (L_c(v) - L_c(v_ref)) / L_c(v_ref) * v_ref by gait_timing."""
    from gaitfit.io.profile_file import load_profile
    from gaitfit.model.laws import gait_timing
    from gaitfit.model.motion import speed_offset_mps
    p = load_profile(path)
    assert json.loads(path.read_text())["profile"]["speed_slope"]["gearing"] == "stride_length"
    v_ref = float(p.speed_slope.reference_speed_mps)
    stride = lambda v: float(gait_timing(p.laws, v, p.body).stride_length_m)   # noqa: E731
    for v in (2.5, 3.1, 4.5):
        assert float(speed_offset_mps(p.speed_slope, v)) == pytest.approx((stride(v) - stride(v_ref)) / stride(v_ref) * v_ref, abs=1e-12)
