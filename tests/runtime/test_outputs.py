"""BVH (read back with the independent `bvh` package), pose CSV and the avatar MP4."""
import numpy as np
import pytest
from bvh import Bvh

from gaitfit.angles import POSE_ANGLES
from gaitfit.io.bvh import JOINT_ANGLES, save_bvh
from gaitfit.io.pose_csv import COLUMNS, load_pose_csv, save_pose_csv
from gaitfit.runtime.model import RuntimeModel
from gaitfit.runtime.render import render_side_by_side, replay_frames
from gaitfit.skeleton import MODEL_POINTS

FPS = 30.0


@pytest.fixture(scope="module")
def frames(runner3, steady_log):
    stream, _ = replay_frames([runner3], steady_log, mode="lt", fps=FPS, pin_feet=True)
    return [f[0] for f in stream]


def _rz(deg):
    c, s = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _bvh_points(mocap, i):
    """Forward kinematics from the BVH text alone: joint -> world position (and end sites)."""
    world, out = {}, {}
    for name in mocap.get_joints_names():
        ch = mocap.joint_channels(name)
        vals = dict(zip(ch, mocap.frame_joint_channels(i, name, ch)))
        off = np.asarray(mocap.joint_offset(name))
        parent = mocap.joint_parent(name)
        if parent is None:
            R, p = _rz(vals["Zrotation"]), off + np.array([vals["Xposition"], vals["Yposition"], vals["Zposition"]])
        else:
            Rp, pp = world[parent.name]
            R, p = Rp @ _rz(vals["Zrotation"]), pp + Rp @ off
        world[name] = (R, p)
        out[name] = p
        end = [c for c in mocap.get_joint(name).children if c.value and c.value[0] == "End"]
        if end:
            out[name + "/end"] = p + R @ np.asarray([float(v) for v in end[0]["OFFSET"]])
    return out


def test_bvh_reads_back_offsets_angles_and_positions(tmp_path, runner3, frames):
    path = save_bvh(tmp_path / "run.bvh", frames, RuntimeModel.from_profile(runner3), fps=FPS)
    mocap = Bvh(path.read_text())
    assert mocap.nframes == len(frames)
    assert mocap.frame_time == pytest.approx(1 / FPS, abs=1e-9)
    sk = runner3.skeleton
    assert mocap.joint_offset("RightKnee") == pytest.approx((0.0, -float(sk.length("r_thigh")), 0.0), abs=1e-6)
    assert mocap.joint_offset("LeftElbow") == pytest.approx((0.0, -float(sk.length("l_upper_arm")), 0.0), abs=1e-6)
    assert mocap.joint_offset("Neck") == pytest.approx((0.0, float(sk.length("trunk")), 0.0), abs=1e-6)
    assert mocap.joint_offset("RightHip")[2] == pytest.approx(float(sk.hip_half_width_m), abs=1e-6)
    pairs = {"Hips": "pelvis", "RightKnee": "R.knee", "RightAnkle": "R.ankle", "RightAnkle/end": "R.toe",
             "LeftKnee": "L.knee", "LeftAnkle/end": "L.toe", "Neck": "neck", "Head/end": "head",
             "RightElbow": "R.elbow", "RightElbow/end": "R.wrist", "LeftElbow/end": "L.wrist"}
    for i in (0, len(frames) // 3, len(frames) - 1):
        f = frames[i]
        for joint, (angle, sign) in JOINT_ANGLES.items():
            want = 0.0 if angle is None else sign * np.rad2deg(f.angles_rad[POSE_ANGLES.index(angle)])
            assert mocap.frame_joint_channel(i, joint, "Zrotation") == pytest.approx(want, abs=1e-5)
        pts = _bvh_points(mocap, i)
        for joint, point in pairs.items():
            want = f.points_m[MODEL_POINTS.index(point)] + np.array([f.distance_m, 0.0])
            np.testing.assert_allclose(pts[joint][:2], want, atol=2e-5, err_msg=f"{joint} frame {i}")


def test_pose_csv_round_trip(tmp_path, frames):
    data = load_pose_csv(save_pose_csv(tmp_path / "pose.csv", frames))
    assert len(data["t [s]"]) == len(frames)
    assert "r_knee [deg]" in COLUMNS and "R.toe x [m]" in COLUMNS
    np.testing.assert_allclose(data["t [s]"], [f.t_s for f in frames], atol=1e-6)
    np.testing.assert_allclose(data["r_knee [deg]"], [np.rad2deg(f.angles_rad[2]) for f in frames], atol=1e-6)
    np.testing.assert_allclose(data["L.heel y [m]"], [f.points_m[MODEL_POINTS.index("L.heel"), 1] for f in frames],
                               atol=1e-6)
    assert set(np.unique(data["R contact"])) <= {0.0, 1.0}


def test_side_by_side_mp4_opens_with_the_stated_frame_count(tmp_path, runner3, steady_log):
    import cv2

    from gaitfit.profile import paper_default_profile
    from gaitfit.pulses import PulseLog

    short = PulseLog(steady_log.seq[:200], steady_log.t_s[:200], steady_log.delta_s_m)   # ~0.67 s
    path, summaries = render_side_by_side(runner3, paper_default_profile(), short, tmp_path / "both.mp4",
                                          labels=["fitted", "paper"], fps=15.0)
    cap = cv2.VideoCapture(str(path))
    assert cap.isOpened()
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    assert n == summaries[0]["frames"] == summaries[1]["frames"] > 5
    ok, img = cap.read()
    assert ok and img.shape[1] == 2 * img.shape[0]          # two square panels side by side
    count = 1
    while cap.read()[0]:
        count += 1
    assert count == n
    assert not list(tmp_path.glob(".*.mp4"))                 # no temp file left behind
