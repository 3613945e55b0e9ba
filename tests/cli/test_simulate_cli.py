"""`gaitfit simulate` end to end: files read back give the stated speed and timing."""
import hashlib
import json
import math

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.io.markers_csv import load_markers_csv
from gaitfit.io.pulselog import load_pulse_log
from gaitfit.intake.simfiles import load_events_csv, load_truth


@pytest.fixture(scope="module")
def sim_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    assert main(["simulate", "--speed", "3.0", "--duration", "20", "--seed", "1", "--out", str(out)]) == 0
    return out


def test_speed_from_pulses_within_half_percent(sim_dir):
    log = load_pulse_log(sim_dir / "pulses.csv")
    speed = log.distance_m / (log.t_s[-1] - log.t_s[0])
    assert speed == pytest.approx(3.0, rel=0.005)


def test_event_timing_matches_stated_laws_within_1ms(sim_dir):
    truth = load_truth(sim_dir / "truth.json")["timing"][0]
    ev = load_events_csv(sim_dir / "events.csv")
    r, l = ev["R"], ev["L"]
    cycle = np.diff(r["strike_s"])
    support = r["toe_off_s"] - r["strike_s"][:r["toe_off_s"].size]
    n = min(r["toe_off_s"].size, l["strike_s"].size)
    flight = l["strike_s"][:n] - r["toe_off_s"][:n]
    assert cycle.size >= 20
    assert np.max(np.abs(cycle - truth["cycle_time_s"])) < 1e-3
    assert np.max(np.abs(support - truth["support_time_s"])) < 1e-3
    assert np.max(np.abs(flight - truth["flight_time_s"])) < 1e-3
    log = load_pulse_log(sim_dir / "pulses.csv")
    stride = log.distance_m / (log.t_s[-1] - log.t_s[0]) * cycle.mean()
    assert stride == pytest.approx(truth["stride_length_m"], rel=0.005)
    # the simulated runner is physically consistent: 2 (t_s + t_f) = T_c
    assert abs(truth["closure_error_s"]) < 1e-12


def test_markers_files_agree_and_segments_rigid(sim_dir):
    m3 = load_markers_csv(sim_dir / "markers3d.csv")
    m2 = load_markers_csv(sim_dir / "markers2d.csv")
    assert m3.dim == 3 and m2.dim == 2 and m3.n_frames == 20 * 150
    np.testing.assert_allclose(m2.positions_m, m3.positions_m[:, :, :2], atol=2e-6)
    truth = load_truth(sim_dir / "truth.json")
    shank = np.linalg.norm(m3.marker("R.ankle") - m3.marker("R.knee"), axis=1)
    np.testing.assert_allclose(shank, truth["skeleton"]["lengths_m"]["r_shank"], atol=2e-6)


def test_same_seed_same_files(sim_dir, tmp_path):
    assert main(["simulate", "--speed", "3.0", "--duration", "20", "--seed", "1", "--out", str(tmp_path)]) == 0
    for name in ("pulses.csv", "markers3d.csv", "events.csv"):
        a = hashlib.sha256((sim_dir / name).read_bytes()).hexdigest()
        b = hashlib.sha256((tmp_path / name).read_bytes()).hexdigest()
        assert a == b, name
    t1, t2 = load_truth(sim_dir / "truth.json"), load_truth(tmp_path / "truth.json")
    assert t1["laws"] == t2["laws"]


def test_pulse_count_over_known_distance_is_exact(tmp_path):
    # 3 m/s for 10 s = 30 m; delta_s = 7 mm -> pulses at 0, 7 mm, ..., 29.995 m: floor(30 / 0.007) + 1
    assert main(["simulate", "--speed", "3.0", "--duration", "10", "--delta-s", "0.007",
                 "--out", str(tmp_path)]) == 0
    log = load_pulse_log(tmp_path / "pulses.csv")
    assert log.n_pulses == math.floor(30 / 0.007) + 1 == 4286
    assert np.all(np.diff(log.t_s) > 0)


def test_speed_schedule_steps(tmp_path):
    assert main(["simulate", "--schedule", "0:2.5,5:4.0", "--duration", "10", "--out", str(tmp_path)]) == 0
    log = load_pulse_log(tmp_path / "pulses.csv")
    for t0, t1, v in ((0.5, 4.5, 2.5), (5.5, 9.5, 4.0)):
        sel = (log.t_s >= t0) & (log.t_s <= t1)
        speed = log.delta_s_m * (sel.sum() - 1) / (log.t_s[sel][-1] - log.t_s[sel][0])
        assert speed == pytest.approx(v, rel=0.005)
    truth = json.loads((tmp_path / "truth.json").read_text())
    assert [t["speed_mps"] for t in truth["timing"]] == [2.5, 4.0]


@pytest.mark.parametrize("argv, message", [
    (["--speed", "-1"], "argument --speed: -1 is outside the allowed range (0, 12.5] m/s"),
    (["--speed", "3", "--delta-s", "0"], "argument --delta-s: 0 is outside the allowed range (0, 1] m"),
    (["--speed", "3", "--marker-rate", "0"], "argument --marker-rate: 0 is outside the allowed range [1, 10000] Hz"),
    (["--schedule", "0:2.5,x"], "expected 'T:V,T:V,...'"),
    ([], "give exactly one of --speed"),
    (["--speed", "3", "--plant-feet", "--paper-kinematics"], "exclude each other"),
])
def test_bad_arguments_give_clear_errors(tmp_path, capsys, argv, message):
    try:
        code = main(["simulate", *argv, "--duration", "2", "--out", str(tmp_path)])
    except SystemExit as exc:      # argparse refuses out-of-range numbers itself
        code = exc.code
    assert code == 2
    assert message in capsys.readouterr().err
