"""Videos and figures are written atomically: killing render, track --overlay, replay (MP4) and
report with SIGKILL at five moments while they write never leaves a partial file under the
target name; the temp files left are recognisable and the next run removes them; final
files get the umask's mode."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import cv2
import pytest

from gaitfit.atomic import PARTIAL_TAG

RBDS = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "rbds" / "RBDS0041runT252.txt"
DELAYS_S = (0.0, 0.05, 0.15, 0.4, 1.0)   # after the first temp file appears


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[2]) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _gaitfit(args) -> list[str]:
    return [sys.executable, "-m", "gaitfit", *map(str, args)]


def _kill_while_writing(argv, folder: Path, delay_s: float, timeout_s: float = 120.0) -> bool:
    """Start the command, SIGKILL it delay_s after a temp file shows up in folder (or, for an output
    folder built whole beside itself, a temp folder beside it); True if it was killed."""
    proc = subprocess.Popen(_gaitfit(argv), env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t_end = time.monotonic() + timeout_s
    started = lambda: list(folder.glob(f"*{PARTIAL_TAG}*")) or list(folder.parent.glob(f".{folder.name}{PARTIAL_TAG}*"))
    while proc.poll() is None and time.monotonic() < t_end and not started():
        time.sleep(0.005)
    time.sleep(delay_s)
    killed = proc.poll() is None
    if killed:
        proc.send_signal(signal.SIGKILL)
    proc.wait()
    return killed


def _complete_video(path: Path, n_frames: int) -> bool:
    cap = cv2.VideoCapture(str(path))
    n = 0
    while cap.read()[0]:
        n += 1
    cap.release()
    return n == n_frames


def _check_targets(targets, complete) -> None:
    for t in targets:
        if t.exists():
            assert complete(t), f"{t} exists but is not complete"


@pytest.fixture(scope="module")
def inputs(sim_run, fitted_profile, tmp_path_factory):
    d = tmp_path_factory.mktemp("atomic")
    video = d / "in.avi"
    if RBDS.exists():   # the video marker set is a lab one: render the real trial, track it with its first labels
        subprocess.run(_gaitfit(["render", RBDS, "--out", video, "--size", "640x360", "--seconds", "1"]),
                       env=_env(), check=True, capture_output=True)
    return {"sim": sim_run, "profile": fitted_profile, "video": video, "labels": d / "in.labels.csv"}


def _cases(inp, out: Path):
    n_render = 120   # 2 s at 60 fps
    return {
        "render": (["render", inp["sim"] / "markers3d.csv", "--out", out / "r.avi", "--size", "320x240",
                    "--seconds", "2", "--markerset", "all"], [out / "r.avi"], lambda p: _complete_video(p, n_render)),
        "track --overlay": (["track", inp["video"], "--markerset", "video_side", "--labels", inp["labels"],
                             "--out", out / "t.csv", "--overlay", out / "t.avi"], [out / "t.avi"],
                            lambda p: _complete_video(p, 60)),
        "replay": (["replay", "--pulses", inp["sim"] / "pulses.csv", "--out", out / "p.mp4", "--fps", "30"],
                   [out / "p.mp4"], lambda p: _complete_video(p, 120)),
        "report": (["report", inp["profile"], "--out", out / "rep"],
                   [out / "rep" / n for n in ("markers_cycle.png", "joint_angles.png", "laws_vs_speed.png",
                                              "residuals_time.png", "marker_rmse.png")], _complete_png),
    }


def _complete_png(p: Path) -> bool:
    import matplotlib.image
    try:
        matplotlib.image.imread(p)
    except Exception:
        return False
    return True


@pytest.mark.slow
@pytest.mark.parametrize("name", ["render", "track --overlay", "replay", "report"])
def test_sigkill_leaves_no_partial_target(name, inputs, tmp_path):
    if name == "track --overlay" and not inputs["video"].exists():
        pytest.skip("the rbds sample (the video marker set's trial) is not here")
    argv, targets, complete = _cases(inputs, tmp_path)[name]
    folder = targets[0].parent
    folder.mkdir(exist_ok=True)
    killed = 0
    for delay in DELAYS_S:
        killed += _kill_while_writing(argv, folder, delay)
        _check_targets(targets, complete)
    assert killed >= 3, "the command finished before most kills: the test did not test anything"
    left = list(folder.glob(f"*{PARTIAL_TAG}*"))
    assert all(p.name.startswith(".") for p in left)
    # a full run removes what the killed ones left and writes complete files with the umask's mode
    subprocess.run(_gaitfit(argv), env=_env(), check=True, capture_output=True)
    assert not list(folder.glob(f"*{PARTIAL_TAG}*"))
    mask = os.umask(0)
    os.umask(mask)
    for t in targets:
        assert complete(t)
        assert t.stat().st_mode & 0o777 == 0o666 & ~mask


@pytest.mark.slow
@pytest.mark.parametrize("name", ["render", "track --overlay"])
def test_ctrl_c_leaves_no_file_and_no_temp(name, inputs, tmp_path):
    """Ctrl-C (SIGINT) while a video is written: no file under the target name (the issue's case was a
    playable 425-of-1799-frame AVI) and, unlike SIGKILL, no temp file either; the exit is not 0."""
    if name == "track --overlay" and not inputs["video"].exists():
        pytest.skip("the rbds sample (the video marker set's trial) is not here")
    argv, targets, _ = _cases(inputs, tmp_path)[name]
    folder = targets[0].parent
    proc = subprocess.Popen(_gaitfit(argv), env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    t_end = time.monotonic() + 120.0
    while proc.poll() is None and time.monotonic() < t_end and not list(folder.glob(f"*{PARTIAL_TAG}*")):
        time.sleep(0.005)
    time.sleep(0.05)
    assert proc.poll() is None, "the command finished before Ctrl-C: the test did not test anything"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert b"Traceback" not in err, err
    assert not any(t.exists() for t in targets)
    assert not list(folder.glob(f"*{PARTIAL_TAG}*"))
