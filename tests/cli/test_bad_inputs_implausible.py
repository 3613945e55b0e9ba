"""Never exit 0 on the impossible: the bad-input table's implausible-result class (issue 29).

Each case is a file that parses and whose numbers describe no treadmill runner: the issue's 10,000°
knee, 0.73 duty factor, 70 cm thigh from swapped sides, pulse logs whose Δs or time unit is 10x or
1000x off, a 10^6 s gap (which hung replay), marker times in milliseconds. Each must exit 2 with the
file, the number, the range and a likely cause; the ranges come from one table
(gaitfit.checks.PLAUSIBLE), and the good files beside them pass (the checks do not just refuse).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.io.profile_file import profile_to_dict
from gaitfit.model.profile import paper_default_profile


def run_cli(argv, capsys):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _profile(change) -> dict:
    d = profile_to_dict(paper_default_profile())
    change(d)
    return d


def _knee(d):
    d["profile"]["angle_coef_deg"]["knee"][0] = 10000.0


def _duty(d):
    d["laws"]["support"] = {"form": "linear_in_cycle", "per_cycle": 0.73, "offset": 0.0}


def _thigh(d):
    d["skeleton"]["lengths_m"]["r_thigh"] = 0.70          # swapped sides: one thigh from hip to the other knee


def _radians_as_degrees(d):
    coef = d["profile"]["angle_coef_deg"]["hip"]
    d["profile"]["angle_coef_deg"]["hip"] = [c * 57.3 for c in coef]


PROFILES = {"knee_10000": (_knee, ["knee", "10000", "[-180, 180]"]),
            "duty_073": (_duty, ["duty factor", "0.73", "[0.1, 0.6]"]),
            "thigh_70cm": (_thigh, ["r_thigh", "l_thigh", "swapped"]),
            "hip_rad_as_deg": (_radians_as_degrees, ["hip excursion", "[0, 150] deg", "radians"])}


def _pulses(src: Path, dst: Path, *, dx=None, t_scale=1.0, gap_after=None, gap_s=0.0):
    lines = []
    for line in src.read_text().splitlines():
        if line.startswith("# delta_s_m = ") and dx is not None:
            line = f"# delta_s_m = {dx}"
        elif line[:1].isdigit():
            seq, t = line.split(",")
            t = float(t) * t_scale + (gap_s if gap_after is not None and int(seq) > gap_after else 0.0)
            line = f"{seq},{t:.6f}"
        lines.append(line)
    dst.write_text("\n".join(lines) + "\n")
    return dst


@pytest.fixture(scope="module")
def w(tmp_path_factory):
    d = tmp_path_factory.mktemp("implausible")
    assert main(["simulate", "--speed", "3", "--duration", "2", "--paper-kinematics", "--out", str(d / "sim")]) == 0
    (d / "good.json").write_text(json.dumps(_profile(lambda p: None)))
    for name, (change, _) in PROFILES.items():
        (d / f"{name}.json").write_text(json.dumps(_profile(change)))
    src = d / "sim" / "pulses.csv"
    _pulses(src, d / "dx_10x_small.csv", dx=0.001)
    _pulses(src, d / "dx_10x_large.csv", dx=0.1)
    _pulses(src, d / "t_ms.csv", t_scale=1000.0)
    _pulses(src, d / "gap_1e6.csv", gap_after=300, gap_s=1e6)
    return d


@pytest.mark.parametrize("name", list(PROFILES))
@pytest.mark.parametrize("command", ["replay", "report", "view"])
def test_an_implausible_profile_is_refused_by_every_reader(name, command, w, capsys):
    argv = {"replay": ["replay", w / f"{name}.json", "--pulses", w / "sim/pulses.csv", "--out", w / "r.csv"],
            "report": ["report", w / f"{name}.json", "--out", w / "rep"],
            "view": ["view", w / f"{name}.json", "--pulses", w / "sim/pulses.csv", "--port", "0"]}[command]
    code, out, err = run_cli(argv, capsys)
    assert code == 2, (code, out, err)
    assert "Traceback" not in err
    for needle in [f"{name}.json", *PROFILES[name][1]]:
        assert needle in err, (needle, err)
    assert not (w / "r.csv").exists() and not (w / "rep").exists()


@pytest.mark.parametrize("name, needles", [
    ("dx_10x_small", ["0.3 m/s", "[0.5, 12.5] m/s", "delta_s_m = 0.001"]),
    ("dx_10x_large", ["30 m/s", "[0.5, 12.5] m/s", "delta_s_m = 0.1"]),
    ("t_ms", ["0.003 m/s", "seconds"]),
    ("gap_1e6", ["1e+06 s", "[0, 86400] s", "gap"]),
])
def test_a_pulse_log_off_by_a_unit_is_refused_or_flagged(name, needles, w, capsys):
    code, out, err = run_cli(["replay", "--pulses", w / f"{name}.csv", "--out", w / "r.csv"], capsys)
    assert code == 2 and "Traceback" not in err and f"{name}.csv" in err, (code, err)
    for needle in needles:
        assert needle in err, (needle, err)
    assert not (w / "r.csv").exists()
    code, out, err = run_cli(["pulses", w / f"{name}.csv"], capsys)      # summarised, but not exit 0
    assert code == 1 and "implausible" in err and f"{name}.csv" in err


def test_the_good_files_pass(w, capsys):
    code, _, err = run_cli(["replay", w / "good.json", "--pulses", w / "sim/pulses.csv", "--out", w / "r.csv"], capsys)
    assert code == 0, err
    code, _, err = run_cli(["pulses", w / "sim/pulses.csv"], capsys)
    assert code == 0, err


def test_marker_times_in_milliseconds_are_named(w, capsys):
    src = (w / "sim/markers2d.csv").read_text().splitlines()
    out = [f"{float(line.split(',', 1)[0]) * 1000:.3f},{line.split(',', 1)[1]}" if line[:1].isdigit() else
           line.replace("rate_hz = 150.0", "rate_hz = 0.15") for line in src]
    (w / "m_ms.csv").write_text("\n".join(out) + "\n")
    code, _, err = run_cli(["fit", "--trial", f"{w / 'm_ms.csv'},belt_speed=3,events={w / 'sim/events.csv'}",
                            "--out", w / "p.json"], capsys)
    assert code == 2 and "m_ms.csv" in err and "0.15 Hz" in err and "ms read as s" in err, err
    assert not (w / "p.json").exists()


def test_the_table_has_a_source_for_every_range():
    from gaitfit.checks import PLAUSIBLE
    for name, (lo, hi, _unit, source) in PLAUSIBLE.items():
        assert lo < hi and source.strip(), name
    assert np.isfinite([v[0] for v in PLAUSIBLE.values()]).all()
