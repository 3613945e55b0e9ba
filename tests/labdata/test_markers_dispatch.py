"""load_markers: format by content, the unit sanity check, marker-set files."""
from __future__ import annotations

import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.intake.markers import check_units, load_markers, load_markerset, sniff_format
from gaitfit.io.trc import save_trc, trc_text
from gaitfit.model.tracks import MarkerTracks


def _body(scale=1.0):
    """Four markers spread like a runner (pelvis 1 m up, feet on the belt), in metres x scale."""
    base = np.array([[0.0, 1.0, 0.1], [0.0, 1.0, -0.1], [0.1, 0.05, 0.1], [-0.2, 0.1, -0.1]])
    pos = np.repeat(base[None], 6, axis=0) * scale
    return MarkerTracks(times_s=np.arange(6) / 100.0, positions_m=pos, names=("a", "b", "c", "d"), rate_hz=100.0)


def test_dispatch_by_content_not_extension(tmp_path, rbds_dir):
    p = tmp_path / "trial.dat"
    p.write_text(trc_text(_body()))
    assert sniff_format(p) == "trc" and load_markers(p).meta["format"] == "trc"
    q = tmp_path / "copy.csv"
    q.write_bytes((rbds_dir / "RBDS0041static.txt").read_bytes())
    tr = load_markers(q)
    assert tr.meta["format"] == "rbds" and tr.n_frames == 1500 and "units_warning" not in tr.meta


def test_unknown_and_empty(tmp_path):
    p = tmp_path / "x.txt"
    p.write_text("hello\n")
    with pytest.raises(InputError, match="unknown marker file format"):
        load_markers(p)
    p.write_text("")
    with pytest.raises(InputError, match="empty file"):
        load_markers(p)
    with pytest.raises(InputError, match="no such marker file"):
        load_markers(tmp_path / "absent.trc")


def test_metres_labelled_millimetres_are_flagged(tmp_path):
    # positions in metres written into a file that says mm: after conversion the body is 1000x too small
    text = trc_text(_body(), units="m").replace("\tm\t", "\tmm\t", 1)
    p = tmp_path / "wrong.trc"
    p.write_text(text)
    tr = load_markers(p)
    assert "may be in metres while it declares 'mm'" in tr.meta["units_warning"]
    with pytest.raises(InputError, match="declares 'mm'"):
        load_markers(p, strict_units=True)


def test_millimetres_labelled_metres_are_flagged(tmp_path):
    p = save_trc(tmp_path / "big.trc", _body(scale=1000.0), units="m")
    assert "may be in millimetres" in load_markers(p).meta["units_warning"]
    assert check_units(_body()) is None


def test_markersets_load_and_expand_sides():
    ms = load_markerset("rbds")
    assert ms.points["R.knee"].static == ("R.Knee", "R.Knee.Medial")
    assert ms.points["L.ankle"].cluster[0] == "L.Shank.Top.Lateral"
    assert ms.foot_markers("L") == (("L.Heel.Bottom",), ("L.MT1", "L.MT5"))
    assert ms.axes == ("+x", "+y") and ms.needs_static()
    model = load_markerset("model")
    from gaitfit.model.skeleton import MODEL_POINTS
    assert set(model.points) == set(MODEL_POINTS)
    assert not model.needs_static()


@pytest.mark.parametrize("toml, match", [
    ("[markerset]\nname='x'\n", "expected a \\[points\\] table"),
    ("[points.a]\nmean=['a']\nstatic=['b']\ncluster=['c','d','e']\n", "exactly one of"),
    ("[points.a]\nstatic=['b']\ncluster=['c','d']\n", "at least 3"),
    ("[points.a]\nregression='bell'\ncluster=['c','d','e']\n", "regression 'bell' unknown"),
    ("[points.a]\nmeen=['a']\n", "unknown keys"),
    ("[points.a\n", "not valid TOML"),
    ("[axes]\nforward='+x'\n[points.a]\nmean=['a']\n", "\\[axes\\] needs forward and up"),
])
def test_broken_markerset_files(tmp_path, toml, match):
    p = tmp_path / "ms.toml"
    p.write_text(toml)
    with pytest.raises(InputError, match=match):
        load_markerset(p)
    with pytest.raises(InputError, match="not found; known"):
        load_markerset("no-such-set")
