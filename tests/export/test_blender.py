"""The exports imported into a real Blender, run headless: one Blender process imports every
file and writes what it sees (bones, fps, frames, posed bone heads and tails) as JSON, plus a
rendered frame; the tests here assert on that. Files are made by `gaitfit replay`."""
from __future__ import annotations

import contextlib
import io
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ._helpers import (
    ENDS,
    FPS,
    blender_env,
    blender_points,
    foot_lowest,
    runtime_frames,
    sagittal_angles,
    stances,
)

BLENDER = shutil.which("blender")
pytestmark = pytest.mark.skipif(BLENDER is None, reason="Blender is not installed: .ci/run installs Debian's "
                                "`blender` and `python3-numpy` packages (apt-get), which these tests need")
SCRIPT = Path(__file__).with_name("blender_measure.py")
FLOOR_TOL_M = 0.005
ANGLE_TOL_DEG = 0.1
LENGTH_TOL_M = 1e-6
MIXAMO = ["Hips", "Spine", "Spine1", "Spine2", "Neck", "Head"] + [
    side + b for side in ("Right", "Left") for b in ("Shoulder", "Arm", "ForeArm", "Hand", "UpLeg", "Leg", "Foot",
                                                     "ToeBase", "Heel")]
# file stem -> (replay options, unit per metre)
VARIANTS = {"run_bvh": ([], 1.0),
            "cmu_bvh": (["--names", "cmu", "--rest-pose", "A", "--units", "cm", "--root-motion", "treadmill",
                         "--pin-feet"], 100.0),
            "run_glb": ([], 1.0)}      # last: the render is of the last file, and needs the glb's mesh


@pytest.fixture(scope="module")
def blender(tmp_path_factory, runner, pulse_log):
    from gaitfit.cli import main
    from gaitfit.io.profile_file import save_profile
    from gaitfit.io.pulselog import save_pulse_log

    d = tmp_path_factory.mktemp("blender")
    profile, log = save_profile(d / "runner.json", runner), save_pulse_log(d / "run.log", pulse_log)
    files, printed = [], {}
    for stem, (opts, _) in VARIANTS.items():
        out = d / stem.replace("_", ".")
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(["replay", str(profile), "--pulses", str(log), "--fps", str(FPS), "--out", str(out), *opts]) == 0
        files.append(str(out))
        printed[stem] = buf.getvalue()
    png = d / "frame.png"
    cmd = [BLENDER, "-b", "--factory-startup", "--python", str(SCRIPT), "--", str(d / "m.json"), str(FPS),
           *files, "--render", str(png)]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=False, env=blender_env())
    assert run.returncode == 0 and (d / "m.json").exists(), run.stdout[-3000:] + run.stderr[-3000:]
    measured = dict(zip(VARIANTS, json.loads((d / "m.json").read_text())))
    return measured, printed, png


def test_bones_are_the_humanoid_hierarchy(blender):
    measured, _, _ = blender
    bvh, glb, cmu = measured["run_bvh"], measured["run_glb"], measured["cmu_bvh"]
    assert sorted(bvh["bones"]) == sorted(MIXAMO) and len(bvh["bones"]) == 24
    assert sorted(glb["bones"]) == sorted(MIXAMO + list(ENDS.values())) and len(glb["bones"]) == 31
    parent = dict(zip(bvh["bones"], bvh["parents"]))
    assert parent["Hips"] is None and parent["Head"] == "Neck" and parent["Neck"] == "Spine2"
    assert parent["RightArm"] == "RightShoulder" and parent["RightHand"] == "RightForeArm"
    assert parent["LeftToeBase"] == parent["LeftHeel"] == "LeftFoot" and parent["LeftUpLeg"] == "Hips"
    assert dict(zip(glb["bones"], glb["parents"]))["RightToe_End"] == "RightToeBase"
    assert {"LowerBack", "Spine", "Spine1", "RightUpLeg"} <= set(cmu["bones"]) and "Spine2" not in cmu["bones"]


def test_frame_count_and_fps(blender, frames):
    measured, _, _ = blender
    for stem in ("run_bvh", "cmu_bvh"):
        m = measured[stem]
        assert m["scene_fps"] == pytest.approx(FPS) and m["keys"] == len(frames)
        assert m["frame_end"] - m["frame_start"] + 1 == len(frames)
    g = measured["run_glb"]       # glTF keys are times; at the scene's 30 fps they land one frame apart
    assert g["keys"] == len(frames) and g["frame_end"] - g["frame_start"] == len(frames) - 1


