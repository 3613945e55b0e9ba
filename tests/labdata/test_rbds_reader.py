"""rbds text reader: real files (hand-checked values) and broken files made in tmp_path."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from gaitfit.errors import InputError
from gaitfit.io.rbds import belt_speed_from_name, load_rbds_forces, load_rbds_markers


def test_real_marker_file_shape_units_and_time(rbds_dir):
    tr = load_rbds_markers(rbds_dir / "RBDS0041runT252.txt")
    assert tr.positions_m.shape == (4500, 48, 3)
    assert tr.rate_hz == 150.0 and tr.source_units == "mm"
    # first data row of the file: R.ASIS 2109.102 1032.284 1612.375 mm
    np.testing.assert_allclose(tr.marker("R.ASIS")[0], [2.109102, 1.032284, 1.612375], rtol=0, atol=1e-12)
    # time from the frame index, not from the rounded Time column
    assert tr.times_s[4499] == pytest.approx(4499 / 150.0, abs=1e-12)
    # anatomical markers are empty for the whole running trial; the clusters are present
    miss = tr.missing_fraction()
    assert miss["R.Knee"] == 1.0 and miss["R.Ankle.Medial"] == 1.0
    assert miss["R.Heel.Bottom"] == 0.0 and miss["L.MT5"] == 0.0


def test_real_static_file_has_anatomical_markers(rbds_dir):
    tr = load_rbds_markers(rbds_dir / "RBDS0041static.txt")
    assert tr.n_frames == 1500
    assert all(v == 0.0 for v in tr.missing_fraction().values())


def test_real_force_file_alignment_and_units(rbds_dir):
    f = load_rbds_forces(rbds_dir / "RBDS0041runT252forces.txt")
    assert f.force_n.shape == (9000, 3) and f.rate_hz == 300.0
    # sample index 1 is t = 0; sample 2k + 1 (1-based) lines up with marker frame k
    assert f.times_s[0] == 0.0 and f.times_s[2 * 150] == pytest.approx(150 / 150.0)
    np.testing.assert_allclose(f.force_n[0], [-128.78, 1718.29, -74.77])
    np.testing.assert_allclose(f.cop_m[0], [2.11764, 0.0, 1.55229])
    assert f.free_moment_nm[0] == pytest.approx(13.29891)
    assert f.vertical_n[0] == pytest.approx(1718.29)


def test_belt_speed_from_file_name():
    assert belt_speed_from_name("RBDS0041runT252.txt") == 2.5
    assert belt_speed_from_name("x/RBDS0041runT352forces.txt") == 3.5
    assert belt_speed_from_name("RBDS0041runT452.txt") == 4.5
    assert belt_speed_from_name("RBDS0041static.txt") is None


HEADER = "Time\tAX\tAY\tAZ\tBX\tBY\tBZ\n"


def _write(tmp_path, text, name="m.txt"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_empty_fields_trailing_tabs_and_nan_literal(tmp_path):
    p = _write(tmp_path, HEADER + "0.0\t1000\t2000\t3000\tNaN\t\t\n0.007\t1\t2\t3\t4\t5\t6\t\t\n")
    tr = load_rbds_markers(p)
    np.testing.assert_allclose(tr.marker("A")[0], [1.0, 2.0, 3.0])
    assert np.isnan(tr.marker("B")[0]).all()
    np.testing.assert_allclose(tr.marker("B")[1], [0.004, 0.005, 0.006])


@pytest.mark.parametrize("text, match", [
    ("", "empty file"),
    (HEADER, "no data rows"),
    ("Frame\tAX\tAY\tAZ\n0\t1\t2\t3\n", "expected 'Time'"),
    ("Time\tAX\tAY\tBZ\n0\t1\t2\t3\n", "expected <marker>X"),
    ("Time\tAX\tAY\n0\t1\t2\n", "expected 'Time'"),
    (HEADER + "0\t1\t2\t3\t4\t5\t6\n0.1\t1\t2\t3\t4\n", "line 3: expected 7 tab-separated fields, found 5 \\(truncated"),
    (HEADER + "0\t1\t2\t3\t4\t5\t6\t7\n", "line 2: expected 7 tab-separated fields, found 8"),
    (HEADER + "0\t1\t2\tabc\t4\t5\t6\n", "line 2: expected numbers, found 'abc'"),
    (HEADER + "0\tNaN\tNaN\tNaN\t\t\t\n", "every marker sample"),
])
def test_broken_marker_files_name_file_and_line(tmp_path, text, match):
    p = _write(tmp_path, text)
    with pytest.raises(InputError, match=match) as exc:
        load_rbds_markers(p)
    assert str(p) in str(exc.value)


def test_truncated_real_file(tmp_path, rbds_dir):
    raw = (rbds_dir / "RBDS0041runT252.txt").read_bytes()
    cut = raw[: raw.index(b"\n", 200_000) + 300]          # ends in the middle of a row
    p = tmp_path / "cut.txt"
    p.write_bytes(cut)
    with pytest.raises(InputError, match=r"line \d+: expected 145 tab-separated fields.*truncated"):
        load_rbds_markers(p)


FHEAD = "Time\tFx\tFy\tFz\tCOPx\tCOPy\tCOPz\tTy\n"


@pytest.mark.parametrize("text, match", [
    ("", "empty file"),
    (FHEAD, "no data rows"),
    ("Time\tFx\tFy\tFz\n1\t0\t0\t0\n", "expected columns Time Fx Fy Fz COPx COPy COPz Ty"),
    (FHEAD + "1\t0\t1\t0\t0\t0\t0\t0\n3\t0\t1\t0\t0\t0\t0\t0\n", "line 3: expected consecutive sample indices"),
    (FHEAD + "1\t0\t1\t0\t0\t0\t0\n", "line 2: expected 8 tab-separated fields, found 7"),
])
def test_broken_force_files(tmp_path, text, match):
    p = _write(tmp_path, text, "f.txt")
    with pytest.raises(InputError, match=match):
        load_rbds_forces(p)


finite = st.floats(-5000, 5000, allow_nan=False).map(lambda x: round(x, 3))
cell = st.one_of(finite.map(repr), st.just("NaN"), st.just(""))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(cell, min_size=6, max_size=6), min_size=1, max_size=20))
def test_parser_matches_independent_reading(tmp_path_factory, rows):
    if all(c in ("", "NaN") for r in rows for c in r):
        rows = [["1.0"] + r[1:] for r in rows]
    text = HEADER + "".join(f"{i / 150:.3f}\t" + "\t".join(r) + "\n" for i, r in enumerate(rows))
    p = tmp_path_factory.mktemp("h") / "m.txt"
    p.write_text(text)
    tr = load_rbds_markers(p)
    want = np.array([[float(c) if c else np.nan for c in r] for r in rows]).reshape(len(rows), 2, 3) / 1000
    np.testing.assert_array_equal(tr.positions_m, want)
    np.testing.assert_array_equal(tr.times_s, np.arange(len(rows)) / 150.0)
