"""TRC: OpenSim header layout, hypothesis round trip, real-file round trip, broken files."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from gaitfit.errors import InputError
from gaitfit.io.trc import load_trc, save_trc, trc_text
from gaitfit.model.tracks import MarkerTracks


def _tracks(n=5, names=("A", "B")):
    rng = np.random.default_rng(0)
    return MarkerTracks(times_s=np.arange(n) / 100.0, positions_m=rng.normal(size=(n, len(names), 3)),
                        names=names, rate_hz=100.0)


def test_header_follows_opensim_layout():
    lines = trc_text(_tracks(), units="mm", name="x.trc").split("\n")
    assert lines[0].split("\t") == ["PathFileType", "4", "(X/Y/Z)", "x.trc"]
    assert lines[1].split("\t") == ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units",
                                    "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"]
    assert lines[2].split("\t") == ["100.0", "100.0", "5", "2", "mm", "100.0", "1", "5"]
    assert lines[3].split("\t") == ["Frame#", "Time", "A", "", "", "B"]
    assert lines[4].split("\t") == ["", "", "X1", "Y1", "Z1", "X2", "Y2", "Z2"]
    assert lines[5] == ""
    assert lines[6].split("\t")[:2] == ["1", "0.0"]


def test_millimetres_are_converted(tmp_path):
    tr = _tracks()
    p = save_trc(tmp_path / "a.trc", tr, units="mm")
    back = load_trc(p)
    assert back.source_units == "mm"
    np.testing.assert_allclose(back.positions_m, tr.positions_m, rtol=1e-14, atol=1e-15)


names_st = st.lists(st.text(st.characters(whitelist_categories=("Lu", "Ll", "Nd"), whitelist_characters="._-"),
                            min_size=1, max_size=8), min_size=1, max_size=5, unique=True)
coord = st.one_of(st.floats(-1e4, 1e4, allow_nan=False, allow_subnormal=False), st.just(float("nan")))


@settings(max_examples=60, deadline=None)
@given(names_st, st.integers(1, 12), st.floats(1.0, 2000.0), st.data())
def test_round_trip_is_identical(tmp_path_factory, names, n, rate, data):
    pos = np.array(data.draw(st.lists(coord, min_size=n * len(names) * 3, max_size=n * len(names) * 3)))
    pos = pos.reshape(n, len(names), 3)
    if np.isnan(pos).all():
        pos[0, 0, 0] = 0.5
    tr = MarkerTracks(times_s=np.arange(n) / rate, positions_m=pos, names=tuple(names), rate_hz=rate)
    p = save_trc(tmp_path_factory.mktemp("trc") / "r.trc", tr)
    back = load_trc(p)
    assert back.names == tr.names and back.rate_hz == tr.rate_hz
    np.testing.assert_array_equal(back.times_s, tr.times_s)
    np.testing.assert_array_equal(back.positions_m, tr.positions_m)


def test_real_trial_round_trip(tmp_path, rbds_dir):
    from gaitfit.io.rbds import load_rbds_markers
    tr = load_rbds_markers(rbds_dir / "RBDS0041static.txt")
    back = load_trc(save_trc(tmp_path / "static.trc", tr))
    np.testing.assert_array_equal(back.positions_m, tr.positions_m)


def _broken(tmp_path, edit):
    lines = trc_text(_tracks()).split("\n")
    p = tmp_path / "b.trc"
    p.write_text("\n".join(edit(lines)))
    return p


@pytest.mark.parametrize("edit, match", [
    (lambda l: [], "empty file"),
    (lambda l: ["garbage"] + l[1:], "expected an OpenSim TRC header"),
    (lambda l: l[:-2], r"NumFrames 5, found 4 data rows \(truncated"),
    (lambda l: l[:-2] + [l[-2][:12]], "expected 8 tab-separated fields.*truncated line"),
    (lambda l: l[:2] + [l[2].replace("\tm\t", "\tinch\t")] + l[3:], "expected Units one of"),
    (lambda l: l[:3] + ["Frame#\tTime\tA\t\t\tB\t\t\tC"] + l[4:], "NumMarkers 2, found 3 names"),
    (lambda l: l[:6] + [l[6].replace("\t", "\tx", 3)] + l[7:], "line 7: expected numbers"),
    (lambda l: l[:6] + ["\t".join([str(i + 1), str(i)] + [""] * 6) for i in range(5)], "every marker sample"),
])
def test_broken_files(tmp_path, edit, match):
    p = _broken(tmp_path, edit)
    with pytest.raises(InputError, match=match) as exc:
        load_trc(p)
    assert str(p) in str(exc.value)
