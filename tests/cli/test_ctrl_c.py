"""Ctrl-C (SIGINT) ends every long command with exit 130, no partial output and no worker left.

The issue's cases: `simulate --cohort` segfaulted in 2 of 4 Ctrl-C's (and left the runners it had
written), `view` exited 0. Each command here is started on a workload that lasts well past the
signal; the test checks it was still running when the signal came (else it tested nothing), that
it ended with 130 without a traceback or an abort, that no result file or temp file is left under
the output's name, and that no child process of it is still alive.
`record` and `live` are not here: Ctrl-C is their stop button, and they keep the recording whole
(exit 0; tests/treadmill/test_cli.py).
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitfit.atomic import PARTIAL_TAG

ROOT = Path(__file__).resolve().parents[2]
SETTLE_S = 6.0          # how long a command works before the signal (it must still be running then)


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def _gaitfit(argv, cwd):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "GAITFIT_COMPILE_CACHE": "off"}
    return subprocess.Popen([sys.executable, "-m", "gaitfit", *map(str, argv)], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.fixture(scope="module")
def run30(tmp_path_factory):
    from gaitfit.cli import main
    out = tmp_path_factory.mktemp("ctrl_c") / "sim"
    assert main(["simulate", "--speed", "3", "--duration", "30", "--paper-kinematics", "--out", str(out)]) == 0
    trial = "sim/markers2d.csv,belt_speed=3,events=sim/events.csv"
    (out.parent / "manifest.toml").write_text('format = "gaitfit-manifest"\nformat_version = 1\n' + "".join(
        f'[[runner]]\nname = "r{k}"\ntrials = ["{trial}"]\ntrust_belt_speed = true\n' for k in range(6)))
    return out


CASES = {
    "simulate --cohort": (lambda s, t: ["simulate", "--cohort", "500", "--out", t / "cohort"], "cohort"),
    "simulate": (lambda s, t: ["simulate", "--speed", "3", "--duration", "3000", "--out", t / "one"], "one"),
    "fit": (lambda s, t: ["fit", "--trial", f"{s / 'markers2d.csv'},belt_speed=3,events={s / 'events.csv'}",
                          "--out", t / "p.json", "--report", t / "rep"], "p.json"),
    "replay": (lambda s, t: ["replay", "--pulses", s / "pulses.csv", "--out", t / "r.mp4"], "r.mp4"),
    "render": (lambda s, t: ["render", s / "markers3d.csv", "--markerset", "all", "--out", t / "v.avi"], "v.avi"),
    "view": (lambda s, t: ["view", "--pulses", s / "pulses.csv", "--port", "0"], None),
    "batch": (lambda s, t: ["batch", s.parent / "manifest.toml", "--out", t / "b", "--workers", "1"], None),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_ctrl_c_exits_130_and_leaves_nothing(name, run30, tmp_path):
    argv, target = CASES[name]
    proc = _gaitfit(argv(run30, tmp_path), cwd=tmp_path)
    time.sleep(SETTLE_S)
    assert proc.poll() is None, f"{name} finished before Ctrl-C: {proc.communicate()}"
    kids = _children(proc.pid)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (proc.returncode, out[-2000:], err[-3000:])
    assert "Traceback" not in err and "terminate called" not in err, err[-3000:]
    if target is not None:
        assert not (tmp_path / target).exists()
    assert not [p for p in tmp_path.rglob(f"*{PARTIAL_TAG}*")]
    deadline = time.monotonic() + 30
    while any(Path(f"/proc/{k}").exists() for k in kids) and time.monotonic() < deadline:
        time.sleep(0.2)
    left = [k for k in kids if Path(f"/proc/{k}").exists() and
            "Z" not in Path(f"/proc/{k}/stat").read_text().split()[2]]
    assert not left, f"{name}: worker processes {left} still running after Ctrl-C"
