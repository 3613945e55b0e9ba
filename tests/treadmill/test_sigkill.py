"""A recording killed with SIGKILL keeps every pulse it had acknowledged (written and flushed)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from gaitfit.hardware.config import load_treadmill_config
from gaitfit.hardware.fake import counter_script, format_report_script
from gaitfit.hardware.transport import DeviceInfo
from gaitfit.io.pulselog import load_pulse_log

CONFIG = load_treadmill_config("generic")


def complete_rows(text: str) -> list[tuple[int, str]]:
    """Rows of a log read by hand: complete lines only (a last line without newline is cut)."""
    lines = text.split("\n")[:-1]
    start = lines.index("seq,t_s") + 1
    return [(int(ln.split(",")[0]), ln.split(",")[1]) for ln in lines[start:] if not ln.startswith("#")]


def children(pid: int) -> list[int]:
    p = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(x) for x in p.read_text().split()] if p.exists() else []


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")
def test_sigkill_keeps_every_acknowledged_pulse(tmp_path):
    pulses = np.arange(1, 3 * 60 * 100 + 1) / 300.0                       # 3 m/s for 60 s, 0.01 m per pulse
    info = DeviceInfo(CONFIG.vendor_id, CONFIG.product_id, serial_number="KILL")
    (tmp_path / "s.reports").write_text(format_report_script(counter_script(pulses, layout=CONFIG.report, info=info)))
    out = tmp_path / "k.csv"
    proc = subprocess.Popen([sys.executable, "-m", "gaitfit", "record", "--replay-reports", str(tmp_path / "s.reports"),
                             "--out", str(out), "--progress-interval", "0.05"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    progress: list[str] = []
    threading.Thread(target=lambda: progress.extend(proc.stdout), daemon=True).start()
    deadline = time.monotonic() + 60
    while (not out.exists() or out.read_text().count("\n") < 300) and time.monotonic() < deadline:
        time.sleep(0.02)
    reader_pids = children(proc.pid)
    assert reader_pids or not Path("/proc/self").exists(), "the reader should run in its own process"
    seen_before = complete_rows(out.read_text())                           # what had reached the file
    acknowledged = [int(line.split()[2]) for line in list(progress) if "pulses" in line]
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    log = load_pulse_log(out)                                              # tolerant of a cut last line
    assert len(seen_before) >= 250
    kept = list(zip(log.seq.tolist(), log.t_s.tolist()))
    assert [s for s, _ in kept[:len(seen_before)]] == [s for s, _ in seen_before]
    np.testing.assert_allclose([t for _, t in kept[:len(seen_before)]], [float(t) for _, t in seen_before], atol=1e-9)
    assert acknowledged and log.n_pulses >= acknowledged[-1]               # the progress line's count is on file
    assert any("did not stop cleanly" in n for n in log.notes)
    for pid in reader_pids:                                                # the orphaned reader notices and exits
        for _ in range(100):
            if not Path(f"/proc/{pid}").exists() or "Z" in Path(f"/proc/{pid}/stat").read_text().split()[2]:
                break
            time.sleep(0.05)
        else:
            os.kill(pid, signal.SIGKILL)
            pytest.fail(f"reader process {pid} still running 5 s after its recorder was killed")
