"""C3D through ezc3d: files written in the test (by ezc3d directly and by gaitfit), broken ones."""
from __future__ import annotations

import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.io.c3d import load_c3d_markers, save_c3d_markers
from gaitfit.intake.markers import load_markers
from gaitfit.model.tracks import MarkerTracks

ezc3d = pytest.importorskip("ezc3d")


def _write_raw(path, xyz_tm3, labels, units="mm", rate=200.0):
    """A C3D written by ezc3d itself (independent of gaitfit's writer)."""
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = np.array([rate])
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["parameters"]["POINT"]["UNITS"]["value"] = [units]
    pts = np.ones((4, len(labels), xyz_tm3.shape[0]))
    pts[:3] = np.transpose(xyz_tm3, (2, 1, 0))
    c["data"]["points"] = pts
    c.write(str(path))
    return path


def _xyz(n=12, m=3):
    t = np.arange(n)[:, None, None]
    return 100.0 + 10.0 * t + np.arange(m)[None, :, None] + np.array([0.0, 0.25, 0.5])


@pytest.mark.parametrize("units, scale", [("mm", 1e-3), ("m", 1.0), ("cm", 1e-2)])
def test_units_from_point_units(tmp_path, units, scale):
    xyz = _xyz()
    p = _write_raw(tmp_path / "a.c3d", xyz, ["A", "B", "C"], units=units)
    tr = load_c3d_markers(p)
    assert tr.names == ("A", "B", "C") and tr.rate_hz == 200.0 and tr.source_units == units
    np.testing.assert_allclose(tr.positions_m, xyz * scale, rtol=1e-6)   # C3D stores float32
    np.testing.assert_allclose(tr.times_s, np.arange(12) / 200.0)


def test_zero_points_are_missing(tmp_path):
    xyz = _xyz()
    xyz[4, 1] = 0.0
    tr = load_c3d_markers(_write_raw(tmp_path / "z.c3d", xyz, ["A", "B", "C"]))
    assert np.isnan(tr.positions_m[4, 1]).all()
    assert np.isfinite(tr.positions_m[4, 0]).all() and np.isfinite(tr.positions_m[5, 1]).all()


def test_gaitfit_writer_round_trip_with_gaps(tmp_path):
    rng = np.random.default_rng(3)
    pos = rng.uniform(-1, 2, size=(20, 4, 3))
    pos[5:8, 2] = np.nan
    tr = MarkerTracks(times_s=np.arange(20) / 150.0, positions_m=pos, names=("a", "b", "c", "d"), rate_hz=150.0)
    back = load_markers(save_c3d_markers(tmp_path / "w.c3d", tr))
    assert back.meta["format"] == "c3d"
    np.testing.assert_array_equal(np.isnan(back.positions_m), np.isnan(pos))
    np.testing.assert_allclose(back.positions_m, pos, atol=1e-6, equal_nan=True)


def test_truncated_file_names_frames(tmp_path):
    p = _write_raw(tmp_path / "t.c3d", _xyz(n=40), ["A", "B", "C"])
    raw = p.read_bytes()
    for cut in (600, len(raw) - 700):
        q = tmp_path / f"cut{cut}.c3d"
        q.write_bytes(raw[:cut])
        with pytest.raises(InputError, match=r"truncated C3D: header says frames 1-40 \(40\)") as exc:
            load_c3d_markers(q)
        assert str(q) in str(exc.value)


@pytest.mark.parametrize("content, match", [
    (b"", "expected a C3D file"),
    (b"\x02\x50" + b"\x00" * 100, "expected a C3D file"),
    (b"\x02\x51" + b"\x00" * 600, "expected a C3D file"),
    (b"\x09\x50" + b"\x00" * 600, "parameter section"),
])
def test_not_c3d(tmp_path, content, match):
    p = tmp_path / "bad.c3d"
    p.write_bytes(content)
    with pytest.raises(InputError, match=match):
        load_c3d_markers(p)


def test_all_points_missing(tmp_path):
    p = _write_raw(tmp_path / "e.c3d", np.zeros((5, 2, 3)), ["A", "B"])
    with pytest.raises(InputError, match="every point"):
        load_c3d_markers(p)


def test_unknown_unit(tmp_path):
    p = _write_raw(tmp_path / "u.c3d", _xyz(), ["A", "B", "C"], units="furlong")
    with pytest.raises(InputError, match="POINT:UNITS is 'furlong'"):
        load_c3d_markers(p)
