"""The humanoid BVH read back with the independent `bvh` package and forward kinematics written
here; floor contact by hand; the glb through the Khronos glTF validator."""
from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from bvh import Bvh
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitfit.export.bvh import euler_channels_deg, format_bvh
from gaitfit.export.floor import floor_shift_m
from gaitfit.export.humanoid import HumanoidOptions, pose_humanoid
from gaitfit.runtime.model import RuntimeModel
from gaitfit.model.skeleton import MODEL_POINTS

from ._helpers import FPS

PT = {n: i for i, n in enumerate(MODEL_POINTS)}


def _r(axis, deg):
    c, s = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
    return {"X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def _fk(mocap, i) -> dict:
    """BVH forward kinematics from the text alone: name -> world position (joints and End Sites as NAME/end)."""
    world, out = {}, {}
    for name in mocap.get_joints_names():
        ch = mocap.joint_channels(name)
        vals = dict(zip(ch, mocap.frame_joint_channels(i, name, ch)))
        R = np.eye(3)
        for c in ch:
            if c.endswith("rotation"):
                R = R @ _r(c[0], vals[c])
        off = np.asarray(mocap.joint_offset(name))
        parent = mocap.joint_parent(name)
        if parent is None:
            p = off + np.array([vals["Xposition"], vals["Yposition"], vals["Zposition"]])
        else:
            Rp, pp = world[parent.name]
            R, p = Rp @ R, pp + Rp @ off
        world[name], out[name] = (R, p), p
        end = [c for c in mocap.get_joint(name).children if c.value and c.value[0] == "End"]
        if end:
            out[name + "/end"] = p + R @ np.asarray([float(v) for v in end[0]["OFFSET"]])
    return out


# BVH joint (Mixamo names; CMU differs on the spine only) -> model point
PAIRS = {"Hips": "pelvis", "RightLeg": "R.knee", "LeftFoot": "L.ankle", "RightToeBase/end": "R.toe",
         "LeftHeel/end": "L.heel", "Neck": "neck", "Head/end": "head", "RightForeArm": "R.elbow",
         "LeftHand": "L.wrist", "RightUpLeg": "R.hip", "LeftArm": "L.shoulder"}


@pytest.mark.parametrize("opts", [HumanoidOptions(floor_contact=False),
                                  HumanoidOptions(naming="cmu", rest_pose="A", units="cm", root_motion="treadmill",
                                                  floor_contact=False)])
def test_bvh_reads_back_to_the_runtime_points(runner, frames, opts):
    anim = pose_humanoid(frames, RuntimeModel.from_profile(runner), fps=FPS, options=opts)
    mocap = Bvh(format_bvh(anim))
    assert mocap.nframes == len(frames) and mocap.frame_time == pytest.approx(1 / FPS, abs=1e-9)
    assert len(mocap.get_joints_names()) == 24 and ("Spine2" in mocap.get_joints_names()) == (opts.naming == "mixamo")
    k = 100.0 if opts.units == "cm" else 1.0
    sk = runner.skeleton
    lateral = {"R": -1.0, "L": 1.0}           # X is the runner's left
    for i in (0, len(frames) // 2, len(frames) - 1):
        f, pts = frames[i], _fk(mocap, i)
        travel = f.distance_m if opts.root_motion == "track" else 0.0
        for joint, point in PAIRS.items():
            x, y = f.points_m[PT[point]]
            got = pts[joint] / k
            np.testing.assert_allclose(got[1:], [y, x + travel], atol=2e-5, err_msg=f"{joint} frame {i}")
            if point[0] in "RL" and point[1] == ".":
                half = sk.hip_half_width_m if point[2:] in ("knee", "ankle", "toe", "heel", "hip") \
                    else sk.shoulder_half_width_m
                assert got[0] == pytest.approx(lateral[point[0]] * float(half), abs=2e-5), joint


def test_channel_orders_keep_clear_of_gimbal_lock(runner, frames):
    anim = pose_humanoid(frames, RuntimeModel.from_profile(runner), fps=FPS)
    mocap = Bvh(format_bvh(anim))
    order = {n: "".join(c[0] for c in mocap.joint_channels(n) if c.endswith("rotation")) for n in mocap.get_joints_names()}
    assert order["RightLeg"][1] != "X" and order["LeftUpLeg"][1] != "X"       # sagittal hinges: about X
    assert order["RightForeArm"][1] != "Y"                                      # a T-pose elbow bends about Y
    for name in mocap.get_joints_names():
        ch = [c for c in mocap.joint_channels(name) if c.endswith("rotation")]
        middle = np.array([mocap.frame_joint_channel(i, name, ch[1]) for i in range(mocap.nframes)])
        assert np.abs(middle).max() < 60.0, name


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-179, 179), st.floats(-179, 179), st.floats(-179, 179)), min_size=1, max_size=4),
       st.sampled_from(["XYZ", "ZXY", "YZX"]))
