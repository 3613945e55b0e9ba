"""Bad event inputs through `gaitfit events`: plates that disagree with the markers (offset clocks,
swapped sides, volts, a plate pointing down), a ground-reaction file of another trial, several
candidates beside a TRC, marker sets without sole markers: a clear error (exit 2) naming the file
and what was expected, or a stated fallback; never a silent answer."""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from gaitfit.cli import main

ROOT = Path(__file__).resolve().parents[2]
BMC = ROOT.parent / "shared" / "data" / "opensim" / "bmclab_run"
RBDS = ROOT.parent / "shared" / "data" / "rbds"
needs_bmc = pytest.mark.skipif(not (BMC / "grf_run.mot").is_file(), reason="shared OpenSim run not present")
needs_rbds = pytest.mark.skipif(not (RBDS / "RBDS0041runT252forces.txt").is_file(), reason="rbds not present")


def run_cli(argv, capsys):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _mot(text: str, fn) -> str:
    """The GRF text with fn(names, data) applied to its table."""
    lines = text.splitlines()
    k = [i for i, ln in enumerate(lines) if ln.strip() == "endheader"][0] + 1
    while not lines[k].strip():
        k += 1
    names = lines[k].split()
    data = np.array([[float(x) for x in ln.split()] for ln in lines[k + 1:] if ln.strip()])
    names, data = fn(names, data)
    return "\n".join(lines[:k] + ["\t".join(names)] + ["\t".join(f"{v:.8f}" for v in r) for r in data]) + "\n"


def _swap(names, data):
    return [n.replace("R_", "X_").replace("L_", "R_").replace("X_", "L_") for n in names], data


def _shift(dt):
    def fn(names, data):
        data = data.copy()
        data[:, 0] += dt
        return names, data
    return fn


def _scale(f):
    def fn(names, data):
        data = data.copy()
        for j, n in enumerate(names):
            if "force_v" in n:
                data[:, j] *= f
        return names, data
    return fn


CASES = [  # (id, transform of grf_run.mot, needles in the error)
    ("swapped-sides", _swap, ["grf_run.mot", "swapped"]),
    ("another-trial", _shift(30.0), ["grf_run.mot", "another trial", "outside the marker trial"]),
    ("plate-in-volts", _scale(1e-3), ["grf_run.mot", "volts or an uncalibrated plate"]),
    ("plate-pointing-down", _scale(-1.0), ["grf_run.mot", "negate the column"]),
    ("offset-clock", _shift(0.06), ["disagree"]),
]


@needs_bmc
@pytest.mark.parametrize("name,fn,needles", CASES, ids=[c[0] for c in CASES])
def test_bad_ground_reactions_beside_a_trc(tmp_path, capsys, name, fn, needles):
    shutil.copy(BMC / "motion_capture_run.trc", tmp_path / "motion_capture_run.trc")
    (tmp_path / "grf_run.mot").write_text(_mot((BMC / "grf_run.mot").read_text(), fn))
    code, out, err = run_cli(["events", tmp_path / "motion_capture_run.trc"], capsys)
    assert code == 2, (out, err)
    assert "Traceback" not in err
    for n in needles:
        assert n in err, (n, err)


@needs_bmc
def test_two_grf_files_beside_a_trc_that_tie(tmp_path, capsys):
    shutil.copy(BMC / "motion_capture_run.trc", tmp_path / "motion_capture_run.trc")
    for name in ("grf_run.mot", "grf2_run.mot"):
        shutil.copy(BMC / "grf_run.mot", tmp_path / name)
    code, _, err = run_cli(["events", tmp_path / "motion_capture_run.trc"], capsys)
    assert code == 2 and "several ground-reaction files" in err and "--forces FILE" in err
    code, out, err = run_cli(["events", tmp_path / "motion_capture_run.trc", "--forces", "none"], capsys)
    assert code == 0 and "no static trial found" in out      # the stated fallback: sole from stance


@needs_rbds
def test_rbds_forces_on_an_offset_clock(tmp_path, capsys):
    lines = (RBDS / "RBDS0041runT252forces.txt").read_text().splitlines()
    shifted = [lines[0]] + [f"{float(ln.split(chr(9))[0]) + 30:g}\t" + ln.split("\t", 1)[1] for ln in lines[1:]]
    (tmp_path / "shifted.txt").write_text("\n".join(shifted) + "\n")          # 30 samples = 0.1 s late
    code, _, err = run_cli(["events", RBDS / "RBDS0041runT252.txt", "--forces", tmp_path / "shifted.txt"], capsys)
    assert code == 2 and "disagree" in err and "RBDS0041runT252.txt" in err


def _trc(path: Path, names):
    from gaitfit.io.trc import save_trc
    from gaitfit.model.tracks import MarkerTracks
    rng = np.random.default_rng(0)
    save_trc(path, MarkerTracks(times_s=np.arange(40) / 100.0, positions_m=rng.normal(size=(40, len(names), 3)),
                                names=tuple(names), rate_hz=100.0), units="mm")


def test_plugin_gait_names_without_the_heel_markers(tmp_path, capsys):
    names = [f"{s}{m}" for s in "LR" for m in ("ASI", "PSI", "THI", "KNE", "TIB", "ANK", "TOE")]
    _trc(tmp_path / "pig.trc", names)
    code, _, err = run_cli(["events", tmp_path / "pig.trc", "--forces", "none"], capsys)
    assert code == 2 and "no marker set" in err and "plugin_gait" in err and "LHEE" in err


def test_sole_method_on_a_marker_set_without_sole_markers(tmp_path, capsys):
    from gaitfit.model.skeleton import MODEL_POINTS
    _trc(tmp_path / "model.trc", MODEL_POINTS)
    code, _, err = run_cli(["events", tmp_path / "model.trc", "--belt-speed", "3", "--axes", "+x,+y",
                            "--marker-method", "sole"], capsys)
    assert code == 2 and "not declared to sit on the shoe" in err


@needs_rbds
def test_mot_without_force_columns_as_forces(tmp_path, capsys):
    (tmp_path / "ik.mot").write_text("endheader\ntime\tknee_angle_r\n0\t1\n0.01\t2\n")
    code, _, err = run_cli(["events", RBDS / "RBDS0041runT252.txt", "--forces", tmp_path / "ik.mot"], capsys)
    assert code == 2 and "ik.mot" in err and "no ground-reaction force columns" in err
