"""Axis conventions: declared rotations, detection on a real runner in a foreign lab frame."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.model.tracks import detect_axes, parse_axis, rotation_to_gaitfit, to_gaitfit_frame


def test_rotation_is_proper_and_maps_declared_axes():
    rot = rotation_to_gaitfit(forward="-y", up="+z")
    assert np.linalg.det(rot) == pytest.approx(1.0)
    np.testing.assert_array_equal(rot @ [0, -1, 0], [1, 0, 0])      # file -y is gaitfit forward
    np.testing.assert_array_equal(rot @ [0, 0, 1], [0, 1, 0])       # file +z is up
    np.testing.assert_array_equal(rot @ [-1, 0, 0], [0, 0, 1])      # right = forward x up = file -x
    np.testing.assert_array_equal(rotation_to_gaitfit(forward="+x", up="+y"), np.eye(3))
    with pytest.raises(InputError, match="different axes"):
        rotation_to_gaitfit(forward="+x", up="-x")
    with pytest.raises(InputError, match="expected one of"):
        parse_axis("+w")


@pytest.fixture(scope="module")
def run_252(rbds_dir):
    from gaitfit.io.rbds import load_rbds_markers
    return load_rbds_markers(rbds_dir / "RBDS0041runT252.txt")


@pytest.mark.parametrize("forward, up", [("+x", "+y"), ("-y", "+z"), ("+z", "-x"), ("-x", "+y")])
def test_detection_in_foreign_frames(run_252, forward, up):
    rot = rotation_to_gaitfit(forward=forward, up=up)
    lab = replace(run_252, positions_m=np.einsum("ji,tmj->tmi", rot, run_252.positions_m))   # gaitfit -> lab
    found = detect_axes(lab)
    assert (found["forward"], found["up"]) == (forward, up), found
    assert found["mirrored"] is False
    back = to_gaitfit_frame(lab, forward=found["forward"], up=found["up"])
    np.testing.assert_allclose(back.positions_m, run_252.positions_m, atol=1e-12)
    assert "forward" in back.meta["axes"]


def test_swapped_side_labels_are_reported(run_252):
    swapped = tuple(("L." + n[2:]) if n.startswith("R.") else ("R." + n[2:]) if n.startswith("L.") else n
                    for n in run_252.names)
    assert detect_axes(replace(run_252, names=swapped))["mirrored"] is True


def test_sagittal_projection_drops_z(run_252):
    sag = run_252.sagittal()
    assert sag.dim == 2
    np.testing.assert_array_equal(sag.positions_m, run_252.positions_m[:, :, :2])
