"""Video tracks CSV / TRC, label files and video marker sets: round trips and clear errors."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from gaitfit.errors import InputError
from gaitfit.io.video_tracks import (labels_text, load_labels, load_video_markerset, load_video_tracks,
                                     save_video_tracks)
from gaitfit.model.tracks import MarkerTracks

NAMES = ("R.ASIS", "R.Heel.Top", "L.MT1")


def _tracks(n, rng, metric=True):
    pix = rng.uniform(0, 1280, (n, len(NAMES), 2)).round(4)
    pos = rng.uniform(-1, 2, (n, len(NAMES), 2)).round(4)
    gone = rng.random((n, len(NAMES))) < 0.2
    pix[gone] = np.nan
    pos[gone] = np.nan
    filled = (rng.random((n, len(NAMES))) < 0.1) & ~gone
    flagged = sorted(int(k) for k in np.flatnonzero(rng.random(n) < 0.1))
    return MarkerTracks(times_s=np.arange(n) / 60.0, positions_m=pos if metric else np.full_like(pos, np.nan),
                        names=NAMES, rate_hz=60.0, filled=filled, pixels=pix,
                        meta={"metric": metric, "flagged_frames": flagged})


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 40), st.integers(0, 10 ** 6), st.booleans())
def test_csv_roundtrip(tmp_path_factory, n, seed, metric):
    t = _tracks(n, np.random.default_rng(seed), metric)
    p = tmp_path_factory.mktemp("io") / "t.csv"
    save_video_tracks(p, t)
    back = load_video_tracks(p)
    assert back.names == NAMES and back.rate_hz == 60.0 and back.meta["metric"] == metric
    np.testing.assert_allclose(back.pixels, t.pixels, atol=1e-4)
    np.testing.assert_array_equal(back.filled, t.filled)
    assert back.meta["flagged_frames"] == t.meta["flagged_frames"]
    if metric:
        np.testing.assert_allclose(back.positions_m, t.positions_m, atol=1e-4)


def test_trc_export_puts_markers_in_the_running_plane(tmp_path):
    from gaitfit.io.trc import load_trc
    t = _tracks(12, np.random.default_rng(1))
    save_video_tracks(tmp_path / "t.trc", t)
    back = load_trc(tmp_path / "t.trc")
    np.testing.assert_allclose(back.positions_m[:, :, :2], t.positions_m, atol=1e-6)
    assert np.nanmax(np.abs(back.positions_m[:, :, 2])) == 0.0
    assert (tmp_path / "t.csv").exists()
    with pytest.raises(InputError, match="calibration"):
        save_video_tracks(tmp_path / "p.trc", _tracks(3, np.random.default_rng(2), metric=False))


@settings(max_examples=40, deadline=None)
@given(st.text(alphabet=st.characters(codec="utf-8", exclude_characters="\x00"), max_size=200))
def test_label_parser_never_crashes_on_garbage(tmp_path_factory, text):
    p = tmp_path_factory.mktemp("lab") / "labels.csv"
    p.write_text(text, encoding="utf-8")
    try:
        load_labels(p, NAMES)
    except InputError:
        pass


def test_labels_roundtrip_and_errors(tmp_path):
    labels = {0: {0: (10.5, 20.0), 2: (300.25, 40.0)}, 7: {1: (5.0, 6.0)}}
    p = tmp_path / "l.csv"
    p.write_text(labels_text(labels, NAMES))
    assert load_labels(p, NAMES) == labels
    p.write_text("marker,frame,x_px,y_px\nR.Knee,0,1,2\n")
    with pytest.raises(InputError, match="R.Knee"):
        load_labels(p, NAMES)
    p.write_text("marker,frame,x_px,y_px\nR.ASIS,-1,1,2\n")
    with pytest.raises(InputError, match="line 2"):
        load_labels(p, NAMES)


def test_video_markerset_loads_and_rejects_unknown_group_members(tmp_path):
    ms = load_video_markerset("video_side")
    assert len(ms["names"]) == 18 and all(len(g) >= 3 for g in ms["groups"])
    p = tmp_path / "bad.toml"
    p.write_text('markers = ["A", "B"]\n[groups]\ng = ["A", "C"]\n')
    with pytest.raises(InputError, match="C"):
        load_video_markerset(p)
    with pytest.raises(InputError, match="not found"):
        load_video_markerset("no_such_set")
