"""Another lab's OpenSim files: TRC (mm or m) + ground-reaction .mot, marker sets from names alone,
the GRF found beside the TRC, overground trials; the GRF's support against an independent reading."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.events import body_travel_mps, force_events, is_overground
from gaitfit.io.forces import beside_trc, load_forces, trial_forces
from gaitfit.intake.markers import detect_markerset, load_markers
from gaitfit.io.mot import load_mot_forces
from gaitfit.io.trc import save_trc
from gaitfit.model.tracks import MarkerTracks, to_gaitfit_frame

ROOT = Path(__file__).resolve().parents[2]
BMC = ROOT.parent / "shared" / "data" / "opensim" / "bmclab_run"
needs_bmc = pytest.mark.skipif(not (BMC / "grf_run.mot").is_file(), reason="shared OpenSim run not present")


def _mot_text(columns: dict, *, sep: str = "\t", pad: int = 0, blank: bool = True) -> str:
    names = list(columns)
    rows = np.column_stack([columns[n] for n in names])
    head = ["name test.mot", f"datacolumns {len(names)}", f"datarows {rows.shape[0]}", "endheader"]
    if blank:
        head.append("")
    head.append(sep.join(n.rjust(pad) for n in names))
    body = [sep.join(f"{v:.8f}".rjust(pad) for v in r) for r in rows]
    return "\n".join(head + body) + "\n"


def _half_sine(t, on, off, peak=1500.0):
    f = np.zeros_like(t)
    for a, b in zip(on, off):
        inside = (t >= a) & (t <= b)
        f[inside] = peak * np.sin(np.pi * (t[inside] - a) / (b - a))
    return f


T = np.arange(0, 2.0, 1 / 300)


@pytest.mark.parametrize("sep,pad,blank", [("\t", 0, True), ("\t", 20, True), (" ", 16, False), ("  ", 0, True)])
def test_mot_per_foot_columns_any_padding(tmp_path, sep, pad, blank):
    r, left = _half_sine(T, [0.1, 0.9], [0.35, 1.15]), _half_sine(T, [0.5, 1.3], [0.75, 1.55])
    cols = {"time": T}
    for side, fy in (("R", r), ("L", left)):
        cols |= {f"{side}_ground_force_vx": 0 * T, f"{side}_ground_force_vy": fy, f"{side}_ground_force_vz": 0 * T,
                 f"{side}_ground_force_px": 0 * T + 0.1, f"{side}_ground_force_py": 0 * T,
                 f"{side}_ground_force_pz": 0 * T}
    p = tmp_path / "grf.mot"
    p.write_text(_mot_text(cols, sep=sep, pad=pad, blank=blank))
    plates = load_mot_forces(p)
    assert [pl.meta["side"] for pl in plates] == ["R", "L"]
    np.testing.assert_allclose(plates[0].vertical_n, r, atol=1e-7)
    np.testing.assert_allclose(plates[1].vertical_n, left, atol=1e-7)
    assert plates[0].rate_hz == pytest.approx(300.0, rel=1e-6)
    np.testing.assert_allclose(plates[0].cop_m[:, 0], 0.1)


def test_mot_combined_columns_one_surface(tmp_path):
    both = _half_sine(T, [0.1, 0.5, 0.9], [0.35, 0.75, 1.15])
    p = tmp_path / "grf.sto"
    p.write_text(_mot_text({"time": T, "ground_force_vx": 0 * T, "ground_force_vy": both, "ground_force_vz": 0 * T}))
    f = load_forces(p)
    assert f.meta["side"] is None
    np.testing.assert_allclose(f.vertical_n, both, atol=1e-7)


def test_mot_two_numbered_plates_summed_or_apart(tmp_path):
    a, b = _half_sine(T, [0.1], [0.35]), _half_sine(T, [0.5], [0.75])
    cols = {"time": T}
    for k, fy in (("1_", a), ("2_", b)):
        cols |= {f"{k}ground_force_vx": 0 * T, f"{k}ground_force_vy": fy, f"{k}ground_force_vz": 0 * T}
    p = tmp_path / "grf.mot"
    p.write_text(_mot_text(cols))
    np.testing.assert_allclose(load_forces(p).vertical_n, a + b, atol=1e-7)
    apart = load_forces(p, belts="per-belt")
    assert len(apart) == 2 and all(pl.meta["side"] is None for pl in apart)


@pytest.mark.parametrize("scale,what", [(1e-3, "volts or an uncalibrated"), (-1.0, "negate the column")])
def test_mot_uncalibrated_or_downward_plate_refused(tmp_path, scale, what):
    fy = scale * _half_sine(T, [0.1], [0.35])
    p = tmp_path / "grf.mot"
    p.write_text(_mot_text({"time": T, "ground_force_vx": 0 * T, "ground_force_vy": fy, "ground_force_vz": 0 * T}))
    with pytest.raises(InputError, match=what):
        load_mot_forces(p)


def test_mot_without_endheader_or_force_columns(tmp_path):
    p = tmp_path / "a.mot"
    p.write_text("time\tx\n0\t1\n")
    with pytest.raises(InputError, match="endheader"):
        load_mot_forces(p)
    p.write_text("endheader\ntime\tknee_angle\n0\t1\n0.1\t2\n")
    with pytest.raises(InputError, match="no ground-reaction force columns"):
        load_mot_forces(p)


def test_trc_in_metres_or_millimetres_reads_the_same(tmp_path):
    rng = np.random.default_rng(41)
    tr = MarkerTracks(times_s=np.arange(30) / 150.0, positions_m=rng.normal(size=(30, 3, 3)),
                      names=("RCAL", "RTOE", "RMT5"), rate_hz=150.0)
    a = load_markers(save_trc(tmp_path / "m.trc", tr, units="m"))
    b = load_markers(save_trc(tmp_path / "mm.trc", tr, units="mm"))
    np.testing.assert_allclose(a.positions_m, b.positions_m, rtol=1e-12, atol=1e-12)


def test_trc_rounded_time_column_gives_the_frame_clock(tmp_path):
    tr = MarkerTracks(times_s=np.round(np.arange(20) / 150.0, 3), positions_m=np.ones((20, 1, 3)),
                      names=("A",), rate_hz=150.0)
    back = load_markers(save_trc(tmp_path / "a.trc", tr))
    np.testing.assert_allclose(back.times_s, np.arange(20) / 150.0, atol=1e-12)


def _names_tracks(names, n=10):
    return MarkerTracks(times_s=np.arange(n) / 100.0, positions_m=np.ones((n, len(names), 3)), names=names,
                        rate_hz=100.0)


def test_plugin_gait_and_rajagopal_names_detected():
    pig = tuple(f"{s}{m}" for s in "LR" for m in ("ASI", "PSI", "THI", "KNE", "TIB", "ANK", "HEE", "TOE"))
    ms, _ = detect_markerset(_names_tracks(pig))
    assert ms.name == "plugin_gait" and ms.sole
    raj = tuple(f"{s}{m}" for s in "LR" for m in ("ASI", "PSI", "TH1", "TH2", "TH3", "TB1", "TB2", "TB3",
                                                   "CAL", "TOE", "MT5"))
    ms, _ = detect_markerset(_names_tracks(raj))
    assert ms.name == "opensim_rajagopal" and ms.foot_markers("L") == (("LCAL",), ("LTOE", "LMT5"))


def _read_mot_numpy(path: Path) -> tuple[list[str], np.ndarray]:
    """An independent reading: numpy's loadtxt after the header (not gaitfit's reader)."""
    lines = path.read_text().splitlines()
    k = [i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader"][0] + 1
    while not lines[k].strip():
        k += 1
    return lines[k].split(), np.loadtxt(path, skiprows=k + 1)


def _independent_contacts(t, fy):
    """Force above 20 N over the flight baseline after a 50 Hz zero-lag low-pass (2nd-order
    Butterworth, forward and back); crossings linearly interpolated."""
    from scipy.signal import butter, filtfilt
    b, a = butter(2, 50.0 / (0.5 / np.median(np.diff(t))))
    y = filtfilt(b, a, fy)
    level = np.median(y[y < np.percentile(y, 20) + 5.0]) + 20.0
    up = np.flatnonzero((y[:-1] <= level) & (y[1:] > level))
    down = np.flatnonzero((y[:-1] > level) & (y[1:] <= level))
    cross = lambda k: t[k] + (level - y[k]) / (y[k + 1] - y[k]) * (t[k + 1] - t[k])  # noqa: E731
    return cross(up), cross(down)


@needs_bmc
def test_bmc_opensim_files_load_with_no_flags_and_support_matches_independent_reading():
    trc = BMC / "motion_capture_run.trc"
    tracks = load_markers(trc)
    ms, _ = detect_markerset(tracks)
    assert ms.name == "opensim_rajagopal"
    tracks = to_gaitfit_frame(tracks, forward=ms.axes[0], up=ms.axes[1])
    assert is_overground(tracks) and 2.0 < body_travel_mps(tracks) < 4.0
    assert beside_trc(trc) == BMC / "grf_run.mot"
    forces = trial_forces(trc, "auto")
    ev = force_events(tracks, forces, markerset=ms, belt_speed_mps=0.0)
    names, data = _read_mot_numpy(BMC / "grf_run.mot")
    n_checked = 0
    for side in "RL":
        on_i, off_i = _independent_contacts(data[:, 0], data[:, names.index(f"{side}_ground_force_vy")])
        on_g, off_g = ev.of_side(side)
        assert on_g.size == on_i.size >= 1
        np.testing.assert_allclose(off_g - on_g, off_i - on_i, atol=0.003)
        n_checked += on_g.size
    assert n_checked >= 2


@needs_bmc
def test_swapped_foot_columns_are_refused(tmp_path):
    text = (BMC / "grf_run.mot").read_text()
    swapped = text.replace("R_ground", "X_ground").replace("L_ground", "R_ground").replace("X_ground", "L_ground")
    (tmp_path / "grf_run.mot").write_text(swapped)
    tracks = load_markers(BMC / "motion_capture_run.trc")
    ms, _ = detect_markerset(tracks)
    tracks = to_gaitfit_frame(tracks, forward="+x", up="+y")
    with pytest.raises(InputError, match="swapped"):
        force_events(tracks, load_forces(tmp_path / "grf_run.mot"), markerset=ms, belt_speed_mps=0.0)


@needs_bmc
def test_grf_of_another_trial_refused(tmp_path):
    names, data = _read_mot_numpy(BMC / "grf_run.mot")
    data[:, 0] += 30.0                       # another trial's clock: 30 s later
    cols = {n: data[:, k] for k, n in enumerate(names)}
    (tmp_path / "other.mot").write_text(_mot_text(cols))
    tracks = to_gaitfit_frame(load_markers(BMC / "motion_capture_run.trc"), forward="+x", up="+y")
    ms, _ = detect_markerset(tracks)
    with pytest.raises(InputError, match="another trial"):
        force_events(tracks, load_forces(tmp_path / "other.mot"), markerset=ms, belt_speed_mps=0.0)


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=30, deadline=None)
@given(n=st.integers(3, 40), sep=st.sampled_from(["\t", " ", "  ", " \t"]), pad=st.integers(0, 22),
       blank=st.booleans(), prefixes=st.sampled_from([("R_", "L_"), ("",), ("1_", "2_"), ("r_", "l_")]),
       header=st.lists(st.text(st.characters(whitelist_categories=("Lu", "Ll", "Nd")), min_size=1, max_size=8),
                       max_size=4), seed=st.integers(0, 2**16))
def test_mot_reader_property(tmp_path_factory, n, sep, pad, blank, prefixes, header, seed):
    """Any padding, separator, free header lines and plate prefixes: the values come back as written."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 250.0
    cols = {"time": t}
    for p in prefixes:
        for k in ("vx", "vy", "vz", "px", "py", "pz"):
            cols[f"{p}ground_force_{k}"] = rng.normal(size=n)
        cols[f"{p}ground_force_vy"] = 500.0 + 600.0 * rng.random(n)
    text = _mot_text(cols, sep=sep, pad=pad, blank=blank)
    text = "\n".join(header) + ("\n" if header else "") + text
    path = tmp_path_factory.mktemp("mot") / "g.mot"
    path.write_text(text)
    plates = load_mot_forces(path)
    assert len(plates) == len(prefixes)
    for p, plate in zip(prefixes, plates):
        np.testing.assert_allclose(plate.force_n[:, 1], cols[f"{p}ground_force_vy"], atol=1e-7)
        np.testing.assert_allclose(plate.cop_m[:, 2], cols[f"{p}ground_force_pz"], atol=1e-7)
        assert plate.meta["side"] == {"R_": "R", "r_": "R", "L_": "L", "l_": "L"}.get(p)
    assert plates[0].rate_hz == pytest.approx(250.0, rel=1e-6)


@needs_bmc
def test_bmc_cli_no_flags_force_and_markers(capsys):
    import json

    from gaitfit.cli import main
    trc = BMC / "motion_capture_run.trc"
    assert main(["events", str(trc), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "force" and out["markerset"] == "opensim_rajagopal"
    assert [c["foot"] for c in out["contacts"]] == ["R", "L"] and out["belt_speed_mps"]["overground"]
    assert 2.0 < out["belt_speed_mps"]["running_speed_mps"] < 4.0 and out["event_quality"]["vouched"]
    assert main(["events", str(trc), "--forces", "none", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["marker_method"] == "sole" and not out["event_quality"]["vouched"]
    assert any("static_run.trc" in n for n in out["notes"]) and len(out["contacts"]) >= 2
    s = out["strides"][0]                          # overground: stride length = travel speed x cycle time
    assert s["stride_length_m"] == pytest.approx(out["belt_speed_mps"]["running_speed_mps"] * s["cycle_time_s"])