def test_bone_lengths_constant_and_the_runners(blender, runner):
    measured, _, _ = blender
    for stem, (_, unit) in VARIANTS.items():
        m = measured[stem]
        lengths = np.linalg.norm(np.asarray(m["tail"]) - np.asarray(m["head"]), axis=-1) / unit
        assert np.ptp(lengths, axis=0).max() < LENGTH_TOL_M, stem
        p = blender_points(m, unit)
        for a, b, seg in (("RightUpLeg", "RightLeg", "r_thigh"), ("LeftLeg", "LeftFoot", "l_shank"),
                          ("RightArm", "RightForeArm", "r_upper_arm")):
            d = np.linalg.norm(p[b] - p[a], axis=-1)
            assert d == pytest.approx(float(runner.skeleton.length(seg)), abs=1e-5), (stem, seg)


def test_stance_feet_reach_the_floor(blender, frames):
    """Single support: the stance foot's lowest point within 5 mm of the floor. Double support (only
    at the first frame here: before the speed is known the runtime's duty factor is 1): the lower foot."""
    from gaitfit.export.floor import lowest_foot_points_m
    measured, _, _ = blender
    raw = lowest_foot_points_m(frames)
    contact = np.array([f.contact for f in frames])
    assert contact.all(axis=1).sum() <= 1
    for stem, (_, unit) in VARIANTS.items():
        p = blender_points(measured[stem], unit)
        foot = foot_lowest(p)
        for k in (0, 1):
            for first, last in stances(frames, k):
                single = ~contact[first:last + 1, 1 - k]
                if not single.any():
                    continue
                assert np.abs(foot[first:last + 1, k][single]).max() < FLOOR_TOL_M, (stem, k, first)
                assert raw[first:last + 1, k].max() > FLOOR_TOL_M   # without the shift they float (the test can fail)
        both = contact.all(axis=1)
        assert np.all(np.abs(foot[both].min(axis=1)) < FLOOR_TOL_M)
        # below the floor only where the profile puts the swing foot lower than the stance foot
        stance_low = np.where(contact, raw, np.inf).min(axis=1)
        for k in (0, 1):
            fine = ~contact.any(axis=1) | contact[:, k] | (raw[:, k] >= stance_low)
            assert foot[fine, k].min() > -FLOOR_TOL_M


def test_joint_angles_read_back_equal_the_runtimes(blender, frames):
    measured, _, _ = blender
    want = np.rad2deg(np.array([f.angles_rad for f in frames]))
    for stem, (_, unit) in VARIANTS.items():
        got = np.rad2deg(sagittal_angles(blender_points(measured[stem], unit)))
        err = np.abs((got - want + 180.0) % 360.0 - 180.0)
        assert err.max() < ANGLE_TOL_DEG, (stem, err.max())


def test_root_motion_track_and_treadmill(blender, frames, runner, pulse_log):
    measured, _, _ = blender
    travel = np.array([f.distance_m for f in frames])
    fore = np.array([f.points_m[0, 0] for f in frames])
    track = blender_points(measured["run_bvh"], 1.0)["Hips"][:, 2]
    np.testing.assert_allclose(track, travel + fore, atol=1e-5)
    assert travel[-1] - travel[0] > 5.0
    pinned = np.array([f.points_m[0, 0] for f in runtime_frames(runner, pulse_log, pin_feet=True)])
    treadmill = blender_points(measured["cmu_bvh"], 100.0)["Hips"][:, 2]     # --pin-feet: the pelvis moves fore-aft
    np.testing.assert_allclose(treadmill, pinned, atol=1e-5)
    assert np.ptp(pinned - fore) > 0.05


def test_command_says_how_the_body_was_moved(blender):
    _, printed, _ = blender
    assert "floor contact: the body is shifted vertically by" in printed["run_bvh"]
    assert "swing foot is lower than the stance foot" in printed["run_bvh"]     # simulated runner 3 near toe-off
    assert "axes X left, Y up, Z forward" in printed["run_glb"] and "cmu names, A-pose rest, cm" in printed["cmu_bvh"]
    assert "foot pinning: the body is shifted fore-aft by up to" in printed["cmu_bvh"]
    assert "foot pinning" not in printed["run_bvh"]


def test_render_shows_the_runner(blender):
    import cv2
    _, _, png = blender
    img = cv2.imread(str(png))
    assert img is not None and img.shape[:2] == (600, 800)
    b, g, r = (img[..., i].astype(int) for i in range(3))
    body = (r > 80) & (r > g + 30) & (r > b + 30)             # the red-brown bone boxes (sky and floor are not)
    assert body.sum() > 2000 and body[:, :400].sum() > 0 and body[:, 400:].sum() > 0