def test_euler_channels_rebuild_each_rotation(angles, axes):
    """Whatever order is chosen, R_a(u) R_b(v) R_c(w) over the listed channels gives the rotation back."""
    R = np.stack([_r(axes[0], a) @ _r(axes[1], b) @ _r(axes[2], c) for a, b, c in angles])
    order, deg = euler_channels_deg(R)
    rebuilt = np.stack([_r(order[0], u) @ _r(order[1], v) @ _r(order[2], w) for u, v, w in deg])
    np.testing.assert_allclose(rebuilt, R, atol=1e-9)


class _F:
    """A frame with only what floor contact reads: heel and toe heights, contacts, time."""

    def __init__(self, t, r_low, l_low, contact):
        self.t_s, self.contact = t, contact
        self.points_m = np.full((len(MODEL_POINTS), 2), 1.0)
        for foot, low in (("R", r_low), ("L", l_low)):
            self.points_m[PT[f"{foot}.heel"], 1], self.points_m[PT[f"{foot}.toe"], 1] = low, low + 0.05


def test_floor_shift_by_hand():
    frames = [_F(0.0, 0.03, 0.20, (True, False)), _F(0.1, 0.05, 0.30, (True, False)),   # stance R: -0.03, -0.05
              _F(0.2, 0.10, 0.20, (False, False)), _F(0.3, 0.20, 0.10, (False, False)),  # flight: linear
              _F(0.4, 0.30, 0.02, (False, True)),                                        # stance L: -0.02
              _F(0.5, 0.40, 0.01, (False, False))]                                       # after: holds, clamped
    shift = floor_shift_m(frames)
    expect = [-0.03, -0.05, -0.05 + (0.03 / 3), -0.05 + 2 * (0.03 / 3), -0.02, -0.01]
    np.testing.assert_allclose(shift, expect, atol=1e-12)


def test_floor_shift_puts_every_stance_foot_on_the_floor(frames):
    from gaitfit.export.floor import lowest_foot_points_m
    low, shift = lowest_foot_points_m(frames), floor_shift_m(frames)
    contact = np.array([f.contact for f in frames])
    on_floor = np.where(contact, low + shift[:, None], np.inf).min(axis=1)
    assert np.abs(on_floor[contact.any(axis=1)]).max() < 1e-12
    assert np.abs(np.diff(shift)).max() < 0.25   # no jumps beyond what a 30 fps stance-foot change allows


def _validator():
    node, npm = shutil.which("node"), shutil.which("npm")
    if not node or not npm:
        pytest.skip("node/npm not installed: .ci/run installs the Khronos glTF validator with `npm install -g`")
    root = subprocess.run([npm, "root", "-g"], capture_output=True, text=True, check=False).stdout.strip()
    found = subprocess.run([node, "-e", "require.resolve('gltf-validator')"], env={"NODE_PATH": root},
                           capture_output=True, check=False)
    if found.returncode != 0:
        pytest.skip("npm package gltf-validator not installed (.ci/run installs it with `npm install -g`)")
    return node, root


def test_glb_passes_the_khronos_validator(tmp_path, runner, pulse_log):
    from gaitfit.cli import main
    from gaitfit.io.profile_file import save_profile
    from gaitfit.io.pulselog import save_pulse_log

    node, root = _validator()
    out = tmp_path / "run.glb"
    assert main(["replay", str(save_profile(tmp_path / "r.json", runner)), "--pulses",
                 str(save_pulse_log(tmp_path / "p.log", pulse_log)), "--fps", "30", "--out", str(out)]) == 0
    run = subprocess.run([node, str(Path(__file__).with_name("validate_gltf.js")), str(out)],
                         env={"NODE_PATH": root}, capture_output=True, text=True, timeout=120, check=False)
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0, report["issues"]["messages"]
    assert report["info"]["animationCount"] == 1 and report["info"]["hasSkins"]


def test_glb_in_centimetres_is_refused(tmp_path, runner, pulse_log, capsys):
    from gaitfit.cli import main
    from gaitfit.io.pulselog import save_pulse_log
    out = tmp_path / "run.glb"
    assert main(["replay", "--pulses", str(save_pulse_log(tmp_path / "p.log", pulse_log)), "--units", "cm",
                 "--out", str(out)]) == 2
    assert "metre" in capsys.readouterr().err and not out.exists()
